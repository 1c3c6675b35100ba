//! Flying a plan in simulation (the paper's section 4.8.3): the UAV flies its route at its
//! speed, takes in the scenario's events (pop-up radars, radars switched off, new no-fly zones)
//! as it learns of them, and replans from the state it will be in when the new route is ready.
//!
//! At an event known at distance `s`, the UAV keeps flying its old route while it replans; the
//! commit point is the first lattice point of the old route beyond `s` plus the distance flown in
//! the reaction time, plus one more lattice move, and the new route starts there with the heading
//! of the old route's move into it, so the turn limit holds across the switch. The flown path is
//! the old route up to the commit point and the new one after. Where no feasible continuation
//! is left, the UAV takes the one of least exposure (`exposure`) and the event says
//! `unavoidable`. The flown path is measured at the end by the independent checker against every
//! threat from the moment it was known (`check`).
//!
//! The events learned of at the same moment are taken together (`take`): one commit point, one
//! world update and one replan for them all, a record each. The whole flight's engine time is
//! bounded by `FlightOptions::flight_time_limit_s`, its work estimated against it before
//! take-off and for each event added (`budget`).
//!
//! Over terrain (`[terrain]`) the route is 3D (lattice points and their altitudes, m AMSL): it
//! is planned, and replanned, over the 3D lattice (`space3d`), from the commit state (cell,
//! heading of the move into it, and the altitude the old route has there), pop-up radars take
//! `height_m` and are masked by the terrain, and the flown path is measured by the 3D checker
//! (`check::check_flown_3d`). Distances along the flight (`at_km`, flown, commit) are ground
//! distances, flat or not (`track`).

mod budget;
pub mod check;
pub mod exposure;
mod exposure3d;
pub mod hook;
mod record;
mod replan;
mod risk_budget;
mod take;
mod terrain;
mod track;
mod updates;

pub use budget::{DEFAULT_TIME_LIMIT_S, MAX_TIME_LIMIT_S, STATES_PER_S};
pub(crate) use budget::{most_replans, plan_states};
pub use hook::{CommitState, Hooked, ReplanHook};
pub use record::{EventRecord, EventStatus, FlightReport};
pub use replan::{ChangedArea, Replanner, STRATEGIES, Strategy};

use crate::error::{Error, Result};
use crate::geom::Point;
use crate::planner::graph::{Graph, optimum};
use crate::scenario::{Event, NoFlyZone, RadarSpec, Scenario};
use crate::space3d::Setup3d;
use crate::threat::Radar;
use crate::world::World;
use budget::Budget;
use check::{FlownCheck, Known, check_flown};
use replan::Engine;
use std::time::Instant;
use track::Track;

/// One autopilot guidance cycle (10 Hz), the default reaction time, s.
pub const DEFAULT_REACTION_S: f64 = 0.1;

/// How a flight is flown.
#[derive(Debug, Clone)]
pub struct FlightOptions {
    pub replanner: Replanner,
    pub seed: u64,
    /// A pop-up radar is known once the UAV is within this many km of its centre (its own
    /// early-warning radar); None: known when it appears.
    pub sensor_range_km: Option<f64>,
    /// The time a replan may take, s: the UAV flies on this far before the commit point.
    pub reaction_s: f64,
    /// Also find the optimum from each commit state, for the gap to it.
    pub certify: bool,
    /// The most engine time the whole flight may take (the plan before take-off and every
    /// replan), s; its estimated work is checked against it before anything runs (`budget`).
    pub flight_time_limit_s: f64,
}

impl FlightOptions {
    pub fn new(replanner: Replanner) -> Self {
        FlightOptions {
            replanner,
            seed: 0,
            sensor_range_km: None,
            reaction_s: DEFAULT_REACTION_S,
            certify: false,
            flight_time_limit_s: DEFAULT_TIME_LIMIT_S,
        }
    }
}

