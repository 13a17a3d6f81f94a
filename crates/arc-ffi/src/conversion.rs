//! Conversions between the C types and arc-core's.

use super::*;

pub(crate) fn invalid<E>(_: E) -> i32 {
    ARC_ERR_INVALID
}

impl ArcVehicle {
    pub(crate) fn from_core(v: &Vehicle) -> Self {
        let i = v.inertia();
        Self {
            mass: v.mass(),
            inertia: [
                i.m11, i.m12, i.m13, i.m21, i.m22, i.m23, i.m31, i.m32, i.m33,
            ],
            ct: v.ct(),
            cq: v.cq(),
            arm: v.arm(),
            g: v.g(),
            rotor_height: v.rotors().iter().fold(0.0, |s, r| s + r.z) / 4.0,
            rotor_radius: v.rotors().iter().fold(0.0, |s, r| s + r.radius) / 4.0,
            layout: match v.uniform().map(|u| u.layout) {
                Some(Layout::Plus) => ARC_LAYOUT_PLUS,
                Some(Layout::X) => ARC_LAYOUT_X,
                None => ARC_LAYOUT_ROTORS,
            },
            reserved: 0,
            rotors: rotors_from_core(v.rotors()),
        }
    }

    pub(crate) fn to_core(self) -> Res<Vehicle> {
        let [a, b, c, d, e, f, g, h, i] = self.inertia;
        let inertia = nalgebra::Matrix3::new(a, b, c, d, e, f, g, h, i);
        if self.reserved != 0 {
            return Err(ARC_ERR_INVALID);
        }
        let (m, ct, cq, arm, g) = (self.mass, self.ct, self.cq, self.arm, self.g);
        let (z, radius) = (self.rotor_height, self.rotor_radius);
        match self.layout {
            ARC_LAYOUT_PLUS => Vehicle::with_layout(Layout::Plus, m, inertia, ct, cq, arm, g)
                .and_then(|v| v.with_rotor_plane(z, radius)),
            ARC_LAYOUT_X => Vehicle::with_layout(Layout::X, m, inertia, ct, cq, arm, g)
                .and_then(|v| v.with_rotor_plane(z, radius)),
            ARC_LAYOUT_ROTORS => Vehicle::from_rotors(m, inertia, rotors_to_core(&self.rotors)?, g),
            _ => return Err(ARC_ERR_INVALID),
        }
        .map_err(invalid)
    }
}

pub(crate) fn rotors_from_core(r: &[Rotor; 4]) -> [ArcRotor; 4] {
    r.map(|r| ArcRotor {
        x: r.x,
        y: r.y,
        z: r.z,
        ct: r.ct,
        cq: r.cq,
        radius: r.radius,
        ccw: u32::from(r.ccw),
        reserved: 0,
    })
}

pub(crate) fn rotors_to_core(r: &[ArcRotor; 4]) -> Res<[Rotor; 4]> {
    let mut out = [Rotor::default(); 4];
    for (o, r) in out.iter_mut().zip(r) {
        if r.reserved != 0 || r.ccw > 1 {
            return Err(ARC_ERR_INVALID);
        }
        *o = Rotor {
            x: r.x,
            y: r.y,
            z: r.z,
            ccw: r.ccw == 1,
            ct: r.ct,
            cq: r.cq,
            radius: r.radius,
        };
    }
    Ok(out)
}

/// The allocation of a C config's rotors (validated).
fn allocation(r: &[ArcRotor; 4]) -> Res<Allocation> {
    Allocation::new(rotors_to_core(r)?).map_err(invalid)
}

// The parameter sets cross as their tables (arc_core::params): a C struct below mirrors the
// leading rows of its core table, in table order, as f64 fields, and is converted by copying
// those values; rows the C struct does not have (added to the core after this ABI version)
// take their core default. The compile-time checks tie the sizes and offsets; the field names
// are tied by the test `c_structs_follow_the_core_tables` against the generated header.

/// How many leading f64 fields of a C struct mirror a core table.
const fn leading(bytes: usize) -> usize {
    bytes / size_of::<f64>()
}

pub(crate) const GAINS_N: usize = leading(size_of::<ArcGains>());
pub(crate) const OUTER_N: usize = leading(size_of::<ArcOuterGains>());
pub(crate) const SAFETY_N: usize = leading(core::mem::offset_of!(ArcSafety, land_detector));
pub(crate) const ESTIMATOR_N: usize = leading(size_of::<ArcEstimatorConfig>());
pub(crate) const PX4_GAINS_N: usize = leading(size_of::<ArcPx4Gains>());
pub(crate) const PX4_HTE_N: usize = leading(size_of::<ArcPx4HteParams>());
pub(crate) const GROUND_EFFECT_N: usize = leading(size_of::<ArcGroundEffect>());
pub(crate) const DRAG_N: usize = leading(size_of::<ArcDrag>());

