//! The flight-stack side of a controller: what to do with a bad or missing measurement, and the
//! land detector. One [`Supervisor`] sits in front of each control law (ARC and the PID alike)
//! and decides, every period, whether the law runs on this measurement, on a held one, or not
//! at all.
//!
//! Documented safe behaviour:
//! - dt not finite and > 0, or a non-finite reference: nothing is updated and the previous
//!   command is held (`INPUT_REJECTED`).
//! - Position or velocity missing (non-finite; the sensing chain reports a too-old motion-capture
//!   frame that way) while attitude and rates are fine: for up to `hold_timeout` the law runs on
//!   the last valid position and velocity with adaptation frozen (`MEASUREMENT_HELD`); after
//!   that, a failsafe descent (`FAILSAFE_DESCENT`): level attitude held by a PD on the measured
//!   angles and rates, thrust `descent_accel` below the estimated hover thrust, yaw rate damped.
//! - Attitude or rates unusable (non-finite, or roll within 0.06° of ±90° where the Euler rates
//!   are singular): the previous command is held for up to `hold_timeout`, then the failsafe
//!   descent with no torque commanded.
//! - Valid measurements again: normal control resumes at once.
//! - Land detector: landed once, for `land_time`, the vehicle is within `land_height` of the
//!   ground, its vertical speed is below `land_speed`, and the reference is also at the ground
//!   and not rising faster than `land_speed`. While landed, adaptation (and the PID's
//!   integrators) is frozen (`LANDED`), so that a long wait on the ground cannot drag the
//!   estimates away (a hover-thrust estimate that winds up on the ground is a known way to crash
//!   at take-off). It takes off, and adaptation resumes, when the reference leaves the ground.

use super::flags;
use super::ReferenceSample;
use crate::error::Error;
use crate::kinematics::MIN_COS_ROLL;
use crate::math::{abs, all_finite, cos};
use crate::measurement::Measurement;

crate::param_set! {
    /// Parameters of the failsafe and the land detector.
    #[derive(Debug, Clone, Copy, PartialEq)]
    pub struct SafetyConfig (names "", errors "safety.") {
        /// How long a held measurement (or command) stands in for a missing one (s).
        hold_timeout: f64 = 0.25, Positive, "s";
        /// Downward acceleration of the failsafe descent: thrust below hover (m/s²).
        descent_accel: f64 = 0.5, NonNegative, "m/s²";
        /// Vertical speed below which the vehicle may be landed (m/s).
        land_speed: f64 = 0.1, Positive, "m/s";
        /// Height above the ground below which the vehicle (and the reference) count as down (m).
        land_height: f64 = 0.05, Positive, "m";
        /// How long the landed conditions must hold (s).
        land_time: f64 = 0.5, NonNegative, "s";
        /// Height of the ground in the measurement's frame (m).
        ground_z: f64 = 0.0, Finite, "m";
    }
    extra {
        /// Whether the land detector runs.
        land_detector: bool = true;
    }
}

impl SafetyConfig {
    /// Check every field.
    pub fn validate(&self) -> Result<(), Error> {
        self.validate_params()
    }
}

/// What the law should do this period.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Decision {
    /// Run the law on `measurement`; adapt (and integrate) only if `adapt`.
    Fly {
        /// The measurement to use (possibly with held position and velocity).
        measurement: Measurement,
        /// Whether estimates and integrators may change.
        adapt: bool,
    },
    /// Fly the failsafe descent; `attitude` is usable if `Some`.
    Descend {
        /// The measurement, if its attitude and rates can be used for levelling.
        attitude: Option<Measurement>,
    },
    /// Hold the previous command; change nothing.
    Hold,
}

/// The supervisor's state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Supervisor {
    cfg: SafetyConfig,
    last_translation: Option<([f64; 3], [f64; 3])>,
    missing_for: f64,
    landed: bool,
    candidate_for: f64,
}

impl Supervisor {
    /// A supervisor with a validated configuration, starting not landed and with nothing held.
    pub fn new(cfg: SafetyConfig) -> Result<Self, Error> {
        cfg.validate()?;
        Ok(Self {
            cfg,
            last_translation: None,
            missing_for: 0.0,
            landed: false,
            candidate_for: 0.0,
        })
    }

    /// The configuration.
    pub fn config(&self) -> &SafetyConfig {
        &self.cfg
    }

