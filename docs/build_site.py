"""Generate the reference pages of the docs site, then build it: ``python docs/build_site.py [--site DIR]``.

The hand-written pages (``docs/*.md``: authoring guide, ships, scoring, paper results) are the site's guide; this
script writes ``docs/reference/`` (never committed, see .gitignore) from the code itself, so it cannot drift:

* a page per library scenario: its picture (drawn now by :func:`marinetraffic.viz.scenario_chart.render`), the
  description, the ships, what ends an episode, the weather, and the COLREG situations at the start as the
  package's classifier sees them, with the rules that apply;
* the environments: every registered Gymnasium id with its spaces, observation and action modes, rewards and
  endings;
* the command line: the help of every subcommand;
* the changelog.

Then ``mkdocs build --strict`` (a broken link or a missing page fails the build).  ``--no-build`` writes the pages
only; ``--scenarios ID,...`` limits the scenario pages (the tests use it).
"""

from __future__ import annotations

import argparse
import re
import shutil
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
REFERENCE = DOCS / "reference"


# ---- scenarios ---------------------------------------------------------------------------------------------------

def _fmt(x: float, digits: int = 1) -> str:
    if x != x or abs(x) == float("inf"):
        return str(x)
    return f"{x:.{digits}f}".rstrip("0").rstrip(".") if abs(x) < 1e6 else f"{x:.3g}"


def _situations(instance) -> list[tuple[str, str, str, int | None]]:
    """(agent, other ship, situation, rule) at the start, for every agent against every other moving ship."""
    import numpy as np

    from marinetraffic.gnc import colregs

    rows = []
    ships = instance.vessels
    for own in ships:
        if own.control != "agent":
            continue
        others = [v for v in ships if v is not own and v.speed_mps > 0.0 and v.radius_m is None]
        if not others:
            continue
        from marinetraffic.sim.vessels import get_vessel

        hull = get_vessel(own.type)
        vel = lambda v: (v.speed_mps * np.cos(v.psi_rad), v.speed_mps * np.sin(v.psi_rad))  # noqa: E731
        enc = colregs.classify_many((own.x_m, own.y_m), vel(own), own.psi_rad,
                                    [(v.x_m, v.y_m) for v in others], [vel(v) for v in others],
                                    [v.psi_rad for v in others], length_m=hull.length_m,
                                    speed_mps=hull.design_speed_mps)
        for v, s in zip(others, enc.situations):
            rows.append((own.name, v.name, str(s.value), s.rule))
    return rows


# ---- versions -----------------------------------------------------------------------------------------------------

_VERSION_NOTE = re.compile(r"^#\s*v(\d+)\s*\(([^)]*)\):\s*(.*)$")


def version_note(path: Path | None) -> str | None:
    """The note a scenario file's header gives for its own version: the comment paragraph that starts
    ``# vN (release, issue): what changed`` (up to a blank comment line or the first line of YAML)."""
    if path is None:
        return None
    note: list[str] | None = None
    for line in path.read_text(encoding="utf-8").splitlines():
        if not line.startswith("#"):
            break
        text = line.lstrip("#").strip()
        match = _VERSION_NOTE.match(line)
        if match:
            note = [f"({match.group(2)}) {match.group(3)}"]
        elif note is not None:
            if not text:
                break
            note.append(text)
    return " ".join(note) if note else None


def _base_and_version(scenario_id: str) -> tuple[str, int]:
    base, _, version = scenario_id.rpartition("-v")
    return (base, int(version)) if base and version.isdigit() else (scenario_id, 0)


def versions_by_name(scenarios) -> dict[str, list]:
    """Scenario name (the id without ``-vN``) -> its scenarios, oldest first."""
    out: dict[str, list] = {}
    for s in scenarios:
        out.setdefault(_base_and_version(s.id)[0], []).append(s)
    for group in out.values():
        group.sort(key=lambda s: _base_and_version(s.id)[1])
    return out


def _version_rows(group, link) -> list[str]:
    rows = []
    for s in group:
        note = (version_note(s.path) or ("first version" if s is group[0] else "-")).replace("|", "\\|")
        rows.append(f"| {link(s.id)} | {note} |")
    return rows


