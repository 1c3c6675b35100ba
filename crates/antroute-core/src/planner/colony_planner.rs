//! The ant colony as a registered planner (`aco`): its parameters, memory estimate and limits,
//! and its plan over the world's graph (`graph::plan_colony`, the flat lattice or over
//! `[terrain]` the 3D one). The colony itself is `aco`, its 3D space `colony3d`; this module sits
//! above both.

use crate::error::{Error, Result};
use crate::executor::{Observer, Termination};
use crate::planner::aco::{AcoParams, RadarMode, no_iterations};
use crate::planner::graph::{Graph, plan_colony};
use crate::planner::{
    Configured, Guarantee, MAX_THREAT_EVALUATIONS, Outcome, Planner, check_memory,
};
use crate::world::World;
use std::time::Instant;

/// The ant colony as a planner (`aco`).
pub struct AntColony;

impl Planner for AntColony {
    fn name(&self) -> &'static str {
        "aco"
    }

    fn summary(&self) -> &'static str {
        "the ant colony: MAX-MIN with local improvement by default, the paper's with variant = paper"
    }

    fn seeded(&self) -> bool {
        true
    }

    fn configure(&self, parameters: &serde_json::Value) -> Result<Box<dyn Configured>> {
        Ok(Box::new(AcoParams::from_json(parameters)?))
    }
}

impl Configured for AcoParams {
    fn parameters(&self) -> serde_json::Value {
        serde_json::to_value(self).expect("parameters serialise")
    }

    fn guarantee(&self) -> Guarantee {
        match self.radar {
            RadarMode::Forbid => Guarantee::Feasible,
            RadarMode::Weigh => Guarantee::Nothing,
        }
    }

    /// What the space the colony walks allocates, and the colony over it: 2D's lattice
    /// (`lattice_colony::estimated_bytes`) or, over terrain, the 3D lattice's
    /// (`colony3d::estimated_bytes`).
    fn estimated_bytes(&self, world: &World) -> u64 {
        if world.scenario.terrain.is_some() {
            crate::planner::colony3d::estimated_bytes(world, self)
        } else {
            crate::planner::lattice_colony::estimated_bytes(world, self)
        }
    }

    fn memory_advice(&self, _world: &World) -> (&'static str, String) {
        (
            "map.cells",
            "use a coarser grid or pheromone = \"cell\"".to_string(),
        )
    }

    /// The memory limit, and the set-up's threat field (every cell against the radars it sums,
    /// `ThreatField::cell_evaluations`) within `MAX_THREAT_EVALUATIONS`; over terrain, the 3D lattice's limits too (its tables, and the
    /// exact search that proves the target reachable, as `optimal`'s), and its weights.
    fn check_limits(&self, world: &World, stage: &str) -> Result<()> {
        if world.scenario.terrain.is_some() {
            crate::planner::optimal::Optimal.check_limits(world, stage)?;
        }
        check_memory(
            world,
            self.estimated_bytes(world),
            || self.memory_advice(world),
            stage,
        )?;
        let cells = crate::threat::Cells {
            cols: world.lattice.cols,
            rows: world.lattice.rows,
            origin: world.lattice.origin,
        };
        let tolerance =
            world.scenario.threat.detection_at_radius * crate::threat::near::OMITTED_SHARE;
        let evaluations = world.threats.cell_evaluations(cells, tolerance);
        if evaluations > MAX_THREAT_EVALUATIONS {
            return Err(Error::limit(
                &world.scenario.name,
                "radar",
                format!(
                    "{stage}'s threat field (every cell against the radars near it) would take about \
                     {:.1e} evaluations on this {} x {} map with {} radars (limit {:.0e}, about a \
                     minute); use fewer radars or a coarser grid",
                    evaluations as f64,
                    world.lattice.cols,
                    world.lattice.rows,
                    world.threats.radars.len(),
                    MAX_THREAT_EVALUATIONS as f64
                ),
            ));
        }
        Ok(())
    }

    fn rounds(&self) -> usize {
        self.iterations
    }

    fn plans_in_3d(&self) -> bool {
        true
    }

    /// In risk mode its route is the budget's point of the colonies' front
    /// (`risk_colony::plan`).
    fn plans_risk(&self) -> bool {
        true
    }

    fn time_limit_s(&self) -> Option<f64> {
        self.time_limit_s
    }

    fn plan(
        &self,
        world: &World,
        seed: u64,
        observer: &mut dyn Observer,
        started: Instant,
    ) -> Result<Outcome> {
        plan(world, self.clone(), seed, observer, started)
    }

    fn given_up(&self, termination: Termination) -> Outcome {
        no_iterations(self, termination)
    }
}

/// Runs the colony on `world`'s graph (`Graph::of`) and returns its route, or no route when the
/// target is unreachable. `started` is when the plan began: a time limit counts from it, set-up
/// included.
pub fn plan(
    world: &World,
    params: AcoParams,
    seed: u64,
    observer: &mut dyn Observer,
    started: Instant,
) -> Result<Outcome> {
    if world.scenario.threat.risk() {
        return crate::planner::risk_colony::plan(world, &params, seed, observer, started);
    }
    let graph = Graph::of(&world.scenario)?;
    plan_colony(world, &graph, params, seed, observer, started, None, false)
        .map(|(outcome, _, _)| outcome)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn typed_parameters_are_validated_where_they_enter_the_colony() {
        let world = World::new(crate::presets::preset("paper-four-threats").unwrap());
        for (params, message) in [
            (
                AcoParams {
                    alpha: 1000.0,
                    ..AcoParams::default()
                },
                "parameter `alpha`: must be in [0, 20], got 1000",
            ),
            (
                AcoParams {
                    max_steps: Some(0),
                    ..AcoParams::default()
                },
                "parameter `max_steps`: must be a whole number from 1 to 4294967295 (empty = 4 x \
                 (columns + rows), or twice the shortest route where that is longer; for walk = \
                 \"wander\" 16 x that), got 0",
            ),
            (
                AcoParams {
                    q: 1e308,
                    ..AcoParams::default()
                },
                "parameter `q`: must be a positive finite number up to 1e100, got 1e308",
            ),
        ] {
            let e = plan(
                &world,
                params,
                0,
                &mut crate::executor::NoObserver,
                Instant::now(),
            )
            .map(|o| o.route)
            .unwrap_err();
            assert_eq!(e.to_string(), message);
        }
    }
}
