//! One table per parameter set. [`param_set!`] declares a configuration struct from rows of
//! name, type, default, check, unit and doc line, and derives from that one table everything
//! that used to be spelled out by hand in step: the struct and its `Default`, its validation
//! (errors name the field as [`crate::error`] always did), the list [`ParamInfo`] of its
//! parameters (`PARAMS`, read by the Python layer for its names, slots and defaults, and by the
//! C ABI for its conversions) and access by name.
//!
//! Adding a parameter is one row. Rows are laid out in table order; the C ABI mirrors the
//! leading rows of a set (crates/arc-ffi checks the layout at compile time and the header's
//! field names in a test), so a row appended at the end reaches C only with the next ABI
//! version and takes its default there until then. [`flag_table!`] does the same for the
//! status flags: name, bit and doc line in one row.
//!
//! Everything is `const` data and plain code: no allocation, no std.

use crate::error::{finite, non_negative, positive, Error};

/// What a parameter's value must satisfy (each component of an array parameter).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Check {
    /// Finite.
    Finite,
    /// Finite and > 0.
    Positive,
    /// Finite and ≥ 0.
    NonNegative,
    /// Finite, > 0 and ≤ `max`.
    PositiveAtMost {
        /// Inclusive upper bound.
        max: f64,
    },
    /// Finite and strictly between `min` and `max`.
    Open {
        /// Exclusive lower bound.
        min: f64,
        /// Exclusive upper bound.
        max: f64,
    },
    /// One of named choices, stored as its index (0.0, 1.0, ...) so that it travels in the
    /// table's flat list of f64 like every other row (the C mirror, the Python dict readers);
    /// the readers that face users take and give the names.
    OneOf {
        /// The names of the choices, index 0 first (the default is usually 0).
        names: &'static [&'static str],
    },
}

impl Check {
    /// `value` if it passes; the error names `field`.
    pub fn apply(self, field: &'static str, value: f64) -> Result<f64, Error> {
        match self {
            Check::Finite => finite(field, value),
            Check::Positive => positive(field, value),
            Check::NonNegative => non_negative(field, value),
            Check::PositiveAtMost { max } => {
                let v = positive(field, value)?;
                if v <= max {
                    Ok(v)
                } else {
                    Err(Error::OutOfRange {
                        field,
                        value: v,
                        min: 0.0,
                        max,
                    })
                }
            }
            Check::Open { min, max } => {
                let v = finite(field, value)?;
                if v > min && v < max {
                    Ok(v)
                } else {
                    Err(Error::OutOfRange {
                        field,
                        value: v,
                        min,
                        max,
                    })
                }
            }
            Check::OneOf { names } => match choice_index(names, value) {
                Some(_) => Ok(value),
                None => Err(Error::NotAChoice {
                    field,
                    value,
                    choices: names,
                }),
            },
        }
    }

    /// The smallest allowed value (exclusive for `Positive` and `Open`), if bounded below.
    pub fn min(self) -> Option<f64> {
        match self {
            Check::Finite => None,
            Check::Positive
            | Check::NonNegative
            | Check::PositiveAtMost { .. }
            | Check::OneOf { .. } => Some(0.0),
            Check::Open { min, .. } => Some(min),
        }
    }

    /// The largest allowed value (exclusive for `Open`), if bounded above.
    pub fn max(self) -> Option<f64> {
        match self {
            Check::Open { max, .. } | Check::PositiveAtMost { max } => Some(max),
            Check::OneOf { names } => Some(names.len().saturating_sub(1) as f64),
            _ => None,
        }
    }

    /// The names of a [`Check::OneOf`] row, None for any other check.
    pub fn choices(self) -> Option<&'static [&'static str]> {
        match self {
            Check::OneOf { names } => Some(names),
            _ => None,
        }
    }
}

