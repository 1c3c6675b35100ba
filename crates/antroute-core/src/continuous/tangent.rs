//! The tangent graph, its A* search (also within one homotopy class), its limits and signatures.

use super::index::*;
use super::*;

/// The shortest path from `start` to `target` that enters none of `circles` (touching allowed),
/// with no limit on turns: tangent segments and arcs. None if the circles enclose an end, or if
/// the graph would exceed its limits (see `try_shortest_path`).
pub fn shortest_path(start: Point, target: Point, ob: &Obstacles) -> Option<(Vec<Piece>, f64)> {
    let limits = Limits::NONE;
    try_shortest_path(start, target, ob, &limits).ok().flatten()
}

/// `shortest_path`, or `Error::Limit` naming the tangent graph when it would exceed
/// `MAX_TANGENT_TESTS` or `MAX_GRAPH_NODES`, or when the budget is spent.
pub fn try_shortest_path(
    start: Point,
    target: Point,
    ob: &Obstacles,
    limits: &Limits,
) -> Result<Option<(Vec<Piece>, f64)>> {
    search(start, target, ob, false, limits)
}

/// `shortest_path` over a graph that keeps every tangent point and tests every obstacle for every
/// segment and arc (no index): the slow reference the indexed graph is checked against.
#[doc(hidden)]
pub fn shortest_path_reference(
    start: Point,
    target: Point,
    ob: &Obstacles,
) -> Option<(Vec<Piece>, f64)> {
    let limits = Limits::NONE;
    search(start, target, ob, true, &limits).ok().flatten()
}

pub(super) fn search(
    start: Point,
    target: Point,
    ob: &Obstacles,
    brute: bool,
    limits: &Limits,
) -> Result<Option<(Vec<Piece>, f64)>> {
    let Some(g) = TangentGraph::new(start, target, ob, brute, limits)? else {
        return Ok(None);
    };
    let mut expanded = 0usize;
    let mut spent = None;
    let found = astar(
        g.points.len(),
        0,
        |s, out| {
            expanded += 1;
            if expanded.is_multiple_of(4096) && spent.is_none() {
                spent = limits.check().err();
            }
            if spent.is_none() {
                out.extend(g.edges[s].iter().map(|&(n, c)| (n, c)));
            }
        },
        |s| g.points[s].dist(target),
        |s| s == 1,
    );
    if let Some(e) = spent {
        return Err(e);
    }
    Ok(found.map(|(nodes, cost)| (g.pieces(&nodes), cost)))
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
    let limits = Limits::NONE;
    try_shortest_path_in_class(start, target, ob, rays, word, &limits)
        .ok()
        .flatten()
}

/// `shortest_path_in_class` over the reference graph (see `shortest_path_reference`).
#[doc(hidden)]
pub fn shortest_path_in_class_reference(
    start: Point,
    target: Point,
    ob: &Obstacles,
    rays: &[Circle],
    word: &[i64],
) -> Option<(Vec<Piece>, f64)> {
    let limits = Limits::NONE;
    search_in_class(start, target, ob, rays, word, true, &limits)
        .ok()
        .flatten()
}

/// `shortest_path_in_class`, or `Error::Limit` as `try_shortest_path`, and when the search's
/// states (tangent points x prefixes of `word`) would exceed `MAX_CLASS_STATES`.
pub fn try_shortest_path_in_class(
    start: Point,
    target: Point,
    ob: &Obstacles,
    rays: &[Circle],
    word: &[i64],
    limits: &Limits,
) -> Result<Option<(Vec<Piece>, f64)>> {
    search_in_class(start, target, ob, rays, word, false, limits)
}

