//! Sampling a trajectory into points and flown waypoints, and the leg checks of the flown polyline.

use super::index::*;
use super::*;

/// Largest spacing of the sampled trajectory points, cells.
pub const SAMPLE_CELLS: f64 = 0.1;
/// How far outside an arc's circle its polyline's legs are moved (cells, relative to the radius)
/// when rounding put a leg tangent to a radar circle inside it.
pub(super) const OUTSIDE: f64 = 1e-9;
/// Rounds of refining an arc whose polyline legs are not clear.
pub(super) const REFINE_ROUNDS: usize = 12;
/// Most waypoints a flown polyline may have.
pub const MAX_FLIGHT_POINTS: usize = 100_000;

/// Decides whether a leg of a flown polyline is on the map, out of every radar area and off every
/// no-fly zone, as the route checker decides it (no slack), through an index of the radars and
/// zones.
pub(super) struct Legs<'a> {
    world: &'a World,
    obstacles: Obstacles,
    index: Index,
}

impl<'a> Legs<'a> {
    pub(super) fn new(world: &'a World) -> Legs<'a> {
        let obstacles = Obstacles {
            circles: radar_circles(world, 0.0),
            zones: world.zones.clone(),
            corners: Vec::new(),
        };
        let index = Index::new(&obstacles, clearance::EXACT);
        Legs {
            world,
            obstacles,
            index,
        }
    }

    /// `leg_clear`, reading only the radars and zones near the leg.
    pub(super) fn clear(&self, a: Point, b: Point) -> bool {
        clearance::on_map(&self.world.scenario.map, a, b)
            && self.index.segment_clear(a, b, &self.obstacles)
    }
}

/// True if a leg of a flown polyline is on the map, out of every radar area and off every no-fly
/// zone, decided as the route checker decides it (no slack), testing every radar and zone.
#[cfg(test)]
pub(super) fn leg_clear(world: &World, a: Point, b: Point) -> bool {
    world.segment_clear(a, b)
}

/// The pieces as a polyline: the start, for each arc the vertices of a polygon circumscribed about
/// it (each leg tangent to the arc at the middle of its share, eq. s = R (sec(theta/2) - 1) for the
/// farthest a vertex lies outside), the end. Arcs get shares whose vertices lie at most
/// `max_deviation` outside the arc and whose legs turn by less than the UAV's turn limit, then
/// every leg longer than `max_leg` is split evenly. An arc whose legs are not clear (see
/// `leg_clear`) is refined: its legs moved `OUTSIDE` out, then its shares halved. Returns the points with the
/// radius of the arc each rounds; `Error::Limit` beyond `limit` points.
pub(super) fn polyline(
    world: &World,
    pieces: &[Piece],
    max_deviation: f64,
    max_leg: f64,
    limit: usize,
) -> Result<Vec<FlightPoint>> {
    struct ArcShare {
        piece: usize,
        shares: usize,
        outside: f64,
    }
    // consecutive legs round an arc turn by twice the half share: keep that within the turn limit
    let by_turn = (0.99 * world.scenario.uav.turn_limit_deg.to_radians() / 2.0).min(FRAC_PI_4);
    let share_angle = |r: f64| {
        let by_deviation = if max_deviation.is_finite() {
            (r / (r + max_deviation)).acos()
        } else {
            FRAC_PI_4
        };
        let by_leg = if max_leg.is_finite() {
            (max_leg / (2.0 * r)).atan()
        } else {
            FRAC_PI_4
        };
        by_deviation.min(by_leg).min(by_turn)
    };
    let mut arcs: Vec<ArcShare> = Vec::new();
    let mut wanted = 2.0;
    for (k, p) in pieces.iter().enumerate() {
        if let Piece::Arc {
            radius, from, to, ..
        } = *p
        {
            let half = share_angle(radius);
            let n = ((to - from).abs() / (2.0 * half)).ceil().max(1.0);
            wanted += n;
            arcs.push(ArcShare {
                piece: k,
                shares: n.min(limit as f64) as usize,
                outside: 0.0,
            });
        }
    }
    let too_many = |n: f64| {
        Error::limit(
            &world.scenario.name,
            "trajectory",
            format!(
                "flying the trajectory's arcs within {} cells would take {n:.0} waypoints, more than \
                 {limit}; allow a larger deviation",
                max_deviation
            ),
        )
    };
    if wanted > limit as f64 {
        return Err(too_many(wanted));
    }
    // (point, arc share index) of the polyline before legs are split
    let build = |arcs: &[ArcShare]| -> Vec<(Point, Option<usize>)> {
        let mut out: Vec<(Point, Option<usize>)> = Vec::new();
        if let Some(first) = pieces.first() {
            out.push((first.at(0.0), None));
        }
        for (a, share) in arcs.iter().enumerate() {
            let Piece::Arc {
                center,
                radius,
                from,
                to,
            } = pieces[share.piece]
            else {
                unreachable!("arc shares index arcs")
            };
            let half = (to - from) / (2 * share.shares) as f64;
            let r = (radius + share.outside) / half.cos();
            for i in 0..share.shares {
                let angle = from + (2 * i + 1) as f64 * half;
                out.push((
                    Point::new(center.x + r * angle.cos(), center.y + r * angle.sin()),
                    Some(a),
                ));
            }
        }
        if let Some(last) = pieces.last() {
            out.push((last.end(), None));
        }
        out
    };
    // a leg is clear when it is and so is every piece it is split into below (a piece of a leg
    // that only touches a radar circle may round to inside it)
    let legs = Legs::new(world);
    let split_clear = |q: Point, p: Point| {
        if !legs.clear(q, p) {
            return false;
        }
        if !max_leg.is_finite() {
            return true;
        }
        let n = (q.dist(p) / max_leg).ceil().max(1.0);
        if n > limit as f64 {
            return true; // refused below
        }
        let at = |i: usize| {
            let t = i as f64 / n;
            Point::new(q.x + t * (p.x - q.x), q.y + t * (p.y - q.y))
        };
        let n = n as usize;
        (n == 1)
            || (0..n).all(|i| {
                legs.clear(
                    if i == 0 { q } else { at(i) },
                    if i + 1 == n { p } else { at(i + 1) },
                )
            })
    };
    let mut pts = build(&arcs);
    for _ in 0..REFINE_ROUNDS {
        let mut refine = vec![false; arcs.len()];
        for w in pts.windows(2) {
            let ((a, ia), (b, ib)) = (w[0], w[1]);
            if !split_clear(a, b) {
                for k in [ia, ib].into_iter().flatten() {
                    refine[k] = true;
                }
            }
        }
        if !refine.contains(&true) {
            break;
        }
        for (share, _) in arcs.iter_mut().zip(&refine).filter(|(_, r)| **r) {
            let Piece::Arc { radius, .. } = pieces[share.piece] else {
                continue;
            };
            // first move the legs off the circle (rounding put one tangent leg inside), then
            // also halve the shares (a leg cuts something between the polygon and the arc)
            if share.outside == 0.0 {
                share.outside = OUTSIDE * radius.max(1.0);
            } else {
                share.shares *= 2;
                share.outside *= 2.0;
            }
        }
        let n: usize = arcs.iter().map(|a| a.shares).sum();
        if n + 2 > limit {
            break;
        }
        pts = build(&arcs);
    }
    let mut out: Vec<FlightPoint> = Vec::new();
    let radius_of = |a: Option<usize>| {
        a.and_then(|a| match pieces[arcs[a].piece] {
            Piece::Arc { radius, .. } => Some(radius),
            Piece::Line(..) => None,
        })
    };
    for (k, &(p, arc)) in pts.iter().enumerate() {
        if k > 0 && max_leg.is_finite() {
            let q = pts[k - 1].0;
            let n = (q.dist(p) / max_leg).ceil().max(1.0);
            if out.len() as f64 + n > limit as f64 {
                return Err(too_many(out.len() as f64 + n));
            }
            for i in 1..n as usize {
                let t = i as f64 / n;
                out.push(FlightPoint {
                    point: [q.x + t * (p.x - q.x), q.y + t * (p.y - q.y)],
                    turn_radius: None,
                });
            }
        }
        out.push(FlightPoint {
            point: [p.x, p.y],
            turn_radius: radius_of(arc),
        });
    }
    Ok(out)
}

impl Trajectory {
    /// Waypoints for an autopilot that flies straight legs between them: none lies farther than
    /// `max_deviation` cells outside an arc, and every leg keeps out of what the arcs keep out of
    /// (see `polyline`). `Error::Limit` if that would take more than `MAX_FLIGHT_POINTS`.
    pub fn flight_points(&self, world: &World, max_deviation: f64) -> Result<Vec<FlightPoint>> {
        if !(max_deviation > 0.0 && max_deviation.is_finite()) {
            return Err(Error::parameter(
                "max_deviation",
                format!("must be a positive number of cells, got {max_deviation}"),
            ));
        }
        polyline(
            world,
            &self.pieces,
            max_deviation,
            f64::INFINITY,
            MAX_FLIGHT_POINTS,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::super::index::random_obstacles;
    use super::*;
    #[test]
    fn flown_legs_are_decided_as_the_checker_decides() {
        let (ob, segments) = random_obstacles(7);
        let mut s = crate::presets::preset("paper-threat-free").unwrap();
        s.map.origin = Some([-1, -1]);
        s.start = [0, 41];
        s.target = [41, 41];
        s.map.cells = [44, 44];
        s.radars = ob
            .circles
            .iter()
            .map(|c| crate::scenario::RadarSpec {
                center: [c.center.x, c.center.y],
                radius: c.radius,
                name: None,
                height_m: None,
                margin_km: None,
                scan_s: None,
            })
            .collect();
        let world = World::new(s);
        let mut world = world;
        world.zones = ob.zones.clone();
        let legs = Legs::new(&world);
        for &(a, b) in &segments {
            assert_eq!(legs.clear(a, b), leg_clear(&world, a, b), "{a:?} {b:?}");
        }
    }
}
