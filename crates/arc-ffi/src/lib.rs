//! The C ABI of arc-core, for flight firmware written in C or C++.
//!
//! Everything lives in memory the caller provides: ask for the size and alignment
//! (`arc_controller_size`, `arc_controller_align`), hand over a block, and every later call
//! takes the handle that `arc_controller_init` gave back. There is no global or static state
//! anywhere in this crate or in arc-core, so independent instances may run on different
//! threads at the same time. One instance is not synchronised: calls on the same handle must
//! not overlap (one control task owns it).
//!
//! Every function returns a result code (`ARC_OK`, a negative `ARC_ERR_*`, or
//! `ARC_INPUT_REJECTED` from a step that held its command), except the size, alignment and
//! version queries. A null or misaligned pointer, memory that is too small, a handle that was
//! never initialised, or a bad value gives an error code and changes nothing; no function
//! panics or unwinds (scripts/test-arm.sh proves it for the linked ARM step with `nm`, and
//! crates/arc-nopanic with the no-panic crate on the host).
//!
//! Besides the controller, the plant (`arc_plant_*`) and the reference generator
//! (`arc_reference_*`) are exported for software-in-the-loop tests of the firmware: the C test
//! program crates/arc-ffi/c/flight_test.c flies the paper's scenario with them.
//!
//! Units are those of arc-core: m, m/s, rad, rad/s, s; rotor commands are normalised, w ∈ [0, 1].
//! The header crates/arc-ffi/include/arc_ffi.h is generated from this file by cbindgen.
#![no_std]

#[cfg(any(feature = "std", test))]
extern crate std;

#[cfg(all(feature = "panic-handler", not(feature = "std"), not(test)))]
#[panic_handler]
fn on_panic(_: &core::panic::PanicInfo<'_>) -> ! {
    // Unreachable from the exported functions; bare metal has nowhere to report to.
    loop {
        core::hint::spin_loop();
    }
}

use core::ffi::c_void;
use core::mem::{align_of, size_of};

use arc_core::control as ctl;
use arc_core::control::flags;
use arc_core::control::supervisor::SafetyConfig;
use arc_core::params::ParamSet;
use arc_core::reference::{setpoint, Profile, ReferenceGenerator, ReferenceSample, Setpoint};
use arc_core::{Measurement, Payload, Plant, Vehicle};

/// Version of this ABI: bumped whenever a function or a struct layout changes.
pub const ARC_FFI_ABI_VERSION: u32 = 1;

/// Success. From `arc_controller_step`: a command was computed and written; the status flags
/// say whether a degraded mode produced it (`ARC_FLAG_MEASUREMENT_HELD`,
/// `ARC_FLAG_FAILSAFE_DESCENT`).
pub const ARC_OK: i32 = 0;
/// From `arc_controller_step`: the controller rejected this period's input
/// (`ARC_FLAG_INPUT_REJECTED`, e.g. a non-finite reference or dt, dt ≤ 0): nothing was updated
/// and the previous command was written to the output again; hold it.
pub const ARC_INPUT_REJECTED: i32 = 1;
/// A pointer argument was null. Nothing was done.
pub const ARC_ERR_NULL: i32 = -1;
/// A pointer argument was not aligned for its type. Nothing was done.
pub const ARC_ERR_MISALIGNED: i32 = -2;
/// The memory block given to an `*_init` function is smaller than `*_size()`. Nothing was done.
pub const ARC_ERR_TOO_SMALL: i32 = -3;
/// The handle does not point at an initialised instance of that kind. Nothing was done.
pub const ARC_ERR_NOT_INITIALIZED: i32 = -4;
/// A value was refused (non-finite, out of range, bounds out of order, ...). Nothing was done.
pub const ARC_ERR_INVALID: i32 = -5;

/// The measurement, reference or dt was not usable: the previous command was held.
pub const ARC_FLAG_INPUT_REJECTED: u32 = 1;
/// At least one rotor command was at 0 or 1.
pub const ARC_FLAG_ROTOR_SATURATED: u32 = 2;
/// Roll and pitch demands were scaled down to fit the rotors' differential range.
pub const ARC_FLAG_ATTITUDE_LIMITED: u32 = 4;
/// Collective thrust was moved to make room for roll and pitch.
pub const ARC_FLAG_THRUST_LIMITED: u32 = 8;
/// The yaw demand was scaled down to fit.
pub const ARC_FLAG_YAW_LIMITED: u32 = 16;
/// A desired tilt from the outer loop was beyond the knee of its saturation.
pub const ARC_FLAG_TILT_LIMITED: u32 = 32;
/// Some θ̂_i sits on a bound of its box.
pub const ARC_FLAG_THETA_AT_BOUND: u32 = 64;
/// An adaptation update was not finite and was discarded.
pub const ARC_FLAG_ADAPTATION_REJECTED: u32 = 128;
/// Position and velocity were missing; the last valid ones were used, adaptation frozen.
pub const ARC_FLAG_MEASUREMENT_HELD: u32 = 256;
/// Measurements missing for longer than the hold timeout: failsafe descent.
pub const ARC_FLAG_FAILSAFE_DESCENT: u32 = 512;
/// The land detector says landed: adaptation and integrators frozen.
pub const ARC_FLAG_LANDED: u32 = 1024;

