//! Continuous routes past the lattice: the exact shortest path that keeps out of a set of circles
//! (a tangent graph: tangent segments between circles and arcs along them, searched with A*), and
//! the flyable trajectory of a lattice route (that path over circles inflated to at least R_min,
//! when it stays in the route's homotopy class, otherwise circular fillets at the route's
//! vertices). A trajectory is flown as a polyline whose legs stay outside its arcs (`polyline`):
//! a leg inside an arc along a radar circle would cut into the radar area.

use crate::error::{Error, Result};
use crate::geom::{self, Point};
use crate::planner::search::astar;
use crate::world::World;
use serde::Serialize;
use std::f64::consts::{FRAC_PI_4, PI, TAU};

/// Tangent segments touch their own circle: this much slack keeps them from counting as entering.
const TOUCH: f64 = 1e-7;
/// Largest spacing of the sampled trajectory points, cells.
pub const SAMPLE_CELLS: f64 = 0.1;
/// How far outside an arc's circle its polyline's legs are moved (cells, relative to the radius)
/// when rounding put a leg tangent to a radar circle inside it.
const OUTSIDE: f64 = 1e-9;
/// Rounds of refining an arc whose polyline legs are not clear.
const REFINE_ROUNDS: usize = 12;
/// Most waypoints a flown polyline may have.
pub const MAX_FLIGHT_POINTS: usize = 100_000;

/// A circle to keep out of, in cell units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Circle {
    pub center: Point,
    pub radius: f64,
}

/// One piece of a continuous path.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Piece {
    Line(Point, Point),
    /// An arc of `radius` round `center` from angle `from` to `to` (radians), counter-clockwise
    /// when `to > from`.
    Arc {
        center: Point,
        radius: f64,
        from: f64,
        to: f64,
    },
}

impl Piece {
    pub fn length(&self) -> f64 {
        match *self {
            Piece::Line(a, b) => a.dist(b),
            Piece::Arc {
                radius, from, to, ..
            } => radius * (to - from).abs(),
        }
    }

    /// Points along the piece, at most `SAMPLE_CELLS` apart, its start included, its end not.
    fn sample(&self, out: &mut Vec<Point>) {
        let n = (self.length() / SAMPLE_CELLS).ceil().max(1.0) as usize;
        for i in 0..n {
            let t = i as f64 / n as f64;
            out.push(self.at(t));
        }
    }

    fn at(&self, t: f64) -> Point {
        match *self {
            Piece::Line(a, b) => Point::new(a.x + t * (b.x - a.x), a.y + t * (b.y - a.y)),
            Piece::Arc {
                center,
                radius,
                from,
                to,
            } => {
                let a = from + t * (to - from);
                Point::new(center.x + radius * a.cos(), center.y + radius * a.sin())
            }
        }
    }

    /// For an arc: its centre, radius, and whether the direction from the centre to a point lies
    /// within the arc's angular span (with `slack` radians).
    fn arc_span(&self) -> Option<(Point, f64, impl Fn(Point, f64) -> bool)> {
        let Piece::Arc {
            center,
            radius,
            from,
            to,
        } = *self
        else {
            return None;
        };
        let (lo, hi) = if to >= from { (from, to) } else { (to, from) };
        let covers = move |p: Point, slack: f64| {
            ((p.y - center.y).atan2(p.x - center.x) - lo).rem_euclid(TAU) <= hi - lo + slack
        };
        Some((center, radius, covers))
    }

    fn end(&self) -> Point {
        match *self {
            Piece::Line(_, b) => b,
            Piece::Arc { .. } => self.at(1.0),
        }
    }
}

fn on_circle(c: &Circle, angle: f64) -> Point {
    Point::new(
        c.center.x + c.radius * angle.cos(),
        c.center.y + c.radius * angle.sin(),
    )
}

/// What a continuous path must keep out of: circles (touching allowed), polygons (touching
/// forbidden) and, as extra corner nodes, points just outside the polygons' convex vertices.
#[derive(Debug, Clone, Default)]
pub struct Obstacles {
    pub circles: Vec<Circle>,
    pub zones: Vec<Vec<Point>>,
    pub corners: Vec<Point>,
}

fn segment_clear(a: Point, b: Point, ob: &Obstacles) -> bool {
    ob.circles
        .iter()
        .all(|c| !geom::segment_enters_circle(a, b, c.center, c.radius - TOUCH))
        && !ob
            .zones
            .iter()
            .any(|z| geom::segment_touches_polygon(a, b, z))
}

