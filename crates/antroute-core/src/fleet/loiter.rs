//! Loiter moves: where slowing a member to `fleet.min_speed_kmh` still brings it in before the
//! arrival window opens, it flies whole turns of the lattice's tightest circle. A turn is a
//! closed lattice cycle from a `(cell, heading)` of its route: the largest turn the lattice
//! allows after each move, every move, until back at that cell and heading. The route with its
//! turns is still a lattice route (every move one of the lattice's, every turn within the turn
//! limit), so today's checker verifies it exactly; each move of a turn is tested with the
//! lattice's own marks (on the map, clear of the no-fly zones, out of every radar area).
//!
//! Over terrain (3D members) loitering is not built: a turn would have to hold the altitude at
//! which the member reaches the place and stay clear of the ground along the circle, which the
//! flat lattice's marks do not say.

use super::Member;
use crate::error::Result;
use crate::geom::Point;
use crate::motion::Lattice;
use crate::planner::{self, Guarantee, Outcome, PlanResult};
use crate::scenario::fleet::FleetSpec;

/// A signed turn from heading `from` to `to` of the lattice, degrees in (-180, 180].
fn signed_turn(lattice: &Lattice, from: u8, to: u8) -> f64 {
    let mut t = lattice.dir_heading_deg[to as usize] - lattice.dir_heading_deg[from as usize];
    while t > 180.0 {
        t -= 360.0;
    }
    while t <= -180.0 {
        t += 360.0;
    }
    t
}

/// The moves (directions) of one turn of the tightest circle from cell `idx` heading `dir`
/// (the direction of the move that reached it): turning the largest allowed turn one way (the
/// first sense whose circle is clear, counter-clockwise then clockwise) every move until back
/// at `idx` heading `dir`. None when neither circle is clear (a move off the map, into a no-fly
/// zone or a radar area) or the lattice allows no turn.
pub fn tightest_loop(lattice: &Lattice, idx: usize, dir: u8) -> Option<Vec<u8>> {
    [1.0, -1.0]
        .into_iter()
        .find_map(|sense| loop_turning(lattice, idx, dir, sense))
}

fn loop_turning(lattice: &Lattice, idx: usize, dir: u8, sense: f64) -> Option<Vec<u8>> {
    let most = 4 * lattice.dirs.len();
    let (mut cell, mut heading) = (idx, dir);
    let mut moves = Vec::new();
    loop {
        let turn = |d: u8| sense * signed_turn(lattice, heading, d);
        let next = *lattice.turns[heading as usize]
            .iter()
            .max_by(|&&a, &&b| turn(a).total_cmp(&turn(b)))?;
        if turn(next) <= 1e-9 || lattice.allowed(cell, true) & (1 << next) == 0 {
            return None;
        }
        cell = lattice.step(cell, next);
        heading = next;
        moves.push(next);
        if cell == idx && heading == dir {
            return Some(moves);
        }
        if moves.len() >= most {
            return None;
        }
    }
}

/// The lattice direction `d` and count `m` with `(dx, dy) = m * dirs[d]`, if any.
fn as_moves(lattice: &Lattice, dx: i64, dy: i64) -> Option<(u8, i64)> {
    lattice.dirs.iter().enumerate().find_map(|(d, &(ux, uy))| {
        let (ux, uy) = (i64::from(ux), i64::from(uy));
        let m = if ux != 0 { dx / ux } else { dy / uy };
        (m > 0 && dx == m * ux && dy == m * uy).then_some((d as u8, m))
    })
}

/// Where a member loiters: after waypoint `after` of its route, at `cell` (a waypoint of it, or
/// a cell on its leg to the next), flying `turns` turns of `moves`.
#[derive(Debug, Clone, PartialEq)]
pub struct Place {
    pub after: usize,
    pub cell: [f64; 2],
    pub moves: Vec<u8>,
}

impl Place {
    /// One turn's length, cells.
    pub fn turn_cells(&self, lattice: &Lattice) -> f64 {
        self.moves
            .iter()
            .map(|&d| lattice.dir_len[d as usize])
            .sum()
    }

