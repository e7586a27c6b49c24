"""The Δ sweep: plan and validate for each risk bound Δ, one calibration row each.

Every Δ of every planner is validated with the same seed (common random
numbers: the same samples η), so differences between rows come from the
trajectories, not from sampling noise.
"""

from __future__ import annotations

import csv
import io
import json
from collections.abc import Iterable, Sequence
from dataclasses import asdict, dataclass, field
from os import PathLike
from typing import Any

from tqdm import tqdm

from deltalane._core import DeltalaneError, Scenario, check_delta
from deltalane.planning import as_scenario, plan, planners
from deltalane.validation.montecarlo import DEFAULT_TIME_LIMIT_S, NO_TRAJECTORY, ValidationReport, validate

__all__ = ["COLUMNS", "DEFAULT_DELTAS", "Sweep", "SweepRow", "run_sweep"]

DEFAULT_DELTAS = (0.01, 0.02, 0.05, 0.1, 0.2, 0.3)

#: The columns of ``calibration.csv``, in order (see :class:`SweepRow`).
COLUMNS = (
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
)


@dataclass(frozen=True)
class SweepRow:
    """One planner at one Δ. Risk fields are ``None`` when the plan holds no trajectory.

    - ``bound_max``: the largest Cantelli bound along the path over all
      obstacles (exact, from the planner) — what the plan is certified by;
    - ``pointwise_max`` [``pointwise_lo``, ``pointwise_hi``]: the largest
      estimated ``Prob(x(t) ∈ obstacle)`` over obstacles and grid times, with
      the Clopper–Pearson interval at that obstacle (``pointwise_obstacle``)
      and time (``pointwise_time``);
    - ``trajectory_risk`` [``trajectory_lo``, ``trajectory_hi``]:
      ``Prob(collision with any obstacle at some t)``;
    - ``bound_ok``: every obstacle's pointwise upper confidence bound ≤ its Δ;
    - ``samples`` drawn and the rule that ``stopped_by`` the validation
      (``time_limit`` when its wall-clock budget ran out first).
    """

    planner: str
    delta: float
    status: str
    length: float | None
    bound_max: float | None
    pointwise_max: float | None = None
    pointwise_lo: float | None = None
    pointwise_hi: float | None = None
    pointwise_obstacle: str | None = None
    pointwise_time: float | None = None
    trajectory_risk: float | None = None
    trajectory_lo: float | None = None
    trajectory_hi: float | None = None
    bound_ok: bool | None = None
    samples: int = 0
    stopped_by: str | None = None
    per_obstacle: tuple[dict[str, Any], ...] = field(default=(), repr=False)

    @property
    def validated(self) -> bool:
        return self.pointwise_max is not None

    @property
    def certified(self) -> bool:
        return self.status == "Certified"

    def to_dict(self) -> dict[str, Any]:
        d = asdict(self)
        d["per_obstacle"] = list(self.per_obstacle)
        return d

    def csv_values(self) -> list[str]:
        """The :data:`COLUMNS` as text (empty for missing values)."""
        out = []
        for c in COLUMNS:
            v = getattr(self, c)
            out.append("" if v is None else repr(v) if isinstance(v, float) else str(v))
        return out


def row_of(planner: str, delta: float, p, result: ValidationReport | None) -> SweepRow:
    """The calibration row of plan ``p`` (made at ``delta``) and its validation."""
    bounds = [b for _, b in p.max_risk_bound]
    base = dict(
        planner=planner,
        delta=float(delta),
        status=p.status,
        length=None if p.status in NO_TRAJECTORY else float(p.length),
        bound_max=max(bounds) if bounds else None,
    )
    if result is None:
        return SweepRow(**base)
    worst = max(result.per_obstacle, key=lambda o: o.pointwise_max.p, default=None)
    per = tuple(
        dict(
            name=o.name,
            delta=o.delta,
            bound_max_grid=o.bound_max,
            pointwise_max=o.pointwise_max.p,
            pointwise_lo=o.pointwise_max.lo,
            pointwise_hi=o.pointwise_max.hi,
            pointwise_time=o.pointwise_max_time,
            trajectory_risk=o.trajectory_risk.p,
            trajectory_lo=o.trajectory_risk.lo,
            trajectory_hi=o.trajectory_risk.hi,
            verdict=o.verdict,
        )
        for o in result.per_obstacle
    )
    r = result.trajectory_risk
    return SweepRow(
        **base,
        pointwise_max=None if worst is None else worst.pointwise_max.p,
        pointwise_lo=None if worst is None else worst.pointwise_max.lo,
        pointwise_hi=None if worst is None else worst.pointwise_max.hi,
        pointwise_obstacle=None if worst is None else worst.name,
        pointwise_time=None if worst is None else worst.pointwise_max_time,
        trajectory_risk=r.p,
        trajectory_lo=r.lo,
        trajectory_hi=r.hi,
        bound_ok=result.ok,
        samples=result.samples,
        stopped_by=result.stopped_by,
        per_obstacle=per,
    )


