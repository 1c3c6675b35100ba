//! Obstacle rasters (`[[obstacles]]`): forbidden airspace given as blocked cells of the map,
//! held as a bitmap (one bit per grid point), never as a polygon per cell. A blocked cell is the
//! closed unit square centred on its grid point; no route may touch it (with 8 headings this
//! forbids cutting corners, as the MovingAI benchmarks do). The Python package reads the raster
//! files onto the grid and attaches the bits (`cells`), as it attaches a DEM's heights; a JSON
//! definition carries them (base64 of the packed bits) so that a result file is checked alone.

use super::Scenario;
use crate::error::{Error, Result, num, pair};
use crate::geom::{self, Point};
use serde::de::{self, Deserializer};
use serde::ser::{SerializeStruct, Serializer};
use serde::{Deserialize, Serialize};
use std::fmt;
use std::sync::Arc;

/// Most `[[obstacles]]` layers one scenario may hold (each carries a bitmap of the whole map).
pub const MAX_OBSTACLE_LAYERS: usize = 16;
/// Most entries of `blocked_values`.
pub const MAX_BLOCKED_VALUES: usize = 256;

/// One raster of blocked cells (`[[obstacles]]`): the file and how to read it, as the user wrote
/// them, and the cells read from it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObstacleSpec {
    /// The raster: an image (PNG, ...), a numpy `.npy` of booleans, a GeoTIFF or a MovingAI
    /// `.map`; a relative path is relative to the scenario file.
    pub raster: String,
    /// Images: pixels darker than this (0 to 255) are blocked (default 128); GeoTIFFs: values
    /// above it are blocked.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub threshold: Option<f64>,
    /// Images: pixels of exactly this colour [r, g, b] are blocked (instead of a threshold).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub color: Option<[u8; 3]>,
    /// GeoTIFFs: the values that are blocked (instead of a threshold).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub blocked_values: Vec<f64>,
    /// Cell coordinate of the raster's south-west pixel (default: the map's origin), when it is
    /// not placed by geo-referencing.
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "super::pair::optional_pair::<_, _, super::pair::Xy>"
    )]
    pub origin: Option<[f64; 2]>,
    /// Size of a raster pixel, km (default: the map's `cell_km`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cell_km: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// The blocked cells of the map, as read from `raster`. Carried in the JSON definition, never
    /// in TOML (`to_toml` keeps `raster`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cells: Option<Bitmap>,
}

/// One bit per grid point of a `cols` x `rows` map, row 0 at the south edge: bit (i, j) is the
/// cell at (origin_x + i, origin_y + j). Rows are padded to whole words. Shared, not copied,
/// when the scenario is cloned.
#[derive(Clone, PartialEq)]
pub struct Bitmap {
    cols: usize,
    rows: usize,
    words_per_row: usize,
    words: Arc<[u64]>,
}

impl fmt::Debug for Bitmap {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "Bitmap({} x {}, {} blocked)",
            self.cols,
            self.rows,
            self.count()
        )
    }
}

/// Refuses a size over the map's limits before anything is allocated for it.
fn check_size(cols: usize, rows: usize) -> std::result::Result<(), String> {
    let side = super::MAX_MAP_SIDE as usize;
    if cols == 0 || rows == 0 || cols > side || rows > side {
        return Err(format!(
            "{cols} x {rows} cells; a raster has from 1 to {side} columns and rows"
        ));
    }
    Ok(())
}

impl Bitmap {
    /// The bitmap of `cols` x `rows` cells blocked where `blocked(i, j)` says (column i, row j
    /// from the south); refused over 4096 x 4096 before allocating.
    pub fn from_fn(
        cols: usize,
        rows: usize,
        mut blocked: impl FnMut(usize, usize) -> bool,
    ) -> std::result::Result<Bitmap, String> {
        check_size(cols, rows)?;
        let words_per_row = cols.div_ceil(64);
        let mut words = vec![0u64; words_per_row * rows];
        for j in 0..rows {
            for i in 0..cols {
                if blocked(i, j) {
                    words[j * words_per_row + i / 64] |= 1 << (i % 64);
                }
            }
        }
        Ok(Bitmap {
            cols,
            rows,
            words_per_row,
            words: words.into(),
        })
    }