/// The flight's state and record.
pub struct Flight {
    base: Scenario,
    options: FlightOptions,
    engine: Engine,
    /// The world as the UAV knows it, its start the last commit point.
    world: World,
    /// The graph the flight plans on (`Graph::of`); over terrain, its 3D set-up of the world's
    /// radars, its start altitude the last commit point's.
    graph: Graph,
    /// The route flown and to fly, start to target.
    track: Track,
    flown_km: f64,
    planned_km: f64,
    events: Vec<Event>,
    /// Indices into `events` still to come.
    pending: Vec<usize>,
    records: Vec<EventRecord>,
    radars: Vec<Known<RadarSpec>>,
    zones: Vec<Known<NoFlyZone>>,
    /// For each radar of the world, its place in `radars`.
    world_radars: Vec<usize>,
    /// Changes the world could not take yet (they cover its start, the UAV): tried again at the
    /// next commit point.
    deferred: Vec<Deferred>,
    /// The engine time spent, and the flight's limit.
    budget: Budget,
    /// The world updates so far (one per moment events were learned of).
    updates: usize,
    /// In risk mode, the length budget at take-off, km (`risk_budget`).
    length_budget_km: Option<f64>,
}

#[derive(Debug, Clone)]
enum Deferred {
    Radar(RadarSpec, usize),
    Zone(NoFlyZone),
}

/// A continuation of least exposure: its points, their altitudes over terrain, and whether a
/// known radar sees it inside its area.
type Continuation = (Vec<Point>, Option<Vec<f64>>, bool);

pub(super) fn xy(p: Point) -> [f64; 2] {
    [p.x, p.y]
}

fn known_from_start<T: Clone>(list: &[T]) -> Vec<Known<T>> {
    list.iter()
        .map(|t| Known {
            threat: t.clone(),
            from_km: 0.0,
            until_km: f64::INFINITY,
        })
        .collect()
}

impl Flight {
    /// Plans the route before take-off (the full budget; over terrain, in 3D) and takes the
    /// scenario's events, refusing one beyond that route (`event[i].at_km`), and a flight whose
    /// estimated work exceeds its time limit (`event`, `budget::check_estimate`). No route: an
    /// error naming the start.
    pub fn new(scenario: Scenario, options: FlightOptions) -> Result<Flight> {
        let started = Instant::now();
        scenario.validate(&scenario.name)?;
        if !scenario.members.is_empty() {
            return Err(Error::scenario(
                &scenario.name,
                "member",
                "a flight flies one UAV: fly a fleet as a fleet (`fleet::flight::FleetFlight`, \
                 which `antroute fly` uses), or fly one member's scenario alone",
            ));
        }
        check_options(&options)?;
        let mut plain = scenario.clone();
        plain.events.clear();
        let world = World::try_new(plain)?;
        let graph = Graph::of(world.scenario())?;
        budget::check_estimate(
            &scenario,
            &world,
            graph.setup(),
            &options.replanner,
            &scenario.events,
            options.sensor_range_km.is_some(),
            options.flight_time_limit_s,
        )?;
        let budget = Budget::new(options.flight_time_limit_s);
        let mut engine = Engine::new(options.replanner.clone());
        let left = budget.left_s() - started.elapsed().as_secs_f64();
        let planned = engine.plan(&world, &graph, options.seed, true, left.max(1e-6))?;
        let Some(route) = planned.route else {
            if planned.stopped {
                return Err(Error::limit(
                    &scenario.name,
                    "flight_time_limit_s",
                    format!(
                        "the flight's time limit of {} s ran out in the plan before take-off, \
                         with no route found: nothing to fly; give a longer flight_time_limit_s",
                        crate::error::num(options.flight_time_limit_s)
                    ),
                ));
            }
            return Err(Error::scenario(
                &scenario.name,
                "start",
                "no feasible route from the start to the target before take-off: nothing to fly",
            ));
        };
        if let (Some(setup), Some(z)) = (graph.setup(), &planned.altitudes) {
            terrain::verified(&world, setup, engine.replanner.name(), &route, z)?;
        }
        let mut flight = Flight::flying(
            scenario,
            options,
            engine,
            world,
            graph,
            route,
            planned.altitudes,
        )?;
        flight
            .base
            .check_event_distances(flight.planned_km, &flight.base.name)?;
        flight.events = flight.base.events.clone();
        flight.pending = (0..flight.events.len()).collect();
        flight.budget = budget;
        flight.budget.charge(started);
        Ok(flight)
    }

