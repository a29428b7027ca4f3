"""``marinetraffic scenario``: validate scenario files, list the library, draw a scenario.

    marinetraffic scenario validate FILE_OR_ID... [--samples N]  # exit 1 and the messages on bad files; no
                                                   # args: the library; a random file also on N more seeds
    marinetraffic scenario list [--family F]
    marinetraffic scenario show ID|FILE [--seed S] --out FILE.png [--dpi N] [--unit L|m|nmi]
"""

from __future__ import annotations

import sys

from ._common import HELP_FORMAT, examples, fail, out_suffix_problem

SHOW_FORMATS = (".png", ".svg", ".pdf")
VALIDATE_SAMPLES = 50
PUBLIC_FIRST_SEED = 1_000_000  # suites.PUBLIC_SEED_BASE (a test keeps the two equal; help text needs no import)


def sample_seeds(n: int) -> list[int]:
    """The seeds `validate` draws beyond a file's eval_seeds: the first of the seeds users try (0, 1, ...) and
    the first of those a public suite's ``count`` entry plays (1 000 000, ...), half each."""
    from ..evaluation.suites import PUBLIC_SEED_BASE

    low = (n + 1) // 2
    return list(range(low)) + [PUBLIC_SEED_BASE + i for i in range(n - low)]


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "scenario", help="validate, list and draw scenario files",
        description="Validate, list and draw YAML encounter scenarios.", formatter_class=HELP_FORMAT,
        epilog=examples("marinetraffic scenario list --family imazu", "marinetraffic scenario validate my.yaml",
                        "marinetraffic scenario show head-on-v1 --out head-on.png"))
    sub = parser.add_subparsers(dest="scenario_command", metavar="ACTION", required=True)

    validate = sub.add_parser(
        "validate", help="check scenario files (exit 1 on any error)", formatter_class=HELP_FORMAT,
        description="Check scenario files or library ids; exit 1 if any is invalid.",
        epilog=examples("marinetraffic scenario validate", "marinetraffic scenario validate my-scenario.yaml",
                        "marinetraffic scenario validate head-on-v1 crossing-v1"))
    validate.add_argument("files", nargs="*", metavar="FILE",
                          help="scenario files or library ids (default: the whole library)")
    validate.add_argument("--samples", type=int, default=VALIDATE_SAMPLES, metavar="N",
                          help=f"a random file is also drawn on N seeds beyond its eval_seeds (default "
                               f"{VALIDATE_SAMPLES}: the first N/2 of 0, 1, ... and of a public suite's "
                               f"{PUBLIC_FIRST_SEED}, ...); any that cannot be drawn is named; 0: none")
    validate.set_defaults(handler=_validate, _prog="marinetraffic scenario validate")

    listing = sub.add_parser(
        "list", help="list the scenario library", formatter_class=HELP_FORMAT,
        description="List the library's scenarios: id, family, vessel count and the first words of the description.",
        epilog=examples("marinetraffic scenario list", "marinetraffic scenario list --family colregs"))
    listing.add_argument("--family", help="only this family (paper, training, colregs, imazu, multi, weather, land)")
    listing.set_defaults(handler=_list, _prog="marinetraffic scenario list")

    show = sub.add_parser(
        "show", help="draw a scenario to an image", formatter_class=HELP_FORMAT,
        description="Draw a scenario's start (ships, routes, obstacles, land, current) to an image.",
        epilog=examples("marinetraffic scenario show head-on-v1 --out head-on.png",
                        "marinetraffic scenario show paper-static-v1 --seed 4 --out static.png --unit m"))
    show.add_argument("scenario", metavar="ID|FILE")
    show.add_argument("--seed", type=int, default=None,
                      help="seed for random scenarios (default: the first evaluation seed, else 0)")
    show.add_argument("--out", required=True, metavar="FILE.png", help="the image: .png, .svg or .pdf")
    show.add_argument("--dpi", type=int, default=120)
    show.add_argument("--unit", choices=("L", "m", "nmi"), default="L", help="axis unit (default: L)")
    show.set_defaults(handler=_show, _prog="marinetraffic scenario show")


def service_speed_warnings(scenario) -> list[str]:
    """One line per ``agent`` or ``autopilot`` ship (the ones the MMG model integrates) whose start speed lies outside
    its hull's validated service speeds (``Envelope.service_speed_nd``), over the file's evaluation seeds (seed 0
    without any) or its one instance.  ``constant`` and ``replay`` ships are kinematic and exempt."""
    from .. import units
    from ..scenario.compiled import CONTROL_AGENT, CONTROL_AUTOPILOT
    from ..sim.vessels import get_vessel

    seeds = (scenario.eval_seeds or (0,)) if scenario.is_random else (None,)
    found: dict[str, list] = {}
    for seed in seeds:
        for v in scenario.sample(seed).vessels:
            if v.control not in (CONTROL_AGENT, CONTROL_AUTOPILOT):
                continue
            hull = get_vessel(v.type)
            if hull.envelope is None:
                continue
            lo, hi = hull.envelope.service_speed_nd
            nd = v.speed_mps / hull.design_speed_mps
            if not lo - 1e-9 <= nd <= hi + 1e-9:
                found.setdefault(v.name, []).append((seed, v, hull, nd))
    lines = []
    for name, hits in found.items():
        seed, v, hull, nd = hits[0]
        lo, hi = hull.envelope.service_speed_nd
        u0 = hull.design_speed_mps
        where = f" (seed {seed}; {len(hits)} of {len(seeds)} evaluation samples)" if seed is not None else ""
        lines.append(f"{v.control} ship '{name}' ({hull.name}) starts at {units.mps_to_kn(v.speed_mps):.1f} kn "
                     f"({nd:.2f} U0), outside its hull's validated service speeds {lo:g}-{hi:g} U0 "
                     f"({units.mps_to_kn(lo * u0):.1f}-{units.mps_to_kn(hi * u0):.1f} kn){where}")
    return lines


