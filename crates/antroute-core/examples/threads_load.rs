//! The default thread count against one thread while another process keeps a core busy:
//! generated maps of 128 x 128 (20 radars) and 256 x 256 (40 radars), seed 1, default colony
//! parameters, planned with `threads` = 1, 0 (the engine's choice: two threads on two cores
//! where its calibration, once per process, found that they pay) and 2 in three scenarios:
//!
//! - quiet: nothing else runs (besides what the machine already runs);
//! - before: a CPU-bound process (this program with `--hog`, pinned to the last core with
//!   `taskset` unless `--unpinned`) starts after the process's first plan (which calibrates
//!   the threads while the machine is quiet, as in issue 33) and runs through five plans;
//! - during: it starts a third of a one-thread plan's time into the plan (the process's first
//!   timed plan, so that nothing was learnt before it) and is killed at its end.
//!
//! Every measurement runs in a fresh process (this program with `--child`), the thread counts
//! and scenarios taking turns in each round; the table gives medians over the rounds (and the
//! plans of a round). The competing process is killed when its guard drops, and it leaves by
//! itself when the process that started it dies (it watches its stdin). The routes of every
//! plan are checked to be the same.
//!
//! `cargo run --release -p antroute-core --example threads_load [-- --rounds 5 --sizes
//! 128,256 --unpinned]`. It uses only the public API, so it builds against an older tree too
//! (docs/performance.md, "Threads under load", says how).

use antroute_core::executor::NoObserver;
use antroute_core::{World, generate, planner};
use serde_json::json;
use std::collections::hash_map::DefaultHasher;
use std::hash::{Hash, Hasher};
use std::io::Read;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

const SCENARIOS: [&str; 3] = ["quiet", "before", "during"];
/// Timed plans per process in the quiet and busy-before scenarios.
const PLANS: usize = 5;

/// A CPU-bound process, killed when dropped.
struct Hog(Child);

impl Hog {
    fn start(pinned: bool) -> Hog {
        let exe = std::env::current_exe().expect("this program's path");
        let last = std::thread::available_parallelism().map_or(1, usize::from) - 1;
        let mut command = if pinned && Command::new("taskset").arg("-V").output().is_ok() {
            let mut c = Command::new("taskset");
            c.arg("-c").arg(last.to_string()).arg(exe);
            c
        } else {
            Command::new(exe)
        };
        let child = command
            .arg("--hog")
            .stdin(Stdio::piped())
            .stdout(Stdio::null())
            .spawn()
            .expect("the competing process starts");
        Hog(child)
    }
}

impl Drop for Hog {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

/// The competing process: spins until killed, or until its stdin closes (the process that
/// started it is gone).
fn hog() -> ! {
    std::thread::spawn(|| {
        let _ = std::io::stdin().read_to_end(&mut Vec::new());
        std::process::exit(0);
    });
    let mut x = 1u64;
    loop {
        x = std::hint::black_box(x.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1));
    }
}

fn world_of(size: u32) -> World {
    let radars = if size >= 256 { 40 } else { 20 };
    World::new(generate::generate(size, (radars, radars), 1).expect("a generated map"))
}

/// One plan: its time in ms, the threads it ran on and a digest of its route.
fn plan(world: &World, threads: usize) -> (f64, usize, u64) {
    let params = json!({ "threads": threads });
    let started = Instant::now();
    let r = planner::plan(world, "aco", &params, 7, &mut NoObserver).expect("a plan");
    let ms = started.elapsed().as_secs_f64() * 1e3;
    let mut h = DefaultHasher::new();
    format!("{:?} {:?}", r.waypoints, r.steps_total).hash(&mut h);
    (ms, r.threads, h.finish())
}

