//! The world model that every planner shares: the validated scenario, its threat field and its
//! lattice, built once per scenario.

use crate::error::{Error, Result};
use crate::geom::{self, Point};
use crate::motion::{self, Lattice};
use crate::scenario::Scenario;
use crate::threat::ThreatField;
use std::any::Any;
use std::sync::{Arc, Mutex, OnceLock};

/// A scenario with everything derived from it.
#[derive(Debug, Clone)]
pub struct World {
    pub scenario: Scenario,
    pub threats: ThreatField,
    pub lattice: Lattice,
    /// The no-fly zones as point lists.
    pub zones: Vec<Vec<Point>>,
    grid8: OnceLock<Lattice>,
    derived: Derived,
}

/// Facts derived from the world on first use and kept for every later plan on it (replanning,
/// sweeps over seeds, a Python `Scenario` planned again). Each is a function of the world alone,
/// or of the world and the key it is kept under, so a kept value is the value a fresh computation
/// gives and no result depends on what was planned before.
#[derive(Default)]
struct Derived {
    distances: OnceLock<Vec<f64>>,
    /// Whether the target can be reached, keeping out of radar areas (index 1) or not (0).
    reachable: [OnceLock<bool>; 2],
    /// The set-up of the last plan that asked for one, under its key.
    setup: Mutex<Option<(String, Arc<dyn Any + Send + Sync>)>>,
}

impl Clone for Derived {
    /// A clone derives everything again on first use.
    fn clone(&self) -> Self {
        Derived::default()
    }
}

impl std::fmt::Debug for Derived {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Derived").finish_non_exhaustive()
    }
}

/// Most exact tests (a cell against a radar, a move against a radar or a zone edge, a point
/// against a zone edge) the world's set-up may make, about 10 s on one core: `World::within`
/// refuses a scenario whose `motion::move_tests` are more, before marking anything.
pub const MAX_SETUP_TESTS: u64 = 4_000_000_000;

impl World {
    /// Derives the threat field and lattice of a validated scenario, however long it takes:
    /// `within` is the bounded form for input from users.
    pub fn new(scenario: Scenario) -> Self {
        World::build(scenario, &|| false).expect("never given up")
    }

    /// `new`, refused with a `Limit` error naming the set-up when its move tests are estimated
    /// over `MAX_SETUP_TESTS`, and given up (None) when `give_up` says so, which it asks once
    /// per map row of each zone and radar (the time limit and Ctrl-C).
    pub fn within(scenario: Scenario, give_up: &dyn Fn() -> bool) -> Result<Option<Self>> {
        check_setup(&scenario)?;
        Ok(World::build(scenario, give_up))
    }

    fn build(scenario: Scenario, give_up: &dyn Fn() -> bool) -> Option<Self> {
        let threats = ThreatField::new(&scenario);
        let lattice = Lattice::new_within(&scenario, &threats, give_up)?;
        let zones = scenario.no_fly.iter().map(|z| z.points()).collect();
        Some(World {
            scenario,
            threats,
            lattice,
            zones,
            grid8: OnceLock::new(),
            derived: Derived::default(),
        })
    }

    /// The 8-connected grid without turn limit (built on first use), for heading-free baselines.
    pub fn grid8(&self) -> &Lattice {
        self.grid8
            .get_or_init(|| Lattice::grid8(&self.scenario, &self.threats))
    }

    /// The obstacle-aware distance, in cells, from every cell to the target along allowed lattice
    /// moves that keep out of radar areas, ignoring the turn limit (infinite where the target
    /// cannot be reached); found on first use.
    pub fn distances_to_target(&self) -> &[f64] {
        self.distances_within(&|| false).expect("never given up")
    }

    /// `distances_to_target`, or None when `give_up` said so before it was found (then nothing
    /// is kept).
    pub fn distances_within(&self, give_up: &dyn Fn() -> bool) -> Option<&[f64]> {
        let kept = &self.derived.distances;
        if kept.get().is_none() {
            let d = crate::planner::lattice::distances_within(self, self.target_index(), give_up)?;
            // another thread may have kept an equal one meanwhile
            let _ = kept.set(d);
        }
        kept.get().map(Vec::as_slice)
    }

    /// True if some sequence of allowed moves obeying the turn limit leads from the start to the
    /// target, keeping out of radar areas if `avoid_radar` (`Lattice::reachable`); proven on first
    /// use.
    pub fn reachable(&self, avoid_radar: bool) -> bool {
        self.reachable_within(avoid_radar, &|| false)
            .expect("never given up")
    }

