//! Vehicle and Payload as frozen Python classes.

use numpy::PyArray2;
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

use crate::arrays::{
    arg_arm, arg_cq, arg_ct, arg_g, arg_mass, matrix3, opt_arm, opt_cq, opt_ct, opt_g, opt_mass,
    real, type_name, vector,
};
use crate::errors::{param, ParameterError};

/// A `quadarc.Vehicle` argument called `name`, copied out; a TypeError naming it otherwise.
pub fn vehicle_named(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<arc_core::Vehicle> {
    match obj.cast::<PyVehicle>() {
        Ok(v) => Ok(v.get().inner),
        Err(_) => Err(PyTypeError::new_err(format!(
            "{name} must be a quadarc.Vehicle, got {}",
            type_name(obj)
        ))),
    }
}

/// The `vehicle` argument (for `#[pyo3(from_py_with = ...)]`).
pub fn arg_vehicle(obj: &Bound<'_, PyAny>) -> PyResult<arc_core::Vehicle> {
    vehicle_named(obj, "vehicle")
}

/// The optional `vehicle` argument: None or a Vehicle.
pub fn opt_vehicle(obj: &Bound<'_, PyAny>) -> PyResult<Option<arc_core::Vehicle>> {
    if obj.is_none() {
        Ok(None)
    } else {
        vehicle_named(obj, "vehicle").map(Some)
    }
}

/// The `payload` argument.
pub fn arg_payload(obj: &Bound<'_, PyAny>) -> PyResult<arc_core::Payload> {
    match obj.cast::<PyPayload>() {
        Ok(p) => Ok(p.get().inner),
        Err(_) => Err(PyTypeError::new_err(format!(
            "payload must be a quadarc.Payload, got {}",
            type_name(obj)
        ))),
    }
}

/// arc-core checks each parameter alone; their ratios must be usable too: Θ of the design
/// model (cT/m, cT d/Ixx, cT d/Iyy, cQ/Izz) finite and > 0, and the hover command finite, or
/// every controller and plant built from the vehicle computes with infinities or zeros.
fn checked(v: arc_core::Vehicle) -> PyResult<PyVehicle> {
    let theta = v.theta();
    if !theta.iter().all(|t| t.is_finite() && *t > 0.0) || !v.hover_w2().is_finite() {
        return Err(ParameterError::new_err(format!(
            "mass, inertia, ct, cq, arm, g: the design model's Θ = [cT/m, cT d/Ixx, cT d/Iyy, cQ/Izz] \
             must be finite and > 0 and the hover command m g / (4 cT) finite, got Θ = {theta:?}, \
             m g / (4 cT) = {:?}",
            v.hover_w2()
        )));
    }
    Ok(PyVehicle { inner: v })
}

/// What `__reduce__` returns to rebuild through `copyreg.__newobj_ex__`: the function and its
/// (class, args, kwargs).
type NewObjEx<'py> = (
    Bound<'py, PyAny>,
    (Bound<'py, PyAny>, Bound<'py, PyTuple>, Bound<'py, PyDict>),
);

/// Physical parameters of a plus-configuration quadrotor (validated on construction).
#[pyclass(module = "quadarc", name = "Vehicle", frozen, eq)]
#[derive(Clone, Copy, PartialEq)]
pub struct PyVehicle {
    pub inner: arc_core::Vehicle,
}

#[pymethods]
impl PyVehicle {
    #[new]
    #[pyo3(signature = (*, mass, inertia, ct, cq, arm, g = 9.81))]
    fn new(
        #[pyo3(from_py_with = arg_mass)] mass: f64,
        inertia: &Bound<'_, PyAny>,
        #[pyo3(from_py_with = arg_ct)] ct: f64,
        #[pyo3(from_py_with = arg_cq)] cq: f64,
        #[pyo3(from_py_with = arg_arm)] arm: f64,
        #[pyo3(from_py_with = arg_g)] g: f64,
    ) -> PyResult<Self> {
        let i = matrix3(inertia, "inertia")?;
        checked(arc_core::Vehicle::new(mass, i, ct, cq, arm, g).map_err(param)?)
    }

    /// The QBall2 of the paper's Section IV.
    #[staticmethod]
    fn qball2() -> Self {
        Self {
            inner: arc_core::Vehicle::qball2(),
        }
    }

    /// A copy with some parameters changed (keyword arguments as in the constructor).
    #[pyo3(signature = (*, mass = None, inertia = None, ct = None, cq = None, arm = None, g = None))]
    fn replace(
        &self,
        #[pyo3(from_py_with = opt_mass)] mass: Option<f64>,
        inertia: Option<&Bound<'_, PyAny>>,
        #[pyo3(from_py_with = opt_ct)] ct: Option<f64>,
        #[pyo3(from_py_with = opt_cq)] cq: Option<f64>,
        #[pyo3(from_py_with = opt_arm)] arm: Option<f64>,
        #[pyo3(from_py_with = opt_g)] g: Option<f64>,
    ) -> PyResult<Self> {
        let v = &self.inner;
        let i = match inertia {
            Some(obj) if !obj.is_none() => matrix3(obj, "inertia")?,
            _ => v.inertia(),
        };
        checked(
            arc_core::Vehicle::new(
                mass.unwrap_or(v.mass()),
                i,
                ct.unwrap_or(v.ct()),
                cq.unwrap_or(v.cq()),
                arm.unwrap_or(v.arm()),
                g.unwrap_or(v.g()),
            )
            .map_err(param)?,
        )
    }

    #[getter]
    fn mass(&self) -> f64 {
        self.inner.mass()
    }
    #[getter]
    fn inertia<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let m = self.inner.inertia();
        let rows: Vec<Vec<f64>> = (0..3)
            .map(|i| (0..3).map(|j| m[(i, j)]).collect())
            .collect();
        #[allow(clippy::expect_used)] // 3×3 rows of equal length cannot fail
        PyArray2::from_vec2(py, &rows).expect("3x3")
    }
    #[getter]
    fn ct(&self) -> f64 {
        self.inner.ct()
    }
    #[getter]
    fn cq(&self) -> f64 {
        self.inner.cq()
    }
    #[getter]
    fn arm(&self) -> f64 {
        self.inner.arm()
    }
    #[getter]
    fn g(&self) -> f64 {
        self.inner.g()
    }
    /// Θ = [cT/m, cT d/Ixx, cT d/Iyy, cQ/Izz] of the design model (eq. 13).
    #[getter]
    fn theta(&self) -> [f64; 4] {
        self.inner.theta()
    }
    /// (θ_min, θ_max): the paper's ±20 % box on numerator and denominator.
    #[getter]
    fn theta_bounds(&self) -> ([f64; 4], [f64; 4]) {
        self.inner.theta_bounds()
    }

    /// Pickling (process pools, copy): the constructor's keyword arguments as plain floats,
    /// rebuilt through `copyreg.__newobj_ex__`, so that every pickle protocol works and the copy
    /// is validated like any new Vehicle (and equal to this one: the same inputs give the same
    /// bits).
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<NewObjEx<'py>> {
        let py = slf.py();
        let v = slf.get().inner;
        let m = v.inertia();
        let inertia: Vec<Vec<f64>> = (0..3)
            .map(|i| (0..3).map(|j| m[(i, j)]).collect())
            .collect();
        let kwargs = PyDict::new(py);
        kwargs.set_item("mass", v.mass())?;
        kwargs.set_item("inertia", inertia)?;
        kwargs.set_item("ct", v.ct())?;
        kwargs.set_item("cq", v.cq())?;
        kwargs.set_item("arm", v.arm())?;
        kwargs.set_item("g", v.g())?;
        let newobj = py.import("copyreg")?.getattr("__newobj_ex__")?;
        Ok((
            newobj,
            (slf.get_type().into_any(), PyTuple::empty(py), kwargs),
        ))
    }

    fn __repr__(&self) -> String {
        let v = &self.inner;
        let i = v.inertia();
        format!(
            "Vehicle(mass={}, inertia=[[{}, {}, {}], [{}, {}, {}], [{}, {}, {}]], ct={}, cq={}, arm={}, g={})",
            v.mass(),
            i.m11, i.m12, i.m13, i.m21, i.m22, i.m23, i.m31, i.m32, i.m33,
            v.ct(),
            v.cq(),
            v.arm(),
            v.g()
        )
    }
}

