//! Obstacle rasters (`[[obstacles]]`): a raster plans exactly as the same squares given as no-fly
//! polygons (the same move marks, the same routes), the checker refuses every leg that touches
//! a blocked square, and a raster's errors name the layer.

use antroute_core::executor::NoObserver;
use antroute_core::geom::{self, Point};
use antroute_core::path;
use antroute_core::planner;
use antroute_core::scenario::Bitmap;
use antroute_core::{Scenario, World};
use proptest::prelude::*;
use serde_json::json;

fn base(size: u32, start: (i64, i64), target: (i64, i64), headings: u32, limit: f64) -> String {
    format!(
        "name = \"raster\"\nstart = [{}, {}]\ntarget = [{}, {}]\n[map]\ncells = [{size}, {size}]\n\
         cell_km = 3.0\norigin = [-3, 2]\n[uav]\nheadings = {headings}\nturn_limit_deg = {limit}\n",
        start.0 - 3,
        start.1 + 2,
        target.0 - 3,
        target.1 + 2
    )
}

/// The scenario with the blocked cells as a raster layer.
fn with_raster(text: &str, bits: &Bitmap) -> Scenario {
    let mut s = Scenario::from_toml_str(
        &format!("{text}[[obstacles]]\nraster = \"r.npy\"\n"),
        "r.toml",
    )
    .unwrap();
    s.set_obstacle_cells(0, bits.clone()).unwrap();
    s
}

/// The same blocked cells as one square no-fly polygon each.
fn with_polygons(text: &str, bits: &Bitmap) -> Scenario {
    let mut t = text.to_string();
    for (i, j) in bits.blocked_cells() {
        let (x, y) = (i as f64 - 3.0, j as f64 + 2.0);
        t += &format!(
            "[[no_fly]]\npolygon = [[{}, {}], [{}, {}], [{}, {}], [{}, {}]]\n",
            x - 0.5,
            y - 0.5,
            x + 0.5,
            y - 0.5,
            x + 0.5,
            y + 0.5,
            x - 0.5,
            y + 0.5
        );
    }
    Scenario::from_toml_str(&t, "p.toml").unwrap()
}

fn bitmap(size: usize, blocked: &[bool], start: (i64, i64), target: (i64, i64)) -> Bitmap {
    Bitmap::from_fn(size, size, |i, j| {
        let c = (i as i64, j as i64);
        c != start && c != target && blocked[j * size + i]
    })
    .unwrap()
}

/// Map size, blocked cells, start, target, headings, turn limit.
type Case = (usize, Vec<bool>, (i64, i64), (i64, i64), u32, f64);

fn cases() -> impl Strategy<Value = Case> {
    (6usize..14).prop_flat_map(|size| {
        (
            Just(size),
            prop::collection::vec(prop::bool::weighted(0.25), size * size),
            (0..size as i64, 0..size as i64),
            (0..size as i64, 0..size as i64),
            prop::sample::select(vec![8u32, 16]),
            prop::sample::select(vec![45.0f64, 90.0, 180.0]),
        )
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(32))]

    #[test]
    fn a_raster_plans_exactly_as_the_same_squares_as_polygons(
        (size, blocked, start, target, headings, limit) in cases()
    ) {
        prop_assume!(start != target);
        let bits = bitmap(size, &blocked, start, target);
        let text = base(size as u32, start, target, headings, limit);
        let (r, p) = (World::new(with_raster(&text, &bits)), World::new(with_polygons(&text, &bits)));
        prop_assert_eq!(&r.lattice().free, &p.lattice().free);
        prop_assert_eq!(&r.grid8().free, &p.grid8().free);
        for (name, params) in [
            ("optimal", json!({})),
            ("astar", json!({})),
            ("theta-star", json!({})),
            ("aco", json!({"ants": 6, "iterations": 4})),
        ] {
            let a = planner::plan(&r, name, &params, 1, &mut NoObserver).unwrap();
            let b = planner::plan(&p, name, &params, 1, &mut NoObserver).unwrap();
            prop_assert_eq!(&a.waypoints, &b.waypoints, "{}", name);
            prop_assert_eq!(a.status, b.status);
            prop_assert_eq!(a.no_fly_violations, 0);
        }
    }

    #[test]
    fn the_checker_refuses_exactly_the_legs_that_touch_a_blocked_square(
        (size, blocked, start, target, _h, _l) in cases(),
        legs in prop::collection::vec((0.0f64..13.0, 0.0f64..13.0), 1..4),
        on_grid in any::<bool>(),
    ) {
        prop_assume!(start != target);
        let bits = bitmap(size, &blocked, start, target);
        let text = base(size as u32, start, target, 16, 180.0);
        let (r, p) = (with_raster(&text, &bits), with_polygons(&text, &bits));
        let world = World::new(r.clone());
        let mut route = vec![r.start_point()];
        for (x, y) in legs {
            let (x, y) = if on_grid { (x.floor(), y.floor()) } else { (x, y) };
            let side = (size - 1) as f64;
            route.push(Point::new((x % side) - 3.0, (y % side) + 2.0));
        }
        route.push(r.target_point());
        let mr = path::evaluate(&r, world.threats(), &route);
        let mp = path::evaluate(&p, world.threats(), &route);
        prop_assert_eq!(mr.no_fly_violations, mp.no_fly_violations);
        // leg by leg, against every square
        for (leg, w) in route.windows(2).enumerate() {
            let touches = bits.blocked_cells().any(|(i, j)| {
                let (x, y) = (i as f64 - 3.0, j as f64 + 2.0);
                geom::segment_touches_box(w[0], w[1], [x - 0.5, y - 0.5, x + 0.5, y + 0.5])
            });
            let flagged = mr.violations.iter().any(|v| v.leg == Some(leg)
                && v.constraint == path::Constraint::Obstacle);
            prop_assert_eq!(touches, flagged, "leg {}", leg);
            prop_assert_eq!(world.segment_clear(w[0], w[1]), !touches);
        }
    }
}

