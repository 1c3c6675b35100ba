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
//! threat from the moment it was known (`check`). The world is 2D; a state with altitude is meant
//! to be the commit state of a 3D space, with no change to the timeline.

pub mod check;
pub mod exposure;
mod record;
mod replan;

pub use record::{EventRecord, EventStatus, FlightReport};
pub use replan::{ChangedArea, Replanner, STRATEGIES, Strategy};

use crate::error::{Error, Result};
use crate::geom::{self, Point};
use crate::planner::lattice::shortest_route;
use crate::scenario::{Change, Event, NoFlyZone, RadarSpec, Scenario};
use crate::threat::Radar;
use crate::world::World;
use check::{FlownCheck, Known, check_flown};
use replan::Engine;
use std::time::Instant;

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
}

impl FlightOptions {
    pub fn new(replanner: Replanner) -> Self {
        FlightOptions {
            replanner,
            seed: 0,
            sensor_range_km: None,
            reaction_s: DEFAULT_REACTION_S,
            certify: false,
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
    /// The route flown and to fly, start to target, lattice points.
    route: Vec<Point>,
    /// Distance along `route` of each of its points, km.
    cum: Vec<f64>,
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
}

#[derive(Debug, Clone)]
enum Deferred {
    Radar(RadarSpec, usize),
    Zone(NoFlyZone),
}

fn xy(p: Point) -> [f64; 2] {
    [p.x, p.y]
}

fn length_cells(route: &[Point]) -> f64 {
    route.windows(2).map(|w| w[0].dist(w[1])).sum()
}

impl Flight {
    /// Plans the route before take-off (the full budget) and takes the scenario's events,
    /// refusing one beyond that route (`event[i].at_km`). No route: an error naming the start.
    pub fn new(scenario: Scenario, options: FlightOptions) -> Result<Flight> {
        scenario.validate(&scenario.name)?;
        if scenario.terrain.is_some() {
            // the flight and its replans are 2D: checked against flat circles, a terrain-masked
            // 3D route would be reported as entering radars it is hidden from
            return Err(Error::scenario(
                &scenario.name,
                "terrain",
                "the flight simulation flies flat scenarios only (replanning in 3D over terrain \
                 is not built yet); plan it with `antroute plan`, or remove [terrain]",
            ));
        }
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
        let mut plain = scenario.clone();
        plain.events.clear();
        let world = World::try_new(plain)?;
        let mut engine = Engine::new(options.replanner.clone());
        let planned = engine.plan(&world, options.seed, true)?;
        let Some(route) = planned.route else {
            return Err(Error::scenario(
                &scenario.name,
                "start",
                "no feasible route from the start to the target before take-off: nothing to fly",
            ));
        };
        let km = scenario.map.cell_km;
        let planned_km = length_cells(&route) * km;
        scenario.check_event_distances(planned_km, &scenario.name)?;
        let radars = scenario
            .radars
            .iter()
            .map(|r| Known {
                threat: r.clone(),
                from_km: 0.0,
                until_km: f64::INFINITY,
            })
            .collect();
        let zones = scenario
            .no_fly
            .iter()
            .map(|z| Known {
                threat: z.clone(),
                from_km: 0.0,
                until_km: f64::INFINITY,
            })
            .collect();
        let events = scenario.events.clone();
        let mut flight = Flight {
            world_radars: (0..scenario.radars.len()).collect(),
            pending: (0..events.len()).collect(),
            events,
            base: scenario,
            options,
            engine,
            world,
            cum: Vec::new(),
            route,
            flown_km: 0.0,
            planned_km,
            records: Vec::new(),
            radars,
            zones,
            deferred: Vec::new(),
        };
        flight.measure();
        Ok(flight)
    }

    fn measure(&mut self) {
        let km = self.base.map.cell_km;
        self.cum = std::iter::once(0.0)
            .chain(self.route.windows(2).scan(0.0, |s, w| {
                *s += w[0].dist(w[1]) * km;
                Some(*s)
            }))
            .collect();
    }

    /// Length of the whole route, km.
    pub fn route_km(&self) -> f64 {
        self.cum.last().copied().unwrap_or(0.0)
    }

    /// The route flown and still to fly, start to target, cells.
    pub fn route(&self) -> &[Point] {
        &self.route
    }

    /// Distance flown, km.
    pub fn flown_km(&self) -> f64 {
        self.flown_km
    }

    /// True once the UAV is at the target.
    pub fn arrived(&self) -> bool {
        self.flown_km >= self.route_km()
    }

    /// The segment the UAV is on at distance `s` (km), and how far along it (0 to 1).
    fn locate(&self, s: f64) -> (usize, f64) {
        let last = self.route.len() - 1;
        let i = self.cum.partition_point(|&c| c <= s).clamp(1, last) - 1;
        let span = self.cum[i + 1] - self.cum[i];
        let t = if span > 0.0 {
            ((s - self.cum[i]) / span).clamp(0.0, 1.0)
        } else {
            0.0
        };
        (i, t)
    }

    /// Where the UAV is at distance `s`, cells, and its heading, deg.
    pub fn state_at(&self, s: f64) -> (Point, f64) {
        let (i, t) = self.locate(s);
        let (a, b) = (self.route[i], self.route[i + 1]);
        (
            Point::new(a.x + t * (b.x - a.x), a.y + t * (b.y - a.y)),
            geom::heading_deg(b.x - a.x, b.y - a.y),
        )
    }

    /// Where the UAV is now, and its heading.
    pub fn position(&self) -> (Point, f64) {
        self.state_at(self.flown_km)
    }

    /// Adds an event (validated as the scenario's are; one at or before the distance flown
    /// happens now). Its index among the flight's events is given back.
    pub fn add_event(&mut self, mut event: Event) -> Result<usize> {
        event.at_km = event.at_km.max(self.flown_km);
        let mut check = self.base.clone();
        check.events = self.events.clone();
        check.events.push(event.clone());
        check.validate(&self.base.name)?;
        self.events.push(event);
        self.pending.push(self.events.len() - 1);
        Ok(self.events.len() - 1)
    }

    /// When the UAV learns of event `e` on the current route: when it happens, or for a pop-up
    /// radar with a sensor range, once the UAV is within that range of its centre after that.
    fn known_at(&self, e: &Event) -> Option<f64> {
        let from = e.at_km.max(self.flown_km);
        let (Some(range), Some(radar)) = (self.options.sensor_range_km, &e.radar) else {
            return Some(from);
        };
        let km = self.base.map.cell_km;
        let c = Point::new(radar.center[0], radar.center[1]);
        let r = range / km;
        let (first, t0) = self.locate(from);
        for i in first..self.route.len() - 1 {
            let (a, b) = (self.route[i], self.route[i + 1]);
            let t_start = if i == first { t0 } else { 0.0 };
            if let Some(t) = first_within(a, b, c, r, t_start) {
                return Some(self.cum[i] + t * (self.cum[i + 1] - self.cum[i]));
            }
        }
        None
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
            let next = self
                .pending
                .iter()
                .enumerate()
                .filter_map(|(slot, &e)| self.known_at(&self.events[e]).map(|s| (s, e, slot)))
                .min_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
            match next {
                Some((s, e, slot)) if s <= goal.min(self.route_km()) => {
                    self.pending.remove(slot);
                    self.flown_km = self.flown_km.max(s);
                    self.take(e, s)?;
                }
                _ => break,
            }
        }
        self.flown_km = goal.min(self.route_km());
        if self.arrived() {
            // what the UAV never learned of
            for e in std::mem::take(&mut self.pending) {
                let event = self.events[e].clone();
                self.records.push(EventRecord::unknown(e, event));
            }
        }
        Ok(())
    }

    /// Flies to the target.
    pub fn fly_to_end(&mut self) -> Result<()> {
        self.advance(f64::MAX / 4.0)
    }

    /// Takes in event `e`, learned of at distance `s`.
    fn take(&mut self, e: usize, s: f64) -> Result<()> {
        let event = self.events[e].clone();
        let (position, heading) = self.state_at(s);
        let last = self.route.len() - 1;
        let reaction_km = self.base.uav.speed_kmh * self.options.reaction_s / 3600.0;
        let beyond = self
            .cum
            .partition_point(|&c| c <= s + reaction_km)
            .min(last);
        let c = (beyond + 1).min(last);
        let commit = self.route[c];
        let prev = self.route[c - 1];
        let commit_heading = geom::heading_deg(commit.x - prev.x, commit.y - prev.y);
        let mut record = EventRecord {
            index: e,
            kind: record::kind_of(&event),
            at_km: event.at_km,
            known_at_km: Some(s),
            status: EventStatus::Replanned,
            position: Some(xy(position)),
            heading_deg: Some(heading),
            replan_ms: None,
            late: false,
            commit_at_km: Some(self.cum[c]),
            commit_point: Some(xy(commit)),
            commit_heading_deg: Some(commit_heading),
            route_before: self.route[c..].iter().copied().map(xy).collect(),
            route_after: Vec::new(),
            before_km: Some(self.route_km() - self.cum[c]),
            after_km: None,
            iterations: None,
            optimal_km: None,
            gap_to_optimal: None,
            convergence: Vec::new(),
            event: event.clone(),
        };
        // what the UAV knows from now on
        let area = self.learn(&event, s);
        // the old route flown from here to the commit point crosses the change
        let crossed = self.crosses(&event, s, c);
        let started = Instant::now();
        if c == last {
            record.status = if crossed || self.remaining_crosses(&event, s) {
                EventStatus::Unavoidable
            } else {
                EventStatus::AtTarget
            };
            record.route_after = record.route_before.clone();
            record.after_km = record.before_km;
            self.records.push(record);
            return Ok(());
        }
        let cell = [commit.x.round() as i64, commit.y.round() as i64];
        match event.change() {
            Change::Radar(r) => self
                .deferred
                .push(Deferred::Radar(r.clone(), self.radars.len() - 1)),
            Change::NoFly(z) => self.deferred.push(Deferred::Zone(z.clone())),
            Change::RemoveRadar(_) => self.remove_from_world(&event),
        }
        // the start first: the change may cover the start before
        let updated = self.world.set_start(cell, commit_heading).is_ok() && self.apply_deferred();
        let mut planned = if updated {
            self.engine.changed(&self.world, area);
            Some(self.engine.plan(&self.world, self.options.seed, false)?)
        } else {
            None
        };
        let replan_ms = started.elapsed().as_secs_f64() * 1e3;
        record.replan_ms = Some(replan_ms);
        record.late = replan_ms > self.options.reaction_s * 1e3;
        record.iterations = planned.as_ref().and_then(|p| p.iterations);
        if let Some(p) = planned.as_mut() {
            record.convergence = std::mem::take(&mut p.convergence);
        }
        let feasible_route = planned.and_then(|p| p.route);
        let continuation = match &feasible_route {
            Some(r) => Some(r.clone()),
            None => self.least_exposure(c),
        };
        if crossed || feasible_route.is_none() {
            record.status = EventStatus::Unavoidable;
        }
        if let Some(next) = continuation {
            if next.first() != Some(&commit) {
                return Err(Error::Internal(format!(
                    "a replan started at {:?}, not at the commit point {commit:?}",
                    next.first()
                )));
            }
            self.route.truncate(c);
            self.route.extend(next);
            self.measure();
        }
        let km = self.base.map.cell_km;
        record.route_after = self.route[c..].iter().copied().map(xy).collect();
        record.after_km = Some(self.route_km() - self.cum[c]);
        if self.options.certify
            && updated
            && let Some((_, cells)) = shortest_route(&self.world, None)
        {
            let optimum = cells * km;
            record.optimal_km = Some(optimum);
            record.gap_to_optimal = record.after_km.map(|a| a / optimum - 1.0);
        }
        self.records.push(record);
        Ok(())
    }

    /// Records what event `event` (learned of at `s`) changes in what the UAV knows, for the
    /// check of the flown path; gives the area it changed.
    fn learn(&mut self, event: &Event, s: f64) -> ChangedArea {
        match event.change() {
            Change::Radar(r) => {
                self.radars.push(Known {
                    threat: r.clone(),
                    from_km: s,
                    until_km: f64::INFINITY,
                });
                ChangedArea {
                    center: Point::new(r.center[0], r.center[1]),
                    radius: r.radius,
                }
            }
            Change::RemoveRadar(i) => {
                // `remove_radar` names the scenario's list, whose radars come first
                self.radars[i].until_km = self.radars[i].until_km.min(s);
                let r = &self.radars[i].threat;
                ChangedArea {
                    center: Point::new(r.center[0], r.center[1]),
                    radius: r.radius,
                }
            }
            Change::NoFly(z) => {
                self.zones.push(Known {
                    threat: z.clone(),
                    from_km: s,
                    until_km: f64::INFINITY,
                });
                let pts = z.points();
                let n = pts.len() as f64;
                let center = Point::new(
                    pts.iter().map(|p| p.x).sum::<f64>() / n,
                    pts.iter().map(|p| p.y).sum::<f64>() / n,
                );
                let radius = pts.iter().map(|p| p.dist(center)).fold(0.0, f64::max);
                ChangedArea { center, radius }
            }
        }
    }

    /// Removes a switched-off radar from the world (or from the changes still deferred).
    fn remove_from_world(&mut self, event: &Event) {
        let Change::RemoveRadar(i) = event.change() else {
            return;
        };
        if let Some(j) = self.world_radars.iter().position(|&k| k == i) {
            if self.world.remove_radar(j).is_ok() {
                self.world_radars.remove(j);
            }
        } else {
            self.deferred
                .retain(|d| !matches!(d, Deferred::Radar(_, k) if *k == i));
        }
    }

    /// Applies the deferred changes the world takes now; true if none is left.
    fn apply_deferred(&mut self) -> bool {
        let mut left = Vec::new();
        for d in std::mem::take(&mut self.deferred) {
            let taken = match &d {
                Deferred::Radar(r, k) => {
                    let ok = self.world.add_radar(r.clone()).is_ok();
                    if ok {
                        self.world_radars.push(*k);
                    }
                    ok
                }
                Deferred::Zone(z) => self.world.add_no_fly(z.clone()).is_ok(),
            };
            if !taken {
                left.push(d);
            }
        }
        self.deferred = left;
        self.deferred.is_empty()
    }

    /// True if the old route from distance `s` to its point `c` enters what `event` adds.
    fn crosses(&self, event: &Event, s: f64, c: usize) -> bool {
        let (i, t) = self.locate(s);
        let (a, b) = (self.route[i], self.route[i + 1]);
        let here = Point::new(a.x + t * (b.x - a.x), a.y + t * (b.y - a.y));
        let legs = std::iter::once((here, b))
            .chain((i + 1..c).map(|k| (self.route[k], self.route[k + 1])))
            .take(c - i);
        let legs: Vec<(Point, Point)> = legs.collect();
        match event.change() {
            Change::Radar(r) => {
                let center = Point::new(r.center[0], r.center[1]);
                let radius = self.base.radar_area_radius(r);
                legs.iter()
                    .any(|&(a, b)| geom::segment_enters_circle(a, b, center, radius))
            }
            Change::NoFly(z) => {
                let pts = z.points();
                let m = self.base.zone_margin_cells(z);
                legs.iter().any(|&(a, b)| {
                    geom::segment_touches_polygon(a, b, &pts)
                        || (m > 0.0 && geom::segment_polygon_dist(a, b, &pts) < m)
                })
            }
            Change::RemoveRadar(_) => false,
        }
    }

    /// True if the old route from distance `s` to the target enters what `event` adds.
    fn remaining_crosses(&self, event: &Event, s: f64) -> bool {
        self.crosses(event, s, self.route.len() - 1)
    }

    /// The continuation of least exposure from the route's point `c` (and the heading of the
    /// move into it) against every radar known now.
    fn least_exposure(&self, c: usize) -> Option<Vec<Point>> {
        let lattice = self.world.lattice();
        let (a, b) = (self.route[c - 1], self.route[c]);
        let step = ((b.x - a.x).round() as i32, (b.y - a.y).round() as i32);
        let heading = lattice.dirs.iter().position(|&d| d == step)? as u8;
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
            heading,
            cell(self.base.target_point()),
        );
        space
            .route()
            .map(|cells| cells.iter().map(|&k| lattice.point(k)).collect())
    }

