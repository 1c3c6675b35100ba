//! Tests of a fleet's keys: the member scenarios, and every refusal of `[fleet]` and `[[member]]`
//! with its file, line, key and member.

use super::*;
use crate::error::Error;

const FLEET: &str = r#"
name = "f"
start = [-11, -14]
target = [11, 15]
[map]
cells = [32, 32]
cell_km = 3.0
[uav]
speed_kmh = 600
max_load_factor = 4
[[radar]]
center = [-4, 0]
radius = 3
[fleet]
separation_km = 2
arrival_window_s = 10
min_speed_kmh = 300
[[member]]
name = "a"
[[member]]
name = "b"
start = [-11, 10]
target = [12, 12]
departure_s = 30
speed_kmh = 400
max_bank_deg = 45
"#;

fn message(text: &str) -> String {
    Scenario::from_toml_str(text, "f.toml")
        .unwrap_err()
        .to_string()
}

#[test]
fn each_member_is_the_scenario_with_its_keys_laid_over() {
    let s = Scenario::from_toml_str(FLEET, "f.toml").unwrap();
    let members = s.member_scenarios();
    assert_eq!(members.len(), 2);
    let (name, a, departure) = &members[0];
    assert_eq!((name.as_str(), *departure), ("a", 0.0));
    // a member giving no key is the fleet's UAV from the fleet's start to its target
    let mut fleet_of_a = s.clone();
    fleet_of_a.name = "f/a".to_string();
    fleet_of_a.members.clear();
    fleet_of_a.fleet = None;
    assert_eq!(*a, fleet_of_a);
    let (name, b, departure) = &members[1];
    assert_eq!((name.as_str(), *departure), ("b", 30.0));
    assert_eq!(b.name, "f/b");
    assert_eq!((b.start, b.target), ([-11, 10], [12, 12]));
    assert_eq!(b.uav.speed_kmh, 400.0);
    // the bank limit replaces the fleet's load factor: the two give one quantity
    assert_eq!(
        (b.uav.max_bank_deg, b.uav.max_load_factor),
        (Some(45.0), None)
    );
    assert_eq!(
        (b.radars.len(), b.fleet.is_none(), b.members.is_empty()),
        (1, true, true)
    );
    // every member's scenario is valid as one UAV's
    for (_, m, _) in &members {
        m.validate("f.toml").unwrap();
    }
}

#[test]
fn a_scenario_without_members_is_a_fleet_of_one_today_scenario() {
    let text = FLEET.split("[fleet]").next().unwrap();
    let s = Scenario::from_toml_str(text, "f.toml").unwrap();
    let members = s.member_scenarios();
    assert_eq!(members.len(), 1);
    let (name, one, departure) = &members[0];
    assert_eq!((name.as_str(), *departure), (SOLE_MEMBER_NAME, 0.0));
    assert_eq!(*one, s);
    // [fleet] without [[member]] is allowed and is dropped from the one member's scenario
    let text = FLEET.split("[[member]]").next().unwrap();
    let s = Scenario::from_toml_str(text, "f.toml").unwrap();
    assert!(s.fleet.is_some());
    let (_, one, _) = &s.member_scenarios()[0];
    assert_eq!(one.fleet, None);
    assert_eq!(one.start, s.start);
}

#[test]
fn members_without_fleet_are_allowed_and_default_to_no_coordination() {
    let text = FLEET.replace(
        "[fleet]\nseparation_km = 2\narrival_window_s = 10\nmin_speed_kmh = 300\n",
        "",
    );
    let s = Scenario::from_toml_str(&text, "f.toml").unwrap();
    assert_eq!((s.fleet.is_none(), s.members.len()), (true, 2));
    let f = s.fleet_spec();
    assert_eq!(
        (
            f.separation_km,
            f.arrival_window_s,
            f.objective,
            f.min_speed_kmh
        ),
        (0.0, None, fleet::Objective::Sum, None)
    );
}

#[test]
fn a_fleet_round_trips_through_toml_and_json() {
    let s = Scenario::from_toml_str(FLEET, "f.toml").unwrap();
    assert_eq!(
        Scenario::from_toml_str(&s.to_toml(), "again.toml").unwrap(),
        s
    );
    assert_eq!(
        Scenario::from_json_str(&s.to_json(), "again.json").unwrap(),
        s
    );
}

