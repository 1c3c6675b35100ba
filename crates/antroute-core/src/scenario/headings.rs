//! The lattice directions a UAV may fly (its `headings`, 8 or 16) and which of them its first move
//! may take: part of the scenario's data, so that validation can use them and the motion model
//! (`motion`, above the scenario) builds on them.

use super::UavSpec;
use crate::geom;

/// Directions of the 8-heading lattice, counter-clockwise from east.
pub const DIRS_8: [(i32, i32); 8] = [
    (1, 0),
    (1, 1),
    (0, 1),
    (-1, 1),
    (-1, 0),
    (-1, -1),
    (0, -1),
    (1, -1),
];

/// Directions of the 16-heading lattice (the 5 x 5 neighbourhood), counter-clockwise from east.
pub const DIRS_16: [(i32, i32); 16] = [
    (1, 0),
    (2, 1),
    (1, 1),
    (1, 2),
    (0, 1),
    (-1, 2),
    (-1, 1),
    (-2, 1),
    (-1, 0),
    (-2, -1),
    (-1, -1),
    (-1, -2),
    (0, -1),
    (1, -2),
    (1, -1),
    (2, -1),
];

/// The smallest angle between two 16-lattice directions, between (2, 1) and (1, 1): 18.43 deg.
pub const MIN_TURN_16_DEG: f64 = 18.434_948_822_922_01;

/// The lattice directions of `headings` (8 or 16).
pub fn directions(headings: u32) -> &'static [(i32, i32)] {
    if headings == 8 { &DIRS_8 } else { &DIRS_16 }
}

/// The heading of a lattice direction, deg counter-clockwise from east.
pub(crate) fn dir_heading(d: (i32, i32)) -> f64 {
    geom::heading_deg(f64::from(d.0), f64::from(d.1))
}

/// Indices of the directions the first move may take: within the turn limit of a given start
/// heading, inside a given range, or any direction.
pub fn start_directions(uav: &UavSpec) -> Vec<u8> {
    let dirs = directions(uav.headings);
    (0..dirs.len() as u8)
        .filter(|&k| uav.start_heading_allowed(dir_heading(dirs[k as usize])))
        .collect()
}
