//! What `antroute pareto` reports: the exact front of a world (`pareto::front`), every point
//! measured again by the independent checker (`path::evaluate`: its length, detection and
//! exposure are the checker's, not the search's), its knee, and where the paper's forbid-mode
//! route (the shortest route that keeps out of every radar area) lies beside it.

use crate::error::{Error, Result};
use crate::executor::{Observer, Rounds, Termination};
use crate::geom::Point;
use crate::path::{self, RouteMetrics};
use crate::planner::EXPANSIONS_PER_ROUND;
use crate::planner::lattice_search::shortest_route;
use crate::planner::pareto::{Front, FrontPoint, front};
use crate::world::World;
use rayon::prelude::*;
use serde::Serialize;
use std::time::Instant;

/// One route of the front as the checker measured it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FrontEntry {
    pub length_km: f64,
    /// The probability of at least one detection (continuous form, `threat::risk`).
    pub detection: f64,
    pub detection_by_radar: Vec<f64>,
    /// The discrete form over the radars' scans (None beyond a million scans).
    pub detection_scans: Option<f64>,
    /// Threat-km (the paper's threat degree integrated along the route).
    pub exposure: f64,
    /// Whether the checker finds the route keeps every constraint of risk mode (the turn
    /// limit, the no-fly zones, the map).
    pub feasible: bool,
    pub waypoints: Vec<[f64; 2]>,
    /// What the search measured (cells, and the hazard), for the gap to the checker's.
    #[serde(skip)]
    pub search: (f64, f64),
    /// The checker's hazard.
    #[serde(skip)]
    pub hazard: f64,
}

/// The front and what it took.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FrontReport {
    pub scenario: String,
    /// Shortest first; each is longer and strictly less likely detected than the one before.
    pub front: Vec<FrontEntry>,
    /// The index of the knee: the point farthest from the line between the two ends, with
    /// length and detection each scaled to the front's range (None with fewer than 3 points).
    pub knee: Option<usize>,
    /// Labels the search made (its work and memory: 48 bytes each).
    pub labels: usize,
    /// The longest route sought, km (None: any length).
    pub max_length_km: Option<f64>,
    /// The paper's route: the shortest one keeping out of every radar area, as the checker
    /// measures it (None when none exists, or the start or the target is inside one).
    pub forbid_route: Option<FrontEntry>,
    /// False when the search was interrupted: the points found are front points, but more may
    /// follow.
    pub complete: bool,
    pub elapsed_ms: f64,
}

/// The front of `world` with routes at most `max_length_km` long (None: any), reported to
/// `observer` in rounds of expansions (Ctrl-C stops it: the report then says `complete: false`).
pub fn report(
    world: &World,
    max_length_km: Option<f64>,
    observer: &mut dyn Observer,
) -> Result<FrontReport> {
    let started = Instant::now();
    if let Some(km) = max_length_km
        && !(km.is_finite() && km > 0.0)
    {
        return Err(Error::parameter(
            "max_length_km",
            format!("must be a positive number of km, got {km}"),
        ));
    }
    let scenario = world.scenario();
    let cell_km = scenario.map.cell_km;
    let mut rounds = Rounds::until(observer, EXPANSIONS_PER_ROUND, None);
    let found = front(
        world,
        max_length_km.map_or(f64::INFINITY, |km| km / cell_km),
        || rounds.tick(|| None),
    )?;
    let complete = rounds.termination() != Some(Termination::Interrupted);
    let (points, labels) = match found {
        Front::Found(points, labels) => (points, labels),
        Front::Stopped => (Vec::new(), 0),
    };
    // each point measured by the checker on its own (in the front's order)
    let entries: Vec<FrontEntry> = points.par_iter().map(|p| entry(world, p)).collect();
    let forbid_route = shortest_route(world, None).map(|(cells, length)| {
        entry(
            world,
            &FrontPoint {
                waypoints: cells.iter().map(|&c| world.lattice().point(c)).collect(),
                length_cells: length,
                hazard: f64::NAN,
            },
        )
    });
    Ok(FrontReport {
        scenario: scenario.name.clone(),
        knee: knee(&entries),
        front: entries,
        labels,
        max_length_km,
        forbid_route,
        complete,
        elapsed_ms: started.elapsed().as_secs_f64() * 1e3,
    })
}

/// A front point measured by the checker.
fn entry(world: &World, p: &FrontPoint) -> FrontEntry {
    let m: RouteMetrics = path::evaluate(world.scenario(), world.threats(), &p.waypoints);
    FrontEntry {
        length_km: m.length_km,
        detection: m.detection,
        detection_scans: m.detection_scans,
        exposure: m.exposure,
        feasible: m.feasible(),
        waypoints: p.waypoints.iter().map(|q| [q.x, q.y]).collect(),
        search: (p.length_cells, p.hazard),
        hazard: m.hazard,
        detection_by_radar: m.detection_by_radar,
    }
}

/// The knee of a front: the point farthest from the chord between its ends, length and
/// detection each scaled to the front's range; None with fewer than 3 points.
pub fn knee(front: &[FrontEntry]) -> Option<usize> {
    if front.len() < 3 {
        return None;
    }
    let (first, last) = (&front[0], &front[front.len() - 1]);
    let span_l = last.length_km - first.length_km;
    let span_d = first.detection - last.detection;
    if !(span_l > 0.0 && span_d > 0.0) {
        return None;
    }
    let scaled = |e: &FrontEntry| {
        Point::new(
            (e.length_km - first.length_km) / span_l,
            (first.detection - e.detection) / span_d,
        )
    };
    // the chord runs from (0, 0) to (1, 1): a point's distance from it is |x - y| / sqrt 2,
    // and the knee lies above it (more detection removed than length added)
    (1..front.len() - 1)
        .map(|i| (i, scaled(&front[i])))
        .filter(|(_, q)| q.y > q.x)
        .max_by(|a, b| {
            (a.1.y - a.1.x)
                .total_cmp(&(b.1.y - b.1.x))
                .then(b.0.cmp(&a.0))
        })
        .map(|(i, _)| i)
}
