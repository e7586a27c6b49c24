"""Monte Carlo validation from Python and the command line (``deltalane.validate``, ``sweep``).

Every run has a fixed seed; the thresholds come from the statistics: a
certified plan promises ``Prob(x(t) ∈ obstacle) ≤ Δ`` per obstacle and per
instant, so the Clopper–Pearson upper bound must not exceed Δ; closed-form
probabilities must lie in the 99.9 % interval.
"""

import csv
import json
import math
import pickle
import re
import time
from pathlib import Path

import deltalane
import numpy as np
import pytest
from deltalane._core import clopper_pearson_interval
from deltalane.cli import main
from deltalane.validation.montecarlo import DEFAULT_TIME_LIMIT_S, ValidationReport
from deltalane.validation.sweep import run_sweep
from matplotlib.image import imread

SAMPLES = 50_000
SCENARIOS = Path(__file__).resolve().parents[2] / "scenarios"

# The documented columns of calibration.csv (README, "Monte Carlo validation").
CSV_COLUMNS = [
    "planner",
    "delta",
    "status",
    "length",
    "bound_max",
    "pointwise_max",
    "pointwise_lo",
    "pointwise_hi",
    "pointwise_obstacle",
    "pointwise_time",
    "trajectory_risk",
    "trajectory_lo",
    "trajectory_hi",
    "bound_ok",
    "samples",
    "stopped_by",
]


def stationary_scenario(parameter: str, expr: str, point: tuple[float, float]):
    """A one-obstacle scenario whose ego starts and ends at ``point``."""
    return deltalane.scenario_from_str(
        f"""
name = "stationary"
[horizon]
t0 = 0.0
tf = 1.0
[ego]
start = [{point[0]}, {point[1]}]
goal = [{point[0]}, {point[1]}]
[planner]
delta = 0.1
segments = 1
[parameters]
{parameter}
[[obstacle]]
name = "disk"
expr = "{expr}"
"""
    )


def check_consistent(result, samples):
    """Relations that hold exactly, whatever the samples: a collision at a grid time is a
    collision at some time, and a collision with one obstacle is a collision with any."""
    r = result.trajectory_risk
    assert r.n == result.samples == samples
    assert 0.0 <= r.lo <= r.p <= r.hi <= 1.0
    for j, o in enumerate(result.per_obstacle):
        assert o.pointwise_max.hits <= o.trajectory_risk.hits <= r.hits
        assert o.pointwise_max.p == result.pointwise[j].max()
        assert o.pointwise_max.hi == result.pointwise_hi[j].max()
        assert np.all(result.pointwise_lo[j] <= result.pointwise[j])
        assert np.all(result.pointwise[j] <= result.pointwise_hi[j])


@pytest.mark.parametrize(
    ("name", "delta"),
    [
        ("example_c", 0.01),
        ("example_c", 0.1),
        ("example_c", 0.3),
        ("highway_lane_change", 0.05),
        ("highway_lane_change", 0.1),
        ("highway_lane_change", 0.3),
    ],
)
def test_certified_sos_plan_has_pointwise_risk_below_delta(scenarios_dir, name, delta):
    sc = deltalane.load_scenario(scenarios_dir / f"{name}.toml")
    p = deltalane.plan(sc, delta=delta, planner="sos")
    assert p.status == "Certified", p.message
    result = deltalane.validate(p, sc, samples=SAMPLES, seed=1)
    check_consistent(result, SAMPLES)
    for j, o in enumerate(result.per_obstacle):
        assert o.delta == pytest.approx(delta)
        # The guarantee: per obstacle, at every instant (here every grid time).
        assert result.pointwise_hi[j].max() <= delta, (o.name, o.pointwise_max)
        assert o.verdict == "ok"
        # The validator's Cantelli curve is the bound the planner certified.
        assert o.bound_max <= delta * (1 + 1e-9)
    assert result.ok
    # The report states the trajectory-level risk beside the pointwise one.
    doc = json.loads(result.to_json())
    assert set(doc["trajectory_risk"]) >= {"hits", "n", "p", "lo", "hi", "confidence"}
    assert doc["plan"]["status"] == "Certified" and doc["plan"]["planner"] == "sos"


