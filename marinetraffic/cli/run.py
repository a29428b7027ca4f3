"""``marinetraffic run``: play one episode of a policy on a scenario; print how each agent ended, and optionally
write a picture, a video or the trajectory log.

    marinetraffic run SCENARIO --policy NAME [--policy-option KEY=VALUE ...] [--seed S] [--max-steps N] [--json]
                      [--out run.png|run.gif|run.mp4|run.csv] [--fps F] [--observation MODE] [--action MODE]
                      [--dpi N] [--no-progress]

The env is built with the observation and action modes the policy declares, unless overridden.  Without ``--out``
only the outcome is printed: a table, or with ``--json`` one JSON object (:func:`outcome`).  ``.png`` writes one
chart of the whole episode (full trajectories, the view fitted to them, policy and seed in the title); ``.gif`` an
animation through Pillow (which comes with matplotlib); ``.mp4`` an H.264 video through ``imageio-ffmpeg`` (the
``video`` extra); ``.csv`` the trajectory log of every ship
(:func:`marinetraffic.evaluation.tracklog.write_tracklog`, the format ``marinetraffic colregs judge`` reads).  A
progress bar goes to stderr.  Files are written to a temporary file beside the target and moved into place, so a
failed run never leaves a half-written file.  Exit codes: 0 done, 2 bad input (unknown scenario or policy,
unsupported output, a mode the policy cannot take, a missing optional package).
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

from ._common import HELP_FORMAT, add_policy_option, examples, fail, out_suffix_problem, parse_policy_options

FORMATS = (".png", ".gif", ".mp4", ".csv")
PROG = "marinetraffic run"


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "run", help="play one episode of a policy on a scenario; print the outcome (.png/.gif/.mp4/.csv optional)",
        description="Run one episode of POLICY on SCENARIO, print how each agent ended and optionally write a chart "
                    "(.png), an animation (.gif, .mp4) or the trajectory log (.csv).",
        formatter_class=HELP_FORMAT,
        epilog=examples("marinetraffic run head-on-v1 --policy los-pid",
                        "marinetraffic run head-on-v1 --policy sbmpc --seed 3 --json",
                        "marinetraffic run narrow-channel-v1 --policy sbmpc --out run.png",
                        "marinetraffic run head-on-v1 --policy hold-rudder --policy-option rudder_deg=10 --out "
                        "turn.gif",
                        "marinetraffic run head-on-v1 --policy los-pid --out tracks.csv"))
    parser.add_argument("scenario", metavar="SCENARIO", help="a library scenario id (e.g. head-on-v1) or a YAML file")
    parser.add_argument("--policy", required=True, metavar="NAME",
                        help="a registered policy (random, hold-rudder, los-pid, ...) or module:factory")
    add_policy_option(parser)
    parser.add_argument("--seed", type=int, default=None,
                        help="episode and policy seed (default: the scenario's first evaluation seed, else 0)")
    parser.add_argument("--max-steps", type=int, default=None, metavar="N",
                        help="stop after N decision steps (default: the scenario's time limit)")
    parser.add_argument("--json", action="store_true",
                        help="print the outcome as one JSON object (scenario, seed, policy, agents, "
                             "traffic_contacts) instead of a table")
    parser.add_argument("--out", default=None, metavar="FILE",
                        help="also write FILE: .png chart, .gif or .mp4 animation, .csv trajectory log")
    parser.add_argument("--fps", type=float, default=None, help="frames per second of .gif/.mp4 (default: 8)")
    parser.add_argument("--observation", default=None, metavar="MODE",
                        help="observation mode (default: the policy's own)")
    parser.add_argument("--action", default=None, metavar="MODE", help="action mode (default: the policy's own)")
    parser.add_argument("--dpi", type=int, default=100, help="frame resolution (100: 720 x 640 px)")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    parser.set_defaults(handler=_run, _prog=PROG)


def _error(message: str) -> int:
    return fail(PROG, message)


def _policy(name: str, observation: str | None, action: str | None, options: dict | None = None):
    """The policy, rebuilt with the requested modes when they differ from its defaults (factories such as
    ``random`` take ``observation=`` / ``action=``).  Raises PolicyError with a message for the user."""
    from ..policies import PolicyError, load_policy

    options = dict(options or {})
    policy = load_policy(name, **options)
    wanted = {key: value for key, value in (("observation", observation), ("action", action))
              if value is not None and value != getattr(policy, key)}
    if wanted:
        try:
            policy = load_policy(name, **options, **wanted)
        except (TypeError, PolicyError):
            modes = ", ".join(f"{k} {v!r}" for k, v in wanted.items())
            raise PolicyError(f"policy {name!r} declares observation {policy.observation!r} and action "
                              f"{policy.action!r} and cannot be built for {modes}") from None
    return policy


def _run(args) -> int:
    from ..envs.observations import OBSERVATION_MODES
    from ..envs.parallel import ACTION_MODES, MarineTrafficEnv
    from ..extras import require
    from ..files import atomic_path
    from ..names import unknown_name
    from ..policies import PolicyError, env_modes
    from ..scenario import ScenarioError, load

    out = Path(args.out) if args.out is not None else None
    suffix = out.suffix.lower() if out is not None else None
    if out is not None:
        problem = out_suffix_problem("--out", out, FORMATS)
        if problem:
            return _error(problem)
    if args.observation is not None and args.observation not in OBSERVATION_MODES:
        return _error(unknown_name("--observation mode", args.observation, OBSERVATION_MODES))
    if args.action is not None and args.action not in ACTION_MODES:
        return _error(unknown_name("--action mode", args.action, ACTION_MODES))
    if args.max_steps is not None and args.max_steps < 1:
        return _error("--max-steps must be at least 1")
    if args.fps is not None and not args.fps > 0:
        return _error("--fps must be positive")
    try:
        options = parse_policy_options(args.policy_option)
    except ValueError as exc:
        return _error(str(exc))
    if suffix == ".mp4":
        require("imageio_ffmpeg", ".mp4 output")  # MissingExtra: one line naming the extra (cli.main prints it)
    if suffix == ".csv":
        tracklog = _tracklog_module()
        if tracklog is None:
            return _error(".csv output needs marinetraffic.evaluation.tracklog (the trajectory log format), which "
                          "this installation lacks")

    try:
        policy = _policy(args.policy, args.observation, args.action, options)
    except PolicyError as exc:
        return _error(str(exc))
    try:
        scenario = load(args.scenario)
    except ScenarioError as exc:
        return _error(str(exc))

    seed = args.seed
    if seed is None:
        seeds = getattr(scenario, "eval_seeds", ())
        seed = int(seeds[0]) if seeds else 0
    observation = args.observation or policy.observation
    action = args.action or policy.action
    try:
        probe = scenario.sample(seed)
        limit = probe.max_steps if args.max_steps is None else min(args.max_steps, probe.max_steps)
        # rgb_array so that the env keeps the wakes; frames are drawn by our own Renderer (env.render is not used).
        env = MarineTrafficEnv(scenario, **{**env_modes(policy), "observation": observation, "action": action},
                               render_mode="rgb_array", trail_length=probe.max_steps + 1)
    except (ScenarioError, ValueError) as exc:
        return _error(str(exc))

    fps = args.fps or MarineTrafficEnv.metadata["render_fps"]
    caption = f"policy {_policy_label(policy, options)}  seed {seed}"
    try:
        if out is None or suffix == ".csv":
            summary = _record(env, policy, seed, limit, None, None, fps=fps, dpi=args.dpi,
                              progress=not args.no_progress, caption=caption)
            if suffix == ".csv":
                tracklog.write_tracklog(summary["record"], out)
        else:
            with atomic_path(out) as tmp:
                summary = _record(env, policy, seed, limit, suffix, tmp, fps=fps, dpi=args.dpi,
                                  progress=not args.no_progress, caption=caption)
    finally:
        env.close()

    result = outcome(summary["record"], scenario_id=scenario.id, seed=seed, spec=args.policy, policy=policy,
                     options=options)
    if args.json:
        print(json.dumps(result, indent=2, allow_nan=False))
    else:
        _print_table(result, summary, observation, action)
    for line in envelope_warnings(env.world):
        print(f"{PROG}: warning: {line}", file=sys.stderr)
    if out is not None:
        frames = summary["frames"]
        extra = f"  ({frames} frames, {fps:g} fps)" if suffix in (".gif", ".mp4") else ""
        print(f"wrote {out}{extra}", file=sys.stderr if args.json else sys.stdout)
    return 0


def _tracklog_module():
    """``marinetraffic.evaluation.tracklog`` (the trajectory log CSV), or None where it does not exist yet."""
    try:
        from ..evaluation import tracklog
    except ImportError:
        return None
    return tracklog


def _policy_label(policy, options: dict) -> str:
    given = ", ".join(f"{k}={v}" for k, v in options.items())
    return f"{policy.name}" + (f" ({given})" if given else "")


def outcome(record, *, scenario_id: str, seed: int, spec: str, policy, options: dict) -> dict:
    """The machine-readable outcome of one run (``run --json``): ``{"scenario", "seed", "policy", "agents": {NAME:
    {"end", "success", "collision", "grounding", "min_clearance_L", "steps", "time_s", "score"}},
    "traffic_contacts": []}``.  ``steps`` and ``time_s`` are the agent's own (up to its ending); traffic contacts
    (ships that are not agents touching each other) are not detected yet: the list stays empty."""
    from ..evaluation import metrics

    rows = {r.agent: r.to_dict() for r in metrics.evaluate_record(record)}
    t = record.t_s
    agents = {}
    for a in record.agents:
        row = rows[a]
        ending = record.ending(a)
        steps = int(ending["step"]) if ending.get("step") is not None else record.steps
        clearance = row.get("min_clearance_L", row.get("min_distance_L"))  # renamed in metrics version 2
        agents[a] = {"end": row["end"], "success": bool(row["success"]), "collision": bool(row["collision"]),
                     "grounding": bool(row["grounding"]), "min_clearance_L": clearance, "steps": steps,
                     "time_s": float(t[min(steps, len(t) - 1)] - t[0]), "score": row["score"]}
    return {"scenario": scenario_id, "seed": int(seed),
            "policy": {"spec": spec, "name": policy.name, "version": str(policy.version),
                       "observation": policy.observation, "action": policy.action,
                       "privileged": bool(policy.privileged), "options": dict(options)},
            "agents": agents, "traffic_contacts": []}


def _print_table(result: dict, summary: dict, observation: str, action: str) -> None:
    p = result["policy"]
    print(f"{result['scenario']}  seed {result['seed']}  policy {p['name']} v{p['version']}  "
          f"(observation {observation}, action {action})"
          + (f"  options {', '.join(f'{k}={v}' for k, v in p['options'].items())}" if p["options"] else ""))
    print(f"{summary['steps']} step(s), {summary['t_s']:.1f} s simulated")
    agents = result["agents"]
    width = max(5, *(len(a) for a in agents))
    print(f"{'agent':<{width}}  {'end':<11}  {'steps':>5}  {'time s':>7}  {'clear. L':>8}  {'score':>6}  "
          f"{'return':>9}")
    for a, row in agents.items():
        clearance = "-" if row["min_clearance_L"] is None else f"{row['min_clearance_L']:.2f}"
        print(f"{a:<{width}}  {row['end']:<11}  {row['steps']:>5}  {row['time_s']:>7.1f}  {clearance:>8}  "
              f"{row['score']:>6.1f}  {summary['return'][a]:>9.2f}")


def envelope_warnings(world) -> list[str]:
    """One line per ship that left its hull's validity envelope in the episode (first event, and how many)."""
    first: dict[int, object] = {}
    count: dict[int, int] = {}
    for e in world.envelope_events:
        first.setdefault(e.ship, e)
        count[e.ship] = count.get(e.ship, 0) + 1
    lines = []
    for ship, e in first.items():
        more = f" ({count[ship]} envelope events in all)" if count[ship] > 1 else ""
        lines.append(f"ship '{e.name}' left its hull's validity envelope at step {e.step} (t = {e.t_s:.1f} s): "
                     f"{', '.join(e.reason)}; its motion after that is outside the model's documented range{more}")
    return lines


