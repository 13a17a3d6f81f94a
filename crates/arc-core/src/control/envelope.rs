//! The flight box over which a validated configuration is proved to give finite commands
//! (docs/derivation.md §17), and the proof: a bound on the magnitude of every intermediate of
//! the laws, computed from the gains, the parameter box, g and [`ENVELOPE`] alone, each one
//! required to stay below [`TERM_LIMIT`].
//!
//! Why the proof is enough: every bound is at most 1e150, and each floating-point operation of
//! the laws combines at most two bounded quantities (a product of two is at most 1e300 < f64::MAX
//! ≈ 1.8e308, a sum of a few at most a few 1e150), so nothing in the laws can overflow while the
//! inputs lie in the box; divisions are by θ̂ ≥ θ_min > 0, by 4ε > 0 and by the saturation's
//! (1 − KNEE)·tilt_max > 0. A configuration that passes cannot be "accepted, then never flies":
//! inside the box every step computes a finite command. Outside it nothing is promised beyond
//! what the controllers already do with a non-finite u (hold the previous command, flagged
//! `input_rejected`).
//!
//! No sampling, no allocation, no panic: a fixed sequence of multiplications and comparisons.

use super::outer::{OuterPidGains, KNEE};
use crate::error::Error;

/// The box of tracking errors, attitudes and reference derivatives the proof covers. Each bound
/// is on the magnitude of every component.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Envelope {
    /// Position errors |x − x_d|, |y − y_d|, |z − z_d| (m).
    pub position_error: f64,
    /// Measured and reference velocities |v_i|, |ẋ_d,i| (m/s); velocity errors up to twice it.
    pub velocity: f64,
    /// Roll and pitch |φ|, |θ| (rad); yaw is any angle (its error is wrapped to π).
    pub tilt: f64,
    /// Euler rates |φ̇|, |θ̇|, |ψ̇| (rad/s).
    pub euler_rate: f64,
    /// Reference accelerations |ẍ_d|, |ÿ_d|, |z̈_d| (m/s²).
    pub accel: f64,
    /// Reference jerks |x⃛_d|, |y⃛_d| (m/s³).
    pub jerk: f64,
    /// Reference yaw rate |ψ̇_d| (rad/s).
    pub yaw_rate: f64,
    /// Reference yaw acceleration |ψ̈_d| (rad/s²).
    pub yaw_accel: f64,
}

/// The box of the proof: position errors up to 2 m, velocities up to 5 m/s, tilt up to 1 rad,
/// Euler rates up to 10 rad/s, reference accelerations up to 20 m/s² and jerks up to
/// 200 m/s³, reference yaw rate up to 10 rad/s and yaw acceleration up to 100 rad/s².
pub const ENVELOPE: Envelope = Envelope {
    position_error: 2.0,
    velocity: 5.0,
    tilt: 1.0,
    euler_rate: 10.0,
    accel: 20.0,
    jerk: 200.0,
    yaw_rate: 10.0,
    yaw_accel: 100.0,
};

/// The largest magnitude any bounded intermediate may reach.
pub const TERM_LIMIT: f64 = 1e150;

/// `b` if it is at most [`TERM_LIMIT`] (a NaN or an infinity is not), otherwise the error that
/// blames `field` (whose value is `value`) for the term `term`.
pub(crate) fn bounded(
    field: &'static str,
    value: f64,
    term: &'static str,
    b: f64,
) -> Result<f64, Error> {
    if b <= TERM_LIMIT {
        Ok(b)
    } else {
        Err(Error::Unbounded {
            field,
            value,
            term,
            bound: b,
        })
    }
}

/// Bounds on the outer loop's desired angle, its rate and its acceleration (rad, rad/s,
/// rad/s²), the same for roll and pitch.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct OuterBounds {
    /// |x5d|, |x9d| ≤ tilt_max.
    pub value: f64,
    /// |ẋ5d|, |ẋ9d|.
    pub rate: f64,
    /// |ẍ5d|, |ẍ9d|.
    pub accel: f64,
}

