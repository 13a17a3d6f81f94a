//! Whole flights: a scenario spec (a plain dict built by python/quadarc/scenario.py) becomes
//! core types, the flight runs in Rust with the GIL released, and the logs come back as numpy
//! arrays with the metrics computed during the flight.

use numpy::ndarray::{Array1, Array2, Array3};
use numpy::IntoPyArray;
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyDictMethods, PyList};

use arc_core::control::{ArcController, PidController};
use arc_core::params::find;
use arc_core::plant::actuator::{RotorLag, DEFAULT_IDLE, DEFAULT_TIME_CONSTANT};
use arc_core::plant::wind::{Dryden, Gust, Wind, WindConfig, MAX_GUSTS};
use arc_core::reference::{Profile, ReferenceGenerator, Setpoint};
use arc_core::sensing::attitude::KfConfig;
use arc_core::sensing::translational::EstimatorConfig;
use arc_core::sensing::{SensingConfig, SensorSuite, MAX_DROPOUTS};
use arc_core::sim::events::{Action, Event, EventList, Trigger};
use arc_core::sim::metrics::{EventMetrics, Metrics, MetricsConfig};
use arc_core::sim::outcome::OutcomeLimits;
use arc_core::sim::{AnyController, Flight, Observer, Sample};
use arc_core::{Disturbance, Payload, Plant};

use crate::arrays::vector;
use crate::control::{arc_config, pid_config, put_slot, set_slot, table_names};
use crate::errors::{param, param_at, ParameterError};
use crate::vehicle::PyVehicle;

const SPEC_KEYS: [&str; 16] = [
    "wind",
    "seed",
    "sensing",
    "rotor_lag",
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
    if v.is_instance_of::<PyBool>() {
        return Err(PyTypeError::new_err(format!(
            "{name} must be a number, got a bool"
        )));
    }
    v.extract::<f64>()
        .map_err(|_| PyTypeError::new_err(format!("{name} must be a number")))
}

fn int_of(v: &Bound<'_, PyAny>, name: &str) -> PyResult<i64> {
    if v.is_instance_of::<PyBool>() {
        return Err(PyTypeError::new_err(format!(
            "{name} must be an integer, got a bool"
        )));
    }
    v.extract::<i64>().map_err(|_| {
        ParameterError::new_err(format!("{name} must be an integer in [-2**63, 2**63)"))
    })
}

fn str_of(v: &Bound<'_, PyAny>, name: &str) -> PyResult<String> {
    v.extract::<String>()
        .map_err(|_| PyTypeError::new_err(format!("{name} must be a string")))
}

