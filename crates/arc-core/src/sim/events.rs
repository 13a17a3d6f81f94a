//! Things that happen to the vehicle during a flight, unknown to the controller: a payload
//! attached, moved or released, a disturbance switched, a rotor losing thrust. Each fires once,
//! at the first control instant where its trigger holds (and not before `not_before`).

use crate::error::{finite, Error};
use crate::plant::cable::Cable;
use crate::plant::payload::Payload;
use crate::plant::{Disturbance, Plant};
use crate::state::{State, X, Y, Z};

/// How many events one flight can hold.
pub const MAX_EVENTS: usize = 8;

/// When an event fires.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Trigger {
    /// At time t (s).
    At(f64),
    /// When the vehicle's z rises to at least this (m).
    AltitudeAbove(f64),
    /// When z falls to at most this (m).
    AltitudeBelow(f64),
    /// When x rises to at least this (m).
    XAbove(f64),
    /// When x falls to at most this (m).
    XBelow(f64),
    /// When the distance from the body point `offset` to the point `anchor` reaches `length`:
    /// a wire of that length, from the vehicle to an object resting at `anchor`, going taut.
    Taut {
        /// Attachment point on the vehicle, body frame (m).
        offset: [f64; 3],
        /// Where the wire's other end rests, [x, y, z] (m).
        anchor: [f64; 3],
        /// Wire length (m).
        length: f64,
    },
}

/// What an event does to the plant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Action {
    /// Attach (or replace) the payload.
    Attach(Payload),
    /// Hang a load on a cable (replacing any), at rest where it lies: at `position` if given,
    /// else at the anchor of a [`Trigger::Taut`], else straight down the cable's length from
    /// the attachment point, or on the floor under it (`Plant::load_position`).
    AttachCable {
        /// The cable and its load.
        cable: Cable,
        /// Where the load lies (m, inertial), if not where the trigger or the cable says.
        position: Option<[f64; 3]>,
    },
    /// Release the payload and cut the cable: the load leaves the simulation. A no-op with
    /// nothing attached.
    Release,
    /// Set the external force and torque.
    Disturb(Disturbance),
    /// Set the rotors' thrust efficiencies.
    RotorEfficiency([f64; 4]),
}

/// One event.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Event {
    /// When it fires.
    pub trigger: Trigger,
    /// It cannot fire before this time (s).
    pub not_before: f64,
    /// What it does.
    pub action: Action,
}

impl Event {
    /// An event at time t.
    pub fn at(t: f64, action: Action) -> Self {
        Self {
            trigger: Trigger::At(t),
            not_before: 0.0,
            action,
        }
    }

    fn validate(&self) -> Result<(), Error> {
        finite("event.not_before", self.not_before)?;
        match self.trigger {
            Trigger::At(t) => {
                finite("event.time", t)?;
            }
            Trigger::AltitudeAbove(v)
            | Trigger::AltitudeBelow(v)
            | Trigger::XAbove(v)
            | Trigger::XBelow(v) => {
                finite("event.threshold", v)?;
            }
            Trigger::Taut {
                offset,
                anchor,
                length,
            } => {
                for v in offset.iter().chain(&anchor) {
                    finite("event.taut", *v)?;
                }
                crate::error::positive("event.length", length)?;
            }
        }
        if let Action::RotorEfficiency(e) = self.action {
            for v in e {
                if !(0.0..=1.0).contains(&v) {
                    return Err(Error::OutOfRange {
                        field: "event.rotor_efficiency",
                        value: v,
                        min: 0.0,
                        max: 1.0,
                    });
                }
            }
        }
        if let Action::AttachCable {
            position: Some(p), ..
        } = self.action
        {
            for v in p {
                finite("event.cable.position", v)?;
            }
        }
        if let Action::Disturb(d) = self.action {
            for v in d.force.iter().chain(d.torque.iter()) {
                finite("event.disturbance", *v)?;
            }
        }
        Ok(())
    }