    /// The bitmap of packed bits: cell k = j * cols + i (row-major, row 0 south) is bit k % 8 of
    /// byte k / 8 (numpy's `packbits(..., bitorder="little")` of the rows south first).
    pub fn from_packed(
        cols: usize,
        rows: usize,
        bytes: &[u8],
    ) -> std::result::Result<Bitmap, String> {
        check_size(cols, rows)?;
        let wanted = (cols * rows).div_ceil(8);
        if bytes.len() != wanted {
            return Err(format!(
                "{} bytes of packed bits do not make {cols} x {rows} cells ({wanted} bytes)",
                bytes.len()
            ));
        }
        Bitmap::from_fn(cols, rows, |i, j| {
            let k = j * cols + i;
            bytes[k / 8] >> (k % 8) & 1 == 1
        })
    }

    /// The packed bits, as `from_packed` reads them.
    pub fn to_packed(&self) -> Vec<u8> {
        let mut out = vec![0u8; (self.cols * self.rows).div_ceil(8)];
        for (i, j) in self.blocked_cells() {
            let k = j * self.cols + i;
            out[k / 8] |= 1 << (k % 8);
        }
        out
    }

    /// Columns (west to east).
    pub fn cols(&self) -> usize {
        self.cols
    }

    /// Rows (south to north).
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// True if the cell at column `i`, row `j` is blocked (false off the bitmap).
    #[inline]
    pub fn blocked(&self, i: i64, j: i64) -> bool {
        if i < 0 || j < 0 || i as usize >= self.cols || j as usize >= self.rows {
            return false;
        }
        let (i, j) = (i as usize, j as usize);
        self.words[j * self.words_per_row + i / 64] >> (i % 64) & 1 == 1
    }

    /// How many cells are blocked.
    pub fn count(&self) -> usize {
        self.words.iter().map(|w| w.count_ones() as usize).sum()
    }

    /// The blocked cells (column, row), row by row from the south.
    pub fn blocked_cells(&self) -> impl Iterator<Item = (usize, usize)> + '_ {
        self.blocked_in(0..self.cols, 0..self.rows)
    }

    /// The blocked cells of the block `cols` x `rows` (clamped to the bitmap), row by row.
    pub fn blocked_in(
        &self,
        cols: std::ops::Range<usize>,
        rows: std::ops::Range<usize>,
    ) -> impl Iterator<Item = (usize, usize)> + '_ {
        let (c0, c1) = (cols.start, cols.end.min(self.cols));
        let rows = rows.start..rows.end.min(self.rows);
        let (w0, w1) = (c0 / 64, c1.div_ceil(64));
        rows.flat_map(move |j| {
            (w0..w1).flat_map(move |w| {
                let mut bits = self.words[j * self.words_per_row + w];
                std::iter::from_fn(move || {
                    while bits != 0 {
                        let b = bits.trailing_zeros() as usize;
                        bits &= bits - 1;
                        let i = w * 64 + b;
                        if (c0..c1).contains(&i) {
                            return Some((i, j));
                        }
                    }
                    None
                })
            })
        })
    }

    /// The cells blocked in either (same size).
    pub fn union(&self, other: &Bitmap) -> Bitmap {
        debug_assert_eq!((self.cols, self.rows), (other.cols, other.rows));
        let words: Vec<u64> = self
            .words
            .iter()
            .zip(other.words.iter())
            .map(|(a, b)| a | b)
            .collect();
        Bitmap {
            words: words.into(),
            ..self.clone()
        }
    }

    /// A blocked cell whose closed square the closed segment `a`-`b` touches (points in cells
    /// from the bitmap's cell (0, 0)), or None: the squares of the columns the segment spans are
    /// found from its height there (with a margin for rounding), and each blocked one among them
    /// is decided exactly (`geom::segment_touches_box`). The cost is about the cells it crosses.
    pub fn touched_by(&self, a: Point, b: Point) -> Option<(usize, usize)> {
        let (xlo, xhi) = (a.x.min(b.x), a.x.max(b.x));
        let (ylo, yhi) = (a.y.min(b.y), a.y.max(b.y));
        if !(xhi >= -0.5 && ylo <= self.rows as f64 - 0.5) || xlo > self.cols as f64 - 0.5 {
            return None; // off the bitmap (or NaN)
        }
        if yhi < -0.5 {
            return None;
        }
        let first = (xlo - 0.5).ceil().max(0.0) as usize;
        let last = ((xhi + 0.5).floor() as usize).min(self.cols - 1);
        let (dx, dy) = (b.x - a.x, b.y - a.y);
        let margin = 1e-9 * (1.0 + xhi.abs().max(yhi.abs()).max(xlo.abs()).max(ylo.abs()));
        for i in first..=last {
            let (cx0, cx1) = ((i as f64 - 0.5).max(xlo), (i as f64 + 0.5).min(xhi));
            // the segment's heights over the column, from its ends there
            let (y0, y1) = if dx == 0.0 {
                (ylo, yhi)
            } else {
                let at = |x: f64| a.y + (x - a.x) / dx * dy;
                let (p, q) = (at(cx0), at(cx1));
                (p.min(q).max(ylo), p.max(q).min(yhi))
            };
            let j0 = (y0 - margin - 0.5).ceil().max(0.0) as usize;
            let j1 = (y1 + margin + 0.5).floor();
            if j1 < 0.0 {
                continue;
            }
            let j1 = (j1 as usize).min(self.rows - 1);
            for j in j0..=j1 {
                if self.blocked(i as i64, j as i64) {
                    let (x, y) = (i as f64, j as f64);
                    if geom::segment_touches_box(a, b, [x - 0.5, y - 0.5, x + 0.5, y + 0.5]) {
                        return Some((i, j));
                    }
                }
            }
        }
        None
    }
}

