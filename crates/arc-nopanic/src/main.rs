//! The no-panic proof of the controller step, of the PX4 baseline's step, of the translational
//! estimator's predict and correct and of the plant's step with a load on a cable: each
//! function below wraps one entry point, and with the `prove` feature each carries `#[no_panic]`. no-panic makes the
//! link fail unless the optimiser removed every path by which the function could panic, so a
//! successful link of this program (profile `nopanic`: release with fat LTO) proves those entry
//! points panic-free.
//!
//! The C ABI's functions are wrapped through their Rust-ABI twins in `arc_ffi::controller`,
//! `arc_ffi::px4` and `arc_ffi::estimator`: a call through an `extern "C"` function cannot unwind by construction (it aborts), so a proof
//! on it would prove nothing.
//!
//! `main` flies a short closed loop through the wrappers with inputs hidden from the optimiser
//! (`black_box`), so that every wrapper is linked and the proof covers it.

use std::hint::black_box;
use std::mem::MaybeUninit;
use std::ptr;

use arc_core::control::{ArcController, Px4Controller};
use arc_core::plant::cable::{Cable, DEFAULT_DAMPING, DEFAULT_STIFFNESS};
use arc_core::reference::{Profile, ReferenceGenerator, ReferenceSample, Setpoint};
use arc_core::sensing::translational::{EstimatorConfig, TranslationalEstimator};
use arc_core::{Commands, Measurement, Plant, State, Vehicle};
use arc_ffi as ffi;
#[cfg(feature = "prove")]
use no_panic::no_panic;

/// `ArcController::step`.
#[cfg_attr(feature = "prove", no_panic)]
#[inline(never)]
fn core_step(c: &mut ArcController, m: &Measurement, r: &ReferenceSample, dt: f64) -> Commands {
    c.step(m, r, dt)
}

/// `Plant::advance` with a load on a cable: the vehicle and the load in the same RK4
/// sub-steps, the floor rules, the checks.
#[cfg_attr(feature = "prove", no_panic)]
#[inline(never)]
fn plant_advance(
    p: &mut Plant,
    s: &State,
    w: &Commands,
    dt: f64,
) -> Result<State, arc_core::Error> {
    p.advance(s, w, dt)
}

/// `ArcController::reset`.
#[cfg_attr(feature = "prove", no_panic)]
#[inline(never)]
fn core_reset(c: &mut ArcController) {
    c.reset()
}

/// `arc_controller_init`.
#[cfg_attr(feature = "prove", no_panic)]
#[inline(never)]
unsafe fn ffi_init(
    mem: *mut std::ffi::c_void,
    size: usize,
    cfg: *const ffi::ArcConfig,
    out: *mut *mut ffi::ArcController,
) -> i32 {
    unsafe { ffi::controller::init(mem, size, cfg, out) }
}

/// `arc_controller_step`.
#[cfg_attr(feature = "prove", no_panic)]
#[inline(never)]
unsafe fn ffi_step(
    c: *mut ffi::ArcController,
    m: *const ffi::ArcMeasurement,
    r: *const ffi::ArcReference,
    dt: f64,
    out: *mut ffi::ArcCommands,
) -> i32 {
    unsafe { ffi::controller::step(c, m, r, dt, out) }
}

/// `arc_controller_status`.
#[cfg_attr(feature = "prove", no_panic)]
#[inline(never)]
unsafe fn ffi_status(c: *mut ffi::ArcController, out: *mut ffi::ArcStatus) -> i32 {
    unsafe { ffi::controller::status(c, out) }
}

/// `arc_controller_reset`.
#[cfg_attr(feature = "prove", no_panic)]
#[inline(never)]
unsafe fn ffi_reset(c: *mut ffi::ArcController) -> i32 {
    unsafe { ffi::controller::reset(c) }
}

/// `arc_controller_set_gains`.
#[cfg_attr(feature = "prove", no_panic)]
#[inline(never)]
unsafe fn ffi_set_gains(c: *mut ffi::ArcController, g: *const ffi::ArcGains) -> i32 {
    unsafe { ffi::controller::set_gains(c, g) }
}

/// `arc_controller_set_outer_gains`.
#[cfg_attr(feature = "prove", no_panic)]
#[inline(never)]
unsafe fn ffi_set_outer_gains(c: *mut ffi::ArcController, g: *const ffi::ArcOuterGains) -> i32 {
    unsafe { ffi::controller::set_outer_gains(c, g) }
}

/// `arc_controller_set_bounds`.
#[cfg_attr(feature = "prove", no_panic)]
#[inline(never)]
unsafe fn ffi_set_bounds(c: *mut ffi::ArcController, b: *const ffi::ArcBounds) -> i32 {
    unsafe { ffi::controller::set_bounds(c, b) }
}

