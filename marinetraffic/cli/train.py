"""``marinetraffic train TRAINER [options]``: run a registered trainer.

    marinetraffic train dqn --config static|dynamic [--episodes N] [--seed S] [--out DIR] [--resume]
    marinetraffic train --list

Trainers are found by name through the ``marinetraffic.trainers`` entry-point group (the seed paper's DQN is
``dqn = "marinetraffic.baselines.dqn.train:cli_main"``), so the CLI never imports a trainer directly
and the trainer's heavy dependencies (torch) load only when it runs.  A trainer is a function ``main(argv) -> int``
that parses its own options, so ``marinetraffic train dqn --help`` shows the trainer's help.  Every trainer writes
its training curve to ``OUT/training.png`` and takes ``--tensorboard [DIR]`` (:mod:`marinetraffic.trainlog`).
"""

from __future__ import annotations

import argparse
import sys
from importlib import metadata

ENTRY_POINT_GROUP = "marinetraffic.trainers"


def available() -> dict[str, metadata.EntryPoint]:
    return {ep.name: ep for ep in metadata.entry_points(group=ENTRY_POINT_GROUP)}


def register(subparsers) -> None:
    from ._common import HELP_FORMAT, examples

    parser = subparsers.add_parser(
        "train", help="train a learned baseline (e.g. the paper's DQN)",
        description="Train a registered learner; `marinetraffic train NAME --help` shows its options (for dqn: "
                    "which --config trained which shipped policy).", formatter_class=HELP_FORMAT,
        epilog=examples("marinetraffic train --list", "marinetraffic train dqn --help",
                        "marinetraffic train dqn --config static-improved --seed 0 --out runs/dqn-static"))
    parser.add_argument("trainer", nargs="?", metavar="TRAINER", help="registered trainer name (e.g. dqn)")
    parser.add_argument("options", nargs=argparse.REMAINDER, help="options passed on to the trainer")
    parser.add_argument("--list", action="store_true", help="list the registered trainers")
    parser.set_defaults(handler=_run, _parser=parser, _prog="marinetraffic train")


def _run(args) -> int:
    trainers = available()
    if args.list or args.trainer is None:
        if not trainers:
            print(f"no trainers registered (entry-point group {ENTRY_POINT_GROUP!r}); is the project installed "
                  "with `pip install -e .`?", file=sys.stderr if args.trainer is None and not args.list else None)
            return 0 if args.list else 2
        for name, ep in sorted(trainers.items()):
            print(f"{name}\t{ep.value}")
        return 0 if args.list else 2
    from ..extras import MissingExtra
    from ..names import unknown_name
    from ._common import fail

    ep = trainers.get(args.trainer)
    if ep is None:
        return fail("marinetraffic train", unknown_name("trainer", args.trainer, trainers))
    try:
        main = ep.load()
    except MissingExtra as exc:
        return fail("marinetraffic train", f"trainer {args.trainer!r}: {exc}")
    except ImportError as exc:
        return fail("marinetraffic train", f"trainer {args.trainer!r} ({ep.value}) cannot be imported: {exc}")
    return int(main(list(args.options)) or 0)
