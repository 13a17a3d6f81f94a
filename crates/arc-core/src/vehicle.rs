//! The vehicle: mass, inertia, gravity and its four rotors, validated where they enter.
//!
//! Rotor speeds are normalised (w = PWM ∈ [0, 1]), which is why cT is in N and cQ in N m:
//! a rotor at full command gives cT newtons (paper, Section IV; docs/derivation.md §2). The
//! rotors may sit anywhere ([`crate::airframe`]); the design model's Θ comes from their
//! allocation (docs/derivation.md §21).

use nalgebra::Matrix3;

use crate::airframe::{rotor_plane, Allocation, Layout, Rotor};
use crate::error::{finite, positive, Error};

/// Four equal rotors in a named layout, as they were given (for files and reprs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Uniform {
    /// The layout.
    pub layout: Layout,
    /// Thrust of each rotor at full command (N).
    pub ct: f64,
    /// Reaction torque of each rotor at full command (N m).
    pub cq: f64,
    /// Distance from the centre of mass to each rotor (m).
    pub arm: f64,
}

/// Physical parameters of a quadrotor.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Vehicle {
    mass: f64,
    inertia: Matrix3<f64>,
    g: f64,
    allocation: Allocation,
    uniform: Option<Uniform>,
}

/// The fields an unusable Θ is reported under: named by what the caller gave.
const THETA_FIELD: &str =
    "Θ = [ct/mass, ct·arm/Ixx, ct·arm/Iyy, cq/Izz] (from mass, inertia, ct, cq, arm)";
const THETA_FIELD_X: &str =
    "Θ = [ct/mass, ct·arm/(√2·Ixx), ct·arm/(√2·Iyy), cq/Izz] (from mass, inertia, ct, cq, arm)";
const THETA_FIELD_ROTORS: &str =
    "Θ = [k1/mass, k2/Ixx, k3/Iyy, k4/Izz], k the rotors' largest thrust and torques (from mass, inertia and the rotors)";
/// The fields an unusable hover command is reported under.
const HOVER_FIELD: &str = "the hover command mass·g/(4·ct) (from mass, g, ct)";
const HOVER_FIELD_ROTORS: &str =
    "the hover command mass·g/(u1_max·k1) (from mass, g and the rotors)";

impl Vehicle {
    /// The QBall2 of the paper's Section IV: m = 1.73 kg, Ixx = Iyy = 0.3 kg m², Izz = 0.4 kg m²,
    /// cT = 12 N, cQ = 0.4 N m, d = 0.2 m, g = 9.81 m/s², plus layout; rotor radius 0.127 m
    /// (10-inch propellers, the cable issue's figure: docs/derivation.md §20), the rotor plane
    /// taken through the centre of mass (not measured).
    pub fn qball2() -> Self {
        let uniform = Uniform {
            layout: Layout::Plus,
            ct: 12.0,
            cq: 0.4,
            arm: 0.2,
        };
        let mut allocation = Allocation::plus(uniform.ct, uniform.cq, uniform.arm);
        allocation.set_rotor_plane(0.0, 0.127);
        Self {
            mass: 1.73,
            inertia: Matrix3::from_diagonal(&nalgebra::Vector3::new(0.3, 0.3, 0.4)),
            g: 9.81,
            allocation,
            uniform: Some(uniform),
        }
    }

    /// The Crazyflie 2.x as RotorPy has it (spencerfolk/rotorpy, rotorpy/vehicles/
    /// crazyflie_params.py, identical in rotorpy 3.0.0): m = 0.03 kg, I = diag(1.43e-5, 1.43e-5,
    /// 2.89e-5) kg m², arm 0.043 m, k_eta = 2.3e-8 N/(rad/s)², k_m = 7.8e-10 N m/(rad/s)²,
    /// ω_max = 2500 rad/s, so at full command cT = k_eta ω_max² = 0.14375 N and cQ = k_m ω_max² =
    /// 4.875e-3 N m. Rotors in RotorPy's order and at its positions arm·(±0.70710678118, …): 1
    /// front left and 3 back right clockwise, 2 front right and 4 back left counter-clockwise
    /// (its rotor_directions [1, −1, 1, −1], +1 clockwise seen from above). RotorPy's file cites
    /// Förster's system identification (ETH 2015), whose own numbers (the Bitcraze firmware's:
    /// inertia 16.6e-6/16.6e-6/29.3e-6, arm 0.046 m, mass 0.029 kg) differ: these are RotorPy's.
    /// RotorPy gives no rotor radius: 0.0225 m is RotorS's (ethz-asl/rotors_simulator,
    /// rotors_description/urdf/crazyflie2.xacro, `radius_rotor`), the 45 mm propellers'.
    pub fn crazyflie() -> Result<Self, Error> {
        Self::rotorpy_x(
            0.03,
            [1.43e-5, 1.43e-5, 2.89e-5],
            0.043,
            2.3e-8,
            7.8e-10,
            2500.0,
            0.0225,
        )
    }

