//! Random obstacle maps (`antroute generate --raster`): rooms, a perfect maze or random blocks on
//! a square map without radars, held as one `[[obstacles]]` layer's bitmap, with the start and
//! the target on free cells near opposite corners that are proven connected. With 8 headings and
//! no corner cutting a diagonal move needs both cells beside it free, so the lattice reaches
//! exactly the cells that a flood over 4-neighbouring free cells reaches: that flood is the proof.

use crate::error::{Error, Result};
use crate::scenario::{
    Bitmap, MAX_MAP_SIDE, MapSpec, ObstacleSpec, Scenario, ThreatModel, UavSpec,
};
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64Mcg;

/// The kinds of map, by the names `--raster` takes.
pub const RASTER_KINDS: [&str; 3] = ["rooms", "maze", "blocks"];
/// Share of the map the random blocks cover.
pub const BLOCK_COVERAGE: f64 = 0.2;
/// Attempts at a blocks map whose start and target are connected.
const ATTEMPTS: usize = 100;

/// A kind of random obstacle map.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RasterKind {
    /// Square rooms (walls one cell thick, about 8 rooms a side), joined by doors: a random
    /// spanning tree of the rooms plus a few more doors, so that there are loops.
    Rooms,
    /// A perfect maze: corridors one cell wide between walls one cell thick, exactly one route
    /// between any two free cells (a depth-first carving of a grid of size/2 x size/2 rooms).
    Maze,
    /// Random rectangles (sides 1 to size/32 cells) covering about 20 % of the map.
    Blocks,
}

impl RasterKind {
    /// The kind named `name` (one of [`RASTER_KINDS`]).
    pub fn parse(name: &str) -> Result<RasterKind> {
        match name {
            "rooms" => Ok(RasterKind::Rooms),
            "maze" => Ok(RasterKind::Maze),
            "blocks" => Ok(RasterKind::Blocks),
            _ => Err(Error::parameter(
                "raster",
                format!("must be one of {}, got {name:?}", RASTER_KINDS.join(", ")),
            )),
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            RasterKind::Rooms => "rooms",
            RasterKind::Maze => "maze",
            RasterKind::Blocks => "blocks",
        }
    }
}

/// A free/blocked grid of `n` x `n` cells, index `j * n + i` (row `j` from the south).
struct Cells {
    n: usize,
    blocked: Vec<bool>,
}

impl Cells {
    fn new(n: usize, blocked: bool) -> Cells {
        Cells {
            n,
            blocked: vec![blocked; n * n],
        }
    }

    fn set(&mut self, i: usize, j: usize, blocked: bool) {
        self.blocked[j * self.n + i] = blocked;
    }

    fn free(&self, i: usize, j: usize) -> bool {
        !self.blocked[j * self.n + i]
    }

    /// The free cell nearest `(i, j)` (by rings of growing Chebyshev distance, then row and
    /// column order), if any.
    fn free_near(&self, i: usize, j: usize) -> Option<[usize; 2]> {
        let n = self.n as i64;
        for d in 0..n {
            let (i, j) = (i as i64, j as i64);
            for b in (j - d).max(0)..=(j + d).min(n - 1) {
                for a in (i - d).max(0)..=(i + d).min(n - 1) {
                    let ring = (a - i).abs() == d || (b - j).abs() == d;
                    if ring && self.free(a as usize, b as usize) {
                        return Some([a as usize, b as usize]);
                    }
                }
            }
        }
        None
    }

    /// Whether `to` is reached from `from` through 4-neighbouring free cells.
    fn connected(&self, from: [usize; 2], to: [usize; 2]) -> bool {
        let n = self.n;
        let mut seen = vec![false; n * n];
        let mut stack = vec![from[1] * n + from[0]];
        seen[stack[0]] = true;
        while let Some(k) = stack.pop() {
            if k == to[1] * n + to[0] {
                return true;
            }
            let (i, j) = (k % n, k / n);
            let next = [
                (i > 0).then(|| k - 1),
                (i + 1 < n).then(|| k + 1),
                (j > 0).then(|| k - n),
                (j + 1 < n).then(|| k + n),
            ];
            for m in next.into_iter().flatten() {
                if !seen[m] && !self.blocked[m] {
                    seen[m] = true;
                    stack.push(m);
                }
            }
        }
        false
    }
}

/// A random obstacle map of `size` x `size` cells of the given kind, its raster to be written
/// to the file `raster` (the name the scenario's `[[obstacles]]` layer gives), on 3 km cells,
/// the UAV with 8 headings and no turn limit (the grid-pathfinding benchmarks' moves); start and
/// target on free cells nearest the south-west and north-east corners, proven connected. The
/// same arguments give the same scenario.
pub fn generate_raster(size: u32, kind: RasterKind, seed: u64, raster: &str) -> Result<Scenario> {
    if !(8..=MAX_MAP_SIDE).contains(&size) {
        return Err(Error::parameter(
            "size",
            format!("must be in [8, {MAX_MAP_SIDE}], got {size}"),
        ));
    }
    let n = size as usize;
    let mut rng = Pcg64Mcg::seed_from_u64(seed);
    for _ in 0..ATTEMPTS {
        let cells = match kind {
            RasterKind::Rooms => rooms(n, &mut rng),
            RasterKind::Maze => maze(n, &mut rng),
            RasterKind::Blocks => blocks(n, &mut rng),
        };
        let (Some(start), Some(target)) = (cells.free_near(0, 0), cells.free_near(n - 1, n - 1))
        else {
            continue;
        };
        if start == target || !cells.connected(start, target) {
            continue;
        }
        return Ok(scenario(size, kind, seed, raster, &cells, start, target));
    }
    Err(Error::parameter(
        "seed",
        format!(
            "no {} map of {size} x {size} with its corners connected in {ATTEMPTS} attempts; \
             try another seed",
            kind.name()
        ),
    ))
}

