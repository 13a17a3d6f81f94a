//! The C ABI on the host: every pointer and value check, and the same bits as the Rust API.

use super::*;
use arc_core::reference::Profile as CoreProfile;
use std::format;
use std::vec;
use std::vec::Vec;

/// A zeroed, 8-byte aligned block of at least `bytes` bytes.
fn block(bytes: usize) -> Vec<u64> {
    vec![0u64; bytes.div_ceil(8) + 1]
}

fn qball2() -> ArcVehicle {
    let mut v = ArcVehicle::default();
    assert_eq!(unsafe { arc_vehicle_qball2(&mut v) }, ARC_OK);
    v
}

fn default_config() -> ArcConfig {
    let mut c = ArcConfig::default();
    assert_eq!(unsafe { arc_config_default(&qball2(), &mut c) }, ARC_OK);
    c
}

fn controller(mem: &mut [u64]) -> *mut ArcController {
    let mut h = core::ptr::null_mut();
    let code = unsafe {
        arc_controller_init(
            mem.as_mut_ptr().cast(),
            mem.len() * 8,
            &default_config(),
            &mut h,
        )
    };
    assert_eq!(code, ARC_OK);
    assert_eq!(h.cast::<u64>(), mem.as_mut_ptr());
    h
}

fn hover_input() -> (ArcMeasurement, ArcReference) {
    let mut m = ArcMeasurement::default();
    m.position[2] = 1.0;
    let mut r = ArcReference::default();
    r.z[0] = 1.0;
    (m, r)
}

fn paper_profiles() -> ArcProfiles {
    let mut p = ArcProfiles::default();
    p.z.count = 1;
    p.z.items[0] = ArcSetpoint {
        kind: ARC_SETPOINT_STEP,
        reserved: 0,
        at: 1.0,
        to: 1.0,
        rate: 0.0,
    };
    p
}

#[test]
fn queries() {
    assert_eq!(arc_ffi_abi_version(), ARC_FFI_ABI_VERSION);
    for (size, align, storage) in [
        (
            arc_controller_size(),
            arc_controller_align(),
            ARC_CONTROLLER_STORAGE,
        ),
        (arc_plant_size(), arc_plant_align(), ARC_PLANT_STORAGE),
        (
            arc_reference_size(),
            arc_reference_align(),
            ARC_REFERENCE_STORAGE,
        ),
    ] {
        assert!(size > 8 && size <= storage);
        assert_eq!(ARC_STORAGE_ALIGN % align, 0);
        assert!(align.is_power_of_two() && align >= 8);
        assert_eq!(size % align, 0);
    }
}

#[test]
fn the_default_configuration_is_the_core_one() {
    let c = default_config();
    let core = ctl::ArcConfig::for_vehicle(&Vehicle::qball2());
    assert_eq!(c.to_core().unwrap(), core);
    assert_eq!(ArcConfig::from_core(&core), c);
    let v = qball2();
    assert_eq!(v.mass, 1.73);
    assert_eq!(v.inertia, [0.3, 0.0, 0.0, 0.0, 0.3, 0.0, 0.0, 0.0, 0.4]);
}

#[test]
fn a_bad_vehicle_is_refused() {
    let mut c = ArcConfig::default();
    let mut v = qball2();
    v.inertia[1] = 0.2; // not symmetric
    assert_eq!(unsafe { arc_config_default(&v, &mut c) }, ARC_ERR_INVALID);
    let mut v = qball2();
    v.mass = f64::NAN;
    assert_eq!(unsafe { arc_config_default(&v, &mut c) }, ARC_ERR_INVALID);
    assert_eq!(c, ArcConfig::default(), "nothing written");
    assert_eq!(
        unsafe { arc_config_default(core::ptr::null(), &mut c) },
        ARC_ERR_NULL
    );
    assert_eq!(
        unsafe { arc_config_default(&qball2(), core::ptr::null_mut()) },
        ARC_ERR_NULL
    );
    assert_eq!(
        unsafe { arc_vehicle_qball2(core::ptr::null_mut()) },
        ARC_ERR_NULL
    );
}

#[test]
fn init_checks_its_pointers_and_the_size() {
    let cfg = default_config();
    let size = arc_controller_size();
    let mut mem = block(size);
    let base = mem.as_mut_ptr().cast::<u8>();
    let mut h = core::ptr::null_mut();
    unsafe {
        assert_eq!(
            arc_controller_init(core::ptr::null_mut(), size, &cfg, &mut h),
            ARC_ERR_NULL
        );
        assert_eq!(
            arc_controller_init(base.cast(), size, core::ptr::null(), &mut h),
            ARC_ERR_NULL
        );
        assert_eq!(
            arc_controller_init(base.cast(), size, &cfg, core::ptr::null_mut()),
            ARC_ERR_NULL
        );
        assert_eq!(
            arc_controller_init(base.add(4).cast(), size, &cfg, &mut h),
            ARC_ERR_MISALIGNED
        );
        assert_eq!(
            arc_controller_init(base.cast(), size - 1, &cfg, &mut h),
            ARC_ERR_TOO_SMALL
        );
        // A misaligned config pointer.
        let mut raw = block(size_of::<ArcConfig>() + 8);
        let p = raw.as_mut_ptr().cast::<u8>().add(1).cast::<ArcConfig>();
        p.write_unaligned(cfg);
        assert_eq!(
            arc_controller_init(base.cast(), size, p, &mut h),
            ARC_ERR_MISALIGNED
        );
        assert!(h.is_null(), "no handle on error");
        assert_eq!(arc_controller_init(base.cast(), size, &cfg, &mut h), ARC_OK);
        assert_eq!(h.cast::<u8>(), base);
    }
}

#[test]
fn a_bad_configuration_is_refused_and_unseats_the_old_instance() {
    let mut mem = block(arc_controller_size());
    let h = controller(&mut mem);
    let (m, r) = hover_input();
    let mut w = ArcCommands::default();
    assert_eq!(
        unsafe { arc_controller_step(h, &m, &r, 1e-3, &mut w) },
        ARC_OK
    );
    let mut cfg = default_config();
    cfg.gains.k1 = f64::NAN;
    let mut h2 = core::ptr::null_mut();
    let code =
        unsafe { arc_controller_init(mem.as_mut_ptr().cast(), mem.len() * 8, &cfg, &mut h2) };
    assert_eq!(code, ARC_ERR_INVALID);
    assert!(h2.is_null());
    assert_eq!(
        unsafe { arc_controller_step(h, &m, &r, 1e-3, &mut w) },
        ARC_ERR_NOT_INITIALIZED
    );
    // Bounds out of order, θ̂(0) outside the box, tilt limit at π/2, failsafe settings.
    let mut bad = [default_config(); 6];
    bad[0].bounds.theta_min[1] = bad[0].bounds.theta_max[1] + 1.0;
    bad[1].bounds.theta0[3] = bad[1].bounds.theta_max[3] * 2.0;
    bad[2].outer.tilt_max = core::f64::consts::FRAC_PI_2;
    bad[3].safety.land_detector = 2;
    bad[4].safety.hold_timeout = 0.0;
    bad[5].safety.ground_z = f64::NAN;
    for c in bad {
        let code =
            unsafe { arc_controller_init(mem.as_mut_ptr().cast(), mem.len() * 8, &c, &mut h2) };
        assert_eq!(code, ARC_ERR_INVALID);
    }
}

#[test]
fn handles_that_were_never_initialised_are_refused() {
    let mut mem = block(arc_controller_size());
    let h = mem.as_mut_ptr().cast::<ArcController>();
    let (m, r) = hover_input();
    let mut w = ArcCommands::default();
    let mut st = ArcStatus::default();
    unsafe {
        assert_eq!(
            arc_controller_step(h, &m, &r, 1e-3, &mut w),
            ARC_ERR_NOT_INITIALIZED
        );
        assert_eq!(arc_controller_status(h, &mut st), ARC_ERR_NOT_INITIALIZED);
        assert_eq!(arc_controller_reset(h), ARC_ERR_NOT_INITIALIZED);
        assert_eq!(
            arc_controller_step(core::ptr::null_mut(), &m, &r, 1e-3, &mut w),
            ARC_ERR_NULL
        );
        let odd = mem.as_mut_ptr().cast::<u8>().add(4).cast::<ArcController>();
        assert_eq!(
            arc_controller_step(odd, &m, &r, 1e-3, &mut w),
            ARC_ERR_MISALIGNED
        );
        // A plant's handle is not a controller's.
        let mut pmem = block(arc_plant_size());
        let mut p = core::ptr::null_mut();
        assert_eq!(
            arc_plant_init(
                pmem.as_mut_ptr().cast(),
                pmem.len() * 8,
                &qball2(),
                1,
                &mut p
            ),
            ARC_OK
        );
        assert_eq!(
            arc_controller_step(p.cast(), &m, &r, 1e-3, &mut w),
            ARC_ERR_NOT_INITIALIZED
        );
        assert_eq!(arc_plant_release_payload(h.cast()), ARC_ERR_NOT_INITIALIZED);
    }
    assert_eq!(w, ArcCommands::default(), "never written");
}

#[test]
fn step_checks_every_pointer_before_doing_anything() {
    let mut mem = block(arc_controller_size());
    let h = controller(&mut mem);
    let (m, r) = hover_input();
    let sentinel = ArcCommands { w: [-7.0; 4] };
    let mut w = sentinel;
    let mut before = ArcStatus::default();
    let mut after = ArcStatus::default();
    unsafe {
        assert_eq!(arc_controller_status(h, &mut before), ARC_OK);
        assert_eq!(
            arc_controller_step(h, core::ptr::null(), &r, 1e-3, &mut w),
            ARC_ERR_NULL
        );
        assert_eq!(
            arc_controller_step(h, &m, core::ptr::null(), 1e-3, &mut w),
            ARC_ERR_NULL
        );
        assert_eq!(
            arc_controller_step(h, &m, &r, 1e-3, core::ptr::null_mut()),
            ARC_ERR_NULL
        );
        let mut raw = block(size_of::<ArcMeasurement>() + 8);
        let pm = raw
            .as_mut_ptr()
            .cast::<u8>()
            .add(4)
            .cast::<ArcMeasurement>();
        pm.write_unaligned(m);
        assert_eq!(
            arc_controller_step(h, pm, &r, 1e-3, &mut w),
            ARC_ERR_MISALIGNED
        );
        let mut rawo = block(size_of::<ArcCommands>() + 8);
        let po = rawo.as_mut_ptr().cast::<u8>().add(2).cast::<ArcCommands>();
        assert_eq!(arc_controller_step(h, &m, &r, 1e-3, po), ARC_ERR_MISALIGNED);
        assert_eq!(
            arc_controller_status(h, core::ptr::null_mut()),
            ARC_ERR_NULL
        );
        assert_eq!(arc_controller_status(h, &mut after), ARC_OK);
    }
    assert_eq!(w, sentinel, "output untouched");
    assert_eq!(before, after, "controller untouched");
}

