//! The 3D colony's moves as a move graph (`space::moves::MoveGraph`), over which the set-up
//! services every lattice shares run (the distance field, the turn-limited proof, the live
//! states), and the bytes a colony over the 3D lattice allocates.

use super::{Colony3d, SLOTS_3D};
use crate::planner::aco::AcoParams;
use crate::space::moves::{MoveGraph, slot_mask};
use crate::world::World;

impl<'a> Colony3d<'a> {
    /// The colony's moves as a move graph, open where `allowed` (one mask per node) says.
    pub(crate) fn moves_over<'b>(&'b self, allowed: &'b [u128]) -> Moves3d<'b, 'a> {
        Moves3d {
            colony: self,
            allowed,
            // every slot of a heading has the same turn set (`Colony3d::new`): slot k's
            turns: (0..self.d).map(|k| slot_mask(&self.next[k])).collect(),
            first: slot_mask(&self.start_slots),
        }
    }
}

/// The colony's moves over the 3D lattice as a move graph (`space::moves`): nodes (layer, cell),
/// slots (layer change, heading), open where the node's mask says.
pub(crate) struct Moves3d<'b, 'a> {
    colony: &'b Colony3d<'a>,
    allowed: &'b [u128],
    turns: Vec<u128>,
    first: u128,
}

impl MoveGraph for Moves3d<'_, '_> {
    #[inline]
    fn node_count(&self) -> usize {
        self.allowed.len()
    }
    #[inline]
    fn slot_count(&self) -> usize {
        self.colony.d * self.colony.width
    }
    #[inline]
    fn slot_offset(&self, slot: usize) -> isize {
        self.colony.offsets[slot]
    }
    #[inline]
    fn slot_length(&self, slot: usize) -> f64 {
        self.colony.lengths[slot]
    }
    #[inline]
    fn open_slots(&self, node: usize) -> u128 {
        self.allowed[node]
    }
    #[inline]
    fn heading_count(&self) -> usize {
        self.colony.d
    }
    #[inline]
    fn slot_heading(&self, slot: usize) -> usize {
        self.colony.moves[slot].0
    }
    #[inline]
    fn turns_after(&self, heading: usize) -> u128 {
        self.turns[heading]
    }
    #[inline]
    fn first_slots(&self) -> u128 {
        self.first
    }
}

/// The bytes a colony with `params` takes over the 3D lattice of `world`'s terrain scenario: the
/// lattice's tables (`lattice3d::table_bytes`); per node the distance field's distance (f64) and
/// allowed slots (u128), its threatened slots (u128) and where their threats start (u32; the
/// threats themselves, a f64 per threatened move, are few without an exposure weight and not
/// counted), the lowest layer allowed (per cell), the proof's seen headings (u16) and, pruning
/// dead ends, the live states (a bool per heading); per move (node, slot) its
/// weight (f32) and per node its open slots (u128), the slots at most `SLOTS_3D`; and the
/// colony's own (`AcoParams::colony_bytes`, its trail per move filled lazily),
/// a `wander` walk's path as long as today's default step limit when `max_steps` is empty (the
/// 3D distance field that may lengthen it is made with the weights). A set-up the 3D lattice
/// refuses counts one layer (its check refuses it first).
pub(crate) fn estimated_bytes(world: &World, params: &AcoParams) -> u64 {
    let scenario = world.scenario();
    let layers = crate::space3d::Setup3d::from_scenario(scenario)
        .ok()
        .flatten()
        .and_then(|setup| {
            crate::space3d::Layers::of(&scenario.name, &setup.terrain, &setup.params).ok()
        })
        .map_or(1, |l| l.count);
    let lattice = world.lattice();
    let (cells, d) = (lattice.cell_count(), lattice.dirs.len() as u64);
    let nodes = cells as u64 * layers as u64;
    // the colony's slots: headings x layer changes, at most its slot width
    let cap = (SLOTS_3D / d as usize).saturating_sub(1) / 2;
    let slots = (d * (2 * cap as u64 + 1)).min(SLOTS_3D as u64);
    let live = if params.prune_dead_ends { d } else { 0 };
    let threads = crate::planner::aco::threads_for(nodes as usize, params) as u64;
    let steps = params.max_steps_on(4 * (lattice.cols + lattice.rows));
    crate::space3d::lattice3d::table_bytes(world, layers)
        + nodes * (8 + 16 + 16 + 4 + 2 + 16 + live)
        + cells as u64 * 8
        + nodes * slots * 4
        + params.colony_bytes(nodes, slots, true, threads, steps)
}
