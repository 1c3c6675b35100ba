//! The 3D lattice over terrain (issue 16): `optimal` over it returns routes the independent 3D
//! checker accepts, never costs more than a route built by hand, equals the 2D optimum over flat
//! ground with one layer, and flies past a radar in the shadow of a ridge.

use antroute_core::geom::Point;
use antroute_core::planner::lattice_search::shortest_route;
use antroute_core::space3d::{self, Planned3d, Route3d, Setup3d};
use antroute_core::terrain::{GridFrame, Peak, Terrain};
use antroute_core::{Scenario, World};
use proptest::prelude::*;

fn scenario(size: i64, start: [i64; 2], target: [i64; 2], radars: &[(f64, f64, f64)]) -> Scenario {
    let mut text = format!(
        "start = [{}, {}]\ntarget = [{}, {}]\n[map]\ncells = [{size}, {size}]\ncell_km = 1.0\n\
         origin = [{}, {}]\n",
        start[0],
        start[1],
        target[0],
        target[1],
        -size / 2,
        -size / 2
    );
    for (x, y, r) in radars {
        text += &format!("[[radar]]\ncenter = [{x}, {y}]\nradius = {r}\n");
    }
    Scenario::from_toml_str(&text, "t.toml").unwrap()
}

fn terrain(s: &Scenario, base: f64, peaks: &[Peak]) -> Terrain {
    Terrain::from_peaks("t.toml", GridFrame::of_map(&s.map), base, peaks).unwrap()
}

fn found(world: &World, setup: &Setup3d) -> Option<Route3d> {
    match space3d::optimal(world, setup, || true).unwrap() {
        Planned3d::Found(r) => Some(r),
        Planned3d::NoPath => None,
        Planned3d::Stopped => unreachable!("never stopped"),
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(12))]

    /// Over flat ground at 0 m with one layer (100 m, the antennas at that altitude, so each
    /// radar's sphere cuts the layer in its 2D circle), the 3D optimum is the 2D one: the same
    /// cells and the same length.
    #[test]
    fn flat_ground_with_one_layer_gives_the_2d_route(
        radars in prop::collection::vec((-5.5f64..5.5, -8.0f64..8.0, 1.5f64..4.0), 1..5),
    ) {
        let s = scenario(24, [-10, -3], [10, 4], &radars);
        let world = World::new(s.clone());
        let mut setup = Setup3d::new(terrain(&s, 0.0, &[]), radars.len());
        setup.antenna_m = vec![100.0; radars.len()];
        let planar = shortest_route(&world, None);
        let route = found(&world, &setup);
        match (planar, route) {
            (None, None) => {}
            (Some((cells, length)), Some(r)) => {
                let points: Vec<Point> = cells.iter().map(|&c| world.lattice().point(c)).collect();
                prop_assert_eq!(&r.waypoints, &points);
                prop_assert!((r.cost - length).abs() < 1e-9, "{} vs {}", r.cost, length);
                prop_assert!(r.altitudes_m.iter().all(|&z| z == 100.0));
                space3d::verify(&world, &setup, &r).unwrap();
            }
            (p, r) => prop_assert!(false, "2D {:?} vs 3D {:?}", p.is_some(), r.is_some()),
        }
    }

    /// Over random eq. 9 terrain with radars, every optimal route passes the independent
    /// checker, and it costs no more than the 2D optimum flown level at the top layer (a route of
    /// the lattice whenever the start and target are at that altitude).
    #[test]
    fn optimal_routes_pass_the_checker_and_beat_the_lifted_2d_route(
        peaks in prop::collection::vec(
            (-10.0f64..10.0, -10.0f64..10.0, 100.0f64..1200.0, 1.5f64..5.0), 1..4),
        radars in prop::collection::vec(
            (-4.0f64..4.0, -9.0f64..9.0, 2.0f64..6.0, 5.0f64..40.0), 1..4),
        climb in 5.0f64..20.0,
        exposure_weight in prop_oneof![Just(0.0), 0.5f64..5.0],
    ) {
        let circles: Vec<(f64, f64, f64)> = radars.iter().map(|r| (r.0, r.1, r.2)).collect();
        let s = scenario(24, [-11, -2], [11, 3], &circles);
        let world = World::new(s.clone());
        let peaks: Vec<Peak> = peaks
            .iter()
            .map(|&(x, y, h, w)| Peak { center: [x, y], height_m: h, spread: [w, w * 1.3] })
            .collect();
        let mut setup = Setup3d::new(terrain(&s, 50.0, &peaks), radars.len());
        setup.antenna_m = radars.iter().map(|r| r.3).collect();
        setup.params.climb_angle_deg = climb;
        setup.params.exposure_weight = exposure_weight;
        if let Some(r) = found(&world, &setup) {
            let v = space3d::verify(&world, &setup, &r).unwrap();
            // the same objective; the planner counts a sample as seen from half a metre below
            // where the exact ray clears (`sight::SIGHT_MARGIN_M`), so its exposure is never less
            prop_assert!(r.cost >= v.check.cost - 1e-9 && r.cost <= v.check.cost * 1.01,
                "checker's cost {} vs planner's {}", v.check.cost, r.cost);
            if exposure_weight == 0.0 {
                prop_assert!((v.check.cost - r.cost).abs() <= 1e-9 * r.cost);
            }
        }
        // the 2D optimum, level at the top layer (costs compared as lengths, which both sides
        // measure alike)
        setup.params.exposure_weight = 0.0;
        let top = space3d::ceiling_m(&world, &setup).unwrap();
        setup.params.start_alt_m = Some(top);
        setup.params.target_alt_m = Some(top);
        if let Some((cells, _)) = shortest_route(&world, None) {
            let waypoints: Vec<Point> = cells.iter().map(|&c| world.lattice().point(c)).collect();
            let lifted = Route3d { altitudes_m: vec![top; waypoints.len()], waypoints, cost: 0.0 };
            let v = space3d::verify(&world, &setup, &lifted).unwrap();
            let best = found(&world, &setup).expect("the lifted route is one");
            space3d::verify(&world, &setup, &best).unwrap();
            prop_assert!(best.cost <= v.check.cost + 1e-9, "{} > {}", best.cost, v.check.cost);
        }
    }
}