/// The index `value` stands for among `names`: Some(i) iff `value` is exactly i as f64 for an
/// i < `names.len()`.
pub fn choice_index(names: &[&str], value: f64) -> Option<usize> {
    names
        .iter()
        .enumerate()
        .find(|(i, _)| *i as f64 == value)
        .map(|(i, _)| i)
}

/// The index of the choice called `name` among `names`, as the f64 a [`Check::OneOf`] row holds.
pub fn choice_value(names: &[&str], name: &str) -> Option<f64> {
    names.iter().position(|n| *n == name).map(|i| i as f64)
}

/// One row of a parameter table.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ParamInfo {
    /// The public name: Python keyword, scenario-file key, `param`/`param_mut` lookup.
    pub name: &'static str,
    /// The struct field.
    pub field: &'static str,
    /// The name errors carry (e.g. `outer.kp`).
    pub path: &'static str,
    /// Unit of the value ("1" when dimensionless).
    pub unit: &'static str,
    /// What the value must satisfy.
    pub check: Check,
    /// The default (of every component, for an array).
    pub default: f64,
    /// Number of components: 1 for a scalar, N for `[f64; N]`.
    pub len: usize,
    /// The doc line of the field.
    pub doc: &'static str,
}

/// The types a table row may have: `f64` or `[f64; N]`, seen as a slice of components.
pub trait Value: Copy {
    /// Number of components.
    const LEN: usize;
    /// Every component equal to `x`.
    fn splat(x: f64) -> Self;
    /// The components.
    fn as_slice(&self) -> &[f64];
    /// The components, writable.
    fn as_mut_slice(&mut self) -> &mut [f64];
}

impl Value for f64 {
    const LEN: usize = 1;
    fn splat(x: f64) -> Self {
        x
    }
    fn as_slice(&self) -> &[f64] {
        core::slice::from_ref(self)
    }
    fn as_mut_slice(&mut self) -> &mut [f64] {
        core::slice::from_mut(self)
    }
}

impl<const N: usize> Value for [f64; N] {
    const LEN: usize = N;
    fn splat(x: f64) -> Self {
        [x; N]
    }
    fn as_slice(&self) -> &[f64] {
        self
    }
    fn as_mut_slice(&mut self) -> &mut [f64] {
        self
    }
}

/// What every set declared by [`param_set!`] has: its table and its flat list of values (every
/// component in table order), for code generic over the sets (the C ABI's conversions).
pub trait ParamSet: Default {
    /// The table (the set's inherent `PARAMS`).
    const TABLE: &'static [ParamInfo];
    /// Every component in table order, into `out` (as many as both hold).
    fn values(&self, out: &mut [f64]);
    /// Fold `f` over every component in table order, without a copy (the C ABI's checksum of
    /// a handle's configuration).
    fn fold_values<A>(&self, init: A, f: impl FnMut(A, f64) -> A) -> A;
    /// Set components in table order from `values` (as many as it holds; the rest keep their
    /// values).
    fn set_values(&mut self, values: &[f64]);
}

/// Check `values` (one slice per row, in table order) against `params`: the first failure,
/// in table order, is the error.
pub fn check_all(params: &[ParamInfo], values: &[&[f64]]) -> Result<(), Error> {
    for (p, v) in params.iter().zip(values) {
        for x in v.iter() {
            p.check.apply(p.path, *x)?;
        }
    }
    Ok(())
}

