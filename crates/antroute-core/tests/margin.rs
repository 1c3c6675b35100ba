//! The safety margin (`[threat] margin_km`, a radar's or zone's own `margin_km`): routes and
//! trajectories planned with a margin m keep at least m from every radar area and no-fly zone,
//! measured here by the checker and by this file's own distances; a route planned without one is
//! flagged when checked with one; bad margins are refused naming the field.

use antroute_core::executor::NoObserver;
use antroute_core::geom::Point;
use antroute_core::planner::{self, Status};
use antroute_core::threat::ThreatField;
use antroute_core::{Scenario, World, path};
use serde_json::json;

/// A corridor: the straight line y = 10 passes 1 cell (1 km) from a radar area and 1 cell from
/// a no-fly zone.
fn corridor(margin: &str) -> String {
    format!(
        "name = \"corridor\"\nstart = [2, 10]\ntarget = [37, 10]\n\
         [map]\ncells = [40, 21]\ncell_km = 1.0\norigin = [0, 0]\n\
         [uav]\nspeed_kmh = 360\nmax_load_factor = 4\n\
         [threat]\n{margin}\n\
         [[radar]]\ncenter = [24, 6]\nradius = 3\n\
         [[no_fly]]\npolygon = [[10, 11], [15, 11], [15, 15], [10, 15]]\n"
    )
}

fn scenario(margin: &str) -> Scenario {
    Scenario::from_toml_str(&corridor(margin), "corridor.toml").unwrap()
}

// this file's own geometry, independent of the crate's
fn point_segment(p: (f64, f64), a: (f64, f64), b: (f64, f64)) -> f64 {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let len2 = dx * dx + dy * dy;
    let t = if len2 == 0.0 {
        0.0
    } else {
        (((p.0 - a.0) * dx + (p.1 - a.1) * dy) / len2).clamp(0.0, 1.0)
    };
    ((a.0 + t * dx - p.0).powi(2) + (a.1 + t * dy - p.1).powi(2)).sqrt()
}

fn cross(o: (f64, f64), a: (f64, f64), b: (f64, f64)) -> f64 {
    (a.0 - o.0) * (b.1 - o.1) - (a.1 - o.1) * (b.0 - o.0)
}

fn segment_segment(a: (f64, f64), b: (f64, f64), c: (f64, f64), d: (f64, f64)) -> f64 {
    let crosses = cross(a, b, c) * cross(a, b, d) < 0.0 && cross(c, d, a) * cross(c, d, b) < 0.0;
    if crosses {
        return 0.0;
    }
    point_segment(a, c, d)
        .min(point_segment(b, c, d))
        .min(point_segment(c, a, b))
        .min(point_segment(d, a, b))
}

/// The least distance of the polyline from the radar area and the zone, km (the zone is convex
/// and the route starts outside it, so a route inside it would cross an edge).
fn clearances(route: &[[f64; 2]]) -> (f64, f64) {
    let zone = [(10.0, 11.0), (15.0, 11.0), (15.0, 15.0), (10.0, 15.0)];
    let (mut radar, mut nofly) = (f64::INFINITY, f64::INFINITY);
    for w in route.windows(2) {
        let (a, b) = ((w[0][0], w[0][1]), (w[1][0], w[1][1]));
        radar = radar.min(point_segment((24.0, 6.0), a, b) - 3.0);
        for k in 0..4 {
            nofly = nofly.min(segment_segment(a, b, zone[k], zone[(k + 1) % 4]));
        }
    }
    (radar, nofly)
}

fn plan(s: &Scenario, planner: &str) -> planner::PlanResult {
    let world = World::new(s.clone());
    let params = if planner == "aco" {
        json!({"ants": 30, "iterations": 60})
    } else {
        json!({})
    };
    planner::plan(&world, planner, &params, 1, &mut NoObserver).unwrap()
}

