//! The colony's threads beside a competing CPU-bound process (issue 33): the default thread
//! count, and two threads, must not be much slower than one thread, and give the same route.
//! The bound is loose (three times one thread's median, plus 30 ms) so that it cannot fail on a
//! loaded two-core machine; the figures themselves are the benchmark's
//! (`examples/threads_load.rs`, docs/performance.md "Threads under load"). Before the team
//! adapted, two threads took 3.6 to 6 times one thread's time here.

use antroute_core::executor::NoObserver;
use antroute_core::{World, generate, planner};
use serde_json::json;
use std::process::{Child, Command, Stdio};
use std::time::Instant;

/// A CPU-bound process, killed when dropped (a failed assertion included): this test binary
/// running `competing_process` alone, which spins until its stdin, a pipe from this process,
/// closes, so that it also ends when this process is killed before it can drop it.
struct Hog(Child);

impl Hog {
    fn start() -> Option<Hog> {
        let child = Command::new(std::env::current_exe().ok()?)
            .args(["--exact", "competing_process", "--ignored", "--nocapture"])
            .env("ANTROUTE_COMPETING_PROCESS", "1")
            .stdin(Stdio::piped())
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .ok()?;
        Some(Hog(child))
    }
}

/// The competing process (run by `Hog` only: without its variable it returns at once).
#[test]
#[ignore = "the competing process of the test below, which starts it"]
fn competing_process() {
    if std::env::var_os("ANTROUTE_COMPETING_PROCESS").is_none() {
        return;
    }
    std::thread::spawn(|| {
        let _ = std::io::Read::read_to_end(&mut std::io::stdin(), &mut Vec::new());
        std::process::exit(0);
    });
    let mut x = 1u64;
    loop {
        x = std::hint::black_box(x.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1));
    }
}

impl Drop for Hog {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

#[test]
fn beside_a_cpu_bound_process_the_default_and_two_threads_are_not_much_slower_than_one() {
    let world = World::new(generate::generate(128, (20, 20), 1).unwrap());
    let plan = |threads: usize| {
        let params = json!({ "threads": threads });
        let started = Instant::now();
        let r = planner::plan(&world, "aco", &params, 7, &mut NoObserver).unwrap();
        (started.elapsed().as_secs_f64() * 1e3, r)
    };
    // the set-up and the threads' calibration while nothing competes
    let (_, reference) = plan(1);
    plan(0);
    let Some(_hog) = Hog::start() else {
        eprintln!("the competing process could not be started: nothing measured");
        return;
    };
    let mut times = [vec![], vec![], vec![]];
    for round in 0..5 {
        // the thread counts take turns going first
        let mut order = [1, 0, 2];
        order.rotate_left(round % 3);
        for threads in order {
            let (ms, r) = plan(threads);
            assert_eq!(r.waypoints, reference.waypoints, "threads = {threads}");
            assert_eq!(
                r.per_iteration, reference.per_iteration,
                "threads = {threads}"
            );
            times[threads].push(ms);
        }
    }
    let [default, one, two] = times.map(median);
    eprintln!("medians beside a busy core: one {one:.1} ms, default {default:.1}, two {two:.1}");
    assert!(
        default <= 3.0 * one + 30.0,
        "default {default:.1} ms against one thread's {one:.1} ms"
    );
    assert!(
        two <= 3.0 * one + 30.0,
        "two threads {two:.1} ms against one thread's {one:.1} ms"
    );
}