const _: () = assert!(
    ARC_FLAG_INPUT_REJECTED == flags::INPUT_REJECTED
        && ARC_FLAG_ROTOR_SATURATED == flags::ROTOR_SATURATED
        && ARC_FLAG_ATTITUDE_LIMITED == flags::ATTITUDE_LIMITED
        && ARC_FLAG_THRUST_LIMITED == flags::THRUST_LIMITED
        && ARC_FLAG_YAW_LIMITED == flags::YAW_LIMITED
        && ARC_FLAG_TILT_LIMITED == flags::TILT_LIMITED
        && ARC_FLAG_THETA_AT_BOUND == flags::THETA_AT_BOUND
        && ARC_FLAG_ADAPTATION_REJECTED == flags::ADAPTATION_REJECTED
        && ARC_FLAG_MEASUREMENT_HELD == flags::MEASUREMENT_HELD
        && ARC_FLAG_FAILSAFE_DESCENT == flags::FAILSAFE_DESCENT
        && ARC_FLAG_LANDED == flags::LANDED
);

/// Setpoint changes one reference channel can hold.
pub const ARC_MAX_SETPOINTS: usize = 16;
const _: () = assert!(ARC_MAX_SETPOINTS == setpoint::MAX_SETPOINTS);

/// `ArcSetpoint::kind`: jump to `to` at `at`.
pub const ARC_SETPOINT_STEP: u32 = 0;
/// `ArcSetpoint::kind`: from `at`, move towards `to` at `rate` units/s, then hold.
pub const ARC_SETPOINT_RAMP: u32 = 1;

/// Physical parameters of a quadrotor (plus configuration, arc-core's `Vehicle`).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ArcVehicle {
    /// Mass (kg).
    pub mass: f64,
    /// Inertia about the centre of mass in the body frame, row-major (kg m²), symmetric
    /// positive definite.
    pub inertia: [f64; 9],
    /// Thrust of one rotor at full command (N).
    pub ct: f64,
    /// Reaction torque of one rotor at full command (N m).
    pub cq: f64,
    /// Distance from the centre of mass to each rotor (m).
    pub arm: f64,
    /// Gravitational acceleration (m/s²).
    pub g: f64,
}

/// The inner-loop gains (Table I of the paper): k and ε finite and > 0, Γ finite and ≥ 0.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ArcGains {
    /// Altitude: α2 = ż_d − k1 e1.
    pub k1: f64,
    /// Altitude: gain on e2.
    pub k2: f64,
    /// Altitude robust term ε1.
    pub eps1: f64,
    /// Altitude adaptation rate Γ1 (0 turns adaptation off).
    pub gamma1: f64,
    /// Roll: α6 = ẋ5d − k5 e5.
    pub k5: f64,
    /// Roll: gain on e6.
    pub k6: f64,
    /// Roll robust term ε2.
    pub eps2: f64,
    /// Roll adaptation rate Γ2.
    pub gamma2: f64,
    /// Pitch: α10 = ẋ9d − k9 e9.
    pub k9: f64,
    /// Pitch: gain on e10.
    pub k10: f64,
    /// Pitch robust term ε3.
    pub eps3: f64,
    /// Pitch adaptation rate Γ3.
    pub gamma3: f64,
    /// Yaw: α12 = ψ̇_d − k11 e11.
    pub k11: f64,
    /// Yaw: gain on e12.
    pub k12: f64,
    /// Yaw robust term ε4.
    pub eps4: f64,
    /// Yaw adaptation rate Γ4.
    pub gamma4: f64,
}

/// The outer position loop (PID on x and y giving desired pitch and roll).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ArcOuterGains {
    /// Proportional gain (rad/m), > 0.
    pub kp: f64,
    /// Integral gain (rad/(m s)), ≥ 0.
    pub ki: f64,
    /// Derivative gain (rad s/m), > 0.
    pub kd: f64,
    /// Largest desired roll or pitch (rad), in (0, π/2).
    pub tilt_max: f64,
    /// Largest |ki σ| the integral may contribute (rad), ≥ 0.
    pub integral_limit: f64,
}

/// The parameter box of θ = [cT/m, cT d/Ixx, cT d/Iyy, cQ/Izz] and the initial estimates:
/// 0 < theta_min < theta_max, theta_min ≤ theta0 ≤ theta_max.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ArcBounds {
    /// Lower bounds θ_min.
    pub theta_min: [f64; 4],
    /// Upper bounds θ_max.
    pub theta_max: [f64; 4],
    /// Initial estimates θ̂(0).
    pub theta0: [f64; 4],
}

/// The failsafe supervisor in front of the laws and its land detector (arc-core's
/// `SafetyConfig`; crates/arc-core/src/control/supervisor.rs documents the behaviour).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ArcSafety {
    /// How long a held measurement (or command) stands in for a missing one (s), > 0.
    pub hold_timeout: f64,
    /// Downward acceleration of the failsafe descent: thrust below hover (m/s²), ≥ 0.
    pub descent_accel: f64,
    /// Vertical speed below which the vehicle may be landed (m/s), > 0.
    pub land_speed: f64,
    /// Height above the ground below which the vehicle (and the reference) count as down (m), > 0.
    pub land_height: f64,
    /// How long the landed conditions must hold (s), ≥ 0.
    pub land_time: f64,
    /// Height of the ground in the measurement's frame (m).
    pub ground_z: f64,
    /// 1 if the land detector runs, 0 if not.
    pub land_detector: u32,
    /// Always 0.
    pub reserved: u32,
}

/// Everything a controller is built from.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ArcConfig {
    /// Inner-loop gains.
    pub gains: ArcGains,
    /// Outer position loop.
    pub outer: ArcOuterGains,
    /// Parameter box and initial estimates.
    pub bounds: ArcBounds,
    /// Gravity used by the laws (m/s²), > 0.
    pub g: f64,
    /// The failsafe supervisor and the land detector.
    pub safety: ArcSafety,
}

