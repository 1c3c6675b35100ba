//! The paper's improved ant colony over the lattice (sections 3 and 4.6).
//!
//! Ants start at the start and walk, never revisiting a cell, until they reach the target, dead-end
//! or exceed the step limit. Each move is drawn by roulette wheel with probability proportional to
//! tau(s)^alpha * eta^beta * lambda(s)^gamma over the allowed successors (eqs. 4 and 5). Pheromone
//! lives on cells and follows the ant-cycle update (eqs. 6 and 7). The route is read off the best
//! pheromone, falling back to the best ant's path where that trail loops or dead-ends.

use crate::error::{Error, Result};
use crate::executor::{
    Budget, Executor, IterationStats, IterativeSolver, Observer, Termination, beside,
};
use crate::geom::Point;
use crate::planner::rules::{Allowed, Rule, check_typed};
use crate::planner::team::{StopOnDrop, Team, cores, threads_pay};
use crate::planner::{ColonyReport, Guarantee, Outcome, PathSource, lattice};
use crate::world::World;
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64Mcg;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::time::{Duration, Instant};

/// Most ants per iteration accepted.
pub const MAX_ANTS: usize = 100_000;
/// Most iterations accepted.
pub const MAX_ITERATIONS: usize = 1_000_000;
/// Smallest map on which `threads = 0` walks ants in parallel.
pub const PARALLEL_MIN_CELLS: usize = 128 * 128;
/// Most threads accepted.
pub const MAX_THREADS: usize = 1024;
/// Most ant walks (ants x iterations) in one run.
pub const MAX_WALKS: usize = 1_000_000_000;
/// Largest alpha, beta or gamma accepted: keeps every weight inside f64's range (see `weights`).
pub const MAX_EXPONENT: f64 = 20.0;
/// Pheromone never evaporates below this, so it never becomes subnormal.
const TAU_FLOOR: f64 = 1e-300;
/// Pheromone never grows above this, so that a stored value (the true one over the lazy
/// evaporation's scale, which stays >= 1e-100) stays below 1e300. With the accepted parameters
/// only MAX-MIN's tau_max = Q / (rho L) reaches it, for a tiny rho: the paper's deposits add up to
/// at most `MAX_WALKS` x Q / L (Q <= 1e100, L >= 1 cell) + tau0 < 1.1e109.
const TAU_CAP: f64 = 1e200;
/// tau^alpha (relative to the trail's unit, see `Trail`) is floored here: with static weights
/// in [f32::MIN_POSITIVE, 1] (1.2e-38) a product of the two stays above 1e-238, so no allowed move
/// gets probability zero and no sum of them is subnormal.
const TAU_ALPHA_FLOOR: f64 = 1e-200;
/// The trail is rescaled before the relative tau^alpha of its largest value exceeds 2^880: a
/// wheel's sum of at most 16 products with static weights <= 1 then stays below 2^885, finite.
const ALPHA_EXP_MAX: f64 = 880.0;
/// The trail is rescaled when the relative tau^alpha of its largest value falls below 2^-600,
/// well above the floor (about 2^-664), so that the trail's ratios are never lost to the floor
/// while its values are merely small.
const ALPHA_EXP_MIN: f64 = -600.0;

/// Every visibility heuristic `heuristic` accepts, as spelt in parameters.
pub const HEURISTICS: &[&str] = &["original", "improved", "geodesic", "progress"];
/// Every colony `variant`.
pub const VARIANTS: &[&str] = &["paper", "mmas"];
/// Every `pheromone` placement.
pub const PHEROMONES: &[&str] = &["cell", "move"];
/// Every `radar` mode.
pub const RADAR_MODES: &[&str] = &["forbid", "weigh"];

/// The visibility heuristic eta.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Heuristic {
    /// Visibility falls linearly with the distance to the target and is 0 at the farthest cell
    /// (the paper's NetLogo setup).
    Original,
    /// eta = 1 / (d_ij + d_jT), eq. (8).
    Improved,
    /// eq. (8) with d_jT the obstacle-aware distance to the target along allowed lattice moves
    /// (ignoring the turn limit) instead of the straight line: ants see which way round a radar
    /// is shorter. Cells that cannot reach the target get visibility 0.
    Geodesic,
    /// The progress a move makes along that obstacle-aware distance, per unit of its length:
    /// eta = (1 + (g_i - g_j) / d_ij) / 2, 1 for a move straight down the distance field, 1/2
    /// for one across it, 0 for one straight back.
    Progress,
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

/// Which algorithm the colony runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Variant {
    /// The paper exactly: every ant that arrives deposits Q / L (ant-cycle), no pheromone bounds,
    /// no local improvement.
    Paper,
    /// MAX-MIN Ant System (Stuetzle and Hoos, 2000): only the iteration-best or best-so-far ant
    /// deposits, pheromone is kept in [tau_min, tau_max], it is reset on stagnation, and the final
    /// route is improved by an exact search in a corridor around it.
    Mmas,
}

/// What pheromone is attached to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum PheromoneOn {
    /// One value per cell, as in the paper.
    Cell,
    /// One value per move (cell, direction): the colony learns headings, not only places.
    Move,
}

/// Parameters of the ant colony. Every field has a default that depends on `variant`: for
/// `paper`, the paper's best row of Table 7 and its budget of Table 8.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AcoParams {
    pub variant: Variant,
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
    /// Initial pheromone (for `mmas`, until the first route sets it to tau_max).
    pub tau0: f64,
    pub heuristic: Heuristic,
    pub radar: RadarMode,
    pub pheromone: PheromoneOn,
    /// `mmas`: improve the final route by an exact search in a corridor around it.
    pub refine: bool,
    /// `mmas`: reset the pheromone to tau_max after this many iterations without improvement.
    pub restart_after: usize,
    /// `mmas`: probability of rebuilding the best route once converged, which sets tau_min.
    pub p_best: f64,
    /// `mmas`: the best-so-far ant deposits every this many iterations, the iteration-best otherwise.
    pub best_so_far_every: usize,
    /// Never move into a (cell, heading) state from which the target cannot be reached (a radar
    /// wall or map edge the UAV can no longer turn away from). Off by default: ants that would
    /// have died then wander on; with the `progress` visibility it made plans 1.6 times slower
    /// and the colony's own routes worse (worst gap over 36 scenarios x 20 seeds 87 % against
    /// 7.4 % without), for no gain after the local improvement.
    pub prune_dead_ends: bool,
    /// Moves an ant may make before it gives up; default 4 x (columns + rows).
    pub max_steps: Option<usize>,
    /// Wall-clock limit of the run, seconds; the iterations done by then count (not reproducible).
    pub time_limit_s: Option<f64>,
    /// Threads that set up the colony and walk the ants of an iteration: 0 = the engine's
    /// choice: every core the process may use (`std::thread::available_parallelism`, which
    /// reads the affinity mask and the cgroup quota) on maps of at least `PARALLEL_MIN_CELLS`
    /// cells, provided a one-time calibration per process (about 3 ms, on the first such plan)
    /// found two threads at least 1.25 times as fast as one; else one thread, as on smaller
    /// maps (where a thread hand-off costs more than it saves). The result's `threads` says how
    /// many ran. Results are identical for any number of threads.
    pub threads: usize,
}

impl AcoParams {
    /// The defaults of a variant.
    pub fn defaults(variant: Variant) -> Self {
        let paper = AcoParams {
            variant,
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
            pheromone: PheromoneOn::Cell,
            refine: false,
            restart_after: 0,
            p_best: 0.05,
            best_so_far_every: 5,
            prune_dead_ends: false,
            max_steps: None,
            time_limit_s: None,
            threads: 0,
        };
        match variant {
            Variant::Paper => paper,
            Variant::Mmas => AcoParams {
                alpha: 1.0,
                beta: 5.0,
                heuristic: Heuristic::Progress,
                gamma: 5.0,
                rho: 0.1,
                pheromone: PheromoneOn::Move,
                refine: true,
                restart_after: 40,
                ..paper
            },
        }
    }
}

impl Default for AcoParams {
    fn default() -> Self {
        AcoParams::defaults(Variant::Mmas)
    }
}

impl AcoParams {
    /// Reads parameters from a JSON object over the defaults of its `variant` (default `mmas`),
    /// refusing unknown keys and values out of range.
    pub fn from_json(value: &serde_json::Value) -> Result<Self> {
        let variant = match value.get("variant") {
            None => Variant::Mmas,
            Some(v) => Variant::deserialize(v)
                .map_err(|e| Error::parameter("variant", crate::error::humanize(&e.to_string())))?,
        };
        let params = super::parse_over(&AcoParams::defaults(variant), value, RULES)?;
        params.validate()?;
        Ok(params)
    }

    /// Checks every parameter against its range (`RULES`) and the run against `MAX_WALKS`.
    pub fn validate(&self) -> Result<()> {
        check_typed(RULES, self)?;
        if self.ants * self.iterations > MAX_WALKS {
            return Err(Error::Limit {
                location: crate::error::Location {
                    source: String::new(),
                    field: "ants x iterations".to_string(),
                    line: None,
                },
                message: format!(
                    "at most {MAX_WALKS} are supported, got {}",
                    self.ants * self.iterations
                ),
            });
        }
        Ok(())
    }
}

/// Longest time limit accepted, seconds (11.6 days).
pub const MAX_TIME_LIMIT_S: f64 = 1e6;

/// A whole-number parameter from `min` to `max`.
const fn whole(min: u64, max: u64, limit: bool, note: &'static str) -> Allowed {
    Allowed::Whole {
        min,
        max,
        limit,
        note,
    }
}

/// An exponent alpha, beta or gamma.
const EXPONENT: Allowed = Allowed::Number {
    ok: |v| (0.0..=MAX_EXPONENT).contains(&v),
    shown: "in [0, 20]",
};

/// What each parameter of the colony allows (the enumerations and switches are the reader's).
const RULES: &[Rule<AcoParams>] = &[
    Rule {
        field: "ants",
        allowed: whole(1, MAX_ANTS as u64, true, ""),
        get: |p| Some(p.ants as f64),
    },
    Rule {
        field: "iterations",
        allowed: whole(1, MAX_ITERATIONS as u64, true, ""),
        get: |p| Some(p.iterations as f64),
    },
    Rule {
        field: "alpha",
        allowed: EXPONENT,
        get: |p| Some(p.alpha),
    },
    Rule {
        field: "beta",
        allowed: EXPONENT,
        get: |p| Some(p.beta),
    },
    Rule {
        field: "gamma",
        allowed: EXPONENT,
        get: |p| Some(p.gamma),
    },
    Rule {
        field: "rho",
        allowed: Allowed::Number {
            ok: |v| v > 0.0 && v <= 1.0,
            shown: "in (0, 1]",
        },
        get: |p| Some(p.rho),
    },
    Rule {
        field: "q",
        allowed: Allowed::Number {
            ok: |v| v > 0.0 && v <= 1e100,
            shown: "a positive finite number up to 1e100",
        },
        get: |p| Some(p.q),
    },
    Rule {
        field: "tau0",
        allowed: Allowed::Number {
            ok: |v| v > 0.0 && v <= 1e100,
            shown: "a positive finite number up to 1e100",
        },
        get: |p| Some(p.tau0),
    },
    Rule {
        field: "restart_after",
        allowed: whole(0, MAX_ITERATIONS as u64, false, " (0 = never)"),
        get: |p| Some(p.restart_after as f64),
    },
    Rule {
        field: "p_best",
        allowed: Allowed::Number {
            ok: |v| v > 0.0 && v < 1.0,
            shown: "in (0, 1)",
        },
        get: |p| Some(p.p_best),
    },
    Rule {
        field: "best_so_far_every",
        allowed: whole(1, MAX_ITERATIONS as u64, false, ""),
        get: |p| Some(p.best_so_far_every as f64),
    },
    Rule {
        field: "max_steps",
        allowed: whole(1, u32::MAX as u64, true, " (empty = 4 x (columns + rows))"),
        get: |p| p.max_steps.map(|m| m as f64),
    },
    Rule {
        field: "time_limit_s",
        allowed: Allowed::Number {
            ok: |v| v > 0.0 && v <= MAX_TIME_LIMIT_S,
            shown: "a positive number of seconds up to 1e6",
        },
        get: |p| p.time_limit_s,
    },
    Rule {
        field: "threads",
        allowed: whole(0, MAX_THREADS as u64, false, " (0 = the engine's choice)"),
        get: |p| Some(p.threads as f64),
    },
];

fn splitmix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The key of an iteration's random streams (`ant_rng`), found once per iteration.
fn iteration_key(seed: u64, iteration: usize) -> u64 {
    splitmix(splitmix(seed) ^ iteration as u64)
}

/// The random stream of one ant of the iteration whose key is `iteration_key`: a function of
/// (seed, iteration, ant) only, so that a run is the same whatever order or thread the ants are
/// walked in.
fn ant_rng(iteration_key: u64, ant: usize) -> Pcg64Mcg {
    Pcg64Mcg::seed_from_u64(splitmix(iteration_key ^ ant as u64))
}

/// Ants one thread walks at once under MAX-MIN, interleaved step by step. Its wheel is
/// branch-free (see `Colony::step`), so a step is one chain of dependent loads and arithmetic
/// (cell, weights, sum, spin, pick, next cell) that leaves the core waiting; the steps of another
/// ant are independent and fill that time. Measured on `paper-four-threats` (2.6 GHz Xeon), the
/// paper's budget per plan: with the first session's walk one lane 4.4 ms, two 3.4 ms, four
/// 3.7 ms (more lane state than registers); with the fixed-size wheel and the step's `View`,
/// two lanes 1.98-2.02 ms, three 1.68-1.70, four 1.63-1.70, five 1.66-1.69, six 1.71-1.73. On
/// 256 x 256 (200 ants x 100 iterations, one thread) two lanes 57 ms, four 43-45, five 41-45.
pub(crate) const LANES: usize = 4;

