//! The airframe: four rotors from data and the allocation they give, in w² units.
//!
//! Each rotor has a hub position (x forward, y left, z up, in the body frame of the centre of
//! mass), a turn, its thrust and reaction torque at full command (cT, cQ; docs/derivation.md §2)
//! and its radius. The allocation needs x, y, the turn and the constants; the hub's height z and
//! the radius are the plant's, for ground effect and the rotors' drag (docs/derivation.md §20).
//! The rotors' wrench is A w², A's rows thrust, τx, τy, τz and column i
//! (cT_i, y_i cT_i, −x_i cT_i, ∓cQ_i) (− for a counter-clockwise rotor: its reaction turns the
//! body clockwise). The virtual inputs are u = N w² with N = diag(k)⁻¹ A, k_j the largest |A_ji|
//! of row j: the design model folds k into Θ (θ_j = k_j / inertia or mass; docs/derivation.md
//! §21), so u stays in w² units and N⁻¹ maps it back to the rotors. For the paper's plus layout
//! N is eq. (12)'s M0 (its τx row corrected) and k = (cT, d cT, d cT, cQ).

use crate::error::{finite, non_negative, positive, Error};
use crate::math::{abs, atan2, max, min};

/// Four rotor commands w_i (normalised rotor speed = PWM, dimensionless).
pub type Commands = [f64; 4];

/// One rotor: where it sits, which way it turns, what it gives at full command. The default
/// (all zero) is only a placeholder to fill: `Allocation::new` refuses it.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Rotor {
    /// Hub position along body x (forward), m.
    pub x: f64,
    /// Hub position along body y (left), m.
    pub y: f64,
    /// Hub height along body z (up) above the centre of mass, m: the rotor plane's.
    pub z: f64,
    /// True if the rotor turns counter-clockwise seen from above.
    pub ccw: bool,
    /// Thrust at full command (N).
    pub ct: f64,
    /// Reaction torque at full command (N m).
    pub cq: f64,
    /// Rotor (propeller) radius, m; 0 when not known. Only ground effect needs it, and a plant
    /// that models ground effect refuses a vehicle with a rotor of radius 0.
    pub radius: f64,
}

/// A symmetric layout of four equal rotors at one distance from the centre.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Layout {
    /// The paper's plus (eq. 12): rotor 1 at the back, 2 at the front, 3 on the left, 4 on the
    /// right; 1 and 2 turn clockwise seen from above, 3 and 4 counter-clockwise.
    Plus,
    /// The X of PX4's and ArduPilot's quad X, in their motor order: 1 front right and 2 back
    /// left counter-clockwise, 3 front left and 4 back right clockwise.
    X,
}

impl Layout {
    /// Its four rotors with thrust `ct`, torque `cq` at distance `arm` from the centre, in the
    /// plane of the centre of mass, radius not given.
    pub fn rotors(self, ct: f64, cq: f64, arm: f64) -> [Rotor; 4] {
        let r = |x: f64, y: f64, ccw: bool| Rotor {
            x,
            y,
            ccw,
            ct,
            cq,
            ..Rotor::default()
        };
        match self {
            Layout::Plus => [
                r(-arm, 0.0, false),
                r(arm, 0.0, false),
                r(0.0, arm, true),
                r(0.0, -arm, true),
            ],
            Layout::X => {
                let a = arm * core::f64::consts::FRAC_1_SQRT_2;
                [
                    r(a, -a, true),
                    r(-a, a, true),
                    r(a, a, false),
                    r(-a, -a, false),
                ]
            }
        }
    }

    /// Its name as the scenario files and Python spell it.
    pub fn name(self) -> &'static str {
        match self {
            Layout::Plus => "plus",
            Layout::X => "x",
        }
    }
}

/// Where a rotor sits and which way it turns, as an autopilot's frame tables say it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RotorPlace {
    /// Bearing of the rotor from the centre, in degrees clockwise from the nose seen from
    /// above (0 front, 90 right, 180 back, 270 left), in [0, 360).
    pub bearing: u16,
    /// True if the rotor turns counter-clockwise seen from above.
    pub ccw: bool,
}

