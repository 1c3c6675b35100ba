//! Exact planar predicates shared by the motion model, the threat field and the route checker.
//! Coordinates are in cell units; with integer inputs (up to the 10^7 cells validation allows)
//! every comparison below is exact in f64.

use serde::{Deserialize, Serialize};

/// A point in cell units (x east, y north).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Point {
    pub x: f64,
    pub y: f64,
}

impl Point {
    pub const fn new(x: f64, y: f64) -> Self {
        Point { x, y }
    }

    pub fn dist(self, other: Point) -> f64 {
        (self.x - other.x).hypot(self.y - other.y)
    }

    pub fn dist2(self, other: Point) -> f64 {
        let (dx, dy) = (self.x - other.x, self.y - other.y);
        dx * dx + dy * dy
    }
}

fn cross(ax: f64, ay: f64, bx: f64, by: f64) -> f64 {
    ax * by - ay * bx
}

/// Squared distance from `p` to the closed segment `a`-`b`.
pub fn segment_point_dist2(a: Point, b: Point, p: Point) -> f64 {
    let (dx, dy) = (b.x - a.x, b.y - a.y);
    let (wx, wy) = (p.x - a.x, p.y - a.y);
    let len2 = dx * dx + dy * dy;
    let dot = wx * dx + wy * dy;
    if len2 == 0.0 || dot <= 0.0 {
        return wx * wx + wy * wy;
    }
    if dot >= len2 {
        return p.dist2(b);
    }
    let c = cross(dx, dy, wx, wy);
    c * c / len2
}

/// True if some point of the closed segment `a`-`b` lies strictly inside the circle (`center`, `radius`).
/// A segment that only touches the circle does not enter it. The interior case compares
/// `cross^2 < r^2 |ab|^2` so that integer inputs are decided without rounding.
/// Below about 1e-154 the square of the radius is no longer a normal number (it is 0 from 1e-162,
/// and a route through the centre would pass): then distances are compared instead of squares.
pub fn segment_enters_circle(a: Point, b: Point, center: Point, radius: f64) -> bool {
    let r2 = radius * radius;
    let squares = r2 >= f64::MIN_POSITIVE;
    let within = |x: f64, y: f64| {
        if squares {
            x * x + y * y < r2
        } else {
            x.hypot(y) < radius
        }
    };
    let (dx, dy) = (b.x - a.x, b.y - a.y);
    let (wx, wy) = (center.x - a.x, center.y - a.y);
    let len2 = dx * dx + dy * dy;
    let dot = wx * dx + wy * dy;
    if len2 == 0.0 || dot <= 0.0 {
        return within(wx, wy);
    }
    if dot >= len2 {
        return within(b.x - center.x, b.y - center.y);
    }
    let c = cross(dx, dy, wx, wy);
    if squares {
        c * c < r2 * len2
    } else {
        c.abs() < radius * dx.hypot(dy)
    }
}

fn orient(a: Point, b: Point, c: Point) -> f64 {
    cross(b.x - a.x, b.y - a.y, c.x - a.x, c.y - a.y)
}

fn on_segment(a: Point, b: Point, p: Point) -> bool {
    p.x >= a.x.min(b.x) && p.x <= a.x.max(b.x) && p.y >= a.y.min(b.y) && p.y <= a.y.max(b.y)
}

/// True if the closed segments `a`-`b` and `c`-`d` share at least one point.
pub fn segments_touch(a: Point, b: Point, c: Point, d: Point) -> bool {
    let (o1, o2) = (orient(a, b, c), orient(a, b, d));
    let (o3, o4) = (orient(c, d, a), orient(c, d, b));
    if ((o1 > 0.0 && o2 < 0.0) || (o1 < 0.0 && o2 > 0.0))
        && ((o3 > 0.0 && o4 < 0.0) || (o3 < 0.0 && o4 > 0.0))
    {
        return true;
    }
    (o1 == 0.0 && on_segment(a, b, c))
        || (o2 == 0.0 && on_segment(a, b, d))
        || (o3 == 0.0 && on_segment(c, d, a))
        || (o4 == 0.0 && on_segment(c, d, b))
}

/// True if `p` lies inside the closed polygon (its boundary included).
pub fn point_in_polygon(p: Point, polygon: &[Point]) -> bool {
    point_in_polygon_by(p, polygon, 0..polygon.len())
}

