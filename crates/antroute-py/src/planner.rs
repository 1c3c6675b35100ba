//! Bindings of `antroute_core::planner`: extract the arguments, release the GIL, run the engine,
//! convert back. Progress callbacks and Ctrl-C are served by an observer that briefly re-takes it.

use crate::errors::{from_panic, to_py};
use crate::scenario::PyScenario;
use antroute_core::executor::{
    Budget, Control, IterationStats, Observer, RouteView, Termination, beside,
};
use antroute_core::geom::Point;
use antroute_core::planner;
use pyo3::prelude::*;
use pyo3::types::PyBytes;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::time::{Duration, Instant};

/// Maps of at least this many cells make their world on a thread of its own, while the calling
/// thread checks for Ctrl-C (a smaller map's takes a few milliseconds at most).
const SETUP_BESIDE_CELLS: u32 = 128 * 128;

/// How often the observer takes the GIL to report progress and check for Ctrl-C.
const POLL: Duration = Duration::from_millis(50);

pub(crate) struct PyObserver {
    progress: Option<Py<PyAny>>,
    live: Option<Live>,
    total: usize,
    last: Instant,
    error: Option<PyErr>,
}

/// A live viewer's callback (`plan(..., live=...)`): called at most every `every` (and after the
/// last iteration) as `live(iterations, route, best_route, pheromone)` with the figures of every
/// iteration since its last call (a dict each, the keys `_core.ITERATION_FIELDS`), the last iteration's best route, the best route seen so far
/// and, when asked for, the pheromone map as float64 bytes. It returns False to stop the run,
/// which then ends as `interrupted` with the best route found until then.
struct Live {
    callback: Py<PyAny>,
    every: Duration,
    pheromone: bool,
    last: Instant,
    /// the iterations not shown yet
    pending: Vec<IterationStats>,
    /// the shortest iteration route seen so far: length in cells and waypoints
    best: Option<(f64, Vec<Point>)>,
}

type Xy = Vec<(f64, f64)>;

fn xy(points: &[Point]) -> Xy {
    points.iter().map(|p| (p.x, p.y)).collect()
}

impl Live {
    /// Shows the pending iterations when due (always when `force`); false when the callback
    /// asked to stop, an error when it raised.
    fn show(
        &mut self,
        force: bool,
        route: Option<RouteView<'_>>,
        pheromone: &dyn Fn() -> Option<Vec<f64>>,
    ) -> PyResult<bool> {
        if self.last.elapsed() < self.every && !force {
            return Ok(true);
        }
        self.last = Instant::now();
        let route = route.map(|r| xy(&r.to_points()));
        let tau = if self.pheromone { pheromone() } else { None };
        let pending = std::mem::take(&mut self.pending);
        Python::attach(|py| {
            py.check_signals()?;
            // each row as the dict of its fields (`_core.ITERATION_FIELDS`)
            let rows = pending
                .iter()
                .map(|s| crate::pyobject::to_object(py, s))
                .collect::<PyResult<Vec<_>>>()?;
            let best = self.best.as_ref().map(|b| xy(&b.1));
            let tau = tau.map(|t| {
                let bytes: Vec<u8> = t.iter().flat_map(|v| v.to_ne_bytes()).collect();
                PyBytes::new(py, &bytes)
            });
            let answer = self.callback.call1(py, (rows, route, best, tau))?;
            // only an explicit False stops: a callback returning None goes on
            Ok(!answer.bind(py).is_instance_of::<pyo3::types::PyBool>()
                || answer.extract::<bool>(py)?)
        })
    }
}

impl PyObserver {
    /// Takes the GIL at most every `POLL` (always when `force`) to check for Ctrl-C and call
    /// `report` with the progress callback; an exception from either stops the plan.
    fn poll(
        &mut self,
        force: bool,
        report: impl FnOnce(Python<'_>, &Py<PyAny>) -> PyResult<()>,
    ) -> Control {
        if self.last.elapsed() < POLL && !force {
            return Control::Continue;
        }
        self.last = Instant::now();
        let outcome = Python::attach(|py| -> PyResult<()> {
            py.check_signals()?;
            if let Some(cb) = &self.progress {
                report(py, cb)?;
            }
            Ok(())
        });
        match outcome {
            Ok(()) => Control::Continue,
            Err(e) => {
                self.error = Some(e);
                Control::Stop
            }
        }
    }
}

impl Observer for PyObserver {
    /// Ctrl-C during the set-up of a large map stops it, and so does a live callback's False.
    fn observe_setup(&mut self) -> Control {
        if let Some(live) = &mut self.live
            && self.error.is_none()
        {
            match live.show(false, None, &|| None) {
                Ok(true) => {}
                Ok(false) => return Control::Stop,
                Err(e) => {
                    self.error = Some(e);
                    return Control::Stop;
                }
            }
        }
        self.poll(false, |_, _| Ok(()))
    }