    /// Forget everything (as at power-up).
    pub fn reset(&mut self) {
        *self = Self {
            cfg: self.cfg,
            last_translation: None,
            missing_for: 0.0,
            landed: false,
            candidate_for: 0.0,
        };
    }

    /// True while the land detector says landed.
    pub fn landed(&self) -> bool {
        self.landed
    }

    /// A measurement and inputs already known to be usable: remember the translation, run the
    /// land detector; returns (landed, flags). Same outcome as [`Supervisor::assess`] on such
    /// input, without re-checking it (the controller's fast path).
    pub fn accept(&mut self, m: &Measurement, r: &ReferenceSample, dt: f64) -> (bool, u32) {
        self.missing_for = 0.0;
        self.last_translation = Some((m.position, m.velocity));
        self.detect_landing(m, r, dt);
        (self.landed, if self.landed { flags::LANDED } else { 0 })
    }

    /// Decide this period; returns the decision and the flags to report.
    pub fn assess(&mut self, m: &Measurement, r: &ReferenceSample, dt: f64) -> (Decision, u32) {
        if !(dt.is_finite() && dt > 0.0 && r.is_finite()) {
            return (Decision::Hold, flags::INPUT_REJECTED);
        }
        let attitude_ok = all_finite(&m.euler)
            && all_finite(&m.body_rates)
            && abs(cos(m.euler[0])) >= MIN_COS_ROLL;
        let translation_ok = all_finite(&m.position) && all_finite(&m.velocity);
        if attitude_ok && translation_ok {
            self.missing_for = 0.0;
            self.last_translation = Some((m.position, m.velocity));
            self.detect_landing(m, r, dt);
            let fl = if self.landed { flags::LANDED } else { 0 };
            return (
                Decision::Fly {
                    measurement: *m,
                    adapt: !self.landed,
                },
                fl,
            );
        }
        self.missing_for += dt;
        // Half a period of slack so that 250 periods of 1 ms make 0.25 s despite rounding.
        let within = self.missing_for < self.cfg.hold_timeout + 0.5 * dt;
        match (attitude_ok, within, self.last_translation) {
            (true, true, Some((p, v))) => {
                let held = Measurement {
                    position: p,
                    velocity: v,
                    ..*m
                };
                (
                    Decision::Fly {
                        measurement: held,
                        adapt: false,
                    },
                    flags::MEASUREMENT_HELD,
                )
            }
            (true, _, _) => (
                Decision::Descend { attitude: Some(*m) },
                flags::FAILSAFE_DESCENT,
            ),
            (false, true, _) => (
                Decision::Hold,
                flags::INPUT_REJECTED | flags::MEASUREMENT_HELD,
            ),
            (false, false, _) => (
                Decision::Descend { attitude: None },
                flags::INPUT_REJECTED | flags::FAILSAFE_DESCENT,
            ),
        }
    }

    fn detect_landing(&mut self, m: &Measurement, r: &ReferenceSample, dt: f64) {
        if !self.cfg.land_detector {
            self.landed = false;
            return;
        }
        let c = &self.cfg;
        let ref_down = r.z[0] - c.ground_z < c.land_height && r.z[1] <= c.land_speed;
        if self.landed {
            if !ref_down {
                self.landed = false;
                self.candidate_for = 0.0;
            }
            return;
        }
        let down = m.position[2] - c.ground_z < c.land_height && abs(m.velocity[2]) < c.land_speed;
        if down && ref_down {
            self.candidate_for += dt;
            if self.candidate_for >= c.land_time {
                self.landed = true;
            }
        } else {
            self.candidate_for = 0.0;
        }
    }
}

