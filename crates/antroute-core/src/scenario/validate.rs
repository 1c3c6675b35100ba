//! The allowed range of every value of a scenario. The ranges keep every derived quantity (R_min,
//! the map's extent in km, C = P_r radius^4, squared distances) finite and every coordinate exact.

use super::{
    MAX_BANK_DEG, MAX_MAP_CELLS, MAX_MAP_SIDE, MAX_NO_FLY_ZONES, MAX_NOTES, MAX_POLYGON_VERTICES,
    MAX_RADARS, MAX_TOTAL_VERTICES, Scenario, TurnModel, cell_point,
};
use crate::error::{Error, Result, num, pair};
use crate::geom::{self, Point};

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

impl Scenario {
    /// Checks the keys of the turning radius: `max_load_factor` or `max_bank_deg` (not both), in
    /// range, and `turn_model`.
    fn validate_turn(&self, source: &str) -> Result<()> {
        let err = |field: &str, msg: String| Err(Error::scenario(source, field, msg));
        let u = &self.uav;
        if let Some(n) = u.max_load_factor {
            if u.max_bank_deg.is_some() {
                return err(
                    "uav.max_bank_deg",
                    "give either max_load_factor or max_bank_deg, not both".to_string(),
                );
            }
            if !(n.is_finite() && n > 0.0) {
                return err(
                    "uav.max_load_factor",
                    format!("must be a positive finite load factor, got {}", num(n)),
                );
            }
            let (n_lo, n_hi) = LOAD_FACTOR_RANGE;
            if !(n > n_lo && n <= n_hi) {
                let why = if u.turn_model == Some(TurnModel::Level) {
                    "with turn_model = \"level\" the radius v^2 / (g sqrt(n^2 - 1)) needs n > 1"
                } else {
                    "at 1 g a level turn is impossible"
                };
                return err(
                    "uav.max_load_factor",
                    format!(
                        "must be more than {} and at most {} g ({why}), got {}",
                        num(n_lo),
                        num(n_hi),
                        num(n)
                    ),
                );
            }
        }
        if let Some(bank) = u.max_bank_deg {
            if !(bank.is_finite() && bank > 0.0 && bank <= MAX_BANK_DEG) {
                return err(
                    "uav.max_bank_deg",
                    format!(
                        "must be more than 0 and at most {} degrees, got {}",
                        num(MAX_BANK_DEG),
                        num(bank)
                    ),
                );
            }
            if u.turn_model == Some(TurnModel::Paper) {
                return err(
                    "uav.turn_model",
                    "\"paper\" (eq. 3) needs max_load_factor; a bank angle gives the level turn's \
                     radius v^2 / (g tan(bank)): drop turn_model or set it to \"level\""
                        .to_string(),
                );
            }
        }
        Ok(())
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
        // a positive finite number, then within its range, saying which bound is broken
        let in_range = |field: &str, v: f64, what: &str, (lo, hi): (f64, f64), unit: &str| {
            if !(v.is_finite() && v > 0.0) {
                err(
                    field,
                    format!("must be a positive finite {what}, got {}", num(v)),
                )
            } else if !(lo..=hi).contains(&v) {
                err(
                    field,
                    format!(
                        "must be from {} to {} {unit}, got {}",
                        num(lo),
                        num(hi),
                        num(v)
                    ),
                )
            } else {
                Ok(())
            }
        };
        let coordinate = |v: f64| v.abs() <= MAX_COORDINATE as f64; // false for NaN
        let max = MAX_COORDINATE;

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
        // before anything adds the cells to the origin, which could overflow
        if let Some(o) = m.origin
            && (0..2).any(|k| o[k] < -max || o[k].saturating_add(i64::from(m.cells[k]) - 1) > max)
        {
            return err(
                "map.origin",
                format!(
                    "the map's cells must lie within [-{max}, {max}] on each axis, got an origin of \
                     [{}, {}] with {} x {} cells",
                    o[0], o[1], m.cells[0], m.cells[1]
                ),
            );
        }
        in_range(
            "map.cell_km",
            m.cell_km,
            "number of km",
            CELL_KM_RANGE,
            "km",
        )?;
        if let Some([lat, lon]) = m.geo_origin {
            if !(lat.is_finite() && (-90.0..=90.0).contains(&lat)) {
                return err(
                    "map.geo_origin",
                    format!(
                        "the latitude must be in [-90, 90] degrees, got {}",
                        num(lat)
                    ),
                );
            }
            if !(lon.is_finite() && (-180.0..=180.0).contains(&lon)) {
                return err(
                    "map.geo_origin",
                    format!(
                        "the longitude must be in [-180, 180] degrees, got {}",
                        num(lon)
                    ),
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
                        "the map reaches {reach_km:.0} km from its origin at latitude {}, up to \
                         latitude {farthest:.1}: keep it within 2000 km of the origin and below \
                         latitude 85",
                        num(lat)
                    ),
                );
            }
        }
        if !(m.cruise_alt_m.is_finite() && (-500.0..=100_000.0).contains(&m.cruise_alt_m)) {
            return err(
                "map.cruise_alt_m",
                format!(
                    "must be in [-500, 100000] metres, got {}",
                    num(m.cruise_alt_m)
                ),
            );
        }

