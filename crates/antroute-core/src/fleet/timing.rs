//! Time along a route: where a member is (positions in km), when it is there (a constant speed
//! from its departure), and the retiming that slows members, each within `[min_speed_kmh,
//! speed_kmh]`, so that every member arrives within the fleet's arrival window.
//!
//! Conventions (every fleet module keeps them): a waypoint of cell coordinates `(x, y)` is at
//! `(x * cell_km, y * cell_km, z)` km, with `z` its altitude over `[terrain]` in km and 0 on the
//! flat map (every member at the cruise altitude, so separation is horizontal there). A member
//! leaves its start at `departure_s` and flies its polyline at a constant speed, straight 3D legs
//! between waypoints with the altitude linear along a leg; it is in the air from its departure
//! to its arrival at its target.

use crate::geom::Point;
use crate::planner::PlanResult;

/// The waypoints (cells) of a route as points in km: `x * cell_km`, `y * cell_km`, and the
/// altitude in km when the route has altitudes (over terrain), else 0.
///
/// ```
/// use antroute_core::{fleet::timing::positions_km, geom::Point};
/// let cells = [Point::new(1.0, 2.0), Point::new(3.0, 4.0)];
/// let km = positions_km(&cells, Some(&[1000.0, 1500.0]), 0.5);
/// assert_eq!(km, vec![[0.5, 1.0, 1.0], [1.5, 2.0, 1.5]]);
/// assert_eq!(positions_km(&cells, None, 0.5)[1], [1.5, 2.0, 0.0]);
/// ```
pub fn positions_km(
    waypoints: &[Point],
    altitudes_m: Option<&[f64]>,
    cell_km: f64,
) -> Vec<[f64; 3]> {
    debug_assert!(altitudes_m.is_none_or(|a| a.len() == waypoints.len()));
    waypoints
        .iter()
        .enumerate()
        .map(|(k, p)| {
            let z = altitudes_m.map_or(0.0, |a| a[k] / 1000.0);
            [p.x * cell_km, p.y * cell_km, z]
        })
        .collect()
}

/// A plan's route as points in km: its waypoints (cells) on its scenario's grid, with its
/// altitudes when it was planned in 3D (see [`positions_km`]).
pub fn result_positions_km(result: &PlanResult) -> Vec<[f64; 3]> {
    let waypoints: Vec<Point> = result
        .waypoints
        .iter()
        .map(|&[x, y]| Point::new(x, y))
        .collect();
    positions_km(
        &waypoints,
        result.altitudes_m.as_deref(),
        result.scenario_definition.map.cell_km,
    )
}

/// The straight-line distance between two points, km.
pub use crate::geom::distance_3d as distance_km;

/// The distance flown from the first point to each point, km (0 at the first).
use crate::geom::flown_3d as flown_km;

/// The 3D length of a polyline, km: the distance [`times_s`] times.
pub fn length_km(points_km: &[[f64; 3]]) -> f64 {
    flown_km(points_km).last().copied().unwrap_or(0.0)
}

/// The time at each point of a polyline flown at `speed_kmh` from `departure_s`: the departure
/// plus the 3D distance flown so far over the speed.
///
/// ```
/// use antroute_core::fleet::timing::times_s;
/// // 5 km then 12 km at 3600 km/h (1 km/s), leaving at 10 s
/// let points = [[0.0, 0.0, 0.0], [3.0, 4.0, 0.0], [3.0, 4.0, 12.0]];
/// assert_eq!(times_s(&points, 3600.0, 10.0), vec![10.0, 15.0, 27.0]);
/// ```
pub fn times_s(points_km: &[[f64; 3]], speed_kmh: f64, departure_s: f64) -> Vec<f64> {
    flown_km(points_km)
        .into_iter()
        .map(|km| departure_s + km * 3600.0 / speed_kmh)
        .collect()
}

/// What retiming knows of a member: when it leaves, how far it flies, and the speeds it may fly
/// at (`min_speed_kmh <= speed_kmh`; equal when it may not be slowed).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pace {
    pub departure_s: f64,
    pub length_km: f64,
    pub speed_kmh: f64,
    pub min_speed_kmh: f64,
}

