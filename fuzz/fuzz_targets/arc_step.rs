//! Fuzz target: `arc_core::ArcController::step` over sequences of arbitrary measurements,
//! references and sample intervals, with arbitrary (validated) configurations and gain or bound
//! changes in flight.
//!
//! Asserted after every call, whatever the input: no panic; the rotor commands (returned and in
//! the status) are finite and in [0, 1]; every θ̂ (the estimate and the status's) is finite and
//! within [θ_min, θ_max] of the configuration in force; `reset` restores θ̂(0).
#![no_main]

use arc_core::control::{ArcConfig, ArcController, ArcGains, OuterPidGains};
use libfuzzer_sys::fuzz_target;
use quadarc_fuzz::{measurement, reference, vehicle, Input};

/// Control periods per input at most (records may repeat their sample up to 32 times).
const MAX_STEPS: usize = 4096;

fn gains(inp: &mut Input, base: ArcGains) -> ArcGains {
    let mut g = base;
    for slot in [
        &mut g.k1,
        &mut g.k2,
        &mut g.eps1,
        &mut g.gamma1,
        &mut g.k5,
        &mut g.k6,
        &mut g.eps2,
        &mut g.gamma2,
        &mut g.k9,
        &mut g.k10,
        &mut g.eps3,
        &mut g.gamma3,
        &mut g.k11,
        &mut g.k12,
        &mut g.eps4,
        &mut g.gamma4,
    ] {
        if inp.flag() {
            *slot = inp.value(0.0, 1000.0);
        }
    }
    g
}

fn outer(inp: &mut Input, base: OuterPidGains) -> OuterPidGains {
    let mut o = base;
    for slot in [
        &mut o.kp,
        &mut o.ki,
        &mut o.kd,
        &mut o.tilt_max,
        &mut o.integral_limit,
    ] {
        if inp.flag() {
            *slot = inp.value(0.0, 2.0);
        }
    }
    o
}

/// θ_min, θ_max and θ̂(0) around the nominal Θ (scaled by sane factors or anything at all).
fn bounds(inp: &mut Input, theta: [f64; 4]) -> ([f64; 4], [f64; 4], [f64; 4]) {
    let mut lo = [0.0; 4];
    let mut hi = [0.0; 4];
    let mut t0 = [0.0; 4];
    for i in 0..4 {
        lo[i] = theta[i] * inp.value(0.01, 1.0);
        hi[i] = theta[i] * inp.value(1.0, 100.0);
        t0[i] = lo[i] + (hi[i] - lo[i]) * inp.value(0.0, 1.0);
    }
    (lo, hi, t0)
}

/// `w` is what the call returned. The status's θ̂ is checked against the box too unless
/// `status_stale`: `set_bounds` changes the box and θ̂ between periods, and the last period's
/// snapshot keeps the θ̂ it had until a period updates it (a rejected period does not).
fn check(c: &ArcController, w: &[f64; 4], what: &str, status_stale: bool) {
    let cfg = c.config();
    for (i, v) in w.iter().chain(&c.status().w).enumerate() {
        assert!(
            v.is_finite() && (0.0..=1.0).contains(v),
            "{what}: command {} = {v} not finite in [0, 1]",
            i % 4
        );
    }
    let mut estimates = vec![(c.theta_hat(), "theta_hat")];
    if !status_stale {
        estimates.push((c.status().theta_hat, "status.theta_hat"));
    } else {
        assert!(
            c.status().theta_hat.iter().all(|t| t.is_finite()),
            "{what}: status.theta_hat not finite"
        );
    }
    for (th, label) in estimates {
        for i in 0..4 {
            let (lo, hi) = (cfg.theta_min[i], cfg.theta_max[i]);
            assert!(
                th[i].is_finite() && lo <= th[i] && th[i] <= hi,
                "{what}: {label}[{i}] = {} outside [{lo}, {hi}]",
                th[i]
            );
        }
    }
}

fuzz_target!(|data: &[u8]| {
    let mut inp = Input::new(data);
    let v = vehicle(&mut inp);
    let mut cfg = ArcConfig::for_vehicle(&v);
    let setup = inp.byte();
    if setup & 1 != 0 {
        cfg.gains = gains(&mut inp, cfg.gains);
    }
    if setup & 2 != 0 {
        cfg.outer = outer(&mut inp, cfg.outer);
    }
    if setup & 4 != 0 {
        (cfg.theta_min, cfg.theta_max, cfg.theta0) = bounds(&mut inp, v.theta());
    }
    // An invalid configuration must be refused, never panic.
    let Ok(mut c) = ArcController::new(cfg) else {
        return;
    };
    check(&c, &[0.0; 4], "new", false);
    let mut stale = false;
    let mut steps = 0;
    while !inp.is_empty() && steps < MAX_STEPS {
        let op = inp.byte();
        match op % 16 {
            // Changes in flight: refused or applied, never a panic, never θ̂ out of its box.
            0 => {
                let g = gains(&mut inp, c.config().gains);
                let _ = c.set_gains(g);
                check(&c, &c.status().w.clone(), "set_gains", stale);
            }
            1 => {
                let o = outer(&mut inp, c.config().outer);
                let _ = c.set_outer_gains(o);
                check(&c, &c.status().w.clone(), "set_outer_gains", stale);
            }
            2 => {
                let (lo, hi, t0) = bounds(&mut inp, v.theta());
                stale |= c.set_bounds(lo, hi, t0).is_ok();
                check(&c, &c.status().w.clone(), "set_bounds", stale);
            }
            3 => {
                c.reset();
                assert_eq!(
                    c.theta_hat(),
                    c.config().theta0,
                    "reset must restore theta0"
                );
                stale = false;
                check(&c, &c.status().w.clone(), "reset", stale);
            }
            _ => {
                let reps = 1 + (op / 16) as usize * 2;
                let m = measurement(&mut inp, false);
                let r = reference(&mut inp);
                let dt = inp.value(1e-4, 0.05);
                for _ in 0..reps {
                    let w = c.step(&m, &r, dt);
                    stale &= c.status().theta_hat != c.theta_hat();
                    check(&c, &w, "step", stale);
                    steps += 1;
                }
            }
        }
    }
});
