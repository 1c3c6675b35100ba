//! Hybrid A* in continuous space (Dolgov et al., 2008; as in Nav2's Smac planner): the state is a
//! continuous pose (x, y, heading), binned for the closed set; each expansion flies a circular arc
//! or a straight line of fixed length, with curvature at most 1 / R_min. The route is the polyline
//! of the arcs' chords, so each vertex turns by at most the arc's deflection, and every chord is
//! checked exactly against the radar circles and no-fly zones.

use crate::error::Result;
use crate::executor::{Observer, Rounds};
use crate::geom::{self, Point};
use crate::planner::rules::{Allowed, Rule, check_typed};
use crate::planner::{Configured, EXPANSIONS_PER_ROUND, Guarantee, Outcome, Planner};
use crate::search::MinScored as Open;
use crate::world::World;
use serde::{Deserialize, Serialize};
use std::collections::{BinaryHeap, HashMap};
use std::time::Instant;

/// Hybrid A* as a planner (`hybrid-astar`).
pub struct HybridAstar;

impl Planner for HybridAstar {
    fn name(&self) -> &'static str {
        "hybrid-astar"
    }

    fn summary(&self) -> &'static str {
        "Hybrid A* in continuous space: arcs within the turn radius, feasible routes off the lattice"
    }

    fn seeded(&self) -> bool {
        false
    }

    fn configure(&self, parameters: &serde_json::Value) -> Result<Box<dyn Configured>> {
        Ok(Box::new(HybridParams::from_json(parameters)?))
    }
}

impl Configured for HybridParams {
    fn parameters(&self) -> serde_json::Value {
        serde_json::to_value(self).expect("parameters serialise")
    }

    fn guarantee(&self) -> Guarantee {
        Guarantee::Feasible
    }

    fn estimated_bytes(&self, world: &World) -> u64 {
        estimated_bytes(world, self)
    }

    fn memory_advice(&self, world: &World) -> (&'static str, String) {
        ("max_expansions", advice(world, self))
    }

    fn rounds(&self) -> usize {
        (self.max_expansions as u64).div_ceil(EXPANSIONS_PER_ROUND) as usize
    }

    fn plan(
        &self,
        world: &World,
        _seed: u64,
        observer: &mut dyn Observer,
        started: Instant,
    ) -> Result<Outcome> {
        let deadline = crate::executor::deadline(started, self.time_limit_s);
        Ok(plan(world, self.clone(), observer, deadline))
    }

    fn time_limit_s(&self) -> Option<f64> {
        self.time_limit_s
    }
}

/// Parameters of Hybrid A*.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HybridParams {
    /// Arc length of one expansion, cells.
    pub step_cells: f64,
    /// Heading bins of the closed set.
    pub heading_bins: u32,
    /// Position bin of the closed set, cells.
    pub position_bin_cells: f64,
    /// Steering choices on each side of straight (curvature k/n of the maximum, k = 1..=n).
    pub steer_levels: u32,
    /// Expansions before giving up with `no_path`.
    pub max_expansions: usize,
    /// Wall-clock limit of the search, seconds (None: none); past it the search ends with
    /// `no_path` and termination `time_limit`.
    pub time_limit_s: Option<f64>,
}

impl Default for HybridParams {
    fn default() -> Self {
        HybridParams {
            step_cells: 1.0,
            heading_bins: 72,
            position_bin_cells: 0.5,
            steer_levels: 2,
            max_expansions: 2_000_000,
            time_limit_s: None,
        }
    }
}