fn scenario(
    size: u32,
    kind: RasterKind,
    seed: u64,
    raster: &str,
    cells: &Cells,
    start: [usize; 2],
    target: [usize; 2],
) -> Scenario {
    let n = cells.n;
    let bitmap = Bitmap::from_fn(n, n, |i, j| !cells.free(i, j)).expect("size checked above");
    let blocked = bitmap.count();
    Scenario {
        name: format!("generated-{}{size}-{seed}", kind.name()),
        description: format!(
            "random {} map: {size} x {size} cells, {blocked} blocked, seed {seed}",
            kind.name()
        ),
        notes: Vec::new(),
        start: [start[0] as i64, start[1] as i64],
        target: [target[0] as i64, target[1] as i64],
        map: MapSpec {
            cells: [size, size],
            cell_km: 3.0,
            origin: Some([0, 0]),
            geo_origin: None,
            cruise_alt_m: 100.0,
            alt_reference: Default::default(),
        },
        uav: UavSpec {
            headings: 8,
            turn_limit_deg: 180.0,
            ..UavSpec::default()
        },
        threat: ThreatModel::default(),
        radars: Vec::new(),
        no_fly: Vec::new(),
        obstacles: vec![ObstacleSpec {
            raster: raster.to_string(),
            threshold: None,
            color: None,
            blocked_values: Vec::new(),
            origin: None,
            cell_km: None,
            name: Some(kind.name().to_string()),
            cells: Some(bitmap),
        }],
        terrain: None,
        events: Vec::new(),
        fleet: None,
        members: Vec::new(),
    }
}

/// A perfect maze: rooms at the even cells (2a, 2b), walls between them knocked down along a
/// randomised depth-first search, so the free cells form a tree.
fn maze(n: usize, rng: &mut Pcg64Mcg) -> Cells {
    let mut cells = Cells::new(n, true);
    let rooms = n.div_ceil(2);
    let mut seen = vec![false; rooms * rooms];
    let mut stack = vec![(0usize, 0usize)];
    seen[0] = true;
    cells.set(0, 0, false);
    while let Some(&(a, b)) = stack.last() {
        let mut options = [(0usize, 0usize); 4];
        let mut count = 0;
        for (da, db) in [(1i64, 0i64), (-1, 0), (0, 1), (0, -1)] {
            let (x, y) = (a as i64 + da, b as i64 + db);
            if (0..rooms as i64).contains(&x)
                && (0..rooms as i64).contains(&y)
                && !seen[y as usize * rooms + x as usize]
            {
                options[count] = (x as usize, y as usize);
                count += 1;
            }
        }
        if count == 0 {
            stack.pop();
            continue;
        }
        let (x, y) = options[rng.random_range(0..count)];
        seen[y * rooms + x] = true;
        cells.set(2 * x, 2 * y, false);
        cells.set(a + x, b + y, false); // the wall between (2a, 2b) and (2x, 2y)
        stack.push((x, y));
    }
    cells
}

/// Rooms of `pitch` cells (walls on every pitch-th line), joined by doors a quarter of a wall
/// wide: a random spanning tree of the rooms, and each other wall a door with probability 1/4.
fn rooms(n: usize, rng: &mut Pcg64Mcg) -> Cells {
    let pitch = (n / 8).clamp(4, 64);
    let per_side = n.div_ceil(pitch);
    let mut cells = Cells::new(n, false);
    for k in 1..per_side {
        let w = k * pitch - 1; // the wall line between room k - 1 and room k
        for t in 0..n {
            cells.set(w, t, true);
            cells.set(t, w, true);
        }
    }
    // room (a, b) spans cells a * pitch .. min((a + 1) * pitch - 1, n) of columns, likewise rows
    let span = |a: usize| (a * pitch, ((a + 1) * pitch - 1).min(n));
    let door = |cells: &mut Cells, rng: &mut Pcg64Mcg, a: usize, b: usize, east: bool| {
        // the wall east (or north) of room (a, b): a gap of a quarter of it, at a random place
        let (lo, hi) = span(if east { b } else { a });
        let width = ((hi - lo) / 4).max(1);
        let at = lo + rng.random_range(0..=(hi - lo - width));
        let wall = (if east { a } else { b } + 1) * pitch - 1;
        for t in at..at + width {
            if east {
                cells.set(wall, t, false);
            } else {
                cells.set(t, wall, false);
            }
        }
    };
    let mut joined = vec![false; per_side * per_side];
    let mut walls: Vec<(usize, usize, bool)> = Vec::new();
    let mut stack = vec![(0usize, 0usize)];
    joined[0] = true;
    while let Some(&(a, b)) = stack.last() {
        let neighbours = [
            (a + 1 < per_side).then(|| (a + 1, b, (a, b, true))),
            (a > 0).then(|| (a - 1, b, (a - 1, b, true))),
            (b + 1 < per_side).then(|| (a, b + 1, (a, b, false))),
            (b > 0).then(|| (a, b - 1, (a, b - 1, false))),
        ];
        let open: Vec<_> = neighbours
            .into_iter()
            .flatten()
            .filter(|&(x, y, _)| !joined[y * per_side + x])
            .collect();
        if open.is_empty() {
            stack.pop();
            continue;
        }
        let (x, y, wall) = open[rng.random_range(0..open.len())];
        joined[y * per_side + x] = true;
        walls.push(wall);
        stack.push((x, y));
    }
    for (a, b, east) in walls {
        door(&mut cells, rng, a, b, east);
    }
    for a in 0..per_side {
        for b in 0..per_side {
            for east in [true, false] {
                let inside = if east {
                    a + 1 < per_side
                } else {
                    b + 1 < per_side
                };
                if inside && rng.random::<f64>() < 0.25 {
                    door(&mut cells, rng, a, b, east);
                }
            }
        }
    }
    cells
}

