//! Local improvement of the colony's route: the exact search in a corridor around it, repeated.

use crate::planner::lattice;
use crate::world::World;

/// Local improvement: the shortest constrained lattice route inside a corridor of 2 cells
/// around the route, repeated while it shortens. The route itself lies in its corridor, so the
/// result is never longer. `settled` lists the (route, length) pairs whose round found nothing
/// shorter: a round is a function of them, so one that comes again ends the improvement at once
/// (the candidates of a plan often end on the same route, and each confirmed it again).
pub(super) fn refine(world: &World, route: &mut Vec<usize>, settled: &mut Vec<(Vec<usize>, u64)>) {
    const CORRIDOR_CELLS: f64 = 2.0;
    const MAX_ROUNDS: usize = 20;
    let lattice = &world.lattice;
    let mut length: f64 = route
        .windows(2)
        .map(|w| lattice.point(w[0]).dist(lattice.point(w[1])))
        .sum();
    for _ in 0..MAX_ROUNDS {
        if settled
            .iter()
            .any(|(r, l)| *l == length.to_bits() && r == route)
        {
            break;
        }
        let corridor = lattice::corridor(world, route, CORRIDOR_CELLS);
        match lattice::shortest_route(world, Some(&corridor)) {
            Some((better, l)) if l < length - 1e-9 => {
                *route = better;
                length = l;
            }
            _ => {
                settled.push((route.clone(), length.to_bits()));
                break;
            }
        }
    }
}
