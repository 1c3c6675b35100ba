//! Planning a fleet: every member's world, the fleet planner (or a one-UAV planner for each
//! member alone), the members' results as today's (`planner::measured`: each route through the
//! independent checkers), their times from the fleet's start at the speeds the arrival window
//! asks (`timing`), and the fleet checker's figures (`check`). A scenario without `[[member]]`
//! is a fleet of one: its member is the scenario itself, so a one-UAV planner gives today's
//! route.

use super::result::{Closest, FleetResult, MemberResult};
use super::run::{self as planners};
use super::{Member, check, loiter, timing};
use crate::error::{Error, Result};
use crate::executor::{NoObserver, Observer};
use crate::planner::{self, Guarantee, Outcome, PlanResult, Status, graph::Graph};
use crate::scenario::Scenario;
use crate::scenario::fleet::{FleetSpec, Objective};
use crate::world::World;
use std::time::Instant;

/// The fleet planners, with a line on each: the one place they are listed (`_core.FLEET_PLANNERS`
/// and the CLI read it). Any one-UAV planner (`planner::PLANNERS`) also plans a fleet, each
/// member alone, uncoordinated: the fleet checker then says what that costs.
pub static FLEET_PLANNERS: &[(&str, &str)] = &[
    (
        "prioritised",
        "the members one at a time, each by the exact search over space and time, clear of the \
         earlier members' timed routes (fast, not complete)",
    ),
    (
        "cbs",
        "conflict-based search over the exact space-time search: the fleet's optimum (the sum of \
         the lengths), the certificate of the others",
    ),
    (
        "colony",
        "one ant colony per member, coupled by the others' best timed routes as a reservation \
         mask in the step, then repaired and improved by the exact space-time search (takes \
         aco's parameters)",
    ),
];

/// Rounds of retiming at most: the speeds found from the routes, and the fleet planned again at
/// them, until they stay as they are.
const RETIME_ROUNDS: usize = 4;

/// True if `name` is a fleet planner.
pub fn is_fleet_planner(name: &str) -> bool {
    FLEET_PLANNERS.iter().any(|(n, _)| *n == name)
}

/// The members of `scenario` as the planners see them: each member's own scenario made into its
/// world (refused with the member's key when it breaks a rule), at its own speed. Bounded before
/// anything large is built: the members' set-ups together within `world::MAX_SETUP_TESTS` (each
/// member's lattice is marked for its own turn limit and clearance), and their worlds and exact
/// searches together within `world::MAX_PLAN_BYTES`, counted as each world is built, so that no
/// more than one world is built past the limit.
pub fn members(scenario: &Scenario) -> Result<Vec<Member>> {
    let scenarios = scenario.member_scenarios();
    check_setups(scenario, &scenarios)?;
    let mut members = Vec::with_capacity(scenarios.len());
    let mut bytes = 0u64;
    for (name, s, departure_s) in scenarios {
        let speed_kmh = s.uav.speed_kmh;
        let world = World::try_new(s)?;
        bytes += world_bytes(&world);
        check_fleet_memory(bytes, members.len() + 1, scenario)?;
        members.push(Member {
            name,
            world,
            departure_s,
            speed_kmh,
        });
    }
    Ok(members)
}

/// Refuses a fleet whose members' set-ups together would make more than
/// `world::MAX_SETUP_TESTS` exact tests (`world::check_setup`'s bound, summed over the members).
fn check_setups(scenario: &Scenario, scenarios: &[(String, Scenario, f64)]) -> Result<()> {
    let tests: u64 = scenarios
        .iter()
        .map(|(_, s, _)| {
            let dirs = crate::motion::directions(s.uav.headings).len();
            crate::motion::move_tests(s, dirs).max(crate::motion::move_tests(s, 8))
        })
        .fold(0u64, u64::saturating_add);
    if tests <= crate::world::MAX_SETUP_TESTS {
        return Ok(());
    }
    Err(Error::limit(
        &scenario.name,
        "member",
        format!(
            "the set-ups of {} members (marking the moves near {} radars and {} no-fly zones on \
             this {} x {} map, once per member) would make about {:.1e} tests together (limit \
             {:.0e}, about 10 s); use fewer members, fewer or smaller radars and zones, or a \
             coarser grid",
            scenarios.len(),
            scenario.radars.len(),
            scenario.no_fly.len(),
            scenario.map.cells[0],
            scenario.map.cells[1],
            tests as f64,
            crate::world::MAX_SETUP_TESTS as f64
        ),
    ))
}

