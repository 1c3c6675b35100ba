//! A fleet planner's parameters (read, validated and written back with their defaults) and
//! its run: `prioritised` or `cbs` over the members (`planners`), its time limit and the
//! observer (progress and Ctrl-C, in rounds of expansions), and what the fleet's result reports
//! of how it ended.

use super::Member;
use super::planners::{self, FleetPlan, FleetRules, FleetStatus};
use super::search::{Budget, DEFAULT_MAX_LABELS};
use crate::error::{Error, Result};
use crate::executor::{Observer, Rounds};
use crate::planner::aco::AcoParams;
use crate::planner::graph::Route;
use crate::scenario::fleet::FleetSpec;
use serde::Serialize;
use std::time::{Duration, Instant};

/// Expansions of the members' searches per round reported to the observer.
const EXPANSIONS_PER_ROUND: u64 = 1 << 12;

/// Longest time limit accepted, s (as the one-UAV planners').
const MAX_TIME_LIMIT_S: f64 = 1e6;

/// A fleet planner's parameters; each planner takes the keys it uses (unknown keys refused).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FleetParams {
    /// `prioritised`: the members' order, by name (default: as listed).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub order: Option<Vec<String>>,
    /// `prioritised`: how many orders to try (the given one, then others drawn from the seed),
    /// keeping the cheapest.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub orders: Option<usize>,
    /// `cbs`: the most high-level nodes.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_nodes: Option<usize>,
    /// The most labels one member's space-time search may make.
    pub max_labels: u64,
    /// Stop after this many seconds (default none).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub time_limit_s: Option<f64>,
    /// `colony`: the colonies' parameters, every key of `aco` but its `time_limit_s` (the
    /// fleet's bounds the whole run).
    #[serde(flatten, skip_serializing_if = "Option::is_none")]
    pub colony: Option<AcoParams>,
    /// `colony`: whether the exact improvement runs after the colonies (default true; false
    /// shows what the colonies and their repair find alone).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub improve: Option<bool>,
}

/// The keys of `colony` that are the fleet's, not its colonies'.
const COLONY_FLEET_KEYS: &[&str] = &["improve", "max_labels", "time_limit_s"];

impl FleetParams {
    /// The parameters of fleet planner `planner` from a JSON object over its defaults: unknown
    /// keys and values out of range refused, naming the parameter and what it allows.
    pub fn from_json(planner: &str, given: &serde_json::Value) -> Result<FleetParams> {
        let Some(map) = given.as_object() else {
            return Err(Error::parameter("", "parameters must be a JSON object"));
        };
        let allowed: &[&str] = match planner {
            "prioritised" => &["order", "orders", "max_labels", "time_limit_s"],
            "cbs" => &["max_nodes", "max_labels", "time_limit_s"],
            "colony" => COLONY_FLEET_KEYS,
            other => {
                return Err(Error::parameter(
                    "planner",
                    format!("`{other}` is not a fleet planner"),
                ));
            }
        };
        // the colony's other keys are its colonies' (`aco`'s), refused by `aco`'s rules
        let colony = if planner == "colony" {
            let own: serde_json::Map<String, serde_json::Value> = map
                .iter()
                .filter(|(k, _)| !COLONY_FLEET_KEYS.contains(&k.as_str()))
                .map(|(k, v)| (k.clone(), v.clone()))
                .collect();
            Some(AcoParams::from_json(&serde_json::Value::Object(own))?)
        } else {
            None
        };
        if let Some(key) = map
            .keys()
            .find(|k| colony.is_none() && !allowed.contains(&k.as_str()))
        {
            return Err(Error::parameter(
                key.clone(),
                format!(
                    "is not a parameter of `{planner}`; it takes {}",
                    allowed.join(", ")
                ),
            ));
        }
        let whole = |key: &str, lo: u64, hi: u64| -> Result<Option<u64>> {
            match map.get(key) {
                None => Ok(None),
                Some(v) => v
                    .as_u64()
                    .filter(|n| (lo..=hi).contains(n))
                    .map(Some)
                    .ok_or_else(|| {
                        Error::parameter(
                            key,
                            format!("must be a whole number from {lo} to {hi}, got {v}"),
                        )
                    }),
            }
        };
        let time_limit_s = match map.get("time_limit_s") {
            None | Some(serde_json::Value::Null) => None,
            Some(v) => Some(
                v.as_f64()
                    .filter(|t| t.is_finite() && *t > 0.0 && *t <= MAX_TIME_LIMIT_S)
                    .ok_or_else(|| {
                        Error::parameter(
                            "time_limit_s",
                            format!("must be a positive number of seconds up to 1e6, got {v}"),
                        )
                    })?,
            ),
        };
        let order = match map.get("order") {
            None => None,
            Some(v) => Some(
                v.as_array()
                    .and_then(|items| {
                        items
                            .iter()
                            .map(|s| s.as_str().map(String::from))
                            .collect::<Option<Vec<_>>>()
                    })
                    .ok_or_else(|| {
                        Error::parameter(
                            "order",
                            format!("must be a list of member names, got {v}"),
                        )
                    })?,
            ),
        };
        let prioritised = planner == "prioritised";
        Ok(FleetParams {
            order,
            orders: prioritised
                .then(|| whole("orders", 1, 1000))
                .transpose()?
                .map(|o| o.unwrap_or(1) as usize),
            max_nodes: (planner == "cbs")
                .then(|| whole("max_nodes", 1, 1_000_000))
                .transpose()?
                .map(|n| n.map_or(planners::DEFAULT_MAX_NODES, |n| n as usize)),
            max_labels: whole("max_labels", 1, DEFAULT_MAX_LABELS)?.unwrap_or(DEFAULT_MAX_LABELS),
            time_limit_s,
            improve: match (planner, map.get("improve")) {
                ("colony", None) => Some(true),
                ("colony", Some(v)) => Some(v.as_bool().ok_or_else(|| {
                    Error::parameter("improve", format!("must be true or false, got {v}"))
                })?),
                _ => None,
            },
            colony,
        })
    }

