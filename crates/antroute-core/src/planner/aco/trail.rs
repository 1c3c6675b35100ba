//! The pheromone trail: lazy evaporation, the scaled tau^alpha, MAX-MIN bounds and the deposit
//! rules (eqs. 6 and 7).

use super::PARALLEL_MIN_CELLS;
use super::colony::{Colony, arrived_tours};
use super::params::{PheromoneOn, Variant};
use super::pool::{pooled, pooled_empty};
use super::space::ColonySpace;
use super::walk::Tour;
use super::weights::{Exponent, powi};
use crate::executor::team::Team;

/// Rows a lazily filled trail makes room for at first (`Trail::new`): about the blocks a paper
/// budget's deposits write on the 3D presets, so that its arrays seldom grow.
pub(super) const LAZY_FIRST_ROWS: usize = 4096;

/// Pheromone never evaporates below this, so it never becomes subnormal.
pub(super) const TAU_FLOOR: f64 = 1e-300;
/// Pheromone never grows above this, so that a stored value (the true one over the lazy
/// evaporation's scale, which stays >= 1e-100) stays below 1e300. With the accepted parameters
/// only MAX-MIN's tau_max = Q / (rho L) reaches it, for a tiny rho: the paper's deposits add up to
/// at most `MAX_WALKS` x Q / L (Q <= 1e100, L >= 1 cell) + tau0 < 1.1e109.
pub(super) const TAU_CAP: f64 = 1e200;
/// tau^alpha (relative to the trail's unit, see `Trail`) is floored here: with static weights
/// in [f32::MIN_POSITIVE, 1] (1.2e-38) a product of the two stays above 1e-238, so no allowed move
/// gets probability zero and no sum of them is subnormal.
pub(super) const TAU_ALPHA_FLOOR: f64 = 1e-200;
/// The trail is rescaled before the relative tau^alpha of its largest value exceeds 2^880: a
/// wheel's sum of at most 256 products with static weights <= 1 (`check_space`) then stays below
/// 2^889, finite.
pub(super) const ALPHA_EXP_MAX: f64 = 880.0;
/// The trail is rescaled when the relative tau^alpha of its largest value falls below 2^-600,
/// well above the floor (about 2^-664), so that the trail's ratios are never lost to the floor
/// while its values are merely small.
pub(super) const ALPHA_EXP_MIN: f64 = -600.0;