#[test]
fn the_fleet_ranges_are_refused_with_file_line_and_key() {
    assert_eq!(
        message(&FLEET.replace("separation_km = 2", "separation_km = -1")),
        "f.toml:15: fleet.separation_km: must be from 0 to 10000 km, got -1"
    );
    assert_eq!(
        message(&FLEET.replace("separation_km = 2", "separation_km = nan")),
        "f.toml:15: fleet.separation_km: must be from 0 to 10000 km, got NaN"
    );
    assert_eq!(
        message(&FLEET.replace("arrival_window_s = 10", "arrival_window_s = 1e7")),
        "f.toml:16: fleet.arrival_window_s: must be from 0 to 1000000 s, got 10000000"
    );
    assert_eq!(
        message(&FLEET.replace("min_speed_kmh = 300", "min_speed_kmh = 0")),
        "f.toml:17: fleet.min_speed_kmh: must be a positive finite speed in km/h, got 0"
    );
    assert_eq!(
        message(&FLEET.replace("min_speed_kmh = 300", "min_speed_kmh = 500")),
        "f.toml:17: fleet.min_speed_kmh: must be at most every member's speed_kmh; member[1] (b) \
         flies at 400 km/h, got 500"
    );
    // a fleet of one: the one UAV's speed
    let one = FLEET.split("[[member]]").next().unwrap();
    assert_eq!(
        message(&one.replace("min_speed_kmh = 300", "min_speed_kmh = 700")),
        "f.toml:17: fleet.min_speed_kmh: must be at most uav.speed_kmh = 600 km/h, got 700"
    );
    assert_eq!(
        message(&FLEET.replace("min_speed_kmh = 300", "min_speeds_kmh = 300")),
        "f.toml:17: fleet.min_speeds_kmh: unknown key `min_speeds_kmh`; did you mean `min_speed_kmh`? (allowed: \
         separation_km, arrival_window_s, objective, min_speed_kmh)"
    );
}

#[test]
fn the_member_keys_are_refused_with_file_line_and_member() {
    assert_eq!(
        message(&FLEET.replace("name = \"b\"", "name = \" \"")),
        "f.toml:21: member[1].name: must be text of 1 to 64 characters, not all blank, got 1 \
         characters"
    );
    assert_eq!(
        message(&FLEET.replace("name = \"b\"", &format!("name = \"{}\"", "x".repeat(65)))),
        "f.toml:21: member[1].name: must be text of 1 to 64 characters, not all blank, got 65 \
         characters"
    );
    assert_eq!(
        message(&FLEET.replace("name = \"b\"", "name = \"a\"")),
        "f.toml:21: member[1].name: \"a\" is the name of member[0] already; each member needs its \
         own"
    );
    assert_eq!(
        message(&FLEET.replace("name = \"b\"", "name = \"b/2\"")),
        "f.toml:21: member[1].name: \"b/2\" holds '/': a name may not hold / or \\ or control \
         characters"
    );
    assert_eq!(
        message(&FLEET.replace("name = \"b\"", "name = \"b\\t\"")),
        "f.toml:21: member[1].name: \"b\\t\" holds '\\t': a name may not hold / or \\ or \
         control characters"
    );
    assert_eq!(
        message(&FLEET.replace("departure_s = 30", "departure_s = -1")),
        "f.toml:24: member[1].departure_s: must be from 0 to 1000000 s, got -1"
    );
    assert_eq!(
        message(&FLEET.replace("departure_s = 30", "departure_s = inf")),
        "f.toml:24: member[1].departure_s: must be from 0 to 1000000 s, got inf"
    );
    assert_eq!(
        message(&FLEET.replace("[[member]]\nname = \"a\"", "[[member]]")),
        "f.toml:18: member[0].name: this required key is missing"
    );
    assert_eq!(
        message(&FLEET.replace("departure_s = 30", "departure = 30")),
        "f.toml:24: member[1].departure: unknown key `departure`; did you mean `departure_s`? (allowed: \
         name, start, target, departure_s, speed_kmh, max_load_factor, max_bank_deg, turn_model, \
         turn_limit_deg, headings, start_heading_deg, start_heading_range_deg, min_clearance_m, \
         ceiling_m, climb_angle_deg, altitude_step_m, start_alt_m, target_alt_m)"
    );
}

#[test]
fn a_refused_key_the_member_gave_is_named_as_the_member_key() {
    assert_eq!(
        message(&FLEET.replace("start = [-11, 10]", "start = [-4, 1]")),
        "f.toml:22: member[1].start: [-4, 1] is inside the radar area of radar[0] (member b)"
    );
    assert_eq!(
        message(&FLEET.replace("target = [12, 12]", "target = [16, 12]")),
        "f.toml:23: member[1].target: [16, 12] is outside the map, whose cells run from [-16, \
         -16] to [15, 15] (member b)"
    );
    assert_eq!(
        message(&FLEET.replace("speed_kmh = 400", "speed_kmh = 0")),
        "f.toml:25: member[1].speed_kmh: must be a positive finite speed in km/h, got 0 (member b)"
    );
    assert_eq!(
        message(&FLEET.replace("max_bank_deg = 45", "max_bank_deg = 85")),
        "f.toml:26: member[1].max_bank_deg: must be more than 0 and at most 80 degrees, got 85 \
         (member b)"
    );
    // over flat ground the altitude keys mean nothing, for a member as for [uav]
    let refused = message(&format!("{FLEET}start_alt_m = 100\n"));
    assert!(
        refused.starts_with("f.toml:27: member[1].start_alt_m: ")
            && refused.ends_with("(member b)"),
        "{refused}"
    );
}

