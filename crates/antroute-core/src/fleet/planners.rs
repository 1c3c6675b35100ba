//! The fleet planners over the space-time search (`fleet::search`): prioritised planning
//! (Erdmann and Lozano-Pérez, 1987; Silver's cooperative A*, 2005), members one at a time, each
//! clear of the earlier ones' timed routes, fast and incomplete; and conflict-based search
//! (`cbs`; Sharon et al., 2015), optimal for the sum of the members' costs, the fleet's
//! certificate. Both return each member's route with its times, and how the fleet's planning
//! ended.

mod cbs;
mod colony;

pub use cbs::{DEFAULT_MAX_NODES, cbs};
pub use colony::{ColonyBounds, ColonyWork, ReservationMask, colony};

use crate::error::{Error, Result};
use crate::fleet::Member;
use crate::fleet::search::{self, Budget, MemberSearch, Planned, Rules, Stop, TimedPath};
use crate::planner::graph::Graph;
use crate::scenario::fleet::Objective;
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64Mcg;

/// What a fleet planner keeps and how far it may go.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FleetRules {
    /// The least distance between two members in the air at one moment, km; 0: none.
    pub separation_km: f64,
    /// What the fleet's cost is: the sum of the members' costs, or the largest.
    pub objective: Objective,
    /// The most labels one member's search may make (`search::Rules::max_labels`).
    pub max_labels: u64,
}

impl FleetRules {
    /// Separation `separation_km`, the sum, the default label limit.
    pub fn new(separation_km: f64) -> FleetRules {
        FleetRules {
            separation_km,
            objective: Objective::Sum,
            max_labels: search::DEFAULT_MAX_LABELS,
        }
    }

    /// The fleet's cost of the members' costs.
    pub fn cost(&self, costs: impl Iterator<Item = f64>) -> f64 {
        match self.objective {
            Objective::Sum => costs.sum(),
            Objective::Max => costs.fold(0.0, f64::max),
        }
    }
}

/// How a fleet's planning ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FleetStatus {
    /// Every member has a route, and the routes keep the separation.
    Found,
    /// `Some(k)`: member k has no route of its own even alone (its unconstrained search proved
    /// it); `None`: conflict-based search proved that no routes of the members keep the
    /// separation together.
    NoPath { member: Option<usize> },
    /// Prioritised planning found no route for `member` clear of the members before it in
    /// every order tried (it is incomplete: routes may still exist; `cbs` decides).
    Blocked { member: usize },
    /// Stopped by `stop` before the end: `lower_bound` is the best bound on the fleet's sum of
    /// costs known then (conflict-based search: the cheapest open node's cost), after `nodes`
    /// high-level nodes.
    Stopped {
        stop: Stop,
        lower_bound: Option<f64>,
        nodes: usize,
    },
}

/// A fleet's plan: per member its route (None where planning ended before it had one), the
/// fleet's cost of the routes (Found only), and the work done.
#[derive(Debug, Clone, PartialEq)]
pub struct FleetPlan {
    pub status: FleetStatus,
    pub members: Vec<Option<Planned>>,
    /// The objective over the members' costs (Found only).
    pub cost: Option<f64>,
    /// The sum of the members' costs (Found only): what `cbs` minimises.
    pub sum_cost: Option<f64>,
    /// High-level nodes made (`cbs`), or orders tried (`prioritised`).
    pub nodes: usize,
    /// Labels (states of an unconstrained search) expanded by every member's search.
    pub labels: u64,
    /// The order the members were planned in (prioritised: the order kept; cbs: as listed).
    pub order: Vec<usize>,
}

impl FleetPlan {
    fn ended(status: FleetStatus, n: usize, nodes: usize, labels: u64) -> FleetPlan {
        FleetPlan {
            status,
            members: vec![None; n],
            cost: None,
            sum_cost: None,
            nodes,
            labels,
            order: (0..n).collect(),
        }
    }

