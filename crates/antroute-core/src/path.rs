//! A route as a polyline of waypoints and its metrics. `evaluate` is the independent checker: it
//! works from the scenario's geometry alone (never from a planner's lattice tables), so every route
//! any planner calls feasible is verified by the same code.

use crate::geom::{self, Point};
use crate::scenario::Scenario;
use crate::threat::ThreatField;
use serde::Serialize;

/// Slack for comparing measured turn angles against the limit.
const TURN_EPS_DEG: f64 = 1e-9;
/// Largest spacing, in cells, of the samples that integrate the exposure along a segment.
const EXPOSURE_SAMPLE_CELLS: f64 = 0.1;

/// Everything the checker measures on a route.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RouteMetrics {
    pub length_cells: f64,
    pub length_km: f64,
    /// Heading of each segment, deg, 0 = east, counter-clockwise.
    pub headings_deg: Vec<f64>,
    /// Largest heading change between consecutive segments (and from a given start heading), deg.
    pub max_turn_deg: f64,
    /// Turns above the UAV's limit, plus 1 if the first segment breaks the start heading rule.
    pub turn_violations: usize,
    /// Segments that enter a radar area.
    pub threat_violations: usize,
    /// Segments that touch a no-fly zone.
    pub no_fly_violations: usize,
    /// Waypoints off the map.
    pub bounds_violations: usize,
    /// True if the route starts at the start and ends at the target.
    pub endpoints_ok: bool,
    /// Smallest distance from the route to any radar area's edge, km (negative inside); None without radars.
    pub min_clearance_km: Option<f64>,
    /// Line integral of the threat degree along the route, in km (threat-km).
    pub exposure: f64,
}

impl RouteMetrics {
    /// True if the route breaks no constraint.
    pub fn feasible(&self) -> bool {
        self.endpoints_ok
            && self.turn_violations == 0
            && self.threat_violations == 0
            && self.no_fly_violations == 0
            && self.bounds_violations == 0
    }
}

