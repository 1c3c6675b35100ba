//! The planner entry over terrain (issue 16): `plan` with `optimal` on a scenario with
//! `[terrain]` plans in 3D and its result carries the 3D checker's figures; a 2D planner flies
//! level there (at `altitude_m`) and the 3D checker accepts its route; the default ceiling is
//! one definition.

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

const LEVEL_PLANNERS: [&str; 5] = ["astar", "theta-star", "hybrid-astar", "rrt", "rrt-star"];

/// The 3D checker's verdict on a level route: every 3D constraint kept, the turn limit aside for
/// the heading-free planners, every waypoint at `altitude`.
fn assert_level_route(r: &planner::PlanResult, altitude: f64) {
    let name = &r.planner;
    assert_eq!(r.status, planner::Status::Found, "{name}");
    let alts = r.altitudes_m.as_ref().unwrap();
    assert_eq!(alts.len(), r.waypoints.len(), "{name}");
    assert!(alts.iter().all(|&z| z == altitude), "{name}: {alts:?}");
    assert_eq!(r.clearance_violations, Some(0), "{name}");
    assert_eq!(r.climb_violations, Some(0), "{name}");
    assert_eq!(r.ceiling_violations, Some(0), "{name}");
    assert_eq!(r.threat_violations, 0, "{name}");
    assert_eq!(r.no_fly_violations + r.bounds_violations, 0, "{name}");
    assert!(
        r.min_agl_m.unwrap() >= 100.0 - 1e-6,
        "{name}: {:?}",
        r.min_agl_m
    );
    assert_eq!(r.parameters["altitude_m"], json!(altitude), "{name}");
    if name == "hybrid-astar" {
        assert!(r.feasible, "{name}");
    }
}

#[test]
fn the_2d_planners_fly_level_over_terrain_and_the_3d_checker_accepts_their_routes() {
    for preset_name in ["terrain-valley-radar", "terrain-ridge"] {
        let world = World::new(preset(preset_name));
        let setup = Setup3d::from_scenario(world.scenario()).unwrap().unwrap();
        let ceiling = space3d::ceiling_m(&world, &setup).unwrap();
        let default = planner::level_flight::default_altitude_m(&setup, ceiling);
        // the lowest layer clear of all terrain
        assert!(
            default >= setup.terrain.max_height() + 100.0 - 1e-6,
            "{preset_name}"
        );
        assert!(default - setup.params.altitude_step_m < setup.terrain.max_height() + 100.0);
        for name in LEVEL_PLANNERS {
            let r = planner::plan(&world, name, &json!({}), 0, &mut NoObserver).unwrap();
            assert_level_route(&r, default);
            // the same world plans again from its kept level world: the same route
            let again = planner::plan(&world, name, &json!({}), 0, &mut NoObserver).unwrap();
            assert_eq!(again.waypoints, r.waypoints, "{name}");
        }
    }
}

#[test]
fn below_the_ridge_the_level_route_goes_around_it_and_too_low_there_is_none() {
    let world = World::new(preset("terrain-ridge"));
    let high = planner::plan(&world, "astar", &json!({}), 0, &mut NoObserver).unwrap();
    // 300 m: the ridge (up to 1250 m) and its saddle (about 390 m) are obstacles, its ends at
    // the map's edges (about 135 m) are not
    let low = planner::plan(
        &world,
        "astar",
        &json!({"altitude_m": 300.0}),
        0,
        &mut NoObserver,
    )
    .unwrap();
    assert_level_route(&low, 300.0);
    let ys: Vec<f64> = low.waypoints.iter().map(|w| w[1].abs()).collect();
    assert!(ys.iter().copied().fold(0.0, f64::max) > 18.0, "{ys:?}");
    // at the default altitude the radars east of the ridge already push the route to y = 17;
    // below the crest it must go round the ridge's end, further (68.0 km against 60.4 km)
    assert!(low.length_km.unwrap() > high.length_km.unwrap() + 5.0);
    // crossing x = 0 only beyond the ridge's peaks
    for w in low.waypoints.windows(2) {
        if w[0][0] * w[1][0] <= 0.0 {
            assert!(w[0][1].abs() > 18.0, "{w:?}");
        }
    }
    // 120 m is below the ground (50 m) plus the clearance (100 m) everywhere: no route, no error
    for name in LEVEL_PLANNERS {
        let r = planner::plan(
            &world,
            name,
            &json!({"altitude_m": 120.0}),
            0,
            &mut NoObserver,
        )
        .unwrap();
        assert_eq!(r.status, planner::Status::NoPath, "{name}");
        assert!(r.altitudes_m.is_none() && r.waypoints.is_empty(), "{name}");
    }
}

