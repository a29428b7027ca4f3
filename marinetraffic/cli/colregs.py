"""``marinetraffic colregs``: COLREG judgements of trajectories that need not come from marinetraffic.

    marinetraffic colregs judge TRACKS.csv [--own NAME] [--origin LAT,LON] [--json]

``judge`` reads a trajectory log (:mod:`marinetraffic.evaluation.tracklog`: another simulator, a sea trial, AIS,
or ``marinetraffic run --out FILE.csv``) and prints the classification and compliance of every encounter
(:func:`marinetraffic.evaluation.compliance.judge`), as a table or, with ``--json``, one JSON object::

    {"version": {"compliance": ..., "colreg": ...},
     "encounters": [{"own", "target", "situation", "start_s", "cpa_s", "min_range_m", "verdict",
                     "violations": [{"rule", "severity", "time_s", "reason"}]}]}

Exit codes: 0 judged (whatever the verdicts), 1 a trajectory log that cannot be read (``FILE:LINE:COL: message``),
2 a usage error (bad ``--origin``, an ``--own`` ship the log does not have).
"""

from __future__ import annotations

import argparse
import difflib
import json
import math
import sys

PROG = "marinetraffic colregs judge"
ENCOUNTER_KEYS = ("own", "target", "situation", "start_s", "cpa_s", "min_range_m", "verdict", "violations")
VIOLATION_KEYS = ("rule", "severity", "time_s", "reason")

EXAMPLES = """\
examples:
  marinetraffic run crossing-give-way-v1 --policy sbmpc --out run.csv
  marinetraffic colregs judge run.csv --own own
  marinetraffic colregs judge ais.csv --origin 59.91,10.73 --json

The log's columns: t_s, ship, x_m, y_m (x north, y east) or lat_deg, lon_deg (with --origin), heading_deg
(clockwise from north), speed_mps, optional length_m.  Ships may be sampled irregularly, each at its own times.
"""


def _origin(text: str) -> tuple[float, float]:
    parts = text.split(",")
    try:
        lat, lon = (float(p) for p in parts)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected LAT,LON in degrees (e.g. 59.91,10.73), got {text!r}") from None
    if not (math.isfinite(lat) and math.isfinite(lon) and -90.0 < lat < 90.0 and -180.0 <= lon <= 360.0):
        raise argparse.ArgumentTypeError(f"LAT must lie in (-90, 90) and LON in [-180, 360] degrees, got {text!r}")
    return lat, lon


def register(subparsers) -> None:
    parser = subparsers.add_parser("colregs", help="COLREG judgements of any trajectory log",
                                   description="COLREG classification and compliance of trajectories.")
    sub = parser.add_subparsers(dest="colregs_command", metavar="ACTION", required=True)
    judge = sub.add_parser(
        "judge", help="judge every encounter of a trajectory log (CSV)", epilog=EXAMPLES,
        formatter_class=argparse.RawDescriptionHelpFormatter,
        description="Classify every encounter in a trajectory log and check own ship's conduct against COLREG\n"
                    "Rules 8 and 13-17.  The log need not come from marinetraffic.")
    judge.add_argument("tracks", metavar="TRACKS.csv", help="the trajectory log")
    judge.add_argument("--own", metavar="NAME", default=None,
                       help="judge this ship only (default: every ship in turn as own ship)")
    judge.add_argument("--origin", metavar="LAT,LON", type=_origin, default=None,
                       help="origin of the local frame in degrees, for logs with lat_deg, lon_deg columns")
    judge.add_argument("--json", action="store_true", help="print one JSON object instead of a table")
    judge.set_defaults(handler=_judge, parser=judge)


def _finite(value):
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def encounter_json(result) -> dict:
    """The published keys of one encounter (``EncounterResult.to_dict`` keeps more)."""
    full = result.to_dict()
    row = {key: _finite(full[key]) for key in ENCOUNTER_KEYS if key != "violations"}
    row["violations"] = [{key: _finite(v[key]) for key in VIOLATION_KEYS} for v in full["violations"]]
    return {key: row[key] for key in ENCOUNTER_KEYS}


