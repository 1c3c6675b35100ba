//! Issue 29: in 3D no route is called feasible while a radar sees it inside its area, and the
//! checker measures the clearance exactly. The planners and the checker test each leg against
//! each radar's sphere and sight at every point, not at samples 0.1 cell apart; the test here is
//! independent of both: dense points along every leg plus the point closest to each antenna,
//! each tested with the terrain module's exact ray (`terrain::line_of_sight`).

use antroute_core::executor::NoObserver;
use antroute_core::geom::Point;
use antroute_core::planner::{self, PlanResult, Status};
use antroute_core::scenario::Heights;
use antroute_core::space3d::{self, Setup3d};
use antroute_core::terrain::line_of_sight;
use antroute_core::{Scenario, World};
use proptest::prelude::*;
use serde_json::json;

/// The reproducer: flat ground, an antenna at the route's altitude (100 m), a radar of
/// radius `radius` centred between two of the straight route's sample points.
fn tiny_radar(cell_km: f64, radius: f64) -> Scenario {
    let text = format!(
        "name = \"tiny-radar\"\nstart = [1, 1]\ntarget = [38, 1]\n[map]\ncells = [40, 4]\n\
         cell_km = {cell_km}\norigin = [0, 0]\n[uav]\nspeed_kmh = 300\nmax_load_factor = 3\n\
         min_clearance_m = 100\n[terrain]\n[[radar]]\ncenter = [10.05, 1.0]\nradius = {radius}\n\
         height_m = 100\n"
    );
    Scenario::from_toml_str(&text, "tiny.toml").unwrap()
}

/// Dense points per leg of the independent test.
const DENSE: usize = 400;

