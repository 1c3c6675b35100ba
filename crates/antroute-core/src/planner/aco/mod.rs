//! The paper's improved ant colony over the lattice (sections 3 and 4.6), or over any space that
//! gives what it walks over (`ColonySpace`).
//!
//! Ants start at the start and walk, never revisiting a cell, until they reach the target, dead-end
//! or exceed the step limit. Each move is drawn by roulette wheel with probability proportional to
//! tau(s)^alpha * eta^beta * lambda(s)^gamma over the allowed successors (eqs. 4 and 5). Pheromone
//! lives on cells and follows the ant-cycle update (eqs. 6 and 7). The route is read off the best
//! pheromone, falling back to the best ant's path where that trail loops or dead-ends.
//!
//! Where each part lives: `space` (what the colony needs of a state space), `params` (the
//! parameters and their validation), `streams` (the ants' random streams), `weights` (the
//! exponent arithmetic of every move's static eta^beta lambda^gamma), `trail` (the
//! pheromone and its update), `walk` (lanes, walkers, the first move), `step` (the hot loop: one
//! move drawn by roulette wheel, with its proofs), `colony` (one iteration, restarts, the route
//! read off the pheromone), `refine` (local improvement), `pool` (buffers kept between colonies).
//! The colony as the planner `aco`, over the world's graph (flat, or the 3D `colony3d`), is
//! `planner::colony_planner`, above both.

mod colony;
mod coupled;
mod hops;
mod mask;
mod move_table;
mod open_step;
mod params;
mod pool;
mod refine;
mod setup_times;
mod space;
mod step;
mod streams;
mod trail;
mod walk;
mod weights;

pub use colony::Colony;
pub use coupled::{Couple, CoupledRoute, plan_coupled};
pub use mask::StepMask;
pub use params::{
    AcoParams, AntWalk, HEURISTICS, Heuristic, MAX_ANTS, MAX_EXPONENT, MAX_ITERATIONS, MAX_THREADS,
    MAX_TIME_LIMIT_S, MAX_WALKS, MAX_WANDER_STEPS, PHEROMONES, PheromoneOn, RADAR_MODES, RadarMode,
    VARIANTS, Variant, WALKS, WANDER_STEPS_FACTOR,
};
#[doc(hidden)]
pub use setup_times::{PlanTimes, timed_plan};
pub use space::ColonySpace;
pub use streams::member_seed;
pub(crate) use walk::LANES;
pub use weights::{Powers, eta, lambda, static_weight};

use crate::error::{Error, Result};
use crate::executor::calibrate::threads_pay;
use crate::executor::cores::cores;
use crate::executor::team::{Team, with_team};
use crate::executor::{Budget, Executor, Observer, Termination, beside};
use crate::planner::{ColonyReport, Outcome};
use move_table::MoveTable;
use std::time::{Duration, Instant};
use step::check_space;

/// Smallest map on which `threads = 0` walks ants in parallel.
pub const PARALLEL_MIN_CELLS: usize = 128 * 128;

/// Most threads a colony runs on per core the process may use: its route is the same on any
/// number of threads, and more than a few per core only cost memory (each has its stack and its
/// walker's arrays) and hand-offs.
pub const THREADS_PER_CORE: usize = 4;

/// The threads a colony with `params` walks on over `nodes` nodes: `params.threads`, at most
/// `THREADS_PER_CORE` per core the process may use, or for 0 every core the process may use on
/// spaces of at least `PARALLEL_MIN_CELLS` nodes when two threads prove faster than one on this
/// machine (`calibrate::threads_pay`), and one otherwise.
pub(crate) fn threads_for(nodes: usize, params: &AcoParams) -> usize {
    match params.threads {
        0 if nodes >= PARALLEL_MIN_CELLS && threads_pay() => {
            // not rayon's global pool, which would start threads that no plan uses
            cores()
        }
        0 => 1,
        n => n.min(THREADS_PER_CORE * cores()),
    }
}

