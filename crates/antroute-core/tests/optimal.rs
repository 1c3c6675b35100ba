//! The `optimal` planner is the certificate: on scenarios whose shortest lattice route is known by
//! construction it returns exactly that, and no other lattice route antroute produces is shorter.

use antroute_core::executor::NoObserver;
use antroute_core::planner::{self, Status};
use antroute_core::{Scenario, World, presets};
use serde_json::json;

fn world(text: &str) -> World {
    World::new(Scenario::from_toml_str(text, "t.toml").unwrap())
}

fn optimal(world: &World) -> planner::PlanResult {
    planner::plan(world, "optimal", &json!({}), 0, &mut NoObserver).unwrap()
}

const OPEN: &str = "start = [0, 0]\ntarget = [12, 0]\n[map]\ncells = [20, 20]\ncell_km = 3.0\norigin = [-4, -10]\n";

#[test]
fn open_map_gives_the_straight_line() {
    let r = optimal(&world(OPEN));
    assert_eq!(r.status, Status::Found);
    assert_eq!(r.length_cells, Some(12.0));
    assert!(r.headings_deg.iter().all(|&h| h == 0.0));
}

#[test]
fn knight_move_diagonal_is_exact() {
    // (0, 0) to (10, 5) lies on the 16-lattice direction (2, 1): five moves of sqrt(5)
    let text = OPEN.replace("target = [12, 0]", "target = [10, 5]");
    let r = optimal(&world(&text));
    assert!((r.length_cells.unwrap() - 5.0 * 5f64.sqrt()).abs() < 1e-12);
    assert_eq!(r.waypoints.len(), 6);
}

#[test]
fn a_wall_of_radars_with_one_gap_forces_the_route_through_it() {
    // radars of radius 1 every 2 cells on x = 6 close the wall, except where y = 4 is missing:
    // the gap between the radars at y = 2 and y = 6 lets a route pass at y = 4 only
    let mut text = OPEN.to_string();
    for y in (-10..=9).step_by(2).filter(|&y| y != 4) {
        text += &format!("[[radar]]\ncenter = [6, {y}]\nradius = 1.05\n");
    }
    let w = world(&text);
    let r = optimal(&w);
    assert_eq!(r.status, Status::Found);
    assert!(r.feasible);
    let crossing = r
        .waypoints
        .windows(2)
        .find(|s| s[0][0] < 6.0 && s[1][0] >= 6.0)
        .unwrap();
    let y_at_wall = crossing[0][1]
        + (crossing[1][1] - crossing[0][1]) * (6.0 - crossing[0][0])
            / (crossing[1][0] - crossing[0][0]);
    assert!(
        (y_at_wall - 4.0).abs() < 1.0,
        "crosses the wall at y = {y_at_wall}"
    );
    // and the colony, constrained the same way, is never shorter than the certificate
    for seed in 0..3 {
        let aco =
            planner::plan(&w, "aco", &json!({"iterations": 60}), seed, &mut NoObserver).unwrap();
        assert!(aco.feasible);
        assert!(aco.length_cells.unwrap() >= r.length_cells.unwrap() - 1e-9);
    }
}

#[test]
fn closed_wall_proves_no_path() {
    let mut text = OPEN.to_string();
    for y in (-10..=10).step_by(2) {
        text += &format!("[[radar]]\ncenter = [6, {y}]\nradius = 1.05\n");
    }
    let r = optimal(&world(&text));
    assert_eq!(r.status, Status::NoPath);
}

#[test]
fn optimum_of_the_paper_four_threat_scenario() {
    // the 16-heading lattice optimum that later issues quote: 36.87 cells
    let w = World::new(presets::preset("paper-four-threats").unwrap());
    let r = optimal(&w);
    assert!(
        (r.length_cells.unwrap() - 36.8657).abs() < 1e-4,
        "{:?}",
        r.length_cells
    );
    assert!(r.feasible && r.max_turn_deg.unwrap() <= 30.0);
}

#[test]
fn optimal_is_never_longer_than_the_colony_on_any_preset() {
    for name in presets::names() {
        let w = World::new(presets::preset(name).unwrap());
        let best = optimal(&w).length_cells.unwrap();
        for variant in ["paper", "mmas"] {
            let r = planner::plan(
                &w,
                "aco",
                &json!({"variant": variant, "iterations": 50}),
                1,
                &mut NoObserver,
            )
            .unwrap();
            assert!(r.length_cells.unwrap() >= best - 1e-9, "{name} {variant}");
        }
    }
}

#[test]
fn optimal_takes_only_the_time_limit() {
    let w = world(OPEN);
    let e = planner::plan(&w, "optimal", &json!({"ants": 3}), 0, &mut NoObserver).unwrap_err();
    assert_eq!(
        e.to_string(),
        "parameter `ants`: unknown key `ants` (allowed: time_limit_s)"
    );
    let r = planner::plan(
        &w,
        "optimal",
        &json!({"time_limit_s": 60}),
        0,
        &mut NoObserver,
    )
    .unwrap();
    assert!(r.feasible);
    assert_eq!(r.parameters, json!({"time_limit_s": 60.0}));
}
