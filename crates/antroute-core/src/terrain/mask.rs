//! A radar's masking-altitude surface: for each grid point within its reach, the lowest altitude
//! (metres AMSL) at which the radar sees a point above it, as GDAL's viewshed writes with
//! `-om DEM`; computed in one O(cells) sweep outward from the antenna.
//!
//! The sweep (after Wang, Robinson and White 2000, "Generating viewsheds without using
//! sightlines", the method GDAL's viewshed follows) works in the frame where the 4/3 earth is flat:
//! every ground height is lowered by the earth's drop at its distance and by the antenna's altitude,
//! so that rays from the antenna are straight lines through the origin. For a grid point c, the
//! ray from the antenna crosses the grid line one step closer to the antenna (the column before c
//! when c is further off in x than in y, else the row before) between two grid points a and b that
//! are already done. The obstacle height there is interpolated linearly from their "effective"
//! heights E (ground or sight line, whichever is higher; linear along a grid line is exactly the
//! bilinear ground), and the sight line at c is that height scaled by the ratio of distances along
//! the ray; E(c) = max(ground(c), sight line(c)). The few points within one cell of the antenna
//! have no such neighbours and get the exact [`line_of_sight`](super::line_of_sight) answer.
//! Rows are swept outward from the antenna's row, and within a row outward from its column, so
//! every point's two neighbours are done before it and memory is read row after row.

use super::{DROP_PER_KM2, Terrain, line_of_sight};
use crate::error::{Error, Result, num, pair};
use crate::geom::Point;

/// Largest surface computed, in grid points (the window of the radar's reach on the map).
pub const MAX_MASK_CELLS: usize = 8192 * 8192;
/// Highest antenna accepted above its ground, in metres.
const MAX_ANTENNA_M: f64 = 10_000.0;

/// The lowest altitude at which one radar sees each grid point within its reach (see the module
/// comment for how it is computed and `tests.rs` for how close it is to the exact test).
#[derive(Debug, Clone, PartialEq)]
pub struct MaskSurface {
    /// Grid index (column, row) of the window's first point; may lie off the map.
    first: [i64; 2],
    cols: usize,
    rows: usize,
    /// Masking altitude in metres AMSL, row-major over the window; +inf beyond the reach.
    values: Vec<f32>,
    /// The grid's origin, to turn cell coordinates into grid indices.
    origin: [i64; 2],
    antenna: Point,
    antenna_z: f64,
    reach: f64,
}

/// Per-column (or per-row) geometry of the sweep, relative to the antenna: the signed offset, its
/// magnitude, 1 / magnitude, and the distance ratio magnitude / (magnitude - 1) along a ray from
/// the grid line one step closer.
struct Axis {
    offset: Vec<f32>,
    abs: Vec<f32>,
    inv: Vec<f32>,
    ratio: Vec<f32>,
}

impl Axis {
    fn new(first: i64, n: usize, antenna: f64) -> Axis {
        let offset: Vec<f32> = (0..n)
            .map(|k| ((first + k as i64) as f64 - antenna) as f32)
            .collect();
        let abs: Vec<f32> = offset.iter().map(|o| o.abs()).collect();
        let inv = abs
            .iter()
            .map(|&a| if a > 0.0 { 1.0 / a } else { 0.0 })
            .collect();
        let ratio = abs
            .iter()
            .map(|&a| if a > 1.0 { a / (a - 1.0) } else { 0.0 })
            .collect();
        Axis {
            offset,
            abs,
            inv,
            ratio,
        }
    }
}

