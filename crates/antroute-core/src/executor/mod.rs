//! The iteration loop, kept apart from the solvers (argmin's solver / executor / observer split):
//! a solver only does one iteration at a time; the executor decides when to stop and who watches
//! (progress bars, convergence recorders, a live viewer).

pub(crate) mod calibrate;
pub(crate) mod cores;
pub(crate) mod pace;
pub(crate) mod team;

use crate::geom::Point;
use serde::Serialize;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

/// What one iteration of an iterative planner produced.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct IterationStats {
    /// 1-based iteration number.
    pub iteration: usize,
    /// Moves made by all ants of this iteration.
    pub steps: u64,
    /// Ants that reached the target in this iteration.
    pub arrived: usize,
    /// Shortest route of this iteration, cells.
    pub best_length_cells: Option<f64>,
    /// Mean route length of the ants that arrived, cells.
    pub mean_length_cells: Option<f64>,
    /// Shortest route found so far, cells.
    pub best_so_far_cells: Option<f64>,
}

/// An observer's answer: go on, or stop the run after this iteration.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Control {
    Continue,
    Stop,
}

/// What a route's ids stand for: the waypoint of each. A planner's state space (the lattice)
/// gives it, so that an observer reads a route the planner already holds, on demand.
pub trait Waypoints {
    /// The waypoint of id `id`, in cell units.
    fn waypoint(&self, id: usize) -> Point;
}

/// A route as an observer sees it, borrowed from the planner: waypoints, or the ids of a state
/// space's cells with the space that turns them into waypoints. Nothing is copied unless the
/// observer asks (`to_points`), so an observer that ignores it costs the colony nothing.
#[derive(Clone, Copy)]
pub struct RouteView<'a>(RouteSource<'a>);

#[derive(Clone, Copy)]
enum RouteSource<'a> {
    Points(&'a [Point]),
    Ids(&'a [u32], &'a dyn Waypoints),
}

impl<'a> RouteView<'a> {
    /// A route of waypoints.
    pub fn points(points: &'a [Point]) -> Self {
        RouteView(RouteSource::Points(points))
    }

    /// A route of ids of `space`.
    pub fn ids(ids: &'a [u32], space: &'a dyn Waypoints) -> Self {
        RouteView(RouteSource::Ids(ids, space))
    }

    /// Its number of waypoints.
    pub fn len(&self) -> usize {
        match self.0 {
            RouteSource::Points(p) => p.len(),
            RouteSource::Ids(ids, _) => ids.len(),
        }
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Waypoint `i`, start first.
    pub fn point(&self, i: usize) -> Point {
        match self.0 {
            RouteSource::Points(p) => p[i],
            RouteSource::Ids(ids, space) => space.waypoint(ids[i] as usize),
        }
    }

    /// Its waypoints, start to target, in cell units.
    pub fn to_points(&self) -> Vec<Point> {
        (0..self.len()).map(|i| self.point(i)).collect()
    }
}

/// Watches the iteration loop.
pub trait Observer {
    /// Called after an iteration (a round of work for the planners that are not iterative) with
    /// its figures and, when there is one, the best route of that iteration: the colony's
    /// shortest ant route of the iteration, the best route found so far for RRT and RRT*
    /// (a search has none until it ends).
    fn observe_iter(
        &mut self,
        stats: &IterationStats,
        best_route: Option<RouteView<'_>>,
    ) -> Control;

    /// `observe_iter` for a planner that also has a pheromone map (the colony): `pheromone` makes
    /// it on demand (one value per map cell, row-major from the lower-left), so that an observer
    /// that does not draw it costs nothing. By default the map is ignored.
    fn observe_iter_with_pheromone(
        &mut self,
        stats: &IterationStats,
        best_route: Option<RouteView<'_>>,
        pheromone: &dyn Fn() -> Option<Vec<f64>>,
    ) -> Control {
        let _ = pheromone;
        self.observe_iter(stats, best_route)
    }

    /// Called every few milliseconds while a planner's set-up, a long iteration or the colony's
    /// local improvement runs on another thread (on maps large enough for it to take that long,
    /// `beside`), so that a stop request (Ctrl-C) reaches them too.
    fn observe_setup(&mut self) -> Control {
        Control::Continue
    }