def scenario_page(scenario, out_dir: Path, siblings=()) -> str:
    """Write ``<id>.md`` and ``<id>.png`` into ``out_dir``; return the page's one-line summary for the index."""
    from marinetraffic import units
    from marinetraffic.viz.scenario_chart import render

    seed = scenario.eval_seeds[0] if (scenario.is_random and scenario.eval_seeds) else 0
    inst = scenario.sample(seed)
    render(inst, out_dir / f"{scenario.id}.png", dpi=90)
    L, U = inst.reference_length_m, inst.reference_speed_mps
    lines = [f"# {scenario.id}", "", " ".join(scenario.description.split()), "",
             f"![{scenario.id}{', seed ' + str(seed) if scenario.is_random else ''}]({scenario.id}.png)", "",
             "| | |", "|---|---|",
             f"| family | {scenario.family} |",
             f"| tags | {', '.join(scenario.tags) or '-'} |",
             f"| kind | {'random: a new draw per seed (shown: seed ' + str(seed) + ')' if scenario.is_random else 'fixed: every seed gives the same episode'} |",
             f"| agents | {', '.join(scenario.agents) or '-'} |",
             f"| reference ship | {scenario.reference_ship} (L = {_fmt(L)} m, U = {_fmt(units.mps_to_kn(U))} kn) |",
             f"| time step | {_fmt(inst.dt_s, 2)} s, at most {inst.max_steps} steps "
             f"({_fmt(inst.max_steps * inst.dt_s * U / L)} L/U) |",
             f"| content hash | `{scenario.content_hash[:16]}` |"]
    if scenario.path is not None:
        lines.append(f"| file | `scenarios/{scenario.path.parent.name}/{scenario.path.name}` |")
    weather = []
    if any(inst.current_mps):
        weather.append(f"current {_fmt(units.mps_to_kn(float((inst.current_mps[0] ** 2 + inst.current_mps[1] ** 2) ** 0.5)))} kn")
    if inst.wind is not None:
        weather.append(f"wind {_fmt(units.mps_to_kn(inst.wind.speed_mps))} kn from "
                       f"{_fmt(units.rad_to_deg(inst.wind.from_rad) % 360)} deg")
    if inst.waves is not None:
        weather.append(f"waves Hs {_fmt(inst.waves.hs_m)} m, Tp {_fmt(inst.waves.tp_s)} s "
                       f"from {_fmt(units.rad_to_deg(inst.waves.from_rad) % 360)} deg")
    lines.append(f"| environment | {', '.join(weather) or 'calm water'} |")
    lines += ["", "## Ships" + (f" (seed {seed})" if scenario.is_random else ""), "",
              "| name | hull | control | start x, y [L] | heading [deg] | speed [kn] | route [L] |",
              "|---|---|---|---|---|---|---|"]
    for v in inst.vessels:
        control = v.control + (" + avoider" if v.avoid else "") + (f" (circle r = {_fmt(v.radius_m / L, 2)} L)"
                                                                    if v.radius_m else "")
        route = " → ".join(f"({_fmt(p[0] / L)}, {_fmt(p[1] / L)})" for p in v.route_m) or "-"
        lines.append(f"| {v.name} | {v.type} | {control} | {_fmt(v.x_m / L)}, {_fmt(v.y_m / L)} | "
                     f"{_fmt(units.rad_to_deg(v.psi_rad) % 360)} | {_fmt(units.mps_to_kn(v.speed_mps))} | {route} |")
    statics = [("circle", len(inst.circles)), ("polygon", len(inst.polygons)), ("land", len(inst.land))]
    shown = ", ".join(f"{n} {k}{'s' if n > 1 else ''}" for k, n in statics if n)
    if shown or inst.boundary is not None:
        lines += ["", f"Static bodies: {shown or 'none'}" + ("; an area boundary." if inst.boundary is not None
                                                             else ".")]
    situations = _situations(inst)
    lines += ["", "## COLREG situations at the start", ""]
    if situations:
        lines += ["As the package's classifier sees them at t = 0 (the risk gate included; `NONE`: no risk of "
                  "collision yet).", "", "| agent | other ship | situation | rule |", "|---|---|---|---|"]
        lines += [f"| {a} | {b} | {s} | {r if r is not None else '-'} |" for a, b, s, r in situations]
    else:
        lines.append("No other moving ship: the rules of the road do not apply (static obstacles and land only).")
    if len(siblings) > 1:
        lines += ["", "## Versions", "", "Every `-vN` stays in the library unchanged; a change of episodes makes a new "
                  "version.", "", "| id | what changed |", "|---|---|"]
        lines += _version_rows(siblings, lambda i: f"**{i}**" if i == scenario.id else f"[{i}]({i}.md)")
    lines += ["", "## Try it", "", "```console",
              f"$ marinetraffic scenario show {scenario.id}{' --seed ' + str(seed) if scenario.is_random else ''} "
              f"--out {scenario.id}.png",
              f"$ marinetraffic run {scenario.id} --policy sbmpc --out {scenario.id}-run.png", "```", ""]
    (out_dir / f"{scenario.id}.md").write_text("\n".join(lines), encoding="utf-8")
    return " ".join(scenario.description.split())


