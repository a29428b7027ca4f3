"""The PPO checkpoint format: a dict of plain types and tensors written with ``torch.save`` (atomically) and read
with ``torch.load(..., weights_only=True)`` (no pickled code runs on load).

Every checkpoint holds::

    format "marinetraffic-ppo", format_version 1, kind "policy" | "training"
    config          PPOConfig.to_dict() (network widths, hyper-parameters, the mixture)
    observation, observation_size, observation_names, action, action_size (ACTION_SIZES: "continuous-normalised"
                    1, the rudder fraction; "rudder+speed" 2, and the speed fraction)
    seed, iteration, env_steps
    model           the ActorCritic state dict
    obs_rms         the observation normaliser {mean, var, count}
    package_version, created

A network trained with observation options (``--rays K``) also holds ``observation_options`` (``{"rays": K}``: the
env options its policy declares, :data:`marinetraffic.policies.OBSERVATION_OPTIONS`); one without holds no such key.
A network trained with the course-keeping prior (``--steering-prior``) holds ``steering_prior`` (``{limit, kp,
kd_nd}``, and ``gate_near`` and ``gate_far`` when gated; :mod:`.steering_prior`), which its policy adds to the rudder;
one without holds no such key.
A ``training`` checkpoint adds ``optimizer`` (Adam's state), ``reward_rms`` (the return normaliser), ``counters``
(wall and CPU seconds, restarts) and ``history`` (the per-iteration log rows), what ``--resume`` needs.

:func:`load_checkpoint` refuses, with the reason, anything else: a missing, empty, oversized or non-regular file,
something that is not a ``torch.save`` zip archive (JSON, a bare pickle, a truncated zip), a file ``weights_only``
will not read, another format (a DQN checkpoint names itself), a newer version, missing fields, or weights whose
shapes do not fit the stored configuration, or observation options that are not ones (or rays the observation
names do not hold).
"""

from __future__ import annotations

import datetime
import math
import os
from dataclasses import MISSING, dataclass, fields
from pathlib import Path

from marinetraffic.extras import require

torch = require("torch", "the PPO baseline")

from .. import torch_archive
from .network import ActorCritic, RunningMeanStd, expected_shapes
from .steering_prior import CONFIG_FIELDS as PRIOR_CONFIG_FIELDS, SteeringPrior

FORMAT = "marinetraffic-ppo"
FORMAT_VERSION = 1
KIND_POLICY = "policy"
KIND_TRAINING = "training"
REQUIRED = ("format", "format_version", "kind", "config", "observation", "observation_size", "observation_names",
            "action", "action_size", "seed", "iteration", "env_steps", "model", "obs_rms")
TRAINING_REQUIRED = ("optimizer", "reward_rms", "counters", "history")
SHIPPED_DIR = Path(__file__).resolve().parent / "checkpoints"
MAX_FILE_BYTES = 64 * 1024 * 1024
MAX_OBSERVATION_SIZE = 512
MAX_LAYERS = 6
MAX_WIDTH = 2048
ACTION_SIZES = {"continuous-normalised": 1, "rudder+speed": 2}
"""The env action modes a PPO network may command, with the size of its action (the rudder fraction; and the
speed fraction)."""


class CheckpointError(torch_archive.ArchiveError):
    """A file is not a usable marinetraffic PPO checkpoint; the message says why."""

    family = "PPO"


@dataclass(frozen=True)
class Checkpoint:
    path: str
    data: dict

    @property
    def kind(self) -> str:
        return self.data["kind"]

    @property
    def hidden(self) -> tuple[int, ...]:
        return tuple(int(h) for h in self.data["config"]["hidden"])

    @property
    def observation_size(self) -> int:
        return int(self.data["observation_size"])

    @property
    def action_size(self) -> int:
        return int(self.data["action_size"])

    @property
    def observation_options(self) -> dict:
        """The env's observation options the network was trained with (empty: none)."""
        return dict(self.data.get("observation_options", {}))

    @property
    def steering_prior(self) -> SteeringPrior | None:
        """The course-keeping prior the network was trained over (None: none)."""
        stored = self.data.get("steering_prior")
        return None if stored is None else SteeringPrior.from_dict(stored)

    def network(self) -> ActorCritic:
        net = ActorCritic(self.observation_size, self.action_size, self.hidden)
        net.load_state_dict(self.data["model"])
        net.eval()
        return net

    def normaliser(self) -> RunningMeanStd:
        rms = RunningMeanStd(self.observation_size)
        rms.load_state_dict(self.data["obs_rms"])
        return rms