    /// Whether it may ever answer `Stop` (`NoObserver` never does): work is run beside a thread
    /// that keeps asking it (`beside`) only when it may, so that a plan nobody watches (a replan
    /// in flight) spawns no thread for it.
    fn may_stop(&self) -> bool {
        true
    }
}

/// The limits of a run that reach into its set-up: a deadline (the time limit counted from
/// the plan's start) and a stop flag that an observer may raise. Set-up work checks `spent`
/// at a coarse grain (a row of the map, a thousand search states) and gives up when it says so.
#[derive(Debug, Default)]
pub struct Budget {
    deadline: Option<Instant>,
    stopped: AtomicBool,
}

impl Budget {
    pub fn new(deadline: Option<Instant>) -> Self {
        Budget {
            deadline,
            stopped: AtomicBool::new(false),
        }
    }

    /// Asks the work under this budget to stop.
    pub fn stop(&self) {
        self.stopped.store(true, Ordering::Relaxed);
    }

    /// Why the work must end now, if it must.
    pub fn spent(&self) -> Option<Termination> {
        if self.stopped.load(Ordering::Relaxed) {
            Some(Termination::Interrupted)
        } else if self.deadline.is_some_and(|d| Instant::now() >= d) {
            Some(Termination::TimeLimit)
        } else {
            None
        }
    }
}

/// Runs `work` on a thread of its own while this one asks `observer` every few milliseconds
/// whether to stop, and stops `budget` when it says so; on this thread, unwatched, when the
/// observer never stops (`Observer::may_stop`) or the system gives no thread.
pub fn beside<T: Send>(
    work: impl FnOnce() -> T + Send,
    observer: &mut dyn Observer,
    budget: &Budget,
) -> T {
    if !observer.may_stop() {
        return work();
    }
    let me = std::thread::current();
    // taken by the thread that runs it: here, when no thread can be spawned
    let work = std::sync::Mutex::new(Some(work));
    let take = || {
        work.lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner)
            .take()
            .expect("the work runs once")
    };
    std::thread::scope(|scope| {
        let spawned = std::thread::Builder::new()
            .name("antroute-beside".into())
            .spawn_scoped(scope, || {
                let out = take()();
                me.unpark();
                out
            });
        let Ok(handle) = spawned else {
            return take()();
        };
        loop {
            if observer.observe_setup() == Control::Stop {
                budget.stop();
            }
            if handle.is_finished() {
                break;
            }
            std::thread::park_timeout(Duration::from_millis(5));
        }
        handle
            .join()
            .unwrap_or_else(|payload| std::panic::resume_unwind(payload))
    })
}

/// An observer that watches nothing.
pub struct NoObserver;

impl Observer for NoObserver {
    fn observe_iter(&mut self, _: &IterationStats, _: Option<RouteView<'_>>) -> Control {
        Control::Continue
    }

    fn may_stop(&self) -> bool {
        false
    }
}

/// When an observer is called.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ObserverMode {
    /// After every iteration.
    Always,
    /// After every n-th iteration (and the last).
    Every(usize),
    /// When the best-so-far length improves.
    NewBest,
}

/// An iterative planner: the executor calls `next_iter` until it says stop.
pub trait IterativeSolver {
    fn next_iter(&mut self) -> IterationStats;

    /// The best route of the iteration `next_iter` just did, for the observer.
    fn best_route(&self) -> Option<RouteView<'_>> {
        None
    }

    /// Its pheromone map now, for an observer that draws it (None: it has none).
    fn pheromone(&self) -> Option<Vec<f64>> {
        None
    }

    /// Whether its first iteration may last long enough (on a large space) that a stop asked
    /// for meanwhile must reach into it: the executor then runs it beside its thread.
    fn long_iterations(&self) -> bool {
        false
    }

    /// The time it needs after its last iteration (to improve its route, say): the executor
    /// ends the iterations that long before the deadline, once one ran.
    fn reserve(&self) -> Duration {
        Duration::ZERO
    }
}

/// Why a run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Termination {
    MaxIterations,
    /// The time limit passed (in the set-up, with 0 iterations, or after an iteration).
    TimeLimit,
    Interrupted,
    /// The target cannot be reached: proven before any iteration, so none ran.
    Unreachable,
}

/// Reports the work of a planner that is not iterative (a search, a sampler) to an observer in
/// rounds of `every` units (expansions, samples): round n is observed as iteration n, with the
/// units done in it as its `steps`, and the best route found so far. With a deadline (`until`),
/// the run also ends at the first round's end past it, or at once when it passed before the
/// first unit (in the world's set-up), as the executor ends an iterative run.
pub struct Rounds<'o> {
    observer: &'o mut dyn Observer,
    every: u64,
    in_round: u64,
    round: usize,
    deadline: Option<Instant>,
    stopped: Option<Termination>,
}

impl<'o> Rounds<'o> {
    /// Rounds without a deadline: the run ends by itself or when the observer says stop.
    pub fn new(observer: &'o mut dyn Observer, every: u64) -> Self {
        Self::until(observer, every, None)
    }

