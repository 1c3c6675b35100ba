//! The fleet's colony (`colony`): one ant colony per member, coupled at iteration boundaries
//! by the others' best timed routes as a reservation mask in the step (`aco::plan_coupled`,
//! `ReservationMask`), then its local improvement, and the exact repair of what still
//! conflicts (docs/design-multi-uav.md, "The colony, one per member").
//!
//! - Without coupling (one member, or `separation_km = 0`, where nothing can refuse a move)
//!   every member is planned by today's colony (`aco`) with the fleet's seed: a fleet of one
//!   walks today's walk bit for bit and gets today's route.
//! - Coupled, member k's colony runs with streams keyed by member (`aco::member_seed`: member 0
//!   keeps the seed's own), and at iteration i its walks refuse every move that comes within the
//!   separation of another member's best timed route of iteration i - 1 (exactly: the
//!   closest approach on each common time piece, `approach::leg_conflicts`, behind a per-cell
//!   index of time intervals that passes over the moves out of every reservation's reach).
//! - Local improvement: each member's best route improved by today's corridor search
//!   (`aco::refine`), kept only where it stays clear of every other member's timed route; then
//!   each member in turn replaced by its exact space-time search against the others' routes
//!   (`search::search` with them as reservations) where that is cheaper, until a round changes
//!   nothing.
//! - Exactness: the mask keeps a colony clear of what it saw, but the others moved since, so
//!   the routes are checked pair by pair; a member in conflict is planned again by the exact
//!   search with every other member's route as a reservation (prioritised repair, the later
//!   member of the pair first), and where neither member of a pair can be, the whole fleet by
//!   `prioritised`. The fleet checker has the last word (`fleet::plan`).

use super::{FleetPlan, FleetRules, FleetStatus, ToGoCache, graphs, prioritised};
use crate::error::Result;
use crate::fleet::Member;
use crate::fleet::search::{
    self, Budget, MemberSearch, Planned, Rules, SEPARATION_SLACK_KM, TimedPath, approach,
    position_km,
};
use crate::geom::{Point, distance_3d};
use crate::planner::aco::{self, AcoParams, ColonySpace, Couple, StepMask};
use crate::planner::colony_planner;
use crate::planner::colony3d::{self, Colony3d};
use crate::planner::graph::{Graph, Route};
use crate::space3d::Space3d;
use crate::world::World;
use std::time::Instant;

/// Rounds of the exact improvement at most (each one member after the other; it ends sooner
/// when a round improves nothing).
const IMPROVEMENT_ROUNDS: usize = 8;

/// Orders prioritised planning tries where the repair of a conflicting pair is stuck.
const FALLBACK_ORDERS: usize = 8;

/// What the fleet's colony did, beside its plan: the members' colony routes and which the
/// exact search planned again.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ColonyWork {
    /// Members whose refined route was kept (it stayed clear of the others).
    pub refined: Vec<usize>,
    /// Members planned again by the exact search because their route conflicted.
    pub repaired: Vec<usize>,
    /// Members whose route the exact improvement made cheaper.
    pub improved: Vec<usize>,
    /// The sum of the members' costs before the exact improvement (the colonies' routes,
    /// refined and repaired), where every member had one.
    pub colony_sum_cost: Option<f64>,
    /// Whether the repair was stuck (neither member of a conflicting pair could be planned
    /// clear of the others) and the fleet was planned by `prioritised` instead.
    pub fell_back: bool,
}

/// How the fleet's colony runs besides the colonies' parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ColonyBounds {
    /// The threads the members' colonies run on (the plan is the same on any number).
    pub threads: usize,
    /// When the colonies stop (their best routes so far are then repaired and improved as the
    /// search budget allows).
    pub deadline: Option<Instant>,
    /// Whether the exact improvement runs after the colonies.
    pub improve: bool,
}

impl Default for ColonyBounds {
    fn default() -> Self {
        ColonyBounds {
            threads: 1,
            deadline: None,
            improve: true,
        }
    }
}

