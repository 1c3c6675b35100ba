//! The checker's own measure of a route's detection probability (`threat::risk` for the
//! model): each radar's hazard integrated along each leg by adaptive Simpson quadrature, on
//! the two sides of the leg's nearest point to the radar, with the P = 1 disk decided exactly.
//! It shares no code with the search's Gauss-Kronrod integration, so that a planner's figure
//! is checked by a second computation. Also the discrete form: the scans at 0, scan_s, 2
//! scan_s, ... seconds after the start, 1 - prod(1 - P) over them.

use crate::geom::{self, Point};
use crate::threat::risk::{Risk, RiskRadar, detection};

/// The relative error each leg's hazard is integrated to.
const REL_TOL: f64 = 1e-10;
/// The deepest bisection of adaptive Simpson (each level halves an interval).
const MAX_LEVEL: u32 = 40;
/// The most scans the discrete form counts (a route of the largest map at the slowest speed
/// and shortest scan period takes far more; it is then not given).
pub(crate) const MAX_SCANS: f64 = 1e6;

/// The detection probability of a route, as the checker measures it.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Detection {
    /// The route's hazard, every radar's summed (infinite where a leg enters a P = 1 disk).
    pub hazard: f64,
    /// 1 - exp(-hazard): the probability of at least one detection, continuous form.
    pub detection: f64,
    /// Each radar's own detection probability along the route.
    pub by_radar: Vec<f64>,
    /// The discrete form over the scans at 0, scan_s, 2 scan_s, ... s; None beyond `MAX_SCANS`.
    pub scans: Option<f64>,
}

/// The detection probability along the legs `segments` (cell units).
pub(super) fn measure(risk: &Risk, segments: &[(Point, Point)]) -> Detection {
    let by_hazard: Vec<f64> = (0..risk.radars.len())
        .map(|r| segments.iter().map(|&(a, b)| leg(risk, r, a, b)).sum())
        .collect();
    let hazard: f64 = by_hazard.iter().sum();
    Detection {
        hazard,
        detection: detection(hazard),
        by_radar: by_hazard.iter().map(|&h| detection(h)).collect(),
        scans: scans(risk, segments),
    }
}

/// Radar `r`'s hazard along one leg.
fn leg(risk: &Risk, r: usize, a: Point, b: Point) -> f64 {
    let radar = &risk.radars[r];
    if geom::segment_enters_circle(a, b, radar.center, radar.certain) {
        return f64::INFINITY;
    }
    let len = a.dist(b);
    if len == 0.0 {
        return 0.0;
    }
    // the point at distance s along the leg, and the radar's foot on the leg's line
    let at = |s: f64| Point::new(a.x + (b.x - a.x) * s / len, a.y + (b.y - a.y) * s / len);
    let foot = ((radar.center.x - a.x) * (b.x - a.x) + (radar.center.y - a.y) * (b.y - a.y)) / len;
    let rate = |s: f64| radar.rate_at_d2(at(s).dist2(radar.center));
    radar.scans_per_cell * split_at(&rate, 0.0, len, foot)
}

/// The integral of -ln(1 - P) over the fraction f from `lo` to `hi` of a leg whose squared
/// distance to the radar is q0 + q1 f + q2 f^2 (cells^2, q2 > 0: a 3D leg's slant distance),
/// per unit of f, by the same adaptive Simpson on the two sides of its nearest point. The caller
/// decides the P = 1 sphere and multiplies by the leg's length.
pub(crate) fn rate_integral(radar: &RiskRadar, [q0, q1, q2]: [f64; 3], lo: f64, hi: f64) -> f64 {
    if hi <= lo {
        return 0.0;
    }
    let rate = |f: f64| radar.rate_at_d2((q0 + f * (q1 + f * q2)).max(0.0));
    split_at(&rate, lo, hi, -q1 / (2.0 * q2))
}

/// The integral of `rate` over [lo, hi], split at `nearest` (where the rate peaks) when it lies
/// inside, each side by adaptive Simpson.
fn split_at(rate: &impl Fn(f64) -> f64, lo: f64, hi: f64, nearest: f64) -> f64 {
    let cuts: &[f64] = if nearest > lo && nearest < hi {
        &[lo, nearest, hi]
    } else {
        &[lo, hi]
    };
    cuts.windows(2)
        .map(|w| {
            let (lo, hi) = (w[0], w[1]);
            let mid = 0.5 * (lo + hi);
            let (flo, fmid, fhi) = (rate(lo), rate(mid), rate(hi));
            let whole = (hi - lo) / 6.0 * (flo + 4.0 * fmid + fhi);
            simpson(
                rate,
                (lo, flo),
                (mid, fmid),
                (hi, fhi),
                whole,
                REL_TOL * whole.abs(),
                MAX_LEVEL,
            )
        })
        .sum()
}