/// Pheromone values with lazy evaporation: the true value of slot i is max(stored[i] * scale, lo),
/// so evaporating every slot is one multiplication of `scale`; tau^alpha is kept the same way.
/// Clamping at the lower bound on reading gives the same values as clamping every slot after
/// every evaporation, because the bound never decreases during a run.
///
/// tau stays in [`TAU_FLOOR`, `TAU_CAP`]; tau^alpha would not (1e109^20 overflows, 1e-300^20
/// underflows), so the trail keeps (tau / 2^m)^alpha instead, relative to a unit 2^m that follows
/// its largest value: `peak`, an upper bound of every slot's tau (the exact largest value in exact
/// arithmetic). Every roulette probability is a ratio of these, the same whatever the unit. The
/// unit moves (`rescale`: m becomes the binary exponent of the peak, and every slot's tau^alpha is
/// recomputed from its tau) only when the peak's relative tau^alpha would leave
/// [2^`ALPHA_EXP_MIN`, 2^`ALPHA_EXP_MAX`]: with the default parameters it never does, m stays 0
/// and every value is the plain tau^alpha, bit for bit. So at every read a slot's relative
/// tau^alpha lies in [`TAU_ALPHA_FLOOR`, 2^`ALPHA_EXP_MAX` (1 + 1e-9)] (the growth past the peak is
/// rounding), finite and positive, for any accepted alpha, rho, Q and tau0.
#[repr(align(128))]
pub(super) struct Trail {
    /// The stored tau and tau^alpha: slot i at `i` (every fill eager), or with lazy fills at
    /// place `rows[i / block] * block + i % block`, rows only for the blocks written since the
    /// last fill (`write_out`), so that memory and page faults follow the deposits, not the
    /// slot count (the 3D lattice's 14.7 M slots were two arrays of 117 MB a plan).
    pub(super) stored: Vec<f64>,
    pub(super) stored_alpha: Vec<f64>,
    /// How many slots the trail has.
    pub(super) slots: usize,
    pub(super) scale: f64,
    pub(super) scale_alpha: f64,
    pub(super) lo: f64,
    pub(super) lo_alpha: f64,
    pub(super) hi: f64,
    pub(super) alpha: Exponent,
    /// alpha as given, for the rescaling thresholds.
    pub(super) alpha_value: f64,
    /// An upper bound of every slot's true tau, at least `lo`.
    pub(super) peak: f64,
    /// 2^-m: tau^alpha is kept as (tau * unit)^alpha.
    pub(super) unit: f64,
    /// The unit moves when `peak` exceeds `above` or falls below `below`.
    pub(super) above: f64,
    pub(super) below: f64,
    /// How many times the unit moved (for the tests).
    pub(super) rescales: usize,
    /// Whether MAX-MIN bounds are set (`set_bounds`).
    pub(super) bounded: bool,
    /// Lazy fills (0: every fill writes every slot): the slots come in blocks of `block` (a
    /// node's moves), and a block whose `fresh` stamp is not `generation` has not been written
    /// since the last fill: each of its slots holds `fill_stored` and `fill_alpha`, kept in the
    /// stored form and rescaled as a slot would be, so that every value is the one an eager
    /// fill gives, bit for bit. A deposit writes the block out first (`write_out`).
    pub(super) block: usize,
    pub(super) fresh: Vec<u32>,
    /// With lazy fills, each written block's row in `stored` (read only where `fresh` holds
    /// `generation`); rows are handed out in the order blocks are written, from 0 after a fill.
    pub(super) rows: Vec<u32>,
    pub(super) generation: u32,
    pub(super) fill_stored: f64,
    pub(super) fill_alpha: f64,
}

impl Trail {
    /// A trail of `slots` slots holding `tau0`, filled on the team's threads if there is one;
    /// with `block` > 0 (which divides `slots`) its fills are lazy, by blocks of that many slots.
    pub(super) fn new(
        slots: usize,
        block: usize,
        tau0: f64,
        alpha: f64,
        team: Option<&Team>,
    ) -> Self {
        debug_assert!(block == 0 || slots.is_multiple_of(block));
        let blocks = slots.checked_div(block).unwrap_or(0);
        // lazily filled, the arrays grow by a row per block written (`write_out`)
        // every slot overwritten by the fill below, or (lazily filled) rows appended as blocks
        // are written, from room for the first `LAZY_FIRST_ROWS`
        let kept = || {
            if block > 0 {
                pooled_empty(block * blocks.min(LAZY_FIRST_ROWS))
            } else {
                pooled(slots)
            }
        };
        let mut trail = Trail {
            stored: kept(),
            stored_alpha: kept(),
            slots,
            scale: 1.0,
            scale_alpha: 1.0,
            lo: TAU_FLOOR,
            lo_alpha: TAU_ALPHA_FLOOR,
            hi: TAU_CAP,
            alpha: Exponent::of(alpha),
            alpha_value: alpha,
            peak: TAU_FLOOR,
            unit: 1.0,
            above: f64::INFINITY,
            below: 0.0,
            rescales: 0,
            bounded: false,
            block,
            fresh: vec![0; blocks],
            rows: vec![0; blocks],
            generation: 0,
            fill_stored: 0.0,
            fill_alpha: 0.0,
        };
        trail.set_unit(0);
        trail.fill(tau0, team);
        trail
    }

    /// Makes 2^m the unit of tau^alpha and sets the thresholds that move it again; the slots'
    /// tau^alpha are the caller's to recompute. m is the binary exponent of a value in
    /// [`TAU_FLOOR`, `TAU_CAP`] (-997 to 664), so 2^-m is a normal f64.
    pub(super) fn set_unit(&mut self, m: i32) {
        debug_assert!((-1000..=700).contains(&m), "unit 2^{m}");
        self.unit = f64::from_bits(((1023 - m) as u64) << 52);
        (self.above, self.below) = if self.alpha_value > 0.0 {
            let m = f64::from(m);
            (
                2f64.powf(m + ALPHA_EXP_MAX / self.alpha_value),
                2f64.powf(m + ALPHA_EXP_MIN / self.alpha_value),
            )
        } else {
            // tau^0 = 1 whatever tau is
            (f64::INFINITY, 0.0)
        };
    }