#[test]
fn with_8_headings_a_raster_forbids_cutting_corners() {
    // free (0, 0) and (1, 1) with (1, 0) blocked: the diagonal touches its corner
    let text = base(4, (0, 0), (3, 3), 8, 180.0);
    let bits = Bitmap::from_fn(4, 4, |i, j| (i, j) == (1, 0)).unwrap();
    let s = with_raster(&text, &bits);
    let world = World::new(s.clone());
    let m = path::evaluate(
        &s,
        world.threats(),
        &[Point::new(-3.0, 2.0), Point::new(0.0, 5.0)],
    );
    assert_eq!(
        m.violations[0].message,
        "leg 0 (waypoints 0 to 1) touches blocked cell [-2, 2] of obstacles[0] (r.npy)"
    );
    let r = planner::plan(&world, "astar", &json!({}), 1, &mut NoObserver).unwrap();
    assert!(r.feasible);
    // the first diagonal is cut off: a step north, two diagonals and a step east, 2 + 2 sqrt 2
    let length = r.length_cells.unwrap();
    assert!(
        (length - (2.0 + 2.0 * 2f64.sqrt())).abs() < 1e-9,
        "{length}"
    );
}

#[test]
fn a_blocked_start_or_a_layer_not_read_is_refused_naming_it() {
    let text = base(4, (0, 0), (3, 3), 8, 180.0);
    let mut s = Scenario::from_toml_str(
        &format!("{text}[[obstacles]]\nraster = \"maze.png\"\n"),
        "m.toml",
    )
    .unwrap();
    let e = World::try_new(s.clone()).unwrap_err().to_string();
    assert!(
        e.starts_with("raster: obstacles[0].raster: \"maze.png\" is read by the Python package"),
        "{e}"
    );
    let e = s
        .set_obstacle_cells(0, Bitmap::from_fn(4, 4, |i, j| (i, j) == (0, 0)).unwrap())
        .unwrap_err()
        .to_string();
    assert_eq!(
        e,
        "raster: start: [-3, 2] is a blocked cell of obstacles[0] (maze.png)"
    );
    let e = s
        .set_obstacle_cells(0, Bitmap::from_fn(5, 4, |_, _| false).unwrap())
        .unwrap_err()
        .to_string();
    assert_eq!(
        e,
        "raster: obstacles[0].cells: has 5 x 4 cells; the map has 4 x 4"
    );
    // the JSON definition carries the bits; TOML keeps the file
    s.set_obstacle_cells(0, Bitmap::from_fn(4, 4, |i, j| i == 2 && j < 3).unwrap())
        .unwrap();
    let back = Scenario::from_json_str(&s.to_json(), "m.json").unwrap();
    assert_eq!(back, s);
    let toml = s.to_toml();
    assert!(
        toml.contains("raster = \"maze.png\"") && !toml.contains("bits"),
        "{toml}"
    );
}

#[test]
fn removing_a_zone_keeps_the_rasters_marks() {
    let text = base(12, (0, 0), (11, 11), 16, 90.0);
    let bits = Bitmap::from_fn(12, 12, |i, j| (3..6).contains(&i) && j > 2 && j < 9).unwrap();
    let s = with_raster(&text, &bits);
    let mut world = World::new(s.clone());
    let zone = antroute_core::scenario::NoFlyZone {
        polygon: vec![[2.0, 5.0], [5.0, 5.0], [5.0, 8.0]],
        name: None,
        margin_km: None,
    };
    world.add_no_fly(zone).unwrap();
    world.remove_no_fly(0).unwrap();
    assert_eq!(world.lattice().free, World::new(s).lattice().free);
}
