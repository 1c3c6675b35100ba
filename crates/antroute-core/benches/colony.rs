//! The paper's budget (50 ants x 200 iterations on `paper-four-threats`) for each colony variant,
//! one colony iteration, the exact lattice optimum, and the world model. Each benchmark also
//! checks its answer: an infeasible route, or one shorter than the proven optimum, fails the run.

use antroute_core::executor::{Control, IterationStats, NoObserver, Observer, RouteView};
use antroute_core::{World, planner, presets};
use criterion::{Criterion, criterion_group, criterion_main};
use serde_json::{Value, json};
use std::hint::black_box;
use std::time::{Duration, Instant};

/// The 16-heading lattice optimum of `paper-four-threats`, cells.
const FOUR_THREATS_OPTIMUM: f64 = 36.865_679_278;

fn checked_plan(world: &World, planner: &str, params: &Value, seed: u64) -> planner::PlanResult {
    let r = planner::plan(world, planner, params, seed, &mut NoObserver).unwrap();
    assert!(r.feasible, "the benchmarked route must be feasible");
    assert!(
        r.length_cells.unwrap() >= FOUR_THREATS_OPTIMUM - 1e-6,
        "shorter than the optimum"
    );
    r
}

fn colony(c: &mut Criterion) {
    let world = World::new(presets::preset("paper-four-threats").unwrap());
    let configs = [
        ("default (mmas, refined)", json!({})),
        ("mmas, colony only", json!({"refine": false})),
        ("paper variant", json!({"variant": "paper"})),
    ];
    for (label, params) in &configs {
        // steps per second over 100 seeds, outside criterion's loop (it plans one seed)
        let started = std::time::Instant::now();
        let steps: u64 = (0..100)
            .map(|seed| {
                checked_plan(&world, "aco", params, seed)
                    .steps_total
                    .unwrap()
            })
            .sum();
        let seconds = started.elapsed().as_secs_f64();
        eprintln!(
            "paper budget, {label}: {:.3} ms per plan, {:.0} steps per plan, {:.1} M ant steps/s",
            seconds * 10.0,
            steps as f64 / 100.0,
            steps as f64 / seconds / 1e6
        );
        c.bench_function(&format!("aco paper budget, {label}"), |b| {
            b.iter(|| checked_plan(&world, "aco", black_box(params), 1))
        });
    }
}

/// Times the iterations after `from` of a run, as the observer sees them end.
struct IterationClock {
    from: usize,
    started: Option<Instant>,
    last: Option<Instant>,
}

impl Observer for IterationClock {
    fn observe_iter(&mut self, stats: &IterationStats, _: Option<RouteView<'_>>) -> Control {
        let now = Instant::now();
        if stats.iteration == self.from {
            self.started = Some(now);
        }
        self.last = Some(now);
        Control::Continue
    }
}

/// One iteration of 50 ants on `paper-four-threats` once the colony has settled (iterations 101
/// to 200 of the paper's budget), for each variant: the time of criterion's `iters` iterations is
/// taken from as many runs as it needs, each of which must give a feasible route no shorter than
/// the optimum.
fn colony_iteration(c: &mut Criterion) {
    let world = World::new(presets::preset("paper-four-threats").unwrap());
    for (label, params) in [
        ("mmas", json!({"refine": false})),
        ("paper variant", json!({"variant": "paper"})),
    ] {
        c.bench_function(&format!("aco colony iteration, 50 ants, {label}"), |b| {
            let mut seed = 0;
            b.iter_custom(|iters| {
                let (mut timed, mut spent) = (0u64, Duration::ZERO);
                while timed < iters {
                    let mut clock = IterationClock {
                        from: 100,
                        started: None,
                        last: None,
                    };
                    let r = planner::plan(&world, "aco", &params, seed, &mut clock).unwrap();
                    seed += 1;
                    assert!(r.feasible, "the benchmarked route must be feasible");
                    assert!(r.length_cells.unwrap() >= FOUR_THREATS_OPTIMUM - 1e-6);
                    spent += clock.last.unwrap() - clock.started.unwrap();
                    timed += 100;
                }
                // the iterations timed, scaled to the `iters` asked for
                spent.mul_f64(iters as f64 / timed as f64)
            })
        });
    }
}

fn optimal(c: &mut Criterion) {
    let world = World::new(presets::preset("paper-four-threats").unwrap());
    let r = checked_plan(&world, "optimal", &json!({}), 0);
    assert!((r.length_cells.unwrap() - FOUR_THREATS_OPTIMUM).abs() < 1e-6);
    c.bench_function("optimal, paper-four-threats (32 x 32, 16 headings)", |b| {
        b.iter(|| checked_plan(&world, "optimal", &json!({}), 0))
    });
}

/// `optimal` and 8-connected `astar` on generated maps of 32 and 1024 cells a side. The route must
/// be feasible (optimal) or clear of every threat (astar), and astar's grid route can never be
/// shorter than the 8-connected optimum it is, nor the lattice optimum longer than a route we know.
fn searches(c: &mut Criterion) {
    let mut group = c.benchmark_group("search");
    group.sample_size(10);
    for (size, threats) in [(32u32, (4usize, 8usize)), (1024, (400, 400))] {
        let scenario = antroute_core::generate::generate(size, threats, 1).unwrap();
        let world = World::new(scenario);
        let opt = planner::plan(&world, "optimal", &json!({}), 0, &mut NoObserver).unwrap();
        assert!(opt.feasible);
        let grid = planner::plan(&world, "astar", &json!({}), 0, &mut NoObserver).unwrap();
        assert_eq!((grid.threat_violations, grid.no_fly_violations), (0, 0));
        eprintln!(
            "{size} x {size}, {} radars: optimal {:.2} cells in {:.1} ms, astar {:.2} cells in {:.1} ms",
            world.scenario().radars.len(),
            opt.length_cells.unwrap(),
            opt.elapsed_ms,
            grid.length_cells.unwrap(),
            grid.elapsed_ms
        );
        for name in ["optimal", "astar"] {
            group.bench_function(format!("{name}, {size} x {size}"), |b| {
                b.iter(|| planner::plan(&world, name, &json!({}), 0, &mut NoObserver).unwrap())
            });
        }
    }
    group.finish();
}

fn world_model(c: &mut Criterion) {
    let scenario = presets::preset("paper-four-threats").unwrap();
    c.bench_function("world model (threat field + lattice), 32 x 32", |b| {
        b.iter(|| World::new(black_box(scenario.clone())))
    });
}

criterion_group!(
    benches,
    colony,
    colony_iteration,
    optimal,
    searches,
    world_model
);
criterion_main!(benches);
