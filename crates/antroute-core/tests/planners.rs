//! Every planner behind the one interface: on the presets and on generated scenarios each returns
//! a route that keeps its guarantee, or `no_path`; never an error; and `optimal` is never longer
//! than a lattice route.

use antroute_core::executor::NoObserver;
use antroute_core::planner::{self, PLANNERS, Status};
use antroute_core::{World, generate, presets};
use serde_json::json;

/// Planners that honour the turn limit, so that every route they return is fully feasible.
const TURN_KEEPING: [&str; 3] = ["aco", "optimal", "hybrid-astar"];

fn worlds() -> Vec<World> {
    let mut out: Vec<World> = presets::names()
        .into_iter()
        .map(|n| World::new(presets::preset(n).unwrap()))
        .collect();
    out.extend((0..8).map(|seed| World::new(generate::generate(32, (4, 8), seed).unwrap())));
    out
}

#[test]
fn every_planner_keeps_its_guarantee_or_says_no_path() {
    for world in worlds() {
        let optimum = planner::plan(&world, "optimal", &json!({}), 0, &mut NoObserver).unwrap();
        assert_eq!(optimum.status, Status::Found, "{}", world.scenario().name);
        for &name in PLANNERS {
            let r = planner::plan(&world, name, &json!({}), 3, &mut NoObserver).unwrap();
            let tag = format!("{} / {name}", world.scenario().name);
            if r.status == Status::NoPath {
                assert!(r.waypoints.is_empty(), "{tag}");
                continue;
            }
            assert_eq!(
                (
                    r.threat_violations,
                    r.no_fly_violations,
                    r.bounds_violations
                ),
                (0, 0, 0),
                "{tag}"
            );
            if TURN_KEEPING.contains(&name) {
                assert!(r.feasible, "{tag}: {r:?}");
            }
            assert_eq!(r.feasible, r.turn_violations == 0, "{tag}");
        }
        let aco = planner::plan(&world, "aco", &json!({}), 5, &mut NoObserver).unwrap();
        assert_eq!(aco.status, Status::Found, "{}", world.scenario().name);
        assert!(aco.length_cells.unwrap() >= optimum.length_cells.unwrap() - 1e-9);
    }
}

#[test]
fn grid_astar_ignores_heading_and_reports_its_turns() {
    let world = World::new(presets::preset("paper-four-threats").unwrap());
    let r = planner::plan(&world, "astar", &json!({}), 0, &mut NoObserver).unwrap();
    assert_eq!(r.status, Status::Found);
    assert!(r.turn_violations > 0 && !r.feasible);
    assert_eq!(r.max_turn_deg, Some(45.0));
}

#[test]
fn continuous_planners_leave_the_lattice_and_may_beat_its_optimum() {
    let world = World::new(presets::preset("paper-four-threats").unwrap());
    let lattice = planner::plan(&world, "optimal", &json!({}), 0, &mut NoObserver).unwrap();
    let theta = planner::plan(&world, "theta-star", &json!({}), 0, &mut NoObserver).unwrap();
    let hybrid = planner::plan(&world, "hybrid-astar", &json!({}), 0, &mut NoObserver).unwrap();
    let lattice = lattice.length_cells.expect("optimal finds a route");
    let theta = theta.length_cells.expect("theta-star finds a route");
    assert!(theta < lattice, "{theta} {lattice}");
    assert!(hybrid.feasible);
    let hybrid = hybrid.length_cells.expect("hybrid-astar finds a route");
    assert!(hybrid < lattice, "{hybrid} {lattice}");
}

#[test]
fn sampling_planners_are_seeded() {
    let world = World::new(presets::preset("paper-three-threats").unwrap());
    for name in ["rrt", "rrt-star"] {
        let params = json!({"iterations": 1500});
        let a = planner::plan(&world, name, &params, 4, &mut NoObserver).unwrap();
        let b = planner::plan(&world, name, &params, 4, &mut NoObserver).unwrap();
        let c = planner::plan(&world, name, &params, 5, &mut NoObserver).unwrap();
        assert_eq!(a.waypoints, b.waypoints, "{name}");
        assert_ne!(a.waypoints, c.waypoints, "{name}");
    }
}

#[test]
fn sampling_planner_out_of_iterations_says_no_path() {
    let world = World::new(presets::preset("paper-four-threats").unwrap());
    let r = planner::plan(&world, "rrt", &json!({"iterations": 3}), 1, &mut NoObserver).unwrap();
    assert_eq!(r.status, Status::NoPath);
}

#[test]
fn certify_adds_the_optimum_and_the_gap() {
    let world = World::new(presets::preset("paper-four-threats").unwrap());
    let mut r = planner::plan(
        &world,
        "aco",
        &json!({"variant": "paper"}),
        1,
        &mut NoObserver,
    )
    .unwrap();
    planner::certify(&world, &mut r);
    assert_eq!(r.optimal_status, Some(Status::Found));
    let opt = r.optimal_length_km.unwrap();
    assert!((opt - 36.865_679 * 3.0).abs() < 1e-4);
    assert!((r.optimality_gap.unwrap() - (r.length_km.unwrap() / opt - 1.0)).abs() < 1e-12);
    assert!(r.to_json().contains("\"optimality_gap\""));
}
