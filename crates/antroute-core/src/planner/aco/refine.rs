//! Local improvement of the colony's route: the exact search in a corridor around it, repeated,
//! over any state space that can be narrowed to a corridor (`space::Refinable`).

use crate::executor::team::Team;
use crate::space::Refinable;
use std::sync::atomic::{AtomicUsize, Ordering};

/// `refine` of each of `routes`, in order: on this thread, or shared out among `team`'s threads
/// (each takes the next route not yet taken). A route's improvement is a function of the route
/// alone (`settled` only saves rounds that would find again what they found before), so the
/// results are the same on any number of threads.
pub(super) fn refine_each<S: Refinable + Sync>(
    space: &S,
    mut routes: Vec<Vec<usize>>,
    team: Option<&Team>,
    give_up: &(dyn Fn() -> bool + Sync),
) -> Vec<Vec<usize>> {
    let Some(team) = team.filter(|_| routes.len() > 1) else {
        let mut settled = Vec::new();
        for route in &mut routes {
            refine(space, route, &mut settled, give_up);
        }
        return routes;
    };
    struct Shared<'a, S> {
        space: &'a S,
        routes: &'a [Vec<usize>],
        next: AtomicUsize,
        give_up: &'a (dyn Fn() -> bool + Sync),
    }
    /// A thread's improved routes, by index, and the rounds it settled.
    #[derive(Default)]
    struct Own {
        improved: Vec<(usize, Vec<usize>)>,
        settled: Vec<(Vec<usize>, u64)>,
    }
    let shared = Shared {
        space,
        routes: &routes,
        next: AtomicUsize::new(0),
        give_up,
    };
    let mut own: Vec<Own> = (0..=team.helpers()).map(|_| Own::default()).collect();
    team.run(&shared, &mut own, |shared, own, _| {
        loop {
            let i = shared.next.fetch_add(1, Ordering::Relaxed);
            let Some(route) = shared.routes.get(i) else {
                break;
            };
            let mut route = route.clone();
            refine(shared.space, &mut route, &mut own.settled, shared.give_up);
            own.improved.push((i, route));
        }
    });
    let mut improved: Vec<(usize, Vec<usize>)> = own.into_iter().flat_map(|o| o.improved).collect();
    improved.sort_unstable_by_key(|&(i, _)| i);
    improved.into_iter().map(|(_, r)| r).collect()
}

/// Local improvement: the shortest constrained lattice route inside a corridor of 2 cells
/// around the route, repeated while it shortens. The route itself lies in its corridor, so the
/// result is never longer. `settled` lists the (route, length) pairs whose round found nothing
/// shorter: a round is a function of them, so one that comes again ends the improvement at once
/// (the candidates of a plan often end on the same route, and each confirmed it again).
/// When `give_up` says so (the time limit passed, a stop), it ends with the shortest route found
/// until then.
pub(super) fn refine<S: Refinable>(
    space: &S,
    route: &mut Vec<usize>,
    settled: &mut Vec<(Vec<usize>, u64)>,
    give_up: &dyn Fn() -> bool,
) {
    const CORRIDOR_CELLS: f64 = 2.0;
    const MAX_ROUNDS: usize = 20;
    let mut length = space.route_length(route);
    for _ in 0..MAX_ROUNDS {
        if give_up() {
            return;
        }
        if settled
            .iter()
            .any(|(r, l)| *l == length.to_bits() && r == route)
        {
            break;
        }
        match space.shortest_near(route, CORRIDOR_CELLS, give_up) {
            Some((better, l)) if l < length - 1e-9 => {
                *route = better;
                length = l;
            }
            // stopped: nothing is settled
            None if give_up() => return,
            _ => {
                settled.push((route.clone(), length.to_bits()));
                break;
            }
        }
    }
}
