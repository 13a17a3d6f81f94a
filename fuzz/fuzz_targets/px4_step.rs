//! Fuzz target: `arc_core::control::Px4Controller::step` (the PX4-structured baseline and its
//! hover-thrust estimator) over sequences of arbitrary measurements (the acceleration included:
//! NaN freezes the estimator), references and sample intervals, with arbitrary (validated)
//! parameters, hover thrusts and model vehicles, and resets in flight.
//!
//! Asserted after every call, whatever the input: no panic; the rotor commands (returned and in
//! the status) are finite and in [0, 1]; the hover thrust the velocity loop uses and the
//! estimator's estimate are finite and within the estimator's bounds; its variance is finite and
//! positive; `reset` restores the initial hover thrust.
#![no_main]

use arc_core::control::px4::hover_thrust::HteState;
use arc_core::control::{HteParams, Px4Config, Px4Controller, Px4Gains};
use libfuzzer_sys::fuzz_target;
use quadarc_fuzz::{measurement, reference, vehicle, Input};

/// Control periods per input at most (records may repeat their sample up to 32 times).
const MAX_STEPS: usize = 4096;

/// Each row of the two tables kept or set from the input (0 to 2× its default, or anything).
fn tables(inp: &mut Input, cfg: &mut Px4Config) {
    for p in Px4Gains::PARAMS {
        if inp.flag() {
            let v = inp.value(0.0, 2.0 * p.default.max(0.1));
            if let Some(s) = cfg.gains.param_mut(p.name) {
                s.fill(v);
            }
        }
    }
    for p in HteParams::PARAMS {
        if inp.flag() {
            let v = inp.value(0.0, 2.0 * p.default.max(0.1));
            if let Some(s) = cfg.hte.param_mut(p.name) {
                s.fill(v);
            }
        }
    }
    if inp.flag() {
        cfg.hover_thrust = inp.value(0.0, 1.0);
    }
}

fn check(c: &Px4Controller, w: &[f64; 4], what: &str) {
    for (i, v) in w.iter().chain(&c.status().w).enumerate() {
        assert!(
            v.is_finite() && (0.0..=1.0).contains(v),
            "{what}: command {} = {v} not finite in [0, 1]",
            i % 4
        );
    }
    let e = c.hover_thrust_estimator();
    let (lo, hi) = e.bounds();
    let s = c.status();
    for (label, h) in [
        ("estimate", e.hover_thrust()),
        ("status.hte", s.hte.hover_thrust),
        ("status.hover_thrust", s.hover_thrust),
    ] {
        assert!(
            h.is_finite() && lo <= h && h <= hi,
            "{what}: {label} {h} outside [{lo}, {hi}]"
        );
    }
    let p = e.status().variance;
    assert!(p.is_finite() && p > 0.0, "{what}: variance {p}");
    assert!(
        (s.hte.state as usize) < HteState::NAMES.len(),
        "{what}: state"
    );
}

fuzz_target!(|data: &[u8]| {
    let mut inp = Input::new(data);
    let v = vehicle(&mut inp);
    let mut cfg = Px4Config::for_vehicle(&v);
    if inp.flag() {
        tables(&mut inp, &mut cfg);
    }
    // An invalid configuration must be refused, never panic.
    let Ok(mut c) = Px4Controller::new(cfg) else {
        return;
    };
    let h0 = c.status().hover_thrust;
    check(&c, &[0.0; 4], "new");
    let mut steps = 0;
    while !inp.is_empty() && steps < MAX_STEPS {
        let op = inp.byte();
        match op % 16 {
            0 => {
                c.reset();
                assert_eq!(
                    c.status().hover_thrust,
                    h0,
                    "reset must restore the hover thrust"
                );
                check(&c, &c.status().w.clone(), "reset");
            }
            _ => {
                let reps = 1 + (op / 16) as usize * 2;
                let m = measurement(&mut inp, true);
                let r = reference(&mut inp);
                let dt = inp.value(1e-4, 0.05);
                for _ in 0..reps {
                    let w = c.step(&m, &r, dt);
                    check(&c, &w, "step");
                    steps += 1;
                }
            }
        }
    }
});
