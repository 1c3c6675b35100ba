//! The joint space-time search of a group of members (conflict-based search's meta-agent,
//! Sharon et al. 2012): the exact A* over tuples of the members' timed labels, optimal for the
//! sum of their costs under each one's own rules, every two of them kept apart by the
//! separation.
//!
//! A joint label holds each member's label (state, cost, km flown) and its last move. The
//! member furthest behind in time that has not arrived moves (ties to the first): its move from
//! t_a to t_b is checked against its own rules (`Refusals`) and against every other's last move,
//! which the other is flying over the common part of their times (it was made when the other
//! was furthest behind, so it started no later than t_a; its moves before it ended before
//! then). What of the move lies past another's time is checked when that one moves next. So
//! every moment two are in the air together is checked once the labels are past it. Labels with
//! the same states, times and last moves have the same futures: the cheaper is kept. The bound
//! is the sum of the members' exact unconstrained costs to go (`ToGo`), consistent.
//!
//! Completion: a label taken from the open list whose members' cheapest unconstrained
//! continuations (each following its cost to go down, ties to the first successor) keep their
//! rules and the separation from each other (from their last moves on) is completed by them:
//! its cost is its bound, the least of the open list, so it is the optimum. Without costs to go
//! the search runs to the goals.

use super::refusals::{Fx, Refusals, SAME};
use super::{
    Budget, Placed, Planned, Rules, START, Stop, TimedPath, approach, distance_km, planned,
    position_km, route_of_states,
};
use crate::error::Result;
use crate::fleet::Member;
use crate::planner::graph::Graph;
use crate::planner::lattice_search::LatticeSpace;
use crate::space3d::Space3d;
use std::cell::RefCell;
use std::cmp::Ordering;
use std::collections::{BinaryHeap, HashMap};
use std::rc::Rc;

/// The continuations found, by state and km flown (`Reader::continuation`).
type Continuations = HashMap<(u32, i64), Option<Rc<Continuation>>, Fx>;

/// A member's states after a label with the cost from the label's state and the km flown at
/// each.
type Continuation = Vec<(u32, f64, f64)>;

/// How the joint search of a group of members ended.
#[derive(Debug, Clone, PartialEq)]
pub enum GroupSearch {
    /// Their routes of least sum of costs that keep their rules and the separation, in the
    /// group's order.
    Found(Vec<Planned>),
    /// No such routes: proven.
    NoPath,
    Stopped(Stop),
}

/// No last move: the member has not left its start.
const NONE: u32 = u32::MAX - 1;

/// One member's part of a joint label.
#[derive(Debug, Clone, Copy)]
struct Side {
    state: u32,
    /// The state its last move left (START from the start, NONE before it moved).
    prev: u32,
    g: f64,
    flown_km: f64,
    prev_flown_km: f64,
    done: bool,
}

#[derive(Debug, Clone, Copy, PartialEq)]
struct Open {
    f: f64,
    g: f64,
    label: u32,
}

impl Eq for Open {}

impl Ord for Open {
    fn cmp(&self, other: &Self) -> Ordering {
        other
            .f
            .total_cmp(&self.f)
            .then(self.g.total_cmp(&other.g))
            .then(other.label.cmp(&self.label))
    }
}

impl PartialOrd for Open {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

/// A member as the joint search reads it: its space, its refusals, its bound.
struct Reader<'a> {
    /// The continuations found (`continuation`), by state and km flown.
    continuations: RefCell<Continuations>,
    space: &'a dyn Placed,
    member: &'a Member,
    refusals: Refusals<'a>,
    rules: &'a Rules<'a>,
    start_pos: [f64; 3],
    start_place: super::Place,
}

