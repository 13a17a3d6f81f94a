//! Sensing chain tests: noise-free sensing converges on the truth, the gyro low-pass has the
//! right attenuation, a constant gyro bias is estimated, and the noise is what was asked for.

use super::*;

fn quiet() -> SensingConfig {
    SensingConfig {
        mocap_latency: 0.0,
        mocap_position_noise: 0.0,
        mocap_angle_noise: 0.0,
        gyro_noise: 0.0,
        accel_noise: 0.0,
        ..SensingConfig::default()
    }
}

#[test]
fn noise_free_hover_is_seen_exactly() {
    let mut s = SensorSuite::new(quiet(), 1e-3, 9.81, 1).unwrap();
    let mut st = [0.0; 12];
    st[Z] = 1.0;
    st[PSI] = 0.4;
    let mut m = Measurement::default();
    for _ in 0..2000 {
        m = s.measure(&st, [0.0; 3]);
    }
    assert_eq!(m.position, [0.0, 0.0, 1.0]);
    assert!(m.velocity.iter().all(|v| v.abs() < 1e-15));
    assert!((m.euler[2] - 0.4).abs() < 1e-12);
    assert!(m.euler[0].abs() < 1e-12 && m.euler[1].abs() < 1e-12);
    assert!(m.body_rates.iter().all(|v| v.abs() < 1e-12));
}

#[test]
fn gyro_low_pass_attenuates_as_a_first_order_filter_at_60_hz() {
    // A 60 Hz sine rate through the 60 Hz first-order low-pass: amplitude 1/√2 (discretised at
    // 1 kHz the gain is within 2 % of it).
    let mut cfg = quiet();
    cfg.kf.bias_walk = 0.0;
    cfg.kf.initial_bias_sigma = 0.0;
    let mut s = SensorSuite::new(cfg, 1e-3, 9.81, 1).unwrap();
    let mut peak: f64 = 0.0;
    for k in 0..3000 {
        let t = k as f64 * 1e-3;
        let mut st = [0.0; 12];
        st[P] = (2.0 * core::f64::consts::PI * 60.0 * t).sin();
        s.measure(&st, [0.0; 3]);
        if k > 2000 {
            peak = peak.max(s.status().gyro_filtered[0].abs());
        }
    }
    assert!(
        (peak - 0.5f64.sqrt()).abs() < 0.02 * 0.5f64.sqrt(),
        "{peak}"
    );
}

#[test]
fn a_constant_gyro_bias_is_estimated() {
    let mut cfg = quiet();
    cfg.gyro_bias = [0.02, -0.01, 0.03];
    let mut s = SensorSuite::new(cfg, 1e-3, 9.81, 1).unwrap();
    let st = [0.0; 12];
    let mut m = Measurement::default();
    for _ in 0..20000 {
        m = s.measure(&st, [0.0; 3]);
    }
    let b = s.status().gyro_bias;
    for (est, truth) in b.iter().zip(cfg.gyro_bias) {
        assert!((est - truth).abs() < 1e-3, "{b:?}");
    }
    assert!(m.body_rates.iter().all(|v| v.abs() < 1e-3));
    assert!(m.euler.iter().all(|v| v.abs() < 1e-3), "{:?}", m.euler);
}

#[test]
fn latency_and_frame_rate() {
    // Position ramps at 1 m/s; with 100 Hz frames and 20 ms latency the reported position is the
    // truth 20 ms old, held for 10 ms.
    // The frames themselves: position from the last one, velocity differentiated.
    let mut cfg = quiet();
    cfg.mocap_latency = 0.02;
    cfg.estimator = None;
    let mut s = SensorSuite::new(cfg, 1e-3, 9.81, 1).unwrap();
    for k in 0..1000u32 {
        let t = f64::from(k) * 1e-3;
        let mut st = [0.0; 12];
        st[X] = t;
        let m = s.measure(&st, [0.0; 3]);
        if k >= 100 {
            let frame_k = k - k % 10;
            let want = f64::from(frame_k) * 1e-3 - 0.02;
            assert!(
                (m.position[0] - want).abs() < 1e-12,
                "k={k}: {} vs {want}",
                m.position[0]
            );
        }
        if k > 500 {
            assert!((m.velocity[0] - 1.0).abs() < 1e-9);
        }
    }
}

#[test]
fn noise_has_the_configured_spread_and_is_reproducible() {
    // The frames' noise, seen without the estimator's smoothing.
    let cfg = SensingConfig {
        estimator: None,
        ..SensingConfig::default()
    };
    let run = |seed| {
        let mut s = SensorSuite::new(cfg, 1e-3, 9.81, seed).unwrap();
        let st = [0.0; 12];
        let mut xs = [0.0; 400];
        for x in xs.iter_mut() {
            for _ in 0..10 {
                *x = s.measure(&st, [0.0; 3]).position[0];
            }
        }
        xs
    };
    let a = run(3);
    assert_eq!(a, run(3));
    assert_ne!(a, run(4));
    let var = a.iter().map(|v| v * v).sum::<f64>() / a.len() as f64;
    let sd = var.sqrt();
    let want = cfg.mocap_position_noise;
    assert!((sd - want).abs() < 0.15 * want, "{sd}");
}

