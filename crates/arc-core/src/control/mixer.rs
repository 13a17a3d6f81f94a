//! Inverse mixing with prioritised saturation: virtual inputs u in w² units → rotor commands.
//!
//! u = M0 w² (M0 of [`crate::airframe`]). When the exact w² = M0⁻¹u fits in [0, 1]⁴ it is used
//! as is. Otherwise what gives way, in order:
//! 1. yaw first: u4 is scaled by the largest λ ∈ [0, 1] that fits;
//! 2. collective thrust next: u1 moves only as far as roll and pitch need to fit;
//! 3. roll and pitch last: if even the whole differential range cannot hold them, (u2, u3)
//!    is scaled down keeping its direction.
//!
//! Attitude goes last because a lost attitude is not recoverable, while a brief thrust or yaw
//! deficit is.
//!
//! [`saturation`] says afterwards which way each virtual input is saturated, for integrators
//! that must not wind up against a limit (the PID baseline's anti-windup).

use super::flags;
use crate::airframe::{m0, m0_inverse};
use crate::math::{abs, clamp, max, min, sqrt};

/// The result of mixing.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Mixed {
    /// Rotor commands w_i ∈ [0, 1].
    pub w: [f64; 4],
    /// The virtual inputs the commands actually realise, M0 w².
    pub u_applied: [f64; 4],
    /// Saturation flags (see [`super::flags`]).
    pub flags: u32,
}

/// The largest collective u1 = Σ w_i² the rotors can give (all four at w² = 1).
pub const COLLECTIVE_MAX: f64 = 4.0;

/// The largest roll or pitch input |u2|, |u3| the rotors can give (one of a pair at w² = 1, the
/// other at 0; docs/derivation.md §10).
pub const DIFFERENTIAL_MAX: f64 = 1.0;

/// Which way each virtual input u1..u4 is saturated after [`mix`], as a flight stack's control
/// allocation reports it per axis (PX4's `saturation_status`): an integrator on that input
/// must not move it further that way.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Saturation {
    /// More of u_j cannot be realised: the mixer realised less than was asked (its flag for
    /// that input is set), or a rotor that more u_j would speed up is at w = 1, or one it would
    /// slow down is at w = 0.
    pub positive: [bool; 4],
    /// Less of u_j cannot be realised (the same, the other way).
    pub negative: [bool; 4],
}

/// How each rotor's w² moves with each virtual input: the signs of M0⁻¹'s columns
/// ([`crate::airframe::m0_inverse`]), one row per input.
const DIRECTIONS: [[f64; 4]; 4] = [
    [1.0, 1.0, 1.0, 1.0],
    [0.0, 0.0, 1.0, -1.0],
    [1.0, -1.0, 0.0, 0.0],
    [1.0, 1.0, -1.0, -1.0],
];

/// The mixer's flag that says it moved each input.
const LIMITED: [u32; 4] = [
    flags::THRUST_LIMITED,
    flags::ATTITUDE_LIMITED,
    flags::ATTITUDE_LIMITED,
    flags::YAW_LIMITED,
];

/// Which way each input of `u` is saturated, given what [`mix`] made of it (`m = mix(u)`).
pub fn saturation(u: &[f64; 4], m: &Mixed) -> Saturation {
    let mut s = Saturation::default();
    let rows = DIRECTIONS
        .iter()
        .zip(&LIMITED)
        .zip(u.iter().zip(&m.u_applied));
    for ((((dir, lim), (asked, got)), pos), neg) in
        rows.zip(s.positive.iter_mut()).zip(s.negative.iter_mut())
    {
        // The flag, not the difference alone: a feasible u comes back as M0 M0⁻¹ u, equal to u
        // only to rounding.
        let moved = m.flags & lim != 0;
        *pos = moved && got < asked;
        *neg = moved && got > asked;
        for (d, w) in dir.iter().zip(&m.w) {
            let (high, low) = (*w >= 1.0, *w <= 0.0);
            *pos |= (*d > 0.0 && high) || (*d < 0.0 && low);
            *neg |= (*d > 0.0 && low) || (*d < 0.0 && high);
        }
    }
    s
}

fn fits(w2: &[f64; 4]) -> bool {
    w2.iter().all(|v| (0.0..=1.0).contains(v))
}