def test_mean_plan_exceeds_delta_on_example_c(scenarios_dir):
    sc = deltalane.load_scenario(scenarios_dir / "example_c.toml")
    p = deltalane.plan(sc, planner="mean")
    result = deltalane.validate(p, sc, samples=SAMPLES, seed=2)
    check_consistent(result, SAMPLES)
    disk = result.obstacle("disk")
    assert disk.pointwise_max.lo > sc.delta
    assert disk.verdict == "violated"
    assert not result.ok


def normal_cdf(z: float) -> float:
    return 0.5 * math.erfc(-z / math.sqrt(2.0))


@pytest.mark.parametrize(
    ("parameter", "expr", "point", "exact"),
    [
        # r ~ Uniform[0.2, 0.6], point at distance d: Prob(r ≥ d) = (0.6 − d) / 0.4.
        *[
            pytest.param(
                'r = { dist = "uniform", low = 0.2, high = 0.6 }',
                "r^2 - x1^2 - x2^2",
                (0.6 * d, 0.8 * d),
                min(1.0, max(0.0, (0.6 - d) / 0.4)),
                id=f"uniform-radius-d{d}",
            )
            for d in (0.1, 0.3, 0.5, 0.59, 0.7)
        ],
        # disk of radius 0.5 centred at (c, 0), c ~ Normal(0.3, 0.2), point at the origin:
        # Prob(|c| ≤ 0.5) = Φ(1) − Φ(−4).
        pytest.param(
            'c = { dist = "normal", mean = 0.3, std = 0.2 }',
            "0.25 - (x1 - c)^2 - x2^2",
            (0.0, 0.0),
            normal_cdf(1.0) - normal_cdf(-4.0),
            id="normal-centre",
        ),
    ],
)
def test_stationary_point_matches_the_closed_form(parameter, expr, point, exact):
    sc = stationary_scenario(parameter, expr, point)
    n = 100_000
    result = deltalane.validate([point, point], sc, samples=n, seed=3, confidence=0.999, grid=11)
    r = result.trajectory_risk
    assert r.confidence == 0.999
    assert r.lo <= exact <= r.hi, (r, exact)
    if exact == 0.0:
        assert r.hits == 0
    if exact == 1.0:
        assert r.hits == n
    # Static obstacle, stationary point: colliding at some time = colliding at every time.
    assert np.all(result.pointwise[0] == r.p)
    assert result.obstacle("disk").trajectory_risk == r


def test_same_seed_gives_identical_json(scenarios_dir):
    sc = deltalane.load_scenario(scenarios_dir / "highway_lane_change.toml")
    p = deltalane.plan(sc, planner="mean")
    a = deltalane.validate(p, sc, samples=20_000, seed=7).to_json()
    b = deltalane.validate(p, sc, samples=20_000, seed=7).to_json()
    c = deltalane.validate(p, sc, samples=20_000, seed=8).to_json()
    assert a == b
    assert a != c  # the seed is used


def test_plan_object_plan_file_and_waypoints_agree(scenarios_dir, tmp_path):
    path = scenarios_dir / "example_c.toml"
    p = deltalane.plan(path, planner="sos")
    plan_file = tmp_path / "plan.json"
    assert main(["plan", str(path), "--json", str(plan_file)]) == 0
    kw = dict(samples=20_000, seed=4)

    def doc(source, **more):
        return json.loads(deltalane.validate(source, path, **kw, **more).to_json())

    from_plan = doc(p)
    from_file = doc(plan_file)
    from_points = doc(p.waypoints, times=p.times)
    # example_c's plan has equal pieces, so the default times are the plan's.
    default_times = doc(p.waypoints)
    assert from_file["plan"].pop("source") == str(plan_file)
    assert from_file == from_plan
    assert from_points["plan"] is None
    from_plan["plan"] = None
    assert from_points == from_plan == default_times
    assert from_points["grid_times"][0] == 0.0 and from_points["grid_times"][-1] == 1.0


def test_result_round_trips_and_has_attribute_access(scenarios_dir):
    sc = deltalane.load_scenario(scenarios_dir / "lane_change.toml")
    result = deltalane.validate(deltalane.plan(sc), sc, samples=20_000)
    again = ValidationReport.from_json(result.to_json())
    assert again == result and again.to_json() == result.to_json()
    assert [o.name for o in result.per_obstacle] == ["vehicle1", "vehicle2"]
    assert result.pointwise.shape == (2, 101) and result.bound.shape == (2, 101)
    assert result.stopped_by == "max_samples" and result.settings.samples == 20_000
    with pytest.raises(deltalane.DeltalaneError, match="vehicle1, vehicle2"):
        result.obstacle("truck")


