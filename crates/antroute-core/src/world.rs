//! The world model that every planner shares: the validated scenario, its threat field and its
//! lattice, built once per scenario.

use crate::geom::{self, Point};
use crate::motion::Lattice;
use crate::scenario::Scenario;
use crate::threat::ThreatField;
use std::sync::OnceLock;

/// A scenario with everything derived from it.
#[derive(Debug, Clone)]
pub struct World {
    pub scenario: Scenario,
    pub threats: ThreatField,
    pub lattice: Lattice,
    /// The no-fly zones as point lists.
    pub zones: Vec<Vec<Point>>,
    grid8: OnceLock<Lattice>,
}

impl World {
    /// Derives the threat field and lattice of a validated scenario.
    pub fn new(scenario: Scenario) -> Self {
        let threats = ThreatField::new(&scenario);
        let lattice = Lattice::new(&scenario, &threats);
        let zones = scenario.no_fly.iter().map(|z| z.points()).collect();
        World {
            scenario,
            threats,
            lattice,
            zones,
            grid8: OnceLock::new(),
        }
    }

    /// The 8-connected grid without turn limit (built on first use), for heading-free baselines.
    pub fn grid8(&self) -> &Lattice {
        self.grid8
            .get_or_init(|| Lattice::grid8(&self.scenario, &self.threats))
    }

    /// True if the straight segment stays on the map, enters no radar area and touches no no-fly
    /// zone: the collision check of the continuous planners.
    pub fn segment_clear(&self, a: Point, b: Point) -> bool {
        self.scenario.map.contains_point(a)
            && self.scenario.map.contains_point(b)
            && self.threats.segment_enters(a, b).is_none()
            && !self
                .zones
                .iter()
                .any(|z| geom::segment_touches_polygon(a, b, z))
    }

    /// Lattice index of the start cell.
    pub fn start_index(&self) -> usize {
        self.lattice.index(self.scenario.start)
    }

    /// Lattice index of the target cell.
    pub fn target_index(&self) -> usize {
        self.lattice.index(self.scenario.target)
    }
}
