//! Exported: the plant and the reference, for software-in-the-loop tests.

use super::*;

/// A plant for `vehicle` (validated) taking `substeps` (1 to 1024) RK4 steps per `arc_plant_step`,
/// with the floor at z = 0, no payload, no disturbance and healthy rotors, in the caller's block
/// (`arc_plant_size()` bytes aligned to `arc_plant_align()`); its handle goes to `*out`.
///
/// # Safety
/// As for `arc_controller_init`, with `vehicle` null or readable.
#[no_mangle]
pub unsafe extern "C" fn arc_plant_init(
    mem: *mut c_void,
    mem_size: usize,
    vehicle: *const ArcVehicle,
    substeps: u32,
    out: *mut *mut ArcPlant,
) -> i32 {
    // SAFETY: the caller's contract.
    code((|| unsafe {
        let v = read_in(vehicle)?.to_core()?;
        let p = Plant::new(v, substeps).map_err(invalid);
        init_slot(mem, mem_size, MAGIC_PLANT, p, out)
    })())
}

/// Attach (or replace) a point-mass payload of `mass` kg (≥ 0) at body offset
/// (`offset_x`, `offset_y`, `offset_z`) m from the vehicle's centre of mass.
///
/// # Safety
/// `p` is null or a handle from `arc_plant_init`, not used by another thread meanwhile.
#[no_mangle]
pub unsafe extern "C" fn arc_plant_attach_payload(
    p: *mut ArcPlant,
    mass: f64,
    offset_x: f64,
    offset_y: f64,
    offset_z: f64,
) -> i32 {
    // SAFETY: the caller's contract.
    code((|| unsafe {
        let plant = slot::<Plant, _>(p, MAGIC_PLANT)?;
        let payload = Payload::new(mass, [offset_x, offset_y, offset_z]).map_err(invalid)?;
        plant.attach(payload);
        Ok(ARC_OK)
    })())
}

/// Release the payload, if any.
///
/// # Safety
/// As for `arc_plant_attach_payload`.
#[no_mangle]
pub unsafe extern "C" fn arc_plant_release_payload(p: *mut ArcPlant) -> i32 {
    // SAFETY: the caller's contract.
    code((|| unsafe {
        slot::<Plant, _>(p, MAGIC_PLANT)?.release();
        Ok(ARC_OK)
    })())
}

/// The default cable: the paper experiment's 0.4 kg object on 0.6 m of 1 mm nylon line
/// (k = 3·10³ N/m, c = 3 N s/m) tied at the centre of mass, the accuracy rule |λ|·h ≤ 0.1
/// (docs/derivation.md §3.1), the load's friction μ = 0.5 on the floor and no drag (C_d = 1,
/// A = 0; §20).
///
/// # Safety
/// `out` null or writable.
#[no_mangle]
pub unsafe extern "C" fn arc_cable_default(out: *mut ArcCable) -> i32 {
    // SAFETY: the caller's contract.
    code((|| unsafe {
        check(out.cast_const())?;
        out.write(ArcCable {
            mass: 0.4,
            attachment: [0.0; 3],
            length: 0.6,
            stiffness: cable::DEFAULT_STIFFNESS,
            damping: cable::DEFAULT_DAMPING,
            omega_h: cable::DEFAULT_OMEGA_H,
            friction: cable::DEFAULT_FRICTION,
            drag_coefficient: cable::DEFAULT_DRAG_COEFFICIENT,
            drag_area: cable::DEFAULT_DRAG_AREA,
        });
        Ok(ARC_OK)
    })())
}

