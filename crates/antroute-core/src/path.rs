//! A route as a polyline of waypoints and its metrics. `evaluate` is the independent checker: it
//! works from the scenario's geometry alone (never from a planner's lattice tables), so every route
//! any planner calls feasible is verified by the same code, and it says which leg breaks which
//! constraint and by how much (an export refuses a tampered result with that line).

use crate::geom::{self, Point};
use crate::scenario::Scenario;
use crate::threat::risk::Risk;
use crate::threat::{LANES, ThreatField};
use serde::Serialize;

mod detection;
pub(crate) use detection::{MAX_SCANS, rate_integral};
mod violations;

/// Largest spacing, in cells, of the samples that integrate the exposure along a segment.
const EXPOSURE_SAMPLE_CELLS: f64 = 0.1;
/// Most samples on one segment (a leg across the largest map takes about 60,000).
const MAX_EXPOSURE_SAMPLES: f64 = 1e6;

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
    /// Segments that touch a no-fly zone or a blocked cell of an obstacle raster.
    pub no_fly_violations: usize,
    /// Waypoints off the map.
    pub bounds_violations: usize,
    /// In risk mode: 1 for each budget the route breaks (length, detection).
    pub budget_violations: usize,
    /// True if the route starts at the start and ends at the target.
    pub endpoints_ok: bool,
    /// Smallest distance from the route to any radar area's edge, km (negative inside); None without radars.
    pub min_clearance_km: Option<f64>,
    /// Line integral of the threat degree along the route, in km (threat-km).
    pub exposure: f64,
    /// The probability that some radar detects the UAV along the route (`threat::risk`, the
    /// continuous form over every radar's scans), recomputed here by the checker's own
    /// integration; 1 where a leg enters a radar's P = 1 disk.
    pub detection: f64,
    /// Each radar's own detection probability along the route, in radar order.
    pub detection_by_radar: Vec<f64>,
    /// The discrete form: over each radar's scans at 0, scan_s, 2 scan_s, ... s after the
    /// start, 1 - prod(1 - P); None when the route crosses more than a million scans.
    pub detection_scans: Option<f64>,
    /// The route's hazard, -ln(1 - detection), every radar's summed (infinite at detection 1),
    /// what the exact front compares.
    #[serde(skip)]
    pub hazard: f64,
    /// Every broken constraint (empty for a feasible route): the endpoints, waypoints off the map,
    /// radar areas and zones leg by leg, then the start heading rule and the turns.
    pub violations: Vec<Violation>,
}

/// The constraint a violation breaks.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Constraint {
    /// The route does not start at the start or does not end at the target.
    Endpoints,
    /// A waypoint lies off the map.
    Bounds,
    /// A leg turns from the previous one by more than the UAV's turn limit.
    Turn,
    /// The first leg breaks the start heading rule (`start_heading_deg` or its range).
    StartHeading,
    /// A leg enters a radar area.
    Radar,
    /// A leg touches a no-fly zone.
    NoFly,
    /// A leg touches a blocked cell of an obstacle raster.
    Obstacle,
    /// In risk mode: the route is longer, or more likely detected, than its budget allows.
    Budget,
}

/// One broken constraint: where, against what, and by how much.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Violation {
    pub constraint: Constraint,
    /// The leg from waypoint `leg` to `leg + 1` (None for `bounds` and `endpoints`).
    pub leg: Option<usize>,
    /// The waypoint (for `bounds` and `endpoints`).
    pub waypoint: Option<usize>,
    /// The radar's, no-fly zone's or obstacle raster's index in the scenario.
    pub index: Option<usize>,
    /// How much: km inside the radar area (its radius less the leg's distance from its centre);
    /// km of the leg inside the zone (0 when it only touches the edge); degrees beyond the turn
    /// limit or the start heading rule; km off the map; km from the start or the target.
    pub amount: f64,
    /// The same as one line for a person.
    pub message: String,
}

impl RouteMetrics {
    /// True if the route breaks no constraint.
    pub fn feasible(&self) -> bool {
        self.endpoints_ok
            && self.turn_violations == 0
            && self.threat_violations == 0
            && self.no_fly_violations == 0
            && self.bounds_violations == 0
            && self.budget_violations == 0
    }
}