    /// A flight of a route planned elsewhere (a fleet's member, `fleet::flight`): `route` (and
    /// over terrain its altitudes) from the scenario's start to its target, checked as the plan
    /// before take-off is; the scenario's events are left to the caller (`take_now`), and so is
    /// the estimate of the work. Its replans are the caller's hook's, or `options.replanner`'s.
    pub fn with_route(
        scenario: Scenario,
        options: FlightOptions,
        route: Vec<Point>,
        altitudes_m: Option<Vec<f64>>,
    ) -> Result<Flight> {
        scenario.validate(&scenario.name)?;
        check_options(&options)?;
        if route.first() != Some(&scenario.start_point()) || route.len() < 2 {
            return Err(Error::Internal(format!(
                "a flight's route must start at its start and have a move, got {:?}",
                route.first()
            )));
        }
        let mut plain = scenario.clone();
        plain.events.clear();
        let world = World::try_new(plain)?;
        let graph = Graph::of(world.scenario())?;
        if let (Some(setup), Some(z)) = (graph.setup(), &altitudes_m) {
            terrain::verified(&world, setup, options.replanner.name(), &route, z)?;
        }
        let engine = Engine::new(options.replanner.clone());
        Flight::flying(scenario, options, engine, world, graph, route, altitudes_m)
    }

    /// The flight at its start with `route` to fly, no event taken yet.
    fn flying(
        scenario: Scenario,
        options: FlightOptions,
        engine: Engine,
        world: World,
        graph: Graph,
        route: Vec<Point>,
        altitudes_m: Option<Vec<f64>>,
    ) -> Result<Flight> {
        if route.first() != Some(&scenario.start_point()) || route.len() < 2 {
            return Err(Error::Internal(format!(
                "a flight's route must start at its start and have a move, got {:?}",
                route.first()
            )));
        }
        let track = Track::new(route, altitudes_m, scenario.map.cell_km);
        if graph.setup().is_some() != track.alts.is_some() {
            return Err(Error::Internal(
                "a flight's plan has altitudes exactly when its scenario has [terrain]".into(),
            ));
        }
        let planned_km = track.km();
        let length_budget_km = risk_budget::length_budget_km(&world)?;
        Ok(Flight {
            world_radars: (0..scenario.radars.len()).collect(),
            pending: Vec::new(),
            events: Vec::new(),
            radars: known_from_start(&scenario.radars),
            zones: known_from_start(&scenario.no_fly),
            budget: Budget::new(options.flight_time_limit_s),
            base: scenario,
            options,
            engine,
            world,
            graph,
            track,
            flown_km: 0.0,
            planned_km,
            records: Vec::new(),
            deferred: Vec::new(),
            updates: 0,
            length_budget_km,
        })
    }

    /// Ground length of the whole route, km.
    pub fn route_km(&self) -> f64 {
        self.track.km()
    }

    /// The route flown and still to fly, start to target, cells.
    pub fn route(&self) -> &[Point] {
        &self.track.points
    }

    /// Over terrain: the altitude of each point of `route`, m AMSL (None on flat scenarios).
    pub fn route_altitudes_m(&self) -> Option<&[f64]> {
        self.track.alts.as_deref()
    }

    /// Distance flown (ground track), km.
    pub fn flown_km(&self) -> f64 {
        self.flown_km
    }

    /// True once the UAV is at the target.
    pub fn arrived(&self) -> bool {
        self.flown_km >= self.route_km()
    }

    /// Where the UAV is at distance `s`, cells, and its heading, deg.
    pub fn state_at(&self, s: f64) -> (Point, f64) {
        self.track.state_at(s)
    }

    /// Where the UAV is now, and its heading.
    pub fn position(&self) -> (Point, f64) {
        self.state_at(self.flown_km)
    }

    /// Over terrain: the UAV's altitude now, m AMSL (None on flat scenarios).
    pub fn altitude_m(&self) -> Option<f64> {
        self.track.altitude_at(self.flown_km)
    }

