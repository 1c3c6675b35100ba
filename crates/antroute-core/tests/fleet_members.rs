//! A fleet from its scenario file to the fleet checker: each member's own scenario planned as
//! one UAV's (today's `optimal`), timed from its departure, and the members' timed routes
//! checked for separation and arrivals. A fleet of one is today's scenario.

use antroute_core::executor::NoObserver;
use antroute_core::fleet::check::{FleetCheck, TimedRoute, check};
use antroute_core::fleet::timing::{Pace, length_km, result_positions_km, retime, times_s};
use antroute_core::{Scenario, World, planner, presets};

/// Two members crossing an open map: `a` west to east, `b` south to north, `b` leaving at
/// `departure_s`.
fn crossing(departure_s: f64) -> Scenario {
    let text = format!(
        r#"
        name = "cross"
        start = [-10, 0]
        target = [10, 0]
        [map]
        cells = [24, 24]
        cell_km = 1.0
        [uav]
        speed_kmh = 360
        [fleet]
        separation_km = 2
        arrival_window_s = 1
        min_speed_kmh = 100
        [[member]]
        name = "a"
        [[member]]
        name = "b"
        start = [0, -10]
        target = [0, 10]
        departure_s = {departure_s}
        "#
    );
    Scenario::from_toml_str(&text, "cross.toml").unwrap()
}

/// A member's name, points (km) and times (s).
type Flown = (String, Vec<[f64; 3]>, Vec<f64>);

/// Each member planned alone (`optimal`), its points in km and its times at its speed.
fn flown(s: &Scenario, speeds: Option<&[f64]>) -> Vec<Flown> {
    s.member_scenarios()
        .into_iter()
        .enumerate()
        .map(|(i, (name, scenario, departure_s))| {
            let speed = speeds.map_or(scenario.uav.speed_kmh, |v| v[i]);
            let world = World::new(scenario);
            let params = serde_json::json!({});
            let result = planner::plan(&world, "optimal", &params, 1, &mut NoObserver).unwrap();
            assert!(result.feasible);
            let points = result_positions_km(&result);
            let times = times_s(&points, speed, departure_s);
            (name, points, times)
        })
        .collect()
}

fn checked(fleet: &[Flown], s: &Scenario) -> FleetCheck {
    let routes: Vec<TimedRoute> = fleet
        .iter()
        .map(|(name, points, times)| TimedRoute {
            name,
            points_km: points,
            times_s: times,
        })
        .collect();
    let f = s.fleet_spec();
    check(&routes, f.separation_km, f.arrival_window_s).unwrap()
}

#[test]
fn members_planned_alone_at_the_same_time_meet_where_their_routes_cross() {
    let s = crossing(0.0);
    let fleet = flown(&s, None);
    let c = checked(&fleet, &s);
    // both fly 20 km straight at 360 km/h (0.1 km/s) and are at the centre at 100 s
    assert_eq!(c.min_separation_km, Some(0.0));
    let at = c.at.unwrap();
    assert!((at.time_s - 100.0).abs() < 1e-9, "{at:?}");
    assert_eq!(at.points_km[0], at.points_km[1]);
    assert_eq!(c.separation_violations, 1);
    assert_eq!((c.arrival_spread_s, c.arrival_violations), (0.0, 0));
}

#[test]
fn a_later_departure_separates_the_members_and_retiming_meets_the_window() {
    // b leaves 60 s later: it is 6 km short of the centre when a passes it, and the least
    // distance is where a moving east and b moving north are closest, 3 sqrt(2) km apart
    let s = crossing(60.0);
    let fleet = flown(&s, None);
    let c = checked(&fleet, &s);
    assert!(
        (c.min_separation_km.unwrap() - 18f64.sqrt()).abs() < 1e-9,
        "{c:?}"
    );
    assert_eq!(c.separation_violations, 0);
    // but it arrives 60 s after a, outside the 1 s window
    assert!((c.arrival_spread_s - 60.0).abs() < 1e-9);
    assert_eq!(c.arrival_violations, 1);
    // retiming slows a (down to 100 km/h) to arrive with b
    let f = s.fleet_spec();
    let paces: Vec<Pace> = s
        .member_scenarios()
        .iter()
        .zip(&fleet)
        .map(|((_, m, departure_s), (_, points, _))| Pace {
            departure_s: *departure_s,
            length_km: length_km(points),
            speed_kmh: m.uav.speed_kmh,
            min_speed_kmh: f.min_speed_kmh.unwrap(),
        })
        .collect();
    let retimed = retime(&paces, f.arrival_window_s.unwrap()).unwrap();
    // a flies 20 km in 259 s (b arrives at 260 s, the window is 1 s)
    assert!((retimed.speeds_kmh[0] - 20.0 * 3600.0 / 259.0).abs() < 1e-9);
    assert_eq!(retimed.speeds_kmh[1], 360.0);
    let fleet = flown(&s, Some(&retimed.speeds_kmh));
    let c = checked(&fleet, &s);
    assert!((c.arrival_spread_s - 1.0).abs() < 1e-9);
    assert_eq!(c.arrival_violations, 0);
    // slowed, a is still near the centre when b comes by: the checker says so
    assert!(c.min_separation_km.unwrap() < 2.0);
    assert_eq!(c.separation_violations, 1);
}

