//! The outer position PID of eq. (25) (signs corrected), turning x and y errors into desired
//! pitch and roll, with the first and second time derivatives of those angles computed
//! analytically along the design model (ẍ_h = gθ, ÿ_h = −gφ), as the backstepping needs them.
//!
//! Errors are taken in the heading frame [x_h, y_h] = Rz(ψ)ᵀ[x, y] so that the loop stays right
//! at any yaw (ψ̇ terms neglected). The desired tilt passes through a C² saturation (linear up to
//! a knee, then a tanh approach to `tilt_max`), so its derivatives stay exact. Anti-windup: the
//! integral is clamped to |ki σ| ≤ `integral_limit` and frozen while the output is past the
//! knee and the error would push it further.

use crate::error::Error;
use crate::math::{abs, clamp, sin_cos, tanh};

/// The knee of the tilt saturation as a fraction of `tilt_max`: linear below it.
pub const KNEE: f64 = 0.8;

/// The λ of the default outer loop (rad/s): about the bandwidth the inner loops leave room for.
pub const DEFAULT_LAMBDA: f64 = 1.5;

/// The gravity at which the table's defaults of kp, ki, kd are quoted (m/s²); the controllers
/// use [`OuterPidGains::default_for`] with their vehicle's g.
pub const DEFAULT_G: f64 = 9.81;

/// [kp, ki, kd] of the triple-pole rule (see [`OuterPidGains::triple_pole`]).
pub const fn triple_pole_gains(lambda: f64, g: f64) -> [f64; 3] {
    [
        3.0 * lambda * lambda / g,
        lambda * lambda * lambda / g,
        3.0 * lambda / g,
    ]
}

const DEFAULT_GAINS: [f64; 3] = triple_pole_gains(DEFAULT_LAMBDA, DEFAULT_G);

crate::param_set! {
    /// Gains and limits of the outer loop. `Default` is [`OuterPidGains::default_for`] at
    /// g = [`DEFAULT_G`].
    #[derive(Debug, Clone, Copy, PartialEq)]
    pub struct OuterPidGains (names "", errors "outer.") {
        /// Proportional gain (rad/m).
        kp: f64 = DEFAULT_GAINS[0], Positive, "rad/m";
        /// Integral gain (rad/(m s)).
        ki: f64 = DEFAULT_GAINS[1], NonNegative, "rad/(m s)";
        /// Derivative gain (rad s/m).
        kd: f64 = DEFAULT_GAINS[2], Positive, "rad s/m";
        /// Largest desired roll or pitch (rad), in (0, π/2).
        tilt_max: f64 = 0.5, Open { min: 0.0, max: core::f64::consts::FRAC_PI_2 }, "rad";
        /// Largest |ki σ| the integral may contribute (rad).
        integral_limit: f64 = 0.2, NonNegative, "rad";
    }
}

impl OuterPidGains {
    /// The design rule used for the defaults: the design model's lateral loop
    /// s³ + g kd s² + g kp s + g ki with a triple pole at −λ: kp = 3λ²/g, ki = λ³/g, kd = 3λ/g.
    pub fn triple_pole(lambda: f64, g: f64) -> Self {
        let [kp, ki, kd] = triple_pole_gains(lambda, g);
        Self {
            kp,
            ki,
            kd,
            ..Self::default()
        }
    }

    /// λ = [`DEFAULT_LAMBDA`] (about the bandwidth the inner loops leave room for) at `g`.
    pub fn default_for(g: f64) -> Self {
        Self::triple_pole(DEFAULT_LAMBDA, g)
    }
}

/// A desired angle with its first two time derivatives.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct DesiredAngle {
    /// Angle (rad).
    pub value: f64,
    /// Rate (rad/s).
    pub rate: f64,
    /// Acceleration (rad/s²).
    pub accel: f64,
}

/// One evaluation of the outer loop.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct OuterOutput {
    /// Desired roll x5d (from the y error).
    pub roll: DesiredAngle,
    /// Desired pitch x9d (from the x error).
    pub pitch: DesiredAngle,
    /// Position error in the heading frame [e_xh, e_yh] (m).
    pub error: [f64; 2],
    /// The integrals' rates this period [σ̇x, σ̇y] (0 while frozen).
    pub sigma_dot: [f64; 2],
    /// Either desired angle is past the knee of its saturation.
    pub tilt_limited: bool,
}