    /// Adds an event (validated as the scenario's are; one at or before the distance flown
    /// happens now), refused when the flight's estimated work with it would exceed the time
    /// limit (`budget::check_estimate`, over all its events). Its index among the flight's
    /// events is given back.
    pub fn add_event(&mut self, mut event: Event) -> Result<usize> {
        let speed = self.base.uav.speed_kmh;
        if event.at_s.is_some() && event.at_km.is_none() {
            event.at_s = event.at_s.map(|t| t.max(self.flown_km / speed * 3600.0));
        } else {
            event.at_km = event.at_km.map(|km| km.max(self.flown_km));
        }
        let mut check = self.base.clone();
        check.events = self.events.clone();
        check.events.push(event.clone());
        check.validate(&self.base.name)?;
        budget::check_estimate(
            &self.base,
            &self.world,
            self.graph.setup(),
            &self.options.replanner,
            &check.events,
            self.options.sensor_range_km.is_some(),
            self.options.flight_time_limit_s,
        )?;
        self.events.push(event);
        self.pending.push(self.events.len() - 1);
        Ok(self.events.len() - 1)
    }

    /// When the UAV learns of event `e` on the current route: when it happens, or for a pop-up
    /// radar with a sensor range, once the UAV is within that range of its centre after that
    /// (horizontal distance, over terrain too).
    fn known_at(&self, e: &Event) -> Option<f64> {
        let from = self.event_km(e).max(self.flown_km);
        let (Some(range), Some(radar)) = (self.options.sensor_range_km, &e.radar) else {
            return Some(from);
        };
        let km = self.base.map.cell_km;
        let c = Point::new(radar.center[0], radar.center[1]);
        let r = range / km;
        let (first, t0) = self.track.locate(from);
        let points = &self.track.points;
        for i in first..points.len() - 1 {
            let (a, b) = (points[i], points[i + 1]);
            let t_start = if i == first { t0 } else { 0.0 };
            if let Some(t) = first_within(a, b, c, r, t_start) {
                let (s0, s1) = (self.track.cum(i), self.track.cum(i + 1));
                return Some(s0 + t * (s1 - s0));
            }
        }
        None
    }

    /// The distance flown when event `e` happens, km (`at_s` at the UAV's speed).
    pub(super) fn event_km(&self, e: &Event) -> f64 {
        e.km_at(self.base.uav.speed_kmh)
    }

    /// Flies `km` further (to the target at most), taking in every event learned of on the way.
    pub fn advance(&mut self, km: f64) -> Result<()> {
        if !(km.is_finite() && km >= 0.0) {
            return Err(Error::parameter(
                "km",
                format!(
                    "must be a finite distance of at least 0, got {}",
                    crate::error::num(km)
                ),
            ));
        }
        let goal = self.flown_km + km;
        loop {
            // the next moment an event is learned of, and every event learned of then: one
            // world update and one replan for them all (`take`)
            let known: Vec<(f64, usize)> = self
                .pending
                .iter()
                .filter_map(|&e| self.known_at(&self.events[e]).map(|s| (s, e)))
                .collect();
            let Some(s) = known.iter().map(|k| k.0).min_by(f64::total_cmp) else {
                break;
            };
            if s > goal.min(self.route_km()) {
                break;
            }
            let mut batch: Vec<usize> = known.iter().filter(|k| k.0 == s).map(|k| k.1).collect();
            batch.sort_unstable();
            self.pending.retain(|e| batch.binary_search(e).is_err());
            self.flown_km = self.flown_km.max(s);
            self.take(&batch, s, None)?;
        }
        self.flown_km = goal.min(self.route_km());
        if self.arrived() {
            // what the UAV never learned of
            for e in std::mem::take(&mut self.pending) {
                let event = self.events[e].clone();
                let at_km = self.event_km(&event);
                self.records.push(EventRecord::unknown(e, event, at_km));
            }
        }
        Ok(())
    }

    /// Flies to the target.
    pub fn fly_to_end(&mut self) -> Result<()> {
        self.advance(f64::MAX / 4.0)
    }

    /// Length of the route from its point `c` to the target, km: ground length, or over terrain
    /// the 3D length (as the 3D checker measures it, `space3d::check`).
    fn remaining_km(&self, c: usize) -> f64 {
        let km = self.base.map.cell_km;
        let p = &self.track.points[c..];
        match &self.track.alts {
            None => self.route_km() - self.track.cum(c),
            Some(z) => p
                .windows(2)
                .zip(z[c..].windows(2))
                .map(|(w, h)| crate::space3d::cost::length_km(w[0].dist(w[1]), km, h[1] - h[0]))
                .sum(),
        }
    }