    /// (tau * unit)^alpha floored at `TAU_ALPHA_FLOOR`: with the unit 1, `pow_alpha`.
    #[inline]
    pub(super) fn pow_rel(&self, tau: f64) -> f64 {
        pow_alpha(tau * self.unit, self.alpha)
    }

    /// Moves the unit to the binary exponent of the peak (whose relative tau^alpha is then in
    /// [1, 2^alpha)) and recomputes every slot's tau^alpha from its tau. Rare: a move needs the
    /// peak to change by a factor of 2^(600 / alpha) at least.
    #[cold]
    #[inline(never)]
    pub(super) fn rescale(&mut self) {
        // the peak is normal: in [TAU_FLOOR, TAU_CAP]
        let m = ((self.peak.to_bits() >> 52) & 0x7ff) as i32 - 1023;
        self.set_unit(m);
        // every place in use holds a written slot (a stale block has none)
        for p in 0..self.stored.len() {
            self.stored_alpha[p] = self.pow_rel(self.true_value(self.stored[p]));
        }
        if self.block > 0 {
            self.fill_alpha = self.pow_rel(self.true_value(self.fill_stored));
        }
        self.scale_alpha = 1.0;
        self.lo_alpha = self.pow_rel(self.lo);
        self.rescales += 1;
    }

    /// Moves the unit if the peak left its window (called once per iteration, after the
    /// pheromone update: a peak that only grew past `above` was caught where it grew).
    pub(super) fn settle(&mut self) {
        if !(self.peak >= self.below && self.peak <= self.above) {
            self.rescale();
        }
    }

    /// Whether slot `i` lies in a block not written since the last (lazy) fill.
    #[inline]
    pub(super) fn stale(&self, i: usize) -> bool {
        self.block > 0 && self.fresh[i / self.block] != self.generation
    }

    /// Whether the block of a node (lazy fills, per move) is not written since the last fill:
    /// its slots all hold the fill's value.
    #[inline]
    pub(super) fn stale_block(&self, b: usize) -> bool {
        self.block > 0 && self.fresh[b] != self.generation
    }

    /// tau of every slot of a stale block.
    pub(super) fn fill_value(&self) -> f64 {
        self.true_value(self.fill_stored)
    }

    /// Writes the fill's values into the slots of `i`'s block if it is stale.
    #[inline]
    fn write_out(&mut self, i: usize) {
        if self.stale(i) {
            let b = i / self.block;
            // rows are at most the blocks, which index u32 stamps
            self.rows[b] = (self.stored.len() / self.block) as u32;
            let len = self.stored.len() + self.block;
            self.stored.resize(len, self.fill_stored);
            self.stored_alpha.resize(len, self.fill_alpha);
            self.fresh[b] = self.generation;
        }
    }

    /// Where slot `i`, written since the last fill (or with every fill eager), lies in `stored`
    /// and `stored_alpha`.
    #[inline]
    pub(super) fn place(&self, i: usize) -> usize {
        place_in(&self.rows, self.block, i)
    }

    /// tau^alpha of a slot, relative to the unit.
    #[inline]
    pub(super) fn weight(&self, i: usize) -> f64 {
        if self.stale(i) {
            self.scaled_alpha(self.fill_alpha)
        } else {
            self.scaled_alpha(self.stored_alpha[self.place(i)])
        }
    }

    /// The true (relative) tau^alpha of a stored one.
    #[inline(always)]
    pub(super) fn scaled_alpha(&self, stored: f64) -> f64 {
        true_alpha(stored, self.scale_alpha, self.lo_alpha)
    }

    /// tau of a slot.
    #[inline]
    pub(super) fn value(&self, i: usize) -> f64 {
        if self.stale(i) {
            self.true_value(self.fill_stored)
        } else {
            self.true_value(self.stored[self.place(i)])
        }
    }

