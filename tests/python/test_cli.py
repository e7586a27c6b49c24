"""The ``deltalane`` command line, run as a user would."""

import json
import os
import subprocess
import sys

import pytest
from deltalane.cli import main


def run_cli(*args):
    return subprocess.run(
        [sys.executable, "-m", "deltalane.cli", *map(str, args)], capture_output=True, text=True, timeout=300
    )


def test_scenario_check_prints_polynomials(scenarios_dir, capsys):
    assert main(["scenario", "check", str(scenarios_dir / "example_a.toml")]) == 0
    out = capsys.readouterr().out
    assert "E[P]   = -x1^2 - x2^2 + 0.133333" in out
    assert "E[P^2] = x1^4 + 2*x1^2*x2^2 + x2^4 - 0.266667*x1^2 - 0.266667*x2^2 + 0.018387" in out


def test_scenario_check_reports_bad_files_with_exit_code_2(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text('name = "x"\n[horizon]\nt0 = 1.0\ntf = 0.0\n')
    r = run_cli("scenario", "check", bad)
    assert r.returncode == 2
    assert "bad.toml" in r.stderr and "Traceback" not in r.stderr


def test_contours_writes_a_png(scenarios_dir, tmp_path):
    for name in ["example_a", "example_b", "highway_lane_change"]:
        out = tmp_path / f"{name}.png"
        assert (
            main(["contours", str(scenarios_dir / f"{name}.toml"), "--resolution", "120", "--out", str(out)])
            == 0
        )
        assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        assert out.stat().st_size > 10_000


@pytest.mark.parametrize("planner", ["sos", "mean", "grid"])
def test_plan_json_has_the_documented_fields(scenarios_dir, tmp_path, planner):
    out = tmp_path / "plan.json"
    main(["plan", str(scenarios_dir / "example_c.toml"), "--planner", planner, "--json", str(out)])
    doc = json.loads(out.read_text())
    for key in ["status", "waypoints", "times", "length", "solve_time_s", "delta", "obstacles"]:
        assert key in doc
    assert len(doc["waypoints"]) == len(doc["times"]) == 3
    assert "max_risk_bound" in doc["obstacles"][0]


def test_plan_all_draws_the_comparison(scenarios_dir, tmp_path):
    png = tmp_path / "plans.png"
    rc = main(["plan", str(scenarios_dir / "example_c.toml"), "--planner", "all", "--plot", str(png)])
    assert rc == 0
    assert png.stat().st_size > 10_000


@pytest.mark.parametrize(
    "args, named",
    [
        # each of these used to be an OverflowError with exit code 1, the code of "not certified"
        (
            ["plan", "example_c.toml", "--segments", "-1"],
            "argument --segments: '-1': expected an integer ≥ 1",
        ),
        (["plan", "example_c.toml", "--segments", "99999999999999999999"], "argument --segments: '9999"),
        (
            ["plan", "example_c.toml", "--segments", "four"],
            "argument --segments: 'four': expected an integer",
        ),
        (["sweep", "example_c.toml", "--out", "x", "--samples", "0"], "argument --samples: '0'"),
        (["sweep", "example_c.toml", "--out", "x", "--seed", "-5"], "argument --seed: '-5'"),
        (["sweep", "example_c.toml", "--out", "x", "--grid", "-1"], "argument --grid: '-1'"),
        (["sweep", "example_c.toml", "--out", "x", "--sim", "--episodes", "0"], "argument --episodes: '0'"),
        (["sweep", "example_c.toml", "--out", "x", "--sim", "--workers", "-2"], "argument --workers: '-2'"),
        (["contours", "example_a.toml", "--out", "x.png", "--resolution", "0"], "argument --resolution: '0'"),
        (["demo", "highway_lane_change.toml", "--episodes", "-300"], "argument --episodes: '-300'"),
        (["plan", "example_c.toml", "--time-limit", "-1"], "argument --time-limit: '-1': expected a finite"),
        (["validate", "example_c.toml", "--time-limit", "inf"], "argument --time-limit: 'inf'"),
        (["sweep", "example_c.toml", "--out", "x", "--time-limit", "nan"], "argument --time-limit: 'nan'"),
        (
            ["run", "highway_lane_change.toml", "--episodes", str(2**64)],
            "argument --episodes: '18446744073709551616'",
        ),
    ],
)
def test_integer_arguments_out_of_range_are_usage_errors(
    scenarios_dir, tmp_path, monkeypatch, capsys, args, named
):
    monkeypatch.chdir(tmp_path)  # nothing may be written, here or anywhere
    args = [str(scenarios_dir / a) if a.endswith(".toml") else a for a in args]
    assert main(args) == 2
    assert named in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []


def test_a_contour_map_finer_than_its_limit_is_refused_before_any_work(scenarios_dir, tmp_path, capsys):
    """``--resolution 1000000`` used to build a 10¹² point grid: unbounded memory."""
    out = tmp_path / "c.png"
    assert (
        main(
            ["contours", str(scenarios_dir / "example_a.toml"), "--resolution", "1000000", "--out", str(out)]
        )
        == 2
    )
    assert "resolution = 1000000: expected an integer from 2 to 2000" in capsys.readouterr().err
    assert not out.exists()


def test_the_core_checks_the_number_of_pieces(scenarios_dir, capsys):
    """The argument type lets any u64 through; how many pieces a plan may have is the core's rule."""
    assert main(["plan", str(scenarios_dir / "example_c.toml"), "--segments", str(2**64 - 1)]) == 2
    assert (
        f"segments = {2**64 - 1} is out of range: expected an integer from 1 to 64" in capsys.readouterr().err
    )


def run_into_closed_pipe(*args):
    """Runs the CLI with its stdout a pipe nobody reads any more (``deltalane … | head -1`` once
    head has gone): every write fails with EPIPE."""
    read, write = os.pipe()
    os.close(read)
    try:
        return subprocess.run(
            [sys.executable, "-m", "deltalane.cli", *map(str, args)],
            stdout=write,
            stderr=subprocess.PIPE,
            text=True,
            timeout=300,
        )
    finally:
        os.close(write)


@pytest.mark.parametrize("command", ["scenario", "run"])
def test_a_reader_that_goes_away_ends_the_command_quietly(scenarios_dir, tmp_path, command):
    """``deltalane scenario check scenarios/*.toml | head -1`` used to end in a BrokenPipeError
    traceback; now the command stops with the code of a process ended by SIGPIPE (141)."""
    if command == "scenario":
        args = ["scenario", "check", *sorted(scenarios_dir.glob("*.toml"))]
    else:
        args = ["run", scenarios_dir / "highway_lane_change.toml", "--episodes", "2", "--workers", "1",
                "--no-progress", "--no-logs", "--out", tmp_path / "run"]  # fmt: skip
    r = run_into_closed_pipe(*args)
    assert r.returncode == 141, r.stderr
    assert r.stderr == ""
