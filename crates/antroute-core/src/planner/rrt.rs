//! Sampling planners in continuous space: RRT (LaValle, 1998) and RRT* (Karaman and Frazzoli,
//! 2011), with goal bias, a step size and an iteration limit, seeded. Every tree edge is checked
//! exactly against the radar circles and no-fly zones, so no sampled route grazes a radar area.
//! They ignore the turn limit; their results report the turns they break.

use crate::error::Result;
use crate::executor::{Observer, Rounds};
use crate::geom::Point;
use crate::planner::rules::{Allowed, Rule, check_typed};
use crate::planner::{Configured, Guarantee, Outcome, Planner};
use crate::world::World;
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64Mcg;
use serde::{Deserialize, Serialize};
use std::time::Instant;

/// RRT (`rrt`) or RRT* (`rrt-star`, with `star`) as a planner.
pub struct Rrt {
    pub star: bool,
}

impl Planner for Rrt {
    fn name(&self) -> &'static str {
        if self.star { "rrt-star" } else { "rrt" }
    }

    fn summary(&self) -> &'static str {
        if self.star {
            "RRT*: a rewired sampling tree that shortens with more samples (no turn limit)"
        } else {
            "RRT: a sampling tree, the first route it reaches (no turn limit)"
        }
    }

    fn seeded(&self) -> bool {
        true
    }

    fn configure(&self, parameters: &serde_json::Value) -> Result<Box<dyn Configured>> {
        Ok(Box::new(RrtRun {
            params: RrtParams::from_json(parameters)?,
            star: self.star,
        }))
    }
}

/// RRT or RRT* with its parameters.
struct RrtRun {
    params: RrtParams,
    star: bool,
}

/// Samples per round reported to the observer.
const SAMPLES_PER_ROUND: u64 = 1000;

impl Configured for RrtRun {
    fn parameters(&self) -> serde_json::Value {
        serde_json::to_value(&self.params).expect("parameters serialise")
    }

    fn guarantee(&self) -> Guarantee {
        Guarantee::ClearOfThreats
    }

    fn estimated_bytes(&self, _world: &World) -> u64 {
        estimated_bytes(&self.params)
    }

    fn rounds(&self) -> usize {
        (self.params.iterations as u64).div_ceil(SAMPLES_PER_ROUND) as usize
    }

    fn plan(
        &self,
        world: &World,
        seed: u64,
        observer: &mut dyn Observer,
        started: Instant,
    ) -> Result<Outcome> {
        let deadline = crate::executor::deadline(started, self.params.time_limit_s);
        Ok(plan(
            world,
            self.params.clone(),
            seed,
            self.star,
            observer,
            deadline,
        ))
    }

    fn time_limit_s(&self) -> Option<f64> {
        self.params.time_limit_s
    }
}

/// Parameters of RRT and RRT*.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RrtParams {
    /// Samples drawn before giving up (RRT) or stopping (RRT*).
    pub iterations: usize,
    /// Longest new edge, cells.
    pub step_cells: f64,
    /// Probability that a sample is the target.
    pub goal_bias: f64,
    /// RRT*: largest rewiring radius, cells (it also shrinks as sqrt(ln n / n)).
    pub rewire_radius_cells: f64,
    /// Wall-clock limit of the sampling, seconds (None: none); past it RRT* returns its best
    /// route so far, RRT its route if it reached the target, with termination `time_limit`.
    pub time_limit_s: Option<f64>,
}

impl Default for RrtParams {
    fn default() -> Self {
        RrtParams {
            iterations: 5000,
            step_cells: 1.5,
            goal_bias: 0.1,
            rewire_radius_cells: 4.0,
            time_limit_s: None,
        }
    }
}

/// Most samples one run of RRT or RRT* may draw.
pub const MAX_SAMPLES: usize = 1_000_000;

