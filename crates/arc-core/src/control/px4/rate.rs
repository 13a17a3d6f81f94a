//! Body-rate PID after PX4's `RateControl`: torque = K (P e + I ∫ − D ω̇) + FF ω_sp in PX4's
//! normalised torque, derivative on the measured rates (low-passed), the integrator frozen in
//! the direction of an axis the allocation saturated, its gain faded for large errors
//! (1 − (e/400°/s)²) and clamped; a non-finite update is never stored.

use crate::math::{clamp, exp, max, min};

/// Largest |ω̇| the derivative estimate takes (rad/s²): far beyond what a rotor airframe
/// produces, it only keeps the law bounded whatever the period.
pub const ANG_ACCEL_LIMIT: f64 = 1e4;

/// The gains of the three axes, in PX4's units (normalised torque per rad/s, ...).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RateGains {
    /// Proportional, per axis.
    pub p: [f64; 3],
    /// Integral, per axis.
    pub i: [f64; 3],
    /// Derivative, per axis.
    pub d: [f64; 3],
    /// Feed-forward of the rate setpoint, per axis.
    pub ff: [f64; 3],
    /// Overall gain K that multiplies P, I and D (PX4's MC_*RATE_K).
    pub k: [f64; 3],
    /// Largest |∫|, per axis (normalised torque).
    pub int_limit: [f64; 3],
    /// Cut-off of the derivative's low-pass (Hz).
    pub d_cutoff: f64,
}

/// The rate loop's state.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RateControl {
    integral: [f64; 3],
    last_rate: Option<[f64; 3]>,
    accel: [f64; 3],
}

/// One period's output.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RateOutput {
    /// Normalised torque (PX4's units).
    pub torque: [f64; 3],
    /// The rate error ω_sp − ω (rad/s).
    pub error: [f64; 3],
}

impl RateControl {
    /// Forget the integral and the derivative's history.
    pub fn reset(&mut self) {
        *self = Self::default();
    }

    /// The integral (normalised torque).
    pub fn integral(&self) -> [f64; 3] {
        self.integral
    }

    /// The filtered angular acceleration (rad/s²).
    pub fn angular_accel(&self) -> [f64; 3] {
        self.accel
    }

    /// Update the derivative's low-pass with the measured rate (every flown period).
    pub fn filter(&mut self, rate: &[f64; 3], cutoff: f64, dt: f64) {
        if let Some(prev) = self.last_rate {
            let alpha = 1.0 - exp(-2.0 * core::f64::consts::PI * cutoff * dt);
            for ((a, r), p) in self.accel.iter_mut().zip(rate).zip(prev) {
                let raw = clamp((r - p) / dt, -ANG_ACCEL_LIMIT, ANG_ACCEL_LIMIT);
                let next = *a + alpha * (raw - *a);
                if next.is_finite() {
                    *a = clamp(next, -ANG_ACCEL_LIMIT, ANG_ACCEL_LIMIT);
                }
            }
        }
        self.last_rate = Some(*rate);
    }

    /// The torque for the rate setpoint `sp` and the measured `rate`.
    pub fn compute(&self, g: &RateGains, sp: &[f64; 3], rate: &[f64; 3]) -> RateOutput {
        let mut out = RateOutput::default();
        for i in 0..3 {
            let at = |a: &[f64; 3]| a.get(i).copied().unwrap_or(0.0);
            let e = at(sp) - at(rate);
            let t = at(&g.k) * (at(&g.p) * e + at(&self.integral) - at(&g.d) * at(&self.accel))
                + at(&g.ff) * at(sp);
            if let (Some(o), Some(oe)) = (out.torque.get_mut(i), out.error.get_mut(i)) {
                *o = t;
                *oe = e;
            }
        }
        out
    }

    /// Integrate the error (not while landed: the caller decides). `sat_pos[i]` / `sat_neg[i]`:
    /// the allocation could not give more / less torque about axis i.
    pub fn integrate(
        &mut self,
        g: &RateGains,
        error: &[f64; 3],
        sat_pos: [bool; 3],
        sat_neg: [bool; 3],
        dt: f64,
    ) {
        let fade = 400.0 * core::f64::consts::PI / 180.0;
        for i in 0..3 {
            let at = |a: &[f64; 3]| a.get(i).copied().unwrap_or(0.0);
            let mut e = at(error);
            if sat_pos.get(i).copied().unwrap_or(false) {
                e = min(e, 0.0);
            }
            if sat_neg.get(i).copied().unwrap_or(false) {
                e = max(e, 0.0);
            }
            let f = e / fade;
            let factor = max(0.0, 1.0 - f * f);
            let lim = at(&g.int_limit);
            if let Some(s) = self.integral.get_mut(i) {
                let next = *s + factor * at(&g.k) * at(&g.i) * e * dt;
                if next.is_finite() {
                    *s = clamp(next, -lim, lim);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn gains() -> RateGains {
        RateGains {
            p: [0.15, 0.15, 0.2],
            i: [0.2, 0.2, 0.1],
            d: [0.003, 0.003, 0.0],
            ff: [0.0; 3],
            k: [1.0; 3],
            int_limit: [0.3; 3],
            d_cutoff: 30.0,
        }
    }

    #[test]
    fn held_saturation_keeps_the_integral_bounded_and_frozen() {
        let g = gains();
        let mut r = RateControl::default();
        // A large, held error with the allocation saturated positive: nothing integrates.
        for _ in 0..100_000 {
            r.integrate(&g, &[3.0, -3.0, 2.0], [true; 3], [false; 3], 1e-3);
        }
        assert_eq!(r.integral()[0], 0.0);
        // Not saturated: it integrates, and stops at its limit.
        for _ in 0..100_000 {
            r.integrate(&g, &[3.0, -3.0, 2.0], [false; 3], [false; 3], 1e-3);
        }
        assert_eq!(r.integral(), [0.3, -0.3, 0.3]);
        // Non-finite updates are not stored.
        r.integrate(&g, &[f64::NAN; 3], [false; 3], [false; 3], 1e-3);
        assert_eq!(r.integral(), [0.3, -0.3, 0.3]);
    }

    #[test]
    fn proportional_and_derivative_terms() {
        let g = gains();
        let mut r = RateControl::default();
        r.filter(&[0.0; 3], g.d_cutoff, 1e-3);
        let o = r.compute(&g, &[1.0, 0.0, 0.5], &[0.0; 3]);
        assert!((o.torque[0] - 0.15).abs() < 1e-15 && (o.torque[2] - 0.1).abs() < 1e-15);
        // A rising rate gives a damping torque against it.
        r.filter(&[0.01, 0.0, 0.0], g.d_cutoff, 1e-3);
        assert!(r.compute(&g, &[0.01, 0.0, 0.0], &[0.01, 0.0, 0.0]).torque[0] < 0.0);
    }
}
