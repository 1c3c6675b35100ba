//! The 3D colony's move weights' fill, row by row (`ColonySpace::move_weights`): each allowed
//! slot of a node (`Flood3d::allowed`) weighed eta^beta lambda^gamma mu^delta (module comment of
//! `colony3d`).
//!
//! Why a fill of its own: the weights are found for every (node, allowed slot) of the lattice
//! (2.5 M on `terrain-ridge`), and read as one closure over the node's slots they took about 170
//! instructions each, most of them branches on the heuristic and reloads of the colony's
//! tables. Here what a slot needs is found once per plan (`SlotFacts`), the distance the
//! heuristic reads is one slice, a threat is read by its rank among the node's threatened
//! slots, the slots are scanned by 64-bit halves, and the fill is monomorphised per heuristic
//! (`eta` with a constant heuristic): about 108 instructions a slot, the same terms in the
//! same order, so the same weights bit for bit
//! (`tests::the_weights_filled_row_by_row_are_those_of_the_closure_over_slots`).

use super::{Colony3d, Flood3d};
use crate::planner::aco::{AcoParams, Heuristic, Powers, eta, lambda, static_weight};
use rayon::prelude::*;

/// What the fill reads of a slot, found once per plan.
#[derive(Clone, Copy)]
struct SlotFacts {
    /// The change of cell index of its heading (`Lattice::offsets`).
    cell_step: isize,
    /// Its layer change.
    dl: isize,
    /// Its heading.
    k: usize,
    /// Its 3D length, cells (`Colony3d::lengths`).
    length: f64,
    /// Whether the colony's moves along its heading include its layer change (`next_has`).
    has: bool,
}

/// The parts of a plan's weights that do not depend on the node (`Colony3d::move_weights`).
pub(super) struct Fill<'f> {
    pub(super) field: &'f Flood3d,
    /// Per node, the distance to the target the heuristic reads: the field's for the
    /// obstacle-aware heuristics, the straight 3D distance for the others.
    pub(super) to_target: &'f [f64],
    /// The live (node, heading) states, when dead ends are pruned.
    pub(super) live: Option<&'f [bool]>,
    /// Per cell, the lowest layer allowed (`Colony3d::floors`).
    pub(super) floors: &'f [usize],
    /// mu^delta by layers above the lowest allowed.
    pub(super) height_factor: &'f [f64],
    pub(super) powers: Powers,
    /// lambda's term of a move no radar sees.
    pub(super) unseen: f64,
    /// The detection probability at a radar's radius.
    pub(super) p_r: f64,
    /// The farthest node's straight distance (the `original` heuristic's).
    pub(super) d_max: f64,
}

