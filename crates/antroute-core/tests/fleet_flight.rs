//! Flying a fleet (`fleet::flight::FleetFlight`): a pop-up on one member's route replans that
//! member and keeps the others' routes; the flown paths keep the separation (judged here by
//! the tests' own exact least distance, apart from the fleet checker) and stay out of the pop-up's area from the
//! moment it is known; a fleet of one is today's flight; the same seed flies the same flight;
//! `at_s` and `at_km` are validated with file, line and field.

mod separation;
use antroute_core::fleet::flight::{FleetFlight, FleetFlightReport};
use antroute_core::fleet::search::TimedPath;
use antroute_core::flight::{EventStatus, Flight, FlightOptions, Replanner};
use antroute_core::geom::Point;
use antroute_core::presets;
use antroute_core::scenario::{Event, Scenario};
use separation::least_separation_km;
use serde_json::json;

fn options() -> FlightOptions {
    FlightOptions::new(Replanner::Optimal)
}

fn fly(s: &Scenario, planner: &str) -> FleetFlightReport {
    let mut f = FleetFlight::new(s.clone(), planner, &json!({}), options()).unwrap();
    f.fly_to_end().unwrap();
    f.report().unwrap()
}

/// Where a member is at time `t` along its flown path (km, 3D), None while on the ground.
fn at_time(points: &[[f64; 3]], times: &[f64], t: f64) -> Option<[f64; 3]> {
    if t < times[0] || t > *times.last().unwrap() {
        return None;
    }
    let k = times.partition_point(|&x| x <= t).clamp(1, times.len() - 1);
    let (t0, t1) = (times[k - 1], times[k]);
    let u = if t1 > t0 { (t - t0) / (t1 - t0) } else { 0.0 };
    let (a, b) = (points[k - 1], points[k]);
    Some([0, 1, 2].map(|i| a[i] + u * (b[i] - a[i])))
}

fn flown_km(r: &FleetFlightReport, k: usize, cell_km: f64) -> Vec<[f64; 3]> {
    let m = &r.members[k];
    m.flight
        .flown_waypoints
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let z = m
                .flight
                .flown_altitudes_m
                .as_ref()
                .map_or(0.0, |z| z[i] / 1e3);
            [p[0] * cell_km, p[1] * cell_km, z]
        })
        .collect()
}

/// The exact least distance of any two members in the air at once (the tests' own,
/// `separation`), over their flown paths.
fn least_flown_separation(r: &FleetFlightReport, cell_km: f64) -> f64 {
    let paths: Vec<TimedPath> = (0..r.members.len())
        .map(|k| TimedPath {
            points_km: flown_km(r, k, cell_km),
            times_s: r.members[k].time_s.clone(),
        })
        .collect();
    least_separation_km(&paths.iter().collect::<Vec<_>>())
}

