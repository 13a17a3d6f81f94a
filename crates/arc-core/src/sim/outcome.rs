//! Whether a flight succeeded, judged during the flight from the true state, the filtered
//! reference and the controller's flags, so that a sweep tells its failures from its successes
//! without logs. The first failure that happens wins and fixes the outcome and its time; a flight
//! that never fails ends [`Outcome::Ok`].
//!
//! Also flagged, without changing the outcome: the plant's true Θ leaving the box the controller
//! was designed for (ARC's projection bounds; for a controller without a box, the paper's ±20 %
//! box around the Θ it assumes), so that a user sees when a flight asked a controller for what
//! it was built not to handle.

use crate::control::flags::INPUT_REJECTED;
use crate::math::{abs, max};
use crate::state::{State, PHI, THETA, VZ, X, Y, Z};

/// How a flight ended. The order is the priority when two happen at the same control instant.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[repr(u8)]
pub enum Outcome {
    /// No limit was crossed.
    #[default]
    Ok = 0,
    /// The vehicle was farther than `flyaway_distance` from the reference.
    Flyaway = 1,
    /// Tilt max(|φ|, |θ|) above `max_tilt`.
    LostAttitude = 2,
    /// Touched the floor faster than `crash_speed`, or tilted more than `crash_tilt`, while the
    /// reference was airborne.
    Crashed = 3,
    /// Asked to be at least `grounded_height` up for more than `grounded_time`, and never rose
    /// above half of the height asked.
    Grounded = 4,
    /// The plant's numerical step failed (non-finite or absurd state); the flight stopped.
    Numerical = 5,
    /// More than `max_rejected_fraction` of the flight's control periods had their input
    /// rejected by the controller.
    Rejected = 6,
}

impl Outcome {
    /// Every outcome, in the order of their codes.
    pub const ALL: [Outcome; 7] = [
        Outcome::Ok,
        Outcome::Flyaway,
        Outcome::LostAttitude,
        Outcome::Crashed,
        Outcome::Grounded,
        Outcome::Numerical,
        Outcome::Rejected,
    ];

    /// The name used in Python, tables and logs.
    pub fn name(self) -> &'static str {
        match self {
            Outcome::Ok => "ok",
            Outcome::Flyaway => "flyaway",
            Outcome::LostAttitude => "lost_attitude",
            Outcome::Crashed => "crashed",
            Outcome::Grounded => "grounded",
            Outcome::Numerical => "numerical",
            Outcome::Rejected => "rejected",
        }
    }
}

/// A reference whose filtered z is above this is "airborne" for the crash test (m): above the
/// millimetres a landing reference still has when the vehicle touches down, below any flight
/// altitude.
pub const AIRBORNE_REFERENCE: f64 = 0.05;

crate::param_set! {
    /// The limits that decide an outcome. Each is a scenario parameter; docs/experiment.md says
    /// why each default is where it is. Every limit finite and > 0; the rejected fraction at
    /// most 1.
    #[derive(Debug, Clone, Copy, PartialEq)]
    pub struct OutcomeLimits (names "", errors "") {
        /// Largest distance from the filtered reference position (m).
        flyaway_distance: f64 = 2.0, Positive, "m";
        /// Largest tilt max(|φ|, |θ|) (rad).
        max_tilt: f64 = 1.0, Positive, "rad";
        /// Largest vertical speed at touchdown while the reference is airborne (m/s).
        crash_speed: f64 = 1.0, Positive, "m/s";
        /// Largest tilt at touchdown while the reference is airborne (rad).
        crash_tilt: f64 = 0.5, Positive, "rad";
        /// A reference at least this high (m) asks the vehicle to be off the floor.
        grounded_height: f64 = 0.3, Positive, "m";
        /// How long (s) the vehicle may stay below half the height asked before it is grounded.
        grounded_time: f64 = 2.0, Positive, "s";
        /// Largest fraction of the flight's control periods with their input rejected.
        max_rejected_fraction: f64 = 0.01, PositiveAtMost { max: 1.0 }, "1";
    }
}

/// The box of Θ a controller was designed for: [lower, upper] per component.
pub type ThetaBox = ([f64; 4], [f64; 4]);

/// The judge of one flight.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OutcomeJudge {
    limits: OutcomeLimits,
    flyaway_sq: f64,
    rejected_allowed: u64,
    rejected: u64,
    /// Start of the current stretch with the reference up and the vehicle below half of it.
    low_since: Option<f64>,
    /// A touchdown in the last period: (speed, tilt, reference airborne).
    touchdown: Option<(f64, f64, bool)>,
    theta_box: Option<ThetaBox>,
    /// The plant's Θ changes only through events: the box is checked at the first sample and
    /// at the first after each event.
    box_check_due: bool,
    outcome: Outcome,
    time: f64,
    outside_box_time: f64,
}

