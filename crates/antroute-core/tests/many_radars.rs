//! The threat field's cut-off for many radars (`threat::near`): at every cell of generated
//! many-radar worlds and of random radars (centres on tile edges, off the map, on cells, sums
//! exactly at the cap), the cut-off's threat is at most the exact sum (`threat_at`, every radar)
//! and within its stated bound below it, and the cap at 1, the one decision made from the summed
//! threat, is the exact sum's; the forbidden moves of such a world are those of the exact check
//! against every radar; small worlds read the exact field bit for bit.

use antroute_core::geom::Point;
use antroute_core::scenario::Combine;
use antroute_core::threat::near::{OMITTED_SHARE, RadarTiles, TILE, TileWindow};
use antroute_core::threat::{Cells, Radar, ThreatField};
use antroute_core::{World, generate, presets};
use proptest::prelude::*;

/// The cells of `world`'s lattice.
fn cells_of(world: &World) -> Cells {
    let l = world.lattice();
    Cells {
        cols: l.cols,
        rows: l.rows,
        origin: l.origin,
    }
}

fn point(cells: Cells, x: usize, y: usize) -> Point {
    Point::new(
        (cells.origin[0] + x as i64) as f64,
        (cells.origin[1] + y as i64) as f64,
    )
}

/// What the cut-off gave at every cell against the exact sum.
#[derive(Default, Debug)]
struct Compared {
    cells: usize,
    /// Cells of tiles whose window omits some radar.
    cut: usize,
    /// Cells capped at 1 by the exact sum.
    capped: usize,
    /// Cells whose cap the cut-off decided by the exact sum.
    decided_exactly: usize,
    /// The largest difference exact - cut-off over the largest bound.
    worst: f64,
    largest_bound: f64,
}

/// Compares, at every cell of `cells`, the cut-off of `field` with `tolerance` against the exact
/// sum, asserting: the cut-off's threat is at most the exact one and within the tile's
/// `omitted_bound` of it (with a rounding slack), the cap at 1 is the exact sum's (and the
/// value 1 exactly; `sum`, the union has no cap), a window of every radar gives the exact sum's bits, and each tile's
/// radars are ascending and its bound within the tolerance.
fn compare(field: &ThreatField, cells: Cells, tolerance: f64) -> Compared {
    let tiles = RadarTiles::new(field, cells, tolerance);
    let mut out = Compared::default();
    for ty in 0..cells.rows.div_ceil(TILE) {
        for tx in 0..cells.cols.div_ceil(TILE) {
            let w: TileWindow = tiles.tile_window(tx, ty);
            assert!(w.radars.windows(2).all(|p| p[0] < p[1]), "ascending");
            assert!(w.omitted_bound <= tolerance * (1.0 + 1e-6), "{w:?}");
            out.largest_bound = out.largest_bound.max(w.omitted_bound);
            for y in ty * TILE..((ty + 1) * TILE).min(cells.rows) {
                for x in tx * TILE..((tx + 1) * TILE).min(cells.cols) {
                    let p = point(cells, x, y);
                    let (t, exactly) = field.threat_within(p, &w);
                    let exact = field.threat_at(p);
                    out.cells += 1;
                    out.cut += usize::from(w.omitted_bound > 0.0);
                    out.decided_exactly += usize::from(exactly);
                    out.capped += usize::from(exact >= 1.0);
                    if field.combine == Combine::Sum {
                        assert_eq!(t >= 1.0, exact >= 1.0, "cap at {p:?}: {t} vs {exact}");
                        if exact >= 1.0 {
                            assert_eq!(t, 1.0, "{p:?}");
                        }
                    }
                    if w.omitted_bound == 0.0 {
                        assert_eq!(t.to_bits(), exact.to_bits(), "{p:?}: every radar");
                    }
                    assert!(t <= exact, "{p:?}: {t} above the exact {exact}");
                    // the rounding of either sum (1 - a product: absolute, of each factor)
                    let slack = 1e-12 * exact
                        + match field.combine {
                            Combine::Sum => 0.0,
                            Combine::Union => 4.0 * field.radars.len() as f64 * f64::EPSILON,
                        };
                    assert!(
                        exact - t <= w.omitted_bound + slack,
                        "{p:?}: {exact} - {t} over the bound {}",
                        w.omitted_bound
                    );
                    if w.omitted_bound > 0.0 {
                        out.worst = out.worst.max((exact - t) / w.omitted_bound);
                    }
                }
            }
        }
    }
    out
}