    fn observe_iter(&mut self, stats: &IterationStats, route: Option<RouteView<'_>>) -> Control {
        self.observe_iter_with_pheromone(stats, route, &|| None)
    }

    fn observe_iter_with_pheromone(
        &mut self,
        stats: &IterationStats,
        route: Option<RouteView<'_>>,
        pheromone: &dyn Fn() -> Option<Vec<f64>>,
    ) -> Control {
        let total = self.total;
        let last = stats.iteration == total;
        if let Some(live) = &mut self.live {
            live.pending.push(stats.clone());
            if let (Some(length), Some(r)) = (stats.best_length_cells, route)
                && live.best.as_ref().is_none_or(|b| length < b.0)
            {
                live.best = Some((length, r.to_points()));
            }
            match live.show(last, route, pheromone) {
                Ok(true) => {}
                Ok(false) => return Control::Stop,
                Err(e) => {
                    self.error = Some(e);
                    return Control::Stop;
                }
            }
        }
        self.poll(last, |py, cb| {
            cb.call1(py, (stats.iteration, total, stats.best_so_far_cells))
                .map(drop)
        })
    }
}

impl PyObserver {
    /// An observer that reports progress (`progress(iteration, total, best)`) and checks for
    /// Ctrl-C, with no live viewer.
    pub(crate) fn progress_only(progress: Option<Py<PyAny>>) -> Self {
        PyObserver {
            progress,
            live: None,
            total: 0,
            last: Instant::now(),
            error: None,
        }
    }

    /// The Python exception a callback raised (or Ctrl-C), which stopped the plan.
    pub(crate) fn take_error(&mut self) -> Option<PyErr> {
        self.error.take()
    }
}

/// The planner's parameters as JSON, defaults filled in and validated.
#[pyfunction]
pub fn resolve_parameters(planner: &str, parameters_json: &str) -> PyResult<String> {
    let params = parse_parameters(parameters_json)?;
    if antroute_core::fleet::plan::is_fleet_planner(planner) {
        return antroute_core::fleet::run::FleetParams::from_json(planner, &params)
            .map(|p| p.to_json().to_string())
            .map_err(to_py);
    }
    planner::resolve_parameters(planner, &params)
        .map(|v| v.to_string())
        .map_err(to_py)
}

/// Parses the parameters' JSON as Python's `json.dumps` writes it: a non-finite number, which
/// JSON has no literal for, comes bare (`NaN`, `Infinity`, `-Infinity`) and is passed on as a
/// string of the same spelling, so that the core refuses it naming the parameter and its range.
pub(crate) fn parse_parameters(text: &str) -> PyResult<serde_json::Value> {
    let text = quote_non_finite(text);
    serde_json::from_str(&text).map_err(|e| {
        to_py(antroute_core::Error::Parameter {
            field: String::new(),
            message: format!("parameters are not a JSON object: {e}"),
        })
    })
}

/// `text` with every bare `NaN`, `Infinity` and `-Infinity` outside strings put in quotes
/// (outside strings, JSON has no other words but true, false and null).
fn quote_non_finite(text: &str) -> std::borrow::Cow<'_, str> {
    if !text.contains("NaN") && !text.contains("Infinity") {
        return text.into();
    }
    let mut out = String::with_capacity(text.len() + 8);
    let (mut in_string, mut escaped) = (false, false);
    let mut rest = text;
    while let Some(c) = rest.chars().next() {
        if in_string {
            out.push(c);
            match c {
                _ if escaped => escaped = false,
                '\\' => escaped = true,
                '"' => in_string = false,
                _ => {}
            }
            rest = &rest[c.len_utf8()..];
            continue;
        }
        if let Some((word, _)) = planner::NON_FINITE
            .iter()
            .find(|(word, _)| rest.starts_with(word))
        {
            out.push('"');
            out.push_str(word);
            out.push('"');
            rest = &rest[word.len()..];
            continue;
        }
        in_string = c == '"';
        out.push(c);
        rest = &rest[c.len_utf8()..];
    }
    out.into()
}

