//! Whole flights: a scenario spec (a plain dict built by python/quadarc/scenario.py) becomes
//! core types, the flight runs in Rust with the GIL released, and the logs come back as numpy
//! arrays with the metrics computed during the flight.

use numpy::ndarray::{Array1, Array2, Array3};
use numpy::IntoPyArray;
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyDictMethods, PyList};

use arc_core::control::{ArcController, PidController};
use arc_core::reference::{Profile, ReferenceGenerator, Setpoint};
use arc_core::sim::events::{Action, Event, EventList, Trigger};
use arc_core::sim::metrics::{EventMetrics, Metrics, MetricsConfig};
use arc_core::sim::{AnyController, Flight, Observer, Sample};
use arc_core::{Disturbance, Payload, Plant};

use crate::arrays::vector;
use crate::control::{arc_config, pid_config};
use crate::errors::{param, param_at, ParameterError};
use crate::vehicle::PyVehicle;

const SPEC_KEYS: [&str; 12] = [
    "vehicle",
    "dt",
    "duration",
    "substeps",
    "ground",
    "initial_state",
    "filter_bandwidth",
    "setpoints",
    "events",
    "controller",
    "metrics",
    "record_every",
];

fn unknown_keys(d: &Bound<'_, PyDict>, allowed: &[&str], what: &str) -> PyResult<()> {
    for k in d.keys() {
        let key: String = k
            .extract()
            .map_err(|_| PyTypeError::new_err(format!("{what} keys must be strings")))?;
        if !allowed.contains(&key.as_str()) {
            return Err(ParameterError::new_err(format!(
                "unknown key '{key}' in {what}; expected one of: {}",
                allowed.join(", ")
            )));
        }
    }
    Ok(())
}

fn req<'py>(d: &Bound<'py, PyDict>, key: &str, what: &str) -> PyResult<Bound<'py, PyAny>> {
    d.get_item(key)?
        .ok_or_else(|| ParameterError::new_err(format!("{what} needs '{key}'")))
}

fn f64_of(v: &Bound<'_, PyAny>, name: &str) -> PyResult<f64> {
    v.extract::<f64>()
        .map_err(|_| PyTypeError::new_err(format!("{name} must be a number")))
}

fn profile(obj: &Bound<'_, PyAny>, channel: &str) -> PyResult<Profile> {
    let (initial, changes): (f64, Vec<(String, f64, f64, f64)>) = obj.extract().map_err(|_| {
        PyTypeError::new_err(format!(
            "setpoints['{channel}'] must be (initial, [(kind, at, to, rate), ...]) with kind 'step' or 'ramp'"
        ))
    })?;
    let ctx = format!("setpoints['{channel}']");
    let mut p = Profile::constant(initial).map_err(|e| param_at(&ctx, e))?;
    for (kind, at, to, rate) in changes {
        let sp = match kind.as_str() {
            "step" => Setpoint::Step { at, to },
            "ramp" => Setpoint::Ramp { at, to, rate },
            other => {
                return Err(ParameterError::new_err(format!(
                    "{ctx}: unknown setpoint kind '{other}'; expected 'step' or 'ramp'"
                )))
            }
        };
        p.push(sp).map_err(|e| param_at(&ctx, e))?;
    }
    Ok(p)
}

fn trigger(obj: &Bound<'_, PyAny>) -> PyResult<Trigger> {
    let kind: String = obj.get_item(0)?.extract()?;
    let arg = |i: usize| -> PyResult<Bound<'_, PyAny>> { obj.get_item(i) };
    Ok(match kind.as_str() {
        "time" => Trigger::At(f64_of(&arg(1)?, "trigger time")?),
        "altitude_above" => Trigger::AltitudeAbove(f64_of(&arg(1)?, "trigger threshold")?),
        "altitude_below" => Trigger::AltitudeBelow(f64_of(&arg(1)?, "trigger threshold")?),
        "x_above" => Trigger::XAbove(f64_of(&arg(1)?, "trigger threshold")?),
        "x_below" => Trigger::XBelow(f64_of(&arg(1)?, "trigger threshold")?),
        "taut" => Trigger::Taut {
            offset: vector::<3>(&arg(1)?, "taut offset")?,
            anchor: vector::<3>(&arg(2)?, "taut anchor")?,
            length: f64_of(&arg(3)?, "taut length")?,
        },
        other => {
            return Err(ParameterError::new_err(format!(
                "unknown trigger '{other}'"
            )))
        }
    })
}