/// The fleet's colony over `members` with `params` (the colony's, as `aco` takes them) and
/// `seed`, run as `bounds` says, its exact repair and improvement counted by `budget`.
pub fn colony(
    members: &[Member],
    rules: &FleetRules,
    params: &AcoParams,
    seed: u64,
    bounds: ColonyBounds,
    budget: &mut Budget<'_>,
) -> Result<(FleetPlan, ColonyWork)> {
    let ColonyBounds {
        threads,
        deadline,
        improve,
    } = bounds;
    let n = members.len();
    if n <= 1 || rules.separation_km <= 0.0 {
        return alone(members, rules, params, seed, budget);
    }
    let graphs = graphs(members)?;
    let seeds: Vec<u64> = (0..n).map(|k| aco::member_seed(seed, k)).collect();
    // the colonies stop at the deadline, or when the budget's observer says so (Ctrl-C): asked
    // between their iterations (counted as one expansion each)
    let mut stop = || deadline.is_some_and(|d| Instant::now() >= d) || !budget.tick();
    let routes = match &graphs[0] {
        Graph::Flat => {
            let spaces: Vec<&World> = members.iter().map(|m| &m.world).collect();
            coupled(members, &spaces, params, &seeds, threads, rules, &mut stop)?
        }
        Graph::Terrain(_) => {
            colony3d::check_params(params)?;
            let mut params = params.clone();
            let delta = params.delta.unwrap_or(colony3d::DEFAULT_DELTA);
            params.delta = Some(delta);
            let spaces3d: Vec<Space3d<'_>> = members
                .iter()
                .zip(&graphs)
                .map(|(m, g)| Space3d::new(&m.world, g.setup().expect("a terrain fleet")))
                .collect::<Result<_>>()?;
            let colonies: Vec<Colony3d<'_>> = members
                .iter()
                .zip(&graphs)
                .zip(&spaces3d)
                .map(|((m, g), s)| {
                    let key = g.setup().expect("a terrain fleet").key();
                    Colony3d::new(&m.world, s, key, delta)
                })
                .collect();
            let spaces: Vec<&Colony3d<'_>> = colonies.iter().collect();
            coupled(members, &spaces, &params, &seeds, threads, rules, &mut stop)?
        }
    };
    finish(members, &graphs, rules, routes, improve, seed, budget)
}

/// Each member by today's colony, alone, with the fleet's seed (no coupling: nothing can
/// refuse a move).
fn alone(
    members: &[Member],
    rules: &FleetRules,
    params: &AcoParams,
    seed: u64,
    budget: &mut Budget<'_>,
) -> Result<(FleetPlan, ColonyWork)> {
    let n = members.len();
    let mut planned = Vec::with_capacity(n);
    for (k, m) in members.iter().enumerate() {
        if !budget.in_time() {
            let status = FleetStatus::Stopped {
                stop: budget.stopped().unwrap_or(search::Stop::Interrupted),
                lower_bound: None,
                nodes: 0,
            };
            return Ok((
                FleetPlan::ended(status, n, 0, budget.expanded()),
                ColonyWork::default(),
            ));
        }
        // what `aco` plans for the member's world
        let observer = &mut crate::executor::NoObserver;
        let r = colony_planner::plan(&m.world, params.clone(), seed, observer, Instant::now())?;
        match r.route {
            Some(points) => planned.push(timed(m, points, r.altitudes_m)),
            _ => {
                return Ok((
                    FleetPlan::ended(
                        FleetStatus::NoPath { member: Some(k) },
                        n,
                        0,
                        budget.expanded(),
                    ),
                    ColonyWork::default(),
                ));
            }
        }
    }
    let plan = FleetPlan::found(rules, planned, 0, budget.expanded(), (0..n).collect());
    Ok((plan, ColonyWork::default()))
}

/// A member's route of waypoints (and altitudes over terrain) with its timed path: its cost
/// is its length in cells on the flat map (as the exact search's), its 3D length in km over
/// terrain (the terrain objective with its cost weights at their default 0).
fn timed(member: &Member, waypoints: Vec<Point>, altitudes_m: Option<Vec<f64>>) -> Planned {
    let cell_km = member.world.scenario().map.cell_km;
    let flat = altitudes_m.is_none();
    let points: Vec<[f64; 3]> = waypoints
        .iter()
        .enumerate()
        .map(|(i, &p)| position_km(p, altitudes_m.as_ref().map_or(0.0, |z| z[i]), cell_km))
        .collect();
    let km: f64 = points.windows(2).map(|w| distance_3d(w[0], w[1])).sum();
    let cost = if flat {
        waypoints.windows(2).map(|w| w[0].dist(w[1])).sum()
    } else {
        km
    };
    search::planned(
        member,
        Route {
            waypoints,
            altitudes_m,
            cost,
        },
    )
}

