//! The metrics the core computed during a flight, as the dict Python reads, and the outcome
//! limits' defaults.

use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use arc_core::sim::metrics::{EventMetrics, Metrics};
use arc_core::sim::outcome::OutcomeLimits;

use crate::dict::defaults_dict;

fn event_dict<'py>(py: Python<'py>, e: &EventMetrics) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (k, v) in [
        ("time", e.time),
        ("max_drop", e.max_drop),
        ("t_max_drop", e.t_max_drop),
        ("max_rise", e.max_rise),
        ("t_max_rise", e.t_max_rise),
        ("recovery_time", e.recovery_time),
        ("theta1_settle_time", e.theta1_settle_time),
        ("theta1_bias_before", e.theta1_bias_before),
        ("max_xy_drift", e.max_xy_drift),
        ("z_error_end", e.z_error_end),
        ("window", e.window),
    ] {
        d.set_item(k, v)?;
    }
    d.set_item("count", e.count)?;
    Ok(d)
}

pub fn metrics_dict<'py>(py: Python<'py>, m: &Metrics) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let axes = ["x", "y", "z", "psi"];
    d.set_item("duration", m.duration)?;
    d.set_item("steps", m.steps)?;
    for (name, arr) in [
        ("rms_error", m.rms_error),
        ("max_abs_error", m.max_abs_error),
        ("final_error", m.final_error),
    ] {
        let sub = PyDict::new(py);
        for (a, v) in axes.iter().zip(arr) {
            sub.set_item(*a, v)?;
        }
        d.set_item(name, sub)?;
    }
    for (name, arr) in [("overshoot", m.overshoot), ("steady_error", m.steady_error)] {
        let sub = PyDict::new(py);
        for (a, v) in ["x", "y", "z"].iter().zip(arr) {
            sub.set_item(*a, v)?;
        }
        d.set_item(name, sub)?;
    }
    d.set_item(
        "max_abs_z_error_before_events",
        m.max_abs_z_error_before_events,
    )?;
    d.set_item("saturation_time", m.saturation_time)?;
    d.set_item("max_tilt", m.max_tilt)?;
    d.set_item("command_rate_rms", m.command_rate_rms)?;
    d.set_item("max_command", m.max_command)?;
    d.set_item("rejected_steps", m.rejected_steps)?;
    d.set_item("outcome", m.outcome.name())?;
    // None rather than NaN for "never", so that equal metrics compare equal.
    let time = |t: f64| if t.is_nan() { None } else { Some(t) };
    d.set_item("outcome_time", time(m.outcome_time))?;
    d.set_item("diverged", m.diverged)?;
    d.set_item("theta_outside_box", m.theta_outside_box)?;
    d.set_item("theta_outside_box_time", time(m.theta_outside_box_time))?;
    let evs = PyList::empty(py);
    for e in m.events.iter().take(m.n_events) {
        evs.append(event_dict(py, e)?)?;
    }
    d.set_item("events", evs)?;
    Ok(d)
}

/// Default outcome limits, as a dict.
#[pyfunction]
pub fn outcome_limits(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    defaults_dict::<OutcomeLimits>(py)
}
