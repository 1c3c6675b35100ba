//! The 2D planners over terrain (docs/guide/terrain.md): the flat-world baseline that shows what terrain
//! masking buys. A planner that does not plan over the 3D lattice flies level at `altitude_m`
//! (default: the lowest altitude clear of all terrain) through the 2D world of that altitude,
//! derived once per altitude and kept with the world's facts: the scenario without its terrain
//! and radars, whose moves and segments keep out of the ground closer than `min_clearance_m`
//! below the flight and of each radar's area at that altitude (`space3d::level_obstacles`). Its route
//! carries the altitude at every waypoint, so the result is measured by the 3D checker.

use crate::error::{Error, Result, num};
use crate::executor::{Observer, Termination};
use crate::geom::Point;
use crate::planner::{Configured, Guarantee, Outcome, Planner};
use crate::scenario::ALTITUDE_RANGE_M;
use crate::scenario::default_ceiling_m;
use crate::space3d::{self, Setup3d, level_obstacles::LevelObstacles};
use crate::world::{Footprint, World};
use std::sync::Arc;
use std::time::Instant;

/// The parameter that fixes a 2D planner's altitude over terrain.
pub const ALTITUDE_KEY: &str = "altitude_m";

/// `planner` configured with `parameters`: a 2D planner is wrapped so that it flies level over
/// terrain (`altitude_m` is read here, the rest by the planner); a planner over the 3D lattice
/// chooses its own altitudes and refuses `altitude_m`.
pub(crate) fn configure(
    planner: &dyn Planner,
    parameters: &serde_json::Value,
) -> Result<Box<dyn Configured>> {
    let mut rest = parameters.clone();
    let altitude_m = match rest.as_object_mut().and_then(|m| m.remove(ALTITUDE_KEY)) {
        None | Some(serde_json::Value::Null) => None,
        Some(v) => Some(altitude_of(&v)?),
    };
    let inner = planner.configure(&rest)?;
    if inner.plans_in_3d() {
        if altitude_m.is_some() {
            return Err(Error::parameter(
                ALTITUDE_KEY,
                format!(
                    "planner `{}` chooses its altitudes over the 3D lattice; altitude_m fixes \
                     the altitude of the 2D planners ({}) over terrain",
                    planner.name(),
                    level_planners().join(", ")
                ),
            ));
        }
        return Ok(inner);
    }
    Ok(Box::new(Level { inner, altitude_m }))
}

/// The planners that fly level over terrain, for messages.
fn level_planners() -> Vec<&'static str> {
    crate::planner::PLANNERS
        .iter()
        .filter(|p| {
            p.configure(&serde_json::json!({}))
                .is_ok_and(|c| !c.plans_in_3d())
        })
        .map(|p| p.name())
        .collect()
}

/// `altitude_m` read and checked: a number in `ALTITUDE_RANGE_M`.
fn altitude_of(v: &serde_json::Value) -> Result<f64> {
    let (lo, hi) = ALTITUDE_RANGE_M;
    match v.as_f64() {
        Some(z) if z.is_finite() && (lo..=hi).contains(&z) => Ok(z),
        _ => Err(Error::parameter(
            ALTITUDE_KEY,
            format!(
                "must be a number from {} to {} m above sea level, got {v}",
                num(lo),
                num(hi)
            ),
        )),
    }
}

/// A 2D planner that flies level at `altitude_m` over terrain, and plans as itself without.
struct Level {
    inner: Box<dyn Configured>,
    /// None: the lowest altitude clear of all terrain (`default_altitude_m`).
    altitude_m: Option<f64>,
}

/// The 2D world of a level flight, kept with the world's facts (`World::cached`).
struct LevelWorld(World);

impl Footprint for LevelWorld {
    /// The move marks of its two lattices.
    fn footprint(&self) -> usize {
        self.0.lattice().cell_count() * 8
    }
}

/// The default altitude of a level flight, m AMSL: the lowest altitude layer clear of all
/// terrain (`scenario::default_ceiling_m`, the default ceiling), or the ceiling when that is
/// lower.
pub fn default_altitude_m(setup: &Setup3d, ceiling_m: f64) -> f64 {
    let t = &setup.terrain;
    let low = t
        .heights()
        .iter()
        .fold(f64::INFINITY, |m, &h| m.min(f64::from(h)));
    let p = &setup.params;
    default_ceiling_m(low, t.max_height(), p.min_clearance_m, p.altitude_step_m).min(ceiling_m)
}

