//! The vehicle: mass, inertia, rotor constants and arm length, validated where they enter.
//!
//! Rotor speeds are normalised (w = PWM ∈ [0, 1]), which is why cT is in N and cQ in N m:
//! a rotor at full command gives cT newtons (paper, Section IV; docs/derivation.md §2).

use nalgebra::Matrix3;

use crate::error::{finite, positive, Error};

/// Physical parameters of a quadrotor in the plus configuration of the paper (eq. 12).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Vehicle {
    mass: f64,
    inertia: Matrix3<f64>,
    ct: f64,
    cq: f64,
    arm: f64,
    g: f64,
}

/// The field an unusable Θ is reported under.
const THETA_FIELD: &str =
    "Θ = [ct/mass, ct·arm/Ixx, ct·arm/Iyy, cq/Izz] (from mass, inertia, ct, cq, arm)";
/// The field an unusable hover command is reported under.
const HOVER_FIELD: &str = "the hover command mass·g/(4·ct) (from mass, g, ct)";

impl Vehicle {
    /// The QBall2 of the paper's Section IV: m = 1.73 kg, Ixx = Iyy = 0.3 kg m², Izz = 0.4 kg m²,
    /// cT = 12 N, cQ = 0.4 N m, d = 0.2 m, g = 9.81 m/s².
    pub fn qball2() -> Self {
        Self {
            mass: 1.73,
            inertia: Matrix3::from_diagonal(&nalgebra::Vector3::new(0.3, 0.3, 0.4)),
            ct: 12.0,
            cq: 0.4,
            arm: 0.2,
            g: 9.81,
        }
    }

    /// A vehicle from its parameters: mass (kg), inertia about the centre of mass in the body
    /// frame (kg m², symmetric positive definite), thrust and torque constants at full command
    /// (N, N m), arm length (m), gravity (m/s²). Every value must be finite and positive.
    pub fn new(
        mass: f64,
        inertia: Matrix3<f64>,
        ct: f64,
        cq: f64,
        arm: f64,
        g: f64,
    ) -> Result<Self, Error> {
        let v = Self {
            mass: positive("mass", mass)?,
            inertia: spd("inertia", inertia)?,
            ct: positive("ct", ct)?,
            cq: positive("cq", cq)?,
            arm: positive("arm", arm)?,
            g: positive("g", g)?,
        };
        // Finite parameters can still give an overflowing Θ (e.g. cT·d near f64::MAX) or a hover
        // thrust that does not exist: the laws divide by both.
        // Named by what the caller gave, not by the derived quantity alone.
        for t in v.theta() {
            positive(THETA_FIELD, t)?;
        }
        positive(HOVER_FIELD, v.hover_w2())?;
        Ok(v)
    }

    /// Mass (kg).
    pub fn mass(&self) -> f64 {
        self.mass
    }
    /// Inertia about the centre of mass, body frame (kg m²).
    pub fn inertia(&self) -> Matrix3<f64> {
        self.inertia
    }
    /// Thrust of one rotor at full command (N).
    pub fn ct(&self) -> f64 {
        self.ct
    }
    /// Reaction torque of one rotor at full command (N m).
    pub fn cq(&self) -> f64 {
        self.cq
    }
    /// Distance from the centre of mass to each rotor (m).
    pub fn arm(&self) -> f64 {
        self.arm
    }
    /// Gravitational acceleration (m/s²).
    pub fn g(&self) -> f64 {
        self.g
    }

    /// Squared rotor command at which the vehicle hovers: w² = m g / (4 cT).
    pub fn hover_w2(&self) -> f64 {
        self.mass * self.g / (4.0 * self.ct)
    }

    /// The design model's parameters (eq. 13): Θ = [cT/m, cT d/Ixx, cT d/Iyy, cQ/Izz].
    pub fn theta(&self) -> [f64; 4] {
        [
            self.ct / self.mass,
            self.ct * self.arm / self.inertia.m11,
            self.ct * self.arm / self.inertia.m22,
            self.cq / self.inertia.m33,
        ]
    }

    /// The paper's parameter box: numerator and denominator of each θ_i each off by ±20 %,
    /// θ_min = 0.8/1.2 Θ and θ_max = 1.2/0.8 Θ. Returns (θ_min, θ_max).
    pub fn theta_bounds(&self) -> ([f64; 4], [f64; 4]) {
        paper_box(&self.theta())
    }
}

/// The paper's box around a nominal Θ: numerator and denominator each known to ±20 %, so each
/// θ_i lies in [0.8/1.2, 1.2/0.8] times its nominal value.
pub fn paper_box(theta: &[f64; 4]) -> ([f64; 4], [f64; 4]) {
    (theta.map(|v| v * 0.8 / 1.2), theta.map(|v| v * 1.2 / 0.8))
}