    /// The parameters as they will run, defaults filled in.
    pub fn to_json(&self) -> serde_json::Value {
        serde_json::to_value(self).expect("fleet parameters serialise")
    }
}

/// What a fleet planner says of its run, beside the routes.
#[derive(Debug, Clone, Default)]
pub struct Report {
    /// Why it ended early (`max_nodes`, `max_labels`, `time_limit`, `interrupted`), or why a
    /// member has no route (`blocked: NAME`, prioritised only: routes may exist); None when it
    /// ran to its end.
    pub termination: Option<String>,
    /// `cbs` stopped at a limit: the best lower bound on the fleet's cost it proved, in the
    /// members' cost units times the cell size (km on the flat map).
    pub lower_bound_km: Option<f64>,
    /// High-level nodes (`cbs`) or orders tried (`prioritised`).
    pub nodes: Option<usize>,
    /// Labels the members' searches expanded.
    pub labels: Option<u64>,
}

/// The routes a fleet planner found (a member without one: None) and its report.
pub struct Planned {
    pub routes: Vec<Option<Route>>,
    pub report: Report,
}

/// Runs fleet planner `planner` over `members` with `params`, the fleet's rules from `spec`,
/// reporting to `observer` every few thousand expansions (Ctrl-C, a progress bar).
pub fn run(
    planner: &str,
    members: &[Member],
    spec: &FleetSpec,
    params: &FleetParams,
    seed: u64,
    observer: &mut dyn Observer,
) -> Result<Planned> {
    let rules = FleetRules {
        separation_km: spec.separation_km,
        objective: spec.objective,
        max_labels: params.max_labels,
    };
    let deadline = params
        .time_limit_s
        .and_then(|t| Instant::now().checked_add(Duration::from_secs_f64(t)));
    let mut rounds = Rounds::until(observer, EXPANSIONS_PER_ROUND, deadline);
    let mut go_on = || rounds.tick(|| None);
    let mut budget = Budget::new(deadline, &mut go_on);
    let plan = match planner {
        "prioritised" => {
            let order = match &params.order {
                None => None,
                Some(names) => Some(order_of(members, names)?),
            };
            planners::prioritised(
                members,
                &rules,
                order,
                params.orders.unwrap_or(1),
                seed,
                &mut budget,
            )?
        }
        "colony" => {
            let colony = params.colony.clone().unwrap_or_default();
            // 0: every core the process may use (the plan is the same on any number)
            let threads = match colony.threads {
                0 => crate::executor::cores::cores(),
                n => n,
            };
            let bounds = planners::ColonyBounds {
                threads,
                deadline,
                improve: params.improve.unwrap_or(true),
            };
            planners::colony(members, &rules, &colony, seed, bounds, &mut budget)?.0
        }
        _ => planners::cbs(
            members,
            &rules,
            params.max_nodes.unwrap_or(planners::DEFAULT_MAX_NODES),
            &mut budget,
        )?,
    };
    Ok(planned(members, plan))
}

/// The member indices of an order given by name: every member once.
fn order_of(members: &[Member], names: &[String]) -> Result<Vec<usize>> {
    let listed: Vec<&str> = members.iter().map(|m| m.name.as_str()).collect();
    let order: Vec<usize> = names
        .iter()
        .map(|n| {
            listed.iter().position(|m| m == n).ok_or_else(|| {
                Error::parameter(
                    "order",
                    format!("no member `{n}`; the members are {}", listed.join(", ")),
                )
            })
        })
        .collect::<Result<_>>()?;
    let mut seen = order.clone();
    seen.sort_unstable();
    seen.dedup();
    if seen.len() != members.len() || order.len() != members.len() {
        return Err(Error::parameter(
            "order",
            format!(
                "must name every member once ({}), got {}",
                listed.join(", "),
                names.join(", ")
            ),
        ));
    }
    Ok(order)
}

fn planned(members: &[Member], plan: FleetPlan) -> Planned {
    let cell_km = members
        .first()
        .map_or(1.0, |m| m.world.scenario().map.cell_km);
    let flat = members
        .first()
        .is_some_and(|m| m.world.scenario().terrain.is_none());
    let mut report = Report {
        nodes: Some(plan.nodes),
        labels: Some(plan.labels),
        ..Report::default()
    };
    match plan.status {
        FleetStatus::Found | FleetStatus::NoPath { .. } => {}
        FleetStatus::Blocked { member } => {
            report.termination = Some(format!(
                "blocked: no route for `{}` clear of the members planned before it in any \
                 order tried (prioritised planning is not complete: try cbs or more orders)",
                members[member].name
            ))
        }
        FleetStatus::Stopped {
            stop, lower_bound, ..
        } => {
            // as a one-UAV result says it: `time_limit`, `interrupted`, or the limit's parameter
            report.termination = Some(
                match stop {
                    super::search::Stop::TimeLimit => "time_limit",
                    super::search::Stop::Interrupted => "interrupted",
                    other => other.key(),
                }
                .to_string(),
            );
            // the flat lattice's costs are cells; over terrain the objective is in km
            report.lower_bound_km = lower_bound.map(|b| if flat { b * cell_km } else { b });
        }
    }
    let routes = if matches!(plan.status, FleetStatus::Found) {
        plan.members
            .into_iter()
            .map(|p| p.map(|p| p.route))
            .collect()
    } else {
        vec![None; members.len()]
    };
    Planned { routes, report }
}
