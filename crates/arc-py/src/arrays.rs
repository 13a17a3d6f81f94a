//! numpy in, numpy out: shape- and dtype-checked conversion of Python inputs, and the scalar
//! arguments (numbers, integers, flags) with errors that name the argument.
//!
//! float64 arrays take the fast path; other real numeric arrays and nested lists are converted
//! with numpy.asarray; anything else (str, object, complex, bool) is a TypeError. An array too
//! large to copy or to answer (e.g. a broadcast view of 10¹² rows) is a ShapeError, never an
//! abort on a failed allocation.
//!
//! Scalars: a real number is an int or a float (numpy scalars and 0-d arrays included, and
//! anything with `__float__` such as Fraction or Decimal); bool, str, bytes, complex, None,
//! arrays of one or more dimensions and other objects are TypeErrors naming the argument; an int
//! too large for a float is a ParameterError. An exception other than a TypeError, ValueError or
//! ArithmeticError raised by the object's own `__float__` or `__index__` (KeyboardInterrupt
//! above all) propagates unchanged. pyo3's own conversion errors name the argument only
//! in a note ("while processing 'mass'"), hence these converters, used with
//! `#[pyo3(from_py_with = ...)]` through the `arg_*` functions below.

use numpy::{PyArrayDyn, PyArrayMethods, PyUntypedArray, PyUntypedArrayMethods};
use pyo3::exceptions::{
    PyArithmeticError, PyAttributeError, PyMemoryError, PyTypeError, PyValueError,
};
use pyo3::prelude::*;
use pyo3::types::{PyAnyMethods, PyBytes, PyComplex, PyInt, PyString};

use crate::errors::{ParameterError, ShapeError};

/// The Python type name of `obj`, for messages.
pub fn type_name(obj: &Bound<'_, PyAny>) -> String {
    obj.get_type()
        .name()
        .map(|n| n.to_string())
        .unwrap_or_else(|_| "?".to_string())
}

/// Python's bool or numpy's bool_ (which is not a subclass of bool).
fn is_bool(obj: &Bound<'_, PyAny>) -> bool {
    matches!(type_name(obj).as_str(), "bool" | "bool_")
}

/// Python's complex or any numpy complex scalar.
fn is_complex(obj: &Bound<'_, PyAny>) -> bool {
    obj.is_instance_of::<PyComplex>()
        || obj
            .py()
            .import("numpy")
            .and_then(|np| np.getattr("complexfloating"))
            .and_then(|t| obj.is_instance(&t))
            .unwrap_or(false)
}

/// Whether `e`, raised while converting a value, says that the value does not convert (a
/// TypeError, ValueError or ArithmeticError such as OverflowError). Anything else raised by a
/// user's `__float__` or `__index__` (KeyboardInterrupt, MemoryError, SystemExit, ...) is the
/// caller's to see and is re-raised as it is.
fn conversion_failure(py: Python<'_>, e: &PyErr) -> bool {
    e.is_instance_of::<PyTypeError>(py)
        || e.is_instance_of::<PyValueError>(py)
        || e.is_instance_of::<PyArithmeticError>(py)
}

