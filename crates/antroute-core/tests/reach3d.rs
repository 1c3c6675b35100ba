//! The 3D colony's reachability proof keeps the turn limit (issue 16, item 5): a target that only
//! the turn limit closes off ends at the colony's set-up as unreachable, with `optimal`'s `no_path`
//! as the independent certificate, and over random 3D scenarios the proof agrees with `optimal`.

use antroute_core::executor::{NoObserver, Termination};
use antroute_core::planner::aco::{AcoParams, ColonySpace};
use antroute_core::planner::colony3d::{Colony3d, DEFAULT_DELTA, SLOTS_3D};
use antroute_core::scenario::Heights;
use antroute_core::space3d::{self, Planned3d, Setup3d, Space3d};
use antroute_core::{Scenario, World, planner};
use proptest::prelude::*;
use serde_json::json;

/// The colony's proof on `world` (its `ColonySpace::reachable`, what a plan asks at set-up) and
/// whether its moves are all of the 3D lattice's.
fn proof(world: &World) -> (bool, bool) {
    let setup = Setup3d::from_scenario(world.scenario()).unwrap().unwrap();
    let space = Space3d::new(world, &setup).unwrap();
    let colony = Colony3d::new(world, &space, setup.key(), DEFAULT_DELTA);
    let params = AcoParams::default();
    let proved = ColonySpace::<SLOTS_3D>::reachable(&colony, &params, &|| false).unwrap();
    // the kept answer is the search's, made again
    let again = colony.reach_with_turns(&|| false).unwrap();
    assert_eq!(again.reachable, proved);
    (proved, colony.has_every_lattice_move())
}

/// Whether `optimal` over the 3D lattice finds a route.
fn optimal_finds(world: &World) -> bool {
    let setup = Setup3d::from_scenario(world.scenario()).unwrap().unwrap();
    match space3d::optimal(world, &setup, || true).unwrap() {
        Planned3d::Found(r) => {
            space3d::verify(world, &setup, &r).unwrap();
            true
        }
        Planned3d::NoPath => false,
        Planned3d::Stopped => unreachable!("never stopped"),
    }
}

/// A valley one cell wide along y = 0, from x = -10 to x = 4 (its east end closed), in walls of
/// 3000 m under a ceiling of 1000 m; 24 x 24 cells of 1 km, 16 headings, layers 100 m apart.
/// The start is at x = -4 heading `heading_deg`, the target at x = -8, behind it when heading east.
fn valley(heading_deg: f64, turn_limit_deg: f64) -> Scenario {
    let text = format!(
        "start = [-4, 0]\ntarget = [-8, 0]\n[map]\ncells = [24, 24]\ncell_km = 1.0\n\
         origin = [-12, -12]\n[uav]\nheadings = 16\nturn_limit_deg = {turn_limit_deg}\n\
         start_heading_deg = {heading_deg}\nmin_clearance_m = 100\nclimb_angle_deg = 10\n\
         altitude_step_m = 100\nceiling_m = 1000\n[terrain]\ndem = \"valley.npy\"\n"
    );
    let mut s = Scenario::from_toml_str(&text, "valley.toml").unwrap();
    let heights: Vec<f32> = (0..24 * 24)
        .map(|i| {
            let (x, y) = (i % 24 - 12, i / 24 - 12);
            if y == 0 && (-10..=4).contains(&x) {
                0.0
            } else {
                3000.0
            }
        })
        .collect();
    s.set_terrain_heights(Heights::new(24, 24, heights).unwrap())
        .unwrap();
    s
}

#[test]
fn a_target_only_the_turn_limit_closes_off_is_unreachable_at_the_colonys_set_up() {
    // heading east into the dead end, the 30 deg turn limit never lets it turn back west: every
    // move path reaches the target (the distance field's proof says reachable), no route does
    let world = World::new(valley(0.0, 30.0));
    let (proved, every_move) = proof(&world);
    assert!(every_move, "100 m layers, 10 deg: at most 3 layers a move");
    assert!(!proved);
    assert!(
        !optimal_finds(&world),
        "the independent certificate: no_path"
    );
    let r = planner::plan(&world, "aco", &json!({}), 0, &mut NoObserver).unwrap();
    assert!(r.waypoints.is_empty(), "no route");
    assert!(!r.feasible);
    assert_eq!(r.termination, Some(Termination::Unreachable));
    assert_eq!(r.iterations, Some(0), "ended at the set-up");
    assert_eq!(r.steps_total, Some(0));
    // without the turn limit, or heading west, the same valley has a route, which the colony finds
    for world in [
        World::new(valley(0.0, 180.0)),
        World::new(valley(180.0, 30.0)),
    ] {
        assert_eq!(proof(&world), (true, true));
        assert!(optimal_finds(&world));
        let r = planner::plan(
            &world,
            "aco",
            &json!({"ants": 10, "iterations": 5}),
            0,
            &mut NoObserver,
        )
        .unwrap();
        assert!(r.feasible);
        assert_eq!(r.termination, Some(Termination::MaxIterations));
    }
}

