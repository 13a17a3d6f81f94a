//! The closed loop through `arc_core::sim::Flight`: ARC, four prefilters, one RK4 substep, the
//! metrics, ideal sensing, 1 kHz.
//!
//! `closed_loop_1s`: 1 s (1000 periods) of the paper's flight from t = 14.5 s (hover, +0.4 kg
//! at 15 s, recovery), airborne all along. `closed_loop_1s_maneuver`: 1 s of the manoeuvring
//! variant from t = 2 s (lateral and heading moves). `closed_loop_1s_sensing`: the first with
//! the QBall2-like sensing chain between plant and controller. `closed_loop_1s_cable` and
//! `closed_loop_1s_cable_steel`: the paper's flight with the 0.4 kg hanging on a 0.6 m cable
//! (hung at 2 s), the default nylon line and a 1 mm steel one, the same second. `paper_flight_30s`: the whole paper
//! simulation (30 000 periods, the first second resting on the floor), as a sweep flies it.

use std::hint::black_box;

use arc_benches::{
    cable_flight_at, maneuver_flight_at, paper_flight, paper_flight_at, paper_flight_sensing_at,
};
use arc_core::plant::cable::{DEFAULT_STIFFNESS, STEEL_STIFFNESS};
use arc_core::sim::{AnyController, Flight};
use criterion::{criterion_group, criterion_main, BatchSize, Criterion};

fn one_second(c: &mut Criterion, name: &str, start: &Flight<AnyController>) {
    c.bench_function(name, |b| {
        b.iter_batched(
            || start.clone(),
            |mut f| {
                let flown = f.run_for(black_box(1000), &mut ());
                assert_eq!(flown, 1000);
                f
            },
            BatchSize::SmallInput,
        )
    });
}

fn closed_loop(c: &mut Criterion) {
    one_second(c, "closed_loop_1s", &paper_flight_at(14.5));
    one_second(c, "closed_loop_1s_maneuver", &maneuver_flight_at(2.0));
    one_second(c, "closed_loop_1s_sensing", &paper_flight_sensing_at(14.5));
    one_second(
        c,
        "closed_loop_1s_cable",
        &cable_flight_at(14.5, DEFAULT_STIFFNESS),
    );
    one_second(
        c,
        "closed_loop_1s_cable_steel",
        &cable_flight_at(14.5, STEEL_STIFFNESS),
    );
}

fn whole_flight(c: &mut Criterion) {
    let mut g = c.benchmark_group("paper_flight");
    g.sample_size(20);
    g.bench_function("paper_flight_30s", |b| {
        b.iter(|| black_box(paper_flight(30.0, 15.0).run(&mut ())))
    });
    g.finish();
}

criterion_group!(benches, closed_loop, whole_flight);
criterion_main!(benches);
