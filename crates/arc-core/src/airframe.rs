//! The airframe's allocation: four rotor commands and the mixing matrix M0 of eq. (12) in w²
//! units, with its inverse.
//!
//! Rotor 1 sits at (−d, 0), rotor 2 at (+d, 0), rotor 3 at (0, +d), rotor 4 at (0, −d) in the
//! body frame; rotors 1 and 2 spin opposite to 3 and 4. The virtual inputs u = M0 w² with
//! M0 = [1 1 1 1; 0 0 1 −1; 1 −1 0 0; 1 1 −1 −1] are eq. (12) (its τx row corrected to
//! (0, 0, d cT, −d cT)) divided through by the constants the design model folds into Θ: the
//! plant scales them back into thrust and torques, a controller inverts them.

/// Four rotor commands w_i (normalised rotor speed = PWM, dimensionless).
pub type Commands = [f64; 4];

/// w² = M0⁻¹ u, unclipped.
#[inline]
pub fn m0_inverse(u: &[f64; 4]) -> [f64; 4] {
    let [u1, u2, u3, u4] = *u;
    [
        (u1 + u4) / 4.0 + u3 / 2.0,
        (u1 + u4) / 4.0 - u3 / 2.0,
        (u1 - u4) / 4.0 + u2 / 2.0,
        (u1 - u4) / 4.0 - u2 / 2.0,
    ]
}

/// u = M0 w².
#[inline]
pub fn m0(w2: &[f64; 4]) -> [f64; 4] {
    let [a, b, c, d] = *w2;
    [a + b + c + d, c - d, a - b, a + b - c - d]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inverse_inverts_forward() {
        let w2 = [0.1, 0.7, 0.35, 0.5];
        let back = m0_inverse(&m0(&w2));
        for (a, b) in back.iter().zip(&w2) {
            assert!((a - b).abs() < 1e-15);
        }
    }
}