    /// Rounds that also end the run at `deadline` (None: never).
    pub fn until(observer: &'o mut dyn Observer, every: u64, deadline: Option<Instant>) -> Self {
        let stopped = deadline
            .is_some_and(|d| Instant::now() >= d)
            .then_some(Termination::TimeLimit);
        Rounds {
            observer,
            every: every.max(1),
            in_round: 0,
            round: 0,
            deadline,
            stopped,
        }
    }

    /// Counts one unit of work; at the end of a round shows the observer the round and the best
    /// route so far (`best`: its length in cells and waypoints, asked only then), and checks the
    /// deadline. False once the observer said stop or the deadline passed: the planner then ends
    /// its run.
    #[inline]
    pub fn tick(&mut self, best: impl FnOnce() -> Option<(f64, Vec<Point>)>) -> bool {
        if self.stopped.is_some() {
            return false;
        }
        self.in_round += 1;
        if self.in_round == self.every {
            self.report(best());
        }
        self.stopped.is_none()
    }

    #[cold]
    fn report(&mut self, best: Option<(f64, Vec<Point>)>) {
        self.round += 1;
        let length = best.as_ref().map(|b| b.0);
        let stats = IterationStats {
            iteration: self.round,
            steps: self.in_round,
            arrived: usize::from(best.is_some()),
            best_length_cells: length,
            mean_length_cells: None,
            best_so_far_cells: length,
        };
        self.in_round = 0;
        let route = best.as_ref().map(|b| RouteView::points(&b.1));
        if self.observer.observe_iter(&stats, route) == Control::Stop {
            self.stopped = Some(Termination::Interrupted);
        } else if self.deadline.is_some_and(|d| Instant::now() >= d) {
            self.stopped = Some(Termination::TimeLimit);
        }
    }

    /// Why the run was cut short: `Interrupted` when the observer stopped it, `TimeLimit` when
    /// the deadline passed; None when it ended by itself.
    pub fn termination(&self) -> Option<Termination> {
        self.stopped
    }
}

/// The deadline of a run with a time limit of `time_limit_s` seconds (None: no limit) counted
/// from `started`; a limit too large for the clock is no limit.
pub fn deadline(started: Instant, time_limit_s: Option<f64>) -> Option<Instant> {
    time_limit_s
        .and_then(|t| Duration::try_from_secs_f64(t).ok())
        .and_then(|t| started.checked_add(t))
}

/// Runs a solver for at most `max_iters` iterations and an optional wall-clock deadline.
pub struct Executor {
    pub max_iters: usize,
    /// When the run must end: checked before every iteration, so a deadline that passed during
    /// the set-up ends the run with 0 iterations; after the first, the iterations end the
    /// solver's `reserve` before it.
    pub deadline: Option<Instant>,
    pub mode: ObserverMode,
}

impl Executor {
    pub fn new(max_iters: usize) -> Self {
        Executor {
            max_iters,
            deadline: None,
            mode: ObserverMode::Always,
        }
    }

    /// Runs the loop; returns why it ended. Per-iteration figures are the solver's to keep.
    pub fn run(
        &self,
        solver: &mut (dyn IterativeSolver + Send),
        observer: &mut dyn Observer,
    ) -> Termination {
        self.run_within(solver, observer, None)
    }

    /// `run`, the solver's work under `budget`: an iteration that may be long (the first of a
    /// solver with `long_iterations`, one after an iteration of `WATCH_AFTER` or more) runs
    /// beside this thread, which keeps asking `observer` whether to stop and stops `budget`
    /// when it says so, so that the solver (which heeds the budget) ends the iteration early.
    pub fn run_within(
        &self,
        solver: &mut (dyn IterativeSolver + Send),
        observer: &mut dyn Observer,
        budget: Option<&Budget>,
    ) -> Termination {
        let mut best = f64::INFINITY;
        let mut watch = solver.long_iterations();
        for i in 0..self.max_iters {
            if let Some(deadline) = self.deadline {
                let reserve = if i == 0 {
                    Duration::ZERO
                } else {
                    solver.reserve()
                };
                if Instant::now() + reserve >= deadline {
                    return Termination::TimeLimit;
                }
            }
            // the iteration's own time, without the wait for a spawned thread to be scheduled
            // (which on a loaded machine would make every iteration after a slow one slow)
            let timed = |solver: &mut (dyn IterativeSolver + Send)| {
                let started = Instant::now();
                let stats = solver.next_iter();
                (stats, started.elapsed())
            };
            let (stats, took) = match budget {
                Some(budget) if watch => {
                    // asked first: a stop asked for since the last iteration (or during the
                    // set-up) ends the run before this one
                    if observer.observe_setup() == Control::Stop {
                        budget.stop();
                        return Termination::Interrupted;
                    }
                    let timed = beside(|| timed(&mut *solver), observer, budget);
                    if budget.spent() == Some(Termination::Interrupted) {
                        return Termination::Interrupted;
                    }
                    timed
                }
                _ => timed(&mut *solver),
            };
            watch = took >= WATCH_AFTER;
            let last = i + 1 == self.max_iters;
            let improved = stats.best_so_far_cells.is_some_and(|b| b < best);
            if improved {
                best = stats.best_so_far_cells.unwrap_or(best);
            }
            let call = match self.mode {
                ObserverMode::Always => true,
                ObserverMode::Every(n) => last || (i + 1) % n.max(1) == 0,
                ObserverMode::NewBest => improved,
            };
            if call
                && observer.observe_iter_with_pheromone(&stats, solver.best_route(), &|| {
                    solver.pheromone()
                }) == Control::Stop
                && !last
            {
                return Termination::Interrupted;
            }
        }
        Termination::MaxIterations
    }
}

