//! Whether a team's helpers keep up now. The process's one calibration (`calibrate::threads_pay`)
//! cannot see load that comes later: a helper that another process keeps off its core, or that
//! shares the process's CPU time with it, makes two threads slower than one (issue 33: 34-90 ms
//! a plan on 128 x 128 where one thread took 17-24 ms).
//!
//! A team tells its pace how each round of the colony's walks went (`Team::judge`): its time,
//! its ant steps, and the main thread's own share's time and steps. Rounds run on several
//! threads while their pace (ns per step over a window of `WINDOW`) stays clearly below the
//! main thread's alone (`TEAM_EDGE`): the pace of its own shares in the same window, or of the
//! last window alone, whichever is faster. They switch to the main thread alone (`solo`) at a
//! window that did not pay, at a quarter window that was not faster at all, or at a lag (the
//! main thread waited for a helper longer than its own share took: a helper descheduled in the
//! middle of its share, which no other thread can take over); the helpers are then not woken,
//! and fall asleep. After a while alone the next round tries the helpers again; the while
//! doubles each time a try does not pay (from `SOLO_MIN` to `SOLO_MAX`) and halves at each
//! window on several threads that paid. The result never depends on it: each share is a
//! function of its index alone, wherever it runs.
//!
//! The state is process-wide (`Pace::global`): teams live for one plan, and the load outlives
//! them, so the next plan starts from what the last one learnt.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Mutex, OnceLock, PoisonError};
use std::time::{Duration, Instant};

/// The shortest while the rounds run alone after the helpers lagged: a lag costs about a
/// scheduler time slice (milliseconds), so trying them again much sooner would cost more than
/// they gain.
pub(crate) const SOLO_MIN: Duration = Duration::from_millis(20);
/// The longest: how soon a machine that became quiet again gets its speed-up back.
pub(crate) const SOLO_MAX: Duration = Duration::from_secs(1);
/// The rounds' time over which a pace (ns per unit of work) is measured.
pub(crate) const WINDOW: Duration = Duration::from_millis(4);
/// A wait shorter than this is never a lag (a helper's last ants end a little after the main
/// thread's, and a hand-off across cores takes microseconds).
pub(crate) const LAG_FLOOR: Duration = Duration::from_micros(50);
/// The team keeps its rounds while its pace (ns per unit) is at most this part of the pace
/// alone: on a quiet machine two threads walk at about 0.6 of it (a 1.7x speed-up), while a
/// helper that shares its core with another process, or the process's CPU share with its
/// siblings, brings the team near 1 or above.
const TEAM_EDGE: f64 = 0.8;

/// What the teams learnt about the helpers' pace (see the module's note).
pub(crate) struct Pace {
    state: Mutex<State>,
    min: Duration,
    max: Duration,
    /// Whether it ever sends rounds alone (false: the calibration's team, which must time the
    /// helpers as they are).
    adapts: bool,
    /// Counts, for tests: switches to rounds alone, rounds run alone.
    lags: AtomicUsize,
    solo_rounds: AtomicUsize,
}

struct State {
    /// Whether the rounds run on the main thread alone now, and since when.
    solo: bool,
    since: Instant,
    /// The current window: its rounds' time, ns, and units of work; on several threads also
    /// the main thread's own shares' time and units.
    ns: f64,
    units: f64,
    own_ns: f64,
    own_units: f64,
    /// ns per unit of the last full window alone.
    solo_rate: Option<f64>,
    /// The while the rounds run alone after the next switch.
    backoff: Duration,
}

impl State {
    fn clear(&mut self) {
        (self.ns, self.units, self.own_ns, self.own_units) = (0.0, 0.0, 0.0, 0.0);
    }
}

impl Pace {
    pub(crate) fn new(min: Duration, max: Duration) -> Self {
        Pace {
            state: Mutex::new(State {
                solo: false,
                since: Instant::now(),
                ns: 0.0,
                units: 0.0,
                own_ns: 0.0,
                own_units: 0.0,
                solo_rate: None,
                backoff: min,
            }),
            min,
            max: max.max(min),
            adapts: true,
            lags: AtomicUsize::new(0),
            solo_rounds: AtomicUsize::new(0),
        }
    }