/// What the controller reads each period: position and velocity in the inertial frame (z up),
/// Z-X-Y Euler angles, body rates.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ArcMeasurement {
    /// [x, y, z] (m).
    pub position: [f64; 3],
    /// [vx, vy, vz] (m/s).
    pub velocity: [f64; 3],
    /// [φ, θ, ψ] roll, pitch, yaw (rad).
    pub euler: [f64; 3],
    /// [p, q, r] (rad/s).
    pub body_rates: [f64; 3],
}

/// The reference at one control instant: each channel's value and its first three time
/// derivatives, e.g. z = [z_d, ż_d, z̈_d, z⃛_d].
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ArcReference {
    /// x_d and derivatives (m, m/s, m/s², m/s³).
    pub x: [f64; 4],
    /// y_d and derivatives.
    pub y: [f64; 4],
    /// z_d and derivatives.
    pub z: [f64; 4],
    /// ψ_d and derivatives (rad, rad/s, ...).
    pub psi: [f64; 4],
}

/// Four normalised rotor commands w ∈ [0, 1] (thrust = cT w²).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ArcCommands {
    /// Rotors 1..4.
    pub w: [f64; 4],
}

/// A snapshot of the controller's last period.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ArcStatus {
    /// θ̂ after the period's update.
    pub theta_hat: [f64; 4],
    /// Backstepping errors [e1, e2, e5, e6, e9, e10, e11, e12] (z − z_d, ż − α2, φ − φ_d, ...).
    pub errors: [f64; 8],
    /// Heading-frame position errors [e_xh, e_yh] of the outer loop (m).
    pub position_error: [f64; 2],
    /// Desired roll and pitch from the outer loop (rad).
    pub desired_tilt: [f64; 2],
    /// Their rates (rad/s).
    pub desired_tilt_rate: [f64; 2],
    /// Virtual controls [α2, α6, α10, α12].
    pub alpha: [f64; 4],
    /// Their derivatives.
    pub alpha_dot: [f64; 4],
    /// Model compensation u_a of each channel (w² units).
    pub model: [f64; 4],
    /// Stabilising feedback of each channel.
    pub stabilizing: [f64; 4],
    /// Robust feedback of each channel.
    pub robust: [f64; 4],
    /// Virtual inputs asked for, u (w² units).
    pub u: [f64; 4],
    /// Virtual inputs realised after saturation.
    pub u_applied: [f64; 4],
    /// Rotor commands sent.
    pub w: [f64; 4],
    /// `ARC_FLAG_*` bits.
    pub flags: u32,
    /// Always 0.
    pub reserved: u32,
}

/// A plant state [x, y, z, vx, vy, vz, φ, θ, ψ, p, q, r].
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ArcState {
    /// The twelve components.
    pub s: [f64; 12],
}

/// One change of a reference channel's setpoint.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ArcSetpoint {
    /// `ARC_SETPOINT_STEP` or `ARC_SETPOINT_RAMP`.
    pub kind: u32,
    /// Always 0.
    pub reserved: u32,
    /// Time of the change (s); times must not decrease along a profile.
    pub at: f64,
    /// New (step) or target (ramp) value.
    pub to: f64,
    /// Ramp slope (units/s, > 0); ignored for a step.
    pub rate: f64,
}

/// A setpoint profile: an initial value and up to `ARC_MAX_SETPOINTS` changes.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ArcProfile {
    /// Value before any change.
    pub initial: f64,
    /// How many entries of `items` are used.
    pub count: u32,
    /// Always 0.
    pub reserved: u32,
    /// The changes, in time order.
    pub items: [ArcSetpoint; ARC_MAX_SETPOINTS],
}

/// The four profiles of a reference generator.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ArcProfiles {
    /// x (m).
    pub x: ArcProfile,
    /// y (m).
    pub y: ArcProfile,
    /// z (m).
    pub z: ArcProfile,
    /// ψ (rad).
    pub psi: ArcProfile,
}

/// An ARC controller in caller memory (opaque; its handle is the address of that memory).
pub struct ArcController {
    _opaque: [u8; 0],
}

/// A simulated plant in caller memory (opaque), for software-in-the-loop tests.
pub struct ArcPlant {
    _opaque: [u8; 0],
}

/// A reference generator (setpoints through the 8th-order prefilter) in caller memory (opaque).
pub struct ArcReferenceGenerator {
    _opaque: [u8; 0],
}

// ----------------------------------------------------------------------------------------------
// Instances in caller memory.

/// What an `*_init` function writes into the caller's block: a tag, then the value.
#[repr(C)]
struct Slot<T> {
    magic: u64,
    value: T,
}

const MAGIC_CONTROLLER: u64 = u64::from_le_bytes(*b"arc-ctl1");
const MAGIC_PLANT: u64 = u64::from_le_bytes(*b"arc-plt1");
const MAGIC_REFERENCE: u64 = u64::from_le_bytes(*b"arc-ref1");

/// Bytes of static storage that always hold an `ArcController` of this ABI version (at least
/// `arc_controller_size()`), for firmware that sizes its memory at compile time.
pub const ARC_CONTROLLER_STORAGE: usize = 2048;
/// Bytes of static storage that always hold an `ArcPlant`.
pub const ARC_PLANT_STORAGE: usize = 1024;
/// Bytes of static storage that always hold an `ArcReferenceGenerator`.
pub const ARC_REFERENCE_STORAGE: usize = 8192;
/// An alignment that suits every instance (a multiple of each `*_align()`).
pub const ARC_STORAGE_ALIGN: usize = 16;