impl Colony3d<'_> {
    /// The facts of every slot (`SlotFacts`).
    fn slot_facts(&self) -> Vec<SlotFacts> {
        let lattice = self.world.lattice();
        (0..self.d * self.width)
            .map(|slot| {
                let (k, dl) = self.slot_move(slot);
                SlotFacts {
                    cell_step: lattice.offsets[k],
                    dl,
                    k,
                    length: self.lengths[slot],
                    has: self.next_has(k, dl),
                }
            })
            .collect()
    }

    /// The move weights of every node (rows of `slot_count()` slots), under `params`' heuristic;
    /// `parallel`: the rows on the current rayon pool's threads (the same weights either way).
    pub(super) fn fill_weights(&self, params: &AcoParams, fill: &Fill, parallel: bool) -> Vec<f32> {
        let d_max = fill.d_max;
        match params.heuristic {
            Heuristic::Original => self.fill_with(fill, parallel, move |d_ij, g_i, g_j| {
                eta(Heuristic::Original, d_ij, g_i, g_j, d_max)
            }),
            Heuristic::Improved => self.fill_with(fill, parallel, move |d_ij, g_i, g_j| {
                eta(Heuristic::Improved, d_ij, g_i, g_j, d_max)
            }),
            Heuristic::Geodesic => self.fill_with(fill, parallel, move |d_ij, g_i, g_j| {
                eta(Heuristic::Geodesic, d_ij, g_i, g_j, d_max)
            }),
            Heuristic::Progress => self.fill_with(fill, parallel, move |d_ij, g_i, g_j| {
                eta(Heuristic::Progress, d_ij, g_i, g_j, d_max)
            }),
        }
    }

    /// `fill_weights` with the visibility `eta_of(d_ij, g_i, g_j)`.
    fn fill_with(
        &self,
        fill: &Fill,
        parallel: bool,
        eta_of: impl Fn(f64, f64, f64) -> f64 + Sync,
    ) -> Vec<f32> {
        let slots = self.d * self.width;
        let facts = self.slot_facts();
        let (cells, d, nl) = (self.cells, self.d, self.space.layer_count() as isize);
        let field = fill.field;
        let row = |(node, out): (usize, &mut [f32])| {
            let (cell, la) = (node % cells, node / cells);
            let g_i = fill.to_target[node];
            let (allowed, seen) = (field.allowed[node], field.threatened[node]);
            // the threats of the node's threatened slots, in slot order (`Flood3d`)
            let threats = &field.threats
                [field.threat_start[node] as usize..field.threat_start[node + 1] as usize];
            let mut taken = 0;
            // the allowed slots in order, by 64-bit halves (a u128's bit scan and shifts are
            // several instructions each)
            let halves = [
                (allowed as u64, seen as u64, 0),
                ((allowed >> 64) as u64, (seen >> 64) as u64, 64),
            ];
            for (mut open, seen, base) in halves {
                while open != 0 {
                    let bit = open.trailing_zeros() as usize;
                    open &= open - 1;
                    let slot = base + bit;
                    // an allowed slot is one of `allowed_move`'s (the masks' test): its threat is
                    // the one the masks found
                    let threat = if (seen >> bit) & 1 != 0 {
                        taken += 1;
                        threats[taken - 1]
                    } else {
                        0.0
                    };
                    let f = facts[slot];
                    let lb = la as isize + f.dl;
                    if !(f.has && lb >= 0 && lb < nl) {
                        continue;
                    }
                    let lb = lb as usize;
                    let next = (cell as isize + f.cell_step) as usize;
                    if fill.live.is_some_and(|l| !l[(lb * cells + next) * d + f.k]) {
                        continue;
                    }
                    let g_j = fill.to_target[lb * cells + next];
                    if !g_j.is_finite() {
                        // no move leads from there to the target: no visibility
                        continue;
                    }
                    let eta = eta_of(f.length, g_i, g_j);
                    // T the masked threat on the move
                    let lambda_term = if threat == 0.0 {
                        fill.unseen
                    } else {
                        fill.powers.lambda_term(lambda(threat, fill.p_r))
                    };
                    let weight = f64::from(fill.powers.weight(eta, lambda_term))
                        * fill.height_factor[lb.saturating_sub(fill.floors[next])];
                    out[slot] = static_weight(weight);
                }
            }
        };
        let mut weights = vec![0f32; self.node_count_3d() * slots];
        if parallel {
            weights.par_chunks_mut(slots).enumerate().for_each(row);
        } else {
            weights.chunks_mut(slots).enumerate().for_each(row);
        }
        weights
    }

    /// The colony's node count (`ColonySpace::node_count`).
    fn node_count_3d(&self) -> usize {
        self.cells * self.space.layer_count()
    }
}

#[cfg(test)]
mod tests {
    use crate::executor::Budget;
    use crate::planner::aco::{
        AcoParams, ColonySpace, Heuristic, Powers, eta, lambda, static_weight,
    };
    use crate::planner::colony3d::Colony3d;
    use crate::space::moves::live_states;
    use crate::space3d::{Setup3d, Space3d};
    use crate::world::World;

