//! Flyable trajectories: on every preset the trajectory of the default colony's route is the
//! shortest circle-avoiding path (the continuous bound) and keeps out of every radar area; a route
//! round the other side of a radar gets fillets of R_min instead, still clear.

use antroute_core::continuous::{self, Piece};
use antroute_core::executor::NoObserver;
use antroute_core::geom::Point;
use antroute_core::{World, planner, presets};
use serde_json::json;

#[test]
fn presets_trajectory_meets_the_bound() {
    for name in presets::names() {
        let world = World::new(presets::preset(name).unwrap());
        let mut r = planner::plan(&world, "aco", &json!({}), 1, &mut NoObserver).unwrap();
        planner::add_trajectory(&world, &mut r, None).unwrap();
        let t = r.trajectory.as_ref().unwrap();
        let bound = r.bound_length_km.unwrap();
        assert!(t.clear, "{name}");
        assert!(
            t.length_km <= bound * 1.005,
            "{name}: {} vs bound {bound}",
            t.length_km
        );
        assert!(
            t.length_km >= bound - 1e-6,
            "{name}: a trajectory is never below the bound"
        );
        assert!(t.length_km <= r.length_km.unwrap() + 1e-9);
        for w in t.points.windows(2) {
            let d = ((w[1][0] - w[0][0]).powi(2) + (w[1][1] - w[0][1]).powi(2)).sqrt();
            assert!(
                d <= continuous::SAMPLE_CELLS + 1e-9,
                "{name}: points {d} apart"
            );
        }
        let r_min = world.scenario().uav.r_min_km() / world.scenario().map.cell_km;
        assert!(t.arcs.iter().all(|a| a.radius >= r_min - 1e-9), "{name}");
    }
    // the figure later issues quote: 36.46 cells on paper-four-threats
    let world = World::new(presets::preset("paper-four-threats").unwrap());
    let bound = continuous::bound_length(&world).unwrap();
    assert!((bound - 36.46).abs() < 0.01, "{bound}");
}

#[test]
fn a_route_in_another_homotopy_class_keeps_its_class() {
    // paper-two-adjusted's shortest path passes the radar at (-4, 0) on one side; a lattice route
    // on the other side gets the shortest flyable path on its own side, longer than the optimum
    let world = World::new(presets::preset("paper-two-adjusted").unwrap());
    let route: Vec<Point> = [
        (-8, -8),
        (-9, -4),
        (-9, 2),
        (-7, 5),
        (-3, 7),
        (3, 9),
        (10, 10),
    ]
    .iter()
    .map(|&(x, y)| Point::new(x as f64, y as f64))
    .collect();
    let rays = continuous::radar_circles(&world, 0.0);
    let (s, t0) = (
        world.scenario().start_point(),
        world.scenario().target_point(),
    );
    let best = continuous::shortest_path(s, t0, &continuous::obstacles(&world, 0.0)).unwrap();
    let t = continuous::trajectory(&world, &route);
    assert_eq!(t.source, "tangent");
    assert!(t.clear);
    assert!(t.length_km > best.1 * world.scenario().map.cell_km + 1.0);
    assert!(
        t.length_km < 94.575,
        "shorter than the fillets of the same route (94.575 km)"
    );
    let pts: Vec<Point> = t.points.iter().map(|p| Point::new(p[0], p[1])).collect();
    assert_eq!(
        continuous::signature(&pts, &rays),
        continuous::signature(&route, &rays)
    );
    assert_ne!(
        continuous::signature(&route, &rays),
        continuous::signature(&best_points(&best.0), &rays)
    );
    let r_min = world.scenario().uav.r_min_km() / world.scenario().map.cell_km;
    assert!(t.arcs.iter().all(|a| a.radius >= r_min - 1e-9));
    assert_eq!(t.points.first(), Some(&[-8.0, -8.0]));
    assert_eq!(t.points.last(), Some(&[10.0, 10.0]));
}

fn best_points(pieces: &[Piece]) -> Vec<Point> {
    let mut pts: Vec<Point> = pieces
        .iter()
        .map(|p| match *p {
            Piece::Line(a, _) => a,
            Piece::Arc {
                center,
                radius,
                from,
                ..
            } => Point::new(
                center.x + radius * from.cos(),
                center.y + radius * from.sin(),
            ),
        })
        .collect();
    if let Some(Piece::Line(_, b)) = pieces.last() {
        pts.push(*b);
    }
    pts
}

#[test]
fn fillets_where_the_tangent_path_breaks_the_start_heading_rule() {
    // the first move must head within [0, 10] deg; the straight line to the target heads 45 deg
    let text = presets::toml_text("paper-threat-free").unwrap().replace(
        "start_heading_range_deg = [0, 90]",
        "start_heading_range_deg = [0, 10]",
    );
    let world = World::new(antroute_core::Scenario::from_toml_str(&text, "t.toml").unwrap());
    let route: Vec<Point> = [(-8, -8), (-2, -8), (10, 10)]
        .iter()
        .map(|&(x, y)| Point::new(x as f64, y as f64))
        .collect();
    let t = continuous::trajectory(&world, &route);
    assert_eq!(t.source, "fillet");
    assert!(t.clear);
    assert_eq!(t.arcs.len(), 1);
    let (a, b) = (t.points[0], t.points[1]);
    assert!(
        (b[1] - a[1]).abs() < 1e-12,
        "leaves eastward, as the route does"
    );
}