impl OutcomeJudge {
    /// A judge for a flight of `total_steps` control periods, with the controller's Θ box.
    pub fn new(limits: OutcomeLimits, total_steps: u64, theta_box: Option<ThetaBox>) -> Self {
        // The largest count that is still "not more than the fraction".
        let allowed = limits.max_rejected_fraction * total_steps as f64;
        Self {
            limits,
            flyaway_sq: limits.flyaway_distance * limits.flyaway_distance,
            rejected_allowed: if allowed >= u64::MAX as f64 {
                u64::MAX
            } else {
                allowed as u64
            },
            rejected: 0,
            low_since: None,
            touchdown: None,
            theta_box,
            box_check_due: true,
            outcome: Outcome::Ok,
            time: f64::NAN,
            outside_box_time: f64::NAN,
        }
    }

    /// The outcome so far and its time (NaN while ok).
    pub fn outcome(&self) -> (Outcome, f64) {
        (self.outcome, self.time)
    }

    /// The first time the true Θ was outside the controller's box (NaN if never).
    pub fn outside_box_time(&self) -> f64 {
        self.outside_box_time
    }

    fn decide(&mut self, o: Outcome, t: f64) {
        if self.outcome == Outcome::Ok {
            self.outcome = o;
            self.time = t;
        }
    }

    /// One control instant: the true state at t, the filtered reference position, the
    /// controller's flags and the plant's true Θ.
    // `!(a <= b)` on purpose: a NaN distance or tilt counts as past its limit.
    #[allow(clippy::neg_cmp_op_on_partial_ord)]
    pub fn sample(&mut self, t: f64, s: &State, p_ref: [f64; 3], flags: u32, theta: &[f64; 4]) {
        if self.box_check_due && self.outside_box_time.is_nan() {
            self.box_check_due = false;
            if let Some((lo, hi)) = &self.theta_box {
                let out = theta
                    .iter()
                    .zip(lo.iter().zip(hi))
                    .any(|(v, (l, h))| v < l || v > h);
                if out {
                    self.outside_box_time = t;
                }
            }
        }
        if self.outcome != Outcome::Ok {
            return;
        }
        let l = &self.limits;
        let (dx, dy, dz) = (s[X] - p_ref[0], s[Y] - p_ref[1], s[Z] - p_ref[2]);
        let tilt = max(abs(s[PHI]), abs(s[THETA]));
        let z_ref = p_ref[2];
        if z_ref >= l.grounded_height && s[Z] <= 0.5 * z_ref {
            if self.low_since.is_none() {
                self.low_since = Some(t);
            }
        } else {
            self.low_since = None;
        }
        if flags & INPUT_REJECTED != 0 {
            self.rejected += 1;
        }
        let crashed = matches!(self.touchdown.take(),
            Some((speed, tilt, airborne)) if airborne && (speed > l.crash_speed || tilt > l.crash_tilt));
        if !(dx * dx + dy * dy + dz * dz <= self.flyaway_sq) {
            self.decide(Outcome::Flyaway, t);
        } else if !(tilt <= l.max_tilt) {
            self.decide(Outcome::LostAttitude, t);
        } else if crashed {
            self.decide(Outcome::Crashed, t);
        } else if matches!(self.low_since, Some(t0) if t - t0 > l.grounded_time) {
            self.decide(Outcome::Grounded, t);
        } else if self.rejected > self.rejected_allowed {
            self.decide(Outcome::Rejected, t);
        }
    }

    /// An event fired: the plant's Θ may have changed.
    pub fn event(&mut self) {
        self.box_check_due = true;
    }

    /// The plant advanced from `before` to `after` over one period, with the floor on; the
    /// reference z during it was `z_ref`. A touchdown is judged at the next sample.
    pub fn advanced(&mut self, before: &State, after: &State, z_ref: f64) {
        if before[Z] > 0.0 && after[Z] <= 0.0 {
            let tilt = max(abs(before[PHI]), abs(before[THETA]));
            self.touchdown = Some((-before[VZ], tilt, z_ref > AIRBORNE_REFERENCE));
        }
    }

