"""``deltalane.plan`` and ``deltalane.certify``: risk-bounded planning from Python (the Rust
planners), and the planners' certificate for any trajectory."""

from __future__ import annotations

from collections.abc import Sequence
from os import PathLike

from deltalane._core import (
    DEFAULT_SCENARIO_TOML,
    Plan,
    PlannerKind,
    Scenario,
    Trajectory,
    load_scenario,
    plan_scenario,
    planner_kinds,
    planners,
    scenario_from_str,
)
from deltalane._core import certify as certify_trajectory

__all__ = [
    "DEFAULT_SCENARIO",
    "Trajectory",
    "as_scenario",
    "certify",
    "default_scenario",
    "plan",
    "planner_kinds",
    "planners",
    "PlannerKind",
]

DEFAULT_SCENARIO = "highway_lane_change.toml"
"""The default scenario (``scenarios/highway_lane_change.toml``, built into the package)."""


def default_scenario() -> Scenario:
    """The default scenario: the two-lane highway lane change, as built into the package."""
    return scenario_from_str(DEFAULT_SCENARIO_TOML, name=DEFAULT_SCENARIO)


def as_scenario(scenario: Scenario | str | PathLike[str]) -> Scenario:
    """A loaded scenario, or the scenario file at this path."""
    return scenario if isinstance(scenario, Scenario) else load_scenario(scenario)


def plan(
    scenario: Scenario | str | PathLike[str],
    delta: float | None = None,
    planner: str = "sos",
    segments: int | None = None,
    time_limit: float | None = None,
    warm_start: Trajectory | Plan | None = None,
    deltas: Sequence[float] | None = None,
    reallocate: bool = True,
) -> Plan:
    """Plans a trajectory; ``delta`` and ``segments`` override the scenario's.

    ``planner`` is one of :func:`planners` (``sos``, ``rrt-sos``, ``mean``,
    ``grid``). The result's ``status`` is ``Certified`` only when the SOS
    certificate of every piece × obstacle × constraint passed both
    independent checks and the trajectory keeps every limit of the scenario.
    ``time_limit`` is the wall-clock budget in seconds (default 60); when it
    runs out the status is ``TimeLimit``. ``warm_start``: a trajectory (typically the previous
    plan of a replanning ego) resampled at the knot times and tried as the first start of the
    SCP planners. Under ``allocation = "total"``, ``sos`` chooses each obstacle's Δ_j (iterative
    risk allocation, Σ Δ_j ≤ Δ) unless ``reallocate`` is False; ``deltas`` sets the Δ_j to start
    from (one per obstacle, kept to the scenario's allocation rule).
    """
    return plan_scenario(
        as_scenario(scenario),
        delta=delta,
        planner=planner,
        segments=segments,
        time_limit=time_limit,
        warm_start=warm_start,
        deltas=deltas,
        reallocate=reallocate,
    )


def certify(
    scenario: Scenario | str | PathLike[str],
    trajectory: Trajectory | Plan,
    delta: float | None = None,
    planner: str | None = None,
) -> Plan:
    """Certifies any trajectory as the planners certify theirs; ``delta`` overrides the scenario's Δ.

    ``trajectory`` is a :class:`Trajectory` (knot times from the scenario's
    t0 to its tf, one waypoint ``[x1, x2]`` per time) or a :class:`Plan`'s.
    The result is a :class:`Plan` named ``planner`` (default ``"external"``)
    whose status is ``Certified`` when the SOS certificate of every piece ×
    obstacle × constraint passes both independent checks and every limit of
    the scenario holds, else ``NotCertified``; its certificate, verification
    and risk figures are those ``plan`` gives a trajectory of its own.
    """
    return certify_trajectory(as_scenario(scenario), trajectory, delta=delta, planner=planner)
