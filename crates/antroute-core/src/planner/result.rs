//! What a plan gives back: whether a route was found and how, the planner's own report
//! (`Outcome`), and the result a user reads (`PlanResult`), assembled from the outcome and the
//! independent checker's measurements.

use super::graph::Graph;
use super::{Guarantee, iteration_stride, thin_iterations};
use crate::error::{Error, Result};
use crate::executor::{IterationStats, Termination};
use crate::geom::Point;
use crate::path::{self, RouteMetrics};
use crate::scenario::Scenario;
use crate::space3d::{self, Check3d, Verified3d};
use crate::threat::ThreatField;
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
    /// Seconds from the start at every waypoint, flown at `uav.speed_kmh` along the route's
    /// legs (3D legs over terrain); in a fleet, from the fleet's start at the member's speed.
    pub time_s: Vec<f64>,
    pub headings_deg: Vec<f64>,
    pub max_turn_deg: Option<f64>,
    pub turn_violations: usize,
    pub threat_violations: usize,
    pub no_fly_violations: usize,
    pub bounds_violations: usize,
    pub min_clearance_km: Option<f64>,
    pub exposure: Option<f64>,
    /// The probability that some radar detects the UAV along the route (`threat::risk`:
    /// each radar scans every `scan_s` seconds, a scan at d detects with P = C / d^4), the
    /// checker's; over terrain the 3D checker's, where the terrain lets the radar see the UAV,
    /// at the slant distance from its antenna (`space3d::Check3d::detection`).
    pub detection: Option<f64>,
    /// Each radar's own detection probability along the route.
    pub detection_by_radar: Option<Vec<f64>>,
    /// The discrete form over the radars' scans at 0, scan_s, 2 scan_s, ... s.
    pub detection_scans: Option<f64>,
    /// In risk mode: the budgets (length, detection) the route breaks.
    pub budget_violations: usize,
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
    /// With `certify` in risk mode: the detection probability of the optimum (the exact
    /// front's point the budget selects), and the route's detection less it (the risk gap at
    /// the budget: positive when the route is more likely seen; `optimality_gap` is then the
    /// length gap).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub optimal_detection: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub detection_gap: Option<f64>,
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

/// The time at every waypoint of a route flown at `speed_kmh` from time 0, s: the distance flown
/// so far (each leg straight, in 3D where `altitudes_m` are given) over the speed.
pub fn times_along(
    waypoints_km: &[[f64; 2]],
    altitudes_m: Option<&[f64]>,
    speed_kmh: f64,
) -> Vec<f64> {
    let points: Vec<[f64; 3]> = waypoints_km
        .iter()
        .enumerate()
        .map(|(i, w)| [w[0], w[1], altitudes_m.map_or(0.0, |a| a[i] / 1000.0)])
        .collect();
    crate::geom::flown_3d(&points)
        .into_iter()
        .map(|km| km * 3600.0 / speed_kmh)
        .collect()
}

/// The result of `outcome`, the plan of `planner` on `s` (its 2D threat field `threats`): its
/// route measured by the independent checkers (`Measured`), refused as an internal error when it
/// breaks the planner's `guarantee`.
pub(super) fn assemble(
    s: &Scenario,
    threats: &ThreatField,
    planner: &str,
    guarantee: Guarantee,
    seed: u64,
    outcome: Outcome,
    elapsed_ms: f64,
) -> Result<PlanResult> {
    let measured = match &outcome.route {
        Some(route) => {
            let m = Measured::of(s, threats, planner, route, outcome.altitudes_m.as_deref())?;
            m.check_guarantee(planner, guarantee)?;
            Some(m)
        }
        None => None,
    };
    let mut result = PlanResult::bare(s, planner, seed, outcome.parameters, elapsed_ms);
    result.termination = outcome.termination;
    if let (Some(route), Some(m)) = (&outcome.route, measured) {
        result.add_route(route, m);
    }
    if let Some(colony) = outcome.colony {
        result.add_colony(colony);
    }
    result.pheromone_max = outcome
        .pheromone
        .as_ref()
        .map(|p| p.iter().copied().fold(0.0, f64::max));
    result.pheromone = outcome.pheromone;
    Ok(result)
}

/// A route as the independent checkers measure it: the 2D checker's metrics (`path::evaluate`)
/// on the flat lattice; over `[terrain]` both checkers', 2D and 3D (`space3d::measure`), where
/// the 2D radar circles are no constraint.
enum Measured {
    Flat(RouteMetrics),
    Terrain(Verified3d),
}

