//! The flown path measured by the independent checker (`path::evaluate`) against every threat
//! from the moment it was known until it was switched off: a leg flown before a pop-up was known
//! may cross where it later appears, a leg flown after may not.

use crate::geom::{self, Point};
use crate::path::{self, Constraint};
use crate::scenario::{NoFlyZone, RadarSpec, Scenario};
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
