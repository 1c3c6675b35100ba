//! Adding one radar to a 256 x 256 world with 40 radars: the time to the next `optimal` plan when
//! the world is updated in place (`World::add_radar`) against building the world anew from the
//! updated scenario. Run: `cargo run --release -p antroute-core --example world_update`.

use antroute_core::executor::NoObserver;
use antroute_core::scenario::RadarSpec;
use antroute_core::{World, generate, planner};
use serde_json::json;
use std::time::Instant;

fn main() {
    let scenario = generate::generate(256, (40, 40), 1).expect("a generated scenario");
    assert_eq!(scenario.radars.len(), 40);
    let o = scenario.map.origin();
    let radar = RadarSpec {
        center: [o[0] as f64 + 128.0, o[1] as f64 + 100.0],
        radius: 12.0,
        name: None,
        height_m: None,
        margin_km: None,
        scan_s: None,
    };
    let mut updated = scenario.clone();
    updated.add_radar(radar.clone()).expect("a valid radar");
    let rounds = 5;
    let (mut update_ms, mut rebuild_ms, mut plan_ms) = (0.0, 0.0, 0.0);
    let (mut update_only, mut build_only) = (0.0, 0.0);
    for _ in 0..rounds {
        let world = World::new(scenario.clone());
        // the old world has planned: its distance field and proofs are kept
        planner::plan(&world, "optimal", &json!({}), 0, &mut NoObserver).unwrap();
        let mut world = world;
        let t = Instant::now();
        world.add_radar(radar.clone()).unwrap();
        update_only += t.elapsed().as_secs_f64() * 1e3;
        let a = planner::plan(&world, "optimal", &json!({}), 0, &mut NoObserver).unwrap();
        update_ms += t.elapsed().as_secs_f64() * 1e3;

        let t = Instant::now();
        let fresh = World::new(updated.clone());
        let built = t.elapsed().as_secs_f64() * 1e3;
        build_only += built;
        let b = planner::plan(&fresh, "optimal", &json!({}), 0, &mut NoObserver).unwrap();
        rebuild_ms += t.elapsed().as_secs_f64() * 1e3;
        plan_ms += t.elapsed().as_secs_f64() * 1e3 - built;
        assert_eq!(
            a.waypoints, b.waypoints,
            "the updated world plans as a fresh one"
        );
    }
    let n = f64::from(rounds);
    println!(
        "256 x 256, 40 radars, one radar added, then `optimal` (mean of {rounds}):\n  \
         update in place + plan  {:8.2} ms  (the update {:.3} ms)\n  \
         build anew + plan       {:8.2} ms  (the build {:.3} ms, the plan {:.2} ms)",
        update_ms / n,
        update_only / n,
        rebuild_ms / n,
        build_only / n,
        plan_ms / n
    );
}