impl Rotor {
    /// Its place, the bearing rounded to the whole degree.
    pub fn place(&self) -> RotorPlace {
        // y is to the left, so atan2(−y, x) is the bearing clockwise from the nose.
        let deg = libm::round(atan2(-self.y, self.x).to_degrees());
        let deg = if deg < 0.0 { deg + 360.0 } else { deg };
        RotorPlace {
            bearing: (deg as u16) % 360,
            ccw: self.ccw,
        }
    }

    /// Its column of A: thrust, τx, τy, τz at full command.
    fn wrench(&self) -> [f64; 4] {
        let yaw = if self.ccw { -self.cq } else { self.cq };
        [self.ct, self.y * self.ct, -self.x * self.ct, yaw]
    }
}

/// Each rotor's fields as errors name them: x, y, z, ct, cq, radius.
const ROTOR_FIELDS: [[&str; 6]; 4] = [
    [
        "rotors[0].x",
        "rotors[0].y",
        "rotors[0].z",
        "rotors[0].ct",
        "rotors[0].cq",
        "rotors[0].radius",
    ],
    [
        "rotors[1].x",
        "rotors[1].y",
        "rotors[1].z",
        "rotors[1].ct",
        "rotors[1].cq",
        "rotors[1].radius",
    ],
    [
        "rotors[2].x",
        "rotors[2].y",
        "rotors[2].z",
        "rotors[2].ct",
        "rotors[2].cq",
        "rotors[2].radius",
    ],
    [
        "rotors[3].x",
        "rotors[3].y",
        "rotors[3].z",
        "rotors[3].ct",
        "rotors[3].cq",
        "rotors[3].radius",
    ],
];

/// The largest |z| and radius accepted (m): beyond them a number is a unit mistake.
pub const ROTOR_SIZE_MAX: f64 = 1e3;

/// The rotor plane's height `z` (|z| < [`ROTOR_SIZE_MAX`]) and a radius (0 for not known, or
/// in (0, [`ROTOR_SIZE_MAX`]]), named `nz` and `nr`.
pub(crate) fn rotor_plane(
    nz: &'static str,
    z: f64,
    nr: &'static str,
    radius: f64,
) -> Result<(), Error> {
    finite(nz, z)?;
    if abs(z) >= ROTOR_SIZE_MAX {
        return Err(Error::OutOfRange {
            field: nz,
            value: z,
            min: -ROTOR_SIZE_MAX,
            max: ROTOR_SIZE_MAX,
        });
    }
    if non_negative(nr, radius)? > ROTOR_SIZE_MAX {
        return Err(Error::OutOfRange {
            field: nr,
            value: radius,
            min: 0.0,
            max: ROTOR_SIZE_MAX,
        });
    }
    Ok(())
}

/// The largest ‖N‖∞‖N⁻¹‖∞ accepted (the plus layout's and the X's are 4).
const MAX_CONDITION: f64 = 1e6;

/// ‖m‖∞: the largest row sum of absolute values.
fn norm_inf(m: &[[f64; 4]; 4]) -> f64 {
    m.iter()
        .map(|r| r.iter().fold(0.0, |s, v| s + abs(*v)))
        .fold(0.0, max)
}

