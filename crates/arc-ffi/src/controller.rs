//! The controller functions behind the `extern "C"` ones, with the same contracts, as Rust-ABI
//! functions: the no-panic proof in crates/arc-nopanic calls these (a call through
//! `extern "C"` cannot unwind by construction, so a proof on it would be empty).

use super::*;

/// See [`arc_controller_init`](super::arc_controller_init).
///
/// # Safety
/// As for `arc_controller_init`.
pub unsafe fn init(
    mem: *mut c_void,
    mem_size: usize,
    config: *const ArcConfig,
    out: *mut *mut ArcController,
) -> i32 {
    // SAFETY: the caller's contract.
    code((|| unsafe {
        let c = read_in(config)?
            .to_core()
            .and_then(|cfg| ctl::ArcController::new(cfg).map_err(invalid));
        init_slot(mem, mem_size, MAGIC_CONTROLLER, c, out)
    })())
}

/// # Safety
/// `c` is null or a handle from `arc_controller_init` not used concurrently.
unsafe fn get<'a>(c: *mut ArcController) -> Res<&'a mut ctl::ArcController> {
    // SAFETY: the caller's contract.
    unsafe { slot(c, MAGIC_CONTROLLER) }
}

/// Change the configuration behind `c` with `f`, then record its new checksum.
///
/// # Safety
/// As for [`get`].
unsafe fn change(
    c: *mut ArcController,
    f: impl FnOnce(&mut ctl::ArcController) -> Res<()>,
) -> Res<i32> {
    // SAFETY: the caller's contract.
    let s = unsafe { sealed_slot::<ctl::ArcController, _>(c, MAGIC_CONTROLLER) }?;
    let r = f(&mut s.value);
    s.reseal();
    r.map(|()| ARC_OK)
}

/// See [`arc_controller_reset`](super::arc_controller_reset).
///
/// # Safety
/// As for `arc_controller_reset`.
pub unsafe fn reset(c: *mut ArcController) -> i32 {
    // SAFETY: the caller's contract.
    code(unsafe { get(c) }.map(|c| {
        c.reset();
        ARC_OK
    }))
}

/// See [`arc_controller_set_gains`](super::arc_controller_set_gains).
///
/// # Safety
/// As for `arc_controller_set_gains`.
pub unsafe fn set_gains(c: *mut ArcController, gains: *const ArcGains) -> i32 {
    // SAFETY: the caller's contract.
    code((|| unsafe {
        get(c)?;
        let g = read_in(gains)?.to_core();
        change(c, |c| c.set_gains(g).map_err(invalid))
    })())
}

/// See [`arc_controller_set_outer_gains`](super::arc_controller_set_outer_gains).
///
/// # Safety
/// As for `arc_controller_set_outer_gains`.
pub unsafe fn set_outer_gains(c: *mut ArcController, outer: *const ArcOuterGains) -> i32 {
    // SAFETY: the caller's contract.
    code((|| unsafe {
        get(c)?;
        let o = read_in(outer)?.to_core();
        change(c, |c| c.set_outer_gains(o).map_err(invalid))
    })())
}

/// See [`arc_controller_set_bounds`](super::arc_controller_set_bounds).
///
/// # Safety
/// As for `arc_controller_set_bounds`.
pub unsafe fn set_bounds(c: *mut ArcController, bounds: *const ArcBounds) -> i32 {
    // SAFETY: the caller's contract.
    code((|| unsafe {
        get(c)?;
        let b = read_in(bounds)?;
        change(c, |c| {
            c.set_bounds(b.theta_min, b.theta_max, b.theta0)
                .map_err(invalid)
        })
    })())
}

/// See [`arc_controller_config`](super::arc_controller_config).
///
/// # Safety
/// As for `arc_controller_config`.
pub unsafe fn config(c: *mut ArcController, out: *mut ArcConfig) -> i32 {
    // SAFETY: the caller's contract.
    code((|| unsafe {
        let c = get(c)?;
        check(out.cast_const())?;
        out.write(ArcConfig::from_core(c.config()));
        Ok(ARC_OK)
    })())
}

/// See [`arc_controller_step`](super::arc_controller_step).
///
/// # Safety
/// As for `arc_controller_step`.
pub unsafe fn step(
    c: *mut ArcController,
    measurement: *const ArcMeasurement,
    reference: *const ArcReference,
    dt: f64,
    out: *mut ArcCommands,
) -> i32 {
    // SAFETY: the caller's contract.
    code((|| unsafe {
        let c = get(c)?;
        let m = read_in(measurement)?.to_core();
        let r = read_in(reference)?.to_core();
        check(out.cast_const())?;
        let w = c.step(&m, &r, dt);
        out.write(ArcCommands { w });
        Ok(if c.status().has(flags::INPUT_REJECTED) {
            ARC_INPUT_REJECTED
        } else {
            ARC_OK
        })
    })())
}

/// See [`arc_controller_status`](super::arc_controller_status).
///
/// # Safety
/// As for `arc_controller_status`.
pub unsafe fn status(c: *mut ArcController, out: *mut ArcStatus) -> i32 {
    // SAFETY: the caller's contract.
    code((|| unsafe {
        let c = get(c)?;
        check(out.cast_const())?;
        out.write(ArcStatus::from_core(c.status()));
        Ok(ARC_OK)
    })())
}
