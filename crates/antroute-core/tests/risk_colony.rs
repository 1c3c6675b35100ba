//! The colony in risk mode: its front (colonies spread over the weight of risk, then the exact
//! front in the corridor around their routes) is non-dominated, measured by the checker, never
//! beyond the exact front, the same for a seed on any number of threads; a walk's cost is its
//! route's; and `aco` in risk mode keeps a length budget.

use antroute_core::executor::NoObserver;
use antroute_core::geom::Point;
use antroute_core::planner::aco::{AcoParams, ColonySpace};
use antroute_core::planner::pareto::{Front, RiskTable, front};
use antroute_core::planner::pareto_report::{colony_report, report};
use antroute_core::planner::risk_colony::{RiskColony, front_colony};
use antroute_core::planner::{self, Status};
use antroute_core::space::Refinable;
use antroute_core::{Scenario, World, path, presets};
use serde_json::json;
use std::time::Instant;

/// The paper's four-threat map in risk mode, with `extra` lines added to its `[threat]` table.
fn paper_risk(extra: &str) -> Scenario {
    let text = presets::toml_text("paper-four-threats").unwrap().replace(
        "detection_at_radius = 0.1",
        &format!("detection_at_radius = 0.1\nmode = \"risk\"\n{extra}"),
    );
    Scenario::from_toml_str(&text, "risk.toml").unwrap()
}

#[test]
fn the_colonies_front_is_non_dominated_checked_and_never_beyond_the_exact_front() {
    let world = World::new(paper_risk(""));
    let params = AcoParams::default();
    let r = colony_report(&world, &params, 0, None, true, &mut NoObserver).unwrap();
    let exact = report(&world, None, &mut NoObserver).unwrap();
    assert_eq!(r.planner, "aco");
    assert_eq!(r.colonies, Some(34));
    assert!(r.front.len() > 100, "{} points", r.front.len());
    for w in r.front.windows(2) {
        // by the checker's figures: strictly longer and strictly less likely detected
        assert!(w[1].length_km > w[0].length_km);
        assert!(w[1].detection < w[0].detection);
    }
    for (i, p) in r.front.iter().enumerate() {
        assert!(p.feasible, "point {i}");
        // the exact front has a point at least as short and as safe
        assert!(
            exact
                .front
                .iter()
                .any(|e| e.length_km <= p.length_km + 1e-9 && e.detection <= p.detection + 1e-12),
            "point {i} lies beyond the exact front"
        );
    }
    let ratio = r.hypervolume_ratio.unwrap();
    assert_eq!(r.exact_hypervolume, Some(exact.hypervolume));
    assert!(ratio <= 1.0 + 1e-12, "{ratio}");
    assert!(ratio >= 0.99, "{ratio}");
    // the colonies' own routes, before the local improvement, cover less
    let raw = r.unrefined_hypervolume.unwrap() / exact.hypervolume;
    assert!(raw < ratio && raw > 0.5, "{raw} {ratio}");
}

#[test]
fn the_same_seed_gives_the_same_colony_front_on_any_number_of_threads() {
    let world = World::new(paper_risk(""));
    let points = |threads: usize, seed: u64| {
        let params = AcoParams {
            threads,
            ..AcoParams::default()
        };
        front_colony(&world, &params, seed, &mut NoObserver, Instant::now())
            .unwrap()
            .unrefined
            .unwrap()
            .into_iter()
            .map(|p| p.waypoints)
            .collect::<Vec<_>>()
    };
    let one = points(1, 7);
    assert_eq!(one, points(2, 7));
    assert_ne!(one, points(1, 8), "another seed walks other routes");
}

