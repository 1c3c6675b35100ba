//! The planner entry over terrain (issue 16): `plan` with `optimal` on a scenario with
//! `[terrain]` plans in 3D and its result carries the 3D checker's figures; a 2D-only planner is
//! refused there naming the planners that plan in 3D; the default ceiling is one definition.

use antroute_core::executor::NoObserver;
use antroute_core::planner;
use antroute_core::space3d::{self, Setup3d};
use antroute_core::{Scenario, World, presets};
use serde_json::json;

fn preset(name: &str) -> Scenario {
    presets::preset(name).unwrap()
}

#[test]
fn optimal_on_a_terrain_preset_plans_in_3d_and_reports_the_3d_figures() {
    let world = World::new(preset("terrain-valley-radar"));
    let r = planner::plan(&world, "optimal", &json!({}), 0, &mut NoObserver).unwrap();
    assert!(r.feasible);
    let altitudes = r.altitudes_m.as_ref().unwrap();
    let agl = r.agl_m.as_ref().unwrap();
    assert_eq!(altitudes.len(), r.waypoints.len());
    assert_eq!(agl.len(), r.waypoints.len());
    assert_eq!(r.clearance_violations, Some(0));
    assert_eq!(r.climb_violations, Some(0));
    assert_eq!(r.ceiling_violations, Some(0));
    assert_eq!(r.threat_violations, 0);
    // the valley's radar is passed inside its 2D circle, in the rim's shadow
    assert_eq!(r.masked_crossings, Some(1));
    assert!(r.min_agl_m.unwrap() >= 100.0 - 1e-6, "{:?}", r.min_agl_m);
    // the result is the 3D optimum, measured by the checker
    let setup = Setup3d::from_scenario(world.scenario()).unwrap().unwrap();
    let space3d::Planned3d::Found(route) = space3d::optimal(&world, &setup, || true).unwrap()
    else {
        panic!("a route exists")
    };
    assert_eq!(&route.altitudes_m, altitudes);
    assert!((r.length_km.unwrap() - route.cost).abs() < 1e-9);
    let text = r.to_json();
    for key in [
        "\"altitudes_m\"",
        "\"agl_m\"",
        "\"min_agl_m\"",
        "\"mean_agl_m\"",
        "\"masked_crossings\"",
        "\"clearance_violations\"",
        "\"climb_violations\"",
        "\"ceiling_violations\"",
    ] {
        assert!(text.contains(key), "{key}");
    }
    // certified by itself: gap 0
    let mut r = r;
    planner::certify(&world, &mut r).unwrap();
    assert!(r.optimality_gap.unwrap().abs() < 1e-12);
}

#[test]
fn a_2d_result_carries_none_of_the_3d_keys() {
    let world = World::new(preset("paper-four-threats"));
    let r = planner::plan(&world, "optimal", &json!({}), 0, &mut NoObserver).unwrap();
    let text = r.to_json();
    for key in [
        "altitudes_m",
        "agl_m",
        "masked_crossings",
        "climb_violations",
    ] {
        assert!(!text.contains(key), "{key}");
    }
}

#[test]
fn a_2d_only_planner_is_refused_on_a_terrain_scenario() {
    let world = World::new(preset("terrain-ridge"));
    for name in ["astar", "theta-star", "hybrid-astar", "rrt", "rrt-star"] {
        let e = planner::plan(&world, name, &json!({}), 0, &mut NoObserver).unwrap_err();
        assert!(
            e.to_string().starts_with(&format!(
                "parameter `planner`: planner `{name}` plans in 2D only and scenario \
                 `terrain-ridge` has [terrain]; use `"
            )),
            "{e}"
        );
        assert!(e.to_string().contains("`optimal`"), "{e}");
    }
}

#[test]
fn the_default_ceiling_is_the_lowest_layer_clear_of_all_terrain_on_both_sides() {
    for name in ["terrain-valley-radar", "terrain-ridge"] {
        let mut s = preset(name);
        s.uav.ceiling_m = None;
        let world = World::new(s.clone());
        let setup = Setup3d::from_scenario(&s).unwrap().unwrap();
        let h = setup.terrain.heights();
        let low = h.iter().fold(f64::INFINITY, |m, &v| m.min(f64::from(v)));
        let high = setup.terrain.max_height();
        let layers = space3d::ceiling_m(&world, &setup).unwrap();
        assert_eq!(s.uav.ceiling_m(low, high), layers, "{name}");
        // on a layer, clear of the highest ground, and the lowest such layer
        let clearance = s.uav.min_clearance_m();
        let step = s.uav.altitude_step_m();
        assert!(layers >= high + clearance - 1e-6, "{name}");
        assert!(layers - step < high + clearance, "{name}");
    }
}

#[test]
fn the_colony_plans_in_3d_over_terrain_and_its_routes_pass_the_3d_checker() {
    // a small budget on the valley, the paper's (50 ants x 200 iterations) over the ridge
    for (name, params) in [
        (
            "terrain-valley-radar",
            json!({"ants": 20, "iterations": 40}),
        ),
        ("terrain-ridge", json!({})),
    ] {
        let world = World::new(preset(name));
        let optimum = planner::plan(&world, "optimal", &json!({}), 0, &mut NoObserver)
            .unwrap()
            .length_km
            .unwrap();
        for seed in 0..2 {
            let r = planner::plan(&world, "aco", &params, seed, &mut NoObserver).unwrap();
            // `plan` has already judged it with both checkers (a rejection is an error)
            assert!(r.feasible, "{name} seed {seed}");
            assert_eq!(r.altitudes_m.as_ref().unwrap().len(), r.waypoints.len());
            assert_eq!(r.clearance_violations, Some(0));
            assert!(r.length_km.unwrap() >= optimum - 1e-9, "{name} seed {seed}");
            assert_eq!(r.parameters["delta"], json!(1.0));
            let again = planner::plan(&world, "aco", &params, seed, &mut NoObserver).unwrap();
            assert_eq!(again.waypoints, r.waypoints);
            assert_eq!(again.altitudes_m, r.altitudes_m);
        }
    }
}