/// The 2D world of `world`'s scenario flown at `altitude_m`: without its terrain, its radars and
/// the 3D keys, and with the level flight's obstacles (`LevelObstacles`).
fn level_world(world: &World, setup: &Setup3d, altitude_m: f64) -> Result<World> {
    let obstacles = LevelObstacles::new(world.scenario(), setup, altitude_m);
    let mut flat = world.scenario().flat_twin();
    flat.radars.clear();
    World::with_obstacles(flat, Arc::new(obstacles))
}

impl Level {
    /// The altitude of the flight over `world`'s terrain and the 2D world at it.
    fn world_at(&self, world: &World) -> Result<(f64, Arc<LevelWorld>)> {
        let s = world.scenario();
        let setup = Setup3d::from_scenario(s)?.expect("a scenario with [terrain]");
        let ceiling = space3d::ceiling_m(world, &setup)?;
        let altitude = self
            .altitude_m
            .unwrap_or_else(|| default_altitude_m(&setup, ceiling));
        if altitude > ceiling + 1e-6 {
            return Err(Error::parameter(
                ALTITUDE_KEY,
                format!(
                    "{} m is above the ceiling of scenario `{}`, {} m (uav.ceiling_m): use an \
                     altitude at most the ceiling",
                    num(altitude),
                    s.name,
                    num(ceiling)
                ),
            ));
        }
        let mut failed = None;
        let kept = world.cached(
            &format!("level world at {altitude:?} m"),
            || match level_world(world, &setup, altitude) {
                Ok(w) => Some(LevelWorld(w)),
                Err(e) => {
                    failed = Some(e);
                    None
                }
            },
        );
        match (kept, failed) {
            (Some(w), _) => Ok((altitude, w)),
            (None, Some(e)) => Err(e),
            (None, None) => Err(Error::Internal("the level world was not made".into())),
        }
    }

    fn with_altitude(&self, mut outcome: Outcome, altitude: f64) -> Outcome {
        if let Some(map) = outcome.parameters.as_object_mut() {
            map.insert(ALTITUDE_KEY.into(), serde_json::json!(altitude));
        }
        outcome.altitudes_m = outcome.route.as_ref().map(|r| vec![altitude; r.len()]);
        outcome
    }
}

impl Configured for Level {
    fn parameters(&self) -> serde_json::Value {
        let mut p = self.inner.parameters();
        if let (Some(z), Some(map)) = (self.altitude_m, p.as_object_mut()) {
            map.insert(ALTITUDE_KEY.into(), serde_json::json!(z));
        }
        p
    }

    fn guarantee(&self) -> Guarantee {
        self.inner.guarantee()
    }

    fn estimated_bytes(&self, world: &World) -> u64 {
        self.inner.estimated_bytes(world)
    }

    fn memory_advice(&self, world: &World) -> (&'static str, String) {
        self.inner.memory_advice(world)
    }

    fn check_limits(&self, world: &World, stage: &str) -> Result<()> {
        self.inner.check_limits(world, stage)
    }

    fn rounds(&self) -> usize {
        self.inner.rounds()
    }

    fn time_limit_s(&self) -> Option<f64> {
        self.inner.time_limit_s()
    }

    fn plan(
        &self,
        world: &World,
        seed: u64,
        observer: &mut dyn Observer,
        started: Instant,
    ) -> Result<Outcome> {
        if world.scenario().terrain.is_none() {
            if self.altitude_m.is_some() {
                return Err(Error::parameter(
                    ALTITUDE_KEY,
                    format!(
                        "scenario `{}` has no [terrain]: altitude_m fixes the altitude of a 2D \
                         planner over terrain",
                        world.scenario().name
                    ),
                ));
            }
            return self.inner.plan(world, seed, observer, started);
        }
        let (altitude, level) = self.world_at(world)?;
        let flat = &level.0;
        let s = flat.scenario();
        let at = |c: [i64; 2]| Point::new(c[0] as f64, c[1] as f64);
        // the start or the target inside an obstacle at this altitude: no route flies level here
        let blocked = flat.obstacles().is_some_and(|o| {
            o.blocks(at(s.start), at(s.start)) || o.blocks(at(s.target), at(s.target))
        });
        let outcome = if blocked {
            Outcome::of_route(None, self.inner.parameters(), None)
        } else {
            self.inner.plan(flat, seed, observer, started)?
        };
        Ok(self.with_altitude(outcome, altitude))
    }

    fn given_up(&self, termination: Termination) -> Outcome {
        let mut outcome = self.inner.given_up(termination);
        if let (Some(z), Some(map)) = (self.altitude_m, outcome.parameters.as_object_mut()) {
            map.insert(ALTITUDE_KEY.into(), serde_json::json!(z));
        }
        outcome
    }
}
