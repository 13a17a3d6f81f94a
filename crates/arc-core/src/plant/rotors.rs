//! Rotor model and forward mixing (eqs. 10–12).
//!
//! T_i = cT_i w_i², Q_i = cQ_i w_i² with w_i ∈ [0, 1] the normalised command (PWM). The wrench
//! is the allocation's A w² = diag(k) N w² ([`crate::airframe`], where the rotors are): for the
//! paper's plus layout eq. (12) with its τx row corrected.

use nalgebra::Vector3;

use crate::airframe::Commands;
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

/// Thrust and torques from squared commands w² (A w²). `efficiency`
/// scales each rotor's thrust and torque (1 = healthy).
pub fn wrench(v: &Vehicle, w2: &[f64; 4], efficiency: &[f64; 4]) -> Wrench {
    let [a, b, c, d] = [
        w2[0] * efficiency[0],
        w2[1] * efficiency[1],
        w2[2] * efficiency[2],
        w2[3] * efficiency[3],
    ];
    let alloc = v.allocation();
    let [k1, k2, k3, k4] = alloc.scale();
    let [sum, roll, pitch, yaw] = alloc.forward(&[a, b, c, d]);
    Wrench {
        thrust: k1 * sum,
        torque: Vector3::new(k2 * roll, k3 * pitch, k4 * yaw),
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
    fn any_geometry_gives_the_sum_of_each_rotors_force_and_moment() {
        // Unequal rotors anywhere: τ = Σ r_i × (T_i e3) ∓ Q_i e3, T_i = cT_i w_i².
        let rotors = [
            crate::airframe::Rotor {
                x: 0.21,
                y: -0.13,
                ccw: true,
                ct: 11.0,
                cq: 0.35,
                ..Default::default()
            },
            crate::airframe::Rotor {
                x: -0.18,
                y: 0.16,
                ccw: true,
                ct: 12.5,
                cq: 0.41,
                ..Default::default()
            },
            crate::airframe::Rotor {
                x: 0.15,
                y: 0.19,
                ccw: false,
                ct: 10.2,
                cq: 0.38,
                ..Default::default()
            },
            crate::airframe::Rotor {
                x: -0.2,
                y: -0.17,
                ccw: false,
                ct: 12.0,
                cq: 0.4,
                ..Default::default()
            },
        ];
        let v = Vehicle::from_rotors(1.5, Vehicle::qball2().inertia(), rotors, 9.81).unwrap();
        let w2 = [0.3, 0.55, 0.42, 0.61];
        let (mut f, mut tau) = (0.0, Vector3::zeros());
        for (r, w) in rotors.iter().zip(&w2) {
            let t = r.ct * w;
            f += t;
            tau += Vector3::new(r.x, r.y, 0.0).cross(&Vector3::new(0.0, 0.0, t));
            tau.z += if r.ccw { -r.cq * w } else { r.cq * w };
        }
        let got = wrench(&v, &w2, &[1.0; 4]);
        assert!((got.thrust - f).abs() < 1e-13 && (got.torque - tau).norm() < 1e-13);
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
