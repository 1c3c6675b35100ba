//! The fleet colony's memory per member over a 64 x 64 x 32-layer terrain fleet (issue 32:
//! "memory per member on 64 x 64 x 32 after the lazy trail rows: say it"): the scenario of
//! `colony3d_speed`'s paper budget (`generate_terrain(64, (4, 8), 3)`, 32 layers of 50 m) made
//! a fleet of N members (`fleet::generate::with_members`), written to a file by one process, and
//! planned with `colony` by another, which prints its peak resident memory (the kernel's
//! `VmHWM`), so that the generator's own exact searches do not count.
//! Run: `cargo run --release -p antroute-core --example fleet_colony_memory -- make N FILE`, then
//! `... -- plan FILE [ITERATIONS] [improve]` for each N (`improve`: `true` or `false`, the
//! exact improvement after the colonies; default true); the memory per member is the
//! difference of two fleets' peaks over the difference of their members.

use antroute_core::executor::NoObserver;
use antroute_core::fleet;
use antroute_core::space3d::Setup3d;
use antroute_core::{Scenario, generate};
use std::time::Instant;

/// The 64 x 64 scenario of `colony3d_speed`'s paper budget, with 32 altitude layers of 50 m.
fn base() -> Scenario {
    let mut s = generate::generate_terrain(64, (4, 8), 3).unwrap();
    let ground = Setup3d::from_scenario(&s).unwrap().unwrap();
    let low = ground
        .terrain
        .heights()
        .iter()
        .fold(f64::INFINITY, |m, &h| m.min(f64::from(h)));
    s.uav.altitude_step_m = Some(50.0);
    s.uav.ceiling_m = Some(low + 100.0 + 31.0 * 50.0);
    s
}

/// The process's peak resident memory, MiB (`VmHWM`).
fn peak_mib() -> f64 {
    let status = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    status
        .lines()
        .find_map(|l| l.strip_prefix("VmHWM:"))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse::<f64>().ok())
        .map_or(f64::NAN, |kb| kb / 1024.0)
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match args.first().map(String::as_str) {
        Some("make") => {
            let n: usize = args[1].parse().expect("members");
            let s = fleet::generate::with_members(&base(), n, 3).unwrap();
            std::fs::write(&args[2], s.to_toml()).unwrap();
        }
        Some("plan") => {
            let text = std::fs::read_to_string(&args[1]).unwrap();
            let s = Scenario::from_toml_str(&text, &args[1]).unwrap();
            let iterations: usize = args.get(2).map_or(200, |i| i.parse().unwrap());
            let before = peak_mib();
            let t = Instant::now();
            let improve: bool = args.get(3).is_none_or(|i| i.parse().unwrap());
            let params = serde_json::json!({ "iterations": iterations, "improve": improve });
            let r = fleet::plan::plan(&s, "colony", &params, 0, &mut NoObserver, false).unwrap();
            println!(
                "{} members, {iterations} iterations, improve {improve}: {:?} feasible {} cost {:?} km in {:.1} s; \
                 peak resident {:.0} MiB (before planning {before:.0} MiB)",
                r.members.len(),
                r.status,
                r.feasible,
                r.cost_km,
                t.elapsed().as_secs_f64(),
                peak_mib()
            );
        }
        _ => eprintln!("usage: fleet_colony_memory make N FILE | plan FILE [ITERATIONS]"),
    }
}
