//! The allowed range of every key of 3D planning, as rules of the table (`rules`): `[terrain]`,
//! the `[uav]` altitude keys and the radars' antenna heights, refused without `[terrain]` rather
//! than silently ignored; and the check, before planning, that a DEM's heights were read.

use super::rules::{CELL_KM_RANGE, MAX_COORDINATE, RADIUS_RANGE};
use super::rules::{Check, Items, Rule, coordinate, range_text, refuse as err, within};
use super::{HEIGHT_RANGE_M, MAX_DEM_POINTS, Scenario, TerrainSpec};
use crate::error::{Error, Result, num, pair};

/// Allowed `uav.min_clearance_m`, m above the ground.
pub const MIN_CLEARANCE_RANGE_M: (f64, f64) = (0.0, 10_000.0);
/// Allowed altitudes (`uav.ceiling_m`, `start_alt_m`, `target_alt_m`), m above mean sea level.
pub const ALTITUDE_RANGE_M: (f64, f64) = (-500.0, 30_000.0);
/// Allowed `uav.climb_angle_deg`: more than 0 and at most 60 degrees.
pub const CLIMB_ANGLE_RANGE_DEG: (f64, f64) = (0.0, 60.0);
/// Allowed `uav.altitude_step_m`, m.
pub const ALTITUDE_STEP_RANGE_M: (f64, f64) = (1.0, 5000.0);
/// Allowed `[[radar]] height_m`, m above the ground.
pub const RADAR_HEIGHT_RANGE_M: (f64, f64) = (0.0, 1000.0);
/// Allowed `[[terrain.peak]] height_m`: more than 0 and at most 9000 m.
pub const PEAK_HEIGHT_RANGE_M: (f64, f64) = (0.0, 9000.0);
/// Most peaks in `[terrain]`.
pub const MAX_PEAKS: usize = 10_000;
/// Longest `terrain.dem` path, characters.
const MAX_DEM_PATH_CHARS: usize = 4096;

