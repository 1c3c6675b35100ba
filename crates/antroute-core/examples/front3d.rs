//! The exact front over terrain on a preset: its points, labels, time and the process's peak
//! memory. `cargo run --release -p antroute-core --example front3d -- terrain-ridge`

use antroute_core::planner::pareto3d::front3d;
use antroute_core::space3d::Setup3d;
use antroute_core::{World, presets};
use std::time::Instant;

fn main() {
    let name = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "terrain-valley-radar".into());
    let s = presets::preset(&name).expect("a preset");
    let setup = Setup3d::from_scenario(&s)
        .unwrap()
        .expect("a terrain preset");
    let world = World::new(s);
    let t = Instant::now();
    let front = front3d(&world, &setup, f64::INFINITY, false, || true, &|| false);
    let secs = t.elapsed().as_secs_f64();
    let peak_kb = std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|st| {
            st.lines()
                .find(|l| l.starts_with("VmHWM:"))
                .and_then(|l| l.split_whitespace().nth(1)?.parse::<u64>().ok())
        })
        .unwrap_or(0);
    match front {
        Ok(Some((points, labels))) => {
            let (first, last) = (&points[0], &points[points.len() - 1]);
            println!(
                "{name}: {} points, {labels} labels, {secs:.2} s, peak {:.0} MiB; shortest {:.3} \
                 km detection {:.6}; least-risk {:.3} km detection {:.6}",
                points.len(),
                peak_kb as f64 / 1024.0,
                first.cost,
                -(-first.hazard).exp_m1(),
                last.cost,
                -(-last.hazard).exp_m1()
            );
        }
        Ok(None) => println!("{name}: stopped"),
        Err(e) => println!(
            "{name}: {e} ({secs:.2} s, peak {:.0} MiB)",
            peak_kb as f64 / 1024.0
        ),
    }
}
