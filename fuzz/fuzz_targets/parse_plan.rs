//! Parse, then plan with every planner on small budgets: no panic, and no route that breaks the
//! planner's guarantee (the engine reports that as an internal error, which fails the run).
//!
//! An input that starts with `#P` carries the colony's parameters in its next `HEADER` bytes
//! (the scenario follows them); each byte picks a parameter from the corners of its accepted
//! range (`params`): alpha, beta and gamma at 0, tiny or 20, rho at 1 or tiny, Q and tau0 from
//! 5e-324 to 1e100, p_best next to 0 or 1, both variants and pheromone layouts, every visibility,
//! one or two threads. Any other input is a scenario planned with 5 ants and 5 iterations.
#![no_main]

use antroute_core::executor::NoObserver;
use antroute_core::planner;
use antroute_core::{Error, Scenario, World};
use libfuzzer_sys::fuzz_target;
use serde_json::{Value, json};

/// Bytes of parameters after `#P`.
const HEADER: usize = 15;

/// An exponent (alpha, beta, gamma) in [0, 20].
fn exponent(b: u8) -> f64 {
    match b % 8 {
        0 => 0.0,
        1 => 20.0,
        2 => 1.0,
        3 => 5e-324,
        4 => 20.0 - 1e-13,
        5 => 10.0,
        _ => f64::from(b) / 255.0 * 20.0,
    }
}

/// A positive number up to 1e100 (Q, tau0).
fn amount(b: u8) -> f64 {
    match b % 8 {
        0 => 1e100,
        1 => 5e-324,
        2 => 1e-308,
        3 => 1.0,
        4 => 1e40,
        5 => 1e16,
        _ => 10f64.powf((f64::from(b) - 127.5) / 1.275),
    }
}

/// rho in (0, 1].
fn rho(b: u8) -> f64 {
    match b % 8 {
        0 => 1.0,
        1 => 5e-324,
        2 => 1e-300,
        3 => 1e-17, // 1 - rho rounds to 1
        4 => 1.0 - 1e-16,
        _ => (f64::from(b) + 1.0) / 256.0,
    }
}

/// p_best in (0, 1).
fn p_best(b: u8) -> f64 {
    match b % 6 {
        0 => 5e-324,
        1 => 1e-300,
        2 => 1.0 - f64::EPSILON / 2.0,
        3 => 0.05,
        _ => (f64::from(b) + 1.0) / 257.0,
    }
}

/// The colony's parameters that `h` picks, and the seed.
fn params(h: &[u8; HEADER]) -> (Value, u64) {
    let flags = h[0];
    let heuristic = ["original", "improved", "geodesic", "progress"][usize::from(flags >> 5) & 3];
    let mut p = json!({
        "variant": if flags & 1 == 0 { "paper" } else { "mmas" },
        "pheromone": if flags & 2 == 0 { "cell" } else { "move" },
        "radar": if flags & 4 == 0 { "forbid" } else { "weigh" },
        "refine": flags & 8 != 0,
        "prune_dead_ends": flags & 16 != 0,
        "heuristic": heuristic,
        "alpha": exponent(h[1]),
        "beta": exponent(h[2]),
        "gamma": exponent(h[3]),
        "rho": rho(h[4]),
        "q": amount(h[5]),
        "tau0": amount(h[6]),
        "p_best": p_best(h[7]),
        "ants": 1 + h[8] % 8,
        "iterations": 1 + h[9] % 40,
        "restart_after": h[10] % 5,
        "best_so_far_every": 1 + h[11] % 4,
        "threads": 1 + h[13] % 2,
    });
    if flags & 128 != 0 {
        p["max_steps"] = json!(1 + u32::from(h[12]));
    }
    (p, u64::from(h[14]))
}

fuzz_target!(|data: &[u8]| {
    let (aco, seed, text) = match data.strip_prefix(b"#P") {
        Some(rest) if rest.len() >= HEADER => {
            let (header, scenario) = rest.split_at(HEADER);
            let (p, seed) = params(header.try_into().expect("HEADER bytes"));
            (p, seed, String::from_utf8_lossy(scenario))
        }
        _ => (
            json!({"ants": 5, "iterations": 5}),
            1,
            String::from_utf8_lossy(data),
        ),
    };
    let Ok(s) = Scenario::from_toml_str(&text, "fuzz.toml") else {
        return;
    };
    // keep each run quick: small maps and few radars only
    if u64::from(s.map.cells[0]) * u64::from(s.map.cells[1]) > 64 * 64 || s.radars.len() > 50 {
        return;
    }
    let world = World::new(s);
    for name in planner::names() {
        let params = match name {
            "aco" => aco.clone(),
            "rrt" | "rrt-star" => json!({"iterations": 200}),
            "hybrid-astar" => json!({"max_expansions": 5000}),
            _ => json!({}),
        };
        match planner::plan(&world, name, &params, seed, &mut NoObserver) {
            Ok(r) => {
                if name == "aco" {
                    assert!(
                        r.pheromone_max.is_none_or(f64::is_finite),
                        "aco: pheromone {:?} with {aco}",
                        r.pheromone_max
                    );
                }
            }
            Err(Error::Internal(msg)) => panic!("{name}: {msg} (parameters {params})"),
            Err(e) => panic!("{name}: valid input refused: {e} (parameters {params})"),
        }
    }
});