fn arc_clear(c: usize, from: f64, to: f64, ob: &Obstacles) -> bool {
    let circles = &ob.circles;
    let piece = Piece::Arc {
        center: circles[c].center,
        radius: circles[c].radius,
        from,
        to,
    };
    let n = (piece.length() / SAMPLE_CELLS).ceil().max(2.0) as usize;
    let pts: Vec<Point> = (0..=n).map(|i| piece.at(i as f64 / n as f64)).collect();
    pts.iter().all(|p| {
        circles
            .iter()
            .enumerate()
            .all(|(k, o)| k == c || p.dist2(o.center) >= (o.radius - TOUCH).powi(2))
    }) && !ob.zones.iter().any(|z| arc_touches_polygon(&piece, z))
}

/// Points just outside the convex vertices of each zone (on the outward bisector, `offset` cells
/// away), and for `inflate > 0` circles of that radius whose edge passes there, centred inside
/// the corner: a path may round a corner point (no turn limit) or a corner circle (turns of
/// radius `inflate`).
fn zone_corners(zones: &[Vec<Point>], offset: f64, inflate: f64) -> (Vec<Point>, Vec<Circle>) {
    let mut points = Vec::new();
    let mut circles = Vec::new();
    for z in zones {
        let n = z.len();
        let area2: f64 = (0..n)
            .map(|i| z[i].x * z[(i + 1) % n].y - z[(i + 1) % n].x * z[i].y)
            .sum();
        for i in 0..n {
            let (a, v, b) = (z[(i + n - 1) % n], z[i], z[(i + 1) % n]);
            let cross = (v.x - a.x) * (b.y - v.y) - (v.y - a.y) * (b.x - v.x);
            if cross * area2 <= 0.0 {
                continue; // a reflex vertex: no shortest path bends there
            }
            let (u1, u2) = ((v.x - a.x, v.y - a.y), (v.x - b.x, v.y - b.y));
            let (l1, l2) = (u1.0.hypot(u1.1), u2.0.hypot(u2.1));
            let (bx, by) = (u1.0 / l1 + u2.0 / l2, u1.1 / l1 + u2.1 / l2);
            let lb = bx.hypot(by);
            if lb == 0.0 {
                continue;
            }
            let (bx, by) = (bx / lb, by / lb);
            points.push(Point::new(v.x + offset * bx, v.y + offset * by));
            if inflate > 0.0 {
                // inside the corner, its edge `offset` outside the vertex: going round this disk
                // rounds the corner with turns of radius `inflate`
                circles.push(Circle {
                    center: Point::new(
                        v.x + (offset - inflate) * bx,
                        v.y + (offset - inflate) * by,
                    ),
                    radius: inflate,
                });
            }
        }
    }
    (points, circles)
}

/// The obstacles of a world: its radar circles (inflated to at least `min_radius`) and zones;
/// zone corners as points without a turn limit (`min_radius = 0`), as corner circles otherwise.
pub fn obstacles(world: &World, min_radius: f64) -> Obstacles {
    const CORNER_OFFSET: f64 = 1e-6;
    let (corners, corner_circles) = zone_corners(&world.zones, CORNER_OFFSET, min_radius);
    let mut circles = radar_circles(world, min_radius);
    circles.extend(corner_circles);
    Obstacles {
        circles,
        zones: world.zones.clone(),
        corners: if min_radius > 0.0 {
            Vec::new()
        } else {
            corners
        },
    }
}

/// The shortest path from `start` to `target` that enters none of `circles` (touching allowed),
/// with no limit on turns: tangent segments and arcs. None if the circles enclose an end.
pub fn shortest_path(start: Point, target: Point, ob: &Obstacles) -> Option<(Vec<Piece>, f64)> {
    let g = TangentGraph::new(start, target, ob)?;
    let (nodes, cost) = astar(
        g.points.len(),
        0,
        |s, out| out.extend(g.edges[s].iter().map(|&(n, c)| (n, c))),
        |s| g.points[s].dist(target),
        |s| s == 1,
    )?;
    Some((g.pieces(&nodes), cost))
}

/// The shortest path as `shortest_path`, restricted to one homotopy class: the order in which it
/// crosses the upward rays from `rays`' centres must reduce to `word` (see `signature`). A taut
/// path never crosses a ray back, so the search follows the prefixes of `word`.
pub fn shortest_path_in_class(
    start: Point,
    target: Point,
    ob: &Obstacles,
    rays: &[Circle],
    word: &[i64],
) -> Option<(Vec<Piece>, f64)> {
    let g = TangentGraph::new(start, target, ob)?;
    let len = word.len() + 1;
    // the ray crossings of every edge, in the order the edge is flown
    let crossings: Vec<Vec<Vec<i64>>> = (0..g.points.len())
        .map(|i| {
            g.edges[i]
                .iter()
                .map(|&(j, c)| {
                    let mut pts = Vec::new();
                    let piece = g.piece(i, j, c);
                    piece.sample(&mut pts);
                    pts.push(piece.end());
                    raw_crossings(&pts, rays)
                })
                .collect()
        })
        .collect();
    let (states, cost) = astar(
        g.points.len() * len,
        0,
        |s, out| {
            let (node, k0) = (s / len, s % len);
            for (e, &(j, c)) in g.edges[node].iter().enumerate() {
                let mut k = k0;
                let ok = crossings[node][e].iter().all(|&x| {
                    if k < word.len() && word[k] == x {
                        k += 1;
                        true
                    } else {
                        false
                    }
                });
                if ok {
                    out.push((j * len + k, c));
                }
            }
        },
        |s| g.points[s / len].dist(target),
        |s| s / len == 1 && s % len == word.len(),
    )?;
    let nodes: Vec<usize> = states.iter().map(|s| s / len).collect();
    Some((g.pieces(&nodes), cost))
}

