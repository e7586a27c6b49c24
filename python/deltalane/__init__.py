"""deltalane: risk-bounded lane-change planning and validation.

The Rust core (``deltalane._core``) holds the scenario compiler, the exact
moments, the risk contours and the SOS planner; this package is the Python
front: the CLI, the figures, the validation, the highway-env loop and the campaigns.
"""

from deltalane._core import (
    ArgumentIndexError,
    ArgumentTypeError,
    DeltalaneError,
    Plan,
    Scenario,
    ScenarioError,
    Trajectory,
    ValidationReport,
    __version__,
    load_scenario,
    scenario_from_str,
)
from deltalane.planning import PlannerKind, certify, plan, planner_kinds, planners
from deltalane.validation.montecarlo import validate
from deltalane.validation.verify import VerifyReport, verify

__all__ = [
    "ArgumentIndexError",
    "ArgumentTypeError",
    "Plan",
    "plan",
    "certify",
    "Trajectory",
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
