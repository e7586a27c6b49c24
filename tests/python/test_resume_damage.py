"""``deltalane run --resume`` on a damaged or foreign run folder: a named error, nothing changed.

Each case used to end in a traceback (``JSONDecodeError`` for a damaged middle line or a
non-JSON ``run.json``, ``KeyError`` for a missing setting or an unknown planner), or worse, to be
accepted: a row with k = 5000 in a 6-episode run made a run of 13 rows that reported
``complete: false`` with exit code 0. Only a last line cut short (what a kill in the middle of
an append leaves) is dropped, and then the run completes.
"""

from __future__ import annotations

import json
import shutil
from collections.abc import Callable
from pathlib import Path

import pytest
from deltalane.campaign import read_jsonl
from deltalane.cli import main

HIGHWAY = Path(__file__).resolve().parents[2] / "scenarios" / "highway_lane_change.toml"
EPISODES, SEED, PLANNERS = 6, 3, ["sos", "mean"]


@pytest.fixture(scope="module")
def finished(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A complete run of 6 episodes of sos and mean (rows in (planner, k) order: sos first)."""
    out = tmp_path_factory.mktemp("resume") / "run"
    argv = [
        "run", str(HIGHWAY), "--seed", str(SEED), "--episodes", str(EPISODES), "--planner", *PLANNERS,
        "--workers", "1", "--no-logs", "--no-progress", "--out", str(out),
    ]  # fmt: skip
    assert main(argv) == 0
    return out


def lines_of(run: Path) -> list[str]:
    return (run / "episodes.jsonl").read_text().splitlines()


def write_lines(run: Path, lines: list[str]) -> None:
    (run / "episodes.jsonl").write_text("".join(line + "\n" for line in lines))


def edit_row(n: int, change: Callable[[dict], object], whole: bool = False) -> Callable[[Path], None]:
    """Changes row ``n`` (0-based) of ``episodes.jsonl`` in place (``whole``: replaces it by what
    ``change`` returns)."""

    def damage(run: Path) -> None:
        lines = lines_of(run)
        row = json.loads(lines[n])
        new = change(row)
        lines[n] = json.dumps(new if whole else row)
        write_lines(run, lines)

    return damage


def edit_run_json(change: Callable[[dict], None]) -> Callable[[Path], None]:
    def damage(run: Path) -> None:
        doc = json.loads((run / "run.json").read_text())
        change(doc)
        (run / "run.json").write_text(json.dumps(doc))

    return damage


def cut_middle_line(run: Path) -> None:
    lines = lines_of(run)
    lines[3] = lines[3][:40]  # a line cut short that is not the last
    write_lines(run, lines)


def nan_in_row_3(run: Path) -> None:
    lines = lines_of(run)
    lines[2] = lines[2].replace('"wall_time": ', '"wall_time": NaN, "was": ')  # Python's json writes NaN
    write_lines(run, lines)


def cut_from(n: int) -> Callable[[Path], None]:
    """Keeps rows 0 … n − 1 (an interrupted run)."""
    return lambda run: write_lines(run, lines_of(run)[:n])


def add_row(change: Callable[[dict], None]) -> Callable[[Path], None]:
    """An interrupted run (rows 0 … 2 kept) with a copy of row 0, changed, appended."""

    def damage(run: Path) -> None:
        lines = lines_of(run)[:3]
        row = json.loads(lines[0])
        change(row)
        write_lines(run, [*lines, json.dumps(row)])

    return damage


CASES = {
    "a damaged middle line": (cut_middle_line, "episodes.jsonl: line 4: not JSON (Unterminated string"),
    "a row that is not an object": (
        edit_row(1, lambda r: [r["k"]], whole=True),
        "line 2: a JSON list; expected one JSON",
    ),
    "NaN in a row": (nan_in_row_3, "line 3: NaN is not a JSON number"),
    "run.json that is not JSON": (
        lambda run: (run / "run.json").write_text('{"seed": 3,'),
        "run.json: not JSON (Expecting property name enclosed in double quotes at line 1, column 12)",
    ),
    "run.json that is a list": (
        lambda run: (run / "run.json").write_text("[]"),
        "run.json: a JSON list; expected an object (the run's settings)",
    ),
    "run.json without a seed": (edit_run_json(lambda d: d.pop("seed")), "run.json: no 'seed'"),
    "run.json with a seed that is text": (
        edit_run_json(lambda d: d.update(seed="3")),
        "run.json: seed='3': expected int",
    ),
    "run.json with a seed beyond u64": (
        edit_run_json(lambda d: d.update(seed=2**64)),
        "run.json: --seed = 18446744073709551616: expected an integer ≥ 0",
    ),
    "run.json with planners as text": (
        edit_run_json(lambda d: d.update(planners="sos")),
        "run.json: planners='sos': expected list",
    ),
    "a row of a planner the run does not have": (
        edit_row(1, lambda r: r.update(planner="astar")),
        "line 2: planner='astar': expected one of this run's (sos, mean)",
    ),
    "a row without a planner": (edit_row(0, lambda r: r.pop("planner")), "line 1: planner=None"),
    "a row from outside the run (k = 5000)": (
        add_row(lambda r: r.update(k=5000)),
        f"line 4: k=5000: expected an episode of this run, 0 to {EPISODES - 1}",
    ),
    "a row with k as text": (edit_row(2, lambda r: r.update(k="2")), "line 3: k='2': expected an episode"),
    "an episode given twice": (
        add_row(lambda r: None),
        "line 4: episode k=0 of sos again (line 1 has it already)",
    ),
    "a row of another seed": (
        edit_row(0, lambda r: r.update(seed=4)),
        "line 1: seed=4: expected this run's seed, 3",
    ),
    "a row of another delta": (
        edit_row(0, lambda r: r.update(delta=0.5)),
        "line 1: delta=0.5: expected this run's delta, 0.05",
    ),
    "a row without a field the summary reads": (
        edit_row(4, lambda r: r.pop("overlap_steps")),
        "line 5: no 'overlap_steps' field; expected an episode row of `deltalane run`",
    ),
    "a row with a flag that is text": (
        edit_row(0, lambda r: r.update(sim_collision="no")),
        "line 1: sim_collision='no': expected bool",
    ),
    "a row with a count that is a flag": (
        edit_row(0, lambda r: r.update(instants=True)),
        "line 1: instants=True: expected int",
    ),
    "a row with a clearance that is text": (
        edit_row(0, lambda r: r["min_clearance"].update(leader="far")),
        "line 1: min_clearance.leader='far': expected int or float or null",
    ),
}


@pytest.mark.parametrize("case", list(CASES))
def test_a_damaged_run_folder_is_a_named_error_and_is_left_as_it_was(
    case: str, finished: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    damage, message = CASES[case]
    run = tmp_path / "run"
    shutil.copytree(finished, run)
    damage(run)
    before = {p.name: p.read_bytes() for p in run.iterdir()}
    assert main(["run", "--resume", str(run), "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert message in err, err
    assert str(run) in err  # the file is named with its folder
    assert {p.name: p.read_bytes() for p in run.iterdir()} == before


def test_a_last_line_cut_short_is_dropped_and_the_run_completes(finished: Path, tmp_path: Path) -> None:
    run = tmp_path / "run"
    shutil.copytree(finished, run)
    lines = lines_of(run)
    (run / "episodes.jsonl").write_text("".join(line + "\n" for line in lines[:5]) + lines[5][:60])
    assert main(["run", "--resume", str(run), "--no-progress"]) == 0
    strip = {"wall_time", "planning_time"}  # wall-clock fields: the resumed episodes have their own
    mine = [{k: v for k, v in r.items() if k not in strip} for r in read_jsonl(run / "episodes.jsonl")]
    assert mine == [
        {k: v for k, v in r.items() if k not in strip} for r in read_jsonl(finished / "episodes.jsonl")
    ]
    assert json.loads((run / "summary.json").read_text())["complete"]


def test_an_interrupted_run_with_its_own_rows_only_completes(finished: Path, tmp_path: Path) -> None:
    run = tmp_path / "run"
    shutil.copytree(finished, run)
    cut_from(4)(run)
    assert main(["run", "--resume", str(run), "--no-progress"]) == 0
    rows = read_jsonl(run / "episodes.jsonl")
    assert [(r["planner"], r["k"]) for r in rows] == [(p, k) for p in PLANNERS for k in range(EPISODES)]
