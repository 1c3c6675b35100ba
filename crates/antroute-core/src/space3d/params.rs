//! The 3D problem's inputs beside the scenario: the UAV's altitude limits, the objective's two
//! weights, the ground and each radar's antenna height, with their defaults and their checks.

use crate::error::{Error, Result, num};
use crate::geom::Point;
use crate::scenario::{RadarSpec, Scenario};
use crate::terrain::{GridFrame, Peak, Terrain};
use serde::{Deserialize, Serialize};

/// Default of `min_clearance_m`: height above ground at every point of the route, m.
pub const DEFAULT_MIN_CLEARANCE_M: f64 = 100.0;
/// Default of `climb_angle_deg`: steepest climb or descent, degrees from level.
pub const DEFAULT_CLIMB_ANGLE_DEG: f64 = 10.0;
/// Default of `altitude_step_m`: the spacing of the altitude layers, m.
pub const DEFAULT_ALTITUDE_STEP_M: f64 = 50.0;
/// Default antenna height above its ground, m.
pub const DEFAULT_RADAR_HEIGHT_M: f64 = 10.0;
/// Steepest climb or descent accepted, degrees.
pub const MAX_CLIMB_ANGLE_DEG: f64 = 60.0;

/// The UAV's altitude limits and the objective's weights (docs/guide/terrain.md).
///
/// The objective of a route is the sum over its moves of
/// `km x (1 + altitude_weight x mean height above ground in m + exposure_weight x mean masked
/// detection probability)` (`cost::move_cost`): with both weights 0, its 3D length in km.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Params3d {
    /// Height above ground at every point of the route, m.
    pub min_clearance_m: f64,
    /// Highest altitude above sea level, m; `None`: the lowest layer at or above the highest
    /// ground plus `min_clearance_m` (the lowest altitude clear of all terrain, so one layer
    /// over flat ground), see `Layers::of`.
    pub ceiling_m: Option<f64>,
    /// Steepest climb or descent, degrees from level.
    pub climb_angle_deg: f64,
    /// Spacing of the altitude layers, m.
    pub altitude_step_m: f64,
    /// Altitude at the start, m AMSL, on a layer; `None`: the lowest allowed there.
    pub start_alt_m: Option<f64>,
    /// Altitude at the target, m AMSL, on a layer; `None`: the lowest allowed there.
    pub target_alt_m: Option<f64>,
    /// Cost per km flown per metre of mean height above ground (the paper's "the higher, the
    /// greater the cost"); 0.001 makes 100 m above ground cost 10 % more per km.
    pub altitude_weight: f64,
    /// Cost per km flown per unit of mean masked detection probability (the threat degree).
    pub exposure_weight: f64,
}

impl Default for Params3d {
    fn default() -> Self {
        Params3d {
            min_clearance_m: DEFAULT_MIN_CLEARANCE_M,
            ceiling_m: None,
            climb_angle_deg: DEFAULT_CLIMB_ANGLE_DEG,
            altitude_step_m: DEFAULT_ALTITUDE_STEP_M,
            start_alt_m: None,
            target_alt_m: None,
            altitude_weight: 0.0,
            exposure_weight: 0.0,
        }
    }
}

/// One field's check: finite and within `lo..=hi`.
fn within(source: &str, field: &str, v: f64, lo: f64, hi: f64, unit: &str) -> Result<()> {
    if v.is_finite() && (lo..=hi).contains(&v) {
        return Ok(());
    }
    Err(Error::scenario(
        source,
        field,
        format!(
            "must be a number from {} to {} {unit}, got {}",
            num(lo),
            num(hi),
            num(v)
        ),
    ))
}

impl Params3d {
    /// Refuses a value out of its range, naming `source`, the field and what is allowed.
    pub fn validate(&self, source: &str) -> Result<()> {
        within(
            source,
            "uav.min_clearance_m",
            self.min_clearance_m,
            0.0,
            10_000.0,
            "m",
        )?;
        within(
            source,
            "uav.climb_angle_deg",
            self.climb_angle_deg,
            0.0,
            MAX_CLIMB_ANGLE_DEG,
            "degrees",
        )?;
        within(
            source,
            "uav.altitude_step_m",
            self.altitude_step_m,
            1.0,
            10_000.0,
            "m",
        )?;
        for (field, v) in [
            ("uav.ceiling_m", self.ceiling_m),
            ("uav.start_alt_m", self.start_alt_m),
            ("uav.target_alt_m", self.target_alt_m),
        ] {
            if let Some(v) = v {
                within(source, field, v, -500.0, 30_000.0, "m above sea level")?;
            }
        }
        within(
            source,
            "cost.altitude_weight",
            self.altitude_weight,
            0.0,
            1.0,
            "per m per km",
        )?;
        within(
            source,
            "cost.exposure_weight",
            self.exposure_weight,
            0.0,
            1e6,
            "per km",
        )?;
        Ok(())
    }
}

/// Everything the 3D planner and its checker need beside the scenario: the ground, each radar's
/// antenna height above it (in the scenario's radar order) and the parameters.
#[derive(Debug, Clone)]
pub struct Setup3d {
    pub terrain: Terrain,
    /// Antenna height above the ground at each radar's centre, m.
    pub antenna_m: Vec<f64>,
    pub params: Params3d,
}

