//! What the default thread count gives on this machine: generated maps of 128 x 128 and
//! 256 x 256 planned with `threads` = 0 (the engine's choice), 1 and 2, the median of seven runs
//! each (the counts taking turns, so that slower and faster spells fall on all), and how long
//! a `time_limit_s` of 0.01 s takes on a fresh 512 x 512 world, set-up included
//! (`cargo run --release --example threads`).

use antroute_core::executor::NoObserver;
use antroute_core::{World, generate, planner};
use serde_json::json;
use std::time::Instant;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    for size in [128, 256] {
        let world = World::new(generate::generate(size, (4, 8), 1).unwrap());
        let mut times = [vec![], vec![], vec![]];
        let mut ran = [0; 3];
        for _ in 0..7 {
            for (i, threads) in [0, 1, 2].into_iter().enumerate() {
                let params = json!({ "threads": threads });
                let started = Instant::now();
                let r = planner::plan(&world, "aco", &params, 7, &mut NoObserver).unwrap();
                times[i].push(started.elapsed().as_secs_f64() * 1e3);
                ran[i] = r.threads;
            }
        }
        for (i, threads) in [0, 1, 2].into_iter().enumerate() {
            println!(
                "{size} x {size}, threads = {threads} (ran on {}): median {:.1} ms",
                ran[i],
                median(times[i].clone())
            );
        }
    }
    let world = World::new(generate::generate(512, (4, 8), 1).unwrap());
    let mut times = vec![];
    for _ in 0..3 {
        // a clone derives its set-up again, as a new scenario would
        let fresh = world.clone();
        let started = Instant::now();
        let r = planner::plan(
            &fresh,
            "aco",
            &json!({ "time_limit_s": 0.01 }),
            7,
            &mut NoObserver,
        )
        .unwrap();
        times.push(started.elapsed().as_secs_f64() * 1e3);
        println!(
            "512 x 512, time_limit_s = 0.01: {:.0} ms, {:?} after {:?} iterations",
            times.last().unwrap(),
            r.termination,
            r.iterations
        );
    }
}
