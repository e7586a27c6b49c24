"""Planners and policies as plugins: what ``deltalane run --planner NAME`` runs.

Two kinds of plugin, told apart by their method:

* an **open-loop planner** has ``plan(scenario, delta) -> Trajectory``: it plans once, at t0,
  from the scenario's distributions (a :class:`deltalane.Scenario` whose Δ is ``delta``), like
  the built-in planners. Its trajectory is certified by :func:`deltalane.certify` (the
  planners' own certificate path) and the ego follows it; every row carries that status.
* a **closed-loop policy** has ``act(observation, info) -> action``: it drives the ego at every
  step from highway-env's observation and the environment's ``info``, in highway-env's action
  spaces. Its optional ``config`` (a dict) is merged into the environment's configuration
  (e.g. ``{"action": {"type": "DiscreteMetaAction"}, "observation": {"type": "Kinematics"}}``);
  its optional ``reset()`` is called before each episode.

A third kind, an ego that drives itself (``make_env(scenario, vehicles) -> LaneChangeEnv``), is
how the built-in ``mobil`` is registered.

A plugin is named either ``module:Name`` (``Name`` an attribute of the importable module
``module``; the working folder is importable, as with ``python -m``) or by an entry point of the
group :data:`ENTRY_POINT_GROUP` — where the built-in planners are registered too (see
``pyproject.toml``). A class is instantiated without arguments; any other object is used as is.
"""

from __future__ import annotations

import importlib
import os
import sys
from dataclasses import dataclass
from functools import cache
from importlib.metadata import entry_points
from typing import TYPE_CHECKING, Any, Protocol, runtime_checkable

from deltalane._core import DeltalaneError, Plan, Scenario, Trajectory
from deltalane.planning import certify, plan

if TYPE_CHECKING:
    from deltalane.sim.env import LaneChangeEnv

__all__ = [
    "BUILTIN",
    "ENTRY_POINT_GROUP",
    "GRID",
    "KINDS",
    "MEAN",
    "RRT_SOS",
    "SOS",
    "OpenLoopPlanner",
    "Plugin",
    "Policy",
    "RustPlanner",
    "SelfDriving",
    "plan_all",
    "plan_with",
    "plugin",
    "registered",
]

ENTRY_POINT_GROUP = "deltalane.planners"
"""The entry-point group of planner and policy plugins."""

KINDS = ("planner", "policy", "self-driving")
"""The kinds of plugin: open-loop planner, closed-loop policy, an ego that drives itself."""


@runtime_checkable
class OpenLoopPlanner(Protocol):
    """Plans once, at t0, from the distributions: a trajectory over the scenario's horizon."""

    def plan(self, scenario: Scenario, delta: float) -> Trajectory: ...


@runtime_checkable
class Policy(Protocol):
    """Drives the ego at every step: an action of the environment's action space."""

    def act(self, observation: Any, info: dict[str, Any]) -> Any: ...


@runtime_checkable
class SelfDriving(Protocol):
    """An ego that decides while driving (the built-in ``mobil``): its own environment."""

    def make_env(self, scenario: Scenario, vehicles: str) -> LaneChangeEnv: ...


class RustPlanner:
    """A planner of the Rust core (``deltalane.plan(…, planner=name)``) as a plugin; its plan
    keeps the planner's own status (``Infeasible``, ``TimeLimit``, …)."""

    def __init__(self, name: str) -> None:
        self.name = name

    def plan(self, scenario: Scenario, delta: float, reallocate: bool = True) -> Plan:
        return plan(scenario, delta=delta, planner=self.name, reallocate=reallocate)

    def __repr__(self) -> str:
        return f"RustPlanner({self.name!r})"


SOS, RRT_SOS, MEAN, GRID = (RustPlanner(n) for n in ("sos", "rrt-sos", "mean", "grid"))
"""The Rust planners, registered as entry points of :data:`ENTRY_POINT_GROUP`."""

BUILTIN = ("sos", "rrt-sos", "mean", "grid", "mobil")
"""The entry points ``pyproject.toml`` registers (the order of ``--planner``'s help)."""


@dataclass(frozen=True)
class Plugin:
    """A resolved plugin: its ``name`` (as selected), ``kind`` (one of :data:`KINDS`) and ``obj``."""

    name: str
    kind: str
    obj: Any


