//! PyO3 bindings of antroute-core. Its modules mirror the core's; nothing else lives here.

mod continuous;
mod errors;
mod fleet;
mod fleet_flight;
mod flight;
mod pareto;
mod path;
mod planner;
mod pyobject;
mod ring;
mod scenario;

use pyo3::prelude::*;

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add_class::<scenario::PyScenario>()?;
    m.add_class::<flight::PyFlight>()?;
    m.add_class::<fleet_flight::PyFleetFlight>()?;
    m.add_function(wrap_pyfunction!(scenario::presets_list, m)?)?;
    m.add_function(wrap_pyfunction!(scenario::preset_toml, m)?)?;
    m.add_function(wrap_pyfunction!(scenario::read_scenario_text, m)?)?;
    m.add_function(wrap_pyfunction!(scenario::generate, m)?)?;
    m.add_function(wrap_pyfunction!(scenario::generate_raster, m)?)?;
    m.add_function(wrap_pyfunction!(planner::plan, m)?)?;
    m.add_function(wrap_pyfunction!(planner::resolve_parameters, m)?)?;
    m.add_function(wrap_pyfunction!(fleet::plan_fleet, m)?)?;
    m.add_function(wrap_pyfunction!(fleet::check_fleet, m)?)?;
    m.add_function(wrap_pyfunction!(path::check_route, m)?)?;
    m.add_function(wrap_pyfunction!(pareto::pareto, m)?)?;
    m.add_function(wrap_pyfunction!(continuous::trajectory_waypoints, m)?)?;
    m.add_function(wrap_pyfunction!(ring::polygon_fault, m)?)?;
    m.add("ScenarioError", py.get_type::<errors::ScenarioError>())?;
    m.add("ParameterError", py.get_type::<errors::ParameterError>())?;
    m.add("LimitError", py.get_type::<errors::LimitError>())?;
    m.add("InternalError", py.get_type::<errors::InternalError>())?;
    m.add("PLANNERS", antroute_core::planner::names())?;
    // the result's schema, read off the core's structs: (field, only some results have it)
    use antroute_core::planner::schema;
    let fields = |fields: Vec<schema::Field>| -> Vec<(&str, bool)> {
        fields.into_iter().map(|f| (f.name, f.optional)).collect()
    };
    m.add("RESULT_FIELDS", fields(schema::result_fields()))?;
    m.add("ITERATION_FIELDS", fields(schema::iteration_fields()))?;
    m.add("PLANNER_INFO", planner::planner_info())?;
    let fleet_planners = fleet::fleet_planners();
    m.add(
        "FLEET_PLANNERS",
        fleet_planners.iter().map(|(n, _)| *n).collect::<Vec<_>>(),
    )?;
    m.add("FLEET_PLANNER_INFO", fleet_planners)?;
    use antroute_core::planner::aco;
    m.add("HEURISTICS", aco::HEURISTICS.to_vec())?;
    m.add("VARIANTS", aco::VARIANTS.to_vec())?;
    m.add("PHEROMONES", aco::PHEROMONES.to_vec())?;
    m.add("RADAR_MODES", aco::RADAR_MODES.to_vec())?;
    m.add("WALKS", aco::WALKS.to_vec())?;
    m.add("HEIGHT_RANGE_M", antroute_core::scenario::HEIGHT_RANGE_M)?;
    m.add(
        "RADAR_HEIGHT_RANGE_M",
        antroute_core::scenario::RADAR_HEIGHT_RANGE_M,
    )?;
    m.add("MAX_DEM_POINTS", antroute_core::scenario::MAX_DEM_POINTS)?;
    m.add("MAX_MAP_CELLS", antroute_core::scenario::MAX_MAP_CELLS)?;
    m.add("MAX_RADARS", antroute_core::scenario::MAX_RADARS)?;
    m.add(
        "MAX_NO_FLY_ZONES",
        antroute_core::scenario::MAX_NO_FLY_ZONES,
    )?;
    m.add("MAX_WALKS", aco::MAX_WALKS)?;
    // every key of a scenario file: (key, what it allows, which check decides it)
    m.add("SCENARIO_KEYS", antroute_core::scenario::key_reference())?;
    m.add(
        "RASTER_KINDS",
        antroute_core::generate::RASTER_KINDS.to_vec(),
    )?;
    m.add(
        "PHEROMONE_STRATEGIES",
        antroute_core::flight::STRATEGIES.to_vec(),
    )?;
    Ok(())
}
