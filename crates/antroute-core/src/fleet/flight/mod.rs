//! Flying a fleet (fleet layer 11, above `flight`): the fleet is planned before take-off by a
//! fleet planner (`prioritised` or `cbs`), then each member flies its route as a one-UAV
//! `flight::Flight` of its own scenario, all of them advanced together in time.
//!
//! An event happens at a time (`at_s`, seconds from the fleet's start). With a sensor range the
//! fleet shares its picture (a data link): a pop-up is known once any member in the air is
//! within range of its centre. At the moment an event is known every member is advanced to it
//! (a member not yet departed stays at its start, one arrived is left out), and the change is
//! taken into every member's world. The members whose remaining route it touches (a pop-up's
//! area or a no-fly zone within the separation of it; a radar switched off, the members whose
//! route passes within its area plus the separation, which may gain from it) are replanned one
//! at a time in member order (prioritised replanning): each by the exact space-time search from
//! its commit state (`flight`'s: the first lattice point beyond the reaction distance, one move
//! on) at its commit time, with every other member's timed route (flown part and current plan)
//! as reservations (`hook`). The others keep their routes (`kept`). A member that finds no
//! separated route takes its own best (the exact optimum from the commit state, or the
//! continuation of least exposure) and its record says `unseparated`; the fleet's separation
//! figures, measured on the flown paths by the fleet checker, say by how much.
//!
//! A scenario without `[[member]]` is a fleet of one: its flight is today's `Flight`, events and
//! all (an `at_s` there is the distance `at_s * speed_kmh / 3600`).

mod hook;
mod reach;
mod report;

pub use report::{FleetEventRecord, FleetFigures, FleetFlightReport, MemberFlight};

use crate::error::{Error, Result, num};
use crate::executor::NoObserver;
use crate::fleet::plan::{self, FLEET_PLANNERS, is_fleet_planner};
use crate::fleet::search::{self, Budget, TO_GO_BYTES, TimedPath};
use crate::fleet::{Member, timing};
use crate::flight::{EventStatus, Flight, FlightOptions, Replanner};
use crate::geom::Point;
use crate::scenario::fleet::FleetSpec;
use crate::scenario::{Change, Event, Scenario};
use std::time::{Duration, Instant};

/// A fleet in flight.
pub struct FleetFlight {
    scenario: Scenario,
    planner: String,
    spec: FleetSpec,
    options: FlightOptions,
    /// Each member as the searches see it (its world a spare: see `hook::MemberHook`), at the
    /// speed the fleet's plan timed it at.
    members: Vec<Member>,
    /// Each member's departure, s from the fleet's start.
    departures: Vec<f64>,
    flights: Vec<Flight>,
    kept: Vec<hook::Kept>,
    /// The fleet's events (the scenario's, then those added), and those still to come.
    events: Vec<Event>,
    pending: Vec<usize>,
    records: Vec<FleetEventRecord>,
    /// The fleet's clock, s from its start.
    now_s: f64,
    /// A fleet of one (no `[[member]]`): its flight is today's, with the scenario's events.
    sole: bool,
    planned_cost_km: Option<f64>,
    /// Per member, the time of each of its replans, ms.
    replans_ms: Vec<Vec<f64>>,
    /// The engine time spent by the fleet (its plan and every member's updates), s.
    spent_s: f64,
    max_labels: u64,
    warnings: Vec<String>,
}

