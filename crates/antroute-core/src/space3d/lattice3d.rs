//! The 3D lattice as a state space: a state is (cell, heading, altitude layer); a move is a move
//! of the 2D lattice (its turn sets, its no-fly and map marks) that may also change layer within
//! the climb angle, whose straight 3D segment keeps the clearance above the bilinear ground
//! (exact, `Terrain::lowest_clearance`) and enters no radar's area where the radar sees it
//! (exact at every point of the move, `shadow`: the sight at its sample points, `sight`, and a
//! floor under it between them). `optimal` is `space::cheapest_route` over it.

use super::cost::{self, MoveProfile, Weights};
use super::layers::Layers;
use super::params::Setup3d;
use super::shadow::{Floor, seen_on, sphere_interval};
use super::sight::SIGHT_MARGIN_M;
use crate::error::{Error, Result, num};
use crate::geom::Point;
use crate::motion::Lattice;
use crate::scenario::Combine;
use crate::space::StateSpace;
use crate::terrain::Terrain;
use crate::world::{MAX_PLAN_BYTES, World};
use std::ops::RangeInclusive;
use std::sync::Arc;
use tables::{GroundTables3d, RadarTables3d};

mod tables;

/// No layer (in the tables of lowest allowed layers).
const NONE: u8 = u8::MAX;
/// Slack on a radar's radius, cells: a sample point within it of the sphere counts as inside, so
/// that the checker's own rounding never finds a point inside that the planner found outside.
pub(crate) const RADIUS_SLACK_CELLS: f64 = 1e-6;
/// Most states of the 3D lattice (the exact search keeps 32-bit parents).
pub const MAX_STATES: u64 = 1 << 31;

/// One radar as the 3D lattice sees it.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Antenna {
    center: Point,
    /// Antenna altitude, m AMSL.
    z: f64,
    radius: f64,
    /// C of eq. 1, cells^4.
    c: f64,
}

/// A sample point of a move near a radar: the altitude from which the radar is taken to see it
/// (the exact lowest visible altitude less `SIGHT_MARGIN_M`; +inf beyond the radar's reach),
/// its squared horizontal distance to the antenna, cells^2, and the floor of the stretch from
/// it to the next sample (`shadow::floor_between`: a move below it by `SIGHT_MARGIN_M` there is
/// seen nowhere on it; +inf where the stretch stays out of the radar's area).
#[derive(Debug, Clone, Copy)]
struct Sample {
    seen_from: f64,
    h2: f64,
    floor: Floor,
}

/// A move near a radar: the radar, the first of its `sample_intervals + 1` samples, and the
/// altitude below which the radar sees no point of it (the lowest of its stretches' floors,
/// `Sample::floor`, less `SIGHT_MARGIN_M`), which settles most moves in one comparison.
#[derive(Debug, Clone, Copy)]
struct Near {
    radar: u32,
    first: u32,
    hidden_below: f64,
}

/// The 3D lattice of a world and a 3D set-up.
pub struct Space3d<'a> {
    lattice: &'a Lattice,
    terrain: &'a Terrain,
    pub layers: Layers,
    /// Headings, cells, layers.
    d: usize,
    nl: usize,
    start: usize,
    target: usize,
    pub start_layer: usize,
    pub target_layer: usize,
    cell_km: f64,
    weights: Weights,
    combine: Combine,
    /// Per direction: the most layers a move along it may climb or descend.
    climb: Vec<usize>,
    /// Per direction: its sample intervals (`cost::sample_intervals`).
    intervals: Vec<usize>,
    /// Per direction and layer change dl (index `k * width + dl + max_climb`): 3D length, km.
    len_km: Vec<f64>,
    width: usize,
    max_climb: usize,
    antennas: Vec<Antenna>,
    /// The clearance tables, kept with the world for its later plans, radar updates included.
    ground: Arc<GroundTables3d>,
    /// The radar tables, kept with the world for its later plans.
    tables: Arc<RadarTables3d>,
    /// Metres per cell.
    m_per_cell: f64,
    clearance_m: f64,
    /// Per cell: squared horizontal distance to the target, km^2.
    to_target2: Vec<f64>,
    /// Lower-bound factor: every km costs at least this much.
    per_km_floor: f64,
}

