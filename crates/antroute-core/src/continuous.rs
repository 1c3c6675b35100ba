//! Continuous routes past the lattice: the exact shortest path that keeps out of a set of circles
//! (a tangent graph: tangent segments between circles and arcs along them, searched with A*), and
//! the flyable trajectory of a lattice route (that path over circles inflated to at least R_min,
//! when it stays in the route's homotopy class, otherwise circular fillets at the route's
//! vertices). A trajectory is flown as a polyline whose legs stay outside its arcs (`polyline`):
//! a leg inside an arc along a radar circle would cut into the radar area.

use crate::clearance;
use crate::error::{Error, Result};
use crate::executor::{Budget, Termination};
use crate::geom::{self, Point};
use crate::planner::search::astar;
use crate::world::World;
use serde::Serialize;
use std::cell::RefCell;
use std::f64::consts::{FRAC_PI_4, PI, TAU};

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

/// True if the segment enters no circle (touching allowed) and touches no zone, testing every
/// obstacle: the reference the index is checked against.
fn segment_clear_brute(a: Point, b: Point, ob: &Obstacles) -> bool {
    ob.circles
        .iter()
        .all(|c| !clearance::enters_circle(a, b, c.center, c.radius, clearance::TANGENT))
        && !ob.zones.iter().any(|z| clearance::touches_zone(a, b, z))
}

/// True if the arc of circle `c` enters no other circle and touches no zone, testing every
/// obstacle.
fn arc_clear_brute(c: usize, piece: &Piece, ob: &Obstacles) -> bool {
    ob.circles
        .iter()
        .enumerate()
        .all(|(k, o)| k == c || !arc_enters_circle(piece, o.center, o.radius))
        && !ob.zones.iter().any(|z| arc_touches_polygon(piece, z))
}

/// Most cells of an obstacle index.
const MAX_INDEX_CELLS: usize = 1 << 22;

/// A uniform bucket grid over the obstacles: each cell lists the circles, zone edges and zones
/// (by their bounds) whose bounding box, widened by `margin`, overlaps it. A segment or an arc is
/// tested only against what lies in the cells it passes, with the same exact predicates as a test
/// against everything: an obstacle outside those cells is farther than `margin` from it.
struct Index {
    x0: f64,
    y0: f64,
    cell: f64,
    cols: usize,
    rows: usize,
    margin: f64,
    /// Items of cell k: `items[start[k]..start[k + 1]]`; circles `0..n_circles`, then edges, then
    /// zones.
    start: Vec<u32>,
    items: Vec<u32>,
    n_circles: usize,
    /// How far inside a circle a segment may reach (`clearance::TANGENT` for tangents, `EXACT` for flown legs).
    slack: f64,
    /// (zone, first vertex) of every zone edge; the edge runs to the next vertex.
    edges: Vec<(u32, u32)>,
    bands: Vec<Bands>,
    /// Items already tested by the current query: `seen[i] == stamp`.
    seen: RefCell<(Vec<u32>, u32)>,
}

/// A zone's edges by horizontal band, so that a point-in-polygon test reads only the edges whose
/// height range holds the point's (the others can neither cross its ray nor hold it).
struct Bands {
    min: Point,
    max: Point,
    height: f64,
    start: Vec<u32>,
    edges: Vec<u32>,
}

impl Bands {
    fn new(z: &[Point], margin: f64) -> Bands {
        let (x0, y0, x1, y1) = geom::bounds(z);
        let n = z.len();
        let count = n.clamp(1, 1 << 16);
        let height = (y1 - y0) / count as f64;
        let band = |y: f64| -> usize {
            if height > 0.0 {
                (((y - y0) / height).floor().max(0.0) as usize).min(count - 1)
            } else {
                0
            }
        };
        let mut lists: Vec<Vec<u32>> = vec![Vec::new(); count];
        for i in 0..n {
            let (a, b) = (z[i], z[(i + 1) % n]);
            for list in &mut lists[band(a.y.min(b.y) - margin)..=band(a.y.max(b.y) + margin)] {
                list.push(i as u32);
            }
        }
        let mut start = vec![0u32];
        let mut edges = Vec::new();
        for l in lists {
            edges.extend(l);
            start.push(edges.len() as u32);
        }
        Bands {
            min: Point::new(x0, y0),
            max: Point::new(x1, y1),
            height,
            start,
            edges,
        }
    }

