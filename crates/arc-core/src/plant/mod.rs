//! The plant: the nonlinear rigid-body quadrotor the controllers fly in (eqs. 2–5, 9–12), with a
//! payload that can be attached and released at run time, a level floor (the plane
//! z = −floor_depth, the vehicle resting on it with its centre of mass at z = 0), optional
//! external force and torque, and fixed-step RK4 with the rotor commands held over a step.
//!
//! The controller is never told about the payload: it sees only measurements.

pub mod actuator;
pub mod aero;
pub mod cable;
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
use aero::{Aero, GroundEffectConfig};
use cable::{Cable, Load, LoadSample};
use payload::Payload;
use rotors::{clip_commands, wrench, Wrench};

/// What of the vehicle is held still while it flies: for tests and studies of the load alone.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Hold {
    /// Nothing: the vehicle flies.
    #[default]
    Free,
    /// Attitude and body rates held; the vehicle translates.
    Attitude,
    /// The whole vehicle held where it is (a load swinging under a fixed point).
    Still,
}

/// The floor plane lies this far (m) below the vehicle's resting centre of mass (z = 0) by
/// default: the QBall2's centre of mass above its feet, the paper experiment's `floor_depth`.
///
/// There is one floor: the plane z = −floor_depth. The vehicle stands on it with its centre of
/// mass `floor_depth` above it (at z = 0, its resting height); a load on a cable rests on it;
/// ground effect measures the rotor plane's height from it. With the floor off there is none.
pub const DEFAULT_FLOOR_DEPTH: f64 = 0.15;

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
    load: Option<Load>,
    floor_depth: f64,
    hold: Hold,
    ground: bool,
    substeps: u32,
    disturbance: Disturbance,
    wind: Disturbance,
    efficiency: [f64; 4],
    aero: Aero,
    // `aero.any()`, kept so that the paper's step tests one flag (the two Options cost it 45
    // instructions a call).
    air_on: bool,
    // The wind's velocity (m/s, inertial) that the drag of the vehicle and the load is taken
    // against, held over a control period like the wind's force.
    air: Vector3<f64>,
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
    /// [`Plant::step`], with the floor on (the vehicle resting at z = 0, [`DEFAULT_FLOOR_DEPTH`]
    /// above it), no payload, no disturbance, healthy rotors and no ground effect or drag.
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
            load: None,
            floor_depth: DEFAULT_FLOOR_DEPTH,
            hold: Hold::Free,
            ground: true,
            substeps,
            disturbance: Disturbance::default(),
            wind: Disturbance::default(),
            efficiency: [1.0; 4],
            aero: Aero::default(),
            air_on: false,
            air: Vector3::zeros(),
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
    /// Whether the floor exists.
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
    /// its payload): [k1/M, k2/Ixx, k3/Iyy, k4/Izz] of the total mass and inertia, k the
    /// allocation's scale ([cT/M, cT d/Ixx, cT d/Iyy, cQ/Izz] for the plus layout).
    pub fn theta_true(&self) -> [f64; 4] {
        let [k1, k2, k3, k4] = self.vehicle.allocation().scale();
        [
            k1 / self.mass,
            k2 / self.inertia.m11,
            k3 / self.inertia.m22,
            k4 / self.inertia.m33,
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

    /// Release the payload, if any, and cut the cable, if any: the load leaves the
    /// simulation. With nothing attached, nothing happens.
    pub fn release(&mut self) {
        self.payload = None;
        self.load = None;
        let _ = self.update_body();
    }

    /// The load on the cable, if one hangs.
    pub fn load(&self) -> Option<Load> {
        self.load
    }

    /// Height of the floor the load rests on (m): z = −floor_depth with the floor on, none
    /// (−∞) without it.
    pub fn load_floor(&self) -> f64 {
        if self.ground {
            -self.floor_depth
        } else {
            f64::NEG_INFINITY
        }
    }

    /// Depth (m) of the floor plane below the vehicle's resting centre of mass.
    pub fn floor_depth(&self) -> f64 {
        self.floor_depth
    }

    /// Height of the floor plane (m): −floor_depth with the floor on, −∞ without it. The
    /// vehicle's contact, the load's and ground effect all take this one plane.
    pub fn floor_height(&self) -> f64 {
        self.load_floor()
    }

    /// What of the air is modelled (ground effect, drag).
    pub fn aero(&self) -> Aero {
        self.aero
    }

    /// Model ground effect and drag (each None: off, the paper's plant). Validated; ground
    /// effect needs every rotor's radius ([`GroundEffectConfig::check_rotors`]).
    pub fn set_aero(&mut self, aero: Aero) -> Result<(), Error> {
        aero.validate()?;
        if aero.ground_effect.is_some() {
            GroundEffectConfig::check_rotors(self.vehicle.rotors())?;
        }
        self.aero = aero;
        self.air_on = aero.any();
        Ok(())
    }

    /// The wind's velocity (m/s, inertial) the drag is taken against.
    pub fn air_velocity(&self) -> [f64; 3] {
        [self.air.x, self.air.y, self.air.z]
    }

    /// Set the wind's velocity (m/s, inertial, each finite) that the vehicle's drag and the
    /// load's are taken against (the simulator sets it every control period from its wind).
    pub fn set_air_velocity(&mut self, v: [f64; 3]) -> Result<(), Error> {
        for c in v {
            finite("air velocity", c)?;
        }
        self.air = Vector3::from(v);
        Ok(())
    }

    /// Set the floor plane `depth` m (≥ 0, finite) below the vehicle's resting centre of mass:
    /// the vehicle rests with its centre of mass at z = 0, a load rests at z = −depth.
    pub fn set_floor_depth(&mut self, depth: f64) -> Result<(), Error> {
        self.floor_depth = crate::error::non_negative("floor_depth", depth)?;
        Ok(())
    }

    /// What of the vehicle is held still.
    pub fn hold(&self) -> Hold {
        self.hold
    }

    /// Hold the vehicle's attitude or all of it (tests and studies of the load alone).
    pub fn set_hold(&mut self, hold: Hold) {
        self.hold = hold;
    }

    /// Where a load would be created for the vehicle at `s`: at `position` if given (it must
    /// not lie below the load's floor), else hanging straight down the cable's length from the
    /// attachment point, or on the floor under it if that is higher. A point farther than
    /// the cable's length from the attachment point is brought in along the line to that
    /// length (the cable just taut, no stretch), so an attachment never starts with a jerk.
    pub fn load_position(
        &self,
        cable: &Cable,
        s: &State,
        position: Option<[f64; 3]>,
    ) -> Result<[f64; 3], Error> {
        let floor = self.load_floor();
        let rot = crate::kinematics::rotation(s[PHI], s[THETA], s[PSI]);
        let pa = Vector3::new(s[X], s[Y], s[Z]) + rot * cable.attachment_vec();
        let p = match position {
            Some(p) => {
                for v in p {
                    finite("cable position", v)?;
                }
                if p[2] < floor {
                    return Err(Error::OutOfRange {
                        field: "cable position z (below the floor at -floor_depth)",
                        value: p[2],
                        min: floor,
                        max: f64::INFINITY,
                    });
                }
                Vector3::from(p)
            }
            None => {
                let z = pa.z - cable.length();
                Vector3::new(pa.x, pa.y, if z < floor { floor } else { z })
            }
        };
        let d = p - pa;
        let len = d.norm();
        let p = if len > cable.length() {
            pa + d * (cable.length() / len)
        } else {
            p
        };
        let out = [p.x, p.y, p.z];
        for v in out {
            finite("cable position", v)?;
        }
        Ok(out)
    }

    /// Hang a load on a cable (replacing any), at rest at [`Plant::load_position`] for the
    /// vehicle at `s`. The controller is not told.
    pub fn attach_cable(
        &mut self,
        cable: Cable,
        s: &State,
        position: Option<[f64; 3]>,
    ) -> Result<(), Error> {
        let position = self.load_position(&cable, s, position)?;
        self.set_load(Load {
            cable,
            position,
            velocity: [0.0; 3],
        })
    }

    /// Set the load's whole state (finite; not below the floor).
    pub fn set_load(&mut self, load: Load) -> Result<(), Error> {
        for v in load.position.iter().chain(&load.velocity) {
            finite("load state", *v)?;
        }
        if load.position[2] < self.load_floor() {
            return Err(Error::OutOfRange {
                field: "load position z (below the floor at -floor_depth)",
                value: load.position[2],
                min: self.load_floor(),
                max: f64::INFINITY,
            });
        }
        self.load = Some(load);
        Ok(())
    }

    /// 1/μ bound across the cable: 1/m_l + 1/M + |r_a|² ‖J⁻¹‖_F (the vehicle's inverse
    /// mass at the attachment point in any direction, bounded by the Frobenius norm).
    fn cable_inv_mass(&self, cable: &Cable) -> f64 {
        let r = cable.attachment_vec();
        1.0 / cable.mass() + 1.0 / self.mass + r.dot(&r) * self.inertia_inv.norm()
    }

    /// RK4 sub-steps one call of [`Plant::step`] over `dt` takes: the plant's own, or more as
    /// the cable's stiffness asks ([`Cable::substeps`]); an error when the cable would need
    /// more than [`cable::MAX_CABLE_SUBSTEPS`].
    pub fn substeps_for(&self, dt: f64) -> Result<u32, Error> {
        match &self.load {
            Some(l) => self.cable_substeps(&l.cable, dt),
            None => Ok(self.substeps),
        }
    }

    /// [`Plant::substeps_for`] with `cable` hung.
    pub fn cable_substeps(&self, cable: &Cable, dt: f64) -> Result<u32, Error> {
        let n = cable.substeps(dt, self.cable_inv_mass(cable))?;
        Ok(if n > self.substeps { n } else { self.substeps })
    }

    /// The load's position, the cable's tension and the swing angle for the vehicle at `s`
    /// ([`LoadSample::NONE`] without a load).
    pub fn load_sample(&self, s: &State) -> LoadSample {
        match &self.load {
            Some(l) => {
                let x = ext(s, l);
                let rot = rotation_of(&trig(s));
                let (t, _) = self.cable_force_rot(&x, &l.cable, &rot);
                let pa = Vector3::new(s[X], s[Y], s[Z]) + rot * l.cable.attachment_vec();
                let d = Vector3::from(l.position) - pa;
                let horiz = crate::math::sqrt(d.x * d.x + d.y * d.y);
                LoadSample {
                    position: l.position,
                    tension: t,
                    swing: crate::math::atan2(horiz, -d.z),
                }
            }
            None => LoadSample::NONE,
        }
    }

    /// Switch the floor on or off.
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
        let wc = clip_commands(w)?;
        let wr = self.rotor_wrench(&wc)?;
        Ok(match &self.load {
            Some(l) => {
                let cable = l.cable;
                let x = ext(s, l);
                vehicle_part(&self.field_ext(&x, &wr, &wc, Some(&cable), false, LoadMode::Free))
            }
            None if self.air_on => vehicle_part(&self.field_ext(
                &ext_vehicle(s),
                &wr,
                &wc,
                None,
                false,
                LoadMode::Free,
            )),
            None => self.field(s, &wr),
        })
    }

    fn field(&self, s: &State, wr: &Wrench) -> State {
        self.field_trig(s, wr, &trig(s))
    }

    /// [`Plant::field`] with the sines and cosines of the Euler angles already taken.
    fn field_trig(&self, s: &State, wr: &Wrench, t: &Trig) -> State {
        let [(sf, cf), (st, ct), (sp, cp)] = *t;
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
    ///
    /// With a load on a cable, the vehicle held, or ground effect or drag modelled, this is
    /// [`Plant::advance`] on a copy: the load moves with the vehicle over the step, but this
    /// plant's load stays where it was.
    pub fn step(&self, s: &State, w: &Commands, dt: f64) -> Result<State, Error> {
        if self.air_on || self.load.is_some() || self.hold != Hold::Free {
            return self.advance_copy(s, w, dt);
        }
        check_state(s)?;
        let dt = positive("dt", dt)?;
        let wr = self.rotor_wrench(w)?;
        let next = self.step_with(s, &wr, dt);
        // Finite but absurd states (|x| ~ 1e308) can overflow within the step.
        check_state(&next)?;
        Ok(next)
    }

    /// [`Plant::advance`] on a copy, kept out of [`Plant::step`]'s body so that the paper's
    /// path does not pay for the extended one's frame.
    #[inline(never)]
    fn advance_copy(&self, s: &State, w: &Commands, dt: f64) -> Result<State, Error> {
        let mut p = *self;
        p.advance(s, w, dt)
    }

    /// Advance the vehicle from `s` and the load this plant carries by dt (s) with the
    /// commands held, and keep the load's new state: [`Plant::step`] for a plant that
    /// carries a load on a cable (without one the two are the same, bit for bit).
    ///
    /// Both move in the same RK4 sub-steps, as many as [`Plant::substeps_for`] says. With
    /// the floor on, a load on it (z_l ≤ −floor_depth, v_lz ≤ 0) stays on it until the
    /// tension's vertical part (and its drag's) exceeds its weight. On it, Coulomb friction
    /// acts (μ = [`Cable::friction`], N = m_l g less the pull's vertical part): a load at rest
    /// stays at rest while the horizontal pull is at most μN; past that, or while it moves,
    /// it slides against μN, and a sliding load whose velocity friction reverses within a
    /// sub-step stops there. A load that reaches the floor lands inelastically along the
    /// normal and slides on. The vehicle's floor rule is [`Plant::step`]'s, with the
    /// tension's vertical part in its vertical force (and ground effect's thrust at its
    /// resting height). Every mode is decided at the start of each sub-step (no
    /// regularisation: docs/derivation.md §20). On an error nothing changes.
    ///
    /// Ground effect and drag ([`Plant::set_aero`]) are taken here too: a plant that models
    /// either always steps this way.
    pub fn advance(&mut self, s: &State, w: &Commands, dt: f64) -> Result<State, Error> {
        if self.load.is_none() && self.hold == Hold::Free && !self.air_on {
            return self.step(s, w, dt);
        }
        check_state(s)?;
        let dt = positive("dt", dt)?;
        let wc = clip_commands(w)?;
        let wr = self.rotor_wrench(&wc)?;
        let n = self.substeps_for(dt)?;
        let x = self.step_ext(s, &wr, &wc, dt, n);
        let next = vehicle_part(&x);
        check_state(&next)?;
        if let Some(l) = &mut self.load {
            if !crate::math::all_finite(&x[LX..]) {
                return Err(Error::NotFinite {
                    field: "load state",
                    value: f64::NAN,
                });
            }
            l.position.copy_from_slice(&x[LX..LV]);
            l.velocity.copy_from_slice(&x[LV..]);
        }
        Ok(next)
    }

    /// Tension and the unit vector from the attachment point to the load, for the extended
    /// state `x`.
    fn cable_force(&self, x: &Ext, c: &Cable) -> (f64, Vector3<f64>) {
        self.cable_force_rot(x, c, &rotation_of(&trig(&vehicle_part(x))))
    }

    /// [`Plant::cable_force`] with the rotation already built.
    fn cable_force_rot(&self, x: &Ext, c: &Cable, rot: &Matrix3<f64>) -> (f64, Vector3<f64>) {
        let ra = c.attachment_vec();
        let w = Vector3::new(x[P], x[Q], x[R]);
        let pa = Vector3::new(x[X], x[Y], x[Z]) + rot * ra;
        let va = Vector3::new(x[VX], x[VY], x[VZ]) + rot * w.cross(&ra);
        let pl = Vector3::new(x[LX], x[LX + 1], x[LX + 2]);
        let vl = Vector3::new(x[LV], x[LV + 1], x[LV + 2]);
        c.tension(pa, va, pl, vl)
    }

    /// The vehicle-plus-load vector field: the vehicle's [`Plant::field`] with the tension's
    /// force T n and moment r_a × Rᵀ(T n), ground effect's thrust and drag's wrench if
    /// modelled; the load's m_l v̇_l = −T n + D_l − m_l g e3 in the air, with kinetic friction
    /// −μ N u in the floor's plane while it slides (N = m_l g − (−T n + D_l)_z); a part at rest
    /// (or held) has a zero derivative. `w` are the clipped rotor speeds (for the H-force).
    fn field_ext(
        &self,
        x: &Ext,
        wr: &Wrench,
        w: &Commands,
        cable: Option<&Cable>,
        vehicle_rests: bool,
        load: LoadMode,
    ) -> Ext {
        let mut out = [0.0; 18];
        let s = vehicle_part(x);
        let tr = trig(&s);
        let rot = rotation_of(&tr);
        let (t, n) = match cable {
            Some(c) => self.cable_force_rot(x, c, &rot),
            None => (0.0, Vector3::zeros()),
        };
        if !vehicle_rests && self.hold != Hold::Still {
            let scaled;
            let wr = match (&self.aero.ground_effect, self.ground) {
                (Some(ge), true) => {
                    // Each hub's height above the floor: z + floor_depth + (R r_i)_z.
                    let [(sf, cf), (st, ct), _] = tr;
                    let row3 = [-cf * st, sf, cf * ct];
                    scaled = self.in_ground_effect(ge, wr, w, s[Z] + self.floor_depth, row3);
                    &scaled
                }
                _ => wr,
            };
            let mut d = self.field_trig(&s, wr, &tr);
            if let Some(dc) = &self.aero.drag {
                let v = Vector3::new(s[VX], s[VY], s[VZ]);
                let om = Vector3::new(s[P], s[Q], s[R]);
                let arms = aero::rotor_arms(self.vehicle.rotors());
                let (fb, mb) = dc.wrench(rot.transpose() * (v - self.air), om, w, &arms);
                let f = rot * fb * (1.0 / self.mass);
                let wd = self.inertia_inv * mb;
                d[VX] += f.x;
                d[VY] += f.y;
                d[VZ] += f.z;
                d[P] += wd.x;
                d[Q] += wd.y;
                d[R] += wd.z;
            }
            if let (Some(c), true) = (cable, t > 0.0) {
                let f = n * t;
                let wd = self.inertia_inv * c.attachment_vec().cross(&(rot.transpose() * f));
                let inv_m = 1.0 / self.mass;
                d[VX] += f.x * inv_m;
                d[VY] += f.y * inv_m;
                d[VZ] += f.z * inv_m;
                d[P] += wd.x;
                d[Q] += wd.y;
                d[R] += wd.z;
            }
            if self.hold == Hold::Attitude {
                for v in d.iter_mut().skip(PHI) {
                    *v = 0.0;
                }
            }
            out[..LX].copy_from_slice(&d);
        }
        if let Some(c) = cable {
            if load == LoadMode::Stuck {
                return out;
            }
            let mut a = n * (-t / c.mass());
            if c.has_drag() {
                let vl = Vector3::new(x[LV], x[LV + 1], x[LV + 2]);
                a += c.drag(vl - self.air) * (1.0 / c.mass());
            }
            let g = self.vehicle.g();
            out[LX] = x[LV];
            out[LX + 1] = x[LV + 1];
            match load {
                LoadMode::Sliding(u) => {
                    // N/m = g − a_z (the non-gravity acceleration's vertical part); ≥ 0 while
                    // it rests, which the mode was chosen for at the sub-step's start.
                    let normal = crate::math::max(g - a.z, 0.0);
                    let f = c.friction() * normal;
                    out[LV] = a.x - f * u[0];
                    out[LV + 1] = a.y - f * u[1];
                }
                _ => {
                    out[LX + 2] = x[LV + 2];
                    out[LV] = a.x;
                    out[LV + 1] = a.y;
                    out[LV + 2] = a.z - g;
                }
            }
        }
        out
    }

    /// The non-gravity acceleration of the load (tension and drag, m/s²) for the extended
    /// state `x`.
    fn load_accel(&self, x: &Ext, c: &Cable) -> Vector3<f64> {
        let (t, n) = self.cable_force(x, c);
        let mut a = n * (-t / c.mass());
        if c.has_drag() {
            let vl = Vector3::new(x[LV], x[LV + 1], x[LV + 2]);
            a += c.drag(vl - self.air) * (1.0 / c.mass());
        }
        a
    }

    /// The load's mode over the next sub-step, for the extended state `x` (the load's
    /// vertical rest applied to `x` when it rests): in the air; on the floor and held by
    /// static friction (|F_h| ≤ μN and not sliding); or sliding, friction along −u with u the
    /// sliding direction, or the pull's when it starts from rest.
    fn load_mode(&self, x: &mut Ext, c: &Cable, floor: f64) -> LoadMode {
        if !(x[LX + 2] <= floor && x[LV + 2] <= 0.0) {
            return LoadMode::Free;
        }
        let g = self.vehicle.g();
        let a = self.load_accel(x, c);
        if a.z > g {
            return LoadMode::Free;
        }
        x[LX + 2] = floor;
        x[LV + 2] = 0.0;
        let (vx, vy) = (x[LV], x[LV + 1]);
        let speed = crate::math::sqrt(vx * vx + vy * vy);
        let pull = crate::math::sqrt(a.x * a.x + a.y * a.y);
        if speed == 0.0 && pull <= c.friction() * (g - a.z) {
            rest_load(x, floor);
            return LoadMode::Stuck;
        }
        if speed > 0.0 {
            LoadMode::Sliding([vx / speed, vy / speed])
        } else {
            LoadMode::Sliding([a.x / pull, a.y / pull])
        }
    }

    /// The rotors' wrench `wr` (for the clipped speeds `w`) with each rotor's thrust scaled by
    /// its ground-effect ratio, its hub `base + row3 · r_i` above the floor
    /// ([`GroundEffectConfig::ratios`]); the reaction torques (yaw) are not scaled.
    fn in_ground_effect(
        &self,
        ge: &GroundEffectConfig,
        wr: &Wrench,
        w: &Commands,
        base: f64,
        row3: [f64; 3],
    ) -> Wrench {
        let k = ge.ratios(self.vehicle.rotors(), base, row3);
        let w2k = [
            w[0] * w[0] * k[0],
            w[1] * w[1] * k[1],
            w[2] * w[2] * k[2],
            w[3] * w[3] * k[3],
        ];
        let g = wrench(&self.vehicle, &w2k, &self.efficiency);
        Wrench {
            thrust: g.thrust,
            torque: Vector3::new(g.torque.x, g.torque.y, wr.torque.z),
        }
    }

    /// `n` RK4 sub-steps of the vehicle and the load over dt, with the floor rules.
    fn step_ext(&self, s: &State, wr: &Wrench, w: &Commands, dt: f64, n: u32) -> Ext {
        let h = dt / n as f64;
        let mut thrust = wr.thrust;
        if let (Some(ge), true) = (&self.aero.ground_effect, self.ground) {
            // Resting level at z = 0: each hub floor_depth + z_i above the floor.
            thrust = self
                .in_ground_effect(ge, wr, w, self.floor_depth, [0.0, 0.0, 1.0])
                .thrust;
        }
        let lift = thrust + self.disturbance.force.z + self.wind.force.z;
        let g = self.vehicle.g();
        let weight = self.mass * g;
        let floor = self.load_floor();
        let cable = self.load.map(|l| l.cable);
        let mut x = match &self.load {
            Some(l) => ext(s, l),
            None => ext_vehicle(s),
        };
        let held = self.hold == Hold::Still;
        for _ in 0..n {
            // The tension's vertical part, taken only when a part may be resting (in flight
            // neither is, and the sines and cosines are not needed).
            let on_floor = !held && self.ground && x[Z] <= 0.0 && x[VZ] <= 0.0;
            let pull = |x: &Ext| match &cable {
                Some(c) => {
                    let (t, nv) = self.cable_force(x, c);
                    t * nv.z
                }
                None => 0.0,
            };
            let vehicle_rests = on_floor && lift + pull(&x) <= weight;
            if vehicle_rests {
                rest_vehicle(&mut x);
            }
            let load = match &cable {
                Some(c) => self.load_mode(&mut x, c, floor),
                None => LoadMode::Free,
            };
            x = rk4::rk4_step(
                |y| self.field_ext(y, wr, w, cable.as_ref(), vehicle_rests, load),
                &x,
                h,
            );
            if !held && self.ground && x[Z] < 0.0 {
                rest_vehicle(&mut x);
            }
            if let LoadMode::Sliding(u) = load {
                // Friction stops a sliding load; it never drives it back.
                if x[LV] * u[0] + x[LV + 1] * u[1] <= 0.0 {
                    x[LV] = 0.0;
                    x[LV + 1] = 0.0;
                }
            }
            if cable.is_some() && x[LX + 2] < floor {
                // Touchdown: inelastic along the normal; it slides on with its horizontal
                // velocity, friction acting from the next sub-step.
                x[LX + 2] = floor;
                x[LV + 2] = 0.0;
            }
        }
        x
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

/// What the load does over one sub-step (decided at its start).
#[derive(Debug, Clone, Copy, PartialEq)]
enum LoadMode {
    /// In the air, or hanging.
    Free,
    /// On the floor, held by static friction.
    Stuck,
    /// On the floor, sliding; kinetic friction along minus this unit vector (x, y).
    Sliding([f64; 2]),
}

/// (sin, cos) of φ, θ, ψ.
type Trig = [(f64, f64); 3];

fn trig(s: &State) -> Trig {
    [sin_cos(s[PHI]), sin_cos(s[THETA]), sin_cos(s[PSI])]
}

/// R = Rz(ψ) Rx(φ) Ry(θ) from [`trig`].
fn rotation_of(t: &Trig) -> Matrix3<f64> {
    crate::kinematics::rotation_of(*t)
}

/// The extended state of the vehicle and a load: the vehicle's 12 numbers, then the load's
/// position (from index [`LX`]) and velocity (from [`LV`]).
type Ext = [f64; 18];
/// Index of the load's x in [`Ext`].
const LX: usize = 12;
/// Index of the load's vx in [`Ext`].
const LV: usize = 15;

fn ext(s: &State, l: &Load) -> Ext {
    let mut x = ext_vehicle(s);
    x[LX..LV].copy_from_slice(&l.position);
    x[LV..].copy_from_slice(&l.velocity);
    x
}

/// The vehicle's state in an extended one (the load's part zero).
fn ext_vehicle(s: &State) -> Ext {
    let mut x = [0.0; 18];
    x[..LX].copy_from_slice(s);
    x
}

/// The vehicle's part of an extended state.
fn vehicle_part(x: &Ext) -> State {
    let mut s = [0.0; 12];
    s.copy_from_slice(&x[..LX]);
    s
}

/// [`at_rest`] on the vehicle's part of an extended state.
fn rest_vehicle(x: &mut Ext) {
    let (xx, y, psi) = (x[X], x[Y], x[PSI]);
    for v in x.iter_mut().take(12) {
        *v = 0.0;
    }
    x[X] = xx;
    x[Y] = y;
    x[PSI] = psi;
}

/// The load at rest on the floor.
fn rest_load(x: &mut Ext, floor: f64) {
    x[LX + 2] = floor;
    for v in x.iter_mut().skip(LV) {
        *v = 0.0;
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
