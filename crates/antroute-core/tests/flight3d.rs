//! Flying over terrain (issue 17's 3D part): the replan starts at the commit state (cell,
//! heading, altitude), the new route of `optimal` is the 3D optimum of a world built fresh from
//! that state, the flown path passes the independent 3D check (clearance, climb, ceiling, every
//! radar's exact sight over the stretch it was known) unless an event says `unavoidable`, a
//! pop-up hidden by the terrain need not be avoided while one that sees the route must, the
//! world's kept 3D set-ups are not rebuilt for a new start altitude, and events over terrain
//! are validated with the file, line and field.

mod common;

use antroute_core::flight::{EventRecord, EventStatus, Flight, FlightOptions, Replanner, Strategy};
use antroute_core::geom::{self, Point};
use antroute_core::planner::aco::AcoParams;
use antroute_core::scenario::{Event, RadarSpec, Scenario};
use antroute_core::space3d::{self, Planned3d, Setup3d, Space3d};
use antroute_core::{World, generate, presets};
use proptest::prelude::*;

fn preset(name: &str) -> Scenario {
    presets::preset(name).unwrap()
}

/// A pop-up radar of `radius` with an antenna `height_m` above the ground, centred near the
/// point at `place` of the route `flight` planned, appearing at `when` of that distance.
fn pop_up(flight: &Flight, place: f64, when: f64, radius: f64, height_m: f64) -> Event {
    let route = flight.route();
    let i = ((route.len() - 1) as f64 * place) as usize;
    Event {
        at_km: Some(flight.route_km() * place * when),
        at_s: None,
        radar: Some(RadarSpec {
            height_m: Some(height_m),
            ..RadarSpec::new([route[i].x + 0.3, route[i].y - 0.2], radius)
        }),
        remove_radar: None,
        no_fly: None,
    }
}

fn colony(strategy: Strategy) -> Replanner {
    Replanner::Colony {
        params: AcoParams {
            ants: 20,
            iterations: 30,
            ..AcoParams::default()
        },
        replan_iterations: 10,
        strategy,
    }
}

/// Flies `s` with `events` to the target.
fn fly(s: &Scenario, events: &[Event], replanner: Replanner, seed: u64) -> Flight {
    let mut options = FlightOptions::new(replanner);
    options.seed = seed;
    let mut with = s.clone();
    with.events = events.to_vec();
    let mut flight = Flight::new(with, options).unwrap();
    flight.fly_to_end().unwrap();
    flight
}

/// The checks every 3D flight must pass: arrived at the target at its altitude, the turn limit
/// kept everywhere (across every switch), the altitude continuous and the climb limit kept at
/// every switch, and feasible exactly when no event was unavoidable. Gives the replans.
fn check_flight(s: &Scenario, flight: &Flight) -> usize {
    let report = flight.report();
    assert_ne!(report.status, "in_flight");
    assert_eq!(
        report.flown_waypoints.last(),
        Some(&[s.target[0] as f64, s.target[1] as f64])
    );
    assert!(common::max_turn(&report.flown_waypoints) <= s.uav.turn_limit_deg + 1e-6);
    let alts = report.flown_altitudes_m.as_ref().expect("altitudes");
    assert_eq!(alts.len(), report.flown_waypoints.len());
    let tan = s.uav.climb_angle_deg().to_radians().tan();
    for (w, z) in report.flown_waypoints.windows(2).zip(alts.windows(2)) {
        let horizontal_m = (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]) * s.map.cell_km * 1000.0;
        assert!(
            (z[1] - z[0]).abs() <= tan * horizontal_m + 1e-6,
            "{w:?} {z:?}"
        );
    }
    assert!(report.min_agl_m.unwrap() >= s.uav.min_clearance_m() - 1e-6);
    let unavoidable = report
        .events
        .iter()
        .any(|e| e.status == EventStatus::Unavoidable);
    assert_eq!(report.feasible, !unavoidable, "{:?}", report.violations);
    for e in &report.events {
        if e.status == EventStatus::Replanned || e.status == EventStatus::Unavoidable {
            // the new route starts at the commit state, altitude included
            assert_eq!(e.route_after.first(), e.commit_point.as_ref());
            assert_eq!(
                e.route_after_altitudes_m.first(),
                e.commit_altitude_m.as_ref()
            );
            assert_eq!(e.route_before.first(), e.commit_point.as_ref());
            assert_eq!(
                e.route_before_altitudes_m.first(),
                e.commit_altitude_m.as_ref()
            );
        }
    }
    report
        .events
        .iter()
        .filter(|e| e.status == EventStatus::Replanned)
        .count()
}

