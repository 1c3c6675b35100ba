//! The set-up services over a move graph, written once for every lattice (the flat 2D one of
//! `motion::Lattice`, the 3D one over terrain of `planner::colony3d`): the distance field, the
//! turn-limited reachability proof and the live (node, heading) states. A graph says its nodes,
//! its move slots (the same change of node index and length from every node), which slots are
//! open from a node, and the turn limit as a heading per slot and the slots open after a move
//! along each heading; nothing about cost. The functions are small and generic over it, so each
//! lattice gets its own monomorphised copy of the loops.

use std::cmp::Ordering;
use std::collections::{BinaryHeap, VecDeque};

/// Most headings a graph may have: a node's seen or live headings fit a `u16`.
pub const MAX_HEADINGS: usize = 16;

/// Most move slots a graph may have: a node's open slots fit a `u128`.
pub const MAX_SLOTS: usize = 128;

/// A lattice's moves: nodes `0..node_count()`, and slots `0..slot_count()` (at most
/// `MAX_SLOTS`), slot `s` leading from node `n` to `n + slot_offset(s)` over `slot_length(s)`
/// where it is open (`open_slots`: an open move lands on a node). The turn limit: slot `s` is a
/// move along heading `slot_heading(s)` (below `heading_count()`, at most `MAX_HEADINGS`), after
/// which the slots of `turns_after(heading)` may follow, and the first move takes those of
/// `first_slots()`.
pub trait MoveGraph {
    fn node_count(&self) -> usize;
    fn slot_count(&self) -> usize;
    fn slot_offset(&self, slot: usize) -> isize;
    fn slot_length(&self, slot: usize) -> f64;
    /// Bit `slot` set where the move along it from `node` is allowed.
    fn open_slots(&self, node: usize) -> u128;
    fn heading_count(&self) -> usize;
    fn slot_heading(&self, slot: usize) -> usize;
    /// Bit `slot` set where a move along `slot` may follow one along `heading`.
    fn turns_after(&self, heading: usize) -> u128;
    /// Bit `slot` set where the first move may take `slot`.
    fn first_slots(&self) -> u128;
}

/// The bit set of `slots`.
pub fn slot_mask(slots: &[u8]) -> u128 {
    slots.iter().fold(0u128, |m, &s| m | 1 << s)
}

/// How often (in nodes settled or states taken) a search asks whether to give up.
const ASK_EVERY: u64 = 4096;

/// A heap entry popped smallest distance first, ties by the larger node index first (the order
/// of `search::MinScored`, so that equal distances settle in the same order).
#[derive(PartialEq)]
struct Nearest(f64, usize);

impl Eq for Nearest {}

impl Ord for Nearest {
    fn cmp(&self, other: &Self) -> Ordering {
        other.0.total_cmp(&self.0).then(other.1.cmp(&self.1))
    }
}

impl PartialOrd for Nearest {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

/// The distance field: the length of the shortest sequence of open moves from every node to
/// `target`, ignoring the turn limit (Dijkstra backwards from the target), infinite where none
/// leads there. None when `give_up` says so (asked every `ASK_EVERY` nodes settled).
pub fn distance_field<G: MoveGraph>(
    graph: &G,
    target: usize,
    give_up: &dyn Fn() -> bool,
) -> Option<Vec<f64>> {
    let n = graph.node_count();
    let slots = graph.slot_count();
    let mut dist = vec![f64::INFINITY; n];
    dist[target] = 0.0;
    let mut heap = BinaryHeap::from([Nearest(0.0, target)]);
    let mut settled = 0u64;
    while let Some(Nearest(d, v)) = heap.pop() {
        if d > dist[v] {
            continue;
        }
        settled += 1;
        if settled.is_multiple_of(ASK_EVERY) && give_up() {
            return None;
        }
        for slot in 0..slots {
            let u = v as isize - graph.slot_offset(slot);
            // an open move from u along the slot lands exactly on v
            if u < 0 || u as usize >= n || graph.open_slots(u as usize) & (1 << slot) == 0 {
                continue;
            }
            let u = u as usize;
            let nd = d + graph.slot_length(slot);
            if nd < dist[u] {
                dist[u] = nd;
                heap.push(Nearest(nd, u));
            }
        }
    }
    Some(dist)
}

/// What the turn-limited search found.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Reach {
    /// Whether a state at the target node is reached.
    pub reachable: bool,
    /// The (node, heading) states taken from the search's stack (each at most once).
    pub states: u64,
}

