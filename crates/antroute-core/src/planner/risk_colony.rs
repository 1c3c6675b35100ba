//! The ant colony in risk mode (docs/guide/risk.md): the world's (cell, heading) lattice with
//! the radar areas open, each move costing its length plus `mu` times its hazard
//! (`threat::risk`, from the world's `RiskTable`). The risk enters the threat factor, lambda =
//! length / cost (the paper's 1 / (1 + T / P_r) with the hazard in the threat's place: 1 where a
//! move is unseen), the visibility (the bound on the cost still to go), the deposit and the
//! ranking of walks (the cost, `ColonySpace::tour_cost`), and the local improvement (the
//! cheapest route in a corridor, `Refinable`). The colony's front (`front_colony`) is the
//! non-dominated set of the routes of colonies spread over `mu`, each with its own pheromone
//! (the weighted multi-colony scheme of Iredi, Merkle and Middendorf 2001, a colony per
//! weight): `aco` in risk mode plans the point of it the budget selects.

use crate::error::{Error, Result};
use crate::executor::{Budget, Observer, Rounds, Termination, Waypoints};
use crate::geom::Point;
use crate::planner::aco::{
    AcoParams, ColonySpace, Heuristic, Powers, eta, member_seed, plan_over, static_weight,
};
use crate::planner::pareto::{Front, front_within};
use crate::planner::pareto::{FrontPoint, RiskTable};
use crate::planner::{EXPANSIONS_PER_ROUND, Outcome};
use crate::scenario::Budget as RiskBudget;
use crate::space::{Refinable, StateSpace};
use crate::threat::risk::hazard_of;
use crate::world::{Footprint, World};
use std::any::Any;
use std::sync::Arc;
use std::time::Instant;

/// The lattice of a world in risk mode as the colony's space, each move costing
/// `length + mu hazard` cells.
pub struct RiskColony<'w> {
    world: &'w World,
    table: Arc<RiskTable>,
    /// Cells of length one unit of hazard is worth (0: the length alone).
    mu: f64,
}

impl<'w> RiskColony<'w> {
    pub fn new(world: &'w World, table: Arc<RiskTable>, mu: f64) -> Self {
        RiskColony { world, table, mu }
    }

    /// The cost of a move of length `len` and hazard `h` (`len` for mu = 0, where an infinite
    /// hazard would make it NaN).
    #[inline]
    fn cost(&self, len: f64, h: f64) -> f64 {
        if self.mu == 0.0 {
            len
        } else {
            len + self.mu * h
        }
    }

    /// The lower bound on the cost from `cell` to the target: the least length plus mu times
    /// the least hazard (each over the moves, turn limit ignored, so the sum is a consistent
    /// bound on the sum).
    #[inline]
    fn bound(&self, cell: usize) -> f64 {
        self.cost(self.table.to_length[cell], self.table.to_hazard[cell])
    }

    /// The heading of the move from `a` to `b`.
    fn heading(&self, a: usize, b: usize) -> usize {
        let lattice = self.world.lattice();
        (0..lattice.dirs.len())
            .find(|&k| lattice.allowed(a, false) & (1 << k) != 0 && lattice.step(a, k as u8) == b)
            .expect("a route's moves are the lattice's")
    }

    /// The cost of a route of cells, the start first, added move by move as `tour_cost` adds
    /// a walk's.
    fn cost_of(&self, cells: &[usize]) -> f64 {
        let lattice = self.world.lattice();
        let d = lattice.dirs.len();
        cells
            .windows(2)
            .map(|w| {
                let k = self.heading(w[0], w[1]);
                self.cost(lattice.dir_len[k], self.table.hazard[w[0] * d + k])
            })
            .sum()
    }