/// The scenario of a world built fresh from event `e`'s commit state: the flight's scenario
/// with the radars known then, its start the commit cell, flying the commit heading, at the
/// commit altitude.
fn fresh(s: &Scenario, popped: &[Event], e: &EventRecord) -> Scenario {
    let mut f = s.clone();
    f.events.clear();
    f.radars.extend(
        popped
            .iter()
            .filter_map(|p| p.radar.clone())
            .take(e.index + 1),
    );
    let p = e.commit_point.unwrap();
    f.start = [p[0].round() as i64, p[1].round() as i64];
    f.uav.start_heading_deg = e.commit_heading_deg;
    f.uav.start_heading_range_deg = None;
    f.uav.start_alt_m = e.commit_altitude_m;
    f
}

#[test]
fn optimal_replans_from_the_commit_state_to_the_fresh_3d_optimum() {
    for name in ["terrain-ridge", "terrain-valley-radar"] {
        let s = preset(name);
        let planned = Flight::new(s.clone(), FlightOptions::new(Replanner::Optimal)).unwrap();
        // an antenna 300 m up on the route's middle sees the route there
        let events = [pop_up(&planned, 0.5, 0.4, 3.0, 300.0)];
        let flight = fly(&s, &events, Replanner::Optimal, 0);
        assert_eq!(check_flight(&s, &flight), 1, "{name}");
        let report = flight.report();
        assert!(report.feasible, "{name}: {:?}", report.violations);
        let e = &report.events[0];
        // the commit state: a lattice point of the old route, the heading of the move into
        // it and the old route's altitude there
        let before = planned.route();
        let c = before
            .iter()
            .position(|p| [p.x, p.y] == e.commit_point.unwrap())
            .expect("the commit point is on the old route");
        let (a, b) = (before[c - 1], before[c]);
        assert_eq!(
            e.commit_heading_deg,
            Some(geom::heading_deg(b.x - a.x, b.y - a.y))
        );
        assert_eq!(
            e.commit_altitude_m,
            Some(planned.route_altitudes_m().unwrap()[c])
        );
        // the old route crossed the pop-up where it sees it: the new one is longer
        assert!(e.after_km.unwrap() > e.before_km.unwrap() + 1e-9, "{name}");
        // an independent re-plan: the 3D optimum of a fresh world from the commit state
        let f = fresh(&s, &events, e);
        let world = World::new(f.clone());
        let setup = Setup3d::from_scenario(&f).unwrap().unwrap();
        let Planned3d::Found(optimum) = space3d::optimal(&world, &setup, || true).unwrap() else {
            panic!("{name}: no fresh optimum");
        };
        let after: Vec<[f64; 2]> = optimum.waypoints.iter().map(|p| [p.x, p.y]).collect();
        assert_eq!(e.route_after, after, "{name}");
        assert_eq!(e.route_after_altitudes_m, optimum.altitudes_m, "{name}");
        // `after_km` is the route's 3D length, as the 3D checker measures it (not the search's
        // cost, which is the 3D length only while both cost weights are 0)
        let measured = space3d::verify(&world, &setup, &optimum).unwrap();
        assert!(
            (e.after_km.unwrap() - measured.check.length_km).abs() < 1e-9,
            "{name}"
        );
    }
}

