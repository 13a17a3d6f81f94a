//! The cascaded PID baseline, standing for the vendor's fixed-gain controller of the paper's
//! Section IV: the same outer position PID as ARC → attitude PID → rotor commands, with gravity
//! feed-forward at the nominal mass, clamped integrators (anti-windup) and the derivative taken
//! on the measured rates (never a numerical derivative of the error).
//!
//! Altitude: a_z = z̈_d − kpz e_z − kiz ∫e_z − kdz (ż − ż_d), u1 = (g + a_z)/θ1,nom.
//! Roll (pitch alike): φ̈_c = kpa (φ_d − φ) + kia ∫(φ_d − φ) − kda φ̇, u2 = φ̈_c/θ2,nom.
//! Yaw: ψ̈_c = ψ̈_d + kpy wrap(ψ_d − ψ) + kdy (ψ̇_d − ψ̇), u4 = ψ̈_c/θ4,nom.
//! The outer loop's desired tilt is used without its derivatives.

use super::arc::descent_bounds;
use super::envelope::{bounded, outer_bounds, ENVELOPE};
use super::mixer::{mix, Mixed};
use super::outer::{OuterInput, OuterPid, OuterPidGains};
use super::supervisor::{descent_command, Decision, SafetyConfig, Supervisor};
use super::{flags, ReferenceSample};
use crate::airframe::Commands;
use crate::error::{positive, Error};
use crate::math::{clamp, wrap_angle};
use crate::measurement::Measurement;
use crate::vehicle::Vehicle;

crate::param_set! {
    /// Gains of the cascade's inner loops: proportional and derivative gains > 0, the rest ≥ 0,
    /// all finite. Defaults: altitude poles at (−2)³ (about the bandwidth of ARC's altitude
    /// loop): kpz = 12, kiz = 8, kdz = 6 (the baseline flown in docs/derivation.md §13);
    /// attitude 100, 20, 20; yaw PD 25, 10.
    #[derive(Debug, Clone, Copy, PartialEq)]
    pub struct PidGains (names "", errors "") {
        /// Altitude proportional gain (1/s²).
        kpz: f64 = 12.0, Positive, "1/s²";
        /// Altitude integral gain (1/s³).
        kiz: f64 = 8.0, NonNegative, "1/s³";
        /// Altitude derivative gain (1/s).
        kdz: f64 = 6.0, Positive, "1/s";
        /// Largest |kiz ∫e_z| (m/s²).
        z_integral_limit: f64 = 5.0, NonNegative, "m/s²";
        /// Roll/pitch proportional gain (1/s²).
        kpa: f64 = 100.0, Positive, "1/s²";
        /// Roll/pitch integral gain (1/s³).
        kia: f64 = 20.0, NonNegative, "1/s³";
        /// Roll/pitch derivative gain on the measured rate (1/s).
        kda: f64 = 20.0, Positive, "1/s";
        /// Largest |kia ∫e| (rad/s²).
        att_integral_limit: f64 = 20.0, NonNegative, "rad/s²";
        /// Yaw proportional gain (1/s²).
        kpy: f64 = 25.0, Positive, "1/s²";
        /// Yaw derivative gain (1/s).
        kdy: f64 = 10.0, Positive, "1/s";
    }
}

/// Configuration of the cascade.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PidConfig {
    /// Inner gains.
    pub gains: PidGains,
    /// The outer position loop (shared design with ARC).
    pub outer: OuterPidGains,
    /// Nominal Θ used for the feed-forward and to scale the commands.
    pub theta_nominal: [f64; 4],
    /// Gravity (m/s²).
    pub g: f64,
    /// Failsafe and land detector (see [`super::supervisor`]), as for ARC.
    pub safety: SafetyConfig,
}

impl PidConfig {
    /// Defaults for the nominal vehicle `v`.
    pub fn for_vehicle(v: &Vehicle) -> Self {
        Self {
            gains: PidGains::default(),
            outer: OuterPidGains::default_for(v.g()),
            theta_nominal: v.theta(),
            g: v.g(),
            safety: SafetyConfig::default(),
        }
    }

