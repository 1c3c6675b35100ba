//! No-fly polygons must be simple (OGC): a ring that crosses or touches itself (a pentagram, a
//! ring traced twice, a bowtie) is refused with its file, line and the first place its edges
//! meet, since the even-odd rule would count the area it encloses twice as free. Simple ones,
//! concave included, are planned around as before.

use antroute_core::executor::NoObserver;
use antroute_core::geom::Point;
use antroute_core::ring::ring_fault;
use antroute_core::{Scenario, World, planner, presets};
use proptest::prelude::*;
use serde_json::json;

const SIMPLE: &str = "a polygon must be simple (OGC): its edges may meet only where consecutive \
                      edges share a vertex";

fn scenario(start: [i64; 2], target: [i64; 2], polygon: &str) -> String {
    format!(
        "name = \"zones\"\nstart = [{}, {}]\ntarget = [{}, {}]\n[map]\ncells = [20, 20]\n\
         cell_km = 5.0\norigin = [0, 0]\n[[no_fly]]\npolygon = {polygon}\n",
        start[0], start[1], target[0], target[1]
    )
}

fn refusal(text: &str) -> String {
    Scenario::from_toml_str(text, "scen.toml")
        .unwrap_err()
        .to_string()
}

#[test]
fn a_pentagram_is_refused_at_its_first_crossing() {
    // its centre, around (10, 10), has winding number 2: free by the even-odd rule
    let star = "[[18, 10], [3.53, 14.7], [12.47, 2.39], [12.47, 17.61], [3.53, 5.3]]";
    assert_eq!(
        refusal(&scenario([10, 10], [11, 10], star)),
        format!(
            "scen.toml:9: no_fly[0].polygon: edge 1 ([3.53, 14.7] to [12.47, 2.39]) and edge 3 \
             ([12.47, 17.61] to [3.53, 5.3]) cross at [6.943323, 10]; {SIMPLE}"
        )
    );
}

#[test]
fn a_ring_traced_twice_is_refused_where_it_first_meets_itself() {
    let twice = "[[5, 5], [15, 5], [15, 15], [5, 15], [5, 5], [15, 5], [15, 15], [5, 15]]";
    assert_eq!(
        refusal(&scenario([10, 10], [11, 10], twice)),
        format!(
            "scen.toml:9: no_fly[0].polygon: edge 0 ([5, 5] to [15, 5]) and edge 3 ([5, 15] to \
             [5, 5]) touch at [5, 5]; {SIMPLE}"
        )
    );
}

#[test]
fn a_bowtie_is_refused_naming_its_crossing_not_as_zero_area() {
    let bowtie = "[[5, 5], [15, 15], [15, 5], [5, 15]]";
    assert_eq!(
        refusal(&scenario([1, 1], [18, 1], bowtie)),
        format!(
            "scen.toml:9: no_fly[0].polygon: edge 0 ([5, 5] to [15, 15]) and edge 2 ([15, 5] \
             to [5, 15]) cross at [10, 10]; {SIMPLE}"
        )
    );
}

#[test]
fn a_ring_touching_itself_at_a_repeated_vertex_is_refused() {
    // two squares joined at the corner (10, 10), drawn as one ring
    let eight = "[[5, 5], [10, 5], [10, 10], [15, 10], [15, 15], [10, 15], [10, 10], [5, 10]]";
    assert_eq!(
        refusal(&scenario([1, 1], [18, 1], eight)),
        format!(
            "scen.toml:9: no_fly[0].polygon: edge 1 ([10, 5] to [10, 10]) and edge 6 ([10, 10] \
             to [5, 10]) touch at [10, 10]; {SIMPLE}"
        )
    );
}

#[test]
fn a_valid_concave_polygon_is_accepted_and_planned_around() {
    // a U open to the north, with the start inside its notch and the target south of it
    let u = "[[5, 5], [15, 5], [15, 15], [12, 15], [12, 8], [8, 8], [8, 15], [5, 15], [5, 5]]";
    let text = scenario([10, 12], [10, 2], u) + "[uav]\nheadings = 8\nturn_limit_deg = 90\n";
    let s = Scenario::from_toml_str(&text, "scen.toml").unwrap();
    let world = World::new(s);
    for name in ["astar", "theta-star", "optimal"] {
        let r = planner::plan(&world, name, &json!({}), 1, &mut NoObserver).unwrap();
        assert!(r.feasible, "{name}: {:?}", r.status);
        assert_eq!(r.no_fly_violations, 0, "{name}");
    }
}

#[test]
fn every_preset_still_loads() {
    for name in presets::all_names() {
        presets::preset(name).unwrap();
    }
}