#[test]
fn certify_gives_the_gap_of_two_3d_lengths_to_the_certified_optimum_from_the_same_state() {
    let s = preset("terrain-ridge");
    let planned = Flight::new(s.clone(), FlightOptions::new(Replanner::Optimal)).unwrap();
    let events = [pop_up(&planned, 0.5, 0.4, 3.0, 300.0)];
    let mut options = FlightOptions::new(colony(Strategy::Keep));
    options.certify = true;
    let mut with = s.clone();
    with.events = events.to_vec();
    let mut flight = Flight::new(with, options).unwrap();
    flight.fly_to_end().unwrap();
    check_flight(&s, &flight);
    let e = &flight.records()[0];
    let f = fresh(&s, &events, e);
    // the flight's optimum is the certificate's from the same state: the optimum's 3D length as
    // the 3D checker measures it (what `certify` reports and what `after_km` is)
    let world = World::new(f.clone());
    let mut certified = antroute_core::planner::plan(
        &world,
        "optimal",
        &serde_json::json!({}),
        0,
        &mut antroute_core::executor::NoObserver,
    )
    .unwrap();
    antroute_core::planner::certify(&world, &mut certified).unwrap();
    let optimal_km = certified.optimal_length_km.unwrap();
    assert_eq!(e.optimal_km, Some(optimal_km));
    assert_eq!(certified.length_km, Some(optimal_km));
    // length over length: the colony's continuation is never shorter than the optimum
    let gap = e.gap_to_optimal.unwrap();
    assert!(gap >= -1e-12, "the colony beat the optimum: {gap}");
    assert_eq!(gap, e.after_km.unwrap() / optimal_km - 1.0);
}

#[test]
fn the_same_seed_gives_the_same_3d_flight() {
    let s = preset("terrain-ridge");
    let planned = Flight::new(s.clone(), FlightOptions::new(Replanner::Optimal)).unwrap();
    let events = [
        pop_up(&planned, 0.4, 0.3, 3.0, 200.0),
        pop_up(&planned, 0.75, 0.8, 2.5, 100.0),
    ];
    for strategy in [
        Strategy::Keep,
        Strategy::Eta,
        Strategy::Restart,
        Strategy::Cold,
    ] {
        let strip = |f: &Flight| {
            let mut r = f.report();
            for e in &mut r.events {
                e.replan_ms = None;
                e.late = false;
            }
            serde_json::to_string(&r).unwrap()
        };
        let one = fly(&s, &events, colony(strategy), 7);
        let two = fly(&s, &events, colony(strategy), 7);
        assert_eq!(strip(&one), strip(&two), "{strategy:?}");
        check_flight(&s, &one);
    }
}

/// The flown route of terrain-valley-radar through its radar's 2D circle in the terrain's
/// shadow, and the first point of it inside the circle.
fn shadow_crossing(s: &Scenario, flight: &Flight) -> usize {
    let r = &s.radars[0];
    let c = Point::new(r.center[0], r.center[1]);
    flight
        .route()
        .iter()
        .position(|p| p.dist(c) < r.radius)
        .expect("the valley's route passes inside the 2D circle, hidden by the rim")
}