    /// The true tau of a stored one.
    #[inline]
    fn true_value(&self, stored: f64) -> f64 {
        (stored * self.scale).max(self.lo)
    }

    pub(super) fn evaporate(&mut self, keep: f64, keep_alpha: f64) {
        self.scale *= keep;
        self.scale_alpha *= keep_alpha;
        self.peak = (self.peak * keep).max(self.lo);
        if self.scale < 1e-100 || self.scale_alpha < 1e-100 {
            // every place in use holds a written slot
            for p in 0..self.stored.len() {
                let (v, w) = (
                    self.true_value(self.stored[p]),
                    self.scaled_alpha(self.stored_alpha[p]),
                );
                self.stored[p] = v;
                self.stored_alpha[p] = w;
            }
            if self.block > 0 {
                self.fill_stored = self.true_value(self.fill_stored);
                self.fill_alpha = self.scaled_alpha(self.fill_alpha);
            }
            self.scale = 1.0;
            self.scale_alpha = 1.0;
        }
    }

    pub(super) fn add(&mut self, i: usize, delta: f64) {
        // delta >= 0 is finite (Q / L with L >= 1, summed over at most MAX_ANTS ants), and so
        // is v, in [lo, hi]
        self.write_out(i);
        let p = self.place(i);
        let v = (self.true_value(self.stored[p]) + delta).min(self.hi);
        self.stored[p] = v / self.scale;
        if v > self.peak {
            self.peak = v;
            if v > self.above {
                // before v^alpha is taken: it might overflow in the old unit
                self.rescale();
            }
        }
        self.stored_alpha[p] = self.pow_rel(v) / self.scale_alpha;
    }

    /// tau_max, once MAX-MIN bounds are set.
    pub(super) fn upper_bound(&self) -> Option<f64> {
        self.bounded.then_some(self.hi)
    }

    pub(super) fn set_bounds(&mut self, lo: f64, hi: f64) {
        self.bounded = true;
        self.hi = hi.clamp(TAU_FLOOR, TAU_CAP);
        self.lo = lo.max(TAU_FLOOR).min(self.hi);
        // every slot reads at least lo
        self.peak = self.peak.max(self.lo);
        if self.peak > self.above {
            self.rescale();
        }
        self.lo_alpha = self.pow_rel(self.lo);
    }

    /// Sets every slot to its value in `values` (each clamped into [`TAU_FLOOR`, `TAU_CAP`]),
    /// the unit moved to the largest.
    pub(super) fn load(&mut self, values: &[f64]) {
        self.scale = 1.0;
        self.scale_alpha = 1.0;
        self.peak = values
            .iter()
            .fold(self.lo, |p, &v| p.max(v.clamp(TAU_FLOOR, TAU_CAP)));
        debug_assert_eq!(values.len(), self.slots);
        // every slot written, block b in row b
        self.stored.clear();
        self.stored
            .extend(values.iter().map(|&v| v.clamp(TAU_FLOOR, TAU_CAP)));
        self.stored_alpha.resize(self.stored.len(), 0.0);
        for (b, row) in self.rows.iter_mut().enumerate() {
            *row = b as u32;
        }
        self.fresh.fill(self.generation);
        // every slot's tau^alpha in the peak's unit
        self.rescale();
    }

    /// Sets every slot to `value` (clamped into [`TAU_FLOOR`, `TAU_CAP`]), on the team's threads
    /// if there is one.
    pub(super) fn fill(&mut self, value: f64, team: Option<&Team>) {
        let value = value.clamp(TAU_FLOOR, TAU_CAP);
        self.peak = value.max(self.lo);
        if !(self.peak >= self.below && self.peak <= self.above) {
            // every slot is overwritten below: only the unit and the floor's tau^alpha change
            let m = ((self.peak.to_bits() >> 52) & 0x7ff) as i32 - 1023;
            self.set_unit(m);
            self.lo_alpha = self.pow_rel(self.lo);
            self.rescales += 1;
        }
        let value_alpha = self.pow_rel(value);
        if self.block > 0 {
            // every block stale: none holds the new generation
            if self.generation == u32::MAX {
                self.fresh.fill(0);
                self.generation = 0;
            }
            self.generation += 1;
            self.fill_stored = value;
            self.fill_alpha = value_alpha;
            // no block is written: their rows are handed out again from the first
            self.stored.clear();
            self.stored_alpha.clear();
        } else {
            fill_pair(
                team,
                &mut self.stored,
                value,
                &mut self.stored_alpha,
                value_alpha,
            );
        }
        self.scale = 1.0;
        self.scale_alpha = 1.0;
    }
}

