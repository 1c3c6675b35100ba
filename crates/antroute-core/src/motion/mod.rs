//! The lattice motion model: the state is (cell, heading); a move goes to one of the 8 or 16 lattice
//! directions and may turn by at most the UAV's turn limit (the true angle between the two moves).
//! Which moves are possible from each cell (on the map, clear of no-fly zones, clear of radar areas)
//! is decided here once, with the exact swept-segment predicates of `clearance`, for all planners.
//!
//! `lattice` holds the model and its indexing, `marking` decides which moves are clear (and bounds
//! that work beforehand), `zone_index` finds the cells and zone edges near an obstacle that the
//! marking tests, and `reachability` searches the (cell, heading) states.

mod lattice;
mod marking;
mod reachability;
mod zone_index;

pub use crate::scenario::headings::{
    DIRS_8, DIRS_16, MIN_TURN_16_DEG, directions, start_directions,
};
pub use lattice::Lattice;
pub use marking::move_tests;
pub use reachability::LatticeMoves;

#[cfg(test)]
mod tests;
