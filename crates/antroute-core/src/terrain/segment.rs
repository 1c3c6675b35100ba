//! Exact extremes of the bilinear terrain along a straight segment: its highest ground, the lowest
//! clearance of a straight 3D segment, and the line-of-sight test of a curved radar ray.
//!
//! Why exact, not sampled: between two consecutive crossings of grid lines a segment stays in one
//! grid cell, where the bilinear surface is a + b x + c y + d x y; along the segment x and y are
//! linear in the parameter t, so the ground is a quadratic in t there. A straight 3D segment is
//! linear in t and a ray over the 4/3 earth adds -t (1 - t) D^2 / (2 k R), also quadratic. The
//! extreme of a quadratic on an interval lies at an end or at its vertex, so evaluating each piece
//! at its ends and middle (which fixes the quadratic) gives the extreme exactly, with no sample
//! spacing to choose: strictly stronger than sampling every 0.1 cell. The work is one piece per
//! grid line crossed (at most columns + rows).

use super::{DROP_PER_KM2, Terrain};
use crate::geom::Point;

/// A ray that grazes the ground within this many metres still counts as clear: the rounding of the
/// f64 arithmetic, a micrometre, must not turn a ray that touches a summit into a blocked one.
const GRAZING_SLACK_M: f64 = 1e-6;

/// The parameters t in (0, 1), ascending, where a -> b crosses the grid lines of one axis: `from`
/// and `to` are the segment's ends on that axis relative to the grid's first line, `n` lines.
struct Crossings {
    next: i64,
    end: i64,
    step: i64,
    from: f64,
    inv_span: f64,
}

impl Crossings {
    fn new(from: f64, to: f64, n: usize) -> Crossings {
        let last = n as i64 - 1;
        let none = Crossings {
            next: 0,
            end: 0,
            step: 1,
            from,
            inv_span: 0.0,
        };
        if from == to || !(from.is_finite() && to.is_finite()) {
            return none;
        }
        // Lines strictly between the ends, restricted to the grid: beyond its edge the ground
        // continues flat and has no kinks.
        let (lo, hi) = (from.min(to), from.max(to));
        let first = ((lo.floor() as i64) + 1).max(0);
        let past = (hi.ceil() as i64 - 1).min(last);
        if first > past {
            return none;
        }
        let inv_span = 1.0 / (to - from);
        if to > from {
            Crossings {
                next: first,
                end: past + 1,
                step: 1,
                from,
                inv_span,
            }
        } else {
            Crossings {
                next: past,
                end: first - 1,
                step: -1,
                from,
                inv_span,
            }
        }
    }

    fn peek(&self) -> Option<f64> {
        (self.next != self.end).then_some((self.next as f64 - self.from) * self.inv_span)
    }

    fn advance(&mut self) {
        self.next += self.step;
    }
}

/// The minimum over t in [0, 1] of `line(t) - ground(a + t (b - a))`, where `line` is a quadratic
/// in t (a straight or curved altitude profile): exact, piece by piece (see the module comment).
fn lowest_gap(terrain: &Terrain, a: Point, b: Point, line: impl Fn(f64) -> f64) -> f64 {
    lowest_of(terrain, a, b, -1.0, line)
}

/// The minimum over t in [0, 1] of `line(t) + sign x ground(a + t (b - a))`, `line` a quadratic
/// in t and `sign` 1 or -1: exact, piece by piece (see the module comment).
fn lowest_of(terrain: &Terrain, a: Point, b: Point, sign: f64, line: impl Fn(f64) -> f64) -> f64 {
    let f = terrain.frame();
    let (ox, oy) = (f.origin[0] as f64, f.origin[1] as f64);
    let gap = |t: f64| {
        let (x, y) = (a.x + t * (b.x - a.x), a.y + t * (b.y - a.y));
        line(t) + sign * terrain.height_at(x, y)
    };
    let mut xs = Crossings::new(a.x - ox, b.x - ox, f.cols);
    let mut ys = Crossings::new(a.y - oy, b.y - oy, f.rows);
    let (mut t0, mut g0) = (0.0, gap(0.0));
    let mut lowest = g0;
    loop {
        let t1 = match (xs.peek(), ys.peek()) {
            (Some(tx), Some(ty)) if tx <= ty => {
                xs.advance();
                tx
            }
            (_, Some(ty)) => {
                ys.advance();
                ty
            }
            (Some(tx), None) => {
                xs.advance();
                tx
            }
            (None, None) => 1.0,
        };
        let t1 = t1.clamp(t0, 1.0);
        if t1 > t0 {
            let g1 = gap(t1);
            lowest = lowest.min(quadratic_min(g0, gap(0.5 * (t0 + t1)), g1));
            (t0, g0) = (t1, g1);
        }
        if t1 >= 1.0 && xs.peek().is_none() && ys.peek().is_none() {
            return lowest;
        }
    }
}

