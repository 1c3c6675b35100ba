//! The planner's masked hazard of a straight 3D segment over terrain (docs/guide/risk.md): each
//! radar's hazard (`threat::risk`) over the parts of the segment it sees, at the slant distance
//! from its antenna, per distance flown in 3D; what a risk-mode search over the 3D lattice
//! charges a move. The seen parts (`seen_parts`) are built on the planner's exact sight
//! (`sight::lowest_visible`, and `shadow::floor_between` below it), apart from the checker's:
//! - a stretch is hidden when it flies more than `SIGHT_MARGIN_M` below the floor under the
//!   lowest visible altitude over it (`seen_on`'s proof);
//! - it is seen when both ends fly at least s w / 2 above the lowest visible altitude less
//!   `SIGHT_MARGIN_M` (w the stretch's horizontal length, s `slope_bound`): at fraction t of
//!   the rays, the ray to a point between runs at least as high as the line between the rays
//!   to the ends (the earth's drop is convex along the stretch), the ground under it at most
//!   s t w / 2 above that line's, and each end's ray clears the ground by t times its headroom;
//! - otherwise it is halved, down to `SIGHT_TOLERANCE_M`, at most `MAX_SIGHTINGS` sightings;
//!   what is still undecided counts as seen. So the hazard is an upper bound, never less than
//!   the seen parts' (with the margin).

use super::shadow::{Floor, SIGHT_TOLERANCE_M, floor_between};
use super::sight::{SIGHT_MARGIN_M, Sighting, lowest_visible};
use crate::geom::Point;
use crate::terrain::Terrain;
use crate::threat::risk::{RiskRadar, slant_integral};

/// The most exact sightings for one segment and one radar.
const MAX_SIGHTINGS: usize = 1 << 16;

/// A bound on the terrain's slope anywhere, m of height per m horizontally: the bilinear
/// ground's gradient in a cell is at most the norm of its largest height steps along x and y.
pub fn slope_bound(terrain: &Terrain) -> f64 {
    let frame = terrain.frame();
    let h = terrain.heights();
    let at = |i: usize, j: usize| {
        f64::from(h[j.min(frame.rows - 1) * frame.cols + i.min(frame.cols - 1)])
    };
    let mut most = 0.0f64;
    for j in 0..frame.rows.saturating_sub(1).max(1) {
        for i in 0..frame.cols.saturating_sub(1).max(1) {
            let sx = (at(i + 1, j) - at(i, j))
                .abs()
                .max((at(i + 1, j + 1) - at(i, j + 1)).abs());
            let sy = (at(i, j + 1) - at(i, j))
                .abs()
                .max((at(i + 1, j + 1) - at(i + 1, j)).abs());
            most = most.max(sx.hypot(sy));
        }
    }
    most / (frame.cell_km * 1000.0)
}

/// The parts of the segment from `a` at `za` to `b` at `zb` (cells, m AMSL) that the antenna at
/// `c`, `zc` sees, as ascending disjoint fractions of it (module comment); `slope` is
/// `slope_bound(terrain)`.
pub fn seen_parts(
    terrain: &Terrain,
    slope: f64,
    (c, zc): (Point, f64),
    (a, za): (Point, f64),
    (b, zb): (Point, f64),
) -> Vec<(f64, f64)> {
    let point = |f: f64| Point::new(a.x + f * (b.x - a.x), a.y + f * (b.y - a.y));
    let z = |f: f64| za + f * (zb - za);
    let length_m = a.dist(b) * terrain.frame().cell_km * 1000.0;
    let mut buf = Vec::new();
    let sightings = std::cell::Cell::new(0usize);
    let mut sight = |f: f64| {
        sightings.set(sightings.get() + 1);
        lowest_visible(terrain, c, zc, point(f), &mut buf)
    };
    // how far above the altitude from which the planner counts a point seen it flies
    let room = |f: f64, w: &Sighting| z(f) - (w.lowest_m - SIGHT_MARGIN_M);
    let mut parts: Vec<(f64, f64)> = Vec::new();
    let seen = |f0: f64, f1: f64, parts: &mut Vec<(f64, f64)>| match parts.last_mut() {
        Some(last) if last.1 >= f0 => last.1 = f1,
        _ => parts.push((f0, f1)),
    };
    let mut stack = vec![(0.0, sight(0.0), 1.0, sight(1.0))];
    while let Some((f0, w0, f1, w1)) = stack.pop() {
        let width_m = (f1 - f0) * length_m;
        let (r0, r1) = (room(f0, &w0), room(f1, &w1));
        if r0.min(r1) >= 0.5 * slope * width_m {
            seen(f0, f1, &mut parts);
            continue;
        }
        if r0 < 0.0 && r1 < 0.0 {
            let enough = Floor {
                from: z(f0) + SIGHT_MARGIN_M + 1e-6,
                to: z(f1) + SIGHT_MARGIN_M + 1e-6,
            };
            let floor = floor_between(terrain, (c, zc), (point(f0), w0), (point(f1), w1), enough);
            if floor.hides(z(f0), z(f1), SIGHT_MARGIN_M) {
                continue;
            }
        }
        if width_m <= SIGHT_TOLERANCE_M || sightings.get() >= MAX_SIGHTINGS {
            seen(f0, f1, &mut parts);
            continue;
        }
        let fm = 0.5 * (f0 + f1);
        let wm = sight(fm);
        stack.push((fm, wm, f1, w1));
        stack.push((f0, w0, fm, wm));
    }
    parts
}

