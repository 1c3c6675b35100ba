//! Parse, then plan with every planner on small budgets: no panic, and no route that breaks the
//! planner's guarantee (the engine reports that as an internal error, which fails the run).
#![no_main]

use antroute_core::executor::NoObserver;
use antroute_core::planner::{self, PLANNERS};
use antroute_core::{Error, Scenario, World};
use libfuzzer_sys::fuzz_target;
use serde_json::json;

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    let Ok(s) = Scenario::from_toml_str(&text, "fuzz.toml") else {
        return;
    };
    // keep each run quick: small maps and few radars only
    if u64::from(s.map.cells[0]) * u64::from(s.map.cells[1]) > 64 * 64 || s.radars.len() > 50 {
        return;
    }
    let world = World::new(s);
    for &name in PLANNERS {
        let params = match name {
            "aco" => json!({"ants": 5, "iterations": 5}),
            "rrt" | "rrt-star" => json!({"iterations": 200}),
            "hybrid-astar" => json!({"max_expansions": 5000}),
            _ => json!({}),
        };
        match planner::plan(&world, name, &params, 1, &mut NoObserver) {
            Ok(_) => {}
            Err(Error::Internal(msg)) => panic!("{name}: {msg}"),
            Err(e) => panic!("{name}: valid input refused: {e}"),
        }
    }
});
