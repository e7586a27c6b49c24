"""A suite file (``suites/*.toml``), read and checked: every problem at once, named by file and field.

A suite file has three tables (``docs/suites.md`` describes them with an example):

* ``[suite]``: ``name``, ``description``, ``seed``, ``scenarios`` (how many to generate) and
  ``ramp`` (scenario ``i`` has difficulty ``d = min(1, i / (ramp − 1))``);
* ``[template]``: the tables every generated scenario shares, as in a scenario file
  (``horizon``, ``ego``, ``planner``, ``limits``, ``road``) and ``vehicle``, the quantities every
  surrounding vehicle shares (``length``, ``width``, ``shape``, …); what the suite generates
  (the lanes, the ego's start, speed and goal, the road's x2 limits) may not be in it;
* ``[vary]``: the generated quantities, each ``[easy, hard]``: their value at ``d = 0`` and ``d = 1``
  (``lanes``: a range drawn uniformly, not graded).
"""

from __future__ import annotations

import math
import os
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import tomllib

from deltalane._core import DeltalaneError

__all__ = ["GENERATED", "MAX_SCENARIOS", "MAX_SUITE_BYTES", "MAX_VEHICLES", "VARY", "Suite", "load_suite"]

MAX_SCENARIOS = 10_000
"""At most this many scenarios in one suite (each is compiled to be listed)."""

MAX_VEHICLES = 10
"""At most this many surrounding vehicles in a generated scenario."""

MAX_SUITE_BYTES = 256 * 1024
"""A suite file larger than this is refused before it is parsed."""

MAX_LANES = 8
"""``vary.lanes`` may reach this many lanes at most."""

NAME = re.compile(r"^[a-z0-9][a-z0-9_-]{0,63}$")
"""A suite's name: it starts each scenario id (``<name>/<index>``) and file name."""

GENERATED = {
    "name": "the suite names each scenario <suite>-<index>",
    "description": "the suite describes each scenario",
    "road.lanes": "generated from vary.lanes",
    "ego.start": "generated: the ego's lane",
    "ego.speed": "generated from vary.ego_speed",
    "ego.goal": "generated: the goal lane",
    "ego.goal_lane": "generated: the lane next to the ego's",
    "ego.goal_x1": "generated from vary.goal_window",
    "limits.x2": "generated: the road's width",
    "vehicle.lane": "generated",
    "vehicle.x1": "generated from vary.gap",
    "vehicle.speed": "generated from vary.ego_speed, vary.leader_speed_drop and vary.speed_spread",
    "vehicle.offset": "generated from vary.offset",
    "vehicle.lateral_speed": "generated from vary.cut_in_lateral_speed",
    "vehicle.name": "generated",
}
"""Template keys the suite generates, and why they may not be given."""

TEMPLATE_TABLES = ("horizon", "ego", "planner", "limits", "road", "vehicle")

# kind, low, high (inclusive unless said), what is expected
VARY: dict[str, tuple[str, float, float, str]] = {
    "lanes": ("int_range", 2, MAX_LANES, f"a range [low, high] of lane counts within 2 … {MAX_LANES}"),
    "vehicles": ("int_pair", 1, MAX_VEHICLES, f"[easy, hard] vehicle counts within 1 … {MAX_VEHICLES}"),
    "gap": ("pair", 1.0, 500.0, "[easy, hard] gaps between vehicles in a lane [m], within 1 … 500"),
    "ego_speed": ("pair", 1.0, 60.0, "[easy, hard] ego speeds [m/s], within 1 … 60"),
    "leader_speed_drop": ("pair", 0.0, 30.0, "[easy, hard] leader speeds below the ego's [m/s], 0 … 30"),
    "speed_spread": ("pair", 0.0, 20.0, "[easy, hard] spreads of the other speeds [m/s], 0 … 20"),
    "offset": ("pair", 0.0, 20.0, "[easy, hard] half-widths of the Uniform position offsets [m], 0 … 20"),
    "free_lane": ("pair", 0.0, 1.0, "[easy, hard] probabilities of no leader, within 0 … 1"),
    "cut_in": ("pair", 0.0, 1.0, "[easy, hard] probabilities of a cut-in, within 0 … 1"),
    "cut_in_lateral_speed": ("pair", 0.05, 5.0, "[easy, hard] cut-in lateral speeds [m/s], 0.05 … 5"),
    "cut_in_lateral_spread": ("number", 0.0, 2.0, "a half-width [m/s] of the Uniform lateral speed, 0 … 2"),
    "goal_window": ("window", 0.0, 3.0, "[low, high] factors of ego_speed · (tf − t0), 0 ≤ low < high ≤ 3"),
    "spread": (
        "number",
        0.0,
        1.0,
        "the share of each [easy, hard] range drawn around its graded value, 0 … 1",
    ),
}
"""The keys of ``[vary]``: all required."""


