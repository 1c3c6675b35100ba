//! The world model that every planner shares: the validated scenario, its threat field and its
//! lattice, built once per scenario.

use crate::motion::Lattice;
use crate::scenario::Scenario;
use crate::threat::ThreatField;

/// A scenario with everything derived from it.
#[derive(Debug, Clone)]
pub struct World {
    pub scenario: Scenario,
    pub threats: ThreatField,
    pub lattice: Lattice,
}

impl World {
    /// Derives the threat field and lattice of a validated scenario.
    pub fn new(scenario: Scenario) -> Self {
        let threats = ThreatField::new(&scenario);
        let lattice = Lattice::new(&scenario, &threats);
        World {
            scenario,
            threats,
            lattice,
        }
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