/// The least distance of `points` (cells) from `c` along every leg.
fn leg_distance(a: Point, b: Point, c: Point) -> f64 {
    let (dx, dy) = (b.x - a.x, b.y - a.y);
    let l2 = dx * dx + dy * dy;
    let u = if l2 > 0.0 {
        (((c.x - a.x) * dx + (c.y - a.y) * dy) / l2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    Point::new(a.x + u * dx, a.y + u * dy).dist(c)
}

/// A pop-up on the lead's planned route of `fleet-four-threats`, two thirds along it, at a
/// place at least `clear` cells from every other member's planned route; and when the lead is
/// a third along.
fn pop_up_on_lead(s: &Scenario, radius: f64, clear: f64) -> (Event, [f64; 2]) {
    let planned = antroute_core::fleet::plan::plan(
        s,
        "prioritised",
        &json!({}),
        0,
        &mut antroute_core::executor::NoObserver,
        false,
    )
    .unwrap();
    let route = |k: usize| -> Vec<Point> {
        planned.members[k]
            .result
            .waypoints
            .iter()
            .map(|&[x, y]| Point::new(x, y))
            .collect()
    };
    let lead = route(0);
    let others: Vec<Vec<Point>> = (1..planned.members.len()).map(route).collect();
    let n = lead.len();
    let place = (n / 2..n - 3)
        .map(|i| lead[i])
        .find(|&c| {
            others.iter().all(|o| {
                o.windows(2)
                    .all(|w| leg_distance(w[0], w[1], c) > radius + clear)
            })
        })
        .expect("a place on the lead's route clear of the others");
    let at_s = planned.members[0].result.time_s[n / 3];
    (
        Event::radar_at_s(at_s, [place.x, place.y], radius),
        [place.x, place.y],
    )
}

#[test]
fn a_pop_up_on_the_leads_route_replans_the_lead_and_keeps_the_others() {
    let mut s = presets::preset("fleet-four-threats").unwrap();
    let (event, center) = pop_up_on_lead(&s, 1.0, 2.5);
    s.events.push(event);
    let r = fly(&s, "prioritised");
    assert_eq!(r.fleet.status, "arrived");
    assert!(r.fleet.feasible, "{:?}", r.fleet);
    let record = &r.fleet.events[0];
    assert_eq!(record.replanned, vec!["lead".to_string()]);
    assert_eq!(record.kept, vec!["wing-1", "wing-2", "wing-3"]);
    assert!(record.unseparated.is_empty());
    let lead = &r.members[0].flight;
    assert_eq!(lead.events[0].status, EventStatus::Replanned);
    assert_ne!(lead.events[0].route_after, lead.events[0].route_before);
    for m in &r.members[1..] {
        assert_eq!(m.flight.events[0].status, EventStatus::Kept);
        assert_eq!(
            m.flight.events[0].route_after,
            m.flight.events[0].route_before
        );
        assert!(m.replans_ms.is_empty());
    }
    assert_eq!(r.members[0].replans_ms.len(), 1);
    assert_eq!(r.fleet.replans, 1);
    // the flown lead stays out of the pop-up's area from the moment it is known
    let known_km = lead.events[0].known_at_km.unwrap();
    let c = Point::new(center[0], center[1]);
    let area = s.radar_area_radius(&s.events[0].radar.clone().unwrap());
    let flown: Vec<Point> = lead
        .flown_waypoints
        .iter()
        .map(|&[x, y]| Point::new(x, y))
        .collect();
    let mut ground = 0.0;
    for w in flown.windows(2) {
        ground += w[0].dist(w[1]) * s.map.cell_km;
        if ground > known_km {
            assert!(leg_distance(w[0], w[1], c) >= area - 1e-9, "{w:?}");
        }
    }
}

#[test]
fn the_flown_paths_keep_the_separation_and_the_checker_finds_the_same_least_distance() {
    let four = presets::preset("fleet-four-threats").unwrap();
    // cbs proves two of them (it stops at its node limit on all four: nothing to fly then)
    let mut two = four.clone();
    two.members.truncate(2);
    for (mut s, planner) in [(four, "prioritised"), (two, "cbs")] {
        let (event, _) = pop_up_on_lead(&s, 1.0, 2.5);
        s.events.push(event);
        let r = fly(&s, planner);
        let least = least_flown_separation(&r, s.map.cell_km);
        let sep = s.fleet.as_ref().unwrap().separation_km;
        assert!(least >= sep - 1e-9, "{planner}: least {least} km");
        assert_eq!(r.fleet.separation_violations, 0);
        // the checker's exact minimum is the tests' own
        let checker = r.fleet.min_separation_km.unwrap();
        assert!((checker - least).abs() < 1e-9, "{checker} against {least}");
        for m in &r.members {
            assert!(m.flight.feasible, "{}: {:?}", m.name, m.flight.violations);
            assert_eq!(m.time_s.len(), m.flight.flown_waypoints.len());
        }
    }
}

#[test]
fn a_fleet_of_one_flies_exactly_todays_flight() {
    let mut s = presets::preset("paper-four-threats").unwrap();
    let plain = Flight::new(s.clone(), options()).unwrap();
    let route = plain.route().to_vec();
    let c = route[route.len() / 2];
    s.events.push(Event::radar(10.0, [c.x, c.y], 1.0));
    let mut today = Flight::new(s.clone(), options()).unwrap();
    today.fly_to_end().unwrap();
    let today = today.report();
    let r = fly(&s, "prioritised");
    assert_eq!(r.members.len(), 1);
    let one = &r.members[0].flight;
    assert_eq!(one.flown_waypoints, today.flown_waypoints);
    assert_eq!(one.route, today.route);
    assert_eq!(one.events.len(), today.events.len());
    for (a, b) in one.events.iter().zip(&today.events) {
        assert_eq!(
            (a.status, &a.route_after, a.commit_at_km),
            (b.status, &b.route_after, b.commit_at_km)
        );
    }
    // at_s in a one-UAV scenario is the distance at_s * speed / 3600: 10 km at 3600 km/h
    let mut by_time = s.clone();
    by_time.events[0] = Event::radar_at_s(10.0, [c.x, c.y], 1.0);
    let r = fly(&by_time, "prioritised");
    assert_eq!(r.members[0].flight.flown_waypoints, today.flown_waypoints);
    assert_eq!(r.members[0].flight.events[0].at_km, 10.0);
}

fn untimed(r: &FleetFlightReport) -> serde_json::Value {
    fn strip(v: &mut serde_json::Value) {
        match v {
            serde_json::Value::Object(map) => {
                map.retain(|k, _| !(k.ends_with("_ms") || k == "engine_time_s" || k == "late"));
                map.values_mut().for_each(strip);
            }
            serde_json::Value::Array(items) => items.iter_mut().for_each(strip),
            _ => {}
        }
    }
    let mut v = serde_json::to_value(r).unwrap();
    strip(&mut v);
    v
}

#[test]
fn the_same_seed_flies_the_same_fleet_flight() {
    let mut s = presets::preset("fleet-four-threats").unwrap();
    let (event, _) = pop_up_on_lead(&s, 1.0, 2.5);
    s.events.push(event);
    assert_eq!(
        untimed(&fly(&s, "prioritised")),
        untimed(&fly(&s, "prioritised"))
    );
}

#[test]
fn a_one_uav_planner_is_refused_for_a_fleet_naming_the_option_and_the_fleet_planners() {
    let s = presets::preset("fleet-four-threats").unwrap();
    let e = FleetFlight::new(s, "aco", &json!({}), options())
        .err()
        .unwrap();
    assert_eq!(
        e.to_string(),
        "parameter `planner`: `aco` plans one UAV; a fleet flies with a fleet planner: \
         prioritised, cbs, colony"
    );
}

fn fleet_with(event: &str) -> (String, usize) {
    let mut text = presets::preset("fleet-four-threats").unwrap().to_toml();
    text.push_str("\n[[event]]\n");
    text.push_str(event);
    let line = text.lines().count() - event.lines().count() + 1;
    (text, line)
}

#[test]
fn event_times_are_validated_with_file_line_and_field() {
    let err = |text: &str| {
        Scenario::from_toml_str(text, "f.toml")
            .unwrap_err()
            .to_string()
    };
    let (text, line) = fleet_with("at_km = 4\nradar = { center = [0, 3], radius = 1 }\n");
    assert_eq!(
        err(&text),
        format!(
            "f.toml:{line}: event[0].at_km: in a fleet an event happens at a time: give at_s \
             (seconds from the fleet's start)"
        )
    );
    let (text, line) = fleet_with("at_s = -1\nradar = { center = [0, 3], radius = 1 }\n");
    assert_eq!(
        err(&text),
        format!(
            "f.toml:{line}: event[0].at_s: must be a time from 0 to 1000000 s from the start, \
             got -1"
        )
    );
    let (text, line) = fleet_with("at_s = 1e7\nremove_radar = 0\n");
    assert_eq!(
        err(&text),
        format!(
            "f.toml:{line}: event[0].at_s: must be a time from 0 to 1000000 s from the start, \
             got 10000000"
        )
    );
    let (text, _) = fleet_with("radar = { center = [0, 3], radius = 1 }\n");
    let e = err(&text);
    assert!(
        e.ends_with(
            "event[0]: give exactly one of at_km (distance flown, km) and at_s (seconds from the \
             start)"
        ),
        "{e}"
    );
    let (text, _) = fleet_with("at_s = 3\nat_km = 3\nremove_radar = 0\n");
    let e = err(&text);
    assert!(e.ends_with("event[0]: give exactly one of at_km (distance flown, km) and at_s (seconds from the start)"), "{e}");
    // a one-UAV flight takes at_s, refused beyond its route as at_km is
    let mut one = presets::preset("paper-four-threats").unwrap();
    one.events.push(Event {
        remove_radar: Some(0),
        radar: None,
        ..Event::radar_at_s(1000.0, [0.0, 0.0], 1.0)
    });
    let e = Flight::new(one, options()).err().unwrap().to_string();
    assert!(
        e.starts_with(
            "paper-four-threats: event[0].at_s: must be within the flight of the route planned \
             before take-off (0 to "
        ) && e.ends_with("s at 3600 km/h), got 1000"),
        "{e}"
    );
}

#[test]
fn a_radar_switched_off_replans_the_members_passing_near_it_and_keeps_them_separated() {
    let mut s = presets::preset("fleet-four-threats").unwrap();
    // radar 2 at [-3, -10], beside the members' way out
    s.events.push(Event {
        remove_radar: Some(2),
        radar: None,
        ..Event::radar_at_s(5.0, [0.0, 0.0], 1.0)
    });
    let r = fly(&s, "prioritised");
    assert_eq!(r.fleet.status, "arrived");
    assert!(r.fleet.feasible, "{:?}", r.fleet);
    let record = &r.fleet.events[0];
    assert!(!record.replanned.is_empty(), "{record:?}");
    assert_eq!(record.replanned.len() + record.kept.len(), 4);
    let least = least_flown_separation(&r, s.map.cell_km);
    assert!(least >= 3.0 - 1e-9, "least {least} km");
    // a replanned member's route is no longer than before: the switched-off radar only opens ways
    for m in &r.members {
        let e = &m.flight.events[0];
        if record.replanned.contains(&m.name) {
            assert!(
                e.after_km.unwrap() <= e.before_km.unwrap() + 1e-9,
                "{}: {e:?}",
                m.name
            );
        }
    }
}

#[test]
fn with_a_sensor_range_the_fleet_knows_a_pop_up_once_any_member_in_the_air_is_within_it() {
    let mut s = presets::preset("fleet-four-threats").unwrap();
    let (event, center) = pop_up_on_lead(&s, 1.0, 2.5);
    s.events.push(Event {
        at_s: Some(0.0),
        ..event
    });
    let range_km = 20.0;
    let opts = FlightOptions {
        sensor_range_km: Some(range_km),
        ..options()
    };
    let mut f = FleetFlight::new(s.clone(), "prioritised", &json!({}), opts).unwrap();
    f.fly_to_end().unwrap();
    let r = f.report().unwrap();
    let known = r.fleet.events[0].known_at_s.unwrap();
    // before it, no member in the air was within range; at it, one is (sampled on the flown
    // paths, which are the planned routes up to then)
    let km = s.map.cell_km;
    let c = [center[0] * km, center[1] * km];
    let within = |t: f64| {
        (0..r.members.len()).any(|k| {
            at_time(&flown_km(&r, k, km), &r.members[k].time_s, t).is_some_and(|p| {
                ((p[0] - c[0]).powi(2) + (p[1] - c[1]).powi(2)).sqrt() <= range_km + 1e-6
            })
        })
    };
    assert!(known > 0.0);
    assert!(within(known));
    let mut t = 0.0;
    while t < known - 0.01 {
        assert!(!within(t), "within range at {t} s, known at {known} s");
        t += 0.01;
    }
    assert!(r.fleet.feasible, "{:?}", r.fleet);
}

#[test]
fn a_fleet_planner_stopped_at_its_limit_leaves_nothing_to_fly_and_says_which_limit() {
    let s = presets::preset("fleet-four-threats").unwrap();
    let e = FleetFlight::new(s, "cbs", &json!({"max_nodes": 5}), options())
        .err()
        .unwrap();
    assert_eq!(
        e.to_string(),
        "fleet-four-threats: member: no fleet plan to fly: `cbs` stopped at its max_nodes before \
         it had every member's route; give a larger max_nodes, or fly with another fleet planner"
    );
}

/// A hook that answers every replan with `answer`, counting its calls.
struct Answer(antroute_core::flight::Hooked, usize);

impl antroute_core::flight::ReplanHook for Answer {
    fn replan(
        &mut self,
        _: antroute_core::flight::CommitState<'_>,
    ) -> antroute_core::Result<antroute_core::flight::Hooked> {
        self.1 += 1;
        Ok(self.0.clone())
    }
}

/// Today's flight of `paper-four-threats` and, flown by `Flight::with_route` on the same route,
/// a pop-up at 10 km on its route taken by `hook`: both flights' reports.
fn hooked(answer: antroute_core::flight::Hooked) -> (Flight, Flight, usize) {
    let s = presets::preset("paper-four-threats").unwrap();
    let today = Flight::new(s.clone(), options()).unwrap();
    let route = today.route().to_vec();
    let c = route[route.len() / 2];
    let event = Event::radar(10.0, [c.x, c.y], 1.0);
    let mut plain = today;
    plain.add_event(event.clone()).unwrap();
    plain.fly_to_end().unwrap();
    let mut flight = Flight::with_route(s, options(), route, None).unwrap();
    flight.advance(10.0).unwrap();
    let mut hook = Answer(answer, 0);
    flight.take_now(vec![event], &mut hook).unwrap();
    flight.fly_to_end().unwrap();
    (plain, flight, hook.1)
}

#[test]
fn a_hook_without_a_route_leaves_the_replan_to_the_flights_own_replanner_and_says_unseparated() {
    let (plain, flight, calls) = hooked(antroute_core::flight::Hooked::NoRoute);
    assert_eq!(calls, 1);
    let (a, b) = (&plain.report().events[0], &flight.report().events[0]);
    assert!(b.unseparated && !a.unseparated);
    assert_eq!(b.status, EventStatus::Replanned);
    // the flight's own `optimal` from the same commit state: today's replan
    assert_eq!(
        (&b.route_after, b.commit_at_km),
        (&a.route_after, a.commit_at_km)
    );
    assert_eq!(flight.route(), plain.route());
    assert!(flight.report().feasible);
    let json = serde_json::to_value(b).unwrap();
    assert_eq!(json["unseparated"], json!(true));
    // a one-UAV record has no such key
    assert!(
        serde_json::to_value(a)
            .unwrap()
            .get("unseparated")
            .is_none()
    );
}

#[test]
fn a_hook_that_keeps_the_route_is_flown_on_it_and_the_record_says_kept() {
    let (_, flight, calls) = hooked(antroute_core::flight::Hooked::Keep);
    assert_eq!(calls, 1);
    let e = &flight.report().events[0];
    assert_eq!(e.status, EventStatus::Kept);
    assert_eq!(e.route_after, e.route_before);
    // kept through the pop-up: the independent check of the flown path says so
    assert!(!flight.report().feasible);
}
