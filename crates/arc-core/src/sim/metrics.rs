//! Flight metrics, accumulated in O(1) memory while the flight runs, so that a sweep of many
//! flights needs no logs. Python only formats them.
//!
//! Errors are measured against the filtered reference (what the controller is asked to track).
//! Per event, over the window from the event to the next event (or the end of the flight):
//! the largest drop (z_d − z) and rise (z − z_d) with their times, the time until |z − z_d|
//! stays below `z_band` for good, the time until θ̂1 stays within `theta_band` (relative) of the
//! plant's true cT/M for good, and the largest horizontal drift. "For good" means to the end of
//! the window; a window that ends outside the band gives +∞ ("never"). Events that fire at the
//! same control instant share one window.
//!
//! The flight's [`Outcome`] is judged alongside (see [`super::outcome`]).

use super::outcome::{Outcome, OutcomeJudge, OutcomeLimits, ThetaBox};
use crate::math::{abs, floor, max, sqrt, wrap_angle};
use crate::sim::events::MAX_EVENTS;
use crate::sim::Sample;
use crate::state::{State, PHI, PSI, THETA, X, Y, Z};

/// The steady-state error is the mean |error| over this final part of a hold (s).
pub const STEADY_WINDOW: f64 = 1.0;
/// The window is kept as this many bins of equal time, plus the one being filled, so that its
/// length is known to within one bin (`STEADY_WINDOW / STEADY_BINS`) in O(1) memory.
pub const STEADY_BINS: usize = 10;
/// Shortest setpoint hold whose end counts for the steady-state error (s).
pub const STEADY_MIN_HOLD: f64 = 3.0;

/// Sums of |error| over the last [`STEADY_BINS`] whole bins of a hold and the bin being filled.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
struct FinalWindow {
    bins: [(f64, u32); STEADY_BINS],
    current: (f64, u32),
    index: u64,
    /// Where the current bin ends, less a margin: below it no sample can belong to a later bin,
    /// so the bin index (a division and a floor) is computed only near a boundary.
    next_check: f64,
}

impl FinalWindow {
    const BIN: f64 = STEADY_WINDOW / STEADY_BINS as f64;

    fn add(&mut self, since_start: f64, v: f64) {
        if since_start >= self.next_check {
            self.advance(since_start);
        }
        self.current.0 += v;
        self.current.1 += 1;
    }

    #[cold]
    fn advance(&mut self, since_start: f64) {
        let idx = floor(since_start / Self::BIN);
        let idx = if idx >= 0.0 && idx < u64::MAX as f64 {
            idx as u64
        } else {
            0
        };
        if idx > self.index {
            if idx - self.index > STEADY_BINS as u64 {
                // Bins longer than the window: nothing older than the current one counts.
                self.bins = [(0.0, 0); STEADY_BINS];
            } else {
                // Each whole bin moves into the ring (empty ones too, for a coarse dt).
                while self.index < idx {
                    if let Some(b) = self
                        .bins
                        .get_mut((self.index % STEADY_BINS as u64) as usize)
                    {
                        *b = self.current;
                    }
                    self.current = (0.0, 0);
                    self.index += 1;
                }
            }
            self.current = (0.0, 0);
            self.index = idx;
        }
        // floor(s / BIN) > index needs s ≥ (index + 1)·BIN to within the division's rounding.
        self.next_check = (self.index + 1) as f64 * Self::BIN * (1.0 - 1e-12);
    }

    fn mean(&self) -> f64 {
        let (s, n) = self
            .bins
            .iter()
            .fold(self.current, |(s, n), (bs, bn)| (s + bs, n + bn));
        if n == 0 {
            0.0
        } else {
            s / n as f64
        }
    }
}

/// Overshoot and steady-state error of one axis against its (unfiltered) setpoint.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
struct HoldTracker {
    prev_sp: Option<f64>,
    direction: f64,
    hold_start: Option<f64>,
    window: FinalWindow,
    /// An event has fired since the last setpoint change: what follows is its response, not
    /// overshoot of the move.
    after_event: bool,
    overshoot: f64,
    steady: f64,
}

impl HoldTracker {
    fn sample(&mut self, t: f64, x: f64, sp: f64) {
        match self.prev_sp {
            Some(p) if p != sp => {
                self.close(t);
                self.direction = if sp > p { 1.0 } else { -1.0 };
                self.hold_start = None;
                self.after_event = false;
            }
            Some(_) if self.hold_start.is_none() => {
                self.hold_start = Some(t);
                self.window = FinalWindow::default();
            }
            _ => {}
        }
        self.prev_sp = Some(sp);
        if let Some(t0) = self.hold_start {
            self.window.add(t - t0, abs(x - sp));
            if self.direction != 0.0 && !self.after_event {
                self.overshoot = max(self.overshoot, self.direction * (x - sp));
            }
        }
    }

    fn close(&mut self, t: f64) {
        if let Some(t0) = self.hold_start {
            if t - t0 >= STEADY_MIN_HOLD && self.direction != 0.0 {
                self.steady = max(self.steady, self.window.mean());
            }
        }
    }
}