def _record(env, policy, seed: int, limit: int, suffix: str | None, path: Path | None, *, fps: float, dpi: int,
            progress: bool, caption: str | None = None) -> dict:
    """Run one episode, recording it (an :class:`~marinetraffic.evaluation.record.EpisodeRecord`, for the outcome
    and the trajectory log) and writing frames as they come (.gif/.mp4) or a chart at the end (.png); ``suffix``
    None or ``.csv``: no picture."""
    from tqdm import tqdm

    from ..evaluation.record import _Recorder
    from ..viz.episode import Renderer, episode_chart

    observations, infos = env.reset(seed=seed)
    policy.reset(seed=seed)
    recorder = _Recorder(env)
    returns = {a: 0.0 for a in env.possible_agents}
    agent_steps = {a: 0 for a in env.possible_agents}
    ended: dict[str, str] = {}
    animated = suffix in (".gif", ".mp4")
    renderer = Renderer(human=False, dpi=dpi, caption=caption) if animated else None
    sink = _frame_sink(suffix, path, fps) if animated else None
    frames = 0
    try:
        if sink is not None:
            sink.send(renderer.draw(env))
            frames += 1
        steps = 0
        bar = None
        try:
            while env.agents and steps < limit:
                live = list(env.agents)
                actions = policy.act({a: observations[a] for a in live}, {a: infos[a] for a in live})
                commands = {a: env.rudder_command_rad(actions[a]) for a in live}
                observations, rewards, terminations, truncations, infos = env.step(actions)
                recorder.step(live, commands, rewards, infos)
                steps += 1
                for a, r in rewards.items():
                    returns[a] += float(r)
                    agent_steps[a] += 1
                    if terminations[a] or truncations[a]:
                        ended[a] = infos[a].get("end") or ("time_limit" if truncations[a] else "terminated")
                if sink is not None:
                    sink.send(renderer.draw(env, endings=ended))
                    frames += 1
                if bar is None:
                    # The bar starts after the first step, which carries the kernel compile of a cold cache (tens
                    # of seconds, announced on stderr): its rate and ETA are the steady pace of the steps after.
                    bar = tqdm(total=limit, initial=steps, desc=f"{env.scenario.id} {policy.name}", unit="step",
                               file=sys.stderr, disable=not progress, leave=False)
                else:
                    bar.update(1)
        finally:
            if bar is not None:
                bar.close()
        if sink is not None:
            sink.close_and_write()
        elif suffix == ".png":
            episode_chart(env, path, endings=ended, format="png", caption=caption)
    finally:
        if renderer is not None:
            renderer.close()
    for a in env.agents:
        ended.setdefault(a, "running")
    return {"steps": steps, "t_s": env.world.t_s, "end": ended, "return": returns, "agent_steps": agent_steps,
            "frames": frames, "record": recorder.record(policy, seed)}


