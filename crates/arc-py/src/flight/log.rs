//! The log of a flight: every `every`-th sample in columns, its memory reserved and checked
//! before the flight, turned into numpy arrays after it.

use numpy::ndarray::{Array1, Array2, Array3};
use numpy::IntoPyArray;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use arc_core::sim::{Observer, Sample};

use crate::errors::ParameterError;

/// Logs in columns, every `every`-th sample.
#[derive(Default)]
pub struct Log {
    every: usize,
    seen: usize,
    t: Vec<f64>,
    state: Vec<[f64; 12]>,
    reference: Vec<[[f64; 4]; 4]>,
    setpoint: Vec<[f64; 4]>,
    w: Vec<[f64; 4]>,
    theta_hat: Vec<[f64; 4]>,
    theta_true: Vec<[f64; 4]>,
    errors: Vec<[f64; 8]>,
    desired_tilt: Vec<[f64; 2]>,
    u: Vec<[f64; 4]>,
    flags: Vec<u32>,
    payload_mass: Vec<f64>,
    measurement: Vec<[f64; 12]>,
    w_applied: Vec<[f64; 4]>,
    load_position: Vec<[f64; 3]>,
    cable_tension: Vec<f64>,
    swing_angle: Vec<f64>,
    hover_thrust: Vec<[f64; 4]>,
    hte_state: Vec<u8>,
}

/// A number of kB (or bytes, `unit` = 1) after `key` in a /proc-style text.
fn field(text: &str, key: &str, unit: usize) -> Option<usize> {
    let line = text.lines().find(|l| l.starts_with(key))?;
    let v: usize = line
        .get(key.len()..)?
        .split_whitespace()
        .next()?
        .parse()
        .ok()?;
    v.checked_mul(unit)
}

/// Bytes this process may still allocate, as far as Linux says: the smallest of the memory
/// available (MemAvailable), the room left under the address-space limit (RLIMIT_AS less the
/// process's size now) and the room left in its cgroup (memory.max less memory.current). None
/// where none of them can be read.
pub fn allocatable_bytes() -> Option<usize> {
    let read = |p: &str| std::fs::read_to_string(p).ok();
    let available = read("/proc/meminfo").and_then(|t| field(&t, "MemAvailable:", 1024));
    let address_space = read("/proc/self/limits").and_then(|t| {
        let limit = field(&t, "Max address space", 1)?;
        let size = read("/proc/self/status").and_then(|s| field(&s, "VmSize:", 1024))?;
        Some(limit.saturating_sub(size))
    });
    let cgroup = read("/sys/fs/cgroup/memory.max").and_then(|m| {
        let max: usize = m.trim().parse().ok()?;
        let current: usize = read("/sys/fs/cgroup/memory.current")?.trim().parse().ok()?;
        Some(max.saturating_sub(current))
    });
    [available, address_space, cgroup]
        .into_iter()
        .flatten()
        .min()
}

/// Bytes one logged sample takes (every column of [`Log`]).
pub const LOG_SAMPLE_BYTES: usize =
    8 * (1 + 12 + 16 + 4 + 4 + 4 + 4 + 8 + 2 + 4 + 1 + 12 + 4 + 3 + 1 + 1 + 4) + 4 + 1;

/// Samples a log of every `every`-th of `capacity` periods holds, and their bytes (None when
/// the count overflows).
pub fn log_size(every: usize, capacity: usize) -> (usize, Option<usize>) {
    let n = (capacity / every.max(1)).saturating_add(1);
    (n, n.checked_mul(LOG_SAMPLE_BYTES))
}

/// A ParameterError unless `bytes` (of `what`) fit in what the process may allocate.
pub fn check_fits(bytes: Option<usize>, what: &str) -> PyResult<()> {
    let room = allocatable_bytes();
    match (bytes, room) {
        (Some(b), Some(r)) if b > r => Err(ParameterError::new_err(format!(
            "duration, dt, record_every: {what} would take {} MB, more than the {} MB this process may still allocate (memory \
             available, address-space and cgroup limits): fly with log=False or a larger \
             record_every",
            b / 1_000_000,
            r / 1_000_000
        ))),
        (None, _) => Err(ParameterError::new_err(format!(
            "duration, dt, record_every: {what} is larger than any memory: fly with log=False or \
             a larger record_every"
        ))),
        _ => Ok(()),
    }
}

impl Log {
    /// A log of every `every`-th of `capacity` samples, or a ParameterError if it cannot be
    /// reserved (never an abort on a log larger than the process may allocate).
    pub fn try_new(every: usize, capacity: usize) -> PyResult<Self> {
        let (n, bytes) = log_size(every, capacity);
        check_fits(bytes, &format!("a log of {n} samples"))?;
        Ok(Self::new(every, capacity))
    }

