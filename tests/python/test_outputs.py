"""The run folder's files against their reference, ``docs/outputs.md``, and parquet against jsonl.

A real small campaign (the highway scenario, sos, mean and mobil, a few episodes) is run once;
every field its ``episodes.jsonl``/``episodes.parquet`` rows and its ``summary.json`` hold must be
documented, and every documented field must be there.
"""

from __future__ import annotations

import json
import re
from pathlib import Path
from typing import Any

import pyarrow.parquet as pq
import pytest
from deltalane.campaign import read_jsonl
from deltalane.campaign.output import flat_row
from deltalane.cli import main

ROOT = Path(__file__).resolve().parents[2]
DOC = ROOT / "docs" / "outputs.md"
HIGHWAY = ROOT / "scenarios" / "highway_lane_change.toml"
PLANNERS = ["sos", "mean", "mobil"]
RATE, SPREAD = ("count", "n", "rate", "ci"), ("min", "p50", "p90", "max")
ONLY_SOMETIMES = {"resumed", "worker_model.episode_s", "worker_model.start_s"}  # --resume; no --workers


@pytest.fixture(scope="module")
def run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("outputs") / "run"
    argv = ["run", str(HIGHWAY), "--episodes", "4", "--seed", "2", "--planner", *PLANNERS]
    assert main([*argv, "--workers", "1", "--no-logs", "--no-progress", "--out", str(out)]) == 0
    return out


def _expand(name: str) -> list[str]:
    m = re.search(r"\{([^}]*)\}", name)
    if m is None:
        return [name]
    return [x for part in m.group(1).split(",") for x in _expand(name[: m.start()] + part + name[m.end() :])]


def documented(section: str) -> set[str]:
    """The field paths of the table under ``## <section>`` (rates and spreads expanded)."""
    text = DOC.read_text(encoding="utf-8")
    body = text.split(f"## {section}", 1)[1].split("\n## ", 1)[0]
    out: set[str] = set()
    for line in body.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) < 3 or not cells[0].startswith("`"):
            continue
        unit = cells[1]
        for name in re.findall(r"`([^`]+)`", cells[0]):
            for path in _expand(name):
                out.add(path)
                if "rate" in unit:
                    out.update(f"{path}.{k}" for k in RATE)
                if "spread" in unit:
                    out.update(f"{path}.{k}" for k in SPREAD)
    return out


def leaves(doc: Any, prefix: str, names: dict[str, str]) -> set[str]:
    """The dotted paths of the leaves of ``doc`` (lists and nulls are leaves), with the names of
    planners, vehicles and parameters replaced by their placeholders (``names``)."""
    if not isinstance(doc, dict):
        return {prefix}
    out: set[str] = set()
    for key, value in doc.items():
        part = names.get(key, key)
        out |= leaves(value, f"{prefix}.{part}" if prefix else part, names)
    return out


def covered(path: str, docs: set[str]) -> bool:
    """``path`` is documented, or lies under a documented field (its keys are described there),
    or is a documented object that is null here (a spread or percentile without values)."""
    return any(path == d or path.startswith(d + ".") or d.startswith(path + ".") for d in docs)


def test_every_row_field_is_documented_and_every_documented_field_is_there(run: Path) -> None:
    rows = read_jsonl(run / "episodes.jsonl")
    names = {v: "<vehicle>" for v in rows[0]["min_clearance"]} | {p: "<parameter>" for p in rows[0]["eta"]}
    actual = set().union(*(leaves(r, "", {}) for r in rows))
    actual = {
        ".".join(names.get(part, part) if i else part for i, part in enumerate(p.split("."))) for p in actual
    }
    docs = documented("episodes.jsonl and episodes.parquet")
    assert sorted(actual - docs) == [], "fields missing from docs/outputs.md"
    assert sorted(docs - actual) == [], "documented fields the rows do not have"


def test_every_summary_field_is_documented_and_every_documented_field_is_there(run: Path) -> None:
    summary = json.loads((run / "summary.json").read_text())
    vehicles = list(summary["vehicle_deltas"])
    names = {p: "<planner>" for p in PLANNERS} | {v: "<vehicle>" for v in vehicles}
    actual = leaves(summary, "", names)
    docs = documented("summary.json")
    assert [p for p in sorted(actual) if not covered(p, docs)] == [], "fields missing from docs/outputs.md"
    missing = [d for d in sorted(docs - ONLY_SOMETIMES) if not covered(d, actual)]
    assert missing == [], "documented fields summary.json does not have"


def test_parquet_holds_the_rows_of_jsonl_flattened(run: Path) -> None:
    rows = read_jsonl(run / "episodes.jsonl")
    table = pq.read_table(run / "episodes.parquet")
    assert table.num_rows == len(rows) == 4 * len(PLANNERS)
    flat = [flat_row(r) for r in rows]
    assert table.column_names == list(flat[0])
    assert "eta.leader_offset" in table.column_names and "min_clearance.follower" in table.column_names
    assert table.to_pylist() == flat
