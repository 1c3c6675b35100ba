//! The planner's radar sight: the exact lowest altitude at which a radar sees a point, found from
//! the terrain along the ray in one pass, and the conservative margin the planner keeps below it.
//!
//! Why not the masking surface: the sweep of `terrain::MaskSurface` interpolates horizons and can
//! put the lowest visible altitude above the exact one (its author measured up to 19 % of the
//! relief near shadow edges), so a state it calls hidden may be seen, and the checker, which
//! traces exact rays, would reject the route. Here the lowest visible altitude is exact at every
//! sample point of every move near a radar: along the ray from the antenna (altitude za) to the
//! point, at fraction t the ray must clear the ground g(t) over the 4/3 earth, i.e.
//! t z >= F(t) = g(t) + t (1 - t) B - (1 - t) za (B the earth's bulge over the ray, see
//! `terrain::line_of_sight`), so z must be at least max over t of F(t) / t. Between two grid
//! lines the bilinear ground is a quadratic in t, so F is too, and the maximum of F(t) / t on the
//! piece is at an end or where its derivative vanishes (a quadratic equation): exact, no samples.
//! The planner calls a point seen from `SIGHT_MARGIN_M` below that altitude, which covers the
//! rounding by which the checker's own ray test may differ (micrometres), so that every point
//! the checker finds seen the planner found seen too.

use crate::geom::Point;
use crate::terrain::{Terrain, curvature_drop};

/// How far below the exact lowest visible altitude the planner already counts a point as seen, m.
pub const SIGHT_MARGIN_M: f64 = 0.5;

/// The parameters t in (0, 1) where the segment from `from` to `to` (one coordinate) crosses an
/// integer (a grid line: the grid's points sit at integer cell coordinates), ascending, made one
/// at a time (no list: `lowest_visible` runs for every sample of every move near a radar, and
/// two lists allocated per call were 4 % of a cold 3D plan's instructions). The integers are
/// those from `lo.floor() + 1` below `hi`, each t is `(k - from) / (to - from)` (the reciprocal
/// taken once), in the order of ascending t: so the same values as a list made in ascending k
/// and reversed where `to < from`.
struct Crossings {
    from: f64,
    inv: f64,
    /// The first integer crossed (the smallest).
    first: f64,
    count: usize,
    /// How many have been given.
    given: usize,
    descending: bool,
}

impl Crossings {
    fn new(from: f64, to: f64) -> Self {
        let (lo, hi) = (from.min(to), from.max(to));
        let first = lo.floor() + 1.0;
        let mut count = 0;
        if from != to {
            let mut k = first;
            while k < hi {
                count += 1;
                k += 1.0;
            }
        }
        Crossings {
            from,
            inv: 1.0 / (to - from),
            first,
            count,
            given: 0,
            descending: to < from,
        }
    }

    /// The next t without taking it.
    #[inline]
    fn peek(&self) -> Option<f64> {
        (self.given < self.count).then(|| {
            let j = if self.descending {
                self.count - 1 - self.given
            } else {
                self.given
            };
            // integers below 2^53: the sum is exact, the k a running `k += 1.0` reaches
            (self.first + j as f64 - self.from) * self.inv
        })
    }
}

/// The exact lowest altitude at which a radar sees a point, and where along the ray from its
/// antenna the terrain decides it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sighting {
    /// The lowest visible altitude, m AMSL.
    pub lowest_m: f64,
    /// The fraction of the ray from the antenna (0) to the point (1) where F(t) / t is largest
    /// (module comment): the ground that hides what flies lower. 1 when the ground at the point
    /// itself is the lowest visible altitude, 0 for the limit at an antenna on the ground.
    pub at: f64,
}

/// The exact lowest altitude (m AMSL) at which an antenna at `a`, altitude `za`, sees the point
/// `p` (cell units): at least the ground at `p` (module comment for the method). `buf` is
/// scratch space.
pub fn lowest_visible_m(terrain: &Terrain, a: Point, za: f64, p: Point, buf: &mut Vec<f64>) -> f64 {
    lowest_visible(terrain, a, za, p, buf).lowest_m
}

