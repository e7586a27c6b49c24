"""Every binding of ``deltalane._core`` answers a bad argument with a ``DeltalaneError``
that names the argument and what is expected (src/python/args_py.rs).

A wrong value (negative, out of range, non-finite, too large for the Rust
integer type, a wrong array shape) raises ``DeltalaneError``; a wrong Python
type raises ``ArgumentTypeError``, which is both a ``DeltalaneError`` and a
``TypeError``. Before, ``plan(sc, segments=-1)`` raised ``OverflowError`` and
``plan(sc, delta="0.1")`` a bare ``TypeError``.
"""

from __future__ import annotations

import math
from pathlib import Path
from types import SimpleNamespace

import deltalane
import numpy as np
import pytest
from deltalane import ArgumentIndexError, ArgumentTypeError, DeltalaneError
from deltalane import _core as core

SCENARIOS = Path(__file__).resolve().parents[2] / "scenarios"
VALUE, TYPE, INDEX = "value", "type", "index"
HUGE = 10**30  # fits no Rust integer type
META = dict(
    scenario_name="s",
    scenario_hash="0",
    seed=0,
    sample=0,
    planner="sos",
    delta=0.05,
    plan_status="Certified",
)
WAYPOINTS, TIMES = [(1.0, -1.0), (-1.0, 1.0)], [0.0, 1.0]
X = np.zeros(3)


@pytest.fixture(scope="module")
def b(tmp_path_factory):
    """What the calls use: ``sc`` (example_c: one disk, two parameters), ``hw``
    (the highway scenario, three vehicles), a plan, an open writer and a trace."""
    sc = deltalane.load_scenario(SCENARIOS / "example_c.toml")
    hw = deltalane.load_scenario(SCENARIOS / "highway_lane_change.toml")
    eta = list(hw.sample(0, 0)["eta"].values())
    writer = core.EpisodeWriter(tmp_path_factory.mktemp("log") / "e.mcap", **META)
    ns = SimpleNamespace(
        sc=sc,
        hw=hw,
        eta=eta,
        plan=deltalane.plan(sc, planner="mean"),
        report=deltalane.validate(WAYPOINTS, sc, samples=100),
        writer=writer,
        trace=core.EpisodeTrace(hw, eta, (5.0, 2.0), [(5.0, 2.0)] * 3),
        tmp=tmp_path_factory.mktemp("new"),
    )
    yield ns
    writer.finish()


BODY = (0.0, 0.0, 0.0, 20.0, False)


def write_episode(b, **changes):
    """``EpisodeLog.write_episode`` of the empty trace with ``changes`` to its arguments."""
    args = dict(trace=b.trace, plan=None, seed=0, sample=0, planner="sos", plan_status="x", eta={}, events=[])
    core.EpisodeLog(b.hw, 0.05, (0.0, 100.0)).write_episode(b.tmp / "w.mcap", **(args | changes))