/// The colonies' routes, each as a member's planned route (None where no ant arrived), and
/// the refined ones (None where not refined).
type Found = (Vec<Option<Planned>>, Vec<Option<Planned>>);

/// Runs the coupled colonies over `spaces` (member k's space `spaces[k]`).
fn coupled<S: ColonySpace<D>, const D: usize>(
    members: &[Member],
    spaces: &[&S],
    params: &AcoParams,
    seeds: &[u64],
    threads: usize,
    rules: &FleetRules,
    stop: &mut dyn FnMut() -> bool,
) -> Result<Found> {
    let radius_km = rules.separation_km + SEPARATION_SLACK_KM;
    let as_planned = |k: usize, nodes: &[usize]| -> Planned {
        let space = spaces[k];
        let waypoints = nodes.iter().map(|&c| space.waypoint(c)).collect();
        let altitudes: Option<Vec<f64>> = nodes.iter().map(|&c| space.altitude_m(c)).collect();
        timed(&members[k], waypoints, altitudes)
    };
    let couple: &Couple<'_> = &|k: usize, bests: &[Option<Vec<usize>>]| {
        let paths: Vec<TimedPath> = bests
            .iter()
            .enumerate()
            .filter(|&(j, _)| j != k)
            .filter_map(|(j, b)| b.as_ref().map(|nodes| as_planned(j, nodes).path))
            .collect();
        (!paths.is_empty()).then(|| {
            Box::new(ReservationMask::new(&members[k], paths, radius_km)) as Box<dyn StepMask>
        })
    };
    let routes = aco::plan_coupled(spaces, params, seeds, threads, couple, stop)?;
    let mut walked = Vec::with_capacity(members.len());
    let mut refined = Vec::with_capacity(members.len());
    for (k, r) in routes.into_iter().enumerate() {
        walked.push(r.walked.map(|nodes| as_planned(k, &nodes)));
        refined.push(r.refined.map(|nodes| as_planned(k, &nodes)));
    }
    Ok((walked, refined))
}

/// True if `path` keeps clear of every other member's route of `current` (`k`'s own left out).
fn clear_of_others(path: &TimedPath, k: usize, current: &[Option<Planned>], radius: f64) -> bool {
    current.iter().enumerate().all(|(j, p)| {
        j == k
            || p.as_ref()
                .is_none_or(|p| approach::first_conflict(path, &p.path, radius).is_none())
    })
}