/// Hands out the ants of an iteration to the threads in chunks, so that a thread that finishes
/// early takes more; which thread walks an ant never changes its walk (its stream is its own, and
/// routes are gathered in ant order).
struct Dispenser<'a> {
    next: &'a std::sync::atomic::AtomicUsize,
    ants: usize,
    chunk: usize,
}

impl Dispenser<'_> {
    /// The next chunk of ants, None when all are taken.
    fn take(&mut self) -> Option<std::ops::Range<usize>> {
        let start = self
            .next
            .fetch_add(self.chunk, std::sync::atomic::Ordering::Relaxed);
        (start < self.ants).then(|| start..(start + self.chunk).min(self.ants))
    }
}

/// The start of an ant: its stream after the first draw, and its first move (a slot of the
/// iteration's start wheel), None when the start has no open move.
#[derive(Clone)]
struct Start {
    ant: usize,
    rng: Pcg64Mcg,
    pick: Option<u8>,
}

/// The starts of the chunk of ants a walker is walking, prepared together (`Colony::next_start`):
/// an ant's seeding and first draw are a chain of dependent multiplications, and those of
/// different ants overlap when they are found in one loop.
struct Starts {
    starts: Vec<Start>,
    taken: usize,
}

/// `slice[i]` without the bounds check, for the hot loop.
///
/// # Safety
/// `i < slice.len()`; debug builds assert it, and the property tests (`tests/properties.rs`) walk
/// colonies of every variant and pheromone layout from the corners of random maps in debug builds.
#[inline(always)]
unsafe fn read<T: Copy>(slice: &[T], i: usize) -> T {
    debug_assert!(i < slice.len(), "index {i} of {}", slice.len());
    // SAFETY: the caller guarantees i < len
    unsafe { *slice.get_unchecked(i) }
}

/// `slice[i] = value` without the bounds check, for the hot loop.
///
/// # Safety
/// `i < slice.len()`; debug builds (every test) assert it.
#[inline(always)]
unsafe fn write<T>(slice: &mut [T], i: usize, value: T) {
    debug_assert!(i < slice.len(), "index {i} of {}", slice.len());
    // SAFETY: the caller guarantees i < len
    unsafe { *slice.get_unchecked_mut(i) = value }
}

/// The walk of one ant in a lane. Written on every step, so aligned to cache lines of its own:
/// the lanes of two threads' walkers sit side by side on the heap, and sharing a line between
/// them made two threads hardly faster than one.
#[repr(align(128))]
struct Lane {
    ant: usize,
    rng: Pcg64Mcg,
    cell: usize,
    prev: usize,
    steps: u64,
    /// The stamp of the current walk in `visited`.
    stamp: u32,
    /// Visit stamps of this lane's walks (a cell is visited by the current walk if it holds
    /// `stamp`, so no walk clears it): the map's cells with `margin` unused slots on each side,
    /// cell c at `margin + c`, so that a move of any direction from any cell has a slot to look
    /// at (`Colony::step`).
    visited: Vec<u32>,
    /// The cells of the walk, `steps + 1` of them in use; sized for the longest walk.
    path: Vec<u32>,
    /// The direction of each move, `steps` of them in use.
    dirs: Vec<u8>,
    /// Set when a move failed `advance`'s check: never, by proof.
    broken: bool,
}

impl Lane {
    /// A lane for walks of at most `max_moves` moves on `cells` cells.
    fn new(cells: usize, margin: usize, max_moves: usize) -> Self {
        Lane {
            ant: 0,
            rng: Pcg64Mcg::seed_from_u64(0),
            cell: 0,
            prev: 0,
            steps: 0,
            stamp: 0,
            visited: vec![0; cells + 2 * margin],
            path: vec![0; max_moves + 1],
            dirs: vec![0; max_moves],
            broken: false,
        }
    }

    /// Takes a stamp the visit stamps do not hold yet for a new walk.
    fn next_stamp(&mut self) {
        if self.stamp == u32::MAX {
            self.clear_stamps();
        }
        self.stamp += 1;
    }

    /// Clears the visit stamps, once in 4 billion walks.
    #[cold]
    #[inline(never)]
    fn clear_stamps(&mut self) {
        self.visited.fill(0);
        self.stamp = 0;
    }
}

/// What the walks of one thread leave: the routes of the ants that arrived and the moves made.
struct WalkLog {
    /// Routes of the arrived ants of the last block, the first `n_tours` (the colony puts all
    /// threads' routes in ant order).
    tours: Vec<Tour>,
    n_tours: usize,
    /// Moves made by the ants of the last block.
    steps: u64,
}

/// Scratch of one thread: its lanes and what their walks left. Aligned to its own cache lines:
/// walkers of different threads sit side by side in one vector and are written on every walk
/// (without the alignment two threads shared a line and parallel walking ran 25 % slower).
#[repr(align(128))]
struct Walker {
    lanes: Vec<Lane>,
    log: WalkLog,
    starts: Starts,
}

impl Walker {
    /// A walker of `lanes` lanes for walks of at most `max_moves` moves on `cells` cells.
    fn new(cells: usize, margin: usize, lanes: usize, max_moves: usize) -> Self {
        Walker {
            lanes: (0..lanes)
                .map(|_| Lane::new(cells, margin, max_moves))
                .collect(),
            log: WalkLog {
                tours: Vec::new(),
                n_tours: 0,
                steps: 0,
            },
            starts: Starts {
                starts: Vec::new(),
                taken: 0,
            },
        }
    }
}

impl WalkLog {
    /// Records the end of `lane`'s walk: its moves, and its route if it `arrived`, whose length
    /// is the sum of its moves' lengths `len` in the order walked.
    fn end_walk(&mut self, lane: &Lane, arrived: bool, len: &[f64; 16]) {
        self.steps += lane.steps;
        if !arrived {
            return;
        }
        if self.n_tours == self.tours.len() {
            self.tours.push(Tour {
                ant: 0,
                cells: Vec::new(),
                dirs: Vec::new(),
                length: 0.0,
            });
        }
        let tour = &mut self.tours[self.n_tours];
        tour.ant = lane.ant;
        let moves = lane.steps as usize;
        tour.cells.clear();
        tour.cells.extend_from_slice(&lane.path[..=moves]);
        tour.dirs.clear();
        tour.dirs.extend_from_slice(&lane.dirs[..moves]);
        tour.length = tour.dirs.iter().map(|&k| len[k as usize]).sum();
        self.n_tours += 1;
    }
}

/// The lattice's moves as fixed-size tables for the hot loop: the directions allowed after each
/// direction (index 16: the first move) with their index offsets, and the length of each.
struct Hops {
    turns: [TurnSet; 17],
    start: usize,
    len: [f64; 16],
    /// The number of directions allowed after every move when it is the same for all, else 0.
    uniform: usize,
}

/// The directions allowed after one direction, padded to 256 bytes so that a step finds its set
/// with a shift rather than a multiplication (1.5-2 % of a MAX-MIN plan on the paper's map).
#[derive(Clone, Copy, Default)]
#[repr(align(256))]
struct TurnSet {
    dirs: [u8; 16],
    /// The index offset of each of `dirs`.
    offsets: [isize; 16],
    len: usize,
}

impl Hops {
    fn new(lattice: &crate::motion::Lattice) -> Self {
        let set = |ks: &[u8]| {
            let mut t = TurnSet::default();
            t.dirs[..ks.len()].copy_from_slice(ks);
            for (o, &k) in t.offsets.iter_mut().zip(ks) {
                *o = lattice.offsets[k as usize];
            }
            t.len = ks.len();
            t
        };
        let mut turns = [TurnSet::default(); 17];
        for (d, ks) in lattice.turns.iter().enumerate() {
            turns[d] = set(ks);
        }
        turns[16] = set(&lattice.start_dirs);
        let mut len = [0f64; 16];
        len[..lattice.dirs.len()].copy_from_slice(&lattice.dir_len);
        let first = lattice.turns.first().map_or(0, Vec::len);
        let uniform = if lattice.turns.iter().all(|t| t.len() == first) {
            first
        } else {
            0
        };
        Hops {
            turns,
            start: 16,
            len,
            uniform,
        }
    }
}

/// The roulette wheel of the first move of an iteration's ants (`Colony::start_wheel`) and the
/// key of their random streams: written once per iteration, read by every thread's walks, on
/// cache lines of its own.
#[derive(Clone, Copy)]
#[repr(align(128))]
struct StartWheel {
    cumulative: [f64; 16],
    total: f64,
    key: u64,
}

/// What a step reads, taken out of the colony once per block of walks, so that the loop holds
/// plain slices and numbers instead of following the colony's pointers on every step.
#[derive(Clone, Copy)]
struct View<'a> {
    weights: &'a [f32],
    /// The trail's stored tau^alpha, with its scale and floor (`Trail`).
    stored_alpha: &'a [f64],
    scale_alpha: f64,
    lo_alpha: f64,
    hops: &'a Hops,
    dirs: usize,
    margin: usize,
    target: usize,
    max_steps: u64,
    /// The map's cells, and the most moves a lane has room for (`advance`).
    cells: usize,
    max_moves: u64,
}

/// What the walks of a colony read and nothing writes while it runs, on cache lines of its
/// own: the helper threads keep it in their caches while the colony's bookkeeping, which changes
/// every iteration, sits beside it (sharing lines with it made every iteration of a helper start
/// with cache misses).
#[repr(align(128))]
struct Walk {
    seed: u64,
    start: usize,
    target: usize,
    max_steps: usize,
    dirs: usize,
    /// Unused visit slots on each side of a lane's cells: the largest index offset of a move.
    margin: usize,
    /// The map's cells, and the moves a lane has room for: min(max_steps, cells - 1).
    cells: usize,
    max_moves: usize,
    /// eta^beta * lambda^gamma of each (cell, direction) move; 0 where the move is not allowed.
    weights: std::sync::Arc<Vec<f32>>,
    hops: Hops,
}

/// A route an ant walked: its cells and the direction of each move.
struct Tour {
    ant: usize,
    cells: Vec<u32>,
    dirs: Vec<u8>,
    length: f64,
}

impl Clone for Tour {
    fn clone(&self) -> Self {
        Tour {
            ant: self.ant,
            cells: self.cells.clone(),
            dirs: self.dirs.clone(),
            length: self.length,
        }
    }

    /// Copies into the buffers already held (the colony gathers its routes into reused tours).
    fn clone_from(&mut self, source: &Self) {
        self.ant = source.ant;
        self.cells.clone_from(&source.cells);
        self.dirs.clone_from(&source.dirs);
        self.length = source.length;
    }
}

/// The colony's state between iterations.
pub struct Colony<'w> {
    world: &'w World,
    params: AcoParams,
    /// What the walks read, on cache lines of its own.
    walk: Walk,
    /// The wheel of this iteration's first moves.
    start_wheel: StartWheel,
    /// Pheromone per cell or per move (`PheromoneOn`).
    trail: Trail,
    decay_alpha: f64,
    delta: Vec<f64>,
    touched: Vec<u32>,
    /// The ants that arrived in the current iteration, in ant order: (walker, index) of each
    /// one's route in its walker's log, where the routes stay (gathering them is not copying).
    arrived: Vec<(u32, u32)>,
    iteration: usize,
    best: Option<Tour>,
    improved_at: usize,
    /// The shortest route of the current restart epoch, and those of the epochs before: the
    /// candidates of the final local improvement, which may lie round different radars.
    epoch_best: Option<Tour>,
    archive: Vec<Tour>,
    steps_total: u64,
    restarts: usize,
    per_iteration: Vec<IterationStats>,
    /// The helpers that walk ants beside this thread; None walks them all on this thread.
    team: Option<std::sync::Arc<Team>>,
    /// One scratch per thread.
    walkers: Vec<Walker>,
    /// Whether a walk failed `advance`'s check (impossible, by proof): the plan fails.
    broken: bool,
}

/// Pheromone values with lazy evaporation: the true value of slot i is max(stored[i] * scale, lo),
/// so evaporating every slot is one multiplication of `scale`; tau^alpha is kept the same way.
/// Clamping at the lower bound on reading gives the same values as clamping every slot after
/// every evaporation, because the bound never decreases during a run.
///
/// tau stays in [`TAU_FLOOR`, `TAU_CAP`]; tau^alpha would not (1e109^20 overflows, 1e-300^20
/// underflows), so the trail keeps (tau / 2^m)^alpha instead, relative to a unit 2^m that follows
/// its largest value: `peak`, an upper bound of every slot's tau (the exact largest value in exact
/// arithmetic). Every roulette probability is a ratio of these, the same whatever the unit. The
/// unit moves (`rescale`: m becomes the binary exponent of the peak, and every slot's tau^alpha is
/// recomputed from its tau) only when the peak's relative tau^alpha would leave
/// [2^`ALPHA_EXP_MIN`, 2^`ALPHA_EXP_MAX`]: with the default parameters it never does, m stays 0
/// and every value is the plain tau^alpha, bit for bit. So at every read a slot's relative
/// tau^alpha lies in [`TAU_ALPHA_FLOOR`, 2^`ALPHA_EXP_MAX` (1 + 1e-9)] (the growth past the peak is
/// rounding), finite and positive, for any accepted alpha, rho, Q and tau0.
#[repr(align(128))]
struct Trail {
    stored: Vec<f64>,
    stored_alpha: Vec<f64>,
    scale: f64,
    scale_alpha: f64,
    lo: f64,
    lo_alpha: f64,
    hi: f64,
    alpha: Exponent,
    /// alpha as given, for the rescaling thresholds.
    alpha_value: f64,
    /// An upper bound of every slot's true tau, at least `lo`.
    peak: f64,
    /// 2^-m: tau^alpha is kept as (tau * unit)^alpha.
    unit: f64,
    /// The unit moves when `peak` exceeds `above` or falls below `below`.
    above: f64,
    below: f64,
    /// How many times the unit moved (for the tests).
    rescales: usize,
    /// Whether MAX-MIN bounds are set (`set_bounds`).
    bounded: bool,
}