/// What the outer loop reads: measured planar position, velocity, the attitude and its rates,
/// and the planar references with three derivatives each.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OuterInput {
    /// [x, y] (m).
    pub position: [f64; 2],
    /// [vx, vy] (m/s).
    pub velocity: [f64; 2],
    /// Roll φ, pitch θ, yaw ψ (rad).
    pub euler: [f64; 3],
    /// Euler rates φ̇, θ̇ (rad/s).
    pub euler_rates: [f64; 2],
    /// x_d, ẋ_d, ẍ_d, x_d⃛.
    pub x_ref: [f64; 4],
    /// y_d and derivatives.
    pub y_ref: [f64; 4],
    /// Gravity of the design model (m/s²).
    pub g: f64,
}

/// The outer PID with its two integrals.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OuterPid {
    gains: OuterPidGains,
    sigma: [f64; 2],
}

/// C² saturation: identity up to a = KNEE·L, then a + (L − a) tanh((|v| − a)/(L − a)).
/// Returns (s, s', s'').
pub fn saturate(v: f64, limit: f64) -> (f64, f64, f64) {
    let a = KNEE * limit;
    let m = abs(v);
    if m <= a {
        return (v, 1.0, 0.0);
    }
    let b = limit - a;
    let t = tanh((m - a) / b);
    let sign = if v < 0.0 { -1.0 } else { 1.0 };
    let d1 = 1.0 - t * t;
    (sign * (a + b * t), d1, sign * (-2.0 * t * d1 / b))
}

impl OuterPid {
    /// An outer loop with validated gains and zero integrals.
    pub fn new(gains: OuterPidGains) -> Result<Self, Error> {
        gains.validate()?;
        Ok(Self {
            gains,
            sigma: [0.0; 2],
        })
    }

    /// The gains.
    pub fn gains(&self) -> OuterPidGains {
        self.gains
    }

    /// Replace the gains (validated); the integrals are kept, clamped to the new limit.
    pub fn set_gains(&mut self, gains: OuterPidGains) -> Result<(), Error> {
        gains.validate()?;
        self.gains = gains;
        self.sigma = self.sigma.map(|s| self.clamp_sigma(s));
        Ok(())
    }

    /// Zero the integrals.
    pub fn reset(&mut self) {
        self.sigma = [0.0; 2];
    }

    /// The integrals [σx, σy] of the heading-frame errors (m s).
    pub fn sigma(&self) -> [f64; 2] {
        self.sigma
    }

    /// Set the integrals directly (tests evaluate the laws along a given trajectory).
    #[cfg(test)]
    pub(crate) fn set_sigma(&mut self, sigma: [f64; 2]) {
        self.sigma = sigma;
    }

    fn clamp_sigma(&self, s: f64) -> f64 {
        if self.gains.ki > 0.0 {
            let lim = self.gains.integral_limit / self.gains.ki;
            clamp(s, -lim, lim)
        } else {
            0.0
        }
    }

    /// Desired angles and their derivatives for this period (no state change).
    pub fn compute(&self, i: &OuterInput) -> OuterOutput {
        let [phi, theta, psi] = i.euler;
        let [phi_dot, theta_dot] = i.euler_rates;
        let (s, c) = sin_cos(psi);
        // Rz(ψ)ᵀ applied to a planar vector.
        let rot = |a: f64, b: f64| (c * a + s * b, -s * a + c * b);
        let (ex, ey) = rot(i.position[0] - i.x_ref[0], i.position[1] - i.y_ref[0]);
        let (evx, evy) = rot(i.velocity[0] - i.x_ref[1], i.velocity[1] - i.y_ref[1]);
        let (ax, ay) = rot(i.x_ref[2], i.y_ref[2]);
        let (jx, jy) = rot(i.x_ref[3], i.y_ref[3]);
        let g = i.g;
        // Design model in the heading frame: ë_x = gθ − ẍ_d, ë_y = −gφ − ÿ_d, and their derivatives.
        let x_axis = [ex, evx, g * theta - ax, g * theta_dot - jx];
        let y_axis = [ey, evy, -g * phi - ay, -g * phi_dot - jy];
        let [sx, sy] = self.sigma;
        let (pitch, sdx, lim_p) = self.axis(&x_axis, sx, -1.0);
        let (roll, sdy, lim_r) = self.axis(&y_axis, sy, 1.0);
        OuterOutput {
            roll,
            pitch,
            error: [ex, ey],
            sigma_dot: [sdx, sdy],
            tilt_limited: lim_p || lim_r,
        }
    }