#[test]
fn a_pop_up_hidden_by_the_terrain_is_not_avoided_and_one_that_sees_the_route_is() {
    let s = preset("terrain-valley-radar");
    let planned = Flight::new(s.clone(), FlightOptions::new(Replanner::Optimal)).unwrap();
    shadow_crossing(&s, &planned);
    // a second radar beside the valley's on its floor, as low: the rim hides the route from it
    // as from the first, though the route crosses its 2D circle
    let r = &s.radars[0];
    let low = |height_m: f64| Event {
        at_km: Some(1.0),
        at_s: None,
        radar: Some(RadarSpec {
            height_m: Some(height_m),
            ..RadarSpec::new([r.center[0] + 0.5, r.center[1] + 0.5], r.radius)
        }),
        remove_radar: None,
        no_fly: None,
    };
    let hidden = fly(&s, &[low(10.0)], Replanner::Optimal, 0);
    check_flight(&s, &hidden);
    let report = hidden.report();
    let e = &report.events[0];
    assert_eq!(e.status, EventStatus::Replanned);
    assert!(report.feasible, "{:?}", report.violations);
    // not avoided: the route after is as long as before, still through the 2D circle
    assert!((e.after_km.unwrap() - e.before_km.unwrap()).abs() < 1e-9);
    let c = Point::new(r.center[0] + 0.5, r.center[1] + 0.5);
    assert!(
        e.route_after
            .windows(2)
            .any(|w| geom::segment_enters_circle(
                Point::new(w[0][0], w[0][1]),
                Point::new(w[1][0], w[1][1]),
                c,
                r.radius
            ))
    );
    // the same radar on a 900 m mast sees over the rim: the route must go round
    let seen = fly(&s, &[low(900.0)], Replanner::Optimal, 0);
    check_flight(&s, &seen);
    let report = seen.report();
    let e = &report.events[0];
    assert_eq!(e.status, EventStatus::Replanned);
    assert!(report.feasible, "{:?}", report.violations);
    assert!(e.after_km.unwrap() > e.before_km.unwrap() + 1e-6);
}

#[test]
fn a_pop_up_that_sees_the_uav_is_unavoidable_and_the_uav_leaves_its_area() {
    let s = preset("terrain-ridge");
    let mut options = FlightOptions::new(Replanner::Optimal);
    options.seed = 0;
    let mut flight = Flight::new(s.clone(), options).unwrap();
    flight.advance(20.0).unwrap();
    let (here, _) = flight.position();
    let radar = RadarSpec {
        height_m: Some(300.0),
        ..RadarSpec::new([here.x, here.y], 2.5)
    };
    flight
        .add_event(Event {
            at_km: Some(0.0),
            at_s: None,
            radar: Some(radar),
            remove_radar: None,
            no_fly: None,
        })
        .unwrap();
    flight.fly_to_end().unwrap();
    check_flight(&s, &flight);
    let report = flight.report();
    assert_eq!(report.status, "unavoidable");
    assert_eq!(report.events[0].status, EventStatus::Unavoidable);
    assert!(!report.feasible);
    assert!(
        report.violations.iter().any(|v| v.contains("radar 2")),
        "{:?}",
        report.violations
    );
    // it leaves the area: the legs after the commit point inside the pop-up's 2D circle are
    // the few it takes to get out
    let c = Point::new(here.x, here.y);
    let after = &report.events[0].route_after;
    let inside = common::legs_entering(after, c, 2.5);
    assert!(inside <= 3, "{after:?}");
}

#[test]
fn the_kept_3d_set_ups_survive_a_new_start_altitude_and_a_new_radar() {
    let s = preset("terrain-ridge");
    let mut world = World::new(s.clone());
    let mut setup = Setup3d::from_scenario(&s).unwrap().unwrap();
    // the ground tables and the radar tables
    Space3d::new(&world, &setup).unwrap();
    assert_eq!(world.kept_setups(), 2);
    // the start moved and climbed: the tables are read again, not made again
    world.set_start([-10, 2], 0.0).unwrap();
    setup.params.start_alt_m = Some(750.0);
    let space = Space3d::new(&world, &setup).unwrap();
    assert_eq!(space.start_altitude_m(), 750.0);
    assert_eq!(world.kept_setups(), 2);
    // a set-up that differs in what the tables depend on is kept beside it
    let mut other = setup.clone();
    other.params.min_clearance_m = 150.0;
    other.params.start_alt_m = None;
    Space3d::new(&world, &other).unwrap();
    assert_eq!(world.kept_setups(), 4);
    // a new radar is a new map, but both kinds of tables are kept across it: the ground tables
    // depend on no radar, and the radar tables are kept under the antennas they were made for
    // (tests/space3d.rs: the plans are the fresh world's)
    world.add_radar(RadarSpec::new([10.0, 5.0], 3.0)).unwrap();
    assert_eq!(world.kept_setups(), 4);
    // the radar tables for the new antennas, made from the kept ones, are kept beside them
    let setup = Setup3d::from_scenario(world.scenario()).unwrap().unwrap();
    Space3d::new(&world, &setup).unwrap();
    assert_eq!(world.kept_setups(), 5);
}