impl Pace {
    /// The arrival at full speed, s.
    fn earliest_s(&self) -> f64 {
        self.departure_s + self.length_km * 3600.0 / self.speed_kmh
    }

    /// The arrival at the least speed, s.
    fn latest_s(&self) -> f64 {
        self.departure_s + self.length_km * 3600.0 / self.min_speed_kmh.min(self.speed_kmh)
    }
}

/// The speeds retiming chose: one per member, and the arrivals they give.
#[derive(Debug, Clone, PartialEq)]
pub struct Retimed {
    pub speeds_kmh: Vec<f64>,
    pub arrivals_s: Vec<f64>,
}

/// No speeds within the members' ranges meet the window: the spread of arrivals is at least the
/// window plus `by_s` (the last arrival at full speed minus the first at the least speed).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WindowMissed {
    pub by_s: f64,
}

impl std::fmt::Display for WindowMissed {
    /// The warning a plan gives: the window is `by_s` too narrow for the members' speeds.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "fleet.arrival_window_s cannot be met by slowing members down to \
             fleet.min_speed_kmh: the arrivals spread at least {} s more than the window",
            crate::error::num(self.by_s)
        )
    }
}

/// The speeds, each within its member's `[min_speed_kmh, speed_kmh]`, that put every arrival
/// within `arrival_window_s` of the first, with the members as fast as allowed: the last member
/// at full speed arrives when it must (the earliest the fleet can arrive), and only a member
/// that would arrive more than the window before it is slowed, to arrive exactly the window
/// before it. `Err` when no speeds do, saying by how much the window is missed.
///
/// A member may arrive anywhere in `[earliest_i, latest_i]` (full and least speed); the
/// arrivals fit a window `[T, T + W]` if and only if `max earliest - W <= min latest`, and the
/// earliest fleet arrival takes `T = max earliest - W`.
///
/// ```
/// use antroute_core::fleet::timing::{Pace, retime};
/// // 100 km and 50 km at 600 km/h arrive at 600 s and 300 s; a 60 s window slows the second
/// // to arrive at 540 s: 50 km in 540 s is 333.3 km/h
/// let pace = |length_km| Pace { departure_s: 0.0, length_km, speed_kmh: 600.0, min_speed_kmh: 300.0 };
/// let r = retime(&[pace(100.0), pace(50.0)], 60.0).unwrap();
/// assert_eq!(r.arrivals_s, vec![600.0, 540.0]);
/// assert!((r.speeds_kmh[1] - 50.0 * 3600.0 / 540.0).abs() < 1e-9);
/// ```
pub fn retime(members: &[Pace], arrival_window_s: f64) -> Result<Retimed, WindowMissed> {
    let last = members
        .iter()
        .map(Pace::earliest_s)
        .fold(f64::NEG_INFINITY, f64::max);
    let first_latest = members
        .iter()
        .map(Pace::latest_s)
        .fold(f64::INFINITY, f64::min);
    let first = last - arrival_window_s;
    if first > first_latest {
        return Err(WindowMissed {
            by_s: first - first_latest,
        });
    }
    let (speeds_kmh, arrivals_s) = members
        .iter()
        .map(|m| {
            let earliest = m.earliest_s();
            if earliest >= first || m.length_km == 0.0 {
                (m.speed_kmh, earliest)
            } else {
                let speed = m.length_km * 3600.0 / (first - m.departure_s);
                (
                    speed.clamp(m.min_speed_kmh.min(m.speed_kmh), m.speed_kmh),
                    first,
                )
            }
        })
        .unzip();
    Ok(Retimed {
        speeds_kmh,
        arrivals_s,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pace(departure_s: f64, length_km: f64, speed_kmh: f64, min_speed_kmh: f64) -> Pace {
        Pace {
            departure_s,
            length_km,
            speed_kmh,
            min_speed_kmh,
        }
    }

    #[test]
    fn times_are_the_departure_plus_the_3d_distance_over_the_speed() {
        // a 3-4-5 leg, then a climb of 1.2 km and a 0.5 km leg at 360 km/h (0.1 km/s)
        let points = [
            [0.0, 0.0, 0.1],
            [3.0, 4.0, 0.1],
            [3.0, 4.0, 1.3],
            [3.3, 4.4, 1.3],
        ];
        let t = times_s(&points, 360.0, 100.0);
        let want = [100.0, 150.0, 162.0, 167.0];
        for (got, want) in t.iter().zip(want) {
            assert!((got - want).abs() < 1e-9, "{t:?}");
        }
        assert!((length_km(&points) - 6.7).abs() < 1e-12);
        assert_eq!(times_s(&points[..1], 360.0, 7.0), vec![7.0]);
    }

    #[test]
    fn a_route_over_terrain_climbs_in_km() {
        let cells = [Point::new(-2.0, 0.0), Point::new(2.0, 3.0)];
        let km = positions_km(&cells, Some(&[300.0, 700.0]), 2.0);
        assert_eq!(km, vec![[-4.0, 0.0, 0.3], [4.0, 6.0, 0.7]]);
        // 10 km across and 0.4 km up
        assert!((length_km(&km) - (100.0f64 + 0.16).sqrt()).abs() < 1e-12);
    }

    #[test]
    fn arrivals_within_the_window_are_not_retimed() {
        // 600 s and 300 s at full speed: a 300 s window holds them
        let members = [
            pace(0.0, 100.0, 600.0, 300.0),
            pace(0.0, 50.0, 600.0, 300.0),
        ];
        let r = retime(&members, 300.0).unwrap();
        assert_eq!(r.speeds_kmh, vec![600.0, 600.0]);
        assert_eq!(r.arrivals_s, vec![600.0, 300.0]);
    }

    #[test]
    fn an_early_member_is_slowed_to_arrive_the_window_before_the_last() {
        // the second member departs at 120 s: 30 km at 720 km/h arrives at 270 s, the first at
        // 100 km / 400 km/h = 900 s. A 0 s window: the second arrives at 900 s too, flying 30 km
        // in 780 s (138.46 km/h, above its 100 km/h minimum)
        let members = [
            pace(0.0, 100.0, 400.0, 100.0),
            pace(120.0, 30.0, 720.0, 100.0),
        ];
        let r = retime(&members, 0.0).unwrap();
        assert_eq!(r.speeds_kmh[0], 400.0);
        assert!((r.speeds_kmh[1] - 30.0 * 3600.0 / 780.0).abs() < 1e-9);
        assert_eq!(r.arrivals_s, vec![900.0, 900.0]);
        // and the times it is flown at put it there
        let points = [[0.0, 0.0, 0.0], [30.0, 0.0, 0.0]];
        let t = times_s(&points, r.speeds_kmh[1], 120.0);
        assert!((t[1] - 900.0).abs() < 1e-9);
    }

    #[test]
    fn a_window_no_speed_can_meet_says_by_how_much_it_is_missed() {
        // 50 km at no less than 400 km/h arrives by 450 s at the latest; the other member at
        // 600 s at the earliest: a 60 s window is missed by 600 - 60 - 450 = 90 s
        let members = [
            pace(0.0, 100.0, 600.0, 400.0),
            pace(0.0, 50.0, 600.0, 400.0),
        ];
        assert_eq!(retime(&members, 60.0), Err(WindowMissed { by_s: 90.0 }));
        // a window of 150 s is met exactly: the second member at its least speed
        let r = retime(&members, 150.0).unwrap();
        assert_eq!(r.speeds_kmh, vec![600.0, 400.0]);
        assert_eq!(r.arrivals_s, vec![600.0, 450.0]);
        // without a least speed below its speed a member cannot be slowed at all
        let fixed = [
            pace(0.0, 100.0, 600.0, 600.0),
            pace(0.0, 50.0, 600.0, 600.0),
        ];
        assert_eq!(retime(&fixed, 200.0), Err(WindowMissed { by_s: 100.0 }));
    }

    #[test]
    fn no_member_and_one_member_need_no_retiming() {
        assert_eq!(
            retime(&[], 0.0),
            Ok(Retimed {
                speeds_kmh: vec![],
                arrivals_s: vec![]
            })
        );
        let r = retime(&[pace(5.0, 36.0, 360.0, 100.0)], 0.0).unwrap();
        assert_eq!((r.speeds_kmh, r.arrivals_s), (vec![360.0], vec![365.0]));
    }
}
