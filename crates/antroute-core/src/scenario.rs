//! The scenario: map, UAV, start, target, radars and no-fly zones, as read from a TOML file, and
//! its validation. Everything a planner needs about the world is derived from this once (see `world`).
//!
//! The data lives here; `load` reads it from TOML, JSON or a file, `input` bounds the text before
//! the parse, `pair` reads its `[x, y]` pairs, `rules` is the table of every key and its check
//! (`validate` holds the 2D rules, `validate_places` their checks of radars, zones, start and
//! target, `validate_3d` the rules of terrain and altitude, `validate_fleet` those of a fleet's
//! `[fleet]` and `[[member]]`, whose data and member scenarios are in `fleet`), `heights` holds
//! a DEM's heights, `obstacles` the obstacle rasters' blocked cells, `update` changes it.

use crate::geom::{self, Point};
use serde::{Deserialize, Serialize};

mod event;
pub mod fleet;
pub mod headings;
mod heights;
mod input;
mod load;
mod margin;
mod obstacles;
mod pair;
mod rules;
mod threat_model;
mod turn;
mod update;
mod validate;
mod validate_3d;
mod validate_fleet;
mod validate_places;
mod validate_risk;

pub use event::{Change, Event, MAX_EVENT_KM, MAX_EVENT_S, MAX_EVENTS};
pub use fleet::{
    MAX_ARRIVAL_WINDOW_S, MAX_DEPARTURE_S, MAX_MEMBER_NAME_CHARS, MAX_MEMBERS, MAX_SEPARATION_KM,
    SOLE_MEMBER_NAME,
};
pub use heights::{HEIGHT_RANGE_M, Heights, MAX_DEM_POINTS};
pub use input::{MAX_SCENARIO_BYTES, MAX_SCENARIO_VALUES, read_text};
pub use margin::MAX_MARGIN_KM;
pub use obstacles::{Bitmap, MAX_BLOCKED_VALUES, MAX_OBSTACLE_LAYERS, ObstacleSpec};
pub use rules::Rule;
pub use rules::{
    CELL_KM_RANGE, LOAD_FACTOR_RANGE, MAX_COORDINATE, MAX_HEADING_DEG, MIN_DETECTION_AT_RADIUS,
    RADIUS_RANGE, SPEED_KMH_RANGE,
};
pub use threat_model::{Budget, Combine, DEFAULT_SCAN_S, ThreatMode, ThreatModel};
pub use turn::{DEFAULT_LOAD_FACTOR, MAX_BANK_DEG, PAPER_WARNING_BELOW_LOAD_FACTOR, TurnModel};
pub use validate_3d::{
    ALTITUDE_RANGE_M, ALTITUDE_STEP_RANGE_M, CLIMB_ANGLE_RANGE_DEG, MAX_PEAKS,
    MIN_CLEARANCE_RANGE_M, PEAK_HEIGHT_RANGE_M, RADAR_HEIGHT_RANGE_M,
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
    #[serde(deserialize_with = "pair::pair::<_, _, pair::Xy>")]
    pub start: [i64; 2],
    /// Target cell, in cell coordinates.
    #[serde(deserialize_with = "pair::pair::<_, _, pair::Xy>")]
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
    /// Obstacle rasters (`[[obstacles]]`, see `obstacles`): blocked cells no route may touch.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub obstacles: Vec<ObstacleSpec>,
    /// The ground under the map; with it the scenario is planned in 3D (the `[uav]` altitude keys
    /// and `[[radar]] height_m` take effect), without it in 2D exactly as before.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub terrain: Option<TerrainSpec>,
    /// What happens in flight (`[[event]]`, see `event`); plans ignore them.
    #[serde(default, rename = "event", skip_serializing_if = "Vec::is_empty")]
    pub events: Vec<Event>,
    /// How the members of a fleet cooperate (`[fleet]`, see `fleet`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fleet: Option<fleet::FleetSpec>,
    /// The UAVs of a fleet (`[[member]]`, see `fleet`); none: one UAV, from `start`, `target`
    /// and `[uav]`.
    #[serde(default, rename = "member", skip_serializing_if = "Vec::is_empty")]
    pub members: Vec<fleet::MemberSpec>,
}

fn default_name() -> String {
    "unnamed".to_string()
}