impl FleetFlight {
    /// Plans the fleet of `scenario` with fleet planner `planner` (`parameters` a JSON object as
    /// `antroute plan` takes) and makes every member's flight, refusing a one-UAV planner name
    /// (`planner`, listing the fleet planners), a fleet whose estimated work exceeds the
    /// flight's time limit, and a fleet with no plan. `options` hold for every member (its
    /// replanner for a member without a separated route is the exact `optimal`). A scenario
    /// without `[[member]]` flies today's flight with `options` as they are.
    pub fn new(
        scenario: Scenario,
        planner: &str,
        parameters: &serde_json::Value,
        options: FlightOptions,
    ) -> Result<FleetFlight> {
        let started = Instant::now();
        scenario.validate(&scenario.name)?;
        let spec = scenario.fleet.clone().unwrap_or_default();
        if scenario.members.is_empty() {
            let flight = Flight::new(scenario.clone(), options.clone())?;
            let mut members = plan::members(&scenario)?;
            let speed = scenario.uav.speed_kmh;
            members[0].speed_kmh = speed;
            return Ok(FleetFlight {
                planner: options.replanner.name().to_string(),
                planned_cost_km: Some(flight.route_km()),
                spent_s: flight.engine_time_s(),
                scenario,
                spec,
                options,
                members,
                departures: vec![0.0],
                flights: vec![flight],
                kept: vec![hook::Kept::default()],
                events: Vec::new(),
                pending: Vec::new(),
                records: Vec::new(),
                now_s: 0.0,
                sole: true,
                replans_ms: vec![Vec::new()],
                max_labels: crate::fleet::search::DEFAULT_MAX_LABELS,
                warnings: Vec::new(),
            });
        }
        if !is_fleet_planner(planner) {
            let names: Vec<&str> = FLEET_PLANNERS.iter().map(|(n, _)| *n).collect();
            return Err(Error::parameter(
                "planner",
                format!(
                    "`{planner}` plans one UAV; a fleet flies with a fleet planner: {}",
                    names.join(", ")
                ),
            ));
        }
        let mut members = plan::members(&scenario)?;
        // the members' work: the plan before take-off and every replan each may make
        report::check_estimate(&scenario, &members, &options)?;
        let mut parameters = parameters.clone();
        if let Some(map) = parameters.as_object_mut() {
            map.entry("time_limit_s")
                .or_insert(serde_json::json!(options.flight_time_limit_s));
        }
        let planned = plan::plan(
            &scenario,
            planner,
            &parameters,
            options.seed,
            &mut NoObserver,
            false,
        )?;
        if planned.status != crate::planner::Status::Found || planned.termination.is_some() {
            let why = planned
                .termination
                .clone()
                .unwrap_or_else(|| "no route for every member".into());
            return Err(if why == "time_limit" {
                Error::limit(
                    &scenario.name,
                    "flight_time_limit_s",
                    format!(
                        "the flight's time limit of {} s ran out in the fleet's plan before \
                         take-off: nothing to fly; give a longer flight_time_limit_s",
                        num(options.flight_time_limit_s)
                    ),
                )
            } else if why.contains(' ') {
                Error::scenario(
                    &scenario.name,
                    "member",
                    format!("no fleet plan to fly ({planner}: {why})"),
                )
            } else {
                // a limit of the planner's (`max_nodes`, `max_labels`)
                Error::limit(
                    &scenario.name,
                    "member",
                    format!(
                        "no fleet plan to fly: `{planner}` stopped at its {why} before it had \
                         every member's route; give a larger {why}, or fly with another fleet \
                         planner"
                    ),
                )
            });
        }
        let mut flights = Vec::with_capacity(members.len());
        let mut departures = Vec::with_capacity(members.len());
        let member_options = FlightOptions {
            replanner: Replanner::Optimal,
            sensor_range_km: None,
            ..options.clone()
        };
        for ((m, planned), (_, own, departure_s)) in members
            .iter_mut()
            .zip(&planned.members)
            .zip(scenario.member_scenarios())
        {
            m.speed_kmh = planned.speed_kmh;
            departures.push(departure_s);
            let route: Vec<Point> = planned
                .result
                .waypoints
                .iter()
                .map(|&[x, y]| Point::new(x, y))
                .collect();
            flights.push(Flight::with_route(
                own,
                member_options.clone(),
                route,
                planned.result.altitudes_m.clone(),
            )?);
        }
        let n = members.len();
        // each member's cost to go, found before take-off: it bounds every replan's search
        // until a radar is switched off (`hook::Kept`)
        let mut kept: Vec<hook::Kept> = (0..n).map(|_| hook::Kept::default()).collect();
        if spec.separation_km > 0.0 && n > 1 {
            let deadline = started + Duration::from_secs_f64(options.flight_time_limit_s);
            for ((m, flight), kept) in members.iter_mut().zip(&mut flights).zip(&mut kept) {
                kept.to_go = flight.lend_world(|world, graph| {
                    std::mem::swap(world, &mut m.world);
                    let mut go_on = || true;
                    let mut budget = Budget::new(Some(deadline), &mut go_on);
                    let found = search::to_go(m, graph, TO_GO_BYTES / n as u64, &mut budget);
                    std::mem::swap(world, &mut m.world);
                    found
                })?;
                kept.swept = true;
            }
        }
        let events = scenario.events.clone();
        Ok(FleetFlight {
            planner: planner.to_string(),
            spec,
            options,
            pending: (0..events.len()).collect(),
            events,
            departures,
            flights,
            kept,
            records: Vec::new(),
            now_s: 0.0,
            sole: false,
            planned_cost_km: planned.cost_km,
            replans_ms: vec![Vec::new(); n],
            spent_s: started.elapsed().as_secs_f64(),
            max_labels: crate::fleet::search::DEFAULT_MAX_LABELS,
            warnings: planned.warnings,
            members,
            scenario,
        })
    }

