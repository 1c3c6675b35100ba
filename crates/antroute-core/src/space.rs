//! The state space seam: what a planner walks over (states numbered `0..n`, the moves out of the
//! start, each state's successors with their costs, a lower bound on the cost still to go, the
//! goal, and how a state sequence becomes waypoints), and the exact search over any such space.
//! The (cell, heading) lattice is one implementation (`planner::lattice_search::LatticeSpace`); a space
//! with altitude layers is meant to be another, with no change to the search. The search is
//! generic over the space, so each space gets its own monomorphised copy of the hot loop. The
//! ant colony's side of the seam, what it walks over, is `planner::aco::ColonySpace`, which asks
//! for `Refinable` (its local improvement) beside it.

pub mod moves;

use crate::geom::Point;
use crate::search::{Searched, astar_observed};

/// A space of states `0..state_count()` that a route is a sequence of, after a start point that
/// is not itself a state (the first move out of it chooses the first state).
pub trait StateSpace {
    /// How many states there are; every state index is below it.
    fn state_count(&self) -> usize;

    /// Pushes the states the first move reaches, with that move's cost (non-negative).
    fn start_states(&self, out: &mut Vec<(usize, f64)>);

    /// Pushes the states one move reaches from `state`, with its cost (non-negative).
    fn successors(&self, state: usize, out: &mut Vec<(usize, f64)>);

    /// A lower bound on the cost from `state` to a goal: it must never overestimate.
    fn lower_bound(&self, state: usize) -> f64;

    /// The lower bound from the start point.
    fn start_lower_bound(&self) -> f64;

    /// True if a route may end at `state`.
    fn is_goal(&self, state: usize) -> bool;

    /// The start point, in cell units.
    fn start_waypoint(&self) -> Point;

    /// Where the route is at `state`, in cell units.
    fn waypoint(&self, state: usize) -> Point;

    /// The waypoints of a route through `states`: the start point, then each state's.
    fn waypoints(&self, states: &[usize]) -> Vec<Point> {
        std::iter::once(self.start_waypoint())
            .chain(states.iter().map(|&s| self.waypoint(s)))
            .collect()
    }
}

/// A space whose routes (sequences of ids, start first) a local improvement shortens: it
/// narrows the space to the states near a route, and the exact search over that narrowed space
/// gives a route never longer than one that lies in it.
pub trait Refinable {
    /// The space narrowed to a corridor around a route.
    type Narrow<'a>: StateSpace
    where
        Self: 'a;

    /// The length of a route, as the local improvement compares it.
    fn route_length(&self, route: &[usize]) -> f64;

    /// The space narrowed to within `radius` of `route`; `None` when the start or the goal falls
    /// outside it.
    fn around(&self, route: &[usize], radius: f64) -> Option<Self::Narrow<'_>>;

    /// The route through `states` of a narrowed space, and its length.
    fn route_of(narrow: &Self::Narrow<'_>, states: &[usize]) -> (Vec<usize>, f64);

    /// The shortest route within `radius` of `route`, and its length; None also when `give_up`
    /// (asked every thousand expansions) said to stop.
    fn shortest_near(
        &self,
        route: &[usize],
        radius: f64,
        give_up: &dyn Fn() -> bool,
    ) -> Option<(Vec<usize>, f64)> {
        let narrow = self.around(route, radius)?;
        let mut expansions = 0u32;
        let go_on = || {
            expansions = expansions.wrapping_add(1);
            !expansions.is_multiple_of(1024) || !give_up()
        };
        match cheapest_route(&narrow, go_on) {
            Searched::Found(states, _) => Some(Self::route_of(&narrow, &states)),
            Searched::NoPath | Searched::Stopped => None,
        }
    }
}

/// The cheapest route over `space`, calling `expanded` after every expansion and stopping when it
/// says false. `Found` holds the route's states (without the start point, which is no state) and
/// its cost. A* over the space's states and one more, the start point; ties go to the smaller
/// state index, so the answer is deterministic.
pub fn cheapest_route<S: StateSpace>(space: &S, expanded: impl FnMut() -> bool) -> Searched {
    let start = space.state_count();
    let searched = astar_observed(
        start + 1,
        start,
        |s, out| {
            if s == start {
                space.start_states(out)
            } else {
                space.successors(s, out)
            }
        },
        |s| {
            if s == start {
                space.start_lower_bound()
            } else {
                space.lower_bound(s)
            }
        },
        |s| s != start && space.is_goal(s),
        expanded,
    );
    match searched {
        Searched::Found(mut states, cost) => {
            states.remove(0);
            Searched::Found(states, cost)
        }
        other => other,
    }
}
