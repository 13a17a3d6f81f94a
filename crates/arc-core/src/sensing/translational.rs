//! The translational estimator: position, velocity and accelerometer bias from the
//! accelerometer (predicted at the control rate) and motion-capture positions (corrected at the
//! frames' own rate), with the frames' latency compensated and outliers gated.
//!
//! Three decoupled filters, one per world axis, each over x = [p, v, b]: b is the axis's
//! accelerometer bias expressed in the world frame. Between samples the acceleration is held:
//!
//! ```text
//! x_{k+1} = F(h) x_k + G(h) a_k,   F(τ) = [1 τ −τ²/2; 0 1 −τ; 0 0 1],   G(τ) = [τ²/2, τ, 0]
//! ```
//!
//! with a_k the measured acceleration (specific force rotated to the world frame, gravity added
//! back). Process noise: the acceleration's white noise (σ_a per sample, entering through G) and
//! a random walk of the bias (σ_b per √s). F is exact for any τ (the model's A is nilpotent),
//! which is what makes the latency compensation cheap.
//!
//! Latency: a frame arriving now was taken d = `latency`/h periods ago. The filter therefore
//! runs on a *delayed horizon*, at t − d·h, where every frame meets the state of its own time:
//! it predicts that state with the accelerations of d periods ago (a ring buffer of
//! accelerations, three numbers a period) and fuses the frame there as an ordinary, exact
//! Kalman update. What the controller needs is the state now: an output predictor runs the same
//! model with the newest accelerations, and each correction δ made on the horizon is carried to
//! it as F(d·h)·δ, which keeps it equal to the horizon state propagated through the last d
//! accelerations, in O(1) a period. (PX4's EKF2 uses a delayed horizon too, with an output
//! complementary filter; a buffer of states with the gain of the current covariance would be
//! cheaper still but not optimal: its innovation variance would not be the innovations'.)
//!
//! So the covariance is the exact one: at frames the prior is the steady state of the discrete
//! Riccati equation lifted over one frame interval, and the normalised innovations squared are
//! χ² distributed (tests/test_estimator.py checks both with scipy). A frame whose NIS, summed
//! over the three axes (3 degrees of freedom), exceeds the gate is rejected and changes
//! nothing; a frame rejected when none was fused for `reset_after` s (a run of rejections, or a
//! dropout) resets the filter to it.
//!
//! The anchors: Mueller, Hamer and D'Andrea, "A Kalman filter for robot localization using
//! ultra-wideband range measurements", ICRA 2015 (the Crazyflie's kalman_core.c), and PX4
//! EKF2's external-vision fusion (a delay buffer, innovation gates, resets). Ideas only.

use crate::error::{positive, Error};
use crate::math::max;

/// Longest latency the filter compensates, in control periods (its buffer of accelerations).
pub const MAX_DELAY_STEPS: usize = 128;

crate::param_set! {
    /// What the filter assumes: its noise model, the frames' latency and its gate. Separate from
    /// the truth the simulator draws, so that a mis-specified filter can be studied. Defaults
    /// matched to the QBall2-like sensing (0.05 m/s² accelerometer noise, 0.2 mm frames 10 ms
    /// late); the gate at χ²(3)'s 0.999 quantile; a reset after 0.5 s without a fused frame.
    #[derive(Debug, Clone, Copy, PartialEq)]
    pub struct EstimatorConfig (names "", errors "estimator.") {
        /// Accelerometer white noise the filter assumes, per sample and axis (m/s²).
        accel_noise: f64 = 0.05, NonNegative, "m/s²";
        /// Random walk of the accelerometer bias (m/s² per √s).
        bias_walk: f64 = 0.01, NonNegative, "m/s²/√s";
        /// Motion-capture position noise the filter assumes, per coordinate (m).
        position_noise: f64 = 2e-4, Positive, "m";
        /// Latency of the frames the filter compensates (s): a whole number of control periods.
        latency: f64 = 0.01, NonNegative, "s";
        /// Initial standard deviation of the position (m).
        initial_position_sigma: f64 = 0.01, Positive, "m";
        /// Initial standard deviation of the velocity (m/s): the filter may start moving.
        initial_velocity_sigma: f64 = 1.0, Positive, "m/s";
        /// Initial standard deviation of the accelerometer bias (m/s²).
        initial_bias_sigma: f64 = 0.2, Positive, "m/s²";
        /// Largest normalised innovation squared of a frame (three axes) that is fused.
        nis_gate: f64 = 16.27, Positive, "1";
        /// A frame the gate rejects when none was fused for this long (s) resets the filter.
        /// Five frames at 100 Hz: well under the controller's `max_frame_age` (0.1 s), so that
        /// an estimate that has left the frames (a wrong tilt rotating the accelerometer, say)
        /// restarts from them before the position is declared stale; mocap outliers come
        /// alone, not five in a row.
        reset_after: f64 = 0.05, Positive, "s";
    }
}