@dataclass
class Sweep:
    """The rows of a Δ sweep with the settings that made them."""

    scenario: str
    scenario_hash: str
    settings: dict[str, Any]
    rows: list[SweepRow]

    def to_dict(self) -> dict[str, Any]:
        return {
            "scenario": self.scenario,
            "scenario_hash": self.scenario_hash,
            "settings": dict(self.settings),
            "columns": list(COLUMNS),
            "rows": [r.to_dict() for r in self.rows],
        }

    def to_json(self) -> str:
        return json.dumps(self.to_dict(), indent=1, allow_nan=False)

    def to_csv(self) -> str:
        buf = io.StringIO()
        w = csv.writer(buf, lineterminator="\n")
        w.writerow(COLUMNS)
        for r in self.rows:
            w.writerow(r.csv_values())
        return buf.getvalue()

    def planners(self) -> list[str]:
        """The planners in the order they were swept."""
        return list(dict.fromkeys(r.planner for r in self.rows))

    def broken(self) -> list[SweepRow]:
        """Certified rows whose pointwise upper confidence bound exceeds Δ for some obstacle."""
        return [r for r in self.rows if r.certified and r.bound_ok is False]


def _check_deltas(deltas: Iterable[float]) -> list[float]:
    out = [check_delta(f"deltas[{i}]", d) for i, d in enumerate(deltas)]
    if not out:
        raise DeltalaneError("deltas: expected at least one risk bound Δ")
    return out


def _check_planners(names: Sequence[str]) -> list[str]:
    known = planners()
    out = list(dict.fromkeys(known if "all" in names else names))
    unknown = [n for n in out if n not in known]
    if not out or unknown:
        raise DeltalaneError(
            f"planner: unknown {unknown or names}; expected some of {', '.join(known)} or all"
        )
    return out


def run_sweep(
    scenario: Scenario | str | PathLike[str],
    deltas: Iterable[float] = DEFAULT_DELTAS,
    planner: str | Sequence[str] = "sos",
    samples: int = 200_000,
    seed: int = 0,
    confidence: float = 0.95,
    grid: int = 101,
    segments: int | None = None,
    progress: bool = False,
    time_limit: float | None = DEFAULT_TIME_LIMIT_S,
) -> Sweep:
    """Plans with each planner at each Δ and validates every plan holding a trajectory.

    Plans that are ``Infeasible`` (or failed in the solver) give a row
    without risk figures. ``progress`` shows a bar on a terminal.
    ``time_limit`` is the wall-clock budget of each validation [s] (see
    :func:`deltalane.validate`).
    """
    sc = as_scenario(scenario)
    ds = _check_deltas(deltas)
    names = _check_planners([planner] if isinstance(planner, str) else list(planner))
    jobs = [(n, d) for n in names for d in ds]
    rows = []
    bar = tqdm(jobs, desc=f"sweep {sc.name}", unit="plan", disable=None if progress else True)
    for name, d in bar:
        bar.set_postfix_str(f"{name} Δ={d:g}")
        p = plan(sc, delta=d, planner=name, segments=segments)
        result = None
        if p.status not in NO_TRAJECTORY:
            result = validate(
                p, sc, samples=samples, seed=seed, confidence=confidence, grid=grid, time_limit=time_limit
            )
        rows.append(row_of(name, d, p, result))
    bar.close()
    settings = dict(
        deltas=ds,
        planners=names,
        samples=samples,
        seed=seed,
        confidence=confidence,
        grid=grid,
        segments=segments,
        time_limit=time_limit,
    )
    return Sweep(scenario=sc.name, scenario_hash=sc.hash, settings=settings, rows=rows)