    pub fn new(every: usize, capacity: usize) -> Self {
        let n = (capacity / every.max(1)).saturating_add(1);
        Self {
            every: every.max(1),
            t: Vec::with_capacity(n),
            state: Vec::with_capacity(n),
            reference: Vec::with_capacity(n),
            setpoint: Vec::with_capacity(n),
            w: Vec::with_capacity(n),
            theta_hat: Vec::with_capacity(n),
            theta_true: Vec::with_capacity(n),
            errors: Vec::with_capacity(n),
            desired_tilt: Vec::with_capacity(n),
            u: Vec::with_capacity(n),
            flags: Vec::with_capacity(n),
            payload_mass: Vec::with_capacity(n),
            measurement: Vec::with_capacity(n),
            w_applied: Vec::with_capacity(n),
            load_position: Vec::with_capacity(n),
            cable_tension: Vec::with_capacity(n),
            swing_angle: Vec::with_capacity(n),
            hover_thrust: Vec::with_capacity(n),
            hte_state: Vec::with_capacity(n),
            ..Self::default()
        }
    }
}

impl Observer for Log {
    fn record(&mut self, s: &Sample) {
        let take = self.seen % self.every == 0;
        self.seen += 1;
        if !take {
            return;
        }
        self.t.push(s.t);
        self.state.push(s.state);
        let r = &s.reference;
        self.reference.push([r.x, r.y, r.z, r.psi]);
        self.setpoint.push(s.setpoint);
        self.w.push(s.w);
        self.theta_hat.push(s.controller.theta_hat);
        self.theta_true.push(s.theta_true);
        self.errors.push(s.controller.errors);
        self.desired_tilt.push(s.controller.desired_tilt);
        self.u.push(s.controller.u);
        self.flags.push(s.controller.flags);
        self.payload_mass.push(s.payload_mass);
        let m = &s.measurement;
        let (p, v, e, w) = (m.position, m.velocity, m.euler, m.body_rates);
        self.measurement.push([
            p[0], p[1], p[2], v[0], v[1], v[2], e[0], e[1], e[2], w[0], w[1], w[2],
        ]);
        self.w_applied.push(s.w_applied);
        self.load_position.push(s.load.position);
        self.cable_tension.push(s.load.tension);
        self.swing_angle.push(s.load.swing);
        self.hover_thrust.push(s.controller.hover_thrust);
        self.hte_state.push(s.controller.hte_state);
    }
}

fn cols<const C: usize>(rows: Vec<[f64; C]>) -> PyResult<Array2<f64>> {
    let n = rows.len();
    Array2::from_shape_vec((n, C), rows.into_iter().flatten().collect())
        .map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(e.to_string()))
}

impl Log {
    pub fn into_dict<'py>(self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("t", Array1::from(self.t).into_pyarray(py))?;
        d.set_item("state", cols(self.state)?.into_pyarray(py))?;
        let n = self.reference.len();
        let r: Vec<f64> = self.reference.into_iter().flatten().flatten().collect();
        let r = Array3::from_shape_vec((n, 4, 4), r)
            .map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(e.to_string()))?;
        d.set_item("reference", r.into_pyarray(py))?;
        d.set_item("setpoint", cols(self.setpoint)?.into_pyarray(py))?;
        d.set_item("w", cols(self.w)?.into_pyarray(py))?;
        d.set_item("theta_hat", cols(self.theta_hat)?.into_pyarray(py))?;
        d.set_item("theta_true", cols(self.theta_true)?.into_pyarray(py))?;
        d.set_item("errors", cols(self.errors)?.into_pyarray(py))?;
        d.set_item("desired_tilt", cols(self.desired_tilt)?.into_pyarray(py))?;
        d.set_item("u", cols(self.u)?.into_pyarray(py))?;
        d.set_item("flags", Array1::from(self.flags).into_pyarray(py))?;
        d.set_item(
            "payload_mass",
            Array1::from(self.payload_mass).into_pyarray(py),
        )?;
        d.set_item("measurement", cols(self.measurement)?.into_pyarray(py))?;
        d.set_item("w_applied", cols(self.w_applied)?.into_pyarray(py))?;
        d.set_item("load_position", cols(self.load_position)?.into_pyarray(py))?;
        d.set_item(
            "cable_tension",
            Array1::from(self.cable_tension).into_pyarray(py),
        )?;
        d.set_item(
            "swing_angle",
            Array1::from(self.swing_angle).into_pyarray(py),
        )?;
        d.set_item("hover_thrust", cols(self.hover_thrust)?.into_pyarray(py))?;
        d.set_item("hte_state", Array1::from(self.hte_state).into_pyarray(py))?;
        Ok(d)
    }
}
