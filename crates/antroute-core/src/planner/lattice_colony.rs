//! The world's (cell, heading) lattice as the colony's space: its cells are the nodes, its
//! headings the move slots (16 wide, for 8 or 16 headings), and its moves' static weights
//! eta^beta lambda^gamma come from the threat field and the distance to the target (eqs. 4, 5
//! and 8).

use crate::error::{Error, Result};
use crate::executor::{Budget, Waypoints};
use crate::geom::Point;
use crate::planner::aco::{
    AcoParams, AntWalk, ColonySpace, Heuristic, Powers, RadarMode, eta, lambda, threads_for,
};
use crate::threat::{Cells, near};
use crate::world::{Footprint, World};
use rayon::prelude::*;
use std::any::Any;
use std::sync::Arc;

/// The colony's routes on a world are its lattice's cells.
impl Waypoints for World {
    fn waypoint(&self, cell: usize) -> Point {
        self.lattice.point(cell)
    }
}

/// The 2D lattice: node = cell, slot = heading (`Lattice::dirs`, at most 16).
impl ColonySpace<16> for World {
    fn node_count(&self) -> usize {
        self.lattice.cell_count()
    }

    fn slot_count(&self) -> usize {
        self.lattice.dirs.len()
    }

    fn slot_offset(&self, slot: usize) -> isize {
        self.lattice.offsets[slot]
    }

    fn slot_length(&self, slot: usize) -> f64 {
        self.lattice.dir_len[slot]
    }

    fn next_slots(&self, slot: usize) -> &[u8] {
        &self.lattice.turns[slot]
    }

    fn start_slots(&self) -> &[u8] {
        &self.lattice.start_dirs
    }

    fn start_node(&self) -> usize {
        self.start_index()
    }

    fn target_node(&self) -> usize {
        self.target_index()
    }

    /// `delta`, the exponent of the 3D colony's height factor, has no altitudes to weigh here.
    fn check_params(&self, params: &AcoParams) -> Result<()> {
        match params.delta {
            Some(_) => Err(Error::parameter(
                "delta",
                "the height factor's exponent weighs altitudes over the 3D lattice of a scenario \
                 with [terrain]; this scenario plans in 2D (leave delta empty)",
            )),
            None => Ok(()),
        }
    }

    fn default_max_steps(&self) -> usize {
        4 * (self.lattice.cols + self.lattice.rows)
    }

    /// The world's distance field at the start (`World::distances_within`, kept with it).
    fn distance_to_go(&self, give_up: &dyn Fn() -> bool) -> Option<f64> {
        self.distances_within(give_up)
            .map(|field| field[self.start_index()])
    }

    fn move_weights(
        &self,
        params: &AcoParams,
        parallel: bool,
        budget: &Budget,
    ) -> Option<Vec<f32>> {
        move_weights(self, params, Powers::of(params), parallel, budget)
    }

    fn reachable(&self, params: &AcoParams, give_up: &dyn Fn() -> bool) -> Option<bool> {
        self.reachable_within(params.radar == RadarMode::Forbid, give_up)
    }

    fn cached<T: Any + Send + Sync + Footprint>(
        &self,
        key: &str,
        make: impl FnOnce() -> Option<T>,
    ) -> Option<Arc<T>> {
        // the world's own keeper of set-ups, whose keys hold its identity
        World::cached(self, key, make)
    }
}

/// The bytes a colony with `params` takes over `world`'s 2D lattice: per (cell, heading) move its
/// weight (f32) and reachability (bool), per cell about 40 bytes of scratch (the distance field,
/// the landings' lambda and distance, the live states' share), and the colony's own
/// (`AcoParams::colony_bytes`). A `wander` walk's path is as long as its step limit, derived
/// from the distance field when `max_steps` is empty (`AcoParams::max_steps_over`).
pub(crate) fn estimated_bytes(world: &World, params: &AcoParams) -> u64 {
    let cells = world.lattice.cell_count();
    let states = cells as u64 * world.lattice.dirs.len() as u64;
    let threads = threads_for(cells, params) as u64;
    let default = ColonySpace::<16>::default_max_steps(world);
    let steps = match (params.walk, params.max_steps) {
        (AntWalk::Wander, None) => {
            let to_go = world.distances_to_target()[world.start_index()];
            params.max_steps_over(default, to_go, cells)
        }
        _ => params.max_steps_on(default),
    };
    states * 5
        + cells as u64 * 40
        + params.colony_bytes(
            cells as u64,
            world.lattice.dirs.len() as u64,
            false,
            threads,
            steps,
        )
}

