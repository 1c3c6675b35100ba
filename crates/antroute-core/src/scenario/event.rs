//! Events of a flight (`[[event]]`): what changes in the world once the UAV has flown `at_km`,
//! or at `at_s` seconds from the start (a pop-up radar, a radar switched off, a new no-fly
//! zone), and their validation. A fleet's events happen at a time (`at_s`); one UAV's at either. The flight
//! simulation (`crate::flight`) takes them in; a plan ignores them.

use super::{NoFlyZone, RadarSpec, Scenario};
use crate::error::{Error, Result, num, pair};
use crate::geom::{self, Point};
use serde::{Deserialize, Serialize};

/// Most events one scenario may hold.
pub const MAX_EVENTS: usize = 10_000;

/// Farthest an event may happen, km (a flight across the largest map is far shorter).
pub const MAX_EVENT_KM: f64 = 1e9;

/// Latest an event may happen, s from the start (of the flight, or of the fleet's).
pub const MAX_EVENT_S: f64 = 1e6;

/// Something that happens once the UAV has flown `at_km`, or at `at_s` seconds from the start
/// (exactly one of the two; a fleet's at `at_s`): exactly one of a pop-up radar
/// (`radar`), a radar of the scenario's `[[radar]]` list switched off (`remove_radar`, its index
/// there) or a new no-fly zone (`no_fly`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Event {
    /// Distance flown when it happens, km.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub at_km: Option<f64>,
    /// When it happens, s from the start: of one UAV's flight (the distance `at_s` times its
    /// speed), or of a fleet's (`fleet::flight`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub at_s: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub radar: Option<RadarSpec>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub remove_radar: Option<usize>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub no_fly: Option<NoFlyZone>,
}

/// What an event changes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Change<'a> {
    Radar(&'a RadarSpec),
    RemoveRadar(usize),
    NoFly(&'a NoFlyZone),
}

impl Event {
    /// A pop-up radar at `at_km`.
    pub fn radar(at_km: f64, center: [f64; 2], radius: f64) -> Self {
        Event {
            at_km: Some(at_km),
            at_s: None,
            radar: Some(RadarSpec::new(center, radius)),
            remove_radar: None,
            no_fly: None,
        }
    }

    /// A pop-up radar at `at_s` seconds from the start.
    pub fn radar_at_s(at_s: f64, center: [f64; 2], radius: f64) -> Self {
        Event {
            at_km: None,
            at_s: Some(at_s),
            ..Event::radar(0.0, center, radius)
        }
    }

    /// The distance flown when it happens for a UAV at `speed_kmh`, km: `at_km`, or `at_s`
    /// times the speed (the event must have been validated: one of the two is given).
    pub fn km_at(&self, speed_kmh: f64) -> f64 {
        match (self.at_km, self.at_s) {
            (Some(km), _) => km,
            (None, Some(s)) => s * speed_kmh / 3600.0,
            (None, None) => unreachable!("a validated event has at_km or at_s"),
        }
    }

    /// The key that says when it happens, as given: `at_km` or `at_s`.
    pub fn when_key(&self) -> &'static str {
        if self.at_km.is_some() {
            "at_km"
        } else {
            "at_s"
        }
    }

    /// What it changes (the event must have been validated: exactly one is given).
    pub fn change(&self) -> Change<'_> {
        match (&self.radar, self.remove_radar, &self.no_fly) {
            (Some(r), _, _) => Change::Radar(r),
            (None, Some(i), _) => Change::RemoveRadar(i),
            (None, None, Some(z)) => Change::NoFly(z),
            (None, None, None) => unreachable!("a validated event changes something"),
        }
    }
}