    /// The flight ended at t; `numerical` if the plant's step failed. A touchdown in the last
    /// period is judged here.
    pub fn finish(&mut self, t: f64, numerical: bool) {
        if let Some((speed, tilt, airborne)) = self.touchdown.take() {
            let l = &self.limits;
            if airborne && (speed > l.crash_speed || tilt > l.crash_tilt) {
                self.decide(Outcome::Crashed, t);
            }
        }
        if numerical {
            self.decide(Outcome::Numerical, t);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::error::Error;

    fn hover(z: f64) -> State {
        let mut s = [0.0; 12];
        s[Z] = z;
        s
    }

    #[test]
    fn every_name_has_a_slot() {
        let mut l = OutcomeLimits::default();
        for p in OutcomeLimits::PARAMS {
            assert!(l.param_mut(p.name).is_some(), "{}", p.name);
        }
        assert!(l.param_mut("nope").is_none());
    }

    #[test]
    fn limits_validate() {
        assert!(OutcomeLimits::default().validate().is_ok());
        let bad = OutcomeLimits {
            max_tilt: f64::NAN,
            ..OutcomeLimits::default()
        };
        assert!(matches!(
            bad.validate(),
            Err(Error::NotFinite {
                field: "max_tilt",
                ..
            })
        ));
        let bad = OutcomeLimits {
            max_rejected_fraction: 1.5,
            ..OutcomeLimits::default()
        };
        assert!(matches!(bad.validate(), Err(Error::OutOfRange { .. })));
    }

    #[test]
    fn flyaway_first_wins() {
        let mut j = OutcomeJudge::new(OutcomeLimits::default(), 100, None);
        j.sample(0.0, &hover(1.0), [0.0, 0.0, 1.0], 0, &[1.0; 4]);
        assert_eq!(j.outcome().0, Outcome::Ok);
        j.sample(0.1, &hover(3.01), [0.0, 0.0, 1.0], 0, &[1.0; 4]);
        let mut tilted = hover(1.0);
        tilted[PHI] = 2.0;
        j.sample(0.2, &tilted, [0.0, 0.0, 1.0], 0, &[1.0; 4]);
        assert_eq!(j.outcome(), (Outcome::Flyaway, 0.1));
    }

    #[test]
    fn nan_state_is_past_the_limit() {
        let mut j = OutcomeJudge::new(OutcomeLimits::default(), 100, None);
        j.sample(0.0, &hover(f64::NAN), [0.0; 3], 0, &[1.0; 4]);
        assert_eq!(j.outcome().0, Outcome::Flyaway);
    }

    #[test]
    fn crash_needs_speed_or_tilt_and_an_airborne_reference() {
        let lim = OutcomeLimits::default();
        let mut falling = hover(0.001);
        falling[VZ] = -1.5;
        // Landing reference: no crash.
        let mut j = OutcomeJudge::new(lim, 100, None);
        j.advanced(&falling, &hover(0.0), 0.01);
        j.sample(0.1, &hover(0.0), [0.0, 0.0, 0.01], 0, &[1.0; 4]);
        assert_eq!(j.outcome().0, Outcome::Ok);
        // Airborne reference, fast: crash.
        let mut j = OutcomeJudge::new(lim, 100, None);
        j.advanced(&falling, &hover(0.0), 1.0);
        j.sample(0.1, &hover(0.0), [0.0, 0.0, 1.0], 0, &[1.0; 4]);
        assert_eq!(j.outcome(), (Outcome::Crashed, 0.1));
        // Slow but tilted: crash.
        let mut tilted = hover(0.001);
        tilted[THETA] = 0.6;
        let mut j = OutcomeJudge::new(lim, 100, None);
        j.advanced(&tilted, &hover(0.0), 0.5);
        j.finish(0.2, false);
        assert_eq!(j.outcome(), (Outcome::Crashed, 0.2));
    }

    #[test]
    fn grounded_after_the_stated_time_only() {
        let mut j = OutcomeJudge::new(OutcomeLimits::default(), 10_000, None);
        for k in 0..=2000 {
            j.sample(k as f64 * 1e-3, &hover(0.2), [0.0, 0.0, 0.5], 0, &[1.0; 4]);
        }
        assert_eq!(j.outcome().0, Outcome::Ok);
        j.sample(2.001, &hover(0.2), [0.0, 0.0, 0.5], 0, &[1.0; 4]);
        assert_eq!(j.outcome(), (Outcome::Grounded, 2.001));
    }

    #[test]
    fn rejected_counts_more_than_the_fraction() {
        let mut j = OutcomeJudge::new(OutcomeLimits::default(), 1000, None);
        for k in 0..10 {
            j.sample(k as f64, &hover(0.0), [0.0; 3], INPUT_REJECTED, &[1.0; 4]);
        }
        assert_eq!(j.outcome().0, Outcome::Ok);
        j.sample(10.0, &hover(0.0), [0.0; 3], INPUT_REJECTED, &[1.0; 4]);
        assert_eq!(j.outcome(), (Outcome::Rejected, 10.0));
    }

    #[test]
    fn theta_box_flag_keeps_its_first_time() {
        let bx = ([1.0; 4], [2.0; 4]);
        let mut j = OutcomeJudge::new(OutcomeLimits::default(), 100, Some(bx));
        j.sample(0.0, &hover(0.0), [0.0; 3], 0, &[1.5; 4]);
        assert!(j.outside_box_time().is_nan());
        j.event();
        j.sample(1.0, &hover(0.0), [0.0; 3], 0, &[1.5, 2.5, 1.5, 1.5]);
        j.sample(2.0, &hover(0.0), [0.0; 3], 0, &[0.5; 4]);
        assert_eq!(j.outside_box_time(), 1.0);
        assert_eq!(j.outcome().0, Outcome::Ok);
    }
}
