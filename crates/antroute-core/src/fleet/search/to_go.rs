//! A member's exact unconstrained cost to go over its graph: the space-time search's tightest
//! admissible bound (`ToGo`).

use super::Budget;
use crate::error::Result;
use crate::fleet::Member;
use crate::planner::graph::Graph;
use crate::planner::lattice_search::LatticeSpace;
use crate::search::MinScored;
use crate::space::StateSpace;
use crate::space3d::Space3d;
use crate::world::MAX_PLAN_BYTES;
use std::collections::BinaryHeap;

/// The exact cost from every state of a member's graph to its target with nothing reserved
/// (+inf where none reaches it), and from its start: an admissible and consistent bound of the
/// space-time search, since reservations and constraints only take routes away. Found once per
/// member (`to_go`) by a backward Dijkstra over the graph's moves reversed.
#[derive(Debug, Clone, PartialEq)]
pub struct ToGo {
    pub(super) costs: Vec<f64>,
    pub(super) start: f64,
}

/// Most bytes the reversed moves of `to_go` may take: a quarter of the plan's memory.
const TO_GO_BYTES: u64 = MAX_PLAN_BYTES / 4;

/// The exact unconstrained cost to go of `member` over `graph` (see `ToGo`), each state swept
/// counted by `budget`; None when the budget stopped it or the graph's moves would take more
/// than a quarter of the plan's memory (the search then bounds by the space's own bound).
pub fn to_go(member: &Member, graph: &Graph, budget: &mut Budget<'_>) -> Result<Option<ToGo>> {
    let world = &member.world;
    Ok(match graph {
        Graph::Flat => LatticeSpace::new(world, None).and_then(|space| exact_to_go(&space, budget)),
        Graph::Terrain(setup) => exact_to_go(&Space3d::new(world, setup)?, budget),
    })
}

fn exact_to_go<S: StateSpace>(space: &S, budget: &mut Budget<'_>) -> Option<ToGo> {
    let n = space.state_count();
    let mut out = Vec::with_capacity(32);
    // the moves into each state, in compressed rows: counted, then filled
    let mut first = vec![0u32; n + 1];
    let mut edges = 0u64;
    for s in 0..n {
        out.clear();
        space.successors(s, &mut out);
        for &(next, _) in &out {
            first[next + 1] += 1;
        }
        edges += out.len() as u64;
        if !budget.tick() {
            return None;
        }
    }
    if edges * 12 > TO_GO_BYTES || edges >= u64::from(u32::MAX) {
        return None;
    }
    for s in 0..n {
        first[s + 1] += first[s];
    }
    let mut fill = first.clone();
    let mut from = vec![(0u32, 0f64); edges as usize];
    for s in 0..n {
        out.clear();
        space.successors(s, &mut out);
        for &(next, cost) in &out {
            from[fill[next] as usize] = (s as u32, cost);
            fill[next] += 1;
        }
        if !budget.tick() {
            return None;
        }
    }
    drop(fill);
    let mut costs = vec![f64::INFINITY; n];
    let mut open = BinaryHeap::new();
    for (s, c) in costs.iter_mut().enumerate() {
        if space.is_goal(s) {
            *c = 0.0;
            open.push(MinScored(0.0, s));
        }
    }
    while let Some(MinScored(d, s)) = open.pop() {
        if d > costs[s] {
            continue;
        }
        for &(p, c) in &from[first[s] as usize..first[s + 1] as usize] {
            let p = p as usize;
            if d + c < costs[p] {
                costs[p] = d + c;
                open.push(MinScored(d + c, p));
            }
        }
    }
    out.clear();
    space.start_states(&mut out);
    let start = out
        .iter()
        .map(|&(next, c)| c + costs[next])
        .fold(f64::INFINITY, f64::min);
    Some(ToGo { costs, start })
}