    /// `geom::point_in_polygon(p, z)`, decided from the edges of p's band (which hold every edge
    /// whose y-range holds p's, as `geom::point_in_polygon_by` needs): outside the bounds
    /// above, below or to the right no edge holds p or crosses its ray to the right.
    fn contains(&self, p: Point, z: &[Point]) -> bool {
        if p.y < self.min.y || p.y > self.max.y || p.x > self.max.x {
            return false;
        }
        let count = self.start.len() - 1;
        let k = if self.height > 0.0 {
            (((p.y - self.min.y) / self.height).floor().max(0.0) as usize).min(count - 1)
        } else {
            0
        };
        let band = &self.edges[self.start[k] as usize..self.start[k + 1] as usize];
        geom::point_in_polygon_by(p, z, band.iter().map(|&i| i as usize))
    }
}

/// The bounds of an arc: its ends and the extreme points of its circle within its span.
fn arc_bounds(piece: &Piece) -> (Point, Point) {
    let (a, b) = (piece.at(0.0), piece.at(1.0));
    let mut lo = Point::new(a.x.min(b.x), a.y.min(b.y));
    let mut hi = Point::new(a.x.max(b.x), a.y.max(b.y));
    if let Some((c, r, covers)) = piece.arc_span() {
        for (dx, dy) in [(1.0, 0.0), (0.0, 1.0), (-1.0, 0.0), (0.0, -1.0)] {
            let p = Point::new(c.x + r * dx, c.y + r * dy);
            if covers(p, 1e-9) {
                lo = Point::new(lo.x.min(p.x), lo.y.min(p.y));
                hi = Point::new(hi.x.max(p.x), hi.y.max(p.y));
            }
        }
    }
    (lo, hi)
}

impl Index {
    fn new(ob: &Obstacles, slack: f64) -> Index {
        let mut boxes: Vec<(Point, Point)> = ob
            .circles
            .iter()
            .map(|c| {
                (
                    Point::new(c.center.x - c.radius, c.center.y - c.radius),
                    Point::new(c.center.x + c.radius, c.center.y + c.radius),
                )
            })
            .collect();
        let mut edges = Vec::new();
        for (zi, z) in ob.zones.iter().enumerate() {
            for i in 0..z.len() {
                let (a, b) = (z[i], z[(i + 1) % z.len()]);
                boxes.push((
                    Point::new(a.x.min(b.x), a.y.min(b.y)),
                    Point::new(a.x.max(b.x), a.y.max(b.y)),
                ));
                edges.push((zi as u32, i as u32));
            }
        }
        for z in &ob.zones {
            let (x0, y0, x1, y1) = geom::bounds(z);
            boxes.push((Point::new(x0, y0), Point::new(x1, y1)));
        }
        let (mut lo, mut hi) = (
            Point::new(f64::INFINITY, f64::INFINITY),
            Point::new(f64::NEG_INFINITY, f64::NEG_INFINITY),
        );
        for (a, b) in &boxes {
            lo = Point::new(lo.x.min(a.x), lo.y.min(a.y));
            hi = Point::new(hi.x.max(b.x), hi.y.max(b.y));
        }
        let extent = [lo.x, lo.y, hi.x, hi.y]
            .iter()
            .map(|v| v.abs())
            .fold(0.0, f64::max);
        let margin = 1e-7 * (1.0 + extent);
        let bands = ob.zones.iter().map(|z| Bands::new(z, margin)).collect();
        let mut index = Index {
            x0: lo.x - 2.0 * margin,
            y0: lo.y - 2.0 * margin,
            cell: 1.0,
            cols: 0,
            rows: 0,
            margin,
            start: vec![0],
            items: Vec::new(),
            n_circles: ob.circles.len(),
            slack,
            edges,
            bands,
            seen: RefCell::new((vec![0; boxes.len()], 0)),
        };
        if boxes.is_empty() {
            return index;
        }
        let (w, h) = (hi.x - lo.x + 4.0 * margin, hi.y - lo.y + 4.0 * margin);
        // about one item per cell, then coarser while the items would be listed in too many
        // cells (large circles and zones) or the grid would have too many cells
        let mut cell = (w * h / boxes.len() as f64).sqrt().max(w.max(h) / 4096.0);
        loop {
            index.cell = cell;
            index.cols = (w / cell).ceil().max(1.0) as usize;
            index.rows = (h / cell).ceil().max(1.0) as usize;
            let cells = index.cols * index.rows;
            let listed: usize = boxes
                .iter()
                .map(|(a, b)| {
                    let ((c0, c1), (r0, r1)) = index.span(*a, *b);
                    (c1 - c0 + 1) * (r1 - r0 + 1)
                })
                .sum();
            if cells <= MAX_INDEX_CELLS && listed <= 16 * boxes.len() + cells {
                break;
            }
            cell *= 2.0;
        }
        let mut count = vec![0u32; index.cols * index.rows + 1];
        for (a, b) in &boxes {
            let ((c0, c1), (r0, r1)) = index.span(*a, *b);
            for r in r0..=r1 {
                for c in c0..=c1 {
                    count[r * index.cols + c + 1] += 1;
                }
            }
        }
        for k in 1..count.len() {
            count[k] += count[k - 1];
        }
        let mut fill = count.clone();
        let mut items = vec![0u32; *count.last().unwrap() as usize];
        for (i, (a, b)) in boxes.iter().enumerate() {
            let ((c0, c1), (r0, r1)) = index.span(*a, *b);
            for r in r0..=r1 {
                for c in c0..=c1 {
                    let k = r * index.cols + c;
                    items[fill[k] as usize] = i as u32;
                    fill[k] += 1;
                }
            }
        }
        index.start = count;
        index.items = items;
        index
    }