/// Sets every element of `a` to `va` and of `b` (as long as `a`) to `vb`, split over the team's
/// threads if there is one: the colony's arrays of a million moves take milliseconds to fill.
pub(super) fn fill_pair(team: Option<&Team>, a: &mut [f64], va: f64, b: &mut [f64], vb: f64) {
    debug_assert_eq!(a.len(), b.len());
    match team {
        Some(team) if a.len() >= PARALLEL_MIN_CELLS => {
            let mut parts: Vec<(&mut [f64], &mut [f64])> =
                team.shares(a).1.into_iter().zip(team.shares(b).1).collect();
            team.run(&(va, vb), &mut parts, |&(va, vb), (a, b), _| {
                a.fill(va);
                b.fill(vb);
            });
        }
        _ => {
            a.fill(va);
            b.fill(vb);
        }
    }
}

/// Where slot `i` of a trail with blocks of `block` slots (0: every fill eager) and rows `rows`
/// lies in its arrays (`Trail::place`), for the trail and for the walk's view of it.
#[inline]
pub(super) fn place_in(rows: &[u32], block: usize, i: usize) -> usize {
    match i.checked_div(block) {
        Some(b) => rows[b] as usize * block + i % block,
        None => i,
    }
}

/// The true tau^alpha of a stored one under the trail's scale and floor (`Trail`).
#[inline(always)]
pub(super) fn true_alpha(stored: f64, scale: f64, lo: f64) -> f64 {
    // not f64::max: its NaN handling costs a third of the hot loop, and no value here is NaN
    let w = stored * scale;
    if w > lo { w } else { lo }
}

/// x^alpha floored at `TAU_ALPHA_FLOOR`, alpha given by `Exponent::of`.
pub(super) fn pow_alpha(x: f64, alpha: Exponent) -> f64 {
    let p = match alpha {
        Exponent::Int(n) => powi(x, n),
        Exponent::Real(a) => x.powf(a),
    };
    p.max(TAU_ALPHA_FLOOR)
}