#[test]
fn cut_off_threat_is_within_its_bound_below_the_exact_sum_and_caps_as_it_on_generated_worlds() {
    for (size, radars, seed) in [(128, 400, 1), (160, 900, 2)] {
        let world = World::new(generate::generate(size, (radars, radars), seed).unwrap());
        let tolerance = world.scenario().threat.detection_at_radius * OMITTED_SHARE;
        let c = compare(world.threats(), cells_of(&world), tolerance);
        // the cut-off omitted radars at most cells, within the bound (the bound is no bluff:
        // the omitted sum reaches a fair share of it somewhere)
        assert!(c.cut * 2 > c.cells, "{c:?}");
        assert!(c.worst > 0.05 && c.worst <= 1.0, "{c:?}");
    }
}

#[test]
fn cap_is_decided_by_the_exact_sum_where_the_window_sum_is_within_the_bound_of_it() {
    // dense radars whose sums straddle 1 over much of the map, and a loose tolerance: many
    // window sums are within their bound below 1 and must be decided by the exact sum
    let (cols, rows) = (96usize, 80usize);
    let mut radars = Vec::new();
    let mut state = 7u64;
    let mut next = || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    for _ in 0..900 {
        let (x, y) = (next() * 120.0 - 12.0, next() * 104.0 - 12.0);
        let radius = 1.0 + 2.0 * next();
        radars.push(Radar {
            center: Point::new(x, y),
            radius,
            margin: 0.0,
            c: 0.1 * radius.powi(4),
        });
    }
    let field = ThreatField {
        radars,
        combine: Combine::Sum,
    };
    let cells = Cells {
        cols,
        rows,
        origin: [0, 0],
    };
    let c = compare(&field, cells, 0.3);
    assert!(c.decided_exactly > 20, "{c:?}");
    assert!(c.capped > 100 && c.capped < c.cells - 100, "{c:?}");
}

#[test]
fn small_worlds_and_the_presets_read_the_exact_field_bit_for_bit() {
    let mut worlds: Vec<World> = presets::names()
        .iter()
        .map(|n| World::new(presets::preset(n).unwrap()))
        .collect();
    worlds.push(World::new(generate::generate(256, (40, 40), 1).unwrap()));
    for world in &worlds {
        let cells = cells_of(world);
        let field = world.threats();
        assert!(field.exact_is_cheap(cells));
        let tolerance = world.scenario().threat.detection_at_radius * OMITTED_SHARE;
        let got = field
            .cell_threats(cells, tolerance, true, &|| false)
            .unwrap();
        for (i, t) in got.iter().enumerate() {
            let exact = field.threat_at(world.lattice().point(i));
            assert_eq!(
                t.to_bits(),
                exact.to_bits(),
                "{} cell {i}",
                world.scenario().name
            );
        }
    }
}

#[test]
fn cut_off_field_is_the_same_on_one_thread_and_the_pool_and_within_its_evaluations() {
    // over EXACT_EVALUATIONS: the colony's field is the cut-off's
    let world = World::new(generate::generate(512, (300, 300), 3).unwrap());
    let (cells, field) = (cells_of(&world), world.threats());
    assert!(!field.exact_is_cheap(cells));
    let tolerance = world.scenario().threat.detection_at_radius * OMITTED_SHARE;
    let one = field
        .cell_threats(cells, tolerance, false, &|| false)
        .unwrap();
    let pool = field
        .cell_threats(cells, tolerance, true, &|| false)
        .unwrap();
    assert!(
        one.iter()
            .zip(&pool)
            .all(|(a, b)| a.to_bits() == b.to_bits())
    );
    let tiles = RadarTiles::new(field, cells, tolerance);
    let mut made = 0u64;
    for ty in 0..cells.rows.div_ceil(TILE) {
        for tx in 0..cells.cols.div_ceil(TILE) {
            let w = tiles.tile_window(tx, ty);
            made += (TILE * TILE) as u64 * w.radars.len() as u64;
            // the tile's first row as `cell_threats` gave it
            let y = ty * TILE;
            for x in tx * TILE..((tx + 1) * TILE).min(cells.cols) {
                let (t, _) = field.threat_within(point(cells, x, y), &w);
                assert_eq!(t.to_bits(), one[y * cells.cols + x].to_bits());
            }
        }
    }
    let bound = field.cell_evaluations(cells, tolerance);
    assert!(made <= bound, "{made} > {bound}");
    let every = (cells.cols * cells.rows * field.radars.len()) as u64;
    assert!(bound * 4 < every, "{bound} of {every}");
    // a give-up is honoured
    assert!(
        field
            .cell_threats(cells, tolerance, true, &|| true)
            .is_none()
    );
}

#[test]
fn colony_on_a_cut_off_world_plans_a_route_the_exact_checker_finds_feasible() {
    let world = World::new(generate::generate(512, (300, 300), 3).unwrap());
    assert!(!world.threats().exact_is_cheap(cells_of(&world)));
    let params = serde_json::json!({"iterations": 40});
    let r = antroute_core::planner::plan(
        &world,
        "aco",
        &params,
        0,
        &mut antroute_core::executor::NoObserver,
    )
    .unwrap();
    assert!(r.feasible, "{:?}", r.status);
    assert_eq!(r.threat_violations, 0);
}