def scenario_pages(reference: Path, only: list[str] | None = None) -> None:
    from marinetraffic.scenario import library

    out = reference / "scenarios"
    out.mkdir(parents=True, exist_ok=True)
    everything = library()
    scenarios = [s for s in everything if only is None or s.id in only]
    names = versions_by_name(everything)
    by_family: dict[str, list] = {}
    for s in scenarios:
        siblings = names[_base_and_version(s.id)[0]]
        by_family.setdefault(s.family, []).append((s, scenario_page(s, out, siblings)))
    lines = ["# Scenario library", "",
             f"{len(scenarios)} scenarios, generated from the library files by `docs/build_site.py`. How to write "
             "your own: [Writing scenarios](../../scenarios.md).", ""]
    for family in sorted(by_family):
        lines += [f"## {family}", "", "| scenario | description |", "|---|---|"]
        lines += [f"| [{s.id}]({s.id}.md) | {summary} |" for s, summary in by_family[family]]
        lines.append("")
    (out / "index.md").write_text("\n".join(lines), encoding="utf-8")


# ---- environments ------------------------------------------------------------------------------------------------

def env_page(reference: Path) -> None:
    import warnings

    import gymnasium

    import marinetraffic  # noqa: F401  (registers the ids)
    from marinetraffic.envs import observations

    ids = sorted(k for k in gymnasium.envs.registration.registry if k.startswith("marinetraffic/"))
    lines = ["# Environments", "",
             "Generated by `docs/build_site.py` from the registry and the env itself.", "",
             "The PettingZoo parallel env is the reference: `marinetraffic.parallel_env(scenario, ...)` (and the "
             "AEC form `marinetraffic.env(...)`); every Gymnasium id wraps a single-agent scenario in it.", "",
             "## Registered Gymnasium ids", "", "| id | scenario | observation space | action space | "
             "max_episode_steps |", "|---|---|---|---|---|"]
    for env_id in ids:
        spec = gymnasium.spec(env_id)
        scenario = spec.kwargs.get("scenario")
        if scenario is None:
            lines.append(f"| `{env_id}` | any (pass `scenario=`) | - | - | - |")
            continue
        with warnings.catch_warnings():  # Gymnasium's "out of date" notice for a scenario's older -vN
            warnings.simplefilter("ignore", DeprecationWarning)
            env = gymnasium.make(env_id)
        try:
            lines.append(f"| `{env_id}` | [{scenario}](scenarios/{scenario}.md) | {_space(env.observation_space)} | "
                         f"{_space(env.action_space)} | {spec.max_episode_steps or '-'} |")
        finally:
            env.close()
    modes = getattr(observations, "OBSERVATION_MODES", None) or getattr(observations, "MODES", None)
    lines += ["", "## Observations, actions, rewards, endings", ""]
    if modes:
        lines += [f"Observation modes: {', '.join(f'`{m}`' for m in modes)}.", ""]
    lines += [_doc_block("marinetraffic.envs.observations"), "", _doc_block("marinetraffic.envs.rays"), "",
              _doc_block("marinetraffic.envs.rewards"), "",
              _doc_block("marinetraffic.envs.parallel")]
    lines += ["", "## The batched env", "", BATCHED_ENV_SECTION, "", _doc_block("marinetraffic.envs.vector"), "",
              _doc_block("marinetraffic.envs.sb3")]
    lines += version_history()
    (reference / "envs.md").write_text("\n".join(lines), encoding="utf-8")


def version_history() -> list[str]:
    """The envs' version history: a Gymnasium id's version is its scenario's ``-vN``; every scenario with more than
    one version, with what each version changed (from the files' own header notes)."""
    from marinetraffic.scenario import library

    lines = ["", "## Version history", "",
             "An id's version is its scenario's `-vN` (`marinetraffic/head-on-v1` plays `head-on-v1`). Old versions "
             "stay registered and unchanged, so results stay reproducible; `gymnasium.make` of an older version "
             "notes that a newer one exists. Package-wide changes (dynamics, observations, rewards) are in the "
             "[changelog](changelog.md) and change the behaviour fingerprint, not the ids.", "",
             "| id | what changed |", "|---|---|"]
    for name, group in sorted(versions_by_name(library()).items()):
        if len(group) > 1:
            lines += _version_rows(group, lambda i: f"[{i}](scenarios/{i}.md)")
    return lines


