//! Plant tests against closed-form truth. The scipy DOP853 comparison lives in tests/ (Python).

use super::*;
use crate::kinematics::rotation;

const QB: fn() -> Vehicle = Vehicle::qball2;

fn hover_w() -> f64 {
    QB().hover_collective().sqrt()
}

fn airborne() -> State {
    let mut s = [0.0; 12];
    s[Z] = 5.0;
    s
}

fn fly(p: &Plant, s0: State, w: Commands, dt: f64, n: usize) -> State {
    let mut s = s0;
    for _ in 0..n {
        s = p.step(&s, &w, dt).unwrap();
    }
    s
}

#[test]
fn hover_stays_put() {
    let p = Plant::new(QB(), 1).unwrap();
    let s = fly(&p, airborne(), [hover_w(); 4], 1e-3, 1000);
    let mut expect = airborne();
    expect[Z] = 5.0;
    for (a, b) in s.iter().zip(&expect) {
        assert!((a - b).abs() < 1e-12, "{s:?}");
    }
}

#[test]
fn free_fall_is_exact() {
    // z̈ = −g: RK4 integrates a quadratic exactly.
    let mut p = Plant::new(QB(), 1).unwrap();
    p.set_ground(false);
    let s = fly(&p, airborne(), [0.0; 4], 1e-3, 1000);
    assert!((s[Z] - (5.0 - 0.5 * 9.81)).abs() < 1e-10);
    assert!((s[VZ] + 9.81).abs() < 1e-10);
}

#[test]
fn pure_yaw_torque_spins_up_at_tau_over_izz() {
    // w1 = w2 = a, w3 = w4 = b with 2cT(a² + b²) = m g hovers while τz = 2cQ(a² − b²).
    let v = QB();
    let (a2, b2) = (v.hover_collective() + 0.05, v.hover_collective() - 0.05);
    let p = Plant::new(v, 1).unwrap();
    let s = fly(
        &p,
        airborne(),
        [a2.sqrt(), a2.sqrt(), b2.sqrt(), b2.sqrt()],
        1e-3,
        1000,
    );
    let r_dot = v.cq() * (2.0 * a2 - 2.0 * b2) / 0.4;
    assert!((s[R] - r_dot).abs() < 1e-12, "{}", s[R]);
    assert!((s[PSI] - 0.5 * r_dot).abs() < 1e-12);
    assert!((s[Z] - 5.0).abs() < 1e-12);
}

#[test]
fn torque_free_rotation_conserves_momentum_and_energy() {
    let mut i = Matrix3::from_diagonal(&Vector3::new(0.2, 0.3, 0.4));
    i.m12 = 0.01;
    i.m21 = 0.01;
    i.m13 = -0.02;
    i.m31 = -0.02;
    let v = Vehicle::new(1.73, i, 12.0, 0.4, 0.2, 9.81).unwrap();
    let mut p = Plant::new(v, 1).unwrap();
    p.set_ground(false);
    let mut s = airborne();
    s[P] = 1.0;
    s[Q] = -0.7;
    s[R] = 0.4;
    let w0 = Vector3::new(s[P], s[Q], s[R]);
    let (l0, e0) = ((i * w0).norm(), 0.5 * w0.dot(&(i * w0)));
    // Zero torque: all four rotors equal (their yaw reactions cancel).
    let s1 = fly(&p, s, [0.5; 4], 1e-3, 1000);
    let w1 = Vector3::new(s1[P], s1[Q], s1[R]);
    assert!(((i * w1).norm() - l0).abs() / l0 < 1e-9);
    assert!((0.5 * w1.dot(&(i * w1)) - e0).abs() / e0 < 1e-9);
}

#[test]
fn ground_holds_a_vehicle_with_too_little_thrust() {
    let p = Plant::new(QB(), 4).unwrap();
    let mut s = [0.0; 12];
    s[PSI] = 0.3;
    s[X] = 1.0;
    let s1 = fly(&p, s, [0.5; 4], 1e-3, 500);
    assert_eq!(s1, s);
    // Torques do not tip a grounded vehicle.
    let s2 = fly(&p, s, [0.55, 0.2, 0.4, 0.0], 1e-3, 500);
    assert_eq!(s2, s);
}