impl MaskSurface {
    /// The surface of a radar at `center` (cell units) with its antenna `height_m` above the
    /// ground there, over the grid points within `reach` cells (the radius where its detection
    /// falls to 10 %; further out the surface is +inf: not needed). `source` and `radar` (its
    /// index) name the input in errors. The window's size is checked before it is allocated.
    ///
    /// ```
    /// use antroute_core::{geom::Point, terrain::{GridFrame, MaskSurface, Terrain}};
    /// let frame = GridFrame { cols: 41, rows: 41, origin: [0, 0], cell_km: 1.0 };
    /// let flat = Terrain::from_peaks("s.toml", frame, 200.0, &[]).unwrap();
    /// let mask = MaskSurface::new("s.toml", 0, &flat, Point::new(20.0, 20.0), 10.0, 15.0).unwrap();
    /// assert_eq!(mask.lowest_visible(25, 20), 200.0); // the ground itself is seen
    /// assert_eq!(mask.lowest_visible(40, 20), f64::INFINITY); // beyond the reach
    /// assert!(mask.sees(22.5, 21.0, 300.0));
    /// ```
    pub fn new(
        source: &str,
        radar: usize,
        terrain: &Terrain,
        center: Point,
        height_m: f64,
        reach: f64,
    ) -> Result<MaskSurface> {
        let field = |key: &str| format!("radar[{radar}].{key}");
        if !(center.x.is_finite() && center.y.is_finite())
            || center.x.abs() > 1e7
            || center.y.abs() > 1e7
        {
            return Err(Error::scenario(
                source,
                field("center"),
                format!(
                    "must be two finite numbers of cells within [-10000000, 10000000], got {}",
                    pair([center.x, center.y])
                ),
            ));
        }
        if !(height_m.is_finite() && (0.0..=MAX_ANTENNA_M).contains(&height_m)) {
            return Err(Error::scenario(
                source,
                field("height_m"),
                format!(
                    "must be from 0 to {MAX_ANTENNA_M} m above the ground, got {}",
                    num(height_m)
                ),
            ));
        }
        if !(reach.is_finite() && reach > 0.0 && reach <= 1e7) {
            return Err(Error::scenario(
                source,
                field("radius"),
                format!(
                    "must be a positive finite number of cells of at most 10000000, got {}",
                    num(reach)
                ),
            ));
        }
        let frame = terrain.frame();
        let (cx, cy) = (
            center.x - frame.origin[0] as f64,
            center.y - frame.origin[1] as f64,
        );
        // The window: the reach's box (with two cells to spare for the sweep's neighbours), cut
        // to the rectangle spanning the map and the antenna's neighbourhood, which holds every
        // ray from the antenna to the map.
        let span = |c: f64, n: usize| {
            let g = c.round() as i64;
            let lo = ((c - reach - 2.0).ceil() as i64).max((g - 1).min(0));
            let hi = ((c + reach + 2.0).floor() as i64).min((g + 1).max(n as i64 - 1));
            (lo, (hi - lo + 1) as u64)
        };
        let ((col0, cols), (row0, rows)) = (span(cx, frame.cols), span(cy, frame.rows));
        if cols.saturating_mul(rows) > MAX_MASK_CELLS as u64 {
            return Err(Error::limit(
                source,
                field("radius"),
                format!(
                    "the masking surface of this radar would cover {cols} x {rows} grid points, \
                     more than the limit of {MAX_MASK_CELLS} (8192 x 8192): use a smaller radius \
                     or map"
                ),
            ));
        }
        let (cols, rows) = (cols as usize, rows as usize);
        let antenna_z = terrain.height_at(center.x, center.y) + height_m;
        let mut surface = MaskSurface {
            first: [col0, row0],
            cols,
            rows,
            values: Vec::new(),
            origin: frame.origin,
            antenna: center,
            antenna_z,
            reach,
        };
        surface.values = surface.sweep(terrain, cx, cy);
        Ok(surface)
    }

