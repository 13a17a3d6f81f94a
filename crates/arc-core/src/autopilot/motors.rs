//! The controllers' rotor commands as an autopilot's motor outputs.
//!
//! **Order.** An autopilot numbers its motors by its frame table: each motor at a bearing from
//! the nose, turning one way ([`RotorPlace`]). [`motor_order`] matches every motor of a table to
//! the vehicle's rotor at the same bearing turning the same way ([`crate::airframe::Rotor::place`])
//! and refuses a table the vehicle does not fit. The tables: PX4's and ArduPilot's quad X (the
//! same numbering: 1 front right CCW, 2 back left CCW, 3 front left CW, 4 back right CW; PX4's
//! `CA_ROTOR*` of its generic quad X, ArduPilot's `AP_MotorsMatrix` for `FRAME_TYPE` X) and
//! ArduPilot's quad + (1 right CCW, 2 left CCW, 3 front CW, 4 back CW). Any other PX4 airframe
//! is described by its own `CA_ROTORn_PX`, `_PY`, `_KM` ([`px4_rotor_places`]).
//!
//! **Thrust.** A command w gives thrust cT w² (docs/derivation.md §2), so the thrust of a motor
//! as a fraction of its largest is T = w². PX4's `actuator_motors` carries exactly that, the
//! normalised thrust per motor, whatever its thrust model: [`px4_actuator_motors`]. Its output
//! stage then solves THR_MDL_FAC's model f x² + (1 − f) x = T for the motor signal x
//! ([`px4_motor_signal`]): x = T = w² at PX4's default f = 0, x = w at f = 1 (thrust ∝ signal², the
//! model this project's rotors follow). ArduPilot's mixer works in the same normalised thrust and
//! turns it into an actuator level with MOT_THST_EXPO e (default 0.65), MOT_SPIN_MIN and
//! MOT_SPIN_MAX: e x² + (1 − e) x = T, actuator = spin_min + (spin_max − spin_min) x
//! ([`ardupilot_actuator`]; battery-voltage scaling off, lift_max = 1).

use crate::airframe::{Commands, RotorPlace};
use crate::error::{finite, Error};
use crate::math::{atan2, clamp, sqrt};
use crate::vehicle::Vehicle;

/// An autopilot's frame table for four motors, in its motor order (motor 1 first).
pub type FrameTable = [RotorPlace; 4];

const fn place(bearing: u16, ccw: bool) -> RotorPlace {
    RotorPlace { bearing, ccw }
}

/// PX4's and ArduPilot's quad X.
pub const QUAD_X: FrameTable = [
    place(45, true),
    place(225, true),
    place(315, false),
    place(135, false),
];

/// ArduPilot's quad +.
pub const ARDUPILOT_QUAD_PLUS: FrameTable = [
    place(90, true),
    place(270, true),
    place(0, false),
    place(180, false),
];

/// How far a rotor's bearing may lie from its motor's in the autopilot's table (degrees): a
/// quad X's arms need not be at 45° (PX4's generic quad X is at 59°), but an X's rotor is never
/// within 30° of a plus's.
pub const BEARING_TOLERANCE: u16 = 30;

const MOTOR_FIELDS: [&str; 4] = [
    "motor 1 of the autopilot's frame table",
    "motor 2 of the autopilot's frame table",
    "motor 3 of the autopilot's frame table",
    "motor 4 of the autopilot's frame table",
];

/// Degrees between two bearings, in [0, 180].
fn apart(a: u16, b: u16) -> u16 {
    let d = a.abs_diff(b) % 360;
    d.min(360 - d)
}

