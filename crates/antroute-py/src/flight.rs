//! Bindings of `antroute_core::flight`: a flight a simulator or a ground station drives step by
//! step.

use crate::errors::{InternalError, from_panic, to_py};
use crate::planner::parse_parameters;
use crate::scenario::PyScenario;
use antroute_core::flight::{Flight, FlightOptions, Replanner, STRATEGIES, Strategy};
use antroute_core::planner::aco::AcoParams;
use antroute_core::scenario::Event;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::{Mutex, MutexGuard};

/// A flight of a scenario's route, with its events. It may be shared between threads: one call
/// runs at a time, a call from another thread waits (without the GIL) until it ends.
#[pyclass(module = "antroute._core", name = "Flight", frozen)]
pub struct PyFlight {
    inner: Mutex<Flight>,
}

/// The value behind `inner` (a flight: `what` names its class), once the calls before have
/// ended; refused (`InternalError`) after a call that broke off in an internal error, which may
/// have left it half changed.
fn lock<'a, S>(inner: &'a Mutex<S>, what: &str) -> PyResult<MutexGuard<'a, S>> {
    inner.lock().map_err(|_| {
        InternalError::new_err(format!(
            "internal error: an earlier call on this {what} broke off in an internal error; \
             the flight may be half changed: start a new {what}"
        ))
    })
}

/// Runs `f` on the value behind `inner` without the GIL (waiting for another thread's call to
/// end), a panic becoming `InternalError` and an engine error its Python exception.
pub(crate) fn guarded<S: Send, T: Send>(
    py: Python<'_>,
    inner: &Mutex<S>,
    what: &str,
    f: impl FnOnce(&mut S) -> antroute_core::Result<T> + Send,
) -> PyResult<T> {
    py.detach(|| {
        let mut value = lock(inner, what)?;
        catch_unwind(AssertUnwindSafe(|| f(&mut value)))
            .map_err(from_panic)?
            .map_err(to_py)
    })
}

/// A flight made of `scenario` by `make`, without the GIL, ready to be guarded: a panic
/// becomes `InternalError`, an engine error its Python exception told with the scenario's file.
pub(crate) fn made<S: Send>(
    py: Python<'_>,
    scenario: &PyScenario,
    make: impl FnOnce(antroute_core::Scenario) -> antroute_core::Result<S> + Send,
) -> PyResult<Mutex<S>> {
    let inner = scenario.inner.clone();
    let made = py
        .detach(|| catch_unwind(AssertUnwindSafe(move || make(inner))))
        .map_err(from_panic)?
        .map_err(|e| scenario.told(e))?;
    Ok(Mutex::new(made))
}

/// An event given as JSON with the `[[event]]` keys.
pub(crate) fn event_from_json(event_json: &str) -> PyResult<Event> {
    serde_json::from_str(event_json).map_err(|e| PyValueError::new_err(format!("event: {e}")))
}

impl PyFlight {
    /// Runs `f` on the flight (`guarded`).
    fn guarded<T: Send>(
        &self,
        py: Python<'_>,
        f: impl FnOnce(&mut Flight) -> antroute_core::Result<T> + Send,
    ) -> PyResult<T> {
        guarded(py, &self.inner, "Flight", f)
    }

    /// Reads the flight (waiting, without the GIL, for another thread's call to end).
    fn read<T: Send>(&self, py: Python<'_>, f: impl FnOnce(&Flight) -> T + Send) -> PyResult<T> {
        py.detach(|| Ok(f(&*lock(&self.inner, "Flight")?)))
    }
}

