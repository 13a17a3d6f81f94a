//! The 8th-order reference prefilter H(s) = ω⁸/(s + ω)⁸ in companion form, discretised exactly.
//!
//! The state ξ = [r_f, ṙ_f, …, r_f⁽⁷⁾] holds the filtered reference and its derivatives exactly,
//! so the laws need no numerical differentiation (the paper's "eighth order filter" with its
//! structure and bandwidth chosen here; docs/derivation.md §9).
//!
//! Discretisation with a first-order hold, with no matrix exponential routine: A = −ωI + N with
//! N nilpotent (N⁸ = 0), so e^{As} = e^{−ωs} Σ_{k<8} N^k s^k / k! exactly, and the input
//! integrals reduce to scalar series in ωh.

use nalgebra::{SMatrix, SVector};

use crate::error::{positive, Error};
use crate::math::exp;

/// Order of the filter.
pub const ORDER: usize = 8;
type Mat = SMatrix<f64, ORDER, ORDER>;
type Vec8 = SVector<f64, ORDER>;

/// Largest ω·h accepted: the scalar series below converge fast and without cancellation there.
pub const MAX_OMEGA_H: f64 = 2.0;

/// Terms of the scalar series: (ωh)^40/40! < 1e-36 for ωh ≤ 2.
const SERIES_TERMS: usize = 40;

/// The prefilter of one channel.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Prefilter {
    phi: Mat,
    gamma_u: Vec8,
    gamma_v: Vec8,
    xi: Vec8,
    /// Exactly at rest at this value (set by `reset`, cleared by the first input that moves).
    rest: Option<f64>,
    omega: f64,
    h: f64,
}

fn binomial8(k: usize) -> f64 {
    [1.0, 8.0, 28.0, 56.0, 70.0, 56.0, 28.0, 8.0, 1.0]
        .get(k)
        .copied()
        .unwrap_or(0.0)
}

fn factorial(k: usize) -> f64 {
    (1..=k).fold(1.0, |a, i| a * i as f64)
}

/// ∫₀ʰ e^{−ωs} s^k/k! ds and ∫₀ʰ e^{−ωs} s^k (h − s)/k! ds as alternating series in ωh.
fn input_integrals(omega: f64, h: f64, k: usize) -> (f64, f64) {
    let kf = k as f64;
    let base = libm::pow(h, kf + 1.0) / factorial(k);
    let (mut i_k, mut j_k) = (0.0, 0.0);
    let mut term = 1.0; // (−ωh)^n / n!
    for n in 0..SERIES_TERMS {
        let m = n as f64 + kf;
        i_k += term / (m + 1.0);
        j_k += term / ((m + 1.0) * (m + 2.0));
        term *= -omega * h / (n as f64 + 1.0);
    }
    (base * i_k, base * h * j_k)
}

impl Prefilter {
    /// A filter of bandwidth `omega` (rad/s) stepped every `h` s, at rest at 0.
    pub fn new(omega: f64, h: f64) -> Result<Self, Error> {
        let omega = positive("filter_bandwidth", omega)?;
        let h = positive("dt", h)?;
        if omega * h > MAX_OMEGA_H {
            return Err(Error::OutOfRange {
                field: "filter_bandwidth * dt",
                value: omega * h,
                min: 0.0,
                max: MAX_OMEGA_H,
            });
        }
        let a = Self::companion(omega);
        let n = a + Mat::identity() * omega;
        let w8 = libm::pow(omega, ORDER as f64);
        let b = Vec8::from_fn(|i, _| if i == ORDER - 1 { w8 } else { 0.0 });
        let (mut phi, mut gamma_u, mut gamma_v) = (Mat::zeros(), Vec8::zeros(), Vec8::zeros());
        let mut nk = Mat::identity(); // N^k
        for k in 0..ORDER {
            phi += nk * (libm::pow(h, k as f64) / factorial(k));
            let (ik, jk) = input_integrals(omega, h, k);
            let nkb = nk * b;
            gamma_u += nkb * ik;
            gamma_v += nkb * jk;
            nk *= n;
        }
        phi *= exp(-omega * h);
        // ω and h each finite can still give coefficients that are not: ω = 1e-300 with
        // h = 1e300 underflows ω⁸ to 0 and overflows hᵏ. Such a filter would yield NaN.
        let mut coefficients = phi.iter().chain(gamma_u.iter()).chain(gamma_v.iter());
        let representable = w8 >= f64::MIN_POSITIVE && coefficients.all(|c| c.is_finite());
        if !representable {
            return Err(Error::NotFinite {
                field: "filter_bandwidth with dt (the prefilter's discretisation)",
                value: omega,
            });
        }
        Ok(Self {
            phi,
            gamma_u,
            gamma_v,
            xi: Vec8::zeros(),
            rest: Some(0.0),
            omega,
            h,
        })
    }