/// What a member's world keeps (its lattice's two move masks per cell) and its exact search
/// would take, bytes.
fn world_bytes(world: &World) -> u64 {
    let cells = world.lattice().cell_count() as u64;
    let search = Graph::of(world.scenario()).map_or(0, |g| g.search_bytes(world));
    cells * 4 + search
}

/// Plans the fleet of `scenario` with `planner` (a fleet planner, or a one-UAV planner for each
/// member alone), with `parameters` (a JSON object; unknown keys refused), `seed`, reporting to
/// `observer`; with `certify` also `cbs`'s optimum and the gap to it.
pub fn plan(
    scenario: &Scenario,
    planner_name: &str,
    parameters: &serde_json::Value,
    seed: u64,
    observer: &mut dyn Observer,
    certify: bool,
) -> Result<FleetResult> {
    let started = Instant::now();
    if scenario.threat.risk() && !scenario.members.is_empty() {
        return Err(crate::error::Error::scenario(
            &scenario.name,
            "threat.mode",
            "a fleet does not plan in risk mode (mode = \"risk\") yet: set mode = \"forbid\", \
             or plan each member's scenario alone with `optimal`",
        ));
    }
    let spec = scenario.fleet.clone().unwrap_or_default();
    let mut members = members(scenario)?;
    let fleet_planner = is_fleet_planner(planner_name);
    let (parameters, guarantee) = if fleet_planner {
        let p = planners::FleetParams::from_json(planner_name, parameters)?;
        if let Some(colony) = &p.colony {
            // every member's colony within the limits `aco`'s would be held to
            for m in &members {
                crate::planner::Configured::check_limits(
                    colony,
                    &m.world,
                    &format!("planner `{planner_name}` for member `{}`", m.name),
                )?;
            }
        }
        (p.to_json(), Guarantee::Feasible)
    } else {
        let c = planner::configure(planner_name, parameters)?;
        for m in &members {
            c.check_limits(
                &m.world,
                &format!("planner `{planner_name}` for member `{}`", m.name),
            )?;
        }
        (c.parameters(), c.guarantee())
    };
    let mut warnings = Vec::new();
    let mut missed_window = false;
    // the speeds the arrival window asks, found from the routes at full speed and, where they
    // change, the fleet planned again at them (the timed routes depend on the speeds)
    let mut run = plan_members(
        &members,
        &spec,
        planner_name,
        &parameters,
        guarantee,
        seed,
        observer,
    )?;
    // A fleet planner's routes at the new speeds may differ from those the speeds were found
    // from (the colony's do, its walks being timed): then the speeds are found again from
    // them, up to `RETIME_ROUNDS` times, until they stay as they are.
    if let Some(window) = spec.arrival_window_s {
        for _ in 0..RETIME_ROUNDS {
            if !run.all_found() {
                break;
            }
            match retimed(&members, &run.results, &spec, window) {
                Ok(speeds) => {
                    let changed = members
                        .iter()
                        .zip(&speeds)
                        .any(|(m, &v)| (m.speed_kmh - v).abs() > 1e-12);
                    if !changed {
                        break;
                    }
                    for (m, v) in members.iter_mut().zip(speeds) {
                        m.speed_kmh = v;
                    }
                    if !fleet_planner {
                        break;
                    }
                    run = plan_members(
                        &members,
                        &spec,
                        planner_name,
                        &parameters,
                        guarantee,
                        seed,
                        observer,
                    )?;
                }
                Err(missed) => {
                    warnings.push(missed);
                    missed_window = true;
                    break;
                }
            }
        }
    }
    // Where slowing cannot meet the window, the early members loiter (whole turns of their
    // tightest circle) and the fleet is retimed with the longer routes. The fleet planners do
    // not plan around the turns yet: where they would bring two members closer than the
    // separation, the members do not loiter (the window stays missed, with a warning).
    let mut loitered: loiter::Loitered = vec![(0, None); members.len()];
    let mut unloitered = None;
    if let Some(window) = spec.arrival_window_s
        && missed_window
        && run.all_found()
    {
        let saved = (
            run.results.clone(),
            members.iter().map(|m| m.speed_kmh).collect::<Vec<_>>(),
            warnings.clone(),
        );
        let mut notes = Vec::new();
        loitered = loiter::loiter_early(
            &members,
            &mut run.results,
            &spec,
            window,
            guarantee,
            &mut notes,
        )?;
        if loitered.iter().any(|&(turns, _)| turns > 0) {
            let speeds = match retimed(&members, &run.results, &spec, window) {
                Ok(speeds) => {
                    warnings.clear();
                    speeds
                }
                Err(missed) => {
                    warnings = vec![missed];
                    members.iter().map(|m| m.speed_kmh).collect()
                }
            };
            for (m, v) in members.iter_mut().zip(speeds) {
                m.speed_kmh = v;
            }
            unloitered = Some(saved);
        }
        warnings.extend(notes);
    }
    let report = run.report.clone();
    let mut result = assemble(
        scenario,
        planner_name,
        seed,
        parameters.clone(),
        &spec,
        &members,
        run,
        warnings,
        &loitered,
    )?;
    if let Some((results, speeds, mut warnings)) = unloitered
        && fleet_planner
        && result.separation_violations > 0
    {
        for (m, v) in members.iter_mut().zip(speeds) {
            m.speed_kmh = v;
        }
        warnings.push(format!(
            "the loiter turns that would meet the arrival window bring two members closer than \
             fleet.separation_km ({} pair(s), least {:.2} km): planner `{planner_name}` does \
             not plan around loiter turns yet, so no member loiters",
            result.separation_violations,
            result.min_separation_km.unwrap_or(0.0)
        ));
        let none: loiter::Loitered = vec![(0, None); members.len()];
        result = assemble(
            scenario,
            planner_name,
            seed,
            parameters,
            &spec,
            &members,
            Run { results, report },
            warnings,
            &none,
        )?;
    }
    if let (Some(window), Some(spread)) = (spec.arrival_window_s, result.arrival_spread_s)
        && result.arrival_violations > 0
        && result.warnings.is_empty()
    {
        // the speeds met the window for routes that changed again with them (a colony's)
        result.warnings.push(format!(
            "the arrival window of {} s is missed by {:.1} s: planner `{planner_name}`'s routes \
             changed with the speeds in each of {RETIME_ROUNDS} rounds of retiming (plan with \
             more iterations, or with cbs or prioritised, whose routes do not change)",
            crate::error::num(window),
            spread - window
        ));
    }
    if fleet_planner && result.status == Status::Found && result.separation_violations > 0 {
        return Err(Error::Internal(format!(
            "planner `{planner_name}` promised a separation of {} km but the fleet checker \
             found {} pair(s) closer (least {:?} km)",
            spec.separation_km, result.separation_violations, result.min_separation_km
        )));
    }
    if certify {
        add_certificate(scenario, &mut result, seed)?;
    }
    result.elapsed_ms = started.elapsed().as_secs_f64() * 1e3;
    Ok(result)
}

