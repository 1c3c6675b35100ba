//! What the colony walks over (its side of the state space seam, `crate::space`): nodes with a
//! fixed set of move slots each, the static weight of every move, and how a route of nodes
//! becomes waypoints. The world's (cell, heading) lattice is one (`planner::lattice_colony`); a
//! space with altitude layers is meant to be another, with no change to the colony.

use super::params::AcoParams;
use crate::executor::{Budget, Waypoints};
use crate::space::Refinable;
use crate::world::Footprint;
use std::any::Any;
use std::sync::Arc;

/// A space the ant colony walks over, with at most `D` move slots per node (the width of the hot
/// loop's fixed-size tables: the colony is monomorphised for each space and width, so that the
/// 2D lattice's, 16, keeps its layout and speed).
///
/// A walk visits nodes `0..node_count()`, each at most once (the visit stamps and the per-node
/// pheromone are indexed by them), from `start_node()` until it reaches `target_node()`. From
/// every node, slot `k` (below `slot_count()`) leads to `node + slot_offset(k)` and covers
/// `slot_length(k)`; after a move along `k` the next one may take the slots `next_slots(k)`, and
/// the first one those of `start_slots()`. Which of those moves are allowed from which node, and
/// how attractive each is, is the space's weight table (`move_weights`): a move of weight 0 is
/// never made, so a move that would leave the nodes must weigh 0 (the colony checks it once per
/// table, `step::MoveTable`). A route is its nodes, the start first: the ids of `Refinable` and
/// of `Waypoints`, through which the colony's route is improved and becomes waypoints.
pub trait ColonySpace<const D: usize>: Refinable + Waypoints + Sync {
    /// How many nodes there are.
    fn node_count(&self) -> usize;

    /// Move slots per node, at most `D` (and 256: a slot is kept as a byte).
    fn slot_count(&self) -> usize;

    /// The change of node index of a move along `slot`, the same from every node.
    fn slot_offset(&self, slot: usize) -> isize;

    /// The length of a move along `slot`, at least 1 (a route's length is the sum of its moves').
    fn slot_length(&self, slot: usize) -> f64;

    /// The slots a move may take after a move along `slot`, at most `D` of them.
    fn next_slots(&self, slot: usize) -> &[u8];

    /// The slots the first move may take, at most `D` of them.
    fn start_slots(&self) -> &[u8];

    /// Whether a walk costs more than its moves' lengths (`tour_cost`): false for a space whose
    /// moves cost their length (`slot_length`), which the colony then adds up itself.
    fn costs_by_node(&self) -> bool {
        false
    }

    /// The cost of a walk through `nodes` (the start first) along `slots` (the slot of each
    /// move, `slots[i]` leaving `nodes[i]`), read by a colony over a space that `costs_by_node`:
    /// the L of its deposit (eqs. 6 and 7) and of its ranking of walks, in the units of
    /// `Refinable::route_length`, which must give the same for the same route.
    fn tour_cost(&self, _nodes: &[u32], slots: &[u8]) -> f64 {
        slots.iter().map(|&k| self.slot_length(k as usize)).sum()
    }

    /// The node every walk starts on.
    fn start_node(&self) -> usize;

    /// The node a walk arrives at.
    fn target_node(&self) -> usize;

    /// Where the move table keeps slot `slot` in a node's row (a permutation of the slots, for
    /// the spaces of many slots, `open_step::uses_masks`; the identity otherwise): a space whose
    /// turn sets spread over its slot order keeps each set's slots together, so that a step
    /// reads few cache lines of the table. Only the storage moves: slots, their order on the
    /// wheel and every result stay the same.
    fn slot_place(&self, slot: usize) -> usize {
        slot
    }

    /// Refuses, by name, a parameter this space does not read or a value it cannot plan with
    /// (`delta` on a space without altitudes, say): the colony checks it where it enters.
    fn check_params(&self, _params: &AcoParams) -> crate::error::Result<()> {
        Ok(())
    }

    /// The step limit of a walk when the parameters leave it empty, unless the start is farther
    /// from the target than it can cover (`distance_to_go`, `AcoParams::max_steps_over`).
    fn default_max_steps(&self) -> usize;

    /// The length of the shortest sequence of moves from the start to the target that keeps out
    /// of radar areas, ignoring the turn limit (the distance field's value at the start, in the
    /// units of `slot_length`): infinite where none leads there or the space keeps no field.
    /// Asked after the move weights, which may have made the field. None when `give_up` said so
    /// first.
    fn distance_to_go(&self, _give_up: &dyn Fn() -> bool) -> Option<f64> {
        Some(f64::INFINITY)
    }

    /// The static weight eta^beta lambda^gamma of every move (eqs. 4 and 5), entry
    /// `node * slot_count() + slot`: 0 where the move is not allowed under `params`, else in
    /// [f32::MIN_POSITIVE, 1] (`weights::Powers::weight` raises eta and lambda so). `parallel`: it
    /// may run on the current rayon pool's threads (the result is the same). None when `budget`
    /// ran out first.
    fn move_weights(&self, params: &AcoParams, parallel: bool, budget: &Budget)
    -> Option<Vec<f32>>;

    /// Whether some sequence of moves allowed under `params` leads from the start to the target
    /// (None: `give_up` said so first), so that an unreachable target is proven up front instead
    /// of letting ants wander to their limit.
    fn reachable(&self, params: &AcoParams, give_up: &dyn Fn() -> bool) -> Option<bool>;

    /// Whether the set-up runs the proof (`reachable`) beside the move weights on a pool of
    /// several threads: true unless the proof needs what the weights make (it would wait for it,
    /// holding one of the pool's threads); it then runs after them.
    fn proof_beside_weights(&self) -> bool {
        true
    }

    /// A set-up made from this space (and `key`, which names everything else it depends on):
    /// kept from an earlier call, else made by `make` now and kept (None: `make` gave up).
    fn cached<T: Any + Send + Sync + Footprint>(
        &self,
        key: &str,
        make: impl FnOnce() -> Option<T>,
    ) -> Option<Arc<T>>;

    /// The map's figure of pheromone (one value per map cell, row-major from the lower-left)
    /// made of one value per node; the nodes are the map's cells unless the space says otherwise.
    fn pheromone_map(&self, per_node: Vec<f64>) -> Vec<f64> {
        per_node
    }

    /// The altitude of a node, m AMSL, in a space with altitudes (None: a 2D space, whose
    /// routes carry none).
    fn altitude_m(&self, _node: usize) -> Option<f64> {
        None
    }
}
