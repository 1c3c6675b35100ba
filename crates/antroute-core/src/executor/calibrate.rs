//! Whether walking the colony's ants on two threads pays on this machine: a calibration once
//! per process (`pace` follows the load that comes after it).

use super::cores::cores;
use super::pace::Pace;
use super::team::with_team_of;
use std::time::Instant;

/// Whether walking ants on two threads pays on this machine, found once per process: a fixed
/// workload like an iteration's walks (random reads in a table that fits the cache) is run in
/// 16 fork-join rounds of about 40 us, on this thread alone and shared by a team of two, best
/// of three trials each (about 3 ms in all). Two threads count as paying when they are at
/// least 1.25 times as fast. The number of cores the process may use (its affinity mask and
/// cgroup quota) says how many threads could run; this says whether they do: two vCPUs that
/// are SMT siblings, or busy with other work, or whose helper thread keeps being descheduled,
/// can make a team slower than one thread (seen: 133-147 ms against 29-35 ms per plan).
pub(crate) fn threads_pay() -> bool {
    static PAYS: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    *PAYS.get_or_init(|| {
        if cores() < 2 {
            return false;
        }
        let (one, two) = calibrate();
        two * 1.25 <= one
    })
}

/// The calibration of `threads_pay`: the best times, seconds, of the workload on one thread
/// and on a team of two.
fn calibrate() -> (f64, f64) {
    const ROUNDS: usize = 16;
    const STEPS_PER_ROUND: u64 = 16_384;
    let table: Vec<u64> = (0..32_768u64)
        .map(|i| i.wrapping_mul(0x9E37_79B9_7F4A_7C15))
        .collect();
    // a chain of dependent random reads, as an ant's walk is
    let walk = |steps: u64, seed: u64| {
        let mut x = seed;
        for _ in 0..steps {
            x = table[(x >> 49) as usize] ^ x.wrapping_mul(0xD129_0F5D_2F0B_C8A5);
        }
        x
    };
    let best = |f: &mut dyn FnMut() -> u64| {
        (0..3)
            .map(|_| {
                let started = Instant::now();
                std::hint::black_box(f());
                started.elapsed().as_secs_f64()
            })
            .fold(f64::INFINITY, f64::min)
    };
    let one = best(&mut || (0..ROUNDS as u64).fold(0, |acc, r| acc ^ walk(STEPS_PER_ROUND, r)));
    // no second thread to be had: two threads cannot pay; timed as the helper is, never alone
    static FIXED: std::sync::OnceLock<Pace> = std::sync::OnceLock::new();
    let two = with_team_of(1, None, FIXED.get_or_init(Pace::fixed), |team| {
        let Some(team) = team else {
            return f64::INFINITY;
        };
        let mut out = [0u64; 2];
        best(&mut || {
            for r in 0..ROUNDS as u64 {
                team.run(&r, &mut out, |r, o, i| {
                    *o ^= walk(STEPS_PER_ROUND / 2, r * 2 + i as u64);
                });
            }
            out[0] ^ out[1]
        })
    });
    (one, two)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_calibration_times_both_ways_and_its_answer_is_kept() {
        let (one, two) = calibrate();
        assert!(
            one > 0.0 && two > 0.0 && one < 1.0 && two < 1.0,
            "{one} {two}"
        );
        assert_eq!(threads_pay(), threads_pay());
    }
}
