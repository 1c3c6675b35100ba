//! The 3D distance field of the colony's moves (`Flood3d`): every node's allowed slots, the
//! masked threats their sight tests found, and the shortest 3D distance to the target over them.

use super::{Colony3d, SLOTS_3D, proof};
use crate::planner::aco::ColonySpace;
use crate::space::moves::distance_field;
use crate::world::Footprint;
use rayon::prelude::*;
use std::sync::Arc;

/// The 3D distance field of the colony's moves (see the module comment): per node, the shortest
/// 3D distance to the target node in cells, infinite where none leads there.
pub struct Flood3d {
    pub distances: Vec<f64>,
    /// Per node, bit `slot` set if the colony's move along it is allowed (`allowed_move`).
    pub allowed: Vec<u128>,
    /// The masked threats the masks' sight tests found (`allowed_move`'s mean detection
    /// probability), so that the move weights read them rather than trace the sight again:
    /// per node the allowed slots of a non-zero threat (`threatened`), their threats in slot
    /// order in `threats[threat_start[node]..threat_start[node + 1]]`.
    pub(super) threatened: Vec<u128>,
    pub(super) threat_start: Vec<u32>,
    pub(super) threats: Vec<f64>,
    /// The turn-limited reachability proofs made with this field, by start.
    pub(super) proofs: proof::Proofs,
}

impl Footprint for Flood3d {
    fn footprint(&self) -> usize {
        self.distances.len() * std::mem::size_of::<f64>()
            + (self.allowed.len() + self.threatened.len()) * std::mem::size_of::<u128>()
            + self.threat_start.len() * std::mem::size_of::<u32>()
            + self.threats.len() * std::mem::size_of::<f64>()
            + self.proofs.footprint()
    }
}

impl Colony3d<'_> {
    /// The 3D distance field: every node's allowed slots (`Space3d::allowed_move`), then the
    /// distance field over them (`space::moves::distance_field`, as the 2D lattice's). None when
    /// `give_up` says so (asked once per layer of nodes and every 4096 settled nodes). `parallel`: each layer's masks on the
    /// current rayon pool's threads (the move weights' set-up, which nothing beside it waits
    /// for: `proof_beside_weights`); the masks are the same either way.
    fn flood(&self, give_up: &dyn Fn() -> bool, parallel: bool) -> Option<Flood3d> {
        let nodes = self.node_count();
        let mut allowed = vec![0u128; nodes];
        let mut threatened = vec![0u128; nodes];
        let mut threat_start = Vec::with_capacity(nodes + 1);
        threat_start.push(0u32);
        let mut threats = Vec::new();
        let mut found: Vec<Vec<f64>> = vec![Vec::new(); self.cells];
        // one layer of nodes per parallel pass, asking `give_up` between them
        for (layer, (masks, seen)) in allowed
            .chunks_mut(self.cells)
            .zip(threatened.chunks_mut(self.cells))
            .enumerate()
        {
            if give_up() {
                return None;
            }
            let fill = |(cell, ((mask, seen), found)): (
                usize,
                ((&mut u128, &mut u128), &mut Vec<f64>),
            )| {
                (*mask, *seen) = self.allowed_slots(cell, layer, found);
            };
            if parallel {
                masks
                    .par_iter_mut()
                    .zip(seen.par_iter_mut())
                    .zip(found.par_iter_mut())
                    .enumerate()
                    .for_each(fill);
            } else {
                let at = masks.iter_mut().zip(seen.iter_mut()).zip(found.iter_mut());
                at.enumerate().for_each(fill);
            }
            for list in &mut found {
                threats.append(list);
                threat_start.push(threats.len() as u32);
            }
        }
        let distances = distance_field(&self.moves_over(&allowed), self.target_node(), give_up)?;
        Some(Flood3d {
            distances,
            allowed,
            threatened,
            threat_start,
            threats,
            proofs: proof::Proofs::default(),
        })
    }

    /// The node's allowed slots, bit `slot` set where the colony's move along it is one of the
    /// lattice's (`Space3d::allowed_move`): the landings the clearance and the climb allow, each
    /// tested for the radars' sight only where a radar is near; and the slots of those of a
    /// non-zero masked threat, their threats pushed onto `threats` in slot order.
    fn allowed_slots(&self, cell: usize, layer: usize, threats: &mut Vec<f64>) -> (u128, u128) {
        let (mut mask, mut seen) = (0u128, 0u128);
        let mut found = [(0u8, 0.0f64); SLOTS_3D];
        let mut count = 0;
        for k in 0..self.d {
            let Some((range, near)) = self.space.landings(cell, layer, k) else {
                continue;
            };
            let c = self.climb[k];
            let lowest = (*range.start()).max(layer.saturating_sub(c));
            let highest = (*range.end()).min(layer + c);
            for lb in lowest..=highest {
                let slot = self.slot(k, lb as isize - layer as isize);
                if !near {
                    mask |= 1 << slot;
                } else if let Some((_, threat)) = self.space.allowed_move(cell, layer, k, lb) {
                    mask |= 1 << slot;
                    if threat != 0.0 {
                        seen |= 1 << slot;
                        found[count] = (slot as u8, threat);
                        count += 1;
                    }
                }
            }
        }
        // in slot order (the headings' loop visits them by heading)
        found[..count].sort_unstable_by_key(|&(slot, _)| slot);
        threats.extend(found[..count].iter().map(|&(_, t)| t));
        (mask, seen)
    }

    /// The 3D distance field, kept with the world's set-ups and made once per plan.
    pub(super) fn flood_kept(
        &self,
        give_up: &dyn Fn() -> bool,
        parallel: bool,
    ) -> Option<Arc<Flood3d>> {
        self.flood
            .get_or_init(|| self.cached("3D distance field", || self.flood(give_up, parallel)))
            .clone()
    }
}

