//! Property tests over random valid scenarios and parameters: every planner returns a route that
//! passes the checker or `no_path`; `optimal` is never longer than the colony's lattice route and
//! finds a route whenever the colony does; the same seed gives the same result; a scenario written
//! to TOML reads back as the same scenario.

use antroute_core::executor::NoObserver;
use antroute_core::planner::{self, Status};
use antroute_core::{Scenario, World};
use proptest::prelude::*;
use serde_json::json;

/// What a random scenario is made of, in map coordinates relative to its lower-left cell.
struct Parts {
    size: u32,
    origin: (i32, i32),
    start: (u32, u32),
    target: (u32, u32),
    radars: Vec<(f64, f64, f64)>,
    /// Quadrilaterals: lower-left corner, width, height, skew of the top edge.
    zones: Vec<(f64, f64, f64, f64, f64)>,
    headings: u32,
    limit: f64,
    /// A start heading, a start heading range, or neither.
    start_rule: (u8, f64, f64),
}

fn scenario_text(p: &Parts) -> String {
    let (ox, oy) = p.origin;
    let at = |x: f64, y: f64| format!("[{}, {}]", x + f64::from(ox), y + f64::from(oy));
    let mut t = format!(
        "name = \"prop\"\nstart = [{}, {}]\ntarget = [{}, {}]\n[map]\ncells = [{s}, {s}]\ncell_km = 3.0\norigin = [{ox}, {oy}]\n[uav]\nheadings = {}\nturn_limit_deg = {}\n",
        i64::from(p.start.0) + i64::from(ox),
        i64::from(p.start.1) + i64::from(oy),
        i64::from(p.target.0) + i64::from(ox),
        i64::from(p.target.1) + i64::from(oy),
        p.headings,
        p.limit,
        s = p.size,
    );
    match p.start_rule {
        (1, h, _) => t += &format!("start_heading_deg = {h}\n"),
        (2, from, span) => t += &format!("start_heading_range_deg = [{from}, {}]\n", from + span),
        _ => {}
    }
    for &(x, y, r) in &p.radars {
        t += &format!("[[radar]]\ncenter = {}\nradius = {r}\n", at(x, y));
    }
    for &(x, y, w, h, skew) in &p.zones {
        t += &format!(
            "[[no_fly]]\npolygon = [{}, {}, {}, {}]\n",
            at(x, y),
            at(x + w, y),
            at(x + w + skew, y + h),
            at(x + skew, y + h)
        );
    }
    t
}

/// Random valid scenarios: radars and no-fly zones anywhere (on the map's edges too), a map
/// origin away from (0, 0), and the three start-heading rules.
fn valid_scenario() -> impl Strategy<Value = Scenario> {
    (
        (10u32..28, (-40i32..40, -40i32..40)),
        (0u32..4, 0u32..4),
        (0u32..4, 0u32..4),
        prop::collection::vec((0.0f64..28.0, 0.0f64..28.0, 0.5f64..3.5), 0..7),
        prop::collection::vec(
            (
                0.0f64..26.0,
                0.0f64..26.0,
                0.5f64..5.0,
                0.5f64..5.0,
                -2.0f64..2.0,
            ),
            0..4,
        ),
        prop_oneof![
            Just((16u32, 30.0)),
            Just((16, 45.0)),
            Just((8, 45.0)),
            Just((8, 90.0))
        ],
        (0u8..3, 0.0f64..360.0, 10.0f64..200.0),
    )
        .prop_filter_map(
            "start and target outside every radar area and zone",
            |((size, origin), s, t, radars, zones, (headings, limit), start_rule)| {
                let parts = Parts {
                    size,
                    origin,
                    start: s,
                    target: (size - 1 - t.0, size - 1 - t.1),
                    radars,
                    zones,
                    headings,
                    limit,
                    start_rule,
                };
                Scenario::from_toml_str(&scenario_text(&parts), "prop.toml").ok()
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
        // starts in the map's corners, radars and no-fly zones on its edges, maps whose origin
        // is not (0, 0) and first moves bound by a start heading, assert every such index in
        // range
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
