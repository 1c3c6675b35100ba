//! Issue 34: the 3D checker's detection probability over terrain, the hazard integrated over the
//! parts of each leg the radar sees, at the slant distance from its antenna. Checked here against
//! the flat checker where nothing masks, and against a direct integration over the seen part the
//! test finds itself with the terrain module's exact ray test (`terrain::line_of_sight`).

use antroute_core::Scenario;
use antroute_core::geom::Point;
use antroute_core::space3d::{self, Setup3d, Verified3d};
use antroute_core::terrain::line_of_sight;
use antroute_core::threat::ThreatField;

/// A 24 x 24 map of 1 km cells, a radar of radius 10 at (0, 10) with its antenna 10 m up, the
/// UAV at 300 km/h, scans every 10 s; `peaks` are `[[terrain.peak]]` tables.
fn scenario(peaks: &str) -> Scenario {
    let text = format!(
        "name = \"detection3d\"\nstart = [23, 1]\ntarget = [23, 22]\n[map]\ncells = [24, 24]\n\
         cell_km = 1.0\norigin = [0, 0]\n[uav]\nspeed_kmh = 300\nmin_clearance_m = 50\n\
         [terrain]\nbase_m = 0\n{peaks}\n[[radar]]\ncenter = [0.0, 10.0]\nradius = 10\n\
         height_m = 10\n"
    );
    Scenario::from_toml_str(&text, "detection3d.toml").unwrap()
}

fn measured(s: &Scenario, points: &[Point], alts: &[f64]) -> (Verified3d, Setup3d) {
    let setup = Setup3d::from_scenario(s).unwrap().unwrap();
    let threats = ThreatField::new(s);
    let v = space3d::measure(s, &threats, &setup, points, alts).unwrap();
    (v, setup)
}

/// The scans per km flown and C of the test's radar (radius 10 cells of 1 km, P = 10 % there).
const SCANS_PER_KM: f64 = 1.0 / (300.0 / 3600.0 * 10.0);
const C: f64 = 0.1 * 10_000.0;

/// -ln(1 - P) at slant distance squared `d2` (km^2).
fn rate(d2: f64) -> f64 {
    -(-(C / (d2 * d2)).min(1.0)).ln_1p()
}

/// The hazard over the fractions `lo` to `hi` of the leg from `a` at `za` to `b` at `zb` seen
/// from the antenna at `c`, `zc`: composite Simpson with `n` intervals, in km flown in 3D.
fn direct(
    (a, za): (Point, f64),
    (b, zb): (Point, f64),
    (c, zc): (Point, f64),
    (lo, hi): (f64, f64),
) -> f64 {
    let n = 20_000;
    let len = a.dist(b).hypot((zb - za) / 1000.0);
    let f = |t: f64| {
        let p = Point::new(a.x + t * (b.x - a.x), a.y + t * (b.y - a.y));
        let dz = (za + t * (zb - za) - zc) / 1000.0;
        rate(p.dist2(c) + dz * dz)
    };
    let h = (hi - lo) / n as f64;
    let mut sum = f(lo) + f(hi);
    for i in 1..n {
        sum += f(lo + i as f64 * h) * if i % 2 == 1 { 4.0 } else { 2.0 };
    }
    SCANS_PER_KM * len * sum * h / 3.0
}

#[test]
fn a_route_behind_a_ridge_is_not_detected_where_the_flat_figure_is_large() {
    // a ridge 1500 m high along x = 6, the route along x = 12 at 300 m behind it
    let s =
        scenario("[[terrain.peak]]\ncenter = [6.0, 10.0]\nheight_m = 1500\nspread = [1.0, 40.0]\n");
    let points = [Point::new(12.0, 2.0), Point::new(12.0, 18.0)];
    let (v, _) = measured(&s, &points, &[300.0, 300.0]);
    assert!(v.metrics.detection > 0.3, "flat {}", v.metrics.detection);
    assert_eq!(v.check.detection, 0.0);
    assert_eq!(v.check.detection_by_radar, vec![0.0]);
    assert_eq!(v.check.detection_scans, Some(0.0));
}

