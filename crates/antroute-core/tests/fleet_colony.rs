//! The fleet's colony (`fleet::planners::colony`): one ant colony per member coupled by a
//! reservation mask, its repair and improvement. Separation is judged here by the tests' own
//! exact least distance (`separation`), independent of the planners' closest approach and of the
//! fleet checker.

mod separation;
use antroute_core::executor::NoObserver;
use antroute_core::fleet::Member;
use antroute_core::fleet::check::{TimedRoute, check};
use antroute_core::fleet::planners::{
    self, ColonyBounds, ColonyWork, FleetPlan, FleetRules, FleetStatus, ReservationMask,
};
use antroute_core::fleet::search::{Budget, SEPARATION_SLACK_KM, Stop, approach};
use antroute_core::planner::aco::{AcoParams, StepMask};
use antroute_core::{Scenario, World, planner, presets};
use proptest::prelude::*;
use rand::{RngExt, SeedableRng};
use separation::least_separation_km;

/// A 16 x 16 open map of 1 km cells, 8 headings, 45 degree turns.
const OPEN: &str = "start = [0, 8]\ntarget = [15, 8]\n[map]\ncells = [16, 16]\ncell_km = 1.0\norigin = [0, 0]\n\
                    [uav]\nheadings = 8\nturn_limit_deg = 45\n";

/// 360 km/h: 0.1 km/s, 10 s a cell.
const SPEED: f64 = 360.0;

fn open_member(name: &str, start: [i64; 2], target: [i64; 2], departure_s: f64) -> Member {
    let mut s = Scenario::from_toml_str(OPEN, "open.toml").unwrap();
    s.start = start;
    s.target = target;
    Member {
        name: name.to_string(),
        world: World::new(s),
        departure_s,
        speed_kmh: SPEED,
    }
}

/// West to east and south to north through the middle of the open map at the same time.
fn crossing() -> Vec<Member> {
    vec![
        open_member("west", [0, 8], [15, 8], 0.0),
        open_member("south", [8, 0], [8, 15], 0.0),
    ]
}

/// A small colony, so that the tests run in debug builds in moments.
fn small() -> AcoParams {
    AcoParams {
        ants: 12,
        iterations: 30,
        ..AcoParams::default()
    }
}

fn plan_colony(
    members: &[Member],
    separation_km: f64,
    seed: u64,
    threads: usize,
) -> (FleetPlan, ColonyWork) {
    let mut go = || true;
    let mut budget = Budget::new(None, &mut go);
    let rules = FleetRules::new(separation_km);
    planners::colony(
        members,
        &rules,
        &small(),
        seed,
        ColonyBounds {
            threads,
            ..ColonyBounds::default()
        },
        &mut budget,
    )
    .unwrap()
}

fn plan_cbs(members: &[Member], separation_km: f64) -> FleetPlan {
    let mut go = || true;
    let mut budget = Budget::new(None, &mut go);
    planners::cbs(members, &FleetRules::new(separation_km), 2000, &mut budget).unwrap()
}

fn waypoints(plan: &FleetPlan, k: usize) -> Vec<[f64; 2]> {
    let route = &plan.members[k].as_ref().unwrap().route;
    route.waypoints.iter().map(|p| [p.x, p.y]).collect()
}

fn todays_aco_waypoints(world: &World, seed: u64) -> Vec<[f64; 2]> {
    let params = serde_json::to_value(small()).unwrap();
    planner::plan(world, "aco", &params, seed, &mut NoObserver)
        .unwrap()
        .waypoints
}

#[test]
fn a_fleet_of_one_gets_todays_aco_route_bit_for_bit() {
    for preset in ["paper-four-threats", "terrain-ridge"] {
        let s = presets::preset(preset).unwrap();
        let world = World::new(s.clone());
        for seed in [0, 7] {
            let params = serde_json::json!({"ants": 12, "iterations": 30});
            let aco = planner::plan(&world, "aco", &params, seed, &mut NoObserver).unwrap();
            let fleet = antroute_core::fleet::plan::plan(
                &s,
                "colony",
                &params,
                seed,
                &mut NoObserver,
                false,
            )
            .unwrap();
            let member = &fleet.members[0].result;
            assert_eq!(member.waypoints, aco.waypoints, "{preset} seed {seed}");
            assert_eq!(member.altitudes_m, aco.altitudes_m, "{preset} seed {seed}");
            assert_eq!(member.length_km, aco.length_km, "{preset} seed {seed}");
        }
    }
}

