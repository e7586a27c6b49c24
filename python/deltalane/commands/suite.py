"""``deltalane suite list SUITE`` and ``deltalane suite export SUITE DIR``: a suite's scenarios.

Every scenario is generated and compiled by the loader of scenario files (a suite whose template
makes a bad scenario is refused, exit 2, naming the suite, the scenario and the field).
"""

from __future__ import annotations

from pathlib import Path


def add(sub) -> None:
    p = sub.add_parser("suite", help="list or export the scenarios a suite file generates")
    ssub = p.add_subparsers(dest="action", required=True, metavar="ACTION")
    lst = ssub.add_parser(
        "list", help="one line per scenario: id, difficulty, lanes, vehicles, leader, cut-in"
    )
    lst.add_argument("suite", help="suite TOML file (suites/*.toml)")
    lst.set_defaults(func=run_list)
    exp = ssub.add_parser(
        "export", help="write every scenario as a scenario file <suite>-<index>.toml into DIR"
    )
    exp.add_argument("suite", help="suite TOML file (suites/*.toml)")
    exp.add_argument("dir", help="folder to write into (created if missing; existing files are replaced)")
    exp.set_defaults(func=run_export)


def run_list(args) -> int:
    from deltalane.suite import generate_all, load_suite

    suite = load_suite(args.suite)
    print(f"{suite.path}: {suite.name}, {suite.scenarios} scenarios, seed {suite.seed}")
    print(f"{'id':<16} {'difficulty':>10} {'lanes':>5} {'vehicles':>8}  situation")
    for g in generate_all(suite):
        what = ("leader" if g.leader else "free lane") + (", cut-in" if g.cut_in else "")
        print(f"{g.id:<16} {g.difficulty:>10.3f} {g.lanes:>5} {g.vehicles:>8}  {what}")
    return 0


def run_export(args) -> int:
    from deltalane import DeltalaneError
    from deltalane.atomic import write_text_atomic
    from deltalane.suite import generate_all, load_suite

    suite = load_suite(args.suite)
    scenarios = generate_all(suite)  # all compiled before anything is written
    out = Path(args.dir)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise DeltalaneError(f"{out}: cannot be made a folder ({e.strerror or e})") from None
    for g in scenarios:
        write_text_atomic(out / g.file_name, g.text)
    print(f"wrote {len(scenarios)} scenario files of {suite.name} into {out}")
    return 0