@pytest.fixture(scope="module")
def example_c_report():
    """Example C planned by sos and validated with seed 1 (20,000 samples)."""
    sc = deltalane.load_scenario(SCENARIOS / "example_c.toml")
    return deltalane.validate(deltalane.plan(sc), sc, samples=20_000, seed=1)


def test_a_report_survives_pickle_and_json_exactly(example_c_report):
    r = example_c_report
    assert r.samples == 20_000 and r.trajectory_risk.hits > 0 and r.plan.status == "Certified"
    for back in (pickle.loads(pickle.dumps(r)), ValidationReport.from_json(r.to_json(indent=1))):
        assert isinstance(back, ValidationReport) and back == r
        # Equality is on every float, bit for bit.
        np.testing.assert_array_equal(back.pointwise_hi, r.pointwise_hi)
        np.testing.assert_array_equal(back.bound, r.bound)
        assert back.per_obstacle == r.per_obstacle and back.settings == r.settings
    # The parts are objects of their own, with the same guarantees.
    disk = r.obstacle("disk")
    assert pickle.loads(pickle.dumps(disk)) == disk
    assert pickle.loads(pickle.dumps(disk.pointwise_max)) == disk.pointwise_max
    assert pickle.loads(pickle.dumps(r.plan)) == r.plan
    # A report that differs in one count is not equal.
    doc = json.loads(r.to_json())
    doc["trajectory_risk"]["hits"] += 1
    assert ValidationReport.from_json(json.dumps(doc)) != r


def test_the_verdict_compares_the_pointwise_interval_with_delta(example_c_report):
    """ok: upper bound ≤ Δ; violated: lower bound > Δ; else inconclusive (src/montecarlo/report.rs)."""
    doc = json.loads(example_c_report.to_json())
    (disk,) = doc["per_obstacle"]
    lo, hi = disk["pointwise_max"]["lo"], disk["pointwise_max"]["hi"]
    for delta, verdict in [(hi, "ok"), (lo, "inconclusive"), (math.nextafter(lo, 0.0), "violated")]:
        disk["delta"] = delta
        r = ValidationReport.from_json(json.dumps(doc))
        assert r.obstacle("disk").verdict == verdict
        assert r.ok == (verdict == "ok")


def test_a_report_that_is_not_json_is_named(example_c_report):
    with pytest.raises(deltalane.DeltalaneError, match="text: not a ValidationReport"):
        ValidationReport.from_json('{"samples": 1}')


def test_a_spent_time_limit_ends_the_run_with_the_samples_drawn(scenarios_dir):
    # 10^15 samples would take years: a 1 ms budget returns within seconds.
    sc = deltalane.load_scenario(scenarios_dir / "lane_change.toml")
    plan = deltalane.plan(sc)
    started = time.monotonic()
    result = deltalane.validate(plan, sc, samples=10**15, time_limit=1e-3)
    assert time.monotonic() - started < 10
    assert result.stopped_by == "time_limit" and result.settings.time_limit_s == 1e-3
    assert 0 < result.samples < 10**15
    # Every interval is the Clopper–Pearson interval of the samples drawn.
    risks = [result.trajectory_risk] + [o.trajectory_risk for o in result.per_obstacle]
    risks += [o.pointwise_max for o in result.per_obstacle]
    for e in risks:
        assert e.n == result.samples
        assert (e.lo, e.hi) == clopper_pearson_interval(e.hits, e.n, 0.95)
    # The first batch (4096 samples) is always drawn, and holds a few hits.
    assert result.trajectory_risk.hits > 0
    # The same samples without a budget give the same counts.
    exact = deltalane.validate(plan, sc, samples=result.samples, time_limit=None)
    assert exact.stopped_by == "max_samples" and exact.settings.time_limit_s is None
    assert exact.trajectory_risk == result.trajectory_risk
    np.testing.assert_array_equal(exact.pointwise, result.pointwise)


