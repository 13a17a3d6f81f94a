//! Fuzz target: `arc_core::Plant::step` (and `derivative`) on arbitrary vehicles, payloads,
//! disturbances, rotor efficiencies, states, commands and dt, over sequences of steps that
//! feed each result into the next step, with payloads attached and released in between.
//!
//! Asserted: no panic, whatever the input (every call returns Ok or Err). In the sane domain
//! below (finite inputs of physically plausible size), the step must be Ok, finite, and not
//! below the floor when the floor is on.
#![no_main]

use arc_core::{Disturbance, Error, Payload, Plant, Vehicle};
use libfuzzer_sys::fuzz_target;
use nalgebra::Matrix3;
use quadarc_fuzz::{between, within, Input};

const MAX_STEPS: usize = 512;

/// The sane domain. Vehicles: mass in [0.5, 5] kg, inertia diagonal in [0.01, 1] kg m² with
/// off-diagonal terms at most 5 % of the smallest, cT in [1, 50] N, cQ in [0.01, 2] N m, arm in
/// [0.05, 0.5] m, g in [1, 20] m/s². Payload ≤ 2 kg within 0.5 m. |force| ≤ 20 N, |torque| ≤
/// 2 N m. State: |position| ≤ 1000 m, |velocity| ≤ 50 m/s, |roll| ≤ 1 rad, |pitch| ≤ π,
/// |yaw| ≤ 10 rad, |rates| ≤ 10 rad/s. Commands finite (clipped to [0, 1]). dt in [1e-4, 0.01] s.
struct Sane {
    vehicle: bool,
    payload: bool,
    disturbance: bool,
}

fn vehicle(inp: &mut Input) -> (Option<Vehicle>, bool) {
    if !inp.flag() {
        return (Some(Vehicle::qball2()), true);
    }
    let d: [f64; 3] = inp.values(0.01, 1.0);
    let off: [f64; 3] = inp.values(-0.0005, 0.0005);
    let inertia = Matrix3::new(
        d[0], off[0], off[1], off[0], d[1], off[2], off[1], off[2], d[2],
    );
    let (m, ct, cq, arm, g) = (
        inp.value(0.5, 5.0),
        inp.value(1.0, 50.0),
        inp.value(0.01, 2.0),
        inp.value(0.05, 0.5),
        inp.value(1.0, 20.0),
    );
    let min_d = d.iter().fold(f64::INFINITY, |a, &x| a.min(x));
    let sane = d.iter().all(|&x| between(x, 0.01, 1.0))
        && off
            .iter()
            .all(|&x| x.is_finite() && x.abs() <= 0.05 * min_d)
        && between(m, 0.5, 5.0)
        && between(ct, 1.0, 50.0)
        && between(cq, 0.01, 2.0)
        && between(arm, 0.05, 0.5)
        && between(g, 1.0, 20.0);
    match Vehicle::new(m, inertia, ct, cq, arm, g) {
        Ok(v) => (Some(v), sane),
        Err(_) => {
            assert!(
                !sane,
                "a sane vehicle was refused: m={m} I={inertia:?} cT={ct} cQ={cq} d={arm} g={g}"
            );
            (None, false)
        }
    }
}

/// Attach a payload from the input; returns whether the plant's payload is now sane.
fn payload(inp: &mut Input, plant: &mut Plant) -> bool {
    let mass = inp.value(0.0, 2.0);
    let offset: [f64; 3] = inp.values(-0.5, 0.5);
    let sane = between(mass, 0.0, 2.0) && within(&offset, 0.5);
    match Payload::new(mass, offset) {
        Ok(p) => {
            plant.attach(p);
            sane
        }
        Err(_) => {
            assert!(!sane, "a sane payload was refused: {mass} kg at {offset:?}");
            plant
                .payload()
                .is_none_or(|p| between(p.mass(), 0.0, 2.0) && within(&p.offset(), 0.5))
        }
    }
}