    /// The optimum from the world's start (the commit state), km: the world's graph's
    /// (`graph::optimum`) measured as `certify` measures it (`graph::Route::length_km`: ground
    /// length, over terrain the 3D checker's 3D length), so that the gap to it compares the
    /// length of the route after the commit point (`remaining_km`) with a length. None when
    /// there is none, or when the flight's time limit stopped the search.
    fn optimum_km(&self) -> Result<Option<f64>> {
        let deadline = self.budget.deadline(Instant::now());
        optimum(&self.world, &self.graph, replan::until(deadline))?
            .route()
            .map(|route| route.length_km(&self.world, &self.graph))
            .transpose()
    }

    /// The continuation of least exposure from the route's point `c` (and the heading of the
    /// move into it; over terrain, its altitude) against every radar known now: its points,
    /// their altitudes over terrain, and whether a radar sees it inside its area (flat: always,
    /// since it is only asked for when no feasible route is left). None too when the search
    /// reaches `deadline` (the flight's time limit).
    fn least_exposure(&self, c: usize, deadline: Instant) -> Result<Option<Continuation>> {
        if let Some(setup) = self.graph.setup() {
            return self.least_exposure_3d(setup, c, deadline);
        }
        let lattice = self.world.lattice();
        let (a, b) = (self.track.points[c - 1], self.track.points[c]);
        let step = ((b.x - a.x).round() as i32, (b.y - a.y).round() as i32);
        let Some(heading) = lattice.dirs.iter().position(|&d| d == step) else {
            return Ok(None);
        };
        let radars: Vec<Radar> = self
            .radars
            .iter()
            .filter(|k| k.until_km.is_infinite())
            .map(|k| Radar::of(&self.base, &k.threat))
            .collect();
        let cell = |p: Point| lattice.index([p.x.round() as i64, p.y.round() as i64]);
        let space = exposure::ExposureSpace::new(
            lattice,
            &radars,
            cell(b),
            heading as u8,
            cell(self.base.target_point()),
        );
        Ok(space.route_until(Some(deadline)).map(|cells| {
            let route = cells.iter().map(|&k| lattice.point(k)).collect();
            (route, None, true)
        }))
    }

    /// The flown path so far, cells: the route up to the UAV's position.
    pub fn flown(&self) -> Vec<Point> {
        self.track.flown(self.flown_km).0
    }

    /// Over terrain: the altitudes of `flown`, m AMSL (None on flat scenarios).
    pub fn flown_altitudes_m(&self) -> Option<Vec<f64>> {
        self.graph
            .setup()
            .map(|_| self.track.flown(self.flown_km).1)
    }

    /// The independent check of the flown path (the whole route once arrived): over terrain,
    /// the 3D one (`check::check_flown_3d`).
    pub fn check(&self) -> FlownCheck {
        self.checked().0
    }

    /// `check`, with the 3D checker's measures over terrain.
    fn checked(&self) -> (FlownCheck, Option<crate::space3d::Check3d>) {
        let Some(setup) = self.graph.setup() else {
            let flown = self.flown();
            return (
                check_flown(&self.base, &self.radars, &self.zones, &flown),
                None,
            );
        };
        match check::check_flown_3d(
            &self.base,
            setup,
            &self.radars,
            &self.zones,
            &self.track,
            self.flown_km,
        ) {
            Ok((flown, measured)) => (flown, Some(measured)),
            Err(e) => (
                FlownCheck {
                    feasible: false,
                    violations: vec![format!("the 3D check could not run: {e}")],
                },
                None,
            ),
        }
    }

    /// The events as they happened so far.
    pub fn records(&self) -> &[EventRecord] {
        &self.records
    }

