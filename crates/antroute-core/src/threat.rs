//! The radar threat field: detection probability P = C / d^4 (eq. 1) with C fixed so that P equals
//! `detection_at_radius` (the paper: 10 %) on each radar's radius, accumulated over all radars.

use crate::geom::{self, Point};
use crate::scenario::{Combine, RadarSpec, Scenario};

pub mod near;
pub mod risk;
pub use near::Cells;

/// One radar with its eq. (1) constant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Radar {
    pub center: Point,
    /// The radius no route may enter, cells: the radar area's plus its safety margin
    /// (`Scenario::radar_area_radius`); the threat itself is `c`'s.
    pub radius: f64,
    /// The safety margin included in `radius`, cells.
    pub margin: f64,
    /// C in P = C / d^4, in cells^4.
    pub c: f64,
}

impl Radar {
    /// The radar of `scenario`'s `spec`, with C set so that P is `detection_at_radius` on its
    /// radius, kept out of by its radius and margin.
    pub fn of(scenario: &Scenario, spec: &RadarSpec) -> Radar {
        let detection_at_radius = scenario.threat.detection_at_radius;
        Radar {
            center: Point::new(spec.center[0], spec.center[1]),
            radius: scenario.radar_area_radius(spec),
            margin: scenario.radar_area_radius(spec) - spec.radius,
            c: detection_at_radius * spec.radius.powi(4),
        }
    }

    /// Detection probability at `p`, eq. (1), capped at 1 (it grows without bound at the centre).
    pub fn detection_at(&self, p: Point) -> f64 {
        let d2 = p.dist2(self.center);
        if d2 * d2 <= self.c {
            1.0
        } else {
            self.c / (d2 * d2)
        }
    }
}

/// Points a batch of `fold_lanes` takes.
pub const LANES: usize = 16;

/// At each point (xs[i], ys[i]), the fold `threat_at` makes over `radars` before its last step:
/// the sum of their detection probabilities (`sum`) or the product of 1 - P (`union`), radar by
/// radar in their order from `Iterator::sum`'s (or `product`'s) first value with the same
/// arithmetic, so each point's value is the one `threat_at` folds, bit for bit; the points are
/// the inner loop, so that their additions do not wait on each other.
#[inline]
pub(crate) fn fold_lanes(
    combine: Combine,
    radars: &[Radar],
    xs: &[f64; LANES],
    ys: &[f64; LANES],
) -> [f64; LANES] {
    match combine {
        Combine::Sum => {
            let mut acc = [std::iter::empty::<f64>().sum::<f64>(); LANES];
            for r in radars {
                for i in 0..LANES {
                    acc[i] += r.detection_at(Point::new(xs[i], ys[i]));
                }
            }
            acc
        }
        Combine::Union => {
            let mut acc = [std::iter::empty::<f64>().product::<f64>(); LANES];
            for r in radars {
                for i in 0..LANES {
                    acc[i] *= 1.0 - r.detection_at(Point::new(xs[i], ys[i]));
                }
            }
            acc
        }
    }
}

/// All radars of a scenario and how their probabilities combine.
#[derive(Debug, Clone)]
pub struct ThreatField {
    pub radars: Vec<Radar>,
    pub combine: Combine,
}

impl ThreatField {
    pub fn new(scenario: &Scenario) -> Self {
        let radars = scenario
            .radars
            .iter()
            .map(|r| Radar::of(scenario, r))
            .collect();
        ThreatField {
            radars,
            combine: scenario.threat.combine,
        }
    }

    /// Threat degree at `p` in [0, 1]: the sum of the radars' detection probabilities capped at 1
    /// (`sum`, the paper's accumulation) or their probabilistic union (`union`).
    pub fn threat_at(&self, p: Point) -> f64 {
        match self.combine {
            Combine::Sum => self
                .radars
                .iter()
                .map(|r| r.detection_at(p))
                .sum::<f64>()
                .min(1.0),
            Combine::Union => {
                1.0 - self
                    .radars
                    .iter()
                    .map(|r| 1.0 - r.detection_at(p))
                    .product::<f64>()
            }
        }
    }

    /// `threat_at` at each of `points` into `out` (as many), the same values bit for bit, the
    /// radars summed at `LANES` points at a time (`fold_lanes`): the exact field at many points
    /// (a route's exposure samples) without a dependent chain of additions per point.
    pub fn threats_at(&self, points: &[Point], out: &mut [f64]) {
        assert_eq!(points.len(), out.len(), "a value per point");
        for (chunk, out) in points.chunks(LANES).zip(out.chunks_mut(LANES)) {
            let (mut xs, mut ys) = ([0.0; LANES], [0.0; LANES]);
            for (i, p) in chunk.iter().enumerate() {
                (xs[i], ys[i]) = (p.x, p.y);
            }
            let folded = fold_lanes(self.combine, &self.radars, &xs, &ys);
            for (t, s) in out.iter_mut().zip(folded) {
                *t = match self.combine {
                    Combine::Sum => s.min(1.0),
                    Combine::Union => 1.0 - s,
                };
            }
        }
    }

    /// Index of the first radar whose area the segment `a`-`b` enters (touching the edge is allowed).
    pub fn segment_enters(&self, a: Point, b: Point) -> Option<usize> {
        self.radars
            .iter()
            .position(|r| geom::segment_enters_circle(a, b, r.center, r.radius))
    }

    /// Smallest distance from the segment to any radar area's edge (the area itself, without
    /// its margin), in cells (negative inside); `None` without radars.
    pub fn clearance(&self, a: Point, b: Point) -> Option<f64> {
        self.radars
            .iter()
            .map(|r| geom::segment_point_dist2(a, b, r.center).sqrt() - (r.radius - r.margin))
            .reduce(f64::min)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn field(combine: Combine) -> ThreatField {
        let r = |x, y| Radar {
            center: Point::new(x, y),
            radius: 3.0,
            margin: 0.0,
            c: 0.1 * 81.0,
        };
        ThreatField {
            radars: vec![r(0.0, 0.0), r(6.0, 0.0)],
            combine,
        }
    }

    #[test]
    fn ten_percent_on_the_radius_and_fourth_power_decay() {
        let f = field(Combine::Sum);
        let r = f.radars[0];
        assert!((r.detection_at(Point::new(0.0, 3.0)) - 0.1).abs() < 1e-15);
        assert!((r.detection_at(Point::new(0.0, 6.0)) - 0.1 / 16.0).abs() < 1e-15);
        assert_eq!(r.detection_at(Point::new(0.0, 0.0)), 1.0);
    }

    #[test]
    fn accumulation_is_capped_and_union_is_smaller() {
        let sum = field(Combine::Sum);
        let union = field(Combine::Union);
        let mid = Point::new(3.0, 0.0);
        assert!((sum.threat_at(mid) - 0.2).abs() < 1e-12);
        assert!((union.threat_at(mid) - 0.19).abs() < 1e-12);
        assert_eq!(sum.threat_at(Point::new(0.0, 0.5)), 1.0);
    }

    #[test]
    fn clearance_and_entry() {
        let f = field(Combine::Sum);
        let (a, b) = (Point::new(-5.0, 4.0), Point::new(10.0, 4.0));
        assert!((f.clearance(a, b).unwrap() - 1.0).abs() < 1e-12);
        assert_eq!(f.segment_enters(a, b), None);
        assert_eq!(
            f.segment_enters(Point::new(3.0, 5.0), Point::new(5.0, 1.0)),
            Some(1)
        );
    }
}
