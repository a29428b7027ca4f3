"""The leaderboard: ``leaderboard/README.md``, ``leaderboard/index.html`` and a description page per entry
(``leaderboard/cards/``), generated from result files.

:func:`build` reads the validated result JSON files of ``leaderboard/results/`` (:mod:`.results`) and nothing
else: it never imports or runs a submitted policy.  Entries are the policies (name and version); each has a public
column (the newest public suite with results) and a held-out column (the newest held-out suite, filled in by the
maintainers); they are ranked by the public mean score.  Every column is read from a result's aggregate
(:func:`.metrics.aggregate`, the keys of score version 2), so that held-out results, which publish aggregates only,
show as much as public ones: the mean episode score with its 95 % bootstrap interval, per-family scores, success
rate, the achieved minimum hull clearance (median and 5th percentile, in own ship lengths), near-miss, collision and
grounding rates, COLREG compliance overall, per situation and among safe encounters, and the undecided rate.  A key
an older aggregate lacks is shown as a dash, never replaced by another quantity.  From a public result's rows come
the paired difference to LOS-PID on the same (scenario, seed) pairs (:func:`.metrics.paired_difference`) and the
per-scenario table (:func:`per_scenario`), as CARLA's leaderboard publishes infractions beside its driving score
(``reference/scoring.md``).

The page is one self-contained file drawn by :mod:`marinetraffic.viz.leaderboard_page`: inline CSS, a little inline
JavaScript to sort the table and replay episodes (template files in ``marinetraffic/viz/page/``), an SVG bar chart
of per-family scores and SVG trajectory thumbnails from the result files; a Content-Security-Policy forbids loading
anything from elsewhere.  The description pages (:mod:`marinetraffic.viz.policy_cards`, named by
:func:`card_file_name`) sit beside it under the same policy.  Every text taken from a result is escaped.  The output
is deterministic: the same results give byte-identical files (no clock, sorted inputs, fixed number formatting).
:func:`fmt`, :func:`fmt_percent`, :func:`fmt_interval` and :func:`shown_families` format numbers for the README and
the page alike.

:func:`check` lists the problems that make a result unfit for the board: it does not validate (a format 1 file:
re-evaluate), its suite or a scenario changed since it was computed (content hashes), a scenario's family is not
the library's, it was scored with another score or metrics version, its behaviour fingerprint is not the one the
running code computes (the simulation changed since: :func:`.golden.behaviour_fingerprint`, recomputed once per
check), its aggregate does not follow from its rows, or its file name is not ``<policy>.<suite>.json``; and what
:mod:`.audit` finds: a public result's rows and thumbnails that its episodes, replayed from its compact records
(:mod:`.compact`), do not reproduce, records the package's policy does not reproduce when a sample is played again,
a package policy's flags that are not its own, a name taken from one of the package's policies or spelled two
ways, and a commit the board's git checkout does not have in its history.  A held-out result carries no rows: it is checked by
schema, versions, suite hash, scenario hashes, fingerprint and the episode count its aggregate reports.  An adhoc
result (:mod:`.adhoc`: an author's own suite or ``evaluate --scenario``) is checked as a public one, except that its
suite is nobody's library suite and its scenario files are compared by hash where they can be reached; the board
(:func:`on_board`) never shows it.
"""

from __future__ import annotations

import hashlib
import json
import math
import re
from dataclasses import dataclass
from pathlib import Path

from .results import ResultError, ResultFile, load_result

BASELINE_POLICY = "los-pid"
FAMILY_ORDER = ("paper", "colregs", "imazu", "multi", "training")


def leaderboard_folder() -> Path:
    """``leaderboard/`` of the source checkout (results, suites and the generated files live there)."""
    return Path(__file__).resolve().parents[2] / "leaderboard"


def result_file_name(policy_name: str, suite_name: str) -> str:
    return f"{policy_name}.{suite_name}.json"


def _slug(text: str) -> str:
    slug = re.sub(r"[^a-z0-9]+", "-", text.lower()).strip("-")[:40] or "policy"
    if slug != text:  # a lossy name gets a digest, so that two names never share a page
        slug += "-" + hashlib.sha256(text.encode("utf-8")).hexdigest()[:8]
    return slug


def card_file_name(policy: str, version: str) -> str:
    """An entry's description page, relative to the board's folder: ``cards/<policy>-v<version>.html`` (safe as a
    file name whatever the policy calls itself; :mod:`marinetraffic.viz.policy_cards` draws it)."""
    return f"cards/{_slug(policy)}-v{_slug(version)}.html"


# ---- reading the aggregate (the contract with .metrics.aggregate) -------------------------------------------------

def _num(value) -> float | None:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return None
    return float(value) if math.isfinite(value) else None