    /// The AscTec Hummingbird as RotorPy has it (rotorpy/vehicles/hummingbird_params.py,
    /// identical in rotorpy 3.0.0; its file cites the UNM thesis of its ece_etds 1189 and IEEE
    /// 7991501): m = 0.5 kg, I = diag(3.65e-3, 3.68e-3, 7.03e-3) kg m², arm 0.17 m, k_eta =
    /// 5.57e-6, k_m = 1.36e-7, ω_max = 1500 rad/s (cT = 12.5325 N, cQ = 0.306 N m), X layout in
    /// RotorPy's order as for [`Vehicle::crazyflie`]. RotorPy's ω_max gives a thrust-to-weight
    /// of 10.2 (RotorS's model of the same vehicle: 3.6), so it hovers at w² ≈ 0.098. Rotor
    /// radius 0.10 m (its `rotor_radius`).
    pub fn hummingbird() -> Result<Self, Error> {
        Self::rotorpy_x(
            0.5,
            [3.65e-3, 3.68e-3, 7.03e-3],
            0.17,
            5.57e-6,
            1.36e-7,
            1500.0,
            0.10,
        )
    }

    /// RotorPy's X: rotor_pos r1..r4 = d·(c, c, 0), d·(c, −c, 0), d·(−c, −c, 0), d·(−c, c, 0),
    /// c = 0.70710678118 (its literal), directions [1, −1, 1, −1], g = 9.81.
    #[allow(clippy::too_many_arguments)]
    fn rotorpy_x(
        mass: f64,
        inertia: [f64; 3],
        arm: f64,
        k_eta: f64,
        k_m: f64,
        omega_max: f64,
        radius: f64,
    ) -> Result<Self, Error> {
        // RotorPy's literal, not FRAC_1_SQRT_2: the source's numbers, to the bit.
        #[allow(clippy::approx_constant)]
        const C: f64 = 0.70710678118;
        let (ct, cq) = (k_eta * omega_max * omega_max, k_m * omega_max * omega_max);
        let r = |x: f64, y: f64, ccw: bool| Rotor {
            x: arm * x,
            y: arm * y,
            z: 0.0,
            ccw,
            ct,
            cq,
            radius,
        };
        let rotors = [
            r(C, C, false),
            r(C, -C, true),
            r(-C, -C, false),
            r(-C, C, true),
        ];
        let [ixx, iyy, izz] = inertia;
        let i = Matrix3::from_diagonal(&nalgebra::Vector3::new(ixx, iyy, izz));
        Self::from_rotors(mass, i, rotors, 9.81)
    }

    /// A plus-layout vehicle from its parameters: mass (kg), inertia about the centre of mass in
    /// the body frame (kg m², symmetric positive definite), thrust and torque constants at full
    /// command (N, N m), arm length (m), gravity (m/s²). Every value must be finite and positive.
    pub fn new(
        mass: f64,
        inertia: Matrix3<f64>,
        ct: f64,
        cq: f64,
        arm: f64,
        g: f64,
    ) -> Result<Self, Error> {
        Self::with_layout(Layout::Plus, mass, inertia, ct, cq, arm, g)
    }

    /// Four equal rotors in `layout`, the other parameters as for [`Vehicle::new`].
    pub fn with_layout(
        layout: Layout,
        mass: f64,
        inertia: Matrix3<f64>,
        ct: f64,
        cq: f64,
        arm: f64,
        g: f64,
    ) -> Result<Self, Error> {
        let uniform = Uniform {
            layout,
            ct: positive("ct", ct)?,
            cq: positive("cq", cq)?,
            arm: positive("arm", arm)?,
        };
        let rotors = layout.rotors(ct, cq, arm);
        Self::build(mass, inertia, rotors, g, Some(uniform))
    }

