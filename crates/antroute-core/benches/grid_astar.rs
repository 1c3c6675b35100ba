//! antroute's A* against the `pathfinding` crate's on the same 8-connected grids, with the same
//! successor and heuristic closures: radar maps and obstacle rasters (`generate --raster`).
//! Both must find the same cost, or the benchmark fails.

#[path = "common/grid_problem.rs"]
mod grid_problem;

use antroute_core::generate::{RasterKind, generate_raster};
use antroute_core::{World, generate};
use criterion::{Criterion, criterion_group, criterion_main};
use grid_problem::Problem;
use std::hint::black_box;

fn compare(c: &mut Criterion) {
    let mut group = c.benchmark_group("grid astar");
    group.sample_size(10);
    let radars = [(256u32, 40usize), (1024, 400)].map(|(size, radars)| {
        let world = World::new(generate::generate(size, (radars, radars), 1).unwrap());
        (format!("{size} x {size}"), world)
    });
    let rasters =
        [(1024u32, RasterKind::Blocks), (4096, RasterKind::Blocks)].map(|(size, kind)| {
            let world = World::new(generate_raster(size, kind, 1, "r.map").unwrap());
            (format!("{} raster {size} x {size}", kind.name()), world)
        });
    for (name, world) in radars.iter().chain(rasters.iter()) {
        world.grid8();
        let p = Problem {
            world,
            start: world.start_index(),
            target: world.target_index(),
        };
        assert_eq!(p.ours(), p.theirs(), "both searches must find the optimum");
        group.bench_function(format!("antroute, {name}"), |b| {
            b.iter(|| black_box(p.ours()))
        });
        group.bench_function(format!("pathfinding, {name}"), |b| {
            b.iter(|| black_box(p.theirs()))
        });
    }
    group.finish();
}

criterion_group!(benches, compare);
criterion_main!(benches);
