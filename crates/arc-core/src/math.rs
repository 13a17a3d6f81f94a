//! The only door to floating-point maths in arc-core.
//!
//! Everything goes through the `libm` crate so that the host and the Cortex-A9 build compute
//! the same bits; clippy's `disallowed-methods` keeps std's `f64` maths out of the crate.

/// sin(x) via libm.
#[inline]
pub fn sin(x: f64) -> f64 {
    libm::sin(x)
}

/// cos(x) via libm.
#[inline]
pub fn cos(x: f64) -> f64 {
    libm::cos(x)
}

/// (sin x, cos x) via libm.
#[inline]
pub fn sin_cos(x: f64) -> (f64, f64) {
    libm::sincos(x)
}

/// The largest integer not above x.
#[inline]
pub fn floor(x: f64) -> f64 {
    libm::floor(x)
}

/// sqrt(x): IEEE 754 requires it correctly rounded, so the hardware instruction and libm give
/// the same bits. libm uses SSE2's `sqrtsd` on x86_64 but integer arithmetic on 32-bit ARM
/// (about 80 instructions); there (hard-float ABI, so a VFP is present) `vsqrt.f64` is used.
#[inline]
pub fn sqrt(x: f64) -> f64 {
    #[cfg(all(target_arch = "arm", target_abi = "eabihf"))]
    {
        vfp_sqrt(x)
    }
    #[cfg(not(all(target_arch = "arm", target_abi = "eabihf")))]
    {
        libm::sqrt(x)
    }
}

#[cfg(all(target_arch = "arm", target_abi = "eabihf"))]
#[inline]
#[allow(unsafe_code)]
fn vfp_sqrt(x: f64) -> f64 {
    let r: f64;
    // SAFETY: one VFP instruction on registers only: no memory, no stack; it can set FPSCR's
    // cumulative exception flags, which nothing reads.
    unsafe {
        core::arch::asm!("vsqrt.f64 {r}, {x}", r = lateout(dreg) r, x = in(dreg) x, options(pure, nomem, nostack));
    }
    r
}

/// |x| via libm.
#[inline]
pub fn abs(x: f64) -> f64 {
    libm::fabs(x)
}

/// e^x via libm.
#[inline]
pub fn exp(x: f64) -> f64 {
    libm::exp(x)
}

/// tanh(x) via libm.
#[inline]
pub fn tanh(x: f64) -> f64 {
    libm::tanh(x)
}

/// atan2(y, x) via libm.
#[inline]
pub fn atan2(y: f64, x: f64) -> f64 {
    libm::atan2(y, x)
}

/// acos(x) via libm (NaN outside [−1, 1]: clamp first).
#[inline]
pub fn acos(x: f64) -> f64 {
    libm::acos(x)
}

/// asin(x) via libm (NaN outside [−1, 1]: clamp first).
#[inline]
pub fn asin(x: f64) -> f64 {
    libm::asin(x)
}

/// Natural logarithm via libm.
#[inline]
pub fn ln(x: f64) -> f64 {
    libm::log(x)
}

/// Clamp that never panics: the result is `lo` if `x < lo`, `hi` if `x > hi`, else `x`.
///
/// Unlike `f64::clamp` it accepts any bounds; a NaN `x` comes back NaN, so callers that store
/// the result must check finiteness first.
#[inline]
pub fn clamp(x: f64, lo: f64, hi: f64) -> f64 {
    if x < lo {
        lo
    } else if x > hi {
        hi
    } else {
        x
    }
}

/// The smaller of two values (NaN-propagation is not relied on).
#[inline]
pub fn min(a: f64, b: f64) -> f64 {
    if a < b {
        a
    } else {
        b
    }
}

/// The larger of two values.
#[inline]
pub fn max(a: f64, b: f64) -> f64 {
    if a > b {
        a
    } else {
        b
    }
}

/// Wrap an angle to (−π, π].
#[inline]
pub fn wrap_angle(a: f64) -> f64 {
    use core::f64::consts::PI;
    if a > -PI && a <= PI {
        return a;
    }
    let two_pi = 2.0 * PI;
    let mut w = a - two_pi * libm::floor((a + PI) / two_pi);
    // floor puts w in [−π, π); move the left end to the right end.
    if w <= -PI {
        w += two_pi;
    }
    w
}

/// True when every element is finite.
#[inline]
pub fn all_finite(xs: &[f64]) -> bool {
    xs.iter().all(|x| x.is_finite())
}

#[cfg(test)]
mod tests {
    use super::*;
    use core::f64::consts::PI;

    #[test]
    fn wrap_angle_range_and_identity() {
        assert_eq!(wrap_angle(0.3), 0.3);
        assert_eq!(wrap_angle(PI), PI);
        assert!((wrap_angle(-PI) - PI).abs() < 1e-15);
        assert!((wrap_angle(3.0 * PI) - PI).abs() < 1e-12);
        assert!((wrap_angle(7.0) - (7.0 - 2.0 * PI)).abs() < 1e-12);
        assert!((wrap_angle(-7.0) - (-7.0 + 2.0 * PI)).abs() < 1e-12);
        for k in -50..50 {
            let a = 0.37 * k as f64;
            let w = wrap_angle(a);
            assert!(w > -PI && w <= PI, "{a} -> {w}");
            let turns = (a - w) / (2.0 * PI);
            assert!((turns - turns.round()).abs() < 1e-9);
        }
    }

    #[test]
    fn clamp_never_panics() {
        assert_eq!(clamp(2.0, 0.0, 1.0), 1.0);
        assert_eq!(clamp(-2.0, 0.0, 1.0), 0.0);
        assert_eq!(clamp(0.5, f64::NAN, 1.0), 0.5);
        assert!(clamp(f64::NAN, 0.0, 1.0).is_nan());
    }
}