    /// A vehicle with four rotors anywhere ([`Rotor`]: position, turn, constants, radius).
    pub fn from_rotors(
        mass: f64,
        inertia: Matrix3<f64>,
        rotors: [Rotor; 4],
        g: f64,
    ) -> Result<Self, Error> {
        Self::build(mass, inertia, rotors, g, None)
    }

    fn build(
        mass: f64,
        inertia: Matrix3<f64>,
        rotors: [Rotor; 4],
        g: f64,
        uniform: Option<Uniform>,
    ) -> Result<Self, Error> {
        let v = Self {
            mass: positive("mass", mass)?,
            inertia: spd("inertia", inertia)?,
            g: positive("g", g)?,
            allocation: Allocation::new(rotors)?,
            uniform,
        };
        // Finite parameters can still give an overflowing Θ (e.g. cT·d near f64::MAX) or a hover
        // thrust that does not exist: the laws divide by both.
        // Named by what the caller gave, not by the derived quantity alone.
        let (theta, hover) = match uniform.map(|u| u.layout) {
            Some(Layout::Plus) => (THETA_FIELD, HOVER_FIELD),
            Some(Layout::X) => (THETA_FIELD_X, HOVER_FIELD),
            None => (THETA_FIELD_ROTORS, HOVER_FIELD_ROTORS),
        };
        for t in v.theta() {
            positive(theta, t)?;
        }
        positive(hover, v.hover_collective())?;
        Ok(v)
    }

    /// This vehicle with every rotor's plane `z` m above the centre of mass along body z and
    /// every rotor's radius `radius` m (0: not known): |z| < 1000, radius in [0, 1000]. Neither
    /// changes the allocation or Θ; ground effect and the rotors' drag use them.
    pub fn with_rotor_plane(mut self, z: f64, radius: f64) -> Result<Self, Error> {
        rotor_plane("rotor_height", z, "rotor_radius", radius)?;
        self.allocation.set_rotor_plane(z, radius);
        Ok(self)
    }

    /// Mass (kg).
    pub fn mass(&self) -> f64 {
        self.mass
    }
    /// Inertia about the centre of mass, body frame (kg m²).
    pub fn inertia(&self) -> Matrix3<f64> {
        self.inertia
    }
    /// The rotors' allocation (their geometry included).
    pub fn allocation(&self) -> &Allocation {
        &self.allocation
    }
    /// The rotors.
    pub fn rotors(&self) -> &[Rotor; 4] {
        self.allocation.rotors()
    }
    /// The layout and constants, if the rotors were given as four equal ones in a layout.
    pub fn uniform(&self) -> Option<Uniform> {
        self.uniform
    }
    /// Thrust of one rotor at full command (N); the mean of the four if they differ.
    pub fn ct(&self) -> f64 {
        match self.uniform {
            Some(u) => u.ct,
            None => self.rotors().iter().fold(0.0, |s, r| s + r.ct) / 4.0,
        }
    }
    /// Reaction torque of one rotor at full command (N m); the mean if they differ.
    pub fn cq(&self) -> f64 {
        match self.uniform {
            Some(u) => u.cq,
            None => self.rotors().iter().fold(0.0, |s, r| s + r.cq) / 4.0,
        }
    }
    /// Distance from the centre of mass to each rotor (m); the mean if they differ.
    pub fn arm(&self) -> f64 {
        match self.uniform {
            Some(u) => u.arm,
            None => {
                self.rotors()
                    .iter()
                    .fold(0.0, |s, r| s + crate::math::sqrt(r.x * r.x + r.y * r.y))
                    / 4.0
            }
        }
    }
    /// Gravitational acceleration (m/s²).
    pub fn g(&self) -> f64 {
        self.g
    }

    /// The collective share at which the vehicle hovers, u1 / u1_max = m g / (u1_max k1) (PX4's
    /// hover thrust): m g / (4 cT), every rotor's w², for four equal rotors. With unequal rotors
    /// each rotor's own w² is [`Vehicle::hover_commands_w2`].
    pub fn hover_collective(&self) -> f64 {
        let k1 = self.allocation.scale()[0];
        self.mass * self.g / (self.allocation.collective_max() * k1)
    }

