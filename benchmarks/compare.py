"""Compare one benchmark script between two checkouts: interleaved runs, medians per CPU second, head/base ratios.

    python benchmarks/compare.py SCRIPT --base BASE --head HEAD [-n RUNS] [--clock auto|cpu|wall] [--json OUT]
                                 [-- SCRIPT-OPTIONS...]

Example (issue 9: no slowdown beyond noise; base = the version-0.1 checkout in a git worktree)::

    python benchmarks/compare.py benchmarks/dynamics.py --base /work/base --head /work/main -n 3
    python benchmarks/compare.py benchmarks/env.py --base /work/base --head /work/main -- --only-marinetraffic

Each checkout runs its own copy of ``SCRIPT`` (the path is taken relative to each checkout, since the scripts of
two versions may differ, e.g. in the import paths of a package layout change) as a separate process with the
working directory and ``PYTHONPATH`` set to that checkout and a numba cache folder of its own, so that neither run
loads kernels compiled from the other's sources.  Runs are interleaved (base, head, base, head, ...), so that a
change of machine load during the comparison falls on both sides alike.  The interpreter is the one running this
script (``--python`` to change it); before the first run the script checks that ``import marinetraffic`` resolves
inside each checkout.  Entry points (policy names) come from that interpreter's installed metadata.

Clock (``--clock``): the figures of a shared machine should be per CPU second.  ``benchmarks/env.py`` prints both
wall and CPU figures; it runs unchanged and its CPU column is parsed.  Scripts that time with ``time.perf_counter``
only (``benchmarks/dynamics.py``, ``benchmarks/collision.py``, any other) are run by default with
``time.perf_counter`` replaced by ``time.process_time`` in the benchmark process (``--clock cpu``), which turns
their figures into CPU figures without editing them; ``--clock wall`` runs every script unchanged.

Parsed figures: the fleet-size rows of dynamics.py (numba, numba in wind and waves where printed, and pure-Python
us per vessel-step, and the public wrapper's us per call), the rows of env.py (steps per CPU second), the rows of
collision.py (numba and shapely us per step), and for any other script every ``label: number unit`` on a line
(numbers after the colon, numbered in order).  Each figure is marked lower- or higher-is-better from its unit; the table gives the medians, head/base,
and the change in speed (positive: head is faster).  The load average (1 min) is printed before and after, and
beside every run.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

# Run the benchmark as ``python SCRIPT`` would, optionally with the CPU clock standing in for perf_counter.
_BOOTSTRAP = """\
import runpy, sys, time
script = sys.argv[1]
if sys.argv[2] == "cpu":
    time.perf_counter = time.process_time