/// Hang a load on a cable (replacing any load on a cable) for the vehicle at `*state`: at rest
/// at `*position` (m, inertial; not below the floor) if that is not null, else straight down
/// the cable's length from the attachment point, or on the floor under it if that is higher;
/// a point farther than the cable's length is brought in along the line to it. `ARC_ERR_INVALID`
/// for a cable out of range (see `ArcCable`), a non-finite state or a position below the floor.
///
/// # Safety
/// `p` as for `arc_plant_attach_payload`; `cable` and `state` null or readable; `position`
/// null or three readable doubles.
#[no_mangle]
pub unsafe extern "C" fn arc_plant_attach_cable(
    p: *mut ArcPlant,
    cable: *const ArcCable,
    state: *const ArcState,
    position: *const f64,
) -> i32 {
    // SAFETY: the caller's contract.
    code((|| unsafe {
        let plant = slot::<Plant, _>(p, MAGIC_PLANT)?;
        let c = read_in(cable)?;
        let s = read_in(state)?;
        let at = if position.is_null() {
            None
        } else {
            Some(read_in(position.cast::<[f64; 3]>())?)
        };
        let cable = Cable::new(c.mass, c.attachment, c.length, c.stiffness, c.damping)
            .and_then(|k| k.with_omega_h(c.omega_h))
            .and_then(|k| k.with_friction(c.friction))
            .and_then(|k| k.with_drag(c.drag_coefficient, c.drag_area))
            .map_err(invalid)?;
        if !arc_core::math::all_finite(&s.s) {
            return Err(ARC_ERR_INVALID);
        }
        // On an error the plant is left as it was.
        plant.attach_cable(cable, &s.s, at).map_err(invalid)?;
        Ok(ARC_OK)
    })())
}

/// The load on the cable for the vehicle at `*state` (its tension and swing depend on where the
/// vehicle is): `attached` 0 and NaN throughout if none hangs.
///
/// # Safety
/// `p` as for `arc_plant_attach_payload`; `state` null or readable; `out` null or writable.
#[no_mangle]
pub unsafe extern "C" fn arc_plant_load(
    p: *mut ArcPlant,
    state: *const ArcState,
    out: *mut ArcLoad,
) -> i32 {
    // SAFETY: the caller's contract.
    code((|| unsafe {
        let plant = slot::<Plant, _>(p, MAGIC_PLANT)?;
        let s = read_in(state)?;
        check(out.cast_const())?;
        if !arc_core::math::all_finite(&s.s) {
            return Err(ARC_ERR_INVALID);
        }
        let sample = plant.load_sample(&s.s);
        out.write(match plant.load() {
            Some(l) => ArcLoad {
                position: l.position,
                velocity: l.velocity,
                tension: sample.tension,
                swing: sample.swing,
                attached: 1,
                reserved: 0,
            },
            None => ArcLoad {
                position: [f64::NAN; 3],
                velocity: [f64::NAN; 3],
                tension: f64::NAN,
                swing: f64::NAN,
                attached: 0,
                reserved: 0,
            },
        });
        Ok(ARC_OK)
    })())
}

/// The defaults of the plant's ground effect (the QBall2's 10-inch rotors, R = 0.127 m, clipped
/// at half a radius above the floor; docs/derivation.md §20).
///
/// # Safety
/// `out` null or writable.
#[no_mangle]
pub unsafe extern "C" fn arc_ground_effect_default(out: *mut ArcGroundEffect) -> i32 {
    // SAFETY: the caller's contract.
    code((|| unsafe {
        check(out.cast_const())?;
        out.write(ArcGroundEffect::from_core(&GroundEffectConfig::default()));
        Ok(ARC_OK)
    })())
}

/// Defaults of the plant's drag (RotorPy's Hummingbird coefficients for normalised rotor
/// speeds; docs/derivation.md §20).
///
/// # Safety
/// `out` null or writable.
#[no_mangle]
pub unsafe extern "C" fn arc_drag_default(out: *mut ArcDrag) -> i32 {
    // SAFETY: the caller's contract.
    code((|| unsafe {
        check(out.cast_const())?;
        out.write(ArcDrag::from_core(&DragConfig::default()));
        Ok(ARC_OK)
    })())
}