impl Trail {
    /// A trail of `slots` slots holding `tau0`, filled on the team's threads if there is one.
    fn new(slots: usize, tau0: f64, alpha: f64, team: Option<&Team>) -> Self {
        let mut trail = Trail {
            stored: pooled(slots),
            stored_alpha: pooled(slots),
            scale: 1.0,
            scale_alpha: 1.0,
            lo: TAU_FLOOR,
            lo_alpha: TAU_ALPHA_FLOOR,
            hi: TAU_CAP,
            alpha: Exponent::of(alpha),
            alpha_value: alpha,
            peak: TAU_FLOOR,
            unit: 1.0,
            above: f64::INFINITY,
            below: 0.0,
            rescales: 0,
            bounded: false,
        };
        trail.set_unit(0);
        trail.fill(tau0, team);
        trail
    }

    /// Makes 2^m the unit of tau^alpha and sets the thresholds that move it again; the slots'
    /// tau^alpha are the caller's to recompute. m is the binary exponent of a value in
    /// [`TAU_FLOOR`, `TAU_CAP`] (-997 to 664), so 2^-m is a normal f64.
    fn set_unit(&mut self, m: i32) {
        debug_assert!((-1000..=700).contains(&m), "unit 2^{m}");
        self.unit = f64::from_bits(((1023 - m) as u64) << 52);
        (self.above, self.below) = if self.alpha_value > 0.0 {
            let m = f64::from(m);
            (
                2f64.powf(m + ALPHA_EXP_MAX / self.alpha_value),
                2f64.powf(m + ALPHA_EXP_MIN / self.alpha_value),
            )
        } else {
            // tau^0 = 1 whatever tau is
            (f64::INFINITY, 0.0)
        };
    }

    /// (tau * unit)^alpha floored at `TAU_ALPHA_FLOOR`: with the unit 1, `pow_alpha`.
    #[inline]
    fn pow_rel(&self, tau: f64) -> f64 {
        pow_alpha(tau * self.unit, self.alpha)
    }

    /// Moves the unit to the binary exponent of the peak (whose relative tau^alpha is then in
    /// [1, 2^alpha)) and recomputes every slot's tau^alpha from its tau. Rare: a move needs the
    /// peak to change by a factor of 2^(600 / alpha) at least.
    #[cold]
    #[inline(never)]
    fn rescale(&mut self) {
        // the peak is normal: in [TAU_FLOOR, TAU_CAP]
        let m = ((self.peak.to_bits() >> 52) & 0x7ff) as i32 - 1023;
        self.set_unit(m);
        for i in 0..self.stored.len() {
            self.stored_alpha[i] = self.pow_rel(self.value(i));
        }
        self.scale_alpha = 1.0;
        self.lo_alpha = self.pow_rel(self.lo);
        self.rescales += 1;
    }

    /// Moves the unit if the peak left its window (called once per iteration, after the
    /// pheromone update: a peak that only grew past `above` was caught where it grew).
    fn settle(&mut self) {
        if !(self.peak >= self.below && self.peak <= self.above) {
            self.rescale();
        }
    }

    /// tau^alpha of a slot, relative to the unit.
    #[inline]
    fn weight(&self, i: usize) -> f64 {
        self.scaled_alpha(self.stored_alpha[i])
    }

    /// The true (relative) tau^alpha of a stored one.
    #[inline(always)]
    fn scaled_alpha(&self, stored: f64) -> f64 {
        true_alpha(stored, self.scale_alpha, self.lo_alpha)
    }

    /// tau of a slot.
    #[inline]
    fn value(&self, i: usize) -> f64 {
        (self.stored[i] * self.scale).max(self.lo)
    }

    fn evaporate(&mut self, keep: f64, keep_alpha: f64) {
        self.scale *= keep;
        self.scale_alpha *= keep_alpha;
        self.peak = (self.peak * keep).max(self.lo);
        if self.scale < 1e-100 || self.scale_alpha < 1e-100 {
            for i in 0..self.stored.len() {
                let (v, w) = (self.value(i), self.weight(i));
                self.stored[i] = v;
                self.stored_alpha[i] = w;
            }
            self.scale = 1.0;
            self.scale_alpha = 1.0;
        }
    }

    fn add(&mut self, i: usize, delta: f64) {
        // delta >= 0 is finite (Q / L with L >= 1, summed over at most MAX_ANTS ants), and so
        // is v, in [lo, hi]
        let v = (self.value(i) + delta).min(self.hi);
        self.stored[i] = v / self.scale;
        if v > self.peak {
            self.peak = v;
            if v > self.above {
                // before v^alpha is taken: it might overflow in the old unit
                self.rescale();
            }
        }
        self.stored_alpha[i] = self.pow_rel(v) / self.scale_alpha;
    }

    /// tau_max, once MAX-MIN bounds are set.
    fn upper_bound(&self) -> Option<f64> {
        self.bounded.then_some(self.hi)
    }

    fn set_bounds(&mut self, lo: f64, hi: f64) {
        self.bounded = true;
        self.hi = hi.clamp(TAU_FLOOR, TAU_CAP);
        self.lo = lo.max(TAU_FLOOR).min(self.hi);
        // every slot reads at least lo
        self.peak = self.peak.max(self.lo);
        if self.peak > self.above {
            self.rescale();
        }
        self.lo_alpha = self.pow_rel(self.lo);
    }

    /// Sets every slot to `value` (clamped into [`TAU_FLOOR`, `TAU_CAP`]), on the team's threads
    /// if there is one.
    fn fill(&mut self, value: f64, team: Option<&Team>) {
        let value = value.clamp(TAU_FLOOR, TAU_CAP);
        self.peak = value.max(self.lo);
        if !(self.peak >= self.below && self.peak <= self.above) {
            // every slot is overwritten below: only the unit and the floor's tau^alpha change
            let m = ((self.peak.to_bits() >> 52) & 0x7ff) as i32 - 1023;
            self.set_unit(m);
            self.lo_alpha = self.pow_rel(self.lo);
            self.rescales += 1;
        }
        let value_alpha = self.pow_rel(value);
        fill_pair(
            team,
            &mut self.stored,
            value,
            &mut self.stored_alpha,
            value_alpha,
        );
        self.scale = 1.0;
        self.scale_alpha = 1.0;
    }
}

/// Sets every element of `a` to `va` and of `b` (as long as `a`) to `vb`, split over the team's
/// threads if there is one: the colony's arrays of a million moves take milliseconds to fill.
fn fill_pair(team: Option<&Team>, a: &mut [f64], va: f64, b: &mut [f64], vb: f64) {
    debug_assert_eq!(a.len(), b.len());
    match team {
        Some(team) if a.len() >= PARALLEL_MIN_CELLS => {
            let mut parts: Vec<(&mut [f64], &mut [f64])> =
                team.shares(a).1.into_iter().zip(team.shares(b).1).collect();
            team.run(&(va, vb), &mut parts, |&(va, vb), (a, b), _| {
                a.fill(va);
                b.fill(vb);
            });
        }
        _ => {
            a.fill(va);
            b.fill(vb);
        }
    }
}

/// The true tau^alpha of a stored one under the trail's scale and floor (`Trail`).
#[inline(always)]
fn true_alpha(stored: f64, scale: f64, lo: f64) -> f64 {
    // not f64::max: its NaN handling costs a third of the hot loop, and no value here is NaN
    let w = stored * scale;
    if w > lo { w } else { lo }
}

/// x^alpha floored at `TAU_ALPHA_FLOOR`, alpha given by `Exponent::of`.
fn pow_alpha(x: f64, alpha: Exponent) -> f64 {
    let p = match alpha {
        Exponent::Int(n) => powi(x, n),
        Exponent::Real(a) => x.powf(a),
    };
    p.max(TAU_ALPHA_FLOOR)
}

/// An exponent of the transition rule, whole or not.
#[derive(Clone, Copy)]
enum Exponent {
    Int(i32),
    Real(f64),
}

impl Exponent {
    /// An exponent (alpha, beta or gamma: at most `MAX_EXPONENT`, validated).
    fn of(x: f64) -> Self {
        if x.fract() == 0.0 && x.abs() <= f64::from(i32::MAX) {
            Exponent::Int(x as i32)
        } else {
            Exponent::Real(x)
        }
    }
}

/// x^n by binary powering, the way `f64::powi` computes it (compiler builtins' `__powidf2`: the
/// same products in the same order, so the same value) but inlined, without the call: multiply
/// in the squares of x for the set bits of |n|, low bit first.
#[inline]
fn powi(mut x: f64, n: i32) -> f64 {
    let mut bits = n.unsigned_abs();
    let mut p = 1.0;
    loop {
        if bits & 1 != 0 {
            p *= x;
        }
        bits >>= 1;
        if bits == 0 {
            break;
        }
        x *= x;
    }
    if n < 0 { 1.0 / p } else { p }
}

/// eta^beta * lambda^gamma of every (cell, direction) move (eqs. 4, 5 and 8), 0 where the move
/// is not allowed; on the pool's threads if `parallel` (the result is the same). None when
/// `budget` ran out first (it is checked once per row of the map).
fn move_weights(
    world: &World,
    params: &AcoParams,
    parallel: bool,
    budget: &Budget,
) -> Option<Vec<f32>> {
    // eta^beta * lambda^gamma (eqs. 4, 5): with whole exponents by repeated products, else in
    // log space (an exp and a log per move, 60 % of the weights' time)
    let powers = match (Exponent::of(params.beta), Exponent::of(params.gamma)) {
        (Exponent::Int(beta), Exponent::Int(gamma)) => Some((beta, gamma)),
        _ => None,
    };
    move_weights_with(world, params, parallel, powers, budget)
}

/// `move_weights`, with whole exponents `powers` (beta, gamma) raised by products, or in log
/// space without them.
fn move_weights_with(
    world: &World,
    params: &AcoParams,
    parallel: bool,
    powers: Option<(i32, i32)>,
    budget: &Budget,
) -> Option<Vec<f32>> {
    let lattice = &world.lattice;
    let cells = lattice.cell_count();
    let dirs = lattice.dirs.len();
    let target_pt = world.scenario.target_point();
    let d_max = (0..cells)
        .map(|i| lattice.point(i).dist(target_pt))
        .fold(0.0, f64::max);
    let p_r = world.scenario.threat.detection_at_radius;

    let avoid = params.radar == RadarMode::Forbid;
    let mut weights = vec![0f32; cells * dirs];
    let live = params
        .prune_dead_ends
        .then(|| lattice.live_states(world.target_index(), avoid));
    // lambda and the distance to the target depend on the cell a move lands on: compute once per
    // cell, lambda as lambda^gamma or as gamma ln(lambda)
    let landing_of = |i: usize| {
        let p = lattice.point(i);
        // Threat cost 1 + T / P_r: 1 in free air, 2 on a radar area's edge; lambda is its
        // reciprocal (section 3 (2)), in (0, 1], so its log is finite and never positive.
        let lambda = 1.0 / (1.0 + world.threats.threat_at(p) / p_r);
        let term = match powers {
            Some((_, gamma)) => powi(lambda, gamma),
            None => params.gamma * lambda.ln(),
        };
        (term, p.dist(target_pt))
    };
    let give_up = || budget.spent().is_some();
    // the obstacle-aware distance field (a serial search) is found beside the landings
    let geodesic_of = || {
        if matches!(params.heuristic, Heuristic::Geodesic | Heuristic::Progress) {
            world.distances_within(&give_up).map(Some)
        } else {
            Some(None)
        }
    };
    let cols = lattice.cols;
    let landing_row = |(row, chunk): (usize, &mut [(f64, f64)])| {
        if !give_up() {
            for (j, l) in chunk.iter_mut().enumerate() {
                *l = landing_of(row * cols + j);
            }
        }
    };
    let mut landing = vec![(0.0, 0.0); cells];
    let geodesic = if parallel {
        rayon::join(geodesic_of, || {
            landing
                .par_chunks_mut(cols)
                .enumerate()
                .for_each(landing_row)
        })
        .0
    } else {
        let g = geodesic_of();
        landing.chunks_mut(cols).enumerate().for_each(landing_row);
        g
    };
    let geodesic = geodesic?;
    if give_up() {
        return None;
    }
    let log_pow = |exp: f64, v: f64| if exp == 0.0 { 0.0 } else { exp * v.ln() };
    let fill = |(cell, chunk): (usize, &mut [f32])| {
        let mask = lattice.allowed(cell, avoid);
        for (k, w) in chunk.iter_mut().enumerate() {
            if mask & (1 << k) == 0 {
                continue;
            }
            let next = lattice.step(cell, k as u8);
            if live.as_ref().is_some_and(|l| !l[next * dirs + k]) {
                continue;
            }
            let (lambda_term, d_jt) = landing[next];
            let eta = match (&geodesic, params.heuristic) {
                (Some(g), _) if g[next].is_infinite() => continue,
                (Some(g), Heuristic::Progress) => {
                    (1.0 + (g[cell] - g[next]) / lattice.dir_len[k]).clamp(0.0, 2.0) / 2.0
                }
                (Some(g), _) => 1.0 / (lattice.dir_len[k] + g[next]),
                (None, Heuristic::Original) => 1.0 - d_jt / d_max,
                (None, _) => 1.0 / (lattice.dir_len[k] + d_jt), // eq. (8)
            };
            let weight = match powers {
                Some((beta, _)) => powi(eta, beta) * lambda_term,
                None => (log_pow(params.beta, eta) + lambda_term).exp(),
            };
            *w = static_weight(weight);
        }
    };
    let fill_row = |(row, chunk): (usize, &mut [f32])| {
        if !give_up() {
            for (j, moves) in chunk.chunks_mut(dirs).enumerate() {
                fill((row * cols + j, moves));
            }
        }
    };
    if parallel {
        weights
            .par_chunks_mut(cols * dirs)
            .enumerate()
            .for_each(fill_row);
    } else {
        weights
            .chunks_mut(cols * dirs)
            .enumerate()
            .for_each(fill_row);
    }
    // a row skipped above is caught here: the budget, once spent, stays spent
    (!give_up()).then_some(weights)
}

