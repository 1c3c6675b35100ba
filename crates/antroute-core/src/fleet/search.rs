//! The space-time search of one member: the exact A* over timed labels of its own graph (the
//! world's `planner::graph::Graph`: the flat (cell, heading) lattice or the 3D one over terrain),
//! where a move may be refused by the others' timed routes (reservations: prioritised planning)
//! or by constraints (conflict-based search).
//!
//! A member flies at a constant speed and never waits, so the time at a state is the 3D length
//! flown to it over the speed: a label is (state, cost g, km flown, parent label). A move from a
//! label at time t_a to a state reached at t_b is refused when, at some moment of [t_a, t_b]
//! while the reserved member is in the air, the move is strictly closer than `separation_km`
//! (+ `SEPARATION_SLACK_KM`) to a reservation, or when a constraint forbids it (the move
//! starting at t_a, or the member being at the state at t_b). Dominance, exact:
//! - labels at one state at one time (km flown equal within 1e-9) have the same futures: the
//!   cheaper is kept;
//! - a label is free when nothing can refuse a move from it or after it: it is past the horizon
//!   (the latest time a reservation or constraint covers), or every reservation is out of its
//!   reach (`approach::out_of_reach`: no flight from it at its speed comes within the
//!   separation of the reservation) and no constrained place can be reached within its window.
//!   A free label completes as cheaply as the state allows, so it dominates every label at its
//!   state of no less cost, whatever its time. Any other later label at a state is kept: another
//!   time may pass where the earlier was refused.
//!
//! The bound is the space's own, or tighter the member's exact unconstrained cost to go
//! (`to_go`, admissible since the rules only take routes away), so the first goal label
//! expanded is the cheapest route that keeps every reservation and constraint. Ties go to fewer
//! conflicts with `Rules::avoid`, then the deeper label, then the older: deterministic. Without
//! reservations that can refuse and without constraints the search is today's,
//! `planner::graph::optimum`, bit for bit.

pub mod approach;
mod group;
mod refusals;
mod to_go;

pub use to_go::{TO_GO_BYTES, ToGo, to_go};

pub use approach::TimedPath;
pub use group::{GroupSearch, group_search};

use crate::error::Result;
use crate::fleet::Member;
use crate::geom::Point;
use crate::planner::graph::{Graph, Optimum, Route, optimum};
use crate::planner::lattice_search::LatticeSpace;
use crate::space::StateSpace;
use crate::space3d::Space3d;
use crate::world::{MAX_PLAN_BYTES, World};
use refusals::{Fx, Refusals, SAME};
use std::cmp::Ordering;
use std::collections::{BinaryHeap, HashMap};
use std::time::Instant;

/// What the planners add to the separation when they refuse a move or find a conflict, km
/// (1 mm): a route they return clears every other by at least this much more than asked, so
/// that the fleet checker's own rounding never finds it closer than the separation.
pub const SEPARATION_SLACK_KM: f64 = 1e-6;

/// Half the width of the time window of a constraint, s. A constraint must forbid exactly the
/// timed move that conflicted: that move re-found by a search starts at the same time up to the
/// rounding of the sum of its legs (below 1e-9 s for flights of hours), and a different timed
/// move of the same places within 1e-6 s of it flies the same leg displaced by less than the
/// speed times 1e-6 s (under 28 mm at the fastest speed allowed, 1e5 km/h): it conflicts too
/// unless the conflict was within that of grazing.
pub const TIME_TOLERANCE_S: f64 = 1e-6;

/// The bytes a label takes in the search: the label (32), its open-list entry (24) and its
/// entry in the map of labels seen (about 32).
pub const LABEL_BYTES: u64 = 88;

/// The default label limit: the labels of one search within a quarter of the plan's memory.
pub const DEFAULT_MAX_LABELS: u64 = MAX_PLAN_BYTES / 4 / LABEL_BYTES;

/// A place of a member's graph: a map cell and an altitude (m AMSL over terrain, 0 on the flat
/// map). A move is named by the places it joins, whatever the heading it arrived with: two
/// such moves are the same motion.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Place {
    pub cell: u32,
    altitude_bits: u64,
}

