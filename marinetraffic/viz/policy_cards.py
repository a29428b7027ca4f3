"""Description pages of the leaderboard's entries: ``leaderboard/cards/<policy>-v<version>.html``, one per entry.

Every entry of the board links to a page that says what the policy is.  Its text comes from what marinetraffic
ships, read without importing or running any policy (the board never does): the model card of a shipped checkpoint
(``baselines/dqn/checkpoints/<name>.md``), else the docstrings of the registered factory and of its module, read
from the source with :mod:`ast`, for policies registered by marinetraffic itself.  A submitted policy has neither:
its page says so and shows what its result files record (spec, observation and action modes, privileged, suites).
The pages are self-contained like the board (the same strict Content-Security-Policy, inline CSS, no script) and
deterministic.  :func:`marinetraffic.evaluation.leaderboard.card_file_name` names them.
"""

from __future__ import annotations

import ast
import html
import importlib.util
import re
from dataclasses import dataclass
from importlib import metadata
from pathlib import Path

from ..evaluation.leaderboard import fingerprint
from .leaderboard_page import CSP, page_asset

__all__ = ["Description", "card_file_name", "describe", "markdown_html", "render_card"]

MODEL_CARD_PACKAGES = ("marinetraffic.baselines.dqn",)
"""Packages whose ``checkpoints/<policy name>.md`` is the model card of a shipped, trained policy."""
OWN_PACKAGE = "marinetraffic."
ENTRY_POINT_GROUP = "marinetraffic.policies"


@dataclass(frozen=True)
class Description:
    """What marinetraffic says about a policy: (heading, Markdown-ish text) sections and where they came from."""

    sections: tuple[tuple[str, str], ...]
    sources: tuple[str, ...]


def _package_dir(package: str) -> Path | None:
    try:
        spec = importlib.util.find_spec(package)
    except (ImportError, ValueError):
        return None
    if spec is None or not spec.submodule_search_locations:
        return None
    return Path(list(spec.submodule_search_locations)[0])


def _module_file(module: str) -> Path | None:
    try:
        spec = importlib.util.find_spec(module)
    except (ImportError, ValueError):
        return None
    return Path(spec.origin) if spec is not None and spec.origin and spec.origin.endswith(".py") else None


def _docstrings(target: str) -> list[tuple[str, str]]:
    """The factory's and its module's docstrings of a ``module:factory`` inside marinetraffic, from the source."""
    module, _, attr = target.partition(":")
    if not module.startswith(OWN_PACKAGE):
        return []
    path = _module_file(module)
    if path is None:
        return []
    tree = ast.parse(path.read_text(encoding="utf-8"))
    out = []
    for node in tree.body:
        if isinstance(node, (ast.FunctionDef, ast.ClassDef)) and node.name == attr.split(".")[0]:
            doc = ast.get_docstring(node)
            if doc:
                out.append((f"{attr}", doc))
    doc = ast.get_docstring(tree)
    if doc and module != "marinetraffic.policies":  # that module's docstring is about the registry, not a policy
        out.append((module, doc))
    return out


def describe(policy: str, spec: str) -> Description:
    """The description marinetraffic ships for a policy (by its name, or the spec it was evaluated with)."""
    sections, sources = [], []
    registered = {ep.name: ep.value for ep in metadata.entry_points(group=ENTRY_POINT_GROUP)}
    # a submitted name is not a path: "../../x" would publish any .md file of the building machine
    plain_name = re.fullmatch(r"[A-Za-z0-9][A-Za-z0-9_+-]*(?:\.[A-Za-z0-9_+-]+)*", policy) is not None
    for package in MODEL_CARD_PACKAGES if plain_name else ():
        folder = _package_dir(package)
        card = folder / "checkpoints" / f"{policy}.md" if folder is not None else None
        if card is not None and card.is_file():
            sections.append(("Model card", card.read_text(encoding="utf-8")))
            sources.append(f"{package.replace('.', '/')}/checkpoints/{policy}.md")
    target = registered.get(policy) or registered.get(spec) or (spec if ":" in spec else None)
    if target is not None:
        for heading, doc in _docstrings(target):
            sections.append((heading, doc))
            sources.append(target)
    return Description(tuple(sections), tuple(dict.fromkeys(sources)))


# ---- a small Markdown reader (model cards and docstrings) -----------------------------------------------------------

def _inline(text: str) -> str:
    text = html.escape(text, quote=True)
    text = re.sub(r":[a-z]+:`~?\.?([^`]+)`", r"<code>\1</code>", text)  # Sphinx roles
    text = re.sub(r"``([^`]+)``", r"<code>\1</code>", text)
    text = re.sub(r"`([^`]+)`", r"<code>\1</code>", text)
    text = re.sub(r"\*\*([^*]+)\*\*", r"<strong>\1</strong>", text)
    # links keep their text and show their target as text: the page fetches nothing and leads nowhere unexpected
    return re.sub(r"\[([^\]]+)\]\(([^)]+)\)", r"\1 (\2)", text)