pub(super) fn search_in_class(
    start: Point,
    target: Point,
    ob: &Obstacles,
    rays: &[Circle],
    word: &[i64],
    brute: bool,
    limits: &Limits,
) -> Result<Option<(Vec<Piece>, f64)>> {
    let Some(g) = TangentGraph::new(start, target, ob, brute, limits)? else {
        return Ok(None);
    };
    let len = word.len() + 1;
    let states = g.points.len().saturating_mul(len);
    if states > MAX_CLASS_STATES {
        return Err(limits.error(format!(
            "{STAGE}'s search in the route's homotopy class would have {states} states \
             ({} tangent points x {len} prefixes of the route's side word), more than \
             {MAX_CLASS_STATES}; use fewer radars, or plan without the trajectory",
            g.points.len()
        )));
    }
    let rays = Rays::new(rays);
    // the ray crossings of every edge, in the order the edge is flown: found when its node is
    // first expanded
    let mut crossings: Vec<Option<Vec<Vec<i64>>>> = vec![None; g.points.len()];
    let mut expanded = 0usize;
    let mut spent = None;
    let found = astar(
        states,
        0,
        |s, out| {
            expanded += 1;
            if expanded.is_multiple_of(4096) && spent.is_none() {
                spent = limits.check().err();
            }
            if spent.is_some() {
                return;
            }
            let (node, k0) = (s / len, s % len);
            let crossed = crossings[node].get_or_insert_with(|| {
                g.edges[node]
                    .iter()
                    .map(|&(j, c)| {
                        let mut pts = Vec::new();
                        let piece = g.piece(node, j, c);
                        piece.sample(&mut pts);
                        pts.push(piece.end());
                        rays.crossings(&pts)
                    })
                    .collect()
            });
            for (e, &(j, c)) in g.edges[node].iter().enumerate() {
                let mut k = k0;
                let ok = crossed[e].iter().all(|&x| {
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
    );
    if let Some(e) = spent {
        return Err(e);
    }
    Ok(found.map(|(states, cost)| {
        let nodes: Vec<usize> = states.iter().map(|s| s / len).collect();
        (g.pieces(&nodes), cost)
    }))
}

/// The tangent graph of a set of obstacles between two end points.
pub(super) struct TangentGraph {
    points: Vec<Point>,
    /// For tangent points, the circle and the angle on it.
    owner: Vec<Option<(usize, f64)>>,
    edges: Vec<Vec<(usize, f64)>>,
    circles: Vec<Circle>,
}

impl TangentGraph {
    /// The piece flown along the edge from `i` to `j` of cost `cost`.
    pub(super) fn piece(&self, i: usize, j: usize, cost: f64) -> Piece {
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

    /// The pieces of a node path, each along the cheapest edge between its two nodes; arcs that
    /// continue one another round the same circle are one arc.
    pub(super) fn pieces(&self, nodes: &[usize]) -> Vec<Piece> {
        let mut out: Vec<Piece> = Vec::new();
        for w in nodes.windows(2) {
            let cost = self.edges[w[0]]
                .iter()
                .filter(|(n, _)| *n == w[1])
                .map(|(_, c)| *c)
                .fold(f64::INFINITY, f64::min);
            let piece = self.piece(w[0], w[1], cost);
            if let (
                Some(Piece::Arc {
                    center,
                    radius,
                    from,
                    to,
                }),
                Piece::Arc {
                    center: c2,
                    radius: r2,
                    from: f2,
                    to: t2,
                },
            ) = (out.last().copied(), piece)
                && center == c2
                && radius == r2
                && (to - from) * (t2 - f2) > 0.0
            {
                // the second starts where the first ends, up to a whole turn
                let to = to + (t2 - f2);
                *out.last_mut().unwrap() = Piece::Arc {
                    center,
                    radius,
                    from,
                    to,
                };
                continue;
            }
            out.push(piece);
        }
        out
    }

    /// The graph: start (node 0), target (node 1), the zone corners, and tangent points on the
    /// circles; edges along clear tangent segments and clear arcs between neighbouring tangent
    /// points of a circle. Indexed, only tangent points of clear segments are kept (an arc across
    /// a dropped point is the two arcs either side of it) and every test reads the index;
    /// `brute` keeps every tangent point and tests every obstacle (the reference). None if a
    /// circle holds an end; `Error::Limit` before a graph over the limits is built, or when the
    /// budget is spent while it is.
    pub(super) fn new(
        start: Point,
        target: Point,
        ob: &Obstacles,
        brute: bool,
        limits: &Limits,
    ) -> Result<Option<TangentGraph>> {
        let circles = &ob.circles;
        let nc = circles.len();
        let ends = 2 + ob.corners.len();
        let tests = tangent_tests(ends, nc);
        if tests > MAX_TANGENT_TESTS as f64 {
            return Err(limits.error(format!(
                "{STAGE} would test {} tangents between {nc} circles and {} corners, more than \
                 {MAX_TANGENT_TESTS}; use fewer radars or zone corners, or plan without the \
                 trajectory",
                crate::error::num(tests.round()),
                ends - 2
            )));
        }
        if circles
            .iter()
            .any(|c| start.dist(c.center) <= c.radius || target.dist(c.center) <= c.radius)
        {
            return Ok(None);
        }
        let index = (!brute).then(|| Index::new(ob, clearance::TANGENT));
        let clear = |a: Point, b: Point| match &index {
            Some(ix) => ix.segment_clear(a, b, ob),
            None => segment_clear_brute(a, b, ob),
        };
        let mut g = TangentGraph {
            points: vec![start, target],
            owner: vec![None; 2],
            edges: vec![Vec::new(); 2],
            circles: circles.clone(),
        };
        g.points.extend_from_slice(&ob.corners);
        g.owner.resize(ends, None);
        g.edges.resize(ends, Vec::new());
        // tangent points of each circle, for the arcs
        let mut on: Vec<Vec<(f64, usize)>> = vec![Vec::new(); nc];
        let mut add = |g: &mut TangentGraph, c: usize, angle: f64| -> Result<usize> {
            let angle = angle.rem_euclid(TAU);
            if g.points.len() >= MAX_GRAPH_NODES {
                return Err(limits.error(format!(
                    "{STAGE} would hold more than {MAX_GRAPH_NODES} tangent points ({nc} \
                     circles, {} corners); use fewer radars or zone corners, or plan without the \
                     trajectory",
                    ends - 2
                )));
            }
            g.points.push(on_circle(&circles[c], angle));
            g.owner.push(Some((c, angle)));
            g.edges.push(Vec::new());
            on[c].push((angle, g.points.len() - 1));
            Ok(g.points.len() - 1)
        };
        let link = |g: &mut TangentGraph, i: usize, j: usize, d: Option<f64>| {
            let d = d.unwrap_or_else(|| g.points[i].dist(g.points[j]));
            g.edges[i].push((j, d));
            g.edges[j].push((i, d));
        };
        for i in 0..ends {
            limits.check()?;
            for j in i + 1..ends {
                if clear(g.points[i], g.points[j]) {
                    link(&mut g, i, j, None);
                }
            }
        }
        // tangents from the end points and corners
        for end in 0..ends {
            limits.check()?;
            let e = g.points[end];
            for (c, circle) in circles.iter().enumerate() {
                let d = e.dist(circle.center);
                if d <= circle.radius {
                    continue;
                }
                let base = (e.y - circle.center.y).atan2(e.x - circle.center.x);
                let alpha = (circle.radius / d).acos();
                for s in [-1.0, 1.0] {
                    let angle = base + s * alpha;
                    let p = on_circle(circle, angle.rem_euclid(TAU));
                    let ok = clear(e, p);
                    if ok || brute {
                        let n = add(&mut g, c, angle)?;
                        if ok {
                            link(&mut g, end, n, None);
                        }
                    }
                }
            }
        }
        // common tangents between pairs of circles
        for i in 0..nc {
            limits.check()?;
            for j in i + 1..nc {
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
                    let (p, q) = (
                        on_circle(&a, ta.rem_euclid(TAU)),
                        on_circle(&b, tb.rem_euclid(TAU)),
                    );
                    let ok = clear(p, q);
                    if ok || brute {
                        let (np, nq) = (add(&mut g, i, ta)?, add(&mut g, j, tb)?);
                        if ok {
                            link(&mut g, np, nq, None);
                        }
                    }
                }
            }
        }
        // arcs between neighbouring tangent points of each circle
        for (c, circle) in circles.iter().enumerate() {
            if c.is_multiple_of(256) {
                limits.check()?;
            }
            let on = &mut on[c];
            on.sort_by(|x, y| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1)));
            for k in 0..on.len() {
                let (a0, n0) = on[k];
                let (mut a1, n1) = on[(k + 1) % on.len()];
                if k + 1 == on.len() {
                    a1 += TAU;
                }
                if n0 == n1 {
                    continue;
                }
                let piece = Piece::Arc {
                    center: circle.center,
                    radius: circle.radius,
                    from: a0,
                    to: a1,
                };
                let ok = match &index {
                    Some(ix) => ix.arc_clear(c, &piece, ob),
                    None => arc_clear_brute(c, &piece, ob),
                };
                if ok {
                    link(&mut g, n0, n1, Some(circle.radius * (a1 - a0)));
                }
            }
        }
        Ok(Some(g))
    }
}

/// The stage the trajectory's limits name.
pub(super) const STAGE: &str = "the trajectory's tangent graph";
/// Most tangent segments the tangent graph tests (every pair of circles has up to four): about
/// 7,000 circles, some 25 s at the 0.25 us a test takes on 5,000 radars of a 128 x 128 map.
pub const MAX_TANGENT_TESTS: u64 = 100_000_000;
/// Most tangent points the tangent graph holds (about 100 bytes each with their edges).
pub const MAX_GRAPH_NODES: usize = 16_000_000;
/// Most states of the search in one homotopy class (tangent points x prefixes of the route's
/// signature; 13 bytes each).
pub const MAX_CLASS_STATES: usize = 160_000_000;

/// The tangent segments a graph of `ends` end points and corners and `circles` circles tests.
pub fn tangent_tests(ends: usize, circles: usize) -> f64 {
    let (e, c) = (ends as f64, circles as f64);
    e * (e - 1.0) / 2.0 + 2.0 * e * c + 2.0 * c * (c - 1.0)
}

/// What bounds the building and the search of a tangent graph: the scenario named in the errors
/// and an optional budget (time limit and stop flag), checked between rows of tangents and every
/// few thousand search states.
pub struct Limits<'a> {
    pub source: &'a str,
    pub budget: Option<&'a Budget>,
}

impl Limits<'_> {
    /// No budget and no source to name: the infallible entry points, which answer "no path"
    /// where the bounded ones give an error.
    pub const NONE: Limits<'static> = Limits {
        source: "",
        budget: None,
    };

    pub(super) fn error(&self, message: String) -> Error {
        Error::limit(self.source, "trajectory", message)
    }

    pub(super) fn check(&self) -> Result<()> {
        match self.budget.and_then(Budget::spent) {
            None => Ok(()),
            Some(why) => Err(self.error(format!(
                "{STAGE} was stopped ({}) before it was complete; allow more time, or plan \
                 without the trajectory",
                match why {
                    Termination::Interrupted => "interrupted",
                    _ => "the time limit passed",
                }
            ))),
        }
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
pub(super) fn raw_crossings(points: &[Point], circles: &[Circle]) -> Vec<i64> {
    Rays::new(circles).crossings(points)
}

/// The upward rays from circles' centres, by the x of their centre.
pub(super) struct Rays {
    /// (x, y, circle index), by x.
    by_x: Vec<(f64, f64, usize)>,
}

impl Rays {
    pub(super) fn new(circles: &[Circle]) -> Rays {
        let mut by_x: Vec<(f64, f64, usize)> = circles
            .iter()
            .enumerate()
            .map(|(k, c)| (c.center.x, c.center.y, k))
            .collect();
        by_x.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.2.cmp(&b.2)));
        Rays { by_x }
    }

    /// See `raw_crossings`: a segment crosses the rays whose x lies in (min x, max x] of its ends
    /// (found by binary search); those crossed in one segment are ordered by where, then by index.
    pub(super) fn crossings(&self, points: &[Point]) -> Vec<i64> {
        let mut out: Vec<i64> = Vec::new();
        let mut here: Vec<(f64, usize, i64)> = Vec::new();
        for w in points.windows(2) {
            let (a, b) = (w[0], w[1]);
            let (lo, hi) = (a.x.min(b.x), a.x.max(b.x));
            let first = self.by_x.partition_point(|r| r.0 <= lo);
            here.clear();
            for &(x, y0, k) in &self.by_x[first..] {
                if hi < x {
                    break;
                }
                if (a.x < x) != (b.x < x) {
                    let t = (x - a.x) / (b.x - a.x);
                    if a.y + t * (b.y - a.y) > y0 {
                        let id = k as i64 + 1;
                        here.push((t, k, if b.x > a.x { id } else { -id }));
                    }
                }
            }
            here.sort_by(|p, q| p.0.total_cmp(&q.0).then(p.1.cmp(&q.1)));
            out.extend(here.iter().map(|&(_, _, s)| s));
        }
        out
    }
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