#[test]
fn a_route_planned_with_a_margin_keeps_it_from_every_radar_area_and_zone() {
    let s = scenario("margin_km = 1.5");
    for name in ["optimal", "aco", "astar", "theta-star"] {
        let r = plan(&s, name);
        assert_eq!(r.status, Status::Found, "{name}");
        // the heading-free planners guarantee all but the turn limit
        assert_eq!((r.threat_violations, r.no_fly_violations), (0, 0), "{name}");
        assert!(
            r.feasible || name == "astar" || name == "theta-star",
            "{name}"
        );
        let (radar, nofly) = clearances(&r.waypoints);
        assert!(
            radar >= 1.5 - 1e-9,
            "{name}: {radar} km from the radar area"
        );
        assert!(nofly >= 1.5 - 1e-9, "{name}: {nofly} km from the zone");
        // the checker's clearance is from the radar area itself, not its margin
        assert!(r.min_clearance_km.unwrap() >= 1.5 - 1e-9, "{name}");
    }
    // without the margin the optimum runs straight, 1 km from both
    let straight = plan(&scenario(""), "optimal");
    assert!(straight.feasible);
    let (radar, nofly) = clearances(&straight.waypoints);
    assert!(radar < 1.5 && nofly < 1.5, "{radar} {nofly}");
}

#[test]
fn a_route_planned_without_a_margin_is_flagged_when_checked_with_one() {
    let route: Vec<Point> = plan(&scenario(""), "optimal")
        .waypoints
        .iter()
        .map(|w| Point::new(w[0], w[1]))
        .collect();
    let with = scenario("margin_km = 1.5");
    let m = path::evaluate(&with, &ThreatField::new(&with), &route);
    assert!(!m.feasible());
    assert!(m.threat_violations >= 1 && m.no_fly_violations >= 1);
    let messages: Vec<&str> = m.violations.iter().map(|v| v.message.as_str()).collect();
    // the legs along y = 10 pass 1 km from both
    assert!(
        messages
            .iter()
            .any(|v| v
                .ends_with(" passes 1 km from radar 0 (radius 3 km), inside its 1.5 km margin")),
        "{messages:?}"
    );
    assert!(
        messages
            .iter()
            .any(|v| v.ends_with(" passes 1 km from no-fly zone 0, inside its 1.5 km margin")),
        "{messages:?}"
    );
    // a radar's and a zone's own margin replace the default
    let own = Scenario::from_toml_str(
        &corridor("margin_km = 1.5")
            .replace("radius = 3\n", "radius = 3\nmargin_km = 0.5\n")
            .replace("[10, 15]]\n", "[10, 15]]\nmargin_km = 0\n"),
        "own.toml",
    )
    .unwrap();
    let m = path::evaluate(&own, &ThreatField::new(&own), &route);
    assert!(m.feasible(), "{:?}", m.violations);
}

#[test]
fn the_flyable_trajectory_keeps_the_margin() {
    let s = scenario("margin_km = 1.5");
    let world = World::new(s.clone());
    let mut r = plan(&s, "optimal");
    planner::add_trajectory(&world, &mut r, None).unwrap();
    let t = r.trajectory.unwrap();
    assert!(t.clear);
    let (radar, nofly) = clearances(&t.points);
    assert!(radar >= 1.5 - 1e-6, "{radar}");
    assert!(nofly >= 1.5 - 1e-6, "{nofly}");
    // the checker confirms the flown polyline through its points
    let pts: Vec<Point> = t.points.iter().map(|p| Point::new(p[0], p[1])).collect();
    let m = path::evaluate(&s, &ThreatField::new(&s), &pts);
    assert_eq!((m.threat_violations, m.no_fly_violations), (0, 0));
}

