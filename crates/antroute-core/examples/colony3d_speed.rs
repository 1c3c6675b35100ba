//! The colony's speed in 3D against 2D (issue 16), with the set-up timed apart from the walk: on
//! the two eq. 9 terrain presets and a generated 48 x 48 terrain scenario, the 3D lattice's
//! tables (`Space3d::new` on a new world, less the world's own making), the exact search the
//! reachability proof used to be (`optimal`), a cold plan (a new world: tables, the 3D distance
//! field and the move weights, then the walk), and a warm plan on the same world (the tables,
//! the weights and the field kept: the walk), both without the local improvement; the walk's
//! steps per second are the warm plan's steps over its time. The 2D figure is the same colony
//! on the scenario's 2D twin (terrain and altitude keys removed), warm, so that it too is the
//! walk's rate.
//! The one-thread and 2D figures are also given by CPU time, which on a loaded machine leaves
//! out the waits for a core. Last, the paper budget on a 64 x 64 x 32-layer scenario.
//! Run: `cargo run --release -p antroute-core --example colony3d_speed` (`-- warm N [threads]`:
//! only N warm plans on terrain-ridge, for a profiler; `-- budget`: only the paper budget;
//! `-- budget-cold N [threads]` / `-- budget-warm N [threads]`: only N of its cold or warm plans)

mod common;

use antroute_core::executor::NoObserver;
use antroute_core::space3d::{self, Setup3d, Space3d};
use antroute_core::{Scenario, World, generate, planner, presets};
use serde_json::json;
use std::time::Instant;

const RUNS: usize = 5;

/// Median of `RUNS` timings of `f`, ms.
fn median_ms(f: impl FnMut()) -> f64 {
    common::median_ms(RUNS, f)
}

/// Calls of `f` per timing of `median_wall_cpu_ms`: the kernel may count CPU time in ticks of
/// a few ms (4 here), a 2D plan's time.
const BATCH: usize = 10;

/// Medians of `RUNS` timings of `f`, ms: by the wall clock, and by the process's CPU time
/// (`cpu_ms`; NaN where there is none), which on a loaded machine leaves out the waits for a
/// core (for a run on one thread: with helper threads, theirs adds up); each timing is the mean
/// of `BATCH` calls.
fn median_wall_cpu_ms(mut f: impl FnMut()) -> (f64, f64) {
    let (mut wall, mut cpu): (Vec<f64>, Vec<f64>) = (0..RUNS)
        .map(|_| {
            let (t, c) = (Instant::now(), cpu_ms());
            for _ in 0..BATCH {
                f();
            }
            let used = c.zip(cpu_ms()).map_or(f64::NAN, |(a, b)| b - a);
            let wall = t.elapsed().as_secs_f64() * 1e3;
            (wall / BATCH as f64, used / BATCH as f64)
        })
        .unzip();
    wall.sort_by(f64::total_cmp);
    cpu.sort_by(f64::total_cmp);
    (wall[RUNS / 2], cpu[RUNS / 2])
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

/// CPU time of this process so far, ms, all its threads', those that have ended included (the
/// set-up's pools end with it, and `cpu_ms` reads only the living): `utime + stime` of
/// `/proc/self/stat`, in the kernel's ticks of 10 ms (USER_HZ 100); None where there is none.
fn process_cpu_ms() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    // the fields after the command's closing parenthesis: state is the first, utime the 12th
    let rest = &stat[stat.rfind(')')? + 2..];
    let fields: Vec<&str> = rest.split_whitespace().collect();
    let ticks = fields.get(11)?.parse::<u64>().ok()? + fields.get(12)?.parse::<u64>().ok()?;
    Some(ticks as f64 * 10.0)
}