    /// The length (cells) and hazard of a route of cells, the start first.
    pub fn measure(&self, cells: &[usize]) -> (f64, f64) {
        let lattice = self.world.lattice();
        let d = lattice.dirs.len();
        cells.windows(2).fold((0.0, 0.0), |(len, h), w| {
            let k = self.heading(w[0], w[1]);
            (
                len + lattice.dir_len[k],
                h + self.table.hazard[w[0] * d + k],
            )
        })
    }
}

impl Waypoints for RiskColony<'_> {
    fn waypoint(&self, cell: usize) -> Point {
        self.world.lattice().point(cell)
    }
}

impl ColonySpace<16> for RiskColony<'_> {
    fn node_count(&self) -> usize {
        ColonySpace::<16>::node_count(self.world)
    }

    fn slot_count(&self) -> usize {
        ColonySpace::<16>::slot_count(self.world)
    }

    fn slot_offset(&self, slot: usize) -> isize {
        ColonySpace::<16>::slot_offset(self.world, slot)
    }

    fn slot_length(&self, slot: usize) -> f64 {
        ColonySpace::<16>::slot_length(self.world, slot)
    }

    fn next_slots(&self, slot: usize) -> &[u8] {
        ColonySpace::<16>::next_slots(self.world, slot)
    }

    fn start_slots(&self) -> &[u8] {
        ColonySpace::<16>::start_slots(self.world)
    }

    fn start_node(&self) -> usize {
        self.world.start_index()
    }

    fn target_node(&self) -> usize {
        self.world.target_index()
    }

    fn check_params(&self, params: &AcoParams) -> Result<()> {
        ColonySpace::<16>::check_params(self.world, params)
    }

    fn default_max_steps(&self) -> usize {
        ColonySpace::<16>::default_max_steps(self.world)
    }

    /// The shortest length to the target over the moves (radar areas open).
    fn distance_to_go(&self, _give_up: &dyn Fn() -> bool) -> Option<f64> {
        Some(self.table.to_length[self.world.start_index()])
    }

    /// lambda = length / cost and the visibility of the cost (`bound`), raised as every space's
    /// are; 0 where the move is not allowed (off the map, into a no-fly zone, to a cell from
    /// which the target cannot be reached). A move into a radar's certain-detection disk
    /// (infinite hazard) keeps the least weight: it is allowed (risk mode forbids no radar
    /// area), and no route that avoids it is worse.
    fn move_weights(
        &self,
        params: &AcoParams,
        _parallel: bool,
        budget: &Budget,
    ) -> Option<Vec<f32>> {
        let lattice = self.world.lattice();
        let (cells, d) = (lattice.cell_count(), lattice.dirs.len());
        let powers = Powers::of(params);
        let target = self.world.scenario().target_point();
        let straight = |c: usize| lattice.point(c).dist(target);
        let d_max = if params.heuristic == Heuristic::Original {
            (0..cells).map(straight).fold(0.0, f64::max)
        } else {
            f64::NAN
        };
        let along_bound = matches!(params.heuristic, Heuristic::Geodesic | Heuristic::Progress);
        let live = params
            .prune_dead_ends
            .then(|| lattice.live_states(self.world.target_index(), false));
        let mut weights = vec![0f32; cells * d];
        for (cell, row) in weights.chunks_mut(d).enumerate() {
            if cell % lattice.cols == 0 && budget.spent().is_some() {
                return None;
            }
            let mut mask = lattice.allowed(cell, false);
            while mask != 0 {
                let k = mask.trailing_zeros() as usize;
                mask &= mask - 1;
                let next = lattice.step(cell, k as u8);
                if self.table.to_length[next].is_infinite()
                    || live.as_ref().is_some_and(|l| !l[next * d + k])
                {
                    continue;
                }
                let len = lattice.dir_len[k];
                let c = self.cost(len, self.table.hazard[cell * d + k]);
                let lambda = if c.is_finite() { len / c } else { 0.0 };
                let (g_i, g_j) = if along_bound {
                    (self.bound(cell), self.bound(next))
                } else {
                    (f64::NAN, straight(next))
                };
                let eta = if c.is_finite() && g_j.is_finite() {
                    eta(params.heuristic, c, g_i, g_j, d_max)
                } else {
                    0.0
                };
                row[k] = if eta > 0.0 && lambda > 0.0 {
                    powers.weight(eta, powers.lambda_term(lambda))
                } else {
                    static_weight(0.0)
                };
            }
        }
        Some(weights)
    }

    /// Over the allowed moves, radar areas open.
    fn reachable(&self, _params: &AcoParams, give_up: &dyn Fn() -> bool) -> Option<bool> {
        self.world.reachable_within(false, give_up)
    }

    fn costs_by_node(&self) -> bool {
        true
    }

    fn tour_cost(&self, nodes: &[u32], slots: &[u8]) -> f64 {
        let lattice = self.world.lattice();
        let d = lattice.dirs.len();
        nodes
            .iter()
            .zip(slots)
            .map(|(&c, &k)| {
                let k = k as usize;
                self.cost(lattice.dir_len[k], self.table.hazard[c as usize * d + k])
            })
            .sum()
    }

    /// Nothing is kept: the weights depend on `mu`, and the colonies of a front are many.
    fn cached<T: Any + Send + Sync + Footprint>(
        &self,
        _key: &str,
        make: impl FnOnce() -> Option<T>,
    ) -> Option<Arc<T>> {
        make().map(Arc::new)
    }
}

