//! The planner interface and the result every planner returns. A planner produces a route; this
//! module measures it with the independent checker (`path::evaluate`) and assembles the result, so
//! all planners report the same fields computed the same way.

pub mod aco;
pub mod colony3d;
pub mod grid;
pub mod hybrid;
pub mod lattice;
mod lattice_colony;
pub mod level;
pub mod rrt;
mod rules;
pub mod search;
mod team;

pub use rules::NON_FINITE;

use crate::error::{Error, Result};
use crate::executor::{IterationStats, Observer, Termination};
use crate::geom::Point;
use crate::path::{self, RouteMetrics};
use crate::scenario::Scenario;
use crate::world::World;
use serde::Serialize;
use std::time::Instant;

/// Every planner, in the order the CLI's `--help` and `compare` list them: the one place a
/// planner is registered. The bindings (`_core.PLANNERS`, `_core.PLANNER_INFO`), the CLI and
/// `plan` all read it.
pub static PLANNERS: &[&dyn Planner] = &[
    &aco::AntColony,
    &lattice::Optimal,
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
    level::configure(find(name)?, parameters)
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

/// Whether a route was found.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    Found,
    NoPath,
}

/// Where the ant colony's route came from (paper section 1, contribution 2).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum PathSource {
    /// Following the highest pheromone from the start.
    Pheromone,
    /// The shortest route an ant walked (the pheromone trail looped or dead-ended).
    BestAnt,
}

/// Figures only the ant colony has (the paper's Table 8 and Figure 3).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ColonyReport {
    pub path_source: Option<PathSource>,
    /// Length of the colony's own route (before any local improvement), cells.
    pub colony_length_cells: Option<f64>,
    /// Length after the local improvement, cells, when it ran.
    pub refined_length_cells: Option<f64>,
    /// Pheromone resets on stagnation (`mmas`).
    pub restarts: usize,
    pub steps_total: u64,
    pub steps_first_iteration: u64,
    pub iterations: usize,
    pub ants: usize,
    pub termination: Termination,
    /// Threads the ants walked on.
    pub threads: usize,
    pub per_iteration: Vec<IterationStats>,
}

/// What a planner hands back before it is measured.
pub struct Outcome {
    /// The route in cell units, start to target, or None for no route.
    pub route: Option<Vec<Point>>,
    /// The resolved parameters, defaults filled in.
    pub parameters: serde_json::Value,
    pub colony: Option<ColonyReport>,
    /// Final pheromone per cell, row-major from the lower-left cell.
    pub pheromone: Option<Vec<f64>>,
    /// Why a planner other than the colony (which reports its own) ended early: the observer
    /// stopped it; None when it ran to its end.
    pub termination: Option<Termination>,
    /// The altitude of every waypoint, m AMSL, for a route planned in 3D (over `[terrain]`).
    pub altitudes_m: Option<Vec<f64>>,
}

impl Outcome {
    /// The outcome of a planner without colony figures.
    pub fn of_route(
        route: Option<Vec<Point>>,
        parameters: serde_json::Value,
        termination: Option<Termination>,
    ) -> Self {
        Outcome {
            route,
            parameters,
            colony: None,
            pheromone: None,
            termination,
            altitudes_m: None,
        }
    }
}

