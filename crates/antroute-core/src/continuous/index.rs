//! The bucket-grid obstacle index, the exact arc predicates, and the brute-force reference tests.

use super::*;

/// True if the segment enters no circle (touching allowed) and touches no zone, testing every
/// obstacle: the reference the index is checked against.
pub(super) fn segment_clear_brute(a: Point, b: Point, ob: &Obstacles) -> bool {
    ob.circles
        .iter()
        .all(|c| !clearance::enters_circle(a, b, c.center, c.radius, clearance::TANGENT))
        && !ob.zones.iter().any(|z| clearance::touches_zone(a, b, z))
}

/// True if the arc of circle `c` enters no other circle and touches no zone, testing every
/// obstacle.
pub(super) fn arc_clear_brute(c: usize, piece: &Piece, ob: &Obstacles) -> bool {
    ob.circles
        .iter()
        .enumerate()
        .all(|(k, o)| k == c || !arc_enters_circle(piece, o.center, o.radius))
        && !ob.zones.iter().any(|z| arc_touches_polygon(piece, z))
}

/// Most cells of an obstacle index.
pub(super) const MAX_INDEX_CELLS: usize = 1 << 22;

/// A uniform bucket grid over the obstacles: each cell lists the circles, zone edges and zones
/// (by their bounds) whose bounding box, widened by `margin`, overlaps it. A segment or an arc is
/// tested only against what lies in the cells it passes, with the same exact predicates as a test
/// against everything: an obstacle outside those cells is farther than `margin` from it.
pub(super) struct Index {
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
pub(super) struct Bands {
    min: Point,
    max: Point,
    height: f64,
    start: Vec<u32>,
    edges: Vec<u32>,
}

impl Bands {
    pub(super) fn new(z: &[Point], margin: f64) -> Bands {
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
    pub(super) fn contains(&self, p: Point, z: &[Point]) -> bool {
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
pub(super) fn arc_bounds(piece: &Piece) -> (Point, Point) {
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
    pub(super) fn new(ob: &Obstacles, slack: f64) -> Index {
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

    pub(super) fn col(&self, x: f64) -> usize {
        (((x - self.x0) / self.cell).floor().max(0.0) as usize).min(self.cols.saturating_sub(1))
    }

    pub(super) fn row(&self, y: f64) -> usize {
        (((y - self.y0) / self.cell).floor().max(0.0) as usize).min(self.rows.saturating_sub(1))
    }

    /// The columns and rows a box widened by the margin overlaps.
    pub(super) fn span(&self, lo: Point, hi: Point) -> ((usize, usize), (usize, usize)) {
        let m = self.margin;
        (
            (self.col(lo.x - m), self.col(hi.x + m)),
            (self.row(lo.y - m), self.row(hi.y + m)),
        )
    }

    /// Calls `f` once for every item listed in the cells `cells` yields, until it returns false;
    /// false if it did.
    pub(super) fn each_item(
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
    pub(super) fn segment_cells(&self, a: Point, b: Point) -> impl Iterator<Item = usize> + '_ {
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
    pub(super) fn in_some_zone(&self, p: Point, ob: &Obstacles) -> bool {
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
    pub(super) fn segment_clear(&self, a: Point, b: Point, ob: &Obstacles) -> bool {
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
    pub(super) fn arc_clear(&self, c: usize, piece: &Piece, ob: &Obstacles) -> bool {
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

/// True if the arc enters the circle (`center`, `radius`): exact, from the distance of the
/// circle's centre to the arc.
pub(super) fn arc_enters_circle(piece: &Piece, center: Point, radius: f64) -> bool {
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
pub(super) fn arc_touches_polygon(piece: &Piece, polygon: &[Point]) -> bool {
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
pub(super) fn arc_meets_edge(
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

/// Random obstacles for the tests of the index and of the flown legs.
#[cfg(test)]
pub(super) use tests::random_obstacles;

#[cfg(test)]
mod tests {
    use super::*;

    /// among them, some along zone edges and through vertices.
    pub(crate) fn random_obstacles(seed: u64) -> (Obstacles, Vec<(Point, Point)>) {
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
}
