//! The fleet's space-time search and planners (`fleet::search`, `fleet::planners`): routes that
//! keep the separation (judged here by the tests' own exact least distance, `separation`,
//! independent of the planners' closest approach), `cbs` never dearer than `prioritised`, today's routes where nothing
//! couples the members, and the limits that stop them.

mod separation;
use antroute_core::executor::NoObserver;
use antroute_core::fleet::Member;
use antroute_core::fleet::planners::{self, FleetPlan, FleetRules, FleetStatus};
use antroute_core::fleet::search::{self, Budget, MemberSearch, Rules, Stop, TimedPath, approach};
use antroute_core::planner::graph::{Graph, optimum};
use antroute_core::space::StateSpace;
use antroute_core::{Scenario, World, planner};
use proptest::prelude::*;
use separation::least_separation_km;
use std::time::Instant;

/// A 16 x 16 open map of 1 km cells, 8 headings, 45 degree turns.
const OPEN: &str = "start = [0, 8]\ntarget = [15, 8]\n[map]\ncells = [16, 16]\ncell_km = 1.0\norigin = [0, 0]\n\
                    [uav]\nheadings = 8\nturn_limit_deg = 45\n";

/// 360 km/h: 0.1 km/s, 10 s a cell.
const SPEED: f64 = 360.0;

fn member_of(
    s: &Scenario,
    name: &str,
    start: [i64; 2],
    target: [i64; 2],
    departure_s: f64,
) -> Member {
    let mut s = s.clone();
    s.start = start;
    s.target = target;
    Member {
        name: name.to_string(),
        world: World::new(s),
        departure_s,
        speed_kmh: SPEED,
    }
}

fn open_member(name: &str, start: [i64; 2], target: [i64; 2], departure_s: f64) -> Member {
    let s = Scenario::from_toml_str(OPEN, "open.toml").unwrap();
    member_of(&s, name, start, target, departure_s)
}

fn go_on() -> impl FnMut() -> bool {
    || true
}

fn plan_prioritised(members: &[Member], separation_km: f64) -> FleetPlan {
    let mut go = go_on();
    let mut budget = Budget::new(None, &mut go);
    planners::prioritised(
        members,
        &FleetRules::new(separation_km),
        None,
        1,
        0,
        &mut budget,
    )
    .unwrap()
}

fn plan_cbs(members: &[Member], separation_km: f64) -> FleetPlan {
    let mut go = go_on();
    let mut budget = Budget::new(None, &mut go);
    planners::cbs(members, &FleetRules::new(separation_km), 2000, &mut budget).unwrap()
}

fn assert_keeps_separation(plan: &FleetPlan, separation_km: f64) {
    assert_eq!(plan.status, FleetStatus::Found);
    let least = least_separation_km(&plan.paths());
    assert!(
        least >= separation_km,
        "least separation {least} < {separation_km}"
    );
}

fn todays_optimal_waypoints(world: &World) -> Vec<[f64; 2]> {
    planner::plan(world, "optimal", &serde_json::json!({}), 0, &mut NoObserver)
        .unwrap()
        .waypoints
}

fn waypoints(plan: &FleetPlan, k: usize) -> Vec<[f64; 2]> {
    let route = &plan.members[k].as_ref().unwrap().route;
    route.waypoints.iter().map(|p| [p.x, p.y]).collect()
}

/// West to east and south to north through the middle of the open map at the same time.
fn crossing() -> Vec<Member> {
    vec![
        open_member("west", [0, 8], [15, 8], 0.0),
        open_member("south", [8, 0], [8, 15], 0.0),
    ]
}

