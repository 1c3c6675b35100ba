//! The scenario: map, UAV, start, target, radars and no-fly zones, as read from a TOML file, and
//! its validation. Everything a planner needs about the world is derived from this once (see `world`).

use crate::error::{Error, Location, Result};
use crate::geom::{self, Point};
use serde::{Deserialize, Serialize};
use std::path::Path;

pub mod headings;
mod input;
mod update;
mod validate;

pub use input::{MAX_SCENARIO_BYTES, MAX_SCENARIO_VALUES, read_text};
pub use validate::{
    CELL_KM_RANGE, LOAD_FACTOR_RANGE, MAX_COORDINATE, MAX_HEADING_DEG, MIN_DETECTION_AT_RADIUS,
    RADIUS_RANGE, SPEED_KMH_RANGE,
};

/// Standard gravity, m/s^2, for eq. (3).
pub const STANDARD_GRAVITY: f64 = 9.80665;
/// Largest map side accepted, in cells.
pub const MAX_MAP_SIDE: u32 = 4096;
/// Largest map accepted, in cells (4096 x 4096).
pub const MAX_MAP_CELLS: u64 = 16_777_216;
/// Most radars accepted in one scenario.
pub const MAX_RADARS: usize = 100_000;
/// Most no-fly zones accepted in one scenario.
pub const MAX_NO_FLY_ZONES: usize = 10_000;
/// Most vertices accepted in one no-fly polygon.
pub const MAX_POLYGON_VERTICES: usize = 10_000;
/// Most vertices accepted in all no-fly polygons together.
pub const MAX_TOTAL_VERTICES: usize = 1_000_000;
/// Most remarks a scenario may carry in `notes`.
pub const MAX_NOTES: usize = 64;

/// A complete planning problem. Field names are the TOML keys; see the README for units and defaults.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    #[serde(default = "default_name")]
    pub name: String,
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub description: String,
    /// Remarks the loader made while reading the user's file (a place given in degrees snapped
    /// to the nearest cell, and how far it moved); every plan repeats them as warnings.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub notes: Vec<String>,
    /// Start cell, in cell coordinates.
    #[serde(deserialize_with = "input::pair::<_, _, input::Xy>")]
    pub start: [i64; 2],
    /// Target cell, in cell coordinates.
    #[serde(deserialize_with = "input::pair::<_, _, input::Xy>")]
    pub target: [i64; 2],
    pub map: MapSpec,
    #[serde(default)]
    pub uav: UavSpec,
    #[serde(default)]
    pub threat: ThreatModel,
    #[serde(default, rename = "radar", skip_serializing_if = "Vec::is_empty")]
    pub radars: Vec<RadarSpec>,
    #[serde(default, rename = "no_fly", skip_serializing_if = "Vec::is_empty")]
    pub no_fly: Vec<NoFlyZone>,
}

fn default_name() -> String {
    "unnamed".to_string()
}

/// The grid: `cells = [columns, rows]` of `cell_km` each; `origin` is the cell coordinate of the
/// lower-left cell (default: the grid centred on (0, 0), as in the paper's tables).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MapSpec {
    #[serde(deserialize_with = "input::pair::<_, _, input::ColumnsRows>")]
    pub cells: [u32; 2],
    pub cell_km: f64,
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "input::optional_pair::<_, _, input::Xy>"
    )]
    pub origin: Option<[i64; 2]>,
    /// WGS-84 [latitude, longitude] of cell coordinate (0, 0); cells map to WGS-84 through a local
    /// east-north (azimuthal equidistant) projection centred there.
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "input::optional_pair::<_, _, input::LatLon>"
    )]
    pub geo_origin: Option<[f64; 2]>,
    /// Cruise altitude of exported missions, metres.
    #[serde(
        default = "default_cruise_alt",
        skip_serializing_if = "is_default_cruise_alt"
    )]
    pub cruise_alt_m: f64,
    /// What the cruise altitude is measured from.
    #[serde(default, skip_serializing_if = "AltitudeReference::is_default")]
    pub alt_reference: AltitudeReference,
}