    /// The members' names, in order.
    pub fn names(&self) -> Vec<&str> {
        self.members.iter().map(|m| m.name.as_str()).collect()
    }

    /// Member `k`'s flight.
    pub fn member(&self, k: usize) -> &Flight {
        &self.flights[k]
    }

    /// The fleet's clock, s from its start.
    pub fn now_s(&self) -> f64 {
        self.now_s
    }

    /// When the last member is due at its target on the routes the members have now, s from
    /// the fleet's start.
    pub fn end_s(&self) -> f64 {
        if self.sole {
            return self.flights[0].route_km() / self.scenario.uav.speed_kmh * 3600.0;
        }
        (0..self.flights.len())
            .map(|k| self.timed_path(k).times_s.last().copied().unwrap_or(0.0))
            .fold(0.0, f64::max)
    }

    /// True once every member is at its target.
    pub fn arrived(&self) -> bool {
        self.flights.iter().all(Flight::arrived)
    }

    /// Adds an event at `at_s` (one at or before the fleet's clock happens now), validated as the
    /// scenario's are (a fleet's: `at_s` only); its index among the fleet's events is given
    /// back. A fleet of one takes it as today's flight does.
    pub fn add_event(&mut self, mut event: Event) -> Result<usize> {
        if self.sole {
            return self.flights[0].add_event(event);
        }
        event.at_s = event.at_s.map(|t| t.max(self.now_s));
        let mut check = self.scenario.clone();
        check.events = self.events.clone();
        check.events.push(event.clone());
        check.validate(&self.scenario.name)?;
        report::check_events(&self.scenario, &self.members, &self.options, &check.events)?;
        self.events.push(event);
        self.pending.push(self.events.len() - 1);
        Ok(self.events.len() - 1)
    }

    /// Flies the fleet to time `t_s` (s from its start; every member at its target at most),
    /// taking in every event known on the way.
    pub fn advance_to(&mut self, t_s: f64) -> Result<()> {
        if !(t_s.is_finite() && t_s >= 0.0) {
            return Err(Error::parameter(
                "t_s",
                format!("must be a finite time of at least 0 s, got {}", num(t_s)),
            ));
        }
        self.fly_until(t_s)
    }

    /// Flies every member to its target.
    pub fn fly_to_end(&mut self) -> Result<()> {
        self.fly_until(f64::INFINITY)
    }