/// Every registered planner as (name, summary, seeded, guarantee of its defaults), in the
/// registry's order: `_core.PLANNER_INFO`.
pub fn planner_info() -> Vec<(&'static str, &'static str, bool, &'static str)> {
    planner::PLANNERS
        .iter()
        .map(|p| {
            let guarantee = p
                .configure(&serde_json::json!({}))
                .map_or("nothing", |c| c.guarantee().as_str());
            (p.name(), p.summary(), p.seeded(), guarantee)
        })
        .collect()
}

/// (the result as the dict its JSON reads as, pheromone as float64 bytes or None, (rows,
/// columns)).
type PlanReturn<'py> = (
    Bound<'py, PyAny>,
    Option<Bound<'py, PyBytes>>,
    (usize, usize),
);

/// Plans a route. Returns (the result as a dict, made from the core's struct with no JSON text
/// in between; pheromone as float64 bytes or None; (rows, columns)).
#[pyfunction]
#[pyo3(signature = (scenario, planner, parameters_json, seed, progress = None, certify = false, trajectory = false, live = None, live_every_s = 0.05, live_pheromone = false))]
// the arguments are the Python call's keywords, one to one
#[allow(clippy::too_many_arguments)]
pub fn plan<'py>(
    py: Python<'py>,
    scenario: &PyScenario,
    planner: &str,
    parameters_json: &str,
    seed: u64,
    progress: Option<Py<PyAny>>,
    certify: bool,
    trajectory: bool,
    live: Option<Py<PyAny>>,
    live_every_s: f64,
    live_pheromone: bool,
) -> PyResult<PlanReturn<'py>> {
    let params = parse_parameters(parameters_json)?;
    let live_every = Duration::try_from_secs_f64(live_every_s)
        .ok()
        .filter(|d| *d <= Duration::from_secs(3600))
        .ok_or_else(|| {
            to_py(antroute_core::Error::Parameter {
                field: "live_every_s".into(),
                message: format!("must be from 0 to 3600 seconds, got {live_every_s}"),
            })
        })?;
    let configured = planner::configure(planner, &params).map_err(to_py)?;
    let total_iterations = configured.rounds();
    // the time limit counts from here, the world's set-up included
    let started = Instant::now();
    let deadline = configured
        .time_limit_s()
        .and_then(|t| Duration::try_from_secs_f64(t).ok())
        .and_then(|t| started.checked_add(t));
    drop(configured);
    let planner = planner.to_string();
    let mut observer = PyObserver {
        progress,
        live: live.map(|callback| Live {
            callback,
            every: live_every,
            pheromone: live_pheromone,
            // the first iteration is shown at once
            last: Instant::now()
                .checked_sub(live_every)
                .unwrap_or_else(Instant::now),
            pending: Vec::new(),
            best: None,
        }),
        total: total_iterations,
        last: Instant::now(),
        error: None,
    };
    let outcome = py.detach(|| {
        catch_unwind(AssertUnwindSafe(|| {
            let budget = Budget::new(deadline);
            let give_up = || budget.spent().is_some();
            // a large map's set-up runs beside this thread, which keeps checking for Ctrl-C
            let world = if scenario.has_world()
                || scenario.inner.map.cells.iter().product::<u32>() < SETUP_BESIDE_CELLS
            {
                scenario.world_within(&give_up)?
            } else {
                beside(|| scenario.world_within(&give_up), &mut observer, &budget)?
            };
            let Some(world) = world else {
                let termination = budget.spent().unwrap_or(Termination::TimeLimit);
                return planner::given_up(
                    &scenario.inner,
                    &planner,
                    &params,
                    seed,
                    termination,
                    started,
                );
            };
            if certify {
                planner::check_certify(&world)?;
            }
            let mut r =
                planner::plan_since(&world, &planner, &params, seed, &mut observer, started)?;
            if certify {
                planner::certify(&world, &mut r)?;
            }
            if trajectory {
                // the trajectory of a large problem takes seconds: Ctrl-C and the time limit
                // reach it as they reach the set-up
                beside(
                    || planner::add_trajectory(&world, &mut r, Some(&budget)),
                    &mut observer,
                    &budget,
                )?;
            }
            Ok(r)
        }))
    });
    if let Some(err) = observer.error {
        return Err(err);
    }
    let result = outcome.map_err(from_panic)?.map_err(|e| scenario.told(e))?;
    let shape = (
        scenario.inner.map.cells[1] as usize,
        scenario.inner.map.cells[0] as usize,
    );
    let pheromone = result.pheromone.as_ref().map(|tau| {
        let bytes: Vec<u8> = tau.iter().flat_map(|v| v.to_ne_bytes()).collect();
        PyBytes::new(py, &bytes)
    });
    Ok((crate::pyobject::to_object(py, &result)?, pheromone, shape))
}