/// The 3D rules, in the order they are checked, after the 2D rules: the terrain first (the
/// altitude rules use its lowest ground). Every rule but the first passes without `[terrain]`.
pub(super) static RULES: &[Rule] = &[
    Rule::new(
        "terrain",
        || {
            "the ground under the map (3D planning); without it no [uav] altitude key and no \
             radar height_m"
                .to_string()
        },
        Check::Whole(keys_need_terrain),
    ),
    Rule::new(
        "terrain.peak",
        || format!("at most {MAX_PEAKS} peaks"),
        Check::Whole(peak_count),
    ),
    Rule::new(
        "terrain.peak[].center",
        || format!("[x, y] cells from -{MAX_COORDINATE} to {MAX_COORDINATE}"),
        Check::Each(Items::Peaks, peak_center),
    ),
    Rule::new(
        "terrain.peak[].height_m",
        || {
            let (lo, hi) = PEAK_HEIGHT_RANGE_M;
            format!("more than {} and at most {} m", num(lo), num(hi))
        },
        Check::Each(Items::Peaks, peak_height),
    ),
    Rule::new(
        "terrain.peak[].spread",
        || {
            let (lo, hi) = RADIUS_RANGE;
            format!(
                "[xs, ys]: two numbers of cells from {} to {}",
                num(lo),
                num(hi)
            )
        },
        Check::Each(Items::Peaks, peak_spread),
    ),
    Rule::new(
        "terrain.base_m",
        || range_text(HEIGHT_RANGE_M, "m"),
        Check::Whole(|s, source| match terrain(s) {
            Some(t) => within(source, "terrain.base_m", t.base_m, HEIGHT_RANGE_M, "m"),
            None => Ok(()),
        }),
    ),
    Rule::new(
        "terrain.dem",
        || {
            format!(
                "the path of an elevation file (or sample:<file>) of 1 to {MAX_DEM_PATH_CHARS} \
                 characters; a map of at most {MAX_DEM_POINTS} grid points"
            )
        },
        Check::Whole(dem),
    ),
    Rule::new(
        "terrain.dem_origin",
        || format!("[x, y] cells from -{MAX_COORDINATE} to {MAX_COORDINATE}, with dem"),
        Check::Whole(dem_origin),
    ),
    Rule::new(
        "terrain.dem_cell_km",
        || format!("{}, with dem", range_text(CELL_KM_RANGE, "km")),
        Check::Whole(|s, source| match terrain(s).and_then(|t| t.dem_cell_km) {
            Some(km) => within(source, "terrain.dem_cell_km", km, CELL_KM_RANGE, "km"),
            None => Ok(()),
        }),
    ),
    Rule::new(
        "terrain.fill_nodata",
        || "true or false, with dem".to_string(),
        Check::With("terrain.dem"),
    ),
    Rule::new(
        "terrain.heights_m",
        || {
            format!(
                "JSON only: the DEM's heights at the map's grid points, each {}",
                range_text(HEIGHT_RANGE_M, "m")
            )
        },
        Check::Whole(heights),
    ),
    Rule::new(
        "uav.min_clearance_m",
        || range_text(MIN_CLEARANCE_RANGE_M, "m"),
        Check::Whole(|s, source| match (terrain(s), s.uav.min_clearance_m) {
            (Some(_), Some(v)) => {
                within(source, "uav.min_clearance_m", v, MIN_CLEARANCE_RANGE_M, "m")
            }
            _ => Ok(()),
        }),
    ),
    Rule::new(
        "uav.ceiling_m",
        || {
            format!(
                "{}, at least the lowest ground plus min_clearance_m",
                range_text(ALTITUDE_RANGE_M, "m above mean sea level")
            )
        },
        Check::Whole(ceiling),
    ),
    Rule::new(
        "uav.climb_angle_deg",
        || {
            let (lo, hi) = CLIMB_ANGLE_RANGE_DEG;
            format!("in ({}, {}] degrees", num(lo), num(hi))
        },
        Check::Whole(climb_angle),
    ),
    Rule::new(
        "uav.altitude_step_m",
        || range_text(ALTITUDE_STEP_RANGE_M, "m"),
        Check::Whole(|s, source| match (terrain(s), s.uav.altitude_step_m) {
            (Some(_), Some(v)) => {
                within(source, "uav.altitude_step_m", v, ALTITUDE_STEP_RANGE_M, "m")
            }
            _ => Ok(()),
        }),
    ),
    Rule::new(
        "uav.start_alt_m",
        altitude_text,
        Check::Whole(|s, source| altitude(s, "uav.start_alt_m", s.uav.start_alt_m, source)),
    ),
    Rule::new(
        "uav.target_alt_m",
        altitude_text,
        Check::Whole(|s, source| altitude(s, "uav.target_alt_m", s.uav.target_alt_m, source)),
    ),
    Rule::new(
        "radar[].height_m",
        || range_text(RADAR_HEIGHT_RANGE_M, "m above the ground"),
        Check::Each(Items::Radars, radar_height),
    ),
];

fn altitude_text() -> String {
    format!(
        "{}, not above ceiling_m",
        range_text(ALTITUDE_RANGE_M, "m above mean sea level")
    )
}

/// The terrain, which every 3D rule but the first needs.
fn terrain(s: &Scenario) -> Option<&TerrainSpec> {
    s.terrain.as_ref()
}

/// Without `[terrain]`, the keys that take effect only over it are refused, not ignored.
fn keys_need_terrain(s: &Scenario, source: &str) -> Result<()> {
    if s.terrain.is_some() {
        return Ok(());
    }
    let u = &s.uav;
    let uav_keys = [
        ("uav.min_clearance_m", u.min_clearance_m),
        ("uav.ceiling_m", u.ceiling_m),
        ("uav.climb_angle_deg", u.climb_angle_deg),
        ("uav.altitude_step_m", u.altitude_step_m),
        ("uav.start_alt_m", u.start_alt_m),
        ("uav.target_alt_m", u.target_alt_m),
    ];
    let radar = s.radars.iter().position(|r| r.height_m.is_some());
    let given = uav_keys
        .iter()
        .find(|(_, v)| v.is_some())
        .map(|(field, _)| field.to_string())
        .or(radar.map(|i| format!("radar[{i}].height_m")));
    match given {
        Some(field) => err(
            source,
            &field,
            "takes effect only over terrain (3D planning); add a [terrain] table (an empty one \
             is flat ground at 0 m) or remove the key"
                .to_string(),
        ),
        None => Ok(()),
    }
}