        let u = &self.uav;
        in_range(
            "uav.speed_kmh",
            u.speed_kmh,
            "speed in km/h",
            SPEED_KMH_RANGE,
            "km/h",
        )?;
        self.validate_turn(source)?;
        if !(u.turn_limit_deg.is_finite() && u.turn_limit_deg > 0.0 && u.turn_limit_deg <= 180.0) {
            return err(
                "uav.turn_limit_deg",
                format!("must be in (0, 180] degrees, got {}", num(u.turn_limit_deg)),
            );
        }
        match u.headings {
            8 => {
                if u.turn_limit_deg < 45.0 {
                    return err(
                        "uav.turn_limit_deg",
                        format!(
                            "with 8 headings the moves are 45 deg apart, so a {} deg limit allows no turn at all; use headings = 16 or a limit of at least 45 deg",
                            num(u.turn_limit_deg)
                        ),
                    );
                }
            }
            16 => {
                if u.turn_limit_deg < super::headings::MIN_TURN_16_DEG {
                    return err(
                        "uav.turn_limit_deg",
                        format!(
                            "with 16 headings the closest moves are {:.2} deg apart, so a {} deg limit allows no turn at all",
                            super::headings::MIN_TURN_16_DEG,
                            num(u.turn_limit_deg)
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
        let heading = |h: f64| h.abs() <= MAX_HEADING_DEG; // false for NaN
        if let Some(h) = u.start_heading_deg
            && !heading(h)
        {
            return err(
                "uav.start_heading_deg",
                format!("must be an angle from -360 to 360 degrees, got {}", num(h)),
            );
        }
        if let Some(r) = u.start_heading_range_deg
            && !(heading(r[0]) && heading(r[1]))
        {
            return err(
                "uav.start_heading_range_deg",
                format!(
                    "must be two angles from -360 to 360 degrees, got {}",
                    pair(r)
                ),
            );
        }
        if super::headings::start_directions(u).is_empty() {
            return match u.start_heading_deg {
                Some(_) => err(
                    "uav.start_heading_deg",
                    "no lattice heading lies within the turn limit of it".to_string(),
                ),
                None => err(
                    "uav.start_heading_range_deg",
                    "contains no lattice heading: widen the range".to_string(),
                ),
            };
        }

        let p = self.threat.detection_at_radius;
        if !(p.is_finite() && p > 0.0 && p < 1.0) {
            return err(
                "threat.detection_at_radius",
                format!("must be a probability in (0, 1), got {}", num(p)),
            );
        }
        if p < MIN_DETECTION_AT_RADIUS {
            return err(
                "threat.detection_at_radius",
                format!(
                    "must be at least {}, got {}",
                    num(MIN_DETECTION_AT_RADIUS),
                    num(p)
                ),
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
            if !(coordinate(r.center[0]) && coordinate(r.center[1])) {
                return err(
                    &format!("radar[{i}].center"),
                    format!(
                        "must be cell coordinates from -{max} to {max}, got {}",
                        pair(r.center)
                    ),
                );
            }
            in_range(
                &format!("radar[{i}].radius"),
                r.radius,
                "number of cells",
                RADIUS_RANGE,
                "cells",
            )?;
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
        let vertices: usize = self.no_fly.iter().map(|z| z.polygon.len()).sum();
        if vertices > MAX_TOTAL_VERTICES {
            return Err(Error::limit(
                source,
                "no_fly",
                format!(
                    "at most {MAX_TOTAL_VERTICES} vertices in all no-fly zones are supported, got {vertices}"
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
                .find(|v| !(coordinate(v[0]) && coordinate(v[1])))
            {
                return err(
                    &field,
                    format!(
                        "vertices must be cell coordinates from -{max} to {max}, got {}",
                        pair(*v)
                    ),
                );
            }
            let pts = z.points();
            // a ring that crosses or touches itself encloses area the even-odd rule of
            // the planners and the checker counts as outside: only simple rings are zones
            if let Some(fault) = crate::ring::ring_fault(&pts) {
                return err(&field, fault.to_string());
            }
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
            // over terrain a radar's area is where it sees the UAV, which depends on the
            // altitude: the 3D lattice refuses every move out of a start (into a target) that a
            // radar sees inside its area, so that a start in terrain shadow inside the 2D circle
            // (a UAV replanning in flight under a masked radar) is planned from, not refused
            if let Some(i) = self.radars.iter().position(|r| {
                self.terrain.is_none()
                    && pt.dist2(Point::new(r.center[0], r.center[1])) < r.radius * r.radius
            }) {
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
        self.validate_margins(source)?;
        self.validate_terrain(source)?;
        self.validate_obstacles(source)?;
        self.validate_events(source)
    }
}