fn toml_with(base: &str, event: &str) -> String {
    let mut text = preset(base).to_toml();
    text.push_str("\n[[event]]\n");
    text.push_str(event);
    text
}

#[test]
fn bad_events_over_terrain_are_refused_with_file_line_and_field() {
    let line = |text: &str| text.lines().count();
    let text = toml_with(
        "terrain-ridge",
        "at_km = 10\nradar = { center = [3, 3], radius = 3, height_m = 5000 }\n",
    );
    assert_eq!(
        Scenario::from_toml_str(&text, "s.toml")
            .unwrap_err()
            .to_string(),
        format!(
            "s.toml:{}: event[0].radar.height_m: must be from 0 to 1000 m above the ground, got \
             5000",
            line(&text)
        )
    );
    let text = toml_with(
        "terrain-ridge",
        "at_km = 10\nradar = { center = [30, 3], radius = 3 }\n",
    );
    assert_eq!(
        Scenario::from_toml_str(&text, "s.toml")
            .unwrap_err()
            .to_string(),
        format!(
            "s.toml:{}: event[0].radar.center: must lie on the map (x from -24 to 23, y from -24 \
             to 23), got [30, 3]",
            line(&text)
        )
    );
    // flat: an antenna height means nothing without terrain, and is refused, not ignored
    let text = toml_with(
        "paper-four-threats",
        "at_km = 10\nradar = { center = [3, 3], radius = 3, height_m = 20 }\n",
    );
    assert_eq!(
        Scenario::from_toml_str(&text, "s.toml")
            .unwrap_err()
            .to_string(),
        format!(
            "s.toml:{}: event[0].radar.height_m: takes effect only over terrain (a pop-up's \
             antenna height, for its line of sight); add a [terrain] table or remove the key",
            line(&text)
        )
    );
    // beyond the route: refused when the flight plans it
    let text = toml_with("terrain-ridge", "at_km = 400\nremove_radar = 0\n");
    let s = Scenario::from_toml_str(&text, "s.toml").unwrap();
    let e = Flight::new(s, FlightOptions::new(Replanner::Optimal))
        .err()
        .unwrap()
        .to_string();
    assert!(
        e.starts_with("terrain-ridge: event[0].at_km: must be within the route planned"),
        "{e}"
    );
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 8, ..ProptestConfig::default() })]

    #[test]
    fn a_3d_flight_passes_the_3d_check_unless_an_event_is_unavoidable(
        seed in 0u64..1000,
        place in 0.2f64..0.8,
        when in 0.0f64..0.9,
        radius in 1.5f64..4.0,
        height in 10.0f64..400.0,
        warm in any::<bool>(),
    ) {
        let s = generate::generate_terrain(24, (1, 3), seed).unwrap();
        let planned = Flight::new(s.clone(), FlightOptions::new(Replanner::Optimal)).unwrap();
        let event = pop_up(&planned, place, when, radius, height);
        let mut with = s.clone();
        with.events = vec![event.clone()];
        // a pop-up over the target is refused by the scenario's rules: nothing to fly
        prop_assume!(with.validate("s").is_ok());
        let replanner = if warm { colony(Strategy::Eta) } else { Replanner::Optimal };
        let flight = fly(&s, &[event], replanner, seed);
        check_flight(&s, &flight);
    }
}
