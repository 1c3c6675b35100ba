//! Simple polygons (`antroute_core::ring`): the check the GIS layer reader runs on each polygon
//! with its holes, in the layer's own coordinates, before it is projected onto the grid.

use antroute_core::geom::Point;
use pyo3::prelude::*;

fn points(ring: &[[f64; 2]]) -> Vec<Point> {
    ring.iter().map(|v| Point::new(v[0], v[1])).collect()
}

/// Where the polygon `shell` with `holes` (rings of [x, y]) fails to be simple as OGC defines
/// it, as a message (`edge 0 (...) and edge 2 (...) cross at [x, y]; ...`), or None if valid.
#[pyfunction]
#[pyo3(signature = (shell, holes = Vec::new()))]
pub fn polygon_fault(
    py: Python<'_>,
    shell: Vec<[f64; 2]>,
    holes: Vec<Vec<[f64; 2]>>,
) -> Option<String> {
    py.detach(|| {
        let holes: Vec<Vec<Point>> = holes.iter().map(|h| points(h)).collect();
        let holes: Vec<&[Point]> = holes.iter().map(Vec::as_slice).collect();
        antroute_core::ring::polygon_fault(&points(&shell), &holes).map(|f| f.to_string())
    })
}