crate::param_set! {
    /// Thresholds of the metrics, and the limits that decide the flight's outcome.
    #[derive(Debug, Clone, Copy, PartialEq)]
    pub struct MetricsConfig (names "", errors "") {
        /// Altitude band for "recovered" (m).
        z_band: f64 = 0.02, Positive, "m";
        /// Relative band for "θ̂1 converged".
        theta_band: f64 = 0.02, Positive, "1";
    }
    extra {
        /// The limits that decide the flight's outcome.
        limits: OutcomeLimits = OutcomeLimits::default();
    }
}

impl MetricsConfig {
    /// Bands finite and > 0, and valid outcome limits.
    pub fn validate(&self) -> Result<(), crate::error::Error> {
        self.validate_params()?;
        self.limits.validate()
    }
}

/// Metrics of the window after one event. Times are seconds after the event.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EventMetrics {
    /// Time of the event (s).
    pub time: f64,
    /// How many events fired at that instant (they share the window).
    pub count: usize,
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
    /// θ̂1/θ1 − 1 at the last control instant before the event: how far noise or a wrong
    /// model had biased the estimate while nothing changed (NaN if no estimate).
    pub theta1_bias_before: f64,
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
            count: 0,
            max_drop: 0.0,
            t_max_drop: 0.0,
            max_rise: 0.0,
            t_max_rise: 0.0,
            recovery_time: 0.0,
            theta1_settle_time: f64::NAN,
            theta1_bias_before: f64::NAN,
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
    /// overshoot against the unfiltered setpoint, from the move until the next move or the next
    /// event, whichever comes first (what follows an event is the event's response).
    pub overshoot: [f64; 3],
    /// Steady-state error per axis [x, y, z] (m): the mean |position − setpoint| over the final
    /// [`STEADY_WINDOW`] s (to within one bin of 0.1 s) of each hold of at least
    /// [`STEADY_MIN_HOLD`] s that follows a move; the largest over the holds.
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
    /// How the flight ended (see [`super::outcome`]).
    pub outcome: Outcome,
    /// When the outcome was decided (s; NaN for [`Outcome::Ok`]).
    pub outcome_time: f64,
    /// True for every outcome but [`Outcome::Ok`]. (Before outcomes existed it meant only what
    /// is now [`Outcome::Numerical`].)
    pub diverged: bool,
    /// The plant's true Θ left the box the controller was designed for at some time.
    pub theta_outside_box: bool,
    /// The first such time (s; NaN if never).
    pub theta_outside_box_time: f64,
    /// Metrics windows opened: events at distinct instants (simultaneous ones share a window).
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
    /// θ̂1 and θ1 at the last control instant (θ̂1 NaN without estimates), for an event's
    /// `theta1_bias_before`: divided only when an event fires.
    last_theta1: (f64, f64),
    holds: [HoldTracker; 3],
    prev_w: Option<[f64; 4]>,
    sum_rate_sq: f64,
    judge: OutcomeJudge,
}

