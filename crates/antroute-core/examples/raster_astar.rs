//! antroute's A* against the `pathfinding` crate's on obstacle rasters of 1024 x 1024 and
//! 4096 x 4096 (`generate --raster` maps: random blocks, rooms, and a maze at 1024), the same
//! closures for both (`benches/common/grid_problem.rs`), the median of five runs each, taking
//! turns; then the `astar` planner itself on the same world (its search, the route's assembly
//! and the checker). Both searches must find the same cost. Prints the world's set-up (the move
//! marks from every blocked cell) apart. `cargo run --release --example raster_astar`.

#[path = "../benches/common/grid_problem.rs"]
mod grid_problem;

use antroute_core::World;
use antroute_core::executor::NoObserver;
use antroute_core::generate::{RasterKind, generate_raster};
use antroute_core::planner;
use grid_problem::Problem;
use std::time::Instant;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn ms(started: Instant) -> f64 {
    started.elapsed().as_secs_f64() * 1e3
}

fn main() {
    let maps = [
        (1024, RasterKind::Blocks),
        (1024, RasterKind::Rooms),
        (1024, RasterKind::Maze),
        (4096, RasterKind::Blocks),
        (4096, RasterKind::Rooms),
    ];
    for (size, kind) in maps {
        let started = Instant::now();
        let world = World::new(generate_raster(size, kind, 1, "r.map").unwrap());
        world.grid8();
        let setup = ms(started);
        let p = Problem {
            world: &world,
            start: world.start_index(),
            target: world.target_index(),
        };
        let cost = p.ours();
        assert_eq!(cost, p.theirs(), "both searches must find the optimum");
        let (mut ours, mut theirs, mut planned) = (vec![], vec![], vec![]);
        for _ in 0..5 {
            let t = Instant::now();
            std::hint::black_box(p.ours());
            ours.push(ms(t));
            let t = Instant::now();
            std::hint::black_box(p.theirs());
            theirs.push(ms(t));
            let t = Instant::now();
            let r =
                planner::plan(&world, "astar", &serde_json::json!({}), 1, &mut NoObserver).unwrap();
            planned.push(ms(t));
            assert!(r.feasible, "astar found no route");
        }
        let (ours, theirs) = (median(ours), median(theirs));
        println!(
            "{} {size}^2 ({} blocked, route {:.3} cells): set-up {setup:.0} ms; A* {ours:.1} ms, \
             pathfinding {theirs:.1} ms, ratio {:.2}; astar planner {:.1} ms",
            kind.name(),
            world.scenario().obstacle_bitmap().map_or(0, |b| b.count()),
            cost as f64 / 1000.0,
            ours / theirs,
            median(planned),
        );
    }
}
