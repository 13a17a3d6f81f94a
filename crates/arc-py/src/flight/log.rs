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
}

/// Total physical memory (bytes) from /proc/meminfo, where there is one.
fn physical_memory() -> Option<usize> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemTotal:"))?;
    let kb: usize = line.split_whitespace().nth(1)?.parse().ok()?;
    kb.checked_mul(1024)
}

/// Bytes one logged sample takes (every column of [`Log`]).
pub const LOG_SAMPLE_BYTES: usize = 8 * (1 + 12 + 16 + 4 + 4 + 4 + 4 + 8 + 2 + 4 + 1 + 12 + 4) + 4;

impl Log {
    /// A log of every `every`-th of `capacity` samples, or a ParameterError if it cannot be
    /// reserved (never an abort on a log larger than memory).
    pub fn try_new(every: usize, capacity: usize) -> PyResult<Self> {
        let n = capacity / every.max(1) + 1;
        let refuse = || {
            ParameterError::new_err(format!(
                "a log of {n} samples ({} MB) does not fit in memory: fly with log=False or a larger record_every",
                n.saturating_mul(LOG_SAMPLE_BYTES) / 1_000_000
            ))
        };
        let bytes = n.checked_mul(LOG_SAMPLE_BYTES).ok_or_else(refuse)?;
        if physical_memory().is_some_and(|total| bytes > total) {
            return Err(refuse());
        }
        Ok(Self::new(every, capacity))
    }

    pub fn new(every: usize, capacity: usize) -> Self {
        let n = capacity / every.max(1) + 1;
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
        Ok(d)
    }
}