#[test]
fn thrust_above_weight_leaves_the_floor_and_touchdown_is_inelastic() {
    let p = Plant::new(QB(), 1).unwrap();
    let up = fly(&p, [0.0; 12], [0.7; 4], 1e-3, 500);
    assert!(up[Z] > 0.1 && up[VZ] > 0.0);
    let down = fly(&p, up, [0.0; 4], 1e-3, 3000);
    assert_eq!(down[Z], 0.0);
    assert_eq!(down[VZ], 0.0);
}

#[test]
fn off_axis_payload_weight_moment() {
    let mut p = Plant::new(QB(), 1).unwrap();
    let mut s = airborne();
    s[PHI] = 0.3;
    s[THETA] = -0.2;
    s[PSI] = 0.7;
    let w = [hover_w(); 4];
    let r_p = [0.1, -0.05, -0.2];
    let pay = Payload::new(0.4, r_p).unwrap();
    p.attach(pay);
    let d = p.derivative(&s, &w).unwrap();
    let rot = rotation(s[PHI], s[THETA], s[PSI]);
    let moment = Vector3::from(r_p).cross(&(rot.transpose() * Vector3::new(0.0, 0.0, -0.4 * 9.81)));
    let tau = p.rotor_wrench(&w).unwrap().torque + moment;
    // At ω = 0 the gyroscopic term vanishes: I_tot ω̇ = τ.
    let i_tot = p.total_inertia();
    let expect = i_tot.try_inverse().unwrap() * tau;
    assert!((Vector3::new(d[P], d[Q], d[R]) - expect).norm() < 1e-12);
    assert!((p.total_mass() - 2.13).abs() < 1e-12);
    p.release();
    assert_eq!(p.total_mass(), 1.73);
}

#[test]
fn linearisation_at_hover_is_the_design_model() {
    // Jacobian of f w.r.t. (s, w²) at airborne hover by central differences. f is smooth and
    // its second derivatives are O(10), so with step 1e-6 the truncation error is ~1e-11 and
    // round-off ~1e-16·|f|/1e-6 ~ 1e-9 at worst: well under 1e-8.
    let v = QB();
    let mut p = Plant::new(v, 1).unwrap();
    p.set_ground(false);
    let s0 = airborne();
    let w2h = v.hover_collective();
    let f = |s: &State, w2: &[f64; 4]| p.derivative(s, &w2.map(|x: f64| x.sqrt())).unwrap();
    let h = 1e-6;
    let mut a = [[0.0; 12]; 12];
    for j in 0..12 {
        let (mut sp, mut sm) = (s0, s0);
        sp[j] += h;
        sm[j] -= h;
        let (fp, fm) = (f(&sp, &[w2h; 4]), f(&sm, &[w2h; 4]));
        for i in 0..12 {
            a[i][j] = (fp[i] - fm[i]) / (2.0 * h);
        }
    }
    let mut b = [[0.0; 4]; 12];
    for j in 0..4 {
        let (mut wp, mut wm) = ([w2h; 4], [w2h; 4]);
        wp[j] += h;
        wm[j] -= h;
        let (fp, fm) = (f(&s0, &wp), f(&s0, &wm));
        for i in 0..12 {
            b[i][j] = (fp[i] - fm[i]) / (2.0 * h);
        }
    }
    let mut a_exp = [[0.0; 12]; 12];
    for k in 0..3 {
        a_exp[k][k + 3] = 1.0; // ẋ = v
        a_exp[6 + k][9 + k] = 1.0; // Euler rates = body rates at level
    }
    a_exp[VX][THETA] = v.g(); // ẍ = g θ
    a_exp[VY][PHI] = -v.g(); // ÿ = −g φ
    let t = v.theta();
    let b_exp = [
        [0.0; 4],
        [0.0; 4],
        [0.0; 4],
        [0.0; 4],
        [0.0; 4],
        [t[0]; 4], // δz̈ = θ1 δu1, u1 = Σw²
        [0.0; 4],
        [0.0; 4],
        [0.0; 4],
        [0.0, 0.0, t[1], -t[1]],    // ṗ = θ2 u2, u2 = w3² − w4²
        [t[2], -t[2], 0.0, 0.0],    // q̇ = θ3 u3, u3 = w1² − w2²
        [t[3], t[3], -t[3], -t[3]], // ṙ = θ4 u4
    ];
    for i in 0..12 {
        for j in 0..12 {
            assert!(
                (a[i][j] - a_exp[i][j]).abs() < 1e-8,
                "A[{i}][{j}] = {}",
                a[i][j]
            );
        }
        for j in 0..4 {
            assert!(
                (b[i][j] - b_exp[i][j]).abs() < 1e-8,
                "B[{i}][{j}] = {}",
                b[i][j]
            );
        }
    }
}

