//! The 2D colony's cold plan on `paper-four-threats` (the paper budget, default configuration,
//! one thread), taken apart: `cargo run --release -p antroute-core --example cold_plan [plans
//! [rounds]]`. Per part of `World::new` and of the set-up before the first ant walks (in the
//! plan's order), then the iterations and the end, the median and the fastest over `rounds`
//! rounds of `plans` fresh worlds, in microseconds; the set-up's total, and the
//! whole cold plan's ant steps per second (steps_total over World::new and the plan). A round's
//! time is also read as the thread's CPU time (Linux: /proc/thread-self/schedstat), which a
//! busy machine inflates less than wall time.

use antroute_core::motion::Lattice;
use antroute_core::planner::aco::{AcoParams, timed_plan};
use antroute_core::threat::ThreatField;
use antroute_core::{World, presets};
use std::time::Instant;

/// This thread's CPU time so far, in seconds (0 where the kernel does not say).
fn cpu_s() -> f64 {
    std::fs::read_to_string("/proc/thread-self/schedstat")
        .ok()
        .and_then(|s| s.split_whitespace().next()?.parse::<f64>().ok())
        .map_or(0.0, |ns| ns * 1e-9)
}

fn main() {
    let arg = |i: usize| std::env::args().nth(i);
    let plans: usize = arg(1).map_or(50, |a| a.parse().expect("plans: a whole number"));
    let rounds: usize = arg(2).map_or(5, |a| a.parse().expect("rounds: a whole number"));
    let scenario = presets::preset("paper-four-threats").unwrap();
    let params = AcoParams::default();
    // per part, its time in every plan of every round
    let mut parts: Vec<(&'static str, Vec<f64>)> = Vec::new();
    let (mut best_wall, mut best_cpu) = (f64::INFINITY, f64::INFINITY);
    let mut steps = 0;
    let mut digest = 0u64;
    for _ in 0..rounds {
        let (mut wall, mut cpu) = (0.0, 0.0);
        steps = 0;
        digest = 0;
        for seed in 0..plans as u64 {
            // the world's parts alone, then the world as a plan builds it
            let t = Instant::now();
            let threats = ThreatField::new(&scenario);
            let t_threats = t.elapsed().as_secs_f64();
            let t = Instant::now();
            let lattice = Lattice::new(&scenario, &threats);
            let t_lattice = t.elapsed().as_secs_f64();
            drop((threats, lattice));
            let (c0, t0) = (cpu_s(), Instant::now());
            let world = World::new(scenario.clone());
            let t_world = t0.elapsed().as_secs_f64();
            let times = timed_plan(&world, params.clone(), seed).unwrap();
            wall += t0.elapsed().as_secs_f64();
            cpu += cpu_s() - c0;
            steps += times.steps_total;
            digest = (digest ^ times.steps_total ^ times.route_cells as u64)
                .wrapping_mul(0x100_0000_01b3);
            let these = [
                ("World::new: threat field", t_threats),
                ("World::new: lattice (marks)", t_lattice),
                ("World::new", t_world),
            ]
            .into_iter()
            .chain(times.parts);
            for (i, (name, s)) in these.enumerate() {
                match parts.get_mut(i) {
                    Some(part) => part.1.push(s),
                    None => parts.push((name, vec![s])),
                }
            }
        }
        best_wall = best_wall.min(wall);
        best_cpu = best_cpu.min(cpu);
    }
    let us = |s: f64| s * 1e6;
    let (mut setup_median, mut setup_min) = (0.0, 0.0);
    println!(
        "{:34} {:>9} {:>9}",
        "part (us per plan)", "median", "fastest"
    );
    for (name, times) in &mut parts {
        times.sort_by(f64::total_cmp);
        let (median, fastest) = (times[times.len() / 2], times[0]);
        // the world's parts are inside World::new; the set-up is World::new and what follows
        // it up to the iterations
        let inside = name.starts_with("World::new:");
        let before_ants = !inside && !matches!(*name, "iterations" | "end (route, refine, map)");
        if before_ants {
            setup_median += median;
            setup_min += fastest;
        }
        println!(
            "{}{name:32} {:9.1} {:9.1}{}",
            if inside { "  " } else { "" },
            us(median),
            us(fastest),
            if before_ants { "  (set-up)" } else { "" }
        );
    }
    println!(
        "set-up before the first ant walks: {:.1} us (sum of the medians), {:.1} us (of the \
         fastest); target 300 us",
        us(setup_median),
        us(setup_min)
    );
    let steps_per_plan = steps as f64 / plans as f64;
    println!(
        "cold plan: {:.3} ms wall, {:.3} ms CPU; {steps_per_plan:.0} steps/plan; {:.1} M steps/s \
         (wall), {:.1} M steps/s (CPU); digest {digest:016x}",
        best_wall * 1e3 / plans as f64,
        best_cpu * 1e3 / plans as f64,
        steps as f64 / best_wall / 1e6,
        steps as f64 / best_cpu / 1e6
    );
}