/// Bound the outer loop over [`ENVELOPE`] with gravity `g`: heading-frame errors (a rotation
/// of components bounded by b has components up to 2b), the PID value v, its derivatives v1 and
/// v2 along the design model, and the saturation's s'' ≤ 2/((1 − KNEE) tilt_max). The integral
/// term is |ki σ| ≤ integral_limit (the clamp keeps it there).
pub(crate) fn outer_bounds(o: &OuterPidGains, g: f64) -> Result<OuterBounds, Error> {
    let e = &ENVELOPE;
    bounded("g", g, "g", g)?;
    let ex = 2.0 * e.position_error;
    let evx = 4.0 * e.velocity;
    let e2 = bounded("g", g, "g·θ − ẍ_d", g * e.tilt + 2.0 * e.accel)?;
    let e3 = bounded("g", g, "g·θ̇ − x⃛_d", g * e.euler_rate + 2.0 * e.jerk)?;
    let kp = |x: f64| bounded("outer.kp", o.kp, "kp·e", o.kp * x);
    let ki = |x: f64| bounded("outer.ki", o.ki, "ki·e", o.ki * x);
    let kd = |x: f64| bounded("outer.kd", o.kd, "kd·ė", o.kd * x);
    let v = kp(ex)? + o.integral_limit + kd(evx)?;
    bounded("outer.integral_limit", o.integral_limit, "v", v)?;
    let v1 = bounded("outer.kd", o.kd, "v̇", kp(evx)? + ki(ex)? + kd(e2)?)?;
    let v2 = bounded("outer.kd", o.kd, "v̈", kp(e2)? + ki(evx)? + kd(e3)?)?;
    let b = (1.0 - KNEE) * o.tilt_max;
    let tm = |t: &'static str, x: f64| bounded("outer.tilt_max", o.tilt_max, t, x);
    let s2 = tm("s''", 2.0 / b)?;
    let s2v1 = tm("s''·v̇", s2 * v1)?;
    let accel = tm("ẍ_d angle", s2v1 * v1 + v2)?;
    Ok(OuterBounds {
        value: o.tilt_max,
        rate: v1,
        accel,
    })
}

/// What one channel's law needs bounded: its last error and its known term, already bounded.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct ChannelInput {
    /// |e| of the last error.
    pub e: f64,
    /// |κ| (measured regressor) or |κ_d| (desired).
    pub known: f64,
    /// The desired regressor's k_s and k_n terms are in the law.
    pub desired: bool,
}

/// The (name, value) of each gain and bound one channel's law reads.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct ChannelGains {
    /// Feedback gain k.
    pub k: (&'static str, f64),
    /// Robust term ε.
    pub eps: (&'static str, f64),
    /// Adaptation rate Γ.
    pub gamma: (&'static str, f64),
    /// Linear robust gain k_s (desired regressor).
    pub ks: (&'static str, f64),
    /// Nonlinear damping k_n (desired regressor).
    pub kn: (&'static str, f64),
    /// θ_min of the channel.
    pub theta_min: (&'static str, f64),
    /// θ_max of the channel.
    pub theta_max: (&'static str, f64),
}

/// Bound one channel's law, u_a = κ/θ̂, h = span |u_a|, u_s1 = −k e/θ̂,
/// u_s2 = −(h²/(4ε) + k_s + k_n |e|) e/θ̂ (k_s, k_n with the desired regressor only), and the
/// adaptation rate Γ u_a e, for θ̂ ∈ [θ_min, θ_max]. Returns the bound on |u|.
pub(crate) fn channel_bounds(i: ChannelInput, c: &ChannelGains) -> Result<f64, Error> {
    let by = |(f, v): (&'static str, f64), t: &'static str, b: f64| bounded(f, v, t, b);
    let inv = 1.0 / c.theta_min.1;
    let model = by(c.theta_min, "u_a", i.known * inv)?;
    let span = c.theta_max.1 - c.theta_min.1;
    let h = by(c.theta_max, "h", span * model)?;
    let stab = by(c.k, "u_s1", c.k.1 * i.e * inv)?;
    let hh = by(c.eps, "h²/(4ε)", h * h / (4.0 * c.eps.1))?;
    let (ks, kn) = if i.desired {
        by(c.ks, "k_s·e/θ̂", c.ks.1 * i.e * inv)?;
        (c.ks.1, by(c.kn, "k_n·|e|", c.kn.1 * i.e)?)
    } else {
        (0.0, 0.0)
    };
    let robust = by(c.eps, "u_s2", (hh + ks + kn) * i.e * inv)?;
    by(c.gamma, "Γ·u_a·e", c.gamma.1 * model * i.e)?;
    Ok(model + stab + robust)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn non_finite_and_large_bounds_are_refused() {
        assert!(bounded("k1", 1.0, "α2", 1e150).is_ok());
        for b in [1.1e150, f64::INFINITY, f64::NAN] {
            assert!(matches!(
                bounded("k1", 2.0, "α2", b),
                Err(Error::Unbounded { field: "k1", .. })
            ));
        }
    }
}