def _interval(block) -> tuple[float | None, float | None, float | None]:
    """(mean, low, high) from ``{"mean": m, "ci95": [lo, hi]}`` (or a bare number)."""
    if isinstance(block, dict):
        ci = block.get("ci95") or [None, None]
        return _num(block.get("mean")), _num(ci[0]), _num(ci[1])
    return _num(block), None, None


def _get(mapping, *path):
    for key in path:
        if not isinstance(mapping, dict):
            return None
        mapping = mapping.get(key)
    return mapping


SITUATIONS = ("head-on", "crossing-give-way", "crossing-stand-on", "overtaking", "being-overtaken")
"""The COLREG situations with a compliance column, in the board's order (the shared names of INTERFACES.md)."""
SITUATION_ABBREVIATIONS = {"head-on": "HO", "crossing-give-way": "CR-GW", "crossing-stand-on": "CR-SO",
                           "overtaking": "OT", "being-overtaken": "BO"}


@dataclass(frozen=True)
class Column:
    """What the board shows of one result: read from its aggregate only (held-out results carry nothing else).
    A value the aggregate does not have (an older score version) is None and shown as a dash."""

    suite: str
    score: tuple
    families: dict
    success: float | None
    clearance_median_L: float | None
    clearance_p05_L: float | None
    near_miss: float | None
    collision: float | None
    grounding: float | None
    compliance: float | None
    by_situation: dict
    safe_compliance: float | None
    undecided: float | None
    episodes: int | None
    delta: tuple | None
    fingerprint: str | None


def _rows(result: ResultFile) -> list[dict]:
    """The per-episode rows of a result, or none (held-out results publish aggregates only)."""
    return result.row_dicts() if getattr(result, "rows", None) else []


def fingerprint(result: ResultFile) -> str | None:
    """The behaviour fingerprint a result records (results format 2), or None."""
    value = getattr(result, "behaviour_fingerprint", None)
    return value if isinstance(value, str) and value else None


def _column(result: ResultFile, baseline: ResultFile | None) -> Column:
    from . import metrics

    agg = result.aggregate
    families = {}
    for name, block in sorted((_get(agg, "score", "per_family") or {}).items()):
        families[name] = _interval(block)
    delta = None
    rows, base_rows = _rows(result), (_rows(baseline) if baseline is not None else [])
    if rows and base_rows:
        diff = metrics.paired_difference(rows, base_rows, n_boot=2000, seed=0)
        delta = _interval(diff) if diff.get("matched") else None
    by_situation = {s: _num(_get(agg, "colreg", "by_situation", s, "compliance_rate")) for s in SITUATIONS}
    episodes = _get(agg, "counts", "episodes")
    return Column(
        suite=result.suite.name, score=_interval(_get(agg, "score")), families=families,
        success=_num(_get(agg, "success_rate")),
        clearance_median_L=_num(_get(agg, "clearance", "median_L")),
        clearance_p05_L=_num(_get(agg, "clearance", "p05_L")),
        near_miss=_num(_get(agg, "near_miss_rate")), collision=_num(_get(agg, "collision_rate")),
        grounding=_num(_get(agg, "grounding_rate")), compliance=_num(_get(agg, "colreg", "compliance_rate")),
        by_situation=by_situation, safe_compliance=_num(_get(agg, "colreg", "safe_compliance_rate")),
        undecided=_num(_get(agg, "colreg", "undecided_rate")),
        episodes=int(episodes) if _num(episodes) is not None else None, delta=delta,
        fingerprint=fingerprint(result))


@dataclass(frozen=True)
class ScenarioLine:
    """One scenario of a public result, over its seeds and agent ships: the per-scenario table of an entry."""

    scenario_id: str
    family: str
    agents: int
    score: float
    ends: tuple[tuple[str, int], ...]  # (end, how many agent ships), most frequent first
    min_clearance_L: float | None      # the smallest achieved hull clearance (score v2 rows), in own ship lengths
    encounters: int
    compliance: float | None           # compliant / judged encounters