/// Issue 16's target "the paper budget on a 64 x 64 x 32-layer preset under 50 ms": the default
/// colony (50 ants x 200 iterations, `mmas` with its local improvement) on a 64 x 64 generated
/// terrain scenario (seed 3) with 32 altitude layers of 50 m, cold (a new world) and warm.
fn paper_budget_64() {
    let s = budget_scenario();
    let world = World::new(s.clone());
    let setup = Setup3d::from_scenario(&s).unwrap().unwrap();
    let layers = Space3d::new(&world, &setup).unwrap().layer_count();
    let params = json!({});
    let cold = median_ms(|| {
        let w = World::new(s.clone());
        planner::plan(&w, "aco", &params, 0, &mut NoObserver).unwrap();
    });
    let (warm, warm_cpu) = median_wall_cpu_ms(|| {
        planner::plan(&world, "aco", &params, 0, &mut NoObserver).unwrap();
    });
    println!(
        "paper budget (aco defaults) on {}: 64 x 64 cells x {layers} layers: cold plan {cold:.1} \
         ms, warm plan {warm:.1} ms ({warm_cpu:.1} ms of CPU); target 50 ms",
        s.name
    );
}

/// `colony3d_speed budget-cold N [threads]` / `budget-warm N [threads]`: only the cold or warm
/// paper-budget plans of seeds 0 to N - 1 on the 64 x 64 x 32-layer scenario (for a profiler),
/// each the fastest of 3 (the noise of a shared machine only ever adds), with their median and
/// mean, on `threads` threads (default 0: the engine's choice), and the median CPU time of the
/// plans' threads still alive after it (on one thread, the plan's own: 4 ms ticks here).
fn paper_budget_only(cold: bool, plans: u64, threads: u64) {
    let s = budget_scenario();
    let params = json!({ "threads": threads });
    let world = World::new(s.clone());
    planner::plan(&world, "aco", &params, 0, &mut NoObserver).unwrap();
    // a digest of the routes (waypoints, altitudes, lengths), so that a speed change shows it
    // left them the same
    let mut digest = 0xcbf2_9ce4_8422_2325u64;
    let mut cpu = Vec::new();
    let mut times: Vec<f64> = (0..plans)
        .map(|seed| {
            (0..3)
                .map(|_| {
                    let fresh = cold.then(|| World::new(s.clone()));
                    let w = fresh.as_ref().unwrap_or(&world);
                    let (t, c) = (Instant::now(), cpu_ms());
                    let r = planner::plan(w, "aco", &params, seed, &mut NoObserver).unwrap();
                    let elapsed = t.elapsed().as_secs_f64() * 1e3;
                    if let Some(used) = c.zip(cpu_ms()).map(|(a, b)| b - a) {
                        cpu.push(used);
                    }
                    let text = format!("{:?}{:?}{:?}", r.waypoints, r.altitudes_m, r.length_cells);
                    for b in text.bytes() {
                        digest = (digest ^ u64::from(b)).wrapping_mul(0x100_0000_01b3);
                    }
                    elapsed
                })
                .fold(f64::INFINITY, f64::min)
        })
        .collect();
    times.sort_by(f64::total_cmp);
    cpu.sort_by(f64::total_cmp);
    println!(
        "{} plans, seeds 0 to {}: median {:.1} ms, mean {:.1} ms, fastest {:.1}, slowest {:.1}; \
         CPU of this thread (on one thread: the plan's) median {:.1} ms; routes digest \
         {digest:016x}",
        if cold { "cold" } else { "warm" },
        plans - 1,
        times[times.len() / 2],
        times.iter().sum::<f64>() / times.len() as f64,
        times[0],
        times[times.len() - 1],
        cpu.get(cpu.len() / 2).copied().unwrap_or(f64::NAN)
    );
}

/// The 64 x 64 scenario of `paper_budget_64`, with 32 altitude layers of 50 m.
fn budget_scenario() -> Scenario {
    let mut s = generate::generate_terrain(64, (4, 8), 3).unwrap();
    let ground = Setup3d::from_scenario(&s).unwrap().unwrap();
    let low = ground
        .terrain
        .heights()
        .iter()
        .fold(f64::INFINITY, |m, &h| m.min(f64::from(h)));
    // 32 layers: the lowest at the lowest ground plus the clearance (100 m), 50 m apart
    s.uav.altitude_step_m = Some(50.0);
    s.uav.ceiling_m = Some(low + 100.0 + 31.0 * 50.0);
    s
}