/// The tangent graph of a set of obstacles between two end points.
struct TangentGraph {
    points: Vec<Point>,
    /// For tangent points, the circle and the angle on it.
    owner: Vec<Option<(usize, f64)>>,
    edges: Vec<Vec<(usize, f64)>>,
    circles: Vec<Circle>,
}

impl TangentGraph {
    /// The piece flown along the edge from `i` to `j` of cost `cost`.
    fn piece(&self, i: usize, j: usize, cost: f64) -> Piece {
        match (self.owner[i], self.owner[j]) {
            (Some((ci, ai)), Some((cj, aj))) if ci == cj => {
                let ccw = (aj - ai).rem_euclid(TAU);
                let r = self.circles[ci].radius;
                let to = if (cost - r * ccw).abs() <= 1e-9 * (1.0 + cost) {
                    ai + ccw
                } else {
                    ai - (TAU - ccw)
                };
                Piece::Arc {
                    center: self.circles[ci].center,
                    radius: r,
                    from: ai,
                    to,
                }
            }
            _ => Piece::Line(self.points[i], self.points[j]),
        }
    }

    /// The pieces of a node path, each along the cheapest edge between its two nodes.
    fn pieces(&self, nodes: &[usize]) -> Vec<Piece> {
        nodes
            .windows(2)
            .map(|w| {
                let cost = self.edges[w[0]]
                    .iter()
                    .filter(|(n, _)| *n == w[1])
                    .map(|(_, c)| *c)
                    .fold(f64::INFINITY, f64::min);
                self.piece(w[0], w[1], cost)
            })
            .collect()
    }

    fn new(start: Point, target: Point, ob: &Obstacles) -> Option<TangentGraph> {
        let circles = &ob.circles;
        // nodes: 0 start, 1 target, the zone corners, then tangent points (circle, angle)
        let mut points: Vec<Point> = vec![start, target];
        points.extend_from_slice(&ob.corners);
        let ends = points.len();
        let mut owner: Vec<Option<(usize, f64)>> = vec![None; ends];
        let mut edges: Vec<Vec<(usize, f64)>> = vec![Vec::new(); ends];
        let add_point = |points: &mut Vec<Point>,
                         owner: &mut Vec<Option<(usize, f64)>>,
                         edges: &mut Vec<Vec<(usize, f64)>>,
                         c: usize,
                         angle: f64| {
            let angle = angle.rem_euclid(TAU);
            points.push(on_circle(&circles[c], angle));
            owner.push(Some((c, angle)));
            edges.push(Vec::new());
            points.len() - 1
        };
        let connect = |edges: &mut Vec<Vec<(usize, f64)>>, points: &[Point], i: usize, j: usize| {
            if segment_clear(points[i], points[j], ob) {
                let d = points[i].dist(points[j]);
                edges[i].push((j, d));
                edges[j].push((i, d));
            }
        };
        for i in 0..ends {
            for j in i + 1..ends {
                connect(&mut edges, &points, i, j);
            }
        }
        // tangents from the end points and corners
        for end in 0..ends {
            for (c, circle) in circles.iter().enumerate() {
                let d = points[end].dist(circle.center);
                if d <= circle.radius {
                    if end < 2 {
                        return None;
                    }
                    continue;
                }
                let base = (points[end].y - circle.center.y).atan2(points[end].x - circle.center.x);
                let alpha = (circle.radius / d).acos();
                for s in [-1.0, 1.0] {
                    let p = add_point(&mut points, &mut owner, &mut edges, c, base + s * alpha);
                    connect(&mut edges, &points, end, p);
                }
            }
        }
        // common tangents between pairs of circles
        for i in 0..circles.len() {
            for j in i + 1..circles.len() {
                let (a, b) = (circles[i], circles[j]);
                let d = a.center.dist(b.center);
                let phi = (b.center.y - a.center.y).atan2(b.center.x - a.center.x);
                let mut pairs = Vec::new();
                if d > (a.radius - b.radius).abs() {
                    let beta = ((a.radius - b.radius) / d).acos();
                    pairs.extend([(phi + beta, phi + beta), (phi - beta, phi - beta)]);
                }
                if d > a.radius + b.radius {
                    let beta = ((a.radius + b.radius) / d).acos();
                    pairs.extend([(phi + beta, phi + beta + PI), (phi - beta, phi - beta + PI)]);
                }
                for (ta, tb) in pairs {
                    let p = add_point(&mut points, &mut owner, &mut edges, i, ta);
                    let q = add_point(&mut points, &mut owner, &mut edges, j, tb);
                    connect(&mut edges, &points, p, q);
                }
            }
        }
        // arcs between neighbouring tangent points of each circle
        for (c, circle) in circles.iter().enumerate() {
            let mut on: Vec<(f64, usize)> = owner
                .iter()
                .enumerate()
                .filter_map(|(n, o)| o.filter(|(k, _)| *k == c).map(|(_, a)| (a, n)))
                .collect();
            on.sort_by(|x, y| x.0.total_cmp(&y.0));
            for k in 0..on.len() {
                let (a0, n0) = on[k];
                let (mut a1, n1) = on[(k + 1) % on.len()];
                if k + 1 == on.len() {
                    a1 += TAU;
                }
                if n0 != n1 && arc_clear(c, a0, a1, ob) {
                    let len = circle.radius * (a1 - a0);
                    edges[n0].push((n1, len));
                    edges[n1].push((n0, len));
                }
            }
        }
        Some(TangentGraph {
            points,
            owner,
            edges,
            circles: circles.clone(),
        })
    }
}