/// The failsafe descent's virtual inputs (w² units): thrust `descent_accel` below hover for the
/// estimate `theta1`, level attitude by PD (25, 10 per s², s⁻¹) scaled by the estimates, yaw rate
/// damped; no torque without a usable attitude.
pub fn descent_command(
    attitude: Option<&Measurement>,
    theta: &[f64; 4],
    g: f64,
    descent_accel: f64,
) -> [f64; 4] {
    let [t1, t2, t3, t4] = *theta;
    let u1 = (g - descent_accel) / t1;
    match attitude {
        Some(m) => {
            let [phi, theta_, _] = m.euler;
            let [pd, td, yd] = m.euler_rates();
            [
                u1,
                (-25.0 * phi - 10.0 * pd) / t2,
                (-25.0 * theta_ - 10.0 * td) / t3,
                (-5.0 * yd) / t4,
            ]
        }
        None => [u1, 0.0, 0.0, 0.0],
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn meas(z: f64, vz: f64) -> Measurement {
        Measurement {
            position: [0.0, 0.0, z],
            velocity: [0.0, 0.0, vz],
            ..Measurement::default()
        }
    }

    #[test]
    fn missing_position_is_held_then_descends_then_recovers() {
        let mut s = Supervisor::new(SafetyConfig::default()).unwrap();
        let r = ReferenceSample::hold(0.0, 0.0, 1.0, 0.0);
        let (d, f) = s.assess(&meas(1.0, 0.1), &r, 1e-3);
        assert!(matches!(d, Decision::Fly { adapt: true, .. }) && f == 0);
        let mut lost = meas(f64::NAN, f64::NAN);
        lost.position[0] = 0.3;
        for k in 1..=250 {
            let (d, f) = s.assess(&lost, &r, 1e-3);
            match d {
                Decision::Fly { measurement, adapt } => {
                    assert!(!adapt && f == flags::MEASUREMENT_HELD, "k={k}");
                    assert_eq!(measurement.position, [0.0, 0.0, 1.0]);
                    assert_eq!(measurement.velocity, [0.0, 0.0, 0.1]);
                }
                other => panic!("k={k}: {other:?}"),
            }
        }
        let (d, f) = s.assess(&lost, &r, 1e-3);
        assert!(
            matches!(d, Decision::Descend { attitude: Some(_) }) && f == flags::FAILSAFE_DESCENT
        );
        let (d, _) = s.assess(&meas(0.8, -0.3), &r, 1e-3);
        assert!(matches!(d, Decision::Fly { adapt: true, .. }));
    }

    #[test]
    fn bad_attitude_holds_the_command_then_descends_without_torque() {
        let mut s = Supervisor::new(SafetyConfig::default()).unwrap();
        let r = ReferenceSample::hold(0.0, 0.0, 1.0, 0.0);
        let mut bad = meas(1.0, 0.0);
        bad.body_rates[1] = f64::INFINITY;
        for _ in 0..250 {
            assert_eq!(s.assess(&bad, &r, 1e-3).0, Decision::Hold);
        }
        assert_eq!(
            s.assess(&bad, &r, 1e-3).0,
            Decision::Descend { attitude: None }
        );
        assert_eq!(
            descent_command(None, &[7.0, 8.0, 8.0, 1.0], 9.81, 0.5),
            [(9.81 - 0.5) / 7.0, 0.0, 0.0, 0.0]
        );
        let (d, f) = s.assess(&meas(1.0, 0.0), &r, f64::NAN);
        assert!(d == Decision::Hold && f == flags::INPUT_REJECTED);
    }

    #[test]
    fn land_detector_needs_time_and_releases_when_the_reference_climbs() {
        let mut s = Supervisor::new(SafetyConfig::default()).unwrap();
        let ground = ReferenceSample::hold(0.0, 0.0, 0.0, 0.0);
        for _ in 0..499 {
            s.assess(&meas(0.0, 0.0), &ground, 1e-3);
        }
        assert!(!s.landed());
        let (d, f) = s.assess(&meas(0.0, 0.0), &ground, 1e-3);
        assert!(
            s.landed() && f == flags::LANDED && matches!(d, Decision::Fly { adapt: false, .. })
        );
        // A moving vehicle is not landed, whatever the reference.
        let mut t = Supervisor::new(SafetyConfig::default()).unwrap();
        for _ in 0..2000 {
            t.assess(&meas(0.01, 0.5), &ground, 1e-3);
        }
        assert!(!t.landed());
        // The reference leaving the ground releases it at once.
        let mut up = ground;
        up.z = [0.06, 0.2, 0.0, 0.0];
        let (d, f) = s.assess(&meas(0.0, 0.0), &up, 1e-3);
        assert!(!s.landed() && f == 0 && matches!(d, Decision::Fly { adapt: true, .. }));
    }

    #[test]
    fn descent_levels_the_vehicle() {
        let mut m = meas(1.0, 0.0);
        m.euler = [0.1, -0.2, 0.0];
        let u = descent_command(Some(&m), &[7.0, 8.0, 8.0, 1.0], 9.81, 0.5);
        assert!(u[1] < 0.0 && u[2] > 0.0 && u[3] == 0.0);
    }
}
