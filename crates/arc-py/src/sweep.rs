//! Many flights at once: scenario specs (the plain dicts of python/quadarc/scenario.py) parsed
//! with the GIL held, flown in parallel on a rayon pool with the GIL released, each returning
//! the metrics the core computed during its flight (and its log only when asked for).
//!
//! While the flights run, the calling thread wakes every few tens of milliseconds to check for
//! signals (Ctrl-C) and to report progress; a pending signal stops every flight at its next
//! slice of periods and the call raises it. Results are placed by index, so they do not depend
//! on the number of threads.

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::mpsc;
use std::time::Duration;

use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use rayon::prelude::*;

use arc_core::sim::metrics::Metrics;

use crate::arrays::integer;
use crate::flight::{check_fits, log_size, metrics_dict, parse_spec, FlightSpec, Log};

/// Control periods flown between two looks at the stop flag (about 0.3 ms of work).
const SLICE: u64 = 1000;
/// Most threads of a sweep's pool (more than any machine here has cores; 5000 took 18.6 s to
/// start for one flight, 100 000 did not finish).
pub const MAX_THREADS: usize = 256;
/// How often the calling thread checks for signals and reports progress.
const POLL: Duration = Duration::from_millis(25);

/// `threads`: None, or an integer (a Python int, a numpy integer: anything with `__index__`) in
/// [0, MAX_THREADS], 0 meaning one per core; beyond the bound a ParameterError that says it,
/// whatever the size of the integer (not an OverflowError).
fn arg_threads(obj: &Bound<'_, PyAny>) -> PyResult<Option<usize>> {
    if obj.is_none() {
        return Ok(None);
    }
    let n = integer(obj, "threads", 0, i64::MAX).map_err(|e| {
        if e.is_instance_of::<crate::errors::ParameterError>(obj.py()) {
            crate::errors::ParameterError::new_err(format!(
                "threads must be an integer in [0, {MAX_THREADS}] (0: one per core), got {}",
                obj.repr().map(|r| r.to_string()).unwrap_or_default()
            ))
        } else {
            e
        }
    })?;
    // Beyond i64 was refused above; the bound is checked where the pool is built.
    Ok(Some(usize::try_from(n).unwrap_or(usize::MAX)))
}

/// Fly one parsed spec into its log (reserved beforehand, if any); `None` if stopped before
/// the end.
fn fly_one(
    spec: &mut FlightSpec,
    mut l: Option<Log>,
    stop: &AtomicBool,
) -> Option<(Metrics, Option<Log>)> {
    let flight = &mut spec.flight;
    while !flight.done() {
        if stop.load(Ordering::Relaxed) {
            return None;
        }
        match l.as_mut() {
            Some(l) => flight.run_for(SLICE, l),
            None => flight.run_for(SLICE, &mut ()),
        };
    }
    Some((flight.metrics(), l))
}