#[test]
fn two_identical_uavs_with_separation_zero_each_get_todays_aco_route() {
    let members = vec![
        open_member("a", [0, 8], [15, 8], 0.0),
        open_member("b", [0, 8], [15, 8], 0.0),
    ];
    let (plan, _) = plan_colony(&members, 0.0, 3, 1);
    assert_eq!(plan.status, FleetStatus::Found);
    let today = todays_aco_waypoints(&members[0].world, 3);
    assert_eq!(waypoints(&plan, 0), today);
    assert_eq!(waypoints(&plan, 1), today);
}

#[test]
fn crossing_members_are_kept_apart_and_the_fleet_checker_finds_the_same_least_separation() {
    let members = crossing();
    let separation = 2.0;
    let (plan, _) = plan_colony(&members, separation, 0, 1);
    assert_eq!(plan.status, FleetStatus::Found);
    let paths = plan.paths();
    let least = least_separation_km(&paths);
    assert!(least >= separation, "least separation {least}");
    let names = ["west", "south"];
    let routes: Vec<TimedRoute> = paths
        .iter()
        .zip(names)
        .map(|(p, name)| TimedRoute {
            name,
            points_km: &p.points_km,
            times_s: &p.times_s,
        })
        .collect();
    let checked = check(&routes, separation, None).unwrap();
    assert_eq!(checked.separation_violations, 0);
    let by_checker = checked.min_separation_km.unwrap();
    assert!(
        (by_checker - least).abs() < 1e-9,
        "{by_checker} against {least}"
    );
    // never cheaper than the proven optimum
    let cbs = plan_cbs(&members, separation);
    assert!(cbs.sum_cost.unwrap() <= plan.sum_cost.unwrap() + 1e-9);
}

#[test]
fn the_same_seed_gives_the_same_routes_on_one_and_two_threads() {
    let members = vec![
        open_member("a", [0, 8], [15, 8], 0.0),
        open_member("b", [8, 0], [8, 15], 0.0),
        open_member("c", [15, 0], [0, 15], 10.0),
    ];
    let (one, work_one) = plan_colony(&members, 2.0, 5, 1);
    let (two, work_two) = plan_colony(&members, 2.0, 5, 2);
    assert_eq!(one, two);
    assert_eq!(work_one, work_two);
    assert_eq!(one.status, FleetStatus::Found);
}

#[test]
fn the_mask_refuses_exactly_the_moves_that_come_within_the_separation_of_a_reservation() {
    // the reservation: south to north through the middle, 10 s a cell; the masked member
    // leaves at 0 s and walks cell to cell from anywhere on the map
    let members = crossing();
    let reserved = plan_cbs(&members[1..], 0.0).paths()[0].clone();
    let radius = 2.0 + SEPARATION_SLACK_KM;
    let mask = ReservationMask::new(&members[0], vec![reserved.clone()], radius);
    let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(3);
    let (mut refused, mut tried) = (0, 0);
    let lattice = members[0].world.lattice();
    for _ in 0..20_000 {
        let cell = rng.random_range(0..lattice.cell_count());
        let k = rng.random_range(0..lattice.dirs.len());
        let (dx, dy) = lattice.dirs[k];
        let p = lattice.point(cell);
        let q = antroute_core::geom::Point::new(p.x + f64::from(dx), p.y + f64::from(dy));
        if q.x < 0.0 || q.y < 0.0 || q.x > 15.0 || q.y > 15.0 {
            continue;
        }
        let walked: f64 = rng.random_range(0.0..30.0);
        let (a, b) = (mask.position(p, None), mask.position(q, None));
        let ta = walked / 0.1;
        let tb = ta + antroute_core::geom::distance_3d(a, b) / 0.1;
        let exact = approach::leg_conflicts((a, ta), (b, tb), &reserved, radius);
        assert_eq!(
            mask.refuses(a, b, walked),
            exact,
            "{p:?} -> {q:?} at {ta} s"
        );
        tried += 1;
        refused += usize::from(exact);
    }
    // both kinds were tried
    assert!(
        tried > 10_000 && refused > 100 && refused < tried,
        "{refused} of {tried}"
    );
}

