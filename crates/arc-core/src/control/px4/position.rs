//! Position and velocity control after PX4's `PositionControl`: position P → velocity setpoint
//! (feed-forward added, limited) → velocity PID with acceleration feed-forward → a thrust
//! vector: its direction from the horizontal acceleration and gravity, tilt-limited; its size
//! from the vertical acceleration and the hover thrust; vertical thrust first, a horizontal
//! margin kept; anti-windup vertical by freezing and horizontal by tracking.
//!
//! World frame z up. Thrust is normalised: 1 is every rotor at full command, so the thrust
//! vector's length is the mean of w² (total thrust / 4 cT); the vehicle hovers at `hover`.

use crate::math::{clamp, cos, exp, max, min, sin, sqrt};

/// Largest |v̇| the velocity derivative takes (m/s²): beyond anything the vehicle does, it only
/// keeps the law bounded whatever the period.
pub const VEL_DOT_LIMIT: f64 = 1e3;

/// Gains and limits of the position and velocity loops (SI, PX4's MPC_* meaning).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PositionGains {
    /// Position P gains [xy, xy, z] (1/s).
    pub pos_p: [f64; 3],
    /// Velocity P gains (m/s² per m/s).
    pub vel_p: [f64; 3],
    /// Velocity I gains (m/s² per m).
    pub vel_i: [f64; 3],
    /// Velocity D gains (m/s² per m/s²).
    pub vel_d: [f64; 3],
    /// Largest horizontal speed setpoint (m/s).
    pub vel_max_xy: f64,
    /// Largest climb rate setpoint (m/s).
    pub vel_max_up: f64,
    /// Largest descent rate setpoint (m/s).
    pub vel_max_down: f64,
    /// Largest tilt of the thrust vector (rad), in (0, π/2).
    pub tilt_max: f64,
    /// Least collective thrust (normalised).
    pub thr_min: f64,
    /// Largest collective thrust (normalised).
    pub thr_max: f64,
    /// Horizontal thrust kept free of the vertical priority (normalised).
    pub thr_xy_margin: f64,
    /// Cut-off of the velocity derivative's low-pass (Hz).
    pub vel_d_cutoff: f64,
    /// Gravity (m/s²).
    pub g: f64,
}

/// What the loops read.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PositionInput {
    /// Position (m).
    pub position: [f64; 3],
    /// Velocity (m/s).
    pub velocity: [f64; 3],
    /// Reference position, velocity and acceleration per axis: rows x, y, z.
    pub reference: [[f64; 3]; 3],
}

/// One period's result, with the integrator update it asks for.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PositionOutput {
    /// Velocity setpoint (m/s).
    pub vel_sp: [f64; 3],
    /// Velocity error v_sp − v (m/s).
    pub vel_error: [f64; 3],
    /// Acceleration setpoint (m/s²).
    pub acc_sp: [f64; 3],
    /// The thrust vector (normalised, world frame) after saturation.
    pub thrust: [f64; 3],
    /// The desired body z: the thrust vector's direction (unit).
    pub body_z: [f64; 3],
    /// The tilt limit bound.
    pub tilt_limited: bool,
    /// The thrust vector was saturated.
    pub thrust_limited: bool,
    /// The integrand after anti-windup (m/s), times the I gains in `commit`.
    integrand: [f64; 3],
}

/// The loops' state: the velocity integral (m/s²), the derivative filter, the hover thrust.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PositionControl {
    integral: [f64; 3],
    last_velocity: Option<[f64; 3]>,
    vel_dot: [f64; 3],
    hover: f64,
}

/// Turn a unit vector `b` towards world z so that its tilt is at most `tilt_max` (rad), keeping
/// its azimuth. Returns it and whether it was limited.
pub fn limit_tilt(b: &[f64; 3], tilt_max: f64) -> ([f64; 3], bool) {
    let cos_tilt = b[2];
    if cos_tilt >= cos(tilt_max) {
        return (*b, false);
    }
    let h = sqrt(b[0] * b[0] + b[1] * b[1]);
    let (s, c) = (sin(tilt_max), cos(tilt_max));
    if h > 1e-12 {
        ([b[0] / h * s, b[1] / h * s, c], true)
    } else {
        // Straight down: no azimuth to keep; lean along x.
        ([s, 0.0, c], true)
    }
}

/// PX4's thrust saturation: the vertical component first, up to `thr_max` less the horizontal
/// margin min(|T_xy|, `margin`); the horizontal part then gets what is left of `thr_max`.
/// Returns the thrust and whether it changed.
pub fn saturate_thrust(t: &[f64; 3], thr_max: f64, margin: f64) -> ([f64; 3], bool) {
    let [tx, ty, tz] = *t;
    let n_xy = sqrt(tx * tx + ty * ty);
    let max2 = thr_max * thr_max;
    let kept = min(n_xy, margin);
    let tz_max = sqrt(max(max2 - kept * kept, 0.0));
    let tz_new = min(tz, tz_max);
    let xy_max = sqrt(max(max2 - tz_new * tz_new, 0.0));
    let (nx, ny) = if n_xy > xy_max && n_xy > 0.0 {
        (tx / n_xy * xy_max, ty / n_xy * xy_max)
    } else {
        (tx, ty)
    };
    let out = [nx, ny, tz_new];
    (out, out != *t)
}

