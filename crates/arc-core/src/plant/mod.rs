//! The plant: the nonlinear rigid-body quadrotor the controllers fly in (eqs. 2–5, 9–12), with a
//! payload that can be attached and released at run time, a level floor at z = 0, optional
//! external force and torque, and fixed-step RK4 with the rotor commands held over a step.
//!
//! The controller is never told about the payload: it sees only measurements.

pub mod actuator;
pub mod payload;
pub mod rk4;
pub mod rotors;
pub mod wind;

use nalgebra::{Matrix3, Vector3};

use crate::airframe::Commands;
use crate::error::{finite, positive, Error};
use crate::math::sin_cos;
use crate::state::{State, P, PHI, PSI, Q, R, THETA, VX, VY, VZ, X, Y, Z};
use crate::vehicle::Vehicle;
use payload::Payload;
use rotors::{clip_commands, wrench, Wrench};

/// External force (inertial frame, N) and torque (body frame, N m) acting on the vehicle,
/// e.g. wind. Held constant over a control period by the simulator.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Disturbance {
    /// Force in the inertial frame (N).
    pub force: Vector3<f64>,
    /// Torque about the centre of mass in the body frame (N m).
    pub torque: Vector3<f64>,
}

/// The nonlinear quadrotor with its payload, floor and RK4 integrator.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Plant {
    vehicle: Vehicle,
    payload: Option<Payload>,
    ground: bool,
    substeps: u32,
    disturbance: Disturbance,
    wind: Disturbance,
    efficiency: [f64; 4],
    // Derived from vehicle + payload whenever either changes, never per step.
    mass: f64,
    inertia: Matrix3<f64>,
    inertia_inv: Matrix3<f64>,
}

/// Most RK4 substeps per step. Each costs about 2000 instructions, so a 1 ms step of 1024
/// substeps already costs as much as two seconds of flight at one substep; more would make
/// one call run for seconds (2³² − 1 ran past 40 s) without improving on RK4's error, which
/// is at rounding level well before h = 1 µs for this vehicle.
pub const MAX_SUBSTEPS: u32 = 1024;

/// Largest linear (m/s²) and angular (rad/s²) acceleration a disturbance or the wind may give
/// the vehicle: 10⁵ g, far past any airframe, still far from overflowing a step.
pub const MAX_ACCELERATION: f64 = 1e6;

impl Plant {
    /// A plant for `vehicle` taking `substeps` (1 to [`MAX_SUBSTEPS`]) RK4 steps per call of
    /// [`Plant::step`], with the floor at z = 0, no payload, no disturbance and healthy rotors.
    pub fn new(vehicle: Vehicle, substeps: u32) -> Result<Self, Error> {
        if substeps == 0 {
            return Err(Error::NotPositive {
                field: "substeps",
                value: 0.0,
            });
        }
        if substeps > MAX_SUBSTEPS {
            return Err(Error::OutOfRange {
                field: "substeps",
                value: f64::from(substeps),
                min: 1.0,
                max: f64::from(MAX_SUBSTEPS),
            });
        }
        let mut p = Self {
            vehicle,
            payload: None,
            ground: true,
            substeps,
            disturbance: Disturbance::default(),
            wind: Disturbance::default(),
            efficiency: [1.0; 4],
            mass: vehicle.mass(),
            inertia: vehicle.inertia(),
            inertia_inv: Matrix3::identity(),
        };
        p.update_body()?;
        Ok(p)
    }

    fn update_body(&mut self) -> Result<(), Error> {
        let (mp, ip) = match self.payload {
            Some(p) => (p.mass(), p.inertia()),
            None => (0.0, Matrix3::zeros()),
        };
        self.mass = self.vehicle.mass() + mp;
        self.inertia = self.vehicle.inertia() + ip;
        self.inertia_inv = self
            .inertia
            .try_inverse()
            .ok_or(Error::NotPositiveDefinite { field: "inertia" })?;
        Ok(())
    }

