//! The threat degree at every cell of a map with a cut-off for many radars: the colony's set-up
//! reads it at every cell it weighs (`ThreatField::cell_threats`), and summing every radar at
//! every cell is cells x radars evaluations (13 s for 10,000 radars on 1024 x 1024 cells).
//!
//! The map is cut into square tiles of `TILE` cells, and each radar is put in the tile its centre
//! falls in (a centre off the map in the nearest edge tile). The cells of a tile sum, in the
//! radars' order, the radars of the tiles near it (its window, `RadarTiles::tile_window`), and
//! omit the others, whose sum is at most the tile's `omitted_bound` <= `tolerance`.
//!
//! **The bound on what the cut-off omits.** A radar at distance d from a cell adds
//! min(1, C / d^4) <= C / d^4. Two bounds on d, both taken from the tile, so that they hold at
//! every cell of it:
//!
//! - by rings: a radar in a tile `j >= 2` tiles away (Chebyshev distance in tiles) lies more
//!   than `(j - 1) TILE` cells from every cell of the tile (along the axis where the tiles are
//!   `j` apart, the `j - 1` tiles between lie wholly between; an edge tile's radars off the map
//!   lie farther still), so the radars outside the square window of `k` tiles add at most
//!   `E(k) = sum over j > k of C_j / ((j - 1) TILE)^4`, `C_j` the sum of C over ring `j`;
//! - tile by tile: the radars of one tile lie at least `d_t` from every cell of the tile,
//!   `d_t` the distance from the tile's cells to the box of those radars' centres, so they add
//!   at most `C_t / d_t^4`, `C_t` their sum of C.
//!
//! A tile's window is the square window `FINE_RINGS` rings beyond the smallest `k >= 1` with
//! `E(k) <= tolerance`, less the tiles in it with the smallest tile-by-tile bounds while these,
//! added to that square's `E`, stay within the tolerance; `omitted_bound` is that sum (with a
//! relative slack of 1e-9 for the rounding of the bounds), 0 when the window holds every radar
//! (then the sum is `threat_at`'s exactly). The same bound holds for the union: `1 - prod(1 - P)`
//! over every radar is at most the window's union plus the omitted radars' sum. The colony
//! reads the field through lambda = 1 / (1 + T / P_r) with a tolerance of `P_r / 1024`
//! (`OMITTED_SHARE`), so a cut-off cell's lambda is within 0.1 % of the exact sum's (its
//! weight within 0.5 % at the default gamma of 5).
//!
//! **Decisions are those of the exact sum.** The only threshold decided from the summed threat
//! is its cap at 1 (`sum`): detection certain. The window's sum in the radars' order is at most
//! the exact sum in the same order (adding a non-negative term never lowers a rounded sum, and
//! rounding is monotone), so a window sum of at least 1 is capped exactly as the whole sum is; a
//! cell whose window sum is within its tile's `omitted_bound` (and `CAP_SLACK`, far above the
//! rounding of either sum) below 1 sums every radar (`threat_at`), and any other is below 1 in
//! the exact sum too. The
//! forbidden radar areas are not read from this field at all: the lattice marks each radar's
//! circle on the cells near it (`motion::marking`). Below `EXACT_EVALUATIONS` cell-radar
//! evaluations every cell sums every radar, so the presets' and small worlds' fields, and their
//! routes, are those of the exact sum bit for bit.

use super::{LANES, ThreatField, fold_lanes};
use crate::geom::Point;
use crate::scenario::Combine;
use rayon::prelude::*;

/// Side of a tile, cells.
pub const TILE: usize = 16;
const _: () = assert!(TILE <= LANES, "a tile's row is one batch of `fold_lanes`");

/// Up to this many cell-radar evaluations every cell sums every radar (about 0.1 s).
pub const EXACT_EVALUATIONS: u64 = 1 << 26;

/// The colony's tolerance on the omitted threat, as a share of the detection probability on a
/// radar's radius (P_r): lambda = 1 / (1 + T / P_r) moves by at most this share.
pub const OMITTED_SHARE: f64 = 1.0 / 1024.0;

