//! The detection probability along a route (`[threat] mode = "risk"`, docs/guide/risk.md).
//!
//! Each radar scans every `scan_s` seconds, and a scan at distance d detects the UAV with eq.
//! (1)'s P = C / d^4, capped at 1. A UAV flying at v crosses ds km between scans in ds / (v
//! scan_s) of a scan, so the chance of slipping through a radar along a route is
//! exp(-H), with the radar's hazard H = integral of -ln(1 - P(s)) / (v scan_s) ds: the
//! continuous form of 1 - prod(1 - P) over its scans. Radars detect independently, so the
//! route's detection probability is 1 - exp(-sum of H). Hazards add along a route, leg by leg,
//! which makes them a cost an exact search carries (`planner::pareto`).
//!
//! A leg's hazard is integrated here by adaptive Gauss-Kronrod (7 and 15 points) on the two
//! halves either side of the leg's nearest point to the radar, to a relative error of
//! `REL_TOL`; a leg that enters the disk where P = 1 (d^4 < C) has an infinite hazard (it is
//! detected for certain), decided exactly (`geom::segment_enters_circle`). The route checker
//! (`path`) integrates the same hazard by another method (adaptive Simpson), so that a
//! search's figure is never what certifies it.

use super::Radar;
use crate::geom::{self, Point};
use crate::scenario::Scenario;

/// The relative error a leg's hazard is integrated to.
pub const REL_TOL: f64 = 1e-11;
/// The most intervals a leg's half is cut into (the integrand's log singularity where a leg
/// touches the P = 1 disk takes about 40 bisections towards it for `REL_TOL`).
const MAX_INTERVALS: usize = 200;

/// Gauss-Kronrod 15-point nodes on [-1, 1] (positive half, the last is 0) and weights; the
/// odd-indexed nodes are the 7-point Gauss rule's, with `GAUSS7` weights.
const KRONROD_X: [f64; 8] = [
    0.991_455_371_120_812_6,
    0.949_107_912_342_758_5,
    0.864_864_423_359_769_1,
    0.741_531_185_599_394_4,
    0.586_087_235_467_691_1,
    0.405_845_151_377_397_2,
    0.207_784_955_007_898_5,
    0.0,
];
const KRONROD_W: [f64; 8] = [
    0.022_935_322_010_529_22,
    0.063_092_092_629_978_55,
    0.104_790_010_322_250_2,
    0.140_653_259_715_525_9,
    0.169_004_726_639_267_9,
    0.190_350_578_064_785_4,
    0.204_432_940_075_298_9,
    0.209_482_141_084_727_8,
];
const GAUSS7: [f64; 4] = [
    0.129_484_966_168_869_7,
    0.279_705_391_489_276_7,
    0.381_830_050_505_118_9,
    0.417_959_183_673_469_4,
];

/// Below this scan probability -ln(1 - p) is summed as its series' first three terms, within
/// 2.5e-13 of it (the far radars, most of a map's integrals, then need no logarithm).
const SERIES_BELOW: f64 = 1e-4;

/// One radar as the risk model sees it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RiskRadar {
    pub center: Point,
    /// C in P = C / d^4, cells^4.
    pub c: f64,
    /// The radius of the disk where P = 1, cells: C^(1/4).
    pub certain: f64,
    /// Scans per cell flown: cell_km / (v scan_s), v in km/s.
    pub scans_per_cell: f64,
}

impl RiskRadar {
    /// -ln(1 - P) at squared distance `d2`, for a point outside the P = 1 disk: a point that
    /// rounding puts on or in it (a leg touching the disk) counts as just outside it (a rate
    /// of at most 37), since whether a leg enters the disk is decided exactly elsewhere.
    #[inline]
    pub fn rate_at_d2(&self, d2: f64) -> f64 {
        let p = (self.c / (d2 * d2)).min(1.0 - f64::EPSILON / 2.0);
        if p < SERIES_BELOW {
            // -ln(1 - p) = p + p^2 / 2 + p^3 / 3 + ...: what is left is below p^3 / 4 of it
            p + p * p * (0.5 + p * (1.0 / 3.0))
        } else {
            -(-p).ln_1p()
        }
    }

    /// The scan detection probability at `p`, capped at 1 (eq. 1).
    pub fn detection_at(&self, p: Point) -> f64 {
        (self.c / (p.dist2(self.center) * p.dist2(self.center))).min(1.0)
    }
}

/// The risk model of a scenario: its radars with their scan periods and the UAV's speed.
#[derive(Debug, Clone, PartialEq)]
pub struct Risk {
    pub radars: Vec<RiskRadar>,
}