    fn col(&self, x: f64) -> usize {
        (((x - self.x0) / self.cell).floor().max(0.0) as usize).min(self.cols.saturating_sub(1))
    }

    fn row(&self, y: f64) -> usize {
        (((y - self.y0) / self.cell).floor().max(0.0) as usize).min(self.rows.saturating_sub(1))
    }

    /// The columns and rows a box widened by the margin overlaps.
    fn span(&self, lo: Point, hi: Point) -> ((usize, usize), (usize, usize)) {
        let m = self.margin;
        (
            (self.col(lo.x - m), self.col(hi.x + m)),
            (self.row(lo.y - m), self.row(hi.y + m)),
        )
    }

    /// Calls `f` once for every item listed in the cells `cells` yields, until it returns false;
    /// false if it did.
    fn each_item(
        &self,
        cells: impl IntoIterator<Item = usize>,
        mut f: impl FnMut(usize) -> bool,
    ) -> bool {
        let mut seen = self.seen.borrow_mut();
        let (marks, stamp) = &mut *seen;
        *stamp = stamp.wrapping_add(1);
        if *stamp == 0 {
            marks.iter_mut().for_each(|m| *m = u32::MAX);
            *stamp = 1;
        }
        for k in cells {
            for &i in &self.items[self.start[k] as usize..self.start[k + 1] as usize] {
                if marks[i as usize] != *stamp {
                    marks[i as usize] = *stamp;
                    if !f(i as usize) {
                        return false;
                    }
                }
            }
        }
        true
    }