/// A real number from `obj` (see the module's doc); errors name `name`.
pub fn real(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<f64> {
    let not_real = || {
        PyTypeError::new_err(format!(
            "{name} must be a real number, got {}",
            type_name(obj)
        ))
    };
    if is_bool(obj)
        || is_complex(obj)
        || obj.is_instance_of::<PyString>()
        || obj.is_instance_of::<PyBytes>()
    {
        return Err(not_real());
    }
    if let Ok(a) = obj.cast::<PyUntypedArray>() {
        if a.ndim() != 0 {
            return Err(PyTypeError::new_err(format!(
                "{name} must be a real number, got an array of shape {}",
                shape_str(a.shape())
            )));
        }
        let kind: String = a.dtype().getattr("kind")?.extract()?;
        if !matches!(kind.as_str(), "f" | "i" | "u") {
            return Err(PyTypeError::new_err(format!(
                "{name} must be a real number, got a 0-d array of dtype {}",
                a.dtype().str()?
            )));
        }
    }
    match obj.extract::<f64>() {
        Ok(v) => Ok(v),
        Err(e) if !conversion_failure(obj.py(), &e) => Err(e),
        Err(_) if obj.is_instance_of::<PyInt>() => Err(ParameterError::new_err(format!(
            "{name} must be a finite number, got an integer too large for a float"
        ))),
        Err(_) => Err(not_real()),
    }
}

/// An integer in [lo, hi] from `obj` (int or numpy integer; not bool, not float); a TypeError
/// or ParameterError naming `name`.
pub fn integer(obj: &Bound<'_, PyAny>, name: &str, lo: i64, hi: i64) -> PyResult<i64> {
    let range = || {
        ParameterError::new_err(format!(
            "{name} must be an integer in [{lo}, {hi}], got {}",
            obj.repr().map(|r| r.to_string()).unwrap_or_default()
        ))
    };
    if is_bool(obj) || obj.cast::<PyUntypedArray>().is_ok_and(|a| a.ndim() != 0) {
        return Err(PyTypeError::new_err(format!(
            "{name} must be an integer, got {}",
            type_name(obj)
        )));
    }
    // __index__: Python ints and numpy integers, not floats.
    let index = obj.call_method0("__index__").map_err(|e| {
        if conversion_failure(obj.py(), &e) || e.is_instance_of::<PyAttributeError>(obj.py()) {
            PyTypeError::new_err(format!("{name} must be an integer, got {}", type_name(obj)))
        } else {
            e
        }
    })?;
    let v: i64 = index.extract().map_err(|_| range())?;
    if v < lo || v > hi {
        return Err(range());
    }
    Ok(v)
}

/// A str from `obj`; a TypeError naming `name`.
pub fn string(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<String> {
    obj.extract::<String>().map_err(|_| {
        PyTypeError::new_err(format!("{name} must be a string, got {}", type_name(obj)))
    })
}

/// A bool from `obj` (Python's bool or numpy's bool_ only); a TypeError naming `name`.
pub fn boolean(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<bool> {
    if !is_bool(obj) {
        return Err(PyTypeError::new_err(format!(
            "{name} must be a bool, got {}",
            type_name(obj)
        )));
    }
    obj.is_truthy()
}

/// Converters for `#[pyo3(from_py_with = ...)]`: one function per argument name, since a
/// converter is a plain `fn(&Bound<PyAny>) -> PyResult<T>`.
macro_rules! real_args {
    ($($f:ident, $opt:ident => $name:literal;)*) => {$(
        #[doc = concat!("The real number `", $name, "`.")]
        #[allow(dead_code)]
        pub fn $f(obj: &Bound<'_, PyAny>) -> PyResult<f64> {
            real(obj, $name)
        }
        #[doc = concat!("The real number `", $name, "`, or None.")]
        #[allow(dead_code)]
        pub fn $opt(obj: &Bound<'_, PyAny>) -> PyResult<Option<f64>> {
            if obj.is_none() {
                Ok(None)
            } else {
                real(obj, $name).map(Some)
            }
        }
    )*};
}

real_args! {
    arg_mass, opt_mass => "mass";
    arg_ct, opt_ct => "ct";
    arg_cq, opt_cq => "cq";
    arg_arm, opt_arm => "arm";
    arg_g, opt_g => "g";
    arg_dt, opt_dt => "dt";
    arg_rotor_radius, opt_rotor_radius => "rotor_radius";
    arg_rotor_height, opt_rotor_height => "rotor_height";
}

/// `substeps`: an integer in [1, 2³² − 1].
pub fn arg_substeps(obj: &Bound<'_, PyAny>) -> PyResult<u32> {
    let n = integer(obj, "substeps", 1, i64::from(u32::MAX))?;
    u32::try_from(n).map_err(|_| ParameterError::new_err("substeps out of range"))
}

/// `ground`: a bool.
pub fn arg_ground(obj: &Bound<'_, PyAny>) -> PyResult<bool> {
    boolean(obj, "ground")
}

fn too_large(name: &str, rows: usize, cols: usize) -> PyErr {
    ShapeError::new_err(format!(
        "{name} is too large: {rows} rows of {cols} would not fit in memory"
    ))
}

/// An empty Vec with room for `n` items, or a ShapeError naming `name` (never an abort).
pub fn room_for<T>(n: usize, name: &str, cols: usize) -> PyResult<Vec<T>> {
    let mut v = Vec::new();
    v.try_reserve_exact(n)
        .map_err(|_| too_large(name, n, cols))?;
    Ok(v)
}

/// A float64 array view of `obj`, converting real numeric input; `name` is the argument.
fn as_f64_array<'py>(obj: &Bound<'py, PyAny>, name: &str) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    if let Ok(a) = obj.cast::<PyArrayDyn<f64>>() {
        return Ok(a.clone());
    }
    if obj.is_instance_of::<PyString>() || obj.is_instance_of::<PyBytes>() {
        return Err(PyTypeError::new_err(format!(
            "{name} must be a float64 array (or a sequence of numbers), got {}",
            type_name(obj)
        )));
    }
    let py = obj.py();
    let np = py.import("numpy")?;
    let arr = np.call_method1("asarray", (obj,)).map_err(|e| {
        if e.is_instance_of::<PyMemoryError>(py) {
            ShapeError::new_err(format!("{name} is too large to convert to an array"))
        } else {
            PyTypeError::new_err(format!(
                "{name} must be a float64 array (or a sequence of numbers), got {}",
                type_name(obj)
            ))
        }
    })?;
    let dtype = arr.getattr("dtype")?;
    let kind: String = dtype.getattr("kind")?.extract()?;
    if !matches!(kind.as_str(), "f" | "i" | "u") {
        let got = if obj.cast::<PyUntypedArray>().is_ok() || kind != "O" {
            format!("dtype {}", dtype.str()?)
        } else {
            type_name(obj)
        };
        return Err(PyTypeError::new_err(format!(
            "{name} must be a float64 array of real numbers, got {got}"
        )));
    }
    let arr = arr
        .call_method1("astype", (np.getattr("float64")?,))
        .map_err(|e| {
            if e.is_instance_of::<PyMemoryError>(py) {
                ShapeError::new_err(format!(
                    "{name} is too large: its float64 copy would not fit in memory"
                ))
            } else {
                e
            }
        })?;
    Ok(arr.cast_into::<PyArrayDyn<f64>>()?)
}

fn shape_str(shape: &[usize]) -> String {
    match shape {
        [n] => format!("({n},)"),
        _ => format!(
            "({})",
            shape
                .iter()
                .map(|s| s.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}

/// A length-N vector from `obj`, or ShapeError naming `name` and "(N,)".
pub fn vector<const N: usize>(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<[f64; N]> {
    let mut out = [0.0; N];
    vector_into(obj, name, &mut out)?;
    Ok(out)
}

/// A vector of `out.len()` components from `obj` into `out`, or ShapeError naming `name` and
/// "(N,)".
pub fn vector_into(obj: &Bound<'_, PyAny>, name: &str, out: &mut [f64]) -> PyResult<()> {
    let a = as_f64_array(obj, name)?;
    let n = out.len();
    if a.shape() != [n] {
        return Err(ShapeError::new_err(format!(
            "{name} must have shape ({n},), got {}",
            shape_str(a.shape())
        )));
    }
    let ro = a.readonly();
    let v = ro.as_array();
    for (o, x) in out.iter_mut().zip(v.iter()) {
        *o = *x;
    }
    Ok(())
}

/// An (n, C) matrix from `obj` as rows, or ShapeError naming `name` and "(n, C)".
pub fn rows<const C: usize>(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Vec<[f64; C]>> {
    let a = as_f64_array(obj, name)?;
    let shape = a.shape();
    if shape.len() != 2 || shape.get(1) != Some(&C) {
        return Err(ShapeError::new_err(format!(
            "{name} must have shape (n, {C}), got {}",
            shape_str(shape)
        )));
    }
    let n = shape.first().copied().unwrap_or(0);
    let ro = a.readonly();
    let v = ro.as_array();
    let mut out = room_for(n, name, C)?;
    out.extend(v.outer_iter().map(|row| {
        let mut r = [0.0; C];
        for (o, x) in r.iter_mut().zip(row.iter()) {
            *o = *x;
        }
        r
    }));
    Ok(out)
}

/// An (R, C) matrix from `obj` as R rows, or ShapeError naming `name` and "(R, C)" followed by
/// `hint` (what the rows and columns mean).
pub fn fixed_rows<const R: usize, const C: usize>(
    obj: &Bound<'_, PyAny>,
    name: &str,
    hint: &str,
) -> PyResult<[[f64; C]; R]> {
    let a = as_f64_array(obj, name)?;
    if a.shape() != [R, C] {
        return Err(ShapeError::new_err(format!(
            "{name} must have shape ({R}, {C}){hint}, got {}",
            shape_str(a.shape())
        )));
    }
    let ro = a.readonly();
    let v = ro.as_array();
    let mut out = [[0.0; C]; R];
    for (o, row) in out.iter_mut().zip(v.outer_iter()) {
        for (x, y) in o.iter_mut().zip(row.iter()) {
            *x = *y;
        }
    }
    Ok(out)
}

/// Either one length-C vector or an (n, C) matrix; returns the rows and whether it was 2-D.
pub fn vector_or_rows<const C: usize>(
    obj: &Bound<'_, PyAny>,
    name: &str,
) -> PyResult<(Vec<[f64; C]>, bool)> {
    let a = as_f64_array(obj, name)?;
    if a.ndim() == 1 {
        Ok((vec![vector::<C>(a.as_any(), name)?], false))
    } else if a.ndim() == 2 {
        Ok((rows::<C>(a.as_any(), name)?, true))
    } else {
        Err(ShapeError::new_err(format!(
            "{name} must have shape ({C},) or (n, {C}), got {}",
            shape_str(a.shape())
        )))
    }
}

/// A (3, 3) matrix from `obj`; a length-3 vector is taken as the diagonal.
pub fn matrix3(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<nalgebra::Matrix3<f64>> {
    let a = as_f64_array(obj, name)?;
    match a.shape() {
        [3] => Ok(nalgebra::Matrix3::from_diagonal(&nalgebra::Vector3::from(
            vector::<3>(a.as_any(), name)?,
        ))),
        [3, 3] => {
            let r = rows::<3>(a.as_any(), name)?;
            let mut m = nalgebra::Matrix3::zeros();
            for (i, row) in r.iter().enumerate() {
                for (j, v) in row.iter().enumerate() {
                    m[(i, j)] = *v;
                }
            }
            Ok(m)
        }
        s => Err(ShapeError::new_err(format!(
            "{name} must have shape (3, 3) (or (3,) for a diagonal), got {}",
            shape_str(s)
        ))),
    }
}

/// Rows of fixed width as a (n, C) float64 numpy array (moved, not copied).
pub fn to_numpy_rows<'py, const C: usize>(
    py: Python<'py>,
    rows: Vec<[f64; C]>,
) -> PyResult<Bound<'py, numpy::PyArray2<f64>>> {
    let n = rows.len();
    let mut flat: Vec<f64> = Vec::new();
    flat.try_reserve_exact(n.saturating_mul(C))
        .map_err(|_| too_large("the result", n, C))?;
    flat.extend(rows.into_iter().flatten());
    let arr = numpy::ndarray::Array2::from_shape_vec((n, C), flat)
        .map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(e.to_string()))?;
    Ok(numpy::IntoPyArray::into_pyarray(arr, py))
}
