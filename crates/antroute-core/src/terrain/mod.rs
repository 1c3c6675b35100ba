//! Terrain under the planning map and what radars see over it: ground heights (the paper's eq. 9
//! peaks and/or a grid of heights from a DEM), earth curvature with the 4/3 effective radius, the
//! exact line-of-sight test and each radar's masking-altitude surface.
//!
//! Coordinates are the planner's: a point is `(x, y)` in cell units, grid point (column `i`, row
//! `j`) lies at `(origin[0] + i, origin[1] + j)` as [`crate::motion`]'s `point` puts a cell
//! centre, row 0 is the south edge, and altitudes are metres above sea level (AMSL).
//!
//! - [`Terrain`] holds the heights; [`Terrain::height_at`] is bilinear between grid points and
//!   [`Terrain::max_on_segment`] / [`Terrain::lowest_clearance`] are exact over a segment.
//! - [`line_of_sight`] is the exact, independent ray test (for the route checker).
//! - [`MaskSurface`] is the per-radar surface of the lowest altitude the radar sees above each
//!   grid point (GDAL's viewshed `-om DEM`), so that visibility of a state is one comparison.

mod mask;
mod segment;
mod surface;
#[cfg(test)]
mod tests;

pub use mask::{MAX_MASK_CELLS, MaskSurface};
pub use segment::line_of_sight;
pub use surface::{GridFrame, MAX_HEIGHT_M, MAX_TERRAIN_CELLS, MIN_HEIGHT_M, Peak, Terrain};

/// Mean earth radius in km.
pub const EARTH_RADIUS_KM: f64 = 6371.0;

/// The effective earth radius factor k for radio propagation in the standard atmosphere: refraction
/// bends radar rays so that they travel straight over an earth of radius k R.
pub const EFFECTIVE_EARTH_FACTOR: f64 = 4.0 / 3.0;

/// How far the earth's surface falls below the tangent plane at horizontal distance `d_km`, in
/// metres, over the 4/3 effective earth: d^2 / (2 k R). About 147 m at 50 km.
///
/// ```
/// let drop = antroute_core::terrain::curvature_drop(50.0);
/// assert!((drop - 147.15).abs() < 0.01);
/// ```
pub fn curvature_drop(d_km: f64) -> f64 {
    d_km * d_km * DROP_PER_KM2
}

/// [`curvature_drop`] per km^2 of squared distance, in metres.
pub(crate) const DROP_PER_KM2: f64 = 1000.0 / (2.0 * EFFECTIVE_EARTH_FACTOR * EARTH_RADIUS_KM);
