//! Simple polygons, as OGC simple features define them: a ring whose edges meet only where
//! consecutive edges share a vertex, and holes inside their shell. A ring that crosses or touches
//! itself encloses area that the even-odd rule of [`crate::geom::point_in_polygon`] counts as
//! outside (a pentagram's centre, a ring traced twice), so validation refuses it and names the
//! first place where its edges meet. Every decision here is exact for any finite coordinates
//! (the orientation of three points is computed in floating-point expansions where the rounded
//! determinant cannot tell its sign), so a touch or a collinear overlap is never missed.

use crate::error::num;
use crate::geom::{self, Point};
use std::fmt;

/// (a + b) as a rounded sum and its exact error (Knuth's two-sum).
fn two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    let bb = s - a;
    (s, (a - (s - bb)) + (b - bb))
}

/// (a * b) as a rounded product and its exact error (by a fused multiply-add).
fn two_product(a: f64, b: f64) -> (f64, f64) {
    let p = a * b;
    (p, a.mul_add(b, -p))
}

/// The sign of the exact sum of `terms`, accumulated into a non-overlapping expansion
/// (Shewchuk's Grow-Expansion): its largest non-zero component carries the sign.
fn exact_sign(terms: &[f64]) -> f64 {
    let mut expansion: Vec<f64> = Vec::with_capacity(terms.len());
    for &t in terms {
        let mut q = t;
        for e in expansion.iter_mut() {
            let (s, err) = two_sum(q, *e);
            *e = err;
            q = s;
        }
        expansion.push(q);
        expansion.retain(|&e| e != 0.0);
    }
    expansion.last().map_or(0.0, |e| e.signum())
}

/// The sign of the orientation of `c` against the line `a`-`b` (positive to its left), exactly.
/// The rounded determinant decides when it is larger than its error bound (Shewchuk's
/// `ccwerrboundA`); otherwise the 16 exact partial products are summed exactly. Exact unless a
/// product of two coordinate differences underflows (below about 1e-290 cells squared).
pub fn orientation(a: Point, b: Point, c: Point) -> f64 {
    let left = (b.x - a.x) * (c.y - a.y);
    let right = (b.y - a.y) * (c.x - a.x);
    let det = left - right;
    let bound = 3.330_669_073_875_472e-16 * (left.abs() + right.abs());
    if det > bound || -det > bound {
        return det.signum();
    }
    let diff = |p: f64, q: f64| {
        let (s, e) = two_sum(p, -q);
        [s, e]
    };
    let (dx1, dy2, dy1, dx2) = (
        diff(b.x, a.x),
        diff(c.y, a.y),
        diff(b.y, a.y),
        diff(c.x, a.x),
    );
    let mut terms = [0.0; 16];
    let mut k = 0;
    for (u, v, sign) in [(dx1, dy2, 1.0), (dy1, dx2, -1.0)] {
        for p in u {
            for q in v {
                let (h, l) = two_product(p, q);
                terms[k] = sign * h;
                terms[k + 1] = sign * l;
                k += 2;
            }
        }
    }
    exact_sign(&terms)
}

/// How two edges meet where they should not.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Meeting {
    /// Their interiors cross at a point.
    Cross(Point),
    /// They share one point, an end of at least one of them.
    Touch(Point),
    /// They are collinear and share the piece from the first point to the second.
    Overlap(Point, Point),
}

