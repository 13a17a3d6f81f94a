//! PX4's hover-thrust estimator (`mc_hover_thrust_estimator`, Bresciani's zero-order hover
//! thrust EKF), written again from its design: one state, the hover thrust T_h (normalised
//! thrust), a random walk.
//!
//! ```text
//! predict   P ← min(P + Q·τ², 1)              Q = σ_h² (HTE_HT_NOISE²), τ the fusion period
//! model     a_z = g·T/T_h − g                 T the allocated thrust's vertical component
//! Jacobian  H = −g·T/T_h²
//! innov.    ν = a_z − (g·T/T_h − g),  S = max(H P H + s²R, s²R)
//! gate      r = ν²/(γ² S); fuse only if r < 1:  K = P H/S, T_h ← clamp(T_h + K ν),
//!           P ← clamp((1 − K H) P, 1e-10, 1)
//! recovery  rejected while |lpf(sign(ν)·min(r, 1))| > 0.2: P ← P + 1e3·Q·τ
//! noise     R ← clamp((1 − α) R + α (ρ̃² + H P H), 1, 400),  α = τ/(2 s + τ),
//!           ρ̃ = ρ − lpf_1s(ρ), ρ the residual after the update (Akhlaghi et al. 2017)
//! speed     s = max(1, |v_z| − v_z,thr + 1, |v_xy| − v_xy,thr + 1)
//! valid     P < 1e-3 (and r < 1 to become valid) held for `valid_time` (PX4: 2 s); invalid
//!           at once
//! ```
//!
//! Here it fuses the means of a_z and T over `period` (PX4 fuses each local-position sample),
//! only while airborne: frozen (nothing changes, not valid) while landed, before the vehicle
//! has once climbed `in_air_height`, while the measurement is held, and whenever the
//! acceleration is missing (NaN), which is reported, never fused. T_h stays within
//! T_h0 ± `thr_range`, itself inside PX4's hard [0.1, 0.9].

use crate::math::{abs, clamp, max, min};

/// What the estimator is doing, as reported each period.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[repr(u8)]
pub enum HteState {
    /// On the ground, or not yet airborne: frozen.
    #[default]
    Grounded = 0,
    /// No acceleration in the measurement (NaN): frozen.
    NoAcceleration = 1,
    /// The measurement is held (position or velocity missing): frozen.
    Held = 2,
    /// Gathering the samples of one fusion period.
    Averaging = 3,
    /// A measurement was fused this period.
    Fused = 4,
    /// A measurement was rejected by the gate this period.
    Rejected = 5,
}

impl HteState {
    /// Every state's public name, by code.
    pub const NAMES: [&'static str; 6] = [
        "grounded",
        "no_acceleration",
        "held",
        "averaging",
        "fused",
        "rejected",
    ];
}

/// The estimator's tuning (PX4's HTE_* parameters; see `HteParams`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HteTuning {
    /// Process noise σ_h (1/s): HTE_HT_NOISE.
    pub ht_noise: f64,
    /// Initial standard deviation of T_h: HTE_HT_ERR_INIT.
    pub ht_err_init: f64,
    /// Gate γ (σ): HTE_ACC_GATE.
    pub acc_gate: f64,
    /// Vertical speed beyond which R is inflated (m/s): HTE_VZ_THR.
    pub vz_thr: f64,
    /// Horizontal speed beyond which R is inflated (m/s): HTE_VXY_THR.
    pub vxy_thr: f64,
    /// Half-width of T_h's bounds around T_h0: HTE_THR_RANGE.
    pub thr_range: f64,
    /// Fusion period τ (s).
    pub period: f64,
    /// Height above the ground the vehicle must once reach to count as airborne (m).
    pub in_air_height: f64,
    /// How long a valid candidate must hold before the estimate counts as valid (s).
    pub valid_time: f64,
    /// Gravity (m/s²).
    pub g: f64,
}

/// Initial measurement noise R (m/s²)² (PX4's reset value).
pub const ACC_VAR_INIT: f64 = 5.0;
/// Time constant of the residual's and test ratio's low-pass (s).
const LPF_TIME: f64 = 1.0;
/// Time constant of the measurement-noise learning (s).
const NOISE_TIME: f64 = 2.0;
/// Variance below which the estimate may be valid.
const VALID_VAR: f64 = 1e-3;

