//! Random fleets (`antroute generate --members N`): a generated scenario's UAV made into `N`
//! members, their starts near the scenario's start and their targets near its target, no two
//! closer than two cells, each with a route of its own proven by the exact search, and the
//! members one cell apart in flight.

use crate::error::{Error, Result};
use crate::planner::graph::{Graph, optimum};
use crate::scenario::Scenario;
use crate::scenario::fleet::{FleetSpec, MemberSpec, Objective};
use crate::world::World;
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64Mcg;

/// Attempts at placing a fleet before giving up.
const ATTEMPTS: usize = 200;

/// `base` (a scenario of one UAV) as a fleet of `members` UAVs, `seed` choosing their places:
/// member k is `uav-k`, `[fleet] separation_km` is one cell and the objective the sum of lengths.
/// The same arguments give the same fleet.
pub fn with_members(base: &Scenario, members: usize, seed: u64) -> Result<Scenario> {
    let most = crate::scenario::fleet::MAX_MEMBERS;
    if !(1..=most).contains(&members) {
        return Err(Error::parameter(
            "members",
            format!("must be in [1, {most}], got {members}"),
        ));
    }
    let mut rng = Pcg64Mcg::seed_from_u64(seed ^ 0x006d_656d_6265_7273);
    let near = |rng: &mut Pcg64Mcg, at: [i64; 2], placed: &[[i64; 2]]| -> Option<[i64; 2]> {
        // the first members at the given place, then within a square growing with the fleet
        let reach = 2 + 2 * (members as f64).sqrt().ceil() as i64;
        for _ in 0..100 {
            let p = if placed.is_empty() {
                at
            } else {
                [
                    at[0] + rng.random_range(-reach..=reach),
                    at[1] + rng.random_range(-reach..=reach),
                ]
            };
            let apart = placed
                .iter()
                .all(|q| (q[0] - p[0]).abs().max((q[1] - p[1]).abs()) >= 2);
            if apart && base.map.contains(p) {
                return Some(p);
            }
        }
        None
    };
    'attempt: for _ in 0..ATTEMPTS {
        let (mut starts, mut targets) = (Vec::new(), Vec::new());
        for _ in 0..members {
            let (Some(s), Some(t)) = (
                near(&mut rng, base.start, &starts),
                near(&mut rng, base.target, &targets),
            ) else {
                continue 'attempt;
            };
            starts.push(s);
            targets.push(t);
        }
        let mut fleet = base.clone();
        fleet.name = format!("{}-fleet{members}", base.name);
        fleet.description = format!("{}; a fleet of {members}", base.description);
        fleet.fleet = Some(FleetSpec {
            separation_km: base.map.cell_km,
            arrival_window_s: None,
            objective: Objective::Sum,
            min_speed_kmh: None,
        });
        fleet.members = (0..members)
            .map(|k| MemberSpec {
                start: Some(starts[k]),
                target: Some(targets[k]),
                ..MemberSpec::named(format!("uav-{}", k + 1))
            })
            .collect();
        if fleet.validate("generated").is_err() {
            continue;
        }
        // every member has a route of its own (the exact search proves it)
        for (_, member, _) in fleet.member_scenarios() {
            let world = World::new(member);
            let Ok(graph) = Graph::of(world.scenario()) else {
                continue 'attempt;
            };
            if !matches!(
                optimum(&world, &graph, || true),
                Ok(crate::planner::graph::Optimum::Found(_))
            ) {
                continue 'attempt;
            }
        }
        return Ok(fleet);
    }
    Err(Error::parameter(
        "members",
        format!(
            "found no place for {members} members with a route each near the start and target \
             of `{}` in {ATTEMPTS} attempts; ask for fewer members or a larger map",
            base.name
        ),
    ))
}