/// The row named `name`, if any.
pub fn find(params: &'static [ParamInfo], name: &str) -> Option<&'static ParamInfo> {
    params.iter().find(|p| p.name == name)
}

/// Total number of components of `params` (the length of the flat value list).
pub const fn components(params: &[ParamInfo]) -> usize {
    let mut n = 0;
    let mut rest = params;
    while let [first, tail @ ..] = rest {
        n += first.len;
        rest = tail;
    }
    n
}

/// Declares a parameter set from its table.
///
/// ```ignore
/// param_set! {
///     /// Doc of the struct.
///     #[derive(Debug, Clone, Copy, PartialEq)]
///     pub struct Gains (names "", errors "gains.") {
///         /// Doc line of k.
///         k: f64 = 2.0, Positive, "1/s";
///     }
/// }
/// ```
///
/// Each row is `field: type = default, check, unit;` after its doc line; `type` is `f64` or
/// `[f64; N]` (the default then applies to every component), `check` a [`Check`] (its
/// variants are in scope). The public name of a row is `names` followed by the field, the name
/// its errors carry `errors` followed by the field. Generated: the struct (fields in table
/// order), `Default`, `PARAMS`, `validate_params` (every row, in table order), `param` and
/// `param_mut` by public name, [`ParamSet`] (the flat list of components in table order) and,
/// unless the set has an `extra { .. }` block of fields outside the table (with
/// their defaults; the caller then writes `validate`), `validate`.
#[macro_export]
macro_rules! param_set {
    (
        $(#[$meta:meta])*
        $vis:vis struct $name:ident (names $py:literal, errors $err:literal) {
            $(
                $(#[doc = $doc:literal])+
                $field:ident : $ty:ty = $default:expr, $check:expr, $unit:literal;
            )+
        }
    ) => {
        $crate::param_set! {
            $(#[$meta])*
            $vis struct $name (names $py, errors $err) {
                $( $(#[doc = $doc])+ $field : $ty = $default, $check, $unit; )+
            }
            extra {}
        }

        impl $name {
            /// Check every parameter (in table order; the error names the first bad one).
            pub fn validate(&self) -> Result<(), $crate::error::Error> {
                self.validate_params()
            }
        }
    };
    (
        $(#[$meta:meta])*
        $vis:vis struct $name:ident (names $py:literal, errors $err:literal) {
            $(
                $(#[doc = $doc:literal])+
                $field:ident : $ty:ty = $default:expr, $check:expr, $unit:literal;
            )+
        }
        extra {
            $(
                $(#[$xmeta:meta])*
                $xfield:ident : $xty:ty = $xdefault:expr;
            )*
        }
    ) => {
        $(#[$meta])*
        $vis struct $name {
            $(
                $(#[doc = $doc])+
                pub $field: $ty,
            )+
            $(
                $(#[$xmeta])*
                pub $xfield: $xty,
            )*
        }

        impl Default for $name {
            fn default() -> Self {
                Self {
                    $( $field: <$ty as $crate::params::Value>::splat($default), )+
                    $( $xfield: $xdefault, )*
                }
            }
        }

        impl $name {
            /// The table: one row per parameter, in field order.
            pub const PARAMS: &'static [$crate::params::ParamInfo] = &[
                $(
                    $crate::params::ParamInfo {
                        name: concat!($py, stringify!($field)),
                        field: stringify!($field),
                        path: concat!($err, stringify!($field)),
                        unit: $unit,
                        check: {
                            #[allow(unused_imports)]
                            use $crate::params::Check::*;
                            $check
                        },
                        default: $default,
                        len: <$ty as $crate::params::Value>::LEN,
                        doc: concat!($($doc),+),
                    },
                )+
            ];

            /// Number of components of the table (the length of its flat list of values).
            pub const COMPONENTS: usize = $crate::params::components(Self::PARAMS);

            /// Check every row of the table (in table order; the error names the first bad
            /// one).
            pub fn validate_params(&self) -> Result<(), $crate::error::Error> {
                let values: &[&[f64]] =
                    &[$( $crate::params::Value::as_slice(&self.$field), )+];
                $crate::params::check_all(Self::PARAMS, values)
            }

            /// The components of the parameter with public name `name`.
            pub fn param(&self, name: &str) -> Option<&[f64]> {
                $(
                    if name == concat!($py, stringify!($field)) {
                        return Some($crate::params::Value::as_slice(&self.$field));
                    }
                )+
                None
            }

            /// The components of the parameter with public name `name`, writable.
            pub fn param_mut(&mut self, name: &str) -> Option<&mut [f64]> {
                $(
                    if name == concat!($py, stringify!($field)) {
                        return Some($crate::params::Value::as_mut_slice(&mut self.$field));
                    }
                )+
                None
            }
        }

        impl $crate::params::ParamSet for $name {
            const TABLE: &'static [$crate::params::ParamInfo] = Self::PARAMS;

            fn values(&self, out: &mut [f64]) {
                let mut out = out.iter_mut();
                $(
                    for (v, o) in $crate::params::Value::as_slice(&self.$field)
                        .iter()
                        .zip(&mut out)
                    {
                        *o = *v;
                    }
                )+
            }

            #[inline]
            fn fold_values<A>(&self, init: A, mut f: impl FnMut(A, f64) -> A) -> A {
                let mut acc = init;
                $(
                    for v in $crate::params::Value::as_slice(&self.$field) {
                        acc = f(acc, *v);
                    }
                )+
                acc
            }

            fn set_values(&mut self, values: &[f64]) {
                let mut values = values.iter();
                $(
                    for (o, v) in $crate::params::Value::as_mut_slice(&mut self.$field)
                        .iter_mut()
                        .zip(&mut values)
                    {
                        *o = *v;
                    }
                )+
            }
        }
    };
}

/// One flag of a [`flag_table!`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FlagInfo {
    /// The public name (Python's status).
    pub name: &'static str,
    /// The bit.
    pub bit: u32,
    /// The doc line.
    pub doc: &'static str,
}

/// Declares status flags from one table: `/// doc` then `CONST = bit_index, "name";` per row.
/// Generates one `pub const CONST: u32 = 1 << bit_index` per row and `ALL: &[FlagInfo]`.
#[macro_export]
macro_rules! flag_table {
    ($( $(#[doc = $doc:literal])+ $konst:ident = $bit:literal, $name:literal; )+) => {
        $(
            $(#[doc = $doc])+
            pub const $konst: u32 = 1 << $bit;
        )+

        /// Every flag: name, bit and doc line, in bit order.
        pub const ALL: &[$crate::params::FlagInfo] = &[
            $(
                $crate::params::FlagInfo {
                    name: $name,
                    bit: $konst,
                    doc: concat!($($doc),+),
                },
            )+
        ];
    };
}

#[cfg(test)]
mod tests {
    use super::*;

    crate::param_set! {
        /// A scratch set.
        #[derive(Debug, Clone, Copy, PartialEq)]
        pub struct Scratch (names "s_", errors "scratch.") {
            /// A gain.
            k: f64 = 2.0, Positive, "1/s";
            /// A rate.
            gamma: f64 = 0.0, NonNegative, "1";
            /// A bias.
            bias: [f64; 2] = 0.5, Finite, "rad/s";
            /// An angle.
            tilt: f64 = 0.5, Open { min: 0.0, max: 1.0 }, "rad";
        }
    }

    #[test]
    fn the_table_follows_the_rows() {
        let names: std::vec::Vec<_> = Scratch::PARAMS.iter().map(|p| p.name).collect();
        assert_eq!(names, ["s_k", "s_gamma", "s_bias", "s_tilt"]);
        let p = &Scratch::PARAMS[2];
        assert_eq!(
            (p.field, p.path, p.unit, p.len),
            ("bias", "scratch.bias", "rad/s", 2)
        );
        assert_eq!(p.doc.trim(), "A bias.");
        assert_eq!(Scratch::COMPONENTS, 5);
        let d = Scratch::default();
        assert_eq!((d.k, d.gamma, d.bias, d.tilt), (2.0, 0.0, [0.5, 0.5], 0.5));
        assert_eq!(Scratch::PARAMS[3].check.max(), Some(1.0));
    }

    #[test]
    fn validation_names_the_first_bad_row() {
        assert_eq!(Scratch::default().validate(), Ok(()));
        let mut s = Scratch {
            gamma: -1.0,
            bias: [0.0, f64::NAN],
            ..Scratch::default()
        };
        assert_eq!(
            s.validate(),
            Err(Error::Negative {
                field: "scratch.gamma",
                value: -1.0
            })
        );
        s.gamma = 0.0;
        assert!(matches!(
            s.validate(),
            Err(Error::NotFinite {
                field: "scratch.bias",
                ..
            })
        ));
        s.bias = [0.0; 2];
        s.tilt = 1.0;
        assert_eq!(
            s.validate(),
            Err(Error::OutOfRange {
                field: "scratch.tilt",
                value: 1.0,
                min: 0.0,
                max: 1.0
            })
        );
    }

    #[test]
    fn positive_at_most_includes_its_bound() {
        let c = Check::PositiveAtMost { max: 1.0 };
        assert_eq!(c.apply("f", 1.0), Ok(1.0));
        assert_eq!(
            c.apply("f", 0.0),
            Err(Error::NotPositive {
                field: "f",
                value: 0.0
            })
        );
        assert_eq!(
            c.apply("f", 1.5),
            Err(Error::OutOfRange {
                field: "f",
                value: 1.5,
                min: 0.0,
                max: 1.0
            })
        );
        assert_eq!((c.min(), c.max()), (Some(0.0), Some(1.0)));
    }

    #[test]
    fn one_of_takes_exactly_the_indices_of_its_names() {
        const NAMES: &[&str] = &["a", "b", "c"];
        let c = Check::OneOf { names: NAMES };
        for (i, n) in NAMES.iter().enumerate() {
            assert_eq!(c.apply("f", i as f64), Ok(i as f64));
            assert_eq!(choice_value(NAMES, n), Some(i as f64));
            assert_eq!(choice_index(NAMES, i as f64), Some(i));
        }
        for bad in [-1.0, 0.5, 3.0, f64::NAN, f64::INFINITY] {
            assert!(matches!(
                c.apply("f", bad),
                Err(Error::NotAChoice {
                    field: "f",
                    choices: NAMES,
                    ..
                })
            ));
            assert_eq!(choice_index(NAMES, bad), None);
        }
        assert_eq!(choice_value(NAMES, "A"), None);
        assert_eq!(
            (c.min(), c.max(), c.choices()),
            (Some(0.0), Some(2.0), Some(NAMES))
        );
        assert_eq!(Check::Positive.choices(), None);
        let e = c.apply("f", 0.5).unwrap_err();
        assert_eq!(
            std::format!("{e}"),
            "f must be one of 0 ('a'), 1 ('b'), 2 ('c'), got 0.5"
        );
    }

    #[test]
    fn access_by_name_and_in_order() {
        use super::ParamSet;
        let mut s = Scratch::default();
        assert_eq!(s.param("s_k"), Some(&[2.0][..]));
        assert_eq!(s.param("k"), None);
        if let Some(v) = s.param_mut("s_bias") {
            v.copy_from_slice(&[1.0, 2.0]);
        }
        let mut flat = [0.0; 5];
        s.values(&mut flat);
        assert_eq!(flat, [2.0, 0.0, 1.0, 2.0, 0.5]);
        s.set_values(&[3.0, 4.0]);
        assert_eq!((s.k, s.gamma, s.bias), (3.0, 4.0, [1.0, 2.0]));
    }

    mod flags {
        crate::flag_table! {
            /// First.
            A = 0, "a";
            /// Third.
            C = 2, "c";
        }
    }

    #[test]
    fn flags_from_their_table() {
        assert_eq!((flags::A, flags::C), (1, 4));
        let names: std::vec::Vec<_> = flags::ALL.iter().map(|f| (f.name, f.bit)).collect();
        assert_eq!(names, [("a", 1), ("c", 4)]);
    }
}
