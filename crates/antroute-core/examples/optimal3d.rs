//! `optimal` over the 3D lattice at the benchmark size: 256 x 256 cells x 16 headings x 32
//! altitude layers (33.5 M states) over eq. 9 terrain with radars, the set-up (move tables and
//! radar sight) and the search timed apart; the route is checked by the independent checker.
//! Peak memory: run under `/usr/bin/time -v`.
//!
//! cargo run --release -p antroute-core --example optimal3d

use antroute_core::search::Searched;
use antroute_core::space::{StateSpace, cheapest_route};
use antroute_core::space3d::{self, Planned3d, Setup3d, Space3d};
use antroute_core::terrain::{GridFrame, Peak, Terrain};
use antroute_core::{Scenario, World};
use std::time::Instant;

/// CPU seconds so far of the calling thread (`of` = "thread-self") or of the whole process
/// ("self"), from Linux's /proc (ticks of 10 ms): on a shared machine the CPU time of the
/// single-threaded search says more than its wall time.
fn cpu_s(of: &str) -> Option<f64> {
    let stat = std::fs::read_to_string(format!("/proc/{of}/stat")).ok()?;
    // the fields after the command's closing parenthesis; utime and stime are the 14th and 15th
    let rest = &stat[stat.rfind(')')? + 2..];
    let fields: Vec<&str> = rest.split_whitespace().collect();
    let ticks: f64 = fields.get(11)?.parse::<f64>().ok()? + fields.get(12)?.parse::<f64>().ok()?;
    Some(ticks / 100.0)
}

/// " (x s of CPU)" between two readings of `cpu_s`, empty without them.
fn cpu_note(before: Option<f64>, after: Option<f64>) -> String {
    match (before, after) {
        (Some(a), Some(b)) => format!(" ({:.2} s of CPU)", b - a),
        _ => String::new(),
    }
}

fn main() {
    let radars = [(-60.0, -20.0), (10.0, 40.0), (70.0, -50.0), (-20.0, 90.0)];
    let mut text = "name = \"bench3d\"\nstart = [-120, -100]\ntarget = [120, 110]\n[map]\n\
                    cells = [256, 256]\ncell_km = 1.0\n"
        .to_string();
    for (x, y) in radars {
        text += &format!("[[radar]]\ncenter = [{x}, {y}]\nradius = 15\n");
    }
    let scenario = Scenario::from_toml_str(&text, "bench3d").unwrap();
    let world = World::new(scenario.clone());
    // ridges and hills of eq. 9, up to 1200 m
    let peaks: Vec<Peak> = (0..24)
        .map(|i| {
            let f = i as f64;
            Peak {
                center: [-110.0 + (f * 37.0) % 220.0, -110.0 + (f * 61.0) % 220.0],
                height_m: 300.0 + (f * 173.0) % 900.0,
                spread: [6.0 + (f * 7.0) % 14.0, 5.0 + (f * 11.0) % 12.0],
            }
        })
        .collect();
    let terrain =
        Terrain::from_peaks("bench3d", GridFrame::of_map(&scenario.map), 0.0, &peaks).unwrap();
    let mut setup = Setup3d::new(terrain, radars.len());
    setup.antenna_m = vec![20.0; radars.len()];
    let low = setup
        .terrain
        .heights()
        .iter()
        .fold(f64::INFINITY, |m, &h| m.min(f64::from(h)));
    // 32 layers: z_0 = lowest ground + 100 m, 50 m apart
    setup.params.ceiling_m = Some(low + 100.0 + 31.0 * 50.0);
    let (t0, cpu0) = (Instant::now(), cpu_s("self"));
    let space = Space3d::new(&world, &setup).unwrap();
    let set_up = t0.elapsed().as_secs_f64();
    println!(
        "3D lattice: {} states ({} layers), set-up {:.3} s{}",
        space.state_count(),
        space.layer_count(),
        set_up,
        cpu_note(cpu0, cpu_s("self"))
    );
    let (t1, cpu1) = (Instant::now(), cpu_s("thread-self"));
    let mut expansions = 0u64;
    let searched = cheapest_route(&space, || {
        expansions += 1;
        true
    });
    let search = t1.elapsed().as_secs_f64();
    let search_cpu = cpu_note(cpu1, cpu_s("thread-self"));
    let Searched::Found(states, cost) = searched else {
        panic!("no route");
    };
    println!(
        "search {search:.3} s{search_cpu}, {expansions} expansions ({:.1} % of the states), cost {cost:.3} km, {} moves",
        100.0 * expansions as f64 / space.state_count() as f64,
        states.len()
    );
    // FNV-1a over the states: the same route, state for state, prints the same digest
    let digest = states.iter().fold(0xcbf29ce484222325u64, |h, &s| {
        (h ^ s as u64).wrapping_mul(0x100000001b3)
    });
    println!("route digest {digest:016x}");
    println!("optimal total {:.3} s", set_up + search);
    drop(space);
    let Planned3d::Found(route) = space3d::optimal(&world, &setup, || true).unwrap() else {
        panic!("no route");
    };
    let v = space3d::verify(&world, &setup, &route).unwrap();
    println!(
        "checker: feasible, min AGL {:.1} m, mean AGL {:.1} m, exposure {:.4}, masked crossings {}",
        v.check.min_agl_m, v.check.mean_agl_m, v.check.exposure, v.check.masked_crossings
    );
}
