//! Flight metrics, accumulated in O(1) memory while the flight runs, so that a sweep of many
//! flights needs no logs. Python only formats them.
//!
//! Errors are measured against the filtered reference (what the controller is asked to track).
//! Per event, over the window from the event to the next event (or the end of the flight):
//! the largest drop (z_d − z) and rise (z − z_d) with their times, the time until |z − z_d|
//! stays below `z_band` for good, the time until θ̂1 stays within `theta_band` (relative) of the
//! plant's true cT/M for good, and the largest horizontal drift. "For good" means to the end of
//! the window; a window that ends outside the band gives +∞ ("never").

use crate::math::{abs, max, sqrt, wrap_angle};
use crate::sim::events::MAX_EVENTS;
use crate::sim::Sample;
use crate::state::{PHI, PSI, THETA, X, Y, Z};

/// Time constant of the average that gives the steady-state error at the end of a hold (s).
pub const STEADY_AVERAGE_TAU: f64 = 0.5;
/// Shortest setpoint hold whose end counts for the steady-state error (s).
pub const STEADY_MIN_HOLD: f64 = 3.0;

/// Overshoot and steady-state error of one axis against its (unfiltered) setpoint.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
struct HoldTracker {
    prev_sp: Option<f64>,
    direction: f64,
    hold_start: Option<f64>,
    avg_abs: f64,
    overshoot: f64,
    steady: f64,
}

impl HoldTracker {
    fn sample(&mut self, t: f64, x: f64, sp: f64, dt: f64) {
        match self.prev_sp {
            Some(p) if p != sp => {
                self.close(t);
                self.direction = if sp > p { 1.0 } else { -1.0 };
                self.hold_start = None;
            }
            Some(_) if self.hold_start.is_none() => {
                self.hold_start = Some(t);
                self.avg_abs = abs(x - sp);
            }
            _ => {}
        }
        self.prev_sp = Some(sp);
        if self.hold_start.is_some() {
            let a = dt / STEADY_AVERAGE_TAU;
            self.avg_abs += a * (abs(x - sp) - self.avg_abs);
            if self.direction != 0.0 {
                self.overshoot = max(self.overshoot, self.direction * (x - sp));
            }
        }
    }

    fn close(&mut self, t: f64) {
        if let Some(t0) = self.hold_start {
            if t - t0 >= STEADY_MIN_HOLD && self.direction != 0.0 {
                self.steady = max(self.steady, self.avg_abs);
            }
        }
    }
}

/// Thresholds of the metrics.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MetricsConfig {
    /// Altitude band for "recovered" (m).
    pub z_band: f64,
    /// Relative band for "θ̂1 converged".
    pub theta_band: f64,
}

impl Default for MetricsConfig {
    fn default() -> Self {
        Self {
            z_band: 0.02,
            theta_band: 0.02,
        }
    }
}

/// Metrics of the window after one event. Times are seconds after the event.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EventMetrics {
    /// Time of the event (s).
    pub time: f64,
    /// Largest z_d − z (m).
    pub max_drop: f64,
    /// When it happened.
    pub t_max_drop: f64,
    /// Largest z − z_d (m).
    pub max_rise: f64,
    /// When it happened.
    pub t_max_rise: f64,
    /// Time until |z − z_d| < z_band for good (0 if never outside; +∞ if never back).
    pub recovery_time: f64,
    /// Time until |θ̂1 − θ1| < theta_band·θ1 for good (+∞ if never; NaN if no estimate).
    pub theta1_settle_time: f64,
    /// Largest horizontal distance from the reference (m).
    pub max_xy_drift: f64,
    /// z − z_d at the end of the window (m).
    pub z_error_end: f64,
    /// Length of the window (s).
    pub window: f64,
}

impl Default for EventMetrics {
    fn default() -> Self {
        Self {
            time: f64::NAN,
            max_drop: 0.0,
            t_max_drop: 0.0,
            max_rise: 0.0,
            t_max_rise: 0.0,
            recovery_time: 0.0,
            theta1_settle_time: f64::NAN,
            max_xy_drift: 0.0,
            z_error_end: 0.0,
            window: 0.0,
        }
    }
}