    /// The route's waypoints with `turns` turns flown at this place.
    pub fn route_with(
        &self,
        lattice: &Lattice,
        waypoints: &[[f64; 2]],
        turns: usize,
    ) -> Vec<Point> {
        let mut out: Vec<Point> = waypoints[..=self.after]
            .iter()
            .map(|&[x, y]| Point::new(x, y))
            .collect();
        let here = Point::new(self.cell[0], self.cell[1]);
        if out.last() != Some(&here) {
            out.push(here);
        }
        let start = lattice.index([self.cell[0] as i64, self.cell[1] as i64]);
        for _ in 0..turns {
            let mut c = start;
            for &d in &self.moves {
                c = lattice.step(c, d);
                out.push(lattice.point(c));
            }
        }
        let next = self.after + 1;
        let rest = if waypoints[next] == self.cell {
            next + 1
        } else {
            next
        };
        out.extend(waypoints[rest..].iter().map(|&[x, y]| Point::new(x, y)));
        out
    }
}

/// The first place along `waypoints` (a lattice route, cells) where a turn of the tightest
/// circle is clear: every lattice cell the route reaches after its start and before its
/// target, in order, at the heading it reaches it with. None when there is none.
pub fn first_clear_place(lattice: &Lattice, waypoints: &[[f64; 2]]) -> Option<Place> {
    let on_map = |p: [f64; 2]| {
        let (x, y) = (
            p[0] as i64 - lattice.origin[0],
            p[1] as i64 - lattice.origin[1],
        );
        x >= 0 && y >= 0 && (x as usize) < lattice.cols && (y as usize) < lattice.rows
    };
    let last = waypoints.len().checked_sub(1)?;
    for k in 0..last {
        let (a, b) = (waypoints[k], waypoints[k + 1]);
        if !on_map(a) || !on_map(b) {
            continue;
        }
        let (dx, dy) = ((b[0] - a[0]) as i64, (b[1] - a[1]) as i64);
        let Some((dir, m)) = as_moves(lattice, dx, dy) else {
            continue;
        };
        let (ux, uy) = lattice.dirs[dir as usize];
        for j in 1..=m {
            if k + 1 == last && j == m {
                break; // the target
            }
            let cell = [
                a[0] + (j * i64::from(ux)) as f64,
                a[1] + (j * i64::from(uy)) as f64,
            ];
            let idx = lattice.index([cell[0] as i64, cell[1] as i64]);
            if let Some(moves) = tightest_loop(lattice, idx, dir) {
                return Some(Place {
                    after: k,
                    cell,
                    moves,
                });
            }
        }
    }
    None
}

/// Rounds of loitering at most: a member whose turns make it the last to arrive may leave
/// others early again.
const ROUNDS: usize = 4;

/// Where and how much each member loiters: its whole turns (0: none) and the cell of the place.
pub type Loitered = Vec<(usize, Option<[f64; 2]>)>;

/// Gives every member that arrives before the window opens even at `min_speed_kmh` (the window
/// closing `window` s after the last arrival at full speed) as many whole turns of the tightest
/// circle as bring it in at `min_speed_kmh`, at the first clear place of its route; its result
/// measured again by today's checkers. Warns (into `warnings`) for a member over terrain, and
/// for a member with no clear place.
pub(super) fn loiter_early(
    members: &[Member],
    results: &mut [PlanResult],
    spec: &FleetSpec,
    window: f64,
    guarantee: Guarantee,
    warnings: &mut Vec<String>,
) -> Result<Loitered> {
    let mut loitered: Loitered = vec![(0, None); members.len()];
    let mut refused = vec![false; members.len()];
    for _ in 0..ROUNDS {
        let full = |m: &Member| m.world.scenario().uav.speed_kmh;
        let least = |m: &Member| spec.min_speed_kmh.unwrap_or(full(m)).min(full(m));
        let length = |r: &PlanResult| r.length_km.unwrap_or(0.0);
        let last = members
            .iter()
            .zip(results.iter())
            .map(|(m, r)| m.departure_s + length(r) * 3600.0 / full(m))
            .fold(f64::NEG_INFINITY, f64::max);
        let first = last - window;
        let mut any = false;
        for (i, m) in members.iter().enumerate() {
            let r = &results[i];
            let latest = m.departure_s + length(r) * 3600.0 / least(m);
            if latest >= first - 1e-9 || refused[i] {
                continue;
            }
            if r.altitudes_m.is_some() {
                refused[i] = true;
                warnings.push(format!(
                    "member `{}` arrives {:.1} s before the arrival window even at \
                     fleet.min_speed_kmh, and loitering over terrain is not built (a turn would \
                     have to hold its altitude clear of the ground): it does not loiter",
                    m.name,
                    first - latest
                ));
                continue;
            }
            let lattice = m.world.lattice();
            let Some(place) = first_clear_place(lattice, &r.waypoints) else {
                refused[i] = true;
                warnings.push(format!(
                    "member `{}` arrives {:.1} s before the arrival window even at \
                     fleet.min_speed_kmh, and no place of its route has room for a turn of its \
                     tightest circle clear of the map's edges, the no-fly zones and the radar \
                     areas: it does not loiter",
                    m.name,
                    first - latest
                ));
                continue;
            };
            let need_km = (first - m.departure_s) * least(m) / 3600.0 - length(r);
            let turn_km = place.turn_cells(lattice) * r.cell_km;
            let mut turns = ((need_km / turn_km) - 1e-9).ceil().max(1.0) as usize;
            let remeasured = loop {
                let route = place.route_with(lattice, &r.waypoints, turns);
                let outcome = Outcome::of_route(Some(route), r.parameters.clone(), r.termination);
                let mut new = planner::measured(
                    &m.world,
                    &r.planner,
                    guarantee,
                    r.seed,
                    outcome,
                    r.elapsed_ms,
                )?;
                keep_planner_figures(&mut new, r);
                if m.departure_s + length(&new) * 3600.0 / least(m) >= first - 1e-9 {
                    break new;
                }
                turns += 1;
            };
            results[i] = remeasured;
            let (had, _) = loitered[i];
            loitered[i] = (had + turns, Some(place.cell));
            any = true;
        }
        if !any {
            break;
        }
    }
    Ok(loitered)
}

