"""The leaderboard: ``leaderboard/README.md`` and ``leaderboard/index.html`` generated from result files.

:func:`build` reads the validated result JSON files of ``leaderboard/results/`` (:mod:`.results`) and nothing
else: it never imports or runs a submitted policy.  Entries are the policies (name and version); each has a public
column (the newest public suite with results) and a held-out column (the newest held-out suite, filled in by the
maintainers); they are ranked by the public mean score.  Shown per entry: the mean episode score with its 95 %
bootstrap interval, per-family scores, success rate, collision rate, minimum CPA, COLREG compliance, and the paired
difference to LOS-PID on the same (scenario, seed) pairs (:func:`.metrics.paired_difference`), as CARLA's
leaderboard publishes infractions beside its driving score (``reference/scoring.md``).

The page is one self-contained file drawn by :mod:`marinetraffic.viz.leaderboard_page`: inline CSS, a little inline
JavaScript to sort the table (template files in ``marinetraffic/viz/page/``), an SVG bar chart of per-family scores
and SVG trajectory thumbnails from the result files; a Content-Security-Policy forbids loading anything from
elsewhere.  Every text taken from a result is escaped.  The output is deterministic: the same results give
byte-identical files (no clock, sorted inputs, fixed number formatting).  :func:`fmt`, :func:`fmt_percent`,
:func:`fmt_interval` and :func:`shown_families` format numbers for the README and the page alike.

:func:`check` lists the problems that make a result unfit for the board: it does not validate (a format 1 file:
re-evaluate), its suite or a scenario changed since it was computed (content hashes), it was scored with another
score or metrics version, its behaviour fingerprint is not the one the running code computes (the simulation
changed since: :func:`.golden.behaviour_fingerprint`, recomputed once per check), its aggregate does not follow from
its rows, or its file name is not ``<policy>.<suite>.json``.  A held-out result carries no rows: it is checked by
schema, versions, suite hash, scenario hashes, fingerprint and the episode count its aggregate reports.
"""

from __future__ import annotations

import json
import math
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


@dataclass(frozen=True)
class Column:
    """What the board shows of one result."""

    suite: str
    score: tuple
    families: dict
    success: float | None
    collision: float | None
    min_cpa_L: float | None
    compliance: float | None
    episodes: int
    delta: tuple | None


def _column(result: ResultFile, baseline: ResultFile | None) -> Column:
    from . import metrics

    agg = result.aggregate
    families = {}
    for name, block in sorted((_get(agg, "score", "per_family") or {}).items()):
        families[name] = _interval(block)
    delta = None
    if baseline is not None and result.rows and baseline.rows:  # held-out results have no rows to pair
        diff = metrics.paired_difference(result.row_dicts(), baseline.row_dicts(), n_boot=2000, seed=0)
        delta = _interval(diff) if diff.get("matched") else None
    return Column(
        suite=result.suite.name, score=_interval(_get(agg, "score")), families=families,
        success=_num(_get(agg, "success_rate")), collision=_num(_get(agg, "collision_rate")),
        min_cpa_L=_num(_get(agg, "min_dcpa_L", "median")), compliance=_num(_get(agg, "colreg", "compliance_rate")),
        episodes=result.episode_count, delta=delta)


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


def load_results(results_dir: Path) -> tuple[list[tuple[Path, ResultFile]], list[str]]:
    """Every ``*.json`` of the folder, validated; and the problems of those that are refused."""
    loaded, problems = [], []
    for path in sorted(Path(results_dir).glob("*.json")):
        try:
            loaded.append((path, load_result(path)))
        except ResultError as exc:
            problems.append(str(exc))
    return loaded, problems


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
            columns[split] = _column(result, base if base is not None and base is not result else None) \
                if result is not None else None
        made.append(Entry(name, version, slot["privileged"], columns["public"], columns["heldout"],
                          slot.get("public"), tuple(sorted(slot["sources"]))))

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


def _md(text: str) -> str:
    return str(text).replace("\\", "\\\\").replace("|", "\\|").replace("<", "&lt;").replace("\n", " ")


def shown_families(entries_: list[Entry]) -> list[str]:
    """The scenario families with public results, in the board's order (:data:`FAMILY_ORDER`, then the others)."""
    found = {f for e in entries_ if e.public is not None for f in e.public.families}
    return [f for f in FAMILY_ORDER if f in found] + sorted(found - set(FAMILY_ORDER))