impl Risk {
    /// The risk model of `scenario`'s radars (`radars`, its threat field's).
    pub fn new(scenario: &Scenario, radars: &[Radar]) -> Risk {
        let v_km_s = scenario.uav.speed_kmh / 3600.0;
        let radars = radars
            .iter()
            .zip(&scenario.radars)
            .map(|(r, spec)| RiskRadar {
                center: r.center,
                c: r.c,
                certain: r.c.sqrt().sqrt(),
                scans_per_cell: scenario.map.cell_km / (v_km_s * scenario.threat.scan_s(spec)),
            })
            .collect();
        Risk { radars }
    }

    /// The hazard of radar `r` along the leg `a`-`b` (expected detecting scans in the
    /// continuous form; infinite where the leg enters the P = 1 disk).
    pub fn leg_hazard(&self, r: usize, a: Point, b: Point) -> f64 {
        let radar = &self.radars[r];
        if geom::segment_enters_circle(a, b, radar.center, radar.certain) {
            return f64::INFINITY;
        }
        radar.scans_per_cell * integral_along(radar, a, b)
    }

    /// The hazard of every radar along the leg `a`-`b`, summed in radar order.
    pub fn hazard(&self, a: Point, b: Point) -> f64 {
        (0..self.radars.len())
            .map(|r| self.leg_hazard(r, a, b))
            .sum()
    }
}

/// The integral of -ln(1 - P) over the fraction f from `lo` to `hi` of a 3D leg whose squared
/// slant distance to `radar` is q0 + q1 f + q2 f^2 (cells^2, q2 > 0), per unit of f: adaptive
/// Gauss-Kronrod on the two sides of its nearest point, as `Risk::leg_hazard`. The caller
/// decides the P = 1 sphere and multiplies by the leg's length and scans per cell.
pub fn slant_integral(radar: &RiskRadar, [q0, q1, q2]: [f64; 3], lo: f64, hi: f64) -> f64 {
    if hi <= lo {
        return 0.0;
    }
    let rate = |f: f64| radar.rate_at_d2((q0 + f * (q1 + f * q2)).max(0.0));
    let nearest = -q1 / (2.0 * q2);
    split_at(&rate, lo, hi, nearest)
}

/// The integral of `rate` over [lo, hi], split at `nearest` (the leg's nearest point to the
/// radar, where the rate peaks) when it lies inside, each side by adaptive Gauss-Kronrod.
fn split_at(rate: &impl Fn(f64) -> f64, lo: f64, hi: f64, nearest: f64) -> f64 {
    let mut pieces = [(lo, hi); 2];
    let n = if nearest > lo && nearest < hi {
        pieces = [(lo, nearest), (nearest, hi)];
        2
    } else {
        1
    };
    pieces[..n]
        .iter()
        .map(|&(lo, hi)| {
            let (whole, err) = kronrod(rate, lo, hi);
            adaptive(rate, lo, hi, whole, err, REL_TOL * whole)
        })
        .sum()
}

/// The detection probability of a hazard: 1 - exp(-h), exact for small h.
pub fn detection(hazard: f64) -> f64 {
    -(-hazard).exp_m1()
}

/// The hazard of a detection probability: -ln(1 - p) (infinite at 1).
pub fn hazard_of(detection: f64) -> f64 {
    -(-detection).ln_1p()
}

/// The integral of -ln(1 - P) along `a`-`b`, in cells (the leg keeps out of the P = 1 disk
/// but may touch it): split at the leg's nearest point to the radar, each side integrated
/// adaptively.
fn integral_along(radar: &RiskRadar, a: Point, b: Point) -> f64 {
    let len = a.dist(b);
    if len == 0.0 {
        return 0.0;
    }
    let (dx, dy) = ((b.x - a.x) / len, (b.y - a.y) / len);
    // the leg as s in [0, len] from a; the radar's foot at s0, h2 its squared distance there
    let (wx, wy) = (radar.center.x - a.x, radar.center.y - a.y);
    let s0 = wx * dx + wy * dy;
    let h = wx * dy - wy * dx;
    let h2 = h * h;
    let rate = |s: f64| radar.rate_at_d2(h2 + (s - s0) * (s - s0));
    split_at(&rate, 0.0, len, s0)
}

/// The 15-point Kronrod estimate on [lo, hi] and its difference from the 7-point Gauss one.
#[inline]
fn kronrod(f: &impl Fn(f64) -> f64, lo: f64, hi: f64) -> (f64, f64) {
    let (mid, half) = (0.5 * (lo + hi), 0.5 * (hi - lo));
    let centre = f(mid);
    let (mut k, mut g) = (centre * KRONROD_W[7], centre * GAUSS7[3]);
    for i in 0..7 {
        let pair = f(mid - half * KRONROD_X[i]) + f(mid + half * KRONROD_X[i]);
        k += KRONROD_W[i] * pair;
        if i % 2 == 1 {
            g += GAUSS7[i / 2] * pair;
        }
    }
    (k * half, (k - g).abs() * half)
}

