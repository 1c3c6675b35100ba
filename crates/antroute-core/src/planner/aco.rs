//! The paper's improved ant colony over the lattice (sections 3 and 4.6).
//!
//! Ants start at the start and walk, never revisiting a cell, until they reach the target, dead-end
//! or exceed the step limit. Each move is drawn by roulette wheel with probability proportional to
//! tau(s)^alpha * eta^beta * lambda(s)^gamma over the allowed successors (eqs. 4 and 5). Pheromone
//! lives on cells and follows the ant-cycle update (eqs. 6 and 7). The route is read off the best
//! pheromone, falling back to the best ant's path where that trail loops or dead-ends.

use crate::error::{Error, Result};
use crate::executor::{Executor, IterationStats, IterativeSolver, Observer};
use crate::geom::Point;
use crate::planner::{ColonyReport, Outcome, PathSource};
use crate::world::World;
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64Mcg;
use serde::{Deserialize, Serialize};
use std::time::Duration;

/// Most ants per iteration accepted.
pub const MAX_ANTS: usize = 100_000;
/// Most iterations accepted.
pub const MAX_ITERATIONS: usize = 1_000_000;
/// Largest alpha, beta or gamma accepted: keeps every weight inside f64's range (see `weights`).
pub const MAX_EXPONENT: f64 = 20.0;
/// Pheromone never evaporates below this, so it never becomes subnormal.
const TAU_FLOOR: f64 = 1e-300;
/// tau^alpha is floored here: with static weights >= f32::MIN_POSITIVE (1.2e-38) a product of the
/// two stays above 1e-238, so no allowed move gets probability zero and nothing underflows.
const TAU_ALPHA_FLOOR: f64 = 1e-200;

/// The visibility heuristic eta.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Heuristic {
    /// Visibility falls linearly with the distance to the target and is 0 at the farthest cell
    /// (the paper's NetLogo setup).
    Original,
    /// eta = 1 / (d_ij + d_jT), eq. (8).
    Improved,
}

/// How ants treat radar areas.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum RadarMode {
    /// A move that enters a radar area is never a successor: every route is feasible.
    Forbid,
    /// Only the threat factor lambda^gamma steers ants away, as in the paper; routes may break the
    /// radar constraint (the paper's "Break constraints") and are then reported infeasible.
    Weigh,
}

/// Parameters of the ant colony; every field has a default (the paper's best row of Table 7 and
/// its budget of Table 8).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct AcoParams {
    pub ants: usize,
    pub iterations: usize,
    /// Pheromone sensitivity factor.
    pub alpha: f64,
    /// Visibility sensitivity factor.
    pub beta: f64,
    /// Threat factor.
    pub gamma: f64,
    /// Volatilisation coefficient, in (0, 1].
    pub rho: f64,
    /// Pheromone an ant deposits per unit of route length (eq. 7: Q / L, L in cells).
    pub q: f64,
    /// Initial pheromone of every cell.
    pub tau0: f64,
    pub heuristic: Heuristic,
    pub radar: RadarMode,
    /// Moves an ant may make before it gives up; default 4 x (columns + rows).
    pub max_steps: Option<usize>,
    /// Wall-clock limit of the run, seconds; the iterations done by then count (not reproducible).
    pub time_limit_s: Option<f64>,
}

impl Default for AcoParams {
    fn default() -> Self {
        AcoParams {
            ants: 50,
            iterations: 200,
            alpha: 2.0,
            beta: 0.5,
            gamma: 5.0,
            rho: 0.2,
            q: 1.0,
            tau0: 1.0,
            heuristic: Heuristic::Improved,
            radar: RadarMode::Forbid,
            max_steps: None,
            time_limit_s: None,
        }
    }
}

impl AcoParams {
    /// Reads parameters from a JSON object, refusing unknown keys and values out of range.
    pub fn from_json(value: &serde_json::Value) -> Result<Self> {
        let params: AcoParams = serde_path_to_error::deserialize(value.clone()).map_err(|e| {
            let field = e.path().to_string();
            Error::parameter(
                field,
                crate::error::suggest_known_key(&e.inner().to_string()),
            )
        })?;
        params.validate()?;
        Ok(params)
    }

