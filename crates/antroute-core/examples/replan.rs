//! Replanning latency in flight (issue 17, docs/benchmarks.md "Replanning"): 100 pop-up radars
//! placed on the current route, each known a few cells before it; the time from the event to a
//! committed new route (the world's update included), median and worst, beside the same plan
//! from scratch (the world rebuilt from the updated scenario); for the colony the gap to the new
//! optimum, and the iterations to come within 1 % of it, warm (each pheromone strategy) against
//! cold; and a start-only update (`World::set_start`, which keeps the colony's move weights)
//! against a rebuilt world. Each pop-up is flown `repeats` times (the flight is deterministic for
//! its seed, so each repeat does the same work): the single-run figures are the first run's, and
//! "best of" takes each pop-up's fastest run, which leaves out the time the process spent waiting
//! for a core on a shared machine. `cargo run --release -p antroute-core --example replan
//! [pop-ups [repeats]]` (default 100 and 5). `... --example replan terrain [pop-ups [repeats]]`
//! (default 50 and 2) gives the same rows in 3D over terrain (terrain-ridge and
//! terrain-valley-radar, pop-ups with antennas 10 to 300 m above the ground): `optimal` and the
//! warm colony from the commit state (cell, heading, altitude), beside the plan from scratch.

use antroute_core::executor::NoObserver;
use antroute_core::flight::{EventStatus, Flight, FlightOptions, Replanner, Strategy};
use antroute_core::planner::{self, aco::AcoParams};
use antroute_core::scenario::{Event, Scenario};
use antroute_core::{World, generate, presets};
use serde_json::json;
use std::time::Instant;

