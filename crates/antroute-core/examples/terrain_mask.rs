//! Times one radar's masking-altitude surface on a DEM and writes it out, for
//! `benches/terrain_gdal.py`, which compares it with GDAL's `gdal_viewshed -om DEM`.
//!
//! ```text
//! cargo run --release -p antroute-core --example terrain_mask -- \
//!     DEM.f32 COLS ROWS CELL_KM OBS_COL OBS_ROW ANTENNA_M OUT.f32 [REPEATS]
//! ```
//!
//! DEM.f32 holds COLS x ROWS little-endian f32 heights in metres, row 0 the south edge; OUT.f32
//! gets the surface in the same layout. The radar's reach covers the whole DEM. Prints one JSON
//! line: grid points, the fastest sweep's seconds and grid points per second (one thread).

use antroute_core::geom::Point;
use antroute_core::terrain::{GridFrame, MaskSurface, Terrain};
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.len() < 8 {
        eprintln!(
            "usage: terrain_mask DEM.f32 COLS ROWS CELL_KM OBS_COL OBS_ROW ANTENNA_M OUT.f32 [REPEATS]"
        );
        std::process::exit(2);
    }
    let number = |k: usize| -> f64 {
        args[k].parse().unwrap_or_else(|_| {
            eprintln!("argument {}: not a number: {}", k + 1, args[k]);
            std::process::exit(2)
        })
    };
    let (cols, rows) = (number(1) as usize, number(2) as usize);
    let frame = GridFrame {
        cols,
        rows,
        origin: [0, 0],
        cell_km: number(3),
    };
    let (obs, antenna_m) = (Point::new(number(4), number(5)), number(6));
    let repeats = if args.len() > 8 {
        number(8) as usize
    } else {
        3
    };
    let bytes = std::fs::read(&args[0]).unwrap_or_else(|e| {
        eprintln!("{}: {e}", args[0]);
        std::process::exit(2)
    });
    let heights: Vec<f64> = bytes
        .chunks_exact(4)
        .map(|b| f64::from(f32::from_le_bytes([b[0], b[1], b[2], b[3]])))
        .collect();
    let terrain = Terrain::from_grid(&args[0], "dem", frame, [cols, rows], &heights)
        .unwrap_or_else(|e| {
            eprintln!("{e}");
            std::process::exit(2)
        });
    drop(heights);
    let reach = (cols as f64).hypot(rows as f64);
    let mut best = f64::INFINITY;
    let mut surface = None;
    for _ in 0..repeats.max(1) {
        let start = Instant::now();
        let s =
            MaskSurface::new(&args[0], 0, &terrain, obs, antenna_m, reach).unwrap_or_else(|e| {
                eprintln!("{e}");
                std::process::exit(2)
            });
        best = best.min(start.elapsed().as_secs_f64());
        surface = Some(s);
    }
    let surface = surface.expect("at least one repeat");
    let mut out = Vec::with_capacity(cols * rows * 4);
    for j in 0..rows {
        for i in 0..cols {
            out.extend_from_slice(&(surface.lowest_visible(i, j) as f32).to_le_bytes());
        }
    }
    std::fs::write(&args[7], out).unwrap_or_else(|e| {
        eprintln!("{}: {e}", args[7]);
        std::process::exit(2)
    });
    let cells = cols * rows;
    println!(
        "{{\"cells\": {cells}, \"seconds\": {best:.4}, \"cells_per_s\": {:.0}}}",
        cells as f64 / best
    );
}
