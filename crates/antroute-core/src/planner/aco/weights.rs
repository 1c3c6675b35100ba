//! The static factor eta^beta lambda^gamma of every move (eqs. 4, 5 and 8) and the exponent
//! arithmetic behind it.

use super::params::{AcoParams, Heuristic, RadarMode};
use crate::executor::Budget;
use crate::world::World;
use rayon::prelude::*;

/// An exponent of the transition rule, whole or not.
#[derive(Clone, Copy)]
pub(super) enum Exponent {
    Int(i32),
    Real(f64),
}

impl Exponent {
    /// An exponent (alpha, beta or gamma: at most `MAX_EXPONENT`, validated).
    pub(super) fn of(x: f64) -> Self {
        if x.fract() == 0.0 && x.abs() <= f64::from(i32::MAX) {
            Exponent::Int(x as i32)
        } else {
            Exponent::Real(x)
        }
    }
}

/// x^n by binary powering, the way `f64::powi` computes it (compiler builtins' `__powidf2`: the
/// same products in the same order, so the same value) but inlined, without the call: multiply
/// in the squares of x for the set bits of |n|, low bit first.
#[inline]
pub(super) fn powi(mut x: f64, n: i32) -> f64 {
    let mut bits = n.unsigned_abs();
    let mut p = 1.0;
    loop {
        if bits & 1 != 0 {
            p *= x;
        }
        bits >>= 1;
        if bits == 0 {
            break;
        }
        x *= x;
    }
    if n < 0 { 1.0 / p } else { p }
}

/// eta^beta * lambda^gamma of every (cell, direction) move (eqs. 4, 5 and 8), 0 where the move
/// is not allowed; on the pool's threads if `parallel` (the result is the same). None when
/// `budget` ran out first (it is checked once per row of the map).
pub(super) fn move_weights(
    world: &World,
    params: &AcoParams,
    parallel: bool,
    budget: &Budget,
) -> Option<Vec<f32>> {
    // eta^beta * lambda^gamma (eqs. 4, 5): with whole exponents by repeated products, else in
    // log space (an exp and a log per move, 60 % of the weights' time)
    let powers = match (Exponent::of(params.beta), Exponent::of(params.gamma)) {
        (Exponent::Int(beta), Exponent::Int(gamma)) => Some((beta, gamma)),
        _ => None,
    };
    move_weights_with(world, params, parallel, powers, budget)
}

/// `move_weights`, with whole exponents `powers` (beta, gamma) raised by products, or in log
/// space without them.
pub(super) fn move_weights_with(
    world: &World,
    params: &AcoParams,
    parallel: bool,
    powers: Option<(i32, i32)>,
    budget: &Budget,
) -> Option<Vec<f32>> {
    let lattice = &world.lattice;
    let cells = lattice.cell_count();
    let dirs = lattice.dirs.len();
    let target_pt = world.scenario.target_point();
    let d_max = (0..cells)
        .map(|i| lattice.point(i).dist(target_pt))
        .fold(0.0, f64::max);
    let p_r = world.scenario.threat.detection_at_radius;

    let avoid = params.radar == RadarMode::Forbid;
    let mut weights = vec![0f32; cells * dirs];
    let live = params
        .prune_dead_ends
        .then(|| lattice.live_states(world.target_index(), avoid));
    // lambda and the distance to the target depend on the cell a move lands on: compute once per
    // cell, lambda as lambda^gamma or as gamma ln(lambda)
    let landing_of = |i: usize| {
        let p = lattice.point(i);
        // Threat cost 1 + T / P_r: 1 in free air, 2 on a radar area's edge; lambda is its
        // reciprocal (section 3 (2)), in (0, 1], so its log is finite and never positive.
        let lambda = 1.0 / (1.0 + world.threats.threat_at(p) / p_r);
        let term = match powers {
            Some((_, gamma)) => powi(lambda, gamma),
            None => params.gamma * lambda.ln(),
        };
        (term, p.dist(target_pt))
    };
    let give_up = || budget.spent().is_some();
    // the obstacle-aware distance field (a serial search) is found beside the landings
    let geodesic_of = || {
        if matches!(params.heuristic, Heuristic::Geodesic | Heuristic::Progress) {
            world.distances_within(&give_up).map(Some)
        } else {
            Some(None)
        }
    };
    let cols = lattice.cols;
    let landing_row = |(row, chunk): (usize, &mut [(f64, f64)])| {
        if !give_up() {
            for (j, l) in chunk.iter_mut().enumerate() {
                *l = landing_of(row * cols + j);
            }
        }
    };
    let mut landing = vec![(0.0, 0.0); cells];
    let geodesic = if parallel {
        rayon::join(geodesic_of, || {
            landing
                .par_chunks_mut(cols)
                .enumerate()
                .for_each(landing_row)
        })
        .0
    } else {
        let g = geodesic_of();
        landing.chunks_mut(cols).enumerate().for_each(landing_row);
        g
    };
    let geodesic = geodesic?;
    if give_up() {
        return None;
    }
    let log_pow = |exp: f64, v: f64| if exp == 0.0 { 0.0 } else { exp * v.ln() };
    let fill = |(cell, chunk): (usize, &mut [f32])| {
        let mask = lattice.allowed(cell, avoid);
        for (k, w) in chunk.iter_mut().enumerate() {
            if mask & (1 << k) == 0 {
                continue;
            }
            let next = lattice.step(cell, k as u8);
            if live.as_ref().is_some_and(|l| !l[next * dirs + k]) {
                continue;
            }
            let (lambda_term, d_jt) = landing[next];
            let eta = match (&geodesic, params.heuristic) {
                (Some(g), _) if g[next].is_infinite() => continue,
                (Some(g), Heuristic::Progress) => {
                    (1.0 + (g[cell] - g[next]) / lattice.dir_len[k]).clamp(0.0, 2.0) / 2.0
                }
                (Some(g), _) => 1.0 / (lattice.dir_len[k] + g[next]),
                (None, Heuristic::Original) => 1.0 - d_jt / d_max,
                (None, _) => 1.0 / (lattice.dir_len[k] + d_jt), // eq. (8)
            };
            let weight = match powers {
                Some((beta, _)) => powi(eta, beta) * lambda_term,
                None => (log_pow(params.beta, eta) + lambda_term).exp(),
            };
            *w = static_weight(weight);
        }
    };
    let fill_row = |(row, chunk): (usize, &mut [f32])| {
        if !give_up() {
            for (j, moves) in chunk.chunks_mut(dirs).enumerate() {
                fill((row * cols + j, moves));
            }
        }
    };
    if parallel {
        weights
            .par_chunks_mut(cols * dirs)
            .enumerate()
            .for_each(fill_row);
    } else {
        weights
            .chunks_mut(cols * dirs)
            .enumerate()
            .for_each(fill_row);
    }
    // a row skipped above is caught here: the budget, once spent, stays spent
    (!give_up()).then_some(weights)
}

