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
use std::sync::Arc;

/// The exact cost from every state of a member's graph to its target with nothing reserved
/// (+inf where none reaches it), and from its start: an admissible and consistent bound of the
/// space-time search, since reservations and constraints only take routes away. Found once per
/// member (`to_go`) by a backward Dijkstra over the graph's moves reversed.
#[derive(Debug, Clone, PartialEq)]
pub struct ToGo {
    /// Shared, so that a flight's replans from new starts share one sweep (`restarted`).
    pub(super) costs: Arc<[f64]>,
    pub(super) start: f64,
}

/// Most bytes the costs to go of a fleet's members may take together: a quarter of the plan's
/// memory (`planners`' cache hands each member what is left).
pub const TO_GO_BYTES: u64 = MAX_PLAN_BYTES / 4;

impl ToGo {
    /// The least cost from the start: the member's unconstrained optimum.
    pub fn start_cost(&self) -> f64 {
        self.start
    }

    /// The same costs from the start `member`'s world has now (a flight's commit state): the
    /// cost of a state does not depend on the start, so only the start's is found again (the
    /// costs shared, not copied). The graph must be the one the costs were found over, or one
    /// whose moves are a subset of its (a threat added): the costs stay admissible and
    /// consistent bounds there, since a threat only takes moves away.
    pub fn restarted(&self, member: &Member, graph: &Graph) -> Result<ToGo> {
        let world = &member.world;
        let start = match graph {
            Graph::Flat => match LatticeSpace::new(world, None) {
                Some(space) => self.start_of(&space)?,
                None => f64::INFINITY,
            },
            Graph::Terrain(setup) => self.start_of(&Space3d::new(world, setup)?)?,
        };
        Ok(ToGo {
            costs: Arc::clone(&self.costs),
            start,
        })
    }

    fn start_of<S: StateSpace>(&self, space: &S) -> Result<f64> {
        if space.state_count() != self.costs.len() {
            return Err(crate::error::Error::Internal(format!(
                "a cost to go of {} states restarted over a graph of {}",
                self.costs.len(),
                space.state_count()
            )));
        }
        let mut out = Vec::with_capacity(32);
        space.start_states(&mut out);
        Ok(out
            .iter()
            .map(|&(next, c)| c + self.costs[next])
            .fold(f64::INFINITY, f64::min))
    }

    /// The bytes it keeps: a cost per state.
    pub fn bytes(&self) -> u64 {
        self.costs.len() as u64 * 8
    }
}

/// The exact unconstrained cost to go of `member` over `graph` (see `ToGo`), each state swept
/// counted by `budget`; None when the budget stopped it or it would take more than `max_bytes`
/// (12 bytes a state and 12 a move, counted before the moves are stored; the search then
/// bounds by the space's own bound).
pub fn to_go(
    member: &Member,
    graph: &Graph,
    max_bytes: u64,
    budget: &mut Budget<'_>,
) -> Result<Option<ToGo>> {
    let world = &member.world;
    Ok(match graph {
        Graph::Flat => {
            LatticeSpace::new(world, None).and_then(|space| exact_to_go(&space, max_bytes, budget))
        }
        Graph::Terrain(setup) => exact_to_go(&Space3d::new(world, setup)?, max_bytes, budget),
    })
}

fn exact_to_go<S: StateSpace>(space: &S, max_bytes: u64, budget: &mut Budget<'_>) -> Option<ToGo> {
    let n = space.state_count();
    if n as u64 * 12 > max_bytes {
        return None;
    }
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
    if (n as u64 + edges) * 12 > max_bytes || edges >= u64::from(u32::MAX) {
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
    Some(ToGo {
        costs: costs.into(),
        start,
    })
}