/// What each parameter of Hybrid A* allows.
const RULES: &[Rule<HybridParams>] = &[
    Rule {
        field: "step_cells",
        allowed: Allowed::Number {
            ok: |v| (0.1..=10.0).contains(&v),
            shown: "in [0.1, 10]",
        },
        get: |p| Some(p.step_cells),
    },
    Rule {
        field: "heading_bins",
        allowed: Allowed::Whole {
            min: 8,
            max: 720,
            limit: false,
            note: "",
        },
        get: |p| Some(f64::from(p.heading_bins)),
    },
    Rule {
        field: "position_bin_cells",
        allowed: Allowed::Number {
            ok: |v| (0.05..=5.0).contains(&v),
            shown: "in [0.05, 5]",
        },
        get: |p| Some(p.position_bin_cells),
    },
    Rule {
        field: "steer_levels",
        allowed: Allowed::Whole {
            min: 1,
            max: 8,
            limit: false,
            note: "",
        },
        get: |p| Some(f64::from(p.steer_levels)),
    },
    Rule {
        field: "max_expansions",
        allowed: Allowed::Whole {
            min: 1,
            max: 100_000_000,
            limit: true,
            note: "",
        },
        get: |p| Some(p.max_expansions as f64),
    },
    super::time_limit::rule(|p| p.time_limit_s),
];

impl HybridParams {
    pub fn from_json(value: &serde_json::Value) -> Result<Self> {
        let p: HybridParams = super::parse_over(&HybridParams::default(), value, RULES)?;
        check_typed(RULES, &p)?;
        Ok(p)
    }
}

/// Bytes one pushed search node takes: the node and its entry in the open list.
const NODE_BYTES: u64 = (std::mem::size_of::<Node>() + std::mem::size_of::<Open>()) as u64;

/// Bytes one closed-set entry (a bin and its best cost) takes in the hash map, with its slack.
const BIN_BYTES: u64 = 80;

/// Successors of one expansion: straight and `steer_levels` curvatures to each side.
fn branching(params: &HybridParams) -> u64 {
    2 * u64::from(params.steer_levels) + 1
}

/// Position bins of the closed set on the map: (side / position_bin_cells + 1) per axis.
fn position_bins(world: &World, params: &HybridParams) -> u64 {
    let [w, h] = world.scenario.map.cells;
    let per_axis = |side: u32| (f64::from(side) / params.position_bin_cells).ceil() as u64 + 1;
    per_axis(w) * per_axis(h)
}

/// Estimated peak working memory, bytes: every expansion may push `branching` nodes (a node is
/// expanded again when a cheaper way into its bin is found, so the count of nodes is bounded
/// by the expansions, not by the bins), and the closed set holds one entry per bin reached,
/// at most heading_bins x position bins.
fn estimated_bytes(world: &World, params: &HybridParams) -> u64 {
    let pushes = u64::from(params.heading_bins) + params.max_expansions as u64 * branching(params);
    let bins = u64::from(params.heading_bins).saturating_mul(position_bins(world, params));
    pushes * NODE_BYTES + pushes.min(bins) * BIN_BYTES
}

/// What to change when `estimated_bytes` is over the limit.
fn advice(world: &World, params: &HybridParams) -> String {
    let per_expansion = branching(params) * (NODE_BYTES + BIN_BYTES);
    format!(
        "its closed set has {} heading bins x {} position bins (position_bin_cells {}), and \
         each of max_expansions = {} expansions keeps up to {} nodes: use max_expansions of at \
         most {} or fewer steer_levels",
        params.heading_bins,
        position_bins(world, params),
        params.position_bin_cells,
        params.max_expansions,
        branching(params),
        super::MAX_PLAN_BYTES / per_expansion
    )
}

struct Node {
    pose: Point,
    heading: f64,
    /// Heading of the chord that led here (radians); None at the start.
    chord: Option<f64>,
    g: f64,
    parent: u32,
}

fn turn_rad(a: f64, b: f64) -> f64 {
    geom::turn_deg(a.to_degrees(), b.to_degrees()).to_radians()
}

