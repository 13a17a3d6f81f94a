//! The `#[repr(C)]` types of the ABI and the opaque handles.

use super::*;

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
    /// Height of every rotor's plane above the centre of mass along body z (m), |.| < 1000
    /// (new in ABI version 9; read with `ARC_LAYOUT_PLUS` and `ARC_LAYOUT_X`). What the library
    /// writes: the rotors' mean.
    pub rotor_height: f64,
    /// Every rotor's radius (m), in [0, 1000], 0 when not known: ground effect in the plant
    /// needs it (new in ABI version 9; read as `rotor_height`). What the library writes: the
    /// rotors' mean.
    pub rotor_radius: f64,
    /// How the rotors are given (new in ABI version 8): `ARC_LAYOUT_PLUS` or `ARC_LAYOUT_X`,
    /// four equal rotors from `ct`, `cq`, `arm`; `ARC_LAYOUT_ROTORS`, each from `rotors`. What
    /// the library writes always has all of them, `ct`, `cq`, `arm` the rotors' means.
    pub layout: u32,
    /// Zero.
    pub reserved: u32,
    /// The four rotors (read when `layout` is `ARC_LAYOUT_ROTORS`).
    pub rotors: [ArcRotor; 4],
}

/// One rotor (new in ABI version 8; `z` and `radius` new in 9): hub position in the body frame
/// (x forward, y left, z up, m), its turn, its thrust and reaction torque at full command and
/// its radius.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ArcRotor {
    /// Hub position along body x (forward), m.
    pub x: f64,
    /// Hub position along body y (left), m.
    pub y: f64,
    /// Hub height along body z (up) above the centre of mass, m, |z| < 1000.
    pub z: f64,
    /// Thrust at full command (N), > 0.
    pub ct: f64,
    /// Reaction torque at full command (N m), > 0.
    pub cq: f64,
    /// Rotor radius, m, in [0, 1000]; 0 when not known (ground effect in the plant needs it).
    pub radius: f64,
    /// 1 if the rotor turns counter-clockwise seen from above, 0 if clockwise.
    pub ccw: u32,
    /// Zero.
    pub reserved: u32,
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
    /// Altitude, desired regressor only: linear robust feedback k_s1 (1/s), ≥ 0.
    pub ks1: f64,
    /// Roll, desired regressor only: k_s2 (1/s), ≥ 0.
    pub ks2: f64,
    /// Pitch, desired regressor only: k_s3 (1/s), ≥ 0.
    pub ks3: f64,
    /// Yaw, desired regressor only: k_s4 (1/s), ≥ 0.
    pub ks4: f64,
    /// Altitude, desired regressor only: nonlinear damping k_n1 (1/m), ≥ 0.
    pub kn1: f64,
    /// Roll, desired regressor only: k_n2 (1/rad), ≥ 0.
    pub kn2: f64,
    /// Pitch, desired regressor only: k_n3 (1/rad), ≥ 0.
    pub kn3: f64,
    /// Yaw, desired regressor only: k_n4 (1/rad), ≥ 0.
    pub kn4: f64,
    /// Where model compensation and regressor are evaluated: `ARC_REGRESSOR_MEASURED` (0, the
    /// paper's form) or `ARC_REGRESSOR_DESIRED` (1, desired-compensation ARC,
    /// docs/derivation.md §16); any other value is refused.
    pub regressor: f64,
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

/// The parameter box of θ = [k1/m, k2/Ixx, k3/Iyy, k4/Izz] (the rotors' allocation, docs/derivation.md
/// §21; [cT/m, cT d/Ixx, cT d/Iyy, cQ/Izz] on the plus layout) and the initial estimates:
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
    /// Must be 0: anything else is refused (`ARC_ERR_INVALID`).
    pub reserved: u32,
}