impl Place {
    pub fn new(cell: usize, altitude_m: f64) -> Place {
        Place {
            cell: cell as u32,
            altitude_bits: altitude_m.to_bits(),
        }
    }

    /// The altitude, m (0 on the flat map).
    pub fn altitude_m(&self) -> f64 {
        f64::from_bits(self.altitude_bits)
    }
}

/// A constraint of conflict-based search. With `from`: the member may not make the move from
/// `from` to `to` starting at a time within `[t0_s, t1_s)`; without: it may not be at `to` at a
/// time within `[t0_s, t1_s]` (arrive there by a move, or leave from there if it is its start).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Constraint {
    pub from: Option<Place>,
    pub to: Place,
    pub t0_s: f64,
    pub t1_s: f64,
}

/// What a member's search must keep clear of.
#[derive(Debug, Clone, Copy)]
pub struct Rules<'a> {
    /// The timed routes of the members planned before (prioritised planning).
    pub reservations: &'a [TimedPath],
    /// The least distance to a reservation, km; 0: reservations refuse nothing.
    pub separation_km: f64,
    /// The moves this member may not make (conflict-based search).
    pub constraints: &'a [Constraint],
    /// Timed routes to keep clear of where it costs nothing: among routes of equal cost the
    /// search prefers the one with fewer moves closer than `separation_km` to them (conflict-
    /// based search's other members, its conflict-avoidance tie-break); they refuse nothing.
    pub avoid: &'a [TimedPath],
    /// The most labels the search may make before it stops (`Stop::MaxLabels`).
    pub max_labels: u64,
    /// The member's exact unconstrained cost to go (`to_go`), the search's bound when given
    /// (else the space's own): far tighter, so that far fewer labels are made.
    pub to_go: Option<&'a ToGo>,
}

impl Rules<'_> {
    /// Nothing to keep clear of: the search is the member's unconstrained optimum.
    pub fn none() -> Rules<'static> {
        Rules {
            reservations: &[],
            separation_km: 0.0,
            constraints: &[],
            avoid: &[],
            max_labels: DEFAULT_MAX_LABELS,
            to_go: None,
        }
    }

    fn is_free(&self) -> bool {
        self.constraints.is_empty()
            && (self.separation_km <= 0.0
                || (self.reservations.is_empty() && self.avoid.is_empty()))
    }
}

/// Why a search or a fleet planner stopped before it finished.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stop {
    /// A member's search made `max_labels` labels.
    MaxLabels,
    /// Conflict-based search made `max_nodes` high-level nodes.
    MaxNodes,
    /// The deadline passed.
    TimeLimit,
    /// The caller said stop (Ctrl-C, an observer).
    Interrupted,
}

impl Stop {
    /// The parameter that bounded the run.
    pub fn key(&self) -> &'static str {
        match self {
            Stop::MaxLabels => "max_labels",
            Stop::MaxNodes => "max_nodes",
            Stop::TimeLimit => "time_limit_s",
            Stop::Interrupted => "interrupted",
        }
    }
}

/// The work a fleet's searches may do: a deadline and a closure asked after every expansion
/// (a planner's `executor::Rounds::tick`, so that an observer and Ctrl-C reach the search).
pub struct Budget<'a> {
    deadline: Option<Instant>,
    go_on: &'a mut dyn FnMut() -> bool,
    stopped: Option<Stop>,
    expanded: u64,
}

