//! The planner interface and the result every planner returns. A planner produces a route; this
//! module measures it with the independent checker (`path::evaluate`) and assembles the result, so
//! all planners report the same fields computed the same way.

pub mod aco;
pub mod grid;
pub mod hybrid;
pub mod lattice;
pub mod rrt;
mod rules;
pub mod search;
mod team;

pub use rules::NON_FINITE;

use crate::error::{Error, Result};
use crate::executor::{IterationStats, Observer, Termination};
use crate::geom::Point;
use crate::path::{self, RouteMetrics};
use crate::world::World;
use serde::Serialize;
use std::time::Instant;

/// Names of the planners `plan` accepts.
pub const PLANNERS: &[&str] = &[
    "aco",
    "optimal",
    "astar",
    "theta-star",
    "hybrid-astar",
    "rrt",
    "rrt-star",
];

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
    /// What the planner promises about its route.
    pub guarantee: Guarantee,
    /// The resolved parameters, defaults filled in.
    pub parameters: serde_json::Value,
    pub colony: Option<ColonyReport>,
    /// Final pheromone per cell, row-major from the lower-left cell.
    pub pheromone: Option<Vec<f64>>,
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
    /// Pheromone per cell (row-major, row 0 at the bottom); not part of the JSON.
    #[serde(skip)]
    pub pheromone: Option<Vec<f64>>,
    #[serde(skip)]
    pub metrics: Option<RouteMetrics>,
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

/// Most working memory one plan may take, estimated before anything large is allocated.
pub const MAX_PLAN_BYTES: u64 = 4 << 30;

/// Estimated peak working memory of a plan, bytes: per-state arrays of the lattice searches, per-move
/// weights and pheromone of the colony.
fn estimated_bytes(world: &World, planner: &str, aco: Option<&aco::AcoParams>) -> u64 {
    let cells = world.lattice.cell_count() as u64;
    let states = cells * world.lattice.dirs.len() as u64;
    match (planner, aco) {
        // weights (f32), reachability (bool), per-cell scratch; pheromone: stored, tau^alpha,
        // and for the paper's rule the summed deposits; visit stamps (u32) of every lane of every
        // thread
        (_, Some(p)) => {
            let slots = match p.pheromone {
                aco::PheromoneOn::Cell => cells,
                aco::PheromoneOn::Move => states,
            };
            let threads = aco::threads_for(world, p) as u64;
            let per_slot = match p.variant {
                aco::Variant::Paper => 24,
                aco::Variant::Mmas => 16,
            };
            states * 5 + cells * 40 + slots * per_slot + cells * 4 * aco::LANES as u64 * threads
        }
        // cost (f64), parent (u32), closed (bool) per state, the open list, and the distance
        // to the target per cell
        ("optimal", _) => states * 13 + states * 8 + cells * 8,
        ("astar" | "theta-star", _) => cells * 8 * (13 + 8),
        _ => cells * 16,
    }
}

fn check_memory(world: &World, planner: &str, aco: Option<&aco::AcoParams>) -> Result<()> {
    let need = estimated_bytes(world, planner, aco);
    if need > MAX_PLAN_BYTES {
        let gib = |b: u64| b as f64 / f64::from(1u32 << 30);
        return Err(Error::limit(
            &world.scenario.name,
            "map.cells",
            format!(
                "planner `{planner}` would need about {:.1} GiB on this {} x {} map (limit {:.0} GiB); use a coarser grid{}",
                gib(need),
                world.lattice.cols,
                world.lattice.rows,
                gib(MAX_PLAN_BYTES),
                if aco.is_some() {
                    " or pheromone = \"cell\""
                } else {
                    ""
                }
            ),
        ));
    }
    Ok(())
}

/// The named planner's parameters with defaults filled in, after validation.
pub fn resolve_parameters(
    planner: &str,
    parameters: &serde_json::Value,
) -> Result<serde_json::Value> {
    match planner {
        "aco" => Ok(serde_json::to_value(aco::AcoParams::from_json(parameters)?)
            .expect("parameters serialise")),
        "optimal" | "astar" | "theta-star" => no_parameters(parameters),
        "hybrid-astar" => Ok(
            serde_json::to_value(hybrid::HybridParams::from_json(parameters)?)
                .expect("parameters serialise"),
        ),
        "rrt" | "rrt-star" => Ok(serde_json::to_value(rrt::RrtParams::from_json(parameters)?)
            .expect("parameters serialise")),
        other => Err(unknown_planner(other)),
    }
}

/// Planners without parameters accept only an empty object.
fn no_parameters(parameters: &serde_json::Value) -> Result<serde_json::Value> {
    match parameters.as_object() {
        Some(map) if !map.is_empty() => {
            let key = map.keys().next().cloned().unwrap_or_default();
            Err(Error::parameter(
                key.clone(),
                format!("unknown key `{key}`: this planner takes no parameters"),
            ))
        }
        _ => Ok(serde_json::json!({})),
    }
}

