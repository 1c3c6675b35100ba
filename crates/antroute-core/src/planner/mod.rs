//! The planner interface and the result every planner returns. A planner produces a route; this
//! module measures it with the independent checker (`path::evaluate`) and assembles the result, so
//! all planners report the same fields computed the same way.

pub mod aco;
pub mod colony3d;
pub mod colony_planner;
pub mod graph;
pub mod grid;
pub mod hybrid;
mod lattice_colony;
pub mod lattice_search;
pub mod level_flight;
pub mod optimal;
pub mod pareto;
pub mod pareto3d;
pub mod pareto_report;
pub mod result;
pub mod risk_colony;
pub mod rrt;
mod rules;
pub mod schema;
mod time_limit;

use result::assemble;
pub use result::{ColonyReport, Outcome, PathSource, PlanResult, Status};
pub use rules::NON_FINITE;

use crate::error::{Error, Result};
use crate::executor::{IterationStats, Observer, Termination};
use crate::geom::Point;
use crate::path;
use crate::scenario::Scenario;
use crate::world::World;
use serde::Serialize;
use std::time::Instant;

/// Every planner, in the order the CLI's `--help` and `compare` list them: the one place a
/// planner is registered. The bindings (`_core.PLANNERS`, `_core.PLANNER_INFO`), the CLI and
/// `plan` all read it.
pub static PLANNERS: &[&dyn Planner] = &[
    &colony_planner::AntColony,
    &optimal::Optimal,
    &grid::Astar,
    &grid::ThetaStar,
    &hybrid::HybridAstar,
    &rrt::Rrt { star: false },
    &rrt::Rrt { star: true },
];

/// A planner: its name, what it is, and how its parameters are read. One value of it is
/// registered in `PLANNERS`; a new planner is a new implementation there, nothing else.
pub trait Planner: Sync {
    /// The name `plan` and the CLI take.
    fn name(&self) -> &'static str;
    /// One line on what it does, for `--help`.
    fn summary(&self) -> &'static str;
    /// Whether its result depends on the seed (comparisons then run several seeds).
    fn seeded(&self) -> bool;
    /// Its parameters from a JSON object laid over its defaults, validated: unknown keys and
    /// values out of range are refused, naming the parameter and what it allows.
    fn configure(&self, parameters: &serde_json::Value) -> Result<Box<dyn Configured>>;
}

/// A planner with its parameters resolved and validated, ready to run.
pub trait Configured {
    /// The parameters as they will run, defaults filled in.
    fn parameters(&self) -> serde_json::Value;
    /// What it promises about its routes; the checker verifies the promise.
    fn guarantee(&self) -> Guarantee;
    /// Estimated peak working memory of a plan on `world`, bytes.
    fn estimated_bytes(&self, world: &World) -> u64;
    /// The parameter to name and what to change when `estimated_bytes` is over the limit.
    fn memory_advice(&self, _world: &World) -> (&'static str, String) {
        ("map.cells", "use a coarser grid".to_string())
    }
    /// Refuses a plan on `world` over a limit before anything large is allocated; `stage` names
    /// it in the message. The memory limit by default.
    fn check_limits(&self, world: &World, stage: &str) -> Result<()> {
        check_memory(
            world,
            self.estimated_bytes(world),
            || self.memory_advice(world),
            stage,
        )
    }
    /// Whether it plans over the 3D lattice of a scenario with `[terrain]` (its routes then carry
    /// altitudes); a planner that does not flies level there (`level`: at `altitude_m`).
    fn plans_in_3d(&self) -> bool {
        false
    }
    /// Whether it plans in risk mode (`[threat] mode = "risk"`: radar areas open, the least
    /// detection within a budget); a planner that does not is refused there.
    fn plans_risk(&self) -> bool {
        false
    }
    /// How many times at most the planner reports to the observer (iterations, or rounds of
    /// work): the total of a progress bar; 0 when unknown (a search ends where it finds the
    /// target).
    fn rounds(&self) -> usize;
    /// The wall-clock limit its parameters set, seconds.
    fn time_limit_s(&self) -> Option<f64> {
        None
    }
    /// Plans on `world`, reporting to `observer` (every iteration, or every round of work);
    /// a time limit counts from `started`.
    fn plan(
        &self,
        world: &World,
        seed: u64,
        observer: &mut dyn Observer,
        started: Instant,
    ) -> Result<Outcome>;
    /// The outcome of a plan whose world's set-up was given up before the planner ran.
    fn given_up(&self, termination: Termination) -> Outcome {
        Outcome::of_route(None, self.parameters(), Some(termination))
    }
}

