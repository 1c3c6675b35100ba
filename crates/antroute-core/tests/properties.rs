//! Property tests over random valid scenarios and parameters: every planner returns a route that
//! passes the checker or `no_path`; `optimal` is never longer than the colony's lattice route and
//! finds a route whenever the colony does; the same seed gives the same result; a scenario written
//! to TOML reads back as the same scenario.

use antroute_core::executor::NoObserver;
use antroute_core::planner::{self, Status};
use antroute_core::{Scenario, World};
use proptest::prelude::*;
use serde_json::json;

fn scenario_text(
    size: u32,
    start: (u32, u32),
    target: (u32, u32),
    radars: &[(f64, f64, f64)],
    headings: u32,
    limit: f64,
) -> String {
    let mut t = format!(
        "name = \"prop\"\nstart = [{}, {}]\ntarget = [{}, {}]\n[map]\ncells = [{size}, {size}]\ncell_km = 3.0\norigin = [0, 0]\n[uav]\nheadings = {headings}\nturn_limit_deg = {limit}\n",
        start.0, start.1, target.0, target.1
    );
    for (x, y, r) in radars {
        t += &format!("[[radar]]\ncenter = [{x}, {y}]\nradius = {r}\n");
    }
    t
}

fn valid_scenario() -> impl Strategy<Value = Scenario> {
    (
        10u32..28,
        (0u32..4, 0u32..4),
        (0u32..4, 0u32..4),
        prop::collection::vec((0.0f64..28.0, 0.0f64..28.0, 0.5f64..3.5), 0..7),
        prop_oneof![
            Just((16u32, 30.0)),
            Just((16, 45.0)),
            Just((8, 45.0)),
            Just((8, 90.0))
        ],
    )
        .prop_filter_map(
            "start and target outside every radar area",
            |(size, s, t, radars, (h, l))| {
                let target = (size - 1 - t.0, size - 1 - t.1);
                Scenario::from_toml_str(&scenario_text(size, s, target, &radars, h, l), "prop.toml")
                    .ok()
            },
        )
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    #[test]
    fn planners_keep_their_guarantees(
        scenario in valid_scenario(),
        ants in 3usize..15,
        iterations in 3usize..25,
        alpha in 0.0f64..3.0,
        beta in 0.0f64..6.0,
        rho in 0.05f64..1.0,
        variant in prop_oneof![Just("mmas"), Just("paper")],
        pheromone in prop_oneof![Just("cell"), Just("move")],
        seed in 0u64..1000,
    ) {
        // the colony's walk reads its tables without bounds checks; these debug-build runs, with
        // starts in the map's corners and radars on its edges, assert every such index in range
        let world = World::new(scenario);
        let params = json!({"variant": variant, "ants": ants, "iterations": iterations,
                            "alpha": alpha, "beta": beta, "rho": rho, "pheromone": pheromone});
        let aco = planner::plan(&world, "aco", &params, seed, &mut NoObserver).unwrap();
        let opt = planner::plan(&world, "optimal", &json!({}), 0, &mut NoObserver).unwrap();
        if aco.status == Status::Found {
            prop_assert!(aco.feasible);
            prop_assert_eq!(opt.status, Status::Found);
            prop_assert!(opt.length_cells.unwrap() <= aco.length_cells.unwrap() + 1e-9);
        }
        if opt.status == Status::NoPath {
            prop_assert_eq!(aco.status, Status::NoPath);
        } else {
            prop_assert!(opt.feasible);
        }
        for (name, p) in [("astar", json!({})), ("theta-star", json!({})),
                          ("hybrid-astar", json!({"max_expansions": 20000})),
                          ("rrt", json!({"iterations": 400})), ("rrt-star", json!({"iterations": 300}))] {
            let r = planner::plan(&world, name, &p, seed, &mut NoObserver).unwrap();
            if r.status == Status::Found {
                prop_assert_eq!((r.threat_violations, r.no_fly_violations, r.bounds_violations), (0, 0, 0));
                prop_assert_eq!(r.feasible, r.turn_violations == 0);
            }
        }
        let again = planner::plan(&world, "aco", &params, seed, &mut NoObserver).unwrap();
        prop_assert_eq!(aco.waypoints, again.waypoints);
        prop_assert_eq!(aco.per_iteration, again.per_iteration);
    }

    #[test]
    fn scenarios_survive_a_toml_round_trip(s in valid_scenario()) {
        let back = Scenario::from_toml_str(&s.to_toml(), "back.toml").unwrap();
        prop_assert_eq!(s, back);
    }
}
