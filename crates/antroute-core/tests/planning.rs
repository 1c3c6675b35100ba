//! What a user relies on from the ant colony: feasible routes on every preset, the straight line
//! without threats, identical results for the same seed, and a quick `no_path` when none exists.

use antroute_core::executor::{
    Control, IterationStats, NoObserver, Observer, RouteView, Termination,
};
use antroute_core::planner::{self, PathSource, Status};
use antroute_core::{Scenario, World, presets};
use serde_json::json;

fn plan(world: &World, params: serde_json::Value, seed: u64) -> planner::PlanResult {
    planner::plan(world, "aco", &params, seed, &mut NoObserver).unwrap()
}

#[test]
fn every_preset_gives_a_feasible_route_for_five_seeds_at_the_paper_budget() {
    for name in presets::names() {
        let world = World::new(presets::preset(name).unwrap());
        for seed in 1..=5 {
            let r = plan(&world, json!({"ants": 50, "iterations": 200}), seed);
            eprintln!(
                "{name} seed {seed}: {:?} {:.3} cells, source {:?}, steps {} (first {}), {:.2} ms",
                r.status,
                r.length_cells.unwrap_or(f64::NAN),
                r.path_source,
                r.steps_total.unwrap(),
                r.steps_first_iteration.unwrap(),
                r.elapsed_ms
            );
            assert_eq!(r.status, Status::Found, "{name} seed {seed}");
            assert!(r.feasible, "{name} seed {seed}");
            assert_eq!((r.turn_violations, r.threat_violations), (0, 0));
            assert!(r.max_turn_deg.unwrap() <= 30.0);
            assert_eq!(
                r.waypoints.first(),
                Some(&[
                    world.scenario().start[0] as f64,
                    world.scenario().start[1] as f64
                ])
            );
            assert_eq!(
                r.waypoints.last(),
                Some(&[
                    world.scenario().target[0] as f64,
                    world.scenario().target[1] as f64
                ])
            );
        }
    }
}

#[test]
fn threat_free_route_is_the_straight_line() {
    let world = World::new(presets::preset("paper-threat-free").unwrap());
    for seed in 1..=5 {
        let r = plan(&world, json!({"ants": 50, "iterations": 200}), seed);
        // (-8, -8) to (10, 10): 18 diagonal moves, all at 45 degrees
        assert!(
            r.headings_deg.iter().all(|&h| (h - 45.0).abs() < 1e-9),
            "seed {seed}: {:?}",
            r.headings_deg
        );
        assert!((r.length_cells.unwrap() - 18.0 * 2f64.sqrt()).abs() < 1e-9);
        assert_eq!(r.waypoints.len(), 19);
    }
}

#[test]
fn paper_variant_is_kept_as_published() {
    // The paper's algorithm (every arriving ant deposits, no bounds, no local search) stagnates
    // early on this lattice: its routes are feasible but longer than the optimum.
    let world = World::new(presets::preset("paper-four-threats").unwrap());
    let optimum = planner::plan(&world, "optimal", &json!({}), 0, &mut NoObserver).unwrap();
    let r = plan(
        &world,
        json!({"variant": "paper", "ants": 50, "iterations": 200}),
        1,
    );
    assert!(r.feasible);
    assert_eq!(r.parameters["alpha"], 2.0);
    assert_eq!(r.parameters["refine"], false);
    assert!(r.length_cells.unwrap() > optimum.length_cells.unwrap());
    assert_eq!(r.refined_length_cells, None);
}

#[test]
fn same_seed_same_route_and_counts() {
    let world = World::new(presets::preset("paper-four-threats").unwrap());
    let a = plan(&world, json!({"ants": 30, "iterations": 60}), 11);
    let b = plan(&world, json!({"ants": 30, "iterations": 60}), 11);
    assert_eq!(a.waypoints, b.waypoints);
    assert_eq!(a.per_iteration, b.per_iteration);
    assert_eq!(a.pheromone, b.pheromone);
    let c = plan(&world, json!({"ants": 30, "iterations": 60}), 12);
    assert_ne!(
        a.per_iteration, c.per_iteration,
        "another seed walks other ants"
    );
}

#[test]
fn step_counts_add_up() {
    let world = World::new(presets::preset("paper-two-adjusted").unwrap());
    let r = plan(&world, json!({"ants": 10, "iterations": 20}), 3);
    let per: Vec<_> = r.per_iteration.iter().collect();
    assert_eq!(per.len(), 20);
    assert_eq!(
        r.steps_total.unwrap(),
        per.iter().map(|s| s.steps).sum::<u64>()
    );
    assert_eq!(r.steps_first_iteration.unwrap(), per[0].steps);
    assert!(per.iter().all(|s| s.arrived <= 10));
}

