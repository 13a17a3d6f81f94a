//! Optional rotor dynamics: a first-order lag on each rotor's speed and an idle speed below
//! which an armed rotor does not slow. The paper neglects motor dynamics; this is off unless a
//! scenario asks for it.
//!
//! Over one control period the commanded speed c is held, so w(t) = c + (w₀ − c) e^{−t/τ}
//! exactly; the plant is given the period's mean speed c + (w₀ − c)(τ/h)(1 − e^{−h/τ}).

use crate::airframe::Commands;
use crate::error::Error;
use crate::math::{clamp, exp};

crate::param_set! {
    /// The rotors' dynamics: time constant and idle speed.
    #[derive(Debug, Clone, Copy, PartialEq)]
    pub struct RotorLagConfig (names "", errors "rotor_") {
        /// Time constant of each rotor's speed (s): a typical figure for small brushless rotors.
        time_constant: f64 = 0.04, Positive, "s";
        /// Idle speed (normalised, below 1): thrust at idle is cT·0.01 per rotor.
        idle: f64 = 0.1, NonNegative, "1";
    }
    extra {}
}

impl RotorLagConfig {
    /// The table's checks, and the idle speed below full speed.
    pub fn validate(&self) -> Result<(), Error> {
        self.validate_params()?;
        if self.idle >= 1.0 {
            return Err(Error::OutOfRange {
                field: "rotor_idle",
                value: self.idle,
                min: 0.0,
                max: 1.0,
            });
        }
        Ok(())
    }
}

/// First-order rotor lag with idle speed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RotorLag {
    tau: f64,
    idle: f64,
    w: Commands,
}

impl RotorLag {
    /// Time constant `tau` (s, > 0) and idle speed `idle` (normalised, in [0, 1)); rotors start
    /// at idle.
    pub fn new(tau: f64, idle: f64) -> Result<Self, Error> {
        Self::from_config(RotorLagConfig {
            time_constant: tau,
            idle,
        })
    }

    /// The lag of a configuration (validated); rotors start at idle.
    pub fn from_config(c: RotorLagConfig) -> Result<Self, Error> {
        c.validate()?;
        Ok(Self {
            tau: c.time_constant,
            idle: c.idle,
            w: [c.idle; 4],
        })
    }

    /// The rotor speeds now.
    pub fn speeds(&self) -> Commands {
        self.w
    }

    /// Hold `cmd` for `dt` s: returns the mean speeds over the period and advances the state.
    pub fn apply(&mut self, cmd: &Commands, dt: f64) -> Commands {
        let decay = exp(-dt / self.tau);
        let mean_factor = self.tau / dt * (1.0 - decay);
        let mut mean = [0.0; 4];
        for ((w, c), m) in self.w.iter_mut().zip(cmd).zip(mean.iter_mut()) {
            let c = clamp(*c, self.idle, 1.0);
            *m = c + (*w - c) * mean_factor;
            *w = c + (*w - c) * decay;
        }
        mean
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn step_response_is_first_order_and_the_mean_is_exact() {
        let mut lag = RotorLag::new(0.05, 0.1).unwrap();
        let h = 1e-3;
        let mut integral = 0.0;
        for _ in 0..50 {
            integral += lag.apply(&[0.8; 4], h)[0] * h;
        }
        // After one time constant: 0.8 + (0.1 − 0.8) e^{−1}.
        let want = 0.8 - 0.7 * (-1.0f64).exp();
        assert!((lag.speeds()[0] - want).abs() < 1e-12);
        // ∫₀^τ w dt = 0.8 τ − 0.7 τ (1 − e^{−1}).
        let want_int = 0.8 * 0.05 - 0.7 * 0.05 * (1.0 - (-1.0f64).exp());
        assert!((integral - want_int).abs() < 1e-12);
        // Below idle the rotor stays at idle.
        let mut lag = RotorLag::new(0.05, 0.1).unwrap();
        assert_eq!(lag.apply(&[0.0; 4], h), [0.1; 4]);
        assert!(RotorLag::new(0.0, 0.1).is_err() && RotorLag::new(0.05, 1.0).is_err());
    }
}
