"""``deltalane.validate``: Monte Carlo validation of a trajectory (the Rust validator).

The uncertain parameters η of the scenario are sampled (sample ``k`` of a
seed is always the same sample) and each sample is tested exactly against
every obstacle along the piecewise-linear trajectory. The result holds

- the trajectory-level risk ``Prob(x(t) ∈ some obstacle at some t)``, overall
  and per obstacle,
- the pointwise risk curve ``t ↦ Prob(x(t) ∈ obstacle_j)`` on a time grid,
  which a certified plan bounds by Δ_j at every instant, with its maximum,
- the Cantelli bound the planner certifies, on the same grid,

every probability with a two-sided Clopper–Pearson interval.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from os import PathLike
from pathlib import Path
from typing import Any

from deltalane import _core
from deltalane._core import (
    DEFAULT_TIME_LIMIT_S,
    NO_TRAJECTORY,
    DeltalaneError,
    Estimate,
    ObstacleRisk,
    Plan,
    PlanSummary,
    Scenario,
    ValidationReport,
    ValidationSettings,
)
from deltalane.planning import as_scenario

__all__ = [
    "DEFAULT_TIME_LIMIT_S",
    "NO_TRAJECTORY",
    "Estimate",
    "ObstacleRisk",
    "PlanSummary",
    "ValidationReport",
    "ValidationSettings",
    "load_plan",
    "validate",
]

# ---------------------------------------------------------------------------
# Where the trajectory comes from


def load_plan(path: str | PathLike[str], planner: str | None = None) -> dict[str, Any]:
    """Reads a plan file written by ``deltalane plan --json``.

    A file holding several plans (``--planner all``) needs ``planner`` to
    pick one; :func:`deltalane.validation.verify.read_plan` makes it a
    :class:`deltalane.Plan`.
    """
    path = Path(path)
    try:
        doc = json.loads(path.read_text())
    except FileNotFoundError:
        raise
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as e:
        raise DeltalaneError(f"{path}: not a readable plan JSON file ({e})") from None
    plans = doc if isinstance(doc, list) else [doc]
    if not plans or not all(isinstance(p, dict) for p in plans):
        raise DeltalaneError(f"{path}: expected a plan object or a list of plan objects")
    if planner is not None:
        chosen = [p for p in plans if p.get("planner") == planner]
        if not chosen:
            have = ", ".join(str(p.get("planner")) for p in plans)
            raise DeltalaneError(f"{path}: no plan of planner {planner!r} (the file has: {have})")
        plans = chosen
    if len(plans) > 1:
        have = ", ".join(str(p.get("planner")) for p in plans)
        raise DeltalaneError(f"{path}: holds {len(plans)} plans ({have}); choose one with planner=...")
    plan = dict(plans[0])
    plan.setdefault("source", str(path))
    return plan


# ---------------------------------------------------------------------------


def validate(
    plan_or_waypoints: Plan | dict[str, Any] | str | PathLike[str] | Sequence[Sequence[float]],
    scenario: Scenario | str | PathLike[str],
    samples: int = 200_000,
    seed: int = 0,
    confidence: float = 0.95,
    grid: int = 101,
    stop_below: float | None = None,
    half_width: float | None = None,
    times: Sequence[float] | None = None,
    time_limit: float | None = DEFAULT_TIME_LIMIT_S,
    planner: str | None = None,
) -> ValidationReport:
    """Monte Carlo validation of a trajectory in ``scenario``.

    ``plan_or_waypoints`` is a :class:`deltalane.Plan`, a plan JSON file
    (``deltalane plan --json``) or its parsed content (read as a whole
    :class:`deltalane.Plan`, so a partial plan is refused), or a list of
    ``[x1, x2]`` waypoints; bare waypoints take ``times`` (default: equal
    pieces over the scenario's horizon). A plan's Δ per obstacle is what the
    result is compared with; bare waypoints are compared with the scenario's.
    ``planner`` picks one plan of a file holding several. The waypoints and
    times are checked in Rust (``Trajectory::check``), and a bad one is
    named.

    ``samples`` is the largest number of samples; ``stop_below`` (stop once
    the trajectory-level upper confidence bound is below it) and
    ``half_width`` (stop once the trajectory-level interval is narrower than
    twice it) may end the run earlier. Every interval is a two-sided
    Clopper–Pearson interval at ``confidence``; ``grid`` is the number of
    equally spaced times of the pointwise curves. The same inputs and seed
    give the same result, bit for bit.

    ``time_limit`` is the wall-clock budget in seconds (default
    :data:`DEFAULT_TIME_LIMIT_S`, 600 s; ``None``: no limit). A run that
    spends it stops with the samples drawn so far: ``stopped_by`` is then
    ``time_limit``, ``samples`` is below the number asked for, and every
    interval is that of the samples drawn (such a result depends on the
    machine's speed).

    A bad setting raises :class:`DeltalaneError` naming it (a wrong type,
    :class:`ArgumentTypeError`, also a ``TypeError``). The result is a
    :class:`ValidationReport` (frozen, picklable, ``to_json``/``from_json``
    exact); ``report.ok`` and each ``ObstacleRisk.verdict`` compare the
    pointwise interval with Δ.
    """
    # Imported here: deltalane.validation.verify reads plan files with load_plan.
    from deltalane.validation.verify import read_plan

    source = None
    trajectory: Any = plan_or_waypoints
    if isinstance(trajectory, (str, PathLike)):
        source = str(trajectory)
    if isinstance(trajectory, (str, PathLike, dict)):
        trajectory = read_plan(trajectory, planner)
    return _core.validate(
        as_scenario(scenario),
        trajectory,
        times=times,
        samples=samples,
        seed=seed,
        confidence=confidence,
        grid=grid,
        stop_below=stop_below,
        half_width=half_width,
        time_limit=time_limit,
        source=source,
    )
