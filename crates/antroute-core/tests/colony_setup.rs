//! What the colony's set-up derives from the space it walks: the default step limit, 4 x
//! (columns + rows) wherever that covers twice the shortest route (every preset keeps it), twice
//! the route where it does not (a maze: the CLI test `test_step_limit.py` plans one), and a
//! given limit too short for any route said in the result's warnings; the parameters a space
//! does not read refused by name (`delta` in 2D) and those it does working in both (dead-end
//! pruning in 3D); the memory estimate of the space the colony walks.

use antroute_core::executor::NoObserver;
use antroute_core::planner::aco::AcoParams;
use antroute_core::{World, planner, presets};
use serde_json::json;

fn plan(world: &World, params: serde_json::Value) -> planner::PlanResult {
    planner::plan(world, "aco", &params, 0, &mut NoObserver).unwrap()
}

#[test]
fn every_preset_keeps_the_default_step_limit_of_four_times_columns_plus_rows() {
    for name in presets::names() {
        let world = World::new(presets::preset(name).unwrap());
        let lattice = world.lattice();
        let default = 4 * (lattice.cols + lattice.rows);
        for (walk, factor) in [("tabu", 1), ("wander", 16)] {
            let r = plan(
                &world,
                json!({"walk": walk, "ants": 2, "iterations": 1, "threads": 1}),
            );
            assert_eq!(
                r.parameters["max_steps"],
                json!(default * factor),
                "{name} walk {walk}"
            );
            assert!(r.warnings.is_empty(), "{name}: {:?}", r.warnings);
        }
    }
}

#[test]
fn the_default_step_limit_grows_to_twice_the_shortest_route_only_where_it_falls_short() {
    let params = AcoParams::default();
    // 4 x (32 + 32) = 256 covers a route of 128 cells, not one of 129.5
    assert_eq!(params.max_steps_over(256, 128.0, 1024), 256);
    assert_eq!(params.max_steps_over(256, 129.5, 1024), 259);
    // unreachable by the field: the default
    assert_eq!(params.max_steps_over(256, f64::INFINITY, 1024), 256);
    // a tabu walk never makes more moves than the nodes
    assert_eq!(params.max_steps_over(256, 900.0, 1024), 1023);
    // wander: 16 x that, at most MAX_WANDER_STEPS
    let wander = AcoParams {
        walk: antroute_core::planner::aco::AntWalk::Wander,
        ..AcoParams::default()
    };
    assert_eq!(wander.max_steps_over(256, 129.5, 1024), 16 * 259);
    assert_eq!(
        wander.max_steps_over(256, 1e9, usize::MAX),
        antroute_core::planner::aco::MAX_WANDER_STEPS
    );
    // a given limit is kept
    let given = AcoParams {
        max_steps: Some(10),
        ..AcoParams::default()
    };
    assert_eq!(given.max_steps_over(256, 1e6, 1 << 20), 10);
}

#[test]
fn a_given_step_limit_shorter_than_every_route_is_said_in_the_warnings() {
    let world = World::new(presets::preset("paper-four-threats").unwrap());
    let r = plan(
        &world,
        json!({"max_steps": 5, "ants": 2, "iterations": 2, "threads": 1}),
    );
    assert!(!r.feasible);
    let warning = r
        .warnings
        .iter()
        .find(|w| w.starts_with("parameter `max_steps`: 5 moves are too few to reach the target"))
        .unwrap_or_else(|| panic!("{:?}", r.warnings));
    assert!(
        warning.contains("every ant's walk ended at the step limit or a dead end"),
        "{warning}"
    );
    // a limit some route fits in says nothing
    let r = plan(
        &world,
        json!({"max_steps": 200, "ants": 2, "iterations": 2, "threads": 1}),
    );
    assert!(r.warnings.is_empty(), "{:?}", r.warnings);
}

#[test]
fn delta_is_refused_by_name_in_two_dimensions() {
    let world = World::new(presets::preset("paper-four-threats").unwrap());
    let e = planner::plan(&world, "aco", &json!({"delta": 2.0}), 0, &mut NoObserver).unwrap_err();
    assert_eq!(
        e.to_string(),
        "parameter `delta`: the height factor's exponent weighs altitudes over the 3D lattice of \
         a scenario with [terrain]; this scenario plans in 2D (leave delta empty)"
    );
}

#[test]
fn dead_end_pruning_plans_over_terrain_feasibly() {
    let world = World::new(presets::preset("terrain-valley-radar").unwrap());
    let params = json!({"ants": 10, "iterations": 5, "threads": 1});
    let plain = plan(&world, params.clone());
    let mut pruned = params;
    pruned["prune_dead_ends"] = json!(true);
    let pruned = plan(&world, pruned);
    assert!(
        plain.feasible && pruned.feasible,
        "{:?} {:?}",
        plain.status,
        pruned.status
    );
    assert_eq!(pruned.parameters["prune_dead_ends"], json!(true));
}

#[test]
fn the_memory_estimate_over_terrain_counts_the_3d_move_table() {
    let world = World::new(presets::preset("terrain-valley-radar").unwrap());
    let configured = planner::configure("aco", &json!({})).unwrap();
    let estimate = configured.estimated_bytes(&world);
    // at least one f32 weight per (node, slot) of the 3D lattice: cells x layers x 8 headings
    let setup = antroute_core::space3d::Setup3d::from_scenario(world.scenario())
        .unwrap()
        .unwrap();
    let layers =
        antroute_core::space3d::Layers::of(&world.scenario().name, &setup.terrain, &setup.params)
            .unwrap()
            .count;
    let lattice = world.lattice();
    let nodes = (lattice.cell_count() * layers) as u64;
    let headings = lattice.dirs.len() as u64;
    assert!(layers > 1);
    assert!(
        estimate > nodes * headings * 4,
        "{estimate} bytes for {nodes} nodes x {headings} headings"
    );
}