/// A point mass rigidly fixed at a body-frame offset from the vehicle's centre of mass.
#[pyclass(module = "quadarc", name = "Payload", frozen, eq)]
#[derive(Clone, Copy, PartialEq)]
pub struct PyPayload {
    pub inner: arc_core::Payload,
}

#[pymethods]
impl PyPayload {
    #[new]
    #[pyo3(signature = (mass, offset = None))]
    fn new(mass: &Bound<'_, PyAny>, offset: Option<&Bound<'_, PyAny>>) -> PyResult<Self> {
        let mass = real(mass, "mass")?;
        let off = match offset {
            Some(o) if !o.is_none() => vector::<3>(o, "offset")?,
            _ => [0.0; 3],
        };
        let inner = arc_core::Payload::new(mass, off).map_err(param)?;
        // arc-core checks mass and offset one by one; the point mass's inertia m (|r|² I − r rᵀ)
        // must be finite too, or a plant carrying it has a NaN inertia (Plant.attach checks the
        // rest against its vehicle).
        if !inner.inertia().iter().all(|v| v.is_finite()) {
            return Err(ParameterError::new_err(format!(
                "offset: a payload of mass {mass:?} kg at offset {off:?} m has a non-finite inertia m |offset|²"
            )));
        }
        Ok(Self { inner })
    }
    #[getter]
    fn mass(&self) -> f64 {
        self.inner.mass()
    }
    #[getter]
    fn offset(&self) -> [f64; 3] {
        self.inner.offset()
    }
    /// Pickling: `Payload(mass, offset)` with plain floats.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> (Bound<'py, PyAny>, (f64, [f64; 3])) {
        let p = slf.get().inner;
        (slf.get_type().into_any(), (p.mass(), p.offset()))
    }

    fn __repr__(&self) -> String {
        let o = self.inner.offset();
        format!(
            "Payload(mass={}, offset=({}, {}, {}))",
            self.inner.mass(),
            o[0],
            o[1],
            o[2]
        )
    }
}
