//! Best-first search over numbered states, as a free function over closures (after the
//! `pathfinding` crate's style), so that the same search runs on a toy graph in a test and on the
//! (cell, heading) lattice of a 1024 x 1024 map. States are `0..n`, so costs and parents live in
//! flat arrays instead of hash maps; the open list is a radix heap (`open_list`).

mod hash;
mod open_list;
pub mod pareto;

pub use hash::{Fx, FxHasher};

use open_list::{Entry, OpenList};
use std::cmp::Ordering;

/// A heap entry that pops the smallest score first, ties to the smallest index: the open list of
/// every best-first search here (`BinaryHeap` is a max-heap).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MinScored(pub f64, pub usize);

impl Eq for MinScored {}

impl Ord for MinScored {
    fn cmp(&self, other: &Self) -> Ordering {
        other.0.total_cmp(&self.0).then(other.1.cmp(&self.1))
    }
}

impl PartialOrd for MinScored {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

/// A* from `start` over states `0..n`: `successors(s, out)` pushes `(next, cost)` pairs with
/// non-negative costs, `heuristic` must never overestimate the remaining cost (0 gives Dijkstra),
/// `success` marks goal states. Returns the states of a cheapest path, start first, and its cost,
/// or `None` if no goal can be reached. Ties are broken by state index, so the answer is
/// deterministic. (Hart, Nilsson and Raphael, 1968.)
///
/// ```
/// use antroute_core::search::astar;
/// // 0 -> 1 -> 3 costs 2, 0 -> 2 -> 3 costs 5
/// let edges = [vec![(1, 1.0), (2, 1.0)], vec![(3, 1.0)], vec![(3, 4.0)], vec![]];
/// let (path, cost) = astar(4, 0, |s, out| out.extend_from_slice(&edges[s]), |_| 0.0, |s| s == 3).unwrap();
/// assert_eq!((path, cost), (vec![0, 1, 3], 2.0));
/// ```
pub fn astar(
    n: usize,
    start: usize,
    successors: impl FnMut(usize, &mut Vec<(usize, f64)>),
    heuristic: impl Fn(usize) -> f64,
    success: impl Fn(usize) -> bool,
) -> Option<(Vec<usize>, f64)> {
    match astar_observed(n, start, successors, heuristic, success, || true) {
        Searched::Found(path, cost) => Some((path, cost)),
        Searched::NoPath | Searched::Stopped => None,
    }
}

/// How `astar_observed` ended.
#[derive(Debug, Clone, PartialEq)]
pub enum Searched {
    /// The states of a cheapest path, start first, and its cost.
    Found(Vec<usize>, f64),
    /// Every reachable state was expanded: no goal can be reached.
    NoPath,
    /// `expanded` said stop.
    Stopped,
}

/// `astar`, calling `expanded` after every expansion (a planner counts them into rounds for its
/// observer, `executor::Rounds`); the search stops when it returns false.
pub fn astar_observed(
    n: usize,
    start: usize,
    mut successors: impl FnMut(usize, &mut Vec<(usize, f64)>),
    heuristic: impl Fn(usize) -> f64,
    success: impl Fn(usize) -> bool,
    mut expanded: impl FnMut() -> bool,
) -> Searched {
    assert!(
        n < u32::MAX as usize,
        "state space too large for u32 parents"
    );
    // Zero means "not reached" in all three arrays, so that they are allocated zeroed (calloc):
    // the pages of the states a search never reaches (97 % of the 3D lattice's) are never
    // written or even mapped. g is kept as its bits xor those of +inf, the parent plus 1.
    const INF: u64 = f64::INFINITY.to_bits();
    let mut g = vec![0u64; n];
    let mut parent = vec![0u32; n];
    let mut closed = vec![false; n];
    let cost_of = |bits: u64| f64::from_bits(bits ^ INF);
    let mut open = OpenList::new();
    let mut out = Vec::with_capacity(16);
    g[start] = 0f64.to_bits() ^ INF;
    open.push(Entry {
        f: heuristic(start),
        g: 0.0,
        state: start,
    });
    while let Some(Entry { g: gs, state, .. }) = open.pop() {
        if closed[state] {
            continue;
        }
        closed[state] = true;
        if success(state) {
            let mut path = vec![state];
            let mut s = state;
            while parent[s] != 0 {
                s = parent[s] as usize - 1;
                path.push(s);
            }
            path.reverse();
            return Searched::Found(path, gs);
        }
        if !expanded() {
            return Searched::Stopped;
        }
        out.clear();
        successors(state, &mut out);
        for &(next, cost) in &out {
            let candidate = gs + cost;
            if !closed[next] && candidate < cost_of(g[next]) {
                g[next] = candidate.to_bits() ^ INF;
                parent[next] = state as u32 + 1;
                open.push(Entry {
                    f: candidate + heuristic(next),
                    g: candidate,
                    state: next,
                });
            }
        }
    }
    Searched::NoPath
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grid_shortest_path_with_a_wall() {
        // 5 x 5 4-connected grid, wall at x = 2 for y < 4: the path goes round through (2, 4)
        let w = 5;
        let blocked = |x: usize, y: usize| x == 2 && y < 4;
        let (path, cost) = astar(
            w * w,
            0,
            |s, out| {
                let (x, y) = (s % w, s / w);
                let mut push = |nx: usize, ny: usize| {
                    if !blocked(nx, ny) {
                        out.push((ny * w + nx, 1.0))
                    }
                };
                if x + 1 < w {
                    push(x + 1, y)
                }
                if x > 0 {
                    push(x - 1, y)
                }
                if y + 1 < w {
                    push(x, y + 1)
                }
                if y > 0 {
                    push(x, y - 1)
                }
            },
            |s| ((4 - s % w) + (s / w)) as f64,
            |s| s == 4,
        )
        .unwrap();
        assert_eq!(cost, 12.0);
        assert!(path.contains(&(4 * w + 2)));
    }

    #[test]
    fn a_stopped_search_says_so_rather_than_no_path() {
        // a chain 0 -> 1 -> ... -> 9: stopped after 3 expansions, exhausted without a goal
        let chain = |s: usize, out: &mut Vec<(usize, f64)>| {
            if s < 9 {
                out.push((s + 1, 1.0))
            }
        };
        let mut expansions = 0;
        let stopped = astar_observed(
            10,
            0,
            chain,
            |_| 0.0,
            |s| s == 9,
            || {
                expansions += 1;
                expansions < 3
            },
        );
        assert_eq!((stopped, expansions), (Searched::Stopped, 3));
        assert_eq!(
            astar_observed(10, 0, chain, |_| 0.0, |_| false, || true),
            Searched::NoPath
        );
        assert_eq!(
            astar_observed(10, 0, chain, |_| 0.0, |s| s == 9, || true),
            Searched::Found((0..10).collect(), 9.0)
        );
    }

    #[test]
    fn unreachable_goal_is_none() {
        assert!(
            astar(
                3,
                0,
                |s, out| if s == 0 {
                    out.push((1, 1.0))
                },
                |_| 0.0,
                |s| s == 2
            )
            .is_none()
        );
    }
}