    /// Checks every parameter against its range.
    pub fn validate(&self) -> Result<()> {
        let limit = |field: &str, v: usize, max: usize| -> Result<()> {
            if v < 1 {
                Err(Error::parameter(
                    field,
                    format!("must be at least 1, got {v}"),
                ))
            } else if v > max {
                Err(Error::Limit {
                    location: crate::error::Location {
                        source: String::new(),
                        field: field.to_string(),
                        line: None,
                    },
                    message: format!("at most {max} are supported, got {v}"),
                })
            } else {
                Ok(())
            }
        };
        limit("ants", self.ants, MAX_ANTS)?;
        limit("iterations", self.iterations, MAX_ITERATIONS)?;
        if let Some(m) = self.max_steps {
            limit("max_steps", m, u32::MAX as usize)?;
        }
        for (field, v) in [
            ("alpha", self.alpha),
            ("beta", self.beta),
            ("gamma", self.gamma),
        ] {
            if !(v.is_finite() && (0.0..=MAX_EXPONENT).contains(&v)) {
                return Err(Error::parameter(
                    field,
                    format!("must be in [0, {MAX_EXPONENT}], got {v}"),
                ));
            }
        }
        if !(self.rho.is_finite() && self.rho > 0.0 && self.rho <= 1.0) {
            return Err(Error::parameter(
                "rho",
                format!("must be in (0, 1], got {}", self.rho),
            ));
        }
        for (field, v) in [("q", self.q), ("tau0", self.tau0)] {
            if !(v.is_finite() && v > 0.0 && v <= 1e100) {
                return Err(Error::parameter(
                    field,
                    format!("must be a positive finite number up to 1e100, got {v}"),
                ));
            }
        }
        if let Some(t) = self.time_limit_s
            && !(t.is_finite() && t > 0.0)
        {
            return Err(Error::parameter(
                "time_limit_s",
                format!("must be a positive number of seconds, got {t}"),
            ));
        }
        Ok(())
    }
}

/// The random stream of one ant: a function of (seed, iteration, ant) only, so that a run is the
/// same whatever order or thread the ants are walked in.
fn ant_rng(seed: u64, iteration: usize, ant: usize) -> Pcg64Mcg {
    fn splitmix(mut z: u64) -> u64 {
        z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    let key = splitmix(splitmix(splitmix(seed) ^ iteration as u64) ^ ant as u64);
    Pcg64Mcg::seed_from_u64(key)
}

/// Per-walker scratch: visit stamps avoid clearing a cell-sized array for every ant.
struct Walker {
    visited: Vec<u32>,
    stamp: u32,
    path: Vec<u32>,
}

impl Walker {
    fn new(cells: usize) -> Self {
        Walker {
            visited: vec![0; cells],
            stamp: 0,
            path: Vec::new(),
        }
    }

    fn next_stamp(&mut self) -> u32 {
        if self.stamp == u32::MAX {
            self.visited.fill(0);
            self.stamp = 0;
        }
        self.stamp += 1;
        self.stamp
    }
}

/// What one ant did.
struct Walk {
    arrived: bool,
    steps: u64,
    length: f64,
}

/// The colony's state between iterations.
pub struct Colony<'w> {
    world: &'w World,
    params: AcoParams,
    seed: u64,
    start: usize,
    target: usize,
    max_steps: usize,
    dirs: usize,
    /// eta^beta * lambda^gamma of each (cell, direction) move; 0 where the move is not allowed.
    weights: Vec<f32>,
    tau: Vec<f64>,
    /// tau^alpha, kept in step with tau.
    tau_alpha: Vec<f64>,
    decay_alpha: f64,
    delta: Vec<f64>,
    touched: Vec<u32>,
    walker: Walker,
    /// Cells of the ants that arrived in the current iteration, with their lengths.
    arrived_paths: Vec<u32>,
    arrived_spans: Vec<(usize, usize, f64)>,
    iteration: usize,
    best_path: Option<Vec<u32>>,
    best_length: f64,
    steps_total: u64,
    per_iteration: Vec<IterationStats>,
}

fn pow_alpha(x: f64, alpha: f64) -> f64 {
    let p = if alpha.fract() == 0.0 {
        x.powi(alpha as i32)
    } else {
        x.powf(alpha)
    };
    p.max(TAU_ALPHA_FLOOR)
}

