//! Bindings of `antroute_core::scenario` and `antroute_core::presets`.

use crate::errors::to_py;
use antroute_core::error::Location;
use antroute_core::scenario::{Bitmap, Heights, NoFlyZone, RadarSpec};
use antroute_core::space3d::{self, Setup3d};
use antroute_core::{Error, Scenario, World, presets};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict};
use std::sync::{Arc, OnceLock};

/// `values` as a numpy float64 array of `shape` (a copy that owns its data).
fn float64_array<'py>(
    py: Python<'py>,
    values: &[f64],
    shape: &[usize],
) -> PyResult<Bound<'py, PyAny>> {
    let bytes: Vec<u8> = values.iter().flat_map(|v| v.to_ne_bytes()).collect();
    let numpy = py.import("numpy")?;
    let flat = numpy.call_method1("frombuffer", (PyBytes::new(py, &bytes), "float64"))?;
    let shape = pyo3::types::PyTuple::new(py, shape)?;
    flat.call_method1("reshape", (shape,))?.call_method0("copy")
}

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

    /// An engine error of this scenario, told under its file: the engine names a scenario
    /// by its `name` once it is loaded (a scenario need not come from a file), so an error it
    /// finds in planning (a limit of the set-up, the 3D lattice's layers) names the file the
    /// user loaded instead, as the loader's errors do. Other errors pass unchanged.
    pub fn told(&self, err: Error) -> PyErr {
        let from_file = !self.source.is_empty()
            && !self.source.starts_with('<')
            && self.source != self.inner.name;
        let mut err = err;
        if let Some(location) = err.location_mut()
            && from_file
            && location.source == self.inner.name
        {
            location.source = self.source.clone();
        }
        to_py(err)
    }

    /// `index` as an index into the list `list` of `count` items (`what` they are): refused
    /// (ScenarioError naming `list[index]` and the indices the list has, `Scenario::no_such`)
    /// when it is not a whole number from 0 to `count` - 1, so that a negative or huge one is
    /// told as a too large one is (not as Python's OverflowError).
    fn list_index(
        &self,
        index: &Bound<'_, PyAny>,
        list: &str,
        what: &str,
        count: usize,
    ) -> PyResult<usize> {
        if let Ok(i) = index.extract::<i128>()
            && let Ok(i) = usize::try_from(i)
            && i < count
        {
            return Ok(i);
        }
        let shown = index.str()?.to_string();
        Err(self.told(self.inner.no_such(list, what, &shown, count)))
    }

    /// True once the world is made (later plans reuse it).
    pub fn has_world(&self) -> bool {
        self.world.get().is_some()
    }

    /// A new scenario changed by an update: when this one's world is made, the new world is
    /// derived from it by `on_world` (only the changed region's moves marked again), else the
    /// scenario alone is changed by `on_scenario` and its world is made on first use. Both
    /// validate the change as the loader does; on an error nothing is made.
    fn updated(
        &self,
        py: Python<'_>,
        on_scenario: impl FnOnce(&mut Scenario) -> antroute_core::Result<()> + Send,
        on_world: impl FnOnce(&mut World) -> antroute_core::Result<()> + Send,
    ) -> PyResult<Self> {
        py.detach(|| match self.world.get() {
            Some(world) => {
                let mut world = World::clone(world);
                on_world(&mut world)?;
                Ok(PyScenario {
                    inner: world.scenario().clone(),
                    source: self.source.clone(),
                    world: OnceLock::from(Arc::new(world)),
                })
            }
            None => {
                let mut inner = self.inner.clone();
                on_scenario(&mut inner)?;
                Ok(PyScenario::new(inner, &self.source))
            }
        })
        .map_err(to_py)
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

    /// A new scenario with a radar added (as the last), validated as the loader validates a
    /// scenario; it shares this one's world, changed in the radar's region only.
    #[pyo3(signature = (center, radius, name = None, height_m = None, margin_km = None, scan_s = None))]
    #[allow(clippy::too_many_arguments)]
    fn with_radar(
        &self,
        py: Python<'_>,
        center: [f64; 2],
        radius: f64,
        name: Option<String>,
        height_m: Option<f64>,
        margin_km: Option<f64>,
        scan_s: Option<f64>,
    ) -> PyResult<Self> {
        let radar = RadarSpec {
            center,
            radius,
            name,
            height_m,
            margin_km,
            scan_s,
        };
        let again = radar.clone();
        self.updated(py, |s| s.add_radar(radar), |w| w.add_radar(again))
    }

    /// The same scenario on flat ground, named `NAME (flat)`: without `[terrain]` and the keys
    /// that only mean something over it (the `[uav]` altitude keys, each radar's `height_m`).
    fn flat_twin(&self) -> Self {
        let mut flat = self.inner.flat_twin();
        flat.name = format!("{} (flat)", flat.name);
        PyScenario::new(flat, &self.source)
    }

    /// A new scenario without the radar `index` (the others keep their order).
    fn without_radar(&self, py: Python<'_>, index: &Bound<'_, PyAny>) -> PyResult<Self> {
        let index = self.list_index(index, "radar", "radar", self.inner.radars.len())?;
        self.updated(
            py,
            |s| s.remove_radar(index).map(drop),
            |w| w.remove_radar(index).map(drop),
        )
    }

    /// A new scenario with a no-fly zone added (as the last), validated as the loader validates
    /// a scenario; it shares this one's world, changed in the zone's region only.
    #[pyo3(signature = (polygon, name = None, margin_km = None))]
    fn with_no_fly(
        &self,
        py: Python<'_>,
        polygon: Vec<[f64; 2]>,
        name: Option<String>,
        margin_km: Option<f64>,
    ) -> PyResult<Self> {
        let zone = NoFlyZone {
            polygon,
            name,
            margin_km,
        };
        let again = zone.clone();
        self.updated(py, |s| s.add_no_fly(zone), |w| w.add_no_fly(again))
    }

    /// A new scenario without the no-fly zone `index` (the others keep their order).
    fn without_no_fly(&self, py: Python<'_>, index: &Bound<'_, PyAny>) -> PyResult<Self> {
        let index = self.list_index(index, "no_fly", "no-fly zone", self.inner.no_fly.len())?;
        self.updated(
            py,
            |s| s.remove_no_fly(index).map(drop),
            |w| w.remove_no_fly(index).map(drop),
        )
    }

    /// A new scenario with the heights read from `terrain.dem` attached: an array of numbers of
    /// shape (rows, columns), the heights in metres at the map's grid points, row 0 at the south
    /// edge. Refused (ScenarioError naming `terrain.heights_m`) when the shape is not the map's,
    /// a height is not finite or outside -500 to 9000 m, or the scenario has no `terrain.dem`.
    fn with_terrain_heights(&self, py: Python<'_>, heights: &Bound<'_, PyAny>) -> PyResult<Self> {
        let refuse = |message: String| {
            to_py(Error::Scenario {
                location: Location {
                    source: self.source.clone(),
                    field: "terrain.heights_m".to_string(),
                    line: None,
                },
                message,
            })
        };
        let [cols, rows] = self.inner.map.cells.map(|c| c as usize);
        let wanted = format!(
            "must be an array of numbers of shape ({rows}, {cols}) (rows, columns: the map's \
             grid points, row 0 at the south edge)"
        );
        let numpy = py.import("numpy")?;
        let kwargs = PyDict::new(py);
        kwargs.set_item("dtype", "float64")?;
        let array = numpy
            .call_method("ascontiguousarray", (heights,), Some(&kwargs))
            .map_err(|e| refuse(format!("{wanted}, got {e}")))?;
        let shape: Vec<usize> = array.getattr("shape")?.extract()?;
        if shape != [rows, cols] {
            return Err(refuse(format!("{wanted}, got shape {shape:?}")));
        }
        let bytes: Vec<u8> = array.call_method0("tobytes")?.extract()?;
        let inner = self.inner.clone();
        let source = self.source.clone();
        py.detach(move || {
            let values = bytes
                .chunks_exact(8)
                .map(|b| f64::from_ne_bytes(b.try_into().expect("8 bytes")) as f32)
                .collect();
            let heights = Heights::new(cols, rows, values).expect("the shape was checked");
            let mut inner = inner;
            inner.set_terrain_heights(heights)?;
            Ok(PyScenario::new(inner, &source))
        })
        .map_err(|e: Error| to_py(relocated(e, &self.source)))
    }

    /// A new scenario with the blocked cells read from `obstacles[index].raster` attached: an
    /// array of booleans of shape (rows, columns), True where the map's grid point is blocked,
    /// row 0 at the south edge. Refused (ScenarioError naming `obstacles[index].cells`, or the
    /// start or target it blocks) when the shape is not the map's or there is no such layer.
    fn with_obstacle_cells(
        &self,
        py: Python<'_>,
        index: &Bound<'_, PyAny>,
        cells: &Bound<'_, PyAny>,
    ) -> PyResult<Self> {
        let count = self.inner.obstacles.len();
        let index = self.list_index(index, "obstacles", "obstacle layer", count)?;
        let field = format!("obstacles[{index}].cells");
        let refuse = |message: String| {
            to_py(Error::Scenario {
                location: Location {
                    source: self.source.clone(),
                    field: field.clone(),
                    line: None,
                },
                message,
            })
        };
        let [cols, rows] = self.inner.map.cells.map(|c| c as usize);
        let wanted = format!(
            "must be an array of booleans of shape ({rows}, {cols}) (rows, columns: the map's \
             grid points, row 0 at the south edge)"
        );
        let numpy = py.import("numpy")?;
        let array = numpy
            .call_method1("asarray", (cells,))
            .map_err(|e| refuse(format!("{wanted}, got {e}")))?;
        let kind: String = array.getattr("dtype")?.getattr("kind")?.extract()?;
        if kind != "b" {
            let dtype = array.getattr("dtype")?.str()?.to_string();
            return Err(refuse(format!("{wanted}, got dtype {dtype}")));
        }
        let shape: Vec<usize> = array.getattr("shape")?.extract()?;
        if shape != [rows, cols] {
            return Err(refuse(format!("{wanted}, got shape {shape:?}")));
        }
        let kwargs = PyDict::new(py);
        kwargs.set_item("bitorder", "little")?;
        let packed: Vec<u8> = numpy
            .call_method("packbits", (array.call_method0("ravel")?,), Some(&kwargs))?
            .call_method0("tobytes")?
            .extract()?;
        let inner = self.inner.clone();
        let source = self.source.clone();
        py.detach(move || {
            let bits = Bitmap::from_packed(cols, rows, &packed).expect("the shape was checked");
            let mut inner = inner;
            inner.set_obstacle_cells(index, bits)?;
            Ok(PyScenario::new(inner, &source))
        })
        .map_err(|e: Error| to_py(relocated(e, &self.source)))
    }

    /// The blocked cells of `obstacles[index]` (all layers together when `index` is None) as a
    /// boolean array of shape (rows, columns), row 0 at the south edge, or None when none are
    /// attached.
    #[pyo3(signature = (index = None))]
    fn obstacle_cells<'py>(
        &self,
        py: Python<'py>,
        index: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Option<Bound<'py, PyAny>>> {
        let count = self.inner.obstacles.len();
        let index = index
            .map(|i| self.list_index(i, "obstacles", "obstacle layer", count))
            .transpose()?;
        let bits = match index {
            None => self.inner.obstacle_bitmap(),
            Some(i) => self.inner.obstacles.get(i).and_then(|o| o.cells.clone()),
        };
        let Some(bits) = bits else { return Ok(None) };
        let numpy = py.import("numpy")?;
        let packed =
            numpy.call_method1("frombuffer", (PyBytes::new(py, &bits.to_packed()), "uint8"))?;
        let kwargs = PyDict::new(py);
        kwargs.set_item("bitorder", "little")?;
        kwargs.set_item("count", bits.cols() * bits.rows())?;
        let flat = numpy.call_method("unpackbits", (packed,), Some(&kwargs))?;
        let array = flat
            .call_method1("astype", ("bool",))?
            .call_method1("reshape", ((bits.rows(), bits.cols()),))?;
        Ok(Some(array))
    }

    /// The heights attached from `terrain.dem` as a float32 array of shape (rows, columns), row 0
    /// at the south edge, or None when the scenario has none.
    fn terrain_heights<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyAny>>> {
        let Some(h) = self
            .inner
            .terrain
            .as_ref()
            .and_then(|t| t.heights_m.as_ref())
        else {
            return Ok(None);
        };
        let bytes: Vec<u8> = h.values().iter().flat_map(|v| v.to_ne_bytes()).collect();
        let numpy = py.import("numpy")?;
        let flat = numpy.call_method1("frombuffer", (PyBytes::new(py, &bytes), "float32"))?;
        let array = flat
            .call_method1("reshape", ((h.rows(), h.cols()),))?
            .call_method0("copy")?;
        Ok(Some(array))
    }

    /// The full ground of a scenario with `[terrain]` (`base_m` + the DEM's heights + the eq. 9
    /// peaks, as the 3D planner reads it) as a float64 array of shape (rows, columns), row 0 at
    /// the south edge, or None without `[terrain]`.
    fn ground_heights<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyAny>>> {
        let Some(setup) = Setup3d::from_scenario(&self.inner).map_err(|e| self.told(e))? else {
            return Ok(None);
        };
        let frame = setup.terrain.frame();
        let values: Vec<f64> = setup
            .terrain
            .heights()
            .iter()
            .map(|&h| f64::from(h))
            .collect();
        float64_array(py, &values, &[frame.rows, frame.cols]).map(Some)
    }

    /// For drawing: each radar's lowest visible altitude above every grid point, m AMSL (+inf
    /// beyond its radius), from the masking surface (`terrain::MaskSurface`), as a float64
    /// array of shape (radars, rows, columns), or None without `[terrain]`.
    fn masking_altitudes<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyAny>>> {
        let Some(setup) = Setup3d::from_scenario(&self.inner).map_err(|e| self.told(e))? else {
            return Ok(None);
        };
        let frame = setup.terrain.frame();
        let values = py
            .detach(|| space3d::masking_altitudes(&self.inner, &setup))
            .map_err(|e| self.told(e))?;
        let shape = [self.inner.radars.len(), frame.rows, frame.cols];
        float64_array(py, &values, &shape).map(Some)
    }

    /// Each radar's antenna altitude, m AMSL (the ground at its centre plus its `height_m`), or
    /// None without [terrain].
    fn antenna_altitudes_m(&self) -> PyResult<Option<Vec<f64>>> {
        let Some(setup) = Setup3d::from_scenario(&self.inner).map_err(|e| self.told(e))? else {
            return Ok(None);
        };
        Ok(Some(
            setup.antennas(&self.inner).map(|(_, _, z)| z).collect(),
        ))
    }

    /// True once the world (threat field, lattice) is made: by a plan, or by an update of a
    /// scenario whose world was made; later plans skip its set-up.
    #[getter]
    fn world_ready(&self) -> bool {
        self.has_world()
    }

    /// The scenario as TOML text.
    fn to_toml(&self) -> String {
        self.inner.to_toml()
    }

    /// The scenario as a JSON object (the TOML keys, defaults filled in, and the DEM's heights
    /// in `terrain.heights_m`).
    fn to_json(&self) -> String {
        self.inner.to_json()
    }

    /// The scenario as the dict `json.loads(to_json())` gives (the same keys in the same order,
    /// the same values), made from the core's scenario with no JSON text in between; a new dict
    /// at each call.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        crate::pyobject::to_object(py, &self.inner)
    }

    #[getter]
    fn name(&self) -> String {
        self.inner.name.clone()
    }

    /// The names of the fleet's members (its `[[member]]` tables), in order; empty for one UAV
    /// (a fleet of one).
    #[getter]
    fn member_names(&self) -> Vec<String> {
        self.inner.members.iter().map(|m| m.name.clone()).collect()
    }

    #[getter]
    fn r_min_km(&self) -> f64 {
        self.inner.uav.r_min_km()
    }

    /// Eq. (3)'s minimum turning radius, v^2 / (n g), km.
    #[getter]
    fn r_min_paper_km(&self) -> f64 {
        self.inner.uav.r_min_paper_km()
    }

    /// A level coordinated turn's minimum radius, v^2 / (g sqrt(n^2 - 1)), km.
    #[getter]
    fn r_min_level_km(&self) -> f64 {
        self.inner.uav.r_min_level_km()
    }

    /// The turn-radius formula in effect: `"paper"` (eq. 3) or `"level"` (a level turn).
    #[getter]
    fn turn_model(&self) -> &'static str {
        match self.inner.uav.turn_model() {
            antroute_core::scenario::TurnModel::Paper => "paper",
            antroute_core::scenario::TurnModel::Level => "level",
        }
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