/// The names of `PLANNERS`, in order.
pub fn names() -> Vec<&'static str> {
    PLANNERS.iter().map(|p| p.name()).collect()
}

/// The registered planner called `name`.
pub fn find(name: &str) -> Result<&'static dyn Planner> {
    PLANNERS
        .iter()
        .copied()
        .find(|p| p.name() == name)
        .ok_or_else(|| unknown_planner(name))
}

/// The named planner with `parameters` read and validated.
pub fn configure(name: &str, parameters: &serde_json::Value) -> Result<Box<dyn Configured>> {
    level_flight::configure(find(name)?, parameters)
}

/// What a planner promises about the routes it returns; the checker verifies the promise, and a
/// route that breaks it is an internal error.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Guarantee {
    /// Every constraint, turns included.
    Feasible,
    /// Radar areas, no-fly zones and the map, but not the turn limit (heading-free planners).
    ClearOfThreats,
    /// Nothing (the paper's literal radar weighting).
    Nothing,
}

impl Guarantee {
    /// As the bindings spell it: `feasible`, `clear_of_threats` or `nothing`.
    pub fn as_str(self) -> &'static str {
        match self {
            Guarantee::Feasible => "feasible",
            Guarantee::ClearOfThreats => "clear_of_threats",
            Guarantee::Nothing => "nothing",
        }
    }
}

/// Reads a planner's parameters from a JSON object laid over `defaults`: keys not given keep
/// their default, values are checked against `rules`, unknown keys are refused with the nearest
/// known key as a suggestion.
pub(crate) fn parse_over<T: Serialize + serde::de::DeserializeOwned>(
    defaults: &T,
    value: &serde_json::Value,
    rules: &[rules::Rule<T>],
) -> Result<T> {
    let Some(given) = value.as_object() else {
        return Err(Error::parameter("", "parameters must be a JSON object"));
    };
    let mut merged = serde_json::to_value(defaults).expect("parameters serialise");
    let map = merged.as_object_mut().expect("parameters are an object");
    for (k, v) in given {
        map.insert(k.clone(), v.clone());
    }
    rules::check_json(rules, map)?;
    serde_path_to_error::deserialize(merged).map_err(|e| {
        Error::parameter(
            e.path().to_string(),
            crate::error::humanize(&e.inner().to_string()),
        )
    })
}

/// Expansions per round a search reports to its observer (`executor::Rounds`).
pub(crate) const EXPANSIONS_PER_ROUND: u64 = 1 << 12;

pub use crate::world::MAX_PLAN_BYTES;

/// Most cell-radar evaluations of the threat degree (eq. 1) the colony's set-up may make: it
/// finds the threat at every cell from the radars near it (`threat::near`: every radar on small
/// worlds), about 1.3 ns each (a 1024 x 1024 map with 10,000 radars: 1.0e10 of them were 13 s
/// before the cut-off; the limit about a minute).
pub const MAX_THREAT_EVALUATIONS: u64 = 50_000_000_000;

/// Bytes of one row of the colony's per-iteration figures, as the colony keeps it.
pub(crate) const ITERATION_ROW_BYTES: u64 = std::mem::size_of::<IterationStats>() as u64;