/// An iteration that took at least this long makes the next one run beside the executor's
/// thread (`Executor::run_within`): the observer is then asked every few milliseconds instead
/// of once an iteration. Shorter iterations are watched between them, often enough for a stop
/// to take effect within a fraction of a second, and spawn no thread (which on a loaded machine
/// may wait tens of milliseconds to run).
pub const WATCH_AFTER: Duration = Duration::from_millis(100);

#[cfg(test)]
mod tests {
    use super::*;

    struct Counter(usize);
    impl IterativeSolver for Counter {
        fn next_iter(&mut self) -> IterationStats {
            self.0 += 1;
            IterationStats {
                iteration: self.0,
                steps: 1,
                arrived: 1,
                best_length_cells: Some(10.0),
                mean_length_cells: Some(10.0),
                best_so_far_cells: Some(100.0 / self.0.min(3) as f64),
            }
        }
    }

    struct StopAt(usize, Vec<usize>);
    impl Observer for StopAt {
        fn observe_iter(&mut self, s: &IterationStats, _: Option<RouteView<'_>>) -> Control {
            self.1.push(s.iteration);
            if s.iteration == self.0 {
                Control::Stop
            } else {
                Control::Continue
            }
        }
    }

    #[test]
    fn observer_modes_and_stop() {
        let mut obs = StopAt(4, vec![]);
        let t = Executor::new(10).run(&mut Counter(0), &mut obs);
        assert_eq!((t, obs.1), (Termination::Interrupted, vec![1, 2, 3, 4]));

        let mut ex = Executor::new(10);
        ex.mode = ObserverMode::Every(4);
        let mut obs = StopAt(0, vec![]);
        assert_eq!(
            ex.run(&mut Counter(0), &mut obs),
            Termination::MaxIterations
        );
        assert_eq!(obs.1, vec![4, 8, 10]);

        ex.mode = ObserverMode::NewBest;
        let mut obs = StopAt(0, vec![]);
        ex.run(&mut Counter(0), &mut obs);
        assert_eq!(obs.1, vec![1, 2, 3]);
    }

    #[test]
    fn rounds_report_every_n_units_with_the_best_route_and_stop_when_asked() {
        struct Seen(Vec<(usize, u64, Option<f64>, usize)>);
        impl Observer for Seen {
            fn observe_iter(&mut self, s: &IterationStats, r: Option<RouteView<'_>>) -> Control {
                self.0.push((
                    s.iteration,
                    s.steps,
                    s.best_so_far_cells,
                    r.map_or(0, |r| r.len()),
                ));
                if s.iteration == 3 {
                    Control::Stop
                } else {
                    Control::Continue
                }
            }
        }
        let mut seen = Seen(Vec::new());
        let mut rounds = Rounds::new(&mut seen, 10);
        let route = vec![Point::new(0.0, 0.0), Point::new(3.0, 4.0)];
        let mut units = 0;
        while rounds.tick(|| (units >= 15).then(|| (5.0, route.clone()))) {
            units += 1;
        }
        assert_eq!(rounds.termination(), Some(Termination::Interrupted));
        assert_eq!(units, 29);
        assert_eq!(
            seen.0,
            vec![
                (1, 10, None, 0),
                (2, 10, Some(5.0), 2),
                (3, 10, Some(5.0), 2)
            ]
        );
    }

