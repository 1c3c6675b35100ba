//! Tests of the 3D keys of a scenario: `[terrain]`, the `[uav]` altitude keys and the radars'
//! antenna heights; their ranges and messages, and the DEM's heights carried in JSON, never TOML.

use super::*;
use crate::error::Error;

const TERRAIN: &str = r#"
name = "t"
start = [-11, -14]
target = [11, 15]
[map]
cells = [32, 32]
cell_km = 3.0
[uav]
min_clearance_m = 150
[[radar]]
center = [-4, 0]
radius = 3
height_m = 20
[terrain]
base_m = 200
[[terrain.peak]]
center = [0, 5]
height_m = 800
spread = [4, 6]
"#;

fn message(text: &str) -> String {
    Scenario::from_toml_str(text, "s.toml")
        .unwrap_err()
        .to_string()
}

/// `TERRAIN` with the key `after` (a whole line of it) followed by `line`.
fn with(after: &str, line: &str) -> String {
    assert!(TERRAIN.contains(after), "{after}");
    TERRAIN.replacen(after, &format!("{after}\n{line}"), 1)
}

/// A DEM scenario with heights attached: `cells` columns and rows of `height` m.
fn with_dem(height: f32) -> Scenario {
    let mut s = Scenario::from_toml_str(&with("base_m = 200", "dem = \"hills.tif\""), "s.toml")
        .expect("a DEM scenario");
    s.set_terrain_heights(Heights::new(32, 32, vec![height; 32 * 32]).unwrap())
        .unwrap();
    s
}

#[test]
fn the_keys_are_read_with_their_defaults() {
    let s = Scenario::from_toml_str(TERRAIN, "s.toml").unwrap();
    let t = s.terrain.as_ref().expect("a terrain");
    assert_eq!(t.base_m, 200.0);
    assert_eq!(
        t.peaks,
        vec![PeakSpec {
            center: [0.0, 5.0],
            height_m: 800.0,
            spread: [4.0, 6.0]
        }]
    );
    assert_eq!(
        (t.dem.as_deref(), t.dem_origin, t.dem_cell_km, t.fill_nodata),
        (None, None, None, false)
    );
    let u = &s.uav;
    assert_eq!(u.min_clearance_m(), 150.0);
    assert_eq!(u.climb_angle_deg(), DEFAULT_CLIMB_ANGLE_DEG);
    assert_eq!(u.altitude_step_m(), DEFAULT_ALTITUDE_STEP_M);
    assert_eq!(
        u.ceiling_m(200.0, 1000.0),
        200.0 + 150.0 + 16.0 * DEFAULT_ALTITUDE_STEP_M
    );
    assert_eq!((u.start_alt_m, u.target_alt_m), (None, None));
    assert_eq!(s.radars[0].height_m(), 20.0);
    assert_eq!(RadarSpec::new([0.0, 0.0], 1.0).height_m(), 10.0);
    // an empty [terrain] is flat ground at 0 m
    let flat = Scenario::from_toml_str(
        &TERRAIN[..TERRAIN.find("[terrain]").unwrap()]
            .replace("height_m = 20", "")
            .replace("min_clearance_m = 150", ""),
        "s.toml",
    )
    .unwrap();
    assert_eq!(flat.terrain, None);
    let flat = Scenario::from_toml_str(&format!("{}\n[terrain]\n", flat.to_toml()), "s.toml");
    assert_eq!(flat.unwrap().terrain, Some(TerrainSpec::default()));
}

#[test]
fn a_terrain_scenario_round_trips_through_toml_and_json() {
    let text = TERRAIN
        .replace(
            "min_clearance_m = 150",
            "min_clearance_m = 120\nceiling_m = 4000\nclimb_angle_deg = 12.5\n\
             altitude_step_m = 25\nstart_alt_m = 500\ntarget_alt_m = 600",
        )
        .replace(
            "base_m = 200",
            "dem = \"dem/hills.tif\"\ndem_origin = [-20, -20.5]\ndem_cell_km = 0.09\n\
             fill_nodata = true",
        );
    let s = Scenario::from_toml_str(&text, "s.toml").unwrap();
    assert_eq!(s.uav.ceiling_m(0.0, 0.0), 4000.0);
    assert_eq!(s.uav.start_alt_m, Some(500.0));
    let back = Scenario::from_toml_str(&s.to_toml(), "again.toml").unwrap();
    assert_eq!(s, back);
    let back = Scenario::from_json_str(&s.to_json(), "again.json").unwrap();
    assert_eq!(s, back);
    assert!(s.to_toml().contains("dem = \"dem/hills.tif\""));
}