#[test]
fn members_crossing_at_the_same_time_are_kept_apart_by_prioritised_and_cbs() {
    let members = crossing();
    let separation = 2.0;
    // alone, they pass the middle together
    let alone = plan_cbs(&members, 0.0);
    assert!(least_separation_km(&alone.paths()) < 0.5);
    let prioritised = plan_prioritised(&members, separation);
    let cbs = plan_cbs(&members, separation);
    assert_keeps_separation(&prioritised, separation);
    assert_keeps_separation(&cbs, separation);
    assert!(cbs.sum_cost.unwrap() <= prioritised.sum_cost.unwrap() + 1e-9);
    assert!(cbs.sum_cost.unwrap() > alone.sum_cost.unwrap());
    // the first member of prioritised planning flies its own optimum
    assert_eq!(
        waypoints(&prioritised, 0),
        todays_optimal_waypoints(&members[0].world)
    );
}

#[test]
fn with_separation_zero_each_member_gets_todays_optimal_route() {
    let members = crossing();
    for plan in [plan_prioritised(&members, 0.0), plan_cbs(&members, 0.0)] {
        assert_eq!(plan.status, FleetStatus::Found);
        for (k, m) in members.iter().enumerate() {
            assert_eq!(waypoints(&plan, k), todays_optimal_waypoints(&m.world));
        }
    }
}

#[test]
fn a_fleet_of_one_gets_todays_optimal_route_whatever_the_separation() {
    let members = vec![open_member("solo", [1, 2], [14, 12], 0.0)];
    let today = todays_optimal_waypoints(&members[0].world);
    for plan in [plan_prioritised(&members, 5.0), plan_cbs(&members, 5.0)] {
        assert_eq!(plan.status, FleetStatus::Found);
        assert_eq!(waypoints(&plan, 0), today);
        assert_eq!(plan.nodes, 1);
    }
}

#[test]
fn a_member_departing_after_the_other_has_passed_keeps_its_own_optimum() {
    // south leaves 150 s after west: west is 15 km on (at its target) when south starts
    let mut members = crossing();
    members[1].departure_s = 150.0;
    for plan in [plan_prioritised(&members, 2.0), plan_cbs(&members, 2.0)] {
        assert_keeps_separation(&plan, 2.0);
        for (k, m) in members.iter().enumerate() {
            assert_eq!(waypoints(&plan, k), todays_optimal_waypoints(&m.world));
        }
    }
}

#[test]
fn members_in_trail_on_one_route_keep_it_when_they_leave_far_enough_apart() {
    // the same route, the second 30 s (3 km) behind: apart by 3 km all along
    let members = vec![
        open_member("lead", [0, 8], [15, 8], 0.0),
        open_member("trail", [0, 8], [15, 8], 30.0),
    ];
    let today = todays_optimal_waypoints(&members[0].world);
    let plan = plan_cbs(&members, 2.0);
    assert_keeps_separation(&plan, 2.0);
    assert_eq!(waypoints(&plan, 0), today);
    assert_eq!(waypoints(&plan, 1), today);
    assert_eq!(plan.nodes, 1);
    // 10 s (1 km) behind is too close at the start itself, whatever either does
    let mut close = members;
    close[1].departure_s = 10.0;
    let prioritised = plan_prioritised(&close, 2.0);
    assert_eq!(prioritised.status, FleetStatus::Blocked { member: 1 });
}

#[test]
fn a_member_that_would_meet_a_reservation_head_on_detours_around_it_in_time() {
    // east flies west along y = 8 first; west, the other way, must step aside as they pass
    let members = vec![
        open_member("east", [15, 8], [0, 8], 0.0),
        open_member("west", [0, 8], [15, 8], 0.0),
    ];
    let plan = plan_prioritised(&members, 1.5);
    assert_keeps_separation(&plan, 1.5);
    let detour = plan.members[1].as_ref().unwrap().route.cost;
    assert!(detour > 15.0, "{detour}");
    let cbs = plan_cbs(&members, 1.5);
    assert_keeps_separation(&cbs, 1.5);
    assert!(cbs.sum_cost.unwrap() <= plan.sum_cost.unwrap() + 1e-9);
}

