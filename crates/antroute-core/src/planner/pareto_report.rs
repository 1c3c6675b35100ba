//! What `antroute pareto` reports: the exact front of a world (`pareto::front`), every point
//! measured again by the independent checker (`path::evaluate`: its length, detection and
//! exposure are the checker's, not the search's), its knee, and where the paper's forbid-mode
//! route (the shortest route that keeps out of every radar area) lies beside it.

use crate::error::{Error, Result};
use crate::executor::{Budget, Observer, Rounds, Termination, beside};
use crate::geom::Point;
use crate::path::{self, RouteMetrics};
use crate::planner::EXPANSIONS_PER_ROUND;
use crate::planner::aco::AcoParams;
use crate::planner::graph::{Graph, optimum};
use crate::planner::lattice_search::shortest_route;
use crate::planner::pareto::{Front, FrontPoint, front};
use crate::planner::pareto3d::front3d;
use crate::planner::risk_colony::front_colony;
use crate::space3d::Setup3d;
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
    /// Over terrain: the altitude of every waypoint, m AMSL.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub altitudes_m: Option<Vec<f64>>,
    /// What the search measured (cells, and the hazard; over terrain `optimal`'s objective in
    /// km), for the gap to the checker's.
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
    /// Who made the front: `optimal` (the exact search) or `aco` (the colonies' front).
    pub planner: String,
    /// The colony's seed and the colonies it ran, and their ant steps (None for `optimal`).
    pub seed: Option<u64>,
    pub colonies: Option<usize>,
    pub steps_total: Option<u64>,
    /// The front's hypervolume (km x probability) against `hypervolume_reference`.
    pub hypervolume: f64,
    /// The point the hypervolume is measured against: the exact front's worst length and
    /// detection, each a tenth of the front's range beyond (`reference_of`).
    pub hypervolume_reference: [f64; 2],
    /// For a colony's front: the exact front's hypervolume against the same point, and the
    /// colony's share of it (None for `optimal`, or when the exact front was not asked for).
    pub exact_hypervolume: Option<f64>,
    pub hypervolume_ratio: Option<f64>,
    /// For a colony's front: the hypervolume and points of the colonies' own routes, before
    /// the local improvement (the exact front over the corridor around them; None when it did
    /// not run).
    pub unrefined_hypervolume: Option<f64>,
    pub unrefined_points: Option<usize>,
}

/// The front of `world` with routes at most `max_length_km` long (None: any), reported to
/// `observer` in rounds of expansions (Ctrl-C stops it: the report then says `complete: false`).
pub fn report(
    world: &World,
    max_length_km: Option<f64>,
    observer: &mut dyn Observer,
) -> Result<FrontReport> {
    report_within(world, max_length_km, None, observer)
}

/// `report`, ended at `deadline` when given (the report then says `complete: false`): a
/// server's time limit, which its client's front, flat or over terrain, cannot outlast.
pub fn report_within(
    world: &World,
    max_length_km: Option<f64>,
    deadline: Option<Instant>,
    observer: &mut dyn Observer,
) -> Result<FrontReport> {
    let started = Instant::now();
    check_max_length(max_length_km)?;
    let scenario = world.scenario();
    let graph = Graph::of(scenario)?;
    if let Graph::Terrain(setup) = &graph {
        return report3d(
            world,
            &graph,
            setup,
            max_length_km,
            deadline,
            observer,
            started,
        );
    }
    let cell_km = scenario.map.cell_km;
    let mut rounds = Rounds::until(observer, EXPANSIONS_PER_ROUND, deadline);
    let found = front(
        world,
        max_length_km.map_or(f64::INFINITY, |km| km / cell_km),
        || rounds.tick(|| None),
    )?;
    let complete = rounds.termination().is_none();
    let (points, labels) = match found {
        Front::Found(points, labels) => (points, labels),
        Front::Stopped => (Vec::new(), 0),
    };
    // each point measured by the checker on its own (in the front's order)
    let entries: Vec<FrontEntry> = points.par_iter().map(|p| entry(world, p)).collect();
    let reference = reference_of(&entries);
    Ok(FrontReport {
        hypervolume: hypervolume(&entries, reference),
        hypervolume_reference: reference,
        ..reported(
            world,
            entries,
            labels,
            max_length_km,
            complete,
            started,
            "optimal",
        )
    })
}