/// A planned route with its metrics: the JSON result of `antroute plan`.
#[derive(Debug, Clone, Serialize)]
pub struct PlanResult {
    pub scenario: String,
    /// The whole scenario, so that a result file can be exported or replotted on its own.
    pub scenario_definition: crate::Scenario,
    pub planner: String,
    pub status: Status,
    pub feasible: bool,
    pub length_km: Option<f64>,
    pub length_cells: Option<f64>,
    /// Waypoints in cell units, start to target.
    pub waypoints: Vec<[f64; 2]>,
    /// The same waypoints in km from cell coordinate (0, 0).
    pub waypoints_km: Vec<[f64; 2]>,
    pub headings_deg: Vec<f64>,
    pub max_turn_deg: Option<f64>,
    pub turn_violations: usize,
    pub threat_violations: usize,
    pub no_fly_violations: usize,
    pub bounds_violations: usize,
    pub min_clearance_km: Option<f64>,
    pub exposure: Option<f64>,
    pub path_source: Option<PathSource>,
    pub colony_length_cells: Option<f64>,
    pub refined_length_cells: Option<f64>,
    pub restarts: Option<usize>,
    pub steps_total: Option<u64>,
    pub steps_first_iteration: Option<u64>,
    pub iterations: Option<usize>,
    pub ants: Option<usize>,
    pub termination: Option<Termination>,
    /// Threads the plan ran on: the colony's walkers (`threads = 0` lets the engine choose, see
    /// `aco::AcoParams::threads`), 1 for every other planner.
    pub threads: usize,
    pub seed: u64,
    pub parameters: serde_json::Value,
    /// Planning time inside the engine, ms.
    pub elapsed_ms: f64,
    pub r_min_km: f64,
    pub cell_km: f64,
    pub turn_limit_deg: f64,
    pub warnings: Vec<String>,
    /// Iterations per row of `per_iteration`: 1, or for a run of more than
    /// `MAX_ITERATION_ROWS` iterations the stride of the rows kept (the first iteration, every
    /// stride-th and the last; `iteration` in each row says which it is). Not in the JSON when 1.
    #[serde(skip_serializing_if = "is_one")]
    pub per_iteration_every: usize,
    pub per_iteration: Vec<IterationStats>,
    /// Largest final pheromone value (the "pheromone strength" of the paper's Table 1).
    pub pheromone_max: Option<f64>,
    /// With `certify`: the proven lattice optimum, km (none when `optimal_status` is `no_path`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub optimal_length_km: Option<f64>,
    /// With `certify`: `found` with the optimum above, or `no_path` when the exact search proved
    /// that no lattice route exists.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub optimal_status: Option<Status>,
    /// With `certify`: length / optimum - 1 (negative for continuous planners that leave the lattice).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub optimality_gap: Option<f64>,
    /// With `trajectory`: the flyable trajectory of the route.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub trajectory: Option<crate::continuous::Trajectory>,
    /// With `trajectory`: its length, km.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub trajectory_length_km: Option<f64>,
    /// With `trajectory`: the shortest path keeping out of the radar circles, no turn limit, km.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub bound_length_km: Option<f64>,
    /// 3D results (a scenario with `[terrain]`): the altitude of every waypoint, m AMSL. In a 3D
    /// result `length_km` and `length_cells` are the 3D length, `threat_violations` counts the
    /// legs inside a radar's area where the radar sees them, and `exposure` is the masked
    /// threat's line integral (the 3D checker's, `space3d::check`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub altitudes_m: Option<Vec<f64>>,
    /// 3D: the height above ground of every waypoint, m.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub agl_m: Option<Vec<f64>>,
    /// 3D: the lowest and the mean height above ground over every leg's samples, m.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub min_agl_m: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mean_agl_m: Option<f64>,
    /// 3D: radars whose 2D circle the route enters where terrain hides it from them.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub masked_crossings: Option<usize>,
    /// 3D: legs below `min_clearance_m` above the ground, steeper than `climb_angle_deg`, above
    /// the ceiling.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub clearance_violations: Option<usize>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub climb_violations: Option<usize>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ceiling_violations: Option<usize>,
    /// Pheromone per cell (row-major, row 0 at the bottom); not part of the JSON.
    #[serde(skip)]
    pub pheromone: Option<Vec<f64>>,
    #[serde(skip)]
    pub metrics: Option<RouteMetrics>,
}

fn is_one(n: &usize) -> bool {
    *n == 1
}

