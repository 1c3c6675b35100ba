//! Random scenarios for testing planners beyond the presets: radars scattered over a square map,
//! start and target in opposite corners, outside every radar area, and a feasible lattice route
//! between them (checked with the exact `optimal` search before a scenario is returned).

use crate::error::{Error, Result};
use crate::planner::lattice::shortest_route;
use crate::scenario::{MapSpec, RadarSpec, Scenario, ThreatModel, UavSpec};
use crate::world::World;
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64Mcg;

/// Share of the map the radar areas cover on average.
const COVERAGE: f64 = 0.2;
/// Attempts before giving up on finding a scenario with a feasible route.
const ATTEMPTS: usize = 1000;

/// A random scenario of `size` x `size` cells of 3 km with between `threats.0` and `threats.1`
/// radars (inclusive). The same arguments give the same scenario.
pub fn generate(size: u32, threats: (usize, usize), seed: u64) -> Result<Scenario> {
    if !(8..=crate::scenario::MAX_MAP_SIDE).contains(&size) {
        return Err(Error::parameter(
            "size",
            format!(
                "must be in [8, {}], got {size}",
                crate::scenario::MAX_MAP_SIDE
            ),
        ));
    }
    if threats.0 > threats.1 || threats.1 > crate::scenario::MAX_RADARS {
        return Err(Error::parameter(
            "threats",
            format!(
                "must be a range MIN..MAX with MIN <= MAX <= {}, got {}..{}",
                crate::scenario::MAX_RADARS,
                threats.0,
                threats.1
            ),
        ));
    }
    let mut rng = Pcg64Mcg::seed_from_u64(seed);
    let side = f64::from(size);
    let half = i64::from(size / 2);
    let corner = (side * 0.2).max(1.0);
    for _ in 0..ATTEMPTS {
        let n = threats.0 + (rng.random::<f64>() * (threats.1 - threats.0 + 1) as f64) as usize;
        let n = n.min(threats.1);
        let mean_radius = side * (COVERAGE / (std::f64::consts::PI * n.max(1) as f64)).sqrt();
        let cell = |rng: &mut Pcg64Mcg, lo: f64| (lo + rng.random::<f64>() * corner).floor() as i64;
        let start = [cell(&mut rng, 0.0) - half, cell(&mut rng, 0.0) - half];
        let target = [
            cell(&mut rng, side - corner) - half,
            cell(&mut rng, side - corner) - half,
        ];
        let radars: Vec<RadarSpec> = (0..n)
            .map(|_| {
                let radius =
                    ((mean_radius * (0.7 + 0.6 * rng.random::<f64>())) * 10.0).round() / 10.0;
                let x = (rng.random::<f64>() * side).floor() - half as f64;
                let y = (rng.random::<f64>() * side).floor() - half as f64;
                RadarSpec {
                    center: [x, y],
                    radius: radius.max(0.5),
                    name: None,
                    height_m: None,
                }
            })
            .collect();
        let scenario = Scenario {
            name: format!("generated-{size}-{seed}"),
            description: format!("random scenario: {size} x {size} cells, {n} radars, seed {seed}"),
            notes: Vec::new(),
            start,
            target,
            map: MapSpec {
                cells: [size, size],
                cell_km: 3.0,
                origin: Some([-half, -half]),
                geo_origin: None,
                cruise_alt_m: 100.0,
                alt_reference: Default::default(),
            },
            uav: UavSpec::default(),
            threat: ThreatModel::default(),
            radars,
            no_fly: Vec::new(),
            terrain: None,
            events: Vec::new(),
        };
        if scenario.validate("generated").is_err() {
            continue;
        }
        let world = World::new(scenario);
        if shortest_route(&world, None).is_some() {
            return Ok(world.scenario);
        }
    }
    Err(Error::parameter(
        "threats",
        format!("no scenario with a feasible route found in {ATTEMPTS} attempts; use fewer radars"),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn generated_scenarios_are_valid_solvable_and_reproducible() {
        for seed in 0..10 {
            let s = generate(32, (4, 8), seed).unwrap();
            assert!((4..=8).contains(&s.radars.len()));
            s.validate("g").unwrap();
            assert_eq!(s, generate(32, (4, 8), seed).unwrap());
            let again = Scenario::from_toml_str(&s.to_toml(), "g.toml").unwrap();
            assert_eq!(s, again);
        }
        assert_ne!(
            generate(32, (4, 8), 1).unwrap(),
            generate(32, (4, 8), 2).unwrap()
        );
    }

    #[test]
    fn bad_ranges_are_refused() {
        assert!(
            generate(32, (8, 4), 0)
                .unwrap_err()
                .to_string()
                .contains("MIN <= MAX")
        );
        assert!(
            generate(4, (1, 2), 0)
                .unwrap_err()
                .to_string()
                .contains("size")
        );
    }
}
