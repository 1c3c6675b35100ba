//! Tests of the lattice: its turns and first moves, the marks of zones and radars against testing
//! every move exactly, and reachability.

use super::{Lattice, move_tests};
use crate::geom::{self, Point};
use crate::scenario::Scenario;
use crate::threat::ThreatField;

fn scenario(extra: &str) -> Scenario {
    let text = format!(
        "start = [0, 0]\ntarget = [9, 9]\n[map]\ncells = [10, 10]\ncell_km = 3.0\norigin = [0, 0]\n{extra}"
    );
    Scenario::from_toml_str(&text, "t.toml").unwrap()
}

fn lattice(s: &Scenario) -> Lattice {
    Lattice::new(s, &ThreatField::new(s))
}

#[test]
fn sixteen_headings_with_thirty_degrees_turn_one_step_either_way() {
    let l = lattice(&scenario(""));
    for (k, t) in l.turns.iter().enumerate() {
        let k = k as u8;
        let mut expected = vec![(k + 15) % 16, k, (k + 1) % 16];
        expected.sort();
        assert_eq!(t, &expected);
    }
    assert!((l.dir_heading_deg[1] - 26.565_051).abs() < 1e-6);
}

#[test]
fn wider_limit_allows_more_turns() {
    let l = lattice(&scenario("[uav]\nturn_limit_deg = 45\n"));
    assert_eq!(l.turns[0], vec![0, 1, 2, 14, 15]);
    let l8 = lattice(&scenario("[uav]\nheadings = 8\nturn_limit_deg = 45\n"));
    assert_eq!(l8.turns[0], vec![0, 1, 7]);
}

#[test]
fn start_heading_range_restricts_first_move() {
    let l = lattice(&scenario("[uav]\nstart_heading_range_deg = [0, 90]\n"));
    assert_eq!(l.start_dirs, vec![0, 1, 2, 3, 4]);
    let l = lattice(&scenario("[uav]\nstart_heading_deg = 45\n"));
    assert_eq!(l.start_dirs, vec![1, 2, 3]);
    let l = lattice(&scenario("[uav]\nstart_heading_range_deg = [350, 10]\n"));
    assert_eq!(l.start_dirs, vec![0]);
}

#[test]
fn moves_off_the_map_are_not_allowed() {
    let l = lattice(&scenario(""));
    let corner = l.index([0, 0]);
    let mask = l.allowed(corner, true);
    assert_eq!(
        mask, 0b11111,
        "only the five directions from east to north stay on the map"
    );
}

#[test]
fn swept_segment_through_a_radar_is_blocked_even_when_both_cells_are_outside() {
    // radar at (5, 4.5) radius 0.6: cells (4, 4) and (6, 5) are both outside, the move (2, 1) between them crosses it
    let s = scenario("[[radar]]\ncenter = [5, 4.5]\nradius = 0.6\n");
    let l = lattice(&s);
    let from = l.index([4, 4]);
    assert_eq!(l.free[from] & (1 << 1), 1 << 1);
    assert_eq!(l.radar_free[from] & (1 << 1), 0);
    assert_eq!(l.allowed(from, false) & (1 << 1), 1 << 1);
    assert_eq!(l.allowed(from, true) & (1 << 1), 0);
}

#[test]
fn no_fly_zone_blocks_moves_that_touch_it() {
    let s = scenario("[[no_fly]]\npolygon = [[4.5, 3], [5.5, 3], [5.5, 8], [4.5, 8]]\n");
    let l = lattice(&s);
    let from = l.index([4, 5]);
    assert_eq!(l.free[from] & 1, 0, "east from (4, 5) crosses the zone");
    assert_eq!(l.free[from] & (1 << 8), 1 << 8, "west is clear");
}