impl Measured {
    /// Measures `route` (with `altitudes`, m AMSL, exactly when the scenario's graph is the
    /// terrain one: else the planner is at fault, an internal error).
    fn of(
        s: &Scenario,
        threats: &ThreatField,
        planner: &str,
        route: &[Point],
        altitudes: Option<&[f64]>,
    ) -> Result<Measured> {
        match (Graph::of(s)?, altitudes) {
            (Graph::Flat, None) => Ok(Measured::Flat(path::evaluate(s, threats, route))),
            (Graph::Terrain(setup), Some(z)) => Ok(Measured::Terrain(space3d::measure(
                s, threats, &setup, route, z,
            )?)),
            (Graph::Flat, Some(_)) => Err(Error::Internal(format!(
                "planner `{planner}` returned altitudes on a scenario without [terrain]"
            ))),
            (Graph::Terrain(_), None) => Err(Error::Internal(format!(
                "planner `{planner}` returned a route without altitudes on a scenario with \
                 [terrain]"
            ))),
        }
    }

    /// The 2D checker's metrics (over terrain, its turns, zones, map and endpoints count).
    fn metrics(&self) -> &RouteMetrics {
        match self {
            Measured::Flat(m) => m,
            Measured::Terrain(v) => &v.metrics,
        }
    }

    /// The 3D checker's measures, over terrain.
    fn check3d(&self) -> Option<&Check3d> {
        match self {
            Measured::Flat(_) => None,
            Measured::Terrain(v) => Some(&v.check),
        }
    }

    /// Clear of every radar area (on the flat lattice its circle; over terrain where the radar
    /// sees the route) and, over terrain, above the ground clearance, within the climb angle and
    /// below the ceiling.
    fn clear(&self) -> bool {
        match self {
            Measured::Flat(m) => m.threat_violations == 0,
            Measured::Terrain(v) => v.check.feasible(),
        }
    }

    /// Whether the route keeps what `guarantee` promises: the one test of a guarantee, in 2D and
    /// in 3D. `Guarantee::Feasible` is the one definition of a feasible route: every constraint.
    fn keeps(&self, guarantee: Guarantee) -> bool {
        let m = self.metrics();
        let clear =
            m.endpoints_ok && m.no_fly_violations == 0 && m.bounds_violations == 0 && self.clear();
        match guarantee {
            Guarantee::Feasible => clear && m.turn_violations == 0,
            // a heading-free planner (over terrain flying level): all but the turn limit
            Guarantee::ClearOfThreats => clear,
            Guarantee::Nothing => true,
        }
    }

    /// True if the route keeps every constraint, and in risk mode its budget (which no
    /// planner's guarantee covers: a colony's front may not reach it).
    fn feasible(&self) -> bool {
        self.keeps(Guarantee::Feasible) && self.metrics().budget_violations == 0
    }

    /// Refuses, as an internal error naming what it breaks, a route of `planner` that breaks
    /// its `guarantee`.
    fn check_guarantee(&self, planner: &str, guarantee: Guarantee) -> Result<()> {
        if self.keeps(guarantee) {
            return Ok(());
        }
        Err(match self {
            Measured::Terrain(v) => space3d::rejected(planner, v),
            Measured::Flat(m) => Error::Internal(format!(
                "planner `{planner}` returned a route that breaks its guarantee ({guarantee:?}): \
                 {m:?}"
            )),
        })
    }
}

