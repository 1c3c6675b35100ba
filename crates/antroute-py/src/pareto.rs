//! Binding of `antroute_core::planner::pareto_report`: the exact front of (length, detection)
//! routes, released from the GIL, as Python objects.

use crate::errors::from_panic;
use crate::planner::PyObserver;
use crate::planner::parse_parameters;
use crate::scenario::PyScenario;
use antroute_core::planner::aco::AcoParams;
use antroute_core::planner::pareto_report;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use std::panic::{AssertUnwindSafe, catch_unwind};

/// The front of `scenario` (radar areas open, as in risk mode), routes at most
/// `max_length_km` long (None: any): the exact one (`planner` "optimal"), or the colonies' front
/// (`planner` "aco", with `parameters_json` and `seed`, and with `exact` the exact front's
/// hypervolume beside it), ended at `time_limit_s` when given (the exact front; the colony has
/// its own `time_limit_s` parameter). The report as a dict (`front`, `knee`, `labels`, `forbid_route`,
/// `hypervolume`, ...), each point measured by the independent checker. `progress` is called as
/// a plan's is, and Ctrl-C stops the search.
#[pyfunction]
#[pyo3(signature = (scenario, max_length_km = None, progress = None, planner = "optimal", parameters_json = "{}", seed = 0, exact = true, time_limit_s = None))]
#[allow(clippy::too_many_arguments)]
pub fn pareto<'py>(
    py: Python<'py>,
    scenario: &PyScenario,
    max_length_km: Option<f64>,
    progress: Option<Py<PyAny>>,
    planner: &str,
    parameters_json: &str,
    seed: u64,
    exact: bool,
    time_limit_s: Option<f64>,
) -> PyResult<Bound<'py, PyAny>> {
    if let Some(t) = time_limit_s
        && !(t.is_finite() && t > 0.0)
    {
        return Err(PyValueError::new_err(format!(
            "parameter `time_limit_s`: must be a positive number of seconds, got {t}"
        )));
    }
    let deadline = antroute_core::executor::deadline(std::time::Instant::now(), time_limit_s);
    let parameters = parse_parameters(parameters_json)?;
    let colony = match planner {
        "optimal" => None,
        "aco" => Some(AcoParams::from_json(&parameters).map_err(|e| scenario.told(e))?),
        other => {
            return Err(PyValueError::new_err(format!(
                "parameter `planner`: the front is made by `optimal` (exact) or `aco` (the \
                 colonies'), got `{other}`"
            )));
        }
    };
    let mut observer = PyObserver::progress_only(progress);
    let outcome = py.detach(|| {
        catch_unwind(AssertUnwindSafe(|| {
            let world = scenario
                .world_within(&|| false)?
                .expect("a world made without a give-up");
            match &colony {
                None => {
                    pareto_report::report_within(&world, max_length_km, deadline, &mut observer)
                }
                Some(params) => pareto_report::colony_report(
                    &world,
                    params,
                    seed,
                    max_length_km,
                    exact,
                    &mut observer,
                ),
            }
        }))
    });
    if let Some(err) = observer.take_error() {
        return Err(err);
    }
    let result = outcome.map_err(from_panic)?.map_err(|e| scenario.told(e))?;
    crate::pyobject::to_object(py, &result)
}