# (call, kind, fragment of the message): the fragment names the argument.
CASES = {
    # the Python front
    "plan segments negative": (
        lambda b: deltalane.plan(b.sc, segments=-1),
        VALUE,
        "segments = -1 is out of range",
    ),
    "plan segments huge": (lambda b: deltalane.plan(b.sc, segments=HUGE), VALUE, f"segments = {HUGE} is out"),
    "plan segments float": (
        lambda b: deltalane.plan(b.sc, segments=2.5),
        TYPE,
        "segments = 2.5: expected an integer",
    ),
    "plan delta str": (
        lambda b: deltalane.plan(b.sc, delta="0.1"),
        TYPE,
        "delta = '0.1': expected a finite number",
    ),
    "plan delta nan": (lambda b: deltalane.plan(b.sc, delta=math.nan), VALUE, "delta = NaN"),
    "plan delta above 1": (lambda b: deltalane.plan(b.sc, delta=1.5), VALUE, "delta = 1.5"),
    "plan planner unknown": (lambda b: deltalane.plan(b.sc, planner="rrt"), VALUE, "unknown planner 'rrt'"),
    "plan planner int": (
        lambda b: deltalane.plan(b.sc, planner=3),
        TYPE,
        "planner = 3: expected a planner name",
    ),
    "validate samples negative": (
        lambda b: deltalane.validate(WAYPOINTS, b.sc, samples=-1),
        VALUE,
        "samples = -1 is out of range",
    ),
    "validate seed huge": (
        lambda b: deltalane.validate(WAYPOINTS, b.sc, seed=2**64),
        VALUE,
        "seed = 18446744073709551616",
    ),
    "validate grid str": (lambda b: deltalane.validate(WAYPOINTS, b.sc, grid="101"), TYPE, "grid = '101'"),
    "validate time_limit zero": (
        lambda b: deltalane.validate(WAYPOINTS, b.sc, time_limit=0),
        VALUE,
        "time_limit_s = 0.0: expected a finite wall-clock budget",
    ),
    "validate time_limit str": (
        lambda b: deltalane.validate(WAYPOINTS, b.sc, time_limit="1s"),
        TYPE,
        "time_limit = '1s'",
    ),
    # scenarios
    "load_scenario path int": (lambda b: core.load_scenario(3), TYPE, "path = 3: expected a path"),
    "scenario_from_str text": (lambda b: core.scenario_from_str(b"x"), TYPE, "text = b'x'"),
    "scenario_from_str name": (lambda b: core.scenario_from_str("x", name=1), TYPE, "name = 1"),
    "check_delta value": (
        lambda b: core.check_delta("--delta", 1.5),
        VALUE,
        "--delta = 1.5: expected a number in (0, 1)",
    ),
    "check_delta type": (lambda b: core.check_delta("--delta", "0.1"), TYPE, "--delta = '0.1'"),
    "plan_scenario scenario": (
        lambda b: core.plan_scenario("example_c.toml"),
        TYPE,
        "scenario = 'example_c.toml'",
    ),
    "plan_scenario deltas": (
        lambda b: core.plan_scenario(b.hw, deltas=[0.1, 0.1, 0.1]),
        VALUE,
        "obstacle 'leader': Δ_j = 0.1, but allocation = \"per_obstacle\" gives 0.05",
    ),
    "plan_scenario deltas type": (lambda b: core.plan_scenario(b.hw, deltas="0.1"), TYPE, "deltas = '0.1'"),
    "plan_scenario reallocate": (lambda b: core.plan_scenario(b.hw, reallocate=1), TYPE, "reallocate = 1"),
    "Trajectory times str": (lambda b: core.Trajectory("0 1", WAYPOINTS), TYPE, "times = '0 1'"),
    "Trajectory waypoints count": (
        lambda b: core.Trajectory([0.0, 1.0, 2.0], [(0.0, 0.0), (1.0, 0.0)]),
        VALUE,
        "times: 3 values for 2 waypoints",
    ),
    "Trajectory times decreasing": (
        lambda b: core.Trajectory([1.0, 0.0], [(0.0, 0.0), (1.0, 0.0)]),
        VALUE,
        "expected strictly increasing times",
    ),
    "Trajectory.position t": (
        lambda b: core.Trajectory([0.0, 1.0], [(0.0, 0.0), (1.0, 0.0)]).position(math.nan),
        VALUE,
        "t = NaN",
    ),
    "Trajectory.velocity t": (
        lambda b: core.Trajectory([0.0, 1.0], [(0.0, 0.0), (1.0, 0.0)]).velocity("1"),
        TYPE,
        "t = '1'",
    ),
    "Trajectory.piece t": (
        lambda b: core.Trajectory([0.0, 1.0], [(0.0, 0.0), (1.0, 0.0)]).piece(math.inf),
        VALUE,
        "t = inf",
    ),
    "certify trajectory list": (
        lambda b: core.certify(b.sc, WAYPOINTS),
        TYPE,
        "trajectory = ",
    ),
    "certify trajectory horizon": (
        lambda b: core.certify(b.sc, core.Trajectory([0.0, 0.5], [(0.0, 0.0), (1.0, 0.0)])),
        VALUE,
        "trajectory: times: times run from 0 to 0.5: expected the scenario's horizon",
    ),
    "certify delta": (
        lambda b: core.certify(b.sc, b.plan, delta=2.0),
        VALUE,
        "delta = 2",
    ),
    "certify planner": (lambda b: core.certify(b.sc, b.plan, planner=5), TYPE, "planner = 5"),
    "moments_at obstacle": (lambda b: b.sc.moments_at(1, X, X, 0.0), VALUE, "obstacle = 1 is out of range"),
    "moments_at t": (lambda b: b.sc.moments_at(0, X, X, math.inf), VALUE, "t = inf"),
    "moments_at x1 dtype": (
        lambda b: b.sc.moments_at(0, np.zeros(3, int), X, 0.0),
        TYPE,
        "x1: expected a 1-D",
    ),
    "risk_bound x2 shape": (
        lambda b: b.sc.risk_bound(0, X, np.zeros((3, 1)), 0.0),
        TYPE,
        "x2: expected a 1-D",
    ),
    "risk_bound x1 nan": (
        lambda b: b.sc.risk_bound(0, np.array([0, math.nan, 0]), X, 0.0),
        VALUE,
        "x1[1] = NaN",
    ),
    "risk_bound x1 list": (lambda b: b.sc.risk_bound(0, [0.0], [0.0], 0.0), TYPE, "x1 = [0.0]"),
    "risk_bound t length": (
        lambda b: b.sc.risk_bound(0, X, X, np.zeros(2)),
        VALUE,
        "t has 2 times for 3 points",
    ),
    "risk_bound t list": (
        lambda b: b.sc.risk_bound(0, X, X, [0.0, 0.0, 0.0]),
        TYPE,
        "t = [0.0, 0.0, 0.0]: expected a finite time, or a 1-D float64 array",
    ),
    "risk_bound obstacle negative": (lambda b: b.sc.risk_bound(-1, X, X, 0.0), VALUE, "obstacle = -1 is out"),
    "in_contour delta": (
        lambda b: b.sc.in_contour(0, X, X, 0.0, delta=0.0),
        VALUE,
        "delta = 0.0: expected a number in (0, 1)",
    ),
    "in_contour obstacle str": (lambda b: b.sc.in_contour("disk", X, X, 0.0), TYPE, "obstacle = 'disk'"),
    "expected_centre times": (lambda b: b.sc.expected_centre(0, [0.0, math.nan]), VALUE, "times[1] = NaN"),
    "contour_points rays": (
        lambda b: b.sc.contour_points(0, 0.0, rays=1),
        VALUE,
        "rays = 1 is out of range: expected an integer from 3 to 4096",
    ),
    "contour_points rays huge": (lambda b: b.sc.contour_points(0, 0.0, rays=HUGE), VALUE, "rays = 1000"),
    "sample seed negative": (
        lambda b: b.sc.sample(-1, 0),
        VALUE,
        "seed = -1 is out of range: expected an integer ≥ 0",
    ),
    "sample k huge": (lambda b: b.sc.sample(0, 2**64), VALUE, "k = 18446744073709551616 is out"),
    "contains eta length": (lambda b: b.sc.contains(0, (0.0, 0.0), 0.0, [0.3]), VALUE, "eta has 1 values"),
    "contains x": (lambda b: b.sc.contains(0, (0.0, math.nan), 0.0, [0.3, 0.0]), VALUE, "x[1] = NaN"),
    "lane_of x2": (lambda b: b.hw.lane_of("4"), TYPE, "x2 = '4'"),
    "Road.lane_centre lane": (lambda b: b.hw.road().lane_centre(2), VALUE, "lane = 2 is out of range"),
    "goal_reached x": (lambda b: b.hw.goal_reached((math.nan, 0.0)), VALUE, "x[0] = NaN"),
    "Observation name int": (lambda b: core.Observation(3, (0.0, 0.0), 1.0), TYPE, "name = 3"),
    "Observation position nan": (
        lambda b: core.Observation("leader", (math.nan, 0.0), 1.0),
        VALUE,
        "position[0] = NaN",
    ),
    "Observation speed inf": (lambda b: core.Observation("leader", (0.0, 0.0), math.inf), VALUE, "speed"),
    "Scenario.observe k negative": (lambda b: b.hw.observe(0, -1, 0, []), VALUE, "k = -1"),
    "Scenario.observe truth str": (lambda b: b.hw.observe(0, 0, 0, "leader"), TYPE, "truth"),
    "Scenario.replanned t nan": (
        lambda b: b.hw.replanned(math.nan, (0.0, 0.0), (25.0, 0.0), []),
        VALUE,
        "t = NaN",
    ),
    "Scenario.replanned ego_velocity short": (
        lambda b: b.hw.replanned(1.0, (0.0, 0.0), (25.0,), []),
        VALUE,
        "ego_velocity",
    ),
    "Scenario.replanned observations missing": (
        lambda b: b.hw.replanned(1.0, (25.0, 0.0), (25.0, 0.0), []),
        VALUE,
        "observations: none of vehicle 'leader'",
    ),
    "plan warm_start str": (lambda b: deltalane.plan(b.sc, warm_start="prev"), TYPE, "warm_start"),
    "vehicle_motion vehicle": (lambda b: b.hw.vehicle_motion(3, b.eta), VALUE, "vehicle = 3 is out of range"),
    "vehicle_motion eta": (lambda b: b.hw.vehicle_motion(0, [0.0]), VALUE, "eta has 1 values"),
    "VehicleMotion.track steps": (
        lambda b: b.hw.vehicle_motion(0, b.eta).track(0.1, -1),
        VALUE,
        "steps = -1 is out of range",
    ),
    # plans
    "Plan.position t": (lambda b: b.plan.position("0.5"), TYPE, "t = '0.5'"),
    "Plan.from_bytes data": (lambda b: core.Plan.from_bytes(1.5), TYPE, "data = 1.5: expected bytes"),
    "Plan.from_bytes not a plan": (lambda b: core.Plan.from_bytes(b"\x00junk"), VALUE, "not a pickled plan"),
    "Scenario.load_unchanged path": (
        lambda b: core.Scenario.load_unchanged(3, "0"),
        TYPE,
        "path = 3: expected a path",
    ),
    "Scenario.load_unchanged hash": (
        lambda b: core.Scenario.load_unchanged(SCENARIOS / "example_c.toml", "0000000000000000"),
        VALUE,
        "changed since the scenario was pickled",
    ),
    "Plan.velocity t": (lambda b: b.plan.velocity(math.inf), VALUE, "t = inf"),
    "Plan.piece t": (lambda b: b.plan.piece(None), TYPE, "t = None"),
    "Plan.to_json certificate": (
        lambda b: b.plan.to_json(certificate=1),
        TYPE,
        "certificate = 1: expected a bool",
    ),
    "Plan.from_json text": (lambda b: core.Plan.from_json(b"{}"), TYPE, "text = b'{}': expected a str"),
    "Plan.from_json not a plan": (lambda b: core.Plan.from_json("[]", "p.json"), VALUE, "p.json"),
    # Monte Carlo
    "clopper_pearson_interval k > n": (
        lambda b: core.clopper_pearson_interval(5, 3),
        VALUE,
        "k = 5: expected at most n = 3",
    ),
    "clopper_pearson_interval n negative": (
        lambda b: core.clopper_pearson_interval(0, -3),
        VALUE,
        "n = -3 is out of range",
    ),
    "clopper_pearson_interval confidence": (
        lambda b: core.clopper_pearson_interval(1, 3, 1.0),
        VALUE,
        "confidence = 1.0",
    ),
    "verify_plan delta": (lambda b: core.verify_plan(b.plan, b.sc, delta=-1.0), VALUE, "delta = -1"),
    # used to be a bare OverflowError
    "verify_plan segments": (
        lambda b: core.verify_plan(b.plan, b.sc, segments=-1),
        VALUE,
        "segments = -1 is out",
    ),
    "verify_plan plan": (lambda b: core.verify_plan("plan.json", b.sc), TYPE, "expected a deltalane.Plan"),
    "validate batch": (
        lambda b: core.validate(b.sc, WAYPOINTS, TIMES, batch=-5),
        VALUE,
        "batch = -5 is out",
    ),
    "validate waypoints": (
        lambda b: core.validate(b.sc, [(0.0, "a")] * 2, TIMES),
        TYPE,
        "waypoints = ",
    ),
    "validate times nan": (
        lambda b: core.validate(b.sc, WAYPOINTS, [0.0, math.nan]),
        VALUE,
        "times: time 1 = NaN",
    ),
    "validate times with a plan": (
        lambda b: core.validate(b.sc, b.plan, TIMES),
        VALUE,
        "times: a plan brings its own times",
    ),
    "validate source": (lambda b: core.validate(b.sc, b.plan, source=3), TYPE, "source = 3"),
    "ValidationReport.from_json text": (
        lambda b: core.ValidationReport.from_json(b"{}"),
        TYPE,
        "text = b'{}'",
    ),
    "ValidationReport.to_json indent": (
        lambda b: b.report.to_json(indent=-1),
        VALUE,
        "indent = -1 is out of range",
    ),
    "ValidationReport.obstacle name": (lambda b: b.report.obstacle(7), TYPE, "name = 7"),
    "Estimate.from_json": (lambda b: core.Estimate.from_json("[]"), VALUE, "text: not a Estimate"),
    "first_collisions eta": (
        lambda b: core.first_collisions(b.sc, WAYPOINTS, TIMES, [0.3]),
        VALUE,
        "eta has 1 values",
    ),
    "first_collisions eta str": (
        lambda b: core.first_collisions(b.sc, WAYPOINTS, TIMES, "ab"),
        TYPE,
        "eta = 'ab'",
    ),
    # the simulator's measurements
    "footprint_contact a": (
        lambda b: core.footprint_contact((0, 0, 0, 5), (0, 0, 0, 5, 2)),
        VALUE,
        "a = (0, 0, 0, 5)",
    ),
    "footprint_contact b nan": (
        lambda b: core.footprint_contact((0, 0, 0, 5, 2), (0, 0, math.nan, 5, 2)),
        VALUE,
        "b[2] = NaN",
    ),
    "EpisodeTrace scenario": (lambda b: core.EpisodeTrace(None, [], (5, 2), []), TYPE, "scenario = None"),
    "EpisodeTrace ego_size": (
        lambda b: core.EpisodeTrace(b.hw, b.eta, (5, math.inf), [(5, 2)] * 3),
        VALUE,
        "ego_size[1] = inf",
    ),
    "EpisodeTrace.record t": (lambda b: b.trace.record(math.nan, BODY, (0, 0), [BODY] * 3), VALUE, "t = NaN"),
    "EpisodeTrace.record vehicle": (
        lambda b: b.trace.record(0.0, BODY, (0, 0), [BODY, BODY, (0.0, 0.0, 0.0, "fast", False)]),
        TYPE,
        "vehicles[2] = (0.0, 0.0, 0.0, 'fast', False)",
    ),
    "EpisodeTrace.row k": (lambda b: b.trace.row(HUGE), VALUE, f"k = {HUGE} is out of range"),
    "EpisodeTrace.row k past the end": (lambda b: b.trace.row(-1), INDEX, "step -1 out of range for 0 steps"),
    # logs
    "EpisodeWriter seed": (
        lambda b: core.EpisodeWriter(b.tmp / "a.mcap", **(META | {"seed": -1})),
        VALUE,
        "seed = -1 is out",
    ),
    "EpisodeWriter planner": (
        lambda b: core.EpisodeWriter(b.tmp / "b.mcap", **(META | {"planner": 1})),
        TYPE,
        "planner = 1",
    ),
    "log_road lanes": (
        lambda b: b.writer.log_road(-2, 4.0, 0.0, 100.0),
        VALUE,
        "log_road: lanes = -2 is out of range",
    ),
    "log_road lane_width": (
        lambda b: b.writer.log_road(3, "4", 0.0, 100.0),
        TYPE,
        "log_road: lane_width = '4'",
    ),
    "log_plan t": (lambda b: b.writer.log_plan("now", WAYPOINTS, TIMES), TYPE, "log_plan: t = 'now'"),
    "log_expected_paths": (lambda b: b.writer.log_expected_paths(3), TYPE, "log_expected_paths: paths = 3"),
    "log_step risk_bounds": (
        lambda b: b.writer.log_step(0.0, (0, 0, 0, 5, 2), [], "x", []),
        TYPE,
        "log_step: risk_bounds",
    ),
    "EpisodeLog delta": (lambda b: core.EpisodeLog(b.hw, 1.5, (0.0, 100.0)), VALUE, "delta = 1.5"),
    "EpisodeLog road_x": (lambda b: core.EpisodeLog(b.hw, 0.05, 3), TYPE, "EpisodeLog: road_x = 3"),
    "EpisodeLog time_origin_ns": (
        lambda b: core.EpisodeLog(b.hw, 0.05, (0.0, 100.0), time_origin_ns=-1),
        VALUE,
        "EpisodeLog: time_origin_ns = -1 is out",
    ),
    "EpisodeLog run_file": (
        lambda b: core.EpisodeLog(b.hw, 0.05, (0.0, 100.0), run_file=1),
        TYPE,
        "EpisodeLog: run_file = 1",
    ),
    "EpisodeLog deltas": (
        lambda b: core.EpisodeLog(b.hw, 0.05, (0.0, 100.0), deltas=[0.05]),
        VALUE,
        "1 Δ_j for 3 obstacles",
    ),
    "EpisodeLog.write_run trace": (
        lambda b: core.EpisodeLog(b.hw, 0.05, (0.0, 100.0)).write_run(b.tmp / "r.mcap", seed=0, trace=3),
        TYPE,
        "EpisodeLog.write_run: trace = 3",
    ),
    "EpisodeWriter time_origin_ns": (
        lambda b: core.EpisodeWriter(b.tmp / "c.mcap", **(META | {"time_origin_ns": 1.5})),
        TYPE,
        "EpisodeWriter: time_origin_ns = 1.5",
    ),
    "write_episode trace": (lambda b: write_episode(b, trace=None), TYPE, "write_episode: trace = None"),
    "write_episode events level": (
        lambda b: write_episode(b, events=[(0.0, "loud", "x")]),
        VALUE,
        'write_episode: events: level "loud" is not one of',
    ),
    "log_contour obstacle": (lambda b: b.writer.log_contour(0.0, 7, []), TYPE, "log_contour: obstacle = 7"),
    "log_event level": (lambda b: b.writer.log_event(0.0, None, "x"), TYPE, "log_event: level = None"),
}