/// `point_in_polygon` looking only at the edges `edges` (edge i runs from vertex i to the next):
/// the same answer when they include every edge whose closed y-range holds `p.y`, since no other
/// edge can hold `p` or be crossed by the ray from it.
pub fn point_in_polygon_by(
    p: Point,
    polygon: &[Point],
    edges: impl IntoIterator<Item = usize>,
) -> bool {
    let n = polygon.len();
    let mut inside = false;
    for i in edges {
        let (a, b) = (polygon[i], polygon[(i + 1) % n]);
        if orient(a, b, p) == 0.0 && on_segment(a, b, p) {
            return true;
        }
        if (a.y > p.y) != (b.y > p.y) {
            // x of the edge at height p.y, compared without division
            let lhs = (p.x - a.x) * (b.y - a.y);
            let rhs = (b.x - a.x) * (p.y - a.y);
            if (b.y > a.y && lhs < rhs) || (b.y < a.y && lhs > rhs) {
                inside = !inside;
            }
        }
    }
    inside
}

/// True if `p` lies on an edge (or a vertex) of the polygon.
pub fn point_on_boundary(p: Point, polygon: &[Point]) -> bool {
    let n = polygon.len();
    (0..n).any(|i| {
        let (a, b) = (polygon[i], polygon[(i + 1) % n]);
        orient(a, b, p) == 0.0 && on_segment(a, b, p)
    })
}

/// True if the closed segment `a`-`b` shares any point with the closed polygon.
pub fn segment_touches_polygon(a: Point, b: Point, polygon: &[Point]) -> bool {
    if point_in_polygon(a, polygon) || point_in_polygon(b, polygon) {
        return true;
    }
    let n = polygon.len();
    (0..n).any(|i| segments_touch(a, b, polygon[i], polygon[(i + 1) % n]))
}

/// Distance between the closed segments `a`-`b` and `c`-`d` (0 when they touch): the least of
/// the four end-to-segment distances, which is the distance of two segments that do not cross.
///
/// ```
/// use antroute_core::geom::{Point, segment_segment_dist};
/// let p = Point::new;
/// assert_eq!(segment_segment_dist(p(0.0, 0.0), p(2.0, 0.0), p(1.0, 3.0), p(5.0, 3.0)), 3.0);
/// assert_eq!(segment_segment_dist(p(0.0, 0.0), p(2.0, 2.0), p(0.0, 2.0), p(2.0, 0.0)), 0.0);
/// ```
pub fn segment_segment_dist(a: Point, b: Point, c: Point, d: Point) -> f64 {
    if segments_touch(a, b, c, d) {
        return 0.0;
    }
    segment_point_dist2(a, b, c)
        .min(segment_point_dist2(a, b, d))
        .min(segment_point_dist2(c, d, a))
        .min(segment_point_dist2(c, d, b))
        .sqrt()
}

/// Distance from the closed segment `a`-`b` to the closed polygon (0 when it touches or lies
/// inside it): the least distance to any edge, exactly, with no buffering of the polygon.
///
/// ```
/// use antroute_core::geom::{Point, segment_polygon_dist};
/// let p = Point::new;
/// let square = [p(0.0, 0.0), p(1.0, 0.0), p(1.0, 1.0), p(0.0, 1.0)];
/// assert_eq!(segment_polygon_dist(p(-1.0, 3.0), p(2.0, 3.0), &square), 2.0);
/// assert_eq!(segment_polygon_dist(p(0.2, 0.2), p(0.8, 0.8), &square), 0.0);
/// // past a corner the distance is to the vertex
/// assert!((segment_polygon_dist(p(2.0, 2.0), p(3.0, 3.0), &square) - 2f64.sqrt()).abs() < 1e-15);
/// ```
pub fn segment_polygon_dist(a: Point, b: Point, polygon: &[Point]) -> f64 {
    if segment_touches_polygon(a, b, polygon) {
        return 0.0;
    }
    let n = polygon.len();
    (0..n)
        .map(|k| segment_segment_dist(a, b, polygon[k], polygon[(k + 1) % n]))
        .fold(f64::INFINITY, f64::min)
}

/// True if the closed segment `a`-`b` shares a point with the closed box [x0, y0, x1, y1]: their
/// bounds overlap and the box's corners do not all lie strictly on one side of the segment's line
/// (the separating axes of a segment and a box). Exact for half-integer corners and integer ends.
pub fn segment_touches_box(a: Point, b: Point, [x0, y0, x1, y1]: [f64; 4]) -> bool {
    if a.x.max(b.x) < x0 || a.x.min(b.x) > x1 || a.y.max(b.y) < y0 || a.y.min(b.y) > y1 {
        return false;
    }
    let sides =
        [(x0, y0), (x1, y0), (x1, y1), (x0, y1)].map(|(x, y)| orient(a, b, Point::new(x, y)));
    !(sides.iter().all(|&s| s > 0.0) || sides.iter().all(|&s| s < 0.0))
}

