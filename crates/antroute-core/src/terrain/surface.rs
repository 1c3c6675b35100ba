//! The ground: heights in metres at the planning grid's points, from eq. 9 peaks and/or a given
//! grid (a DEM the Python side has read), validated, and bilinear between the points.

use crate::error::{Error, Result, num, pair};
use crate::geom::Point;
use crate::scenario::MapSpec;

/// Lowest ground accepted, in metres above sea level (the Dead Sea shore is at -430 m).
pub const MIN_HEIGHT_M: f64 = -500.0;
/// Highest ground accepted, in metres above sea level (Everest is at 8849 m).
pub const MAX_HEIGHT_M: f64 = 9000.0;
/// Largest terrain grid accepted, in grid points (8192 x 8192, 256 MiB of heights).
pub const MAX_TERRAIN_CELLS: usize = 8192 * 8192;
/// Most eq. 9 peaks accepted.
pub const MAX_PEAKS: usize = 10_000;
/// Most peak-times-grid-point evaluations accepted (about a second of work).
const MAX_PEAK_WORK: f64 = 2e9;
/// Beyond this many spreads from its centre a peak adds less than e^-36 of its height
/// (under 1e-11 m for any accepted height): it is not evaluated there.
const PEAK_REACH_SPREADS: f64 = 6.0;

/// The planning map's grid as the terrain sees it: `cols` x `rows` points, point (i, j) at cell
/// coordinate `(origin[0] + i, origin[1] + j)`, `cell_km` apart.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GridFrame {
    pub cols: usize,
    pub rows: usize,
    pub origin: [i64; 2],
    pub cell_km: f64,
}

impl GridFrame {
    /// The grid of a scenario's map.
    pub fn of_map(map: &MapSpec) -> GridFrame {
        GridFrame {
            cols: map.cells[0] as usize,
            rows: map.cells[1] as usize,
            origin: map.origin(),
            cell_km: map.cell_km,
        }
    }

    /// The position of grid point (column `i`, row `j`) in cell units, as the lattice places it.
    pub fn point(&self, i: usize, j: usize) -> Point {
        Point::new(
            (self.origin[0] + i as i64) as f64,
            (self.origin[1] + j as i64) as f64,
        )
    }

    fn check(&self, source: &str) -> Result<()> {
        if self.cols == 0 || self.rows == 0 {
            return Err(Error::scenario(
                source,
                "map.cells",
                format!(
                    "the terrain needs at least one grid point, got {} x {}",
                    self.cols, self.rows
                ),
            ));
        }
        if self
            .cols
            .checked_mul(self.rows)
            .is_none_or(|n| n > MAX_TERRAIN_CELLS)
        {
            return Err(Error::limit(
                source,
                "map.cells",
                format!(
                    "a terrain of {} x {} grid points is more than the limit of {} (8192 x 8192)",
                    self.cols, self.rows, MAX_TERRAIN_CELLS
                ),
            ));
        }
        if !(self.cell_km.is_finite() && self.cell_km > 0.0) {
            return Err(Error::scenario(
                source,
                "map.cell_km",
                format!(
                    "must be a positive finite number of km, got {}",
                    num(self.cell_km)
                ),
            ));
        }
        Ok(())
    }
}

/// One mountain of the paper's eq. 9: T_i exp(-((x - x0)/xs)^2 - ((y - y0)/ys)^2).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Peak {
    /// [x0, y0] in cells.
    pub center: [f64; 2],
    /// T_i, metres (negative for a valley).
    pub height_m: f64,
    /// [xs, ys] in cells.
    pub spread: [f64; 2],
}

impl Peak {
    /// This peak's contribution at `(x, y)` (cells), eq. (9).
    pub fn height_at(&self, x: f64, y: f64) -> f64 {
        let u = (x - self.center[0]) / self.spread[0];
        let v = (y - self.center[1]) / self.spread[1];
        self.height_m * (-u * u - v * v).exp()
    }