/// The warning of a colony that ran on `got` threads where `asked` were asked for, None when
/// it ran on as many.
fn fewer_threads(asked: usize, got: usize) -> Option<String> {
    let cap = THREADS_PER_CORE * cores();
    let why = if got < asked.min(cap) {
        "the system gave no more".to_string()
    } else {
        format!(
            "at most {THREADS_PER_CORE} per core, of the {} this process may use",
            cores()
        )
    };
    (asked > 0 && got < asked).then(|| {
        format!(
            "parameter `threads`: {asked} asked for, the colony ran on {got} ({why}); its route \
             is the same on any number of threads"
        )
    })
}

/// Runs the colony over `space` (of slot width `D`) and returns its route as the space's
/// waypoints, or no route when the target is unreachable; `plan` on any space.
pub fn plan_over<S: ColonySpace<D>, const D: usize>(
    space: &S,
    params: AcoParams,
    seed: u64,
    observer: &mut dyn Observer,
    started: Instant,
) -> Result<Outcome> {
    plan_warm::<S, D>(space, params, seed, observer, started, None, false)
        .map(|(outcome, _)| outcome)
}

/// `plan_over`, its trail starting from `warm` (the true pheromone of every slot, as an earlier
/// colony with the same layout left it: replanning after a change of the world) instead of
/// tau0, and handing back the trail it leaves when `hand_back` (None when no colony ran). A warm MAX-MIN
/// colony keeps that trail when its first best route sets the bounds, where a cold one fills
/// it with tau_max.
pub fn plan_warm<S: ColonySpace<D>, const D: usize>(
    space: &S,
    mut params: AcoParams,
    seed: u64,
    observer: &mut dyn Observer,
    started: Instant,
    warm: Option<&[f64]>,
    hand_back: bool,
) -> Result<(Outcome, Option<Vec<f64>>)> {
    // the typed parameters come from anyone: every range the colony relies on (exponents to 20,
    // rho in (0, 1], a step limit of at least 1, ...) is checked here
    params.validate()?;
    // what the set-up and the walk's unchecked accesses rely on of the space's shape, checked
    // where it enters (and of its weights, once per table: `MoveTable`)
    check_space(space)?;
    space.check_params(&params)?;
    let nodes = space.node_count();
    // the step limit that depends on the space is filled in, so that the result's parameters
    // say what ran
    // as asked: the step limit is derived again after the set-up
    let asked = params.clone();
    params.max_steps = Some(params.max_steps_on(space.default_max_steps()));
    let deadline = params
        .time_limit_s
        .map(|t| started + Duration::from_secs_f64(t));
    let budget = Budget::new(deadline);
    let mut executor = Executor::new(params.iterations);
    executor.deadline = deadline;
    let threads = threads_for(nodes, &params);
    let asked_threads = params.threads;
    let give_up = || budget.spent().is_some();
    // The weights are a function of the space and these parameters: a plan on the same space
    // with the same ones reuses them (replanning, sweeps over seeds). Made anew, they are found on
    // `threads` threads (with the proof that the target can be reached beside them when there
    // are several), and checked (`MoveTable`); the pool is gone before the ants walk, so that its
    // threads do not compete with the walkers. On one thread nothing is spawned: a replan in
    // flight then never waits for a second thread to be scheduled (a thread spawned for the
    // proof made the worst replans 7 to 30 ms on the loaded 2 cores), and the proof, guided by
    // the distance field the weights found, takes microseconds (`Lattice::reachable_guided`).
    let key = format!(
        "aco move weights: heuristic {:?} beta {:?} gamma {:?} radar {:?} prune {:?}",
        params.heuristic, params.beta, params.gamma, params.radar, params.prune_dead_ends
    );
    let setup = || {
        let pool = (threads > 1)
            .then(|| {
                rayon::ThreadPoolBuilder::new()
                    .num_threads(threads)
                    .build()
                    .ok()
            })
            .flatten();
        let weigh = || {
            space
                .move_weights(&params, pool.is_some(), &budget)
                .map(|weights| MoveTable::checked(space, weights, pool.is_some()))
        };
        match &pool {
            Some(p) if space.proof_beside_weights() => {
                p.install(|| rayon::join(weigh, || space.reachable(&params, &give_up)))
                    .0
            }
            // the proof after the weights (below), which have the pool to themselves
            Some(p) => p.install(weigh),
            // a small map: the weights on this thread, the proof after them (below)
            None => weigh(),
        }
    };
    let weights = space.cached(&key, || {
        // on a large map the set-up runs beside this thread, which keeps asking the observer
        // whether to stop (Ctrl-C); a small map's takes under a millisecond
        if nodes >= PARALLEL_MIN_CELLS {
            beside(setup, observer, &budget)
        } else {
            setup()
        }
    });
    // An unreachable target is proven so up front instead of letting ants wander to their limit
    // (and the proof is kept with the space).
    let reachable = match weights {
        Some(_) => space.reachable(&params, &give_up),
        None => None,
    };
    let (Some(weights), Some(reachable)) = (weights, reachable) else {
        // the time limit (or a stop) came before the first iteration
        let termination = budget.spent().unwrap_or(Termination::TimeLimit);
        return Ok((no_iterations(&params, termination), None));
    };
    if !reachable {
        return Ok((no_iterations(&params, Termination::Unreachable), None));
    }
    // the step limit covers the route where the space's default would not (a maze), and a given
    // one too short for any route is said: both read the distance field the weights made
    let Some(to_go) = space.distance_to_go(&give_up) else {
        let termination = budget.spent().unwrap_or(Termination::TimeLimit);
        return Ok((no_iterations(&params, termination), None));
    };
    params.max_steps = Some(asked.max_steps_over(space.default_max_steps(), to_go, nodes));
    let longest_move = (0..space.slot_count())
        .map(|slot| space.slot_length(slot))
        .fold(1.0, f64::max);
    let short_walk = asked.short_walk_warning(to_go, longest_move);
    // the table's check, and that it was checked for this space's shape
    weights.check_fits(space)?;
    let run = |threads: usize, team: Option<std::sync::Arc<Team>>| {
        let mut colony = Colony::new(space, params, seed, threads, weights, team);
        colony.budget = Some(&budget);
        if let Some(values) = warm {
            colony.warm_start(values)?;
        }
        let termination = executor.run_within(&mut colony, observer, Some(&budget));
        if termination == Termination::Interrupted {
            // a stopped run improves its route no further
            budget.stop();
        }
        if colony.broken {
            return Err(Error::Internal(
                "the colony's walk left the map or its room (a bug; the walk was stopped)".into(),
            ));
        }
        let trail = hand_back.then(|| colony.trail_values());
        Ok((colony.finish(termination, threads, observer), trail))
    };
    // the helpers live from the colony's set-up (which fills its arrays on every thread) to the
    // pheromone map of its result; the colony runs on the threads the system gives (its result
    // is the same on any number), and says so when they are fewer than asked
    let mut ran = if threads == 1 {
        run(1, None)
    } else {
        with_team(threads - 1, |team| {
            let got = team.as_ref().map_or(1, |t| t.helpers() + 1);
            run(got, team)
        })
    };
    if let Ok((outcome, _)) = &mut ran
        && let Some(colony) = &mut outcome.colony
    {
        colony
            .warnings
            .extend(fewer_threads(asked_threads, colony.threads));
        colony.warnings.extend(short_walk);
    }
    ran
}

/// The outcome of a run that ended before its first iteration.
pub(crate) fn no_iterations(params: &AcoParams, termination: Termination) -> Outcome {
    Outcome {
        route: None,
        termination: None,
        parameters: serde_json::to_value(params).expect("parameters serialise"),
        colony: Some(ColonyReport {
            path_source: None,
            colony_length_cells: None,
            refined_length_cells: None,
            restarts: 0,
            steps_total: 0,
            steps_first_iteration: 0,
            iterations: 0,
            ants: params.ants,
            termination,
            threads: 1,
            per_iteration: Vec::new(),
            warnings: Vec::new(),
        }),
        pheromone: None,
        altitudes_m: None,
    }
}