const BASE64: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";

fn base64_encode(bytes: &[u8]) -> String {
    let mut out = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for chunk in bytes.chunks(3) {
        let n = chunk
            .iter()
            .enumerate()
            .fold(0u32, |n, (k, &b)| n | u32::from(b) << (16 - 8 * k));
        for k in 0..4 {
            if k <= chunk.len() {
                out.push(BASE64[(n >> (18 - 6 * k) & 63) as usize] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}

fn base64_decode(text: &str) -> std::result::Result<Vec<u8>, String> {
    let b = text.as_bytes();
    if !b.len().is_multiple_of(4) {
        return Err(format!(
            "bits: base64 text of {} characters is not a multiple of 4",
            b.len()
        ));
    }
    let mut out = Vec::with_capacity(b.len() / 4 * 3);
    for (q, chunk) in b.chunks(4).enumerate() {
        let pad = chunk.iter().rev().take_while(|&&c| c == b'=').count();
        if pad > 2 || (pad > 0 && q + 1 != b.len() / 4) {
            return Err("bits: misplaced base64 padding".to_string());
        }
        let mut n = 0u32;
        for (k, &c) in chunk[..4 - pad].iter().enumerate() {
            let v = BASE64.iter().position(|&x| x == c).ok_or_else(|| {
                format!(
                    "bits: {:?} is not a base64 character (at character {})",
                    c as char,
                    q * 4 + k
                )
            })?;
            n |= (v as u32) << (18 - 6 * k);
        }
        for k in 0..3 - pad {
            out.push((n >> (16 - 8 * k)) as u8);
        }
    }
    Ok(out)
}

impl Serialize for Bitmap {
    fn serialize<S: Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        let mut m = s.serialize_struct("Bitmap", 3)?;
        m.serialize_field("cols", &self.cols)?;
        m.serialize_field("rows", &self.rows)?;
        m.serialize_field("bits", &base64_encode(&self.to_packed()))?;
        m.end()
    }
}

impl<'de> Deserialize<'de> for Bitmap {
    fn deserialize<D: Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        #[derive(Deserialize)]
        #[serde(deny_unknown_fields)]
        struct Packed {
            cols: usize,
            rows: usize,
            bits: String,
        }
        let p = Packed::deserialize(d)?;
        check_size(p.cols, p.rows).map_err(de::Error::custom)?;
        let bytes = base64_decode(&p.bits).map_err(de::Error::custom)?;
        Bitmap::from_packed(p.cols, p.rows, &bytes).map_err(de::Error::custom)
    }
}

impl Scenario {
    /// The cells blocked by any loaded `[[obstacles]]` layer, or None without one.
    pub fn obstacle_bitmap(&self) -> Option<Bitmap> {
        let mut layers = self.obstacles.iter().filter_map(|o| o.cells.as_ref());
        let first = layers.next()?.clone();
        Some(layers.fold(first, |all, b| all.union(b)))
    }

    /// Attaches the blocked cells read from `obstacles[index].raster`; refused (and then
    /// unchanged) when there is no such layer or the cells do not fit the map or block the start
    /// or the target.
    pub fn set_obstacle_cells(&mut self, index: usize, cells: Bitmap) -> Result<()> {
        if index >= self.obstacles.len() {
            return Err(Error::scenario(
                &self.name,
                "obstacles",
                format!(
                    "there is no obstacles[{index}]: the scenario has {}",
                    self.obstacles.len()
                ),
            ));
        }
        let mut next = self.clone();
        next.obstacles[index].cells = Some(cells);
        next.validate(&next.name)?;
        *self = next;
        Ok(())
    }

    /// Refuses a layer whose raster has not been read (the core does not read raster files).
    pub fn check_obstacles_loaded(&self, source: &str) -> Result<()> {
        match self.obstacles.iter().position(|o| o.cells.is_none()) {
            Some(i) => Err(Error::scenario(
                source,
                format!("obstacles[{i}].raster"),
                format!(
                    "{:?} is read by the Python package (antroute.load_scenario), not by the core \
                     alone: load the scenario there, or attach its cells (set_obstacle_cells)",
                    self.obstacles[i].raster
                ),
            )),
            None => Ok(()),
        }
    }

    /// Checks every layer: at most [`MAX_OBSTACLE_LAYERS`], a raster named, the reading keys in
    /// range (one of threshold, color and blocked_values), the cells the map's size, and the
    /// start and the target on free cells.
    pub(super) fn validate_obstacles(&self, source: &str) -> Result<()> {
        let err = |field: String, msg: String| Err(Error::scenario(source, field, msg));
        if self.obstacles.len() > MAX_OBSTACLE_LAYERS {
            return Err(Error::limit(
                source,
                "obstacles",
                format!(
                    "at most {MAX_OBSTACLE_LAYERS} obstacle rasters are supported, got {}",
                    self.obstacles.len()
                ),
            ));
        }
        let m = &self.map;
        let max = super::MAX_COORDINATE as f64;
        for (k, o) in self.obstacles.iter().enumerate() {
            let at = |key: &str| format!("obstacles[{k}].{key}");
            if o.raster.trim().is_empty() {
                return err(at("raster"), "must name a raster file".to_string());
            }
            let given = [
                o.threshold.is_some(),
                o.color.is_some(),
                !o.blocked_values.is_empty(),
            ];
            if given.iter().filter(|&&g| g).count() > 1 {
                return err(
                    at("threshold"),
                    "give at most one of threshold, color and blocked_values".to_string(),
                );
            }
            if let Some(t) = o.threshold
                && !t.is_finite()
            {
                return err(at("threshold"), format!("must be finite, got {}", num(t)));
            }
            if o.blocked_values.len() > MAX_BLOCKED_VALUES {
                return err(
                    at("blocked_values"),
                    format!(
                        "at most {MAX_BLOCKED_VALUES} values, got {}",
                        o.blocked_values.len()
                    ),
                );
            }
            if let Some(v) = o.blocked_values.iter().find(|v| !v.is_finite()) {
                return err(
                    at("blocked_values"),
                    format!("must be finite, got {}", num(*v)),
                );
            }
            if let Some(p) = o.origin
                && !(p[0].abs() <= max && p[1].abs() <= max)
            {
                return err(
                    at("origin"),
                    format!(
                        "must be cell coordinates from -{max} to {max}, got {}",
                        pair(p)
                    ),
                );
            }
            if let Some(c) = o.cell_km {
                let (lo, hi) = super::CELL_KM_RANGE;
                if !(c.is_finite() && (lo..=hi).contains(&c)) {
                    return err(
                        at("cell_km"),
                        format!("must be from {} to {} km, got {}", num(lo), num(hi), num(c)),
                    );
                }
            }
            let Some(cells) = &o.cells else { continue };
            let [cols, rows] = m.cells.map(|c| c as usize);
            if (cells.cols(), cells.rows()) != (cols, rows) {
                return err(
                    at("cells"),
                    format!(
                        "has {} x {} cells; the map has {cols} x {rows}",
                        cells.cols(),
                        cells.rows()
                    ),
                );
            }
            let origin = m.origin();
            for (what, cell) in [("start", self.start), ("target", self.target)] {
                if m.contains(cell) && cells.blocked(cell[0] - origin[0], cell[1] - origin[1]) {
                    return err(
                        what.to_string(),
                        format!(
                            "[{}, {}] is a blocked cell of obstacles[{k}] ({})",
                            cell[0], cell[1], o.raster
                        ),
                    );
                }
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn packed_bits_round_trip_through_base64() {
        let b = Bitmap::from_fn(70, 3, |i, j| (i * 7 + j) % 5 == 0).unwrap();
        let json = serde_json::to_string(&b).unwrap();
        let back: Bitmap = serde_json::from_str(&json).unwrap();
        assert_eq!(back, b);
        assert_eq!(
            back.count(),
            (0..70 * 3)
                .filter(|k| (k % 70 * 7 + k / 70) % 5 == 0)
                .count()
        );
        for n in 0..8 {
            let bytes: Vec<u8> = (0..n).map(|k| (k * 37 + 11) as u8).collect();
            assert_eq!(base64_decode(&base64_encode(&bytes)).unwrap(), bytes);
        }
        assert_eq!(base64_encode(b"Man"), "TWFu");
        assert_eq!(base64_encode(b"Ma"), "TWE=");
    }

    #[test]
    fn sizes_over_the_limit_are_refused_before_allocating() {
        let e = Bitmap::from_packed(5000, 10, &[]).unwrap_err();
        assert_eq!(
            e,
            "5000 x 10 cells; a raster has from 1 to 4096 columns and rows"
        );
        let json = r#"{"cols": 4097, "rows": 4097, "bits": ""}"#;
        assert!(serde_json::from_str::<Bitmap>(json).is_err());
    }

    #[test]
    fn a_segment_touches_exactly_the_squares_it_meets() {
        // one blocked cell at (2, 2): its square is [1.5, 2.5] x [1.5, 2.5]
        let b = Bitmap::from_fn(5, 5, |i, j| (i, j) == (2, 2)).unwrap();
        let p = Point::new;
        // the diagonal from (1, 2) to (2, 1) passes through its corner (1.5, 1.5)
        assert_eq!(b.touched_by(p(1.0, 2.0), p(2.0, 1.0)), Some((2, 2)));
        assert_eq!(b.touched_by(p(1.0, 1.0), p(2.0, 1.0)), None);
        assert_eq!(b.touched_by(p(0.0, 1.5), p(4.0, 1.5)), Some((2, 2)));
        assert_eq!(b.touched_by(p(0.0, 1.4999), p(4.0, 1.4999)), None);
        assert_eq!(b.touched_by(p(0.0, 0.0), p(4.0, 4.0)), Some((2, 2)));
        assert_eq!(b.touched_by(p(2.0, 0.0), p(2.0, 1.5)), Some((2, 2)));
        assert_eq!(b.touched_by(p(2.0, 0.0), p(2.0, 1.49)), None);
        assert_eq!(b.touched_by(p(-9.0, 2.0), p(-1.0, 2.0)), None);
    }
}
