//! Conflict-based search (Sharon, Stern, Felner and Sturtevant, 2015) over the members' exact
//! space-time searches. A high-level node holds a set of constraints and, for each member, the
//! cheapest route that keeps its own; its cost is the sum of the members' costs. The cheapest
//! node is taken (ties to the older); if its routes keep the separation it is the optimum for
//! the sum of costs; else the earliest conflict between two members' timed routes splits it in
//! two, each forbidding one of the two members the move it was making at the conflict over the
//! start times at which it would conflict with the other's (`forbid`), and only that member is
//! planned again. Every set of routes that keeps the separation keeps one of the two children's
//! constraints, and a child never costs less than its parent, so the first conflict-free node
//! is the cheapest. Members that keep conflicting become meta-agents (`MERGE_AFTER`), planned
//! together by the joint search (`search::group_search`), which resolves at once the conflicts
//! that would otherwise come back in equal-cost variants of their routes. For `objective =
//! "max"` it still minimises the sum (the fleet plan's `cost` is then the largest member cost of
//! those routes, not the least such).

use super::{FleetPlan, FleetRules, FleetStatus, ToGoCache, graphs};
use crate::error::{Error, Result};
use crate::fleet::Member;
use crate::fleet::search::{
    self, Budget, Constraint, GroupSearch, MemberSearch, Planned, Rules, SEPARATION_SLACK_KM, Stop,
    TIME_TOLERANCE_S, TimedPath, approach,
};
use crate::planner::graph::Graph;
use std::collections::BinaryHeap;
use std::rc::Rc;

/// Two fleet costs this close are equal (the same routes' costs summed in another order).
const SAME_COST: f64 = 1e-9;

/// The default bound on high-level nodes.
pub const DEFAULT_MAX_NODES: usize = 2000;

/// A high-level node: the constraint it adds to its parent's (on one member), and every
/// member's route under its constraints (shared with the parent where not planned again).
struct Node {
    parent: Option<usize>,
    added: Option<(usize, Constraint)>,
    plans: Vec<Rc<Planned>>,
    cost: f64,
    /// Each member's meta-agent (the least member index in it): the members of one are planned
    /// together by the joint search.
    groups: Rc<Vec<usize>>,
}

/// The constraints on `member` at `node`: its own and its ancestors'.
fn constraints_of(nodes: &[Node], mut node: usize, member: usize) -> Vec<Constraint> {
    let mut out = Vec::new();
    loop {
        if let Some((m, c)) = nodes[node].added
            && m == member
        {
            out.push(c);
        }
        match nodes[node].parent {
            Some(p) => node = p,
            None => return out,
        }
    }
}

/// How many pairs of members' routes come closer than `radius_km`.
fn conflicting_pairs(plans: &[Rc<Planned>], radius_km: f64) -> usize {
    let mut count = 0;
    for i in 0..plans.len() {
        for j in i + 1..plans.len() {
            count += usize::from(
                approach::first_conflict(&plans[i].path, &plans[j].path, radius_km).is_some(),
            );
        }
    }
    count
}

/// An open node: the cheapest first, among equal cost the fewer conflicting pairs (CBS's usual
/// tie-break: a node nearer to conflict-free), then the older.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Open {
    cost: f64,
    conflicts: usize,
    node: usize,
}

impl Eq for Open {}

impl Ord for Open {
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        other
            .cost
            .total_cmp(&self.cost)
            .then(other.conflicts.cmp(&self.conflicts))
            .then(other.node.cmp(&self.node))
    }
}

impl PartialOrd for Open {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}

/// The earliest moment two members' routes are closer than `radius_km`: (member, its leg), the
/// other (member, its leg); ties to the first pair in index order.
fn earliest_conflict(plans: &[Rc<Planned>], radius_km: f64) -> Option<[(usize, usize); 2]> {
    let mut best: Option<(f64, [(usize, usize); 2])> = None;
    for i in 0..plans.len() {
        for j in i + 1..plans.len() {
            if let Some((t, li, lj)) =
                approach::first_conflict(&plans[i].path, &plans[j].path, radius_km)
                && best.is_none_or(|(b, _)| t < b)
            {
                best = Some((t, [(i, li), (j, lj)]));
            }
        }
    }
    best.map(|(_, c)| c)
}

