//! The one motion validator of the planners: whether a straight move stays on the map, out of the
//! radar areas (and other circles to keep out of) and off the no-fly zones. The lattice's move
//! marks, the any-angle planners' segment test and the trajectory's tangent graph and flown legs
//! all decide with these predicates; the route checker (`path`) keeps its own, so that it stays
//! an independent certificate of what the planners produce.

use crate::geom::{self, Point};
use crate::scenario::{Bitmap, MapSpec};
use crate::threat::ThreatField;

/// No slack: a segment that reaches inside a circle by any amount enters it (touching the edge
/// is clear). This is how the route checker decides, so every move a planner flies uses it.
pub const EXACT: f64 = 0.0;

/// How far inside a circle a segment may reach and still be clear, in cells, where the segment
/// was constructed tangent to that circle (the tangent graph's segments and the trajectory's
/// lines): rounding in computing the tangent point would otherwise count it as entering. A route
/// built from such segments is flown as a polyline whose legs are decided `EXACT`ly again.
pub const TANGENT: f64 = 1e-7;

/// True if both ends of the segment lie on the map (which is convex, so the whole segment does).
pub fn on_map(map: &MapSpec, a: Point, b: Point) -> bool {
    map.contains_point(a) && map.contains_point(b)
}

/// True if the segment `a`-`b` enters the circle (`center`, `radius`) by more than `slack`.
pub fn enters_circle(a: Point, b: Point, center: Point, radius: f64, slack: f64) -> bool {
    geom::segment_enters_circle(a, b, center, radius - slack)
}

/// True if the segment `a`-`b` shares a point with the edge `edge` of `zone` (from its vertex
/// `edge` to the next): with the ends' point-in-zone tests, the indexed form of `touches_zone`.
pub fn touches_zone_edge(a: Point, b: Point, zone: &[Point], edge: usize) -> bool {
    geom::segments_touch(a, b, zone[edge], zone[(edge + 1) % zone.len()])
}

/// True if the closed segment `a`-`b` shares any point with the closed zone.
pub fn touches_zone(a: Point, b: Point, zone: &[Point]) -> bool {
    geom::segment_touches_polygon(a, b, zone)
}

/// True if the closed segment `a`-`b` touches the closed square of a blocked cell of `blocked`,
/// whose cell (0, 0) is the map's `origin` (`Bitmap::touched_by`).
pub fn touches_blocked(blocked: &Bitmap, origin: [i64; 2], a: Point, b: Point) -> bool {
    let (ox, oy) = (origin[0] as f64, origin[1] as f64);
    blocked
        .touched_by(
            Point::new(a.x - ox, a.y - oy),
            Point::new(b.x - ox, b.y - oy),
        )
        .is_some()
}

/// Obstacles of a world beyond its radar circles and no-fly zones, decided per straight segment:
/// the terrain and the masked radar areas of a fixed altitude (`space3d::level_obstacles`), for the 2D
/// planners flying level over terrain. Both the lattice's move marks and the any-angle planners'
/// segment test ask it (`World::segment_clear`).
pub trait SegmentObstacles: Send + Sync + std::fmt::Debug {
    /// True if the straight segment from `a` to `b` (cell units; a point when they are equal)
    /// touches an obstacle.
    fn blocks(&self, a: Point, b: Point) -> bool;
}

/// True if the segment stays on the map, enters no radar area by more than `slack` and touches
/// no no-fly zone, testing every radar and zone.
pub fn segment_clear(
    map: &MapSpec,
    threats: &ThreatField,
    zones: &[Vec<Point>],
    a: Point,
    b: Point,
    slack: f64,
) -> bool {
    on_map(map, a, b)
        && !threats
            .radars
            .iter()
            .any(|r| enters_circle(a, b, r.center, r.radius, slack))
        && !zones.iter().any(|z| touches_zone(a, b, z))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_tangent_is_clear_only_with_the_tangent_slack() {
        // reaches 5e-8 inside the unit circle at the origin
        let (a, b) = (Point::new(-2.0, 1.0 - 5e-8), Point::new(2.0, 1.0 - 5e-8));
        let o = Point::new(0.0, 0.0);
        assert!(enters_circle(a, b, o, 1.0, EXACT));
        assert!(!enters_circle(a, b, o, 1.0, TANGENT));
        // touching is clear without slack
        let (a, b) = (Point::new(-2.0, 1.0), Point::new(2.0, 1.0));
        assert!(!enters_circle(a, b, o, 1.0, EXACT));
    }

    #[test]
    fn a_segment_through_a_zone_edge_touches_it() {
        let zone = [
            Point::new(0.0, 0.0),
            Point::new(2.0, 0.0),
            Point::new(2.0, 2.0),
            Point::new(0.0, 2.0),
        ];
        let (a, b) = (Point::new(1.0, -1.0), Point::new(1.0, 1.0));
        assert!(touches_zone_edge(a, b, &zone, 0));
        assert!(!touches_zone_edge(a, b, &zone, 1));
        assert!(touches_zone(a, b, &zone));
        assert!(!touches_zone(
            Point::new(3.0, 0.0),
            Point::new(3.0, 2.0),
            &zone
        ));
    }
}