/// A move's eta^beta * lambda^gamma as kept: in [f32::MIN_POSITIVE, 1], which the roulette's
/// bounds rely on (`wheel`). eta and lambda lie in [0, 1], so the weight does too, up to rounding;
/// 0 (an underflow, or eta = 0) is raised so that an allowed move keeps a positive probability,
/// and a NaN (0 x ln 0 for a zero exponent) counts as that too.
fn static_weight(weight: f64) -> f32 {
    let w = weight as f32;
    if w >= f32::MIN_POSITIVE {
        w.min(1.0)
    } else {
        f32::MIN_POSITIVE
    }
}

impl<'w> Colony<'w> {
    /// A colony of `threads` walkers over the move weights `weights` (`move_weights`), whose
    /// helper threads (with `threads` > 1) are `team`.
    fn new(
        world: &'w World,
        params: AcoParams,
        seed: u64,
        threads: usize,
        weights: std::sync::Arc<Vec<f32>>,
        team: Option<std::sync::Arc<Team>>,
    ) -> Self {
        let lattice = &world.lattice;
        let cells = lattice.cell_count();
        let dirs = lattice.dirs.len();
        let max_steps = params
            .max_steps
            .unwrap_or(4 * (lattice.cols + lattice.rows));
        let slots = match params.pheromone {
            PheromoneOn::Cell => cells,
            PheromoneOn::Move => cells * dirs,
        };
        let lanes = match params.variant {
            Variant::Paper => 1,
            Variant::Mmas => LANES,
        }
        .min(params.ants.div_ceil(threads));
        // a walk ends at the step limit and never revisits a cell
        let max_moves = max_steps.min(cells - 1);
        let margin = lattice
            .offsets
            .iter()
            .map(|o| o.unsigned_abs())
            .max()
            .unwrap_or(0);
        let walkers = (0..threads)
            .map(|_| Walker::new(cells, margin, lanes, max_moves))
            .collect();
        let trail = Trail::new(slots, params.tau0, params.alpha, team.as_deref());
        Colony {
            walk: Walk {
                seed,
                start: world.start_index(),
                target: world.target_index(),
                max_steps,
                dirs,
                margin,
                cells,
                max_moves,
                weights,
                hops: Hops::new(lattice),
            },
            start_wheel: StartWheel {
                cumulative: [0.0; 16],
                total: 0.0,
                key: 0,
            },
            team,
            walkers,
            world,
            decay_alpha: (1.0 - params.rho).powf(params.alpha),
            trail,
            // only the paper's rule sums deposits per slot
            delta: match params.variant {
                Variant::Paper => vec![0.0; slots],
                Variant::Mmas => Vec::new(),
            },
            touched: Vec::new(),
            arrived: Vec::new(),
            iteration: 0,
            best: None,
            improved_at: 0,
            epoch_best: None,
            archive: Vec::new(),
            steps_total: 0,
            restarts: 0,
            per_iteration: Vec::new(),
            broken: false,
            params,
        }
    }

    /// Index of the pheromone a move from `cell` along `k` to `next` reads and reinforces.
    #[inline]
    fn slot(&self, cell: usize, k: u8, next: usize) -> usize {
        match self.params.pheromone {
            PheromoneOn::Cell => next,
            PheromoneOn::Move => cell * self.walk.dirs + k as usize,
        }
    }

    /// Walks the ants of `ants` on one walker, leaving the moves made and the routes of the
    /// ants that arrived in it.
    fn walk_block(&self, walker: &mut Walker, ants: &mut Dispenser) {
        macro_rules! widths {
            ($m:literal, $s:literal, $l:expr) => {
                match self.walk.hops.uniform {
                    3 => self.walk_block_with::<$m, $s, 3, $l>(walker, ants),
                    5 => self.walk_block_with::<$m, $s, 5, $l>(walker, ants),
                    _ => self.walk_block_with::<$m, $s, 0, $l>(walker, ants),
                }
            };
        }
        match (
            self.params.pheromone,
            self.params.variant,
            walker.lanes.len(),
        ) {
            (PheromoneOn::Cell, Variant::Paper, _) => widths!(false, true, 1),
            (PheromoneOn::Move, Variant::Paper, _) => widths!(true, true, 1),
            (PheromoneOn::Cell, Variant::Mmas, LANES) => widths!(false, false, LANES),
            (PheromoneOn::Move, Variant::Mmas, LANES) => widths!(true, false, LANES),
            (PheromoneOn::Cell, Variant::Mmas, _) => widths!(false, false, 1),
            (PheromoneOn::Move, Variant::Mmas, _) => widths!(true, false, 1),
        }
    }

    /// The walks for one pheromone layout (`MOVE`: per move, else per cell), wheel
    /// (`SPECULATE`, see `step`), number of successors after the first move (`N`, 0: any) and
    /// number of lanes (`L`, at most the walker's), so that the hot loop has no branch on them.
    /// The lanes take a step each in turn; a lane whose ant stops takes the next ant of the block.
    fn walk_block_with<const MOVE: bool, const SPECULATE: bool, const N: usize, const L: usize>(
        &self,
        walker: &mut Walker,
        ants: &mut Dispenser,
    ) {
        let view = self.view();
        let Walker { lanes, log, starts } = walker;
        starts.starts.clear();
        starts.taken = 0;
        log.steps = 0;
        log.n_tours = 0;
        let lanes: &mut [Lane; L] = (&mut lanes[..L]).try_into().expect("L lanes");
        // the lanes that hold a walk
        let mut live = [false; L];
        let mut active = 0;
        for (lane, live) in lanes.iter_mut().zip(&mut live) {
            if self.launch(lane, log, starts, ants) {
                *live = true;
                active += 1;
            }
        }
        while active > 0 {
            for (lane, live) in lanes.iter_mut().zip(&mut live) {
                if !*live {
                    continue;
                }
                let Some(arrived) = step::<MOVE, SPECULATE, N>(&view, lane) else {
                    continue;
                };
                log.end_walk(lane, arrived, &self.walk.hops.len);
                if !self.launch(lane, log, starts, ants) {
                    *live = false;
                    active -= 1;
                }
            }
        }
    }

    /// Starts the next ant of the block in `lane` and makes its first move (from the start's
    /// set of headings); an ant whose walk ends on that move is recorded and the next one taken.
    /// False when the block has no ant left.
    fn launch(
        &self,
        lane: &mut Lane,
        log: &mut WalkLog,
        starts: &mut Starts,
        ants: &mut Dispenser,
    ) -> bool {
        let turns = &self.walk.hops.turns[self.walk.hops.start];
        while let Some(start) = self.next_start(starts, ants) {
            self.start_lane(lane, start);
            let end = match start.pick {
                // a View of its own: taking the walk's by reference (its address passed out of
                // the walk loop) made the paper variant 7 % slower
                Some(pick) => advance(&self.view(), lane, turns, pick as usize),
                None => Some(false),
            };
            match end {
                None => return true,
                Some(arrived) => log.end_walk(lane, arrived, &self.walk.hops.len),
            }
        }
        false
    }

