//! The safety margin kept outside every radar area and no-fly zone (`[threat] margin_km`, or a
//! radar's or zone's own `margin_km`): the one place that says how wide it is, and the polygons
//! the planners keep off for a zone with a margin.

use super::{NoFlyZone, RadarSpec, Scenario};
use crate::error::{Error, Result, num};
use crate::geom::Point;

/// Largest margin accepted, km (a margin wider than any map is a mistake).
pub const MAX_MARGIN_KM: f64 = 10_000.0;

impl Scenario {
    /// The margin kept outside `radar`'s area, km: its own `margin_km` or `threat.margin_km`.
    pub fn radar_margin_km(&self, radar: &RadarSpec) -> f64 {
        radar.margin_km.unwrap_or(self.threat.margin_km)
    }

    /// The radius no route may enter around `radar`, cells: its radius plus its margin.
    pub fn radar_area_radius(&self, radar: &RadarSpec) -> f64 {
        radar.radius + self.radar_margin_km(radar) / self.map.cell_km
    }

    /// The margin kept off `zone`, km: its own `margin_km` or `threat.margin_km`.
    pub fn zone_margin_km(&self, zone: &NoFlyZone) -> f64 {
        zone.margin_km.unwrap_or(self.threat.margin_km)
    }

    /// The margin kept off `zone`, cells.
    pub fn zone_margin_cells(&self, zone: &NoFlyZone) -> f64 {
        self.zone_margin_km(zone) / self.map.cell_km
    }

    /// The polygons a route keeps off for `zone`: the zone itself and, with a margin m, one
    /// convex octagon per edge holding every point within m of it (two octagons circumscribing
    /// the discs of radius m at its ends, joined by their hull; its long sides lie exactly m from
    /// the edge). Together they hold every point within m of the zone (the zone grown by m), so
    /// a segment that touches none of them keeps at least m from it, which the checker confirms
    /// exactly (`geom::segment_polygon_dist`).
    pub fn zone_polygons(&self, zone: &NoFlyZone) -> Vec<Vec<Point>> {
        let poly = zone.points();
        let m = self.zone_margin_cells(zone);
        let mut out = vec![poly.clone()];
        if m > 0.0 {
            let n = poly.len();
            out.extend((0..n).filter_map(|k| edge_octagon(poly[k], poly[(k + 1) % n], m)));
        }
        out
    }

    /// The polygons of every zone (`zone_polygons`), in the scenario's order.
    pub fn all_zone_polygons(&self) -> Vec<Vec<Point>> {
        self.no_fly
            .iter()
            .flat_map(|z| self.zone_polygons(z))
            .collect()
    }

    /// Checks the margins: each at least 0 and at most [`MAX_MARGIN_KM`], and the start and
    /// the target outside every radar area and zone widened by its margin.
    pub(super) fn validate_margins(&self, source: &str) -> Result<()> {
        let err = |field: &str, msg: String| Err(Error::scenario(source, field, msg));
        let check = |field: &str, m: f64| {
            if !(m.is_finite() && (0.0..=MAX_MARGIN_KM).contains(&m)) {
                return err(
                    field,
                    format!(
                        "must be a distance from 0 to {} km, got {}",
                        num(MAX_MARGIN_KM),
                        num(m)
                    ),
                );
            }
            Ok(())
        };
        check("threat.margin_km", self.threat.margin_km)?;
        for (i, r) in self.radars.iter().enumerate() {
            if let Some(m) = r.margin_km {
                check(&format!("radar[{i}].margin_km"), m)?;
            }
        }
        for (i, z) in self.no_fly.iter().enumerate() {
            if let Some(m) = z.margin_km {
                check(&format!("no_fly[{i}].margin_km"), m)?;
            }
        }
        for (field, cell) in [("start", self.start), ("target", self.target)] {
            let p = Point::new(cell[0] as f64, cell[1] as f64);
            // in risk mode the radar areas, and so their margins, may be entered
            for (i, r) in self
                .radars
                .iter()
                .enumerate()
                .filter(|_| !self.threat.risk())
            {
                let m = self.radar_margin_km(r);
                let c = Point::new(r.center[0], r.center[1]);
                if m > 0.0 && p.dist(c) < self.radar_area_radius(r) {
                    return err(
                        field,
                        format!(
                            "[{}, {}] is within the {} km margin of radar[{i}]",
                            cell[0],
                            cell[1],
                            num(m)
                        ),
                    );
                }
            }
            for (i, z) in self.no_fly.iter().enumerate() {
                let m = self.zone_margin_km(z);
                let d = crate::geom::segment_polygon_dist(p, p, &z.points());
                if m > 0.0 && d < self.zone_margin_cells(z) {
                    return err(
                        field,
                        format!(
                            "[{}, {}] is within the {} km margin of no_fly[{i}]",
                            cell[0],
                            cell[1],
                            num(m)
                        ),
                    );
                }
            }
        }
        Ok(())
    }
}

/// The convex octagon holding every point within `m` of the segment `a`-`b` (None for a
/// zero-length edge, whose ends the neighbouring edges' octagons hold).
fn edge_octagon(a: Point, b: Point, m: f64) -> Option<Vec<Point>> {
    let len = a.dist(b);
    if len == 0.0 {
        return None;
    }
    let (ux, uy) = ((b.x - a.x) / len, (b.y - a.y) / len);
    // circumscribing the disc of radius m: vertices m / cos(22.5 deg) out, a hair more so that
    // rounding never leaves a point within m outside
    let r = m / (std::f64::consts::PI / 8.0).cos() * (1.0 + 1e-9);
    let at = |q: Point, deg: f64| {
        let (s, c) = deg.to_radians().sin_cos();
        Point::new(q.x + r * (c * ux - s * uy), q.y + r * (c * uy + s * ux))
    };
    let ahead = [-67.5, -22.5, 22.5, 67.5].map(|d| at(b, d));
    let behind = [112.5, 157.5, 202.5, 247.5].map(|d| at(a, d));
    Some(ahead.into_iter().chain(behind).collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_edge_octagon_holds_every_point_within_the_margin() {
        let (a, b, m) = (Point::new(1.0, 2.0), Point::new(4.0, 6.0), 0.7);
        let oct = edge_octagon(a, b, m).unwrap();
        for i in 0..400 {
            let t = f64::from(i) / 399.0;
            let q = Point::new(a.x + t * (b.x - a.x), a.y + t * (b.y - a.y));
            for k in 0..64 {
                let ang = f64::from(k) * std::f64::consts::TAU / 64.0;
                let p = Point::new(q.x + m * ang.cos(), q.y + m * ang.sin());
                assert!(crate::geom::point_in_polygon(p, &oct), "{p:?}");
            }
        }
        // and its long sides lie m from the edge: a point 1.01 m out is outside
        let mid = Point::new(2.5, 4.0);
        let out = Point::new(mid.x - 0.8 * 1.01 * m, mid.y + 0.6 * 1.01 * m);
        assert!(!crate::geom::point_in_polygon(out, &oct));
    }
}
