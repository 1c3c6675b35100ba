//! The wander walk (`walk = "wander"`, the paper's NetLogo turtles): it plans the paper's maps
//! feasibly with both variants and both visibilities, reproducibly for any thread count, and
//! nearly every ant arrives within its default step limit.

use antroute_core::executor::NoObserver;
use antroute_core::{planner, presets};
use serde_json::json;

fn plan(name: &str, params: serde_json::Value, seed: u64) -> planner::PlanResult {
    planner::plan(
        &antroute_core::World::new(presets::preset(name).unwrap()),
        "aco",
        &params,
        seed,
        &mut NoObserver,
    )
    .unwrap()
}

#[test]
fn wander_plans_every_paper_map_feasibly_with_every_variant_and_visibility() {
    for (name, _) in presets::PRESETS {
        for params in [
            json!({"walk": "wander", "variant": "paper", "ants": 20, "iterations": 20}),
            json!({"walk": "wander", "variant": "paper", "heuristic": "original", "ants": 20,
                   "iterations": 20}),
            json!({"walk": "wander", "ants": 20, "iterations": 20}),
            json!({"walk": "wander", "pheromone": "move", "variant": "paper", "ants": 20,
                   "iterations": 20}),
        ] {
            let r = plan(name, params.clone(), 3);
            assert!(r.feasible, "{name} {params}: {:?}", r.status);
            // a route never revisits a cell
            let mut cells = r.waypoints.clone();
            cells.sort_by(|a, b| a.partial_cmp(b).unwrap());
            cells.dedup();
            assert_eq!(cells.len(), r.waypoints.len(), "{name} {params}");
        }
    }
}

#[test]
fn wander_is_reproducible_for_any_thread_count() {
    let params = |threads: usize| {
        json!({"walk": "wander", "variant": "paper", "ants": 30, "iterations": 10,
               "threads": threads})
    };
    let one = plan("paper-four-threats", params(1), 7);
    for threads in [2, 3] {
        let other = plan("paper-four-threats", params(threads), 7);
        assert_eq!(one.waypoints, other.waypoints);
        assert_eq!(one.steps_total, other.steps_total);
        assert_eq!(one.per_iteration, other.per_iteration);
    }
    // and a wander ant walks more than a tabu ant, which stops in dead ends
    let tabu = plan(
        "paper-four-threats",
        json!({"variant": "paper", "ants": 30, "iterations": 10, "threads": 1}),
        7,
    );
    assert!(one.steps_total.unwrap() > tabu.steps_total.unwrap());
}

#[test]
fn nearly_every_wander_ant_arrives_on_paper_four_threats() {
    for heuristic in ["improved", "original"] {
        let r = plan(
            "paper-four-threats",
            json!({"walk": "wander", "variant": "paper", "heuristic": heuristic, "ants": 50,
                   "iterations": 10}),
            0,
        );
        // the default step limit is 64 x (columns + rows) = 4096 on 32 x 32
        assert_eq!(r.parameters["max_steps"], 4096);
        let arrived: usize = r.per_iteration.iter().map(|s| s.arrived).sum();
        let share = arrived as f64 / (50.0 * 10.0);
        assert!(share >= 0.95, "{heuristic}: {share}");
    }
}

#[test]
fn a_wander_step_limit_is_bounded_by_name() {
    let e = planner::configure("aco", &json!({"walk": "wander", "max_steps": 2_000_000}))
        .err()
        .unwrap();
    assert_eq!(
        e.to_string(),
        "max_steps: with walk = \"wander\" at most 1000000 are supported (every ant keeps its \
         path of max_steps moves), got 2000000"
    );
    let e = planner::configure("aco", &json!({"walk": "roam"}))
        .err()
        .unwrap();
    assert!(e.to_string().starts_with("parameter `walk`: "), "{e}");
    assert!(e.to_string().contains("tabu"), "{e}");
}
