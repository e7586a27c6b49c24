"""Scenario ``i`` of a suite: drawn from its own random stream, written as a scenario file, compiled.

Scenario ``i`` draws from ``random.Random("<name>/<seed>/<i>")`` (Python's string seeding is
SHA-512 based and stable across versions; only ``random()`` is used), so it depends on the suite's
name, seed, template and ``vary`` and on ``i`` alone: adding scenarios at the end of a suite
changes none before them, and its id ``<name>/<i>`` names the same scenario.

Difficulty ``d = min(1, i / (ramp − 1))`` grades every ``[easy, hard]`` quantity of ``[vary]``:
its value is drawn uniformly from the part ``spread`` of the range centred at
``easy + d · (hard − easy)`` (clipped to the range); the probabilities ``free_lane`` and
``cut_in`` are ``easy + d · (hard − easy)`` exactly. Harder scenarios have more vehicles, smaller
gaps, larger position uncertainty, more spread speeds, slower leaders, more cut-ins and fewer free
lanes (with the shipped ``suites/highway.toml``).

What a scenario holds (x1 longitudinal from the ego's start, lane k centred at x2 = k · w):

* ``lanes`` from ``vary.lanes`` (uniform); the ego in a uniform lane ``e`` at ``ego_speed``; its
  goal the neighbouring lane ``g`` (the only one from an outer lane, else either, uniformly), in
  the window ``goal_window · ego_speed · (tf − t0)``;
* a slower **leader** in the ego's lane, ``5 m + gap`` ahead and ``leader_speed_drop`` slower,
  unless the lane is **free** (probability ``free_lane``);
* with probability ``cut_in``, a **cut-in**: a vehicle changing into the goal lane from the lane
  beyond it (or from the ego's lane, ahead of the leader, when there is none), at a lateral speed
  Uniform(v ± ``cut_in_lateral_spread``) with v from ``cut_in_lateral_speed``, towards lane g;
* the other vehicles (``vehicles`` in all) in uniform lanes at uniform places in
  [−60 m, 120 m], each at least ``5 m + gap`` from the vehicles of its lane and from the ego (not
  between the ego and its leader), with speeds ``ego_speed ± speed_spread``; a vehicle with no
  such place after 20 tries is left out;
* every vehicle's position offset Uniform(±``offset``), its length, width and shape from
  ``template.vehicle``.
"""

from __future__ import annotations

import random
from dataclasses import dataclass
from typing import Any

from deltalane._core import DeltalaneError, scenario_from_str
from deltalane.suite.file import Suite
from deltalane.suite.toml_text import scenario_text

__all__ = ["Generated", "generate", "generate_all", "scenario_doc"]

PLACE_TRIES = 20
"""Tries to find a place for a surrounding vehicle before it is left out."""

SPAN = (-60.0, 120.0)
"""[m] Where the other vehicles are placed along x1, relative to the ego's start."""

CAR = 5.0
"""[m] Added to a gap: centre to centre is ``CAR + gap``."""


@dataclass(frozen=True)
class Generated:
    """One scenario of a suite: its id, index, difficulty, what it holds, its TOML text."""

    id: str
    index: int
    name: str
    difficulty: float
    lanes: int
    vehicles: int
    leader: bool
    cut_in: bool
    text: str

    @property
    def file_name(self) -> str:
        """``<name>.toml`` (the id with ``/`` as ``-``)."""
        return f"{self.name}.toml"

    def compile(self) -> Any:
        """The scenario, compiled from :attr:`text` by the loader of every scenario file."""
        return scenario_from_str(self.text, self.file_name)


class _Draw:
    def __init__(self, suite: Suite, index: int) -> None:
        self.rng = random.Random(f"{suite.name}/{suite.seed}/{index}")
        self.d = suite.difficulty(index)
        self.vary = suite.vary

    def u(self) -> float:
        return self.rng.random()

    def graded(self, key: str) -> float:
        easy, hard = (float(x) for x in self.vary[key])
        centre = easy + self.d * (hard - easy)
        half = 0.5 * float(self.vary["spread"]) * abs(hard - easy)
        lo, hi = max(min(easy, hard), centre - half), min(max(easy, hard), centre + half)
        return lo + self.u() * (hi - lo)

    def chance(self, key: str) -> bool:
        easy, hard = (float(x) for x in self.vary[key])
        return self.u() < easy + self.d * (hard - easy)

    def pick(self, n: int) -> int:
        return min(n - 1, int(self.u() * n))


def _r(x: float) -> float:
    """Rounded to 1 cm (or 0.01 m/s): readable files, exact round trips."""
    return round(x, 2)