@pytest.mark.parametrize(("call", "kind", "fragment"), list(CASES.values()), ids=list(CASES))
def test_a_bad_argument_is_a_deltalane_error_naming_it(b, call, kind, fragment):
    with pytest.raises(DeltalaneError) as caught:
        call(b)
    e = caught.value
    assert fragment in str(e)
    assert isinstance(e, ValueError)
    if kind == TYPE:
        assert isinstance(e, ArgumentTypeError) and isinstance(e, TypeError)
    elif kind == INDEX:
        assert isinstance(e, ArgumentIndexError) and isinstance(e, IndexError)
    else:
        assert not isinstance(e, TypeError), f"a wrong value is not a TypeError: {e!r}"


def test_every_binding_is_in_the_table():
    """Each function and method of the native module appears in some case's name."""
    names = " ".join(CASES)
    classes = {
        "Scenario": core.Scenario,
        "Plan": core.Plan,
        "Trajectory": core.Trajectory,
        "EpisodeTrace": core.EpisodeTrace,
        "EpisodeWriter": core.EpisodeWriter,
        "EpisodeLog": core.EpisodeLog,
        "ValidationReport": core.ValidationReport,
        "ObstacleRisk": core.ObstacleRisk,
        "Estimate": core.Estimate,
        "ValidationSettings": core.ValidationSettings,
        "PlanSummary": core.PlanSummary,
        "Observation": core.Observation,
    }
    # Methods without arguments, or whose only arguments are the ones above.
    takes_nothing = {
        "planners",
        "planner_kinds",
        "goal_lane",
        "finish",
        "rows",
        "summary",
        "violations",
        "columns",
        "goal_spec",
        "ego",
        "road",
        "vehicle_deltas",
        "plans_made",
        "to_bytes",
        "limits",
    }
    takes_nothing |= {"bounds", "var_names", "params", "obstacles"}
    missing = [
        f
        for f in dir(core)
        if callable(getattr(core, f))
        and not f[0].isupper()
        and not f.startswith("_")
        and f not in takes_nothing
        and f not in names
    ]
    for cls_name, cls in classes.items():
        for m in vars(cls):
            if not m.startswith("_") and callable(getattr(cls, m)) and m not in takes_nothing:
                if f"{cls_name}.{m}" not in names and m not in names:
                    missing.append(f"{cls_name}.{m}")
    assert "EpisodeWriter" in names and "EpisodeTrace" in names
    assert not missing, f"bindings without a bad-argument case: {missing}"


def test_argument_errors_are_both_kinds():
    assert issubclass(ArgumentTypeError, DeltalaneError) and issubclass(ArgumentTypeError, TypeError)
    assert issubclass(ArgumentIndexError, DeltalaneError) and issubclass(ArgumentIndexError, IndexError)
    assert ArgumentTypeError.__module__ == ArgumentIndexError.__module__ == "deltalane._core"
    with pytest.raises(TypeError, match="segments"):
        deltalane.plan(SCENARIOS / "example_c.toml", segments="2")
