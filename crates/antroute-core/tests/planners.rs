//! Every planner behind the one interface: on the presets and on generated scenarios each returns
//! a route that keeps its guarantee, or `no_path`; never an error; and `optimal` is never longer
//! than a lattice route.

use antroute_core::executor::{
    Control, IterationStats, NoObserver, Observer, RouteView, Termination,
};
use antroute_core::planner::{self, Guarantee, PLANNERS, Status};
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
        for p in PLANNERS {
            let name = p.name();
            let guarantee = p.configure(&json!({})).unwrap().guarantee();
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
            if guarantee == Guarantee::Feasible {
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
fn the_registry_names_every_planner_once_with_what_it_promises() {
    assert_eq!(
        planner::names(),
        [
            "aco",
            "optimal",
            "astar",
            "theta-star",
            "hybrid-astar",
            "rrt",
            "rrt-star"
        ]
    );
    let feasible: Vec<&str> = PLANNERS
        .iter()
        .filter(|p| p.configure(&json!({})).unwrap().guarantee() == Guarantee::Feasible)
        .map(|p| p.name())
        .collect();
    assert_eq!(feasible, TURN_KEEPING);
    let seeded: Vec<&str> = PLANNERS
        .iter()
        .filter(|p| p.seeded())
        .map(|p| p.name())
        .collect();
    assert_eq!(seeded, ["aco", "rrt", "rrt-star"]);
    // the paper's literal radar weighting promises nothing
    let weigh = planner::configure("aco", &json!({"radar": "weigh"})).unwrap();
    assert_eq!(weigh.guarantee(), Guarantee::Nothing);
    let e = planner::configure("dijkstra", &json!({})).err().unwrap();
    assert_eq!(
        e.to_string(),
        "parameter `planner`: unknown planner `dijkstra`; choose one of aco, optimal, astar, \
         theta-star, hybrid-astar, rrt, rrt-star"
    );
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
    planner::certify(&world, &mut r).unwrap();
    assert_eq!(r.optimal_status, Some(Status::Found));
    let opt = r.optimal_length_km.unwrap();
    assert!((opt - 36.865_679 * 3.0).abs() < 1e-4);
    assert!((r.optimality_gap.unwrap() - (r.length_km.unwrap() / opt - 1.0)).abs() < 1e-12);
    assert!(r.to_json().contains("\"optimality_gap\""));
}

/// Records what a planner shows its observer, and stops it after `stop_after` reports.
#[derive(Default)]
struct Watch {
    reports: Vec<(usize, u64, Option<f64>)>,
    /// Per report, the shown route's length in cells (None without a route).
    route_lengths: Vec<Option<f64>>,
    stop_after: Option<usize>,
}

impl Observer for Watch {
    fn observe_iter(&mut self, stats: &IterationStats, best: Option<RouteView<'_>>) -> Control {
        self.reports
            .push((stats.iteration, stats.steps, stats.best_length_cells));
        self.route_lengths.push(best.map(|r| {
            let points = r.to_points();
            points.windows(2).map(|w| w[0].dist(w[1])).sum()
        }));
        if self.stop_after == Some(self.reports.len()) {
            Control::Stop
        } else {
            Control::Continue
        }
    }
}

#[test]
fn every_iterative_planner_reports_to_the_observer_with_its_best_route() {
    let paper = World::new(presets::preset("paper-four-threats").unwrap());
    let large = World::new(generate::generate(256, (40, 40), 1).unwrap());
    for (world, name, params) in [
        (&paper, "aco", json!({"ants": 10, "iterations": 7})),
        (
            &paper,
            "aco",
            json!({"variant": "paper", "ants": 10, "iterations": 7}),
        ),
        (&paper, "rrt-star", json!({"iterations": 5000})),
        (&large, "hybrid-astar", json!({})),
        (&large, "optimal", json!({})),
    ] {
        let mut watch = Watch::default();
        let r = planner::plan(world, name, &params, 1, &mut watch).unwrap();
        assert!(!watch.reports.is_empty(), "{name}: no report");
        let rounds: Vec<usize> = watch.reports.iter().map(|r| r.0).collect();
        assert_eq!(rounds, (1..=rounds.len()).collect::<Vec<_>>(), "{name}");
        assert!(
            watch.reports.iter().all(|r| r.1 > 0),
            "{name}: work per round"
        );
        // the route shown is the one whose length the figures give
        for (report, shown) in watch.reports.iter().zip(&watch.route_lengths) {
            match (report.2, shown) {
                (Some(l), Some(s)) => assert!((l - s).abs() < 1e-9, "{name}: {l} against {s}"),
                (None, None) => {}
                other => panic!("{name}: length and route disagree: {other:?}"),
            }
        }
        if name == "aco" {
            assert_eq!(watch.reports.len(), 7);
            // the colony's per-iteration table is what the observer saw
            let best: Vec<Option<f64>> = r
                .per_iteration
                .iter()
                .map(|s| s.best_length_cells)
                .collect();
            let seen: Vec<Option<f64>> = watch.reports.iter().map(|r| r.2).collect();
            assert_eq!(best, seen);
            assert!(watch.route_lengths.iter().any(Option::is_some));
        }
        if name == "rrt-star" {
            // 5000 samples: four reports after 1000, 2000, 3000 and 4000; a route by the last
            assert_eq!(watch.reports.len(), 4);
            assert!(watch.route_lengths.last().unwrap().is_some());
        }
        assert_eq!(r.termination.is_some(), name == "aco", "{name}");
    }
}

#[test]
fn a_search_stopped_by_its_observer_says_interrupted_not_no_path_proven() {
    let world = World::new(generate::generate(256, (40, 40), 1).unwrap());
    for name in ["optimal", "hybrid-astar", "rrt-star"] {
        let mut watch = Watch {
            stop_after: Some(1),
            ..Watch::default()
        };
        let params = if name == "rrt-star" {
            json!({"iterations": 50_000})
        } else {
            json!({})
        };
        let r = planner::plan(&world, name, &params, 1, &mut watch).unwrap();
        assert_eq!(watch.reports.len(), 1, "{name}");
        assert_eq!(r.termination, Some(Termination::Interrupted), "{name}");
        assert!(r.to_json().contains(r#""termination":"interrupted""#));
    }
    // run to its end, a search reports no termination, as before
    let r = planner::plan(&world, "optimal", &json!({}), 1, &mut NoObserver).unwrap();
    assert_eq!((r.status, r.termination), (Status::Found, None));
}

/// Reads the colony's pheromone map at every iteration, as a live viewer draws it.
#[derive(Default)]
struct PheromoneWatch {
    maps: Vec<Vec<f64>>,
}

impl Observer for PheromoneWatch {
    fn observe_iter(&mut self, _: &IterationStats, _: Option<RouteView<'_>>) -> Control {
        Control::Continue
    }

    fn observe_iter_with_pheromone(
        &mut self,
        stats: &IterationStats,
        best: Option<RouteView<'_>>,
        pheromone: &dyn Fn() -> Option<Vec<f64>>,
    ) -> Control {
        self.maps.extend(pheromone());
        self.observe_iter(stats, best)
    }
}

#[test]
fn the_colony_shows_its_observer_the_pheromone_of_every_iteration_and_the_last_is_the_results() {
    let world = World::new(presets::preset("paper-four-threats").unwrap());
    let params = json!({"ants": 10, "iterations": 6});
    let mut watch = PheromoneWatch::default();
    let r = planner::plan(&world, "aco", &params, 3, &mut watch).unwrap();
    assert_eq!(watch.maps.len(), 6);
    let [columns, rows] = world.scenario().map.cells;
    assert!(
        watch
            .maps
            .iter()
            .all(|m| m.len() == (columns * rows) as usize)
    );
    // the trail evolves, and the map after the last iteration is the result's
    assert_ne!(watch.maps[0], watch.maps[5]);
    assert_eq!(Some(&watch.maps[5]), r.pheromone.as_ref());
    // watching the pheromone changes nothing of the run
    let unwatched = planner::plan(&world, "aco", &params, 3, &mut NoObserver).unwrap();
    assert_eq!(unwatched.waypoints, r.waypoints);
    assert_eq!(unwatched.per_iteration, r.per_iteration);
}

#[test]
fn every_planner_takes_a_time_limit_and_a_generous_one_changes_nothing() {
    let world = World::new(presets::preset("paper-four-threats").unwrap());
    for p in PLANNERS {
        let name = p.name();
        let free = planner::plan(&world, name, &json!({}), 1, &mut NoObserver).unwrap();
        let timed = planner::plan(
            &world,
            name,
            &json!({"time_limit_s": 3600}),
            1,
            &mut NoObserver,
        )
        .unwrap();
        assert_eq!(timed.waypoints, free.waypoints, "{name}");
        assert_eq!(timed.status, Status::Found, "{name}");
        assert_eq!(timed.termination, free.termination, "{name}");
        assert_eq!(timed.parameters["time_limit_s"], json!(3600.0), "{name}");
        assert_eq!(free.parameters["time_limit_s"], json!(null), "{name}");
        let e = planner::plan(
            &world,
            name,
            &json!({"time_limit_s": 0}),
            1,
            &mut NoObserver,
        )
        .unwrap_err();
        assert_eq!(
            e.to_string(),
            "parameter `time_limit_s`: must be a positive number of seconds up to 1e6, got 0",
            "{name}"
        );
    }
}

#[test]
fn a_planner_past_its_time_limit_says_time_limit_and_keeps_its_guarantee_on_what_it_returns() {
    // far more work than a millisecond on any machine; what is asserted holds however fast it is
    let world = World::new(generate::generate(512, (60, 60), 3).unwrap());
    for p in PLANNERS {
        let name = p.name();
        let params = match name {
            "rrt" | "rrt-star" => json!({"time_limit_s": 1e-3, "iterations": 1_000_000}),
            _ => json!({"time_limit_s": 1e-3}),
        };
        let r = planner::plan(&world, name, &params, 1, &mut NoObserver).unwrap();
        let guarantee = planner::configure(name, &json!({})).unwrap().guarantee();
        let kept = match guarantee {
            Guarantee::Feasible => r.feasible,
            Guarantee::ClearOfThreats => r.threat_violations == 0 && r.no_fly_violations == 0,
            Guarantee::Nothing => true,
        };
        match r.termination {
            Some(Termination::TimeLimit) => {
                // a search's partial route is no route; an anytime sampler returns its best
                if !matches!(name, "rrt-star" | "aco") {
                    assert_eq!(r.status, Status::NoPath, "{name}");
                }
                assert!(r.status == Status::NoPath || kept, "{name}");
                assert!(r.to_json().contains(r#""termination":"time_limit""#));
            }
            // it finished within the limit: a route that keeps its guarantee
            other => {
                assert_ne!(other, Some(Termination::Interrupted), "{name}");
                assert!(r.status == Status::Found && kept, "{name}: {other:?}");
            }
        }
    }
}