const _: () = assert!(
    size_of::<ArcGains>() == GAINS_N * size_of::<f64>()
        && size_of::<ArcOuterGains>() == OUTER_N * size_of::<f64>()
        && GAINS_N <= ctl::ArcGains::COMPONENTS
        && OUTER_N <= ctl::OuterPidGains::COMPONENTS
        && SAFETY_N <= SafetyConfig::COMPONENTS
        && size_of::<ArcEstimatorConfig>() == ESTIMATOR_N * size_of::<f64>()
        && ESTIMATOR_N <= EstimatorConfig::COMPONENTS
        && size_of::<ArcPx4Gains>() == PX4_GAINS_N * size_of::<f64>()
        && PX4_GAINS_N <= ctl::Px4Gains::COMPONENTS
        && size_of::<ArcPx4HteParams>() == PX4_HTE_N * size_of::<f64>()
        && PX4_HTE_N <= ctl::HteParams::COMPONENTS
        && GROUND_EFFECT_N == GroundEffectConfig::COMPONENTS
        && DRAG_N == DragConfig::COMPONENTS
);

impl ArcGroundEffect {
    pub(crate) fn from_core(c: &GroundEffectConfig) -> Self {
        // SAFETY: #[repr(C)], every field f64 (size checked above).
        unsafe { mirror::<_, _, GROUND_EFFECT_N>(c) }
    }

    pub(crate) fn to_core(self) -> GroundEffectConfig {
        // SAFETY: as in `from_core`.
        unsafe { from_mirror::<_, _, GROUND_EFFECT_N>(&self, GroundEffectConfig::default()) }
    }
}

impl ArcDrag {
    pub(crate) fn from_core(c: &DragConfig) -> Self {
        // SAFETY: #[repr(C)], every field f64 (size checked above).
        unsafe { mirror::<_, _, DRAG_N>(c) }
    }

    pub(crate) fn to_core(self) -> DragConfig {
        // SAFETY: as in `from_core`.
        unsafe { from_mirror::<_, _, DRAG_N>(&self, DragConfig::default()) }
    }
}

impl ArcEstimatorConfig {
    pub(crate) fn from_core(c: &EstimatorConfig) -> Self {
        // SAFETY: #[repr(C)], every field f64 (size checked above).
        unsafe { mirror::<_, _, ESTIMATOR_N>(c) }
    }

    pub(crate) fn to_core(self) -> EstimatorConfig {
        // SAFETY: as in `from_core`.
        unsafe { from_mirror::<_, _, ESTIMATOR_N>(&self, EstimatorConfig::default()) }
    }
}

/// The C mirror of the core set `set`: its first `N` fields are the set's first `N` values,
/// any others `T`'s defaults.
///
/// # Safety
/// `T` is `#[repr(C)]` and its first `N` fields are `f64`.
unsafe fn mirror<T: Default, S: ParamSet, const N: usize>(set: &S) -> T {
    let mut v = [0.0; N];
    set.values(&mut v);
    let mut out = T::default();
    // SAFETY: the caller promises that the first N * 8 bytes of T are N f64 fields, so they lie
    // within `out` and are aligned for [f64; N] (T's alignment is at least f64's); any bits are
    // a valid f64.
    unsafe { core::ptr::from_mut(&mut out).cast::<[f64; N]>().write(v) };
    out
}

/// `base` with its first `N` values from the C mirror `t`; the rows `t` lacks keep `base`'s.
///
/// # Safety
/// As for [`mirror`].
unsafe fn from_mirror<T, S: ParamSet, const N: usize>(t: &T, mut base: S) -> S {
    // SAFETY: as in `mirror`; the fields are initialised.
    let v = unsafe { core::ptr::from_ref(t).cast::<[f64; N]>().read() };
    base.set_values(&v);
    base
}

impl ArcGains {
    pub(crate) fn from_core(g: &ctl::ArcGains) -> Self {
        // SAFETY: #[repr(C)], every field f64 (size checked above).
        unsafe { mirror::<_, _, GAINS_N>(g) }
    }