/// Every bad measurement, reference and dt, each after one good period: (measurement,
/// reference, dt, whether the core's contract is to reject it and hold the command).
fn bad_inputs() -> Vec<(ArcMeasurement, ArcReference, f64, bool)> {
    let (m, r) = hover_input();
    let mut cases = Vec::new();
    for i in 0..12 {
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let mut mm = m;
            let slot = match i / 3 {
                0 => &mut mm.position,
                1 => &mut mm.velocity,
                2 => &mut mm.euler,
                _ => &mut mm.body_rates,
            };
            slot[i % 3] = bad;
            // What the core does with a missing measurement (hold it, stand in for it, descend)
            // is the core's business: the C ABI only has to pass it through.
            cases.push((mm, r, 1e-3, false));
        }
    }
    for i in 0..16 {
        let mut rr = r;
        let ch = match i / 4 {
            0 => &mut rr.x,
            1 => &mut rr.y,
            2 => &mut rr.z,
            _ => &mut rr.psi,
        };
        ch[i % 4] = f64::NAN;
        cases.push((m, rr, 1e-3, true));
    }
    for dt in [f64::NAN, f64::INFINITY, 0.0, -1e-3] {
        cases.push((m, r, dt, true));
    }
    let mut upright = m;
    upright.euler[0] = core::f64::consts::FRAC_PI_2;
    cases.push((upright, r, 1e-3, false));
    cases
}

#[test]
fn unusable_inputs_give_what_the_core_gives_and_a_rejection_holds_the_command() {
    let (m, r) = hover_input();
    let mut rejected = 0;
    for (mm, rr, dt, must_reject) in bad_inputs() {
        let mut mem = block(arc_controller_size());
        let h = controller(&mut mem);
        let mut core = ctl::ArcController::new(default_config().to_core().unwrap()).unwrap();
        let mut w0 = ArcCommands::default();
        let mut st0 = ArcStatus::default();
        unsafe {
            assert_eq!(arc_controller_step(h, &m, &r, 1e-3, &mut w0), ARC_OK);
            assert_eq!(arc_controller_status(h, &mut st0), ARC_OK);
        }
        assert_eq!(core.step(&m.to_core(), &r.to_core(), 1e-3), w0.w);
        assert!(w0.w.iter().all(|x| *x > 0.0 && *x < 1.0));
        assert_eq!(st0.flags & ARC_FLAG_INPUT_REJECTED, 0);

        let mut w = ArcCommands { w: [-1.0; 4] };
        let mut st = ArcStatus::default();
        let code = unsafe { arc_controller_step(h, &mm, &rr, dt, &mut w) };
        assert_eq!(unsafe { arc_controller_status(h, &mut st) }, ARC_OK);
        let want = core.step(&mm.to_core(), &rr.to_core(), dt);
        assert_eq!(w.w, want, "{mm:?} {rr:?} {dt}");
        assert_eq!(st, ArcStatus::from_core(core.status()));
        let is_rejected = st.flags & ARC_FLAG_INPUT_REJECTED != 0;
        assert_eq!(
            code,
            if is_rejected {
                ARC_INPUT_REJECTED
            } else {
                ARC_OK
            }
        );
        if must_reject {
            rejected += 1;
            assert!(is_rejected, "{rr:?} {dt}");
            assert_eq!(w, w0, "the previous command is held");
            assert_eq!(st.theta_hat, st0.theta_hat, "nothing adapted");
        }
        assert!(w.w.iter().all(|x| (0.0..=1.0).contains(x)), "{w:?}");
        // And a good input afterwards runs normally.
        let mut w = ArcCommands::default();
        assert_eq!(
            unsafe { arc_controller_step(h, &m, &r, 1e-3, &mut w) },
            ARC_OK
        );
    }
    assert_eq!(rejected, 20);
}

#[test]
fn gains_and_bounds_are_validated_and_applied() {
    let mut mem = block(arc_controller_size());
    let h = controller(&mut mem);
    let cfg = default_config();
    let mut got = ArcConfig::default();
    unsafe {
        let mut g = cfg.gains;
        g.eps4 = 0.0;
        assert_eq!(arc_controller_set_gains(h, &g), ARC_ERR_INVALID);
        g.eps4 = f64::NAN;
        assert_eq!(arc_controller_set_gains(h, &g), ARC_ERR_INVALID);
        g = cfg.gains;
        g.gamma1 = -1.0;
        assert_eq!(arc_controller_set_gains(h, &g), ARC_ERR_INVALID);
        assert_eq!(arc_controller_config(h, &mut got), ARC_OK);
        assert_eq!(got, cfg, "refused gains change nothing");

        g = cfg.gains;
        g.gamma1 = 0.0;
        g.k2 = 3.0;
        assert_eq!(arc_controller_set_gains(h, &g), ARC_OK);
        let mut o = cfg.outer;
        o.kp = -o.kp;
        assert_eq!(arc_controller_set_outer_gains(h, &o), ARC_ERR_INVALID);
        o = cfg.outer;
        o.tilt_max = 0.3;
        assert_eq!(arc_controller_set_outer_gains(h, &o), ARC_OK);
        let mut b = cfg.bounds;
        b.theta_min[0] = f64::NAN;
        assert_eq!(arc_controller_set_bounds(h, &b), ARC_ERR_INVALID);
        b = cfg.bounds;
        b.theta_min[2] = 0.0;
        assert_eq!(arc_controller_set_bounds(h, &b), ARC_ERR_INVALID);
        b = cfg.bounds;
        b.theta0[0] = b.theta_max[0];
        assert_eq!(arc_controller_set_bounds(h, &b), ARC_OK);
        assert_eq!(arc_controller_config(h, &mut got), ARC_OK);
        assert_eq!(got.gains, g);
        assert_eq!(got.outer, o);
        assert_eq!(got.bounds, b);
        let mut st = ArcStatus::default();
        assert_eq!(arc_controller_reset(h), ARC_OK);
        assert_eq!(arc_controller_status(h, &mut st), ARC_OK);
        assert_eq!(st.theta_hat, b.theta0);
        assert_eq!(arc_controller_set_gains(h, core::ptr::null()), ARC_ERR_NULL);
        assert_eq!(
            arc_controller_set_bounds(h, core::ptr::null()),
            ARC_ERR_NULL
        );
        assert_eq!(
            arc_controller_set_outer_gains(h, core::ptr::null()),
            ARC_ERR_NULL
        );
        assert_eq!(
            arc_controller_config(h, core::ptr::null_mut()),
            ARC_ERR_NULL
        );
    }
}

/// The paper's scenario for `steps` periods through the C ABI (plant, reference, controller),
/// and the same through the Rust API, ARC with the `regressor` given (`ARC_REGRESSOR_*`); both
/// return every command and the final status.
fn fly_both(
    steps: usize,
    regressor: f64,
) -> (Vec<[f64; 4]>, Vec<[f64; 4]>, ArcStatus, ctl::ArcStatus) {
    let mut cmem = block(arc_controller_size());
    let mut pmem = block(arc_plant_size());
    let mut rmem = block(arc_reference_size());
    let c = controller(&mut cmem);
    let mut gains = default_config().gains;
    gains.regressor = regressor;
    assert_eq!(unsafe { arc_controller_set_gains(c, &gains) }, ARC_OK);
    let mut p = core::ptr::null_mut();
    let mut g = core::ptr::null_mut();
    unsafe {
        assert_eq!(
            arc_plant_init(
                pmem.as_mut_ptr().cast(),
                pmem.len() * 8,
                &qball2(),
                1,
                &mut p
            ),
            ARC_OK
        );
        assert_eq!(
            arc_reference_init(
                rmem.as_mut_ptr().cast(),
                rmem.len() * 8,
                &paper_profiles(),
                4.0,
                1e-3,
                &mut g
            ),
            ARC_OK
        );
    }
    let v = Vehicle::qball2();
    let mut plant = Plant::new(v, 1).unwrap();
    let mut ctrl = ctl::ArcController::for_vehicle(&v).unwrap();
    let kind = ctl::Regressor::from_code(regressor);
    ctrl.set_gains(ctl::ArcGains::default().with_regressor(kind))
        .unwrap();
    let flat = CoreProfile::constant(0.0).unwrap();
    let mut z = flat;
    z.push(Setpoint::Step { at: 1.0, to: 1.0 }).unwrap();
    let mut reference = ReferenceGenerator::new([flat, flat, z, flat], 4.0, 1e-3).unwrap();

    let (mut a, mut b) = (Vec::new(), Vec::new());
    let mut s_ffi = ArcState::default();
    let mut s = [0.0; 12];
    for k in 0..steps {
        if k == steps / 2 {
            plant.attach(Payload::new(0.4, [0.0; 3]).unwrap());
            assert_eq!(
                unsafe { arc_plant_attach_payload(p, 0.4, 0.0, 0.0, 0.0) },
                ARC_OK
            );
        }
        let mut m = ArcMeasurement::default();
        let mut r = ArcReference::default();
        let mut w = ArcCommands::default();
        unsafe {
            assert_eq!(arc_measurement_from_state(&s_ffi, &mut m), ARC_OK);
            assert_eq!(arc_reference_sample(g, &mut r), ARC_OK);
            assert_eq!(arc_controller_step(c, &m, &r, 1e-3, &mut w), ARC_OK);
            // In place: state_out may be state_in.
            let sp: *mut ArcState = &mut s_ffi;
            assert_eq!(arc_plant_step(p, sp, &w, 1e-3, sp), ARC_OK);
            assert_eq!(arc_reference_advance(g), ARC_OK);
        }
        a.push(w.w);
        let wr = ctrl.step(&Measurement::from_state(&s), &reference.sample(), 1e-3);
        s = plant.step(&s, &wr, 1e-3).unwrap();
        reference.advance();
        b.push(wr);
    }
    assert_eq!(s_ffi.s, s);
    let mut t = 0.0;
    assert_eq!(unsafe { arc_reference_time(g, &mut t) }, ARC_OK);
    assert_eq!(t, reference.time());
    let mut st = ArcStatus::default();
    assert_eq!(unsafe { arc_controller_status(c, &mut st) }, ARC_OK);
    (a, b, st, *ctrl.status())
}