#[test]
fn a_route_in_plain_sight_over_flat_terrain_has_the_flat_figure() {
    // flat ground at 0 m: at the antenna's altitude (10 m) the slant distance is the flat one
    let s = scenario("");
    let points = [
        Point::new(12.0, 1.0),
        Point::new(7.0, 6.0),
        Point::new(6.0, 14.0),
        Point::new(14.0, 22.0),
    ];
    let (v, _) = measured(&s, &points, &[10.0; 4]);
    let (flat, ours) = (v.metrics.detection, v.check.detection);
    assert!(flat > 0.1, "{flat}");
    assert!(((ours - flat) / flat).abs() < 1e-9, "{ours} {flat}");
    let (fs, os) = (
        v.metrics.detection_scans.unwrap(),
        v.check.detection_scans.unwrap(),
    );
    assert!((fs - os).abs() < 1e-12, "{fs} {os}");
}

#[test]
fn a_route_in_plain_sight_at_altitude_integrates_the_slant_distance() {
    // flat ground, the route 1.5 to 2 km above the antenna, climbing: the slant distance
    let s = scenario("");
    let c = (Point::new(0.0, 10.0), 10.0);
    let legs = [
        (
            (Point::new(8.0, 1.0), 1500.0),
            (Point::new(7.0, 9.0), 1800.0),
        ),
        (
            (Point::new(7.0, 9.0), 1800.0),
            (Point::new(9.0, 20.0), 2000.0),
        ),
    ];
    let points = [legs[0].0.0, legs[1].0.0, legs[1].1.0];
    let (v, _) = measured(&s, &points, &[1500.0, 1800.0, 2000.0]);
    let hazard: f64 = legs.iter().map(|&(a, b)| direct(a, b, c, (0.0, 1.0))).sum();
    let expected = -(-hazard).exp_m1();
    let ours = v.check.detection;
    assert!(expected > 0.05 && expected < 0.99, "{expected}");
    assert!(
        ((ours - expected) / expected).abs() < 1e-9,
        "{ours} {expected}"
    );
    // lower than the flat figure, which reads the horizontal distance
    assert!(ours < v.metrics.detection);
}

