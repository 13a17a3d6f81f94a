//! The ARC and PID controllers for Python, one step at a time (for users who bring their own
//! plant), and the parsing of controller parameters shared with whole flights.

use numpy::PyArray1;
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyDictMethods};

use arc_core::control::supervisor::SafetyConfig;
use arc_core::control::{
    flags, ArcConfig, ArcController, ArcGains, OuterPidGains, PidConfig, PidController, PidGains,
    ReferenceSample,
};
use arc_core::params::{choice_index, choice_value, find, ParamInfo};
use arc_core::Measurement;

use crate::arrays::{arg_dt, boolean, fixed_rows, real, vector, vector_into};
use crate::errors::{param, param_at, ParameterError};
use crate::vehicle::opt_vehicle;

/// A configuration error; a disordered parameter box also names the two arguments that set it.
fn config_err(e: arc_core::Error) -> PyErr {
    match e {
        arc_core::Error::BoundsOrder { field, .. } if field.starts_with("theta_bounds") => {
            param_at("theta_min, theta_max", e)
        }
        _ => param(e),
    }
}

/// The public names of a table, in its order.
pub fn table_names(params: &[ParamInfo]) -> Vec<&'static str> {
    params.iter().map(|p| p.name).collect()
}

/// The names a controller accepts, in the order of its dict: the safety table,
/// `land_detector`, the law's own table, the outer loop's table, then `tail`.
fn controller_params(law: &[ParamInfo], tail: &[&'static str]) -> Vec<&'static str> {
    let mut names = table_names(SafetyConfig::PARAMS);
    names.push("land_detector");
    names.extend(law.iter().chain(OuterPidGains::PARAMS).map(|p| p.name));
    names.extend_from_slice(tail);
    names
}

/// The names `ArcController` and scenario files accept (the tables of arc-core).
pub fn arc_params() -> Vec<&'static str> {
    controller_params(ArcGains::PARAMS, &["theta_min", "theta_max", "theta0"])
}

/// The first slot found among a controller's tables (safety, the law's gains, outer loop).
fn first_slot(found: [Option<&mut [f64]>; 3]) -> Option<&mut [f64]> {
    found.into_iter().flatten().next()
}

/// The table slot named `key` of an ARC configuration (gains, outer loop, safety), if any.
fn arc_slot<'a>(c: &'a mut ArcConfig, key: &str) -> Option<&'a mut [f64]> {
    let (s, g, o) = (&mut c.safety, &mut c.gains, &mut c.outer);
    first_slot([s.param_mut(key), g.param_mut(key), o.param_mut(key)])
}

/// The table row named `key` of an ARC configuration's tables, if any.
fn arc_row(key: &str) -> Option<&'static ParamInfo> {
    find(SafetyConfig::PARAMS, key)
        .or_else(|| find(ArcGains::PARAMS, key))
        .or_else(|| find(OuterPidGains::PARAMS, key))
}

/// The names of a choice row, quoted and joined for a message.
fn quoted(names: &[&str]) -> String {
    let q: Vec<String> = names.iter().map(|n| format!("'{n}'")).collect();
    q.join(", ")
}

/// The value a choice row holds for the Python value `v`, which must be one of `names`.
fn choice(v: &Bound<'_, PyAny>, key: &str, names: &[&str]) -> PyResult<f64> {
    match v.extract::<String>() {
        Ok(name) => choice_value(names, &name).ok_or_else(|| {
            ParameterError::new_err(format!(
                "{key} must be one of {}, got '{name}'",
                quoted(names)
            ))
        }),
        Err(_) => Err(PyTypeError::new_err(format!(
            "{key} must be one of the strings {}",
            quoted(names)
        ))),
    }
}

/// Write the Python value `v` into the slot of the row `row` named `key`: a choice row by the
/// name of its choice, any other as [`set_slot`] with [`real`].
pub fn set_row(
    row: Option<&ParamInfo>,
    slot: &mut [f64],
    v: &Bound<'_, PyAny>,
    key: &str,
) -> PyResult<()> {
    match (row.and_then(|p| p.check.choices()), slot) {
        (Some(names), [x]) => *x = choice(v, key, names)?,
        (_, slot) => set_slot(slot, v, key, real)?,
    }
    Ok(())
}

