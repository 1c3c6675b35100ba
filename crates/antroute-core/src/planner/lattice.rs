//! Exact search on the lattice motion model: the state is (cell, heading), a move obeys the same
//! turn limit and swept-segment radar and no-fly checks as the ant colony. `optimal` is the
//! certificate: no lattice route that obeys the constraints is shorter than what it returns, and
//! `no_path` from it proves that none exists.

use crate::error::Result;
use crate::executor::{Observer, Rounds, Waypoints};
use crate::geom::Point;
use crate::planner::search::{Searched, astar_observed};
use crate::planner::{
    Configured, EXPANSIONS_PER_ROUND, Guarantee, Outcome, Planner, no_parameters,
};
use crate::world::World;
use std::time::Instant;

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

/// `shortest_route`, calling `expanded` after every expansion and stopping when it says false;
/// `Found` holds the route's cells and its length.
pub fn shortest_route_observed(
    world: &World,
    corridor: Option<&[usize]>,
    expanded: impl FnMut() -> bool,
) -> Searched {
    let lattice = &world.lattice;
    let d = lattice.dirs.len();
    let (start, target) = (world.start_index(), world.target_index());
    // Searched cells are numbered 0..n: all cells, or the corridor's, so that the search's arrays
    // are as small as the corridor.
    const OUTSIDE: u32 = u32::MAX;
    let (local_of, cells_of): (Option<Vec<u32>>, Option<&[usize]>) = match corridor {
        Some(list) => {
            let mut local = vec![OUTSIDE; lattice.cell_count()];
            for (i, &c) in list.iter().enumerate() {
                local[c] = i as u32;
            }
            (Some(local), Some(list))
        }
        None => (None, None),
    };
    let local = |cell: usize| -> Option<usize> {
        match &local_of {
            Some(l) => (l[cell] != OUTSIDE).then_some(l[cell] as usize),
            None => Some(cell),
        }
    };
    let global = |i: usize| -> usize { cells_of.map_or(i, |c| c[i]) };
    let n_cells = cells_of.map_or(lattice.cell_count(), <[usize]>::len);
    if local(start).is_none() || local(target).is_none() {
        return Searched::NoPath;
    }
    let virtual_start = n_cells * d;
    let target_pt = lattice.point(target);
    // the straight-line distance to the target of every searched cell, found once per cell
    // rather than once per state pushed
    let to_target: Vec<f64> = (0..n_cells)
        .map(|i| lattice.point(global(i)).dist(target_pt))
        .collect();
    let searched = astar_observed(
        virtual_start + 1,
        virtual_start,
        |s, out| {
            let (cell, prev) = if s == virtual_start {
                (start, None)
            } else {
                (global(s / d), Some((s % d) as u8))
            };
            let mask = lattice.allowed(cell, true);
            for &k in lattice.next_dirs(prev) {
                if mask & (1 << k) != 0
                    && let Some(next) = local(lattice.step(cell, k))
                {
                    out.push((next * d + k as usize, lattice.dir_len[k as usize]));
                }
            }
        },
        // admissible: a move is never shorter than the straight line it covers
        |s| {
            if s == virtual_start {
                lattice.point(start).dist(target_pt)
            } else {
                to_target[s / d]
            }
        },
        |s| s != virtual_start && global(s / d) == target,
        expanded,
    );
    let Searched::Found(states, _) = searched else {
        return searched;
    };
    let cells: Vec<usize> = std::iter::once(start)
        .chain(states[1..].iter().map(|s| global(s / d)))
        .collect();
    let length = states[1..].iter().map(|s| lattice.dir_len[s % d]).sum();
    Searched::Found(cells, length)
}

/// The `optimal` planner: A* over all (cell, heading) states, the certificate of the others.
pub struct Optimal;

impl Planner for Optimal {
    fn name(&self) -> &'static str {
        "optimal"
    }

    fn summary(&self) -> &'static str {
        "the proven shortest lattice route under every constraint (A* over (cell, heading))"
    }

    fn seeded(&self) -> bool {
        false
    }

    fn configure(&self, parameters: &serde_json::Value) -> Result<Box<dyn Configured>> {
        no_parameters(parameters)?;
        Ok(Box::new(Optimal))
    }
}

impl Configured for Optimal {
    fn parameters(&self) -> serde_json::Value {
        serde_json::json!({})
    }

    fn guarantee(&self) -> Guarantee {
        Guarantee::Feasible
    }

    /// Cost (f64), parent (u32), closed (bool) per state, the open list, and the distance to
    /// the target per cell.
    fn estimated_bytes(&self, world: &World) -> u64 {
        let cells = world.lattice.cell_count() as u64;
        let states = cells * world.lattice.dirs.len() as u64;
        states * 13 + states * 8 + cells * 8
    }

    fn rounds(&self) -> usize {
        0
    }

    fn plan(
        &self,
        world: &World,
        _seed: u64,
        observer: &mut dyn Observer,
        _started: Instant,
    ) -> Result<Outcome> {
        let mut rounds = Rounds::new(observer, EXPANSIONS_PER_ROUND);
        let route = match shortest_route_observed(world, None, || rounds.tick(|| None)) {
            Searched::Found(cells, _) => {
                Some(cells.iter().map(|&c| world.lattice.point(c)).collect())
            }
            Searched::NoPath | Searched::Stopped => None,
        };
        Ok(Outcome::of_route(
            route,
            serde_json::json!({}),
            rounds.termination(),
        ))
    }
}

/// Cells within `radius` cells of any cell of `route`, in increasing order: the corridor a local
/// improvement searches.
pub fn corridor(world: &World, route: &[usize], radius: f64) -> Vec<usize> {
    let lattice = &world.lattice;
    let r = radius.ceil() as i64;
    let r2 = radius * radius;
    let mut cells = Vec::with_capacity(route.len() * (2 * r as usize + 1).pow(2));
    for &c in route {
        let (cx, cy) = ((c % lattice.cols) as i64, (c / lattice.cols) as i64);
        for dy in -r..=r {
            for dx in -r..=r {
                let (x, y) = (cx + dx, cy + dy);
                if x >= 0
                    && y >= 0
                    && (x as usize) < lattice.cols
                    && (y as usize) < lattice.rows
                    && ((dx * dx + dy * dy) as f64) <= r2
                {
                    cells.push(y as usize * lattice.cols + x as usize);
                }
            }
        }
    }
    cells.sort_unstable();
    cells.dedup();
    cells
}