/// The order in which a path crosses upward rays from each circle's centre, reduced by cancelling
/// a crossing and its immediate reversal: two paths between the same ends with equal signatures
/// pass the circles on the same sides (the same homotopy class).
pub fn signature(points: &[Point], circles: &[Circle]) -> Vec<i64> {
    let mut sig: Vec<i64> = Vec::new();
    for s in raw_crossings(points, circles) {
        if sig.last() == Some(&-s) {
            sig.pop();
        } else {
            sig.push(s);
        }
    }
    sig
}

/// Every crossing of an upward ray from a circle's centre, in order: +k (left to right) or -k
/// for circle k - 1.
fn raw_crossings(points: &[Point], circles: &[Circle]) -> Vec<i64> {
    let mut out: Vec<i64> = Vec::new();
    for w in points.windows(2) {
        let (a, b) = (w[0], w[1]);
        // the rays this segment crosses, in the order it crosses them
        let mut here: Vec<(f64, i64)> = Vec::new();
        for (k, c) in circles.iter().enumerate() {
            let (x, y0) = (c.center.x, c.center.y);
            if (a.x < x) != (b.x < x) {
                let t = (x - a.x) / (b.x - a.x);
                if a.y + t * (b.y - a.y) > y0 {
                    let id = k as i64 + 1;
                    here.push((t, if b.x > a.x { id } else { -id }));
                }
            }
        }
        here.sort_by(|p, q| p.0.total_cmp(&q.0));
        out.extend(here.into_iter().map(|(_, s)| s));
    }
    out
}

/// A fillet of a flyable trajectory: an arc of `radius` round `center`, degrees.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ArcSpec {
    pub center: [f64; 2],
    pub radius: f64,
    pub start_angle_deg: f64,
    pub end_angle_deg: f64,
}

/// A flyable trajectory: straight segments joined by arcs of at least R_min.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Trajectory {
    /// `tangent` (the shortest flyable path in the route's homotopy class) or `fillet`.
    pub source: String,
    /// Sampled points, cell units, at most 0.1 cell apart: on the straight segments, and round
    /// each arc on the outside (the legs between them are tangent to the arc or just outside it),
    /// so that the polyline through them keeps out of what the arcs keep out of.
    pub points: Vec<[f64; 2]>,
    pub arcs: Vec<ArcSpec>,
    pub length_km: f64,
    /// Route vertices left as corners because a fillet there would enter a radar area or zone.
    pub kept_vertices: Vec<usize>,
    /// True if the trajectory and the polyline through its points keep out of every radar area
    /// and no-fly zone and stay on the map.
    pub clear: bool,
    /// The straight segments and arcs themselves.
    #[serde(skip)]
    pub pieces: Vec<Piece>,
}

/// One waypoint of a trajectory flown as straight legs.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FlightPoint {
    /// Cell units.
    pub point: [f64; 2],
    /// The radius of the arc this waypoint rounds, cells; None on a straight segment.
    pub turn_radius: Option<f64>,
}

/// True if a leg of a flown polyline is on the map, out of every radar area and off every no-fly
/// zone, decided as the route checker decides it (no slack).
fn leg_clear(world: &World, a: Point, b: Point) -> bool {
    let map = &world.scenario.map;
    map.contains_point(a)
        && map.contains_point(b)
        && world.threats.segment_enters(a, b).is_none()
        && !world
            .zones
            .iter()
            .any(|z| geom::segment_touches_polygon(a, b, z))
}

