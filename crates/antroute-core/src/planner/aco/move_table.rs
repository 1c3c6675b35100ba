//! The move weights a colony walks with, checked once per table for what the walk's unchecked
//! reads rely on, with the open-move masks of the spaces of many slots (`open_step`).

use super::space::ColonySpace;
use crate::error::{Error, Result};
use crate::world::Footprint;
use rayon::prelude::*;

/// A table's verdict: Ok, or what is wrong with it.
type Verdict = std::result::Result<(), &'static str>;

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
    verdict: Verdict,
}

impl MoveTable {
    /// `weights` of `space` (whose shape `check_space` passed), checked; `parallel`: on the
    /// current rayon pool's threads (the table and its verdict are the same either way).
    pub(super) fn checked<S: ColonySpace<D>, const D: usize>(
        space: &S,
        weights: Vec<f32>,
        parallel: bool,
    ) -> Self {
        Self::checked_as(space, weights, parallel, true)
    }

    /// `checked`, with the sound tables of a space of masks taken on the fast path (`sound`: the
    /// masks and places without a verdict per row, once a branch-free pass found no fault) or,
    /// without `sound`, row by row as any other table (for the test that both make the same).
    fn checked_as<S: ColonySpace<D>, const D: usize>(
        space: &S,
        weights: Vec<f32>,
        parallel: bool,
        sound: bool,
    ) -> Self {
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
        // one row: checked (its first fault in slot order), its open mask taken (in slot order,
        // for a space of masks) and its weights moved to their places
        let row = |node: usize, moves: &mut [f32]| -> (Verdict, u128) {
            let (mut verdict, mut mask) = (Ok(()), 0u128);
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
            if permute {
                to_places(moves, &place);
            }
            (verdict, mask)
        };
        let verdict = if weights.len() != nodes * slots {
            Err("the move weights are not one per (node, slot)")
        } else if !permutation {
            Err("the slots' places in a row are not a permutation of the slots")
        } else if !masks && !permute && all_sound(&weights, &offsets, nodes) {
            // nothing to mask or move, and no fault: the rows' pass below would find none
            Ok(())
        } else if sound && masks && all_sound(&weights, &offsets, nodes) {
            // no fault (the rows' pass would find none): only the masks and places, without a
            // test per weight (a 3D table has 112 slots a node, most of them 0)
            open = vec![0u128; nodes];
            let fast = |(moves, mask): (&mut [f32], &mut u128)| {
                *mask = open_and_placed(moves, &place, permute);
            };
            if parallel {
                (weights.par_chunks_exact_mut(slots).zip(open.par_iter_mut())).for_each(fast);
            } else {
                (weights.chunks_exact_mut(slots).zip(open.iter_mut())).for_each(fast);
            }
            Ok(())
        } else {
            // the first faulty row's fault, in row order, whichever thread found it (the rows
            // after it are left as they are: the table is refused)
            let masked = |(node, (moves, mask)): (usize, (&mut [f32], &mut u128))| {
                let (verdict, open) = row(node, moves);
                *mask = open;
                verdict
            };
            let bare = |(node, moves): (usize, &mut [f32])| row(node, moves).0;
            let faulty = |verdict: &Verdict| verdict.is_err();
            if masks {
                open = vec![0u128; nodes];
            }
            let fault = match (masks, parallel) {
                (true, true) => (weights.par_chunks_exact_mut(slots).zip(open.par_iter_mut()))
                    .enumerate()
                    .map(masked)
                    .find_first(faulty),
                (true, false) => (weights.chunks_exact_mut(slots).zip(open.iter_mut()))
                    .enumerate()
                    .map(masked)
                    .find(faulty),
                (false, true) => (weights.par_chunks_exact_mut(slots).enumerate())
                    .map(bare)
                    .find_first(faulty),
                (false, false) => (weights.chunks_exact_mut(slots).enumerate())
                    .map(bare)
                    .find(faulty),
            };
            fault.unwrap_or(Ok(()))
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

/// A sound row's open mask (bit k set where slot k's weight is not 0), its weights moved to
/// their places when `permute`: what `checked`'s pass over the rows makes of a row without a
/// fault. The mask is made in two 64-bit halves (a shift of a u128 by a variable is several
/// instructions); rows have at most 128 slots here (`open_step::uses_masks`).
fn open_and_placed(moves: &mut [f32], place: &[u8], permute: bool) -> u128 {
    let (mut low, mut high) = (0u64, 0u64);
    for (k, &w) in moves.iter().enumerate().take(64) {
        low |= u64::from(w != 0.0) << k;
    }
    for (k, &w) in moves.iter().enumerate().skip(64) {
        high |= u64::from(w != 0.0) << (k - 64);
    }
    if permute {
        to_places(moves, place);
    }
    u128::from(high) << 64 | u128::from(low)
}

/// A row's weights moved to their places (slots <= 256: the places, bytes, are a permutation
/// of them).
fn to_places(moves: &mut [f32], place: &[u8]) {
    let mut buf = [0f32; 256];
    let copy = &mut buf[..moves.len()];
    copy.copy_from_slice(moves);
    for (&p, &w) in place.iter().zip(copy.iter()) {
        moves[p as usize] = w;
    }
}

/// Whether every move of `weights` (rows of `offsets.len()` slots, one per node) is 0 or in
/// [f32::MIN_POSITIVE, 1] and, where it is not 0, lands on one of the `nodes` nodes: `checked`'s
/// test of a row without the detail of its verdict. The weights' range in one branch-free pass
/// over the table; the landings only in the rows near either end, from which a move can leave
/// the nodes (a node at least the largest backward offset from the first, and the largest
/// forward one from the last, lands on a node along every slot).
fn all_sound(weights: &[f32], offsets: &[isize], nodes: usize) -> bool {
    if offsets.is_empty() {
        return weights.is_empty();
    }
    let mut bad = false;
    for &w in weights {
        // a NaN is neither 0 nor in range
        bad |= (w != 0.0) & !(f32::MIN_POSITIVE..=1.0).contains(&w);
    }
    let back = offsets
        .iter()
        .map(|&o| (-o).max(0) as usize)
        .max()
        .unwrap_or(0);
    let ahead = offsets
        .iter()
        .map(|&o| o.max(0) as usize)
        .max()
        .unwrap_or(0);
    let (first_inner, end_inner) = (
        back.min(nodes),
        nodes.saturating_sub(ahead).max(back.min(nodes)),
    );
    let rows = |node: usize| &weights[node * offsets.len()..(node + 1) * offsets.len()];
    for node in (0..first_inner).chain(end_inner..nodes) {
        for (&w, &offset) in rows(node).iter().zip(offsets) {
            let off = !(0..nodes as isize).contains(&(node as isize + offset));
            bad |= (w != 0.0) & off;
        }
    }
    !bad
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::executor::Budget;
    use crate::planner::aco::AcoParams;
    use crate::planner::colony3d::Colony3d;
    use crate::space3d::{Setup3d, Space3d};
    use crate::world::World;

    /// The table `checked` makes of `weights` on one thread and on a pool of two.
    fn both<S: ColonySpace<D>, const D: usize>(space: &S, weights: Vec<f32>) -> [MoveTable; 2] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(2)
            .build()
            .unwrap();
        let parallel = pool.install(|| MoveTable::checked(space, weights.clone(), true));
        [MoveTable::checked(space, weights, false), parallel]
    }

    fn assert_same(tables: &[MoveTable; 2]) {
        let [one, two] = tables;
        assert_eq!(one.verdict, two.verdict);
        assert_eq!(one.open, two.open);
        assert_eq!(one.place, two.place);
        assert!(
            one.weights
                .iter()
                .zip(&two.weights)
                .all(|(a, b)| a.to_bits() == b.to_bits())
        );
    }

    /// A sound 3D table's masks and places made on the fast path are those the pass over the
    /// rows makes, on one thread and on a pool of two; a faulty one takes the rows' pass.
    #[test]
    fn a_sound_table_of_masks_made_on_the_fast_path_is_the_one_the_rows_pass_makes() {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(2)
            .build()
            .unwrap();
        for name in ["terrain-ridge", "terrain-valley-radar"] {
            let world = World::new(crate::presets::preset(name).unwrap());
            let setup = Setup3d::from_scenario(world.scenario()).unwrap().unwrap();
            let space = Space3d::new(&world, &setup).unwrap();
            let colony = Colony3d::new(&world, &space, setup.key(), 1.0);
            let weights = colony
                .move_weights(&AcoParams::default(), false, &Budget::default())
                .unwrap();
            let rows = MoveTable::checked_as(&colony, weights.clone(), false, false);
            assert_eq!(rows.verdict, Ok(()));
            assert!(rows.open.iter().filter(|&&m| m >> 64 != 0).count() > 100);
            let fast = MoveTable::checked(&colony, weights.clone(), false);
            let fast_on_two = pool.install(|| MoveTable::checked(&colony, weights.clone(), true));
            for table in [fast, fast_on_two] {
                assert_same(&[
                    table,
                    MoveTable::checked_as(&colony, weights.clone(), false, false),
                ]);
            }
        }
    }

    #[test]
    fn a_flat_table_with_a_fault_gets_the_verdict_of_its_first_faulty_row() {
        let flat = World::new(crate::presets::preset("paper-four-threats").unwrap());
        let good = flat
            .move_weights(&AcoParams::default(), false, &Budget::default())
            .unwrap();
        let slots = ColonySpace::<16>::slot_count(&flat);
        // a weight over 1 late, a move off the map in an earlier row (cell 0 going down)
        let mut weights = good.clone();
        weights[900 * slots + 3] = 1.5;
        let down = (0..slots)
            .find(|&k| ColonySpace::<16>::slot_offset(&flat, k) < 0)
            .unwrap();
        weights[down] = 0.5;
        // a move off the top from the last cell, in a table without other faults
        let up = (0..slots)
            .find(|&k| ColonySpace::<16>::slot_offset(&flat, k) > 0)
            .unwrap();
        let mut off_the_top = good.clone();
        off_the_top[(ColonySpace::<16>::node_count(&flat) - 1) * slots + up] = 0.5;
        for (weights, verdict) in [
            (good, Ok(())),
            (
                off_the_top,
                Err("a move of non-zero weight leaves the nodes"),
            ),
            (
                weights.clone(),
                Err("a move of non-zero weight leaves the nodes"),
            ),
            (
                {
                    let mut w = weights;
                    w[down] = 0.0;
                    w
                },
                Err("a move weight is neither 0 nor in [f32::MIN_POSITIVE, 1]"),
            ),
        ] {
            for table in both(&flat, weights) {
                assert_eq!(table.verdict, verdict);
            }
        }
    }

    #[test]
    fn the_check_on_a_pool_makes_the_table_and_finds_the_first_fault_as_on_one_thread() {
        let params = AcoParams::default();
        // 2D (no open masks, rows in slot order) and 3D (masks, rows placed by heading)
        let flat = World::new(crate::presets::preset("paper-four-threats").unwrap());
        let weights = flat
            .move_weights(&params, false, &Budget::default())
            .unwrap();
        let tables = both(&flat, weights);
        assert_eq!(tables[0].verdict, Ok(()));
        assert!(tables[0].open.is_empty());
        assert_same(&tables);

        let world = World::new(crate::presets::preset("terrain-ridge").unwrap());
        let setup = Setup3d::from_scenario(world.scenario()).unwrap().unwrap();
        let space = Space3d::new(&world, &setup).unwrap();
        let colony = Colony3d::new(&world, &space, setup.key(), 1.0);
        let mut weights = colony
            .move_weights(&params, false, &Budget::default())
            .unwrap();
        let tables = both(&colony, weights.clone());
        assert_eq!(tables[0].verdict, Ok(()));
        assert_eq!(tables[0].open.len(), colony.node_count());
        assert!(tables[0].open.iter().any(|&m| m != 0));
        assert_same(&tables);

        // two faults of two kinds: a weight over 1 in a late row, and in the first row a move
        // off the nodes; the verdict is the first row's, on any number of threads
        let slots = colony.slot_count();
        weights[40_000 * slots + 1] = 2.0;
        let down = (0..slots).find(|&k| colony.slot_offset(k) < 0).unwrap();
        weights[down] = 0.5;
        let tables = both(&colony, weights);
        assert_eq!(
            tables[0].verdict,
            Err("a move of non-zero weight leaves the nodes")
        );
        // a refused table's rows are never read: only its verdict must agree
        assert_eq!(tables[0].verdict, tables[1].verdict);
    }
}
