//! The (cell, heading) lattice as a move graph (`space::moves::MoveGraph`): which states can
//! still reach the target, and whether the target is reachable from a start at all, by the
//! set-up services every lattice shares.

use super::Lattice;
use crate::space::moves::{self, MoveGraph, slot_mask};

/// The lattice's moves, keeping out of radar areas or not: nodes are cells, slots headings.
pub struct LatticeMoves<'a> {
    lattice: &'a Lattice,
    avoid_radar: bool,
    /// Per heading, the headings a move may take after it; the first move's.
    turns: Vec<u128>,
    first: u128,
}

impl<'a> LatticeMoves<'a> {
    pub fn new(lattice: &'a Lattice, avoid_radar: bool) -> Self {
        LatticeMoves {
            lattice,
            avoid_radar,
            turns: lattice.turns.iter().map(|t| slot_mask(t)).collect(),
            first: slot_mask(&lattice.start_dirs),
        }
    }
}

impl MoveGraph for LatticeMoves<'_> {
    #[inline]
    fn node_count(&self) -> usize {
        self.lattice.cell_count()
    }
    #[inline]
    fn slot_count(&self) -> usize {
        self.lattice.dirs.len()
    }
    #[inline]
    fn slot_offset(&self, slot: usize) -> isize {
        self.lattice.offsets[slot]
    }
    #[inline]
    fn slot_length(&self, slot: usize) -> f64 {
        self.lattice.dir_len[slot]
    }
    /// `Lattice::allowed`: on the map and clear of no-fly zones (and of radar areas).
    #[inline]
    fn open_slots(&self, node: usize) -> u128 {
        u128::from(self.lattice.allowed(node, self.avoid_radar))
    }
    #[inline]
    fn heading_count(&self) -> usize {
        self.lattice.dirs.len()
    }
    #[inline]
    fn slot_heading(&self, slot: usize) -> usize {
        slot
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

impl Lattice {
    /// Which (cell, heading) states can still reach `target` by allowed moves obeying the turn
    /// limit: index `cell * headings + k` is the state after a move along direction k into `cell`
    /// (`moves::live_states`).
    pub fn live_states(&self, target: usize, avoid_radar: bool) -> Vec<bool> {
        moves::live_states(&LatticeMoves::new(self, avoid_radar), target)
    }

    /// True if some sequence of allowed moves obeying the turn limit leads from `start` to `target`
    /// (over the (cell, heading) states; cells may repeat, so this is a necessary condition for a
    /// route and a proof of `no_path` when false).
    pub fn reachable(&self, start: usize, target: usize, avoid_radar: bool) -> bool {
        self.reachable_within(start, target, avoid_radar, &|| false)
            .unwrap_or(false)
    }

    /// `reachable`, giving up (None) when `give_up` says so; it is asked every 4096 states
    /// (`moves::reach_with_turns`, unguided).
    pub fn reachable_within(
        &self,
        start: usize,
        target: usize,
        avoid_radar: bool,
        give_up: &dyn Fn() -> bool,
    ) -> Option<bool> {
        let graph = LatticeMoves::new(self, avoid_radar);
        moves::reach_with_turns(&graph, start, target, None, false, give_up).map(|r| r.reachable)
    }

    /// `reachable_within` (the same answer), the moves towards the smaller `guide` first, `guide`
    /// being the distance from every cell to the target keeping out of radar areas and ignoring
    /// the turn limit (`reach::distances_to`): where a route exists the search follows it down
    /// the distance field and stops after about as many states as the route has moves. Keeping
    /// out of radar areas (`avoid_radar`), a cell of infinite distance cannot lead to the target
    /// with the turn limit either, and is never entered.
    ///
    /// # Panics
    ///
    /// If `guide` does not hold one distance per cell (the world passes its own distance field).
    pub fn reachable_guided(
        &self,
        start: usize,
        target: usize,
        avoid_radar: bool,
        guide: &[f64],
        give_up: &dyn Fn() -> bool,
    ) -> Option<bool> {
        let graph = LatticeMoves::new(self, avoid_radar);
        moves::reach_with_turns(&graph, start, target, Some(guide), avoid_radar, give_up)
            .map(|r| r.reachable)
    }
}
