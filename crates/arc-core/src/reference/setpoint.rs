//! Setpoint profiles: a start value and a time-ordered sequence of steps and bounded ramps,
//! held in a fixed-capacity array (no heap).

use crate::error::{finite, positive, Error};
use crate::math::abs;

/// How many setpoint changes one profile can hold.
pub const MAX_SETPOINTS: usize = 16;

/// One change of setpoint.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Setpoint {
    /// Jump to `to` at time `at`.
    Step {
        /// Time of the jump (s).
        at: f64,
        /// New value.
        to: f64,
    },
    /// From time `at`, move from the value then current towards `to` at `rate` (units/s), then hold.
    Ramp {
        /// Start time (s).
        at: f64,
        /// Target value.
        to: f64,
        /// Slope magnitude (> 0, units per second).
        rate: f64,
    },
}

impl Setpoint {
    fn at(&self) -> f64 {
        match *self {
            Setpoint::Step { at, .. } | Setpoint::Ramp { at, .. } => at,
        }
    }

    /// Value at t ≥ at, starting from `base` (the value just before `at`).
    fn eval(&self, base: f64, t: f64) -> f64 {
        match *self {
            Setpoint::Step { to, .. } => to,
            Setpoint::Ramp { at, to, rate } => {
                let travel = rate * (t - at);
                if abs(to - base) <= travel {
                    to
                } else if to > base {
                    base + travel
                } else {
                    base - travel
                }
            }
        }
    }
}

/// A piecewise-linear setpoint signal.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Profile {
    initial: f64,
    items: [Setpoint; MAX_SETPOINTS],
    len: usize,
}

impl Profile {
    /// A constant setpoint.
    pub fn constant(value: f64) -> Result<Self, Error> {
        Ok(Self {
            initial: finite("setpoint.initial", value)?,
            items: [Setpoint::Step { at: 0.0, to: value }; MAX_SETPOINTS],
            len: 0,
        })
    }

    /// Append a change; times must not decrease, values be finite, ramp rates positive.
    pub fn push(&mut self, sp: Setpoint) -> Result<(), Error> {
        match sp {
            Setpoint::Step { at, to } => {
                finite("setpoint.at", at)?;
                finite("setpoint.to", to)?;
            }
            Setpoint::Ramp { at, to, rate } => {
                finite("setpoint.at", at)?;
                finite("setpoint.to", to)?;
                positive("setpoint.rate", rate)?;
            }
        }
        if let Some(last) = self.items.get(..self.len).and_then(|s| s.last()) {
            if sp.at() < last.at() {
                return Err(Error::NotInTimeOrder {
                    field: "setpoints",
                    value: sp.at(),
                });
            }
        }
        let slot = self
            .items
            .get_mut(self.len)
            .ok_or(Error::CapacityExceeded {
                field: "setpoints",
                capacity: MAX_SETPOINTS,
            })?;
        *slot = sp;
        self.len += 1;
        Ok(())
    }

    /// The value before any change.
    pub fn initial(&self) -> f64 {
        self.initial
    }

    /// The changes, in time order.
    pub fn items(&self) -> &[Setpoint] {
        self.items.get(..self.len).unwrap_or(&[])
    }

    /// The setpoint at time t: the right limit r(t⁺) if `right`, else the left limit r(t⁻).
    /// They differ only at a step.
    pub fn value(&self, t: f64, right: bool) -> f64 {
        let mut base = self.initial;
        let mut active: Option<&Setpoint> = None;
        for sp in self.items() {
            let started = if right { sp.at() <= t } else { sp.at() < t };
            if !started {
                break;
            }
            if let Some(a) = active {
                base = a.eval(base, sp.at());
            }
            active = Some(sp);
        }
        match active {
            Some(a) => a.eval(base, t),
            None => base,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn steps_ramps_and_limits() {
        let mut p = Profile::constant(0.0).unwrap();
        p.push(Setpoint::Step { at: 1.0, to: 1.0 }).unwrap();
        p.push(Setpoint::Ramp {
            at: 5.0,
            to: 2.0,
            rate: 0.2,
        })
        .unwrap();
        p.push(Setpoint::Ramp {
            at: 20.0,
            to: 1.5,
            rate: 0.5,
        })
        .unwrap();
        assert_eq!(p.value(0.5, true), 0.0);
        assert_eq!(p.value(1.0, false), 0.0);
        assert_eq!(p.value(1.0, true), 1.0);
        assert!((p.value(7.5, true) - 1.5).abs() < 1e-12);
        assert_eq!(p.value(10.0, true), 2.0);
        assert_eq!(p.value(15.0, true), 2.0);
        assert!((p.value(20.5, true) - 1.75).abs() < 1e-12);
        assert_eq!(p.value(30.0, true), 1.5);
    }

    #[test]
    fn a_ramp_interrupted_by_a_later_change_starts_it_from_where_it_was() {
        let mut p = Profile::constant(0.0).unwrap();
        p.push(Setpoint::Ramp {
            at: 0.0,
            to: 10.0,
            rate: 1.0,
        })
        .unwrap();
        p.push(Setpoint::Ramp {
            at: 2.0,
            to: 0.0,
            rate: 1.0,
        })
        .unwrap();
        assert!((p.value(3.0, true) - 1.0).abs() < 1e-12);
        assert_eq!(p.value(5.0, true), 0.0);
    }

    #[test]
    fn rejects_disorder_overflow_and_bad_values() {
        let mut p = Profile::constant(0.0).unwrap();
        p.push(Setpoint::Step { at: 2.0, to: 1.0 }).unwrap();
        assert!(matches!(
            p.push(Setpoint::Step { at: 1.0, to: 1.0 }),
            Err(Error::NotInTimeOrder { .. })
        ));
        assert!(matches!(
            p.push(Setpoint::Ramp {
                at: 3.0,
                to: 1.0,
                rate: 0.0
            }),
            Err(Error::NotPositive {
                field: "setpoint.rate",
                ..
            })
        ));
        assert!(p
            .push(Setpoint::Step {
                at: f64::NAN,
                to: 1.0
            })
            .is_err());
        for i in 1..MAX_SETPOINTS {
            p.push(Setpoint::Step {
                at: 2.0 + i as f64,
                to: 0.0,
            })
            .unwrap();
        }
        assert!(matches!(
            p.push(Setpoint::Step { at: 99.0, to: 0.0 }),
            Err(Error::CapacityExceeded { .. })
        ));
    }
}
