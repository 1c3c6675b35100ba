//! The trajectory's tangent graph, bounded: through its index it finds the same shortest paths as
//! the reference graph that keeps every tangent point and tests every obstacle (on generated
//! inputs with overlapping radars, convex and non-convex zones), large inputs are planned, and
//! what is over its limits or out of time is refused with a message naming the stage.

use antroute_core::continuous::{self, Circle, Limits, Obstacles};
use antroute_core::executor::Budget;
use antroute_core::geom::Point;
use antroute_core::scenario::Scenario;
use antroute_core::{Error, World};
use std::f64::consts::TAU;
use std::fmt::Write;
use std::time::Instant;

/// A small deterministic generator (xorshift), so that the inputs are the same on every run.
struct Gen(u64);

impl Gen {
    fn next(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        lo + (hi - lo) * (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

fn polygon(cx: f64, cy: f64, r: f64, n: usize, turn: f64) -> Vec<Point> {
    (0..n)
        .map(|k| {
            let a = turn + TAU * k as f64 / n as f64;
            Point::new(cx + r * a.cos(), cy + r * a.sin())
        })
        .collect()
}

/// `n` radars of radius 0.5 to `r_max` on a 32 x 32 map round the origin (overlapping ones
/// included), none holding start (-14, -14) or target (14, 14), and the given zones.
fn scenario(seed: u64, n: usize, r_max: f64, zones: &[Vec<Point>]) -> Scenario {
    let mut g = Gen(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1);
    let mut text = String::from(
        "name = \"gen\"\nstart = [-14, -14]\ntarget = [14, 14]\n[map]\ncells = [32, 32]\n\
         cell_km = 3.0\norigin = [-16, -16]\n",
    );
    let mut placed = 0;
    while placed < n {
        let (x, y, r) = (g.next(-15.0, 15.0), g.next(-15.0, 15.0), g.next(0.5, r_max));
        let clear_of = |px: f64, py: f64| (x - px).hypot(y - py) > r + 1.5;
        let off_zones = zones.iter().all(|z| {
            z.iter()
                .all(|p| (x - p.x).hypot(y - p.y) > r + 0.5 || r_max > 2.0)
        });
        if clear_of(-14.0, -14.0) && clear_of(14.0, 14.0) && off_zones {
            writeln!(text, "[[radar]]\ncenter = [{x}, {y}]\nradius = {r}").unwrap();
            placed += 1;
        }
    }
    for z in zones {
        let pts: Vec<String> = z.iter().map(|p| format!("[{}, {}]", p.x, p.y)).collect();
        writeln!(text, "[[no_fly]]\npolygon = [{}]", pts.join(", ")).unwrap();
    }
    Scenario::from_toml_str(&text, "gen.toml").unwrap()
}

fn length(p: &Option<(Vec<continuous::Piece>, f64)>) -> Option<f64> {
    p.as_ref().map(|(_, l)| *l)
}

fn assert_same(a: Option<f64>, b: Option<f64>, what: &str) {
    match (a, b) {
        (Some(a), Some(b)) => assert!((a - b).abs() <= 1e-9 * (1.0 + b), "{what}: {a} vs {b}"),
        (a, b) => assert_eq!(a, b, "{what}"),
    }
}

#[test]
fn the_bounded_graph_finds_the_reference_paths() {
    let ell = vec![
        Point::new(-6.0, -6.0),
        Point::new(4.0, -6.0),
        Point::new(4.0, -3.0),
        Point::new(-3.0, -3.0),
        Point::new(-3.0, 6.0),
        Point::new(-6.0, 6.0),
    ];
    let mut cases = Vec::new();
    for seed in 0..12 {
        cases.push(scenario(seed, 12 + 2 * seed as usize, 2.5, &[]));
    }
    cases.push(scenario(20, 6, 1.0, &[polygon(2.0, 1.0, 5.0, 120, 0.1)]));
    cases.push(scenario(21, 5, 1.0, std::slice::from_ref(&ell)));
    cases.push(scenario(
        22,
        8,
        1.0,
        &[
            polygon(-7.0, 5.0, 3.0, 7, 0.0),
            polygon(6.0, -5.0, 3.0, 5, 0.3),
        ],
    ));
    let mut detours = 0;
    for (k, s) in cases.into_iter().enumerate() {
        let world = World::new(s);
        let sc = &world.scenario();
        let (a, b) = (sc.start_point(), sc.target_point());
        for r_min in [0.0, sc.uav.r_min_km() / sc.map.cell_km] {
            let ob = continuous::obstacles(&world, r_min);
            let fast = continuous::shortest_path(a, b, &ob);
            let slow = continuous::shortest_path_reference(a, b, &ob);
            assert_same(
                length(&fast),
                length(&slow),
                &format!("case {k}, r_min {r_min}"),
            );
            if let Some(l) = length(&fast) {
                detours += usize::from(l > a.dist(b) + 1e-6);
            }
            // the search in the homotopy class of the shortest path's own polyline
            if let Some((pieces, _)) = &fast {
                let mut pts = vec![a];
                for p in pieces {
                    if let continuous::Piece::Line(_, q) = p {
                        pts.push(*q);
                    }
                }
                let rays = continuous::radar_circles(&world, 0.0);
                let word = continuous::signature(&pts, &rays);
                let fast = continuous::shortest_path_in_class(a, b, &ob, &rays, &word);
                let slow = continuous::shortest_path_in_class_reference(a, b, &ob, &rays, &word);
                assert_same(length(&fast), length(&slow), &format!("case {k} in class"));
            }
        }
    }
    // the inputs make the paths bend round obstacles, not go straight
    assert!(detours >= 20, "{detours}");
}

#[test]
fn a_large_field_is_planned_and_an_over_large_one_refused() {
    // 1000 radars on 128 x 128 (issue 14: 79 s and 21.9 GB before the index)
    let mut g = Gen(7);
    let mut text = String::from(
        "name = \"many\"\nstart = [2, 2]\ntarget = [125, 125]\n[map]\ncells = [128, 128]\n\
         cell_km = 3.0\norigin = [0, 0]\n",
    );
    let mut placed = 0;
    while placed < 1000 {
        let (x, y, r) = (g.next(1.0, 126.0), g.next(1.0, 126.0), g.next(0.5, 2.0));
        if (x - 2.0).hypot(y - 2.0) > r + 1.0 && (x - 125.0).hypot(y - 125.0) > r + 1.0 {
            writeln!(text, "[[radar]]\ncenter = [{x}, {y}]\nradius = {r}").unwrap();
            placed += 1;
        }
    }
    let world = World::new(Scenario::from_toml_str(&text, "many.toml").unwrap());
    let bound = continuous::try_bound_length(&world, None).unwrap().unwrap();
    assert!(bound >= 123.0 * 2f64.sqrt() - 1e-9, "{bound}");

    // 15,000 circles: 450,030,001 tangents to test, over the limit, refused before any is
    let circles: Vec<Circle> = (0..15_000)
        .map(|k| Circle {
            center: Point::new((k % 150) as f64 * 4.0, (k / 150) as f64 * 4.0),
            radius: 1.0,
        })
        .collect();
    let ob = Obstacles {
        circles,
        ..Obstacles::default()
    };
    let limits = Limits {
        source: "big.toml",
        budget: None,
    };
    let started = Instant::now();
    let err = continuous::try_shortest_path(
        Point::new(-2.0, -2.0),
        Point::new(600.0, 600.0),
        &ob,
        &limits,
    )
    .unwrap_err();
    assert!(matches!(err, Error::Limit { .. }));
    assert_eq!(
        err.to_string(),
        "big.toml: trajectory: the trajectory's tangent graph would test 450030001 tangents \
         between 15000 circles and 0 corners, more than 100000000; use fewer radars or zone \
         corners, or plan without the trajectory"
    );
    assert!(started.elapsed().as_secs() < 5, "refused before the work");
    // the plain call says there is no bound rather than running
    assert!(
        continuous::shortest_path(Point::new(-2.0, -2.0), Point::new(600.0, 600.0), &ob).is_none()
    );
}

#[test]
fn the_time_limit_and_a_stop_reach_into_the_tangent_graph() {
    let world = World::new(scenario(3, 30, 2.0, &[]));
    let passed = Budget::new(Some(Instant::now()));
    let err = continuous::try_bound_length(&world, Some(&passed)).unwrap_err();
    assert_eq!(
        err.to_string(),
        "gen: trajectory: the trajectory's tangent graph was stopped (the time limit passed) \
         before it was complete; allow more time, or plan without the trajectory"
    );
    let stopped = Budget::new(None);
    stopped.stop();
    let route = [
        world.scenario().start_point(),
        world.scenario().target_point(),
    ];
    let err = continuous::try_trajectory(&world, &route, Some(&stopped)).unwrap_err();
    assert_eq!(
        err.to_string(),
        "gen: trajectory: the trajectory's tangent graph was stopped (interrupted) before it \
         was complete; allow more time, or plan without the trajectory"
    );
    // an unspent budget changes nothing
    let open = Budget::new(None);
    assert_eq!(
        continuous::try_bound_length(&world, Some(&open)).unwrap(),
        continuous::bound_length(&world)
    );
}