#[test]
fn indexed_zone_moves_match_testing_every_move_against_the_whole_polygon() {
    use rand::{RngExt, SeedableRng};
    let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(7);
    for case in 0..60 {
        // vertices on whole, half and arbitrary coordinates, some off the map, edges long
        // and short, polygons convex, star-shaped and self-crossing
        let n = 3 + case % 40;
        let coord = |rng: &mut rand_pcg::Pcg64Mcg| {
            let v = rng.random::<f64>() * 30.0 - 8.0;
            match rng.random::<u32>() % 3 {
                0 => v.round(),
                1 => (v * 2.0).round() / 2.0,
                _ => v,
            }
        };
        let (cx, cy, r) = (
            coord(&mut rng),
            coord(&mut rng),
            1.0 + coord(&mut rng).abs(),
        );
        let polygon: Vec<String> = (0..n)
            .map(|k| {
                if case % 3 == 0 {
                    format!("[{}, {}]", coord(&mut rng), coord(&mut rng))
                } else {
                    let a = std::f64::consts::TAU * k as f64 / n as f64;
                    let rr = if case % 3 == 1 {
                        r
                    } else {
                        r * (0.3 + rng.random::<f64>())
                    };
                    format!("[{}, {}]", cx + rr * a.cos(), cy + rr * a.sin())
                }
            })
            .collect();
        let headings = if case % 2 == 0 { 16 } else { 8 };
        let text = format!(
            "start = [-1, -1]\ntarget = [-1, 0]\n[map]\ncells = [{}, {}]\ncell_km = 3.0\norigin = [-1, -1]\n\
             [uav]\nheadings = {headings}\nturn_limit_deg = 45\n[[no_fly]]\npolygon = [{}]\n",
            12 + case % 9,
            15 + case % 5,
            polygon.join(", ")
        );
        let Ok(s) = Scenario::from_toml_str(&text, "zone.toml") else {
            continue; // the start or target fell in the zone
        };
        let l = lattice(&s);
        let poly = s.no_fly[0].points();
        let mut tests = 0u64;
        for idx in 0..l.cell_count() {
            let a = l.point(idx);
            for (k, &(dx, dy)) in l.dirs.iter().enumerate() {
                let [x, y] = l.cell(idx);
                let b = Point::new(a.x + f64::from(dx), a.y + f64::from(dy));
                let on_map = s.map.contains_point(b);
                let clear = on_map && !geom::segment_touches_polygon(a, b, &poly);
                assert_eq!(
                    l.free[idx] & (1 << k) != 0,
                    clear,
                    "case {case}: move {k} from ({x}, {y})"
                );
                tests += 1;
            }
        }
        assert!(move_tests(&s, l.dirs.len()) > 0 && tests > 0);
    }
}

#[test]
fn radar_moves_decided_without_testing_match_testing_every_move() {
    use rand::{RngExt, SeedableRng};
    let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(3);
    let radars: String = (0..40)
        .map(|k| {
            let radius = [0.3, 1.0, 2.5, 3.0, 4.7, 9.0, 0.5][k % 7];
            format!(
                "[[radar]]\ncenter = [{}, {}]\nradius = {radius}\n",
                (rng.random::<f64>() * 48.0 + 16.0).round() / 2.0,
                rng.random::<f64>() * 24.0 + 8.0
            )
        })
        .chain(["[[radar]]\ncenter = [20, 68]\nradius = 30\n".to_string()])
        .collect();
    let text = format!(
        "start = [0, 0]\ntarget = [39, 0]\n[map]\ncells = [40, 40]\ncell_km = 3.0\norigin = [0, 0]\n{radars}"
    );
    let s = Scenario::from_toml_str(&text, "radars.toml").unwrap();
    let threats = ThreatField::new(&s);
    let l = Lattice::new(&s, &threats);
    for idx in 0..l.cell_count() {
        let a = l.point(idx);
        for (k, &(dx, dy)) in l.dirs.iter().enumerate() {
            let b = Point::new(a.x + f64::from(dx), a.y + f64::from(dy));
            let clear = s.map.contains_point(b) && threats.segment_enters(a, b).is_none();
            assert_eq!(
                l.radar_free[idx] & (1 << k) != 0,
                clear,
                "move {k} from {a:?}"
            );
        }
    }
}

#[test]
fn enclosed_target_is_unreachable() {
    let ring: String = (0..12)
        .map(|k| {
            let a = f64::from(k) * std::f64::consts::TAU / 12.0;
            format!(
                "[[radar]]\ncenter = [{}, {}]\nradius = 1.2\n",
                9.0 + 3.0 * a.cos(),
                9.0 + 3.0 * a.sin()
            )
        })
        .collect();
    let s = scenario(&ring);
    let l = lattice(&s);
    assert!(!l.reachable(l.index(s.start), l.index(s.target), true));
    assert!(l.reachable(l.index(s.start), l.index(s.target), false));
    let live = l.live_states(l.index(s.target), true);
    let start = l.index(s.start);
    assert!(l.start_dirs.iter().all(|&k| {
        let next = l.step(start, k);
        l.allowed(start, true) & (1 << k) == 0 || !live[next * 16 + k as usize]
    }));
}

#[test]
fn states_facing_a_wall_too_closely_are_dead() {
    // heading east one cell from the east edge, with at most one 22-27 deg turn per move,
    // the UAV cannot turn back to a target behind it; heading west it can
    let s = scenario("");
    let l = lattice(&s);
    let live = l.live_states(l.index([0, 5]), true);
    let near_edge = l.index([8, 5]);
    assert!(
        !live[near_edge * 16],
        "east-bound at x = 8 hits the edge at x = 9"
    );
    assert!(live[near_edge * 16 + 8], "west-bound is fine");
    // the forward check agrees: from a live state the target is reachable
    assert!(l.reachable(l.index([8, 5]), l.index([0, 5]), true));
}
