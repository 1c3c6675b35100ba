//! The 3D colony's reachability proof that keeps the turn limit (issue 16, item 5).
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
//! distance, from which no move path leads to the target, are never entered).

use super::{Colony3d, Flood3d};
use crate::planner::aco::ColonySpace;
use std::sync::Mutex;

/// How often (in states taken) the search asks whether to give up.
const ASK_EVERY: u64 = 4096;

/// Most proofs kept with one distance field (one per start the world was planned from; the
/// oldest dropped first), so that replanning from many starts keeps a bounded list.
const KEPT_PROOFS: usize = 8;

/// What the turn-limited search found.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Reach3d {
    /// Whether a state at the target node is reached.
    pub reachable: bool,
    /// The (node, heading) states taken from the search's stack (each at most once).
    pub states: u64,
}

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

    /// The depth-first search over (node, heading) states, guided by `field`.
    fn search(&self, field: &Flood3d, give_up: &dyn Fn() -> bool) -> Option<Reach3d> {
        let (start, target) = (self.start_node(), self.target_node());
        let distance = &field.distances;
        if !distance[start].is_finite() {
            return Some(Reach3d {
                reachable: false,
                states: 0,
            });
        }
        let d = self.d;
        let mask = |slots: &[u8]| slots.iter().fold(0u128, |m, &s| m | 1 << s);
        // the slots allowed after a move along heading k: every slot of that heading has the
        // same turn set (`Colony3d::new`), so slot k's
        let turns: Vec<u128> = (0..d).map(|k| mask(&self.next[k])).collect();
        // each slot's heading (`slot_move`), looked up rather than divided for
        let heading: Vec<u8> = (0..self.slot_count())
            .map(|slot| self.slot_move(slot).0 as u8)
            .collect();
        // per node, bit k: the state entered along heading k was pushed (8 or 16 headings)
        let mut seen = vec![0u16; self.node_count()];
        let mut stack: Vec<(u32, u8)> = Vec::new();
        // one state's successors with their distances, before they are pushed
        let mut found: Vec<(f64, u32, u8)> = Vec::with_capacity(self.slot_count());
        // pushes the moves from `node` along the slots of `open`, the nearest to the target last
        // (taken first; equal distances in slot order); true when one lands on the target
        let mut push = |node: usize, open: u128, stack: &mut Vec<(u32, u8)>| {
            found.clear();
            let mut bits = field.allowed[node] & open;
            while bits != 0 {
                let slot = bits.trailing_zeros() as usize;
                bits &= bits - 1;
                // an allowed move lands on a node (`Space3d::allowed_move`, as the field's)
                let next = (node as isize + self.offsets[slot]) as usize;
                if next == target {
                    return true;
                }
                let k = heading[slot];
                if seen[next] & 1 << k != 0 || !distance[next].is_finite() {
                    continue;
                }
                seen[next] |= 1 << k;
                found.push((distance[next], next as u32, k));
            }
            found.sort_by(|a, b| b.0.total_cmp(&a.0));
            stack.extend(found.iter().map(|&(_, next, k)| (next, k)));
            false
        };
        let mut states = 0u64;
        let mut reached = push(start, mask(&self.start_slots), &mut stack);
        while !reached && let Some((node, k)) = stack.pop() {
            states += 1;
            if states.is_multiple_of(ASK_EVERY) && give_up() {
                return None;
            }
            reached = push(node as usize, turns[k as usize], &mut stack);
        }
        Some(Reach3d {
            reachable: reached,
            states,
        })
    }
}
