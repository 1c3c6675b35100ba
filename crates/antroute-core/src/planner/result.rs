//! What a plan gives back: whether a route was found and how, the planner's own report
//! (`Outcome`), and the result a user reads (`PlanResult`), assembled from the outcome and the
//! independent checker's measurements.

use super::{Guarantee, iteration_stride, thin_iterations};
use crate::error::{Error, Result};
use crate::executor::{IterationStats, Termination};
use crate::geom::Point;
use crate::path::{self, RouteMetrics};
use crate::scenario::Scenario;
use serde::Serialize;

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
    /// What the run could not do as asked (fewer threads than asked, say), for the result's
    /// `warnings`.
    pub warnings: Vec<String>,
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
    /// The minimum turning radius the plan used, km (`r_min_paper_km` or `r_min_level_km`, as
    /// `turn_model` says).
    pub r_min_km: f64,
    /// Eq. (3)'s radius, v^2 / (n g), km.
    pub r_min_paper_km: f64,
    /// A level coordinated turn's radius, v^2 / (g sqrt(n^2 - 1)), km.
    pub r_min_level_km: f64,
    /// Which of the two the plan used.
    pub turn_model: crate::scenario::TurnModel,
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

pub(super) fn assemble(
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
        r_min_paper_km: s.uav.r_min_paper_km(),
        r_min_level_km: s.uav.r_min_level_km(),
        turn_model: s.uav.turn_model(),
        cell_km: km,
        turn_limit_deg: s.uav.turn_limit_deg,
        warnings: {
            let mut warnings = s.warnings();
            warnings.extend(colony.iter().flat_map(|c| c.warnings.iter().cloned()));
            warnings
        },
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
