//! Heading-free grid baselines on the 8-connected grid: classic A* (as the paper's Figure 15
//! comparison uses) and any-angle Theta* (Nash et al., 2007). Both keep out of radar areas and
//! no-fly zones with the same exact segment checks; neither knows the turn limit, so their results
//! report the turn violations they make.

use crate::geom::Point;
use crate::planner::search::{MinScored as Open, astar};
use crate::planner::{Guarantee, Outcome};
use crate::world::World;
use std::collections::BinaryHeap;

fn outcome(world: &World, cells: Option<Vec<usize>>) -> Outcome {
    let grid = world.grid8();
    Outcome {
        route: cells.map(|c| c.iter().map(|&i| grid.point(i)).collect::<Vec<Point>>()),
        guarantee: Guarantee::ClearOfThreats,
        parameters: serde_json::json!({}),
        colony: None,
        pheromone: None,
    }
}

/// Octile distance: the exact 8-connected distance on an open grid, so admissible.
fn octile(a: Point, b: Point) -> f64 {
    let (dx, dy) = ((a.x - b.x).abs(), (a.y - b.y).abs());
    dx.max(dy) + (std::f64::consts::SQRT_2 - 1.0) * dx.min(dy)
}

/// Classic 8-connected A*.
pub fn plan_astar(world: &World) -> Outcome {
    let grid = world.grid8();
    let (start, target) = (world.start_index(), world.target_index());
    let target_pt = grid.point(target);
    let found = astar(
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
    );
    outcome(world, found.map(|(cells, _)| cells))
}

/// Theta*: A* on the 8-connected grid whose nodes may take their grandparent as parent when the
/// straight segment between them is clear, giving any-angle routes.
pub fn plan_theta_star(world: &World) -> Outcome {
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
            return outcome(world, Some(cells));
        }
        closed[s] = true;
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
    outcome(world, None)
}
