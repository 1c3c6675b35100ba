//! Conflict-based search on a fleet preset (docs/benchmarks.md, "A fleet"): for the whole fleet
//! and for every subset of 2 or more of its members, the high-level nodes, labels, time, and how
//! it ended (the proven optimum of the sum, or the lower bound at the node limit), beside
//! prioritised planning's cost in the order listed. At full speed (before any retiming).
//! `cargo run --release -p antroute-core --example fleet_cbs [preset [max_nodes [all]]]`
//! (default fleet-four-threats, 100000; `all` runs every subset, a list such as `0,2` that
//! subset, else only the whole fleet).

use antroute_core::fleet::planners::{self, FleetRules, FleetStatus};
use antroute_core::fleet::search::{self, Budget, Rules};
use antroute_core::fleet::{Member, plan};
use antroute_core::presets;
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let name = args.get(1).map_or("fleet-four-threats", String::as_str);
    let max_nodes: usize = args.get(2).map_or(100_000, |a| a.parse().unwrap());
    let every = args.get(3).is_some_and(|a| a == "all");
    let only: Option<Vec<usize>> = args
        .get(3)
        .filter(|a| *a != "all")
        .map(|a| a.split(',').map(|k| k.parse().unwrap()).collect());
    if let Ok(generated) = std::env::var("GEN") {
        // GEN=members,seeds: generated 32 x 32 fleets, as benches/fleet.py makes them
        let v: Vec<u64> = generated.split(',').map(|k| k.parse().unwrap()).collect();
        let (mut proven, mut total_ms, mut worst_ms) = (0, 0.0, 0f64);
        for seed in 0..v[1] {
            let base = antroute_core::generate::generate(32, (4, 8), seed).unwrap();
            let s =
                antroute_core::fleet::generate::with_members(&base, v[0] as usize, seed).unwrap();
            let members = plan::members(&s).unwrap();
            let spec = s.fleet.clone().unwrap_or_default();
            let rules = FleetRules::new(spec.separation_km);
            let mut go = || true;
            let deadline = Instant::now() + std::time::Duration::from_secs(60);
            let mut budget = Budget::new(Some(deadline), &mut go);
            let t = Instant::now();
            let c = planners::cbs(&members, &rules, max_nodes, &mut budget).unwrap();
            let ms = t.elapsed().as_secs_f64() * 1e3;
            total_ms += ms;
            worst_ms = worst_ms.max(ms);
            proven += usize::from(c.status == FleetStatus::Found);
            println!("seed {seed}: {:?} {} nodes {ms:.0} ms", c.status, c.nodes);
        }
        println!(
            "{} members: {proven} of {} proven, {total_ms:.0} ms in all, worst {worst_ms:.0} ms",
            v[0], v[1]
        );
        return;
    }
    let scenario = presets::preset(name).unwrap();
    if std::env::var("PAIR").is_ok() {
        let only: Vec<usize> = args[3].split(',').map(|k| k.parse().unwrap()).collect();
        let all = plan::members(&scenario).unwrap();
        let graphs: Vec<_> = all
            .iter()
            .map(|m| antroute_core::planner::graph::Graph::of(m.world.scenario()).unwrap())
            .collect();
        let mut go = || true;
        let mut budget = Budget::new(None, &mut go);
        let t = Instant::now();
        let to_go: Vec<_> = only
            .iter()
            .map(|&k| {
                search::to_go(&all[k], &graphs[k], u64::MAX, &mut budget)
                    .unwrap()
                    .unwrap()
            })
            .collect();
        let rules: Vec<Rules> = (0..2)
            .map(|k| Rules {
                to_go: Some(&to_go[k]),
                separation_km: scenario.fleet.as_ref().unwrap().separation_km,
                ..Rules::none()
            })
            .collect();
        let (found, _) = search::group_search(
            &[&all[only[0]], &all[only[1]]],
            &[&graphs[only[0]], &graphs[only[1]]],
            &[&rules[0], &rules[1]],
            scenario.fleet.as_ref().unwrap().separation_km,
            &mut budget,
        )
        .unwrap();
        let ms = t.elapsed().as_secs_f64() * 1e3;
        match found {
            search::GroupSearch::Found(p) => println!(
                "pair: {:.4} + {:.4} = {:.4}, {} expansions, {ms:.0} ms",
                p[0].route.cost,
                p[1].route.cost,
                p[0].route.cost + p[1].route.cost,
                budget.expanded()
            ),
            other => println!("pair: {other:?}, {ms:.0} ms"),
        }
        return;
    }
    let spec = scenario.fleet.clone().unwrap_or_default();
    let n = plan::members(&scenario).unwrap().len();
    // costs are in cells: km at the map's cell size
    let cell_km = scenario.map.cell_km;
    let rules = FleetRules {
        separation_km: spec.separation_km,
        objective: spec.objective,
        max_labels: antroute_core::fleet::search::DEFAULT_MAX_LABELS,
    };
    let mut subsets: Vec<Vec<usize>> = (1u32..1 << n)
        .filter(|s| s.count_ones() >= 2 && (every || s.count_ones() as usize == n))
        .map(|s| (0..n).filter(|k| s & (1 << k) != 0).collect())
        .collect();
    subsets.sort_by_key(|s| s.len());
    if let Some(only) = only {
        subsets = vec![only];
    }
    println!("| members | cbs | nodes | labels | ms | prioritised km |");
    println!("|---|---|---|---|---|---|");
    for subset in subsets {
        let all = plan::members(&scenario).unwrap();
        let members: Vec<Member> = all
            .into_iter()
            .enumerate()
            .filter(|(k, _)| subset.contains(k))
            .map(|(_, m)| m)
            .collect();
        let names: Vec<&str> = members.iter().map(|m| m.name.as_str()).collect();
        let mut go = || true;
        let mut budget = Budget::new(None, &mut go);
        let t = Instant::now();
        let c = planners::cbs(&members, &rules, max_nodes, &mut budget).unwrap();
        let ms = t.elapsed().as_secs_f64() * 1e3;
        let mut go = || true;
        let mut budget = Budget::new(None, &mut go);
        let p = planners::prioritised(&members, &rules, None, 1, 0, &mut budget).unwrap();
        let ended = match c.status {
            FleetStatus::Found => format!("proven {:.2} km", c.sum_cost.unwrap() * cell_km),
            FleetStatus::Stopped { lower_bound, .. } => {
                format!(
                    "stopped, at least {:.2} km",
                    lower_bound.unwrap_or(f64::NAN) * cell_km
                )
            }
            other => format!("{other:?}"),
        };
        let pri = p.sum_cost.map_or_else(
            || format!("{:?}", p.status),
            |c| format!("{:.2}", c * cell_km),
        );
        println!(
            "| {} | {ended} | {} | {} | {ms:.0} | {pri} |",
            names.join(", "),
            c.nodes,
            c.labels
        );
    }
}
