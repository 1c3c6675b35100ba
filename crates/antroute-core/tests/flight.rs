//! Flying a plan with events: the new route of `optimal` is the optimum of a world built fresh
//! from the commit state, the turn limit holds across every switch, and nothing flown enters a
//! radar area after it is known unless the event says `unavoidable`; events are validated with
//! the file, line and field.

mod common;

use antroute_core::executor::NoObserver;
use antroute_core::flight::{EventStatus, Flight, FlightOptions, Replanner, Strategy};
use antroute_core::geom::{self, Point};
use antroute_core::planner::{self, aco::AcoParams};
use antroute_core::scenario::{Event, Scenario};
use antroute_core::{World, generate, presets};
use proptest::prelude::*;
use serde_json::json;

/// A pop-up on the planned route of `s`, at `place` of its length, appearing at `when` of that.
fn pop_up(s: &Scenario, place: f64, when: f64, radius: f64) -> Event {
    let world = World::new(s.clone());
    let r = planner::plan(&world, "optimal", &json!({}), 0, &mut NoObserver).unwrap();
    let wp = &r.waypoints;
    let i = ((wp.len() - 1) as f64 * place) as usize;
    let at_km = r.length_km.unwrap() * when * place;
    Event::radar(at_km, [wp[i][0] + 0.3, wp[i][1] - 0.2], radius)
}

fn colony() -> Replanner {
    Replanner::Colony {
        params: AcoParams {
            ants: 20,
            iterations: 40,
            ..AcoParams::default()
        },
        replan_iterations: 15,
        strategy: Strategy::Eta,
    }
}

/// The checks every flight must pass; gives the number of replans.
fn check_flight(s: &Scenario, flight: &Flight) -> usize {
    let report = flight.report();
    assert_ne!(report.status, "in_flight");
    let limit = s.uav.turn_limit_deg + 1e-6;
    assert!(
        common::max_turn(&report.flown_waypoints) <= limit,
        "{report:?}"
    );
    let unavoidable = report
        .events
        .iter()
        .any(|e| e.status == EventStatus::Unavoidable);
    assert_eq!(report.feasible, !unavoidable, "{:?}", report.violations);
    report
        .events
        .iter()
        .filter(|e| e.status == EventStatus::Replanned)
        .count()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

    #[test]
    fn optimal_replans_to_the_optimum_of_a_fresh_world_from_the_commit_state(
        seed in 0u64..10_000,
        place in 0.2..0.9f64,
        when in 0.0..1.0f64,
        radius in 0.8..3.5f64,
        reaction_s in 0.0..2.0f64,
    ) {
        let mut s = generate::generate(24, (1, 4), seed).unwrap();
        s.events.push(pop_up(&s, place, when, radius));
        let Ok(mut flight) = Flight::new(s.clone(), FlightOptions {
            reaction_s,
            certify: true,
            ..FlightOptions::new(Replanner::Optimal)
        }) else {
            // a pop-up that covers the target is refused: nothing to test
            return Ok(());
        };
        flight.fly_to_end().unwrap();
        check_flight(&s, &flight);
        for e in flight.records() {
            if e.status != EventStatus::Replanned {
                continue;
            }
            let c = e.commit_point.unwrap();
            let mut fresh = s.clone();
            fresh.events.clear();
            fresh.radars.push(e.event.radar.clone().unwrap());
            fresh.start = [c[0] as i64, c[1] as i64];
            fresh.uav.start_heading_deg = e.commit_heading_deg;
            fresh.uav.start_heading_range_deg = None;
            let world = World::try_new(fresh).unwrap();
            let r = planner::plan(&world, "optimal", &json!({}), 0, &mut NoObserver).unwrap();
            prop_assert_eq!(&r.waypoints, &e.route_after);
            prop_assert!(e.gap_to_optimal.unwrap().abs() < 1e-12);
        }
    }

    #[test]
    fn the_warm_colony_keeps_the_turn_limit_and_out_of_known_radar_areas(
        seed in 0u64..10_000,
        place in 0.2..0.9f64,
        when in 0.0..1.0f64,
        radius in 0.8..3.5f64,
    ) {
        let mut s = generate::generate(24, (1, 4), seed).unwrap();
        s.events.push(pop_up(&s, place, when, radius));
        let Ok(mut flight) = Flight::new(s.clone(), FlightOptions::new(colony())) else {
            return Ok(());
        };
        flight.fly_to_end().unwrap();
        check_flight(&s, &flight);
    }
}