    /// The flight's record.
    pub fn report(&self) -> FlightReport {
        let km = self.base.map.cell_km;
        let (flown, flown_alts) = self.track.flown(self.flown_km);
        let (checked, measured) = self.checked();
        let unavoidable = self
            .records
            .iter()
            .any(|r| r.status == EventStatus::Unavoidable);
        let timed_out = self
            .records
            .iter()
            .any(|r| r.status == EventStatus::TimeLimit);
        FlightReport {
            scenario: self.base.name.clone(),
            planner: self.options.replanner.name(),
            seed: self.options.seed,
            status: match (self.arrived(), unavoidable, timed_out) {
                (false, _, _) => "in_flight",
                (true, true, _) => "unavoidable",
                (true, false, true) => "time_limit",
                (true, false, false) => "arrived",
            },
            flown_waypoints_km: flown.iter().map(|p| [p.x * km, p.y * km]).collect(),
            flown_waypoints: flown.iter().copied().map(xy).collect(),
            flown_altitudes_m: self.graph.setup().map(|_| flown_alts),
            flown_agl_m: measured.as_ref().map(|m| m.agl_m.clone()),
            min_agl_m: measured.as_ref().map(|m| m.min_agl_m),
            flown_length_3d_km: measured.as_ref().map(|m| m.length_km),
            flown_length_km: self.flown_km,
            planned_length_km: self.planned_km,
            route: self.track.points.iter().copied().map(xy).collect(),
            route_altitudes_m: self.track.alts.clone(),
            feasible: checked.feasible && self.arrived(),
            violations: checked.violations,
            reaction_s: self.options.reaction_s,
            sensor_range_km: self.options.sensor_range_km,
            flight_time_limit_s: self.options.flight_time_limit_s,
            events: self.records.clone(),
        }
    }

    /// The engine time the flight has spent so far, s (the plan before take-off, every update
    /// and replan).
    pub fn engine_time_s(&self) -> f64 {
        self.budget.spent.as_secs_f64()
    }

    /// Sets the engine time spent, s: a fleet's members share one time limit
    /// (`fleet::flight`), so each is handed the fleet's time spent before it replans.
    pub fn set_engine_time_s(&mut self, spent_s: f64) {
        self.budget.spent = std::time::Duration::from_secs_f64(spent_s.max(0.0));
    }

    /// Lends `f` the world as the UAV knows it and the flight's graph, as a replan's hook has
    /// them (`hook::CommitState`): `f` may swap the world into a search of its own (a fleet's
    /// member, to find its cost to go before take-off) but must give it back as it was.
    pub fn lend_world<R>(&mut self, f: impl FnOnce(&mut World, &Graph) -> R) -> R {
        f(&mut self.world, &self.graph)
    }

    /// The options it flies with.
    pub fn options(&self) -> &FlightOptions {
        &self.options
    }

    /// The world as the UAV knows it now (its start the last commit point).
    pub fn world(&self) -> &World {
        &self.world
    }

    /// Over terrain: the 3D set-up of the world now (its start altitude the last commit
    /// point's); None on flat scenarios.
    pub fn setup(&self) -> Option<&Setup3d> {
        self.graph.setup()
    }
}

/// Refuses a time limit, sensor range or reaction time out of range, naming it.
fn check_options(options: &FlightOptions) -> Result<()> {
    budget::check_time_limit(options.flight_time_limit_s)?;
    if let Some(r) = options.sensor_range_km
        && !(r.is_finite() && r > 0.0)
    {
        return Err(Error::parameter(
            "sensor_range_km",
            format!(
                "must be a positive finite distance, got {}",
                crate::error::num(r)
            ),
        ));
    }
    if !(options.reaction_s.is_finite() && (0.0..=3600.0).contains(&options.reaction_s)) {
        return Err(Error::parameter(
            "reaction_s",
            format!(
                "must be from 0 to 3600 s, got {}",
                crate::error::num(options.reaction_s)
            ),
        ));
    }
    Ok(())
}

/// The smallest t in [t0, 1] at which the point a + t (b - a) lies within `r` of `c`.
fn first_within(a: Point, b: Point, c: Point, r: f64, t0: f64) -> Option<f64> {
    let (dx, dy) = (b.x - a.x, b.y - a.y);
    let (fx, fy) = (a.x - c.x, a.y - c.y);
    let qa = dx * dx + dy * dy;
    let qb = 2.0 * (fx * dx + fy * dy);
    let qc = fx * fx + fy * fy - r * r;
    let at = |t: f64| qa * t * t + qb * t + qc;
    if at(t0) <= 0.0 {
        return Some(t0);
    }
    if qa == 0.0 {
        return None;
    }
    let disc = qb * qb - 4.0 * qa * qc;
    if disc < 0.0 {
        return None;
    }
    let t = (-qb - disc.sqrt()) / (2.0 * qa);
    (t >= t0 && t <= 1.0).then_some(t)
}
