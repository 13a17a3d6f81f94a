//! Wind: a steady component, Dryden turbulence (MIL-F-8785C, low-altitude form) and discrete
//! 1-cosine gusts, turned into a force and a moment on the vehicle.
//!
//! The paper names wind gusts as future work; this is that test. The vehicle has no aerodynamic
//! model otherwise, so the wind acts through a linear drag F = c_d (v_wind − v) (inertial frame)
//! applied at a centre of pressure r_cp above the centre of mass, giving the moment
//! r_cp × Rᵀ F. Turbulence is generated in a frozen field carried past the vehicle at the mean
//! wind speed (at least 1 m/s), with seeded noise.

use nalgebra::Vector3;

use crate::error::{finite, non_negative, positive, Error};
use crate::math::{cos, exp, sqrt};
use crate::rng::Rng;

/// How many 1-cosine gusts one wind holds.
pub const MAX_GUSTS: usize = 4;

/// A discrete gust v(t) = V/2 (1 − cos(2π (t − t0)/T)) on [t0, t0 + T].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gust {
    /// Start (s).
    pub start: f64,
    /// Duration T (s).
    pub duration: f64,
    /// Peak wind velocity V (m/s, inertial frame).
    pub peak: [f64; 3],
}

impl Gust {
    fn velocity(&self, t: f64) -> Vector3<f64> {
        let tau = t - self.start;
        if tau < 0.0 || tau > self.duration {
            return Vector3::zeros();
        }
        let s = 0.5 * (1.0 - cos(2.0 * core::f64::consts::PI * tau / self.duration));
        Vector3::from(self.peak) * s
    }
}

/// Dryden turbulence intensity and scale.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Dryden {
    /// Wind speed at 20 ft (6.1 m), W20 (m/s): σ_w = 0.1 W20.
    pub w20: f64,
    /// Altitude the scales are taken at (m), e.g. the flight height.
    pub altitude: f64,
}

/// Wind configuration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WindConfig {
    /// Steady wind (m/s, inertial).
    pub mean: [f64; 3],
    /// Turbulence, if any.
    pub dryden: Option<Dryden>,
    /// Discrete gusts.
    pub gusts: [Option<Gust>; MAX_GUSTS],
    /// Linear drag coefficient c_d (N s/m).
    pub drag: f64,
    /// Centre of pressure in the body frame (m).
    pub centre_of_pressure: [f64; 3],
}

impl Default for WindConfig {
    /// No wind; drag 0.3 N s/m (about what a 0.7 m quadrotor's frame and rotors give at low
    /// speed); centre of pressure 5 cm above the centre of mass.
    fn default() -> Self {
        Self {
            mean: [0.0; 3],
            dryden: None,
            gusts: [None; MAX_GUSTS],
            drag: 0.3,
            centre_of_pressure: [0.0, 0.0, 0.05],
        }
    }
}

impl WindConfig {
    /// Check every field.
    pub fn validate(&self) -> Result<(), Error> {
        for v in self.mean.iter().chain(&self.centre_of_pressure) {
            finite("wind", *v)?;
        }
        non_negative("wind.drag", self.drag)?;
        if let Some(d) = self.dryden {
            non_negative("wind.w20", d.w20)?;
            positive("wind.altitude", d.altitude)?;
        }
        for g in self.gusts.iter().flatten() {
            finite("gust.start", g.start)?;
            positive("gust.duration", g.duration)?;
            for v in g.peak {
                finite("gust.peak", v)?;
            }
        }
        Ok(())
    }
}

/// One Dryden axis: first order for u, second order with a zero for v and w.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Shaping {
    sigma: f64,
    t: f64,
    second_order: bool,
    z1: f64,
    z2: f64,
}

impl Shaping {
    fn step(&mut self, dt: f64, rng: &mut Rng) -> f64 {
        if !self.second_order {
            // Exact discretisation of σ√(2L/πV)/(1 + Ts): a Gauss–Markov process of variance σ².
            let a = exp(-dt / self.t);
            self.z1 = a * self.z1 + self.sigma * sqrt(1.0 - a * a) * rng.normal();
            return self.z1;
        }
        // σ√(L/πV)(1 + √3 T s)/(1 + T s)² driven by white noise of two-sided PSD π (the MIL
        // normalisation), integrated by forward Euler: T ≫ dt.
        let n = sqrt(core::f64::consts::PI / dt) * rng.normal();
        let k = self.sigma * sqrt(self.t / core::f64::consts::PI);
        let dz1 = (n - self.z1) / self.t;
        let dz2 = (self.z1 - self.z2) / self.t;
        self.z1 += dt * dz1;
        self.z2 += dt * dz2;
        k * (self.z2 + sqrt(3.0) * (self.z1 - self.z2))
    }
}

/// The wind seen by one flight.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Wind {
    cfg: WindConfig,
    axes: Option<[Shaping; 3]>,
    rng: Rng,
    turbulence: Vector3<f64>,
}