sys.argv = [script] + sys.argv[3:]
sys.path[0] = __import__("os").path.dirname(script)
runpy.run_path(script, run_name="__main__")
"""

_NUMBER = r"[-+]?(?:\d[\d,]*\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"


def _float(text: str) -> float:
    return float(text.replace(",", ""))


def _lower_is_better(unit: str) -> bool | None:
    """True for times (s, ms, us, ns, min, 'us/step'), False for rates ('steps/CPU s', '/s', 'x'), None when the
    unit says neither (the table then gives the ratio only)."""
    u = unit.strip().lower()
    if re.search(r"/s\b", u) or "steps/" in u or "per s" in u or u.endswith("x"):
        return False
    if re.match(r"(s|ms|us|µs|ns|min)(\b|/|\s)", u):
        return True
    return None


def parse_dynamics(text: str) -> dict[str, tuple[float, str]]:
    """The fleet-size rows of ``benchmarks/dynamics.py``: ``n numba py speed-up x`` (0.1) or, since issue 12,
    ``n numba wind+waves ratio x py speed-up x`` (the wind-and-waves kernel beside the calm one)."""
    figures = {}
    row = re.compile(rf"^\s*(\d+)\s+({_NUMBER})\s+(?:({_NUMBER})\s+({_NUMBER})x\s+)?({_NUMBER})\s+({_NUMBER})x\s*$",
                     re.MULTILINE)
    for m in row.finditer(text):
        n = int(m.group(1))
        figures[f"numba, {n} vessel(s)"] = (_float(m.group(2)), "us/vessel-step")
        if m.group(3) is not None:
            figures[f"numba wind+waves, {n} vessel(s)"] = (_float(m.group(3)), "us/vessel-step")
        figures[f"pure Python, {n} vessel(s)"] = (_float(m.group(5)), "us/vessel-step")
    m = re.search(r"single vessel through dynamics\.step.*?:\s*([\d.]+)\s*us per call", text)
    if m:
        figures["dynamics.step, 1 vessel"] = (float(m.group(1)), "us/call")
    return figures


def parse_env(text: str) -> dict[str, tuple[float, str]]:
    # name, wall/s, us/step, cpu/s, us/step, note: the CPU steps per second are the figure.
    figures = {}
    row = re.compile(rf"^(?P<name>\S.*?)\s+(?P<wall>{_NUMBER})\s+(?P<wus>{_NUMBER})\s+(?P<cpu>{_NUMBER})\s+"
                     rf"(?P<cus>{_NUMBER})(?:\s|$)", re.MULTILINE)
    for m in row.finditer(text):
        if m.group("name").startswith(("machine", "load")):
            continue
        figures[m.group("name").strip()] = (_float(m.group("cpu")), "steps/CPU s")
    return figures


def parse_collision(text: str) -> dict[str, tuple[float, str]]:
    figures = {}
    for m in re.finditer(rf"^\s*(\d+)\s+(yes|no)\s+({_NUMBER})\s+({_NUMBER})\s", text, re.MULTILINE):
        where = "with obstacles" if m.group(2) == "yes" else "open water"
        figures[f"numba, {m.group(1)} ship(s), {where}"] = (_float(m.group(3)), "us/step")
        figures[f"shapely, {m.group(1)} ship(s), {where}"] = (_float(m.group(4)), "us/step")
    return figures


def parse_generic(text: str) -> dict[str, tuple[float, str]]:
    figures = {}
    for line in text.splitlines():
        label, colon, rest = line.partition(":")
        if not colon or not label.strip():
            continue
        for k, m in enumerate(re.finditer(rf"({_NUMBER})\s*([^\s,;()]*)", rest)):
            figures[f"{label.strip()} [{k}]"] = (_float(m.group(1)), m.group(2))
    return figures


PARSERS = {"dynamics.py": parse_dynamics, "env.py": parse_env, "collision.py": parse_collision}
REPORTS_CPU = {"env.py"}
"""Scripts that time by ``time.process_time`` themselves (their CPU column is parsed): run unchanged by default."""


def parse(script: str, text: str) -> dict[str, tuple[float, str]]:
    """The figures a benchmark script printed: {name: (value, unit)}."""
    return PARSERS.get(Path(script).name, parse_generic)(text)


def _load() -> float:
    return os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")


def _environment(checkout: Path, cache: Path) -> dict[str, str]:
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(checkout)] + ([env["PYTHONPATH"]] if env.get("PYTHONPATH") else []))
    env["NUMBA_CACHE_DIR"] = str(cache)
    env.pop("PYTHONHASHSEED", None)
    return env


def check_checkout(python: str, checkout: Path, cache: Path) -> str:
    """The file ``import marinetraffic`` resolves to with that checkout's environment (must lie inside it)."""
    done = subprocess.run([python, "-c", "import marinetraffic; print(marinetraffic.__file__)"], cwd=checkout,
                          env=_environment(checkout, cache), capture_output=True, text=True, check=False)
    where = done.stdout.strip()
    if done.returncode != 0 or not Path(where).resolve().is_relative_to(checkout.resolve()):
        raise SystemExit(f"compare: in {checkout}, import marinetraffic gives {where or done.stderr.strip()!r}, "
                         f"not the checkout's package")
    return where


def run_once(python: str, checkout: Path, script: str, args: list[str], clock: str, cache: Path) -> dict:
    path = checkout / script
    load_before = _load()
    started = time.perf_counter()
    done = subprocess.run([python, "-c", _BOOTSTRAP, str(path), clock, *args], cwd=checkout,
                          env=_environment(checkout, cache), capture_output=True, text=True, check=False)
    wall = time.perf_counter() - started
    if done.returncode != 0:
        raise SystemExit(f"compare: {path} failed (exit {done.returncode}):\n{done.stderr[-3000:]}")
    figures = parse(script, done.stdout)
    if not figures:
        raise SystemExit(f"compare: found no figures in the output of {path}:\n{done.stdout[-3000:]}")
    return {"figures": figures, "load": [load_before, _load()], "wall_s": wall, "stdout": done.stdout}


def _table(script: str, base_runs: list[dict], head_runs: list[dict]) -> list[dict]:
    names = list(dict.fromkeys(n for r in base_runs + head_runs for n in r["figures"]))
    rows = []
    for name in names:
        b = [r["figures"][name][0] for r in base_runs if name in r["figures"]]
        h = [r["figures"][name][0] for r in head_runs if name in r["figures"]]
        unit = next(r["figures"][name][1] for r in base_runs + head_runs if name in r["figures"])
        row = {"figure": name, "unit": unit, "base": b, "head": h,
               "base_median": statistics.median(b) if b else None, "head_median": statistics.median(h) if h else None}
        if b and h and row["base_median"] != 0 and row["head_median"] != 0:
            ratio = row["head_median"] / row["base_median"]
            row["ratio"] = ratio
            # Change in speed, + when head is faster: a time that shrinks or a rate that grows.
            lower = _lower_is_better(unit)
            if lower is not None:
                row["faster_pct"] = (1.0 / ratio - 1.0) * 100 if lower else (ratio - 1.0) * 100
        rows.append(row)
    return rows