impl Setup3d {
    /// Each radar of `scenario` (in its order) with its centre and its antenna's altitude, m
    /// AMSL: the ground at the centre plus the antenna's height (the planner's view; the checker
    /// reads the ground on its own).
    pub fn antennas<'a>(
        &'a self,
        scenario: &'a Scenario,
    ) -> impl Iterator<Item = (&'a RadarSpec, Point, f64)> + 'a {
        scenario.radars.iter().zip(&self.antenna_m).map(|(r, &h)| {
            let center = Point::new(r.center[0], r.center[1]);
            (r, center, self.antenna_altitude_m(center, h))
        })
    }

    /// The altitude of an antenna `height_m` above the ground at `center`, m AMSL.
    pub fn antenna_altitude_m(&self, center: Point, height_m: f64) -> f64 {
        self.terrain.height_at(center.x, center.y) + height_m
    }

    /// What names this set-up among the facts a world keeps (`World::cached`): the parameters
    /// but the start's altitude, the antenna heights and the ground's fingerprint. The start's
    /// altitude is left out as the world leaves out its start (`World::set_start` keeps its
    /// set-ups): none of the facts kept under this key (the 3D lattice's tables, the colony's
    /// distance field and move weights) depends on where the route starts, and a replan in
    /// flight changes only the start (cell, heading, altitude). A fact that does depend on the
    /// start must add the start, altitude included, to its own key.
    pub fn key(&self) -> String {
        format!("{} antennas {:?}", self.key_but_radars(), self.antenna_m)
    }

    /// `key` without the radars' antennas: what a set-up that reads the antennas on their own
    /// (and keys on them itself, as the 3D radar tables do) depends on besides them.
    pub fn key_but_radars(&self) -> String {
        let params = Params3d {
            start_alt_m: None,
            ..self.params.clone()
        };
        format!("{params:?} ground {:016x}", self.terrain.fingerprint())
    }

    /// Each radar's antenna height above its ground (with its default), in `scenario`'s order.
    pub fn antenna_heights(scenario: &Scenario) -> Vec<f64> {
        scenario.radars.iter().map(|r| r.height_m()).collect()
    }

    /// The set-up of a scenario with `[terrain]` (None without): the ground is `base_m` + the
    /// DEM's heights (`terrain.heights_m`, as the Python loader reads them onto the grid) + the
    /// eq. 9 peaks; the `[uav]` altitude keys and each radar's `height_m`, with their defaults;
    /// both cost weights 0. A `ceiling_m` left out is the lowest layer clear of all terrain
    /// (`Layers::of`).
    pub fn from_scenario(s: &crate::Scenario) -> Result<Option<Setup3d>> {
        let Some(t) = &s.terrain else {
            return Ok(None);
        };
        s.check_terrain_loaded(&s.name)?;
        let frame = GridFrame::of_map(&s.map);
        let ground = match &t.heights_m {
            Some(h) => {
                let values: Vec<f64> = h
                    .values()
                    .iter()
                    .map(|&v| f64::from(v) + t.base_m)
                    .collect();
                Terrain::from_grid(
                    &s.name,
                    "terrain.heights_m",
                    frame,
                    [h.cols(), h.rows()],
                    &values,
                )?
            }
            None => Terrain::from_peaks(&s.name, frame, t.base_m, &[])?,
        };
        let peaks: Vec<Peak> = t
            .peaks
            .iter()
            .map(|p| Peak {
                center: p.center,
                height_m: p.height_m,
                spread: p.spread,
            })
            .collect();
        let uav = &s.uav;
        Ok(Some(Setup3d {
            terrain: ground.with_peaks(&s.name, &peaks)?,
            antenna_m: Setup3d::antenna_heights(s),
            params: Params3d {
                min_clearance_m: uav.min_clearance_m(),
                ceiling_m: uav.ceiling_m,
                climb_angle_deg: uav.climb_angle_deg(),
                altitude_step_m: uav.altitude_step_m(),
                start_alt_m: uav.start_alt_m,
                target_alt_m: uav.target_alt_m,
                ..Params3d::default()
            },
        }))
    }

    /// The set-up with every antenna at `DEFAULT_RADAR_HEIGHT_M` and default parameters.
    pub fn new(terrain: Terrain, radars: usize) -> Setup3d {
        Setup3d {
            terrain,
            antenna_m: vec![DEFAULT_RADAR_HEIGHT_M; radars],
            params: Params3d::default(),
        }
    }

    /// Refuses parameters out of range, antenna heights that are not one per radar or out of
    /// 0 to 10000 m, and a terrain whose grid is not the map's.
    pub fn validate(&self, scenario: &crate::Scenario) -> Result<()> {
        let source = scenario.name.as_str();
        self.params.validate(source)?;
        if self.antenna_m.len() != scenario.radars.len() {
            return Err(Error::scenario(
                source,
                "radar",
                format!(
                    "the 3D set-up holds {} antenna heights for {} radars",
                    self.antenna_m.len(),
                    scenario.radars.len()
                ),
            ));
        }
        for (i, &h) in self.antenna_m.iter().enumerate() {
            within(
                source,
                &format!("radar[{i}].height_m"),
                h,
                0.0,
                10_000.0,
                "m above the ground",
            )?;
        }
        let frame = self.terrain.frame();
        let map = &scenario.map;
        if [frame.cols as u32, frame.rows as u32] != map.cells
            || frame.origin != map.origin()
            || frame.cell_km != map.cell_km
        {
            return Err(Error::scenario(
                source,
                "terrain",
                format!(
                    "the terrain covers {} x {} points from [{}, {}] at {} km, the map {} x {} \
                     from [{}, {}] at {} km",
                    frame.cols,
                    frame.rows,
                    frame.origin[0],
                    frame.origin[1],
                    num(frame.cell_km),
                    map.cells[0],
                    map.cells[1],
                    map.origin()[0],
                    map.origin()[1],
                    num(map.cell_km)
                ),
            ));
        }
        Ok(())
    }
}