def per_scenario(result: ResultFile | None) -> list[ScenarioLine]:
    """The rows of a result summed up per scenario (sorted by scenario id); nothing for a result without rows."""
    if result is None:
        return []
    groups: dict[str, list[dict]] = {}
    for row in _rows(result):
        groups.setdefault(row["scenario_id"], []).append(row)
    lines = []
    for scenario_id, rows in sorted(groups.items()):
        ends: dict[str, int] = {}
        for r in rows:
            ends[str(r["end"])] = ends.get(str(r["end"]), 0) + 1
        clearances = [c for r in rows if (c := _num(r.get("min_clearance_L"))) is not None]
        verdicts = [e.get("verdict") for r in rows for e in (r.get("colreg") or []) if isinstance(e, dict)]
        judged = [v for v in verdicts if v in ("compliant", "violation")]
        by_seed: dict[int, list[float]] = {}
        for r in rows:
            by_seed.setdefault(int(r["seed"]), []).append(float(r["score"]))
        # as metrics.episode_scores: an episode's score is the mean of its agents', a scenario's that of its episodes
        score = sum(sum(v) / len(v) for v in by_seed.values()) / len(by_seed)
        lines.append(ScenarioLine(
            scenario_id=scenario_id, family=str(rows[0]["family"]), agents=len(rows), score=score,
            ends=tuple(sorted(ends.items(), key=lambda kv: (-kv[1], kv[0]))),
            min_clearance_L=min(clearances) if clearances else None, encounters=len(verdicts),
            compliance=judged.count("compliant") / len(judged) if judged else None))
    return lines


# ---- collecting ---------------------------------------------------------------------------------------------------

@dataclass(frozen=True)
class Entry:
    policy: str
    version: str
    privileged: bool
    public: Column | None
    heldout: Column | None
    public_result: ResultFile | None
    sources: tuple[str, ...]
    heldout_result: ResultFile | None = None


def load_results(results_dir: Path) -> tuple[list[tuple[Path, ResultFile]], list[str]]:
    """Every ``*.json`` of the folder, validated; and the problems of those that are refused."""
    loaded, problems = [], []
    for path in sorted(Path(results_dir).glob("*.json")):
        try:
            loaded.append((path, load_result(path)))
        except ResultError as exc:
            problems.append(str(exc))
    return loaded, problems


def on_board(loaded: list[tuple[Path, ResultFile]]) -> list[tuple[Path, ResultFile]]:
    """The results the board shows: every one but the adhoc results (a scenario author's own suite or scenario,
    which ``check`` validates and the board never publishes)."""
    return [(path, r) for path, r in loaded if r.suite.split != "adhoc"]


def _newest(results: list[ResultFile], split: str) -> str | None:
    names = sorted({r.suite.name for r in results if r.suite.split == split},
                   key=lambda n: (n.rsplit("-v", 1)[0], int(n.rsplit("-v", 1)[1])))
    if not names:
        return None
    # the newest version of the most used suite family (public-v2 over public-v1)
    return max(names, key=lambda n: (sum(r.suite.name.rsplit("-v", 1)[0] == n.rsplit("-v", 1)[0]
                                         for r in results), int(n.rsplit("-v", 1)[1]), n))


def entries(loaded: list[tuple[Path, ResultFile]]) -> tuple[list[Entry], dict[str, str | None]]:
    results = [r for _, r in loaded]
    suites = {"public": _newest(results, "public"), "heldout": _newest(results, "heldout")}
    by_policy: dict[tuple[str, str], dict] = {}
    for path, result in loaded:
        key = (result.policy.name, result.policy.version)
        slot = by_policy.setdefault(key, {"privileged": False, "sources": []})
        slot["privileged"] = slot["privileged"] or result.policy.privileged
        slot["sources"].append(path.name)
        for split, suite in suites.items():
            if result.suite.name == suite:
                slot[split] = result
    baselines = {split: next((r for (name, _), slot in sorted(by_policy.items())
                              if name == BASELINE_POLICY and (r := slot.get(split)) is not None), None)
                 for split in suites}
    made = []
    for (name, version), slot in sorted(by_policy.items()):
        columns = {}
        for split in suites:
            result = slot.get(split)
            base = baselines[split]
            # the paired difference to LOS-PID is a public column (held-out results carry no rows to pair)
            paired = base if split == "public" and base is not None and base is not result else None
            columns[split] = _column(result, paired) if result is not None else None
        made.append(Entry(name, version, slot["privileged"], columns["public"], columns["heldout"],
                          slot.get("public"), tuple(sorted(slot["sources"])), slot.get("heldout")))

    def rank_key(e: Entry):
        pub = e.public.score[0] if e.public is not None and e.public.score[0] is not None else -1.0
        held = e.heldout.score[0] if e.heldout is not None and e.heldout.score[0] is not None else -1.0
        return (-pub, -held, e.policy, e.version)

    return sorted(made, key=rank_key), suites


# ---- formatting ---------------------------------------------------------------------------------------------------

def fmt(value, digits: int = 1, suffix: str = "") -> str:
    """A number with ``digits`` decimals (and a suffix), or a dash for a missing value (README and page alike)."""
    return "–" if value is None else f"{value:.{digits}f}{suffix}"


def fmt_percent(value) -> str:
    """A share as a whole percentage, or a dash."""
    return "–" if value is None else f"{100.0 * value:.0f} %"


