//! Bindings of `antroute_core::planner`: extract the arguments, release the GIL, run the engine,
//! convert back. Progress callbacks and Ctrl-C are served by an observer that briefly re-takes it.

use crate::errors::{from_panic, to_py};
use crate::scenario::PyScenario;
use antroute_core::executor::{Control, IterationStats, Observer};
use antroute_core::planner;
use pyo3::prelude::*;
use pyo3::types::PyBytes;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::time::{Duration, Instant};

/// How often the observer takes the GIL to report progress and check for Ctrl-C.
const POLL: Duration = Duration::from_millis(50);

struct PyObserver {
    progress: Option<Py<PyAny>>,
    total: usize,
    last: Instant,
    error: Option<PyErr>,
}

impl Observer for PyObserver {
    fn observe_iter(&mut self, stats: &IterationStats) -> Control {
        let last_iteration = stats.iteration == self.total;
        if self.last.elapsed() < POLL && !last_iteration {
            return Control::Continue;
        }
        self.last = Instant::now();
        let outcome = Python::attach(|py| -> PyResult<()> {
            py.check_signals()?;
            if let Some(cb) = &self.progress {
                cb.call1(py, (stats.iteration, self.total, stats.best_so_far_cells))?;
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

/// The planner's parameters as JSON, defaults filled in and validated.
#[pyfunction]
pub fn resolve_parameters(planner: &str, parameters_json: &str) -> PyResult<String> {
    let params = parse_parameters(parameters_json)?;
    planner::resolve_parameters(planner, &params)
        .map(|v| v.to_string())
        .map_err(to_py)
}

fn parse_parameters(text: &str) -> PyResult<serde_json::Value> {
    serde_json::from_str(text).map_err(|e| {
        to_py(antroute_core::Error::Parameter {
            field: String::new(),
            message: format!("parameters are not a JSON object: {e}"),
        })
    })
}

/// (result JSON, pheromone as float64 bytes or None, (rows, columns)).
type PlanReturn<'py> = (String, Option<Bound<'py, PyBytes>>, (usize, usize));

/// Plans a route. Returns (result JSON, pheromone as float64 bytes or None, (rows, columns)).
#[pyfunction]
#[pyo3(signature = (scenario, planner, parameters_json, seed, progress = None, certify = false, trajectory = false))]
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
) -> PyResult<PlanReturn<'py>> {
    let params = parse_parameters(parameters_json)?;
    let resolved = planner::resolve_parameters(planner, &params).map_err(to_py)?;
    let total_iterations = resolved["iterations"].as_u64().unwrap_or(0) as usize;
    let world = scenario.world();
    let planner = planner.to_string();
    let mut observer = PyObserver {
        progress,
        total: total_iterations,
        last: Instant::now(),
        error: None,
    };
    let outcome = py.detach(|| {
        catch_unwind(AssertUnwindSafe(|| {
            planner::plan(&world, &planner, &params, seed, &mut observer).map(|mut r| {
                if certify {
                    planner::certify(&world, &mut r);
                }
                if trajectory {
                    planner::add_trajectory(&world, &mut r);
                }
                r
            })
        }))
    });
    if let Some(err) = observer.error {
        return Err(err);
    }
    let result = outcome.map_err(from_panic)?.map_err(to_py)?;
    let shape = (world.lattice.rows, world.lattice.cols);
    let pheromone = result.pheromone.as_ref().map(|tau| {
        let bytes: Vec<u8> = tau.iter().flat_map(|v| v.to_ne_bytes()).collect();
        PyBytes::new(py, &bytes)
    });
    Ok((result.to_json(), pheromone, shape))
}
