//! Whole flights: a scenario spec (a plain dict built by python/quadarc/scenario.py) becomes
//! core types, the flight runs in Rust with the GIL released, and the logs come back as numpy
//! arrays with the metrics computed during the flight. One facet a file: the spec and its
//! events, the sensing and wind configurations, the log, the metrics dict.

mod events;
mod log;
mod metrics;
mod sensing;
mod spec;
mod wind;

use pyo3::prelude::*;
use pyo3::types::PyDict;

pub use log::Log;
pub use metrics::{metrics_dict, outcome_limits};
pub use sensing::sensing_defaults;
pub use spec::{parse_spec, rotor_lag_defaults, FlightSpec};

/// Fly a scenario spec. With `log`, every `record_every`-th sample is returned as arrays.
#[pyfunction]
#[pyo3(signature = (spec, log = true))]
pub fn fly<'py>(
    py: Python<'py>,
    spec: &Bound<'py, PyDict>,
    log: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let FlightSpec {
        mut flight,
        record_every,
    } = parse_spec(spec)?;
    let steps = flight.total_steps() as usize;
    let log_reserved = if log {
        Log::try_new(record_every, steps)?
    } else {
        Log::new(1, 0)
    };
    let (metrics, logs) = py.detach(move || {
        if log {
            let mut l = log_reserved;
            let m = flight.run(&mut l);
            (m, Some(l))
        } else {
            (flight.run(&mut ()), None)
        }
    });
    let out = PyDict::new(py);
    out.set_item("metrics", metrics_dict(py, &metrics)?)?;
    match logs {
        Some(l) => out.set_item("log", l.into_dict(py)?)?,
        None => out.set_item("log", py.None())?,
    }
    Ok(out)
}
