//! A flight's bound on its work: a time limit on the engine time of the whole flight (the plan
//! before take-off and every replan), and an estimate of that work checked against it before
//! anything runs, so that a flight that could not finish in its limit is refused at once.
//!
//! The estimate counts lattice states: the exact search may visit every state of the lattice
//! (cells x headings, over terrain x layers); the colony finds its move weights over every state
//! and walks `ants` x `iterations` ants of about `cols + rows` moves each. A flight replans once
//! per moment at which events are known (events at the same `at_km` are one replan), at most
//! once per event. The states are turned into seconds at `STATES_PER_S`, a rate this machine's
//! replans beat (the 3D exact search on `terrain-ridge`: 7.9 million states a second on one
//! core; the 2D one on `paper-four-threats` several times that), so that what is refused would
//! not have finished in its limit on a machine like it.
//!
//! Once the engine time passes the limit, the flight stops replanning: a replan under way ends
//! (the colony keeps the best route it found; an exact search stopped gives nothing), the UAV
//! flies on along the route it has, and each event learned of from then on says `time_limit`.
//! The check of the flown path still measures it against every threat known.

use super::replan::Replanner;
use crate::error::{Error, Result, num};
use crate::scenario::{Event, Scenario};
use crate::space3d::{Layers, Setup3d};
use crate::world::World;
use std::time::{Duration, Instant};

/// A flight's time limit when none is given, s: ten minutes of engine time.
pub const DEFAULT_TIME_LIMIT_S: f64 = 600.0;

/// The longest time limit a flight may have, s (as a plan's `time_limit_s`).
pub const MAX_TIME_LIMIT_S: f64 = 1e6;

/// The search rate the estimate assumes, lattice states a second.
pub const STATES_PER_S: f64 = 5e6;

/// Refuses a time limit that is not a positive number of seconds up to `MAX_TIME_LIMIT_S`.
pub(super) fn check_time_limit(t: f64) -> Result<()> {
    if t.is_finite() && t > 0.0 && t <= MAX_TIME_LIMIT_S {
        return Ok(());
    }
    Err(Error::parameter(
        "flight_time_limit_s",
        format!(
            "must be a positive number of seconds up to {}, got {}",
            num(MAX_TIME_LIMIT_S),
            num(t)
        ),
    ))
}

/// The most replans `events` may cause: one per distinct `at_km` (the events known at the same
/// moment are one replan); with a sensor range, a pop-up radar is known when the UAV comes
/// within range of it, so each counts as its own.
pub(crate) fn most_replans(events: &[Event], sensor_range: bool) -> usize {
    // the moment, as given (`at_km` or `at_s`): events at the same one are one replan
    let (own, shared): (Vec<&Event>, Vec<&Event>) = events
        .iter()
        .partition(|e| sensor_range && e.radar.is_some());
    let mut at: Vec<(bool, f64)> = shared
        .iter()
        .map(|e| (e.at_km.is_some(), e.km_at(3600.0)))
        .collect();
    at.sort_by(|a, b| a.0.cmp(&b.0).then(a.1.total_cmp(&b.1)));
    at.dedup();
    at.len() + own.len()
}

/// The lattice states one plan of `replanner` may search on `world` (over terrain, `setup`'s
/// 3D lattice): the plan before take-off (`first`, the colony's full iterations) or a replan.
pub(crate) fn plan_states(
    world: &World,
    setup: Option<&Setup3d>,
    replanner: &Replanner,
    first: bool,
) -> Result<f64> {
    let scenario = world.scenario();
    let lattice = world.lattice();
    let layers = match setup {
        Some(s) => Layers::of(&scenario.name, &s.terrain, &s.params)?.count,
        None => 1,
    };
    let states = lattice.cell_count() as f64 * lattice.dirs.len() as f64 * layers as f64;
    Ok(match replanner {
        Replanner::Optimal => states,
        Replanner::Colony {
            params,
            replan_iterations,
            ..
        } => {
            let iterations = if first {
                params.iterations
            } else {
                *replan_iterations
            };
            let moves = (lattice.cols + lattice.rows) as f64;
            states + params.ants as f64 * iterations as f64 * moves
        }
    })
}