/// Model ground effect (`ground_effect` not null) and drag (`drag` not null) in the plant, or
/// not (null: off, the paper's plant, the default). Validated, and ground effect needs every
/// rotor's radius > 0 in the plant's vehicle (`ArcRotor.radius`): `ARC_ERR_INVALID` names no
/// field but changes nothing.
///
/// # Safety
/// `p` as for `arc_plant_attach_payload`; `ground_effect` and `drag` null or readable.
#[no_mangle]
pub unsafe extern "C" fn arc_plant_set_air(
    p: *mut ArcPlant,
    ground_effect: *const ArcGroundEffect,
    drag: *const ArcDrag,
) -> i32 {
    // SAFETY: the caller's contract.
    code((|| unsafe {
        let plant = slot::<Plant, _>(p, MAGIC_PLANT)?;
        let ge = if ground_effect.is_null() {
            None
        } else {
            Some(read_in(ground_effect)?.to_core())
        };
        let dr = if drag.is_null() {
            None
        } else {
            Some(read_in(drag)?.to_core())
        };
        plant
            .set_aero(Aero {
                ground_effect: ge,
                drag: dr,
            })
            .map_err(invalid)?;
        Ok(ARC_OK)
    })())
}

/// The wind's velocity (m/s, inertial, z up, each finite) that the vehicle's drag and the load's
/// are taken against; zero by default. Hold it over a step, as the simulator does per period.
///
/// # Safety
/// As for `arc_plant_attach_payload`.
#[no_mangle]
pub unsafe extern "C" fn arc_plant_set_air_velocity(
    p: *mut ArcPlant,
    vx: f64,
    vy: f64,
    vz: f64,
) -> i32 {
    // SAFETY: the caller's contract.
    code((|| unsafe {
        slot::<Plant, _>(p, MAGIC_PLANT)?
            .set_air_velocity([vx, vy, vz])
            .map_err(invalid)?;
        Ok(ARC_OK)
    })())
}

/// Put the floor plane `depth` m (finite, ≥ 0) below the vehicle's resting centre of mass
/// (z = 0): a load rests at z = −depth. The default is the QBall2's 0.15 m. `ARC_ERR_INVALID`
/// otherwise, or if a load hanging now would be below the new floor.
///
/// # Safety
/// As for `arc_plant_attach_payload`.
#[no_mangle]
pub unsafe extern "C" fn arc_plant_set_floor_depth(p: *mut ArcPlant, depth: f64) -> i32 {
    // SAFETY: the caller's contract.
    code((|| unsafe {
        let plant = slot::<Plant, _>(p, MAGIC_PLANT)?;
        let mut next = *plant;
        next.set_floor_depth(depth).map_err(invalid)?;
        if let Some(l) = next.load() {
            next.set_load(l).map_err(invalid)?;
        }
        *plant = next;
        Ok(ARC_OK)
    })())
}

/// Advance `*state_in` by `dt` s with the commands `*w` held (clipped to [0, 1]) into
/// `*state_out` (which may be the same struct), and a load on a cable with it (its state is
/// the plant's: `arc_plant_load`); the RK4 sub-steps are the plant's, or more as a cable's
/// stiffness asks. `ARC_ERR_INVALID` for a non-finite state or command, a dt that is not
/// finite and positive, or a cable asking for more sub-steps than the plant allows at that dt;
/// then nothing changes.
///
/// # Safety
/// `p` as for `arc_plant_attach_payload`; `state_in` and `w` null or readable; `state_out`
/// null or writable.
#[no_mangle]
pub unsafe extern "C" fn arc_plant_step(
    p: *mut ArcPlant,
    state_in: *const ArcState,
    w: *const ArcCommands,
    dt: f64,
    state_out: *mut ArcState,
) -> i32 {
    // SAFETY: the caller's contract.
    code((|| unsafe {
        let plant = slot::<Plant, _>(p, MAGIC_PLANT)?;
        let s = read_in(state_in)?;
        let w = read_in(w)?;
        check(state_out.cast_const())?;
        let next = plant.advance(&s.s, &w.w, dt).map_err(invalid)?;
        state_out.write(ArcState { s: next });
        Ok(ARC_OK)
    })())
}

