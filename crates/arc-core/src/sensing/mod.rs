//! Sensing and estimation like the QBall2's (paper Section IV): motion capture for position and
//! orientation at its own rate with noise and latency, velocities by filtered differentiation
//! of position, a gyro with noise and bias through a first-order 60 Hz low-pass, an
//! accelerometer with noise, and a Kalman filter for attitude fusing the gyro with the
//! accelerometer (roll, pitch) and the motion-capture orientation (roll, pitch, yaw). Position
//! and velocity come either from the frames (velocity by filtered differentiation) or, with
//! `estimator` set, from the translational Kalman filter of [`translational`], which fuses the
//! accelerometer with the frames and compensates their latency.
//!
//! A physical caveat the defaults respect: with thrust along body z and no aerodynamic drag,
//! the specific force an accelerometer measures is along body z whatever the tilt, so the
//! accelerometer's tilt reading is right only while the vehicle does not accelerate
//! horizontally. It is therefore weighted lightly against the motion-capture angles.
//!
//! Randomness comes from [`crate::rng::Rng`] with one stream per sensor: a seed gives the same
//! bits on every platform.

pub mod attitude;
pub mod translational;

use nalgebra::Vector3;

use crate::error::{positive, Error};
use crate::kinematics::rotation;
use crate::math::{atan2, exp, sqrt, wrap_angle};
use crate::measurement::Measurement;
use crate::rng::Rng;
use crate::state::{State, P, PHI, PSI, Q, R, THETA, X, Y, Z};
use attitude::{AttitudeFilter, KfConfig};

/// How many motion-capture dropout intervals one configuration holds.
pub const MAX_DROPOUTS: usize = 4;

/// Longest motion-capture latency the ring buffer holds, in control periods.
pub const MAX_LATENCY_STEPS: usize = 256;

crate::param_set! {
    /// Parameters of the sensing chain. Units: Hz, s, m, rad, rad/s, m/s². Defaults:
    /// OptiTrack-like motion capture at 100 Hz with 10 ms latency, 0.2 mm and 0.2° noise,
    /// velocity low-passed at 10 Hz; 0.01 rad/s gyro noise, no bias, 60 Hz low-pass;
    /// 0.05 m/s² accelerometer noise. (With 0.5 mm position noise the differentiated velocity is
    /// noisy enough to bias ARC's θ̂1 by its correlation with ż: see docs/experiment.md.)
    #[derive(Debug, Clone, Copy, PartialEq)]
    pub struct SensingConfig (names "", errors "") {
        /// Age (s) beyond which the last frame no longer counts: position and velocity are then
        /// reported missing (NaN), which the controller's failsafe handles.
        max_frame_age: f64 = 0.1, Positive, "s";
        /// Motion-capture frame rate (Hz).
        mocap_rate: f64 = 100.0, Positive, "Hz";
        /// Motion-capture latency (s), rounded to whole control periods.
        mocap_latency: f64 = 0.01, NonNegative, "s";
        /// Standard deviation of each position coordinate (m).
        mocap_position_noise: f64 = 2e-4, NonNegative, "m";
        /// Standard deviation of each orientation angle (rad).
        mocap_angle_noise: f64 = 3.5e-3, NonNegative, "rad";
        /// Cut-off of the low-pass on the differentiated position (Hz).
        velocity_cutoff: f64 = 10.0, Positive, "Hz";
        /// Gyro white noise, standard deviation per sample (rad/s).
        gyro_noise: f64 = 0.01, NonNegative, "rad/s";
        /// Constant gyro bias (rad/s).
        gyro_bias: [f64; 3] = 0.0, Finite, "rad/s";
        /// Cut-off of the gyro's first-order low-pass (Hz); the paper's 60 Hz.
        gyro_cutoff: f64 = 60.0, Positive, "Hz";
        /// Accelerometer white noise, standard deviation per sample (m/s²).
        accel_noise: f64 = 0.05, NonNegative, "m/s²";
    }
    extra {
        /// The attitude filter's tuning.
        kf: KfConfig = KfConfig::default();
        /// Intervals [start, end) (s) in which no motion-capture frame arrives.
        dropouts: [Option<(f64, f64)>; MAX_DROPOUTS] = [None; MAX_DROPOUTS];
        /// What the translational estimator assumes (the default), or None for the QBall2's
        /// own chain: position from the last frame, velocity by filtered differentiation (kept
        /// so that the two can be compared).
        estimator: Option<translational::EstimatorConfig> =
            Some(translational::EstimatorConfig::default());
    }
}