impl<'a> Budget<'a> {
    pub fn new(deadline: Option<Instant>, go_on: &'a mut dyn FnMut() -> bool) -> Budget<'a> {
        Budget {
            deadline,
            go_on,
            stopped: None,
            expanded: 0,
        }
    }

    /// Counts an expansion; false once the deadline passed (looked at every 1024) or the
    /// closure said stop.
    pub fn tick(&mut self) -> bool {
        if self.stopped.is_some() {
            return false;
        }
        self.expanded += 1;
        if !(self.go_on)() {
            // the closure also stops at the deadline (`executor::Rounds` checks it at the end of
            // each round): past it, the stop is the time limit, not an interruption
            self.check_deadline();
            self.stopped.get_or_insert(Stop::Interrupted);
        } else if self.expanded.is_multiple_of(1024) {
            self.check_deadline();
        }
        self.stopped.is_none()
    }

    /// False once the deadline passed or the run was stopped (between a planner's searches).
    pub fn in_time(&mut self) -> bool {
        self.check_deadline();
        self.stopped.is_none()
    }

    fn check_deadline(&mut self) {
        if self.stopped.is_none() && self.deadline.is_some_and(|d| Instant::now() >= d) {
            self.stopped = Some(Stop::TimeLimit);
        }
    }

    /// Why the budget ended the run, if it did.
    pub fn stopped(&self) -> Option<Stop> {
        self.stopped
    }

    /// The expansions counted so far (labels, or the unconstrained search's states).
    pub fn expanded(&self) -> u64 {
        self.expanded
    }
}

/// A member's route found by its search: the route (as `optimum` gives it), its timed path,
/// the place of every waypoint.
#[derive(Debug, Clone, PartialEq)]
pub struct Planned {
    pub route: Route,
    pub path: TimedPath,
    pub places: Vec<Place>,
}

/// How a member's search ended.
#[derive(Debug, Clone, PartialEq)]
pub enum MemberSearch {
    Found(Planned),
    /// No route of the member's graph keeps the rules: proven by the search.
    NoPath,
    Stopped(Stop),
}

/// The cheapest route of `member` over `graph` (its world's) that keeps `rules`, each expansion
/// counted by `budget`. Without reservations that can refuse a move and without constraints,
/// `planner::graph::optimum` itself.
pub fn search(
    member: &Member,
    graph: &Graph,
    rules: &Rules<'_>,
    budget: &mut Budget<'_>,
) -> Result<MemberSearch> {
    let world = &member.world;
    let stop =
        |budget: &Budget<'_>| MemberSearch::Stopped(budget.stopped().unwrap_or(Stop::Interrupted));
    if rules.is_free() {
        return Ok(match optimum(world, graph, || budget.tick())? {
            Optimum::Found(route) => MemberSearch::Found(planned(member, route)),
            Optimum::NoPath => MemberSearch::NoPath,
            Optimum::Stopped => stop(budget),
        });
    }
    let found = match graph {
        Graph::Flat => match LatticeSpace::new(world, None) {
            Some(space) => labels(&space, member, rules, budget),
            None => Labelled::NoPath,
        },
        Graph::Terrain(setup) => labels(&Space3d::new(world, setup)?, member, rules, budget),
    };
    Ok(match found {
        Labelled::Found(route) => MemberSearch::Found(planned(member, route)),
        Labelled::NoPath => MemberSearch::NoPath,
        Labelled::Full => MemberSearch::Stopped(Stop::MaxLabels),
        Labelled::Stopped => stop(budget),
    })
}

/// The position of a waypoint, km: the cell's centre times the cell size, the altitude in km
/// over terrain (0 on the flat map).
pub fn position_km(waypoint: Point, altitude_m: f64, cell_km: f64) -> [f64; 3] {
    [
        waypoint.x * cell_km,
        waypoint.y * cell_km,
        altitude_m / 1000.0,
    ]
}

use crate::geom::distance_3d as distance_km;

/// The time at a point `flown_km` along the route of a member, s.
fn time_at(member: &Member, flown_km: f64) -> f64 {
    member.departure_s + flown_km / member.speed_kmh * 3600.0
}

/// A route with its timed path and places, its times summed leg by leg as the search sums them.
pub fn planned(member: &Member, route: Route) -> Planned {
    let lattice = member.world.lattice();
    let cell_km = member.world.scenario().map.cell_km;
    let altitude = |i: usize| route.altitudes_m.as_ref().map_or(0.0, |z| z[i]);
    let points_km: Vec<[f64; 3]> = (0..route.waypoints.len())
        .map(|i| position_km(route.waypoints[i], altitude(i), cell_km))
        .collect();
    let mut flown = 0.0;
    let times_s = (0..points_km.len())
        .map(|i| {
            if i > 0 {
                flown += distance_km(points_km[i - 1], points_km[i]);
            }
            time_at(member, flown)
        })
        .collect();
    let places = route
        .waypoints
        .iter()
        .enumerate()
        .map(|(i, p)| Place::new(lattice.index([p.x as i64, p.y as i64]), altitude(i)))
        .collect();
    Planned {
        route,
        path: TimedPath { points_km, times_s },
        places,
    }
}

/// What a space's states are as places: the map cell and the altitude of a state, and of the
/// start point (which is no state).
trait Placed: StateSpace {
    fn cell_of(&self, state: usize) -> usize;
    /// m AMSL over terrain; None on the flat map (altitude 0, no altitudes in the route).
    fn altitude_of(&self, state: usize) -> Option<f64>;
    fn start_altitude(&self) -> Option<f64>;
}

impl Placed for LatticeSpace<'_> {
    fn cell_of(&self, state: usize) -> usize {
        self.cell(state)
    }
    fn altitude_of(&self, _: usize) -> Option<f64> {
        None
    }
    fn start_altitude(&self) -> Option<f64> {
        None
    }
}