/// Runs Hybrid A* on `world`, reporting its expansions to `observer` in rounds, until
/// `deadline` (None: no time limit).
pub fn plan(
    world: &World,
    params: HybridParams,
    observer: &mut dyn Observer,
    deadline: Option<Instant>,
) -> Outcome {
    let mut rounds = Rounds::until(observer, EXPANSIONS_PER_ROUND, deadline);
    let s = &world.scenario;
    let step = params.step_cells;
    let limit = s.uav.turn_limit_deg.to_radians();
    let r_min_cells = s.uav.r_min_km() / s.map.cell_km;
    // The largest curvature the UAV flies, further capped so that no chord vertex turns more than
    // the per-step limit: a vertex between two arcs of curvature k turns by k * step.
    let kappa_max = (1.0 / r_min_cells).min(limit / step);
    let levels = params.steer_levels as i32;
    let curvatures: Vec<f64> = (-levels..=levels)
        .map(|k| kappa_max * f64::from(k) / f64::from(levels))
        .collect();
    let (start, target) = (s.start_point(), s.target_point());
    let bins = f64::from(params.heading_bins);
    let key = |p: Point, h: f64| -> (i64, i64, i64) {
        let hb = ((h.rem_euclid(std::f64::consts::TAU)) / std::f64::consts::TAU * bins).round()
            as i64
            % params.heading_bins as i64;
        (
            (p.x / params.position_bin_cells).round() as i64,
            (p.y / params.position_bin_cells).round() as i64,
            hb,
        )
    };
    let mut nodes: Vec<Node> = Vec::new();
    let mut best_g: HashMap<(i64, i64, i64), f64> = HashMap::new();
    let mut open = BinaryHeap::new();
    // start headings: every heading bin the start rule allows
    for b in 0..params.heading_bins {
        let h = f64::from(b) / bins * std::f64::consts::TAU;
        if s.uav.start_heading_allowed(h.to_degrees()) {
            nodes.push(Node {
                pose: start,
                heading: h,
                chord: None,
                g: 0.0,
                parent: u32::MAX,
            });
            open.push(Open(start.dist(target), nodes.len() - 1));
        }
    }
    let goal_radius = 1.5 * step;
    let mut expansions = 0;
    while let Some(Open(_, id)) = open.pop() {
        expansions += 1;
        if expansions > params.max_expansions || !rounds.tick(|| None) {
            break;
        }
        let (pose, heading, chord, g) = {
            let n = &nodes[id];
            (n.pose, n.heading, n.chord, n.g)
        };
        // the final chord straight to the target, when close and within the turn limit
        let to_target = geom::heading_deg(target.x - pose.x, target.y - pose.y).to_radians();
        let d_target = pose.dist(target);
        if d_target <= goal_radius
            && d_target > 1e-9
            && chord.is_none_or(|c| turn_rad(c, to_target) <= limit + 1e-9)
            && (chord.is_some() || s.uav.start_heading_allowed(to_target.to_degrees()))
            && world.segment_clear(pose, target)
        {
            let mut route = vec![target, pose];
            let mut p = nodes[id].parent;
            while p != u32::MAX {
                route.push(nodes[p as usize].pose);
                p = nodes[p as usize].parent;
            }
            route.reverse();
            return outcome(Some(route), &params, None);
        }
        for &kappa in &curvatures {
            // the first move is straight, so its heading is the start heading itself
            if chord.is_none() && kappa != 0.0 {
                continue;
            }
            let sweep = kappa * step;
            let new_heading = heading + sweep;
            let end = if kappa == 0.0 {
                Point::new(pose.x + step * heading.cos(), pose.y + step * heading.sin())
            } else {
                Point::new(
                    pose.x + (new_heading.sin() - heading.sin()) / kappa,
                    pose.y - (new_heading.cos() - heading.cos()) / kappa,
                )
            };
            let chord_heading = heading + sweep / 2.0;
            if chord.is_some_and(|c| turn_rad(c, chord_heading) > limit + 1e-9) {
                continue;
            }
            if !world.segment_clear(pose, end) {
                continue;
            }
            let g_new = g + pose.dist(end);
            let k = key(end, new_heading);
            if best_g.get(&k).is_some_and(|&b| b <= g_new) {
                continue;
            }
            best_g.insert(k, g_new);
            nodes.push(Node {
                pose: end,
                heading: new_heading,
                chord: Some(chord_heading),
                g: g_new,
                parent: id as u32,
            });
            open.push(Open(g_new + end.dist(target), nodes.len() - 1));
        }
    }
    outcome(None, &params, rounds.termination())
}

fn outcome(
    route: Option<Vec<Point>>,
    params: &HybridParams,
    termination: Option<crate::executor::Termination>,
) -> Outcome {
    Outcome::of_route(route, params.parameters(), termination)
}