/// What each parameter of RRT and RRT* allows.
const RULES: &[Rule<RrtParams>] = &[
    Rule {
        field: "iterations",
        // about half a minute of RRT* on an open 64 x 64 map (1e5: about a second), and 100 MB
        allowed: Allowed::Whole {
            min: 1,
            max: MAX_SAMPLES as u64,
            limit: true,
            note: "",
        },
        get: |p| Some(p.iterations as f64),
    },
    Rule {
        field: "step_cells",
        allowed: Allowed::Number {
            ok: |v| v > 0.0 && v <= 1e6,
            shown: "a positive number of cells up to 1e6",
        },
        get: |p| Some(p.step_cells),
    },
    Rule {
        field: "goal_bias",
        allowed: Allowed::Number {
            ok: |v| (0.0..=1.0).contains(&v),
            shown: "in [0, 1]",
        },
        get: |p| Some(p.goal_bias),
    },
    Rule {
        field: "rewire_radius_cells",
        allowed: Allowed::Number {
            ok: |v| v > 0.0 && v <= 1e6,
            shown: "a positive number of cells up to 1e6",
        },
        get: |p| Some(p.rewire_radius_cells),
    },
    super::time_limit::rule(|p| p.time_limit_s),
];

impl RrtParams {
    pub fn from_json(value: &serde_json::Value) -> Result<Self> {
        let p: RrtParams = super::parse_over(&RrtParams::default(), value, RULES)?;
        check_typed(RULES, &p)?;
        Ok(p)
    }
}

/// Bytes one sample added to the tree takes: its point, parent, cost, child lists and its
/// entry in the grid, with their slack.
const BYTES_PER_SAMPLE: u64 = 96;

/// Estimated peak working memory, bytes: every sample may add a point to the tree.
fn estimated_bytes(params: &RrtParams) -> u64 {
    params.iterations as u64 * BYTES_PER_SAMPLE
}

/// Most buckets of the tree's grid.
const MAX_BUCKETS: usize = 1 << 20;

/// The tree's points in a uniform grid of square buckets over the map, which is made finer
/// (its side halved) whenever the points outnumber the buckets four to one. `nearest` and
/// `within` give exactly what a scan of every point gives, ties to the smallest index: a
/// bucket's points lie within its square up to rounding, which `SLACK` covers.
struct PointGrid {
    x0: f64,
    y0: f64,
    w: f64,
    h: f64,
    side: f64,
    cols: usize,
    rows: usize,
    buckets: Vec<Vec<u32>>,
    /// Rounding of a point's bucket, in cells: a point lies within this of its square.
    slack: f64,
}

impl PointGrid {
    fn new(x0: f64, y0: f64, w: f64, h: f64) -> Self {
        let side = w.max(h).max(1.0);
        let slack = 1e-9 * (side + x0.abs() + y0.abs());
        let mut grid = PointGrid {
            x0,
            y0,
            w,
            h,
            side,
            cols: 1,
            rows: 1,
            buckets: Vec::new(),
            slack,
        };
        grid.resize(side, &[]);
        grid
    }

    fn resize(&mut self, side: f64, points: &[Point]) {
        self.side = side;
        self.cols = ((self.w / side).ceil() as usize).max(1);
        self.rows = ((self.h / side).ceil() as usize).max(1);
        self.buckets = vec![Vec::new(); self.cols * self.rows];
        for (i, &p) in points.iter().enumerate() {
            let b = self.bucket(p);
            self.buckets[b.1 * self.cols + b.0].push(i as u32);
        }
    }

    fn bucket(&self, p: Point) -> (usize, usize) {
        let at = |v: f64, n: usize| ((v / self.side).floor().max(0.0) as usize).min(n - 1);
        (at(p.x - self.x0, self.cols), at(p.y - self.y0, self.rows))
    }

    /// Adds `points[id]`, the newest point.
    fn insert(&mut self, points: &[Point], id: usize) {
        let b = self.bucket(points[id]);
        self.buckets[b.1 * self.cols + b.0].push(id as u32);
        if points.len() > 4 * self.buckets.len() && self.buckets.len() * 4 <= MAX_BUCKETS {
            self.resize(self.side / 2.0, points);
        }
    }