/// The matrix if it is finite, symmetric and positive definite (Sylvester's criterion).
pub(crate) fn spd(field: &'static str, m: Matrix3<f64>) -> Result<Matrix3<f64>, Error> {
    for v in m.iter() {
        finite(field, *v)?;
    }
    let scale = m
        .iter()
        .fold(0.0_f64, |a, v| crate::math::max(a, crate::math::abs(*v)));
    let tol = 1e-12 * scale;
    if crate::math::abs(m.m12 - m.m21) > tol
        || crate::math::abs(m.m13 - m.m31) > tol
        || crate::math::abs(m.m23 - m.m32) > tol
    {
        return Err(Error::NotSymmetric { field });
    }
    let d1 = m.m11;
    let d2 = m.m11 * m.m22 - m.m12 * m.m21;
    let d3 = m.determinant();
    if d1 > 0.0 && d2 > 0.0 && d3 > 0.0 {
        Ok(m)
    } else {
        Err(Error::NotPositiveDefinite { field })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn qball2_theta_and_bounds() {
        let v = Vehicle::qball2();
        let t = v.theta();
        // cT/m = 12/1.73, cT d/I = 12·0.2/0.3, cQ/Izz = 0.4/0.4.
        assert!((t[0] - 6.936_416_184_971_098).abs() < 1e-12);
        assert!((t[1] - 8.0).abs() < 1e-12 && (t[2] - 8.0).abs() < 1e-12);
        assert!((t[3] - 1.0).abs() < 1e-12);
        let (lo, hi) = v.theta_bounds();
        assert!((lo[0] - 4.624_277_456_647_399).abs() < 1e-12);
        assert!((hi[0] - 10.404_624_277_456_647).abs() < 1e-12);
        assert!((lo[3] - 2.0 / 3.0).abs() < 1e-12 && (hi[3] - 1.5).abs() < 1e-12);
        // Hover: w² = m g / (4 cT) = 0.3535..., PWM 0.5946.
        assert!((v.hover_w2() - 0.353_568_75).abs() < 1e-12);
    }

    #[test]
    fn rejects_bad_parameters_naming_the_field() {
        let i = Vehicle::qball2().inertia();
        assert_eq!(
            Vehicle::new(-1.0, i, 12.0, 0.4, 0.2, 9.81),
            Err(Error::NotPositive {
                field: "mass",
                value: -1.0
            })
        );
        assert!(matches!(
            Vehicle::new(1.0, i, f64::NAN, 0.4, 0.2, 9.81),
            Err(Error::NotFinite { field: "ct", .. })
        ));
        assert!(matches!(
            Vehicle::new(1.0, i, 12.0, 0.4, 0.0, 9.81),
            Err(Error::NotPositive { field: "arm", .. })
        ));
        let mut asym = i;
        asym.m12 = 0.01;
        assert_eq!(
            Vehicle::new(1.0, asym, 12.0, 0.4, 0.2, 9.81),
            Err(Error::NotSymmetric { field: "inertia" })
        );
        let mut indef = i;
        indef.m33 = -0.1;
        assert_eq!(
            Vehicle::new(1.0, indef, 12.0, 0.4, 0.2, 9.81),
            Err(Error::NotPositiveDefinite { field: "inertia" })
        );
        let mut bad = i;
        bad.m22 = f64::INFINITY;
        assert!(matches!(
            Vehicle::new(1.0, bad, 12.0, 0.4, 0.2, 9.81),
            Err(Error::NotFinite {
                field: "inertia",
                ..
            })
        ));
    }

    #[test]
    fn finite_parameters_with_an_overflowing_theta_are_refused() {
        let i = Vehicle::qball2().inertia();
        assert!(matches!(
            Vehicle::new(1.73, i, 12.0, 0.4, 1.7e308, 9.81),
            Err(Error::NotFinite {
                field: THETA_FIELD,
                ..
            })
        ));
    }

    #[test]
    fn error_messages_name_field_and_value() {
        let e = Error::NotPositive {
            field: "mass",
            value: -1.5,
        };
        let mut buf = [0u8; 64];
        let s = fmt_into(&mut buf, &e);
        assert_eq!(s, "mass must be > 0, got -1.5");
    }

    fn fmt_into<'a>(buf: &'a mut [u8], e: &Error) -> &'a str {
        use core::fmt::Write;
        struct W<'b> {
            buf: &'b mut [u8],
            n: usize,
        }
        impl Write for W<'_> {
            fn write_str(&mut self, s: &str) -> core::fmt::Result {
                let b = s.as_bytes();
                let end = self.n + b.len();
                self.buf
                    .get_mut(self.n..end)
                    .ok_or(core::fmt::Error)?
                    .copy_from_slice(b);
                self.n = end;
                Ok(())
            }
        }
        let mut w = W { buf, n: 0 };
        write!(w, "{e}").ok();
        let n = w.n;
        core::str::from_utf8(w.buf.get(..n).unwrap_or(&[])).unwrap_or("")
    }
}