/// The lattice around a route, each move costing `length + mu hazard`: the local improvement's
/// space in risk mode.
pub struct RiskCorridor<'a> {
    space: &'a RiskColony<'a>,
    /// For each map cell, its index among `cells`, or `u32::MAX` outside the corridor.
    local_of: Vec<u32>,
    cells: Vec<usize>,
}

impl RiskCorridor<'_> {
    fn local(&self, cell: usize) -> Option<usize> {
        let l = self.local_of[cell];
        (l != u32::MAX).then_some(l as usize)
    }

    fn cell(&self, state: usize) -> usize {
        self.cells[state / self.space.world.lattice().dirs.len()]
    }

    fn moves(&self, cell: usize, prev: Option<u8>, out: &mut Vec<(usize, f64)>) {
        let lattice = self.space.world.lattice();
        let d = lattice.dirs.len();
        let mask = lattice.allowed(cell, false);
        for &k in lattice.next_dirs(prev) {
            if mask & (1 << k) != 0
                && let Some(next) = self.local(lattice.step(cell, k))
            {
                let c = self.space.cost(
                    lattice.dir_len[k as usize],
                    self.space.table.hazard[cell * d + k as usize],
                );
                if c.is_finite() {
                    out.push((next * d + k as usize, c));
                }
            }
        }
    }
}

impl StateSpace for RiskCorridor<'_> {
    fn state_count(&self) -> usize {
        self.cells.len() * self.space.world.lattice().dirs.len()
    }

    fn start_states(&self, out: &mut Vec<(usize, f64)>) {
        self.moves(self.space.world.start_index(), None, out)
    }

    fn successors(&self, state: usize, out: &mut Vec<(usize, f64)>) {
        let d = self.space.world.lattice().dirs.len();
        self.moves(self.cell(state), Some((state % d) as u8), out)
    }

    fn lower_bound(&self, state: usize) -> f64 {
        self.space.bound(self.cell(state))
    }

    fn start_lower_bound(&self) -> f64 {
        self.space.bound(self.space.world.start_index())
    }

    fn is_goal(&self, state: usize) -> bool {
        self.cell(state) == self.space.world.target_index()
    }

    fn start_waypoint(&self) -> Point {
        self.space.waypoint(self.space.world.start_index())
    }

    fn waypoint(&self, state: usize) -> Point {
        self.space.waypoint(self.cell(state))
    }
}

