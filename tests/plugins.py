"""Plugins defined outside the package, as a user writes them (``--planner tests.plugins:Name``).

``Straight`` is an open-loop planner: a straight line at the ego's speed, planned once. The others
are closed-loop policies in highway-env's action spaces.
"""

from __future__ import annotations

from deltalane import Scenario, Trajectory


class Straight:
    """Keeps the ego's lane at its initial speed over the scenario's horizon."""

    def plan(self, scenario: Scenario, delta: float) -> Trajectory:
        (x1, x2), speed = scenario.start, scenario.ego()["speed"]
        return Trajectory(
            [scenario.t0, scenario.tf], [(x1, x2), (x1 + speed * (scenario.tf - scenario.t0), x2)]
        )


class NotATrajectory:
    """A planner that returns something else than a trajectory."""

    def plan(self, scenario: Scenario, delta: float) -> list:
        return [(0.0, 0.0), (1.0, 0.0)]


class GapPolicy:
    """``DiscreteMetaAction``: moves into the goal lane once no vehicle there is within ``ahead`` m
    in front or ``behind`` m behind the ego (the default Scene observation: x, y per vehicle)."""

    config = {"action": {"type": "DiscreteMetaAction"}}

    def __init__(self, ahead: float = 12.0, behind: float = 12.0, goal_y: float = 4.0) -> None:
        self.ahead, self.behind, self.goal_y = ahead, behind, goal_y

    def act(self, observation, info) -> int:
        x, y = observation[0][0], observation[0][1]
        if abs(y - self.goal_y) < 1.0:
            return 1  # IDLE: in the goal lane
        near = [
            v
            for v in observation[1:]
            if abs(v[1] - self.goal_y) < 2.0 and -self.behind < v[0] - x < self.ahead
        ]
        return 1 if near else 2  # IDLE, or LANE_RIGHT (towards +y)


class Steer:
    """``ContinuousAction``: full throttle and steering, until it leaves the road."""

    def act(self, observation, info):
        return [1.0, 1.0]


class Nothing:
    """Neither a planner nor a policy."""


class BadAction:
    """``DiscreteMetaAction`` with an index it does not have."""

    config = {"action": {"type": "DiscreteMetaAction"}}

    def act(self, observation, info) -> int:
        return 7
