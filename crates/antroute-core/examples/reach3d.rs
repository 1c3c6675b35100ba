//! The cost of the 3D colony's reachability proof that keeps the turn limit (issue 16, item 5):
//! on the three scenarios of `colony3d_speed` and a 64 x 64 x 32-layer generated terrain
//! scenario, the search alone (its distance field kept with the world), median of many, with the
//! states it took; each reachable as it is, and unreachable with its target trapped at the closed
//! end of an L-shaped slot one cell wide (walls of 3000 m above the scenario's ground, under its
//! ceiling): every move path reaches the target, no route under the turn limit does, so the
//! search visits every state the start reaches. Then the colony's cold and warm plans at the
//! paper's budget (50 ants x 200 iterations, the default parameters): the trapped one ends at
//! its set-up.
//! Run: `cargo run --release -p antroute-core --example reach3d` (`-- proofs`: the proofs only)

mod common;

use antroute_core::executor::NoObserver;
use antroute_core::planner::colony3d::{Colony3d, DEFAULT_DELTA};
use antroute_core::scenario::Heights;
use antroute_core::space3d::{self, Layers, Setup3d, Space3d};
use antroute_core::{Scenario, World, generate, planner, presets};
use common::median_ms;
use serde_json::json;

/// The 64 x 64 generated terrain scenario with 32 layers 50 m apart.
fn layers_32() -> Scenario {
    let mut s = generate::generate_terrain(64, (4, 8), 3).unwrap();
    s.uav.altitude_step_m = Some(50.0);
    let setup = Setup3d::from_scenario(&s).unwrap().unwrap();
    let z0 = Layers::of(&s.name, &setup.terrain, &setup.params)
        .unwrap()
        .z0;
    s.uav.ceiling_m = Some(z0 + 31.0 * 50.0);
    s.name = "generated-terrain-64-3, 32 layers".into();
    s
}

/// `s` with its target at the closed north end of an L-shaped slot one cell wide: 3 cells north
/// from a bend, which a slot 7 cells long enters from the west, in walls 3000 m above the ground
/// (a `terrain.dem` of 0 m but there), under the scenario's ceiling.
fn trapped(s: &Scenario) -> Scenario {
    let world = World::new(s.clone());
    let setup = Setup3d::from_scenario(s).unwrap().unwrap();
    let ceiling = space3d::ceiling_m(&world, &setup).unwrap();
    let [cols, rows] = [s.map.cells[0] as i64, s.map.cells[1] as i64];
    let [ox, oy] = s.map.origin();
    let [tx, ty] = s.target;
    let slot = |x: i64, y: i64| {
        (x == tx && (ty - 3..=ty).contains(&y)) || (y == ty - 3 && (tx - 7..=tx).contains(&x))
    };
    let heights: Vec<f32> = (0..cols * rows)
        .map(|i| {
            let (x, y) = (ox + i % cols, oy + i / cols);
            let walled = (tx - 7..=tx + 1).contains(&x) && (ty - 4..=ty + 1).contains(&y);
            if walled && !slot(x, y) { 3000.0 } else { 0.0 }
        })
        .collect();
    let mut t = s.clone();
    t.uav.ceiling_m = Some(ceiling);
    t.terrain.as_mut().unwrap().dem = Some("trap.npy".into());
    t.set_terrain_heights(Heights::new(cols as usize, rows as usize, heights).unwrap())
        .unwrap();
    t.name = format!("{}, target trapped", s.name);
    t
}

fn main() {
    let bases = [
        presets::preset("terrain-valley-radar").unwrap(),
        presets::preset("terrain-ridge").unwrap(),
        generate::generate_terrain(48, (4, 8), 3).unwrap(),
        layers_32(),
    ];
    let paper = json!({});
    // `reach3d proofs`: the proofs only
    let only_proofs = std::env::args().nth(1).as_deref() == Some("proofs");
    if only_proofs {
        println!(
            "| scenario | every lattice move | reachable | states | proof ms |\n|---|---|---|---|---|"
        );
    } else {
        println!(
            "| scenario | nodes | every lattice move | reachable | states | proof ms | cold plan \
             ms | warm plan ms | iterations |"
        );
        println!("|---|---|---|---|---|---|---|---|---|");
    }
    for base in &bases {
        for s in [base.clone(), trapped(base)] {
            let world = World::new(s.clone());
            let setup = Setup3d::from_scenario(&s).unwrap().unwrap();
            let space = Space3d::new(&world, &setup).unwrap();
            let colony = Colony3d::new(&world, &space, setup.key(), DEFAULT_DELTA);
            // the first call makes the distance field (kept), the timed ones the search alone
            let reach = colony.reach_with_turns(&|| false).unwrap();
            let runs = if reach.states > 10_000 { 11 } else { 201 };
            let proof = median_ms(runs, || {
                colony.reach_with_turns(&|| false).unwrap();
            });
            if only_proofs {
                println!(
                    "| {} | {} | {} | {} | {proof:.3} |",
                    s.name,
                    colony.has_every_lattice_move(),
                    reach.reachable,
                    reach.states
                );
                continue;
            }
            let cold = median_ms(5, || {
                let w = World::new(s.clone());
                planner::plan(&w, "aco", &paper, 0, &mut NoObserver).unwrap();
            });
            let mut iterations = 0;
            let warm = median_ms(5, || {
                let r = planner::plan(&world, "aco", &paper, 0, &mut NoObserver).unwrap();
                iterations = r.iterations.unwrap();
                assert_eq!(r.feasible, reach.reachable, "{}", s.name);
            });
            println!(
                "| {} | {} x {} | {} | {} | {} | {proof:.3} | {cold:.1} | {warm:.1} | {iterations} |",
                s.name,
                world.lattice().cell_count(),
                space.layer_count(),
                colony.has_every_lattice_move(),
                reach.reachable,
                reach.states,
            );
        }
    }
}
