"""``marinetraffic maneuver``: the standard manoeuvres of a ship model (IMO MSC.137(76)) from the command line.

    marinetraffic maneuver turning --vessel kcs --rudder 35 [--json] [--csv FILE] [--plot FILE.png]
    marinetraffic maneuver zigzag --vessel kcs --angle 10 [--port-first] [--json] [--csv FILE] [--plot FILE.png]
    marinetraffic maneuver stopping --vessel kvlcc2 [--json] [--csv FILE] [--plot FILE.png]
    marinetraffic maneuver spiral --vessel kvlcc2 [--reverse] [--json] [--csv FILE] [--plot FILE.png]
    marinetraffic maneuver pullout --vessel kvlcc2 --rudder 20 [--json] [--csv FILE] [--plot FILE.png]

Thin: each subcommand calls one function of :mod:`marinetraffic.sim.maneuvers` and formats its result.  Bad input
(unknown vessel, rudder beyond the limit, ...) ends with a usage message and exit code 2, as argparse does.
"""

from __future__ import annotations

import argparse
import json
import math
import sys

import numpy as np

from ._common import HELP_FORMAT, examples, out_suffix_problem

CSV_HEADER = "t_s,x_m,y_m,psi_rad,u_mps,v_mps,r_radps,delta_rad"
CSV_INTERVAL_S = 1.0


def register(subparsers) -> None:
    from ..sim import maneuvers

    parser = subparsers.add_parser(
        "maneuver", help="standard manoeuvres (turning, zig-zag, stopping, spiral, pull-out) with the IMO criteria",
        formatter_class=HELP_FORMAT, epilog=examples("marinetraffic maneuver turning --vessel kcs --rudder 35",
                                                     "marinetraffic maneuver zigzag --vessel kvlcc2 --angle 10"),
        description="Standard manoeuvres of a vessel model, analysed per IMO MSC.137(76) / MSC/Circ.1053.")
    sub = parser.add_subparsers(dest="maneuver", metavar="MANEUVER", required=True)

    turning = sub.add_parser(
        "turning", formatter_class=HELP_FORMAT,
        epilog=examples("marinetraffic maneuver turning --vessel kcs --rudder 35",
                        "marinetraffic maneuver turning --vessel kvlcc2 --rudder -20 --plot turning.png"),
        help="turning circle: advance, transfer, tactical and steady diameter, IMO criteria",
        description="Turning circle from a straight run at design speed, rudder stepped at t = 0 and held until the "
                    f"heading has changed by {maneuvers.TURNING_HEADING_CHANGE_DEG:g} deg (and at least "
                    f"{maneuvers.TURNING_MIN_DURATION_S:g} s).")
    _common(turning)
    turning.add_argument("--rudder", type=float, default=35.0, metavar="DEG",
                         help="rudder angle in degrees, negative = port (default 35)")
    turning.set_defaults(handler=_turning, _parser=turning)

    zig = sub.add_parser(
        "zigzag", formatter_class=HELP_FORMAT,
        epilog=examples("marinetraffic maneuver zigzag --vessel kcs --angle 10",
                        "marinetraffic maneuver zigzag --vessel kvlcc2 --angle 20 --port-first --json"),
        help="zig-zag test: overshoot angles and rudder reversal times, IMO limits",
        description="Zig-zag test from a straight run at design speed: rudder to +angle at t = 0, reversed each "
                    "time the heading change reaches the switching heading.")
    _common(zig)
    zig.add_argument("--angle", type=float, default=10.0, metavar="DEG",
                     help="rudder angle in degrees (default 10: the 10/10 zig-zag)")
    zig.add_argument("--heading", type=float, default=None, metavar="DEG",
                     help="switching heading change in degrees (default: the rudder angle)")
    zig.add_argument("--port-first", action="store_true", help="first rudder order to port")
    zig.add_argument("--switches", type=int, default=4, metavar="K",
                     help="number of rudder reversals, one overshoot each (default 4)")
    zig.add_argument("--locate-switch", action="store_true",
                     help="switch the rudder at the interpolated crossing instant instead of the step after it")
    zig.set_defaults(handler=_zigzag, _parser=zig)

    stop = sub.add_parser(
        "stopping", formatter_class=HELP_FORMAT,
        epilog=examples("marinetraffic maneuver stopping --vessel kvlcc2",
                        "marinetraffic maneuver stopping --vessel kvlcc2 --csv stop.csv --plot stop.png"),
        help="crash stop: full astern from full ahead; track and head reach, IMO <= 15 L",
        description="Crash-stop test (MSC/Circ.1053 3.4): from a straight run at design speed the propeller is "
                    "ordered to full astern at t = 0, rudder amidships, until the ship is dead in the water.  Only "
                    "for hulls whose documented envelope reaches rest and astern motion (exit 2 otherwise).")
    _common(stop)
    stop.set_defaults(handler=_stopping, _parser=stop)

    spiral = sub.add_parser(
        "spiral", formatter_class=HELP_FORMAT,
        epilog=examples("marinetraffic maneuver spiral --vessel kvlcc2",
                        "marinetraffic maneuver spiral --vessel kvlcc2 --reverse --plot spiral.png"),
        help="spiral test (Dieudonne, or Bech's reverse spiral): r' against rudder, loop width",
        description="Dieudonne spiral: rudder angles held until the yaw rate is steady, from starboard to port and "
                    "back; --reverse: Bech's reverse spiral (a yaw-rate autopilot holds each r').")
    _common(spiral, dt_default=0.05)
    spiral.add_argument("--reverse", action="store_true", help="Bech's reverse spiral instead of Dieudonne's")
    spiral.add_argument("--rudders", type=_float_list, default=None, metavar="DEG,DEG,...",
                        help="descending rudder angles of the direct spiral (default "
                             f"{','.join(f'{a:g}' for a in maneuvers.DEFAULT_SPIRAL_RUDDERS_DEG)})")
    spiral.add_argument("--rates", type=_float_list, default=None, metavar="R,R,...",
                        help="yaw rates r' of the reverse spiral (default "
                             f"{','.join(f'{a:g}' for a in maneuvers.DEFAULT_REVERSE_SPIRAL_RATES_ND)})")
    spiral.set_defaults(handler=_spiral, _parser=spiral)

    pull = sub.add_parser(
        "pullout", formatter_class=HELP_FORMAT,
        epilog=examples("marinetraffic maneuver pullout --vessel kvlcc2 --rudder 20",
                        "marinetraffic maneuver pullout --vessel kcs --rudder 15 --json"),
        help="pull-out: rudder back to zero after a steady turn; residual yaw rates both sides",
        description="Pull-out test: a steady turn with --rudder to starboard and to port, then rudder amidships; "
                    "a course-stable ship's yaw rate decays to zero, an unstable ship keeps a residual rate.")
    _common(pull, dt_default=0.02)
    pull.add_argument("--rudder", type=float, default=20.0, metavar="DEG",
                      help="rudder angle of the turn in degrees (default 20)")
    pull.set_defaults(handler=_pullout, _parser=pull)