fn default_cruise_alt() -> f64 {
    100.0
}

fn is_default_cruise_alt(v: &f64) -> bool {
    *v == default_cruise_alt()
}

/// The reference of the cruise altitude: above the home position, or above mean sea level.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum AltitudeReference {
    #[default]
    Relative,
    Amsl,
}

impl AltitudeReference {
    fn is_default(&self) -> bool {
        *self == AltitudeReference::Relative
    }
}

impl MapSpec {
    /// Cell coordinate of the lower-left cell.
    pub fn origin(&self) -> [i64; 2] {
        self.origin.unwrap_or([
            -(i64::from(self.cells[0]) / 2),
            -(i64::from(self.cells[1]) / 2),
        ])
    }

    /// True if the cell coordinate lies on the grid.
    pub fn contains(&self, cell: [i64; 2]) -> bool {
        let o = self.origin();
        (0..2).all(|k| cell[k] >= o[k] && cell[k] < o[k] + i64::from(self.cells[k]))
    }

    /// True if the point (cell units) lies within the rectangle spanned by the cell centres.
    pub fn contains_point(&self, p: Point) -> bool {
        let o = self.origin();
        let (x1, y1) = (
            (o[0] + i64::from(self.cells[0]) - 1) as f64,
            (o[1] + i64::from(self.cells[1]) - 1) as f64,
        );
        p.x >= o[0] as f64 && p.x <= x1 && p.y >= o[1] as f64 && p.y <= y1
    }
}

/// The aircraft: speed and load factor give the minimum turning radius (eq. 3); the lattice and turn limit.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct UavSpec {
    #[serde(default = "default_speed")]
    pub speed_kmh: f64,
    #[serde(default = "default_load_factor")]
    pub max_load_factor: f64,
    #[serde(default = "default_turn_limit")]
    pub turn_limit_deg: f64,
    #[serde(default = "default_headings")]
    pub headings: u32,
    /// Heading the UAV flies at the start (deg, 0 = east, counter-clockwise); the first move obeys the turn limit from it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub start_heading_deg: Option<f64>,
    /// Range [from, to] (deg, counter-clockwise from `from` to `to`) the first move's heading must lie in.
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "input::optional_pair::<_, _, input::FromTo>"
    )]
    pub start_heading_range_deg: Option<[f64; 2]>,
}

fn default_speed() -> f64 {
    3600.0
}
fn default_load_factor() -> f64 {
    15.0
}
fn default_turn_limit() -> f64 {
    30.0
}
fn default_headings() -> u32 {
    16
}

impl Default for UavSpec {
    fn default() -> Self {
        UavSpec {
            speed_kmh: default_speed(),
            max_load_factor: default_load_factor(),
            turn_limit_deg: default_turn_limit(),
            headings: default_headings(),
            start_heading_deg: None,
            start_heading_range_deg: None,
        }
    }
}

impl UavSpec {
    /// True if a first move with heading `h` (deg) is allowed: within the turn limit of a given
    /// start heading, inside a given start heading range, or any heading when neither is given.
    pub fn start_heading_allowed(&self, h: f64) -> bool {
        const EPS: f64 = 1e-9;
        if let Some(h0) = self.start_heading_deg {
            geom::turn_deg(h0, h) <= self.turn_limit_deg + EPS
        } else if let Some([from, to]) = self.start_heading_range_deg {
            let span = (to - from).rem_euclid(360.0);
            let off = (h - from).rem_euclid(360.0);
            (to - from).abs() >= 360.0 || off <= span + EPS || off >= 360.0 - EPS
        } else {
            true
        }
    }

    /// Minimum turning radius in km, R_min = v^2 / (n_max g) (eq. 3).
    pub fn r_min_km(&self) -> f64 {
        let v = self.speed_kmh / 3.6;
        v * v / (self.max_load_factor * STANDARD_GRAVITY) / 1000.0
    }
}

/// How the detection probabilities of several radars add up to the threat degree of a point.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum Combine {
    /// The paper's accumulation: sum of P_i, capped at 1.
    #[default]
    Sum,
    /// Probabilistic union of independent radars: 1 - prod(1 - P_i).
    Union,
}

