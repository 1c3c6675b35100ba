//! The flyable trajectory of a route: class-restricted tangent path or fillets, to_trajectory.

use super::index::*;
use super::sampling::*;
use super::tangent::*;
use super::*;

/// True if a piece stays on the map, out of every radar area and off every no-fly zone (exactly;
/// touching a radar circle is allowed, touching a zone is not).
pub(super) fn piece_clear(world: &World, piece: &Piece) -> bool {
    let map = &world.scenario.map;
    let mut pts = Vec::new();
    piece.sample(&mut pts);
    pts.push(piece.end());
    if !pts.iter().all(|p| map.contains_point(*p)) {
        return false;
    }
    let radars_ok = world.threats.radars.iter().all(|r| match *piece {
        Piece::Line(a, b) => {
            !clearance::enters_circle(a, b, r.center, r.radius, clearance::TANGENT)
        }
        Piece::Arc { .. } => !arc_enters_circle(piece, r.center, r.radius),
    });
    radars_ok
        && !world.zones.iter().any(|z| match *piece {
            Piece::Line(a, b) => clearance::touches_zone(a, b, z),
            Piece::Arc { .. } => arc_touches_polygon(piece, z),
        })
}

pub(super) fn to_trajectory(
    pieces: &[Piece],
    source: &str,
    kept: Vec<usize>,
    world: &World,
) -> Trajectory {
    // within SAMPLE_CELLS, arcs get about 1 / (8 R) cells of deviation (see `polyline`)
    let pts: Vec<Point> = polyline(world, pieces, f64::INFINITY, SAMPLE_CELLS, usize::MAX)
        .map(|f| {
            f.iter()
                .map(|p| Point::new(p.point[0], p.point[1]))
                .collect()
        })
        .unwrap_or_default();
    let clear = pieces.iter().all(|p| piece_clear(world, p)) && pts.len() >= 2 && {
        let legs = Legs::new(world);
        pts.windows(2).all(|w| legs.clear(w[0], w[1]))
    };
    let arcs = pieces
        .iter()
        .filter_map(|p| match *p {
            Piece::Arc {
                center,
                radius,
                from,
                to,
            } => Some(ArcSpec {
                center: [center.x, center.y],
                radius,
                start_angle_deg: from.to_degrees(),
                end_angle_deg: to.to_degrees(),
            }),
            Piece::Line(..) => None,
        })
        .collect();
    Trajectory {
        source: source.to_string(),
        points: pts.iter().map(|p| [p.x, p.y]).collect(),
        arcs,
        length_km: pieces.iter().map(Piece::length).sum::<f64>() * world.scenario.map.cell_km,
        kept_vertices: kept,
        clear,
        pieces: pieces.to_vec(),
    }
}

