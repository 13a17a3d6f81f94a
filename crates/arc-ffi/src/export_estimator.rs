//! Exported: the translational estimator (docs/derivation.md §15), in caller memory like the
//! controller. Each control period: `arc_estimator_predict` with the acceleration measured over
//! it, then `arc_estimator_correct` if a motion-capture frame arrived, then `arc_estimator_get`
//! for the position and velocity to give the controller.

use super::*;

/// Bytes of memory an `ArcEstimator` needs.
#[no_mangle]
pub extern "C" fn arc_estimator_size() -> usize {
    size_of::<Slot<TranslationalEstimator>>()
}

/// Alignment (bytes) the memory of an `ArcEstimator` needs.
#[no_mangle]
pub extern "C" fn arc_estimator_align() -> usize {
    align_of::<Slot<TranslationalEstimator>>()
}

/// The default assumptions (0.05 m/s² accelerometer noise, 0.2 mm frames 10 ms late, ...)
/// into `*out`.
///
/// # Safety
/// `out` is null or points at a writable `ArcEstimatorConfig`.
#[no_mangle]
pub unsafe extern "C" fn arc_estimator_config_default(out: *mut ArcEstimatorConfig) -> i32 {
    code((|| {
        check(out.cast_const())?;
        // SAFETY: checked non-null and aligned; writable by the caller's contract.
        unsafe { out.write(ArcEstimatorConfig::from_core(&EstimatorConfig::default())) };
        Ok(ARC_OK)
    })())
}

/// An estimator stepped every `dt` s with the assumptions `*config` (validated: the latency a
/// whole number of periods within the buffer), in the caller's block (`arc_estimator_size()`
/// bytes aligned to `arc_estimator_align()`); its handle goes to `*out`.
///
/// # Safety
/// As for `arc_controller_init`, with `config` null or readable.
#[no_mangle]
pub unsafe extern "C" fn arc_estimator_init(
    mem: *mut c_void,
    mem_size: usize,
    config: *const ArcEstimatorConfig,
    dt: f64,
    out: *mut *mut ArcEstimator,
) -> i32 {
    // SAFETY: the caller's contract.
    unsafe { estimator::init(mem, mem_size, config, dt, out) }
}

/// One control period with the world-frame acceleration measured over it (the specific force
/// rotated by the attitude estimate, gravity added back; m/s², z up). A non-finite value is
/// not used (the filter coasts; counted in `accel_rejected`).
///
/// # Safety
/// `e` is null or a handle from `arc_estimator_init`, not used by another thread meanwhile.
#[no_mangle]
pub unsafe extern "C" fn arc_estimator_predict(
    e: *mut ArcEstimator,
    ax: f64,
    ay: f64,
    az: f64,
) -> i32 {
    // SAFETY: the caller's contract.
    unsafe { estimator::predict(e, ax, ay, az) }
}

/// A motion-capture position (m) that arrived this period, taken `latency` ago. `ARC_OK` if
/// it was fused, `ARC_INPUT_REJECTED` if the gate rejected it or it was unusable (non-finite,
/// or a second frame in one period): the estimate is then unchanged.
///
/// # Safety
/// As for `arc_estimator_predict`.
#[no_mangle]
pub unsafe extern "C" fn arc_estimator_correct(
    e: *mut ArcEstimator,
    x: f64,
    y: f64,
    z: f64,
) -> i32 {
    // SAFETY: the caller's contract.
    unsafe { estimator::correct(e, x, y, z) }
}

/// The estimate now and the counters, into `*out`.
///
/// # Safety
/// `e` as for `arc_estimator_predict`; `out` null or writable.
#[no_mangle]
pub unsafe extern "C" fn arc_estimator_get(e: *mut ArcEstimator, out: *mut ArcEstimate) -> i32 {
    // SAFETY: the caller's contract.
    unsafe { estimator::get(e, out) }
}