/// The scenarios of the cold-plan target (issue 33): the terrain presets and a generated 48 x 48
/// terrain scenario (`generate --terrain --size 48`, seed 3). `terrain-jacksboro` reads its DEM
/// through the Python package: it is taken from the scenario JSON (heights included) named by
/// `COLONY3D_JACKSBORO`, made with `python -c "import antroute; open('j.json', 'w').write(
/// antroute.load_scenario('terrain-jacksboro').to_json())"`, and left out without it.
fn cold_scenarios() -> Vec<Scenario> {
    let jacksboro = std::env::var("COLONY3D_JACKSBORO").ok().map(|path| {
        let text = std::fs::read_to_string(&path).expect("COLONY3D_JACKSBORO");
        Scenario::from_json_str(&text, &path).unwrap()
    });
    if jacksboro.is_none() {
        eprintln!("terrain-jacksboro left out: COLONY3D_JACKSBORO names no scenario JSON");
    }
    ["terrain-ridge", "terrain-valley-radar"]
        .iter()
        .map(|n| presets::preset(n).unwrap())
        .chain(jacksboro)
        .chain([generate::generate_terrain(48, (4, 8), 3).unwrap()])
        .collect()
}

/// `colony3d_speed cold N [threads]` (issue 33's "cold 3D plan"): per scenario of
/// `cold_scenarios` and the 64 x 64 x 32 paper budget, N cold plans (a new world each, the
/// default colony with its local improvement, seed 0), on `threads` threads (default 1): the
/// fastest and the median by the wall clock and by CPU time, and a digest of the routes, so that
/// the same command run with the base tree's binary gives the figures before. A fourth argument
/// names the one scenario to plan (for a profiler).
fn cold_plans(plans: usize, threads: u64, only: Option<&str>) {
    let params = json!({ "threads": threads });
    println!(
        "| scenario | cold plan ms, fastest / median (wall) | CPU ms of the living threads, \
         fastest / median | CPU ms a plan, every thread (mean, 10 ms ticks) | steps | route digest \
         |"
    );
    println!("|---|---|---|---|---|---|");
    let budget = budget_scenario();
    for s in cold_scenarios().into_iter().chain([budget]) {
        if only.is_some_and(|name| name != s.name) {
            continue;
        }
        let mut digest = 0xcbf2_9ce4_8422_2325u64;
        let mut steps = 0;
        let all = process_cpu_ms();
        let (mut wall, mut cpu): (Vec<f64>, Vec<f64>) = (0..plans)
            .map(|_| {
                let w = World::new(s.clone());
                let (t, c) = (Instant::now(), cpu_ms());
                let r = planner::plan(&w, "aco", &params, 0, &mut NoObserver).unwrap();
                let wall = t.elapsed().as_secs_f64() * 1e3;
                let used = c.zip(cpu_ms()).map_or(f64::NAN, |(a, b)| b - a);
                steps = r.steps_total.unwrap_or(0);
                let text = format!("{:?}{:?}{:?}", r.waypoints, r.altitudes_m, r.length_cells);
                digest = 0xcbf2_9ce4_8422_2325u64;
                for b in text.bytes() {
                    digest = (digest ^ u64::from(b)).wrapping_mul(0x100_0000_01b3);
                }
                drop(w);
                (wall, used)
            })
            .unzip();
        let all = all
            .zip(process_cpu_ms())
            .map_or(f64::NAN, |(a, b)| (b - a) / plans as f64);
        wall.sort_by(f64::total_cmp);
        cpu.sort_by(f64::total_cmp);
        println!(
            "| {} | {:.1} / {:.1} | {:.1} / {:.1} | {all:.0} | {steps} | {digest:016x} |",
            s.name,
            wall[0],
            wall[plans / 2],
            cpu[0],
            cpu[plans / 2]
        );
    }
}