    fn check(&self, source: &str, k: usize) -> Result<()> {
        let field = |key: &str| format!("terrain.peak[{k}].{key}");
        if !self.center.iter().all(|c| c.is_finite() && c.abs() <= 1e7) {
            return Err(Error::scenario(
                source,
                field("center"),
                format!(
                    "must be two finite numbers of cells within [-10000000, 10000000], got {}",
                    pair(self.center)
                ),
            ));
        }
        let span = MAX_HEIGHT_M - MIN_HEIGHT_M;
        if !(self.height_m.is_finite() && self.height_m.abs() <= span) {
            return Err(Error::scenario(
                source,
                field("height_m"),
                format!(
                    "must be a finite number of metres from -{span} to {span}, got {}",
                    num(self.height_m)
                ),
            ));
        }
        if !self
            .spread
            .iter()
            .all(|s| s.is_finite() && (1e-3..=1e7).contains(s))
        {
            return Err(Error::scenario(
                source,
                field("spread"),
                format!(
                    "must be two numbers of cells from 0.001 to 10000000, got {}",
                    pair(self.spread)
                ),
            ));
        }
        Ok(())
    }
}

/// Ground heights in metres AMSL at the grid points of the planning map; bilinear in between, and
/// beyond the grid's edge the edge's heights continue outward (so that a radar off the map sees
/// over defined ground).
#[derive(Debug, Clone, PartialEq)]
pub struct Terrain {
    frame: GridFrame,
    /// Row-major, row 0 at the south edge: `heights[j * cols + i]` is grid point (i, j).
    heights: Vec<f32>,
}

impl Terrain {
    /// A digest of the ground (its grid and every height, bit for bit), so that facts derived
    /// from it can be kept under a key that tells two grounds apart.
    pub fn fingerprint(&self) -> u64 {
        let f = &self.frame;
        let words = [
            f.cols as u64,
            f.rows as u64,
            f.origin[0] as u64,
            f.origin[1] as u64,
        ]
        .into_iter()
        .chain([f.cell_km.to_bits()])
        .chain(self.heights.iter().map(|h| u64::from(h.to_bits())));
        words.fold(0xcbf2_9ce4_8422_2325, |h, w| {
            (h ^ w).wrapping_mul(0x100_0000_01b3)
        })
    }

    /// Ground from eq. 9 peaks over a base level: T(x, y) = `base_m` + sum of the peaks.
    /// `source` names the scenario file in errors.
    ///
    /// ```
    /// use antroute_core::terrain::{GridFrame, Peak, Terrain};
    /// let frame = GridFrame { cols: 21, rows: 21, origin: [-10, -10], cell_km: 1.0 };
    /// let peak = Peak { center: [0.0, 0.0], height_m: 800.0, spread: [3.0, 3.0] };
    /// let t = Terrain::from_peaks("s.toml", frame, 100.0, &[peak]).unwrap();
    /// assert_eq!(t.height_at(0.0, 0.0), 900.0);
    /// ```
    pub fn from_peaks(source: &str, frame: GridFrame, base_m: f64, peaks: &[Peak]) -> Result<Self> {
        frame.check(source)?;
        if !(base_m.is_finite() && (MIN_HEIGHT_M..=MAX_HEIGHT_M).contains(&base_m)) {
            return Err(Error::scenario(
                source,
                "terrain.base_m",
                format!(
                    "must be from {MIN_HEIGHT_M} to {MAX_HEIGHT_M} m, got {}",
                    num(base_m)
                ),
            ));
        }
        let flat = Terrain {
            frame,
            heights: vec![base_m as f32; frame.cols * frame.rows],
        };
        flat.with_peaks(source, peaks)
    }