/// The pieces as a polyline: the start, for each arc the vertices of a polygon circumscribed about
/// it (each leg tangent to the arc at the middle of its share, eq. s = R (sec(theta/2) - 1) for the
/// farthest a vertex lies outside), the end. Arcs get shares whose vertices lie at most
/// `max_deviation` outside the arc and whose legs turn by less than the UAV's turn limit, then
/// every leg longer than `max_leg` is split evenly. An arc whose legs are not clear (see
/// `leg_clear`) is refined: its legs moved `OUTSIDE` out, then its shares halved. Returns the points with the
/// radius of the arc each rounds; `Error::Limit` beyond `limit` points.
fn polyline(
    world: &World,
    pieces: &[Piece],
    max_deviation: f64,
    max_leg: f64,
    limit: usize,
) -> Result<Vec<FlightPoint>> {
    struct ArcShare {
        piece: usize,
        shares: usize,
        outside: f64,
    }
    // consecutive legs round an arc turn by twice the half share: keep that within the turn limit
    let by_turn = (0.99 * world.scenario.uav.turn_limit_deg.to_radians() / 2.0).min(FRAC_PI_4);
    let share_angle = |r: f64| {
        let by_deviation = if max_deviation.is_finite() {
            (r / (r + max_deviation)).acos()
        } else {
            FRAC_PI_4
        };
        let by_leg = if max_leg.is_finite() {
            (max_leg / (2.0 * r)).atan()
        } else {
            FRAC_PI_4
        };
        by_deviation.min(by_leg).min(by_turn)
    };
    let mut arcs: Vec<ArcShare> = Vec::new();
    let mut wanted = 2.0;
    for (k, p) in pieces.iter().enumerate() {
        if let Piece::Arc {
            radius, from, to, ..
        } = *p
        {
            let half = share_angle(radius);
            let n = ((to - from).abs() / (2.0 * half)).ceil().max(1.0);
            wanted += n;
            arcs.push(ArcShare {
                piece: k,
                shares: n.min(limit as f64) as usize,
                outside: 0.0,
            });
        }
    }
    let too_many = |n: f64| {
        Error::limit(
            &world.scenario.name,
            "trajectory",
            format!(
                "flying the trajectory's arcs within {} cells would take {n:.0} waypoints, more than \
                 {limit}; allow a larger deviation",
                max_deviation
            ),
        )
    };
    if wanted > limit as f64 {
        return Err(too_many(wanted));
    }
    // (point, arc share index) of the polyline before legs are split
    let build = |arcs: &[ArcShare]| -> Vec<(Point, Option<usize>)> {
        let mut out: Vec<(Point, Option<usize>)> = Vec::new();
        if let Some(first) = pieces.first() {
            out.push((first.at(0.0), None));
        }
        for (a, share) in arcs.iter().enumerate() {
            let Piece::Arc {
                center,
                radius,
                from,
                to,
            } = pieces[share.piece]
            else {
                unreachable!("arc shares index arcs")
            };
            let half = (to - from) / (2 * share.shares) as f64;
            let r = (radius + share.outside) / half.cos();
            for i in 0..share.shares {
                let angle = from + (2 * i + 1) as f64 * half;
                out.push((
                    Point::new(center.x + r * angle.cos(), center.y + r * angle.sin()),
                    Some(a),
                ));
            }
        }
        if let Some(last) = pieces.last() {
            out.push((last.end(), None));
        }
        out
    };
    let mut pts = build(&arcs);
    for _ in 0..REFINE_ROUNDS {
        let mut refine = vec![false; arcs.len()];
        for w in pts.windows(2) {
            let ((a, ia), (b, ib)) = (w[0], w[1]);
            if !leg_clear(world, a, b) {
                for k in [ia, ib].into_iter().flatten() {
                    refine[k] = true;
                }
            }
        }
        if !refine.contains(&true) {
            break;
        }
        for (share, _) in arcs.iter_mut().zip(&refine).filter(|(_, r)| **r) {
            let Piece::Arc { radius, .. } = pieces[share.piece] else {
                continue;
            };
            // first move the legs off the circle (rounding put one tangent leg inside), then
            // also halve the shares (a leg cuts something between the polygon and the arc)
            if share.outside == 0.0 {
                share.outside = OUTSIDE * radius.max(1.0);
            } else {
                share.shares *= 2;
                share.outside *= 2.0;
            }
        }
        let n: usize = arcs.iter().map(|a| a.shares).sum();
        if n + 2 > limit {
            break;
        }
        pts = build(&arcs);
    }
    let mut out: Vec<FlightPoint> = Vec::new();
    let radius_of = |a: Option<usize>| {
        a.and_then(|a| match pieces[arcs[a].piece] {
            Piece::Arc { radius, .. } => Some(radius),
            Piece::Line(..) => None,
        })
    };
    for (k, &(p, arc)) in pts.iter().enumerate() {
        if k > 0 && max_leg.is_finite() {
            let q = pts[k - 1].0;
            let n = (q.dist(p) / max_leg).ceil().max(1.0);
            if out.len() as f64 + n > limit as f64 {
                return Err(too_many(out.len() as f64 + n));
            }
            for i in 1..n as usize {
                let t = i as f64 / n;
                out.push(FlightPoint {
                    point: [q.x + t * (p.x - q.x), q.y + t * (p.y - q.y)],
                    turn_radius: None,
                });
            }
        }
        out.push(FlightPoint {
            point: [p.x, p.y],
            turn_radius: radius_of(arc),
        });
    }
    Ok(out)
}