/// Item `i` of an event's tuple, or an error naming the tuple and saying how long it must be.
fn item<'py>(
    obj: &Bound<'py, PyAny>,
    i: usize,
    what: &str,
    need: usize,
) -> PyResult<Bound<'py, PyAny>> {
    obj.get_item(i).map_err(|_| {
        ParameterError::new_err(format!(
            "{what} must be a tuple of {need} items (kind first)"
        ))
    })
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
    let kind = str_of(&item(obj, 0, "event trigger", 2)?, "event trigger kind")?;
    let need = if kind == "taut" { 4 } else { 2 };
    let arg = |i: usize| -> PyResult<Bound<'_, PyAny>> { item(obj, i, "event trigger", need) };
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
    let kind = str_of(&item(obj, 0, "event action", 1)?, "event action kind")?;
    let need = match kind.as_str() {
        "attach" | "disturb" => 3,
        "rotor_efficiency" => 2,
        _ => 1,
    };
    // Check the length once so that every get_item below is in range.
    item(obj, need - 1, "event action", need)?;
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
    let substeps = int_of(&req(spec, "substeps", "scenario")?, "substeps")?;
    let substeps = u32::try_from(substeps).map_err(|_| {
        ParameterError::new_err(format!("substeps must be an integer >= 1, got {substeps}"))
    })?;
    let ground: bool = req(spec, "ground", "scenario")?
        .extract()
        .map_err(|_| PyTypeError::new_err("ground must be a bool"))?;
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
    let kind = str_of(&req(ctrl, "kind", "controller")?, "controller kind")?;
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
        unknown_keys(m, &["z_band", "theta_band", "limits"], "metrics")?;
        if let Some(v) = m.get_item("z_band")? {
            mc.z_band = f64_of(&v, "z_band")?;
        }
        if let Some(v) = m.get_item("theta_band")? {
            mc.theta_band = f64_of(&v, "theta_band")?;
        }
        if let Some(l) = m.get_item("limits")? {
            let l = l
                .cast::<PyDict>()
                .map_err(|_| PyTypeError::new_err("limits must be a dict"))?;
            unknown_keys(l, &table_names(OutcomeLimits::PARAMS), "limits")?;
            for (k, v) in l.iter() {
                let key: String = k.extract()?;
                if let Some(slot) = mc.limits.param_mut(&key) {
                    set_slot(slot, &v, &key, f64_of)?;
                }
            }
        }
        mc.validate().map_err(param)?;
    }
    let record_every = match spec.get_item("record_every")? {
        Some(v) => int_of(&v, "record_every")?,
        None => 1,
    };
    if record_every < 1 {
        return Err(ParameterError::new_err(format!(
            "record_every must be an integer >= 1, got {record_every}"
        )));
    }
    let seed: u64 = match spec.get_item("seed")? {
        Some(v) => v.extract().map_err(|_| {
            ParameterError::new_err("seed must be an integer in [0, 2**64)".to_string())
        })?,
        None => 0,
    };
    let mut flight =
        Flight::new(plant, controller, reference, events, state0, duration, mc).map_err(param)?;
    if let Some(sn) = spec.get_item("sensing")? {
        if !sn.is_none() {
            let d = sn
                .cast::<PyDict>()
                .map_err(|_| PyTypeError::new_err("sensing must be a dict or None"))?;
            let cfg = sensing_config(d)?;
            flight = flight.with_sensing(SensorSuite::new(cfg, dt, v.g(), seed).map_err(param)?);
        }
    }
    if let Some(wd) = spec.get_item("wind")? {
        if !wd.is_none() {
            let d = wd
                .cast::<PyDict>()
                .map_err(|_| PyTypeError::new_err("wind must be a dict or None"))?;
            flight = flight.with_wind(Wind::new(wind_config(d)?, seed).map_err(param)?);
        }
    }
    if let Some(rl) = spec.get_item("rotor_lag")? {
        if !rl.is_none() {
            let d = rl
                .cast::<PyDict>()
                .map_err(|_| PyTypeError::new_err("rotor_lag must be a dict or None"))?;
            unknown_keys(d, &["time_constant", "idle"], "rotor_lag")?;
            let tau = match d.get_item("time_constant")? {
                Some(x) => f64_of(&x, "time_constant")?,
                None => DEFAULT_TIME_CONSTANT,
            };
            let idle = match d.get_item("idle")? {
                Some(x) => f64_of(&x, "idle")?,
                None => DEFAULT_IDLE,
            };
            flight = flight.with_rotor_lag(RotorLag::new(tau, idle).map_err(param)?);
        }
    }
    Ok(FlightSpec {
        flight,
        record_every: record_every as usize,
    })
}

/// The wind configuration from a dict: mean (3,), dryden {w20, altitude} or None, gusts
/// [{start, duration, peak (3,)}], drag, centre_of_pressure (3,).
pub fn wind_config(d: &Bound<'_, PyDict>) -> PyResult<WindConfig> {
    unknown_keys(
        d,
        &["mean", "dryden", "gusts", "drag", "centre_of_pressure"],
        "wind",
    )?;
    let mut c = WindConfig::default();
    if let Some(v) = d.get_item("mean")? {
        c.mean = vector::<3>(&v, "wind mean")?;
    }
    if let Some(v) = d.get_item("centre_of_pressure")? {
        c.centre_of_pressure = vector::<3>(&v, "centre_of_pressure")?;
    }
    if let Some(v) = d.get_item("drag")? {
        c.drag = f64_of(&v, "drag")?;
    }
    if let Some(v) = d.get_item("dryden")? {
        if !v.is_none() {
            let dd = v
                .cast::<PyDict>()
                .map_err(|_| PyTypeError::new_err("wind['dryden'] must be a dict or None"))?;
            unknown_keys(dd, &["w20", "altitude"], "dryden")?;
            c.dryden = Some(Dryden {
                w20: f64_of(&req(dd, "w20", "dryden")?, "w20")?,
                altitude: f64_of(&req(dd, "altitude", "dryden")?, "altitude")?,
            });
        }
    }
    if let Some(v) = d.get_item("gusts")? {
        let gs = v
            .cast::<PyList>()
            .map_err(|_| PyTypeError::new_err("wind['gusts'] must be a list"))?;
        if gs.len() > MAX_GUSTS {
            return Err(ParameterError::new_err(format!(
                "wind holds at most {MAX_GUSTS} gusts, got {}",
                gs.len()
            )));
        }
        for (slot, g) in c.gusts.iter_mut().zip(gs.iter()) {
            let g = g
                .cast::<PyDict>()
                .map_err(|_| PyTypeError::new_err("each gust must be a dict"))?;
            unknown_keys(g, &["start", "duration", "peak"], "gust")?;
            *slot = Some(Gust {
                start: f64_of(&req(g, "start", "gust")?, "start")?,
                duration: f64_of(&req(g, "duration", "gust")?, "duration")?,
                peak: vector::<3>(&req(g, "peak", "gust")?, "gust peak")?,
            });
        }
    }
    c.validate().map_err(param)?;
    Ok(c)
}