    /// The flown path so far, cells: the route up to the UAV's position.
    pub fn flown(&self) -> Vec<Point> {
        let (i, _) = self.locate(self.flown_km);
        let (here, _) = self.position();
        let mut out: Vec<Point> = self.route[..=i].to_vec();
        if out.last() != Some(&here) {
            out.push(here);
        }
        out
    }

    /// The independent check of the flown path (the whole route once arrived).
    pub fn check(&self) -> FlownCheck {
        check_flown(&self.base, &self.radars, &self.zones, &self.flown())
    }

    /// The events as they happened so far.
    pub fn records(&self) -> &[EventRecord] {
        &self.records
    }

    /// The flight's record.
    pub fn report(&self) -> FlightReport {
        let km = self.base.map.cell_km;
        let flown = self.flown();
        let checked = self.check();
        let unavoidable = self
            .records
            .iter()
            .any(|r| r.status == EventStatus::Unavoidable);
        FlightReport {
            scenario: self.base.name.clone(),
            planner: self.options.replanner.name(),
            seed: self.options.seed,
            status: match (self.arrived(), unavoidable) {
                (false, _) => "in_flight",
                (true, true) => "unavoidable",
                (true, false) => "arrived",
            },
            flown_waypoints_km: flown.iter().map(|p| [p.x * km, p.y * km]).collect(),
            flown_waypoints: flown.iter().copied().map(xy).collect(),
            flown_length_km: self.flown_km,
            planned_length_km: self.planned_km,
            route: self.route.iter().copied().map(xy).collect(),
            feasible: checked.feasible && self.arrived(),
            violations: checked.violations,
            reaction_s: self.options.reaction_s,
            sensor_range_km: self.options.sensor_range_km,
            events: self.records.clone(),
        }
    }

    /// The world as the UAV knows it now (its start the last commit point).
    pub fn world(&self) -> &World {
        &self.world
    }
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