impl SensingConfig {
    /// Check every field: the table, then the dropouts, then the filter's tuning.
    pub fn validate(&self) -> Result<(), Error> {
        self.validate_params()?;
        for (a, b) in self.dropouts.iter().flatten() {
            crate::error::ordered("dropouts", *a, *b)?;
        }
        if let Some(e) = &self.estimator {
            e.validate()?;
        }
        self.kf.validate()
    }
}

/// The acceleration in the world frame (m/s², z up) that the translational estimator predicts
/// with: the accelerometer's specific force `f` (body frame) rotated by the attitude estimate
/// `euler` (φ, θ, ψ), gravity `g` added back. A flight computer that runs the estimator itself
/// (crates/arc-firmware) calls this to get the same bits as [`SensorSuite`].
pub fn world_acceleration(euler: [f64; 3], f: [f64; 3], g: f64) -> [f64; 3] {
    let r = rotation(euler[0], euler[1], euler[2]);
    let a = r * Vector3::from(f) - Vector3::new(0.0, 0.0, g);
    [a.x, a.y, a.z]
}

#[derive(Debug, Clone, Copy, PartialEq, Default)]
struct Truth {
    position: [f64; 3],
    euler: [f64; 3],
}

/// What the sensing chain reports besides the measurement.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SensingStatus {
    /// A new motion-capture frame arrived this period.
    pub new_frame: bool,
    /// Age of the last frame (s; with the estimator, of the last fused one); position and
    /// velocity are missing beyond `max_frame_age`.
    pub frame_age: f64,
    /// Estimated gyro bias (rad/s).
    pub gyro_bias: [f64; 3],
    /// The filtered gyro before bias removal (rad/s).
    pub gyro_filtered: [f64; 3],
    /// The accelerometer's specific force (m/s², body frame).
    pub accel: [f64; 3],
}

/// The sensing chain: true state in, what the flight computer would estimate out.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SensorSuite {
    cfg: SensingConfig,
    dt: f64,
    frame_every: u64,
    latency_steps: usize,
    buffer: [Truth; MAX_LATENCY_STEPS],
    head: usize,
    filled: usize,
    k: u64,
    rng_mocap: Rng,
    rng_gyro: Rng,
    rng_accel: Rng,
    position: [f64; 3],
    last_frame_position: Option<[f64; 3]>,
    last_frame_k: Option<u64>,
    velocity: [f64; 3],
    gyro_f: Option<[f64; 3]>,
    attitude: AttitudeFilter,
    translational: Option<translational::TranslationalEstimator>,
    g: f64,
    status: SensingStatus,
}

impl SensorSuite {
    /// A sensing chain sampled every `dt` s, with noise from `seed`.
    pub fn new(cfg: SensingConfig, dt: f64, g: f64, seed: u64) -> Result<Self, Error> {
        Self::build(cfg, dt, g, seed, true)
    }

    /// The sensors and the attitude filter of `cfg` for a flight computer that runs the
    /// translational estimator of `cfg.estimator` itself: the attitude filter compensates the
    /// latency that estimator assumes, as in [`SensorSuite::new`], but position and velocity
    /// come from the frames (the estimator is not run here).
    pub fn without_estimator(
        cfg: SensingConfig,
        dt: f64,
        g: f64,
        seed: u64,
    ) -> Result<Self, Error> {
        Self::build(cfg, dt, g, seed, false)
    }