/// `arc_controller_config`.
#[cfg_attr(feature = "prove", no_panic)]
#[inline(never)]
unsafe fn ffi_config(c: *mut ffi::ArcController, out: *mut ffi::ArcConfig) -> i32 {
    unsafe { ffi::controller::config(c, out) }
}

/// `TranslationalEstimator::predict`.
#[cfg_attr(feature = "prove", no_panic)]
#[inline(never)]
fn core_predict(e: &mut TranslationalEstimator, accel: [f64; 3]) {
    e.predict(accel)
}

/// `TranslationalEstimator::correct`.
#[cfg_attr(feature = "prove", no_panic)]
#[inline(never)]
fn core_correct(e: &mut TranslationalEstimator, position: [f64; 3]) -> bool {
    e.correct(position)
}

/// `arc_estimator_init`.
#[cfg_attr(feature = "prove", no_panic)]
#[inline(never)]
unsafe fn ffi_estimator_init(
    mem: *mut std::ffi::c_void,
    size: usize,
    cfg: *const ffi::ArcEstimatorConfig,
    dt: f64,
    out: *mut *mut ffi::ArcEstimator,
) -> i32 {
    unsafe { ffi::estimator::init(mem, size, cfg, dt, out) }
}

/// `arc_estimator_predict`.
#[cfg_attr(feature = "prove", no_panic)]
#[inline(never)]
unsafe fn ffi_estimator_predict(e: *mut ffi::ArcEstimator, a: [f64; 3]) -> i32 {
    unsafe { ffi::estimator::predict(e, a[0], a[1], a[2]) }
}

/// `arc_estimator_correct`.
#[cfg_attr(feature = "prove", no_panic)]
#[inline(never)]
unsafe fn ffi_estimator_correct(e: *mut ffi::ArcEstimator, p: [f64; 3]) -> i32 {
    unsafe { ffi::estimator::correct(e, p[0], p[1], p[2]) }
}

/// `arc_estimator_get`.
#[cfg_attr(feature = "prove", no_panic)]
#[inline(never)]
unsafe fn ffi_estimator_get(e: *mut ffi::ArcEstimator, out: *mut ffi::ArcEstimate) -> i32 {
    unsafe { ffi::estimator::get(e, out) }
}

/// `Px4Controller::step` (the PX4-structured baseline and its hover-thrust estimator).
#[cfg_attr(feature = "prove", no_panic)]
#[inline(never)]
fn px4_step(c: &mut Px4Controller, m: &Measurement, r: &ReferenceSample, dt: f64) -> Commands {
    c.step(m, r, dt)
}

/// `Px4Controller::reset`.
#[cfg_attr(feature = "prove", no_panic)]
#[inline(never)]
fn px4_reset(c: &mut Px4Controller) {
    c.reset()
}

/// `arc_px4_init`.
#[cfg_attr(feature = "prove", no_panic)]
#[inline(never)]
unsafe fn ffi_px4_init(
    mem: *mut std::ffi::c_void,
    size: usize,
    cfg: *const ffi::ArcPx4Config,
    out: *mut *mut ffi::ArcPx4Controller,
) -> i32 {
    unsafe { ffi::px4::init(mem, size, cfg, out) }
}

/// `arc_px4_step`.
#[cfg_attr(feature = "prove", no_panic)]
#[inline(never)]
unsafe fn ffi_px4_step(
    c: *mut ffi::ArcPx4Controller,
    m: *const ffi::ArcMeasurement,
    accel: *const f64,
    r: *const ffi::ArcReference,
    dt: f64,
    out: *mut ffi::ArcCommands,
) -> i32 {
    unsafe { ffi::px4::step(c, m, accel, r, dt, out) }
}

/// `arc_px4_status`.
#[cfg_attr(feature = "prove", no_panic)]
#[inline(never)]
unsafe fn ffi_px4_status(c: *mut ffi::ArcPx4Controller, out: *mut ffi::ArcPx4Status) -> i32 {
    unsafe { ffi::px4::status(c, out) }
}

/// `arc_px4_reset`.
#[cfg_attr(feature = "prove", no_panic)]
#[inline(never)]
unsafe fn ffi_px4_reset(c: *mut ffi::ArcPx4Controller) -> i32 {
    unsafe { ffi::px4::reset(c) }
}

/// `arc_px4_config`.
#[cfg_attr(feature = "prove", no_panic)]
#[inline(never)]
unsafe fn ffi_px4_config(c: *mut ffi::ArcPx4Controller, out: *mut ffi::ArcPx4Config) -> i32 {
    unsafe { ffi::px4::config(c, out) }
}

