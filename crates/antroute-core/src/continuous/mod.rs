//! Continuous routes past the lattice: the exact shortest path that keeps out of a set of circles
//! (a tangent graph: tangent segments between circles and arcs along them, searched with A*), and
//! the flyable trajectory of a lattice route (that path over circles inflated to at least R_min,
//! when it stays in the route's homotopy class, otherwise circular fillets at the route's
//! vertices). A trajectory is flown as a polyline whose legs stay outside its arcs (`polyline`):
//! a leg inside an arc along a radar circle would cut into the radar area.

use crate::clearance;
use crate::error::{Error, Result};
use crate::executor::{Budget, Termination};
use crate::geom::{self, Point};
use crate::search::astar;
use crate::world::World;
use serde::Serialize;
use std::cell::RefCell;
use std::f64::consts::{FRAC_PI_4, PI, TAU};

mod index;
mod sampling;
mod tangent;
mod trajectory;

pub use sampling::{MAX_FLIGHT_POINTS, SAMPLE_CELLS};
pub use tangent::{
    Limits, MAX_CLASS_STATES, MAX_GRAPH_NODES, MAX_TANGENT_TESTS, shortest_path,
    shortest_path_in_class, shortest_path_in_class_reference, shortest_path_reference, signature,
    tangent_tests, try_shortest_path, try_shortest_path_in_class,
};
pub use trajectory::{trajectory, try_trajectory};

/// A circle to keep out of, in cell units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Circle {
    pub center: Point,
    pub radius: f64,
}

/// One piece of a continuous path.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Piece {
    Line(Point, Point),
    /// An arc of `radius` round `center` from angle `from` to `to` (radians), counter-clockwise
    /// when `to > from`.
    Arc {
        center: Point,
        radius: f64,
        from: f64,
        to: f64,
    },
}

impl Piece {
    pub fn length(&self) -> f64 {
        match *self {
            Piece::Line(a, b) => a.dist(b),
            Piece::Arc {
                radius, from, to, ..
            } => radius * (to - from).abs(),
        }
    }

    /// Points along the piece, at most `SAMPLE_CELLS` apart, its start included, its end not.
    fn sample(&self, out: &mut Vec<Point>) {
        let n = (self.length() / SAMPLE_CELLS).ceil().max(1.0) as usize;
        for i in 0..n {
            let t = i as f64 / n as f64;
            out.push(self.at(t));
        }
    }

    fn at(&self, t: f64) -> Point {
        match *self {
            Piece::Line(a, b) => Point::new(a.x + t * (b.x - a.x), a.y + t * (b.y - a.y)),
            Piece::Arc {
                center,
                radius,
                from,
                to,
            } => {
                let a = from + t * (to - from);
                Point::new(center.x + radius * a.cos(), center.y + radius * a.sin())
            }
        }
    }

    /// For an arc: its centre, radius, and whether the direction from the centre to a point lies
    /// within the arc's angular span (with `slack` radians).
    fn arc_span(&self) -> Option<(Point, f64, impl Fn(Point, f64) -> bool)> {
        let Piece::Arc {
            center,
            radius,
            from,
            to,
        } = *self
        else {
            return None;
        };
        let (lo, hi) = if to >= from { (from, to) } else { (to, from) };
        let covers = move |p: Point, slack: f64| {
            ((p.y - center.y).atan2(p.x - center.x) - lo).rem_euclid(TAU) <= hi - lo + slack
        };
        Some((center, radius, covers))
    }

    fn end(&self) -> Point {
        match *self {
            Piece::Line(_, b) => b,
            Piece::Arc { .. } => self.at(1.0),
        }
    }
}

fn on_circle(c: &Circle, angle: f64) -> Point {
    Point::new(
        c.center.x + c.radius * angle.cos(),
        c.center.y + c.radius * angle.sin(),
    )
}