/// A move's eta^beta * lambda^gamma as kept: in [f32::MIN_POSITIVE, 1], which the roulette's
/// bounds rely on (`wheel`). eta and lambda lie in [0, 1], so the weight does too, up to rounding;
/// 0 (an underflow, or eta = 0) is raised so that an allowed move keeps a positive probability,
/// and a NaN (0 x ln 0 for a zero exponent) counts as that too.
pub(super) fn static_weight(weight: f64) -> f32 {
    let w = weight as f32;
    if w >= f32::MIN_POSITIVE {
        w.min(1.0)
    } else {
        f32::MIN_POSITIVE
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::planner::aco::Variant;

    #[test]
    fn inlined_powi_gives_what_f64_powi_gives() {
        // the colony's results depend on tau^alpha bit for bit
        for n in [-3, -1, 0, 1, 2, 3, 5, 7, 20] {
            for x in [0.1, 0.37, 1.0, 1.5, 3.3e-7, 2.0e5, 123.456] {
                let exact = f64::powi(std::hint::black_box(x), std::hint::black_box(n));
                assert_eq!(powi(x, n).to_bits(), exact.to_bits(), "{x}^{n}");
            }
        }
    }

    #[test]
    fn whole_exponents_by_products_give_the_weights_of_log_space() {
        // the products round differently from exp(beta ln eta + gamma ln lambda) in f64, but the
        // weights are kept as f32: count the moves whose f32 weight differs
        let mut worlds: Vec<World> = crate::presets::names()
            .iter()
            .map(|n| World::new(crate::presets::preset(n).unwrap()))
            .collect();
        for (size, radars, seed) in [(64, 4, 1), (128, 12, 2), (256, 40, 1)] {
            worlds.push(World::new(
                crate::generate::generate(size, (radars, radars), seed).unwrap(),
            ));
        }
        let (mut moves, mut differ) = (0, 0);
        for world in &worlds {
            for (variant, beta, gamma) in [
                (Variant::Mmas, 5.0, 5.0),
                (Variant::Paper, 2.0, 5.0),
                (Variant::Mmas, 1.0, 3.0),
            ] {
                for radar in [RadarMode::Forbid, RadarMode::Weigh] {
                    let params = AcoParams {
                        beta,
                        gamma,
                        radar,
                        ..AcoParams::defaults(variant)
                    };
                    let powers = Some((beta as i32, gamma as i32));
                    let unlimited = Budget::default();
                    let by_products =
                        move_weights_with(world, &params, false, powers, &unlimited).unwrap();
                    let by_logs =
                        move_weights_with(world, &params, false, None, &unlimited).unwrap();
                    moves += by_logs.iter().filter(|&&w| w != 0.0).count();
                    differ += by_products
                        .iter()
                        .zip(&by_logs)
                        .filter(|(a, b)| a.to_bits() != b.to_bits())
                        .count();
                    // whatever differs, differs by a rounding of the last f32 bit
                    for (a, b) in by_products.iter().zip(&by_logs) {
                        assert!((a - b).abs() <= b.abs() * 2.0 * f32::EPSILON, "{a} {b}");
                    }
                }
            }
        }
        assert!(moves > 1_000_000, "{moves} moves");
        eprintln!("{differ} of {moves} weights differ");
        assert_eq!(differ, 0, "{differ} of {moves} weights differ");
    }
}