    /// Ground from a grid of heights, e.g. a DEM resampled onto the map: `shape` is
    /// [columns, rows] and must be the map's, `heights` row-major with row 0 at the south edge.
    /// `field` names the input in errors (e.g. `terrain.dem`). The size is checked before
    /// anything is allocated.
    pub fn from_grid(
        source: &str,
        field: &str,
        frame: GridFrame,
        shape: [usize; 2],
        heights: &[f64],
    ) -> Result<Self> {
        frame.check(source)?;
        if shape != [frame.cols, frame.rows] {
            return Err(Error::scenario(
                source,
                field,
                format!(
                    "has {} x {} samples (columns x rows), the map needs {} x {}",
                    shape[0], shape[1], frame.cols, frame.rows
                ),
            ));
        }
        let need = frame.cols * frame.rows;
        if heights.len() != need {
            return Err(Error::scenario(
                source,
                field,
                format!(
                    "holds {} heights, {} x {} samples need {need}",
                    heights.len(),
                    frame.cols,
                    frame.rows
                ),
            ));
        }
        let at = |k: usize| {
            let (i, j) = (k % frame.cols, k / frame.cols);
            let p = frame.point(i, j);
            format!("column {i}, row {j} (cell [{}, {}])", p.x, p.y)
        };
        let bad: Vec<usize> = (0..need).filter(|&k| !heights[k].is_finite()).collect();
        if let Some(&first) = bad.first() {
            return Err(Error::scenario(
                source,
                field,
                format!(
                    "{} of the {need} heights are not finite numbers (NaN or infinite, as no-data \
                     reads); the first at {}",
                    bad.len(),
                    at(first)
                ),
            ));
        }
        let range = MIN_HEIGHT_M..=MAX_HEIGHT_M;
        let out: Vec<usize> = (0..need)
            .filter(|&k| !range.contains(&heights[k]))
            .collect();
        if let Some(&first) = out.first() {
            return Err(Error::scenario(
                source,
                field,
                format!(
                    "{} of the {need} heights are outside {MIN_HEIGHT_M} to {MAX_HEIGHT_M} m; the \
                     first, {} m, at {}",
                    out.len(),
                    num(heights[first]),
                    at(first)
                ),
            ));
        }
        Ok(Terrain {
            frame,
            heights: heights.iter().map(|&h| h as f32).collect(),
        })
    }

    /// This ground with eq. 9 peaks added (the "and" of a DEM and peaks). The result must stay
    /// within -500 to 9000 m.
    pub fn with_peaks(mut self, source: &str, peaks: &[Peak]) -> Result<Self> {
        if peaks.len() > MAX_PEAKS {
            return Err(Error::limit(
                source,
                "terrain.peak",
                format!(
                    "{} peaks are more than the limit of {MAX_PEAKS}",
                    peaks.len()
                ),
            ));
        }
        for (k, peak) in peaks.iter().enumerate() {
            peak.check(source, k)?;
        }
        let boxes: Vec<_> = peaks.iter().map(|p| self.peak_box(p)).collect();
        let work: f64 = boxes
            .iter()
            .map(|b| (b.0.len() as f64) * (b.1.len() as f64))
            .sum();
        if work > MAX_PEAK_WORK {
            return Err(Error::limit(
                source,
                "terrain.peak",
                format!(
                    "{} peaks over {} x {} grid points would take about {} evaluations (limit {}); \
                     use fewer or narrower peaks",
                    peaks.len(),
                    self.frame.cols,
                    self.frame.rows,
                    num(work.round()),
                    num(MAX_PEAK_WORK)
                ),
            ));
        }
        let cols = self.frame.cols;
        let mut sum = vec![0.0f64; self.heights.len()];
        for (peak, (ci, rj)) in peaks.iter().zip(boxes) {
            // eq. (9) is separable: exp(-u^2 - v^2) = exp(-u^2) exp(-v^2).
            let ex: Vec<f64> = ci
                .clone()
                .map(|i| {
                    let u = (self.frame.point(i, 0).x - peak.center[0]) / peak.spread[0];
                    (-u * u).exp()
                })
                .collect();
            for j in rj {
                let v = (self.frame.point(0, j).y - peak.center[1]) / peak.spread[1];
                let ty = peak.height_m * (-v * v).exp();
                let row = &mut sum[j * cols + ci.start..j * cols + ci.end];
                for (s, e) in row.iter_mut().zip(&ex) {
                    *s += ty * e;
                }
            }
        }
        for (k, (h, s)) in self.heights.iter_mut().zip(&sum).enumerate() {
            let total = f64::from(*h) + s;
            if !(MIN_HEIGHT_M..=MAX_HEIGHT_M).contains(&total) {
                let (i, j) = (k % cols, k / cols);
                let p = self.frame.point(i, j);
                return Err(Error::scenario(
                    source,
                    "terrain.peak",
                    format!(
                        "the peaks make the ground {} m at column {i}, row {j} (cell [{}, {}]), \
                         outside {MIN_HEIGHT_M} to {MAX_HEIGHT_M} m",
                        num(total),
                        p.x,
                        p.y
                    ),
                ));
            }
            *h = total as f32;
        }
        Ok(self)
    }

