//! The lattice motion model: the state is (cell, heading); a move goes to one of the 8 or 16 lattice
//! directions and may turn by at most the UAV's turn limit (the true angle between the two moves).
//! Which moves are possible from each cell (on the map, clear of no-fly zones, clear of radar areas)
//! is decided here once, with the exact swept-segment predicates of `clearance`, for all planners.

use crate::clearance;
use crate::geom::{self, Point};
use crate::scenario::Scenario;
use crate::scenario::headings::dir_heading;
pub use crate::scenario::headings::{
    DIRS_8, DIRS_16, MIN_TURN_16_DEG, directions, start_directions,
};
use crate::threat::{Radar, ThreatField};
use std::collections::VecDeque;
use std::ops::Range;

/// Slack for comparing angles computed with atan2 against a limit given in degrees.
const ANGLE_EPS_DEG: f64 = 1e-9;

/// How far a move reaches from its cell along either axis, in cells (the longest is (2, 1)).
const REACH: f64 = 2.0;

/// How far beyond a move's reach from a radar's circle its moves are decided without testing
/// them one by one, cells.
const RADAR_MARGIN: f64 = 2.5;

/// Side of the squares of cells that index a zone's edges.
const EDGE_BUCKET: usize = 4;

/// A block of map cells: columns and rows, as half-open index ranges.
#[derive(Debug, Clone)]
struct CellRange {
    cols: Range<usize>,
    rows: Range<usize>,
}

impl CellRange {
    fn cells(&self) -> u64 {
        (self.cols.len() * self.rows.len()) as u64
    }
}

