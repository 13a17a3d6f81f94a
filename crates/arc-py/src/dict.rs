//! The one reader of the plain dicts python/quadarc hands over (a scenario's spec and its
//! parts), after pydantic-core's SchemaDict helpers: keys checked against the known ones,
//! required items named when missing, nested dicts cast with an error naming them, and every
//! scalar read by the converters of `arrays.rs`, so that one rule holds for every key.

use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyDictMethods};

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