impl<'w> Colony<'w> {
    pub fn new(world: &'w World, params: AcoParams, seed: u64) -> Self {
        let lattice = &world.lattice;
        let cells = lattice.cell_count();
        let dirs = lattice.dirs.len();
        let target_pt = world.scenario.target_point();
        let max_steps = params
            .max_steps
            .unwrap_or(4 * (lattice.cols + lattice.rows));
        let d_max = (0..cells)
            .map(|i| lattice.point(i).dist(target_pt))
            .fold(0.0, f64::max);
        let p_r = world.scenario.threat.detection_at_radius;
        let avoid = params.radar == RadarMode::Forbid;
        let mut weights = vec![0f32; cells * dirs];
        // lambda and the distance to the target depend on the cell a move lands on: compute once per cell.
        let landing: Vec<(f64, f64)> = (0..cells)
            .map(|i| {
                let p = lattice.point(i);
                // Threat cost 1 + T / P_r: 1 in free air, 2 on a radar area's edge; lambda is its
                // reciprocal (section 3 (2)), in (0, 1], so its log is finite and never positive.
                let lambda = 1.0 / (1.0 + world.threats.threat_at(p) / p_r);
                (lambda.ln(), p.dist(target_pt))
            })
            .collect();
        let log_pow = |exp: f64, v: f64| if exp == 0.0 { 0.0 } else { exp * v.ln() };
        for (cell, chunk) in weights.chunks_mut(dirs).enumerate() {
            let mask = lattice.allowed(cell, avoid);
            for (k, w) in chunk.iter_mut().enumerate() {
                if mask & (1 << k) == 0 {
                    continue;
                }
                let next = lattice.step(cell, k as u8);
                let (ln_lambda, d_jt) = landing[next];
                let eta = match params.heuristic {
                    Heuristic::Improved => 1.0 / (lattice.dir_len[k] + d_jt), // eq. (8)
                    Heuristic::Original => 1.0 - d_jt / d_max,
                };
                // eqs. (4), (5) in log space: eta^beta * lambda^gamma
                let log_w = log_pow(params.beta, eta) + params.gamma * ln_lambda;
                *w = (log_w.exp() as f32).max(f32::MIN_POSITIVE);
            }
        }
        let tau_alpha0 = pow_alpha(params.tau0, params.alpha);
        Colony {
            world,
            decay_alpha: (1.0 - params.rho).powf(params.alpha),
            seed,
            start: world.start_index(),
            target: world.target_index(),
            max_steps,
            dirs,
            weights,
            tau: vec![params.tau0; cells],
            tau_alpha: vec![tau_alpha0; cells],
            delta: vec![0.0; cells],
            touched: Vec::new(),
            walker: Walker::new(cells),
            arrived_paths: Vec::new(),
            arrived_spans: Vec::new(),
            iteration: 0,
            best_path: None,
            best_length: f64::INFINITY,
            steps_total: 0,
            per_iteration: Vec::new(),
            params,
        }
    }

    /// One ant's walk; its cells are left in `walker.path`.
    fn walk(&self, walker: &mut Walker, rng: &mut Pcg64Mcg) -> Walk {
        let lattice = &self.world.lattice;
        let stamp = walker.next_stamp();
        let visited = &mut walker.visited;
        let path = &mut walker.path;
        path.clear();
        path.push(self.start as u32);
        visited[self.start] = stamp;
        let (mut cell, mut prev) = (self.start, None);
        let mut length = 0.0;
        let mut cumulative = [0f64; 16];
        let mut choice = [0u8; 16];
        for step in 0..self.max_steps as u64 {
            let base = cell * self.dirs;
            let mut n = 0;
            let mut total = 0.0;
            for &k in lattice.next_dirs(prev) {
                let w = self.weights[base + k as usize];
                if w == 0.0 {
                    continue;
                }
                let next = lattice.step(cell, k);
                if visited[next] == stamp {
                    continue;
                }
                total += f64::from(w) * self.tau_alpha[next];
                cumulative[n] = total;
                choice[n] = k;
                n += 1;
            }
            if n == 0 {
                return Walk {
                    arrived: false,
                    steps: step,
                    length,
                };
            }
            // roulette wheel
            let spin = rng.random::<f64>() * total;
            let pick = cumulative[..n - 1]
                .iter()
                .take_while(|&&c| c <= spin)
                .count();
            let k = choice[pick];
            cell = lattice.step(cell, k);
            prev = Some(k);
            length += lattice.dir_len[k as usize];
            visited[cell] = stamp;
            path.push(cell as u32);
            if cell == self.target {
                return Walk {
                    arrived: true,
                    steps: step + 1,
                    length,
                };
            }
        }
        Walk {
            arrived: false,
            steps: self.max_steps as u64,
            length,
        }
    }

    /// Ant-cycle update, eqs. (6) and (7): tau = (1 - rho) tau + sum of Q / L_k over the ants that
    /// arrived. tau^alpha of a cell without deposit is scaled by (1 - rho)^alpha instead of being
    /// recomputed (equal up to rounding, and deterministic).
    fn update_pheromone(&mut self) {
        for &(from, to, length) in &self.arrived_spans {
            let deposit = self.params.q / length;
            for &c in &self.arrived_paths[from..to] {
                let c = c as usize;
                if self.delta[c] == 0.0 {
                    self.touched.push(c as u32);
                }
                self.delta[c] += deposit;
            }
        }
        let keep = 1.0 - self.params.rho;
        for t in &mut self.tau {
            *t = (*t * keep).max(TAU_FLOOR);
        }
        let decay = self.decay_alpha;
        for t in &mut self.tau_alpha {
            *t = (*t * decay).max(TAU_ALPHA_FLOOR);
        }
        for &c in &self.touched {
            let c = c as usize;
            self.tau[c] += self.delta[c];
            self.tau_alpha[c] = pow_alpha(self.tau[c], self.params.alpha);
            self.delta[c] = 0.0;
        }
        self.touched.clear();
    }