#[test]
fn a_pop_up_on_the_uav_is_unavoidable_and_the_uav_leaves_soonest() {
    let s = presets::preset("paper-four-threats").unwrap();
    let mut flight = Flight::new(s.clone(), FlightOptions::new(Replanner::Optimal)).unwrap();
    flight.advance(40.0).unwrap();
    let (here, _) = flight.position();
    flight
        .add_event(Event::radar(0.0, [here.x, here.y], 2.0))
        .unwrap();
    flight.fly_to_end().unwrap();
    let report = flight.report();
    assert_eq!(report.status, "unavoidable");
    assert_eq!(report.events[0].status, EventStatus::Unavoidable);
    assert!(!report.feasible);
    assert!(
        report.violations[0].contains("radar"),
        "{:?}",
        report.violations
    );
    // the flight still reaches the target, keeping the turn limit
    assert_eq!(
        report.flown_waypoints.last(),
        Some(&[s.target[0] as f64, s.target[1] as f64])
    );
    assert!(common::max_turn(&report.flown_waypoints) <= s.uav.turn_limit_deg + 1e-6);
    // the continuation leaves the radar area: every leg after the second is outside it
    let c = Point::new(here.x, here.y);
    let after = &report.events[0].route_after;
    let inside = common::legs_entering(after, c, 2.0);
    assert!(inside <= 1, "{after:?}");
}

#[test]
fn a_pop_up_on_the_route_is_flown_round() {
    let s = presets::preset("paper-four-threats").unwrap();
    let mut with = s.clone();
    with.events.push(Event::radar(40.0, [2.0, 3.0], 3.0));
    for replanner in [Replanner::Optimal, colony()] {
        let options = FlightOptions::new(replanner);
        let reaction_ms = options.reaction_s * 1e3;
        let mut flight = Flight::new(with.clone(), options).unwrap();
        let before = flight.route().to_vec();
        let clock = std::time::Instant::now();
        flight.fly_to_end().unwrap();
        let flown_ms = clock.elapsed().as_secs_f64() * 1e3;
        let report = flight.report();
        assert_eq!(report.status, "arrived");
        assert!(report.feasible, "{:?}", report.violations);
        let e = &report.events[0];
        assert_eq!(e.status, EventStatus::Replanned);
        assert_eq!(e.known_at_km, Some(40.0));
        // the old route crossed the pop-up; the flown one goes round it
        let c = Point::new(2.0, 3.0);
        let crosses = |p: &[Point]| {
            p.windows(2)
                .any(|w| geom::segment_enters_circle(w[0], w[1], c, 3.0))
        };
        assert!(crosses(&before));
        let flown: Vec<Point> = report
            .flown_waypoints
            .iter()
            .map(|w| Point::new(w[0], w[1]))
            .collect();
        assert!(!crosses(&flown));
        // the commit point is one lattice move past the first point beyond 40 km + 0.1 s
        let commit = e.commit_at_km.unwrap();
        assert!(commit > 40.1 && commit < 40.1 + 2.0 * 2.3 * 3.0, "{commit}");
        // the replan's time is measured within the flight's, and `late` says whether it took
        // longer than the reaction time
        let replan_ms = e
            .replan_ms
            .expect("a replanned event says how long the replan took");
        assert!(
            (0.0..=flown_ms).contains(&replan_ms),
            "{replan_ms} of {flown_ms} ms"
        );
        assert_eq!(e.late, replan_ms > reaction_ms, "{replan_ms} ms");
    }
}

