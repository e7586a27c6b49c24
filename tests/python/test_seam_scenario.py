"""What the scenario and the plan answer for Python: lanes, the goal, the planners, the vehicles'
model motion and the plan's trajectory (src/scenario/load.rs, vehicle.rs, src/trajectory/).

The expected values are computed here by hand from the scenario text, so that a
change of rule in Rust shows as a failure.
"""

from __future__ import annotations

import math
from pathlib import Path

import deltalane
import numpy as np
import pytest
from deltalane import DeltalaneError, scenario_from_str

# Three lanes of 3.5 m (centres x2 = 0, 3.5, 7), t0 = 1 s (not 0: the model's time is absolute),
# goal lane 2 with x1 in [50, 90]; one vehicle in lane 1 with an uncertain offset and speed.
THREE_LANES = """
name = "three_lanes"
[horizon]
t0 = 1.0
tf = 5.0
[road]
lanes = 3
lane_width = 3.5
length = 300.0
[ego]
start = [0.0, 0.0]
speed = 20.0
length = 5.0
width = 2.0
heading_max = 0.15
goal_lane = 2
goal_x1 = [50.0, 90.0]
[planner]
delta = 0.05
segments = 4
[[vehicle]]
name = "middle"
lane = 1
x1 = 30.0
speed = { dist = "uniform", low = 15.0, high = 17.0 }
offset = { dist = "uniform", low = -2.0, high = 2.0 }
length = 5.0
width = 2.0
"""
WIDTH = 3.5
SCENARIOS = Path(__file__).resolve().parents[2] / "scenarios"


@pytest.fixture(scope="module")
def lanes() -> deltalane.Scenario:
    return scenario_from_str(THREE_LANES, "three_lanes.toml")


@pytest.fixture(scope="module")
def plane() -> deltalane.Scenario:
    """example_a: a scenario of the plane (no [road]) with the point goal (-1, 1)."""
    return deltalane.load_scenario(SCENARIOS / "example_a.toml")


# --- the road and its lanes -------------------------------------------------------------------------


def test_the_road_is_an_object_with_the_file_s_values(lanes, plane):
    road = lanes.road()
    assert (road.lanes, road.lane_width, road.length) == (3, WIDTH, 300.0)
    assert lanes.lane_width == WIDTH
    assert [road.lane_centre(k) for k in range(3)] == [0.0, 3.5, 7.0]
    assert plane.road() is None and plane.lane_width is None


@pytest.mark.parametrize("k", [0, 1, 2])
def test_a_lane_centre_is_in_its_lane(lanes, k):
    assert lanes.lane_of(k * WIDTH) == lanes.road().lane_of(k * WIDTH) == k


def test_lane_of_changes_lane_half_a_width_from_the_centres(lanes):
    # Just inside either side of the boundary x2 = 1.75 between lanes 0 and 1, and 5.25 between 1 and 2.
    eps = 1e-9
    assert (lanes.lane_of(0.5 * WIDTH - eps), lanes.lane_of(0.5 * WIDTH + eps)) == (0, 1)
    assert (lanes.lane_of(1.5 * WIDTH - eps), lanes.lane_of(1.5 * WIDTH + eps)) == (1, 2)


def test_on_a_boundary_the_even_lane_wins(lanes):
    """x2 / lane_width exactly half an integer: ties to even, as Python's round() did before."""
    assert lanes.lane_of(0.5 * WIDTH) == 0  # 0.5 → 0
    assert lanes.lane_of(1.5 * WIDTH) == 2  # 1.5 → 2


def test_off_the_road_is_the_nearest_outer_lane(lanes):
    assert lanes.lane_of(-10.0) == 0
    assert lanes.lane_of(100.0) == 2


def test_without_a_road_there_are_no_lanes(plane):
    assert plane.lane_of(1.0) is None
    assert plane.goal_lane() is None