// Checked on every target this crate is built for (host, Cortex-A9, bare metal).
const _: () = assert!(
    size_of::<Slot<ctl::ArcController>>() <= ARC_CONTROLLER_STORAGE
        && size_of::<Slot<Plant>>() <= ARC_PLANT_STORAGE
        && size_of::<Slot<ReferenceGenerator>>() <= ARC_REFERENCE_STORAGE
        && ARC_STORAGE_ALIGN % align_of::<Slot<ctl::ArcController>>() == 0
        && ARC_STORAGE_ALIGN % align_of::<Slot<Plant>>() == 0
        && ARC_STORAGE_ALIGN % align_of::<Slot<ReferenceGenerator>>() == 0
);

type Res<T> = Result<T, i32>;

fn code(r: Res<i32>) -> i32 {
    r.unwrap_or_else(|e| e)
}

/// Non-null and aligned for `T`.
fn check<T>(p: *const T) -> Res<()> {
    if p.is_null() {
        Err(ARC_ERR_NULL)
    } else if !p.is_aligned() {
        Err(ARC_ERR_MISALIGNED)
    } else {
        Ok(())
    }
}

/// Copy an input struct in.
///
/// # Safety
/// `p` is null or points at a readable `T`.
unsafe fn read_in<T: Copy>(p: *const T) -> Res<T> {
    check(p)?;
    // SAFETY: non-null and aligned; the caller promises it is readable.
    Ok(unsafe { p.read() })
}

/// # Safety
/// `mem` is null or points at `size` writable bytes.
unsafe fn init_slot<T, H>(
    mem: *mut c_void,
    size: usize,
    magic: u64,
    value: Res<T>,
    out: *mut *mut H,
) -> Res<i32> {
    let p = mem.cast::<Slot<T>>();
    check(p.cast_const())?;
    check(out.cast_const())?;
    if size < size_of::<Slot<T>>() {
        return Err(ARC_ERR_TOO_SMALL);
    }
    match value {
        Ok(value) => {
            // SAFETY: non-null, aligned and large enough; the caller promises it is writable.
            unsafe {
                p.write(Slot { magic, value });
                out.write(p.cast::<H>());
            }
            Ok(ARC_OK)
        }
        Err(e) => {
            // A block that held an instance no longer does.
            // SAFETY: as above; only the tag is written.
            unsafe { core::ptr::addr_of_mut!((*p).magic).write(0) };
            Err(e)
        }
    }
}

/// The instance behind a handle.
///
/// # Safety
/// `h` is null or points at memory at least as large as `Slot<T>` that the caller owns; if it
/// carries the tag it was written by `init_slot` and is not used concurrently.
unsafe fn slot<'a, T, H>(h: *mut H, magic: u64) -> Res<&'a mut T> {
    let p = h.cast::<Slot<T>>();
    check(p.cast_const())?;
    // SAFETY: non-null and aligned; the tag is a plain integer.
    let tag = unsafe { core::ptr::addr_of!((*p).magic).read() };
    if tag != magic {
        return Err(ARC_ERR_NOT_INITIALIZED);
    }
    // SAFETY: the tag says `init_slot` wrote a `T` here.
    Ok(unsafe { &mut (*p).value })
}

// ----------------------------------------------------------------------------------------------
// Conversions.

fn invalid<E>(_: E) -> i32 {
    ARC_ERR_INVALID
}

impl ArcVehicle {
    fn from_core(v: &Vehicle) -> Self {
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
        }
    }

    fn to_core(self) -> Res<Vehicle> {
        let [a, b, c, d, e, f, g, h, i] = self.inertia;
        let inertia = nalgebra::Matrix3::new(a, b, c, d, e, f, g, h, i);
        Vehicle::new(self.mass, inertia, self.ct, self.cq, self.arm, self.g).map_err(invalid)
    }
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

const GAINS_N: usize = leading(size_of::<ArcGains>());
const OUTER_N: usize = leading(size_of::<ArcOuterGains>());
const SAFETY_N: usize = leading(core::mem::offset_of!(ArcSafety, land_detector));

const _: () = assert!(
    size_of::<ArcGains>() == GAINS_N * size_of::<f64>()
        && size_of::<ArcOuterGains>() == OUTER_N * size_of::<f64>()
        && GAINS_N <= ctl::ArcGains::COMPONENTS
        && OUTER_N <= ctl::OuterPidGains::COMPONENTS
        && SAFETY_N <= SafetyConfig::COMPONENTS
);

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
    fn from_core(g: &ctl::ArcGains) -> Self {
        // SAFETY: #[repr(C)], every field f64 (size checked above).
        unsafe { mirror::<_, _, GAINS_N>(g) }
    }

    fn to_core(self) -> ctl::ArcGains {
        // SAFETY: as in `from_core`.
        unsafe { from_mirror::<_, _, GAINS_N>(&self, ctl::ArcGains::default()) }
    }
}

impl ArcOuterGains {
    fn from_core(o: &ctl::OuterPidGains) -> Self {
        // SAFETY: #[repr(C)], every field f64 (size checked above).
        unsafe { mirror::<_, _, OUTER_N>(o) }
    }

    fn to_core(self) -> ctl::OuterPidGains {
        // SAFETY: as in `from_core`.
        unsafe { from_mirror::<_, _, OUTER_N>(&self, ctl::OuterPidGains::default()) }
    }
}

