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
//! Over terrain (`[terrain]`) the route is 3D (lattice points and their altitudes, m AMSL): it
//! is planned, and replanned, over the 3D lattice (`space3d`), from the commit state (cell,
//! heading of the move into it, and the altitude the old route has there), pop-up radars take
//! `height_m` and are masked by the terrain, and the flown path is measured by the 3D checker
//! (`check::check_flown_3d`). Distances along the flight (`at_km`, flown, commit) are ground
//! distances, flat or not (`track`).

pub mod check;
pub mod exposure;
mod exposure3d;
mod record;
mod replan;
mod terrain;
mod track;
mod updates;

pub use record::{EventRecord, EventStatus, FlightReport};
pub use replan::{ChangedArea, Replanner, STRATEGIES, Strategy};

use crate::error::{Error, Result};
use crate::geom::{self, Point};
use crate::planner::lattice::shortest_route;
use crate::scenario::{Change, Event, NoFlyZone, RadarSpec, Scenario};
use crate::space3d::Setup3d;
use crate::threat::Radar;
use crate::world::World;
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
    /// Over terrain: the 3D set-up of the world's radars, its start altitude the last commit
    /// point's.
    setup: Option<Setup3d>,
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
}

#[derive(Debug, Clone)]
enum Deferred {
    Radar(RadarSpec, usize),
    Zone(NoFlyZone),
}

/// A continuation of least exposure: its points, their altitudes over terrain, and whether a
/// known radar sees it inside its area.
type Continuation = (Vec<Point>, Option<Vec<f64>>, bool);