/// The measurement an ideal sensor gives of a plant state.
///
/// # Safety
/// `state` null or readable, `out` null or writable.
#[no_mangle]
pub unsafe extern "C" fn arc_measurement_from_state(
    state: *const ArcState,
    out: *mut ArcMeasurement,
) -> i32 {
    // SAFETY: the caller's contract.
    code((|| unsafe {
        let s = read_in(state)?;
        check(out.cast_const())?;
        let m = Measurement::from_state(&s.s);
        out.write(ArcMeasurement {
            position: m.position,
            velocity: m.velocity,
            euler: m.euler,
            body_rates: m.body_rates,
        });
        Ok(ARC_OK)
    })())
}

/// A reference generator: the four profiles, each through its own 8th-order prefilter of
/// bandwidth `omega` rad/s, sampled every `dt` s (ω·dt ≤ 2), starting at rest at t = 0, in the
/// caller's block (`arc_reference_size()` bytes aligned to `arc_reference_align()`).
///
/// # Safety
/// As for `arc_controller_init`, with `profiles` null or readable.
#[no_mangle]
pub unsafe extern "C" fn arc_reference_init(
    mem: *mut c_void,
    mem_size: usize,
    profiles: *const ArcProfiles,
    omega: f64,
    dt: f64,
    out: *mut *mut ArcReferenceGenerator,
) -> i32 {
    // SAFETY: the caller's contract.
    code((|| unsafe {
        let p = read_in(profiles)?;
        let built = (|| {
            let ps = [
                p.x.to_core()?,
                p.y.to_core()?,
                p.z.to_core()?,
                p.psi.to_core()?,
            ];
            ReferenceGenerator::new(ps, omega, dt).map_err(invalid)
        })();
        init_slot(mem, mem_size, MAGIC_REFERENCE, built, out)
    })())
}

/// The filtered reference at the current sample into `*out`.
///
/// # Safety
/// `r` null or a handle from `arc_reference_init` not used by another thread meanwhile; `out`
/// null or writable.
#[no_mangle]
pub unsafe extern "C" fn arc_reference_sample(
    r: *mut ArcReferenceGenerator,
    out: *mut ArcReference,
) -> i32 {
    // SAFETY: the caller's contract.
    code((|| unsafe {
        let g = slot::<ReferenceGenerator, _>(r, MAGIC_REFERENCE)?;
        check(out.cast_const())?;
        out.write(ArcReference::from_core(&g.sample()));
        Ok(ARC_OK)
    })())
}

/// Advance the reference by one sample (dt).
///
/// # Safety
/// As for `arc_reference_sample`.
#[no_mangle]
pub unsafe extern "C" fn arc_reference_advance(r: *mut ArcReferenceGenerator) -> i32 {
    // SAFETY: the caller's contract.
    code((|| unsafe {
        slot::<ReferenceGenerator, _>(r, MAGIC_REFERENCE)?.advance();
        Ok(ARC_OK)
    })())
}

/// Back to t = 0 with the filters at rest.
///
/// # Safety
/// As for `arc_reference_sample`.
#[no_mangle]
pub unsafe extern "C" fn arc_reference_reset(r: *mut ArcReferenceGenerator) -> i32 {
    // SAFETY: the caller's contract.
    code((|| unsafe {
        slot::<ReferenceGenerator, _>(r, MAGIC_REFERENCE)?.reset();
        Ok(ARC_OK)
    })())
}

/// The time of the current sample (s) into `*out`.
///
/// # Safety
/// As for `arc_reference_sample`.
#[no_mangle]
pub unsafe extern "C" fn arc_reference_time(r: *mut ArcReferenceGenerator, out: *mut f64) -> i32 {
    // SAFETY: the caller's contract.
    code((|| unsafe {
        let g = slot::<ReferenceGenerator, _>(r, MAGIC_REFERENCE)?;
        check(out.cast_const())?;
        out.write(g.time());
        Ok(ARC_OK)
    })())
}
