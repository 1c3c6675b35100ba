//! A fleet's flight record (`{fleet, members}` in the JSON): every member's flight report as a
//! one-UAV flight's, with its name and clock, and the fleet's figures of the flown paths from
//! the fleet checker (`fleet::check`); and the fleet flight's estimate of its work.

use super::FleetFlight;
use crate::error::{Error, Result, num};
use crate::fleet::result::Closest;
use crate::fleet::{Member, check, timing};
use crate::flight::{FlightOptions, FlightReport, Replanner, STATES_PER_S};
use crate::geom::Point;
use crate::planner::graph::Graph;
use crate::scenario::{Event, Scenario};
use serde::Serialize;

/// What became of one of the fleet's events.
#[derive(Debug, Clone, Serialize)]
pub struct FleetEventRecord {
    /// Its place among the fleet's events (the scenario's, then those added).
    pub index: usize,
    pub event: Event,
    /// When the fleet learned of it, s from its start (None: every member arrived first).
    pub known_at_s: Option<f64>,
    /// The members it touched, replanned (prioritised replanning, in member order).
    pub replanned: Vec<String>,
    /// The members it did not touch: their worlds took it, their routes are kept.
    pub kept: Vec<String>,
    /// The replanned members that found no route keeping the separation (they took their own
    /// best: see the fleet's separation figures).
    pub unseparated: Vec<String>,
}

impl FleetEventRecord {
    /// The record of the first of `batch` (their events `events`) known at `t_s`: the events
    /// known at one moment are taken together, and share it.
    pub(super) fn known(batch: &[usize], events: &[Event], t_s: f64) -> FleetEventRecord {
        FleetEventRecord {
            index: batch[0],
            event: events[0].clone(),
            known_at_s: Some(t_s),
            replanned: Vec::new(),
            kept: Vec::new(),
            unseparated: Vec::new(),
        }
    }

    pub(super) fn unknown(index: usize, event: Event) -> FleetEventRecord {
        FleetEventRecord {
            index,
            event,
            known_at_s: None,
            replanned: Vec::new(),
            kept: Vec::new(),
            unseparated: Vec::new(),
        }
    }
}

/// One member's flight.
#[derive(Debug, Clone, Serialize)]
pub struct MemberFlight {
    pub name: String,
    /// When it left its start, s from the fleet's start, and the speed it is timed at, km/h.
    pub departure_s: f64,
    pub speed_kmh: f64,
    /// The time at each flown vertex (`flown_waypoints`), s from the fleet's start.
    pub time_s: Vec<f64>,
    /// The time of each of its replans, ms.
    pub replans_ms: Vec<f64>,
    /// Today's flight report of it.
    #[serde(flatten)]
    pub flight: FlightReport,
}

/// The fleet's figures of its flight.
#[derive(Debug, Clone, Serialize)]
pub struct FleetFigures {
    pub scenario: String,
    /// The fleet planner of the plan before take-off (a fleet of one: its replanner).
    pub planner: String,
    pub seed: u64,
    /// `arrived`, `unavoidable` (some member flew through a radar area), `time_limit` (some
    /// event was not replanned: the time limit had passed) or `in_flight`.
    pub status: &'static str,
    /// Every member's flown path keeps every constraint, every member arrived, and no two came
    /// closer than `separation_km`.
    pub feasible: bool,
    pub separation_km: f64,
    pub arrival_window_s: Option<f64>,
    /// The fleet's plan's cost before take-off, km.
    pub planned_cost_km: Option<f64>,
    /// The fleet checker's figures of the FLOWN paths at their flown times.
    pub min_separation_km: Option<f64>,
    pub closest: Option<Closest>,
    pub separation_violations: usize,
    pub arrival_spread_s: Option<f64>,
    pub arrival_violations: usize,
    /// Every member's replans: how many, and their median and longest time, ms.
    pub replans: usize,
    pub replan_median_ms: Option<f64>,
    pub replan_max_ms: Option<f64>,
    /// The engine time of the whole flight (plan and replans), s.
    pub engine_time_s: f64,
    pub events: Vec<FleetEventRecord>,
    pub warnings: Vec<String>,
}

/// The fleet's flight record.
#[derive(Debug, Clone, Serialize)]
pub struct FleetFlightReport {
    pub fleet: FleetFigures,
    pub members: Vec<MemberFlight>,
}