/// What a continuous path must keep out of: circles (touching allowed), polygons (touching
/// forbidden) and, as extra corner nodes, points just outside the polygons' convex vertices.
#[derive(Debug, Clone, Default)]
pub struct Obstacles {
    pub circles: Vec<Circle>,
    pub zones: Vec<Vec<Point>>,
    pub corners: Vec<Point>,
}
/// Points just outside the convex vertices of each zone (on the outward bisector, `offset` cells
/// away), and for `inflate > 0` circles of that radius whose edge passes there, centred inside
/// the corner: a path may round a corner point (no turn limit) or a corner circle (turns of
/// radius `inflate`).
fn zone_corners(zones: &[Vec<Point>], offset: f64, inflate: f64) -> (Vec<Point>, Vec<Circle>) {
    let mut points = Vec::new();
    let mut circles = Vec::new();
    for z in zones {
        let n = z.len();
        let area2: f64 = (0..n)
            .map(|i| z[i].x * z[(i + 1) % n].y - z[(i + 1) % n].x * z[i].y)
            .sum();
        for i in 0..n {
            let (a, v, b) = (z[(i + n - 1) % n], z[i], z[(i + 1) % n]);
            let cross = (v.x - a.x) * (b.y - v.y) - (v.y - a.y) * (b.x - v.x);
            if cross * area2 <= 0.0 {
                continue; // a reflex vertex: no shortest path bends there
            }
            let (u1, u2) = ((v.x - a.x, v.y - a.y), (v.x - b.x, v.y - b.y));
            let (l1, l2) = (u1.0.hypot(u1.1), u2.0.hypot(u2.1));
            let (bx, by) = (u1.0 / l1 + u2.0 / l2, u1.1 / l1 + u2.1 / l2);
            let lb = bx.hypot(by);
            if lb == 0.0 {
                continue;
            }
            let (bx, by) = (bx / lb, by / lb);
            points.push(Point::new(v.x + offset * bx, v.y + offset * by));
            if inflate > 0.0 {
                // inside the corner, its edge `offset` outside the vertex: going round this disk
                // rounds the corner with turns of radius `inflate`
                circles.push(Circle {
                    center: Point::new(
                        v.x + (offset - inflate) * bx,
                        v.y + (offset - inflate) * by,
                    ),
                    radius: inflate,
                });
            }
        }
    }
    (points, circles)
}

/// The obstacles of a world: its radar circles (inflated to at least `min_radius`) and zones;
/// zone corners as points without a turn limit (`min_radius = 0`), as corner circles otherwise.
pub fn obstacles(world: &World, min_radius: f64) -> Obstacles {
    const CORNER_OFFSET: f64 = 1e-6;
    let (corners, corner_circles) = zone_corners(&world.zones, CORNER_OFFSET, min_radius);
    let mut circles = radar_circles(world, min_radius);
    circles.extend(corner_circles);
    Obstacles {
        circles,
        zones: world.zones.clone(),
        corners: if min_radius > 0.0 {
            Vec::new()
        } else {
            corners
        },
    }
}

/// A fillet of a flyable trajectory: an arc of `radius` round `center`, degrees.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ArcSpec {
    pub center: [f64; 2],
    pub radius: f64,
    pub start_angle_deg: f64,
    pub end_angle_deg: f64,
}

/// A flyable trajectory: straight segments joined by arcs of at least R_min.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Trajectory {
    /// `tangent` (the shortest flyable path in the route's homotopy class) or `fillet`.
    pub source: String,
    /// Sampled points, cell units, at most 0.1 cell apart: on the straight segments, and round
    /// each arc on the outside (the legs between them are tangent to the arc or just outside it),
    /// so that the polyline through them keeps out of what the arcs keep out of.
    pub points: Vec<[f64; 2]>,
    pub arcs: Vec<ArcSpec>,
    pub length_km: f64,
    /// Route vertices left as corners because a fillet there would enter a radar area or zone.
    pub kept_vertices: Vec<usize>,
    /// True if the trajectory and the polyline through its points keep out of every radar area
    /// and no-fly zone and stay on the map.
    pub clear: bool,
    /// The straight segments and arcs themselves.
    #[serde(skip)]
    pub pieces: Vec<Piece>,
}

/// One waypoint of a trajectory flown as straight legs.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FlightPoint {
    /// Cell units.
    pub point: [f64; 2],
    /// The radius of the arc this waypoint rounds, cells; None on a straight segment.
    pub turn_radius: Option<f64>,
}

/// The radar circles of a world, optionally inflated to at least `min_radius`.
pub fn radar_circles(world: &World, min_radius: f64) -> Vec<Circle> {
    world
        .threats
        .radars
        .iter()
        .map(|r| Circle {
            center: r.center,
            radius: r.radius.max(min_radius),
        })
        .collect()
}

/// The continuous lower bound: the shortest path keeping out of the radar circles and zones,
/// with no turn limit, cells.
/// None too when the tangent graph would exceed its limits (see `try_bound_length`).
pub fn bound_length(world: &World) -> Option<f64> {
    try_bound_length(world, None).ok().flatten()
}

/// `bound_length`, or `Error::Limit` naming the trajectory's tangent graph when it would exceed
/// its limits or the budget (time limit, stop flag) is spent while it is built or searched.
pub fn try_bound_length(world: &World, budget: Option<&Budget>) -> Result<Option<f64>> {
    let s = &world.scenario;
    let limits = Limits {
        source: &s.name,
        budget,
    };
    let path = try_shortest_path(
        s.start_point(),
        s.target_point(),
        &obstacles(world, 0.0),
        &limits,
    )?;
    Ok(path.map(|(_, l)| l))
}
