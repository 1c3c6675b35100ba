//! The planner's exact test of a move against a radar's area in 3D (docs/guide/terrain.md): whether some point
//! of the move, not only of its samples, lies inside the radar's sphere where the radar sees it.
//!
//! - Inside: the slant distance from the antenna is quadratic in the fraction along the move (its
//!   altitude linear in the distance flown), so the part of the move inside the sphere is one
//!   interval, found exactly (`sphere_interval`).
//! - Seen: `sight::lowest_visible` gives the exact lowest altitude L the radar sees at one point.
//!   Between two points of a move's track the planner bounds L from below (`floor_between`) by
//!   ground it knows blocks every ray to that stretch, the terrain's own exact extremes along a
//!   segment (`Terrain::lowest_ground_plus`: piecewise quadratic between grid lines). If the
//!   move flies below that floor (less `SIGHT_MARGIN_M`) over the stretch, no point of it is
//!   seen; if it flies at or above L at a point, it is seen; otherwise the stretch is halved
//!   (`seen_on`). A stretch still undecided when shorter than `SIGHT_TOLERANCE_M` counts as
//!   seen: the planner never lets a move through a piece it could not prove hidden.
//!
//! The floor. Over the 4/3 earth a ray is straight in the frame of the antenna's tangent plane,
//! where the ground at horizontal distance r from the antenna is g - k r^2 (k the earth's drop per
//! squared cell). A point P is seen from altitude z only if, at every point X of its ray (at
//! fraction tau of the way), the ray clears the ground: L(P) >= za + (g'(X) - za) / tau + k |P|^2
//! (g' the tangent-plane ground, za the antenna's altitude, |P| the horizontal distance to the
//! antenna). Two kinds of X are used for a stretch P(u), u in [0, 1], of a track:
//! - at a fixed fraction t of every ray (the rays' obstruction at one end of the stretch): X(u)
//!   runs along a segment, tau = t exactly, and the bound is the minimum of a piecewise quadratic;
//! - on the segment from one end's obstruction to the other's, which every ray of the stretch
//!   crosses (it joins the two sides of the triangle they fill): the bound takes tau's least or
//!   largest value on the stretch, whichever is worse. It follows an obstruction that the
//!   stretch's rays meet at one place (a crest seen along the rays), where the first kind does
//!   not.

use super::sight::{SIGHT_MARGIN_M, Sighting, lowest_visible};
use crate::geom::{self, Point};
use crate::terrain::{DROP_PER_KM2, Terrain};

/// A piece of a move shorter than this (horizontally, m) that the planner can prove neither seen
/// nor hidden counts as seen: no visible piece of a move is missed.
pub const SIGHT_TOLERANCE_M: f64 = 1.0;

/// The most exact sightings one test may take before it counts the rest of the move as seen, so
/// that a move grazing a shadow's edge over a long stretch costs bounded work.
const MAX_SIGHTINGS: usize = 4096;

/// The least fraction of a ray used for a fixed-fraction bound (an obstruction at the antenna
/// itself, `Sighting::at` 0, is taken this far along it).
const LEAST_AT: f64 = 1e-3;

/// The part of the straight 3D segment from `a` at `za` to `b` at `zb` (cells, m AMSL) within
/// slant distance `radius` (cells) of the antenna at `c`, `zc`, as fractions (lo, hi) of the
/// segment with lo < hi; None when it stays out. `m_per_cell` converts altitudes to cells.
pub fn sphere_interval(
    (a, za): (Point, f64),
    (b, zb): (Point, f64),
    (c, zc): (Point, f64),
    radius: f64,
    m_per_cell: f64,
) -> Option<(f64, f64)> {
    let (dx, dy, dz) = (b.x - a.x, b.y - a.y, (zb - za) / m_per_cell);
    let (ex, ey, ez) = (a.x - c.x, a.y - c.y, (za - zc) / m_per_cell);
    // |e + s d|^2 - radius^2 = qa s^2 + qb s + qc
    let qa = dx * dx + dy * dy + dz * dz;
    let qb = 2.0 * (dx * ex + dy * ey + dz * ez);
    let qc = ex * ex + ey * ey + ez * ez - radius * radius;
    if qa == 0.0 {
        return (qc < 0.0).then_some((0.0, 1.0));
    }
    let disc = qb * qb - 4.0 * qa * qc;
    if disc <= 0.0 {
        return None;
    }
    // the roots without cancellation
    let q = -0.5 * (qb + disc.sqrt().copysign(qb));
    let (r1, r2) = (q / qa, if q != 0.0 { qc / q } else { -q / qa });
    let (lo, hi) = (r1.min(r2).max(0.0), r1.max(r2).min(1.0));
    (lo < hi).then_some((lo, hi))
}