/// Mix virtual inputs into rotor commands. Non-finite inputs give all-zero w² (the caller
/// rejects them before this point; this only keeps the output finite).
pub fn mix(u: &[f64; 4]) -> Mixed {
    let mut fl = 0;
    // x − x is 0 for a finite x and NaN otherwise: one branch for the four.
    #[allow(clippy::eq_op)]
    let finite = u.iter().fold(0.0, |a, v| a + (v - v)) == 0.0;
    let w2 = if !finite {
        [0.0; 4]
    } else {
        let exact = m0_inverse(u);
        if fits(&exact) {
            exact
        } else {
            let [u1, mut u2, mut u3, u4] = *u;
            // Roll/pitch: each pair of opposite rotors must realise its difference within [0, 1].
            let span = max(abs(u2), abs(u3));
            if span > 1.0 {
                u2 /= span;
                u3 /= span;
                fl |= flags::ATTITUDE_LIMITED;
            }
            let m = max(abs(u2), abs(u3)) / 2.0;
            let t = u1 / 4.0;
            let t_fit = clamp(t, m, 1.0 - m);
            if t_fit != t {
                fl |= flags::THRUST_LIMITED;
            }
            let base = [
                t_fit + u3 / 2.0,
                t_fit - u3 / 2.0,
                t_fit + u2 / 2.0,
                t_fit - u2 / 2.0,
            ];
            let yaw = [u4 / 4.0, u4 / 4.0, -u4 / 4.0, -u4 / 4.0];
            let mut lambda: f64 = 1.0;
            for (b, y) in base.iter().zip(&yaw) {
                if *y > 0.0 {
                    lambda = min(lambda, (1.0 - b) / y);
                } else if *y < 0.0 {
                    lambda = min(lambda, b / -y);
                }
            }
            let lambda = clamp(lambda, 0.0, 1.0);
            if lambda < 1.0 {
                fl |= flags::YAW_LIMITED;
            }
            let mut w2 = [0.0; 4];
            for ((o, b), y) in w2.iter_mut().zip(&base).zip(&yaw) {
                // Guard against rounding at the edges of [0, 1] (the other branches are in it).
                *o = clamp(b + lambda * y, 0.0, 1.0);
            }
            w2
        }
    };
    if w2.iter().any(|v| *v <= 0.0 || *v >= 1.0) {
        fl |= flags::ROTOR_SATURATED;
    }
    Mixed {
        w: w2.map(sqrt),
        u_applied: m0(&w2),
        flags: fl,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn feasible_commands_pass_unchanged() {
        let u = m0(&[0.2, 0.9, 0.0, 1.0]);
        let m = mix(&u);
        assert_eq!(m.flags & !flags::ROTOR_SATURATED, 0);
        for (a, b) in m.u_applied.iter().zip(&u) {
            assert!((a - b).abs() < 1e-15);
        }
    }

    #[test]
    fn yaw_gives_way_first_then_thrust_then_attitude() {
        // Hover collective with a yaw demand too big to fit: roll, pitch and thrust kept.
        let m = mix(&[1.6, 0.1, -0.2, 3.0]);
        assert_eq!(
            m.flags & (flags::YAW_LIMITED | flags::THRUST_LIMITED | flags::ATTITUDE_LIMITED),
            flags::YAW_LIMITED
        );
        assert!((m.u_applied[0] - 1.6).abs() < 1e-12);
        assert!((m.u_applied[1] - 0.1).abs() < 1e-12 && (m.u_applied[2] + 0.2).abs() < 1e-12);
        assert!(m.u_applied[3] > 0.0 && m.u_applied[3] < 3.0);
        // Full collective with a roll demand: thrust gives way, roll kept.
        let m = mix(&[3.9, 0.5, 0.0, 0.0]);
        assert!(m.flags & flags::THRUST_LIMITED != 0 && m.flags & flags::ATTITUDE_LIMITED == 0);
        assert!((m.u_applied[1] - 0.5).abs() < 1e-12);
        assert!(m.u_applied[0] < 3.9);
        // A roll demand beyond the differential range: scaled, direction kept.
        let m = mix(&[2.0, 3.0, 1.5, 0.0]);
        assert!(m.flags & flags::ATTITUDE_LIMITED != 0);
        assert!((m.u_applied[1] / m.u_applied[2] - 2.0).abs() < 1e-12);
    }

    #[test]
    fn saturation_says_which_way_each_input_is_stuck() {
        // Hover: free every way.
        let u = [1.6, 0.0, 0.0, 0.0];
        assert_eq!(saturation(&u, &mix(&u)), Saturation::default());
        // Too much collective: all four rotors at 1. More u1 is impossible, less is not; roll
        // and pitch are stuck both ways (each pair has one rotor that would have to rise).
        let u = [4.4, 0.0, 0.0, 0.0];
        let s = saturation(&u, &mix(&u));
        assert_eq!(s.positive, [true, true, true, true]);
        assert_eq!(s.negative, [false, true, true, true]);
        // Negative collective: all at 0, only more u1 is possible.
        let u = [-1.0, 0.0, 0.0, 0.0];
        let s = saturation(&u, &mix(&u));
        assert!(!s.positive[0] && s.negative[0]);
        // A feasible command with rotor 3 exactly at 1: more roll (u2 raises rotor 3) and more
        // collective are stuck, less roll is free.
        let u = m0(&[0.25, 0.25, 1.0, 0.5]);
        let s = saturation(&u, &mix(&u));
        assert!(s.positive[0] && s.positive[1] && !s.negative[1] && !s.negative[0]);
        // Thrust moved down to make room for roll: u1 stuck upwards (the flag and the sign of
        // the change say so, as does rotor 3 at 1).
        let u = [3.9, 0.5, 0.0, 0.0];
        let m = mix(&u);
        assert!(m.flags & flags::THRUST_LIMITED != 0);
        assert!(saturation(&u, &m).positive[0] && !saturation(&u, &m).negative[0]);
    }

    #[test]
    fn output_always_in_range_and_finite() {
        let vals = [
            -1e9,
            -5.0,
            -1.0,
            -0.3,
            0.0,
            0.2,
            0.9,
            1.5,
            4.0,
            7.0,
            1e9,
            f64::NAN,
            f64::INFINITY,
        ];
        for a in vals {
            for b in vals {
                for c in vals {
                    for d in vals {
                        let m = mix(&[a, b, c, d]);
                        assert!(
                            m.w.iter().all(|w| (0.0..=1.0).contains(w)),
                            "{a} {b} {c} {d}"
                        );
                    }
                }
            }
        }
    }
}