/// One fusion's inputs: the means over the period.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HteSample {
    /// Vertical acceleration, z up (m/s²).
    pub acc_z: f64,
    /// Vertical component of the allocated thrust (normalised).
    pub thrust_z: f64,
    /// Vertical speed (m/s).
    pub vz: f64,
    /// Horizontal speed (m/s).
    pub vxy: f64,
}

/// What the estimator reports.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct HteStatus {
    /// T_h (normalised thrust).
    pub hover_thrust: f64,
    /// Its variance P.
    pub variance: f64,
    /// The last innovation ν (m/s²).
    pub innovation: f64,
    /// The last innovation variance S.
    pub innovation_var: f64,
    /// The last test ratio r.
    pub test_ratio: f64,
    /// The measurement noise R (m/s²)².
    pub accel_var: f64,
    /// Valid (P small, held 2 s).
    pub valid: bool,
    /// What it did this period.
    pub state: HteState,
}

/// The estimator.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HoverThrustEstimator {
    tuning: HteTuning,
    initial: f64,
    lo: f64,
    hi: f64,
    hover: f64,
    var: f64,
    acc_var: f64,
    residual_lpf: f64,
    ratio_lpf: f64,
    innovation: f64,
    innovation_var: f64,
    test_ratio: f64,
    valid: bool,
    candidate_for: f64,
    in_air: bool,
    sums: [f64; 4],
    span: f64,
    state: HteState,
}

impl HoverThrustEstimator {
    /// An estimator starting at `initial` (MPC_THR_HOVER), σ = `ht_err_init`.
    pub fn new(tuning: HteTuning, initial: f64) -> Self {
        let lo = clamp(initial - tuning.thr_range, 0.1, 0.8);
        let hi = clamp(initial + tuning.thr_range, 0.2, 0.9);
        Self {
            tuning,
            initial,
            lo,
            hi,
            hover: clamp(initial, lo, hi),
            // Within the bounds P keeps after each fusion (a tiny σ would square to 0).
            var: clamp(tuning.ht_err_init * tuning.ht_err_init, 1e-10, 1.0),
            acc_var: ACC_VAR_INIT,
            residual_lpf: 0.0,
            ratio_lpf: 0.0,
            innovation: 0.0,
            innovation_var: 0.0,
            test_ratio: 0.0,
            valid: false,
            candidate_for: 0.0,
            in_air: false,
            sums: [0.0; 4],
            span: 0.0,
            state: HteState::Grounded,
        }
    }

    /// Back to the initial estimate.
    pub fn reset(&mut self) {
        *self = Self::new(self.tuning, self.initial);
    }

    /// The bounds of T_h.
    pub fn bounds(&self) -> (f64, f64) {
        (self.lo, self.hi)
    }

    /// T_h.
    pub fn hover_thrust(&self) -> f64 {
        self.hover
    }

    /// True when the estimate may feed the velocity loop.
    pub fn valid(&self) -> bool {
        self.valid
    }

    /// The status now.
    pub fn status(&self) -> HteStatus {
        HteStatus {
            hover_thrust: self.hover,
            variance: self.var,
            innovation: self.innovation,
            innovation_var: self.innovation_var,
            test_ratio: self.test_ratio,
            accel_var: self.acc_var,
            valid: self.valid,
            state: self.state,
        }
    }

    /// Frozen this period for `why`: the partial period is dropped, the estimate stays, and it
    /// is not valid (PX4 invalidates it on the ground). `landed` also ends the airborne state.
    pub fn freeze(&mut self, why: HteState, landed: bool) {
        self.sums = [0.0; 4];
        self.span = 0.0;
        self.valid = false;
        self.candidate_for = 0.0;
        if landed {
            self.in_air = false;
        }
        self.state = why;
    }

