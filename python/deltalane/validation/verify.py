"""``deltalane.verify``: re-verify a saved plan against its scenario (the Rust checks)."""

from __future__ import annotations

import json
from os import PathLike
from typing import Any

from deltalane._core import Plan, Scenario, VerifyReport, verify_plan
from deltalane.planning import as_scenario
from deltalane.validation.montecarlo import load_plan

__all__ = ["verify", "read_plan", "VerifyReport"]


def read_plan(source: Plan | dict[str, Any] | str | PathLike[str], planner: str | None = None) -> Plan:
    """A :class:`deltalane.Plan` from a plan, its parsed JSON, or a plan JSON file.

    A file holding several plans (``deltalane plan --planner all --json``)
    needs ``planner`` to pick one. A file that is not a plan raises
    :class:`deltalane.DeltalaneError` naming the file and the field.
    """
    if isinstance(source, Plan):
        return source
    if isinstance(source, dict):
        return Plan.from_json(json.dumps(source), "<plan>")
    doc = load_plan(source, planner=planner)
    doc.pop("source", None)
    return Plan.from_json(json.dumps(doc), str(source))


def verify(
    plan_or_path: Plan | dict[str, Any] | str | PathLike[str],
    scenario: Scenario | str | PathLike[str],
    delta: float | None = None,
    segments: int | None = None,
    planner: str | None = None,
) -> VerifyReport:
    """Re-verifies a plan against ``scenario``, trusting nothing it says about itself.

    The certificate's entries are rebuilt from the scenario and the
    waypoints, its stored Gram matrices re-checked, the exact minima, the
    limits and the risk figures recomputed, and the stored status, message,
    Δ, allocation, knots and scenario hash compared with what the checks
    give. ``delta`` and ``segments`` are the overrides the plan was made with
    (``deltalane plan --delta/--segments``); ``planner`` picks one plan of a
    file holding several. ``report.verified`` is true when
    ``report.problems`` is empty.
    """
    return verify_plan(
        read_plan(plan_or_path, planner), as_scenario(scenario), delta=delta, segments=segments
    )