@dataclass(frozen=True)
class Suite:
    """A checked suite file."""

    path: str
    name: str
    description: str
    seed: int
    scenarios: int
    ramp: int
    template: dict[str, dict[str, Any]]
    vary: dict[str, Any]
    hash: str = field(default="")
    """SHA-256 of the file's bytes (a bench refuses to resume with another suite)."""

    def difficulty(self, index: int) -> float:
        """Scenario ``index``'s difficulty in [0, 1]: ``min(1, index / (ramp − 1))``, independent of
        ``scenarios``, so adding scenarios at the end changes none before them."""
        return min(1.0, index / (self.ramp - 1))

    def scenario_id(self, index: int) -> str:
        """``<name>/<index>``, the index zero-padded to three digits (or more)."""
        return f"{self.name}/{index:03d}"


def _is_number(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def _is_int(v: Any) -> bool:
    return isinstance(v, int) and not isinstance(v, bool)


def _check_vary(vary: Any, problems: list[str]) -> dict[str, Any]:
    if not isinstance(vary, dict):
        problems.append("vary: expected a table")
        return {}
    for key in vary:
        if key not in VARY:
            problems.append(f"vary.{key}: unknown key; expected one of {', '.join(VARY)}")
    out: dict[str, Any] = {}
    for key, (kind, low, high, expected) in VARY.items():
        at = f"vary.{key}"
        if key not in vary:
            problems.append(f"{at}: missing; expected {expected}")
            continue
        v = vary[key]
        if kind == "number":
            ok = _is_number(v) and low <= v <= high
        else:
            pair = isinstance(v, list) and len(v) == 2
            ok = pair and all((_is_int if kind.startswith("int") else _is_number)(x) for x in v)
            ok = ok and all(low <= x <= high for x in v)
            if ok and kind == "int_range":
                ok = v[0] <= v[1]
            if ok and kind == "window":
                ok = v[0] < v[1]
        if not ok:
            problems.append(f"{at} = {v!r}: expected {expected}")
        else:
            out[key] = v
    return out


def _check_template(template: Any, problems: list[str]) -> dict[str, dict[str, Any]]:
    if not isinstance(template, dict):
        problems.append("template: expected a table of scenario tables")
        return {}
    out: dict[str, dict[str, Any]] = {}
    for key, table in template.items():
        if key in GENERATED:
            problems.append(f"template.{key}: {GENERATED[key]}; remove it")
            continue
        if key not in TEMPLATE_TABLES:
            problems.append(f"template.{key}: unknown table; expected some of {', '.join(TEMPLATE_TABLES)}")
            continue
        if not isinstance(table, dict):
            problems.append(f"template.{key}: expected a table")
            continue
        for k in table:
            if f"{key}.{k}" in GENERATED:
                problems.append(f"template.{key}.{k}: {GENERATED[f'{key}.{k}']}; remove it")
        out[key] = {k: v for k, v in table.items() if f"{key}.{k}" not in GENERATED}
    for key in ("horizon", "ego", "planner", "vehicle"):
        if key not in out and f"template.{key}" not in " ".join(problems):
            problems.append(f"template.{key}: missing; expected the {key} table every scenario shares")
    horizon = out.get("horizon", {})
    if not all(_is_number(horizon.get(k)) for k in ("t0", "tf")) and "horizon" in out:
        problems.append("template.horizon: expected numbers t0 and tf (the compiler checks the rest)")
    return out


def _check_head(head: Any, problems: list[str]) -> dict[str, Any]:
    if not isinstance(head, dict):
        problems.append("suite: expected a table with name, seed and scenarios")
        return {}
    known = {"name", "description", "seed", "scenarios", "ramp"}
    for k in head:
        if k not in known:
            problems.append(f"suite.{k}: unknown key; expected some of {', '.join(sorted(known))}")
    name = head.get("name")
    if not isinstance(name, str) or not NAME.match(name):
        problems.append(
            f"suite.name = {name!r}: expected 1 to 64 of a-z, 0-9, '_' and '-', "
            "starting with a letter or digit"
        )
    if not isinstance(head.get("description", ""), str):
        problems.append("suite.description: expected a string")
    seed = head.get("seed")
    if not _is_int(seed) or not 0 <= seed < 2**64:
        problems.append(f"suite.seed = {seed!r}: expected an integer in 0 … 2^64 − 1")
    n = head.get("scenarios")
    if not _is_int(n) or not 1 <= n <= MAX_SCENARIOS:
        problems.append(f"suite.scenarios = {n!r}: expected an integer in 1 … {MAX_SCENARIOS}")
    ramp = head.get("ramp", n if _is_int(n) else 2)
    if not _is_int(ramp) or not 2 <= ramp <= MAX_SCENARIOS:
        problems.append(
            f"suite.ramp = {ramp!r}: expected an integer in 2 … {MAX_SCENARIOS} "
            "(the scenarios to full difficulty)"
        )
    return {"ramp": ramp, **head}


def parse_suite(text: str, path: str, digest: str = "") -> Suite:
    """The suite in ``text`` (read from ``path``, which names it in errors), checked."""
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise DeltalaneError(f"{path}: not valid TOML ({e})") from None
    problems: list[str] = []
    for key in doc:
        if key not in ("suite", "template", "vary"):
            problems.append(f"{key}: unknown table; expected [suite], [template] and [vary]")
    for key in ("suite", "template", "vary"):
        if key not in doc:
            problems.append(f"[{key}]: missing table")
    head = _check_head(doc.get("suite", {}), problems)
    template = _check_template(doc.get("template", {}), problems)
    vary = _check_vary(doc.get("vary", {}), problems)
    if problems:
        s = "" if len(problems) == 1 else "s"
        raise DeltalaneError(
            f"{path}: {len(problems)} problem{s}:\n" + "\n".join(f"  - {p}" for p in problems)
        )
    return Suite(
        path=path,
        name=head["name"],
        description=head.get("description", ""),
        seed=head["seed"],
        scenarios=head["scenarios"],
        ramp=head["ramp"],
        template=template,
        vary=vary,
        hash=digest,
    )


def load_suite(path: str | os.PathLike[str]) -> Suite:
    """Reads and checks the suite file at ``path`` (a :class:`~deltalane.DeltalaneError` naming the
    file and every bad field); does not generate its scenarios (:func:`deltalane.suite.generate`)."""
    import hashlib

    p = Path(path)
    try:
        size = p.stat().st_size
        if size > MAX_SUITE_BYTES:
            raise DeltalaneError(f"{p}: {size} bytes, more than the {MAX_SUITE_BYTES} a suite file may have")
        data = p.read_bytes()
    except FileNotFoundError:
        raise DeltalaneError(f"{p}: no such suite file") from None
    except OSError as e:
        raise DeltalaneError(f"{p}: cannot be read ({e.strerror or e})") from None
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError:
        raise DeltalaneError(f"{p}: not UTF-8 text; expected a suite TOML file") from None
    return parse_suite(text, str(p), hashlib.sha256(data).hexdigest())