/// The grid: `cells = [columns, rows]` of `cell_km` each; `origin` is the cell coordinate of the
/// lower-left cell (default: the grid centred on (0, 0), as in the paper's tables).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MapSpec {
    #[serde(deserialize_with = "pair::pair::<_, _, pair::ColumnsRows>")]
    pub cells: [u32; 2],
    pub cell_km: f64,
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "pair::optional_pair::<_, _, pair::Xy>"
    )]
    pub origin: Option<[i64; 2]>,
    /// WGS-84 [latitude, longitude] of cell coordinate (0, 0); cells map to WGS-84 through a local
    /// east-north (azimuthal equidistant) projection centred there.
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "pair::optional_pair::<_, _, pair::LatLon>"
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

/// The reference of exported altitudes: above the home position, above mean sea level, or above
/// the terrain (MAVLink frame 10; a 3D route's heights above ground, a 2D route's cruise altitude).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum AltitudeReference {
    #[default]
    Relative,
    Amsl,
    Terrain,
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

/// The aircraft: speed and load factor (or bank angle) give the minimum turning radius (eq. 3,
/// or a level turn's, see `turn`); the lattice and turn limit.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct UavSpec {
    #[serde(default = "default_speed")]
    pub speed_kmh: f64,
    /// The maximum load factor n, g (default [`DEFAULT_LOAD_FACTOR`] when `max_bank_deg` is not
    /// given either); read it with [`UavSpec::load_factor`].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_load_factor: Option<f64>,
    /// The steepest bank, degrees, as the alternative to `max_load_factor`: R = v^2 / (g tan(bank)).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_bank_deg: Option<f64>,
    /// `"paper"` (eq. 3) or `"level"` (a level coordinated turn); see [`UavSpec::turn_model`].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub turn_model: Option<TurnModel>,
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
        deserialize_with = "pair::optional_pair::<_, _, pair::FromTo>"
    )]
    pub start_heading_range_deg: Option<[f64; 2]>,
    /// With `[terrain]`: the least height above ground at every point of the route, m (default
    /// [`DEFAULT_MIN_CLEARANCE_M`]); read it with [`UavSpec::min_clearance_m`].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub min_clearance_m: Option<f64>,
    /// With `[terrain]`: the highest altitude above mean sea level, m (default: the lowest
    /// altitude layer clear of all terrain, [`default_ceiling_m`]; see [`UavSpec::ceiling_m`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ceiling_m: Option<f64>,
    /// With `[terrain]`: the steepest climb or descent, degrees from level (default
    /// [`DEFAULT_CLIMB_ANGLE_DEG`]); read it with [`UavSpec::climb_angle_deg`].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub climb_angle_deg: Option<f64>,
    /// With `[terrain]`: the spacing of the lattice's altitude layers, m (default
    /// [`DEFAULT_ALTITUDE_STEP_M`]); read it with [`UavSpec::altitude_step_m`].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub altitude_step_m: Option<f64>,
    /// With `[terrain]`: the altitude above mean sea level at the start, m (default: the lowest
    /// allowed there, the ground plus `min_clearance_m`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub start_alt_m: Option<f64>,
    /// With `[terrain]`: the altitude above mean sea level at the target, m (default: the lowest
    /// allowed there).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub target_alt_m: Option<f64>,
}

/// Default of `uav.min_clearance_m`, m.
pub const DEFAULT_MIN_CLEARANCE_M: f64 = 100.0;
/// Default of `uav.climb_angle_deg`, degrees.
pub const DEFAULT_CLIMB_ANGLE_DEG: f64 = 10.0;
/// Default of `uav.altitude_step_m`, m.
pub const DEFAULT_ALTITUDE_STEP_M: f64 = 50.0;
/// The ceiling when `uav.ceiling_m` is not given, m AMSL: the lowest altitude layer (the layers
/// are `lowest_ground_m + clearance_m + k x step_m`) at or above `highest_ground_m +
/// clearance_m`, i.e. the lowest altitude clear of all terrain. A low-flying penetrator has no
/// use for more, and it keeps the layer count small: flat ground has one layer.
///
/// ```
/// use antroute_core::scenario::default_ceiling_m;
/// assert_eq!(default_ceiling_m(100.0, 900.0, 100.0, 100.0), 1000.0);
/// assert_eq!(default_ceiling_m(100.0, 920.0, 100.0, 100.0), 1100.0);
/// assert_eq!(default_ceiling_m(0.0, 0.0, 100.0, 50.0), 100.0);
/// ```
pub fn default_ceiling_m(
    lowest_ground_m: f64,
    highest_ground_m: f64,
    clearance_m: f64,
    step_m: f64,
) -> f64 {
    let z0 = lowest_ground_m + clearance_m;
    // the slack keeps a top exactly on a layer from rounding up to the next
    let k = ((highest_ground_m - lowest_ground_m) / step_m - 1e-9)
        .ceil()
        .max(0.0);
    z0 + k * step_m
}
/// Default of `[[radar]] height_m`, the antenna above ground, m.
pub const DEFAULT_RADAR_HEIGHT_M: f64 = 10.0;