impl Wind {
    /// Wind from a validated configuration, turbulence seeded by `seed`.
    pub fn new(cfg: WindConfig, seed: u64) -> Result<Self, Error> {
        cfg.validate()?;
        let axes = cfg.dryden.map(|d| {
            // MIL-F-8785C low altitude, with h in feet: L_w = h, L_u = L_v = h/(0.177 + 0.000823 h)^1.2,
            // σ_w = 0.1 W20, σ_u = σ_v = σ_w/(0.177 + 0.000823 h)^0.4.
            let h_ft = d.altitude / 0.3048;
            let c = 0.177 + 0.000823 * h_ft;
            let (lw, luv) = (d.altitude, d.altitude / libm::pow(c, 1.2));
            let sw = 0.1 * d.w20;
            let suv = sw / libm::pow(c, 0.4);
            let v = crate::math::max(1.0, sqrt(cfg.mean.iter().map(|m| m * m).sum::<f64>()));
            [
                Shaping {
                    sigma: suv,
                    t: luv / v,
                    second_order: false,
                    z1: 0.0,
                    z2: 0.0,
                },
                Shaping {
                    sigma: suv,
                    t: luv / v,
                    second_order: true,
                    z1: 0.0,
                    z2: 0.0,
                },
                Shaping {
                    sigma: sw,
                    t: lw / v,
                    second_order: true,
                    z1: 0.0,
                    z2: 0.0,
                },
            ]
        });
        Ok(Self {
            cfg,
            axes,
            rng: Rng::new(seed, 11),
            turbulence: Vector3::zeros(),
        })
    }

    /// Advance the turbulence by dt and return the wind velocity at t (m/s, inertial).
    pub fn velocity(&mut self, t: f64, dt: f64) -> Vector3<f64> {
        if let Some(axes) = &mut self.axes {
            let [u, v, w] = axes;
            self.turbulence = Vector3::new(
                u.step(dt, &mut self.rng),
                v.step(dt, &mut self.rng),
                w.step(dt, &mut self.rng),
            );
        }
        let mut vel = Vector3::from(self.cfg.mean) + self.turbulence;
        for g in self.cfg.gusts.iter().flatten() {
            vel += g.velocity(t);
        }
        vel
    }

    /// Force (inertial, N) and moment (body, N m) of the wind `v_wind` on a vehicle moving at `v`
    /// with rotation `r` (body to inertial).
    pub fn wrench(
        &self,
        v_wind: Vector3<f64>,
        v: Vector3<f64>,
        r: &nalgebra::Matrix3<f64>,
    ) -> (Vector3<f64>, Vector3<f64>) {
        let f = (v_wind - v) * self.cfg.drag;
        let m = Vector3::from(self.cfg.centre_of_pressure).cross(&(r.transpose() * f));
        (f, m)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_cosine_gust_shape() {
        let g = Gust {
            start: 2.0,
            duration: 1.0,
            peak: [4.0, 0.0, 0.0],
        };
        assert_eq!(g.velocity(1.9), Vector3::zeros());
        assert!((g.velocity(2.5).x - 4.0).abs() < 1e-12);
        assert!((g.velocity(2.25).x - 2.0).abs() < 1e-12);
        assert_eq!(g.velocity(3.1), Vector3::zeros());
    }

    #[test]
    fn dryden_intensities_match_the_specification() {
        // h = 10 m, W20 = 10 m/s: σ_w = 1 m/s, σ_u = σ_v = 1/(0.177 + 0.000823·32.8)^0.4 = 1.887.
        let cfg = WindConfig {
            mean: [5.0, 0.0, 0.0],
            dryden: Some(Dryden {
                w20: 10.0,
                altitude: 10.0,
            }),
            ..WindConfig::default()
        };
        let mut w = Wind::new(cfg, 42).unwrap();
        let dt = 1e-3;
        let n = 2_000_000;
        let (mut s, mut s2) = (Vector3::zeros(), Vector3::zeros());
        for k in 0..n {
            let v = w.velocity(k as f64 * dt, dt) - Vector3::new(5.0, 0.0, 0.0);
            s += v;
            s2 += v.component_mul(&v);
        }
        let var = s2 / n as f64 - (s / n as f64).component_mul(&(s / n as f64));
        let c: f64 = 0.177 + 0.000823 * (10.0 / 0.3048);
        let suv = 1.0 / c.powf(0.4);
        // 2000 s of a process with correlation times of 0.3–5 s: about 10 % statistical spread.
        assert!(
            (var.x.sqrt() / suv - 1.0).abs() < 0.15,
            "σu {}",
            var.x.sqrt()
        );
        assert!(
            (var.y.sqrt() / suv - 1.0).abs() < 0.15,
            "σv {}",
            var.y.sqrt()
        );
        assert!(
            (var.z.sqrt() / 1.0 - 1.0).abs() < 0.15,
            "σw {}",
            var.z.sqrt()
        );
    }

    #[test]
    fn drag_opposes_relative_velocity_and_twists_about_the_centre_of_pressure() {
        let w = Wind::new(WindConfig::default(), 0).unwrap();
        let (f, m) = w.wrench(
            Vector3::new(2.0, 0.0, 0.0),
            Vector3::zeros(),
            &nalgebra::Matrix3::identity(),
        );
        assert!((f.x - 0.6).abs() < 1e-12);
        // r_cp × F = (0, 0, 0.05) × (0.6, 0, 0) = (0, 0.03, 0): a moment about +y.
        assert!((m.y - 0.03).abs() < 1e-12 && m.x.abs() < 1e-15);
    }
}
