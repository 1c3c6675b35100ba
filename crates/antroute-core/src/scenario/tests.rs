//! Tests of loading a scenario: the turning radius, the TOML round trip, every error's location
//! and wording, the bad-scenario corpus and the limits refused before the parse.

use super::*;
use crate::error::Error;
use std::path::Path;

const BASE: &str = r#"
name = "t"
start = [-11, -14]
target = [11, 15]
[map]
cells = [32, 32]
cell_km = 3.0
[[radar]]
center = [-4, 0]
radius = 3
"#;

fn message(text: &str) -> String {
    Scenario::from_toml_str(text, "s.toml")
        .unwrap_err()
        .to_string()
}

#[test]
fn paper_uav_turning_radius() {
    // 3600 km/h at 15 g: 1000^2 / (15 * 9.80665) m = 6.798 km (the paper rounds to 8 km)
    let s = Scenario::from_toml_str(BASE, "s.toml").unwrap();
    assert!((s.uav.r_min_km() - 6.798).abs() < 1e-3);
    assert!(s.warnings().is_empty());
    assert_eq!(s.map.origin(), [-16, -16]);
}

#[test]
fn round_trip_through_toml() {
    let s = Scenario::from_toml_str(BASE, "s.toml").unwrap();
    let back = Scenario::from_toml_str(&s.to_toml(), "again.toml").unwrap();
    assert_eq!(s, back);
}

#[test]
fn errors_name_file_field_and_rule() {
    assert_eq!(
        message(&BASE.replace("radius = 3", "radius = -1")),
        "s.toml:10: radar[0].radius: must be a positive finite number of cells, got -1"
    );
    assert_eq!(
        message(&BASE.replace("cell_km = 3.0", "cell_km = nan")),
        "s.toml:7: map.cell_km: must be a positive finite number of km, got NaN"
    );
    assert_eq!(
        message(&BASE.replace("target = [11, 15]", "target = [11, 16]")),
        "s.toml:4: target: [11, 16] is outside the map, whose cells run from [-16, -16] to [15, 15]"
    );
    assert_eq!(
        message(&BASE.replace("target = [11, 15]", "target = [-4, 1]")),
        "s.toml:4: target: [-4, 1] is inside the radar area of radar[0]"
    );
    assert_eq!(
        message(&BASE.replace("cell_km", "cell_kms")),
        "s.toml:7: map.cell_kms: unknown key `cell_kms`; did you mean `cell_km`? (allowed: cells, cell_km, origin, geo_origin, cruise_alt_m, alt_reference)"
    );
    assert_eq!(
        message(&BASE.replace("radius = 3", "radius = \"big\"")),
        "s.toml:10: radar[0].radius: must be a number, got string \"big\""
    );
    assert!(message("start = [").starts_with("s.toml:1: "));
}

#[test]
fn json_errors_give_the_line_and_a_humanised_message() {
    let text = "{\n  \"start\": [-11, -14],\n  \"target\": [11, 15],\n  \"map\": {\"cells\": [32, 32], \"cell_km\": \"3\"}\n}";
    let e = Scenario::from_json_str(text, "s.json").unwrap_err();
    assert_eq!(
        e.to_string(),
        "s.json:4: map.cell_km: must be a number, got string \"3\""
    );
    let Error::Scenario { location, .. } = e else {
        panic!("a scenario error")
    };
    assert_eq!(location.line, Some(4));
}

#[test]
fn a_place_on_a_no_fly_boundary_is_said_to_be_on_it() {
    let zone = "[[no_fly]]\npolygon = [[0, 0], [4, 0], [4, 4], [0, 4]]\n";
    let with = |target: &str| {
        message(&format!(
            "{}{zone}",
            BASE.replace("target = [11, 15]", &format!("target = {target}"))
        ))
    };
    assert_eq!(
        with("[4, 4]"),
        "s.toml:4: target: [4, 4] is on a vertex of the boundary of no_fly[0]"
    );
    assert_eq!(
        with("[4, 2]"),
        "s.toml:4: target: [4, 2] is on an edge of the boundary of no_fly[0]"
    );
    assert_eq!(
        with("[2, 2]"),
        "s.toml:4: target: [2, 2] is inside no_fly[0]"
    );
}

/// Every file of `tests/scenarios/bad/` gives exactly the error `expected.json` names (the
/// Python suite checks the same corpus through the binding and the CLI).
#[test]
fn the_bad_scenario_corpus() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/scenarios/bad");
    let expected: serde_json::Map<String, serde_json::Value> =
        serde_json::from_str(&std::fs::read_to_string(dir.join("expected.json")).unwrap()).unwrap();
    let files = std::fs::read_dir(&dir)
        .unwrap()
        .filter(|e| e.as_ref().unwrap().path().extension() == Some("toml".as_ref()))
        .count();
    assert_eq!(files, expected.len(), "every file has its expected outcome");
    for (name, want) in &expected {
        let path = dir.join(name);
        let got = crate::presets::load(path.to_str().unwrap());
        let Some(message) = want.get("message").and_then(|m| m.as_str()) else {
            assert!(got.is_ok(), "{name}: {got:?}");
            continue;
        };
        let e = got.expect_err(name);
        let kind = match e {
            Error::Scenario { .. } => "ScenarioError",
            Error::Limit { .. } => "LimitError",
            _ => "other",
        };
        assert_eq!(kind, want["error"], "{name}");
        assert_eq!(
            e.to_string(),
            message.replace("{file}", &path.display().to_string()),
            "{name}"
        );
    }
}

