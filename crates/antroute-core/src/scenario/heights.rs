//! The DEM's heights at the map's grid points, as the Python package reads them from
//! `terrain.dem`: carried in a scenario's JSON definition (rows of heights, row 0 at the south
//! edge) so that a result file can be checked on its own, and never written to TOML.

use serde::de::{self, Deserialize, Deserializer, SeqAccess, Visitor};
use serde::ser::{Serialize, SerializeSeq, Serializer};
use std::fmt;
use std::sync::Arc;

/// Heights a DEM may hold, m above mean sea level (the Dead Sea shore to above Everest); also
/// the range of `terrain.base_m`.
pub const HEIGHT_RANGE_M: (f64, f64) = (-500.0, 9000.0);
/// Most grid points of a map with a DEM (2048 x 2048): its heights then stay within what a JSON
/// definition may carry (`MAX_SCENARIO_BYTES`).
pub const MAX_DEM_POINTS: usize = 1 << 22;

/// Heights in metres at the map's grid points, row-major with row 0 at the south edge (as
/// `result.pheromone`): the value of column `i`, row `j` is the height at cell coordinate
/// `(origin_x + i, origin_y + j)`. Shared, not copied, when the scenario is cloned.
#[derive(Clone, PartialEq)]
pub struct Heights {
    cols: usize,
    rows: usize,
    values: Arc<[f32]>,
}

impl fmt::Debug for Heights {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "Heights({} x {})", self.cols, self.rows)
    }
}

impl Heights {
    /// `cols` x `rows` heights, row-major with row 0 south; refused (with what was wrong) when
    /// `values` does not hold exactly that many. Their range and their fit to the map are checked
    /// by `Scenario::validate`.
    pub fn new(cols: usize, rows: usize, values: Vec<f32>) -> Result<Heights, String> {
        if cols == 0 || rows == 0 || cols.checked_mul(rows) != Some(values.len()) {
            return Err(format!(
                "{} heights do not make {cols} columns x {rows} rows",
                values.len()
            ));
        }
        Ok(Heights {
            cols,
            rows,
            values: values.into(),
        })
    }

    /// Columns (west to east).
    pub fn cols(&self) -> usize {
        self.cols
    }

    /// Rows (south to north).
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// All heights, row-major with row 0 south.
    pub fn values(&self) -> &[f32] {
        &self.values
    }

    /// The height at column `i`, row `j` (from the map's origin), m.
    pub fn at(&self, i: usize, j: usize) -> f32 {
        self.values[j * self.cols + i]
    }

    /// The lowest and the highest height, m.
    pub fn min_max(&self) -> (f32, f32) {
        self.values
            .iter()
            .fold((f32::INFINITY, f32::NEG_INFINITY), |(lo, hi), &v| {
                (lo.min(v), hi.max(v))
            })
    }
}

impl Serialize for Heights {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut rows = s.serialize_seq(Some(self.rows))?;
        for row in self.values.chunks(self.cols) {
            rows.serialize_element(row)?;
        }
        rows.end()
    }
}

impl<'de> Deserialize<'de> for Heights {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct Rows;
        impl<'de> Visitor<'de> for Rows {
            type Value = Heights;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("rows of heights in metres, row 0 at the south edge")
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Heights, A::Error> {
                let mut values = Vec::new();
                let mut cols = None;
                let mut rows = 0usize;
                while let Some(row) = seq.next_element::<Vec<f32>>()? {
                    match cols {
                        None => cols = Some(row.len()),
                        Some(c) if c != row.len() => {
                            return Err(de::Error::custom(format!(
                                "every row must have the same number of heights: row {rows} has \
                                 {}, row 0 has {c}",
                                row.len()
                            )));
                        }
                        Some(_) => {}
                    }
                    values.extend_from_slice(&row);
                    rows += 1;
                }
                Heights::new(cols.unwrap_or(0), rows, values).map_err(de::Error::custom)
            }
        }
        d.deserialize_seq(Rows)
    }
}
