//! One RK4 step of the nonlinear plant (four evaluations of the vector field).

use std::hint::black_box;

use arc_core::{Plant, Vehicle};
use criterion::{criterion_group, criterion_main, Criterion};

fn rk4_step(c: &mut Criterion) {
    let plant = Plant::new(Vehicle::qball2(), 1).expect("valid plant");
    let mut s = [0.0; 12];
    s[2] = 1.0;
    s[6] = 0.05;
    s[9] = 0.3;
    let w = [0.6, 0.59, 0.61, 0.595];
    c.bench_function("plant_rk4_step", |b| {
        b.iter(|| plant.step(black_box(&s), black_box(&w), black_box(1e-3)))
    });
}

criterion_group!(benches, rk4_step);
criterion_main!(benches);
