//! The world model that every planner shares: the validated scenario, its threat field and its
//! lattice, built once per scenario.

use crate::clearance;
use crate::error::{Error, Result};
use crate::geom::Point;
use crate::motion::{self, Lattice};
use crate::scenario::{Bitmap, NoFlyZone, RadarSpec, Scenario};
use crate::threat::{Radar, ThreatField};
use std::any::Any;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex, OnceLock};

/// A scenario with everything derived from it. Its parts are read through `scenario()`,
/// `threats()`, `lattice()` and `zones()`; a world is made only by the constructors, which
/// validate the scenario, and changed only by its updates, which keep every part and every kept
/// fact consistent (a planner's unchecked reads rely on the kept facts matching the lattice).
///
/// ```
/// use antroute_core::{presets, world::World};
/// let world = World::new(presets::preset("paper-four-threats").unwrap());
/// assert_eq!(world.lattice().dirs.len(), 16);
/// assert_eq!(world.threats().radars.len(), world.scenario().radars.len());
/// ```
///
/// Replacing a part from outside, as in the sequence that once read out of bounds (a plan, then
/// the 16-heading lattice swapped for an 8-heading one, then a plan), does not compile:
///
/// ```compile_fail
/// use antroute_core::{motion::Lattice, presets, world::World};
/// let mut world = World::new(presets::preset("paper-four-threats").unwrap());
/// let mut eight = world.scenario().clone();
/// eight.uav.headings = 8;
/// world.lattice = Lattice::new(&eight, world.threats());
/// ```
#[derive(Debug)]
pub struct World {
    pub(crate) scenario: Scenario,
    pub(crate) threats: ThreatField,
    pub(crate) lattice: Lattice,
    /// The no-fly zones as point lists, each followed by its margin's polygons
    /// (`Scenario::zone_polygons`).
    pub(crate) zones: Vec<Vec<Point>>,
    /// The cells blocked by the obstacle rasters (all layers), if any.
    pub(crate) blocked: Option<Bitmap>,
    grid8: OnceLock<Lattice>,
    /// Obstacles beyond the scenario's radars and zones (a level flight's terrain and masked
    /// radar areas, `with_obstacles`), in the move marks of both lattices and `segment_clear`.
    obstacles: Option<Arc<dyn clearance::SegmentObstacles>>,
    derived: Derived,
    /// This world's identity: unique among the worlds of the process, and new after each
    /// update, so that a fact kept under it is never read for another world.
    version: u64,
    /// The identity of its map, threats and target: new after each update but `set_start`;
    /// the planners' set-ups (`cached`), which do not depend on the start, are kept under it.
    map_version: u64,
    /// The identity of its map, zones and target, radars left out: new after each update but
    /// `set_start` and a radar added or removed; the set-ups that do not depend on the radars
    /// (`cached_across_radars`) are kept under it.
    ground_version: u64,
}

/// The next world identity.
fn next_version() -> u64 {
    static NEXT: AtomicU64 = AtomicU64::new(1);
    NEXT.fetch_add(1, Ordering::Relaxed)
}

impl Clone for World {
    /// A clone is a world of its own: a new identity, and everything derived again on first use.
    fn clone(&self) -> Self {
        let version = next_version();
        World {
            scenario: self.scenario.clone(),
            threats: self.threats.clone(),
            lattice: self.lattice.clone(),
            zones: self.zones.clone(),
            blocked: self.blocked.clone(),
            grid8: self.grid8.clone(),
            obstacles: self.obstacles.clone(),
            derived: Derived::default(),
            version,
            map_version: version,
            ground_version: version,
        }
    }
}

/// Most set-ups kept per world (`World::cached`), the least recently used dropped first: a 3D
/// colony keeps four (the lattice's ground and radar tables, the distance field, the move
/// weights), and two parameter sets alternating keep theirs.
pub const MAX_KEPT_SETUPS: usize = 6;

/// Most bytes the kept set-ups of one world hold together (`Footprint`); the newest is kept
/// whatever its size.
pub const MAX_KEPT_SETUP_BYTES: usize = 512 << 20;

/// The bytes a kept set-up holds, for bounding what a world keeps.
pub trait Footprint {
    fn footprint(&self) -> usize;
}

impl<T> Footprint for Vec<T> {
    fn footprint(&self) -> usize {
        self.len() * std::mem::size_of::<T>()
    }
}

macro_rules! scalar_footprint {
    ($($t:ty),*) => {$(
        impl Footprint for $t {
            fn footprint(&self) -> usize {
                std::mem::size_of::<$t>()
            }
        }
    )*};
}
scalar_footprint!(u8, u16, u32, u64, usize, i32, i64, f32, f64, bool);