impl<S: ColonySpace<D>, const D: usize> Colony<'_, S, D> {
    /// Pheromone update. `paper`: the ant-cycle rule, eqs. (6) and (7), tau = (1 - rho) tau +
    /// sum of Q / L_k over the ants that arrived. `mmas`: the same evaporation, a deposit by one
    /// ant only, and tau kept in [tau_min, tau_max]. tau^alpha of a slot without deposit is scaled
    /// by (1 - rho)^alpha instead of being recomputed (equal up to rounding, and deterministic).
    /// `iteration_best`: the place of the iteration's shortest route among the arrived.
    pub(super) fn update_pheromone(&mut self, iteration_best: Option<usize>) {
        let (arrived, walkers) = (
            std::mem::take(&mut self.arrived),
            std::mem::take(&mut self.walkers),
        );
        let this_iteration = || arrived_tours(&walkers, &arrived);
        // neither the deposits nor the choice of route read the trail
        self.trail
            .evaporate(1.0 - self.params.rho, self.decay_alpha);
        match self.params.variant {
            Variant::Paper => {
                // the deposits of all ants are summed per slot (in ant order), then added
                for tour in this_iteration() {
                    let amount = self.params.q / tour.length;
                    for_tour_slots(self.params.pheromone, self.walk.dirs, tour, |s| {
                        let d = &mut self.delta[s];
                        if *d == 0.0 {
                            self.touched.push(s as u32);
                        }
                        *d += amount;
                    });
                }
                for &c in &self.touched {
                    let c = c as usize;
                    self.trail.add(c, self.delta[c]);
                    self.delta[c] = 0.0;
                }
                self.touched.clear();
            }
            Variant::Mmas => {
                let use_best = (self.iteration + 1).is_multiple_of(self.params.best_so_far_every);
                let chosen = match (use_best, iteration_best) {
                    (false, Some(i)) => this_iteration().nth(i),
                    _ => self.best.as_ref(),
                };
                // one route, which passes a slot at most once: added straight to the trail
                if let Some(tour) = chosen {
                    let amount = self.params.q / tour.length;
                    for_tour_slots(self.params.pheromone, self.walk.dirs, tour, |s| {
                        self.trail.add(s, amount)
                    });
                }
            }
        }
        (self.arrived, self.walkers) = (arrived, walkers);
    }

    /// MAX-MIN bounds from the best length: tau_max = Q / (rho L_best), and tau_min from the
    /// probability p_best of rebuilding the best route once converged (Stuetzle and Hoos, 2000):
    /// tau_min = tau_max (1 - p_dec) / ((avg - 1) p_dec), p_dec = p_best^(1 / n), with n the moves
    /// of the best route and avg the mean number of moves an ant may choose from.
    pub(super) fn mmas_bounds(&self, best: &Tour) -> (f64, f64) {
        // Q / (rho L) overflows for a tiny rho and is subnormal for a tiny Q: kept in the
        // trail's range, and tau_min follows from the kept value (their ratio is what counts)
        let hi = (self.params.q / (self.params.rho * best.length)).clamp(TAU_FLOOR, TAU_CAP);
        let n = best.dirs.len().max(1) as f64;
        let avg = self.walk.hops.mean_choices(self.walk.dirs);
        let p_dec = self.params.p_best.powf(1.0 / n);
        let lo = if avg > 1.0 {
            hi * (1.0 - p_dec) / ((avg - 1.0) * p_dec)
        } else {
            hi
        };
        (lo.min(hi), hi)
    }
}

