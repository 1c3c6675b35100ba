//! The joint search of a group of members (`fleet::search::group_search`, conflict-based
//! search's meta-agents) against exhaustive search over route tuples, and `cbs` with meta-agents
//! proving `fleet-four-threats` (separation judged here by the tests' own exact least distance,
//! `separation`, independent of the planners' closest approach).

mod separation;
use antroute_core::fleet::planners::{self, FleetRules, FleetStatus};
use antroute_core::fleet::search::{
    self, Budget, Constraint, GroupSearch, Place, Rules, TimedPath, ToGo, approach,
};
use antroute_core::fleet::{Member, plan};
use antroute_core::planner::graph::{Graph, Route, optimum};
use antroute_core::planner::lattice_search::LatticeSpace;
use antroute_core::space::StateSpace;
use antroute_core::{Scenario, World, presets};
use separation::least_separation_km;

/// A 7 x 7 open map of 1 km cells, 8 headings, 45 degree turns, at 360 km/h (10 s a cell).
const SEVEN: &str = "start = [0, 3]\ntarget = [6, 3]\n[map]\ncells = [7, 7]\ncell_km = 1.0\n\
                     origin = [0, 0]\n[uav]\nheadings = 8\nturn_limit_deg = 45\n";

fn member(name: &str, start: [i64; 2], target: [i64; 2], departure_s: f64) -> Member {
    let mut s = Scenario::from_toml_str(SEVEN, "seven.toml").unwrap();
    s.start = start;
    s.target = target;
    Member {
        name: name.to_string(),
        world: World::new(s),
        departure_s,
        speed_kmh: 360.0,
    }
}

/// Every route of `member` cheaper than `bound`, with its timed path.
fn every_route_below(member: &Member, bound: f64) -> Vec<search::Planned> {
    let space = LatticeSpace::new(&member.world, None).unwrap();
    let mut out = Vec::new();
    let mut stack: Vec<(Option<usize>, f64, Vec<usize>)> = vec![(None, 0.0, Vec::new())];
    while let Some((state, g, states)) = stack.pop() {
        if let Some(s) = state
            && space.is_goal(s)
        {
            let route = Route {
                waypoints: space.waypoints(&states),
                altitudes_m: None,
                cost: g,
            };
            out.push(search::planned(member, route));
            continue;
        }
        let mut next = Vec::new();
        match state {
            None => space.start_states(&mut next),
            Some(s) => space.successors(s, &mut next),
        }
        for (b, c) in next {
            if g + c + space.lower_bound(b) < bound {
                let mut path = states.clone();
                path.push(b);
                stack.push((Some(b), g + c, path));
            }
        }
    }
    out
}

fn alone_cost(member: &Member) -> f64 {
    let graph = Graph::of(member.world.scenario()).unwrap();
    optimum(&member.world, &graph, || true)
        .unwrap()
        .route()
        .unwrap()
        .cost
}

/// The joint search of `members` at `separation`, bounded by their costs to go.
fn joint(members: &[&Member], separation: f64, constraints: &[Vec<Constraint>]) -> GroupSearch {
    let graphs: Vec<Graph> = members
        .iter()
        .map(|m| Graph::of(m.world.scenario()).unwrap())
        .collect();
    let mut go = || true;
    let mut budget = Budget::new(None, &mut go);
    let to_go: Vec<Option<ToGo>> = (0..members.len())
        .map(|k| search::to_go(members[k], &graphs[k], u64::MAX, &mut budget).unwrap())
        .collect();
    let rules: Vec<Rules<'_>> = (0..members.len())
        .map(|k| Rules {
            separation_km: separation,
            constraints: &constraints[k],
            to_go: to_go[k].as_ref(),
            ..Rules::none()
        })
        .collect();
    let graph_refs: Vec<&Graph> = graphs.iter().collect();
    let rule_refs: Vec<&Rules<'_>> = rules.iter().collect();
    search::group_search(members, &graph_refs, &rule_refs, separation, &mut budget)
        .unwrap()
        .0
}

/// The least sum of costs over route tuples (each below its bound) that keep the separation.
fn exhaustive(routes: &[Vec<search::Planned>], radius: f64) -> f64 {
    fn go(
        routes: &[Vec<search::Planned>],
        chosen: &mut Vec<usize>,
        sum: f64,
        best: &mut f64,
        radius: f64,
    ) {
        let k = chosen.len();
        if k == routes.len() {
            *best = best.min(sum);
            return;
        }
        for (r, p) in routes[k].iter().enumerate() {
            if sum + p.route.cost >= *best {
                continue;
            }
            let clear = chosen.iter().enumerate().all(|(m, &q)| {
                approach::first_conflict(&routes[m][q].path, &p.path, radius).is_none()
            });
            if clear {
                chosen.push(r);
                go(routes, chosen, sum + p.route.cost, best, radius);
                chosen.pop();
            }
        }
    }
    let mut best = f64::INFINITY;
    go(routes, &mut Vec::new(), 0.0, &mut best, radius);
    best
}

fn found_sum(found: &GroupSearch) -> (f64, Vec<TimedPath>) {
    match found {
        GroupSearch::Found(plans) => (
            plans.iter().map(|p| p.route.cost).sum(),
            plans.iter().map(|p| p.path.clone()).collect(),
        ),
        other => panic!("the joint search ended {other:?}"),
    }
}