def fmt_interval(triple, digits: int = 1, signed: bool = False) -> str:
    """``mean [lo, hi]`` from (mean, lo, hi), the interval left out when unknown; a dash without a mean."""
    if triple is None or triple[0] is None:
        return "–"
    mean, lo, hi = triple
    fmt = f"{{:+.{digits}f}}" if signed else f"{{:.{digits}f}}"
    text = fmt.format(mean)
    if lo is not None and hi is not None:
        text += f" [{fmt.format(lo)}, {fmt.format(hi)}]"
    return text


def _one_line(text) -> str:
    """``text`` on one line of printable characters (newlines and tabs become spaces, control characters go)."""
    return "".join(c if c.isprintable() else " " if c.isspace() else "" for c in str(text))


_MD_ESCAPES = {c: "\\" + c for c in "\\`*_[]|~$&!#:@"}
_MD_ESCAPES.update({"<": "&lt;", ">": "&gt;"})
_AUTOLINKS = re.compile(r"(?i)(://|www\.)")


def _md(text) -> str:
    """A text from a result as plain Markdown text in a table cell: every character that could open a link, an
    image, HTML, emphasis, a code span, math or a new cell is escaped (``[x](mailto:...)`` and ``![](https:...)``
    show as typed), and the URL and ``www.`` shapes that GitHub links by themselves are broken by escapes."""
    text = "".join(_MD_ESCAPES.get(c, c) for c in _one_line(text))
    return _AUTOLINKS.sub(lambda m: m.group(0).replace("/", "\\/").replace(".", "\\."), text)


def _code(text) -> str:
    """A text from a result as a Markdown code span in a table cell: shown literally (no link, HTML or autolink
    is read inside one); the fence is longer than any run of backticks in the text, and ``|`` is escaped, which a
    GitHub table needs even inside code."""
    text = _one_line(text).replace("|", "\\|")
    fence = "`" * (max((len(run) for run in re.findall(r"`+", text)), default=0) + 1)
    pad = " " if text.startswith("`") or text.endswith("`") or not text.strip() else ""
    return f"{fence}{pad}{text}{pad}{fence}"


def shown_families(entries_: list[Entry]) -> list[str]:
    """The scenario families with public results, in the board's order (:data:`FAMILY_ORDER`, then the others)."""
    found = {f for e in entries_ if e.public is not None for f in e.public.families}
    return [f for f in FAMILY_ORDER if f in found] + sorted(found - set(FAMILY_ORDER))


# ---- README -------------------------------------------------------------------------------------------------------

README_TEMPLATE = """\
# marinetraffic leaderboard

<!-- Generated by `marinetraffic leaderboard build` from leaderboard/results/*.json; do not edit by hand. -->

Policies for autonomous ship navigation scored on fixed suites of scenarios and seeds. One score per agent ship and
episode (score version {score_version}, 0-100: 0 on any collision or grounding; otherwise a safety factor (credit for
the achieved hull clearance, graded through the passing bands of Rule 8(d), times penalties for near misses and for
COLREG violations weighted by their severity) times an outcome term in which a success always outranks a failure
(path and time efficiency, tracking and rudder use, measured outside encounters; a failure also by the share of its
route completed); see docs/scoring.md); a scenario's score is the mean over its agent ships; the table shows the mean
over the suite's episodes with a 95 % bootstrap interval. **Public** is `{public}` (anyone can evaluate it);
**held-out** is `{heldout}`, whose seeds come from a salt only the maintainers hold (they fill in that column).
Δ LOS-PID is the paired difference in mean score to LOS-PID on the same (scenario, seed) pairs.
Each policy links to its description. The [page](index.html) has a sortable table, per-family bar charts,
trajectories, per-scenario results and an episode replay.

{table}

{legend}

{families}

## Suites

{suites}

## Entries

{sources}

## Submit your policy

1. **Implement the Policy protocol** (`marinetraffic/policies.py`): an object with `name`, `version`,
   `observation` and `action` (the env modes it needs), `privileged` (True if it reads `infos[agent]["nav"]`,
   ground truth beyond its observation), `reset(seed)` and `act(observations, infos) -> actions`, built by a
   factory function. Register it as an entry point in the `marinetraffic.policies` group, or pass
   `module:factory`. The same seed must give the same episode: draw randomness from a `numpy.random.Generator`
   seeded in `reset`.
2. **Evaluate** it on the public suite:

   ```
   marinetraffic evaluate --policy my_package.my_module:make_policy --suite {public} \\
       --workers 2 --out leaderboard/results/<policy-name>.{public}.json
   marinetraffic leaderboard check
   ```

   The result file records the package version and commit, the score version, the suite and scenario hashes, the
   seeds, every episode's metrics and a few trajectories. Beside it, `<policy-name>.{public}.compact` holds the
   compact records (every step's rudder commands and a trajectory digest, a few tens of KB), from which `check`
   replays every episode through the simulator and recomputes every row: commit it with the JSON file. Episode
   records (`.npz`, for audits) go next to it in `<name>.records/`; do not commit them.
3. **Open a pull request** that adds the JSON and `.compact` files (and, if you like, a link to your code). A
   maintainer runs `marinetraffic leaderboard check`, evaluates the held-out suite with the secret salt, and
   rebuilds this page with `marinetraffic leaderboard build` (which runs `check` first). Results on a changed
   scenario or suite (another content hash) or an older score version are refused by `check` and must be
   recomputed; so is a row that its replay does not reproduce. Your policy's `privileged` flag is shown as you
   declare it: `check` verifies the flags of the package's own policies only, and never runs submitted code.

## Reproduce

```
{reproduce}
```
"""


