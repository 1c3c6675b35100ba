//! World updates (a radar or a no-fly zone added or removed, a new start): an updated world plans exactly as a
//! world made anew from the updated scenario, whatever it planned before; an update that breaks
//! a rule of the loader is refused with the loader's message and changes nothing.

use antroute_core::executor::NoObserver;
use antroute_core::planner::{self, PlanResult};
use antroute_core::scenario::{NoFlyZone, RadarSpec};
use antroute_core::{World, generate, presets};
use proptest::prelude::*;
use serde_json::{Value, json};

/// A result as JSON without the fields that measure the run (time, threads).
fn comparable(r: &PlanResult) -> Value {
    let mut v = serde_json::to_value(r).unwrap();
    let o = v.as_object_mut().unwrap();
    o.remove("elapsed_ms");
    o.remove("threads");
    v
}

/// The plans compared: the colony (with its kept set-up) and the certificate.
fn plans(world: &World) -> Vec<Value> {
    let colony = json!({"ants": 8, "iterations": 6});
    vec![
        comparable(&planner::plan(world, "aco", &colony, 5, &mut NoObserver).unwrap()),
        comparable(&planner::plan(world, "optimal", &json!({}), 0, &mut NoObserver).unwrap()),
    ]
}

#[derive(Debug, Clone)]
enum Update {
    AddRadar(f64, f64, f64),
    RemoveRadar(usize),
    /// A quadrilateral: lower-left corner, width, height, skew of its top edge.
    AddZone(f64, f64, f64, f64, f64),
    RemoveZone(usize),
    /// A new start cell and heading (a commit state in flight), which keeps the set-ups.
    SetStart(i64, i64, f64),
}

fn update() -> impl Strategy<Value = Update> {
    prop_oneof![
        (0.0..24.0, 0.0..24.0, 0.5..5.0).prop_map(|(x, y, r)| Update::AddRadar(x, y, r)),
        (0usize..8).prop_map(Update::RemoveRadar),
        (0.0..22.0, 0.0..22.0, 0.5..6.0, 0.5..6.0, -2.0..2.0)
            .prop_map(|(x, y, w, h, s)| Update::AddZone(x, y, w, h, s)),
        (0usize..4).prop_map(Update::RemoveZone),
        (0i64..24, 0i64..24, 0.0..360.0).prop_map(|(x, y, h)| Update::SetStart(x, y, h)),
    ]
}