/// Calls `f` with each pheromone slot (`pheromone` layout, `dirs` directions) a route reinforces,
/// in the order walked: per cell, its cells (the start cell too: it is never a successor, so this
/// only shows in the map); per move, its moves.
#[inline]
pub(super) fn for_tour_slots(
    pheromone: PheromoneOn,
    dirs: usize,
    tour: &Tour,
    mut f: impl FnMut(usize),
) {
    match pheromone {
        PheromoneOn::Cell => tour.cells.iter().for_each(|&c| f(c as usize)),
        PheromoneOn::Move => {
            for (&c, &k) in tour.cells.iter().zip(&tour.dirs) {
                f(c as usize * dirs + k as usize);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every slot's relative tau^alpha as the walks read it.
    fn weights_of(trail: &Trail) -> Vec<f64> {
        (0..trail.slots).map(|i| trail.weight(i)).collect()
    }

    #[test]
    fn the_trail_stays_finite_and_positive_at_every_corner() {
        // tau0 1e100 and alpha 20 overflowed tau^alpha at once; Q / L = 1e40 with alpha 10 did
        // after the first deposits (docs/performance.md, "Bounds that hold for every accepted
        // parameter")
        for alpha in [0.0, 5e-324, 0.5, 1.0, 2.0, 10.0, 19.5, 20.0] {
            for (tau0, amount) in [
                (1e100, 1e100),
                (1.0, 1e40),
                (5e-324, 1e-308),
                (1e-308, 1e100),
            ] {
                for rho in [1.0f64, 0.5, 1e-300] {
                    let mut trail = Trail::new(8, 0, tau0, alpha, None);
                    let keep_alpha = (1.0 - rho).powf(alpha);
                    for round in 0..300 {
                        trail.evaporate(1.0 - rho, keep_alpha);
                        for i in 0..(round % 8) {
                            // a growing deposit on a few slots, none on the others
                            trail.add(i, amount * (1.0 + i as f64));
                        }
                        if round == 150 {
                            trail.set_bounds(amount * 1e-3, amount / rho);
                            trail.fill(amount / rho, None);
                        }
                        trail.settle();
                        for (i, w) in weights_of(&trail).into_iter().enumerate() {
                            assert!(
                                (TAU_ALPHA_FLOOR..=2f64.powf(ALPHA_EXP_MAX + 1.0)).contains(&w),
                                "alpha {alpha} tau0 {tau0:e} Q/L {amount:e} rho {rho:e} \
                                 round {round} slot {i}: tau^alpha {w:e}"
                            );
                            let v = trail.value(i);
                            assert!((TAU_FLOOR..=TAU_CAP).contains(&v), "tau {v:e}");
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn a_trail_filled_lazily_reads_as_one_filled_eagerly_bit_for_bit() {
        // the 3D colony's trail fills by node (blocks of 4 slots here); the rules of every
        // other operation are the eager ones, so every value and tau^alpha must be the same:
        // fills, deposits, evaporation (with the scale's renormalisation), bounds, a unit move
        let (mut saw_stale, mut saw_rescale) = (false, false);
        for alpha in [1.0, 2.0, 19.5] {
            let (mut eager, mut lazy) = (
                Trail::new(32, 0, 1.0, alpha, None),
                Trail::new(32, 4, 1.0, alpha, None),
            );
            let keep_alpha = 0.25f64.powf(alpha);
            for round in 0..400usize {
                for t in [&mut eager, &mut lazy] {
                    t.evaporate(0.25, keep_alpha);
                    // deposits on a few blocks, the others left stale
                    t.add((round * 7) % 32, 0.01 * (1 + round % 5) as f64);
                    if round % 9 == 0 {
                        t.add((round * 13 + 3) % 32, 1e3);
                    }
                    if round == 40 {
                        t.set_bounds(1e-3, 2.0);
                        t.fill(2.0, None);
                    }
                    if round == 200 {
                        t.fill(1e150, None);
                    }
                    t.settle();
                }
                if round == 300 {
                    // a warm start (replanning): every slot loaded, each block in its own row
                    let values: Vec<f64> = (0..32).map(|i| eager.value(i) * 1.5).collect();
                    eager.load(&values);
                    lazy.load(&values);
                }
                saw_stale |= (0..8).any(|b| lazy.stale_block(b));
                for i in 0..32 {
                    assert_eq!(
                        (eager.value(i).to_bits(), eager.weight(i).to_bits()),
                        (lazy.value(i).to_bits(), lazy.weight(i).to_bits()),
                        "alpha {alpha} round {round} slot {i}"
                    );
                }
            }
            assert_eq!(lazy.rescales, eager.rescales);
            saw_rescale |= lazy.rescales > 0;
        }
        assert!(saw_stale && saw_rescale, "every path taken");
        // the lazy trail holds rows only for the blocks written since its last fill
        let mut lazy = Trail::new(32, 4, 1.0, 1.0, None);
        lazy.add(5, 1.0);
        lazy.add(30, 1.0);
        lazy.add(6, 1.0);
        assert_eq!((lazy.stored.len(), lazy.rows[1], lazy.rows[7]), (8, 0, 1));
        lazy.fill(2.0, None);
        assert_eq!(lazy.stored.len(), 0);
    }

    #[test]
    fn the_trail_keeps_its_ratios_when_the_unit_moves_and_plain_tau_alpha_otherwise() {
        // alpha 20: tau 1e40 and 2e40 overflow as tau^alpha; relative, their ratio is 2^20
        let mut trail = Trail::new(2, 0, 1.0, 20.0, None);
        trail.add(0, 1e40);
        trail.add(1, 2e40);
        assert!(trail.rescales > 0);
        let ratio = trail.weight(1) / trail.weight(0);
        assert!((ratio / 2f64.powi(20) - 1.0).abs() < 1e-9, "{ratio}");
        // Q = 1, tau0 = 1, the default alphas: the unit never moves, the values are tau^alpha
        for alpha in [1.0, 2.0] {
            let mut trail = Trail::new(4, 0, 1.0, alpha, None);
            for _ in 0..1000 {
                trail.evaporate(0.8, 0.8f64.powf(alpha));
                trail.add(1, 1.0 / 30.0);
                trail.settle();
            }
            assert_eq!(trail.rescales, 0);
            let exact = trail.value(1).powf(alpha);
            assert!((trail.weight(1) / exact - 1.0).abs() < 1e-9);
        }
    }
}