/// A small deterministic generator (SplitMix64), so that every run places the same pop-ups.
struct Mix(u64);
impl Mix {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// `n` pop-ups on `route` (the flight's planned route): centred near a route point between
/// 30 % and 80 % of the way, of radius in `radii`, known `lead` cells of route before the edge.
fn pop_ups(
    s: &Scenario,
    route: &[antroute_core::geom::Point],
    n: usize,
    radii: (f64, f64),
    lead: f64,
    seed: u64,
) -> Vec<Event> {
    let km = s.map.cell_km;
    let mut cum = vec![0.0];
    for w in route.windows(2) {
        cum.push(cum.last().unwrap() + w[0].dist(w[1]));
    }
    let mut rng = Mix(seed);
    (0..n)
        .map(|_| {
            let i = ((route.len() - 1) as f64 * (0.3 + 0.5 * rng.next())) as usize;
            let radius = radii.0 + (radii.1 - radii.0) * rng.next();
            let (dx, dy) = (rng.next() - 0.5, rng.next() - 0.5);
            let at = ((cum[i] - radius - lead).max(0.0)) * km;
            Event::radar(at, [route[i].x + dx, route[i].y + dy], radius)
        })
        .collect()
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    if v.is_empty() {
        f64::NAN
    } else {
        v[v.len() / 2]
    }
}

fn worst(v: &[f64]) -> f64 {
    v.iter().copied().fold(f64::NAN, f64::max)
}

/// The scenario a fresh world is built from: the commit state as the start, the pop-up added.
fn fresh(s: &Scenario, e: &antroute_core::flight::EventRecord) -> Scenario {
    let mut f = s.clone();
    f.events.clear();
    f.radars.push(e.event.radar.clone().unwrap());
    let c = e.commit_point.unwrap();
    f.start = [c[0] as i64, c[1] as i64];
    f.uav.start_heading_deg = e.commit_heading_deg;
    f.uav.start_heading_range_deg = None;
    // over terrain the commit altitude too (None flat)
    f.uav.start_alt_m = e.commit_altitude_m;
    f
}

#[derive(Default)]
struct Row {
    replan: Vec<f64>,
    scratch: Vec<f64>,
    /// Each pop-up's fastest of the repeats.
    replan_best: Vec<f64>,
    scratch_best: Vec<f64>,
    gaps: Vec<f64>,
    iterations_to_1pc: Vec<f64>,
    unavoidable: usize,
}

fn fly(
    s: &Scenario,
    events: (((f64, f64), f64), usize),
    repeats: usize,
    replanner: &Replanner,
    scratch_planner: &str,
    scratch_params: serde_json::Value,
) -> Row {
    let mut row = Row::default();
    for k in 0..events.1 {
        let fly_once = || {
            let options = FlightOptions {
                certify: true,
                seed: k as u64,
                ..FlightOptions::new(replanner.clone())
            };
            let mut flight = Flight::new(s.clone(), options).unwrap();
            // on this flight's own route
            let mut e = pop_ups(s, flight.route(), events.1, events.0.0, events.0.1, 17)[k].clone();
            if s.terrain.is_some()
                && let Some(r) = e.radar.as_mut()
            {
                // antennas from 10 to 300 m above the ground, by the pop-up's place in the list
                r.height_m = Some(10.0 + 290.0 * ((k * 37) % 100) as f64 / 99.0);
            }
            flight.add_event(e).unwrap();
            flight.fly_to_end().unwrap();
            flight.records()[0].clone()
        };
        let record = &fly_once();
        if record.status != EventStatus::Replanned {
            row.unavoidable += 1;
            continue;
        }
        row.replan.push(record.replan_ms.unwrap());
        let mut best = record.replan_ms.unwrap();
        for _ in 1..repeats {
            let again = fly_once();
            assert_eq!(
                again.route_after, record.route_after,
                "a flight is deterministic"
            );
            best = best.min(again.replan_ms.unwrap());
        }
        row.replan_best.push(best);
        row.gaps.push(record.gap_to_optimal.unwrap_or(f64::NAN));
        if let Some(opt) = record.optimal_km {
            let goal = opt / s.map.cell_km * 1.01 + 1e-9;
            let reached = record
                .convergence
                .iter()
                .position(|b| b.is_some_and(|b| b <= goal))
                .map_or(f64::INFINITY, |i| (i + 1) as f64);
            row.iterations_to_1pc.push(reached);
        }
        let scratch_once = || {
            let scenario = fresh(s, record);
            let t = Instant::now();
            let world = World::try_new(scenario).unwrap();
            planner::plan(
                &world,
                scratch_planner,
                &scratch_params,
                k as u64,
                &mut NoObserver,
            )
            .unwrap();
            t.elapsed().as_secs_f64() * 1e3
        };
        let first = scratch_once();
        row.scratch.push(first);
        row.scratch_best
            .push((1..repeats).map(|_| scratch_once()).fold(first, f64::min));
    }
    row
}

fn report(name: &str, row: Row) {
    let (rm, rw) = (median(&mut row.replan.clone()), worst(&row.replan));
    let (sm, sw) = (median(&mut row.scratch.clone()), worst(&row.scratch));
    let (bm, bw) = (
        median(&mut row.replan_best.clone()),
        worst(&row.replan_best),
    );
    let (cm, cw) = (
        median(&mut row.scratch_best.clone()),
        worst(&row.scratch_best),
    );
    // no gap where nothing was certified (the start-only row)
    let percent = |v: f64| {
        if v.is_nan() {
            String::new()
        } else {
            format!("{:.2} %", 100.0 * v)
        }
    };
    let gm = percent(median(&mut row.gaps.clone()));
    let gw = percent(worst(&row.gaps));
    println!(
        "| {name} | {} | {rm:.3} / {rw:.3} | {bm:.3} / {bw:.3} | {sm:.3} / {sw:.3} | {cm:.3} / {cw:.3} | {:.1}x | {gm} | {gw} | {} |",
        row.replan.len(),
        cm / bm,
        row.unavoidable
    );
}

fn colony(iterations: usize, strategy: Strategy) -> Replanner {
    Replanner::Colony {
        params: AcoParams::default(),
        replan_iterations: iterations,
        strategy,
    }
}

/// The 3D rows: `optimal` and the colony (50 ants x 40 iterations a replan), warm (`keep`) and
/// cold
/// from the commit state on the two eq. 9 terrain presets, beside the plan from scratch.
fn terrain(n: usize, repeats: usize) {
    println!(
        "| replanner | pop-ups replanned | median / worst ms (one run) | median / worst ms (best of {repeats}) | scratch median / worst ms (one run) | scratch (best of {repeats}) | median saving (best of) | median gap | worst gap | unavoidable |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|");
    for name in ["terrain-ridge", "terrain-valley-radar"] {
        let s = presets::preset(name).unwrap();
        // known 8 cells of route before the edge: the 3D lattice's turn limit (one heading a
        // move) needs that room to go round a sphere of that radius
        let events = (((1.5, 4.0), 8.0), n);
        report(
            &format!("optimal 3D, {name}"),
            fly(
                &s,
                events,
                repeats,
                &Replanner::Optimal,
                "optimal",
                json!({}),
            ),
        );
        for (label, strategy) in [("keep", Strategy::Keep), ("cold", Strategy::Cold)] {
            report(
                &format!("aco 3D 50 x 40 {label}, {name}"),
                fly(
                    &s,
                    events,
                    repeats,
                    &colony(40, strategy),
                    "aco",
                    json!({"ants": 50, "iterations": 40}),
                ),
            );
        }
    }
}

fn main() {
    let arg = |i: usize, default: usize| {
        std::env::args()
            .nth(i)
            .map_or(default, |a| a.parse().expect("a whole number"))
    };
    if std::env::args().nth(1).as_deref() == Some("terrain") {
        let (n, repeats) = (arg(2, 50), arg(3, 2).max(1));
        return terrain(n, repeats);
    }
    let (n, repeats) = (arg(1, 100), arg(2, 5).max(1));
    let paper = presets::preset("paper-four-threats").unwrap();
    let big = generate::generate(256, (40, 60), 3).unwrap();
    println!(
        "| replanner | pop-ups replanned | median / worst ms (one run) | median / worst ms (best of {repeats}) | scratch median / worst ms (one run) | scratch (best of {repeats}) | median saving (best of) | median gap | worst gap | unavoidable |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|");
    let small_events = (((1.0, 3.0), 8.0), n);
    report(
        "optimal, paper-four-threats 32 x 32",
        fly(
            &paper,
            small_events,
            repeats,
            &Replanner::Optimal,
            "optimal",
            json!({}),
        ),
    );
    let big_events = (((2.0, 10.0), 12.0), n);
    report(
        "optimal, generated 256 x 256 (16 headings)",
        fly(
            &big,
            big_events,
            repeats,
            &Replanner::Optimal,
            "optimal",
            json!({}),
        ),
    );
    for (label, strategy) in [
        ("eta", Strategy::Eta),
        ("keep", Strategy::Keep),
        ("restart", Strategy::Restart),
        ("cold", Strategy::Cold),
    ] {
        report(
            &format!("aco 50 x 40 {label}, paper-four-threats"),
            fly(
                &paper,
                small_events,
                repeats,
                &colony(40, strategy),
                "aco",
                json!({"ants": 50, "iterations": 40}),
            ),
        );
    }
    start_only(&paper, n, repeats);
    println!();
    println!(
        "| pheromone after the change | median iterations to within 1 % | mean | not within 1 % in 200 |"
    );
    println!("|---|---|---|---|");
    for (label, strategy) in [
        ("eta", Strategy::Eta),
        ("keep", Strategy::Keep),
        ("restart", Strategy::Restart),
        ("cold", Strategy::Cold),
    ] {
        let row = fly(
            &paper,
            small_events,
            1,
            &colony(200, strategy),
            "optimal",
            json!({}),
        );
        let mut it = row.iterations_to_1pc.clone();
        let never = it.iter().filter(|v| v.is_infinite()).count();
        let finite: Vec<f64> = it.iter().copied().filter(|v| v.is_finite()).collect();
        let mean = finite.iter().sum::<f64>() / finite.len().max(1) as f64;
        println!(
            "| {label} | {} | {mean:.1} | {never} of {} |",
            median(&mut it),
            row.iterations_to_1pc.len()
        );
    }
}

/// A start-only update: along the route planned before take-off, the world's start moved to each
/// lattice point (with the heading there) and the colony (50 ants x 40 iterations) run, against
/// the same plan on a world rebuilt from that start.
fn start_only(s: &Scenario, n: usize, repeats: usize) {
    let params = AcoParams {
        iterations: 40,
        ..AcoParams::default()
    };
    let mut world = World::try_new(s.clone()).unwrap();
    let route =
        planner::colony_planner::plan(&world, params.clone(), 0, &mut NoObserver, Instant::now())
            .unwrap()
            .route
            .unwrap();
    let plan = |world: &World, k: usize| {
        planner::colony_planner::plan(
            world,
            params.clone(),
            k as u64,
            &mut NoObserver,
            Instant::now(),
        )
        .unwrap()
    };
    let mut rows = Row::default();
    for k in 0..n {
        let i = 1 + k % (route.len() - 2);
        let (a, b) = (route[i - 1], route[i]);
        let heading = antroute_core::geom::heading_deg(b.x - a.x, b.y - a.y);
        let cell = [b.x.round() as i64, b.y.round() as i64];
        let (mut updated, mut rebuilt) = (vec![], vec![]);
        for _ in 0..repeats {
            // the same start again drops the proof again: each repeat does the same work
            let t = Instant::now();
            world.set_start(cell, heading).unwrap();
            plan(&world, k);
            updated.push(t.elapsed().as_secs_f64() * 1e3);
            let t = Instant::now();
            let fresh = World::try_new(world.scenario().clone()).unwrap();
            plan(&fresh, k);
            rebuilt.push(t.elapsed().as_secs_f64() * 1e3);
        }
        rows.replan.push(updated[0]);
        rows.scratch.push(rebuilt[0]);
        rows.replan_best
            .push(updated.iter().copied().fold(f64::INFINITY, f64::min));
        rows.scratch_best
            .push(rebuilt.iter().copied().fold(f64::INFINITY, f64::min));
    }
    report(
        "aco 50 x 40 after a start-only update (set_start), paper-four-threats",
        rows,
    );
}
