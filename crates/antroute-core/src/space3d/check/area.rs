//! The checker's test of one leg against one radar's area (docs/guide/terrain.md): whether the radar sees a
//! point of the leg, anywhere on it, where the slant distance to the antenna is below the area's
//! radius.
//!
//! The part of the leg inside the sphere is one interval (the slant distance squared is a
//! quadratic in the fraction flown). In it the checker traces exact rays (`Ground::ray`): first to
//! the point of the leg closest to the antenna, the problem's sample points and the interval's
//! ends; then it halves each stretch between them until the stretch is proved hidden or shorter
//! than `TOLERANCE_M`, tracing a ray to every midpoint. A stretch is proved hidden by a wall of
//! ground that every ray to it meets (the rays are straight in the frame of the antenna's tangent
//! plane over the 4/3 earth, where the ground at distance r is g - k r^2):
//! - the points at one fixed fraction of every ray, where an end's ray meets the ground hardest:
//!   the wall runs along a segment and the rays' heights over it are a quadratic, so the ground
//!   standing above all of them is exact (`Ground::least`);
//! - the segment from one end's obstruction to the other's, which every ray of the stretch
//!   crosses: the ground's least tangent-plane height on it against the highest a ray can pass
//!   there (its fraction and its target's height taken at their worst).
//!
//! So the checker misses no seen stretch longer than `TOLERANCE_M`; it shares nothing with the
//! planner's test (`space3d::shadow`), which proves hidden from the lowest visible altitude.

use super::ground::Ground;
use crate::geom::Point;

/// The checker's resolution along a leg, m (horizontal): a stretch shorter than this that it can
/// prove neither seen nor hidden is not counted.
pub const TOLERANCE_M: f64 = 1.0;

/// The most rays traced for one leg and one radar.
const MAX_RAYS: usize = 1 << 16;

/// A ray clears the ground when it passes no more than this below it (rounding), m.
const GRAZE_M: f64 = 1e-9;

/// How far above every ray a wall must stand to prove a stretch hidden, m (rounding).
const WALL_M: f64 = 1e-6;

/// One radar as the checker tests it.
#[derive(Debug, Clone, Copy)]
pub(super) struct Radar {
    pub(super) center: Point,
    /// Antenna altitude, m AMSL.
    pub(super) z: f64,
    /// The radius kept out of (its margin included), cells.
    pub(super) area: f64,
}