    /// One control period of length `dt` with the height above the ground `height` and the
    /// period's sample. Returns true when a fusion ran (the estimate may have changed).
    pub fn step(&mut self, s: &HteSample, height: f64, dt: f64) -> bool {
        let usable = s.acc_z.is_finite()
            && s.thrust_z.is_finite()
            && s.vz.is_finite()
            && s.vxy.is_finite()
            && dt.is_finite()
            && dt > 0.0;
        if !usable {
            self.freeze(HteState::NoAcceleration, false);
            return false;
        }
        if !self.in_air {
            if height > self.tuning.in_air_height {
                self.in_air = true;
            } else {
                self.freeze(HteState::Grounded, false);
                return false;
            }
        }
        for (a, x) in self.sums.iter_mut().zip([s.acc_z, s.thrust_z, s.vz, s.vxy]) {
            *a += x * dt;
        }
        self.span += dt;
        // Half a period of slack so that 10 periods of 1 ms make 10 ms despite rounding.
        if self.span < self.tuning.period - 0.5 * dt {
            self.state = HteState::Averaging;
            return false;
        }
        let tau = self.span;
        let [a, t, vz, vxy] = self.sums.map(|x| x / tau);
        self.sums = [0.0; 4];
        self.span = 0.0;
        self.predict(tau);
        let scale = max(
            1.0,
            max(abs(vz) - self.tuning.vz_thr, abs(vxy) - self.tuning.vxy_thr) + 1.0,
        );
        self.fuse(a, t, scale * scale, tau);
        let candidate = self.var < VALID_VAR && (self.valid || self.test_ratio < 1.0);
        if candidate {
            self.candidate_for += tau;
            if self.candidate_for >= self.tuning.valid_time - 0.5 * dt {
                self.valid = true;
            }
        } else {
            self.candidate_for = 0.0;
            self.valid = false;
        }
        true
    }

    /// P ← P + Q·τ², at most 1: PX4 bounds P to [1e-10, 1] after each fusion; here after the
    /// prediction too, so that a long run of rejections cannot grow it without bound.
    fn predict(&mut self, tau: f64) {
        let q = self.tuning.ht_noise * self.tuning.ht_noise;
        let next = self.var + q * tau * tau;
        if next.is_finite() {
            self.var = min(next, 1.0);
        }
    }

