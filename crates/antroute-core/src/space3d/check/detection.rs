//! The checker's detection probability of a 3D route over terrain (docs/guide/risk.md): each
//! radar's hazard integrated over the parts of each leg it sees (`seen::seen_parts`: exact but
//! for undecided stretches under `area::TOLERANCE_M`, counted as seen, so an upper bound), P = C /
//! d^4 at the slant distance d from the antenna, per distance flown in 3D; infinite where a seen
//! part enters the sphere where P = 1. The discrete form counts each scan where the UAV then is,
//! with the exact ray test there (0 where the terrain hides it).

use super::ground::Ground;
use super::seen::seen_parts;
use crate::geom::Point;
use crate::path::{MAX_SCANS, rate_integral};
use crate::threat::risk::{RiskRadar, detection};

/// The detection along a 3D route, as the checker measures it.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Detection3d {
    /// Every radar's hazard summed.
    pub(super) hazard: f64,
    pub(super) detection: f64,
    pub(super) by_radar: Vec<f64>,
    /// The discrete form; None beyond `MAX_SCANS` scans.
    pub(super) scans: Option<f64>,
}

/// One radar: its risk model and its antenna's altitude, m AMSL.
pub(super) type Antenna = (RiskRadar, f64);

/// A leg: its ends (cells) with their altitudes (m AMSL).
type Leg = ((Point, f64), (Point, f64));

/// The detection of the route `waypoints` (cells) at `altitudes_m` against `radars`.
pub(super) fn measure(
    ground: &Ground,
    radars: &[Antenna],
    waypoints: &[Point],
    altitudes_m: &[f64],
) -> Detection3d {
    let slope = ground.slope_bound();
    let legs: Vec<Leg> = waypoints
        .windows(2)
        .zip(altitudes_m.windows(2))
        .map(|(p, z)| ((p[0], z[0]), (p[1], z[1])))
        .collect();
    let by_hazard: Vec<f64> = radars
        .iter()
        .map(|r| legs.iter().map(|&(a, b)| leg(ground, slope, r, a, b)).sum())
        .collect();
    let hazard: f64 = by_hazard.iter().sum();
    Detection3d {
        hazard,
        detection: detection(hazard),
        by_radar: by_hazard.iter().map(|&h| detection(h)).collect(),
        scans: scans(ground, radars, &legs),
    }
}

/// The squared slant distance from the antenna to the leg at fraction f, q0 + q1 f + q2 f^2
/// (cells^2).
fn slant2(
    m_per_cell: f64,
    (c, zc): (Point, f64),
    (a, za): (Point, f64),
    (b, zb): (Point, f64),
) -> [f64; 3] {
    let (dx, dy, dz) = (b.x - a.x, b.y - a.y, (zb - za) / m_per_cell);
    let (ex, ey, ez) = (a.x - c.x, a.y - c.y, (za - zc) / m_per_cell);
    [
        ex * ex + ey * ey + ez * ez,
        2.0 * (dx * ex + dy * ey + dz * ez),
        dx * dx + dy * dy + dz * dz,
    ]
}

/// One radar's hazard along one leg.
fn leg(
    ground: &Ground,
    slope: f64,
    &(radar, zc): &Antenna,
    a: (Point, f64),
    b: (Point, f64),
) -> f64 {
    let q = slant2(ground.cell_km * 1000.0, (radar.center, zc), a, b);
    if q[2] == 0.0 {
        return 0.0;
    }
    // the open interval of the leg inside the P = 1 sphere, if any
    let r2 = radar.certain * radar.certain;
    let disc = q[1] * q[1] - 4.0 * q[2] * (q[0] - r2);
    let certain = (disc > 0.0).then(|| {
        let root = disc.sqrt();
        ((-q[1] - root) / (2.0 * q[2]), (-q[1] + root) / (2.0 * q[2]))
    });
    let mut integral = 0.0;
    for (f0, f1) in seen_parts(ground, slope, (radar.center, zc), a, b) {
        if certain.is_some_and(|(lo, hi)| lo < f1 && hi > f0) {
            return f64::INFINITY;
        }
        integral += rate_integral(&radar, q, f0, f1);
    }
    radar.scans_per_cell * q[2].sqrt() * integral
}

/// The discrete form: each radar scans at 0, scan_s, 2 scan_s, ... s after the start, the UAV
/// where it is then along the 3D legs at its speed, seen or not by the exact ray there.
fn scans(ground: &Ground, radars: &[Antenna], legs: &[Leg]) -> Option<f64> {
    let m_per_cell = ground.cell_km * 1000.0;
    let lengths: Vec<f64> = legs
        .iter()
        .map(|&((a, za), (b, zb))| a.dist(b).hypot((zb - za) / m_per_cell))
        .collect();
    let length: f64 = lengths.iter().sum();
    let count: f64 = radars
        .iter()
        .map(|(r, _)| (length * r.scans_per_cell).floor() + 1.0)
        .sum();
    if count.is_nan() || count > MAX_SCANS {
        return None;
    }
    let mut missed = 1.0f64;
    for &(r, zc) in radars {
        let spacing = 1.0 / r.scans_per_cell;
        let n = (length * r.scans_per_cell).floor() as usize;
        let (mut leg, mut leg_start) = (0, 0.0);
        for k in 0..=n {
            let s = k as f64 * spacing;
            while leg + 1 < legs.len() && s > leg_start + lengths[leg] {
                leg_start += lengths[leg];
                leg += 1;
            }
            let Some(&((a, za), (b, zb))) = legs.get(leg) else {
                break;
            };
            let t = if lengths[leg] > 0.0 {
                ((s - leg_start) / lengths[leg]).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let p = Point::new(a.x + t * (b.x - a.x), a.y + t * (b.y - a.y));
            let z = za + t * (zb - za);
            let dz = (z - zc) / m_per_cell;
            let d2 = p.dist2(r.center) + dz * dz;
            let pd = (r.c / (d2 * d2)).min(1.0);
            // a scan that cannot change the product needs no ray
            if 1.0 - pd != 1.0 && ground.sees(r.center, zc, p, z) {
                missed *= 1.0 - pd;
            }
        }
    }
    Some(1.0 - missed)
}
