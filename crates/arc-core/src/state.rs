//! The plant state layout, a contract the whole project relies on:
//! `[x, y, z, vx, vy, vz, phi, theta, psi, p, q, r]`: inertial position of the vehicle's centre
//! of mass (m, z up), inertial velocity (m/s), Z-X-Y Euler angles (rad), body rates (rad/s).

/// A plant state.
pub type State = [f64; 12];

/// Index of x (m).
pub const X: usize = 0;
/// Index of y (m).
pub const Y: usize = 1;
/// Index of z (m), up.
pub const Z: usize = 2;
/// Index of vx (m/s).
pub const VX: usize = 3;
/// Index of vy (m/s).
pub const VY: usize = 4;
/// Index of vz (m/s).
pub const VZ: usize = 5;
/// Index of roll φ (rad).
pub const PHI: usize = 6;
/// Index of pitch θ (rad).
pub const THETA: usize = 7;
/// Index of yaw ψ (rad).
pub const PSI: usize = 8;
/// Index of body rate p (rad/s).
pub const P: usize = 9;
/// Index of body rate q (rad/s).
pub const Q: usize = 10;
/// Index of body rate r (rad/s).
pub const R: usize = 11;