    fn found(
        rules: &FleetRules,
        members: Vec<Planned>,
        nodes: usize,
        labels: u64,
        order: Vec<usize>,
    ) -> FleetPlan {
        let costs = || members.iter().map(|p| p.route.cost);
        FleetPlan {
            status: FleetStatus::Found,
            cost: Some(rules.cost(costs())),
            sum_cost: Some(costs().sum()),
            members: members.into_iter().map(Some).collect(),
            nodes,
            labels,
            order,
        }
    }

    /// The members' timed paths (Found only).
    pub fn paths(&self) -> Vec<&TimedPath> {
        self.members.iter().flatten().map(|p| &p.path).collect()
    }
}

/// Each member's graph (`Graph::of` its world's scenario).
pub(crate) fn graphs(members: &[Member]) -> Result<Vec<Graph>> {
    members
        .iter()
        .map(|m| Graph::of(m.world.scenario()))
        .collect()
}

/// Each member's exact cost to go (`search::to_go`), found the first time a search that can be
/// refused needs it (never with separation 0, where every search is the unconstrained one),
/// all of them within `search::TO_GO_BYTES` (a member past it is bounded by its space's own
/// bound).
pub(crate) struct ToGoCache {
    costs: Vec<Option<Option<search::ToGo>>>,
    needed: bool,
    left_bytes: u64,
}

impl ToGoCache {
    pub(crate) fn new(n: usize, separation_km: f64) -> ToGoCache {
        ToGoCache {
            costs: vec![None; n],
            needed: separation_km > 0.0,
            left_bytes: search::TO_GO_BYTES,
        }
    }

    /// Member k's cost to go, found now if it was not yet (None when it cannot be).
    pub(crate) fn get(
        &mut self,
        members: &[Member],
        graphs: &[Graph],
        k: usize,
        budget: &mut Budget<'_>,
    ) -> Result<Option<&search::ToGo>> {
        if !self.needed {
            return Ok(None);
        }
        if self.costs[k].is_none() {
            let found = search::to_go(&members[k], &graphs[k], self.left_bytes, budget)?;
            self.left_bytes -= found.as_ref().map_or(0, search::ToGo::bytes);
            self.costs[k] = Some(found);
        }
        Ok(self.costs[k].as_ref().and_then(Option::as_ref))
    }

    /// The costs to go of members `ks` (`get`), together.
    pub(crate) fn get_all(
        &mut self,
        members: &[Member],
        graphs: &[Graph],
        ks: &[usize],
        budget: &mut Budget<'_>,
    ) -> Result<Vec<Option<&search::ToGo>>> {
        for &k in ks {
            self.get(members, graphs, k, budget)?;
        }
        Ok(ks
            .iter()
            .map(|&k| self.costs[k].as_ref().and_then(Option::as_ref))
            .collect())
    }
}

/// Refuses an order that is not a permutation of the members.
fn check_order(order: &[usize], n: usize) -> Result<()> {
    let mut seen = vec![false; n];
    for &k in order {
        if k >= n || std::mem::replace(&mut seen[k], true) {
            return Err(Error::parameter(
                "order",
                format!("must list every member index 0..{n} once, got {order:?}"),
            ));
        }
    }
    if order.len() != n {
        return Err(Error::parameter(
            "order",
            format!("must list every member index 0..{n} once, got {order:?}"),
        ));
    }
    Ok(())
}

/// The orders prioritised planning tries: `first`, then up to `orders - 1` others drawn by a
/// generator seeded by `seed` (each a uniform shuffle, skipping one already drawn; fewer when
/// the members have fewer orders).
fn orders_to_try(first: Vec<usize>, orders: usize, seed: u64) -> Vec<Vec<usize>> {
    let n = first.len();
    let distinct = (1..=n).try_fold(1usize, |acc, k| acc.checked_mul(k));
    let wanted = distinct.map_or(orders, |d| d.min(orders));
    let mut rng = Pcg64Mcg::seed_from_u64(seed);
    let mut out = vec![first];
    // a bounded number of draws: with `wanted` below n!, repeats are rare
    let mut draws = 0;
    while out.len() < wanted && draws < 64 * wanted {
        draws += 1;
        let mut order: Vec<usize> = (0..n).collect();
        for i in (1..n).rev() {
            order.swap(i, rng.random_range(0..=i));
        }
        if !out.contains(&order) {
            out.push(order);
        }
    }
    out
}