BATCHED_ENV_SECTION = """\
`gymnasium.make_vec(id, num_envs=N)` builds, for every id above, N copies of the scenario stepped together in one
compiled call (`marinetraffic.envs.vector.MarineTrafficVectorEnv`, a Gymnasium `VectorEnv` with same-step
autoreset), with the standard env's observations, rewards and endings for the seeds it reports; scenarios with
avoiding (SB-MPC) or replayed traffic get the same API stepping one standard env per copy.
`python benchmarks/vector.py` prints its speed beside SyncVectorEnv and CartPole-v1.

```python
import gymnasium, numpy as np, marinetraffic
envs = gymnasium.make_vec("marinetraffic/PaperStatic-v0", num_envs=1024, pool_size=4096)  # 4096 pre-sampled episodes
obs, infos = envs.reset(seed=0)             # copy i plays the standard env's episode for seed 0 + i
for _ in range(1000):
    obs, rewards, terminated, truncated, infos = envs.step(envs.action_space.sample())
    if "_final_obs" in infos:               # copies whose episode ended this step (obs is already the next one's)
        last = infos["final_obs"][infos["_final_obs"]]
        seeds = infos["final_info"]["episode_seed"][infos["_final_info"]]  # replay: SingleShipEnv().reset(seed=s)

from marinetraffic.envs.sb3 import sb3_vec_env  # Stable-Baselines3 (pip install 'marinetraffic[sb3]')
from stable_baselines3 import PPO
PPO("MlpPolicy", sb3_vec_env("paper-static-v1", num_envs=64)).learn(100_000)
```"""


def _space(space) -> str:
    """A space in one table cell: a Box by its shape, dtype and bounds (per element when they differ)."""
    import numpy as np

    if hasattr(space, "low") and hasattr(space, "shape") and space.shape:
        def bound(a):
            a = np.asarray(a, dtype=np.float64)
            if np.all(a == a.flat[0]):
                return _fmt(float(a.flat[0]), 4)
            return "[" + ", ".join(_fmt(float(x), 4) for x in a.ravel()) + "]"

        return f"Box{space.shape} {space.dtype}, low {bound(space.low)}, high {bound(space.high)}"
    return " ".join(str(space).split())


def _doc_block(module_name: str) -> str:
    import importlib

    doc = (importlib.import_module(module_name).__doc__ or "").strip()
    return f"### `{module_name}`\n\n```text\n{doc}\n```"


# ---- command line ------------------------------------------------------------------------------------------------

def cli_page(reference: Path) -> None:
    import argparse as ap

    from marinetraffic.cli import build_parser

    parser = build_parser()
    lines = ["# Command line", "", "Every subcommand's `--help`, generated by `docs/build_site.py`.", ""]

    def walk(p: ap.ArgumentParser, title: str, depth: int) -> None:
        lines.extend([f"{'#' * min(depth, 4)} `{title}`", "", "```text", p.format_help().rstrip(), "```", ""])
        for action in p._actions:  # argparse keeps subparsers only here
            if isinstance(action, ap._SubParsersAction):
                for name, sub in action.choices.items():
                    walk(sub, f"{title} {name}", depth + 1)

    walk(parser, "marinetraffic", 2)
    (reference / "cli.md").write_text("\n".join(lines), encoding="utf-8")


def changelog_page(reference: Path) -> None:
    """CHANGELOG.md with its repository-relative links re-pointed: ``docs/X`` to the site's page, anything else
    outside the docs (source files, the README) shown as a path."""
    import re

    text = (ROOT / "CHANGELOG.md").read_text(encoding="utf-8")

    def relink(m: re.Match) -> str:
        label, target = m.group(1), m.group(2)
        if re.match(r"^[a-z]+:", target) or target.startswith("#"):
            return m.group(0)
        if target.startswith("docs/"):
            return f"[{label}](../{target[len('docs/'):]})"
        return f"{label} (`{target}`)"

    (reference / "changelog.md").write_text(re.sub(r"(?<!!)\[([^\]]+)\]\(([^)\s]+)\)", relink, text),
                                            encoding="utf-8")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python docs/build_site.py", description=__doc__.splitlines()[0],
                                     epilog="example: python docs/build_site.py --site /tmp/site")
    parser.add_argument("--site", default=str(ROOT / "site"), metavar="DIR", help="output folder (default ./site)")
    parser.add_argument("--no-build", action="store_true", help="write the generated pages only")
    parser.add_argument("--scenarios", default=None, metavar="ID,...", help="only these scenario pages")
    args = parser.parse_args(argv)
    if REFERENCE.exists():
        shutil.rmtree(REFERENCE)
    REFERENCE.mkdir(parents=True)
    only = args.scenarios.split(",") if args.scenarios else None
    scenario_pages(REFERENCE, only)
    env_page(REFERENCE)
    cli_page(REFERENCE)
    changelog_page(REFERENCE)
    print(f"wrote {REFERENCE.relative_to(ROOT)}/", file=sys.stderr)
    if args.no_build:
        return 0
    return subprocess.run([sys.executable, "-m", "mkdocs", "build", "--strict", "--site-dir", args.site,
                           "--config-file", str(ROOT / "mkdocs.yml")], cwd=ROOT).returncode


if __name__ == "__main__":
    sys.exit(main())