TABLE_COLUMNS = ("#", "Policy", "Public score", "Held-out score", "Δ LOS-PID", "Success", "Clearance median (L)",
                 "Clearance p5 (L)", "Near miss", "Collision", "Grounding", "COLREG",
                 *(SITUATION_ABBREVIATIONS[s] for s in SITUATIONS), "Safe COLREG", "Undecided")
"""The board's columns, README and page alike (the page shortens a few headings)."""


def metric_cells(c: Column | None) -> list[str]:
    """The formatted public metrics of a column, from Success to Undecided (a dash each without a result)."""
    if c is None:
        return ["–"] * (len(TABLE_COLUMNS) - 5)
    return [fmt_percent(c.success), fmt(c.clearance_median_L, 2), fmt(c.clearance_p05_L, 2),
            fmt_percent(c.near_miss), fmt_percent(c.collision), fmt_percent(c.grounding), fmt_percent(c.compliance),
            *(fmt_percent(c.by_situation.get(s)) for s in SITUATIONS), fmt_percent(c.safe_compliance),
            fmt_percent(c.undecided)]


def _table_md(entries_: list[Entry]) -> str:
    head = list(TABLE_COLUMNS)
    lines = ["| " + " | ".join(head) + " |", "|" + "|".join("---:" if i != 1 else ":---" for i in range(len(head)))
             + "|"]
    for rank, e in enumerate(entries_, 1):
        p = e.public
        name = f"[{_md(e.policy)}]({card_file_name(e.policy, e.version)}) v{_md(e.version)}" + \
            (" (privileged)" if e.privileged else "")
        cells = [str(rank), name, fmt_interval(p.score) if p is not None else "–",
                 fmt_interval(e.heldout.score) if e.heldout is not None else "–",
                 fmt_interval(p.delta, signed=True) if p is not None and p.delta is not None else "–",
                 *metric_cells(p)]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def summary_md(results_dir: str | Path) -> str:
    """The short table the project README shows (policy, public and held-out score, success, collision, median
    clearance, COLREG compliance), from the same results and formatting as the board."""
    loaded, problems = load_results(Path(results_dir))
    if problems:
        raise LeaderboardError("\n".join(problems))
    loaded = on_board(loaded)
    made, suites = entries(loaded)
    lines = [f"| policy | public score ({suites.get('public')}) | held-out score ({suites.get('heldout')}) | success "
             "| collision | median clearance (L) | COLREG compliant |", "|---|---|---|---|---|---|---|"]
    for e in made:
        p = e.public
        lines.append(f"| {_code(e.policy)} | {fmt_interval(p.score) if p else '–'} | "
                     f"{fmt(e.heldout.score[0]) if e.heldout else '–'} | {fmt_percent(p.success if p else None)} | "
                     f"{fmt_percent(p.collision if p else None)} | {fmt(p.clearance_median_L if p else None, 2)} | "
                     f"{fmt_percent(p.compliance if p else None)} |")
    return "\n".join(lines)


def _families_md(entries_: list[Entry], families: list[str]) -> str:
    if not families:
        return ""
    lines = ["| Policy | " + " | ".join(_md(f) for f in families) + " |", "|:---|" + "---:|" * len(families)]
    for e in entries_:
        if e.public is not None:
            lines.append(f"| {_md(e.policy)} v{_md(e.version)} | "
                         + " | ".join(fmt_interval(e.public.families.get(f)) for f in families) + " |")
    return "Public score per scenario family (mean [95 % interval]):\n\n" + "\n".join(lines)