/// Whether some sequence of open moves obeying the turn limit leads from `start` (its first move
/// along `first_slots`) to `target`, over the (node, heading) states, the node a move along that
/// heading reached. Nodes may repeat, so a false answer proves that no route of the graph's moves
/// exists. Depth first; with a `guide` (a distance to the target per node, the distance field)
/// the successors nearest to the target are taken first (equal distances in slot order), so that
/// where a route exists the search follows the guide and stops after about as many states as the
/// route has moves. With `prune`, nodes of infinite guide (from which no open move path leads to
/// the target, when the guide is this graph's distance field) are never entered. None when
/// `give_up` says so (asked every `ASK_EVERY` states).
///
/// # Panics
///
/// If `guide` does not hold one distance per node, or `prune` is asked without a guide.
pub fn reach_with_turns<G: MoveGraph>(
    graph: &G,
    start: usize,
    target: usize,
    guide: Option<&[f64]>,
    prune: bool,
    give_up: &dyn Fn() -> bool,
) -> Option<Reach> {
    let n = graph.node_count();
    if let Some(g) = guide {
        assert_eq!(g.len(), n, "one distance per node");
    }
    assert!(guide.is_some() || !prune, "pruning reads the guide");
    let hopeless = |node: usize| prune && guide.is_some_and(|g| g[node].is_infinite());
    if hopeless(start) {
        return Some(Reach {
            reachable: false,
            states: 0,
        });
    }
    let turns: Vec<u128> = (0..graph.heading_count())
        .map(|h| graph.turns_after(h))
        .collect();
    let heading: Vec<u8> = (0..graph.slot_count())
        .map(|s| graph.slot_heading(s) as u8)
        .collect();
    // per node, bit h: the state entered along heading h was pushed
    let mut seen = vec![0u16; n];
    let mut stack: Vec<(u32, u8)> = Vec::new();
    // one state's successors with their distances, before they are pushed
    let mut found: Vec<(f64, u32, u8)> = Vec::with_capacity(graph.slot_count());
    // pushes the moves from `node` along the slots of `open`, the nearest to the target last
    // (taken first); true when one lands on the target
    let mut push = |node: usize, open: u128, stack: &mut Vec<(u32, u8)>| {
        found.clear();
        let mut bits = graph.open_slots(node) & open;
        while bits != 0 {
            let slot = bits.trailing_zeros() as usize;
            bits &= bits - 1;
            let next = (node as isize + graph.slot_offset(slot)) as usize;
            if next == target {
                return true;
            }
            let h = heading[slot];
            if seen[next] & 1 << h != 0 || hopeless(next) {
                continue;
            }
            seen[next] |= 1 << h;
            found.push((guide.map_or(0.0, |g| g[next]), next as u32, h));
        }
        if guide.is_some() {
            found.sort_by(|a, b| b.0.total_cmp(&a.0));
        }
        stack.extend(found.iter().map(|&(_, next, h)| (next, h)));
        false
    };
    let mut states = 0u64;
    let mut reached = push(start, graph.first_slots(), &mut stack);
    while !reached && let Some((node, h)) = stack.pop() {
        states += 1;
        if states.is_multiple_of(ASK_EVERY) && give_up() {
            return None;
        }
        reached = push(node as usize, turns[h as usize], &mut stack);
    }
    Some(Reach {
        reachable: reached,
        states,
    })
}