    fn fly_until(&mut self, t_s: f64) -> Result<()> {
        if self.sole {
            let flight = &mut self.flights[0];
            let speed = self.scenario.uav.speed_kmh;
            let goal_km = if t_s.is_finite() {
                t_s * speed / 3600.0
            } else {
                f64::MAX / 4.0
            };
            flight.advance((goal_km - flight.flown_km()).max(0.0))?;
            self.now_s = self.now_s.max(t_s.min(flight.flown_km() / speed * 3600.0));
            self.spent_s = flight.engine_time_s();
            return Ok(());
        }
        loop {
            let known: Vec<(f64, usize)> = self
                .pending
                .iter()
                .filter_map(|&e| self.known_at(&self.events[e]).map(|t| (t, e)))
                .collect();
            let Some(t) = known.iter().map(|k| k.0).min_by(f64::total_cmp) else {
                break;
            };
            if t > t_s || self.arrived() {
                break;
            }
            let mut batch: Vec<usize> = known.iter().filter(|k| k.0 == t).map(|k| k.1).collect();
            batch.sort_unstable();
            self.pending.retain(|e| batch.binary_search(e).is_err());
            self.move_to(t)?;
            self.take_batch(&batch, t)?;
        }
        // to the end: every member to its target (not to a clock that rounding may leave a
        // hair short of it)
        self.move_to(t_s)?;
        if self.arrived() {
            for e in std::mem::take(&mut self.pending) {
                self.records
                    .push(FleetEventRecord::unknown(e, self.events[e].clone()));
            }
        }
        Ok(())
    }

    /// When the fleet learns of event `e`: when it happens (not before the clock), or for a
    /// pop-up radar with a sensor range, the first moment after that any member in the air is
    /// within range of its centre on its current route (None: never).
    fn known_at(&self, e: &Event) -> Option<f64> {
        let from = e.at_s.unwrap_or(0.0).max(self.now_s);
        let (Some(range), Some(radar)) = (self.options.sensor_range_km, &e.radar) else {
            return Some(from);
        };
        let km = self.scenario.map.cell_km;
        let center = [radar.center[0] * km, radar.center[1] * km];
        (0..self.flights.len())
            .filter_map(|k| {
                let path = self.timed_path(k);
                reach::first_within_s(&path.points_km, &path.times_s, center, range, from)
            })
            .min_by(f64::total_cmp)
    }

    /// Member `k`'s timed route: its whole route (flown and to fly) from its departure at the
    /// speed it is timed at.
    fn timed_path(&self, k: usize) -> TimedPath {
        let f = &self.flights[k];
        let points_km =
            timing::positions_km(f.route(), f.route_altitudes_m(), self.scenario.map.cell_km);
        let times_s = timing::times_s(&points_km, self.members[k].speed_kmh, self.departures[k]);
        TimedPath { points_km, times_s }
    }

    /// Advances every member to the fleet's time `t_s`: each to the ground distance at which its
    /// 3D length flown reaches its speed times the time since its departure.
    fn move_to(&mut self, t_s: f64) -> Result<()> {
        let cell_km = self.scenario.map.cell_km;
        for k in 0..self.flights.len() {
            let path = self.timed_path(k);
            let f = &mut self.flights[k];
            let flown_3d = (t_s - self.departures[k]).max(0.0) * self.members[k].speed_kmh / 3600.0;
            let ground = ground_at(f.route(), &path.points_km, cell_km, flown_3d);
            f.advance((ground.min(f.route_km()) - f.flown_km()).max(0.0))?;
        }
        let end = if t_s.is_finite() {
            t_s
        } else {
            (0..self.flights.len())
                .map(|k| self.timed_path(k).times_s.last().copied().unwrap_or(0.0))
                .fold(self.now_s, f64::max)
        };
        self.now_s = self.now_s.max(end);
        Ok(())
    }

