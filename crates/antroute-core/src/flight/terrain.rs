//! What the flight does over terrain beyond the flat flight: the continuation of least exposure
//! over the 3D lattice (`exposure3d`) from the commit state.

use super::check::seen_by;
use super::exposure3d::{ExposureSpace3d, Seen};
use super::{Continuation, Flight};
use crate::error::Result;
use crate::geom::Point;
use crate::space3d::{Setup3d, Space3d};
use crate::world::World;
use std::time::Instant;

impl Flight {
    /// The continuation of least exposure over terrain from the route's point `c`: from its
    /// cell, the heading of the move into it and its altitude, over the 3D lattice of the world
    /// without radars, against every radar known now (`exposure3d`); with whether the 3D checker
    /// finds a known radar seeing it inside its area. None when even that cannot reach the target
    /// (or the world cannot take the state as a start: the UAV inside a no-fly zone).
    pub(super) fn least_exposure_3d(
        &self,
        setup: &Setup3d,
        c: usize,
        deadline: Instant,
    ) -> Result<Option<Continuation>> {
        let commit = self.track.points[c];
        let mut open = self.world.scenario().clone();
        open.radars.clear();
        open.start = [commit.x.round() as i64, commit.y.round() as i64];
        open.uav.start_heading_deg = Some(self.track.heading_into(c));
        open.uav.start_heading_range_deg = None;
        let Ok(world) = World::try_new(open) else {
            return Ok(None);
        };
        let mut free = setup.clone();
        free.antenna_m.clear();
        free.params.start_alt_m = self.track.alts.as_ref().map(|z| z[c]);
        let space = Space3d::new(&world, &free)?;
        let active: Vec<_> = self
            .radars
            .iter()
            .filter(|k| k.until_km.is_infinite())
            .map(|k| &k.threat)
            .collect();
        let seen: Vec<Seen> = active
            .iter()
            .map(|r| {
                let center = Point::new(r.center[0], r.center[1]);
                Seen {
                    center,
                    z: setup.antenna_altitude_m(center, r.height_m()),
                    area: self.base.radar_area_radius(r),
                }
            })
            .collect();
        let Some((route, alts)) = ExposureSpace3d::new(&space, &free, &seen).route(deadline) else {
            return Ok(None);
        };
        let exposed = active
            .iter()
            .any(|r| seen_by(&self.base, setup, r, &route, &alts) > 0);
        Ok(Some((route, Some(alts), exposed)))
    }
}

/// Measures a 3D route a replanner returned (`name` names it) with the independent checkers on
/// `world` and `setup`: a route they reject is `Error::Internal`, naming what it breaks.
pub(super) fn verified(
    world: &World,
    setup: &Setup3d,
    name: &str,
    route: &[Point],
    alts: &[f64],
) -> Result<()> {
    let v = crate::space3d::measure(world.scenario(), world.threats(), setup, route, alts)?;
    if !v.feasible() {
        return Err(crate::space3d::rejected(name, &v));
    }
    Ok(())
}
