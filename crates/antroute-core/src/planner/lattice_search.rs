//! Exact search on the lattice motion model: the state is (cell, heading), a move obeys the same
//! turn limit and swept-segment radar and no-fly checks as the ant colony. The `optimal` planner
//! (`planner::optimal`) runs it: no lattice route that obeys the constraints is shorter than what
//! it returns, and `no_path` from it proves that none exists.

use crate::executor::Waypoints;
use crate::geom::Point;
use crate::motion::Lattice;
use crate::search::Searched;
use crate::space::{Refinable, StateSpace, cheapest_route};
use crate::world::World;
use std::borrow::Cow;

impl Waypoints for crate::motion::Lattice {
    fn waypoint(&self, cell: usize) -> Point {
        self.point(cell)
    }
}

/// The shortest constrained lattice route from the start to the target, as cell indices, with its
/// length in cells. `corridor`, when given, lists the cells the route may use (the start and
/// target among them); the search then runs over those cells' states only.
pub fn shortest_route(world: &World, corridor: Option<&[usize]>) -> Option<(Vec<usize>, f64)> {
    match shortest_route_observed(world, corridor, || true) {
        Searched::Found(cells, length) => Some((cells, length)),
        Searched::NoPath | Searched::Stopped => None,
    }
}

/// The (cell, heading) lattice of a world as a state space: state `i * d + k` is the `i`-th
/// searched cell entered along direction `k` (of `d`). The searched cells are all the map's, or
/// a corridor's, so that a search's arrays are as small as the corridor.
pub struct LatticeSpace<'a> {
    lattice: &'a Lattice,
    start: usize,
    target: usize,
    /// Headings per cell.
    d: usize,
    /// For each map cell, its searched index (`OUTSIDE` when not searched); `None`: all cells,
    /// numbered as on the map.
    local_of: Option<Vec<u32>>,
    /// The searched cells, in searched order; `None`: all cells.
    cells_of: Option<Cow<'a, [usize]>>,
    /// The straight-line distance to the target of every searched cell, found once per cell
    /// rather than once per state pushed.
    to_target: Vec<f64>,
}

const OUTSIDE: u32 = u32::MAX;

impl<'a> LatticeSpace<'a> {
    /// The lattice of `world` from its start to its target, over all cells or over the cells of
    /// `corridor` only; `None` when the corridor leaves out the start or the target.
    pub fn new(world: &'a World, corridor: Option<Cow<'a, [usize]>>) -> Option<Self> {
        let lattice = &world.lattice;
        let (start, target) = (world.start_index(), world.target_index());
        let local_of = corridor.as_deref().map(|list| {
            let mut local = vec![OUTSIDE; lattice.cell_count()];
            for (i, &c) in list.iter().enumerate() {
                local[c] = i as u32;
            }
            local
        });
        let mut space = LatticeSpace {
            lattice,
            start,
            target,
            d: lattice.dirs.len(),
            local_of,
            cells_of: corridor,
            to_target: Vec::new(),
        };
        if space.local(start).is_none() || space.local(target).is_none() {
            return None;
        }
        let target_pt = lattice.point(target);
        let n_cells = space
            .cells_of
            .as_deref()
            .map_or(lattice.cell_count(), <[usize]>::len);
        space.to_target = (0..n_cells)
            .map(|i| lattice.point(space.global(i)).dist(target_pt))
            .collect();
        Some(space)
    }

    /// The searched index of map cell `cell`, if it is searched.
    #[inline]
    fn local(&self, cell: usize) -> Option<usize> {
        match &self.local_of {
            Some(l) => (l[cell] != OUTSIDE).then_some(l[cell] as usize),
            None => Some(cell),
        }
    }

    /// The map cell of searched index `i`.
    #[inline]
    fn global(&self, i: usize) -> usize {
        self.cells_of.as_deref().map_or(i, |c| c[i])
    }

    /// The map cell of a state.
    #[inline]
    pub fn cell(&self, state: usize) -> usize {
        self.global(state / self.d)
    }

    /// Pushes the states one move from `cell` reaches after a move along `prev`.
    #[inline]
    fn moves(&self, cell: usize, prev: Option<u8>, out: &mut Vec<(usize, f64)>) {
        let lattice = self.lattice;
        let mask = lattice.allowed(cell, true);
        for &k in lattice.next_dirs(prev) {
            if mask & (1 << k) != 0
                && let Some(next) = self.local(lattice.step(cell, k))
            {
                out.push((next * self.d + k as usize, lattice.dir_len[k as usize]));
            }
        }
    }

    /// The map cells of a route through `states`, the start first, and its length in cells.
    pub fn route(&self, states: &[usize]) -> (Vec<usize>, f64) {
        let cells = std::iter::once(self.start)
            .chain(states.iter().map(|&s| self.cell(s)))
            .collect();
        let length = states
            .iter()
            .map(|s| self.lattice.dir_len[s % self.d])
            .sum();
        (cells, length)
    }
}

impl StateSpace for LatticeSpace<'_> {
    fn state_count(&self) -> usize {
        self.to_target.len() * self.d
    }

    fn start_states(&self, out: &mut Vec<(usize, f64)>) {
        self.moves(self.start, None, out)
    }

    #[inline]
    fn successors(&self, state: usize, out: &mut Vec<(usize, f64)>) {
        self.moves(self.cell(state), Some((state % self.d) as u8), out)
    }

    // admissible: a move is never shorter than the straight line it covers
    #[inline]
    fn lower_bound(&self, state: usize) -> f64 {
        self.to_target[state / self.d]
    }

    fn start_lower_bound(&self) -> f64 {
        self.lattice
            .point(self.start)
            .dist(self.lattice.point(self.target))
    }

    #[inline]
    fn is_goal(&self, state: usize) -> bool {
        self.cell(state) == self.target
    }

    fn start_waypoint(&self) -> Point {
        self.lattice.point(self.start)
    }

    fn waypoint(&self, state: usize) -> Point {
        self.lattice.point(self.cell(state))
    }
}

/// The lattice of a world, narrowed to corridors of cells around a route of cells, for the
/// local improvement.
impl Refinable for World {
    type Narrow<'a> = LatticeSpace<'a>;

    fn route_length(&self, route: &[usize]) -> f64 {
        route
            .windows(2)
            .map(|w| self.lattice.point(w[0]).dist(self.lattice.point(w[1])))
            .sum()
    }

    fn around(&self, route: &[usize], radius: f64) -> Option<LatticeSpace<'_>> {
        LatticeSpace::new(self, Some(Cow::Owned(self.lattice.corridor(route, radius))))
    }

    fn route_of(narrow: &LatticeSpace<'_>, states: &[usize]) -> (Vec<usize>, f64) {
        narrow.route(states)
    }
}

/// `shortest_route`, calling `expanded` after every expansion and stopping when it says false;
/// `Found` holds the route's cells and its length.
pub fn shortest_route_observed(
    world: &World,
    corridor: Option<&[usize]>,
    expanded: impl FnMut() -> bool,
) -> Searched {
    let Some(space) = LatticeSpace::new(world, corridor.map(Cow::Borrowed)) else {
        return Searched::NoPath;
    };
    match cheapest_route(&space, expanded) {
        Searched::Found(states, _) => {
            let (cells, length) = space.route(&states);
            Searched::Found(cells, length)
        }
        other => other,
    }
}