LEGEND = ("Score: mean [95 % bootstrap interval] over the suite's episodes; Success: share of agent ships that reached "
          "their destination; Clearance: the achieved minimum hull clearance of each agent ship (to ships, obstacles "
          "and land), median and 5th percentile over agent ships, in own ship lengths; Near miss / Collision / "
          "Grounding: share of agent ships with a near miss / that collided or grounded / that grounded; COLREG: "
          "share of judged encounters that were compliant, overall and per situation (HO head-on, CR-GW crossing "
          "give-way, CR-SO crossing stand-on, OT overtaking, BO being overtaken); Safe COLREG: compliance among "
          "encounters that ended with no near miss or collision; Undecided: share of risky encounters the rules do "
          "not settle; held-out results publish aggregates only; – : not evaluated, or not in this result's score "
          "version.")


def _suites_md(loaded: list[tuple[Path, ResultFile]]) -> str:
    seen = {}
    for _, r in loaded:
        n_ep = len(r.episodes) if getattr(r, "episodes", None) else _get(r.aggregate, "counts", "episodes")
        seen.setdefault(r.suite.name, (r.suite, n_ep if n_ep is not None else "–", len(r.scenarios)))
    if not seen:
        return "No results yet."
    lines = ["| Suite | Split | Episodes | Scenarios | Content hash | Salt (sha256) |", "|:---|:---|---:|---:|:---|:---|"]
    for name in sorted(seen):
        suite, n_ep, n_sc = seen[name]
        lines.append(f"| {_md(name)} | {suite.split} | {n_ep} | {n_sc} | `{suite.content_hash[:16]}` | "
                     + (f"`{suite.salt_sha256[:16]}`" if suite.salt_sha256 else "–") + " |")
    return "\n".join(lines)


def _sources_md(loaded: list[tuple[Path, ResultFile]]) -> str:
    from .audit import package_policies

    if not loaded:
        return "No results yet."
    ours = package_policies()  # check verifies these policies' flags; a submitted policy's are as declared
    lines = ["| File | Policy | Suite | Package | Commit | Score version | Behaviour fingerprint | Privileged |",
             "|:---|:---|:---|:---|:---|:---|:---|:---|"]
    for path, r in loaded:
        commit = (r.git_commit[:10] + ("+dirty" if r.git_dirty else "")) if r.git_commit else "–"
        lines.append(f"| {_code(path.name)} | {_md(r.policy.name)} v{_md(r.policy.version)} | {_md(r.suite.name)} | "
                     f"{_md(r.package_version)} | {commit} | {_md(r.score_version)} | "
                     + (_code(fingerprint(r)[:16]) if fingerprint(r) else "–")
                     + f" | {'yes' if r.policy.privileged else 'no'}"
                     + ("" if r.policy.spec in ours else " (declared, unverified)") + " |")
    return "\n".join(lines)


def _reproduce(suites: dict) -> str:
    from .suites import newest_suite

    # the suites of the results shown; with none yet, the newest built-in ones
    public = suites.get("public") or newest_suite("public") or "public-v1"
    heldout = suites.get("heldout") or newest_suite("heldout") or "heldout-v2"
    lines = [f"marinetraffic evaluate --policy {p} --suite {public} --out leaderboard/results/{p}.{public}.json"
             for p in ("random", "los-pid", "sbmpc", "dqn-static", "dqn-dynamic")]
    lines.append(f"MARINETRAFFIC_SALT=... marinetraffic evaluate --policy NAME --suite {heldout} "
                 f"--out leaderboard/results/NAME.{heldout}.json   # maintainers")
    lines.append("marinetraffic leaderboard check && marinetraffic leaderboard build")
    return "\n".join(lines)


def render_readme(loaded, entries_, suites) -> str:
    from . import metrics

    families = shown_families(entries_)
    return README_TEMPLATE.format(
        score_version=metrics.SCORE_VERSION, public=suites.get("public") or "–", heldout=suites.get("heldout") or "–",
        table=_table_md(entries_) if entries_ else "No results yet.", legend=LEGEND,
        families=_families_md(entries_, families),
        suites=_suites_md(loaded), sources=_sources_md(loaded), reproduce=_reproduce(suites))


# ---- the two commands ---------------------------------------------------------------------------------------------

class LeaderboardError(ValueError):
    """The leaderboard cannot be built (a result file is refused); the message lists the reasons."""


def build_files(results_dir: Path) -> dict[str, str]:
    """``{"README.md": text, "index.html": text, "cards/<entry>.html": text, ...}`` from the results; raises
    :class:`LeaderboardError` when a result file does not validate."""
    loaded, problems = load_results(results_dir)
    if problems:
        raise LeaderboardError("\n".join(problems))
    loaded = on_board(loaded)
    from ..viz.leaderboard_page import render_html

    from ..viz.policy_cards import describe, render_card

    made, suites = entries(loaded)
    files = {"README.md": render_readme(loaded, made, suites), "index.html": render_html(loaded, made, suites)}
    for e in made:
        mine = [r for r in (e.public_result, e.heldout_result) if r is not None] or \
            [r for _, r in loaded if (r.policy.name, r.policy.version) == (e.policy, e.version)]
        files[card_file_name(e.policy, e.version)] = render_card(e.policy, e.version, mine,
                                                                 describe(e.policy, mine[0].policy.spec))
    return files


