//! The masking surfaces against the exact line-of-sight test, and the behaviours a planner relies
//! on: flat ground seen everywhere, a ridge hiding its far side, curvature at 50 km.

use super::*;
use crate::geom::Point;

/// The exact lowest altitude at which an antenna at `a`, altitude `za`, sees grid point `p`:
/// bisection on the exact test to a millimetre.
fn exact_lowest(t: &Terrain, a: Point, za: f64, p: Point) -> f64 {
    let ground = t.height_at(p.x, p.y);
    let seen = |z: f64| line_of_sight(t, a, za, p, z);
    if seen(ground) {
        return ground;
    }
    let (mut lo, mut hi) = (ground, ground + 20_000.0);
    while hi - lo > 1e-3 {
        let mid = 0.5 * (lo + hi);
        if seen(mid) {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    hi
}

/// A small deterministic generator (splitmix64) for the survey below.
struct Mix(u64);
impl Mix {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }
}

/// A random eq. 9 terrain on a 64 x 64 grid and a radar on it, as the agreement tests draw them:
/// 1 to 5 peaks of 100 to 2500 m with spreads of 3 to 12 cells, cells of 0.2 to 2 km, the antenna
/// 5 to 50 m above the ground at a whole or a fractional cell.
fn random_case(rng: &mut Mix) -> (Terrain, MaskSurface) {
    let frame = GridFrame {
        cols: 64,
        rows: 64,
        origin: [-20, -30],
        cell_km: rng.range(0.2, 2.0),
    };
    let peaks: Vec<Peak> = (0..1 + (rng.next() * 5.0) as usize)
        .map(|_| Peak {
            center: [rng.range(-20.0, 44.0), rng.range(-30.0, 34.0)],
            height_m: rng.range(100.0, 2500.0),
            spread: [rng.range(3.0, 12.0), rng.range(3.0, 12.0)],
        })
        .collect();
    let t = Terrain::from_peaks("t", frame, rng.range(0.0, 300.0), &peaks).unwrap();
    let mut c = Point::new(rng.range(-15.0, 39.0), rng.range(-25.0, 29.0));
    if rng.next() < 0.5 {
        c = Point::new(c.x.round(), c.y.round());
    }
    let m = MaskSurface::new("t", 0, &t, c, rng.range(5.0, 50.0), 200.0).unwrap();
    (t, m)
}

fn relief(t: &Terrain) -> f64 {
    let low = t
        .heights()
        .iter()
        .fold(f64::INFINITY, |m, &h| m.min(f64::from(h)));
    t.max_height() - low
}

/// The surface against the exact test on 12,000 random points of 60 random terrains. The sweep
/// interpolates each point's horizon from two rays one cell apart, and the interpolations of one
/// step feed the next: shadows' edges blur sideways (like a diffusion, by about the square root of
/// the distance in cells), so the surface is close to exact on open ground and in deep shadow and
/// off near shadows' edges. Measured here: the altitude above a grid point matches to 0.1 % of the
/// terrain's relief at 69 % of the points, to 3 % at 96 %, never off by more than 19 %; at
/// random altitudes between the ground and ground + relief, visible/invisible agrees at 99.7 %.
/// The test holds it to 99.5 % and 25 % of the relief.
#[test]
fn the_surface_agrees_with_the_exact_line_of_sight_test() {
    let mut rng = Mix(7);
    let (mut agree, mut total, mut close) = (0usize, 0usize, 0usize);
    for _ in 0..60 {
        let (t, m) = random_case(&mut rng);
        let (antenna, za) = m.antenna();
        let relief = relief(&t);
        let frame = t.frame();
        for _ in 0..200 {
            let (i, j) = ((rng.next() * 64.0) as usize, (rng.next() * 64.0) as usize);
            let p = frame.point(i, j);
            let exact = exact_lowest(&t, antenna, za, p);
            let err = (m.lowest_visible(i, j) - exact).abs();
            assert!(
                err <= 0.25 * relief,
                "at {p:?}: surface {} vs exact {exact}, relief {relief}",
                m.lowest_visible(i, j)
            );
            close += usize::from(err <= 0.03 * relief);
            let z = t.height_at(p.x, p.y) + rng.next() * relief;
            total += 1;
            agree += usize::from(line_of_sight(&t, antenna, za, p, z) == m.sees(p.x, p.y, z));
        }
    }
    assert!(
        agree as f64 >= 0.995 * total as f64,
        "agree {agree} of {total}"
    );
    assert!(
        close as f64 >= 0.95 * total as f64,
        "close {close} of {total}"
    );
}

#[test]
fn a_flat_terrain_is_seen_everywhere_within_the_reach() {
    // 50 m up, the antenna's radio horizon over the 4/3 earth is 29 km, beyond the 15 km reach.
    let frame = GridFrame {
        cols: 81,
        rows: 61,
        origin: [-40, -30],
        cell_km: 0.5,
    };
    let t = Terrain::from_peaks("t", frame, 250.0, &[]).unwrap();
    for center in [
        Point::new(0.0, 0.0),
        Point::new(3.3, -7.8),
        Point::new(-60.0, 5.0),
    ] {
        let m = MaskSurface::new("t", 0, &t, center, 50.0, 30.0).unwrap();
        for j in 0..61 {
            for i in 0..81 {
                let p = frame.point(i, j);
                let inside = p.dist(center) <= 30.0;
                let expect = if inside { 250.0 } else { f64::INFINITY };
                assert_eq!(m.lowest_visible(i, j), expect, "at {p:?} from {center:?}");
                assert_eq!(m.sees(p.x, p.y, 250.0), inside);
            }
        }
    }
}

#[test]
fn a_ridge_hides_its_far_side_and_not_the_near_side() {
    // A ridge 800 m high along x = 10 (spread 1.5 cells across, 100 cells along), the radar at
    // x = 0 with its antenna 20 m up. 1 km cells.
    let frame = GridFrame {
        cols: 41,
        rows: 41,
        origin: [-20, -20],
        cell_km: 1.0,
    };
    let ridge = Peak {
        center: [10.0, 0.0],
        height_m: 800.0,
        spread: [1.5, 100.0],
    };
    let t = Terrain::from_peaks("t", frame, 0.0, &[ridge]).unwrap();
    let radar = Point::new(0.0, 0.0);
    let m = MaskSurface::new("t", 0, &t, radar, 20.0, 40.0).unwrap();
    let (_, za) = m.antenna();
    let index = |x: i64, y: i64| ((x + 20) as usize, (y + 20) as usize);
    // The near side's ground is seen, at 150 m above the ground behind the ridge nothing is.
    let (i, j) = index(5, 0);
    assert_eq!(m.lowest_visible(i, j), t.height_at(5.0, 0.0));
    for x in 13..=20 {
        let p = Point::new(x as f64, 0.0);
        let (i, j) = index(x, 0);
        let z = t.height_at(p.x, p.y) + 150.0;
        assert!(!m.sees(p.x, p.y, z), "x = {x}");
        assert!(!line_of_sight(&t, radar, za, p, z), "x = {x}");
        // The sight line over the crest: 20 + (800 - 20) x / 10 and the earth's drop, near enough.
        let over_crest = za + (800.0 - za) * x as f64 / 10.0;
        assert!((m.lowest_visible(i, j) - over_crest).abs() < 0.05 * over_crest);
        assert!(line_of_sight(&t, radar, za, p, 1.05 * over_crest + 10.0));
    }
}

#[test]
fn the_earth_drops_147_m_at_50_km() {
    assert!((curvature_drop(50.0) - 147.15).abs() < 0.01);
    assert_eq!(curvature_drop(0.0), 0.0);
    // Over flat sea-level ground, an antenna at the ground sees a point 50 km away only from 147 m.
    let frame = GridFrame {
        cols: 51,
        rows: 1,
        origin: [0, 0],
        cell_km: 1.0,
    };
    let t = Terrain::from_peaks("t", frame, 0.0, &[]).unwrap();
    let m = MaskSurface::new("t", 0, &t, Point::new(0.0, 0.0), 0.0, 60.0).unwrap();
    assert!((m.lowest_visible(50, 0) - 147.15).abs() < 0.01);
    assert!(line_of_sight(
        &t,
        Point::new(0.0, 0.0),
        0.0,
        Point::new(50.0, 0.0),
        147.2
    ));
    assert!(!line_of_sight(
        &t,
        Point::new(0.0, 0.0),
        0.0,
        Point::new(50.0, 0.0),
        147.1
    ));
}

#[test]
fn bad_radars_are_refused_and_huge_windows_checked_before_allocation() {
    let frame = GridFrame {
        cols: 10,
        rows: 10,
        origin: [0, 0],
        cell_km: 1.0,
    };
    let t = Terrain::from_peaks("t", frame, 0.0, &[]).unwrap();
    let err = |c: Point, h: f64, r: f64| {
        MaskSurface::new("s.toml", 3, &t, c, h, r)
            .unwrap_err()
            .to_string()
    };
    let c = Point::new(5.0, 5.0);
    assert_eq!(
        err(c, -1.0, 5.0),
        "s.toml: radar[3].height_m: must be from 0 to 10000 m above the ground, got -1"
    );
    assert_eq!(
        err(Point::new(f64::NAN, 0.0), 10.0, 5.0),
        "s.toml: radar[3].center: must be two finite numbers of cells within [-10000000, \
         10000000], got [NaN, 0]"
    );
    assert_eq!(
        err(c, 10.0, 0.0),
        "s.toml: radar[3].radius: must be a positive finite number of cells of at most \
         10000000, got 0"
    );
    // A radar 9e6 cells off a small map: the window spanning both is refused, not allocated.
    assert!(
        err(Point::new(9e6, 9e6), 10.0, 1e7)
            .starts_with("s.toml: radar[3].radius: the masking surface of this radar would cover")
    );
}
