//! Rotor model and forward mixing (eqs. 10–12).
//!
//! T_i = cT w_i², Q_i = cQ w_i² with w_i ∈ [0, 1] the normalised command (PWM). The mixing is
//! eq. (12) with its τx row corrected: M0 of [`crate::airframe`] (the rotor layout is there)
//! scaled by cT, d cT and cQ.

use nalgebra::Vector3;

use crate::airframe::{m0, Commands};
use crate::error::Error;
use crate::vehicle::Vehicle;

/// Total thrust along body z (N) and body torque (N m) produced by the rotors.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Wrench {
    /// Total thrust F = Σ T_i along body z (N).
    pub thrust: f64,
    /// Body torque [τx, τy, τz] (N m).
    pub torque: Vector3<f64>,
}

/// Commands clipped to [0, 1]; a non-finite command is an error (field `w`).
pub fn clip_commands(w: &Commands) -> Result<Commands, Error> {
    for v in w {
        if !v.is_finite() {
            return Err(Error::NotFinite {
                field: "w",
                value: *v,
            });
        }
    }
    Ok(w.map(|v| crate::math::clamp(v, 0.0, 1.0)))
}

/// Thrust and torques from squared commands w² (eq. 12, corrected τx row). `efficiency`
/// scales each rotor's thrust and torque (1 = healthy).
pub fn wrench(v: &Vehicle, w2: &[f64; 4], efficiency: &[f64; 4]) -> Wrench {
    let [a, b, c, d] = [
        w2[0] * efficiency[0],
        w2[1] * efficiency[1],
        w2[2] * efficiency[2],
        w2[3] * efficiency[3],
    ];
    let (ct, cq, arm) = (v.ct(), v.cq(), v.arm());
    let [sum, roll, pitch, yaw] = m0(&[a, b, c, d]);
    Wrench {
        thrust: ct * sum,
        torque: Vector3::new(arm * ct * roll, arm * ct * pitch, cq * yaw),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mixing_matches_rotor_positions() {
        // τ = Σ r_i × (T_i e3) + yaw reaction; r_1 = (−d,0,0), r_2 = (d,0,0), r_3 = (0,d,0), r_4 = (0,−d,0).
        let v = Vehicle::qball2();
        let w2 = [0.1, 0.25, 0.4, 0.7];
        let pos = [
            Vector3::new(-0.2, 0.0, 0.0),
            Vector3::new(0.2, 0.0, 0.0),
            Vector3::new(0.0, 0.2, 0.0),
            Vector3::new(0.0, -0.2, 0.0),
        ];
        let spin = [1.0, 1.0, -1.0, -1.0];
        let mut tau = Vector3::zeros();
        for i in 0..4 {
            tau += pos[i].cross(&Vector3::new(0.0, 0.0, v.ct() * w2[i]));
            tau.z += spin[i] * v.cq() * w2[i];
        }
        // With T along +z at r = (x, y, 0): τ = (y T, −x T, 0).
        let got = wrench(&v, &w2, &[1.0; 4]);
        assert!((got.torque - tau).norm() < 1e-14);
        assert!((got.thrust - 12.0 * 1.45).abs() < 1e-12);
    }

    #[test]
    fn commands_clip_and_reject_non_finite() {
        assert_eq!(
            clip_commands(&[-0.5, 0.3, 1.5, 1.0]),
            Ok([0.0, 0.3, 1.0, 1.0])
        );
        assert!(matches!(
            clip_commands(&[0.0, f64::NAN, 0.0, 0.0]),
            Err(Error::NotFinite { field: "w", .. })
        ));
    }
}