/// The threat model (eq. 1): `detection_at_radius` fixes C = P_r * radius^4 for every radar.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ThreatModel {
    #[serde(default)]
    pub combine: Combine,
    #[serde(default = "default_detection_at_radius")]
    pub detection_at_radius: f64,
}

fn default_detection_at_radius() -> f64 {
    0.1
}

impl Default for ThreatModel {
    fn default() -> Self {
        ThreatModel {
            combine: Combine::Sum,
            detection_at_radius: default_detection_at_radius(),
        }
    }
}

/// A radar: centre and radius of its radar area, in cell units.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RadarSpec {
    #[serde(deserialize_with = "input::pair::<_, _, input::Xy>")]
    pub center: [f64; 2],
    pub radius: f64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
}

/// Forbidden airspace: a closed polygon (vertices in cell units) that no route may touch.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NoFlyZone {
    #[serde(deserialize_with = "input::pairs::<_, _, input::Xy>")]
    pub polygon: Vec<[f64; 2]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
}

impl NoFlyZone {
    pub fn points(&self) -> Vec<Point> {
        self.polygon
            .iter()
            .map(|v| Point::new(v[0], v[1]))
            .collect()
    }
}

fn line_of(text: &str, offset: usize) -> usize {
    text[..offset.min(text.len())].matches('\n').count() + 1
}

/// The line of a key path such as `radar[2].radius` in TOML text: of the value itself, or of the
/// deepest table on the way when the key is absent (a default that was refused).
pub(crate) fn field_line(text: &str, field: &str) -> Option<usize> {
    use toml::de::{DeTable, DeValue};
    let doc = DeTable::parse(text).ok()?;
    let mut table: &DeTable = doc.get_ref();
    let mut span = None;
    let parts: Vec<&str> = field.split('.').filter(|p| !p.is_empty()).collect();
    for (i, part) in parts.iter().enumerate() {
        let (name, index) = match part.find('[') {
            Some(b) => (
                &part[..b],
                part[b + 1..part.len() - 1].parse::<usize>().ok(),
            ),
            None => (*part, None),
        };
        let Some((_, mut value)) = table.iter().find(|(k, _)| k.get_ref().as_ref() == name) else {
            break;
        };
        span = Some(value.span());
        if let Some(ix) = index {
            match value.get_ref() {
                DeValue::Array(items) if ix < items.len() => {
                    value = &items[ix];
                    span = Some(value.span());
                }
                _ => break,
            }
        }
        match value.get_ref() {
            DeValue::Table(t) if i + 1 < parts.len() => table = t,
            _ => break,
        }
    }
    span.map(|s| line_of(text, s.start))
}

fn cell_point(c: [i64; 2]) -> Point {
    Point::new(c[0] as f64, c[1] as f64)
}

impl Scenario {
    /// Parses and validates a scenario from TOML text; `source` names the file in error messages.
    pub fn from_toml_str(text: &str, source: &str) -> Result<Scenario> {
        let located = |mut field: String, err: toml::de::Error| {
            let raw = err.message().trim();
            let mut message = crate::error::humanize(raw);
            if let Some(name) = raw
                .strip_prefix("missing field `")
                .map(|r| r.trim_end_matches('`'))
            {
                field = if field.is_empty() {
                    name.to_string()
                } else {
                    format!("{field}.{name}")
                };
            }
            message = input::whole_number_rule(&field, message);
            if raw == "duplicate key"
                && let Some(span) = err.span()
                && let Some(key) = text.get(span.clone())
            {
                message = format!("the key `{}` is given twice", key.trim());
            }
            Error::Scenario {
                location: Location {
                    source: source.to_string(),
                    field,
                    line: err.span().map(|s| line_of(text, s.start)),
                },
                message,
            }
        };
        input::precheck(text, source)?;
        let de = toml::Deserializer::parse(text).map_err(|e| located(String::new(), e))?;
        let scenario: Scenario = serde_path_to_error::deserialize(de).map_err(|e| {
            let path = e.path().to_string();
            let field = if path == "." { String::new() } else { path };
            located(field, e.into_inner())
        })?;
        scenario.validate(source).map_err(|e| match e {
            Error::Scenario {
                mut location,
                message,
            } => {
                location.line = field_line(text, &location.field);
                Error::Scenario { location, message }
            }
            Error::Limit {
                mut location,
                message,
            } => {
                location.line = field_line(text, &location.field);
                Error::Limit { location, message }
            }
            other => other,
        })?;
        Ok(scenario)
    }