impl PlanResult {
    /// The result as one JSON object.
    pub fn to_json(&self) -> String {
        serde_json::to_string(self).expect("a plan result always serialises")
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
/// finds the threat at every cell from every radar, cells x radars of them, about 1.3 ns each
/// (a 1024 x 1024 map with 10,000 radars: 1.0e10 of them, 13 s; the limit about a minute).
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

/// Checks, before anything runs, that the certificate (`certify`: the `optimal` search) fits
/// the limits `optimal` itself has, so that a plan with it is refused at once rather than after
/// its own planner ran.
pub fn check_certify(world: &World) -> Result<()> {
    lattice::Optimal
        .configure(&serde_json::json!({}))?
        .check_limits(world, "planner `optimal` (the certificate, --certify)")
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

/// Planners without parameters accept only an empty object.
pub(crate) fn no_parameters(parameters: &serde_json::Value) -> Result<()> {
    match parameters.as_object() {
        Some(map) if !map.is_empty() => {
            let key = map.keys().next().cloned().unwrap_or_default();
            Err(Error::parameter(
                key.clone(),
                format!("unknown key `{key}`: this planner takes no parameters"),
            ))
        }
        _ => Ok(()),
    }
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
    configured.check_limits(world, &format!("planner `{planner}`"))?;
    let outcome = configured.plan(world, seed, observer, started)?;
    let elapsed_ms = started.elapsed().as_secs_f64() * 1e3;
    assemble(
        &world.scenario,
        &world.threats,
        planner,
        configured.guarantee(),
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

/// Adds the proven lattice optimum and the gap to it (`--certify`). With no lattice route the
/// optimum stays empty and `optimal_status` says `no_path`: the exact search proves there is none.
/// On a scenario with `[terrain]` the optimum is the 3D lattice's (`space3d::optimal`), its 3D
/// length, and the gap that of the result's 3D length.
pub fn certify(world: &World, result: &mut PlanResult) -> Result<()> {
    if let Some(setup) = crate::space3d::Setup3d::from_scenario(&world.scenario)? {
        match crate::space3d::optimal(world, &setup, || true)? {
            crate::space3d::Planned3d::Found(route) => {
                let v = crate::space3d::verify(world, &setup, &route)?;
                let km = v.check.length_km;
                result.optimal_length_km = Some(km);
                result.optimal_status = Some(Status::Found);
                result.optimality_gap = result.length_km.map(|l| l / km - 1.0);
            }
            _ => result.optimal_status = Some(Status::NoPath),
        }
        return Ok(());
    }
    match lattice::shortest_route(world, None) {
        Some((_, cells)) => {
            let km = cells * world.scenario.map.cell_km;
            result.optimal_length_km = Some(km);
            result.optimal_status = Some(Status::Found);
            result.optimality_gap = result.length_km.map(|l| l / km - 1.0);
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

fn assemble(
    s: &Scenario,
    threats: &crate::threat::ThreatField,
    planner: &str,
    guarantee: Guarantee,
    seed: u64,
    outcome: Outcome,
    elapsed_ms: f64,
) -> Result<PlanResult> {
    // a route over terrain is measured by both checkers, 2D and 3D (`space3d::measure`)
    let measured3d = match (&outcome.route, &outcome.altitudes_m) {
        (Some(route), Some(altitudes)) => {
            let Some(setup) = crate::space3d::Setup3d::from_scenario(s)? else {
                return Err(Error::Internal(format!(
                    "planner `{planner}` returned altitudes on a scenario without [terrain]"
                )));
            };
            Some(crate::space3d::measure(
                s, threats, &setup, route, altitudes,
            )?)
        }
        (Some(_), None) if s.terrain.is_some() => {
            return Err(Error::Internal(format!(
                "planner `{planner}` returned a route without altitudes on a scenario with \
                 [terrain]"
            )));
        }
        _ => None,
    };
    let metrics = match &measured3d {
        Some(v) => Some(v.metrics.clone()),
        None => outcome
            .route
            .as_ref()
            .map(|r| path::evaluate(s, threats, r)),
    };
    if let Some(v) = &measured3d {
        let m = &v.metrics;
        let kept = match guarantee {
            Guarantee::Feasible => v.feasible(),
            // a heading-free planner flying level over terrain: all but the turn limit
            Guarantee::ClearOfThreats => {
                m.endpoints_ok
                    && m.no_fly_violations == 0
                    && m.bounds_violations == 0
                    && v.check.feasible()
            }
            Guarantee::Nothing => true,
        };
        if !kept {
            return Err(crate::space3d::rejected(planner, v));
        }
    }
    let kept = |m: &RouteMetrics| match guarantee {
        Guarantee::Feasible => m.feasible(),
        Guarantee::ClearOfThreats => {
            m.endpoints_ok
                && m.threat_violations == 0
                && m.no_fly_violations == 0
                && m.bounds_violations == 0
        }
        Guarantee::Nothing => true,
    };
    if measured3d.is_none()
        && let Some(m) = &metrics
        && !kept(m)
    {
        return Err(Error::Internal(format!(
            "planner `{planner}` returned a route that breaks its guarantee ({guarantee:?}): {m:?}"
        )));
    }
    let check3d = measured3d.as_ref().map(|v| &v.check);
    let waypoints: Vec<[f64; 2]> = outcome
        .route
        .as_deref()
        .unwrap_or_default()
        .iter()
        .map(|p| [p.x, p.y])
        .collect();
    let km = s.map.cell_km;
    let colony = outcome.colony;
    let stride = colony
        .as_ref()
        .map_or(1, |c| iteration_stride(c.iterations));
    Ok(PlanResult {
        scenario: s.name.clone(),
        scenario_definition: s.clone(),
        planner: planner.to_string(),
        status: if metrics.is_some() {
            Status::Found
        } else {
            Status::NoPath
        },
        feasible: match &measured3d {
            Some(v) => v.feasible(),
            None => metrics.as_ref().is_some_and(RouteMetrics::feasible),
        },
        length_km: match check3d {
            Some(c) => Some(c.length_km),
            None => metrics.as_ref().map(|m| m.length_km),
        },
        length_cells: match check3d {
            Some(c) => Some(c.length_km / km),
            None => metrics.as_ref().map(|m| m.length_cells),
        },
        waypoints_km: waypoints.iter().map(|w| [w[0] * km, w[1] * km]).collect(),
        waypoints,
        headings_deg: metrics
            .as_ref()
            .map(|m| m.headings_deg.clone())
            .unwrap_or_default(),
        max_turn_deg: metrics.as_ref().map(|m| m.max_turn_deg),
        turn_violations: metrics.as_ref().map_or(0, |m| m.turn_violations),
        threat_violations: match check3d {
            Some(c) => c.threat_violations,
            None => metrics.as_ref().map_or(0, |m| m.threat_violations),
        },
        no_fly_violations: metrics.as_ref().map_or(0, |m| m.no_fly_violations),
        bounds_violations: metrics.as_ref().map_or(0, |m| m.bounds_violations),
        min_clearance_km: metrics.as_ref().and_then(|m| m.min_clearance_km),
        exposure: match check3d {
            Some(c) => Some(c.exposure),
            None => metrics.as_ref().map(|m| m.exposure),
        },
        path_source: colony.as_ref().and_then(|c| c.path_source),
        colony_length_cells: colony.as_ref().and_then(|c| c.colony_length_cells),
        refined_length_cells: colony.as_ref().and_then(|c| c.refined_length_cells),
        restarts: colony.as_ref().map(|c| c.restarts),
        steps_total: colony.as_ref().map(|c| c.steps_total),
        steps_first_iteration: colony.as_ref().map(|c| c.steps_first_iteration),
        iterations: colony.as_ref().map(|c| c.iterations),
        ants: colony.as_ref().map(|c| c.ants),
        termination: colony
            .as_ref()
            .map(|c| c.termination)
            .or(outcome.termination),
        threads: colony.as_ref().map_or(1, |c| c.threads),
        seed,
        parameters: outcome.parameters,
        elapsed_ms,
        r_min_km: s.uav.r_min_km(),
        cell_km: km,
        turn_limit_deg: s.uav.turn_limit_deg,
        warnings: s.warnings(),
        per_iteration_every: stride,
        per_iteration: colony
            .map(|c| thin_iterations(c.per_iteration, stride))
            .unwrap_or_default(),
        pheromone_max: outcome
            .pheromone
            .as_ref()
            .map(|p| p.iter().copied().fold(0.0, f64::max)),
        optimal_length_km: None,
        optimal_status: None,
        optimality_gap: None,
        trajectory: None,
        trajectory_length_km: None,
        bound_length_km: None,
        altitudes_m: check3d.map(|c| c.altitudes_m.clone()),
        agl_m: check3d.map(|c| c.agl_m.clone()),
        min_agl_m: check3d.map(|c| c.min_agl_m),
        mean_agl_m: check3d.map(|c| c.mean_agl_m),
        masked_crossings: check3d.map(|c| c.masked_crossings),
        clearance_violations: check3d.map(|c| c.clearance_violations),
        climb_violations: check3d.map(|c| c.climb_violations),
        ceiling_violations: check3d.map(|c| c.ceiling_violations),
        pheromone: outcome.pheromone,
        metrics,
    })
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
