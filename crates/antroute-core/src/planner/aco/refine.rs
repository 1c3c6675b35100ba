//! Local improvement of the colony's route: the exact search in a corridor around it, repeated,
//! over any state space that can be narrowed to a corridor (`space::Refinable`).

use crate::space::Refinable;

/// Local improvement: the shortest constrained lattice route inside a corridor of 2 cells
/// around the route, repeated while it shortens. The route itself lies in its corridor, so the
/// result is never longer. `settled` lists the (route, length) pairs whose round found nothing
/// shorter: a round is a function of them, so one that comes again ends the improvement at once
/// (the candidates of a plan often end on the same route, and each confirmed it again).
pub(super) fn refine<S: Refinable>(
    space: &S,
    route: &mut Vec<usize>,
    settled: &mut Vec<(Vec<usize>, u64)>,
) {
    const CORRIDOR_CELLS: f64 = 2.0;
    const MAX_ROUNDS: usize = 20;
    let mut length = space.route_length(route);
    for _ in 0..MAX_ROUNDS {
        if settled
            .iter()
            .any(|(r, l)| *l == length.to_bits() && r == route)
        {
            break;
        }
        match space.shortest_near(route, CORRIDOR_CELLS) {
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