fn peak_count(s: &Scenario, source: &str) -> Result<()> {
    match terrain(s) {
        Some(t) if t.peaks.len() > MAX_PEAKS => Err(Error::limit(
            source,
            "terrain.peak",
            format!(
                "at most {MAX_PEAKS} peaks are supported, got {}",
                t.peaks.len()
            ),
        )),
        _ => Ok(()),
    }
}

fn peak_center(s: &Scenario, i: usize, source: &str) -> Result<()> {
    let (c, max) = (terrain(s).unwrap().peaks[i].center, MAX_COORDINATE);
    if !(coordinate(c[0]) && coordinate(c[1])) {
        return err(
            source,
            &format!("terrain.peak[{i}].center"),
            format!(
                "must be cell coordinates from -{max} to {max}, got {}",
                pair(c)
            ),
        );
    }
    Ok(())
}

fn peak_height(s: &Scenario, i: usize, source: &str) -> Result<()> {
    let h = terrain(s).unwrap().peaks[i].height_m;
    let (lo, hi) = PEAK_HEIGHT_RANGE_M;
    if !(h > lo && h <= hi) {
        return err(
            source,
            &format!("terrain.peak[{i}].height_m"),
            format!(
                "must be more than {} and at most {} m, got {}",
                num(lo),
                num(hi),
                num(h)
            ),
        );
    }
    Ok(())
}

fn peak_spread(s: &Scenario, i: usize, source: &str) -> Result<()> {
    let spread = terrain(s).unwrap().peaks[i].spread;
    let (lo, hi) = RADIUS_RANGE;
    if !spread.iter().all(|&v| (lo..=hi).contains(&v)) {
        return err(
            source,
            &format!("terrain.peak[{i}].spread"),
            format!(
                "must be two numbers of cells from {} to {}, got {}",
                num(lo),
                num(hi),
                pair(spread)
            ),
        );
    }
    Ok(())
}

/// The DEM's path and the map's size under it; without a DEM, none of the keys about one.
fn dem(s: &Scenario, source: &str) -> Result<()> {
    let Some(t) = terrain(s) else {
        return Ok(());
    };
    let points = u64::from(s.map.cells[0]) * u64::from(s.map.cells[1]);
    match &t.dem {
        Some(dem) => {
            if dem.trim().is_empty() || dem.chars().count() > MAX_DEM_PATH_CHARS {
                return err(
                    source,
                    "terrain.dem",
                    format!(
                        "must be the path of an elevation file (or sample:<file>) of 1 to \
                         {MAX_DEM_PATH_CHARS} characters"
                    ),
                );
            }
            if points > MAX_DEM_POINTS as u64 {
                return Err(Error::limit(
                    source,
                    "terrain.dem",
                    format!(
                        "a map with a DEM has at most {MAX_DEM_POINTS} grid points (2048 x \
                         2048), this one has {points} ({} x {})",
                        s.map.cells[0], s.map.cells[1]
                    ),
                ));
            }
        }
        None => {
            let placed = [
                ("terrain.dem_origin", t.dem_origin.is_some()),
                ("terrain.dem_cell_km", t.dem_cell_km.is_some()),
                ("terrain.fill_nodata", t.fill_nodata),
                ("terrain.heights_m", t.heights_m.is_some()),
            ];
            if let Some((field, _)) = placed.iter().find(|(_, given)| *given) {
                return err(
                    source,
                    field,
                    "is about a DEM, and terrain.dem is not given: add it or remove the key"
                        .to_string(),
                );
            }
        }
    }
    Ok(())
}

fn dem_origin(s: &Scenario, source: &str) -> Result<()> {
    let max = MAX_COORDINATE;
    match terrain(s).and_then(|t| t.dem_origin) {
        Some(o) if !(coordinate(o[0]) && coordinate(o[1])) => err(
            source,
            "terrain.dem_origin",
            format!(
                "must be cell coordinates from -{max} to {max}, got {}",
                pair(o)
            ),
        ),
        _ => Ok(()),
    }
}