fn unknown_planner(name: &str) -> Error {
    Error::parameter(
        "planner",
        format!(
            "unknown planner `{name}`; choose one of {}",
            PLANNERS.join(", ")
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
    let started = Instant::now();
    let outcome = match planner {
        "aco" => {
            let params = aco::AcoParams::from_json(parameters)?;
            check_memory(world, planner, Some(&params))?;
            aco::plan(world, params, seed, observer, started)?
        }
        "optimal" => {
            no_parameters(parameters)?;
            check_memory(world, planner, None)?;
            lattice::plan_optimal(world)
        }
        "astar" => {
            no_parameters(parameters)?;
            check_memory(world, planner, None)?;
            grid::plan_astar(world)
        }
        "theta-star" => {
            no_parameters(parameters)?;
            check_memory(world, planner, None)?;
            grid::plan_theta_star(world)
        }
        "hybrid-astar" => hybrid::plan(world, hybrid::HybridParams::from_json(parameters)?),
        "rrt" => rrt::plan(world, rrt::RrtParams::from_json(parameters)?, seed, false),
        "rrt-star" => rrt::plan(world, rrt::RrtParams::from_json(parameters)?, seed, true),
        other => return Err(unknown_planner(other)),
    };
    let elapsed_ms = started.elapsed().as_secs_f64() * 1e3;
    assemble(world, planner, seed, outcome, elapsed_ms)
}

/// Adds the proven lattice optimum and the gap to it (`--certify`). With no lattice route the
/// optimum stays empty and `optimal_status` says `no_path`: the exact search proves there is none.
pub fn certify(world: &World, result: &mut PlanResult) {
    match lattice::shortest_route(world, None) {
        Some((_, cells)) => {
            let km = cells * world.scenario.map.cell_km;
            result.optimal_length_km = Some(km);
            result.optimal_status = Some(Status::Found);
            result.optimality_gap = result.length_km.map(|l| l / km - 1.0);
        }
        None => result.optimal_status = Some(Status::NoPath),
    }
}

/// Adds the flyable trajectory of the route and the continuous lower bound (`--trajectory`).
pub fn add_trajectory(world: &World, result: &mut PlanResult) {
    let km = world.scenario.map.cell_km;
    result.bound_length_km = crate::continuous::bound_length(world).map(|l| l * km);
    if result.waypoints.len() >= 2 {
        let route: Vec<Point> = result
            .waypoints
            .iter()
            .map(|w| Point::new(w[0], w[1]))
            .collect();
        let t = crate::continuous::trajectory(world, &route);
        result.trajectory_length_km = Some(t.length_km);
        result.trajectory = Some(t);
    }
}

fn assemble(
    world: &World,
    planner: &str,
    seed: u64,
    outcome: Outcome,
    elapsed_ms: f64,
) -> Result<PlanResult> {
    let s = &world.scenario;
    let metrics = outcome
        .route
        .as_ref()
        .map(|r| path::evaluate(s, &world.threats, r));
    let kept = |m: &RouteMetrics| match outcome.guarantee {
        Guarantee::Feasible => m.feasible(),
        Guarantee::ClearOfThreats => {
            m.endpoints_ok
                && m.threat_violations == 0
                && m.no_fly_violations == 0
                && m.bounds_violations == 0
        }
        Guarantee::Nothing => true,
    };
    if let Some(m) = &metrics
        && !kept(m)
    {
        return Err(Error::Internal(format!(
            "planner `{planner}` returned a route that breaks its guarantee ({:?}): {m:?}",
            outcome.guarantee
        )));
    }
    let waypoints: Vec<[f64; 2]> = outcome
        .route
        .as_deref()
        .unwrap_or_default()
        .iter()
        .map(|p| [p.x, p.y])
        .collect();
    let km = s.map.cell_km;
    let colony = outcome.colony;
    Ok(PlanResult {
        scenario: s.name.clone(),
        scenario_definition: s.clone(),
        planner: planner.to_string(),
        status: if metrics.is_some() {
            Status::Found
        } else {
            Status::NoPath
        },
        feasible: metrics.as_ref().is_some_and(RouteMetrics::feasible),
        length_km: metrics.as_ref().map(|m| m.length_km),
        length_cells: metrics.as_ref().map(|m| m.length_cells),
        waypoints_km: waypoints.iter().map(|w| [w[0] * km, w[1] * km]).collect(),
        waypoints,
        headings_deg: metrics
            .as_ref()
            .map(|m| m.headings_deg.clone())
            .unwrap_or_default(),
        max_turn_deg: metrics.as_ref().map(|m| m.max_turn_deg),
        turn_violations: metrics.as_ref().map_or(0, |m| m.turn_violations),
        threat_violations: metrics.as_ref().map_or(0, |m| m.threat_violations),
        no_fly_violations: metrics.as_ref().map_or(0, |m| m.no_fly_violations),
        bounds_violations: metrics.as_ref().map_or(0, |m| m.bounds_violations),
        min_clearance_km: metrics.as_ref().and_then(|m| m.min_clearance_km),
        exposure: metrics.as_ref().map(|m| m.exposure),
        path_source: colony.as_ref().and_then(|c| c.path_source),
        colony_length_cells: colony.as_ref().and_then(|c| c.colony_length_cells),
        refined_length_cells: colony.as_ref().and_then(|c| c.refined_length_cells),
        restarts: colony.as_ref().map(|c| c.restarts),
        steps_total: colony.as_ref().map(|c| c.steps_total),
        steps_first_iteration: colony.as_ref().map(|c| c.steps_first_iteration),
        iterations: colony.as_ref().map(|c| c.iterations),
        ants: colony.as_ref().map(|c| c.ants),
        termination: colony.as_ref().map(|c| c.termination),
        threads: colony.as_ref().map_or(1, |c| c.threads),
        seed,
        parameters: outcome.parameters,
        elapsed_ms,
        r_min_km: s.uav.r_min_km(),
        cell_km: km,
        turn_limit_deg: s.uav.turn_limit_deg,
        warnings: s.warnings(),
        per_iteration: colony.map(|c| c.per_iteration).unwrap_or_default(),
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
        pheromone: outcome.pheromone,
        metrics,
    })
}