# ---- README -------------------------------------------------------------------------------------------------------

README_TEMPLATE = """\
# marinetraffic leaderboard

<!-- Generated by `marinetraffic leaderboard build` from leaderboard/results/*.json; do not edit by hand. -->

Policies for autonomous ship navigation scored on fixed suites of scenarios and seeds. One score per agent ship and
episode (score version {score_version}, 0-100: 0 on any collision or grounding, otherwise route completion times
penalties for near misses, COLREG violations and time-outs times a quality term for CPA margin, path and time
efficiency, tracking and rudder use); a scenario's score is the mean over its agent ships; the table shows the mean
over the suite's episodes with a 95 % bootstrap interval. **Public** is `{public}` (anyone can evaluate it);
**held-out** is `{heldout}`, whose seeds come from a salt only the maintainers hold (they fill in that column).
Δ LOS-PID is the paired difference in mean score to LOS-PID on the same (scenario, seed) pairs.
The [page](index.html) has a sortable table, per-family bar charts and trajectories.

{table}

{legend}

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
   seeds, every episode's metrics and a few trajectories. Episode records (`.npz`, for audits) go next to it in
   `<name>.records/`; do not commit them.
3. **Open a pull request** that adds the JSON file (and, if you like, a link to your code). A maintainer runs
   `marinetraffic leaderboard check`, evaluates the held-out suite with the secret salt, and rebuilds this page
   with `marinetraffic leaderboard build`. Results on a changed scenario or suite (another content hash) or an
   older score version are refused by `check` and must be recomputed.

## Reproduce

```
{reproduce}
```
"""


def _table_md(entries_: list[Entry], families: list[str]) -> str:
    head = (["#", "Policy", "Public score", *families, "Success", "Collision", "Min CPA (L)", "COLREG",
             "Δ LOS-PID", "Held-out score"])
    lines = ["| " + " | ".join(head) + " |", "|" + "|".join("---:" if i != 1 else ":---" for i in range(len(head)))
             + "|"]
    for rank, e in enumerate(entries_, 1):
        p = e.public
        name = f"{_md(e.policy)} v{_md(e.version)}" + (" (privileged)" if e.privileged else "")
        cells = [str(rank), name]
        if p is None:
            cells += ["–"] * (1 + len(families) + 5)
        else:
            cells += [fmt_interval(p.score)] + [fmt(p.families.get(f, (None,))[0]) for f in families]
            cells += [fmt_percent(p.success), fmt_percent(p.collision), fmt(p.min_cpa_L, 2), fmt_percent(p.compliance),
                      fmt_interval(p.delta, signed=True) if p.delta is not None else "–"]
        cells.append(fmt_interval(e.heldout.score) if e.heldout is not None else "–")
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


LEGEND = ("Score: mean [95 % bootstrap interval]; family columns: mean public score per scenario family; Success / "
          "Collision: share of agent ships that reached their destination / collided or grounded; Min CPA: median "
          "over agent ships of the minimum DCPA, in own ship lengths; COLREG: share of classified encounters judged "
          "compliant; – : not evaluated.")


def _suites_md(loaded: list[tuple[Path, ResultFile]]) -> str:
    seen = {}
    for _, r in loaded:
        seen.setdefault(r.suite.name, (r.suite, r.episode_count, len(r.scenarios)))
    if not seen:
        return "No results yet."
    lines = ["| Suite | Split | Episodes | Scenarios | Content hash | Salt (sha256) |", "|:---|:---|---:|---:|:---|:---|"]
    for name in sorted(seen):
        suite, n_ep, n_sc = seen[name]
        lines.append(f"| {_md(name)} | {suite.split} | {n_ep} | {n_sc} | `{suite.content_hash[:16]}` | "
                     + (f"`{suite.salt_sha256[:16]}`" if suite.salt_sha256 else "–") + " |")
    return "\n".join(lines)