/// What planning the members gave: their results, and the fleet planner's own report.
struct Run {
    results: Vec<PlanResult>,
    report: planners::Report,
}

impl Run {
    fn all_found(&self) -> bool {
        self.results.iter().all(|r| r.status == Status::Found)
    }
}

#[allow(clippy::too_many_arguments)]
fn plan_members(
    members: &[Member],
    spec: &FleetSpec,
    planner_name: &str,
    parameters: &serde_json::Value,
    guarantee: Guarantee,
    seed: u64,
    observer: &mut dyn Observer,
) -> Result<Run> {
    if !is_fleet_planner(planner_name) {
        let mut results = Vec::with_capacity(members.len());
        for m in members {
            results.push(planner::plan(
                &m.world,
                planner_name,
                parameters,
                seed,
                observer,
            )?);
        }
        return Ok(Run {
            results,
            report: planners::Report::default(),
        });
    }
    let started = Instant::now();
    let params = planners::FleetParams::from_json(planner_name, parameters)?;
    let planned = planners::run(planner_name, members, spec, &params, seed, observer)?;
    let elapsed_ms = started.elapsed().as_secs_f64() * 1e3;
    let mut results = Vec::with_capacity(members.len());
    for (m, route) in members.iter().zip(planned.routes) {
        let (waypoints, altitudes_m) = match route {
            Some(r) => (Some(r.waypoints), r.altitudes_m),
            None => (None, None),
        };
        let mut outcome = Outcome::of_route(waypoints, parameters.clone(), None);
        outcome.altitudes_m = altitudes_m;
        results.push(planner::measured(
            &m.world,
            planner_name,
            guarantee,
            seed,
            outcome,
            elapsed_ms,
        )?);
    }
    Ok(Run {
        results,
        report: planned.report,
    })
}