    /// The grid columns and rows where `peak` adds more than e^-36 of its height.
    fn peak_box(&self, peak: &Peak) -> (std::ops::Range<usize>, std::ops::Range<usize>) {
        let span = |center: f64, spread: f64, origin: i64, n: usize| {
            let lo = (center - PEAK_REACH_SPREADS * spread - origin as f64).ceil();
            let hi = (center + PEAK_REACH_SPREADS * spread - origin as f64).floor();
            let lo = lo.clamp(0.0, n as f64) as usize;
            let hi = (hi + 1.0).clamp(0.0, n as f64) as usize;
            lo..hi.max(lo)
        };
        let f = &self.frame;
        (
            span(peak.center[0], peak.spread[0], f.origin[0], f.cols),
            span(peak.center[1], peak.spread[1], f.origin[1], f.rows),
        )
    }

    /// The grid this terrain covers.
    pub fn frame(&self) -> GridFrame {
        self.frame
    }

    /// The heights, row-major with row 0 at the south edge.
    pub fn heights(&self) -> &[f32] {
        &self.heights
    }

    /// Height at grid point (column `i`, row `j`), clamped onto the grid.
    #[inline]
    pub fn height(&self, i: i64, j: i64) -> f64 {
        let i = i.clamp(0, self.frame.cols as i64 - 1) as usize;
        let j = j.clamp(0, self.frame.rows as i64 - 1) as usize;
        f64::from(self.heights[j * self.frame.cols + i])
    }

    /// The highest ground of the grid, in metres.
    pub fn max_height(&self) -> f64 {
        self.heights
            .iter()
            .fold(f64::NEG_INFINITY, |m, &h| m.max(f64::from(h)))
    }

    /// Ground height in metres at `(x, y)` in cell units: bilinear between the four surrounding
    /// grid points; beyond the grid the nearest edge point's value (the edge continues flat).
    ///
    /// ```
    /// use antroute_core::terrain::{GridFrame, Terrain};
    /// let frame = GridFrame { cols: 2, rows: 2, origin: [0, 0], cell_km: 1.0 };
    /// let t = Terrain::from_grid("dem", "terrain.dem", frame, [2, 2], &[0.0, 100.0, 200.0, 300.0])
    ///     .unwrap();
    /// assert_eq!(t.height_at(0.5, 0.5), 150.0);
    /// assert_eq!(t.height_at(0.25, 0.0), 25.0);
    /// assert_eq!(t.height_at(-3.0, 9.0), 200.0);
    /// ```
    #[inline]
    pub fn height_at(&self, x: f64, y: f64) -> f64 {
        let (i0, fu) = Self::axis(x - self.frame.origin[0] as f64, self.frame.cols);
        let (j0, fv) = Self::axis(y - self.frame.origin[1] as f64, self.frame.rows);
        let cols = self.frame.cols;
        let i1 = (i0 + 1).min(cols - 1);
        let j1 = (j0 + 1).min(self.frame.rows - 1);
        let h = |i: usize, j: usize| f64::from(self.heights[j * cols + i]);
        let south = h(i0, j0) + fu * (h(i1, j0) - h(i0, j0));
        let north = h(i0, j1) + fu * (h(i1, j1) - h(i0, j1));
        south + fv * (north - south)
    }