def test_lane_of_takes_a_finite_position(lanes):
    with pytest.raises(DeltalaneError, match="x2"):
        lanes.lane_of(math.nan)


# --- the goal ---------------------------------------------------------------------------------------


def test_the_goal_is_an_object(lanes, plane):
    goal = lanes.goal_spec()
    assert (goal.kind, goal.lane, goal.x1_window) == ("lane", 2, (50.0, 90.0))
    assert goal.point == (70.0, 7.0) == tuple(lanes.goal)
    assert lanes.goal_lane() == 2
    point = plane.goal_spec()
    assert (point.kind, point.lane, point.x1_window, point.point) == ("point", None, None, (-1.0, 1.0))


@pytest.mark.parametrize(
    ("x", "reached"),
    [
        ((70.0, 7.0), True),  # the window's centre on the lane's centre line
        ((50.0, 7.0), True),  # window boundaries included …
        ((90.0, 7.0), True),
        ((49.999, 7.0), False),  # … and nothing beyond
        ((90.001, 7.0), False),
        ((70.0, 7.0 - 1.75), True),  # half a lane width (1.75 m) either side, included
        ((70.0, 7.0 + 1.75), True),
        ((70.0, 7.0 - 1.76), False),
        ((70.0, 3.5), False),  # the lane next to it
    ],
)
def test_a_goal_lane_is_reached_within_half_a_lane_and_in_the_window(lanes, x, reached):
    assert lanes.goal_reached(x) is reached
    assert lanes.goal_spec().reached(x) is reached


@pytest.mark.parametrize(
    ("x", "reached"),
    [
        ((-1.0, 1.0), True),
        ((-1.0 + 0.6, 1.0 + 0.8), True),  # exactly 1 m away (3-4-5): included
        ((-1.0 + 0.6, 1.0 - 0.81), False),  # 1.0062 m
        ((-1.0, 0.0), True),
        ((-1.0, -0.001), False),
    ],
)
def test_a_point_goal_is_reached_within_one_metre(plane, x, reached):
    assert plane.goal_spec().POINT_TOLERANCE == 1.0
    assert plane.goal_reached(x) is reached


def test_goal_reached_takes_a_finite_point(plane):
    with pytest.raises(DeltalaneError, match="x"):
        plane.goal_reached((math.inf, 0.0))


# --- the planners -----------------------------------------------------------------------------------


def test_planner_kinds_are_rust_s_list_with_their_properties():
    kinds = deltalane.planner_kinds()
    assert [k.name for k in kinds] == deltalane.planners() == ["sos", "rrt-sos", "mean", "grid"]
    assert {k.name: k.certifies for k in kinds} == {
        "sos": True,
        "rrt-sos": True,
        "mean": False,
        "grid": False,
    }


def test_the_campaign_s_planners_are_rust_s_and_mobil():
    from deltalane.campaign.spec import PLANNERS
    from deltalane.sim.tracking import CERTIFYING_PLANNERS

    assert PLANNERS == (*deltalane.planners(), "mobil")
    assert CERTIFYING_PLANNERS == {"sos", "rrt-sos"}


# --- the vehicles' model motion ---------------------------------------------------------------------


@pytest.mark.parametrize(("seed", "k"), [(0, 0), (3, 7)])
def test_the_vehicle_centre_is_the_model_formula(lanes, seed, k):
    """c(t) = (x1 + offset + speed · t, lane_width · lane) with the sample's offset and speed."""
    draw = lanes.sample(seed, k)
    eta = list(draw["eta"].values())
    names = [p["name"] for p in lanes.params()]
    offset, speed = eta[names.index("middle_offset")], eta[names.index("middle_speed")]
    motion = lanes.vehicle_motion(0, eta)
    assert (motion.name, motion.lane, motion.speed, motion.t0) == ("middle", 1, speed, 1.0)
    for t in (1.0, 2.5, 5.0):
        assert motion.centre(t) == pytest.approx((30.0 + offset + speed * t, WIDTH), abs=1e-12)
    # At t0 it is where Scenario.sample places the vehicle.
    v = draw["vehicles"][0]
    assert motion.centre(1.0) == (v["x1"], v["x2"])