    fn build(
        cfg: SensingConfig,
        dt: f64,
        g: f64,
        seed: u64,
        run_estimator: bool,
    ) -> Result<Self, Error> {
        cfg.validate()?;
        let dt = positive("dt", dt)?;
        let frame_every = libm::round(1.0 / (cfg.mocap_rate * dt)).max(1.0) as u64;
        let latency_steps = libm::round(cfg.mocap_latency / dt) as usize;
        if latency_steps >= MAX_LATENCY_STEPS {
            return Err(Error::OutOfRange {
                field: "mocap_latency",
                value: cfg.mocap_latency,
                min: 0.0,
                max: (MAX_LATENCY_STEPS - 1) as f64 * dt,
            });
        }
        Ok(Self {
            cfg,
            dt,
            frame_every,
            latency_steps,
            buffer: [Truth::default(); MAX_LATENCY_STEPS],
            head: 0,
            filled: 0,
            k: 0,
            rng_mocap: Rng::new(seed, 1),
            rng_gyro: Rng::new(seed, 2),
            rng_accel: Rng::new(seed, 3),
            position: [0.0; 3],
            last_frame_position: None,
            last_frame_k: None,
            velocity: [0.0; 3],
            gyro_f: None,
            // The frames' angles are as late as their positions: the latency the estimator
            // assumes. With the differentiator none is assumed.
            attitude: AttitudeFilter::new(
                cfg.kf,
                dt,
                match &cfg.estimator {
                    Some(e) => e.delay_steps(dt)?,
                    None => 0,
                },
            ),
            translational: match cfg.estimator {
                Some(e) if run_estimator => {
                    Some(translational::TranslationalEstimator::new(e, dt)?)
                }
                _ => None,
            },
            g,
            status: SensingStatus::default(),
        })
    }

    /// The configuration.
    pub fn config(&self) -> &SensingConfig {
        &self.cfg
    }

    /// The translational estimator, when the configuration has one.
    pub fn estimator(&self) -> Option<&translational::TranslationalEstimator> {
        self.translational.as_ref()
    }

    /// The last status.
    pub fn status(&self) -> &SensingStatus {
        &self.status
    }

