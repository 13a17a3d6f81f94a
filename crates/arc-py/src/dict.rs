//! The one reader of the plain dicts python/quadarc hands over (a scenario's spec and its
//! parts), after pydantic-core's SchemaDict helpers: keys checked against the known ones,
//! required items named when missing, nested dicts cast with an error naming them, and every
//! scalar read by the converters of `arrays.rs`, so that one rule holds for every key.

use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyDictMethods};

use arc_core::params::{components, find, ParamSet};

use crate::control::{put_row, set_row, table_names};
use crate::errors::ParameterError;

/// Every key of `d` is a string among `allowed`; otherwise an error naming the dict `what`.
pub fn unknown_keys(d: &Bound<'_, PyDict>, allowed: &[&str], what: &str) -> PyResult<()> {
    for k in d.keys() {
        let key: String = k
            .extract()
            .map_err(|_| PyTypeError::new_err(format!("{what} keys must be strings")))?;
        if !allowed.contains(&key.as_str()) {
            return Err(ParameterError::new_err(format!(
                "unknown key '{key}' in {what}; expected one of: {}",
                allowed.join(", ")
            )));
        }
    }
    Ok(())
}

pub fn req<'py>(d: &Bound<'py, PyDict>, key: &str, what: &str) -> PyResult<Bound<'py, PyAny>> {
    d.get_item(key)?
        .ok_or_else(|| ParameterError::new_err(format!("{what} needs '{key}'")))
}

/// `obj` as a dict, or a TypeError saying that `what` must be one.
pub fn dict<'a, 'py>(obj: &'a Bound<'py, PyAny>, what: &str) -> PyResult<&'a Bound<'py, PyDict>> {
    obj.cast::<PyDict>()
        .map_err(|_| PyTypeError::new_err(format!("{what} must be a dict")))
}

/// The dict under `key` of `d`, if present and not None; a TypeError naming `key` otherwise.
pub fn optional_dict<'py>(
    d: &Bound<'py, PyDict>,
    key: &str,
) -> PyResult<Option<Bound<'py, PyDict>>> {
    match d.get_item(key)? {
        Some(v) if !v.is_none() => v
            .cast_into::<PyDict>()
            .map(Some)
            .map_err(|_| PyTypeError::new_err(format!("{key} must be a dict or None"))),
        _ => Ok(None),
    }
}

/// Every key of `d` a parameter of `T`'s table (an error naming `what` otherwise), each value
/// written into the slot `slot` finds for its name (a choice row by the name of its choice).
pub fn read_table<T: ParamSet>(
    d: &Bound<'_, PyDict>,
    what: &str,
    target: &mut T,
    slot: for<'b> fn(&'b mut T, &str) -> Option<&'b mut [f64]>,
) -> PyResult<()> {
    unknown_keys(d, &table_names(T::TABLE), what)?;
    for (k, v) in d.iter() {
        let key: String = k.extract()?;
        if let Some(s) = slot(target, &key) {
            set_row(find(T::TABLE, &key), s, &v, &key)?;
        }
    }
    Ok(())
}

/// The defaults of `T`'s table as a dict (a scalar per scalar row, a list per array row, the
/// name of its choice per choice row).
pub fn defaults_dict<T: ParamSet>(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    let mut values = vec![0.0; components(T::TABLE)];
    T::default().values(&mut values);
    let d = PyDict::new(py);
    let mut rest = values.as_slice();
    for p in T::TABLE {
        let (row, tail) = rest.split_at(p.len.min(rest.len()));
        put_row(&d, Some(p), p.name, row)?;
        rest = tail;
    }
    Ok(d)
}
