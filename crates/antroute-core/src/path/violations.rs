//! The checker's violations, one function per constraint: the endpoints, waypoints off the map,
//! radar areas, no-fly zones and obstacle rasters leg by leg, the start heading rule and the
//! turns, summed by `violations` into one value in the order a route's `violations` lists them.

use super::{Constraint, Violation, shown};
use crate::geom::{self, Point};
use crate::scenario::Scenario;
use crate::threat::ThreatField;

/// Slack for comparing measured turn angles against the limit.
const TURN_EPS_DEG: f64 = 1e-9;

fn legs_text(leg: usize) -> String {
    format!("leg {leg} (waypoints {leg} to {})", leg + 1)
}

/// Length of the segment `a`-`b` inside the closed polygon, from the parameters where it meets the
/// polygon's edges (a segment along an edge counts as inside).
fn length_inside(a: Point, b: Point, polygon: &[Point]) -> f64 {
    let (dx, dy) = (b.x - a.x, b.y - a.y);
    let len2 = dx * dx + dy * dy;
    if len2 == 0.0 {
        return 0.0;
    }
    let mut ts = vec![0.0, 1.0];
    let n = polygon.len();
    for i in 0..n {
        let (c, d) = (polygon[i], polygon[(i + 1) % n]);
        let (ex, ey) = (d.x - c.x, d.y - c.y);
        let den = dx * ey - dy * ex;
        let (wx, wy) = (c.x - a.x, c.y - a.y);
        if den != 0.0 {
            let t = (wx * ey - wy * ex) / den;
            let u = (wx * dy - wy * dx) / den;
            if (0.0..=1.0).contains(&t) && (0.0..=1.0).contains(&u) {
                ts.push(t);
            }
        } else {
            // parallel: the edge's ends projected onto the segment
            for p in [c, d] {
                let t = ((p.x - a.x) * dx + (p.y - a.y) * dy) / len2;
                if (0.0..=1.0).contains(&t) {
                    ts.push(t);
                }
            }
        }
    }
    ts.sort_by(f64::total_cmp);
    let len = len2.sqrt();
    ts.windows(2)
        .filter(|w| {
            let t = 0.5 * (w[0] + w[1]);
            geom::point_in_polygon(Point::new(a.x + t * dx, a.y + t * dy), polygon)
        })
        .map(|w| (w[1] - w[0]) * len)
        .sum()
}

/// Distance of a point outside the map's rectangle from it, cells (0 on or inside it).
fn off_map(scenario: &Scenario, p: Point) -> f64 {
    let o = scenario.map.origin();
    let (x0, y0) = (o[0] as f64, o[1] as f64);
    let (x1, y1) = (
        x0 + f64::from(scenario.map.cells[0]) - 1.0,
        y0 + f64::from(scenario.map.cells[1]) - 1.0,
    );
    let dx = (x0 - p.x).max(p.x - x1).max(0.0);
    let dy = (y0 - p.y).max(p.y - y1).max(0.0);
    dx.hypot(dy)
}

/// The start heading rule's violation of a first leg heading `h`: (degrees beyond, message).
fn start_heading_violation(scenario: &Scenario, h: f64) -> Option<(f64, String)> {
    let u = &scenario.uav;
    if u.start_heading_allowed(h) {
        return None;
    }
    if let Some(h0) = u.start_heading_deg {
        let over = geom::turn_deg(h0, h) - u.turn_limit_deg;
        let text = format!(
            "{} heads {} deg, {} deg from start_heading_deg {} (turn limit {} deg)",
            legs_text(0),
            shown(h),
            shown(geom::turn_deg(h0, h)),
            shown(h0),
            shown(u.turn_limit_deg)
        );
        return Some((over, text));
    }
    let [from, to] = u.start_heading_range_deg?;
    let over = geom::turn_deg(from, h).min(geom::turn_deg(to, h));
    let text = format!(
        "{} heads {} deg, {} deg outside start_heading_range_deg [{}, {}]",
        legs_text(0),
        shown(h),
        shown(over),
        shown(from),
        shown(to)
    );
    Some((over, text))
}

/// One violation of `constraint`.
fn violation(
    constraint: Constraint,
    leg: Option<usize>,
    waypoint: Option<usize>,
    index: Option<usize>,
    amount: f64,
    message: String,
) -> Violation {
    Violation {
        constraint,
        leg,
        waypoint,
        index,
        amount,
        message,
    }
}