/// The point where the segments `a`-`b` and `c`-`d` meet, or None: decided exactly (the
/// crossing point itself is rounded, for messages).
pub fn meeting(a: Point, b: Point, c: Point, d: Point) -> Option<Meeting> {
    if a.x.max(b.x) < c.x.min(d.x)
        || c.x.max(d.x) < a.x.min(b.x)
        || a.y.max(b.y) < c.y.min(d.y)
        || c.y.max(d.y) < a.y.min(b.y)
    {
        return None;
    }
    let (o1, o2) = (orientation(a, b, c), orientation(a, b, d));
    let (o3, o4) = (orientation(c, d, a), orientation(c, d, b));
    if o1 * o2 < 0.0 && o3 * o4 < 0.0 {
        // the crossing, from the parameter along a-b (rounded; only shown)
        let t = o_value(c, d, a) / (o_value(c, d, a) - o_value(c, d, b));
        return Some(Meeting::Cross(Point::new(
            a.x + t * (b.x - a.x),
            a.y + t * (b.y - a.y),
        )));
    }
    if o1 == 0.0 && o2 == 0.0 {
        // collinear (exactly): compare positions along the axis the line runs on most
        let along = |p: Point| {
            if (b.x - a.x).abs() >= (b.y - a.y).abs() {
                p.x
            } else {
                p.y
            }
        };
        let lo = |p: Point, q: Point| if along(p) <= along(q) { p } else { q };
        let hi = |p: Point, q: Point| if along(p) >= along(q) { p } else { q };
        let (from, to) = (hi(lo(a, b), lo(c, d)), lo(hi(a, b), hi(c, d)));
        return match along(from).partial_cmp(&along(to)) {
            Some(std::cmp::Ordering::Less) => Some(Meeting::Overlap(from, to)),
            Some(std::cmp::Ordering::Equal) => Some(Meeting::Touch(from)),
            _ => None,
        };
    }
    let within = |p: Point, q: Point, r: Point| {
        r.x >= p.x.min(q.x) && r.x <= p.x.max(q.x) && r.y >= p.y.min(q.y) && r.y <= p.y.max(q.y)
    };
    [(o1, a, b, c), (o2, a, b, d), (o3, c, d, a), (o4, c, d, b)]
        .into_iter()
        .find(|&(o, p, q, r)| o == 0.0 && within(p, q, r))
        .map(|(_, _, _, r)| Meeting::Touch(r))
}

fn o_value(a: Point, b: Point, c: Point) -> f64 {
    (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x)
}

/// Where a polygon fails to be simple.
#[derive(Debug, Clone, PartialEq)]
pub enum Fault {
    /// Fewer than 3 distinct vertices once repeated consecutive ones are dropped.
    TooFewVertices {
        ring: Option<usize>,
        distinct: usize,
    },
    /// Two edges of one ring (edge k runs from vertex k to the next distinct vertex) meet.
    SelfMeeting {
        ring: Option<usize>,
        edges: [(usize, Point, Point); 2],
        meeting: Meeting,
    },
    /// An edge of a hole crosses or overlaps an edge of the shell or of another hole.
    RingsMeet {
        rings: [Option<usize>; 2],
        edges: [(usize, Point, Point); 2],
        meeting: Meeting,
    },
    /// A hole lies (partly) outside its shell: this point of it is outside.
    HoleOutside { hole: usize, point: Point },
    /// A hole lies inside another hole.
    HolesNested { inner: usize, outer: usize },
    /// Rings touch at points that close a loop (a hole touching the shell twice, say): the
    /// interior falls apart; this point closes the loop.
    InteriorDisconnected {
        rings: [Option<usize>; 2],
        point: Point,
    },
}

/// A coordinate as a message shows it: a vertex as given, a computed point to 6 decimals.
fn shown(p: Point) -> String {
    let short = |v: f64| {
        let s = format!("{v:.6}");
        let s = s.trim_end_matches('0').trim_end_matches('.');
        if s == "-0" {
            "0".to_string()
        } else {
            s.to_string()
        }
    };
    format!("[{}, {}]", short(p.x), short(p.y))
}

fn vertex(p: Point) -> String {
    format!("[{}, {}]", num(p.x), num(p.y))
}

fn ring_name(ring: Option<usize>) -> String {
    ring.map_or("the shell".to_string(), |h| format!("hole {h}"))
}

fn edge(name: &str, (k, a, b): (usize, Point, Point)) -> String {
    format!("{name}edge {k} ({} to {})", vertex(a), vertex(b))
}

fn meeting_text(m: &Meeting) -> String {
    match m {
        Meeting::Cross(p) => format!("cross at {}", shown(*p)),
        Meeting::Touch(p) => format!("touch at {}", shown(*p)),
        Meeting::Overlap(p, q) => format!("overlap from {} to {}", shown(*p), shown(*q)),
    }
}

const SIMPLE: &str = "a polygon must be simple (OGC): its edges may meet only where consecutive \
                      edges share a vertex";

