//! A fork-join team for the colony's iterations: helper threads that live for a whole run and
//! spin between iterations, so that an iteration lasting a fraction of a millisecond is not spent
//! waking sleeping threads (a rayon dispatch per iteration gave 1.2-1.45x on two cores).
//!
//! `Team::run` posts one job per helper, bumps the epoch, runs its own share and waits until
//! every helper has reported the epoch done; only then does it return, so the data a job points
//! to outlives every use of it.
//!
//! The main thread never waits for a helper that has not started its share: once its own share
//! is done it claims every share no helper has claimed yet and runs it itself (`claims`), so a
//! helper that is descheduled, asleep or not yet spawned costs nothing; one descheduled in the
//! middle of its share must be waited for (its share is its own until it reports it done), and
//! after such a wait the rounds run on the main thread alone for a while (`pace::Pace`), since
//! the machine is then busier than the calibration saw.
//!
//! A waiting thread spins for `SPIN_FOR`, then sleeps on a condition variable until it is
//! woken. Spinning alone (it once yielded after 16,384 spins) left a helper and the main thread
//! on one core now and then, each spinning while the other waited for its time slice: plans on
//! two threads took 10 times as long as on one in half the runs, and 50 times pinned to one
//! core. A sleeping thread gives its core up, and is woken on an idle one.

use super::cores::cores;
use super::pace::{LAG_FLOOR, Pace};
use std::panic::{AssertUnwindSafe, catch_unwind, resume_unwind};
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::sync::{Arc, Condvar, Mutex, PoisonError};
use std::time::{Duration, Instant};

/// Epoch that tells the helpers to leave.
const STOP: u64 = u64::MAX;
/// How long a waiting thread spins before it sleeps: longer than the main thread's work
/// between two iterations on the maps that are walked on several threads, so that helpers
/// sleep only when the colony is done or the threads share a core.
const SPIN_FOR: Duration = Duration::from_micros(200);