#[test]
fn a_scenario_without_terrain_writes_none_of_the_new_keys() {
    let text = TERRAIN[..TERRAIN.find("[terrain]").unwrap()]
        .replace("height_m = 20\n", "")
        .replace("[uav]\nmin_clearance_m = 150\n", "");
    let s = Scenario::from_toml_str(&text, "s.toml").unwrap();
    let expected_toml = "name = \"t\"\nstart = [-11, -14]\ntarget = [11, 15]\n\n[map]\n\
                         cells = [32, 32]\ncell_km = 3.0\n\n[uav]\nspeed_kmh = 3600.0\n\
                         turn_limit_deg = 30.0\nheadings = 16\n\n\
                         [threat]\ncombine = \"sum\"\ndetection_at_radius = 0.1\n\n[[radar]]\n\
                         center = [-4.0, 0.0]\nradius = 3.0\n";
    assert_eq!(s.to_toml(), expected_toml);
    assert_eq!(
        s.to_json(),
        "{\"name\":\"t\",\"start\":[-11,-14],\"target\":[11,15],\"map\":{\"cells\":[32,32],\
         \"cell_km\":3.0},\"uav\":{\"speed_kmh\":3600.0,\
         \"turn_limit_deg\":30.0,\"headings\":16},\"threat\":{\"combine\":\"sum\",\
         \"detection_at_radius\":0.1},\"radar\":[{\"center\":[-4.0,0.0],\"radius\":3.0}]}"
    );
}

#[test]
fn every_new_key_is_refused_outside_its_range_with_file_line_and_rule() {
    let cases = [
        (
            with("min_clearance_m = 150", "ceiling_m = 31000"),
            "s.toml:10: uav.ceiling_m: must be from -500 to 30000 m above mean sea level, got 31000",
        ),
        (
            with("min_clearance_m = 150", "ceiling_m = 300"),
            "s.toml:10: uav.ceiling_m: 300 m leaves no room to fly: the lowest ground is 200 m \
             and min_clearance_m is 150 m",
        ),
        (
            TERRAIN.replace("min_clearance_m = 150", "min_clearance_m = -1"),
            "s.toml:9: uav.min_clearance_m: must be from 0 to 10000 m, got -1",
        ),
        (
            TERRAIN.replace("min_clearance_m = 150", "min_clearance_m = nan"),
            "s.toml:9: uav.min_clearance_m: must be from 0 to 10000 m, got NaN",
        ),
        (
            with("min_clearance_m = 150", "climb_angle_deg = 0"),
            "s.toml:10: uav.climb_angle_deg: must be in (0, 60] degrees, got 0",
        ),
        (
            with("min_clearance_m = 150", "climb_angle_deg = 61"),
            "s.toml:10: uav.climb_angle_deg: must be in (0, 60] degrees, got 61",
        ),
        (
            with("min_clearance_m = 150", "altitude_step_m = 0.5"),
            "s.toml:10: uav.altitude_step_m: must be from 1 to 5000 m, got 0.5",
        ),
        (
            with("min_clearance_m = 150", "start_alt_m = -600"),
            "s.toml:10: uav.start_alt_m: must be from -500 to 30000 m above mean sea level, got -600",
        ),
        (
            with(
                "min_clearance_m = 150",
                "ceiling_m = 2000\ntarget_alt_m = 2500",
            ),
            "s.toml:11: uav.target_alt_m: 2500 m is above uav.ceiling_m = 2000 m",
        ),
        (
            TERRAIN.replace("height_m = 20", "height_m = 1001"),
            "s.toml:13: radar[0].height_m: must be from 0 to 1000 m above the ground, got 1001",
        ),
        (
            TERRAIN.replace("base_m = 200", "base_m = 9500"),
            "s.toml:15: terrain.base_m: must be from -500 to 9000 m, got 9500",
        ),
        (
            TERRAIN.replace("height_m = 800", "height_m = 0"),
            "s.toml:18: terrain.peak[0].height_m: must be more than 0 and at most 9000 m, got 0",
        ),
        (
            TERRAIN.replace("spread = [4, 6]", "spread = [4, 0]"),
            "s.toml:19: terrain.peak[0].spread: must be two numbers of cells from 0.001 to \
             10000000, got [4, 0]",
        ),
        (
            TERRAIN.replace("spread = [4, 6]", "spread = [4]"),
            "s.toml:19: terrain.peak[0].spread: must be [xs, ys], got 1 value",
        ),
        (
            TERRAIN.replace("center = [0, 5]", "center = [0, 1e300]"),
            "s.toml:17: terrain.peak[0].center: must be cell coordinates from -10000000 to \
             10000000, got [0, 1e300]",
        ),
        (
            TERRAIN.replace("spread = [4, 6]", ""),
            "s.toml:16: terrain.peak[0].spread: this required key is missing",
        ),
        (
            with("base_m = 200", "dem = \"\""),
            "s.toml:16: terrain.dem: must be the path of an elevation file (or sample:<file>) \
             of 1 to 4096 characters",
        ),
        (
            with("base_m = 200", "dem = \"a.tif\"\ndem_cell_km = 0"),
            "s.toml:17: terrain.dem_cell_km: must be from 0.001 to 1000 km, got 0",
        ),
        (
            with("base_m = 200", "dem = \"a.tif\"\ndem_origin = [1, inf]"),
            "s.toml:17: terrain.dem_origin: must be cell coordinates from -10000000 to \
             10000000, got [1, inf]",
        ),
        (
            with("base_m = 200", "fill_nodata = true"),
            "s.toml:16: terrain.fill_nodata: is about a DEM, and terrain.dem is not given: add \
             it or remove the key",
        ),
        (
            with("base_m = 200", "dem_origin = [0, 0]"),
            "s.toml:16: terrain.dem_origin: is about a DEM, and terrain.dem is not given: add \
             it or remove the key",
        ),
        (
            with("base_m = 200", "dems = \"a.tif\""),
            "s.toml:16: terrain.dems: unknown key `dems`; did you mean `dem`? (allowed: peak, \
             dem, dem_origin, dem_cell_km, base_m, fill_nodata, heights_m)",
        ),
        (
            with(
                "base_m = 200",
                "dem = \"a.tif\"\nheights_m = [[1, 2], [3, 4]]",
            ),
            "s.toml:17: terrain.heights_m: is not written in TOML: give the elevation file as \
             terrain.dem (the Python package reads it)",
        ),
    ];
    for (text, expected) in cases {
        assert_eq!(message(&text), expected);
    }
}

