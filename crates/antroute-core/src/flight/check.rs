//! The flown path measured by the independent checker (`path::evaluate`) against every threat
//! from the moment it was known until it was switched off: a leg flown before a pop-up was known
//! may cross where it later appears, a leg flown after may not.

use super::track::Track;
use crate::error::Result;
use crate::geom::{self, Point};
use crate::path::{self, Constraint};
use crate::scenario::{NoFlyZone, RadarSpec, Scenario};
use crate::space3d::{self, Check3d, Setup3d};
use crate::threat::ThreatField;

/// A threat and the stretch of the flight (km flown) during which it was known.
#[derive(Debug, Clone)]
pub struct Known<T> {
    pub threat: T,
    pub from_km: f64,
    pub until_km: f64,
}

/// What the checker found on the flown path.
#[derive(Debug, Clone, Default)]
pub struct FlownCheck {
    pub feasible: bool,
    /// Every broken constraint, as the checker words it.
    pub violations: Vec<String>,
}

/// Checks `flown` (waypoints in cells, the scenario's start first) against the scenario's map,
/// UAV, start and target, and against `radars` and `zones` over the stretch each was known.
pub fn check_flown(
    base: &Scenario,
    radars: &[Known<RadarSpec>],
    zones: &[Known<NoFlyZone>],
    flown: &[Point],
) -> FlownCheck {
    let mut all = base.clone();
    all.events.clear();
    all.radars = radars.iter().map(|k| k.threat.clone()).collect();
    all.no_fly = zones.iter().map(|k| k.threat.clone()).collect();
    let threats = ThreatField::new(&all);
    let metrics = path::evaluate(&all, &threats, flown);
    let km = base.map.cell_km;
    let mut cum = vec![0.0];
    for w in flown.windows(2) {
        cum.push(cum.last().copied().unwrap_or(0.0) + w[0].dist(w[1]) * km);
    }
    // the part of leg `leg` flown between `from` and `until` (km), if any
    let part = |leg: usize, from: f64, until: f64| -> Option<(Point, Point)> {
        let (s0, s1) = (cum[leg], cum[leg + 1]);
        let (lo, hi) = (from.max(s0), until.min(s1));
        if hi <= lo {
            return None;
        }
        let (a, b) = (flown[leg], flown[leg + 1]);
        let at = |s: f64| {
            let t = if s1 > s0 { (s - s0) / (s1 - s0) } else { 0.0 };
            Point::new(a.x + t * (b.x - a.x), a.y + t * (b.y - a.y))
        };
        // whole legs exactly as the checker gave them
        Some((
            if lo > s0 { at(lo) } else { a },
            if hi < s1 { at(hi) } else { b },
        ))
    };
    let violations: Vec<String> = metrics
        .violations
        .iter()
        .filter(|v| match (v.constraint, v.leg, v.index) {
            (Constraint::Radar, Some(leg), Some(i)) => {
                let r = &radars[i];
                part(leg, r.from_km, r.until_km).is_some_and(|(a, b)| {
                    let c = Point::new(r.threat.center[0], r.threat.center[1]);
                    geom::segment_enters_circle(a, b, c, all.radar_area_radius(&r.threat))
                })
            }
            (Constraint::NoFly, Some(leg), Some(i)) => {
                let z = &zones[i];
                let m = all.zone_margin_cells(&z.threat);
                part(leg, z.from_km, z.until_km).is_some_and(|(a, b)| {
                    let pts = z.threat.points();
                    geom::segment_touches_polygon(a, b, &pts)
                        || (m > 0.0 && geom::segment_polygon_dist(a, b, &pts) < m)
                })
            }
            _ => true,
        })
        .map(|v| v.message.clone())
        .collect();
    FlownCheck {
        feasible: violations.is_empty(),
        violations,
    }
}

/// The scenario and 3D set-up of `base` and `setup` with `radar` as their only radar (its
/// antenna height `RadarSpec::height_m`): what the 3D checker measures one radar against.
pub(super) fn with_radar_alone(
    base: &Scenario,
    setup: &Setup3d,
    radar: &RadarSpec,
) -> (Scenario, Setup3d) {
    let mut s = base.clone();
    s.events.clear();
    s.radars = vec![radar.clone()];
    s.no_fly.clear();
    let mut one = setup.clone();
    one.antenna_m = vec![radar.height_m()];
    (s, one)
}

/// Whether the 3D checker (`space3d::check`, its exact sight) finds a sample of the path
/// (`points`, `alts` m AMSL) inside `radar`'s area where the radar sees it.
pub(super) fn seen_by(
    base: &Scenario,
    setup: &Setup3d,
    radar: &RadarSpec,
    points: &[Point],
    alts: &[f64],
) -> usize {
    let (s, one) = with_radar_alone(base, setup, radar);
    space3d::check(&s, &one, f64::INFINITY, points, alts).threat_violations
}

/// The 3D check of a flown path over terrain (`track` flown to `flown_km`): the 2D checker for
/// what is 2D (map, turns, endpoints, and each zone over the stretch it was known), the 3D
/// checker for clearance, climb and ceiling over the whole path, and for each radar (the
/// scenario's and the pop-ups, with their antenna heights) the 3D checker's exact sight over the
/// stretch it was known alone (whole legs where a leg was flown wholly within it, the leg cut at
/// the moment it became known or was switched off otherwise).
pub(super) fn check_flown_3d(
    base: &Scenario,
    setup: &Setup3d,
    radars: &[Known<RadarSpec>],
    zones: &[Known<NoFlyZone>],
    track: &Track,
    flown_km: f64,
) -> Result<(FlownCheck, Check3d)> {
    let (points, alts) = track.flown(flown_km);
    let mut flat = check_flown(base, &[], zones, &points);
    let mut all = base.clone();
    all.events.clear();
    all.radars.clear();
    all.no_fly.clear();
    let mut none = setup.clone();
    none.antenna_m.clear();
    let ceiling = space3d::ceiling_of(&all, &none)?;
    let whole = space3d::check(&all, &none, ceiling, &points, &alts);
    for (what, n) in [
        (
            "below min_clearance_m above the ground",
            whole.clearance_violations,
        ),
        ("steeper than climb_angle_deg", whole.climb_violations),
        ("above the ceiling", whole.ceiling_violations),
    ] {
        if n > 0 {
            flat.violations
                .push(format!("{n} legs of the flown path fly {what}"));
        }
    }
    for (i, r) in radars.iter().enumerate() {
        let (from, to) = (r.from_km, r.until_km.min(flown_km));
        if to <= from {
            continue;
        }
        let (part, part_alts, _) = track.part(from, to);
        let n = seen_by(base, setup, &r.threat, &part, &part_alts);
        if n > 0 {
            flat.violations.push(format!(
                "radar {i} (centre {:?}, radius {}) sees {n} legs of the flown path inside its \
                 radar area between {from:.3} and {to:.3} km flown",
                r.threat.center,
                crate::error::num(r.threat.radius)
            ));
        }
    }
    flat.feasible = flat.violations.is_empty();
    Ok((flat, whole))
}