    /// The continuous-time companion matrix A of (s + ω)⁸.
    pub fn companion(omega: f64) -> Mat {
        Mat::from_fn(|i, j| {
            if i + 1 < ORDER {
                if j == i + 1 {
                    1.0
                } else {
                    0.0
                }
            } else {
                -binomial8(j) * libm::pow(omega, (ORDER - j) as f64)
            }
        })
    }

    /// Put the filter at rest at value r (all derivatives zero).
    pub fn reset(&mut self, r: f64) {
        self.xi = Vec8::from_fn(|i, _| if i == 0 { r } else { 0.0 });
        self.rest = Some(r);
    }

    /// Advance one step: the input moves linearly from `r_start` (its right limit at this grid
    /// point) to `r_end` (its left limit at the next grid point).
    pub fn update(&mut self, r_start: f64, r_end: f64) {
        // At rest at r with the input held at r the exact solution stays [r, 0, …]: skip the
        // 8 × 8 product (most channels of most flights sit still most of the time).
        if let Some(r) = self.rest {
            if r_start == r && r_end == r {
                return;
            }
        }
        self.rest = None;
        let slope_h = r_end - r_start; // (slope · h); Γv already carries the 1/h.
        self.xi = self.phi * self.xi + self.gamma_u * r_start + self.gamma_v * (slope_h / self.h);
    }

    /// Filtered value and its first three derivatives.
    pub fn output(&self) -> [f64; 4] {
        let [a, b, c, d, ..]: [f64; ORDER] = self.xi.into();
        [a, b, c, d]
    }

    /// The whole state [r_f, ṙ_f, …, r_f⁽⁷⁾].
    pub fn state(&self) -> [f64; ORDER] {
        self.xi.into()
    }