/// Put the slot of the row `row` into `d` under `key`: a choice row as the name of its choice,
/// any other as [`put_slot`].
pub fn put_row(
    d: &Bound<'_, PyDict>,
    row: Option<&ParamInfo>,
    key: &str,
    slot: &[f64],
) -> PyResult<()> {
    if let (Some(names), [x]) = (row.and_then(|p| p.check.choices()), slot) {
        if let Some(name) = choice_index(names, *x).and_then(|i| names.get(i)) {
            return d.set_item(key, *name);
        }
    }
    put_slot(d, key, slot)
}

/// Write the Python value `v` into the table slot `slot` named `key`: a number for a scalar
/// (read by `scalar`), an array of the slot's length otherwise.
pub fn set_slot(
    slot: &mut [f64],
    v: &Bound<'_, PyAny>,
    key: &str,
    scalar: fn(&Bound<'_, PyAny>, &str) -> PyResult<f64>,
) -> PyResult<()> {
    match slot {
        [x] => *x = scalar(v, key)?,
        _ => vector_into(v, key, slot)?,
    }
    Ok(())
}

/// Put the table slot `slot` into `d` under `key`: a float for a scalar, a list otherwise.
pub fn put_slot(d: &Bound<'_, PyDict>, key: &str, slot: &[f64]) -> PyResult<()> {
    match slot {
        [x] => d.set_item(key, *x),
        _ => d.set_item(key, slot.to_vec()),
    }
}

/// The (name, value) pairs of a controller's overrides, every name a string among `allowed`.
pub(crate) fn checked_params<'py>(
    overrides: Option<&Bound<'py, PyDict>>,
    allowed: &[&str],
    kind: &str,
) -> PyResult<Vec<(String, Bound<'py, PyAny>)>> {
    let Some(d) = overrides else {
        return Ok(Vec::new());
    };
    let mut out = Vec::with_capacity(d.len());
    for (k, v) in d.iter() {
        let key: String = k
            .extract()
            .map_err(|_| PyTypeError::new_err("controller parameter names must be strings"))?;
        if !allowed.contains(&key.as_str()) {
            return Err(PyTypeError::new_err(format!(
                "unknown {kind} parameter '{key}'; expected one of: {}",
                allowed.join(", ")
            )));
        }
        out.push((key, v));
    }
    Ok(out)
}

/// The ARC configuration for `vehicle` with `overrides` (name → value) applied and validated.
pub fn arc_config(
    vehicle: &arc_core::Vehicle,
    overrides: Option<&Bound<'_, PyDict>>,
) -> PyResult<ArcConfig> {
    let mut cfg = ArcConfig::for_vehicle(vehicle);
    for (key, v) in checked_params(overrides, &arc_params(), "ARC")? {
        match key.as_str() {
            "theta_min" => cfg.theta_min = vector::<4>(&v, "theta_min")?,
            "theta_max" => cfg.theta_max = vector::<4>(&v, "theta_max")?,
            "theta0" => cfg.theta0 = vector::<4>(&v, "theta0")?,
            "land_detector" => cfg.safety.land_detector = boolean(&v, "land_detector")?,
            _ => {
                if let Some(slot) = arc_slot(&mut cfg, &key) {
                    set_row(arc_row(&key), slot, &v, &key)?;
                }
            }
        }
    }
    cfg.validate().map_err(config_err)?;
    Ok(cfg)
}

/// The names the PID baseline accepts.
pub fn pid_params() -> Vec<&'static str> {
    controller_params(PidGains::PARAMS, &[])
}

/// The table slot named `key` of a PID configuration (gains, outer loop, safety), if any.
fn pid_slot<'a>(c: &'a mut PidConfig, key: &str) -> Option<&'a mut [f64]> {
    let (s, g, o) = (&mut c.safety, &mut c.gains, &mut c.outer);
    first_slot([s.param_mut(key), g.param_mut(key), o.param_mut(key)])
}

/// The PID configuration for `vehicle` with `overrides` applied and validated.
pub fn pid_config(
    vehicle: &arc_core::Vehicle,
    overrides: Option<&Bound<'_, PyDict>>,
) -> PyResult<PidConfig> {
    let mut cfg = PidConfig::for_vehicle(vehicle);
    for (key, v) in checked_params(overrides, &pid_params(), "PID")? {
        if key == "land_detector" {
            cfg.safety.land_detector = boolean(&v, "land_detector")?;
            continue;
        }
        if let Some(slot) = pid_slot(&mut cfg, &key) {
            set_slot(slot, &v, &key, real)?;
        }
    }
    cfg.validate().map_err(param)?;
    Ok(cfg)
}