    /// `reachable`, or None when `give_up` said so before the proof was done (then nothing is
    /// kept).
    pub fn reachable_within(&self, avoid_radar: bool, give_up: &dyn Fn() -> bool) -> Option<bool> {
        let kept = &self.derived.reachable[usize::from(avoid_radar)];
        if let Some(r) = kept.get() {
            return Some(*r);
        }
        let r = self.lattice.reachable_within(
            self.start_index(),
            self.target_index(),
            avoid_radar,
            give_up,
        )?;
        let _ = kept.set(r);
        Some(r)
    }

    /// The set-up a planner derives from this world under `key` (which must name everything
    /// `make` depends on besides the world): kept from the last call with the same key, else made
    /// now and kept in place of the one before. Planners on several threads may call it at once;
    /// each then gets a value equal to the kept one. A `make` that gives up (None: its time ran
    /// out) keeps nothing.
    pub fn cached<T: Any + Send + Sync>(
        &self,
        key: &str,
        make: impl FnOnce() -> Option<T>,
    ) -> Option<Arc<T>> {
        let lock = || {
            self.derived
                .setup
                .lock()
                .unwrap_or_else(|poisoned| poisoned.into_inner())
        };
        if let Some((k, value)) = lock().as_ref()
            && k == key
            && let Ok(value) = value.clone().downcast::<T>()
        {
            return Some(value);
        }
        // made outside the lock, so that other plans on this world do not wait for it
        let value = Arc::new(make()?);
        *lock() = Some((key.to_string(), value.clone()));
        Some(value)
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

/// Refuses a scenario whose set-up (marking the moves near its zones and radars, for its own
/// lattice and for the 8-connected grid of the grid baselines) would take more than
/// `MAX_SETUP_TESTS` tests.
pub fn check_setup(scenario: &Scenario) -> Result<()> {
    let dirs = motion::directions(scenario.uav.headings).len();
    let tests = motion::move_tests(scenario, dirs).max(motion::move_tests(scenario, 8));
    if tests <= MAX_SETUP_TESTS {
        return Ok(());
    }
    let field = match (scenario.radars.is_empty(), scenario.no_fly.is_empty()) {
        (false, true) => "radar",
        (true, false) => "no_fly",
        _ => "map.cells",
    };
    Err(Error::limit(
        &scenario.name,
        field,
        format!(
            "the set-up (the move tests near {} radars and {} no-fly zones on this {} x {} map) \
             would make about {:.1e} tests (limit {:.0e}, about 10 s); use fewer or smaller \
             radars and zones, or a coarser grid",
            scenario.radars.len(),
            scenario.no_fly.len(),
            scenario.map.cells[0],
            scenario.map.cells[1],
            tests as f64,
            MAX_SETUP_TESTS as f64
        ),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_set_up_is_kept_under_its_key_and_replaced_by_another() {
        let world = World::new(crate::presets::preset("paper-four-threats").unwrap());
        let mut made = 0;
        let a = world
            .cached("a", || {
                made += 1;
                Some(vec![1u8])
            })
            .unwrap();
        let a_again = world
            .cached("a", || {
                made += 1;
                Some(vec![2u8])
            })
            .unwrap();
        assert!(Arc::ptr_eq(&a, &a_again));
        let b = world
            .cached("b", || {
                made += 1;
                Some(vec![3u8])
            })
            .unwrap();
        assert_eq!((*b).clone(), vec![3u8]);
        // the same key with another type is made anew
        let c = world
            .cached("b", || {
                made += 1;
                Some(7u32)
            })
            .unwrap();
        assert_eq!(*c, 7);
        let a_new = world
            .cached("a", || {
                made += 1;
                Some(vec![4u8])
            })
            .unwrap();
        assert_eq!((*a_new).clone(), vec![4u8]);
        assert_eq!(made, 4);
        // a clone starts empty
        let clone = world.clone();
        assert_eq!(*clone.cached("a", || Some(vec![5u8])).unwrap(), vec![5u8]);
        // a set-up given up is not kept
        assert!(clone.cached("c", || None::<u8>).is_none());
        assert_eq!(*clone.cached("a", || Some(vec![6u8])).unwrap(), vec![5u8]);
    }

    #[test]
    fn derived_facts_match_a_fresh_computation() {
        let world = World::new(crate::presets::preset("paper-four-threats").unwrap());
        let fresh = crate::planner::lattice::distances_to(&world, world.target_index());
        assert_eq!(world.distances_to_target(), &fresh[..]);
        assert_eq!(world.distances_to_target(), &fresh[..]);
        for avoid in [false, true] {
            let proof = world
                .lattice
                .reachable(world.start_index(), world.target_index(), avoid);
            assert_eq!(world.reachable(avoid), proof);
            assert!(proof);
        }
    }
}