/// A share of work for a helper: the task of the current `run`, its lifetime erased.
#[derive(Clone, Copy)]
struct Job(*const (dyn Fn(usize) + Sync + 'static));

// SAFETY: the task is `Sync`, so calling it from another thread is allowed; the pointer is only
// dereferenced while `Team::run`, which owns the task, waits for the helper to finish.
unsafe impl Send for Job {}

/// State shared by the main thread and the helpers.
pub(crate) struct Team {
    epoch: AtomicU64,
    /// The task of the current epoch.
    job: Mutex<Option<Job>>,
    /// Per helper h, the last epoch whose share h + 1 was claimed, by the helper or by the main
    /// thread (`fetch_max`: whoever raises it to the epoch runs the share).
    claims: Vec<Claim>,
    done: Vec<AtomicU64>,
    failed: AtomicBool,
    /// Threads asleep, or about to sleep, in `wait_until`.
    sleepers: AtomicUsize,
    sleep: Mutex<()>,
    wake: Condvar,
    /// `SPIN_FOR`, or nothing when the process may use fewer cores than the team has threads
    /// (spinning then only holds the core that the awaited thread needs).
    spin_for: Duration,
    /// Per helper, whether a thread serves it: `run` hands share h + 1 to whoever serves h, and
    /// two threads serving one would both take a `&mut` to it (and one could report the share
    /// done while the other still runs the task). `serve` refuses a second.
    served: Vec<AtomicBool>,
    /// Whether a `run` is under way: two at once would mix their jobs and epochs, and one could
    /// return while a helper still runs its task. `run` refuses a second.
    running: AtomicBool,
    /// Whether the helpers keep up: when not, rounds run on the main thread alone.
    pace: &'static Pace,
    /// Shares the main thread ran for a helper that had not started them.
    taken_over: AtomicUsize,
    /// The last round (`judge`).
    last: Mutex<Option<Round>>,
}

/// How a round went: alone or not, its time, the main thread's own share's time and how long
/// it then waited for the helpers.
#[derive(Clone, Copy)]
struct Round {
    solo: bool,
    took: Duration,
    own: Duration,
    waited: Duration,
}

/// A claim counter on a cache line of its own (the helpers and the main thread race for it).
#[repr(align(128))]
struct Claim(AtomicU64);

/// `*mut T` that may be shared with the helpers: each dereferences a different element.
struct Shares<T>(*mut T);

// SAFETY: helpers only reach disjoint elements through it (see `Team::run`), and T: Send.
unsafe impl<T: Send> Sync for Shares<T> {}

impl<T> Shares<T> {
    /// # Safety
    /// `i` is within the slice, and no one else holds a reference to element `i`.
    #[allow(clippy::mut_from_ref)]
    unsafe fn get(&self, i: usize) -> &mut T {
        // SAFETY: as the caller guarantees
        unsafe { &mut *self.0.add(i) }
    }
}

impl Team {
    /// A team of `helpers` helper threads (to be served: `serve`) that shares the process's pace.
    #[cfg(test)]
    pub(crate) fn new(helpers: usize) -> Self {
        Team::with_pace(helpers, Pace::global())
    }

    /// A team of `helpers` helper threads whose rounds follow `pace`.
    pub(crate) fn with_pace(helpers: usize, pace: &'static Pace) -> Self {
        Team {
            epoch: AtomicU64::new(0),
            job: Mutex::new(None),
            claims: (0..helpers).map(|_| Claim(AtomicU64::new(0))).collect(),
            done: (0..helpers).map(|_| AtomicU64::new(0)).collect(),
            failed: AtomicBool::new(false),
            sleepers: AtomicUsize::new(0),
            sleep: Mutex::new(()),
            wake: Condvar::new(),
            spin_for: if cores() > helpers {
                SPIN_FOR
            } else {
                Duration::ZERO
            },
            served: (0..helpers).map(|_| AtomicBool::new(false)).collect(),
            running: AtomicBool::new(false),
            pace,
            taken_over: AtomicUsize::new(0),
            last: Mutex::new(None),
        }
    }

    /// Tells the pace how the last `run` went, a round of `units` units of work of which this
    /// thread's own share did `own_units` (a round of dynamically shared work, as the colony's
    /// ants are; rounds of other kinds are not comparable and are not told): true when the
    /// next rounds run alone.
    pub(crate) fn judge(&self, units: u64, own_units: u64) -> bool {
        let Some(round) = self
            .last
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .take()
        else {
            return false;
        };
        let lagged = round.waited > round.own + LAG_FLOOR;
        self.pace
            .record(round.solo, round.took, units, round.own, own_units, lagged)
    }

    /// Shares the main thread ran for a helper that had not started them, so far.
    #[cfg(test)]
    pub(crate) fn taken_over(&self) -> usize {
        self.taken_over.load(Ordering::Relaxed)
    }

    /// Whether share `h` + 1 of `epoch` is still to be run, claiming it if so.
    fn claim(&self, h: usize, epoch: u64) -> bool {
        self.claims[h].0.fetch_max(epoch, Ordering::AcqRel) < epoch
    }

    /// Returns once `ready` holds: spins for `spin_for`, then sleeps until `signal` wakes it.
    /// `ready` must read with `SeqCst` what the signalling thread stores with `SeqCst` before
    /// it calls `signal`.
    fn wait_until(&self, ready: impl Fn() -> bool) {
        let started = Instant::now();
        let mut spins = 0u32;
        while !ready() {
            std::hint::spin_loop();
            spins = spins.wrapping_add(1);
            if spins.is_multiple_of(64) && started.elapsed() >= self.spin_for {
                // Counted before `ready` is read again: either `signal` sees the count (and
                // takes the lock to wake this thread, which checks `ready` under the lock before
                // it sleeps), or this thread's next read of `ready` comes after the store that
                // preceded `signal`'s read in the single order of SeqCst operations.
                self.sleepers.fetch_add(1, Ordering::SeqCst);
                let mut guard = self.sleep.lock().unwrap_or_else(PoisonError::into_inner);
                while !ready() {
                    guard = self
                        .wake
                        .wait(guard)
                        .unwrap_or_else(PoisonError::into_inner);
                }
                drop(guard);
                self.sleepers.fetch_sub(1, Ordering::SeqCst);
                return;
            }
        }
    }

    /// Wakes the threads asleep in `wait_until`; call after a `SeqCst` store they wait for.
    fn signal(&self) {
        if self.sleepers.load(Ordering::SeqCst) > 0 {
            let _guard = self.sleep.lock().unwrap_or_else(PoisonError::into_inner);
            self.wake.notify_all();
        }
    }

    pub(crate) fn helpers(&self) -> usize {
        self.done.len()
    }

    /// `data` cut into one share per thread of the team, in order (the last may be empty), and
    /// the length of a share: share i starts at i times that length.
    pub(crate) fn shares<'a, T>(&self, data: &'a mut [T]) -> (usize, Vec<&'a mut [T]>) {
        let n = self.helpers() + 1;
        let chunk = data.len().div_ceil(n).max(1);
        let mut parts: Vec<&mut [T]> = data.chunks_mut(chunk).collect();
        parts.resize_with(n, || &mut []);
        (chunk, parts)
    }

    /// The loop of helper `h` (0-based): waits for an epoch, runs its share, reports it done;
    /// returns on `stop`. Panics if `h` is not a helper of the team or another thread serves it
    /// (what `run`'s unsafe sharing relies on, checked here where it enters).
    pub(crate) fn serve(&self, h: usize) {
        assert!(
            h < self.helpers(),
            "helper {h} of a team of {}",
            self.helpers()
        );
        assert!(
            !self.served[h].swap(true, Ordering::AcqRel),
            "helper {h} is served by another thread"
        );
        let mut seen = 0;
        loop {
            self.wait_until(|| self.epoch.load(Ordering::SeqCst) != seen);
            let epoch = self.epoch.load(Ordering::SeqCst);
            if epoch == STOP {
                return;
            }
            seen = epoch;
            // the main thread ran the share itself (this helper came late): nothing to report,
            // and the main thread does not wait for it
            if !self.claim(h, epoch) {
                continue;
            }
            let job = *self.job.lock().unwrap_or_else(PoisonError::into_inner);
            if let Some(Job(task)) = job {
                // SAFETY: `run` posted this task before this epoch and, since this helper
                // claimed the share, waits for `done[h]` before it returns (and posts the
                // next), so the task is alive
                let task = unsafe { &*task };
                if catch_unwind(AssertUnwindSafe(|| task(h + 1))).is_err() {
                    self.failed.store(true, Ordering::Release);
                }
            }
            self.done[h].store(epoch, Ordering::SeqCst);
            self.signal();
        }
    }

    /// Tells the helpers to leave once they finish (call after the last `run`, or hold a
    /// `StopOnDrop`).
    pub(crate) fn stop(&self) {
        self.epoch.store(STOP, Ordering::SeqCst);
        self.signal();
    }

    /// Calls `work(shared, &mut own[i], i)` for every i: share 0 on this thread, share h + 1 on
    /// helper h, or on this thread when helper h has not started it by the time share 0 is done,
    /// or all on this thread while the pace says the helpers lag (`pace::Pace::solo`). Returns
    /// when all are done; panics if a share panicked.
    pub(crate) fn run<S: Sync, T: Send>(
        &self,
        shared: &S,
        own: &mut [T],
        work: impl Fn(&S, &mut T, usize) + Sync,
    ) {
        assert_eq!(own.len(), self.helpers() + 1, "one share per thread");
        assert!(
            !self.running.swap(true, Ordering::Acquire),
            "a team runs one job at a time"
        );
        // cleared however this call ends, a panic included
        struct Running<'a>(&'a AtomicBool);
        impl Drop for Running<'_> {
            fn drop(&mut self) {
                self.0.store(false, Ordering::Release);
            }
        }
        let _running = Running(&self.running);
        let shares = Shares(own.as_mut_ptr());
        // SAFETY: index i is given to exactly one thread (the one that claims it: 0 is this
        // one's, h + 1 helper h's or this one's) and `own` stays borrowed by this call until all
        // are done, so the `&mut` are disjoint and live
        let task = |i: usize| work(shared, unsafe { shares.get(i) }, i);
        // only this thread writes the epoch
        let epoch = self.epoch.load(Ordering::Relaxed);
        assert!(epoch < STOP - 1, "the team was stopped");
        let epoch = epoch + 1;
        let started = Instant::now();
        if self.pace.solo() {
            // the helpers lagged lately: all shares here, in order (each is a function of its
            // index alone, so the result is the same); the helpers are not woken
            for i in 0..=self.helpers() {
                task(i);
            }
            let took = started.elapsed();
            *self.last.lock().unwrap_or_else(PoisonError::into_inner) = Some(Round {
                solo: true,
                took,
                own: took,
                waited: Duration::ZERO,
            });
            return;
        }
        let task: &(dyn Fn(usize) + Sync) = &task;
        // SAFETY: only the lifetime is erased; a helper uses the task only after it claimed its
        // share and before it reports this epoch done, and this function does not return (nor
        // unwind) before every claimed share is reported done
        let task: *const (dyn Fn(usize) + Sync + 'static) = unsafe { std::mem::transmute(task) };
        *self.job.lock().unwrap_or_else(PoisonError::into_inner) = Some(Job(task));
        self.epoch.store(epoch, Ordering::SeqCst);
        self.signal();
        // SAFETY: as for the helpers' shares
        let mut failure = catch_unwind(AssertUnwindSafe(|| unsafe { (*task)(0) })).err();
        let own_took = started.elapsed();
        let mut waited = Duration::ZERO;
        for (h, done) in self.done.iter().enumerate() {
            if self.claim(h, epoch) {
                // not started: run here rather than wait for a helper that may be off its core
                self.taken_over.fetch_add(1, Ordering::Relaxed);
                // SAFETY: as for the helpers' shares (this thread claimed share h + 1)
                let ran = catch_unwind(AssertUnwindSafe(|| unsafe { (*task)(h + 1) }));
                if let Err(payload) = ran {
                    failure.get_or_insert(payload);
                }
            } else {
                let from = Instant::now();
                self.wait_until(|| done.load(Ordering::SeqCst) == epoch);
                waited += from.elapsed();
            }
        }
        *self.last.lock().unwrap_or_else(PoisonError::into_inner) = Some(Round {
            solo: false,
            took: started.elapsed(),
            own: own_took,
            waited,
        });
        if let Some(payload) = failure {
            resume_unwind(payload);
        }
        assert!(
            !self.failed.load(Ordering::Acquire),
            "a helper thread of the colony panicked"
        );
    }
}