impl Placed for Space3d<'_> {
    fn cell_of(&self, state: usize) -> usize {
        self.cell(state)
    }
    fn altitude_of(&self, state: usize) -> Option<f64> {
        Some(self.altitude_m(state))
    }
    fn start_altitude(&self) -> Option<f64> {
        Some(self.start_altitude_m())
    }
}

/// The start point's label state.
const START: u32 = u32::MAX;

#[derive(Debug, Clone, Copy)]
struct Label {
    state: u32,
    parent: u32,
    g: f64,
    flown_km: f64,
    /// Moves so far closer than the separation to a route of `Rules::avoid`.
    conflicts: u32,
    /// Nothing can refuse a move from this label or any after it (`Refusals::free`).
    free: bool,
}

/// An open label: smallest f first, among equal f the fewer conflicts with the routes to
/// avoid, then the larger g (the deeper), then the smaller label index, so that the search is
/// deterministic.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Open {
    f: f64,
    conflicts: u32,
    g: f64,
    label: u32,
}

impl Eq for Open {}

impl Ord for Open {
    fn cmp(&self, other: &Self) -> Ordering {
        other
            .f
            .total_cmp(&self.f)
            .then(other.conflicts.cmp(&self.conflicts))
            .then(self.g.total_cmp(&other.g))
            .then(other.label.cmp(&self.label))
    }
}

