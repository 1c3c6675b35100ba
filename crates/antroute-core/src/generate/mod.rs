//! Random scenarios for testing planners beyond the presets: radars scattered over a square map,
//! start and target in opposite corners, outside every radar area, and a feasible lattice route
//! between them (checked with the exact `optimal` search before a scenario is returned). With
//! terrain (`generate_terrain`): eq. 9 peaks under a low-flying UAV, radar antennas above the
//! ground, and a feasible route of the 3D lattice, proven the same way.

use crate::error::{Error, Result};
use crate::planner::lattice_search::shortest_route;
use crate::scenario::{MapSpec, PeakSpec, RadarSpec, Scenario, TerrainSpec, ThreatModel, UavSpec};
use crate::world::World;

mod raster;
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64Mcg;
pub use raster::{BLOCK_COVERAGE, RASTER_KINDS, RasterKind, generate_raster};

/// Share of the map the radar areas cover on average.
const COVERAGE: f64 = 0.2;
/// Attempts before giving up on finding a scenario with a feasible route.
const ATTEMPTS: usize = 1000;

/// A random scenario of `size` x `size` cells of 3 km with between `threats.0` and `threats.1`
/// radars (inclusive). The same arguments give the same scenario.
pub fn generate(size: u32, threats: (usize, usize), seed: u64) -> Result<Scenario> {
    generate_with(size, threats, seed, false)
}

/// Largest map side of a generated terrain scenario: its 3D lattice is proven feasible by the
/// exact search before it is returned.
pub const MAX_TERRAIN_SIDE: u32 = 256;

/// A random terrain scenario: as `generate`, on cells of 1 km under eq. 9 peaks (between 3 and
/// 8 of 300 to 1200 m, spreads of 2 to 6 cells, on 50 m ground), with the terrain presets' UAV
/// (540 km/h, 4 g, 100 m above the ground, climbs of at most 10 deg, layers 100 m apart) and radar
/// antennas 10 to 30 m above the ground; a feasible route of the 3D lattice is proven to exist.
pub fn generate_terrain(size: u32, threats: (usize, usize), seed: u64) -> Result<Scenario> {
    if size > MAX_TERRAIN_SIDE {
        return Err(Error::parameter(
            "size",
            format!("with terrain must be in [8, {MAX_TERRAIN_SIDE}], got {size}"),
        ));
    }
    generate_with(size, threats, seed, true)
}

fn generate_with(size: u32, threats: (usize, usize), seed: u64, terrain: bool) -> Result<Scenario> {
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
                    height_m: terrain.then(|| (10.0 + 20.0 * rng.random::<f64>()).round()),
                    margin_km: None,
                    scan_s: None,
                }
            })
            .collect();
        let ground = terrain.then(|| {
            let peaks = 3 + (rng.random::<f64>() * 6.0) as usize;
            TerrainSpec {
                peaks: (0..peaks.min(8))
                    .map(|_| PeakSpec {
                        center: [
                            (rng.random::<f64>() * side).floor() - half as f64,
                            (rng.random::<f64>() * side).floor() - half as f64,
                        ],
                        height_m: (300.0 + 900.0 * rng.random::<f64>()).round(),
                        spread: [
                            (2.0 + 4.0 * rng.random::<f64>()).round(),
                            (2.0 + 4.0 * rng.random::<f64>()).round(),
                        ],
                    })
                    .collect(),
                base_m: 50.0,
                ..TerrainSpec::default()
            }
        });
        let uav = if terrain {
            UavSpec {
                speed_kmh: 540.0,
                max_load_factor: Some(4.0),
                min_clearance_m: Some(100.0),
                climb_angle_deg: Some(10.0),
                altitude_step_m: Some(100.0),
                ..UavSpec::default()
            }
        } else {
            UavSpec::default()
        };
        let kind = if terrain {
            "terrain scenario"
        } else {
            "scenario"
        };
        let scenario = Scenario {
            name: format!(
                "generated-{}{size}-{seed}",
                if terrain { "terrain-" } else { "" }
            ),
            description: format!("random {kind}: {size} x {size} cells, {n} radars, seed {seed}"),
            notes: Vec::new(),
            start,
            target,
            map: MapSpec {
                cells: [size, size],
                cell_km: if terrain { 1.0 } else { 3.0 },
                origin: Some([-half, -half]),
                geo_origin: None,
                cruise_alt_m: 100.0,
                alt_reference: Default::default(),
            },
            uav,
            threat: ThreatModel::default(),
            radars,
            no_fly: Vec::new(),
            obstacles: Vec::new(),
            terrain: ground,
            events: Vec::new(),
            fleet: None,
            members: Vec::new(),
        };
        if scenario.validate("generated").is_err() {
            continue;
        }
        let world = World::new(scenario);
        let feasible = if terrain {
            let Ok(Some(setup)) = crate::space3d::Setup3d::from_scenario(world.scenario()) else {
                continue;
            };
            matches!(
                crate::space3d::optimal(&world, &setup, || true),
                Ok(crate::space3d::Planned3d::Found(_))
            )
        } else {
            shortest_route(&world, None).is_some()
        };
        if feasible {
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
    fn generated_terrain_scenarios_are_valid_3d_feasible_and_reproducible() {
        for seed in 0..3 {
            let s = generate_terrain(24, (2, 4), seed).unwrap();
            assert_eq!(s, generate_terrain(24, (2, 4), seed).unwrap());
            let terrain = s.terrain.as_ref().expect("terrain");
            assert!((3..=8).contains(&terrain.peaks.len()));
            assert!(s.radars.iter().all(|r| r.height_m.is_some()));
            let world = World::new(s.clone());
            let setup = crate::space3d::Setup3d::from_scenario(&s).unwrap().unwrap();
            let crate::space3d::Planned3d::Found(route) =
                crate::space3d::optimal(&world, &setup, || true).unwrap()
            else {
                panic!("no 3D route on seed {seed}");
            };
            crate::space3d::verify(&world, &setup, &route).unwrap();
        }
        let e = generate_terrain(300, (2, 4), 0).unwrap_err().to_string();
        assert!(
            e.contains("`size`: with terrain must be in [8, 256], got 300"),
            "{e}"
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