    /// The start of the next ant of the block: the next of `starts`, or of the next chunk of
    /// ants, whose streams and first moves are found here in one loop. The pick is that of `step`
    /// over the start wheel (its cumulative sums never decrease: the first above the spin,
    /// bisected).
    #[inline]
    fn next_start<'s>(&self, starts: &'s mut Starts, ants: &mut Dispenser) -> Option<&'s Start> {
        if starts.taken == starts.starts.len() && !self.next_chunk(starts, ants) {
            return None;
        }
        starts.taken += 1;
        starts.starts.get(starts.taken - 1)
    }

    /// Prepares the starts of the next chunk of ants (`next_start`); false when the block has
    /// none left. Once per chunk, so kept out of the start of every ant.
    #[inline(never)]
    fn next_chunk(&self, starts: &mut Starts, ants: &mut Dispenser) -> bool {
        let Some(chunk) = ants.take() else {
            return false;
        };
        let start_wheel = &self.start_wheel;
        let turns = &self.walk.hops.turns[self.walk.hops.start];
        starts.starts.clear();
        starts.starts.extend(chunk.map(|ant| {
            let mut rng = ant_rng(start_wheel.key, ant);
            // counting the cumulative sums at most the spin finds the slot bisection found
            let pick = match wheel::<false>(
                &start_wheel.cumulative,
                turns.len,
                start_wheel.total,
                &mut rng,
            ) {
                Spun::Slot(pick) => Some(pick as u8),
                Spun::Empty => None,
                Spun::Degenerate => self.uniform_start(turns, &mut rng),
            };
            Start { ant, rng, pick }
        }));
        starts.taken = 0;
        true
    }

    /// The fallback of a `Degenerate` start wheel (see `wheel`): a uniform draw among the
    /// start's open moves (only the start is visited, and no move lands on it).
    #[cold]
    #[inline(never)]
    fn uniform_start(&self, turns: &TurnSet, rng: &mut Pcg64Mcg) -> Option<u8> {
        let base = self.walk.start * self.walk.dirs;
        let open: Vec<usize> = (0..turns.len)
            .filter(|&i| self.walk.weights[base + turns.dirs[i] as usize] != 0.0)
            .collect();
        (!open.is_empty()).then(|| open[rng.random_range(0..open.len())] as u8)
    }

    /// Puts the ant of `start` at the start in `lane`.
    fn start_lane(&self, lane: &mut Lane, start: &Start) {
        lane.next_stamp();
        lane.ant = start.ant;
        lane.rng = start.rng.clone();
        lane.cell = self.walk.start;
        lane.prev = self.walk.hops.start;
        lane.steps = 0;
        lane.path[0] = self.walk.start as u32;
        lane.visited[self.walk.margin + self.walk.start] = lane.stamp;
    }

    /// What a step reads (`View`).
    fn view(&self) -> View<'_> {
        View {
            weights: &self.walk.weights,
            stored_alpha: &self.trail.stored_alpha,
            scale_alpha: self.trail.scale_alpha,
            lo_alpha: self.trail.lo_alpha,
            hops: &self.walk.hops,
            dirs: self.walk.dirs,
            margin: self.walk.margin,
            target: self.walk.target,
            max_steps: self.walk.max_steps as u64,
            cells: self.walk.cells,
            max_moves: self.walk.max_moves as u64,
        }
    }

    /// The wheel of every ant's first move in this iteration (and the key of their streams): all
    /// start on the start cell with the start's headings, and only the start is visited, which
    /// no move lands on. Its slots and sums are those `step` would build, in the same order, so
    /// the pick is the same.
    fn start_wheel(&self) -> StartWheel {
        let turns = &self.walk.hops.turns[self.walk.hops.start];
        let base = self.walk.start * self.walk.dirs;
        let mut wheel = StartWheel {
            cumulative: [0.0; 16],
            total: 0.0,
            key: iteration_key(self.walk.seed, self.iteration),
        };
        for i in 0..turns.len {
            let k = turns.dirs[i] as usize;
            let w = self.walk.weights[base + k];
            if w != 0.0 {
                let next = self.world.lattice.step(self.walk.start, k as u8);
                let slot = self.slot(self.walk.start, k as u8, next);
                wheel.total += f64::from(w) * self.trail.weight(slot);
            }
            wheel.cumulative[i] = wheel.total;
        }
        wheel
    }

    /// Pheromone update. `paper`: the ant-cycle rule, eqs. (6) and (7), tau = (1 - rho) tau +
    /// sum of Q / L_k over the ants that arrived. `mmas`: the same evaporation, a deposit by one
    /// ant only, and tau kept in [tau_min, tau_max]. tau^alpha of a slot without deposit is scaled
    /// by (1 - rho)^alpha instead of being recomputed (equal up to rounding, and deterministic).
    /// `iteration_best`: the place of the iteration's shortest route among the arrived.
    fn update_pheromone(&mut self, iteration_best: Option<usize>) {
        let (arrived, walkers) = (
            std::mem::take(&mut self.arrived),
            std::mem::take(&mut self.walkers),
        );
        let this_iteration = || arrived_tours(&walkers, &arrived);
        // neither the deposits nor the choice of route read the trail
        self.trail
            .evaporate(1.0 - self.params.rho, self.decay_alpha);
        match self.params.variant {
            Variant::Paper => {
                // the deposits of all ants are summed per slot (in ant order), then added
                for tour in this_iteration() {
                    let amount = self.params.q / tour.length;
                    for_tour_slots(self.params.pheromone, self.walk.dirs, tour, |s| {
                        let d = &mut self.delta[s];
                        if *d == 0.0 {
                            self.touched.push(s as u32);
                        }
                        *d += amount;
                    });
                }
                for &c in &self.touched {
                    let c = c as usize;
                    self.trail.add(c, self.delta[c]);
                    self.delta[c] = 0.0;
                }
                self.touched.clear();
            }
            Variant::Mmas => {
                let use_best = (self.iteration + 1).is_multiple_of(self.params.best_so_far_every);
                let chosen = match (use_best, iteration_best) {
                    (false, Some(i)) => this_iteration().nth(i),
                    _ => self.best.as_ref(),
                };
                // one route, which passes a slot at most once: added straight to the trail
                if let Some(tour) = chosen {
                    let amount = self.params.q / tour.length;
                    for_tour_slots(self.params.pheromone, self.walk.dirs, tour, |s| {
                        self.trail.add(s, amount)
                    });
                }
            }
        }
        (self.arrived, self.walkers) = (arrived, walkers);
    }

    /// MAX-MIN bounds from the best length: tau_max = Q / (rho L_best), and tau_min from the
    /// probability p_best of rebuilding the best route once converged (Stuetzle and Hoos, 2000):
    /// tau_min = tau_max (1 - p_dec) / ((avg - 1) p_dec), p_dec = p_best^(1 / n), with n the moves
    /// of the best route and avg the mean number of moves an ant may choose from.
    fn mmas_bounds(&self, best: &Tour) -> (f64, f64) {
        // Q / (rho L) overflows for a tiny rho and is subnormal for a tiny Q: kept in the
        // trail's range, and tau_min follows from the kept value (their ratio is what counts)
        let hi = (self.params.q / (self.params.rho * best.length)).clamp(TAU_FLOOR, TAU_CAP);
        let n = best.dirs.len().max(1) as f64;
        let lattice = &self.world.lattice;
        let avg =
            lattice.turns.iter().map(Vec::len).sum::<usize>() as f64 / lattice.turns.len() as f64;
        let p_dec = self.params.p_best.powf(1.0 / n);
        let lo = if avg > 1.0 {
            hi * (1.0 - p_dec) / ((avg - 1.0) * p_dec)
        } else {
            hi
        };
        (lo.min(hi), hi)
    }

    /// Follows the highest pheromone from the start under the motion constraints; None where the
    /// trail dead-ends or runs past the step limit (it cannot revisit a cell, so a loop ends so).
    fn pheromone_route(&self) -> Option<Vec<u32>> {
        let lattice = &self.world.lattice;
        let mut visited = vec![false; lattice.cell_count()];
        let (mut cell, mut prev) = (self.walk.start, None);
        visited[cell] = true;
        let mut path = vec![cell as u32];
        for _ in 0..self.walk.max_steps {
            let base = cell * self.walk.dirs;
            let mut best: Option<(u8, usize, f64)> = None;
            for &k in lattice.next_dirs(prev) {
                if self.walk.weights[base + k as usize] == 0.0 {
                    continue;
                }
                let next = lattice.step(cell, k);
                if visited[next] {
                    continue;
                }
                let t = self.trail.value(self.slot(cell, k, next));
                if best.is_none_or(|(_, _, b)| t > b) {
                    best = Some((k, next, t));
                }
            }
            let (k, next, _) = best?;
            visited[next] = true;
            path.push(next as u32);
            (cell, prev) = (next, Some(k));
            if cell == self.walk.target {
                return Some(path);
            }
        }
        None
    }

    /// Pheromone per cell for the map: the cell's value, or the sum over its outgoing moves.
    fn pheromone_map(&self) -> Vec<f64> {
        let cells = self.world.lattice.cell_count();
        let mut map = vec![0.0; cells];
        // the cells from `first` on
        let fill = |part: &mut [f64], first: usize| {
            for (c, v) in (first..).zip(part.iter_mut()) {
                *v = match self.params.pheromone {
                    PheromoneOn::Cell => self.trail.value(c),
                    // summed in direction order, as over the values of the cell's moves
                    PheromoneOn::Move => (c * self.walk.dirs..(c + 1) * self.walk.dirs)
                        .map(|i| self.trail.value(i))
                        .sum(),
                };
            }
        };
        match &self.team {
            Some(team) if cells >= PARALLEL_MIN_CELLS => {
                let (chunk, mut parts) = team.shares(&mut map);
                team.run(&fill, &mut parts, |fill, part, i| fill(part, i * chunk));
            }
            _ => fill(&mut map, 0),
        }
        map
    }

    fn finish(self, termination: Termination, threads: usize) -> Outcome {
        let lattice = &self.world.lattice;
        let length_of = |cells: &[u32]| -> f64 {
            cells
                .windows(2)
                .map(|w| {
                    lattice
                        .point(w[0] as usize)
                        .dist(lattice.point(w[1] as usize))
                })
                .sum()
        };
        let (colony_route, source) = match (self.pheromone_route(), &self.best) {
            (Some(p), _) => (Some(p), Some(PathSource::Pheromone)),
            (None, Some(best)) => (Some(best.cells.clone()), Some(PathSource::BestAnt)),
            (None, None) => (None, None),
        };
        let colony_length = colony_route.as_deref().map(length_of);
        let to_cells = |r: &[u32]| -> Vec<usize> { r.iter().map(|&c| c as usize).collect() };
        let mut route: Option<Vec<usize>> = colony_route.as_deref().map(to_cells);
        if self.params.refine
            && let Some(r) = route.as_mut()
        {
            // improve the colony's route and the best route of every restart epoch; keep the
            // shortest result (the colony's own on a tie). A route refined before would give the
            // same result again, which only a shorter one replaces: it is skipped.
            let mut refined: Vec<&[u32]> = colony_route.as_deref().into_iter().collect();
            let mut settled = Vec::new();
            refine(self.world, r, &mut settled);
            let mut best_len = length_of(&r.iter().map(|&c| c as u32).collect::<Vec<_>>());
            for tour in self.archive.iter().chain(&self.epoch_best) {
                if refined.contains(&&tour.cells[..]) {
                    continue;
                }
                refined.push(&tour.cells);
                let mut candidate = to_cells(&tour.cells);
                refine(self.world, &mut candidate, &mut settled);
                let l = length_of(&candidate.iter().map(|&c| c as u32).collect::<Vec<_>>());
                if l < best_len - 1e-9 {
                    (*r, best_len) = (candidate, l);
                }
            }
        }
        let refined_length = route
            .as_ref()
            .map(|r| r.iter().map(|&c| c as u32).collect::<Vec<_>>())
            .map(|r| length_of(&r));
        let points: Option<Vec<Point>> =
            route.map(|cells| cells.iter().map(|&c| lattice.point(c)).collect());
        let steps_first_iteration = self.per_iteration.first().map_or(0, |s| s.steps);
        Outcome {
            route: points,
            guarantee: match self.params.radar {
                RadarMode::Forbid => Guarantee::Feasible,
                RadarMode::Weigh => Guarantee::Nothing,
            },
            parameters: serde_json::to_value(&self.params).expect("parameters serialise"),
            colony: Some(ColonyReport {
                path_source: source,
                colony_length_cells: colony_length,
                refined_length_cells: refined_length.filter(|_| self.params.refine),
                restarts: self.restarts,
                steps_total: self.steps_total,
                steps_first_iteration,
                iterations: self.iteration,
                ants: self.params.ants,
                termination,
                threads,
                per_iteration: self.per_iteration.clone(),
            }),
            pheromone: Some(self.pheromone_map()),
        }
    }
}

/// Local improvement: the shortest constrained lattice route inside a corridor of 2 cells
/// around the route, repeated while it shortens. The route itself lies in its corridor, so the
/// result is never longer. `settled` lists the (route, length) pairs whose round found nothing
/// shorter: a round is a function of them, so one that comes again ends the improvement at once
/// (the candidates of a plan often end on the same route, and each confirmed it again).
fn refine(world: &World, route: &mut Vec<usize>, settled: &mut Vec<(Vec<usize>, u64)>) {
    const CORRIDOR_CELLS: f64 = 2.0;
    const MAX_ROUNDS: usize = 20;
    let lattice = &world.lattice;
    let mut length: f64 = route
        .windows(2)
        .map(|w| lattice.point(w[0]).dist(lattice.point(w[1])))
        .sum();
    for _ in 0..MAX_ROUNDS {
        if settled
            .iter()
            .any(|(r, l)| *l == length.to_bits() && r == route)
        {
            break;
        }
        let corridor = lattice::corridor(world, route, CORRIDOR_CELLS);
        match lattice::shortest_route(world, Some(&corridor)) {
            Some((better, l)) if l < length - 1e-9 => {
                *route = better;
                length = l;
            }
            _ => {
                settled.push((route.clone(), length.to_bits()));
                break;
            }
        }
    }
}

impl Drop for Colony<'_> {
    /// Keeps the pheromone arrays for the next colony (`pooled`).
    fn drop(&mut self) {
        for buffer in [
            std::mem::take(&mut self.trail.stored),
            std::mem::take(&mut self.trail.stored_alpha),
            std::mem::take(&mut self.delta),
        ] {
            give_back(buffer);
        }
    }
}

/// Most bytes of buffers `give_back` keeps for later colonies, in all.
const POOL_BYTES: usize = 64 << 20;

/// Buffers of finished colonies, for the next ones: a fresh allocation of a few megabytes costs
/// its page faults (one per 4 KiB page, taken by the kernel one at a time), more than filling a
/// kept one again. 256 x 256 cells with 16 headings: three arrays of 8 MiB per plan.
static POOL: std::sync::Mutex<Vec<Vec<f64>>> = std::sync::Mutex::new(Vec::new());

/// A vector of `len` elements to be overwritten: a kept buffer if one fits (at least `len`, at
/// most twice as long), else a new one of zeros.
fn pooled(len: usize) -> Vec<f64> {
    let reused = {
        let mut pool = POOL.lock().unwrap_or_else(|e| e.into_inner());
        pool.iter()
            .position(|b| (len..=2 * len).contains(&b.capacity()))
            .map(|i| pool.swap_remove(i))
    };
    match reused {
        Some(mut buffer) => {
            buffer.resize(len, 0.0);
            buffer
        }
        None => vec![0.0; len],
    }
}

/// Keeps `buffer` for `pooled` while the kept buffers stay within `POOL_BYTES`.
fn give_back(buffer: Vec<f64>) {
    let bytes = |b: &Vec<f64>| b.capacity() * std::mem::size_of::<f64>();
    let mut pool = POOL.lock().unwrap_or_else(|e| e.into_inner());
    if bytes(&buffer) > 0 && pool.iter().map(bytes).sum::<usize>() + bytes(&buffer) <= POOL_BYTES {
        pool.push(buffer);
    }
}

impl IterativeSolver for Colony<'_> {
    fn next_iter(&mut self) -> IterationStats {
        let ants = self.params.ants;
        self.start_wheel = self.start_wheel();
        let mut walkers = std::mem::take(&mut self.walkers);
        let next = std::sync::atomic::AtomicUsize::new(0);
        match self.team.clone() {
            // the threads take ants in chunks, each walker with its own scratch; every ant has its
            // own random stream and the routes are gathered in ant order: the same result for any
            // number of threads
            Some(team) => {
                let chunk = (ants / (8 * walkers.len())).clamp(1, 16);
                team.run(&*self, &mut walkers, |this, walker, _| {
                    let mut dispenser = Dispenser {
                        next: &next,
                        ants,
                        chunk,
                    };
                    this.walk_block(walker, &mut dispenser)
                });
            }
            None => {
                let mut dispenser = Dispenser {
                    next: &next,
                    ants,
                    chunk: ants.min(64),
                };
                self.walk_block(&mut walkers[0], &mut dispenser)
            }
        }
        let mut steps = 0u64;
        self.arrived.clear();
        for (w, walker) in walkers.iter().enumerate() {
            self.broken |= walker.lanes.iter().any(|l| l.broken);
            steps += walker.log.steps;
            self.arrived
                .extend((0..walker.log.n_tours as u32).map(|t| (w as u32, t)));
        }
        self.arrived
            .sort_unstable_by_key(|&(w, t)| walkers[w as usize].log.tours[t as usize].ant);
        let this_iteration = || arrived_tours(&walkers, &self.arrived);
        // the first shortest route (in ant order), by its place among the arrived
        let iter_best_at = this_iteration()
            .enumerate()
            .min_by(|(_, a), (_, b)| a.length.total_cmp(&b.length))
            .map(|(i, _)| i);
        let iter_best = iter_best_at.and_then(|i| this_iteration().nth(i));
        let iter_best_len = iter_best.map(|t| t.length);
        let sum_len: f64 = this_iteration().map(|t| t.length).sum();
        let n_arrived = self.arrived.len();
        if let Some(b) = iter_best
            && self.epoch_best.as_ref().is_none_or(|e| b.length < e.length)
        {
            match &mut self.epoch_best {
                Some(e) => e.clone_from(b),
                None => self.epoch_best = Some(b.clone()),
            }
        }
        let improved = iter_best
            .filter(|b| self.best.as_ref().is_none_or(|best| b.length < best.length))
            .cloned();
        self.walkers = walkers;
        if let Some(b) = improved {
            let first = self.best.is_none();
            self.improved_at = self.iteration;
            if self.params.variant == Variant::Mmas {
                let (lo, hi) = self.mmas_bounds(&b);
                self.trail.set_bounds(lo, hi);
                if first {
                    self.trail.fill(hi, self.team.as_deref());
                }
            }
            self.best = Some(b);
        }
        self.update_pheromone(iter_best_at);
        if self.params.variant == Variant::Mmas
            && self.params.restart_after > 0
            && self.iteration - self.improved_at >= self.params.restart_after
            && let Some(hi) = self.trail.upper_bound()
        {
            self.trail.fill(hi, self.team.as_deref());
            self.improved_at = self.iteration;
            self.restarts += 1;
            self.archive.extend(self.epoch_best.take());
        }
        // the unit of tau^alpha follows a peak that fell (a grown one moved it where it grew)
        self.trail.settle();
        self.iteration += 1;
        self.steps_total += steps;
        let stats = IterationStats {
            iteration: self.iteration,
            steps,
            arrived: n_arrived,
            best_length_cells: iter_best_len,
            mean_length_cells: (n_arrived > 0).then(|| sum_len / n_arrived as f64),
            best_so_far_cells: self.best.as_ref().map(|b| b.length),
        };
        self.per_iteration.push(stats.clone());
        stats
    }
}