/// The report of a front's checked `entries`, its hypervolume still to fill in.
fn reported(
    world: &World,
    entries: Vec<FrontEntry>,
    labels: usize,
    max_length_km: Option<f64>,
    complete: bool,
    started: Instant,
    planner: &str,
) -> FrontReport {
    let scenario = world.scenario();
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
    FrontReport {
        scenario: scenario.name.clone(),
        knee: knee(&entries),
        front: entries,
        labels,
        max_length_km,
        forbid_route,
        complete,
        elapsed_ms: started.elapsed().as_secs_f64() * 1e3,
        planner: planner.to_string(),
        seed: None,
        colonies: None,
        steps_total: None,
        hypervolume: f64::NAN,
        hypervolume_reference: [f64::NAN; 2],
        exact_hypervolume: None,
        hypervolume_ratio: None,
        unrefined_hypervolume: None,
        unrefined_points: None,
    }
}

/// The front of the colonies spread over the weight of risk (`risk_colony::front_colony`) on
/// `world`, with `params` and `seed`, routes at most `max_length_km` long; each point measured
/// by the checker, and the front kept to the points no other measured point dominates. With
/// `exact`, also the exact front (`report`), whose reference point both hypervolumes share,
/// and the colony's share of its hypervolume.
pub fn colony_report(
    world: &World,
    params: &AcoParams,
    seed: u64,
    max_length_km: Option<f64>,
    exact: bool,
    observer: &mut dyn Observer,
) -> Result<FrontReport> {
    let started = Instant::now();
    check_max_length(max_length_km)?;
    let found = front_colony(world, params, seed, observer, started)?;
    let complete = !matches!(
        found.termination,
        Termination::Interrupted | Termination::TimeLimit
    );
    let steps: u64 = found
        .colonies
        .iter()
        .filter_map(|(_, o)| o.colony.as_ref().map(|c| c.steps_total))
        .sum();
    let within = |e: &FrontEntry| max_length_km.is_none_or(|km| e.length_km <= km);
    let measured: Vec<FrontEntry> = found.points.par_iter().map(|p| entry(world, p)).collect();
    let entries = non_dominated(measured.into_iter().filter(within).collect());
    let unrefined = found.unrefined.as_ref().map(|points| {
        let measured: Vec<FrontEntry> = points.par_iter().map(|p| entry(world, p)).collect();
        non_dominated(measured.into_iter().filter(within).collect())
    });
    let exact = if exact {
        Some(report(world, max_length_km, observer)?)
    } else {
        None
    };
    let reference = match &exact {
        Some(e) => e.hypervolume_reference,
        None => reference_of(&entries),
    };
    let volume = hypervolume(&entries, reference);
    let unrefined_volume = unrefined.as_ref().map(|u| hypervolume(u, reference));
    let exact_volume = exact.as_ref().map(|e| e.hypervolume);
    Ok(FrontReport {
        seed: Some(seed),
        colonies: Some(found.colonies.len()),
        steps_total: Some(steps),
        hypervolume: volume,
        hypervolume_reference: reference,
        exact_hypervolume: exact_volume,
        hypervolume_ratio: exact_volume.map(|v| if v > 0.0 { volume / v } else { 1.0 }),
        unrefined_hypervolume: unrefined_volume,
        unrefined_points: unrefined.as_ref().map(Vec::len),
        ..reported(world, entries, 0, max_length_km, complete, started, "aco")
    })
}

