"""The ``deltalane`` command line, run as a user would."""

import json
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
