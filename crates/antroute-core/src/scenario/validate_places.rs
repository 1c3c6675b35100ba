//! The 2D rules on the places of a scenario: its radars, its no-fly zones, the start and the
//! target (the checks the table in `validate` names).

use super::rules::{MAX_COORDINATE, RADIUS_RANGE, in_range};
use super::rules::{coordinate, refuse as err};
use super::{
    MAX_NO_FLY_ZONES, MAX_POLYGON_VERTICES, MAX_RADARS, MAX_TOTAL_VERTICES, Scenario, cell_point,
};
use crate::error::{Error, Result, pair};
use crate::geom::{self, Point};

pub(super) fn radar_count(s: &Scenario, source: &str) -> Result<()> {
    if s.radars.len() > MAX_RADARS {
        return Err(Error::limit(
            source,
            "radar",
            format!(
                "at most {MAX_RADARS} radars are supported, got {}",
                s.radars.len()
            ),
        ));
    }
    Ok(())
}

pub(super) fn radar_center(s: &Scenario, i: usize, source: &str) -> Result<()> {
    let (c, max) = (s.radars[i].center, MAX_COORDINATE);
    if !(coordinate(c[0]) && coordinate(c[1])) {
        return err(
            source,
            &format!("radar[{i}].center"),
            format!(
                "must be cell coordinates from -{max} to {max}, got {}",
                pair(c)
            ),
        );
    }
    Ok(())
}

pub(super) fn radar_radius(s: &Scenario, i: usize, source: &str) -> Result<()> {
    in_range(
        source,
        &format!("radar[{i}].radius"),
        s.radars[i].radius,
        "number of cells",
        RADIUS_RANGE,
        "cells",
    )
}

pub(super) fn zone_count(s: &Scenario, source: &str) -> Result<()> {
    if s.no_fly.len() > MAX_NO_FLY_ZONES {
        return Err(Error::limit(
            source,
            "no_fly",
            format!(
                "at most {MAX_NO_FLY_ZONES} no-fly zones are supported, got {}",
                s.no_fly.len()
            ),
        ));
    }
    let vertices: usize = s.no_fly.iter().map(|z| z.polygon.len()).sum();
    if vertices > MAX_TOTAL_VERTICES {
        return Err(Error::limit(
            source,
            "no_fly",
            format!(
                "at most {MAX_TOTAL_VERTICES} vertices in all no-fly zones are supported, got {vertices}"
            ),
        ));
    }
    Ok(())
}

/// 3 to [`MAX_POLYGON_VERTICES`] vertices within the coordinate range, a simple ring, some area.
pub(super) fn zone_polygon(s: &Scenario, i: usize, source: &str) -> Result<()> {
    let (z, max) = (&s.no_fly[i], MAX_COORDINATE);
    let field = format!("no_fly[{i}].polygon");
    if z.polygon.len() < 3 {
        return err(
            source,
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
            source,
            &field,
            format!(
                "vertices must be cell coordinates from -{max} to {max}, got {}",
                pair(*v)
            ),
        );
    }
    let pts = z.points();
    // a ring that crosses or touches itself encloses area the even-odd rule of the planners
    // and the checker counts as outside: only simple rings are zones
    if let Some(fault) = crate::ring::ring_fault(&pts) {
        return err(source, &field, fault.to_string());
    }
    let twice_area: f64 = (0..pts.len())
        .map(|k| {
            let (a, b) = (pts[k], pts[(k + 1) % pts.len()]);
            a.x * b.y - b.x * a.y
        })
        .sum();
    if twice_area == 0.0 {
        return err(source, &field, "the polygon has zero area".to_string());
    }
    Ok(())
}

/// The start or the target: on the map, outside every radar area (in 2D) and no-fly zone.
pub(super) fn endpoint(s: &Scenario, field: &str, cell: [i64; 2], source: &str) -> Result<()> {
    let m = &s.map;
    if !m.contains(cell) {
        let o = m.origin();
        return err(
            source,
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
    // over terrain a radar's area is where it sees the UAV, which depends on the altitude: the
    // 3D lattice refuses every move out of a start (into a target) that a radar sees inside its
    // area, so that a start in terrain shadow inside the 2D circle (a UAV replanning in flight
    // under a masked radar) is planned from, not refused
    // in risk mode the radar areas may be entered, so a start or a target may lie in one
    if let Some(i) = s.radars.iter().position(|r| {
        s.terrain.is_none()
            && !s.threat.risk()
            && pt.dist2(Point::new(r.center[0], r.center[1])) < r.radius * r.radius
    }) {
        return err(
            source,
            field,
            format!(
                "[{}, {}] is inside the radar area of radar[{i}]",
                cell[0], cell[1]
            ),
        );
    }
    if let Some(i) = s
        .no_fly
        .iter()
        .position(|z| geom::point_in_polygon(pt, &z.points()))
    {
        let points = s.no_fly[i].points();
        let place = if points.contains(&pt) {
            "on a vertex of the boundary of"
        } else if geom::point_on_boundary(pt, &points) {
            "on an edge of the boundary of"
        } else {
            "inside"
        };
        return err(
            source,
            field,
            format!("[{}, {}] is {place} no_fly[{i}]", cell[0], cell[1]),
        );
    }
    Ok(())
}

pub(super) fn target(s: &Scenario, source: &str) -> Result<()> {
    endpoint(s, "target", s.target, source)?;
    if s.start == s.target {
        return err(
            source,
            "target",
            format!(
                "equals the start [{}, {}]: there is nothing to plan",
                s.start[0], s.start[1]
            ),
        );
    }
    Ok(())
}
