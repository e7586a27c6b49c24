"""deltalane: risk-bounded lane-change planning and validation.

The Rust core (``deltalane._core``) holds the scenario compiler, the exact
moments, the risk contours and the SOS planner; this package is the Python
front: the CLI, the figures and the highway-env harness.
"""

from deltalane._core import (
    ArgumentIndexError,
    ArgumentTypeError,
    DeltalaneError,
    Plan,
    Scenario,
    ScenarioError,
    ValidationReport,
    __version__,
    load_scenario,
    scenario_from_str,
)
from deltalane.planning import PlannerKind, plan, planner_kinds, planners
from deltalane.validation import validate
from deltalane.verification import VerifyReport, verify

__all__ = [
    "ArgumentIndexError",
    "ArgumentTypeError",
    "Plan",
    "plan",
    "planners",
    "planner_kinds",
    "PlannerKind",
    "DeltalaneError",
    "Scenario",
    "ScenarioError",
    "ValidationReport",
    "__version__",
    "load_scenario",
    "scenario_from_str",
    "validate",
    "verify",
    "VerifyReport",
]