def test_the_default_time_limit_is_documented_and_recorded(scenarios_dir):
    sc = deltalane.load_scenario(scenarios_dir / "example_c.toml")
    result = deltalane.validate(deltalane.plan(sc), sc, samples=1000)
    assert DEFAULT_TIME_LIMIT_S == 600.0 and result.settings.time_limit_s == DEFAULT_TIME_LIMIT_S
    assert result.stopped_by == "max_samples"


def test_stop_below_ends_the_run_early(scenarios_dir):
    sc = deltalane.load_scenario(scenarios_dir / "example_c.toml")
    result = deltalane.validate(deltalane.plan(sc, delta=0.01), sc, samples=1_000_000, stop_below=0.01)
    assert result.stopped_by == "below_target"
    assert result.samples < 1_000_000 and result.trajectory_risk.hi < 0.01


@pytest.mark.parametrize(
    ("kwargs", "named"),
    [
        (dict(times=[0.0, 1.0]), "times: 2 values for 3 waypoints"),
        (dict(times=[0.0, 0.5, 0.5]), "strictly increasing"),
        (dict(samples=0), "samples = 0"),
        (dict(samples=-3), "samples = -3"),
        (dict(samples=1.5), "samples = 1.5"),
        (dict(confidence=1.5), "confidence = 1.5"),
        (dict(grid=1), "grid = 1"),
        (dict(stop_below=2.0), "stop_below = 2.0"),
    ],
)
def test_bad_settings_raise_deltalane_error_naming_the_field(kwargs, named):
    sc = stationary_scenario('r = { dist = "uniform", low = 0.1, high = 0.2 }', "r^2 - x1^2 - x2^2", (0, 0))
    with pytest.raises(deltalane.DeltalaneError, match=re.escape(named)):
        deltalane.validate([(0, 0), (0.5, 0.5), (1, 1)], sc, **kwargs)


def test_bad_trajectories_raise_deltalane_error(scenarios_dir, tmp_path):
    path = scenarios_dir / "example_c.toml"
    with pytest.raises(deltalane.DeltalaneError, match="at least 2 waypoints"):
        deltalane.validate([(0.0, 0.0)], path)
    with pytest.raises(deltalane.DeltalaneError, match=r"\[x1, x2\] pairs"):
        deltalane.validate([(0.0, 0.0, 1.0), (1.0, 1.0, 1.0)], path)
    infeasible = deltalane.plan(scenarios_dir / "lane_change.toml", delta=0.05)
    assert infeasible.status == "Infeasible"
    with pytest.raises(deltalane.DeltalaneError, match="Infeasible"):
        deltalane.validate(infeasible, scenarios_dir / "lane_change.toml")
    # A plan made for another scenario's obstacles.
    with pytest.raises(deltalane.DeltalaneError, match="obstacles"):
        deltalane.validate(deltalane.plan(scenarios_dir / "lane_change.toml"), path)
    both = tmp_path / "both.json"
    assert main(["plan", str(path), "--planner", "all", "--json", str(both)]) == 0
    with pytest.raises(deltalane.DeltalaneError, match="choose one"):
        deltalane.validate(both, path)
    assert main(["validate", str(path), "--plan", str(both), "--planner", "grid", "--samples", "1000"]) == 0
    assert main(["validate", str(path), "--confidence", "1.5"]) == 2


def test_validate_cli_plans_on_the_fly(scenarios_dir, tmp_path, capsys):
    path = scenarios_dir / "example_c.toml"
    out, png = tmp_path / "v.json", tmp_path / "v.png"
    args = ["validate", str(path), "--samples", "20000", "--seed", "5"]
    assert main([*args, "--json", str(out), "--plot", str(png)]) == 0
    text = capsys.readouterr().out
    assert "disk" in text and "any obstacle" in text and "ok" in text
    doc = json.loads(out.read_text())
    assert doc["samples"] == 20_000 and doc["plan"]["status"] == "Certified"
    assert doc == json.loads(deltalane.validate(deltalane.plan(path), path, samples=20_000, seed=5).to_json())
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    # Without a risk bound the pointwise risk exceeds Δ: exit code 1.
    assert main([*args, "--planner", "mean"]) == 1