/// A distance or angle for a message: three decimals, or two significant digits below 0.001
/// and in exponent form from a million.
fn shown(x: f64) -> String {
    if !x.is_finite() {
        x.to_string()
    } else if x.abs() >= 1e6 {
        format!("{x:.3e}")
    } else if x != 0.0 && x.abs() < 1e-3 {
        format!("{x:.1e}")
    } else {
        let s = format!("{x:.3}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    }
}

/// The line integral of the threat degree along the route, in threat-cells.
fn exposure_cells(threats: &ThreatField, segments: &[(Point, Point)]) -> f64 {
    segments
        .iter()
        .map(|&(a, b)| {
            let len = a.dist(b);
            // a leg far off the map (a broken file) is sampled more coarsely, not without end
            let n = (len / EXPOSURE_SAMPLE_CELLS)
                .ceil()
                .clamp(1.0, MAX_EXPOSURE_SAMPLES);
            let ds = len / n;
            // the exact field (every radar): `threat_at`'s values, `LANES` samples at a time,
            // added up in the samples' order
            let mut sum = std::iter::empty::<f64>().sum::<f64>();
            let (mut points, mut threat) = ([Point::new(0.0, 0.0); LANES], [0.0; LANES]);
            for first in (0..n as usize).step_by(LANES) {
                let m = LANES.min(n as usize - first);
                for (j, p) in points[..m].iter_mut().enumerate() {
                    let t = ((first + j) as f64 + 0.5) / n;
                    *p = Point::new(a.x + t * (b.x - a.x), a.y + t * (b.y - a.y));
                }
                threats.threats_at(&points[..m], &mut threat[..m]);
                for t in &threat[..m] {
                    sum += t * ds;
                }
            }
            sum
        })
        .sum()
}

/// Measures a route (waypoints in cell units, start to target) against the scenario.
pub fn evaluate(scenario: &Scenario, threats: &ThreatField, waypoints: &[Point]) -> RouteMetrics {
    let km = scenario.map.cell_km;
    let segments: Vec<(Point, Point)> = waypoints.windows(2).map(|w| (w[0], w[1])).collect();
    let headings_deg: Vec<f64> = segments
        .iter()
        .map(|(a, b)| geom::heading_deg(b.x - a.x, b.y - a.y))
        .collect();
    let turns: Vec<f64> = headings_deg
        .windows(2)
        .map(|h| geom::turn_deg(h[0], h[1]))
        .collect();
    let start_turn = match (scenario.uav.start_heading_deg, headings_deg.first()) {
        (Some(h0), Some(&first)) => Some(geom::turn_deg(h0, first)),
        _ => None,
    };
    let v = violations::violations(
        scenario,
        threats,
        waypoints,
        &segments,
        &headings_deg,
        &turns,
    );
    let endpoints_ok = waypoints.len() >= 2
        && waypoints[0] == scenario.start_point()
        && waypoints[waypoints.len() - 1] == scenario.target_point();
    let length_cells: f64 = segments.iter().map(|(a, b)| a.dist(*b)).sum();
    let seen = detection::measure(&Risk::new(scenario, &threats.radars), &segments);
    let mut list = v.list;
    let over = budget_violations(scenario, length_cells * km, seen.detection);
    let budget = over.len();
    list.extend(over);
    RouteMetrics {
        length_cells,
        length_km: length_cells * km,
        max_turn_deg: turns.iter().chain(&start_turn).copied().fold(0.0, f64::max),
        headings_deg,
        turn_violations: v.turn,
        threat_violations: v.threat,
        no_fly_violations: v.no_fly,
        bounds_violations: v.bounds,
        endpoints_ok,
        min_clearance_km: segments
            .iter()
            .filter_map(|(a, b)| threats.clearance(*a, *b))
            .reduce(f64::min)
            .map(|c| c * km),
        exposure: exposure_cells(threats, &segments) * km,
        detection: seen.detection,
        detection_by_radar: seen.by_radar,
        detection_scans: seen.scans,
        hazard: seen.hazard,
        budget_violations: budget,
        violations: list,
    }
}

/// In risk mode, the route's length and detection against the budget (`threat.max_length_km`
/// or `threat.max_detection`; a `max_length_factor` budget is a multiple of a route only a
/// search finds: a plan resolves it into `max_length_km`, keeping the factor for the message,
/// `planner::resolved_budget`).
fn budget_violations(scenario: &Scenario, length_km: f64, detection: f64) -> Vec<Violation> {
    let t = &scenario.threat;
    if !t.risk() {
        return Vec::new();
    }
    let mut out = Vec::new();
    if let Some(max) = t.max_length_km
        && length_km > max
    {
        out.push(Violation {
            constraint: Constraint::Budget,
            leg: None,
            waypoint: None,
            index: None,
            amount: length_km - max,
            message: match t.max_length_factor {
                // a factor the plan resolved (`planner::resolved_budget`)
                Some(f) => format!(
                    "the route is {} km long, over the budget threat.max_length_factor = {} \
                     ({} x the shortest route that ignores the radars: {} km)",
                    shown(length_km),
                    shown(f),
                    shown(f),
                    shown(max)
                ),
                None => format!(
                    "the route is {} km long, over the budget threat.max_length_km = {} km",
                    shown(length_km),
                    shown(max)
                ),
            },
        });
    }
    if let Some(max) = t.max_detection
        && detection > max
    {
        out.push(Violation {
            constraint: Constraint::Budget,
            leg: None,
            waypoint: None,
            index: None,
            amount: detection - max,
            message: format!(
                "the route's detection probability is {}, over the budget threat.max_detection = {}",
                shown(detection),
                shown(max)
            ),
        });
    }
    out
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

    #[test]
    fn violations_name_the_leg_the_constraint_and_how_much() {
        let s = scenario();
        let t = ThreatField::new(&s);
        let m = evaluate(
            &s,
            &t,
            &pts(&[(0.0, 0.0), (4.0, 0.0), (4.0, 4.0), (8.0, 0.0)]),
        );
        let lines: Vec<&str> = m.violations.iter().map(|v| v.message.as_str()).collect();
        assert_eq!(
            lines,
            [
                // through the centre: the whole radius, 2 cells of 2 km
                "leg 1 (waypoints 1 to 2) enters radar 0 (radius 4 km) by 4 km",
                // (4, 3) is 1/sqrt(2) cells from the line x + y = 8
                "leg 2 (waypoints 2 to 3) enters radar 0 (radius 4 km) by 2.586 km",
                "leg 1 (waypoints 1 to 2) turns 90 deg from leg 0 (turn limit 30 deg)",
                "leg 2 (waypoints 2 to 3) turns 135 deg from leg 1 (turn limit 30 deg)",
            ]
        );
        let radar = &m.violations[1];
        assert_eq!(
            (radar.constraint, radar.leg, radar.index),
            (Constraint::Radar, Some(2), Some(0))
        );
        assert!((radar.amount - (2.0 - 0.5f64.sqrt()) * 2.0).abs() < 1e-12);
        // the counts are of legs, as before
        assert_eq!((m.threat_violations, m.turn_violations), (2, 2));
        let m = evaluate(&s, &t, &pts(&[(1.0, 0.0), (0.0, -7.0)]));
        assert_eq!(m.violations.len(), 3, "{:?}", m.violations);
        let lines: Vec<&str> = m.violations.iter().map(|v| v.message.as_str()).collect();
        assert_eq!(
            lines,
            [
                "waypoint 0 (1, 0) is not the start (0, 0): 2 km away",
                "waypoint 1 (0, -7) is not the target (8, 0): 21.26 km away",
                "waypoint 1 (0, -7) lies off the map by 2 km",
            ]
        );
    }

    #[test]
    fn a_leg_through_a_zone_is_measured_inside_it() {
        let text = "start = [0, 0]\ntarget = [8, 0]\n[map]\ncells = [12, 12]\ncell_km = 2.0\n\
                    origin = [-2, -6]\n[[no_fly]]\npolygon = [[3, -1], [5, -1], [5, 1], [3, 1]]\n\
                    [[no_fly]]\npolygon = [[0, 1], [2, 1], [2, 3]]\n";
        let s = Scenario::from_toml_str(text, "z.toml").unwrap();
        let t = ThreatField::new(&s);
        let m = evaluate(&s, &t, &pts(&[(0.0, 0.0), (8.0, 0.0)]));
        assert_eq!(m.violations.len(), 1);
        assert_eq!(
            m.violations[0].message,
            "leg 0 (waypoints 0 to 1) crosses no-fly zone 0 for 4 km"
        );
        // along the edge of zone 1 counts as inside; the corner (2, 1) only touches zone 1
        let m = evaluate(&s, &t, &pts(&[(0.0, 0.0), (0.0, 2.0), (8.0, 0.0)]));
        let lines: Vec<&str> = m.violations.iter().map(|v| v.message.as_str()).collect();
        assert!(
            lines.contains(&"leg 0 (waypoints 0 to 1) touches no-fly zone 1"),
            "{lines:?}"
        );
        let m = evaluate(&s, &t, &pts(&[(0.0, 1.0), (2.0, 1.0)]));
        assert_eq!(
            m.violations.last().unwrap().amount,
            4.0,
            "2 cells along the edge"
        );
    }

    #[test]
    fn huge_coordinates_are_shown_briefly() {
        let s = scenario();
        let t = ThreatField::new(&s);
        let m = evaluate(&s, &t, &pts(&[(0.0, 0.0), (1e300, 0.0), (8.0, 0.0)]));
        let off = m
            .violations
            .iter()
            .find(|v| v.constraint == Constraint::Bounds)
            .unwrap();
        assert_eq!(
            off.message,
            "waypoint 1 (1.000e300, 0) lies off the map by 2.000e300 km"
        );
    }
}