#[pymethods]
impl PyFlight {
    #[new]
    #[pyo3(signature = (scenario, planner, parameters_json, seed, replan_iterations, pheromone_strategy, sensor_range_km, reaction_s, certify, flight_time_limit_s = antroute_core::flight::DEFAULT_TIME_LIMIT_S))]
    // the arguments are the Python call's keywords, one to one
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        scenario: &PyScenario,
        planner: &str,
        parameters_json: &str,
        seed: u64,
        replan_iterations: usize,
        pheromone_strategy: &str,
        sensor_range_km: Option<f64>,
        reaction_s: f64,
        certify: bool,
        flight_time_limit_s: f64,
    ) -> PyResult<Self> {
        let params = parse_parameters(parameters_json)?;
        let replanner = match planner {
            "optimal" => {
                antroute_core::planner::configure("optimal", &params).map_err(to_py)?;
                Replanner::Optimal
            }
            "aco" => {
                if !(1..=antroute_core::planner::aco::MAX_ITERATIONS).contains(&replan_iterations) {
                    return Err(to_py(antroute_core::Error::Parameter {
                        field: "replan_iterations".into(),
                        message: format!(
                            "must be a whole number from 1 to {}, got {replan_iterations}",
                            antroute_core::planner::aco::MAX_ITERATIONS
                        ),
                    }));
                }
                let Some(strategy) = Strategy::parse(pheromone_strategy) else {
                    return Err(to_py(antroute_core::Error::Parameter {
                        field: "pheromone_strategy".into(),
                        message: format!(
                            "unknown strategy `{pheromone_strategy}`; choose one of {}",
                            STRATEGIES.join(", ")
                        ),
                    }));
                };
                Replanner::Colony {
                    params: AcoParams::from_json(&params).map_err(to_py)?,
                    replan_iterations,
                    strategy,
                }
            }
            other => {
                return Err(to_py(antroute_core::Error::Parameter {
                    field: "planner".into(),
                    message: format!("a flight replans with `optimal` or `aco`, got `{other}`"),
                }));
            }
        };
        let options = FlightOptions {
            replanner,
            seed,
            sensor_range_km,
            reaction_s,
            certify,
            flight_time_limit_s,
        };
        Ok(PyFlight {
            inner: made(py, scenario, move |s| Flight::new(s, options))?,
        })
    }

    /// Flies `km` further, taking in the events learned of on the way.
    fn advance(&self, py: Python<'_>, km: f64) -> PyResult<()> {
        self.guarded(py, move |flight| flight.advance(km))
    }

    /// Adds an event given as JSON with the `[[event]]` keys; gives its index.
    fn add_event(&self, py: Python<'_>, event_json: &str) -> PyResult<usize> {
        let event = event_from_json(event_json)?;
        self.guarded(py, move |flight| flight.add_event(event))
    }

    /// The route flown and still to fly, start to target, cells.
    fn route(&self, py: Python<'_>) -> PyResult<Vec<[f64; 2]>> {
        self.read(py, |f| f.route().iter().map(|p| [p.x, p.y]).collect())
    }

    /// Where the UAV is, cells, and its heading, deg.
    fn position(&self, py: Python<'_>) -> PyResult<([f64; 2], f64)> {
        self.read(py, |f| {
            let (p, h) = f.position();
            ([p.x, p.y], h)
        })
    }

    /// Over terrain: the altitude of each point of the route, m AMSL; None on flat scenarios.
    fn route_altitudes(&self, py: Python<'_>) -> PyResult<Option<Vec<f64>>> {
        self.read(py, |f| f.route_altitudes_m().map(<[f64]>::to_vec))
    }

    /// Over terrain: the UAV's altitude, m AMSL; None on flat scenarios.
    fn altitude(&self, py: Python<'_>) -> PyResult<Option<f64>> {
        self.read(py, Flight::altitude_m)
    }

    fn flown_km(&self, py: Python<'_>) -> PyResult<f64> {
        self.read(py, Flight::flown_km)
    }

    fn arrived(&self, py: Python<'_>) -> PyResult<bool> {
        self.read(py, Flight::arrived)
    }

    /// The flight's record, as the dict its JSON reads as (made from the core's struct with no
    /// JSON text in between).
    fn report<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let report = self.guarded(py, |flight| Ok(flight.report()))?;
        crate::pyobject::to_object(py, &report)
    }
}
