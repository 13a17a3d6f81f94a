//! The air near the floor and around the vehicle: ground effect (Cheeseman–Bennett) and
//! quadratic parasitic drag with the rotors' H-force (RotorPy's form), both off unless a
//! scenario asks for them (the paper models neither; docs/derivation.md §20).
//!
//! Ground effect: a rotor whose plane is a height z above the floor gives, at the same power,
//! T_IGE / T_OGE = 1 / (1 − (R / 4z)²) (Cheeseman & Bennett, ARC R&M 3021, 1955), R the rotor
//! radius. The ratio is singular at z = R/4, so it is taken at z ≥ `min_height`·R (default
//! R/2: at most 4/3). Each rotor has its own ratio, at its own hub's height and with its own
//! radius (the vehicle's rotors, [`crate::airframe::Rotor`]): it scales that rotor's thrust,
//! so a tilt near the floor gives a moment, and not its reaction torque.
//!
//! Drag, after RotorPy (spencerfolk/rotorpy, rotorpy/vehicles/multirotor.py,
//! `compute_body_wrench`; its form, not its code): with the air velocity v_a = Rᵀ(v − v_wind) in
//! the body frame, parasitic drag D = −|v_a| diag(c_Dxy, c_Dxy, c_Dz) v_a at the centre of mass,
//! and at each rotor hub r_i the H-force H_i = −w_i diag(k_xy, k_xy, k_z)(v_a + ω × r_i), w_i the
//! rotor's normalised speed, with its moment r_i × H_i.

use nalgebra::Vector3;

use crate::airframe::Rotor;
use crate::error::Error;
use crate::math::sqrt;

/// Air density (kg/m³): the ISA sea-level value, for the payload's drag ½ρC_dA|v|v.
pub const AIR_DENSITY: f64 = 1.225;

crate::param_set! {
    /// Ground effect: the clip. The rotors' radii and heights are the vehicle's
    /// ([`crate::airframe::Rotor`]).
    #[derive(Debug, Clone, Copy, PartialEq)]
    pub struct GroundEffectConfig (names "", errors "ground_effect.") {
        /// The ratio is taken at no less than this many rotor radii above the floor (> 1/4, where it is singular; 1/2 caps it at 4/3).
        min_height: f64 = 0.5, Open { min: 0.25, max: 1e3 }, "1";
    }
}

/// What an error names when a rotor of a vehicle flown with ground effect has no radius.
const RADIUS_NEEDED: [&str; 4] = [
    "rotors[0].radius (ground effect needs each rotor's radius: the vehicle's rotor_radius)",
    "rotors[1].radius (ground effect needs each rotor's radius: the vehicle's rotor_radius)",
    "rotors[2].radius (ground effect needs each rotor's radius: the vehicle's rotor_radius)",
    "rotors[3].radius (ground effect needs each rotor's radius: the vehicle's rotor_radius)",
];

impl GroundEffectConfig {
    /// T_IGE / T_OGE for a rotor of radius `radius` (> 0) whose plane is `height` m above the
    /// floor: 1/(1 − (R/4z)²) with z = max(height, min_height·R). A validated configuration
    /// gives a finite ratio in [1, 1/(1 − (1/(4·min_height))²)].
    pub fn ratio(&self, height: f64, radius: f64) -> f64 {
        let floor = self.min_height * radius;
        let z = if height > floor { height } else { floor };
        // As the formula: q ≤ 1/(4·min_height) < 1 whatever z and R, where 16z²/(16z² − R²)
        // would overflow (z > 1e153) or underflow to 0/0 (R < 1e-162).
        let q = radius / (4.0 * z);
        1.0 / (1.0 - q * q)
    }

    /// Each rotor's ratio, its hub `base + row3 · (x, y, z)` above the floor: `base` the centre
    /// of mass's height above it, `row3` the third row of the attitude R (the world height of a
    /// body vector).
    pub fn ratios(&self, rotors: &[Rotor; 4], base: f64, row3: [f64; 3]) -> [f64; 4] {
        let [a, b, c] = row3;
        // Written out: `rotors.map` copies the four rotors first, and `each_ref().map` is not
        // inlined (a closure call per rotor, 30 % more instructions for the whole field).
        let k = |r: &Rotor| self.ratio(base + a * r.x + b * r.y + c * r.z, r.radius);
        let [r0, r1, r2, r3] = rotors;
        [k(r0), k(r1), k(r2), k(r3)]
    }