/// The threads a colony with `params` walks on: `params.threads`, or for 0 every core the process
/// may use on maps of at least `PARALLEL_MIN_CELLS` cells when two threads prove faster than one
/// on this machine (`team::threads_pay`), and one otherwise.
pub(crate) fn threads_for(world: &World, params: &AcoParams) -> usize {
    match params.threads {
        0 if world.lattice.cell_count() >= PARALLEL_MIN_CELLS && threads_pay() => {
            // not rayon's global pool, which would start threads that no plan uses
            cores()
        }
        0 => 1,
        n => n,
    }
}

/// One move of the ant in `lane`: Some(arrived) when its walk ends (it reached the target,
/// dead-ended or used up its steps), None otherwise. `N` is the number of successors the
/// turn limit allows after the ant's last move, when the caller knows it (then the wheel has
/// fixed size and lives in registers), else 0.
///
/// `SPECULATE` picks the wheel's slot with an early-exit scan, whose branch the processor
/// predicts and runs ahead of; otherwise by counting, without a branch. The paper's colony
/// (no lower pheromone bound) soon makes one move per state far likelier than the others, so
/// the branch is mostly predicted and the scan wins (one lane: 3.9 ms per plan against
/// 4.2 ms with two branch-free lanes in the first session's walk; now 2.61-2.82 ms against
/// 2.91-2.98 with two to four lanes, scanning or not); MAX-MIN keeps tau_min, choices stay
/// random, a mispredicted branch costs more than the chain it saves, and branch-free lanes
/// win (3.4 ms against 4.0 ms). Both give the same pick.
#[inline(always)]
// the slot index addresses the directions, their offsets and the wheel
#[allow(clippy::needless_range_loop)]
fn step<const MOVE: bool, const SPECULATE: bool, const N: usize>(
    view: &View,
    lane: &mut Lane,
) -> Option<bool> {
    let (weights, hops) = (view.weights, view.hops);
    let (cell, stamp) = (lane.cell, lane.stamp);
    let base = cell * view.dirs;
    // the visit slot of `cell`; every direction's offset is at most `margin` in size
    let here = view.margin + cell;
    // SAFETY: `prev` is the start (16, set by `Colony::start_lane`) or the direction of a move
    // (`advance`), an entry of a turn set, which `check_walk` proved below 16: the table has 17
    let turns = unsafe { hops.turns.get_unchecked(lane.prev) };
    let len = if N > 0 { N } else { turns.len };
    // With N > 0 every set after a move holds exactly N (`Hops::uniform`), and `step` never
    // sees the start's set: `launch` makes the first move.
    debug_assert_eq!(len, turns.len);
    // SAFETY: N is 0, 3 or 5 (`walk_block`), and a turn set holds at most 16 directions
    // (`Hops::new` copies it into 16 entries). A slot past `turns.len` would read the padding,
    // direction 0 with offset 0, whose landing is the visited cell itself: it adds 0.
    unsafe { std::hint::assert_unchecked(len <= 16) };
    let mut cumulative = [0f64; 16];
    let mut total = 0.0;
    // Branch-free: every direction the turn limit allows is a slot of the wheel, and one
    // that leaves the allowed moves (weight 0) or re-enters a visited cell adds 0 (its
    // cumulative repeats the one before). Adding 0 leaves the sum unchanged, so the wheel and
    // its pick are exactly those over the open moves alone.
    for i in 0..len {
        let k = turns.dirs[i] as usize;
        let offset = turns.offsets[i];
        // SAFETY: `cell` is a cell of the map (the walk starts on the start cell, which
        // `check_walk` proved on the map, and makes only open moves, checked in `advance`), `k`
        // a direction (`check_walk`), so `base + k` indexes the `cells x dirs` weight table
        // (its length checked in `plan`).
        let w = unsafe { read(weights, base + k) };
        let slot = if MOVE {
            base + k
        } else if w == 0.0 {
            // a forbidden move may point off the map: read the current cell's pheromone
            // instead, which the weight 0 cancels
            cell
        } else {
            (cell as isize + offset) as usize
        };
        // SAFETY: per move, `slot` = `base + k` indexes the move-sized trail as above; per
        // cell, `slot` is `cell` or, for a move with a non-zero weight, which lands on the map
        // (`check_walk` proved every move off the map forbidden by its mask, and `move_weights`
        // gives a forbidden move weight 0), the cell it lands on; the
        // trail has a slot per cell or per move (`Colony::new`). `here + offset`
        // lies in `margin - |offset| .. margin + cells + |offset|`, inside the visit stamps
        // (`cells + 2 margin` of them, `margin` >= |offset|), even for a move off the map,
        // whose weight 0 then makes the stamp irrelevant.
        let (x, seen) = unsafe {
            (
                f64::from(w)
                    * true_alpha(
                        read(view.stored_alpha, slot),
                        view.scale_alpha,
                        view.lo_alpha,
                    ),
                read(&lane.visited, (here as isize + offset) as usize) == stamp,
            )
        };
        total += if seen { 0.0 } else { x };
        cumulative[i] = total;
    }
    // `wheel`, spelt out: its bound check is one comparison, and anything but a normal sum
    // leaves the hot path
    if !normal(total) {
        return match not_normal(total) {
            Spun::Degenerate => uniform_open(view, lane, turns, len),
            _ => Some(false),
        };
    }
    let pick = spin::<SPECULATE>(&cumulative, len, total, &mut lane.rng);
    advance(view, lane, turns, pick)
}

/// What `wheel` gives.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Spun {
    /// The slot drawn: its weight is positive.
    Slot(usize),
    /// Every weight is 0: no open move.
    Empty,
    /// The sum of the weights is not a positive normal finite number (impossible, see `wheel`):
    /// the caller draws uniformly among its open moves (`uniform_open`) instead.
    Degenerate,
}

/// Roulette wheel over `len` slots (at most 16) with cumulative weights `cumulative` and sum
/// `total`: the first slot whose cumulative exceeds the spin, a uniform draw in [0, total).
/// `SPECULATE` finds it with an early-exit scan (a branch), otherwise by counting (none); both
/// give the same slot.
///
/// It never returns a slot of weight 0. The weights x_i are non-negative and finite, so the
/// cumulative sums c_i never decrease, and a slot of weight 0 repeats the sum before it exactly
/// (c_i = c_{i-1} + 0). When `total` is a normal positive finite number, the spin s = r total with
/// r in [0, 1 - 2^-53] (53 random bits) is below total: (1 - 2^-53) total is at least half an ulp
/// below total, and rounds below it. The pick p is the number of c_0 .. c_{len-2} at most s (the
/// scan counts the same ones, since they never decrease), so c_{p-1} <= s < c_p (with c_{-1} = 0
/// and c_{len-1} = total): c_p > c_{p-1}, so x_p > 0. Each x_i is a static weight in
/// [f32::MIN_POSITIVE, 1] (0 for a closed move) times a relative tau^alpha in [1e-200, 2^881]
/// (`Trail`): a wheel with an open move sums to at least 1.2e-238 and at most 2^885, so
/// `Degenerate` cannot happen; it is there so that a broken bound cannot make a pick of weight 0.
/// Debug builds assert the pick's weight.
#[inline(always)]
fn wheel<const SPECULATE: bool>(
    cumulative: &[f64; 16],
    len: usize,
    total: f64,
    rng: &mut Pcg64Mcg,
) -> Spun {
    if normal(total) {
        Spun::Slot(spin::<SPECULATE>(cumulative, len, total, rng))
    } else {
        not_normal(total)
    }
}

/// Whether `total` is a positive normal finite number, in one comparison: their bit patterns
/// are those from MIN_POSITIVE's up to (not including) infinity's; zero, subnormals, negatives
/// (sign bit), infinity and NaN all fall outside.
#[inline(always)]
fn normal(total: f64) -> bool {
    (f64::MIN_POSITIVE..=f64::MAX).contains(&total)
}

/// The spin of `wheel` once its sum is known to be `normal`: the slot drawn.
#[inline(always)]
fn spin<const SPECULATE: bool>(
    cumulative: &[f64; 16],
    len: usize,
    total: f64,
    rng: &mut Pcg64Mcg,
) -> usize {
    debug_assert!(normal(total) && (1..=16).contains(&len));
    let spin = rng.random::<f64>() * total;
    // a wheel with a positive sum has a slot, len >= 1 (and a length past 16 would only panic)
    let slots = &cumulative[..len - 1];
    let pick = if SPECULATE {
        slots.iter().take_while(|&&c| c <= spin).count()
    } else {
        let mut pick = 0;
        for &c in slots {
            pick += usize::from(c <= spin);
        }
        pick
    };
    debug_assert!(
        cumulative[pick] > if pick == 0 { 0.0 } else { cumulative[pick - 1] },
        "roulette picked slot {pick} of weight 0: {:?} total {total} spin {spin}",
        &cumulative[..len]
    );
    pick
}

/// What `wheel` gives for a sum that is not a positive normal finite number.
#[cold]
#[inline(never)]
fn not_normal(total: f64) -> Spun {
    if total == 0.0 {
        Spun::Empty
    } else {
        Spun::Degenerate
    }
}

/// The fallback of a `Degenerate` wheel in `step`: a uniform draw among the open moves of the
/// ant in `lane` (allowed, weight > 0, into a cell not visited), made with the ant's own stream
/// (so deterministic), and the move; the walk ends when there is none.
#[cold]
#[inline(never)]
fn uniform_open(view: &View, lane: &mut Lane, turns: &TurnSet, len: usize) -> Option<bool> {
    let base = lane.cell * view.dirs;
    let here = view.margin + lane.cell;
    let open: Vec<usize> = (0..len.min(turns.len))
        .filter(|&i| {
            let k = turns.dirs[i] as usize;
            view.weights[base + k] != 0.0
                && lane.visited[(here as isize + turns.offsets[i]) as usize] != lane.stamp
        })
        .collect();
    if open.is_empty() {
        return Some(false);
    }
    let pick = open[lane.rng.random_range(0..open.len())];
    advance(view, lane, turns, pick)
}

/// Moves the ant in `lane` along slot `pick` of `turns`, which must be an open move (it has
/// a positive weight on the wheel), and says whether its walk ends there, as `step` does.
///
/// The walk's unchecked accesses need the ant on the map (`lane.cell < cells`: the weights, the
/// pheromone and the visit stamps of its moves are read next) and fewer than `max_moves` moves
/// made (its lane's `path` and `dirs` have room for `max_moves`). An open move gives both: it
/// lands on the map (`check_walk` proved every move that leaves it forbidden, and a forbidden
/// move weighs 0) and on a cell not yet visited (so a walk makes at most `cells - 1` moves; and
/// it ends at the step limit), and the roulette only draws open moves (`wheel`). Rather than
/// trust that proof, the two conditions themselves are checked here, as an invariant, where
/// they enter: two comparisons of values in registers and a branch that is never taken (`cell`
/// is computed anyway). A failed check ends the walk and marks the lane `broken`, which the plan
/// reports as an internal error; debug builds also assert that the move is open.
#[inline(always)]
fn advance(view: &View, lane: &mut Lane, turns: &TurnSet, pick: usize) -> Option<bool> {
    // every pick is below 16: `wheel` draws below its length (at most 16), the fallbacks among
    // a turn set's entries
    let pick = pick & 15;
    let (k, offset) = (turns.dirs[pick], turns.offsets[pick]);
    debug_assert!(
        pick < turns.len
            && view.weights[lane.cell * view.dirs + k as usize] != 0.0
            && lane.visited[((view.margin + lane.cell) as isize + offset) as usize] != lane.stamp,
        "the roulette drew a closed move"
    );
    let cell = (lane.cell as isize + offset) as usize;
    if (cell >= view.cells) | (lane.steps >= view.max_moves) {
        return closed_move(lane);
    }
    lane.cell = cell;
    lane.prev = k as usize;
    // SAFETY: `cell < cells` (checked above): `margin + cell` indexes the visit stamps
    // (`cells + 2 margin` of them).
    unsafe { write(&mut lane.visited, view.margin + cell, lane.stamp) };
    // SAFETY: `steps < max_moves` (checked above), and `Colony::new` gives every lane a `path` of
    // `max_moves + 1` cells and `dirs` of `max_moves` directions.
    unsafe {
        write(&mut lane.dirs, lane.steps as usize, k);
        write(&mut lane.path, lane.steps as usize + 1, cell as u32);
    }
    lane.steps += 1;
    if cell == view.target {
        Some(true)
    } else if lane.steps == view.max_steps {
        Some(false)
    } else {
        None
    }
}

