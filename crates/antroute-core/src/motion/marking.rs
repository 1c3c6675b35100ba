//! Marking the moves of every cell clear or blocked by the no-fly zones, obstacle rasters and
//! radar areas, updating those marks when one obstacle is added or removed, and the bound on that
//! work (`move_tests`).

use super::Lattice;
use super::zone_index::{
    CellRange, EDGE_BUCKET, ZoneIndex, cells_near, edge_pieces, edge_window, intersect, overlaps,
    piece_count,
};
use crate::clearance;
use crate::geom::{self, Point};
use crate::scenario::{Bitmap, Scenario};
use crate::threat::{Radar, ThreatField};

/// How far beyond a move's reach from a radar's circle its moves are decided without testing
/// them one by one, cells.
const RADAR_MARGIN: f64 = 2.5;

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
            let (c, rad) = (r.center, scenario.radar_area_radius(r));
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
        .all_zone_polygons()
        .iter()
        .map(|poly| {
            let (x0, y0, x1, y1) = geom::bounds(poly);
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
    // each blocked cell: every direction's touched squares (at most 12) once
    let blocked: u64 = scenario
        .obstacles
        .iter()
        .filter_map(|o| o.cells.as_ref())
        .map(|b| b.count() as u64 * dirs * 12)
        .sum();
    radars.saturating_add(zones).saturating_add(blocked)
}

/// For each direction (dx, dy), the cells (relative to a move's first cell) whose closed unit
/// squares the move from (0, 0) to (dx, dy) touches, decided by `geom::segment_touches_box` as
/// the route checker decides (`Bitmap::touched_by`): the same for every cell, since moves join
/// grid points.
fn touched_squares(dirs: &[(i32, i32)]) -> Vec<Vec<(i64, i64)>> {
    dirs.iter()
        .map(|&(dx, dy)| {
            let (a, b) = (
                Point::new(0.0, 0.0),
                Point::new(f64::from(dx), f64::from(dy)),
            );
            let (dx, dy) = (i64::from(dx), i64::from(dy));
            let mut out = Vec::new();
            for j in dy.min(0) - 1..=dy.max(0) + 1 {
                for i in dx.min(0) - 1..=dx.max(0) + 1 {
                    let (x, y) = (i as f64, j as f64);
                    if geom::segment_touches_box(a, b, [x - 0.5, y - 0.5, x + 0.5, y + 0.5]) {
                        out.push((i, j));
                    }
                }
            }
            out
        })
        .collect()
}

impl Lattice {
    pub(super) fn mark_moves(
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
        // each zone and the polygons of its margin (`Scenario::zone_polygons`)
        for poly in scenario.all_zone_polygons() {
            self.clear_zone_moves(&poly, &all, give_up)?;
        }
        if let Some(blocked) = scenario.obstacle_bitmap() {
            self.clear_blocked_moves(&blocked, &all);
        }
        for r in &threats.radars {
            self.clear_radar_moves(r, &all, give_up)?;
        }
        Some(())
    }

    /// Clears (in `free`) every move that `obstacles` block, one map row per task.
    pub(crate) fn clear_blocked(&mut self, obstacles: &dyn clearance::SegmentObstacles) {
        use rayon::prelude::*;
        let cols = self.cols;
        let (origin, dirs) = (self.origin, self.dirs);
        self.free
            .par_chunks_mut(cols)
            .enumerate()
            .for_each(|(row, masks)| {
                for (x, mask) in masks.iter_mut().enumerate() {
                    let a = Point::new(
                        (origin[0] + x as i64) as f64,
                        (origin[1] + row as i64) as f64,
                    );
                    for (k, &(dx, dy)) in dirs.iter().enumerate() {
                        if *mask & (1 << k) != 0 {
                            let b = Point::new(a.x + f64::from(dx), a.y + f64::from(dy));
                            if obstacles.blocks(a, b) {
                                *mask &= !(1 << k);
                            }
                        }
                    }
                }
            });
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
    /// again from the zones that remain (`zones`; those near it only) and the obstacle rasters'
    /// `blocked` cells.
    pub(crate) fn remove_zone(
        &mut self,
        removed: &[Point],
        zones: &[Vec<Point>],
        blocked: Option<&Bitmap>,
    ) {
        let region = self.zone_cells(removed);
        self.reset_moves(&region, true, false);
        for z in zones {
            if overlaps(&self.zone_cells(z), &region) {
                self.clear_zone_moves(z, &region, &|| false)
                    .expect("never given up");
            }
        }
        if let Some(b) = blocked {
            self.clear_blocked_moves(b, &region);
        }
    }

    /// Clears the moves, from the cells of `within`, that touch a blocked cell's square: for each
    /// blocked cell, the moves of the cells from which a direction's touched squares
    /// (`touched_squares`) include it; the cost is the blocked cells near `within`, not the map.
    fn clear_blocked_moves(&mut self, blocked: &Bitmap, within: &CellRange) {
        let touched = touched_squares(self.dirs);
        // a move reaches 2 cells along an axis and touches squares one further
        let near = |r: &std::ops::Range<usize>| r.start.saturating_sub(3)..r.end + 3;
        for (bi, bj) in blocked.blocked_in(near(&within.cols), near(&within.rows)) {
            for (k, squares) in touched.iter().enumerate() {
                for &(oi, oj) in squares {
                    let (ci, cj) = (bi as i64 - oi, bj as i64 - oj);
                    if ci < 0 || cj < 0 {
                        continue;
                    }
                    let (ci, cj) = (ci as usize, cj as usize);
                    if within.cols.contains(&ci) && within.rows.contains(&cj) {
                        self.free[cj * self.cols + ci] &= !(1u16 << k);
                    }
                }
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
}
