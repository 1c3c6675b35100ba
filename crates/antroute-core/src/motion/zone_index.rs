//! Which cells a zone or radar can affect, and the index of a zone's edges by map row and by
//! square of cells, so that marking a zone costs about its area plus its perimeter.

use crate::geom::{self, Point};
use std::ops::Range;

/// How far a move reaches from its cell along either axis, in cells (the longest is (2, 1)).
const REACH: f64 = 2.0;

/// Side of the squares of cells that index a zone's edges.
pub(super) const EDGE_BUCKET: usize = 4;

/// A block of map cells: columns and rows, as half-open index ranges.
#[derive(Debug, Clone)]
pub(super) struct CellRange {
    pub(super) cols: Range<usize>,
    pub(super) rows: Range<usize>,
}

impl CellRange {
    pub(super) fn cells(&self) -> u64 {
        (self.cols.len() * self.rows.len()) as u64
    }
}

/// The cells of both blocks (an empty range when they do not meet).
pub(super) fn intersect(a: &CellRange, b: &CellRange) -> CellRange {
    let cut = |p: &Range<usize>, q: &Range<usize>| {
        let start = p.start.max(q.start);
        start..p.end.min(q.end).max(start)
    };
    CellRange {
        cols: cut(&a.cols, &b.cols),
        rows: cut(&a.rows, &b.rows),
    }
}

/// True if the two blocks share a cell.
pub(super) fn overlaps(a: &CellRange, b: &CellRange) -> bool {
    intersect(a, b).cells() > 0
}

/// The cells of a `cols` x `rows` map at `origin` from which a move can reach into the box
/// [x0, y0, x1, y1], clamped to the map (a box off the map gives the cells of the nearest edge,
/// whose moves then test clear).
pub(super) fn cells_near(
    cols: usize,
    rows: usize,
    origin: [i64; 2],
    [x0, y0, x1, y1]: [f64; 4],
) -> CellRange {
    let to_col = |x: f64| (x - origin[0] as f64).clamp(0.0, (cols - 1) as f64);
    let to_row = |y: f64| (y - origin[1] as f64).clamp(0.0, (rows - 1) as f64);
    CellRange {
        cols: to_col(x0 - REACH).floor() as usize..to_col(x1 + REACH).ceil() as usize + 1,
        rows: to_row(y0 - REACH).floor() as usize..to_row(y1 + REACH).ceil() as usize + 1,
    }
}

/// The part [t0, t1] of the segment a-b (a + t (b - a)) inside the box [x0, y0, x1, y1]
/// (Liang and Barsky, 1984), or None when it misses the box.
fn clip(a: Point, b: Point, [x0, y0, x1, y1]: [f64; 4]) -> Option<(f64, f64)> {
    let (dx, dy) = (b.x - a.x, b.y - a.y);
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for (p, q) in [
        (-dx, a.x - x0),
        (dx, x1 - a.x),
        (-dy, a.y - y0),
        (dy, y1 - a.y),
    ] {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else {
            let r = q / p;
            if p < 0.0 {
                t0 = t0.max(r);
            } else {
                t1 = t1.min(r);
            }
        }
    }
    (t0 <= t1).then_some((t0, t1))
}

/// Where the edges of one zone are, for testing the moves near it: the edges spanning each
/// row (for which cells lie in the zone) and the edges near each square of `EDGE_BUCKET` cells
/// (for which moves touch an edge).
pub(super) struct ZoneIndex {
    /// The cells whose moves are tested.
    pub(super) range: CellRange,
    /// `range` widened by a move's reach: where those moves end.
    pub(super) far: CellRange,
    /// For each row of `far`, the edges whose closed y-range holds the row.
    pub(super) edges_by_row: Vec<Vec<u32>>,
    /// Squares of `range` across.
    bucket_cols: usize,
    /// For each square of `range`, the edges that a move from one of its cells may touch.
    buckets: Vec<Vec<u32>>,
}