/// The least cost of a route of `member` clear of `reserved` at `separation_km`, by exhaustive
/// branch and bound over every state sequence of the flat lattice (no labels, no dominance).
fn brute_force_least_cost(
    member: &Member,
    reserved: &[TimedPath],
    separation_km: f64,
) -> Option<f64> {
    use antroute_core::planner::lattice_search::LatticeSpace;
    let world = &member.world;
    let space = LatticeSpace::new(world, None).unwrap();
    let cell_km = world.scenario().map.cell_km;
    let radius = separation_km + search::SEPARATION_SLACK_KM;
    let pos = |cell: usize| {
        let p = world.lattice().point(cell);
        [p.x * cell_km, p.y * cell_km, 0.0]
    };
    #[allow(clippy::too_many_arguments)]
    fn dfs(
        space: &LatticeSpace<'_>,
        member: &Member,
        pos: &dyn Fn(usize) -> [f64; 3],
        reserved: &[TimedPath],
        radius: f64,
        state: Option<usize>,
        (g, flown, a): (f64, f64, [f64; 3]),
        best: &mut f64,
    ) {
        if let Some(s) = state
            && space.is_goal(s)
        {
            *best = best.min(g);
            return;
        }
        let mut out = Vec::new();
        match state {
            None => space.start_states(&mut out),
            Some(s) => space.successors(s, &mut out),
        }
        let ta = member.departure_s + flown / member.speed_kmh * 3600.0;
        for (next, cost) in out {
            let gb = g + cost;
            if gb + space.lower_bound(next) >= *best - 1e-12 {
                continue;
            }
            let b = pos(space.cell(next));
            let d = ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2)).sqrt();
            let tb = member.departure_s + (flown + d) / member.speed_kmh * 3600.0;
            if reserved
                .iter()
                .any(|r| approach::leg_conflicts((a, ta), (b, tb), r, radius))
            {
                continue;
            }
            dfs(
                space,
                member,
                pos,
                reserved,
                radius,
                Some(next),
                (gb, flown + d, b),
                best,
            );
        }
    }
    let start = pos(world.start_index());
    // routes at most 1.6 times the straight line: enough for the detours here
    let mut best = space.start_lower_bound() * 1.6;
    dfs(
        &space,
        member,
        &pos,
        reserved,
        radius,
        None,
        (0.0, 0.0, start),
        &mut best,
    );
    best.is_finite()
        .then_some(best)
        .filter(|&b| b < space.start_lower_bound() * 1.6)
}

#[test]
fn the_label_search_finds_the_least_cost_that_exhaustive_search_finds() {
    // an 8 x 8 map; a reservation crossing the member's straight route at several times
    let text = "start = [0, 4]\ntarget = [7, 4]\n[map]\ncells = [8, 8]\ncell_km = 1.0\norigin = [0, 0]\n\
                [uav]\nheadings = 8\nturn_limit_deg = 45\n";
    let s = Scenario::from_toml_str(text, "small.toml").unwrap();
    let member = member_of(&s, "m", [0, 4], [7, 4], 0.0);
    let graph = Graph::of(member.world.scenario()).unwrap();
    for (k, depart) in [0.0, 10.0, 25.0, 40.0, 60.0].into_iter().enumerate() {
        // south to north along x = 3 or 4, at 0.1 km/s
        let x = 3.0 + (k % 2) as f64;
        let reserved = vec![TimedPath {
            points_km: vec![[x, 0.0, 0.0], [x, 7.0, 0.0]],
            times_s: vec![depart, depart + 70.0],
        }];
        let mut go = go_on();
        let mut budget = Budget::new(None, &mut go);
        let to_go = search::to_go(&member, &graph, search::TO_GO_BYTES, &mut budget)
            .unwrap()
            .unwrap();
        // the cost to go from the start is the unconstrained optimum; none within 0 bytes
        assert!((to_go.start_cost() - todays_optimal_cost(&member)).abs() < 1e-9);
        assert_eq!(
            search::to_go(&member, &graph, 0, &mut budget).unwrap(),
            None
        );
        let expected = brute_force_least_cost(&member, &reserved, 1.2);
        // bounded by the space's own bound, and by the exact cost to go
        for to_go in [None, Some(&to_go)] {
            let rules = Rules {
                reservations: &reserved,
                separation_km: 1.2,
                to_go,
                ..Rules::none()
            };
            let found = search::search(&member, &graph, &rules, &mut budget).unwrap();
            match found {
                MemberSearch::Found(p) => {
                    let e = expected.unwrap_or_else(|| panic!("case {k}: brute force found none"));
                    assert!(
                        (p.route.cost - e).abs() < 1e-9,
                        "case {k}: {} vs {e}",
                        p.route.cost
                    );
                    assert!(least_separation_km(&[&p.path, &reserved[0]]) >= 1.2);
                }
                other => assert_eq!(expected, None, "case {k}: {other:?}"),
            }
        }
    }
}