/// One kept set-up: the world identity and key it was made under, and its size.
struct Kept {
    version: u64,
    /// Kept under `ground_version` (`cached_across_radars`) rather than `map_version`.
    across_radars: bool,
    key: String,
    value: Arc<dyn Any + Send + Sync>,
    bytes: usize,
}

/// Facts derived from the world on first use and kept for every later plan on it (replanning,
/// sweeps over seeds, a Python `Scenario` planned again). Each is a function of the world alone,
/// or of the world and the key it is kept under, so a kept value is the value a fresh computation
/// gives and no result depends on what was planned before. An update drops exactly the facts
/// that depend on what it changed: a new start (`set_start`) only the reachability proofs (the
/// distance field and the planners' set-ups depend on the map, its threats and the target, not
/// on the start); a radar added or removed everything but the proof that keeps no radar out
/// (index 0 of `reachable`) and the set-ups kept across radars (`cached_across_radars`: the 3D
/// lattice's ground tables), since the threat of a radar (P = C / d^4) reaches every cell; a
/// no-fly zone everything.
#[derive(Default)]
struct Derived {
    distances: OnceLock<Vec<f64>>,
    /// Whether the target can be reached, keeping out of radar areas (index 1) or not (0).
    reachable: [OnceLock<bool>; 2],
    /// The set-ups planners asked for, least recently used first.
    setups: Mutex<Vec<Kept>>,
}

/// What an update changed, for dropping exactly what depends on it (`Derived`).
#[derive(Clone, Copy, PartialEq, Eq)]
enum Touched {
    Start,
    Radars,
    Zones,
}

impl std::fmt::Debug for Derived {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Derived").finish_non_exhaustive()
    }
}

/// Most working memory one plan may take, estimated before anything large is allocated (the 2D
/// planners' and the 3D lattice's, `space3d`).
pub const MAX_PLAN_BYTES: u64 = 4 << 30;

/// Most exact tests (a cell against a radar, a move against a radar or a zone edge, a point
/// against a zone edge) the world's set-up may make, about 10 s on one core: `World::within`
/// refuses a scenario whose `motion::move_tests` are more, before marking anything.
pub const MAX_SETUP_TESTS: u64 = 4_000_000_000;

impl World {
    /// Derives the threat field and lattice of a scenario, however long it takes: `within` is
    /// the bounded form for input from users.
    ///
    /// # Panics
    ///
    /// If the scenario breaks a rule of `Scenario::validate` (a scenario parsed or generated by
    /// this crate never does; one changed by hand may): `try_new` returns that error instead.
    pub fn new(scenario: Scenario) -> Self {
        match World::try_new(scenario) {
            Ok(world) => world,
            Err(e) => panic!("World::new: {e}"),
        }
    }

    /// `new`, with the scenario's rule it breaks as the error.
    pub fn try_new(scenario: Scenario) -> Result<Self> {
        scenario.validate(&scenario.name)?;
        scenario.check_terrain_loaded(&scenario.name)?;
        scenario.check_obstacles_loaded(&scenario.name)?;
        Ok(World::build(scenario, &|| false).expect("never given up"))
    }

    /// `new`, refused with the broken rule when the scenario breaks one, with a `Limit` error
    /// naming the set-up when its move tests are estimated over `MAX_SETUP_TESTS`, and given up
    /// (None) when `give_up` says so, which it asks once per map row of each zone and radar (the
    /// time limit and Ctrl-C).
    pub fn within(scenario: Scenario, give_up: &dyn Fn() -> bool) -> Result<Option<Self>> {
        scenario.validate(&scenario.name)?;
        scenario.check_terrain_loaded(&scenario.name)?;
        scenario.check_obstacles_loaded(&scenario.name)?;
        check_setup(&scenario)?;
        Ok(World::build(scenario, give_up))
    }

    fn build(scenario: Scenario, give_up: &dyn Fn() -> bool) -> Option<Self> {
        let threats = ThreatField::new(&scenario);
        let lattice = Lattice::new_within(&scenario, &threats, give_up)?;
        let zones = scenario.all_zone_polygons();
        let blocked = scenario.obstacle_bitmap();
        let version = next_version();
        Some(World {
            scenario,
            threats,
            lattice,
            zones,
            blocked,
            grid8: OnceLock::new(),
            obstacles: None,
            derived: Derived::default(),
            version,
            map_version: version,
            ground_version: version,
        })
    }

    /// The validated scenario this world was derived from (after its updates).
    pub fn scenario(&self) -> &Scenario {
        &self.scenario
    }

