//! The no-panic proof of the controller step: each function below wraps one entry point, and
//! with the `prove` feature each carries `#[no_panic]`. no-panic makes the link fail unless the
//! optimiser removed every path by which the function could panic, so a successful link of this
//! program (profile `nopanic`: release with fat LTO) proves those entry points panic-free.
//!
//! The C ABI's functions are wrapped through their Rust-ABI twins in `arc_ffi::controller`: a
//! call through an `extern "C"` function cannot unwind by construction (it aborts), so a proof
//! on it would prove nothing.
//!
//! `main` flies a short closed loop through the wrappers with inputs hidden from the optimiser
//! (`black_box`), so that every wrapper is linked and the proof covers it.

use std::hint::black_box;
use std::mem::MaybeUninit;
use std::ptr;

use arc_core::control::ArcController;
use arc_core::reference::{Profile, ReferenceGenerator, ReferenceSample, Setpoint};
use arc_core::{Commands, Measurement, Plant, Vehicle};
use arc_ffi as ffi;
#[cfg(feature = "prove")]
use no_panic::no_panic;

/// `ArcController::step`.
#[cfg_attr(feature = "prove", no_panic)]
#[inline(never)]
fn core_step(c: &mut ArcController, m: &Measurement, r: &ReferenceSample, dt: f64) -> Commands {
    c.step(m, r, dt)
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
    let mut block: Vec<MaybeUninit<u64>> = Vec::with_capacity(ffi::arc_controller_size() / 8 + 1);
    block.resize(ffi::arc_controller_size() / 8 + 1, MaybeUninit::uninit());
    let mut handle: *mut ffi::ArcController = ptr::null_mut();
    let mem = black_box(block.as_mut_ptr().cast::<std::ffi::c_void>());
    let size = black_box(block.len() * 8);
    unsafe {
        codes += i64::from(ffi_init(mem, size, &cfg, &mut handle));
        codes += i64::from(ffi_set_gains(handle, black_box(&cfg.gains)));
        codes += i64::from(ffi_set_outer_gains(handle, black_box(&cfg.outer)));
        codes += i64::from(ffi_set_bounds(handle, black_box(&cfg.bounds)));
        codes += i64::from(ffi_reset(handle));
        codes += i64::from(ffi_config(handle, &mut cfg));
    }

    let dt = black_box(1e-3);
    let mut s = [0.0; 12];
    let mut differ = 0u32;
    let mut status = ffi::ArcStatus::default();
    for _ in 0..2_000 {
        let r = reference.sample();
        let m = Measurement::from_state(&s);
        let w = core_step(&mut ctrl, black_box(&m), black_box(&r), dt);
        let fm = ffi::ArcMeasurement {
            position: m.position,
            velocity: m.velocity,
            euler: m.euler,
            body_rates: m.body_rates,
        };
        let fr = ffi::ArcReference {
            x: r.x,
            y: r.y,
            z: r.z,
            psi: r.psi,
        };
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
        match plant.step(&s, &w, dt) {
            Ok(next) => s = next,
            Err(_) => break,
        }
        reference.advance();
    }
    #[cfg(feature = "negative-control")]
    println!("{}", may_panic(&status.w, black_box(7)));
    println!(
        "no-panic proof linked (feature prove: {}); 2000 periods, z = {:.6} m, \
         theta_hat1 = {:.6}, C-ABI result codes summed = {codes}, periods where the C ABI and \
         the Rust API differ = {differ}",
        cfg!(feature = "prove"),
        s[2],
        status.theta_hat[0],
    );
    if codes != 0 || differ != 0 {
        std::process::exit(1);
    }
}
