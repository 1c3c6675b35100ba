//! Planning in 3D over terrain (docs/guide/terrain.md): the (cell, heading, altitude layer) lattice as a second
//! state space beside the 2D one, so that `optimal` (`space::cheapest_route`) runs over it
//! unchanged, and the independent checker of 3D routes.
//!
//! - `params`: the altitude limits and the objective's weights, with the ground and the antenna
//!   heights (`Setup3d`), until the scenario carries them.
//! - `layers`: the altitude layers. `cost`: the objective, the one definition the planner and
//!   the checker share, and the sampling rule of a move.
//! - `level`: the obstacles of a level flight at a fixed altitude, for the 2D planners' baseline.
//! - `sight`: the planner's exact radar sight at a point (why not the masking surface: there);
//!   `shadow`: from it, the planner's exact test of a whole move against a radar's area.
//!   `lattice3d`: the state space and its move tables. `check`: the checker.
//! - `masked`: the planner's hazard of a 3D segment over the parts of it a radar sees (risk
//!   mode), from the same sight.

pub mod check;
pub mod cost;
pub mod lattice3d;
pub mod layers;
pub mod level_obstacles;
pub mod masked;
pub mod params;
pub mod shadow;
pub mod sight;

pub use check::{Check3d, check};
pub use lattice3d::Space3d;
pub use layers::Layers;
pub use params::{Params3d, Setup3d};

use crate::error::{Error, Result};
use crate::geom::Point;
use crate::path::{self, RouteMetrics};
use crate::scenario::Scenario;
use crate::search::Searched;
use crate::space::cheapest_route;
use crate::terrain::MaskSurface;
use crate::threat::ThreatField;
use crate::world::World;

/// A 3D route: waypoints in cell units with their altitudes (m AMSL), and its cost as the
/// planner found it.
#[derive(Debug, Clone, PartialEq)]
pub struct Route3d {
    pub waypoints: Vec<Point>,
    pub altitudes_m: Vec<f64>,
    pub cost: f64,
}

/// How a 3D `optimal` search ended.
#[derive(Debug, Clone, PartialEq)]
pub enum Planned3d {
    /// The cheapest route of the 3D lattice.
    Found(Route3d),
    /// No route of the 3D lattice keeps every constraint: the search proved it.
    NoPath,
    /// `expanded` said stop.
    Stopped,
}

/// The cheapest route of the 3D lattice of `world` under `setup` (`cheapest_route` over
/// `Space3d`), calling `expanded` after every expansion and stopping when it says false.
/// Refused before anything large is allocated when the set-up breaks a rule or a limit.
pub fn optimal(
    world: &World,
    setup: &Setup3d,
    expanded: impl FnMut() -> bool,
) -> Result<Planned3d> {
    let space = Space3d::new(world, setup)?;
    Ok(match cheapest_route(&space, expanded) {
        Searched::Found(states, cost) => {
            let (waypoints, altitudes_m) = space.route(&states);
            Planned3d::Found(Route3d {
                waypoints,
                altitudes_m,
                cost,
            })
        }
        Searched::NoPath => Planned3d::NoPath,
        Searched::Stopped => Planned3d::Stopped,
    })
}

/// The ceiling in force: `ceiling_m`, or the top layer when none is given.
pub fn ceiling_m(world: &World, setup: &Setup3d) -> Result<f64> {
    ceiling_of(world.scenario(), setup)
}

/// `ceiling_m` from the scenario alone.
pub(crate) fn ceiling_of(scenario: &Scenario, setup: &Setup3d) -> Result<f64> {
    let layers = Layers::of(&scenario.name, &setup.terrain, &setup.params)?;
    Ok(setup.params.ceiling_m.unwrap_or(layers.top()))
}

/// A route measured by both checkers: the 2D one (`path::evaluate`: turns, zones, map,
/// endpoints; its radar circles are no constraint in 3D) and the 3D one (`check`).
#[derive(Debug, Clone)]
pub struct Verified3d {
    pub metrics: RouteMetrics,
    pub check: Check3d,
}

impl Verified3d {
    /// True if the route keeps every constraint of the 3D problem.
    pub fn feasible(&self) -> bool {
        let m = &self.metrics;
        m.endpoints_ok
            && m.turn_violations == 0
            && m.no_fly_violations == 0
            && m.bounds_violations == 0
            && self.check.feasible()
    }

    /// What a route breaks, for a message.
    fn breaks(&self) -> String {
        let (m, c) = (&self.metrics, &self.check);
        format!(
            "endpoints ok {}, turn {}, no-fly {}, bounds {}, clearance {}, climb {}, ceiling {}, \
             radar {} violations",
            m.endpoints_ok,
            m.turn_violations,
            m.no_fly_violations,
            m.bounds_violations,
            c.clearance_violations,
            c.climb_violations,
            c.ceiling_violations,
            c.threat_violations
        )
    }
}

/// Measures a 3D route (waypoints in cell units, altitudes m AMSL) with the independent
/// checkers, from the scenario, its 2D threat field and the 3D set-up alone: what a result
/// reports and what `verify` judges. Refused only when the set-up's layers are (`Layers::of`).
pub fn measure(
    scenario: &Scenario,
    threats: &ThreatField,
    setup: &Setup3d,
    waypoints: &[Point],
    altitudes_m: &[f64],
) -> Result<Verified3d> {
    let metrics = path::evaluate(scenario, threats, waypoints);
    let ceiling = ceiling_of(scenario, setup)?;
    let check = check::check(scenario, setup, ceiling, waypoints, altitudes_m);
    Ok(Verified3d { metrics, check })
}

/// The error of a planner (`planner` names it) whose 3D route the checkers reject.
pub fn rejected(planner: &str, verified: &Verified3d) -> Error {
    Error::Internal(format!(
        "planner `{planner}` returned a 3D route that the checker rejects: {}",
        verified.breaks()
    ))
}

/// Measures a 3D route of `optimal` with the independent checkers; a route that they reject is
/// `Error::Internal`, naming what it breaks.
pub fn verify(world: &World, setup: &Setup3d, route: &Route3d) -> Result<Verified3d> {
    let verified = measure(
        world.scenario(),
        world.threats(),
        setup,
        &route.waypoints,
        &route.altitudes_m,
    )?;
    if !verified.feasible() {
        return Err(rejected("optimal", &verified));
    }
    Ok(verified)
}

/// For drawing (not planning: the planner traces exact rays, `sight`): each radar's lowest
/// visible altitude above every grid point, m AMSL (+inf beyond its radius), from
/// `terrain::MaskSurface`, radar-major then row-major from the lower-left grid point.
pub fn masking_altitudes(scenario: &Scenario, setup: &Setup3d) -> Result<Vec<f64>> {
    let frame = setup.terrain.frame();
    let mut out = Vec::with_capacity(scenario.radars.len() * frame.rows * frame.cols);
    for (i, (r, &h)) in scenario.radars.iter().zip(&setup.antenna_m).enumerate() {
        let center = Point::new(r.center[0], r.center[1]);
        let mask = MaskSurface::new(&scenario.name, i, &setup.terrain, center, h, r.radius)?;
        for j in 0..frame.rows {
            out.extend((0..frame.cols).map(|c| mask.lowest_visible(c, j)));
        }
    }
    Ok(out)
}