impl Trajectory {
    /// Waypoints for an autopilot that flies straight legs between them: none lies farther than
    /// `max_deviation` cells outside an arc, and every leg keeps out of what the arcs keep out of
    /// (see `polyline`). `Error::Limit` if that would take more than `MAX_FLIGHT_POINTS`.
    pub fn flight_points(&self, world: &World, max_deviation: f64) -> Result<Vec<FlightPoint>> {
        if !(max_deviation > 0.0 && max_deviation.is_finite()) {
            return Err(Error::parameter(
                "max_deviation",
                format!("must be a positive number of cells, got {max_deviation}"),
            ));
        }
        polyline(
            world,
            &self.pieces,
            max_deviation,
            f64::INFINITY,
            MAX_FLIGHT_POINTS,
        )
    }
}

/// True if the arc enters the circle (`center`, `radius`): exact, from the distance of the
/// circle's centre to the arc.
fn arc_enters_circle(piece: &Piece, center: Point, radius: f64) -> bool {
    let Some((c, r, covers)) = piece.arc_span() else {
        return false;
    };
    let d = c.dist(center);
    let nearest = if d > 0.0 && covers(center, 0.0) {
        (d - r).abs()
    } else {
        piece.at(0.0).dist(center).min(piece.at(1.0).dist(center))
    };
    nearest < radius - TOUCH
}

/// True if the arc shares a point with the closed polygon: an edge meets the arc, or the arc lies
/// inside (exact: line-circle intersections within the arc's span).
fn arc_touches_polygon(piece: &Piece, polygon: &[Point]) -> bool {
    let Some((c, r, covers)) = piece.arc_span() else {
        return false;
    };
    let on_arc = |p: Point| covers(p, 1e-12);
    if geom::point_in_polygon(piece.at(0.5), polygon) {
        return true;
    }
    let n = polygon.len();
    (0..n).any(|i| {
        let (a, b) = (polygon[i], polygon[(i + 1) % n]);
        let (dx, dy) = (b.x - a.x, b.y - a.y);
        let (fx, fy) = (a.x - c.x, a.y - c.y);
        let qa = dx * dx + dy * dy;
        let qb = 2.0 * (fx * dx + fy * dy);
        let qc = fx * fx + fy * fy - r * r;
        let disc = qb * qb - 4.0 * qa * qc;
        if qa == 0.0 || disc < 0.0 {
            return false;
        }
        let root = disc.sqrt();
        [(-qb - root) / (2.0 * qa), (-qb + root) / (2.0 * qa)]
            .iter()
            .any(|&t| (0.0..=1.0).contains(&t) && on_arc(Point::new(a.x + t * dx, a.y + t * dy)))
    })
}

/// True if a piece stays on the map, out of every radar area and off every no-fly zone (exactly;
/// touching a radar circle is allowed, touching a zone is not).
fn piece_clear(world: &World, piece: &Piece) -> bool {
    let map = &world.scenario.map;
    let mut pts = Vec::new();
    piece.sample(&mut pts);
    pts.push(piece.end());
    if !pts.iter().all(|p| map.contains_point(*p)) {
        return false;
    }
    let radars_ok = world.threats.radars.iter().all(|r| match *piece {
        Piece::Line(a, b) => !geom::segment_enters_circle(a, b, r.center, r.radius - TOUCH),
        Piece::Arc { .. } => !arc_enters_circle(piece, r.center, r.radius),
    });
    radars_ok
        && !world.zones.iter().any(|z| match *piece {
            Piece::Line(a, b) => geom::segment_touches_polygon(a, b, z),
            Piece::Arc { .. } => arc_touches_polygon(piece, z),
        })
}

