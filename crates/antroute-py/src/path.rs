//! Bindings of `antroute_core::path`: the independent route checker, for routes that come from
//! outside the engine (a result file about to be exported).

use crate::errors::from_panic;
use crate::scenario::PyScenario;
use antroute_core::geom::Point;
use antroute_core::path;
use antroute_core::threat::ThreatField;
use pyo3::prelude::*;
use std::panic::{AssertUnwindSafe, catch_unwind};

/// The checker's metrics of a route (waypoints in cell units) as JSON: the `RouteMetrics` keys,
/// `violations` (which leg breaks which constraint, by how much) and `feasible`.
#[pyfunction]
pub fn check_route(
    py: Python<'_>,
    scenario: &PyScenario,
    waypoints: Vec<(f64, f64)>,
) -> PyResult<String> {
    let route: Vec<Point> = waypoints.iter().map(|&(x, y)| Point::new(x, y)).collect();
    let inner = &scenario.inner;
    py.detach(|| {
        catch_unwind(AssertUnwindSafe(|| {
            let metrics = path::evaluate(inner, &ThreatField::new(inner), &route);
            let mut json = serde_json::to_value(&metrics).expect("metrics serialise");
            json["feasible"] = metrics.feasible().into();
            json.to_string()
        }))
    })
    .map_err(from_panic)
}