/// Refuses a `max_length_km` that is not a positive number.
fn check_max_length(max_length_km: Option<f64>) -> Result<()> {
    match max_length_km {
        Some(km) if !(km.is_finite() && km > 0.0) => Err(Error::parameter(
            "max_length_km",
            format!("must be a positive number of km, got {km}"),
        )),
        _ => Ok(()),
    }
}

/// The measured points no other is at least as short and as safe as, in increasing length
/// (the checker's figures of two routes may order them otherwise than the search's did).
fn non_dominated(mut entries: Vec<FrontEntry>) -> Vec<FrontEntry> {
    entries.sort_by(|a, b| {
        a.length_km
            .total_cmp(&b.length_km)
            .then(a.detection.total_cmp(&b.detection))
    });
    let mut front: Vec<FrontEntry> = Vec::new();
    for e in entries {
        if front.last().is_some_and(|l| e.detection >= l.detection) {
            continue;
        }
        front.push(e);
    }
    front
}

/// The reference point of a front's hypervolume: its longest length and highest detection,
/// each a tenth of the front's range beyond (of at least 1 % of the length, and 0.01 of
/// detection, for a front of one point).
pub fn reference_of(front: &[FrontEntry]) -> [f64; 2] {
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for e in front {
        for (i, v) in [e.length_km, e.detection].into_iter().enumerate() {
            lo[i] = lo[i].min(v);
            hi[i] = hi[i].max(v);
        }
    }
    if front.is_empty() {
        return [f64::NAN; 2];
    }
    let span = [(hi[0] - lo[0]).max(0.01 * hi[0]), (hi[1] - lo[1]).max(0.01)];
    [hi[0] + 0.1 * span[0], hi[1] + 0.1 * span[1]]
}

/// The area (km x probability) the points of `front` dominate below `reference`: both
/// objectives minimised, points beyond the reference counting nothing.
pub fn hypervolume(front: &[FrontEntry], reference: [f64; 2]) -> f64 {
    let mut points: Vec<(f64, f64)> = front
        .iter()
        .map(|e| (e.length_km, e.detection))
        .filter(|&(l, d)| l < reference[0] && d < reference[1])
        .collect();
    points.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
    let mut area = 0.0;
    let mut best = reference[1];
    for (i, &(l, d)) in points.iter().enumerate() {
        best = best.min(d);
        let next = points.get(i + 1).map_or(reference[0], |p| p.0);
        area += (next - l) * (reference[1] - best);
    }
    area
}

/// `report` over terrain: the exact front over the 3D lattice of `optimal`
/// (`pareto3d::front3d`: its first cost `optimal`'s objective, the 3D length while the cost
/// weights are 0, the default), every point measured again by the 3D checker (its masked
/// detection), and the paper's route: `optimal`'s forbid-mode route over the terrain.
/// `max_length_km` keeps the points the checker finds at most that long.
fn report3d(
    world: &World,
    graph: &Graph,
    setup: &Setup3d,
    max_length_km: Option<f64>,
    deadline: Option<Instant>,
    observer: &mut dyn Observer,
    started: Instant,
) -> Result<FrontReport> {
    // the hazard table (one masked integral per move and radar: seconds to a minute) and the
    // search run beside this thread, which keeps asking the observer whether to stop (Ctrl-C)
    let budget = Budget::new(deadline);
    let found = beside(
        || {
            let give_up = || budget.spent().is_some();
            front3d(world, setup, f64::INFINITY, false, || !give_up(), &give_up)
        },
        observer,
        &budget,
    )?;
    let complete = budget.spent().is_none();
    let (points, labels) = found.unwrap_or_default();
    let entries: Vec<FrontEntry> = points
        .par_iter()
        .map(|p| {
            entry3d(
                world,
                setup,
                &p.waypoints,
                &p.altitudes_m,
                (p.cost, p.hazard),
            )
        })
        .collect::<Result<Vec<_>>>()?
        .into_iter()
        .filter(|e| max_length_km.is_none_or(|km| e.length_km <= km))
        .collect();
    let forbid_route = match optimum(world, graph, || true)?.route() {
        Some(r) => {
            let z = r.altitudes_m.unwrap_or_default();
            Some(entry3d(world, setup, &r.waypoints, &z, (r.cost, f64::NAN))?)
        }
        None => None,
    };
    let reference = reference_of(&entries);
    Ok(FrontReport {
        scenario: world.scenario().name.clone(),
        knee: knee(&entries),
        hypervolume: hypervolume(&entries, reference),
        hypervolume_reference: reference,
        front: entries,
        labels,
        max_length_km,
        forbid_route,
        complete,
        elapsed_ms: started.elapsed().as_secs_f64() * 1e3,
        planner: "optimal".to_string(),
        seed: None,
        colonies: None,
        steps_total: None,
        exact_hypervolume: None,
        hypervolume_ratio: None,
        unrefined_hypervolume: None,
        unrefined_points: None,
    })
}