/// The constraints of the two children of a conflict as places in time, when the conflict is
/// near enough to a waypoint of each: i at waypoint v at t_i and j at u at t_j. If i is at v at
/// a time t and j at u at s, then at the later of the two the earlier one is within
/// `speed |t - s|` of its waypoint (still in the air, when that is less than its least time
/// from the waypoint to its target), so they are closer than |v - u| + speed_max |t - s|. With
/// windows [t_i - a, t_i + a] and [t_j - a, t_j + a] such that
/// |v - u| + speed_max (|t_i - t_j| + 2a) is below the radius, no routes that keep the separation break both children's
/// constraints, and each forbids every route through its waypoint near that time, whatever
/// the move it arrives by (a far stronger split than a move's, on an open map). Of the
/// waypoints from one before each conflicting leg to one after it, the pair with the widest
/// windows; None when none has a > `TIME_TOLERANCE_S`.
fn forbid_places(
    i: &Planned,
    li: usize,
    j: &Planned,
    lj: usize,
    radius_km: f64,
) -> Option<[Constraint; 2]> {
    let speed = |p: &Planned| {
        let (d, t) = (&p.path, p.path.arrival_s() - p.path.departure_s());
        let length: f64 = d.points_km.windows(2).map(|w| distance(w[0], w[1])).sum();
        if t > 0.0 { length / t } else { 0.0 }
    };
    let s_max = speed(i).max(speed(j));
    if s_max <= 0.0 {
        return None;
    }
    // the least time from a waypoint to the member's target
    let to_target = |p: &Planned, k: usize, s: f64| {
        distance(p.path.points_km[k], *p.path.points_km.last().unwrap()) / s
    };
    let mut best: Option<(f64, usize, usize)> = None;
    let near = |leg: usize, p: &Planned| leg.saturating_sub(1)..=(leg + 2).min(p.places.len() - 1);
    for ki in near(li, i) {
        for kj in near(lj, j) {
            let (v, u) = (i.path.points_km[ki], j.path.points_km[kj]);
            let gap = (i.path.times_s[ki] - j.path.times_s[kj]).abs();
            let room = (radius_km - distance(v, u)) / s_max - gap;
            let reach = to_target(i, ki, speed(i)).min(to_target(j, kj, speed(j))) - gap;
            // 2a < room (strictly) and 2a <= reach
            let a = (0.499 * room).min(0.5 * reach);
            if a > TIME_TOLERANCE_S && best.is_none_or(|(b, _, _)| a > b) {
                best = Some((a, ki, kj));
            }
        }
    }
    let (a, ki, kj) = best?;
    let at = |p: &Planned, k: usize| Constraint {
        from: None,
        to: p.places[k],
        t0_s: p.path.times_s[k] - a,
        t1_s: p.path.times_s[k] + a,
    };
    Some([at(i, ki), at(j, kj)])
}

use crate::geom::distance_3d as distance;

/// The constraints of the two children of a conflict between member i's leg `li` and member
/// j's leg `lj` (CCBS's unsafe intervals, Andreychuk et al. 2019): the conflict depends only on
/// how long after j's move i's starts, and the offsets at which they conflict are an interval
/// (L, U) around the conflict's d0 = t_i - t_j (`approach::conflicting_offsets`). Child i may not
/// start its move in [t_i - e, t_j + U - e), child j may not start its in [t_j - e, t_i - L - e):
/// routes that broke both would fly the two moves at an offset strictly within (L, U), which
/// conflicts, so every set of routes that keeps the separation keeps one child's constraint. The
/// margin e (`search::TIME_TOLERANCE_S`, less where the interval is that narrow) takes in the
/// rounding of a start time re-found by a search, and both windows hold the move made.
fn forbid(i: &Planned, li: usize, j: &Planned, lj: usize, radius_km: f64) -> [Constraint; 2] {
    let (ti, tj) = (i.path.times_s[li], j.path.times_s[lj]);
    let d0 = ti - tj;
    let (mi, mj) = (
        approach::Move::of(&i.path, li),
        approach::Move::of(&j.path, lj),
    );
    if let Some(at) = forbid_places(i, li, j, lj, radius_km) {
        return at;
    }
    let window = |plan: &Planned, leg: usize, t0: f64, t1: f64| Constraint {
        from: Some(plan.places[leg]),
        to: plan.places[leg + 1],
        t0_s: t0,
        t1_s: t1,
    };
    let e = TIME_TOLERANCE_S;
    match approach::conflicting_offsets(&mi, &mj, d0, radius_km) {
        Some((lower, upper)) if upper > d0 && lower < d0 => {
            let e = e.min(0.5 * (upper - d0)).min(0.5 * (d0 - lower));
            [
                window(i, li, ti - e, tj + upper - e),
                window(j, lj, tj - e, ti - lower - e),
            ]
        }
        // the moves found conflicting at a piece's very end: forbid exactly the moves made
        _ => [window(i, li, ti - e, ti + e), window(j, lj, tj - e, tj + e)],
    }
}

