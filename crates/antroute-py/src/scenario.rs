//! Bindings of `antroute_core::scenario` and `antroute_core::presets`.

use crate::errors::to_py;
use antroute_core::{Scenario, World, presets};
use pyo3::prelude::*;
use std::sync::{Arc, OnceLock};

/// A validated scenario; the world model (threat field, lattice) is derived on first use.
#[pyclass(module = "antroute._core", name = "Scenario", frozen)]
pub struct PyScenario {
    pub inner: Scenario,
    /// What the scenario was read from (a file, a preset, `<string>`), kept through pickling.
    source: String,
    world: OnceLock<Arc<World>>,
}

impl PyScenario {
    fn new(inner: Scenario, source: &str) -> Self {
        PyScenario {
            inner,
            source: source.to_string(),
            world: OnceLock::new(),
        }
    }

    /// The world, made on first use within the set-up limits (`World::within`: refused when
    /// too large, None when `give_up` said so first; then nothing is kept).
    pub fn world_within(
        &self,
        give_up: &dyn Fn() -> bool,
    ) -> antroute_core::Result<Option<Arc<World>>> {
        if let Some(world) = self.world.get() {
            return Ok(Some(world.clone()));
        }
        let Some(world) = World::within(self.inner.clone(), give_up)? else {
            return Ok(None);
        };
        Ok(Some(self.world.get_or_init(|| Arc::new(world)).clone()))
    }

    /// True once the world is made (later plans reuse it).
    pub fn has_world(&self) -> bool {
        self.world.get().is_some()
    }
}

#[pymethods]
impl PyScenario {
    /// Loads a scenario from a TOML file path or, if no such file exists, a preset name.
    #[staticmethod]
    fn load(py: Python<'_>, path_or_preset: &str) -> PyResult<Self> {
        let arg = path_or_preset.to_string();
        py.detach(|| presets::load(&arg))
            .map(|s| PyScenario::new(s, &arg))
            .map_err(to_py)
    }

    /// Parses a scenario from TOML text; `source` names it in error messages.
    #[staticmethod]
    #[pyo3(signature = (text, source = "<string>"))]
    fn from_toml(text: &str, source: &str) -> PyResult<Self> {
        Scenario::from_toml_str(text, source)
            .map(|s| PyScenario::new(s, source))
            .map_err(to_py)
    }

    /// Parses a scenario from a JSON object with the TOML keys; `source` names it in errors.
    #[staticmethod]
    #[pyo3(signature = (text, source = "<string>"))]
    fn from_json(text: &str, source: &str) -> PyResult<Self> {
        Scenario::from_json_str(text, source)
            .map(|s| PyScenario::new(s, source))
            .map_err(to_py)
    }

    /// The scenario as TOML text.
    fn to_toml(&self) -> String {
        self.inner.to_toml()
    }

    /// The scenario as a JSON object (the TOML keys, defaults filled in).
    fn to_json(&self) -> String {
        serde_json::to_string(&self.inner).expect("a scenario serialises")
    }

    #[getter]
    fn name(&self) -> String {
        self.inner.name.clone()
    }

    #[getter]
    fn r_min_km(&self) -> f64 {
        self.inner.uav.r_min_km()
    }

    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.inner.warnings()
    }

    /// What the scenario was read from: a file path, a preset name, `<string>` or `<generated>`.
    #[getter]
    fn source(&self) -> String {
        self.source.clone()
    }

    /// Pickling (and `copy.copy` / `copy.deepcopy`): the scenario travels as its JSON with its
    /// source, and is read back with `from_json`.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, (String, String))> {
        let this = slf.get();
        let from_json = slf.get_type().getattr("from_json")?;
        Ok((from_json, (this.to_json(), this.source.clone())))
    }

    fn __eq__(&self, other: &PyScenario) -> bool {
        self.inner == other.inner
    }

    fn __repr__(&self) -> String {
        format!(
            "Scenario(name={:?}, cells={:?}, radars={}, no_fly={})",
            self.inner.name,
            self.inner.map.cells,
            self.inner.radars.len(),
            self.inner.no_fly.len()
        )
    }
}

/// A random scenario with a feasible route (`antroute generate`).
#[pyfunction]
pub fn generate(
    py: Python<'_>,
    size: u32,
    min_threats: usize,
    max_threats: usize,
    seed: u64,
) -> PyResult<PyScenario> {
    py.detach(|| antroute_core::generate::generate(size, (min_threats, max_threats), seed))
        .map(|s| PyScenario::new(s, "<generated>"))
        .map_err(to_py)
}

/// The text of a scenario file, read as the core reads it: refused before reading when it is not
/// a regular file or larger than 64 MiB, and when it is not UTF-8.
#[pyfunction]
pub fn read_scenario_text(py: Python<'_>, path: &str) -> PyResult<String> {
    let path = std::path::PathBuf::from(path);
    py.detach(move || antroute_core::scenario::read_text(&path))
        .map_err(to_py)
}

/// (name, description) of every built-in preset.
#[pyfunction]
pub fn presets_list() -> Vec<(String, String)> {
    presets::names()
        .into_iter()
        .map(|n| {
            let desc = presets::preset(n)
                .map(|s| s.description)
                .unwrap_or_default();
            (n.to_string(), desc)
        })
        .collect()
}

/// The TOML text of a preset.
#[pyfunction]
pub fn preset_toml(name: &str) -> PyResult<String> {
    presets::toml_text(name)
        .map(str::to_string)
        .ok_or_else(|| to_py(presets::preset(name).unwrap_err()))
}