/// Everything a controller is built from. Besides each field's own range, the whole must pass
/// the finite-command proof (docs/derivation.md §17): every term of the laws bounded below
/// 1e150 over the flight box (position errors up to 2 m, velocities up to 5 m/s, tilt up to
/// 1 rad, ...), or the configuration is refused (`ARC_ERR_INVALID`), so that one accepted
/// always gives finite commands there.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ArcConfig {
    /// Inner-loop gains.
    pub gains: ArcGains,
    /// Outer position loop.
    pub outer: ArcOuterGains,
    /// Parameter box and initial estimates.
    pub bounds: ArcBounds,
    /// Gravity used by the laws (m/s²), > 0 (and within the finite-command proof: 1e300 is
    /// refused).
    pub g: f64,
    /// The failsafe supervisor and the land detector.
    pub safety: ArcSafety,
    /// The nominal vehicle's rotors, whose allocation the mixer inverts (new in ABI version 8;
    /// `arc_config_default` copies the vehicle's).
    pub rotors: [ArcRotor; 4],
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

/// A load on a cable (arc-core's `Cable`, docs/derivation.md §3.1): a point mass tied by a
/// cable of rest length `length` to the body point `attachment`, taut a spring–damper along its
/// line, slack nothing. Get the defaults from `arc_cable_default`.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ArcCable {
    /// Load mass (kg), > 0.
    pub mass: f64,
    /// Attachment point on the body, body frame (m).
    pub attachment: [f64; 3],
    /// Rest length (m), > 0.
    pub length: f64,
    /// Axial stiffness (N/m), > 0.
    pub stiffness: f64,
    /// Axial damping (N s/m), ≥ 0.
    pub damping: f64,
    /// Accuracy rule: |λ|·h per RK4 sub-step, in (0, 2.5]; the plant takes as many sub-steps
    /// as the cable's stretch mode asks for.
    pub omega_h: f64,
    /// Coulomb friction coefficient μ of the load on the floor, in [0, 10] (ABI version 7).
    pub friction: f64,
    /// Drag coefficient C_d of the load, ≥ 0 (ABI version 7).
    pub drag_coefficient: f64,
    /// Frontal area A of the load (m²), ≥ 0; 0: no drag (ABI version 7).
    pub drag_area: f64,
}

/// Ground effect on the rotors (arc-core's `GroundEffectConfig` table in order,
/// docs/derivation.md §20); each rotor's radius and height are the vehicle's (`ArcRotor`, ABI
/// version 9). Get the defaults from `arc_ground_effect_default`.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ArcGroundEffect {
    /// The ratio is taken at no less than this many rotor radii above the floor, > 1/4.
    pub min_height: f64,
}

/// Quadratic parasitic drag and the rotors' H-force (arc-core's `DragConfig` table in order,
/// docs/derivation.md §20). Get the defaults from `arc_drag_default`.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ArcDrag {
    /// Parasitic drag coefficient along body x and y (N s²/m²), ≥ 0.
    pub parasitic_xy: f64,
    /// Parasitic drag coefficient along body z (N s²/m²), ≥ 0.
    pub parasitic_z: f64,
    /// Rotor H-force coefficient in the rotor plane, per rotor at full speed (N s/m), ≥ 0.
    pub rotor_xy: f64,
    /// Rotor induced-inflow coefficient along body z, per rotor at full speed (N s/m), ≥ 0.
    pub rotor_z: f64,
}

/// A load on a cable as it is now (`arc_plant_load`). NaN throughout, `attached` 0, when none
/// hangs.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ArcLoad {
    /// Position (m, inertial).
    pub position: [f64; 3],
    /// Velocity (m/s, inertial).
    pub velocity: [f64; 3],
    /// Cable tension (N), ≥ 0.
    pub tension: f64,
    /// Angle between the line from the attachment point to the load and straight down (rad).
    pub swing: f64,
    /// 1 if a load hangs, else 0.
    pub attached: u32,
    /// Always 0.
    pub reserved: u32,
}

