//! Binding of `antroute_core::planner::pareto_report`: the exact front of (length, detection)
//! routes, released from the GIL, as Python objects.

use crate::errors::from_panic;
use crate::planner::PyObserver;
use crate::scenario::PyScenario;
use antroute_core::planner::pareto_report;
use pyo3::prelude::*;
use std::panic::{AssertUnwindSafe, catch_unwind};

/// The exact front of `scenario` (radar areas open, as in risk mode), routes at most
/// `max_length_km` long (None: any): the report as a dict (`front`, `knee`, `labels`,
/// `forbid_route`, ...), each point measured by the independent checker. `progress` is called
/// as a plan's is, and Ctrl-C stops the search.
#[pyfunction]
#[pyo3(signature = (scenario, max_length_km = None, progress = None))]
pub fn pareto<'py>(
    py: Python<'py>,
    scenario: &PyScenario,
    max_length_km: Option<f64>,
    progress: Option<Py<PyAny>>,
) -> PyResult<Bound<'py, PyAny>> {
    let mut observer = PyObserver::progress_only(progress);
    let outcome = py.detach(|| {
        catch_unwind(AssertUnwindSafe(|| {
            let world = scenario
                .world_within(&|| false)?
                .expect("a world made without a give-up");
            pareto_report::report(&world, max_length_km, &mut observer)
        }))
    });
    if let Some(err) = observer.take_error() {
        return Err(err);
    }
    let result = outcome.map_err(from_panic)?.map_err(|e| scenario.told(e))?;
    crate::pyobject::to_object(py, &result)
}
