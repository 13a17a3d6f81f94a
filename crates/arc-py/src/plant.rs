//! The nonlinear plant for Python: one derivative, one RK4 step, or a whole command sequence
//! integrated in Rust with the GIL released.

use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;

use crate::arrays::{rows, to_numpy_rows, vector, vector_or_rows};
use crate::errors::{param, param_at};
use crate::vehicle::{PyPayload, PyVehicle};

/// The quadrotor plant: rigid body, rotors, payload, floor, fixed-step RK4.
#[pyclass(module = "quadarc", name = "Plant")]
pub struct PyPlant {
    pub inner: arc_core::Plant,
}

#[pymethods]
impl PyPlant {
    #[new]
    #[pyo3(signature = (vehicle, substeps = 1, ground = true))]
    fn new(vehicle: &PyVehicle, substeps: i64, ground: bool) -> PyResult<Self> {
        let n = u32::try_from(substeps).map_err(|_| {
            crate::errors::ParameterError::new_err(format!(
                "substeps must be an integer >= 1, got {substeps}"
            ))
        })?;
        let mut p = arc_core::Plant::new(vehicle.inner, n).map_err(param)?;
        p.set_ground(ground);
        Ok(Self { inner: p })
    }

    #[getter]
    fn vehicle(&self) -> PyVehicle {
        PyVehicle {
            inner: *self.inner.vehicle(),
        }
    }
    #[getter]
    fn substeps(&self) -> u32 {
        self.inner.substeps()
    }
    #[getter]
    fn ground(&self) -> bool {
        self.inner.ground()
    }
    #[getter]
    fn payload(&self) -> Option<PyPayload> {
        self.inner.payload().map(|p| PyPayload { inner: p })
    }
    #[getter]
    fn total_mass(&self) -> f64 {
        self.inner.total_mass()
    }
    #[getter]
    fn theta_true(&self) -> [f64; 4] {
        self.inner.theta_true()
    }

    fn attach(&mut self, payload: &PyPayload) {
        self.inner.attach(payload.inner);
    }
    fn release(&mut self) {
        self.inner.release();
    }

    /// Set a constant external force (inertial, N) and torque (body, N m).
    #[pyo3(signature = (force = None, torque = None))]
    fn set_disturbance(
        &mut self,
        force: Option<&Bound<'_, PyAny>>,
        torque: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<()> {
        let f = force
            .map(|f| vector::<3>(f, "force"))
            .transpose()?
            .unwrap_or([0.0; 3]);
        let t = torque
            .map(|t| vector::<3>(t, "torque"))
            .transpose()?
            .unwrap_or([0.0; 3]);
        self.inner
            .set_disturbance(arc_core::Disturbance {
                force: f.into(),
                torque: t.into(),
            })
            .map_err(param)
    }

    fn derivative<'py>(
        &self,
        py: Python<'py>,
        state: &Bound<'py, PyAny>,
        w: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let s = vector::<12>(state, "state")?;
        let w = vector::<4>(w, "w")?;
        let d = self.inner.derivative(&s, &w).map_err(param)?;
        Ok(PyArray1::from_slice(py, &d))
    }

    fn step<'py>(
        &self,
        py: Python<'py>,
        state: &Bound<'py, PyAny>,
        w: &Bound<'py, PyAny>,
        dt: f64,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let s = vector::<12>(state, "state")?;
        let w = vector::<4>(w, "w")?;
        let s1 = self.inner.step(&s, &w, dt).map_err(param)?;
        Ok(PyArray1::from_slice(py, &s1))
    }

    fn simulate<'py>(
        &self,
        py: Python<'py>,
        state0: &Bound<'py, PyAny>,
        w_sequence: &Bound<'py, PyAny>,
        dt: f64,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let s0 = vector::<12>(state0, "state0")?;
        let ws = rows::<4>(w_sequence, "w_sequence")?;
        // Validate everything before the loop so that it cannot fail half-way.
        self.inner.step(&s0, &[0.0; 4], dt).map_err(param)?;
        for (k, w) in ws.iter().enumerate() {
            arc_core::plant::rotors::clip_commands(w)
                .map_err(|e| param_at(&format!("w_sequence[{k}]"), e))?;
        }
        let plant = self.inner;
        let out = py.detach(move || {
            let mut out = Vec::with_capacity(ws.len() + 1);
            let mut s = s0;
            out.push(s);
            for w in &ws {
                // Inputs were validated above; a state that turns non-finite stops the record.
                match plant.step(&s, w, dt) {
                    Ok(next) => s = next,
                    Err(_) => s = [f64::NAN; 12],
                }
                out.push(s);
            }
            out
        });
        to_numpy_rows(py, out)
    }

    fn __repr__(&self) -> String {
        format!(
            "Plant(vehicle=Vehicle(mass={}, ...), substeps={}, ground={}, payload={})",
            self.inner.vehicle().mass(),
            self.inner.substeps(),
            if self.inner.ground() { "True" } else { "False" },
            match self.inner.payload() {
                Some(p) => format!("Payload(mass={})", p.mass()),
                None => "None".into(),
            }
        )
    }
}

/// The paper's eq. (1) ordering with Euler-angle rates, for one state or an (n, 12) array.
#[pyfunction]
pub fn to_paper_state<'py>(
    py: Python<'py>,
    state: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyAny>> {
    let (rs, two_d) = vector_or_rows::<12>(state, "state")?;
    let out: Vec<[f64; 12]> = rs
        .iter()
        .map(arc_core::plant::kinematics::to_paper_state)
        .collect();
    if two_d {
        Ok(to_numpy_rows(py, out)?.into_any())
    } else {
        Ok(PyArray1::from_slice(py, out.first().map(|r| &r[..]).unwrap_or(&[])).into_any())
    }
}

/// Rotor command w_i = sqrt(m g / (4 cT)) at which `vehicle` hovers.
#[pyfunction]
pub fn hover_command(vehicle: &PyVehicle) -> f64 {
    vehicle.inner.hover_w2().sqrt()
}
