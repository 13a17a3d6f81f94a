//! A firmware-style control loop over arc-core: what a flight computer runs at 1 kHz, with the
//! simulated plant standing in for the vehicle and its sensors.
//!
//! Each period k (t_k = k·dt): a payload due at t_k is attached to the plant (the controller is
//! not told); the controller reads the measurement of the state and the reference sample at t_k
//! and returns the rotor commands; the state and the commands go into the digest; the plant
//! integrates over [t_k, t_k+1) with the commands held; the reference advances. After the last
//! period the final state goes into the digest too.
//!
//! The digest is FNV-1a (64 bit) over the little-endian bytes of the IEEE-754 bits of every
//! logged number, so two builds agree on it only if they computed the same bits. The C test
//! program crates/arc-ffi/c/flight_test.c computes the same digest over the same flight through
//! the C ABI.
//!
//! `no_std`, no heap: the loop needs only core.
#![no_std]

#[cfg(test)]
extern crate std;

use arc_core::control::{flags, ArcController};
use arc_core::math::max;
use arc_core::reference::{Profile, ReferenceGenerator, ReferenceSample, Setpoint};
use arc_core::state::Z;
use arc_core::{Commands, Error, Measurement, Payload, Plant, State, Vehicle};

/// FNV-1a, 64 bit.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Fnv1a(u64);

impl Default for Fnv1a {
    fn default() -> Self {
        Self::new()
    }
}

impl Fnv1a {
    const OFFSET: u64 = 0xcbf2_9ce4_8422_2325;
    const PRIME: u64 = 0x0000_0100_0000_01b3;

    /// The empty hash.
    pub const fn new() -> Self {
        Self(Self::OFFSET)
    }

    /// Hash bytes in.
    pub fn write_bytes(&mut self, bytes: &[u8]) {
        for b in bytes {
            self.0 ^= u64::from(*b);
            self.0 = self.0.wrapping_mul(Self::PRIME);
        }
    }

    /// Hash a number in by its bits, little-endian.
    pub fn write_f64(&mut self, x: f64) {
        self.write_bytes(&x.to_bits().to_le_bytes());
    }

    /// Hash numbers in, in order.
    pub fn write_all(&mut self, xs: &[f64]) {
        for x in xs {
            self.write_f64(*x);
        }
    }

    /// The hash so far.
    pub fn finish(&self) -> u64 {
        self.0
    }
}

/// What is flown.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Scenario {
    /// Control period (s).
    pub dt: f64,
    /// Number of control periods.
    pub steps: u64,
    /// Time of the altitude step (s).
    pub step_at: f64,
    /// Altitude after the step (m).
    pub step_to: f64,
    /// Prefilter bandwidth (rad/s).
    pub omega: f64,
    /// Period at which the payload is attached (none if ≥ `steps`).
    pub payload_step: u64,
    /// Payload mass (kg).
    pub payload_mass: f64,
    /// Payload offset from the vehicle's centre of mass, body frame (m).
    pub payload_offset: [f64; 3],
    /// RK4 sub-steps of the plant per period.
    pub substeps: u32,
}

impl Scenario {
    /// The paper's simulation: from rest on the floor, a 1 m altitude step at t = 1 s through
    /// the 8th-order prefilter with ω = 4 rad/s, a 0.4 kg payload at the centre of mass from
    /// t = 15 s, 30 s at dt = 1 ms with one RK4 step per period.
    pub fn paper() -> Self {
        Self {
            dt: 1e-3,
            steps: 30_000,
            step_at: 1.0,
            step_to: 1.0,
            omega: 4.0,
            payload_step: 15_000,
            payload_mass: 0.4,
            payload_offset: [0.0; 3],
            substeps: 1,
        }
    }
}

/// What a flight reports.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Summary {
    /// FNV-1a 64 over every logged state and command (see the crate docs).
    pub digest: u64,
    /// Control periods flown.
    pub steps: u64,
    /// State after the last period.
    pub final_state: State,
    /// θ̂ after the last period.
    pub theta_hat: [f64; 4],
    /// Largest altitude below the setpoint after the payload was attached (m).
    pub max_drop: f64,
    /// Periods whose input the controller rejected.
    pub rejected: u64,
    /// Periods with at least one rotor command at 0 or 1.
    pub saturated: u64,
    /// True if the plant refused a step (non-finite state) and the flight was stopped.
    pub stopped: bool,
}

/// The controller's step, kept out of line so that a profiler (callgrind's
/// `--toggle-collect`) can count it alone.
#[inline(never)]
pub fn control(c: &mut ArcController, m: &Measurement, r: &ReferenceSample, dt: f64) -> Commands {
    c.step(m, r, dt)
}

/// The plant, the controller (defaults for the QBall2) and the reference of a scenario.
pub fn setup(sc: &Scenario) -> Result<(Plant, ArcController, ReferenceGenerator), Error> {
    let v = Vehicle::qball2();
    let plant = Plant::new(v, sc.substeps)?;
    let ctrl = ArcController::for_vehicle(&v)?;
    let flat = Profile::constant(0.0)?;
    let mut z = Profile::constant(0.0)?;
    z.push(Setpoint::Step {
        at: sc.step_at,
        to: sc.step_to,
    })?;
    let reference = ReferenceGenerator::new([flat, flat, z, flat], sc.omega, sc.dt)?;
    Ok((plant, ctrl, reference))
}

/// Fly the scenario from rest on the floor. `on_period(k, state, commands)` sees every period.
pub fn fly_with(
    sc: &Scenario,
    mut on_period: impl FnMut(u64, &State, &Commands),
) -> Result<Summary, Error> {
    let (mut plant, mut ctrl, mut reference) = setup(sc)?;
    let payload = Payload::new(sc.payload_mass, sc.payload_offset)?;
    let mut s: State = [0.0; 12];
    let mut hash = Fnv1a::new();
    let mut sum = Summary {
        digest: 0,
        steps: 0,
        final_state: s,
        theta_hat: ctrl.theta_hat(),
        max_drop: 0.0,
        rejected: 0,
        saturated: 0,
        stopped: false,
    };
    for k in 0..sc.steps {
        if k == sc.payload_step {
            plant.attach(payload);
        }
        let r = reference.sample();
        let m = Measurement::from_state(&s);
        let w = control(&mut ctrl, &m, &r, sc.dt);
        hash.write_all(&s);
        hash.write_all(&w);
        on_period(k, &s, &w);
        let fl = ctrl.status().flags;
        sum.rejected += u64::from(fl & flags::INPUT_REJECTED != 0);
        sum.saturated += u64::from(fl & flags::ROTOR_SATURATED != 0);
        if k >= sc.payload_step {
            let [_, _, z_set, _] = reference.setpoints();
            sum.max_drop = max(sum.max_drop, z_set - s[Z]);
        }
        sum.steps = k + 1;
        match plant.step(&s, &w, sc.dt) {
            Ok(next) => s = next,
            Err(_) => {
                sum.stopped = true;
                break;
            }
        }
        reference.advance();
    }
    hash.write_all(&s);
    sum.digest = hash.finish();
    sum.final_state = s;
    sum.theta_hat = ctrl.theta_hat();
    Ok(sum)
}

/// [`fly_with`] without a per-period callback.
pub fn fly(sc: &Scenario) -> Result<Summary, Error> {
    fly_with(sc, |_, _, _| {})
}

#[cfg(test)]
mod tests;