/// The end of a walk whose move failed `advance`'s check: impossible, and reported.
#[cold]
#[inline(never)]
fn closed_move(lane: &mut Lane) -> Option<bool> {
    lane.broken = true;
    Some(false)
}

/// Calls `f` with each pheromone slot (`pheromone` layout, `dirs` directions) a route reinforces,
/// in the order walked: per cell, its cells (the start cell too: it is never a successor, so this
/// only shows in the map); per move, its moves.
#[inline]
fn for_tour_slots(pheromone: PheromoneOn, dirs: usize, tour: &Tour, mut f: impl FnMut(usize)) {
    match pheromone {
        PheromoneOn::Cell => tour.cells.iter().for_each(|&c| f(c as usize)),
        PheromoneOn::Move => {
            for (&c, &k) in tour.cells.iter().zip(&tour.dirs) {
                f(c as usize * dirs + k as usize);
            }
        }
    }
}

/// The routes of the ants that arrived, in the order of `arrived` (`Colony::arrived`).
fn arrived_tours<'a>(
    walkers: &'a [Walker],
    arrived: &'a [(u32, u32)],
) -> impl Iterator<Item = &'a Tour> + 'a {
    arrived
        .iter()
        .map(|&(w, t)| &walkers[w as usize].log.tours[t as usize])
}

/// Runs the colony on `world` and returns its route, or no route when the target is unreachable.
/// `started` is when the plan began: a time limit counts from it, set-up included.
pub fn plan(
    world: &World,
    mut params: AcoParams,
    seed: u64,
    observer: &mut dyn Observer,
    started: Instant,
) -> Result<Outcome> {
    // the typed parameters come from anyone: every range the colony relies on (exponents to 20,
    // rho in (0, 1], a step limit of at least 1, ...) is checked here
    params.validate()?;
    // what the set-up and the walk's unchecked accesses rely on, checked where it enters
    check_walk(world)?;
    let avoid = params.radar == RadarMode::Forbid;
    let lattice = &world.lattice;
    // the step limit that depends on the map is filled in, so that the result's parameters
    // say what ran
    params
        .max_steps
        .get_or_insert(4 * (lattice.cols + lattice.rows));
    let deadline = params
        .time_limit_s
        .map(|t| started + Duration::from_secs_f64(t));
    let budget = Budget::new(deadline);
    let mut executor = Executor::new(params.iterations);
    executor.deadline = deadline;
    let threads = threads_for(world, &params);
    let give_up = || budget.spent().is_some();
    // The weights are a function of the world and these parameters: a plan on the same world
    // with the same ones reuses them (replanning, sweeps over seeds). Made anew, they are found on
    // `threads` threads, with the proof that the target can be reached beside them; the pool is
    // gone before the ants walk, so that its threads do not compete with the walkers.
    let key = format!(
        "aco move weights: heuristic {:?} beta {:?} gamma {:?} radar {:?} prune {:?}",
        params.heuristic, params.beta, params.gamma, params.radar, params.prune_dead_ends
    );
    let setup = || {
        let pool = (threads > 1)
            .then(|| {
                rayon::ThreadPoolBuilder::new()
                    .num_threads(threads)
                    .build()
                    .ok()
            })
            .flatten();
        match pool {
            Some(p) => {
                p.install(|| {
                    rayon::join(
                        || move_weights(world, &params, true, &budget),
                        || world.reachable_within(avoid, &give_up),
                    )
                })
                .0
            }
            // a small map: the weights on this thread, the proof on one spawned beside them
            // (cheaper than a pool) when the thread count is the engine's to choose
            None if params.threads == 0 && cores() > 1 => std::thread::scope(|scope| {
                scope.spawn(|| world.reachable_within(avoid, &give_up));
                move_weights(world, &params, false, &budget)
            }),
            None => move_weights(world, &params, false, &budget),
        }
    };
    let weights = world.cached(&key, || {
        // on a large map the set-up runs beside this thread, which keeps asking the observer
        // whether to stop (Ctrl-C); a small map's takes under a millisecond
        if lattice.cell_count() >= PARALLEL_MIN_CELLS {
            beside(setup, observer, &budget)
        } else {
            setup()
        }
    });
    // An unreachable target is proven so up front instead of letting ants wander to their limit
    // (and the proof is kept with the world).
    let reachable = match weights {
        Some(_) => world.reachable_within(avoid, &give_up),
        None => None,
    };
    let (Some(weights), Some(reachable)) = (weights, reachable) else {
        // the time limit (or a stop) came before the first iteration
        let termination = budget.spent().unwrap_or(Termination::TimeLimit);
        return Ok(no_iterations(&params, termination));
    };
    if !reachable {
        return Ok(no_iterations(&params, Termination::Unreachable));
    }
    // a kept set-up might come from before the world's (public) lattice was changed
    if weights.len() != lattice.cell_count() * lattice.dirs.len() {
        return Err(Error::Internal(
            "the colony's lattice: the move weights are not one per move".into(),
        ));
    }
    let run = |threads: usize, team: Option<std::sync::Arc<Team>>| {
        let mut colony = Colony::new(world, params, seed, threads, weights, team);
        let termination = executor.run(&mut colony, observer);
        if colony.broken {
            return Err(Error::Internal(
                "the colony's walk left the map or its room (a bug; the walk was stopped)".into(),
            ));
        }
        Ok(colony.finish(termination, threads))
    };
    if threads == 1 {
        return run(1, None);
    }
    // the helpers live from the colony's set-up (which fills its arrays on every thread) to the
    // pheromone map of its result
    let team = std::sync::Arc::new(Team::new(threads - 1));
    std::thread::scope(|scope| {
        for h in 0..team.helpers() {
            let team = &team;
            scope.spawn(move || team.serve(h));
        }
        let _stop = StopOnDrop(&team);
        run(threads, Some(team.clone()))
    })
}

/// Checks what the walk's unchecked reads and writes rely on and the lattice of `world` (whose
/// fields are public) might not give: at most 16 directions, each move's index offset the one of
/// its (dx, dy), directions in every turn set and the start's that exist, start and target on
/// the map, a move mask per cell, and no move that leaves the map allowed (only cells near the
/// edges can make one: about 64 (columns + rows) moves are looked at). The move weights are 0
/// wherever the mask forbids a move (`move_weights`), and one per move (checked in `plan`).
/// Every other precondition of `step` and `advance` follows from these (see their comments).
fn check_walk(world: &World) -> Result<()> {
    let lattice = &world.lattice;
    let (cols, rows) = (lattice.cols, lattice.rows);
    let cells = lattice.cell_count();
    let dirs = lattice.dirs.len();
    let broken = |what: &str| Err(Error::Internal(format!("the colony's lattice: {what}")));
    if cells == 0
        || Some(cells) != cols.checked_mul(rows)
        || cells >= u32::MAX as usize
        || lattice.free.len() != cells
        || lattice.radar_free.len() != cells
    {
        return broken("no cells, or not columns x rows of them with a move mask each");
    }
    if dirs == 0 || dirs > 16 || lattice.offsets.len() != dirs || lattice.dir_len.len() != dirs {
        return broken("1 to 16 directions with an offset and a length each");
    }
    for (&(dx, dy), (&offset, &len)) in lattice
        .dirs
        .iter()
        .zip(lattice.offsets.iter().zip(&lattice.dir_len))
    {
        if offset != dy as isize * cols as isize + dx as isize || len.is_nan() || len < 1.0 {
            return broken("a direction's offset or length does not match its move");
        }
    }
    let sets_ok = lattice.turns.len() == dirs
        && lattice
            .turns
            .iter()
            .chain(std::iter::once(&lattice.start_dirs))
            .all(|t| t.len() <= 16 && t.iter().all(|&k| (k as usize) < dirs));
    if !sets_ok {
        return broken("a turn set names a direction that does not exist");
    }
    if world.start_index() >= cells || world.target_index() >= cells {
        return broken("start or target off the map");
    }
    let reach_x = lattice
        .dirs
        .iter()
        .map(|d| d.0.unsigned_abs())
        .max()
        .unwrap_or(0) as usize;
    let reach_y = lattice
        .dirs
        .iter()
        .map(|d| d.1.unsigned_abs())
        .max()
        .unwrap_or(0) as usize;
    let near_edge = |x: usize, y: usize| {
        x < reach_x || x + reach_x >= cols || y < reach_y || y + reach_y >= rows
    };
    for y in 0..rows {
        // the cells of a row near its ends, or all of a row near the bottom or top
        let xs: Box<dyn Iterator<Item = usize>> = if near_edge(reach_x, y) {
            Box::new(0..cols)
        } else {
            Box::new((0..reach_x.min(cols)).chain(cols.saturating_sub(reach_x)..cols))
        };
        for x in xs {
            let mask = lattice.free[y * cols + x];
            for (k, &(dx, dy)) in lattice.dirs.iter().enumerate() {
                let (nx, ny) = (x as i64 + i64::from(dx), y as i64 + i64::from(dy));
                let off = nx < 0 || ny < 0 || nx >= cols as i64 || ny >= rows as i64;
                if off && mask & (1 << k) != 0 {
                    return broken("a move that leaves the map is allowed");
                }
            }
        }
    }
    Ok(())
}