/// Refuses a stage whose working memory `need`, estimated from the map and the parameters, is
/// over `MAX_PLAN_BYTES`; `stage` names it (`planner `optimal``, or the certificate), `advice`
/// gives the parameter to name and what to change.
pub(crate) fn check_memory(
    world: &World,
    need: u64,
    advice: impl FnOnce() -> (&'static str, String),
    stage: &str,
) -> Result<()> {
    if need > MAX_PLAN_BYTES {
        let gib = |b: u64| b as f64 / f64::from(1u32 << 30);
        let (field, advice) = advice();
        return Err(Error::limit(
            &world.scenario.name,
            field,
            format!(
                "{stage} would need about {:.1} GiB on this {} x {} map (limit {:.0} GiB); {advice}",
                gib(need),
                world.lattice.cols,
                world.lattice.rows,
                gib(MAX_PLAN_BYTES),
            ),
        ));
    }
    Ok(())
}

/// Refuses a planner that does not plan in risk mode (`Configured::plans_risk`) on a world in
/// risk mode, naming the planners that do.
pub fn refuse_risk(world: &World, planner: &str, configured: &dyn Configured) -> Result<()> {
    if world.scenario.threat.risk() && !configured.plans_risk() {
        return Err(Error::scenario(
            &world.scenario.name,
            "threat.mode",
            format!(
                "planner `{planner}` does not plan in risk mode (mode = \"risk\"); plan with \
                 `optimal` (the route of the exact front the budget selects) or `aco` (that of \
                 the colonies' front), or set mode = \"forbid\""
            ),
        ));
    }
    Ok(())
}

/// Checks, before anything runs, that the certificate (`certify`: the `optimal` search) fits
/// the limits `optimal` itself has, so that a plan with it is refused at once rather than after
/// its own planner ran.
pub fn check_certify(world: &World) -> Result<()> {
    optimal::Optimal
        .configure(&serde_json::json!({}))?
        .check_limits(
            world,
            "planner `optimal` (the certificate, parameter `certify`)",
        )
}

/// Most rows of the per-iteration table a result keeps: a longer run keeps the first iteration,
/// every `per_iteration_every`-th and the last, so that the table (Figure 3 of the paper) stays
/// a few MB however many iterations ran.
pub const MAX_ITERATION_ROWS: usize = 10_000;

/// How many iterations one kept row of the per-iteration table stands for after `iterations`:
/// 1 up to `MAX_ITERATION_ROWS`, then the smallest stride that keeps at most that many rows.
pub fn iteration_stride(iterations: usize) -> usize {
    iterations.div_ceil(MAX_ITERATION_ROWS).max(1)
}

/// The rows of `rows` (iterations 1, 2, ...) a result keeps: all, or for a run over
/// `MAX_ITERATION_ROWS` iterations the first, every `stride`-th and the last.
fn thin_iterations(rows: Vec<IterationStats>, stride: usize) -> Vec<IterationStats> {
    if stride <= 1 {
        return rows;
    }
    let last = rows.last().map(|r| r.iteration);
    rows.into_iter()
        .filter(|r| r.iteration == 1 || r.iteration % stride == 0 || Some(r.iteration) == last)
        .collect()
}

/// The named planner's parameters with defaults filled in, after validation.
pub fn resolve_parameters(
    planner: &str,
    parameters: &serde_json::Value,
) -> Result<serde_json::Value> {
    Ok(configure(planner, parameters)?.parameters())
}

fn unknown_planner(name: &str) -> Error {
    Error::parameter(
        "planner",
        format!(
            "unknown planner `{name}`; choose one of {}",
            names().join(", ")
        ),
    )
}

/// Plans a route on `world` with the named planner. `parameters` is a JSON object of the planner's
/// parameters (unknown keys are refused; missing ones take their defaults).
pub fn plan(
    world: &World,
    planner: &str,
    parameters: &serde_json::Value,
    seed: u64,
    observer: &mut dyn Observer,
) -> Result<PlanResult> {
    plan_since(world, planner, parameters, seed, observer, Instant::now())
}

/// `plan`, with the time limit counted from `started`: before the world's set-up, when the
/// world was made for this plan (`World::within`), so that the limit covers it too.
pub fn plan_since(
    world: &World,
    planner: &str,
    parameters: &serde_json::Value,
    seed: u64,
    observer: &mut dyn Observer,
    started: Instant,
) -> Result<PlanResult> {
    let configured = configure(planner, parameters)?;
    refuse_risk(world, planner, configured.as_ref())?;
    configured.check_limits(world, &format!("planner `{planner}`"))?;
    let outcome = configured.plan(world, seed, observer, started)?;
    let elapsed_ms = started.elapsed().as_secs_f64() * 1e3;
    assemble(
        &*resolved_budget(world)?,
        &world.threats,
        planner,
        configured.guarantee(),
        seed,
        outcome,
        elapsed_ms,
    )
}

/// The scenario the checker measures a plan of `world` against: in risk mode a
/// `max_length_factor` budget resolved into `max_length_km` (the factor times the shortest
/// route that ignores the radars, found by the exact search), the factor kept for the
/// checker's message, so that a route over it is a budget violation like any other.
pub fn resolved_budget(world: &World) -> Result<std::borrow::Cow<'_, Scenario>> {
    let t = &world.scenario.threat;
    match (t.risk(), t.max_length_factor) {
        (true, Some(factor)) => {
            let mut s = world.scenario.clone();
            s.threat.max_length_km = pareto::shortest_cells(world, || true)?
                .map(|cells| factor * cells * world.scenario.map.cell_km);
            Ok(std::borrow::Cow::Owned(s))
        }
        _ => Ok(std::borrow::Cow::Borrowed(&world.scenario)),
    }
}

