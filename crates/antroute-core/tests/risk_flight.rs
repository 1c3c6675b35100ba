//! Risk mode in flight: a replan after a pop-up keeps the budget the mission took off with (its
//! length, its detection probability), counting what the route up to the commit point spent.

use antroute_core::flight::{EventStatus, Flight, FlightOptions, Replanner, Strategy};
use antroute_core::geom::Point;
use antroute_core::planner::aco::AcoParams;
use antroute_core::planner::pareto::{Front, front};
use antroute_core::scenario::Event;
use antroute_core::threat::ThreatField;
use antroute_core::{Scenario, World, path, presets};

/// The paper's four-threat map in risk mode, with `extra` lines added to its `[threat]` table.
fn paper_risk(extra: &str) -> Scenario {
    let text = presets::toml_text("paper-four-threats").unwrap().replace(
        "detection_at_radius = 0.1",
        &format!("detection_at_radius = 0.1\nmode = \"risk\"\n{extra}"),
    );
    Scenario::from_toml_str(&text, "risk.toml").unwrap()
}

/// Flies `s` with a radar of radius 2 popping up, when the UAV has flown 30 km, on its route
/// 30 km further on; the flown path measured by the checker against every radar.
fn fly_with_pop_up(s: &Scenario) -> (Flight, path::RouteMetrics) {
    fly_with_pop_up_by(s, Replanner::Optimal)
}

/// `fly_with_pop_up` with `replanner`.
fn fly_with_pop_up_by(s: &Scenario, replanner: Replanner) -> (Flight, path::RouteMetrics) {
    let mut flight = Flight::new(s.clone(), FlightOptions::new(replanner)).unwrap();
    flight.advance(30.0).unwrap();
    let (ahead, _) = flight.state_at(60.0);
    flight
        .add_event(Event::radar(
            0.0,
            [ahead.x.round(), ahead.y.round() + 0.5],
            2.0,
        ))
        .unwrap();
    flight.fly_to_end().unwrap();
    let mut all = s.clone();
    all.radars.push(antroute_core::scenario::RadarSpec::new(
        [ahead.x.round(), ahead.y.round() + 0.5],
        2.0,
    ));
    let threats = ThreatField::new(&all);
    let flown: Vec<Point> = flight.flown();
    let m = path::evaluate(&all, &threats, &flown);
    (flight, m)
}

fn exact_front(s: &Scenario) -> Vec<antroute_core::planner::pareto::FrontPoint> {
    match front(&World::new(s.clone()), f64::INFINITY, || true).unwrap() {
        Front::Found(points, _) => points,
        Front::Stopped => panic!("stopped"),
    }
}

#[test]
fn a_replan_after_a_pop_up_keeps_the_length_budget_of_take_off() {
    let points = exact_front(&paper_risk(""));
    // a tight budget: the route before take-off spends it nearly all
    let budget = points[points.len() / 2].length_cells * 3.0 + 1e-6;
    let s = paper_risk(&format!("max_length_km = {budget}"));
    let (flight, m) = fly_with_pop_up(&s);
    let record = &flight.records()[0];
    assert_eq!(record.status, EventStatus::Replanned, "{record:?}");
    assert!(m.length_km <= budget + 1e-9, "{} > {budget}", m.length_km);
    assert_eq!(m.budget_violations, 0);
}

#[test]
fn a_replan_after_a_pop_up_keeps_the_detection_budget_of_take_off() {
    let points = exact_front(&paper_risk(""));
    let budget = points[points.len() / 2].detection() * 2.0;
    let s = paper_risk(&format!("max_detection = {budget}"));
    let (flight, m) = fly_with_pop_up(&s);
    let record = &flight.records()[0];
    assert_eq!(record.status, EventStatus::Replanned, "{record:?}");
    assert!(m.detection <= budget + 1e-9, "{} > {budget}", m.detection);
    assert_eq!(m.budget_violations, 0);
}

#[test]
fn the_colony_replans_in_risk_mode_within_the_length_budget_left() {
    let points = exact_front(&paper_risk(""));
    let budget = points[points.len() / 2].length_cells * 3.0 + 1e-6;
    let s = paper_risk(&format!("max_length_km = {budget}"));
    let colony = Replanner::Colony {
        params: AcoParams {
            ants: 20,
            iterations: 40,
            ..AcoParams::default()
        },
        replan_iterations: 15,
        strategy: Strategy::Eta,
    };
    let (flight, m) = fly_with_pop_up_by(&s, colony);
    let record = &flight.records()[0];
    assert_eq!(record.status, EventStatus::Replanned, "{record:?}");
    assert!(m.length_km <= budget + 1e-9, "{} > {budget}", m.length_km);
    assert_eq!(m.budget_violations, 0);
}
