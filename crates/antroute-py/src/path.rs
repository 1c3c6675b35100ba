//! Bindings of `antroute_core::path` and of the 3D checker (`space3d::measure`): the independent
//! route checkers, for routes that come from outside the engine (a result file about to be
//! exported).

use crate::errors::from_panic;
use crate::scenario::PyScenario;
use antroute_core::geom::Point;
use antroute_core::path::{self, Constraint};
use antroute_core::space3d::{self, Setup3d};
use antroute_core::threat::ThreatField;
use antroute_core::{Error, Result};
use pyo3::prelude::*;
use std::panic::{AssertUnwindSafe, catch_unwind};

fn parameter_error(message: String) -> Error {
    Error::Parameter {
        field: "altitudes_m".into(),
        message,
    }
}

/// The checker's metrics of a route (waypoints in cell units) as JSON: the `RouteMetrics` keys,
/// `violations` (which leg breaks which constraint, by how much) and `feasible`. On a scenario
/// with `[terrain]` the route's `altitudes_m` (m AMSL, one per waypoint) are required and the
/// 3D checker measures it too: the JSON then also has the 3D result's keys (`altitudes_m`,
/// `agl_m`, `min_agl_m`, `mean_agl_m`, `masked_crossings`, `clearance_violations`,
/// `climb_violations`, `ceiling_violations`), `length_km`, `threat_violations` and `exposure`
/// are the 3D ones, and the 2D radar circles are no constraint.
#[pyfunction]
#[pyo3(signature = (scenario, waypoints, altitudes_m = None))]
pub fn check_route<'py>(
    py: Python<'py>,
    scenario: &PyScenario,
    waypoints: Vec<(f64, f64)>,
    altitudes_m: Option<Vec<f64>>,
) -> PyResult<Bound<'py, PyAny>> {
    let route: Vec<Point> = waypoints.iter().map(|&(x, y)| Point::new(x, y)).collect();
    let inner = &scenario.inner;
    let measured = py.detach(|| {
        catch_unwind(AssertUnwindSafe(|| -> Result<serde_json::Value> {
            let threats = ThreatField::new(inner);
            let Some(setup) = Setup3d::from_scenario(inner)? else {
                if altitudes_m.is_some() {
                    return Err(parameter_error(format!(
                        "scenario `{}` has no [terrain]: its routes have no altitudes",
                        inner.name
                    )));
                }
                let metrics = path::evaluate(inner, &threats, &route);
                let mut json = serde_json::to_value(&metrics).expect("metrics serialise");
                json["feasible"] = metrics.feasible().into();
                return Ok(json);
            };
            let Some(altitudes) = altitudes_m else {
                return Err(parameter_error(format!(
                    "scenario `{}` has [terrain]: a route over it needs its altitudes_m, one \
                         per waypoint",
                    inner.name
                )));
            };
            if altitudes.len() != route.len() || altitudes.iter().any(|z| !z.is_finite()) {
                return Err(parameter_error(format!(
                    "must be {} finite altitudes (one per waypoint), got {} values",
                    route.len(),
                    altitudes.len()
                )));
            }
            let v = space3d::measure(inner, &threats, &setup, &route, &altitudes)?;
            let (m, c) = (&v.metrics, &v.check);
            let mut json = serde_json::to_value(m).expect("metrics serialise");
            let mut violations: Vec<serde_json::Value> = m
                .violations
                .iter()
                .filter(|x| x.constraint != Constraint::Radar)
                .map(|x| serde_json::to_value(x).expect("violations serialise"))
                .collect();
            let p = &setup.params;
            for (constraint, count, what) in [
                (
                    "clearance",
                    c.clearance_violations,
                    format!(
                        "below min_clearance_m ({} m above the ground)",
                        p.min_clearance_m
                    ),
                ),
                (
                    "climb",
                    c.climb_violations,
                    format!(
                        "steeper than climb_angle_deg ({} degrees)",
                        p.climb_angle_deg
                    ),
                ),
                ("ceiling", c.ceiling_violations, "above the ceiling".into()),
                (
                    "radar",
                    c.threat_violations,
                    "inside a radar's area where the radar sees them".into(),
                ),
            ] {
                if count > 0 {
                    violations.push(serde_json::json!({
                        "constraint": constraint,
                        "leg": null, "waypoint": null, "index": null,
                        "amount": count,
                        "message": format!("{count} legs fly {what}"),
                    }));
                }
            }
            json["violations"] = violations.into();
            json["length_km"] = c.length_km.into();
            json["threat_violations"] = c.threat_violations.into();
            json["exposure"] = c.exposure.into();
            for (key, value) in [
                ("detection", c.detection.into()),
                (
                    "detection_by_radar",
                    serde_json::json!(c.detection_by_radar),
                ),
                ("detection_scans", serde_json::json!(c.detection_scans)),
                ("altitudes_m", serde_json::json!(c.altitudes_m)),
                ("agl_m", serde_json::json!(c.agl_m)),
                ("min_agl_m", c.min_agl_m.into()),
                ("mean_agl_m", c.mean_agl_m.into()),
                ("masked_crossings", c.masked_crossings.into()),
                ("clearance_violations", c.clearance_violations.into()),
                ("climb_violations", c.climb_violations.into()),
                ("ceiling_violations", c.ceiling_violations.into()),
            ] {
                json[key] = value;
            }
            json["feasible"] = v.feasible().into();
            Ok(json)
        }))
    });
    let json = measured
        .map_err(from_panic)?
        .map_err(|e| scenario.told(e))?;
    crate::pyobject::to_object(py, &json)
}