#[test]
fn the_3d_keys_without_terrain_are_refused_not_ignored() {
    let flat = &TERRAIN[..TERRAIN.find("[terrain]").unwrap()];
    assert_eq!(
        message(flat),
        "s.toml:9: uav.min_clearance_m: takes effect only over terrain (3D planning); add a \
         [terrain] table (an empty one is flat ground at 0 m) or remove the key"
    );
    assert_eq!(
        message(&flat.replace("min_clearance_m = 150", "")),
        "s.toml:13: radar[0].height_m: takes effect only over terrain (3D planning); add a \
         [terrain] table (an empty one is flat ground at 0 m) or remove the key"
    );
}

#[test]
fn too_many_peaks_are_refused_before_the_parse() {
    let peaks = "[[terrain.peak]]\ncenter=[0,0]\nheight_m=1\nspread=[1,1]\n".repeat(MAX_PEAKS);
    match Scenario::from_toml_str(&format!("{TERRAIN}{peaks}"), "s.toml").unwrap_err() {
        e @ Error::Limit { .. } => assert_eq!(
            e.to_string(),
            "s.toml:16: terrain.peak: at most 10000 peaks are supported, got 10001"
        ),
        e => panic!("a limit error, got {e}"),
    }
}

#[test]
fn a_dem_map_is_bounded_before_its_heights_are_read() {
    let big =
        with("base_m = 200", "dem = \"a.tif\"").replace("cells = [32, 32]", "cells = [4096, 2048]");
    match Scenario::from_toml_str(&big, "s.toml").unwrap_err() {
        e @ Error::Limit { .. } => assert_eq!(
            e.to_string(),
            "s.toml:16: terrain.dem: a map with a DEM has at most 4194304 grid points (2048 x \
             2048), this one has 8388608 (4096 x 2048)"
        ),
        e => panic!("a limit error, got {e}"),
    }
}

#[test]
fn the_dems_heights_travel_in_json_and_never_in_toml() {
    let mut s = with_dem(450.0);
    let json = s.to_json();
    assert!(json.contains("\"dem\":\"hills.tif\",\"base_m\":200.0,\"heights_m\":[[450.0,"));
    let back = Scenario::from_json_str(&json, "r.json").unwrap();
    assert_eq!(back, s);
    let h = back.terrain.as_ref().unwrap().heights_m.as_ref().unwrap();
    assert_eq!((h.cols(), h.rows(), h.at(31, 31)), (32, 32, 450.0));
    // TOML keeps the path the heights are read from
    let toml = s.to_toml();
    assert!(!toml.contains("heights_m"), "{toml}");
    assert!(toml.contains("dem = \"hills.tif\""), "{toml}");
    // the heights' row 0 is the south edge: column i, row j is cell (origin + i, origin + j)
    let values: Vec<f32> = (0..32 * 32).map(|k| (k / 32) as f32).collect();
    s.set_terrain_heights(Heights::new(32, 32, values).unwrap())
        .unwrap();
    let h = s.terrain.as_ref().unwrap().heights_m.as_ref().unwrap();
    assert_eq!(
        (h.at(0, 0), h.at(5, 31), h.min_max()),
        (0.0, 31.0, (0.0, 31.0))
    );
}

