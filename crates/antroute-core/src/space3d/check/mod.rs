//! The independent checker of 3D routes: from the scenario, the heights and the 3D parameters
//! alone (never the planner's tables, sight or terrain functions), it checks every leg exactly
//! against its own bilinear ground (`ground`: the least clearance of the straight leg, piecewise
//! quadratic between grid lines), the ceiling and the climb angle, and against every radar's
//! area (`area`: the part of the leg inside the sphere, and exact rays over the 4/3 earth traced
//! along it until each stretch is seen or proved hidden, to `area::TOLERANCE_M`). The objective
//! and the exposure are means over the leg's samples as the problem defines them
//! (`cost::sample_intervals`). The detection probability is integrated over the parts of each
//! leg each radar sees (`seen`, `detection`), at the slant distance from its antenna.

mod area;
mod detection;
mod ground;
mod seen;

use super::cost::{self, EXPOSURE_REACH_RADII, MoveProfile, Weights};
use super::params::Setup3d;
use crate::geom::Point;
use crate::scenario::{Combine, Scenario};
use crate::threat::Radar as ThreatRadar;
use crate::threat::risk::Risk;
use area::Radar;
use ground::Ground;
use serde::Serialize;

/// Rounding slack of the checks, m (and relative, for the climb).
const SLACK_M: f64 = 1e-6;

/// What the checker measures on a 3D route.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Check3d {
    /// Altitude of each waypoint, m AMSL.
    pub altitudes_m: Vec<f64>,
    /// Height above ground of each waypoint, m.
    pub agl_m: Vec<f64>,
    /// Lowest height above ground anywhere on the route (exact over the bilinear ground), m.
    pub min_agl_m: f64,
    /// Mean height above ground over every leg's samples, m.
    pub mean_agl_m: f64,
    /// Legs that come closer than `min_clearance_m` to the ground anywhere.
    pub clearance_violations: usize,
    /// Legs that climb or descend more steeply than `climb_angle_deg`.
    pub climb_violations: usize,
    /// Legs with a sample above the ceiling (the top layer when none is given).
    pub ceiling_violations: usize,
    /// Legs with a point inside a radar's area (slant distance below its radius, its margin
    /// included) that the radar sees (`area`: exact but for seen stretches shorter than
    /// `area::TOLERANCE_M`).
    pub threat_violations: usize,
    /// Radars whose 2D circle the route's track enters at a sample the radar does not see
    /// (terrain shadow).
    pub masked_crossings: usize,
    /// Line integral of the masked threat degree along the route, threat-km (detection counted
    /// to `EXPOSURE_REACH_RADII` radii).
    pub exposure: f64,
    /// 3D length, km.
    pub length_km: f64,
    /// The objective (`cost::move_cost` summed over the legs).
    pub cost: f64,
    /// The probability that some radar detects the UAV along the route (`threat::risk`'s
    /// continuous form) where the terrain lets it see the UAV, at the slant distance from its
    /// antenna: an upper bound, exact but for undecided stretches under `area::TOLERANCE_M`
    /// (`seen`); 1 where a seen part of a leg enters a radar's P = 1 sphere.
    pub detection: f64,
    /// Each radar's own, in radar order.
    pub detection_by_radar: Vec<f64>,
    /// The discrete form over each radar's scans (0 where the terrain hides the UAV then); None
    /// beyond a million scans.
    pub detection_scans: Option<f64>,
    /// The route's hazard, -ln(1 - detection), every radar's summed.
    #[serde(skip)]
    pub hazard: f64,
}

impl Check3d {
    /// The highest height above ground of a waypoint, m.
    pub fn max_agl(&self) -> f64 {
        self.agl_m.iter().copied().fold(f64::NEG_INFINITY, f64::max)
    }

    /// True if the route breaks none of the 3D constraints measured here.
    pub fn feasible(&self) -> bool {
        self.clearance_violations == 0
            && self.climb_violations == 0
            && self.ceiling_violations == 0
            && self.threat_violations == 0
    }
}

