//! Colonies coupled at iteration boundaries (a fleet's colony, one per member:
//! docs/design-multi-uav.md, "The colony, one per member"). Every colony is today's over its
//! own space, with its own trail and streams; before each iteration, each one's walks get a
//! mask (`StepMask`) made from the other colonies' best routes of the iteration before, by the
//! caller (`fleet::colony`, which knows what the routes mean in time). A colony's iteration
//! reads nothing but its own state and that mask, so the colonies may run their iteration side
//! by side, and the result is the same on any number of threads. A colony that is never given a
//! mask walks today's walk, bit for bit.

use super::colony::Colony;
use super::mask::StepMask;
use super::move_table::MoveTable;
use super::params::{AcoParams, AntWalk};
use super::refine::refine;
use super::space::ColonySpace;
use super::step::check_space;
use crate::error::{Error, Result};
use crate::executor::{Budget, IterativeSolver};
use std::sync::Arc;

/// What one coupled colony gives: its best route (nodes, start first; None when no ant
/// arrived clear of its mask) and that route improved by the local improvement (`refine`, when
/// the parameters ask it; the caller decides whether it keeps the separation).
#[derive(Debug, Clone, PartialEq)]
pub struct CoupledRoute {
    pub walked: Option<Vec<usize>>,
    pub refined: Option<Vec<usize>>,
}

/// The masks of one iteration: member k's mask made from every member's best route so far
/// (None for a member without one); None: member k walks unmasked.
pub type Couple<'a> = dyn Fn(usize, &[Option<Vec<usize>>]) -> Option<Box<dyn StepMask>> + Sync + 'a;

/// Runs one colony per space of `spaces` with `params` (a tabu walk), member k's streams keyed
/// by `seeds[k]`, for `params.iterations` iterations (fewer when `give_up`, asked on this
/// thread before each iteration, says so: a time limit, Ctrl-C through an observer), each iteration's masks made by `couple` from the best routes of the iteration before
/// (a member's kept while no other member's best route changed: `couple` is a function of them);
/// the members' iterations on up to `threads` threads. Each colony's weights are its space's
/// (kept by the space, as `plan_over` keeps them).
pub fn plan_coupled<S: ColonySpace<D>, const D: usize>(
    spaces: &[&S],
    params: &AcoParams,
    seeds: &[u64],
    threads: usize,
    couple: &Couple<'_>,
    give_up: &mut dyn FnMut() -> bool,
) -> Result<Vec<CoupledRoute>> {
    params.validate()?;
    if params.walk == AntWalk::Wander {
        return Err(Error::parameter(
            "walk",
            "the fleet's colony walks \"tabu\" (a wander walk's route is not a timed route \
             until its loops are cut)",
        ));
    }
    // once `give_up` said stop, every later step is told so too
    let stopped = std::cell::Cell::new(false);
    let mut colonies = Vec::with_capacity(spaces.len());
    let mut reachable = Vec::with_capacity(spaces.len());
    for (&space, &seed) in spaces.iter().zip(seeds) {
        if stopped.get() || give_up() {
            stopped.set(true);
        }
        match prepare(space, params, &|| stopped.get())? {
            Some((p, weights)) => {
                let mut own = p;
                // the colony's own improvement runs here, at the end (`refine`), not at its
                // restarts
                own.refine = false;
                colonies.push(Colony::new(space, own, seed, 1, weights, None));
                reachable.push(true);
            }
            None => reachable.push(false),
        }
    }
    let placed: Vec<usize> = (0..spaces.len()).filter(|&k| reachable[k]).collect();
    let best = |colonies: &[Colony<'_, S, D>]| -> Vec<Option<Vec<usize>>> {
        let mut out = vec![None; spaces.len()];
        for (c, &k) in colonies.iter().zip(&placed) {
            out[k] = c.best_nodes();
        }
        out
    };
    let mut previous: Option<Vec<Option<Vec<usize>>>> = None;
    for _ in 0..params.iterations {
        if stopped.get() || give_up() {
            stopped.set(true);
            break;
        }
        let bests = best(&colonies);
        // a member's mask is made again only when another member's best route changed
        let moved: Vec<bool> = (0..spaces.len())
            .map(|j| previous.as_ref().is_none_or(|p| p[j] != bests[j]))
            .collect();
        for (c, &k) in colonies.iter_mut().zip(&placed) {
            if (0..spaces.len()).any(|j| j != k && moved[j]) {
                c.mask = couple(k, &bests);
                c.forget_masked_best();
            }
        }
        previous = Some(bests);
        let iterate = |c: &mut Colony<'_, S, D>| {
            c.next_iter();
        };
        let threads = threads.clamp(1, colonies.len().max(1));
        if threads == 1 {
            colonies.iter_mut().for_each(iterate);
        } else {
            let chunk = colonies.len().div_ceil(threads);
            std::thread::scope(|scope| {
                for part in colonies.chunks_mut(chunk) {
                    scope.spawn(|| part.iter_mut().for_each(iterate));
                }
            });
        }
        if colonies.iter().any(|c| c.broken) {
            return Err(Error::Internal(
                "the colony's walk left the map or its room (a bug; the walk was stopped)".into(),
            ));
        }
    }
    let walked = best(&colonies);
    Ok(walked
        .into_iter()
        .enumerate()
        .map(|(k, walked)| {
            let refined = walked.as_ref().filter(|_| params.refine).map(|route| {
                let mut route = route.clone();
                refine(spaces[k], &mut route, &mut Vec::new(), &|| stopped.get());
                route
            });
            CoupledRoute { walked, refined }
        })
        .collect())
}