impl ZoneIndex {
    pub(super) fn new(poly: &[Point], cols: usize, rows: usize, origin: [i64; 2]) -> Self {
        let (x0, y0, x1, y1) = geom::bounds(poly);
        let range = cells_near(cols, rows, origin, [x0, y0, x1, y1]);
        let far = CellRange {
            cols: range.cols.start.saturating_sub(2)..(range.cols.end + 2).min(cols),
            rows: range.rows.start.saturating_sub(2)..(range.rows.end + 2).min(rows),
        };
        let n = poly.len();
        let oy = origin[1] as f64;
        let mut edges_by_row = vec![Vec::new(); far.rows.len()];
        let bucket_cols = range.cols.len().div_ceil(EDGE_BUCKET);
        let bucket_rows = range.rows.len().div_ceil(EDGE_BUCKET);
        let mut buckets: Vec<Vec<u32>> = vec![Vec::new(); bucket_cols * bucket_rows];
        let ([cx0, cy0, cx1, cy1], margin) = edge_window([x0, y0, x1, y1], &range, origin);
        for i in 0..n {
            let (a, b) = (poly[i], poly[(i + 1) % n]);
            // rows at a whole y in [lo, hi]
            let (lo, hi) = (a.y.min(b.y), a.y.max(b.y));
            let first = (lo.ceil() - oy).max(far.rows.start as f64);
            let last = (hi.floor() - oy).min((far.rows.end - 1) as f64);
            if first <= last {
                for r in first as usize..=last as usize {
                    edges_by_row[r - far.rows.start].push(i as u32);
                }
            }
            let Some((t0, t1)) = edge_pieces(a, b, [cx0, cy0, cx1, cy1], margin) else {
                continue;
            };
            let pieces = piece_count(a, b, t0, t1);
            let at = |t: f64| Point::new(a.x + t * (b.x - a.x), a.y + t * (b.y - a.y));
            for j in 0..pieces {
                let (p, q) = (
                    at(t0 + (t1 - t0) * j as f64 / pieces as f64),
                    at(t0 + (t1 - t0) * (j + 1) as f64 / pieces as f64),
                );
                let (lx, hx) = (p.x.min(q.x) - margin, p.x.max(q.x) + margin);
                let (ly, hy) = (p.y.min(q.y) - margin, p.y.max(q.y) + margin);
                if hx < cx0 || lx > cx1 || hy < cy0 || ly > cy1 {
                    continue;
                }
                let col = |x: f64| ((x - cx0).clamp(0.0, cx1 - cx0) as usize) / EDGE_BUCKET;
                let row = |y: f64| ((y - cy0).clamp(0.0, cy1 - cy0) as usize) / EDGE_BUCKET;
                for by in row(ly.floor())..=row(hy.ceil()) {
                    for bx in col(lx.floor())..=col(hx.ceil()) {
                        let bucket = &mut buckets[by * bucket_cols + bx];
                        if bucket.last() != Some(&(i as u32)) {
                            bucket.push(i as u32);
                        }
                    }
                }
            }
        }
        ZoneIndex {
            range,
            far,
            edges_by_row,
            bucket_cols,
            buckets,
        }
    }

    /// The edges a move from the cell (`col`, `row`) of `range` may touch.
    pub(super) fn edges_at(&self, col: usize, row: usize) -> &[u32] {
        let (bx, by) = (
            (col - self.range.cols.start) / EDGE_BUCKET,
            (row - self.range.rows.start) / EDGE_BUCKET,
        );
        &self.buckets[by * self.bucket_cols + bx]
    }
}

/// The box [x0, y0, x1, y1] of the centres of the cells of `range` (a zone's tested cells, the
/// zone's bounds being `bounds`), and how far from it a zone edge matters: a move from cell c
/// touches an edge only at a point within `REACH` of c along both axes, and the margin adds the
/// rounding of the points computed along an edge. Shared by the marking and its cost bound.
pub(super) fn edge_window(
    bounds: [f64; 4],
    range: &CellRange,
    origin: [i64; 2],
) -> ([f64; 4], f64) {
    let (ox, oy) = (origin[0] as f64, origin[1] as f64);
    let scale = bounds
        .iter()
        .chain(&[ox, oy])
        .fold(1.0f64, |m, v| m.max(v.abs()));
    let cells = [
        ox + range.cols.start as f64,
        oy + range.rows.start as f64,
        ox + (range.cols.end - 1) as f64,
        oy + (range.rows.end - 1) as f64,
    ];
    (cells, REACH + 1e-9 * scale)
}

/// The part of the edge a-b near the box of cells [x0, y0, x1, y1], widened by `margin` and a
/// cell more (so that rounding in the clip cannot cut off a part that matters).
pub(super) fn edge_pieces(
    a: Point,
    b: Point,
    [x0, y0, x1, y1]: [f64; 4],
    margin: f64,
) -> Option<(f64, f64)> {
    let m = margin + 1.0;
    clip(a, b, [x0 - m, y0 - m, x1 + m, y1 + m])
}

/// Pieces of at most `EDGE_BUCKET` cells that the part [t0, t1] of the edge a-b is cut into.
pub(super) fn piece_count(a: Point, b: Point, t0: f64, t1: f64) -> usize {
    ((t1 - t0) * a.dist(b) / EDGE_BUCKET as f64).ceil().max(1.0) as usize
}
