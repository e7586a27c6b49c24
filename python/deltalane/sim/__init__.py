"""The highway-env simulator loop: a gymnasium environment and a single-episode runner.

Importing this package registers ``deltalane/LaneChange-v0`` with gymnasium
(idempotent), so ``gymnasium.make("deltalane/LaneChange-v0", scenario=...,
plan=..., vehicles="scripted", tracking="ideal")`` works after ``import
deltalane.sim`` (or use the id ``"deltalane.sim:deltalane/LaneChange-v0"``).

Modules: ``env`` (:class:`LaneChangeEnv`), ``observation`` (its default
observation), ``vehicles`` (placing, resizing, scripted vehicles),
``tracking`` (references, ideal and controller tracking, the fallback rule),
``controller`` (the plan controller on highway-env's bicycle, with look-ahead blends),
``footprint`` (rectangle overlap and clearance), ``mobil`` (the ``mobil``
ego: highway-env's IDM/MOBIL driver), ``play`` (:func:`run_episode`,
``play`` and ``episode_summary``). The per-step measurements (footprint overlap and
clearance, model containment) are ``deltalane._core.EpisodeTrace``'s, which
keeps an episode's steps in columns.
"""

from __future__ import annotations

import gymnasium as gym

from deltalane.sim.env import LaneChangeEnv
from deltalane.sim.play import run_episode

__all__ = ["ENV_ID", "LaneChangeEnv", "register", "run_episode"]

ENV_ID = "deltalane/LaneChange-v0"
"""The gymnasium id of :class:`LaneChangeEnv`."""


def register() -> None:
    """Registers :data:`ENV_ID` with gymnasium unless it already is."""
    if ENV_ID not in gym.registry:
        gym.register(id=ENV_ID, entry_point="deltalane.sim.env:LaneChangeEnv", nondeterministic=False)


register()