/// A dict of every name in `names` that `slot` finds in `cfg`, as [`put_slot`] writes it.
pub(crate) fn slots_dict<'py, C: Copy>(
    py: Python<'py>,
    cfg: &C,
    names: &[&'static str],
    slot: for<'a> fn(&'a mut C, &str) -> Option<&'a mut [f64]>,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let mut c = *cfg;
    for k in names {
        if let Some(v) = slot(&mut c, k) {
            put_slot(&d, k, v)?;
        }
    }
    Ok(d)
}

/// The PID configuration as a dict.
pub fn pid_config_dict<'py>(py: Python<'py>, cfg: &PidConfig) -> PyResult<Bound<'py, PyDict>> {
    let d = slots_dict(py, cfg, &pid_params(), pid_slot)?;
    d.set_item("land_detector", cfg.safety.land_detector)?;
    Ok(d)
}

/// Default parameters of the cascaded PID baseline for `vehicle`.
#[pyfunction]
#[pyo3(signature = (vehicle = None))]
pub fn pid_defaults<'py>(
    py: Python<'py>,
    #[pyo3(from_py_with = opt_vehicle)] vehicle: Option<arc_core::Vehicle>,
) -> PyResult<Bound<'py, PyDict>> {
    let v = vehicle.unwrap_or_else(arc_core::Vehicle::qball2);
    pid_config_dict(py, &PidConfig::for_vehicle(&v))
}

/// The configuration as a dict of the names in [`arc_params`].
pub fn config_dict<'py>(py: Python<'py>, cfg: &ArcConfig) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let mut c = *cfg;
    for k in arc_params() {
        if let Some(v) = arc_slot(&mut c, k) {
            put_row(&d, arc_row(k), k, v)?;
        }
    }
    d.set_item("land_detector", cfg.safety.land_detector)?;
    d.set_item("theta_min", cfg.theta_min.to_vec())?;
    d.set_item("theta_max", cfg.theta_max.to_vec())?;
    d.set_item("theta0", cfg.theta0.to_vec())?;
    Ok(d)
}

/// A reference sample from a (4, 4) array: rows x, y, z, ψ; columns value and three derivatives.
pub fn reference_sample(obj: &Bound<'_, PyAny>) -> PyResult<ReferenceSample> {
    let [x, y, z, psi] = fixed_rows::<4, 4>(
        obj,
        "reference",
        " (rows x, y, z, psi; columns value and 3 derivatives)",
    )?;
    Ok(ReferenceSample { x, y, z, psi })
}

/// The adaptive robust controller of the paper, one control period per call of `step`.
#[pyclass(module = "quadarc", name = "ArcController")]
pub struct PyArcController {
    inner: ArcController,
}

#[pymethods]
impl PyArcController {
    #[new]
    #[pyo3(signature = (vehicle = None, **params))]
    fn new(
        #[pyo3(from_py_with = opt_vehicle)] vehicle: Option<arc_core::Vehicle>,
        params: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let v = vehicle.unwrap_or_else(arc_core::Vehicle::qball2);
        let cfg = arc_config(&v, params)?;
        Ok(Self {
            inner: ArcController::new(cfg).map_err(param)?,
        })
    }

    /// One control period: state (12,) in the plant layout, reference (4, 4), dt (s) → w (4,).
    ///
    /// Wrong types and shapes are errors. Bad values (a non-finite state or reference, dt not
    /// finite and > 0, a roll at the Euler singularity) are what a flight controller meets at
    /// run time: they get the controller's documented safe behaviour instead, and the status's
    /// flags say what it did.
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        state: &Bound<'py, PyAny>,
        reference: &Bound<'py, PyAny>,
        #[pyo3(from_py_with = arg_dt)] dt: f64,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let s = vector::<12>(state, "state")?;
        let r = reference_sample(reference)?;
        let w = self.inner.step(&Measurement::from_state(&s), &r, dt);
        Ok(PyArray1::from_slice(py, &w))
    }

    fn reset(&mut self) {
        self.inner.reset();
    }

    #[getter]
    fn theta_hat(&self) -> [f64; 4] {
        self.inner.theta_hat()
    }

    #[getter]
    fn config<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        config_dict(py, self.inner.config())
    }

    /// The last period: θ̂, error variables, desired tilt, α and α̇, terms, u, w and flags.
    #[getter]
    fn status<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let s = self.inner.status();
        let d = PyDict::new(py);
        d.set_item("theta_hat", s.theta_hat.to_vec())?;
        let e = &s.errors;
        let errs = PyDict::new(py);
        for (k, v) in [
            ("e1", e.e1),
            ("e2", e.e2),
            ("e5", e.e5),
            ("e6", e.e6),
            ("e9", e.e9),
            ("e10", e.e10),
            ("e11", e.e11),
            ("e12", e.e12),
        ] {
            errs.set_item(k, v)?;
        }
        errs.set_item("position", e.position.to_vec())?;
        d.set_item("errors", errs)?;
        d.set_item("desired_tilt", s.desired_tilt.to_vec())?;
        d.set_item("desired_tilt_rate", s.desired_tilt_rate.to_vec())?;
        d.set_item("alpha", s.alpha.to_vec())?;
        d.set_item("alpha_dot", s.alpha_dot.to_vec())?;
        let terms: Vec<(f64, f64, f64)> = s
            .terms
            .iter()
            .map(|t| (t.model, t.stabilizing, t.robust))
            .collect();
        d.set_item("terms", terms)?;
        d.set_item("u", s.u.to_vec())?;
        d.set_item("u_applied", s.u_applied.to_vec())?;
        d.set_item("w", s.w.to_vec())?;
        d.set_item("flags", flag_names(s.flags))?;
        Ok(d)
    }

    fn __repr__(&self) -> String {
        let t = self.inner.theta_hat();
        format!(
            "ArcController(theta_hat=[{}, {}, {}, {}])",
            t[0], t[1], t[2], t[3]
        )
    }
}

