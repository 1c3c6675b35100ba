//! The objective of a 3D route, one definition that the planner and the checker both call: each
//! move costs its 3D length in km, plus `altitude_weight` x its mean height above ground (m) x
//! km, plus `exposure_weight` x its mean masked detection probability x km. The means are over
//! the move's sample points, whose rule (at most 0.1 cell apart, both ends included) lives here
//! too, so that both sides measure the same points.

/// Largest spacing of the sample points along a move, in cells (docs/guide/terrain.md).
pub const SAMPLE_SPACING_CELLS: f64 = 0.1;

/// How many intervals a segment `length_cells` long is sampled in: its sample points are the
/// fractions `i / n`, i = 0..=n, at most `SAMPLE_SPACING_CELLS` apart (1 for a point).
#[inline]
pub fn sample_intervals(length_cells: f64) -> usize {
    // the small slack keeps a move of exactly 1 cell at 10 intervals despite rounding
    ((length_cells / SAMPLE_SPACING_CELLS) - 1e-9)
        .ceil()
        .max(1.0) as usize
}

/// What the objective needs of one move.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MoveProfile {
    /// 3D length, km.
    pub length_km: f64,
    /// Mean height above ground over its sample points, m.
    pub mean_agl_m: f64,
    /// Mean masked detection probability over its sample points, in [0, 1].
    pub mean_exposure: f64,
}

/// The objective's two weights.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Weights {
    pub altitude: f64,
    pub exposure: f64,
}

/// The cost of one move.
///
/// ```
/// use antroute_core::space3d::cost::{MoveProfile, Weights, move_cost};
/// let m = MoveProfile { length_km: 2.0, mean_agl_m: 150.0, mean_exposure: 0.05 };
/// assert_eq!(move_cost(&m, &Weights { altitude: 0.0, exposure: 0.0 }), 2.0);
/// assert!((move_cost(&m, &Weights { altitude: 0.001, exposure: 2.0 }) - 2.5).abs() < 1e-12);
/// ```
#[inline]
pub fn move_cost(m: &MoveProfile, w: &Weights) -> f64 {
    m.length_km * (1.0 + w.altitude * m.mean_agl_m + w.exposure * m.mean_exposure)
}

/// The 3D length in km of a move `horizontal_cells` long that climbs `dz_m`.
#[inline]
pub fn length_km(horizontal_cells: f64, cell_km: f64, dz_m: f64) -> f64 {
    (horizontal_cells * cell_km).hypot(dz_m / 1000.0)
}

/// How far from a radar, in radii, its detection counts towards the exposure (the objective's
/// term and the result's `exposure`): at twice the radius eq. 1 gives a sixteenth of the
/// detection on the radius (0.6 % for the paper's 10 %), and beyond it nothing is counted.
pub const EXPOSURE_REACH_RADII: f64 = 2.0;