impl fmt::Display for Fault {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Fault::TooFewVertices { ring, distinct } => write!(
                f,
                "{}{distinct} distinct vertices; a polygon needs at least 3",
                ring.map_or(String::new(), |h| format!("hole {h}: "))
            ),
            Fault::SelfMeeting {
                ring,
                edges: [e1, e2],
                meeting,
            } => write!(
                f,
                "{}{} and {} {}; {SIMPLE}",
                ring.map_or(String::new(), |h| format!("hole {h}: ")),
                edge("", *e1),
                edge("", *e2),
                meeting_text(meeting)
            ),
            Fault::RingsMeet {
                rings: [r1, r2],
                edges: [e1, e2],
                meeting,
            } => write!(
                f,
                "{} and {} {}; a hole must lie inside its shell, meeting it or another hole at \
                 single points only (OGC)",
                edge(&format!("{} ", ring_name(*r1)), *e1),
                edge(&format!("{} ", ring_name(*r2)), *e2),
                meeting_text(meeting)
            ),
            Fault::HoleOutside { hole, point } => write!(
                f,
                "hole {hole} lies outside its shell (at {}); a hole must lie inside its shell (OGC)",
                shown(*point)
            ),
            Fault::HolesNested { inner, outer } => write!(
                f,
                "hole {inner} lies inside hole {outer}; holes must not nest (OGC)"
            ),
            Fault::InteriorDisconnected {
                rings: [r1, r2],
                point,
            } => write!(
                f,
                "{} and {} touch at {} besides where the rings already meet, cutting the \
                 polygon's interior apart; its interior must be connected (OGC)",
                ring_name(*r1),
                ring_name(*r2),
                shown(*point)
            ),
        }
    }
}

/// One edge of a ring, for the sweep: its ring (None: the shell), the index of its first vertex
/// in the ring as given, its ends, and its place among the ring's distinct vertices.
#[derive(Clone, Copy)]
struct Edge {
    ring: Option<usize>,
    index: usize,
    a: Point,
    b: Point,
    place: usize,
    ring_len: usize,
}

/// The edges of a ring between distinct consecutive vertices (a repeated vertex, such as a
/// closing copy of the first, makes no edge), or its count of distinct vertices if under 3.
fn edges_of(ring: Option<usize>, points: &[Point]) -> Result<Vec<Edge>, usize> {
    let n = points.len();
    let kept: Vec<usize> = (0..n)
        .filter(|&k| points[k] != points[(k + 1) % n])
        .collect();
    if kept.len() < 3 {
        return Err(kept.len().max(usize::from(n > 0)));
    }
    let m = kept.len();
    Ok((0..m)
        .map(|p| Edge {
            ring,
            index: kept[p],
            a: points[kept[p]],
            b: points[kept[(p + 1) % m]],
            place: p,
            ring_len: m,
        })
        .collect())
}

/// How the edges `e` and `f` meet where a valid polygon does not let them, or None.
fn fault_between(e: &Edge, f: &Edge) -> Option<Fault> {
    let pair = |e: &Edge| (e.index, e.a, e.b);
    if e.ring != f.ring {
        // rings of one polygon may touch at points, never cross or overlap; named shell first
        let order = |r: Option<usize>| r.map_or(0, |h| h + 1);
        let (e, f) = if order(e.ring) < order(f.ring) {
            (e, f)
        } else {
            (f, e)
        };
        return match meeting(e.a, e.b, f.a, f.b)? {
            Meeting::Touch(_) => None,
            m => Some(Fault::RingsMeet {
                rings: [e.ring, f.ring],
                edges: [pair(e), pair(f)],
                meeting: m,
            }),
        };
    }
    let (e, f) = if e.place < f.place { (e, f) } else { (f, e) };
    let next = |p: usize| (p + 1) % e.ring_len;
    let self_meeting = |m| Fault::SelfMeeting {
        ring: e.ring,
        edges: [pair(e), pair(f)],
        meeting: m,
    };
    if next(e.place) == f.place || next(f.place) == e.place {
        // consecutive edges share a vertex, and must not fold back along each other (a spike)
        let (first, second) = if next(e.place) == f.place {
            (e, f)
        } else {
            (f, e)
        };
        let (p, v, q) = (first.a, first.b, second.b);
        if orientation(p, v, q) != 0.0 {
            return None;
        }
        let x_axis = (v.x - p.x).abs() >= (v.y - p.y).abs();
        let along = |u: Point| if x_axis { u.x - v.x } else { u.y - v.y };
        if (along(p) > 0.0) != (along(q) > 0.0) {
            return None; // straight on through v
        }
        let near = if along(p).abs() <= along(q).abs() {
            p
        } else {
            q
        };
        return Some(self_meeting(Meeting::Overlap(v, near)));
    }
    meeting(e.a, e.b, f.a, f.b).map(self_meeting)
}

