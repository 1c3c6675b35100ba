//! Searches over the lattice that the world keeps the answers of: the obstacle-aware distance
//! from every cell to the target (the reachability proof over (cell, heading) states is
//! `Lattice::reachable_within`). Both are the set-up services every lattice shares
//! (`space::moves`); the 2D lattice's distance field has a loop of its own here (`flat_field`).
//! Below the world, above the motion model.

use crate::motion::Lattice;

/// Distance in cells from every cell to `target` along allowed lattice moves, ignoring the turn
/// limit (Dijkstra backwards from the target): the obstacle-aware distance-to-go of the
/// `geodesic` visibility. Infinite where the target cannot be reached.
pub fn distances_to(lattice: &Lattice, target: usize) -> Vec<f64> {
    distances_within(lattice, target, &|| false).expect("never given up")
}

/// `distances_to`, giving up (None) when `give_up` says so; it is asked every 4096 cells.
pub fn distances_within(
    lattice: &Lattice,
    target: usize,
    give_up: &dyn Fn() -> bool,
) -> Option<Vec<f64>> {
    flat_field(lattice, target, give_up)
}

/// How often (in cells settled) the search asks whether to give up.
const ASK_EVERY: u64 = 4096;

/// `space::moves::distance_field` over the 2D lattice's moves that keep out of radar areas
/// (`LatticeMoves` with `avoid_radar`): the same field bit for bit (tested), found with about a
/// third of the instructions (it was the cold 2D plan's largest set-up part after the move
/// weights).
///
/// Two things make it cheaper. The lattice's at most 16 directions and each cell's open moves
/// are read from arrays of its own, not through the lattice's vectors and a 128-bit mask on
/// every move. And the cells wait in buckets of unit width of their tentative distance instead
/// of a binary heap: every move is at least 1 cell long, so a cell settled from bucket k
/// (distance in [k, k + 1)) can only lower cells to k + 1 or more (d + len >= k + 1 exactly,
/// and rounding to the nearest double keeps it there, k + 1 being one): the cells of one bucket
/// cannot lower each other, and taking them in any order settles each at its final distance,
/// as Dijkstra's order does. The field is the one solution of d(target) = 0, d(u) = min over
/// open moves u -> v of fl(d(v) + len) (of two solutions, the smallest value where they differ
/// would be reached from a smaller one where they agree), so the search order cannot change it.
fn flat_field(lattice: &Lattice, target: usize, give_up: &dyn Fn() -> bool) -> Option<Vec<f64>> {
    const DIRS: usize = 16;
    let n = lattice.cell_count();
    let slots = lattice.dirs.len().min(DIRS);
    let (mut offsets, mut lengths) = ([0usize; DIRS], [0f64; DIRS]);
    for k in 0..slots {
        // a move from u lands on v = u + offset, so u = v - offset (wrapping: off the map is
        // then at least n)
        offsets[k] = lattice.offsets[k] as usize;
        lengths[k] = lattice.dir_len[k];
    }
    let open: Vec<u16> = (0..n).map(|c| lattice.allowed(c, true)).collect();
    let mut dist = vec![f64::INFINITY; n];
    dist[target] = 0.0;
    // bucket k: the cells whose tentative distance was lowered into [k, k + 1), with it (a cell
    // lowered again waits in its new bucket too; the stale entry is passed over)
    let mut buckets: Vec<Vec<(f64, usize)>> = vec![vec![(0.0, target)]];
    let mut settled = 0u64;
    let mut k = 0;
    while k < buckets.len() {
        let bucket = std::mem::take(&mut buckets[k]);
        for &(d, v) in &bucket {
            if d > dist[v] {
                continue;
            }
            settled += 1;
            if settled.is_multiple_of(ASK_EVERY) && give_up() {
                return None;
            }
            for s in 0..slots {
                let u = v.wrapping_sub(offsets[s]);
                // an open move from u along s lands exactly on v
                if u >= n || open[u] >> s & 1 == 0 {
                    continue;
                }
                let nd = d + lengths[s];
                if nd < dist[u] {
                    dist[u] = nd;
                    // nd >= k + 1: a later bucket than this one (were a move shorter than a
                    // cell, the next one: a cell lowered again is taken again, and the field is
                    // still the solution, found with more work)
                    let b = (nd as usize).max(k + 1);
                    if b >= buckets.len() {
                        buckets.resize_with(b + 1, Vec::new);
                    }
                    buckets[b].push((nd, u));
                }
            }
        }
        k += 1;
    }
    Some(dist)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::motion::LatticeMoves;
    use crate::space::moves::distance_field;
    use crate::world::World;

    #[test]
    fn the_flat_field_is_the_generic_field_bit_for_bit() {
        let mut worlds: Vec<World> = crate::presets::names()
            .iter()
            .map(|n| World::new(crate::presets::preset(n).unwrap()))
            .collect();
        for (size, radars, seed) in [(48, 6, 4), (64, 4, 1), (128, 12, 2)] {
            worlds.push(World::new(
                crate::generate::generate(size, (radars, radars), seed).unwrap(),
            ));
        }
        let mut finite = 0;
        for world in &worlds {
            let lattice = world.lattice();
            for target in [world.target_index(), world.start_index(), 0] {
                let generic =
                    distance_field(&LatticeMoves::new(lattice, true), target, &|| false).unwrap();
                let flat = flat_field(lattice, target, &|| false).unwrap();
                assert_eq!(generic.len(), flat.len());
                assert!(
                    generic
                        .iter()
                        .zip(&flat)
                        .all(|(a, b)| a.to_bits() == b.to_bits()),
                    "{}: target {target}",
                    world.scenario().name
                );
                finite += flat.iter().filter(|d| d.is_finite()).count();
            }
        }
        assert!(finite > 50_000, "{finite} finite distances compared");
    }

    #[test]
    fn the_flat_field_gives_up_when_asked() {
        let world = World::new(crate::generate::generate(128, (4, 4), 1).unwrap());
        assert!(flat_field(world.lattice(), world.target_index(), &|| true).is_none());
    }
}