pub(super) fn report(f: &FleetFlight) -> Result<FleetFlightReport> {
    let cell_km = f.scenario.map.cell_km;
    let mut members = Vec::with_capacity(f.flights.len());
    for (k, flight) in f.flights.iter().enumerate() {
        let r = flight.report();
        let flown: Vec<Point> = r
            .flown_waypoints
            .iter()
            .map(|&[x, y]| Point::new(x, y))
            .collect();
        let points = timing::positions_km(&flown, r.flown_altitudes_m.as_deref(), cell_km);
        members.push(MemberFlight {
            name: f.members[k].name.clone(),
            departure_s: f.departures[k],
            speed_kmh: f.members[k].speed_kmh,
            time_s: timing::times_s(&points, f.members[k].speed_kmh, f.departures[k]),
            replans_ms: f.replans_ms[k].clone(),
            flight: r,
        });
    }
    let points: Vec<Vec<[f64; 3]>> = members
        .iter()
        .map(|m| {
            let flown: Vec<Point> = m
                .flight
                .flown_waypoints
                .iter()
                .map(|&[x, y]| Point::new(x, y))
                .collect();
            timing::positions_km(&flown, m.flight.flown_altitudes_m.as_deref(), cell_km)
        })
        .collect();
    let routes: Vec<check::TimedRoute> = members
        .iter()
        .zip(&points)
        .map(|(m, p)| check::TimedRoute {
            name: &m.name,
            points_km: p,
            times_s: &m.time_s,
        })
        .collect();
    let arrived = f.arrived();
    let c = check::check(
        &routes,
        f.spec.separation_km,
        f.spec.arrival_window_s.filter(|_| arrived),
    )?;
    let closest = c.at.as_ref().map(|at| Closest {
        members: at.members.map(|k| members[k].name.clone()),
        time_s: at.time_s,
        points: [0, 1].map(|k| [at.points_km[k][0] / cell_km, at.points_km[k][1] / cell_km]),
        altitudes_m: f
            .scenario
            .terrain
            .as_ref()
            .map(|_| [at.points_km[0][2] * 1e3, at.points_km[1][2] * 1e3]),
        distance_km: at.distance_km,
    });
    let mut all_ms: Vec<f64> = f.replans_ms.iter().flatten().copied().collect();
    all_ms.sort_by(f64::total_cmp);
    let status = |s: &str| members.iter().any(|m| m.flight.status == s);
    let mut warnings = f.warnings.clone();
    if arrived && c.arrival_violations > 0 {
        warnings.push(format!(
            "the flown arrivals spread over {:.1} s, beyond the arrival window of {} s: {} \
             member(s) late (the replans lengthened their routes; a fleet's flight does not \
             retime in the air)",
            c.arrival_spread_s,
            num(f.spec.arrival_window_s.unwrap_or(0.0)),
            c.arrival_violations
        ));
    }
    let fleet = FleetFigures {
        scenario: f.scenario.name.clone(),
        planner: f.planner.clone(),
        seed: f.options.seed,
        status: if !arrived {
            "in_flight"
        } else if status("unavoidable") {
            "unavoidable"
        } else if status("time_limit") {
            "time_limit"
        } else {
            "arrived"
        },
        feasible: arrived
            && members.iter().all(|m| m.flight.feasible)
            && c.separation_violations == 0,
        separation_km: f.spec.separation_km,
        arrival_window_s: f.spec.arrival_window_s,
        planned_cost_km: f.planned_cost_km,
        min_separation_km: c.min_separation_km,
        closest,
        separation_violations: c.separation_violations,
        arrival_spread_s: arrived.then_some(c.arrival_spread_s),
        arrival_violations: c.arrival_violations,
        replans: all_ms.len(),
        replan_median_ms: (!all_ms.is_empty()).then(|| all_ms[all_ms.len() / 2]),
        replan_max_ms: all_ms.last().copied(),
        engine_time_s: f.spent_s,
        events: f.records.clone(),
        warnings,
    };
    Ok(FleetFlightReport { fleet, members })
}

/// Refuses, before anything runs, a fleet's flight whose estimated work would take longer than
/// its time limit (at `flight::STATES_PER_S`): every member's plan before take-off and, for each
/// moment an event may be known (`flight::most_replans`), a replan of every member; names
/// `event`, as a one-UAV flight's estimate does.
pub(super) fn check_estimate(
    scenario: &Scenario,
    members: &[Member],
    options: &FlightOptions,
) -> Result<()> {
    check_events(scenario, members, options, &scenario.events)
}

pub(super) fn check_events(
    scenario: &Scenario,
    members: &[Member],
    options: &FlightOptions,
    events: &[Event],
) -> Result<()> {
    let replans = crate::flight::most_replans(events, options.sensor_range_km.is_some());
    let mut states = 0.0;
    for m in members {
        let graph = Graph::of(m.world.scenario())?;
        states += crate::flight::plan_states(&m.world, graph.setup(), &Replanner::Optimal, true)?
            * (1 + replans) as f64;
    }
    let seconds = states / STATES_PER_S;
    if seconds <= options.flight_time_limit_s {
        return Ok(());
    }
    Err(Error::limit(
        &scenario.name,
        "event",
        format!(
            "the fleet's plan before take-off and up to {replans} replans of each of its {} \
             members (one per moment an event is known) would search about {states:.2e} \
             lattice states, about {seconds:.1} s at {} states a second, over the flight's time \
             limit of {} s; give fewer events at distinct at_s (events at the same at_s are one \
             replan), or a longer flight_time_limit_s",
            members.len(),
            num(STATES_PER_S),
            num(options.flight_time_limit_s),
        ),
    ))
}
