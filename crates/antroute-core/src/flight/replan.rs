//! The replanners of a flight: `optimal` from the commit state, and the ant colony with a short
//! budget, warm (its pheromone kept from the plan before, modified where the world changed by one
//! of Guntsch and Middendorf's strategies for dynamic ACO) or cold (a fresh trail).

use crate::error::Result;
use crate::executor::{NoObserver, Termination};
use crate::geom::Point;
use crate::planner::aco::{AcoParams, PheromoneOn};
use crate::planner::graph::{Graph, Optimum, optimum, plan_colony};
use crate::world::World;
use serde::{Deserialize, Serialize};
use std::time::{Duration, Instant};

/// What the colony does with its pheromone after the world changed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Strategy {
    /// Keep the trail as it is (moves the change blocked weigh 0 anyway).
    Keep,
    /// Guntsch and Middendorf's restart-strategy: every slot moved half way to the trail's
    /// largest value (tau_max under MAX-MIN), tau <- (1 - l) tau + l tau_max with l = 0.5.
    Restart,
    /// Their eta-strategy, by distance: slots near the change reset towards tau_max, fully
    /// within `ETA_FULL` cells of the changed area and falling linearly to nothing `ETA_REACH`
    /// cells further out, so that the ants explore again where the world changed and keep
    /// what they learned elsewhere.
    Eta,
    /// A fresh trail (a colony started cold).
    Cold,
}

/// The names `--pheromone-strategy` takes.
pub const STRATEGIES: &[&str] = &["keep", "restart", "eta", "cold"];

impl Strategy {
    pub fn parse(name: &str) -> Option<Self> {
        Some(match name {
            "keep" => Strategy::Keep,
            "restart" => Strategy::Restart,
            "eta" => Strategy::Eta,
            "cold" => Strategy::Cold,
            _ => return None,
        })
    }
}

const RESTART_LAMBDA: f64 = 0.5;
const ETA_FULL: f64 = 1.0;
const ETA_REACH: f64 = 4.0;

/// A changed area: a circle round it, cells.
#[derive(Debug, Clone, Copy)]
pub struct ChangedArea {
    pub center: Point,
    pub radius: f64,
}

/// How a flight replans.
#[derive(Debug, Clone)]
pub enum Replanner {
    /// The exact lattice optimum from the commit state.
    Optimal,
    /// The colony: `params` for the plan before take-off, `replan_iterations` iterations for
    /// each replan, and what it does with its pheromone.
    Colony {
        params: AcoParams,
        replan_iterations: usize,
        strategy: Strategy,
    },
}

impl Replanner {
    /// The planner's name in results.
    pub fn name(&self) -> &'static str {
        match self {
            Replanner::Optimal => "optimal",
            Replanner::Colony { .. } => "aco",
        }
    }
}

/// A replanner with what it keeps between plans (the colony's trail).
pub(super) struct Engine {
    pub(super) replanner: Replanner,
    trail: Option<Vec<f64>>,
    /// The colony's nodes when it left `trail` (cells; over terrain, cells x layers).
    nodes: usize,
    plans: u64,
}

/// One plan's route and its iterations (the colony's).
pub(super) struct Planned {
    pub(super) route: Option<Vec<Point>>,
    /// Over terrain: the route's altitudes, m AMSL.
    pub(super) altitudes: Option<Vec<f64>>,
    pub(super) iterations: Option<usize>,
    /// Per iteration, the best length so far (the colony's, before local improvement), cells.
    pub(super) convergence: Vec<Option<f64>>,
    /// The flight's time limit ended the plan before it was done (`route` is then the colony's
    /// best so far, or None).
    pub(super) stopped: bool,
}

/// How often the exact search looks at the clock, expansions.
const CLOCK_EVERY: u32 = 1024;

/// An `expanded` for the exact search (`graph::optimum`) that says stop once `deadline` has
/// passed, looking at the clock every `CLOCK_EVERY` expansions.
pub(super) fn until(deadline: Instant) -> impl FnMut() -> bool {
    let mut count = 0u32;
    move || {
        count = count.wrapping_add(1);
        !count.is_multiple_of(CLOCK_EVERY) || Instant::now() < deadline
    }
}

/// The exact optimum of the world's graph from its start (`graph::optimum`, as `optimal` plans
/// it), stopped at `deadline`; the flight has its route measured by the independent checkers.
pub(super) fn optimal(world: &World, graph: &Graph, deadline: Instant) -> Result<Planned> {
    let found = optimum(world, graph, until(deadline))?;
    let stopped = found == Optimum::Stopped;
    let (route, altitudes) = match found.route() {
        Some(r) => (Some(r.waypoints), r.altitudes_m),
        None => (None, None),
    };
    Ok(Planned {
        route,
        altitudes,
        iterations: None,
        convergence: Vec::new(),
        stopped,
    })
}

impl Engine {
    pub(super) fn new(replanner: Replanner) -> Self {
        Engine {
            replanner,
            trail: None,
            nodes: 0,
            plans: 0,
        }
    }