/// A rounding slack for the cap decision: the rounding error of a sum of at most `MAX_RADARS`
/// terms near 1 is below 1e5 * 2^-53 (1.1e-11).
const CAP_SLACK: f64 = 1e-9;

/// The cells of a map: `cols` x `rows` cells, cell index 0 at cell coordinate `origin` (as
/// `motion::Lattice`'s), each cell's point its coordinate.
#[derive(Debug, Clone, Copy)]
pub struct Cells {
    pub cols: usize,
    pub rows: usize,
    pub origin: [i64; 2],
}

impl Cells {
    fn point(&self, x: usize, y: usize) -> Point {
        Point::new(
            (self.origin[0] + x as i64) as f64,
            (self.origin[1] + y as i64) as f64,
        )
    }
}

/// One tile's part of the cut-off: the radars its cells sum (ascending indices, and copied in
/// that order) and the bound on what they omit (0 when they sum every radar).
#[derive(Debug, Clone)]
pub struct TileWindow {
    pub radars: Vec<u32>,
    pub near: Vec<super::Radar>,
    pub omitted_bound: f64,
}

/// Rings of tiles beyond the square window's whose tiles are bounded one by one.
const FINE_RINGS: usize = 2;

/// The radars by tile, and the sums of their C by tile (as 2D prefix sums) from which each
/// tile's window and bound are found.
pub struct RadarTiles<'a> {
    field: &'a ThreatField,
    cells: Cells,
    tiles: [usize; 2],
    /// CSR over tiles (row-major): the radars of tile t are `members[start[t]..start[t + 1]]`,
    /// ascending.
    start: Vec<u32>,
    members: Vec<u32>,
    /// Per tile: the sum of its radars' C and the box of their centres [x0, y0, x1, y1].
    c_sum: Vec<f64>,
    bbox: Vec<[f64; 4]>,
    /// (tiles[0] + 1) x (tiles[1] + 1) prefix sums of C and of the radar count.
    c_prefix: Vec<f64>,
    n_prefix: Vec<u64>,
    /// A slack on each ring's C sum for the prefix sums' rounding.
    ring_slack: f64,
    tolerance: f64,
}

impl<'a> RadarTiles<'a> {
    /// The tiles of `field`'s radars over `cells`, for an omitted threat of at most `tolerance`.
    pub fn new(field: &'a ThreatField, cells: Cells, tolerance: f64) -> Self {
        let tiles = [
            cells.cols.div_ceil(TILE).max(1),
            cells.rows.div_ceil(TILE).max(1),
        ];
        let tile_of = |r: &super::Radar| {
            let axis = |v: f64, o: i64, n: usize| {
                // the floor of the offset in tiles, clamped (centres are finite: validated)
                let t = ((v - o as f64) / TILE as f64).floor();
                t.clamp(0.0, (n - 1) as f64) as usize
            };
            axis(r.center.y, cells.origin[1], tiles[1]) * tiles[0]
                + axis(r.center.x, cells.origin[0], tiles[0])
        };
        let n_tiles = tiles[0] * tiles[1];
        let mut start = vec![0u32; n_tiles + 1];
        let of: Vec<usize> = field.radars.iter().map(tile_of).collect();
        for &t in &of {
            start[t + 1] += 1;
        }
        for t in 0..n_tiles {
            start[t + 1] += start[t];
        }
        let mut fill = start.clone();
        let mut members = vec![0u32; field.radars.len()];
        let mut c_sum = vec![0.0; n_tiles];
        let empty = [
            f64::INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NEG_INFINITY,
        ];
        let mut bbox = vec![empty; n_tiles];
        for (i, &t) in of.iter().enumerate() {
            members[fill[t] as usize] = i as u32;
            fill[t] += 1;
            let r = &field.radars[i];
            c_sum[t] += r.c;
            let b = &mut bbox[t];
            *b = [
                b[0].min(r.center.x),
                b[1].min(r.center.y),
                b[2].max(r.center.x),
                b[3].max(r.center.y),
            ];
        }
        let w = tiles[0] + 1;
        let mut c_prefix = vec![0.0; w * (tiles[1] + 1)];
        let mut n_prefix = vec![0u64; w * (tiles[1] + 1)];
        for ty in 0..tiles[1] {
            for tx in 0..tiles[0] {
                let t = ty * tiles[0] + tx;
                let at = (ty + 1) * w + tx + 1;
                c_prefix[at] =
                    c_sum[t] + c_prefix[at - 1] + c_prefix[at - w] - c_prefix[at - w - 1];
                n_prefix[at] =
                    u64::from(start[t + 1] - start[t]) + n_prefix[at - 1] + n_prefix[at - w]
                        - n_prefix[at - w - 1];
            }
        }
        let total: f64 = c_sum.iter().sum();
        RadarTiles {
            field,
            cells,
            tiles,
            start,
            members,
            c_sum,
            bbox,
            c_prefix,
            n_prefix,
            // each window sum adds and subtracts four prefix sums, each of at most
            // 2 n_tiles rounded additions of terms up to `total`
            ring_slack: 16.0 * total * n_tiles as f64 * f64::EPSILON,
            tolerance,
        }
    }