/// `lowest_visible_m` with where along the ray it is decided (`Sighting`).
pub fn lowest_visible(
    terrain: &Terrain,
    a: Point,
    za: f64,
    p: Point,
    buf: &mut Vec<f64>,
) -> Sighting {
    let ground_p = terrain.height_at(p.x, p.y);
    let bulge = curvature_drop(a.dist(p) * terrain.frame().cell_km);
    let f = |t: f64| {
        let g = terrain.height_at(a.x + t * (p.x - a.x), a.y + t * (p.y - a.y));
        g + t * (1.0 - t) * bulge - (1.0 - t) * za
    };
    buf.clear();
    buf.push(0.0);
    let mut xs = Crossings::new(a.x, p.x);
    let mut ys = Crossings::new(a.y, p.y);
    // merge the two ascending sequences
    loop {
        let next = match (xs.peek(), ys.peek()) {
            (None, None) => break,
            (Some(x), y) if y.is_none_or(|y| x <= y) => {
                xs.given += 1;
                x
            }
            (_, Some(y)) => {
                ys.given += 1;
                y
            }
            (Some(_), None) => unreachable!("taken by the arm above"),
        };
        if next > *buf.last().expect("holds 0") {
            buf.push(next);
        }
    }
    if *buf.last().expect("holds 0") < 1.0 {
        buf.push(1.0);
    }
    let (mut best, mut at) = (ground_p, 1.0);
    // the larger of `best` and F(t) / t = v, remembering where
    let mut keep = |v: f64, t: f64, best: &mut f64| {
        if v > *best {
            *best = v;
            at = t;
        }
    };
    let mut f0 = f(0.0);
    for w in buf.windows(2) {
        let (t0, t1) = (w[0], w[1]);
        let width = t1 - t0;
        let (fm, f1) = (f(0.5 * (t0 + t1)), f(t1));
        // F(t0 + s width) = q0 + q1 s + q2 s^2 on the piece
        let q2 = 2.0 * (f0 + f1 - 2.0 * fm);
        let q1 = f1 - f0 - q2;
        let q0 = f0;
        let ratio = |s: f64| {
            let t = t0 + s * width;
            (q0 + s * (q1 + s * q2)) / t
        };
        keep(f1 / t1, t1, &mut best);
        if t0 > 0.0 {
            keep(f0 / t0, t0, &mut best);
        } else if q0 >= 0.0 {
            // at the antenna itself (an antenna on the ground): the limit of F(t) / t, F'(0)
            keep(q1 / width, 0.0, &mut best);
        }
        // d/ds [F / t] = 0: q2 width s^2 + 2 q2 t0 s + (q1 t0 - width q0) = 0
        let (qa, qb, qc) = (q2 * width, 2.0 * q2 * t0, q1 * t0 - width * q0);
        let mut candidate = |s: f64| {
            if s > 0.0 && s < 1.0 && t0 + s * width > 0.0 {
                keep(ratio(s), t0 + s * width, &mut best);
            }
        };
        if qa.abs() > 1e-300 {
            let disc = qb * qb - 4.0 * qa * qc;
            if disc >= 0.0 {
                let r = disc.sqrt();
                candidate((-qb + r) / (2.0 * qa));
                candidate((-qb - r) / (2.0 * qa));
            }
        } else if qb.abs() > 1e-300 {
            candidate(-qc / qb);
        }
        f0 = f1;
    }
    Sighting { lowest_m: best, at }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::terrain::{GridFrame, Peak, line_of_sight};

    /// The crossings made one at a time are the list the sight was traced over before (made in
    /// ascending integers, reversed for a falling coordinate), bit for bit.
    #[test]
    fn crossings_one_at_a_time_are_the_list_made_and_reversed() {
        let listed = |from: f64, to: f64| -> Vec<u64> {
            let mut out = Vec::new();
            if from != to {
                let (lo, hi) = (from.min(to), from.max(to));
                let mut k = lo.floor() + 1.0;
                let inv = 1.0 / (to - from);
                while k < hi {
                    out.push(((k - from) * inv).to_bits());
                    k += 1.0;
                }
                if to < from {
                    out.reverse();
                }
            }
            out
        };
        let ends = [-7.3, -3.0, -0.5, 0.0, 0.1, 1.0, 2.75, 3.0, 12.9, 40.0, 47.0];
        for &from in &ends {
            for &to in &ends {
                let mut c = Crossings::new(from, to);
                let mut made = Vec::new();
                while let Some(t) = c.peek() {
                    made.push(t.to_bits());
                    c.given += 1;
                }
                assert_eq!(made, listed(from, to), "{from} -> {to}");
            }
        }
    }

    /// Against the terrain module's exact ray test: seen from the lowest visible altitude plus a
    /// millimetre (so the planner forbids no more than it must), and not seen from the margin
    /// below it where that is above the ground (what the planner's safety rests on: the terrain's
    /// test forgives a micrometre of grazing, which an antenna standing on a slope, 0 m up, turns
    /// into centimetres of altitude: 8 cm at 10 km here).
    #[test]
    fn the_lowest_visible_altitude_is_where_the_exact_ray_test_turns() {
        let frame = GridFrame {
            cols: 40,
            rows: 30,
            origin: [-20, -15],
            cell_km: 0.7,
        };
        let peaks = [
            Peak {
                center: [3.0, 2.0],
                height_m: 900.0,
                spread: [2.5, 4.0],
            },
            Peak {
                center: [-8.0, -5.0],
                height_m: 600.0,
                spread: [3.0, 1.5],
            },
        ];
        let t = Terrain::from_peaks("t", frame, 50.0, &peaks).unwrap();
        let mut buf = Vec::new();
        let mut hidden = 0;
        for (ax, ay, h) in [(-15.3, 0.2, 10.0), (0.0, 0.0, 0.0), (7.5, -9.25, 30.0)] {
            let a = Point::new(ax, ay);
            let za = t.height_at(ax, ay) + h;
            for k in 0..400 {
                let p = Point::new(
                    -19.0 + (k % 20) as f64 * 1.93,
                    -14.0 + (k / 20) as f64 * 1.41,
                );
                let m = lowest_visible_m(&t, a, za, p, &mut buf);
                let ground = t.height_at(p.x, p.y);
                assert!(m >= ground - 1e-9);
                assert!(line_of_sight(&t, a, za, p, m + 1e-3), "{a:?} {p:?} {m}");
                if m > ground + SIGHT_MARGIN_M {
                    hidden += 1;
                    let below = m - SIGHT_MARGIN_M;
                    assert!(!line_of_sight(&t, a, za, p, below), "{a:?} {p:?} {m}");
                }
            }
        }
        assert!(hidden > 100, "the peaks hide {hidden} of the points");
    }
}
