"""The Monte Carlo campaign runner behind ``deltalane run``.

Plan once per planner at t0 from the distributions, then play N sampled
episodes per planner in highway-env (the same samples for every planner), in
K worker processes, and test the guarantee: one verdict per planner.

Modules: ``spec`` (:class:`Campaign`, its settings and their checks), ``run``
(:func:`run_campaign`: planning once, the run folder, the executor),
``local`` (this process or forked worker processes), ``ray_executor`` (Ray
tasks), ``workers`` (the episode runner in a worker), ``recorder`` (each row
recorded, the progress bar), ``resume`` (completing an interrupted run),
``summary`` (rates with Clopper–Pearson intervals, spreads, the printed
table), ``verdict`` (the per-instant collision frequency, its maximum over t
with simultaneous bounds, :class:`Verdict`), ``output`` (the run folder,
atomic writes, jsonl appends, parquet),
``episode_log`` (one MCAP log per episode), ``sweep`` (the Δ sweep through
the simulator, ``deltalane sweep --sim``).

A run folder holds ``run.json`` (configuration and plans), ``episodes.jsonl``
(one row per episode, in (planner, k) order once the run ends),
``episodes.parquet`` (the same rows, flat columns), ``summary.json`` and
``episodes/<planner>/episode_<k>.mcap``; every field is in ``docs/outputs.md``.
"""

from __future__ import annotations

from deltalane.campaign.output import read_jsonl
from deltalane.campaign.run import CampaignResult, run_campaign
from deltalane.campaign.spec import PLANNERS, Campaign, available_planners
from deltalane.campaign.summary import format_table, summarise
from deltalane.campaign.verdict import Verdict

__all__ = [
    "PLANNERS",
    "Campaign",
    "CampaignResult",
    "Verdict",
    "available_planners",
    "format_table",
    "read_jsonl",
    "run_campaign",
    "summarise",
]