/// The inverse of a 4×4 matrix by its adjugate (Laplace expansion by the 2×2 minors of rows
/// 1–2 and 3–4) and the determinant; a singular matrix gives non-finite entries, which the
/// caller's condition check refuses. No indexing, no panic path (nalgebra's general inverse
/// has one). Integer matrices with a power-of-two determinant, as the plus layout's M0, invert
/// exactly.
fn invert4(m: &[[f64; 4]; 4]) -> ([[f64; 4]; 4], f64) {
    let [[a00, a01, a02, a03], [a10, a11, a12, a13], [a20, a21, a22, a23], [a30, a31, a32, a33]] =
        *m;
    let s0 = a00 * a11 - a10 * a01;
    let s1 = a00 * a12 - a10 * a02;
    let s2 = a00 * a13 - a10 * a03;
    let s3 = a01 * a12 - a11 * a02;
    let s4 = a01 * a13 - a11 * a03;
    let s5 = a02 * a13 - a12 * a03;
    let c5 = a22 * a33 - a32 * a23;
    let c4 = a21 * a33 - a31 * a23;
    let c3 = a21 * a32 - a31 * a22;
    let c2 = a20 * a33 - a30 * a23;
    let c1 = a20 * a32 - a30 * a22;
    let c0 = a20 * a31 - a30 * a21;
    let det = s0 * c5 - s1 * c4 + s2 * c3 + s3 * c2 - s4 * c1 + s5 * c0;
    let adj = [
        [
            a11 * c5 - a12 * c4 + a13 * c3,
            -a01 * c5 + a02 * c4 - a03 * c3,
            a31 * s5 - a32 * s4 + a33 * s3,
            -a21 * s5 + a22 * s4 - a23 * s3,
        ],
        [
            -a10 * c5 + a12 * c2 - a13 * c1,
            a00 * c5 - a02 * c2 + a03 * c1,
            -a30 * s5 + a32 * s2 - a33 * s1,
            a20 * s5 - a22 * s2 + a23 * s1,
        ],
        [
            a10 * c4 - a11 * c2 + a13 * c0,
            -a00 * c4 + a01 * c2 - a03 * c0,
            a30 * s4 - a31 * s2 + a33 * s0,
            -a20 * s4 + a21 * s2 - a23 * s0,
        ],
        [
            -a10 * c3 + a11 * c1 - a12 * c0,
            a00 * c3 - a01 * c1 + a02 * c0,
            -a30 * s3 + a31 * s1 - a32 * s0,
            a20 * s3 - a21 * s1 + a22 * s0,
        ],
    ];
    (adj.map(|r| r.map(|v| v / det)), det)
}

/// The field an overflowing moment (finite position and thrust, infinite product) is named by.
pub(crate) const MOMENT_FIELD: &str =
    "rotors: a rotor's thrust or torque and its moment x·ct, y·ct";

/// The allocation of four rotors: u = N w², w² = N⁻¹ u, and the scale k that Θ folds in.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Allocation {
    rotors: [Rotor; 4],
    scale: [f64; 4],
    forward: [[f64; 4]; 4],
    inverse: [[f64; 4]; 4],
}

impl Allocation {
    /// The allocation of `rotors` (validated: finite positions, positive thrust and torque
    /// constants, hub heights and radii in range ([`ROTOR_SIZE_MAX`]), N invertible, every
    /// rotor carrying a positive share of the hover thrust).
    pub fn new(rotors: [Rotor; 4]) -> Result<Self, Error> {
        for (r, names) in rotors.iter().zip(&ROTOR_FIELDS) {
            let [nx, ny, nz, nct, ncq, nr] = *names;
            finite(nx, r.x)?;
            finite(ny, r.y)?;
            positive(nct, r.ct)?;
            positive(ncq, r.cq)?;
            rotor_plane(nz, r.z, nr, r.radius)?;
        }
        let cols = rotors.map(|r| r.wrench());
        for v in cols.iter().flatten() {
            finite(MOMENT_FIELD, *v)?;
        }
        let mut scale = [0.0; 4];
        for (j, k) in scale.iter_mut().enumerate() {
            for c in &cols {
                *k = max(*k, abs(c.get(j).copied().unwrap_or(0.0)));
            }
        }
        let mut forward = [[0.0; 4]; 4];
        for (j, row) in forward.iter_mut().enumerate() {
            let k = scale.get(j).copied().unwrap_or(0.0);
            for (n, c) in row.iter_mut().zip(&cols) {
                let v = c.get(j).copied().unwrap_or(0.0);
                *n = if k > 0.0 { v / k } else { 0.0 };
            }
        }
        // Four rotors turning one way give the yaw row ±the thrust row's shape: no yaw torque
        // without thrust whatever their places. Said first, so that it is named as the cause.
        if rotors.iter().all(|r| r.ccw) || rotors.iter().all(|r| !r.ccw) {
            return Err(Error::Geometry {
                field: "rotors",
                cause: "all four rotors turn the same way, so their reaction torques cannot \
                        cancel at hover: a pair must turn each way (rotors turning counter-clockwise)",
                value: rotors.iter().filter(|r| r.ccw).count() as f64,
            });
        }
        // A row of zeros (all rotors on the x axis give no τx) is left zero: singular.
        let (inverse, det) = invert4(&forward);
        // Rows scaled to a largest entry of 1: an allocation that needs rotor speeds a million
        // times a torque's size to make it is refused with the singular ones.
        let cond = norm_inf(&forward) * norm_inf(&inverse);
        if cond.is_nan() || cond > MAX_CONDITION {
            return Err(Error::Geometry {
                field: "rotors",
                cause: "the rotors' positions leave some body torque that no rotor speeds give \
                        alone, or only with speeds 10⁶ times its size (rotors on one line, two at \
                        one place, or nearly so): the allocation matrix is singular or nearly so \
                        (its determinant)",
                value: det,
            });
        }
        let a = Self {
            rotors,
            scale,
            forward,
            inverse,
        };
        // Hover with no torque is w² = N⁻¹ e1 u1: every rotor must carry some of it.
        let c = a.thrust_share();
        let top = c.iter().fold(0.0_f64, |m, v| max(m, *v));
        for v in c {
            if v.is_nan() || v <= 1e-9 * top {
                return Err(Error::Geometry {
                    field: "rotors",
                    cause: "hovering without torque would need a rotor to pull downwards: the \
                            rotors' places or turns cannot balance the torques at hover (the \
                            centre of mass outside the rotors' polygon, or turns that do not pair \
                            off; that rotor's share of the thrust)",
                    value: v,
                });
            }
        }
        Ok(a)
    }