impl PositionControl {
    /// Loops at rest with the hover thrust `hover`.
    pub fn new(hover: f64) -> Self {
        Self {
            integral: [0.0; 3],
            last_velocity: None,
            vel_dot: [0.0; 3],
            hover,
        }
    }

    /// The hover thrust in use (normalised).
    pub fn hover(&self) -> f64 {
        self.hover
    }

    /// The velocity integral (m/s²).
    pub fn integral(&self) -> [f64; 3] {
        self.integral
    }

    /// A new hover thrust, bumpless: the vertical integral takes up the difference so that the
    /// thrust asked for at zero acceleration stays the same, ∫_z −= (h_new − h)·g/h_new (z up).
    pub fn update_hover_thrust(&mut self, h_new: f64, g: f64) {
        if h_new.is_nan() || h_new <= 0.0 || h_new.is_infinite() {
            return;
        }
        let next = self.integral[2] - (h_new - self.hover) * g / h_new;
        if next.is_finite() {
            self.integral[2] = clamp(next, -g, g);
        }
        self.hover = h_new;
    }

    /// Update the velocity derivative's low-pass (every flown period).
    pub fn filter(&mut self, v: &[f64; 3], cutoff: f64, dt: f64) {
        if let Some(prev) = self.last_velocity {
            let alpha = 1.0 - exp(-2.0 * core::f64::consts::PI * cutoff * dt);
            for ((a, x), p) in self.vel_dot.iter_mut().zip(v).zip(prev) {
                let raw = clamp((x - p) / dt, -VEL_DOT_LIMIT, VEL_DOT_LIMIT);
                let next = *a + alpha * (raw - *a);
                if next.is_finite() {
                    *a = clamp(next, -VEL_DOT_LIMIT, VEL_DOT_LIMIT);
                }
            }
        }
        self.last_velocity = Some(*v);
    }

    /// One period of the loops; nothing is stored (see [`PositionControl::commit`]).
    pub fn compute(&self, k: &PositionGains, i: &PositionInput) -> PositionOutput {
        let g = k.g;
        let [rx, ry, rz] = i.reference;
        let p = i.position;
        let v = i.velocity;
        // Position P with the reference velocity fed forward, then the limits.
        let mut vsp = [
            rx[1] + k.pos_p[0] * (rx[0] - p[0]),
            ry[1] + k.pos_p[1] * (ry[0] - p[1]),
            rz[1] + k.pos_p[2] * (rz[0] - p[2]),
        ];
        let n = sqrt(vsp[0] * vsp[0] + vsp[1] * vsp[1]);
        if n > k.vel_max_xy {
            vsp[0] *= k.vel_max_xy / n;
            vsp[1] *= k.vel_max_xy / n;
        }
        vsp[2] = clamp(vsp[2], -k.vel_max_down, k.vel_max_up);
        let mut ev = [vsp[0] - v[0], vsp[1] - v[1], vsp[2] - v[2]];
        let aff = [rx[2], ry[2], rz[2]];
        let mut acc = [0.0; 3];
        for (j, a) in acc.iter_mut().enumerate() {
            let at = |x: &[f64; 3]| x.get(j).copied().unwrap_or(0.0);
            *a = at(&k.vel_p) * at(&ev) + at(&self.integral) - at(&k.vel_d) * at(&self.vel_dot)
                + at(&aff);
        }
        // Direction from the horizontal acceleration against gravity, tilt-limited.
        let d = [acc[0], acc[1], g];
        let nd = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
        let (body_z, tilt_limited) = limit_tilt(&d.map(|x| x / nd), k.tilt_max);
        // Size: hover thrust gives g; projected onto the body z, at least thr_min.
        let collective = max((acc[2] + g) * (self.hover / g) / body_z[2], k.thr_min);
        let raw = body_z.map(|b| b * collective);
        // Vertical anti-windup: no integration further into a saturated vertical thrust.
        if (raw[2] >= k.thr_max && ev[2] >= 0.0) || (raw[2] <= k.thr_min && ev[2] <= 0.0) {
            ev[2] = 0.0;
        }
        let (thrust, thrust_limited) = saturate_thrust(&raw, k.thr_max, k.thr_xy_margin);
        // Horizontal anti-windup by tracking: the acceleration the saturated thrust gives.
        let prod = [thrust[0] * g / self.hover, thrust[1] * g / self.hover];
        let asp2 = acc[0] * acc[0] + acc[1] * acc[1];
        let lim = if asp2 > prod[0] * prod[0] + prod[1] * prod[1] {
            prod
        } else {
            [acc[0], acc[1]]
        };
        let arw = 2.0 / k.vel_p[0];
        ev[0] -= arw * (acc[0] - lim[0]);
        ev[1] -= arw * (acc[1] - lim[1]);
        let tn = sqrt(thrust[0] * thrust[0] + thrust[1] * thrust[1] + thrust[2] * thrust[2]);
        let body_z = if tn > 1e-9 {
            thrust.map(|x| x / tn)
        } else {
            body_z
        };
        PositionOutput {
            vel_sp: vsp,
            vel_error: [vsp[0] - v[0], vsp[1] - v[1], vsp[2] - v[2]],
            acc_sp: acc,
            thrust,
            body_z,
            tilt_limited,
            thrust_limited,
            integrand: ev,
        }
    }