    pub(crate) fn to_core(self) -> ctl::ArcGains {
        // SAFETY: as in `from_core`.
        unsafe { from_mirror::<_, _, GAINS_N>(&self, ctl::ArcGains::default()) }
    }
}

impl ArcOuterGains {
    pub(crate) fn from_core(o: &ctl::OuterPidGains) -> Self {
        // SAFETY: #[repr(C)], every field f64 (size checked above).
        unsafe { mirror::<_, _, OUTER_N>(o) }
    }

    pub(crate) fn to_core(self) -> ctl::OuterPidGains {
        // SAFETY: as in `from_core`.
        unsafe { from_mirror::<_, _, OUTER_N>(&self, ctl::OuterPidGains::default()) }
    }
}

impl ArcSafety {
    pub(crate) fn from_core(c: &SafetyConfig) -> Self {
        Self {
            land_detector: u32::from(c.land_detector),
            // SAFETY: #[repr(C)], the fields before `land_detector` are f64 (its offset is
            // SAFETY_N * 8).
            ..unsafe { mirror::<_, _, SAFETY_N>(c) }
        }
    }

    pub(crate) fn to_core(self) -> Res<SafetyConfig> {
        if self.reserved != 0 {
            return Err(ARC_ERR_INVALID);
        }
        let land_detector = match self.land_detector {
            0 => false,
            1 => true,
            _ => return Err(ARC_ERR_INVALID),
        };
        let base = SafetyConfig {
            land_detector,
            ..SafetyConfig::default()
        };
        // SAFETY: as in `from_core`.
        Ok(unsafe { from_mirror::<_, _, SAFETY_N>(&self, base) })
    }
}

impl ArcConfig {
    pub(crate) fn from_core(c: &ctl::ArcConfig) -> Self {
        Self {
            gains: ArcGains::from_core(&c.gains),
            outer: ArcOuterGains::from_core(&c.outer),
            bounds: ArcBounds {
                theta_min: c.theta_min,
                theta_max: c.theta_max,
                theta0: c.theta0,
            },
            g: c.g,
            safety: ArcSafety::from_core(&c.safety),
            rotors: rotors_from_core(c.allocation.rotors()),
        }
    }

    /// The core's configuration (not yet validated; `ArcController::new` does that).
    pub(crate) fn to_core(self) -> Res<ctl::ArcConfig> {
        Ok(ctl::ArcConfig {
            gains: self.gains.to_core(),
            outer: self.outer.to_core(),
            theta_min: self.bounds.theta_min,
            theta_max: self.bounds.theta_max,
            theta0: self.bounds.theta0,
            g: self.g,
            safety: self.safety.to_core()?,
            allocation: allocation(&self.rotors)?,
        })
    }
}

impl ArcPx4Gains {
    pub(crate) fn from_core(g: &ctl::Px4Gains) -> Self {
        // SAFETY: #[repr(C)], every field f64 (size checked above).
        unsafe { mirror::<_, _, PX4_GAINS_N>(g) }
    }

    pub(crate) fn to_core(self) -> ctl::Px4Gains {
        // SAFETY: as in `from_core`.
        unsafe { from_mirror::<_, _, PX4_GAINS_N>(&self, ctl::Px4Gains::default()) }
    }
}

impl ArcPx4HteParams {
    pub(crate) fn from_core(h: &ctl::HteParams) -> Self {
        // SAFETY: #[repr(C)], every field f64 (size checked above).
        unsafe { mirror::<_, _, PX4_HTE_N>(h) }
    }

    pub(crate) fn to_core(self) -> ctl::HteParams {
        // SAFETY: as in `from_core`.
        unsafe { from_mirror::<_, _, PX4_HTE_N>(&self, ctl::HteParams::default()) }
    }
}

impl ArcPx4Config {
    pub(crate) fn from_core(c: &ctl::Px4Config) -> Self {
        Self {
            gains: ArcPx4Gains::from_core(&c.gains),
            hte: ArcPx4HteParams::from_core(&c.hte),
            hover_thrust: c.hover_thrust,
            theta_nominal: c.theta_nominal,
            g: c.g,
            safety: ArcSafety::from_core(&c.safety),
            rotors: rotors_from_core(c.allocation.rotors()),
        }
    }

    /// The core's configuration (not yet validated; `Px4Controller::new` does that).
    pub(crate) fn to_core(self) -> Res<ctl::Px4Config> {
        Ok(ctl::Px4Config {
            gains: self.gains.to_core(),
            hte: self.hte.to_core(),
            hover_thrust: self.hover_thrust,
            theta_nominal: self.theta_nominal,
            g: self.g,
            safety: self.safety.to_core()?,
            allocation: allocation(&self.rotors)?,
        })
    }
}

