"""``deltalane logs check DIR``: verify every MCAP episode log below DIR (CRCs, framing, summary).

Each file is reported as ``ok``, ``truncated``, ``corrupt`` or ``unreadable`` (see
``deltalane.replay.check.FileCheck``); the exit code is 0 when every file is ok, 1 otherwise (or
when DIR holds no log), 2 when DIR does not exist."""

from __future__ import annotations

from collections import Counter

from deltalane.replay import check_file, find_logs, write_report
from deltalane.replay.check import OK, TRUNCATED


def add(sub) -> None:
    p = sub.add_parser("logs", help="inspect MCAP episode logs")
    actions = p.add_subparsers(dest="action", required=True, metavar="ACTION")
    c = actions.add_parser(
        "check",
        help="read every *.mcap below DIR back, verifying its CRCs and summary; report each as ok, "
        "truncated (ends early; recovered messages counted), corrupt (what is wrong) or unreadable "
        "(not an MCAP file); exit 1 unless all are ok",
    )
    c.add_argument("dir", help="a run folder (searched recursively) or one .mcap file")
    c.add_argument("--json", help="also write the report as JSON to this file (atomically)")
    c.add_argument("--quiet", action="store_true", help="print only files that are not ok, and the total")
    p.set_defaults(func=run)


def _counts(counts) -> str:
    """Message counts per channel, siblings with equal counts grouped: ``/world/vehicles/{a,b} 60``."""
    groups: dict[tuple[str, int], list[str]] = {}
    for topic, n in sorted(counts.items()):
        parent, _, leaf = topic.rpartition("/")
        groups.setdefault((parent, n), []).append(leaf)
    parts = []
    for (parent, n), leaves in sorted(groups.items(), key=lambda g: f"{g[0][0]}/{g[1][0]}"):
        name = leaves[0] if len(leaves) == 1 else "{" + ",".join(leaves) + "}"
        parts.append(f"{parent}/{name} {n}")
    return ", ".join(parts)


def run(args) -> int:
    logs = find_logs(args.dir)
    if not logs:
        print(f"{args.dir}: no .mcap files found")
        return 1
    checks = []
    for path in logs:
        c = check_file(path)
        checks.append(c)
        if args.quiet and c.status == OK:
            continue
        if c.status == OK:
            head = f"{c.messages} messages"
        elif c.status == TRUNCATED:
            head = f"recovered {c.messages} messages ({c.error})"
        else:
            head = c.error or ""
        print(f"{c.status:10} {path}  {head}")
        if c.counts:
            print(f"           {_counts(c.counts)}")
    bad = Counter(c.status for c in checks if c.status != OK)
    n_bad = sum(bad.values())
    kinds = f" ({', '.join(f'{n} {status}' for status, n in sorted(bad.items()))})" if bad else ""
    print(f"{len(checks)} files: {len(checks) - n_bad} ok, {n_bad} not ok{kinds}")
    if args.json:
        print(f"wrote {write_report(checks, args.json)}")
    return 1 if bad else 0
