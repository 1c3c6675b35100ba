//! Searches over the lattice that the world keeps the answers of: the obstacle-aware distance
//! from every cell to the target (the reachability proof over (cell, heading) states is
//! `Lattice::reachable_within`). Below the world, above the motion model.

use crate::motion::Lattice;
use std::cmp::Ordering;
use std::collections::BinaryHeap;

/// A heap entry popped smallest distance first, ties by the larger cell index first (the order
/// of `planner::search::MinScored`, so that equal distances settle in the same order).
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

/// Distance in cells from every cell to `target` along allowed lattice moves, ignoring the turn
/// limit (Dijkstra backwards from the target): the obstacle-aware distance-to-go of the
/// `geodesic` visibility. Infinite where the target cannot be reached.
pub fn distances_to(lattice: &Lattice, target: usize) -> Vec<f64> {
    distances_within(lattice, target, &|| false).expect("never given up")
}

/// `distances_to`, giving up (None) when `give_up` says so; it is asked every 4096 cells.
pub fn distances_within(
    lattice: &Lattice,
    target: usize,
    give_up: &dyn Fn() -> bool,
) -> Option<Vec<f64>> {
    let mut dist = vec![f64::INFINITY; lattice.cell_count()];
    let mut heap = BinaryHeap::new();
    dist[target] = 0.0;
    heap.push(Nearest(0.0, target));
    let mut settled = 0u32;
    while let Some(Nearest(d, cell)) = heap.pop() {
        if d > dist[cell] {
            continue;
        }
        settled = settled.wrapping_add(1);
        if settled.is_multiple_of(4096) && give_up() {
            return None;
        }
        let (x, y) = ((cell % lattice.cols) as i64, (cell / lattice.cols) as i64);
        for (k, &(dx, dy)) in lattice.dirs.iter().enumerate() {
            let (px, py) = (x - i64::from(dx), y - i64::from(dy));
            if px < 0 || py < 0 || px as usize >= lattice.cols || py as usize >= lattice.rows {
                continue;
            }
            let prev = py as usize * lattice.cols + px as usize;
            if lattice.allowed(prev, true) & (1 << k) == 0 {
                continue;
            }
            let nd = d + lattice.dir_len[k];
            if nd < dist[prev] {
                dist[prev] = nd;
                heap.push(Nearest(nd, prev));
            }
        }
    }
    Some(dist)
}