/// A fingerprint of the antennas' exact values, in order (FNV-1a over their bits), for the key
/// the radar tables are kept under; a kept table is also compared antenna by antenna.
fn antennas_fingerprint(antennas: &[Antenna]) -> u64 {
    antennas
        .iter()
        .flat_map(|a| [a.center.x, a.center.y, a.z, a.radius, a.c])
        .fold(0xcbf2_9ce4_8422_2325, |h, w| {
            (h ^ w.to_bits()).wrapping_mul(0x100_0000_01b3)
        })
}

/// The bytes a 3D `optimal` search takes: per state its cost, parent and closed flag and about
/// one open-list entry (24 bytes) per state, and the tables.
pub fn estimated_bytes(world: &World, layers: usize) -> u64 {
    let lattice = world.lattice();
    let states = lattice.cell_count() as u64 * lattice.dirs.len() as u64 * layers as u64;
    states * (13 + 24) + table_bytes(world, layers)
}

/// The bytes of the 3D lattice's own tables (`Space3d`), which any planner over it keeps.
pub fn table_bytes(world: &World, layers: usize) -> u64 {
    let lattice = world.lattice();
    let cells = lattice.cell_count() as u64;
    let d = lattice.dirs.len() as u64;
    cells * d * (layers as u64 + 16) + cells * 8
}

