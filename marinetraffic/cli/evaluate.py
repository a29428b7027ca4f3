"""``marinetraffic evaluate``: score a policy on an evaluation suite and write its result file.

    marinetraffic evaluate --policy NAME|module:factory --suite NAME|FILE.yaml --out FILE.json
                           [--workers N] [--backend serial|process|ray] [--salt S] [--resume] [--records DIR]
                           [--episode-timeout S] [--no-progress]
    marinetraffic evaluate --policy NAME --scenario FILE_OR_ID [--seeds 0-99 | 0,3,7] [--out FILE.json] ...

The second form (:mod:`marinetraffic.evaluation.adhoc`) scores a policy on one scenario of your own (or of the
library): an ``adhoc`` result, written to ``<policy>.<scenario-id>.json`` unless ``--out`` says otherwise, that
``leaderboard check`` validates and the leaderboard never shows.

A progress bar (episodes done, success so far, ETA) goes to stderr and a summary to stdout.  A held-out suite's
salt comes from the environment variable ``MARINETRAFFIC_SALT`` (preferred: a ``--salt`` argument shows in ``ps``
and in shell history).  A held-out result holds aggregates only; its rows, records and checkpoint are kept only
when ``--records DIR`` names a folder outside the source checkout.  Ctrl-C keeps the episodes done in ``FILE.json.partial``; ``--resume`` continues from it.  Exit
codes: 0 done, 2 bad input (unknown policy or suite, a held-out suite without its salt, a checkpoint of another
run, an output path that cannot be written or that another evaluation is writing), 3 the policy failed in an
episode ("policy P failed on scenario S seed N at step K: ..."; the finished episodes are kept for --resume),
130 interrupted.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
from pathlib import Path

from ..evaluation.faults import DEFAULT_EPISODE_TIMEOUT_S

from ._common import HELP_FORMAT, add_policy_option, examples, fail, out_suffix_problem, parse_policy_options

SALT_ENV = "MARINETRAFFIC_SALT"
PROG = "marinetraffic evaluate"
POLICY_FAILED = 3


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "evaluate", help="evaluate a policy on a suite and write its leaderboard result (.json)",
        description="Play every episode of SUITE (or of one SCENARIO on --seeds) with POLICY, score it and write one "
                    "result file.",
        formatter_class=HELP_FORMAT,
        epilog=examples("marinetraffic evaluate --policy los-pid --suite public-v1 --out los-pid.public-v1.json",
                        "marinetraffic evaluate --policy sbmpc --policy-option safety_distance_L=3 --suite "
                        "public-v1 --out sbmpc-3L.public-v1.json --workers 2",
                        "marinetraffic evaluate --policy mypkg.agent:make --suite my-suite.yaml --out mine.json "
                        "--resume",
                        "marinetraffic evaluate --policy sbmpc --scenario my-scenario-v1.yaml --seeds 0-9"))
    parser.add_argument("--policy", required=True, metavar="NAME",
                        help="a registered policy (random, los-pid, sbmpc, dqn-static, ...) or module:factory")
    add_policy_option(parser)
    what = parser.add_mutually_exclusive_group(required=True)
    what.add_argument("--suite", metavar="SUITE",
                      help="a suite name (public-v1, heldout-v2) or a suite YAML file (split: adhoc for your own "
                           "scenario files)")
    what.add_argument("--scenario", metavar="FILE_OR_ID",
                      help="evaluate on one scenario file (or library id) instead of a suite: an adhoc result")
    parser.add_argument("--seeds", default=None, metavar="0-99|0,3,7",
                        help="with --scenario: the seeds (default: the file's eval_seeds, else 0)")
    parser.add_argument("--out", default=None, metavar="FILE.json",
                        help="the result file to write (required with --suite; with --scenario default "
                             "<policy>.<scenario-id>.json)")
    parser.add_argument("--workers", type=_positive_int, default=None, metavar="N",
                        help="parallel episodes (default: the number of CPUs; 1 for --backend serial); at most the "
                             "episodes to play and the CPUs")
    parser.add_argument("--episode-timeout", type=_positive_seconds, default=DEFAULT_EPISODE_TIMEOUT_S, metavar="S",
                        help="end the run when one episode takes longer than S seconds (default "
                             f"{DEFAULT_EPISODE_TIMEOUT_S:g}; serial and process backends, and Ray where it can)")
    parser.add_argument("--backend", choices=("serial", "process", "ray"), default="process",
                        help="where episodes run: this process, local worker processes (default), or Ray")
    parser.add_argument("--salt", default=None, metavar="S",
                        help=f"the maintainers' salt of a held-out suite; prefer the environment variable "
                             f"{SALT_ENV} (arguments show in process lists)")
    parser.add_argument("--resume", action="store_true",
                        help="continue from FILE.json.partial (or a finished FILE.json): skip episodes done")
    parser.add_argument("--records", default=None, metavar="DIR",
                        help="where episode records (.npz) go (default: FILE.records/ next to the output; "
                             "held-out suites: none unless DIR, outside the source checkout, is given)")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    parser.set_defaults(handler=_evaluate, _prog=PROG)


def _error(message: str) -> int:
    return fail(PROG, message)


def _positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be at least 1, got {value}")
    return value


def _positive_seconds(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number of seconds, got {text!r}") from None
    if not (value > 0 and math.isfinite(value)):
        raise argparse.ArgumentTypeError(f"must be a positive number of seconds, got {text!r}")
    return value


def _busy_or_unwritable(out: str) -> str | None:
    """Why ``--out`` cannot be written, or that another evaluation is writing it (the runner then holds the lock
    for the run itself), or None."""
    from ..evaluation.outputs import OutputBusy, OutputLock, output_problem

    problem = output_problem(out)
    if problem:
        return problem
    try:
        with OutputLock(out):
            pass
    except OutputBusy as exc:
        return str(exc)
    return None


def _direct_suite(scenario: str, seeds: str | None):
    from ..evaluation import adhoc
    from ..evaluation.suites import SuiteError

    try:
        chosen = adhoc.parse_seeds(seeds) if seeds is not None else None
    except ValueError as exc:
        raise SuiteError(str(exc)) from None
    return adhoc.direct_suite(scenario, chosen)


def _default_out(policy: str, options: dict, suite) -> str:
    """``<policy>.<scenario-id>.json`` in the working directory, named by the policy's own name as check wants."""
    from ..evaluation import adhoc
    from ..policies import load_policy

    return adhoc.result_file_name(load_policy(policy, **options).name, suite)