fn to_trajectory(pieces: &[Piece], source: &str, kept: Vec<usize>, world: &World) -> Trajectory {
    // within SAMPLE_CELLS, arcs get about 1 / (8 R) cells of deviation (see `polyline`)
    let pts: Vec<Point> = polyline(world, pieces, f64::INFINITY, SAMPLE_CELLS, usize::MAX)
        .map(|f| {
            f.iter()
                .map(|p| Point::new(p.point[0], p.point[1]))
                .collect()
        })
        .unwrap_or_default();
    let clear = pieces.iter().all(|p| piece_clear(world, p))
        && pts.len() >= 2
        && pts.windows(2).all(|w| leg_clear(world, w[0], w[1]));
    let arcs = pieces
        .iter()
        .filter_map(|p| match *p {
            Piece::Arc {
                center,
                radius,
                from,
                to,
            } => Some(ArcSpec {
                center: [center.x, center.y],
                radius,
                start_angle_deg: from.to_degrees(),
                end_angle_deg: to.to_degrees(),
            }),
            Piece::Line(..) => None,
        })
        .collect();
    Trajectory {
        source: source.to_string(),
        points: pts.iter().map(|p| [p.x, p.y]).collect(),
        arcs,
        length_km: pieces.iter().map(Piece::length).sum::<f64>() * world.scenario.map.cell_km,
        kept_vertices: kept,
        clear,
        pieces: pieces.to_vec(),
    }
}

/// The radar circles of a world, optionally inflated to at least `min_radius`.
pub fn radar_circles(world: &World, min_radius: f64) -> Vec<Circle> {
    world
        .threats
        .radars
        .iter()
        .map(|r| Circle {
            center: r.center,
            radius: r.radius.max(min_radius),
        })
        .collect()
}

/// The continuous lower bound: the shortest path keeping out of the radar circles and zones,
/// with no turn limit, cells.
pub fn bound_length(world: &World) -> Option<f64> {
    let s = &world.scenario;
    shortest_path(s.start_point(), s.target_point(), &obstacles(world, 0.0)).map(|(_, l)| l)
}

/// Circular fillets of radius `r` at the route's heading changes; consecutive turns too close for
/// separate fillets are merged into one at the crossing of the outer segments' lines.
fn fillets(route: &[Point], r: f64, world: &World) -> (Vec<Piece>, Vec<usize>) {
    // drop collinear vertices
    let mut v: Vec<(Point, usize)> = vec![(route[0], 0)];
    for i in 1..route.len() - 1 {
        let (a, b, c) = (v.last().unwrap().0, route[i], route[i + 1]);
        let cross = (b.x - a.x) * (c.y - b.y) - (b.y - a.y) * (c.x - b.x);
        if cross.abs() > 1e-12 {
            v.push((b, i));
        }
    }
    v.push((route[route.len() - 1], route.len() - 1));
    let heading = |a: Point, b: Point| (b.y - a.y).atan2(b.x - a.x);
    let mut pieces = Vec::new();
    let mut kept = Vec::new();
    let mut cursor = v[0].0;
    let mut i = 1;
    while i < v.len() - 1 {
        // grow a group of same-direction turns while their fillets would overlap
        let mut j = i;
        let fillet_at = |i: usize, j: usize| -> Option<(Point, f64, f64, f64, Point, Point)> {
            let (p0, p1) = (v[i - 1].0, v[i].0);
            let (q0, q1) = (v[j].0, v[j + 1].0);
            let (h0, h1) = (heading(p0, p1), heading(q0, q1));
            let turn = (h1 - h0 + PI).rem_euclid(TAU) - PI;
            if turn.abs() < 1e-12 || turn.abs() >= PI - 1e-9 {
                return None;
            }
            // the corner: crossing of the incoming and outgoing lines
            let (d0, d1) = ((h0.cos(), h0.sin()), (h1.cos(), h1.sin()));
            let den = d0.0 * d1.1 - d0.1 * d1.0;
            let t = ((q0.x - p0.x) * d1.1 - (q0.y - p0.y) * d1.0) / den;
            let corner = Point::new(p0.x + t * d0.0, p0.y + t * d0.1);
            let tangent = r * (turn.abs() / 2.0).tan();
            let entry = Point::new(corner.x - tangent * d0.0, corner.y - tangent * d0.1);
            let exit = Point::new(corner.x + tangent * d1.0, corner.y + tangent * d1.1);
            let side = turn.signum();
            let center = Point::new(entry.x - side * r * d0.1, entry.y + side * r * d0.0);
            let from = (entry.y - center.y).atan2(entry.x - center.x);
            Some((center, from, from + turn, turn, entry, exit))
        };
        let fits = |i: usize, j: usize, entry: Point, exit: Point| {
            // the entry lies on the incoming segment after the cursor, the exit on the outgoing one
            let on = |a: Point, b: Point, p: Point| {
                let (dx, dy) = (b.x - a.x, b.y - a.y);
                let t = ((p.x - a.x) * dx + (p.y - a.y) * dy) / (dx * dx + dy * dy);
                (-1e-9..=1.0 + 1e-9).contains(&t)
            };
            on(cursor, v[i].0, entry) && on(v[j].0, v[j + 1].0, exit)
        };
        let mut chosen = None;
        loop {
            if let Some(f) = fillet_at(i, j)
                && fits(i, j, f.4, f.5)
            {
                chosen = Some(f);
                break;
            }
            if j + 1 >= v.len() - 1 {
                break;
            }
            j += 1;
        }
        match chosen {
            Some((center, from, to, _, entry, exit)) => {
                let arc = Piece::Arc {
                    center,
                    radius: r,
                    from,
                    to,
                };
                let safe =
                    piece_clear(world, &Piece::Line(cursor, entry)) && piece_clear(world, &arc);
                if safe {
                    pieces.push(Piece::Line(cursor, entry));
                    pieces.push(arc);
                    cursor = exit;
                    i = j + 1;
                    continue;
                }
                kept.push(v[i].1);
            }
            None => kept.push(v[i].1),
        }
        pieces.push(Piece::Line(cursor, v[i].0));
        cursor = v[i].0;
        i += 1;
    }
    pieces.push(Piece::Line(cursor, v[v.len() - 1].0));
    (pieces, kept)
}