/// Runs `body` on this thread beside a team of at most `helpers` helper threads: as many as
/// the system gives. A spawn that fails (for want of memory or of threads) stops the helpers
/// started so far, and the team is formed again of as many as did start; `body` gets the team
/// (None when not one helper could be had); its helpers are told to leave when it returns.
pub(crate) fn with_team<R>(helpers: usize, body: impl FnOnce(Option<Arc<Team>>) -> R) -> R {
    with_team_of(helpers, None, Pace::global(), body)
}

/// `with_team`, the helpers' stacks of `stack` bytes (None: the default), the team's rounds
/// following `pace`.
pub(crate) fn with_team_of<R>(
    helpers: usize,
    stack: Option<usize>,
    pace: &'static Pace,
    body: impl FnOnce(Option<Arc<Team>>) -> R,
) -> R {
    let mut body = Some(body);
    let mut want = helpers;
    loop {
        if want == 0 {
            return body.take().expect("the body runs once")(None);
        }
        let team = Arc::new(Team::with_pace(want, pace));
        // whatever ends this (a failed spawn, a panic), the helpers that started leave. They are
        // not joined: a helper asleep at the end is woken to leave, and on a busy machine may
        // wait milliseconds for a core, which the plan need not wait for; once told to leave it
        // touches no task again (a task is only run by a helper that claimed its share, for
        // which `run` waited)
        let stop = StopOnDrop(&team);
        let mut started = want;
        for h in 0..want {
            let serving = Arc::clone(&team);
            let mut builder = std::thread::Builder::new().name(format!("antroute-helper-{h}"));
            if let Some(bytes) = stack {
                builder = builder.stack_size(bytes);
            }
            if builder.spawn(move || serving.serve(h)).is_err() {
                started = h;
                break;
            }
        }
        if started == want {
            let out = body.take().expect("the body runs once")(Some(team.clone()));
            drop(stop);
            return out;
        }
        drop(stop);
        want = started;
    }
}