    /// The lower grid index along one axis and the fraction towards the next, for a coordinate
    /// `u` relative to the grid's first point, clamped onto the `n` points.
    ///
    /// The conversions go through i64 (grids have far fewer than 2^53 points, and u lies in
    /// [0, n - 1] where it is converted): the same values as through usize, but one instruction
    /// each on x86-64, where a float to or from usize takes a branch and several (they were 40 %
    /// of `height_at`'s instructions, which a cold 3D plan calls millions of times). The clamp is
    /// `f64::clamp`'s two comparisons without its check of its bounds' order.
    #[inline]
    fn axis(u: f64, n: usize) -> (usize, f64) {
        let last = (n as i64 - 1) as f64;
        let mut u = if u.is_nan() { 0.0 } else { u };
        if u < 0.0 {
            u = 0.0;
        }
        if u > last {
            u = last;
        }
        // u >= 0 here, so the cast's truncation is its floor (`f64::floor` is a call into libm
        // on the default x86-64 target, which has no rounding instruction: 8 % of a cold 3D
        // plan's instructions went there)
        let i0 = (u as i64 as usize).min(n.saturating_sub(2));
        (i0, u - i0 as i64 as f64)
    }

    /// `axis` as it was written before (through usize, with `f64::clamp`), for the test that
    /// both give the same bits.
    #[cfg(test)]
    fn axis_by_usize(u: f64, n: usize) -> (usize, f64) {
        let last = (n - 1) as f64;
        let u = if u.is_nan() { 0.0 } else { u.clamp(0.0, last) };
        let i0 = (u as usize).min(n.saturating_sub(2));
        (i0, u - i0 as f64)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The grid index and fraction through i64 are those through usize, bit for bit, on every
    /// kind of coordinate: inside, on grid points, beyond either edge, -0, infinities and NaN.
    #[test]
    fn axis_through_i64_gives_the_bits_of_axis_through_usize() {
        let mut state = 0x9e37_79b9_7f4a_7c15u64;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state
        };
        let special = [
            0.0,
            -0.0,
            1.0,
            0.5,
            -1e-300,
            1e-300,
            46.999_999_999_999_99,
            47.0,
            47.000_000_000_000_01,
            1e300,
            -1e300,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
        ];
        for n in [1, 2, 3, 48, 64, 1025] {
            let random = (0..20_000).map(|_| {
                let r = next();
                (r >> 11) as f64 / (1u64 << 53) as f64 * (n as f64 + 4.0) - 2.0
            });
            for u in special.into_iter().chain(random) {
                let (a, b) = (Terrain::axis(u, n), Terrain::axis_by_usize(u, n));
                assert_eq!((a.0, a.1.to_bits()), (b.0, b.1.to_bits()), "{u} of {n}");
            }
        }
    }

    fn frame(cols: usize, rows: usize) -> GridFrame {
        GridFrame {
            cols,
            rows,
            origin: [-(cols as i64) / 2, -(rows as i64) / 2],
            cell_km: 1.0,
        }
    }

    #[test]
    fn eq9_values_at_grid_points_and_between() {
        let peaks = [
            Peak {
                center: [2.0, -3.0],
                height_m: 1200.0,
                spread: [4.0, 2.0],
            },
            Peak {
                center: [-5.0, 4.0],
                height_m: 600.0,
                spread: [3.0, 6.0],
            },
        ];
        let t = Terrain::from_peaks("s.toml", frame(31, 25), 50.0, &peaks).unwrap();
        let eq9 = |x: f64, y: f64| {
            50.0 + 1200.0 * (-((x - 2.0) / 4.0).powi(2) - ((y + 3.0) / 2.0).powi(2)).exp()
                + 600.0 * (-((x + 5.0) / 3.0).powi(2) - ((y - 4.0) / 6.0).powi(2)).exp()
        };
        for (x, y) in [
            (2.0, -3.0),
            (-5.0, 4.0),
            (0.0, 0.0),
            (10.0, -12.0),
            (-15.0, 12.0),
        ] {
            assert!(
                (t.height_at(x, y) - eq9(x, y)).abs() < 1e-3,
                "at ({x}, {y})"
            );
        }
        // The top of the first peak: T_1 + base + the second peak's tail there (0.67 m).
        assert!((t.height_at(2.0, -3.0) - 1250.67).abs() < 0.01);
    }