#[test]
fn a_new_start_heading_is_proven_again_not_read_from_the_kept_proof() {
    // the distance field and the set-ups are kept when only the start changes (`set_start`);
    // the proof depends on the start's heading and is made again for it
    let mut world = World::new(valley(0.0, 30.0));
    let params = json!({"ants": 10, "iterations": 5});
    for (heading, reachable) in [(0.0, false), (180.0, true), (0.0, false), (180.0, true)] {
        world.set_start([-4, 0], heading).unwrap();
        assert_eq!(proof(&world).0, reachable, "heading {heading}");
        let r = planner::plan(&world, "aco", &params, 0, &mut NoObserver).unwrap();
        assert_eq!(r.feasible, reachable, "heading {heading}");
        assert_eq!(
            r.termination == Some(Termination::Unreachable),
            !reachable,
            "heading {heading}"
        );
    }
    // and another start cell in the valley
    world.set_start([-6, 0], 0.0).unwrap();
    assert!(!proof(&world).0);
    world.set_start([-6, 0], 180.0).unwrap();
    assert!(proof(&world).0);
}

/// A random small terrain scenario: eq. 9 peaks under a low ceiling, a start heading and a turn
/// limit, layers 100 m apart and a climb angle of `climb` deg.
fn random_scenario(
    peaks: &[(f64, f64, f64, f64)],
    ends: ([i64; 2], [i64; 2]),
    heading_deg: f64,
    turn_limit_deg: f64,
    climb: f64,
    ceiling_m: f64,
) -> Option<Scenario> {
    let (start, target) = ends;
    let mut text = format!(
        "start = [{}, {}]\ntarget = [{}, {}]\n[map]\ncells = [20, 20]\ncell_km = 1.0\n\
         origin = [-10, -10]\n[uav]\nheadings = 16\nturn_limit_deg = {turn_limit_deg}\n\
         start_heading_deg = {heading_deg}\nmin_clearance_m = 100\nclimb_angle_deg = {climb}\n\
         altitude_step_m = 100\nceiling_m = {ceiling_m}\n[terrain]\nbase_m = 50\n",
        start[0], start[1], target[0], target[1]
    );
    for (x, y, h, w) in peaks {
        text += &format!(
            "[[terrain.peak]]\ncenter = [{x}, {y}]\nheight_m = {h}\nspread = [{w}, {}]\n",
            w * 1.5
        );
    }
    let s = Scenario::from_toml_str(&text, "random.toml").ok()?;
    // the ends must have a layer under the ceiling
    let setup = Setup3d::from_scenario(&s).ok()??;
    Space3d::new(&World::new(s.clone()), &setup).ok()?;
    Some(s)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    /// The proof's answer is whether `optimal` finds a route when the colony has every move of
    /// the 3D lattice (climbs of at most 3 layers a move: here up to about 10 deg); with steeper
    /// climbs the colony's moves are fewer (3 layers a move at most, `SLOTS_3D`), and a route the
    /// proof finds is one of the lattice's: reachable => `optimal` finds a route (its
    /// contrapositive: `optimal`'s `no_path` => the colony is proven unreachable too).
    #[test]
    fn the_proof_agrees_with_optimal_over_random_3d_scenarios(
        peaks in prop::collection::vec(
            (-9.0f64..9.0, -9.0f64..9.0, 200.0f64..1500.0, 1.0f64..3.0), 2..7),
        start in (-9i64..=9, -9i64..=9),
        target in (-9i64..=9, -9i64..=9),
        heading in 0u32..16,
        turn_limit in prop_oneof![Just(20.0), Just(30.0), Just(50.0)],
        climb in prop_oneof![4.0f64..10.0, 12.0f64..25.0],
        ceiling in 400.0f64..1000.0,
    ) {
        prop_assume!(start != target);
        let ends = ([start.0, start.1], [target.0, target.1]);
        let heading_deg = f64::from(heading) * 22.5;
        let s = random_scenario(&peaks, ends, heading_deg, turn_limit, climb, ceiling);
        prop_assume!(s.is_some());
        let world = World::new(s.unwrap());
        let (proved, every_move) = proof(&world);
        let found = optimal_finds(&world);
        if every_move {
            prop_assert_eq!(proved, found);
        } else {
            prop_assert!(!proved || found, "the proof found a route optimal did not");
        }
    }
}