/// A ridge 800 m high between the route and a radar: flying low, the straight route passes
/// through the radar's 2D circle in the ridge's shadow, which the 2D planner must go round.
#[test]
fn a_radar_behind_a_ridge_is_flown_past_in_its_shadow() {
    let s = scenario(40, [-16, 0], [16, 0], &[(0.0, 6.0, 10.0)]);
    let world = World::new(s.clone());
    let ridge = Peak {
        center: [0.0, 3.0],
        height_m: 800.0,
        spread: [40.0, 1.0],
    };
    let setup = Setup3d::new(terrain(&s, 0.0, &[ridge]), 1);
    let r = found(&world, &setup).expect("a route in the shadow");
    let v = space3d::verify(&world, &setup, &r).unwrap();
    assert_eq!(v.check.masked_crossings, 1);
    assert!(
        v.metrics.threat_violations > 0,
        "the track enters the 2D circle"
    );
    let (_, planar) = shortest_route(&world, None).unwrap();
    assert!(
        r.cost < planar - 1.0,
        "3D {} km against the 2D detour's {planar}",
        r.cost
    );
    assert!(v.check.min_agl_m >= 100.0 - 1e-6 && v.check.max_agl() < 400.0);
}

/// The world keeps the 3D lattice's tables for its later plans, under the set-up they were made
/// for: another ground or another clearance on the same world plans as on a world made anew.
#[test]
fn a_world_plans_each_3d_set_up_as_a_new_world_would() {
    let s = scenario(40, [-16, 0], [16, 0], &[(0.0, 6.0, 10.0)]);
    let ridge = Peak {
        center: [0.0, 3.0],
        height_m: 800.0,
        spread: [40.0, 1.0],
    };
    let behind_ridge = Setup3d::new(terrain(&s, 0.0, &[ridge]), 1);
    let flat = Setup3d::new(terrain(&s, 0.0, &[]), 1);
    let mut high = behind_ridge.clone();
    high.params.min_clearance_m = 300.0;
    let world = World::new(s.clone());
    for setup in [&behind_ridge, &flat, &high, &behind_ridge] {
        let fresh = found(&World::new(s.clone()), setup);
        assert_eq!(found(&world, setup), fresh);
    }
    // and the set-ups do plan differently: the flat ground has no shadow to fly in
    let (shadow, open) = (found(&world, &behind_ridge), found(&world, &flat));
    assert_ne!(shadow, open);
    assert!(shadow.unwrap().cost < open.map_or(f64::INFINITY, |r| r.cost));
}

