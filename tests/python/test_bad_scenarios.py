"""Bad scenario files at the command line: exit code 2 and a message naming the file and the field,
before any planning or simulation. Each case is a shipped scenario with one line changed; each used
to be accepted (and ``deltalane run`` then failed inside highway-env with a TypeError, or hung)."""

import json
import re
import subprocess
import sys

import pytest


def run_cli(*args, timeout=300):
    return subprocess.run(
        [sys.executable, "-m", "deltalane.cli", *map(str, args)],
        capture_output=True,
        text=True,
        timeout=timeout,
    )


def edited(scenarios_dir, tmp_path, name, old, new, out="bad.toml"):
    """`scenarios/<name>` with the line starting `old` replaced by `new`, written to tmp_path/out."""
    text = (scenarios_dir / name).read_text()
    lines = text.splitlines()
    hits = [i for i, line in enumerate(lines) if line.startswith(old)]
    assert hits, f"{old!r} not in {name}"
    lines[hits[0]] = new
    path = tmp_path / out
    path.write_text("\n".join(lines) + "\n")
    return path


HIGHWAY = "highway_lane_change.toml"

# (scenario, line to replace, replacement, expected message)
BAD = [
    (HIGHWAY, "speed = 25.0", "speed = nan", "ego.speed = NaN: expected a finite number ≥ 0 [m/s]"),
    (HIGHWAY, "speed = 25.0", "speed = inf", "ego.speed = inf"),
    (HIGHWAY, "speed = 25.0", "speed = -25", "ego.speed = -25"),
    (HIGHWAY, "length = 5.0", "length = nan", "ego.length = NaN"),
    (
        HIGHWAY,
        "lane_width = 4.0",
        "lane_width = inf",
        "road.lane_width = inf: expected a number in (0, 100] [m]",
    ),
    (HIGHWAY, "length = 400.0", "length = inf", "road.length = inf"),
    (
        HIGHWAY,
        "lanes = 2",
        "lanes = 1000000000000000000",
        "road.lanes = 1000000000000000000: expected 1 to 16",
    ),
    (HIGHWAY, "goal_x1 =", "goal_x1 = [-inf, inf]", "ego.goal_x1 = [-inf, inf]"),
    (HIGHWAY, "x1_speed_min =", "x1_speed_min = nan", "limits.x1_speed_min = NaN"),
    (
        HIGHWAY,
        "x2 = [-1.0, 5.0]",
        "x2 = [-1.0, 3.0]",
        "ego.goal_lane = 1: its centre x2 = 4: outside limits.x2",
    ),
    ("example_c.toml", "goal =", "goal = [nan, 1]", "ego.goal = [NaN, 1]"),
    (
        "example_c.toml",
        "start =",
        "start = [3.0, -1.0]",
        "ego.start = [3, -1]: x1 = 3: outside limits.x1 = [-1, 1]",
    ),
    (
        "example_c.toml",
        "eta2 =",
        'eta2 = { dist = "normal", mean = 1e300, std = 1e300 }',
        "parameters.eta2: normal needs a finite variance",
    ),
    (
        "example_c.toml",
        "eta2 =",
        'eta2 = { dist = "normal", mean = 1e100, std = 1.0 }',
        "obstacle[0] 'disk': E[P] or E[P²] would have coefficients beyond the floating-point range",
    ),
]


@pytest.mark.parametrize(("name", "old", "new", "message"), BAD, ids=[b[2] for b in BAD])
def test_scenario_check_names_the_field(scenarios_dir, tmp_path, name, old, new, message):
    bad = edited(scenarios_dir, tmp_path, name, old, new)
    r = run_cli("scenario", "check", bad)
    assert r.returncode == 2, r.stdout
    assert f"{bad}: 1 problem:\n  - {message}" in r.stderr
    assert "Traceback" not in r.stderr


@pytest.mark.parametrize(
    ("old", "new", "message"),
    [
        ("lane_width = 4.0", "lane_width = inf", "road.lane_width = inf"),
        ("speed = 25.0", "speed = nan", "ego.speed = NaN"),
    ],
)
def test_run_refuses_the_file_before_the_simulator(scenarios_dir, tmp_path, old, new, message):
    """These two used to end in a TypeError inside highway-env."""
    bad = edited(scenarios_dir, tmp_path, HIGHWAY, old, new)
    out = tmp_path / "run"
    r = run_cli("run", bad, "--episodes", "1", "--no-logs", "--no-progress", "--out", out, timeout=120)
    assert r.returncode == 2, r.stderr
    assert str(bad) in r.stderr and message in r.stderr
    assert "Traceback" not in r.stderr
    assert not out.exists()


def test_scenario_check_checks_every_file(scenarios_dir, tmp_path):
    """`scenario check a bad c` used to stop at the bad file and never check c."""
    bad = edited(scenarios_dir, tmp_path, HIGHWAY, "speed = 25.0", "speed = nan")
    worse = edited(scenarios_dir, tmp_path, "example_c.toml", "goal =", "goal = [nan, 1]", out="worse.toml")
    a, c = scenarios_dir / "example_a.toml", scenarios_dir / "example_c.toml"
    r = run_cli("scenario", "check", a, bad, c, worse)
    assert r.returncode == 2
    assert f"{a}: ok" in r.stdout and f"{c}: ok" in r.stdout
    assert f"{bad}: 1 problem" in r.stderr and f"{worse}: 1 problem" in r.stderr
    assert "2 of 4 files failed" in r.stderr
    good = run_cli("scenario", "check", a, c)
    assert good.returncode == 0 and good.stderr == ""


def test_plan_delta_keeps_an_obstacles_own_delta(scenarios_dir, tmp_path):
    """Example C's obstacle declared at Δ = 0.01, planned with --delta 0.3: it used to be planned
    (and certified) at 0.3, with a risk bound of 0.2999 on it."""
    text = (
        (scenarios_dir / "example_c.toml")
        .read_text()
        .replace('name = "disk"\n', 'name = "disk"\ndelta = 0.01\n')
    )
    path = tmp_path / "own_delta.toml"
    path.write_text(text)
    out = tmp_path / "plan.json"
    r = run_cli("plan", path, "--delta", "0.3", "--json", out)
    assert r.returncode == 0, r.stderr
    assert re.search(r"disk +Δ_j = 0.01 .* max along the path (\S+)", r.stdout), r.stdout
    assert float(re.search(r"max along the path (\S+)", r.stdout).group(1)) <= 0.01
    doc = json.loads(out.read_text())
    assert doc["status"] == "Certified" and doc["delta"] == 0.3
    disk = doc["obstacles"][0]
    assert disk["name"] == "disk" and disk["delta"] == 0.01
    assert disk["max_risk_bound"] <= 0.01 + 1e-9
