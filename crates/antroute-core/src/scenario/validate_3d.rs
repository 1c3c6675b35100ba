//! The allowed range of every key of 3D planning: `[terrain]`, the `[uav]` altitude keys and the
//! radars' antenna heights, refused without `[terrain]` rather than silently ignored; and the
//! check, before planning, that a DEM's heights were read.

use super::validate::{CELL_KM_RANGE, MAX_COORDINATE, RADIUS_RANGE};
use super::{HEIGHT_RANGE_M, MAX_DEM_POINTS, Scenario};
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

impl Scenario {
    /// The keys of 3D planning: `[terrain]`, the `[uav]` altitude keys and the radars' antenna
    /// heights, which are refused without `[terrain]` rather than silently ignored.
    pub(super) fn validate_terrain(&self, source: &str) -> Result<()> {
        let err = |field: &str, msg: String| Err(Error::scenario(source, field, msg));
        let within = |field: &str, v: f64, (lo, hi): (f64, f64), unit: &str| {
            if (lo..=hi).contains(&v) {
                Ok(())
            } else {
                err(
                    field,
                    format!(
                        "must be from {} to {} {unit}, got {}",
                        num(lo),
                        num(hi),
                        num(v)
                    ),
                )
            }
        };
        let u = &self.uav;
        let uav_keys = [
            ("uav.min_clearance_m", u.min_clearance_m),
            ("uav.ceiling_m", u.ceiling_m),
            ("uav.climb_angle_deg", u.climb_angle_deg),
            ("uav.altitude_step_m", u.altitude_step_m),
            ("uav.start_alt_m", u.start_alt_m),
            ("uav.target_alt_m", u.target_alt_m),
        ];
        let Some(t) = &self.terrain else {
            let radar = self.radars.iter().position(|r| r.height_m.is_some());
            let given = uav_keys
                .iter()
                .find(|(_, v)| v.is_some())
                .map(|(field, _)| field.to_string())
                .or(radar.map(|i| format!("radar[{i}].height_m")));
            return match given {
                Some(field) => err(
                    &field,
                    "takes effect only over terrain (3D planning); add a [terrain] table (an \
                     empty one is flat ground at 0 m) or remove the key"
                        .to_string(),
                ),
                None => Ok(()),
            };
        };

        // the terrain first: the altitude checks below use its lowest ground
        if t.peaks.len() > MAX_PEAKS {
            return Err(Error::limit(
                source,
                "terrain.peak",
                format!(
                    "at most {MAX_PEAKS} peaks are supported, got {}",
                    t.peaks.len()
                ),
            ));
        }
        let max = MAX_COORDINATE;
        let coordinate = |v: f64| v.abs() <= max as f64; // false for NaN
        for (i, p) in t.peaks.iter().enumerate() {
            if !(coordinate(p.center[0]) && coordinate(p.center[1])) {
                return err(
                    &format!("terrain.peak[{i}].center"),
                    format!(
                        "must be cell coordinates from -{max} to {max}, got {}",
                        pair(p.center)
                    ),
                );
            }
            let (lo, hi) = PEAK_HEIGHT_RANGE_M;
            if !(p.height_m > lo && p.height_m <= hi) {
                return err(
                    &format!("terrain.peak[{i}].height_m"),
                    format!(
                        "must be more than {} and at most {} m, got {}",
                        num(lo),
                        num(hi),
                        num(p.height_m)
                    ),
                );
            }
            let (lo, hi) = RADIUS_RANGE;
            if !p.spread.iter().all(|&v| (lo..=hi).contains(&v)) {
                return err(
                    &format!("terrain.peak[{i}].spread"),
                    format!(
                        "must be two numbers of cells from {} to {}, got {}",
                        num(lo),
                        num(hi),
                        pair(p.spread)
                    ),
                );
            }
        }
        within("terrain.base_m", t.base_m, HEIGHT_RANGE_M, "m")?;
        let points = u64::from(self.map.cells[0]) * u64::from(self.map.cells[1]);
        match &t.dem {
            Some(dem) => {
                if dem.trim().is_empty() || dem.chars().count() > MAX_DEM_PATH_CHARS {
                    return err(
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
                            self.map.cells[0], self.map.cells[1]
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
                        field,
                        "is about a DEM, and terrain.dem is not given: add it or remove the key"
                            .to_string(),
                    );
                }
            }
        }
        if let Some(o) = t.dem_origin
            && !(coordinate(o[0]) && coordinate(o[1]))
        {
            return err(
                "terrain.dem_origin",
                format!(
                    "must be cell coordinates from -{max} to {max}, got {}",
                    pair(o)
                ),
            );
        }
        if let Some(km) = t.dem_cell_km {
            within("terrain.dem_cell_km", km, CELL_KM_RANGE, "km")?;
        }
        let mut lowest_ground = t.base_m;
        if let Some(h) = &t.heights_m {
            let [cols, rows] = self.map.cells.map(|c| c as usize);
            if (h.cols(), h.rows()) != (cols, rows) {
                return err(
                    "terrain.heights_m",
                    format!(
                        "must be {rows} rows of {cols} heights (the map's grid points, row 0 at \
                         the south edge), got {} rows of {}",
                        h.rows(),
                        h.cols()
                    ),
                );
            }
            let (lo, hi) = HEIGHT_RANGE_M;
            let bad = |v: &f32| !(lo..=hi).contains(&f64::from(*v));
            if let Some(k) = h.values().iter().position(bad) {
                let count = h.values().iter().filter(|v| bad(v)).count();
                let o = self.map.origin();
                return err(
                    "terrain.heights_m",
                    format!(
                        "heights must lie from {} to {} m; {count} grid point{} outside, the \
                         first {} m at cell [{}, {}]",
                        num(lo),
                        num(hi),
                        if count == 1 { " is" } else { "s are" },
                        num(f64::from(h.values()[k])),
                        o[0] + (k % cols) as i64,
                        o[1] + (k / cols) as i64
                    ),
                );
            }
            lowest_ground += f64::from(h.min_max().0);
        }

        if let Some(v) = u.min_clearance_m {
            within("uav.min_clearance_m", v, MIN_CLEARANCE_RANGE_M, "m")?;
        }
        if let Some(v) = u.ceiling_m {
            within(
                "uav.ceiling_m",
                v,
                ALTITUDE_RANGE_M,
                "m above mean sea level",
            )?;
            // peaks only raise the ground, so below this no altitude is allowed anywhere
            if v < lowest_ground + u.min_clearance_m() {
                return err(
                    "uav.ceiling_m",
                    format!(
                        "{} m leaves no room to fly: the lowest ground is {} m and \
                         min_clearance_m is {} m",
                        num(v),
                        num(lowest_ground),
                        num(u.min_clearance_m())
                    ),
                );
            }
        }
        if let Some(v) = u.climb_angle_deg {
            let (lo, hi) = CLIMB_ANGLE_RANGE_DEG;
            if !(v > lo && v <= hi) {
                return err(
                    "uav.climb_angle_deg",
                    format!(
                        "must be in ({}, {}] degrees, got {}",
                        num(lo),
                        num(hi),
                        num(v)
                    ),
                );
            }
        }
        if let Some(v) = u.altitude_step_m {
            within("uav.altitude_step_m", v, ALTITUDE_STEP_RANGE_M, "m")?;
        }
        for (field, alt) in [
            ("uav.start_alt_m", u.start_alt_m),
            ("uav.target_alt_m", u.target_alt_m),
        ] {
            let Some(v) = alt else { continue };
            within(field, v, ALTITUDE_RANGE_M, "m above mean sea level")?;
            if let Some(c) = u.ceiling_m
                && v > c
            {
                return err(
                    field,
                    format!("{} m is above uav.ceiling_m = {} m", num(v), num(c)),
                );
            }
        }
        for (i, r) in self.radars.iter().enumerate() {
            if let Some(v) = r.height_m {
                within(
                    &format!("radar[{i}].height_m"),
                    v,
                    RADAR_HEIGHT_RANGE_M,
                    "m above the ground",
                )?;
            }
        }
        Ok(())
    }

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