/// The outcome of a run that ended before its first iteration.
pub(crate) fn no_iterations(params: &AcoParams, termination: Termination) -> Outcome {
    Outcome {
        route: None,
        guarantee: Guarantee::Nothing,
        parameters: serde_json::to_value(params).expect("parameters serialise"),
        colony: Some(ColonyReport {
            path_source: None,
            colony_length_cells: None,
            refined_length_cells: None,
            restarts: 0,
            steps_total: 0,
            steps_first_iteration: 0,
            iterations: 0,
            ants: params.ants,
            termination,
            threads: 1,
            per_iteration: Vec::new(),
        }),
        pheromone: None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inlined_powi_gives_what_f64_powi_gives() {
        // the colony's results depend on tau^alpha bit for bit
        for n in [-3, -1, 0, 1, 2, 3, 5, 7, 20] {
            for x in [0.1, 0.37, 1.0, 1.5, 3.3e-7, 2.0e5, 123.456] {
                let exact = f64::powi(std::hint::black_box(x), std::hint::black_box(n));
                assert_eq!(powi(x, n).to_bits(), exact.to_bits(), "{x}^{n}");
            }
        }
    }

    #[test]
    fn pooled_buffers_have_the_asked_length_and_the_pool_stays_bounded() {
        // other tests' colonies use the pool at the same time: only what holds regardless
        give_back(vec![7.0; 1000]);
        for len in [1, 600, 1000, 1500] {
            assert_eq!(pooled(len).len(), len);
        }
        give_back(vec![0.0; POOL_BYTES / 8 + 1]);
        let pool = POOL.lock().unwrap();
        let kept: usize = pool.iter().map(|b| b.capacity() * 8).sum();
        assert!(kept <= POOL_BYTES, "{kept} bytes kept");
    }

    #[test]
    fn whole_exponents_by_products_give_the_weights_of_log_space() {
        // the products round differently from exp(beta ln eta + gamma ln lambda) in f64, but the
        // weights are kept as f32: count the moves whose f32 weight differs
        let mut worlds: Vec<World> = crate::presets::names()
            .iter()
            .map(|n| World::new(crate::presets::preset(n).unwrap()))
            .collect();
        for (size, radars, seed) in [(64, 4, 1), (128, 12, 2), (256, 40, 1)] {
            worlds.push(World::new(
                crate::generate::generate(size, (radars, radars), seed).unwrap(),
            ));
        }
        let (mut moves, mut differ) = (0, 0);
        for world in &worlds {
            for (variant, beta, gamma) in [
                (Variant::Mmas, 5.0, 5.0),
                (Variant::Paper, 2.0, 5.0),
                (Variant::Mmas, 1.0, 3.0),
            ] {
                for radar in [RadarMode::Forbid, RadarMode::Weigh] {
                    let params = AcoParams {
                        beta,
                        gamma,
                        radar,
                        ..AcoParams::defaults(variant)
                    };
                    let powers = Some((beta as i32, gamma as i32));
                    let unlimited = Budget::default();
                    let by_products =
                        move_weights_with(world, &params, false, powers, &unlimited).unwrap();
                    let by_logs =
                        move_weights_with(world, &params, false, None, &unlimited).unwrap();
                    moves += by_logs.iter().filter(|&&w| w != 0.0).count();
                    differ += by_products
                        .iter()
                        .zip(&by_logs)
                        .filter(|(a, b)| a.to_bits() != b.to_bits())
                        .count();
                    // whatever differs, differs by a rounding of the last f32 bit
                    for (a, b) in by_products.iter().zip(&by_logs) {
                        assert!((a - b).abs() <= b.abs() * 2.0 * f32::EPSILON, "{a} {b}");
                    }
                }
            }
        }
        assert!(moves > 1_000_000, "{moves} moves");
        eprintln!("{differ} of {moves} weights differ");
        assert_eq!(differ, 0, "{differ} of {moves} weights differ");
    }

    #[test]
    fn the_lists_of_choices_name_every_variant_of_each_choice() {
        // a new variant fails to compile here until it is added to its list
        let all_heuristics = |h: Heuristic| match h {
            Heuristic::Original
            | Heuristic::Improved
            | Heuristic::Geodesic
            | Heuristic::Progress => 4,
        };
        let all_variants = |v: Variant| match v {
            Variant::Paper | Variant::Mmas => 2,
        };
        let all_pheromones = |p: PheromoneOn| match p {
            PheromoneOn::Cell | PheromoneOn::Move => 2,
        };
        let all_radars = |r: RadarMode| match r {
            RadarMode::Forbid | RadarMode::Weigh => 2,
        };
        assert_eq!(HEURISTICS.len(), all_heuristics(Heuristic::Original));
        assert_eq!(VARIANTS.len(), all_variants(Variant::Paper));
        assert_eq!(PHEROMONES.len(), all_pheromones(PheromoneOn::Cell));
        assert_eq!(RADAR_MODES.len(), all_radars(RadarMode::Forbid));
        for (key, names) in [
            ("heuristic", HEURISTICS),
            ("variant", VARIANTS),
            ("pheromone", PHEROMONES),
            ("radar", RADAR_MODES),
        ] {
            for name in names {
                let p = AcoParams::from_json(&serde_json::json!({ key: name })).unwrap();
                let back = serde_json::to_value(&p).unwrap();
                assert_eq!(back[key], *name);
            }
        }
    }

    #[test]
    fn whole_numbers_get_one_message_however_they_are_wrong() {
        let message = |v: serde_json::Value| {
            AcoParams::from_json(&serde_json::json!({ "ants": v }))
                .unwrap_err()
                .to_string()
        };
        let rule = "parameter `ants`: must be a whole number from 1 to 100000, got";
        assert_eq!(message(serde_json::json!(50.0)), format!("{rule} 50.0"));
        assert_eq!(message(serde_json::json!(0)), format!("{rule} 0"));
        assert_eq!(message(serde_json::json!(-3)), format!("{rule} -3"));
        assert_eq!(message(serde_json::json!("3")), format!("{rule} \"3\""));
        let e = AcoParams::from_json(&serde_json::json!({ "ants": 200_000 })).unwrap_err();
        assert!(matches!(e, Error::Limit { .. }), "{e}");
        assert_eq!(
            e.to_string(),
            "ants: must be a whole number from 1 to 100000, got 200000"
        );
        for (key, rule) in [
            (
                "iterations",
                "must be a whole number from 1 to 1000000, got 2.5",
            ),
            (
                "best_so_far_every",
                "must be a whole number from 1 to 1000000, got 2.5",
            ),
            (
                "restart_after",
                "must be a whole number from 0 to 1000000 (0 = never), got 2.5",
            ),
            (
                "max_steps",
                "must be a whole number from 1 to 4294967295 (empty = 4 x (columns + rows)), got 2.5",
            ),
            (
                "threads",
                "must be a whole number from 0 to 1024 (0 = the engine's choice), got 2.5",
            ),
        ] {
            let e = AcoParams::from_json(&serde_json::json!({ key: 2.5 })).unwrap_err();
            assert_eq!(e.to_string(), format!("parameter `{key}`: {rule}"));
        }
        // the typed parameters get the same message
        let typed = AcoParams {
            ants: 0,
            ..AcoParams::default()
        };
        assert_eq!(
            typed.validate().unwrap_err().to_string(),
            format!("{rule} 0")
        );
    }

    #[test]
    fn non_finite_numbers_are_refused_by_name() {
        for (key, rule) in [
            ("alpha", "must be in [0, 20]"),
            ("rho", "must be in (0, 1]"),
            ("q", "must be a positive finite number up to 1e100"),
            ("p_best", "must be in (0, 1)"),
            (
                "time_limit_s",
                "must be a positive number of seconds up to 1e6",
            ),
        ] {
            for (spelt, shown) in [("NaN", "NaN"), ("Infinity", "inf"), ("-Infinity", "-inf")] {
                let e = AcoParams::from_json(&serde_json::json!({ key: spelt })).unwrap_err();
                assert_eq!(
                    e.to_string(),
                    format!("parameter `{key}`: {rule}, got {shown}")
                );
            }
        }
        let typed = AcoParams {
            alpha: f64::NAN,
            ..AcoParams::default()
        };
        assert_eq!(
            typed.validate().unwrap_err().to_string(),
            "parameter `alpha`: must be in [0, 20], got NaN"
        );
        let e = AcoParams::from_json(&serde_json::json!({ "time_limit_s": 1e20 })).unwrap_err();
        assert_eq!(
            e.to_string(),
            "parameter `time_limit_s`: must be a positive number of seconds up to 1e6, got 1e20"
        );
    }

    /// Every slot's relative tau^alpha as the walks read it.
    fn weights_of(trail: &Trail) -> Vec<f64> {
        (0..trail.stored.len()).map(|i| trail.weight(i)).collect()
    }

    #[test]
    fn the_trail_stays_finite_and_positive_at_every_corner() {
        // tau0 1e100 and alpha 20 overflowed tau^alpha at once; Q / L = 1e40 with alpha 10 did
        // after the first deposits (issue 14)
        for alpha in [0.0, 5e-324, 0.5, 1.0, 2.0, 10.0, 19.5, 20.0] {
            for (tau0, amount) in [
                (1e100, 1e100),
                (1.0, 1e40),
                (5e-324, 1e-308),
                (1e-308, 1e100),
            ] {
                for rho in [1.0f64, 0.5, 1e-300] {
                    let mut trail = Trail::new(8, tau0, alpha, None);
                    let keep_alpha = (1.0 - rho).powf(alpha);
                    for round in 0..300 {
                        trail.evaporate(1.0 - rho, keep_alpha);
                        for i in 0..(round % 8) {
                            // a growing deposit on a few slots, none on the others
                            trail.add(i, amount * (1.0 + i as f64));
                        }
                        if round == 150 {
                            trail.set_bounds(amount * 1e-3, amount / rho);
                            trail.fill(amount / rho, None);
                        }
                        trail.settle();
                        for (i, w) in weights_of(&trail).into_iter().enumerate() {
                            assert!(
                                (TAU_ALPHA_FLOOR..=2f64.powf(ALPHA_EXP_MAX + 1.0)).contains(&w),
                                "alpha {alpha} tau0 {tau0:e} Q/L {amount:e} rho {rho:e} \
                                 round {round} slot {i}: tau^alpha {w:e}"
                            );
                            let v = trail.value(i);
                            assert!((TAU_FLOOR..=TAU_CAP).contains(&v), "tau {v:e}");
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn the_trail_keeps_its_ratios_when_the_unit_moves_and_plain_tau_alpha_otherwise() {
        // alpha 20: tau 1e40 and 2e40 overflow as tau^alpha; relative, their ratio is 2^20
        let mut trail = Trail::new(2, 1.0, 20.0, None);
        trail.add(0, 1e40);
        trail.add(1, 2e40);
        assert!(trail.rescales > 0);
        let ratio = trail.weight(1) / trail.weight(0);
        assert!((ratio / 2f64.powi(20) - 1.0).abs() < 1e-9, "{ratio}");
        // Q = 1, tau0 = 1, the default alphas: the unit never moves, the values are tau^alpha
        for alpha in [1.0, 2.0] {
            let mut trail = Trail::new(4, 1.0, alpha, None);
            for _ in 0..1000 {
                trail.evaporate(0.8, 0.8f64.powf(alpha));
                trail.add(1, 1.0 / 30.0);
                trail.settle();
            }
            assert_eq!(trail.rescales, 0);
            let exact = trail.value(1).powf(alpha);
            assert!((trail.weight(1) / exact - 1.0).abs() < 1e-9);
        }
    }

    #[test]
    fn the_wheel_never_draws_a_slot_of_weight_zero() {
        let mut rng = Pcg64Mcg::seed_from_u64(14);
        // weights with zeros among them, sums from the smallest normal number to 2^1000
        for case in 0..20_000u32 {
            let len = 1 + (case as usize % 16);
            let scale = [f64::MIN_POSITIVE, 1e-238, 1.0, 1e300, 2f64.powi(1000)][case as usize % 5];
            let mut weights = [0f64; 16];
            for w in weights.iter_mut().take(len) {
                let r: f64 = rng.random();
                *w = if r < 0.5 { 0.0 } else { scale * (1.0 + r) };
            }
            let mut cumulative = [0f64; 16];
            let mut total = 0.0;
            for i in 0..len {
                total += weights[i];
                cumulative[i] = total;
            }
            for spun in [
                wheel::<true>(&cumulative, len, total, &mut rng),
                wheel::<false>(&cumulative, len, total, &mut rng),
            ] {
                match spun {
                    Spun::Slot(p) => assert!(weights[p] > 0.0, "slot {p} of {weights:?}"),
                    Spun::Empty => assert!(weights.iter().all(|&w| w == 0.0)),
                    Spun::Degenerate => panic!("{weights:?}"),
                }
            }
        }
        // a sum that is not a positive normal finite number is refused, not spun
        let cumulative = [1.0; 16];
        for total in [f64::NAN, f64::INFINITY, 1e-310, -1.0] {
            assert_eq!(
                wheel::<false>(&cumulative, 4, total, &mut rng),
                Spun::Degenerate
            );
        }
        assert_eq!(wheel::<true>(&[0.0; 16], 4, 0.0, &mut rng), Spun::Empty);
    }

    #[test]
    fn the_fallback_draws_an_open_move_and_the_same_one_for_the_same_stream() {
        let world = World::new(crate::presets::preset("paper-four-threats").unwrap());
        let params = AcoParams::defaults(Variant::Paper);
        let weights = move_weights(&world, &params, false, &Budget::default()).unwrap();
        let colony = Colony::new(&world, params, 0, 1, std::sync::Arc::new(weights), None);
        let view = colony.view();
        let mut walker = Walker::new(world.lattice.cell_count(), view.margin, 1, 200);
        let turns = &colony.walk.hops.turns[colony.walk.hops.start];
        let mut cells = Vec::new();
        for _ in 0..2 {
            let lane = &mut walker.lanes[0];
            let start = Start {
                ant: 0,
                rng: Pcg64Mcg::seed_from_u64(5),
                pick: None,
            };
            colony.start_lane(lane, &start);
            let from = lane.cell;
            assert_eq!(uniform_open(&view, lane, turns, turns.len), None);
            // an open move of the start: allowed, onto the map
            let k = lane.prev;
            assert_ne!(view.weights[from * view.dirs + k], 0.0);
            assert_eq!(lane.cell, world.lattice.step(from, k as u8));
            assert!(!lane.broken);
            cells.push(lane.cell);
            // the start wheel's fallback draws an open first move too
            let mut rng = Pcg64Mcg::seed_from_u64(5);
            let pick = colony.uniform_start(turns, &mut rng).unwrap() as usize;
            assert_ne!(
                view.weights[from * view.dirs + turns.dirs[pick] as usize],
                0.0
            );
        }
        assert_eq!(cells[0], cells[1]);
    }

    #[test]
    fn a_broken_lattice_is_refused_where_it_enters_the_colony() {
        let plan = |world: &World| {
            let params = AcoParams {
                ants: 3,
                iterations: 3,
                ..AcoParams::default()
            };
            let started = Instant::now();
            crate::planner::aco::plan(world, params, 0, &mut crate::executor::NoObserver, started)
        };
        let fresh = || World::new(crate::presets::preset("paper-four-threats").unwrap());
        // the world's fields are public: a move off the map made allowed, a direction whose
        // offset is not its move's, a turn set naming a direction that does not exist
        let mut off_map = fresh();
        off_map.lattice.free[0] = u16::MAX;
        off_map.lattice.radar_free[0] = u16::MAX;
        let mut offset = fresh();
        offset.lattice.offsets[3] += 1;
        let mut turn = fresh();
        turn.lattice.turns[0].push(16);
        for (world, what) in [
            (off_map, "a move that leaves the map is allowed"),
            (
                offset,
                "a direction's offset or length does not match its move",
            ),
            (turn, "a turn set names a direction that does not exist"),
        ] {
            match plan(&world) {
                Err(Error::Internal(m)) => assert_eq!(m, format!("the colony's lattice: {what}")),
                other => panic!("{what}: {:?}", other.map(|o| o.route)),
            }
        }
        assert!(plan(&fresh()).is_ok());
    }

    #[test]
    fn typed_parameters_are_validated_where_they_enter_the_colony() {
        let world = World::new(crate::presets::preset("paper-four-threats").unwrap());
        for (params, message) in [
            (
                AcoParams {
                    alpha: 1000.0,
                    ..AcoParams::default()
                },
                "parameter `alpha`: must be in [0, 20], got 1000",
            ),
            (
                AcoParams {
                    max_steps: Some(0),
                    ..AcoParams::default()
                },
                "parameter `max_steps`: must be a whole number from 1 to 4294967295 (empty = 4 x \
                 (columns + rows)), got 0",
            ),
            (
                AcoParams {
                    q: 1e308,
                    ..AcoParams::default()
                },
                "parameter `q`: must be a positive finite number up to 1e100, got 1e308",
            ),
        ] {
            let e = plan(
                &world,
                params,
                0,
                &mut crate::executor::NoObserver,
                Instant::now(),
            )
            .map(|o| o.route)
            .unwrap_err();
            assert_eq!(e.to_string(), message);
        }
    }

    #[test]
    fn a_stream_depends_only_on_seed_iteration_and_ant() {
        let draw =
            |seed, iteration, ant| ant_rng(iteration_key(seed, iteration), ant).random::<u64>();
        assert_eq!(draw(1, 2, 3), draw(1, 2, 3));
        let others = [draw(2, 2, 3), draw(1, 3, 3), draw(1, 2, 4)];
        assert!(others.iter().all(|&d| d != draw(1, 2, 3)));
    }
}