    /// The radar threat field.
    pub fn threats(&self) -> &ThreatField {
        &self.threats
    }

    /// The world of `scenario` (validated as `try_new` does) with `obstacles` besides its radars
    /// and zones: every move of its lattice and of the 8-connected grid that they block is
    /// cleared, and `segment_clear` asks them too. The 2D world of a level flight over terrain
    /// (`planner::level_flight`).
    pub fn with_obstacles(
        scenario: Scenario,
        obstacles: Arc<dyn clearance::SegmentObstacles>,
    ) -> Result<Self> {
        let mut world = World::try_new(scenario)?;
        let mut grid = Lattice::grid8(&world.scenario, &world.threats);
        world.lattice.clear_blocked(&*obstacles);
        grid.clear_blocked(&*obstacles);
        world.grid8 = OnceLock::from(grid);
        world.obstacles = Some(obstacles);
        Ok(world)
    }

    /// The obstacles beyond the scenario's radars and zones (`with_obstacles`), if any.
    pub fn obstacles(&self) -> Option<&dyn clearance::SegmentObstacles> {
        self.obstacles.as_deref()
    }

    /// The scenario's (cell, heading) lattice: which moves each cell allows.
    pub fn lattice(&self) -> &Lattice {
        &self.lattice
    }

    /// The polygons every route keeps off: the no-fly zones as point lists, in the scenario's
    /// order, each followed by the polygons of its margin (`Scenario::zone_polygons`).
    pub fn zones(&self) -> &[Vec<Point>] {
        &self.zones
    }

    /// The cells blocked by the obstacle rasters (all layers together), or None without any.
    pub fn blocked(&self) -> Option<&Bitmap> {
        self.blocked.as_ref()
    }

    /// This world's identity: unique among the worlds of the process and new after every update
    /// (a clone has its own), for keying facts derived from it outside the world.
    pub fn version(&self) -> u64 {
        self.version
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
            let d = crate::distance_field::distances_within(
                &self.lattice,
                self.target_index(),
                give_up,
            )?;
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
        // guided by the distance field where it was found already (the colony's visibility):
        // the same answer, sooner
        let (start, target) = (self.start_index(), self.target_index());
        let r = match self.derived.distances.get() {
            Some(guide) => {
                self.lattice
                    .reachable_guided(start, target, avoid_radar, guide, give_up)?
            }
            None => self
                .lattice
                .reachable_within(start, target, avoid_radar, give_up)?,
        };
        let _ = kept.set(r);
        Some(r)
    }

    /// The set-up a planner derives from this world under `key` (which must name everything
    /// `make` depends on besides the world, and the start among them if it depends on it: a
    /// set-up is kept when only the start changes, `set_start`): kept from an earlier call with
    /// the same key on this world's map (the identity of its map, threats and target is part of
    /// the key), else made now and kept. Up to
    /// `MAX_KEPT_SETUPS` set-ups of at most `MAX_KEPT_SETUP_BYTES` together are kept, the least
    /// recently used dropped first, so that plans alternating a few parameter sets do not make
    /// theirs again. Planners on several threads may call it at once; each then gets a value
    /// equal to the kept one. A `make` that gives up (None: its time ran out) keeps nothing.
    pub fn cached<T: Any + Send + Sync + Footprint>(
        &self,
        key: &str,
        make: impl FnOnce() -> Option<T>,
    ) -> Option<Arc<T>> {
        self.cached_as(key, false, make)
    }

    /// `cached` for a set-up that depends on neither the start nor the radars (`key` names
    /// everything else it depends on besides the map, the zones and the target): kept also when
    /// a radar is added or removed (a replan after a pop-up then reads it again).
    pub fn cached_across_radars<T: Any + Send + Sync + Footprint>(
        &self,
        key: &str,
        make: impl FnOnce() -> Option<T>,
    ) -> Option<Arc<T>> {
        self.cached_as(key, true, make)
    }

    /// The identity a set-up is kept under.
    fn kept_version(&self, across_radars: bool) -> u64 {
        if across_radars {
            self.ground_version
        } else {
            self.map_version
        }
    }