/// A measurement in an autopilot's frames (PX4's `vehicle_local_position`,
/// `vehicle_attitude`, `vehicle_angular_velocity`): world NED, body FRD.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ArcNedMeasurement {
    /// Position [north, east, down] (m); NaN for a missing frame.
    pub position: [f64; 3],
    /// Velocity [north, east, down] (m/s); NaN for a missing frame.
    pub velocity: [f64; 3],
    /// Attitude quaternion [w, x, y, z] rotating FRD to NED; normalised if its norm is within
    /// `ARC_MAX_QUATERNION_NORM_ERROR` of 1, refused otherwise.
    pub attitude: [f64; 4],
    /// Body rates about FRD [roll, pitch, yaw] (rad/s).
    pub body_rates: [f64; 3],
    /// Inertial acceleration [north, east, down] (m/s², without gravity); NaN for none.
    pub acceleration: [f64; 3],
}

/// Which rotor drives each of an autopilot's motors: `rotor[j]` (0 to 3) is the index, in
/// `ArcCommands`, of the rotor behind motor j + 1.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ArcMotorOrder {
    /// Rotor index behind motors 1..4.
    pub rotor: [u32; 4],
}

/// ArduPilot's thrust linearisation (`arc_ardupilot_thrust_default`: 0.65, 0.15, 0.95).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ArcArduPilotThrust {
    /// MOT_THST_EXPO, in [0, 1].
    pub thst_expo: f64,
    /// MOT_SPIN_MIN, in [0, 1].
    pub spin_min: f64,
    /// MOT_SPIN_MAX, in [0, 1], above MOT_SPIN_MIN.
    pub spin_max: f64,
}

/// One change of a reference channel's setpoint.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ArcSetpoint {
    /// `ARC_SETPOINT_STEP` or `ARC_SETPOINT_RAMP`.
    pub kind: u32,
    /// Must be 0: anything else is refused (`ARC_ERR_INVALID`).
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
    /// Must be 0: anything else is refused (`ARC_ERR_INVALID`).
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

/// What the translational estimator assumes (docs/derivation.md §15), the rows of arc-core's
/// `EstimatorConfig` table in order. Get the defaults from `arc_estimator_config_default`.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ArcEstimatorConfig {
    /// Accelerometer white noise assumed, per sample and axis (m/s²), ≥ 0.
    pub accel_noise: f64,
    /// Random walk of the accelerometer bias (m/s² per √s), ≥ 0.
    pub bias_walk: f64,
    /// Motion-capture position noise assumed, per coordinate (m), > 0.
    pub position_noise: f64,
    /// Latency of the frames (s): a whole number of periods dt, at most 127.
    pub latency: f64,
    /// Initial standard deviation of the position (m), > 0.
    pub initial_position_sigma: f64,
    /// Initial standard deviation of the velocity (m/s), > 0.
    pub initial_velocity_sigma: f64,
    /// Initial standard deviation of the bias (m/s²), > 0.
    pub initial_bias_sigma: f64,
    /// Largest normalised innovation squared (three axes) of a frame that is fused, > 0.
    pub nis_gate: f64,
    /// A rejected frame after this long (s) without a fused one resets the filter to it, > 0.
    pub reset_after: f64,
}

/// The estimator's output now and what it did with the frames so far.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ArcEstimate {
    /// Position (m), world frame; NaN before the first frame.
    pub position: [f64; 3],
    /// Velocity (m/s); NaN before the first frame.
    pub velocity: [f64; 3],
    /// Accelerometer bias (m/s², world frame); NaN before the first frame.
    pub bias: [f64; 3],
    /// Innovation of the last frame per axis (m).
    pub innovation: [f64; 3],
    /// Its normalised innovation squared, summed over the axes.
    pub nis: f64,
    /// Frames fused.
    pub fused: u64,
    /// Frames the gate rejected.
    pub rejected: u64,
    /// Frames refused as unusable (non-finite, or a second one in a period).
    pub unusable: u64,
    /// Resets to a frame after a run without a fused one.
    pub resets: u64,
    /// Periods whose acceleration was not finite (the filter coasted).
    pub accel_rejected: u64,
    /// Periods since the last fused frame (`UINT64_MAX` before the first).
    pub periods_since_fused: u64,
}

