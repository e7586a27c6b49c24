"""``SceneObservation``: the ego and every surrounding vehicle, in scenario order, as one array.

A light highway-env ``ObservationType`` (no pandas): row 0 is the ego, row
i + 1 the scenario's i-th ``[[vehicle]]``; the columns are :data:`FEATURES`,
absolute and in SI units (x = x1 [m], y = x2 [m], vx, vy [m/s], heading
[rad], length, width [m]). highway-env's ``Kinematics`` is about ten times
slower per step; configure ``{"observation": {"type": "Kinematics", ...}}``
to use it instead.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
from gymnasium import spaces
from highway_env.envs.common.observation import ObservationType

if TYPE_CHECKING:
    from deltalane.sim.env import LaneChangeEnv

__all__ = ["BOUNDS", "FEATURES", "SceneObservation"]

FEATURES = ("x", "y", "vx", "vy", "heading", "length", "width")
"""Columns of :class:`SceneObservation`."""

BOUNDS = ((-1e6, 1e6), (-1e6, 1e6), (-100.0, 100.0), (-100.0, 100.0), (-1e3, 1e3), (0.0, 100.0), (0.0, 100.0))
"""Finite bounds of each column ([m], [m/s], [rad]; highway-env does not wrap headings), wide on purpose."""


class SceneObservation(ObservationType):
    """Absolute kinematics and sizes of the ego and the scenario's vehicles (float32)."""

    def __init__(self, env: LaneChangeEnv, **kwargs: object) -> None:
        super().__init__(env)
        self.rows = 1 + env.vehicle_count

    def space(self) -> spaces.Space:
        low = np.tile(np.array([lo for lo, _ in BOUNDS], dtype=np.float32), (self.rows, 1))
        high = np.tile(np.array([hi for _, hi in BOUNDS], dtype=np.float32), (self.rows, 1))
        return spaces.Box(low, high, dtype=np.float32)

    def observe(self) -> np.ndarray:
        if self.env.road is None or self.env.vehicle is None:
            return np.zeros((self.rows, len(FEATURES)), dtype=np.float32)
        rows = []
        for v in (self.env.vehicle, *self.env.others):
            x, y = v.position.tolist()
            h, s = v.heading, v.speed
            rows.append((x, y, s * math.cos(h), s * math.sin(h), h, v.LENGTH, v.WIDTH))
        return np.array(rows, dtype=np.float32)