/// A lower bound on the lowest altitude a radar sees along a stretch of a track, linear along
/// it: at least `from` at its start, `to` at its end and the line between them in between, m
/// AMSL. A move whose altitude is linear too flies below it over the stretch if it does at both
/// ends.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Floor {
    pub from: f64,
    pub to: f64,
}

impl Floor {
    /// No bound.
    pub const NONE: Floor = Floor {
        from: f64::NEG_INFINITY,
        to: f64::NEG_INFINITY,
    };

    /// The floor over the part of its stretch from fraction `u0` to `u1` of it.
    #[inline]
    pub fn part(&self, u0: f64, u1: f64) -> Floor {
        let at = |u: f64| self.from + u * (self.to - self.from);
        Floor {
            from: at(u0),
            to: at(u1),
        }
    }

    /// Whether an altitude from `z0` to `z1` (linear) flies more than `margin` below it.
    #[inline]
    pub fn hides(&self, z0: f64, z1: f64, margin: f64) -> bool {
        z0 < self.from - margin && z1 < self.to - margin
    }
}

/// A linear lower bound (`Floor`) on the lowest altitude (m AMSL) at which the antenna at `c`,
/// `zc` sees a point of the track's stretch from `p0` to `p1` (cells), given the exact sightings
/// at its ends (module comment for the method). The walls are tried in turn, and the best is
/// kept, until one reaches `enough` at both ends.
pub fn floor_between(
    terrain: &Terrain,
    (c, zc): (Point, f64),
    (p0, w0): (Point, Sighting),
    (p1, w1): (Point, Sighting),
    enough: Floor,
) -> Floor {
    let cell_km = terrain.frame().cell_km;
    let k = DROP_PER_KM2 * cell_km * cell_km;
    let on = |t: f64, p: Point| Point::new(c.x + t * (p.x - c.x), c.y + t * (p.y - c.y));
    let (e0, e1) = (p0.x - c.x, p0.y - c.y);
    let (d0, d1) = (p1.x - p0.x, p1.y - p0.y);
    // squared horizontal distance from the antenna to the track at u
    let dist2 = move |u: f64| (e0 + u * d0).powi(2) + (e1 + u * d1).powi(2);
    let (t0, t1) = (w0.at.max(LEAST_AT), w1.at.max(LEAST_AT));
    let mut best = Floor::NONE;
    let reached = |f: &Floor| f.from >= enough.from && f.to >= enough.to;
    let keep = |f: Floor, best: &mut Floor| {
        if f.from + f.to > best.from + best.to {
            *best = f;
        }
    };
    // the fixed fraction of the end that sees least first: that end's obstruction is likelier
    // to hide the whole stretch
    let ends = if w0.lowest_m <= w1.lowest_m {
        [t0, t1]
    } else {
        [t1, t0]
    };
    for &t in &ends[..if t0 == t1 { 1 } else { 2 }] {
        // F(t, u) = g(X(u)) + t (1 - t) k |P(u)|^2 - (1 - t) zc, and L >= F / t; the part
        // G(u) = g(X(u)) + t (1 - t) k |P(u)|^2 lies at most `dip` below its chord
        let (x0, x1) = (on(t, p0), on(t, p1));
        let bend = t * (1.0 - t) * k;
        let g0 = terrain.height_at(x0.x, x0.y) + bend * dist2(0.0);
        let g1 = terrain.height_at(x1.x, x1.y) + bend * dist2(1.0);
        let dip = terrain
            .lowest_ground_plus(x0, x1, |u| bend * dist2(u) - (g0 + u * (g1 - g0)))
            .min(0.0);
        let f = Floor {
            from: (g0 + dip - (1.0 - t) * zc) / t,
            to: (g1 + dip - (1.0 - t) * zc) / t,
        };
        keep(f, &mut best);
        if reached(&best) {
            return best;
        }
    }
    if t0 == t1 {
        return best;
    }
    let (x0, x1) = (on(t0, p0), on(t1, p1));
    let near_x = geom::segment_point_dist2(x0, x1, c).sqrt();
    if near_x <= 1e-9 {
        return best;
    }
    let (f0, f1) = (x1.x - x0.x, x1.y - x0.y);
    let (h0, h1) = (x0.x - c.x, x0.y - c.y);
    // the tangent-plane ground above the antenna, at its lowest on the segment
    let g = terrain.lowest_ground_plus(x0, x1, |u| {
        -k * ((h0 + u * f0).powi(2) + (h1 + u * f1).powi(2))
    }) - zc;
    let near_p = geom::segment_point_dist2(p0, p1, c);
    // the fraction at which a ray of the stretch crosses the segment: off the track's line it
    // is linear along the segment (every point of the track is as far from that line), from
    // t0 to t1; on the line, bounded by the distances alone
    let length = d0.hypot(d1);
    let off_line = if length > 0.0 {
        (d0 * e1 - d1 * e0).abs() / length
    } else {
        0.0
    };
    let (least_tau, most_tau) = if off_line > 1e-9 {
        (t0.min(t1), t0.max(t1))
    } else {
        let far_x = x0.dist(c).max(x1.dist(c));
        let far_p = p0.dist(c).max(p1.dist(c));
        (near_x / far_p, (far_x / near_p.sqrt()).min(1.0))
    };
    let tau = if g >= 0.0 { most_tau } else { least_tau };
    let level = zc + g / tau + k * near_p;
    keep(
        Floor {
            from: level,
            to: level,
        },
        &mut best,
    );
    best
}