def default_folder() -> Path:
    """The board a command works on when none is named: ``./leaderboard`` of the working directory (a checkout's
    root), never the installed package's folder."""
    return Path.cwd() / "leaderboard"


def build(results_dir: str | Path | None = None, out_dir: str | Path | None = None, *,
          folder: str | Path | None = None, verify: bool = True, policy_replays: int | None = None,
          replay_seed: int | None = None) -> list[Path]:
    """Regenerate README.md, index.html and the entries' description pages (atomically), remove description pages
    of entries no longer on the board; return the paths written.  ``folder`` (default :func:`default_folder`)
    holds ``results/`` and receives the files unless ``results_dir`` / ``out_dir`` say otherwise.  With ``verify``
    (the default) the results must first pass :func:`check`: if any fails, nothing is written
    (:class:`LeaderboardError` lists the problems)."""
    from ..files import atomic_write_text

    base = Path(folder) if folder is not None else default_folder()
    results_dir = Path(results_dir) if results_dir is not None else base / "results"
    out_dir = Path(out_dir) if out_dir is not None else base
    if verify:
        count, problems = check(results_dir, policy_replays=policy_replays, replay_seed=replay_seed)
        if problems:
            raise LeaderboardError("\n".join(problems))
    files = build_files(results_dir)  # everything rendered before the first byte is written
    written = []
    for name, text in files.items():
        written.append(atomic_write_text(out_dir / name, text))
    # a description page whose entry has left the board would be a stale link target: the folder is the build's own
    for page in sorted((out_dir / "cards").glob("*.html")):
        if page not in written:
            page.unlink()
    return written


