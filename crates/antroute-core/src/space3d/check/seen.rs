//! The checker's seen parts of a leg (docs/guide/risk.md, over terrain): the sub-intervals of a
//! straight 3D leg that a radar sees, for the detection integral. Exact but for stretches
//! shorter than `area::TOLERANCE_M` that it can prove neither seen nor hidden, which count as
//! seen: the detection measured over them is an upper bound, never an underestimate.
//!
//! A stretch between two fractions of the leg is decided from the rays to its ends:
//! - hidden when a wall of ground stands above every ray to it (`area::hidden`, the proof
//!   `area::seen_inside` uses);
//! - seen when both ends fly at least s w / 2 above the lowest altitude the radar sees there
//!   (`Ground::headroom`), w the stretch's horizontal length and s a bound on the ground's slope
//!   (`Ground::slope_bound`). Why: at fraction t of the rays, the ray to a point a share l of the
//!   way along the stretch runs at least as high as the line between the rays to its ends (its
//!   altitude is linear in l less the earth's drop, which is convex in l), and the ground under
//!   it, t w from one end's ray to the other's, stands at most 2 l (1 - l) s t w above that
//!   line's; each end's ray clears the ground by at least t times its headroom, so every ray
//!   clears it where both headrooms exceed s w / 2.
//!
//! Otherwise the stretch is halved, at most `MAX_RAYS` rays for one leg and one radar; what is
//! left undecided then counts as seen.

use super::area::{self, Radar, TOLERANCE_M};
use super::ground::Ground;
use crate::geom::Point;

/// The most rays traced for one leg and one radar (each halving traces one).
const MAX_RAYS: usize = 1 << 16;

/// The sub-intervals of the leg from `a` at `za` to `b` at `zb` (cells, m AMSL) that the antenna
/// at `c`, `zc` sees, as ascending, disjoint fractions (f0, f1) of the leg, adjacent ones merged;
/// `slope` is `Ground::slope_bound` (module comment for the method).
pub(super) fn seen_parts(
    ground: &Ground,
    slope: f64,
    (c, zc): (Point, f64),
    (a, za): (Point, f64),
    (b, zb): (Point, f64),
) -> Vec<(f64, f64)> {
    let point = |f: f64| Point::new(a.x + f * (b.x - a.x), a.y + f * (b.y - a.y));
    let z = |f: f64| za + f * (zb - za);
    let length_m = a.dist(b) * ground.cell_km * 1000.0;
    let radar = Radar {
        center: c,
        z: zc,
        area: f64::INFINITY,
    };
    let rays = std::cell::Cell::new(0usize);
    let headroom = |f: f64| {
        rays.set(rays.get() + 1);
        ground.headroom(c, zc, point(f), z(f))
    };
    let mut parts: Vec<(f64, f64)> = Vec::new();
    let mut seen = |f0: f64, f1: f64| match parts.last_mut() {
        Some(last) if last.1 >= f0 => last.1 = f1,
        _ => parts.push((f0, f1)),
    };
    // stretches as (fraction, headroom, decisive fraction of its ray) at both ends, the next
    // along the leg on top
    let mut stack = vec![((0.0, headroom(0.0)), (1.0, headroom(1.0)))];
    while let Some(((f0, (h0, t0)), (f1, (h1, t1)))) = stack.pop() {
        let width_m = (f1 - f0) * length_m;
        if h0.min(h1) >= 0.5 * slope * width_m {
            seen(f0, f1);
            continue;
        }
        if h0 < 0.0
            && h1 < 0.0
            && area::hidden(
                ground,
                &radar,
                (point(f0), z(f0), t0),
                (point(f1), z(f1), t1),
            )
        {
            continue;
        }
        if width_m <= TOLERANCE_M || rays.get() >= MAX_RAYS {
            seen(f0, f1);
            continue;
        }
        let fm = 0.5 * (f0 + f1);
        let m = (fm, headroom(fm));
        stack.push((m, (f1, (h1, t1))));
        stack.push(((f0, (h0, t0)), m));
    }
    parts
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::terrain::{GridFrame, Peak, Terrain, line_of_sight};
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(40))]

        /// Against the terrain module's exact ray test at dense points: every point it finds seen
        /// lies in a seen part, and every point of a seen part is seen or within a metre (the
        /// tolerance) of a point that is, the figure an upper bound within the tolerance.
        #[test]
        fn the_seen_parts_hold_every_seen_point_and_no_hidden_stretch_over_a_metre(
            px in -6.0f64..6.0, py in -6.0f64..6.0, h in 100.0f64..1500.0, s in 0.5f64..4.0,
            cx in -10.0f64..10.0, cy in -10.0f64..10.0, antenna in 0.0f64..60.0,
            ax in -11.0f64..11.0, ay in -11.0f64..11.0, dx in -6.0f64..6.0, dy in -6.0f64..6.0,
            agl in 20.0f64..800.0, dz in -300.0f64..300.0,
        ) {
            let frame = GridFrame { cols: 25, rows: 25, origin: [-12, -12], cell_km: 0.5 };
            let peaks = [
                Peak { center: [px, py], height_m: h, spread: [s, s * 0.6] },
                Peak { center: [-px * 0.7, py + 3.0], height_m: h * 0.8, spread: [s * 0.4, s * 1.5] },
            ];
            let t = Terrain::from_peaks("t", frame, 0.0, &peaks).unwrap();
            let ground = Ground {
                h: t.heights(),
                cols: frame.cols,
                rows: frame.rows,
                ox: frame.origin[0] as f64,
                oy: frame.origin[1] as f64,
                cell_km: frame.cell_km,
            };
            let c = Point::new(cx, cy);
            let zc = t.height_at(cx, cy) + antenna;
            let (a, b) = (Point::new(ax, ay), Point::new(ax + dx, ay + dy));
            let za = t.height_at(a.x, a.y).max(t.height_at(b.x, b.y)) + agl;
            let zb = za + dz;
            let parts = seen_parts(&ground, ground.slope_bound(), (c, zc), (a, za), (b, zb));
            for w in parts.windows(2) {
                prop_assert!(w[0].1 < w[1].0, "ascending, disjoint, merged: {parts:?}");
            }
            let inside = |f: f64| parts.iter().any(|&(lo, hi)| lo <= f && f <= hi);
            let length_m = a.dist(b) * 500.0;
            let n = 2000;
            let seen: Vec<bool> = (0..=n)
                .map(|i| {
                    let f = i as f64 / n as f64;
                    let p = Point::new(a.x + f * dx, a.y + f * dy);
                    line_of_sight(&t, c, zc, p, za + f * dz)
                })
                .collect();
            for (i, &s) in seen.iter().enumerate() {
                let f = i as f64 / n as f64;
                prop_assert!(!s || inside(f), "a seen point at {f} is outside {parts:?}");
            }
            // a part's dense points that are hidden lie within a metre (and a sample spacing) of
            // a seen one or of the part's edge
            let near = 1.0 / length_m.max(1e-9) + 1.5 / n as f64;
            for &(lo, hi) in &parts {
                for (i, &s) in seen.iter().enumerate() {
                    let f = i as f64 / n as f64;
                    if s || f < lo || f > hi {
                        continue;
                    }
                    let by_seen = seen.iter().enumerate().any(|(j, &o)| {
                        o && (j as f64 / n as f64 - f).abs() <= near
                    });
                    let by_edge = f - lo <= near || hi - f <= near;
                    prop_assert!(by_seen || by_edge, "hidden {f} inside the part ({lo}, {hi})");
                }
            }
        }
    }
}
