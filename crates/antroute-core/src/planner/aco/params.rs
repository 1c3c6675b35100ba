//! The colony's parameters: `AcoParams`, its variants and choices, their defaults and validation.

use crate::error::{Error, Result};
use crate::planner::rules::{Allowed, Rule, check_typed};
use serde::{Deserialize, Serialize};

/// Most ants per iteration accepted.
pub const MAX_ANTS: usize = 100_000;
/// Most iterations accepted.
pub const MAX_ITERATIONS: usize = 1_000_000;
/// Most threads accepted.
pub const MAX_THREADS: usize = 1024;
/// Most ant walks (ants x iterations) in one run.
pub const MAX_WALKS: usize = 1_000_000_000;
/// Largest alpha, beta or gamma accepted: keeps every weight inside f64's range (see `weights`).
pub const MAX_EXPONENT: f64 = 20.0;

/// Every visibility heuristic `heuristic` accepts, as spelt in parameters.
pub const HEURISTICS: &[&str] = &["original", "improved", "geodesic", "progress"];
/// Every colony `variant`.
pub const VARIANTS: &[&str] = &["paper", "mmas"];
/// Every `pheromone` placement.
pub const PHEROMONES: &[&str] = &["cell", "move"];
/// Every `radar` mode.
pub const RADAR_MODES: &[&str] = &["forbid", "weigh"];
/// Every ant `walk`.
pub const WALKS: &[&str] = &["tabu", "wander"];
/// Longest step limit a `wander` walk accepts: every lane keeps a path of `max_steps` moves
/// (5 bytes each, 5 MB at this limit), where a `tabu` walk never needs more than the nodes.
pub const MAX_WANDER_STEPS: usize = 1_000_000;
/// The default step limit of a `wander` walk, as a multiple of the space's default for `tabu`
/// (4 x (columns + rows)): 4096 moves on the paper's 32 x 32 maps, where the paper's own ants
/// average 282 (Table 8, first iteration) and nearly every ant arrives within it (share measured
/// in `tests/test_wander.py` and the reproduction report).
pub const WANDER_STEPS_FACTOR: usize = 16;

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