    /// The plus layout's allocation in closed form (M0 and its exact inverse), for constants
    /// known to be positive: what [`Self::new`] gives for [`Layout::Plus`] (tested), without a
    /// failure path.
    pub(crate) fn plus(ct: f64, cq: f64, arm: f64) -> Self {
        Self {
            rotors: Layout::Plus.rotors(ct, cq, arm),
            scale: [ct, arm * ct, arm * ct, cq],
            forward: [
                [1.0, 1.0, 1.0, 1.0],
                [0.0, 0.0, 1.0, -1.0],
                [1.0, -1.0, 0.0, 0.0],
                [1.0, 1.0, -1.0, -1.0],
            ],
            inverse: [
                [0.25, 0.0, 0.5, 0.25],
                [0.25, 0.0, -0.5, 0.25],
                [0.25, 0.5, 0.0, -0.25],
                [0.25, -0.5, 0.0, -0.25],
            ],
        }
    }

    /// The rotors it was built from.
    pub fn rotors(&self) -> &[Rotor; 4] {
        &self.rotors
    }

    /// Every rotor's hub height `z` and radius set (validated by the caller): neither enters
    /// N, so the matrices stay as they are, bit for bit.
    pub(crate) fn set_rotor_plane(&mut self, z: f64, radius: f64) {
        for r in &mut self.rotors {
            r.z = z;
            r.radius = radius;
        }
    }

    /// k: the largest thrust, τx, τy and τz one rotor gives at full command (N, N m).
    pub fn scale(&self) -> [f64; 4] {
        self.scale
    }

    /// N, rows u1..u4, columns rotors.
    pub fn matrix(&self) -> &[[f64; 4]; 4] {
        &self.forward
    }

    /// N⁻¹, rows rotors, columns u1..u4.
    pub fn inverse_matrix(&self) -> &[[f64; 4]; 4] {
        &self.inverse
    }

    /// u = N w².
    #[inline]
    pub fn forward(&self, w2: &[f64; 4]) -> [f64; 4] {
        let [a, b, c, d] = *w2;
        // Left to right: on the plus layout the same operations as M0's closed form. Rows by
        // reference: `self.forward.map` would move a copy of the whole matrix first.
        let row = |n: &[f64; 4]| n[0] * a + n[1] * b + n[2] * c + n[3] * d;
        let [r0, r1, r2, r3] = &self.forward;
        [row(r0), row(r1), row(r2), row(r3)]
    }