/// Fly every spec of `specs` (a list of scenario spec dicts) in parallel on `threads` threads
/// (default: one per core) and return, in order, one dict per flight as `fly` does:
/// ``{"metrics": {...}, "log": {...} or None}``. `progress`, if given, is called with the
/// number of flights finished so far, from the calling thread, a few times a second.
#[pyfunction]
#[pyo3(signature = (specs, log = false, threads = None, progress = None))]
pub fn sweep<'py>(
    py: Python<'py>,
    specs: &Bound<'py, PyList>,
    log: bool,
    #[pyo3(from_py_with = arg_threads)] threads: Option<usize>,
    progress: Option<Py<PyAny>>,
) -> PyResult<Bound<'py, PyList>> {
    // The same exception type, with the flight named.
    let named = |i: usize, e: PyErr| {
        PyErr::from_type(e.get_type(py), format!("specs[{i}]: {}", e.value(py)))
    };
    let mut parsed = Vec::with_capacity(specs.len());
    for (i, spec) in specs.iter().enumerate() {
        let d = spec.cast::<PyDict>().map_err(|_| {
            pyo3::exceptions::PyTypeError::new_err(format!("specs[{i}] must be a dict"))
        })?;
        parsed.push(parse_spec(d).map_err(|e| named(i, e))?);
    }
    // The whole batch's logs are checked at once, then reserved, so that logs larger than the
    // process may allocate are an error, not an abort.
    let mut total: Option<usize> = Some(0);
    let mut samples = 0usize;
    if log {
        for p in &parsed {
            let (n, bytes) = log_size(p.record_every, p.flight.total_steps() as usize);
            samples = samples.saturating_add(n);
            total = total.zip(bytes).and_then(|(a, b)| a.checked_add(b));
        }
        check_fits(
            total,
            &format!(
                "the logs of these {} flights ({samples} samples)",
                parsed.len()
            ),
        )?;
    }
    let model_is_plant: Vec<bool> = parsed.iter().map(|p| p.model_is_plant).collect();
    let mut parsed: Vec<(FlightSpec, Option<Log>)> = parsed
        .into_iter()
        .map(|p| {
            let l = log.then(|| Log::new(p.record_every, p.flight.total_steps() as usize));
            (p, l)
        })
        .collect();
    let n_threads = match threads {
        Some(0) | None => std::thread::available_parallelism().map_or(1, |n| n.get()),
        Some(n) if n > MAX_THREADS => {
            return Err(crate::errors::ParameterError::new_err(format!(
                "threads must be at most {MAX_THREADS}, got {n}: more threads than cores only \
                 add the pool's start-up and scheduling cost"
            )))
        }
        Some(n) => n,
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(n_threads)
        .build()
        .map_err(|e| PyRuntimeError::new_err(format!("cannot start {n_threads} threads: {e}")))?;

    let stop = AtomicBool::new(false);
    let done = AtomicUsize::new(0);
    let (results, interrupted) = py.detach(|| {
        let (tx, rx) = mpsc::channel::<()>();
        std::thread::scope(|s| {
            let worker = s.spawn(|| {
                let out: Vec<Option<(Metrics, Option<Log>)>> = pool.install(|| {
                    parsed
                        .par_iter_mut()
                        .map(|(spec, l)| {
                            let r = fly_one(spec, l.take(), &stop);
                            done.fetch_add(1, Ordering::Relaxed);
                            r
                        })
                        .collect()
                });
                // The receiver outlives this thread inside the scope; a send cannot fail.
                let _ = tx.send(());
                out
            });
            let mut interrupted: Option<PyErr> = None;
            let mut reported = usize::MAX;
            loop {
                let finished = rx.recv_timeout(POLL).is_ok();
                Python::attach(|py| {
                    if interrupted.is_none() {
                        if let Err(e) = py.check_signals() {
                            stop.store(true, Ordering::Relaxed);
                            interrupted = Some(e);
                        }
                    }
                    let n = done.load(Ordering::Relaxed);
                    if let (Some(cb), None) = (&progress, &interrupted) {
                        if n != reported {
                            reported = n;
                            if let Err(e) = cb.call1(py, (n,)) {
                                stop.store(true, Ordering::Relaxed);
                                interrupted = Some(e);
                            }
                        }
                    }
                });
                if finished {
                    break;
                }
            }
            let out = worker.join();
            (out, interrupted)
        })
    });
    if let Some(e) = interrupted {
        return Err(e);
    }
    let results =
        results.map_err(|_| PyRuntimeError::new_err("a flight panicked; please report it"))?;
    let out = PyList::empty(py);
    for (r, same) in results.into_iter().zip(model_is_plant) {
        let (metrics, logs) =
            r.ok_or_else(|| PyRuntimeError::new_err("a flight was stopped before its end"))?;
        let d = PyDict::new(py);
        let m = metrics_dict(py, &metrics)?;
        m.set_item("model_is_plant", same)?;
        d.set_item("metrics", m)?;
        match logs {
            Some(l) => d.set_item("log", l.into_dict(py)?)?,
            None => d.set_item("log", py.None())?,
        }
        out.append(d)?;
    }
    Ok(out)
}