def _sources_md(loaded: list[tuple[Path, ResultFile]]) -> str:
    if not loaded:
        return "No results yet."
    lines = ["| File | Policy | Suite | Package | Commit | Score version | Privileged |",
             "|:---|:---|:---|:---|:---|:---|:---|"]
    for path, r in loaded:
        commit = (r.git_commit[:10] + ("+dirty" if r.git_dirty else "")) if r.git_commit else "–"
        lines.append(f"| `{_md(path.name)}` | {_md(r.policy.name)} v{_md(r.policy.version)} | {_md(r.suite.name)} | "
                     f"{_md(r.package_version)} | {commit} | {_md(r.score_version)} | "
                     f"{'yes' if r.policy.privileged else 'no'} |")
    return "\n".join(lines)


def _reproduce(suites: dict) -> str:
    public = suites.get("public") or "public-v1"
    heldout = suites.get("heldout") or "heldout-v2"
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
        table=_table_md(entries_, families) if entries_ else "No results yet.", legend=LEGEND,
        suites=_suites_md(loaded), sources=_sources_md(loaded), reproduce=_reproduce(suites))


# ---- the two commands ---------------------------------------------------------------------------------------------

class LeaderboardError(ValueError):
    """The leaderboard cannot be built (a result file is refused); the message lists the reasons."""


def build_files(results_dir: Path) -> dict[str, str]:
    """``{"README.md": text, "index.html": text}`` from the results; raises :class:`LeaderboardError` when a
    result file does not validate."""
    loaded, problems = load_results(results_dir)
    if problems:
        raise LeaderboardError("\n".join(problems))
    from ..viz.leaderboard_page import render_html

    made, suites = entries(loaded)
    return {"README.md": render_readme(loaded, made, suites), "index.html": render_html(loaded, made, suites)}


def build(results_dir: str | Path | None = None, out_dir: str | Path | None = None) -> list[Path]:
    """Regenerate README.md and index.html (atomically) and return their paths."""
    from ..files import atomic_write_text

    base = leaderboard_folder()
    results_dir = Path(results_dir) if results_dir is not None else base / "results"
    out_dir = Path(out_dir) if out_dir is not None else base
    written = []
    for name, text in build_files(results_dir).items():
        written.append(atomic_write_text(out_dir / name, text))
    return written


def check(results_dir: str | Path | None = None) -> tuple[int, list[str]]:
    """(number of result files, problems).  No problems: every result is fit for the board."""
    from .. import scenario as scenario_module
    from . import metrics
    from .golden import behaviour_fingerprint
    from .results import _finite
    from .suites import SuiteError, load_suite

    results_dir = Path(results_dir) if results_dir is not None else leaderboard_folder() / "results"
    loaded, problems = load_results(results_dir)
    running_fingerprint = behaviour_fingerprint() if loaded else None
    salts: dict[str, tuple[str | None, str]] = {}  # held-out suite -> (salt digest, first file with it)
    current_hashes: dict[str, str | None] = {}
    suites: dict = {}
    owners: dict[tuple, str] = {}
    for path, r in loaded:
        where = path.name
        expected = result_file_name(r.policy.name, r.suite.name)
        if path.name != expected:
            problems.append(f"{where}: should be named {expected} (policy.suite.json)")
        key = (r.policy.name, r.suite.name)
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
        if r.suite.name not in suites:
            try:
                suites[r.suite.name] = load_suite(r.suite.name)
            except SuiteError as exc:
                suites[r.suite.name] = None
                problems.append(f"{where}: suite {r.suite.name}: {exc}")
        suite = suites[r.suite.name]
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
        for scenario_id, info in sorted(r.scenarios.items()):
            if scenario_id not in current_hashes:
                try:
                    current_hashes[scenario_id] = scenario_module.load(scenario_id).content_hash
                except scenario_module.ScenarioError:
                    current_hashes[scenario_id] = None
            now = current_hashes[scenario_id]
            if now is None:
                problems.append(f"{where}: scenario {scenario_id} is no longer in the library")
            elif now != info.content_hash:
                problems.append(f"{where}: scenario {scenario_id} changed since this result was computed (content "
                                f"hash {info.content_hash[:12]}, now {now[:12]}): re-evaluate")
        if r.is_heldout:
            continue  # no rows: the aggregate cannot be recomputed (that is the point of holding them out)
        again = _finite(metrics.aggregate(r.row_dicts(), n_boot=2000, seed=0))
        if json.dumps(again, sort_keys=True) != json.dumps(_finite(r.aggregate), sort_keys=True):
            problems.append(f"{where}: its aggregate does not follow from its rows")
    return len(list(results_dir.glob("*.json"))), problems
