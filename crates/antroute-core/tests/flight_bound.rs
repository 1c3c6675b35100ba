//! A flight's work is bounded: the events known at the same moment are one world update and one
//! replan, a flight whose estimated work exceeds its time limit is refused before take-off (and
//! an event added that would make it so), and an event removing a radar already removed is
//! refused with the file, line and field.

use antroute_core::Error;
use antroute_core::flight::{EventStatus, Flight, FlightOptions, Replanner};
use antroute_core::geom::Point;
use antroute_core::presets;
use antroute_core::scenario::{Event, Scenario};

/// `n` pop-up radars of radius 1 spread over the map of `s` (off its start and target), all at
/// `at_km` (or, with `spread`, at `at_km + i * spread`).
fn pop_ups(s: &Scenario, n: usize, at_km: f64, spread: f64) -> Vec<Event> {
    let o = s.map.origin();
    let [cols, rows] = s.map.cells;
    let (start, target) = (s.start_point(), s.target_point());
    let mut out = Vec::new();
    let mut k = 0u64;
    while out.len() < n {
        k += 1;
        // a low-discrepancy walk over the map (deterministic, no generator needed)
        let fx = (k as f64 * 0.618_033_988_75).fract();
        let fy = (k as f64 * 0.754_877_666_25).fract();
        let c = Point::new(
            o[0] as f64 + 0.5 + fx * (f64::from(cols) - 2.0),
            o[1] as f64 + 0.5 + fy * (f64::from(rows) - 2.0),
        );
        // clear of the start and the target: the first moves are flown before any replan
        if c.dist(start) < 8.0 || c.dist(target) < 4.0 {
            continue;
        }
        let mut e = Event::radar(at_km + out.len() as f64 * spread, [c.x, c.y], 1.0);
        if s.terrain.is_some() {
            e.radar.as_mut().unwrap().height_m = Some(20.0);
        }
        out.push(e);
    }
    out
}

#[test]
fn pop_ups_at_the_same_distance_are_one_world_update_and_one_replan() {
    // as many as leave a feasible way round them all
    for (preset, n) in [("paper-four-threats", 12), ("terrain-ridge", 40)] {
        let mut s = presets::preset(preset).unwrap();
        s.events = pop_ups(&s, n, 0.0, 0.0);
        let mut flight = Flight::new(s.clone(), FlightOptions::new(Replanner::Optimal)).unwrap();
        flight.fly_to_end().unwrap();
        let report = flight.report();
        let statuses: Vec<_> = report.events.iter().map(|e| e.status).collect();
        assert!(
            report.feasible,
            "{preset}: {:?} {statuses:?}",
            report.violations
        );
        assert_eq!(report.events.len(), n);
        let first = &report.events[0];
        for (i, e) in report.events.iter().enumerate() {
            assert_eq!(e.index, i);
            assert_eq!(e.status, EventStatus::Replanned, "{preset}: event {i}");
            // taken together: one world update, one commit point, one replan
            assert_eq!(e.update, Some(0), "{preset}: event {i}");
            assert_eq!(e.commit_at_km, first.commit_at_km);
            assert_eq!(e.replan_ms, first.replan_ms);
            assert_eq!(e.route_after, first.route_after);
        }
        // the one replan saw them all: the world has every pop-up
        assert_eq!(flight.world().scenario().radars.len(), s.radars.len() + n);
    }
}

#[test]
fn pop_ups_at_distinct_distances_are_replanned_one_by_one_as_before() {
    let mut s = presets::preset("paper-four-threats").unwrap();
    s.events = pop_ups(&s, 3, 10.0, 20.0);
    let mut flight = Flight::new(s, FlightOptions::new(Replanner::Optimal)).unwrap();
    flight.fly_to_end().unwrap();
    let report = flight.report();
    let updates: Vec<Option<usize>> = report.events.iter().map(|e| e.update).collect();
    assert_eq!(updates, [Some(0), Some(1), Some(2)]);
    let commits: Vec<f64> = report
        .events
        .iter()
        .filter_map(|e| e.commit_at_km)
        .collect();
    assert!(commits.windows(2).all(|w| w[0] < w[1]), "{commits:?}");
}

#[test]
fn a_flight_whose_estimated_work_exceeds_its_time_limit_is_refused_before_take_off() {
    // 10,000 pop-ups at distinct distances on the ridge: 10,000 exact 3D replans
    let mut s = presets::preset("terrain-ridge").unwrap();
    s.events = pop_ups(&s, 10_000, 0.0, 0.005);
    let e = Flight::new(s, FlightOptions::new(Replanner::Optimal))
        .err()
        .expect("refused");
    assert!(matches!(e, Error::Limit { .. }), "{e}");
    assert_eq!(
        e.to_string(),
        "terrain-ridge: event: the flight's plan before take-off and up to 10000 replans (one \
         per moment an event is known) would search about 7.00e9 lattice states, about 1401.0 s \
         at 5000000 states a second, over its time limit of 600 s; give fewer events at \
         distinct at_km (events at the same at_km are one replan), or a longer \
         flight_time_limit_s"
    );
}