/// Whole-flight metrics.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Metrics {
    /// Flown time (s).
    pub duration: f64,
    /// Control periods flown.
    pub steps: u64,
    /// RMS tracking error [x, y, z, ψ] (m, m, m, rad).
    pub rms_error: [f64; 4],
    /// Largest |error| [x, y, z, ψ].
    pub max_abs_error: [f64; 4],
    /// Error at the end [x, y, z, ψ].
    pub final_error: [f64; 4],
    /// Largest excursion past the setpoint after a setpoint move, per axis [x, y, z] (m): the
    /// overshoot against the unfiltered setpoint.
    pub overshoot: [f64; 3],
    /// Steady-state error per axis [x, y, z] (m): |position − setpoint| averaged over the last
    /// ~0.5 s (exponentially) of each hold of at least 3 s that follows a move; the largest.
    pub steady_error: [f64; 3],
    /// Largest |z − z_d| before the first event (m).
    pub max_abs_z_error_before_events: f64,
    /// Time with at least one rotor at 0 or full command (s).
    pub saturation_time: f64,
    /// Largest tilt max(|φ|, |θ|) (rad).
    pub max_tilt: f64,
    /// Largest rotor command.
    pub max_command: f64,
    /// RMS over the flight and the four rotors of the command rate (w_k − w_{k−1})/dt (1/s):
    /// the control effort that sensor noise and stiff gains drive up.
    pub command_rate_rms: f64,
    /// Periods without a usable fresh measurement: input rejected, measurement held, or failsafe
    /// descent.
    pub rejected_steps: u64,
    /// The state became non-finite or left the sane envelope and the flight was stopped.
    pub diverged: bool,
    /// Events that fired.
    pub n_events: usize,
    /// Per-event metrics (the first `n_events` are meaningful).
    pub events: [EventMetrics; MAX_EVENTS],
}

/// The accumulator.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MetricsAccumulator {
    cfg: MetricsConfig,
    dt: f64,
    sum_sq: [f64; 4],
    m: Metrics,
    // Window state of the current event.
    last_z_out: Option<f64>,
    last_theta_out: Option<f64>,
    z_out_now: bool,
    theta_out_now: bool,
    theta_known: bool,
    holds: [HoldTracker; 3],
    prev_w: Option<[f64; 4]>,
    sum_rate_sq: f64,
}

impl MetricsAccumulator {
    /// A fresh accumulator for control period dt.
    pub fn new(cfg: MetricsConfig, dt: f64) -> Self {
        Self {
            cfg,
            dt,
            sum_sq: [0.0; 4],
            m: Metrics {
                duration: 0.0,
                steps: 0,
                rms_error: [0.0; 4],
                max_abs_error: [0.0; 4],
                final_error: [0.0; 4],
                overshoot: [0.0; 3],
                steady_error: [0.0; 3],
                max_abs_z_error_before_events: 0.0,
                saturation_time: 0.0,
                max_tilt: 0.0,
                max_command: 0.0,
                command_rate_rms: 0.0,
                rejected_steps: 0,
                diverged: false,
                n_events: 0,
                events: [EventMetrics::default(); MAX_EVENTS],
            },
            last_z_out: None,
            last_theta_out: None,
            z_out_now: false,
            theta_out_now: false,
            theta_known: false,
            holds: [HoldTracker::default(); 3],
            prev_w: None,
            sum_rate_sq: 0.0,
        }
    }

    fn close_window(&mut self, t: f64) {
        let n = self.m.n_events;
        if n == 0 {
            return;
        }
        let (band_z_out, last_z, theta_out, last_th, known, dt) = (
            self.z_out_now,
            self.last_z_out,
            self.theta_out_now,
            self.last_theta_out,
            self.theta_known,
            self.dt,
        );
        if let Some(ev) = self.m.events.get_mut(n - 1) {
            ev.window = t - ev.time;
            ev.recovery_time = match (band_z_out, last_z) {
                (true, _) => f64::INFINITY,
                (false, Some(tl)) => tl + dt - ev.time,
                (false, None) => 0.0,
            };
            ev.theta1_settle_time = if !known {
                f64::NAN
            } else {
                match (theta_out, last_th) {
                    (true, _) => f64::INFINITY,
                    (false, Some(tl)) => tl + dt - ev.time,
                    (false, None) => 0.0,
                }
            };
        }
    }

    /// An event fired at time t.
    pub fn event(&mut self, t: f64) {
        self.close_window(t);
        if self.m.n_events < MAX_EVENTS {
            if let Some(ev) = self.m.events.get_mut(self.m.n_events) {
                *ev = EventMetrics {
                    time: t,
                    ..EventMetrics::default()
                };
            }
            self.m.n_events += 1;
        }
        self.last_z_out = None;
        self.last_theta_out = None;
        self.z_out_now = false;
        self.theta_out_now = false;
    }