    /// Plans from the world's start on `graph` (over terrain, from its set-up's start
    /// altitude): the full budget before take-off (`first`), the replanning budget after; in
    /// `left_s` seconds at most (the flight's time limit).
    pub(super) fn plan(
        &mut self,
        world: &World,
        graph: &Graph,
        seed: u64,
        first: bool,
        left_s: f64,
    ) -> Result<Planned> {
        let started = Instant::now();
        let deadline = started + Duration::from_secs_f64(left_s);
        self.plans += 1;
        let Replanner::Colony {
            params,
            replan_iterations,
            strategy,
        } = &self.replanner
        else {
            return optimal(world, graph, deadline);
        };
        let mut p = params.clone();
        if !first {
            p.iterations = *replan_iterations;
        }
        // the colony's own limit, within the flight's
        p.time_limit_s = Some(p.time_limit_s.map_or(left_s, |t| t.min(left_s)));
        let warm = match strategy {
            Strategy::Cold => None,
            _ if first => None,
            _ => self.trail.as_deref(),
        };
        // each plan has its own stream of seeds, so that a flight is deterministic
        let seed = seed.wrapping_add(self.plans - 1);
        let hand_back = *strategy != Strategy::Cold;
        let (outcome, trail, nodes) = if world.scenario().threat.risk() {
            // risk mode: the budget's point of the colonies' front, planned cold (its colonies
            // have a pheromone each, which no strategy carries over)
            let outcome =
                crate::planner::risk_colony::plan(world, &p, seed, &mut NoObserver, started)?;
            (outcome, None, 0)
        } else {
            plan_colony(
                world,
                graph,
                p,
                seed,
                &mut NoObserver,
                started,
                warm,
                hand_back,
            )?
        };
        if trail.is_some() {
            self.trail = trail;
            self.nodes = nodes;
        }
        let colony = outcome.colony.as_ref();
        let iterations = colony.map(|c| c.iterations);
        let convergence = colony
            .map(|c| {
                c.per_iteration
                    .iter()
                    .map(|r| r.best_so_far_cells)
                    .collect()
            })
            .unwrap_or_default();
        let stopped = outcome.termination == Some(Termination::TimeLimit);
        // A colony that finds no route in its short budget proves nothing: the exact search
        // decides, so that `unavoidable` is only said when no feasible continuation exists
        // (within the flight's time limit: stopped there, nothing is proven).
        if outcome.route.is_none() && !first {
            if stopped {
                return Ok(Planned {
                    route: None,
                    altitudes: None,
                    iterations,
                    convergence,
                    stopped,
                });
            }
            return Ok(Planned {
                iterations,
                convergence,
                ..optimal(world, graph, deadline)?
            });
        }
        Ok(Planned {
            route: outcome.route,
            altitudes: outcome.altitudes_m,
            iterations,
            convergence,
            stopped,
        })
    }

    /// Modifies the kept trail where the world changed (`areas`, the changes of one world
    /// update), by the colony's strategy: once, however many areas (the eta-strategy by the
    /// distance to the nearest).
    pub(super) fn changed(&mut self, world: &World, areas: &[ChangedArea]) {
        let (
            Replanner::Colony {
                strategy, params, ..
            },
            Some(trail),
        ) = (&self.replanner, self.trail.as_mut())
        else {
            return;
        };
        if areas.is_empty() {
            return;
        }
        let by_distance = match strategy {
            // the trail as it is (a cold colony does not read it): not even scanned for its
            // peak, 16,384 slots on the paper's map
            Strategy::Keep | Strategy::Cold => return,
            Strategy::Restart => false,
            Strategy::Eta => true,
        };
        let peak = trail.iter().copied().fold(0.0, f64::max);
        let lattice = world.lattice();
        let cells = lattice.cell_count();
        // a node is a cell (over terrain, a cell at one layer: node = layer x cells + cell)
        let per_node = match params.pheromone {
            PheromoneOn::Cell => 1,
            PheromoneOn::Move => trail.len() / self.nodes.max(1),
        };
        let reset = |v: &mut f64, l: f64| *v = (1.0 - l) * *v + l * peak;
        if !by_distance {
            trail.iter_mut().for_each(|v| reset(v, RESTART_LAMBDA));
            return;
        }
        // by horizontal distance to the nearest change, over every layer
        let share: Vec<f64> = (0..cells)
            .map(|cell| {
                let p = lattice.point(cell);
                let beyond = areas
                    .iter()
                    .map(|a| p.dist(a.center) - a.radius - ETA_FULL)
                    .fold(f64::INFINITY, f64::min);
                (1.0 - beyond.max(0.0) / ETA_REACH).max(0.0)
            })
            .collect();
        for (node, slots) in trail.chunks_mut(per_node).enumerate() {
            let l = share[node % cells];
            if l > 0.0 {
                slots.iter_mut().for_each(|v| reset(v, l));
            }
        }
    }
}
