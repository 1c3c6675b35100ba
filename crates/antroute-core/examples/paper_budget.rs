//! Times the paper's budget (50 ants x 200 iterations on `paper-four-threats`) for the colony's
//! configurations, for profiling: `cargo run --release --example paper_budget [plans [config
//! [threads]]]`. Prints time per plan (the plan call only) on a world planned before ("warm": it
//! keeps the colony's set-up) and with a new world for every plan ("cold": `World::new` counted),
//! ant steps per plan and ant steps per second, and a digest of the routes so that an
//! optimisation can be checked to leave every result unchanged.

use antroute_core::executor::NoObserver;
use antroute_core::{World, planner, presets};
use serde_json::json;
use std::time::Instant;

fn main() {
    let arg = |i: usize| std::env::args().nth(i);
    let plans: u64 = arg(1).map_or(200, |a| a.parse().expect("plans: a whole number"));
    // an optional second argument picks one configuration by its position
    let only: Option<usize> = arg(2).map(|a| a.parse().expect("an index"));
    // an optional third argument sets the threads (default: the engine's choice)
    let threads: u64 = arg(3).map_or(0, |a| a.parse().expect("threads: a whole number"));
    let scenario = presets::preset("paper-four-threats").unwrap();
    let world = World::new(scenario.clone());
    let configs = [
        ("default (mmas, refined)", json!({"threads": threads})),
        (
            "mmas, colony only",
            json!({"refine": false, "threads": threads}),
        ),
        (
            "paper variant",
            json!({"variant": "paper", "threads": threads}),
        ),
    ];
    for (i, (label, params)) in configs.iter().enumerate() {
        if only.is_some_and(|o| o != i) {
            continue;
        }
        // the fastest of five rounds: the machine's noise only ever adds time
        let mut best = f64::INFINITY;
        let mut best_cold = f64::INFINITY;
        let (mut digest, mut steps) = (0u64, 0u64);
        for round in 0..10 {
            let cold = round % 2 == 1;
            digest = 0;
            steps = 0;
            let mut elapsed = 0.0;
            for seed in 0..plans {
                let started = Instant::now();
                let fresh = cold.then(|| World::new(scenario.clone()));
                let r = planner::plan(
                    fresh.as_ref().unwrap_or(&world),
                    "aco",
                    params,
                    seed,
                    &mut NoObserver,
                )
                .unwrap();
                elapsed += started.elapsed().as_secs_f64();
                steps += r.steps_total.unwrap();
                let text = format!(
                    "{:?}{:?}{:?}{:?}{:?}",
                    r.waypoints, r.length_cells, r.steps_total, r.per_iteration, r.pheromone_max
                );
                for b in text.bytes() {
                    digest = (digest ^ u64::from(b)).wrapping_mul(0x100_0000_01b3);
                }
            }
            if cold {
                best_cold = best_cold.min(elapsed);
            } else {
                best = best.min(elapsed);
            }
        }
        println!(
            "{label:26} {:6.3} ms/plan (cold {:6.3}) {:8.0} steps/plan {:6.1} M steps/s digest {digest:016x}",
            best * 1e3 / plans as f64,
            best_cold * 1e3 / plans as f64,
            steps as f64 / plans as f64,
            steps as f64 / best / 1e6
        );
    }
}
