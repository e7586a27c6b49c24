"""The scenario API from Python: loading, errors as exceptions, contour evaluation."""

import deltalane
import numpy as np
import pytest
from deltalane import DeltalaneError, ScenarioError, load_scenario, scenario_from_str

GOOD = """
name = "good"
[horizon]
t0 = 0.0
tf = 1.0
[ego]
start = [1.0, -1.0]
goal = [-1.0, 1.0]
[planner]
delta = 0.1
segments = 2
[parameters]
eta1 = { dist = "uniform", low = 0.3, high = 0.4 }
eta2 = { dist = "normal", mean = 0.0, std = 0.1 }
[[obstacle]]
name = "disk"
expr = "eta1^2 + eta2^2 - x1^2 - x2^2"
"""


def test_every_shipped_scenario_loads(scenarios_dir):
    files = sorted(scenarios_dir.glob("*.toml"))
    assert len(files) >= 7
    for f in files:
        sc = load_scenario(f)
        assert sc.obstacles(), f


def test_example_a_moments_as_in_the_seed(scenarios_dir):
    sc = load_scenario(scenarios_dir / "example_a.toml")
    x1 = np.array([0.0, 0.5, 0.3])
    x2 = np.array([0.0, 0.2, -0.7])
    mean, second = sc.moments_at(0, x1, x2, 0.0)
    r2 = x1**2 + x2**2
    np.testing.assert_allclose(mean, 0.37 / 3 + 0.01 - r2, rtol=1e-12)
    e4 = (0.4**5 - 0.3**5) / 0.5 + 2 * (0.37 / 3) * 0.01 + 3e-4
    np.testing.assert_allclose(second, r2**2 - 4 * r2 / 15 + e4, rtol=1e-12)


def test_risk_bound_is_cantelli_and_contour_agrees(scenarios_dir):
    sc = load_scenario(scenarios_dir / "example_a.toml")
    xs = np.linspace(0.0, 1.0, 101)
    ys = np.zeros_like(xs)
    bound = sc.risk_bound(0, xs, ys, 0.0)
    mean, second = sc.moments_at(0, xs, ys, 0.0)
    var = second - mean**2
    expected = np.where(mean >= 0, 1.0, var / (var + mean**2))
    np.testing.assert_allclose(bound, expected, rtol=1e-12)
    inside = sc.in_contour(0, xs, ys, 0.0, 0.1)
    np.testing.assert_array_equal(inside, (mean <= 0) & (bound <= 0.1 + 1e-12))


def test_risk_bound_takes_one_time_per_point(scenarios_dir):
    """A moving obstacle's bound along a path in space and time equals the bound point by point;
    under Cantelli (Example B) it is ``Var/(Var + E²)`` of the moments there."""
    for name, xs_of in [
        ("highway_lane_change.toml", lambda ts: (22.0 * ts, np.clip(ts, 0.0, 4.0))),
        ("example_b.toml", lambda ts: (np.cos(ts), np.sin(ts))),
    ]:
        sc = load_scenario(scenarios_dir / name)
        ts = np.linspace(sc.t0, sc.tf, 61)
        xs, ys = xs_of(ts)
        for j, o in enumerate(sc.obstacles()):
            along = sc.risk_bound(j, xs, ys, ts)
            for i, t in enumerate(ts):
                one = sc.risk_bound(j, xs[i : i + 1], ys[i : i + 1], float(t))[0]
                assert along[i] == one
                if o["bound"] == "cantelli":
                    mean, second = (m[0] for m in sc.moments_at(j, xs[i : i + 1], ys[i : i + 1], float(t)))
                    var = second - mean**2
                    expected = 1.0 if mean >= 0 else var / (var + mean**2)
                    assert along[i] == pytest.approx(expected, rel=1e-9, abs=1e-12)
            assert len(set(along.tolist())) > 10, (name, j)  # the time matters
        with pytest.raises(DeltalaneError, match="t has 2 times for 61 points"):
            sc.risk_bound(0, xs, ys, ts[:2].copy())


def test_errors_are_exceptions_of_the_project_class():
    with pytest.raises(ScenarioError) as e:
        scenario_from_str(GOOD.replace("std = 0.1", "std = -0.1"), "mine.toml")
    assert "mine.toml" in str(e.value) and "parameters.eta2" in str(e.value)
    assert isinstance(e.value, DeltalaneError) and isinstance(e.value, ValueError)
    with pytest.raises(ScenarioError, match="cannot read"):
        load_scenario("no/such/file.toml")


def test_bad_array_arguments_raise_not_panic(scenarios_dir):
    sc = load_scenario(scenarios_dir / "example_a.toml")
    with pytest.raises(DeltalaneError, match="same length"):
        sc.risk_bound(0, np.zeros(3), np.zeros(4), 0.0)
    with pytest.raises(DeltalaneError, match="out of range"):
        sc.risk_bound(5, np.zeros(3), np.zeros(3), 0.0)
    with pytest.raises(DeltalaneError, match=r"\(0, 1\)"):
        sc.in_contour(0, np.zeros(3), np.zeros(3), 0.0, 1.5)


def test_moving_obstacle_expected_path_follows_the_seed(scenarios_dir):
    sc = load_scenario(scenarios_dir / "example_b.toml")
    ts = [0.0, 0.5, 1.0]
    got = np.array(sc.expected_centre(0, ts))
    t = np.array(ts)
    # p(t) = (t² + 1 − 4t + 0.2 E[η3], t² − 1 + 3t + 0.1 E[η4]), E[η3] = 0.5, E[η4] = 0.16.
    np.testing.assert_allclose(got[:, 0], t**2 + 1 - 4 * t + 0.1, atol=1e-12)
    np.testing.assert_allclose(got[:, 1], t**2 - 1 + 3 * t + 0.016, atol=1e-12)


def test_version_is_exposed():
    assert deltalane.__version__


def test_non_finite_numbers_are_scenario_errors():
    """TOML writes nan and inf; the loader refuses them with the field named (they used to load)."""
    bad = GOOD.replace("goal = [-1.0, 1.0]", "goal = [-1.0, 1.0]\nspeed = nan").replace(
        "tf = 1.0", "tf = inf"
    )
    with pytest.raises(ScenarioError) as e:
        scenario_from_str(bad, "mine.toml")
    msg = str(e.value)
    assert msg.startswith("mine.toml: 2 problems:")
    assert "ego.speed = NaN: expected a finite number ≥ 0 [m/s]" in msg
    assert "horizon: expected t0 < tf (finite), got t0 = 0, tf = inf" in msg


def test_plan_at_another_delta_keeps_an_obstacles_own_delta():
    """`plan(sc, delta=0.3)` used to plan an obstacle declared at Δ = 0.01 at 0.3."""
    sc = scenario_from_str(GOOD.replace('name = "disk"\n', 'name = "disk"\ndelta = 0.01\n'), "own.toml")
    assert sc.obstacles()[0]["delta"] == 0.01
    p = deltalane.plan(sc, delta=0.3, planner="sos")
    assert p.delta == 0.3 and p.certified, p.message
    [(name, bound)] = p.max_risk_bound
    assert name == "disk" and bound <= 0.01 + 1e-9