def markdown_html(text: str) -> str:
    """Headings, bullet lists, pipe tables, ``>>>`` examples and paragraphs; images become a note naming the file.
    Everything is escaped."""
    out: list[str] = []
    para: list[str] = []
    items: list[str] = []
    table: list[list[str]] = []
    code: list[str] = []

    def flush():
        if para:
            out.append(f"<p>{_inline(' '.join(para))}</p>")
            para.clear()
        if items:
            out.append("<ul>" + "".join(f"<li>{_inline(i)}</li>" for i in items) + "</ul>")
            items.clear()
        if table:
            rows = [r for r in table if not all(re.fullmatch(r":?-+:?", c.strip()) for c in r)]
            head, body = rows[0], rows[1:]
            out.append("<table><thead><tr>" + "".join(f"<th>{_inline(c.strip())}</th>" for c in head)
                       + "</tr></thead><tbody>" + "".join(
                           "<tr>" + "".join(f"<td>{_inline(c.strip())}</td>" for c in r) + "</tr>" for r in body)
                       + "</tbody></table>")
            table.clear()
        if code:
            out.append("<pre>" + html.escape("\n".join(code)) + "</pre>")
            code.clear()

    for raw in text.splitlines():
        line = raw.rstrip()
        stripped = line.strip()
        if stripped.startswith(">>>"):
            if not code:
                flush()
            code.append(stripped)
            continue
        if code:
            flush()
        if not stripped:
            flush()
        elif m := re.fullmatch(r"(#{1,4})\s+(.*)", stripped):
            flush()
            level = min(len(m.group(1)) + 1, 4)  # the page's own title is the h1
            out.append(f"<h{level}>{_inline(m.group(2))}</h{level}>")
        elif m := re.fullmatch(r"!\[([^\]]*)\]\(([^)]+)\)", stripped):
            flush()
            out.append(f"<p class=\"note\">({_inline(m.group(1))}: <code>{html.escape(m.group(2))}</code> in the "
                       "model card's folder)</p>")
        elif stripped.startswith("|"):
            if para or items:
                flush()
            table.append(stripped.strip("|").split("|"))
        elif stripped.startswith(("- ", "* ")):
            if para or table:
                flush()
            items.append(stripped[2:])
        elif items and raw.startswith("  "):
            items[-1] += " " + stripped  # a wrapped bullet
        else:
            if items or table:
                flush()
            para.append(stripped)
    flush()
    return "".join(out)


# ---- the page -------------------------------------------------------------------------------------------------------

def _e(text) -> str:
    return html.escape(str(text), quote=True)


def render_card(policy: str, version: str, results: list, description: Description) -> str:
    """The description page of one entry.  ``results``: its result files (``ResultFile``), in the board's order."""
    facts = []
    first = results[0] if results else None
    if first is not None:
        p = first.policy
        sensed = "".join(f", <code>{_e(k)}={_e(v)}</code>" for k, v in (p.observation_options or {}).items())
        facts = [("Evaluated as", f"<code>{_e(p.spec)}</code>"),
                 ("Observation", f"<code>{_e(p.observation)}</code>{sensed}"),
                 ("Action", f"<code>{_e(p.action)}</code>"),
                 ("Privileged", "yes: reads ground truth beyond its observation" if p.privileged else "no")]
    for r in results:
        score = r.aggregate.get("score", {}).get("mean") if isinstance(r.aggregate.get("score"), dict) else None
        text = f"{score:.1f}" if isinstance(score, (int, float)) else "–"
        facts.append((f"Suite <code>{_e(r.suite.name)}</code>",
                      f"mean score {_e(text)} (score version {_e(r.score_version)}, marinetraffic "
                      f"{_e(r.package_version)}" + (f", commit <code>{_e(r.git_commit[:10])}</code>"
                                                     if r.git_commit else "")
                      + (f", behaviour fingerprint <code>{_e(fingerprint(r)[:16])}</code>" if fingerprint(r) else "")
                      + ")"))
    body = ["<h1>" + _e(policy) + f" <small>v{_e(version)}</small></h1>",
            '<p><a href="../index.html">Back to the leaderboard</a></p>',
            '<table class="facts"><tbody>' + "".join(f"<tr><th>{k}</th><td>{v}</td></tr>" for k, v in facts)
            + "</tbody></table>"]
    if description.sections:
        for heading, text in description.sections:
            # a model card brings its own title
            title = "" if text.lstrip().startswith("#") else f"<h2>{_e(heading)}</h2>"
            body.append(f"<section>{title}{markdown_html(text)}</section>")
        body.append("<p class=\"note\">From " + ", ".join(f"<code>{_e(s)}</code>" for s in description.sources)
                    + " of marinetraffic.</p>")
    else:
        body.append("<section><h2>Description</h2><p>marinetraffic ships no description of this policy: it was "
                    "submitted with its result file. Its submitter's link, if any, is in the pull request that "
                    "added the result.</p></section>")
    return "".join([
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">",
        f'<meta http-equiv="Content-Security-Policy" content="{CSP}">',
        '<meta name="viewport" content="width=device-width, initial-scale=1">',
        f"<title>{_e(policy)} v{_e(version)}: marinetraffic leaderboard</title><style>", page_asset("leaderboard.css"),
        "</style></head><body class=\"card-page\">", *body, "</body></html>\n"])
