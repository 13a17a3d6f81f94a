//! A payload: a point mass rigidly fixed at a body offset from the vehicle's centre of mass.
//!
//! It adds its mass, the inertia m_p(|r_p|² I₃ − r_p r_pᵀ), and the moment of its weight
//! r_p × Rᵀ(−m_p g e3), which depends on attitude. The state stays at the vehicle's centre of
//! mass: the shift of the combined centre of mass is neglected (docs/derivation.md §3).

use nalgebra::{Matrix3, Vector3};

use crate::error::{finite, non_negative, Error};
use crate::math::abs;

/// Largest payload offset from the vehicle's centre of mass along any body axis (m).
pub const MAX_OFFSET: f64 = 1e3;

/// A point mass at a fixed body-frame offset.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Payload {
    mass: f64,
    offset: Vector3<f64>,
}

impl Payload {
    /// A payload of `mass` kg at body offset `offset` m from the vehicle's centre of mass.
    pub fn new(mass: f64, offset: [f64; 3]) -> Result<Self, Error> {
        let mass = non_negative("payload.mass", mass)?;
        for v in offset {
            finite("payload.offset", v)?;
            // Farther out, m|r|² swamps the vehicle's inertia beyond what its inverse can
            // carry in f64 (1e150 m flew NaN); no payload hangs a kilometre away.
            if abs(v) > MAX_OFFSET {
                return Err(Error::OutOfRange {
                    field: "payload.offset",
                    value: v,
                    min: -MAX_OFFSET,
                    max: MAX_OFFSET,
                });
            }
        }
        let p = Self {
            mass,
            offset: Vector3::from(offset),
        };
        // Finite mass and offset can still overflow m|r|²: refuse what the plant cannot hold.
        for v in p.inertia().iter() {
            finite("payload.mass*|payload.offset|^2", *v)?;
        }
        Ok(p)
    }

    /// Mass (kg).
    pub fn mass(&self) -> f64 {
        self.mass
    }

    /// Body-frame offset from the vehicle's centre of mass (m).
    pub fn offset(&self) -> [f64; 3] {
        [self.offset.x, self.offset.y, self.offset.z]
    }

    /// The point mass's inertia about the vehicle's centre of mass: m_p(|r|² I₃ − r rᵀ).
    pub fn inertia(&self) -> Matrix3<f64> {
        let r = self.offset;
        (Matrix3::identity() * r.dot(&r) - r * r.transpose()) * self.mass
    }

    /// Moment of the payload's weight about the vehicle's centre of mass, in the body frame:
    /// r_p × Rᵀ(−m_p g e3). `r_row3` is the third row of R, i.e. Rᵀ e3.
    pub fn weight_moment(&self, r_row3: Vector3<f64>, g: f64) -> Vector3<f64> {
        self.offset.cross(&(r_row3 * (-self.mass * g)))
    }
}