/// The integral on [lo, hi] to within `tol` (absolute), from its Kronrod estimate `whole` and
/// error `err`: the interval of the largest error estimate is bisected until the estimates add
/// up to at most `tol` (or to the rounding of the sum), at most `MAX_INTERVALS` intervals in
/// all, so that the work is bounded whatever the leg.
fn adaptive(f: &impl Fn(f64) -> f64, lo: f64, hi: f64, whole: f64, err: f64, tol: f64) -> f64 {
    let mut parts = vec![(err, lo, hi, whole)];
    let (mut total, mut total_err) = (whole, err);
    while total_err > tol.max(64.0 * f64::EPSILON * total.abs()) && parts.len() < MAX_INTERVALS {
        // the interval of the largest error (the first of equals, so the answer is fixed)
        let (i, _) = parts
            .iter()
            .enumerate()
            .fold((0, f64::NEG_INFINITY), |best, (i, p)| {
                if p.0 > best.1 { (i, p.0) } else { best }
            });
        let (e, a, b, v) = parts.swap_remove(i);
        let mid = 0.5 * (a + b);
        let (left, el) = kronrod(f, a, mid);
        let (right, er) = kronrod(f, mid, b);
        total += left + right - v;
        total_err += el + er - e;
        parts.push((el, a, mid, left));
        parts.push((er, mid, b, right));
    }
    // summed afresh in order along the leg, not as the running total moved
    parts.sort_by(|p, q| p.1.total_cmp(&q.1));
    parts.iter().map(|p| p.3).sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn radar(c: f64) -> RiskRadar {
        RiskRadar {
            center: Point::new(0.0, 0.0),
            c,
            certain: c.sqrt().sqrt(),
            scans_per_cell: 1.0,
        }
    }

    #[test]
    fn the_kronrod_rule_integrates_polynomials_of_degree_22_exactly() {
        let f = |x: f64| x.powi(22) + 3.0 * x.powi(7) - x;
        let (k, _) = kronrod(&f, -1.0, 1.0);
        assert!((k - 2.0 / 23.0).abs() < 1e-15, "{k}");
        let (k, _) = kronrod(&|_| 1.0, 2.0, 5.0);
        assert!((k - 3.0).abs() < 1e-14, "{k}");
    }

    #[test]
    fn a_far_leg_integrates_the_fourth_power_law_to_its_closed_form() {
        // far away -ln(1 - P) = P + P^2 / 2 + ...; at 1000 cells P is 1e-13 (C = 0.1), so
        // the P^2 term is 5e-14 of it: the integral of C / (h^2 + s^2)^2 along x from -1 to 1 at
        // height h is C (s / (2 h^2 (h^2 + s^2)) + atan(s / h) / (2 h^3)) from -1 to 1
        let r = radar(0.1);
        let h: f64 = 1000.0;
        let exact = 0.1
            * 2.0
            * (1.0 / (2.0 * h * h * (h * h + 1.0)) + (1.0 / h).atan() / (2.0 * h.powi(3)));
        let got = integral_along(&r, Point::new(-1.0, h), Point::new(1.0, h));
        assert!(((got - exact) / exact).abs() < 1e-12, "{got} {exact}");
    }

    #[test]
    fn a_leg_through_the_certain_disk_is_detected_for_certain_and_one_touching_it_is_not() {
        let risk = Risk {
            radars: vec![radar(16.0)],
        };
        // C = 16: P = 1 within 2 cells
        let through = risk.leg_hazard(0, Point::new(-5.0, 1.9), Point::new(5.0, 1.9));
        assert_eq!(through, f64::INFINITY);
        assert_eq!(detection(through), 1.0);
        let touching = risk.leg_hazard(0, Point::new(-5.0, 2.0), Point::new(5.0, 2.0));
        assert!(touching.is_finite() && touching > 0.0, "{touching}");
        assert!(detection(touching) < 1.0);
    }

    #[test]
    fn hazards_add_along_a_split_leg_and_detection_inverts_hazard() {
        let risk = Risk {
            radars: vec![radar(8.1)],
        };
        let (a, m, b) = (
            Point::new(-6.0, 2.5),
            Point::new(0.7, 2.5),
            Point::new(6.0, 2.5),
        );
        let whole = risk.leg_hazard(0, a, b);
        let parts = risk.leg_hazard(0, a, m) + risk.leg_hazard(0, m, b);
        assert!(((whole - parts) / whole).abs() < 1e-10, "{whole} {parts}");
        let p = detection(whole);
        assert!(((hazard_of(p) - whole) / whole).abs() < 1e-12);
    }
}
