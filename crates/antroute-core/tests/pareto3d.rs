//! Issue 34: the exact front over [terrain] (`planner::pareto3d`), on a small map: every point
//! non-dominated and measured again by the independent 3D checker, the shortest point the 3D
//! shortest route that ignores the radars, the least-risk point the least-risk route.

use antroute_core::geom::Point;
use antroute_core::planner::pareto3d::{Front3dPoint, front3d};
use antroute_core::space3d::{self, Planned3d, Setup3d};
use antroute_core::threat::ThreatField;
use antroute_core::{Scenario, World};

/// 20 x 12 cells of 1 km, a ridge across the middle with a saddle, a radar behind it watching
/// the saddle, 8 headings, 200 m layers up to 1400 m.
fn scenario() -> Scenario {
    let text = "name = \"front3d\"\nstart = [1, 6]\ntarget = [18, 6]\n[map]\ncells = [20, 12]\n\
        cell_km = 1.0\norigin = [0, 0]\n[uav]\nspeed_kmh = 540\nmax_load_factor = 4\n\
        turn_limit_deg = 45\nheadings = 8\nmin_clearance_m = 100\nclimb_angle_deg = 10\n\
        altitude_step_m = 200\nceiling_m = 1400\n[threat]\ndetection_at_radius = 0.1\n\
        [[radar]]\ncenter = [13, 8]\nradius = 4\nheight_m = 20\n[terrain]\nbase_m = 50\n\
        [[terrain.peak]]\ncenter = [9, 2]\nheight_m = 900\nspread = [1.2, 3.0]\n\
        [[terrain.peak]]\ncenter = [9, 10]\nheight_m = 900\nspread = [1.2, 3.0]\n";
    Scenario::from_toml_str(text, "front3d.toml").unwrap()
}

fn front(swap: bool) -> (Vec<Front3dPoint>, Scenario, Setup3d) {
    let s = scenario();
    let setup = Setup3d::from_scenario(&s).unwrap().unwrap();
    let world = World::new(s.clone());
    let (points, _) = front3d(&world, &setup, f64::INFINITY, swap, || true, &|| false)
        .unwrap()
        .unwrap();
    (points, s, setup)
}

#[test]
fn every_point_of_the_3d_front_is_non_dominated_and_measured_again_by_the_3d_checker() {
    let (points, s, setup) = front(false);
    assert!(points.len() >= 2, "{} points", points.len());
    for w in points.windows(2) {
        assert!(w[0].cost < w[1].cost && w[0].hazard > w[1].hazard);
    }
    let threats = ThreatField::new(&s);
    for p in &points {
        let v = space3d::measure(&s, &threats, &setup, &p.waypoints, &p.altitudes_m).unwrap();
        let (m, c) = (&v.metrics, &v.check);
        assert!(m.endpoints_ok && m.turn_violations == 0 && m.no_fly_violations == 0);
        assert_eq!(
            (
                c.clearance_violations,
                c.climb_violations,
                c.ceiling_violations
            ),
            (0, 0, 0)
        );
        assert!(
            (c.length_km - p.cost).abs() < 1e-6,
            "{} {}",
            c.length_km,
            p.cost
        );
        // the checker's detection, by its own sight and integration: the search's within the
        // half metre by which the planner's sight counts more as seen
        if p.hazard.is_infinite() {
            assert_eq!(c.detection, 1.0);
        } else {
            assert!(
                c.hazard <= p.hazard * (1.0 + 1e-8) + 1e-12,
                "{} {}",
                c.hazard,
                p.hazard
            );
            assert!(
                c.hazard >= p.hazard * 0.999 - 1e-12,
                "{} {}",
                c.hazard,
                p.hazard
            );
        }
    }
}

#[test]
fn the_3d_fronts_shortest_point_is_the_3d_shortest_route_that_ignores_the_radars() {
    let (points, s, setup) = front(false);
    let mut open = s.clone();
    open.radars.clear();
    let mut open_setup = setup.clone();
    open_setup.antenna_m.clear();
    let Planned3d::Found(route) =
        space3d::optimal(&World::new(open), &open_setup, || true).unwrap()
    else {
        panic!("a route")
    };
    assert!(
        (points[0].cost - route.cost).abs() < 1e-6,
        "{} {}",
        points[0].cost,
        route.cost
    );
    assert!(points[0].waypoints.first() == Some(&Point::new(1.0, 6.0)));
}

#[test]
fn the_3d_fronts_least_risk_point_is_the_least_risk_route() {
    let (points, _, _) = front(false);
    let (least, _, _) = front(true);
    let (a, b) = (points.last().unwrap(), &least[0]);
    assert!(
        (a.hazard - b.hazard).abs() <= 1e-12 * b.hazard.max(1e-300),
        "{} {}",
        a.hazard,
        b.hazard
    );
    assert!((a.cost - b.cost).abs() < 1e-9);
}

#[test]
fn the_report_over_terrain_is_the_3d_front_measured_by_the_3d_checker() {
    let (points, s, setup) = front(false);
    let world = World::new(s.clone());
    let r = antroute_core::planner::pareto_report::report(
        &world,
        None,
        &mut antroute_core::executor::NoObserver,
    )
    .unwrap();
    assert_eq!(r.front.len(), points.len());
    let threats = ThreatField::new(&s);
    for (e, p) in r.front.iter().zip(&points) {
        let v = space3d::measure(&s, &threats, &setup, &p.waypoints, &p.altitudes_m).unwrap();
        assert_eq!(e.detection, v.check.detection);
        assert_eq!(e.length_km, v.check.length_km);
        assert_eq!(e.altitudes_m.as_deref(), Some(&p.altitudes_m[..]));
        assert!(e.feasible);
    }
    // the paper's route: optimal's forbid-mode route over the terrain, as the 3D checker sees it
    let Planned3d::Found(forbid) = space3d::optimal(&world, &setup, || true).unwrap() else {
        panic!("no forbid-mode route");
    };
    let f = r.forbid_route.unwrap();
    let measured =
        space3d::measure(&s, &threats, &setup, &forbid.waypoints, &forbid.altitudes_m).unwrap();
    assert_eq!(f.length_km, measured.check.length_km);
    assert_eq!(f.detection, measured.check.detection);
    // a length bound keeps the points at most that long
    let bound = r.front[r.front.len() / 2].length_km;
    let within = antroute_core::planner::pareto_report::report(
        &world,
        Some(bound),
        &mut antroute_core::executor::NoObserver,
    )
    .unwrap();
    assert_eq!(
        within.front,
        r.front
            .iter()
            .filter(|e| e.length_km <= bound)
            .cloned()
            .collect::<Vec<_>>()
    );
}

/// Stops as soon as it is asked (Ctrl-C at once).
struct StopAtOnce;

impl antroute_core::executor::Observer for StopAtOnce {
    fn observe_iter(
        &mut self,
        _: &antroute_core::executor::IterationStats,
        _: Option<antroute_core::executor::RouteView<'_>>,
    ) -> antroute_core::executor::Control {
        antroute_core::executor::Control::Stop
    }
    fn observe_setup(&mut self) -> antroute_core::executor::Control {
        antroute_core::executor::Control::Stop
    }
}

#[test]
fn a_stop_during_the_3d_fronts_set_up_ends_the_report_incomplete() {
    let world = World::new(scenario());
    let r = antroute_core::planner::pareto_report::report(&world, None, &mut StopAtOnce).unwrap();
    assert!(!r.complete);
    assert!(r.front.is_empty());
}