def check(results_dir: str | Path | None = None, *, policy_replays: int | None = None,
          replay_seed: int | None = None, notes: list | None = None) -> tuple[int, list[str]]:
    """(number of result files, problems).  No problems: every result is fit for the board.  A missing folder, or
    one without result files, is a problem (it would build an empty board).  Every public episode is replayed from
    its compact records and its rows recomputed (:mod:`.audit`); ``policy_replays`` episodes of each result of a
    package policy are played again by the policy (default :data:`.audit.DEFAULT_POLICY_REPLAYS`, drawn at random,
    or from ``replay_seed``).  ``notes`` (a list) receives what was not verified and what was replayed."""
    from .. import scenario as scenario_module
    from ..confined import shown_cell
    from . import adhoc, audit, metrics
    from .golden import behaviour_fingerprint
    from .results import _finite
    from .suites import SuiteError, load_suite

    results_dir = Path(results_dir) if results_dir is not None else default_folder() / "results"
    if not results_dir.is_dir():
        return 0, [f"{results_dir}: no such folder (run from a checkout's root, or name the board with --dir)"]
    if not any(results_dir.glob("*.json")):
        return 0, [f"{results_dir}: no result files (*.json)"]
    loaded, problems = load_results(results_dir)
    policy_replays = audit.DEFAULT_POLICY_REPLAYS if policy_replays is None else int(policy_replays)
    running_fingerprint = behaviour_fingerprint() if loaded else None
    problems.extend(audit.identity_problems(loaded, notes))
    checkout = audit.checkout_of(results_dir)
    if checkout is None and notes is not None and loaded:
        notes.append(f"{results_dir}: not in a git checkout: the results' commits were not verified")
    salts: dict[str, tuple[str | None, str]] = {}  # held-out suite -> (salt digest, first file with it)
    current: dict[str, object | None] = {}  # scenario id -> the library scenario (None: not in the library)

    def library_scenario(scenario_id: str):
        if scenario_id not in current:
            try:
                current[scenario_id] = scenario_module.load(scenario_id)
            except scenario_module.ScenarioError:
                current[scenario_id] = None
        return current[scenario_id]

    suites: dict = {}
    owners: dict[tuple, str] = {}
    for path, r in loaded:
        where = path.name
        expected = result_file_name(r.policy.name, r.suite.name)
        own = r.suite.split == adhoc.ADHOC  # an author's own suite: checked against its scenarios, not a library suite
        if own:
            problems.extend(adhoc.problems(path, r))
        elif path.name != expected:
            problems.append(f"{where}: should be named {expected} (policy.suite.json)")
        key = (r.policy.name, adhoc.expected_stem(r.suite.name, r.scenarios) if own else r.suite.name)
        if key in owners:
            problems.append(f"{where}: a second result for {r.policy.name} on {r.suite.name} (also {owners[key]})")
        owners.setdefault(key, where)
        if r.score_version != metrics.SCORE_VERSION:
            problems.append(f"{where}: scored with score version {r.score_version}; this marinetraffic scores "
                            f"version {metrics.SCORE_VERSION}: re-evaluate")
        if r.metrics_version != metrics.METRICS_VERSION:
            problems.append(f"{where}: metrics version {r.metrics_version}; this marinetraffic computes version "
                            f"{metrics.METRICS_VERSION}: re-evaluate")
        for name in ("score_version", "metrics_version"):
            if r.aggregate.get(name) != getattr(r, name):
                problems.append(f"{where}: its aggregate's {name} is not the result's")
        if r.behaviour_fingerprint != running_fingerprint:
            problems.append(f"{where}: behaviour fingerprint {r.behaviour_fingerprint[:12]} differs from this "
                            f"code's {running_fingerprint[:12]}: the simulation changed since the result was "
                            "computed; re-evaluate")
        if not own and r.suite.name not in suites:
            try:
                suites[r.suite.name] = load_suite(r.suite.name)
            except SuiteError as exc:
                suites[r.suite.name] = None
                problems.append(f"{where}: suite {r.suite.name}: {exc}")
        suite = None if own else suites[r.suite.name]
        if suite is not None:
            if suite.content_hash != r.suite.content_hash:
                problems.append(f"{where}: suite {r.suite.name} changed since this result was computed (content "
                                f"hash {r.suite.content_hash[:12]}, now {suite.content_hash[:12]})")
            elif suite.split != r.suite.split:
                problems.append(f"{where}: says suite {r.suite.name} is {r.suite.split}; it is {suite.split}")
            elif suite.split == "public":
                planned = [(e.scenario_id, e.seed) for e in suite.episodes()]
                if planned != [(e.scenario_id, e.seed) for e in r.episodes]:
                    problems.append(f"{where}: its episodes are not those of suite {r.suite.name}")
            else:
                counts = suite.episode_counts()
                if sorted(r.scenarios) != sorted(counts):
                    problems.append(f"{where}: its scenarios are not those of suite {r.suite.name}")
                if r.episode_count != sum(counts.values()):
                    problems.append(f"{where}: its aggregate counts {r.episode_count} episodes; suite "
                                    f"{r.suite.name} has {sum(counts.values())}")
                digest, first = salts.setdefault(r.suite.name, (r.suite.salt_sha256, where))
                if digest != r.suite.salt_sha256:  # another salt: other episodes than the rest of the column
                    problems.append(f"{where}: evaluated with another salt than {first} (salt sha256 "
                                    f"{r.suite.salt_sha256[:12]}, not {digest[:12]})")
        if checkout is not None and not own:
            problems.extend(audit.commit_problems(path, r, checkout))
        unchanged = set()
        for scenario_id, info in [] if own else sorted(r.scenarios.items()):
            now = library_scenario(scenario_id)
            if now is None:
                problems.append(f"{where}: scenario {scenario_id} is no longer in the library")
            elif now.content_hash != info.content_hash:
                problems.append(f"{where}: scenario {scenario_id} changed since this result was computed (content "
                                f"hash {info.content_hash[:12]}, now {now.content_hash[:12]}): re-evaluate")
            elif now.family != info.family:
                problems.append(f"{where}: scenarios.{scenario_id}.family is {shown_cell(info.family)}; the scenario "
                                f"is in family {shown_cell(now.family)}")
            else:
                unchanged.add(scenario_id)
        if r.is_heldout:
            continue  # no rows: the aggregate cannot be recomputed (that is the point of holding them out)
        try:
            again = _finite(metrics.aggregate(r.row_dicts(), n_boot=2000, seed=0))
        except (KeyError, TypeError, ValueError) as exc:  # a submitted row without a field the aggregate reads
            problems.append(f"{where}: its rows cannot be aggregated ({type(exc).__name__}: {str(exc)[:60]})")
            continue
        if json.dumps(again, sort_keys=True) != json.dumps(_finite(r.aggregate), sort_keys=True):
            problems.append(f"{where}: its aggregate does not follow from its rows")
        # replayed only by the simulation that computed it (a changed one is reported above: re-evaluate)
        if r.suite.split == "public" and suite is not None and r.behaviour_fingerprint == running_fingerprint:
            problems.extend(audit.public_problems(
                path, r, suite, lambda sid: library_scenario(sid) if sid in unchanged else None,
                policy_replays=policy_replays, replay_seed=replay_seed, notes=notes))
    return len(list(results_dir.glob("*.json"))), problems