#[test]
fn the_c_abi_flies_the_same_bits_as_the_rust_api() {
    let (a, b, st, core_st) = fly_both(3_000, ARC_REGRESSOR_MEASURED);
    assert_eq!(a, b);
    assert_eq!(st, ArcStatus::from_core(&core_st));
    assert_eq!(st.theta_hat, core_st.theta_hat);
    assert!(
        st.theta_hat[0]
            < ArcConfig::from_core(&ctl::ArcConfig::for_vehicle(&Vehicle::qball2()))
                .bounds
                .theta0[0]
    );
}

#[test]
fn the_desired_regressor_is_chosen_through_the_c_abi() {
    // The constants are the core's codes (checked at compile time in abi.rs) and in the header;
    // the choice flies the core's desired-compensation ARC bit for bit (and not the measured
    // one), and a value that is no choice is refused.
    assert!(HEADER.contains("#define ARC_REGRESSOR_DESIRED 1.0\n"));
    let (a, b, st, core_st) = fly_both(3_000, ARC_REGRESSOR_DESIRED);
    assert_eq!(a, b);
    assert_eq!(st, ArcStatus::from_core(&core_st));
    assert_ne!(a, fly_both(3_000, ARC_REGRESSOR_MEASURED).0);
    let mut mem = block(arc_controller_size());
    let h = controller(&mut mem);
    for bad in [0.5, 2.0, -1.0, f64::NAN] {
        let mut g = default_config().gains;
        g.regressor = bad;
        assert_eq!(
            unsafe { arc_controller_set_gains(h, &g) },
            ARC_ERR_INVALID,
            "{bad}"
        );
    }
}

#[test]
fn independent_instances_run_on_different_threads() {
    let (want, ..) = fly_both(1_500, ARC_REGRESSOR_MEASURED);
    let threads: Vec<_> = (0..4)
        .map(|_| std::thread::spawn(|| fly_both(1_500, ARC_REGRESSOR_MEASURED).0))
        .collect();
    for t in threads {
        assert_eq!(t.join().unwrap(), want);
    }
}

#[test]
fn plant_checks() {
    let mut mem = block(arc_plant_size());
    let mut p = core::ptr::null_mut();
    let len = mem.len() * 8;
    unsafe {
        assert_eq!(
            arc_plant_init(mem.as_mut_ptr().cast(), len, &qball2(), 0, &mut p),
            ARC_ERR_INVALID
        );
        let mut v = qball2();
        v.ct = -1.0;
        assert_eq!(
            arc_plant_init(mem.as_mut_ptr().cast(), len, &v, 1, &mut p),
            ARC_ERR_INVALID
        );
        assert_eq!(
            arc_plant_init(mem.as_mut_ptr().cast(), 8, &qball2(), 1, &mut p),
            ARC_ERR_TOO_SMALL
        );
        assert_eq!(
            arc_plant_init(mem.as_mut_ptr().cast(), len, &qball2(), 1, &mut p),
            ARC_OK
        );
        assert_eq!(
            arc_plant_attach_payload(p, -0.1, 0.0, 0.0, 0.0),
            ARC_ERR_INVALID
        );
        assert_eq!(
            arc_plant_attach_payload(p, 0.1, f64::NAN, 0.0, 0.0),
            ARC_ERR_INVALID
        );
        // Issue 17: an offset of 1e150 m was taken and the plant then flew NaN.
        assert_eq!(
            arc_plant_attach_payload(p, 0.4, 1e150, 0.0, 0.0),
            ARC_ERR_INVALID
        );
        let mut s = ArcState::default();
        s.s[2] = 1.0;
        let w = ArcCommands { w: [0.5; 4] };
        let mut out = ArcState::default();
        assert_eq!(arc_plant_step(p, &s, &w, 1e-3, &mut out), ARC_OK);
        assert!(out.s[5] < 0.0, "falls at w = 0.5");
        s.s[7] = f64::NAN;
        assert_eq!(arc_plant_step(p, &s, &w, 1e-3, &mut out), ARC_ERR_INVALID);
        s.s[7] = 0.0;
        assert_eq!(arc_plant_step(p, &s, &w, 0.0, &mut out), ARC_ERR_INVALID);
        let bad_w = ArcCommands {
            w: [0.5, f64::NAN, 0.5, 0.5],
        };
        assert_eq!(
            arc_plant_step(p, &s, &bad_w, 1e-3, &mut out),
            ARC_ERR_INVALID
        );
        assert_eq!(
            arc_plant_step(p, &s, &w, 1e-3, core::ptr::null_mut()),
            ARC_ERR_NULL
        );
        assert_eq!(
            arc_measurement_from_state(core::ptr::null(), &mut ArcMeasurement::default()),
            ARC_ERR_NULL
        );
    }
}

fn sil_plant(mem: &mut [u64]) -> *mut ArcPlant {
    let mut p = core::ptr::null_mut();
    let code =
        unsafe { arc_plant_init(mem.as_mut_ptr().cast(), mem.len() * 8, &qball2(), 1, &mut p) };
    assert_eq!(code, ARC_OK);
    p
}

#[test]
fn a_load_on_a_cable_moves_as_the_core_moves_it() {
    let mut mem = block(arc_plant_size());
    let p = sil_plant(&mut mem);
    let mut c = ArcCable::default();
    let mut core = Plant::new(Vehicle::qball2(), 1).unwrap();
    // A vehicle hovering 0.1 m up, the load on the floor under it: slack, then lifted.
    let mut s = ArcState::default();
    s.s[2] = 0.1;
    unsafe {
        assert_eq!(arc_cable_default(&mut c), ARC_OK);
        assert_eq!(
            (c.mass, c.length, c.stiffness, c.damping, c.omega_h),
            (
                0.4,
                0.6,
                cable::DEFAULT_STIFFNESS,
                cable::DEFAULT_DAMPING,
                cable::DEFAULT_OMEGA_H
            )
        );
        assert_eq!(
            (c.friction, c.drag_coefficient, c.drag_area),
            (
                cable::DEFAULT_FRICTION,
                cable::DEFAULT_DRAG_COEFFICIENT,
                cable::DEFAULT_DRAG_AREA
            )
        );
        c.attachment = [0.03, 0.0, -0.05];
        assert_eq!(arc_plant_attach_cable(p, &c, &s, core::ptr::null()), ARC_OK);
    }
    let cable = Cable::new(0.4, [0.03, 0.0, -0.05], 0.6, cable::DEFAULT_STIFFNESS, 3.0).unwrap();
    core.attach_cable(cable, &s.s, None).unwrap();
    let mut load = ArcLoad::default();
    let mut cs = s.s;
    let mut most = 0.0_f64;
    // w = 0.7 climbs: the cable goes taut and lifts the load off the floor.
    let w = ArcCommands { w: [0.7; 4] };
    for _ in 0..800 {
        unsafe {
            let sp: *mut ArcState = &mut s;
            assert_eq!(arc_plant_step(p, sp, &w, 1e-3, sp), ARC_OK);
            assert_eq!(arc_plant_load(p, &s, &mut load), ARC_OK);
        }
        cs = core.advance(&cs, &w.w, 1e-3).unwrap();
        assert_eq!(s.s, cs, "the same bits as Plant::advance");
        let l = core.load().unwrap();
        let sample = core.load_sample(&cs);
        assert_eq!(load.attached, 1);
        assert_eq!((load.position, load.velocity), (l.position, l.velocity));
        assert_eq!(load.tension.to_bits(), sample.tension.to_bits());
        assert_eq!(load.swing.to_bits(), sample.swing.to_bits());
        most = most.max(load.tension);
    }
    assert!(load.position[2] > 0.0, "lifted: {load:?}");
    assert!(
        most > 0.4 * 9.81,
        "the pick-up pulled harder than the weight: {most} N"
    );
    unsafe {
        // Released: nothing hangs, NaN throughout.
        assert_eq!(arc_plant_release_payload(p), ARC_OK);
        assert_eq!(arc_plant_load(p, &s, &mut load), ARC_OK);
    }
    assert_eq!(load.attached, 0);
    assert!(load
        .position
        .iter()
        .chain(&load.velocity)
        .all(|v| v.is_nan()));
    assert!(load.tension.is_nan() && load.swing.is_nan());
}

#[test]
fn cable_calls_check_their_input_and_change_nothing_on_an_error() {
    let mut mem = block(arc_plant_size());
    let p = sil_plant(&mut mem);
    let mut c = ArcCable::default();
    let s = ArcState::default();
    let mut load = ArcLoad::default();
    unsafe {
        assert_eq!(arc_cable_default(core::ptr::null_mut()), ARC_ERR_NULL);
        assert_eq!(arc_cable_default(&mut c), ARC_OK);
        for (field, bad) in [
            (0, -0.1),
            (0, f64::NAN),
            (1, f64::INFINITY),
            (2, 0.0),
            (3, -1.0),
            (4, -1.0),
            (5, 3.0),
            (5, 0.0),
            (6, -0.1),
            (6, 11.0),
            (7, -1.0),
            (8, f64::INFINITY),
        ] {
            let mut b = c;
            match field {
                0 => b.mass = bad,
                1 => b.attachment[0] = bad,
                2 => b.length = bad,
                3 => b.stiffness = bad,
                4 => b.damping = bad,
                5 => b.omega_h = bad,
                6 => b.friction = bad,
                7 => b.drag_coefficient = bad,
                _ => b.drag_area = bad,
            }
            assert_eq!(
                arc_plant_attach_cable(p, &b, &s, core::ptr::null()),
                ARC_ERR_INVALID,
                "field {field} = {bad}"
            );
        }
        // Below the floor (0.15 m under the resting vehicle) and a non-finite state.
        let below = [0.0, 0.0, -0.2];
        assert_eq!(
            arc_plant_attach_cable(p, &c, &s, below.as_ptr()),
            ARC_ERR_INVALID
        );
        let mut bad = s;
        bad.s[4] = f64::NAN;
        assert_eq!(
            arc_plant_attach_cable(p, &c, &bad, core::ptr::null()),
            ARC_ERR_INVALID
        );
        assert_eq!(arc_plant_load(p, &bad, &mut load), ARC_ERR_INVALID);
        assert_eq!(
            arc_plant_attach_cable(p, core::ptr::null(), &s, core::ptr::null()),
            ARC_ERR_NULL
        );
        assert_eq!(
            arc_plant_attach_cable(p, &c, core::ptr::null(), core::ptr::null()),
            ARC_ERR_NULL
        );
        assert_eq!(arc_plant_load(p, &s, core::ptr::null_mut()), ARC_ERR_NULL);
        assert_eq!(arc_plant_load(p, &s, &mut load), ARC_OK);
        assert_eq!(load.attached, 0, "no failed call hung a load");
        // Resting on the floor at -0.15 m; a deeper floor is fine, a shallower one is refused.
        assert_eq!(arc_plant_attach_cable(p, &c, &s, core::ptr::null()), ARC_OK);
        assert_eq!(arc_plant_load(p, &s, &mut load), ARC_OK);
        assert_eq!(load.position, [0.0, 0.0, -0.15]);
        assert_eq!(arc_plant_set_floor_depth(p, 0.1), ARC_ERR_INVALID);
        assert_eq!(arc_plant_set_floor_depth(p, f64::NAN), ARC_ERR_INVALID);
        assert_eq!(arc_plant_set_floor_depth(p, -1.0), ARC_ERR_INVALID);
        assert_eq!(arc_plant_set_floor_depth(p, 0.3), ARC_OK);
        // A cable asking for more sub-steps than the plant allows at this dt: refused, unmoved.
        let before = load;
        let w = ArcCommands { w: [0.5; 4] };
        let mut out = ArcState::default();
        assert_eq!(arc_plant_step(p, &s, &w, 10.0, &mut out), ARC_ERR_INVALID);
        assert_eq!(arc_plant_load(p, &s, &mut load), ARC_OK);
        assert_eq!(load, before);
    }
}