    /// The sweep of the module comment, over the window; returns the masking altitudes.
    fn sweep(&self, terrain: &Terrain, cx: f64, cy: f64) -> Vec<f32> {
        let (cols, rows) = (self.cols, self.rows);
        let xs = Axis::new(self.first[0], cols, cx);
        let ys = Axis::new(self.first[1], rows, cy);
        let cell_km = terrain.frame().cell_km;
        let drop_per_cell2 = (DROP_PER_KM2 * cell_km * cell_km) as f32;
        let x_drop: Vec<f32> = xs.offset.iter().map(|o| o * o * drop_per_cell2).collect();
        let z0 = self.antenna_z as f32;
        let ground = |i: usize, j: usize| {
            terrain.height(self.first[0] + i as i64, self.first[1] + j as i64) as f32
        };
        let mut ground_row = vec![0.0f32; cols];

        // E starts as the lowered ground: height - drop - antenna altitude.
        let mut e = vec![0.0f32; cols * rows];
        for j in 0..rows {
            self.ground_row(terrain, j, &mut ground_row);
            let y_part = ys.offset[j] * ys.offset[j] * drop_per_cell2 + z0;
            let row = &mut e[j * cols..(j + 1) * cols];
            for ((v, h), d) in row.iter_mut().zip(&ground_row).zip(&x_drop) {
                *v = h - d - y_part;
            }
        }

        // Within one cell of the antenna: the exact answer.
        for j in 0..rows {
            for i in 0..cols {
                if xs.abs[i] <= 1.0 && ys.abs[j] <= 1.0 {
                    let (h, lowest) = (ground(i, j), self.exact_lowest(terrain, i, j) as f32);
                    if lowest > h {
                        e[j * cols + i] += lowest - h;
                    }
                }
            }
        }

        // Half-width (in columns) of each row's computed span: the reach's chord, widened so that
        // it never grows outward and holds every neighbour a computed point needs.
        let r1 = self.reach as f32 + 1.0;
        let half = |j: usize| {
            let y = (ys.abs[j] - 1.0).max(0.0);
            (r1 * r1 - y * y).max(0.0).sqrt() + 1.0
        };
        let span_of = |j: usize| {
            let h = half(j);
            let lo = (cx as f32 - self.first[0] as f32 - h).ceil().max(0.0) as usize;
            let hi = ((cx as f32 - self.first[0] as f32 + h).floor() as usize).min(cols - 1);
            (lo, hi)
        };

        // The rows within one cell of the antenna's row (one row, or two when it lies between
        // rows) lean on each other: swept together, column by column outward.
        let central: Vec<usize> = (0..rows).filter(|&j| ys.abs[j] < 1.0).collect();
        {
            let partner = |k: usize| central[(k + 1) % central.len()];
            let (lo, hi) = span_of(central[0]);
            let cols_out = (0..cols).filter(|&i| xs.abs[i] > 1.0 && (lo..=hi).contains(&i));
            let (right, left): (Vec<usize>, Vec<usize>) =
                cols_out.partition(|&i| xs.offset[i] > 0.0);
            for i in right.into_iter().chain(left.into_iter().rev()) {
                let inner = if xs.offset[i] > 0.0 { i - 1 } else { i + 1 };
                for (k, &j) in central.iter().enumerate() {
                    let jb = partner(k);
                    let (a, b) = (e[j * cols + inner], e[jb * cols + inner]);
                    let w = ys.abs[j] * xs.inv[i];
                    let sight = (a + w * (b - a)) * xs.ratio[i];
                    let v = &mut e[j * cols + i];
                    *v = v.max(sight);
                }
            }
        }

        // The other rows, outward both ways.
        let top = *central.last().unwrap_or(&0);
        let bottom = *central.first().unwrap_or(&0);
        for j in (top + 1..rows).chain((0..bottom).rev()) {
            let (lo, hi) = span_of(j);
            if lo > hi {
                continue;
            }
            let up = ys.offset[j] > 0.0;
            let (cur, prev) = if up {
                let (before, after) = e.split_at_mut(j * cols);
                (&mut after[..cols], &before[(j - 1) * cols..j * cols])
            } else {
                let (before, after) = e.split_at_mut((j + 1) * cols);
                (&mut before[j * cols..], &after[..cols])
            };
            sweep_row(cur, prev, &xs, ys.abs[j], ys.inv[j], ys.ratio[j], lo, hi);
        }

        // Back to altitudes: M = max(ground, E + drop + antenna altitude); +inf beyond the reach.
        let reach2 = (self.reach * self.reach) as f32;
        let x2: Vec<f32> = xs.offset.iter().map(|o| o * o).collect();
        for j in 0..rows {
            self.ground_row(terrain, j, &mut ground_row);
            let y2 = ys.offset[j] * ys.offset[j];
            let y_part = y2 * drop_per_cell2 + z0;
            let row = &mut e[j * cols..(j + 1) * cols];
            for (((v, &h), &d), &x2) in row.iter_mut().zip(&ground_row).zip(&x_drop).zip(&x2) {
                // Recomputed exactly as the first pass did: equal where the ground itself is seen,
                // which then keeps its height exactly rather than after an f32 round trip.
                let lowered = h - d - y_part;
                let m = if *v <= lowered {
                    h
                } else {
                    h.max(*v + d + y_part)
                };
                *v = if x2 + y2 > reach2 { f32::INFINITY } else { m };
            }
        }
        e
    }