/// For each of the autopilot's motors in its order, the index of `vehicle`'s rotor at its
/// place: `order[j]` is the rotor behind motor j + 1, the rotor turning the motor's way whose
/// bearing is nearest the motor's, within [`BEARING_TOLERANCE`]. An error names the first
/// motor with no such rotor (its bearing), or the motor that would share a rotor with another.
pub fn motor_order(vehicle: &Vehicle, table: &FrameTable) -> Result<[usize; 4], Error> {
    let places = vehicle.allocation().places();
    let mut order = [0usize; 4];
    for ((want, slot), field) in table.iter().zip(order.iter_mut()).zip(MOTOR_FIELDS) {
        let nearest = places
            .iter()
            .enumerate()
            .filter(|(_, p)| p.ccw == want.ccw)
            .map(|(i, p)| (apart(p.bearing, want.bearing), i))
            .min();
        match nearest {
            Some((d, i)) if d <= BEARING_TOLERANCE => *slot = i,
            _ => {
                return Err(Error::Geometry {
                    field,
                    cause: "the vehicle has no rotor turning this motor's way within 30° of its \
                            bearing (the motor's bearing in degrees clockwise from the nose)",
                    value: f64::from(want.bearing),
                })
            }
        }
    }
    check_order(&order).map_err(|_| Error::Geometry {
        field: "the autopilot's frame table",
        cause: "two of its motors are nearest the same rotor of the vehicle (the first motor's \
                bearing in degrees)",
        value: table.first().map(|p| f64::from(p.bearing)).unwrap_or(0.0),
    })
}

/// The places of a PX4 airframe's four rotors from its control-allocation parameters:
/// `CA_ROTORn_PX`, `_PY` (m, FRD) and `_KM` (positive: counter-clockwise seen from above). Each
/// bearing is rounded to the whole degree; a rotor at the centre or with KM = 0 is refused.
pub fn px4_rotor_places(px: [f64; 4], py: [f64; 4], km: [f64; 4]) -> Result<FrameTable, Error> {
    let mut table = [place(0, false); 4];
    for (((slot, x), y), k) in table.iter_mut().zip(px).zip(py).zip(km) {
        finite("CA_ROTOR_PX", x)?;
        finite("CA_ROTOR_PY", y)?;
        finite("CA_ROTOR_KM", k)?;
        if x * x + y * y < 1e-12 {
            return Err(Error::NotPositive {
                field: "CA_ROTOR_PX² + CA_ROTOR_PY² (a rotor at the centre has no bearing)",
                value: x * x + y * y,
            });
        }
        if k == 0.0 {
            return Err(Error::NotPositive {
                field: "|CA_ROTOR_KM| (its sign says which way the rotor turns)",
                value: 0.0,
            });
        }
        // FRD: y to the right, so atan2(y, x) is the bearing clockwise from the nose.
        let deg = libm::round(atan2(y, x).to_degrees());
        let deg = if deg < 0.0 { deg + 360.0 } else { deg };
        *slot = place((deg as u16) % 360, k > 0.0);
    }
    Ok(table)
}

/// `order` if it is a permutation of 0, 1, 2, 3 (each rotor behind exactly one motor).
pub fn check_order(order: &[usize; 4]) -> Result<[usize; 4], Error> {
    let mut seen = [false; 4];
    for &i in order {
        match seen.get_mut(i) {
            Some(s) if !*s => *s = true,
            _ => {
                return Err(Error::OutOfRange {
                    field: "motor order (a permutation of 0, 1, 2, 3; this rotor index is out of range or appears twice)",
                    value: i as f64,
                    min: 0.0,
                    max: 3.0,
                })
            }
        }
    }
    Ok(*order)
}

/// PX4's `actuator_motors.control` for the commands: the normalised thrust w² (w clamped to
/// [0, 1]) of the rotor behind each motor, in the autopilot's order. Refused: a non-finite
/// command, an order that is not a permutation ([`check_order`]).
pub fn px4_actuator_motors(w: &Commands, order: &[usize; 4]) -> Result<[f64; 4], Error> {
    for v in w {
        finite("w", *v)?;
    }
    let order = check_order(order)?;
    Ok(order.map(|i| {
        let wi = clamp(w.get(i).copied().unwrap_or(0.0), 0.0, 1.0);
        wi * wi
    }))
}