#[test]
fn reference_checks() {
    let mut mem = block(arc_reference_size());
    let len = mem.len() * 8;
    let mut g = core::ptr::null_mut();
    let init = |p: &ArcProfiles, omega: f64, dt: f64, mem: &mut [u64], g: &mut *mut _| unsafe {
        arc_reference_init(mem.as_mut_ptr().cast(), len, p, omega, dt, g)
    };
    let good = paper_profiles();
    let mut too_many = good;
    too_many.z.count = ARC_MAX_SETPOINTS as u32 + 1;
    let mut kind = good;
    kind.z.items[0].kind = 7;
    let mut order = good;
    order.z.count = 2;
    order.z.items[1] = ArcSetpoint {
        kind: ARC_SETPOINT_STEP,
        reserved: 0,
        at: 0.5,
        to: 0.0,
        rate: 0.0,
    };
    let mut ramp = good;
    ramp.x.count = 1;
    ramp.x.items[0] = ArcSetpoint {
        kind: ARC_SETPOINT_RAMP,
        reserved: 0,
        at: 0.0,
        to: 1.0,
        rate: 0.0,
    };
    for bad in [too_many, kind, order, ramp] {
        assert_eq!(init(&bad, 4.0, 1e-3, &mut mem, &mut g), ARC_ERR_INVALID);
    }
    assert_eq!(
        init(&good, f64::NAN, 1e-3, &mut mem, &mut g),
        ARC_ERR_INVALID
    );
    assert_eq!(init(&good, 4.0, -1e-3, &mut mem, &mut g), ARC_ERR_INVALID);
    // Issue 17: each finite, and ω·dt = 1 in range, but the discretisation is not finite.
    assert_eq!(
        init(&good, 1e-300, 1e300, &mut mem, &mut g),
        ARC_ERR_INVALID
    );
    assert_eq!(init(&good, 4.0, 1e-3, &mut mem, &mut g), ARC_OK);
    let mut r0 = ArcReference::default();
    let mut r = ArcReference::default();
    unsafe {
        assert_eq!(arc_reference_sample(g, &mut r0), ARC_OK);
        for _ in 0..1_500 {
            assert_eq!(arc_reference_advance(g), ARC_OK);
        }
        assert_eq!(arc_reference_sample(g, &mut r), ARC_OK);
        assert!(r.z[0] > 0.0 && r.z[1] > 0.0, "{r:?}");
        assert_eq!(arc_reference_reset(g), ARC_OK);
        assert_eq!(arc_reference_sample(g, &mut r), ARC_OK);
        assert_eq!(r, r0);
        assert_eq!(arc_reference_sample(g, core::ptr::null_mut()), ARC_ERR_NULL);
        assert_eq!(arc_reference_time(g, core::ptr::null_mut()), ARC_ERR_NULL);
    }
}

const HEADER: &str = include_str!("../include/arc_ffi.h");

/// The leading `double` fields of `typedef struct <name> { ... }` in the header, in order.
fn header_doubles(name: &str) -> Vec<&'static str> {
    let open = format!("typedef struct {name} {{");
    let body = HEADER
        .split_once(open.as_str())
        .and_then(|(_, rest)| rest.split_once('}'))
        .map(|(body, _)| body)
        .unwrap_or_else(|| panic!("no struct {name} in the header"));
    body.lines()
        .map(str::trim)
        .filter(|l| !l.is_empty() && !l.starts_with("//"))
        .map_while(|l| l.strip_prefix("double ")?.strip_suffix(';'))
        .collect()
}

#[test]
fn c_structs_follow_the_core_tables() {
    for (c, params, n) in [
        ("ArcGains", ctl::ArcGains::PARAMS, GAINS_N),
        ("ArcOuterGains", ctl::OuterPidGains::PARAMS, OUTER_N),
        ("ArcSafety", SafetyConfig::PARAMS, SAFETY_N),
        ("ArcEstimatorConfig", EstimatorConfig::PARAMS, ESTIMATOR_N),
        (
            "ArcGroundEffect",
            GroundEffectConfig::PARAMS,
            GROUND_EFFECT_N,
        ),
        ("ArcDrag", DragConfig::PARAMS, DRAG_N),
    ] {
        let fields = header_doubles(c);
        let table: Vec<&str> = params.iter().map(|p| p.field).collect();
        assert_eq!(fields.len(), n, "{c}");
        assert_eq!(
            fields[..],
            table[..n],
            "{c} mirrors the leading rows of its table"
        );
    }
}

#[test]
fn c_flags_follow_the_core_table() {
    assert_eq!(flags::ALL.len(), 11);
    for f in flags::ALL {
        let define = format!("#define ARC_FLAG_{} {}\n", f.name.to_uppercase(), f.bit);
        assert!(HEADER.contains(&define), "{define}");
    }
}

#[test]
fn parameter_sets_round_trip_through_the_c_structs() {
    // The rows the C struct carries, all changed; the rest (none in this ABI version) keep
    // their defaults both ways.
    let mut g = ctl::ArcGains::default();
    let mut v = [0.0; GAINS_N];
    for (i, x) in v.iter_mut().enumerate() {
        *x = 1.0 + i as f64;
    }
    g.set_values(&v);
    let c = ArcGains::from_core(&g);
    assert_eq!((c.k1, c.eps1, c.k12, c.gamma4), (1.0, 3.0, 14.0, 16.0));
    assert_eq!(c.to_core(), g);
    let o = ctl::OuterPidGains::default_for(9.0);
    let co = ArcOuterGains::from_core(&o);
    assert_eq!((co.kp, co.tilt_max), (o.kp, o.tilt_max));
    assert_eq!(co.to_core(), o);
    let s = SafetyConfig {
        ground_z: -0.5,
        land_detector: false,
        ..SafetyConfig::default()
    };
    let cs = ArcSafety::from_core(&s);
    assert_eq!((cs.ground_z, cs.land_detector, cs.reserved), (-0.5, 0, 0));
    assert_eq!(cs.to_core(), Ok(s));
}

fn estimator(mem: &mut [u64], cfg: &ArcEstimatorConfig) -> *mut ArcEstimator {
    let mut h = core::ptr::null_mut();
    let code =
        unsafe { arc_estimator_init(mem.as_mut_ptr().cast(), mem.len() * 8, cfg, 1e-3, &mut h) };
    assert_eq!(code, ARC_OK);
    h
}

fn default_estimator_config() -> ArcEstimatorConfig {
    let mut c = ArcEstimatorConfig::default();
    assert_eq!(unsafe { arc_estimator_config_default(&mut c) }, ARC_OK);
    c
}

#[test]
fn the_estimator_defaults_and_storage_are_the_cores() {
    assert_eq!(
        default_estimator_config().to_core(),
        EstimatorConfig::default()
    );
    assert!(arc_estimator_size() <= ARC_ESTIMATOR_STORAGE);
    assert_eq!(ARC_STORAGE_ALIGN % arc_estimator_align(), 0);
    assert_eq!(
        unsafe { arc_estimator_config_default(core::ptr::null_mut()) },
        ARC_ERR_NULL
    );
}

#[test]
fn the_estimator_checks_its_pointers_size_and_configuration() {
    let cfg = default_estimator_config();
    let mut mem = block(arc_estimator_size());
    let mut h = core::ptr::null_mut();
    let base = mem.as_mut_ptr().cast::<c_void>();
    let size = arc_estimator_size();
    unsafe {
        assert_eq!(
            arc_estimator_init(core::ptr::null_mut(), size, &cfg, 1e-3, &mut h),
            ARC_ERR_NULL
        );
        assert_eq!(
            arc_estimator_init(base.cast::<u8>().add(1).cast(), size, &cfg, 1e-3, &mut h),
            ARC_ERR_MISALIGNED
        );
        assert_eq!(
            arc_estimator_init(base, size - 1, &cfg, 1e-3, &mut h),
            ARC_ERR_TOO_SMALL
        );
        assert_eq!(
            arc_estimator_init(base, size, core::ptr::null(), 1e-3, &mut h),
            ARC_ERR_NULL
        );
        let late = ArcEstimatorConfig {
            latency: 0.0105,
            ..cfg
        };
        assert_eq!(
            arc_estimator_init(base, size, &late, 1e-3, &mut h),
            ARC_ERR_INVALID
        );
        assert_eq!(
            arc_estimator_init(base, size, &cfg, f64::NAN, &mut h),
            ARC_ERR_INVALID
        );
        // A block that never held an estimator, or holds a controller, is not one.
        assert_eq!(
            arc_estimator_predict(base.cast(), 0.0, 0.0, 0.0),
            ARC_ERR_NOT_INITIALIZED
        );
        let mut cmem = block(arc_controller_size());
        let c = controller(&mut cmem);
        assert_eq!(
            arc_estimator_predict(c.cast(), 0.0, 0.0, 0.0),
            ARC_ERR_NOT_INITIALIZED
        );
        assert_eq!(
            arc_estimator_predict(core::ptr::null_mut(), 0.0, 0.0, 0.0),
            ARC_ERR_NULL
        );
    }
}