    /// Integrate what `compute` asked for; |∫| ≤ g on every axis (PX4 bounds the vertical one
    /// so; the horizontal bound here only keeps the law bounded); a non-finite update is not
    /// stored.
    pub fn commit(&mut self, k: &PositionGains, out: &PositionOutput, dt: f64) {
        for ((s, e), ki) in self.integral.iter_mut().zip(out.integrand).zip(k.vel_i) {
            let next = *s + e * ki * dt;
            if next.is_finite() {
                *s = clamp(next, -k.g, k.g);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    pub(crate) fn gains() -> PositionGains {
        PositionGains {
            pos_p: [0.95, 0.95, 1.0],
            vel_p: [1.8, 1.8, 4.0],
            vel_i: [0.4, 0.4, 2.0],
            vel_d: [0.2, 0.2, 0.0],
            vel_max_xy: 12.0,
            vel_max_up: 3.0,
            vel_max_down: 1.5,
            tilt_max: 45f64.to_radians(),
            thr_min: 0.12,
            thr_max: 1.0,
            thr_xy_margin: 0.3,
            vel_d_cutoff: 5.0,
            g: 9.81,
        }
    }

    #[test]
    fn vertical_thrust_has_priority_with_a_horizontal_margin() {
        // Asking 0.9 up and 0.8 sideways: the vertical part is kept up to √(1 − 0.3²), the
        // horizontal part gets the rest of the unit disc.
        let (t, lim) = saturate_thrust(&[0.8, 0.0, 0.99], 1.0, 0.3);
        assert!(lim);
        let tz = (1.0f64 - 0.09).sqrt();
        assert!((t[2] - tz).abs() < 1e-12, "{t:?}");
        assert!((t[0] - (1.0 - tz * tz).sqrt()).abs() < 1e-12);
        // Below the vertical limit, vertical untouched, horizontal cut to fit.
        let (t, _) = saturate_thrust(&[0.8, 0.6, 0.7], 1.0, 0.3);
        assert_eq!(t[2], 0.7);
        let n = (t[0] * t[0] + t[1] * t[1]).sqrt();
        assert!((n - (1.0f64 - 0.49).sqrt()).abs() < 1e-12);
        assert!((t[0] / t[1] - 0.8 / 0.6).abs() < 1e-12);
        // Inside the disc: unchanged.
        assert_eq!(
            saturate_thrust(&[0.1, 0.1, 0.5], 1.0, 0.3),
            ([0.1, 0.1, 0.5], false)
        );
    }

    #[test]
    fn hover_on_target_asks_for_hover_thrust() {
        let k = gains();
        let c = PositionControl::new(0.354);
        let i = PositionInput {
            position: [0.0, 0.0, 1.0],
            velocity: [0.0; 3],
            reference: [[0.0; 3], [0.0; 3], [1.0, 0.0, 0.0]],
        };
        let o = c.compute(&k, &i);
        assert!((o.thrust[2] - 0.354).abs() < 1e-12 && o.thrust[0] == 0.0);
    }

    #[test]
    fn bumpless_hover_thrust_change() {
        let k = gains();
        let mut c = PositionControl::new(0.354);
        let i = PositionInput {
            position: [0.0, 0.0, 1.0],
            velocity: [0.0; 3],
            reference: [[0.0; 3], [0.0; 3], [1.0, 0.0, 0.0]],
        };
        let before = c.compute(&k, &i).thrust[2];
        c.update_hover_thrust(0.4, k.g);
        let after = c.compute(&k, &i).thrust[2];
        assert!((before - after).abs() < 1e-12, "{before} {after}");
    }

    #[test]
    fn held_saturation_keeps_the_integrals_bounded() {
        let k = gains();
        let mut c = PositionControl::new(0.354);
        // Far below and far to the side for a long time: thrust saturated throughout.
        let i = PositionInput {
            position: [-50.0, 0.0, -50.0],
            velocity: [0.0; 3],
            reference: [[0.0; 3], [0.0; 3], [0.0; 3]],
        };
        for _ in 0..200_000 {
            let o = c.compute(&k, &i);
            c.commit(&k, &o, 1e-3);
        }
        // Vertical: frozen once the thrust sits at its maximum; never beyond g.
        assert!(c.integral().iter().all(|v| v.abs() <= k.g));
        let o = c.compute(&k, &i);
        assert!(o.thrust_limited);
        // Horizontal tracking keeps it well inside its bound.
        assert!(c.integral()[0].abs() < k.g, "{:?}", c.integral());
    }
}
