//! Controllers: one law, one file. Each knows the nominal vehicle only, never the plant it
//! flies in (the payload stays hidden from it).
//!
//! One control period: a [`Measurement`] and a [`ReferenceSample`] go in, four rotor commands
//! come out, and a status records what happened.

pub mod arc;
pub mod mixer;
pub mod outer;
pub mod pid;
pub mod projection;
pub mod supervisor;

use crate::kinematics::euler_rates;
pub use crate::reference::ReferenceSample;
use crate::state::State;
pub use arc::{ArcConfig, ArcController, ArcGains, ArcStatus};
pub use outer::OuterPidGains;
pub use pid::{PidConfig, PidController, PidGains};

/// What a controller reads each period, in the plant's layout: position and velocity in the
/// inertial frame (m, m/s), Z-X-Y Euler angles (rad), body rates (rad/s).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Measurement {
    /// [x, y, z] (m).
    pub position: [f64; 3],
    /// [vx, vy, vz] (m/s).
    pub velocity: [f64; 3],
    /// [φ, θ, ψ] (rad).
    pub euler: [f64; 3],
    /// [p, q, r] (rad/s).
    pub body_rates: [f64; 3],
}

impl Measurement {
    /// The measurement an ideal sensor gives of a plant state.
    pub fn from_state(s: &State) -> Self {
        let [x, y, z, vx, vy, vz, phi, theta, psi, p, q, r] = *s;
        Self {
            position: [x, y, z],
            velocity: [vx, vy, vz],
            euler: [phi, theta, psi],
            body_rates: [p, q, r],
        }
    }

    /// True if every component is finite.
    pub fn is_finite(&self) -> bool {
        self.position
            .iter()
            .chain(&self.velocity)
            .chain(&self.euler)
            .chain(&self.body_rates)
            .all(|v| v.is_finite())
    }

    /// Euler-angle rates [φ̇, θ̇, ψ̇] from the body rates (inverse of eq. 9).
    pub fn euler_rates(&self) -> [f64; 3] {
        let [phi, theta, _] = self.euler;
        let e = euler_rates(phi, theta, self.body_rates.into());
        [e.x, e.y, e.z]
    }
}

/// Status flags, as bits, so that they cross a C ABI unchanged.
pub mod flags {
    /// The measurement, reference or dt was not usable (non-finite, dt ≤ 0, or roll within
    /// 0.1° of ±90° where the Euler rates are singular): nothing was updated and the previous
    /// command was held.
    pub const INPUT_REJECTED: u32 = 1 << 0;
    /// At least one rotor command was at 0 or 1 (w² clipped).
    pub const ROTOR_SATURATED: u32 = 1 << 1;
    /// Roll and pitch demands exceeded the rotors' differential range and were scaled down.
    pub const ATTITUDE_LIMITED: u32 = 1 << 2;
    /// Collective thrust was moved to make room for roll and pitch.
    pub const THRUST_LIMITED: u32 = 1 << 3;
    /// The yaw demand was scaled down to fit.
    pub const YAW_LIMITED: u32 = 1 << 4;
    /// A desired tilt from the outer loop was beyond the knee of its saturation.
    pub const TILT_LIMITED: u32 = 1 << 5;
    /// Some θ̂_i sits on a bound of its box.
    pub const THETA_AT_BOUND: u32 = 1 << 6;
    /// An adaptation update was not finite and was discarded.
    pub const ADAPTATION_REJECTED: u32 = 1 << 7;
    /// Position and velocity were missing; the last valid ones were used, adaptation frozen.
    pub const MEASUREMENT_HELD: u32 = 1 << 8;
    /// Measurements missing for longer than the hold timeout: failsafe descent.
    pub const FAILSAFE_DESCENT: u32 = 1 << 9;
    /// The land detector says landed: adaptation and integrators frozen.
    pub const LANDED: u32 = 1 << 10;
}