/// Set a disturbance from the input; returns whether the plant's disturbance is now sane.
/// `body_sane`: the vehicle and its payload are in the sane domain.
fn disturbance(inp: &mut Input, plant: &mut Plant, body_sane: bool) -> bool {
    let f: [f64; 3] = inp.values(-20.0, 20.0);
    let t: [f64; 3] = inp.values(-2.0, 2.0);
    let sane = within(&f, 20.0) && within(&t, 2.0);
    let r = plant.set_disturbance(Disturbance {
        force: f.into(),
        torque: t.into(),
    });
    let finite = f.iter().chain(&t).all(|x| x.is_finite());
    // Refused: anything not finite, and finite loads beyond the plant's acceleration bound
    // (MAX_ACCELERATION; on an extreme vehicle even a small torque can be); taken: every sane
    // load on a sane body.
    match &r {
        Ok(()) => assert!(
            finite,
            "set_disturbance({f:?}, {t:?}) took a non-finite load"
        ),
        Err(Error::OutOfRange { field, .. }) if finite => {
            assert!(field.starts_with("disturbance."), "{r:?}");
            assert!(
                !(sane && body_sane),
                "a sane disturbance was refused: {f:?}, {t:?}: {r:?}"
            );
        }
        Err(e) => assert!(!finite, "set_disturbance({f:?}, {t:?}) = {e:?}"),
    }
    // The disturbance in force: the new one if it was taken, else the previous one.
    let d = plant.disturbance();
    let now = within(d.force.as_slice(), 20.0) && within(d.torque.as_slice(), 2.0);
    debug_assert!(r.is_err() || now == sane);
    now
}

fn state(inp: &mut Input) -> [f64; 12] {
    let p: [f64; 3] = inp.values(-1000.0, 1000.0);
    let v: [f64; 3] = inp.values(-50.0, 50.0);
    let e = [
        inp.value(-1.0, 1.0),
        inp.value(-3.14, 3.14),
        inp.value(-10.0, 10.0),
    ];
    let w: [f64; 3] = inp.values(-10.0, 10.0);
    [
        p[0], p[1], p[2], v[0], v[1], v[2], e[0], e[1], e[2], w[0], w[1], w[2],
    ]
}

fn sane_state(s: &[f64; 12]) -> bool {
    within(&s[0..3], 1000.0)
        && within(&s[3..6], 50.0)
        && within(&s[6..7], 1.0)
        && within(&s[7..8], core::f64::consts::PI)
        && within(&s[8..9], 10.0)
        && within(&s[9..12], 10.0)
}

fuzz_target!(|data: &[u8]| {
    let mut inp = Input::new(data);
    let (v, vehicle_sane) = vehicle(&mut inp);
    let Some(v) = v else { return };
    let substeps = u32::from(inp.byte() % 9); // 0 must be refused
    let mut plant = match Plant::new(v, substeps) {
        Ok(p) => p,
        Err(_) => {
            assert_eq!(substeps, 0, "Plant::new refused {substeps} substeps");
            return;
        }
    };
    assert_ne!(substeps, 0, "Plant::new accepted 0 substeps");
    plant.set_ground(inp.flag());
    let mut sane = Sane {
        vehicle: vehicle_sane,
        payload: true,
        disturbance: true,
    };
    let mut s = state(&mut inp);
    let mut steps = 0;
    while !inp.is_empty() && steps < MAX_STEPS {
        let op = inp.byte();
        match op % 16 {
            0 => sane.payload = payload(&mut inp, &mut plant),
            1 => {
                plant.release();
                sane.payload = true;
            }
            2 => {
                let body_sane = sane.vehicle && sane.payload;
                sane.disturbance = disturbance(&mut inp, &mut plant, body_sane);
            }
            3 => {
                let e: [f64; 4] = inp.values(0.0, 1.0);
                let r = plant.set_rotor_efficiency(e);
                let ok = e.iter().all(|x| between(*x, 0.0, 1.0));
                assert_eq!(r.is_ok(), ok, "set_rotor_efficiency({e:?}) = {r:?}");
            }
            4 => s = state(&mut inp),
            5 => {
                let w: [f64; 4] = inp.values(-1.0, 2.0);
                let _ = plant.derivative(&s, &w);
            }
            _ => {
                let w: [f64; 4] = inp.values(-1.0, 2.0);
                let dt = inp.value(1e-4, 0.01);
                let in_domain = sane.vehicle
                    && sane.payload
                    && sane.disturbance
                    && sane_state(&s)
                    && w.iter().all(|x| x.is_finite())
                    && between(dt, 1e-4, 0.01);
                match plant.step(&s, &w, dt) {
                    Ok(next) => {
                        if in_domain {
                            assert!(
                                next.iter().all(|x| x.is_finite()),
                                "non-finite step from a sane input: {s:?} w={w:?} dt={dt} -> {next:?} ({plant:?})"
                            );
                            assert!(
                                !plant.ground() || next[2] >= 0.0,
                                "below the floor after a step: {s:?} w={w:?} dt={dt} -> {next:?}"
                            );
                        }
                        s = next;
                    }
                    Err(e) => {
                        assert!(
                            !in_domain,
                            "a sane step was refused ({e}): {s:?} w={w:?} dt={dt} ({plant:?})"
                        );
                        s = state(&mut inp);
                    }
                }
                steps += 1;
            }
        }
    }
});