#[test]
fn the_joint_search_of_two_finds_the_least_sum_of_costs_that_exhaustive_search_finds() {
    let cases = [
        // crossing at the same time, head on, crossing with the second a little later, diagonals
        ([0, 3], [6, 3], 0.0, [3, 0], [3, 6], 0.0, 1.5),
        ([0, 3], [6, 3], 0.0, [6, 3], [0, 3], 0.0, 1.2),
        ([0, 3], [6, 3], 0.0, [3, 0], [3, 6], 5.0, 2.0),
        ([0, 0], [6, 6], 0.0, [0, 6], [6, 0], 0.0, 1.5),
    ];
    for (k, &(a0, a1, da, b0, b1, db, separation)) in cases.iter().enumerate() {
        let (a, b) = (member("a", a0, a1, da), member("b", b0, b1, db));
        let routes = [&a, &b].map(|m| every_route_below(m, alone_cost(m) + 3.0));
        let best = exhaustive(&routes, separation + search::SEPARATION_SLACK_KM);
        assert!(best.is_finite(), "case {k}: no pair within the bound");
        let (sum, paths) = found_sum(&joint(&[&a, &b], separation, &[vec![], vec![]]));
        assert!(
            (sum - best).abs() < 1e-9,
            "case {k}: joint {sum} vs exhaustive {best}"
        );
        let paths: Vec<&TimedPath> = paths.iter().collect();
        assert!(least_separation_km(&paths) >= separation, "case {k}");
    }
}

#[test]
fn the_joint_search_of_three_finds_the_least_sum_of_costs_that_exhaustive_search_finds() {
    let members = [
        member("west", [0, 3], [6, 3], 0.0),
        member("south", [3, 0], [3, 6], 0.0),
        member("diagonal", [0, 0], [6, 6], 3.0),
    ];
    let separation = 1.5;
    let routes: Vec<Vec<search::Planned>> = members
        .iter()
        .map(|m| every_route_below(m, alone_cost(m) + 2.5))
        .collect();
    let best = exhaustive(&routes, separation + search::SEPARATION_SLACK_KM);
    assert!(best.is_finite(), "no triple within the bound");
    let refs: Vec<&Member> = members.iter().collect();
    let (sum, paths) = found_sum(&joint(&refs, separation, &[vec![], vec![], vec![]]));
    assert!(
        (sum - best).abs() < 1e-9,
        "joint {sum} vs exhaustive {best}"
    );
    let paths: Vec<&TimedPath> = paths.iter().collect();
    assert!(least_separation_km(&paths) >= separation);
}

#[test]
fn the_joint_search_keeps_each_members_constraints() {
    // b may not be at the middle cell in the first 100 s: it goes round it, and the pair's sum
    // is the least over the routes that keep that too
    let (a, b) = (
        member("a", [0, 3], [6, 3], 0.0),
        member("b", [3, 0], [3, 6], 0.0),
    );
    let lattice = b.world.lattice();
    let middle = Constraint {
        from: None,
        to: Place::new(lattice.index([3, 3]), 0.0),
        t0_s: 0.0,
        t1_s: 100.0,
    };
    let separation = 1.5;
    let routes = [
        every_route_below(&a, alone_cost(&a) + 3.0),
        every_route_below(&b, alone_cost(&b) + 3.0)
            .into_iter()
            .filter(|p| p.places.iter().all(|&place| place != middle.to))
            .collect(),
    ];
    let best = exhaustive(&routes, separation + search::SEPARATION_SLACK_KM);
    let found = joint(&[&a, &b], separation, &[vec![], vec![middle]]);
    let GroupSearch::Found(plans) = &found else {
        panic!("{found:?}")
    };
    assert!(plans[1].places.iter().all(|&place| place != middle.to));
    let (sum, _) = found_sum(&found);
    assert!(
        (sum - best).abs() < 1e-9,
        "joint {sum} vs exhaustive {best}"
    );
}

#[test]
fn cbs_proves_fleet_four_threats_at_the_cost_of_prioritised_best_order() {
    let scenario = presets::preset("fleet-four-threats").unwrap();
    let members = plan::members(&scenario).unwrap();
    let separation = scenario.fleet.as_ref().unwrap().separation_km;
    let rules = FleetRules::new(separation);
    let mut go = || true;
    let mut budget = Budget::new(None, &mut go);
    let cbs = planners::cbs(&members, &rules, planners::DEFAULT_MAX_NODES, &mut budget).unwrap();
    assert_eq!(cbs.status, FleetStatus::Found);
    let sum = cbs.sum_cost.unwrap();
    // every order of the four (24), the cheapest: the best known, 440.13 km (3 km cells)
    let mut go = || true;
    let mut budget = Budget::new(None, &mut go);
    let best_order = planners::prioritised(&members, &rules, None, 24, 0, &mut budget).unwrap();
    let prioritised = best_order.sum_cost.unwrap();
    assert!(
        sum <= prioritised + 1e-9,
        "cbs {sum} vs prioritised {prioritised}"
    );
    assert!((sum * 3.0 - 440.13).abs() < 0.005, "{}", sum * 3.0);
    assert!(least_separation_km(&cbs.paths()) >= separation);
}