/// The cells of both blocks (an empty range when they do not meet).
fn intersect(a: &CellRange, b: &CellRange) -> CellRange {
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
fn overlaps(a: &CellRange, b: &CellRange) -> bool {
    intersect(a, b).cells() > 0
}

/// The cells of a `cols` x `rows` map at `origin` from which a move can reach into the box
/// [x0, y0, x1, y1], clamped to the map (a box off the map gives the cells of the nearest edge,
/// whose moves then test clear).
fn cells_near(cols: usize, rows: usize, origin: [i64; 2], [x0, y0, x1, y1]: [f64; 4]) -> CellRange {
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
struct ZoneIndex {
    /// The cells whose moves are tested.
    range: CellRange,
    /// `range` widened by a move's reach: where those moves end.
    far: CellRange,
    /// For each row of `far`, the edges whose closed y-range holds the row.
    edges_by_row: Vec<Vec<u32>>,
    /// Squares of `range` across.
    bucket_cols: usize,
    /// For each square of `range`, the edges that a move from one of its cells may touch.
    buckets: Vec<Vec<u32>>,
}

impl ZoneIndex {
    fn new(poly: &[Point], cols: usize, rows: usize, origin: [i64; 2]) -> Self {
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
    fn edges_at(&self, col: usize, row: usize) -> &[u32] {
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
fn edge_window(bounds: [f64; 4], range: &CellRange, origin: [i64; 2]) -> ([f64; 4], f64) {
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
fn edge_pieces(a: Point, b: Point, [x0, y0, x1, y1]: [f64; 4], margin: f64) -> Option<(f64, f64)> {
    let m = margin + 1.0;
    clip(a, b, [x0 - m, y0 - m, x1 + m, y1 + m])
}

/// Pieces of at most `EDGE_BUCKET` cells that the part [t0, t1] of the edge a-b is cut into.
fn piece_count(a: Point, b: Point, t0: f64, t1: f64) -> usize {
    ((t1 - t0) * a.dist(b) / EDGE_BUCKET as f64).ceil().max(1.0) as usize
}

/// An upper bound on the exact predicate evaluations (a point against a zone edge, a move
/// against a radar or a zone edge) that marking the moves of a lattice with `dirs` directions
/// makes on `scenario`'s map; computed from the geometry alone, before anything is marked.
pub fn move_tests(scenario: &Scenario, dirs: usize) -> u64 {
    let [cols, rows] = [
        scenario.map.cells[0] as usize,
        scenario.map.cells[1] as usize,
    ];
    let origin = scenario.map.origin();
    let dirs = dirs as u64;
    let radars: u64 = scenario
        .radars
        .iter()
        .map(|r| {
            let (c, rad) = (r.center, r.radius);
            let range = cells_near(
                cols,
                rows,
                origin,
                [c[0] - rad, c[1] - rad, c[0] + rad, c[1] + rad],
            );
            // one distance per cell, and every direction on the ring within the margin of the
            // circle (its area, widened by a cell for the cells it cuts)
            let (outer, inner) = (
                rad + RADAR_MARGIN + 1.5,
                (rad - RADAR_MARGIN - 1.5).max(0.0),
            );
            let ring = (std::f64::consts::PI * (outer * outer - inner * inner)).ceil() as u64;
            range.cells() + ring.min(range.cells()) * dirs
        })
        .sum();
    let zones: u64 = scenario
        .no_fly
        .iter()
        .map(|z| {
            let poly = z.points();
            let (x0, y0, x1, y1) = geom::bounds(&poly);
            let range = cells_near(cols, rows, origin, [x0, y0, x1, y1]);
            let n = poly.len();
            let width = (range.cols.len() + 4) as u64;
            let (cells, margin) = edge_window([x0, y0, x1, y1], &range, origin);
            // each edge: the rows it spans (a point test per cell of each), and each piece
            // of it indexed in at most 3 x 3 squares, each a move test per cell and direction
            let per_square = (EDGE_BUCKET * EDGE_BUCKET) as u64 * dirs;
            (0..n)
                .map(|i| {
                    let (a, b) = (poly[i], poly[(i + 1) % n]);
                    let spanned = (a.y.max(b.y).floor() - a.y.min(b.y).ceil() + 1.0)
                        .clamp(0.0, (range.rows.len() + 4) as f64)
                        as u64;
                    let pieces = edge_pieces(a, b, cells, margin)
                        .map_or(0, |(t0, t1)| piece_count(a, b, t0, t1))
                        as u64;
                    spanned * width + pieces * 9 * per_square
                })
                .sum::<u64>()
                + range.cells() * dirs
        })
        .sum();
    radars.saturating_add(zones)
}

/// The motion model of one scenario, shared by every lattice planner.
#[derive(Debug, Clone)]
pub struct Lattice {
    pub cols: usize,
    pub rows: usize,
    /// Cell coordinate of cell index 0 (the lower-left cell).
    pub origin: [i64; 2],
    pub dirs: &'static [(i32, i32)],
    /// Length of each direction's move, in cells.
    pub dir_len: Vec<f64>,
    pub dir_heading_deg: Vec<f64>,
    /// Change of the linear cell index for each direction.
    pub offsets: Vec<isize>,
    /// For each direction, the directions the next move may take (turn limit).
    pub turns: Vec<Vec<u8>>,
    /// Directions the first move may take.
    pub start_dirs: Vec<u8>,
    /// Per cell, bit k set if the move along direction k stays on the map and touches no no-fly zone.
    pub free: Vec<u16>,
    /// Per cell, bit k set if the move along direction k enters no radar area.
    pub radar_free: Vec<u16>,
}

impl Lattice {
    /// The scenario's lattice: its headings, turn limit and start heading rule.
    pub fn new(scenario: &Scenario, threats: &ThreatField) -> Self {
        Lattice::new_within(scenario, threats, &|| false).expect("never given up")
    }

    /// `new`, giving up (None) when `give_up` says so; it is asked once per map row of every
    /// zone and radar.
    pub fn new_within(
        scenario: &Scenario,
        threats: &ThreatField,
        give_up: &dyn Fn() -> bool,
    ) -> Option<Self> {
        Lattice::build(
            scenario,
            threats,
            directions(scenario.uav.headings),
            scenario.uav.turn_limit_deg,
            start_directions(&scenario.uav),
            give_up,
        )
    }

    /// The plain 8-connected grid with no turn limit, for the heading-free grid baselines.
    pub fn grid8(scenario: &Scenario, threats: &ThreatField) -> Self {
        Lattice::build(scenario, threats, &DIRS_8, 180.0, (0..8).collect(), &|| {
            false
        })
        .expect("never given up")
    }

    fn build(
        scenario: &Scenario,
        threats: &ThreatField,
        dirs: &'static [(i32, i32)],
        turn_limit_deg: f64,
        start_dirs: Vec<u8>,
        give_up: &dyn Fn() -> bool,
    ) -> Option<Self> {
        let [cols, rows] = [
            scenario.map.cells[0] as usize,
            scenario.map.cells[1] as usize,
        ];
        let dir_heading_deg: Vec<f64> = dirs.iter().map(|&d| dir_heading(d)).collect();
        let limit = turn_limit_deg + ANGLE_EPS_DEG;
        let turns = dir_heading_deg
            .iter()
            .map(|&h| {
                (0..dirs.len() as u8)
                    .filter(|&k| geom::turn_deg(h, dir_heading_deg[k as usize]) <= limit)
                    .collect()
            })
            .collect();
        let mut lattice = Lattice {
            cols,
            rows,
            origin: scenario.map.origin(),
            dirs,
            dir_len: dirs
                .iter()
                .map(|&(dx, dy)| f64::from(dx).hypot(f64::from(dy)))
                .collect(),
            dir_heading_deg,
            offsets: dirs
                .iter()
                .map(|&(dx, dy)| dy as isize * cols as isize + dx as isize)
                .collect(),
            turns,
            start_dirs,
            free: vec![0; cols * rows],
            radar_free: vec![0; cols * rows],
        };
        lattice.mark_moves(scenario, threats, give_up)?;
        Some(lattice)
    }

    fn mark_moves(
        &mut self,
        scenario: &Scenario,
        threats: &ThreatField,
        give_up: &dyn Fn() -> bool,
    ) -> Option<()> {
        let all = CellRange {
            cols: 0..self.cols,
            rows: 0..self.rows,
        };
        self.reset_moves(&all, true, true);
        // Only cells near a zone or radar can have a move touching it: a move spans at most
        // `REACH` cells along either axis.
        for zone in &scenario.no_fly {
            self.clear_zone_moves(&zone.points(), &all, give_up)?;
        }
        for r in &threats.radars {
            self.clear_radar_moves(r, &all, give_up)?;
        }
        Some(())
    }

    /// Sets the moves of the cells of `region` to those that stay on the map, for the zone
    /// marks (`free`), the radar marks (`radar_free`) or both.
    fn reset_moves(&mut self, region: &CellRange, free: bool, radar_free: bool) {
        for y in region.rows.clone() {
            for x in region.cols.clone() {
                let mut mask = 0u16;
                for (k, &(dx, dy)) in self.dirs.iter().enumerate() {
                    let (nx, ny) = (x as i64 + i64::from(dx), y as i64 + i64::from(dy));
                    if nx >= 0 && ny >= 0 && (nx as usize) < self.cols && (ny as usize) < self.rows
                    {
                        mask |= 1 << k;
                    }
                }
                if free {
                    self.free[y * self.cols + x] = mask;
                }
                if radar_free {
                    self.radar_free[y * self.cols + x] = mask;
                }
            }
        }
    }

    /// The cells whose moves a radar can block (its circle widened by a move's reach).
    fn radar_cells(&self, r: &Radar) -> CellRange {
        let (c, rad) = (r.center, r.radius);
        self.cells_near(c.x - rad, c.y - rad, c.x + rad, c.y + rad)
    }

    /// The cells whose moves a zone can block (its bounding box widened by a move's reach).
    fn zone_cells(&self, poly: &[Point]) -> CellRange {
        let (x0, y0, x1, y1) = geom::bounds(poly);
        self.cells_near(x0, y0, x1, y1)
    }

    /// Clears the moves, from the cells of `within`, that enter the radar area of `r`.
    fn clear_radar_moves(
        &mut self,
        r: &Radar,
        within: &CellRange,
        give_up: &dyn Fn() -> bool,
    ) -> Option<()> {
        let (c, rad) = (r.center, r.radius);
        let range = intersect(&self.radar_cells(r), within);
        // A cell this far inside the circle has every move inside it, and one this far
        // outside none: the margin beyond a move's length (2.24) is far above any rounding
        // of the exact test, which decides the cells between.
        let (deep, clear) = ((rad - RADAR_MARGIN).max(0.0), rad + RADAR_MARGIN);
        let (deep2, clear2) = (deep * deep, clear * clear);
        for row in range.rows.clone() {
            if give_up() {
                return None;
            }
            for col in range.cols.clone() {
                let idx = row * self.cols + col;
                let a = self.point(idx);
                let d2 = a.dist2(c);
                if d2 > clear2 {
                    continue;
                }
                if d2 < deep2 {
                    self.radar_free[idx] = 0;
                    continue;
                }
                for (k, &(dx, dy)) in self.dirs.iter().enumerate() {
                    let b = Point::new(a.x + f64::from(dx), a.y + f64::from(dy));
                    if clearance::enters_circle(a, b, c, rad, clearance::EXACT) {
                        self.radar_free[idx] &= !(1u16 << k);
                    }
                }
            }
        }
        Some(())
    }

    /// After the radar `added` joined `threats` (as its last), the moves it blocks are cleared:
    /// the cells near it only, each as a fresh marking of all radars would mark it.
    pub(crate) fn add_radar(&mut self, added: &Radar) {
        let all = self.radar_cells(added);
        self.clear_radar_moves(added, &all, &|| false)
            .expect("never given up");
    }

    /// After the radar `removed` left `threats`, the radar marks of the cells near it are made
    /// again from the radars that remain (those near it only).
    pub(crate) fn remove_radar(&mut self, removed: &Radar, threats: &ThreatField) {
        let region = self.radar_cells(removed);
        self.reset_moves(&region, false, true);
        for r in &threats.radars {
            if overlaps(&self.radar_cells(r), &region) {
                self.clear_radar_moves(r, &region, &|| false)
                    .expect("never given up");
            }
        }
    }

    /// After the zone `added` joined the scenario, the moves it blocks are cleared (the cells
    /// near it only).
    pub(crate) fn add_zone(&mut self, added: &[Point]) {
        let all = self.zone_cells(added);
        self.clear_zone_moves(added, &all, &|| false)
            .expect("never given up");
    }

    /// After the zone `removed` left the scenario, the zone marks of the cells near it are made
    /// again from the zones that remain (`zones`; those near it only).
    pub(crate) fn remove_zone(&mut self, removed: &[Point], zones: &[Vec<Point>]) {
        let region = self.zone_cells(removed);
        self.reset_moves(&region, true, false);
        for z in zones {
            if overlaps(&self.zone_cells(z), &region) {
                self.clear_zone_moves(z, &region, &|| false)
                    .expect("never given up");
            }
        }
    }

    /// The cells from which a move can reach into the box (x0, y0)-(x1, y1), clamped to the map
    /// (a box off the map gives the cells of the nearest edge, whose moves then test clear).
    fn cells_near(&self, x0: f64, y0: f64, x1: f64, y1: f64) -> CellRange {
        cells_near(self.cols, self.rows, self.origin, [x0, y0, x1, y1])
    }

    /// Clears the moves that touch the zone `poly` (`clearance::touches_zone`, decided
    /// exactly as it decides): a move touches it if either end lies in it or the move touches
    /// an edge. Which cells lie in it is found row by row against the edges spanning the row,
    /// and each move is tested only against the edges indexed near its cell, so that a zone of
    /// thousands of vertices costs about its area plus its perimeter, not their product.
    fn clear_zone_moves(
        &mut self,
        poly: &[Point],
        within: &CellRange,
        give_up: &dyn Fn() -> bool,
    ) -> Option<()> {
        let near = ZoneIndex::new(poly, self.cols, self.rows, self.origin);
        let range = intersect(&near.range, within);
        let w = near.far.cols.len();
        // the far ends of the moves from `range` lie in `near.far`
        let mut inside = vec![false; w * near.far.rows.len()];
        for (j, row) in near.far.rows.clone().enumerate() {
            if give_up() {
                return None;
            }
            let edges = &near.edges_by_row[j];
            if edges.is_empty() {
                continue;
            }
            for (i, col) in near.far.cols.clone().enumerate() {
                let p = self.point(row * self.cols + col);
                inside[j * w + i] =
                    geom::point_in_polygon_by(p, poly, edges.iter().map(|&e| e as usize));
            }
        }
        let inside_at = |col: usize, row: usize| {
            inside[(row - near.far.rows.start) * w + (col - near.far.cols.start)]
        };
        for row in range.rows.clone() {
            if give_up() {
                return None;
            }
            for col in range.cols.clone() {
                let idx = row * self.cols + col;
                if inside_at(col, row) {
                    self.free[idx] = 0;
                    continue;
                }
                let edges = near.edges_at(col, row);
                let a = self.point(idx);
                for (k, &(dx, dy)) in self.dirs.iter().enumerate() {
                    if self.free[idx] & (1 << k) == 0 {
                        continue; // off the map, or already blocked
                    }
                    let (bc, br) = (col as i64 + i64::from(dx), row as i64 + i64::from(dy));
                    let b = Point::new(a.x + f64::from(dx), a.y + f64::from(dy));
                    let touches = inside_at(bc as usize, br as usize)
                        || edges
                            .iter()
                            .any(|&e| clearance::touches_zone_edge(a, b, poly, e as usize));
                    if touches {
                        self.free[idx] &= !(1u16 << k);
                    }
                }
            }
        }
        Some(())
    }

    pub fn cell_count(&self) -> usize {
        self.cols * self.rows
    }

    /// Linear index of a cell coordinate that lies on the map.
    pub fn index(&self, cell: [i64; 2]) -> usize {
        ((cell[1] - self.origin[1]) as usize) * self.cols + (cell[0] - self.origin[0]) as usize
    }

    /// Cell coordinate of a linear index.
    pub fn cell(&self, idx: usize) -> [i64; 2] {
        [
            self.origin[0] + (idx % self.cols) as i64,
            self.origin[1] + (idx / self.cols) as i64,
        ]
    }

    /// Centre of a cell in cell units.
    pub fn point(&self, idx: usize) -> Point {
        let c = self.cell(idx);
        Point::new(c[0] as f64, c[1] as f64)
    }

    /// Moves allowed from a cell: on the map and clear of no-fly zones, and clear of radar areas
    /// when `avoid_radar`.
    #[inline]
    pub fn allowed(&self, idx: usize, avoid_radar: bool) -> u16 {
        if avoid_radar {
            self.free[idx] & self.radar_free[idx]
        } else {
            self.free[idx]
        }
    }

    /// The cell reached from `idx` along direction `dir` (the move must be allowed).
    #[inline]
    pub fn step(&self, idx: usize, dir: u8) -> usize {
        (idx as isize + self.offsets[dir as usize]) as usize
    }

    /// The directions a move may take after a move along `prev` (`None`: the first move).
    #[inline]
    pub fn next_dirs(&self, prev: Option<u8>) -> &[u8] {
        match prev {
            Some(d) => &self.turns[d as usize],
            None => &self.start_dirs,
        }
    }

    /// Which (cell, heading) states can still reach `target` by allowed moves obeying the turn
    /// limit: index `cell * headings + k` is the state after a move along direction k into `cell`.
    /// A backward breadth-first search from the target; moves into other states lead only to dead
    /// ends (a radar wall or map edge the UAV can no longer turn away from).
    pub fn live_states(&self, target: usize, avoid_radar: bool) -> Vec<bool> {
        let d = self.dirs.len();
        let mut reverse_turns: Vec<Vec<u8>> = vec![Vec::new(); d];
        for (k1, next) in self.turns.iter().enumerate() {
            for &k2 in next {
                reverse_turns[k2 as usize].push(k1 as u8);
            }
        }
        let mut live = vec![false; self.cell_count() * d];
        let mut queue: VecDeque<usize> = (0..d).map(|k| target * d + k).collect();
        for &s in &queue {
            live[s] = true;
        }
        while let Some(s) = queue.pop_front() {
            let (cell, k2) = (s / d, s % d);
            let (dx, dy) = self.dirs[k2];
            let (px, py) = (
                (cell % self.cols) as i64 - i64::from(dx),
                (cell / self.cols) as i64 - i64::from(dy),
            );
            if px < 0 || py < 0 || px as usize >= self.cols || py as usize >= self.rows {
                continue;
            }
            let prev = py as usize * self.cols + px as usize;
            if self.allowed(prev, avoid_radar) & (1 << k2) == 0 {
                continue;
            }
            for &k1 in &reverse_turns[k2] {
                let ps = prev * d + k1 as usize;
                if !live[ps] {
                    live[ps] = true;
                    queue.push_back(ps);
                }
            }
        }
        live
    }

    /// True if some sequence of allowed moves obeying the turn limit leads from `start` to `target`
    /// (breadth-first over the (cell, heading) states; cells may repeat, so this is a necessary
    /// condition for a route and a proof of `no_path` when false).
    pub fn reachable(&self, start: usize, target: usize, avoid_radar: bool) -> bool {
        self.reachable_within(start, target, avoid_radar, &|| false)
            .unwrap_or(false)
    }

    /// `reachable`, giving up (None) when `give_up` says so; it is asked every 4096 states.
    pub fn reachable_within(
        &self,
        start: usize,
        target: usize,
        avoid_radar: bool,
        give_up: &dyn Fn() -> bool,
    ) -> Option<bool> {
        let d = self.dirs.len();
        let mut seen = vec![false; self.cell_count() * d];
        let mut queue = VecDeque::new();
        let push = |idx: usize,
                    prev: Option<u8>,
                    seen: &mut Vec<bool>,
                    queue: &mut VecDeque<(usize, u8)>| {
            let mask = self.allowed(idx, avoid_radar);
            for &k in self.next_dirs(prev) {
                if mask & (1 << k) != 0 {
                    let next = self.step(idx, k);
                    let s = next * d + k as usize;
                    if !seen[s] {
                        seen[s] = true;
                        queue.push_back((next, k));
                    }
                }
            }
        };
        push(start, None, &mut seen, &mut queue);
        let mut popped = 0u32;
        while let Some((idx, k)) = queue.pop_front() {
            if idx == target {
                return Some(true);
            }
            popped = popped.wrapping_add(1);
            if popped.is_multiple_of(4096) && give_up() {
                return None;
            }
            push(idx, Some(k), &mut seen, &mut queue);
        }
        Some(false)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::Scenario;

    fn scenario(extra: &str) -> Scenario {
        let text = format!(
            "start = [0, 0]\ntarget = [9, 9]\n[map]\ncells = [10, 10]\ncell_km = 3.0\norigin = [0, 0]\n{extra}"
        );
        Scenario::from_toml_str(&text, "t.toml").unwrap()
    }

    fn lattice(s: &Scenario) -> Lattice {
        Lattice::new(s, &ThreatField::new(s))
    }

    #[test]
    fn sixteen_headings_with_thirty_degrees_turn_one_step_either_way() {
        let l = lattice(&scenario(""));
        for (k, t) in l.turns.iter().enumerate() {
            let k = k as u8;
            let mut expected = vec![(k + 15) % 16, k, (k + 1) % 16];
            expected.sort();
            assert_eq!(t, &expected);
        }
        assert!((l.dir_heading_deg[1] - 26.565_051).abs() < 1e-6);
    }

    #[test]
    fn wider_limit_allows_more_turns() {
        let l = lattice(&scenario("[uav]\nturn_limit_deg = 45\n"));
        assert_eq!(l.turns[0], vec![0, 1, 2, 14, 15]);
        let l8 = lattice(&scenario("[uav]\nheadings = 8\nturn_limit_deg = 45\n"));
        assert_eq!(l8.turns[0], vec![0, 1, 7]);
    }

    #[test]
    fn start_heading_range_restricts_first_move() {
        let l = lattice(&scenario("[uav]\nstart_heading_range_deg = [0, 90]\n"));
        assert_eq!(l.start_dirs, vec![0, 1, 2, 3, 4]);
        let l = lattice(&scenario("[uav]\nstart_heading_deg = 45\n"));
        assert_eq!(l.start_dirs, vec![1, 2, 3]);
        let l = lattice(&scenario("[uav]\nstart_heading_range_deg = [350, 10]\n"));
        assert_eq!(l.start_dirs, vec![0]);
    }

    #[test]
    fn moves_off_the_map_are_not_allowed() {
        let l = lattice(&scenario(""));
        let corner = l.index([0, 0]);
        let mask = l.allowed(corner, true);
        assert_eq!(
            mask, 0b11111,
            "only the five directions from east to north stay on the map"
        );
    }

    #[test]
    fn swept_segment_through_a_radar_is_blocked_even_when_both_cells_are_outside() {
        // radar at (5, 4.5) radius 0.6: cells (4, 4) and (6, 5) are both outside, the move (2, 1) between them crosses it
        let s = scenario("[[radar]]\ncenter = [5, 4.5]\nradius = 0.6\n");
        let l = lattice(&s);
        let from = l.index([4, 4]);
        assert_eq!(l.free[from] & (1 << 1), 1 << 1);
        assert_eq!(l.radar_free[from] & (1 << 1), 0);
        assert_eq!(l.allowed(from, false) & (1 << 1), 1 << 1);
        assert_eq!(l.allowed(from, true) & (1 << 1), 0);
    }

    #[test]
    fn no_fly_zone_blocks_moves_that_touch_it() {
        let s = scenario("[[no_fly]]\npolygon = [[4.5, 3], [5.5, 3], [5.5, 8], [4.5, 8]]\n");
        let l = lattice(&s);
        let from = l.index([4, 5]);
        assert_eq!(l.free[from] & 1, 0, "east from (4, 5) crosses the zone");
        assert_eq!(l.free[from] & (1 << 8), 1 << 8, "west is clear");
    }

    #[test]
    fn indexed_zone_moves_match_testing_every_move_against_the_whole_polygon() {
        use rand::{RngExt, SeedableRng};
        let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(7);
        for case in 0..60 {
            // vertices on whole, half and arbitrary coordinates, some off the map, edges long
            // and short, polygons convex, star-shaped and self-crossing
            let n = 3 + case % 40;
            let coord = |rng: &mut rand_pcg::Pcg64Mcg| {
                let v = rng.random::<f64>() * 30.0 - 8.0;
                match rng.random::<u32>() % 3 {
                    0 => v.round(),
                    1 => (v * 2.0).round() / 2.0,
                    _ => v,
                }
            };
            let (cx, cy, r) = (
                coord(&mut rng),
                coord(&mut rng),
                1.0 + coord(&mut rng).abs(),
            );
            let polygon: Vec<String> = (0..n)
                .map(|k| {
                    if case % 3 == 0 {
                        format!("[{}, {}]", coord(&mut rng), coord(&mut rng))
                    } else {
                        let a = std::f64::consts::TAU * k as f64 / n as f64;
                        let rr = if case % 3 == 1 {
                            r
                        } else {
                            r * (0.3 + rng.random::<f64>())
                        };
                        format!("[{}, {}]", cx + rr * a.cos(), cy + rr * a.sin())
                    }
                })
                .collect();
            let headings = if case % 2 == 0 { 16 } else { 8 };
            let text = format!(
                "start = [-1, -1]\ntarget = [-1, 0]\n[map]\ncells = [{}, {}]\ncell_km = 3.0\norigin = [-1, -1]\n\
                 [uav]\nheadings = {headings}\nturn_limit_deg = 45\n[[no_fly]]\npolygon = [{}]\n",
                12 + case % 9,
                15 + case % 5,
                polygon.join(", ")
            );
            let Ok(s) = Scenario::from_toml_str(&text, "zone.toml") else {
                continue; // the start or target fell in the zone
            };
            let l = lattice(&s);
            let poly = s.no_fly[0].points();
            let mut tests = 0u64;
            for idx in 0..l.cell_count() {
                let a = l.point(idx);
                for (k, &(dx, dy)) in l.dirs.iter().enumerate() {
                    let [x, y] = l.cell(idx);
                    let b = Point::new(a.x + f64::from(dx), a.y + f64::from(dy));
                    let on_map = s.map.contains_point(b);
                    let clear = on_map && !geom::segment_touches_polygon(a, b, &poly);
                    assert_eq!(
                        l.free[idx] & (1 << k) != 0,
                        clear,
                        "case {case}: move {k} from ({x}, {y})"
                    );
                    tests += 1;
                }
            }
            assert!(move_tests(&s, l.dirs.len()) > 0 && tests > 0);
        }
    }

    #[test]
    fn radar_moves_decided_without_testing_match_testing_every_move() {
        use rand::{RngExt, SeedableRng};
        let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(3);
        let radars: String = (0..40)
            .map(|k| {
                let radius = [0.3, 1.0, 2.5, 3.0, 4.7, 9.0, 0.5][k % 7];
                format!(
                    "[[radar]]\ncenter = [{}, {}]\nradius = {radius}\n",
                    (rng.random::<f64>() * 48.0 + 16.0).round() / 2.0,
                    rng.random::<f64>() * 24.0 + 8.0
                )
            })
            .chain(["[[radar]]\ncenter = [20, 68]\nradius = 30\n".to_string()])
            .collect();
        let text = format!(
            "start = [0, 0]\ntarget = [39, 0]\n[map]\ncells = [40, 40]\ncell_km = 3.0\norigin = [0, 0]\n{radars}"
        );
        let s = Scenario::from_toml_str(&text, "radars.toml").unwrap();
        let threats = ThreatField::new(&s);
        let l = Lattice::new(&s, &threats);
        for idx in 0..l.cell_count() {
            let a = l.point(idx);
            for (k, &(dx, dy)) in l.dirs.iter().enumerate() {
                let b = Point::new(a.x + f64::from(dx), a.y + f64::from(dy));
                let clear = s.map.contains_point(b) && threats.segment_enters(a, b).is_none();
                assert_eq!(
                    l.radar_free[idx] & (1 << k) != 0,
                    clear,
                    "move {k} from {a:?}"
                );
            }
        }
    }

    #[test]
    fn enclosed_target_is_unreachable() {
        let ring: String = (0..12)
            .map(|k| {
                let a = f64::from(k) * std::f64::consts::TAU / 12.0;
                format!(
                    "[[radar]]\ncenter = [{}, {}]\nradius = 1.2\n",
                    9.0 + 3.0 * a.cos(),
                    9.0 + 3.0 * a.sin()
                )
            })
            .collect();
        let s = scenario(&ring);
        let l = lattice(&s);
        assert!(!l.reachable(l.index(s.start), l.index(s.target), true));
        assert!(l.reachable(l.index(s.start), l.index(s.target), false));
        let live = l.live_states(l.index(s.target), true);
        let start = l.index(s.start);
        assert!(l.start_dirs.iter().all(|&k| {
            let next = l.step(start, k);
            l.allowed(start, true) & (1 << k) == 0 || !live[next * 16 + k as usize]
        }));
    }

    #[test]
    fn states_facing_a_wall_too_closely_are_dead() {
        // heading east one cell from the east edge, with at most one 22-27 deg turn per move,
        // the UAV cannot turn back to a target behind it; heading west it can
        let s = scenario("");
        let l = lattice(&s);
        let live = l.live_states(l.index([0, 5]), true);
        let near_edge = l.index([8, 5]);
        assert!(
            !live[near_edge * 16],
            "east-bound at x = 8 hits the edge at x = 9"
        );
        assert!(live[near_edge * 16 + 8], "west-bound is fine");
        // the forward check agrees: from a live state the target is reachable
        assert!(l.reachable(l.index([8, 5]), l.index([0, 5]), true));
    }
}