    /// One control instant.
    pub fn sample(&mut self, sample: &Sample) {
        let Sample {
            t,
            state: ref s,
            reference: ref r,
            ref w,
            ref controller,
            ref theta_true,
            ..
        } = *sample;
        let theta1_hat = if controller.adapts {
            Some(controller.theta_hat[0])
        } else {
            None
        };
        let theta1_true = theta_true[0];
        use crate::control::flags::{FAILSAFE_DESCENT, INPUT_REJECTED, MEASUREMENT_HELD};
        let rejected =
            controller.flags & (INPUT_REJECTED | MEASUREMENT_HELD | FAILSAFE_DESCENT) != 0;
        let e = [
            s[X] - r.x[0],
            s[Y] - r.y[0],
            s[Z] - r.z[0],
            wrap_angle(s[PSI] - r.psi[0]),
        ];
        for ((sq, mx), v) in self
            .sum_sq
            .iter_mut()
            .zip(self.m.max_abs_error.iter_mut())
            .zip(e)
        {
            *sq += v * v;
            *mx = max(*mx, abs(v));
        }
        self.m.final_error = e;
        let sp = sample.setpoint;
        for (i, h) in self.holds.iter_mut().enumerate() {
            let (x, target) = (
                s.get(i).copied().unwrap_or(0.0),
                sp.get(i).copied().unwrap_or(0.0),
            );
            h.sample(t, x, target, self.dt);
        }
        self.m.steps += 1;
        let ez = e[2];
        if self.m.n_events == 0 {
            self.m.max_abs_z_error_before_events =
                max(self.m.max_abs_z_error_before_events, abs(ez));
        }
        if w.iter().any(|v| *v <= 0.0 || *v >= 1.0) {
            self.m.saturation_time += self.dt;
        }
        self.m.max_command = w.iter().fold(self.m.max_command, |a, v| max(a, *v));
        if let Some(p) = self.prev_w {
            for (a, b) in w.iter().zip(p) {
                let r = (a - b) / self.dt;
                self.sum_rate_sq += r * r;
            }
        }
        self.prev_w = Some(*w);
        self.m.max_tilt = max(self.m.max_tilt, max(abs(s[PHI]), abs(s[THETA])));
        if rejected {
            self.m.rejected_steps += 1;
        }
        let n = self.m.n_events;
        if n > 0 {
            self.z_out_now = abs(ez) >= self.cfg.z_band;
            if self.z_out_now {
                self.last_z_out = Some(t);
            }
            if let Some(th) = theta1_hat {
                self.theta_known = true;
                self.theta_out_now = abs(th - theta1_true) > self.cfg.theta_band * theta1_true;
                if self.theta_out_now {
                    self.last_theta_out = Some(t);
                }
            }
            if let Some(ev) = self.m.events.get_mut(n - 1) {
                let drop = -ez;
                if drop > ev.max_drop {
                    ev.max_drop = drop;
                    ev.t_max_drop = t - ev.time;
                }
                if ez > ev.max_rise {
                    ev.max_rise = ez;
                    ev.t_max_rise = t - ev.time;
                }
                ev.max_xy_drift = max(ev.max_xy_drift, sqrt(e[0] * e[0] + e[1] * e[1]));
                ev.z_error_end = ez;
            }
        }
    }