/// The error of a change validated under the scenario's name, told under its source (the file).
fn relocated(err: Error, source: &str) -> Error {
    match err {
        Error::Scenario {
            mut location,
            message,
        } => {
            location.source = source.to_string();
            Error::Scenario { location, message }
        }
        other => other,
    }
}

/// A random scenario with a feasible route (`antroute generate`); with `members`, a fleet of them
/// (`fleet::generate::with_members`).
#[pyfunction]
#[pyo3(signature = (size, min_threats, max_threats, seed, terrain = false, members = 0))]
pub fn generate(
    py: Python<'_>,
    size: u32,
    min_threats: usize,
    max_threats: usize,
    seed: u64,
    terrain: bool,
    members: usize,
) -> PyResult<PyScenario> {
    use antroute_core::generate::{generate, generate_terrain};
    let threats = (min_threats, max_threats);
    py.detach(|| {
        let scenario = if terrain {
            generate_terrain(size, threats, seed)
        } else {
            generate(size, threats, seed)
        }?;
        if members == 0 {
            return Ok(scenario);
        }
        antroute_core::fleet::generate::with_members(&scenario, members, seed)
    })
    .map(|s| PyScenario::new(s, "<generated>"))
    .map_err(to_py)
}

/// A random obstacle map (`antroute generate --raster`): `kind` one of rooms, maze, blocks, its
/// `[[obstacles]]` layer naming the file `raster`, its cells attached.
#[pyfunction]
pub fn generate_raster(
    py: Python<'_>,
    size: u32,
    kind: &str,
    seed: u64,
    raster: &str,
) -> PyResult<PyScenario> {
    use antroute_core::generate::{RasterKind, generate_raster};
    let kind = RasterKind::parse(kind).map_err(to_py)?;
    py.detach(|| generate_raster(size, kind, seed, raster))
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
    presets::all_names()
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
