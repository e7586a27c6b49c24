"""The ``deltalane`` command line: one subcommand per job.

Each subcommand lives in ``deltalane.commands.<name>`` with an ``add(subparsers)``
function that registers it and a ``run(args)`` that does the work.
"""

from __future__ import annotations

import argparse
import os
import sys

from deltalane import DeltalaneError, __version__
from deltalane.commands import (
    bench,
    contours,
    demo,
    logs,
    plan,
    replay,
    report,
    run,
    scenario,
    suite,
    sweep,
    validate,
    verify,
)

COMMANDS = (scenario, suite, contours, plan, verify, validate, sweep, demo, replay, logs, run, bench, report)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="deltalane", description="Risk-bounded lane-change planning, validation and replay."
    )
    parser.add_argument("--version", action="version", version=f"deltalane {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for module in COMMANDS:
        module.add(sub)
    return parser


BROKEN_PIPE = 128 + 13
"""The exit code when stdout is closed early (``deltalane … | head``): a process ended by SIGPIPE
reports the same, as the coreutils do; nothing more is printed."""


def main(argv: list[str] | None = None) -> int:
    """Runs the command line ``argv`` (default ``sys.argv[1:]``); its exit code."""
    try:
        code = _run(argv)
        sys.stdout.flush()  # a reader gone shows here, not as a traceback at exit
        return code
    except BrokenPipeError:
        # stdout goes nowhere from now on, so the interpreter's last flush cannot fail again
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        os.close(devnull)
        return BROKEN_PIPE


def _run(argv: list[str] | None) -> int:
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as e:  # a usage error (2), or --help/--version (0): argparse printed it
        return e.code if isinstance(e.code, int) else 0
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