/// Which (node, heading) states can still reach `target` by open moves obeying the turn limit:
/// index `node * heading_count() + h` is the state after a move along heading h into `node`. A
/// backward breadth-first search from the target; moves into other states lead only to dead ends
/// (a wall or map edge the UAV can no longer turn away from).
pub fn live_states<G: MoveGraph>(graph: &G, target: usize) -> Vec<bool> {
    let n = graph.node_count();
    let headings = graph.heading_count();
    let slots = graph.slot_count();
    // per slot, the headings after which it may follow; per heading, its slots
    let before: Vec<Vec<u8>> = (0..slots)
        .map(|s| {
            (0..headings)
                .filter(|&h| graph.turns_after(h) & 1 << s != 0)
                .map(|h| h as u8)
                .collect()
        })
        .collect();
    let along: Vec<Vec<usize>> = (0..headings)
        .map(|h| (0..slots).filter(|&s| graph.slot_heading(s) == h).collect())
        .collect();
    let mut live = vec![false; n * headings];
    let mut queue: VecDeque<usize> = (0..headings).map(|h| target * headings + h).collect();
    for &s in &queue {
        live[s] = true;
    }
    while let Some(state) = queue.pop_front() {
        let (v, h2) = (state / headings, state % headings);
        for &slot in &along[h2] {
            let u = v as isize - graph.slot_offset(slot);
            if u < 0 || u as usize >= n || graph.open_slots(u as usize) & (1 << slot) == 0 {
                continue;
            }
            for &h1 in &before[slot] {
                let ps = u as usize * headings + h1 as usize;
                if !live[ps] {
                    live[ps] = true;
                    queue.push_back(ps);
                }
            }
        }
    }
    live
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A row of `n` nodes, one slot right (length 1) and one left (length 2), no turn limit
    /// except that a move left may not follow a move right; node `wall` has no open move.
    struct Row {
        n: usize,
        wall: usize,
    }

    impl MoveGraph for Row {
        fn node_count(&self) -> usize {
            self.n
        }
        fn slot_count(&self) -> usize {
            2
        }
        fn slot_offset(&self, slot: usize) -> isize {
            if slot == 0 { 1 } else { -1 }
        }
        fn slot_length(&self, slot: usize) -> f64 {
            (slot + 1) as f64
        }
        fn open_slots(&self, node: usize) -> u128 {
            if node == self.wall {
                return 0;
            }
            u128::from(node + 1 < self.n) | u128::from(node > 0) << 1
        }
        fn heading_count(&self) -> usize {
            2
        }
        fn slot_heading(&self, slot: usize) -> usize {
            slot
        }
        fn turns_after(&self, heading: usize) -> u128 {
            if heading == 0 { 0b01 } else { 0b11 }
        }
        fn first_slots(&self) -> u128 {
            0b11
        }
    }

    #[test]
    fn the_distance_field_sums_the_slot_lengths_back_from_the_target() {
        let row = Row { n: 5, wall: 99 };
        let d = distance_field(&row, 2, &|| false).unwrap();
        assert_eq!(d, vec![2.0, 1.0, 0.0, 2.0, 4.0]);
    }

    #[test]
    fn the_turn_limited_proof_and_the_live_states_keep_the_turn_limit() {
        // from node 3 the target 1 is left of it: reachable by moving left first
        let row = Row { n: 5, wall: 99 };
        let guide = distance_field(&row, 1, &|| false).unwrap();
        for g in [None, Some(&guide[..])] {
            assert!(
                reach_with_turns(&row, 3, 1, g, g.is_some(), &|| false)
                    .unwrap()
                    .reachable
            );
        }
        // a move right can never be followed by a move left: after it, node 1 is out of reach
        let live = live_states(&row, 1);
        assert!(!live[3 * 2], "entered node 3 moving right");
        assert!(live[2 * 2 + 1], "entered node 2 moving left");
        // the wall at node 2 closes off node 1 from node 3
        let walled = Row { n: 5, wall: 2 };
        assert!(
            !reach_with_turns(&walled, 3, 1, None, false, &|| false)
                .unwrap()
                .reachable
        );
    }
}
