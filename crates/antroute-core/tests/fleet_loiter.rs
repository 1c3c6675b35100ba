//! Loiter moves: a member that arrives before the arrival window even at `fleet.min_speed_kmh`
//! flies whole turns of its tightest circle, its route still a lattice route that today's checker
//! passes, and the fleet checker finds every arrival within the window.

use antroute_core::executor::NoObserver;
use antroute_core::fleet::check::{TimedRoute, check};
use antroute_core::fleet::plan::plan;
use antroute_core::fleet::result::FleetResult;
use antroute_core::fleet::timing::result_positions_km;
use antroute_core::geom::Point;
use antroute_core::threat::ThreatField;
use antroute_core::{Scenario, path};

/// Two members flying east 16 km apart: `long` 30 km, `short` 15 km, at 360 km/h and no slower
/// than `min_speed_kmh`, to arrive within 10 s; 8 headings and a 45 degree turn limit, so that
/// the tightest circle is the lattice's octagon (9.66 km).
fn unequal(min_speed_kmh: f64) -> Scenario {
    let text = format!(
        r#"
        name = "unequal"
        start = [-15, -12]
        target = [15, -12]
        [map]
        cells = [40, 48]
        cell_km = 1.0
        [uav]
        speed_kmh = 360
        headings = 8
        turn_limit_deg = 45
        [fleet]
        separation_km = 2
        arrival_window_s = 10
        min_speed_kmh = {min_speed_kmh}
        [[member]]
        name = "long"
        [[member]]
        name = "short"
        start = [-15, 4]
        target = [0, 4]
        "#
    );
    Scenario::from_toml_str(&text, "unequal.toml").unwrap()
}

fn planned(s: &Scenario, planner: &str) -> FleetResult {
    plan(
        s,
        planner,
        &serde_json::json!({}),
        1,
        &mut NoObserver,
        false,
    )
    .unwrap()
}

/// Every member's route through today's checker, on its own scenario.
fn todays_checker_passes(s: &Scenario, fleet: &FleetResult) {
    for ((name, scenario, _), m) in s.member_scenarios().into_iter().zip(&fleet.members) {
        assert_eq!(name, m.name);
        let route: Vec<Point> = m
            .result
            .waypoints
            .iter()
            .map(|&[x, y]| Point::new(x, y))
            .collect();
        let metrics = path::evaluate(&scenario, &ThreatField::new(&scenario), &route);
        assert!(metrics.feasible(), "{name}: {metrics:?}");
        assert!(m.result.feasible, "{name}");
    }
}

#[test]
fn a_member_too_early_at_the_least_speed_loiters_whole_turns_and_the_window_is_met() {
    // short: 15 km arrive at 150 s at full speed, 180 s at 300 km/h; long at 300 s: the window
    // opens at 290 s, so slowing alone misses it by 110 s
    let s = unequal(300.0);
    for planner in ["prioritised", "cbs", "optimal"] {
        let fleet = planned(&s, planner);
        assert!(fleet.warnings.is_empty(), "{planner}: {:?}", fleet.warnings);
        let [long, short] = &fleet.members[..] else {
            panic!("two members")
        };
        assert_eq!((long.loiter_turns, long.loiter_at), (0, None), "{planner}");
        // one octagon (4 + 4 sqrt 2 = 9.66 km) makes up the 9.17 km slowing cannot, flown from
        // the route's first cell after its start
        assert_eq!(short.loiter_turns, 1, "{planner}");
        let at = short.loiter_at.expect("where it loiters");
        assert_eq!(at, [-14.0, 4.0], "{planner}");
        assert!(short.result.waypoints.contains(&at), "{planner}: {at:?}");
        let km = short.result.length_km.unwrap();
        assert!(
            (km - (15.0 + 4.0 + 4.0 * 2f64.sqrt())).abs() < 1e-9,
            "{planner}: {km}"
        );
        todays_checker_passes(&s, &fleet);
        assert!(fleet.feasible, "{planner}");
        assert_eq!(fleet.arrival_violations, 0, "{planner}");
        assert_eq!(fleet.separation_violations, 0, "{planner}");
        let spread = fleet.arrival_spread_s.unwrap();
        assert!(spread <= 10.0 + 1e-9, "{planner}: {spread}");
        // the fleet checker, from the routes and times alone, agrees
        let points: Vec<Vec<[f64; 3]>> = fleet
            .members
            .iter()
            .map(|m| result_positions_km(&m.result))
            .collect();
        let routes: Vec<TimedRoute> = fleet
            .members
            .iter()
            .zip(&points)
            .map(|(m, p)| TimedRoute {
                name: &m.name,
                points_km: p,
                times_s: &m.result.time_s,
            })
            .collect();
        let c = check(&routes, 2.0, Some(10.0)).unwrap();
        assert_eq!((c.arrival_violations, c.separation_violations), (0, 0));
        assert!(c.arrival_spread_s <= 10.0 + 1e-9, "{planner}: {c:?}");
        // and the JSON says it
        let json = serde_json::to_value(&fleet).unwrap();
        assert_eq!(json["members"][0]["loiter_turns"], 0);
        assert!(json["members"][0]["loiter_at"].is_null());
        assert_eq!(json["members"][1]["loiter_at"], serde_json::json!(at));
    }
}