/// Axis-aligned bounds of a polygon: (min_x, min_y, max_x, max_y).
pub fn bounds(polygon: &[Point]) -> (f64, f64, f64, f64) {
    polygon.iter().fold(
        (
            f64::INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NEG_INFINITY,
        ),
        |(x0, y0, x1, y1), p| (x0.min(p.x), y0.min(p.y), x1.max(p.x), y1.max(p.y)),
    )
}

/// Heading of the vector (dx, dy) in degrees, 0 = east, counter-clockwise, in [0, 360).
pub fn heading_deg(dx: f64, dy: f64) -> f64 {
    let h = dy.atan2(dx).to_degrees();
    if h < 0.0 { h + 360.0 } else { h }
}

/// Absolute difference of two headings in degrees, in [0, 180].
pub fn turn_deg(from: f64, to: f64) -> f64 {
    let d = (to - from).rem_euclid(360.0);
    if d > 180.0 { 360.0 - d } else { d }
}

/// The straight-line distance between two points in 3D (any one unit for all three axes).
pub fn distance_3d(a: [f64; 3], b: [f64; 3]) -> f64 {
    let (dx, dy, dz) = (b[0] - a[0], b[1] - a[1], b[2] - a[2]);
    (dx * dx + dy * dy + dz * dz).sqrt()
}

/// The distance along a 3D polyline from its first point to each point (0 at the first), leg by
/// leg as [`distance_3d`] measures them.
pub fn flown_3d(points: &[[f64; 3]]) -> Vec<f64> {
    let mut flown = 0.0;
    let mut out = Vec::with_capacity(points.len());
    for (k, &p) in points.iter().enumerate() {
        if k > 0 {
            flown += distance_3d(points[k - 1], p);
        }
        out.push(flown);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn p(x: f64, y: f64) -> Point {
        Point::new(x, y)
    }

    #[test]
    fn tangent_segment_does_not_enter_circle() {
        // y = 3 touches the circle of radius 3 at the origin
        assert!(!segment_enters_circle(
            p(-5.0, 3.0),
            p(5.0, 3.0),
            p(0.0, 0.0),
            3.0
        ));
        assert!(segment_enters_circle(
            p(-5.0, 2.9),
            p(5.0, 2.9),
            p(0.0, 0.0),
            3.0
        ));
    }

    #[test]
    fn segment_between_centres_can_cross_circle_with_both_ends_outside() {
        // both end points are 3.6 from the centre, the midpoint 1.0
        assert!(segment_enters_circle(
            p(-3.0, 2.0),
            p(3.0, 0.0),
            p(0.0, 0.0),
            2.0
        ));
        assert!(!segment_enters_circle(
            p(-3.0, 3.0),
            p(3.0, 3.0),
            p(0.0, 0.0),
            2.0
        ));
    }

    #[test]
    fn end_point_inside_counts() {
        assert!(segment_enters_circle(
            p(0.0, 0.0),
            p(10.0, 10.0),
            p(10.0, 9.0),
            1.5
        ));
        assert!(!segment_enters_circle(
            p(0.0, 0.0),
            p(10.0, 0.0),
            p(13.0, 0.0),
            3.0
        ));
    }

    #[test]
    fn distance_to_segment() {
        assert_eq!(
            segment_point_dist2(p(0.0, 0.0), p(4.0, 0.0), p(2.0, 3.0)),
            9.0
        );
        assert_eq!(
            segment_point_dist2(p(0.0, 0.0), p(4.0, 0.0), p(7.0, 4.0)),
            25.0
        );
    }

    #[test]
    fn polygon_predicates() {
        let square = [p(0.0, 0.0), p(2.0, 0.0), p(2.0, 2.0), p(0.0, 2.0)];
        assert!(point_in_polygon(p(1.0, 1.0), &square));
        assert!(
            point_in_polygon(p(2.0, 1.0), &square),
            "boundary is part of the zone"
        );
        assert!(!point_in_polygon(p(3.0, 1.0), &square));
        assert!(segment_touches_polygon(p(-1.0, 1.0), p(3.0, 1.0), &square));
        assert!(segment_touches_polygon(p(-1.0, -1.0), p(0.0, 0.0), &square));
        assert!(!segment_touches_polygon(p(-1.0, 3.0), p(3.0, 3.0), &square));
        let triangle = [p(0.0, 0.0), p(4.0, 0.0), p(0.0, 4.0)];
        assert!(!point_in_polygon(p(2.5, 2.5), &triangle));
        assert!(point_in_polygon(p(1.0, 1.0), &triangle));
    }

    #[test]
    fn headings_and_turns() {
        assert_eq!(heading_deg(1.0, 0.0), 0.0);
        assert_eq!(heading_deg(0.0, -1.0), 270.0);
        assert!((turn_deg(350.0, 10.0) - 20.0).abs() < 1e-12);
        assert!((turn_deg(10.0, 350.0) - 20.0).abs() < 1e-12);
    }
}
