//! The per-ant random streams: one PCG stream per (seed, iteration, ant), the same on any thread.

use rand::SeedableRng;
use rand_pcg::Pcg64Mcg;

#[inline]
pub(super) fn splitmix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The key of an iteration's random streams (`ant_rng`), found once per iteration.
#[inline]
pub(super) fn iteration_key(seed: u64, iteration: usize) -> u64 {
    splitmix(splitmix(seed) ^ iteration as u64)
}

/// The random stream of one ant of the iteration whose key is `iteration_key`: a function of
/// (seed, iteration, ant) only, so that a run is the same whatever order or thread the ants are
/// walked in.
#[inline]
pub(super) fn ant_rng(iteration_key: u64, ant: usize) -> Pcg64Mcg {
    Pcg64Mcg::seed_from_u64(splitmix(iteration_key ^ ant as u64))
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::RngExt;

    #[test]
    fn a_stream_depends_only_on_seed_iteration_and_ant() {
        let draw =
            |seed, iteration, ant| ant_rng(iteration_key(seed, iteration), ant).random::<u64>();
        assert_eq!(draw(1, 2, 3), draw(1, 2, 3));
        let others = [draw(2, 2, 3), draw(1, 3, 3), draw(1, 2, 4)];
        assert!(others.iter().all(|&d| d != draw(1, 2, 3)));
    }
}