impl PlanResult {
    /// The result of a plan of `planner` on `s` that found no route and has no colony figures:
    /// what every result starts from.
    pub(super) fn bare(
        s: &Scenario,
        planner: &str,
        seed: u64,
        parameters: serde_json::Value,
        elapsed_ms: f64,
    ) -> PlanResult {
        PlanResult {
            scenario: s.name.clone(),
            scenario_definition: s.clone(),
            planner: planner.to_string(),
            status: Status::NoPath,
            feasible: false,
            length_km: None,
            length_cells: None,
            waypoints: Vec::new(),
            waypoints_km: Vec::new(),
            time_s: Vec::new(),
            headings_deg: Vec::new(),
            max_turn_deg: None,
            turn_violations: 0,
            threat_violations: 0,
            no_fly_violations: 0,
            bounds_violations: 0,
            min_clearance_km: None,
            exposure: None,
            detection: None,
            detection_by_radar: None,
            detection_scans: None,
            budget_violations: 0,
            path_source: None,
            colony_length_cells: None,
            refined_length_cells: None,
            restarts: None,
            steps_total: None,
            steps_first_iteration: None,
            iterations: None,
            ants: None,
            termination: None,
            threads: 1,
            seed,
            parameters,
            elapsed_ms,
            r_min_km: s.uav.r_min_km(),
            r_min_paper_km: s.uav.r_min_paper_km(),
            r_min_level_km: s.uav.r_min_level_km(),
            turn_model: s.uav.turn_model(),
            cell_km: s.map.cell_km,
            turn_limit_deg: s.uav.turn_limit_deg,
            warnings: s.warnings(),
            per_iteration_every: 1,
            per_iteration: Vec::new(),
            pheromone_max: None,
            optimal_length_km: None,
            optimal_status: None,
            optimality_gap: None,
            optimal_detection: None,
            detection_gap: None,
            trajectory: None,
            trajectory_length_km: None,
            bound_length_km: None,
            altitudes_m: None,
            agl_m: None,
            min_agl_m: None,
            mean_agl_m: None,
            masked_crossings: None,
            clearance_violations: None,
            climb_violations: None,
            ceiling_violations: None,
            pheromone: None,
            metrics: None,
        }
    }

    /// Adds the found `route` and its measures: over terrain the length, the radar violations
    /// and the exposure are the 3D checker's, with its 3D figures.
    fn add_route(&mut self, route: &[Point], measured: Measured) {
        let km = self.cell_km;
        self.status = Status::Found;
        self.feasible = measured.feasible();
        self.waypoints = route.iter().map(|p| [p.x, p.y]).collect();
        self.waypoints_km = self
            .waypoints
            .iter()
            .map(|w| [w[0] * km, w[1] * km])
            .collect();
        let m = measured.metrics();
        self.headings_deg = m.headings_deg.clone();
        self.max_turn_deg = Some(m.max_turn_deg);
        self.turn_violations = m.turn_violations;
        self.no_fly_violations = m.no_fly_violations;
        self.bounds_violations = m.bounds_violations;
        self.min_clearance_km = m.min_clearance_km;
        match measured.check3d() {
            None => {
                self.length_km = Some(m.length_km);
                self.length_cells = Some(m.length_cells);
                self.threat_violations = m.threat_violations;
                self.exposure = Some(m.exposure);
                self.detection = Some(m.detection);
                self.detection_by_radar = Some(m.detection_by_radar.clone());
                self.detection_scans = m.detection_scans;
                self.budget_violations = m.budget_violations;
            }
            Some(c) => {
                self.length_km = Some(c.length_km);
                self.length_cells = Some(c.length_km / km);
                self.threat_violations = c.threat_violations;
                self.exposure = Some(c.exposure);
                self.detection = Some(c.detection);
                self.detection_by_radar = Some(c.detection_by_radar.clone());
                self.detection_scans = c.detection_scans;
                self.altitudes_m = Some(c.altitudes_m.clone());
                self.agl_m = Some(c.agl_m.clone());
                self.min_agl_m = Some(c.min_agl_m);
                self.mean_agl_m = Some(c.mean_agl_m);
                self.masked_crossings = Some(c.masked_crossings);
                self.clearance_violations = Some(c.clearance_violations);
                self.climb_violations = Some(c.climb_violations);
                self.ceiling_violations = Some(c.ceiling_violations);
            }
        }
        self.metrics = Some(match measured {
            Measured::Flat(m) => m,
            Measured::Terrain(v) => v.metrics,
        });
        self.time_s = times_along(
            &self.waypoints_km,
            self.altitudes_m.as_deref(),
            self.scenario_definition.uav.speed_kmh,
        );
    }

    /// Adds the colony's figures (its termination over the planner's, its warnings after the
    /// scenario's, its per-iteration rows thinned to `MAX_ITERATION_ROWS`).
    fn add_colony(&mut self, colony: ColonyReport) {
        let stride = iteration_stride(colony.iterations);
        self.path_source = colony.path_source;
        self.colony_length_cells = colony.colony_length_cells;
        self.refined_length_cells = colony.refined_length_cells;
        self.restarts = Some(colony.restarts);
        self.steps_total = Some(colony.steps_total);
        self.steps_first_iteration = Some(colony.steps_first_iteration);
        self.iterations = Some(colony.iterations);
        self.ants = Some(colony.ants);
        self.termination = Some(colony.termination);
        self.threads = colony.threads;
        self.warnings.extend(colony.warnings);
        self.per_iteration_every = stride;
        self.per_iteration = thin_iterations(colony.per_iteration, stride);
    }
}