    /// Follows the highest pheromone from the start under the motion constraints; None where the
    /// trail dead-ends or runs past the step limit (it cannot revisit a cell, so a loop ends so).
    fn pheromone_route(&self) -> Option<Vec<u32>> {
        let lattice = &self.world.lattice;
        let mut visited = vec![false; lattice.cell_count()];
        let (mut cell, mut prev) = (self.start, None);
        visited[cell] = true;
        let mut path = vec![cell as u32];
        for _ in 0..self.max_steps {
            let base = cell * self.dirs;
            let mut best: Option<(u8, usize)> = None;
            for &k in lattice.next_dirs(prev) {
                if self.weights[base + k as usize] == 0.0 {
                    continue;
                }
                let next = lattice.step(cell, k);
                if visited[next] {
                    continue;
                }
                if best.is_none_or(|(_, b)| self.tau[next] > self.tau[b]) {
                    best = Some((k, next));
                }
            }
            let (k, next) = best?;
            visited[next] = true;
            path.push(next as u32);
            (cell, prev) = (next, Some(k));
            if cell == self.target {
                return Some(path);
            }
        }
        None
    }

    fn finish(self, termination: crate::executor::Termination) -> Outcome {
        let (route, source) = match (self.pheromone_route(), &self.best_path) {
            (Some(p), _) => (Some(p), Some(PathSource::Pheromone)),
            (None, Some(best)) => (Some(best.clone()), Some(PathSource::BestAnt)),
            (None, None) => (None, None),
        };
        let lattice = &self.world.lattice;
        let route: Option<Vec<Point>> =
            route.map(|cells| cells.iter().map(|&c| lattice.point(c as usize)).collect());
        let steps_first_iteration = self.per_iteration.first().map_or(0, |s| s.steps);
        Outcome {
            route,
            claims_feasible: self.params.radar == RadarMode::Forbid,
            parameters: serde_json::to_value(&self.params).expect("parameters serialise"),
            colony: Some(ColonyReport {
                path_source: source,
                steps_total: self.steps_total,
                steps_first_iteration,
                iterations: self.iteration,
                ants: self.params.ants,
                termination,
                per_iteration: self.per_iteration,
            }),
            pheromone: Some(self.tau),
        }
    }
}

impl IterativeSolver for Colony<'_> {
    fn next_iter(&mut self) -> IterationStats {
        let mut walker = std::mem::replace(&mut self.walker, Walker::new(0));
        self.arrived_paths.clear();
        self.arrived_spans.clear();
        let (mut steps, mut sum_len) = (0u64, 0.0);
        let mut iter_best = f64::INFINITY;
        for ant in 0..self.params.ants {
            let mut rng = ant_rng(self.seed, self.iteration, ant);
            let walk = self.walk(&mut walker, &mut rng);
            steps += walk.steps;
            if walk.arrived {
                let from = self.arrived_paths.len();
                self.arrived_paths.extend_from_slice(&walker.path);
                self.arrived_spans
                    .push((from, self.arrived_paths.len(), walk.length));
                sum_len += walk.length;
                iter_best = iter_best.min(walk.length);
                if walk.length < self.best_length {
                    self.best_length = walk.length;
                    self.best_path = Some(walker.path.clone());
                }
            }
        }
        self.walker = walker;
        self.update_pheromone();
        self.iteration += 1;
        self.steps_total += steps;
        let arrived = self.arrived_spans.len();
        let stats = IterationStats {
            iteration: self.iteration,
            steps,
            arrived,
            best_length_cells: (arrived > 0).then_some(iter_best),
            mean_length_cells: (arrived > 0).then(|| sum_len / arrived as f64),
            best_so_far_cells: self.best_path.as_ref().map(|_| self.best_length),
        };
        self.per_iteration.push(stats.clone());
        stats
    }
}

/// Runs the colony on `world` and returns its route, or no route when the target is unreachable.
pub fn plan(
    world: &World,
    params: AcoParams,
    seed: u64,
    observer: &mut dyn Observer,
) -> Result<Outcome> {
    let avoid = params.radar == RadarMode::Forbid;
    let mut executor = Executor::new(params.iterations);
    executor.time_limit = params.time_limit_s.map(Duration::from_secs_f64);
    let mut colony = Colony::new(world, params, seed);
    // An unreachable target is proven so up front instead of letting ants wander to their limit.
    if !world.lattice.reachable(colony.start, colony.target, avoid) {
        return Ok(colony.finish(crate::executor::Termination::MaxIterations));
    }
    let termination = executor.run(&mut colony, observer);
    Ok(colony.finish(termination))
}