/// The least squared distance from `c` to the segment from `p` along `d` (its end `p + d`), cells^2.
fn nearest2(p: Point, d: (f64, f64), c: Point) -> f64 {
    let (ex, ey) = (p.x - c.x, p.y - c.y);
    let dd = d.0 * d.0 + d.1 * d.1;
    let u = if dd > 0.0 {
        (-(ex * d.0 + ey * d.1) / dd).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (ex + u * d.0).powi(2) + (ey + u * d.1).powi(2)
}

/// Whether `radar` sees a point of the leg from `a` at `za` to `b` at `zb` (cells, m AMSL)
/// inside its area; `n` is the leg's sample intervals (module comment for the method).
pub(super) fn seen_inside(
    ground: &Ground,
    radar: &Radar,
    (a, za): (Point, f64),
    (b, zb): (Point, f64),
    n: usize,
) -> bool {
    let (c, zc) = (radar.center, radar.z);
    let m_per_cell = ground.cell_km * 1000.0;
    // the slant distance squared, cells^2: qa f^2 + qb f + qc + area^2
    let (dx, dy, dz) = (b.x - a.x, b.y - a.y, (zb - za) / m_per_cell);
    let (ex, ey, ez) = (a.x - c.x, a.y - c.y, (za - zc) / m_per_cell);
    let qa = dx * dx + dy * dy + dz * dz;
    let qb = 2.0 * (dx * ex + dy * ey + dz * ez);
    let qc = ex * ex + ey * ey + ez * ez - radar.area * radar.area;
    let (lo, hi, closest) = if qa > 0.0 {
        let disc = qb * qb - 4.0 * qa * qc;
        if disc <= 0.0 {
            return false;
        }
        let root = disc.sqrt();
        let lo = ((-qb - root) / (2.0 * qa)).max(0.0);
        let hi = ((-qb + root) / (2.0 * qa)).min(1.0);
        // the open interval of points strictly inside, within the leg
        if lo >= hi {
            return false;
        }
        (lo, hi, (-qb / (2.0 * qa)).clamp(lo, hi))
    } else if qc < 0.0 {
        (0.0, 1.0, 0.0)
    } else {
        return false;
    };
    let point = |f: f64| Point::new(a.x + f * dx, a.y + f * dy);
    let z = |f: f64| za + f * (zb - za);
    let rays = std::cell::Cell::new(0usize);
    let ray = |f: f64| {
        rays.set(rays.get() + 1);
        ground.ray(c, zc, point(f), z(f))
    };
    if ray(closest).0 >= -GRAZE_M {
        return true;
    }
    // the interval's ends and the problem's samples inside it
    let mut breaks = vec![lo];
    let first = (lo * n as f64).floor() as usize + 1;
    breaks.extend(
        (first..n)
            .map(|i| i as f64 / n as f64)
            .take_while(|&f| f < hi)
            .filter(|&f| f > lo),
    );
    breaks.push(hi);
    let mut ends = Vec::with_capacity(breaks.len());
    for &f in &breaks {
        let r = ray(f);
        if r.0 >= -GRAZE_M {
            return true;
        }
        ends.push((f, r.1));
    }
    let length_m = a.dist(b) * m_per_cell;
    let mut stack: Vec<((f64, f64), (f64, f64))> =
        ends.windows(2).rev().map(|w| (w[0], w[1])).collect();
    while let Some(((f0, t0), (f1, t1))) = stack.pop() {
        if f1 <= f0
            || hidden(
                ground,
                radar,
                (point(f0), z(f0), t0),
                (point(f1), z(f1), t1),
            )
        {
            continue;
        }
        if (f1 - f0) * length_m <= TOLERANCE_M || rays.get() >= MAX_RAYS {
            continue;
        }
        let fm = 0.5 * (f0 + f1);
        let (gap, tm) = ray(fm);
        if gap >= -GRAZE_M {
            return true;
        }
        stack.push(((fm, tm), (f1, t1)));
        stack.push(((f0, t0), (fm, tm)));
    }
    false
}

/// Whether a wall of ground hides every point of the stretch of a leg from `p0` at `z0` to `p1`
/// at `z1` from the radar, `t0` and `t1` the fractions where the rays to its ends meet the ground
/// hardest (module comment).
pub(super) fn hidden(
    ground: &Ground,
    radar: &Radar,
    (p0, z0, t0): (Point, f64, f64),
    (p1, z1, t1): (Point, f64, f64),
) -> bool {
    let (c, zc) = (radar.center, radar.z);
    let k = ground.drop_per_cell2();
    let (ex, ey) = (p0.x - c.x, p0.y - c.y);
    let (dx, dy) = (p1.x - p0.x, p1.y - p0.y);
    // |P(u) - c|^2 = ee + 2 ed u + dd u^2
    let (ee, ed, dd) = (ex * ex + ey * ey, ex * dx + ey * dy, dx * dx + dy * dy);
    let at = |t: f64, p: Point| Point::new(c.x + t * (p.x - c.x), c.y + t * (p.y - c.y));
    for t in [t0, t1] {
        if t <= 0.0 {
            continue;
        }
        // each ray's altitude at fraction t: zc + t (z(u) - zc) - t (1 - t) k |P(u) - c|^2
        let bend = t * (1.0 - t) * k;
        let q = [
            zc + t * (z0 - zc) - bend * ee,
            t * (z1 - z0) - bend * 2.0 * ed,
            -bend * dd,
        ];
        if ground.least(at(t, p0), at(t, p1), q, -1.0).0 > WALL_M {
            return true;
        }
    }
    if t0 <= 0.0 || t1 <= 0.0 || t0 == t1 {
        return false;
    }
    let (x0, x1) = (at(t0, p0), at(t1, p1));
    let f = (x1.x - x0.x, x1.y - x0.y);
    let near_x2 = nearest2(x0, f, c);
    if near_x2 <= 1e-18 {
        return false;
    }
    // the ground's least height on the wall in the tangent plane, above the antenna
    let (hx, hy) = (x0.x - c.x, x0.y - c.y);
    let q = [
        k * (hx * hx + hy * hy),
        2.0 * k * (hx * f.0 + hy * f.1),
        k * (f.0 * f.0 + f.1 * f.1),
    ];
    let wall = ground.least(x0, x1, q, -1.0).0 - zc;
    // the highest a ray can cross it: its fraction there times its target's tangent-plane
    // height above the antenna, each at its worst
    let near_p2 = nearest2(p0, (dx, dy), c);
    let target = z0.max(z1) - k * near_p2 - zc;
    let far_x = x0.dist(c).max(x1.dist(c));
    let far_p = p0.dist(c).max(p1.dist(c));
    let least_t = near_x2.sqrt() / far_p;
    let most_t = if near_p2 > 0.0 {
        (far_x / near_p2.sqrt()).min(1.0)
    } else {
        1.0
    };
    (least_t * target).max(most_t * target) < wall - WALL_M
}
