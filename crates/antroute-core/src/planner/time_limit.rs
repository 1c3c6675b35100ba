//! The one time budget every planner takes, as OMPL's planners do: `time_limit_s`, counted from
//! the plan's start (`Configured::plan`'s `started`, before the world's set-up when the world
//! is made for the plan). A search that passes it ends with `Termination::TimeLimit` and no
//! route; an anytime planner (RRT*) returns its best route so far. No limit by default, so
//! that a plan without one runs as it always did.

use crate::error::Result;
use crate::executor::{Observer, Termination};
use crate::planner::rules::{Allowed, Rule, check_typed};
use crate::planner::{Configured, Guarantee, Outcome};
use crate::world::World;
use serde::{Deserialize, Serialize};
use std::time::Instant;

/// Longest time limit accepted, seconds (11.6 days).
pub const MAX_TIME_LIMIT_S: f64 = 1e6;

/// The key of the time budget in every planner's parameters.
pub(crate) const KEY: &str = "time_limit_s";

fn allowed(v: f64) -> bool {
    v > 0.0 && v <= MAX_TIME_LIMIT_S
}

/// The rule of `time_limit_s` in a planner's parameters `P`, read by `get`: the same range and
/// message for every planner.
pub(crate) const fn rule<P>(get: fn(&P) -> Option<f64>) -> Rule<P> {
    Rule {
        field: KEY,
        allowed: Allowed::Number {
            ok: allowed,
            shown: "a positive number of seconds up to 1e6",
        },
        get,
    }
}

/// The parameters of a planner whose one parameter is the time budget (`optimal`, `astar`,
/// `theta-star`).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TimeLimit {
    /// Wall-clock limit of the run, seconds (None: none).
    pub time_limit_s: Option<f64>,
}

const RULES: &[Rule<TimeLimit>] = &[rule(|p| p.time_limit_s)];

impl TimeLimit {
    /// Reads `{"time_limit_s": ...}` (or `{}`), refusing any other key by name.
    pub fn from_json(value: &serde_json::Value) -> Result<Self> {
        let p: TimeLimit = super::parse_over(&TimeLimit::default(), value, RULES)?;
        check_typed(RULES, &p)?;
        Ok(p)
    }
}

/// A planner whose run can end at a deadline: the work of a `Configured` planner that `Timed`
/// gives its time budget to.
pub(crate) trait PlansUntil {
    /// Plans on `world` as `Configured::plan` does, ending at `deadline` (None: never).
    fn plan_until(
        &self,
        world: &World,
        seed: u64,
        observer: &mut dyn Observer,
        deadline: Option<Instant>,
    ) -> Result<Outcome>;
}

/// A configured planner without parameters of its own, with the time budget: its parameters are
/// `{"time_limit_s": ...}` and its run ends at the deadline the budget sets.
pub(crate) struct Timed<C> {
    pub inner: C,
    pub limit: TimeLimit,
}

impl<C: Configured + PlansUntil> Configured for Timed<C> {
    fn parameters(&self) -> serde_json::Value {
        serde_json::to_value(&self.limit).expect("parameters serialise")
    }

    fn guarantee(&self) -> Guarantee {
        self.inner.guarantee()
    }

    fn estimated_bytes(&self, world: &World) -> u64 {
        self.inner.estimated_bytes(world)
    }

    fn memory_advice(&self, world: &World) -> (&'static str, String) {
        self.inner.memory_advice(world)
    }

    fn check_limits(&self, world: &World, stage: &str) -> Result<()> {
        self.inner.check_limits(world, stage)
    }

    fn plans_in_3d(&self) -> bool {
        self.inner.plans_in_3d()
    }

    fn plans_risk(&self) -> bool {
        self.inner.plans_risk()
    }

    fn rounds(&self) -> usize {
        self.inner.rounds()
    }

    fn time_limit_s(&self) -> Option<f64> {
        self.limit.time_limit_s
    }

    fn plan(
        &self,
        world: &World,
        seed: u64,
        observer: &mut dyn Observer,
        started: Instant,
    ) -> Result<Outcome> {
        let deadline = crate::executor::deadline(started, self.limit.time_limit_s);
        let mut outcome = self.inner.plan_until(world, seed, observer, deadline)?;
        outcome.parameters = self.parameters();
        Ok(outcome)
    }

    fn given_up(&self, termination: Termination) -> Outcome {
        Outcome::of_route(None, self.parameters(), Some(termination))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_time_limit_is_read_with_its_range_and_nothing_else_is_taken() {
        let read = |v: serde_json::Value| TimeLimit::from_json(&v).map_err(|e| e.to_string());
        assert_eq!(read(serde_json::json!({})), Ok(TimeLimit::default()));
        assert_eq!(
            read(serde_json::json!({ "time_limit_s": 0.5 })),
            Ok(TimeLimit {
                time_limit_s: Some(0.5)
            })
        );
        assert_eq!(
            read(serde_json::json!({ "time_limit_s": 0 })).unwrap_err(),
            "parameter `time_limit_s`: must be a positive number of seconds up to 1e6, got 0"
        );
        let e = read(serde_json::json!({ "ants": 3 })).unwrap_err();
        assert!(e.starts_with("parameter `ants`: unknown key `ants`"), "{e}");
    }
}
