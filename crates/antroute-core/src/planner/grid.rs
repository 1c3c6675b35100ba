//! Heading-free grid baselines on the 8-connected grid: classic A* (as the paper's Figure 15
//! comparison uses) and any-angle Theta* (Nash et al., 2007). Both keep out of radar areas and
//! no-fly zones with the same exact segment checks; neither knows the turn limit, so their results
//! report the turn violations they make.

use crate::error::Result;
use crate::executor::{Observer, Rounds};
use crate::geom::Point;
use crate::planner::time_limit::{PlansUntil, TimeLimit, Timed};
use crate::planner::{Configured, EXPANSIONS_PER_ROUND, Guarantee, Outcome, Planner};
use crate::search::{MinScored as Open, Searched, astar_observed};
use crate::world::World;
use std::collections::BinaryHeap;
use std::time::Instant;

/// Classic 8-connected A* as a planner (`astar`).
pub struct Astar;

/// Theta* as a planner (`theta-star`).
pub struct ThetaStar;

macro_rules! grid_planner {
    ($planner:ident, $name:literal, $summary:literal, $run:ident) => {
        impl Planner for $planner {
            fn name(&self) -> &'static str {
                $name
            }

            fn summary(&self) -> &'static str {
                $summary
            }

            fn seeded(&self) -> bool {
                false
            }

            fn configure(&self, parameters: &serde_json::Value) -> Result<Box<dyn Configured>> {
                let limit = TimeLimit::from_json(parameters)?;
                Ok(Box::new(Timed {
                    inner: $planner,
                    limit,
                }))
            }
        }

        impl Configured for $planner {
            fn parameters(&self) -> serde_json::Value {
                serde_json::json!({})
            }

            fn guarantee(&self) -> Guarantee {
                Guarantee::ClearOfThreats
            }

            /// Cost, parent, closed flag and open-list entries per cell.
            fn estimated_bytes(&self, world: &World) -> u64 {
                world.lattice.cell_count() as u64 * 8 * (13 + 8)
            }

            fn rounds(&self) -> usize {
                0
            }

            /// Without a time limit (the configured planner's is `Timed`'s).
            fn plan(
                &self,
                world: &World,
                seed: u64,
                observer: &mut dyn Observer,
                _started: Instant,
            ) -> Result<Outcome> {
                self.plan_until(world, seed, observer, None)
            }
        }

        impl PlansUntil for $planner {
            fn plan_until(
                &self,
                world: &World,
                _seed: u64,
                observer: &mut dyn Observer,
                deadline: Option<Instant>,
            ) -> Result<Outcome> {
                let mut rounds = Rounds::until(observer, EXPANSIONS_PER_ROUND, deadline);
                let cells = $run(world, &mut || rounds.tick(|| None));
                let grid = world.grid8();
                let route = cells.map(|c| c.iter().map(|&i| grid.point(i)).collect::<Vec<Point>>());
                Ok(Outcome::of_route(
                    route,
                    serde_json::json!({}),
                    rounds.termination(),
                ))
            }
        }
    };
}

grid_planner!(
    Astar,
    "astar",
    "classic 8-connected A* (no turn limit), as in the paper's Figure 15",
    astar_cells
);
grid_planner!(
    ThetaStar,
    "theta-star",
    "any-angle Theta* on the 8-connected grid (no turn limit)",
    theta_star_cells
);

/// Octile distance: the exact 8-connected distance on an open grid, so admissible.
fn octile(a: Point, b: Point) -> f64 {
    let (dx, dy) = ((a.x - b.x).abs(), (a.y - b.y).abs());
    dx.max(dy) + (std::f64::consts::SQRT_2 - 1.0) * dx.min(dy)
}

/// Classic 8-connected A*: the route's cells, None when there is none or `expanded` said stop.
fn astar_cells(world: &World, expanded: &mut dyn FnMut() -> bool) -> Option<Vec<usize>> {
    let grid = world.grid8();
    let (start, target) = (world.start_index(), world.target_index());
    let target_pt = grid.point(target);
    let found = astar_observed(
        grid.cell_count(),
        start,
        |cell, out| {
            let mask = grid.allowed(cell, true);
            for k in 0..8u8 {
                if mask & (1 << k) != 0 {
                    out.push((grid.step(cell, k), grid.dir_len[k as usize]));
                }
            }
        },
        |cell| octile(grid.point(cell), target_pt),
        |cell| cell == target,
        expanded,
    );
    match found {
        Searched::Found(cells, _) => Some(cells),
        Searched::NoPath | Searched::Stopped => None,
    }
}

/// Theta*: A* on the 8-connected grid whose nodes may take their grandparent as parent when the
/// straight segment between them is clear, giving any-angle routes: the route's cells, None when
/// there is none or `expanded` said stop.
fn theta_star_cells(world: &World, expanded: &mut dyn FnMut() -> bool) -> Option<Vec<usize>> {
    let grid = world.grid8();
    let n = grid.cell_count();
    let (start, target) = (world.start_index(), world.target_index());
    let target_pt = grid.point(target);
    let mut g = vec![f64::INFINITY; n];
    let mut parent = vec![usize::MAX; n];
    let mut closed = vec![false; n];
    let mut open = BinaryHeap::new();
    g[start] = 0.0;
    parent[start] = start;
    open.push(Open(grid.point(start).dist(target_pt), start));
    while let Some(Open(_, s)) = open.pop() {
        if closed[s] {
            continue;
        }
        if s == target {
            let mut cells = vec![s];
            let mut c = s;
            while parent[c] != c {
                c = parent[c];
                cells.push(c);
            }
            cells.reverse();
            return Some(cells);
        }
        closed[s] = true;
        if !expanded() {
            return None;
        }
        let mask = grid.allowed(s, true);
        for k in 0..8u8 {
            if mask & (1 << k) == 0 {
                continue;
            }
            let next = grid.step(s, k);
            if closed[next] {
                continue;
            }
            let p = parent[s];
            let (pp, np) = (grid.point(p), grid.point(next));
            let (cand, par) = if world.segment_clear(pp, np) {
                (g[p] + pp.dist(np), p)
            } else {
                (g[s] + grid.dir_len[k as usize], s)
            };
            if cand < g[next] {
                g[next] = cand;
                parent[next] = par;
                open.push(Open(cand + np.dist(target_pt), next));
            }
        }
    }
    None
}