    /// Parses and validates a scenario from a JSON object with the TOML keys (as `to_json` and the
    /// geographic loaders write it); `source` names it in error messages.
    pub fn from_json_str(text: &str, source: &str) -> Result<Scenario> {
        input::precheck(text, source)?;
        let mut de = serde_json::Deserializer::from_str(text);
        let scenario: Scenario = serde_path_to_error::deserialize(&mut de).map_err(|e| {
            let path = e.path().to_string();
            let mut field = if path == "." { String::new() } else { path };
            let raw = e.inner().to_string();
            let (raw, line) = crate::error::split_json_position(&raw);
            if let Some(name) = raw
                .strip_prefix("missing field `")
                .map(|r| r.trim_end_matches('`'))
            {
                field = if field.is_empty() {
                    name.to_string()
                } else {
                    format!("{field}.{name}")
                };
            }
            let message = input::whole_number_rule(&field, crate::error::humanize(raw));
            Error::Scenario {
                location: Location {
                    source: source.to_string(),
                    field,
                    line,
                },
                message,
            }
        })?;
        scenario.validate(source)?;
        Ok(scenario)
    }

    /// Reads, parses and validates a scenario file: a regular file of at most
    /// [`MAX_SCENARIO_BYTES`], refused before reading otherwise.
    pub fn from_file(path: &Path) -> Result<Scenario> {
        let text = input::read_text(path)?;
        Scenario::from_toml_str(&text, &path.display().to_string())
    }

    /// The scenario as TOML text that `from_toml_str` reads back to an equal scenario.
    pub fn to_toml(&self) -> String {
        toml::to_string(self).expect("a scenario always serialises to TOML")
    }

    pub fn start_point(&self) -> Point {
        cell_point(self.start)
    }

    pub fn target_point(&self) -> Point {
        cell_point(self.target)
    }

    /// Non-fatal remarks on the scenario, such as the paper's grid-size rule (cell >= R_min / 3).
    pub fn warnings(&self) -> Vec<String> {
        let mut out = self.notes.clone();
        let r_min = self.uav.r_min_km();
        if self.map.cell_km < r_min / 3.0 {
            out.push(format!(
                "map.cell_km = {} is below R_min / 3 = {:.3} km: the lattice may ask for turns tighter than the UAV can fly (paper section 2)",
                crate::error::num(self.map.cell_km),
                r_min / 3.0
            ));
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
            serde_json::from_str(&std::fs::read_to_string(dir.join("expected.json")).unwrap())
                .unwrap();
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
            "{center=[0,0],radius=1},".repeat(MAX_RADARS + MAX_NO_FLY_ZONES + 5),
            BASE.replace("[[radar]]\ncenter = [-4, 0]\nradius = 3\n", "")
        );
        assert_eq!(
            limit_message(&inline),
            "s.toml: the text holds 110005 tables `{ ... }`; a scenario has at most 100000 \
             radars and 10000 no-fly zones"
        );
        let json = format!(
            "{{\"radar\": [{}]}}",
            vec![r#"{"center": [0, 0], "radius": 1}"#; MAX_RADARS + MAX_NO_FLY_ZONES + 4].join(",")
        );
        let e = Scenario::from_json_str(&json, "s.json").unwrap_err();
        assert!(matches!(e, Error::Limit { .. }), "{e}");
        assert!(
            e.to_string()
                .starts_with("s.json: the text holds 110005 tables"),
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
        assert!(
            e.ends_with(": not a regular file (a device, pipe or folder); give a scenario file")
        );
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
}