#[test]
fn rk4_converges_at_fourth_order_on_the_plant() {
    // Reference: the same flight with 64× smaller steps.
    let mut p = Plant::new(QB(), 1).unwrap();
    p.set_ground(false);
    let mut s0 = airborne();
    s0[PHI] = 0.2;
    s0[P] = 2.0;
    s0[Q] = -1.5;
    s0[R] = 3.0;
    s0[VX] = 1.0;
    let w = [0.62, 0.55, 0.7, 0.5];
    let run = |dt: f64| fly(&p, s0, w, dt, (1.0 / dt).round() as usize);
    let truth = run(1.0 / 3200.0);
    let err = |s: State| {
        s.iter()
            .zip(&truth)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max)
    };
    let (e1, e2) = (err(run(0.02)), err(run(0.01)));
    let ratio = e1 / e2;
    assert!(
        (12.0..=20.0).contains(&ratio),
        "ratio {ratio}, errors {e1} {e2}"
    );
}

#[test]
fn bad_inputs_are_errors() {
    let p = Plant::new(QB(), 1).unwrap();
    assert!(matches!(
        p.step(&airborne(), &[f64::NAN, 0.0, 0.0, 0.0], 1e-3),
        Err(Error::NotFinite { field: "w", .. })
    ));
    assert!(matches!(
        p.step(&airborne(), &[0.5; 4], 0.0),
        Err(Error::NotPositive { field: "dt", .. })
    ));
    let mut s = airborne();
    s[Q] = f64::INFINITY;
    assert!(matches!(
        p.step(&s, &[0.5; 4], 1e-3),
        Err(Error::NotFinite { field: "state", .. })
    ));
    assert!(Plant::new(QB(), 0).is_err());
    let mut q = p;
    assert!(q.set_rotor_efficiency([1.0, 1.2, 1.0, 1.0]).is_err());
    // Commands are clipped: 1.5 acts as 1.
    assert_eq!(
        p.step(&airborne(), &[1.5; 4], 1e-3),
        p.step(&airborne(), &[1.0; 4], 1e-3)
    );
}

#[test]
fn substeps_split_the_step() {
    let mut p4 = Plant::new(QB(), 4).unwrap();
    let mut p1 = Plant::new(QB(), 1).unwrap();
    p4.set_ground(false);
    p1.set_ground(false);
    let mut s = airborne();
    s[P] = 1.0;
    let w = [0.6, 0.5, 0.65, 0.55];
    let a = p4.step(&s, &w, 4e-3).unwrap();
    let b = fly(&p1, s, w, 1e-3, 4);
    assert_eq!(a, b);
}

#[test]
fn disturbances_beyond_the_acceleration_bound_are_refused_by_name() {
    // Issue 17: a finite 1e308 N was accepted and the next step overflowed the state.
    let mut p = Plant::new(QB(), 1).unwrap();
    let huge = Disturbance {
        force: Vector3::new(1e308, 0.0, 0.0),
        torque: Vector3::zeros(),
    };
    let e = p.set_disturbance(huge).unwrap_err();
    assert!(
        matches!(e, Error::OutOfRange { field, .. } if field.starts_with("disturbance.force")),
        "{e:?}"
    );
    let spin = Disturbance {
        force: Vector3::zeros(),
        torque: Vector3::new(0.0, 0.0, 1e6),
    };
    let e = p.set_wind(spin).unwrap_err();
    assert!(
        matches!(e, Error::OutOfRange { field, .. } if field.starts_with("wind.torque")),
        "{e:?}"
    );
    // At the bound: accepted, and a step stays finite.
    let m = p.total_mass();
    let edge = Disturbance {
        force: Vector3::new(0.0, MAX_ACCELERATION * m * 0.999, 0.0),
        torque: Vector3::zeros(),
    };
    p.set_disturbance(edge).unwrap();
    let s = p.step(&airborne(), &[0.5; 4], 1e-3).unwrap();
    assert!(s.iter().all(|v| v.is_finite()));
}

