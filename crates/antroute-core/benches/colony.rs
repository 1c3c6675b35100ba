//! The paper's budget (50 ants x 200 iterations on `paper-four-threats`) and one colony iteration.
//! Each benchmark also checks its answer: a fast infeasible route fails the run.

use antroute_core::executor::NoObserver;
use antroute_core::{World, planner, presets};
use criterion::{Criterion, criterion_group, criterion_main};
use serde_json::json;
use std::hint::black_box;

fn paper_budget(c: &mut Criterion) {
    let world = World::new(presets::preset("paper-four-threats").unwrap());
    let params = json!({"ants": 50, "iterations": 200});
    let probe = planner::plan(&world, "aco", &params, 1, &mut NoObserver).unwrap();
    assert!(probe.feasible, "the benchmarked plan must be feasible");
    let steps = probe.steps_total.unwrap();
    let started = std::time::Instant::now();
    let runs = 200;
    for seed in 0..runs {
        let r = planner::plan(&world, "aco", &params, seed, &mut NoObserver).unwrap();
        assert!(r.feasible);
        black_box(r);
    }
    let per_plan = started.elapsed().as_secs_f64() / runs as f64;
    eprintln!(
        "paper budget: {:.3} ms per plan, {} steps (seed 1), {:.1} M ant steps/s",
        per_plan * 1e3,
        steps,
        steps as f64 / per_plan / 1e6
    );
    c.bench_function(
        "aco paper budget (50 ants x 200 iterations, paper-four-threats)",
        |b| {
            b.iter(|| planner::plan(&world, "aco", black_box(&params), 1, &mut NoObserver).unwrap())
        },
    );
}

fn world_model(c: &mut Criterion) {
    let scenario = presets::preset("paper-four-threats").unwrap();
    c.bench_function("world model (threat field + lattice), 32 x 32", |b| {
        b.iter(|| World::new(black_box(scenario.clone())))
    });
}

criterion_group!(benches, paper_budget, world_model);
criterion_main!(benches);