    /// The ground heights of window row `j` into `out`: the grid's row, continued flat beyond its
    /// edges (as [`Terrain::height`] clamps), copied as one slice where the window is on the grid.
    fn ground_row(&self, terrain: &Terrain, j: usize, out: &mut [f32]) {
        let frame = terrain.frame();
        let (gcols, grows) = (frame.cols as i64, frame.rows as i64);
        let gj = (self.first[1] + j as i64).clamp(0, grows - 1) as usize;
        let src = &terrain.heights()[gj * frame.cols..(gj + 1) * frame.cols];
        // Window columns [lo, hi) fall on grid columns [lo + first, hi + first).
        let lo = (-self.first[0]).clamp(0, self.cols as i64) as usize;
        let hi = (gcols - self.first[0]).clamp(lo as i64, self.cols as i64) as usize;
        out[..lo].fill(src[0]);
        if hi > lo {
            let g = (lo as i64 + self.first[0]) as usize;
            out[lo..hi].copy_from_slice(&src[g..g + (hi - lo)]);
        }
        out[hi..].fill(src[frame.cols - 1]);
    }

    /// The exact lowest altitude at which the antenna sees window point (i, j): by bisection on
    /// [`line_of_sight`] to a millimetre (used for the few points next to the antenna only).
    fn exact_lowest(&self, terrain: &Terrain, i: usize, j: usize) -> f64 {
        let (gi, gj) = (self.first[0] + i as i64, self.first[1] + j as i64);
        let p = Point::new((self.origin[0] + gi) as f64, (self.origin[1] + gj) as f64);
        let ground = terrain.height(gi, gj);
        let seen = |z: f64| line_of_sight(terrain, self.antenna, self.antenna_z, p, z);
        if seen(ground) {
            return ground;
        }
        let (mut lo, mut hi) = (ground, ground + 100.0);
        while !seen(hi) && hi - ground < 1e6 {
            (lo, hi) = (hi, ground + 2.0 * (hi - ground));
        }
        while hi - lo > 1e-3 {
            let mid = 0.5 * (lo + hi);
            if seen(mid) {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        hi
    }

    /// The lowest altitude (metres AMSL) at which the radar sees a point above grid point
    /// (column `i`, row `j`); the ground height where it sees the ground, +inf beyond its reach.
    #[inline]
    pub fn lowest_visible(&self, i: usize, j: usize) -> f64 {
        self.window_value(i as i64, j as i64)
    }

    #[inline]
    fn window_value(&self, gi: i64, gj: i64) -> f64 {
        let (wi, wj) = (gi - self.first[0], gj - self.first[1]);
        if wi < 0 || wj < 0 || wi >= self.cols as i64 || wj >= self.rows as i64 {
            return f64::INFINITY;
        }
        f64::from(self.values[wj as usize * self.cols + wi as usize])
    }

    /// Whether the radar sees the point `(x, y)` (cell units) at altitude `z` (metres AMSL): one
    /// comparison with the surface, read exactly at grid points and interpolated bilinearly
    /// between them (an approximation off the grid; not seen where a corner is beyond the reach).
    #[inline]
    pub fn sees(&self, x: f64, y: f64, z: f64) -> bool {
        let (u, v) = (x - self.origin[0] as f64, y - self.origin[1] as f64);
        let (i0, j0) = (u.floor(), v.floor());
        let (fu, fv) = (u - i0, v - j0);
        let (i0, j0) = (i0 as i64, j0 as i64);
        if fu == 0.0 && fv == 0.0 {
            return z >= self.window_value(i0, j0);
        }
        let m = |di: i64, dj: i64| self.window_value(i0 + di, j0 + dj);
        let (m00, m10, m01, m11) = (m(0, 0), m(1, 0), m(0, 1), m(1, 1));
        let south = m00 + fu * (m10 - m00);
        let north = m01 + fu * (m11 - m01);
        let at = south + fv * (north - south);
        !at.is_nan() && z >= at
    }

    /// The antenna's position (cell units) and altitude (metres AMSL).
    pub fn antenna(&self) -> (Point, f64) {
        (self.antenna, self.antenna_z)
    }

    /// The reach in cells beyond which the surface is +inf.
    pub fn reach(&self) -> f64 {
        self.reach
    }
}

/// One row of the sweep away from the antenna's row: `cur` holds the lowered ground and becomes E,
/// `prev` is the finished row one step closer to the antenna; columns `lo..=hi` are computed.
/// `ay` is the row's distance from the antenna in rows (at least 1), `inv_ay` its inverse and
/// `ratio_y` = ay / (ay - 1).
#[allow(clippy::too_many_arguments)]
fn sweep_row(
    cur: &mut [f32],
    prev: &[f32],
    xs: &Axis,
    ay: f32,
    inv_ay: f32,
    ratio_y: f32,
    lo: usize,
    hi: usize,
) {
    // Points at least as far off in y as in x: the ray crosses the previous row between the
    // column below and its neighbour towards the antenna, |x| / |y| of the way.
    let mut band_lo = hi + 1;
    let mut band_hi = lo;
    for i in lo..=hi {
        if xs.abs[i] > ay {
            continue;
        }
        band_lo = band_lo.min(i);
        band_hi = band_hi.max(i);
        if ay <= 1.0 && xs.abs[i] <= 1.0 {
            continue; // next to the antenna: exact already
        }
        let toward = if xs.offset[i] > 0.0 {
            i - 1
        } else if xs.offset[i] < 0.0 {
            i + 1
        } else {
            i
        };
        let (a, b) = (prev[i], prev[toward]);
        let w = xs.abs[i] * inv_ay;
        let sight = (a + w * (b - a)) * ratio_y;
        cur[i] = cur[i].max(sight);
    }
    if band_lo > band_hi {
        // Cannot happen: the span holds the antenna's nearest column, within half a column of it.
        return;
    }
    // Points further off in x: the ray crosses the previous column between this row's point and
    // the previous row's, |y| / |x| of the way; swept outward so that this row's is done.
    for i in band_hi + 1..=hi {
        let v = outer(cur[i - 1], prev[i - 1], xs, i, ay);
        cur[i] = cur[i].max(v);
    }
    for i in (lo..band_lo).rev() {
        let v = outer(cur[i + 1], prev[i + 1], xs, i, ay);
        cur[i] = cur[i].max(v);
    }
}

/// The sight line at a point further off in x than in y, from the effective heights `a` (same row)
/// and `b` (previous row) of the column one step closer to the antenna.
#[inline(always)]
fn outer(a: f32, b: f32, xs: &Axis, i: usize, ay: f32) -> f32 {
    let w = ay * xs.inv[i];
    (a + w * (b - a)) * xs.ratio[i]
}