/// The result of a route a planner outside this registry found on `world` (a fleet planner's
/// member route): measured by the independent checkers as every plan's is, and refused as an
/// internal error when it breaks `guarantee`.
pub fn measured(
    world: &World,
    planner: &str,
    guarantee: Guarantee,
    seed: u64,
    outcome: Outcome,
    elapsed_ms: f64,
) -> Result<PlanResult> {
    assemble(
        &world.scenario,
        &world.threats,
        planner,
        guarantee,
        seed,
        outcome,
        elapsed_ms,
    )
}

/// The result of a plan whose world's set-up (`World::within`) was given up before the planner
/// ran, for `termination` (the time limit, or a stop): no route and, for the colony, 0
/// iterations, as when the colony's own set-up is given up.
pub fn given_up(
    scenario: &Scenario,
    planner: &str,
    parameters: &serde_json::Value,
    seed: u64,
    termination: Termination,
    started: Instant,
) -> Result<PlanResult> {
    let configured = configure(planner, parameters)?;
    let outcome = configured.given_up(termination);
    let elapsed_ms = started.elapsed().as_secs_f64() * 1e3;
    let threats = crate::threat::ThreatField::new(scenario);
    assemble(
        scenario,
        &threats,
        planner,
        configured.guarantee(),
        seed,
        outcome,
        elapsed_ms,
    )
}

/// Adds the proven lattice optimum and the gap to it (`--certify`); in risk mode the optimum
/// is the exact front's point the budget selects, and the risk gap is added beside the length
/// gap (`optimal_detection`, `detection_gap`). With no lattice route the
/// optimum stays empty and `optimal_status` says `no_path`: the exact search proves there is none.
/// The optimum is the world's graph's (`graph::optimum`, as `optimal` plans it), measured as a
/// result is (`graph::Route::length_km`: over `[terrain]` the 3D checker's 3D length), so that the
/// gap compares two lengths.
pub fn certify(world: &World, result: &mut PlanResult) -> Result<()> {
    let graph = graph::Graph::of(&world.scenario)?;
    match graph::optimum(world, &graph, || true)?.route() {
        Some(route) => {
            let km = route.length_km(world, &graph)?;
            result.optimal_length_km = Some(km);
            result.optimal_status = Some(Status::Found);
            result.optimality_gap = result.length_km.map(|l| l / km - 1.0);
            if world.scenario.threat.risk() && world.scenario.terrain.is_none() {
                // the optimum's detection as the checker measures it, as the route's is
                let best = path::evaluate(&world.scenario, &world.threats, &route.waypoints);
                result.optimal_detection = Some(best.detection);
                result.detection_gap = result.detection.map(|d| d - best.detection);
            }
        }
        None => result.optimal_status = Some(Status::NoPath),
    }
    Ok(())
}