#[test]
fn too_many_layers_are_refused_before_allocation_naming_the_step() {
    let s = scenario(24, [-10, 0], [10, 0], &[]);
    let world = World::new(s.clone());
    let hill = Peak {
        center: [0.0, 0.0],
        height_m: 800.0,
        spread: [1.0, 1.0],
    };
    let mut setup = Setup3d::new(terrain(&s, 0.0, &[hill]), 0);
    setup.params.altitude_step_m = 2.0;
    let e = space3d::optimal(&world, &setup, || true)
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with("unnamed: uav.altitude_step_m: 2 m layers from 100 m to the ceiling"),
        "{e}"
    );
    assert!(
        e.ends_with("layers (limit 254); use a larger altitude_step_m or a lower ceiling_m"),
        "{e}"
    );
    setup.params.altitude_step_m = 50.0;
    setup.params.start_alt_m = Some(120.0);
    let e = space3d::optimal(&world, &setup, || true)
        .unwrap_err()
        .to_string();
    assert_eq!(
        e,
        "unnamed: uav.start_alt_m: 120 m is not an allowed layer there: the layers are 100 m + k \
         x 50 m up to 900 m, and the ground there is 0 m, so the lowest allowed is 100 m"
    );
}

/// The eq. 9 presets, set up from their `[terrain]` and `[uav]` keys: `optimal` finds a route
/// the checker accepts, and over the valley radar it flies through the radar's 2D circle hidden.
#[test]
fn the_terrain_presets_plan_in_3d_from_their_scenario_keys() {
    for name in ["terrain-ridge", "terrain-valley-radar"] {
        let s = antroute_core::presets::preset(name).unwrap();
        let world = World::new(s.clone());
        let setup = Setup3d::from_scenario(&s)
            .unwrap()
            .expect("a terrain scenario");
        let r = found(&world, &setup).unwrap_or_else(|| panic!("{name}: no route"));
        let v = space3d::verify(&world, &setup, &r).unwrap();
        assert!(
            v.check.min_agl_m >= setup.params.min_clearance_m - 1e-6,
            "{name}"
        );
        if name == "terrain-valley-radar" {
            assert_eq!(v.check.masked_crossings, 1, "{name}");
        }
    }
    let flat = scenario(24, [-10, 0], [10, 0], &[]);
    assert!(Setup3d::from_scenario(&flat).unwrap().is_none());
}

#[test]
fn a_world_updated_by_radars_and_zones_plans_in_3d_as_a_new_world_would() {
    // the ground tables and the radar tables are kept across a radar added or removed
    // (`cached_across_radars`; the radar tables under the antennas they were made for, and
    // those for the new antennas made from them); a zone changes the moves, so both are made
    // again
    use antroute_core::scenario::{NoFlyZone, RadarSpec};
    let plan = |w: &World| {
        let setup = Setup3d::from_scenario(w.scenario()).unwrap().unwrap();
        found(w, &setup)
    };
    let fresh = |w: &World| plan(&World::new(w.scenario().clone()));
    let mut world = World::new(antroute_core::presets::preset("terrain-ridge").unwrap());
    let before = plan(&world).expect("a route over the ridge");
    assert_eq!(world.kept_setups(), 2);
    // a radar on a mast over the route's middle: the route must change
    let mid = before.waypoints[before.waypoints.len() / 2];
    let mut radar = RadarSpec::new([mid.x, mid.y], 3.0);
    radar.height_m = Some(600.0);
    world.add_radar(radar).unwrap();
    assert_eq!(
        world.kept_setups(),
        2,
        "the ground and radar tables are kept"
    );
    let with_radar = plan(&world);
    assert_eq!(with_radar, fresh(&world));
    assert_ne!(with_radar.as_ref(), Some(&before));
    // a zone on the new route's middle
    let route = with_radar.expect("a route round the mast");
    let p = route.waypoints[route.waypoints.len() / 2];
    world
        .add_no_fly(NoFlyZone {
            polygon: vec![
                [p.x - 1.0, p.y - 1.0],
                [p.x + 1.0, p.y - 1.0],
                [p.x + 1.0, p.y + 1.0],
                [p.x - 1.0, p.y + 1.0],
            ],
            name: None,
            margin_km: None,
        })
        .unwrap();
    assert_eq!(world.kept_setups(), 0);
    let with_zone = plan(&world);
    assert_eq!(with_zone, fresh(&world));
    assert_ne!(with_zone.as_ref(), Some(&route));
    // the mast switched off again
    let last = world.scenario().radars.len() - 1;
    world.remove_radar(last).unwrap();
    assert_eq!(plan(&world), fresh(&world));
}