#[test]
fn bad_configuration_is_an_error() {
    let c = SensingConfig {
        mocap_rate: 0.0,
        ..SensingConfig::default()
    };
    assert!(SensorSuite::new(c, 1e-3, 9.81, 0).is_err());
    let c = SensingConfig {
        mocap_latency: 1.0,
        ..SensingConfig::default()
    };
    assert!(matches!(
        SensorSuite::new(c, 1e-3, 9.81, 0),
        Err(Error::OutOfRange {
            field: "mocap_latency",
            ..
        })
    ));
    let c = SensingConfig {
        gyro_noise: f64::NAN,
        ..SensingConfig::default()
    };
    assert!(SensorSuite::new(c, 1e-3, 9.81, 0).is_err());
}

#[test]
fn a_dropout_makes_position_missing_after_the_frame_age_limit() {
    let cfg = SensingConfig {
        dropouts: [Some((1.0, 1.5)), None, None, None],
        ..quiet()
    };
    let mut s = SensorSuite::new(cfg, 1e-3, 9.81, 1).unwrap();
    let st = [0.0; 12];
    for k in 0..2000u32 {
        let t = f64::from(k) * 1e-3;
        let m = s.measure(&st, [0.0; 3]);
        // The last frame before the dropout is at 0.99 s; it is too old after 1.09 s, until the
        // first frame after it at 1.5 s.
        let missing = t > 1.09 + 1e-9 && t < 1.5 - 1e-9;
        assert_eq!(m.position[0].is_nan(), missing, "t = {t}");
        assert_eq!(m.velocity[2].is_nan(), missing, "t = {t}");
        // Attitude and rates carry on from the gyro.
        assert!(m.euler.iter().chain(&m.body_rates).all(|v| v.is_finite()));
    }
}

/// Roll level until 0.2 s, then ramping at `rate` rad/s, seen by an exact gyro (plus `bias`)
/// and by exact frames every ten periods that are `late` periods old; the filter compensates
/// `delay` periods. Returns the largest roll error over the last second of 3 s and the final
/// bias estimate.
fn ramp(rate: f64, bias: f64, late: usize, delay: usize) -> (f64, f64) {
    let dt = 1e-3;
    let truth = |k: usize| rate * (k as f64 * dt - 0.2).max(0.0);
    let mut f = AttitudeFilter::new(KfConfig::default(), dt, delay);
    let mut worst: f64 = 0.0;
    for k in 0..3000_usize {
        let frame = (k % 10 == 0).then(|| [truth(k.saturating_sub(late)), 0.0, 0.0]);
        // The gyro sees the rate of the period that ends now (the filter integrates it first).
        let gyro = (truth(k) - truth(k.saturating_sub(1))) / dt + bias;
        f.step([gyro, 0.0, 0.0], [f64::NAN; 2], frame);
        if k >= 2000 {
            worst = worst.max((f.angles()[0] - truth(k)).abs());
        }
    }
    (worst, f.bias()[0])
}

#[test]
fn late_frames_are_fused_against_the_estimate_of_their_time() {
    // 50 ms late frames of a 0.5 rad/s ramp: fused as if current they hold the estimate behind
    // the truth; compared with the kept estimate of their time they leave it exact.
    let (uncompensated, _) = ramp(0.5, 0.0, 50, 0);
    let (compensated, _) = ramp(0.5, 0.0, 50, 50);
    assert!(uncompensated > 5e-3, "uncompensated lag {uncompensated}");
    assert!(compensated < 1e-9, "compensated error {compensated}");
    // On time frames, delay 0: the same, exact.
    assert!(ramp(0.5, 0.0, 0, 0).0 < 1e-9);
}

#[test]
fn a_gyro_bias_is_estimated_through_late_frames_without_fusing_one_error_twice() {
    // Level and still, a 0.02 rad/s gyro bias, frames 50 ms late, one every 10 ms: five are in
    // flight at once. Each must be fused against the kept estimates as the earlier ones
    // corrected them; fusing one error five times over-corrects (the bias estimate overshoots
    // to 0.026 rad/s, measured when the kept estimates were left uncorrected).
    let dt = 1e-3;
    let bias = 0.02;
    let mut f = AttitudeFilter::new(KfConfig::default(), dt, 50);
    let mut highest: f64 = 0.0;
    for k in 0..3000_usize {
        f.step(
            [bias, 0.0, 0.0],
            [f64::NAN; 2],
            (k % 10 == 0).then_some([0.0; 3]),
        );
        highest = highest.max(f.bias()[0]);
    }
    assert!(highest <= bias, "bias estimate overshot to {highest}");
    assert!(
        (f.bias()[0] - bias).abs() < 1e-4,
        "bias estimate {}",
        f.bias()[0]
    );
    assert!(f.angles()[0].abs() < 1e-4, "roll error {}", f.angles()[0]);
}