@cache
def registered() -> dict[str, Any]:
    """The entry points of :data:`ENTRY_POINT_GROUP`, by name (built-ins first)."""
    found = {ep.name: ep for ep in entry_points(group=ENTRY_POINT_GROUP)}
    return {**{n: found[n] for n in BUILTIN if n in found}, **found}


def _expected() -> str:
    return f"one of {', '.join(registered())}, or module:Name (a plugin, see deltalane.plugins)"


def _import(name: str) -> Any:
    module_name, _, attr = name.partition(":")
    if not module_name or not attr:
        raise DeltalaneError(f"--planner={name!r}: expected {_expected()}")
    cwd = os.getcwd()
    if cwd not in sys.path and "" not in sys.path:
        sys.path.insert(0, cwd)  # as `python -m` does: the working folder's modules are importable
    try:
        obj: Any = importlib.import_module(module_name)
    except ImportError as e:
        raise DeltalaneError(f"--planner={name!r}: cannot import module {module_name!r} ({e})") from None
    for part in attr.split("."):
        if not hasattr(obj, part):
            raise DeltalaneError(f"--planner={name!r}: module {module_name!r} has no attribute {attr!r}")
        obj = getattr(obj, part)
    return obj


@cache
def plugin(name: str) -> Plugin:
    """The plugin selected by ``name`` (an entry-point name or ``module:Name``), made once per
    process; a bad name, an import error or an object of no known kind is a ``DeltalaneError``."""
    if not isinstance(name, str) or not name.strip():
        raise DeltalaneError(f"--planner={name!r}: expected {_expected()}")
    if ":" in name:
        obj = _import(name)
    elif name in registered():
        obj = registered()[name].load()
    else:
        raise DeltalaneError(f"--planner={name!r}: expected {_expected()}")
    if isinstance(obj, type):
        try:
            obj = obj()
        except Exception as e:
            raise DeltalaneError(f"--planner={name!r}: {obj.__name__}() failed: {e}") from None
    for kind, protocol in zip(KINDS, (OpenLoopPlanner, Policy, SelfDriving), strict=True):
        if isinstance(obj, protocol):
            return Plugin(name, kind, obj)
    raise DeltalaneError(
        f"--planner={name!r}: {obj!r} has no plan(scenario, delta) (an open-loop planner) "
        "and no act(observation, info) (a closed-loop policy)"
    )


def plan_with(p: Plugin, scenario: Scenario, delta: float, reallocate: bool = True) -> Plan:
    """The plan of the open-loop planner ``p`` on ``scenario`` at ``delta``, named ``p.name``.

    A :class:`Trajectory` (or a :class:`Plan` of another name, whose trajectory is taken) is
    certified by :func:`deltalane.certify`; a :class:`Plan` already named ``p.name`` at this Δ
    (a built-in planner's, made by the same certificate path) is kept with its status.
    """
    try:
        if isinstance(p.obj, RustPlanner):
            out = p.obj.plan(scenario, delta, reallocate=reallocate)
        else:
            out = p.obj.plan(scenario, delta)
    except DeltalaneError:
        raise
    except Exception as e:
        raise DeltalaneError(
            f"planner {p.name!r}: plan(scenario, delta) failed: {type(e).__name__}: {e}"
        ) from e
    if isinstance(out, Plan) and out.planner == p.name and out.delta == delta:
        return out
    if isinstance(out, Plan):
        out = out.trajectory
    if not isinstance(out, Trajectory):
        raise DeltalaneError(
            f"planner {p.name!r}: plan(scenario, delta) returned {type(out).__name__}: "
            "expected a deltalane.Trajectory"
        )
    try:
        return certify(scenario, out, delta=delta, planner=p.name)
    except DeltalaneError as e:
        raise DeltalaneError(f"planner {p.name!r}: {e}") from None


def plan_all(scenario: Scenario, names: list[str], delta: float, reallocate: bool = True) -> dict[str, Plan]:
    """The plans of the open-loop planners among ``names`` at ``delta`` (:func:`plan_with`), by name.

    ``reallocate=False``: the built-in planners keep the scenario's even split of Δ under
    ``allocation = "total"`` (a replanning run, whose replans plan at the rule's Δ_j)."""
    out = {}
    for name in names:
        p = plugin(name)
        if p.kind == "planner":
            out[name] = plan_with(p, scenario, delta, reallocate)
    return out