#[test]
fn a_repair_stuck_between_two_members_falls_back_to_prioritised_over_several_orders() {
    // b leaves at 60 s from a cell a passes at 42 s, within the separation of a at its
    // departure whatever b does: only a can make room, and neither member's repair against
    // the other's colony route finds one
    let members = vec![
        open_member("a", [4, 3], [13, 12], 0.0),
        open_member("b", [7, 6], [13, 13], 60.0),
    ];
    let separation = 1.7665891714329858;
    let (plan, work) = plan_colony(&members, separation, 1, 1);
    assert!(work.fell_back, "{work:?}");
    assert_eq!(plan.status, FleetStatus::Found);
    assert!(least_separation_km(&plan.paths()) >= separation);
    let cbs = plan_cbs(&members, separation);
    assert!(cbs.sum_cost.unwrap() <= plan.sum_cost.unwrap() + 1e-9);
}

#[test]
fn a_passed_deadline_and_a_stop_request_each_stop_the_colony_without_routes() {
    let members = crossing();
    let rules = FleetRules::new(2.0);
    let past = std::time::Instant::now();
    let bounds = ColonyBounds {
        deadline: Some(past),
        ..ColonyBounds::default()
    };
    let mut go = || true;
    let mut budget = Budget::new(Some(past), &mut go);
    let (plan, _) = planners::colony(&members, &rules, &small(), 0, bounds, &mut budget).unwrap();
    assert!(matches!(
        plan.status,
        FleetStatus::Stopped {
            stop: Stop::TimeLimit,
            ..
        }
    ));
    assert!(plan.members.iter().all(Option::is_none));
    // the observer says stop (Ctrl-C) on its first question, between the colonies' iterations:
    // a million iterations are not walked
    let mut stop = || false;
    let mut budget = Budget::new(None, &mut stop);
    let bounds = ColonyBounds::default();
    let endless = AcoParams {
        iterations: 1_000_000,
        ..small()
    };
    let (plan, _) = planners::colony(&members, &rules, &endless, 0, bounds, &mut budget).unwrap();
    assert!(matches!(
        plan.status,
        FleetStatus::Stopped {
            stop: Stop::Interrupted,
            ..
        }
    ));
}

fn open_cell() -> impl Strategy<Value = [i64; 2]> {
    [1i64..15, 1i64..15]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 5, ..ProptestConfig::default() })]

    #[test]
    fn cbs_is_never_dearer_than_the_colony_and_the_colony_keeps_the_separation(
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
        let (colony, _) = plan_colony(&members, separation, 1, 1);
        let cbs = plan_cbs(&members, separation);
        if colony.status == FleetStatus::Found {
            prop_assert!(least_separation_km(&colony.paths()) >= separation);
            let cost = colony.sum_cost.unwrap();
            match cbs.status {
                FleetStatus::Found => prop_assert!(cbs.sum_cost.unwrap() <= cost + 1e-9),
                FleetStatus::Stopped { stop: Stop::MaxNodes, lower_bound: Some(bound), .. } => {
                    prop_assert!(bound <= cost + 1e-9)
                }
                other => prop_assert!(false, "cbs ended {:?}", other),
            }
        } else {
            // never a fleet in conflict: where the colony has none, it says it was blocked
            // (its fallback, prioritised planning, is incomplete) or that there is none
            prop_assert!(
                matches!(colony.status, FleetStatus::Blocked { .. } | FleetStatus::NoPath { .. }),
                "{:?}",
                colony.status
            );
            prop_assert!(colony.members.iter().all(Option::is_none));
        }
    }
}