/// A 3D route measured by the 3D checker (`space3d::measure`): its 3D length, masked detection
/// and exposure, and whether it keeps every constraint of risk mode (the turn limit, the
/// no-fly zones, the map, the ground clearance, the climb angle and the ceiling).
fn entry3d(
    world: &World,
    setup: &Setup3d,
    waypoints: &[Point],
    altitudes_m: &[f64],
    search: (f64, f64),
) -> Result<FrontEntry> {
    let v = crate::space3d::measure(
        world.scenario(),
        world.threats(),
        setup,
        waypoints,
        altitudes_m,
    )?;
    let (m, c) = (&v.metrics, &v.check);
    Ok(FrontEntry {
        length_km: c.length_km,
        detection: c.detection,
        detection_by_radar: c.detection_by_radar.clone(),
        detection_scans: c.detection_scans,
        exposure: c.exposure,
        feasible: m.endpoints_ok
            && m.turn_violations == 0
            && m.no_fly_violations == 0
            && m.bounds_violations == 0
            && c.clearance_violations == 0
            && c.climb_violations == 0
            && c.ceiling_violations == 0,
        waypoints: waypoints.iter().map(|q| [q.x, q.y]).collect(),
        altitudes_m: Some(altitudes_m.to_vec()),
        search,
        hazard: c.hazard,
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
        altitudes_m: None,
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

#[cfg(test)]
mod tests {
    use super::*;

    fn at(length_km: f64, detection: f64) -> FrontEntry {
        FrontEntry {
            length_km,
            detection,
            detection_by_radar: Vec::new(),
            detection_scans: None,
            exposure: 0.0,
            feasible: true,
            waypoints: Vec::new(),
            altitudes_m: None,
            search: (0.0, 0.0),
            hazard: 0.0,
        }
    }

    #[test]
    fn the_hypervolume_of_a_staircase_is_its_area() {
        let front = [at(1.0, 0.5), at(2.0, 0.2), at(4.0, 0.1)];
        // against (5, 1): 1 x 0.5 + 2 x 0.8 + 1 x 0.9
        let v = hypervolume(&front, [5.0, 1.0]);
        assert!((v - 3.0).abs() < 1e-12, "{v}");
        // a dominated point adds nothing, a point beyond the reference counts nothing
        let more = [
            at(1.0, 0.5),
            at(3.0, 0.3),
            at(2.0, 0.2),
            at(4.0, 0.1),
            at(6.0, 0.0),
        ];
        assert_eq!(hypervolume(&more, [5.0, 1.0]).to_bits(), v.to_bits());
        // the reference: a tenth of the range beyond the worst of each
        let r = reference_of(&front);
        assert!(
            (r[0] - 4.3).abs() < 1e-12 && (r[1] - 0.54).abs() < 1e-12,
            "{r:?}"
        );
    }
}
