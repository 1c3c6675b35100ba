//! A fork-join team for the colony's iterations: helper threads that live for a whole run and
//! spin between iterations, so that an iteration lasting a fraction of a millisecond is not spent
//! waking sleeping threads (a rayon dispatch per iteration gave 1.2-1.45x on two cores).
//!
//! `Team::run` posts one job per helper, bumps the epoch, runs its own share and waits until
//! every helper has reported the epoch done; only then does it return, so the data a job points
//! to outlives every use of it.

use std::panic::{AssertUnwindSafe, catch_unwind, resume_unwind};
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

/// Epoch that tells the helpers to leave.
const STOP: u64 = u64::MAX;
/// Spins before a waiting thread starts yielding its core to others.
const SPINS: u32 = 1 << 14;

/// A share of work for a helper: the task of the current `run`, its lifetime erased.
struct Job(*const (dyn Fn(usize) + Sync + 'static));

// SAFETY: the task is `Sync`, so calling it from another thread is allowed; the pointer is only
// dereferenced while `Team::run`, which owns the task, waits for the helper to finish.
unsafe impl Send for Job {}

/// State shared by the main thread and the helpers.
pub(crate) struct Team {
    epoch: AtomicU64,
    jobs: Vec<Mutex<Option<Job>>>,
    done: Vec<AtomicU64>,
    failed: AtomicBool,
}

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
    pub(crate) fn new(helpers: usize) -> Self {
        Team {
            epoch: AtomicU64::new(0),
            jobs: (0..helpers).map(|_| Mutex::new(None)).collect(),
            done: (0..helpers).map(|_| AtomicU64::new(0)).collect(),
            failed: AtomicBool::new(false),
        }
    }

    pub(crate) fn helpers(&self) -> usize {
        self.jobs.len()
    }

    /// The loop of helper `h` (0-based): waits for an epoch, runs its share, reports it done;
    /// returns on `stop`.
    pub(crate) fn serve(&self, h: usize) {
        let mut seen = 0;
        loop {
            let mut epoch = self.epoch.load(Ordering::Acquire);
            let mut spins = 0;
            while epoch == seen {
                pause(&mut spins);
                epoch = self.epoch.load(Ordering::Acquire);
            }
            if epoch == STOP {
                return;
            }
            seen = epoch;
            let job = self.jobs[h].lock().map_or(None, |mut j| j.take());
            if let Some(Job(task)) = job {
                // SAFETY: `run` posted this task for this epoch and waits for `done[h]` before it
                // returns, so the task is alive
                let task = unsafe { &*task };
                if catch_unwind(AssertUnwindSafe(|| task(h + 1))).is_err() {
                    self.failed.store(true, Ordering::Release);
                }
            }
            self.done[h].store(epoch, Ordering::Release);
        }
    }

    /// Tells the helpers to leave once they finish (call after the last `run`).
    pub(crate) fn stop(&self) {
        self.epoch.store(STOP, Ordering::Release);
    }

    /// Calls `work(shared, &mut own[i], i)` for every i: share 0 on this thread, share h + 1 on
    /// helper h. Returns when all are done; panics if a share panicked.
    pub(crate) fn run<S: Sync, T: Send>(
        &self,
        shared: &S,
        own: &mut [T],
        work: impl Fn(&S, &mut T, usize) + Sync,
    ) {
        assert_eq!(own.len(), self.helpers() + 1, "one share per thread");
        let shares = Shares(own.as_mut_ptr());
        // SAFETY: index i is given to exactly one thread (0 here, h + 1 to helper h) and `own`
        // stays borrowed by this call until all are done, so the `&mut` are disjoint and live
        let task = |i: usize| work(shared, unsafe { shares.get(i) }, i);
        let task: &(dyn Fn(usize) + Sync) = &task;
        // SAFETY: only the lifetime is erased; the helpers use the task only before they report
        // this epoch done, and this function does not return (nor unwind) before that
        let task: *const (dyn Fn(usize) + Sync + 'static) = unsafe { std::mem::transmute(task) };
        for job in &self.jobs {
            *job.lock().unwrap_or_else(|e| e.into_inner()) = Some(Job(task));
        }
        // only this thread writes the epoch
        let epoch = self.epoch.load(Ordering::Relaxed) + 1;
        self.epoch.store(epoch, Ordering::Release);
        // SAFETY: as for the helpers' shares
        let mine = catch_unwind(AssertUnwindSafe(|| unsafe { (*task)(0) }));
        for done in &self.done {
            let mut spins = 0;
            while done.load(Ordering::Acquire) != epoch {
                pause(&mut spins);
            }
        }
        if let Err(payload) = mine {
            resume_unwind(payload);
        }
        assert!(
            !self.failed.load(Ordering::Acquire),
            "a helper thread of the colony panicked"
        );
    }
}

/// One round of waiting: spin first, then let other threads have the core.
fn pause(spins: &mut u32) {
    if *spins < SPINS {
        *spins += 1;
        std::hint::spin_loop();
    } else {
        std::thread::yield_now();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn with_team(helpers: usize, f: impl FnOnce(&Team)) {
        let team = Team::new(helpers);
        std::thread::scope(|s| {
            for h in 0..helpers {
                let team = &team;
                s.spawn(move || team.serve(h));
            }
            f(&team);
            team.stop();
        });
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