    /// A pace that never sends rounds alone.
    pub(crate) fn fixed() -> Self {
        Pace {
            adapts: false,
            ..Pace::new(SOLO_MIN, SOLO_MAX)
        }
    }

    /// The process's pace, which every plan's team shares.
    pub(crate) fn global() -> &'static Pace {
        static GLOBAL: OnceLock<Pace> = OnceLock::new();
        GLOBAL.get_or_init(|| Pace::new(SOLO_MIN, SOLO_MAX))
    }

    fn state(&self) -> std::sync::MutexGuard<'_, State> {
        self.state.lock().unwrap_or_else(PoisonError::into_inner)
    }

    /// Whether a round begun now runs on the main thread alone (and counts it). The rounds
    /// alone end once they lasted their while: the next rounds try the helpers again.
    pub(crate) fn solo(&self) -> bool {
        if !self.adapts {
            return false;
        }
        let mut state = self.state();
        if state.solo && state.since.elapsed() >= state.backoff {
            state.solo = false;
            state.since = Instant::now();
            state.clear();
        }
        if state.solo {
            self.solo_rounds.fetch_add(1, Ordering::Relaxed);
        }
        state.solo
    }

    /// Records a round that did `units` of work in `took`, alone (`solo`) or on several threads,
    /// of which the main thread's own share did `own_units` in `own`; `lagged` says the main
    /// thread then waited for a helper longer than its own share took (a helper descheduled in
    /// the middle of its share). Rounds on several threads switch to rounds alone at such a
    /// lag, or when a window of them ran at a pace not clearly better (`TEAM_EDGE`) than the
    /// main thread's alone: the pace of its own shares in the same window (what it walked
    /// beside the helpers, in the same conditions) or of the last window alone, whichever is
    /// faster. True when this round made that switch.
    pub(crate) fn record(
        &self,
        solo: bool,
        took: Duration,
        units: u64,
        own: Duration,
        own_units: u64,
        lagged: bool,
    ) -> bool {
        if !self.adapts {
            return false;
        }
        let mut state = self.state();
        if state.solo != solo {
            // another team switched meanwhile
            return false;
        }
        if !solo && own_units >= units && !lagged {
            // the main thread walked every step (the helpers, woken for a try after a while
            // alone, had not started when it took their shares over): the round says nothing
            // of the helpers' pace and cost what a round alone costs; counted, it would end
            // every try on a quiet machine before the helpers were awake
            return false;
        }
        state.ns += took.as_nanos() as f64;
        state.units += units as f64;
        let full = state.ns >= WINDOW.as_nanos() as f64;
        let rate = state.ns / state.units.max(1.0);
        if solo {
            if full {
                state.solo_rate = Some(rate);
                state.clear();
            }
            return false;
        }
        state.own_ns += own.as_nanos() as f64;
        state.own_units += own_units as f64;
        let own_rate = state.own_ns / state.own_units.max(1.0);
        let alone = state.solo_rate.map_or(own_rate, |r| r.min(own_rate));
        // a window is needed to tell a small edge from the noise, a fraction of one to see
        // that the team is no faster at all (a try that does not pay costs little)
        let slower = (full && rate > alone * TEAM_EDGE)
            || (state.ns >= (WINDOW / 4).as_nanos() as f64 && rate > alone);
        if !(lagged || slower) {
            if full {
                // a window on several threads that paid: the next while alone is shorter
                state.backoff = (state.backoff / 2).max(self.min);
                state.clear();
            }
            return false;
        }
        // the first switch after a window that paid waits the least; each one after a try that
        // did not pay waits twice as long
        if state.since.elapsed() < WINDOW * 2 {
            state.backoff = (state.backoff * 2).min(self.max);
        }
        state.solo = true;
        state.since = Instant::now();
        state.clear();
        self.lags.fetch_add(1, Ordering::Relaxed);
        true
    }

    /// Switches to rounds alone so far.
    #[cfg(test)]
    pub(crate) fn lags(&self) -> usize {
        self.lags.load(Ordering::Relaxed)
    }

    /// Rounds run alone so far.
    #[cfg(test)]
    pub(crate) fn solo_rounds(&self) -> usize {
        self.solo_rounds.load(Ordering::Relaxed)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const MS: Duration = Duration::from_millis(1);

    #[test]
    fn a_lag_sends_the_rounds_alone_until_their_while_ends_and_then_they_try_the_team() {
        let pace = Pace::new(MS * 30, MS * 1000);
        assert!(!pace.solo());
        // a round whose main thread waited longer than its share: the next rounds run alone
        assert!(pace.record(false, MS * 5, 1000, MS, 500, true));
        assert!(pace.solo());
        assert_eq!((pace.lags(), pace.solo_rounds()), (1, 1));
        // a round alone is recorded as such and changes nothing
        assert!(!pace.record(true, MS, 1000, MS, 1000, false));
        // the switch came right after the team started (a try that did not pay): 60 ms alone
        std::thread::sleep(MS * 65);
        // the while is over: the next round tries the helpers
        assert!(!pace.solo());
        assert_eq!(pace.solo_rounds(), 1);
    }

    #[test]
    fn a_window_on_several_threads_no_faster_than_the_main_threads_own_pace_goes_alone() {
        let pace = Pace::new(MS * 30, MS * 1000);
        // two threads at twice the main thread's own pace: 1 ms for 1000 steps, of which the
        // main thread walked 500 in that ms: the team keeps its rounds
        for _ in 0..10 {
            assert!(!pace.record(false, MS, 1000, MS, 500, false));
        }
        assert!(!pace.solo());
        // a helper that walks next to nothing: 1 ms for 1000 steps, 950 of them here
        let switched = (0..10).any(|_| pace.record(false, MS, 1000, MS, 950, false));
        assert!(switched);
        assert!(pace.solo());
    }

    #[test]
    fn each_try_of_the_team_that_does_not_pay_doubles_the_while_alone_up_to_the_most() {
        let pace = Pace::new(MS * 10, MS * 25);
        let backoff = |p: &Pace| p.state().backoff;
        assert!(pace.record(false, MS, 1000, MS, 500, true));
        // the first switch came right after the team started: a try that did not pay
        assert_eq!(backoff(&pace), MS * 20);
        std::thread::sleep(MS * 21);
        assert!(!pace.solo());
        assert!(pace.record(false, MS, 1000, MS, 500, true));
        assert_eq!(backoff(&pace), MS * 25);
        // windows that pay halve it again, down to the least
        std::thread::sleep(MS * 26);
        assert!(!pace.solo());
        for _ in 0..40 {
            pace.record(false, MS, 1000, MS, 500, false);
        }
        assert_eq!(backoff(&pace), MS * 10);
    }

    #[test]
    fn rounds_whose_main_thread_walked_every_step_neither_count_nor_send_the_team_alone() {
        let pace = Pace::new(MS * 30, MS * 1000);
        // helpers still asleep: the main thread took their shares over, at its own pace
        for _ in 0..20 {
            assert!(!pace.record(false, MS, 1000, MS, 1000, false));
        }
        assert!(!pace.solo());
        assert_eq!(pace.state().ns, 0.0);
        // awake, they pay: the team keeps its rounds
        for _ in 0..10 {
            assert!(!pace.record(false, MS, 1000, MS, 500, false));
        }
        assert!(!pace.solo());
    }

    #[test]
    fn a_fixed_pace_never_sends_rounds_alone() {
        let fixed = Pace::fixed();
        assert!(!fixed.record(false, MS * 100, 1, MS, 1, true));
        assert!(!fixed.solo());
    }
}