/// A translational estimator in caller memory (opaque).
pub struct ArcEstimator {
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

/// The PX4-structured baseline's loops (arc-core's `Px4Gains` table, PX4's parameter names in
/// lower case, in table order; docs/derivation.md §18). Get the defaults from
/// `arc_px4_config_default`.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ArcPx4Gains {
    /// Horizontal position P gain (1/s): MPC_XY_P.
    pub mpc_xy_p: f64,
    /// Vertical position P gain (1/s): MPC_Z_P.
    pub mpc_z_p: f64,
    /// Horizontal velocity P gain (m/s² per m/s): MPC_XY_VEL_P_ACC.
    pub mpc_xy_vel_p_acc: f64,
    /// Horizontal velocity I gain (m/s² per m): MPC_XY_VEL_I_ACC.
    pub mpc_xy_vel_i_acc: f64,
    /// Horizontal velocity D gain (m/s² per m/s²): MPC_XY_VEL_D_ACC.
    pub mpc_xy_vel_d_acc: f64,
    /// Vertical velocity P gain (m/s² per m/s): MPC_Z_VEL_P_ACC.
    pub mpc_z_vel_p_acc: f64,
    /// Vertical velocity I gain (m/s² per m): MPC_Z_VEL_I_ACC.
    pub mpc_z_vel_i_acc: f64,
    /// Vertical velocity D gain (m/s² per m/s²): MPC_Z_VEL_D_ACC.
    pub mpc_z_vel_d_acc: f64,
    /// Largest horizontal speed setpoint (m/s): MPC_XY_VEL_MAX.
    pub mpc_xy_vel_max: f64,
    /// Largest climb rate setpoint (m/s): MPC_Z_VEL_MAX_UP.
    pub mpc_z_vel_max_up: f64,
    /// Largest descent rate setpoint (m/s): MPC_Z_VEL_MAX_DN.
    pub mpc_z_vel_max_dn: f64,
    /// Largest tilt (rad): MPC_TILTMAX_AIR, 45°.
    pub mpc_tiltmax_air: f64,
    /// Least collective thrust (normalised): MPC_THR_MIN.
    pub mpc_thr_min: f64,
    /// Largest collective thrust (normalised): MPC_THR_MAX.
    pub mpc_thr_max: f64,
    /// Horizontal thrust margin kept from the vertical priority (normalised):
    /// MPC_THR_XY_MARG.
    pub mpc_thr_xy_marg: f64,
    /// Cut-off of the velocity derivative's low-pass (Hz): MPC_VELD_LP.
    pub mpc_veld_lp: f64,
    /// Roll attitude P gain (1/s): MC_ROLL_P.
    pub mc_roll_p: f64,
    /// Pitch attitude P gain (1/s): MC_PITCH_P.
    pub mc_pitch_p: f64,
    /// Yaw attitude P gain (1/s): MC_YAW_P.
    pub mc_yaw_p: f64,
    /// Weight of yaw against tilt in the attitude error: MC_YAW_WEIGHT.
    pub mc_yaw_weight: f64,
    /// Largest roll rate setpoint (rad/s): MC_ROLLRATE_MAX, 220°/s.
    pub mc_rollrate_max: f64,
    /// Largest pitch rate setpoint (rad/s): MC_PITCHRATE_MAX, 220°/s.
    pub mc_pitchrate_max: f64,
    /// Largest yaw rate setpoint (rad/s): MC_YAWRATE_MAX, 200°/s.
    pub mc_yawrate_max: f64,
    /// Roll rate P gain (normalised torque per rad/s): MC_ROLLRATE_P.
    pub mc_rollrate_p: f64,
    /// Roll rate I gain: MC_ROLLRATE_I.
    pub mc_rollrate_i: f64,
    /// Roll rate D gain: MC_ROLLRATE_D.
    pub mc_rollrate_d: f64,
    /// Roll rate feed-forward: MC_ROLLRATE_FF.
    pub mc_rollrate_ff: f64,
    /// Roll rate overall gain: MC_ROLLRATE_K.
    pub mc_rollrate_k: f64,
    /// Largest |roll rate integral| (normalised torque): MC_RR_INT_LIM.
    pub mc_rr_int_lim: f64,
    /// Pitch rate P gain: MC_PITCHRATE_P.
    pub mc_pitchrate_p: f64,
    /// Pitch rate I gain: MC_PITCHRATE_I.
    pub mc_pitchrate_i: f64,
    /// Pitch rate D gain: MC_PITCHRATE_D.
    pub mc_pitchrate_d: f64,
    /// Pitch rate feed-forward: MC_PITCHRATE_FF.
    pub mc_pitchrate_ff: f64,
    /// Pitch rate overall gain: MC_PITCHRATE_K.
    pub mc_pitchrate_k: f64,
    /// Largest |pitch rate integral|: MC_PR_INT_LIM.
    pub mc_pr_int_lim: f64,
    /// Yaw rate P gain: MC_YAWRATE_P.
    pub mc_yawrate_p: f64,
    /// Yaw rate I gain: MC_YAWRATE_I.
    pub mc_yawrate_i: f64,
    /// Yaw rate D gain: MC_YAWRATE_D.
    pub mc_yawrate_d: f64,
    /// Yaw rate feed-forward: MC_YAWRATE_FF.
    pub mc_yawrate_ff: f64,
    /// Yaw rate overall gain: MC_YAWRATE_K.
    pub mc_yawrate_k: f64,
    /// Largest |yaw rate integral|: MC_YR_INT_LIM.
    pub mc_yr_int_lim: f64,
    /// Cut-off of the angular acceleration's low-pass for the D terms (Hz):
    /// IMU_DGYRO_CUTOFF.
    pub imu_dgyro_cutoff: f64,
    /// Angular acceleration of one unit of normalised roll torque on the airframe PX4's
    /// rate gains are tuned for (rad/s²): the x500, 2·8.55 N·0.174 m / 0.0217 kg m².
    pub ref_roll_accel: f64,
    /// The same about pitch (rad/s²).
    pub ref_pitch_accel: f64,
    /// The same about yaw (rad/s²): 2·0.016 m·8.55 N / 0.04 kg m².
    pub ref_yaw_accel: f64,
}

