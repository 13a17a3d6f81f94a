//! The nonlinear plant for Python: one derivative, one RK4 step, or a whole command sequence
//! integrated in Rust with the GIL released.

use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;

use crate::arrays::{
    arg_dt, arg_ground, arg_substeps, room_for, rows, to_numpy_rows, vector, vector_or_rows,
};
use crate::errors::{param, param_at, ParameterError};
use crate::vehicle::{arg_payload, arg_vehicle, PyPayload, PyVehicle};

/// Every element of `s` finite, or a ParameterError naming `name`.
fn finite_all(s: &[f64], name: &'static str) -> PyResult<()> {
    for v in s {
        arc_core::error::finite(name, *v).map_err(param)?;
    }
    Ok(())
}

/// The quadrotor plant: rigid body, rotors, payload, floor, fixed-step RK4.
#[pyclass(module = "quadarc", name = "Plant")]
pub struct PyPlant {
    pub inner: arc_core::Plant,
}

#[pymethods]
impl PyPlant {
    #[new]
    #[pyo3(signature = (vehicle, substeps = 1, ground = true))]
    fn new(
        #[pyo3(from_py_with = arg_vehicle)] vehicle: arc_core::Vehicle,
        #[pyo3(from_py_with = arg_substeps)] substeps: u32,
        #[pyo3(from_py_with = arg_ground)] ground: bool,
    ) -> PyResult<Self> {
        let mut p = arc_core::Plant::new(vehicle, substeps).map_err(param)?;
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

    /// Attach (or replace) the payload; refused (the plant unchanged) if the vehicle with it
    /// would have a non-finite mass, inertia or payload weight.
    fn attach(
        &mut self,
        #[pyo3(from_py_with = arg_payload)] payload: arc_core::Payload,
    ) -> PyResult<()> {
        let before = self.inner;
        self.inner.attach(payload);
        let g = self.inner.vehicle().g();
        let weight_moment =
            payload.offset().iter().map(|r| r.abs()).sum::<f64>() * payload.mass() * g;
        let ok = self.inner.payload() == Some(payload)
            && self.inner.total_mass().is_finite()
            && self.inner.total_inertia().iter().all(|v| v.is_finite())
            && self.inner.theta_true().iter().all(|v| v.is_finite())
            && weight_moment.is_finite();
        if !ok {
            self.inner = before;
            return Err(ParameterError::new_err(format!(
                "payload: a payload of mass {:?} kg at offset {:?} m gives this vehicle a non-finite mass, inertia or weight moment",
                payload.mass(),
                payload.offset()
            )));
        }
        Ok(())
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
            .filter(|f| !f.is_none())
            .map(|f| vector::<3>(f, "force"))
            .transpose()?
            .unwrap_or([0.0; 3]);
        let t = torque
            .filter(|t| !t.is_none())
            .map(|t| vector::<3>(t, "torque"))
            .transpose()?
            .unwrap_or([0.0; 3]);
        finite_all(&f, "force")?;
        finite_all(&t, "torque")?;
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
        #[pyo3(from_py_with = arg_dt)] dt: f64,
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
        #[pyo3(from_py_with = arg_dt)] dt: f64,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let s0 = vector::<12>(state0, "state0")?;
        let ws = rows::<4>(w_sequence, "w_sequence")?;
        // Validate everything before the loop so that it cannot fail half-way.
        finite_all(&s0, "state0")?;
        arc_core::error::positive("dt", dt).map_err(param)?;
        for (k, w) in ws.iter().enumerate() {
            arc_core::plant::rotors::clip_commands(w)
                .map_err(|e| param_at(&format!("w_sequence[{k}]"), e))?;
        }
        let mut out: Vec<[f64; 12]> = room_for(ws.len().saturating_add(1), "w_sequence", 12)?;
        let plant = self.inner;
        let out = py.detach(move || {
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
        .map(arc_core::kinematics::to_paper_state)
        .collect();
    if two_d {
        Ok(to_numpy_rows(py, out)?.into_any())
    } else {
        Ok(PyArray1::from_slice(py, out.first().map(|r| &r[..]).unwrap_or(&[])).into_any())
    }
}

/// Rotor command w_i = sqrt(m g / (4 cT)) at which `vehicle` hovers.
#[pyfunction]
pub fn hover_command(#[pyo3(from_py_with = arg_vehicle)] vehicle: arc_core::Vehicle) -> f64 {
    vehicle.hover_w2().sqrt()
}