impl Refinable for RiskColony<'_> {
    type Narrow<'a>
        = RiskCorridor<'a>
    where
        Self: 'a;

    /// The route's cost, as its walk's (`tour_cost`).
    fn route_length(&self, route: &[usize]) -> f64 {
        self.cost_of(route)
    }

    fn around(&self, route: &[usize], radius: f64) -> Option<RiskCorridor<'_>> {
        let lattice = self.world.lattice();
        let cells = lattice.corridor(route, radius);
        let mut local_of = vec![u32::MAX; lattice.cell_count()];
        for (i, &c) in cells.iter().enumerate() {
            local_of[c] = i as u32;
        }
        let corridor = RiskCorridor {
            space: self,
            local_of,
            cells,
        };
        (corridor.local(self.world.start_index()).is_some()
            && corridor.local(self.world.target_index()).is_some())
        .then_some(corridor)
    }

    fn route_of(narrow: &RiskCorridor<'_>, states: &[usize]) -> (Vec<usize>, f64) {
        let cells: Vec<usize> = std::iter::once(narrow.space.world.start_index())
            .chain(states.iter().map(|&s| narrow.cell(s)))
            .collect();
        let cost = narrow.space.cost_of(&cells);
        (cells, cost)
    }
}

/// The weights of a front's colonies after the first (mu = 0, the shortest): `scale` times
/// 2^(e / 2) for e in `MU_EXPONENTS` (a factor of 2^12 either way of the scale covers the
/// slopes of the paper's and the generated maps' fronts).
const MU_EXPONENTS: std::ops::RangeInclusive<i32> = -8..=24;

/// The colony's front: its non-dominated routes, and what the colonies did.
pub struct ColonyFront {
    /// The colonies' own front before the local improvement (None when it did not run).
    pub unrefined: Option<Vec<FrontPoint>>,
    /// In increasing length and strictly decreasing hazard, as the colonies measured them
    /// (from the risk table; the checker measures them again).
    pub points: Vec<FrontPoint>,
    /// Each colony's weight mu and outcome, in the order they ran.
    pub colonies: Vec<(f64, Outcome)>,
    /// How the last colony ended (`Interrupted` or `TimeLimit` ends the front early).
    pub termination: Termination,
}

/// A route a colony found, measured.
struct Found {
    cells: Vec<usize>,
    length: f64,
    hazard: f64,
}

