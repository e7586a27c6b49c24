"""``deltalane logs check DIR``: verify every MCAP episode log below DIR."""

from __future__ import annotations

from deltalane.replay import check_file, find_logs, write_report


def add(sub) -> None:
    p = sub.add_parser("logs", help="inspect MCAP episode logs")
    actions = p.add_subparsers(dest="action", required=True, metavar="ACTION")
    c = actions.add_parser(
        "check",
        help="read every *.mcap below DIR back; report ok, truncated (recovered) or unreadable",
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
        if args.quiet and c.status == "ok":
            continue
        if c.status == "ok":
            head = f"{c.messages} messages"
        elif c.status == "truncated":
            head = f"recovered {c.messages} messages ({c.error})"
        else:
            head = c.error or ""
        print(f"{c.status:10} {path}  {head}")
        if c.counts:
            print(f"           {_counts(c.counts)}")
    bad = [c for c in checks if c.status != "ok"]
    print(f"{len(checks)} files: {len(checks) - len(bad)} ok, {len(bad)} not ok")
    if args.json:
        print(f"wrote {write_report(checks, args.json)}")
    return 1 if bad else 0
