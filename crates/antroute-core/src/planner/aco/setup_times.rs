//! The 2D colony's cold plan taken apart and timed, for the benchmarks
//! (`examples/cold_plan.rs`): each part of the set-up in the plan's order, then the iterations
//! and the end, on one thread. It runs what `plan_warm` runs (without the world's keeper of
//! set-ups, so that every call makes them anew on a fresh world), and gives the same route.

use super::colony::Colony;
use super::move_table::MoveTable;
use super::params::AcoParams;
use super::space::ColonySpace;
use super::step::check_space;
use crate::error::Result;
use crate::executor::{Budget, IterativeSolver, NoObserver, Termination};
use crate::world::World;
use std::sync::Arc;
use std::time::Instant;

/// What `timed_plan` measured: seconds per part, in the plan's order, and the plan's ant steps.
#[derive(Debug, Clone)]
pub struct PlanTimes {
    pub parts: Vec<(&'static str, f64)>,
    pub steps_total: u64,
    pub route_cells: usize,
}

/// The default colony's plan on `world` (planned on nothing before: its distance field and
/// proofs are made here) with `params` on one thread, each part timed: the parameters' and
/// space's checks, the distance field, the move weights, the table's check, the reachability
/// proof, the step limit and the table's fit, the colony (trail and walk buffers), the
/// iterations and the end (route, refinement, pheromone map).
#[doc(hidden)]
pub fn timed_plan(world: &World, mut params: AcoParams, seed: u64) -> Result<PlanTimes> {
    let mut parts = Vec::new();
    let mut clock = Instant::now();
    let mut lap = |name: &'static str, parts: &mut Vec<(&'static str, f64)>| {
        let now = Instant::now();
        parts.push((name, (now - clock).as_secs_f64()));
        clock = now;
    };
    params.threads = 1;
    params.validate()?;
    check_space(world)?;
    ColonySpace::<16>::check_params(world, &params)?;
    let asked = params.clone();
    let nodes = ColonySpace::<16>::node_count(world);
    let default_steps = ColonySpace::<16>::default_max_steps(world);
    params.max_steps = Some(params.max_steps_on(default_steps));
    let budget = Budget::new(None);
    lap("checks", &mut parts);
    let field = world.distances_within(&|| false).is_some();
    lap("distance field", &mut parts);
    let weights = ColonySpace::<16>::move_weights(world, &params, false, &budget);
    lap("move weights", &mut parts);
    let table = MoveTable::checked(world, weights.unwrap_or_default(), false);
    lap("move table check", &mut parts);
    let reachable = ColonySpace::<16>::reachable(world, &params, &|| false) == Some(true);
    lap("reachability proof", &mut parts);
    let to_go = ColonySpace::<16>::distance_to_go(world, &|| false).unwrap_or(f64::INFINITY);
    params.max_steps = Some(asked.max_steps_over(default_steps, to_go, nodes));
    table.check_fits(world)?;
    lap("step limit, table fit", &mut parts);
    assert!(field && reachable, "a reachable preset");
    let mut colony = Colony::new(world, params, seed, 1, Arc::new(table), None);
    let budget = Budget::new(None);
    colony.budget = Some(&budget);
    lap("colony (trail, buffers)", &mut parts);
    for _ in 0..colony.params.iterations {
        colony.next_iter();
    }
    lap("iterations", &mut parts);
    let steps_total = colony.steps_total;
    let outcome = colony.finish(Termination::MaxIterations, 1, &mut NoObserver);
    lap("end (route, refine, map)", &mut parts);
    Ok(PlanTimes {
        parts,
        steps_total,
        route_cells: outcome.route.map_or(0, |r| r.len()),
    })
}