impl EstimatorConfig {
    /// The latency in whole control periods of `dt`, or an error naming the largest allowed.
    pub fn delay_steps(&self, dt: f64) -> Result<usize, Error> {
        let dt = positive("dt", dt)?;
        let steps = self.latency / dt;
        let whole = libm::round(steps);
        let largest = (MAX_DELAY_STEPS - 1) as f64 * dt;
        if !(0.0..=(MAX_DELAY_STEPS - 1) as f64).contains(&whole)
            || crate::math::abs(steps - whole) > 1e-6 * max(1.0, whole)
        {
            return Err(Error::OutOfRange {
                field: "estimator.latency (a whole number of control periods)",
                value: self.latency,
                min: 0.0,
                max: largest,
            });
        }
        Ok(whole as usize)
    }
}

/// One axis: the state [p, v, b] and its covariance (symmetric, kept as six numbers).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
struct Axis {
    x: [f64; 3],
    /// [P_pp, P_pv, P_pb, P_vv, P_vb, P_bb].
    p: [f64; 6],
}

/// x ← F(τ) x.
#[inline]
fn carry(x: &mut [f64; 3], tau: f64) {
    let [p, v, b] = *x;
    x[0] = p + tau * v - 0.5 * tau * tau * b;
    x[1] = v - tau * b;
}

/// x ← F(h) x + G(h) a.
#[inline]
fn advance(x: &mut [f64; 3], a: f64, h: f64) {
    carry(x, h);
    x[0] += 0.5 * h * h * a;
    x[1] += h * a;
}

impl Axis {
    /// One period of h with the acceleration a held; process noise q_a (accelerations²) and q_b
    /// (bias² over the period).
    fn predict(&mut self, a: f64, h: f64, q_a: f64, q_b: f64) {
        advance(&mut self.x, a, h);
        // P ← F P Fᵀ + G Gᵀ q_a + diag(0, 0, q_b), written out for the sparse F.
        let [pp, pv, pb, vv, vb, bb] = self.p;
        let c = -0.5 * h * h;
        // Rows of F P: r0 = P0 + h P1 + c P2, r1 = P1 − h P2, r2 = P2.
        let (r00, r01, r02) = (
            pp + h * pv + c * pb,
            pv + h * vv + c * vb,
            pb + h * vb + c * bb,
        );
        let (r11, r12) = (vv - h * vb, vb - h * bb);
        let g0 = 0.5 * h * h;
        self.p = [
            r00 + h * r01 + c * r02 + g0 * g0 * q_a,
            r01 - h * r02 + g0 * h * q_a,
            r02,
            r11 - h * r12 + h * h * q_a,
            r12,
            bb + q_b,
        ];
    }

    /// The gain and innovation variance of a position measurement with variance r.
    fn gain(&self, r: f64) -> ([f64; 3], f64) {
        let s = self.p[0] + r;
        ([self.p[0] / s, self.p[1] / s, self.p[2] / s], s)
    }

    /// P ← (I − K H) P for H = [1 0 0].
    fn update_covariance(&mut self, k: &[f64; 3]) {
        let [pp, pv, pb, vv, vb, bb] = self.p;
        self.p = [
            pp - k[0] * pp,
            pv - k[0] * pv,
            pb - k[0] * pb,
            vv - k[1] * pv,
            vb - k[1] * pb,
            bb - k[2] * pb,
        ];
    }
}

