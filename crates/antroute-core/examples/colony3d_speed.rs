//! The colony's speed in 3D against 2D (issue 16), with the set-up timed apart from the walk: on
//! the two eq. 9 terrain presets and a generated 48 x 48 terrain scenario, the 3D lattice's
//! tables (`Space3d::new` on a new world, less the world's own making), the exact search the
//! reachability proof used to be (`optimal`), a cold plan (a new world: tables, the 3D distance
//! field and the move weights, then the walk), and a warm plan on the same world (the tables,
//! the weights and the field kept: the walk), both without the local improvement; the walk's
//! steps per second are the warm plan's steps over its time. The 2D figure is the same colony
//! on the scenario's 2D twin (terrain and altitude keys removed), warm, so that it too is the
//! walk's rate.
//! Run: `cargo run --release -p antroute-core --example colony3d_speed` (`-- warm N [threads]`:
//! only N warm plans on terrain-ridge, for a profiler)

use antroute_core::executor::NoObserver;
use antroute_core::space3d::{self, Setup3d, Space3d};
use antroute_core::{Scenario, World, generate, planner, presets};
use serde_json::json;
use std::time::Instant;

const RUNS: usize = 5;

/// Median of `RUNS` timings of `f`, ms.
fn median_ms(mut f: impl FnMut()) -> f64 {
    let mut t: Vec<f64> = (0..RUNS)
        .map(|_| {
            let t = Instant::now();
            f();
            t.elapsed().as_secs_f64() * 1e3
        })
        .collect();
    t.sort_by(f64::total_cmp);
    t[RUNS / 2]
}

/// CPU time of this process's threads so far, ms (the sum of their `schedstat` run times), for
/// timings on a shared machine where the wall clock also counts the waits for a core; None
/// where the kernel does not give it.
fn cpu_ms() -> Option<f64> {
    let mut ns = 0u64;
    for task in std::fs::read_dir("/proc/self/task").ok()? {
        let stat = std::fs::read_to_string(task.ok()?.path().join("schedstat")).ok()?;
        ns += stat.split_whitespace().next()?.parse::<u64>().ok()?;
    }
    Some(ns as f64 / 1e6)
}

fn main() {
    let params = json!({"refine": false});
    // `colony3d_speed warm N`: only N warm plans on terrain-ridge, for a profiler
    if std::env::args().nth(1).as_deref() == Some("warm") {
        let plans: u64 = std::env::args()
            .nth(2)
            .map_or(30, |n| n.parse().expect("plans"));
        let threads: u64 = std::env::args()
            .nth(3)
            .map_or(0, |n| n.parse().expect("threads"));
        let params = json!({"refine": false, "threads": threads});
        let world = World::new(presets::preset("terrain-ridge").unwrap());
        planner::plan(&world, "aco", &params, 0, &mut NoObserver).unwrap();
        let (t, cpu) = (Instant::now(), cpu_ms());
        for seed in 0..plans {
            planner::plan(&world, "aco", &params, seed, &mut NoObserver).unwrap();
        }
        let wall = t.elapsed().as_secs_f64() * 1e3 / plans as f64;
        match cpu.zip(cpu_ms()) {
            Some((a, b)) => println!(
                "{wall:.1} ms per warm plan, {:.1} ms of CPU",
                (b - a) / plans as f64
            ),
            None => println!("{wall:.1} ms per warm plan"),
        }
        return;
    }
    let scenarios = vec![
        presets::preset("terrain-valley-radar").unwrap(),
        presets::preset("terrain-ridge").unwrap(),
        generate::generate_terrain(48, (4, 8), 3).unwrap(),
    ];
    println!(
        "| scenario | Space3d::new ms | exact search ms | cold plan ms | warm plan ms | steps/plan \
         | 3D walk steps/s | 2D walk steps/s | ratio | 3D warm plan ms, 1 thread | 3D steps/s, 1 \
         thread | ratio, 1 thread |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|");
    for s in scenarios {
        let world = World::new(s.clone());
        let setup = Setup3d::from_scenario(&s).unwrap().unwrap();
        // the world keeps the tables for its later plans: each timing makes a new one
        let new_world = median_ms(|| {
            World::new(s.clone());
        });
        let tables = median_ms(|| {
            Space3d::new(&World::new(s.clone()), &setup).unwrap();
        }) - new_world;
        let exact = median_ms(|| {
            space3d::optimal(&World::new(s.clone()), &setup, || true).unwrap();
        }) - tables
            - new_world;
        let cold = median_ms(|| {
            let w = World::new(s.clone());
            planner::plan(&w, "aco", &params, 0, &mut NoObserver).unwrap();
        });
        let mut steps = 0;
        let warm = median_ms(|| {
            let r = planner::plan(&world, "aco", &params, 0, &mut NoObserver).unwrap();
            steps = r.steps_total.unwrap();
        });
        // a warm plan reads the tables its world kept: the whole plan is the walk's
        let rate3d = steps as f64 / (warm / 1e3);
        let flat = World::new(Scenario::flat_twin(&s));
        let mut steps2d = 0;
        let warm2d = median_ms(|| {
            let r = planner::plan(&flat, "aco", &params, 0, &mut NoObserver).unwrap();
            steps2d = r.steps_total.unwrap();
        });
        let rate2d = steps2d as f64 / (warm2d / 1e3);
        // the engine walks the 3D lattice's 46,080 nodes on every core when two threads pay
        // (`aco::threads_for`), the 2D twin's 2,304 on one: the rates per core, side by side
        let one = json!({"refine": false, "threads": 1});
        let warm1 = median_ms(|| {
            planner::plan(&world, "aco", &one, 0, &mut NoObserver).unwrap();
        });
        let rate1 = steps as f64 / (warm1 / 1e3);
        println!(
            "| {} | {tables:.1} | {exact:.1} | {cold:.1} | {warm:.1} | {steps} | {:.1} M | {:.1} M \
             | {:.2}x | {warm1:.1} | {:.1} M | {:.2}x |",
            s.name,
            rate3d / 1e6,
            rate2d / 1e6,
            rate2d / rate3d,
            rate1 / 1e6,
            rate2d / rate1
        );
    }
}
