"""The Monte Carlo campaign runner behind ``deltalane run``.

Plan once per planner at t0 from the distributions, then play N sampled
episodes per planner in highway-env (the same samples for every planner), in
K worker processes, and measure the empirical collision rates against Δ.

Modules: ``campaign`` (:func:`run_campaign`, the orchestration), ``workers``
(the episode runner and worker processes), ``baseline`` (the ``mobil`` ego:
highway-env's IDM/MOBIL driver), ``summary`` (rates with Clopper–Pearson
intervals, percentiles, the printed table), ``output`` (the run folder,
atomic writes, jsonl appends), ``episode_log`` (one MCAP log per episode).

A run folder holds ``run.json`` (configuration and plans), ``episodes.jsonl``
(one row per episode, in (planner, k) order once the run ends),
``summary.json`` and ``episodes/<planner>/episode_<k>.mcap``.
"""

from __future__ import annotations

from deltalane.harness.campaign import PLANNERS, Campaign, CampaignResult, available_planners, run_campaign
from deltalane.harness.output import read_jsonl
from deltalane.harness.summary import format_table, summarise

__all__ = [
    "PLANNERS",
    "Campaign",
    "CampaignResult",
    "available_planners",
    "format_table",
    "read_jsonl",
    "run_campaign",
    "summarise",
]