impl Reader<'_> {
    fn position(&self, state: u32) -> [f64; 3] {
        if state == START {
            return self.start_pos;
        }
        let s = state as usize;
        let world = &self.member.world;
        position_km(
            world.lattice().point(self.space.cell_of(s)),
            self.space.altitude_of(s).unwrap_or(0.0),
            world.scenario().map.cell_km,
        )
    }

    fn place(&self, state: u32) -> super::Place {
        if state == START {
            return self.start_place;
        }
        let s = state as usize;
        super::Place::new(
            self.space.cell_of(s),
            self.space.altitude_of(s).unwrap_or(0.0),
        )
    }

    fn time(&self, flown_km: f64) -> f64 {
        super::time_at(self.member, flown_km)
    }

    fn bound(&self, state: u32) -> f64 {
        if state == START {
            return self
                .rules
                .to_go
                .map_or_else(|| self.space.start_lower_bound(), |t| t.start);
        }
        let s = state as usize;
        self.rules
            .to_go
            .map_or_else(|| self.space.lower_bound(s), |t| t.costs[s])
    }

    fn moves(&self, state: u32, out: &mut Vec<(usize, f64)>) {
        out.clear();
        if state == START {
            self.space.start_states(out);
        } else {
            self.space.successors(state as usize, out);
        }
    }

    /// The member's last move as a timed path of two vertices (None before it left).
    fn last_move(&self, side: &Side) -> Option<TimedPath> {
        (side.prev != NONE).then(|| TimedPath {
            points_km: vec![self.position(side.prev), self.position(side.state)],
            times_s: vec![self.time(side.prev_flown_km), self.time(side.flown_km)],
        })
    }

    /// The cheapest unconstrained continuation from `side` (`continue_from`), found once per
    /// state and km flown.
    fn continuation(&self, side: &Side) -> Option<Rc<Continuation>> {
        let key = (side.state, (side.flown_km / SAME).round() as i64);
        if let Some(found) = self.continuations.borrow().get(&key) {
            return found.clone();
        }
        let found = self.continue_from(side).map(Rc::new);
        self.continuations.borrow_mut().insert(key, found.clone());
        found
    }

    /// The cheapest unconstrained continuation from `side` (its cost to go followed down, ties
    /// to the first successor), as states after it with their costs and km flown, when it keeps
    /// the member's rules; None when a move of it is refused or there are no costs to go. Its
    /// costs are from the side's state on (labels at one state and time share the rest).
    fn continue_from(&self, side: &Side) -> Option<Continuation> {
        let to_go = self.rules.to_go?;
        let mut out = Vec::with_capacity(32);
        let mut path = Vec::new();
        let (mut state, mut g, mut flown) = (side.state, 0.0, side.flown_km);
        let mut done = side.done;
        while !done {
            let here = self.bound(state);
            self.moves(state, &mut out);
            let &(next, cost) = out
                .iter()
                .find(|&&(next, cost)| (cost + to_go.costs[next] - here).abs() <= 1e-9)?;
            let (pa, pb) = (self.position(state), self.position(next as u32));
            let next_flown = flown + distance_km(pa, pb);
            let (ta, tb) = (self.time(flown), self.time(next_flown));
            if self.refusals.refuses(
                (pa, ta, self.place(state)),
                (pb, tb, self.place(next as u32)),
            ) {
                return None;
            }
            state = next as u32;
            g += cost;
            flown = next_flown;
            done = self.space.is_goal(next);
            path.push((state, g, flown));
            if path.len() > self.space.state_count() {
                return None;
            }
        }
        Some(path)
    }
}

/// The routes of least sum of costs of `members` over their `graphs`, each keeping its own
/// `rules`, every two at least `separation_km` (+ the slack) apart whenever both are in the air
/// (see the module's doc); every expansion counted by `budget`, at most the first rules'
/// `max_labels` joint labels. Also the joint labels it made.
pub fn group_search(
    members: &[&Member],
    graphs: &[&Graph],
    rules: &[&Rules<'_>],
    separation_km: f64,
    budget: &mut Budget<'_>,
) -> Result<(GroupSearch, u64)> {
    let n = members.len();
    let spaces: Vec<Box<dyn Placed + '_>> = (0..n)
        .map(|k| -> Result<Option<Box<dyn Placed + '_>>> {
            let world = &members[k].world;
            Ok(match graphs[k] {
                Graph::Flat => LatticeSpace::new(world, None).map(|s| Box::new(s) as Box<_>),
                Graph::Terrain(setup) => Some(Box::new(Space3d::new(world, setup)?) as Box<_>),
            })
        })
        .collect::<Result<Option<Vec<_>>>>()?
        .unwrap_or_default();
    if spaces.len() < n {
        return Ok((GroupSearch::NoPath, 0));
    }
    let readers: Vec<Reader<'_>> = (0..n)
        .map(|k| {
            let space: &dyn Placed = spaces[k].as_ref();
            let world = &members[k].world;
            let cell_km = world.scenario().map.cell_km;
            let start_cell = world.start_index();
            let start_alt = space.start_altitude();
            let start_place = super::Place::new(start_cell, start_alt.unwrap_or(0.0));
            let start_pos = position_km(
                world.lattice().point(start_cell),
                start_alt.unwrap_or(0.0),
                cell_km,
            );
            let refusals = Refusals::of(rules[k], members[k].speed_kmh / 3600.0, move |p| {
                let altitude = start_alt.map(|_| p.altitude_m());
                position_km(
                    world.lattice().point(p.cell as usize),
                    altitude.unwrap_or(0.0),
                    cell_km,
                )
            });
            Reader {
                continuations: RefCell::new(HashMap::default()),
                space,
                member: members[k],
                refusals,
                rules: rules[k],
                start_pos,
                start_place,
            }
        })
        .collect();
    let radius_km = separation_km + super::SEPARATION_SLACK_KM;
    let mut made = 0;
    let found = joint(&readers, radius_km, rules[0].max_labels, &mut made, budget)?;
    Ok((found, made))
}