    /// The flight ended (or diverged) at time t.
    pub fn finish(&mut self, t: f64, diverged: bool) -> Metrics {
        self.close_window(t);
        for (i, h) in self.holds.iter_mut().enumerate() {
            h.close(t);
            if let (Some(o), Some(st)) =
                (self.m.overshoot.get_mut(i), self.m.steady_error.get_mut(i))
            {
                *o = h.overshoot;
                *st = h.steady;
            }
        }
        self.m.duration = t;
        self.m.diverged = diverged;
        let n = self.m.steps.max(1) as f64;
        self.m.rms_error = self.sum_sq.map(|v| sqrt(v / n));
        let rates = 4.0 * (self.m.steps.max(2) - 1) as f64;
        self.m.command_rate_rms = sqrt(self.sum_rate_sq / rates);
        self.m
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::ReferenceSample;
    use crate::sim::{ControllerSnapshot, Sample};

    fn sample(
        t: f64,
        x: f64,
        z: f64,
        z_ref: f64,
        x_sp: f64,
        theta_hat: f64,
        theta_true: f64,
    ) -> Sample {
        let mut state = [0.0; 12];
        state[X] = x;
        state[Z] = z;
        let mut reference = ReferenceSample::hold(x_sp, 0.0, z_ref, 0.0);
        reference.x[0] = x_sp;
        Sample {
            t,
            state,
            reference,
            setpoint: [x_sp, 0.0, z_ref, 0.0],
            measurement: crate::measurement::Measurement::from_state(&state),
            w: [0.5; 4],
            w_applied: [0.5; 4],
            controller: ControllerSnapshot {
                theta_hat: [theta_hat; 4],
                adapts: true,
                ..ControllerSnapshot::default()
            },
            theta_true: [theta_true; 4],
            payload_mass: 0.0,
        }
    }

    #[test]
    fn synthetic_dip_recovery_and_convergence() {
        // z_ref = 1; after an event at t = 2 s, z dips as 1 − 0.1 sin(π(t−2)/2) for 2 s (largest
        // drop 0.1 m at 1 s after), then is back at 1. |z − z_d| ≥ 0.02 while
        // sin(π τ/2) ≥ 0.2, i.e. until τ = 2 − (2/π) asin(0.2) = 1.8718 s. θ̂ reaches its truth
        // (within 2 %) at τ = 0.5 s.
        let dt = 1e-3;
        let mut acc = MetricsAccumulator::new(MetricsConfig::default(), dt);
        for k in 0..6000 {
            let t = k as f64 * dt;
            if k == 2000 {
                acc.event(t);
            }
            let tau = t - 2.0;
            let z = if (0.0..2.0).contains(&tau) {
                1.0 - 0.1 * (core::f64::consts::PI * tau / 2.0).sin()
            } else {
                1.0
            };
            let th = if tau < 0.0 {
                7.0
            } else if tau < 0.5 {
                7.0 - 2.0 * tau / 0.5
            } else {
                5.0
            };
            acc.sample(&sample(
                t,
                0.0,
                z,
                1.0,
                0.0,
                th,
                if tau < 0.0 { 7.0 } else { 5.0 },
            ));
        }
        let m = acc.finish(6.0, false);
        let e = m.events[0];
        assert_eq!(m.n_events, 1);
        assert!((e.max_drop - 0.1).abs() < 1e-9 && (e.t_max_drop - 1.0).abs() < 1e-9);
        let want = 2.0 - 2.0 / core::f64::consts::PI * 0.2f64.asin();
        assert!(
            (e.recovery_time - want).abs() <= 1.5e-3,
            "{} vs {want}",
            e.recovery_time
        );
        // |θ̂ − 5| > 0.1 until 7 − 4τ ≤ 5.1, τ = 0.475 s.
        assert!(
            (e.theta1_settle_time - 0.475).abs() <= 1.5e-3,
            "{}",
            e.theta1_settle_time
        );
        assert!(e.max_rise.abs() < 1e-12);
    }

    #[test]
    fn synthetic_overshoot_and_steady_error() {
        // x setpoint ramps 0 → 1 over [1, 6] s and holds; x follows 0.5 s late, overshoots
        // by 0.1 m as a decaying bump, and settles 0.02 m short.
        let dt = 1e-3;
        let mut acc = MetricsAccumulator::new(MetricsConfig::default(), dt);
        for k in 0..15000 {
            let t = k as f64 * dt;
            let sp = ((t - 1.0) / 5.0).clamp(0.0, 1.0);
            let lag = ((t - 1.5) / 5.0).clamp(0.0, 1.0);
            let bump = if t > 6.5 {
                0.12 * ((t - 6.5) * 2.0).sin().max(0.0) * (-(t - 6.5)).exp()
            } else {
                0.0
            };
            let settle = if t > 6.5 {
                -0.02 * (1.0 - (-(t - 6.5) * 3.0).exp())
            } else {
                0.0
            };
            acc.sample(&sample(t, lag + bump + settle, 1.0, 1.0, sp, 1.0, 1.0));
        }
        let m = acc.finish(15.0, false);
        // Largest of 0.12 sin(2τ) e^{−τ} − 0.02(1 − e^{−3τ}) over τ: found numerically below.
        let mut best: f64 = 0.0;
        for k in 0..100000 {
            let tau = k as f64 * 1e-4;
            best = best.max(
                0.12 * (2.0 * tau).sin().max(0.0) * (-tau).exp()
                    - 0.02 * (1.0 - (-3.0 * tau).exp()),
            );
        }
        assert!(
            (m.overshoot[0] - best).abs() < 1e-4,
            "{} vs {best}",
            m.overshoot[0]
        );
        assert!(
            (m.steady_error[0] - 0.02).abs() < 1e-4,
            "{}",
            m.steady_error[0]
        );
    }
}