    /// Bandwidth ω (rad/s).
    pub fn omega(&self) -> f64 {
        self.omega
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Step response of (ω/(s+ω))⁸ and its derivatives in closed form:
    /// y = 1 − e^{−ωt} Σ_{j<8} (ωt)^j/j!, y⁽ᵏ⁾ = d^{k−1}/dt^{k−1} [ω⁸ t⁷ e^{−ωt}/7!].
    fn step_response(omega: f64, t: f64) -> [f64; 4] {
        let x = omega * t;
        let e = (-x).exp();
        let y = 1.0
            - e * (0..8)
                .map(|j| x.powi(j) / factorial(j as usize))
                .sum::<f64>();
        let f7 = factorial(7);
        // g(t) = ω⁸ t⁷ e^{−ωt}/7!; g' and g'' by the product rule.
        let g = omega.powi(8) * t.powi(7) * e / f7;
        let g1 = omega.powi(8) * e / f7 * (7.0 * t.powi(6) - omega * t.powi(7));
        let g2 = omega.powi(8) * e / f7
            * (42.0 * t.powi(5) - 14.0 * omega * t.powi(6) + omega * omega * t.powi(7));
        [y, g, g1, g2]
    }

    #[test]
    fn step_response_is_exact() {
        let (omega, h) = (4.0, 1e-3);
        let mut f = Prefilter::new(omega, h).unwrap();
        f.reset(0.0);
        let mut worst = [0.0f64; 4];
        for k in 1..=6000 {
            f.update(1.0, 1.0);
            let t = k as f64 * h;
            let want = step_response(omega, t);
            for (w, (a, b)) in worst.iter_mut().zip(f.output().iter().zip(&want)) {
                *w = w.max((a - b).abs() / (1.0 + b.abs()));
            }
        }
        for w in worst {
            assert!(w < 1e-11, "{worst:?}");
        }
    }

    #[test]
    fn ramp_is_exact_and_derivatives_are_consistent() {
        // Ramp input r = t: the filtered output is t − 8/ω + (terms decaying as e^{−ωt}).
        // Check against the analytic response: r_f(t) = ∫ step response = t − 8/ω +
        // e^{−ωt} Σ_{j<8} (8 − j)/ω · (ωt)^j/j!.
        let (omega, h) = (4.0, 1e-3);
        let mut f = Prefilter::new(omega, h).unwrap();
        for k in 0..8000 {
            let (t0, t1) = (k as f64 * h, (k + 1) as f64 * h);
            f.update(t0, t1);
            let t = t1;
            let x = omega * t;
            let tail: f64 = (0..8)
                .map(|j| (8 - j) as f64 / omega * x.powi(j) / factorial(j as usize))
                .sum();
            let want = t - 8.0 / omega + (-x).exp() * tail;
            assert!(
                (f.output()[0] - want).abs() < 1e-11,
                "t={t}: {} vs {want}",
                f.output()[0]
            );
            // ṙ_f is the step response.
            assert!((f.output()[1] - step_response(omega, t)[0]).abs() < 1e-11);
        }
    }

    #[test]
    fn companion_has_the_right_characteristic_polynomial() {
        // (A + ωI) is nilpotent: its 8th power vanishes.
        let omega = 4.0;
        let n = Prefilter::companion(omega) + Mat::identity() * omega;
        let mut p = Mat::identity();
        for _ in 0..8 {
            p *= n;
        }
        assert!(p.norm() < 1e-6 * omega.powi(8), "{}", p.norm());
    }

    #[test]
    fn rest_is_held_exactly_and_left_on_the_first_move() {
        let mut f = Prefilter::new(4.0, 1e-3).unwrap();
        f.reset(0.7);
        for _ in 0..1000 {
            f.update(0.7, 0.7);
        }
        assert_eq!(f.state(), [0.7, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
        // The same move from rest, with and without the held stretch before it, is the same.
        let mut g = Prefilter::new(4.0, 1e-3).unwrap();
        g.reset(0.7);
        f.update(0.7, 1.0);
        g.update(0.7, 1.0);
        assert_eq!(f.state(), g.state());
        assert!(f.state()[0] > 0.7 - 1e-12 && f.state()[7] > 0.0);
    }

    #[test]
    fn rejects_bad_bandwidth() {
        assert!(Prefilter::new(0.0, 1e-3).is_err());
        assert!(Prefilter::new(f64::NAN, 1e-3).is_err());
        assert!(Prefilter::new(4.0, 1.0).is_err());
    }

    #[test]
    fn refuses_a_bandwidth_and_period_whose_discretisation_is_not_finite() {
        // ω h = 1 is inside the range, but ω⁸ underflows and hᵏ overflows (issue 17: this
        // used to be accepted and then yield NaN).
        let e = Prefilter::new(1e-300, 1e300).unwrap_err();
        assert!(
            matches!(e, Error::NotFinite { field, .. } if field.starts_with("filter_bandwidth with dt")),
            "{e:?}"
        );
        assert!(Prefilter::new(1e-40, 1e-3).is_err()); // ω⁸ = 1e-320: subnormal
                                                       // The extremes of ordinary use still build, with finite outputs.
        for (w, h) in [(1e-3, 1e-4), (1e3, 1e-4), (4.0, 1e-5)] {
            let mut f = Prefilter::new(w, h).unwrap();
            f.reset(0.0);
            for _ in 0..10 {
                f.update(1.0, 1.0);
                assert!(f.state().iter().all(|v| v.is_finite()));
            }
        }
    }
}