/// The first fault of a polygon with holes, or None when it is valid as an OGC polygon (each
/// ring simple, holes inside the shell, rings meeting at points only). The edges are swept in
/// order of their least x (or y), so only pairs whose ranges overlap on both axes are compared,
/// and the first fault the sweep meets is reported: the same one every time for the same rings.
pub fn polygon_fault(shell: &[Point], holes: &[&[Point]]) -> Option<Fault> {
    let too_few = |ring, distinct| Some(Fault::TooFewVertices { ring, distinct });
    let mut edges = match edges_of(None, shell) {
        Ok(e) => e,
        Err(distinct) => return too_few(None, distinct),
    };
    for (h, hole) in holes.iter().enumerate() {
        match edges_of(Some(h), hole) {
            Ok(e) => edges.extend(e),
            Err(distinct) => return too_few(Some(h), distinct),
        }
    }
    // sweep along the axis the edges are shorter on (relative to the polygon's extent), so
    // that fewer edges are open at once: a comb of long teeth is swept across its teeth
    let extent = |along: fn(&Point) -> f64| {
        let (lo, hi) = edges
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), e| {
                (lo.min(along(&e.a)), hi.max(along(&e.a)))
            });
        let open: f64 = edges
            .iter()
            .map(|e| (along(&e.a) - along(&e.b)).abs())
            .sum();
        open / (hi - lo).max(f64::MIN_POSITIVE)
    };
    let by_y = extent(|p| p.y) < extent(|p| p.x);
    // each edge's interval on the sweep axis and on the other one
    let spans: Vec<[f64; 4]> = edges
        .iter()
        .map(|e| {
            let (u, v) = if by_y {
                ((e.a.y, e.b.y), (e.a.x, e.b.x))
            } else {
                ((e.a.x, e.b.x), (e.a.y, e.b.y))
            };
            [u.0.min(u.1), u.0.max(u.1), v.0.min(v.1), v.0.max(v.1)]
        })
        .collect();
    let mut order: Vec<usize> = (0..edges.len()).collect();
    order.sort_by(|&i, &j| spans[i][0].total_cmp(&spans[j][0]).then(i.cmp(&j)));
    let mut touched = vec![false; holes.len()];
    let mut touches: Vec<(usize, usize, u64, u64)> = Vec::new();
    let mut active: Vec<usize> = Vec::new();
    for &i in &order {
        let (e, [lo, _, vlo, vhi]) = (&edges[i], spans[i]);
        let mut k = 0;
        while k < active.len() {
            let j = active[k];
            let [_, hi_j, vlo_j, vhi_j] = spans[j];
            if hi_j < lo {
                active.swap_remove(k); // closed before this edge opens
                continue;
            }
            k += 1;
            if vhi < vlo_j || vhi_j < vlo {
                continue;
            }
            let f = &edges[j];
            // the first fault the sweep meets is the one reported
            if let Some(fault) = fault_between(e, f) {
                return Some(fault);
            }
            if e.ring != f.ring
                && let Some(Meeting::Touch(p)) = meeting(e.a, e.b, f.a, f.b)
            {
                for h in [e.ring, f.ring].into_iter().flatten() {
                    touched[h] = true;
                }
                let order = |r: Option<usize>| r.map_or(0, |h| h + 1);
                let (a, b) = (
                    order(e.ring).min(order(f.ring)),
                    order(e.ring).max(order(f.ring)),
                );
                touches.push((a, b, p.x.to_bits(), p.y.to_bits()));
            }
        }
        active.push(i);
    }
    // no ring crosses another: a hole is inside or outside as a whole, but where it touches the
    // shell it may pass through to the outside, so then each vertex and midpoint is tested
    for (h, hole) in holes.iter().enumerate() {
        let n = hole.len();
        let probes = (0..n).flat_map(|k| {
            let (a, b) = (hole[k], hole[(k + 1) % n]);
            [a, Point::new(0.5 * (a.x + b.x), 0.5 * (a.y + b.y))]
        });
        for p in probes {
            if geom::point_on_boundary(p, shell) {
                continue;
            }
            if !geom::point_in_polygon(p, shell) {
                return Some(Fault::HoleOutside { hole: h, point: p });
            }
            if !touched[h] {
                break;
            }
        }
    }
    if let Some(f) = nested_holes(holes) {
        return Some(f);
    }
    // the rings (shell 0, hole h as h + 1) joined by their distinct touching points: a point
    // that joins two rings already joined closes a loop around part of the interior
    touches.sort_unstable();
    touches.dedup();
    let mut parent: Vec<usize> = (0..=holes.len()).collect();
    fn root(parent: &mut [usize], mut r: usize) -> usize {
        while parent[r] != r {
            parent[r] = parent[parent[r]];
            r = parent[r];
        }
        r
    }
    for (a, b, x, y) in touches {
        let (ra, rb) = (root(&mut parent, a), root(&mut parent, b));
        if ra == rb {
            let ring = |r: usize| r.checked_sub(1);
            return Some(Fault::InteriorDisconnected {
                rings: [ring(a), ring(b)],
                point: Point::new(f64::from_bits(x), f64::from_bits(y)),
            });
        }
        parent[ra] = rb;
    }
    None
}