/// The joint labels: every member's side of each, in one arena.
struct Labels {
    n: usize,
    sides: Vec<Side>,
    parents: Vec<u32>,
}

impl Labels {
    fn sides(&self, label: u32) -> &[Side] {
        let at = label as usize * self.n;
        &self.sides[at..at + self.n]
    }

    fn len(&self) -> usize {
        self.parents.len()
    }
}

fn joint(
    readers: &[Reader<'_>],
    radius_km: f64,
    max_labels: u64,
    made: &mut u64,
    budget: &mut Budget<'_>,
) -> Result<GroupSearch> {
    let n = readers.len();
    for r in readers {
        if r.refusals.forbids_at(r.start_place, r.member.departure_s) {
            return Ok(GroupSearch::NoPath);
        }
    }
    let start = Side {
        state: START,
        prev: NONE,
        g: 0.0,
        flown_km: 0.0,
        prev_flown_km: 0.0,
        done: false,
    };
    let f0: f64 = readers.iter().map(|r| r.bound(START)).sum();
    if f0 == f64::INFINITY {
        return Ok(GroupSearch::NoPath);
    }
    let mut labels = Labels {
        n,
        sides: vec![start; n],
        parents: vec![u32::MAX],
    };
    let mut open = BinaryHeap::from([Open {
        f: f0,
        g: 0.0,
        label: 0,
    }]);
    let mut seen: HashMap<Vec<i64>, f64, Fx> =
        HashMap::with_capacity_and_hasher(1 << 16, Fx::default());
    let mut out = Vec::with_capacity(32);
    let mut sides: Vec<Side> = Vec::with_capacity(n);
    while let Some(Open { label, g, .. }) = open.pop() {
        let here: Vec<Side> = labels.sides(label).to_vec();
        if label > 0
            && seen
                .get(&key_of(&here))
                .is_some_and(|&least| least < g - SAME)
        {
            continue;
        }
        if here.iter().all(|s| s.done) {
            return Ok(found(readers, &labels, label, vec![Rc::default(); n]));
        }
        if let Some(rest) = completion(readers, &here, radius_km) {
            return Ok(found(readers, &labels, label, rest));
        }
        if !budget.tick() {
            return Ok(GroupSearch::Stopped(
                budget.stopped().unwrap_or(Stop::Interrupted),
            ));
        }
        // the member furthest behind that has not arrived moves (ties to the first)
        let k = (0..n)
            .filter(|&m| !here[m].done)
            .min_by(|&a, &b| {
                readers[a]
                    .time(here[a].flown_km)
                    .total_cmp(&readers[b].time(here[b].flown_km))
                    .then(a.cmp(&b))
            })
            .expect("a member not arrived");
        let (r, side) = (&readers[k], here[k]);
        let other_moves: Vec<TimedPath> = (0..n)
            .filter(|&m| m != k)
            .filter_map(|m| readers[m].last_move(&here[m]))
            .collect();
        let (pa, ta) = (r.position(side.state), r.time(side.flown_km));
        let place_a = r.place(side.state);
        let others_bound: f64 = (0..n)
            .filter(|&m| m != k)
            .map(|m| readers[m].bound(here[m].state))
            .sum();
        r.moves(side.state, &mut out);
        for &(next, cost) in &out {
            let next = next as u32;
            let pb = r.position(next);
            let flown_km = side.flown_km + distance_km(pa, pb);
            let tb = r.time(flown_km);
            if r.refusals
                .refuses((pa, ta, place_a), (pb, tb, r.place(next)))
            {
                continue;
            }
            if other_moves
                .iter()
                .any(|m| approach::leg_conflicts((pa, ta), (pb, tb), m, radius_km))
            {
                continue;
            }
            let h = r.bound(next);
            if h == f64::INFINITY {
                continue;
            }
            sides.clear();
            sides.extend_from_slice(&here);
            sides[k] = Side {
                state: next,
                prev: side.state,
                g: side.g + cost,
                flown_km,
                prev_flown_km: side.flown_km,
                done: r.space.is_goal(next as usize),
            };
            let g: f64 = sides.iter().map(|s| s.g).sum();
            let f = g + h + others_bound;
            let key = key_of(&sides);
            if seen.get(&key).is_some_and(|&least| g >= least - SAME) {
                continue;
            }
            seen.insert(key, g);
            *made = labels.len() as u64;
            if *made >= max_labels {
                return Ok(GroupSearch::Stopped(Stop::MaxLabels));
            }
            open.push(Open {
                f,
                g,
                label: labels.len() as u32,
            });
            labels.sides.extend_from_slice(&sides);
            labels.parents.push(label);
        }
    }
    Ok(GroupSearch::NoPath)
}

/// A joint label's key: labels with the same states, times and last moves have the same
/// futures.
fn key_of(sides: &[Side]) -> Vec<i64> {
    let quantum = |v: f64| (v / SAME).round() as i64;
    sides
        .iter()
        .flat_map(|s| [i64::from(s.state), quantum(s.flown_km), i64::from(s.prev)])
        .collect()
}

/// The members' cheapest continuations from `here`, when they keep their rules and the
/// separation from each other from their last moves on (see the module's doc).
#[allow(clippy::type_complexity)]
fn completion(
    readers: &[Reader<'_>],
    here: &[Side],
    radius_km: f64,
) -> Option<Vec<Rc<Continuation>>> {
    let rest: Vec<Rc<Continuation>> = readers
        .iter()
        .zip(here)
        .map(|(r, side)| r.continuation(side))
        .collect::<Option<_>>()?;
    let path = |k: usize| {
        let (r, side) = (&readers[k], &here[k]);
        let mut points_km = Vec::new();
        let mut times_s = Vec::new();
        if side.prev != NONE {
            points_km.push(r.position(side.prev));
            times_s.push(r.time(side.prev_flown_km));
        }
        points_km.push(r.position(side.state));
        times_s.push(r.time(side.flown_km));
        for &(s, _, flown) in rest[k].iter() {
            points_km.push(r.position(s));
            times_s.push(r.time(flown));
        }
        TimedPath { points_km, times_s }
    };
    // a member that has not left yet is in the air from its departure, at its start; one that
    // arrived has only its last move
    let paths: Vec<TimedPath> = (0..readers.len()).map(path).collect();
    for a in 0..paths.len() {
        for b in a + 1..paths.len() {
            if approach::first_conflict(&paths[a], &paths[b], radius_km).is_some() {
                return None;
            }
        }
    }
    Some(rest)
}

/// The members' routes through the joint labels to `last`, then `rest`.
fn found(
    readers: &[Reader<'_>],
    labels: &Labels,
    last: u32,
    rest: Vec<Rc<Continuation>>,
) -> GroupSearch {
    let n = readers.len();
    let mut states: Vec<Vec<usize>> = vec![Vec::new(); n];
    let mut l = last;
    while labels.parents[l as usize] != u32::MAX {
        let parent = labels.parents[l as usize];
        let (here, before) = (labels.sides(l), labels.sides(parent));
        for k in 0..n {
            if here[k].flown_km != before[k].flown_km {
                states[k].push(here[k].state as usize);
            }
        }
        l = parent;
    }
    let here = labels.sides(last);
    let plans = (0..n)
        .map(|k| {
            states[k].reverse();
            let mut cost = here[k].g;
            if let Some(&(_, rest_cost, _)) = rest[k].last() {
                cost += rest_cost;
            }
            for &(s, _, _) in rest[k].iter() {
                states[k].push(s as usize);
            }
            let route = route_of_states(readers[k].space, &states[k], cost);
            planned(readers[k].member, route)
        })
        .collect();
    GroupSearch::Found(plans)
}
