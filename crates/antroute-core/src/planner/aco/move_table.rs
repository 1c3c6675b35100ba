//! The move weights a colony walks with, checked once per table for what the walk's unchecked
//! reads rely on, with the open-move masks of the spaces of many slots (`open_step`).

use super::space::ColonySpace;
use crate::error::{Error, Result};
use crate::world::Footprint;

/// A space's move weights (`ColonySpace::move_weights`) with the verdict of the check the walk's
/// unchecked reads rely on, made once per table (the colony keeps its tables between plans):
/// one weight per (node, slot), each 0 or in [f32::MIN_POSITIVE, 1] (the roulette's bounds,
/// `wheel`), and every move of non-zero weight landing on a node. A plan uses a table only for
/// the node count and slot offsets it was checked with (`check_fits`), so the proof holds for
/// any space, whatever it computes.
pub(super) struct MoveTable {
    pub(super) weights: Vec<f32>,
    /// For spaces of more than 16 and at most 128 slots (`open_step::uses_masks`): per node, bit
    /// k set where slot k's weight is not 0; empty otherwise.
    pub(super) open: Vec<u128>,
    nodes: usize,
    offsets: Vec<isize>,
    verdict: std::result::Result<(), &'static str>,
}

impl MoveTable {
    /// `weights` of `space` (whose shape `check_space` passed), checked.
    pub(super) fn checked<S: ColonySpace<D>, const D: usize>(space: &S, weights: Vec<f32>) -> Self {
        let (nodes, slots) = (space.node_count(), space.slot_count());
        let offsets: Vec<isize> = (0..slots).map(|k| space.slot_offset(k)).collect();
        let verdict = if weights.len() != nodes * slots {
            Err("the move weights are not one per (node, slot)")
        } else {
            let mut verdict = Ok(());
            'nodes: for (node, moves) in weights.chunks_exact(slots).enumerate() {
                for (&w, &offset) in moves.iter().zip(&offsets) {
                    if w == 0.0 {
                        continue;
                    }
                    if !(f32::MIN_POSITIVE..=1.0).contains(&w) {
                        verdict = Err("a move weight is neither 0 nor in [f32::MIN_POSITIVE, 1]");
                        break 'nodes;
                    }
                    if !(0..nodes as isize).contains(&(node as isize + offset)) {
                        verdict = Err("a move of non-zero weight leaves the nodes");
                        break 'nodes;
                    }
                }
            }
            verdict
        };
        let open = if super::open_step::uses_masks(D) && weights.len() == nodes * slots {
            weights
                .chunks_exact(slots)
                .map(|moves| {
                    moves
                        .iter()
                        .enumerate()
                        .filter(|&(_, &w)| w != 0.0)
                        .fold(0u128, |mask, (k, _)| mask | 1 << k)
                })
                .collect()
        } else {
            Vec::new()
        };
        MoveTable {
            weights,
            open,
            nodes,
            offsets,
            verdict,
        }
    }

    /// The table's verdict, and that it was checked for `space` as it is.
    pub(super) fn check_fits<S: ColonySpace<D>, const D: usize>(&self, space: &S) -> Result<()> {
        let broken = |what: &str| Err(Error::Internal(format!("the colony's space: {what}")));
        if let Err(what) = self.verdict {
            return broken(what);
        }
        let same = self.nodes == space.node_count()
            && self.offsets.len() == space.slot_count()
            && (0..self.offsets.len()).all(|k| self.offsets[k] == space.slot_offset(k));
        if !same {
            return broken("the move weights were checked for another shape");
        }
        Ok(())
    }
}

impl Footprint for MoveTable {
    fn footprint(&self) -> usize {
        self.weights.footprint() + self.open.footprint() + self.offsets.footprint()
    }
}