fn inverse_curve(thrust: f64, f: f64) -> f64 {
    let t = clamp(thrust, 0.0, 1.0);
    if f <= 0.0 || t <= 0.0 {
        t
    } else {
        // f x² + (1 − f) x − T = 0, the root in [0, 1], in the form without cancellation.
        let b = 1.0 - f;
        2.0 * t / (b + sqrt(b * b + 4.0 * f * t))
    }
}

/// PX4's motor signal in [0, 1] for a normalised thrust (clamped to [0, 1]) under
/// THR_MDL_FAC `fac` ∈ [0, 1]: the x with fac x² + (1 − fac) x = thrust.
pub fn px4_motor_signal(thrust: f64, fac: f64) -> Result<f64, Error> {
    let fac = unit("THR_MDL_FAC", fac)?;
    finite("thrust", thrust)?;
    Ok(inverse_curve(thrust, fac))
}

fn unit(field: &'static str, v: f64) -> Result<f64, Error> {
    finite(field, v)?;
    if (0.0..=1.0).contains(&v) {
        Ok(v)
    } else {
        Err(Error::OutOfRange {
            field,
            value: v,
            min: 0.0,
            max: 1.0,
        })
    }
}

/// ArduPilot's thrust linearisation parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArduPilotThrust {
    /// MOT_THST_EXPO, in [0, 1] (ArduPilot's default 0.65).
    pub thst_expo: f64,
    /// MOT_SPIN_MIN: the actuator level of zero thrust in flight (default 0.15).
    pub spin_min: f64,
    /// MOT_SPIN_MAX: the actuator level of full thrust (default 0.95).
    pub spin_max: f64,
}

impl Default for ArduPilotThrust {
    fn default() -> Self {
        Self {
            thst_expo: 0.65,
            spin_min: 0.15,
            spin_max: 0.95,
        }
    }
}

impl ArduPilotThrust {
    /// Each in [0, 1], spin_min below spin_max.
    pub fn validate(&self) -> Result<(), Error> {
        unit("MOT_THST_EXPO", self.thst_expo)?;
        unit("MOT_SPIN_MIN", self.spin_min)?;
        unit("MOT_SPIN_MAX", self.spin_max)?;
        if self.spin_min < self.spin_max {
            Ok(())
        } else {
            Err(Error::BoundsOrder {
                field: "MOT_SPIN_MIN, MOT_SPIN_MAX",
                min: self.spin_min,
                max: self.spin_max,
            })
        }
    }
}