    /// Each rotor's squared command at hover with no torque: N⁻¹ (m g / k1, 0, 0, 0).
    pub fn hover_commands_w2(&self) -> [f64; 4] {
        let u1 = self.mass * self.g / self.allocation.scale()[0];
        self.allocation.inverse(&[u1, 0.0, 0.0, 0.0])
    }

    /// The design model's parameters (eq. 13 generalised, docs/derivation.md §21):
    /// Θ = [k1/m, k2/Ixx, k3/Iyy, k4/Izz], k the allocation's scale; for the plus layout
    /// [cT/m, cT d/Ixx, cT d/Iyy, cQ/Izz].
    pub fn theta(&self) -> [f64; 4] {
        let [k1, k2, k3, k4] = self.allocation.scale();
        [
            k1 / self.mass,
            k2 / self.inertia.m11,
            k3 / self.inertia.m22,
            k4 / self.inertia.m33,
        ]
    }

    /// The paper's parameter box: numerator and denominator of each θ_i each off by ±20 %,
    /// θ_min = 0.8/1.2 Θ and θ_max = 1.2/0.8 Θ. Returns (θ_min, θ_max).
    pub fn theta_bounds(&self) -> ([f64; 4], [f64; 4]) {
        paper_box(&self.theta())
    }
}

/// A preset's constructor.
pub type Preset = fn() -> Result<Vehicle, Error>;

/// The presets by name: the vehicles whose parameters are published, each with its source.
pub const PRESETS: [(&str, Preset); 3] = [
    ("qball2", || Ok(Vehicle::qball2())),
    ("crazyflie", Vehicle::crazyflie),
    ("hummingbird", Vehicle::hummingbird),
];

/// The preset called `name`, if there is one ([`PRESETS`]).
pub fn preset(name: &str) -> Option<Result<Vehicle, Error>> {
    PRESETS.iter().find(|(n, _)| *n == name).map(|(_, f)| f())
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
        assert!((v.hover_collective() - 0.353_568_75).abs() < 1e-12);
    }

    #[test]
    fn presets_have_their_sources_numbers_and_hover_without_torque() {
        let cf = Vehicle::crazyflie().unwrap();
        assert_eq!(
            (cf.mass(), cf.inertia().m11, cf.inertia().m33),
            (0.03, 1.43e-5, 2.89e-5)
        );
        assert!((cf.ct() - 0.14375).abs() < 1e-15 && (cf.cq() - 4.875e-3).abs() < 1e-17);
        #[allow(clippy::approx_constant)]
        let c = 0.70710678118; // RotorPy's literal
        assert!((cf.rotors()[0].x - 0.043 * c).abs() < 1e-18);
        let hb = Vehicle::hummingbird().unwrap();
        assert_eq!((hb.mass(), hb.inertia().m22), (0.5, 3.68e-3));
        assert!((hb.ct() - 12.5325).abs() < 1e-12 && (hb.cq() - 0.306).abs() < 1e-15);
        for (name, make) in PRESETS {
            let v = make().unwrap();
            let a = v.allocation();
            let w2 = v.hover_commands_w2();
            let u = a.forward(&w2);
            // Zero torque, the weight carried.
            assert!(
                u[1].abs() < 1e-15 && u[2].abs() < 1e-15 && u[3].abs() < 1e-15,
                "{name}"
            );
            assert!(
                (a.scale()[0] * u[0] - v.mass() * v.g()).abs() < 1e-12 * v.mass(),
                "{name}"
            );
            // N N⁻¹ = I to 1e-12 relative.
            let (n, inv) = (a.matrix(), a.inverse_matrix());
            for (i, row) in n.iter().enumerate() {
                for j in 0..4 {
                    let p: f64 = row.iter().zip(inv).map(|(a, r)| a * r[j]).sum();
                    let want = if i == j { 1.0 } else { 0.0 };
                    assert!((p - want).abs() < 1e-12, "{name} {i} {j}");
                }
            }
        }
        assert!(preset("nope").is_none());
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
                field: crate::airframe::MOMENT_FIELD,
                ..
            })
        ));
        // A tiny mass with finite constants: Θ overflows.
        assert!(matches!(
            Vehicle::new(1e-310, i, 12.0, 0.4, 0.2, 9.81),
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