/// Prioritised planning: the members one at a time in `order` (None: as listed), each by its
/// space-time search with the earlier members' timed routes as reservations at
/// `rules.separation_km`. With `orders` > 1 it also tries `orders - 1` other orders drawn from
/// `seed` and keeps the one of least fleet cost (the first of equal cost), so the same seed
/// gives the same plan. A member that no order lets through is `Blocked` (or `NoPath` when it
/// has no route even alone). `budget` counts every expansion and may stop the run.
pub fn prioritised(
    members: &[Member],
    rules: &FleetRules,
    order: Option<Vec<usize>>,
    orders: usize,
    seed: u64,
    budget: &mut Budget<'_>,
) -> Result<FleetPlan> {
    let n = members.len();
    let first = order.unwrap_or_else(|| (0..n).collect());
    check_order(&first, n)?;
    if orders == 0 {
        return Err(Error::parameter("orders", "must be at least 1, got 0"));
    }
    let graphs = graphs(members)?;
    let mut to_go = ToGoCache::new(n, rules.separation_km);
    let mut best: Option<FleetPlan> = None;
    let mut blocked = None;
    let mut tried = 0;
    for order in orders_to_try(first, orders, seed) {
        tried += 1;
        let mut planned: Vec<Option<Planned>> = vec![None; n];
        let mut reserved: Vec<TimedPath> = Vec::new();
        let mut stuck = None;
        for &k in &order {
            let member_rules = Rules {
                reservations: &reserved,
                separation_km: rules.separation_km,
                constraints: &[],
                avoid: &[],
                max_labels: rules.max_labels,
                to_go: if reserved.is_empty() {
                    None
                } else {
                    to_go.get(members, &graphs, k, budget)?
                },
            };
            match search::search(&members[k], &graphs[k], &member_rules, budget)? {
                MemberSearch::Found(p) => {
                    reserved.push(p.path.clone());
                    planned[k] = Some(p);
                }
                MemberSearch::NoPath => {
                    stuck = Some(k);
                    break;
                }
                MemberSearch::Stopped(stop) => {
                    let lower_bound = None;
                    let status = FleetStatus::Stopped {
                        stop,
                        lower_bound,
                        nodes: tried,
                    };
                    let mut plan = best
                        .unwrap_or_else(|| FleetPlan::ended(status, n, tried, budget.expanded()));
                    plan.status = status;
                    plan.nodes = tried;
                    plan.labels = budget.expanded();
                    return Ok(plan);
                }
            }
        }
        if let Some(k) = stuck {
            if reserved.is_empty() || rules.separation_km <= 0.0 {
                // nothing could refuse the member a move: its own search proved it
                return Ok(FleetPlan::ended(
                    FleetStatus::NoPath { member: Some(k) },
                    n,
                    tried,
                    budget.expanded(),
                ));
            }
            blocked.get_or_insert(k);
            continue;
        }
        let plan = FleetPlan::found(
            rules,
            planned
                .into_iter()
                .map(|p| p.expect("every member planned"))
                .collect(),
            tried,
            budget.expanded(),
            order,
        );
        if best.as_ref().is_none_or(|b| plan.cost < b.cost) {
            best = Some(plan);
        }
    }
    Ok(match best {
        Some(mut plan) => {
            plan.nodes = tried;
            plan.labels = budget.expanded();
            plan
        }
        None => {
            let k = blocked.expect("an order that found nothing was blocked");
            // blocked in every order: proven no path only when the member has none alone
            let alone = search::search(&members[k], &graphs[k], &Rules::none(), budget)?;
            let status = match alone {
                MemberSearch::NoPath => FleetStatus::NoPath { member: Some(k) },
                MemberSearch::Found(_) => FleetStatus::Blocked { member: k },
                MemberSearch::Stopped(stop) => FleetStatus::Stopped {
                    stop,
                    lower_bound: None,
                    nodes: tried,
                },
            };
            FleetPlan::ended(status, n, tried, budget.expanded())
        }
    })
}