def land_path_warnings(scenario) -> list[str]:
    """One line per ship that holds its course by design (``constant``, ``replay``, ``autopilot`` with
    ``avoid: {model: none}``) whose planned path runs across land (:func:`marinetraffic.sim.traffic.land_crossings`),
    over the file's evaluation seeds (seed 0 without any) or its one instance: such a ship will sail through the
    land, which is never what the author meant."""
    from ..sim.traffic import land_crossings

    seeds = (scenario.eval_seeds or (0,)) if scenario.is_random else (None,)
    found: dict[str, list] = {}
    for seed in seeds:
        for name, control, land in land_crossings(scenario.sample(seed)):
            found.setdefault(name, []).append((seed, control, land))
    lines = []
    for name, hits in found.items():
        seed, control, land = hits[0]
        how = "avoid: {model: none}" if control == "autopilot" else control
        where = f" (seed {seed}; {len(hits)} of {len(seeds)} evaluation samples)" if seed is not None else ""
        lines.append(f"{control} ship '{name}' holds its course by design ({how}) and its planned path runs across "
                     f"land ({', '.join(land)}){where}")
    return lines


def _validate(args) -> int:
    from ..scenario import ScenarioError, library_files, load
    from ..scenario.sampling import describe, failing_seeds

    if args.samples < 0:
        return fail("marinetraffic scenario validate", f"--samples must be 0 or more, got {args.samples}")
    targets = args.files or [str(p) for p in library_files()]
    extra = sample_seeds(args.samples)
    bad = 0
    for target in targets:
        try:
            scenario = load(target)
        except ScenarioError as exc:
            bad += 1
            print(exc, file=sys.stderr)
            continue
        seeds = [s for s in extra if s not in scenario.eval_seeds]
        failed = failing_seeds(scenario, seeds)
        if failed:
            bad += 1
            print(describe(scenario, failed, len(seeds)), file=sys.stderr)
            continue
        kind = f"random, {len(seeds)} more seeds drawn" if scenario.is_random else "fixed"
        print(f"ok  {target}  ({scenario.id}, {kind}, sha256 {scenario.content_hash[:12]})")
        for line in service_speed_warnings(scenario) + land_path_warnings(scenario):
            print(f"warning  {target}: {line}", file=sys.stderr)
    if bad:
        print(f"{bad} of {len(targets)} file(s) invalid", file=sys.stderr)
    return 1 if bad else 0


def _list(args) -> int:
    from ..scenario import ScenarioError, library

    try:
        scenarios = library()
    except ScenarioError as exc:
        print(exc, file=sys.stderr)
        return 1
    if args.family:
        from ..names import unknown_name

        families = {s.family for s in scenarios}
        if args.family not in families:
            return fail("marinetraffic scenario list", unknown_name("family", args.family, families))
        scenarios = [s for s in scenarios if s.family == args.family]
    rows = [(s.id, s.family, s.vessel_count, _first_sentence(s.description)) for s in scenarios]
    header = ("id", "family", "vessels", "description")
    widths = [max(len(header[i]), *(len(r[i]) for r in rows)) if rows else len(header[i]) for i in range(3)]
    print(f"{header[0]:<{widths[0]}}  {header[1]:<{widths[1]}}  {header[2]:>{widths[2]}}  {header[3]}")
    print(f"{'-' * widths[0]}  {'-' * widths[1]}  {'-' * widths[2]}  {'-' * 11}")
    for r in rows:
        print(f"{r[0]:<{widths[0]}}  {r[1]:<{widths[1]}}  {r[2]:>{widths[2]}}  {r[3]}")
    print(f"{len(rows)} scenario(s)")
    return 0


def _first_sentence(text: str, limit: int = 90) -> str:
    text = " ".join(text.split())
    return text if len(text) <= limit else text[: limit - 3].rstrip() + "..."


def _show(args) -> int:
    from ..scenario import ScenarioError, load
    from ..viz.scenario_chart import render

    prog = "marinetraffic scenario show"
    problem = out_suffix_problem("--out", args.out, SHOW_FORMATS)
    if problem:
        return fail(prog, problem)
    try:
        scenario = load(args.scenario)
        seed = args.seed
        if seed is None and scenario.is_random:
            seed = scenario.eval_seeds[0] if scenario.eval_seeds else 0
        instance = scenario.sample(seed)
    except (ScenarioError, ValueError) as exc:  # an unknown id, a bad file, a bad seed: the user's to fix
        return fail(prog, str(exc))
    out = render(instance, args.out, dpi=args.dpi, unit=args.unit)
    print(f"wrote {out}")
    return 0