#[test]
fn forbidden_moves_of_a_many_radar_world_are_those_of_the_exact_check_against_every_radar() {
    let world = World::new(generate::generate(64, (300, 300), 4).unwrap());
    let (l, s, threats) = (world.lattice(), world.scenario(), world.threats());
    let mut forbidden = 0;
    for idx in 0..l.cell_count() {
        let a = l.point(idx);
        let on_map = l.allowed(idx, false);
        let clear = l.allowed(idx, true);
        for (k, &(dx, dy)) in l.dirs.iter().enumerate() {
            let b = Point::new(a.x + f64::from(dx), a.y + f64::from(dy));
            assert_eq!(on_map & (1 << k) != 0, s.map.contains_point(b), "{a:?} {k}");
            if on_map & (1 << k) == 0 {
                continue;
            }
            let exact = threats.segment_enters(a, b).is_none();
            assert_eq!(clear & (1 << k) != 0, exact, "move {k} from {a:?}");
            forbidden += usize::from(!exact);
        }
    }
    assert!(forbidden > 1000, "{forbidden}");
}

/// A radar at `(x, y)` (cells) with eq. 1's C of `radius`.
fn radar(x: f64, y: f64, radius: f64) -> Radar {
    Radar {
        center: Point::new(x, y),
        radius,
        margin: 0.0,
        c: 0.1 * radius.powi(4),
    }
}

/// Points at and near the radars' centres (P = 1 and off the cells).
fn radars_points(field: &ThreatField) -> Vec<Point> {
    field
        .radars
        .iter()
        .flat_map(|r| [r.center, Point::new(r.center.x + 0.37, r.center.y - 1.5)])
        .collect()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    /// Random radars, with grazing cases: centres on tile edges and on cells, off the map,
    /// radars whose C puts a cell exactly at P = 1 (d^4 = C), pairs that sum to exactly 1 at a
    /// cell (P = 1/2 each, at distances of powers of two), and tolerances from tight to loose.
    #[test]
    fn cut_off_bound_and_cap_hold_for_random_radars_with_grazing_cases(
        cols in 17usize..70,
        rows in 17usize..70,
        origin in (-40i64..40, -40i64..40),
        plain in prop::collection::vec(
            (-0.3f64..1.3, -0.3f64..1.3, 0.3f64..6.0, 0usize..4), 1..160),
        halves in prop::collection::vec((0usize..4096, 0u32..4, any::<bool>()), 0..12),
        tolerance_exp in -9i32..0,
        union in any::<bool>(),
    ) {
        let cells = Cells { cols, rows, origin: [origin.0, origin.1] };
        let (ox, oy) = (origin.0 as f64, origin.1 as f64);
        let mut radars = Vec::new();
        for &(fx, fy, radius, kind) in &plain {
            let (mut x, mut y) = (ox + fx * cols as f64, oy + fy * rows as f64);
            match kind {
                // on a tile edge
                1 => x = ox + ((x - ox) / TILE as f64).round() * TILE as f64,
                // on a cell
                2 => (x, y) = (x.round(), y.round()),
                // a cell at exactly P = 1: C = d^4 for a whole d
                3 => {
                    let (x, y) = (x.round(), y.round());
                    let d = radius.round().max(1.0);
                    radars.push(Radar { center: Point::new(x, y), radius: d, margin: 0.0, c: d.powi(4) });
                    continue;
                }
                _ => {}
            }
            radars.push(radar(x, y, radius));
        }
        for &(at, e, vertical) in &halves {
            // two radars 2^e cells either side of a cell, each adding exactly 1/2 there
            let (cx, cy) = (ox + (at % cols) as f64, oy + ((at / cols) % rows) as f64);
            let d = f64::from(1u32 << e);
            let c = 0.5 * d.powi(4);
            for s in [-1.0, 1.0] {
                let center = if vertical { Point::new(cx, cy + s * d) } else { Point::new(cx + s * d, cy) };
                radars.push(Radar { center, radius: d, margin: 0.0, c });
            }
        }
        let field = ThreatField {
            radars,
            combine: if union { Combine::Union } else { Combine::Sum },
        };
        compare(&field, cells, 10f64.powi(tolerance_exp));
        // the exact field at many points (a route's exposure samples): threat_at's bits
        let points: Vec<Point> = (0..cols * rows)
            .map(|i| point(cells, i % cols, i / cols))
            .chain(radars_points(&field))
            .collect();
        let mut batch = vec![0.0; points.len()];
        field.threats_at(&points, &mut batch);
        for (p, t) in points.iter().zip(&batch) {
            prop_assert_eq!(t.to_bits(), field.threat_at(*p).to_bits(), "{:?}", p);
        }
    }
}
