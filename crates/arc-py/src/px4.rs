//! The PX4-structured baseline for Python: its parameters (shared with whole flights), its
//! defaults and the controller stepped one period at a time.

use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use arc_core::control::px4::hover_thrust::HteState;
use arc_core::control::supervisor::SafetyConfig;
use arc_core::control::{HteParams, Px4Config, Px4Controller, Px4Gains};
use arc_core::Measurement;

use crate::arrays::{arg_dt, boolean, real, vector};
use crate::control::{checked_params, put_law_status, reference_sample, set_slot, slots_dict};
use crate::errors::param;
use crate::vehicle::opt_vehicle;

/// The names the PX4 baseline accepts: the safety table, `land_detector`, the loops' table,
/// the estimator's table, `mpc_thr_hover`.
pub fn px4_params() -> Vec<&'static str> {
    let mut names: Vec<&'static str> = SafetyConfig::PARAMS.iter().map(|p| p.name).collect();
    names.push("land_detector");
    names.extend(Px4Gains::PARAMS.iter().map(|p| p.name));
    names.extend(HteParams::PARAMS.iter().map(|p| p.name));
    names.push("mpc_thr_hover");
    names
}

fn px4_slot<'a>(c: &'a mut Px4Config, key: &str) -> Option<&'a mut [f64]> {
    let (s, g, h) = (&mut c.safety, &mut c.gains, &mut c.hte);
    [s.param_mut(key), g.param_mut(key), h.param_mut(key)]
        .into_iter()
        .flatten()
        .next()
}

/// The PX4 baseline's configuration for the model vehicle `vehicle` with `overrides` applied
/// and validated (errors name the parameter and its value).
pub fn px4_config(
    vehicle: &arc_core::Vehicle,
    overrides: Option<&Bound<'_, PyDict>>,
) -> PyResult<Px4Config> {
    let mut cfg = Px4Config::for_vehicle(vehicle);
    for (key, v) in checked_params(overrides, &px4_params(), "PX4")? {
        match key.as_str() {
            "land_detector" => cfg.safety.land_detector = boolean(&v, "land_detector")?,
            "mpc_thr_hover" => cfg.hover_thrust = real(&v, "mpc_thr_hover")?,
            _ => {
                if let Some(slot) = px4_slot(&mut cfg, &key) {
                    set_slot(slot, &v, &key, real)?;
                }
            }
        }
    }
    cfg.validate().map_err(param)?;
    Ok(cfg)
}

/// The configuration as a dict of the names in [`px4_params`].
pub fn px4_config_dict<'py>(py: Python<'py>, cfg: &Px4Config) -> PyResult<Bound<'py, PyDict>> {
    let d = slots_dict(py, cfg, &px4_params(), px4_slot)?;
    d.set_item("land_detector", cfg.safety.land_detector)?;
    d.set_item("mpc_thr_hover", cfg.hover_thrust)?;
    Ok(d)
}

/// Default parameters of the PX4-structured baseline for the model vehicle `vehicle`.
#[pyfunction]
#[pyo3(signature = (vehicle = None))]
pub fn px4_defaults<'py>(
    py: Python<'py>,
    #[pyo3(from_py_with = opt_vehicle)] vehicle: Option<arc_core::Vehicle>,
) -> PyResult<Bound<'py, PyDict>> {
    let v = vehicle.unwrap_or_else(arc_core::Vehicle::qball2);
    px4_config_dict(py, &Px4Config::for_vehicle(&v))
}

/// The PX4-structured baseline, one control period per call of `step`, designed on `vehicle`
/// (the vehicle it believes: its hover thrust and Θ).
#[pyclass(module = "quadarc", name = "Px4Controller")]
pub struct PyPx4Controller {
    inner: Px4Controller,
}

#[pymethods]
impl PyPx4Controller {
    #[new]
    #[pyo3(signature = (vehicle = None, **params))]
    fn new(
        #[pyo3(from_py_with = opt_vehicle)] vehicle: Option<arc_core::Vehicle>,
        params: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let v = vehicle.unwrap_or_else(arc_core::Vehicle::qball2);
        let cfg = px4_config(&v, params)?;
        Ok(Self {
            inner: Px4Controller::new(cfg).map_err(param)?,
        })
    }

    /// One control period, as `ArcController.step`, with the vertical-acceleration source the
    /// hover-thrust estimator needs: `acceleration` (3,), the mean inertial acceleration over
    /// the last period (m/s², world frame, z up); None (or NaN) freezes the estimator.
    #[pyo3(signature = (state, reference, dt, acceleration = None))]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        state: &Bound<'py, PyAny>,
        reference: &Bound<'py, PyAny>,
        #[pyo3(from_py_with = arg_dt)] dt: f64,
        acceleration: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let s = vector::<12>(state, "state")?;
        let r = reference_sample(reference)?;
        let mut m = Measurement::from_state(&s);
        if let Some(a) = acceleration {
            m.acceleration = vector::<3>(a, "acceleration")?;
        }
        let w = self.inner.step(&m, &r, dt);
        Ok(PyArray1::from_slice(py, &w))
    }

    fn reset(&mut self) {
        self.inner.reset();
    }

    #[getter]
    fn config<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        px4_config_dict(py, self.inner.config())
    }

    /// The hover thrust the velocity loop uses (normalised: mean of w²).
    #[getter]
    fn hover_thrust(&self) -> f64 {
        self.inner.status().hover_thrust
    }

    /// The last period: errors, desired tilt, the loops' setpoints, the hover-thrust estimator
    /// (estimate, variance, innovation, test ratio, measurement noise, valid, state), u, w and
    /// flags.
    #[getter]
    fn status<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let s = self.inner.status();
        let d = PyDict::new(py);
        put_law_status(
            &d,
            &s.errors,
            &s.desired_tilt,
            [&s.u, &s.u_applied, &s.w],
            s.flags,
        )?;
        d.set_item("vel_sp", s.vel_sp.to_vec())?;
        d.set_item("acc_sp", s.acc_sp.to_vec())?;
        d.set_item("thrust", s.thrust.to_vec())?;
        d.set_item("rate_sp", s.rate_sp.to_vec())?;
        d.set_item("torque", s.torque.to_vec())?;
        d.set_item("hover_thrust", s.hover_thrust)?;
        let h = &s.hte;
        let hte = PyDict::new(py);
        hte.set_item("estimate", h.hover_thrust)?;
        hte.set_item("variance", h.variance)?;
        hte.set_item("innovation", h.innovation)?;
        hte.set_item("innovation_var", h.innovation_var)?;
        hte.set_item("test_ratio", h.test_ratio)?;
        hte.set_item("accel_var", h.accel_var)?;
        hte.set_item("valid", h.valid)?;
        let state = HteState::NAMES
            .get(h.state as usize)
            .copied()
            .unwrap_or("unknown");
        hte.set_item("state", state)?;
        d.set_item("hte", hte)?;
        Ok(d)
    }

    fn __repr__(&self) -> String {
        let s = self.inner.status();
        format!(
            "Px4Controller(hover_thrust={}, hte_valid={})",
            s.hover_thrust,
            if s.hte.valid { "True" } else { "False" }
        )
    }
}