class _GifSink:
    """Frames -> an animated GIF through Pillow.

    All frames share one palette, built once from the first frame plus a swatch of every colour the renderer uses
    later (control colours, faded ships, the CR gradient), and are mapped to it without dithering: a few
    milliseconds a frame instead of a fresh median-cut per frame, no colour flicker between frames, and frames held
    as 8-bit palette images rather than full RGB."""

    def __init__(self, path: Path, fps: float):
        self.path = path
        self.duration_ms = max(int(round(1000.0 / fps)), 20)  # GIF delays are in 10 ms units; browsers floor at 20
        self.images = []
        self.palette = None

    def _palette(self, frame):
        from PIL import Image

        from ..viz import colours as palette
        from ..viz import episode

        colours = [palette.cr_colour(c) for c in np.linspace(0.0, 1.0, 32)]
        for hex_colour in (*palette.CONTROL_COLOURS.values(), *palette.AGENT_COLOURS):
            rgb = np.array([int(hex_colour[i:i + 2], 16) for i in (1, 3, 5)]) / 255.0
            colours += [tuple(a * rgb + (1.0 - a) * np.ones(3)) for a in (1.0, 0.75, episode.FADED_ALPHA)]
        swatch = (np.repeat(np.array(colours)[None, :, :], 16, axis=0) * 255).astype(np.uint8)
        swatch = np.repeat(swatch, max(1, frame.shape[1] // swatch.shape[1]), axis=1)
        strip = np.full((16, frame.shape[1], 3), 255, dtype=np.uint8)
        strip[:, :swatch.shape[1]] = swatch[:, :frame.shape[1]]
        source = Image.fromarray(np.vstack([frame, strip]))
        return source.quantize(colors=255, method=Image.Quantize.FASTOCTREE)

    def send(self, frame) -> None:
        from PIL import Image

        if self.palette is None:
            self.palette = self._palette(frame)
        self.images.append(Image.fromarray(frame).quantize(palette=self.palette, dither=Image.Dither.NONE))

    def close_and_write(self) -> None:
        from ..files import atomic_path

        first, *rest = self.images
        with atomic_path(self.path) as tmp:
            first.save(tmp, format="GIF", save_all=True, append_images=rest, duration=self.duration_ms, loop=0)


class _Mp4Sink:
    """Frames -> H.264 MP4 (yuv420p, playable everywhere) streamed to the ffmpeg binary of imageio-ffmpeg."""

    def __init__(self, path: Path, fps: float):
        self.path = path
        self.fps = fps
        self.writer = None

    def send(self, frame) -> None:
        from ..extras import require

        imageio_ffmpeg = require("imageio_ffmpeg", ".mp4 output")
        if self.writer is None:
            height, width = frame.shape[:2]
            self.writer = imageio_ffmpeg.write_frames(str(self.path), (width, height), fps=self.fps,
                                                      codec="libx264", pix_fmt_out="yuv420p", quality=7,
                                                      macro_block_size=16, output_params=["-f", "mp4"])
            self.writer.send(None)  # start the generator
        self.writer.send(frame.tobytes())

    def close_and_write(self) -> None:
        if self.writer is not None:
            self.writer.close()


def _frame_sink(suffix: str, path: Path, fps: float):
    return _GifSink(path, fps) if suffix == ".gif" else _Mp4Sink(path, fps)
