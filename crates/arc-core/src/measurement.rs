//! What the sensing chain (or an ideal sensor) hands a controller each period, in the plant
//! state's layout (see [`crate::state`]).

use crate::kinematics::euler_rates;
use crate::state::State;

/// What a controller reads each period, in the plant's layout: position and velocity in the
/// inertial frame (m, m/s), Z-X-Y Euler angles (rad), body rates (rad/s), and the inertial
/// acceleration (m/s², world frame, z up) where a source gives one.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Measurement {
    /// [x, y, z] (m).
    pub position: [f64; 3],
    /// [vx, vy, vz] (m/s).
    pub velocity: [f64; 3],
    /// [φ, θ, ψ] (rad).
    pub euler: [f64; 3],
    /// [p, q, r] (rad/s).
    pub body_rates: [f64; 3],
    /// [ax, ay, az] (m/s², world frame, z up): the mean inertial acceleration over the period
    /// that ends now. NaN where no source gives it (the default, and [`Measurement::from_state`]:
    /// a state holds none). Only the PX4 baseline's hover-thrust estimator reads it, and a NaN
    /// freezes that estimator; ARC and the PID never read it, and [`Measurement::is_finite`]
    /// leaves it out. The simulator fills it (docs/derivation.md, the PX4 baseline).
    pub acceleration: [f64; 3],
}

impl Default for Measurement {
    fn default() -> Self {
        Self {
            position: [0.0; 3],
            velocity: [0.0; 3],
            euler: [0.0; 3],
            body_rates: [0.0; 3],
            acceleration: [f64::NAN; 3],
        }
    }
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
            acceleration: [f64::NAN; 3],
        }
    }

    /// The measurement with `acceleration` (m/s², world frame, z up) set.
    pub fn with_acceleration(self, acceleration: [f64; 3]) -> Self {
        Self {
            acceleration,
            ..self
        }
    }

    /// True if every component but the optional acceleration is finite.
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