/// What the filter did with the last frame, for the caller to read.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct EstimatorStatus {
    /// Innovation of the last frame, per axis (m): frame − estimate of its time.
    pub innovation: [f64; 3],
    /// Its variance per axis (m²).
    pub innovation_variance: [f64; 3],
    /// Normalised innovation squared of the last frame, summed over the axes.
    pub nis: f64,
    /// Frames fused.
    pub fused: u64,
    /// Frames rejected by the gate.
    pub rejected: u64,
    /// Frames refused as unusable (non-finite, or a second frame in one period).
    pub unusable: u64,
    /// Resets to a frame after `reset_after` s without a fused one.
    pub resets: u64,
    /// Periods whose acceleration was not finite (the filter coasted on zero).
    pub accel_rejected: u64,
    /// The last frame was fused.
    pub last_fused: bool,
}

/// The filter.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TranslationalEstimator {
    cfg: EstimatorConfig,
    dt: f64,
    delay: usize,
    q_a: f64,
    q_b: f64,
    r: f64,
    /// The filter on the delayed horizon t − d·h.
    horizon: [Axis; 3],
    /// The output predictor: the horizon carried to now.
    now: [[f64; 3]; 3],
    /// The accelerations of the last MAX_DELAY_STEPS periods; `head` is the newest.
    accel: [[f64; 3]; MAX_DELAY_STEPS],
    head: usize,
    initialised: bool,
    frame_this_period: bool,
    /// Periods since the last fused frame arrived.
    since_fused: u64,
    status: EstimatorStatus,
}

impl TranslationalEstimator {
    /// A filter stepped every `dt` s (validated; the latency must be whole periods).
    pub fn new(cfg: EstimatorConfig, dt: f64) -> Result<Self, Error> {
        cfg.validate()?;
        let delay = cfg.delay_steps(dt)?;
        let mut f = Self {
            cfg,
            dt,
            delay,
            q_a: cfg.accel_noise * cfg.accel_noise,
            q_b: cfg.bias_walk * cfg.bias_walk * dt,
            r: cfg.position_noise * cfg.position_noise,
            horizon: [Axis::default(); 3],
            now: [[0.0; 3]; 3],
            accel: [[0.0; 3]; MAX_DELAY_STEPS],
            head: 0,
            initialised: false,
            frame_this_period: false,
            since_fused: u64::MAX,
            status: EstimatorStatus::default(),
        };
        f.reset_covariance();
        Ok(f)
    }

    fn reset_covariance(&mut self) {
        let c = &self.cfg;
        let (sp, sv, sb) = (
            c.initial_position_sigma,
            c.initial_velocity_sigma,
            c.initial_bias_sigma,
        );
        for a in &mut self.horizon {
            a.p = [sp * sp, 0.0, 0.0, sv * sv, 0.0, sb * sb];
        }
    }

    /// The configuration.
    pub fn config(&self) -> &EstimatorConfig {
        &self.cfg
    }

    /// The latency compensated, in control periods.
    pub fn delay_steps(&self) -> usize {
        self.delay
    }

    /// The status after the last frame.
    pub fn status(&self) -> &EstimatorStatus {
        &self.status
    }

    /// True once a first frame has set the position; before, the estimates are NaN.
    pub fn initialised(&self) -> bool {
        self.initialised
    }

    fn out(&self, i: usize) -> [f64; 3] {
        if self.initialised {
            self.now.map(|x| x.get(i).copied().unwrap_or(f64::NAN))
        } else {
            [f64::NAN; 3]
        }
    }

    /// Position estimate now (m).
    pub fn position(&self) -> [f64; 3] {
        self.out(0)
    }

    /// Velocity estimate now (m/s).
    pub fn velocity(&self) -> [f64; 3] {
        self.out(1)
    }

    /// Accelerometer bias estimate, world frame (m/s²).
    pub fn bias(&self) -> [f64; 3] {
        self.out(2)
    }