#[test]
fn json_heights_of_the_wrong_size_or_absurd_are_refused() {
    let json = with_dem(450.0).to_json();
    let refuse = |json: &str| {
        Scenario::from_json_str(json, "r.json")
            .unwrap_err()
            .to_string()
    };
    // a row short
    let short = json.replacen("[450.0,450.0,", "[450.0,", 1);
    assert_eq!(
        refuse(&short),
        "r.json:1: terrain.heights_m: every row must have the same number of heights: row 1 has \
         32, row 0 has 31"
    );
    // one row missing
    let rows = json.replacen(&format!("[{}],", vec!["450.0"; 32].join(",")), "", 1);
    assert_eq!(
        refuse(&rows),
        "r.json: terrain.heights_m: must be 32 rows of 32 heights (the map's grid points, row 0 \
         at the south edge), got 31 rows of 32"
    );
    let high = json.replacen("450.0", "20000.0", 2);
    assert_eq!(
        refuse(&high),
        "r.json: terrain.heights_m: heights must lie from -500 to 9000 m; 2 grid points are \
         outside, the first 20000 m at cell [-16, -16]"
    );
    let nan = json.replacen("450.0", "null", 1);
    assert_eq!(
        refuse(&nan),
        "r.json:1: terrain.heights_m[0][0]: must be a number, got null"
    );
    let big = json.replacen("450.0", "1e39", 1);
    assert!(
        refuse(&big).starts_with("r.json: terrain.heights_m: heights must lie from -500 to 9000 m; 1 grid point is outside, the first inf m"),
        "{}",
        refuse(&big)
    );
    // heights with no DEM they came from
    let orphan = json.replace("\"dem\":\"hills.tif\",", "");
    assert_eq!(
        refuse(&orphan),
        "r.json: terrain.heights_m: is about a DEM, and terrain.dem is not given: add it or \
         remove the key"
    );
    // a ceiling under the DEM's lowest ground plus the clearance
    let mut s = with_dem(450.0);
    s.uav.ceiling_m = Some(700.0);
    assert_eq!(
        s.validate("r.json").unwrap_err().to_string(),
        "r.json: uav.ceiling_m: 700 m leaves no room to fly: the lowest ground is 650 m and \
         min_clearance_m is 150 m"
    );
}

#[test]
fn heights_are_attached_only_where_they_fit() {
    let mut s = with_dem(450.0);
    let e = s
        .set_terrain_heights(Heights::new(32, 31, vec![0.0; 32 * 31]).unwrap())
        .unwrap_err();
    assert_eq!(
        e.to_string(),
        "t: terrain.heights_m: must be 32 rows of 32 heights (the map's grid points, row 0 at \
         the south edge), got 31 rows of 32"
    );
    assert_eq!(
        Heights::new(3, 2, vec![0.0; 5]).unwrap_err(),
        "5 heights do not make 3 columns x 2 rows"
    );
    let mut peaks_only = Scenario::from_toml_str(TERRAIN, "s.toml").unwrap();
    let e = peaks_only
        .set_terrain_heights(Heights::new(32, 32, vec![0.0; 32 * 32]).unwrap())
        .unwrap_err();
    assert_eq!(
        e.to_string(),
        "t: terrain.dem: heights are attached to a scenario whose [terrain] has dem; this one \
         has none"
    );
    assert_eq!(peaks_only.terrain.as_ref().unwrap().heights_m, None);
}

#[test]
fn the_core_alone_says_who_reads_the_dem() {
    let s =
        Scenario::from_toml_str(&with("base_m = 200", "dem = \"hills.tif\""), "s.toml").unwrap();
    assert_eq!(
        s.check_terrain_loaded("s.toml").unwrap_err().to_string(),
        "s.toml: terrain.dem: \"hills.tif\" is read by the Python package \
         (antroute.load_scenario), not by the core alone: load the scenario there, or attach its \
         heights (Scenario.with_terrain_heights in Python, set_terrain_heights in Rust)"
    );
    assert!(with_dem(450.0).check_terrain_loaded("s.toml").is_ok());
    let peaks_only = Scenario::from_toml_str(TERRAIN, "s.toml").unwrap();
    assert!(peaks_only.check_terrain_loaded("s.toml").is_ok());
}
