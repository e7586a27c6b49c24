//! Thin PyO3 bindings (`deltalane._core`). Every entry point converts Rust
//! errors into `deltalane.DeltalaneError` subclasses and runs behind
//! [`guard`], so a panic never crosses into Python.
//!
//! Bad arguments are `DeltalaneError`s too, whose message names the
//! argument and what is expected:
//!
//! - a wrong **value** — negative, out of range, non-finite, too large for
//!   the Rust integer type (never an `OverflowError`), an unknown name, an
//!   array of the wrong length or shape — raises `DeltalaneError`;
//! - a wrong Python **type** — a `str` where a number is expected, a list
//!   where a numpy array is, an array of another dtype — raises
//!   `ArgumentTypeError`, a subclass of both `DeltalaneError` and
//!   `TypeError`, so that `except DeltalaneError` catches every bad argument
//!   and `except TypeError` still catches the wrong types. Likewise a step
//!   index out of range raises `ArgumentIndexError` (`DeltalaneError` and
//!   `IndexError`).
//!
//! To keep that rule in one place the bindings take their arguments as
//! Python objects and read each through a helper of `args_py` (`arg`,
//! `arg_int`, `arg_f64`, `arg_unit`, `arg_array`, `finite`, `opt`); what
//! the core checks itself (a scenario's Δ and pieces, the validation
//! settings, a trajectory's times, a log's footprints) it reports with the
//! field's name.

mod args_py;
mod errors_py;
mod mcap_py;
mod montecarlo_py;
mod plan_py;
mod replan_py;
mod scenario_py;
mod sim_py;
mod trajectory_py;
mod verify_py;

use pyo3::prelude::*;

pub(crate) use errors_py::*;

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("DeltalaneError", py.get_type::<DeltalaneError>())?;
    m.add("ScenarioError", py.get_type::<ScenarioError>())?;
    for e in [&ARGUMENT_TYPE_ERROR, &ARGUMENT_INDEX_ERROR] {
        m.add(e.class(py)?.name()?, e.class(py)?)?;
    }
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("OUTLINE_SPACING", crate::mcap_log::OUTLINE_SPACING)?;
    m.add(
        "DEFAULT_TIME_LIMIT_S",
        crate::montecarlo::DEFAULT_TIME_LIMIT_S,
    )?;
    m.add_class::<scenario_py::PyScenario>()?;
    m.add_class::<scenario_py::PyRoad>()?;
    m.add_class::<scenario_py::PyGoal>()?;
    m.add_class::<scenario_py::PyVehicleMotion>()?;
    m.add_class::<replan_py::PyObservation>()?;
    m.add_class::<replan_py::PyLimits>()?;
    m.add_function(wrap_pyfunction!(scenario_py::load_scenario, m)?)?;
    m.add_function(wrap_pyfunction!(scenario_py::scenario_from_str, m)?)?;
    m.add_function(wrap_pyfunction!(scenario_py::check_delta, m)?)?;
    m.add_class::<plan_py::PyPlan>()?;
    m.add_function(wrap_pyfunction!(plan_py::plan_scenario, m)?)?;
    m.add_class::<trajectory_py::PyTrajectory>()?;
    m.add_function(wrap_pyfunction!(plan_py::certify, m)?)?;
    m.add(
        "DEFAULT_SCENARIO_TOML",
        include_str!("../../scenarios/highway_lane_change.toml"),
    )?;
    m.add_function(wrap_pyfunction!(plan_py::planners, m)?)?;
    m.add_function(wrap_pyfunction!(plan_py::plans_made, m)?)?;
    m.add_class::<plan_py::PyPlannerKind>()?;
    m.add_class::<plan_py::PyObstacleReport>()?;
    m.add_function(wrap_pyfunction!(plan_py::planner_kinds, m)?)?;
    m.add_class::<verify_py::PyVerifyReport>()?;
    m.add_function(wrap_pyfunction!(verify_py::verify_plan, m)?)?;
    m.add_function(wrap_pyfunction!(
        montecarlo_py::clopper_pearson_interval,
        m
    )?)?;
    m.add_function(wrap_pyfunction!(montecarlo_py::validate, m)?)?;
    m.add("NO_TRAJECTORY", montecarlo_py::no_trajectory())?;
    m.add_class::<montecarlo_py::PyValidationReport>()?;
    m.add_class::<montecarlo_py::PyObstacleRisk>()?;
    m.add_class::<montecarlo_py::PyEstimate>()?;
    m.add_class::<montecarlo_py::PyValidationSettings>()?;
    m.add_class::<montecarlo_py::PyPlanSummary>()?;
    m.add_function(wrap_pyfunction!(montecarlo_py::first_collisions, m)?)?;
    m.add_class::<mcap_py::PyEpisodeWriter>()?;
    m.add_class::<mcap_py::PyEpisodeLog>()?;
    m.add_class::<sim_py::PyEpisodeTrace>()?;
    m.add_function(wrap_pyfunction!(sim_py::footprint_contact, m)?)?;
    Ok(())
}