    /// Covariance of each axis on the horizon, as [P_pp, P_pv, P_pb, P_vv, P_vb, P_bb].
    pub fn covariance(&self) -> [[f64; 6]; 3] {
        self.horizon.map(|a| a.p)
    }

    /// Periods since the last fused frame arrived (u64::MAX before the first).
    pub fn periods_since_fused(&self) -> u64 {
        self.since_fused
    }

    /// The acceleration of `back` periods before the newest (zero beyond the buffer).
    fn accel_back(&self, back: usize) -> [f64; 3] {
        let idx = (self.head + MAX_DELAY_STEPS - back % MAX_DELAY_STEPS) % MAX_DELAY_STEPS;
        self.accel.get(idx).copied().unwrap_or([0.0; 3])
    }

    /// One control period: the world-frame acceleration measured over it (specific force
    /// rotated by the attitude estimate, gravity added back; m/s²). A non-finite input is not
    /// used: the filter coasts on a zero acceleration and counts it in the status.
    pub fn predict(&mut self, accel: [f64; 3]) {
        let usable = accel.iter().all(|v| v.is_finite());
        if !usable {
            self.status.accel_rejected += 1;
        }
        let a = if usable { accel } else { [0.0; 3] };
        self.head = (self.head + 1) % MAX_DELAY_STEPS;
        if let Some(slot) = self.accel.get_mut(self.head) {
            *slot = a;
        }
        self.frame_this_period = false;
        self.since_fused = self.since_fused.saturating_add(1);
        if !self.initialised {
            return;
        }
        let (h, q_a, q_b) = (self.dt, self.q_a, self.q_b);
        let old = self.accel_back(self.delay);
        for ((ax, x), (an, ao)) in self
            .horizon
            .iter_mut()
            .zip(self.now.iter_mut())
            .zip(a.iter().zip(old))
        {
            ax.predict(ao, h, q_a, q_b);
            advance(x, *an, h);
        }
    }

    /// A motion-capture position arriving now, taken `latency` ago (the configuration's).
    /// Returns true if it was fused (or set the first estimate). A non-finite frame, or a
    /// second frame in the same period, is refused and changes nothing.
    pub fn correct(&mut self, position: [f64; 3]) -> bool {
        let finite = position.iter().all(|v| v.is_finite());
        self.status.last_fused = false;
        if !finite || self.frame_this_period {
            self.status.unusable += 1;
            return false;
        }
        self.frame_this_period = true;
        if !self.initialised {
            self.reset_to(position);
            return true;
        }
        let mut nis = 0.0;
        for (i, (ax, z)) in self.horizon.iter().zip(position).enumerate() {
            let (_, var) = ax.gain(self.r);
            let y = z - ax.x[0];
            if let (Some(a), Some(b)) = (
                self.status.innovation.get_mut(i),
                self.status.innovation_variance.get_mut(i),
            ) {
                *a = y;
                *b = var;
            }
            nis += y * y / var;
        }
        self.status.nis = nis;
        // A NaN NIS (an overflowing innovation) is rejected too.
        if nis.is_nan() || nis > self.cfg.nis_gate {
            self.status.rejected += 1;
            // Long without a fused frame (rejections or a dropout): the estimate has drifted
            // from the frames, so it restarts from this one.
            if self.since_fused as f64 * self.dt >= self.cfg.reset_after {
                self.reset_to(position);
                self.status.resets += 1;
                return true;
            }
            return false;
        }
        let tau = self.delay as f64 * self.dt;
        for ((ax, x), y) in self
            .horizon
            .iter_mut()
            .zip(self.now.iter_mut())
            .zip(self.status.innovation)
        {
            let (k, _) = ax.gain(self.r);
            let mut d = [k[0] * y, k[1] * y, k[2] * y];
            ax.x[0] += d[0];
            ax.x[1] += d[1];
            ax.x[2] += d[2];
            ax.update_covariance(&k);
            // The same correction, carried from the horizon to now.
            carry(&mut d, tau);
            x[0] += d[0];
            x[1] += d[1];
            x[2] += d[2];
        }
        self.since_fused = 0;
        self.status.fused += 1;
        self.status.last_fused = true;
        true
    }