/// A hole inside another (none crosses another by now, so one vertex of the inner that is not
/// on the outer's boundary decides), among the holes whose bounds nest.
fn nested_holes(holes: &[&[Point]]) -> Option<Fault> {
    let bounds: Vec<_> = holes.iter().map(|h| geom::bounds(h)).collect();
    for (i, inner) in holes.iter().enumerate() {
        for (j, outer) in holes.iter().enumerate() {
            let ((a0, b0, a1, b1), (c0, d0, c1, d1)) = (bounds[i], bounds[j]);
            if i == j || a0 < c0 || b0 < d0 || a1 > c1 || b1 > d1 {
                continue;
            }
            let probe = inner.iter().find(|&&p| !geom::point_on_boundary(p, outer));
            if probe.is_some_and(|&p| geom::point_in_polygon(p, outer)) {
                return Some(Fault::HolesNested { inner: i, outer: j });
            }
        }
    }
    None
}

/// The first fault of a ring without holes (see [`polygon_fault`]), or None when it is simple.
///
/// ```
/// use antroute_core::geom::Point;
/// use antroute_core::ring::ring_fault;
/// let p = |v: [f64; 2]| Point::new(v[0], v[1]);
/// let bowtie = [[0.0, 0.0], [2.0, 2.0], [2.0, 0.0], [0.0, 2.0]].map(p);
/// assert_eq!(
///     ring_fault(&bowtie).unwrap().to_string(),
///     "edge 0 ([0, 0] to [2, 2]) and edge 2 ([2, 0] to [0, 2]) cross at [1, 1]; a polygon \
///      must be simple (OGC): its edges may meet only where consecutive edges share a vertex"
/// );
/// assert_eq!(ring_fault(&[[0.0, 0.0], [2.0, 0.0], [1.0, 1.0], [2.0, 2.0], [0.0, 2.0]].map(p)), None);
/// ```
pub fn ring_fault(ring: &[Point]) -> Option<Fault> {
    polygon_fault(ring, &[])
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pts(v: &[[f64; 2]]) -> Vec<Point> {
        v.iter().map(|p| Point::new(p[0], p[1])).collect()
    }

    #[test]
    fn orientation_is_exact_where_rounding_is_not() {
        // three points on the line y = x, written so that the rounded determinant is not 0
        let (a, b) = (Point::new(0.1, 0.1), Point::new(0.3, 0.3));
        let c = Point::new(0.7, 0.7);
        assert_eq!(orientation(a, b, c), 0.0);
        let above = Point::new(0.7, f64::from_bits(0.7f64.to_bits() + 1));
        assert_eq!(orientation(a, b, above), 1.0);
        let below = Point::new(0.7, f64::from_bits(0.7f64.to_bits() - 1));
        assert_eq!(orientation(a, b, below), -1.0);
    }

    #[test]
    fn simple_rings_pass_and_every_kind_of_meeting_is_found() {
        let square = pts(&[[0.0, 0.0], [4.0, 0.0], [4.0, 4.0], [0.0, 4.0]]);
        assert_eq!(ring_fault(&square), None);
        // a closing copy of the first vertex and repeated consecutive vertices make no edge
        let closed = pts(&[
            [0.0, 0.0],
            [4.0, 0.0],
            [4.0, 0.0],
            [4.0, 4.0],
            [0.0, 4.0],
            [0.0, 0.0],
        ]);
        assert_eq!(ring_fault(&closed), None);
        // collinear consecutive vertices going straight on are fine
        let straight = pts(&[[0.0, 0.0], [2.0, 0.0], [4.0, 0.0], [4.0, 4.0], [0.0, 4.0]]);
        assert_eq!(ring_fault(&straight), None);
        // a vertex visited twice: the ring touches itself there
        let eight = pts(&[
            [0.0, 0.0],
            [2.0, 1.0],
            [4.0, 0.0],
            [4.0, 2.0],
            [2.0, 1.0],
            [0.0, 2.0],
        ]);
        let Some(Fault::SelfMeeting { meeting, .. }) = ring_fault(&eight) else {
            panic!("a vertex visited twice is not simple");
        };
        assert_eq!(meeting, Meeting::Touch(Point::new(2.0, 1.0)));
        // a vertex on a non-adjacent edge
        let tee = pts(&[[0.0, 0.0], [4.0, 0.0], [4.0, 4.0], [2.0, 0.0], [0.0, 4.0]]);
        let Some(Fault::SelfMeeting { meeting, .. }) = ring_fault(&tee) else {
            panic!("a vertex on an edge is not simple");
        };
        assert_eq!(meeting, Meeting::Touch(Point::new(2.0, 0.0)));
        // a spike: out along a line and back
        let spike = pts(&[
            [0.0, 0.0],
            [4.0, 0.0],
            [6.0, 0.0],
            [5.0, 0.0],
            [5.0, 4.0],
            [0.0, 4.0],
        ]);
        let f = ring_fault(&spike).unwrap();
        assert_eq!(
            f.to_string(),
            "edge 1 ([4, 0] to [6, 0]) and edge 2 ([6, 0] to [5, 0]) overlap from [6, 0] to \
             [5, 0]; a polygon must be simple (OGC): its edges may meet only where consecutive \
             edges share a vertex"
        );
        // all on one line
        let flat = pts(&[[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]]);
        assert!(matches!(
            ring_fault(&flat),
            Some(Fault::SelfMeeting {
                meeting: Meeting::Overlap(..),
                ..
            })
        ));
        let two = pts(&[[0.0, 0.0], [1.0, 0.0], [0.0, 0.0]]);
        assert_eq!(
            ring_fault(&two).unwrap().to_string(),
            "2 distinct vertices; a polygon needs at least 3"
        );
    }

    #[test]
    fn holes_must_lie_inside_their_shell() {
        let shell = pts(&[[0.0, 0.0], [10.0, 0.0], [10.0, 10.0], [0.0, 10.0]]);
        let inside = pts(&[[2.0, 2.0], [4.0, 2.0], [4.0, 4.0]]);
        assert_eq!(polygon_fault(&shell, &[&inside]), None);
        // touching the shell at one vertex is allowed
        let touching = pts(&[[0.0, 5.0], [4.0, 4.0], [4.0, 6.0]]);
        assert_eq!(polygon_fault(&shell, &[&touching]), None);
        let outside = pts(&[[12.0, 2.0], [14.0, 2.0], [14.0, 4.0]]);
        assert_eq!(
            polygon_fault(&shell, &[&outside]).unwrap().to_string(),
            "hole 0 lies outside its shell (at [12, 2]); a hole must lie inside its shell (OGC)"
        );
        let crossing = pts(&[[0.0, 5.0], [4.0, 4.0], [-4.0, 4.0]]);
        assert_eq!(
            polygon_fault(&shell, &[&crossing]).unwrap().to_string(),
            "the shell edge 3 ([0, 10] to [0, 0]) and hole 0 edge 1 ([4, 4] to [-4, 4]) cross at \
             [0, 4]; a hole must lie inside its shell, meeting it or another hole at single \
             points only (OGC)"
        );
        // a hole touching the shell at two points cuts the interior in two
        let wedge = pts(&[[0.0, 5.0], [10.0, 5.0], [5.0, 8.0]]);
        assert_eq!(
            polygon_fault(&shell, &[&wedge]).unwrap().to_string(),
            "the shell and hole 0 touch at [10, 5] besides where the rings already meet, cutting \
             the polygon's interior apart; its interior must be connected (OGC)"
        );
        let inner = pts(&[[3.0, 3.0], [3.5, 3.0], [3.5, 3.4]]);
        assert_eq!(
            polygon_fault(&shell, &[&inside, &inner])
                .unwrap()
                .to_string(),
            "hole 1 lies inside hole 0; holes must not nest (OGC)"
        );
        // out through the shell at one vertex of the hole and back in at another: no crossing
        let through = pts(&[[4.0, 4.0], [0.0, 5.0], [-3.0, 5.5], [0.0, 6.0], [4.0, 7.0]]);
        assert_eq!(
            polygon_fault(&shell, &[&through]),
            Some(Fault::HoleOutside {
                hole: 0,
                point: Point::new(-1.5, 5.25)
            })
        );
    }
}