impl PartialOrd for Open {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

enum Labelled {
    Found(Route),
    NoPath,
    /// The label limit was reached.
    Full,
    /// The budget said stop.
    Stopped,
}

/// The label A* over `space` (see the module's doc).
fn labels<S: Placed>(
    space: &S,
    member: &Member,
    rules: &Rules<'_>,
    budget: &mut Budget<'_>,
) -> Labelled {
    let world: &World = &member.world;
    let lattice = world.lattice();
    let cell_km = world.scenario().map.cell_km;
    let n = space.state_count();
    assert!(n < START as usize, "state space too large for u32 labels");
    let position = |cell: usize, altitude: Option<f64>| {
        position_km(lattice.point(cell), altitude.unwrap_or(0.0), cell_km)
    };
    let start_cell = world.start_index();
    let start_place = Place::new(start_cell, space.start_altitude().unwrap_or(0.0));
    let start_pos = position(start_cell, space.start_altitude());
    let place_of = |s: usize| Place::new(space.cell_of(s), space.altitude_of(s).unwrap_or(0.0));
    let refusals = Refusals::of(rules, member.speed_kmh / 3600.0, |p: Place| {
        let altitude = space.start_altitude().map(|_| p.altitude_m());
        position(p.cell as usize, altitude)
    });

    // the least cost of a free label expanded at a state: a label there at no less cost is
    // dominated (nothing can refuse a move of the free one's, so it completes no dearer)
    let mut settled: HashMap<u32, f64, Fx> = HashMap::default();
    let dominated = |settled: &HashMap<u32, f64, Fx>, s: usize, g: f64| {
        settled.get(&(s as u32)).is_some_and(|&first| g >= first)
    };
    // the least cost of a label at a (state, km flown): labels at one state at one time have
    // the same futures, so the cheaper one dominates (equal within `SAME`: the same legs summed
    // in another order)
    let mut seen: HashMap<(u32, i64), f64, Fx> = HashMap::default();
    let quantum = |v: f64| (v / SAME).round() as i64;
    if refusals.forbids_at(start_place, member.departure_s) {
        return Labelled::NoPath;
    }
    let mut labels = vec![Label {
        state: START,
        parent: START,
        g: 0.0,
        flown_km: 0.0,
        conflicts: 0,
        free: refusals.free(start_pos, member.departure_s),
    }];
    let avoid = if rules.separation_km > 0.0 {
        rules.avoid
    } else {
        &[]
    };
    let bound = |s: usize| {
        rules
            .to_go
            .map_or_else(|| space.lower_bound(s), |t| t.costs[s])
    };
    let start_bound = rules
        .to_go
        .map_or_else(|| space.start_lower_bound(), |t| t.start);
    if start_bound == f64::INFINITY {
        return Labelled::NoPath;
    }
    let mut open = BinaryHeap::new();
    open.push(Open {
        f: start_bound,
        conflicts: 0,
        g: 0.0,
        label: 0,
    });
    let mut out = Vec::with_capacity(32);
    while let Some(Open { label, .. }) = open.pop() {
        let here = labels[label as usize];
        let state = here.state as usize;
        let ta = time_at(member, here.flown_km);
        let (pa, place_a) = if here.state == START {
            (start_pos, start_place)
        } else {
            (
                position(space.cell_of(state), space.altitude_of(state)),
                place_of(state),
            )
        };
        let mut free = here.free;
        if here.state != START {
            if dominated(&settled, state, here.g)
                || seen
                    .get(&(here.state, quantum(here.flown_km)))
                    .is_some_and(|&least| least < here.g - SAME)
            {
                continue;
            }
            if space.is_goal(state) {
                return Labelled::Found(route_of(space, &labels, label, here.g));
            }
            free = free || refusals.free(pa, ta);
            if free {
                settled.insert(here.state, here.g);
            }
        }
        if !budget.tick() {
            return Labelled::Stopped;
        }
        out.clear();
        if here.state == START {
            space.start_states(&mut out);
        } else {
            space.successors(state, &mut out);
        }
        for &(next, cost) in &out {
            let g = here.g + cost;
            if dominated(&settled, next, g) {
                continue;
            }
            let pb = position(space.cell_of(next), space.altitude_of(next));
            let flown_km = here.flown_km + distance_km(pa, pb);
            let tb = time_at(member, flown_km);
            if !free && refusals.refuses((pa, ta, place_a), (pb, tb, place_of(next))) {
                continue;
            }
            let h = bound(next);
            if h == f64::INFINITY {
                continue;
            }
            let key = (next as u32, quantum(flown_km));
            if seen.get(&key).is_some_and(|&least| g >= least - SAME) {
                continue;
            }
            seen.insert(key, g);
            if labels.len() as u64 >= rules.max_labels {
                return Labelled::Full;
            }
            let conflicts = here.conflicts
                + avoid
                    .iter()
                    .filter(|r| approach::leg_conflicts((pa, ta), (pb, tb), r, refusals.radius_km))
                    .count() as u32;
            open.push(Open {
                f: g + h,
                conflicts,
                g,
                label: labels.len() as u32,
            });
            labels.push(Label {
                state: next as u32,
                parent: label,
                g,
                flown_km,
                conflicts,
                free,
            });
        }
    }
    Labelled::NoPath
}

/// The route through the labels from the start to `last`, with its cost.
fn route_of<S: Placed>(space: &S, labels: &[Label], last: u32, cost: f64) -> Route {
    let mut states = Vec::new();
    let mut l = last;
    while labels[l as usize].state != START {
        states.push(labels[l as usize].state as usize);
        l = labels[l as usize].parent;
    }
    states.reverse();
    route_of_states(space, &states, cost)
}

/// The route through `states` from the start, with its cost.
fn route_of_states<S: Placed + ?Sized>(space: &S, states: &[usize], cost: f64) -> Route {
    let altitudes_m = space.start_altitude().map(|z0| {
        std::iter::once(z0)
            .chain(states.iter().map(|&s| space.altitude_of(s).unwrap_or(0.0)))
            .collect()
    });
    Route {
        waypoints: space.waypoints(states),
        altitudes_m,
        cost,
    }
}