/// The cascaded PID baseline, one control period per call of `step`, designed on `vehicle`
/// (the vehicle it believes: its nominal Θ and gravity feed-forward).
#[pyclass(module = "quadarc", name = "PidController")]
pub struct PyPidController {
    inner: PidController,
}

#[pymethods]
impl PyPidController {
    #[new]
    #[pyo3(signature = (vehicle = None, **params))]
    fn new(
        #[pyo3(from_py_with = opt_vehicle)] vehicle: Option<arc_core::Vehicle>,
        params: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let v = vehicle.unwrap_or_else(arc_core::Vehicle::qball2);
        let cfg = pid_config(&v, params)?;
        Ok(Self {
            inner: PidController::new(cfg).map_err(param)?,
        })
    }

    /// One control period, as `ArcController.step`: state (12,), reference (4, 4), dt → w (4,).
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        state: &Bound<'py, PyAny>,
        reference: &Bound<'py, PyAny>,
        #[pyo3(from_py_with = arg_dt)] dt: f64,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let s = vector::<12>(state, "state")?;
        let r = reference_sample(reference)?;
        let w = self.inner.step(&Measurement::from_state(&s), &r, dt);
        Ok(PyArray1::from_slice(py, &w))
    }

    fn reset(&mut self) {
        self.inner.reset();
    }

    #[getter]
    fn config<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        pid_config_dict(py, self.inner.config())
    }

    /// The last period: errors, desired tilt, u asked for and realised, w and flags.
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
        Ok(d)
    }

    fn __repr__(&self) -> String {
        let [t1, t2, t3, t4] = self.inner.config().theta_nominal;
        format!("PidController(theta_nominal=[{t1}, {t2}, {t3}, {t4}])")
    }
}

/// The entries a baseline's status shares: errors, desired tilt, u asked for and realised, w
/// (`uuw`, in that order) and the flags by name.
pub(crate) fn put_law_status(
    d: &Bound<'_, PyDict>,
    errors: &[f64],
    desired_tilt: &[f64],
    uuw: [&[f64; 4]; 3],
    flags: u32,
) -> PyResult<()> {
    d.set_item("errors", errors.to_vec())?;
    d.set_item("desired_tilt", desired_tilt.to_vec())?;
    for (k, v) in ["u", "u_applied", "w"].into_iter().zip(uuw) {
        d.set_item(k, v.to_vec())?;
    }
    d.set_item("flags", flag_names(flags))
}

/// The public names of the flags set in `bits`, in the core's table order.
fn flag_names(bits: u32) -> Vec<&'static str> {
    flags::ALL
        .iter()
        .filter(|f| bits & f.bit != 0)
        .map(|f| f.name)
        .collect()
}

/// Default ARC parameters for `vehicle` (Table I, triple-pole outer PID, ±20 % box).
#[pyfunction]
#[pyo3(signature = (vehicle = None))]
pub fn arc_defaults<'py>(
    py: Python<'py>,
    #[pyo3(from_py_with = opt_vehicle)] vehicle: Option<arc_core::Vehicle>,
) -> PyResult<Bound<'py, PyDict>> {
    let v = vehicle.unwrap_or_else(arc_core::Vehicle::qball2);
    config_dict(py, &ArcConfig::for_vehicle(&v))
}