#[test]
fn the_same_events_at_one_moment_fit_the_time_limit() {
    let mut s = presets::preset("terrain-ridge").unwrap();
    s.events = pop_ups(&s, 10_000, 0.0, 0.0);
    // one replan: accepted (not flown here: the world update of 10,000 radars is the test of
    // the batching above, at 40)
    let options = FlightOptions::new(Replanner::Optimal);
    assert!(Flight::new(s, options).is_ok());
}

#[test]
fn an_event_added_in_flight_is_refused_when_the_flight_would_exceed_its_time_limit() {
    let s = presets::preset("terrain-ridge").unwrap();
    // a limit loose enough for the plan before take-off on any machine
    let options = FlightOptions {
        flight_time_limit_s: 100.0,
        ..FlightOptions::new(Replanner::Optimal)
    };
    let mut flight = Flight::new(s.clone(), options).unwrap();
    let pop_up = pop_ups(&s, 1, 0.0, 0.0).remove(0);
    let mut added = 0;
    let e = loop {
        let mut e = pop_up.clone();
        e.at_km = Some(0.04 * added as f64);
        match flight.add_event(e) {
            Ok(_) => added += 1,
            Err(e) => break e,
        }
        assert!(added < 2000, "never refused");
    };
    // 5e6 states a second for 100 s, a plan of 48 x 48 cells x 16 headings x 19 layers =
    // 700,416 states: the take-off and 712 replans
    assert_eq!(added, 712);
    // the same pop-up at a moment already counted adds no replan: accepted
    let mut again = pop_up.clone();
    again.at_km = Some(0.04);
    assert_eq!(flight.add_event(again).unwrap(), 712);
    assert_eq!(
        e.to_string(),
        "terrain-ridge: event: the flight's plan before take-off and up to 713 replans (one per \
         moment an event is known) would search about 5.00e8 lattice states, about 100.0 s at \
         5000000 states a second, over its time limit of 100 s; give fewer events at distinct \
         at_km (events at the same at_km are one replan), or a longer \
         flight_time_limit_s"
    );
}

#[test]
fn a_time_limit_out_of_range_is_refused_naming_it() {
    let s = presets::preset("paper-four-threats").unwrap();
    for t in [0.0, -1.0, f64::NAN, 1e7] {
        let options = FlightOptions {
            flight_time_limit_s: t,
            ..FlightOptions::new(Replanner::Optimal)
        };
        let e = Flight::new(s.clone(), options).err().unwrap().to_string();
        assert!(
            e.starts_with(
                "parameter `flight_time_limit_s`: must be a positive number of seconds up to \
                 1000000"
            ),
            "{e}"
        );
    }
}

#[test]
fn removing_a_radar_already_removed_is_refused_with_file_line_and_field() {
    let mut text = presets::preset("paper-four-threats").unwrap().to_toml();
    text.push_str("\n[[event]]\nat_km = 4\nremove_radar = 1\n");
    text.push_str("\n[[event]]\nat_km = 9\nremove_radar = 1\n");
    let line = text.lines().count();
    assert_eq!(
        Scenario::from_toml_str(&text, "s.toml")
            .unwrap_err()
            .to_string(),
        format!(
            "s.toml:{line}: event[1].remove_radar: radar 1 is already removed by event[0]; each \
             radar of the [[radar]] list may be removed once"
        )
    );
    // and in flight: the second removal added is refused, the flight unchanged
    let mut s = presets::preset("paper-four-threats").unwrap();
    s.events.push(Event {
        at_km: Some(4.0),
        at_s: None,
        radar: None,
        remove_radar: Some(1),
        no_fly: None,
    });
    let mut flight = Flight::new(s, FlightOptions::new(Replanner::Optimal)).unwrap();
    flight.advance(10.0).unwrap();
    let again = Event {
        at_km: Some(10.0),
        at_s: None,
        radar: None,
        remove_radar: Some(1),
        no_fly: None,
    };
    assert_eq!(
        flight.add_event(again).unwrap_err().to_string(),
        "paper-four-threats: event[1].remove_radar: radar 1 is already removed by event[0]; \
         each radar of the [[radar]] list may be removed once"
    );
    flight.fly_to_end().unwrap();
    assert_eq!(flight.report().events.len(), 1);
}