fn action(obj: &Bound<'_, PyAny>) -> PyResult<Action> {
    let kind: String = obj.get_item(0)?.extract()?;
    Ok(match kind.as_str() {
        "attach" => {
            let mass = f64_of(&obj.get_item(1)?, "payload mass")?;
            let offset = vector::<3>(&obj.get_item(2)?, "payload offset")?;
            Action::Attach(Payload::new(mass, offset).map_err(param)?)
        }
        "release" => Action::Release,
        "disturb" => Action::Disturb(Disturbance {
            force: vector::<3>(&obj.get_item(1)?, "force")?.into(),
            torque: vector::<3>(&obj.get_item(2)?, "torque")?.into(),
        }),
        "rotor_efficiency" => {
            Action::RotorEfficiency(vector::<4>(&obj.get_item(1)?, "rotor_efficiency")?)
        }
        other => {
            return Err(ParameterError::new_err(format!(
                "unknown event action '{other}'"
            )))
        }
    })
}

/// Everything a flight needs, parsed and validated.
pub struct FlightSpec {
    pub flight: Flight<AnyController>,
    pub record_every: usize,
}

pub fn parse_spec(spec: &Bound<'_, PyDict>) -> PyResult<FlightSpec> {
    unknown_keys(spec, &SPEC_KEYS, "scenario")?;
    let vehicle: PyRef<'_, PyVehicle> = req(spec, "vehicle", "scenario")?
        .extract()
        .map_err(|_| PyTypeError::new_err("scenario['vehicle'] must be a quadarc.Vehicle"))?;
    let v = vehicle.inner;
    let dt = f64_of(&req(spec, "dt", "scenario")?, "dt")?;
    let duration = f64_of(&req(spec, "duration", "scenario")?, "duration")?;
    let substeps: i64 = req(spec, "substeps", "scenario")?.extract()?;
    let substeps = u32::try_from(substeps).map_err(|_| {
        ParameterError::new_err(format!("substeps must be an integer >= 1, got {substeps}"))
    })?;
    let ground: bool = req(spec, "ground", "scenario")?.extract()?;
    let state0 = vector::<12>(&req(spec, "initial_state", "scenario")?, "initial_state")?;
    let omega = f64_of(
        &req(spec, "filter_bandwidth", "scenario")?,
        "filter_bandwidth",
    )?;
    let sp = req(spec, "setpoints", "scenario")?;
    let sp = sp
        .cast::<PyDict>()
        .map_err(|_| PyTypeError::new_err("setpoints must be a dict"))?;
    unknown_keys(sp, &["x", "y", "z", "psi"], "setpoints")?;
    let mut profiles = [Profile::constant(0.0).map_err(param)?; 4];
    for (p, ch) in profiles.iter_mut().zip(["x", "y", "z", "psi"]) {
        if let Some(obj) = sp.get_item(ch)? {
            *p = profile(&obj, ch)?;
        }
    }
    let mut plant = Plant::new(v, substeps).map_err(param)?;
    plant.set_ground(ground);
    let reference = ReferenceGenerator::new(profiles, omega, dt).map_err(param)?;
    let mut events = EventList::new();
    if let Some(evs) = spec.get_item("events")? {
        let evs = evs
            .cast::<PyList>()
            .map_err(|_| PyTypeError::new_err("events must be a list"))?;
        for (i, e) in evs.iter().enumerate() {
            let e = e
                .cast::<PyDict>()
                .map_err(|_| PyTypeError::new_err("each event must be a dict"))?;
            unknown_keys(e, &["trigger", "not_before", "action"], "event")?;
            let not_before = match e.get_item("not_before")? {
                Some(v) => f64_of(&v, "not_before")?,
                None => 0.0,
            };
            let ev = Event {
                trigger: trigger(&req(e, "trigger", "event")?)?,
                not_before,
                action: action(&req(e, "action", "event")?)?,
            };
            events
                .push(ev)
                .map_err(|err| param_at(&format!("events[{i}]"), err))?;
        }
    }
    let ctrl = req(spec, "controller", "scenario")?;
    let ctrl = ctrl
        .cast::<PyDict>()
        .map_err(|_| PyTypeError::new_err("controller must be a dict"))?;
    unknown_keys(ctrl, &["kind", "params"], "controller")?;
    let kind: String = req(ctrl, "kind", "controller")?.extract()?;
    let params = match ctrl.get_item("params")? {
        Some(p) => Some(
            p.cast_into::<PyDict>()
                .map_err(|_| PyTypeError::new_err("controller params must be a dict"))?,
        ),
        None => None,
    };
    let controller = match kind.as_str() {
        "arc" => {
            AnyController::Arc(ArcController::new(arc_config(&v, params.as_ref())?).map_err(param)?)
        }
        "pid" => {
            AnyController::Pid(PidController::new(pid_config(&v, params.as_ref())?).map_err(param)?)
        }
        other => {
            return Err(ParameterError::new_err(format!(
                "unknown controller '{other}'; expected 'arc' or 'pid'"
            )))
        }
    };
    let mut mc = MetricsConfig::default();
    if let Some(m) = spec.get_item("metrics")? {
        let m = m
            .cast::<PyDict>()
            .map_err(|_| PyTypeError::new_err("metrics must be a dict"))?;
        unknown_keys(m, &["z_band", "theta_band"], "metrics")?;
        if let Some(v) = m.get_item("z_band")? {
            mc.z_band =
                arc_core::error::positive("z_band", f64_of(&v, "z_band")?).map_err(param)?;
        }
        if let Some(v) = m.get_item("theta_band")? {
            mc.theta_band = arc_core::error::positive("theta_band", f64_of(&v, "theta_band")?)
                .map_err(param)?;
        }
    }
    let record_every: i64 = match spec.get_item("record_every")? {
        Some(v) => v.extract()?,
        None => 1,
    };
    if record_every < 1 {
        return Err(ParameterError::new_err(format!(
            "record_every must be an integer >= 1, got {record_every}"
        )));
    }
    let flight =
        Flight::new(plant, controller, reference, events, state0, duration, mc).map_err(param)?;
    Ok(FlightSpec {
        flight,
        record_every: record_every as usize,
    })
}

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
}

