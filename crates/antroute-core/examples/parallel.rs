//! The colony's speed-up from walking ants on every core: a generated 256 x 256 map with 40
//! radars, planned with 1 and with 2 threads (`cargo run --release --example parallel [ants
//! iterations]`). Prints the fastest of ten runs of each and checks that both give the same
//! route and counts.

use antroute_core::executor::{Control, IterationStats, Observer, RouteView};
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
    fn observe_iter(&mut self, _: &IterationStats, _: Option<RouteView<'_>>) -> Control {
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
    // best of ten rounds, the thread counts taking turns within a round, so that the machine's
    // slower and faster spells fall on both
    let mut best = [(f64::INFINITY, f64::INFINITY); 2];
    let mut results: [Option<planner::PlanResult>; 2] = [None, None];
    for _ in 0..10 {
        for (i, threads) in [1, 2].into_iter().enumerate() {
            let params = json!({"ants": ants, "iterations": iterations, "threads": threads,
                                "refine": false});
            let mut clock = Clock::default();
            let started = Instant::now();
            let r = planner::plan(&world, "aco", &params, 7, &mut clock).unwrap();
            let plan = started.elapsed().as_secs_f64();
            let iters = (clock.last.unwrap() - clock.first.unwrap()).as_secs_f64();
            best[i] = (best[i].0.min(plan), best[i].1.min(iters));
            results[i] = Some(r);
        }
    }
    for (i, threads) in [1, 2].into_iter().enumerate() {
        println!(
            "{ants} ants x {iterations} iterations, {threads} thread(s): {:.1} ms per plan, \
             {:.1} ms in iterations 2-{iterations}, {} steps",
            best[i].0 * 1e3,
            best[i].1 * 1e3,
            results[i].as_ref().unwrap().steps_total.unwrap()
        );
    }
    let (one, two) = (results[0].as_ref().unwrap(), results[1].as_ref().unwrap());
    assert_eq!(one.waypoints, two.waypoints, "routes differ");
    assert_eq!(one.per_iteration, two.per_iteration, "counts differ");
    println!(
        "speed-up {:.2}x per plan, {:.2}x in the iterations",
        best[0].0 / best[1].0,
        best[0].1 / best[1].1
    );
}