/// The route's violations, class by class in the order they are listed, and how many
/// waypoints, legs or turns break each constraint.
#[derive(Default)]
pub(super) struct Violations {
    pub list: Vec<Violation>,
    pub bounds: usize,
    pub threat: usize,
    pub no_fly: usize,
    pub turn: usize,
}

impl Violations {
    /// Adds the violations found; true if there were any.
    fn add(&mut self, found: Vec<Violation>) -> bool {
        let any = !found.is_empty();
        self.list.extend(found);
        any
    }
}

/// Too few waypoints, or a first (last) waypoint that is not the start (target).
fn endpoint_violations(scenario: &Scenario, waypoints: &[Point], km: f64) -> Vec<Violation> {
    if waypoints.len() < 2 {
        let message = format!(
            "the route has {} waypoint(s); it needs at least 2",
            waypoints.len()
        );
        return vec![violation(
            Constraint::Endpoints,
            None,
            None,
            None,
            0.0,
            message,
        )];
    }
    let last = waypoints.len() - 1;
    [
        (0, scenario.start_point(), "start"),
        (last, scenario.target_point(), "target"),
    ]
    .into_iter()
    .filter(|&(i, end, _)| waypoints[i] != end)
    .map(|(i, end, what)| {
        let p = waypoints[i];
        let message = format!(
            "waypoint {i} ({}, {}) is not the {what} ({}, {}): {} km away",
            shown(p.x),
            shown(p.y),
            shown(end.x),
            shown(end.y),
            shown(p.dist(end) * km)
        );
        violation(
            Constraint::Endpoints,
            None,
            Some(i),
            None,
            p.dist(end) * km,
            message,
        )
    })
    .collect()
}

/// Every waypoint off the map, by how far.
fn bounds_violations(scenario: &Scenario, waypoints: &[Point], km: f64) -> Vec<Violation> {
    waypoints
        .iter()
        .enumerate()
        .filter(|(_, p)| !scenario.map.contains_point(**p))
        .map(|(i, p)| {
            let off = off_map(scenario, *p) * km;
            let message = format!(
                "waypoint {i} ({}, {}) lies off the map by {} km",
                shown(p.x),
                shown(p.y),
                shown(off)
            );
            violation(Constraint::Bounds, None, Some(i), None, off, message)
        })
        .collect()
}

/// Every radar area (widened by its margin) the leg `a`-`b` enters, by how deep.
fn radar_violations(
    threats: &ThreatField,
    leg: usize,
    (a, b): (Point, Point),
    km: f64,
) -> Vec<Violation> {
    let mut found = Vec::new();
    for (k, r) in threats.radars.iter().enumerate() {
        if !geom::segment_enters_circle(a, b, r.center, r.radius) {
            continue;
        }
        let d = geom::segment_point_dist2(a, b, r.center).sqrt();
        let depth = (r.radius - d).max(0.0) * km;
        let area = r.radius - r.margin;
        let message = if r.margin > 0.0 && d >= area {
            format!(
                "{} passes {} km from radar {k} (radius {} km), inside its {} km margin",
                legs_text(leg),
                shown((d - area) * km),
                shown(area * km),
                shown(r.margin * km)
            )
        } else {
            format!(
                "{} enters radar {k} (radius {} km) by {} km",
                legs_text(leg),
                shown(area * km),
                shown((area - d).max(0.0) * km)
            )
        };
        found.push(violation(
            Constraint::Radar,
            Some(leg),
            None,
            Some(k),
            depth,
            message,
        ));
    }
    found
}

/// Every no-fly zone the leg `a`-`b` touches, by how long inside it, or passes within its
/// margin of, by how much. A margin m keeps the leg at least m from the zone, decided exactly
/// on the distance from the leg to the zone's edges (no buffered polygon).
fn zone_violations(
    zones: &[(Vec<Point>, f64)],
    leg: usize,
    (a, b): (Point, Point),
    km: f64,
) -> Vec<Violation> {
    let mut found = Vec::new();
    for (k, (z, m)) in zones.iter().enumerate() {
        if geom::segment_touches_polygon(a, b, z) {
            let inside = length_inside(a, b, z) * km;
            let message = if inside > 0.0 {
                format!(
                    "{} crosses no-fly zone {k} for {} km",
                    legs_text(leg),
                    shown(inside)
                )
            } else {
                format!("{} touches no-fly zone {k}", legs_text(leg))
            };
            found.push(violation(
                Constraint::NoFly,
                Some(leg),
                None,
                Some(k),
                inside,
                message,
            ));
        } else if *m > 0.0 {
            let d = geom::segment_polygon_dist(a, b, z);
            if d < *m {
                let message = format!(
                    "{} passes {} km from no-fly zone {k}, inside its {} km margin",
                    legs_text(leg),
                    shown(d * km),
                    shown(m * km)
                );
                found.push(violation(
                    Constraint::NoFly,
                    Some(leg),
                    None,
                    Some(k),
                    (m - d) * km,
                    message,
                ));
            }
        }
    }
    found
}