/// The hover-thrust estimator's parameters (arc-core's `HteParams` table, PX4's `HTE_*`).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ArcPx4HteParams {
    /// Process noise of the hover thrust (1/s): HTE_HT_NOISE (PX4's range up to 1).
    pub ht_noise: f64,
    /// Initial standard deviation of the hover thrust: HTE_HT_ERR_INIT (at most 1).
    pub ht_err_init: f64,
    /// Innovation gate (σ): HTE_ACC_GATE.
    pub acc_gate: f64,
    /// Vertical speed beyond which the measurement noise grows (m/s): HTE_VZ_THR.
    pub vz_thr: f64,
    /// Horizontal speed beyond which the measurement noise grows (m/s): HTE_VXY_THR.
    pub vxy_thr: f64,
    /// Half-width of the hover thrust's bounds around mpc_thr_hover: HTE_THR_RANGE (PX4's
    /// default 0.2).
    pub thr_range: f64,
    /// Fusion period (s): the means of a_z and thrust over it are fused.
    pub period: f64,
    /// Height above the ground the vehicle must once reach to count as airborne (m). PX4
    /// waits for 1 m of range-finder distance; the flights here climb to 1 m.
    pub in_air_height: f64,
    /// How long the estimate must look valid before it feeds the velocity loop (s): PX4's
    /// 2 s hysteresis.
    pub valid_time: f64,
}