#[test]
fn the_estimator_through_the_c_abi_is_the_rust_one_bit_for_bit() {
    let cfg = ArcEstimatorConfig {
        latency: 0.02,
        ..default_estimator_config()
    };
    let mut mem = block(arc_estimator_size());
    let e = estimator(&mut mem, &cfg);
    let mut rust = TranslationalEstimator::new(cfg.to_core(), 1e-3).unwrap();
    let mut out = ArcEstimate::default();
    for k in 0..3_000u32 {
        let t = f64::from(k) * 1e-3;
        let a = [0.3 * t.sin(), -0.2, 0.1 * t.cos()];
        if k > 0 {
            assert_eq!(
                unsafe { arc_estimator_predict(e, a[0], a[1], a[2]) },
                ARC_OK
            );
            rust.predict(a);
        }
        if k % 10 == 0 {
            let p = [0.5 * t, 1.0, -0.25 * t * t];
            let want = if rust.correct(p) {
                ARC_OK
            } else {
                ARC_INPUT_REJECTED
            };
            assert_eq!(unsafe { arc_estimator_correct(e, p[0], p[1], p[2]) }, want);
        }
        assert_eq!(unsafe { arc_estimator_get(e, &mut out) }, ARC_OK);
        assert_eq!(
            (out.position, out.velocity, out.bias),
            (rust.position(), rust.velocity(), rust.bias())
        );
    }
    assert_eq!(out.fused, rust.status().fused);
    // A NaN frame is refused and changes nothing; so is a second frame in the same period.
    let before = out;
    assert_eq!(
        unsafe { arc_estimator_correct(e, f64::NAN, 0.0, 0.0) },
        ARC_INPUT_REJECTED
    );
    assert_eq!(unsafe { arc_estimator_get(e, &mut out) }, ARC_OK);
    assert_eq!(
        (out.position, out.unusable),
        (before.position, before.unusable + 1)
    );
    assert_eq!(
        unsafe { arc_estimator_get(e, core::ptr::null_mut()) },
        ARC_ERR_NULL
    );
}

// Issue 17, second pass: accepted then never flies, reserved fields, g, handle integrity.

#[test]
fn configurations_that_cannot_fly_are_refused() {
    let mut mem = block(arc_controller_size());
    let mut h = core::ptr::null_mut();
    let init = |c: &ArcConfig, mem: &mut [u64], h: &mut *mut ArcController| unsafe {
        arc_controller_init(mem.as_mut_ptr().cast(), mem.len() * 8, c, h)
    };
    let mut bad = [default_config(); 4];
    bad[0].gains.k1 = 1e160;
    bad[0].gains.k2 = 1e160;
    bad[1].bounds.theta_min = [5e-324; 4];
    bad[1].bounds.theta0 = [5e-324; 4];
    bad[2].g = 1e300;
    bad[3].outer.kd = 1e300;
    for c in &bad {
        assert_eq!(init(c, &mut mem, &mut h), ARC_ERR_INVALID, "{c:?}");
    }
    let h = controller(&mut mem);
    let cfg = default_config();
    let mut got = ArcConfig::default();
    unsafe {
        let mut b = cfg.bounds;
        b.theta_min = [5e-324; 4];
        b.theta0 = [5e-324; 4];
        assert_eq!(arc_controller_set_bounds(h, &b), ARC_ERR_INVALID);
        let mut g = cfg.gains;
        g.k1 = 1e160;
        g.k2 = 1e160;
        assert_eq!(arc_controller_set_gains(h, &g), ARC_ERR_INVALID);
        let mut o = cfg.outer;
        o.tilt_max = 1e-300;
        assert_eq!(arc_controller_set_outer_gains(h, &o), ARC_ERR_INVALID);
        assert_eq!(arc_controller_config(h, &mut got), ARC_OK);
        assert_eq!(got, cfg, "refused settings change nothing");
        let (m, r) = hover_input();
        let mut w = ArcCommands::default();
        assert_eq!(arc_controller_step(h, &m, &r, 1e-3, &mut w), ARC_OK);
    }
}

#[test]
fn non_zero_reserved_fields_are_refused() {
    let mut cmem = block(arc_controller_size());
    let mut h = core::ptr::null_mut();
    let mut cfg = default_config();
    cfg.safety.reserved = 1;
    let code =
        unsafe { arc_controller_init(cmem.as_mut_ptr().cast(), cmem.len() * 8, &cfg, &mut h) };
    assert_eq!(code, ARC_ERR_INVALID);
    let mut mem = block(arc_reference_size());
    let mut g = core::ptr::null_mut();
    let mut profile = paper_profiles();
    profile.psi.reserved = 1;
    let mut setpoint = paper_profiles();
    setpoint.z.items[0].reserved = 0x8000_0000;
    for p in [profile, setpoint] {
        let code = unsafe {
            arc_reference_init(
                mem.as_mut_ptr().cast(),
                mem.len() * 8,
                &p,
                4.0,
                1e-3,
                &mut g,
            )
        };
        assert_eq!(code, ARC_ERR_INVALID);
    }
}

#[test]
fn an_overlapping_init_corrupts_the_first_handle_which_then_refuses_every_call() {
    // The reproduction: a second controller initialised at mem + 16 overwrites the
    // first one's body (not its tag); the first handle must notice.
    let size = arc_controller_size();
    let mut mem = block(size + 16);
    let h1 = controller(&mut mem);
    let (m, r) = hover_input();
    let mut w = ArcCommands::default();
    let mut st = ArcStatus::default();
    let mut cfg = ArcConfig::default();
    unsafe {
        assert_eq!(arc_controller_step(h1, &m, &r, 1e-3, &mut w), ARC_OK);
        let mut h2 = core::ptr::null_mut();
        let at16 = mem.as_mut_ptr().cast::<u8>().add(16).cast::<c_void>();
        assert_eq!(
            arc_controller_init(at16, size, &default_config(), &mut h2),
            ARC_OK
        );
        let w_before = w;
        assert_eq!(
            arc_controller_step(h1, &m, &r, 1e-3, &mut w),
            ARC_ERR_NOT_INITIALIZED
        );
        assert_eq!(w, w_before, "nothing written");
        assert_eq!(arc_controller_status(h1, &mut st), ARC_ERR_NOT_INITIALIZED);
        assert_eq!(arc_controller_config(h1, &mut cfg), ARC_ERR_NOT_INITIALIZED);
        assert_eq!(arc_controller_reset(h1), ARC_ERR_NOT_INITIALIZED);
        let g = default_config().gains;
        assert_eq!(arc_controller_set_gains(h1, &g), ARC_ERR_NOT_INITIALIZED);
        // The second handle is whole and flies.
        assert_eq!(arc_controller_step(h2, &m, &r, 1e-3, &mut w), ARC_OK);
    }
}

#[test]
fn a_stray_write_into_the_configuration_is_noticed_and_set_calls_keep_the_seal() {
    let mut mem = block(arc_controller_size());
    let h = controller(&mut mem);
    let (m, r) = hover_input();
    let mut w = ArcCommands::default();
    let cfg = default_config();
    unsafe {
        // Changes through the API keep the handle whole.
        let mut g = cfg.gains;
        g.k2 = 3.0;
        assert_eq!(arc_controller_set_gains(h, &g), ARC_OK);
        let mut o = cfg.outer;
        o.tilt_max = 0.3;
        assert_eq!(arc_controller_set_outer_gains(h, &o), ARC_OK);
        let mut b = cfg.bounds;
        b.theta0[0] = b.theta_max[0];
        assert_eq!(arc_controller_set_bounds(h, &b), ARC_OK);
        assert_eq!(arc_controller_step(h, &m, &r, 1e-3, &mut w), ARC_OK);
        // One bit of g flipped in place (found by its value: g is stored once in the body).
        let words = mem.as_mut_ptr();
        let n = arc_controller_size() / 8;
        let at = (2..n)
            .find(|&i| f64::from_bits(*words.add(i)) == cfg.g)
            .unwrap_or(0);
        assert!(at >= 2, "g in the body");
        *words.add(at) ^= 1;
        assert_eq!(
            arc_controller_step(h, &m, &r, 1e-3, &mut w),
            ARC_ERR_NOT_INITIALIZED
        );
        *words.add(at) ^= 1;
        assert_eq!(arc_controller_step(h, &m, &r, 1e-3, &mut w), ARC_OK);
    }
}

// The PX4-structured baseline (`arc_px4_*`).

fn default_px4_config() -> ArcPx4Config {
    let mut c = ArcPx4Config::default();
    assert_eq!(unsafe { arc_px4_config_default(&qball2(), &mut c) }, ARC_OK);
    c
}

fn px4(mem: &mut [u64], cfg: &ArcPx4Config) -> *mut ArcPx4Controller {
    let mut h = core::ptr::null_mut();
    let code = unsafe { arc_px4_init(mem.as_mut_ptr().cast(), mem.len() * 8, cfg, &mut h) };
    assert_eq!(code, ARC_OK);
    assert_eq!(h.cast::<u64>(), mem.as_mut_ptr());
    h
}

#[test]
fn px4_queries_defaults_and_storage() {
    assert_eq!(ARC_FFI_ABI_VERSION, 9);
    let (size, align) = (arc_px4_size(), arc_px4_align());
    assert!(size > 16 && size <= ARC_PX4_STORAGE);
    assert!(align.is_power_of_two() && align >= 8 && ARC_STORAGE_ALIGN % align == 0);
    assert_eq!(size % align, 0);
    let c = default_px4_config();
    let core = ctl::Px4Config::for_vehicle(&Vehicle::qball2());
    assert_eq!(c.to_core(), Ok(core));
    assert_eq!(ArcPx4Config::from_core(&core), c);
    assert_eq!(c.gains.mpc_xy_p, 0.95);
    assert_eq!(c.hte.thr_range, 0.5);
    assert_eq!(c.hover_thrust, Vehicle::qball2().hover_collective());
    let mut out = ArcPx4Config::default();
    let mut v = qball2();
    v.mass = -1.0;
    unsafe {
        assert_eq!(arc_px4_config_default(&v, &mut out), ARC_ERR_INVALID);
        assert_eq!(out, ArcPx4Config::default(), "nothing written");
        assert_eq!(
            arc_px4_config_default(core::ptr::null(), &mut out),
            ARC_ERR_NULL
        );
        assert_eq!(
            arc_px4_config_default(&qball2(), core::ptr::null_mut()),
            ARC_ERR_NULL
        );
    }
}