    /// Validate every field, then prove, as [`super::ArcConfig::validate`] does, that the laws
    /// give finite commands over the flight box [`ENVELOPE`]: every intermediate bounded from
    /// the gains, Θ_nom and g stays below 1e150 ([`Error::Unbounded`] names the field;
    /// docs/derivation.md §17).
    pub fn validate(&self) -> Result<(), Error> {
        self.gains.validate()?;
        self.outer.validate()?;
        self.safety.validate()?;
        positive("g", self.g)?;
        for v in self.theta_nominal {
            positive("theta_nominal", v)?;
        }
        self.prove_finite()
    }

    /// The finite-command proof of [`PidConfig::validate`].
    fn prove_finite(&self) -> Result<(), Error> {
        let (e, k, g) = (&ENVELOPE, &self.gains, self.g);
        let [t1, t2, t3, t4] = self.theta_nominal;
        let by = |f: &'static str, v: f64, t: &'static str, b: f64| bounded(f, v, t, b);
        let nom = |t: &'static str, v: f64, b: f64| by("theta_nominal", v, t, b);
        // Altitude: a_z = z̈_d − kpz e_z − kiz ∫e_z − kdz (ż − ż_d), u1 = (g + a_z)/θ1.
        let pz = by("kpz", k.kpz, "kpz·e_z", k.kpz * e.position_error)?;
        let dz = by("kdz", k.kdz, "kdz·ė_z", k.kdz * 2.0 * e.velocity)?;
        let az = e.accel + pz + k.z_integral_limit + dz;
        let az = by("z_integral_limit", k.z_integral_limit, "a_z", az)?;
        nom("u1", t1, by("g", g, "g + a_z", g + az)? / t1)?;
        // Roll and pitch on the outer loop's desired angle (its derivatives are formed too).
        let o = outer_bounds(&self.outer, g)?;
        let pa = by("kpa", k.kpa, "kpa·e", k.kpa * (o.value + e.tilt))?;
        let da = by("kda", k.kda, "kda·φ̇", k.kda * e.euler_rate)?;
        let a = by(
            "att_integral_limit",
            k.att_integral_limit,
            "φ̈_c",
            pa + k.att_integral_limit + da,
        )?;
        nom("u2", t2, a / t2)?;
        nom("u3", t3, a / t3)?;
        // Yaw: ψ̈_c = ψ̈_d + kpy wrap(ψ_d − ψ) + kdy (ψ̇_d − ψ̇), u4 = ψ̈_c/θ4.
        let py = by("kpy", k.kpy, "kpy·e_ψ", k.kpy * core::f64::consts::PI)?;
        let dy = by("kdy", k.kdy, "kdy·ė_ψ", k.kdy * (e.yaw_rate + e.euler_rate))?;
        nom("u4", t4, (e.yaw_accel + py + dy) / t4)?;
        descent_bounds(
            &self.theta_nominal,
            &["theta_nominal"; 4],
            g,
            self.safety.descent_accel,
        )
    }
}

/// A snapshot of the last period.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PidStatus {
    /// Errors [e_z, ż − ż_d, φ_d − φ, φ̇, θ_d − θ, θ̇, wrap(ψ_d − ψ), ψ̇_d − ψ̇].
    pub errors: [f64; 8],
    /// Desired roll and pitch from the outer loop.
    pub desired_tilt: [f64; 2],
    /// Virtual inputs asked for.
    pub u: [f64; 4],
    /// Virtual inputs realised.
    pub u_applied: [f64; 4],
    /// Commands sent.
    pub w: [f64; 4],
    /// Flags (see [`super::flags`]).
    pub flags: u32,
}

/// The cascaded PID controller.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PidController {
    config: PidConfig,
    outer: OuterPid,
    /// ∫e_z, ∫(φ_d − φ), ∫(θ_d − θ).
    integrals: [f64; 3],
    supervisor: Supervisor,
    last_w: Commands,
    status: PidStatus,
}

impl PidController {
    /// A controller with a validated configuration.
    pub fn new(config: PidConfig) -> Result<Self, Error> {
        config.validate()?;
        Ok(Self {
            config,
            outer: OuterPid::new(config.outer)?,
            integrals: [0.0; 3],
            supervisor: Supervisor::new(config.safety)?,
            last_w: [0.0; 4],
            status: PidStatus::default(),
        })
    }

