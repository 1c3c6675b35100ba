//! The world as its users see it: its parts read through accessors, and a plan on a world is the
//! plan on a fresh world of the same scenario, whatever was planned before.

use antroute_core::executor::NoObserver;
use antroute_core::planner::{self, PlanResult};
use antroute_core::{World, presets};
use serde_json::{Value, json};

/// A result as JSON without the fields that measure the run (time, threads).
fn comparable(r: &PlanResult) -> Value {
    let mut v = serde_json::to_value(r).unwrap();
    let o = v.as_object_mut().unwrap();
    o.remove("elapsed_ms");
    o.remove("threads");
    v
}

#[test]
fn a_plan_then_a_world_of_eight_headings_plans_as_a_fresh_one() {
    // the sequence: a plan on the 16-heading world, then the 8-heading lattice in its
    // place (now only by making a world of the changed scenario), then a plan
    let params = json!({"ants": 20, "iterations": 30});
    let world = World::new(presets::preset("paper-four-threats").unwrap());
    let first = planner::plan(&world, "aco", &params, 7, &mut NoObserver).unwrap();
    assert!(first.feasible);
    let mut eight = world.scenario().clone();
    eight.uav.headings = 8;
    eight.uav.turn_limit_deg = 45.0;
    let world = World::new(eight.clone());
    assert_eq!(world.lattice().dirs.len(), 8);
    let replanned = planner::plan(&world, "aco", &params, 7, &mut NoObserver).unwrap();
    let fresh = planner::plan(&World::new(eight), "aco", &params, 7, &mut NoObserver).unwrap();
    assert!(replanned.feasible);
    assert_eq!(comparable(&replanned), comparable(&fresh));
}

#[test]
fn alternating_parameter_sets_plan_as_fresh_worlds_do() {
    // two set-ups kept side by side give the same results as each made anew
    let world = World::new(presets::preset("paper-four-threats").unwrap());
    let a = json!({"ants": 10, "iterations": 10, "beta": 2.0});
    let b = json!({"ants": 10, "iterations": 10, "beta": 3.0});
    for _ in 0..2 {
        for p in [&a, &b] {
            let kept = planner::plan(&world, "aco", p, 1, &mut NoObserver).unwrap();
            let fresh = World::new(world.scenario().clone());
            let made = planner::plan(&fresh, "aco", p, 1, &mut NoObserver).unwrap();
            assert_eq!(comparable(&kept), comparable(&made));
        }
    }
    assert_eq!(world.kept_setups(), 2);
}
