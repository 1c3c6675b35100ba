//! The static factor eta^beta lambda^gamma of a move (eqs. 4 and 5): the visibility eta and the
//! threat factor lambda that every colony space computes its moves' with, and the exponent
//! arithmetic that raises them (`ColonySpace::move_weights`).

use super::params::{AcoParams, Heuristic};

/// The visibility eta of a move of length `d_ij` from a node at distance `g_i` from the target
/// to one at `g_j`, in [0, 1]: the distances are the obstacle-aware distance field's for the
/// `geodesic` and `progress` heuristics, the straight distance for the others (`g_i` is read by
/// `progress` only, `d_max`, the farthest node's straight distance, by `original` only).
#[inline]
pub fn eta(heuristic: Heuristic, d_ij: f64, g_i: f64, g_j: f64, d_max: f64) -> f64 {
    match heuristic {
        // the paper's NetLogo setup: linear in the distance, 0 at the farthest node
        Heuristic::Original => 1.0 - g_j / d_max,
        // eq. (8)
        Heuristic::Improved | Heuristic::Geodesic => 1.0 / (d_ij + g_j),
        // the progress along the field per unit of length
        Heuristic::Progress => ((1.0 + (g_i - g_j) / d_ij).clamp(0.0, 2.0)) / 2.0,
    }
}

/// The threat factor lambda of a move whose threat is `threat` (eq. 2, of detection
/// probabilities, masked by the terrain in 3D), `p_r` the detection probability at a radar's
/// radius: lambda = 1 / (1 + T / P_r), the reciprocal of the threat cost 1 + T / P_r (1 in free
/// air, 2 on a radar area's edge; section 3 (2)). In (0, 1], so its log is finite and never
/// positive.
#[inline]
pub fn lambda(threat: f64, p_r: f64) -> f64 {
    1.0 / (1.0 + threat / p_r)
}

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
pub(super) fn powi(x: f64, n: i32) -> f64 {
    // the exponents of the defaults (alpha 1 or 2, beta 0.5 or 5, gamma 5) and their
    // neighbours, each with the loop unrolled at compile time: the same products
    match n {
        1 => powi_by_squaring(x, 1),
        2 => powi_by_squaring(x, 2),
        3 => powi_by_squaring(x, 3),
        4 => powi_by_squaring(x, 4),
        5 => powi_by_squaring(x, 5),
        _ => powi_by_squaring(x, n),
    }
}

/// `powi`'s loop.
#[inline(always)]
fn powi_by_squaring(mut x: f64, n: i32) -> f64 {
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

/// How the static factor eta^beta lambda^gamma of a move is raised (eqs. 4 and 5): with whole
/// exponents by repeated products, else in log space (an exp and a log per move, 60 % of the
/// weights' time). A space computes its moves' eta and lambda (they are its facts) and raises
/// them here, so that every space weighs them with the same arithmetic.
#[derive(Clone, Copy)]
pub struct Powers {
    beta: f64,
    gamma: f64,
    /// (beta, gamma) when both are whole numbers.
    whole: Option<(i32, i32)>,
}

impl Powers {
    /// The powers of `params`' beta and gamma: by products when both are whole.
    pub fn of(params: &AcoParams) -> Self {
        let whole = match (Exponent::of(params.beta), Exponent::of(params.gamma)) {
            (Exponent::Int(beta), Exponent::Int(gamma)) => Some((beta, gamma)),
            _ => None,
        };
        Powers {
            beta: params.beta,
            gamma: params.gamma,
            whole,
        }
    }

    /// The powers of `params`' beta and gamma in log space even when they are whole (for the
    /// test that both ways give the same weights).
    #[cfg(test)]
    pub(crate) fn in_log_space(params: &AcoParams) -> Self {
        Powers {
            whole: None,
            ..Powers::of(params)
        }
    }

    /// lambda's part of a move's weight, found once per node a move lands on: lambda^gamma, or
    /// gamma ln(lambda) in log space. lambda is in (0, 1].
    #[inline]
    pub fn lambda_term(&self, lambda: f64) -> f64 {
        match self.whole {
            Some((_, gamma)) => powi(lambda, gamma),
            None => self.gamma * lambda.ln(),
        }
    }

    /// eta^beta lambda^gamma of a move with visibility `eta` (in [0, 1]) and `lambda_term` (of
    /// `lambda_term`), as kept (`static_weight`): in [f32::MIN_POSITIVE, 1].
    #[inline]
    pub fn weight(&self, eta: f64, lambda_term: f64) -> f32 {
        let weight = match self.whole {
            Some((beta, _)) => powi(eta, beta) * lambda_term,
            None => {
                let eta_term = if self.beta == 0.0 {
                    0.0
                } else {
                    self.beta * eta.ln()
                };
                (eta_term + lambda_term).exp()
            }
        };
        static_weight(weight)
    }
}

/// A move's eta^beta * lambda^gamma as kept: in [f32::MIN_POSITIVE, 1], which the roulette's
/// bounds rely on (`wheel`). eta and lambda lie in [0, 1], so the weight does too, up to rounding;
/// 0 (an underflow, or eta = 0) is raised so that an allowed move keeps a positive probability,
/// and a NaN (0 x ln 0 for a zero exponent) counts as that too.
pub fn static_weight(weight: f64) -> f32 {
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
}
