//! Bindings of `antroute_core::fleet::flight`: a fleet's flight, driven in steps of time (so
//! that Ctrl-C, seen between calls, ends a long one), its record as Python objects.

use crate::flight::{event_from_json, made};
use crate::planner::parse_parameters;
use crate::scenario::PyScenario;
use antroute_core::fleet::flight::FleetFlight;
use antroute_core::flight::{FlightOptions, Replanner};
use pyo3::prelude::*;
use std::sync::Mutex;

/// A fleet's flight. One call runs at a time; a call from another thread waits (without the
/// GIL) until it ends.
#[pyclass(module = "antroute._core", name = "FleetFlight", frozen)]
pub struct PyFleetFlight {
    inner: Mutex<FleetFlight>,
}

impl PyFleetFlight {
    /// Runs `f` on the fleet's flight (`flight::guarded`).
    fn guarded<T: Send>(
        &self,
        py: Python<'_>,
        f: impl FnOnce(&mut FleetFlight) -> antroute_core::Result<T> + Send,
    ) -> PyResult<T> {
        crate::flight::guarded(py, &self.inner, "FleetFlight", f)
    }
}

#[pymethods]
impl PyFleetFlight {
    /// Plans the fleet with fleet planner `planner` (`parameters_json` its parameters) and
    /// makes every member's flight (a scenario without `[[member]]`: today's flight, replanned
    /// by `optimal`).
    #[new]
    #[pyo3(signature = (scenario, planner, parameters_json, seed, sensor_range_km, reaction_s, certify, flight_time_limit_s = antroute_core::flight::DEFAULT_TIME_LIMIT_S))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        scenario: &PyScenario,
        planner: &str,
        parameters_json: &str,
        seed: u64,
        sensor_range_km: Option<f64>,
        reaction_s: f64,
        certify: bool,
        flight_time_limit_s: f64,
    ) -> PyResult<Self> {
        let params = parse_parameters(parameters_json)?;
        let options = FlightOptions {
            replanner: Replanner::Optimal,
            seed,
            sensor_range_km,
            reaction_s,
            certify,
            flight_time_limit_s,
        };
        Ok(PyFleetFlight {
            inner: made(py, scenario, move |s| {
                FleetFlight::new(s, planner, &params, options)
            })?,
        })
    }

    /// Flies the fleet to `t_s` seconds from its start, taking in the events known on the way.
    fn advance_to(&self, py: Python<'_>, t_s: f64) -> PyResult<()> {
        self.guarded(py, move |f| f.advance_to(t_s))
    }

    /// Adds an event given as JSON with the `[[event]]` keys (a fleet's: `at_s`); its index.
    fn add_event(&self, py: Python<'_>, event_json: &str) -> PyResult<usize> {
        let event = event_from_json(event_json)?;
        self.guarded(py, move |f| f.add_event(event))
    }

    /// The members' names.
    fn names(&self, py: Python<'_>) -> PyResult<Vec<String>> {
        self.guarded(py, |f| {
            Ok(f.names().into_iter().map(String::from).collect())
        })
    }

    /// The fleet's clock, s from its start.
    fn now_s(&self, py: Python<'_>) -> PyResult<f64> {
        self.guarded(py, |f| Ok(f.now_s()))
    }

    /// The time the last member is due at its target on the routes it has now, s.
    fn end_s(&self, py: Python<'_>) -> PyResult<f64> {
        self.guarded(py, |f| Ok(f.end_s()))
    }

    fn arrived(&self, py: Python<'_>) -> PyResult<bool> {
        self.guarded(py, |f| Ok(f.arrived()))
    }

    /// The fleet's flight record, `{fleet, members}` as its JSON reads.
    fn report<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let report = self.guarded(py, |f| f.report())?;
        crate::pyobject::to_object(py, &report)
    }
}