#[test]
fn px4_structs_follow_the_core_tables_and_round_trip() {
    for (c, params, n) in [
        ("ArcPx4Gains", ctl::Px4Gains::PARAMS, PX4_GAINS_N),
        ("ArcPx4HteParams", ctl::HteParams::PARAMS, PX4_HTE_N),
    ] {
        let fields = header_doubles(c);
        let table: Vec<&str> = params.iter().map(|p| p.field).collect();
        assert_eq!(fields.len(), n, "{c}");
        assert_eq!(fields[..], table[..n], "{c} mirrors its table");
        assert_eq!(n, table.len(), "{c}: every row of this ABI version");
    }
    let mut g = ctl::Px4Gains::default();
    let v: Vec<f64> = (0..PX4_GAINS_N).map(|i| 1.0 + i as f64).collect();
    g.set_values(&v);
    let cg = ArcPx4Gains::from_core(&g);
    assert_eq!((cg.mpc_xy_p, cg.ref_yaw_accel), (1.0, PX4_GAINS_N as f64));
    assert_eq!(cg.to_core(), g);
    let mut h = ctl::HteParams::default();
    let v: Vec<f64> = (0..PX4_HTE_N).map(|i| 0.5 + i as f64).collect();
    h.set_values(&v);
    let ch = ArcPx4HteParams::from_core(&h);
    assert_eq!((ch.ht_noise, ch.valid_time), (0.5, 8.5));
    assert_eq!(ch.to_core(), h);
    for (name, code) in [
        ("GROUNDED", ARC_HTE_GROUNDED),
        ("NO_ACCELERATION", ARC_HTE_NO_ACCELERATION),
        ("FUSED", ARC_HTE_FUSED),
        ("REJECTED", ARC_HTE_REJECTED),
    ] {
        let define = format!("#define ARC_HTE_{name} {code}\n");
        assert!(HEADER.contains(&define), "{define}");
    }
}

#[test]
fn px4_init_checks_its_pointers_the_size_and_the_configuration() {
    let cfg = default_px4_config();
    let size = arc_px4_size();
    let mut mem = block(size);
    let base = mem.as_mut_ptr().cast::<u8>();
    let mut h = core::ptr::null_mut();
    unsafe {
        assert_eq!(
            arc_px4_init(core::ptr::null_mut(), size, &cfg, &mut h),
            ARC_ERR_NULL
        );
        assert_eq!(
            arc_px4_init(base.cast(), size, core::ptr::null(), &mut h),
            ARC_ERR_NULL
        );
        assert_eq!(
            arc_px4_init(base.cast(), size, &cfg, core::ptr::null_mut()),
            ARC_ERR_NULL
        );
        assert_eq!(
            arc_px4_init(base.add(4).cast(), size, &cfg, &mut h),
            ARC_ERR_MISALIGNED
        );
        assert_eq!(
            arc_px4_init(base.cast(), size - 1, &cfg, &mut h),
            ARC_ERR_TOO_SMALL
        );
        let mut raw = block(size_of::<ArcPx4Config>() + 8);
        let p = raw.as_mut_ptr().cast::<u8>().add(1).cast::<ArcPx4Config>();
        p.write_unaligned(cfg);
        assert_eq!(
            arc_px4_init(base.cast(), size, p, &mut h),
            ARC_ERR_MISALIGNED
        );
        assert!(h.is_null(), "no handle on error");
    }
    // A good instance, then configurations the core refuses: each is refused here without a
    // panic, and unseats the instance the block held.
    let h = px4(&mut mem, &cfg);
    let (m, r) = hover_input();
    let mut w = ArcCommands::default();
    let mut bad = [cfg; 9];
    bad[0].gains.mpc_xy_p = f64::NAN;
    bad[1].gains.mpc_thr_min = bad[1].gains.mpc_thr_max;
    bad[2].hover_thrust = 1.0;
    bad[3].hte.thr_range = 0.0;
    bad[4].theta_nominal[2] = 0.0;
    bad[5].g = 1e300;
    bad[6].safety.land_detector = 2;
    bad[7].safety.reserved = 1;
    bad[8].gains.mc_rollrate_p = 1e200;
    for c in bad {
        unsafe {
            assert_eq!(
                arc_px4_step(h, &m, core::ptr::null(), &r, 1e-3, &mut w),
                ARC_OK
            );
            let mut h2 = core::ptr::null_mut();
            let code = arc_px4_init(mem.as_mut_ptr().cast(), mem.len() * 8, &c, &mut h2);
            assert_eq!(code, ARC_ERR_INVALID, "{c:?}");
            assert!(h2.is_null());
            assert_eq!(
                arc_px4_step(h, &m, core::ptr::null(), &r, 1e-3, &mut w),
                ARC_ERR_NOT_INITIALIZED
            );
        }
        assert_eq!(px4(&mut mem, &cfg), h);
    }
}

#[test]
fn px4_handles_of_other_kinds_and_bad_pointers_are_refused_before_anything_is_done() {
    let (m, r) = hover_input();
    let sentinel = ArcCommands { w: [-7.0; 4] };
    let mut w = sentinel;
    let mut st = ArcPx4Status::default();
    let mut cfg = ArcPx4Config::default();
    let accel = [0.0; 3];
    // Never initialised, an ARC controller's handle, null, misaligned.
    let mut raw = block(arc_px4_size());
    let fresh = raw.as_mut_ptr().cast::<ArcPx4Controller>();
    let mut cmem = block(arc_controller_size().max(arc_px4_size()));
    let arc = controller(&mut cmem).cast::<ArcPx4Controller>();
    let odd = unsafe {
        raw.as_mut_ptr()
            .cast::<u8>()
            .add(4)
            .cast::<ArcPx4Controller>()
    };
    for (h, want) in [
        (fresh, ARC_ERR_NOT_INITIALIZED),
        (arc, ARC_ERR_NOT_INITIALIZED),
        (core::ptr::null_mut(), ARC_ERR_NULL),
        (odd, ARC_ERR_MISALIGNED),
    ] {
        unsafe {
            assert_eq!(arc_px4_step(h, &m, accel.as_ptr(), &r, 1e-3, &mut w), want);
            assert_eq!(arc_px4_status(h, &mut st), want);
            assert_eq!(arc_px4_config(h, &mut cfg), want);
            assert_eq!(arc_px4_reset(h), want);
        }
    }
    // A good handle with bad argument pointers.
    let mut mem = block(arc_px4_size());
    let h = px4(&mut mem, &default_px4_config());
    let mut before = ArcPx4Status::default();
    let mut after = ArcPx4Status::default();
    unsafe {
        assert_eq!(arc_px4_status(h, &mut before), ARC_OK);
        let null_m: *const ArcMeasurement = core::ptr::null();
        assert_eq!(
            arc_px4_step(h, null_m, accel.as_ptr(), &r, 1e-3, &mut w),
            ARC_ERR_NULL
        );
        assert_eq!(
            arc_px4_step(h, &m, accel.as_ptr(), core::ptr::null(), 1e-3, &mut w),
            ARC_ERR_NULL
        );
        assert_eq!(
            arc_px4_step(h, &m, accel.as_ptr(), &r, 1e-3, core::ptr::null_mut()),
            ARC_ERR_NULL
        );
        let mut rawa = block(4 * 8);
        let pa = rawa.as_mut_ptr().cast::<u8>().add(3).cast::<f64>();
        assert_eq!(
            arc_px4_step(h, &m, pa, &r, 1e-3, &mut w),
            ARC_ERR_MISALIGNED
        );
        let mut rawo = block(size_of::<ArcCommands>() + 8);
        let po = rawo.as_mut_ptr().cast::<u8>().add(2).cast::<ArcCommands>();
        assert_eq!(
            arc_px4_step(h, &m, accel.as_ptr(), &r, 1e-3, po),
            ARC_ERR_MISALIGNED
        );
        assert_eq!(arc_px4_status(h, core::ptr::null_mut()), ARC_ERR_NULL);
        assert_eq!(arc_px4_config(h, core::ptr::null_mut()), ARC_ERR_NULL);
        assert_eq!(arc_px4_status(h, &mut after), ARC_OK);
        // An unusable dt is the core's rejection: the held command, ARC_INPUT_REJECTED.
        assert_eq!(
            arc_px4_step(h, &m, accel.as_ptr(), &r, f64::NAN, &mut w),
            ARC_INPUT_REJECTED
        );
        assert_eq!(w.w, [0.0; 4]);
    }
    assert_eq!(before, after, "controller untouched by the refused calls");
    assert_eq!(cfg, ArcPx4Config::default(), "never written");
}

/// The paper's scenario (payload at `steps / 2`) with the PX4 baseline: through the Rust API,
/// with the plant's true acceleration (the mean over the last period, as arc-core's simulator
/// gives it), and the same inputs through the C ABI, `accel` replaced by `feed(k, a)` for both
/// (None: NULL for the C ABI, NaN for the core). Returns both status after every period.
fn fly_px4_both(
    steps: usize,
    feed: impl Fn(usize, [f64; 3]) -> Option<[f64; 3]>,
) -> Vec<(ArcPx4Status, ctl::Px4Status)> {
    let mut mem = block(arc_px4_size());
    let h = px4(&mut mem, &default_px4_config());
    let v = Vehicle::qball2();
    let mut plant = Plant::new(v, 1).unwrap();
    let mut ctrl = ctl::Px4Controller::for_vehicle(&v).unwrap();
    let flat = CoreProfile::constant(0.0).unwrap();
    let mut z = flat;
    z.push(Setpoint::Step { at: 1.0, to: 1.0 }).unwrap();
    let mut reference = ReferenceGenerator::new([flat, flat, z, flat], 4.0, 1e-3).unwrap();
    let mut s = [0.0; 12];
    let mut prev_v = [0.0; 3];
    let mut out = Vec::new();
    for k in 0..steps {
        if k == steps / 2 {
            plant.attach(Payload::new(0.4, [0.0; 3]).unwrap());
        }
        let vel = [s[3], s[4], s[5]];
        let a = [0, 1, 2].map(|i| (vel[i] - prev_v[i]) / 1e-3);
        prev_v = vel;
        let fed = feed(k, a);
        let m = Measurement::from_state(&s).with_acceleration(fed.unwrap_or([f64::NAN; 3]));
        let r = reference.sample();
        let wr = ctrl.step(&m, &r, 1e-3);
        let cm = ArcMeasurement {
            position: m.position,
            velocity: m.velocity,
            euler: m.euler,
            body_rates: m.body_rates,
        };
        let cr = ArcReference::from_core(&r);
        let ap = fed.as_ref().map_or(core::ptr::null(), |a| a.as_ptr());
        let mut w = ArcCommands::default();
        let mut st = ArcPx4Status::default();
        unsafe {
            assert_eq!(arc_px4_step(h, &cm, ap, &cr, 1e-3, &mut w), ARC_OK);
            assert_eq!(arc_px4_status(h, &mut st), ARC_OK);
        }
        assert_eq!(w.w.map(f64::to_bits), wr.map(f64::to_bits), "period {k}");
        out.push((st, *ctrl.status()));
        s = plant.step(&s, &wr, 1e-3).unwrap();
        reference.advance();
    }
    out
}

