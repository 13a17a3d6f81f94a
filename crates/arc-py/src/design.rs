//! The core's design rules for gains, for Python's tuning, which searches over pole locations
//! (python/quadarc/tuning.py): the formula lives in arc-core only, so a gain from a pole is the
//! same bits here as in the core's defaults.

use pyo3::prelude::*;
use pyo3::types::{PyDict, PyDictMethods};

use arc_core::control::OuterPidGains;
use arc_core::error::positive;

use crate::arrays::real;
use crate::errors::{param, param_at};
use crate::vehicle::opt_vehicle;

fn arg_pole(obj: &Bound<'_, PyAny>) -> PyResult<f64> {
    real(obj, "pole")
}

/// The outer position PID's kp, ki, kd with a triple pole at −`pole` (rad/s) on `vehicle`'s
/// design model (default the QBall2): `OuterPidGains::triple_pole`, the rule of the defaults.
/// A pole whose gains the core would refuse (zero or infinite) is a ParameterError.
#[pyfunction]
#[pyo3(signature = (pole, vehicle = None))]
pub fn outer_triple_pole<'py>(
    py: Python<'py>,
    #[pyo3(from_py_with = arg_pole)] pole: f64,
    #[pyo3(from_py_with = opt_vehicle)] vehicle: Option<arc_core::Vehicle>,
) -> PyResult<Bound<'py, PyDict>> {
    let lambda = positive("pole", pole).map_err(param)?;
    let v = vehicle.unwrap_or_else(arc_core::Vehicle::qball2);
    let gains = OuterPidGains::triple_pole(lambda, v.g());
    gains.validate().map_err(|e| param_at("pole", e))?;
    let d = PyDict::new(py);
    d.set_item("kp", gains.kp)?;
    d.set_item("ki", gains.ki)?;
    d.set_item("kd", gains.kd)?;
    Ok(d)
}