    /// Whether every rotor has a radius (> 0): an error naming the first that has none.
    pub fn check_rotors(rotors: &[Rotor; 4]) -> Result<(), Error> {
        for (r, field) in rotors.iter().zip(RADIUS_NEEDED) {
            if r.radius.is_nan() || r.radius <= 0.0 {
                return Err(Error::NotPositive {
                    field,
                    value: r.radius,
                });
            }
        }
        Ok(())
    }
}

crate::param_set! {
    /// Quadratic parasitic drag and the rotors' H-force, body frame. Defaults: RotorPy's
    /// Hummingbird (rotorpy/vehicles/hummingbird_params.py; its k_d, k_z per rad/s times its
    /// 1500 rad/s full speed, for normalised rotor speeds): no drag identification of the
    /// QBall2 is published.
    #[derive(Debug, Clone, Copy, PartialEq)]
    pub struct DragConfig (names "", errors "drag.") {
        /// Parasitic drag coefficient along body x and y, c_Dxy.
        parasitic_xy: f64 = 0.5e-2, NonNegative, "N s²/m²";
        /// Parasitic drag coefficient along body z, c_Dz.
        parasitic_z: f64 = 1e-2, NonNegative, "N s²/m²";
        /// Rotor H-force coefficient in the rotor plane, per rotor at full speed, k_xy.
        rotor_xy: f64 = 0.1785, NonNegative, "N s/m";
        /// Rotor induced-inflow coefficient along body z, per rotor at full speed, k_z.
        rotor_z: f64 = 0.348, NonNegative, "N s/m";
    }
}

impl DragConfig {
    /// Force and moment (body frame, N and N m) for the air velocity `va` (the vehicle's
    /// velocity less the wind's, in the body frame), body rates `w`, rotor speeds `speeds`
    /// (normalised) with rotor i at `arms[i]` (body frame, m).
    pub fn wrench(
        &self,
        va: Vector3<f64>,
        w: Vector3<f64>,
        speeds: &[f64; 4],
        arms: &[Vector3<f64>; 4],
    ) -> (Vector3<f64>, Vector3<f64>) {
        let speed = sqrt(va.dot(&va));
        let mut f = Vector3::new(
            -speed * self.parasitic_xy * va.x,
            -speed * self.parasitic_xy * va.y,
            -speed * self.parasitic_z * va.z,
        );
        let mut m = Vector3::zeros();
        for (r, s) in arms.iter().zip(speeds) {
            let local = va + w.cross(r);
            let h = Vector3::new(
                -s * self.rotor_xy * local.x,
                -s * self.rotor_xy * local.y,
                -s * self.rotor_z * local.z,
            );
            f += h;
            m += r.cross(&h);
        }
        (f, m)
    }
}

/// The rotor hubs in the body frame (m): each rotor's (x, y, z).
pub fn rotor_arms(rotors: &[Rotor; 4]) -> [Vector3<f64>; 4] {
    rotors.map(|r| Vector3::new(r.x, r.y, r.z))
}

/// What of the air a plant models: both off by default.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Aero {
    /// Ground effect, if modelled.
    pub ground_effect: Option<GroundEffectConfig>,
    /// Drag, if modelled.
    pub drag: Option<DragConfig>,
}

impl Aero {
    /// Whether anything is modelled.
    pub fn any(&self) -> bool {
        self.ground_effect.is_some() || self.drag.is_some()
    }