/// ArduPilot's actuator levels (0..1, before its PWM range) for the commands, in its motor order.
pub fn ardupilot_actuator(
    w: &Commands,
    order: &[usize; 4],
    p: &ArduPilotThrust,
) -> Result<[f64; 4], Error> {
    p.validate()?;
    Ok(px4_actuator_motors(w, order)?
        .map(|t| p.spin_min + (p.spin_max - p.spin_min) * inverse_curve(t, p.thst_expo)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_plus_layout_fits_ardupilots_plus_and_no_x() {
        // AP 1 right → rotor 4, 2 left → 3, 3 front → 2, 4 back → 1.
        let v = Vehicle::qball2();
        assert_eq!(motor_order(&v, &ARDUPILOT_QUAD_PLUS), Ok([3, 2, 1, 0]));
        assert!(motor_order(&v, &QUAD_X).is_err());
    }

    #[test]
    fn an_x_with_arms_off_45_degrees_still_fits_the_quad_x() {
        // Front arms at 39°, back arms at 138°: each motor takes the nearest rotor turning its way.
        let r = |x: f64, y: f64, ccw: bool| crate::airframe::Rotor {
            x,
            y,
            ccw,
            ct: 6.1,
            cq: 0.09,
            ..Default::default()
        };
        let rotors = [
            r(0.11, -0.09, true),
            r(-0.10, 0.09, true),
            r(0.11, 0.09, false),
            r(-0.10, -0.09, false),
        ];
        let v = Vehicle::from_rotors(0.8, Vehicle::qball2().inertia(), rotors, 9.81).unwrap();
        assert_eq!(motor_order(&v, &QUAD_X), Ok([0, 1, 2, 3]));
        assert!(matches!(
            motor_order(&v, &ARDUPILOT_QUAD_PLUS),
            Err(Error::Geometry {
                field: "motor 1 of the autopilot's frame table",
                ..
            })
        ));
    }

    #[test]
    fn the_x_layout_is_the_autopilots_quad_x_in_their_order() {
        let i = Vehicle::qball2().inertia();
        let v = Vehicle::with_layout(crate::airframe::Layout::X, 1.73, i, 12.0, 0.4, 0.2, 9.81)
            .unwrap();
        assert_eq!(motor_order(&v, &QUAD_X), Ok([0, 1, 2, 3]));
        assert!(motor_order(&v, &ARDUPILOT_QUAD_PLUS).is_err());
    }

    #[test]
    fn px4_rotor_parameters_give_the_table() {
        // PX4's generic quad X (CA_ROTOR0..3: front right, back left, front left, back right).
        let t = px4_rotor_places(
            [0.15, -0.15, 0.15, -0.15],
            [0.25, -0.25, -0.25, 0.25],
            [0.05, 0.05, -0.05, -0.05],
        )
        .unwrap();
        assert_eq!(t.map(|p| p.ccw), QUAD_X.map(|p| p.ccw));
        // Its arms are not at 45°: the bearings are atan2(0.25, 0.15) = 59°, ...
        assert_eq!(t.map(|p| p.bearing), [59, 239, 301, 121]);
        // A plus airframe in PX4's parameters maps onto the QBall2.
        let plus = px4_rotor_places(
            [0.0, 0.0, 0.25, -0.25],
            [0.25, -0.25, 0.0, 0.0],
            [0.05, 0.05, -0.05, -0.05],
        )
        .unwrap();
        assert_eq!(plus, ARDUPILOT_QUAD_PLUS);
        assert!(px4_rotor_places([0.0; 4], [0.0; 4], [1.0; 4]).is_err());
        assert!(px4_rotor_places([1.0; 4], [0.0; 4], [0.0; 4]).is_err());
        assert!(px4_rotor_places([f64::NAN; 4], [0.0; 4], [1.0; 4]).is_err());
    }

    #[test]
    fn thrust_curves_invert_their_models() {
        for fac in [0.0, 0.3, 0.65, 1.0] {
            for t in [0.0, 0.1, 0.354, 0.9, 1.0] {
                let x = px4_motor_signal(t, fac).unwrap();
                assert!(
                    (fac * x * x + (1.0 - fac) * x - t).abs() < 1e-15,
                    "{fac} {t} {x}"
                );
            }
        }
        assert_eq!(px4_motor_signal(0.25, 1.0), Ok(0.5));
        assert!(px4_motor_signal(0.5, 1.5).is_err());
        let p = ArduPilotThrust::default();
        let a = ardupilot_actuator(&[0.0, 1.0, 0.5, 0.5], &[0, 1, 2, 3], &p).unwrap();
        assert_eq!((a[0], a[1]), (0.15, 0.95));
        let x = (a[2] - 0.15) / 0.8;
        assert!((0.65 * x * x + 0.35 * x - 0.25).abs() < 1e-15);
        assert!(px4_actuator_motors(&[0.5; 4], &[0, 0, 1, 2]).is_err());
        assert!(px4_actuator_motors(&[0.5; 4], &[0, 1, 2, 4]).is_err());
        assert!(px4_actuator_motors(&[0.5, f64::NAN, 0.5, 0.5], &[0, 1, 2, 3]).is_err());
        let bad = ArduPilotThrust {
            spin_min: 0.9,
            spin_max: 0.2,
            ..p
        };
        assert!(matches!(bad.validate(), Err(Error::BoundsOrder { .. })));
    }
}