def _fmt(value: float | None) -> str:
    if value is None:
        return "-"
    return f"{value:,.0f}" if abs(value) >= 1000 else f"{value:.4g}"


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    script_args: list[str] = []
    if "--" in argv:
        cut = argv.index("--")
        argv, script_args = argv[:cut], argv[cut + 1:]
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0],
                                     epilog="Options after -- go to the benchmark script.")
    parser.add_argument("script", help="the benchmark, relative to each checkout (benchmarks/dynamics.py)")
    parser.add_argument("--base", required=True, type=Path, help="the reference checkout")
    parser.add_argument("--head", required=True, type=Path, help="the checkout under test")
    parser.add_argument("-n", "--runs", type=int, default=3, help="runs per checkout (default 3)")
    parser.add_argument("--clock", choices=("auto", "cpu", "wall"), default="auto",
                        help="cpu: perf_counter replaced by process_time in the benchmark process; wall: the script "
                             "unchanged; auto (default): wall for scripts that print CPU figures themselves "
                             "(env.py), else cpu")
    parser.add_argument("--python", default=sys.executable, help="the interpreter (default: this one)")
    parser.add_argument("--json", metavar="OUT", help="also write every run's figures and the table as JSON")
    parser.add_argument("--show-output", action="store_true", help="print each run's own output too")
    args = parser.parse_args(argv)
    if args.clock == "auto":
        args.clock = "wall" if Path(args.script).name in REPORTS_CPU else "cpu"
    if args.runs < 1:
        parser.error("--runs must be at least 1")
    sides = {"base": args.base.resolve(), "head": args.head.resolve()}
    for label, checkout in sides.items():
        if not (checkout / args.script).is_file():
            parser.error(f"{label} checkout {checkout} has no {args.script}")

    load_start = _load()
    print(f"compare {args.script} {' '.join(script_args)}: base {sides['base']}, head {sides['head']}; "
          f"{args.runs} run(s) each, interleaved; clock {args.clock}; {os.cpu_count()} cores; "
          f"load average {load_start:.2f} before")
    runs: dict[str, list[dict]] = {"base": [], "head": []}
    with tempfile.TemporaryDirectory(prefix="mt-compare-") as tmp:
        caches = {label: Path(tmp) / f"numba-{label}" for label in sides}
        for label, checkout in sides.items():
            print(f"  {label}: marinetraffic from {check_checkout(args.python, checkout, caches[label])}")
        for k in range(args.runs):
            for label, checkout in sides.items():
                run = run_once(args.python, checkout, args.script, script_args, args.clock, caches[label])
                runs[label].append(run)
                print(f"  run {k + 1} {label}: {len(run['figures'])} figures, {run['wall_s']:.1f} s wall, "
                      f"load {run['load'][0]:.2f} -> {run['load'][1]:.2f}", flush=True)
                if args.show_output:
                    print("    " + run["stdout"].rstrip().replace("\n", "\n    "))
    load_end = _load()

    rows = _table(args.script, runs["base"], runs["head"])
    width = max(len("figure"), *(len(r["figure"]) for r in rows))
    unit_w = max(len("unit"), *(len(r["unit"]) for r in rows))
    print(f"\n{'figure':<{width}}  {'unit':<{unit_w}}  {'base median':>12}  {'head median':>12}  {'head/base':>9}  "
          f"{'speed':>8}")
    for r in rows:
        ratio = f"{r['ratio']:.3f}" if "ratio" in r else "-"
        faster = f"{r['faster_pct']:+.1f} %" if "faster_pct" in r else "-"
        print(f"{r['figure']:<{width}}  {r['unit']:<{unit_w}}  {_fmt(r['base_median']):>12}  "
              f"{_fmt(r['head_median']):>12}  {ratio:>9}  {faster:>8}")
    print(f"speed: + means head is faster (a smaller time or a larger rate); medians of {args.runs} run(s) each; "
          f"load average {load_start:.2f} before, {load_end:.2f} after")
    if args.json:
        out = {"script": args.script, "script_args": script_args, "base": str(sides["base"]),
               "head": str(sides["head"]), "runs_each": args.runs, "clock": args.clock,
               "load_average": [load_start, load_end], "rows": rows,
               "runs": {label: [{k: v for k, v in r.items() if k != "stdout"} for r in rs]
                        for label, rs in runs.items()}}
        Path(args.json).write_text(json.dumps(out, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