#[test]
fn a_fleet_of_one_plans_today_route() {
    let s = presets::preset("paper-four-threats").unwrap();
    let members = s.member_scenarios();
    assert_eq!(members.len(), 1);
    let (_, one, departure_s) = &members[0];
    assert_eq!((one, *departure_s), (&s, 0.0));
    let params = serde_json::json!({});
    let plan = |s: &Scenario| {
        planner::plan(
            &World::new(s.clone()),
            "optimal",
            &params,
            1,
            &mut NoObserver,
        )
        .unwrap()
    };
    assert_eq!(plan(one).waypoints, plan(&s).waypoints);
    // alone in the air: no separation to speak of, no spread
    let fleet = flown(&s, None);
    let c = checked(&fleet, &s);
    assert_eq!((c.min_separation_km, c.arrival_spread_s), (None, 0.0));
}

/// A fleet of `members` identical members on a `side` x `side` map with a `grid` x `grid` square
/// of radars of radius `radius` cells in its middle, clear of the corners the members fly
/// between.
fn many_members(side: u32, members: usize, grid: i64, radius: f64) -> Scenario {
    let h = i64::from(side / 2);
    let mut text = format!(
        "name = \"big\"\nstart = [{s}, {s}]\ntarget = [{t}, {t}]\n[map]\ncells = [{side}, {side}]\n\
         cell_km = 1.0\n",
        s = -h + 2,
        t = h - 3
    );
    for i in 0..grid * grid {
        let step = (i64::from(side) - 200) / grid.max(1);
        let (x, y) = (-h + 100 + (i % grid) * step, -h + 100 + (i / grid) * step);
        text += &format!("[[radar]]\ncenter = [{x}, {y}]\nradius = {radius}\n");
    }
    for i in 0..members {
        text += &format!("[[member]]\nname = \"m{i}\"\n");
    }
    Scenario::from_toml_str(&text, "big.toml").unwrap()
}

#[test]
fn a_fleet_whose_worlds_and_searches_exceed_the_memory_limit_is_refused_naming_member() {
    // one member's exact search on 2048 x 2048 needs about 1.4 GiB: three pass the 4 GiB limit
    let s = many_members(2048, 40, 0, 1.0);
    let err = antroute_core::fleet::plan::members(&s)
        .err()
        .unwrap()
        .to_string();
    assert!(
        err.starts_with(
            "big: member: the worlds and exact searches of the fleet's members would need more \
             than "
        ) && err.contains("GiB together (3 of its 40 members counted; limit 4 GiB)"),
        "{err}"
    );
}

#[test]
fn a_fleet_whose_set_ups_together_exceed_the_set_up_limit_is_refused_naming_member() {
    let one = many_members(1024, 1, 64, 20.0);
    let (_, member, _) = one.member_scenarios().remove(0);
    let dirs = antroute_core::motion::directions(member.uav.headings).len();
    let single = antroute_core::motion::move_tests(&member, dirs)
        .max(antroute_core::motion::move_tests(&member, 8));
    let limit = antroute_core::world::MAX_SETUP_TESTS;
    // the premise: one member's set-up is within the limit, and 64 together are not
    assert!(single <= limit && single * 64 > limit, "{single}");
    let s = many_members(1024, 64, 64, 20.0);
    let err = antroute_core::fleet::plan::members(&s)
        .err()
        .unwrap()
        .to_string();
    assert!(
        err.starts_with(
            "big: member: the set-ups of 64 members (marking the moves near 4096 radars and 0 \
             no-fly zones on this 1024 x 1024 map, once per member) would make about"
        ),
        "{err}"
    );
}