#[test]
fn with_a_sensor_range_a_pop_up_is_known_once_within_range() {
    let mut s = presets::preset("paper-four-threats").unwrap();
    s.events.push(Event::radar(10.0, [2.0, 3.0], 3.0));
    let mut flight = Flight::new(
        s.clone(),
        FlightOptions {
            sensor_range_km: Some(30.0),
            ..FlightOptions::new(Replanner::Optimal)
        },
    )
    .unwrap();
    flight.fly_to_end().unwrap();
    let report = flight.report();
    let e = &report.events[0];
    let p = e.position.unwrap();
    let d_km = Point::new(p[0], p[1]).dist(Point::new(2.0, 3.0)) * s.map.cell_km;
    assert!((d_km - 30.0).abs() < 1e-6, "{d_km}");
    assert!(e.known_at_km.unwrap() > 10.0);
    assert!(report.feasible, "{:?}", report.violations);
}

#[test]
fn a_radar_switched_off_opens_a_shorter_way() {
    let mut s = presets::preset("paper-four-threats").unwrap();
    s.events.push(Event {
        at_km: Some(5.0),
        at_s: None,
        radar: None,
        remove_radar: Some(2),
        no_fly: None,
    });
    let mut flight = Flight::new(s.clone(), FlightOptions::new(Replanner::Optimal)).unwrap();
    let planned = flight.route_km();
    flight.fly_to_end().unwrap();
    let report = flight.report();
    assert!(report.feasible, "{:?}", report.violations);
    assert!(report.flown_length_km <= planned + 1e-9);
}

fn toml_with(event: &str) -> String {
    let mut text = presets::preset("paper-four-threats").unwrap().to_toml();
    text.push_str("\n[[event]]\n");
    text.push_str(event);
    text
}

#[test]
fn bad_events_are_refused_with_file_line_and_field() {
    let line = |text: &str| text.lines().count();
    let text = toml_with("at_km = 40\nradar = { center = [40, 3], radius = 3 }\n");
    assert_eq!(
        Scenario::from_toml_str(&text, "s.toml")
            .unwrap_err()
            .to_string(),
        format!(
            "s.toml:{}: event[0].radar.center: must lie on the map (x from -16 to 15, y from -16 \
             to 15), got [40, 3]",
            line(&text)
        )
    );
    let text = toml_with("at_km = 4\nremove_radar = 7\n");
    assert_eq!(
        Scenario::from_toml_str(&text, "s.toml")
            .unwrap_err()
            .to_string(),
        format!(
            "s.toml:{}: event[0].remove_radar: there is no radar 7: the scenario has 4, numbered \
             0 to 3",
            line(&text)
        )
    );
    let text = toml_with("at_km = -1\nremove_radar = 0\n");
    assert_eq!(
        Scenario::from_toml_str(&text, "s.toml")
            .unwrap_err()
            .to_string(),
        format!(
            "s.toml:{}: event[0].at_km: must be a distance flown from 0 to 1000000000 km, got -1",
            line(&text) - 1
        )
    );
    let text = toml_with("at_km = 4\n");
    let e = Scenario::from_toml_str(&text, "s.toml")
        .unwrap_err()
        .to_string();
    assert!(
        e.ends_with("event[0]: give exactly one of radar, remove_radar and no_fly"),
        "{e}"
    );
    // beyond the route: refused when the flight plans it
    let text = toml_with("at_km = 400\nremove_radar = 0\n");
    let s = Scenario::from_toml_str(&text, "s.toml").unwrap();
    let e = Flight::new(s, FlightOptions::new(Replanner::Optimal))
        .err()
        .unwrap()
        .to_string();
    assert_eq!(
        e,
        "paper-four-threats: event[0].at_km: must be within the route planned before take-off \
         (0 to 110.597 km), got 400"
    );
}
