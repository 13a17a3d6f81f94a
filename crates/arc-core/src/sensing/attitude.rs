//! The attitude Kalman filter: per Euler angle a two-state filter [angle, gyro bias], predicted
//! with the filtered gyro minus the estimated bias (turned into Euler rates by the inverse of
//! eq. 9), corrected by the accelerometer's tilt (roll, pitch) every period and by the
//! motion-capture angles (roll, pitch, yaw) whenever a frame arrives. The per-axis model treats
//! the bias as entering its own angle's rate, which holds near level flight.
//!
//! A frame `delay` periods late is compared with the estimate of its own time, kept in a ring
//! buffer, not with today's: fusing it as if it were current would pull the estimate back by
//! the latency and, at 50 ms, make the tilt the translational estimator rotates the
//! accelerometer with lag by a few milliradians during every manoeuvre. The gain is the present
//! covariance's; the bias part of the correction is integrated over the latency on its way to
//! now (docs/derivation.md §15). With `delay` = 0 the arithmetic is exactly the undelayed filter.

use nalgebra::Vector3;

use super::translational::MAX_DELAY_STEPS;
use crate::kinematics::euler_rates;
use crate::math::wrap_angle;

crate::param_set! {
    /// Tuning of the attitude filter.
    #[derive(Debug, Clone, Copy, PartialEq)]
    pub struct KfConfig (names "kf_", errors "kf.") {
        /// Noise of the rate that drives each angle (rad/s), process noise of the angle.
        rate_noise: f64 = 0.02, NonNegative, "rad/s";
        /// Random walk of the gyro bias (rad/s per √s).
        bias_walk: f64 = 1e-3, NonNegative, "rad/s/√s";
        /// Standard deviation assumed for the accelerometer's tilt (rad); large, because a
        /// drag-free quadrotor's accelerometer cannot see tilt while it accelerates.
        accel_angle_sigma: f64 = 0.2, Positive, "rad";
        /// Standard deviation assumed for the motion-capture angles (rad).
        mocap_angle_sigma: f64 = 3.5e-3, Positive, "rad";
        /// Initial standard deviation of the bias estimate (rad/s).
        initial_bias_sigma: f64 = 0.05, NonNegative, "rad/s";
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
struct Axis {
    angle: f64,
    bias: f64,
    p00: f64,
    p01: f64,
    p11: f64,
}

impl Axis {
    fn predict(&mut self, rate: f64, dt: f64, q_angle: f64, q_bias: f64) {
        self.angle += dt * rate;
        // F = [1 −dt; 0 1]: P ← F P Fᵀ + Q.
        let p00 = self.p00 - dt * (2.0 * self.p01) + dt * dt * self.p11 + q_angle;
        let p01 = self.p01 - dt * self.p11;
        self.p00 = p00;
        self.p01 = p01;
        self.p11 += q_bias;
    }

    /// Fuse an innovation of the angle `tau` s ago: its correction of the bias also changes
    /// the angle integrated since, by −τ δb. Returns the corrections (δa at the frame's time,
    /// δb), zero if they were not finite and so not applied.
    fn update(&mut self, innovation: f64, r: f64, tau: f64) -> (f64, f64) {
        let s = self.p00 + r;
        let (k0, k1) = (self.p00 / s, self.p01 / s);
        let (d0, db) = (k0 * innovation, k1 * innovation);
        let da = if tau > 0.0 { d0 - tau * db } else { d0 };
        let (a, b) = (self.angle + da, self.bias + db);
        if !(a.is_finite() && b.is_finite()) {
            return (0.0, 0.0);
        }
        self.angle = a;
        self.bias = b;
        // P ← (I − K H) P with H = [1 0].
        let (p00, p01, p11) = (self.p00, self.p01, self.p11);
        self.p00 = (1.0 - k0) * p00;
        self.p01 = (1.0 - k0) * p01;
        self.p11 = p11 - k1 * p01;
        (d0, db)
    }
}

/// The filter for roll, pitch and yaw.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AttitudeFilter {
    cfg: KfConfig,
    dt: f64,
    axes: [Axis; 3],
    initialised: bool,
    delay: usize,
    /// The angles of the last periods, before any frame was fused in them: slot `head` is now.
    past: [[f64; 3]; MAX_DELAY_STEPS],
    head: usize,
    filled: usize,
}

impl AttitudeFilter {
    /// A filter stepped every `dt` s whose frames arrive `delay` periods after they were taken
    /// (at most [`MAX_DELAY_STEPS`] − 1; larger is clamped, and the caller validates it: see
    /// [`super::translational::EstimatorConfig::delay_steps`]). It initialises at the first
    /// motion-capture frame.
    pub fn new(cfg: KfConfig, dt: f64, delay: usize) -> Self {
        let b2 = cfg.initial_bias_sigma * cfg.initial_bias_sigma;
        let a2 = cfg.mocap_angle_sigma * cfg.mocap_angle_sigma;
        let axis = Axis {
            angle: 0.0,
            bias: 0.0,
            p00: a2,
            p01: 0.0,
            p11: b2,
        };
        Self {
            cfg,
            dt,
            axes: [axis; 3],
            initialised: false,
            delay: delay.min(MAX_DELAY_STEPS - 1),
            past: [[0.0; 3]; MAX_DELAY_STEPS],
            head: 0,
            filled: 0,
        }
    }

    /// Frame latency compensated, in periods.
    pub fn delay_steps(&self) -> usize {
        self.delay
    }

    fn remember(&mut self) {
        self.head = (self.head + 1) % MAX_DELAY_STEPS;
        let now = self.axes.map(|a| a.angle);
        if let Some(slot) = self.past.get_mut(self.head) {
            *slot = now;
        }
        self.filled = (self.filled + 1).min(MAX_DELAY_STEPS);
    }

    /// The estimate `delay` periods ago (the oldest kept while the buffer fills).
    fn then(&self) -> (usize, [f64; 3]) {
        let back = self.delay.min(self.filled.saturating_sub(1));
        let idx = (self.head + MAX_DELAY_STEPS - back) % MAX_DELAY_STEPS;
        let a = self
            .past
            .get(idx)
            .copied()
            .unwrap_or_else(|| self.axes.map(|a| a.angle));
        (back, a)
    }

    /// Estimated [φ, θ, ψ] (ψ wrapped to (−π, π]).
    pub fn angles(&self) -> [f64; 3] {
        let [a, b, c] = &self.axes;
        [a.angle, b.angle, wrap_angle(c.angle)]
    }

    /// Estimated gyro bias (rad/s, body axes).
    pub fn bias(&self) -> [f64; 3] {
        let [a, b, c] = &self.axes;
        [a.bias, b.bias, c.bias]
    }

    /// One period: filtered gyro (rad/s), accelerometer tilt [φ, θ], and the motion-capture
    /// angles if a frame arrived.
    pub fn step(&mut self, gyro: [f64; 3], tilt: [f64; 2], mocap: Option<[f64; 3]>) {
        if !self.initialised {
            if let Some(m) = mocap {
                // The frame is `delay` periods old; with no rates integrated yet it stands
                // for now too.
                for (ax, a) in self.axes.iter_mut().zip(m) {
                    ax.angle = a;
                }
                self.initialised = true;
                self.remember();
            }
            return;
        }
        let [phi, theta, _] = self.angles();
        let b = self.bias();
        let rates = euler_rates(
            phi,
            theta,
            Vector3::new(gyro[0] - b[0], gyro[1] - b[1], gyro[2] - b[2]),
        );
        let dt = self.dt;
        let q_angle = (self.cfg.rate_noise * dt) * (self.cfg.rate_noise * dt);
        let q_bias = self.cfg.bias_walk * self.cfg.bias_walk * dt;
        for (ax, r) in self.axes.iter_mut().zip([rates.x, rates.y, rates.z]) {
            if r.is_finite() {
                ax.predict(r, dt, q_angle, q_bias);
            }
        }
        let ra = self.cfg.accel_angle_sigma * self.cfg.accel_angle_sigma;
        for (ax, z) in self.axes.iter_mut().zip(tilt) {
            if z.is_finite() {
                ax.update(z - ax.angle, ra, 0.0);
            }
        }
        self.remember();
        if let Some(m) = mocap {
            let rm = self.cfg.mocap_angle_sigma * self.cfg.mocap_angle_sigma;
            let (back, then) = self.then();
            let tau = back as f64 * dt;
            for (i, ((ax, z), a)) in self.axes.iter_mut().zip(m).zip(then).enumerate() {
                if !z.is_finite() {
                    continue;
                }
                let (d0, db) = ax.update(wrap_angle(z - a), rm, tau);
                // The kept estimates since the frame's time get the same correction, so that a
                // later frame of that stretch is not fused against what this one already fixed.
                for j in 0..back {
                    let idx = (self.head + MAX_DELAY_STEPS - j) % MAX_DELAY_STEPS;
                    if let Some(v) = self.past.get_mut(idx).and_then(|p| p.get_mut(i)) {
                        *v += d0 - (back - j) as f64 * dt * db;
                    }
                }
            }
        }
    }
}
