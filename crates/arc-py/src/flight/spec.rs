//! The scenario spec: every key checked, the plant, reference, events, controller, metrics
//! and the optional sensing, wind and rotor lag built and validated into a `Flight`.

use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyDictMethods, PyList};

use arc_core::control::{ArcController, PidController, Px4Controller};
use arc_core::plant::actuator::{RotorLag, RotorLagConfig};
use arc_core::plant::aero::{Aero, DragConfig, GroundEffectConfig};
use arc_core::plant::wind::Wind;
use arc_core::reference::{AnyReference, Profile, ReferenceGenerator, ReferenceSample, Trajectory};
use arc_core::sensing::SensorSuite;
use arc_core::sim::events::{Action, Event, EventList, Trigger};
use arc_core::sim::metrics::MetricsConfig;
use arc_core::sim::outcome::OutcomeLimits;
use arc_core::sim::{AnyController, Flight};
use arc_core::Plant;

use super::events::{action, profile, trigger};
use super::sensing::sensing_config;
use super::wind::wind_config;
use crate::arrays::{integer, real, rows, string, vector};
use crate::control::{arc_config, pid_config, set_slot, table_names};
use crate::dict::{defaults_dict, dict, optional_dict, read_table, req, unknown_keys};
use crate::errors::{param, param_at, under, within, ParameterError};
use crate::px4::px4_config;
use crate::vehicle::PyVehicle;

/// Error prefixes of the core's event actions, and their fields renamed to the keys of
/// quadarc's action classes (AttachPayload, AttachCable, Disturb, RotorEfficiency).
const ACTION_PREFIXES: &[&str] = &["payload.", "cable.", "cable ", "event.", "disturbance."];
const ACTION_KEYS: &[(&str, &str)] = &[("rotor_efficiency", "efficiency")];
/// The triggers' fields as the core's messages name them, and their keys (At, Taut).
const TRIGGER_KEYS: &[(&str, &str)] = &[("time", "t")];

/// An event's error from the core ("event.length must be > 0") under the key path of the
/// event's field ("events[2].trigger.length must be > 0").
fn event_error(i: usize, ev: &Event, err: arc_core::Error) -> PyErr {
    let threshold = match ev.trigger {
        Trigger::XAbove(_) | Trigger::XBelow(_) => "trigger.x",
        _ => "trigger.z",
    };
    let keys = [
        ("event.not_before", "not_before"),
        ("event.time", "trigger.t"),
        ("event.threshold", threshold),
        ("event.taut", "trigger.offset or anchor"),
        ("event.length", "trigger.length"),
        ("event.rotor_efficiency", "action.efficiency"),
        ("event.cable.position", "action.position"),
        ("event.disturbance", "action.force or torque"),
    ];
    let msg = err.to_string();
    for (from, to) in keys {
        if let Some(rest) = msg.strip_prefix(from) {
            return ParameterError::new_err(format!("events[{i}].{to}{rest}"));
        }
    }
    param_at(&format!("events[{i}]"), err)
}

const SPEC_KEYS: [&str; 21] = [
    "floor_depth",
    "ground_effect",
    "drag",
    "wind",
    "model",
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
    "trajectory",
    "events",
    "controller",
    "metrics",
    "record_every",
];

/// A flight's reference: the setpoints through the prefilter, or a trajectory sampled on the
/// control grid, owned here.
pub type SpecReference = AnyReference<Vec<ReferenceSample>>;

/// Everything a flight needs, parsed and validated.
pub struct FlightSpec {
    pub flight: Flight<AnyController, SpecReference>,
    pub record_every: usize,
    /// Whether the controller was designed on the plant's own vehicle (no `model`, or a model
    /// equal to it in every parameter): a robustness study must see `false`.
    pub model_is_plant: bool,
}