/// How an ant walks.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum AntWalk {
    /// Never revisit a node: an ant stops at a dead end (no allowed, unvisited move within the
    /// turn limit) or at the step limit, and only ants that arrive deposit.
    Tabu,
    /// The paper's NetLogo turtles: an ant may revisit nodes and walks until it reaches the
    /// target or its step limit (ants at the limit deposit nothing). Each step is drawn by the
    /// same roulette over the moves the turn limit allows; where none is allowed (a radar area or
    /// the map edge ahead) the ant turns on the spot, as a turtle does, by the same roulette over
    /// every allowed move of its node whatever its heading, in one step.
    Wander,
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
    /// 7.4 % without), for no gain after the local improvement. In 2D and in 3D
    /// (`space::moves::live_states` over either lattice).
    pub prune_dead_ends: bool,
    /// How ants walk: `tabu` (never revisit, die in dead ends) or `wander` (the paper's turtles).
    pub walk: AntWalk,
    /// Moves an ant may make before it gives up; default 4 x (columns + rows), or twice the
    /// shortest route's length where that is longer (`max_steps_over`), for `wander`
    /// `WANDER_STEPS_FACTOR` times that.
    pub max_steps: Option<usize>,
    /// Wall-clock limit of the run, seconds; the iterations done by then count (not reproducible).
    pub time_limit_s: Option<f64>,
    /// Threads that set up the colony and walk the ants of an iteration: 0 = the engine's
    /// choice: every core the process may use (`std::thread::available_parallelism`, which
    /// reads the affinity mask and the cgroup quota) on maps of at least `PARALLEL_MIN_CELLS`
    /// cells, provided a one-time calibration per process (about 3 ms, on the first such plan)
    /// found two threads at least 1.25 times as fast as one; else one thread, as on smaller
    /// maps (where a thread hand-off costs more than it saves). More than `THREADS_PER_CORE` per
    /// core, or more than the system gives, run as many as that, with a warning. The result's
    /// `threads` says how many ran. Results are identical for any number of threads.
    pub threads: usize,
    /// Over terrain (3D): the exponent of the height factor mu = 1 / (1 + km above the lowest
    /// layer allowed where a move lands), the paper's "the lower, the better" (section 4.8.1);
    /// empty = `colony3d::DEFAULT_DELTA` (1). Refused in 2D (`ColonySpace::check_params`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub delta: Option<f64>,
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
            walk: AntWalk::Tabu,
            max_steps: None,
            time_limit_s: None,
            threads: 0,
            delta: None,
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
        let params = crate::planner::parse_over(&AcoParams::defaults(variant), value, RULES)?;
        params.validate()?;
        Ok(params)
    }

    /// The step limit of a walk on a space whose default for `tabu` is `space_default`.
    pub fn max_steps_on(&self, space_default: usize) -> usize {
        self.max_steps.unwrap_or(match self.walk {
            AntWalk::Tabu => space_default,
            AntWalk::Wander => space_default.saturating_mul(WANDER_STEPS_FACTOR),
        })
    }

    /// The step limit of a walk when `max_steps` is empty, on a space of `nodes` nodes whose
    /// default for `tabu` is `space_default` and whose start is `to_go` (in move lengths, each at
    /// least 1, so at least as many as the moves) from the target by its distance field: the
    /// default (`max_steps_on`), unless it is shorter than twice that distance (a maze, whose
    /// route is longer than 4 x (columns + rows)), then twice the distance rounded up (for
    /// `wander` `WANDER_STEPS_FACTOR` times that), at most the moves a `tabu` walk can make
    /// (`nodes - 1`) or `MAX_WANDER_STEPS`. A given `max_steps` is kept.
    pub fn max_steps_over(&self, space_default: usize, to_go: f64, nodes: usize) -> usize {
        let default = self.max_steps_on(space_default);
        if self.max_steps.is_some() || !to_go.is_finite() {
            return default;
        }
        let (factor, cap) = match self.walk {
            AntWalk::Tabu => (1.0, nodes.saturating_sub(1)),
            AntWalk::Wander => (WANDER_STEPS_FACTOR as f64, MAX_WANDER_STEPS),
        };
        let needed = (2.0 * to_go).ceil() * factor;
        if needed <= default as f64 {
            return default;
        }
        // `as` saturates a float beyond usize
        default.max((needed as usize).min(cap))
    }

    /// The warning of a given `max_steps` shorter than every route: the start is `to_go` (in
    /// move lengths, the distance field's, which keeps out of radar areas) from the target, and
    /// no move is longer than `longest_move`, so every route that keeps out of radar areas makes
    /// at least `to_go / longest_move` moves. None when the step limit is the default (which
    /// covers the distance, `max_steps_over`), radar areas are only weighed, or some route fits.
    pub fn short_walk_warning(&self, to_go: f64, longest_move: f64) -> Option<String> {
        let steps = self.max_steps?;
        let fewest = (to_go / longest_move - 1e-9).ceil();
        (self.radar == RadarMode::Forbid && to_go.is_finite() && fewest > steps as f64).then(|| {
            format!(
                "parameter `max_steps`: {steps} moves are too few to reach the target: the \
                 shortest route that keeps out of radar areas is {to_go:.0} cells long, at least \
                 {fewest:.0} moves (ignoring the turn limit), so every ant's walk ended at the \
                 step limit or a dead end (leave max_steps empty for a limit that covers the \
                 route)"
            )
        })
    }

    /// The bytes the colony itself takes over a space of `nodes` nodes of `slots` move slots each
    /// on `threads` threads, its walks of at most `steps` moves: the pheromone (stored,
    /// tau^alpha, and for the paper's rule the summed deposits) per node or per move, per move
    /// filled lazily by node on a space of more than 16 slots (`lazy`: rows for the first
    /// `LAZY_FIRST_ROWS` nodes written and a row index per node, `Trail::new`); the visit stamps
    /// (u32 per node) of every lane of every thread for `tabu`, for `wander` the path of `steps`
    /// moves (5 bytes each) instead; the per-iteration rows. The space adds what it allocates
    /// (`lattice_colony::estimated_bytes`, `colony3d::estimated_bytes`).
    pub(crate) fn colony_bytes(
        &self,
        nodes: u64,
        slots: u64,
        lazy: bool,
        threads: u64,
        steps: usize,
    ) -> u64 {
        let (pheromone_slots, rows) = match self.pheromone {
            PheromoneOn::Cell => (nodes, 0),
            PheromoneOn::Move if lazy => (
                nodes.min(super::trail::LAZY_FIRST_ROWS as u64) * slots,
                nodes * 8,
            ),
            PheromoneOn::Move => (nodes * slots, 0),
        };
        let per_slot = match self.variant {
            Variant::Paper => 24,
            Variant::Mmas => 16,
        };
        let lane_bytes = match self.walk {
            AntWalk::Tabu => nodes * 4,
            AntWalk::Wander => (steps as u64 + 1) * 5,
        };
        pheromone_slots * per_slot
            + rows
            + lane_bytes * super::LANES as u64 * threads
            + self.iterations as u64 * crate::planner::ITERATION_ROW_BYTES
    }

    /// Checks every parameter against its range (`RULES`), a wander walk's step limit against
    /// `MAX_WANDER_STEPS` and the run against `MAX_WALKS`.
    pub fn validate(&self) -> Result<()> {
        check_typed(RULES, self)?;
        if let (AntWalk::Wander, Some(steps)) = (self.walk, self.max_steps)
            && steps > MAX_WANDER_STEPS
        {
            return Err(Error::Limit {
                location: crate::error::Location {
                    source: String::new(),
                    field: "max_steps".to_string(),
                    line: None,
                },
                message: format!(
                    "with walk = \"wander\" at most {MAX_WANDER_STEPS} are supported (every ant \
                     keeps its path of max_steps moves), got {steps}"
                ),
            });
        }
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

/// Longest time limit accepted, seconds: every planner's (`planner::time_limit`).
pub use crate::planner::time_limit::MAX_TIME_LIMIT_S;

/// A whole-number parameter from `min` to `max`.
pub(super) const fn whole(min: u64, max: u64, limit: bool, note: &'static str) -> Allowed {
    Allowed::Whole {
        min,
        max,
        limit,
        note,
    }
}

/// An exponent alpha, beta or gamma.
pub(super) const EXPONENT: Allowed = Allowed::Number {
    ok: |v| (0.0..=MAX_EXPONENT).contains(&v),
    shown: "in [0, 20]",
};

/// What each parameter of the colony allows (the enumerations and switches are the reader's).
pub(super) const RULES: &[Rule<AcoParams>] = &[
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
        field: "delta",
        allowed: EXPONENT,
        get: |p| p.delta,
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
        allowed: whole(
            1,
            u32::MAX as u64,
            true,
            " (empty = 4 x (columns + rows), or twice the shortest route where that is longer; \
             for walk = \"wander\" 16 x that)",
        ),
        get: |p| p.max_steps.map(|m| m as f64),
    },
    crate::planner::time_limit::rule(|p| p.time_limit_s),
    Rule {
        field: "threads",
        allowed: whole(0, MAX_THREADS as u64, false, " (0 = the engine's choice)"),
        get: |p| Some(p.threads as f64),
    },
];

#[cfg(test)]
mod tests {
    use super::*;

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
        let all_walks = |w: AntWalk| match w {
            AntWalk::Tabu | AntWalk::Wander => 2,
        };
        assert_eq!(WALKS.len(), all_walks(AntWalk::Tabu));
        assert_eq!(HEURISTICS.len(), all_heuristics(Heuristic::Original));
        assert_eq!(VARIANTS.len(), all_variants(Variant::Paper));
        assert_eq!(PHEROMONES.len(), all_pheromones(PheromoneOn::Cell));
        assert_eq!(RADAR_MODES.len(), all_radars(RadarMode::Forbid));
        for (key, names) in [
            ("heuristic", HEURISTICS),
            ("variant", VARIANTS),
            ("pheromone", PHEROMONES),
            ("radar", RADAR_MODES),
            ("walk", WALKS),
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
                "must be a whole number from 1 to 4294967295 (empty = 4 x (columns + rows), or \
                 twice the shortest route where that is longer; for walk = \"wander\" 16 x \
                 that), got 2.5",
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
}