pub fn seen_on(
    terrain: &Terrain,
    antenna: (Point, f64),
    (a, za): (Point, f64),
    (b, zb): (Point, f64),
    (from, to): (f64, f64),
    step: f64,
) -> bool {
    let (c, zc) = antenna;
    let point = |f: f64| Point::new(a.x + f * (b.x - a.x), a.y + f * (b.y - a.y));
    let z = |f: f64| za + f * (zb - za);
    let length_m = a.dist(b) * terrain.frame().cell_km * 1000.0;
    let mut buf = Vec::new();
    let sightings = std::cell::Cell::new(0usize);
    let mut sight = |f: f64| {
        sightings.set(sightings.get() + 1);
        lowest_visible(terrain, c, zc, point(f), &mut buf)
    };
    let pieces = (((to - from) / step).ceil() as usize).max(1);
    let at = |i: usize| {
        if i == pieces {
            to
        } else {
            from + (to - from) * i as f64 / pieces as f64
        }
    };
    let mut w0 = sight(from);
    if z(from) >= w0.lowest_m - SIGHT_MARGIN_M {
        return true;
    }
    let mut stack = Vec::new();
    for i in 0..pieces {
        let (f0, f1) = (at(i), at(i + 1));
        let w1 = sight(f1);
        if z(f1) >= w1.lowest_m - SIGHT_MARGIN_M {
            return true;
        }
        stack.push((f0, w0, f1, w1));
        while let Some((f0, w0, f1, w1)) = stack.pop() {
            let enough = Floor {
                from: z(f0) + SIGHT_MARGIN_M + 1e-6,
                to: z(f1) + SIGHT_MARGIN_M + 1e-6,
            };
            let floor = floor_between(terrain, antenna, (point(f0), w0), (point(f1), w1), enough);
            if floor.hides(z(f0), z(f1), SIGHT_MARGIN_M) {
                continue;
            }
            if (f1 - f0) * length_m <= SIGHT_TOLERANCE_M {
                return true;
            }
            let fm = 0.5 * (f0 + f1);
            let wm = sight(fm);
            if z(fm) >= wm.lowest_m - SIGHT_MARGIN_M || sightings.get() > MAX_SIGHTINGS {
                return true;
            }
            stack.push((fm, wm, f1, w1));
            stack.push((f0, w0, fm, wm));
        }
        w0 = w1;
    }
    false
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::terrain::{GridFrame, Peak, line_of_sight};
    use proptest::prelude::*;

    fn hills(px: f64, py: f64, h: f64, s: f64) -> Terrain {
        let frame = GridFrame {
            cols: 25,
            rows: 25,
            origin: [-12, -12],
            cell_km: 0.5,
        };
        let peaks = [
            Peak {
                center: [px, py],
                height_m: h,
                spread: [s, s * 0.6],
            },
            Peak {
                center: [-px * 0.7, py + 3.0],
                height_m: h * 0.8,
                spread: [s * 0.4, s * 1.5],
            },
        ];
        Terrain::from_peaks("t", frame, 0.0, &peaks).unwrap()
    }

    #[test]
    fn the_sphere_interval_is_where_the_slant_distance_is_within_the_radius() {
        let (c, zc) = (Point::new(5.0, 1.0), 100.0);
        // level through the centre at the antenna's altitude: 4.5 to 5.5 of 0 to 10
        let (lo, hi) = sphere_interval(
            (Point::new(0.0, 1.0), 100.0),
            (Point::new(10.0, 1.0), 100.0),
            (c, zc),
            0.5,
            1000.0,
        )
        .unwrap();
        assert!((lo - 0.45).abs() < 1e-12 && (hi - 0.55).abs() < 1e-12);
        // 400 m above the antenna, 1 km cells: the sphere of 0.5 cells cuts a chord of 0.6
        let (lo, hi) = sphere_interval(
            (Point::new(0.0, 1.0), 500.0),
            (Point::new(10.0, 1.0), 500.0),
            (c, zc),
            0.5,
            1000.0,
        )
        .unwrap();
        assert!((hi - lo - 0.06).abs() < 1e-12);
        // passing beside it, or ending before it: outside
        let beside = sphere_interval(
            (Point::new(0.0, 1.6), 100.0),
            (Point::new(10.0, 1.6), 100.0),
            (c, zc),
            0.5,
            1000.0,
        );
        assert_eq!(beside, None);
        let short = sphere_interval(
            (Point::new(0.0, 1.0), 100.0),
            (Point::new(4.4, 1.0), 100.0),
            (c, zc),
            0.5,
            1000.0,
        );
        assert_eq!(short, None);
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(48))]

        /// The floor is never above the exact lowest visible altitude at any point between the
        /// ends, and `seen_on` finds every point that a dense exact ray test sees (with the
        /// margin).
        #[test]
        fn the_floor_bounds_the_sight_and_seen_on_misses_no_seen_point(
            px in -6.0f64..6.0, py in -6.0f64..6.0, h in 100.0f64..1500.0, s in 0.5f64..4.0,
            cx in -10.0f64..10.0, cy in -10.0f64..10.0, antenna in 0.0f64..60.0,
            ax in -11.0f64..11.0, ay in -11.0f64..11.0, dx in -3.0f64..3.0, dy in -3.0f64..3.0,
            za in 0.0f64..1500.0, dz in -300.0f64..300.0,
        ) {
            let t = hills(px, py, h, s);
            let c = Point::new(cx, cy);
            let zc = t.height_at(cx, cy) + antenna;
            let (a, b) = (Point::new(ax, ay), Point::new(ax + dx, ay + dy));
            let mut buf = Vec::new();
            let (wa, wb) = (
                lowest_visible(&t, c, zc, a, &mut buf),
                lowest_visible(&t, c, zc, b, &mut buf),
            );
            let all = Floor { from: f64::INFINITY, to: f64::INFINITY };
            let floor = floor_between(&t, (c, zc), (a, wa), (b, wb), all);
            let mut seen = false;
            for i in 0..=400 {
                let f = i as f64 / 400.0;
                let p = Point::new(a.x + f * dx, a.y + f * dy);
                let exact = lowest_visible(&t, c, zc, p, &mut buf).lowest_m;
                let under = floor.part(f, f).from;
                prop_assert!(under <= exact + 1e-6, "floor {under} above {exact} at {f}");
                let z = za + f * dz;
                seen |= line_of_sight(&t, c, zc, p, z + SIGHT_MARGIN_M * 0.99);
            }
            let found = seen_on(&t, (c, zc), (a, za), (b, za + dz), (0.0, 1.0), 0.05);
            prop_assert!(!seen || found, "a seen point was missed");
        }
    }
}