/// The local improvement, the repair and the fleet's plan of the colonies' routes.
fn finish(
    members: &[Member],
    graphs: &[Graph],
    rules: &FleetRules,
    (mut current, refined): Found,
    improve: bool,
    seed: u64,
    budget: &mut Budget<'_>,
) -> Result<(FleetPlan, ColonyWork)> {
    let n = members.len();
    let radius = rules.separation_km + SEPARATION_SLACK_KM;
    let mut work = ColonyWork::default();
    // the refined routes, kept where shorter and clear of the others (in member order)
    for (k, r) in refined.into_iter().enumerate() {
        if let Some(r) = r
            && current[k]
                .as_ref()
                .is_some_and(|c| r.route.cost < c.route.cost - 1e-9)
            && clear_of_others(&r.path, k, &current, radius)
        {
            current[k] = Some(r);
            work.refined.push(k);
        }
    }
    let mut to_go = ToGoCache::new(n, rules.separation_km);
    // the exact search of member k against every other member's current route
    let mut best_response =
        |k: usize, current: &[Option<Planned>], budget: &mut Budget<'_>| -> Result<MemberSearch> {
            let reserved: Vec<TimedPath> = current
                .iter()
                .enumerate()
                .filter(|&(j, _)| j != k)
                .filter_map(|(_, p)| p.as_ref().map(|p| p.path.clone()))
                .collect();
            let member_rules = Rules {
                reservations: &reserved,
                separation_km: rules.separation_km,
                constraints: &[],
                avoid: &[],
                max_labels: rules.max_labels,
                to_go: to_go.get(members, graphs, k, budget)?,
            };
            search::search(&members[k], &graphs[k], &member_rules, budget)
        };
    // repair: a member without a route, then the later member of each conflicting pair (the
    // earlier where the later cannot be), each clear of every other member's route after it
    loop {
        let conflict = (0..n)
            .find(|&k| current[k].is_none())
            .map(|k| (k, k))
            .or_else(|| {
                (0..n).find_map(|i| {
                    (i + 1..n)
                        .find(|&j| {
                            let (p, q) = (current[i].as_ref(), current[j].as_ref());
                            approach::first_conflict(&p.unwrap().path, &q.unwrap().path, radius)
                                .is_some()
                        })
                        .map(|j| (i, j))
                })
            });
        let Some((i, j)) = conflict else {
            break;
        };
        let mut repaired = false;
        for k in if i == j { vec![j] } else { vec![j, i] } {
            match best_response(k, &current, budget)? {
                MemberSearch::Found(p) => {
                    current[k] = Some(p);
                    work.repaired.push(k);
                    repaired = true;
                    break;
                }
                MemberSearch::NoPath => {}
                MemberSearch::Stopped(stop) => return Ok((stopped(stop, n, budget), work)),
            }
        }
        if !repaired {
            // neither can be planned clear of the others as they are: the whole fleet, one
            // member after the other, in the members' order and up to `FALLBACK_ORDERS - 1`
            // others drawn from the seed (prioritised planning, incomplete: it may be blocked)
            let plan = prioritised(members, rules, None, FALLBACK_ORDERS, seed, budget)?;
            work.fell_back = true;
            return Ok((plan, work));
        }
    }
    work.colony_sum_cost = Some(current.iter().flatten().map(|p| p.route.cost).sum());
    // improvement: each member's exact best response to the others, where cheaper
    for _ in 0..if improve { IMPROVEMENT_ROUNDS } else { 0 } {
        let mut changed = false;
        for k in 0..n {
            let cost = current[k].as_ref().expect("repaired").route.cost;
            match best_response(k, &current, budget)? {
                MemberSearch::Found(p) if p.route.cost < cost - 1e-9 => {
                    current[k] = Some(p);
                    if !work.improved.contains(&k) {
                        work.improved.push(k);
                    }
                    changed = true;
                }
                MemberSearch::Found(_) | MemberSearch::NoPath => {}
                MemberSearch::Stopped(stop) => return Ok((stopped(stop, n, budget), work)),
            }
        }
        if !changed {
            break;
        }
    }
    let planned: Vec<Planned> = current.into_iter().map(|p| p.expect("planned")).collect();
    let plan = FleetPlan::found(rules, planned, 0, budget.expanded(), (0..n).collect());
    Ok((plan, work))
}

fn stopped(stop: search::Stop, n: usize, budget: &Budget<'_>) -> FleetPlan {
    let status = FleetStatus::Stopped {
        stop,
        lower_bound: None,
        nodes: 0,
    };
    FleetPlan::ended(status, n, 0, budget.expanded())
}

/// A member's reservations as the colony's step mask: the other members' timed routes, and per
/// map cell the time intervals during which a move landing there could come within the
/// separation of one of them (a leg of theirs passes within the separation plus the longest
/// move of the cell's centre), so that a move is tested exactly (`approach::leg_conflicts`)
/// only where an interval of its landing cell overlaps its time span.
pub struct ReservationMask {
    paths: Vec<TimedPath>,
    radius_km: f64,
    departure_s: f64,
    speed_kms: f64,
    cell_km: f64,
    origin: [i64; 2],
    cols: usize,
    rows: usize,
    /// Per cell, its entries: `first[c] .. first[c + 1]` of `entries`.
    first: Vec<u32>,
    /// (from, to, path): path `path`'s legs that pass near the cell are flown within [from, to] s
    /// (one entry per path and cell: the paths are indexed one after the other).
    entries: Vec<(f64, f64, u32)>,
}

