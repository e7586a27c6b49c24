//! Thin PyO3 bindings (`deltalane._core`). Every entry point converts Rust
//! errors into `deltalane.DeltalaneError` subclasses and runs behind
//! [`guard`], so a panic never crosses into Python.

mod errors_py;
mod mcap_py;
mod montecarlo_py;
mod plan_py;
mod scenario_py;
mod sim_py;
mod verify_py;

use pyo3::prelude::*;

pub(crate) use errors_py::*;

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("DeltalaneError", py.get_type::<DeltalaneError>())?;
    m.add("ScenarioError", py.get_type::<ScenarioError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("OUTLINE_SPACING", crate::mcap_log::OUTLINE_SPACING)?;
    m.add_class::<scenario_py::PyScenario>()?;
    m.add_function(wrap_pyfunction!(scenario_py::load_scenario, m)?)?;
    m.add_function(wrap_pyfunction!(scenario_py::scenario_from_str, m)?)?;
    m.add_class::<plan_py::PyPlan>()?;
    m.add_function(wrap_pyfunction!(plan_py::plan_scenario, m)?)?;
    m.add_function(wrap_pyfunction!(plan_py::planners, m)?)?;
    m.add_class::<verify_py::PyVerifyReport>()?;
    m.add_function(wrap_pyfunction!(verify_py::verify_plan, m)?)?;
    m.add_function(wrap_pyfunction!(
        montecarlo_py::clopper_pearson_interval,
        m
    )?)?;
    m.add_function(wrap_pyfunction!(montecarlo_py::validate_json, m)?)?;
    m.add_function(wrap_pyfunction!(montecarlo_py::first_collisions, m)?)?;
    m.add_class::<mcap_py::PyEpisodeWriter>()?;
    m.add_class::<sim_py::PyEpisodeTrace>()?;
    m.add_function(wrap_pyfunction!(sim_py::footprint_contact, m)?)?;
    Ok(())
}
