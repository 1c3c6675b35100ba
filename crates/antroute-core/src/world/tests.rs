//! Unit tests of the world: its kept facts and updates.

use super::*;

#[test]
fn set_ups_are_kept_under_their_keys_least_recently_used_dropped_first() {
    let world = World::new(crate::presets::preset("paper-four-threats").unwrap());
    let made = std::cell::Cell::new(0);
    let get = |key: &str, v: u8| {
        world
            .cached(key, || {
                made.set(made.get() + 1);
                Some(vec![v])
            })
            .unwrap()
    };
    let a = get("a", 1);
    assert!(Arc::ptr_eq(&a, &get("a", 2)));
    assert_eq!(*get("b", 3), vec![3u8]);
    // a server alternating two parameter sets makes each once
    for _ in 0..3 {
        assert_eq!(*get("a", 9), vec![1u8]);
        assert_eq!(*get("b", 9), vec![3u8]);
    }
    assert_eq!(made.get(), 2);
    // the same key with another type is made anew, in place of the first
    let c = world.cached("b", || Some(7u32)).unwrap();
    assert_eq!(*c, 7);
    assert_eq!(*get("b", 4), vec![4u8]);
    assert_eq!(made.get(), 3);
    // at most MAX_KEPT_SETUPS are kept: "a" (used least recently) goes when enough come
    // beside "a" and "b" to make one too many
    for i in 0..MAX_KEPT_SETUPS - 1 {
        get(&format!("k{i}"), 5);
    }
    assert_eq!(world.kept_setups(), MAX_KEPT_SETUPS);
    assert_eq!(*get("b", 9), vec![4u8]);
    assert_eq!(*get("a", 6), vec![6u8]);
    // a clone is another world and starts empty
    let clone = world.clone();
    assert_ne!(clone.version(), world.version());
    assert_eq!(*clone.cached("a", || Some(vec![5u8])).unwrap(), vec![5u8]);
    // a set-up given up is not kept
    assert!(clone.cached("z", || None::<u8>).is_none());
    assert_eq!(*clone.cached("a", || Some(vec![6u8])).unwrap(), vec![5u8]);
}

#[test]
fn an_update_drops_exactly_the_facts_that_depend_on_what_it_changed() {
    let mut world = World::new(crate::presets::preset("paper-four-threats").unwrap());
    let made = std::cell::Cell::new(0);
    let setup = |w: &World| {
        w.cached("weights", || {
            made.set(made.get() + 1);
            Some(vec![0u8; 4])
        })
        .unwrap()
    };
    let before = setup(&world);
    let distances = world.distances_to_target().to_vec();
    assert!(world.reachable(true));
    let version = world.version();
    // a new start: a new identity, the set-up and the distance field kept, the proofs made
    // again (for the new start)
    world.set_start([-10, -12], 45.0).unwrap();
    assert_ne!(world.version(), version);
    assert!(Arc::ptr_eq(&before, &setup(&world)));
    assert_eq!(made.get(), 1);
    assert!(world.derived.distances.get().is_some());
    assert!(world.derived.reachable.iter().all(|r| r.get().is_none()));
    assert_eq!(world.distances_to_target(), &distances[..]);
    let fresh = World::new(world.scenario().clone());
    assert_eq!(world.reachable(true), fresh.reachable(true));
    assert_eq!(world.reachable(false), fresh.reachable(false));
    // a radar: the set-up and the distance field made again; the proof that keeps no radar
    // out is kept
    world.add_radar(RadarSpec::new([8.0, 8.0], 2.0)).unwrap();
    assert!(world.derived.distances.get().is_none());
    assert!(world.derived.reachable[0].get().is_some());
    assert!(world.derived.reachable[1].get().is_none());
    setup(&world);
    assert_eq!(made.get(), 2);
    // a zone: everything made again
    let zone = NoFlyZone {
        polygon: vec![[6.0, -8.0], [9.0, -8.0], [9.0, -5.0], [6.0, -5.0]],
        name: None,
        margin_km: None,
    };
    world.add_no_fly(zone).unwrap();
    assert!(world.derived.reachable.iter().all(|r| r.get().is_none()));
    setup(&world);
    assert_eq!(made.get(), 3);
}

#[test]
fn kept_set_ups_are_bounded_in_bytes_but_the_newest_is_kept() {
    let world = World::new(crate::presets::preset("paper-four-threats").unwrap());
    let big = MAX_KEPT_SETUP_BYTES / 2 + 1;
    world.cached("one", || Some(vec![0u8; big])).unwrap();
    world.cached("two", || Some(vec![0u8; big])).unwrap();
    assert_eq!(world.kept_setups(), 1);
    let mut again = false;
    world.cached("two", || {
        again = true;
        Some(vec![0u8; 1])
    });
    assert!(!again, "the newest set-up is kept");
}

#[test]
fn a_scenario_that_breaks_a_rule_makes_no_world() {
    let mut s = crate::presets::preset("paper-four-threats").unwrap();
    s.uav.headings = 12;
    let e = World::try_new(s.clone()).unwrap_err().to_string();
    assert!(e.contains("uav.headings"), "{e}");
    assert!(World::within(s, &|| false).is_err());
}

#[test]
fn derived_facts_match_a_fresh_computation() {
    let world = World::new(crate::presets::preset("paper-four-threats").unwrap());
    let fresh = crate::distance_field::distances_to(&world.lattice, world.target_index());
    assert_eq!(world.distances_to_target(), &fresh[..]);
    assert_eq!(world.distances_to_target(), &fresh[..]);
    for avoid in [false, true] {
        let proof = world
            .lattice
            .reachable(world.start_index(), world.target_index(), avoid);
        assert_eq!(world.reachable(avoid), proof);
        assert!(proof);
    }
}