#[test]
fn a_large_simple_polygon_is_accepted_and_a_large_star_refused() {
    // 10,000 vertices (the most a zone may have): a wavy circle, then the star polygon {n/k}
    let n = 10_000;
    let wavy: Vec<String> = (0..n)
        .map(|k| {
            let t = std::f64::consts::TAU * k as f64 / n as f64;
            let r = 8.0 + 0.5 * (40.0 * t).sin();
            format!("[{}, {}]", 10.0 + r * t.cos(), 10.0 + r * t.sin())
        })
        .collect();
    let text = scenario([0, 0], [19, 0], &format!("[{}]", wavy.join(", ")));
    Scenario::from_toml_str(&text, "scen.toml").unwrap();
    let star: Vec<Point> = (0..n)
        .map(|k| {
            let t = std::f64::consts::TAU * (k * 4999 % n) as f64 / n as f64;
            Point::new(10.0 + 8.0 * t.cos(), 10.0 + 8.0 * t.sin())
        })
        .collect();
    assert!(ring_fault(&star).is_some());
}

/// An independent oracle on integer vertices (exact in i64): a ring is simple when, after
/// dropping repeated consecutive vertices, it has 3 or more vertices, no two non-consecutive
/// edges share a point and no two consecutive ones fold back along each other.
fn simple_by_brute_force(v: &[(i64, i64)]) -> bool {
    let n = v.len();
    let ring: Vec<(i64, i64)> = (0..n)
        .filter(|&k| v[k] != v[(k + 1) % n])
        .map(|k| v[k])
        .collect();
    let m = ring.len();
    if m < 3 {
        return false;
    }
    let orient = |a: (i64, i64), b: (i64, i64), c: (i64, i64)| {
        ((b.0 - a.0) * (c.1 - a.1) - (b.1 - a.1) * (c.0 - a.0)).signum()
    };
    let on = |a: (i64, i64), b: (i64, i64), p: (i64, i64)| {
        orient(a, b, p) == 0
            && p.0 >= a.0.min(b.0)
            && p.0 <= a.0.max(b.0)
            && p.1 >= a.1.min(b.1)
            && p.1 <= a.1.max(b.1)
    };
    let touch = |a, b, c, d| {
        let (o1, o2, o3, o4) = (
            orient(a, b, c),
            orient(a, b, d),
            orient(c, d, a),
            orient(c, d, b),
        );
        (o1 * o2 < 0 && o3 * o4 < 0) || on(a, b, c) || on(a, b, d) || on(c, d, a) || on(c, d, b)
    };
    for i in 0..m {
        let (a, b, c) = (ring[i], ring[(i + 1) % m], ring[(i + 2) % m]);
        let dot = (b.0 - a.0) * (c.0 - b.0) + (b.1 - a.1) * (c.1 - b.1);
        if orient(a, b, c) == 0 && dot < 0 {
            return false;
        }
        for j in i + 2..m {
            if (j + 1) % m == i {
                continue;
            }
            if touch(a, b, ring[j], ring[(j + 1) % m]) {
                return false;
            }
        }
    }
    true
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    /// On a small grid (full of touches, collinear overlaps and repeated vertices) the sweep
    /// finds a fault exactly when the brute-force oracle does, and so it does halved and moved
    /// 10^6 cells away (coordinates such as -999999.75).
    #[test]
    fn the_sweep_agrees_with_a_brute_force_oracle(
        v in prop::collection::vec((0i64..5, 0i64..5), 3..9)
    ) {
        let expected = simple_by_brute_force(&v);
        let points: Vec<Point> = v.iter().map(|&(x, y)| Point::new(x as f64, y as f64)).collect();
        prop_assert_eq!(ring_fault(&points).is_none(), expected);
        let halves: Vec<Point> = v
            .iter()
            .map(|&(x, y)| Point::new(x as f64 / 2.0 + 0.25, y as f64 / 2.0 - 1e6))
            .collect();
        prop_assert_eq!(ring_fault(&halves).is_none(), expected);
    }
}

#[test]
fn a_pop_up_zone_that_is_not_simple_is_refused_at_load() {
    let mut text = presets::preset("paper-four-threats").unwrap().to_toml();
    text += "\n[[event]]\nat_km = 4\nno_fly = { polygon = [[5, 5], [9, 9], [9, 5], [5, 9]] }\n";
    let e = Scenario::from_toml_str(&text, "s.toml")
        .unwrap_err()
        .to_string();
    let line = text.lines().count();
    assert_eq!(
        e,
        format!(
            "s.toml:{line}: event[0].no_fly.polygon: edge 0 ([5, 5] to [9, 9]) and edge 2 ([9, 5] \
             to [5, 9]) cross at [7, 7]; {SIMPLE}"
        )
    );
}
