//! Attitude kinematics of the Z-X-Y Euler angles of the paper's eq. (2).
//!
//! R = Rz(ψ) Rx(φ) Ry(θ) maps body to inertial coordinates. Body rates and Euler rates are
//! related by ω = W(φ, θ) [φ̇, θ̇, ψ̇] (eq. 9 with ω, not ω̇, on the left); det W = cos φ, so the
//! Euler rates are singular at φ = ±90°.
//!
//! At the crate root because the controllers, the sensing chain and the simulator all use it.

use nalgebra::{Matrix3, Vector3};

use crate::math::sin_cos;
use crate::state::{State, P, PHI, PSI, Q, R, THETA, VX, VY, VZ, X, Y, Z};

/// Smallest |cos φ| accepted: below it (within about 0.06° of ±90° roll) the Euler rates are
/// singular and the measurement is rejected.
pub const MIN_COS_ROLL: f64 = 1e-3;

/// R = Rz(ψ) Rx(φ) Ry(θ), multiplied out as in eq. (2).
pub fn rotation(phi: f64, theta: f64, psi: f64) -> Matrix3<f64> {
    rotation_of([sin_cos(phi), sin_cos(theta), sin_cos(psi)])
}

/// [`rotation`] from the (sine, cosine) pairs of φ, θ and ψ already taken.
pub fn rotation_of([(sf, cf), (st, ct), (sp, cp)]: [(f64, f64); 3]) -> Matrix3<f64> {
    Matrix3::new(
        ct * cp - sf * st * sp,
        -cf * sp,
        st * cp + sf * ct * sp,
        ct * sp + sf * st * cp,
        cf * cp,
        st * sp - sf * ct * cp,
        -cf * st,
        sf,
        cf * ct,
    )
}

/// Euler-angle rates [φ̇, θ̇, ψ̇] from body rates [p, q, r] (the inverse of W).
///
/// φ̇ = cθ p + sθ r, ψ̇ = (−sθ p + cθ r)/cφ, θ̇ = q − sφ ψ̇. Not finite at cos φ = 0.
pub fn euler_rates(phi: f64, theta: f64, w: Vector3<f64>) -> Vector3<f64> {
    let (sf, cf) = sin_cos(phi);
    let (st, ct) = sin_cos(theta);
    let phi_dot = ct * w.x + st * w.z;
    let psi_dot = (-st * w.x + ct * w.z) / cf;
    let theta_dot = w.y - sf * psi_dot;
    Vector3::new(phi_dot, theta_dot, psi_dot)
}

/// Body rates [p, q, r] from Euler-angle rates: ω = W [φ̇, θ̇, ψ̇],
/// W = [cθ 0 −cφsθ; 0 1 sφ; sθ 0 cφcθ].
pub fn body_rates(phi: f64, theta: f64, e: Vector3<f64>) -> Vector3<f64> {
    let (sf, cf) = sin_cos(phi);
    let (st, ct) = sin_cos(theta);
    Vector3::new(
        ct * e.x - cf * st * e.z,
        e.y + sf * e.z,
        st * e.x + cf * ct * e.z,
    )
}

/// The paper's eq. (1) ordering [z, ż, y, ẏ, φ, φ̇, x, ẋ, θ, θ̇, ψ, ψ̇] (Euler-angle rates)
/// from a plant state.
pub fn to_paper_state(s: &State) -> [f64; 12] {
    let e = euler_rates(s[PHI], s[THETA], Vector3::new(s[P], s[Q], s[R]));
    [
        s[Z], s[VZ], s[Y], s[VY], s[PHI], e.x, s[X], s[VX], s[THETA], e.y, s[PSI], e.z,
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rotation_is_the_product_of_elementary_rotations() {
        let (phi, theta, psi): (f64, f64, f64) = (0.3, -0.7, 2.1);
        let rz = Matrix3::new(
            psi.cos(),
            -psi.sin(),
            0.0,
            psi.sin(),
            psi.cos(),
            0.0,
            0.0,
            0.0,
            1.0,
        );
        let rx = Matrix3::new(
            1.0,
            0.0,
            0.0,
            0.0,
            phi.cos(),
            -phi.sin(),
            0.0,
            phi.sin(),
            phi.cos(),
        );
        let ry = Matrix3::new(
            theta.cos(),
            0.0,
            theta.sin(),
            0.0,
            1.0,
            0.0,
            -theta.sin(),
            0.0,
            theta.cos(),
        );
        let r = rotation(phi, theta, psi);
        assert!((r - rz * rx * ry).norm() < 1e-14);
        assert!((r.transpose() * r - Matrix3::identity()).norm() < 1e-14);
    }

    #[test]
    fn euler_rates_invert_body_rates() {
        let e = Vector3::new(0.4, -1.3, 2.2);
        let w = body_rates(0.5, -0.9, e);
        assert!((euler_rates(0.5, -0.9, w) - e).norm() < 1e-13);
    }

    #[test]
    fn w_matches_angular_velocity_of_the_rotation() {
        // ω_body = (Rᵀ Ṙ)^∨, Ṙ by central difference along a path of Euler angles.
        let (a0, rates) = (Vector3::new(0.2, -0.4, 1.0), Vector3::new(0.7, -0.3, 0.5));
        let h = 1e-6;
        let rp = rotation(a0.x + h * rates.x, a0.y + h * rates.y, a0.z + h * rates.z);
        let rm = rotation(a0.x - h * rates.x, a0.y - h * rates.y, a0.z - h * rates.z);
        let r = rotation(a0.x, a0.y, a0.z);
        let skew = r.transpose() * (rp - rm) / (2.0 * h);
        let w = Vector3::new(skew.m32, skew.m13, skew.m21);
        assert!((w - body_rates(a0.x, a0.y, rates)).norm() < 1e-8);
    }
}