    /// One axis: desired angle = sat(sign·(kp e + ki σ + kd ė)) and its exact derivatives.
    fn axis(&self, e: &[f64; 4], sigma: f64, sign: f64) -> (DesiredAngle, f64, bool) {
        let OuterPidGains {
            kp,
            ki,
            kd,
            tilt_max,
            integral_limit,
        } = self.gains;
        let [e0, e1, e2, e3] = *e;
        let v = sign * (kp * e0 + ki * sigma + kd * e1);
        let past_knee = abs(v) > KNEE * tilt_max;
        let pushes_out = |d: f64| (d > 0.0 && v > 0.0) || (d < 0.0 && v < 0.0);
        let at_limit = abs(ki * sigma) >= integral_limit
            && ((sigma > 0.0 && e0 > 0.0) || (sigma < 0.0 && e0 < 0.0));
        let integrating = ki > 0.0 && !(past_knee && pushes_out(sign * ki * e0)) && !at_limit;
        let (sd, sdd) = if integrating { (e0, e1) } else { (0.0, 0.0) };
        let v1 = sign * (kp * e1 + ki * sd + kd * e2);
        let v2 = sign * (kp * e2 + ki * sdd + kd * e3);
        let (s0, s1, s2) = saturate(v, tilt_max);
        (
            DesiredAngle {
                value: s0,
                rate: s1 * v1,
                accel: s2 * v1 * v1 + s1 * v2,
            },
            sd,
            past_knee,
        )
    }

    /// Integrate σ over dt with the rates of `out` (forward Euler), clamped; non-finite results
    /// are discarded.
    pub fn commit(&mut self, out: &OuterOutput, dt: f64) {
        for (s, sd) in self.sigma.iter_mut().zip(out.sigma_dot) {
            let next = *s + dt * sd;
            if next.is_finite() {
                *s = next;
            }
        }
        self.sigma = self.sigma.map(|s| self.clamp_sigma(s));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn saturation_is_c2_and_bounded() {
        let l = 0.5;
        let a = KNEE * l;
        for v in [a - 1e-9, a + 1e-9] {
            let (s, d1, d2) = saturate(v, l);
            assert!((s - v).abs() < 1e-8 && (d1 - 1.0).abs() < 1e-7 && d2.abs() < 1e-6);
        }
        for k in -400..400 {
            let v = k as f64 * 0.01;
            let (s, d1, d2) = saturate(v, l);
            assert!(s.abs() < l + 1e-15);
            // s is C² but not C³ at the knee, so a difference of s' there is off by about
            // h/(2b²) with b = L − a: h = 1e-6 keeps that below 1e-4.
            let h = 1e-6;
            let (sp, d1p, _) = saturate(v + h, l);
            let (sm, d1m, _) = saturate(v - h, l);
            assert!(((sp - sm) / (2.0 * h) - d1).abs() < 1e-6, "v={v}");
            assert!(((d1p - d1m) / (2.0 * h) - d2).abs() < 1e-4, "v={v}");
        }
    }

    #[test]
    fn default_gains_give_a_triple_pole() {
        // s³ + g kd s² + g kp s + g ki = (s + 1.5)³ = s³ + 4.5 s² + 6.75 s + 3.375.
        let g = 9.81;
        let o = OuterPidGains::default_for(g);
        assert!((g * o.kd - 4.5).abs() < 1e-12);
        assert!((g * o.kp - 6.75).abs() < 1e-12);
        assert!((g * o.ki - 3.375).abs() < 1e-12);
        assert!((o.kp - 0.688_073_394_495_412_8).abs() < 1e-12);
    }

    #[test]
    fn invalid_gains_name_the_field() {
        let mut o = OuterPidGains::default_for(9.81);
        o.kp = -1.0;
        assert!(matches!(
            OuterPid::new(o),
            Err(Error::NotPositive {
                field: "outer.kp",
                ..
            })
        ));
        let mut o = OuterPidGains::default_for(9.81);
        o.tilt_max = 2.0;
        assert!(matches!(
            OuterPid::new(o),
            Err(Error::OutOfRange {
                field: "outer.tilt_max",
                ..
            })
        ));
    }
}