def _common(parser: argparse.ArgumentParser, dt_default: float | None = None) -> None:
    from ..sim import maneuvers

    dt_default = maneuvers.DEFAULT_DT_ND if dt_default is None else dt_default
    parser.add_argument("--vessel", type=_vessel_type, default="kcs", metavar="NAME",
                        help="vessel type from the catalogue (default kcs)")
    parser.add_argument("--rudder-rate", type=float, default=None, metavar="DEG_PER_S",
                        help="override the vessel's rudder rate limit (e.g. 2.32, the SOLAS figure)")
    parser.add_argument("--dt-nd", type=float, default=dt_default, metavar="DT",
                        help=f"time step in L/U (default {dt_default:g}, at most "
                             f"{maneuvers.MAX_DT_ND:g})")
    parser.add_argument("--json", action="store_true", help="print the figures as JSON instead of a table")
    parser.add_argument("--csv", metavar="FILE", help=f"write the trajectory at {CSV_INTERVAL_S:g} s intervals")
    parser.add_argument("--plot", metavar="FILE.png", help="draw the manoeuvre (needs matplotlib)")


def _float_list(text: str) -> list[float]:
    try:
        values = [float(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected numbers separated by commas, got {text!r}") from None
    if not values or not all(math.isfinite(v) for v in values):
        raise argparse.ArgumentTypeError(f"expected finite numbers separated by commas, got {text!r}")
    return values


def _vessel_type(name: str):
    from ..sim.vessels import get_vessel

    try:
        return get_vessel(name)
    except KeyError as error:
        raise argparse.ArgumentTypeError(error.args[0]) from None


def _vessel(args):
    vessel = args.vessel  # a Vessel already: argparse passes the string default through type= too
    if args.rudder_rate is not None:
        if not (math.isfinite(args.rudder_rate) and args.rudder_rate > 0):
            args._parser.error(f"--rudder-rate must be a positive number of deg/s, got {args.rudder_rate:g}")
        vessel = vessel.replace(rudder_rate_max_radps=math.radians(args.rudder_rate))
    return vessel


def _run(args, fn, *a, **kw):
    """Call a manoeuvre; input it rejects becomes an argparse-style error (exit code 2)."""
    from ..sim.maneuvers import ManeuverError

    try:
        return fn(*a, **kw)
    except ManeuverError as error:
        args._parser.error(str(error))


# ---- turning ---------------------------------------------------------------------------------------------------

def _turning(args) -> int:
    from ..sim import maneuvers

    vessel = _vessel(args)
    result = _run(args, maneuvers.turning_circle, vessel, args.rudder, dt_nd=args.dt_nd)
    initial = _run(args, maneuvers.initial_turning, vessel, math.copysign(10.0, args.rudder), dt_nd=args.dt_nd)
    criteria = maneuvers.imo_criteria(vessel, [result, initial])
    _outputs(args, result)

    if args.json:
        out = result.to_dict()
        out["initial_turning"] = initial.to_dict()
        out["imo"] = [_criterion_dict(c) for c in criteria]
        print(json.dumps(out, indent=2))
        return 0

    r = result
    print(f"{_header(vessel, args.dt_nd)}")
    print(f"turning circle, rudder {abs(r.rudder_deg):g} deg {r.side}, rudder rate "
          f"{math.degrees(vessel.rudder_rate_max_radps):g} deg/s\n")
    length = vessel.length_m
    rows = [
        ("advance", _fmt(r.advance_L, "L", 2), _fmt(r.advance_L * length, "m", 0)),
        ("transfer", _fmt(r.transfer_L, "L", 2), _fmt(r.transfer_L * length, "m", 0)),
        ("tactical diameter", _fmt(r.tactical_diameter_L, "L", 2), _fmt(r.tactical_diameter_L * length, "m", 0)),
        ("steady turning diameter", _fmt(r.steady_diameter_L, "L", 2), _fmt(r.steady_diameter_L * length, "m", 0)),
        ("time to 90 deg", _fmt(r.t90_s, "s", 1), ""),
        ("time to 180 deg", _fmt(r.t180_s, "s", 1), ""),
        ("time to 360 deg", _fmt(r.t360_s, "s", 1), ""),
        ("steady speed U/U0", _fmt(r.speed_ratio, "", 3), f"speed loss {_fmt(r.speed_loss_pct, '%', 1)}"),
        ("steady drift angle", _fmt(r.drift_deg, "deg", 1), "beta = atan2(-v, u)"),
        ("steady rate of turn r'", _fmt(r.steady_rate_of_turn_nd, "", 3), _fmt(
            math.degrees(r.steady_rate_of_turn_nd / vessel.time_scale_s), "deg/s", 3)),
        (f"initial turning ({abs(initial.rudder_deg):g} deg rudder, {initial.heading_deg:g} deg)",
         _fmt(initial.distance_L, "L", 2), _fmt(initial.time_s, "s", 1)),
    ]
    _table(rows)
    print()
    _criteria_table(criteria)
    if not any(c.criterion.startswith("advance") for c in criteria):
        print(f"  (advance and tactical diameter are judged at the maximum rudder angle, "
              f"{math.degrees(vessel.rudder_max_rad):g} deg)")
    return 0


# ---- zig-zag ---------------------------------------------------------------------------------------------------

def _zigzag(args) -> int:
    from ..sim import maneuvers

    vessel = _vessel(args)
    result = _run(args, maneuvers.zigzag, vessel, args.angle, port_first=args.port_first, dt_nd=args.dt_nd,
                  heading_deg=args.heading, switches=args.switches, locate_switch=args.locate_switch)
    criteria = maneuvers.imo_criteria(vessel, [result])
    first_limit, second_limit = maneuvers.zigzag_overshoot_limits(vessel.length_m, vessel.design_speed_mps)
    _outputs(args, result)

    if args.json:
        out = result.to_dict()
        out["L_over_V_s"] = vessel.time_scale_s
        out["imo_limits_10_10_deg"] = {"overshoot1": first_limit, "overshoot2": second_limit}
        out["imo"] = [_criterion_dict(c) for c in criteria]
        print(json.dumps(out, indent=2))
        return 0

    r = result
    first = "port" if r.port_first else "starboard"
    print(_header(vessel, args.dt_nd))
    print(f"{r.name} zig-zag, {first} first, rudder rate {math.degrees(vessel.rudder_rate_max_radps):g} deg/s, "
          f"switch {'at the interpolated crossing' if r.locate_switch else 'checked every step'}\n")
    rows = []
    for k, ov in enumerate(r.overshoots_deg):
        rows.append((f"overshoot {k + 1}", _fmt(ov, "deg", 2), f"peak at {r.peak_times_s[k]:.1f} s"))
    for k, ts in enumerate(r.switch_times_s):
        rows.append((f"rudder reversal {k + 1}", _fmt(ts, "s", 1), ""))
    rows.append(("initial turning time (to first reversal)", _fmt(r.initial_turning_time_s, "s", 1), ""))
    if math.isfinite(r.period_s):
        rows.append(("period (reversal 1 to 3)", _fmt(r.period_s, "s", 1), ""))
    _table(rows)
    print()
    print(f"IMO MSC.137(76) 10/10 limits for L/V = {vessel.time_scale_s:.2f} s: 1st overshoot <= "
          f"{first_limit:.1f} deg, 2nd <= {second_limit:.1f} deg; 20/20: 1st <= "
          f"{maneuvers.IMO_ZIGZAG20_OVERSHOOT1_MAX_DEG:g} deg")
    if criteria:
        _criteria_table(criteria)
    else:
        print(f"  no IMO criterion applies to a {r.name} zig-zag")
    return 0


# ---- stopping, spiral, pull-out --------------------------------------------------------------------------------

def _stopping(args) -> int:
    from ..sim import maneuvers

    vessel = _vessel(args)
    result = _run(args, maneuvers.stopping, vessel, dt_nd=args.dt_nd)
    _outputs(args, result)
    if args.json:
        print(json.dumps(result.to_dict(), indent=2))
        return 0
    r = result
    L = vessel.length_m
    print(_header(vessel, args.dt_nd))
    print(f"crash stop: {vessel.design_rpm:.1f} rpm ahead to {-r.astern_rps * 60:.1f} rpm astern at t = 0, "
          "rudder amidships\n")
    _table([
        ("track reach", _fmt(r.track_reach_L, "L", 2), _fmt(r.track_reach_L * L, "m", 0)),
        ("head reach", _fmt(r.head_reach_L, "L", 2), _fmt(r.head_reach_L * L, "m", 0)),
        ("lateral deviation", _fmt(r.lateral_deviation_L, "L", 2), _fmt(r.lateral_deviation_L * L, "m", 0)),
        ("time to stop", _fmt(r.stop_time_s, "s", 1), ""),
        ("heading change", _fmt(r.heading_change_deg, "deg", 1), ""),
    ])
    passed = r.track_reach_L <= maneuvers.IMO_TRACK_REACH_MAX_L
    print(f"\n  IMO MSC.137(76) track reach <= {maneuvers.IMO_TRACK_REACH_MAX_L:g} L: {'pass' if passed else 'FAIL'}")
    return 0


def _spiral(args) -> int:
    from ..sim import maneuvers

    vessel = _vessel(args)
    if args.reverse:
        kw = {} if args.rates is None else {"yaw_rates_nd": args.rates}
        result = _run(args, maneuvers.reverse_spiral, vessel, dt_nd=args.dt_nd, **kw)
    else:
        kw = {} if args.rudders is None else {"rudders_deg": args.rudders}
        result = _run(args, maneuvers.spiral, vessel, dt_nd=args.dt_nd, **kw)
    _outputs(args, result)
    if args.json:
        print(json.dumps(result.to_dict(), indent=2))
        return 0
    print(_header(vessel, args.dt_nd))
    title = "reverse (Bech) spiral" if args.reverse else "direct (Dieudonne) spiral"
    print(f"{title}: steady yaw rate r' = r L / U against rudder angle\n")
    _table([(f"rudder {d:+6.2f} deg", f"r' {r:+.4f}", "") for d, r in zip(result.rudder_deg, result.yaw_rate_nd)])
    stable = "course-stable" if result.loop_width_deg == 0 else "course-unstable"
    print(f"\n  hysteresis loop width {result.loop_width_deg:.2f} deg ({stable} at the steps used)")
    return 0


def _pullout(args) -> int:
    from ..sim import maneuvers

    vessel = _vessel(args)
    result = _run(args, maneuvers.pullout, vessel, args.rudder, dt_nd=args.dt_nd)
    _outputs(args, result)
    if args.json:
        print(json.dumps(result.to_dict(), indent=2))
        return 0
    print(_header(vessel, args.dt_nd))
    print(f"pull-out after a {result.rudder_deg:g} deg turn: yaw rate r' = r L / U\n")
    rows = []
    for side in ("starboard", "port"):
        rows.append((f"{side}: steady turn", f"{result.steady_yaw_rate_nd[side]:+.4f}", ""))
        rows.append((f"{side}: residual", f"{result.residual_yaw_rate_nd[side]:+.4f}", ""))
    _table(rows)
    return 0


# ---- output helpers --------------------------------------------------------------------------------------------

def _outputs(args, result) -> None:
    if args.csv:
        _write_csv(args.csv, result.trajectory)
    if args.plot:
        problem = out_suffix_problem("--plot", args.plot, (".png", ".svg", ".pdf"))
        if problem:
            args._parser.error(problem)
        from ..viz import maneuver_plots

        plot = {"turning": maneuver_plots.plot_turning, "zigzag": maneuver_plots.plot_zigzag,
                "stopping": maneuver_plots.plot_stopping, "spiral": maneuver_plots.plot_spiral,
                "pullout": maneuver_plots.plot_pullout}[args.maneuver]
        plot(result, args.plot)
        print(f"wrote {args.plot}", file=sys.stderr if args.json else sys.stdout)


def _write_csv(path: str, trajectory) -> None:
    sampled = trajectory.resample(CSV_INTERVAL_S)
    columns = np.column_stack([getattr(sampled, name) for name in CSV_HEADER.split(",")])
    with open(path, "w", encoding="utf-8", newline="") as handle:
        handle.write(CSV_HEADER + "\n")
        for row in columns:
            handle.write(",".join(f"{x:.10g}" for x in row) + "\n")


def _header(vessel, dt_nd: float) -> str:
    from ..units import mps_to_kn

    return (f"{vessel.name}: {vessel.title}\n"
            f"L = {vessel.length_m:g} m, U0 = {vessel.design_speed_mps:.2f} m/s "
            f"({mps_to_kn(vessel.design_speed_mps):.1f} kn), L/U = {vessel.time_scale_s:.2f} s, "
            f"propeller {vessel.design_rpm:.1f} rpm, dt' = {dt_nd:g}")


def _fmt(value: float, unit: str, digits: int) -> str:
    if value is None or not math.isfinite(value):
        return "not reached"
    text = f"{value:.{digits}f}"
    return f"{text} {unit}" if unit else text


def _table(rows) -> None:
    w0 = max(len(r[0]) for r in rows)
    w1 = max(len(r[1]) for r in rows)
    for name, value, note in rows:
        print(f"  {name:<{w0}}  {value:>{w1}}  {note}".rstrip())


def _criteria_table(criteria) -> None:
    if not criteria:
        return
    w0 = max(len(c.criterion) for c in criteria)
    print(f"  {'IMO MSC.137(76) criterion':<{w0}}  {'value':>10}  {'limit':>11}  result")
    for c in criteria:
        value = _fmt(c.value, c.unit, 2)
        print(f"  {c.criterion:<{w0}}  {value:>10}  <= {c.limit:>5.{1 if c.unit == 'deg' else 2}f} {c.unit:<3}"
              f"  {'pass' if c.passed else 'FAIL'}")
    passed = sum(c.passed for c in criteria)
    print(f"  {passed} of {len(criteria)} criteria pass")


def _criterion_dict(c) -> dict:
    value = c.value if math.isfinite(c.value) else None
    return {"criterion": c.criterion, "value": value, "limit": c.limit, "unit": c.unit, "passed": c.passed}