impl ArcSafety {
    fn from_core(c: &SafetyConfig) -> Self {
        Self {
            land_detector: u32::from(c.land_detector),
            // SAFETY: #[repr(C)], the fields before `land_detector` are f64 (its offset is
            // SAFETY_N * 8).
            ..unsafe { mirror::<_, _, SAFETY_N>(c) }
        }
    }

    fn to_core(self) -> Res<SafetyConfig> {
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
    fn from_core(c: &ctl::ArcConfig) -> Self {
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
        }
    }

    /// The core's configuration (not yet validated; `ArcController::new` does that).
    fn to_core(self) -> Res<ctl::ArcConfig> {
        Ok(ctl::ArcConfig {
            gains: self.gains.to_core(),
            outer: self.outer.to_core(),
            theta_min: self.bounds.theta_min,
            theta_max: self.bounds.theta_max,
            theta0: self.bounds.theta0,
            g: self.g,
            safety: self.safety.to_core()?,
        })
    }
}

impl ArcMeasurement {
    fn to_core(self) -> Measurement {
        Measurement {
            position: self.position,
            velocity: self.velocity,
            euler: self.euler,
            body_rates: self.body_rates,
        }
    }
}

impl ArcReference {
    fn from_core(r: &ReferenceSample) -> Self {
        Self {
            x: r.x,
            y: r.y,
            z: r.z,
            psi: r.psi,
        }
    }

    fn to_core(self) -> ReferenceSample {
        ReferenceSample {
            x: self.x,
            y: self.y,
            z: self.z,
            psi: self.psi,
        }
    }
}