fn main() {
    let params = json!({"refine": false});
    // `colony3d_speed cold N [threads [scenario]]`: N cold plans of each cold-target scenario
    if std::env::args().nth(1).as_deref() == Some("cold") {
        let plans: usize = std::env::args()
            .nth(2)
            .map_or(5, |n| n.parse().expect("plans"));
        let threads: u64 = std::env::args()
            .nth(3)
            .map_or(1, |n| n.parse().expect("threads"));
        cold_plans(plans.max(1), threads, std::env::args().nth(4).as_deref());
        return;
    }
    // `colony3d_speed warm N`: only N warm plans on terrain-ridge, for a profiler (`warm2d N`:
    // on its 2D twin, so that a profiler counts both walks' work per step)
    if let Some(mode @ ("warm" | "warm2d")) = std::env::args().nth(1).as_deref() {
        let plans: u64 = std::env::args()
            .nth(2)
            .map_or(30, |n| n.parse().expect("plans"));
        let threads: u64 = std::env::args()
            .nth(3)
            .map_or(0, |n| n.parse().expect("threads"));
        let params = json!({"refine": false, "threads": threads});
        let ridge = presets::preset("terrain-ridge").unwrap();
        let world = World::new(if mode == "warm2d" {
            Scenario::flat_twin(&ridge)
        } else {
            ridge
        });
        planner::plan(&world, "aco", &params, 0, &mut NoObserver).unwrap();
        let (t, cpu) = (Instant::now(), cpu_ms());
        let mut steps = 0;
        for seed in 0..plans {
            let r = planner::plan(&world, "aco", &params, seed, &mut NoObserver).unwrap();
            steps += r.steps_total.unwrap_or(0);
        }
        println!("{steps} ant steps in {plans} warm plans");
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
    if let Some(mode @ ("budget-cold" | "budget-warm")) = std::env::args().nth(1).as_deref() {
        let plans = std::env::args()
            .nth(2)
            .map_or(10, |n| n.parse().expect("plans"));
        let threads = std::env::args()
            .nth(3)
            .map_or(0, |n| n.parse().expect("threads"));
        paper_budget_only(mode == "budget-cold", plans, threads);
        return;
    }
    if std::env::args().nth(1).as_deref() == Some("budget") {
        paper_budget_64();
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
         thread | ratio, 1 thread | CPU ms, 3D warm plan on 1 thread / 2D | steps per CPU s, 3D \
         / 2D | ratio, CPU |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|");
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
        let (warm2d, cpu2d) = median_wall_cpu_ms(|| {
            let r = planner::plan(&flat, "aco", &params, 0, &mut NoObserver).unwrap();
            steps2d = r.steps_total.unwrap();
        });
        let rate2d = steps2d as f64 / (warm2d / 1e3);
        // the engine walks the 3D lattice's 46,080 nodes on every core when two threads pay
        // (`aco::threads_for`), the 2D twin's 2,304 on one: the rates per core, side by side
        let one = json!({"refine": false, "threads": 1});
        let (warm1, cpu1) = median_wall_cpu_ms(|| {
            planner::plan(&world, "aco", &one, 0, &mut NoObserver).unwrap();
        });
        let rate1 = steps as f64 / (warm1 / 1e3);
        // by CPU time, on one thread both (the 2D twin walks on one)
        let (cpu_rate1, cpu_rate2d) = (steps as f64 / (cpu1 / 1e3), steps2d as f64 / (cpu2d / 1e3));
        println!(
            "| {} | {tables:.1} | {exact:.1} | {cold:.1} | {warm:.1} | {steps} | {:.1} M | {:.1} M \
             | {:.2}x | {warm1:.1} | {:.1} M | {:.2}x | {cpu1:.1} / {cpu2d:.1} | {:.1} M / {:.1} M \
             | {:.2}x |",
            s.name,
            rate3d / 1e6,
            rate2d / 1e6,
            rate2d / rate3d,
            rate1 / 1e6,
            rate2d / rate1,
            cpu_rate1 / 1e6,
            cpu_rate2d / 1e6,
            cpu_rate2d / cpu_rate1
        );
    }
    paper_budget_64();
}
