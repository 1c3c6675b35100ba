//! The grid search problem both `benches/grid_astar.rs` and `examples/raster_astar.rs` time:
//! antroute's A* and the `pathfinding` crate's on the same 8-connected grid, with the same
//! successor and heuristic closures.

use antroute_core::World;
use antroute_core::search::astar;

/// The grid search problem: successors of a cell on the 8-connected grid (radar areas and zones
/// excluded) with move lengths, and the octile heuristic, in integer milli-cells so that
/// `pathfinding` (which needs `Ord` costs) solves the identical problem.
pub struct Problem<'w> {
    pub world: &'w World,
    pub start: usize,
    pub target: usize,
}

impl Problem<'_> {
    fn successors(&self, cell: usize, out: &mut Vec<(usize, u64)>) {
        let grid = self.world.grid8();
        let mask = grid.allowed(cell, true);
        for k in 0..8u8 {
            if mask & (1 << k) != 0 {
                out.push((grid.step(cell, k), if k % 2 == 0 { 1000 } else { 1414 }));
            }
        }
    }

    fn heuristic(&self, cell: usize) -> u64 {
        let grid = self.world.grid8();
        let (a, b) = (grid.point(cell), grid.point(self.target));
        let (dx, dy) = ((a.x - b.x).abs(), (a.y - b.y).abs());
        (1000.0 * dx.max(dy) + 414.0 * dx.min(dy)) as u64
    }

    pub fn ours(&self) -> u64 {
        let n = self.world.grid8().cell_count();
        let mut buf = Vec::new();
        let (_, cost) = astar(
            n,
            self.start,
            |c, out| {
                buf.clear();
                self.successors(c, &mut buf);
                out.extend(buf.iter().map(|&(s, w)| (s, w as f64)));
            },
            |c| self.heuristic(c) as f64,
            |c| c == self.target,
        )
        .unwrap();
        cost as u64
    }

    pub fn theirs(&self) -> u64 {
        let (_, cost) = pathfinding::directed::astar::astar(
            &self.start,
            |&c| {
                let mut out = Vec::with_capacity(8);
                self.successors(c, &mut out);
                out
            },
            |&c| self.heuristic(c),
            |&c| c == self.target,
        )
        .unwrap();
        cost
    }
}
