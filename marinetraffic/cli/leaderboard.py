"""``marinetraffic leaderboard``: build, check and describe the leaderboard.

    marinetraffic leaderboard build  [--dir D] [--results DIR] [--out DIR]  # check, then README.md, index.html, cards
    marinetraffic leaderboard check  [--dir D] [--results DIR] [--replay N] # exit 1 with the reasons when unfit

The board is ``./leaderboard`` of the working directory unless ``--dir`` names another (never the installed
package's folder).
    marinetraffic leaderboard schema [--out FILE] [--check]        # the result files' JSON schema

``build`` and ``check`` never import or run a submitted policy: they read the result files and replay every public
episode from its compact records through the simulator (recomputing every row), and play ``--replay N`` episodes
of each result of one of the package's own policies again with that policy (default 2, drawn at random;
``--replay-seed S`` fixes the draw).  Exit codes: 0 fine, 1 a result is refused (or the schema file is stale), 2 bad
input.
"""

from __future__ import annotations

import argparse

import sys
from pathlib import Path


def register(subparsers) -> None:
    parser = subparsers.add_parser("leaderboard", help="build or check the leaderboard from result files",
                                   description="Build README.md and index.html from leaderboard results, or check "
                                               "the results.")
    sub = parser.add_subparsers(dest="action", metavar="ACTION", required=True)
    build = sub.add_parser(
        "build", help="check the results, then regenerate the board's README.md, index.html and cards",
        description="Check every result (as `check` does), then write README.md, index.html and the description "
                    "pages. If any result fails, nothing is written and the exit code is 1.",
        epilog="examples:\n  marinetraffic leaderboard build                 # ./leaderboard (results in "
               "./leaderboard/results)\n  marinetraffic leaderboard build --dir my-board  # my-board/results -> "
               "my-board/", formatter_class=argparse.RawDescriptionHelpFormatter)
    _board_flags(build, out=True)
    build.set_defaults(handler=_build)
    check = sub.add_parser(
        "check", help="validate the results against the schema, the suites, the scenarios and the simulation",
        description="Exit 1 with the reasons when a result is unfit for the board (schema, versions, suite and "
                    "scenario hashes and families, behaviour fingerprint, commits, the package policies' flags, "
                    "aggregates; every public episode replayed from its compact records and every row recomputed), "
                    "or when there are no result files.",
        epilog="examples:\n  marinetraffic leaderboard check\n  marinetraffic leaderboard check --results "
               "results/", formatter_class=argparse.RawDescriptionHelpFormatter)
    _board_flags(check, out=False)
    check.set_defaults(handler=_check)
    schema = sub.add_parser("schema", help="write (or check) the JSON schema of result files")
    schema.add_argument("--out", default=None, metavar="FILE",
                        help="default: leaderboard/result.schema.json; '-' for stdout")
    schema.add_argument("--check", action="store_true", help="exit 1 if the file differs from the schema")
    schema.set_defaults(handler=_schema)


def _board_flags(parser, out: bool) -> None:
    parser.add_argument("--dir", default="leaderboard", metavar="D",
                        help="the board's folder: results from D/results" + (", files written to D" if out else "")
                             + " (default: ./leaderboard)")
    parser.add_argument("--results", default=None, metavar="DIR", help="result files (default: D/results)")
    parser.add_argument("--replay", type=_count, default=None, metavar="N",
                        help="episodes of each result of a package policy played again by the policy (default 2; "
                             "0: none)")
    parser.add_argument("--replay-seed", type=_count, default=None, metavar="S",
                        help="draw those episodes from seed S (default: at random)")
    if out:
        parser.add_argument("--out", default=None, metavar="DIR", help="where the files go (default: D)")


def _count(text: str) -> int:
    if not text.isdigit():
        raise argparse.ArgumentTypeError(f"expected a non-negative integer, got {text!r}")
    return int(text)


def _build(args) -> int:
    from ..evaluation import leaderboard

    try:
        written = leaderboard.build(args.results, args.out, folder=args.dir, policy_replays=args.replay,
                                    replay_seed=args.replay_seed)
    except leaderboard.LeaderboardError as exc:
        print(f"marinetraffic leaderboard build: refused:\n{exc}", file=sys.stderr)
        return 1
    for path in written:
        print(f"wrote {path}")
    return 0


def _check(args) -> int:
    from ..evaluation import leaderboard

    results = Path(args.results) if args.results else Path(args.dir) / "results"
    notes: list[str] = []
    count, problems = leaderboard.check(results, policy_replays=args.replay, replay_seed=args.replay_seed,
                                        notes=notes)
    for note in notes:
        print(f"note: {note}")
    for problem in problems:
        print(problem, file=sys.stderr)
    if problems:
        print(f"{len(problems)} problem(s) in {count} result file(s)", file=sys.stderr)
        return 1
    print(f"{count} result file(s) fine")
    return 0


def _schema(args) -> int:
    from ..evaluation import leaderboard, results
    from ..files import atomic_write_text

    text = results.json_schema_text()
    if args.out == "-":
        sys.stdout.write(text)
        return 0
    path = Path(args.out) if args.out else leaderboard.leaderboard_folder() / "result.schema.json"
    if args.check:
        current = path.read_text(encoding="utf-8") if path.exists() else None
        if current != text:
            print(f"{path} is stale: run `marinetraffic leaderboard schema`", file=sys.stderr)
            return 1
        print(f"{path} is up to date")
        return 0
    atomic_write_text(path, text)
    print(f"wrote {path}")
    return 0