/// eta^beta * lambda^gamma of every (cell, direction) move (eqs. 4, 5 and 8) raised by `powers`,
/// 0 where the move is not allowed; on the pool's threads if `parallel` (the result is the
/// same). None when `budget` ran out first (it is checked once per row of the map).
fn move_weights(
    world: &World,
    params: &AcoParams,
    powers: Powers,
    parallel: bool,
    budget: &Budget,
) -> Option<Vec<f32>> {
    let lattice = &world.lattice;
    let cells = lattice.cell_count();
    let dirs = lattice.dirs.len();
    let target_pt = world.scenario.target_point();
    // the straight distances to the target: read by the heuristics that do not follow the
    // distance field, the farthest one by `original` alone (a hypot per cell each, skipped
    // where no heuristic reads them)
    let obstacle_aware = matches!(params.heuristic, Heuristic::Geodesic | Heuristic::Progress);
    let d_max = if params.heuristic == Heuristic::Original {
        (0..cells)
            .map(|i| lattice.point(i).dist(target_pt))
            .fold(0.0, f64::max)
    } else {
        f64::NAN
    };
    let p_r = world.scenario.threat.detection_at_radius;

    let avoid = params.radar == RadarMode::Forbid;
    let mut weights = vec![0f32; cells * dirs];
    let live = params
        .prune_dead_ends
        .then(|| lattice.live_states(world.target_index(), avoid));
    // lambda and the distance to the target depend on the cell a move lands on: found once per
    // cell
    let landing_of = |i: usize, threat: f64| {
        let p = lattice.point(i);
        let lambda = lambda(threat, p_r);
        let d_jt = if obstacle_aware {
            f64::NAN
        } else {
            p.dist(target_pt)
        };
        (powers.lambda_term(lambda), d_jt)
    };
    let give_up = || budget.spent().is_some();
    // the obstacle-aware distance field (a serial search) is found beside the landings
    let geodesic_of = || {
        if obstacle_aware {
            world.distances_within(&give_up).map(Some)
        } else {
            Some(None)
        }
    };
    let cols = lattice.cols;
    // the threat at every cell: with the cut-off for many radars (`threat::near`: within
    // P_r / 1024 below the exact sum, the exact sum on small worlds)
    let threats_of = || {
        let at = Cells {
            cols,
            rows: lattice.rows,
            origin: lattice.origin,
        };
        let tolerance = p_r * near::OMITTED_SHARE;
        world
            .threats
            .cell_threats(at, tolerance, parallel, &give_up)
    };
    let (geodesic, threats) = if parallel {
        rayon::join(geodesic_of, threats_of)
    } else {
        (geodesic_of(), threats_of())
    };
    let (geodesic, threats) = (geodesic?, threats?);
    let landing_row = |(row, chunk): (usize, &mut [(f64, f64)])| {
        if !give_up() {
            for (j, l) in chunk.iter_mut().enumerate() {
                let i = row * cols + j;
                *l = landing_of(i, threats[i]);
            }
        }
    };
    let mut landing = vec![(0.0, 0.0); cells];
    if parallel {
        landing
            .par_chunks_mut(cols)
            .enumerate()
            .for_each(landing_row);
    } else {
        landing.chunks_mut(cols).enumerate().for_each(landing_row);
    }
    if give_up() {
        return None;
    }
    // the lattice's at most 16 directions in arrays of their own, read without bounds checks
    let (mut offsets, mut lengths) = ([0isize; 16], [0f64; 16]);
    for k in 0..dirs.min(16) {
        (offsets[k], lengths[k]) = (lattice.offsets[k], lattice.dir_len[k]);
    }
    let fill = |(cell, chunk): (usize, &mut [f32])| {
        // the allowed moves, in direction order (a mask of at most 16 directions)
        let mut mask = lattice.allowed(cell, avoid);
        while mask != 0 {
            let k = mask.trailing_zeros() as usize;
            mask &= mask - 1;
            let Some(w) = chunk.get_mut(k) else { break };
            let next = (cell as isize + offsets[k]) as usize;
            if live.as_ref().is_some_and(|l| !l[next * dirs + k]) {
                continue;
            }
            let (lambda_term, d_jt) = landing[next];
            // the obstacle-aware heuristics read the distance field, the others the straight line
            let (g_i, g_j) = match &geodesic {
                Some(g) if g[next].is_infinite() => continue,
                Some(g) => (g[cell], g[next]),
                None => (f64::NAN, d_jt),
            };
            let eta = eta(params.heuristic, lengths[k], g_i, g_j, d_max);
            *w = powers.weight(eta, lambda_term);
        }
    };
    let fill_row = |(row, chunk): (usize, &mut [f32])| {
        if !give_up() {
            for (j, moves) in chunk.chunks_mut(dirs).enumerate() {
                fill((row * cols + j, moves));
            }
        }
    };
    if parallel {
        weights
            .par_chunks_mut(cols * dirs)
            .enumerate()
            .for_each(fill_row);
    } else {
        weights
            .chunks_mut(cols * dirs)
            .enumerate()
            .for_each(fill_row);
    }
    // a row skipped above is caught here: the budget, once spent, stays spent
    (!give_up()).then_some(weights)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::planner::aco::Variant;

    #[test]
    fn whole_exponents_by_products_give_the_weights_of_log_space() {
        // the products round differently from exp(beta ln eta + gamma ln lambda) in f64, but the
        // weights are kept as f32: count the moves whose f32 weight differs
        let mut worlds: Vec<World> = crate::presets::names()
            .iter()
            .map(|n| World::new(crate::presets::preset(n).unwrap()))
            .collect();
        for (size, radars, seed) in [(64, 4, 1), (128, 12, 2), (256, 40, 1)] {
            worlds.push(World::new(
                crate::generate::generate(size, (radars, radars), seed).unwrap(),
            ));
        }
        let (mut moves, mut differ) = (0, 0);
        for world in &worlds {
            for (variant, beta, gamma) in [
                (Variant::Mmas, 5.0, 5.0),
                (Variant::Paper, 2.0, 5.0),
                (Variant::Mmas, 1.0, 3.0),
            ] {
                for radar in [RadarMode::Forbid, RadarMode::Weigh] {
                    let params = AcoParams {
                        beta,
                        gamma,
                        radar,
                        ..AcoParams::defaults(variant)
                    };
                    let unlimited = Budget::default();
                    let by_products =
                        move_weights(world, &params, Powers::of(&params), false, &unlimited)
                            .unwrap();
                    let by_logs = move_weights(
                        world,
                        &params,
                        Powers::in_log_space(&params),
                        false,
                        &unlimited,
                    )
                    .unwrap();
                    moves += by_logs.iter().filter(|&&w| w != 0.0).count();
                    differ += by_products
                        .iter()
                        .zip(&by_logs)
                        .filter(|(a, b)| a.to_bits() != b.to_bits())
                        .count();
                    // whatever differs, differs by a rounding of the last f32 bit
                    for (a, b) in by_products.iter().zip(&by_logs) {
                        assert!((a - b).abs() <= b.abs() * 2.0 * f32::EPSILON, "{a} {b}");
                    }
                }
            }
        }
        assert!(moves > 1_000_000, "{moves} moves");
        eprintln!("{differ} of {moves} weights differ");
        assert_eq!(differ, 0, "{differ} of {moves} weights differ");
    }
}