/// Measures a route (waypoints in cell units, start to target) against the scenario.
pub fn evaluate(scenario: &Scenario, threats: &ThreatField, waypoints: &[Point]) -> RouteMetrics {
    let km = scenario.map.cell_km;
    let segments: Vec<(Point, Point)> = waypoints.windows(2).map(|w| (w[0], w[1])).collect();
    let headings_deg: Vec<f64> = segments
        .iter()
        .map(|(a, b)| geom::heading_deg(b.x - a.x, b.y - a.y))
        .collect();
    let limit = scenario.uav.turn_limit_deg + TURN_EPS_DEG;
    let mut turns: Vec<f64> = headings_deg
        .windows(2)
        .map(|h| geom::turn_deg(h[0], h[1]))
        .collect();
    if let (Some(h0), Some(&first)) = (scenario.uav.start_heading_deg, headings_deg.first()) {
        turns.push(geom::turn_deg(h0, first));
    }
    let start_breaks = headings_deg
        .first()
        .is_some_and(|&h| !scenario.uav.start_heading_allowed(h));
    let turn_violations = turns.iter().filter(|&&t| t > limit).count()
        + usize::from(start_breaks && scenario.uav.start_heading_deg.is_none());
    let zones: Vec<Vec<Point>> = scenario.no_fly.iter().map(|z| z.points()).collect();
    let length_cells: f64 = segments.iter().map(|(a, b)| a.dist(*b)).sum();
    let exposure_cells: f64 = segments
        .iter()
        .map(|&(a, b)| {
            let len = a.dist(b);
            let n = (len / EXPOSURE_SAMPLE_CELLS).ceil().max(1.0);
            let ds = len / n;
            (0..n as usize)
                .map(|i| {
                    let t = (i as f64 + 0.5) / n;
                    threats.threat_at(Point::new(a.x + t * (b.x - a.x), a.y + t * (b.y - a.y))) * ds
                })
                .sum::<f64>()
        })
        .sum();
    RouteMetrics {
        length_cells,
        length_km: length_cells * km,
        max_turn_deg: turns.iter().copied().fold(0.0, f64::max),
        headings_deg,
        turn_violations,
        threat_violations: segments
            .iter()
            .filter(|(a, b)| threats.segment_enters(*a, *b).is_some())
            .count(),
        no_fly_violations: segments
            .iter()
            .filter(|(a, b)| {
                zones
                    .iter()
                    .any(|z| geom::segment_touches_polygon(*a, *b, z))
            })
            .count(),
        bounds_violations: waypoints
            .iter()
            .filter(|p| !scenario.map.contains_point(**p))
            .count(),
        endpoints_ok: waypoints.len() >= 2
            && waypoints[0] == scenario.start_point()
            && waypoints[waypoints.len() - 1] == scenario.target_point(),
        min_clearance_km: segments
            .iter()
            .filter_map(|(a, b)| threats.clearance(*a, *b))
            .reduce(f64::min)
            .map(|c| c * km),
        exposure: exposure_cells * km,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scenario() -> Scenario {
        let text = "start = [0, 0]\ntarget = [8, 0]\n[map]\ncells = [12, 12]\ncell_km = 2.0\norigin = [-2, -6]\n\
                    [uav]\nturn_limit_deg = 30\n[[radar]]\ncenter = [4, 3]\nradius = 2\n";
        Scenario::from_toml_str(text, "t.toml").unwrap()
    }

    fn pts(v: &[(f64, f64)]) -> Vec<Point> {
        v.iter().map(|&(x, y)| Point::new(x, y)).collect()
    }

    #[test]
    fn straight_route_is_feasible_with_measured_clearance() {
        let s = scenario();
        let t = ThreatField::new(&s);
        let m = evaluate(&s, &t, &pts(&[(0.0, 0.0), (4.0, 0.0), (8.0, 0.0)]));
        assert!(m.feasible(), "{m:?}");
        assert_eq!(m.length_km, 16.0);
        assert_eq!(m.max_turn_deg, 0.0);
        assert!(
            (m.min_clearance_km.unwrap() - 2.0).abs() < 1e-12,
            "1 cell = 2 km from the edge"
        );
        assert!(m.exposure > 0.0);
    }

    #[test]
    fn checker_catches_every_kind_of_violation() {
        let s = scenario();
        let t = ThreatField::new(&s);
        // through the radar area, with a 90 degree turn
        let m = evaluate(
            &s,
            &t,
            &pts(&[(0.0, 0.0), (4.0, 0.0), (4.0, 4.0), (8.0, 0.0)]),
        );
        assert_eq!(m.threat_violations, 2);
        assert_eq!(m.turn_violations, 2);
        assert!(!m.feasible());
        // wrong end point, off the map
        let m = evaluate(&s, &t, &pts(&[(0.0, 0.0), (0.0, -7.0)]));
        assert!(!m.endpoints_ok);
        assert_eq!(m.bounds_violations, 1);
    }

    #[test]
    fn a_route_through_the_centre_of_a_tiny_radar_enters_it() {
        // validation refuses radii below 1e-3 cells; the checker must not rely on it: the square
        // of 1e-200 underflows to 0, and the route through the centre was once called feasible
        let mut s = scenario();
        s.radars[0].center = [4.0, 0.0];
        s.radars[0].radius = 1e-200;
        let t = ThreatField::new(&s);
        let m = evaluate(&s, &t, &pts(&[(0.0, 0.0), (8.0, 0.0)]));
        assert_eq!(m.threat_violations, 1);
        assert!(!m.feasible());
        assert!(m.min_clearance_km.unwrap() < 0.0);
        // beside it, a hundredth of a cell away, it is clear
        let m = evaluate(&s, &t, &pts(&[(0.0, 0.01), (8.0, 0.01)]));
        assert_eq!(m.threat_violations, 0);
    }
}