#[test]
fn a_half_hidden_leg_gets_the_integral_over_its_seen_part() {
    // a hill south-east of the radar hides the southern part of the leg along x = 12
    let s =
        scenario("[[terrain.peak]]\ncenter = [6.0, 5.0]\nheight_m = 1200\nspread = [1.5, 3.0]\n");
    let (a, b, z) = (Point::new(12.0, 0.5), Point::new(12.0, 20.0), 300.0);
    let (v, setup) = measured(&s, &[a, b], &[z, z]);
    let t = &setup.terrain;
    let c = Point::new(0.0, 10.0);
    let zc = t.height_at(c.x, c.y) + 10.0;
    let sees = |f: f64| {
        let p = Point::new(a.x + f * (b.x - a.x), a.y + f * (b.y - a.y));
        line_of_sight(t, c, zc, p, z)
    };
    // the seen intervals: a dense scan for where sight changes, each change found by bisection
    let n = 4000;
    let mut changes = Vec::new();
    for i in 0..n {
        let (mut lo, mut hi) = (i as f64 / n as f64, (i + 1) as f64 / n as f64);
        let first = sees(lo);
        if first != sees(hi) {
            for _ in 0..60 {
                let mid = 0.5 * (lo + hi);
                if sees(mid) == first {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            changes.push(0.5 * (lo + hi));
        }
    }
    assert_eq!(changes.len(), 1, "one shadow edge: {changes:?}");
    assert!(!sees(0.0) && sees(1.0));
    let edge = changes[0];
    assert!(edge > 0.2 && edge < 0.8, "{edge}");
    let seen = direct((a, z), (b, z), (c, zc), (edge, 1.0));
    let whole = direct((a, z), (b, z), (c, zc), (0.0, 1.0));
    assert!(seen < 0.8 * whole, "{seen} {whole}");
    let ours = -(-v.check.detection).ln_1p();
    // an upper bound: at least the seen part's, at most a metre more of the leg at the edge
    let d2 = {
        let p = Point::new(a.x + edge * (b.x - a.x), a.y + edge * (b.y - a.y));
        p.dist2(c) + ((z - zc) / 1000.0).powi(2)
    };
    let metre = SCANS_PER_KM * 1e-3 * rate(d2);
    assert!(ours >= seen * (1.0 - 1e-9), "{ours} below {seen}");
    assert!(ours <= seen + 1.01 * metre, "{ours} above {seen} + {metre}");
}

/// The planner's masked hazard of each leg (`space3d::masked`, its own sight and Gauss-Kronrod),
/// radar 0's, summed.
fn planners_hazard(s: &Scenario, setup: &Setup3d, points: &[Point], alts: &[f64]) -> f64 {
    use antroute_core::space3d::masked::{masked_hazard, slope_bound};
    use antroute_core::threat::risk::Risk;
    let threats = ThreatField::new(s);
    let risk = Risk::new(s, &threats.radars);
    let t = &setup.terrain;
    let c = risk.radars[0].center;
    let zc = t.height_at(c.x, c.y) + setup.antenna_m[0];
    let slope = slope_bound(t);
    points
        .windows(2)
        .zip(alts.windows(2))
        .map(|(p, z)| masked_hazard(t, slope, &risk.radars[0], zc, (p[0], z[0]), (p[1], z[1])))
        .sum()
}

#[test]
fn the_planners_masked_hazard_is_the_checkers_in_sight_and_behind_a_ridge_and_near_it_at_an_edge() {
    let hazard = |v: &Verified3d| -(-v.check.detection).ln_1p();
    // in plain sight, climbing over flat ground: the same integral by two methods
    let s = scenario("");
    let points = [
        Point::new(8.0, 1.0),
        Point::new(7.0, 9.0),
        Point::new(9.0, 20.0),
    ];
    let alts = [1500.0, 1800.0, 2000.0];
    let (v, setup) = measured(&s, &points, &alts);
    let (ours, theirs) = (planners_hazard(&s, &setup, &points, &alts), hazard(&v));
    assert!(
        theirs > 0.05 && ((ours - theirs) / theirs).abs() < 1e-8,
        "{ours} {theirs}"
    );
    // behind the ridge: none
    let s =
        scenario("[[terrain.peak]]\ncenter = [6.0, 10.0]\nheight_m = 1500\nspread = [1.0, 40.0]\n");
    let points = [Point::new(12.0, 2.0), Point::new(12.0, 18.0)];
    let (_, setup) = measured(&s, &points, &[300.0, 300.0]);
    assert_eq!(planners_hazard(&s, &setup, &points, &[300.0, 300.0]), 0.0);
    // half hidden: the planner counts a point seen from half a metre below the lowest altitude
    // the radar sees, which moves the shadow's edge a little its way, never the other
    let s =
        scenario("[[terrain.peak]]\ncenter = [6.0, 5.0]\nheight_m = 1200\nspread = [1.5, 3.0]\n");
    let points = [Point::new(12.0, 0.5), Point::new(12.0, 20.0)];
    let (v, setup) = measured(&s, &points, &[300.0, 300.0]);
    let (ours, theirs) = (
        planners_hazard(&s, &setup, &points, &[300.0, 300.0]),
        hazard(&v),
    );
    assert!(ours >= theirs * (1.0 - 1e-8), "{ours} {theirs}");
    assert!(ours <= theirs * 1.001, "{ours} {theirs}");
}