    /// `cached` (`across_radars` false) or `cached_across_radars`.
    fn cached_as<T: Any + Send + Sync + Footprint>(
        &self,
        key: &str,
        across_radars: bool,
        make: impl FnOnce() -> Option<T>,
    ) -> Option<Arc<T>> {
        let version = self.kept_version(across_radars);
        let current = |k: &Kept| k.version == self.kept_version(k.across_radars);
        let lock = || {
            self.derived
                .setups
                .lock()
                .unwrap_or_else(|poisoned| poisoned.into_inner())
        };
        {
            let mut kept = lock();
            if let Some(i) = kept.iter().position(|k| {
                k.across_radars == across_radars
                    && k.version == version
                    && k.key == key
                    && k.value.is::<T>()
            }) {
                let hit = kept.remove(i);
                let value = hit.value.clone().downcast::<T>().ok();
                kept.push(hit);
                return value;
            }
        }
        // made outside the lock, so that other plans on this world do not wait for it
        let value = Arc::new(make()?);
        let mut kept = lock();
        kept.retain(|k| !(k.key == key && k.across_radars == across_radars) && current(k));
        kept.push(Kept {
            version,
            across_radars,
            key: key.to_string(),
            value: value.clone(),
            bytes: value.footprint(),
        });
        while kept.len() > MAX_KEPT_SETUPS
            || (kept.len() > 1
                && kept.iter().map(|k| k.bytes).sum::<usize>() > MAX_KEPT_SETUP_BYTES)
        {
            kept.remove(0);
        }
        Some(value)
    }

    /// The set-up of type `T` kept across radars (`cached_across_radars`) under a key that starts
    /// with `prefix`, the most recently used first, if this world keeps one: what a set-up that
    /// depends on the radars may be made from, for the radars it shares with the world's now
    /// (the 3D lattice's radar tables after a pop-up: only the new radar's part is made).
    pub fn kept_across_radars_like<T: Any + Send + Sync>(&self, prefix: &str) -> Option<Arc<T>> {
        let kept = self
            .derived
            .setups
            .lock()
            .unwrap_or_else(|poisoned| poisoned.into_inner());
        kept.iter()
            .rev()
            .find(|k| {
                k.across_radars
                    && k.version == self.ground_version
                    && k.key.starts_with(prefix)
                    && k.value.is::<T>()
            })
            .and_then(|k| k.value.clone().downcast::<T>().ok())
    }

    /// How many set-ups this world keeps (`cached`).
    pub fn kept_setups(&self) -> usize {
        self.derived
            .setups
            .lock()
            .unwrap_or_else(|poisoned| poisoned.into_inner())
            .len()
    }

    /// Adds a radar (as the scenario's last), validated as the scenario loader validates it
    /// (`Scenario::add_radar`: the error names `radar[i]`), and within the set-up limit. The threat field gains it, the
    /// moves it blocks are cleared in the cells near it only, and what depends on them (the
    /// distance field, the reachability proofs, the planners' kept set-ups) is derived again on
    /// next use: the world then plans exactly as one made anew from the updated scenario.
    pub fn add_radar(&mut self, radar: RadarSpec) -> Result<()> {
        let mut next = self.scenario.clone();
        next.add_radar(radar)?;
        check_setup(&next)?;
        let added = Radar::of(&next, next.radars.last().expect("just added"));
        self.threats.radars.push(added);
        self.lattice.add_radar(&added);
        if let Some(grid) = self.grid8.get_mut() {
            grid.add_radar(&added);
        }
        self.changed(next, Touched::Radars);
        Ok(())
    }

    /// Removes the radar `index` (the others keep their order) and gives it back; the radar
    /// marks of the cells near it are made again from the radars that remain, the rest as for
    /// `add_radar`.
    pub fn remove_radar(&mut self, index: usize) -> Result<RadarSpec> {
        let mut next = self.scenario.clone();
        let spec = next.remove_radar(index)?;
        check_setup(&next)?;
        let removed = self.threats.radars.remove(index);
        self.lattice.remove_radar(&removed, &self.threats);
        if let Some(grid) = self.grid8.get_mut() {
            grid.remove_radar(&removed, &self.threats);
        }
        self.changed(next, Touched::Radars);
        Ok(spec)
    }

    /// Adds a no-fly zone (as the scenario's last), validated as the scenario loader validates
    /// it (`Scenario::add_no_fly`: the error names
    /// `no_fly[i].polygon`, or the start or target it would cover), and within the set-up limit.
    /// The moves it touches are cleared in the cells near it only; the rest as for `add_radar`.
    pub fn add_no_fly(&mut self, zone: NoFlyZone) -> Result<()> {
        let mut next = self.scenario.clone();
        next.add_no_fly(zone)?;
        check_setup(&next)?;
        for points in next.zone_polygons(next.no_fly.last().expect("just added")) {
            self.lattice.add_zone(&points);
            if let Some(grid) = self.grid8.get_mut() {
                grid.add_zone(&points);
            }
            self.zones.push(points);
        }
        self.changed(next, Touched::Zones);
        Ok(())
    }