#[test]
fn overflowing_payloads_and_states_are_errors() {
    // Found by fuzzing: finite mass and offset whose inertia overflows, and a finite state that
    // overflows within one step.
    assert!(matches!(
        Payload::new(1e305, [1e3, 0.0, 0.0]),
        Err(Error::NotFinite {
            field: "payload.mass*|payload.offset|^2",
            ..
        })
    ));
    // Issue 17: an offset of 1e150 m was accepted and the plant then flew NaN.
    assert!(matches!(
        Payload::new(0.4, [1e150, 0.0, 0.0]),
        Err(Error::OutOfRange {
            field: "payload.offset",
            ..
        })
    ));
    let mut p = Plant::new(QB(), 1).unwrap();
    p.attach(Payload::new(0.4, [payload::MAX_OFFSET, 0.0, -payload::MAX_OFFSET]).unwrap());
    let s = p.step(&airborne(), &[0.5; 4], 1e-3).unwrap();
    assert!(s.iter().all(|v| v.is_finite()));
    let p = Plant::new(QB(), 1).unwrap();
    let mut s = airborne();
    s[VX] = 1.7e308;
    s[P] = 1e308;
    assert!(matches!(
        p.step(&s, &[0.5; 4], 1e-3),
        Err(Error::NotFinite { field: "state", .. })
    ));
}

fn with_aero(ge: bool, drag: bool) -> Plant {
    let mut p = Plant::new(QB(), 1).unwrap();
    p.set_aero(aero::Aero {
        ground_effect: ge.then(aero::GroundEffectConfig::default),
        drag: drag.then(aero::DragConfig::default),
    })
    .unwrap();
    p
}

#[test]
fn ground_effect_scales_the_thrust_by_cheeseman_bennett() {
    // Level at height z: z̈ = k(h) F/M − g with h = z + floor_depth the rotor plane's height
    // over the floor and k = 1/(1 − (R/4h)²), R = 0.127 m the QBall2's rotors'; level, every
    // rotor has the same k, so the roll and pitch torques scale alike; the yaw reaction does not.
    let p = with_aero(true, false);
    let bare = Plant::new(QB(), 1).unwrap();
    let w = [0.6, 0.62, 0.58, 0.6];
    for z in [0.0, 0.2, 1.5] {
        let mut s = [0.0; 12];
        s[Z] = z;
        let d = p.derivative(&s, &w).unwrap();
        let d0 = bare.derivative(&s, &w).unwrap();
        let h: f64 = z + 0.15;
        let k = 1.0 / (1.0 - (0.127 / (4.0 * h)).powi(2));
        let g = QB().g();
        assert!(((d[VZ] + g) - k * (d0[VZ] + g)).abs() < 1e-12, "{z}");
        assert!((d[P + 1] - k * d0[P + 1]).abs() < 1e-12 && (d[R] - d0[R]).abs() < 1e-15);
    }
    // Without the floor there is no ground effect.
    let mut off = p;
    off.set_ground(false);
    let s = [0.0; 12];
    assert_eq!(off.derivative(&s, &w), bare.derivative(&s, &w));
}

#[test]
fn ground_effect_takes_each_rotor_at_its_own_height() {
    // Rolled by φ near the floor: rotor 4 (right, y = −d) is d sin φ nearer the floor than
    // rotor 3, so it pulls harder and the roll moment is d (k4 T4 − k3 T3)·(−1) more than
    // without the floor's help: a moment that rolls the vehicle back level. Against the per
    // rotor sum written out.
    let p = with_aero(true, false);
    let bare = Plant::new(QB(), 1).unwrap();
    let w = [0.6; 4];
    let mut s = [0.0; 12];
    s[Z] = 0.05;
    s[PHI] = 0.2;
    let d = p.derivative(&s, &w).unwrap();
    let d0 = bare.derivative(&s, &w).unwrap();
    let ge = aero::GroundEffectConfig::default();
    let (sf, cf) = (0.2f64.sin(), 0.2f64.cos());
    let base = 0.05 + 0.15;
    let k = |y: f64| ge.ratio(base + sf * y, 0.127);
    let t = QB().ct() * 0.36;
    let tau_x = 0.2 * t * k(0.2) - 0.2 * t * k(-0.2);
    let roll_acc = tau_x / QB().inertia().m11;
    assert!(
        tau_x < 0.0 && (d[P] - d0[P] - roll_acc).abs() < 1e-12,
        "{}",
        d[P]
    );
    let lift = t * (2.0 * k(0.0) + k(0.2) + k(-0.2));
    assert!(((d[VZ] - d0[VZ]) - (lift - 4.0 * t) * cf / QB().mass()).abs() < 1e-12);
    // Higher rotor planes feel less of it.
    let mut high = Plant::new(QB().with_rotor_plane(0.1, 0.127).unwrap(), 1).unwrap();
    high.set_aero(p.aero()).unwrap();
    assert!(high.derivative(&s, &w).unwrap()[VZ] < d[VZ]);
}