    /// The point nearest to `p` (the smallest index among equals).
    fn nearest(&self, points: &[Point], p: Point) -> usize {
        let (bx, by) = self.bucket(p);
        let mut best = (f64::INFINITY, usize::MAX);
        for ring in 0..self.cols.max(self.rows) {
            // every point of this ring of squares is at least this far from p
            let bound = ((ring as f64 - 1.0) * self.side - 2.0 * self.slack).max(0.0);
            if bound * bound > best.0 {
                break;
            }
            let (x_lo, x_hi) = (bx.saturating_sub(ring), (bx + ring).min(self.cols - 1));
            let (y_lo, y_hi) = (by.saturating_sub(ring), (by + ring).min(self.rows - 1));
            for y in y_lo..=y_hi {
                for x in x_lo..=x_hi {
                    if x.abs_diff(bx).max(y.abs_diff(by)) != ring {
                        continue;
                    }
                    for &i in &self.buckets[y * self.cols + x] {
                        let i = i as usize;
                        let d = points[i].dist2(p);
                        if d.total_cmp(&best.0).then(i.cmp(&best.1)).is_lt() {
                            best = (d, i);
                        }
                    }
                }
            }
        }
        best.1
    }

    /// The points within `r` of `p`, in increasing index.
    fn within(&self, points: &[Point], p: Point, r: f64) -> Vec<usize> {
        let reach = r + 2.0 * self.slack;
        let lo = self.bucket(Point::new(p.x - reach, p.y - reach));
        let hi = self.bucket(Point::new(p.x + reach, p.y + reach));
        let mut near = Vec::new();
        for y in lo.1..=hi.1 {
            for x in lo.0..=hi.0 {
                near.extend(
                    self.buckets[y * self.cols + x]
                        .iter()
                        .map(|&i| i as usize)
                        .filter(|&i| points[i].dist(p) <= r),
                );
            }
        }
        near.sort_unstable();
        near
    }
}

