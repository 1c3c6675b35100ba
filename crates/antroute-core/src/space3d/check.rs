//! The independent checker of 3D routes: from the scenario, the heights and the 3D parameters
//! alone (never the planner's tables, sight or terrain functions), it samples every leg as the
//! problem defines it (`cost::sample_intervals`) and checks the clearance above its own bilinear
//! ground, the ceiling and the climb angle, and at every sample an exact ray from every radar
//! over the 4/3 earth, traced here with the ground's own piecewise quadratic coefficients.

use super::cost::{self, EXPOSURE_REACH_RADII, MoveProfile, Weights};
use super::params::Setup3d;
use crate::geom::Point;
use crate::scenario::{Combine, Scenario};
use crate::terrain::{EARTH_RADIUS_KM, EFFECTIVE_EARTH_FACTOR};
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
    /// Lowest and mean height above ground over every leg's samples, m.
    pub min_agl_m: f64,
    pub mean_agl_m: f64,
    /// Legs with a sample below `min_clearance_m` above the ground.
    pub clearance_violations: usize,
    /// Legs that climb or descend more steeply than `climb_angle_deg`.
    pub climb_violations: usize,
    /// Legs with a sample above the ceiling (the top layer when none is given).
    pub ceiling_violations: usize,
    /// Legs with a sample inside a radar's area (slant distance below its radius) that the
    /// radar sees.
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

/// The ground as the checker reads it: the heights and their bilinear interpolation, clamped
/// beyond the edges.
struct Ground<'a> {
    h: &'a [f32],
    cols: usize,
    rows: usize,
    ox: f64,
    oy: f64,
}

impl Ground<'_> {
    fn at(&self, i: i64, j: i64) -> f64 {
        let i = i.clamp(0, self.cols as i64 - 1) as usize;
        let j = j.clamp(0, self.rows as i64 - 1) as usize;
        f64::from(self.h[j * self.cols + i])
    }

    /// The bilinear cell holding (x, y) and the offsets in it: (i, j, u, v) with u, v in [0, 1]
    /// (clamped to the edge beyond the grid).
    fn cell(&self, x: f64, y: f64) -> (i64, i64, f64, f64) {
        let axis = |c: f64, n: usize| {
            let last = (n as f64 - 1.0).max(0.0);
            let c = c.clamp(0.0, last);
            let i = (c.floor() as i64).min(n as i64 - 2).max(0);
            (i, (c - i as f64).clamp(0.0, 1.0))
        };
        let (i, u) = axis(x - self.ox, self.cols);
        let (j, v) = axis(y - self.oy, self.rows);
        (i, j, u, v)
    }

    fn height(&self, x: f64, y: f64) -> f64 {
        let (i, j, u, v) = self.cell(x, y);
        let (h00, h10, h01, h11) = (
            self.at(i, j),
            self.at(i + 1, j),
            self.at(i, j + 1),
            self.at(i + 1, j + 1),
        );
        h00 * (1.0 - u) * (1.0 - v) + h10 * u * (1.0 - v) + h01 * (1.0 - u) * v + h11 * u * v
    }

    /// Whether the ray from `a` (altitude `za`) to `b` (`zb`) clears the ground over the 4/3
    /// earth: for each piece between grid lines the gap between ray and ground is a quadratic in
    /// t whose coefficients come from the cell's four heights; its minimum is checked exactly.
    fn sees(&self, a: Point, za: f64, b: Point, zb: f64, cell_km: f64) -> bool {
        let d_km = a.dist(b) * cell_km;
        let bulge = d_km * d_km * 1000.0 / (2.0 * EFFECTIVE_EARTH_FACTOR * EARTH_RADIUS_KM);
        let (dx, dy) = (b.x - a.x, b.y - a.y);
        let mut cuts = vec![0.0, 1.0];
        for (from, delta, origin) in [(a.x, dx, self.ox), (a.y, dy, self.oy)] {
            if delta != 0.0 {
                let (s, e) = (from - origin, from - origin + delta);
                let (lo, hi) = (s.min(e), s.max(e));
                let mut k = lo.floor() + 1.0;
                while k < hi {
                    cuts.push((k - s) / delta);
                    k += 1.0;
                }
            }
        }
        cuts.sort_by(f64::total_cmp);
        for w in cuts.windows(2) {
            let (t0, t1) = (w[0], w[1]);
            if t1 <= t0 {
                continue;
            }
            let tm = 0.5 * (t0 + t1);
            let (i, j, _, _) = self.cell(a.x + tm * dx, a.y + tm * dy);
            // u(t) = u0 + du t, v(t) = v0 + dv t, frozen at the edge beyond the grid (the pieces
            // are cut at every integer line, so a piece lies wholly on one side of an edge)
            let lin = |start: f64, delta: f64, i: i64, n: usize| {
                let mid = start + tm * delta;
                if n < 2 || mid <= 0.0 {
                    (0.0, 0.0)
                } else if mid >= (n - 1) as f64 {
                    (1.0, 0.0)
                } else {
                    (start - i as f64, delta)
                }
            };
            let (u0, du) = lin(a.x - self.ox, dx, i, self.cols);
            let (v0, dv) = lin(a.y - self.oy, dy, j, self.rows);
            let (h00, h10, h01, h11) = (
                self.at(i, j),
                self.at(i + 1, j),
                self.at(i, j + 1),
                self.at(i + 1, j + 1),
            );
            let (p, q, r, s) = (h00, h10 - h00, h01 - h00, h11 - h10 - h01 + h00);
            // ground(t) = g0 + g1 t + g2 t^2
            let g0 = p + q * u0 + r * v0 + s * u0 * v0;
            let g1 = q * du + r * dv + s * (u0 * dv + v0 * du);
            let g2 = s * du * dv;
            // ray(t) = za + (zb - za - bulge) t + bulge t^2
            let (c0, c1, c2) = (za - g0, zb - za - bulge - g1, bulge - g2);
            let gap = |t: f64| c0 + t * (c1 + t * c2);
            let mut lowest = gap(t0).min(gap(t1));
            if c2 > 0.0 {
                let tv = -c1 / (2.0 * c2);
                if tv > t0 && tv < t1 {
                    lowest = lowest.min(gap(tv));
                }
            }
            if lowest < -1e-9 {
                return false;
            }
        }
        true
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
        let (mut low, mut high, mut seen) = (f64::INFINITY, f64::NEG_INFINITY, false);
        let (mut leg_agl, mut leg_threat) = (0.0, 0.0);
        for i in 0..=n {
            let f = i as f64 / n as f64;
            let p = Point::new(a.x + f * (b.x - a.x), a.y + f * (b.y - a.y));
            let z = za + f * (zb - za);
            let agl = z - ground.height(p.x, p.y);
            low = low.min(agl);
            high = high.max(z);
            leg_agl += agl;
            let mut threat = 0.0f64;
            for (r, &(center, antenna_z, radius, area)) in radars.iter().enumerate() {
                let h2 = p.dist2(center);
                let reach = area * EXPOSURE_REACH_RADII;
                if h2 >= reach * reach {
                    continue;
                }
                let visible = ground.sees(center, antenna_z, p, z, cell_km);
                let dz = (z - antenna_z) / m_per_cell;
                let d2 = h2 + dz * dz;
                if !visible {
                    masked[r] |= h2 < radius * radius;
                    continue;
                }
                if d2 < area * area {
                    seen = true;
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
