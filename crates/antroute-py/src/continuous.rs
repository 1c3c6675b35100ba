//! Bindings of `antroute_core::continuous`: the flyable trajectory of a route and the waypoints
//! that fly it within a deviation bound.

use crate::errors::{from_panic, to_py};
use crate::scenario::PyScenario;
use antroute_core::continuous;
use antroute_core::geom::Point;
use pyo3::prelude::*;
use std::panic::{AssertUnwindSafe, catch_unwind};

/// The trajectory of a route (waypoints in cell units) and its flight waypoints, none farther
/// than `max_deviation_cells` outside an arc, as JSON `{"trajectory": ..., "waypoints": [...]}`.
#[pyfunction]
pub fn trajectory_waypoints<'py>(
    py: Python<'py>,
    scenario: &PyScenario,
    waypoints: Vec<(f64, f64)>,
    max_deviation_cells: f64,
) -> PyResult<Bound<'py, PyAny>> {
    let route: Vec<Point> = waypoints.iter().map(|&(x, y)| Point::new(x, y)).collect();
    if route.len() < 2 || !route.iter().all(|p| p.x.is_finite() && p.y.is_finite()) {
        return Err(to_py(antroute_core::Error::Parameter {
            field: "waypoints".to_string(),
            message: "a route needs at least 2 waypoints of finite coordinates".to_string(),
        }));
    }
    // the trajectory is sampled along the route: a route far off the map would never end
    if let Some(i) = route
        .iter()
        .position(|p| !scenario.inner.map.contains_point(*p))
    {
        return Err(to_py(antroute_core::Error::Parameter {
            field: format!("waypoints[{i}]"),
            message: "lies off the map; a trajectory is computed only for a route on the map"
                .to_string(),
        }));
    }
    let outcome = py.detach(|| {
        catch_unwind(AssertUnwindSafe(|| {
            // the world is made within the set-up limits (refused when too large); nothing here
            // gives up early
            let world = scenario
                .world_within(&|| false)?
                .expect("a set-up that never gives up returns a world");
            let t = continuous::trajectory(&world, &route);
            t.flight_points(&world, max_deviation_cells)
                .map(|points| serde_json::json!({"trajectory": t, "waypoints": points}))
        }))
    });
    let json = outcome.map_err(from_panic)?.map_err(|e| scenario.told(e))?;
    crate::pyobject::to_object(py, &json)
}