/// Random rectangles of sides 1 to max(2, n / 32) until about 20 % of the cells are blocked.
fn blocks(n: usize, rng: &mut Pcg64Mcg) -> Cells {
    let mut cells = Cells::new(n, false);
    let longest = (n / 32).max(2);
    let wanted = (BLOCK_COVERAGE * (n * n) as f64) as usize;
    let mut blocked = 0;
    while blocked < wanted {
        let (w, h) = (rng.random_range(1..=longest), rng.random_range(1..=longest));
        let (x, y) = (rng.random_range(0..=n - w), rng.random_range(0..=n - h));
        for j in y..y + h {
            for i in x..x + w {
                if cells.free(i, j) {
                    cells.set(i, j, true);
                    blocked += 1;
                }
            }
        }
    }
    cells
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::World;

    fn cells_of(s: &Scenario) -> Bitmap {
        s.obstacle_bitmap().expect("a generated raster")
    }

    #[test]
    fn the_same_seed_gives_the_same_map_and_another_another() {
        for kind in RASTER_KINDS.map(|k| RasterKind::parse(k).unwrap()) {
            let a = generate_raster(64, kind, 3, "m.map").unwrap();
            assert_eq!(a, generate_raster(64, kind, 3, "m.map").unwrap());
            let b = generate_raster(64, kind, 4, "m.map").unwrap();
            assert_ne!(cells_of(&a), cells_of(&b), "{kind:?}");
            a.validate("g").unwrap();
        }
    }

    #[test]
    fn every_kind_has_a_route_the_exact_search_finds() {
        for kind in RASTER_KINDS.map(|k| RasterKind::parse(k).unwrap()) {
            for seed in 0..3 {
                let s = generate_raster(48, kind, seed, "m.map").unwrap();
                let world = World::new(s.clone());
                assert!(
                    crate::planner::lattice_search::shortest_route(&world, None).is_some(),
                    "{kind:?} seed {seed}: no route from {:?} to {:?}",
                    s.start,
                    s.target
                );
            }
        }
    }

    #[test]
    fn a_maze_is_perfect_its_free_cells_a_tree() {
        for (size, seed) in [(33u32, 0u64), (64, 1), (101, 2)] {
            let s = generate_raster(size, RasterKind::Maze, seed, "m.map").unwrap();
            let b = cells_of(&s);
            let n = size as i64;
            let free =
                |i: i64, j: i64| (0..n).contains(&i) && (0..n).contains(&j) && !b.blocked(i, j);
            let (mut nodes, mut edges) = (0usize, 0usize);
            for j in 0..n {
                for i in 0..n {
                    if free(i, j) {
                        nodes += 1;
                        edges += usize::from(free(i + 1, j)) + usize::from(free(i, j + 1));
                        // no corner cutting: no two free cells meet only diagonally
                        assert!(!(free(i + 1, j + 1) && !free(i + 1, j) && !free(i, j + 1)));
                    }
                }
            }
            let rooms = (size as usize).div_ceil(2);
            assert_eq!(
                nodes,
                2 * rooms * rooms - 1,
                "every room joined, by a tree's walls"
            );
            assert_eq!(edges, nodes - 1, "connected and without a loop: a tree");
        }
    }

    #[test]
    fn bad_sizes_and_kinds_are_refused() {
        let e = generate_raster(4, RasterKind::Maze, 0, "m.map").unwrap_err();
        assert!(
            e.to_string()
                .contains("`size`: must be in [8, 4096], got 4"),
            "{e}"
        );
        let e = RasterKind::parse("caves").unwrap_err();
        assert!(
            e.to_string()
                .contains("must be one of rooms, maze, blocks, got \"caves\""),
            "{e}"
        );
    }
}