impl ReservationMask {
    /// The mask of `member` against `paths` at `radius_km`.
    pub fn new(member: &Member, paths: Vec<TimedPath>, radius_km: f64) -> ReservationMask {
        let lattice = member.world.lattice();
        let cell_km = member.world.scenario().map.cell_km;
        let (cols, rows) = (lattice.cols, lattice.rows);
        let longest = lattice.dir_len.iter().copied().fold(0.0, f64::max) * cell_km;
        let reach = radius_km + longest + 1e-9;
        let mut per_cell: Vec<Vec<(f64, f64, u32)>> = vec![Vec::new(); cols * rows];
        for (p, path) in paths.iter().enumerate() {
            for leg in 0..path.points_km.len().saturating_sub(1) {
                let (a, b) = (path.points_km[leg], path.points_km[leg + 1]);
                let (t0, t1) = (path.times_s[leg], path.times_s[leg + 1]);
                let lo = |k: usize, o: i64| ((a[k].min(b[k]) - reach) / cell_km).floor() as i64 - o;
                let hi = |k: usize, o: i64| ((a[k].max(b[k]) + reach) / cell_km).ceil() as i64 - o;
                let (x0, x1) = (lo(0, lattice.origin[0]).max(0), hi(0, lattice.origin[0]));
                let (y0, y1) = (lo(1, lattice.origin[1]).max(0), hi(1, lattice.origin[1]));
                for y in y0..=y1.min(rows as i64 - 1) {
                    for x in x0..=x1.min(cols as i64 - 1) {
                        let c = [
                            (x + lattice.origin[0]) as f64 * cell_km,
                            (y + lattice.origin[1]) as f64 * cell_km,
                        ];
                        if segment_distance2(c, a, b) < reach * reach {
                            // one entry per reservation and cell, over every leg of it near
                            let cell = &mut per_cell[y as usize * cols + x as usize];
                            match cell.last_mut() {
                                Some(e) if e.2 == p as u32 => {
                                    e.0 = e.0.min(t0);
                                    e.1 = e.1.max(t1);
                                }
                                _ => cell.push((t0, t1, p as u32)),
                            }
                        }
                    }
                }
            }
        }
        let mut first = Vec::with_capacity(per_cell.len() + 1);
        let mut entries = Vec::new();
        for cell in per_cell {
            first.push(entries.len() as u32);
            entries.extend(cell);
        }
        first.push(entries.len() as u32);
        ReservationMask {
            paths,
            radius_km,
            departure_s: member.departure_s,
            speed_kms: member.speed_kmh / 3600.0,
            cell_km,
            origin: lattice.origin,
            cols,
            rows,
            first,
            entries,
        }
    }

    /// The bytes the mask holds (its index and its routes).
    pub fn bytes(&self) -> usize {
        self.first.len() * 4
            + self.entries.len() * 24
            + self
                .paths
                .iter()
                .map(|p| p.times_s.len() * 32)
                .sum::<usize>()
    }
}

/// The square of the horizontal distance from `c` to the segment from `a` to `b`.
fn segment_distance2(c: [f64; 2], a: [f64; 3], b: [f64; 3]) -> f64 {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let len2 = dx * dx + dy * dy;
    let u = if len2 > 0.0 {
        (((c[0] - a[0]) * dx + (c[1] - a[1]) * dy) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let (ex, ey) = (c[0] - a[0] - u * dx, c[1] - a[1] - u * dy);
    ex * ex + ey * ey
}

impl StepMask for ReservationMask {
    fn position(&self, at: Point, altitude_m: Option<f64>) -> [f64; 3] {
        position_km(at, altitude_m.unwrap_or(0.0), self.cell_km)
    }

    fn refuses(&self, from: [f64; 3], to: [f64; 3], walked: f64) -> bool {
        let ta = self.departure_s + walked / self.speed_kms;
        let tb = ta + distance_3d(from, to) / self.speed_kms;
        let x = (to[0] / self.cell_km).round() as i64 - self.origin[0];
        let y = (to[1] / self.cell_km).round() as i64 - self.origin[1];
        if x < 0 || y < 0 || x as usize >= self.cols || y as usize >= self.rows {
            return false;
        }
        let c = y as usize * self.cols + x as usize;
        let (lo, hi) = (self.first[c] as usize, self.first[c + 1] as usize);
        // each reservation near in time tested once (a fleet has at most 64 members, so the
        // others' routes fit the bits of a word)
        let mut near = 0u64;
        for &(t0, t1, p) in &self.entries[lo..hi] {
            if t0 <= tb && ta <= t1 {
                near |= 1 << p;
            }
        }
        while near != 0 {
            let p = near.trailing_zeros() as usize;
            near &= near - 1;
            if approach::leg_conflicts((from, ta), (to, tb), &self.paths[p], self.radius_km) {
                return true;
            }
        }
        false
    }
}
