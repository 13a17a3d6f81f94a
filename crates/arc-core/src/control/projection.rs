//! Yao's discontinuous projection (paper eq. 22; docs/derivation.md §5), in discrete time.
//!
//! Continuous: θ̂̇ = Proj(Γτ), zero when θ̂ sits on a bound and Γτ points outwards. Discrete
//! (forward Euler then clip): θ̂⁺ = clip(θ̂ + h Γ τ, θmin, θmax), which equals the projection as
//! h → 0 and keeps θ̂ in [θmin, θmax] for any input.

use crate::math::clamp;

/// The projection operator of the continuous law, for tests and analysis.
pub fn proj(theta_hat: f64, v: f64, min: f64, max: f64) -> f64 {
    if (theta_hat >= max && v > 0.0) || (theta_hat <= min && v < 0.0) {
        0.0
    } else {
        v
    }
}

/// One discrete adaptation step. A non-finite candidate leaves θ̂ unchanged and returns false.
pub fn update(theta_hat: &mut f64, rate: f64, h: f64, min: f64, max: f64) -> bool {
    let next = *theta_hat + h * rate;
    if next.is_finite() {
        *theta_hat = clamp(next, min, max);
        true
    } else {
        false
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stays_in_bounds_and_rejects_non_finite() {
        let mut t = 1.0;
        assert!(update(&mut t, 1e9, 1e-3, 0.5, 2.0));
        assert_eq!(t, 2.0);
        assert!(update(&mut t, -1e12, 1e-3, 0.5, 2.0));
        assert_eq!(t, 0.5);
        assert!(!update(&mut t, f64::NAN, 1e-3, 0.5, 2.0));
        assert_eq!(t, 0.5);
        assert!(!update(&mut t, f64::INFINITY, 1e-3, 0.5, 2.0));
        assert_eq!(t, 0.5);
    }

    #[test]
    fn property_p2_holds() {
        // θ̃ (Γ⁻¹ Proj(Γτ) − τ) ≤ 0 for every θ̂ in the box and every true θ in it.
        let (min, max, gamma) = (1.0, 3.0, 5.0);
        for i in 0..=20 {
            let th = min + (max - min) * i as f64 / 20.0;
            for j in 0..=20 {
                let truth = min + (max - min) * j as f64 / 20.0;
                for tau in [-3.0, -0.1, 0.0, 0.2, 4.0] {
                    let v = proj(th, gamma * tau, min, max) / gamma - tau;
                    assert!((th - truth) * v <= 0.0);
                }
            }
        }
    }
}