/// Refuses, before anything runs, a flight whose estimated work (the plan before take-off and
/// the most replans its `events` may cause) would take longer than its time limit at
/// `STATES_PER_S`; names `event` (the scenario's list).
pub(super) fn check_estimate(
    scenario: &Scenario,
    world: &World,
    setup: Option<&Setup3d>,
    replanner: &Replanner,
    events: &[Event],
    sensor_range: bool,
    flight_time_limit_s: f64,
) -> Result<()> {
    let replans = most_replans(events, sensor_range);
    let first = plan_states(world, setup, replanner, true)?;
    let each = plan_states(world, setup, replanner, false)?;
    let states = first + replans as f64 * each;
    let seconds = states / STATES_PER_S;
    if seconds <= flight_time_limit_s {
        return Ok(());
    }
    let fewer = match replanner {
        Replanner::Optimal => "",
        Replanner::Colony { .. } => ", fewer replan_iterations",
    };
    Err(Error::limit(
        &scenario.name,
        "event",
        format!(
            "the flight's plan before take-off and up to {replans} replans (one per moment an \
             event is known) would search about {states:.2e} lattice states, about {seconds:.1} s \
             at {} states a second, over its time limit of {} s; give fewer events at distinct \
             at_km (events at the same at_km are one replan){fewer}, or a longer \
             flight_time_limit_s",
            num(STATES_PER_S),
            num(flight_time_limit_s),
        ),
    ))
}

/// The engine time a flight has spent and may spend.
#[derive(Debug, Clone)]
pub(super) struct Budget {
    pub(super) limit_s: f64,
    pub(super) spent: Duration,
}

impl Budget {
    pub(super) fn new(limit_s: f64) -> Self {
        Budget {
            limit_s,
            spent: Duration::ZERO,
        }
    }

    /// The engine time left, s (0 once the limit has passed).
    pub(super) fn left_s(&self) -> f64 {
        (self.limit_s - self.spent.as_secs_f64()).max(0.0)
    }

    /// True once the engine time has reached the limit.
    pub(super) fn spent_out(&self) -> bool {
        self.left_s() <= 0.0
    }

    /// The instant the engine time will reach the limit, for work started at `now`.
    pub(super) fn deadline(&self, now: Instant) -> Instant {
        now + Duration::from_secs_f64(self.left_s())
    }

    /// Counts the engine time since `started`.
    pub(super) fn charge(&mut self, started: Instant) {
        self.spent += started.elapsed();
    }
}

#[cfg(test)]
mod tests {
    use super::super::{EventStatus, Flight, FlightOptions, Replanner};
    use crate::scenario::Event;
    use std::time::Duration;

    #[test]
    fn past_the_time_limit_the_uav_flies_on_and_each_event_says_time_limit() {
        let s = crate::presets::preset("paper-four-threats").unwrap();
        let mut flight = Flight::new(s, FlightOptions::new(Replanner::Optimal)).unwrap();
        let planned = flight.route().to_vec();
        // a pop-up on the route ahead, known at 10 km
        let c = planned[planned.len() / 2];
        flight
            .add_event(Event::radar(10.0, [c.x, c.y], 2.0))
            .unwrap();
        // the engine time spent: as if the plan before take-off had taken the whole limit
        flight.budget.spent = Duration::from_secs_f64(flight.budget.limit_s);
        flight.fly_to_end().unwrap();
        let report = flight.report();
        assert_eq!(report.status, "time_limit");
        assert_eq!(report.events[0].status, EventStatus::TimeLimit);
        // not replanned: the route flown is the one planned, through the pop-up
        assert_eq!(flight.route(), &planned[..]);
        assert!(!report.feasible);
        assert!(
            report.violations.iter().any(|v| v.contains("radar")),
            "{:?}",
            report.violations
        );
    }
}