    /// w² = N⁻¹ u, unclipped.
    #[inline]
    pub fn inverse(&self, u: &[f64; 4]) -> [f64; 4] {
        let [u1, u2, u3, u4] = *u;
        // Thrust with yaw, then roll with pitch: on the plus layout the closed form
        // (u1 ± u4)/4 ± u3/2 (or u2/2), so the paper's flights keep their rounding.
        let row = |n: &[f64; 4]| (n[0] * u1 + n[3] * u4) + (n[1] * u2 + n[2] * u3);
        let [r0, r1, r2, r3] = &self.inverse;
        [row(r0), row(r1), row(r2), row(r3)]
    }

    /// N⁻¹'s first column: each rotor's w² per unit of u1 with no torque.
    pub fn thrust_share(&self) -> [f64; 4] {
        let [r0, r1, r2, r3] = &self.inverse;
        [r0[0], r1[0], r2[0], r3[0]]
    }

    /// The largest u1 the rotors give (all four at w² = 1).
    pub fn collective_max(&self) -> f64 {
        self.forward
            .first()
            .map(|r| r.iter().fold(0.0, |s, v| s + v))
            .unwrap_or(0.0)
    }

    /// For each input, the largest |u_j| the rotors can give either way (with the rotors that
    /// raise it at w² = 1 and the others at 0); for u1, [`Self::collective_max`].
    pub fn input_max(&self) -> [f64; 4] {
        let mut out = [0.0; 4];
        for (j, (o, row)) in out.iter_mut().zip(&self.forward).enumerate() {
            let up = row.iter().fold(0.0, |s, v| s + max(*v, 0.0));
            let down = row.iter().fold(0.0, |s, v| s + max(-*v, 0.0));
            *o = if j == 0 { up } else { min(up, down) };
        }
        out
    }