def _judge(args) -> int:
    from ..evaluation import compliance
    from ..evaluation.tracklog import TrackLogError, load_tracklog

    try:
        log = load_tracklog(args.tracks, origin=args.origin)
    except TrackLogError as exc:
        print(f"{PROG}: {exc}", file=sys.stderr)
        return 1
    if args.own is not None and args.own not in log.names:
        close = difflib.get_close_matches(args.own, log.names, n=1)
        hint = f"; did you mean '{close[0]}'?" if close else ""
        shown = ", ".join(log.names[:10]) + (", ..." if len(log.names) > 10 else "")
        args.parser.error(f"--own: no ship {args.own!r} in {args.tracks}{hint} (ships: {shown})")
    if not hasattr(compliance, "judge"):  # compliance v1: judges episode records only
        print(f"{PROG}: this marinetraffic's compliance module (version {compliance.COMPLIANCE_VERSION}) has no "
              f"judge(tracks); it needs compliance v2", file=sys.stderr)
        return 1
    params = compliance.DEFAULT_COMPLIANCE
    results = compliance.judge(list(log.tracks), own=args.own, params=params)
    version = {"compliance": str(params.version), "colreg": str(params.colregs.version)}
    rows = [encounter_json(r) for r in results]
    if args.json:
        for note in log.notes:
            print(f"{PROG}: note: {note}", file=sys.stderr)
        print(json.dumps({"version": version, "encounters": rows}, indent=2))
        return 0
    print(_table(args.tracks, log, rows, version))
    return 0


def _fmt(value, spec: str) -> str:
    return "-" if value is None else format(value, spec)


def _table(source: str, log, rows: list[dict], version: dict) -> str:
    """The readable form: what was read and assumed, one line per encounter, then every violation's reason."""
    t = log.tracks[0].t_s
    lines = [f"{source}: {len(log.tracks)} ship(s) ({', '.join(log.names)}), {log.rows} sample(s), "
             f"t {t[0]:g} to {t[-1]:g} s; compliance v{version['compliance']}, classification v{version['colreg']}"]
    lines += [f"note: {note}" for note in log.notes]
    if not rows:
        lines.append("no encounters (no pair came into risk of collision)")
        return "\n".join(lines)
    header = ("own", "target", "situation", "start_s", "cpa_s", "min_range_m", "verdict", "rules broken")
    cells = [(r["own"], r["target"], r["situation"], _fmt(r["start_s"], ".1f"), _fmt(r["cpa_s"], ".1f"),
              _fmt(r["min_range_m"], ".0f"), r["verdict"], " ".join(v["rule"] for v in r["violations"]) or "-")
             for r in rows]
    widths = [max(len(h), *(len(c[k]) for c in cells)) for k, h in enumerate(header)]
    numeric = {3, 4, 5}
    def line(values):
        return "  ".join(v.rjust(w) if k in numeric else v.ljust(w)
                         for k, (v, w) in enumerate(zip(values, widths))).rstrip()
    lines += ["", line(header), line(["-" * w for w in widths])] + [line(c) for c in cells]
    details = [(r, v) for r in rows for v in r["violations"]]
    if details:
        lines += ["", "violations:"]
        lines += [f"  {r['own']} / {r['target']}: Rule {v['rule']} at {_fmt(v['time_s'], '.1f')} s, severity "
                  f"{_fmt(v['severity'], '.2f')}: {v['reason']}" for r, v in details]
    counts = {}
    for r in rows:
        counts[r["verdict"]] = counts.get(r["verdict"], 0) + 1
    lines += ["", f"{len(rows)} encounter(s): " + ", ".join(f"{n} {k}" for k, n in sorted(counts.items()))]
    return "\n".join(lines)