#[test]
fn enclosed_target_gives_no_path_at_once() {
    let mut text = String::from(
        "start = [0, 0]\ntarget = [20, 20]\n[map]\ncells = [32, 32]\ncell_km = 3.0\norigin = [-5, -5]\n",
    );
    for k in 0..16 {
        let a = f64::from(k) * std::f64::consts::TAU / 16.0;
        text += &format!(
            "[[radar]]\ncenter = [{}, {}]\nradius = 1.5\n",
            20.0 + 4.0 * a.cos(),
            20.0 + 4.0 * a.sin()
        );
    }
    let world = World::new(Scenario::from_toml_str(&text, "enclosed.toml").unwrap());
    let mut r = plan(&world, json!({}), 1);
    assert_eq!(r.status, Status::NoPath);
    assert!(!r.feasible);
    assert_eq!(r.iterations, Some(0));
    assert_eq!(r.termination, Some(Termination::Unreachable));
    assert_eq!(r.path_source, None);
    assert!(r.waypoints.is_empty());
    assert!(r.to_json().contains(r#""termination":"unreachable""#));
    planner::certify(&world, &mut r).unwrap();
    assert_eq!(r.optimal_length_km, None);
    assert_eq!(r.optimal_status, Some(Status::NoPath));
    assert!(r.to_json().contains(r#""optimal_status":"no_path""#));
}

/// Stops the set-up as soon as it is asked.
struct StopSetUp;

impl Observer for StopSetUp {
    fn observe_iter(&mut self, _: &IterationStats, _: Option<RouteView<'_>>) -> Control {
        Control::Continue
    }
    fn observe_setup(&mut self) -> Control {
        Control::Stop
    }
}

#[test]
fn a_time_limit_counts_the_set_up_and_ends_the_run_without_error() {
    let scenario = antroute_core::generate::generate(128, (4, 8), 2).unwrap();
    // a fresh world: its set-up (weights, distance field, reachability) is still to be made
    let r = plan(
        &World::new(scenario.clone()),
        json!({"time_limit_s": 1e-9}),
        1,
    );
    assert_eq!(r.termination, Some(Termination::TimeLimit));
    assert_eq!(r.iterations, Some(0));
    assert_eq!(r.status, Status::NoPath);
    // nothing half-made was kept: the same world plans normally afterwards
    let world = World::new(scenario);
    plan(&world, json!({"time_limit_s": 1e-9}), 1);
    let full = plan(&world, json!({"ants": 10, "iterations": 5}), 1);
    assert_eq!(full.status, Status::Found);
    assert_eq!(full.iterations, Some(5));
    // a stop asked for during the set-up ends the run there
    let fresh = World::new(world.scenario().clone());
    let r = planner::plan(&fresh, "aco", &json!({}), 1, &mut StopSetUp).unwrap();
    assert_eq!(r.termination, Some(Termination::Interrupted));
    assert_eq!(r.iterations, Some(0));
}

#[test]
fn parameters_show_the_step_limit_that_ran_and_the_result_the_threads() {
    let world = World::new(presets::preset("paper-four-threats").unwrap());
    let r = plan(&world, json!({"ants": 5, "iterations": 3}), 1);
    // 4 x (32 + 32)
    assert_eq!(r.parameters["max_steps"], 256);
    assert_eq!(r.threads, 1);
    let given = plan(
        &world,
        json!({"ants": 5, "iterations": 3, "max_steps": 77}),
        1,
    );
    assert_eq!(given.parameters["max_steps"], 77);
    let two = plan(&world, json!({"ants": 5, "iterations": 3, "threads": 2}), 1);
    assert_eq!(two.threads, 2);
    assert!(two.to_json().contains(r#""threads":2"#));
    let opt = planner::plan(&world, "optimal", &json!({}), 0, &mut NoObserver).unwrap();
    assert_eq!(opt.threads, 1);
}

#[test]
fn paper_literal_radar_weighting_reports_what_it_breaks() {
    // With the radar weighed instead of forbidden and a huge alpha, routes may cut through radar
    // areas (the paper's "Break constraints"); the result must then say so, not claim feasibility.
    let world = World::new(presets::preset("paper-two-longitudinal").unwrap());
    let mut breaking = 0;
    for seed in 1..=3 {
        let r = plan(
            &world,
            json!({"variant": "paper", "radar": "weigh", "alpha": 4, "gamma": 0.5, "iterations": 50}),
            seed,
        );
        assert_eq!(r.status, Status::Found);
        // whether the route enters a radar area, found here from the scenario itself: a
        // waypoint inside a radar circle (the cells are the route's vertices)
        let enters = r.waypoints.iter().any(|w| {
            world.scenario().radars.iter().any(|radar| {
                let (dx, dy) = (w[0] - radar.center[0], w[1] - radar.center[1]);
                dx * dx + dy * dy < radar.radius * radar.radius
            })
        });
        if enters {
            breaking += 1;
            assert!(r.threat_violations > 0, "seed {seed}");
            assert!(!r.feasible, "seed {seed}");
        }
    }
    // with these parameters some routes do cut through, and each says so
    assert!(breaking > 0, "no route broke the radar constraint");
}

#[test]
fn route_follows_the_pheromone_when_it_can() {
    let world = World::new(presets::preset("paper-two-transverse").unwrap());
    let r = plan(&world, json!({}), 5);
    assert_eq!(r.path_source, Some(PathSource::Pheromone));
}

#[test]
fn bad_parameters_name_the_field() {
    let world = World::new(presets::preset("paper-two-transverse").unwrap());
    let err = |p| {
        planner::plan(&world, "aco", &p, 1, &mut NoObserver)
            .unwrap_err()
            .to_string()
    };
    assert_eq!(
        err(json!({"rho": 1.5})),
        "parameter `rho`: must be in (0, 1], got 1.5"
    );
    assert_eq!(
        err(json!({"ants": 0})),
        "parameter `ants`: must be a whole number from 1 to 100000, got 0"
    );
    assert_eq!(
        err(json!({"ants": 50.0})),
        "parameter `ants`: must be a whole number from 1 to 100000, got 50.0"
    );
    assert_eq!(
        err(json!({"time_limit_s": 1e20})),
        "parameter `time_limit_s`: must be a positive number of seconds up to 1e6, got 1e20"
    );
    assert_eq!(
        err(json!({"alpha": -1})),
        "parameter `alpha`: must be in [0, 20], got -1"
    );
    assert_eq!(
        err(json!({"alhpa": 2})),
        "parameter `alhpa`: unknown key `alhpa`; did you mean `alpha`? (allowed: variant, ants, iterations, alpha, beta, gamma, rho, q, tau0, heuristic, radar, pheromone, refine, restart_after, p_best, best_so_far_every, prune_dead_ends, walk, max_steps, time_limit_s, threads, delta)"
    );
    assert!(
        err(json!({"heuristic": "best"}))
            .starts_with("parameter `heuristic`: unknown variant `best`")
    );
}

#[test]
fn identical_results_for_any_number_of_threads() {
    let world = World::new(antroute_core::generate::generate(128, (20, 20), 4).unwrap());
    let run = |threads: usize| {
        plan(
            &world,
            json!({"ants": 16, "iterations": 12, "threads": threads}),
            8,
        )
    };
    let one = run(1);
    assert_eq!(one.status, Status::Found);
    for threads in [2, 3, 0] {
        let other = run(threads);
        assert_eq!(one.waypoints, other.waypoints, "threads = {threads}");
        assert_eq!(
            one.per_iteration, other.per_iteration,
            "threads = {threads}"
        );
        assert_eq!(one.pheromone, other.pheromone, "threads = {threads}");
    }
}

#[test]
fn a_world_planned_before_gives_what_a_fresh_one_gives() {
    // the world keeps the colony's set-up of the last parameters; switching parameters and back
    // must not change a result
    let scenario = presets::preset("paper-four-threats").unwrap();
    let used = World::new(scenario.clone());
    let first = json!({"ants": 20, "iterations": 30});
    let other = json!({"ants": 20, "iterations": 30, "variant": "paper", "beta": 2.5});
    let a = plan(&used, first.clone(), 7);
    let b = plan(&used, other.clone(), 7);
    let a_again = plan(&used, first.clone(), 7);
    let fresh = World::new(scenario);
    let a_fresh = plan(&fresh, first, 7);
    let b_fresh = plan(&fresh, other, 7);
    for (x, y) in [(&a, &a_again), (&a, &a_fresh), (&b, &b_fresh)] {
        assert_eq!(x.waypoints, y.waypoints);
        assert_eq!(x.steps_total, y.steps_total);
        assert_eq!(x.per_iteration, y.per_iteration);
        assert_eq!(x.pheromone_max, y.pheromone_max);
    }
    assert_ne!(a.per_iteration, b.per_iteration);
}