    /// One control period: the true state and the true inertial acceleration (m/s²) now; the
    /// estimate the controller sees.
    pub fn measure(&mut self, s: &State, accel: [f64; 3]) -> Measurement {
        // Motion capture: remember the truth, take a frame from `latency_steps` ago.
        if let Some(slot) = self.buffer.get_mut(self.head) {
            *slot = Truth {
                position: [s[X], s[Y], s[Z]],
                euler: [s[PHI], s[THETA], s[PSI]],
            };
        }
        self.filled = (self.filled + 1).min(MAX_LATENCY_STEPS);
        let back = self.latency_steps.min(self.filled - 1);
        let idx = (self.head + MAX_LATENCY_STEPS - back) % MAX_LATENCY_STEPS;
        self.head = (self.head + 1) % MAX_LATENCY_STEPS;
        let t = self.k as f64 * self.dt;
        let dropped = self
            .cfg
            .dropouts
            .iter()
            .flatten()
            .any(|(a, b)| t >= *a && t < *b);
        let new_frame = self.k % self.frame_every == 0 && !dropped;
        let mut mocap_angles = None;
        if new_frame {
            let truth = self.buffer.get(idx).copied().unwrap_or_default();
            let (sp, sa) = (self.cfg.mocap_position_noise, self.cfg.mocap_angle_noise);
            let p = truth.position.map(|v| v + sp * self.rng_mocap.normal());
            let a = truth.euler.map(|v| v + sa * self.rng_mocap.normal());
            // With the estimator the differentiated velocity is not used: not computed.
            let differentiate = self.translational.is_none();
            if let (true, Some(prev), Some(kp)) =
                (differentiate, self.last_frame_position, self.last_frame_k)
            {
                // The interval since the last frame that arrived (longer after a dropout).
                let h = (self.k - kp) as f64 * self.dt;
                let alpha = 1.0 - exp(-2.0 * core::f64::consts::PI * self.cfg.velocity_cutoff * h);
                for ((v, pn), pp) in self.velocity.iter_mut().zip(p).zip(prev) {
                    *v += alpha * ((pn - pp) / h - *v);
                }
            }
            self.last_frame_position = Some(p);
            self.last_frame_k = Some(self.k);
            self.position = p;
            mocap_angles = Some([a[0], a[1], wrap_angle(a[2])]);
        }

        // Gyro: truth + bias + noise through the first-order low-pass.
        let sg = self.cfg.gyro_noise;
        let b = self.cfg.gyro_bias;
        let raw = [
            s[P] + b[0] + sg * self.rng_gyro.normal(),
            s[Q] + b[1] + sg * self.rng_gyro.normal(),
            s[R] + b[2] + sg * self.rng_gyro.normal(),
        ];
        let alpha = 1.0 - exp(-2.0 * core::f64::consts::PI * self.cfg.gyro_cutoff * self.dt);
        let gf = match self.gyro_f {
            None => raw,
            Some(prev) => {
                let mut out = prev;
                for (o, r) in out.iter_mut().zip(raw) {
                    *o += alpha * (r - *o);
                }
                out
            }
        };
        self.gyro_f = Some(gf);

        // Accelerometer: specific force Rᵀ(a + g e3) in the body frame, plus noise.
        let rot = rotation(s[PHI], s[THETA], s[PSI]);
        let f = rot.transpose() * (Vector3::from(accel) + Vector3::new(0.0, 0.0, self.g));
        let sa = self.cfg.accel_noise;
        let fm = [
            f.x + sa * self.rng_accel.normal(),
            f.y + sa * self.rng_accel.normal(),
            f.z + sa * self.rng_accel.normal(),
        ];
        // Tilt from the specific force: f = g [−cφsθ, sφ, cφcθ] at rest.
        let tilt = [
            atan2(fm[1], sqrt(fm[0] * fm[0] + fm[2] * fm[2])),
            atan2(-fm[0], fm[2]),
        ];

        self.attitude.step(gf, tilt, mocap_angles);
        let est = self.attitude.angles();
        let bias = self.attitude.bias();
        let a_world = world_acceleration(est, fm, self.g);
        if let Some(tr) = &mut self.translational {
            // The acceleration over the period that ends now.
            if self.k > 0 {
                tr.predict(a_world);
            }
            if new_frame {
                tr.correct(self.position);
            }
        }
        let frame_age = match self.last_frame_k {
            Some(kp) => (self.k - kp) as f64 * self.dt,
            None => f64::INFINITY,
        };
        self.k += 1;
        self.status = SensingStatus {
            new_frame,
            frame_age,
            gyro_bias: bias,
            gyro_filtered: gf,
            accel: fm,
        };
        // With the estimator, a frame counts once fused: one it rejects is not fresh.
        // The acceleration handed on: with the estimator its bias-corrected world acceleration
        // (v̇ = a − b), without it the accelerometer's, rotated to the world frame.
        let (position, velocity, frame_age, acceleration) = match &self.translational {
            Some(tr) => (
                tr.position(),
                tr.velocity(),
                match tr.periods_since_fused() {
                    u64::MAX => f64::INFINITY,
                    n => n as f64 * self.dt,
                },
                {
                    let b = tr.bias();
                    [a_world[0] - b[0], a_world[1] - b[1], a_world[2] - b[2]]
                },
            ),
            None => (self.position, self.velocity, frame_age, a_world),
        };
        self.status.frame_age = frame_age;
        let fresh = frame_age <= self.cfg.max_frame_age;
        Measurement {
            position: if fresh { position } else { [f64::NAN; 3] },
            velocity: if fresh { velocity } else { [f64::NAN; 3] },
            euler: est,
            body_rates: [gf[0] - bias[0], gf[1] - bias[1], gf[2] - bias[2]],
            acceleration,
        }
    }
}

#[cfg(test)]
mod tests;