fn limit_message(text: &str) -> String {
    match Scenario::from_toml_str(text, "s.toml").unwrap_err() {
        e @ Error::Limit { .. } => e.to_string(),
        e => panic!("a limit error, got {e}"),
    }
}

#[test]
fn too_many_radars_are_refused_before_the_parse() {
    let radars = "[[radar]]\ncenter=[0,0]\nradius=1\n".repeat(MAX_RADARS + 1);
    assert_eq!(
        limit_message(&format!("{BASE}{radars}")),
        "s.toml:8: radar: at most 100000 radars are supported, got 100002"
    );
    let zones = "[[no_fly]]\npolygon=[[0,0],[1,0],[0,1]]\n".repeat(MAX_NO_FLY_ZONES + 1);
    assert_eq!(
        limit_message(&format!("{BASE}{zones}")),
        "s.toml:11: no_fly: at most 10000 no-fly zones are supported, got 10001"
    );
    // the same radars written inline, as TOML and as JSON
    let inline = format!(
        "radar = [{}]\n{}",
        "{center=[0,0],radius=1},".repeat(MAX_RADARS + MAX_NO_FLY_ZONES + MAX_PEAKS + 6),
        BASE.replace("[[radar]]\ncenter = [-4, 0]\nradius = 3\n", "")
    );
    assert_eq!(
        limit_message(&inline),
        "s.toml: the text holds 120006 tables `{ ... }`; a scenario has at most 100000 \
         radars, 10000 no-fly zones and 10000 peaks"
    );
    let json = format!(
        "{{\"radar\": [{}]}}",
        vec![r#"{"center": [0, 0], "radius": 1}"#; MAX_RADARS + MAX_NO_FLY_ZONES + MAX_PEAKS + 5]
            .join(",")
    );
    let e = Scenario::from_json_str(&json, "s.json").unwrap_err();
    assert!(matches!(e, Error::Limit { .. }), "{e}");
    assert!(
        e.to_string()
            .starts_with("s.json: the text holds 120006 tables"),
        "{e}"
    );
    // a polygon of 1.4 million vertices holds 4.2 million values
    let vertices = format!(
        "{BASE}[[no_fly]]\npolygon = [{}]\n",
        "[0,0],".repeat(1_400_000)
    );
    assert_eq!(
        limit_message(&vertices),
        "s.toml: the text holds more than 4000000 values; a scenario has at most 100000 \
         radars, 10000 no-fly zones and 1000000 vertices in all"
    );
}

#[test]
fn the_vertices_of_all_zones_are_bounded() {
    let mut s = Scenario::from_toml_str(BASE, "s.toml").unwrap();
    let square = |x: f64| vec![[x, 20.0], [x + 1.0, 20.0], [x + 1.0, 21.0], [x, 21.0]];
    let zone = NoFlyZone {
        polygon: (0..MAX_POLYGON_VERTICES / 4)
            .flat_map(|_| square(0.0))
            .collect(),
        name: None,
        margin_km: None,
    };
    s.no_fly = vec![zone; MAX_TOTAL_VERTICES / MAX_POLYGON_VERTICES + 1];
    assert_eq!(
        s.validate("s.toml").unwrap_err().to_string(),
        "s.toml: no_fly: at most 1000000 vertices in all no-fly zones are supported, got 1010000"
    );
}

#[test]
fn texts_and_files_over_64_mib_and_devices_are_refused_before_reading() {
    let big = " ".repeat(MAX_SCENARIO_BYTES + 1);
    assert_eq!(
        limit_message(&big),
        "s.toml: the text is 67108865 bytes; scenarios of at most 64 MiB (67108864 bytes) are read"
    );
    assert!(matches!(
        Scenario::from_json_str(&big, "s.json"),
        Err(Error::Limit { .. })
    ));
    drop(big);
    let e = Scenario::from_file(Path::new("/dev/zero")).unwrap_err();
    assert!(matches!(e, Error::Limit { .. }));
    assert_eq!(
        e.to_string(),
        "/dev/zero: not a regular file (a device, pipe or folder); give a scenario file"
    );
    assert_eq!(crate::presets::load("/dev/zero").unwrap_err(), e);
    let dir = std::env::temp_dir().join(format!("antroute-big-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("big.toml");
    // a sparse file: its size is refused from the metadata, nothing is read
    std::fs::File::create(&path)
        .unwrap()
        .set_len(65 << 20)
        .unwrap();
    let e = crate::presets::load(path.to_str().unwrap()).unwrap_err();
    assert_eq!(
        e.to_string(),
        format!(
            "{}: the file is 68157440 bytes; scenario files of at most 64 MiB (67108864 bytes) are read",
            path.display()
        )
    );
    let e = Scenario::from_file(&dir).unwrap_err().to_string();
    assert!(e.ends_with(": not a regular file (a device, pipe or folder); give a scenario file"));
    std::fs::write(&path, b"name = \"\xff\"").unwrap();
    assert_eq!(
        Scenario::from_file(&path).unwrap_err().to_string(),
        format!("{}: not UTF-8 text: invalid byte at byte 8", path.display())
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn numbers_in_messages_are_compact() {
    assert_eq!(
        message(&BASE.replace("radius = 3", "radius = 1e300")),
        "s.toml:10: radar[0].radius: must be from 0.001 to 10000000 cells, got 1e300"
    );
    assert_eq!(
        message(&BASE.replace("cell_km = 3.0", "cell_km = 1e-5")),
        "s.toml:7: map.cell_km: must be from 0.001 to 1000 km, got 1e-5"
    );
    assert_eq!(
        message(&BASE.replace("cell_km = 3.0", "cell_km = 1234.5")),
        "s.toml:7: map.cell_km: must be from 0.001 to 1000 km, got 1234.5"
    );
    assert_eq!(
        message(&BASE.replace("start = [-11, -14]", "start = [-11.5, -14]")),
        "s.toml:3: start[0]: must be a whole number, got floating point `-11.5`"
    );
}

#[test]
fn every_coordinate_and_derived_cell_stays_exact() {
    // the last cell of the map would be 10000001
    let text = BASE.replace("cell_km = 3.0", "cell_km = 3.0\norigin = [9999970, 0]");
    assert_eq!(
        message(&text),
        "s.toml:8: map.origin: the map's cells must lie within [-10000000, 10000000] on each \
         axis, got an origin of [9999970, 0] with 32 x 32 cells"
    );
    // i64::MAX as origin must not overflow on the way to the message
    let text = BASE.replace(
        "cell_km = 3.0",
        "cell_km = 3.0\norigin = [9223372036854775807, 0]",
    );
    assert!(message(&text).contains("got an origin of [9223372036854775807, 0]"));
    let ok = BASE
        .replace(
            "cell_km = 3.0",
            "cell_km = 3.0\norigin = [9999968, -10000000]",
        )
        .replace("start = [-11, -14]", "start = [9999970, -9999990]")
        .replace("target = [11, 15]", "target = [9999999, -9999970]")
        .replace("center = [-4, 0]", "center = [-10000000, 10000000]");
    Scenario::from_toml_str(&ok, "s.toml").unwrap();
}

#[test]
fn ranges_of_the_uav_and_the_threat_model() {
    let uav = |line: &str| {
        message(&BASE.replace("cell_km = 3.0", &format!("cell_km = 3.0\n[uav]\n{line}")))
    };
    assert_eq!(
        uav("speed_kmh = 0.5"),
        "s.toml:9: uav.speed_kmh: must be from 1 to 100000 km/h, got 0.5"
    );
    assert_eq!(
        uav("max_load_factor = 1"),
        "s.toml:9: uav.max_load_factor: must be more than 1 and at most 100 g (at 1 g a level turn is impossible), got 1"
    );
    assert_eq!(
        uav("max_load_factor = 0"),
        "s.toml:9: uav.max_load_factor: must be a positive finite load factor, got 0"
    );
    assert_eq!(
        uav("start_heading_range_deg = [0, 1e308]"),
        "s.toml:9: uav.start_heading_range_deg: must be two angles from -360 to 360 degrees, got [0, 1e308]"
    );
    assert_eq!(
        uav("start_heading_range_deg = [0, 90, 180]"),
        "s.toml:9: uav.start_heading_range_deg: must be [from, to], got 3 values"
    );
    assert_eq!(
        message(&BASE.replace("cells = [32, 32]", "cells = [32]")),
        "s.toml:6: map.cells: must be [columns, rows], got 1 value"
    );
    assert_eq!(
        message(&BASE.replace("cells = [32, 32]", "cells = [-1, 32]")),
        "s.toml:6: map.cells[0]: must be a whole number from 2 to 4096, got integer `-1`"
    );
    // the largest values of every range give a finite R_min and a finite map
    let s = Scenario::from_toml_str(
        &BASE.replace(
            "cell_km = 3.0",
            "cell_km = 1000\n[uav]\nspeed_kmh = 1e5\nmax_load_factor = 1.000001",
        ),
        "s.toml",
    )
    .unwrap();
    assert!(s.uav.r_min_km().is_finite() && s.uav.r_min_km() > 0.0);
    let s = Scenario::from_toml_str(
        &BASE.replace(
            "cell_km = 3.0",
            "cell_km = 0.001\n[uav]\nspeed_kmh = 1\nmax_load_factor = 100",
        ),
        "s.toml",
    )
    .unwrap();
    assert!(s.uav.r_min_km() > 0.0);
}

#[test]
fn eight_headings_with_the_paper_limit_is_refused() {
    let text = BASE.replace("cell_km = 3.0", "cell_km = 3.0\n[uav]\nheadings = 8");
    assert!(message(&text).contains("allows no turn at all"));
}