#[test]
fn a_refused_key_of_the_fleet_names_the_member_it_was_refused_for() {
    // member a's default target is b's start: b's scenario starts at its target
    assert_eq!(
        message(&FLEET.replace("target = [12, 12]", "target = [-11, 10]")),
        "f.toml:23: member[1].target: equals the start [-11, 10]: there is nothing to plan \
         (member b)"
    );
    let text = FLEET.replace(
        "start = [-11, 10]\ntarget = [12, 12]\n",
        "start = [11, 15]\n",
    );
    assert_eq!(
        message(&text),
        "f.toml:4: target: member[1] (b): equals the start [11, 15]: there is nothing to plan"
    );
    // the fleet's turn limit, too tight for the member's 8 headings
    let text = FLEET.replace("max_bank_deg = 45", "max_bank_deg = 45\nheadings = 8");
    let refused = message(&text);
    assert!(
        refused.starts_with("f.toml:8: uav.turn_limit_deg: member[1] (b): with 8 headings"),
        "{refused}"
    );
}

#[test]
fn more_members_than_allowed_are_refused_before_any_is_checked() {
    let mut text = FLEET.split("[[member]]").next().unwrap().to_string();
    for i in 0..=MAX_MEMBERS {
        // every member broken: the count is refused first
        text.push_str(&format!("[[member]]\nname = \"m{i}\"\nspeed_kmh = 0\n"));
    }
    let e = Scenario::from_toml_str(&text, "f.toml").unwrap_err();
    assert!(matches!(e, Error::Limit { .. }), "{e:?}");
    assert_eq!(
        e.to_string(),
        "f.toml:18: member: at most 64 members are supported, got 65"
    );
}

const TERRAIN_FLEET: &str = r#"
name = "t"
start = [-11, -14]
target = [11, 15]
[map]
cells = [32, 32]
cell_km = 3.0
[uav]
min_clearance_m = 150
ceiling_m = 2000
[terrain]
base_m = 200
[[terrain.peak]]
center = [0, 5]
height_m = 800
spread = [4, 6]
[[member]]
name = "low"
[[member]]
name = "high"
min_clearance_m = 300
start_alt_m = 900
"#;

#[test]
fn members_over_terrain_take_their_own_altitude_keys() {
    let s = Scenario::from_toml_str(TERRAIN_FLEET, "t.toml").unwrap();
    let members = s.member_scenarios();
    let (low, high) = (&members[0].1.uav, &members[1].1.uav);
    assert_eq!((low.min_clearance_m, low.start_alt_m), (Some(150.0), None));
    assert_eq!(
        (high.min_clearance_m, high.start_alt_m),
        (Some(300.0), Some(900.0))
    );
    assert_eq!(high.ceiling_m, Some(2000.0));
    assert!(members[1].1.terrain.is_some());
    // its flat twin drops the members' altitude keys with the fleet's
    let flat = s.flat_twin();
    flat.validate("t.toml").unwrap();
    assert_eq!(
        (flat.members[1].start_alt_m, flat.members[1].min_clearance_m),
        (None, None)
    );
    // a member's altitude above the fleet's ceiling: the member's key is named
    assert_eq!(
        message_of(&TERRAIN_FLEET.replace("start_alt_m = 900", "start_alt_m = 2500")),
        "t.toml:22: member[1].start_alt_m: 2500 m is above uav.ceiling_m = 2000 m (member high)"
    );
    // the fleet's ceiling leaving no room over the member's clearance: the fleet's key, for
    // the member
    assert_eq!(
        message_of(&TERRAIN_FLEET.replace("min_clearance_m = 300", "min_clearance_m = 1900")),
        "t.toml:10: uav.ceiling_m: member[1] (high): 2000 m leaves no room to fly: the lowest \
         ground is 200 m and min_clearance_m is 1900 m"
    );
}

fn message_of(text: &str) -> String {
    Scenario::from_toml_str(text, "t.toml")
        .unwrap_err()
        .to_string()
}