#[test]
fn a_walks_cost_is_its_routes_cost_as_the_local_improvement_adds_it() {
    let world = World::new(paper_risk(""));
    let table = RiskTable::of(&world).unwrap();
    let lattice = world.lattice();
    let Front::Found(points, _) = front(&world, f64::INFINITY, || true).unwrap() else {
        panic!("stopped");
    };
    let space = RiskColony::new(&world, table, 3.5);
    for p in [
        &points[0],
        &points[points.len() / 2],
        &points[points.len() - 1],
    ] {
        let cells: Vec<usize> = p
            .waypoints
            .iter()
            .map(|q| lattice.index([q.x as i64, q.y as i64]))
            .collect();
        let slots: Vec<u8> = cells
            .windows(2)
            .map(|w| {
                (0..lattice.dirs.len())
                    .find(|&k| lattice.step(w[0], k as u8) == w[1])
                    .unwrap() as u8
            })
            .collect();
        let nodes: Vec<u32> = cells.iter().map(|&c| c as u32).collect();
        let walked = ColonySpace::<16>::tour_cost(&space, &nodes, &slots);
        assert_eq!(walked.to_bits(), space.route_length(&cells).to_bits());
        let (length, hazard) = space.measure(&cells);
        assert!((walked - (length + 3.5 * hazard)).abs() < 1e-9);
        assert!((length - p.length_cells).abs() < 1e-6 && (hazard - p.hazard).abs() < 1e-12);
    }
}

#[test]
fn the_colony_keeps_a_length_budget_and_is_no_safer_than_the_exact_budget_point() {
    let world = World::new(paper_risk(""));
    let Front::Found(points, _) = front(&world, f64::INFINITY, || true).unwrap() else {
        panic!("stopped");
    };
    let budget = points[points.len() / 3].length_cells * 3.0 + 1e-6;
    let w = World::new(paper_risk(&format!("max_length_km = {budget}")));
    let colony = planner::plan(&w, "aco", &json!({}), 0, &mut NoObserver).unwrap();
    let exact = planner::plan(&w, "optimal", &json!({}), 0, &mut NoObserver).unwrap();
    assert_eq!(colony.status, Status::Found);
    assert!(colony.feasible, "{:?}", colony.warnings);
    assert_eq!(colony.budget_violations, 0);
    assert!(colony.length_km.unwrap() <= budget);
    assert!(colony.detection.unwrap() >= exact.detection.unwrap() - 1e-12);
    assert!(
        colony
            .warnings
            .iter()
            .any(|w| w
                .starts_with("risk mode: the route is the budget's point of the colony's front")),
        "{:?}",
        colony.warnings
    );
    // the certificate: the exact budget point's detection, and the colony's risk gap to it
    let mut certified = colony.clone();
    planner::certify(&w, &mut certified).unwrap();
    assert_eq!(certified.optimal_detection, exact.detection);
    let gap = certified.detection_gap.unwrap();
    assert_eq!(gap, colony.detection.unwrap() - exact.detection.unwrap());
    assert!(gap >= -1e-12, "{gap}");
    // a budget no route keeps: the nearest point, said in a warning and counted as broken
    let w = World::new(paper_risk("max_detection = 0.001"));
    let colony = planner::plan(&w, "aco", &json!({}), 0, &mut NoObserver).unwrap();
    assert!(!colony.feasible);
    assert_eq!(colony.budget_violations, 1);
    assert!(
        colony
            .warnings
            .iter()
            .any(|w| w.starts_with("risk mode: no route of the colony's front keeps the budget")),
        "{:?}",
        colony.warnings
    );
}

#[test]
fn a_route_over_a_length_factor_budget_is_a_budget_violation_naming_the_factor() {
    // the paper's colony finds no route of the shortest length: over a factor of 1
    let w = World::new(paper_risk("max_length_factor = 1.0"));
    let params = json!({"variant": "paper"});
    let r = planner::plan(&w, "aco", &params, 1, &mut NoObserver).unwrap();
    let shortest = planner::plan(&w, "optimal", &json!({}), 0, &mut NoObserver).unwrap();
    assert!(r.length_km.unwrap() > shortest.length_km.unwrap() + 1e-9);
    assert!(!r.feasible);
    assert_eq!(r.budget_violations, 1);
    let route: Vec<Point> = r.waypoints.iter().map(|p| Point::new(p[0], p[1])).collect();
    let m = path::evaluate(&planner::resolved_budget(&w).unwrap(), w.threats(), &route);
    let message = &m.violations.last().unwrap().message;
    assert!(
        message.contains("over the budget threat.max_length_factor = 1 (1 x the shortest route"),
        "{message}"
    );
    // the exact search keeps it
    assert!(shortest.feasible && shortest.budget_violations == 0);
}