    /// One measurement: mean vertical acceleration `acc_z`, mean vertical thrust `thrust`,
    /// the noise scale s² `scale2`, over `tau` s.
    fn fuse(&mut self, acc_z: f64, thrust: f64, scale2: f64, tau: f64) {
        let g = self.tuning.g;
        let h = self.hover;
        let hh = -g * thrust / (h * h);
        let r = self.acc_var * scale2;
        let s = max(hh * self.var * hh + r, r);
        let nu = acc_z - (g * thrust / h - g);
        let k = self.var * hh / s;
        let gate = self.tuning.acc_gate;
        let ratio = nu * nu / (gate * gate * s);
        let mut residual = nu;
        let q = self.tuning.ht_noise * self.tuning.ht_noise;
        if ratio < 1.0 {
            let next = clamp(h + k * nu, self.lo, self.hi);
            let next_var = clamp((1.0 - k * hh) * self.var, 1e-10, 1.0);
            if next.is_finite() && next_var.is_finite() {
                self.hover = next;
                self.var = next_var;
            }
            residual = acc_z - (g * thrust / self.hover - g);
            self.state = HteState::Fused;
        } else {
            if abs(self.ratio_lpf) > 0.2 {
                // Rejected for a while with a consistent sign: T_h moved, open up.
                self.var = min(self.var + 1e3 * q * tau, 1.0);
            }
            self.state = HteState::Rejected;
        }
        let alpha = tau / (LPF_TIME + tau);
        let signed = if nu < 0.0 { -ratio } else { ratio };
        let rl = (1.0 - alpha) * self.residual_lpf + alpha * residual;
        let tl = (1.0 - alpha) * self.ratio_lpf + alpha * clamp(signed, -1.0, 1.0);
        let beta = tau / (NOISE_TIME + tau);
        let rn = residual - rl;
        let av = clamp(
            (1.0 - beta) * self.acc_var + beta * (rn * rn + hh * self.var * hh),
            1.0,
            400.0,
        );
        // Never store a non-finite update.
        if rl.is_finite() && tl.is_finite() && av.is_finite() {
            self.residual_lpf = rl;
            self.ratio_lpf = tl;
            self.acc_var = av;
        }
        if nu.is_finite() && s.is_finite() && ratio.is_finite() {
            self.innovation = nu;
            self.innovation_var = s;
            self.test_ratio = ratio;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    pub(crate) fn tuning() -> HteTuning {
        HteTuning {
            ht_noise: 0.0036,
            ht_err_init: 0.1,
            acc_gate: 3.0,
            vz_thr: 2.0,
            vxy_thr: 10.0,
            thr_range: 0.5,
            period: 0.01,
            in_air_height: 0.2,
            valid_time: 2.0,
            g: 9.81,
        }
    }

    fn sample(acc_z: f64, thrust_z: f64) -> HteSample {
        HteSample {
            acc_z,
            thrust_z,
            vz: 0.0,
            vxy: 0.0,
        }
    }

    #[test]
    fn one_fusion_is_the_scalar_kalman_update() {
        // The equations written again: predict, then the update with R = 5 and s = 1.
        let t = tuning();
        let mut e = HoverThrustEstimator::new(t, 0.354);
        let (a, thr) = (-1.0, 0.354);
        for _ in 0..10 {
            e.step(&sample(a, thr), 1.0, 1e-3);
        }
        let p = 0.01 + t.ht_noise * t.ht_noise * 0.01 * 0.01;
        let h = -9.81 * thr / (0.354 * 0.354);
        let s = h * p * h + 5.0;
        let nu = a - (9.81 * thr / 0.354 - 9.81);
        let k = p * h / s;
        let st = e.status();
        assert_eq!(st.state, HteState::Fused);
        assert!((st.hover_thrust - (0.354 + k * nu)).abs() < 1e-12, "{st:?}");
        assert!((st.variance - (1.0 - k * h) * p).abs() < 1e-15);
        assert!((st.test_ratio - nu * nu / (9.0 * s)).abs() < 1e-12);
    }

    #[test]
    fn converges_to_a_known_hover_thrust_and_becomes_valid() {
        // A vehicle whose hover thrust is 0.435 flown at T = 0.40: a_z = g·T/0.435 − g.
        let mut e = HoverThrustEstimator::new(tuning(), 0.354);
        for k in 0..60_000 {
            let thr = 0.40 + 0.02 * ((k as f64) * 1e-3).sin();
            e.step(&sample(9.81 * thr / 0.435 - 9.81, thr), 1.0, 1e-3);
        }
        let st = e.status();
        assert!((st.hover_thrust - 0.435).abs() < 0.01 * 0.435, "{st:?}");
        assert!(st.valid);
    }

    #[test]
    fn frozen_on_the_ground_and_without_acceleration() {
        let mut e = HoverThrustEstimator::new(tuning(), 0.354);
        for _ in 0..1000 {
            assert!(!e.step(&sample(0.0, 0.1), 0.0, 1e-3));
        }
        assert_eq!(e.hover_thrust(), 0.354);
        assert_eq!(e.status().state, HteState::Grounded);
        for _ in 0..1000 {
            assert!(!e.step(&sample(f64::NAN, 0.354), 1.0, 1e-3));
        }
        assert_eq!(e.status().state, HteState::NoAcceleration);
        assert_eq!(e.hover_thrust(), 0.354);
        assert_eq!(e.status().variance, 0.1 * 0.1);
    }

    #[test]
    fn the_variance_stays_within_its_bounds() {
        // Found by fuzzing: a tiny σ squared to 0; every sample rejected grew P for ever.
        let mut t = tuning();
        t.ht_err_init = 1e-200;
        assert_eq!(HoverThrustEstimator::new(t, 0.354).status().variance, 1e-10);
        let mut t = tuning();
        t.ht_noise = 1.0;
        t.acc_gate = 1e-3;
        let mut e = HoverThrustEstimator::new(t, 0.354);
        for _ in 0..200_000 {
            e.step(&sample(20.0, 0.354), 1.0, 1e-3);
        }
        let st = e.status();
        assert_eq!(st.state, HteState::Rejected);
        assert!(st.variance > 0.0 && st.variance <= 1.0, "{st:?}");
    }

    #[test]
    fn bounds_around_the_initial_hover_thrust() {
        let mut t = tuning();
        t.thr_range = 0.2;
        let e = HoverThrustEstimator::new(t, 0.354);
        let (lo, hi) = e.bounds();
        assert!((lo - 0.154).abs() < 1e-12 && (hi - 0.554).abs() < 1e-12);
        // A 2 kg lift needs 0.762: PX4's default range cannot reach it, 0.5 can.
        let mut e = HoverThrustEstimator::new(t, 0.354);
        for _ in 0..100_000 {
            e.step(&sample(9.81 * 0.76 / 0.762 - 9.81, 0.76), 1.0, 1e-3);
        }
        assert!((e.hover_thrust() - 0.554).abs() < 1e-12);
        let mut e = HoverThrustEstimator::new(tuning(), 0.354);
        for _ in 0..100_000 {
            e.step(&sample(9.81 * 0.76 / 0.762 - 9.81, 0.76), 1.0, 1e-3);
        }
        assert!(
            (e.hover_thrust() - 0.762).abs() < 0.02,
            "{}",
            e.hover_thrust()
        );
    }
}