    /// Defaults for `v`.
    pub fn for_vehicle(v: &Vehicle) -> Result<Self, Error> {
        Self::new(PidConfig::for_vehicle(v))
    }

    /// The configuration.
    pub fn config(&self) -> &PidConfig {
        &self.config
    }

    /// Integrals to zero, the held command to zero.
    pub fn reset(&mut self) {
        self.outer.reset();
        self.integrals = [0.0; 3];
        self.supervisor.reset();
        self.last_w = [0.0; 4];
        self.status = PidStatus::default();
    }

    /// The last status.
    pub fn status(&self) -> &PidStatus {
        &self.status
    }

    /// True while the land detector says landed (integrators frozen).
    pub fn landed(&self) -> bool {
        self.supervisor.landed()
    }

    fn hold(&mut self, fl: u32) -> Commands {
        self.status.flags = fl;
        self.status.w = self.last_w;
        self.last_w
    }

    /// One control period. Bad or missing measurements go through the same supervisor as
    /// ARC's (hold, then failsafe descent); integrators are frozen whenever it says so.
    pub fn step(&mut self, m: &Measurement, r: &ReferenceSample, dt: f64) -> Commands {
        let (m, integrate, sup_flags) = match self.supervisor.assess(m, r, dt) {
            (Decision::Fly { measurement, adapt }, fl) => (measurement, adapt, fl),
            (Decision::Hold, fl) => return self.hold(fl),
            (Decision::Descend { attitude }, fl) => {
                let cfg = &self.config;
                let u = descent_command(
                    attitude.as_ref(),
                    &cfg.theta_nominal,
                    cfg.g,
                    cfg.safety.descent_accel,
                );
                let Mixed {
                    w,
                    u_applied,
                    flags: mf,
                } = mix(&u);
                self.last_w = w;
                self.status = PidStatus {
                    u,
                    u_applied,
                    w,
                    flags: fl | mf,
                    ..PidStatus::default()
                };
                return w;
            }
        };
        let m = &m;
        let cfg = &self.config;
        let (g, k, th) = (cfg.g, &cfg.gains, &cfg.theta_nominal);
        let [phi, theta, psi] = m.euler;
        let [phi_dot, theta_dot, psi_dot] = m.euler_rates();
        let [iz, iphi, itheta] = self.integrals;

        let ez = m.position[2] - r.z[0];
        let ezd = m.velocity[2] - r.z[1];
        let az = r.z[2] - k.kpz * ez - k.kiz * iz - k.kdz * ezd;
        let u1 = (g + az) / th[0];

        let out = self.outer.compute(&OuterInput {
            position: [m.position[0], m.position[1]],
            velocity: [m.velocity[0], m.velocity[1]],
            euler: m.euler,
            euler_rates: [phi_dot, theta_dot],
            x_ref: r.x,
            y_ref: r.y,
            g,
        });
        let e_phi = out.roll.value - phi;
        let e_theta = out.pitch.value - theta;
        let u2 = (k.kpa * e_phi + k.kia * iphi - k.kda * phi_dot) / th[1];
        let u3 = (k.kpa * e_theta + k.kia * itheta - k.kda * theta_dot) / th[2];
        let e_psi = wrap_angle(r.psi[0] - psi);
        let e_psid = r.psi[1] - psi_dot;
        let u4 = (r.psi[2] + k.kpy * e_psi + k.kdy * e_psid) / th[3];
        let u = [u1, u2, u3, u4];
        if !u.iter().all(|v| v.is_finite()) {
            return self.hold(flags::INPUT_REJECTED);
        }
        let Mixed {
            w,
            u_applied,
            flags: mut fl,
        } = mix(&u);
        fl |= sup_flags;
        if out.tilt_limited {
            fl |= flags::TILT_LIMITED;
        }
        // Anti-windup: clamp, and hold the altitude integral while thrust saturates.
        let thrust_sat = fl & (flags::ROTOR_SATURATED | flags::THRUST_LIMITED) != 0;
        let rates = if integrate {
            [if thrust_sat { 0.0 } else { ez }, e_phi, e_theta]
        } else {
            [0.0; 3]
        };
        for (i, (s, rate)) in self.integrals.iter_mut().zip(rates).enumerate() {
            let next = *s + dt * rate;
            if next.is_finite() {
                *s = next;
            }
            let lim = match i {
                0 if k.kiz > 0.0 => k.z_integral_limit / k.kiz,
                1 | 2 if k.kia > 0.0 => k.att_integral_limit / k.kia,
                _ => 0.0,
            };
            *s = clamp(*s, -lim, lim);
        }
        if integrate {
            self.outer.commit(&out, dt);
        }
        self.last_w = w;
        self.status = PidStatus {
            errors: [ez, ezd, e_phi, phi_dot, e_theta, theta_dot, e_psi, e_psid],
            desired_tilt: [out.roll.value, out.pitch.value],
            u,
            u_applied,
            w,
            flags: fl,
        };
        w
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hover_on_target_gives_hover_thrust() {
        let v = Vehicle::qball2();
        let mut c = PidController::for_vehicle(&v).unwrap();
        let m = Measurement {
            position: [0.0, 0.0, 1.0],
            ..Measurement::default()
        };
        let w = c.step(&m, &ReferenceSample::hold(0.0, 0.0, 1.0, 0.0), 1e-3);
        for wi in w {
            assert!((wi - v.hover_w2().sqrt()).abs() < 1e-12);
        }
    }

    #[test]
    fn rejects_bad_input_and_bad_gains() {
        let v = Vehicle::qball2();
        let mut c = PidController::for_vehicle(&v).unwrap();
        // A velocity missing from the first period on, with nothing to hold: failsafe descent,
        // thrust below hover, no integration.
        let mut m = Measurement::default();
        m.velocity[0] = f64::NAN;
        let w = c.step(&m, &ReferenceSample::hold(0.0, 0.0, 1.0, 0.0), 1e-3);
        assert!(c.status().flags & flags::FAILSAFE_DESCENT != 0);
        assert!(w.iter().all(|x| x.is_finite() && *x < v.hover_w2().sqrt()));
        // A bad dt holds that command.
        assert_eq!(
            c.step(
                &Measurement::default(),
                &ReferenceSample::hold(0.0, 0.0, 1.0, 0.0),
                f64::NAN
            ),
            w
        );
        assert!(c.status().flags & flags::INPUT_REJECTED != 0);
        let mut cfg = PidConfig::for_vehicle(&v);
        cfg.gains.kdz = -1.0;
        assert!(matches!(
            PidController::new(cfg),
            Err(Error::NotPositive { field: "kdz", .. })
        ));
    }

    #[test]
    fn gains_that_overflow_the_law_are_refused_naming_the_field() {
        // Issue 17: accepted, then every step rejected. The proof refuses them up front.
        let v = Vehicle::qball2();
        let field = |cfg: PidConfig| match PidController::new(cfg) {
            Err(Error::Unbounded { field, .. }) => Some(field),
            _ => None,
        };
        let mut cfg = PidConfig::for_vehicle(&v);
        cfg.gains.kpz = 1e160;
        cfg.gains.kdz = 1e160;
        assert_eq!(field(cfg), Some("kpz"));
        let mut cfg = PidConfig::for_vehicle(&v);
        cfg.theta_nominal = [5e-324; 4];
        assert_eq!(field(cfg), Some("theta_nominal"));
        let mut cfg = PidConfig::for_vehicle(&v);
        cfg.g = 1e300;
        assert_eq!(field(cfg), Some("g"));
        let mut cfg = PidConfig::for_vehicle(&v);
        cfg.gains.kda = 1e300;
        assert_eq!(field(cfg), Some("kda"));
        // The defaults and the tuned gains (python/quadarc/data/tuned_gains.json) pass.
        let mut cfg = PidConfig::for_vehicle(&v);
        assert!(PidController::new(cfg).is_ok());
        cfg.gains.kpa = 157.08117610110676;
        cfg.gains.kia = 31.416235220221353;
        cfg.gains.kda = 25.066405893235412;
        cfg.gains.kpz = 12.705407410843566;
        cfg.outer.kp = 1.749196066013549;
        assert!(PidController::new(cfg).is_ok());
    }
}