impl<'a> Space3d<'a> {
    /// The 3D lattice of `world` under `setup`, refused (before any table is allocated) when the
    /// set-up breaks a rule or the search would exceed `MAX_STATES` or `world::MAX_PLAN_BYTES`.
    pub fn new(world: &'a World, setup: &'a Setup3d) -> Result<Space3d<'a>> {
        let scenario = world.scenario();
        let source = scenario.name.as_str();
        setup.validate(scenario)?;
        let params = &setup.params;
        let terrain = &setup.terrain;
        let layers = Layers::of(source, terrain, params)?;
        let lattice = world.lattice();
        let (cells, d, nl) = (lattice.cell_count(), lattice.dirs.len(), layers.count);
        let states = cells as u64 * d as u64 * nl as u64;
        let bytes = estimated_bytes(world, nl);
        if states > MAX_STATES || bytes > MAX_PLAN_BYTES {
            return Err(Error::limit(
                source,
                "uav.altitude_step_m",
                format!(
                    "the 3D lattice of {} x {} cells x {d} headings x {nl} layers has {states} \
                     states and would need about {:.1} GiB (limits {MAX_STATES} states, {:.0} \
                     GiB); use a larger altitude_step_m, a lower ceiling_m or a coarser grid",
                    lattice.cols,
                    lattice.rows,
                    bytes as f64 / f64::from(1u32 << 30),
                    MAX_PLAN_BYTES as f64 / f64::from(1u32 << 30)
                ),
            ));
        }
        let clearance = params.min_clearance_m;
        let cell_km = scenario.map.cell_km;
        let (start, target) = (world.start_index(), world.target_index());
        let end_layer =
            |cell: usize, given: Option<f64>, field: &str| -> Result<usize> {
                let p = lattice.point(cell);
                let ground = terrain.height_at(p.x, p.y);
                match given {
                Some(z) => layers.layer_of(source, field, z, ground, clearance),
                None => layers.lowest_above(ground, clearance).ok_or_else(|| {
                    Error::scenario(
                        source,
                        "uav.ceiling_m",
                        format!(
                            "the ground at the {} is {} m: with min_clearance_m {} no layer up to \
                             the ceiling, {} m, is high enough there",
                            if field.contains("start") { "start" } else { "target" },
                            num(ground),
                            num(clearance),
                            num(layers.top())
                        ),
                    )
                }),
            }
            };
        let start_layer = end_layer(start, params.start_alt_m, "uav.start_alt_m")?;
        let target_layer = end_layer(target, params.target_alt_m, "uav.target_alt_m")?;
        let tan = params.climb_angle_deg.to_radians().tan();
        let climb: Vec<usize> = lattice
            .dir_len
            .iter()
            .map(|&l| {
                let most = tan * l * cell_km * 1000.0 / layers.step;
                ((most + 1e-9).floor() as usize).min(nl - 1)
            })
            .collect();
        let max_climb = climb.iter().copied().max().unwrap_or(0);
        let width = 2 * max_climb + 1;
        let mut len_km = vec![0.0; d * width];
        for k in 0..d {
            for dl in 0..width {
                let dz = (dl as f64 - max_climb as f64) * layers.step;
                len_km[k * width + dl] = cost::length_km(lattice.dir_len[k], cell_km, dz);
            }
        }
        let intervals: Vec<usize> = lattice
            .dir_len
            .iter()
            .map(|&l| cost::sample_intervals(l))
            .collect();
        let weights = Weights {
            altitude: params.altitude_weight,
            exposure: params.exposure_weight,
        };
        let target_pt = lattice.point(target);
        let to_target2 = (0..cells)
            .map(|c| lattice.point(c).dist2(target_pt) * cell_km * cell_km)
            .collect();
        let p_r = scenario.threat.detection_at_radius;
        let antennas = setup
            .antennas(scenario)
            .map(|(r, center, z)| Antenna {
                center,
                z,
                // kept out of with its margin; the threat is the radar's own (`c`)
                radius: scenario.radar_area_radius(r),
                c: p_r * r.radius.powi(4),
            })
            .collect();
        let mut space = Space3d {
            lattice,
            terrain,
            layers,
            d,
            nl,
            start,
            target,
            start_layer,
            target_layer,
            cell_km,
            weights,
            combine: scenario.threat.combine,
            climb,
            intervals,
            len_km,
            width,
            max_climb,
            antennas,
            ground: Arc::default(),
            tables: Arc::default(),
            m_per_cell: cell_km * 1000.0,
            clearance_m: clearance,
            to_target2,
            per_km_floor: 1.0 + weights.altitude * clearance,
        };
        // a warm plan (the same world and set-up) reads the tables its first plan made: they
        // were about 37 % of a warm 3D colony plan's time on terrain-ridge (docs/performance.md). The
        // ground tables' key names all they read besides the map, zones and target (which
        // `cached_across_radars` keys on): the layers, each direction's climb, the clearance,
        // whether the mean ground is wanted, and the ground
        let ground_key = format!(
            "3D lattice ground tables: {:?} climb {:?} clearance {:?} mean ground {} ground \
             {:016x}",
            space.layers,
            space.climb,
            space.clearance_m,
            space.weights.altitude > 0.0,
            terrain.fingerprint()
        );
        // (neither maker gives up: `cached` then always has the tables)
        space.ground = world
            .cached_across_radars(&ground_key, || Some(space.make_ground_tables()))
            .unwrap_or_else(|| Arc::new(space.make_ground_tables()));
        // the radar tables are kept across radar updates under the antennas they were made for:
        // after a pop-up, the tables of the radars before it are read from the kept ones and
        // only the new radar's part is made (`make_radar_tables`); the same tables as made anew
        let base = format!(
            "3D lattice radar tables: {} antennas ",
            setup.key_but_radars()
        );
        let key = format!(
            "{base}{} {:016x}",
            space.antennas.len(),
            antennas_fingerprint(&space.antennas)
        );
        let from_kept = || {
            let before = world.kept_across_radars_like::<RadarTables3d>(&base);
            Some(space.make_radar_tables(before.as_deref()))
        };
        space.tables = world
            .cached_across_radars(&key, from_kept)
            .filter(|t| t.antennas == space.antennas)
            .unwrap_or_else(|| Arc::new(space.make_radar_tables(None)));
        Ok(space)
    }

    /// The cell, layer and heading of a state.
    #[inline]
    fn decode(&self, state: usize) -> (usize, usize, usize) {
        let k = state % self.d;
        let rest = state / self.d;
        (rest / self.nl, rest % self.nl, k)
    }

    /// The state at (cell, layer) entered along k.
    #[inline]
    fn encode(&self, cell: usize, layer: usize, k: usize) -> usize {
        (cell * self.nl + layer) * self.d + k
    }

    /// True if some point of the move from `cell` along `k` (near radars `near`), from altitude
    /// `za` to `zb`, lies inside a radar's sphere where that radar sees it; with an exposure
    /// weight, `exposure` gets the move's mean masked detection probability over its samples.
    #[inline]
    fn seen_inside(
        &self,
        near: &[Near],
        (cell, k): (usize, usize),
        za: f64,
        zb: f64,
        exposure: &mut f64,
    ) -> bool {
        self.seen_inside_or(
            near,
            (cell, k),
            za,
            zb,
            self.weights.exposure > 0.0,
            exposure,
        )
    }

    /// `seen_inside`, finding the exposure when `want_exposure` (whatever the weights). The
    /// samples are tested first (and give the exposure), then the part of the move inside each
    /// sphere exactly: each stretch between samples that it overlaps is hidden where the move
    /// flies below the stretch's floor (`Sample::floor`), else decided by
    /// `shadow::seen_on`.
    #[inline]
    fn seen_inside_or(
        &self,
        near: &[Near],
        (cell, k): (usize, usize),
        za: f64,
        zb: f64,
        want_exposure: bool,
        exposure: &mut f64,
    ) -> bool {
        if self.any_sample_seen_inside(near, k, za, zb, want_exposure, exposure) {
            return true;
        }
        let n = self.intervals[k];
        let z = |f: f64| za + f * (zb - za);
        let (a, b) = (self.lattice.point(cell), self.end_point(cell, k));
        for e in near {
            if za.max(zb) < e.hidden_below {
                continue;
            }
            let r = &self.antennas[e.radar as usize];
            let Some((lo, hi)) = sphere_interval(
                (a, za),
                (b, zb),
                (r.center, r.z),
                r.radius + RADIUS_SLACK_CELLS,
                self.m_per_cell,
            ) else {
                continue;
            };
            let samples = &self.tables.samples[e.first as usize..e.first as usize + n + 1];
            let first = ((lo * n as f64).floor() as usize).min(n - 1);
            let last = ((hi * n as f64).ceil() as usize).clamp(first + 1, n);
            for (i, s) in samples.iter().enumerate().take(last).skip(first) {
                let start = i as f64 / n as f64;
                let f0 = start.max(lo);
                let f1 = ((i + 1) as f64 / n as f64).min(hi);
                if f1 <= f0 {
                    continue;
                }
                let under = s
                    .floor
                    .part((f0 - start) * n as f64, (f1 - start) * n as f64);
                if under.hides(z(f0), z(f1), SIGHT_MARGIN_M) {
                    continue;
                }
                if seen_on(
                    self.terrain,
                    (r.center, r.z),
                    (a, za),
                    (b, zb),
                    (f0, f1),
                    1.0,
                ) {
                    return true;
                }
            }
        }
        false
    }

    /// True if some sample of the move (near radars `near`, along `k`, from altitude `za` to
    /// `zb`) lies inside a radar's sphere where that radar sees it; with `want_exposure`,
    /// `exposure` gets the move's mean masked detection probability.
    #[inline]
    fn any_sample_seen_inside(
        &self,
        near: &[Near],
        k: usize,
        za: f64,
        zb: f64,
        want_exposure: bool,
        exposure: &mut f64,
    ) -> bool {
        let n = self.intervals[k];
        let len = (n + 1).min(64);
        // zeroed when a radar first sees a sample (most moves tested are seen nowhere: a memset
        // for each was 1.4 % of a cold 3D plan); none seen, the mean is 0
        let mut seen: Option<[f64; 64]> = None;
        for e in near {
            let r = &self.antennas[e.radar as usize];
            let inside2 = (r.radius + RADIUS_SLACK_CELLS).powi(2);
            let samples = &self.tables.samples[e.first as usize..e.first as usize + n + 1];
            for (i, s) in samples.iter().enumerate() {
                let z = za + (i as f64 / n as f64) * (zb - za);
                if z < s.seen_from {
                    continue;
                }
                let dz = (z - r.z) / self.m_per_cell;
                let d2 = s.h2 + dz * dz;
                if d2 < inside2 {
                    return true;
                }
                if want_exposure && i < len {
                    let per_sample = seen.get_or_insert([0.0; 64]);
                    let p = if d2 * d2 <= r.c { 1.0 } else { r.c / (d2 * d2) };
                    per_sample[i] = match self.combine {
                        Combine::Sum => (per_sample[i] + p).min(1.0),
                        Combine::Union => 1.0 - (1.0 - per_sample[i]) * (1.0 - p),
                    };
                }
            }
        }
        if want_exposure {
            *exposure = seen.map_or(0.0, |p| p[..len].iter().sum::<f64>() / len as f64);
        }
        false
    }

    /// Gives `emit` (the cell landed on, its layer, the cost) each move along `k` from (cell,
    /// layer `la`) if `keep` takes the cell they land on.
    #[inline]
    fn moves(
        &self,
        cell: usize,
        la: usize,
        k: usize,
        keep: impl Fn(usize) -> bool,
        mut emit: impl FnMut(usize, usize, f64),
    ) {
        let m = cell * self.d + k;
        let Some(landings) = self.landing_range(m, la, k) else {
            return;
        };
        let next = self.lattice.step(cell, k as u8);
        if !keep(next) {
            return;
        }
        let near = self.near(m);
        let za = self.layers.z(la);
        for lb in landings {
            let zb = self.layers.z(lb);
            let mut exposure = 0.0;
            if !near.is_empty() && self.seen_inside(near, (cell, k), za, zb, &mut exposure) {
                continue;
            }
            let length_km = self.len_km[k * self.width + lb + self.max_climb - la];
            let cost = if self.weights.altitude == 0.0 && self.weights.exposure == 0.0 {
                length_km
            } else {
                let mean_agl_m = if self.weights.altitude > 0.0 {
                    0.5 * (za + zb) - self.ground.mean_ground[m]
                } else {
                    0.0
                };
                cost::move_cost(
                    &MoveProfile {
                        length_km,
                        mean_agl_m,
                        mean_exposure: exposure,
                    },
                    &self.weights,
                )
            };
            emit(next, lb, cost);
        }
    }

    /// Whether the move from (cell, layer `la`) along heading `k` to layer `lb` is one of the
    /// lattice's (the same test as its successors': the map, the zones, the clearance, the climb
    /// and the radars' sight), with the cell it lands on and its mean masked detection
    /// probability over its samples (radars within their radius), for the colony's weights.
    pub fn allowed_move(
        &self,
        cell: usize,
        la: usize,
        k: usize,
        lb: usize,
    ) -> Option<(usize, f64)> {
        let m = cell * self.d + k;
        if !self.landing_range(m, la, k)?.contains(&lb) {
            return None;
        }
        let near = self.near(m);
        let mut exposure = 0.0;
        let (za, zb) = (self.layers.z(la), self.layers.z(lb));
        if !near.is_empty() && self.seen_inside_or(near, (cell, k), za, zb, true, &mut exposure) {
            return None;
        }
        Some((self.lattice.step(cell, k as u8), exposure))
    }

    /// The layers a move from (cell, layer `la`) along heading `k` may land on as far as the
    /// map, the zones, the clearance and the climb go (`allowed_move`'s first test), and whether
    /// a radar is near enough to its samples that each landing must also pass the radars' sight
    /// (`allowed_move` itself); None where no layer is. For the colony's set-up, which so tests
    /// the radars only where one is near.
    pub fn landings(
        &self,
        cell: usize,
        la: usize,
        k: usize,
    ) -> Option<(RangeInclusive<usize>, bool)> {
        let m = cell * self.d + k;
        let landings = self.landing_range(m, la, k)?;
        Some((landings, !self.near(m).is_empty()))
    }

    /// The layers the moves from layer `la` along heading `k` of (cell, heading) `m` may land
    /// on as far as the map, the zones, the clearance and the climb go; None where none is.
    #[inline]
    fn landing_range(&self, m: usize, la: usize, k: usize) -> Option<RangeInclusive<usize>> {
        let lo = self.ground.low[m * self.nl + la];
        let hi = (la + self.climb[k]).min(self.nl - 1);
        (lo != NONE && lo as usize <= hi).then_some(lo as usize..=hi)
    }

    /// The radars near enough to the samples of the moves of (cell, heading) `m` that each
    /// landing must pass their sight.
    #[inline]
    fn near(&self, m: usize) -> &[Near] {
        &self.tables.near
            [self.tables.near_start[m] as usize..self.tables.near_start[m + 1] as usize]
    }

    /// The ground under a point, m (bilinear).
    pub fn ground_at(&self, p: Point) -> f64 {
        self.terrain.height_at(p.x, p.y)
    }

    /// The least height above ground, m.
    pub fn clearance_m(&self) -> f64 {
        self.clearance_m
    }

    /// The most layers a move along heading `k` may climb or descend.
    pub fn climb(&self, k: usize) -> usize {
        self.climb[k]
    }

    /// The start's and the target's map cell.
    pub fn end_cells(&self) -> (usize, usize) {
        (self.start, self.target)
    }

    /// The map cell of a state.
    pub fn cell(&self, state: usize) -> usize {
        self.decode(state).0
    }

    /// The layer of a state.
    pub fn layer(&self, state: usize) -> usize {
        self.decode(state).1
    }

    /// The altitude of a state, m AMSL.
    pub fn altitude_m(&self, state: usize) -> f64 {
        self.layers.z(self.decode(state).1)
    }

    /// The start's altitude, m AMSL.
    pub fn start_altitude_m(&self) -> f64 {
        self.layers.z(self.start_layer)
    }

    /// The waypoints and altitudes of a route through `states`, the start first.
    pub fn route(&self, states: &[usize]) -> (Vec<Point>, Vec<f64>) {
        (
            self.waypoints(states),
            std::iter::once(self.start_altitude_m())
                .chain(states.iter().map(|&s| self.altitude_m(s)))
                .collect(),
        )
    }

    /// A lower bound on the cost from (cell, layer) to the goal: the 3D straight line, each km
    /// of it at the least cost a km can have (the clearance's height at the altitude weight).
    #[inline]
    pub fn bound(&self, cell: usize, layer: usize) -> f64 {
        let dz = (self.layers.z(layer) - self.layers.z(self.target_layer)) / 1000.0;
        (self.to_target2[cell] + dz * dz).sqrt() * self.per_km_floor
    }

    /// How many altitude layers there are.
    pub fn layer_count(&self) -> usize {
        self.nl
    }

    /// The cell size, km.
    pub fn cell_km(&self) -> f64 {
        self.cell_km
    }
}