/// Names of the sensing parameters: `dropouts`, then the tables of `SensingConfig` and of the
/// filter (its names with a kf_ prefix).
pub fn sensing_keys() -> Vec<&'static str> {
    let tables = SensingConfig::PARAMS.iter().chain(KfConfig::PARAMS);
    core::iter::once("dropouts")
        .chain(tables.map(|p| p.name))
        .chain(core::iter::once("estimator"))
        .collect()
}

/// The table slot named `key` of a sensing configuration (its own table or the filter's).
fn sensing_slot<'a>(c: &'a mut SensingConfig, key: &str) -> Option<&'a mut [f64]> {
    if find(SensingConfig::PARAMS, key).is_some() {
        c.param_mut(key)
    } else {
        c.kf.param_mut(key)
    }
}

/// `sensing["estimator"]`: None or "differentiator" (velocity by differentiating the frames),
/// "kalman" (the translational estimator with its defaults), or a dict of its parameters.
fn estimator_choice(v: &Bound<'_, PyAny>) -> PyResult<Option<EstimatorConfig>> {
    const MSG: &str = "sensing['estimator'] must be None, 'differentiator', 'kalman' or a dict of \
                       estimator parameters (quadarc.estimator_defaults())";
    if v.is_none() {
        return Ok(None);
    }
    if let Ok(d) = v.cast::<PyDict>() {
        return Ok(Some(crate::estimator::estimator_config(Some(d))?));
    }
    match v.extract::<String>().ok().as_deref() {
        Some("differentiator") => Ok(None),
        Some("kalman") => Ok(Some(crate::estimator::estimator_config(None)?)),
        Some(other) => Err(ParameterError::new_err(format!("{MSG}, got '{other}'"))),
        None => Err(PyTypeError::new_err(MSG)),
    }
}

/// The sensing configuration: defaults with the dict's overrides, validated.
pub fn sensing_config(d: &Bound<'_, PyDict>) -> PyResult<SensingConfig> {
    let mut c = SensingConfig::default();
    for (k, v) in d.iter() {
        let key: String = k
            .extract()
            .map_err(|_| PyTypeError::new_err("sensing keys must be strings"))?;
        if key == "estimator" {
            c.estimator = estimator_choice(&v)?;
            continue;
        }
        if key == "dropouts" {
            let spans: Vec<(f64, f64)> = v.extract().map_err(|_| {
                PyTypeError::new_err("dropouts must be a list of (start, end) pairs in seconds")
            })?;
            if spans.len() > MAX_DROPOUTS {
                return Err(ParameterError::new_err(format!(
                    "sensing holds at most {MAX_DROPOUTS} dropouts, got {}",
                    spans.len()
                )));
            }
            for (slot, s) in c.dropouts.iter_mut().zip(spans) {
                *slot = Some(s);
            }
            continue;
        }
        match sensing_slot(&mut c, &key) {
            Some(slot) => set_slot(slot, &v, &key, f64_of)?,
            None => {
                return Err(ParameterError::new_err(format!(
                    "unknown key '{key}' in sensing; expected one of: {}",
                    sensing_keys().join(", ")
                )))
            }
        }
    }
    c.validate().map_err(param)?;
    Ok(c)
}

/// Default sensing parameters (QBall2-like), as a dict.
#[pyfunction]
pub fn sensing_defaults(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    let d = PyDict::new(py);
    let mut c = SensingConfig::default();
    for k in sensing_keys() {
        if k == "dropouts" {
            d.set_item(k, Vec::<(f64, f64)>::new())?;
        } else if k == "estimator" {
            d.set_item(k, py.None())?;
        } else if let Some(v) = sensing_slot(&mut c, k) {
            put_slot(&d, k, v)?;
        }
    }
    Ok(d)
}

/// Default outcome limits, as a dict.
#[pyfunction]
pub fn outcome_limits(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    let d = PyDict::new(py);
    let l = OutcomeLimits::default();
    for p in OutcomeLimits::PARAMS {
        if let Some(v) = l.param(p.name) {
            put_slot(&d, p.name, v)?;
        }
    }
    Ok(d)
}

/// Default rotor lag parameters, as a dict.
#[pyfunction]
pub fn rotor_lag_defaults(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("time_constant", DEFAULT_TIME_CONSTANT)?;
    d.set_item("idle", DEFAULT_IDLE)?;
    Ok(d)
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
    let log_reserved = if log {
        Log::try_new(record_every, steps)?
    } else {
        Log::new(1, 0)
    };
    let (metrics, logs) = py.detach(move || {
        if log {
            let mut l = log_reserved;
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
