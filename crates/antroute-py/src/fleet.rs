//! Bindings of `antroute_core::fleet`: a fleet's plan, released from the GIL, its result as
//! Python objects.

use crate::errors::from_panic;
use crate::planner::{PyObserver, parse_parameters};
use crate::scenario::PyScenario;
use antroute_core::fleet;
use pyo3::prelude::*;
use std::panic::{AssertUnwindSafe, catch_unwind};

/// Plans the fleet of `scenario` (a scenario without `[[member]]` is a fleet of one) with
/// `planner`, a fleet planner or a one-UAV planner for each member alone: the fleet's result as
/// a dict (the fleet's figures and `members`, today's results).
#[pyfunction]
#[pyo3(signature = (scenario, planner, parameters_json, seed, progress = None, certify = false))]
pub fn plan_fleet<'py>(
    py: Python<'py>,
    scenario: &PyScenario,
    planner: &str,
    parameters_json: &str,
    seed: u64,
    progress: Option<Py<PyAny>>,
    certify: bool,
) -> PyResult<Bound<'py, PyAny>> {
    let params = parse_parameters(parameters_json)?;
    let mut observer = PyObserver::progress_only(progress);
    let outcome = py.detach(|| {
        catch_unwind(AssertUnwindSafe(|| {
            fleet::plan::plan(
                &scenario.inner,
                planner,
                &params,
                seed,
                &mut observer,
                certify,
            )
        }))
    });
    if let Some(err) = observer.take_error() {
        return Err(err);
    }
    let result = outcome.map_err(from_panic)?.map_err(|e| scenario.told(e))?;
    crate::pyobject::to_object(py, &result)
}

/// The fleet planners as (name, summary): `_core.FLEET_PLANNERS` lists their names.
pub fn fleet_planners() -> Vec<(&'static str, &'static str)> {
    fleet::plan::FLEET_PLANNERS.to_vec()
}

/// The fleet checker (`fleet::check::check`) on routes from outside the engine (a fleet's result
/// file about to be exported): each route as (name, points in km [x, y, z], the time at each, s),
/// the separation asked, km, and the arrival window, s. Its figures as a dict
/// (`min_separation_km`, `at`, `separation_violations`, `arrival_spread_s`,
/// `arrival_violations`).
#[pyfunction]
#[pyo3(signature = (routes, separation_km, arrival_window_s = None))]
pub fn check_fleet<'py>(
    py: Python<'py>,
    routes: Vec<(String, Vec<[f64; 3]>, Vec<f64>)>,
    separation_km: f64,
    arrival_window_s: Option<f64>,
) -> PyResult<Bound<'py, PyAny>> {
    let checked = py.detach(|| {
        catch_unwind(AssertUnwindSafe(|| {
            let timed: Vec<fleet::check::TimedRoute> = routes
                .iter()
                .map(|(name, points_km, times_s)| fleet::check::TimedRoute {
                    name,
                    points_km,
                    times_s,
                })
                .collect();
            fleet::check::check(&timed, separation_km, arrival_window_s)
        }))
    });
    let figures = checked.map_err(from_panic)?.map_err(crate::errors::to_py)?;
    crate::pyobject::to_object(py, &figures)
}
