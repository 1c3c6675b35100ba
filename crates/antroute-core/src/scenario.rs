//! The scenario: map, UAV, start, target, radars and no-fly zones, as read from a TOML file, and
//! its validation. Everything a planner needs about the world is derived from this once (see `world`).

use crate::error::{Error, Location, Result};
use crate::geom::{self, Point};
use serde::{Deserialize, Serialize};
use std::path::Path;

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
    pub start: [i64; 2],
    /// Target cell, in cell coordinates.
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
    pub cells: [u32; 2],
    pub cell_km: f64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub origin: Option<[i64; 2]>,
    /// WGS-84 [latitude, longitude] of cell coordinate (0, 0); cells map to WGS-84 through a local
    /// east-north (azimuthal equidistant) projection centred there.
    #[serde(default, skip_serializing_if = "Option::is_none")]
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
    #[serde(default, skip_serializing_if = "Option::is_none")]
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
    pub center: [f64; 2],
    pub radius: f64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
}

/// Forbidden airspace: a closed polygon (vertices in cell units) that no route may touch.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NoFlyZone {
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
            Error::Scenario {
                location: Location {
                    source: source.to_string(),
                    field,
                    line,
                },
                message: crate::error::humanize(raw),
            }
        })?;
        scenario.validate(source)?;
        Ok(scenario)
    }

    /// Reads, parses and validates a scenario file.
    pub fn from_file(path: &Path) -> Result<Scenario> {
        let source = path.display().to_string();
        let text = std::fs::read_to_string(path)
            .map_err(|e| Error::scenario(&source, "", format!("cannot read the file: {e}")))?;
        Scenario::from_toml_str(&text, &source)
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
                self.map.cell_km,
                r_min / 3.0
            ));
        }
        out
    }

    /// Checks every value against its allowed range; `source` names the file in messages.
    pub fn validate(&self, source: &str) -> Result<()> {
        let err = |field: &str, msg: String| Err(Error::scenario(source, field, msg));
        if self.notes.len() > MAX_NOTES || self.notes.iter().any(|n| n.chars().count() > 500) {
            return err(
                "notes",
                format!("at most {MAX_NOTES} remarks of at most 500 characters each"),
            );
        }
        let finite_pos = |field: &str, v: f64, what: &str| -> Result<()> {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(Error::scenario(
                    source,
                    field,
                    format!("must be a positive finite {what}, got {v}"),
                ))
            }
        };
        let m = &self.map;
        for (k, axis) in ["columns", "rows"].iter().enumerate() {
            if m.cells[k] < 2 {
                return err(
                    &format!("map.cells[{k}]"),
                    format!("the map needs at least 2 {axis}, got {}", m.cells[k]),
                );
            }
            if m.cells[k] > MAX_MAP_SIDE {
                return Err(Error::limit(
                    source,
                    format!("map.cells[{k}]"),
                    format!(
                        "at most {MAX_MAP_SIDE} {axis} are supported, got {}",
                        m.cells[k]
                    ),
                ));
            }
        }
        let total = u64::from(m.cells[0]) * u64::from(m.cells[1]);
        if total > MAX_MAP_CELLS {
            return Err(Error::limit(
                source,
                "map.cells",
                format!("at most {MAX_MAP_CELLS} cells are supported, got {total}"),
            ));
        }
        finite_pos("map.cell_km", m.cell_km, "number of km")?;
        if let Some([lat, lon]) = m.geo_origin {
            if !(lat.is_finite() && (-90.0..=90.0).contains(&lat)) {
                return err(
                    "map.geo_origin",
                    format!("the latitude must be in [-90, 90] degrees, got {lat}"),
                );
            }
            if !(lon.is_finite() && (-180.0..=180.0).contains(&lon)) {
                return err(
                    "map.geo_origin",
                    format!("the longitude must be in [-180, 180] degrees, got {lon}"),
                );
            }
            // a local east-north projection is only faithful well away from the poles
            let o = m.origin();
            let reach_km = (0..2)
                .map(|k| {
                    let lo = o[k] as f64;
                    let hi = (o[k] + i64::from(m.cells[k]) - 1) as f64;
                    lo.abs().max(hi.abs()) * m.cell_km
                })
                .fold(0.0, f64::max);
            const KM_PER_DEGREE_LATITUDE: f64 = 111.32;
            let farthest = lat.abs() + reach_km / KM_PER_DEGREE_LATITUDE;
            if farthest > 85.0 || reach_km > 2000.0 {
                return err(
                    "map.geo_origin",
                    format!(
                        "the map reaches {reach_km:.0} km from its origin at latitude {lat}, up to \
                         latitude {farthest:.1}: keep it within 2000 km of the origin and below \
                         latitude 85"
                    ),
                );
            }
        }
        if !(m.cruise_alt_m.is_finite() && (-500.0..=100_000.0).contains(&m.cruise_alt_m)) {
            return err(
                "map.cruise_alt_m",
                format!("must be in [-500, 100000] metres, got {}", m.cruise_alt_m),
            );
        }

        let u = &self.uav;
        finite_pos("uav.speed_kmh", u.speed_kmh, "speed in km/h")?;
        finite_pos("uav.max_load_factor", u.max_load_factor, "load factor")?;
        if !(u.turn_limit_deg.is_finite() && u.turn_limit_deg > 0.0 && u.turn_limit_deg <= 180.0) {
            return err(
                "uav.turn_limit_deg",
                format!("must be in (0, 180] degrees, got {}", u.turn_limit_deg),
            );
        }
        match u.headings {
            8 => {
                if u.turn_limit_deg < 45.0 {
                    return err(
                        "uav.turn_limit_deg",
                        format!(
                            "with 8 headings the moves are 45 deg apart, so a {} deg limit allows no turn at all; use headings = 16 or a limit of at least 45 deg",
                            u.turn_limit_deg
                        ),
                    );
                }
            }
            16 => {
                if u.turn_limit_deg < crate::motion::MIN_TURN_16_DEG {
                    return err(
                        "uav.turn_limit_deg",
                        format!(
                            "with 16 headings the closest moves are {:.2} deg apart, so a {} deg limit allows no turn at all",
                            crate::motion::MIN_TURN_16_DEG,
                            u.turn_limit_deg
                        ),
                    );
                }
            }
            h => return err("uav.headings", format!("must be 8 or 16, got {h}")),
        }
        if u.start_heading_deg.is_some() && u.start_heading_range_deg.is_some() {
            return err(
                "uav.start_heading_deg",
                "give either start_heading_deg or start_heading_range_deg, not both".to_string(),
            );
        }
        if let Some(h) = u.start_heading_deg
            && !h.is_finite()
        {
            return err(
                "uav.start_heading_deg",
                format!("must be a finite angle in degrees, got {h}"),
            );
        }
        if let Some(r) = u.start_heading_range_deg
            && !(r[0].is_finite() && r[1].is_finite())
        {
            return err(
                "uav.start_heading_range_deg",
                format!(
                    "must be two finite angles in degrees, got [{}, {}]",
                    r[0], r[1]
                ),
            );
        }
        if crate::motion::start_directions(u).is_empty() {
            return err(
                "uav.start_heading_range_deg",
                "contains no lattice heading: widen the range".to_string(),
            );
        }

        let p = self.threat.detection_at_radius;
        if !(p.is_finite() && p > 0.0 && p < 1.0) {
            return err(
                "threat.detection_at_radius",
                format!("must be a probability in (0, 1), got {p}"),
            );
        }
        if self.radars.len() > MAX_RADARS {
            return Err(Error::limit(
                source,
                "radar",
                format!(
                    "at most {MAX_RADARS} radars are supported, got {}",
                    self.radars.len()
                ),
            ));
        }
        for (i, r) in self.radars.iter().enumerate() {
            if !(r.center[0].is_finite() && r.center[1].is_finite()) {
                return err(
                    &format!("radar[{i}].center"),
                    format!(
                        "must be finite cell coordinates, got [{}, {}]",
                        r.center[0], r.center[1]
                    ),
                );
            }
            finite_pos(&format!("radar[{i}].radius"), r.radius, "number of cells")?;
        }
        if self.no_fly.len() > MAX_NO_FLY_ZONES {
            return Err(Error::limit(
                source,
                "no_fly",
                format!(
                    "at most {MAX_NO_FLY_ZONES} no-fly zones are supported, got {}",
                    self.no_fly.len()
                ),
            ));
        }
        for (i, z) in self.no_fly.iter().enumerate() {
            let field = format!("no_fly[{i}].polygon");
            if z.polygon.len() < 3 {
                return err(
                    &field,
                    format!(
                        "a polygon needs at least 3 vertices, got {}",
                        z.polygon.len()
                    ),
                );
            }
            if z.polygon.len() > MAX_POLYGON_VERTICES {
                return Err(Error::limit(
                    source,
                    field,
                    format!(
                        "at most {MAX_POLYGON_VERTICES} vertices are supported, got {}",
                        z.polygon.len()
                    ),
                ));
            }
            if let Some(v) = z
                .polygon
                .iter()
                .find(|v| !(v[0].is_finite() && v[1].is_finite()))
            {
                return err(
                    &field,
                    format!(
                        "vertices must be finite cell coordinates, got [{}, {}]",
                        v[0], v[1]
                    ),
                );
            }
            let pts = z.points();
            let twice_area: f64 = (0..pts.len())
                .map(|k| {
                    let (a, b) = (pts[k], pts[(k + 1) % pts.len()]);
                    a.x * b.y - b.x * a.y
                })
                .sum();
            if twice_area == 0.0 {
                return err(&field, "the polygon has zero area".to_string());
            }
        }

        for (field, cell) in [("start", self.start), ("target", self.target)] {
            if !m.contains(cell) {
                let o = m.origin();
                return err(
                    field,
                    format!(
                        "[{}, {}] is outside the map, whose cells run from [{}, {}] to [{}, {}]",
                        cell[0],
                        cell[1],
                        o[0],
                        o[1],
                        o[0] + i64::from(m.cells[0]) - 1,
                        o[1] + i64::from(m.cells[1]) - 1
                    ),
                );
            }
            let pt = cell_point(cell);
            if let Some(i) = self
                .radars
                .iter()
                .position(|r| pt.dist2(Point::new(r.center[0], r.center[1])) < r.radius * r.radius)
            {
                return err(
                    field,
                    format!(
                        "[{}, {}] is inside the radar area of radar[{i}]",
                        cell[0], cell[1]
                    ),
                );
            }
            if let Some(i) = self
                .no_fly
                .iter()
                .position(|z| geom::point_in_polygon(pt, &z.points()))
            {
                let points = self.no_fly[i].points();
                let place = if points.contains(&pt) {
                    "on a vertex of the boundary of"
                } else if geom::point_on_boundary(pt, &points) {
                    "on an edge of the boundary of"
                } else {
                    "inside"
                };
                return err(
                    field,
                    format!("[{}, {}] is {place} no_fly[{i}]", cell[0], cell[1]),
                );
            }
        }
        if self.start == self.target {
            return err(
                "target",
                format!(
                    "equals the start [{}, {}]: there is nothing to plan",
                    self.start[0], self.start[1]
                ),
            );
        }
        Ok(())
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

    #[test]
    fn eight_headings_with_the_paper_limit_is_refused() {
        let text = BASE.replace("cell_km = 3.0", "cell_km = 3.0\n[uav]\nheadings = 8");
        assert!(message(&text).contains("allows no turn at all"));
    }
}
