//! Vehicle and Payload as frozen Python classes.

use numpy::PyArray2;
use pyo3::prelude::*;

use crate::arrays::{matrix3, vector};
use crate::errors::param;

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
        mass: f64,
        inertia: &Bound<'_, PyAny>,
        ct: f64,
        cq: f64,
        arm: f64,
        g: f64,
    ) -> PyResult<Self> {
        let i = matrix3(inertia, "inertia")?;
        Ok(Self {
            inner: arc_core::Vehicle::new(mass, i, ct, cq, arm, g).map_err(param)?,
        })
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
        mass: Option<f64>,
        inertia: Option<&Bound<'_, PyAny>>,
        ct: Option<f64>,
        cq: Option<f64>,
        arm: Option<f64>,
        g: Option<f64>,
    ) -> PyResult<Self> {
        let v = &self.inner;
        let i = match inertia {
            Some(obj) => matrix3(obj, "inertia")?,
            None => v.inertia(),
        };
        Ok(Self {
            inner: arc_core::Vehicle::new(
                mass.unwrap_or(v.mass()),
                i,
                ct.unwrap_or(v.ct()),
                cq.unwrap_or(v.cq()),
                arm.unwrap_or(v.arm()),
                g.unwrap_or(v.g()),
            )
            .map_err(param)?,
        })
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
    fn new(mass: f64, offset: Option<&Bound<'_, PyAny>>) -> PyResult<Self> {
        let off = match offset {
            Some(o) => vector::<3>(o, "offset")?,
            None => [0.0; 3],
        };
        Ok(Self {
            inner: arc_core::Payload::new(mass, off).map_err(param)?,
        })
    }
    #[getter]
    fn mass(&self) -> f64 {
        self.inner.mass()
    }
    #[getter]
    fn offset(&self) -> [f64; 3] {
        self.inner.offset()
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