    /// Takes in the events `batch`, known at `t_s`, in every member's world, replanning the
    /// members they touch one at a time in member order.
    fn take_batch(&mut self, batch: &[usize], t_s: f64) -> Result<()> {
        let events: Vec<Event> = batch.iter().map(|&e| self.events[e].clone()).collect();
        if events
            .iter()
            .any(|e| matches!(e.change(), Change::RemoveRadar(_)))
        {
            // a radar switched off makes routes cheaper: the kept costs to go bound no more
            self.kept.iter_mut().for_each(hook::Kept::drop_costs);
        }
        let n = self.flights.len();
        let margin = self.spec.separation_km / self.scenario.map.cell_km;
        let mut record = FleetEventRecord::known(batch, &events, t_s);
        for k in 0..n {
            if self.flights[k].arrived() {
                continue;
            }
            let remaining = remaining_route(&self.flights[k], self.scenario.map.cell_km);
            let touched = events
                .iter()
                .any(|e| reach::touches(&self.scenario, e, &remaining, margin));
            let reservations: Vec<TimedPath> = (0..n)
                .filter(|&j| j != k)
                .map(|j| self.timed_path(j))
                .collect();
            let flight = &mut self.flights[k];
            flight.set_engine_time_s(self.spent_s);
            let before = flight.records().len();
            if touched {
                let mut hook = hook::MemberHook {
                    member: &mut self.members[k],
                    departure_s: self.departures[k],
                    reservations: &reservations,
                    separation_km: self.spec.separation_km,
                    max_labels: self.max_labels,
                    max_to_go_bytes: TO_GO_BYTES / n as u64,
                    kept: &mut self.kept[k],
                };
                flight.take_now(events.clone(), &mut hook)?;
            } else {
                flight.take_now(events.clone(), &mut hook::Keep)?;
            }
            self.spent_s = flight.engine_time_s();
            let name = self.members[k].name.clone();
            if let Some(r) = flight.records()[before..].first() {
                match r.status {
                    EventStatus::Kept | EventStatus::AtTarget => record.kept.push(name.clone()),
                    _ => {
                        record.replanned.push(name.clone());
                        if let Some(ms) = r.replan_ms {
                            self.replans_ms[k].push(ms);
                        }
                    }
                }
                if r.unseparated {
                    record.unseparated.push(name);
                }
            }
        }
        self.records.push(record);
        Ok(())
    }

    /// The fleet's flight record: every member's (today's flight report, with its name and the
    /// time at each flown vertex) and the fleet's figures of the flown paths, measured by the
    /// fleet checker.
    pub fn report(&self) -> Result<FleetFlightReport> {
        report::report(self)
    }
}

/// The ground distance along `route` (cells) at which the 3D length flown along its points in
/// km (`points_km`) reaches `flown_3d_km`: straight between points.
fn ground_at(route: &[Point], points_km: &[[f64; 3]], cell_km: f64, flown_3d_km: f64) -> f64 {
    let cum = crate::geom::flown_3d(points_km);
    if flown_3d_km >= cum.last().copied().unwrap_or(0.0) {
        return route.windows(2).map(|w| w[0].dist(w[1]) * cell_km).sum();
    }
    let mut ground = 0.0;
    for i in 1..route.len() {
        let leg = route[i - 1].dist(route[i]) * cell_km;
        let (a, b) = (cum[i - 1], cum[i]);
        if flown_3d_km < b {
            let u = if b > a {
                (flown_3d_km - a) / (b - a)
            } else {
                0.0
            };
            return ground + u.clamp(0.0, 1.0) * leg;
        }
        ground += leg;
    }
    ground
}

/// The member's position, then the rest of its route (cells).
fn remaining_route(flight: &Flight, cell_km: f64) -> Vec<Point> {
    let route = flight.route();
    let (here, _) = flight.position();
    let mut ground = 0.0;
    let mut out = vec![here];
    for i in 1..route.len() {
        ground += route[i - 1].dist(route[i]) * cell_km;
        if ground > flight.flown_km() {
            out.extend_from_slice(&route[i..]);
            break;
        }
    }
    if out.len() < 2 {
        out.push(here);
    }
    out
}