def save_checkpoint(data: dict, path: str | os.PathLike) -> Path:
    """Write atomically (:func:`..torch_archive.save`): an interrupted save leaves the old file."""
    return torch_archive.save(data, path)


def stamp() -> dict:
    from marinetraffic import __version__

    return {"format": FORMAT, "format_version": FORMAT_VERSION, "package_version": __version__,
            "created": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds")}


def resolve(name_or_path: str | os.PathLike) -> Path:
    """A shipped checkpoint by name (``ppo``) or a path."""
    return torch_archive.resolve(name_or_path, SHIPPED_DIR, "PPO checkpoint")


def _check_header(path: Path, data, kind: str | None) -> None:
    if not isinstance(data, dict):
        raise CheckpointError(path, f"it holds a {type(data).__name__}, not a checkpoint dict")
    tag = data.get("format")
    if tag != FORMAT:
        shown = tag if isinstance(tag, str) and len(tag) <= 40 else type(tag).__name__
        raise CheckpointError(path, f"its format is {shown!r}, not {FORMAT!r}")
    version = data.get("format_version")
    if type(version) is not int or not 1 <= version <= FORMAT_VERSION:
        raise CheckpointError(path, f"format version {version!r} is not one this package reads (1..{FORMAT_VERSION})")
    missing = [k for k in REQUIRED if k not in data]
    if data.get("kind") == KIND_TRAINING:
        missing += [k for k in TRAINING_REQUIRED if k not in data]
    if missing:
        raise CheckpointError(path, f"fields missing: {', '.join(missing)}")
    if data["kind"] not in (KIND_POLICY, KIND_TRAINING):
        raise CheckpointError(path, f"kind must be {KIND_POLICY!r} or {KIND_TRAINING!r}")
    if kind == KIND_TRAINING and data["kind"] != KIND_TRAINING:
        raise CheckpointError(path, "it is a policy checkpoint; resuming needs the training checkpoint (last.pt)")
    obs_size, action_size = data["observation_size"], data["action_size"]
    if type(obs_size) is not int or not 1 <= obs_size <= MAX_OBSERVATION_SIZE:
        raise CheckpointError(path, f"observation_size must be an integer in 1..{MAX_OBSERVATION_SIZE}")
    if type(action_size) is not int or action_size not in (1, 2):
        raise CheckpointError(path, "action_size must be 1 or 2")
    if data["action"] not in ACTION_SIZES:
        raise CheckpointError(path, f"action must be one of {', '.join(ACTION_SIZES)}")
    if ACTION_SIZES[data["action"]] != action_size:
        raise CheckpointError(path, f"action_size {action_size} does not fit the action {data['action']!r} "
                                    f"({ACTION_SIZES[data['action']]})")
    names = data["observation_names"]
    if not isinstance(names, list) or len(names) != obs_size or not all(isinstance(n, str) for n in names):
        raise CheckpointError(path, "observation_names must list one name per observation value")
    _check_observation_options(path, data.get("observation_options", {}), names)
    config = data["config"]
    _check_steering_prior(path, data.get("steering_prior"), config)
    hidden = config.get("hidden") if isinstance(config, dict) else None
    if (not isinstance(hidden, list) or not 1 <= len(hidden) <= MAX_LAYERS
            or not all(type(h) is int and 1 <= h <= MAX_WIDTH for h in hidden)):
        raise CheckpointError(path, f"config.hidden must list 1..{MAX_LAYERS} layer widths in 1..{MAX_WIDTH}")
    model = data["model"]
    if not isinstance(model, dict):
        raise CheckpointError(path, "model is not a state dict")
    expected = expected_shapes(obs_size, action_size, tuple(hidden))
    if set(model) != set(expected):
        raise CheckpointError(path, "its model's parameter names do not match an ActorCritic of its config")
    for key, shape in expected.items():
        tensor = model[key]
        if not isinstance(tensor, torch.Tensor) or tuple(tensor.shape) != shape:
            raise CheckpointError(path, f"model.{key} must be a tensor of shape {shape}")
        if not torch.isfinite(tensor).all():
            raise CheckpointError(path, f"model.{key} holds non-finite weights")
    rms = data["obs_rms"]
    if (not isinstance(rms, dict) or not all(isinstance(rms.get(k), torch.Tensor) for k in ("mean", "var"))
            or tuple(rms["mean"].shape) != (obs_size,) or tuple(rms["var"].shape) != (obs_size,)
            or not isinstance(rms.get("count"), float) or not math.isfinite(rms["count"]) or rms["count"] <= 0
            or not torch.isfinite(rms["mean"]).all() or not torch.isfinite(rms["var"]).all()
            or bool((rms["var"] < 0).any())):
        raise CheckpointError(path, f"obs_rms must hold finite mean and var of shape ({obs_size},) and a count > 0")


def _check_observation_options(path: Path, options, names: list) -> None:
    from marinetraffic.policies import OBSERVATION_OPTIONS, unknown_observation_options

    if not isinstance(options, dict):
        raise CheckpointError(path, "observation_options must be a dict of env options")
    unknown = unknown_observation_options(options)
    if unknown:
        shown = unknown[0] if len(unknown[0]) <= 40 else "a long name"
        raise CheckpointError(path, f"observation_options names {shown!r}, which is not an observation option "
                                    f"({', '.join(OBSERVATION_OPTIONS)})")
    for key, value in options.items():
        if type(value) not in (int, float, bool, str) or isinstance(value, str) and len(value) > 40:
            raise CheckpointError(path, f"observation_options.{key} must be a number, a flag or a short name")
    rays = options.get("rays", 0)
    if type(rays) is not int or rays < 0:
        raise CheckpointError(path, "observation_options.rays must be a whole number >= 0")
    if [n for n in names if n.startswith("ray")] != [f"ray{i}" for i in range(rays)]:
        if not rays:
            raise CheckpointError(path, "the observation names hold rays, but observation_options declares none")
        raise CheckpointError(path, f"observation_options.rays is {rays}, but the observation names' rays are not "
                                    f"ray0..ray{rays - 1}")


def _check_steering_prior(path: Path, stored, config) -> None:
    """The stored prior must be one, and the one the stored config trained with (its ``prior_*`` fields)."""
    prior = None
    if stored is not None:
        try:
            prior = SteeringPrior.from_dict(stored)
        except (ValueError, TypeError) as exc:
            raise CheckpointError(path, f"its steering_prior is not one: {str(exc)[:120]}") from None
    config = config if isinstance(config, dict) else {}
    # a config from before a field existed trained with its default (the prior's; no limit: no prior)
    defaults = {f.name: 0.0 if f.default is MISSING else f.default for f in fields(SteeringPrior)}
    trained = {key: config.get(field, defaults[key]) for key, field in PRIOR_CONFIG_FIELDS.items()}
    if prior is None:
        if trained["limit"] != 0.0:
            raise CheckpointError(path, f"it stores no steering_prior, but its config trained with one "
                                        f"(prior_limit {trained['limit']!r:.20})")
        return
    for key, field in PRIOR_CONFIG_FIELDS.items():
        if trained[key] != getattr(prior, key):
            raise CheckpointError(path, f"its steering_prior ({key} {getattr(prior, key)}) is not the one its "
                                        f"config trained with ({field} {trained[key]!r:.20})")


def load_checkpoint(path: str | os.PathLike, *, kind: str | None = None) -> Checkpoint:
    """Read and check a checkpoint (a shipped name or a path); ``kind="training"`` also asks for resume state."""
    try:
        path = resolve(path)
    except FileNotFoundError as exc:
        raise CheckpointError(path, str(exc)) from None
    data = torch_archive.read(path, lambda reason: CheckpointError(path, reason), max_bytes=MAX_FILE_BYTES)
    _check_header(path, data, kind)
    return Checkpoint(str(path), data)
