//! The move weights a colony walks with, checked once per table for what the walk's unchecked
//! reads rely on, with the open-move masks of the spaces of many slots (`open_step`).

use super::space::ColonySpace;
use crate::error::{Error, Result};
use crate::world::Footprint;

/// A space's move weights (`ColonySpace::move_weights`) with the verdict of the check the walk's
/// unchecked reads rely on, made once per table (the colony keeps its tables between plans):
/// one weight per (node, slot), each 0 or in [f32::MIN_POSITIVE, 1] (the roulette's bounds,
/// `wheel`), every move of non-zero weight landing on a node, and the slots' places in a row a
/// permutation. A plan uses a table only for the node count, slot offsets and places it was
/// checked with (`check_fits`), so the proof holds for any space, whatever it computes.
pub(super) struct MoveTable {
    /// Row by node; slot k of a node at place `place[k]` of its row (`ColonySpace::slot_place`;
    /// `weight`).
    pub(super) weights: Vec<f32>,
    pub(super) place: Vec<u8>,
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
        let place = places(space);
        let mut taken = vec![false; slots];
        let permutation = place
            .iter()
            .all(|&p| (p as usize) < slots && !std::mem::replace(&mut taken[p as usize], true));
        let masks = super::open_step::uses_masks(D);
        let permute = place.iter().enumerate().any(|(k, &p)| p as usize != k);
        let mut weights = weights;
        let mut open = Vec::new();
        let verdict = if weights.len() != nodes * slots {
            Err("the move weights are not one per (node, slot)")
        } else if !permutation {
            Err("the slots' places in a row are not a permutation of the slots")
        } else {
            // one pass over the rows: each checked, its open mask taken (in slot order) and its
            // weights moved to their places
            if masks {
                open.reserve_exact(nodes);
            }
            let mut row = vec![0f32; slots];
            let mut verdict = Ok(());
            for (node, moves) in weights.chunks_exact_mut(slots).enumerate() {
                let mut mask = 0u128;
                for (k, (&w, &offset)) in moves.iter().zip(&offsets).enumerate() {
                    if w == 0.0 {
                        continue;
                    }
                    if verdict.is_ok() && !(f32::MIN_POSITIVE..=1.0).contains(&w) {
                        verdict = Err("a move weight is neither 0 nor in [f32::MIN_POSITIVE, 1]");
                    }
                    if verdict.is_ok() && !(0..nodes as isize).contains(&(node as isize + offset)) {
                        verdict = Err("a move of non-zero weight leaves the nodes");
                    }
                    if masks {
                        mask |= 1 << k;
                    }
                }
                if masks {
                    open.push(mask);
                }
                if permute {
                    row.copy_from_slice(moves);
                    for (&p, &w) in place.iter().zip(&row) {
                        moves[p as usize] = w;
                    }
                }
            }
            verdict
        };
        MoveTable {
            weights,
            place,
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
            && (0..self.offsets.len()).all(|k| self.offsets[k] == space.slot_offset(k))
            && self.place == places(space);
        if !same {
            return broken("the move weights were checked for another shape");
        }
        Ok(())
    }
}

impl MoveTable {
    /// The weight of the move along `slot` from `node`, checked: for the cold paths.
    pub(super) fn weight(&self, node: usize, slot: usize) -> f32 {
        self.weights[node * self.place.len() + self.place[slot] as usize]
    }
}

/// The place of each of `space`'s slots in a row of its move table: its own slot order but for
/// the spaces of many slots (`open_step::uses_masks`), whose places the space chooses
/// (`ColonySpace::slot_place`; 255 stands for a place past a byte, which the check refuses).
pub(super) fn places<S: ColonySpace<D>, const D: usize>(space: &S) -> Vec<u8> {
    (0..space.slot_count())
        .map(|k| {
            if super::open_step::uses_masks(D) {
                u8::try_from(space.slot_place(k)).unwrap_or(u8::MAX)
            } else {
                k as u8
            }
        })
        .collect()
}

impl Footprint for MoveTable {
    fn footprint(&self) -> usize {
        self.weights.footprint()
            + self.place.footprint()
            + self.open.footprint()
            + self.offsets.footprint()
    }
}