/// Circular fillets of radius `r` at the route's heading changes; consecutive turns too close for
/// separate fillets are merged into one at the crossing of the outer segments' lines.
pub(super) fn fillets(route: &[Point], r: f64, world: &World) -> (Vec<Piece>, Vec<usize>) {
    // drop collinear vertices
    let mut v: Vec<(Point, usize)> = vec![(route[0], 0)];
    for i in 1..route.len() - 1 {
        let (a, b, c) = (v.last().unwrap().0, route[i], route[i + 1]);
        let cross = (b.x - a.x) * (c.y - b.y) - (b.y - a.y) * (c.x - b.x);
        if cross.abs() > 1e-12 {
            v.push((b, i));
        }
    }
    v.push((route[route.len() - 1], route.len() - 1));
    let heading = |a: Point, b: Point| (b.y - a.y).atan2(b.x - a.x);
    let mut pieces = Vec::new();
    let mut kept = Vec::new();
    let mut cursor = v[0].0;
    let mut i = 1;
    while i < v.len() - 1 {
        // grow a group of same-direction turns while their fillets would overlap
        let mut j = i;
        let fillet_at = |i: usize, j: usize| -> Option<(Point, f64, f64, f64, Point, Point)> {
            let (p0, p1) = (v[i - 1].0, v[i].0);
            let (q0, q1) = (v[j].0, v[j + 1].0);
            let (h0, h1) = (heading(p0, p1), heading(q0, q1));
            let turn = (h1 - h0 + PI).rem_euclid(TAU) - PI;
            if turn.abs() < 1e-12 || turn.abs() >= PI - 1e-9 {
                return None;
            }
            // the corner: crossing of the incoming and outgoing lines
            let (d0, d1) = ((h0.cos(), h0.sin()), (h1.cos(), h1.sin()));
            let den = d0.0 * d1.1 - d0.1 * d1.0;
            let t = ((q0.x - p0.x) * d1.1 - (q0.y - p0.y) * d1.0) / den;
            let corner = Point::new(p0.x + t * d0.0, p0.y + t * d0.1);
            let tangent = r * (turn.abs() / 2.0).tan();
            let entry = Point::new(corner.x - tangent * d0.0, corner.y - tangent * d0.1);
            let exit = Point::new(corner.x + tangent * d1.0, corner.y + tangent * d1.1);
            let side = turn.signum();
            let center = Point::new(entry.x - side * r * d0.1, entry.y + side * r * d0.0);
            let from = (entry.y - center.y).atan2(entry.x - center.x);
            Some((center, from, from + turn, turn, entry, exit))
        };
        let fits = |i: usize, j: usize, entry: Point, exit: Point| {
            // the entry lies on the incoming segment after the cursor, the exit on the outgoing one
            let on = |a: Point, b: Point, p: Point| {
                let (dx, dy) = (b.x - a.x, b.y - a.y);
                let t = ((p.x - a.x) * dx + (p.y - a.y) * dy) / (dx * dx + dy * dy);
                (-1e-9..=1.0 + 1e-9).contains(&t)
            };
            on(cursor, v[i].0, entry) && on(v[j].0, v[j + 1].0, exit)
        };
        let mut chosen = None;
        loop {
            if let Some(f) = fillet_at(i, j)
                && fits(i, j, f.4, f.5)
            {
                chosen = Some(f);
                break;
            }
            if j + 1 >= v.len() - 1 {
                break;
            }
            j += 1;
        }
        match chosen {
            Some((center, from, to, _, entry, exit)) => {
                let arc = Piece::Arc {
                    center,
                    radius: r,
                    from,
                    to,
                };
                let safe =
                    piece_clear(world, &Piece::Line(cursor, entry)) && piece_clear(world, &arc);
                if safe {
                    pieces.push(Piece::Line(cursor, entry));
                    pieces.push(arc);
                    cursor = exit;
                    i = j + 1;
                    continue;
                }
                kept.push(v[i].1);
            }
            None => kept.push(v[i].1),
        }
        pieces.push(Piece::Line(cursor, v[i].0));
        cursor = v[i].0;
        i += 1;
    }
    pieces.push(Piece::Line(cursor, v[v.len() - 1].0));
    (pieces, kept)
}

/// The flyable trajectory of a lattice route (cell units, start to target). When the tangent
/// graph would exceed its limits, the fillets of the route (see `try_trajectory`).
pub fn trajectory(world: &World, route: &[Point]) -> Trajectory {
    if route.len() < 2 {
        return to_trajectory(&[], "fillet", Vec::new(), world);
    }
    try_trajectory(world, route, None).unwrap_or_else(|_| {
        let r_min = world.scenario.uav.r_min_km() / world.scenario.map.cell_km;
        let (pieces, kept) = fillets(route, r_min, world);
        to_trajectory(&pieces, "fillet", kept, world)
    })
}

/// `trajectory`, or `Error::Limit` naming the trajectory's tangent graph when it would exceed its
/// limits or the budget (time limit, stop flag) is spent while it is built or searched.
pub fn try_trajectory(
    world: &World,
    route: &[Point],
    budget: Option<&Budget>,
) -> Result<Trajectory> {
    if route.len() < 2 {
        return Err(Error::parameter(
            "waypoints",
            format!("a route needs at least 2 waypoints, got {}", route.len()),
        ));
    }
    let s = &world.scenario;
    let r_min = s.uav.r_min_km() / s.map.cell_km;
    // the sides of every radar and zone (a zone by a ray from its centroid) the route passes
    let mut rays = radar_circles(world, 0.0);
    rays.extend(world.zones.iter().map(|z| Circle {
        center: Point::new(
            z.iter().map(|p| p.x).sum::<f64>() / z.len() as f64,
            z.iter().map(|p| p.y).sum::<f64>() / z.len() as f64,
        ),
        radius: 0.0,
    }));
    let word = signature(route, &rays);
    let flyable = obstacles(world, r_min);
    let limits = Limits {
        source: &s.name,
        budget,
    };
    if let Some((pieces, _)) = try_shortest_path_in_class(
        s.start_point(),
        s.target_point(),
        &flyable,
        &rays,
        &word,
        &limits,
    )? {
        let t = to_trajectory(&pieces, "tangent", Vec::new(), world);
        let starts_right = match pieces.first() {
            Some(Piece::Line(a, b)) => s
                .uav
                .start_heading_allowed(geom::heading_deg(b.x - a.x, b.y - a.y)),
            _ => false,
        };
        if t.clear && starts_right && t.arcs.iter().all(|a| a.radius >= r_min - 1e-9) {
            return Ok(t);
        }
    }
    let (pieces, kept) = fillets(route, r_min, world);
    Ok(to_trajectory(&pieces, "fillet", kept, world))
}
