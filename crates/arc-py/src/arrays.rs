//! numpy in, numpy out: shape- and dtype-checked conversion of Python inputs.
//!
//! float64 arrays take the fast path; other real numeric arrays and nested lists are converted
//! with numpy.asarray; anything else (str, object, complex, bool) is a TypeError.

use numpy::{PyArrayDyn, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::PyAnyMethods;

use crate::errors::ShapeError;

/// A float64 array view of `obj`, converting real numeric input; `name` is the argument.
fn as_f64_array<'py>(obj: &Bound<'py, PyAny>, name: &str) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    if let Ok(a) = obj.cast::<PyArrayDyn<f64>>() {
        return Ok(a.clone());
    }
    let np = obj.py().import("numpy")?;
    let arr = np.call_method1("asarray", (obj,)).map_err(|_| {
        PyTypeError::new_err(format!(
            "{name} must be a float64 array (or a sequence of numbers)"
        ))
    })?;
    let kind: String = arr.getattr("dtype")?.getattr("kind")?.extract()?;
    if !matches!(kind.as_str(), "f" | "i" | "u") {
        let dtype = arr.getattr("dtype")?.str()?.to_string();
        return Err(PyTypeError::new_err(format!(
            "{name} must be a float64 array of real numbers, got dtype {dtype}"
        )));
    }
    let arr = arr.call_method1("astype", (np.getattr("float64")?,))?;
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
    let a = as_f64_array(obj, name)?;
    if a.shape() != [N] {
        return Err(ShapeError::new_err(format!(
            "{name} must have shape ({N},), got {}",
            shape_str(a.shape())
        )));
    }
    let ro = a.readonly();
    let v = ro.as_array();
    let mut out = [0.0; N];
    for (o, x) in out.iter_mut().zip(v.iter()) {
        *o = *x;
    }
    Ok(out)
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
    let ro = a.readonly();
    let v = ro.as_array();
    Ok(v.outer_iter()
        .map(|row| {
            let mut r = [0.0; C];
            for (o, x) in r.iter_mut().zip(row.iter()) {
                *o = *x;
            }
            r
        })
        .collect())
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
    let flat: Vec<f64> = rows.into_iter().flatten().collect();
    let arr = numpy::ndarray::Array2::from_shape_vec((n, C), flat)
        .map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(e.to_string()))?;
    Ok(numpy::IntoPyArray::into_pyarray(arr, py))
}
