"""Names a user types (policies, vessels, families, configs, scenario ids, suites, trainers): one way to say that a
name is unknown, with the closest known names ("did you mean") and, when the list is short, all of them.

>>> unknown_name("policy", "sbmcp", ["los-pid", "sbmpc", "random"])
"unknown policy 'sbmcp'; did you mean 'sbmpc'? (known: los-pid, random, sbmpc)"
"""

from __future__ import annotations

import difflib
from typing import Iterable

LIST_AT_MOST = 12
"""Known names are listed in the message when there are at most this many (else only the suggestions)."""


def suggestions(name: str, known: Iterable[str], n: int = 3) -> list[str]:
    """The known names closest to ``name`` (difflib's ratio, also ignoring case), best first."""
    known = sorted(set(known))
    by_lower = {k.lower(): k for k in known}
    close = difflib.get_close_matches(name.lower(), list(by_lower), n=n, cutoff=0.6)
    return [by_lower[c] for c in close]


def did_you_mean(name: str, known: Iterable[str], n: int = 3) -> str:
    """``"did you mean 'a'?"`` or ``"did you mean 'a', 'b'?"``; empty when nothing is close."""
    close = suggestions(name, known, n)
    return f"did you mean {', '.join(repr(c) for c in close)}?" if close else ""


def unknown_name(kind: str, name: str, known: Iterable[str], *, hint: str = "") -> str:
    """The message for an unknown ``kind`` called ``name``.  ``hint`` (for example "`marinetraffic scenario list`
    shows them") replaces the full list when there are too many names to print."""
    known = sorted(set(known))
    parts = [f"unknown {kind} {name!r}"]
    mean = did_you_mean(name, known)
    if mean:
        parts.append(mean)
    message = "; ".join(parts)
    if known and len(known) <= LIST_AT_MOST:
        message += f" (known: {', '.join(known)})"
    elif hint:
        message += f" ({hint})"
    elif not known:
        message += " (none are known)"
    return message
