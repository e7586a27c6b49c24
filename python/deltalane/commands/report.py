"""``deltalane report RUN_DIR``: a self-contained report.html and a report.md of a run folder."""

from __future__ import annotations


def add(sub) -> None:
    p = sub.add_parser(
        "report",
        help="write report.html (self-contained) and report.md of a run folder",
        description="The verdict table, the per-instant collision frequency against t with Δ, the "
        "calibration plot of a sweep, the plans and the five worst episodes with their replay commands.",
    )
    p.add_argument(
        "run_dir",
        help="a run folder of `deltalane run` (or of a sweep's runs/delta-<Δ>/), or a bench folder of "
        "`deltalane bench`",
    )
    p.set_defaults(func=run)


def run(args) -> int:
    from deltalane.report import write_report

    html, md = write_report(args.run_dir)
    print(f"wrote {html} and {md}")
    return 0