/// The minimum on [0, 1] of the quadratic through (0, `g0`), (1/2, `gm`), (1, `g1`).
fn quadratic_min(g0: f64, gm: f64, g1: f64) -> f64 {
    // g(s) = g0 + b s + c s^2 with g(1/2) = gm and g(1) = g1.
    let c = 2.0 * (g0 + g1 - 2.0 * gm);
    let b = g1 - g0 - c;
    let ends = g0.min(g1);
    if c > 0.0 {
        let s = -b / (2.0 * c);
        if s > 0.0 && s < 1.0 {
            return ends.min(g0 + s * (b + c * s));
        }
    }
    ends
}

impl Terrain {
    /// The highest ground on the segment from `a` to `b` (cell units), in metres: exact over the
    /// bilinear surface (see the module comment), so at least as high as any sampling finds.
    ///
    /// ```
    /// use antroute_core::{geom::Point, terrain::{GridFrame, Terrain}};
    /// let frame = GridFrame { cols: 3, rows: 1, origin: [0, 0], cell_km: 1.0 };
    /// let ridge = Terrain::from_grid("dem", "terrain.dem", frame, [3, 1], &[0.0, 500.0, 0.0]).unwrap();
    /// assert_eq!(ridge.max_on_segment(Point::new(0.0, 0.0), Point::new(2.0, 0.0)), 500.0);
    /// ```
    pub fn max_on_segment(&self, a: Point, b: Point) -> f64 {
        -lowest_gap(self, a, b, |_| 0.0)
    }

    /// The minimum over t in [0, 1] of the ground at `a + t (b - a)` plus `line(t)`, a quadratic
    /// in t (metres): exact over the bilinear surface, as `max_on_segment` is.
    pub fn lowest_ground_plus(&self, a: Point, b: Point, line: impl Fn(f64) -> f64) -> f64 {
        lowest_of(self, a, b, 1.0, line)
    }

    /// The lowest height above ground, in metres, of the straight 3D segment from `a` at altitude
    /// `za` to `b` at `zb` (metres AMSL): exact over the bilinear surface. A move keeps a clearance
    /// c when this is at least c.
    pub fn lowest_clearance(&self, a: Point, za: f64, b: Point, zb: f64) -> f64 {
        lowest_gap(self, a, b, |t| za + t * (zb - za))
    }
}