#[test]
fn px4_step_through_the_c_abi_is_the_core_step_bit_for_bit() {
    let n = 12_000;
    let flown = fly_px4_both(n, |_, a| Some(a));
    for (c, core) in &flown {
        assert_eq!(*c, ArcPx4Status::from_core(core));
    }
    let (last, core) = flown[n - 1];
    assert_eq!(last.hte_hover_thrust, core.hte.hover_thrust);
    // The estimator fused and followed the payload: the QBall2 hovers at 0.354, at 0.435 with
    // the 0.4 kg.
    assert!(flown.iter().any(|(c, _)| c.hte_state == ARC_HTE_FUSED));
    assert!(last.hte_hover_thrust > 0.39, "{}", last.hte_hover_thrust);
    assert!(last.hte_variance > 0.0 && last.hte_variance < 0.01);
}

#[test]
fn px4_without_an_acceleration_freezes_the_estimator() {
    // Airborne with the acceleration until 3 s, then none (NULL through the C ABI, NaN for the
    // core): the estimate stays where it was, is not valid, and says why.
    let n = 9_000;
    let cut = 3_000;
    let flown = fly_px4_both(n, |k, a| (k < cut).then_some(a));
    let (at_cut, _) = flown[cut - 1];
    assert!(flown[..cut]
        .iter()
        .any(|(c, _)| c.hte_state == ARC_HTE_FUSED));
    for (c, core) in &flown[cut..] {
        assert_eq!(*c, ArcPx4Status::from_core(core));
        assert_eq!(c.hte_state, ARC_HTE_NO_ACCELERATION);
        assert_eq!(c.hte_valid, 0);
        assert_eq!(
            c.hte_hover_thrust.to_bits(),
            at_cut.hte_hover_thrust.to_bits()
        );
        assert_eq!(c.hte_variance.to_bits(), at_cut.hte_variance.to_bits());
    }
    // A NaN vertical component through the C ABI freezes it the same way.
    let nan = fly_px4_both(n, |k, a| {
        Some(if k < cut { a } else { [0.0, 0.0, f64::NAN] })
    });
    for ((a, _), (b, _)) in flown.iter().zip(&nan) {
        assert_eq!(a, b);
    }
}

#[test]
fn px4_reset_config_and_a_stray_write_are_handled_like_the_controller_s() {
    let mut cfg = default_px4_config();
    // A value found nowhere else in the instance.
    cfg.gains.mpc_veld_lp = 5.123_456_789;
    let mut mem = block(arc_px4_size());
    let h = px4(&mut mem, &cfg);
    let (m, r) = hover_input();
    let mut w = ArcCommands::default();
    let mut got = ArcPx4Config::default();
    let mut st0 = ArcPx4Status::default();
    let mut st = ArcPx4Status::default();
    unsafe {
        assert_eq!(arc_px4_status(h, &mut st0), ARC_OK);
        assert_eq!(arc_px4_config(h, &mut got), ARC_OK);
        assert_eq!(got, cfg);
        for _ in 0..10 {
            assert_eq!(
                arc_px4_step(h, &m, [0.0; 3].as_ptr(), &r, 1e-3, &mut w),
                ARC_OK
            );
        }
        assert_eq!(arc_px4_reset(h), ARC_OK);
        assert_eq!(arc_px4_status(h, &mut st), ARC_OK);
        assert_eq!(st, st0, "back to the initial state");
        // One bit of that gain flipped in place.
        let words = mem.as_mut_ptr();
        let n = arc_px4_size() / 8;
        let at = (2..n)
            .find(|&i| f64::from_bits(*words.add(i)) == cfg.gains.mpc_veld_lp)
            .unwrap_or(0);
        assert!(at >= 2, "the gain in the body");
        *words.add(at) ^= 1;
        assert_eq!(
            arc_px4_step(h, &m, core::ptr::null(), &r, 1e-3, &mut w),
            ARC_ERR_NOT_INITIALIZED
        );
        assert_eq!(arc_px4_status(h, &mut st), ARC_ERR_NOT_INITIALIZED);
        *words.add(at) ^= 1;
        assert_eq!(
            arc_px4_step(h, &m, core::ptr::null(), &r, 1e-3, &mut w),
            ARC_OK
        );
    }
}

/// A step of `to` at `at` s as the only change of a profile.
fn step_profile(at: f64, to: f64) -> ArcProfile {
    let mut p = ArcProfile {
        count: 1,
        ..Default::default()
    };
    p.items[0] = ArcSetpoint {
        kind: ARC_SETPOINT_STEP,
        reserved: 0,
        at,
        to,
        rate: 0.0,
    };
    p
}

#[test]
fn a_flight_measured_in_ned_gives_the_commands_of_the_same_flight_in_the_controllers_frame() {
    // Up 1 m, 1 m north-ish, 0.5 m sideways, a 0.5 rad turn: every axis and the attitude move.
    let profiles = ArcProfiles {
        x: step_profile(2.0, 1.0),
        y: step_profile(3.0, -0.5),
        z: step_profile(1.0, 1.0),
        psi: step_profile(4.0, 0.5),
    };
    let mut mem = [block(arc_controller_size()), block(arc_controller_size())];
    let [ma, mb] = &mut mem;
    let (ca, cb) = (controller(ma), controller(mb));
    let mut rmem = block(arc_reference_size());
    let mut g = core::ptr::null_mut();
    unsafe {
        assert_eq!(
            arc_reference_init(
                rmem.as_mut_ptr().cast(),
                rmem.len() * 8,
                &profiles,
                4.0,
                1e-3,
                &mut g
            ),
            ARC_OK
        );
    }
    let plant = Plant::new(Vehicle::qball2(), 1).unwrap();
    let (mut sa, mut sb) = ([0.0; 12], [0.0; 12]);
    let (mut worst, mut tilt) = (0.0_f64, 0.0_f64);
    for _ in 0..12_000 {
        let mut r = ArcReference::default();
        let (mut wa, mut wb) = (ArcCommands::default(), ArcCommands::default());
        unsafe {
            assert_eq!(arc_reference_sample(g, &mut r), ARC_OK);
            // A: the controller's own frame.
            let mut m = ArcMeasurement::default();
            assert_eq!(
                arc_measurement_from_state(&ArcState { s: sa }, &mut m),
                ARC_OK
            );
            assert_eq!(arc_controller_step(ca, &m, &r, 1e-3, &mut wa), ARC_OK);
            // B: the same flight as an autopilot sees it, NED in, converted at the boundary.
            let mut mb = ArcMeasurement::default();
            let mut ned = ArcNedMeasurement::default();
            let (mut rn, mut rb) = (ArcReference::default(), ArcReference::default());
            assert_eq!(
                arc_measurement_from_state(&ArcState { s: sb }, &mut mb),
                ARC_OK
            );
            assert_eq!(
                arc_measurement_to_ned(&mb, core::ptr::null(), &mut ned),
                ARC_OK
            );
            assert_eq!(arc_reference_from_ned(&r, &mut rn), ARC_OK);
            let mut m_in = ArcMeasurement::default();
            let mut accel = [0.0; 3];
            assert_eq!(
                arc_measurement_from_ned(&ned, &mut m_in, accel.as_mut_ptr()),
                ARC_OK
            );
            assert!(
                accel.iter().all(|v| v.is_nan()),
                "no acceleration given, none out"
            );
            assert_eq!(arc_reference_from_ned(&rn, &mut rb), ARC_OK);
            assert_eq!(rb, r, "the reference converts exactly");
            assert_eq!(arc_controller_step(cb, &m_in, &rb, 1e-3, &mut wb), ARC_OK);
            assert_eq!(arc_reference_advance(g), ARC_OK);
        }
        for (a, b) in wa.w.iter().zip(&wb.w) {
            worst = worst.max((a - b).abs());
        }
        tilt = tilt.max(sa[6].abs()).max(sa[7].abs());
        sa = plant.step(&sa, &wa.w, 1e-3).unwrap();
        sb = plant.step(&sb, &wb.w, 1e-3).unwrap();
    }
    // The quaternion round trip rounds the angles (~1e-16 rad); nothing else differs.
    assert!(worst < 1e-12, "largest command difference {worst:e}");
    assert!(tilt > 0.01, "the flight tilted: {tilt}");
    for (a, b) in sa.iter().zip(&sb) {
        assert!((a - b).abs() < 1e-12, "{sa:?} vs {sb:?}");
    }
    assert!((sa[0] - 1.0).abs() < 0.01 && (sa[1] + 0.5).abs() < 0.01 && (sa[8] - 0.5).abs() < 0.01);
}

#[test]
fn the_qball2_maps_onto_ardupilots_plus_and_px4_parameters() {
    let v = qball2();
    let mut o = ArcMotorOrder::default();
    unsafe {
        assert_eq!(
            arc_motor_order(&v, ARC_FRAME_ARDUPILOT_QUAD_PLUS, &mut o),
            ARC_OK
        );
        assert_eq!(o.rotor, [3, 2, 1, 0]);
        assert_eq!(
            arc_motor_order(&v, ARC_FRAME_QUAD_X, &mut o),
            ARC_ERR_INVALID
        );
        assert_eq!(arc_motor_order(&v, 99, &mut o), ARC_ERR_INVALID);
        let (px, py, km) = (
            [0.0, 0.0, 0.2, -0.2],
            [0.2, -0.2, 0.0, 0.0],
            [0.05, 0.05, -0.05, -0.05],
        );
        let mut p = ArcMotorOrder::default();
        assert_eq!(
            arc_motor_order_px4(&v, px.as_ptr(), py.as_ptr(), km.as_ptr(), &mut p),
            ARC_OK
        );
        assert_eq!(p, o);
        let bad = [0.05, 0.05, 0.05, -0.05];
        assert_eq!(
            arc_motor_order_px4(&v, px.as_ptr(), py.as_ptr(), bad.as_ptr(), &mut p),
            ARC_ERR_INVALID,
            "a rotor turning the wrong way"
        );
        // Hover: every motor at the hover thrust; a roll command moves motors 1 and 2 only.
        let w = ArcCommands {
            w: [0.6, 0.6, 0.7, 0.5],
        };
        let mut t = [0.0; 4];
        assert_eq!(arc_px4_actuator_motors(&o, &w, t.as_mut_ptr()), ARC_OK);
        assert_eq!(t, [0.5 * 0.5, 0.7 * 0.7, 0.6 * 0.6, 0.6 * 0.6]);
        let mut x = 0.0;
        assert_eq!(arc_px4_motor_signal(0.49, 1.0, &mut x), ARC_OK);
        assert!((x - 0.7).abs() < 1e-15);
        assert_eq!(arc_px4_motor_signal(0.49, 0.0, &mut x), ARC_OK);
        assert_eq!(x, 0.49);
        assert_eq!(arc_px4_motor_signal(0.49, -0.1, &mut x), ARC_ERR_INVALID);
        let mut ap = ArcArduPilotThrust::default();
        assert_eq!(arc_ardupilot_thrust_default(&mut ap), ARC_OK);
        assert_eq!((ap.thst_expo, ap.spin_min, ap.spin_max), (0.65, 0.15, 0.95));
        let mut a = [0.0; 4];
        assert_eq!(arc_ardupilot_actuators(&o, &w, &ap, a.as_mut_ptr()), ARC_OK);
        for (level, thrust) in a.iter().zip(t) {
            let x = (level - 0.15) / 0.8;
            assert!((0.65 * x * x + 0.35 * x - thrust).abs() < 1e-15);
        }
        let nan = ArcCommands {
            w: [0.5, f64::NAN, 0.5, 0.5],
        };
        assert_eq!(
            arc_px4_actuator_motors(&o, &nan, t.as_mut_ptr()),
            ARC_ERR_INVALID
        );
        let dup = ArcMotorOrder {
            rotor: [0, 0, 1, 2],
        };
        assert_eq!(
            arc_px4_actuator_motors(&dup, &w, t.as_mut_ptr()),
            ARC_ERR_INVALID
        );
        let five = ArcMotorOrder {
            rotor: [0, 1, 2, 4],
        };
        assert_eq!(
            arc_ardupilot_actuators(&five, &w, &ap, a.as_mut_ptr()),
            ARC_ERR_INVALID
        );
        ap.spin_min = 0.96;
        assert_eq!(
            arc_ardupilot_actuators(&o, &w, &ap, a.as_mut_ptr()),
            ARC_ERR_INVALID
        );
    }
}

