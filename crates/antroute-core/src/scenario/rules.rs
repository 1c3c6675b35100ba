//! The scenario's rules as one table: every key of a scenario file, what it allows, and the check
//! that refuses anything else (the table's vocabulary and its runner; the tables are in
//! `validate`, `validate_3d` and here, gathered by `scenario::rules`). `Scenario::validate` runs
//! the checks in table order, so the first
//! broken rule is the error; the same table is the key reference (`key_reference`), which the
//! documentation's key tables are checked against (`tests/test_docs_scenario_keys.py`).
//!
//! The 2D rules are in `validate` (their checks of radars, zones, start and target in
//! `validate_places`), those of terrain and altitude in `validate_3d`; the keys whose
//! check lives in another module (margins, obstacle rasters, events) have a rule that calls it,
//! and the keys the Python package reads before the core sees the scenario are listed as such.

use super::Scenario;
use crate::error::{Error, Result};

/// Largest magnitude of any coordinate, in cells: start, target, every cell of the map, radar
/// centres and polygon vertices. Differences of two coordinates then stay below 2^25 and their
/// products (the planar predicates' cross products) below 2^53, so integer inputs are decided
/// exactly in f64.
pub const MAX_COORDINATE: i64 = 10_000_000;
/// Allowed cell size, km (1 m to 1000 km).
pub const CELL_KM_RANGE: (f64, f64) = (1e-3, 1e3);
/// Allowed speed, km/h (walking pace to about Mach 80).
pub const SPEED_KMH_RANGE: (f64, f64) = (1.0, 1e5);
/// Allowed maximum load factor n, g: more than 1 (at n = 1 lift only balances weight and a level
/// turn is impossible) and at most 100.
pub const LOAD_FACTOR_RANGE: (f64, f64) = (1.0, 100.0);
/// Allowed radar radius, cells: from a thousandth of a cell (smaller radii would be below what
/// the geometry resolves, and their square underflows at 1e-162) to the largest coordinate.
pub const RADIUS_RANGE: (f64, f64) = (1e-3, MAX_COORDINATE as f64);
/// Smallest `detection_at_radius`; below it C = P_r radius^4 loses its meaning.
pub const MIN_DETECTION_AT_RADIUS: f64 = 1e-6;
/// Largest magnitude of a heading the user gives, degrees.
pub const MAX_HEADING_DEG: f64 = 360.0;

/// One key of a scenario file (`radar[].center` for the `center` of each `[[radar]]`), what it
/// allows (one line of the key reference), and how it is checked.
pub struct Rule {
    pub key: &'static str,
    allowed: fn() -> String,
    check: Check,
}

/// How a rule is checked.
#[derive(Clone, Copy)]
pub(super) enum Check {
    /// A check of the whole scenario.
    Whole(fn(&Scenario, &str) -> Result<()>),
    /// A check of each item of a list; consecutive rules over the same list run item by item
    /// (every rule on radar 0, then every rule on radar 1), so the first broken item is named.
    Each(Items, fn(&Scenario, usize, &str) -> Result<()>),
    /// Checked with the rule of the key named (or, for `TYPE`, by reading the value's type).
    With(&'static str),
    /// Read by the Python package (`antroute.load_scenario`), which hands the core what it read.
    Loader,
}

/// The lists whose items `Check::Each` rules check.
#[derive(Clone, Copy, PartialEq, Eq)]
pub(super) enum Items {
    Radars,
    Zones,
    Peaks,
    Members,
}

impl Items {
    fn count(self, s: &Scenario) -> usize {
        match self {
            Items::Radars => s.radars.len(),
            Items::Zones => s.no_fly.len(),
            Items::Peaks => s.terrain.as_ref().map_or(0, |t| t.peaks.len()),
            Items::Members => s.members.len(),
        }
    }
}

/// `Check::With(TYPE)`: the value's type is all there is to check (text, a choice of words, a
/// flag), and reading the file checks it.
pub(super) const TYPE: &str = "its type";

impl Rule {
    pub(super) const fn new(key: &'static str, allowed: fn() -> String, check: Check) -> Rule {
        Rule {
            key,
            allowed,
            check,
        }
    }

    /// What the key allows, as the key reference says it.
    pub fn allowed(&self) -> String {
        (self.allowed)()
    }