fn default_speed() -> f64 {
    3600.0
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
            max_load_factor: None,
            max_bank_deg: None,
            turn_model: None,
            turn_limit_deg: default_turn_limit(),
            headings: default_headings(),
            start_heading_deg: None,
            start_heading_range_deg: None,
            min_clearance_m: None,
            ceiling_m: None,
            climb_angle_deg: None,
            altitude_step_m: None,
            start_alt_m: None,
            target_alt_m: None,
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

    /// The least height above ground, m: `min_clearance_m` or its default.
    pub fn min_clearance_m(&self) -> f64 {
        self.min_clearance_m.unwrap_or(DEFAULT_MIN_CLEARANCE_M)
    }

    /// The highest altitude above mean sea level, m: `ceiling_m`, or when it is not given the
    /// lowest layer clear of all terrain between `lowest_ground_m` and `highest_ground_m`
    /// ([`default_ceiling_m`], the ceiling the 3D lattice uses).
    pub fn ceiling_m(&self, lowest_ground_m: f64, highest_ground_m: f64) -> f64 {
        self.ceiling_m.unwrap_or_else(|| {
            default_ceiling_m(
                lowest_ground_m,
                highest_ground_m,
                self.min_clearance_m(),
                self.altitude_step_m(),
            )
        })
    }

    /// The steepest climb or descent, degrees: `climb_angle_deg` or its default.
    pub fn climb_angle_deg(&self) -> f64 {
        self.climb_angle_deg.unwrap_or(DEFAULT_CLIMB_ANGLE_DEG)
    }

    /// The spacing of the altitude layers, m: `altitude_step_m` or its default.
    pub fn altitude_step_m(&self) -> f64 {
        self.altitude_step_m.unwrap_or(DEFAULT_ALTITUDE_STEP_M)
    }
}

/// A radar: centre and radius of its radar area, in cell units.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RadarSpec {
    #[serde(deserialize_with = "pair::pair::<_, _, pair::Xy>")]
    pub center: [f64; 2],
    pub radius: f64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// With `[terrain]`: the antenna's height above the ground, m (default
    /// [`DEFAULT_RADAR_HEIGHT_M`]); read it with [`RadarSpec::height_m`].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub height_m: Option<f64>,
    /// The safety margin kept outside this radar's area, km (default `threat.margin_km`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub margin_km: Option<f64>,
    /// How often this radar scans, s (default `threat.scan_s`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub scan_s: Option<f64>,
}

impl RadarSpec {
    /// A radar at `center` with `radius` (cells), no name and the default antenna height.
    pub fn new(center: [f64; 2], radius: f64) -> Self {
        RadarSpec {
            center,
            radius,
            name: None,
            height_m: None,
            margin_km: None,
            scan_s: None,
        }
    }

    /// The antenna's height above the ground, m: `height_m` or its default.
    pub fn height_m(&self) -> f64 {
        self.height_m.unwrap_or(DEFAULT_RADAR_HEIGHT_M)
    }
}