/// Applies `u` to the world; true if it was accepted.
fn apply(world: &mut World, u: &Update) -> bool {
    let o = world.scenario().map.origin();
    let (ox, oy) = (o[0] as f64, o[1] as f64);
    match *u {
        Update::AddRadar(x, y, r) => world
            .add_radar(RadarSpec {
                center: [ox + x, oy + y],
                radius: r,
                name: None,
                height_m: None,
                margin_km: None,
                scan_s: None,
            })
            .is_ok(),
        Update::RemoveRadar(i) => world.remove_radar(i).is_ok(),
        Update::AddZone(x, y, w, h, s) => {
            let (x, y) = (ox + x, oy + y);
            let polygon = vec![[x, y], [x + w, y], [x + w + s, y + h], [x + s, y + h]];
            world
                .add_no_fly(NoFlyZone {
                    polygon,
                    name: None,
                    margin_km: None,
                })
                .is_ok()
        }
        Update::RemoveZone(i) => world.remove_no_fly(i).is_ok(),
        Update::SetStart(x, y, h) => world.set_start([o[0] + x, o[1] + y], h).is_ok(),
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

    #[test]
    fn an_updated_world_plans_as_a_fresh_one(
        seed in 0u64..1000,
        headings in prop_oneof![Just(8u32), Just(16u32)],
        updates in proptest::collection::vec(update(), 1..7),
        grid_first in any::<bool>(),
    ) {
        let mut s = generate::generate(24, (1, 4), seed).unwrap();
        s.uav.headings = headings;
        s.uav.turn_limit_deg = if headings == 8 { 45.0 } else { 30.0 };
        let mut world = World::new(s);
        if grid_first {
            // the grid baselines' lattice, made before the updates, is updated with them
            let _ = world.grid8();
        }
        // plan first, so that a kept set-up, distance field or proof from before would show
        let _ = plans(&world);
        for u in &updates {
            let before = world.scenario().clone();
            let version = world.version();
            if apply(&mut world, u) {
                prop_assert_ne!(world.version(), version);
            } else {
                // a refused update changes nothing, and a fresh world refuses it too
                prop_assert_eq!(world.scenario(), &before);
                prop_assert_eq!(world.version(), version);
            }
            let fresh = World::new(world.scenario().clone());
            prop_assert_eq!(&world.lattice().free, &fresh.lattice().free);
            prop_assert_eq!(&world.lattice().radar_free, &fresh.lattice().radar_free);
            prop_assert_eq!(world.threats().radars.clone(), fresh.threats().radars.clone());
            prop_assert_eq!(world.zones(), fresh.zones());
            prop_assert_eq!(&world.grid8().free, &fresh.grid8().free);
            prop_assert_eq!(&world.grid8().radar_free, &fresh.grid8().radar_free);
        }
        let fresh = World::new(world.scenario().clone());
        prop_assert_eq!(plans(&world), plans(&fresh));
        prop_assert_eq!(world.distances_to_target(), fresh.distances_to_target());
    }
}

#[test]
fn an_update_that_breaks_a_rule_is_refused_with_the_loaders_message() {
    let mut world = World::new(presets::preset("paper-four-threats").unwrap());
    let n = world.scenario().radars.len();
    let e = world
        .add_radar(RadarSpec {
            center: [10.0, 10.0],
            radius: -1.0,
            name: None,
            height_m: None,
            margin_km: None,
            scan_s: None,
        })
        .unwrap_err()
        .to_string();
    assert!(e.contains(&format!("radar[{n}].radius")), "{e}");
    assert!(e.contains("must be a positive finite"), "{e}");
    let e = world.remove_radar(n).unwrap_err().to_string();
    assert!(
        e.contains(&format!(
            "radar[{n}]: there is no radar {n}: the scenario has {n}, numbered 0 to {}",
            n - 1
        )),
        "{e}"
    );
    let e = world.remove_no_fly(0).unwrap_err().to_string();
    assert!(
        e.contains("no_fly[0]: there is no no-fly zone 0: the scenario has none"),
        "{e}"
    );
    // a zone over the start
    let [sx, sy] = world.scenario().start;
    let (sx, sy) = (sx as f64, sy as f64);
    let e = world
        .add_no_fly(NoFlyZone {
            polygon: vec![
                [sx - 1.0, sy - 1.0],
                [sx + 1.0, sy - 1.0],
                [sx + 1.0, sy + 1.0],
                [sx - 1.0, sy + 1.0],
            ],
            name: None,
            margin_km: None,
        })
        .unwrap_err()
        .to_string();
    assert!(e.contains("no_fly[0]"), "{e}");
    assert_eq!(
        world.scenario(),
        &presets::preset("paper-four-threats").unwrap()
    );
}

#[test]
fn removing_what_was_added_gives_back_the_first_world() {
    let mut world = World::new(presets::preset("paper-four-threats").unwrap());
    let first = plans(&world);
    let free = world.lattice().radar_free.clone();
    let (o, cells) = (world.scenario().map.origin(), world.scenario().map.cells);
    let mid = [
        o[0] as f64 + f64::from(cells[0]) / 2.0,
        o[1] as f64 + f64::from(cells[1]) / 2.0,
    ];
    world
        .add_radar(RadarSpec {
            center: mid,
            radius: 6.0,
            name: Some("new".into()),
            height_m: None,
            margin_km: None,
            scan_s: None,
        })
        .unwrap();
    assert!(world.lattice().radar_free != free, "the radar blocks moves");
    let n = world.scenario().radars.len() - 1;
    assert_eq!(world.remove_radar(n).unwrap().name.as_deref(), Some("new"));
    assert!(world.lattice().radar_free == free, "the marks are back");
    assert_eq!(plans(&world), first);
}