    #[test]
    fn rounds_end_at_their_deadline_with_time_limit_and_a_stop_still_interrupts() {
        // a deadline that passed before the first unit: no unit runs
        let mut none = NoObserver;
        let mut rounds = Rounds::until(&mut none, 10, Some(Instant::now()));
        assert!(!rounds.tick(|| None));
        assert_eq!(rounds.termination(), Some(Termination::TimeLimit));
        // a deadline an hour away ends nothing; the observer's stop is still an interruption
        let mut obs = StopAt(2, vec![]);
        let far = Instant::now() + Duration::from_secs(3600);
        let mut rounds = Rounds::until(&mut obs, 10, Some(far));
        let mut units = 0;
        while rounds.tick(|| None) {
            units += 1;
        }
        assert_eq!(
            (units, rounds.termination()),
            (19, Some(Termination::Interrupted))
        );
        // a deadline that passes during the run ends it at the end of that round
        let mut rounds = Rounds::until(&mut none, 10, Some(far));
        let mut units: u64 = 0;
        while rounds.tick(|| None) {
            units += 1;
            if units == 5 {
                rounds.deadline = Some(Instant::now());
            }
        }
        assert_eq!(
            (units, rounds.termination()),
            (9, Some(Termination::TimeLimit))
        );
        assert_eq!(
            deadline(Instant::now(), Some(1e300)),
            None,
            "a limit too large for the clock is none"
        );
    }

    #[test]
    fn a_deadline_already_passed_ends_the_run_before_any_iteration() {
        let mut ex = Executor::new(10);
        ex.deadline = Some(Instant::now());
        let mut counter = Counter(0);
        assert_eq!(
            ex.run(&mut counter, &mut NoObserver),
            Termination::TimeLimit
        );
        assert_eq!(counter.0, 0);
    }

    #[test]
    fn the_iterations_end_the_solvers_reserve_before_the_deadline_after_the_first() {
        struct Reserving(usize);
        impl IterativeSolver for Reserving {
            fn next_iter(&mut self) -> IterationStats {
                self.0 += 1;
                Counter(self.0 - 1).next_iter()
            }
            fn reserve(&self) -> Duration {
                Duration::from_secs(3600)
            }
        }
        let mut ex = Executor::new(10);
        ex.deadline = Some(Instant::now() + Duration::from_secs(60));
        let mut solver = Reserving(0);
        assert_eq!(ex.run(&mut solver, &mut NoObserver), Termination::TimeLimit);
        assert_eq!(solver.0, 1);
    }

    #[test]
    fn a_stop_asked_during_a_long_iteration_reaches_it_and_ends_the_run() {
        // the solver heeds the budget, as the colony's ants do; the observer says stop at once
        struct UntilStopped<'b>(&'b Budget, usize);
        impl IterativeSolver for UntilStopped<'_> {
            fn next_iter(&mut self) -> IterationStats {
                self.1 += 1;
                let started = Instant::now();
                while self.0.spent().is_none() && started.elapsed() < Duration::from_secs(60) {
                    std::thread::sleep(Duration::from_millis(1));
                }
                Counter(0).next_iter()
            }
            fn long_iterations(&self) -> bool {
                true
            }
        }
        // goes on when asked before the iteration, stops when asked during it
        struct StopDuring(usize);
        impl Observer for StopDuring {
            fn observe_iter(&mut self, _: &IterationStats, _: Option<RouteView<'_>>) -> Control {
                Control::Continue
            }
            fn observe_setup(&mut self) -> Control {
                self.0 += 1;
                if self.0 > 1 {
                    Control::Stop
                } else {
                    Control::Continue
                }
            }
        }
        let budget = Budget::new(None);
        let mut solver = UntilStopped(&budget, 0);
        let started = Instant::now();
        let ended = Executor::new(10).run_within(&mut solver, &mut StopDuring(0), Some(&budget));
        assert_eq!((ended, solver.1), (Termination::Interrupted, 1));
        // a stop asked for before the first iteration ends the run before it
        let budget = Budget::new(None);
        let mut solver = UntilStopped(&budget, 0);
        let ended = Executor::new(10).run_within(&mut solver, &mut StopDuring(1), Some(&budget));
        assert_eq!((ended, solver.1), (Termination::Interrupted, 0));
        assert!(started.elapsed() < Duration::from_secs(30));
    }

    #[test]
    fn a_budget_is_spent_at_its_deadline_or_when_stopped() {
        assert_eq!(Budget::new(None).spent(), None);
        assert_eq!(
            Budget::new(Some(Instant::now())).spent(),
            Some(Termination::TimeLimit)
        );
        let b = Budget::new(None);
        b.stop();
        assert_eq!(b.spent(), Some(Termination::Interrupted));
    }
}
