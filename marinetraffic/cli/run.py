"""``marinetraffic run``: record one episode of a policy on a scenario as a picture or a video.

    marinetraffic run SCENARIO --policy NAME [--seed S] [--max-steps N] --out run.gif|run.mp4|run.png
                      [--fps F] [--observation MODE] [--action MODE] [--dpi N] [--no-progress]

The env is built with the observation and action modes the policy declares, unless overridden.  ``.png`` writes
one chart of the whole episode (full trajectories, the view fitted to them); ``.gif`` an animation through Pillow
(which comes with matplotlib); ``.mp4`` an H.264 video through ``imageio-ffmpeg`` (a wheel that ships its own
ffmpeg binary).  A progress bar goes to stderr, a summary (steps, how each agent ended, its return) to stdout.
Files are written to a temporary file beside the target and moved into place, so a failed run never leaves a
half-written file.  Exit codes: 0 done, 2 bad input (unknown scenario or policy, unsupported output, a mode the
policy cannot take, a missing optional package).
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

FORMATS = (".png", ".gif", ".mp4")


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "run", help="record one episode of a policy on a scenario (.png chart, .gif or .mp4)",
        description="Run one episode of POLICY on SCENARIO and write a chart (.png) or an animation (.gif, .mp4).")
    parser.add_argument("scenario", metavar="SCENARIO", help="a library scenario id (e.g. head-on-v1) or a YAML file")
    parser.add_argument("--policy", required=True, metavar="NAME",
                        help="a registered policy (random, hold-rudder, los-pid, ...) or module:factory")
    parser.add_argument("--seed", type=int, default=None,
                        help="episode and policy seed (default: the scenario's first evaluation seed, else 0)")
    parser.add_argument("--max-steps", type=int, default=None, metavar="N",
                        help="stop after N decision steps (default: the scenario's time limit)")
    parser.add_argument("--out", required=True, metavar="FILE", help="output file: .png, .gif or .mp4")
    parser.add_argument("--fps", type=float, default=None, help="frames per second of .gif/.mp4 (default: 8)")
    parser.add_argument("--observation", default=None, metavar="MODE",
                        help="observation mode (default: the policy's own)")
    parser.add_argument("--action", default=None, metavar="MODE", help="action mode (default: the policy's own)")
    parser.add_argument("--dpi", type=int, default=100, help="frame resolution (100: 720 x 640 px)")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    parser.set_defaults(handler=_run)


def _error(message: str) -> int:
    print(f"marinetraffic run: error: {message}", file=sys.stderr)
    return 2


def _policy(name: str, observation: str | None, action: str | None):
    """The policy, rebuilt with the requested modes when they differ from its defaults (factories such as
    ``random`` take ``observation=`` / ``action=``).  Raises PolicyError with a message for the user."""
    from ..policies import PolicyError, load_policy

    policy = load_policy(name)
    wanted = {key: value for key, value in (("observation", observation), ("action", action))
              if value is not None and value != getattr(policy, key)}
    if wanted:
        try:
            policy = load_policy(name, **wanted)
        except TypeError:
            modes = ", ".join(f"{k} {v!r}" for k, v in wanted.items())
            raise PolicyError(f"policy {name!r} declares observation {policy.observation!r} and action "
                              f"{policy.action!r} and cannot be built for {modes}") from None
    return policy


def _run(args) -> int:
    from ..envs.observations import OBSERVATION_MODES
    from ..envs.parallel import ACTION_MODES, MarineTrafficEnv
    from ..extras import require
    from ..files import atomic_path
    from ..policies import PolicyError
    from ..scenario import ScenarioError, load

    out = Path(args.out)
    suffix = out.suffix.lower()
    if suffix not in FORMATS:
        return _error(f"--out must end in one of {', '.join(FORMATS)}, got {out.name!r}")
    if not out.parent.exists():
        return _error(f"the folder of --out does not exist: {out.parent}")
    if args.observation is not None and args.observation not in OBSERVATION_MODES:
        return _error(f"--observation must be one of {', '.join(OBSERVATION_MODES)}, got {args.observation!r}")
    if args.action is not None and args.action not in ACTION_MODES:
        return _error(f"--action must be one of {', '.join(ACTION_MODES)}, got {args.action!r}")
    if args.max_steps is not None and args.max_steps < 1:
        return _error("--max-steps must be at least 1")
    if args.fps is not None and not args.fps > 0:
        return _error("--fps must be positive")
    if suffix == ".mp4":
        require("imageio_ffmpeg", ".mp4 output")  # MissingExtra: one line naming the extra (cli.main prints it)

    try:
        policy = _policy(args.policy, args.observation, args.action)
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
        env = MarineTrafficEnv(scenario, observation=observation, action=action, render_mode="rgb_array",
                               trail_length=probe.max_steps + 1)
    except (ScenarioError, ValueError) as exc:
        return _error(str(exc))

    fps = args.fps or MarineTrafficEnv.metadata["render_fps"]
    try:
        with atomic_path(out) as tmp:
            summary = _record(env, policy, seed, limit, suffix, tmp, fps=fps, dpi=args.dpi,
                              progress=not args.no_progress)
    finally:
        env.close()

    print(f"{scenario.id}  seed {seed}  policy {policy.name} v{policy.version}  "
          f"(observation {observation}, action {action})")
    print(f"{summary['steps']} step(s), {summary['t_s']:.1f} s simulated")
    width = max(5, *(len(a) for a in env.possible_agents))
    print(f"{'agent':<{width}}  {'end':<10}  {'steps':>5}  {'return':>9}")
    for a in env.possible_agents:
        print(f"{a:<{width}}  {summary['end'][a]:<10}  {summary['agent_steps'][a]:>5}  {summary['return'][a]:>9.2f}")
    for line in envelope_warnings(env.world):
        print(f"marinetraffic run: warning: {line}", file=sys.stderr)
    frames = summary["frames"]
    extra = f"  ({frames} frames, {fps:g} fps)" if suffix != ".png" else ""
    print(f"wrote {out}{extra}")
    return 0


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


def _record(env, policy, seed: int, limit: int, suffix: str, path: Path, *, fps: float, dpi: int,
            progress: bool) -> dict:
    """Run one episode, writing frames as they come (.gif/.mp4) or a chart at the end (.png)."""
    from tqdm import tqdm

    from ..viz.episode import Renderer, episode_chart

    observations, infos = env.reset(seed=seed)
    policy.reset(seed=seed)
    returns = {a: 0.0 for a in env.possible_agents}
    agent_steps = {a: 0 for a in env.possible_agents}
    ended: dict[str, str] = {}
    renderer = Renderer(human=False, dpi=dpi) if suffix != ".png" else None
    sink = _frame_sink(suffix, path, fps) if renderer is not None else None
    frames = 0
    try:
        if sink is not None:
            sink.send(renderer.draw(env))
            frames += 1
        steps = 0
        with tqdm(total=limit, desc=f"{env.scenario.id} {policy.name}", unit="step", file=sys.stderr,
                  disable=not progress, leave=False) as bar:
            while env.agents and steps < limit:
                live = {a: infos[a] for a in env.agents}
                actions = policy.act({a: observations[a] for a in env.agents}, live)
                observations, rewards, terminations, truncations, infos = env.step(actions)
                steps += 1
                for a, r in rewards.items():
                    returns[a] += float(r)
                    agent_steps[a] += 1
                    if terminations[a] or truncations[a]:
                        ended[a] = infos[a].get("end") or ("time_limit" if truncations[a] else "terminated")
                if sink is not None:
                    sink.send(renderer.draw(env, endings=ended))
                    frames += 1
                bar.update(1)
        if sink is not None:
            sink.close_and_write()
        else:
            episode_chart(env, path, endings=ended, format="png")
    finally:
        if renderer is not None:
            renderer.close()
    for a in env.agents:
        ended.setdefault(a, "running")
    return {"steps": steps, "t_s": env.world.t_s, "end": ended, "return": returns, "agent_steps": agent_steps,
            "frames": frames}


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
        for hex_colour in palette.CONTROL_COLOURS.values():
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