/// The speeds that put every arrival within the window, from the routes' checked lengths; or
/// the warning that says by how much no speed within `[min_speed_kmh, speed_kmh]` can.
fn retimed(
    members: &[Member],
    results: &[PlanResult],
    spec: &FleetSpec,
    window: f64,
) -> std::result::Result<Vec<f64>, String> {
    let paces: Vec<timing::Pace> = members
        .iter()
        .zip(results)
        .map(|(m, r)| {
            let full = m.world.scenario().uav.speed_kmh;
            timing::Pace {
                departure_s: m.departure_s,
                length_km: r.length_km.unwrap_or(0.0),
                speed_kmh: full,
                min_speed_kmh: spec.min_speed_kmh.unwrap_or(full),
            }
        })
        .collect();
    timing::retime(&paces, window)
        .map(|r| r.speeds_kmh)
        .map_err(|missed| {
            format!(
                "the arrival window of {} s is missed by {:.1} s: no speed between \
                 fleet.min_speed_kmh and each member's speed_kmh brings every member in within it \
                 (give a lower min_speed_kmh, later departures for the shorter routes, or a wider \
                 window)",
                crate::error::num(window),
                missed.by_s
            )
        })
}

/// Refuses a fleet whose first `counted` members' worlds and searches need `need` bytes, over
/// `world::MAX_PLAN_BYTES`.
fn check_fleet_memory(need: u64, counted: usize, scenario: &Scenario) -> Result<()> {
    if need > crate::world::MAX_PLAN_BYTES {
        let gib = |b: u64| b as f64 / f64::from(1u32 << 30);
        return Err(Error::limit(
            &scenario.name,
            "member",
            format!(
                "the worlds and exact searches of the fleet's members would need more than {:.1} \
                 GiB together ({counted} of its {} members counted; limit {:.0} GiB); use fewer \
                 members or a coarser grid",
                gib(need),
                scenario.members.len().max(1),
                gib(crate::world::MAX_PLAN_BYTES)
            ),
        ));
    }
    Ok(())
}

/// The fleet's result: every member's with its times from the fleet's start at its speed, and
/// the fleet checker's figures of them.
#[allow(clippy::too_many_arguments)]
fn assemble(
    scenario: &Scenario,
    planner_name: &str,
    seed: u64,
    parameters: serde_json::Value,
    spec: &FleetSpec,
    members: &[Member],
    run: Run,
    warnings: Vec<String>,
    loitered: &loiter::Loitered,
) -> Result<FleetResult> {
    let found = run.all_found();
    let mut out = Vec::with_capacity(members.len());
    for ((m, mut r), &(loiter_turns, loiter_at)) in members.iter().zip(run.results).zip(loitered) {
        let own = m.world.scenario().uav.speed_kmh;
        for t in &mut r.time_s {
            *t = m.departure_s + *t * own / m.speed_kmh;
        }
        out.push(MemberResult {
            name: m.name.clone(),
            departure_s: m.departure_s,
            speed_kmh: m.speed_kmh,
            loiter_turns,
            loiter_at,
            result: r,
        });
    }
    let figures = measure(&out, spec)?;
    let lengths: Vec<f64> = out.iter().filter_map(|m| m.result.length_km).collect();
    let cost_km = found.then(|| match spec.objective {
        Objective::Sum => lengths.iter().sum(),
        Objective::Max => lengths.iter().copied().fold(0.0, f64::max),
    });
    let feasible = found
        && out.iter().all(|m| m.result.feasible)
        && figures.separation_violations == 0
        && figures.arrival_violations == 0;
    Ok(FleetResult {
        scenario: scenario.name.clone(),
        planner: planner_name.to_string(),
        seed,
        parameters,
        status: if found { Status::Found } else { Status::NoPath },
        feasible,
        objective: spec.objective,
        cost_km,
        separation_km: spec.separation_km,
        arrival_window_s: spec.arrival_window_s,
        min_separation_km: figures.min_separation_km,
        closest: figures.closest,
        separation_violations: figures.separation_violations,
        arrival_spread_s: figures.arrival_spread_s,
        arrival_violations: figures.arrival_violations,
        termination: run.report.termination,
        lower_bound_km: run.report.lower_bound_km,
        nodes: run.report.nodes,
        labels: run.report.labels,
        optimal_cost_km: None,
        optimal_status: None,
        optimality_gap: None,
        optimal_lower_bound_km: None,
        elapsed_ms: 0.0,
        warnings,
        members: out,
    })
}