def _evaluate(args) -> int:
    from ..evaluation import runner
    from ..evaluation.faults import EpisodeFailure
    from ..evaluation.suites import SuiteError, load_suite
    from ..evaluation.workers import usable_cpus
    from ..policies import PolicyError

    # module:factory policies in the working directory import like `python -m` would find them
    if os.getcwd() not in sys.path:
        sys.path.insert(0, os.getcwd())
    if args.suite is not None and args.out is None:
        return _error("--out FILE.json is required with --suite")
    if args.seeds is not None and args.scenario is None:
        return _error("--seeds goes with --scenario (a suite names its own seeds)")
    if args.out is not None:
        problem = out_suffix_problem("--out", args.out, (".json",), folder_must_exist=False)  # the writer makes it
        problem = problem or _busy_or_unwritable(args.out)  # before anything is loaded or simulated
        if problem:
            return _error(problem)
    try:
        options = parse_policy_options(args.policy_option)
    except ValueError as exc:
        return _error(str(exc))
    try:
        suite = load_suite(args.suite) if args.suite is not None else _direct_suite(args.scenario, args.seeds)
    except SuiteError as exc:
        return _error(str(exc))
    if args.out is None:
        try:
            args.out = _default_out(args.policy, options, suite)
        except PolicyError as exc:
            return _error(str(exc))
    salt = args.salt if args.salt is not None else os.environ.get(SALT_ENV) if suite.split == "heldout" else None
    workers = args.workers if args.workers is not None else (1 if args.backend == "serial" else usable_cpus())
    out = Path(args.out)
    if suite.split == "heldout":  # its checkpoint holds secret episodes: only beside records outside the checkout
        checkpoint = Path(args.records) / runner.HELDOUT_CHECKPOINT if args.records is not None else None
    else:
        checkpoint = runner.checkpoint_path(out)
    if checkpoint is not None and checkpoint.exists() and not args.resume:
        print(f"note: {checkpoint} holds an earlier partial run; starting afresh (use --resume to continue it)",
              file=sys.stderr)

    try:
        total = len(suite.episodes(salt))
    except SuiteError as exc:
        return _error(str(exc))
    bar = None
    if not args.no_progress:
        from tqdm import tqdm

        bar = tqdm(total=total, unit="ep", desc=f"{args.policy} on {suite.name}", file=sys.stderr,
                   dynamic_ncols=True)
    state = {"agents": 0, "success": 0}

    def progress(outcome, done, total):
        state["agents"] += len(outcome["rows"])
        state["success"] += sum(1 for r in outcome["rows"] if r["success"])
        if bar is None:
            return
        if not state.get("clock"):
            # The rate and ETA count from the first episode in: it carries the workers' start and kernel compile.
            state["clock"] = True
            bar.initial = done
            bar.start_t = bar._time()
        bar.n = done
        bar.set_postfix_str(f"success {100.0 * state['success'] / max(state['agents'], 1):.0f} %", refresh=False)
        bar.refresh()

    try:
        result = runner.evaluate(args.policy, suite, out=out, workers=workers, backend=args.backend, salt=salt,
                                 resume=args.resume, records_dir=args.records, progress=progress,
                                 policy_options=options, episode_timeout_s=args.episode_timeout,
                                 notice=lambda text: print(f"note: {text}", file=sys.stderr))
    except KeyboardInterrupt:
        if bar is not None:
            bar.close()
        if checkpoint is None:
            print("interrupted: nothing kept (a held-out run keeps its episodes only with --records DIR outside "
                  "the source checkout)", file=sys.stderr)
        else:
            print(f"interrupted: the episodes done are kept in {checkpoint}; rerun with --resume to continue",
                  file=sys.stderr)
        return 130
    except EpisodeFailure as exc:
        if bar is not None:
            bar.close()
        _error(str(exc))
        if checkpoint is not None and checkpoint.exists():
            print(f"the episodes finished are kept in {checkpoint}; fix the policy and rerun with --resume",
                  file=sys.stderr)
        return POLICY_FAILED
    except (SuiteError, PolicyError, runner.RunnerError) as exc:
        if bar is not None:
            bar.close()
        return _error(str(exc))
    if bar is not None:
        bar.close()
    agg = result.aggregate
    score = agg["score"]
    ci = score.get("ci95") or [float("nan"), float("nan")]
    print(f"{result.policy.name} v{result.policy.version} on {result.suite.name}: {result.episode_count} episodes, "
          f"{agg['counts']['rows']} agent ships" + (" (held out: aggregates only)" if result.is_heldout else ""))
    print(f"score {score['mean']:.1f} [{ci[0]:.1f}, {ci[1]:.1f}]  success {100 * agg['success_rate']:.0f} %  "
          f"collision {100 * agg['collision_rate']:.0f} %")
    for family, block in sorted(score.get("per_family", {}).items()):
        print(f"  {family:10s} {block['mean']:6.1f}  ({block['n']} episodes)")
    print(f"wrote {out} in {result.run.wall_time_s:.1f} s ({args.backend}, {result.run.workers} worker(s))")
    return 0