    /// The horizon's position to the frame (velocity and bias kept, zero at the first frame),
    /// its covariance to the initial one, and the output predictor replayed from it through the
    /// buffered accelerations (O(latency), only here).
    fn reset_to(&mut self, position: [f64; 3]) {
        for (ax, p) in self.horizon.iter_mut().zip(position) {
            ax.x[0] = p;
            if !self.initialised {
                ax.x[1] = 0.0;
                ax.x[2] = 0.0;
            }
        }
        self.initialised = true;
        self.reset_covariance();
        let h = self.dt;
        let mut now = self.horizon.map(|a| a.x);
        for back in (0..self.delay).rev() {
            let a = self.accel_back(back);
            for (x, ai) in now.iter_mut().zip(a) {
                advance(x, ai, h);
            }
        }
        self.now = now;
        self.since_fused = 0;
        self.status.last_fused = true;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const DT: f64 = 1e-3;

    fn filter(latency: f64) -> TranslationalEstimator {
        let cfg = EstimatorConfig {
            latency,
            ..EstimatorConfig::default()
        };
        TranslationalEstimator::new(cfg, DT).unwrap()
    }

    /// Fly a truth p(t) = p0 + v t + a t²/2 per axis for `n` periods, a frame every 10 periods
    /// taken `delay` periods before it arrives; noise-free.
    fn fly(f: &mut TranslationalEstimator, n: usize, p0: [f64; 3], v: [f64; 3], a: [f64; 3]) {
        let d = f.delay_steps();
        let truth = |k: usize| -> [f64; 3] {
            let t = k as f64 * DT;
            [0, 1, 2].map(|i| p0[i] + v[i] * t + 0.5 * a[i] * t * t)
        };
        for k in 0..n {
            if k > 0 {
                f.predict(a);
            }
            if k % 10 == 0 && k >= d {
                f.correct(truth(k - d));
            }
        }
    }

    #[test]
    fn latency_must_be_whole_periods_within_the_buffer() {
        assert_eq!(filter(0.05).delay_steps(), 50);
        let e = TranslationalEstimator::new(
            EstimatorConfig {
                latency: 0.0105,
                ..EstimatorConfig::default()
            },
            DT,
        )
        .unwrap_err();
        assert!(matches!(e, Error::OutOfRange { max, .. } if (max - 0.127).abs() < 1e-12));
        assert!(TranslationalEstimator::new(
            EstimatorConfig {
                latency: 1.0,
                ..EstimatorConfig::default()
            },
            DT
        )
        .is_err());
        let bad = EstimatorConfig {
            position_noise: 0.0,
            ..EstimatorConfig::default()
        };
        assert!(matches!(
            bad.validate(),
            Err(Error::NotPositive {
                field: "estimator.position_noise",
                ..
            })
        ));
    }

    #[test]
    fn noise_free_estimate_converges_to_the_truth() {
        let mut f = filter(0.01);
        let (p0, v, a) = ([0.3, -0.2, 1.0], [0.5, 0.1, -0.2], [0.0; 3]);
        fly(&mut f, 20_000, p0, v, a);
        let t = 19_999.0 * DT;
        for i in 0..3 {
            assert!((f.position()[i] - (p0[i] + v[i] * t)).abs() < 1e-6, "{i}");
            assert!((f.velocity()[i] - v[i]).abs() < 1e-5, "{i}");
        }
    }

    #[test]
    fn a_delayed_ramp_is_tracked_without_the_latency_lag() {
        // 50 ms late frames of a 1 m/s ramp: without compensation the estimate would trail by
        // 5 cm; with it, by less than a tenth of a millimetre once converged.
        let mut f = filter(0.05);
        fly(&mut f, 10_000, [0.0; 3], [1.0, 0.0, 0.0], [0.0; 3]);
        let now = 9_999.0 * DT;
        let err = f.position()[0] - now;
        assert!(err.abs() < 1e-4, "{err}");
        assert!((f.velocity()[0] - 1.0).abs() < 1e-3);
    }

    #[test]
    fn an_accelerometer_bias_is_estimated() {
        // The accelerometer reads 0.1 m/s² too much on x; the truth does not move.
        let mut f = filter(0.01);
        for k in 0..60_000 {
            if k > 0 {
                f.predict([0.1, 0.0, 0.0]);
            }
            if k % 10 == 0 && k >= 10 {
                f.correct([0.0; 3]);
            }
        }
        assert!((f.bias()[0] - 0.1).abs() < 1e-3, "{:?}", f.bias());
        assert!(f.position()[0].abs() < 1e-4 && f.velocity()[0].abs() < 1e-3);
    }

    #[test]
    fn a_gated_outlier_leaves_the_state_unchanged() {
        let mut f = filter(0.01);
        fly(&mut f, 5_000, [0.0; 3], [0.0; 3], [0.0; 3]);
        let fused = f.status().fused;
        f.predict([0.0; 3]);
        let before = (f.position(), f.velocity(), f.bias(), f.covariance());
        assert!(!f.correct([0.5, 0.0, 0.0]));
        assert_eq!(
            before,
            (f.position(), f.velocity(), f.bias(), f.covariance())
        );
        assert_eq!(f.status().rejected, 1);
        assert_eq!(f.status().fused, fused);
        assert!(f.status().nis > EstimatorConfig::default().nis_gate);
    }

    #[test]
    fn unusable_frames_never_reach_the_state() {
        let mut f = filter(0.01);
        assert!(
            f.position().iter().all(|v| v.is_nan()),
            "no estimate before a frame"
        );
        fly(&mut f, 1_001, [0.0; 3], [0.0; 3], [0.0; 3]);
        let before = (f.position(), f.covariance());
        assert!(!f.correct([f64::NAN, 0.0, 0.0]));
        // A frame was fused this period (k = 1000); a second one is stale.
        assert!(!f.correct([0.0; 3]));
        assert_eq!(before, (f.position(), f.covariance()));
        assert_eq!(f.status().unusable, 2);
        f.predict([f64::INFINITY, 0.0, 0.0]);
        assert!(f.position().iter().all(|v| v.is_finite()));
        assert_eq!(f.status().accel_rejected, 1);
    }

    #[test]
    fn after_a_long_dropout_a_far_frame_resets_the_filter() {
        let mut f = filter(0.01);
        fly(&mut f, 2_000, [0.0; 3], [0.0; 3], [0.0; 3]);
        // One second without frames, the accelerometer reading 1 m/s² too much: the estimate
        // drifts by about half a metre.
        for _ in 0..1_000 {
            f.predict([1.0, 0.0, 0.0]);
        }
        assert!(f.position()[0] > 0.1);
        assert!(f.correct([0.0; 3]));
        assert_eq!(f.status().resets, 1);
        // Reset to the frame, carried 10 ms at the drifted velocity (about 1 m/s).
        assert!(f.position()[0].abs() < 0.02, "{}", f.position()[0]);
        // Frames again, the accelerometer still biased: back on the truth within 2 s.
        for k in 1..2_000 {
            f.predict([1.0, 0.0, 0.0]);
            if k % 10 == 0 {
                f.correct([0.0; 3]);
            }
        }
        assert!(
            f.position()[0].abs() < 1e-3 && f.velocity()[0].abs() < 1e-2,
            "{:?}",
            f.position()
        );
    }

    #[test]
    fn covariance_stays_symmetric_positive_definite() {
        let mut f = filter(0.02);
        fly(&mut f, 30_000, [0.0; 3], [0.2; 3], [0.0; 3]);
        for p in f.covariance() {
            let [pp, pv, pb, vv, vb, bb] = p;
            let m2 = pp * vv - pv * pv;
            let det =
                pp * (vv * bb - vb * vb) - pv * (pv * bb - vb * pb) + pb * (pv * vb - vv * pb);
            assert!(pp > 0.0 && m2 > 0.0 && det > 0.0, "{p:?}");
        }
    }
}