/// The front of the colonies spread over `mu` on `world` (flat, radar areas open), each with
/// `params` and a seed of its own (`member_seed(seed, colony)`), all within `params`' time
/// limit from `started`. The first colony weighs length alone; the scale of the others' mu is
/// the cells a unit of hazard is worth between the shortest route's hazard and the least
/// hazard's bound: `L / (H_shortest - H_least)`, L the shortest length to the target.
pub fn front_colony(
    world: &World,
    params: &AcoParams,
    seed: u64,
    observer: &mut dyn Observer,
    started: Instant,
) -> Result<ColonyFront> {
    if world.scenario().terrain.is_some() {
        return Err(Error::scenario(
            &world.scenario().name,
            "terrain",
            "the colonies' front plans on flat maps only: over [terrain] the exact front \
             (planner optimal) has it",
        ));
    }
    let table = RiskTable::of(world)?;
    let lattice = world.lattice();
    let start = world.start_index();
    let mut colonies = Vec::new();
    let mut found: Vec<Found> = Vec::new();
    let mut termination = Termination::MaxIterations;
    // a colony's run: how it ended, and its route's hazard
    let mut run =
        |mu: f64, observer: &mut dyn Observer| -> Result<(Option<Termination>, Option<f64>)> {
            let space = RiskColony::new(world, table.clone(), mu);
            let member = colonies.len();
            let outcome = plan_over::<RiskColony<'_>, 16>(
                &space,
                params.clone(),
                member_seed(seed, member),
                observer,
                started,
            )?;
            let mut hazard_found = None;
            if let Some(route) = &outcome.route {
                let cells: Vec<usize> = route
                    .iter()
                    .map(|p| lattice.index([p.x.round() as i64, p.y.round() as i64]))
                    .collect();
                let (length, hazard) = space.measure(&cells);
                hazard_found = Some(hazard);
                found.push(Found {
                    cells,
                    length,
                    hazard,
                });
            }
            let ended = outcome.colony.as_ref().map(|c| c.termination);
            colonies.push((mu, outcome));
            Ok((ended, hazard_found))
        };
    let (first, first_hazard) = run(0.0, observer)?;
    let stops = |t: Option<Termination>| {
        matches!(
            t,
            Some(Termination::Interrupted | Termination::TimeLimit | Termination::Unreachable)
        )
    };
    let shortest_is_safest = first_hazard.is_some_and(|h| h <= table.to_hazard[start]);
    if stops(first) {
        termination = first.expect("stops on a termination");
    } else if !shortest_is_safest {
        // (a shortest route as safe as the least hazard's bound is the whole front)
        let shortest = table.to_length[start];
        let spread = first_hazard.unwrap_or(f64::NAN) - table.to_hazard[start];
        let scale = if spread.is_finite() && spread > 1e-12 {
            shortest / spread
        } else {
            shortest.max(1.0)
        };
        for e in MU_EXPONENTS {
            let (ended, _) = run(scale * 2f64.powf(f64::from(e) / 2.0), observer)?;
            if stops(ended) {
                termination = ended.expect("stops on a termination");
                break;
            }
        }
    }
    let colonies_front: Vec<FrontPoint> = non_dominated(found)
        .into_iter()
        .map(|f| FrontPoint {
            waypoints: f.cells.iter().map(|&c| lattice.point(c)).collect(),
            length_cells: f.length,
            hazard: f.hazard,
        })
        .collect();
    let stopped = matches!(
        termination,
        Termination::Interrupted | Termination::TimeLimit
    );
    let points = if params.refine && !stopped && !colonies_front.is_empty() {
        improved(world, &colonies_front, params, started, observer)?
    } else {
        None
    };
    Ok(ColonyFront {
        unrefined: points.is_some().then(|| colonies_front.clone()),
        points: points.unwrap_or(colonies_front),
        colonies,
        termination,
    })
}

/// The colonies' front improved: the exact front over the corridor of `CORRIDOR_CELLS` around
/// its routes (the local improvement of a single colony, `aco::refine`, with two costs). Every
/// route of the colonies lies in it, so no point gets worse. None when the time limit or a stop
/// (asked every `EXPANSIONS_PER_ROUND` expansions) ended it, or it needed more labels than the
/// limit: the colonies' front stands.
fn improved(
    world: &World,
    front: &[FrontPoint],
    params: &AcoParams,
    started: Instant,
    observer: &mut dyn Observer,
) -> Result<Option<Vec<FrontPoint>>> {
    const CORRIDOR_CELLS: f64 = 2.0;
    let lattice = world.lattice();
    let mut inside = vec![false; lattice.cell_count()];
    for point in front {
        let cells: Vec<usize> = point
            .waypoints
            .iter()
            .map(|p| lattice.index([p.x.round() as i64, p.y.round() as i64]))
            .collect();
        for c in lattice.corridor(&cells, CORRIDOR_CELLS) {
            inside[c] = true;
        }
    }
    let deadline = params
        .time_limit_s
        .map(|t| started + std::time::Duration::from_secs_f64(t));
    let mut rounds = Rounds::until(observer, EXPANSIONS_PER_ROUND, deadline);
    let found = front_within(world, Some(&inside), f64::INFINITY, || rounds.tick(|| None));
    Ok(match found {
        Ok(Front::Found(points, _)) if !points.is_empty() => Some(points),
        Ok(_) => None,
        Err(Error::Limit { .. }) => None,
        Err(e) => return Err(e),
    })
}