/// Adds the flyable trajectory of the route and the continuous lower bound (`--trajectory`).
/// Refused with a `LimitError` naming the tangent graph when it would be too large; when
/// `budget` runs out (the run's time limit, a stop) first, the result keeps its route and says
/// in `warnings` that it has no trajectory.
pub fn add_trajectory(
    world: &World,
    result: &mut PlanResult,
    budget: Option<&crate::executor::Budget>,
) -> Result<()> {
    if world.blocked().is_some() {
        return Err(Error::scenario(
            &world.scenario.name,
            "obstacles",
            "a flyable trajectory is not made around obstacle rasters (yet): plan without \
             --trajectory",
        ));
    }
    let km = world.scenario.map.cell_km;
    let computed = (|| -> Result<()> {
        result.bound_length_km =
            crate::continuous::try_bound_length(world, budget)?.map(|l| l * km);
        if result.waypoints.len() >= 2 {
            let route: Vec<Point> = result
                .waypoints
                .iter()
                .map(|w| Point::new(w[0], w[1]))
                .collect();
            let t = crate::continuous::try_trajectory(world, &route, budget)?;
            if !t.clear {
                result
                    .warnings
                    .push(not_clear_warning(&t, result.altitudes_m.is_some()));
            }
            result.trajectory_length_km = Some(t.length_km);
            result.trajectory = Some(t);
        }
        Ok(())
    })();
    match computed {
        // the run's time limit (or a stop) passed while the trajectory was made: the route
        // stands, without the trajectory, and the result says why
        Err(e) if budget.is_some_and(|b| b.spent().is_some()) => {
            result.bound_length_km = None;
            result.warnings.push(format!("no trajectory: {e}"));
            Ok(())
        }
        other => other,
    }
}

/// The warning of a trajectory that is not clear: the route's waypoints, not the trajectory, are
/// the path to fly (and what an export writes by default). Over terrain the trajectory is drawn
/// in the plane, without altitudes, so it is checked against the radars' 2D circles.
fn not_clear_warning(t: &crate::continuous::Trajectory, in_3d: bool) -> String {
    let areas = if in_3d {
        "a radar's 2D circle (the trajectory carries no altitude, so terrain masking is not \
         counted)"
    } else {
        "a radar area"
    };
    format!(
        "the flyable trajectory ({}) is not clear: it enters {areas} or a no-fly zone, or leaves \
         the map; fly the route's waypoints (an export writes them by default)",
        t.source
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_long_run_keeps_the_first_every_stride_th_and_the_last_iteration() {
        let row = |iteration| IterationStats {
            iteration,
            steps: 1,
            arrived: 1,
            best_length_cells: None,
            mean_length_cells: None,
            best_so_far_cells: None,
        };
        assert_eq!(iteration_stride(MAX_ITERATION_ROWS), 1);
        assert_eq!(iteration_stride(MAX_ITERATION_ROWS + 1), 2);
        assert_eq!(iteration_stride(1_000_000), 100);
        let kept = thin_iterations((1..=25_001).map(row).collect(), iteration_stride(25_001));
        let numbers: Vec<usize> = kept.iter().map(|r| r.iteration).collect();
        assert_eq!(&numbers[..3], &[1, 3, 6]);
        assert_eq!(numbers.last(), Some(&25_001));
        assert!(numbers.len() <= MAX_ITERATION_ROWS);
        // a run stopped early keeps its last row too
        let kept = thin_iterations((1..=7).map(row).collect(), 3);
        let numbers: Vec<usize> = kept.iter().map(|r| r.iteration).collect();
        assert_eq!(numbers, vec![1, 3, 6, 7]);
    }
}