    /// The tiles within `k` of tile (tx, ty), clamped to the map: [x0, x1) x [y0, y1).
    fn window(&self, (tx, ty): (usize, usize), k: usize) -> [usize; 4] {
        [
            tx.saturating_sub(k),
            (tx + k + 1).min(self.tiles[0]),
            ty.saturating_sub(k),
            (ty + k + 1).min(self.tiles[1]),
        ]
    }

    /// The sum of C over the window `w` (of `window`).
    fn window_c(&self, [x0, x1, y0, y1]: [usize; 4]) -> f64 {
        let s = self.tiles[0] + 1;
        let p = &self.c_prefix;
        p[y1 * s + x1] - p[y0 * s + x1] - p[y1 * s + x0] + p[y0 * s + x0]
    }

    /// The number of radars in the window `w` (of `window`).
    fn window_count(&self, [x0, x1, y0, y1]: [usize; 4]) -> u64 {
        let s = self.tiles[0] + 1;
        let p = &self.n_prefix;
        (p[y1 * s + x1] + p[y0 * s + x0]) - (p[y0 * s + x1] + p[y1 * s + x0])
    }

    /// The farthest ring of tile (tx, ty): its window of that many tiles holds every tile.
    fn far(&self, (tx, ty): (usize, usize)) -> usize {
        tx.max(self.tiles[0] - 1 - tx)
            .max(ty)
            .max(self.tiles[1] - 1 - ty)
            .max(1)
    }

    /// `E(k)` of tile (tx, ty) for k = 0 ..= far (the module's doc; `E(0)` infinite): the bound
    /// on what its square window of `k` tiles omits.
    fn ring_tails(&self, tile: (usize, usize)) -> Vec<f64> {
        let far = self.far(tile);
        let mut tails = vec![0.0; far + 1];
        let mut inner = self.window_c(self.window(tile, far));
        for k in (1..far).rev() {
            let window = self.window_c(self.window(tile, k));
            // ring k + 1, more than k TILE cells away
            let ring = (inner - window).max(0.0) + self.ring_slack;
            inner = window;
            let gap = (k * TILE) as f64;
            tails[k] = tails[k + 1] + ring / (gap * gap * gap * gap);
        }
        tails[0] = f64::INFINITY;
        tails
    }

    /// The smallest square window `k >= 1` of tile (tx, ty) with `E(k) <= tolerance` (its
    /// farthest ring, every tile, if none), and the tails (`ring_tails`).
    fn square(&self, tile: (usize, usize)) -> (usize, Vec<f64>) {
        let tails = self.ring_tails(tile);
        let k = (1..tails.len())
            .find(|&k| tails[k] <= self.tolerance)
            .unwrap_or(tails.len() - 1);
        (k, tails)
    }