impl ArcPx4Status {
    pub(crate) fn from_core(s: &ctl::Px4Status) -> Self {
        let h = &s.hte;
        Self {
            errors: s.errors,
            desired_tilt: s.desired_tilt,
            vel_sp: s.vel_sp,
            acc_sp: s.acc_sp,
            thrust: s.thrust,
            rate_sp: s.rate_sp,
            torque: s.torque,
            hover_thrust: s.hover_thrust,
            hte_hover_thrust: h.hover_thrust,
            hte_variance: h.variance,
            hte_innovation: h.innovation,
            hte_innovation_var: h.innovation_var,
            hte_test_ratio: h.test_ratio,
            hte_accel_var: h.accel_var,
            u: s.u,
            u_applied: s.u_applied,
            w: s.w,
            flags: s.flags,
            hte_valid: u32::from(h.valid),
            hte_state: h.state as u32,
            reserved: 0,
        }
    }
}

impl ArcMeasurement {
    /// The core's measurement with the PX4 baseline's acceleration: `accel` null (none: NaN,
    /// which freezes the hover-thrust estimator) or three doubles [ax, ay, az] (m/s², world
    /// frame, z up).
    ///
    /// # Safety
    /// `accel` is null or points at three readable doubles.
    pub(crate) unsafe fn to_core_with(self, accel: *const f64) -> Res<Measurement> {
        let m = self.to_core();
        if accel.is_null() {
            return Ok(m);
        }
        // SAFETY: non-null; checked aligned here, readable by the caller's contract.
        let a = unsafe { read_in(accel.cast::<[f64; 3]>()) }?;
        Ok(m.with_acceleration(a))
    }

    pub(crate) fn to_core(self) -> Measurement {
        Measurement {
            position: self.position,
            velocity: self.velocity,
            euler: self.euler,
            body_rates: self.body_rates,
            // The C struct has no acceleration yet (ARC and the PID never read it).
            acceleration: [f64::NAN; 3],
        }
    }
}

impl ArcReference {
    pub(crate) fn from_core(r: &ReferenceSample) -> Self {
        Self {
            x: r.x,
            y: r.y,
            z: r.z,
            psi: r.psi,
        }
    }

    pub(crate) fn to_core(self) -> ReferenceSample {
        ReferenceSample {
            x: self.x,
            y: self.y,
            z: self.z,
            psi: self.psi,
        }
    }
}

impl ArcStatus {
    pub(crate) fn from_core(s: &ctl::ArcStatus) -> Self {
        let e = &s.errors;
        let [t1, t2, t3, t4] = s.terms;
        Self {
            theta_hat: s.theta_hat,
            errors: [e.e1, e.e2, e.e5, e.e6, e.e9, e.e10, e.e11, e.e12],
            position_error: e.position,
            desired_tilt: s.desired_tilt,
            desired_tilt_rate: s.desired_tilt_rate,
            alpha: s.alpha,
            alpha_dot: s.alpha_dot,
            model: [t1.model, t2.model, t3.model, t4.model],
            stabilizing: [
                t1.stabilizing,
                t2.stabilizing,
                t3.stabilizing,
                t4.stabilizing,
            ],
            robust: [t1.robust, t2.robust, t3.robust, t4.robust],
            u: s.u,
            u_applied: s.u_applied,
            w: s.w,
            flags: s.flags,
            reserved: 0,
        }
    }
}

impl ArcProfile {
    pub(crate) fn to_core(self) -> Res<Profile> {
        if self.reserved != 0 {
            return Err(ARC_ERR_INVALID);
        }
        let mut p = Profile::constant(self.initial).map_err(invalid)?;
        let n = usize::try_from(self.count).map_err(invalid)?;
        let items = self.items.get(..n).ok_or(ARC_ERR_INVALID)?;
        for sp in items {
            if sp.reserved != 0 {
                return Err(ARC_ERR_INVALID);
            }
            let sp = match sp.kind {
                ARC_SETPOINT_STEP => Setpoint::Step {
                    at: sp.at,
                    to: sp.to,
                },
                ARC_SETPOINT_RAMP => Setpoint::Ramp {
                    at: sp.at,
                    to: sp.to,
                    rate: sp.rate,
                },
                _ => return Err(ARC_ERR_INVALID),
            };
            p.push(sp).map_err(invalid)?;
        }
        Ok(p)
    }
}