/// A measuring process: prints `plan <ms> <threads ran> <digest>` per timed plan.
fn child(size: u32, scenario: &str, threads: usize, pinned: bool) {
    let world = world_of(size);
    // the set-up, and the threads' calibration, on a quiet machine
    plan(&world, threads);
    let mut timed = Vec::new();
    match scenario {
        "quiet" => timed.extend((0..PLANS).map(|_| plan(&world, threads))),
        "before" => {
            let _hog = Hog::start(pinned);
            std::thread::sleep(Duration::from_millis(100));
            timed.extend((0..PLANS).map(|_| plan(&world, threads)));
        }
        "during" => {
            // the same moment for both thread counts: a third of a one-thread plan
            let after = Duration::from_secs_f64(plan(&world, 1).0 / 3e3);
            let starter = std::thread::spawn(move || {
                std::thread::sleep(after);
                Hog::start(pinned)
            });
            timed.push(plan(&world, threads));
            drop(starter.join().expect("the starter thread"));
        }
        other => panic!("unknown scenario {other}"),
    }
    for (ms, ran, digest) in timed {
        println!("plan {ms:.3} {ran} {digest:016x}");
    }
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.first().map(String::as_str) == Some("--hog") {
        hog();
    }
    let pinned = !args.iter().any(|a| a == "--unpinned");
    if args.first().map(String::as_str) == Some("--child") {
        let size = args[1].parse().expect("a size");
        let threads = args[3].parse().expect("a thread count");
        child(size, &args[2], threads, pinned);
        return;
    }
    let value = |key: &str| {
        args.iter()
            .position(|a| a == key)
            .and_then(|i| args.get(i + 1))
            .cloned()
    };
    let rounds: usize = value("--rounds").map_or(5, |r| r.parse().expect("a number of rounds"));
    let sizes: Vec<u32> = value("--sizes").map_or(vec![128, 256], |s| {
        s.split(',').map(|v| v.parse().expect("a size")).collect()
    });
    let exe = std::env::current_exe().expect("this program's path");
    // (size, scenario, threads) -> plan times, threads ran; every route's digest per size
    let mut times = std::collections::BTreeMap::<(u32, usize, usize), (Vec<f64>, usize)>::new();
    let mut digests = std::collections::BTreeMap::<u32, std::collections::BTreeSet<String>>::new();
    for round in 0..rounds {
        for &size in &sizes {
            for (s, scenario) in SCENARIOS.iter().enumerate() {
                // the thread counts take turns going first
                let mut order = [1, 0, 2];
                order.rotate_left((round + s) % 3);
                for threads in order {
                    let mut command = Command::new(&exe);
                    command.args(["--child", &size.to_string(), scenario, &threads.to_string()]);
                    if !pinned {
                        command.arg("--unpinned");
                    }
                    let out = command.output().expect("the measuring process runs");
                    assert!(out.status.success(), "the measuring process failed");
                    let entry = times.entry((size, s, threads)).or_default();
                    for line in String::from_utf8_lossy(&out.stdout).lines() {
                        let f: Vec<&str> = line.split_whitespace().collect();
                        if f.first() == Some(&"plan") {
                            entry.0.push(f[1].parse().expect("a time"));
                            entry.1 = f[2].parse().expect("a thread count");
                            digests.entry(size).or_default().insert(f[3].to_string());
                        }
                    }
                }
            }
        }
    }
    println!(
        "median ms per plan over {rounds} rounds (competing process {}):",
        if pinned {
            "pinned to the last core"
        } else {
            "unpinned"
        }
    );
    println!("| map | scenario | 1 thread | default (ran on) | 2 threads | default / 1 | 2 / 1 |");
    println!("|---|---|---|---|---|---|---|");
    for &size in &sizes {
        for (s, scenario) in SCENARIOS.iter().enumerate() {
            let (one, _) = &times[&(size, s, 1)];
            let (default, ran) = &times[&(size, s, 0)];
            let (two, _) = &times[&(size, s, 2)];
            let (one, default, two) = (
                median(one.clone()),
                median(default.clone()),
                median(two.clone()),
            );
            println!(
                "| {size} x {size} | {scenario} | {one:.1} | {default:.1} ({ran}) | {two:.1} | \
                 {:.2}x | {:.2}x |",
                default / one,
                two / one
            );
        }
        let routes = &digests[&size];
        assert_eq!(
            routes.len(),
            1,
            "{size} x {size}: routes differ: {routes:?}"
        );
    }
    println!("every plan of a map gave the same route and step count");
}