pub fn parse_spec(spec: &Bound<'_, PyDict>) -> PyResult<FlightSpec> {
    unknown_keys(spec, &SPEC_KEYS, "scenario")?;
    let vehicle: PyRef<'_, PyVehicle> = req(spec, "vehicle", "scenario")?
        .extract()
        .map_err(|_| PyTypeError::new_err("scenario['vehicle'] must be a quadarc.Vehicle"))?;
    let v = vehicle.inner;
    // The vehicle the controller believes; the plant flies `v`.
    let model = match spec.get_item("model")? {
        Some(m) if !m.is_none() => {
            m.extract::<PyRef<'_, PyVehicle>>()
                .map_err(|_| {
                    PyTypeError::new_err("scenario['model'] must be a quadarc.Vehicle or None")
                })?
                .inner
        }
        _ => v,
    };
    let dt = real(&req(spec, "dt", "scenario")?, "dt")?;
    let duration = real(&req(spec, "duration", "scenario")?, "duration")?;
    let substeps = integer(
        &req(spec, "substeps", "scenario")?,
        "substeps",
        1,
        i64::from(u32::MAX),
    )? as u32;
    let ground: bool = req(spec, "ground", "scenario")?
        .extract()
        .map_err(|_| PyTypeError::new_err("ground must be a bool"))?;
    let state0 = vector::<12>(&req(spec, "initial_state", "scenario")?, "initial_state")?;
    let omega = real(
        &req(spec, "filter_bandwidth", "scenario")?,
        "filter_bandwidth",
    )?;
    let sp = req(spec, "setpoints", "scenario")?;
    let sp = dict(&sp, "setpoints")?;
    unknown_keys(sp, &["x", "y", "z", "psi"], "setpoints")?;
    let mut profiles = [Profile::constant(0.0).map_err(param)?; 4];
    for (p, ch) in profiles.iter_mut().zip(["x", "y", "z", "psi"]) {
        if let Some(obj) = sp.get_item(ch)? {
            *p = profile(&obj, ch)?;
        }
    }
    let mut plant = Plant::new(v, substeps).map_err(param)?;
    plant.set_ground(ground);
    if let Some(d) = spec.get_item("floor_depth")?.filter(|d| !d.is_none()) {
        plant
            .set_floor_depth(real(&d, "floor_depth")?)
            .map_err(param)?;
    }
    plant.set_aero(aero_config(spec)?).map_err(param)?;
    // A trajectory replaces the setpoints (quadarc.Scenario refuses setpoint channels beside
    // one), and with them the prefilter and its bandwidth.
    let reference = match spec.get_item("trajectory")?.filter(|t| !t.is_none()) {
        Some(t) => AnyReference::Trajectory(Trajectory::new(trajectory(&t)?, dt).map_err(param)?),
        None => {
            AnyReference::Setpoints(ReferenceGenerator::new(profiles, omega, dt).map_err(param)?)
        }
    };
    let mut events = EventList::new();
    if let Some(evs) = spec.get_item("events")? {
        let evs = evs
            .cast::<PyList>()
            .map_err(|_| PyTypeError::new_err("events must be a list"))?;
        for (i, e) in evs.iter().enumerate() {
            let e = dict(&e, "each event")?;
            unknown_keys(e, &["trigger", "not_before", "action"], "event")?;
            let not_before = match e.get_item("not_before")? {
                Some(v) => real(&v, &format!("events[{i}].not_before"))?,
                None => 0.0,
            };
            let ev = Event {
                trigger: trigger(&req(e, "trigger", "event")?).map_err(|e| {
                    let path = format!("events[{i}].trigger");
                    under(&path, &["trigger ", "taut "], TRIGGER_KEYS, e)
                })?,
                not_before,
                action: action(&req(e, "action", "event")?).map_err(|e| {
                    under(
                        &format!("events[{i}].action"),
                        ACTION_PREFIXES,
                        ACTION_KEYS,
                        e,
                    )
                })?,
            };
            if let Action::Disturb(d) = ev.action {
                // Checked here as the flight will check it, so that the error names the event.
                let mut probe = plant;
                probe.set_disturbance(d).map_err(|err| {
                    under(
                        &format!("events[{i}].action"),
                        &["disturbance."],
                        &[],
                        param(err),
                    )
                })?;
            }
            events.push(ev).map_err(|err| event_error(i, &ev, err))?;
        }
    }
    let ctrl = req(spec, "controller", "scenario")?;
    let ctrl = dict(&ctrl, "controller")?;
    unknown_keys(ctrl, &["kind", "params"], "controller")?;
    let kind = string(&req(ctrl, "kind", "controller")?, "controller kind")?;
    let params = match ctrl.get_item("params")? {
        Some(p) => Some(dict(&p, "controller params")?.clone()),
        None => None,
    };
    // Errors in the parameters name them as the scenario does: controller_params.
    let in_params = |e: PyErr| under("controller_params", &[], &[], e);
    let controller = match kind.as_str() {
        "arc" => AnyController::Arc(
            ArcController::new(arc_config(&model, params.as_ref()).map_err(in_params)?)
                .map_err(|e| in_params(param(e)))?,
        ),
        "pid" => AnyController::Pid(
            PidController::new(pid_config(&model, params.as_ref()).map_err(in_params)?)
                .map_err(|e| in_params(param(e)))?,
        ),
        "px4" => AnyController::Px4(
            Px4Controller::new(px4_config(&model, params.as_ref()).map_err(in_params)?)
                .map_err(|e| in_params(param(e)))?,
        ),
        other => {
            return Err(ParameterError::new_err(format!(
                "unknown controller '{other}'; expected one of 'arc', 'pid', 'px4'"
            )))
        }
    };
    let mut mc = MetricsConfig::default();
    if let Some(m) = spec.get_item("metrics")? {
        let m = dict(&m, "metrics")?;
        let mut allowed = table_names(MetricsConfig::PARAMS);
        allowed.push("limits");
        unknown_keys(m, &allowed, "metrics")?;
        for (k, v) in m.iter() {
            let key: String = k.extract()?;
            if key == "limits" {
                let l = dict(&v, "limits")?;
                read_table(l, "limits", &mut mc.limits, OutcomeLimits::param_mut)
                    .map_err(|e| under("limits", &[], &[], e))?;
            } else if let Some(slot) = mc.param_mut(&key) {
                set_slot(slot, &v, &key, real)?;
            }
        }
        mc.validate_params().map_err(param)?;
        mc.limits
            .validate()
            .map_err(|e| under("limits", &[], &[], param(e)))?;
    }
    let record_every = match spec.get_item("record_every")? {
        Some(v) => integer(&v, "record_every", 1, i64::MAX)?,
        None => 1,
    };
    let seed: u64 = match spec.get_item("seed")? {
        Some(v) => v.extract().map_err(|_| {
            ParameterError::new_err("seed must be an integer in [0, 2**64)".to_string())
        })?,
        None => 0,
    };
    let mut flight =
        Flight::new(plant, controller, reference, events, state0, duration, mc).map_err(param)?;
    if let Some(d) = optional_dict(spec, "sensing")? {
        let cfg = sensing_config(&d)?;
        let suite = SensorSuite::new(cfg, dt, v.g(), seed);
        flight = flight.with_sensing(suite.map_err(|e| under("sensing", &[], &[], param(e)))?);
    }
    if let Some(d) = optional_dict(spec, "wind")? {
        let wind = Wind::new(wind_config(&d)?, seed);
        flight = flight.with_wind(wind.map_err(|e| within("wind", param(e)))?);
    }
    if let Some(d) = optional_dict(spec, "rotor_lag")? {
        let mut c = RotorLagConfig::default();
        let in_lag = |e: PyErr| under("rotor_lag", &["rotor_"], &[], e);
        read_table(&d, "rotor_lag", &mut c, RotorLagConfig::param_mut).map_err(in_lag)?;
        flight = flight.with_rotor_lag(RotorLag::from_config(c).map_err(|e| in_lag(param(e)))?);
    }
    Ok(FlightSpec {
        flight,
        record_every: record_every as usize,
        model_is_plant: model == v,
    })
}