/// The routes no other is at least as short and as safe as, in increasing length (lengths
/// within 1e-9 cells count as equal: the same moves in another order).
fn non_dominated(mut found: Vec<Found>) -> Vec<Found> {
    found.sort_by(|a, b| {
        a.length
            .total_cmp(&b.length)
            .then(a.hazard.total_cmp(&b.hazard))
    });
    let mut front: Vec<Found> = Vec::new();
    for f in found {
        if front.last().is_some_and(|l| f.hazard >= l.hazard) {
            continue;
        }
        while front.last().is_some_and(|l| l.length >= f.length - 1e-9) {
            front.pop();
        }
        front.push(f);
    }
    front
}

/// The point of a front (increasing length, decreasing hazard) the budget selects, and whether
/// it keeps the budget: the least hazard within a length budget of `max_cells` (else the
/// shortest point), or the shortest within a hazard budget (else the least hazard).
pub fn select(
    points: &[FrontPoint],
    max_cells: Option<f64>,
    max_hazard: Option<f64>,
) -> (usize, bool) {
    match (max_cells, max_hazard) {
        (Some(max), _) => match points.iter().rposition(|p| p.length_cells <= max + 1e-9) {
            Some(i) => (i, true),
            None => (0, false),
        },
        (None, Some(max)) => match points.iter().position(|p| p.hazard <= max) {
            Some(i) => (i, true),
            None => (points.len() - 1, false),
        },
        (None, None) => (points.len() - 1, true),
    }
}

/// `aco` in risk mode: the colonies' front (`front_colony`), and the point of it the world's
/// budget selects, as the route; the colony's figures are those of the colony that found it,
/// its steps all the colonies'. A budget the front does not keep is said in a warning (and
/// the checker counts the route's `budget_violations`).
pub fn plan(
    world: &World,
    params: &AcoParams,
    seed: u64,
    observer: &mut dyn Observer,
    started: Instant,
) -> Result<Outcome> {
    let km = world.scenario().map.cell_km;
    let front = front_colony(world, params, seed, observer, started)?;
    let (max_cells, max_hazard) = match world.scenario().threat.budget() {
        RiskBudget::LeastRisk => (None, None),
        RiskBudget::Length(max_km) => (Some(max_km / km), None),
        RiskBudget::LengthFactor(factor) => {
            let shortest = crate::planner::pareto::shortest_cells(world, || true)?;
            (shortest.map(|s| factor * s), None)
        }
        RiskBudget::Detection(max) => (None, Some(hazard_of(max))),
    };
    let steps: u64 = front
        .colonies
        .iter()
        .filter_map(|(_, o)| o.colony.as_ref().map(|c| c.steps_total))
        .sum();
    let count = front.colonies.len();
    let mut colonies = front.colonies;
    if front.points.is_empty() {
        // no colony found a route: the first one's outcome says why
        let (_, mut outcome) = colonies.swap_remove(0);
        if let Some(c) = &mut outcome.colony {
            c.steps_total = steps;
            c.termination = front.termination;
        }
        return Ok(outcome);
    }
    let (at, keeps) = select(&front.points, max_cells, max_hazard);
    let point = &front.points[at];
    // the colony whose route it is (the first that found it; for a route of the local
    // improvement, the first colony's figures)
    let at_colony = colonies
        .iter()
        .position(|(_, o)| o.route.as_deref() == Some(&point.waypoints[..]))
        .unwrap_or(0);
    let (_, mut outcome) = colonies.swap_remove(at_colony);
    outcome.route = Some(point.waypoints.clone());
    if let Some(c) = &mut outcome.colony {
        c.steps_total = steps;
        c.termination = front.termination;
        c.warnings.push(format!(
            "risk mode: the route is the budget's point of the colony's front ({} points from \
             {count} colonies, each weighing length + mu x hazard with its own pheromone)",
            front.points.len()
        ));
        if !keeps {
            c.warnings.push(
                "risk mode: no route of the colony's front keeps the budget; the route is the \
                 front's nearest to it (see budget_violations)"
                    .to_string(),
            );
        }
    }
    Ok(outcome)
}
