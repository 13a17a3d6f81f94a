//! The one place where arc-core's error enum becomes a Python exception.
//!
//! ParameterError and ShapeError subclass ValueError so that users can catch the built-in;
//! wrong dtypes are plain TypeErrors.

use pyo3::create_exception;
use pyo3::exceptions::PyValueError;
use pyo3::PyErr;

create_exception!(
    quadarc,
    ParameterError,
    PyValueError,
    "A physical parameter, gain, command or input value is invalid (non-finite, out of range, bounds out of order); the message names the field and the value."
);
create_exception!(
    quadarc,
    ShapeError,
    PyValueError,
    "An array has the wrong shape; the message names the argument and the expected shape."
);

/// arc-core's error as a ParameterError, its message prefixed by the Python argument name
/// when that adds information.
pub fn param(e: arc_core::Error) -> PyErr {
    ParameterError::new_err(e.to_string())
}

/// Like [`param`], with a context such as "w_sequence[17]".
pub fn param_at(context: &str, e: arc_core::Error) -> PyErr {
    ParameterError::new_err(format!("{context}: {e}"))
}
