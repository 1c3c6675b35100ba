//! The one mapping from the engine's error enum to the Python exception tree.

use antroute_core::Error;
use antroute_core::error::Location;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::types::PyAnyMethods;
use pyo3::{PyErr, Python, create_exception};

create_exception!(
    antroute,
    ScenarioError,
    PyValueError,
    "The scenario file or value is malformed or describes an impossible problem."
);
create_exception!(
    antroute,
    ParameterError,
    PyValueError,
    "A planner parameter is unknown or outside its range."
);
create_exception!(
    antroute,
    LimitError,
    PyValueError,
    "A request exceeds a documented size limit."
);
create_exception!(
    antroute,
    InternalError,
    PyRuntimeError,
    "The engine broke one of its own guarantees; please report it."
);

/// Converts an engine error into the matching Python exception, with the place of the problem
/// as attributes: `path` (the file or preset, or None), `line` (1-based, or None) and `field` (the
/// key path, e.g. `radar[2].radius`, or None).
pub fn to_py(err: Error) -> PyErr {
    let message = err.to_string();
    let (py_err, location) = match err {
        Error::Scenario { location, .. } => (ScenarioError::new_err(message), Some(location)),
        Error::Parameter { field, .. } => (
            ParameterError::new_err(message),
            Some(Location {
                source: String::new(),
                field,
                line: None,
            }),
        ),
        Error::Limit { location, .. } => (LimitError::new_err(message), Some(location)),
        Error::Internal(_) => (InternalError::new_err(message), None),
    };
    let location = location.unwrap_or(Location {
        source: String::new(),
        field: String::new(),
        line: None,
    });
    let non_empty = |s: String| (!s.is_empty()).then_some(s);
    Python::attach(|py| {
        let value = py_err.value(py);
        // setting an attribute on a fresh exception instance cannot fail short of memory
        let _ = value.setattr("path", non_empty(location.source));
        let _ = value.setattr("line", location.line);
        let _ = value.setattr("field", non_empty(location.field));
    });
    py_err
}

/// Converts a panic caught at the boundary into an `InternalError`.
pub fn from_panic(payload: Box<dyn std::any::Any + Send>) -> PyErr {
    let what = payload
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic".to_string());
    InternalError::new_err(format!("internal error: the engine panicked: {what}"))
}