    /// The move weights as `move_weights` found them before the row fill: one closure over each
    /// node's allowed slots, on one thread (the code as it was).
    fn weights_by_closure(colony: &Colony3d, params: &AcoParams) -> Vec<f32> {
        let c = colony;
        let powers = Powers::of(params);
        let p_r = c.world.scenario().threat.detection_at_radius;
        let slots = c.slot_count();
        let floors = c.floors();
        let step = c.space.layers.step;
        let field = c.flood_kept(&|| false, false).unwrap();
        let obstacle_aware = matches!(params.heuristic, Heuristic::Geodesic | Heuristic::Progress);
        let straight: Vec<f64> = if obstacle_aware {
            Vec::new()
        } else {
            (0..c.node_count())
                .map(|n| {
                    let (cell, l) = c.cell_layer(n);
                    c.to_target(cell, l)
                })
                .collect()
        };
        let d_max = if params.heuristic == Heuristic::Original {
            straight.iter().copied().fold(0.0, f64::max)
        } else {
            f64::NAN
        };
        let to_target = |cell: usize, layer: usize| {
            if obstacle_aware {
                field.distances[layer * c.cells + cell]
            } else {
                straight[layer * c.cells + cell]
            }
        };
        let height_factor: Vec<f64> = (0..c.space.layer_count())
            .map(|above| {
                let above_km = above as f64 * step / 1000.0;
                let mu = 1.0 / (1.0 + above_km);
                mu.powf(c.delta)
            })
            .collect();
        let unseen = powers.lambda_term(1.0);
        let live = params
            .prune_dead_ends
            .then(|| live_states(&c.moves_over(&field.allowed), c.target_node()));
        let lattice = c.world.lattice();
        let fill = |(node, out): (usize, &mut [f32])| {
            let (cell, la) = c.cell_layer(node);
            let g_i = to_target(cell, la);
            let mut allowed = field.allowed[node];
            let seen = field.threatened[node];
            let mut threats = field.threats
                [field.threat_start[node] as usize..field.threat_start[node + 1] as usize]
                .iter();
            while allowed != 0 {
                let slot = allowed.trailing_zeros() as usize;
                allowed &= allowed - 1;
                let threat = if seen & (1 << slot) != 0 {
                    *threats.next().expect("a threat per threatened slot")
                } else {
                    0.0
                };
                let w = &mut out[slot];
                let Some(lb) = c.landing_layer(la, slot) else {
                    continue;
                };
                let k = c.slot_move(slot).0;
                let next = lattice.step(cell, k as u8);
                if live
                    .as_ref()
                    .is_some_and(|l| !l[(lb * c.cells + next) * c.d + k])
                {
                    continue;
                }
                let d_ij = c.lengths[slot];
                let g_j = to_target(next, lb);
                if !g_j.is_finite() {
                    continue;
                }
                let eta = eta(params.heuristic, d_ij, g_i, g_j, d_max);
                let lambda_term = if threat == 0.0 {
                    unseen
                } else {
                    powers.lambda_term(lambda(threat, p_r))
                };
                let weight = f64::from(powers.weight(eta, lambda_term))
                    * height_factor[lb.saturating_sub(floors[next])];
                *w = static_weight(weight);
            }
        };
        let mut weights = vec![0f32; c.node_count() * slots];
        weights.chunks_mut(slots).enumerate().for_each(fill);
        weights
    }

    /// The row fill gives the weights the closure over slots gave, bit for bit: every heuristic,
    /// with and without dead-end pruning, whole and real exponents, with the set-up's exposure
    /// weight and with one (threats on allowed moves), on one thread and on a pool of two.
    #[test]
    fn the_weights_filled_row_by_row_are_those_of_the_closure_over_slots() {
        let scenarios = [
            crate::presets::preset("terrain-ridge").unwrap(),
            crate::presets::preset("terrain-valley-radar").unwrap(),
            crate::generate::generate_terrain(32, (4, 8), 5).unwrap(),
        ];
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(2)
            .build()
            .unwrap();
        let bits = |w: &[f32]| w.iter().map(|x| x.to_bits()).collect::<Vec<u32>>();
        let mut compared = 0;
        for (s, exposure) in scenarios.iter().flat_map(|s| [(s, 0.0), (s, 2.0)]) {
            let world = World::new(s.clone());
            let mut setup = Setup3d::from_scenario(world.scenario()).unwrap().unwrap();
            setup.params.exposure_weight = exposure;
            let space = Space3d::new(&world, &setup).unwrap();
            let colony = Colony3d::new(&world, &space, setup.key(), 1.0);
            for heuristic in [
                Heuristic::Original,
                Heuristic::Improved,
                Heuristic::Geodesic,
                Heuristic::Progress,
            ] {
                for (prune, beta) in [(false, 5.0), (true, 5.0), (false, 0.5)] {
                    let params = AcoParams {
                        heuristic,
                        prune_dead_ends: prune,
                        beta,
                        ..AcoParams::default()
                    };
                    let before = bits(&weights_by_closure(&colony, &params));
                    let one = colony
                        .move_weights(&params, false, &Budget::default())
                        .unwrap();
                    assert_eq!(bits(&one), before, "{} {heuristic:?} {prune}", s.name);
                    let two = pool.install(|| {
                        colony
                            .move_weights(&params, true, &Budget::default())
                            .unwrap()
                    });
                    assert_eq!(bits(&two), before, "{} {heuristic:?} on two", s.name);
                    assert!(one.iter().any(|&w| w != 0.0));
                    compared += 1;
                }
            }
        }
        assert_eq!(compared, 6 * 4 * 3);
    }
}