    /// At most the cell-radar evaluations of `cell_threats` with these tiles (the cap's exact
    /// sums aside): each cell against every radar of its square window.
    pub fn evaluations(&self) -> u64 {
        let mut total = 0u64;
        for ty in 0..self.tiles[1] {
            for tx in 0..self.tiles[0] {
                let (k, _) = self.square((tx, ty));
                let cells = (TILE.min(self.cells.cols - tx * TILE)
                    * TILE.min(self.cells.rows - ty * TILE)) as u64;
                let radars = self.window_count(self.window((tx, ty), k));
                total = total.saturating_add(cells.saturating_mul(radars));
            }
        }
        total
    }

    /// The radars the cells of tile (tx, ty) sum, and the bound on what they omit: the tiles
    /// of the square window `FINE_RINGS` beyond the smallest that meets the tolerance
    /// (`square`), less those of them whose radars, bounded tile by tile (C over the squared
    /// squared distance from the tile's cells to the box of their centres), add up with the
    /// square's `E` to at most the tolerance, smallest bounds first.
    pub fn tile_window(&self, tx: usize, ty: usize) -> TileWindow {
        let (k, tails) = self.square((tx, ty));
        let kk = (k + FINE_RINGS).min(tails.len() - 1);
        let [x0, x1, y0, y1] = self.window((tx, ty), kk);
        // the tile's cells: [cx0, cx1] x [cy0, cy1]
        let (cx0, cy0) = (
            (self.cells.origin[0] + (tx * TILE) as i64) as f64,
            (self.cells.origin[1] + (ty * TILE) as i64) as f64,
        );
        let (cx1, cy1) = (
            (self.cells.origin[0] + ((tx + 1) * TILE).min(self.cells.cols) as i64 - 1) as f64,
            (self.cells.origin[1] + ((ty + 1) * TILE).min(self.cells.rows) as i64 - 1) as f64,
        );
        let mut bounded: Vec<(f64, usize)> = Vec::new();
        for y in y0..y1 {
            for x in x0..x1 {
                let t = y * self.tiles[0] + x;
                if self.start[t] == self.start[t + 1] {
                    continue;
                }
                let b = self.bbox[t];
                let dx = (b[0] - cx1).max(cx0 - b[2]).max(0.0);
                let dy = (b[1] - cy1).max(cy0 - b[3]).max(0.0);
                let d2 = dx * dx + dy * dy;
                // every radar of the tile is at least sqrt(d2) from every cell: C / d^4 each
                let bound = if d2 > 0.0 {
                    self.c_sum[t] / (d2 * d2)
                } else {
                    f64::INFINITY
                };
                bounded.push((bound, t));
            }
        }
        bounded.sort_unstable_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        // with a relative slack for the rounding of the distances and sums
        let slack = 1.0 + 1e-9;
        let mut omitted_bound = tails[kk];
        let mut kept_from = 0;
        for (i, &(bound, _)) in bounded.iter().enumerate() {
            let next = omitted_bound + bound;
            if next * slack > self.tolerance {
                break;
            }
            omitted_bound = next;
            kept_from = i + 1;
        }
        let mut radars = Vec::new();
        for &(_, t) in &bounded[kept_from..] {
            radars.extend_from_slice(
                &self.members[self.start[t] as usize..self.start[t + 1] as usize],
            );
        }
        radars.sort_unstable();
        let omitted_bound = if radars.len() == self.field.radars.len() {
            0.0
        } else {
            omitted_bound * slack
        };
        let near = radars
            .iter()
            .map(|&i| self.field.radars[i as usize])
            .collect();
        TileWindow {
            radars,
            near,
            omitted_bound,
        }
    }

    /// The threat at every cell of tile row `ty` into `out` (its `TILE` map rows, row-major).
    fn tile_row(&self, ty: usize, out: &mut [f64]) {
        let cols = self.cells.cols;
        for tx in 0..self.tiles[0] {
            let window = self.tile_window(tx, ty);
            let xs = tx * TILE..((tx + 1) * TILE).min(cols);
            for (dy, row) in out.chunks_mut(cols).enumerate() {
                let y = ty * TILE + dy;
                let cells = &mut row[xs.clone()];
                self.field
                    .window_row(&window, self.cells.point(xs.start, y), cells);
            }
        }
    }
}