/// Checks a 3D route (waypoints in cell units and their altitudes, m AMSL) against `scenario`
/// and `setup`; `ceiling_m` is the ceiling in force (the top layer when none is given). The 2D
/// constraints (turns, zones, map, endpoints) are `path::evaluate`'s.
pub fn check(
    scenario: &Scenario,
    setup: &Setup3d,
    ceiling_m: f64,
    waypoints: &[Point],
    altitudes_m: &[f64],
) -> Check3d {
    let frame = setup.terrain.frame();
    let ground = Ground {
        h: setup.terrain.heights(),
        cols: frame.cols,
        rows: frame.rows,
        ox: frame.origin[0] as f64,
        oy: frame.origin[1] as f64,
        cell_km: scenario.map.cell_km,
    };
    let params = &setup.params;
    let cell_km = scenario.map.cell_km;
    let m_per_cell = cell_km * 1000.0;
    let p_r = scenario.threat.detection_at_radius;
    // each radar's centre, antenna altitude, radius and the radius kept out of (with its margin)
    let radars: Vec<(Point, f64, f64, f64)> = scenario
        .radars
        .iter()
        .zip(&setup.antenna_m)
        .map(|(r, &h)| {
            let c = Point::new(r.center[0], r.center[1]);
            let area = scenario.radar_area_radius(r);
            (c, ground.height(c.x, c.y) + h, r.radius, area)
        })
        .collect();
    let weights = Weights {
        altitude: params.altitude_weight,
        exposure: params.exposure_weight,
    };
    let tan = params.climb_angle_deg.to_radians().tan();
    let agl_m: Vec<f64> = waypoints
        .iter()
        .zip(altitudes_m)
        .map(|(p, z)| z - ground.height(p.x, p.y))
        .collect();
    let mut out = Check3d {
        altitudes_m: altitudes_m.to_vec(),
        agl_m,
        min_agl_m: f64::INFINITY,
        mean_agl_m: 0.0,
        clearance_violations: 0,
        climb_violations: 0,
        ceiling_violations: 0,
        threat_violations: 0,
        masked_crossings: 0,
        exposure: 0.0,
        length_km: 0.0,
        cost: 0.0,
        detection: 0.0,
        detection_by_radar: Vec::new(),
        detection_scans: None,
        hazard: 0.0,
    };
    let mut masked = vec![false; radars.len()];
    let (mut agl_sum, mut agl_count) = (0.0, 0usize);
    for (leg, w) in waypoints.windows(2).enumerate() {
        let (a, b) = (w[0], w[1]);
        let (za, zb) = (altitudes_m[leg], altitudes_m[leg + 1]);
        let horizontal = a.dist(b);
        if (zb - za).abs() > tan * horizontal * m_per_cell * (1.0 + 1e-9) + SLACK_M {
            out.climb_violations += 1;
        }
        let n = cost::sample_intervals(horizontal);
        let low = ground.lowest_clearance(a, za, b, zb);
        let high = za.max(zb);
        let seen = radars.iter().any(|&(center, z, _, area)| {
            area::seen_inside(&ground, &Radar { center, z, area }, (a, za), (b, zb), n)
        });
        let (mut leg_agl, mut leg_threat) = (0.0, 0.0);
        for i in 0..=n {
            let f = i as f64 / n as f64;
            let p = Point::new(a.x + f * (b.x - a.x), a.y + f * (b.y - a.y));
            let z = za + f * (zb - za);
            leg_agl += z - ground.height(p.x, p.y);
            let mut threat = 0.0f64;
            for (r, &(center, antenna_z, radius, area)) in radars.iter().enumerate() {
                let h2 = p.dist2(center);
                let reach = area * EXPOSURE_REACH_RADII;
                if h2 >= reach * reach {
                    continue;
                }
                let visible = ground.sees(center, antenna_z, p, z);
                let dz = (z - antenna_z) / m_per_cell;
                let d2 = h2 + dz * dz;
                if !visible {
                    masked[r] |= h2 < radius * radius;
                    continue;
                }
                let c = p_r * radius.powi(4);
                let pd = if d2 * d2 <= c { 1.0 } else { c / (d2 * d2) };
                threat = match scenario.threat.combine {
                    Combine::Sum => (threat + pd).min(1.0),
                    Combine::Union => 1.0 - (1.0 - threat) * (1.0 - pd),
                };
            }
            leg_threat += threat;
        }
        let samples = (n + 1) as f64;
        out.min_agl_m = out.min_agl_m.min(low);
        agl_sum += leg_agl;
        agl_count += n + 1;
        out.clearance_violations += usize::from(low < params.min_clearance_m - SLACK_M);
        out.ceiling_violations += usize::from(high > ceiling_m + SLACK_M);
        out.threat_violations += usize::from(seen);
        let profile = MoveProfile {
            length_km: cost::length_km(horizontal, cell_km, zb - za),
            mean_agl_m: leg_agl / samples,
            mean_exposure: leg_threat / samples,
        };
        out.length_km += profile.length_km;
        out.exposure += profile.mean_exposure * profile.length_km;
        out.cost += cost::move_cost(&profile, &weights);
    }
    out.masked_crossings = masked.iter().filter(|&&m| m).count();
    let threat_radars: Vec<ThreatRadar> = scenario
        .radars
        .iter()
        .map(|r| ThreatRadar::of(scenario, r))
        .collect();
    let antennas: Vec<detection::Antenna> = Risk::new(scenario, &threat_radars)
        .radars
        .into_iter()
        .zip(&radars)
        .map(|(r, &(_, z, _, _))| (r, z))
        .collect();
    let seen = detection::measure(&ground, &antennas, waypoints, altitudes_m);
    out.detection = seen.detection;
    out.detection_by_radar = seen.by_radar;
    out.detection_scans = seen.scans;
    out.hazard = seen.hazard;
    out.mean_agl_m = if agl_count > 0 {
        agl_sum / agl_count as f64
    } else {
        0.0
    };
    if !out.min_agl_m.is_finite() {
        out.min_agl_m = out.agl_m.first().copied().unwrap_or(0.0);
    }
    out
}