def scenario_doc(suite: Suite, index: int) -> tuple[dict[str, Any], dict[str, Any]]:
    """The scenario file's tables for scenario ``index`` of ``suite``, and what it holds (lanes,
    vehicles, leader, cut-in)."""
    draw = _Draw(suite, index)
    t = suite.template
    w = float(t.get("road", {}).get("lane_width", 4.0))
    lanes_lo, lanes_hi = suite.vary["lanes"]
    lanes = lanes_lo + draw.pick(lanes_hi - lanes_lo + 1)
    ego_lane = draw.pick(lanes)
    if ego_lane == 0:
        goal = 1
    elif ego_lane == lanes - 1:
        goal = ego_lane - 1
    else:
        goal = ego_lane + (1 if draw.u() < 0.5 else -1)
    speed = _r(draw.graded("ego_speed"))
    n = round(draw.graded("vehicles"))
    duration = float(t["horizon"]["tf"]) - float(t["horizon"]["t0"])
    lo, hi = suite.vary["goal_window"]
    vehicles: list[dict[str, Any]] = []
    occupied: dict[int, list[float]] = {k: [] for k in range(lanes)}
    base = dict(t["vehicle"])

    def add(name: str, lane: int, x1: float, v: float, extra: dict[str, Any] | None = None) -> None:
        half = _r(draw.graded("offset"))
        offset = {"dist": "uniform", "low": -half, "high": half} if half > 0 else 0.0
        vehicles.append(
            {
                "name": name,
                "lane": lane,
                "x1": _r(x1),
                "speed": _r(max(0.0, v)),
                "offset": offset,
                **base,
                **(extra or {}),
            }
        )
        occupied[lane].append(x1)

    leader_x = None
    has_leader = n >= 1 and not draw.chance("free_lane")
    if has_leader:
        leader_x = CAR + draw.graded("gap")
        add("leader", ego_lane, leader_x, speed - draw.graded("leader_speed_drop"))
    cut_in = len(vehicles) < n and draw.chance("cut_in")
    if cut_in:
        beyond = goal + (goal - ego_lane)
        source = beyond if 0 <= beyond < lanes else ego_lane
        gap = CAR + draw.graded("gap")
        x1 = (leader_x + gap) if (source == ego_lane and leader_x is not None) else gap * (0.5 + draw.u())
        x1 = max(x1, CAR + gap) if source == ego_lane else x1
        lateral = draw.graded("cut_in_lateral_speed") * (1.0 if goal > source else -1.0)
        spread = float(suite.vary["cut_in_lateral_spread"])
        lat = (
            {"dist": "uniform", "low": _r(lateral - spread), "high": _r(lateral + spread)}
            if spread > 0
            else _r(lateral)
        )
        add("cut_in", source, x1, speed - draw.u() * draw.graded("speed_spread"), {"lateral_speed": lat})
    others = 0
    while len(vehicles) < n:
        others += 1
        lane = draw.pick(lanes)
        gap = CAR + draw.graded("gap")
        v = speed + (2.0 * draw.u() - 1.0) * draw.graded("speed_spread")
        for _ in range(PLACE_TRIES):
            x1 = SPAN[0] + draw.u() * (SPAN[1] - SPAN[0])
            clear = all(abs(x1 - o) >= gap for o in occupied[lane])
            if lane == ego_lane:
                clear = clear and abs(x1) >= gap and (leader_x is None or x1 > leader_x or x1 < 0)
            if clear:
                add(f"car{others}", lane, x1, v)
                break
        else:
            n -= 1  # no place: left out
    ego = dict(t["ego"])
    ego.update(
        start=[0.0, _r(ego_lane * w)],
        speed=speed,
        goal_lane=goal,
        goal_x1=[_r(lo * speed * duration), _r(hi * speed * duration)],
    )
    limits = dict(t.get("limits", {}))
    limits["x2"] = [-w / 4, _r((lanes - 1) * w + w / 4)]
    road = {"lanes": lanes, **t.get("road", {})}
    doc: dict[str, Any] = {
        "name": f"{suite.name}-{index:03d}",
        "description": "",
        "horizon": dict(t["horizon"]),
        "road": road,
        "ego": ego,
        "planner": dict(t["planner"]),
        "limits": limits,
        "vehicle": vehicles,
    }
    facts = {"lanes": lanes, "vehicles": len(vehicles), "leader": has_leader, "cut_in": cut_in}
    return doc, facts


def generate(suite: Suite, index: int) -> Generated:
    """Scenario ``index`` of ``suite`` (any index ≥ 0, also beyond ``suite.scenarios``), compiled
    once: a scenario the compiler refuses is a :class:`~deltalane.DeltalaneError` naming the suite,
    the scenario's id and the compiler's problems (a template field out of its range)."""
    if index < 0:
        raise DeltalaneError(f"scenario index {index}: expected ≥ 0")
    doc, facts = scenario_doc(suite, index)
    sid, d = suite.scenario_id(index), suite.difficulty(index)
    situation = ("a leader" if facts["leader"] else "free lane") + (", a cut-in" if facts["cut_in"] else "")
    what = f"{facts['lanes']} lanes, {facts['vehicles']} vehicles, {situation}"
    doc["description"] = f"{sid} of suite {suite.name} (seed {suite.seed}), difficulty {d:.3f}: {what}"
    text = scenario_text(doc, [f"Generated by deltalane from the suite {suite.path}: scenario {sid}."])
    g = Generated(id=sid, index=index, name=doc["name"], difficulty=d, text=text, **facts)
    try:
        g.compile()
    except DeltalaneError as e:
        raise DeltalaneError(
            f"{suite.path}: scenario {sid} does not compile (check [template]): {e}"
        ) from None
    return g


def generate_all(suite: Suite) -> list[Generated]:
    """Every scenario of ``suite``, in index order."""
    return [generate(suite, i) for i in range(suite.scenarios)]
