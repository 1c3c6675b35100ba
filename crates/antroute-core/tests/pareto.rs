//! Risk mode and the exact front of (length, detection): every point non-dominated and measured
//! again by the checker, its two ends the shortest and the least-risk routes found by searches
//! of their own, a budget's route the front point it selects, and a target inside a radar area
//! planned in risk mode but refused in forbid mode.

use antroute_core::executor::NoObserver;
use antroute_core::planner::pareto::{Front, front};
use antroute_core::planner::pareto_report::report;
use antroute_core::planner::{self, Status};
use antroute_core::search::astar;
use antroute_core::threat::risk::Risk;
use antroute_core::{Scenario, World, presets};
use serde_json::json;

/// The paper's four-threat map in risk mode, with `extra` lines added to its `[threat]` table.
fn paper_risk(extra: &str) -> Scenario {
    let text = presets::toml_text("paper-four-threats").unwrap().replace(
        "detection_at_radius = 0.1",
        &format!("detection_at_radius = 0.1\nmode = \"risk\"\n{extra}"),
    );
    Scenario::from_toml_str(&text, "risk.toml").unwrap()
}

fn front_of(world: &World) -> Vec<antroute_core::planner::pareto::FrontPoint> {
    match front(world, f64::INFINITY, || true).unwrap() {
        Front::Found(points, _) => points,
        Front::Stopped => panic!("stopped"),
    }
}

#[test]
fn every_front_point_is_non_dominated_and_the_checker_measures_what_the_search_did() {
    let world = World::new(paper_risk(""));
    let r = report(&world, None, &mut NoObserver).unwrap();
    assert!(r.front.len() > 100, "{} points", r.front.len());
    for (i, p) in r.front.iter().enumerate() {
        assert!(p.feasible, "point {i}");
        // the checker's integration (adaptive Simpson) against the search's (Gauss-Kronrod)
        let (cells, hazard) = p.search;
        assert!((p.length_km - cells * 3.0).abs() < 1e-9, "point {i}");
        assert!(
            ((p.hazard - hazard) / hazard).abs() < 1e-7,
            "point {i}: {} {hazard}",
            p.hazard
        );
    }
    for w in r.front.windows(2) {
        // strictly longer and strictly less likely detected, by the checker's figures
        assert!(w[1].length_km > w[0].length_km);
        assert!(w[1].hazard < w[0].hazard);
    }
    // no point dominates another (by the search's exact costs)
    let costs: Vec<(f64, f64)> = r.front.iter().map(|p| p.search).collect();
    for (i, a) in costs.iter().enumerate() {
        for (j, b) in costs.iter().enumerate() {
            assert!(
                i == j || !(b.0 <= a.0 && b.1 <= a.1),
                "{i} is dominated by {j}"
            );
        }
    }
    let knee = r.knee.unwrap();
    assert!(knee > 0 && knee < r.front.len() - 1);
}

#[test]
fn the_fronts_shortest_point_is_the_shortest_route_that_ignores_the_radars() {
    let world = World::new(paper_risk(""));
    let points = front_of(&world);
    // the same map without its radars, planned by `optimal` in forbid mode
    let mut bare = paper_risk("");
    bare.radars.clear();
    bare.threat.mode = antroute_core::scenario::ThreatMode::Forbid;
    let shortest = planner::plan(&World::new(bare), "optimal", &json!({}), 0, &mut NoObserver)
        .unwrap()
        .length_cells
        .unwrap();
    assert!(
        (points[0].length_cells - shortest).abs() < 1e-9,
        "{} {shortest}",
        points[0].length_cells
    );
}

#[test]
fn the_fronts_least_risk_point_is_the_least_risk_route_of_a_search_of_its_own() {
    let world = World::new(paper_risk(""));
    let points = front_of(&world);
    let least = points.last().unwrap().hazard;
    // Dijkstra over (cell, heading) on the hazard alone, the turn limit as `optimal` keeps it
    let lattice = world.lattice();
    let risk = Risk::new(world.scenario(), &world.threats().radars);
    let d = lattice.dirs.len();
    let n = lattice.cell_count() * d;
    let (start, target) = (world.start_index(), world.target_index());
    let moves = |cell: usize, prev: Option<u8>, out: &mut Vec<(usize, f64)>| {
        let mask = lattice.allowed(cell, false);
        for &k in lattice.next_dirs(prev) {
            if mask & (1 << k) != 0 {
                let next = lattice.step(cell, k);
                let h = risk.hazard(lattice.point(cell), lattice.point(next));
                out.push((next * d + k as usize, h));
            }
        }
    };
    let (_, hazard) = astar(
        n + 1,
        n,
        |s, out| {
            if s == n {
                moves(start, None, out)
            } else {
                moves(s / d, Some((s % d) as u8), out)
            }
        },
        |_| 0.0,
        |s| s != n && s / d == target,
    )
    .unwrap();
    assert!(
        ((least - hazard) / hazard).abs() < 1e-12,
        "{least} {hazard}"
    );
}