    #[test]
    fn bilinear_is_linear_along_grid_lines_and_clamped_beyond_the_edge() {
        let f = GridFrame {
            cols: 3,
            rows: 2,
            origin: [10, 20],
            cell_km: 2.0,
        };
        let t = Terrain::from_grid(
            "d.npy",
            "terrain.dem",
            f,
            [3, 2],
            &[0., 10., 40., 100., 110., 140.],
        )
        .unwrap();
        assert_eq!(t.height_at(10.0, 20.0), 0.0);
        assert_eq!(t.height_at(11.5, 20.0), 25.0);
        assert_eq!(t.height_at(12.0, 20.5), 90.0);
        assert_eq!(t.height_at(10.5, 20.5), 55.0);
        assert_eq!(t.height_at(50.0, 20.0), 40.0);
        assert_eq!(t.height_at(11.0, -100.0), 10.0);
        assert_eq!(t.height_at(11.0, 100.0), 110.0);
    }

    #[test]
    fn bad_grids_are_refused_with_what_and_where() {
        let f = frame(3, 2);
        let err = |shape: [usize; 2], h: &[f64]| {
            Terrain::from_grid("dem.tif", "terrain.dem", f, shape, h)
                .unwrap_err()
                .to_string()
        };
        assert_eq!(
            err([2, 3], &[0.0; 6]),
            "dem.tif: terrain.dem: has 2 x 3 samples (columns x rows), the map needs 3 x 2"
        );
        assert_eq!(
            err([3, 2], &[0.0; 5]),
            "dem.tif: terrain.dem: holds 5 heights, 3 x 2 samples need 6"
        );
        assert_eq!(
            err([3, 2], &[0.0, 0.0, 0.0, 0.0, f64::NAN, f64::INFINITY]),
            "dem.tif: terrain.dem: 2 of the 6 heights are not finite numbers (NaN or infinite, \
             as no-data reads); the first at column 1, row 1 (cell [0, 0])"
        );
        assert_eq!(
            err([3, 2], &[0.0, 9000.5, 0.0, -600.0, 0.0, 0.0]),
            "dem.tif: terrain.dem: 2 of the 6 heights are outside -500 to 9000 m; the first, \
             9000.5 m, at column 1, row 0 (cell [0, -1])"
        );
    }

    #[test]
    fn sizes_and_peaks_are_checked_before_allocation() {
        let huge = GridFrame {
            cols: 1 << 40,
            rows: 1 << 40,
            origin: [0, 0],
            cell_km: 1.0,
        };
        assert_eq!(
            Terrain::from_peaks("s.toml", huge, 0.0, &[])
                .unwrap_err()
                .to_string(),
            format!(
                "s.toml: map.cells: a terrain of {0} x {0} grid points is more than the limit of \
                 67108864 (8192 x 8192)",
                1u64 << 40
            )
        );
        let wide = Peak {
            center: [0.0, 0.0],
            height_m: 10.0,
            spread: [1e6, 1e6],
        };
        let msg = Terrain::from_peaks("s.toml", frame(8192, 8192), 0.0, &[wide; 40])
            .unwrap_err()
            .to_string();
        assert!(
            msg.starts_with("s.toml: terrain.peak: 40 peaks over 8192 x 8192 grid points"),
            "{msg}"
        );
        let tall = Peak {
            center: [0.0, 0.0],
            height_m: 9500.0,
            spread: [2.0, 2.0],
        };
        assert_eq!(
            Terrain::from_peaks("s.toml", frame(5, 5), 0.0, &[tall])
                .unwrap_err()
                .to_string(),
            "s.toml: terrain.peak: the peaks make the ground 9500 m at column 2, row 2 (cell [0, \
             0]), outside -500 to 9000 m"
        );
        let bad = Peak {
            spread: [0.0, 1.0],
            ..tall
        };
        assert_eq!(
            Terrain::from_peaks("s.toml", frame(5, 5), 0.0, &[tall, bad])
                .unwrap_err()
                .to_string(),
            "s.toml: terrain.peak[1].spread: must be two numbers of cells from 0.001 to 10000000, \
             got [0, 1]"
        );
        assert_eq!(
            Terrain::from_peaks("s.toml", frame(5, 5), f64::NAN, &[])
                .unwrap_err()
                .to_string(),
            "s.toml: terrain.base_m: must be from -500 to 9000 m, got NaN"
        );
    }
}