/// A colony's set-up over `space`, as `plan_warm` makes it on one thread: the parameters as
/// they run (the step limit filled in) and the checked move weights; None when the target
/// cannot be reached (or `give_up` said so first).
fn prepare<S: ColonySpace<D>, const D: usize>(
    space: &S,
    params: &AcoParams,
    give_up: &dyn Fn() -> bool,
) -> Result<Option<(AcoParams, Arc<MoveTable>)>> {
    check_space(space)?;
    space.check_params(params)?;
    let mut params = params.clone();
    let asked = params.clone();
    params.max_steps = Some(params.max_steps_on(space.default_max_steps()));
    let key = format!(
        "aco move weights: heuristic {:?} beta {:?} gamma {:?} radar {:?} prune {:?}",
        params.heuristic, params.beta, params.gamma, params.radar, params.prune_dead_ends
    );
    let budget = Budget::new(None);
    let Some(weights) = space.cached(&key, || {
        space
            .move_weights(&params, false, &budget)
            .map(|w| MoveTable::checked(space, w, false))
    }) else {
        return Ok(None);
    };
    if space.reachable(&params, give_up) != Some(true) {
        return Ok(None);
    }
    let Some(to_go) = space.distance_to_go(give_up) else {
        return Ok(None);
    };
    params.max_steps =
        Some(asked.max_steps_over(space.default_max_steps(), to_go, space.node_count()));
    weights.check_fits(space)?;
    Ok(Some((params, weights)))
}

impl<S: ColonySpace<D>, const D: usize> Colony<'_, S, D> {
    /// The nodes of the colony's best route so far (a tabu walk's: a route as walked).
    pub(super) fn best_nodes(&self) -> Option<Vec<usize>> {
        self.best
            .as_ref()
            .map(|t| t.cells.iter().map(|&c| c as usize).collect())
    }

    /// Forgets the best route so far when the colony's mask refuses one of its moves (the other
    /// members moved), so that the best is always a route clear of the mask the walks keep: the
    /// next iteration's best replaces it. The trail keeps what it learnt: the next best sets the
    /// MAX-MIN bounds without filling it with tau_max, as a warm trail's does.
    pub(super) fn forget_masked_best(&mut self) {
        let Some(best) = &self.best else {
            return;
        };
        let Some(mask) = self.mask.as_deref() else {
            return;
        };
        let mut walked = 0.0;
        let refused = best.cells.windows(2).any(|w| {
            let (a, b) = (
                self.node_position(mask, w[0] as usize),
                self.node_position(mask, w[1] as usize),
            );
            let refused = mask.refuses(a, b, walked);
            walked += crate::geom::distance_3d(a, b);
            refused
        });
        if refused {
            self.best = None;
            self.warm = true;
        }
    }
}
