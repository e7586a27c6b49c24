"""``deltalane verify PLAN.json --scenario S``: re-verify a saved plan against its scenario."""

from __future__ import annotations

from deltalane.commands._args import positive_int
from deltalane.planning import as_scenario
from deltalane.validation.verify import VerifyReport, verify


def add(sub) -> None:
    p = sub.add_parser(
        "verify",
        help="re-verify a saved plan (deltalane plan --json) against its scenario",
        description="Exit 0 when the plan is what it states, 1 when it is rejected "
        "(the reasons are listed), 2 when the input cannot be read.",
    )
    p.add_argument("plan", help="plan JSON file (deltalane plan --json)")
    p.add_argument("--scenario", required=True, help="scenario TOML file the plan was made for")
    p.add_argument("--delta", type=float, help="the --delta the plan was made with (default: the scenario's)")
    p.add_argument(
        "--segments",
        type=positive_int,
        help="the --segments the plan was made with (default: the scenario's)",
    )
    p.add_argument("--planner", help="the plan to take from a file holding several")
    p.set_defaults(func=run)


def describe(r: VerifyReport) -> str:
    """One line of verdict, then one line per problem."""
    entries = r.certificate_entries
    cert = (
        "no certificate"
        if entries is None
        else f"{entries[1]}/{entries[0]} SOS bounds, {entries[2]}/{entries[0]} exact minima"
    )
    verdict = "verified" if r.verified else "REJECTED"
    lines = [
        f"{r.planner} {r.stored_status}: {verdict} (the checks give {r.checked_status}; {cert}; "
        f"{r.verify_time_s * 1e3:.1f} ms)"
    ]
    lines += [f"  - {p}" for p in r.problems]
    return "\n".join(lines)


def run(args) -> int:
    r = verify(
        args.plan, as_scenario(args.scenario), delta=args.delta, segments=args.segments, planner=args.planner
    )
    print(describe(r))
    return 0 if r.verified else 1