    /// Removes the no-fly zone `index` (the others keep their order) and gives it back; the zone
    /// marks of the cells near it are made again from the zones that remain.
    pub fn remove_no_fly(&mut self, index: usize) -> Result<NoFlyZone> {
        let mut next = self.scenario.clone();
        let zone = next.remove_no_fly(index)?;
        check_setup(&next)?;
        let removed = self.scenario.zone_polygons(&zone);
        self.zones = next.all_zone_polygons();
        let blocked = self.blocked.as_ref();
        for poly in &removed {
            self.lattice.remove_zone(poly, &self.zones, blocked);
            if let Some(grid) = self.grid8.get_mut() {
                grid.remove_zone(poly, &self.zones, blocked);
            }
        }
        self.changed(next, Touched::Zones);
        Ok(zone)
    }

    /// Moves the start to `cell`, flying `heading_deg` there (the first move then obeys the
    /// turn limit from it, as `uav.start_heading_deg` says; a start heading range is dropped):
    /// the state a UAV in flight replans from. Validated as the loader validates a start (on the
    /// map, outside radar areas and zones, not the target). Only the first moves change: the
    /// reachability proofs are derived again on next use, and the distance field and the
    /// planners' set-ups (the colony's move weights), which do not depend on the start, are kept.
    pub fn set_start(&mut self, cell: [i64; 2], heading_deg: f64) -> Result<()> {
        let mut next = self.scenario.clone();
        next.start = cell;
        next.uav.start_heading_deg = Some(heading_deg);
        next.uav.start_heading_range_deg = None;
        next.validate(&next.name)?;
        self.lattice.start_dirs = crate::scenario::headings::start_directions(&next.uav);
        self.changed(next, Touched::Start);
        Ok(())
    }

    /// Sets the budget of risk mode (`threat.max_length_km`, `threat.max_detection`; the factor
    /// of the shortest route is then resolved, as a flight does at take-off): what a replan
    /// keeps. The move hazards and bounds do not depend on it, and stay kept.
    pub fn set_risk_budget(
        &mut self,
        max_length_km: Option<f64>,
        max_detection: Option<f64>,
    ) -> Result<()> {
        let mut next = self.scenario.clone();
        next.threat.max_length_km = max_length_km;
        next.threat.max_length_factor = None;
        next.threat.max_detection = max_detection;
        next.validate(&next.name)?;
        self.changed(next, Touched::Start);
        Ok(())
    }

    /// Takes the updated scenario, drops the facts that depend on what changed (`Derived`), and
    /// takes a new identity (and a new map identity unless only the start changed), so that
    /// nothing kept under the old one is read again.
    fn changed(&mut self, next: Scenario, touched: Touched) {
        // a zone or radar removed resets the marks near it: the extra obstacles clear theirs again
        if touched != Touched::Start
            && let Some(o) = self.obstacles.clone()
        {
            self.lattice.clear_blocked(&*o);
            if let Some(grid) = self.grid8.get_mut() {
                grid.clear_blocked(&*o);
            }
        }
        self.scenario = next;
        self.version = next_version();
        let kept = std::mem::take(&mut self.derived);
        if touched == Touched::Start {
            self.derived.distances = kept.distances;
            self.derived.setups = kept.setups;
            return;
        }
        self.map_version = self.version;
        if touched == Touched::Radars {
            // the proof that keeps no radar out reads the zones and the map only
            let [radar_free, _] = kept.reachable;
            self.derived.reachable[0] = radar_free;
        }
        if touched == Touched::Radars && self.obstacles.is_none() {
            // so do the set-ups kept across radars (extra obstacles may be made of radars)
            let mut setups = kept.setups.into_inner().unwrap_or_else(|p| p.into_inner());
            setups.retain(|k| k.across_radars);
            self.derived.setups = Mutex::new(setups);
        } else {
            self.ground_version = self.version;
        }
    }

    /// True if the straight segment stays on the map, enters no radar area and touches no no-fly
    /// zone or blocked cell (`clearance`, no slack): the collision check of the any-angle planners.
    pub fn segment_clear(&self, a: Point, b: Point) -> bool {
        clearance::segment_clear(
            &self.scenario.map,
            &self.threats,
            &self.zones,
            a,
            b,
            clearance::EXACT,
        ) && self
            .blocked
            .as_ref()
            .is_none_or(|blocked| !clearance::touches_blocked(blocked, self.lattice.origin, a, b))
            && self.obstacles.as_ref().is_none_or(|o| !o.blocks(a, b))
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
mod tests;