#[test]
fn a_world_update_keeps_the_margin_of_a_zone_added_and_removed() {
    let s = scenario("margin_km = 1.5");
    let mut world = World::new(s.clone());
    let fresh = World::new(s.clone());
    let zone = s.no_fly[0].clone();
    world.remove_no_fly(0).unwrap();
    world.add_no_fly(zone).unwrap();
    assert_eq!(world.lattice().free, fresh.lattice().free);
    assert_eq!(world.zones(), fresh.zones());
}

#[test]
fn bad_margins_are_refused_naming_the_field() {
    let message = |text: String| {
        Scenario::from_toml_str(&text, "s.toml")
            .unwrap_err()
            .to_string()
    };
    assert_eq!(
        message(corridor("margin_km = -0.1")),
        "s.toml:12: threat.margin_km: must be a distance from 0 to 10000 km, got -0.1"
    );
    assert_eq!(
        message(corridor("").replace("radius = 3\n", "radius = 3\nmargin_km = -1\n")),
        "s.toml:16: radar[0].margin_km: must be a distance from 0 to 10000 km, got -1"
    );
    assert_eq!(
        message(corridor("").replace("[10, 15]]\n", "[10, 15]]\nmargin_km = -2\n")),
        "s.toml:18: no_fly[0].margin_km: must be a distance from 0 to 10000 km, got -2"
    );
    assert_eq!(
        message(corridor("margin_km = 8.5")),
        "s.toml:2: start: [2, 10] is within the 8.5 km margin of no_fly[0]"
    );
}

#[test]
fn the_3d_checker_keeps_the_margin_around_each_radar_sphere() {
    // flat ground at 0 m; the radar's antenna 10 m up, 5 km from the leg at 100 m
    let text = |margin: &str| {
        format!(
            "name = \"flat\"\nstart = [2, 10]\ntarget = [37, 10]\n\
             [map]\ncells = [40, 21]\ncell_km = 1.0\norigin = [0, 0]\n\
             [uav]\nspeed_kmh = 360\nmax_load_factor = 4\n\
             [threat]\n{margin}\n\
             [[radar]]\ncenter = [20, 5]\nradius = 3\nheight_m = 10\n\
             [terrain]\nbase_m = 0\n"
        )
    };
    let leg = [Point::new(2.0, 10.0), Point::new(37.0, 10.0)];
    let violations = |margin: &str| {
        let s = Scenario::from_toml_str(&text(margin), "flat.toml").unwrap();
        let setup = antroute_core::space3d::Setup3d::from_scenario(&s)
            .unwrap()
            .unwrap();
        antroute_core::space3d::check(&s, &setup, 10_000.0, &leg, &[100.0, 100.0]).threat_violations
    };
    assert_eq!(violations(""), 0);
    assert_eq!(violations("margin_km = 1.9"), 0);
    assert_eq!(violations("margin_km = 2.1"), 1);
}

#[test]
fn the_flight_checker_keeps_the_margin_of_the_threats_it_knew() {
    use antroute_core::flight::check::{Known, check_flown};
    let s = scenario("margin_km = 1.5");
    fn known<T>(threat: T) -> Known<T> {
        Known {
            threat,
            from_km: 0.0,
            until_km: f64::INFINITY,
        }
    }
    let radars = [known(s.radars[0].clone())];
    let zones = [known(s.no_fly[0].clone())];
    // the straight line passes 1 km from both: inside the 1.5 km margins
    let straight = [Point::new(2.0, 10.0), Point::new(37.0, 10.0)];
    let c = check_flown(&s, &radars, &zones, &straight);
    assert!(!c.feasible);
    assert_eq!(
        c.violations,
        [
            "leg 0 (waypoints 0 to 1) passes 1 km from radar 0 (radius 3 km), inside its 1.5 km margin",
            "leg 0 (waypoints 0 to 1) passes 1 km from no-fly zone 0, inside its 1.5 km margin"
        ]
    );
    let none = scenario("");
    let c = check_flown(&none, &radars, &zones, &straight);
    assert!(c.feasible, "{:?}", c.violations);
}