/// Carries the planner's own figures (its colony's, its time) over to the result remeasured
/// with the turns: they are of the same run.
fn keep_planner_figures(new: &mut PlanResult, old: &PlanResult) {
    new.path_source = old.path_source;
    new.colony_length_cells = old.colony_length_cells;
    new.refined_length_cells = old.refined_length_cells;
    new.restarts = old.restarts;
    new.steps_total = old.steps_total;
    new.steps_first_iteration = old.steps_first_iteration;
    new.iterations = old.iterations;
    new.ants = old.ants;
    new.threads = old.threads;
    new.per_iteration_every = old.per_iteration_every;
    new.per_iteration = old.per_iteration.clone();
    new.pheromone_max = old.pheromone_max;
    new.warnings = old.warnings.clone();
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Scenario, World};

    fn world(headings: usize, turn_limit_deg: f64, rows: usize) -> World {
        let text = format!(
            "name = \"open\"\nstart = [-8, 0]\ntarget = [8, 0]\n[map]\ncells = [24, {rows}]\n\
             cell_km = 1.0\n[uav]\nheadings = {headings}\nturn_limit_deg = {turn_limit_deg}\n"
        );
        World::new(Scenario::from_toml_str(&text, "open.toml").unwrap())
    }

    #[test]
    fn the_tightest_circle_of_eight_headings_is_the_octagon_back_at_its_cell_and_heading() {
        let w = world(8, 45.0, 24);
        let lattice = w.lattice();
        let east = lattice.dirs.iter().position(|&d| d == (1, 0)).unwrap() as u8;
        let idx = lattice.index([0, 0]);
        let moves = tightest_loop(lattice, idx, east).unwrap();
        assert_eq!(moves.len(), 8);
        assert_eq!(*moves.last().unwrap(), east);
        let end = moves.iter().fold(idx, |c, &d| lattice.step(c, d));
        assert_eq!(end, idx);
        let place = first_clear_place(lattice, &[[-8.0, 0.0], [8.0, 0.0]]).unwrap();
        assert_eq!((place.after, place.cell), (0, [-7.0, 0.0]));
        assert!((place.turn_cells(lattice) - (4.0 + 4.0 * 2f64.sqrt())).abs() < 1e-12);
        // two turns there: the route's start, the place, 16 moves back to it, then on
        let route = place.route_with(lattice, &[[-8.0, 0.0], [8.0, 0.0]], 2);
        assert_eq!(route.len(), 2 + 16 + 1);
        assert_eq!(route[1], Point::new(-7.0, 0.0));
        assert_eq!(route[9], Point::new(-7.0, 0.0));
        assert_eq!(route[17], Point::new(-7.0, 0.0));
        assert_eq!(route[18], Point::new(8.0, 0.0));
    }

    #[test]
    fn a_route_whose_every_circle_leaves_the_map_has_no_clear_place() {
        // three rows: the octagon rises and falls three cells from the middle row
        let narrow = world(8, 45.0, 3);
        let lattice = narrow.lattice();
        assert_eq!(first_clear_place(lattice, &[[-8.0, 0.0], [8.0, 0.0]]), None);
    }
}