impl ArcStatus {
    fn from_core(s: &ctl::ArcStatus) -> Self {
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
    fn to_core(self) -> Res<Profile> {
        let mut p = Profile::constant(self.initial).map_err(invalid)?;
        let n = usize::try_from(self.count).map_err(invalid)?;
        let items = self.items.get(..n).ok_or(ARC_ERR_INVALID)?;
        for sp in items {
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

// ----------------------------------------------------------------------------------------------
// The controller, as Rust-ABI functions (the no-panic proof in crates/arc-nopanic calls these:
// a call through `extern "C"` cannot unwind by construction, so a proof on it would be empty).

/// The controller functions behind the `extern "C"` ones, with the same contracts.
pub mod controller {
    use super::*;

    /// See [`arc_controller_init`](super::arc_controller_init).
    ///
    /// # Safety
    /// As for `arc_controller_init`.
    pub unsafe fn init(
        mem: *mut c_void,
        mem_size: usize,
        config: *const ArcConfig,
        out: *mut *mut ArcController,
    ) -> i32 {
        // SAFETY: the caller's contract.
        code((|| unsafe {
            let c = read_in(config)?
                .to_core()
                .and_then(|cfg| ctl::ArcController::new(cfg).map_err(invalid));
            init_slot(mem, mem_size, MAGIC_CONTROLLER, c, out)
        })())
    }

    /// # Safety
    /// `c` is null or a handle from `arc_controller_init` not used concurrently.
    unsafe fn get<'a>(c: *mut ArcController) -> Res<&'a mut ctl::ArcController> {
        // SAFETY: the caller's contract.
        unsafe { slot(c, MAGIC_CONTROLLER) }
    }

    /// See [`arc_controller_reset`](super::arc_controller_reset).
    ///
    /// # Safety
    /// As for `arc_controller_reset`.
    pub unsafe fn reset(c: *mut ArcController) -> i32 {
        // SAFETY: the caller's contract.
        code(unsafe { get(c) }.map(|c| {
            c.reset();
            ARC_OK
        }))
    }

    /// See [`arc_controller_set_gains`](super::arc_controller_set_gains).
    ///
    /// # Safety
    /// As for `arc_controller_set_gains`.
    pub unsafe fn set_gains(c: *mut ArcController, gains: *const ArcGains) -> i32 {
        // SAFETY: the caller's contract.
        code((|| unsafe {
            let c = get(c)?;
            let g = read_in(gains)?.to_core();
            c.set_gains(g).map_err(invalid)?;
            Ok(ARC_OK)
        })())
    }

    /// See [`arc_controller_set_outer_gains`](super::arc_controller_set_outer_gains).
    ///
    /// # Safety
    /// As for `arc_controller_set_outer_gains`.
    pub unsafe fn set_outer_gains(c: *mut ArcController, outer: *const ArcOuterGains) -> i32 {
        // SAFETY: the caller's contract.
        code((|| unsafe {
            let c = get(c)?;
            let o = read_in(outer)?.to_core();
            c.set_outer_gains(o).map_err(invalid)?;
            Ok(ARC_OK)
        })())
    }

    /// See [`arc_controller_set_bounds`](super::arc_controller_set_bounds).
    ///
    /// # Safety
    /// As for `arc_controller_set_bounds`.
    pub unsafe fn set_bounds(c: *mut ArcController, bounds: *const ArcBounds) -> i32 {
        // SAFETY: the caller's contract.
        code((|| unsafe {
            let c = get(c)?;
            let b = read_in(bounds)?;
            c.set_bounds(b.theta_min, b.theta_max, b.theta0)
                .map_err(invalid)?;
            Ok(ARC_OK)
        })())
    }

    /// See [`arc_controller_config`](super::arc_controller_config).
    ///
    /// # Safety
    /// As for `arc_controller_config`.
    pub unsafe fn config(c: *mut ArcController, out: *mut ArcConfig) -> i32 {
        // SAFETY: the caller's contract.
        code((|| unsafe {
            let c = get(c)?;
            check(out.cast_const())?;
            out.write(ArcConfig::from_core(c.config()));
            Ok(ARC_OK)
        })())
    }

    /// See [`arc_controller_step`](super::arc_controller_step).
    ///
    /// # Safety
    /// As for `arc_controller_step`.
    pub unsafe fn step(
        c: *mut ArcController,
        measurement: *const ArcMeasurement,
        reference: *const ArcReference,
        dt: f64,
        out: *mut ArcCommands,
    ) -> i32 {
        // SAFETY: the caller's contract.
        code((|| unsafe {
            let c = get(c)?;
            let m = read_in(measurement)?.to_core();
            let r = read_in(reference)?.to_core();
            check(out.cast_const())?;
            let w = c.step(&m, &r, dt);
            out.write(ArcCommands { w });
            Ok(if c.status().has(flags::INPUT_REJECTED) {
                ARC_INPUT_REJECTED
            } else {
                ARC_OK
            })
        })())
    }

    /// See [`arc_controller_status`](super::arc_controller_status).
    ///
    /// # Safety
    /// As for `arc_controller_status`.
    pub unsafe fn status(c: *mut ArcController, out: *mut ArcStatus) -> i32 {
        // SAFETY: the caller's contract.
        code((|| unsafe {
            let c = get(c)?;
            check(out.cast_const())?;
            out.write(ArcStatus::from_core(c.status()));
            Ok(ARC_OK)
        })())
    }
}

// ----------------------------------------------------------------------------------------------
// Exported: queries.

/// The ABI version this library implements (`ARC_FFI_ABI_VERSION`); compare it with the header's.
#[no_mangle]
pub extern "C" fn arc_ffi_abi_version() -> u32 {
    ARC_FFI_ABI_VERSION
}

/// Bytes of memory an `ArcController` needs.
#[no_mangle]
pub extern "C" fn arc_controller_size() -> usize {
    size_of::<Slot<ctl::ArcController>>()
}

/// Alignment (bytes) the memory of an `ArcController` needs.
#[no_mangle]
pub extern "C" fn arc_controller_align() -> usize {
    align_of::<Slot<ctl::ArcController>>()
}

/// Bytes of memory an `ArcPlant` needs.
#[no_mangle]
pub extern "C" fn arc_plant_size() -> usize {
    size_of::<Slot<Plant>>()
}

/// Alignment (bytes) the memory of an `ArcPlant` needs.
#[no_mangle]
pub extern "C" fn arc_plant_align() -> usize {
    align_of::<Slot<Plant>>()
}

/// Bytes of memory an `ArcReferenceGenerator` needs.
#[no_mangle]
pub extern "C" fn arc_reference_size() -> usize {
    size_of::<Slot<ReferenceGenerator>>()
}

/// Alignment (bytes) the memory of an `ArcReferenceGenerator` needs.
#[no_mangle]
pub extern "C" fn arc_reference_align() -> usize {
    align_of::<Slot<ReferenceGenerator>>()
}

/// The QBall2 of the paper (m = 1.73 kg, Ixx = Iyy = 0.3, Izz = 0.4 kg m², cT = 12 N,
/// cQ = 0.4 N m, d = 0.2 m, g = 9.81 m/s²) into `*out`.
///
/// # Safety
/// `out` is null or points at a writable `ArcVehicle`.
#[no_mangle]
pub unsafe extern "C" fn arc_vehicle_qball2(out: *mut ArcVehicle) -> i32 {
    code((|| {
        check(out.cast_const())?;
        // SAFETY: checked non-null and aligned; writable by the caller's contract.
        unsafe { out.write(ArcVehicle::from_core(&Vehicle::qball2())) };
        Ok(ARC_OK)
    })())
}

/// The default configuration for the nominal `vehicle`: Table I gains, the outer PID of the
/// triple-pole rule, the ±20 % parameter box and nominal initial estimates. `ARC_ERR_INVALID`
/// if the vehicle is (non-finite or non-positive values, inertia not symmetric positive
/// definite).
///
/// # Safety
/// `vehicle` is null or readable, `out` null or writable.
#[no_mangle]
pub unsafe extern "C" fn arc_config_default(
    vehicle: *const ArcVehicle,
    out: *mut ArcConfig,
) -> i32 {
    // SAFETY: the caller's contract.
    code((|| unsafe {
        let v = read_in(vehicle)?.to_core()?;
        check(out.cast_const())?;
        out.write(ArcConfig::from_core(&ctl::ArcConfig::for_vehicle(&v)));
        Ok(ARC_OK)
    })())
}

// ----------------------------------------------------------------------------------------------
// Exported: the controller.

/// Build a controller from `config` (validated) in the caller's block `mem` of `mem_size` bytes,
/// aligned to `arc_controller_align()`, and write its handle (the address `mem`) to `*out`.
/// θ̂ starts at `config.bounds.theta0`, the integrals at zero, the held command at zero.
///
/// `ARC_ERR_TOO_SMALL` if `mem_size < arc_controller_size()`, `ARC_ERR_INVALID` if the
/// configuration is refused (then a block that held a controller no longer does).
/// The block must stay valid and must not move while the handle is in use; nothing needs to be
/// freed (no heap).
///
/// # Safety
/// `mem` is null or points at `mem_size` writable bytes owned by the caller; `config` is null
/// or readable; `out` is null or writable.
#[no_mangle]
pub unsafe extern "C" fn arc_controller_init(
    mem: *mut c_void,
    mem_size: usize,
    config: *const ArcConfig,
    out: *mut *mut ArcController,
) -> i32 {
    // SAFETY: same contract.
    unsafe { controller::init(mem, mem_size, config, out) }
}

/// θ̂ back to θ̂(0), integrals to zero, the held command to zero. The configuration is kept.
///
/// # Safety
/// `c` is null or a handle from `arc_controller_init`, not used by another thread meanwhile.
#[no_mangle]
pub unsafe extern "C" fn arc_controller_reset(c: *mut ArcController) -> i32 {
    // SAFETY: same contract.
    unsafe { controller::reset(c) }
}

/// Replace the inner-loop gains (validated; θ̂ and integrals kept).
///
/// # Safety
/// `c` as for `arc_controller_reset`; `gains` is null or readable.
#[no_mangle]
pub unsafe extern "C" fn arc_controller_set_gains(
    c: *mut ArcController,
    gains: *const ArcGains,
) -> i32 {
    // SAFETY: same contract.
    unsafe { controller::set_gains(c, gains) }
}

/// Replace the outer-loop gains (validated; integrals kept).
///
/// # Safety
/// `c` as for `arc_controller_reset`; `outer` is null or readable.
#[no_mangle]
pub unsafe extern "C" fn arc_controller_set_outer_gains(
    c: *mut ArcController,
    outer: *const ArcOuterGains,
) -> i32 {
    // SAFETY: same contract.
    unsafe { controller::set_outer_gains(c, outer) }
}

/// Replace the parameter box and initial estimates (validated); θ̂ is set to `theta0`.
///
/// # Safety
/// `c` as for `arc_controller_reset`; `bounds` is null or readable.
#[no_mangle]
pub unsafe extern "C" fn arc_controller_set_bounds(
    c: *mut ArcController,
    bounds: *const ArcBounds,
) -> i32 {
    // SAFETY: same contract.
    unsafe { controller::set_bounds(c, bounds) }
}

/// The controller's configuration into `*out`.
///
/// # Safety
/// `c` as for `arc_controller_reset`; `out` is null or writable.
#[no_mangle]
pub unsafe extern "C" fn arc_controller_config(c: *mut ArcController, out: *mut ArcConfig) -> i32 {
    // SAFETY: same contract.
    unsafe { controller::config(c, out) }
}

/// One control period, to be called once per period (the laws assume the same dt each time,
/// e.g. 1 ms at 1 kHz): the measurement and the reference at t_k in, the rotor commands to hold
/// over [t_k, t_k + dt) out.
///
/// `ARC_OK`: a command was computed and written to `*out` (the status flags tell whether a
/// degraded mode of the core produced it: a held measurement, the failsafe descent).
/// `ARC_INPUT_REJECTED`: the core rejected the input (`ARC_FLAG_INPUT_REJECTED`: e.g. a
/// non-finite reference, dt not finite and > 0); nothing was updated and `*out` holds the
/// previous command again. What the core does with which bad input is its contract, passed
/// through unchanged (docs/firmware.md). Any negative code: nothing was done and `*out` was not
/// written. Bounded time, no allocation, no panic.
///
/// # Safety
/// `c` as for `arc_controller_reset`; `measurement` and `reference` are null or readable;
/// `out` is null or writable.
#[no_mangle]
pub unsafe extern "C" fn arc_controller_step(
    c: *mut ArcController,
    measurement: *const ArcMeasurement,
    reference: *const ArcReference,
    dt: f64,
    out: *mut ArcCommands,
) -> i32 {
    // SAFETY: same contract.
    unsafe { controller::step(c, measurement, reference, dt, out) }
}

/// The status of the last period (θ̂, errors, terms, commands, `ARC_FLAG_*` bits) into `*out`.
///
/// # Safety
/// `c` as for `arc_controller_reset`; `out` is null or writable.
#[no_mangle]
pub unsafe extern "C" fn arc_controller_status(c: *mut ArcController, out: *mut ArcStatus) -> i32 {
    // SAFETY: same contract.
    unsafe { controller::status(c, out) }
}

// ----------------------------------------------------------------------------------------------
// Exported: the plant and the reference, for software-in-the-loop tests.

/// A plant for `vehicle` (validated) taking `substeps` (≥ 1) RK4 steps per `arc_plant_step`,
/// with the floor at z = 0, no payload, no disturbance and healthy rotors, in the caller's block
/// (`arc_plant_size()` bytes aligned to `arc_plant_align()`); its handle goes to `*out`.
///
/// # Safety
/// As for `arc_controller_init`, with `vehicle` null or readable.
#[no_mangle]
pub unsafe extern "C" fn arc_plant_init(
    mem: *mut c_void,
    mem_size: usize,
    vehicle: *const ArcVehicle,
    substeps: u32,
    out: *mut *mut ArcPlant,
) -> i32 {
    // SAFETY: the caller's contract.
    code((|| unsafe {
        let v = read_in(vehicle)?.to_core()?;
        let p = Plant::new(v, substeps).map_err(invalid);
        init_slot(mem, mem_size, MAGIC_PLANT, p, out)
    })())
}

/// Attach (or replace) a point-mass payload of `mass` kg (≥ 0) at body offset
/// (`offset_x`, `offset_y`, `offset_z`) m from the vehicle's centre of mass.
///
/// # Safety
/// `p` is null or a handle from `arc_plant_init`, not used by another thread meanwhile.
#[no_mangle]
pub unsafe extern "C" fn arc_plant_attach_payload(
    p: *mut ArcPlant,
    mass: f64,
    offset_x: f64,
    offset_y: f64,
    offset_z: f64,
) -> i32 {
    // SAFETY: the caller's contract.
    code((|| unsafe {
        let plant = slot::<Plant, _>(p, MAGIC_PLANT)?;
        let payload = Payload::new(mass, [offset_x, offset_y, offset_z]).map_err(invalid)?;
        plant.attach(payload);
        Ok(ARC_OK)
    })())
}

/// Release the payload, if any.
///
/// # Safety
/// As for `arc_plant_attach_payload`.
#[no_mangle]
pub unsafe extern "C" fn arc_plant_release_payload(p: *mut ArcPlant) -> i32 {
    // SAFETY: the caller's contract.
    code((|| unsafe {
        slot::<Plant, _>(p, MAGIC_PLANT)?.release();
        Ok(ARC_OK)
    })())
}

/// Advance `*state_in` by `dt` s with the commands `*w` held (clipped to [0, 1]) into
/// `*state_out` (which may be the same struct). `ARC_ERR_INVALID` for a non-finite state or
/// command or dt not finite and > 0.
///
/// # Safety
/// `p` as for `arc_plant_attach_payload`; `state_in` and `w` null or readable; `state_out`
/// null or writable.
#[no_mangle]
pub unsafe extern "C" fn arc_plant_step(
    p: *mut ArcPlant,
    state_in: *const ArcState,
    w: *const ArcCommands,
    dt: f64,
    state_out: *mut ArcState,
) -> i32 {
    // SAFETY: the caller's contract.
    code((|| unsafe {
        let plant = slot::<Plant, _>(p, MAGIC_PLANT)?;
        let s = read_in(state_in)?;
        let w = read_in(w)?;
        check(state_out.cast_const())?;
        let next = plant.step(&s.s, &w.w, dt).map_err(invalid)?;
        state_out.write(ArcState { s: next });
        Ok(ARC_OK)
    })())
}

/// The measurement an ideal sensor gives of a plant state.
///
/// # Safety
/// `state` null or readable, `out` null or writable.
#[no_mangle]
pub unsafe extern "C" fn arc_measurement_from_state(
    state: *const ArcState,
    out: *mut ArcMeasurement,
) -> i32 {
    // SAFETY: the caller's contract.
    code((|| unsafe {
        let s = read_in(state)?;
        check(out.cast_const())?;
        let m = Measurement::from_state(&s.s);
        out.write(ArcMeasurement {
            position: m.position,
            velocity: m.velocity,
            euler: m.euler,
            body_rates: m.body_rates,
        });
        Ok(ARC_OK)
    })())
}

/// A reference generator: the four profiles, each through its own 8th-order prefilter of
/// bandwidth `omega` rad/s, sampled every `dt` s (ω·dt ≤ 2), starting at rest at t = 0, in the
/// caller's block (`arc_reference_size()` bytes aligned to `arc_reference_align()`).
///
/// # Safety
/// As for `arc_controller_init`, with `profiles` null or readable.
#[no_mangle]
pub unsafe extern "C" fn arc_reference_init(
    mem: *mut c_void,
    mem_size: usize,
    profiles: *const ArcProfiles,
    omega: f64,
    dt: f64,
    out: *mut *mut ArcReferenceGenerator,
) -> i32 {
    // SAFETY: the caller's contract.
    code((|| unsafe {
        let p = read_in(profiles)?;
        let built = (|| {
            let ps = [
                p.x.to_core()?,
                p.y.to_core()?,
                p.z.to_core()?,
                p.psi.to_core()?,
            ];
            ReferenceGenerator::new(ps, omega, dt).map_err(invalid)
        })();
        init_slot(mem, mem_size, MAGIC_REFERENCE, built, out)
    })())
}

/// The filtered reference at the current sample into `*out`.
///
/// # Safety
/// `r` null or a handle from `arc_reference_init` not used by another thread meanwhile; `out`
/// null or writable.
#[no_mangle]
pub unsafe extern "C" fn arc_reference_sample(
    r: *mut ArcReferenceGenerator,
    out: *mut ArcReference,
) -> i32 {
    // SAFETY: the caller's contract.
    code((|| unsafe {
        let g = slot::<ReferenceGenerator, _>(r, MAGIC_REFERENCE)?;
        check(out.cast_const())?;
        out.write(ArcReference::from_core(&g.sample()));
        Ok(ARC_OK)
    })())
}

/// Advance the reference by one sample (dt).
///
/// # Safety
/// As for `arc_reference_sample`.
#[no_mangle]
pub unsafe extern "C" fn arc_reference_advance(r: *mut ArcReferenceGenerator) -> i32 {
    // SAFETY: the caller's contract.
    code((|| unsafe {
        slot::<ReferenceGenerator, _>(r, MAGIC_REFERENCE)?.advance();
        Ok(ARC_OK)
    })())
}

/// Back to t = 0 with the filters at rest.
///
/// # Safety
/// As for `arc_reference_sample`.
#[no_mangle]
pub unsafe extern "C" fn arc_reference_reset(r: *mut ArcReferenceGenerator) -> i32 {
    // SAFETY: the caller's contract.
    code((|| unsafe {
        slot::<ReferenceGenerator, _>(r, MAGIC_REFERENCE)?.reset();
        Ok(ARC_OK)
    })())
}

/// The time of the current sample (s) into `*out`.
///
/// # Safety
/// As for `arc_reference_sample`.
#[no_mangle]
pub unsafe extern "C" fn arc_reference_time(r: *mut ArcReferenceGenerator, out: *mut f64) -> i32 {
    // SAFETY: the caller's contract.
    code((|| unsafe {
        let g = slot::<ReferenceGenerator, _>(r, MAGIC_REFERENCE)?;
        check(out.cast_const())?;
        out.write(g.time());
        Ok(ARC_OK)
    })())
}

#[cfg(test)]
mod tests;