    /// The vehicle (without payload).
    pub fn vehicle(&self) -> &Vehicle {
        &self.vehicle
    }
    /// The attached payload, if any.
    pub fn payload(&self) -> Option<Payload> {
        self.payload
    }
    /// RK4 sub-steps per call of [`Plant::step`].
    pub fn substeps(&self) -> u32 {
        self.substeps
    }
    /// Whether the floor at z = 0 exists.
    pub fn ground(&self) -> bool {
        self.ground
    }
    /// Mass of vehicle and payload (kg).
    pub fn total_mass(&self) -> f64 {
        self.mass
    }
    /// Inertia of vehicle and payload about the vehicle's centre of mass (kg m²).
    pub fn total_inertia(&self) -> Matrix3<f64> {
        self.inertia
    }
    /// The current external disturbance.
    pub fn disturbance(&self) -> Disturbance {
        self.disturbance
    }
    /// Per-rotor thrust efficiency (1 healthy, 0 lost).
    pub fn rotor_efficiency(&self) -> [f64; 4] {
        self.efficiency
    }

    /// The true value of the design model's parameters for the vehicle as it is now (with
    /// its payload): [cT/M, cT d/Ixx, cT d/Iyy, cQ/Izz] of the total mass and inertia.
    pub fn theta_true(&self) -> [f64; 4] {
        let v = &self.vehicle;
        [
            v.ct() / self.mass,
            v.ct() * v.arm() / self.inertia.m11,
            v.ct() * v.arm() / self.inertia.m22,
            v.cq() / self.inertia.m33,
        ]
    }

    /// Attach (or replace) the payload. The controller is not told.
    pub fn attach(&mut self, payload: Payload) {
        self.payload = Some(payload);
        // vehicle inertia is SPD and a point mass adds a PSD term: the sum stays invertible.
        if self.update_body().is_err() {
            self.payload = None;
            let _ = self.update_body();
        }
    }

    /// Release the payload, if any.
    pub fn release(&mut self) {
        self.payload = None;
        let _ = self.update_body();
    }

    /// Switch the floor at z = 0 on or off.
    pub fn set_ground(&mut self, on: bool) {
        self.ground = on;
    }

    /// Set the external force and torque; every component must be finite, and the
    /// accelerations they give this vehicle (with its payload) at most [`MAX_ACCELERATION`].
    pub fn set_disturbance(&mut self, d: Disturbance) -> Result<(), Error> {
        self.check_load(
            &d,
            [
                "disturbance.force (as this vehicle's acceleration, m/s²)",
                "disturbance.torque (as this vehicle's angular acceleration, rad/s²)",
            ],
        )?;
        self.disturbance = d;
        Ok(())
    }

    /// Set the wind's force and moment (kept apart from [`Plant::set_disturbance`] so that a
    /// wind model and scripted disturbances add up), checked as a disturbance is.
    pub fn set_wind(&mut self, d: Disturbance) -> Result<(), Error> {
        self.check_load(
            &d,
            [
                "wind.force (as this vehicle's acceleration, m/s²)",
                "wind.torque (as this vehicle's angular acceleration, rad/s²)",
            ],
        )?;
        self.wind = d;
        Ok(())
    }