/// The first place where the route (waypoints, altitudes m AMSL) comes inside a radar's area
/// (slant distance below its radius with its margin) where the radar sees it, or closer to the
/// ground than the clearance, by the independent dense test; None if nowhere.
fn breach(s: &Scenario, setup: &Setup3d, waypoints: &[Point], alts: &[f64]) -> Option<String> {
    let t = &setup.terrain;
    let m_per_cell = s.map.cell_km * 1000.0;
    let clearance = setup.params.min_clearance_m;
    for (leg, (w, z)) in waypoints.windows(2).zip(alts.windows(2)).enumerate() {
        let (a, b, za, zb) = (w[0], w[1], z[0], z[1]);
        let at = |f: f64| {
            (
                Point::new(a.x + f * (b.x - a.x), a.y + f * (b.y - a.y)),
                za + f * (zb - za),
            )
        };
        for i in 0..=DENSE {
            let (p, z) = at(i as f64 / DENSE as f64);
            let agl = z - t.height_at(p.x, p.y);
            if agl < clearance - 1e-6 {
                return Some(format!("leg {leg} at {p:?} only {agl} m above the ground"));
            }
        }
        for (k, (r, &h)) in s.radars.iter().zip(&setup.antenna_m).enumerate() {
            let c = Point::new(r.center[0], r.center[1]);
            let zc = t.height_at(c.x, c.y) + h;
            let area = s.radar_area_radius(r);
            // the point of the 3D segment closest to the antenna, in cells
            let d = (b.x - a.x, b.y - a.y, (zb - za) / m_per_cell);
            let e = (a.x - c.x, a.y - c.y, (za - zc) / m_per_cell);
            let dd = d.0 * d.0 + d.1 * d.1 + d.2 * d.2;
            let closest = if dd > 0.0 {
                (-(d.0 * e.0 + d.1 * e.1 + d.2 * e.2) / dd).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let fractions = (0..=DENSE).map(|i| i as f64 / DENSE as f64);
            for f in fractions.chain([closest]) {
                let (p, z) = at(f);
                let dz = (z - zc) / m_per_cell;
                let slant = (p.dist2(c) + dz * dz).sqrt();
                if slant < area && line_of_sight(t, c, zc, p, z) {
                    return Some(format!(
                        "leg {leg} at {p:?}, {z} m: radar {k} sees it {} cells from its antenna \
                         (area {area})",
                        slant
                    ));
                }
            }
        }
    }
    None
}

fn setup_of(s: &Scenario) -> Setup3d {
    Setup3d::from_scenario(s).unwrap().unwrap()
}

fn route_of(r: &PlanResult) -> (Vec<Point>, Vec<f64>) {
    let points = r.waypoints.iter().map(|w| Point::new(w[0], w[1])).collect();
    (points, r.altitudes_m.clone().unwrap_or_default())
}

/// A planner's result is either infeasible or a route the dense test finds clear.
fn assert_never_feasible_through_a_radar(s: &Scenario, name: &str, params: serde_json::Value) {
    let world = World::new(s.clone());
    let r = planner::plan(&world, name, &params, 0, &mut NoObserver).unwrap();
    if r.feasible {
        let (points, alts) = route_of(&r);
        let setup = setup_of(s);
        assert_eq!(
            breach(s, &setup, &points, &alts),
            None,
            "{name}: {:?}",
            r.waypoints
        );
        assert_eq!(r.threat_violations, 0, "{name}");
    }
}

#[test]
fn the_tiny_radar_between_samples_is_gone_round_by_optimal() {
    let s = tiny_radar(100.0, 0.049);
    let world = World::new(s.clone());
    let r = planner::plan(&world, "optimal", &json!({}), 0, &mut NoObserver).unwrap();
    assert_eq!(r.status, Status::Found);
    assert!(r.feasible);
    let (points, alts) = route_of(&r);
    assert_eq!(breach(&s, &setup_of(&s), &points, &alts), None);
    // round it: not along y = 1 past x = 10
    assert!(r.length_km.unwrap() > 3700.0 + 1e-6, "{:?}", r.length_km);
}

#[test]
fn the_tiny_radar_is_never_flown_through_by_aco_astar_or_theta_star() {
    let s = tiny_radar(1.0, 0.04);
    for (name, params) in [
        ("optimal", json!({})),
        ("aco", json!({"ants": 10, "iterations": 20})),
        ("astar", json!({})),
        ("theta-star", json!({})),
    ] {
        assert_never_feasible_through_a_radar(&s, name, params);
    }
}

#[test]
fn the_checker_finds_the_straight_route_inside_the_tiny_radar_on_leg_9() {
    for (cell_km, radius) in [(100.0, 0.049), (1.0, 0.04)] {
        let s = tiny_radar(cell_km, radius);
        let setup = setup_of(&s);
        let points: Vec<Point> = (1..=38).map(|x| Point::new(f64::from(x), 1.0)).collect();
        let alts = vec![100.0; points.len()];
        let breached = breach(&s, &setup, &points, &alts).expect("through the radar");
        assert!(breached.starts_with("leg 9 "), "{breached}");
        let c = space3d::check(&s, &setup, 100.0, &points, &alts);
        assert_eq!(c.threat_violations, 1);
        // the leg from x = 10 to 11 alone, and the legs beside it clear
        let leg = |x: f64| [Point::new(x, 1.0), Point::new(x + 1.0, 1.0)];
        let one = |x: f64| space3d::check(&s, &setup, 100.0, &leg(x), &[100.0; 2]);
        assert_eq!(one(10.0).threat_violations, 1);
        assert_eq!(one(8.0).threat_violations + one(11.0).threat_violations, 0);
    }
}

/// A scenario on a `cols` x `rows` grid at `cell_km` with the heights `dem` (row 0 south) and
/// the radars (centre, radius, antenna height).
fn with_dem(
    (cols, rows, cell_km): (usize, usize, f64),
    dem: Vec<f32>,
    radars: &[(f64, f64, f64, f64)],
    (start, target): ([i64; 2], [i64; 2]),
) -> Scenario {
    let mut text = format!(
        "name = \"dem\"\nstart = {start:?}\ntarget = {target:?}\n[map]\ncells = [{cols}, {rows}]\n\
         cell_km = {cell_km}\norigin = [0, 0]\n[uav]\nmin_clearance_m = 100\n\
         altitude_step_m = 50\n[terrain]\ndem = \"dem.tif\"\n"
    );
    for (x, y, r, h) in radars {
        text += &format!("[[radar]]\ncenter = [{x}, {y}]\nradius = {r}\nheight_m = {h}\n");
    }
    let mut s = Scenario::from_toml_str(&text, "dem.toml").unwrap();
    s.set_terrain_heights(Heights::new(cols, rows, dem).unwrap())
        .unwrap();
    s
}

#[test]
fn the_checker_reports_the_exact_least_clearance_between_samples() {
    // a random walk of heights on a 0.1 km grid: a leg along a grid row whose samples fall
    // 0.05 cell off the columns keeps 100 m at every sample and dips below it at the ground's
    // peaks on the columns between them
    let (cols, rows) = (12, 6);
    let mut state = 7u64;
    let mut dem = vec![0f32; cols * rows];
    for j in 0..rows {
        for i in 0..cols {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            let step = ((state >> 33) as f64 / f64::from(1u32 << 31) - 0.5) * 200.0;
            let west = if i > 0 { dem[j * cols + i - 1] } else { 200.0 };
            dem[j * cols + i] = (f64::from(west) + step).clamp(0.0, 900.0) as f32;
        }
    }
    let s = with_dem((cols, rows, 0.1), dem, &[], ([1, 1], [10, 4]));
    let setup = setup_of(&s);
    let t = &setup.terrain;
    // the highest ground on the leg exactly and at the problem's sample points
    let tops = |a: Point, b: Point| {
        let n = space3d::cost::sample_intervals(a.dist(b));
        let sampled = (0..=n)
            .map(|i| {
                let f = i as f64 / n as f64;
                t.height_at(a.x + f * (b.x - a.x), a.y + f * (b.y - a.y))
            })
            .fold(f64::NEG_INFINITY, f64::max);
        (t.max_on_segment(a, b), sampled)
    };
    // the row where the samples miss the most
    let (a, b) = (1..rows - 1)
        .map(|y| (Point::new(1.05, y as f64), Point::new(10.05, y as f64)))
        .max_by(|p, q| {
            let (e, s) = tops(p.0, p.1);
            let (f, r) = tops(q.0, q.1);
            (e - s).total_cmp(&(f - r))
        })
        .unwrap();
    let (exact_top, sampled_top) = tops(a, b);
    assert!(
        exact_top > sampled_top + 1.0,
        "{exact_top} vs {sampled_top}"
    );
    let z = sampled_top + 100.5;
    let c = space3d::check(&s, &setup, 10_000.0, &[a, b], &[z, z]);
    let exact = t.lowest_clearance(a, z, b, z);
    assert!(
        (c.min_agl_m - exact).abs() < 1e-6,
        "{} vs {exact}",
        c.min_agl_m
    );
    assert!(c.min_agl_m < 100.0);
    assert_eq!(c.clearance_violations, 1);
}

/// A random DEM of one of three kinds, from `seed`: spiky (every point independent), needles
/// (flat with single tall points) or a random walk.
fn dem(kind: u8, seed: u64, cols: usize, rows: usize, top: f64) -> Vec<f32> {
    let mut state = seed | 1;
    let mut next = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut h = vec![0.0f64; cols * rows];
    match kind {
        0 => h.iter_mut().for_each(|v| *v = next() * top),
        1 => {
            for _ in 0..(cols * rows / 12).max(1) {
                let at = (next() * (cols * rows) as f64) as usize % (cols * rows);
                h[at] = top * (0.3 + 0.7 * next());
            }
        }
        _ => {
            for j in 0..rows {
                for i in 0..cols {
                    let from = match (i, j) {
                        (0, 0) => top * 0.5,
                        (0, _) => h[(j - 1) * cols],
                        (_, 0) => h[i - 1],
                        _ => 0.5 * (h[j * cols + i - 1] + h[(j - 1) * cols + i]),
                    };
                    h[j * cols + i] = (from + (next() - 0.5) * top * 0.4).clamp(0.0, top);
                }
            }
        }
    }
    h.into_iter().map(|v| v as f32).collect()
}

/// Where a radar goes, relative to a route planned without it: the fraction of the route's
/// length where its centre is, a sideways offset (cells), its radius (tiny, under a sample
/// spacing, or larger) and where the route's altitude cuts its sphere: through the antenna's
/// altitude (0) or near the top or bottom of the sphere (its thin caps: +-0.85 to 1 radius).
type RadarDraw = (bool, f64, f64, f64, f64);

fn radar_draw() -> impl Strategy<Value = RadarDraw> {
    (
        any::<bool>(),
        0.0f64..1.0,
        -0.06f64..0.06,
        prop_oneof![0.005f64..0.1, 0.3f64..3.0],
        prop_oneof![Just(0.0), 0.85f64..1.0, -1.0f64..-0.85, -0.5f64..0.5],
    )
}

/// The point at fraction `at` of the route's length (cells) and its altitude.
fn along(points: &[Point], alts: &[f64], at: f64) -> (Point, f64) {
    let total: f64 = points.windows(2).map(|w| w[0].dist(w[1])).sum();
    let mut left = at * total;
    for (w, z) in points.windows(2).zip(alts.windows(2)) {
        let l = w[0].dist(w[1]);
        if left <= l && l > 0.0 {
            let f = left / l;
            let p = Point::new(
                w[0].x + f * (w[1].x - w[0].x),
                w[0].y + f * (w[1].y - w[0].y),
            );
            return (p, z[0] + f * (z[1] - z[0]));
        }
        left -= l;
    }
    (points[points.len() - 1], alts[alts.len() - 1])
}

/// The radars (centre, radius, antenna height) drawn by `draws` onto the routes that `optimal`
/// and `astar` (level) fly on `s` without radars.
fn radars_on_routes(s: &Scenario, draws: &[RadarDraw]) -> Vec<(f64, f64, f64, f64)> {
    let world = World::new(s.clone());
    let routes: Vec<(Vec<Point>, Vec<f64>)> = ["optimal", "astar"]
        .iter()
        .map(|name| {
            let r = planner::plan(&world, name, &json!({}), 0, &mut NoObserver).unwrap();
            route_of(&r)
        })
        .collect();
    let setup = setup_of(s);
    let m_per_cell = s.map.cell_km * 1000.0;
    draws
        .iter()
        .filter_map(|&(level, at, side, radius, cap)| {
            let (points, alts) = &routes[usize::from(level)];
            if points.len() < 2 {
                return None;
            }
            let (p, z) = along(points, alts, at);
            let c = Point::new(p.x + side, p.y - side);
            // antennas stand at most 1000 m above their ground
            let radius = radius.min(600.0 / m_per_cell);
            let zc = z - cap * radius * m_per_cell;
            let height = (zc - setup.terrain.height_at(c.x, c.y)).clamp(0.0, 1000.0);
            Some((c.x, c.y, radius, height))
        })
        .collect()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    /// Random DEMs (spiky, needles, random walks) and radars put on the routes flown without
    /// them (tiny ones between samples, and normal ones whose thin caps the routes' altitudes
    /// cut): every 3D planner's route called feasible passes the dense independent test, and
    /// the checker's least clearance is the exact one.
    #[test]
    fn every_feasible_3d_route_passes_the_dense_independent_ray_test(
        kind in 0u8..3,
        seed in any::<u64>(),
        top in 50.0f64..500.0,
        cell_km in prop_oneof![Just(0.1), Just(0.25), Just(1.0)],
        draws in prop::collection::vec(radar_draw(), 1..4),
        start_y in 1i64..6,
        target_y in 1i64..6,
    ) {
        let (cols, rows) = (12, 8);
        let ends = ([1, start_y], [10, target_y]);
        let heights = dem(kind, seed, cols, rows, top);
        let bare = with_dem((cols, rows, cell_km), heights.clone(), &[], ends);
        let radars = radars_on_routes(&bare, &draws);
        let s = with_dem((cols, rows, cell_km), heights, &radars, ends);
        let setup = setup_of(&s);
        let world = World::new(s.clone());
        // the exact search's answer: a proof that no route exists, or the shortest length
        let mut optimum: Option<Option<f64>> = None;
        for (name, params) in [
            ("optimal", json!({})),
            ("aco", json!({"ants": 6, "iterations": 8, "threads": 1})),
            ("astar", json!({})),
            ("theta-star", json!({})),
        ] {
            let r = planner::plan(&world, name, &params, 0, &mut NoObserver).unwrap();
            let best = *optimum.get_or_insert(r.length_km.filter(|_| r.feasible));
            if r.feasible && name == "aco" {
                // the colony walks the exact search's 3D lattice: a feasible route where the
                // search proved none, or shorter than its optimum, is a wrong proof or check
                prop_assert!(best.is_some(), "{name} found a route where optimal proved none");
                prop_assert!(r.length_km.unwrap() >= best.unwrap() * (1.0 - 1e-9), "{name}");
            }
            if r.status != Status::Found {
                continue;
            }
            let (points, alts) = route_of(&r);
            let c = space3d::check(&s, &setup, f64::INFINITY, &points, &alts);
            let exact = points
                .windows(2)
                .zip(alts.windows(2))
                .map(|(w, z)| setup.terrain.lowest_clearance(w[0], z[0], w[1], z[1]))
                .fold(f64::INFINITY, f64::min);
            if points.len() > 1 {
                prop_assert!((c.min_agl_m - exact).abs() < 1e-6, "{name}: {} vs {exact}", c.min_agl_m);
            }
            if r.feasible {
                let found = breach(&s, &setup, &points, &alts);
                prop_assert!(found.is_none(), "{name}: {found:?} on {:?} at {alts:?}", r.waypoints);
            }
        }
    }
}
