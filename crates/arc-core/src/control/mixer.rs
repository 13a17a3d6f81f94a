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