impl Scenario {
    /// Checks every event: a distance of at least 0 km, exactly one change, a radar centred on
    /// the map with a radius in range whose area leaves the target clear, a removed radar that
    /// the `[[radar]]` list has and no earlier event removes, a zone of at least 3 vertices on
    /// the map that leaves the target clear. Whether an event falls within the route is the
    /// flight's to check (`check_event_distances`), once the route is known.
    pub(super) fn validate_events(&self, source: &str) -> Result<()> {
        let err = |field: String, msg: String| Err(Error::scenario(source, field, msg));
        if self.events.len() > MAX_EVENTS {
            return Err(Error::limit(
                source,
                "event",
                format!(
                    "at most {MAX_EVENTS} events are supported, got {}",
                    self.events.len()
                ),
            ));
        }
        let m = &self.map;
        let o = m.origin();
        let (x1, y1) = (
            o[0] + i64::from(m.cells[0]) - 1,
            o[1] + i64::from(m.cells[1]) - 1,
        );
        let extent = format!("x from {} to {x1}, y from {} to {y1}", o[0], o[1]);
        let target = self.target_point();
        // for each radar of the `[[radar]]` list, the event that removes it
        let mut removed_by: Vec<Option<usize>> = vec![None; self.radars.len()];
        for (i, e) in self.events.iter().enumerate() {
            let at = &format!("event[{i}]");
            match (e.at_km, e.at_s) {
                (Some(_), Some(_)) | (None, None) => {
                    return err(
                        at.clone(),
                        "give exactly one of at_km (distance flown, km) and at_s (seconds from \
                         the start)"
                            .to_string(),
                    );
                }
                (Some(_), None) if !self.members.is_empty() => {
                    return err(
                        format!("{at}.at_km"),
                        "in a fleet an event happens at a time: give at_s (seconds from the \
                         fleet's start)"
                            .to_string(),
                    );
                }
                (Some(km), None) if !(km.is_finite() && (0.0..=MAX_EVENT_KM).contains(&km)) => {
                    return err(
                        format!("{at}.at_km"),
                        format!(
                            "must be a distance flown from 0 to {} km, got {}",
                            num(MAX_EVENT_KM),
                            num(km)
                        ),
                    );
                }
                (None, Some(t)) if !(t.is_finite() && (0.0..=MAX_EVENT_S).contains(&t)) => {
                    return err(
                        format!("{at}.at_s"),
                        format!(
                            "must be a time from 0 to {} s from the start, got {}",
                            num(MAX_EVENT_S),
                            num(t)
                        ),
                    );
                }
                _ => {}
            }
            let given = [
                e.radar.is_some(),
                e.remove_radar.is_some(),
                e.no_fly.is_some(),
            ];
            if given.iter().filter(|&&g| g).count() != 1 {
                return err(
                    at.clone(),
                    "give exactly one of radar, remove_radar and no_fly".to_string(),
                );
            }
            match e.change() {
                Change::Radar(r) => {
                    let c = Point::new(r.center[0], r.center[1]);
                    if !m.contains_point(c) {
                        return err(
                            format!("{at}.radar.center"),
                            format!("must lie on the map ({extent}), got {}", pair(r.center)),
                        );
                    }
                    let (lo, hi) = super::RADIUS_RANGE;
                    if !(r.radius.is_finite() && (lo..=hi).contains(&r.radius)) {
                        return err(
                            format!("{at}.radar.radius"),
                            format!(
                                "must be from {} to {} cells, got {}",
                                num(lo),
                                num(hi),
                                num(r.radius)
                            ),
                        );
                    }
                    if let Some(h) = r.height_m {
                        let (lo, hi) = super::validate_3d::RADAR_HEIGHT_RANGE_M;
                        if self.terrain.is_none() {
                            return err(
                                format!("{at}.radar.height_m"),
                                "takes effect only over terrain (a pop-up's antenna height, for \
                                 its line of sight); add a [terrain] table or remove the key"
                                    .to_string(),
                            );
                        }
                        if !(lo..=hi).contains(&h) {
                            return err(
                                format!("{at}.radar.height_m"),
                                format!(
                                    "must be from {} to {} m above the ground, got {}",
                                    num(lo),
                                    num(hi),
                                    num(h)
                                ),
                            );
                        }
                    }
                    if target.dist2(c) < r.radius * r.radius {
                        return err(
                            format!("{at}.radar"),
                            format!(
                                "its radar area covers the target [{}, {}]: no route could end there",
                                self.target[0], self.target[1]
                            ),
                        );
                    }
                }
                Change::RemoveRadar(k) => {
                    if k >= self.radars.len() {
                        let message = match self.radars.len() {
                            0 => format!("there is no radar {k}: the scenario has none"),
                            n => format!(
                                "there is no radar {k}: the scenario has {n}, numbered 0 to {}",
                                n - 1
                            ),
                        };
                        return err(format!("{at}.remove_radar"), message);
                    }
                    if let Some(j) = removed_by[k] {
                        return err(
                            format!("{at}.remove_radar"),
                            format!(
                                "radar {k} is already removed by event[{j}]; each radar of the \
                                 [[radar]] list may be removed once"
                            ),
                        );
                    }
                    removed_by[k] = Some(i);
                }
                Change::NoFly(z) => {
                    let field = format!("{at}.no_fly.polygon");
                    if z.polygon.len() < 3 || z.polygon.len() > super::MAX_POLYGON_VERTICES {
                        return err(
                            field,
                            format!(
                                "a polygon needs from 3 to {} vertices, got {}",
                                super::MAX_POLYGON_VERTICES,
                                z.polygon.len()
                            ),
                        );
                    }
                    if let Some(v) = z
                        .polygon
                        .iter()
                        .find(|v| !m.contains_point(Point::new(v[0], v[1])))
                    {
                        return err(
                            field,
                            format!("vertices must lie on the map ({extent}), got {}", pair(*v)),
                        );
                    }
                    // a zone that pops up mid-flight is held to the loader's rule: simple
                    if let Some(fault) = crate::ring::ring_fault(&z.points()) {
                        return err(field, fault.to_string());
                    }
                    if geom::point_in_polygon(target, &z.points()) {
                        return err(
                            field,
                            format!(
                                "the zone covers the target [{}, {}]: no route could end there",
                                self.target[0], self.target[1]
                            ),
                        );
                    }
                }
            }
        }
        Ok(())
    }

    /// Refuses an event that would happen after the flight ends: beyond `route_km`, the length
    /// of the route planned before take-off (an event at `at_s`, at the distance the UAV flies
    /// by then at its speed).
    pub fn check_event_distances(&self, route_km: f64, source: &str) -> Result<()> {
        let speed = self.uav.speed_kmh;
        match self.events.iter().position(|e| e.km_at(speed) > route_km) {
            Some(i) => {
                let e = &self.events[i];
                let (key, message) = match e.at_s {
                    Some(t) if e.at_km.is_none() => (
                        "at_s",
                        format!(
                            "must be within the flight of the route planned before take-off (0 \
                             to {:.3} s at {} km/h), got {}",
                            route_km / speed * 3600.0,
                            num(speed),
                            num(t)
                        ),
                    ),
                    _ => (
                        "at_km",
                        format!(
                            "must be within the route planned before take-off (0 to {:.3} km), \
                             got {}",
                            route_km,
                            num(e.km_at(speed))
                        ),
                    ),
                };
                Err(Error::scenario(
                    source,
                    format!("event[{i}].{key}"),
                    message,
                ))
            }
            None => Ok(()),
        }
    }
}
