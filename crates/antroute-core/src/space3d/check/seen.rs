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