    fn due(&self, t: f64, s: &State, tol: f64) -> bool {
        if t + tol < self.not_before {
            return false;
        }
        match self.trigger {
            Trigger::At(at) => t + tol >= at,
            Trigger::AltitudeAbove(v) => s[Z] >= v,
            Trigger::AltitudeBelow(v) => s[Z] <= v,
            Trigger::XAbove(v) => s[X] >= v,
            Trigger::XBelow(v) => s[X] <= v,
            Trigger::Taut {
                offset,
                anchor,
                length,
            } => {
                let r = crate::kinematics::rotation(
                    s[crate::state::PHI],
                    s[crate::state::THETA],
                    s[crate::state::PSI],
                );
                let p =
                    nalgebra::Vector3::new(s[X], s[Y], s[Z]) + r * nalgebra::Vector3::from(offset);
                (p - nalgebra::Vector3::from(anchor)).norm() >= length
            }
        }
    }
}

/// The anchor of an event's [`Trigger::Taut`], if it has one.
fn anchor(e: &Event) -> Option<[f64; 3]> {
    match e.trigger {
        Trigger::Taut { anchor, .. } => Some(anchor),
        _ => None,
    }
}

/// A fixed-capacity list of events with their fired flags.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct EventList {
    items: [Option<(Event, bool)>; MAX_EVENTS],
    len: usize,
}

impl EventList {
    /// An empty list.
    pub fn new() -> Self {
        Self::default()
    }

    /// Add an event (validated).
    pub fn push(&mut self, e: Event) -> Result<(), Error> {
        e.validate()?;
        let slot = self
            .items
            .get_mut(self.len)
            .ok_or(Error::CapacityExceeded {
                field: "events",
                capacity: MAX_EVENTS,
            })?;
        *slot = Some((e, false));
        self.len += 1;
        Ok(())
    }

    /// Number of events.
    pub fn len(&self) -> usize {
        self.len
    }

    /// The disturbances the events will set, in order.
    pub fn disturbances(&self) -> impl Iterator<Item = &Disturbance> {
        self.items
            .iter()
            .flatten()
            .filter_map(|(e, _)| match &e.action {
                Action::Disturb(d) => Some(d),
                _ => None,
            })
    }

    /// The cables the events will hang, each with where its load will lie if that is known
    /// before the flight (its `position`, or its Taut trigger's anchor).
    pub fn cables(&self) -> impl Iterator<Item = (Cable, Option<[f64; 3]>)> + '_ {
        self.items
            .iter()
            .flatten()
            .filter_map(|(e, _)| match e.action {
                Action::AttachCable { cable, position } => Some((cable, position.or(anchor(e)))),
                _ => None,
            })
    }

    /// True if there are none.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Mark all as not fired.
    pub fn rearm(&mut self) {
        for (_, fired) in self.items.iter_mut().flatten() {
            *fired = false;
        }
    }

    /// Fire the events due at (t, s) on the plant, in list order; calls `on_fire(index)` for each.
    pub fn fire_due(
        &mut self,
        t: f64,
        s: &State,
        tol: f64,
        plant: &mut Plant,
        mut on_fire: impl FnMut(usize),
    ) {
        for (i, item) in self.items.iter_mut().enumerate() {
            if let Some((e, fired)) = item {
                if !*fired && e.due(t, s, tol) {
                    *fired = true;
                    match e.action {
                        Action::Attach(p) => plant.attach(p),
                        // Where it lies was checked against the floor by Flight::new; a
                        // position computed here is never below it.
                        Action::AttachCable { cable, position } => {
                            let _ = plant.attach_cable(cable, s, position.or(anchor(e)));
                        }
                        Action::Release => plant.release(),
                        // Finite (push) and within the plant's bound for the bare vehicle,
                        // the worst case (Flight::new): cannot fail.
                        Action::Disturb(d) => {
                            let _ = plant.set_disturbance(d);
                        }
                        Action::RotorEfficiency(eff) => {
                            let _ = plant.set_rotor_efficiency(eff);
                        }
                    }
                    on_fire(i);
                }
            }
        }
    }
}
