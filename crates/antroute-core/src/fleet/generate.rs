//! Random fleets (`antroute generate --members N`): a generated scenario's UAV made into `N`
//! members, their starts near the scenario's start and their targets near its target, no two
//! closer than two cells, each with a route of its own proven by the exact search, and the
//! members one cell apart in flight.

use crate::error::{Error, Result};
use crate::planner::graph::{Graph, Optimum, optimum};
use crate::scenario::Scenario;
use crate::scenario::fleet::{FleetSpec, MemberSpec, Objective};
use crate::world::World;
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64Mcg;

/// Attempts at placing a member before giving up.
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
    // the first member at the scenario's start and target, the others within a square growing
    // with the fleet, two cells from every member placed, each with a route of its own
    let reach = 2 + 2 * (members as f64).sqrt().ceil() as i64;
    let apart = |p: [i64; 2], placed: &[[i64; 2]]| {
        placed
            .iter()
            .all(|q| (q[0] - p[0]).abs().max((q[1] - p[1]).abs()) >= 2)
    };
    let (mut starts, mut targets): (Vec<[i64; 2]>, Vec<[i64; 2]>) = (Vec::new(), Vec::new());
    for k in 0..members {
        let mut placed = false;
        for _ in 0..ATTEMPTS {
            let mut jitter = |at: [i64; 2]| {
                if k == 0 {
                    at
                } else {
                    [
                        at[0] + rng.random_range(-reach..=reach),
                        at[1] + rng.random_range(-reach..=reach),
                    ]
                }
            };
            let (s, t) = (jitter(base.start), jitter(base.target));
            if !(apart(s, &starts) && apart(t, &targets)) {
                continue;
            }
            if has_route(base, s, t) {
                starts.push(s);
                targets.push(t);
                placed = true;
                break;
            }
            if k == 0 {
                break;
            }
        }
        if !placed {
            break;
        }
    }
    if starts.len() == members {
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
        fleet.validate("generated")?;
        return Ok(fleet);
    }
    Err(Error::parameter(
        "members",
        format!(
            "found no place for {members} members with a route each near the start and target \
             of `{}` in {ATTEMPTS} attempts a member; ask for fewer members or a larger map",
            base.name
        ),
    ))
}

/// True if `base` with its start and target at `start` and `target` is a valid scenario with a
/// route (the exact search proves it).
fn has_route(base: &Scenario, start: [i64; 2], target: [i64; 2]) -> bool {
    let mut one = base.clone();
    one.start = start;
    one.target = target;
    if one.validate("generated").is_err() {
        return false;
    }
    let world = World::new(one);
    let Ok(graph) = Graph::of(world.scenario()) else {
        return false;
    };
    matches!(optimum(&world, &graph, || true), Ok(Optimum::Found(_)))
}
