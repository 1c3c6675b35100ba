//! Which motion graph a world plans on, decided in one place (`Graph::of`): the flat (cell,
//! heading) lattice, or over `[terrain]` the (cell, heading, altitude layer) lattice with its 3D
//! set-up. Everything that runs "on the world's lattice" takes a `Graph` and dispatches here, once:
//! the exact optimum (`optimum`, which `optimal`, the certificate, the flight's replanner and the
//! flight's optimum all call) and the ant colony (`plan_colony`, which the planner `aco` and the
//! flight's replanner call). A new graph is a new variant here, with no change at a call site.
//!
//! The colony's 3D space (`colony3d`) is built on the colony (`aco`); this module sits above both,
//! so that neither needs the other.

use crate::error::Result;
use crate::executor::Observer;
use crate::geom::Point;
use crate::planner::Outcome;
use crate::planner::aco::{AcoParams, ColonySpace, plan_warm};
use crate::planner::colony3d::{self, Colony3d};
use crate::planner::lattice_search::shortest_route_observed;
use crate::scenario::Scenario;
use crate::search::Searched;
use crate::space3d::{self, Layers, Planned3d, Setup3d, Space3d, lattice3d};
use crate::world::World;
use std::time::Instant;

/// The motion graph a world plans on.
#[derive(Debug, Clone)]
pub enum Graph {
    /// The (cell, heading) lattice of the map (`lattice_search::LatticeSpace`).
    Flat,
    /// Over `[terrain]`: the (cell, heading, altitude layer) lattice (`space3d::Space3d`) of this
    /// set-up (the ground, the antennas, the altitude limits).
    Terrain(Box<Setup3d>),
}

impl Graph {
    /// The graph of `scenario`: the terrain lattice exactly when it has `[terrain]` (refused as
    /// `Setup3d::from_scenario` refuses it), else the flat one. The one place that decides.
    pub fn of(scenario: &Scenario) -> Result<Graph> {
        Ok(match Setup3d::from_scenario(scenario)? {
            Some(setup) => Graph::Terrain(Box::new(setup)),
            None => Graph::Flat,
        })
    }

    /// Refuses a graph whose set-up breaks a rule: over terrain, the 3D set-up's keys and its
    /// layer count (`Setup3d::validate`, `Layers::of`); the flat lattice has none of its own.
    pub fn check(&self, world: &World) -> Result<()> {
        self.layer_count(world).map(|_| ())
    }

    /// The altitude layers of the graph's lattice: 1 flat, over terrain its set-up's (refused as
    /// `check` refuses it).
    fn layer_count(&self, world: &World) -> Result<usize> {
        let Graph::Terrain(setup) = self else {
            return Ok(1);
        };
        let s = world.scenario();
        setup.validate(s)?;
        Ok(Layers::of(&s.name, &setup.terrain, &setup.params)?.count)
    }

    /// Estimated peak working memory of the exact search (`optimum`) on this graph, bytes: on the
    /// flat lattice cost (f64), parent (u32), closed (bool) per state, the open list, and the
    /// distance to the target per cell; over terrain the 3D lattice's
    /// (`space3d::lattice3d::estimated_bytes`; 0 when its layers are refused, which `check`
    /// reports).
    pub fn search_bytes(&self, world: &World) -> u64 {
        if let Graph::Terrain(_) = self {
            return self
                .layer_count(world)
                .map_or(0, |n| lattice3d::estimated_bytes(world, n));
        }
        let cells = world.lattice.cell_count() as u64;
        let states = cells * world.lattice.dirs.len() as u64;
        states * 13 + states * 8 + cells * 8
    }

    /// The parameter to name and what to change when `search_bytes` is over the limit.
    pub fn memory_advice(&self) -> (&'static str, String) {
        match self {
            Graph::Flat => ("map.cells", "use a coarser grid".to_string()),
            Graph::Terrain(_) => (
                "uav.altitude_step_m",
                "use a larger altitude_step_m, a lower ceiling_m or a coarser grid".to_string(),
            ),
        }
    }

