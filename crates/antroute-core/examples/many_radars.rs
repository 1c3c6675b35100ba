//! The threat field's cut-off for many radars (issue 33, `threat::near`): on a generated map
//! (default 1024 x 1024 cells with 10,000 radars, seed 1, as `antroute generate --size 1024
//! --threats 10000 --seed 1`), the time of `World::new`, of the threat at every cell with the
//! cut-off (one thread, and the pool), the cut-off's evaluations and its largest bound on what it
//! omits, the cells whose cap was decided by the exact sum, and an aco and an optimal plan on a
//! new world each (set-up and plan). With `exact` it also sums every radar at every cell (about
//! 13 s here) and prints the largest difference, which must be within the bound.
//! Run: `cargo run --release -p antroute-core --example many_radars [-- SIZE RADARS SEED [exact]]`.
//! The base has no cut-off: `benches/many_radars.py` times the plans of both trees.

mod common;

use antroute_core::executor::NoObserver;
use antroute_core::threat::near::{OMITTED_SHARE, RadarTiles, TILE};
use antroute_core::threat::{Cells, ThreatField};
use antroute_core::{World, generate, planner};
use serde_json::json;
use std::time::Instant;

/// CPU time of this process's threads so far, ms (the sum of their `schedstat` run times): on
/// a shared machine the wall clock also counts the waits for a core.
fn cpu_ms() -> f64 {
    let mut ns = 0u64;
    for task in std::fs::read_dir("/proc/self/task")
        .into_iter()
        .flatten()
        .flatten()
    {
        if let Ok(stat) = std::fs::read_to_string(task.path().join("schedstat")) {
            ns += stat
                .split_whitespace()
                .next()
                .and_then(|s| s.parse().ok())
                .unwrap_or(0);
        }
    }
    ns as f64 / 1e6
}

fn ms(t: Instant) -> f64 {
    t.elapsed().as_secs_f64() * 1e3
}

fn main() {
    let arg = |i: usize| std::env::args().nth(i);
    let size: u32 = arg(1).map_or(1024, |a| a.parse().expect("size"));
    let radars: usize = arg(2).map_or(10_000, |a| a.parse().expect("radars"));
    let seed: u64 = arg(3).map_or(1, |a| a.parse().expect("seed"));
    let exact = arg(4).is_some_and(|a| a == "exact");
    let scenario = generate::generate(size, (radars, radars), seed).unwrap();
    let t = Instant::now();
    let world = World::new(scenario.clone());
    let world_ms = ms(t);
    let field: &ThreatField = world.threats();
    let cells = Cells {
        cols: world.lattice().cols,
        rows: world.lattice().rows,
        origin: world.lattice().origin,
    };
    let tolerance = scenario.threat.detection_at_radius * OMITTED_SHARE;
    let never = || false;
    let c = cpu_ms();
    let one = common::median_ms(3, || {
        field.cell_threats(cells, tolerance, false, &never).unwrap();
    });
    let one_cpu = (cpu_ms() - c) / 3.0;
    let pool = common::median_ms(3, || {
        field.cell_threats(cells, tolerance, true, &never).unwrap();
    });
    let cut = field.cell_threats(cells, tolerance, true, &never).unwrap();
    let evaluations = field.cell_evaluations(cells, tolerance);
    // the largest bound over the tiles, and the cells whose cap the exact sum decided
    let (mut largest, mut capped_exactly, mut made) = (0f64, 0usize, 0u64);
    if !field.exact_is_cheap(cells) {
        let tiles = RadarTiles::new(field, cells, tolerance);
        for ty in 0..cells.rows.div_ceil(TILE) {
            for tx in 0..cells.cols.div_ceil(TILE) {
                let w = tiles.tile_window(tx, ty);
                largest = largest.max(w.omitted_bound);
                let tile_cells =
                    (TILE.min(cells.cols - tx * TILE) * TILE.min(cells.rows - ty * TILE)) as u64;
                made += tile_cells * w.radars.len() as u64;
                for y in ty * TILE..((ty + 1) * TILE).min(cells.rows) {
                    for x in tx * TILE..((tx + 1) * TILE).min(cells.cols) {
                        let p = antroute_core::geom::Point::new(
                            (cells.origin[0] + x as i64) as f64,
                            (cells.origin[1] + y as i64) as f64,
                        );
                        capped_exactly += usize::from(field.threat_within(p, &w).1);
                    }
                }
            }
        }
    }
    println!(
        "{size} x {size} cells, {radars} radars, seed {seed}: World::new {world_ms:.0} ms; threat \
         at every cell with the cut-off {one:.0} ms (1 thread; CPU {one_cpu:.0} ms), {pool:.0} ms (pool); {:.2e} \
         evaluations ({:.0} per cell, at most {:.2e}, exact: {:.2e}); largest omitted bound {largest:.2e} \
         (tolerance {tolerance:.2e}); {capped_exactly} cells capped by the exact sum",
        made as f64,
        made as f64 / (cells.cols * cells.rows) as f64,
        evaluations as f64,
        (cells.cols * cells.rows * field.radars.len()) as f64,
    );
    for name in ["aco", "optimal"] {
        let t = Instant::now();
        let fresh = World::new(scenario.clone());
        let r = planner::plan(&fresh, name, &json!({}), 0, &mut NoObserver).unwrap();
        println!(
            "  {name:8} new world + plan {:.0} ms (the plan's elapsed_ms {:.0}): {:?}, {} \
             waypoints",
            ms(t),
            r.elapsed_ms,
            r.status,
            r.waypoints.len()
        );
    }
    if exact {
        let t = Instant::now();
        let mut worst = 0f64;
        for (i, &c) in cut.iter().enumerate() {
            let p = antroute_core::geom::Point::new(
                (cells.origin[0] + (i % cells.cols) as i64) as f64,
                (cells.origin[1] + (i / cells.cols) as i64) as f64,
            );
            let e = field.threat_at(p);
            assert!(c <= e && (e >= 1.0) == (c >= 1.0), "cell {i}: {c} vs {e}");
            worst = worst.max(e - c);
        }
        println!(
            "  exact sum at every cell {:.0} ms: largest difference {worst:.2e} (bound {largest:.2e})",
            ms(t)
        );
    }
}