impl Space3d<'_> {
    /// The moves of `start_states` that land on a cell `keep` takes (a corridor's; the others are
    /// never tested), each given to `emit` as (the cell landed on, its layer, the heading, the
    /// cost).
    pub fn start_moves(
        &self,
        keep: impl Fn(usize) -> bool,
        mut emit: impl FnMut(usize, usize, usize, f64),
    ) {
        for &k in &self.lattice.start_dirs {
            let k = k as usize;
            self.moves(self.start, self.start_layer, k, &keep, |c, l, cost| {
                emit(c, l, k, cost)
            });
        }
    }

    /// The moves of `successors` from the state at (cell, layer `la`, entered along `k_in`) that
    /// land on a cell `keep` takes, given to `emit` as `start_moves` gives them.
    #[inline]
    pub fn moves_from(
        &self,
        (cell, la, k_in): (usize, usize, usize),
        keep: impl Fn(usize) -> bool,
        mut emit: impl FnMut(usize, usize, usize, f64),
    ) {
        for &k in &self.lattice.turns[k_in] {
            let k = k as usize;
            self.moves(cell, la, k, &keep, |c, l, cost| emit(c, l, k, cost));
        }
    }
}

impl StateSpace for Space3d<'_> {
    fn state_count(&self) -> usize {
        self.lattice.cell_count() * self.d * self.nl
    }

    fn start_states(&self, out: &mut Vec<(usize, f64)>) {
        self.start_moves(
            |_| true,
            |c, l, k, cost| out.push((self.encode(c, l, k), cost)),
        );
    }

    #[inline]
    fn successors(&self, state: usize, out: &mut Vec<(usize, f64)>) {
        self.moves_from(
            self.decode(state),
            |_| true,
            |c, l, k, cost| out.push((self.encode(c, l, k), cost)),
        );
    }

    #[inline]
    fn lower_bound(&self, state: usize) -> f64 {
        let (cell, layer, _) = self.decode(state);
        self.bound(cell, layer)
    }

    fn start_lower_bound(&self) -> f64 {
        self.bound(self.start, self.start_layer)
    }

    #[inline]
    fn is_goal(&self, state: usize) -> bool {
        let (cell, layer, _) = self.decode(state);
        cell == self.target && layer == self.target_layer
    }

    fn start_waypoint(&self) -> Point {
        self.lattice.point(self.start)
    }

    fn waypoint(&self, state: usize) -> Point {
        self.lattice.point(self.cell(state))
    }
}
