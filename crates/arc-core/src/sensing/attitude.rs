//! The attitude Kalman filter: per Euler angle a two-state filter [angle, gyro bias], predicted
//! with the filtered gyro minus the estimated bias (turned into Euler rates by the inverse of
//! eq. 9), corrected by the accelerometer's tilt (roll, pitch) every period and by the
//! motion-capture angles (roll, pitch, yaw) whenever a frame arrives. The per-axis model treats
//! the bias as entering its own angle's rate, which holds near level flight.

use nalgebra::Vector3;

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

    fn update(&mut self, innovation: f64, r: f64) {
        let s = self.p00 + r;
        let (k0, k1) = (self.p00 / s, self.p01 / s);
        let (a, b) = (self.angle + k0 * innovation, self.bias + k1 * innovation);
        if !(a.is_finite() && b.is_finite()) {
            return;
        }
        self.angle = a;
        self.bias = b;
        // P ← (I − K H) P with H = [1 0].
        let (p00, p01, p11) = (self.p00, self.p01, self.p11);
        self.p00 = (1.0 - k0) * p00;
        self.p01 = (1.0 - k0) * p01;
        self.p11 = p11 - k1 * p01;
    }
}

/// The filter for roll, pitch and yaw.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AttitudeFilter {
    cfg: KfConfig,
    dt: f64,
    axes: [Axis; 3],
    initialised: bool,
}

impl AttitudeFilter {
    /// A filter stepped every `dt` s; it initialises at the first motion-capture frame.
    pub fn new(cfg: KfConfig, dt: f64) -> Self {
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
        }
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
                for (ax, a) in self.axes.iter_mut().zip(m) {
                    ax.angle = a;
                }
                self.initialised = true;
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
                ax.update(z - ax.angle, ra);
            }
        }
        if let Some(m) = mocap {
            let rm = self.cfg.mocap_angle_sigma * self.cfg.mocap_angle_sigma;
            for (ax, z) in self.axes.iter_mut().zip(m) {
                if z.is_finite() {
                    ax.update(wrap_angle(z - ax.angle), rm);
                }
            }
        }
    }
}