/// Runs RRT (`star = false`) or RRT* (`star = true`), showing `observer` the best route so far
/// every `SAMPLES_PER_ROUND` samples; a stop from it, or `deadline` (None: none) passing, ends
/// the sampling with that route.
pub fn plan(
    world: &World,
    params: RrtParams,
    seed: u64,
    star: bool,
    observer: &mut dyn Observer,
    deadline: Option<Instant>,
) -> Outcome {
    let mut rounds = Rounds::until(observer, SAMPLES_PER_ROUND, deadline);
    let s = &world.scenario;
    let (start, target) = (s.start_point(), s.target_point());
    let o = s.map.origin();
    let (x0, y0) = (o[0] as f64, o[1] as f64);
    let (w, h) = (f64::from(s.map.cells[0] - 1), f64::from(s.map.cells[1] - 1));
    let mut rng = Pcg64Mcg::seed_from_u64(seed);
    let mut grid = PointGrid::new(x0, y0, w, h);
    grid.insert(&[start], 0);
    let mut points = vec![start];
    let mut parent = vec![usize::MAX];
    let mut children: Vec<Vec<usize>> = vec![Vec::new()];
    let mut cost = vec![0.0];
    let mut goal: Option<usize> = None;
    // gamma of RRT*: large enough for asymptotic optimality in 2D (Karaman and Frazzoli)
    let gamma = 2.0 * (1.5 * w * h / std::f64::consts::PI).sqrt();
    // the route to tree node `g`, start first
    let route_to = |g: usize, points: &[Point], parent: &[usize]| {
        let mut route = vec![points[g]];
        let mut c = g;
        while parent[c] != usize::MAX {
            c = parent[c];
            route.push(points[c]);
        }
        route.reverse();
        route
    };
    for i in 0..params.iterations {
        // the samples before this one are counted here (so that `continue` skips nothing)
        if i > 0 && !rounds.tick(|| goal.map(|g| (cost[g], route_to(g, &points, &parent)))) {
            break;
        }
        let sample = if rng.random::<f64>() < params.goal_bias {
            target
        } else {
            Point::new(x0 + rng.random::<f64>() * w, y0 + rng.random::<f64>() * h)
        };
        let nearest = grid.nearest(&points, sample);
        let from = points[nearest];
        let d = from.dist(sample);
        if d < 1e-9 {
            continue;
        }
        let new = if d <= params.step_cells {
            sample
        } else {
            let t = params.step_cells / d;
            Point::new(
                from.x + t * (sample.x - from.x),
                from.y + t * (sample.y - from.y),
            )
        };
        if !world.segment_clear(from, new) {
            continue;
        }
        let (mut best_parent, mut best_cost) = (nearest, cost[nearest] + from.dist(new));
        let near: Vec<usize> = if star {
            let n = points.len() as f64 + 1.0;
            let r = params.rewire_radius_cells.min(gamma * (n.ln() / n).sqrt());
            grid.within(&points, new, r)
        } else {
            Vec::new()
        };
        for &i in &near {
            let c = cost[i] + points[i].dist(new);
            if c < best_cost && world.segment_clear(points[i], new) {
                (best_parent, best_cost) = (i, c);
            }
        }
        let id = points.len();
        points.push(new);
        grid.insert(&points, id);
        parent.push(best_parent);
        cost.push(best_cost);
        children.push(Vec::new());
        children[best_parent].push(id);
        for &i in &near {
            let c = best_cost + new.dist(points[i]);
            if c < cost[i] && world.segment_clear(new, points[i]) {
                let old = parent[i];
                children[old].retain(|&k| k != i);
                parent[i] = id;
                children[id].push(i);
                let delta = cost[i] - c;
                // the subtree of i gets cheaper by the same amount
                let mut stack = vec![i];
                while let Some(j) = stack.pop() {
                    cost[j] -= delta;
                    stack.extend_from_slice(&children[j]);
                }
            }
        }
        if new == target {
            if goal.is_none_or(|g| cost[id] < cost[g]) {
                goal = Some(id);
            }
            if !star {
                break;
            }
        }
    }
    let route = goal.map(|g| route_to(g, &points, &parent));
    Outcome::of_route(
        route,
        serde_json::to_value(&params).expect("parameters serialise"),
        rounds.termination(),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_grid_finds_what_a_scan_of_every_point_finds() {
        let mut rng = Pcg64Mcg::seed_from_u64(11);
        let (x0, y0, w, h) = (-20.0, 5.0, 63.0, 40.0);
        let mut grid = PointGrid::new(x0, y0, w, h);
        let mut points: Vec<Point> = Vec::new();
        let draw = |rng: &mut Pcg64Mcg| {
            // whole coordinates make ties; a few on the map's far edges
            let (u, v) = (rng.random::<f64>(), rng.random::<f64>());
            if rng.random::<f64>() < 0.3 {
                Point::new(x0 + (u * w).round(), y0 + (v * h).round())
            } else {
                Point::new(x0 + u * w, y0 + v * h)
            }
        };
        for _ in 0..3000 {
            let p = draw(&mut rng);
            points.push(p);
            grid.insert(&points, points.len() - 1);
            let q = draw(&mut rng);
            let scan = (0..points.len())
                .min_by(|&a, &b| points[a].dist2(q).total_cmp(&points[b].dist2(q)))
                .unwrap();
            assert_eq!(grid.nearest(&points, q), scan);
            let r = rng.random::<f64>() * 6.0;
            let near: Vec<usize> = (0..points.len())
                .filter(|&i| points[i].dist(q) <= r)
                .collect();
            assert_eq!(grid.within(&points, q, r), near);
        }
        assert!(grid.buckets.len() > 64, "the grid was made finer");
    }
}