#[test]
fn a_budget_plans_the_front_point_it_selects() {
    let world = World::new(paper_risk(""));
    let points = front_of(&world);
    let mid = &points[points.len() / 2];
    let km = 3.0;
    // a length budget: the least risk within it
    let budget = mid.length_cells * km + 1e-6;
    let w = World::new(paper_risk(&format!("max_length_km = {budget}")));
    let r = planner::plan(&w, "optimal", &json!({}), 0, &mut NoObserver).unwrap();
    assert_eq!(r.status, Status::Found);
    assert!(r.feasible);
    let chosen = points
        .iter()
        .rev()
        .find(|p| p.length_cells * km <= budget)
        .unwrap();
    let waypoints: Vec<[f64; 2]> = chosen.waypoints.iter().map(|p| [p.x, p.y]).collect();
    assert_eq!(r.waypoints, waypoints);
    // a detection budget: the shortest within it
    let p = mid.detection() + 1e-9;
    let w = World::new(paper_risk(&format!("max_detection = {p}")));
    let r = planner::plan(&w, "optimal", &json!({}), 0, &mut NoObserver).unwrap();
    let chosen = points.iter().find(|q| q.detection() <= p).unwrap();
    let waypoints: Vec<[f64; 2]> = chosen.waypoints.iter().map(|p| [p.x, p.y]).collect();
    assert_eq!(r.waypoints, waypoints);
    assert!(r.detection.unwrap() <= p + 1e-9);
    // a factor of the shortest route: the least risk within it
    let w = World::new(paper_risk("max_length_factor = 1.2"));
    let r = planner::plan(&w, "optimal", &json!({}), 0, &mut NoObserver).unwrap();
    let cap = 1.2 * points[0].length_cells;
    let chosen = points.iter().rev().find(|q| q.length_cells <= cap).unwrap();
    assert!((r.length_cells.unwrap() - chosen.length_cells).abs() < 1e-9);
    // no budget: the least-risk route
    let r = planner::plan(
        &World::new(paper_risk("")),
        "optimal",
        &json!({}),
        0,
        &mut NoObserver,
    )
    .unwrap();
    assert!((r.length_cells.unwrap() - points.last().unwrap().length_cells).abs() < 1e-9);
    // a budget no route keeps
    let w = World::new(paper_risk("max_detection = 0.001"));
    let r = planner::plan(&w, "optimal", &json!({}), 0, &mut NoObserver).unwrap();
    assert_eq!(r.status, Status::NoPath);
}

#[test]
fn a_target_inside_a_radar_area_plans_in_risk_mode_and_is_refused_in_forbid_mode() {
    let forbid = presets::toml_text("paper-four-threats")
        .unwrap()
        .replace("target = [11, 15]", "target = [9, 7]");
    let e = Scenario::from_toml_str(&forbid, "t.toml")
        .unwrap_err()
        .to_string();
    assert_eq!(
        e,
        "t.toml:4: target: [9, 7] is inside the radar area of radar[1]"
    );
    let risk = forbid.replace(
        "detection_at_radius = 0.1",
        "detection_at_radius = 0.1\nmode = \"risk\"",
    );
    let world = World::new(Scenario::from_toml_str(&risk, "t.toml").unwrap());
    let r = planner::plan(&world, "optimal", &json!({}), 0, &mut NoObserver).unwrap();
    assert_eq!(r.status, Status::Found);
    assert!(r.feasible);
    assert_eq!(
        r.threat_violations, 0,
        "radar areas are no constraint in risk mode"
    );
    let detection = r.detection.unwrap();
    assert!(detection > 0.1 && detection < 1.0, "{detection}");
    // the colony plans it too (the budget's point of its front: here the least risk)
    let r = planner::plan(&world, "aco", &json!({}), 0, &mut NoObserver).unwrap();
    assert_eq!(r.status, Status::Found);
    assert!(r.feasible && r.threat_violations == 0);
    assert!(r.detection.unwrap() >= detection - 1e-12);
    // a planner that does not plan risk is refused, naming those that do
    let e = planner::plan(&world, "astar", &json!({}), 0, &mut NoObserver)
        .unwrap_err()
        .to_string();
    assert_eq!(
        e,
        "paper-four-threats: threat.mode: planner `astar` does not plan in risk mode (mode = \
         \"risk\"); plan with `optimal` (the route of the exact front the budget selects) or \
         `aco` (that of the colonies' front), or set mode = \"forbid\""
    );
}

#[test]
fn budgets_are_refused_outside_risk_mode_and_one_at_a_time() {
    let text = presets::toml_text("paper-four-threats").unwrap();
    let with = |extra: &str| {
        Scenario::from_toml_str(
            &text.replace(
                "detection_at_radius = 0.1",
                &format!("detection_at_radius = 0.1\n{extra}"),
            ),
            "b.toml",
        )
        .unwrap_err()
        .to_string()
    };
    assert_eq!(
        with("max_detection = 0.2"),
        "b.toml:21: threat.max_detection: is a budget of risk mode: set threat.mode = \"risk\" with it"
    );
    assert_eq!(
        with("mode = \"risk\"\nmax_detection = 0.2\nmax_length_km = 100"),
        "b.toml:23: threat.max_length_km: give one budget, not threat.max_length_km and threat.max_detection"
    );
    assert_eq!(
        with("mode = \"risk\"\nmax_detection = 0"),
        "b.toml:22: threat.max_detection: must be a probability more than 0 and at most 1, got 0"
    );
    assert_eq!(
        with("scan_s = 0"),
        "b.toml:21: threat.scan_s: must be a positive finite period in s, got 0"
    );
}

#[test]
fn a_route_through_a_radars_certain_disk_is_detected_for_certain() {
    // the target beside the radar's centre: every route ends inside its P = 1 disk
    let risk = presets::toml_text("paper-four-threats")
        .unwrap()
        .replace("target = [11, 15]", "target = [7, 6]")
        .replace(
            "detection_at_radius = 0.1",
            "detection_at_radius = 0.1\nmode = \"risk\"",
        );
    let world = World::new(Scenario::from_toml_str(&risk, "t.toml").unwrap());
    let points = front_of(&world);
    assert_eq!(
        points.len(),
        1,
        "one route: the shortest, detected for certain"
    );
    assert_eq!(points[0].detection(), 1.0);
    let r = planner::plan(&world, "optimal", &json!({}), 0, &mut NoObserver).unwrap();
    assert_eq!(r.detection, Some(1.0));
}
