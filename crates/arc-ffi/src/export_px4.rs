//! Exported: the PX4-structured baseline (arc-core's `Px4Controller`, docs/derivation.md §18),
//! with the conventions of the ARC controller's functions: caller memory, a tagged handle with
//! its configuration's checksum, the same result codes. New in ABI version 4.

use super::*;

/// Bytes of memory an `ArcPx4Controller` needs.
#[no_mangle]
pub extern "C" fn arc_px4_size() -> usize {
    size_of::<Slot<ctl::Px4Controller>>()
}

/// Alignment (bytes) the memory of an `ArcPx4Controller` needs.
#[no_mangle]
pub extern "C" fn arc_px4_align() -> usize {
    align_of::<Slot<ctl::Px4Controller>>()
}

/// The default configuration for the model `vehicle`: PX4's default gains and limits, the
/// hover-thrust estimator's defaults (`thr_range` 0.5, not PX4's 0.2), the initial hover thrust
/// m g / (4 cT) and θ of the vehicle. `ARC_ERR_INVALID` if the vehicle is.
///
/// # Safety
/// `vehicle` is null or readable, `out` null or writable.
#[no_mangle]
pub unsafe extern "C" fn arc_px4_config_default(
    vehicle: *const ArcVehicle,
    out: *mut ArcPx4Config,
) -> i32 {
    // SAFETY: the caller's contract.
    code((|| unsafe {
        let v = read_in(vehicle)?.to_core()?;
        check(out.cast_const())?;
        out.write(ArcPx4Config::from_core(&ctl::Px4Config::for_vehicle(&v)));
        Ok(ARC_OK)
    })())
}

/// Build a PX4 baseline from `config` (validated, the finite-command proof included) in the
/// caller's block `mem` of `mem_size` bytes, aligned to `arc_px4_align()`, and write its handle
/// to `*out`. The hover-thrust estimate starts at `config.hover_thrust`, integrators at zero,
/// the held command at zero.
///
/// `ARC_ERR_TOO_SMALL` if `mem_size < arc_px4_size()`, `ARC_ERR_INVALID` if the configuration
/// is refused (then a block that held an instance no longer does). The block must stay valid
/// and must not move while the handle is in use; nothing needs to be freed.
///
/// # Safety
/// `mem` is null or points at `mem_size` writable bytes owned by the caller; `config` is null
/// or readable; `out` is null or writable.
#[no_mangle]
pub unsafe extern "C" fn arc_px4_init(
    mem: *mut c_void,
    mem_size: usize,
    config: *const ArcPx4Config,
    out: *mut *mut ArcPx4Controller,
) -> i32 {
    // SAFETY: same contract.
    unsafe { px4::init(mem, mem_size, config, out) }
}

/// Back to the initial state: integrators, filters and held command to zero, and the
/// hover-thrust estimator to its initial estimate (as PX4 does on disarm). The configuration
/// is kept.
///
/// # Safety
/// `c` is null or a handle from `arc_px4_init`, not used by another thread meanwhile.
#[no_mangle]
pub unsafe extern "C" fn arc_px4_reset(c: *mut ArcPx4Controller) -> i32 {
    // SAFETY: same contract.
    unsafe { px4::reset(c) }
}

/// The configuration into `*out`.
///
/// # Safety
/// `c` as for `arc_px4_reset`; `out` is null or writable.
#[no_mangle]
pub unsafe extern "C" fn arc_px4_config(c: *mut ArcPx4Controller, out: *mut ArcPx4Config) -> i32 {
    // SAFETY: same contract.
    unsafe { px4::config(c, out) }
}

/// One control period, as `arc_controller_step` (the same result codes, the same handling of
/// unusable input by the same supervisor), plus the acceleration the hover-thrust estimator
/// fuses: `accel` is NULL (none) or points at three doubles [ax, ay, az], the inertial
/// acceleration in the world frame, z up (m/s²), over the period that ends now (e.g. the
/// translational estimator's, or the accelerometer's specific force rotated into the world
/// frame with g added back). Only az is read today. With NULL or a non-finite az the estimator
/// is frozen for the period (`ARC_HTE_NO_ACCELERATION`) and the loops fly on the hover thrust
/// they have. `ARC_ERR_MISALIGNED` if `accel` is not aligned for a double.
///
/// # Safety
/// `c` as for `arc_px4_reset`; `measurement` and `reference` are null or readable; `accel` is
/// null or points at three readable doubles; `out` is null or writable.
#[no_mangle]
pub unsafe extern "C" fn arc_px4_step(
    c: *mut ArcPx4Controller,
    measurement: *const ArcMeasurement,
    accel: *const f64,
    reference: *const ArcReference,
    dt: f64,
    out: *mut ArcCommands,
) -> i32 {
    // SAFETY: same contract.
    unsafe { px4::step(c, measurement, accel, reference, dt, out) }
}

/// The status of the last period (setpoints, errors, the hover-thrust estimate, its variance,
/// test ratio, validity and state, the virtual inputs and commands, `ARC_FLAG_*` bits) into
/// `*out`.
///
/// # Safety
/// `c` as for `arc_px4_reset`; `out` is null or writable.
#[no_mangle]
pub unsafe extern "C" fn arc_px4_status(c: *mut ArcPx4Controller, out: *mut ArcPx4Status) -> i32 {
    // SAFETY: same contract.
    unsafe { px4::status(c, out) }
}