#[test]
fn altitude_m_is_refused_above_the_ceiling_without_terrain_and_for_the_3d_planners() {
    let world = World::new(preset("terrain-ridge"));
    let e = planner::plan(
        &world,
        "astar",
        &json!({"altitude_m": 2500.0}),
        0,
        &mut NoObserver,
    )
    .unwrap_err();
    assert_eq!(
        e.to_string(),
        "parameter `altitude_m`: 2500 m is above the ceiling of scenario `terrain-ridge`, 2000 m \
         (uav.ceiling_m): use an altitude at most the ceiling"
    );
    let e = planner::plan(
        &world,
        "rrt",
        &json!({"altitude_m": "low"}),
        0,
        &mut NoObserver,
    )
    .unwrap_err();
    assert_eq!(
        e.to_string(),
        "parameter `altitude_m`: must be a number from -500 to 30000 m above sea level, got \"low\""
    );
    let e = planner::plan(
        &world,
        "aco",
        &json!({"altitude_m": 900.0}),
        0,
        &mut NoObserver,
    )
    .unwrap_err();
    assert!(
        e.to_string().starts_with(
            "parameter `altitude_m`: planner `aco` chooses its altitudes over the 3D lattice"
        ),
        "{e}"
    );
    let flat = World::new(preset("paper-four-threats"));
    let e = planner::plan(
        &flat,
        "astar",
        &json!({"altitude_m": 900.0}),
        0,
        &mut NoObserver,
    )
    .unwrap_err();
    assert!(
        e.to_string()
            .starts_with("parameter `altitude_m`: scenario `paper-four-threats` has no [terrain]"),
        "{e}"
    );
    // without terrain and without altitude_m: the 2D planners plan as before, no 3D keys
    let r = planner::plan(&flat, "astar", &json!({}), 0, &mut NoObserver).unwrap();
    assert!(r.altitudes_m.is_none());
    assert_eq!(r.parameters, json!({"time_limit_s": null}));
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

/// The golden file of the 3D colony's results for its seeds, one record per plan: what a plan
/// gives back that its seed fixes (waypoints, altitudes, length, steps, the per-iteration record,
/// the trail's peak, and the pheromone map as its size, sum and FNV-1a of its bits). After a
/// change meant to change these routes (said in its commit), regenerate it with
/// `ANTROUTE_BLESS=1 cargo test -p antroute-core --test plan3d the_3d_colony_gives` and review
/// the diff.
const GOLDEN: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/tests/golden/plan3d_colony.json"
);

/// One record of the golden file, as `(key, value)` pairs in order.
fn colony_record(
    scenario: &str,
    params: &serde_json::Value,
    seed: u64,
    r: &planner::PlanResult,
) -> Vec<(&'static str, serde_json::Value)> {
    let trail = r.pheromone.as_deref().unwrap_or_default();
    let mut bits = 0xcbf2_9ce4_8422_2325u64;
    for v in trail {
        for b in v.to_bits().to_le_bytes() {
            bits = (bits ^ u64::from(b)).wrapping_mul(0x100_0000_01b3);
        }
    }
    vec![
        ("scenario", json!(scenario)),
        ("params", params.clone()),
        ("seed", json!(seed)),
        ("waypoints", json!(r.waypoints)),
        ("altitudes_m", json!(r.altitudes_m)),
        ("length_cells", json!(r.length_cells)),
        ("steps_total", json!(r.steps_total)),
        ("per_iteration", json!(r.per_iteration)),
        ("pheromone_max", json!(r.pheromone_max)),
        (
            "pheromone",
            json!({"values": trail.len(), "sum": trail.iter().sum::<f64>(),
                   "fnv1a_bits": format!("{bits:016x}")}),
        ),
    ]
}