/// Whether an antenna at `a` (cell units), altitude `za` (metres AMSL), sees the point `b` at
/// altitude `zb`: the ray between them, over the 4/3 effective earth, stays on or above the
/// bilinear terrain everywhere from end to end (a point below the ground is not seen). Exact:
/// each piece between grid lines is checked at its lowest point, not sampled (module comment).
/// Independent of the masking surfaces; symmetric in its two ends.
///
/// Over the curved earth the ray's height above the local ground level at fraction t is
/// (1 - t) za + t zb - t (1 - t) D^2 / (2 k R), D the horizontal distance: the straight chord
/// between two points above a sphere of radius k R, to second order in D / (k R).
///
/// ```
/// use antroute_core::{geom::Point, terrain::{GridFrame, Terrain, line_of_sight}};
/// let frame = GridFrame { cols: 3, rows: 1, origin: [0, 0], cell_km: 1.0 };
/// let ridge = Terrain::from_grid("dem", "terrain.dem", frame, [3, 1], &[0.0, 500.0, 0.0]).unwrap();
/// let (radar, far) = (Point::new(0.0, 0.0), Point::new(2.0, 0.0));
/// assert!(!line_of_sight(&ridge, radar, 10.0, far, 900.0));
/// assert!(line_of_sight(&ridge, radar, 10.0, far, 1000.0));
/// ```
pub fn line_of_sight(terrain: &Terrain, a: Point, za: f64, b: Point, zb: f64) -> bool {
    let d_km = a.dist(b) * terrain.frame().cell_km;
    let bulge = d_km * d_km * DROP_PER_KM2;
    lowest_gap(terrain, a, b, |t| {
        za + t * (zb - za) - t * (1.0 - t) * bulge
    }) >= -GRAZING_SLACK_M
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::terrain::{GridFrame, Peak};
    use proptest::prelude::*;

    fn peaks(frame: GridFrame, list: &[(f64, f64, f64, f64)]) -> Terrain {
        let peaks: Vec<Peak> = list
            .iter()
            .map(|&(x, y, h, s)| Peak {
                center: [x, y],
                height_m: h,
                spread: [s, s * 0.7],
            })
            .collect();
        Terrain::from_peaks("t", frame, 0.0, &peaks).unwrap()
    }

    /// The highest of samples `step` cells apart, and the steepest rise between two of them (m
    /// per cell): the maximum between samples exceeds theirs by at most rise x step / 2.
    fn sampled_max(t: &Terrain, a: Point, b: Point, step: f64) -> (f64, f64) {
        let n = (a.dist(b) / step).ceil().max(1.0) as usize;
        let h: Vec<f64> = (0..=n)
            .map(|k| {
                let s = k as f64 / n as f64;
                t.height_at(a.x + s * (b.x - a.x), a.y + s * (b.y - a.y))
            })
            .collect();
        let dx = a.dist(b) / n as f64;
        let rise = h
            .windows(2)
            .map(|w| (w[1] - w[0]).abs() / dx.max(1e-12))
            .fold(0.0, f64::max);
        (h.iter().copied().fold(f64::NEG_INFINITY, f64::max), rise)
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]

        /// The exact maximum is never below a dense sampling and exceeds it by no more than the
        /// sampling can miss between samples 0.001 cell apart (its steepest rise x half a step).
        #[test]
        fn max_on_segment_bounds_dense_sampling(
            ax in -12.0f64..12.0, ay in -12.0f64..12.0, bx in -14.0f64..14.0, by in -14.0f64..14.0,
            px in -8.0f64..8.0, py in -8.0f64..8.0, h in 100.0f64..3000.0, s in 0.5f64..4.0,
        ) {
            let frame = GridFrame { cols: 25, rows: 25, origin: [-12, -12], cell_km: 1.0 };
            let t = peaks(frame, &[(px, py, h, s), (-px, py * 0.5, h * 0.6, s * 1.5)]);
            let (a, b) = (Point::new(ax, ay), Point::new(bx, by));
            let exact = t.max_on_segment(a, b);
            let (dense, rise) = sampled_max(&t, a, b, 1e-3);
            prop_assert!(exact >= dense - 1e-9, "exact {exact} below sampled {dense}");
            prop_assert!(exact - dense <= 1.01 * rise * 1e-3 / 2.0 + 1e-9, "exact {exact} vs sampled {dense}");
        }
    }

    #[test]
    fn the_peak_inside_a_cell_is_found_between_grid_points() {
        // Corners 0 (south-west), 100 (south-east), 100 (north-west), 0 (north-east): along the
        // diagonal the ground is 200 s (1 - s), 0 at both grid points and 50 m in the middle,
        // which only an evaluation between grid points finds.
        let frame = GridFrame {
            cols: 2,
            rows: 2,
            origin: [0, 0],
            cell_km: 1.0,
        };
        let t = Terrain::from_grid("d", "terrain.dem", frame, [2, 2], &[0.0, 100.0, 100.0, 0.0])
            .unwrap();
        let (a, b) = (Point::new(0.0, 0.0), Point::new(1.0, 1.0));
        assert!((t.max_on_segment(a, b) - 50.0).abs() < 1e-9);
        assert!((t.lowest_clearance(a, 60.0, b, 60.0) - 10.0).abs() < 1e-9);
        // A ray from 0 m to 0 m along it is blocked, one from 51 m to 51 m clears it; over 1.4 km
        // the earth's bulge (3 cm) does not matter here.
        assert!(!line_of_sight(&t, a, 0.0, b, 0.0));
        assert!(line_of_sight(&t, a, 50.1, b, 50.1));
    }

    #[test]
    fn curvature_hides_a_low_target_over_flat_ground_beyond_the_radio_horizon() {
        // Flat sea-level ground 200 km long (1 km cells). An antenna at 10 m sees a target at
        // 100 m as far as its radio horizon, sqrt(2 k R 10 m) + sqrt(2 k R 100 m) = 54.3 km.
        let frame = GridFrame {
            cols: 201,
            rows: 1,
            origin: [0, 0],
            cell_km: 1.0,
        };
        let t = Terrain::from_peaks("t", frame, 0.0, &[]).unwrap();
        let horizon = |z: f64| (2.0 * 4.0 / 3.0 * 6371.0 * z / 1000.0).sqrt();
        let reach = horizon(10.0) + horizon(100.0);
        let radar = Point::new(0.0, 0.0);
        assert!(line_of_sight(
            &t,
            radar,
            10.0,
            Point::new(reach - 0.2, 0.0),
            100.0
        ));
        assert!(!line_of_sight(
            &t,
            radar,
            10.0,
            Point::new(reach + 0.2, 0.0),
            100.0
        ));
        // Symmetric, and a point under the ground is never seen.
        assert!(line_of_sight(&t, Point::new(50.0, 0.0), 100.0, radar, 10.0));
        assert!(!line_of_sight(&t, radar, 10.0, Point::new(1.0, 0.0), -1.0));
    }
}
