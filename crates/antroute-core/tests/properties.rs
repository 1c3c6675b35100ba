//! Property tests over random valid scenarios and parameters: every planner returns a route that
//! passes the checker or `no_path`; `optimal` is never longer than the colony's lattice route and
//! finds a route whenever the colony does, and the colony proves the target unreachable exactly
//! when `optimal` finds no route; the same seed gives the same result; a scenario written
//! to TOML reads back as the same scenario; the colony keeps its guarantees with every parameter at
//! the corners of its range (alpha, beta, gamma 0 to 20, rho 1 down to 5e-324, Q and tau0 5e-324
//! to 1e100, p_best next to 0 and 1, rho x iterations from 5e-324 to 400, both variants and
//! pheromone layouts, one or two threads).
//!
//! Run them in debug builds (every unchecked index of the walk is asserted) and in release builds
//! (`cargo test --release -p antroute-core --test properties`: the optimised walk, whose checked
//! invariant turns a bad move into an internal error); `PROPTEST_CASES=n` runs n cases each
//! instead of 48.

use antroute_core::executor::{NoObserver, Termination};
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

/// An exponent (alpha, beta, gamma) from its range [0, 20], often at a corner.
fn corner_exponent() -> impl Strategy<Value = f64> {
    prop_oneof![
        Just(0.0),
        Just(5e-324),
        Just(1.0),
        Just(10.0),
        Just(20.0),
        0.0f64..=20.0
    ]
}

/// Q or tau0 from its range (0, 1e100], often at a corner.
fn corner_amount() -> impl Strategy<Value = f64> {
    prop_oneof![
        Just(1e100),
        Just(5e-324),
        Just(1e-308),
        Just(1.0),
        Just(1e16),
        Just(1e40),
        (-308.0f64..100.0).prop_map(|e| 10f64.powf(e))
    ]
}

/// 48 cases, or `PROPTEST_CASES`.
fn cases() -> u32 {
    std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|n| n.parse().ok())
        .unwrap_or(48)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: cases(), ..ProptestConfig::default() })]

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
        // the colony proves the target unreachable before it runs exactly when the exact search
        // finds no route: a colony that gave up on a reachable target cannot pass as the proof
        prop_assert_eq!(
            aco.termination == Some(Termination::Unreachable),
            opt.status == Status::NoPath
        );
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
    fn the_colony_keeps_its_guarantees_at_the_corners_of_every_parameter(
        scenario in valid_scenario(),
        ants in 1usize..6,
        // with rho below: rho x iterations from 5e-324 to 400
        iterations in prop_oneof![1usize..4, 100usize..400],
        alpha in corner_exponent(),
        beta in corner_exponent(),
        gamma in corner_exponent(),
        rho in prop_oneof![Just(1.0), Just(5e-324), Just(1e-300), Just(1e-17),
                           Just(1.0 - 1e-16), 1e-6f64..1.0],
        q in corner_amount(),
        tau0 in corner_amount(),
        p_best in prop_oneof![Just(5e-324), Just(1e-300), Just(1.0 - f64::EPSILON / 2.0),
                              1e-3f64..0.999],
        variant in prop_oneof![Just("mmas"), Just("paper")],
        pheromone in prop_oneof![Just("cell"), Just("move")],
        heuristic in prop_oneof![Just("original"), Just("improved"), Just("geodesic"),
                                 Just("progress")],
        radar in prop_oneof![Just("forbid"), Just("weigh")],
        (restart_after, best_so_far_every) in (0usize..5, 1usize..4),
        seed in 0u64..1000,
    ) {
        // tau^alpha overflowed for Q >= 1e16 with alpha 10 (issue 14), and the roulette then
        // drew blocked or off-map moves: in debug builds the walk's index assertions, and in
        // release builds its checked invariant (an internal error), catch any such draw
        let world = World::new(scenario);
        let params = json!({"variant": variant, "ants": ants, "iterations": iterations,
                            "alpha": alpha, "beta": beta, "gamma": gamma, "rho": rho, "q": q,
                            "tau0": tau0, "p_best": p_best, "pheromone": pheromone,
                            "heuristic": heuristic, "radar": radar,
                            "restart_after": restart_after,
                            "best_so_far_every": best_so_far_every, "threads": 1});
        let r = planner::plan(&world, "aco", &params, seed, &mut NoObserver)
            .map_err(|e| TestCaseError::fail(format!("{e} with {params}")))?;
        if r.status == Status::Found && radar == "forbid" {
            prop_assert!(r.feasible, "{:?}", r.waypoints);
        }
        prop_assert!(r.pheromone_max.is_none_or(f64::is_finite), "{:?}", r.pheromone_max);
        // two threads (a team) give the same result
        let mut two = params.clone();
        two["threads"] = json!(2);
        let again = planner::plan(&world, "aco", &two, seed, &mut NoObserver).unwrap();
        prop_assert_eq!(&r.waypoints, &again.waypoints);
        prop_assert_eq!(&r.per_iteration, &again.per_iteration);
    }

    /// The colony's reachability proof, depth first down the distance field
    /// (`Lattice::reachable_guided`), gives the breadth-first search's answer from any start
    /// cell, radar areas kept out of or not.
    #[test]
    fn the_guided_reachability_proof_gives_the_breadth_first_answer(
        s in valid_scenario(),
        starts in prop::collection::vec((0.0f64..1.0, 0.0f64..1.0), 12),
    ) {
        let world = World::new(s);
        let lattice = world.lattice();
        let target = world.target_index();
        let guide = antroute_core::distance_field::distances_to(lattice, target);
        let (mut reachable, mut unreachable) = (0, 0);
        for (fx, fy) in starts {
            let x = (fx * lattice.cols as f64) as usize;
            let y = (fy * lattice.rows as f64) as usize;
            let start = y * lattice.cols + x;
            if start == target {
                continue;
            }
            for avoid in [true, false] {
                let bfs = lattice.reachable(start, target, avoid);
                let guided = lattice.reachable_guided(start, target, avoid, &guide, &|| false);
                prop_assert_eq!(guided, Some(bfs), "start {} avoid {}", start, avoid);
                if bfs { reachable += 1 } else { unreachable += 1 }
            }
        }
        prop_assert!(reachable + unreachable > 0);
    }

    #[test]
    fn scenarios_survive_a_toml_round_trip(s in valid_scenario()) {
        let back = Scenario::from_toml_str(&s.to_toml(), "back.toml").unwrap();
        prop_assert_eq!(s, back);
    }
}

