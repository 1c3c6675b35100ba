//! The 3D colony's reachability proof that keeps the turn limit (docs/guide/terrain.md).
//!
//! The distance field (`Flood3d`) ignores the turn limit: a target that only the turn limit
//! closes off (a dead-end valley, a start heading walled in) has a finite distance at the start,
//! and the ants would wander their whole budget. This search is exact over the colony's own
//! moves: its states are (node, heading), the node a move along that heading reached, as the
//! ants' are; from a state it takes the node's allowed slots (`Flood3d::allowed`) that the turn
//! set after the heading holds (`Colony3d::next`, the walk's turn masks), from the start the
//! start's slots (`Colony3d::start_slots`, the colony's first move); it ends at the target node
//! in any heading. Nodes may repeat (as in `optimal`'s lattice and the 2D proof,
//! `Lattice::reachable_guided`), so a false answer proves that no route of the colony's moves
//! exists. Depth first, the successors nearest to the target by the field taken first: where a
//! route exists the search follows the field and stops after about as many states as the route
//! has moves; where none does, it visits every state the start reaches (nodes of infinite
//! distance, from which no move path leads to the target, are never entered). The search is the
//! one every lattice shares (`space::moves::reach_with_turns`); this module keeps its answers.

use super::{Colony3d, Flood3d, Reach3d};
use crate::planner::aco::ColonySpace;
use crate::space::moves::reach_with_turns;
use std::sync::Mutex;

/// Most proofs kept with one distance field (one per start the world was planned from; the
/// oldest dropped first), so that replanning from many starts keeps a bounded list.
const KEPT_PROOFS: usize = 8;

/// The start a proof was made from: its node (cell and altitude layer) and the slots of its
/// first move (its heading and the turn limit). The rest the proof depends on (the map, threats,
/// target and 3D set-up) is the distance field's key.
type Start = (usize, Vec<u8>);

/// The proofs made with one distance field, by start (see `KEPT_PROOFS`).
#[derive(Default)]
pub struct Proofs(Mutex<Vec<(Start, bool)>>);

impl Proofs {
    /// The proof kept for `start`, else `make`'s (kept unless it gave up: None).
    fn kept(&self, start: Start, make: impl FnOnce() -> Option<bool>) -> Option<bool> {
        let lock = || {
            self.0
                .lock()
                .unwrap_or_else(|poisoned| poisoned.into_inner())
        };
        if let Some((_, r)) = lock().iter().find(|(s, _)| *s == start) {
            return Some(*r);
        }
        // made outside the lock: another plan on this world may prove another start meanwhile
        let r = make()?;
        let mut kept = lock();
        if !kept.iter().any(|(s, _)| *s == start) {
            if kept.len() == KEPT_PROOFS {
                kept.remove(0);
            }
            kept.push((start, r));
        }
        Some(r)
    }

    /// The bytes the kept proofs hold.
    pub(super) fn footprint(&self) -> usize {
        let kept = self
            .0
            .lock()
            .unwrap_or_else(|poisoned| poisoned.into_inner());
        KEPT_PROOFS * std::mem::size_of::<(Start, bool)>()
            + kept
                .iter()
                .map(|((_, slots), _)| slots.len())
                .sum::<usize>()
    }
}

impl Colony3d<'_> {
    /// Whether the colony has every move of the 3D lattice: its layer changes per move are
    /// capped by its slot width (`SLOTS_3D`), below the lattice's where the climb angle allows
    /// more. When it has them all, its moves are `optimal`'s and the proof's answer is whether
    /// `optimal` finds a route; when not, a route the proof finds is still one of `optimal`'s.
    pub fn has_every_lattice_move(&self) -> bool {
        (0..self.d).all(|k| self.climb[k] == self.space.climb(k))
    }

    /// The turn-limited search (see the module comment) made now, its distance field kept with
    /// the world; None when `give_up` said so first (asked every `ASK_EVERY` states).
    pub fn reach_with_turns(&self, give_up: &dyn Fn() -> bool) -> Option<Reach3d> {
        let field = self.flood_kept(give_up, false)?;
        self.search(&field, give_up)
    }

    /// Whether the target is reachable by the colony's moves under the turn limit: the field's
    /// infinite distance at the start is already a proof that it is not; else the search, kept
    /// with the field for this start.
    pub(super) fn reachable_with_turns(&self, give_up: &dyn Fn() -> bool) -> Option<bool> {
        let field = self.flood_kept(give_up, false)?;
        if !field.distances[self.start_node()].is_finite() {
            return Some(false);
        }
        let start = (self.start_node(), self.start_slots.clone());
        field
            .proofs
            .kept(start, || self.search(&field, give_up).map(|r| r.reachable))
    }

    /// The depth-first search over (node, heading) states, guided by `field`, never entering a
    /// node of infinite distance (`space::moves::reach_with_turns`, as the 2D lattice's).
    fn search(&self, field: &Flood3d, give_up: &dyn Fn() -> bool) -> Option<Reach3d> {
        let graph = self.moves_over(&field.allowed);
        let (start, target) = (self.start_node(), self.target_node());
        reach_with_turns(&graph, start, target, Some(&field.distances), true, give_up)
    }
}