#[test]
fn a_fleet_that_slowing_brings_in_does_not_loiter() {
    // at 100 km/h short may take up to 540 s: slowed to arrive at 290 s, no turn
    let s = unequal(100.0);
    let fleet = planned(&s, "prioritised");
    assert!(fleet.warnings.is_empty(), "{:?}", fleet.warnings);
    for m in &fleet.members {
        assert_eq!((m.loiter_turns, m.loiter_at), (0, None), "{}", m.name);
    }
    assert!(fleet.members[1].speed_kmh < 360.0);
    assert_eq!(fleet.members[1].result.length_km, Some(15.0));
    assert!(fleet.feasible);
}

#[test]
fn a_member_with_no_room_for_a_turn_does_not_loiter_and_says_so() {
    // a map three rows high: the octagon (three cells up or down from the route) is never clear
    // of its edges
    let text = r#"
        name = "corridor"
        start = [-15, 0]
        target = [15, 0]
        [map]
        cells = [40, 3]
        cell_km = 1.0
        [uav]
        speed_kmh = 360
        headings = 8
        turn_limit_deg = 45
        [fleet]
        arrival_window_s = 10
        min_speed_kmh = 300
        [[member]]
        name = "long"
        [[member]]
        name = "short"
        target = [0, 0]
        departure_s = 0
        "#;
    let s = Scenario::from_toml_str(text, "corridor.toml").unwrap();
    let fleet = planned(&s, "optimal");
    assert_eq!(fleet.members[1].loiter_turns, 0);
    assert!(
        fleet.warnings.iter().any(|w| w.contains(
            "member `short` arrives 110.0 s before the arrival window even at \
             fleet.min_speed_kmh, and no place of its route has room for a turn"
        )),
        "{:?}",
        fleet.warnings
    );
    assert!(fleet.warnings[0].contains("is missed by 110.0 s"));
    assert!(!fleet.feasible);
}

#[test]
fn loiter_turns_that_would_break_the_separation_are_not_flown_and_a_warning_says_so() {
    // 16 headings and a 30 degree turn limit: the tightest circle is about 9 km across, off the
    // map to the north of `short`, so it turns south, within 2 km of `long`
    let text = r#"
        name = "near"
        start = [-15, 0]
        target = [15, 0]
        [map]
        cells = [40, 40]
        cell_km = 1.0
        [uav]
        speed_kmh = 360
        [fleet]
        separation_km = 2
        arrival_window_s = 10
        min_speed_kmh = 300
        [[member]]
        name = "long"
        [[member]]
        name = "short"
        start = [-15, 12]
        target = [0, 12]
        "#;
    let s = Scenario::from_toml_str(text, "near.toml").unwrap();
    let fleet = planned(&s, "prioritised");
    assert!(fleet.members.iter().all(|m| m.loiter_turns == 0));
    assert_eq!(fleet.members[1].result.length_km, Some(15.0));
    assert_eq!(fleet.separation_violations, 0);
    assert_eq!(fleet.warnings.len(), 2, "{:?}", fleet.warnings);
    assert!(fleet.warnings[0].contains("is missed by 110.0 s"));
    assert!(
        fleet.warnings[1].starts_with(
            "the loiter turns that would meet the arrival window bring two members closer than \
             fleet.separation_km (1 pair(s), least 0.73 km): planner `prioritised` does not plan \
             around loiter turns yet, so no member loiters"
        ),
        "{:?}",
        fleet.warnings
    );
}

#[test]
fn a_member_over_terrain_does_not_loiter_and_a_warning_says_loitering_is_not_built_there() {
    // fleet-terrain-ridge with no slowing and a window of 0 s: the early members would loiter
    let mut s = antroute_core::presets::preset("fleet-terrain-ridge").unwrap();
    let fleet = s.fleet.as_mut().unwrap();
    fleet.arrival_window_s = Some(0.0);
    fleet.min_speed_kmh = None;
    let result = planned(&s, "optimal");
    assert!(result.members.iter().all(|m| m.loiter_turns == 0));
    assert!(result.warnings[0].contains("the arrival window of 0 s is missed by"));
    let over_terrain: Vec<&String> = result
        .warnings
        .iter()
        .filter(|w| w.contains("loitering over terrain is not built"))
        .collect();
    assert_eq!(
        over_terrain.len(),
        result.members.len() - 1,
        "{:?}",
        result.warnings
    );
    assert!(!result.feasible);
}