/// The flyable trajectory of a lattice route (cell units, start to target).
pub fn trajectory(world: &World, route: &[Point]) -> Trajectory {
    let s = &world.scenario;
    let r_min = s.uav.r_min_km() / s.map.cell_km;
    // the sides of every radar and zone (a zone by a ray from its centroid) the route passes
    let mut rays = radar_circles(world, 0.0);
    rays.extend(world.zones.iter().map(|z| Circle {
        center: Point::new(
            z.iter().map(|p| p.x).sum::<f64>() / z.len() as f64,
            z.iter().map(|p| p.y).sum::<f64>() / z.len() as f64,
        ),
        radius: 0.0,
    }));
    let word = signature(route, &rays);
    let flyable = obstacles(world, r_min);
    if let Some((pieces, _)) =
        shortest_path_in_class(s.start_point(), s.target_point(), &flyable, &rays, &word)
    {
        let t = to_trajectory(&pieces, "tangent", Vec::new(), world);
        let starts_right = match pieces.first() {
            Some(Piece::Line(a, b)) => s
                .uav
                .start_heading_allowed(geom::heading_deg(b.x - a.x, b.y - a.y)),
            _ => false,
        };
        if t.clear && starts_right && t.arcs.iter().all(|a| a.radius >= r_min - 1e-9) {
            return t;
        }
    }
    let (pieces, kept) = fillets(route, r_min, world);
    to_trajectory(&pieces, "fillet", kept, world)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn one_circle(x: f64, y: f64, radius: f64) -> Obstacles {
        Obstacles {
            circles: vec![Circle {
                center: Point::new(x, y),
                radius,
            }],
            ..Obstacles::default()
        }
    }

    #[test]
    fn straight_when_nothing_is_in_the_way() {
        let ob = one_circle(5.0, 5.0, 1.0);
        let (pieces, len) =
            shortest_path(Point::new(0.0, 0.0), Point::new(10.0, 0.0), &ob).unwrap();
        assert_eq!(pieces.len(), 1);
        assert!((len - 10.0).abs() < 1e-12);
    }

    #[test]
    fn round_one_circle_is_tangent_arc_tangent() {
        // from (-2, 0) to (2, 0) round the unit circle at the origin: two tangents of sqrt(3) and
        // an arc of 60 degrees
        let ob = one_circle(0.0, 0.0, 1.0);
        let (pieces, len) =
            shortest_path(Point::new(-2.0, 0.0), Point::new(2.0, 0.0), &ob).unwrap();
        let expected = 2.0 * 3f64.sqrt() + PI / 3.0;
        assert!((len - expected).abs() < 1e-9, "{len} vs {expected}");
        assert_eq!(pieces.len(), 3);
        let sum: f64 = pieces.iter().map(Piece::length).sum();
        assert!((sum - len).abs() < 1e-9);
    }

    #[test]
    fn signatures_tell_the_sides_apart() {
        let c = [Circle {
            center: Point::new(0.0, 0.0),
            radius: 1.0,
        }];
        let above = [
            Point::new(-2.0, 0.0),
            Point::new(0.0, 2.0),
            Point::new(2.0, 0.0),
        ];
        let below = [
            Point::new(-2.0, 0.0),
            Point::new(0.0, -2.0),
            Point::new(2.0, 0.0),
        ];
        assert_ne!(signature(&above, &c), signature(&below, &c));
        let above2 = [
            Point::new(-2.0, 0.0),
            Point::new(-1.0, 3.0),
            Point::new(2.0, 0.0),
        ];
        assert_eq!(signature(&above, &c), signature(&above2, &c));
    }
}