    /// The cells a segment may pass within the margin, row by row from `a` towards `b` (so that
    /// a blocked segment is found blocked near its start), made as they are read.
    fn segment_cells(&self, a: Point, b: Point) -> impl Iterator<Item = usize> + '_ {
        let m = self.margin;
        let (ylo, yhi) = (a.y.min(b.y) - m, a.y.max(b.y) + m);
        let (xlo, xhi) = (a.x.min(b.x) - m, a.x.max(b.x) + m);
        let (gx1, gy1) = (
            self.x0 + self.cols as f64 * self.cell,
            self.y0 + self.rows as f64 * self.cell,
        );
        let outside = self.cols == 0 || yhi < self.y0 || ylo > gy1 || xhi < self.x0 || xlo > gx1;
        let (dx, dy) = (b.x - a.x, b.y - a.y);
        let (r0, r1) = if outside {
            (1, 0)
        } else {
            (self.row(ylo), self.row(yhi))
        };
        let flat = dy == 0.0 || dy.abs() <= 1e-12 * (dx.abs() + dy.abs());
        (0..(r1 + 1).saturating_sub(r0)).flat_map(move |i| {
            let r = if dy >= 0.0 { r0 + i } else { r1 - i };
            let (x0, x1) = if flat {
                (xlo, xhi)
            } else {
                let (s0, s1) = (
                    (self.y0 + r as f64 * self.cell - m).max(ylo),
                    (self.y0 + (r + 1) as f64 * self.cell + m).min(yhi),
                );
                let (t0, t1) = ((s0 - a.y) / dy, (s1 - a.y) / dy);
                let (t0, t1) = (t0.min(t1).clamp(0.0, 1.0), t0.max(t1).clamp(0.0, 1.0));
                let (p, q) = (a.x + dx * t0, a.x + dx * t1);
                (p.min(q) - m, p.max(q) + m)
            };
            let (c0, c1) = (self.col(x0), self.col(x1));
            (0..=c1 - c0).map(move |j| r * self.cols + if dx >= 0.0 { c0 + j } else { c1 - j })
        })
    }

    /// `geom::point_in_polygon(p, zone)` for any zone: the zones listed in p's cell.
    fn in_some_zone(&self, p: Point, ob: &Obstacles) -> bool {
        if self.cols == 0 {
            return false;
        }
        let first_zone = self.n_circles + self.edges.len();
        let k = self.row(p.y) * self.cols + self.col(p.x);
        !self.each_item([k], |i| {
            i < first_zone || !self.bands[i - first_zone].contains(p, &ob.zones[i - first_zone])
        })
    }

    /// `segment_clear_brute`, testing only what lies near the segment.
    fn segment_clear(&self, a: Point, b: Point, ob: &Obstacles) -> bool {
        if self.in_some_zone(a, ob) || self.in_some_zone(b, ob) {
            return false;
        }
        let first_zone = self.n_circles + self.edges.len();
        self.each_item(self.segment_cells(a, b), |i| {
            if i < self.n_circles {
                let c = &ob.circles[i];
                !clearance::enters_circle(a, b, c.center, c.radius, self.slack)
            } else if i < first_zone {
                let (z, v) = self.edges[i - self.n_circles];
                !clearance::touches_zone_edge(a, b, &ob.zones[z as usize], v as usize)
            } else {
                true
            }
        })
    }

    /// `arc_clear_brute`, testing only what lies near the arc.
    fn arc_clear(&self, c: usize, piece: &Piece, ob: &Obstacles) -> bool {
        if self.cols == 0 {
            return true;
        }
        if self.in_some_zone(piece.at(0.5), ob) {
            return false;
        }
        let (lo, hi) = arc_bounds(piece);
        let ((c0, c1), (r0, r1)) = self.span(lo, hi);
        let cols = self.cols;
        let cells = (r0..=r1).flat_map(move |r| (c0..=c1).map(move |k| r * cols + k));
        let first_zone = self.n_circles + self.edges.len();
        let Some((center, radius, covers)) = piece.arc_span() else {
            return true;
        };
        self.each_item(cells, |i| {
            if i < self.n_circles {
                let o = &ob.circles[i];
                i == c || !arc_enters_circle(piece, o.center, o.radius)
            } else if i < first_zone {
                let (z, v) = self.edges[i - self.n_circles];
                let z = &ob.zones[z as usize];
                let v = v as usize;
                !arc_meets_edge(center, radius, &covers, z[v], z[(v + 1) % z.len()])
            } else {
                true
            }
        })
    }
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
/// with no limit on turns: tangent segments and arcs. None if the circles enclose an end, or if
/// the graph would exceed its limits (see `try_shortest_path`).
pub fn shortest_path(start: Point, target: Point, ob: &Obstacles) -> Option<(Vec<Piece>, f64)> {
    let limits = Limits {
        source: "",
        budget: None,
    };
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
    let limits = Limits {
        source: "",
        budget: None,
    };
    search(start, target, ob, true, &limits).ok().flatten()
}

