"""``deltalane report RUN_DIR``: a self-contained ``report.html`` and a ``report.md`` beside it.

The report of a run folder (``summary.json``, ``episodes.jsonl``, ``run.json``):
the verdict table, the per-instant collision frequency against t for each
planner with Δ drawn, the calibration plot when the run belongs to a sweep
(``deltalane sweep --sim``), the plans over the contours, and the five worst
episodes with the command that replays each. The HTML embeds its figures as
base64 PNG; the Markdown links the PNG files written beside it.
"""

from deltalane.report.document import REPORT_FIGURES, write_report

__all__ = ["REPORT_FIGURES", "write_report"]