#[cfg(test)]
mod tests {
    use crate::planner::aco::ColonySpace;
    use crate::planner::colony3d::Colony3d;
    use crate::space3d::{Setup3d, Space3d};
    use crate::world::World;

    /// The threats the masks kept are, slot by slot, those `allowed_move` gives (which the move
    /// weights called for every allowed slot before), and the masks are its verdicts: with the
    /// set-up's exposure weight (0) and with one (the radars' reach then `EXPOSURE_REACH_RADII`
    /// radii).
    #[test]
    fn the_threats_the_masks_keep_are_those_allowed_move_gives_for_every_move() {
        let scenarios = [
            crate::presets::preset("terrain-ridge").unwrap(),
            crate::presets::preset("terrain-valley-radar").unwrap(),
            crate::generate::generate_terrain(32, (4, 8), 5).unwrap(),
        ];
        let mut threatened = 0;
        for (s, exposure) in scenarios.iter().flat_map(|s| [(s, 0.0), (s, 2.0)]) {
            let world = World::new(s.clone());
            let mut setup = Setup3d::from_scenario(world.scenario()).unwrap().unwrap();
            setup.params.exposure_weight = exposure;
            let space = Space3d::new(&world, &setup).unwrap();
            let colony = Colony3d::new(&world, &space, setup.key(), 1.0);
            let field = colony.flood_kept(&|| false, false).unwrap();
            let (mut seen, mut allowed) = (0, 0);
            for node in 0..colony.node_count() {
                let (cell, la) = colony.cell_layer(node);
                let mut threats = field.threats
                    [field.threat_start[node] as usize..field.threat_start[node + 1] as usize]
                    .iter();
                for slot in 0..colony.slot_count() {
                    let exact = colony
                        .landing_layer(la, slot)
                        .and_then(|lb| space.allowed_move(cell, la, colony.slot_move(slot).0, lb));
                    let bit = 1u128 << slot;
                    assert_eq!(
                        field.allowed[node] & bit != 0,
                        exact.is_some(),
                        "{node} {slot}"
                    );
                    let kept = if field.threatened[node] & bit != 0 {
                        seen += 1;
                        *threats.next().unwrap()
                    } else {
                        0.0
                    };
                    if let Some((_, threat)) = exact {
                        allowed += 1;
                        assert_eq!(kept.to_bits(), threat.to_bits(), "{node} {slot}");
                    }
                }
                assert!(threats.next().is_none());
            }
            assert!(allowed > seen, "{seen} threatened of {allowed}");
            if exposure > 0.0 {
                threatened += seen;
            }
        }
        // with an exposure weight the radars reach farther: threats on allowed moves
        assert!(threatened > 0);
    }
}
