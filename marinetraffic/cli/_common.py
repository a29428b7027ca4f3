"""What every subcommand shares: the usage-error line, output-extension checks and help examples.

Usage errors (bad input the user can fix) print ``marinetraffic <cmd>: error: <message>`` on stderr and exit 2,
the way argparse reports its own; :func:`examples` builds the "examples:" epilog of a subcommand's ``--help``.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

USAGE_EXIT = 2


def fail(prog: str, message: str) -> int:
    """Print a usage error for ``prog`` (``"marinetraffic run"``) and return its exit code, 2."""
    print(f"{prog}: error: {message}", file=sys.stderr)
    return USAGE_EXIT


def out_suffix_problem(option: str, path: str | Path, suffixes: tuple[str, ...], *,
                       folder_must_exist: bool = True) -> str | None:
    """Why ``path`` cannot be the file of ``option`` (a wrong extension, a missing folder), or None."""
    path = Path(path)
    if path.suffix.lower() not in suffixes:
        return f"{option} must end in {suffixes[0]}, got {path.name!r}" if len(suffixes) == 1 else \
            f"{option} must end in one of {', '.join(suffixes)}, got {path.name!r}"
    if folder_must_exist and not path.parent.exists():
        return f"the folder of {option} does not exist: {path.parent}"
    return None


def examples(*lines: str) -> str:
    """An ``epilog`` for a parser built with ``formatter_class=HELP_FORMAT``: each line an example command."""
    return "examples:\n" + "\n".join(f"  {line}" for line in lines)


HELP_FORMAT = argparse.RawDescriptionHelpFormatter
"""Keeps the example lines of :func:`examples` as written."""


def parse_policy_options(items: list[str] | None) -> dict:
    """``--policy-option KEY=VALUE`` items -> a dict; values are YAML scalars (``20`` int, ``1.5`` float, ``true``
    bool, ``null`` None, anything else a string).  Raises ValueError with the item at fault."""
    import yaml

    options: dict = {}
    for item in items or ():
        key, sep, text = item.partition("=")
        key = key.strip()
        if not sep or not key.isidentifier():
            raise ValueError(f"--policy-option expects KEY=VALUE with KEY a Python name, got {item!r}")
        if key in options:
            raise ValueError(f"--policy-option {key} given twice")
        try:
            value = yaml.safe_load(text) if text.strip() else ""
        except yaml.YAMLError:
            raise ValueError(f"--policy-option {key}: cannot read {text!r} as a YAML scalar") from None
        if isinstance(value, (list, dict)) or (value is not None and not isinstance(value, (str, int, float, bool))):
            raise ValueError(f"--policy-option {key}: expected a scalar (number, true/false, text), got {text!r}")
        options[key] = value
    return options


def add_policy_option(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--policy-option", action="append", default=[], metavar="KEY=VALUE",
                        help="a keyword option for the policy factory, repeatable; VALUE is read as a YAML scalar "
                             "(e.g. --policy-option rudder_deg=10, --policy-option safety_distance_L=3)")