fn xy(p: Point) -> [f64; 2] {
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
    /// scenario's events, refusing one beyond that route (`event[i].at_km`). No route: an error
    /// naming the start.
    pub fn new(scenario: Scenario, options: FlightOptions) -> Result<Flight> {
        scenario.validate(&scenario.name)?;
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
        let setup = Setup3d::from_scenario(world.scenario())?;
        let mut engine = Engine::new(options.replanner.clone());
        let planned = engine.plan(&world, setup.as_ref(), options.seed, true)?;
        let Some(route) = planned.route else {
            return Err(Error::scenario(
                &scenario.name,
                "start",
                "no feasible route from the start to the target before take-off: nothing to fly",
            ));
        };
        if let (Some(setup), Some(z)) = (&setup, &planned.altitudes) {
            terrain::verified(&world, setup, engine.replanner.name(), &route, z)?;
        }
        let track = Track::new(route, planned.altitudes, scenario.map.cell_km);
        if setup.is_some() != track.alts.is_some() {
            return Err(Error::Internal(
                "a flight's plan has altitudes exactly when its scenario has [terrain]".into(),
            ));
        }
        let planned_km = track.km();
        scenario.check_event_distances(planned_km, &scenario.name)?;
        let events = scenario.events.clone();
        Ok(Flight {
            world_radars: (0..scenario.radars.len()).collect(),
            pending: (0..events.len()).collect(),
            events,
            radars: known_from_start(&scenario.radars),
            zones: known_from_start(&scenario.no_fly),
            base: scenario,
            options,
            engine,
            world,
            setup,
            track,
            flown_km: 0.0,
            planned_km,
            records: Vec::new(),
            deferred: Vec::new(),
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
    /// radar with a sensor range, once the UAV is within that range of its centre after that
    /// (horizontal distance, over terrain too).
    fn known_at(&self, e: &Event) -> Option<f64> {
        let from = e.at_km.max(self.flown_km);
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
        let last = self.track.last();
        let reaction_km = self.base.uav.speed_kmh * self.options.reaction_s / 3600.0;
        let c = (self.track.beyond(s + reaction_km) + 1).min(last);
        let commit = self.track.points[c];
        let commit_heading = self.track.heading_into(c);
        let commit_alt = self.track.alts.as_ref().map(|z| z[c]);
        let (route_before, before_alts) = self.track.onward(c);
        let mut record = EventRecord {
            index: e,
            kind: record::kind_of(&event),
            at_km: event.at_km,
            known_at_km: Some(s),
            status: EventStatus::Replanned,
            position: Some(xy(position)),
            heading_deg: Some(heading),
            altitude_m: self.track.altitude_at(s),
            replan_ms: None,
            late: false,
            commit_at_km: Some(self.track.cum(c)),
            commit_point: Some(xy(commit)),
            commit_heading_deg: Some(commit_heading),
            commit_altitude_m: commit_alt,
            route_before,
            route_before_altitudes_m: before_alts,
            route_after: Vec::new(),
            route_after_altitudes_m: Vec::new(),
            before_km: Some(self.remaining_km(c)),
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
            record.route_after_altitudes_m = record.route_before_altitudes_m.clone();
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
        if let Some(setup) = self.setup.as_mut() {
            // the set-up of the world's radars now, from the commit altitude (what the world's
            // kept 3D set-ups are keyed by leaves the start out: `Setup3d::key`)
            setup.antenna_m = Setup3d::antenna_heights(self.world.scenario());
            setup.params.start_alt_m = commit_alt;
        }
        let mut planned = if updated {
            self.engine.changed(&self.world, area);
            let setup = self.setup.as_ref();
            Some(
                self.engine
                    .plan(&self.world, setup, self.options.seed, false)?,
            )
        } else {
            None
        };
        record.iterations = planned.as_ref().and_then(|p| p.iterations);
        if let Some(p) = planned.as_mut() {
            record.convergence = std::mem::take(&mut p.convergence);
        }
        let feasible = planned.and_then(|p| p.route.map(|r| (r, p.altitudes)));
        let replanned = feasible.is_some();
        let (continuation, exposed) = match feasible {
            Some((route, alts)) => (Some((route, alts)), false),
            None => match self.least_exposure(c)? {
                Some((route, alts, exposed)) => (Some((route, alts)), exposed),
                None => (None, true),
            },
        };
        // from the event to the committed route, the search of least exposure included
        let replan_ms = started.elapsed().as_secs_f64() * 1e3;
        record.replan_ms = Some(replan_ms);
        record.late = replan_ms > self.options.reaction_s * 1e3;
        if replanned && let (Some((route, alts)), Some(setup)) = (&continuation, &self.setup) {
            // every route called feasible is the independent checkers' to judge
            let z = alts.as_deref().unwrap_or_default();
            terrain::verified(&self.world, setup, self.engine.replanner.name(), route, z)?;
        }
        if crossed || exposed {
            record.status = EventStatus::Unavoidable;
        }
        if let Some((next, alts)) = continuation {
            if next.first() != Some(&commit)
                || alts.as_ref().and_then(|z| z.first()) != commit_alt.as_ref()
            {
                return Err(Error::Internal(format!(
                    "a replan started at {:?} (altitude {:?}), not at the commit point {commit:?} \
                     ({commit_alt:?})",
                    next.first(),
                    alts.as_ref().and_then(|z| z.first()),
                )));
            }
            self.track.switch(c, next, alts);
        }
        (record.route_after, record.route_after_altitudes_m) = self.track.onward(c);
        record.after_km = Some(self.remaining_km(c));
        if self.options.certify && updated {
            record.optimal_km = self.optimum_km()?;
            record.gap_to_optimal = record
                .optimal_km
                .zip(record.after_km)
                .map(|(o, a)| a / o - 1.0);
        }
        self.records.push(record);
        Ok(())
    }

    /// Length of the route from its point `c` to the target, km: ground length, or over terrain
    /// the 3D length (the objective of the 3D lattice).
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

    /// The optimum from the world's start (the commit state), km: ground length, over terrain
    /// the 3D optimum's cost (its 3D length); None when there is none.
    fn optimum_km(&self) -> Result<Option<f64>> {
        let km = self.base.map.cell_km;
        Ok(match &self.setup {
            None => shortest_route(&self.world, None).map(|(_, cells)| cells * km),
            Some(setup) => match crate::space3d::optimal(&self.world, setup, || true)? {
                crate::space3d::Planned3d::Found(r) => Some(r.cost),
                _ => None,
            },
        })
    }

    /// True if the old route from distance `s` to its point `c` enters what `event` adds: over
    /// terrain, a pop-up radar's area where it sees the route (the 3D checker's sight).
    fn crosses(&self, event: &Event, s: f64, c: usize) -> bool {
        let (points, alts, _) = self.track.part(s, self.track.cum(c));
        let legs = || points.windows(2).map(|w| (w[0], w[1]));
        match event.change() {
            Change::Radar(r) => match &self.setup {
                Some(setup) => check::seen_by(&self.base, setup, r, &points, &alts) > 0,
                None => {
                    let center = Point::new(r.center[0], r.center[1]);
                    let radius = self.base.radar_area_radius(r);
                    legs().any(|(a, b)| geom::segment_enters_circle(a, b, center, radius))
                }
            },
            Change::NoFly(z) => {
                let pts = z.points();
                let m = self.base.zone_margin_cells(z);
                legs().any(|(a, b)| {
                    geom::segment_touches_polygon(a, b, &pts)
                        || (m > 0.0 && geom::segment_polygon_dist(a, b, &pts) < m)
                })
            }
            Change::RemoveRadar(_) => false,
        }
    }

    /// True if the old route from distance `s` to the target enters what `event` adds.
    fn remaining_crosses(&self, event: &Event, s: f64) -> bool {
        self.crosses(event, s, self.track.last())
    }

    /// The continuation of least exposure from the route's point `c` (and the heading of the
    /// move into it; over terrain, its altitude) against every radar known now: its points,
    /// their altitudes over terrain, and whether a radar sees it inside its area (flat: always,
    /// since it is only asked for when no feasible route is left).
    fn least_exposure(&self, c: usize) -> Result<Option<Continuation>> {
        if let Some(setup) = &self.setup {
            return self.least_exposure_3d(setup, c);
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
        Ok(space.route().map(|cells| {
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
        self.setup
            .as_ref()
            .map(|_| self.track.flown(self.flown_km).1)
    }

    /// The independent check of the flown path (the whole route once arrived): over terrain,
    /// the 3D one (`check::check_flown_3d`).
    pub fn check(&self) -> FlownCheck {
        self.checked().0
    }

    /// `check`, with the 3D checker's measures over terrain.
    fn checked(&self) -> (FlownCheck, Option<crate::space3d::Check3d>) {
        let Some(setup) = &self.setup else {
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
            flown_altitudes_m: self.setup.as_ref().map(|_| flown_alts),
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
            events: self.records.clone(),
        }
    }

    /// The world as the UAV knows it now (its start the last commit point).
    pub fn world(&self) -> &World {
        &self.world
    }

    /// Over terrain: the 3D set-up of the world now (its start altitude the last commit
    /// point's); None on flat scenarios.
    pub fn setup(&self) -> Option<&Setup3d> {
        self.setup.as_ref()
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