    /// The 3D set-up of a terrain graph (None on the flat one).
    pub fn setup(&self) -> Option<&Setup3d> {
        match self {
            Graph::Flat => None,
            Graph::Terrain(setup) => Some(setup),
        }
    }

    /// The 3D set-up of a terrain graph, to change as the world does (a flight's commit state).
    pub fn setup_mut(&mut self) -> Option<&mut Setup3d> {
        match self {
            Graph::Flat => None,
            Graph::Terrain(setup) => Some(setup),
        }
    }
}

/// The proven optimum of a graph: the shortest route of the flat lattice, the cheapest of the
/// terrain lattice.
#[derive(Debug, Clone, PartialEq)]
pub struct Route {
    /// Start to target, cell units.
    pub waypoints: Vec<Point>,
    /// Over terrain: the altitude of every waypoint, m AMSL.
    pub altitudes_m: Option<Vec<f64>>,
    /// What the search minimised: the length in cells (flat), the objective (terrain:
    /// `space3d::cost`, its 3D length in km only while both cost weights are 0).
    pub cost: f64,
}

/// How the exact search for the optimum ended.
#[derive(Debug, Clone, PartialEq)]
pub enum Optimum {
    Found(Route),
    /// No route of the graph keeps every constraint: the search proved it.
    NoPath,
    /// `expanded` said stop.
    Stopped,
}

impl Optimum {
    /// The optimum's route, if found.
    pub fn route(self) -> Option<Route> {
        match self {
            Optimum::Found(route) => Some(route),
            Optimum::NoPath | Optimum::Stopped => None,
        }
    }
}

/// The optimum of `world` on `graph` (`space::cheapest_route` over the graph's space), calling
/// `expanded` after every expansion and stopping when it says false. Over terrain it is refused
/// before anything large is allocated when the set-up breaks a rule or a limit.
pub fn optimum(world: &World, graph: &Graph, expanded: impl FnMut() -> bool) -> Result<Optimum> {
    Ok(match graph {
        // risk mode: the route of the exact front its budget selects
        Graph::Flat if world.scenario().threat.risk() => {
            match crate::planner::pareto::budget_route(world, expanded)? {
                Some(Some(p)) => Optimum::Found(Route {
                    waypoints: p.waypoints,
                    altitudes_m: None,
                    cost: p.length_cells,
                }),
                Some(None) => Optimum::NoPath,
                None => Optimum::Stopped,
            }
        }
        Graph::Flat => match shortest_route_observed(world, None, expanded) {
            Searched::Found(cells, length) => Optimum::Found(Route {
                waypoints: cells.iter().map(|&c| world.lattice.point(c)).collect(),
                altitudes_m: None,
                cost: length,
            }),
            Searched::NoPath => Optimum::NoPath,
            Searched::Stopped => Optimum::Stopped,
        },
        Graph::Terrain(setup) => match space3d::optimal(world, setup, expanded)? {
            Planned3d::Found(r) => Optimum::Found(Route {
                waypoints: r.waypoints,
                altitudes_m: Some(r.altitudes_m),
                cost: r.cost,
            }),
            Planned3d::NoPath => Optimum::NoPath,
            Planned3d::Stopped => Optimum::Stopped,
        },
    })
}

impl Route {
    /// The length of the optimum as the independent checker measures it, km: the ground
    /// length on the flat lattice, the 3D checker's 3D length over terrain (a route it rejects
    /// is `Error::Internal`). What a result's `length_km` is, so that a gap to it compares
    /// lengths.
    pub fn length_km(&self, world: &World, graph: &Graph) -> Result<f64> {
        match (graph, &self.altitudes_m) {
            (Graph::Terrain(setup), Some(altitudes)) => {
                let v = space3d::measure(
                    world.scenario(),
                    world.threats(),
                    setup,
                    &self.waypoints,
                    altitudes,
                )?;
                if !v.feasible() {
                    return Err(space3d::rejected("optimal", &v));
                }
                Ok(v.check.length_km)
            }
            _ => Ok(self.cost * world.scenario().map.cell_km),
        }
    }
}