#[test]
fn the_bound_rounds_no_fly_corners_and_the_trajectory_keeps_off_the_zone() {
    let text = presets::toml_text("paper-threat-free").unwrap().to_string()
        + "\n[[no_fly]]\npolygon = [[-1, -3], [3, -3], [3, 1], [-1, 1]]\n";
    let world = World::new(antroute_core::Scenario::from_toml_str(&text, "zone.toml").unwrap());
    // round the corner (-1, 1): sqrt(130) + sqrt(202) (the other way, by (3, -3), is longer)
    let expected = 130f64.sqrt() + 202f64.sqrt();
    let bound = continuous::bound_length(&world).unwrap();
    assert!((bound - expected).abs() < 1e-4, "{bound} vs {expected}");
    let mut r = planner::plan(&world, "aco", &json!({}), 1, &mut NoObserver).unwrap();
    assert!(r.feasible);
    planner::add_trajectory(&world, &mut r, None).unwrap();
    let t = r.trajectory.unwrap();
    assert!(t.clear, "{t:?}");
    assert_eq!(
        t.source, "tangent",
        "rounds the zone's corner with an arc of R_min"
    );
    assert!(t.length_km >= bound * world.scenario().map.cell_km - 1e-6);
    assert!(t.length_km <= bound * world.scenario().map.cell_km * 1.005);
    assert!(t.length_km <= r.length_km.unwrap() + 1e-9);
}

#[test]
fn either_way_round_a_symmetric_zone_gets_its_shortest_flyable_path() {
    let text = presets::toml_text("paper-threat-free").unwrap().to_string()
        + "\n[[no_fly]]\npolygon = [[-2, -2], [2, -2], [2, 2], [-2, 2]]\n";
    let world = World::new(antroute_core::Scenario::from_toml_str(&text, "zone.toml").unwrap());
    let bound = continuous::bound_length(&world).unwrap() * world.scenario().map.cell_km;
    for seed in 0..4 {
        let mut r = planner::plan(&world, "aco", &json!({}), seed, &mut NoObserver).unwrap();
        planner::add_trajectory(&world, &mut r, None).unwrap();
        let t = r.trajectory.unwrap();
        assert!(
            t.clear && t.source == "tangent",
            "seed {seed}: {}",
            t.source
        );
        assert!(
            t.length_km <= bound * 1.005,
            "seed {seed}: {} vs {bound}",
            t.length_km
        );
    }
}

/// Every chord of `trajectory.points`, checked by the route checker: on every preset, round a
/// zone's corner, and for a route in another homotopy class, the polyline enters no radar area,
/// touches no zone and stays on the map (the arcs sampled on the circles cut radar areas by about
/// 1.2 m and zones by 0.4 m).
#[test]
fn the_sampled_points_are_clear_chord_by_chord() {
    let zone = presets::toml_text("paper-threat-free").unwrap().to_string()
        + "\n[[no_fly]]\npolygon = [[-1, -3], [3, -3], [3, 1], [-1, 1]]\n";
    let mut worlds: Vec<World> = presets::names()
        .into_iter()
        .map(|n| World::new(presets::preset(n).unwrap()))
        .collect();
    worlds.push(World::new(
        antroute_core::Scenario::from_toml_str(&zone, "zone.toml").unwrap(),
    ));
    let mut checked = 0;
    for world in &worlds {
        for seed in 0..3 {
            let mut r = planner::plan(world, "aco", &json!({}), seed, &mut NoObserver).unwrap();
            planner::add_trajectory(world, &mut r, None).unwrap();
            let t = r.trajectory.unwrap();
            let pts: Vec<Point> = t.points.iter().map(|p| Point::new(p[0], p[1])).collect();
            let m = antroute_core::path::evaluate(world.scenario(), world.threats(), &pts);
            let name = &world.scenario().name;
            assert!(t.clear, "{name} seed {seed}");
            assert_eq!(
                (
                    m.threat_violations,
                    m.no_fly_violations,
                    m.bounds_violations
                ),
                (0, 0, 0),
                "{name} seed {seed}: {:?}",
                m.violations.first()
            );
            assert!(m.endpoints_ok, "{name}");
            checked += t.arcs.len();
        }
    }
    assert!(checked > 20, "the scenarios have arcs to check ({checked})");
}

#[test]
fn a_trajectory_that_is_not_clear_is_said_so_in_the_warnings() {
    // a generated terrain scenario whose 3D optimum passes a radar's 2D circle in the terrain's
    // shadow: its fillets, drawn in the plane, enter the circle
    let world = World::new(antroute_core::generate::generate_terrain(32, (4, 8), 8).unwrap());
    let mut r = planner::plan(&world, "optimal", &json!({}), 0, &mut NoObserver).unwrap();
    assert!(r.feasible);
    assert!(r.warnings.is_empty(), "{:?}", r.warnings);
    planner::add_trajectory(&world, &mut r, None).unwrap();
    let t = r.trajectory.as_ref().unwrap();
    assert!(!t.clear && t.source == "fillet");
    assert_eq!(
        r.warnings,
        vec![
            "the flyable trajectory (fillet) is not clear: it enters a radar's 2D circle (the \
             trajectory carries no altitude, so terrain masking is not counted) or a no-fly \
             zone, or leaves the map; fly the route's waypoints (an export writes them by \
             default)"
                .to_string()
        ]
    );
}