/// Plans the issue's parameters on `paper-four-threats` over 40 seeds: every plan returns a
/// result (never an internal error, a crash or a non-lattice move) with a feasible route, no
/// shorter than the optimum: the exact search proves a route exists, so `no_path` is a failure.
fn issue_command_holds(params: serde_json::Value) {
    let world = World::new(antroute_core::presets::preset("paper-four-threats").unwrap());
    let optimum = planner::plan(&world, "optimal", &json!({}), 0, &mut NoObserver).unwrap();
    assert_eq!(
        optimum.status,
        Status::Found,
        "the exact search finds a route"
    );
    let shortest = optimum.length_cells.unwrap();
    for seed in 0..40 {
        let r = planner::plan(&world, "aco", &params, seed, &mut NoObserver)
            .unwrap_or_else(|e| panic!("seed {seed}: {e}"));
        assert_eq!(r.status, Status::Found, "seed {seed}: no route");
        assert!(r.feasible, "seed {seed}: {:?} infeasible", r.waypoints);
        let length = r.length_cells.unwrap();
        assert!(
            length >= shortest - 1e-9,
            "seed {seed}: {length} < {shortest}"
        );
        assert!(r.pheromone_max.is_some_and(f64::is_finite), "seed {seed}");
    }
}

#[test]
fn issue_14_alpha_10_rho_1_q_1e40_plans_every_seed() {
    // `antroute plan paper-four-threats --variant paper --alpha 10 --rho 1 --q 1e40`: tau^alpha
    // overflowed, the roulette picked blocked or off-map slots, and unchecked writes corrupted
    // the heap (seed 0 segfaulted, seed 2 aborted)
    issue_command_holds(json!({"variant": "paper", "alpha": 10, "rho": 1, "q": 1e40}));
}

#[test]
fn issue_14_alpha_20_rho_1_q_1e100_plans_every_seed() {
    issue_command_holds(json!({"variant": "paper", "alpha": 20, "rho": 1, "q": 1e100}));
}