/// Every route of `member` of cost below `bound`, timed (exhaustive, over the flat lattice).
fn every_route_below(member: &Member, bound: f64) -> Vec<search::Planned> {
    use antroute_core::geom::Point;
    use antroute_core::planner::graph::Route;
    use antroute_core::planner::lattice_search::LatticeSpace;
    let space = LatticeSpace::new(&member.world, None).unwrap();
    let mut out = Vec::new();
    let mut stack: Vec<(Option<usize>, f64, Vec<usize>)> = vec![(None, 0.0, Vec::new())];
    while let Some((state, g, states)) = stack.pop() {
        if let Some(s) = state
            && space.is_goal(s)
        {
            let waypoints: Vec<Point> = space.waypoints(&states);
            let route = Route {
                waypoints,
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

#[test]
fn cbs_finds_the_least_sum_of_costs_that_exhaustive_search_over_route_pairs_finds() {
    let text = "start = [0, 3]\ntarget = [6, 3]\n[map]\ncells = [7, 7]\ncell_km = 1.0\norigin = [0, 0]\n\
                [uav]\nheadings = 8\nturn_limit_deg = 45\n";
    let s = Scenario::from_toml_str(text, "seven.toml").unwrap();
    let cases = [
        // crossing at the same time, head on, crossing with the second a little later
        ([0, 3], [6, 3], 0.0, [3, 0], [3, 6], 0.0, 1.5),
        ([0, 3], [6, 3], 0.0, [6, 3], [0, 3], 0.0, 1.2),
        ([0, 3], [6, 3], 0.0, [3, 0], [3, 6], 5.0, 2.0),
        ([0, 0], [6, 6], 0.0, [0, 6], [6, 0], 0.0, 1.5),
    ];
    for (k, &(a0, a1, da, b0, b1, db, separation)) in cases.iter().enumerate() {
        let members = vec![
            member_of(&s, "a", a0, a1, da),
            member_of(&s, "b", b0, b1, db),
        ];
        let cbs = plan_cbs(&members, separation);
        let bound = [0, 1].map(|m| todays_optimal_cost(&members[m]) + 3.0);
        let (ra, rb) = (
            every_route_below(&members[0], bound[0]),
            every_route_below(&members[1], bound[1]),
        );
        let radius = separation + search::SEPARATION_SLACK_KM;
        let mut best = f64::INFINITY;
        for p in &ra {
            for q in &rb {
                let sum = p.route.cost + q.route.cost;
                if sum < best && approach::first_conflict(&p.path, &q.path, radius).is_none() {
                    best = sum;
                }
            }
        }
        assert!(best.is_finite(), "case {k}: no pair within the bound");
        assert_eq!(cbs.status, FleetStatus::Found, "case {k}");
        let found = cbs.sum_cost.unwrap();
        assert!(
            (found - best).abs() < 1e-9,
            "case {k}: cbs {found} vs exhaustive {best}"
        );
        assert_keeps_separation(&cbs, separation);
    }
}

fn todays_optimal_cost(member: &Member) -> f64 {
    let graph = Graph::of(member.world.scenario()).unwrap();
    optimum(&member.world, &graph, || true)
        .unwrap()
        .route()
        .unwrap()
        .cost
}

#[test]
fn cbs_stops_at_max_nodes_with_the_cheapest_open_cost_as_its_lower_bound() {
    let members = crossing();
    let alone = plan_cbs(&members, 0.0).sum_cost.unwrap();
    let mut go = go_on();
    let mut budget = Budget::new(None, &mut go);
    let plan = planners::cbs(&members, &FleetRules::new(2.0), 1, &mut budget).unwrap();
    assert_eq!(
        plan.status,
        FleetStatus::Stopped {
            stop: Stop::MaxNodes,
            lower_bound: Some(alone),
            nodes: 1
        }
    );
    assert_eq!(Stop::MaxNodes.key(), "max_nodes");
    assert!(plan.members.iter().all(Option::is_none));
    let e = planners::cbs(&members, &FleetRules::new(2.0), 0, &mut budget).unwrap_err();
    assert_eq!(
        e.to_string(),
        "parameter `max_nodes`: must be at least 1, got 0"
    );
}

#[test]
fn the_label_limit_a_passed_deadline_and_a_stop_request_each_stop_the_planners() {
    let members = crossing();
    let rules = FleetRules {
        max_labels: 50,
        ..FleetRules::new(2.0)
    };
    let mut go = go_on();
    let mut budget = Budget::new(None, &mut go);
    let plan = planners::prioritised(&members, &rules, None, 1, 0, &mut budget).unwrap();
    assert!(
        matches!(
            plan.status,
            FleetStatus::Stopped {
                stop: Stop::MaxLabels,
                ..
            }
        ),
        "{:?}",
        plan.status
    );
    let mut budget = Budget::new(Some(Instant::now()), &mut go);
    let plan = planners::cbs(&members, &FleetRules::new(2.0), 100, &mut budget).unwrap();
    assert!(
        matches!(
            plan.status,
            FleetStatus::Stopped {
                stop: Stop::TimeLimit,
                ..
            }
        ),
        "{:?}",
        plan.status
    );
    let mut never = || false;
    let mut budget = Budget::new(None, &mut never);
    let plan = planners::cbs(&members, &FleetRules::new(2.0), 100, &mut budget).unwrap();
    assert!(
        matches!(
            plan.status,
            FleetStatus::Stopped {
                stop: Stop::Interrupted,
                ..
            }
        ),
        "{:?}",
        plan.status
    );
}

#[test]
fn prioritised_refuses_an_order_that_is_not_a_permutation_and_tries_seeded_orders() {
    let members = crossing();
    let mut go = go_on();
    let mut budget = Budget::new(None, &mut go);
    let rules = FleetRules::new(2.0);
    let e =
        planners::prioritised(&members, &rules, Some(vec![0, 0]), 1, 0, &mut budget).unwrap_err();
    assert_eq!(
        e.to_string(),
        "parameter `order`: must list every member index 0..2 once, got [0, 0]"
    );
    let reversed =
        planners::prioritised(&members, &rules, Some(vec![1, 0]), 1, 0, &mut budget).unwrap();
    assert_eq!(reversed.order, vec![1, 0]);
    assert_eq!(
        waypoints(&reversed, 1),
        todays_optimal_waypoints(&members[1].world)
    );
    let seeded = || {
        let mut go = go_on();
        let mut budget = Budget::new(None, &mut go);
        planners::prioritised(&members, &rules, None, 4, 7, &mut budget).unwrap()
    };
    let both = seeded();
    // two members have two orders: both tried, the cheaper kept
    assert_eq!(both.nodes, 2);
    let one = planners::prioritised(&members, &rules, None, 1, 0, &mut budget).unwrap();
    assert!(both.cost.unwrap() <= one.cost.unwrap().min(reversed.cost.unwrap()));
    assert_eq!(seeded(), both);
}

#[test]
fn over_generated_terrain_two_members_meeting_head_on_keep_the_separation_in_3d() {
    // a 16 x 16 terrain of 1 km cells under peaks; the second member flies the first's route
    // the other way, so that alone they meet on it
    let s = antroute_core::generate::generate_terrain(16, (0, 0), 3).unwrap();
    let members = vec![
        member_of(&s, "out", s.start, s.target, 0.0),
        member_of(&s, "back", s.target, s.start, 0.0),
    ];
    let separation = 1.0;
    let alone = plan_cbs(&members, 0.0);
    assert!(least_separation_km(&alone.paths()) < separation);
    let plan = plan_prioritised(&members, separation);
    assert_keeps_separation(&plan, separation);
    assert!(
        plan.members[0]
            .as_ref()
            .unwrap()
            .route
            .altitudes_m
            .is_some()
    );
    // the first member's route is its own optimum
    let graph = Graph::of(members[0].world.scenario()).unwrap();
    let own = optimum(&members[0].world, &graph, || true)
        .unwrap()
        .route()
        .unwrap();
    assert_eq!(plan.members[0].as_ref().unwrap().route, own);
}

fn open_cell() -> impl Strategy<Value = [i64; 2]> {
    [1i64..15, 1i64..15]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 6, ..ProptestConfig::default() })]

    #[test]
    fn cbs_is_never_dearer_than_prioritised_and_both_keep_the_separation(
        ends in proptest::collection::vec((open_cell(), open_cell(), 0u32..4), 2..=3),
        separation in 1.0f64..2.5,
    ) {
        let members: Vec<Member> = ends
            .iter()
            .enumerate()
            .filter(|(_, (a, b, _))| (a[0] - b[0]).abs() + (a[1] - b[1]).abs() >= 4)
            .map(|(k, &(a, b, d))| open_member(&format!("m{k}"), a, b, f64::from(d) * 20.0))
            .collect();
        prop_assume!(members.len() >= 2);
        let prioritised = plan_prioritised(&members, separation);
        let cbs = plan_cbs(&members, separation);
        if prioritised.status == FleetStatus::Found {
            prop_assert!(least_separation_km(&prioritised.paths()) >= separation);
            let cost = prioritised.sum_cost.unwrap();
            // cbs's optimum, or where it stopped at max_nodes its lower bound, is no dearer
            match cbs.status {
                FleetStatus::Found => prop_assert!(cbs.sum_cost.unwrap() <= cost + 1e-9),
                FleetStatus::Stopped { stop: Stop::MaxNodes, lower_bound: Some(bound), .. } => {
                    prop_assert!(bound <= cost + 1e-9)
                }
                other => prop_assert!(false, "cbs ended {:?}", other),
            }
        }
        if cbs.status == FleetStatus::Found {
            prop_assert!(least_separation_km(&cbs.paths()) >= separation);
        }
    }
}

#[test]
fn a_stop_past_the_deadline_is_the_time_limit_and_one_before_it_an_interruption() {
    use std::time::Duration;
    // the closure stops the run (as `executor::Rounds` does at the deadline, or on Ctrl-C)
    let mut stop = || false;
    let past = Instant::now() - Duration::from_millis(5);
    let mut budget = Budget::new(Some(past), &mut stop);
    assert!(!budget.tick());
    assert_eq!(budget.stopped(), Some(Stop::TimeLimit));
    let mut stop = || false;
    let later = Instant::now() + Duration::from_secs(3600);
    let mut budget = Budget::new(Some(later), &mut stop);
    assert!(!budget.tick());
    assert_eq!(budget.stopped(), Some(Stop::Interrupted));
}
