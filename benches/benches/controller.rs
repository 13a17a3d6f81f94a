//! The ARC controller step (laws and mixer, prefilters not included), the PX4-structured
//! baseline's step beside it, and one update of the 8th-order reference prefilter.
//!
//! The controller is fed the inputs it met along the paper's flight (t ∈ [14.5, 15.5) s: hover,
//! payload attached at 15 s, recovery) and along a manoeuvring variant (lateral and heading
//! moves, attitude away from level), cycling through the 1000 recorded periods.

use std::hint::black_box;

use arc_benches::{
    maneuver_flight_at, paper_flight_at, paper_flight_px4_at, recorded_inputs,
    recorded_maneuver_inputs, recorded_px4_inputs, Inputs, DT,
};
use arc_core::control::{ArcController, Px4Controller};
use arc_core::reference::Prefilter;
use arc_core::sim::{AnyController, Flight};
use criterion::{criterion_group, criterion_main, Criterion};

fn arc_of(f: &Flight<AnyController>) -> ArcController {
    match f.controller() {
        AnyController::Arc(c) => *c,
        AnyController::Pid(_) | AnyController::Px4(_) => unreachable!("the fixtures fly ARC"),
    }
}

fn bench_steps(c: &mut Criterion, name: &str, mut ctrl: ArcController, inputs: &Inputs) {
    let n = inputs.meas.len();
    let mut k = 0;
    c.bench_function(name, |b| {
        b.iter(|| {
            let (m, r) = (&inputs.meas[k], &inputs.refs[k]);
            k = if k + 1 == n { 0 } else { k + 1 };
            ctrl.step(black_box(m), black_box(r), black_box(DT))
        })
    });
}

fn arc_step(c: &mut Criterion) {
    let inputs = recorded_inputs(14.5, 1000);
    bench_steps(c, "arc_step", arc_of(&paper_flight_at(14.5)), &inputs);
    let inputs = recorded_maneuver_inputs(2.0, 1000);
    bench_steps(
        c,
        "arc_step_maneuver",
        arc_of(&maneuver_flight_at(2.0)),
        &inputs,
    );
}

/// The PX4 baseline on its own paper flight, the same stretch as `arc_step`.
fn px4_step(c: &mut Criterion) {
    let inputs = recorded_px4_inputs(14.5, 1000);
    let AnyController::Px4(mut ctrl): AnyController = *paper_flight_px4_at(14.5).controller()
    else {
        unreachable!("the fixture flies the PX4 baseline")
    };
    let n = inputs.meas.len();
    let mut k = 0;
    c.bench_function("px4_step", |b| {
        b.iter(|| {
            let (m, r) = (&inputs.meas[k], &inputs.refs[k]);
            k = if k + 1 == n { 0 } else { k + 1 };
            Px4Controller::step(&mut ctrl, black_box(m), black_box(r), black_box(DT))
        })
    });
}

fn prefilter_update(c: &mut Criterion) {
    let mut p = Prefilter::new(4.0, DT).expect("valid prefilter");
    p.reset(0.0);
    let mut k: u64 = 0;
    c.bench_function("prefilter_update", |b| {
        b.iter(|| {
            // A square wave of period 2 s keeps the state away from subnormal numbers.
            let r = if (k / 1000) % 2 == 0 { 1.0 } else { 0.0 };
            k += 1;
            p.update(black_box(r), black_box(r));
            p.output()[0]
        })
    });
}

criterion_group!(benches, arc_step, px4_step, prefilter_update);
criterion_main!(benches);