def test_validate_cli_reports_a_spent_time_limit(scenarios_dir, tmp_path, capsys):
    out = tmp_path / "report.json"
    args = ["validate", str(scenarios_dir / "lane_change.toml"), "--samples", str(10**15)]
    assert main([*args, "--time-limit", "0.001", "--json", str(out)]) in (0, 1)
    assert "stopped by time_limit" in capsys.readouterr().out
    doc = json.loads(out.read_text())
    assert doc["stopped_by"] == "time_limit" and doc["samples"] < 10**15
    assert main([*args, "--time-limit", "-1"]) == 2
    assert "--time-limit: '-1': expected a finite number of seconds > 0" in capsys.readouterr().err


def test_sweep_rows_record_what_stopped_their_validation(scenarios_dir):
    sweep = run_sweep(scenarios_dir / "example_c.toml", deltas=[0.1], samples=10**15, time_limit=1e-3)
    (row,) = sweep.rows
    assert row.stopped_by == "time_limit" and 0 < row.samples < 10**15
    assert sweep.settings["time_limit"] == 1e-3


def test_sweep_cli_writes_the_calibration_files(scenarios_dir, tmp_path):
    out = tmp_path / "sweep"
    rc = main(
        [
            "sweep",
            str(scenarios_dir / "example_c.toml"),
            "--deltas",
            "0.02,0.1,0.3",
            "--planner",
            "sos",
            "--planner",
            "mean",
            "--samples",
            "20000",
            "--out",
            str(out),
        ]
    )
    assert rc == 0
    assert sorted(p.name for p in out.iterdir()) == ["calibration.csv", "calibration.json", "calibration.png"]
    with open(out / "calibration.csv", newline="") as f:
        rows = list(csv.DictReader(f))
        f.seek(0)
        assert next(csv.reader(f)) == CSV_COLUMNS
    assert [(r["planner"], float(r["delta"])) for r in rows] == [
        (planner, d) for planner in ("sos", "mean") for d in (0.02, 0.1, 0.3)
    ]
    for r in rows:
        assert int(r["samples"]) == 20_000 and r["pointwise_obstacle"] == "disk"
        lo, p, hi = (float(r[k]) for k in ("pointwise_lo", "pointwise_max", "pointwise_hi"))
        assert lo <= p <= hi <= float(r["trajectory_hi"])
        if r["planner"] == "sos":
            assert r["status"] == "Certified" and r["bound_ok"] == "True"
            assert hi <= float(r["delta"])
        else:
            assert lo > float(r["delta"]) and r["bound_ok"] == "False"
    doc = json.loads((out / "calibration.json").read_text())
    assert doc["scenario"] == "example_c" and doc["columns"] == CSV_COLUMNS
    assert len(doc["rows"]) == 6 and doc["settings"]["samples"] == 20_000
    assert doc["rows"][0]["per_obstacle"][0]["name"] == "disk"
    image = imread(out / "calibration.png")
    assert image.ndim == 3 and image.shape[0] > 300 and image.shape[1] > 300
    assert image.std() > 0.05  # not a blank canvas


def test_sweep_marks_infeasible_plans(scenarios_dir):
    sweep = run_sweep(scenarios_dir / "lane_change.toml", deltas=[0.05, 0.1], samples=5000)
    infeasible, certified = sweep.rows
    assert infeasible.status == "Infeasible" and not infeasible.validated and infeasible.bound_ok is None
    assert certified.status == "Certified" and certified.bound_ok
    assert sweep.to_csv().splitlines()[1].startswith("sos,0.05,Infeasible,,,,")


def test_the_tightness_is_the_certified_bound_over_the_truths_upper_end(scenarios_dir):
    """On the highway at Δ = 0.01 the follower is the only vehicle the samples hit: its bound is
    several times the truth; the others have no ratio (the truth may be 0)."""
    from deltalane.validation.tightness import tightness, tightness_text

    highway = scenarios_dir / "highway_lane_change.toml"
    r = deltalane.validate(deltalane.plan(highway, delta=0.01), highway, samples=200_000, seed=3)
    ratios = {
        o.name: tightness(o.bound_max, o.pointwise_max.hits, o.pointwise_max.hi) for o in r.per_obstacle
    }
    assert ratios["leader"] is None and ratios["ahead"] is None
    follower = next(o for o in r.per_obstacle if o.name == "follower")
    assert ratios["follower"] == follower.bound_max / follower.pointwise_max.hi > 2.0
    assert tightness_text(1.0, 0, 0.5) == "-" and tightness_text(1.0, 3, 0.5) == "≥ 2"