impl MetricsAccumulator {
    /// A fresh accumulator for a flight of `total_steps` control periods of dt, flown by a
    /// controller designed for `theta_box`.
    pub fn new(cfg: MetricsConfig, dt: f64, total_steps: u64, theta_box: Option<ThetaBox>) -> Self {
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
                outcome: Outcome::Ok,
                outcome_time: f64::NAN,
                diverged: false,
                theta_outside_box: false,
                theta_outside_box_time: f64::NAN,
                n_events: 0,
                events: [EventMetrics::default(); MAX_EVENTS],
            },
            last_z_out: None,
            last_theta_out: None,
            z_out_now: false,
            theta_out_now: false,
            theta_known: false,
            last_theta1: (f64::NAN, f64::NAN),
            holds: [HoldTracker::default(); 3],
            prev_w: None,
            sum_rate_sq: 0.0,
            judge: OutcomeJudge::new(cfg.limits, total_steps, theta_box),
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
        self.judge.event();
        for h in &mut self.holds {
            h.after_event = true;
        }
        if let Some(ev) = self
            .m
            .n_events
            .checked_sub(1)
            .and_then(|i| self.m.events.get_mut(i))
        {
            if ev.time == t {
                ev.count += 1;
                return;
            }
        }
        self.close_window(t);
        if self.m.n_events < MAX_EVENTS {
            if let Some(ev) = self.m.events.get_mut(self.m.n_events) {
                *ev = EventMetrics {
                    time: t,
                    count: 1,
                    theta1_bias_before: self.last_theta1.0 / self.last_theta1.1 - 1.0,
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
        self.last_theta1 = (theta1_hat.unwrap_or(f64::NAN), theta1_true);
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
            h.sample(t, x, target);
        }
        self.judge
            .sample(t, s, [r.x[0], r.y[0], r.z[0]], controller.flags, theta_true);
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

    /// The plant advanced over one period from `before` to `after`, with the floor on; `z_ref`
    /// is the filtered reference z of that period (for the touchdown test of the outcome).
    pub fn advanced(&mut self, before: &State, after: &State, z_ref: f64) {
        self.judge.advanced(before, after, z_ref);
    }

    /// The flight ended at time t; `numerical` if the plant's step failed and stopped it.
    pub fn finish(&mut self, t: f64, numerical: bool) -> Metrics {
        self.close_window(t);
        self.judge.finish(t, numerical);
        let (outcome, outcome_time) = self.judge.outcome();
        self.m.outcome = outcome;
        self.m.outcome_time = outcome_time;
        self.m.diverged = outcome != Outcome::Ok;
        let out_t = self.judge.outside_box_time();
        self.m.theta_outside_box = !out_t.is_nan();
        self.m.theta_outside_box_time = out_t;
        for (i, h) in self.holds.iter_mut().enumerate() {
            h.close(t);
            if let (Some(o), Some(st)) =
                (self.m.overshoot.get_mut(i), self.m.steady_error.get_mut(i))
            {
                // + 0.0 turns the −0.0 of a downward move that never went past into 0.0.
                *o = h.overshoot + 0.0;
                *st = h.steady;
            }
        }
        self.m.duration = t;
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
            load: crate::plant::cable::LoadSample::NONE,
        }
    }

    #[test]
    fn synthetic_dip_recovery_and_convergence() {
        // z_ref = 1; after an event at t = 2 s, z dips as 1 − 0.1 sin(π(t−2)/2) for 2 s (largest
        // drop 0.1 m at 1 s after), then is back at 1. |z − z_d| ≥ 0.02 while
        // sin(π τ/2) ≥ 0.2, i.e. until τ = 2 − (2/π) asin(0.2) = 1.8718 s. θ̂ reaches its truth
        // (within 2 %) at τ = 0.5 s.
        let dt = 1e-3;
        let mut acc = MetricsAccumulator::new(MetricsConfig::default(), dt, 1 << 20, None);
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
        let mut acc = MetricsAccumulator::new(MetricsConfig::default(), dt, 1 << 20, None);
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

    #[test]
    fn simultaneous_events_share_a_window() {
        let dt = 1e-3;
        let mut acc = MetricsAccumulator::new(MetricsConfig::default(), dt, 1 << 20, None);
        for k in 0..3000 {
            let t = k as f64 * dt;
            if k == 1000 {
                acc.event(t);
                acc.event(t);
                acc.event(t);
            }
            if k == 2000 {
                acc.event(t);
            }
            let z = if k >= 1000 { 0.95 } else { 1.0 };
            acc.sample(&sample(t, 0.0, z, 1.0, 0.0, 1.0, 1.0));
        }
        let m = acc.finish(3.0, false);
        assert_eq!(m.n_events, 2);
        assert_eq!((m.events[0].count, m.events[1].count), (3, 1));
        assert!((m.events[0].window - 1.0).abs() < 1e-12);
        assert!((m.events[0].max_drop - 0.05).abs() < 1e-12);
        assert_eq!(m.outcome, Outcome::Ok);
        assert!(!m.diverged && m.outcome_time.is_nan());
    }

    #[test]
    fn overshoot_stops_at_the_next_event() {
        // x setpoint steps 0 → 1 at 1 s; x overshoots to 1.05 at 2 s, an event fires at 3 s and
        // x then goes to 1.2: the overshoot of the move is 0.05.
        let dt = 1e-3;
        let mut acc = MetricsAccumulator::new(MetricsConfig::default(), dt, 1 << 20, None);
        for k in 0..6000 {
            let t = k as f64 * dt;
            if k == 3000 {
                acc.event(t);
            }
            let sp = if t >= 1.0 { 1.0 } else { 0.0 };
            let x = if t < 1.0 {
                0.0
            } else if t < 3.0 {
                1.0 + 0.05 * (core::f64::consts::PI * (t - 1.0) / 2.0).sin()
            } else {
                1.2
            };
            acc.sample(&sample(t, x, 1.0, 1.0, sp, 1.0, 1.0));
        }
        let m = acc.finish(6.0, false);
        assert!((m.overshoot[0] - 0.05).abs() < 1e-9, "{}", m.overshoot[0]);
        // The hold's final second sits at 1.2: its steady-state error is 0.2.
        assert!(
            (m.steady_error[0] - 0.2).abs() < 1e-12,
            "{}",
            m.steady_error[0]
        );
    }

    #[test]
    fn final_window_is_the_last_second_to_one_bin() {
        // |e| = 0.1 until 0.5 s before the end of a 5 s hold, then 0: over a final window of
        // L ∈ [1.0, 1.1] s the mean is 0.1 (L − 0.5)/L ∈ [0.05, 0.1·0.6/1.1].
        let mut w = FinalWindow::default();
        let dt = 1e-3;
        for k in 0..5000 {
            let t = k as f64 * dt;
            w.add(t, if t < 4.5 { 0.1 } else { 0.0 });
        }
        let m = w.mean();
        assert!((0.05 - 1e-12..=0.06 / 1.1 + 1e-12).contains(&m), "{m}");
        // A coarse period longer than the window keeps only the bin being filled.
        let mut w = FinalWindow::default();
        w.add(0.0, 1.0);
        w.add(5.0, 3.0);
        assert_eq!(w.mean(), 3.0);
    }
}