/// After how many conflicts between two members (counted over the whole search) they are
/// merged into a meta-agent, planned from then on by the joint search of the two
/// (`search::pair_search`; Sharon et al. 2012, MA-CBS). Measured on `fleet-four-threats`
/// (docs/benchmarks.md, "A fleet").
pub const MERGE_AFTER: usize = 2;

/// The most members of one meta-agent: the joint search's labels grow as the product of its
/// members', so larger groups are split on as before.
pub const MAX_GROUP: usize = 3;

/// The most joint labels the meta-agents' searches of one run may make together (about 200
/// bytes each for three members; about 5 s of work in all), each within `max_labels`: they
/// bound what merging adds to a run. Once spent, no more merges are made, and a replan of a
/// meta-agent that needs more stops the search (`Stop::MaxLabels`, with the lower bound).
pub const GROUP_LABELS: u64 = 1_000_000;

/// How a replan of a member (with its partner, if it has one) ended: the new routes (member,
/// route), or none (no routes keep the constraints), or stopped.
enum Replanned {
    Found(Vec<(usize, Rc<Planned>)>),
    NoPath,
    Stopped(Stop),
}

/// Conflict-based search for the routes of least sum of costs that keep
/// `rules.separation_km` (see the module's doc), with at most `max_nodes` high-level nodes:
/// past it, `Stopped` with `Stop::MaxNodes` and the cheapest open node's cost as the lower
/// bound. `NoPath { member: Some(k) }` when member k has no route even alone, `None` when every
/// node was refused (no routes keep the separation). `budget` counts every expansion.
///
/// Two members that have conflicted `MERGE_AFTER` times become a meta-agent at the node where
/// they conflict again: the node's routes of the two are replaced by the joint search's
/// optimum of the pair under both members' constraints (never cheaper than before, and a lower
/// bound of every separated route set that keeps them, so the node's cost stays a bound), and
/// from then on a constraint on either replans both jointly. Pairs only: a member already in
/// a meta-agent is split on as before.
pub fn cbs(
    members: &[Member],
    rules: &FleetRules,
    max_nodes: usize,
    budget: &mut Budget<'_>,
) -> Result<FleetPlan> {
    if max_nodes == 0 {
        return Err(Error::parameter("max_nodes", "must be at least 1, got 0"));
    }
    let n = members.len();
    let graphs = graphs(members)?;
    let mut to_go = ToGoCache::new(n, rules.separation_km);
    let stopped = |stop: Stop, lower_bound: Option<f64>, nodes: usize, labels: u64| {
        FleetPlan::ended(
            FleetStatus::Stopped {
                stop,
                lower_bound,
                nodes,
            },
            n,
            nodes,
            labels,
        )
    };
    let mut root = Vec::with_capacity(n);
    for (k, member) in members.iter().enumerate() {
        match search::search(member, &graphs[k], &Rules::none(), budget)? {
            MemberSearch::Found(p) => root.push(Rc::new(p)),
            MemberSearch::NoPath => {
                let status = FleetStatus::NoPath { member: Some(k) };
                return Ok(FleetPlan::ended(status, n, 1, budget.expanded()));
            }
            MemberSearch::Stopped(stop) => return Ok(stopped(stop, None, 1, budget.expanded())),
        }
    }
    let cost_of = |plans: &[Rc<Planned>]| plans.iter().map(|p| p.route.cost).sum::<f64>();
    let mut nodes = vec![Node {
        parent: None,
        added: None,
        cost: cost_of(&root),
        plans: root,
        groups: Rc::new((0..n).collect()),
    }];
    let radius_km = rules.separation_km + SEPARATION_SLACK_KM;
    let pairs = |plans: &[Rc<Planned>]| {
        if rules.separation_km > 0.0 {
            conflicting_pairs(plans, radius_km)
        } else {
            0
        }
    };
    let mut open = BinaryHeap::from([Open {
        cost: nodes[0].cost,
        conflicts: pairs(&nodes[0].plans),
        node: 0,
    }]);
    // conflicts split on per pair of members, over the whole search
    let mut met = vec![0usize; n * n];
    // pairs whose merge outgrew the joint search's labels
    let mut unmergeable = vec![false; n * n];
    let mut joint_left = GROUP_LABELS;
    'nodes: while let Some(Open {
        cost: bound,
        conflicts: node_pairs,
        node: at,
    }) = open.pop()
    {
        if !budget.in_time() {
            let stop = budget.stopped().unwrap_or(Stop::Interrupted);
            return Ok(stopped(stop, Some(bound), nodes.len(), budget.expanded()));
        }
        let conflict = if rules.separation_km > 0.0 {
            earliest_conflict(&nodes[at].plans, radius_km)
        } else {
            None
        };
        let Some(conflict) = conflict else {
            let plans = nodes[at].plans.iter().map(|p| (**p).clone()).collect();
            let order = (0..n).collect();
            return Ok(FleetPlan::found(
                rules,
                plans,
                nodes.len(),
                budget.expanded(),
                order,
            ));
        };
        let [(i, li), (j, lj)] = conflict;
        let groups = Rc::clone(&nodes[at].groups);
        met[i * n + j] += 1;
        let size = |g: usize| groups.iter().filter(|&&h| h == g).count();
        if met[i * n + j] > MERGE_AFTER
            && !unmergeable[i * n + j]
            && joint_left > 0
            && groups[i] != groups[j]
            && size(groups[i]) + size(groups[j]) <= MAX_GROUP
        {
            // merge i's and j's meta-agents at this node: their joint optimum under the node's
            // constraints
            let (from, into) = (groups[i].max(groups[j]), groups[i].min(groups[j]));
            let merged: Vec<usize> = groups
                .iter()
                .map(|&g| if g == from { into } else { g })
                .collect();
            match replan(
                members,
                &graphs,
                &nodes,
                at,
                &merged,
                i,
                None,
                rules,
                &mut to_go,
                &mut joint_left,
                budget,
            )? {
                Replanned::Found(routes) => {
                    let node = &mut nodes[at];
                    for (k, p) in routes {
                        node.plans[k] = p;
                    }
                    node.groups = Rc::new(merged);
                    node.cost = cost_of(&node.plans);
                    let conflicts = pairs(&node.plans);
                    open.push(Open {
                        cost: bound.max(node.cost),
                        conflicts,
                        node: at,
                    });
                }
                Replanned::NoPath => {}
                // the joint search outgrew its labels: the two are split on instead
                Replanned::Stopped(Stop::MaxLabels) => unmergeable[i * n + j] = true,
                Replanned::Stopped(stop) => {
                    return Ok(stopped(stop, Some(bound), nodes.len(), budget.expanded()));
                }
            }
            if !unmergeable[i * n + j] {
                continue 'nodes;
            }
        }
        let cost = nodes[at].cost;
        let children = forbid(&nodes[at].plans[i], li, &nodes[at].plans[j], lj, radius_km);
        for (member, added) in [(i, children[0]), (j, children[1])] {
            if nodes.len() >= max_nodes {
                return Ok(stopped(
                    Stop::MaxNodes,
                    Some(bound),
                    nodes.len(),
                    budget.expanded(),
                ));
            }
            match replan(
                members,
                &graphs,
                &nodes,
                at,
                &groups,
                member,
                Some(added),
                rules,
                &mut to_go,
                &mut joint_left,
                budget,
            )? {
                Replanned::Found(routes) => {
                    let mut plans = nodes[at].plans.clone();
                    for (k, p) in routes {
                        plans[k] = p;
                    }
                    let child_cost = cost_of(&plans);
                    let child_pairs = pairs(&plans);
                    // the bypass (Boyarski et al. 2015): a route as cheap with fewer conflicts
                    // keeps the node's constraints too, so the node takes it instead of
                    // splitting; the conflicts fall each time, so this ends
                    if child_cost <= cost + SAME_COST && child_pairs < node_pairs {
                        nodes[at].plans = plans;
                        nodes[at].cost = child_cost;
                        open.push(Open {
                            cost: bound.max(child_cost),
                            conflicts: child_pairs,
                            node: at,
                        });
                        continue 'nodes;
                    }
                    open.push(Open {
                        cost: bound.max(child_cost),
                        conflicts: child_pairs,
                        node: nodes.len(),
                    });
                    nodes.push(Node {
                        parent: Some(at),
                        added: Some((member, added)),
                        plans,
                        cost: child_cost,
                        groups: Rc::clone(&groups),
                    });
                }
                // no route keeps this child's constraints: the child is refused
                Replanned::NoPath => {}
                Replanned::Stopped(stop) => {
                    return Ok(stopped(stop, Some(bound), nodes.len(), budget.expanded()));
                }
            }
        }
    }
    let status = FleetStatus::NoPath { member: None };
    Ok(FleetPlan::ended(status, n, nodes.len(), budget.expanded()))
}

