"""``marinetraffic reproduce paper``: the seed paper's figures and a results table from the shipped policies.

    marinetraffic reproduce paper [--out DIR] [--static-policy NAME] [--dynamic-policy NAME] [--seed S]
                                  [--cases LIST] [--compare [LIST]] [--dpi N] [--no-progress] [--list-cases]

Writes ``paper_<case>.png`` per case (Fig. 5 cases I-III, Fig. 6 cases I-II, the square of Fig. 7, the dynamic
encounters), ``paper_overview.png``, ``results.md`` and ``results.json`` into DIR (see
:mod:`marinetraffic.evaluation.paper`); prints the table and the paths.  A progress bar goes to stderr.  Exit codes: 0
done, 2 bad input (unknown case or policy, a policy that cannot take a case's observations, an unwritable DIR).
"""

from __future__ import annotations

import sys
from pathlib import Path

from ._common import HELP_FORMAT, examples


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "reproduce", help="reproduce a publication's results (paper: the seed paper's figures and a table)",
        description="Reproduce a publication's results from the shipped policies.", formatter_class=HELP_FORMAT,
        epilog=examples("marinetraffic reproduce paper --out paper-results"))
    targets = parser.add_subparsers(dest="target", metavar="TARGET", required=True)
    paper = targets.add_parser(
        "paper", help="the seed paper's Figs. 5-7 and dynamic encounters, with a results table",
        description="Play the seed paper's test cases (Alam et al., 'AI on the Water', Sections 5-6) and write one "
                    "figure per case, an overview figure, and results.md / results.json with success, collision, "
                    "steps and minimum clearance per case.", formatter_class=HELP_FORMAT,
        epilog=examples("marinetraffic reproduce paper --out paper-results",
                        "marinetraffic reproduce paper --cases fig5-I,dynamic-2 --compare",
                        "marinetraffic reproduce paper --list-cases"))
    paper.add_argument("--out", default="paper-results", metavar="DIR",
                       help="output folder, created if missing (default: ./paper-results)")
    paper.add_argument("--static-policy", default=None, metavar="NAME",
                       help="policy for the static cases (Figs. 5-7); default dqn-paper-static (the paper's "
                            "Table 1), or sbmpc while its checkpoint cannot be loaded (noted)")
    paper.add_argument("--dynamic-policy", default=None, metavar="NAME",
                       help="policy for the dynamic encounters; default dqn-dynamic, or sbmpc while its checkpoint "
                            "cannot be loaded (noted)")
    paper.add_argument("--seed", type=int, default=0, help="episode and policy seed (default 0)")
    paper.add_argument("--cases", default=None, metavar="LIST",
                       help="comma-separated cases: keys (fig5-I, fig7-square, dynamic-2), scenario ids, or the "
                            "groups static, dynamic, all (default all); --list-cases shows them")
    paper.add_argument("--compare", nargs="?", const=",".join(_compare_default()), default=None, metavar="LIST",
                       help="also run these policies and draw them as faint tracks (default with the flag: "
                            f"{', '.join(_compare_default())})")
    paper.add_argument("--dpi", type=int, default=120, help="figure resolution (default 120)")
    paper.add_argument("--no-progress", action="store_true", help="no progress bar")
    paper.add_argument("--list-cases", action="store_true", help="list the cases and exit")
    paper.set_defaults(handler=_paper, _prog="marinetraffic reproduce paper")


def _compare_default() -> tuple[str, ...]:
    from ..evaluation.paper import COMPARE_POLICIES

    return COMPARE_POLICIES


def _error(message: str) -> int:
    print(f"marinetraffic reproduce paper: error: {message}", file=sys.stderr)
    return 2


def _split(text: str | None) -> list[str]:
    return [part.strip() for part in (text or "").split(",") if part.strip()]


def _paper(args) -> int:
    from tqdm import tqdm

    from ..evaluation import paper
    from ..policies import PolicyError

    if args.list_cases:
        width = max(len(c.key) for c in paper.CASES)
        for c in paper.CASES:
            print(f"{c.key:<{width}}  {c.scenario:<17}  {c.group:<7}  {c.figure}: {c.claim}")
        return 0
    if args.seed < 0:
        return _error("--seed must be non-negative")
    if args.dpi < 20:
        return _error("--dpi must be at least 20")
    try:
        cases = paper.select_cases(_split(args.cases))
    except ValueError as exc:
        return _error(str(exc))
    out = Path(args.out)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        return _error(f"cannot create --out {out}: {exc.strerror}")

    bars = []  # made on the first report, so that an early error leaves no empty bar behind

    def progress(done: int, total: int, label: str) -> None:
        if not bars:
            bars.append(tqdm(total=total, desc="reproduce paper", unit="task", file=sys.stderr,
                             disable=args.no_progress, leave=False))
        bar = bars[0]
        bar.set_postfix_str(label, refresh=False)
        bar.update(done - bar.n)

    try:
        result = paper.reproduce_paper(
            out, cases=[c.key for c in cases], static_policy=args.static_policy,
            dynamic_policy=args.dynamic_policy, seed=args.seed, compare=_split(args.compare), dpi=args.dpi,
            on_progress=progress)
    except (PolicyError, ValueError, OSError) as exc:
        # Unknown policies, a missing or malformed checkpoint, a policy given observations it was not trained on.
        return _error(str(exc))
    finally:
        for bar in bars:
            bar.close()

    for note in result.notes:
        print(f"note: {note}", file=sys.stderr)
    payload = result.payload
    print(f"Seed paper, Sections 5-6: {payload['summary']['success']} of {payload['summary']['cases']} cases "
          f"reached the destination, {payload['summary']['collisions']} collided (seed {payload['seed']})")
    print(paper.text_table(payload["rows"]))
    if payload["comparisons"]:
        print()
        print("comparison policies:")
        print(paper.text_table(payload["comparisons"]))
    print()
    for path in result.paths:
        print(f"wrote {path}")
    return 0