impl ThreatField {
    /// The threat degree at every cell of `cells` (row-major, as `threat_at` at each cell's
    /// point), with the cut-off of the module's doc where summing every radar at every cell
    /// would take more than `EXACT_EVALUATIONS`: then within `tolerance` below the exact sum,
    /// capped at 1 exactly where the exact sum is. On the pool's threads if `parallel` (the
    /// same values); None when `give_up` says so (asked once per tile row).
    pub fn cell_threats(
        &self,
        cells: Cells,
        tolerance: f64,
        parallel: bool,
        give_up: &(dyn Fn() -> bool + Sync),
    ) -> Option<Vec<f64>> {
        let n = cells.cols * cells.rows;
        let mut out = vec![0.0; n];
        let band = TILE * cells.cols.max(1);
        let tiles = (!self.exact_is_cheap(cells)).then(|| RadarTiles::new(self, cells, tolerance));
        let row = |(ty, chunk): (usize, &mut [f64])| {
            if give_up() {
                return;
            }
            match &tiles {
                Some(tiles) => tiles.tile_row(ty, chunk),
                None => {
                    let points: Vec<Point> = (0..chunk.len())
                        .map(|i| {
                            let at = ty * band + i;
                            cells.point(at % cells.cols, at / cells.cols)
                        })
                        .collect();
                    self.threats_at(&points, chunk);
                }
            }
        };
        if parallel {
            out.par_chunks_mut(band).enumerate().for_each(row);
        } else {
            out.chunks_mut(band).enumerate().for_each(row);
        }
        (!give_up()).then_some(out)
    }

    /// Whether summing every radar at every cell of `cells` is within `EXACT_EVALUATIONS`.
    pub fn exact_is_cheap(&self, cells: Cells) -> bool {
        (cells.cols as u64 * cells.rows as u64).saturating_mul(self.radars.len() as u64)
            <= EXACT_EVALUATIONS
    }

    /// At most the cell-radar evaluations `cell_threats` makes on `cells` (the cap's exact
    /// sums aside).
    pub fn cell_evaluations(&self, cells: Cells, tolerance: f64) -> u64 {
        if self.exact_is_cheap(cells) {
            cells.cols as u64 * cells.rows as u64 * self.radars.len() as u64
        } else {
            RadarTiles::new(self, cells, tolerance).evaluations()
        }
    }

    /// The threat degree at `p` from the radars of `window`, and whether its cap was decided
    /// by summing every radar: the threat at the first cell of `window_row`'s.
    pub fn threat_within(&self, p: Point, window: &TileWindow) -> (f64, bool) {
        let mut out = [0.0];
        let exact = self.window_row(window, p, &mut out);
        (out[0], exact == 1)
    }

    /// The threat degree from the radars of `window` at the cells from `first` along its row
    /// (one per entry of `out`), and how many of them had their cap decided by the exact sum.
    /// Each cell sums the radars in the order `threat_at` does (the window's ascending
    /// indices, the same arithmetic: `fold_lanes`); where the window's
    /// sum is within its bound (and a rounding slack) below the cap of 1, the cap is decided by
    /// the exact sum (`threat_at`).
    pub fn window_row(&self, window: &TileWindow, first: Point, out: &mut [f64]) -> usize {
        let n = out.len();
        assert!(n <= TILE, "a row of a tile");
        let mut xs = [first.x; LANES];
        for (i, x) in xs.iter_mut().enumerate() {
            *x += i as f64;
        }
        let ys = [first.y; LANES];
        let folded = fold_lanes(self.combine, &window.near, &xs, &ys);
        let mut exact = 0;
        for (i, t) in out.iter_mut().enumerate() {
            let s = folded[i];
            *t = match self.combine {
                Combine::Sum if s >= 1.0 => 1.0,
                Combine::Sum
                    if window.omitted_bound > 0.0
                        && s + window.omitted_bound + CAP_SLACK >= 1.0 =>
                {
                    exact += 1;
                    self.threat_at(Point::new(xs[i], ys[i]))
                }
                Combine::Sum => s,
                Combine::Union => 1.0 - s,
            };
        }
        exact
    }
}
