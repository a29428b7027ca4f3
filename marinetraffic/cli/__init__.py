"""The ``marinetraffic`` command line: thin subcommands, each calling one library function.

Every module in this package that defines ``register(subparsers)`` adds its subcommand; ``register`` sets
``handler`` on its parser to a function ``(args) -> int`` (the exit code).
"""

from __future__ import annotations

import argparse
import importlib
import pkgutil
import sys


def build_parser() -> argparse.ArgumentParser:
    from .. import __version__

    from ._common import HELP_FORMAT, examples

    parser = argparse.ArgumentParser(
        prog="marinetraffic",
        description="Multi-agent maritime traffic benchmark: MMG ship dynamics, encounter scenarios, baselines.",
        formatter_class=HELP_FORMAT,
        epilog=examples("marinetraffic scenario list", "marinetraffic run head-on-v1 --policy sbmpc --json",
                        "marinetraffic evaluate --policy los-pid --suite public-v1 --out los-pid.public-v1.json",
                        "marinetraffic COMMAND --help"),
    )
    parser.add_argument("--version", action="version", version=f"marinetraffic {__version__}")
    subparsers = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for info in sorted(pkgutil.iter_modules(__path__), key=lambda m: m.name):
        if info.name.startswith("_"):
            continue
        module = importlib.import_module(f"{__name__}.{info.name}")
        register = getattr(module, "register", None)
        if register is not None:
            register(subparsers)
    return parser


def main(argv: list[str] | None = None) -> int:
    from ..extras import MissingExtra
    from ._common import fail

    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.handler(args) or 0)
    except MissingExtra as exc:  # an optional dependency is not installed: one line naming the extra
        return fail(getattr(args, "_prog", f"marinetraffic {args.command}"), str(exc))
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
