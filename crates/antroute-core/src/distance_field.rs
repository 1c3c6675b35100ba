//! Searches over the lattice that the world keeps the answers of: the obstacle-aware distance
//! from every cell to the target (the reachability proof over (cell, heading) states is
//! `Lattice::reachable_within`). Both are the set-up services every lattice shares
//! (`space::moves`). Below the world, above the motion model.

use crate::motion::{Lattice, LatticeMoves};
use crate::space::moves::distance_field;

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
    distance_field(&LatticeMoves::new(lattice, true), target, give_up)
}
