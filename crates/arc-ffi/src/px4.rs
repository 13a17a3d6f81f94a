//! The PX4-structured baseline's functions behind the `extern "C"` ones, with the same
//! contracts, as Rust-ABI functions (the no-panic proof in crates/arc-nopanic calls these, as it
//! does `controller`'s).

use super::*;

/// See [`arc_px4_init`](super::arc_px4_init).
///
/// # Safety
/// As for `arc_px4_init`.
pub unsafe fn init(
    mem: *mut c_void,
    mem_size: usize,
    config: *const ArcPx4Config,
    out: *mut *mut ArcPx4Controller,
) -> i32 {
    // SAFETY: the caller's contract.
    code((|| unsafe {
        let c = read_in(config)?
            .to_core()
            .and_then(|cfg| ctl::Px4Controller::new(cfg).map_err(invalid));
        init_slot(mem, mem_size, MAGIC_PX4, c, out)
    })())
}

/// # Safety
/// `c` is null or a handle from `arc_px4_init` not used concurrently.
unsafe fn get<'a>(c: *mut ArcPx4Controller) -> Res<&'a mut ctl::Px4Controller> {
    // SAFETY: the caller's contract.
    unsafe { slot(c, MAGIC_PX4) }
}

/// See [`arc_px4_reset`](super::arc_px4_reset).
///
/// # Safety
/// As for `arc_px4_reset`.
pub unsafe fn reset(c: *mut ArcPx4Controller) -> i32 {
    // SAFETY: the caller's contract.
    code(unsafe { get(c) }.map(|c| {
        c.reset();
        ARC_OK
    }))
}

/// See [`arc_px4_config`](super::arc_px4_config).
///
/// # Safety
/// As for `arc_px4_config`.
pub unsafe fn config(c: *mut ArcPx4Controller, out: *mut ArcPx4Config) -> i32 {
    // SAFETY: the caller's contract.
    code((|| unsafe {
        let c = get(c)?;
        check(out.cast_const())?;
        out.write(ArcPx4Config::from_core(c.config()));
        Ok(ARC_OK)
    })())
}

/// See [`arc_px4_step`](super::arc_px4_step).
///
/// # Safety
/// As for `arc_px4_step`.
pub unsafe fn step(
    c: *mut ArcPx4Controller,
    measurement: *const ArcMeasurement,
    accel: *const f64,
    reference: *const ArcReference,
    dt: f64,
    out: *mut ArcCommands,
) -> i32 {
    // SAFETY: the caller's contract.
    code((|| unsafe {
        let c = get(c)?;
        let m = read_in(measurement)?.to_core_with(accel)?;
        let r = read_in(reference)?.to_core();
        check(out.cast_const())?;
        let w = c.step(&m, &r, dt);
        out.write(ArcCommands { w });
        Ok(if c.status().flags & flags::INPUT_REJECTED != 0 {
            ARC_INPUT_REJECTED
        } else {
            ARC_OK
        })
    })())
}

/// See [`arc_px4_status`](super::arc_px4_status).
///
/// # Safety
/// As for `arc_px4_status`.
pub unsafe fn status(c: *mut ArcPx4Controller, out: *mut ArcPx4Status) -> i32 {
    // SAFETY: the caller's contract.
    code((|| unsafe {
        let c = get(c)?;
        check(out.cast_const())?;
        out.write(ArcPx4Status::from_core(c.status()));
        Ok(ARC_OK)
    })())
}