/// The ground under the map (`[terrain]`). Its height at a grid point is
/// `base_m` + the DEM's height there (with `dem`) + the sum of the peaks of eq. (9),
/// T(x, y) = sum T_i exp(-((x - x_i) / xs_i)^2 - ((y - y_i) / ys_i)^2), in metres above mean sea
/// level; an empty `[terrain]` is flat ground at `base_m`. The `terrain` module evaluates it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct TerrainSpec {
    /// The peaks of eq. (9).
    #[serde(default, rename = "peak", skip_serializing_if = "Vec::is_empty")]
    pub peaks: Vec<PeakSpec>,
    /// An elevation raster (GeoTIFF or anything GDAL reads, `.asc`, `.hgt`, `.npy`, a matplotlib
    /// `.npz`, `sample:<file>`), as the user wrote it: a relative path is relative to the scenario
    /// file. The Python package reads it onto the grid (`antroute.dem`) into `heights_m`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dem: Option<String>,
    /// Cell coordinate of the DEM's south-west sample (default: the map's origin), when the DEM
    /// is not placed by geo-referencing.
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "pair::optional_pair::<_, _, pair::Xy>"
    )]
    pub dem_origin: Option<[f64; 2]>,
    /// Spacing of the DEM's samples, km (default: the map's `cell_km`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dem_cell_km: Option<f64>,
    /// Ground level under the DEM and the peaks, m above mean sea level.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub base_m: f64,
    /// Fill the DEM's no-data samples from their neighbours instead of refusing them.
    #[serde(default, skip_serializing_if = "is_false")]
    pub fill_nodata: bool,
    /// The DEM's heights at the map's grid points, m (as `antroute.dem` reads them from `dem`).
    /// Carried in the JSON definition (`Scenario::to_json`), never in TOML (`to_toml` keeps `dem`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub heights_m: Option<Heights>,
}

fn is_zero(v: &f64) -> bool {
    *v == 0.0
}

fn is_false(v: &bool) -> bool {
    !*v
}

/// A peak of eq. (9): `height_m` at `center` (cells), falling off over `spread` (cells) on each axis.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PeakSpec {
    #[serde(deserialize_with = "pair::pair::<_, _, pair::Xy>")]
    pub center: [f64; 2],
    pub height_m: f64,
    #[serde(deserialize_with = "pair::pair::<_, _, pair::Spread>")]
    pub spread: [f64; 2],
}

/// Forbidden airspace: a closed polygon (vertices in cell units) that no route may touch.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NoFlyZone {
    #[serde(deserialize_with = "pair::pairs::<_, _, pair::Xy>")]
    pub polygon: Vec<[f64; 2]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// The safety margin kept off this zone, km (default `threat.margin_km`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub margin_km: Option<f64>,
}

impl NoFlyZone {
    pub fn points(&self) -> Vec<Point> {
        self.polygon
            .iter()
            .map(|v| Point::new(v[0], v[1]))
            .collect()
    }
}

fn cell_point(c: [i64; 2]) -> Point {
    Point::new(c[0] as f64, c[1] as f64)
}

impl Scenario {
    /// The same scenario on flat ground: without `[terrain]` and the keys that only mean
    /// something over it (the `[uav]` altitude keys, each member's too, each radar's `height_m`).
    pub fn flat_twin(&self) -> Scenario {
        let mut flat = self.clone();
        flat.terrain = None;
        let u = &mut flat.uav;
        u.min_clearance_m = None;
        u.ceiling_m = None;
        u.climb_angle_deg = None;
        u.altitude_step_m = None;
        u.start_alt_m = None;
        u.target_alt_m = None;
        for r in &mut flat.radars {
            r.height_m = None;
        }
        for m in &mut flat.members {
            m.min_clearance_m = None;
            m.ceiling_m = None;
            m.climb_angle_deg = None;
            m.altitude_step_m = None;
            m.start_alt_m = None;
            m.target_alt_m = None;
        }
        flat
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
        out.extend(self.uav.turn_model_warning());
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
mod fleet_tests;
#[cfg(test)]
mod terrain_tests;
/// Every rule, in the order `validate` checks them.
pub fn rules() -> impl Iterator<Item = &'static Rule> {
    validate::RULES
        .iter()
        .chain(validate_3d::RULES)
        .chain(rules::LATER)
        .chain(validate_fleet::RULES)
}

/// The key reference: one row per key of a scenario file, `(key, allowed, checked by)`, in the
/// order of the checks.
pub fn key_reference() -> Vec<(String, String, String)> {
    rules()
        .map(|r| (r.key.to_string(), r.allowed(), r.checked_by()))
        .collect()
}

impl Scenario {
    /// Checks every value against its allowed range (the rules of [`rules`], in order); `source`
    /// names the file in messages. A fleet's members are checked last, each member's own
    /// scenario (see [`Scenario::member_scenarios`]) by the same rules; the fleet's scenario
    /// itself (its `start`, `target` and `[uav]`, the members' defaults) must be valid too.
    pub fn validate(&self, source: &str) -> crate::error::Result<()> {
        rules::run(self, validate::RULES, source)?;
        rules::run(self, validate_3d::RULES, source)?;
        rules::run(self, rules::LATER, source)?;
        rules::run(self, validate_fleet::RULES, source)
    }
}

#[cfg(test)]
mod tests;
