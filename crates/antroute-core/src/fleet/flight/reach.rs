//! What an event reaches in a fleet's flight: whether it touches a member's remaining route (the
//! members replanned), and when the fleet learns of a pop-up through its members' sensors.

use crate::geom::{self, Point};
use crate::scenario::{Change, Event, Scenario};

/// True if the route `remaining` (cells: the member's position, then the rest of its route)
/// comes within `margin` cells (the fleet's separation) of what `event` changes: a pop-up
/// radar's area, a no-fly zone (with its margin), or the area of a radar switched off (a member
/// whose route passes there may gain from it). Horizontal, over terrain too (conservative: a
/// radar's line of sight is the replan's to judge).
pub(super) fn touches(
    scenario: &Scenario,
    event: &Event,
    remaining: &[Point],
    margin: f64,
) -> bool {
    let legs = || remaining.windows(2).map(|w| (w[0], w[1]));
    let near_circle = |center: [f64; 2], radius: f64| {
        let c = Point::new(center[0], center[1]);
        legs().any(|(a, b)| geom::segment_enters_circle(a, b, c, radius + margin))
    };
    match event.change() {
        Change::Radar(r) => near_circle(r.center, scenario.radar_area_radius(r)),
        Change::RemoveRadar(i) => {
            let r = &scenario.radars[i];
            near_circle(r.center, scenario.radar_area_radius(r))
        }
        Change::NoFly(z) => {
            let pts = z.points();
            let m = scenario.zone_margin_cells(z) + margin;
            legs().any(|(a, b)| {
                geom::segment_touches_polygon(a, b, &pts)
                    || (m > 0.0 && geom::segment_polygon_dist(a, b, &pts) < m)
            })
        }
    }
}

/// The first time at or after `from_s` at which the member flying `points_km` at `times_s`
/// (in the air from its first time to its last) is within `range_km` of `center_km`,
/// horizontally; None if never.
pub(super) fn first_within_s(
    points_km: &[[f64; 3]],
    times_s: &[f64],
    center_km: [f64; 2],
    range_km: f64,
    from_s: f64,
) -> Option<f64> {
    for k in 1..points_km.len() {
        let (t0, t1) = (times_s[k - 1], times_s[k]);
        if t1 < from_s || t1 <= t0 {
            continue;
        }
        let (a, b) = (points_km[k - 1], points_km[k]);
        // the position at u in [0, 1] along the leg, u = (t - t0) / (t1 - t0)
        let u0 = ((from_s - t0) / (t1 - t0)).max(0.0);
        let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
        let (fx, fy) = (a[0] - center_km[0], a[1] - center_km[1]);
        let qa = dx * dx + dy * dy;
        let qb = 2.0 * (fx * dx + fy * dy);
        let qc = fx * fx + fy * fy - range_km * range_km;
        let at = |u: f64| qa * u * u + qb * u + qc;
        let time = |u: f64| t0 + u * (t1 - t0);
        if at(u0) <= 0.0 {
            return Some(time(u0));
        }
        if qa == 0.0 {
            continue;
        }
        let disc = qb * qb - 4.0 * qa * qc;
        if disc < 0.0 {
            continue;
        }
        let u = (-qb - disc.sqrt()) / (2.0 * qa);
        if u >= u0 && u <= 1.0 {
            return Some(time(u));
        }
    }
    None
}
