"""Shared figure helpers."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

__all__ = ["plt", "save", "plot_extent"]


def save(fig, out: str | Path) -> Path:
    """Writes a figure atomically (temp file + rename) and closes it."""
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_name(f".{out.name}.tmp{out.suffix}")
    fig.savefig(tmp, dpi=130, bbox_inches="tight")
    tmp.replace(out)
    plt.close(fig)
    return out


def plot_extent(scenario, points: list[tuple[float, float]], margin: float = 0.15):
    """A plotting window: the scenario's bounds where given, else the points plus a margin."""
    bx1, bx2 = scenario.bounds()
    xs = [p[0] for p in points]
    ys = [p[1] for p in points]
    lo1, hi1 = (min(xs), max(xs)) if bx1 is None else bx1
    lo2, hi2 = (min(ys), max(ys)) if bx2 is None else bx2
    if bx1 is not None:
        lo1, hi1 = min(lo1, *xs), max(hi1, *xs)
    if bx2 is not None:
        lo2, hi2 = min(lo2, *ys), max(hi2, *ys)
    span = max(hi1 - lo1, hi2 - lo2, 1e-9)
    m = margin * span
    return (lo1 - m, hi1 + m), (lo2 - m, hi2 + m)