/// The hazard of `radar` (its antenna at altitude `zc`, m AMSL) along the segment from `a` at
/// `za` to `b` at `zb` over `terrain`: over the parts it sees, per 3D cell flown; infinite where
/// a seen part enters the sphere where P = 1.
pub fn masked_hazard(
    terrain: &Terrain,
    slope: f64,
    radar: &RiskRadar,
    zc: f64,
    (a, za): (Point, f64),
    (b, zb): (Point, f64),
) -> f64 {
    let m_per_cell = terrain.frame().cell_km * 1000.0;
    let (dx, dy, dz) = (b.x - a.x, b.y - a.y, (zb - za) / m_per_cell);
    let (ex, ey, ez) = (
        a.x - radar.center.x,
        a.y - radar.center.y,
        (za - zc) / m_per_cell,
    );
    let q = [
        ex * ex + ey * ey + ez * ez,
        2.0 * (dx * ex + dy * ey + dz * ez),
        dx * dx + dy * dy + dz * dz,
    ];
    if q[2] == 0.0 {
        return 0.0;
    }
    let disc = q[1] * q[1] - 4.0 * q[2] * (q[0] - radar.certain * radar.certain);
    let certain = (disc > 0.0).then(|| {
        let root = disc.sqrt();
        ((-q[1] - root) / (2.0 * q[2]), (-q[1] + root) / (2.0 * q[2]))
    });
    let mut integral = 0.0;
    for (f0, f1) in seen_parts(terrain, slope, (radar.center, zc), (a, za), (b, zb)) {
        if certain.is_some_and(|(lo, hi)| lo < f1 && hi > f0) {
            return f64::INFINITY;
        }
        integral += slant_integral(radar, q, f0, f1);
    }
    radar.scans_per_cell * q[2].sqrt() * integral
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::terrain::{GridFrame, Peak, line_of_sight};
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(40))]

        /// Against the terrain module's exact ray test at dense points: every point it finds
        /// seen lies in a seen part.
        #[test]
        fn the_planners_seen_parts_hold_every_point_the_exact_ray_test_sees(
            px in -6.0f64..6.0, py in -6.0f64..6.0, h in 100.0f64..1500.0, s in 0.5f64..4.0,
            cx in -10.0f64..10.0, cy in -10.0f64..10.0, antenna in 0.0f64..60.0,
            ax in -11.0f64..11.0, ay in -11.0f64..11.0, dx in -6.0f64..6.0, dy in -6.0f64..6.0,
            agl in 20.0f64..800.0, dz in -300.0f64..300.0,
        ) {
            let frame = GridFrame { cols: 25, rows: 25, origin: [-12, -12], cell_km: 0.5 };
            let peaks = [
                Peak { center: [px, py], height_m: h, spread: [s, s * 0.6] },
                Peak {
                    center: [-px * 0.7, py + 3.0],
                    height_m: h * 0.8,
                    spread: [s * 0.4, s * 1.5],
                },
            ];
            let t = Terrain::from_peaks("t", frame, 0.0, &peaks).unwrap();
            let c = Point::new(cx, cy);
            let zc = t.height_at(cx, cy) + antenna;
            let (a, b) = (Point::new(ax, ay), Point::new(ax + dx, ay + dy));
            let za = t.height_at(a.x, a.y).max(t.height_at(b.x, b.y)) + agl;
            let parts = seen_parts(&t, slope_bound(&t), (c, zc), (a, za), (b, za + dz));
            for w in parts.windows(2) {
                prop_assert!(w[0].1 < w[1].0, "ascending, disjoint, merged: {parts:?}");
            }
            let n = 2000;
            for i in 0..=n {
                let f = i as f64 / n as f64;
                let p = Point::new(a.x + f * dx, a.y + f * dy);
                if line_of_sight(&t, c, zc, p, za + f * dz) {
                    prop_assert!(
                        parts.iter().any(|&(lo, hi)| lo <= f && f <= hi),
                        "a seen point at {f} is outside {parts:?}"
                    );
                }
            }
        }
    }
}