/// The first blocked cell of each obstacle raster that the leg `a`-`b` touches: the closed square
/// of every blocked cell, tested on the leg itself.
fn obstacle_violations(scenario: &Scenario, leg: usize, (a, b): (Point, Point)) -> Vec<Violation> {
    let o = scenario.map.origin();
    let (ox, oy) = (o[0] as f64, o[1] as f64);
    let mut found = Vec::new();
    for (k, layer) in scenario.obstacles.iter().enumerate() {
        let Some(cells) = &layer.cells else { continue };
        let (ra, rb) = (
            Point::new(a.x - ox, a.y - oy),
            Point::new(b.x - ox, b.y - oy),
        );
        if let Some((i, j)) = cells.touched_by(ra, rb) {
            let message = format!(
                "{} touches blocked cell [{}, {}] of obstacles[{k}] ({})",
                legs_text(leg),
                o[0] + i as i64,
                o[1] + j as i64,
                layer.raster
            );
            found.push(violation(
                Constraint::Obstacle,
                Some(leg),
                None,
                Some(k),
                0.0,
                message,
            ));
        }
    }
    found
}

/// The first leg, heading `headings_deg[0]`, against the start heading rule.
fn start_heading_violations(scenario: &Scenario, headings_deg: &[f64]) -> Vec<Violation> {
    headings_deg
        .first()
        .and_then(|&first| start_heading_violation(scenario, first))
        .map(|(over, message)| {
            violation(Constraint::StartHeading, Some(0), None, None, over, message)
        })
        .into_iter()
        .collect()
}

/// Every turn between consecutive legs (`turns[k]` from leg k to k + 1) beyond the turn limit.
fn turn_violations(scenario: &Scenario, turns: &[f64]) -> Vec<Violation> {
    let limit_deg = scenario.uav.turn_limit_deg;
    let limit = limit_deg + TURN_EPS_DEG;
    turns
        .iter()
        .enumerate()
        .filter(|&(_, &t)| t > limit)
        .map(|(k, &t)| {
            let message = format!(
                "{} turns {} deg from leg {k} (turn limit {} deg)",
                legs_text(k + 1),
                shown(t),
                shown(limit_deg)
            );
            violation(
                Constraint::Turn,
                Some(k + 1),
                None,
                None,
                t - limit_deg,
                message,
            )
        })
        .collect()
}

/// Every broken constraint of the route: the endpoints, waypoints off the map, radar areas and
/// zones (and obstacle rasters) leg by leg, then the start heading rule and the turns.
pub(super) fn violations(
    scenario: &Scenario,
    threats: &ThreatField,
    waypoints: &[Point],
    segments: &[(Point, Point)],
    headings_deg: &[f64],
    turns: &[f64],
) -> Violations {
    let km = scenario.map.cell_km;
    let mut v = Violations::default();
    v.add(endpoint_violations(scenario, waypoints, km));
    let off = bounds_violations(scenario, waypoints, km);
    v.bounds = off.len();
    v.add(off);
    let zones: Vec<(Vec<Point>, f64)> = scenario
        .no_fly
        .iter()
        .map(|z| (z.points(), scenario.zone_margin_cells(z)))
        .collect();
    for (leg, &ab) in segments.iter().enumerate() {
        // in risk mode a route may enter radar areas: its detection is measured instead
        if !scenario.threat.risk() {
            let entered = v.add(radar_violations(threats, leg, ab, km));
            v.threat += usize::from(entered);
        }
        let zone = v.add(zone_violations(&zones, leg, ab, km));
        let obstacle = v.add(obstacle_violations(scenario, leg, ab));
        v.no_fly += usize::from(zone || obstacle);
    }
    let start = start_heading_violations(scenario, headings_deg);
    let over = turn_violations(scenario, turns);
    v.turn = start.len() + over.len();
    v.add(start);
    v.add(over);
    v
}