#[test]
fn ground_effect_refuses_a_vehicle_without_rotor_radii() {
    let v = QB().with_rotor_plane(0.0, 0.0).unwrap();
    let mut p = Plant::new(v, 1).unwrap();
    let on = aero::Aero {
        ground_effect: Some(aero::GroundEffectConfig::default()),
        drag: None,
    };
    assert!(matches!(
        p.set_aero(on),
        Err(Error::NotPositive { field, value }) if field.starts_with("rotors[0].radius") && value == 0.0
    ));
    assert_eq!(p.aero(), aero::Aero::default());
    // Drag alone does not need them.
    p.set_aero(aero::Aero {
        ground_effect: None,
        drag: Some(aero::DragConfig::default()),
    })
    .unwrap();
    // Nor a vehicle's rotor plane out of its range.
    assert!(matches!(
        QB().with_rotor_plane(0.0, -0.1),
        Err(Error::Negative {
            field: "rotor_radius",
            ..
        })
    ));
    assert!(matches!(
        QB().with_rotor_plane(f64::NAN, 0.1),
        Err(Error::NotFinite {
            field: "rotor_height",
            ..
        })
    ));
}

#[test]
fn ground_effect_lifts_a_resting_vehicle_earlier() {
    // Resting at z = 0 the rotor plane is 0.15 m up: 4.7 % more thrust. A command 2 % short
    // of hover lifts it with ground effect and not without.
    let w = [(0.98 * QB().hover_collective()).sqrt(); 4];
    let s = [0.0; 12];
    let bare = Plant::new(QB(), 1).unwrap();
    assert_eq!(fly(&bare, s, w, 1e-3, 100), s);
    assert!(fly(&with_aero(true, false), s, w, 1e-3, 100)[Z] > 0.0);
}

#[test]
fn off_the_aero_plant_is_the_paper_plant_bit_for_bit() {
    let p = Plant::new(QB(), 2).unwrap();
    let mut q = p;
    q.set_aero(aero::Aero::default()).unwrap();
    let mut s = airborne();
    s[VX] = 1.0;
    s[P] = 0.3;
    let w = [0.6, 0.55, 0.62, 0.58];
    let a = fly(&p, s, w, 1e-3, 50);
    let b = fly(&q, s, w, 1e-3, 50);
    assert_eq!(a.map(f64::to_bits), b.map(f64::to_bits));
}

#[test]
fn drag_opposes_the_air_velocity_in_the_plant() {
    // Tilted, turning, in wind: the drag's acceleration (with drag less without) has a
    // negative component along the air velocity v − v_wind, and equals R F_b/M of the
    // body-frame wrench.
    let p = with_aero(false, true);
    let mut windy = p;
    windy.set_air_velocity([3.0, -1.0, 0.5]).unwrap();
    let bare = Plant::new(QB(), 1).unwrap();
    let mut s = airborne();
    s[PHI] = 0.2;
    s[THETA] = -0.1;
    s[PSI] = 0.7;
    s[VX] = 1.0;
    s[VY] = 0.5;
    let w = [0.6; 4];
    let d = windy.derivative(&s, &w).unwrap();
    let d0 = bare.derivative(&s, &w).unwrap();
    let acc = Vector3::new(d[VX] - d0[VX], d[VY] - d0[VY], d[VZ] - d0[VZ]);
    let air = Vector3::new(1.0 - 3.0, 0.5 + 1.0, 0.0 - 0.5);
    assert!(acc.dot(&air) < 0.0);
    let rot = rotation(s[PHI], s[THETA], s[PSI]);
    let (fb, _) = aero::DragConfig::default().wrench(
        rot.transpose() * air,
        Vector3::zeros(),
        &w,
        &aero::rotor_arms(QB().rotors()),
    );
    assert!((acc - rot * fb / QB().mass()).norm() < 1e-14);
    assert!(windy.set_air_velocity([f64::NAN, 0.0, 0.0]).is_err());
}
