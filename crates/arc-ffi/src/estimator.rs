//! The estimator functions behind the `extern "C"` ones, with the same contracts, as Rust-ABI
//! functions: the no-panic proof in crates/arc-nopanic calls these, as it calls
//! [`controller`](super::controller)'s.

use super::*;

/// See [`arc_estimator_init`](super::arc_estimator_init).
///
/// # Safety
/// As for `arc_estimator_init`.
pub unsafe fn init(
    mem: *mut c_void,
    mem_size: usize,
    config: *const ArcEstimatorConfig,
    dt: f64,
    out: *mut *mut ArcEstimator,
) -> i32 {
    // SAFETY: the caller's contract.
    code((|| unsafe {
        let cfg = read_in(config)?.to_core();
        let e = TranslationalEstimator::new(cfg, dt).map_err(invalid);
        init_slot(mem, mem_size, MAGIC_ESTIMATOR, e, out)
    })())
}

/// # Safety
/// `e` is null or a handle from `arc_estimator_init` not used concurrently.
unsafe fn get_mut<'a>(e: *mut ArcEstimator) -> Res<&'a mut TranslationalEstimator> {
    // SAFETY: the caller's contract.
    unsafe { slot(e, MAGIC_ESTIMATOR) }
}

/// See [`arc_estimator_predict`](super::arc_estimator_predict).
///
/// # Safety
/// As for `arc_estimator_predict`.
pub unsafe fn predict(e: *mut ArcEstimator, ax: f64, ay: f64, az: f64) -> i32 {
    // SAFETY: the caller's contract.
    code(unsafe { get_mut(e) }.map(|f| {
        f.predict([ax, ay, az]);
        ARC_OK
    }))
}

/// See [`arc_estimator_correct`](super::arc_estimator_correct).
///
/// # Safety
/// As for `arc_estimator_correct`.
pub unsafe fn correct(e: *mut ArcEstimator, x: f64, y: f64, z: f64) -> i32 {
    // SAFETY: the caller's contract.
    code(unsafe { get_mut(e) }.map(|f| {
        if f.correct([x, y, z]) {
            ARC_OK
        } else {
            ARC_INPUT_REJECTED
        }
    }))
}

/// See [`arc_estimator_get`](super::arc_estimator_get).
///
/// # Safety
/// As for `arc_estimator_get`.
pub unsafe fn get(e: *mut ArcEstimator, out: *mut ArcEstimate) -> i32 {
    // SAFETY: the caller's contract.
    code((|| unsafe {
        let f = get_mut(e)?;
        check(out.cast_const())?;
        let s = f.status();
        out.write(ArcEstimate {
            position: f.position(),
            velocity: f.velocity(),
            bias: f.bias(),
            innovation: s.innovation,
            nis: s.nis,
            fused: s.fused,
            rejected: s.rejected,
            unusable: s.unusable,
            resets: s.resets,
            accel_rejected: s.accel_rejected,
            periods_since_fused: f.periods_since_fused(),
        });
        Ok(ARC_OK)
    })())
}
