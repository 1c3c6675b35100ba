//! The one mapping from the engine's error enum to the Python exception tree.

use antroute_core::Error;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::{PyErr, create_exception};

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

/// Converts an engine error into the matching Python exception.
pub fn to_py(err: Error) -> PyErr {
    let message = err.to_string();
    match err {
        Error::Scenario { .. } => ScenarioError::new_err(message),
        Error::Parameter { .. } => ParameterError::new_err(message),
        Error::Limit { .. } => LimitError::new_err(message),
        Error::Internal(_) => InternalError::new_err(message),
    }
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
