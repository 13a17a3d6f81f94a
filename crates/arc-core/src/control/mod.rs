//! Controllers: one law, one file. Each knows the nominal vehicle only, never the plant it
//! flies in (the payload stays hidden from it).
//!
//! One control period: a [`Measurement`](crate::measurement::Measurement) and a
//! [`ReferenceSample`] go in, four rotor commands come out, and a status records what happened.

pub mod arc;
pub mod mixer;
pub mod outer;
pub mod pid;
pub mod projection;
pub mod supervisor;

pub use crate::reference::ReferenceSample;
pub use arc::{ArcConfig, ArcController, ArcGains, ArcStatus};
pub use outer::OuterPidGains;
pub use pid::{PidConfig, PidController, PidGains};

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
