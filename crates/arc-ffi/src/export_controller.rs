//! Exported: the controller.

use super::*;

/// Build a controller from `config` (validated) in the caller's block `mem` of `mem_size` bytes,
/// aligned to `arc_controller_align()`, and write its handle (the address `mem`) to `*out`.
/// θ̂ starts at `config.bounds.theta0`, the integrals at zero, the held command at zero.
///
/// `ARC_ERR_TOO_SMALL` if `mem_size < arc_controller_size()`, `ARC_ERR_INVALID` if the
/// configuration is refused (then a block that held a controller no longer does).
/// The block must stay valid and must not move while the handle is in use; nothing needs to be
/// freed (no heap).
///
/// # Safety
/// `mem` is null or points at `mem_size` writable bytes owned by the caller; `config` is null
/// or readable; `out` is null or writable.
#[no_mangle]
pub unsafe extern "C" fn arc_controller_init(
    mem: *mut c_void,
    mem_size: usize,
    config: *const ArcConfig,
    out: *mut *mut ArcController,
) -> i32 {
    // SAFETY: same contract.
    unsafe { controller::init(mem, mem_size, config, out) }
}

/// θ̂ back to θ̂(0), integrals to zero, the held command to zero. The configuration is kept.
///
/// # Safety
/// `c` is null or a handle from `arc_controller_init`, not used by another thread meanwhile.
#[no_mangle]
pub unsafe extern "C" fn arc_controller_reset(c: *mut ArcController) -> i32 {
    // SAFETY: same contract.
    unsafe { controller::reset(c) }
}

/// Replace the inner-loop gains (validated with the rest of the configuration, the
/// finite-command proof included; θ̂ and integrals kept).
///
/// # Safety
/// `c` as for `arc_controller_reset`; `gains` is null or readable.
#[no_mangle]
pub unsafe extern "C" fn arc_controller_set_gains(
    c: *mut ArcController,
    gains: *const ArcGains,
) -> i32 {
    // SAFETY: same contract.
    unsafe { controller::set_gains(c, gains) }
}

/// Replace the outer-loop gains (validated with the rest of the configuration, the
/// finite-command proof included; integrals kept).
///
/// # Safety
/// `c` as for `arc_controller_reset`; `outer` is null or readable.
#[no_mangle]
pub unsafe extern "C" fn arc_controller_set_outer_gains(
    c: *mut ArcController,
    outer: *const ArcOuterGains,
) -> i32 {
    // SAFETY: same contract.
    unsafe { controller::set_outer_gains(c, outer) }
}

/// Replace the parameter box and initial estimates (validated with the rest of the
/// configuration, the finite-command proof included: e.g. θ_min = 5e-324 is refused); θ̂ is
/// set to `theta0`.
///
/// # Safety
/// `c` as for `arc_controller_reset`; `bounds` is null or readable.
#[no_mangle]
pub unsafe extern "C" fn arc_controller_set_bounds(
    c: *mut ArcController,
    bounds: *const ArcBounds,
) -> i32 {
    // SAFETY: same contract.
    unsafe { controller::set_bounds(c, bounds) }
}

/// The controller's configuration into `*out`.
///
/// # Safety
/// `c` as for `arc_controller_reset`; `out` is null or writable.
#[no_mangle]
pub unsafe extern "C" fn arc_controller_config(c: *mut ArcController, out: *mut ArcConfig) -> i32 {
    // SAFETY: same contract.
    unsafe { controller::config(c, out) }
}

/// One control period, to be called once per period (the laws assume the same dt each time,
/// e.g. 1 ms at 1 kHz): the measurement and the reference at t_k in, the rotor commands to hold
/// over [t_k, t_k + dt) out.
///
/// `ARC_OK`: a command was computed and written to `*out` (the status flags tell whether a
/// degraded mode of the core produced it: a held measurement, the failsafe descent).
/// `ARC_INPUT_REJECTED`: the core rejected the input (`ARC_FLAG_INPUT_REJECTED`: e.g. a
/// non-finite reference, dt not finite and > 0); nothing was updated and `*out` holds the
/// previous command again. What the core does with which bad input is its contract, passed
/// through unchanged (docs/firmware.md). Any negative code: nothing was done and `*out` was not
/// written. Bounded time, no allocation, no panic.
///
/// # Safety
/// `c` as for `arc_controller_reset`; `measurement` and `reference` are null or readable;
/// `out` is null or writable.
#[no_mangle]
pub unsafe extern "C" fn arc_controller_step(
    c: *mut ArcController,
    measurement: *const ArcMeasurement,
    reference: *const ArcReference,
    dt: f64,
    out: *mut ArcCommands,
) -> i32 {
    // SAFETY: same contract.
    unsafe { controller::step(c, measurement, reference, dt, out) }
}

/// The status of the last period (θ̂, errors, terms, commands, `ARC_FLAG_*` bits) into `*out`.
///
/// # Safety
/// `c` as for `arc_controller_reset`; `out` is null or writable.
#[no_mangle]
pub unsafe extern "C" fn arc_controller_status(c: *mut ArcController, out: *mut ArcStatus) -> i32 {
    // SAFETY: same contract.
    unsafe { controller::status(c, out) }
}