/// The DEM's heights: one per grid point of the map, each in range.
fn heights(s: &Scenario, source: &str) -> Result<()> {
    let Some(h) = terrain(s).and_then(|t| t.heights_m.as_ref()) else {
        return Ok(());
    };
    let [cols, rows] = s.map.cells.map(|c| c as usize);
    if (h.cols(), h.rows()) != (cols, rows) {
        return err(
            source,
            "terrain.heights_m",
            format!(
                "must be {rows} rows of {cols} heights (the map's grid points, row 0 at the \
                 south edge), got {} rows of {}",
                h.rows(),
                h.cols()
            ),
        );
    }
    let (lo, hi) = HEIGHT_RANGE_M;
    let bad = |v: &f32| !(lo..=hi).contains(&f64::from(*v));
    if let Some(k) = h.values().iter().position(bad) {
        let count = h.values().iter().filter(|v| bad(v)).count();
        let o = s.map.origin();
        return err(
            source,
            "terrain.heights_m",
            format!(
                "heights must lie from {} to {} m; {count} grid point{} outside, the first {} m \
                 at cell [{}, {}]",
                num(lo),
                num(hi),
                if count == 1 { " is" } else { "s are" },
                num(f64::from(h.values()[k])),
                o[0] + (k % cols) as i64,
                o[1] + (k / cols) as i64
            ),
        );
    }
    Ok(())
}

/// The lowest ground of the map, m: `base_m` plus the DEM's lowest height (peaks only raise it).
fn lowest_ground(t: &TerrainSpec) -> f64 {
    t.base_m
        + t.heights_m
            .as_ref()
            .map_or(0.0, |h| f64::from(h.min_max().0))
}

fn ceiling(s: &Scenario, source: &str) -> Result<()> {
    let u = &s.uav;
    let (Some(t), Some(v)) = (terrain(s), u.ceiling_m) else {
        return Ok(());
    };
    within(
        source,
        "uav.ceiling_m",
        v,
        ALTITUDE_RANGE_M,
        "m above mean sea level",
    )?;
    // peaks only raise the ground, so below this no altitude is allowed anywhere
    let lowest_ground = lowest_ground(t);
    if v < lowest_ground + u.min_clearance_m() {
        return err(
            source,
            "uav.ceiling_m",
            format!(
                "{} m leaves no room to fly: the lowest ground is {} m and min_clearance_m is \
                 {} m",
                num(v),
                num(lowest_ground),
                num(u.min_clearance_m())
            ),
        );
    }
    Ok(())
}

fn climb_angle(s: &Scenario, source: &str) -> Result<()> {
    let (Some(_), Some(v)) = (terrain(s), s.uav.climb_angle_deg) else {
        return Ok(());
    };
    let (lo, hi) = CLIMB_ANGLE_RANGE_DEG;
    if !(v > lo && v <= hi) {
        return err(
            source,
            "uav.climb_angle_deg",
            format!(
                "must be in ({}, {}] degrees, got {}",
                num(lo),
                num(hi),
                num(v)
            ),
        );
    }
    Ok(())
}

/// The start's or the target's altitude: in range and not above the ceiling.
fn altitude(s: &Scenario, field: &str, alt: Option<f64>, source: &str) -> Result<()> {
    let (Some(_), Some(v)) = (terrain(s), alt) else {
        return Ok(());
    };
    within(source, field, v, ALTITUDE_RANGE_M, "m above mean sea level")?;
    if let Some(c) = s.uav.ceiling_m
        && v > c
    {
        return err(
            source,
            field,
            format!("{} m is above uav.ceiling_m = {} m", num(v), num(c)),
        );
    }
    Ok(())
}

fn radar_height(s: &Scenario, i: usize, source: &str) -> Result<()> {
    match (terrain(s), s.radars[i].height_m) {
        (Some(_), Some(v)) => within(
            source,
            &format!("radar[{i}].height_m"),
            v,
            RADAR_HEIGHT_RANGE_M,
            "m above the ground",
        ),
        _ => Ok(()),
    }
}

impl Scenario {
    /// Refuses a scenario whose `terrain.dem` was not read into `terrain.heights_m`: the core
    /// reads no rasters, the Python package does (`antroute.load_scenario`). Planning calls it.
    pub fn check_terrain_loaded(&self, source: &str) -> Result<()> {
        match &self.terrain {
            Some(t) if t.heights_m.is_none() && t.dem.is_some() => Err(Error::scenario(
                source,
                "terrain.dem",
                format!(
                    "{:?} is read by the Python package (antroute.load_scenario), not by the \
                     core alone: load the scenario there, or attach its heights \
                     (Scenario.with_terrain_heights in Python, set_terrain_heights in Rust)",
                    t.dem.as_deref().unwrap_or_default()
                ),
            )),
            _ => Ok(()),
        }
    }
}