impl Log {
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
        Ok(d)
    }
}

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
        ("max_xy_drift", e.max_xy_drift),
        ("z_error_end", e.z_error_end),
        ("window", e.window),
    ] {
        d.set_item(k, v)?;
    }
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
    d.set_item(
        "max_abs_z_error_before_events",
        m.max_abs_z_error_before_events,
    )?;
    d.set_item("saturation_time", m.saturation_time)?;
    d.set_item("max_tilt", m.max_tilt)?;
    d.set_item("max_command", m.max_command)?;
    d.set_item("rejected_steps", m.rejected_steps)?;
    d.set_item("diverged", m.diverged)?;
    let evs = PyList::empty(py);
    for e in m.events.iter().take(m.n_events) {
        evs.append(event_dict(py, e)?)?;
    }
    d.set_item("events", evs)?;
    Ok(d)
}

/// Fly a scenario spec. With `log`, every `record_every`-th sample is returned as arrays.
#[pyfunction]
#[pyo3(signature = (spec, log = true))]
pub fn fly<'py>(
    py: Python<'py>,
    spec: &Bound<'py, PyDict>,
    log: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let FlightSpec {
        mut flight,
        record_every,
    } = parse_spec(spec)?;
    let steps = flight.total_steps() as usize;
    let (metrics, logs) = py.detach(move || {
        if log {
            let mut l = Log::new(record_every, steps);
            let m = flight.run(&mut l);
            (m, Some(l))
        } else {
            (flight.run(&mut ()), None)
        }
    });
    let out = PyDict::new(py);
    out.set_item("metrics", metrics_dict(py, &metrics)?)?;
    match logs {
        Some(l) => out.set_item("log", l.into_dict(py)?)?,
        None => out.set_item("log", py.None())?,
    }
    Ok(out)
}