/// Member `member`'s cheapest route under node `at`'s constraints and `added` (the other
/// members' routes at the node to avoid where it costs nothing), or, when `groups` puts it in a
/// meta-agent with others, the meta-agent's joint optimum under its members' constraints.
#[allow(clippy::too_many_arguments)]
fn replan(
    members: &[Member],
    graphs: &[Graph],
    nodes: &[Node],
    at: usize,
    groups: &[usize],
    member: usize,
    added: Option<Constraint>,
    rules: &FleetRules,
    to_go: &mut ToGoCache,
    joint_left: &mut u64,
    budget: &mut Budget<'_>,
) -> Result<Replanned> {
    let n = members.len();
    let constraints_with = |k: usize| {
        let mut c = constraints_of(nodes, at, k);
        if k == member {
            c.extend(added);
        }
        c
    };
    let group: Vec<usize> = (0..n).filter(|&k| groups[k] == groups[member]).collect();
    if group.len() > 1 {
        let constraints: Vec<Vec<Constraint>> =
            group.iter().map(|&k| constraints_with(k)).collect();
        let costs = to_go.get_all(members, graphs, &group, budget)?;
        let group_rules: Vec<Rules<'_>> = (0..group.len())
            .map(|m| Rules {
                reservations: &[],
                separation_km: rules.separation_km,
                constraints: &constraints[m],
                avoid: &[],
                max_labels: rules.max_labels.min(*joint_left),
                to_go: costs[m],
            })
            .collect();
        let member_refs: Vec<&Member> = group.iter().map(|&k| &members[k]).collect();
        let graph_refs: Vec<&Graph> = group.iter().map(|&k| &graphs[k]).collect();
        let rule_refs: Vec<&Rules<'_>> = group_rules.iter().collect();
        let (found, made) = search::group_search(
            &member_refs,
            &graph_refs,
            &rule_refs,
            rules.separation_km,
            budget,
        )?;
        *joint_left = joint_left.saturating_sub(made);
        return Ok(match found {
            GroupSearch::Found(plans) => Replanned::Found(
                group
                    .iter()
                    .zip(plans)
                    .map(|(&k, p)| (k, Rc::new(p)))
                    .collect(),
            ),
            GroupSearch::NoPath => Replanned::NoPath,
            GroupSearch::Stopped(stop) => Replanned::Stopped(stop),
        });
    }
    let constraints = constraints_with(member);
    let others: Vec<TimedPath> = (0..n)
        .filter(|&k| k != member)
        .map(|k| nodes[at].plans[k].path.clone())
        .collect();
    let member_rules = Rules {
        reservations: &[],
        separation_km: rules.separation_km,
        constraints: &constraints,
        avoid: &others,
        max_labels: rules.max_labels,
        to_go: to_go.get(members, graphs, member, budget)?,
    };
    Ok(
        match search::search(&members[member], &graphs[member], &member_rules, budget)? {
            MemberSearch::Found(p) => Replanned::Found(vec![(member, Rc::new(p))]),
            MemberSearch::NoPath => Replanned::NoPath,
            MemberSearch::Stopped(stop) => Replanned::Stopped(stop),
        },
    )
}