/// The records as JSON text, one key of a record per line (the values compact), so that a
/// changed route shows as the lines it changes.
fn golden_text(records: &[Vec<(&'static str, serde_json::Value)>]) -> String {
    let objects: Vec<String> = records
        .iter()
        .map(|record| {
            let lines: Vec<String> = record
                .iter()
                .map(|(k, v)| format!("    \"{k}\": {v}"))
                .collect();
            format!("  {{\n{}\n  }}", lines.join(",\n"))
        })
        .collect();
    format!("[\n{}\n]\n", objects.join(",\n"))
}

#[test]
fn the_3d_colony_gives_the_golden_routes_and_trail_for_its_seeds_on_a_fresh_and_a_warm_world() {
    // pinned on main before the 3D colony's tables were kept between plans, its trail filled
    // lazily and its step made to weigh only the open slots: every result of a seed stays the
    // same bit for bit, on a fresh world and on a warm one that has planned before
    let scenarios = [
        ("terrain-ridge", preset("terrain-ridge")),
        (
            "generate_terrain(48, (4, 8), 3)",
            antroute_core::generate::generate_terrain(48, (4, 8), 3).unwrap(),
        ),
    ];
    let configs = [
        json!({"refine": false, "ants": 10, "iterations": 25}),
        json!({"variant": "paper", "refine": false, "ants": 10, "iterations": 15}),
        json!({"ants": 10, "iterations": 15}),
    ];
    let mut records = Vec::new();
    for (name, scenario) in scenarios {
        let warm = World::new(scenario.clone());
        for params in &configs {
            for seed in 0..2 {
                let fresh = World::new(scenario.clone());
                let cold = planner::plan(&fresh, "aco", params, seed, &mut NoObserver).unwrap();
                let again = planner::plan(&warm, "aco", params, seed, &mut NoObserver).unwrap();
                assert_eq!(again.waypoints, cold.waypoints, "{params} seed {seed}");
                assert_eq!(again.pheromone, cold.pheromone, "{params} seed {seed}");
                let record = colony_record(name, params, seed, &cold);
                assert_eq!(
                    colony_record(name, params, seed, &again),
                    record,
                    "{params} seed {seed}: the warm world's result"
                );
                records.push(record);
            }
        }
    }
    let text = golden_text(&records);
    if std::env::var_os("ANTROUTE_BLESS").is_some() {
        std::fs::create_dir_all(std::path::Path::new(GOLDEN).parent().unwrap()).unwrap();
        std::fs::write(GOLDEN, &text).unwrap();
    }
    let golden = std::fs::read_to_string(GOLDEN).unwrap();
    // the golden file is JSON (any reader can take it), and the results are its text exactly
    serde_json::from_str::<serde_json::Value>(&golden).unwrap();
    if let Some((k, (want, got))) = golden
        .lines()
        .zip(text.lines())
        .enumerate()
        .find(|(_, (a, b))| a != b)
    {
        panic!(
            "{GOLDEN}:{}: the results differ from the golden file\n  golden: {want}\n  now:    {got}",
            k + 1
        );
    }
    assert_eq!(golden.lines().count(), text.lines().count(), "{GOLDEN}");
}

#[test]
fn the_3d_colony_with_its_local_improvement_gives_the_same_result_on_any_number_of_threads() {
    // restarts give the improvement several routes (the colony's and each epoch's best), which a
    // team of threads shares out: the chosen route must not depend on who improved which
    let world = World::new(preset("terrain-ridge"));
    let mut restarted = 0;
    for seed in 0..3 {
        let run = |threads: usize| {
            let params =
                json!({"ants": 8, "iterations": 30, "restart_after": 4, "threads": threads});
            planner::plan(&world, "aco", &params, seed, &mut NoObserver).unwrap()
        };
        let one = run(1);
        assert!(one.feasible, "seed {seed}");
        restarted += usize::from(one.restarts.unwrap() > 0);
        for threads in [2, 3] {
            let other = run(threads);
            assert_eq!(other.threads, threads);
            assert_eq!(
                one.waypoints, other.waypoints,
                "seed {seed}, {threads} threads"
            );
            assert_eq!(
                one.altitudes_m, other.altitudes_m,
                "seed {seed}, {threads} threads"
            );
            assert_eq!(
                one.length_km.map(f64::to_bits),
                other.length_km.map(f64::to_bits),
                "seed {seed}, {threads} threads"
            );
        }
    }
    assert!(
        restarted > 0,
        "no run restarted: the test would not share out routes"
    );
}