/// Adaptive Simpson on [a, b] (its ends and middle given with their values), to `tol`.
fn simpson(
    f: &impl Fn(f64) -> f64,
    (a, fa): (f64, f64),
    (m, fm): (f64, f64),
    (b, fb): (f64, f64),
    whole: f64,
    tol: f64,
    level: u32,
) -> f64 {
    let (lm, rm) = (0.5 * (a + m), 0.5 * (m + b));
    let (flm, frm) = (f(lm), f(rm));
    let left = (m - a) / 6.0 * (fa + 4.0 * flm + fm);
    let right = (b - m) / 6.0 * (fm + 4.0 * frm + fb);
    let delta = left + right - whole;
    // the error of the halves' sum is about delta / 15; below rounding it cannot shrink
    if level == 0 || delta.abs() <= (15.0 * tol).max(64.0 * f64::EPSILON * whole.abs()) {
        return left + right + delta / 15.0;
    }
    simpson(f, (a, fa), (lm, flm), (m, fm), left, 0.5 * tol, level - 1)
        + simpson(f, (m, fm), (rm, frm), (b, fb), right, 0.5 * tol, level - 1)
}

/// The discrete form: every radar scans at 0, scan_s, 2 scan_s, ... s after the start, the
/// UAV where it is then along the route at its speed.
fn scans(risk: &Risk, segments: &[(Point, Point)]) -> Option<f64> {
    let length: f64 = segments.iter().map(|(a, b)| a.dist(*b)).sum();
    let count: f64 = risk
        .radars
        .iter()
        .map(|r| (length * r.scans_per_cell).floor() + 1.0)
        .sum();
    if count.is_nan() || count > MAX_SCANS {
        return None;
    }
    let mut missed = 1.0f64;
    for r in &risk.radars {
        // cells flown between two scans
        let spacing = 1.0 / r.scans_per_cell;
        let n = (length * r.scans_per_cell).floor() as usize;
        let (mut leg, mut leg_start) = (0, 0.0);
        for k in 0..=n {
            let s = k as f64 * spacing;
            while leg + 1 < segments.len() && s > leg_start + segments[leg].0.dist(segments[leg].1)
            {
                leg_start += segments[leg].0.dist(segments[leg].1);
                leg += 1;
            }
            let Some(&(a, b)) = segments.get(leg) else {
                break;
            };
            let len = a.dist(b);
            let t = if len > 0.0 {
                ((s - leg_start) / len).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let p = Point::new(a.x + t * (b.x - a.x), a.y + t * (b.y - a.y));
            missed *= 1.0 - r.detection_at(p);
        }
    }
    Some(1.0 - missed)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_checkers_simpson_agrees_with_the_searchs_kronrod_on_near_and_grazing_legs() {
        let radar = RiskRadar {
            center: Point::new(0.3, -0.2),
            c: 8.1,
            certain: 8.1f64.sqrt().sqrt(),
            scans_per_cell: 0.7,
        };
        let risk = Risk {
            radars: vec![radar],
        };
        let legs = [
            (Point::new(-6.0, 2.5), Point::new(6.0, 2.5)),
            (Point::new(-1.0, 5.0), Point::new(5.0, -3.0)),
            (Point::new(40.0, 2.0), Point::new(41.0, 3.0)),
            // grazing the P = 1 disk
            (
                Point::new(-5.0, -0.2 + radar.certain),
                Point::new(5.0, -0.2 + radar.certain),
            ),
        ];
        for (a, b) in legs {
            let ours = leg(&risk, 0, a, b);
            let theirs = risk.leg_hazard(0, a, b);
            assert!(
                ((ours - theirs) / theirs).abs() < 1e-8,
                "{a:?} {b:?}: {ours} {theirs}"
            );
        }
        let through = (Point::new(-5.0, -0.3), Point::new(5.0, -0.3));
        assert_eq!(leg(&risk, 0, through.0, through.1), f64::INFINITY);
    }
}