fn search(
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
    let limits = Limits {
        source: "",
        budget: None,
    };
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
    let limits = Limits {
        source: "",
        budget: None,
    };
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

fn search_in_class(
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

    /// The pieces of a node path, each along the cheapest edge between its two nodes; arcs that
    /// continue one another round the same circle are one arc.
    fn pieces(&self, nodes: &[usize]) -> Vec<Piece> {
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
    fn new(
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
const STAGE: &str = "the trajectory's tangent graph";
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
    fn error(&self, message: String) -> Error {
        Error::limit(self.source, "trajectory", message)
    }

    fn check(&self) -> Result<()> {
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
fn raw_crossings(points: &[Point], circles: &[Circle]) -> Vec<i64> {
    Rays::new(circles).crossings(points)
}

/// The upward rays from circles' centres, by the x of their centre.
struct Rays {
    /// (x, y, circle index), by x.
    by_x: Vec<(f64, f64, usize)>,
}

impl Rays {
    fn new(circles: &[Circle]) -> Rays {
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
    fn crossings(&self, points: &[Point]) -> Vec<i64> {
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

/// Decides whether a leg of a flown polyline is on the map, out of every radar area and off every
/// no-fly zone, as the route checker decides it (no slack), through an index of the radars and
/// zones.
struct Legs<'a> {
    world: &'a World,
    obstacles: Obstacles,
    index: Index,
}

impl<'a> Legs<'a> {
    fn new(world: &'a World) -> Legs<'a> {
        let obstacles = Obstacles {
            circles: radar_circles(world, 0.0),
            zones: world.zones.clone(),
            corners: Vec::new(),
        };
        let index = Index::new(&obstacles, clearance::EXACT);
        Legs {
            world,
            obstacles,
            index,
        }
    }

    /// `leg_clear`, reading only the radars and zones near the leg.
    fn clear(&self, a: Point, b: Point) -> bool {
        clearance::on_map(&self.world.scenario.map, a, b)
            && self.index.segment_clear(a, b, &self.obstacles)
    }
}

/// True if a leg of a flown polyline is on the map, out of every radar area and off every no-fly
/// zone, decided as the route checker decides it (no slack), testing every radar and zone.
#[cfg(test)]
fn leg_clear(world: &World, a: Point, b: Point) -> bool {
    world.segment_clear(a, b)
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
    // a leg is clear when it is and so is every piece it is split into below (a piece of a leg
    // that only touches a radar circle may round to inside it)
    let legs = Legs::new(world);
    let split_clear = |q: Point, p: Point| {
        if !legs.clear(q, p) {
            return false;
        }
        if !max_leg.is_finite() {
            return true;
        }
        let n = (q.dist(p) / max_leg).ceil().max(1.0);
        if n > limit as f64 {
            return true; // refused below
        }
        let at = |i: usize| {
            let t = i as f64 / n;
            Point::new(q.x + t * (p.x - q.x), q.y + t * (p.y - q.y))
        };
        let n = n as usize;
        (n == 1)
            || (0..n).all(|i| {
                legs.clear(
                    if i == 0 { q } else { at(i) },
                    if i + 1 == n { p } else { at(i + 1) },
                )
            })
    };
    let mut pts = build(&arcs);
    for _ in 0..REFINE_ROUNDS {
        let mut refine = vec![false; arcs.len()];
        for w in pts.windows(2) {
            let ((a, ia), (b, ib)) = (w[0], w[1]);
            if !split_clear(a, b) {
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
    nearest < radius - clearance::TANGENT
}

/// True if the arc shares a point with the closed polygon: an edge meets the arc, or the arc lies
/// inside (exact: line-circle intersections within the arc's span).
fn arc_touches_polygon(piece: &Piece, polygon: &[Point]) -> bool {
    let Some((c, r, covers)) = piece.arc_span() else {
        return false;
    };
    if geom::point_in_polygon(piece.at(0.5), polygon) {
        return true;
    }
    let n = polygon.len();
    (0..n).any(|i| arc_meets_edge(c, r, &covers, polygon[i], polygon[(i + 1) % n]))
}

/// True if the segment `a`-`b` meets the circle (`c`, `r`) at a point the arc covers.
fn arc_meets_edge(
    c: Point,
    r: f64,
    covers: &impl Fn(Point, f64) -> bool,
    a: Point,
    b: Point,
) -> bool {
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
        .any(|&t| (0.0..=1.0).contains(&t) && covers(Point::new(a.x + t * dx, a.y + t * dy), 1e-12))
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
        Piece::Line(a, b) => {
            !clearance::enters_circle(a, b, r.center, r.radius, clearance::TANGENT)
        }
        Piece::Arc { .. } => !arc_enters_circle(piece, r.center, r.radius),
    });
    radars_ok
        && !world.zones.iter().any(|z| match *piece {
            Piece::Line(a, b) => clearance::touches_zone(a, b, z),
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
    let clear = pieces.iter().all(|p| piece_clear(world, p)) && pts.len() >= 2 && {
        let legs = Legs::new(world);
        pts.windows(2).all(|w| legs.clear(w[0], w[1]))
    };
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
/// None too when the tangent graph would exceed its limits (see `try_bound_length`).
pub fn bound_length(world: &World) -> Option<f64> {
    try_bound_length(world, None).ok().flatten()
}

/// `bound_length`, or `Error::Limit` naming the trajectory's tangent graph when it would exceed
/// its limits or the budget (time limit, stop flag) is spent while it is built or searched.
pub fn try_bound_length(world: &World, budget: Option<&Budget>) -> Result<Option<f64>> {
    let s = &world.scenario;
    let limits = Limits {
        source: &s.name,
        budget,
    };
    let path = try_shortest_path(
        s.start_point(),
        s.target_point(),
        &obstacles(world, 0.0),
        &limits,
    )?;
    Ok(path.map(|(_, l)| l))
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

/// The flyable trajectory of a lattice route (cell units, start to target). When the tangent
/// graph would exceed its limits, the fillets of the route (see `try_trajectory`).
pub fn trajectory(world: &World, route: &[Point]) -> Trajectory {
    if route.len() < 2 {
        return to_trajectory(&[], "fillet", Vec::new(), world);
    }
    try_trajectory(world, route, None).unwrap_or_else(|_| {
        let r_min = world.scenario.uav.r_min_km() / world.scenario.map.cell_km;
        let (pieces, kept) = fillets(route, r_min, world);
        to_trajectory(&pieces, "fillet", kept, world)
    })
}

/// `trajectory`, or `Error::Limit` naming the trajectory's tangent graph when it would exceed its
/// limits or the budget (time limit, stop flag) is spent while it is built or searched.
pub fn try_trajectory(
    world: &World,
    route: &[Point],
    budget: Option<&Budget>,
) -> Result<Trajectory> {
    if route.len() < 2 {
        return Err(Error::parameter(
            "waypoints",
            format!("a route needs at least 2 waypoints, got {}", route.len()),
        ));
    }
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
    let limits = Limits {
        source: &s.name,
        budget,
    };
    if let Some((pieces, _)) = try_shortest_path_in_class(
        s.start_point(),
        s.target_point(),
        &flyable,
        &rays,
        &word,
        &limits,
    )? {
        let t = to_trajectory(&pieces, "tangent", Vec::new(), world);
        let starts_right = match pieces.first() {
            Some(Piece::Line(a, b)) => s
                .uav
                .start_heading_allowed(geom::heading_deg(b.x - a.x, b.y - a.y)),
            _ => false,
        };
        if t.clear && starts_right && t.arcs.iter().all(|a| a.radius >= r_min - 1e-9) {
            return Ok(t);
        }
    }
    let (pieces, kept) = fillets(route, r_min, world);
    Ok(to_trajectory(&pieces, "fillet", kept, world))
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

    /// Circles, a convex zone of many vertices and a non-convex one, and random segments and arcs
    /// among them, some along zone edges and through vertices.
    fn random_obstacles(seed: u64) -> (Obstacles, Vec<(Point, Point)>) {
        use rand::{RngExt, SeedableRng};
        let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(seed);
        let mut u = |lo: f64, hi: f64| rng.random_range(lo..hi);
        let circles: Vec<Circle> = (0..25)
            .map(|_| Circle {
                center: Point::new(u(0.0, 40.0), u(0.0, 40.0)),
                radius: u(0.2, 1.5),
            })
            .collect();
        let ring: Vec<Point> = (0..200)
            .map(|k| {
                let a = TAU * k as f64 / 200.0;
                Point::new(20.0 + 8.0 * a.cos(), 20.0 + 8.0 * a.sin())
            })
            .collect();
        let ell = vec![
            Point::new(2.0, 2.0),
            Point::new(12.0, 2.0),
            Point::new(12.0, 5.0),
            Point::new(5.0, 5.0),
            Point::new(5.0, 14.0),
            Point::new(2.0, 14.0),
        ];
        // zone vertices, points just outside the ring's vertices, and points anywhere
        let mut ends: Vec<Point> = ring.iter().chain(&ell).copied().collect();
        ends.extend(
            ring.iter()
                .map(|p| Point::new(20.0 + (p.x - 20.0) * 1.001, 20.0 + (p.y - 20.0) * 1.001)),
        );
        ends.extend((0..100).map(|_| Point::new(u(-2.0, 42.0), u(-2.0, 42.0))));
        let segments = (0..3000)
            .map(|_| {
                let i = (u(0.0, 1.0) * ends.len() as f64) as usize;
                let j = (u(0.0, 1.0) * ends.len() as f64) as usize;
                (ends[i.min(ends.len() - 1)], ends[j.min(ends.len() - 1)])
            })
            .collect();
        let ob = Obstacles {
            circles,
            zones: vec![ring, ell],
            corners: Vec::new(),
        };
        (ob, segments)
    }

    #[test]
    fn the_index_decides_as_testing_everything() {
        for seed in 0..4 {
            let (ob, segments) = random_obstacles(seed);
            let index = Index::new(&ob, clearance::TANGENT);
            let mut blocked = 0;
            for &(a, b) in &segments {
                let brute = segment_clear_brute(a, b, &ob);
                assert_eq!(index.segment_clear(a, b, &ob), brute, "{a:?} {b:?}");
                blocked += usize::from(!brute);
                for z in 0..ob.zones.len() {
                    assert_eq!(
                        index.bands[z].contains(a, &ob.zones[z]),
                        geom::point_in_polygon(a, &ob.zones[z])
                    );
                }
            }
            // both answers occur
            assert!(blocked > 100 && blocked < segments.len() - 50, "{blocked}");
            for (k, &(a, b)) in segments.iter().enumerate().take(600) {
                let c = k % ob.circles.len();
                let (from, to) = (a.x + a.y, a.x + a.y + (b.x - b.y) / 10.0);
                let piece = Piece::Arc {
                    center: ob.circles[c].center,
                    radius: ob.circles[c].radius,
                    from,
                    to,
                };
                assert_eq!(
                    index.arc_clear(c, &piece, &ob),
                    arc_clear_brute(c, &piece, &ob),
                    "{piece:?}"
                );
            }
        }
    }

    #[test]
    fn flown_legs_are_decided_as_the_checker_decides() {
        let (ob, segments) = random_obstacles(7);
        let mut s = crate::presets::preset("paper-threat-free").unwrap();
        s.map.origin = Some([-1, -1]);
        s.start = [0, 41];
        s.target = [41, 41];
        s.map.cells = [44, 44];
        s.radars = ob
            .circles
            .iter()
            .map(|c| crate::scenario::RadarSpec {
                center: [c.center.x, c.center.y],
                radius: c.radius,
                name: None,
            })
            .collect();
        let world = World::new(s);
        let mut world = world;
        world.zones = ob.zones.clone();
        let legs = Legs::new(&world);
        for &(a, b) in &segments {
            assert_eq!(legs.clear(a, b), leg_clear(&world, a, b), "{a:?} {b:?}");
        }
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