    /// The rotors' places, in their order.
    pub fn places(&self) -> [RotorPlace; 4] {
        self.rotors.map(|r| r.place())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// M0 of eq. (12), τx row corrected.
    const M0: [[f64; 4]; 4] = [
        [1.0, 1.0, 1.0, 1.0],
        [0.0, 0.0, 1.0, -1.0],
        [1.0, -1.0, 0.0, 0.0],
        [1.0, 1.0, -1.0, -1.0],
    ];

    #[test]
    fn plus_layout_is_m0_with_its_exact_inverse() {
        let a = Allocation::new(Layout::Plus.rotors(12.0, 0.4, 0.2)).unwrap();
        assert_eq!(*a.matrix(), M0);
        assert_eq!(a.scale(), [12.0, 0.2 * 12.0, 0.2 * 12.0, 0.4]);
        let inv = [
            [0.25, 0.0, 0.5, 0.25],
            [0.25, 0.0, -0.5, 0.25],
            [0.25, 0.5, 0.0, -0.25],
            [0.25, -0.5, 0.0, -0.25],
        ];
        assert_eq!(*a.inverse_matrix(), inv);
        assert_eq!(a, Allocation::plus(12.0, 0.4, 0.2));
        assert_eq!(norm_inf(a.matrix()) * norm_inf(a.inverse_matrix()), 4.0);
        assert_eq!(invert4(&M0).1, -8.0);
        assert_eq!(a.collective_max(), 4.0);
        assert_eq!(a.input_max(), [4.0, 1.0, 1.0, 2.0]);
        // The closed forms of the plus layout, bit for bit.
        let (w2, u) = ([0.1, 0.7, 0.35, 0.5], [1.3, -0.2, 0.45, 0.07]);
        let [p, q, r, s] = w2;
        assert_eq!(a.forward(&w2), [p + q + r + s, r - s, p - q, p + q - r - s]);
        let [u1, u2, u3, u4] = u;
        let closed = [
            (u1 + u4) / 4.0 + u3 / 2.0,
            (u1 + u4) / 4.0 - u3 / 2.0,
            (u1 - u4) / 4.0 + u2 / 2.0,
            (u1 - u4) / 4.0 - u2 / 2.0,
        ];
        assert_eq!(a.inverse(&u), closed);
    }

    #[test]
    fn x_layout_against_the_hand_written_matrix() {
        let a = Allocation::new(Layout::X.rotors(12.0, 0.4, 0.2)).unwrap();
        // 1 front right CCW, 2 back left CCW, 3 front left CW, 4 back right CW: τx = y T,
        // τy = −x T, τz = +cQ for a clockwise rotor.
        let n = [
            [1.0, 1.0, 1.0, 1.0],
            [-1.0, 1.0, 1.0, -1.0],
            [-1.0, 1.0, -1.0, 1.0],
            [-1.0, -1.0, 1.0, 1.0],
        ];
        assert_eq!(*a.matrix(), n);
        let k = 0.2 * core::f64::consts::FRAC_1_SQRT_2 * 12.0;
        assert!((a.scale()[1] - k).abs() < 1e-15 && (a.scale()[2] - k).abs() < 1e-15);
        assert_eq!(a.input_max(), [4.0, 2.0, 2.0, 2.0]);
        for (i, row) in a.inverse_matrix().iter().enumerate() {
            for (j, v) in row.iter().enumerate() {
                assert!((v - n[j][i] / 4.0).abs() < 1e-15, "{i} {j}");
            }
        }
        let places = a.places().map(|p| (p.bearing, p.ccw));
        assert_eq!(
            places,
            [(45, true), (225, true), (315, false), (135, false)]
        );
    }

    #[test]
    fn singular_and_unhoverable_geometries_are_refused_naming_the_cause() {
        let mut same = Layout::X.rotors(12.0, 0.4, 0.2);
        for r in &mut same {
            r.ccw = true;
        }
        match Allocation::new(same) {
            Err(Error::Geometry { cause, .. }) => assert!(cause.contains("same way")),
            other => panic!("{other:?}"),
        }
        let mut line = Layout::Plus.rotors(12.0, 0.4, 0.2);
        for r in &mut line {
            r.y = 0.0;
        }
        match Allocation::new(line) {
            Err(Error::Geometry { cause, .. }) => assert!(cause.contains("one line")),
            other => panic!("{other:?}"),
        }
        // All four rotors ahead of the centre of mass: hovering needs negative thrust.
        let mut ahead = Layout::X.rotors(12.0, 0.4, 0.2);
        for r in &mut ahead {
            r.x += 0.3;
        }
        match Allocation::new(ahead) {
            Err(Error::Geometry { cause, .. }) => assert!(cause.contains("polygon")),
            other => panic!("{other:?}"),
        }
        // All one way is named as such even when unequal torques keep N invertible.
        let mut ccw = Layout::X.rotors(12.0, 0.4, 0.2);
        for (r, q) in ccw.iter_mut().zip([0.4, 0.41, 0.4, 0.4]) {
            r.ccw = true;
            r.cq = q;
        }
        match Allocation::new(ccw) {
            Err(Error::Geometry { cause, .. }) => assert!(cause.contains("same way")),
            other => panic!("{other:?}"),
        }
        // Three one way, one the other: N inverts, but no hover balances the yaw.
        let mut three = Layout::X.rotors(12.0, 0.4, 0.2);
        three[3].ccw = true;
        match Allocation::new(three) {
            Err(Error::Geometry { cause, .. }) => assert!(cause.contains("pair")),
            other => panic!("{other:?}"),
        }
        // Nearly on one line: one diagonal pair of an X pulled in to 10⁻⁷ of the arm, the other
        // pair alone on its diagonal.
        let mut thin = Layout::X.rotors(12.0, 0.4, 0.2);
        for r in thin.iter_mut().take(2) {
            r.x *= 1e-7;
            r.y *= 1e-7;
        }
        match Allocation::new(thin) {
            Err(Error::Geometry { cause, .. }) => assert!(cause.contains("nearly")),
            other => panic!("{other:?}"),
        }
        let mut bad = Layout::Plus.rotors(12.0, 0.4, 0.2);
        bad[2].ct = f64::NAN;
        assert!(matches!(
            Allocation::new(bad),
            Err(Error::NotFinite {
                field: "rotors[2].ct",
                ..
            })
        ));
    }
}
