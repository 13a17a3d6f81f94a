//! The ABI version, the result codes, the status flags (tied to arc-core's) and the setpoint
//! kinds.

use super::*;

/// Version of this ABI: bumped whenever a function or a struct layout changes. 2: the
/// translational estimator (`arc_estimator_*`). 3: `ArcGains` grows by the desired-compensation
/// rows (`ks1`..`kn4`, `regressor`). 4: the PX4-structured baseline (`arc_px4_*`, its structs
/// and the `ARC_HTE_*` codes); nothing of version 3 changed. 5: a load on a cable in the plant
/// (`ArcCable`, `ArcLoad`, `arc_cable_default`, `arc_plant_attach_cable`, `arc_plant_load`,
/// `arc_plant_set_floor_depth`), and `arc_plant_step` moves that load (without one it is
/// unchanged, bit for bit). 6: the autopilots' conventions at the boundary (`ArcNedMeasurement`,
/// `arc_measurement_from_ned` and `_to_ned`, `arc_reference_from_ned`, `ArcMotorOrder`,
/// `arc_motor_order`, `arc_motor_order_px4`, `arc_px4_actuator_motors`, `arc_px4_motor_signal`,
/// `ArcArduPilotThrust`, `arc_ardupilot_thrust_default`, `arc_ardupilot_actuators`). 7: the air
/// and the floor in the plant: `ArcCable` grows by the load's `friction`, `drag_coefficient` and
/// `drag_area`; `ArcGroundEffect`, `ArcDrag`, `arc_ground_effect_default`, `arc_drag_default`,
/// `arc_plant_set_air`, `arc_plant_set_air_velocity`. 8: rotor geometry from data: `ArcRotor`;
/// `ArcVehicle` grows by `layout`, `reserved` and `rotors` (`ARC_LAYOUT_*`), `ArcConfig` and
/// `ArcPx4Config` by the model's `rotors`; `arc_motor_order` and `_px4` match the vehicle's
/// rotors; the storage sizes grow (`ARC_CONTROLLER_STORAGE`, `ARC_PLANT_STORAGE`,
/// `ARC_PX4_STORAGE`). 9: each rotor's radius and hub height are the vehicle's: `ArcRotor`
/// grows by `z` and `radius`, `ArcVehicle` by `rotor_height` and `rotor_radius`, and
/// `ArcGroundEffect` loses its `rotor_radius` and `rotor_height` (ground effect takes each rotor
/// at its own hub, and `arc_plant_set_air` refuses it for a vehicle without rotor radii).
pub const ARC_FFI_ABI_VERSION: u32 = 9;

/// `ArcVehicle.layout`: the paper's plus, four equal rotors from `ct`, `cq`, `arm`.
pub const ARC_LAYOUT_PLUS: u32 = 0;
/// `ArcVehicle.layout`: PX4's and ArduPilot's quad X in their motor order, four equal rotors.
pub const ARC_LAYOUT_X: u32 = 1;
/// `ArcVehicle.layout`: each rotor from `ArcVehicle.rotors`.
pub const ARC_LAYOUT_ROTORS: u32 = 2;

/// `arc_motor_order`: PX4's and ArduPilot's quad X (1 front right CCW, 2 back left CCW,
/// 3 front left CW, 4 back right CW).
pub const ARC_FRAME_QUAD_X: u32 = 1;
/// `arc_motor_order`: ArduPilot's quad + (1 right CCW, 2 left CCW, 3 front CW, 4 back CW).
pub const ARC_FRAME_ARDUPILOT_QUAD_PLUS: u32 = 2;
/// Largest |‖q‖ − 1| of an attitude quaternion `arc_measurement_from_ned` normalises and uses.
pub const ARC_MAX_QUATERNION_NORM_ERROR: f64 = 1e-3;
const _: () = assert!(
    ARC_MAX_QUATERNION_NORM_ERROR == arc_core::autopilot::frames::MAX_QUATERNION_NORM_ERROR
);

/// `ArcGains::regressor`: compensation and regressor on the measured states (the paper's ARC).
pub const ARC_REGRESSOR_MEASURED: f64 = 0.0;
const _: () = assert!(
    ARC_REGRESSOR_MEASURED == arc_core::control::Regressor::Measured.code()
        && ARC_REGRESSOR_DESIRED == arc_core::control::Regressor::Desired.code()
);
/// `ArcGains::regressor`: on the desired trajectory and the estimates (desired-compensation ARC).
pub const ARC_REGRESSOR_DESIRED: f64 = 1.0;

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
/// The handle does not point at an initialised instance of that kind, or (a controller's) its
/// configuration no longer matches the checksum kept with its tag: the block was overwritten,
/// e.g. by an overlapping `*_init` or a stray write. Nothing was done.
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

/// `ArcPx4Status::hte_state`: on the ground, or not yet airborne: the estimator is frozen.
pub const ARC_HTE_GROUNDED: u32 = 0;
/// No acceleration was given (NULL or a non-finite vertical component): frozen.
pub const ARC_HTE_NO_ACCELERATION: u32 = 1;
/// The measurement is held (position or velocity missing): frozen.
pub const ARC_HTE_HELD: u32 = 2;
/// Gathering the samples of one fusion period.
pub const ARC_HTE_AVERAGING: u32 = 3;
/// A measurement was fused this period.
pub const ARC_HTE_FUSED: u32 = 4;
/// A measurement was rejected by the innovation gate this period.
pub const ARC_HTE_REJECTED: u32 = 5;

const _: () = {
    use arc_core::control::px4::hover_thrust::HteState as S;
    assert!(
        ARC_HTE_GROUNDED == S::Grounded as u32
            && ARC_HTE_NO_ACCELERATION == S::NoAcceleration as u32
            && ARC_HTE_HELD == S::Held as u32
            && ARC_HTE_AVERAGING == S::Averaging as u32
            && ARC_HTE_FUSED == S::Fused as u32
            && ARC_HTE_REJECTED == S::Rejected as u32
            && S::NAMES.len() == 6
    );
};