def test_the_track_is_the_centre_after_each_step(lanes):
    eta = list(lanes.sample(1, 2)["eta"].values())
    motion = lanes.vehicle_motion(0, eta)
    dt, steps = 1 / 15, 60
    track, lateral = motion.track(dt, steps)
    assert len(track) == len(lateral) == steps + 1 and track[0] == motion.centre(1.0)[0]
    for n, x1 in enumerate(track):
        assert x1 == pytest.approx(motion.centre(1.0 + n * dt)[0], abs=1e-9)
        assert x1 == track[0] + motion.speed * (n * dt)  # summed as a simulator steps it, bit for bit
        assert lateral[n] == motion.centre(1.0)[1]  # no lateral_speed: x2 stays on the lane


def test_vehicle_motion_checks_its_arguments(lanes, plane):
    eta = list(lanes.sample(0, 0)["eta"].values())
    with pytest.raises(DeltalaneError, match="vehicle"):
        lanes.vehicle_motion(1, eta)
    with pytest.raises(DeltalaneError, match="eta"):
        lanes.vehicle_motion(0, eta[:1])
    with pytest.raises(DeltalaneError, match="no vehicles"):
        plane.vehicle_motion(0, [])
    motion = lanes.vehicle_motion(0, eta)
    with pytest.raises(DeltalaneError, match="dt"):
        motion.track(0.0, 10)
    with pytest.raises(DeltalaneError, match="steps"):
        motion.track(0.1, 10**7)  # more than 1,000,000 steps in one call


# --- the plan's trajectory --------------------------------------------------------------------------


@pytest.fixture(scope="module")
def mean_plan(lanes) -> deltalane.Plan:
    return deltalane.plan(lanes, planner="mean")


def test_knots_are_the_plan_s_times_and_waypoints(mean_plan):
    times, waypoints = mean_plan.knot_times, mean_plan.waypoints
    assert times == mean_plan.times and len(times) == len(waypoints) == 5
    for t, w in zip(times, waypoints, strict=True):
        assert tuple(mean_plan.position(t)) == pytest.approx(tuple(w), abs=1e-12)


def test_velocity_is_the_finite_difference_of_position(mean_plan):
    times = mean_plan.knot_times
    h = 1e-6
    for a, b in zip(times, times[1:], strict=False):
        for t in np.linspace(a + 10 * h, b - 10 * h, 5):
            p0, p1 = np.array(mean_plan.position(t - h)), np.array(mean_plan.position(t + h))
            np.testing.assert_allclose(mean_plan.velocity(t), (p1 - p0) / (2 * h), atol=1e-5)


def test_a_knot_belongs_to_the_piece_it_starts(mean_plan):
    times, w = mean_plan.knot_times, mean_plan.waypoints
    for i in range(len(times) - 1):
        assert mean_plan.piece(times[i]) == i
        expected = [(w[i + 1][c] - w[i][c]) / (times[i + 1] - times[i]) for c in (0, 1)]
        assert list(mean_plan.velocity(times[i])) == expected
    last = len(times) - 2
    assert mean_plan.piece(times[-1]) == mean_plan.piece(times[-1] + 10.0) == last  # tf and after: the last
    assert mean_plan.piece(times[0] - 10.0) == 0  # before t0: the first


def test_the_road_edges_are_the_one_off_road_rule(scenarios_dir):
    """The simulator ends an episode beyond the edges the scenario's road gives, and the episode's
    off-road steps count the same positions (one rule, ``Road::edges`` in Rust)."""
    road = deltalane.load_scenario(scenarios_dir / "highway_lane_change.toml").road()
    assert road.edges == (-road.lane_width / 2, road.lane_centre(road.lanes - 1) + road.lane_width / 2)
