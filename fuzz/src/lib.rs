//! Decoding of fuzzer bytes into the numbers the targets feed to arc-core.
//!
//! Each number costs one control byte and, depending on it, two or eight more bytes:
//! - a value in the caller's sane range (two bytes, spread over the range), most of the time;
//! - a special value (NaN, ±∞, ±0, the extremes of f64, a subnormal, values at and near the
//!   Euler singularity ±π/2, ...);
//! - the raw bits of an f64 (eight bytes), i.e. anything at all.
//!
//! Past the end of the input every read returns zeros, so any byte string is a valid input and
//! a short one decodes to sane values at the bottom of their ranges.

#![forbid(unsafe_code)]

use core::f64::consts::{FRAC_PI_2, PI};

use arc_core::control::ReferenceSample;
use arc_core::{Measurement, Vehicle};
use nalgebra::Matrix3;

/// Values that break naive code: non-finite, extreme, signed zeros, and the Euler singularity.
pub const SPECIALS: [f64; 16] = [
    f64::NAN,
    f64::INFINITY,
    f64::NEG_INFINITY,
    0.0,
    -0.0,
    f64::MAX,
    f64::MIN,
    f64::MIN_POSITIVE,
    5e-324,
    -5e-324,
    1e300,
    -1e300,
    FRAC_PI_2,
    -FRAC_PI_2,
    FRAC_PI_2 - 1e-9,
    PI,
];

/// A cursor over the fuzzer's bytes.
pub struct Input<'a> {
    data: &'a [u8],
}

impl<'a> Input<'a> {
    /// Start reading `data`.
    pub fn new(data: &'a [u8]) -> Self {
        Self { data }
    }

    /// True when every byte has been read.
    pub fn is_empty(&self) -> bool {
        self.data.is_empty()
    }

    /// The next byte (0 past the end).
    pub fn byte(&mut self) -> u8 {
        match self.data.split_first() {
            Some((b, rest)) => {
                self.data = rest;
                *b
            }
            None => 0,
        }
    }

    fn bytes<const N: usize>(&mut self) -> [u8; N] {
        let mut out = [0u8; N];
        for o in out.iter_mut() {
            *o = self.byte();
        }
        out
    }

    /// A boolean from one byte.
    pub fn flag(&mut self) -> bool {
        self.byte() & 1 == 1
    }

    /// Always in [lo, hi]: two bytes spread evenly over the range.
    pub fn sane(&mut self, lo: f64, hi: f64) -> f64 {
        let u = u16::from_le_bytes(self.bytes::<2>()) as f64 / u16::MAX as f64;
        lo + (hi - lo) * u
    }

    /// Any f64 at all, from eight raw bytes.
    pub fn raw(&mut self) -> f64 {
        f64::from_le_bytes(self.bytes::<8>())
    }

    /// Mostly in [lo, hi]; one time in eight a special value, one in eight raw bits.
    pub fn value(&mut self, lo: f64, hi: f64) -> f64 {
        let c = self.byte();
        match c % 8 {
            6 => SPECIALS[(c as usize / 8) % SPECIALS.len()],
            7 => self.raw(),
            _ => self.sane(lo, hi),
        }
    }

    /// An array of [`Input::value`]s over the same range.
    pub fn values<const N: usize>(&mut self, lo: f64, hi: f64) -> [f64; N] {
        let mut out = [0.0; N];
        for o in out.iter_mut() {
            *o = self.value(lo, hi);
        }
        out
    }
}

/// True if every element is finite and |x| ≤ `limit`.
pub fn within(xs: &[f64], limit: f64) -> bool {
    xs.iter().all(|x| x.is_finite() && x.abs() <= limit)
}

/// True if `x` is finite and in [lo, hi].
pub fn between(x: f64, lo: f64, hi: f64) -> bool {
    x.is_finite() && (lo..=hi).contains(&x)
}

/// The QBall2, or (flag set) a vehicle from the input, the QBall2 again if it is refused.
pub fn vehicle(inp: &mut Input) -> Vehicle {
    if !inp.flag() {
        return Vehicle::qball2();
    }
    let d: [f64; 3] = inp.values(0.01, 2.0);
    let off: [f64; 3] = inp.values(-0.05, 0.05);
    let inertia = Matrix3::new(
        d[0], off[0], off[1], off[0], d[1], off[2], off[1], off[2], d[2],
    );
    let [m, ct, cq, arm, g] = [
        inp.value(0.1, 20.0),
        inp.value(1.0, 100.0),
        inp.value(0.01, 5.0),
        inp.value(0.05, 1.0),
        inp.value(1.0, 20.0),
    ];
    Vehicle::new(m, inertia, ct, cq, arm, g).unwrap_or_else(|_| Vehicle::qball2())
}

/// A controller's measurement; its acceleration from the input when `with_acceleration`
/// (three more values), NaN (none) otherwise.
pub fn measurement(inp: &mut Input, with_acceleration: bool) -> Measurement {
    Measurement {
        position: inp.values(-5.0, 5.0),
        velocity: inp.values(-5.0, 5.0),
        euler: [
            inp.value(-1.6, 1.6),
            inp.value(-1.6, 1.6),
            inp.value(-7.0, 7.0),
        ],
        body_rates: inp.values(-10.0, 10.0),
        acceleration: if with_acceleration {
            inp.values(-30.0, 30.0)
        } else {
            [f64::NAN; 3]
        },
    }
}

/// A reference sample: value and three derivatives per channel.
pub fn reference(inp: &mut Input) -> ReferenceSample {
    ReferenceSample {
        x: inp.values(-5.0, 5.0),
        y: inp.values(-5.0, 5.0),
        z: inp.values(-5.0, 5.0),
        psi: inp.values(-7.0, 7.0),
    }
}
