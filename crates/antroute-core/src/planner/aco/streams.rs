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

/// The seed of member `member`'s colony in a fleet whose seed is `seed` (`fleet::colony`):
/// `seed` itself for member 0, so that a fleet's first member draws what a lone colony draws,
/// and a stream of its own for every other, so that the ants of two members never share a
/// stream: every ant's stream is a function of (seed, member, iteration, ant) only.
pub fn member_seed(seed: u64, member: usize) -> u64 {
    if member == 0 {
        seed
    } else {
        splitmix(splitmix(seed ^ 0x6D65_6D62_6572_0000) ^ member as u64)
    }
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

    #[test]
    fn member_zero_keeps_the_seed_and_the_others_get_streams_of_their_own() {
        assert_eq!(member_seed(7, 0), 7);
        let seeds: Vec<u64> = (0..64).map(|k| member_seed(7, k)).collect();
        let mut distinct = seeds.clone();
        distinct.sort_unstable();
        distinct.dedup();
        assert_eq!(distinct.len(), 64);
        assert_ne!(member_seed(8, 1), member_seed(7, 1));
    }
}