    /// Which check decides the key: `validate` (the core's rules), the key whose rule checks it
    /// as well, `its type`, or `the Python package`.
    pub fn checked_by(&self) -> String {
        match self.check {
            Check::Whole(_) | Check::Each(..) => "validate".to_string(),
            Check::With(key) => key.to_string(),
            Check::Loader => "the Python package".to_string(),
        }
    }
}

/// Keys checked after the 2D and 3D rules: the obstacle rasters and the events, whose modules
/// check them, and the keys only the Python package reads.
pub(super) static LATER: &[Rule] = &[
    Rule::new(
        "obstacles",
        || format!("at most {} layers", super::MAX_OBSTACLE_LAYERS),
        Check::Whole(|s, source| s.validate_obstacles(source)),
    ),
    Rule::new(
        "obstacles[].raster",
        || "the path of an image, a .npy of booleans, a GeoTIFF or a MovingAI .map".to_string(),
        Check::With("obstacles"),
    ),
    Rule::new(
        "obstacles[].threshold",
        || "images: a grey level from 0 to 255; GeoTIFFs: a value".to_string(),
        Check::With("obstacles"),
    ),
    Rule::new(
        "obstacles[].color",
        || "[r, g, b], each from 0 to 255, instead of threshold".to_string(),
        Check::With("obstacles"),
    ),
    Rule::new(
        "obstacles[].blocked_values",
        || {
            format!(
                "at most {} values, instead of threshold",
                super::MAX_BLOCKED_VALUES
            )
        },
        Check::With("obstacles"),
    ),
    Rule::new(
        "obstacles[].origin",
        || "[x, y] cells of the south-west pixel".to_string(),
        Check::With("obstacles"),
    ),
    Rule::new(
        "obstacles[].cell_km",
        || "the pixels' size, km".to_string(),
        Check::With("obstacles"),
    ),
    Rule::new(
        "obstacles[].name",
        || "any text".to_string(),
        Check::With(TYPE),
    ),
    Rule::new(
        "obstacles[].cells",
        || "JSON only: the blocked cells read from raster, the map's size".to_string(),
        Check::With("obstacles"),
    ),
    Rule::new(
        "event",
        || format!("at most {} events", super::MAX_EVENTS),
        Check::Whole(|s, source| s.validate_events(source)),
    ),
    Rule::new(
        "event[].at_km",
        || {
            format!(
                "from 0 to {} km flown",
                crate::error::num(super::MAX_EVENT_KM)
            )
        },
        Check::With("event"),
    ),
    Rule::new(
        "event[].at_s",
        || {
            format!(
                "from 0 to {} s from the start (of the flight, or a fleet's); exactly one of at_km \
                 and at_s, a fleet's at_s",
                crate::error::num(super::MAX_EVENT_S)
            )
        },
        Check::With("event"),
    ),
    Rule::new(
        "event[].radar",
        || "a pop-up radar, as a [[radar]]; exactly one of radar, remove_radar, no_fly".to_string(),
        Check::With("event"),
    ),
    Rule::new(
        "event[].remove_radar",
        || "the index of a [[radar]] no earlier event removes".to_string(),
        Check::With("event"),
    ),
    Rule::new(
        "event[].no_fly",
        || "a new no-fly zone, as a [[no_fly]]".to_string(),
        Check::With("event"),
    ),
    Rule::new(
        "start_latlon",
        || "[lat, lon] degrees instead of start, with map.geo_origin".to_string(),
        Check::Loader,
    ),
    Rule::new(
        "target_latlon",
        || "[lat, lon] degrees instead of target, with map.geo_origin".to_string(),
        Check::Loader,
    ),
    Rule::new(
        "radar[].center_latlon",
        || "[lat, lon] degrees instead of center, with map.geo_origin".to_string(),
        Check::Loader,
    ),
    Rule::new(
        "radar[].radius_km",
        || "km instead of radius, with center_latlon".to_string(),
        Check::Loader,
    ),
    Rule::new(
        "no_fly[].polygon_latlon",
        || "[[lat, lon], ...] degrees instead of polygon, with map.geo_origin".to_string(),
        Check::Loader,
    ),
    Rule::new(
        "no_fly[].file",
        || "a GIS layer of polygons instead of polygon".to_string(),
        Check::Loader,
    ),
    Rule::new(
        "radar[].file",
        || "a GIS layer of points instead of center".to_string(),
        Check::Loader,
    ),
    Rule::new(
        "no_fly[].layer",
        || "with file: the layer to read".to_string(),
        Check::Loader,
    ),
    Rule::new(
        "radar[].layer",
        || "with file: the layer to read".to_string(),
        Check::Loader,
    ),
    Rule::new(
        "no_fly[].where",
        || "with file: an OGR SQL attribute filter".to_string(),
        Check::Loader,
    ),
    Rule::new(
        "radar[].where",
        || "with file: an OGR SQL attribute filter".to_string(),
        Check::Loader,
    ),
    Rule::new(
        "no_fly[].name_field",
        || "with file: the attribute naming each zone".to_string(),
        Check::Loader,
    ),
    Rule::new(
        "radar[].name_field",
        || "with file: the attribute naming each radar".to_string(),
        Check::Loader,
    ),
    Rule::new(
        "radar[].radius_field",
        || "with file (needed): the attribute giving the radius in km".to_string(),
        Check::Loader,
    ),
    Rule::new(
        "radar[].height_field",
        || "with file: the attribute giving height_m".to_string(),
        Check::Loader,
    ),
];

/// Runs `rules` in order: the first broken rule is the error.
pub(super) fn run(s: &Scenario, rules: &[Rule], source: &str) -> Result<()> {
    let mut k = 0;
    while k < rules.len() {
        match rules[k].check {
            Check::Whole(check) => check(s, source)?,
            Check::Each(items, _) => {
                // the run of rules over the same list, item by item
                let run: Vec<_> = rules[k..]
                    .iter()
                    .map_while(|r| match r.check {
                        Check::Each(i, check) if i == items => Some(check),
                        _ => None,
                    })
                    .collect();
                for i in 0..items.count(s) {
                    for check in &run {
                        check(s, i, source)?;
                    }
                }
                k += run.len() - 1;
            }
            Check::With(_) | Check::Loader => {}
        }
        k += 1;
    }
    Ok(())
}

/// `from lo to hi unit`, as the range messages say it.
pub(super) fn range_text((lo, hi): (f64, f64), unit: &str) -> String {
    format!(
        "from {} to {} {unit}",
        crate::error::num(lo),
        crate::error::num(hi)
    )
}

/// A coordinate within [-MAX_COORDINATE, MAX_COORDINATE] (false for NaN).
pub(super) fn coordinate(v: f64) -> bool {
    v.abs() <= MAX_COORDINATE as f64
}

/// An error of the scenario's `field`.
pub(super) fn refuse(source: &str, field: &str, message: String) -> Result<()> {
    Err(Error::scenario(source, field, message))
}

/// A value `v` of `field` within `[lo, hi]`, or the error saying so in `unit`.
pub(super) fn within(
    source: &str,
    field: &str,
    v: f64,
    (lo, hi): (f64, f64),
    unit: &str,
) -> Result<()> {
    if (lo..=hi).contains(&v) {
        Ok(())
    } else {
        refuse(
            source,
            field,
            format!(
                "must be from {} to {} {unit}, got {}",
                crate::error::num(lo),
                crate::error::num(hi),
                crate::error::num(v)
            ),
        )
    }
}

/// A positive finite number, then within its range, saying which bound is broken.
pub(super) fn in_range(
    source: &str,
    field: &str,
    v: f64,
    what: &str,
    range: (f64, f64),
    unit: &str,
) -> Result<()> {
    if !(v.is_finite() && v > 0.0) {
        refuse(
            source,
            field,
            format!(
                "must be a positive finite {what}, got {}",
                crate::error::num(v)
            ),
        )
    } else if !(range.0..=range.1).contains(&v) {
        refuse(
            source,
            field,
            format!(
                "must be {}, got {}",
                range_text(range, unit),
                crate::error::num(v)
            ),
        )
    } else {
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::super::rules;
    use super::*;

    #[test]
    fn every_key_has_one_rule_and_says_what_it_allows() {
        let keys: Vec<&str> = rules().map(|r| r.key).collect();
        let mut unique = keys.clone();
        unique.sort_unstable();
        unique.dedup();
        assert_eq!(unique.len(), keys.len(), "a key with two rules: {keys:?}");
        for r in rules() {
            assert!(!r.allowed().is_empty(), "{} says nothing", r.key);
            // a rule checked with another key's names a key of the table
            if let Check::With(other) = r.check
                && other != TYPE
            {
                assert!(keys.contains(&other), "{} is checked with {other}", r.key);
            }
        }
    }

    /// The keys a scenario's JSON definition holds, as paths (`radar[].center`).
    fn json_keys(v: &serde_json::Value, prefix: &str, out: &mut Vec<String>) {
        let serde_json::Value::Object(map) = v else {
            return;
        };
        for (k, v) in map {
            let key = if prefix.is_empty() {
                k.clone()
            } else {
                format!("{prefix}.{k}")
            };
            out.push(key.clone());
            match v {
                // a list of tables: each item's keys
                serde_json::Value::Array(items) if items.iter().all(|i| i.is_object()) => {
                    for item in items {
                        json_keys(item, &format!("{key}[]"), out);
                    }
                }
                // a table: [map], [uav], [threat], [terrain]
                serde_json::Value::Object(_) if prefix.is_empty() => json_keys(v, &key, out),
                _ => {}
            }
        }
    }

    #[test]
    fn the_table_has_a_rule_for_every_key_the_core_reads_and_no_other() {
        // every optional key given; read, not validated (the values need only be read)
        let text = r#"
            name = "all"
            description = "every key"
            notes = ["a"]
            start = [0, 0]
            target = [5, 0]
            [map]
            cells = [12, 12]
            cell_km = 1.0
            origin = [-6, -6]
            geo_origin = [10.0, 10.0]
            cruise_alt_m = 200
            alt_reference = "amsl"
            [uav]
            speed_kmh = 600
            max_load_factor = 4
            max_bank_deg = 30
            turn_model = "level"
            turn_limit_deg = 30
            headings = 16
            start_heading_deg = 0
            start_heading_range_deg = [0, 90]
            min_clearance_m = 50
            ceiling_m = 2000
            climb_angle_deg = 10
            altitude_step_m = 50
            start_alt_m = 100
            target_alt_m = 100
            [threat]
            combine = "union"
            detection_at_radius = 0.1
            margin_km = 0.1
            mode = "risk"
            scan_s = 10
            max_length_km = 100
            max_length_factor = 1.5
            max_detection = 0.5
            [[radar]]
            center = [2, 4]
            radius = 1
            name = "r"
            height_m = 10
            margin_km = 0.2
            scan_s = 5
            [[no_fly]]
            polygon = [[2, -4], [3, -4], [3, -3]]
            name = "z"
            margin_km = 0.1
            [[obstacles]]
            raster = "o.png"
            threshold = 100
            color = [0, 0, 0]
            blocked_values = [1]
            origin = [-6, -6]
            cell_km = 1.0
            name = "o"
            [terrain]
            dem = "d.tif"
            dem_origin = [-6, -6]
            dem_cell_km = 1.0
            base_m = 10
            fill_nodata = true
            [[terrain.peak]]
            center = [0, 3]
            height_m = 100
            spread = [1, 1]
            [[event]]
            at_km = 1
            at_s = 1
            radar = { center = [1, 1], radius = 1 }
            remove_radar = 0
            no_fly = { polygon = [[1, 1], [2, 1], [2, 2]] }
            [fleet]
            separation_km = 1
            arrival_window_s = 10
            objective = "max"
            min_speed_kmh = 300
            [[member]]
            name = "m"
            start = [0, 1]
            target = [5, 1]
            departure_s = 5
            speed_kmh = 600
            max_load_factor = 4
            max_bank_deg = 30
            turn_model = "level"
            turn_limit_deg = 30
            headings = 16
            start_heading_deg = 0
            start_heading_range_deg = [0, 90]
            min_clearance_m = 50
            ceiling_m = 2000
            climb_angle_deg = 10
            altitude_step_m = 50
            start_alt_m = 100
            target_alt_m = 100
        "#;
        let mut s: Scenario = toml::from_str(text).unwrap();
        let t = s.terrain.as_mut().unwrap();
        t.heights_m = Some(super::super::Heights::new(12, 12, vec![0.0; 144]).unwrap());
        s.obstacles[0].cells = Some(super::super::Bitmap::from_fn(12, 12, |_, _| false).unwrap());
        let mut read = Vec::new();
        json_keys(&serde_json::to_value(&s).unwrap(), "", &mut read);
        // the tables themselves are no keys of the reference, their keys are
        read.retain(|k| !["map", "uav", "threat"].contains(&k.as_str()));
        read.sort();
        let mut known: Vec<String> = rules()
            .filter(|r| !matches!(r.check, Check::Loader))
            .map(|r| r.key.to_string())
            .collect();
        known.sort();
        assert_eq!(known, read);
    }
}