/// The fleet checker's figures of the members' routes and times.
struct Figures {
    min_separation_km: Option<f64>,
    closest: Option<Closest>,
    separation_violations: usize,
    arrival_spread_s: Option<f64>,
    arrival_violations: usize,
}

/// Measures the members' timed routes with the fleet checker, which reads nothing but their
/// points (km, 3D over terrain) and times.
fn measure(members: &[MemberResult], spec: &FleetSpec) -> Result<Figures> {
    let flown: Vec<&MemberResult> = members
        .iter()
        .filter(|m| m.result.status == Status::Found)
        .collect();
    let points: Vec<Vec<[f64; 3]>> = flown
        .iter()
        .map(|m| timing::result_positions_km(&m.result))
        .collect();
    let routes: Vec<check::TimedRoute> = flown
        .iter()
        .zip(&points)
        .map(|(m, p)| check::TimedRoute {
            name: &m.name,
            points_km: p,
            times_s: &m.result.time_s,
        })
        .collect();
    let c = check::check(&routes, spec.separation_km, spec.arrival_window_s)?;
    let closest = c.at.map(|at| {
        let [a, b] = at.members;
        let cell = |k: usize| flown[at.members[k]].result.cell_km;
        Closest {
            members: [flown[a].name.clone(), flown[b].name.clone()],
            time_s: at.time_s,
            points: [0, 1].map(|k| [at.points_km[k][0] / cell(k), at.points_km[k][1] / cell(k)]),
            altitudes_m: flown[a]
                .result
                .altitudes_m
                .as_ref()
                .map(|_| [at.points_km[0][2] * 1e3, at.points_km[1][2] * 1e3]),
            distance_km: at.distance_km,
        }
    });
    Ok(Figures {
        min_separation_km: c.min_separation_km,
        closest,
        separation_violations: c.separation_violations,
        arrival_spread_s: (flown.len() == members.len() && !flown.is_empty())
            .then_some(c.arrival_spread_s),
        arrival_violations: c.arrival_violations,
    })
}

/// Adds `cbs`'s optimum of the fleet's cost and the gap to it (`--certify`): the fleet planned
/// by `cbs` with its default limits, measured as every fleet result is.
fn add_certificate(scenario: &Scenario, result: &mut FleetResult, seed: u64) -> Result<()> {
    let optimum = plan(
        scenario,
        "cbs",
        &serde_json::json!({}),
        seed,
        &mut NoObserver,
        false,
    )?;
    match (optimum.termination, optimum.cost_km) {
        (None, Some(cost)) => {
            result.optimal_cost_km = Some(cost);
            result.optimal_status = Some("found".into());
            result.optimality_gap = result.cost_km.map(|c| c / cost - 1.0);
        }
        (None, None) => result.optimal_status = Some("no_path".into()),
        (Some(stopped), _) => {
            result.optimal_status = Some(format!("stopped ({stopped})"));
            result.optimal_lower_bound_km = optimum.lower_bound_km;
        }
    }
    Ok(())
}
