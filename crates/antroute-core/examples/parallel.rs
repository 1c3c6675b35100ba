//! The colony's speed-up from walking ants on every core: a generated 256 x 256 map with 40
//! radars, planned with 1 and with 2 threads (`cargo run --release --example parallel [ants
//! iterations]`). Prints the fastest of five runs of each and checks that both give the same
//! route and counts.

use antroute_core::executor::{Control, IterationStats, Observer};
use antroute_core::{World, generate, planner};
use serde_json::json;
use std::time::Instant;

/// Times the iterations after the first: from the first observation to the last.
#[derive(Default)]
struct Clock {
    first: Option<Instant>,
    last: Option<Instant>,
}

impl Observer for Clock {
    fn observe_iter(&mut self, _: &IterationStats) -> Control {
        let now = Instant::now();
        self.first.get_or_insert(now);
        self.last = Some(now);
        Control::Continue
    }
}

fn main() {
    let mut args = std::env::args()
        .skip(1)
        .map(|a| a.parse::<usize>().expect("a number"));
    let ants = args.next().unwrap_or(200);
    let iterations = args.next().unwrap_or(100);
    let world = World::new(generate::generate(256, (40, 40), 1).unwrap());
    let mut results = Vec::new();
    let only: Option<usize> = std::env::var("ONLY").ok().map(|v| v.parse().unwrap());
    for threads in [1, 2] {
        if only.is_some_and(|o| o != threads) {
            continue;
        }
        let params = json!({"ants": ants, "iterations": iterations, "threads": threads,
                            "refine": false});
        let (mut best, mut best_iters) = (f64::INFINITY, f64::INFINITY);
        let mut last = None;
        for _ in 0..5 {
            let mut clock = Clock::default();
            let started = Instant::now();
            let r = planner::plan(&world, "aco", &params, 7, &mut clock).unwrap();
            best = best.min(started.elapsed().as_secs_f64());
            let iters = clock.last.unwrap() - clock.first.unwrap();
            best_iters = best_iters.min(iters.as_secs_f64());
            last = Some(r);
        }
        let r = last.unwrap();
        println!(
            "{ants} ants x {iterations} iterations, {threads} thread(s): {:.1} ms per plan, \
             {:.1} ms in iterations 2-{iterations}, {} steps",
            best * 1e3,
            best_iters * 1e3,
            r.steps_total.unwrap()
        );
        results.push((best, best_iters, r));
    }
    let (one, two) = (&results[0], &results[1]);
    assert_eq!(one.2.waypoints, two.2.waypoints, "routes differ");
    assert_eq!(one.2.per_iteration, two.2.per_iteration, "counts differ");
    println!(
        "speed-up {:.2}x per plan, {:.2}x in the iterations",
        one.0 / two.0,
        one.1 / two.1
    );
}
