//! The obstacles of a level flight over terrain (the flat-world baseline of docs/guide/terrain.md): at a fixed
//! altitude, the ground closer than `min_clearance_m` below it, and each radar's area at that
//! altitude, where the slant distance from the antenna is within the radius and the radar sees
//! the point over the terrain. The 2D planners plan around them (`planner::level_flight`); the 3D
//! checker (`check`) judges their routes on its own.

use super::cost::SAMPLE_SPACING_CELLS;
use super::lattice3d::RADIUS_SLACK_CELLS;
use super::params::Setup3d;
use super::shadow::{seen_on, sphere_interval};
use crate::clearance::SegmentObstacles;
use crate::geom::Point;
use crate::scenario::Scenario;
use crate::terrain::Terrain;

/// One radar as a level flight sees it.
#[derive(Debug, Clone, Copy)]
struct Antenna {
    center: Point,
    /// Antenna altitude, m AMSL.
    z: f64,
    radius: f64,
}

/// The obstacles at `altitude_m` over a scenario's terrain.
#[derive(Debug)]
pub struct LevelObstacles {
    terrain: Terrain,
    altitude_m: f64,
    clearance_m: f64,
    m_per_cell: f64,
    /// The radars whose sphere reaches the altitude (the others cannot see a level flight inside
    /// their radius).
    antennas: Vec<Antenna>,
}

impl LevelObstacles {
    /// The obstacles of a flight at `altitude_m` (m AMSL) over the ground of `setup`.
    pub fn new(scenario: &Scenario, setup: &Setup3d, altitude_m: f64) -> LevelObstacles {
        let terrain = setup.terrain.clone();
        let m_per_cell = scenario.map.cell_km * 1000.0;
        let antennas = setup
            .antennas(scenario)
            .map(|(r, center, z)| Antenna {
                center,
                z,
                // kept out of with its margin
                radius: scenario.radar_area_radius(r),
            })
            .filter(|a| ((altitude_m - a.z) / m_per_cell).abs() < a.radius + RADIUS_SLACK_CELLS)
            .collect();
        LevelObstacles {
            terrain,
            altitude_m,
            clearance_m: setup.params.min_clearance_m,
            m_per_cell,
            antennas,
        }
    }

    /// The altitude of the flight, m AMSL.
    pub fn altitude_m(&self) -> f64 {
        self.altitude_m
    }

    /// True if the level segment comes closer to the ground than the clearance: exact over the
    /// bilinear ground (`Terrain::lowest_clearance`), so at least as strict as the checker's
    /// samples.
    fn too_low(&self, a: Point, b: Point) -> bool {
        let z = self.altitude_m;
        z - self.terrain.max_on_segment(a, b) < self.clearance_m
            && self.terrain.lowest_clearance(a, z, b, z) < self.clearance_m
    }

    /// True if some point of the segment lies in a radar's sphere where the radar sees it,
    /// counting as seen from `SIGHT_MARGIN_M` below the exact lowest visible altitude: exact,
    /// the chord inside the sphere cut into pieces a sample spacing long, each proved hidden or
    /// found seen (`shadow::seen_on`).
    fn seen_inside(&self, a: Point, b: Point) -> bool {
        let z = self.altitude_m;
        let step = SAMPLE_SPACING_CELLS / a.dist(b).max(SAMPLE_SPACING_CELLS);
        self.antennas.iter().any(|r| {
            let inside = r.radius + RADIUS_SLACK_CELLS;
            sphere_interval((a, z), (b, z), (r.center, r.z), inside, self.m_per_cell).is_some_and(
                |chord| seen_on(&self.terrain, (r.center, r.z), (a, z), (b, z), chord, step),
            )
        })
    }
}

impl SegmentObstacles for LevelObstacles {
    fn blocks(&self, a: Point, b: Point) -> bool {
        self.too_low(a, b) || self.seen_inside(a, b)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::presets;

    #[test]
    fn the_ground_blocks_below_the_clearance_and_a_radar_where_it_sees_inside_its_radius() {
        let s = presets::preset("terrain-valley-radar").unwrap();
        let setup = Setup3d::from_scenario(&s).unwrap().unwrap();
        let r = &s.radars[0];
        let center = Point::new(r.center[0], r.center[1]);
        let ground = setup.terrain.height_at(center.x, center.y);
        let far = Point::new(-22.0, -22.0);
        let low = LevelObstacles::new(&s, &setup, ground + 150.0);
        // over the radar, within its radius and in its sight: blocked; far away at base level
        // plus the clearance: clear
        assert!(low.blocks(center, center));
        let next = Point::new(far.x + 1.0, far.y);
        let top = setup.terrain.max_on_segment(far, next);
        let just = LevelObstacles::new(&s, &setup, top + 100.0);
        assert!(!just.blocks(far, next));
        let under = LevelObstacles::new(&s, &setup, top + 99.0);
        assert!(under.blocks(far, next));
        // above the radar's sphere (the antenna 10 m up, the radius 10 km): no radar obstacle,
        // a metre below its top the radar is one
        let top_of_sphere = ground + 10.0 + r.radius * 1000.0 * s.map.cell_km;
        assert!(
            LevelObstacles::new(&s, &setup, top_of_sphere + 1.0)
                .antennas
                .is_empty()
        );
        let below = LevelObstacles::new(&s, &setup, top_of_sphere - 1.0);
        assert_eq!(below.antennas.len(), 1);
        assert!(below.blocks(center, center));
    }
}