#[test]
fn quaternions_off_unit_length_are_refused_and_nothing_is_written() {
    let mut ned = ArcNedMeasurement {
        attitude: [1.0, 0.0, 0.0, 0.0],
        ..Default::default()
    };
    let mut m = ArcMeasurement::default();
    unsafe {
        ned.attitude = [1.0005, 0.0, 0.0, 0.0];
        assert_eq!(
            arc_measurement_from_ned(&ned, &mut m, core::ptr::null_mut()),
            ARC_OK
        );
        assert_eq!(m.euler, [0.0; 3], "normalised within the tolerance");
        m.euler = [9.0; 3];
        ned.attitude = [1.01, 0.0, 0.0, 0.0];
        assert_eq!(
            arc_measurement_from_ned(&ned, &mut m, core::ptr::null_mut()),
            ARC_ERR_INVALID
        );
        ned.attitude = [f64::NAN, 0.0, 0.0, 1.0];
        assert_eq!(
            arc_measurement_from_ned(&ned, &mut m, core::ptr::null_mut()),
            ARC_ERR_INVALID
        );
        assert_eq!(m.euler, [9.0; 3], "nothing written");
        assert_eq!(
            arc_measurement_from_ned(core::ptr::null(), &mut m, core::ptr::null_mut()),
            ARC_ERR_NULL
        );
    }
}

#[test]
fn the_air_in_the_sil_plant_is_the_cores_bit_for_bit() {
    let mut mem = block(arc_plant_size());
    let p = sil_plant(&mut mem);
    let (mut ge, mut dr) = (ArcGroundEffect::default(), ArcDrag::default());
    let mut core = Plant::new(Vehicle::qball2(), 1).unwrap();
    unsafe {
        assert_eq!(arc_ground_effect_default(&mut ge), ARC_OK);
        assert_eq!(arc_drag_default(&mut dr), ARC_OK);
        assert_eq!(arc_plant_set_air(p, &ge, &dr), ARC_OK);
        assert_eq!(arc_plant_set_air_velocity(p, 2.0, -1.0, 0.0), ARC_OK);
    }
    assert_eq!(ge.to_core(), GroundEffectConfig::default());
    assert_eq!(dr.to_core(), DragConfig::default());
    core.set_aero(Aero {
        ground_effect: Some(GroundEffectConfig::default()),
        drag: Some(DragConfig::default()),
    })
    .unwrap();
    core.set_air_velocity([2.0, -1.0, 0.0]).unwrap();
    // Lifting off through ground effect into a side wind.
    let mut s = ArcState::default();
    let mut cs = s.s;
    let w = ArcCommands { w: [0.66; 4] };
    for _ in 0..1500 {
        unsafe {
            let sp: *mut ArcState = &mut s;
            assert_eq!(arc_plant_step(p, sp, &w, 1e-3, sp), ARC_OK);
        }
        cs = core.advance(&cs, &w.w, 1e-3).unwrap();
        assert_eq!(s.s, cs);
    }
    assert!(
        s.s[2] > 0.1 && s.s[3] != 0.0,
        "up and pushed by the air: {:?}",
        s.s
    );
    // The air off again: the paper's plant, bit for bit.
    let off = Plant::new(Vehicle::qball2(), 1).unwrap();
    let mut b = ArcState::default();
    unsafe {
        assert_eq!(
            arc_plant_set_air(p, core::ptr::null(), core::ptr::null()),
            ARC_OK
        );
        let sp: *mut ArcState = &mut b;
        assert_eq!(arc_plant_step(p, sp, &w, 1e-3, sp), ARC_OK);
    }
    assert_eq!(off.step(&[0.0; 12], &w.w, 1e-3).unwrap(), b.s);
    // Refused, nothing changed: ground effect on a vehicle without rotor radii, a clip at the
    // singularity, a negative drag, a NaN wind.
    let mut bare = block(arc_plant_size());
    let mut unsized_rotors = qball2();
    assert_eq!(unsized_rotors.rotor_radius, 0.127);
    unsized_rotors.rotor_radius = 0.0;
    let mut q = core::ptr::null_mut();
    unsafe {
        let n = bare.len() * 8;
        let code = arc_plant_init(bare.as_mut_ptr().cast(), n, &unsized_rotors, 1, &mut q);
        assert_eq!(code, ARC_OK);
        assert_eq!(
            arc_plant_set_air(q, &ge, core::ptr::null()),
            ARC_ERR_INVALID
        );
        assert_eq!(arc_plant_set_air(q, core::ptr::null(), &dr), ARC_OK);
    }
    let clip = ArcGroundEffect { min_height: 0.25 };
    let bad_dr = ArcDrag {
        rotor_z: -1.0,
        ..dr
    };
    unsafe {
        assert_eq!(
            arc_plant_set_air(p, &clip, core::ptr::null()),
            ARC_ERR_INVALID
        );
        assert_eq!(
            arc_plant_set_air(p, core::ptr::null(), &bad_dr),
            ARC_ERR_INVALID
        );
        assert_eq!(
            arc_plant_set_air_velocity(p, f64::NAN, 0.0, 0.0),
            ARC_ERR_INVALID
        );
        let sp: *mut ArcState = &mut b;
        let before = b;
        assert_eq!(arc_plant_step(p, sp, &w, 1e-3, sp), ARC_OK);
        assert_eq!(
            off.step(&before.s, &w.w, 1e-3).unwrap(),
            b.s,
            "still the air off"
        );
    }
}

#[test]
fn vehicles_of_any_layout_cross_the_abi_and_hover_on_their_own_allocation() {
    // The X layout from the same constants, and the Crazyflie's rotors one by one.
    let mut x = qball2();
    x.layout = ARC_LAYOUT_X;
    let core_x = x.to_core().unwrap();
    assert_eq!(core_x.uniform().map(|u| u.layout), Some(Layout::X));
    assert_eq!(ArcVehicle::from_core(&core_x), {
        let mut w = x;
        w.rotors = rotors_from_core(core_x.rotors());
        w
    });
    let mut rotors = Layout::X.rotors(12.0, 0.4, 0.2);
    rotors[0].ct = 11.0;
    rotors[1].x *= 1.2;
    let cf = Vehicle::from_rotors(1.73, Vehicle::qball2().inertia(), rotors, 9.81).unwrap();
    let c = ArcVehicle::from_core(&cf);
    assert_eq!(c.layout, ARC_LAYOUT_ROTORS);
    assert_eq!(c.to_core(), Ok(cf));
    for v in [x, c] {
        // The configuration carries the vehicle's rotors; the hover command is the vehicle's.
        let mut cfg = ArcConfig::default();
        assert_eq!(unsafe { arc_config_default(&v, &mut cfg) }, ARC_OK);
        assert_eq!(cfg.rotors, rotors_from_core(v.to_core().unwrap().rotors()));
        let mut mem = block(arc_controller_size());
        let mut h = core::ptr::null_mut();
        let code =
            unsafe { arc_controller_init(mem.as_mut_ptr().cast(), mem.len() * 8, &cfg, &mut h) };
        assert_eq!(code, ARC_OK);
        let (m, r) = hover_input();
        let mut w = ArcCommands::default();
        assert_eq!(
            unsafe { arc_controller_step(h, &m, &r, 1e-3, &mut w) },
            ARC_OK
        );
        let want = v.to_core().unwrap().hover_commands_w2();
        for (wi, h2) in w.w.iter().zip(&want) {
            assert!((wi * wi - h2).abs() < 1e-12, "{:?} vs {want:?}", w.w);
        }
        // The motor order follows the rotors: PX4's quad X is the X layout's own order.
        let mut o = ArcMotorOrder::default();
        let code = unsafe { arc_motor_order(&v, ARC_FRAME_QUAD_X, &mut o) };
        // The X, and the X with rotor 2 moved back (220°: within the tolerance of 225°).
        assert_eq!((code, o.rotor), (ARC_OK, [0, 1, 2, 3]));
        let code = unsafe { arc_motor_order(&v, ARC_FRAME_ARDUPILOT_QUAD_PLUS, &mut o) };
        assert_eq!(code, ARC_ERR_INVALID);
    }
    // Refused: an unknown layout, reserved bits, rotors that all turn one way, a config whose
    // rotors were never filled in.
    let mut bad = [c; 4];
    bad[0].layout = 3;
    bad[1].reserved = 1;
    for r in &mut bad[2].rotors {
        r.ccw = 1;
    }
    bad[3].rotors[1].ccw = 2;
    for v in bad {
        assert_eq!(v.to_core(), Err(ARC_ERR_INVALID));
    }
    let mut cfg = default_config();
    cfg.rotors = [ArcRotor::default(); 4];
    let mut mem = block(arc_controller_size());
    let mut h = core::ptr::null_mut();
    let code = unsafe { arc_controller_init(mem.as_mut_ptr().cast(), mem.len() * 8, &cfg, &mut h) };
    assert_eq!(code, ARC_ERR_INVALID);
}
