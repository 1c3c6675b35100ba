//! The record of a flight: what became of each event (`EventRecord`, its `EventStatus`) and the
//! flight's whole record as the JSON `flight` object (`FlightReport`).

use crate::scenario::{Change, Event};
use serde::Serialize;

/// What became of an event.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum EventStatus {
    /// A feasible new route from the commit state.
    Replanned,
    /// No feasible continuation: the UAV took the least exposure one.
    Unavoidable,
    /// The commit point is the target: nothing left to replan.
    AtTarget,
    /// The UAV arrived before it learned of the event.
    NeverKnown,
    /// A fleet's member: the change does not touch its remaining route (nor come within the
    /// separation of it): its world took the change, its route is kept, not replanned.
    Kept,
    /// The flight's time limit had passed (or ran out in this replan, with nothing found): not
    /// replanned, the UAV flew on along the route it had.
    TimeLimit,
}

/// One event of the flight as it happened.
#[derive(Debug, Clone, Serialize)]
pub struct EventRecord {
    /// Its place among the flight's events (the scenario's, then those added).
    pub index: usize,
    /// `radar`, `remove_radar` or `no_fly`.
    pub kind: &'static str,
    pub event: Event,
    pub at_km: f64,
    /// Distance flown when the UAV learned of it (None: never).
    pub known_at_km: Option<f64>,
    pub status: EventStatus,
    /// Where the UAV was then, cells, and its heading, deg.
    pub position: Option<[f64; 2]>,
    pub heading_deg: Option<f64>,
    /// Over terrain: the UAV's altitude then, m AMSL.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub altitude_m: Option<f64>,
    /// Engine time from the event to the committed new route (the world's update, and where no
    /// feasible route was left the search of least exposure, included), ms.
    pub replan_ms: Option<f64>,
    /// The replan took longer than the reaction time: a real UAV would have flown past the
    /// commit point (the simulation still switches there, so that it is deterministic).
    pub late: bool,
    pub commit_at_km: Option<f64>,
    pub commit_point: Option<[f64; 2]>,
    pub commit_heading_deg: Option<f64>,
    /// Over terrain: the altitude at the commit point, m AMSL (the new route starts there).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub commit_altitude_m: Option<f64>,
    /// The route from the commit point to the target before and after the replan, cells.
    pub route_before: Vec<[f64; 2]>,
    pub route_after: Vec<[f64; 2]>,
    /// Over terrain: the altitudes of those routes' points, m AMSL.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub route_before_altitudes_m: Vec<f64>,
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub route_after_altitudes_m: Vec<f64>,
    /// Lengths of those, km (over terrain, 3D lengths).
    pub before_km: Option<f64>,
    pub after_km: Option<f64>,
    /// The colony's iterations in the replan.
    pub iterations: Option<usize>,
    /// With `certify`: the optimum from the same commit state, km (over terrain the 3D
    /// lattice's, a 3D length), and after / optimum - 1.
    pub optimal_km: Option<f64>,
    pub gap_to_optimal: Option<f64>,
    /// The colony's best length so far after each iteration of the replan, cells (before its
    /// local improvement); not in the JSON.
    #[serde(skip)]
    pub convergence: Vec<Option<f64>>,
    /// A fleet's member: no route from the commit state keeps the separation from the others, so
    /// it took its own best (the replanner's, or the one of least exposure); the fleet's
    /// separation figures say by how much. Only in the JSON when true.
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub unseparated: bool,
    /// The world update (and replan) that took it in, counted from 0: the events learned of at
    /// the same moment share it, and its commit point, routes and replan figures.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub update: Option<usize>,
}

/// The flight's record, as the JSON `flight` object.
#[derive(Debug, Clone, Serialize)]
pub struct FlightReport {
    pub scenario: String,
    pub planner: &'static str,
    pub seed: u64,
    /// `arrived`, `unavoidable` (arrived, through a radar area at least once), `time_limit`
    /// (arrived, but at least one event was not replanned: the flight's time limit had passed)
    /// or `in_flight`.
    pub status: &'static str,
    pub flown_waypoints: Vec<[f64; 2]>,
    pub flown_waypoints_km: Vec<[f64; 2]>,
    /// Over terrain: the altitude of each flown waypoint, m AMSL, and its height above the
    /// ground, m; the lowest height above ground over the flown path's samples, m; and the
    /// flown path's 3D length, km (the 3D checker's measures).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub flown_altitudes_m: Option<Vec<f64>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub flown_agl_m: Option<Vec<f64>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub min_agl_m: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub flown_length_3d_km: Option<f64>,
    /// Distance flown along the ground track, km.
    pub flown_length_km: f64,
    /// The route planned before take-off, km.
    pub planned_length_km: f64,
    /// The whole route (flown and still to fly), cells.
    pub route: Vec<[f64; 2]>,
    /// Over terrain: the altitude of each point of `route`, m AMSL.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub route_altitudes_m: Option<Vec<f64>>,
    /// The flown path keeps every constraint against every threat from the moment it was known.
    pub feasible: bool,
    pub violations: Vec<String>,
    pub reaction_s: f64,
    pub sensor_range_km: Option<f64>,
    /// The most engine time the flight could take (the plan before take-off and every event's
    /// update and replan), s.
    pub flight_time_limit_s: f64,
    pub events: Vec<EventRecord>,
}

impl EventRecord {
    /// The record of an event the UAV never learned of (it arrived first).
    pub(super) fn unknown(index: usize, event: Event, at_km: f64) -> Self {
        EventRecord {
            index,
            kind: kind_of(&event),
            at_km,
            known_at_km: None,
            status: EventStatus::NeverKnown,
            position: None,
            heading_deg: None,
            altitude_m: None,
            replan_ms: None,
            late: false,
            commit_at_km: None,
            commit_point: None,
            commit_heading_deg: None,
            commit_altitude_m: None,
            route_before: Vec::new(),
            route_after: Vec::new(),
            route_before_altitudes_m: Vec::new(),
            route_after_altitudes_m: Vec::new(),
            before_km: None,
            after_km: None,
            iterations: None,
            optimal_km: None,
            gap_to_optimal: None,
            convergence: Vec::new(),
            unseparated: false,
            update: None,
            event,
        }
    }
}

/// An event's kind as the record spells it.
pub(super) fn kind_of(event: &Event) -> &'static str {
    match event.change() {
        Change::Radar(_) => "radar",
        Change::RemoveRadar(_) => "remove_radar",
        Change::NoFly(_) => "no_fly",
    }
}