    /// Check what is modelled.
    pub fn validate(&self) -> Result<(), crate::error::Error> {
        if let Some(g) = &self.ground_effect {
            g.validate()?;
        }
        if let Some(d) = &self.drag {
            d.validate()?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ground_effect_is_cheeseman_bennett_above_the_clip() {
        let g = GroundEffectConfig::default();
        let r: f64 = 0.127;
        // Three heights, against the formula written out: 1/(1 − (R/4z)²).
        for (z, want) in [
            (0.15, 1.0 / (1.0 - (0.127f64 / 0.6).powi(2))),
            (0.3, 1.0 / (1.0 - (0.127f64 / 1.2).powi(2))),
            (1.0, 1.0 / (1.0 - (0.127f64 / 4.0).powi(2))),
        ] {
            assert!((g.ratio(z, r) - want).abs() < 1e-15, "{z}");
        }
        // 0.15 m above the floor (the QBall2 at rest): 4.7 % more thrust.
        assert!((g.ratio(0.15, r) - 1.046_90).abs() < 1e-5);
        // Below R/2 the ratio is held at its value there, 1/(1 − 1/4) = 4/3.
        for z in [r / 2.0, r / 4.0, 0.0, -1.0] {
            assert!((g.ratio(z, r) - 4.0 / 3.0).abs() < 1e-15, "{z}");
        }
        // Far up it vanishes: within 1e-6 of 1 beyond z = R/(4·1e-3) ≈ 32 m.
        assert!((g.ratio(40.0, r) - 1.0).abs() < 1e-6);
        // Finite at the ends of what validation lets through: heights near f64::MAX and
        // radii near the smallest normal number.
        assert_eq!(g.ratio(1e300, r), 1.0);
        assert_eq!(g.ratio(f64::MAX, 1e3), 1.0);
        assert!((g.ratio(0.0, 1e-300) - 4.0 / 3.0).abs() < 1e-15);
        assert!((g.ratio(0.0, f64::MIN_POSITIVE) - 4.0 / 3.0).abs() < 1e-15);
    }

    #[test]
    fn each_rotor_is_taken_at_its_own_hub_with_its_own_radius() {
        let g = GroundEffectConfig::default();
        let v = crate::Vehicle::qball2()
            .with_rotor_plane(0.05, 0.127)
            .unwrap();
        // Level: every hub 0.05 m above the centre of mass.
        let level = g.ratios(v.rotors(), 0.15, [0.0, 0.0, 1.0]);
        assert_eq!(level, [g.ratio(0.2, 0.127); 4]);
        // Rolled by φ (R's third row (0, sin φ, cos φ) for a pure roll): the left rotor (3, at
        // y = +d) is d sin φ higher, the right one (4) lower, 1 and 2 on the axis keep z cos φ.
        let f: f64 = 0.1;
        let (s, c) = (f.sin(), f.cos());
        let k = g.ratios(v.rotors(), 0.15, [0.0, s, c]);
        let at = |h: f64| g.ratio(0.15 + h, 0.127);
        assert_eq!(
            k,
            [
                at(0.05 * c),
                at(0.05 * c),
                at(0.2 * s + 0.05 * c),
                at(-0.2 * s + 0.05 * c)
            ]
        );
        assert!(k[3] > k[0] && k[0] > k[2]);
        // A larger rotor at the same height feels the floor more.
        let mut rotors = *v.rotors();
        rotors[0].radius = 0.2;
        assert!(g.ratios(&rotors, 0.15, [0.0, 0.0, 1.0])[0] > level[0]);
    }

    #[test]
    fn ground_effect_needs_every_rotor_radius() {
        let v = crate::Vehicle::qball2();
        assert_eq!(GroundEffectConfig::check_rotors(v.rotors()), Ok(()));
        let mut rotors = *v.rotors();
        rotors[2].radius = 0.0;
        assert_eq!(
            GroundEffectConfig::check_rotors(&rotors),
            Err(Error::NotPositive {
                field: RADIUS_NEEDED[2],
                value: 0.0
            })
        );
    }

    #[test]
    fn bad_ground_effect_and_drag_are_refused_naming_the_field() {
        let g = GroundEffectConfig { min_height: 0.25 };
        assert!(matches!(
            g.validate(),
            Err(crate::error::Error::OutOfRange {
                field: "ground_effect.min_height",
                ..
            })
        ));
        let d = DragConfig {
            rotor_z: -1.0,
            ..DragConfig::default()
        };
        assert!(matches!(
            d.validate(),
            Err(crate::error::Error::Negative {
                field: "drag.rotor_z",
                ..
            })
        ));
    }

    #[test]
    fn drag_opposes_the_air_velocity() {
        // No rotation: the force is −|v| C v − (Σ w_i) K v, against v on every axis.
        let d = DragConfig::default();
        let arms = rotor_arms(crate::Vehicle::qball2().rotors());
        let va = Vector3::new(2.0, -1.0, 0.5);
        let (f, m) = d.wrench(va, Vector3::zeros(), &[0.6; 4], &arms);
        assert!(f.dot(&va) < 0.0);
        let s = va.norm();
        let want = Vector3::new(
            -s * 0.5e-2 * 2.0 - 2.4 * 0.1785 * 2.0,
            s * 0.5e-2 + 2.4 * 0.1785,
            -s * 1e-2 * 0.5 - 2.4 * 0.348 * 0.5,
        );
        assert!((f - want).norm() < 1e-14);
        // Equal rotor speeds in a symmetric layout: the hubs' moments cancel.
        assert!(m.norm() < 1e-15);
        // Rolling at p: the hubs at ±y move along ±z, their H-forces resist it: the moment
        // opposes the roll.
        let (_, m) = d.wrench(
            Vector3::zeros(),
            Vector3::new(1.0, 0.0, 0.0),
            &[0.6; 4],
            &arms,
        );
        assert!(m.x < 0.0 && m.y.abs() < 1e-15);
    }
}