/// What a colony run gives back: its outcome, the trail it leaves when asked to hand it back
/// (None when no colony ran), and the node count of the space it ran over.
pub type ColonyRun = (Outcome, Option<Vec<f64>>, usize);

/// Runs the ant colony on `world` over `graph`: the flat lattice (`World` as the colony's space)
/// or the terrain lattice (`colony3d::Colony3d`, its `delta` filled in with its default), its
/// trail starting from `warm` and handed back when `hand_back` (`aco::plan_warm`).
#[allow(clippy::too_many_arguments)]
pub fn plan_colony(
    world: &World,
    graph: &Graph,
    mut params: AcoParams,
    seed: u64,
    observer: &mut dyn Observer,
    started: Instant,
    warm: Option<&[f64]>,
    hand_back: bool,
) -> Result<ColonyRun> {
    fn run<S: ColonySpace<D>, const D: usize>(
        space: &S,
        params: AcoParams,
        seed: u64,
        observer: &mut dyn Observer,
        started: Instant,
        warm: Option<&[f64]>,
        hand_back: bool,
    ) -> Result<ColonyRun> {
        let (outcome, trail) =
            plan_warm::<S, D>(space, params, seed, observer, started, warm, hand_back)?;
        Ok((outcome, trail, space.node_count()))
    }
    match graph {
        Graph::Flat => run::<World, 16>(world, params, seed, observer, started, warm, hand_back),
        Graph::Terrain(setup) => {
            colony3d::check_params(&params)?;
            let space = Space3d::new(world, setup)?;
            let delta = params.delta.unwrap_or(colony3d::DEFAULT_DELTA);
            params.delta = Some(delta);
            let colony = Colony3d::new(world, &space, setup.key(), delta);
            run::<Colony3d<'_>, { colony3d::SLOTS_3D }>(
                &colony, params, seed, observer, started, warm, hand_back,
            )
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_optimum_over_terrain_is_measured_by_the_3d_checker_not_by_its_cost() {
        let s = crate::presets::preset("terrain-ridge").unwrap();
        let world = World::new(s.clone());
        // a cost weight makes the objective more than the 3D length
        let Graph::Terrain(mut setup) = Graph::of(&s).unwrap() else {
            panic!("terrain-ridge has [terrain]");
        };
        setup.params.altitude_weight = 0.001;
        let graph = Graph::Terrain(setup);
        let route = optimum(&world, &graph, || true).unwrap().route().unwrap();
        let setup = graph.setup().unwrap();
        let z = route.altitudes_m.as_deref().unwrap();
        let checked = space3d::measure(&s, world.threats(), setup, &route.waypoints, z).unwrap();
        let length = route.length_km(&world, &graph).unwrap();
        assert_eq!(length, checked.check.length_km);
        assert!(route.cost > length + 1e-6, "{} vs {length}", route.cost);
    }

    #[test]
    fn the_flat_optimum_is_its_length_in_cells_times_the_cell_size() {
        let s = crate::presets::preset("paper-four-threats").unwrap();
        let world = World::new(s.clone());
        let graph = Graph::of(&s).unwrap();
        assert!(graph.setup().is_none());
        let route = optimum(&world, &graph, || true).unwrap().route().unwrap();
        let (_, cells) = crate::planner::lattice_search::shortest_route(&world, None).unwrap();
        assert_eq!(route.cost, cells);
        assert_eq!(
            route.length_km(&world, &graph).unwrap(),
            cells * s.map.cell_km
        );
        assert_eq!(route.altitudes_m, None);
    }
}
