"""The ``deltalane`` command line: one subcommand per job.

Each subcommand lives in ``deltalane.commands.<name>`` with an ``add(subparsers)``
function that registers it and a ``run(args)`` that does the work.
"""

from __future__ import annotations

import argparse
import sys

from deltalane import DeltalaneError, __version__
from deltalane.commands import contours, demo, logs, plan, replay, run, scenario, sweep, validate, verify

COMMANDS = (scenario, contours, plan, verify, validate, sweep, demo, replay, logs, run)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="deltalane", description="Risk-bounded lane-change planning, validation and replay."
    )
    parser.add_argument("--version", action="version", version=f"deltalane {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for module in COMMANDS:
        module.add(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except DeltalaneError as e:
        print(f"deltalane {args.command}: {e}", file=sys.stderr)
        return 2
    except FileNotFoundError as e:
        print(f"deltalane {args.command}: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"deltalane {args.command}: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