    /// Finite, and within [`MAX_ACCELERATION`] as linear (|F|/m) and angular (|J⁻¹τ|)
    /// acceleration: a finite 1e308 N still overflows the state within a step.
    fn check_load(&self, d: &Disturbance, [force, torque]: [&'static str; 2]) -> Result<(), Error> {
        for v in d.force.iter() {
            finite(force, *v)?;
        }
        for v in d.torque.iter() {
            finite(torque, *v)?;
        }
        let (f, t) = (d.force, d.torque);
        for (field, accel) in [
            (force, f.norm() / self.mass),
            (torque, (self.inertia_inv * t).norm()),
        ] {
            if accel.is_nan() || accel > MAX_ACCELERATION {
                return Err(Error::OutOfRange {
                    field,
                    value: accel,
                    min: 0.0,
                    max: MAX_ACCELERATION,
                });
            }
        }
        Ok(())
    }

    /// Set each rotor's thrust efficiency, in [0, 1] (a rotor fault scales its thrust and torque).
    pub fn set_rotor_efficiency(&mut self, e: [f64; 4]) -> Result<(), Error> {
        for v in e {
            finite("rotor_efficiency", v)?;
            if !(0.0..=1.0).contains(&v) {
                return Err(Error::OutOfRange {
                    field: "rotor_efficiency",
                    value: v,
                    min: 0.0,
                    max: 1.0,
                });
            }
        }
        self.efficiency = e;
        Ok(())
    }

    /// Rotor thrust and torque for commands `w` (clipped to [0, 1]).
    pub fn rotor_wrench(&self, w: &Commands) -> Result<Wrench, Error> {
        let w = clip_commands(w)?;
        Ok(wrench(&self.vehicle, &w.map(|x| x * x), &self.efficiency))
    }

    /// The airborne vector field ṡ = f(s, w): eqs. (3)–(4) with the full inertia and
    /// ω × Iω, Euler rates by the inverse of eq. (9). The floor is not part of it: it is a
    /// constraint that [`Plant::step`] applies.
    pub fn derivative(&self, s: &State, w: &Commands) -> Result<State, Error> {
        check_state(s)?;
        let wr = self.rotor_wrench(w)?;
        Ok(self.field(s, &wr))
    }

    fn field(&self, s: &State, wr: &Wrench) -> State {
        let (sf, cf) = sin_cos(s[PHI]);
        let (st, ct) = sin_cos(s[THETA]);
        let (sp, cp) = sin_cos(s[PSI]);
        let g = self.vehicle.g();
        // Third column of R (thrust direction) and third row of R (Rᵀ e3).
        let col3 = Vector3::new(st * cp + sf * ct * sp, st * sp - sf * ct * cp, cf * ct);
        let row3 = Vector3::new(-cf * st, sf, cf * ct);
        let inv_m = 1.0 / self.mass;
        let a = col3 * (wr.thrust * inv_m) + (self.disturbance.force + self.wind.force) * inv_m;
        let w = Vector3::new(s[P], s[Q], s[R]);
        let mut tau = wr.torque + self.disturbance.torque + self.wind.torque;
        if let Some(p) = &self.payload {
            tau += p.weight_moment(row3, g);
        }
        let w_dot = self.inertia_inv * (tau - w.cross(&(self.inertia * w)));
        let phi_dot = ct * w.x + st * w.z;
        let psi_dot = (-st * w.x + ct * w.z) / cf;
        let theta_dot = w.y - sf * psi_dot;
        [
            s[VX],
            s[VY],
            s[VZ],
            a.x,
            a.y,
            a.z - g,
            phi_dot,
            theta_dot,
            psi_dot,
            w_dot.x,
            w_dot.y,
            w_dot.z,
        ]
    }

    /// Advance the state by dt (s) with the commands held: `substeps` RK4 steps of dt/substeps.
    ///
    /// Commands outside [0, 1] are clipped; a non-finite command or state, or dt ≤ 0, is an
    /// error, and so is a state that overflows in the step. With the floor on: a vehicle resting on it (z ≤ 0, vz ≤ 0) whose vertical force
    /// does not exceed its weight stays level at rest (ψ and x, y kept); a step that ends below
    /// the floor ends in an inelastic touchdown at z = 0 with velocity, roll, pitch and rates zeroed.
    pub fn step(&self, s: &State, w: &Commands, dt: f64) -> Result<State, Error> {
        check_state(s)?;
        let dt = positive("dt", dt)?;
        let wr = self.rotor_wrench(w)?;
        let next = self.step_with(s, &wr, dt);
        // Finite but absurd states (|x| ~ 1e308) can overflow within the step.
        check_state(&next)?;
        Ok(next)
    }

    /// [`Plant::step`] for an already computed rotor wrench and a validated dt.
    pub(crate) fn step_with(&self, s: &State, wr: &Wrench, dt: f64) -> State {
        let h = dt / self.substeps as f64;
        let lift = wr.thrust + self.disturbance.force.z + self.wind.force.z;
        let weight = self.mass * self.vehicle.g();
        let mut x = *s;
        for _ in 0..self.substeps {
            if self.ground && x[Z] <= 0.0 && x[VZ] <= 0.0 && lift <= weight {
                x = at_rest(&x);
                continue;
            }
            x = rk4::rk4_step(|y| self.field(y, wr), &x, h);
            if self.ground && x[Z] < 0.0 {
                x = at_rest(&x);
            }
        }
        x
    }
}

/// The vehicle sitting level on the floor: z = 0, no velocity, no roll, pitch or rates.
fn at_rest(s: &State) -> State {
    let mut r = [0.0; 12];
    r[X] = s[X];
    r[Y] = s[Y];
    r[PSI] = s[PSI];
    r
}

fn check_state(s: &State) -> Result<(), Error> {
    for v in s {
        finite("state", *v)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests;
