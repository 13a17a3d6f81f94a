//! Controllers: one law, one file. Each knows the nominal vehicle only, never the plant it
//! flies in (the payload stays hidden from it).
//!
//! One control period: a [`Measurement`](crate::measurement::Measurement) and a
//! [`ReferenceSample`] go in, four rotor commands come out, and a status records what happened.

pub mod arc;
pub mod envelope;
pub mod mixer;
pub mod outer;
pub mod pid;
pub mod projection;
pub mod px4;
pub mod supervisor;

pub use crate::reference::ReferenceSample;
pub use arc::{ArcConfig, ArcController, ArcGains, ArcStatus, Regressor, REGRESSORS};
pub use envelope::{Envelope, ENVELOPE, TERM_LIMIT};
pub use outer::OuterPidGains;
pub use pid::{PidConfig, PidController, PidGains};
pub use px4::{HteParams, Px4Config, Px4Controller, Px4Gains, Px4Status};

/// Status flags, as bits, so that they cross a C ABI unchanged: one table of constant, bit,
/// public name (Python's `status["flags"]`) and doc line; `flags::ALL` lists them.
pub mod flags {
    crate::flag_table! {
        /// The measurement, reference or dt was not usable (non-finite, dt ≤ 0, or roll within
        /// 0.1° of ±90° where the Euler rates are singular): nothing was updated and the previous
        /// command was held.
        INPUT_REJECTED = 0, "input_rejected";
        /// At least one rotor command was at 0 or 1 (w² clipped).
        ROTOR_SATURATED = 1, "rotor_saturated";
        /// Roll and pitch demands exceeded the rotors' differential range and were scaled down.
        ATTITUDE_LIMITED = 2, "attitude_limited";
        /// Collective thrust was moved to make room for roll and pitch.
        THRUST_LIMITED = 3, "thrust_limited";
        /// The yaw demand was scaled down to fit.
        YAW_LIMITED = 4, "yaw_limited";
        /// A desired tilt from the outer loop was beyond the knee of its saturation.
        TILT_LIMITED = 5, "tilt_limited";
        /// Some θ̂_i sits on a bound of its box.
        THETA_AT_BOUND = 6, "theta_at_bound";
        /// An adaptation update was not finite and was discarded.
        ADAPTATION_REJECTED = 7, "adaptation_rejected";
        /// Position and velocity were missing; the last valid ones were used, adaptation frozen.
        MEASUREMENT_HELD = 8, "measurement_held";
        /// Measurements missing for longer than the hold timeout: failsafe descent.
        FAILSAFE_DESCENT = 9, "failsafe_descent";
        /// The land detector says landed: adaptation and integrators frozen.
        LANDED = 10, "landed";
    }
}