/// Everything a PX4 baseline is built from (arc-core's `Px4Config`). Besides each field's own
/// range, the whole must pass the finite-command proof, or it is refused (`ARC_ERR_INVALID`).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ArcPx4Config {
    /// The loops' gains and limits.
    pub gains: ArcPx4Gains,
    /// The hover-thrust estimator.
    pub hte: ArcPx4HteParams,
    /// Initial hover thrust (normalised thrust, the collective share; the mean of w² for equal
    /// rotors): MPC_THR_HOVER, m g / (4 cT) for four equal rotors, of
    /// the model vehicle, in (0, 1).
    pub hover_thrust: f64,
    /// The model's θ = [k1/m, k2/Ixx, k3/Iyy, k4/Izz] (cT d/Ixx on the plus layout), each > 0,
    /// consistent with `rotors` (nothing checks it: build both with `arc_px4_config_default`): θ2..θ4 turn angular
    /// accelerations into virtual inputs, θ1 scales nothing but the failsafe descent.
    pub theta_nominal: [f64; 4],
    /// Gravity used by the laws (m/s²), > 0.
    pub g: f64,
    /// The failsafe supervisor and the land detector, as for ARC.
    pub safety: ArcSafety,
    /// The model vehicle's rotors, whose allocation the mixer inverts (new in ABI version 8;
    /// `arc_px4_config_default` copies the vehicle's).
    pub rotors: [ArcRotor; 4],
}

/// A snapshot of the PX4 baseline's last period (arc-core's `Px4Status`).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ArcPx4Status {
    /// Errors [z − z_d, ż − ż_d, e_x, p, e_y, q, e_z, ψ̇_d − r]: e the attitude error (rad,
    /// body frame), p, q, r the body rates.
    pub errors: [f64; 8],
    /// Desired roll and pitch (rad).
    pub desired_tilt: [f64; 2],
    /// Velocity setpoint (m/s).
    pub vel_sp: [f64; 3],
    /// Acceleration setpoint (m/s²).
    pub acc_sp: [f64; 3],
    /// Thrust vector (normalised, world frame).
    pub thrust: [f64; 3],
    /// Body-rate setpoint (rad/s).
    pub rate_sp: [f64; 3],
    /// Rate loop output (PX4's normalised torque).
    pub torque: [f64; 3],
    /// Hover thrust the velocity loop uses (normalised).
    pub hover_thrust: f64,
    /// The hover-thrust estimator's estimate T_h (normalised).
    pub hte_hover_thrust: f64,
    /// Its variance P.
    pub hte_variance: f64,
    /// The last innovation (m/s²).
    pub hte_innovation: f64,
    /// The last innovation variance.
    pub hte_innovation_var: f64,
    /// The last test ratio (≥ 1: gated out).
    pub hte_test_ratio: f64,
    /// The measurement noise R ((m/s²)²).
    pub hte_accel_var: f64,
    /// Virtual inputs asked for (w² units).
    pub u: [f64; 4],
    /// Virtual inputs realised after saturation.
    pub u_applied: [f64; 4],
    /// Rotor commands sent.
    pub w: [f64; 4],
    /// `ARC_FLAG_*` bits.
    pub flags: u32,
    /// 1 if the estimate is valid (and feeds the velocity loop), else 0.
    pub hte_valid: u32,
    /// What the estimator did this period: `ARC_HTE_*`.
    pub hte_state: u32,
    /// Always 0.
    pub reserved: u32,
}

/// A PX4-structured baseline controller in caller memory (opaque).
pub struct ArcPx4Controller {
    _opaque: [u8; 0],
}