/// The C ABI's measurement and reference of the core's.
fn to_c(m: &Measurement, r: &ReferenceSample) -> (ffi::ArcMeasurement, ffi::ArcReference) {
    (
        ffi::ArcMeasurement {
            position: m.position,
            velocity: m.velocity,
            euler: m.euler,
            body_rates: m.body_rates,
        },
        ffi::ArcReference {
            x: r.x,
            y: r.y,
            z: r.z,
            psi: r.psi,
        },
    )
}

/// A block of at least `bytes` bytes, aligned to 8.
fn block(bytes: usize) -> Vec<MaybeUninit<u64>> {
    vec![MaybeUninit::uninit(); bytes / 8 + 1]
}

/// Indexing with an index the optimiser cannot bound: may panic, so with `negative-control`
/// the link must fail.
#[cfg(feature = "negative-control")]
#[no_panic]
#[inline(never)]
fn may_panic(xs: &[f64; 4], i: usize) -> f64 {
    #[allow(clippy::indexing_slicing)]
    xs[i]
}

fn main() {
    let v = Vehicle::qball2();
    let Ok(plant) = Plant::new(v, 1) else { return };
    let Ok(mut ctrl) = ArcController::for_vehicle(&v) else {
        return;
    };
    let (Ok(flat), Ok(mut z)) = (Profile::constant(0.0), Profile::constant(0.0)) else {
        return;
    };
    if z.push(Setpoint::Step { at: 0.1, to: 1.0 }).is_err() {
        return;
    }
    let Ok(mut reference) = ReferenceGenerator::new([flat, flat, z, flat], 4.0, 1e-3) else {
        return;
    };
    core_reset(black_box(&mut ctrl));

    // The same controller through the C ABI, in a block of our own.
    let mut cfg = ffi::ArcConfig::default();
    let mut vehicle = ffi::ArcVehicle::default();
    let mut codes = 0i64;
    unsafe {
        codes += i64::from(ffi::arc_vehicle_qball2(&mut vehicle));
        codes += i64::from(ffi::arc_config_default(&vehicle, &mut cfg));
    }
    let mut ctrl_block = block(ffi::arc_controller_size());
    let mut handle: *mut ffi::ArcController = ptr::null_mut();
    let mem = black_box(ctrl_block.as_mut_ptr().cast::<std::ffi::c_void>());
    let size = black_box(ctrl_block.len() * 8);
    unsafe {
        codes += i64::from(ffi_init(mem, size, &cfg, &mut handle));
        codes += i64::from(ffi_set_gains(handle, black_box(&cfg.gains)));
        codes += i64::from(ffi_set_outer_gains(handle, black_box(&cfg.outer)));
        codes += i64::from(ffi_set_bounds(handle, black_box(&cfg.bounds)));
        codes += i64::from(ffi_reset(handle));
        codes += i64::from(ffi_config(handle, &mut cfg));
    }

    let dt = black_box(1e-3);
    // The translational estimator, in Rust and through the C ABI, fed the flight's true
    // acceleration and its positions 10 periods late every 10th period.
    let Ok(mut est) = TranslationalEstimator::new(EstimatorConfig::default(), dt) else {
        return;
    };
    let mut est_cfg = ffi::ArcEstimatorConfig::default();
    let mut est_block = block(ffi::arc_estimator_size());
    let mut est_handle: *mut ffi::ArcEstimator = ptr::null_mut();
    unsafe {
        codes += i64::from(ffi::arc_estimator_config_default(&mut est_cfg));
        codes += i64::from(ffi_estimator_init(
            black_box(est_block.as_mut_ptr().cast::<std::ffi::c_void>()),
            black_box(est_block.len() * 8),
            &est_cfg,
            dt,
            &mut est_handle,
        ));
    }
    let mut late = [[0.0; 3]; 10];
    let mut fused = 0u64;
    let mut estimate = ffi::ArcEstimate::default();
    let mut s = [0.0; 12];
    let mut differ = 0u32;
    let mut status = ffi::ArcStatus::default();
    for k in 0..2_000usize {
        let r = reference.sample();
        let m = Measurement::from_state(&s);
        let w = core_step(&mut ctrl, black_box(&m), black_box(&r), dt);
        let (fm, fr) = to_c(&m, &r);
        let mut fw = ffi::ArcCommands::default();
        unsafe {
            codes += i64::from(ffi_step(
                handle,
                black_box(&fm),
                black_box(&fr),
                dt,
                &mut fw,
            ));
            codes += i64::from(ffi_status(handle, &mut status));
        }
        differ += u32::from(fw.w != w);
        let v = [s[3], s[4], s[5]];
        match plant.step(&s, &w, dt) {
            Ok(next) => s = next,
            Err(_) => break,
        }
        let a = black_box([0, 1, 2].map(|i| (s[3 + i] - v[i]) / dt));
        core_predict(&mut est, a);
        let slot = &mut late[k % 10];
        let frame = black_box(*slot);
        *slot = [s[0], s[1], s[2]];
        unsafe {
            codes += i64::from(ffi_estimator_predict(est_handle, a));
        }
        if k % 10 == 9 {
            fused += u64::from(core_correct(&mut est, frame));
            unsafe {
                codes += i64::from(ffi_estimator_correct(est_handle, frame));
            }
        }
        unsafe {
            codes += i64::from(ffi_estimator_get(est_handle, &mut estimate));
        }
        differ +=
            u32::from(estimate.position.map(f64::to_bits) != est.position().map(f64::to_bits));
        reference.advance();
    }
    // A load on a cable picked up from the floor by a climbing vehicle.
    let Ok(cable) = Cable::new(
        0.4,
        [0.03, 0.0, -0.05],
        0.6,
        DEFAULT_STIFFNESS,
        DEFAULT_DAMPING,
    ) else {
        return;
    };
    let mut carrier = plant;
    if carrier
        .attach_cable(cable, &[0.0; 12], Some([0.03, 0.0, -0.15]))
        .is_err()
    {
        return;
    }
    let mut sc = [0.0; 12];
    let climb = black_box([0.7; 4]);
    for _ in 0..1000 {
        match plant_advance(&mut carrier, black_box(&sc), &climb, dt) {
            Ok(next) => sc = next,
            Err(_) => break,
        }
    }
    let load_z = carrier.load().map(|l| l.position[2]).unwrap_or(f64::NAN);

    // The PX4 baseline, in Rust and through the C ABI, on the same climb with the plant's
    // acceleration (the mean over the last period), none (NULL) every 7th period.
    let Ok(mut px) = Px4Controller::for_vehicle(&v) else {
        return;
    };
    px4_reset(black_box(&mut px));
    let mut px_cfg = ffi::ArcPx4Config::default();
    let mut px_block = block(ffi::arc_px4_size());
    let mut px_handle: *mut ffi::ArcPx4Controller = ptr::null_mut();
    unsafe {
        codes += i64::from(ffi::arc_px4_config_default(&vehicle, &mut px_cfg));
        codes += i64::from(ffi_px4_init(
            black_box(px_block.as_mut_ptr().cast::<std::ffi::c_void>()),
            black_box(px_block.len() * 8),
            &px_cfg,
            &mut px_handle,
        ));
        codes += i64::from(ffi_px4_reset(px_handle));
        codes += i64::from(ffi_px4_config(px_handle, &mut px_cfg));
    }
    let Ok(mut reference) = ReferenceGenerator::new([flat, flat, z, flat], 4.0, 1e-3) else {
        return;
    };
    let mut sp = [0.0; 12];
    let mut pv = [0.0; 3];
    let mut px_status = ffi::ArcPx4Status::default();
    for k in 0..2_000usize {
        let r = reference.sample();
        let vel = [sp[3], sp[4], sp[5]];
        let a = black_box([0, 1, 2].map(|i| (vel[i] - pv[i]) / dt));
        pv = vel;
        let none = k % 7 == 6;
        let m =
            Measurement::from_state(&sp).with_acceleration(if none { [f64::NAN; 3] } else { a });
        let w = px4_step(&mut px, black_box(&m), black_box(&r), dt);
        let (fm, fr) = to_c(&m, &r);
        let ap = if none { ptr::null() } else { a.as_ptr() };
        let mut fw = ffi::ArcCommands::default();
        unsafe {
            codes += i64::from(ffi_px4_step(
                px_handle,
                black_box(&fm),
                black_box(ap),
                black_box(&fr),
                dt,
                &mut fw,
            ));
            codes += i64::from(ffi_px4_status(px_handle, &mut px_status));
        }
        differ += u32::from(fw.w != w);
        match plant.step(&sp, &w, dt) {
            Ok(next) => sp = next,
            Err(_) => break,
        }
        reference.advance();
    }
    #[cfg(feature = "negative-control")]
    println!("{}", may_panic(&status.w, black_box(7)));
    println!(
        "no-panic proof linked (feature prove: {}); 2000 periods, z = {:.6} m, \
         theta_hat1 = {:.6}, estimated z = {:.6} m from {fused} frames fused, C-ABI result \
         codes summed = {codes}, periods where the C ABI and the Rust API differ = {differ}, \
         a load on a cable lifted to z = {load_z:.6} m; PX4 baseline z = {:.6} m, hover \
         thrust estimate {:.6}",
        cfg!(feature = "prove"),
        s[2],
        status.theta_hat[0],
        est.position()[2],
        sp[2],
        px_status.hte_hover_thrust,
    );
    if codes != 0
        || differ != 0
        || fused < 190
        || load_z.is_nan()
        || load_z <= 0.0
        || !(sp[2] > 0.3 && sp[2] < 1.5)
    {
        std::process::exit(1);
    }
}