/// Tells a team's helpers to leave when dropped, however the scope that holds it ends (a panic
/// included).
pub(crate) struct StopOnDrop<'a>(pub(crate) &'a Team);

impl Drop for StopOnDrop<'_> {
    fn drop(&mut self) {
        self.0.stop();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn with_team(helpers: usize, f: impl FnOnce(&Team)) {
        let team = Team::with_pace(helpers, own_pace());
        std::thread::scope(|s| {
            for h in 0..helpers {
                let team = &team;
                s.spawn(move || team.serve(h));
            }
            // a failing `f` fails the test instead of hanging it
            let _stop = StopOnDrop(&team);
            f(&team);
        });
    }

    /// A pace of this test's own (teams of other tests lag or not).
    fn own_pace() -> &'static Pace {
        Box::leak(Box::new(Pace::new(
            Duration::from_secs(3600),
            Duration::from_secs(3600),
        )))
    }

    /// Items 0..n shared out dynamically, as the colony's ants are: each share takes the next
    /// items in chunks of 4 and keeps (item, value) of each; share 1 stalls `stall` after its
    /// first chunk when a helper runs it.
    fn dynamic(
        team: &Team,
        n: usize,
        stall: Duration,
        main: std::thread::ThreadId,
    ) -> Vec<Vec<(usize, u64)>> {
        let next = AtomicUsize::new(0);
        let mut kept: Vec<Vec<(usize, u64)>> = vec![Vec::new(); team.helpers() + 1];
        team.run(&next, &mut kept, |next, kept, i| {
            kept.clear();
            loop {
                let first = next.fetch_add(4, Ordering::Relaxed);
                if first >= n {
                    return;
                }
                for item in first..(first + 4).min(n) {
                    kept.push((item, (item as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15)));
                }
                if i == 1 && std::thread::current().id() != main {
                    std::thread::sleep(stall);
                }
            }
        });
        kept
    }

    /// The kept values in item order.
    fn gathered(kept: &[Vec<(usize, u64)>]) -> Vec<(usize, u64)> {
        let mut all: Vec<(usize, u64)> = kept.iter().flatten().copied().collect();
        all.sort_unstable();
        all
    }

    #[test]
    fn a_share_no_helper_started_runs_on_the_main_thread_which_does_not_wait_for_it() {
        let team = Team::with_pace(1, own_pace());
        let main = std::thread::current().id();
        let (release, gate) = std::sync::mpsc::channel::<()>();
        std::thread::scope(|s| {
            let t = &team;
            // the helper is held back until the main thread's rounds are done
            s.spawn(move || {
                let _ = gate.recv();
                t.serve(0);
            });
            let _stop = StopOnDrop(t);
            let mut ran_on = vec![None; 2];
            team.run(&(), &mut ran_on, |_, r, _| {
                *r = Some(std::thread::current().id())
            });
            assert_eq!(ran_on, vec![Some(main), Some(main)]);
            let alone = gathered(&dynamic(&team, 100, Duration::ZERO, main));
            assert_eq!(team.taken_over(), 2);
            release.send(()).expect("the helper waits");
            // with the helper serving, the result is the same
            let together = (0..20)
                .map(|_| gathered(&dynamic(&team, 100, Duration::ZERO, main)))
                .collect::<Vec<_>>();
            assert!(together.iter().all(|t| *t == alone));
            let expected: Vec<(usize, u64)> = (0..100)
                .map(|i| (i, (i as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15)))
                .collect();
            assert_eq!(alone, expected);
        });
    }

    #[test]
    fn a_helper_stalled_in_its_share_sends_the_next_rounds_to_the_main_thread_alone() {
        let pace = own_pace();
        let team = Team::with_pace(1, pace);
        let main = std::thread::current().id();
        std::thread::scope(|s| {
            let t = &team;
            s.spawn(move || t.serve(0));
            let _stop = StopOnDrop(t);
            let expected = gathered(&dynamic(&team, 400, Duration::ZERO, main));
            // wait until the helper serves: the stalled round must have it take a chunk
            let helped = loop {
                let kept = dynamic(&team, 400, Duration::ZERO, main);
                if !kept[1].is_empty() {
                    break kept;
                }
                std::thread::yield_now();
            };
            assert_eq!(gathered(&helped), expected);
            assert!(!pace.solo(), "no lag yet");
            // the helper stalls for 200 ms after its first chunk while the main thread takes
            // the rest in microseconds: a lag, whatever the machine's load
            let stalled = loop {
                let kept = dynamic(&team, 400, Duration::from_millis(200), main);
                let lagged = team.judge(400, kept[0].len() as u64);
                if !kept[1].is_empty() {
                    assert!(lagged, "a helper that stalled 200 ms is a lag");
                    break kept;
                }
            };
            assert_eq!(gathered(&stalled), expected);
            assert_eq!(pace.lags(), 1);
            // the next rounds run on this thread alone, with the same result
            for _ in 0..5 {
                let kept = dynamic(&team, 400, Duration::from_millis(200), main);
                assert_eq!(kept[1], vec![], "a round alone left items to share 1");
                assert_eq!(gathered(&kept), expected);
            }
            assert!(pace.solo_rounds() >= 5);
        });
    }

    #[test]
    fn a_team_the_system_gives_no_thread_for_runs_its_body_alone_and_one_it_gives_runs_all() {
        // a stack larger than the address space: every spawn fails
        let alone = with_team_of(3, Some(1 << 50), Pace::global(), |team| {
            team.map(|t| t.helpers())
        });
        assert_eq!(alone, None);
        let mut v = vec![0u32; 4];
        let helpers = super::with_team(3, |team| {
            let team = team.expect("three helpers");
            team.run(&(), &mut v, |_, x, i| *x = i as u32 + 1);
            team.helpers()
        });
        assert_eq!((helpers, v), (3, vec![1, 2, 3, 4]));
    }

    #[test]
    fn every_share_runs_once_per_run_on_its_own_element() {
        with_team(3, |team| {
            let mut counts = vec![0u64; 4];
            let base = 10u64;
            for _ in 0..1000 {
                team.run(&base, &mut counts, |b, c, i| *c += b + i as u64);
            }
            assert_eq!(counts, vec![10_000, 11_000, 12_000, 13_000]);
        });
    }

    #[test]
    fn helpers_asleep_between_runs_are_woken_for_the_next() {
        with_team(2, |team| {
            let mut counts = vec![0u64; 3];
            for round in 0..20u64 {
                // longer than SPIN_FOR: the helpers fall asleep before the next run
                std::thread::sleep(SPIN_FOR * 3);
                team.run(&round, &mut counts, |r, c, i| {
                    if i == 0 && r % 2 == 0 {
                        // the main thread finishes last: it waits for nothing
                        std::thread::sleep(SPIN_FOR * 2);
                    }
                    *c += 1;
                });
            }
            assert_eq!(counts, vec![20, 20, 20]);
        });
    }

    #[test]
    fn the_main_thread_asleep_on_a_slow_helper_is_woken() {
        with_team(1, |team| {
            let mut v = vec![0u32; 2];
            team.run(&(), &mut v, |_, x, i| {
                if i == 1 {
                    std::thread::sleep(SPIN_FOR * 5);
                }
                *x = i as u32 + 1;
            });
            assert_eq!(v, vec![1, 2]);
        });
    }

    #[test]
    fn shares_cover_the_data_in_order_one_per_thread() {
        let team = Team::new(2);
        let mut data: Vec<u32> = (0..10).collect();
        let (chunk, parts) = team.shares(&mut data);
        assert_eq!(chunk, 4);
        let lens: Vec<usize> = parts.iter().map(|p| p.len()).collect();
        assert_eq!(lens, vec![4, 4, 2]);
        assert_eq!(parts[2][0], 8);
        let mut few = [1u8];
        let (_, parts) = team.shares(&mut few);
        assert_eq!(
            parts.iter().map(|p| p.len()).collect::<Vec<_>>(),
            vec![1, 0, 0]
        );
    }

    #[test]
    fn a_helper_served_twice_or_out_of_range_is_refused() {
        let team = Team::new(1);
        std::thread::scope(|s| {
            let t = &team;
            s.spawn(move || t.serve(0));
            // wait until the first thread holds helper 0
            while !team.served[0].load(Ordering::Acquire) {
                std::thread::yield_now();
            }
            let _stop = StopOnDrop(t);
            let twice = catch_unwind(AssertUnwindSafe(|| t.serve(0)));
            assert!(twice.is_err(), "a second thread served helper 0");
            let outside = catch_unwind(AssertUnwindSafe(|| t.serve(1)));
            assert!(outside.is_err(), "helper 1 of a team of 1 was served");
            let mut v = vec![0u32; 2];
            t.run(&(), &mut v, |_, x, i| *x = i as u32 + 1);
            assert_eq!(v, vec![1, 2]);
        });
    }

    #[test]
    fn a_run_inside_a_run_and_a_run_after_stop_are_refused() {
        with_team(1, |team| {
            let mut v = vec![0u32; 2];
            let nested = catch_unwind(AssertUnwindSafe(|| {
                team.run(&(), &mut v, |_, _, i| {
                    if i == 0 {
                        let mut w = vec![0u32; 2];
                        team.run(&(), &mut w, |_, _, _| {});
                    }
                })
            }));
            assert!(nested.is_err());
            // the refused run left the team usable
            team.run(&(), &mut v, |_, x, i| *x = i as u32 + 5);
            assert_eq!(v, vec![5, 6]);
            team.stop();
            let after = catch_unwind(AssertUnwindSafe(|| team.run(&(), &mut v, |_, _, _| {})));
            assert!(after.is_err());
        });
    }

    #[test]
    fn a_panicking_share_panics_the_caller_after_all_are_done() {
        with_team(1, |team| {
            let mut v = vec![0u32; 2];
            let r = catch_unwind(AssertUnwindSafe(|| {
                team.run(&(), &mut v, |_, x, i| {
                    if i == 1 {
                        panic!("share 1 fails");
                    }
                    *x = 7;
                })
            }));
            assert!(r.is_err());
            assert_eq!(v[0], 7);
        });
    }
}
