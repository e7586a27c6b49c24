"""``deltalane.plan``: risk-bounded planning from Python (the Rust planners)."""

from __future__ import annotations

from os import PathLike

from deltalane._core import Plan, PlannerKind, Scenario, load_scenario, plan_scenario, planner_kinds, planners

__all__ = ["plan", "planners", "planner_kinds", "PlannerKind", "as_scenario"]


def as_scenario(scenario: Scenario | str | PathLike[str]) -> Scenario:
    """A loaded scenario, or the scenario file at this path."""
    return scenario if isinstance(scenario, Scenario) else load_scenario(scenario)


def plan(
    scenario: Scenario | str | PathLike[str],
    delta: float | None = None,
    planner: str = "sos",
    segments: int | None = None,
    time_limit: float | None = None,
) -> Plan:
    """Plans a trajectory; ``delta`` and ``segments`` override the scenario's.

    ``planner`` is one of :func:`planners` (``sos``, ``rrt-sos``, ``mean``,
    ``grid``). The result's ``status`` is ``Certified`` only when the SOS
    certificate of every piece × obstacle × constraint passed both
    independent checks and the trajectory keeps every limit of the scenario.
    ``time_limit`` is the wall-clock budget in seconds (default 60); when it
    runs out the status is ``TimeLimit``.
    """
    return plan_scenario(
        as_scenario(scenario), delta=delta, planner=planner, segments=segments, time_limit=time_limit
    )