/// A spec's `trajectory`: (n, 16), row k the reference at t = k·dt as the controllers take it,
/// the (4, 4) of rows x, y, z, ψ and columns value and three derivatives, row by row. Every
/// value finite; the first that is not is named by its sample, row and column.
fn trajectory(obj: &Bound<'_, PyAny>) -> PyResult<Vec<ReferenceSample>> {
    let flat = rows::<16>(obj, "trajectory")?;
    let mut out = crate::arrays::room_for(flat.len(), "trajectory", 16)?;
    for (k, row) in flat.iter().enumerate() {
        if let Some((i, v)) = row.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            let channel = ["x", "y", "z", "psi"].get(i / 4).copied().unwrap_or("?");
            return Err(ParameterError::new_err(format!(
                "trajectory[{k}] ({channel}, derivative {}) must be finite, got {v}",
                i % 4
            )));
        }
        let part = |c: usize| {
            let mut d = [0.0; 4];
            for (o, v) in d.iter_mut().zip(row.iter().skip(4 * c)) {
                *o = *v;
            }
            d
        };
        out.push(ReferenceSample {
            x: part(0),
            y: part(1),
            z: part(2),
            psi: part(3),
        });
    }
    Ok(out)
}

/// Ground effect and drag from a spec's (or a plant's) `ground_effect` and `drag` dicts of
/// overrides (None or absent: off), each checked against its table.
pub fn aero_config(d: &Bound<'_, PyDict>) -> PyResult<Aero> {
    let mut aero = Aero::default();
    if let Some(g) = optional_dict(d, "ground_effect")? {
        for key in MOVED_TO_VEHICLE {
            if g.contains(key)? {
                return Err(ParameterError::new_err(format!(
                    "ground_effect.{key}: the rotors' radius and height are the vehicle's now: \
                     Vehicle(..., {key}=...) for four equal rotors, or each rotor's {} in \
                     rotors (a scenario file's [vehicle] {key})",
                    if key == "rotor_radius" { "radius" } else { "z" }
                )));
            }
        }
        let mut c = GroundEffectConfig::default();
        let at = |e: PyErr| within("ground_effect", e);
        read_table(&g, "ground_effect", &mut c, GroundEffectConfig::param_mut).map_err(at)?;
        c.validate().map_err(|e| at(param(e)))?;
        aero.ground_effect = Some(c);
    }
    if let Some(g) = optional_dict(d, "drag")? {
        let mut c = DragConfig::default();
        let at = |e: PyErr| within("drag", e);
        read_table(&g, "drag", &mut c, DragConfig::param_mut).map_err(at)?;
        c.validate().map_err(|e| at(param(e)))?;
        aero.drag = Some(c);
    }
    Ok(aero)
}

/// Keys ground effect had before each rotor's radius and height were the vehicle's.
const MOVED_TO_VEHICLE: [&str; 2] = ["rotor_radius", "rotor_height"];

/// Default ground-effect parameters, as a dict.
#[pyfunction]
pub fn ground_effect_defaults(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    defaults_dict::<GroundEffectConfig>(py)
}

/// Default drag parameters, as a dict.
#[pyfunction]
pub fn drag_defaults(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    defaults_dict::<DragConfig>(py)
}

/// Default rotor lag parameters, as a dict.
#[pyfunction]
pub fn rotor_lag_defaults(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    defaults_dict::<RotorLagConfig>(py)
}
