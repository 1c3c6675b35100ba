//! The `optimal` planner: the certificate. It plans on the world's graph (`graph::optimum`, the
//! (cell, heading) lattice or over `[terrain]` the 3D one): no lattice route that obeys the
//! constraints is shorter than what it returns, and `no_path` from it proves that none exists.

use crate::error::Result;
use crate::executor::{Observer, Rounds};
use crate::planner::graph::{Graph, optimum};
use crate::planner::{Configured, EXPANSIONS_PER_ROUND, Guarantee, Outcome, Planner};
use crate::world::World;
use std::time::Instant;

/// The `optimal` planner: A* over all (cell, heading) states, the certificate of the others.
pub struct Optimal;

impl Planner for Optimal {
    fn name(&self) -> &'static str {
        "optimal"
    }

    fn summary(&self) -> &'static str {
        "the proven shortest lattice route under every constraint (A* over (cell, heading); over [terrain], (cell, heading, altitude layer))"
    }

    fn seeded(&self) -> bool {
        false
    }

    fn configure(&self, parameters: &serde_json::Value) -> Result<Box<dyn Configured>> {
        let limit = super::time_limit::TimeLimit::from_json(parameters)?;
        Ok(Box::new(super::time_limit::Timed {
            inner: Optimal,
            limit,
        }))
    }
}

impl Configured for Optimal {
    fn parameters(&self) -> serde_json::Value {
        serde_json::json!({})
    }

    fn guarantee(&self) -> Guarantee {
        Guarantee::Feasible
    }

    fn plans_in_3d(&self) -> bool {
        true
    }

    /// In risk mode its route is the exact front's that the budget selects (`pareto`).
    fn plans_risk(&self) -> bool {
        true
    }

    /// The exact search's on the world's graph (`Graph::search_bytes`; 0 when its set-up is
    /// refused, which `check_limits` reports).
    fn estimated_bytes(&self, world: &World) -> u64 {
        Graph::of(world.scenario()).map_or(0, |graph| graph.search_bytes(world))
    }

    /// The graph's (`Graph::memory_advice`; a refused graph has no estimate, so is never over
    /// the limit).
    fn memory_advice(&self, world: &World) -> (&'static str, String) {
        Graph::of(world.scenario())
            .map_or_else(|_| Graph::Flat.memory_advice(), |g| g.memory_advice())
    }

    /// The graph's own refusals (over terrain, the 3D set-up's keys and layer count,
    /// `Graph::check`) come first, then the memory limit.
    fn check_limits(&self, world: &World, stage: &str) -> Result<()> {
        let graph = Graph::of(world.scenario())?;
        graph.check(world)?;
        crate::planner::check_memory(
            world,
            graph.search_bytes(world),
            || graph.memory_advice(),
            stage,
        )
    }

    fn rounds(&self) -> usize {
        0
    }

    /// Without a time limit (the configured planner's is `Timed`'s).
    fn plan(
        &self,
        world: &World,
        seed: u64,
        observer: &mut dyn Observer,
        _started: Instant,
    ) -> Result<Outcome> {
        super::time_limit::PlansUntil::plan_until(self, world, seed, observer, None)
    }
}

impl super::time_limit::PlansUntil for Optimal {
    fn plan_until(
        &self,
        world: &World,
        _seed: u64,
        observer: &mut dyn Observer,
        deadline: Option<Instant>,
    ) -> Result<Outcome> {
        let mut rounds = Rounds::until(observer, EXPANSIONS_PER_ROUND, deadline);
        let graph = Graph::of(world.scenario())?;
        let found = optimum(world, &graph, || rounds.tick(|| None))?.route();
        let (route, altitudes_m) = match found {
            Some(r) => (Some(r.waypoints), r.altitudes_m),
            None => (None, None),
        };
        let mut outcome = Outcome::of_route(route, serde_json::json!({}), rounds.termination());
        outcome.altitudes_m = altitudes_m;
        Ok(outcome)
    }
}
