"""The DQN checkpoint format: a dict of plain types and tensors written with ``torch.save`` and read with
``torch.load(..., weights_only=True)`` (no pickled code is ever executed on load).

Every checkpoint holds::

    format          "marinetraffic-dqn"          (the tag that tells ours from any other .pt file)
    format_version  2                             (see "Format versions" below)
    kind            "policy" (the network only; shipped) or "training" (everything resume needs)
    config          DQNConfig.to_dict()
    observation, observation_size, observation_names, action, action_size
    seed, episode   the run seed and the number of finished training episodes
    model           the online network's state dict
    package_version, created

and a ``training`` checkpoint adds ``target_model`` (the target network's state dict), ``optimizer``
(``torch.optim.Adam.state_dict()``), ``replay`` (the filled part of the buffer), ``rng`` (the exploration and
replay-sampling generators' states), ``counters`` (env steps, gradient steps, wall seconds) and ``history`` (the
per-episode log rows), so that a resumed run continues bit for bit.

Format versions: 2 (written now) differs from 1 in training checkpoints only: version 1 held the state of the
hand-written Adam that the trainer used before ``torch.optim.Adam``, under ``agent``.  A version-1 *policy*
checkpoint (every shipped one) reads as before, and so does the network of a version-1 training checkpoint; resuming
from one (``kind="training"``) is refused with that reason.

:func:`load_checkpoint` refuses, with the reason, anything that is not such a file: a missing or empty file, JSON,
a Stable-Baselines3 zip, a zip or pickle that is not a ``torch.save`` archive, a truncated archive, a pickle with
objects ``weights_only`` will not build, a foreign dict, a newer format version, missing fields, or weights whose
shapes do not match the stored configuration.  The checks that bound memory come first (issue 15): a regular file of
at most ``MAX_FILE_BYTES``, zip members stored and no larger than the archive, then the header and config (types,
sizes, layer widths) and the expected weight shapes, computed without building a network; tensors are
memory-mapped until then.  Only the ``paper`` action mode loads: a DQN's argmax is a discrete rudder command.
Writes are atomic (:func:`marinetraffic.files.atomic_path`), so an
interrupted save never leaves a half-written checkpoint behind.
"""

from __future__ import annotations

import datetime
import os
from dataclasses import dataclass
from pathlib import Path

from marinetraffic.confined import shown_cell
from marinetraffic.extras import require

torch = require("torch", "the DQN baseline")

from .. import torch_archive
from .config import DQNConfig
from .network import QNetwork, input_scale_for

FORMAT = "marinetraffic-dqn"
FORMAT_VERSION = 2
TORCH_ADAM_VERSION = 2  # the first format whose training checkpoints hold torch.optim.Adam's state
KIND_POLICY = "policy"
KIND_TRAINING = "training"
REQUIRED = ("format", "format_version", "kind", "config", "observation", "observation_size", "observation_names",
            "action", "action_size", "seed", "episode", "model")
TRAINING_REQUIRED = ("target_model", "optimizer", "replay", "rng", "counters", "history")
SHIPPED_DIR = Path(__file__).resolve().parent / "checkpoints"
# Bounds checked before torch reads a byte of tensor data (issue 15 items 4 and 13): a shipped policy is about
# 80 KB and a training checkpoint with a full 100 000-transition replay buffer about 10 MB.
MAX_FILE_BYTES = 256 * 1024 * 1024
MAX_OBSERVATION_SIZE = 256
MAX_LAYERS = 8
MAX_WIDTH = 4096
MAX_PARAMETERS = 16_000_000  # 64 MB of float32 weights
MAX_NAME_CHARS = 64


class CheckpointError(torch_archive.ArchiveError):
    """A file is not a usable marinetraffic DQN checkpoint; the message says why."""

    family = "DQN"


@dataclass(frozen=True)
class Checkpoint:
    path: str
    data: dict
    config: DQNConfig

    @property
    def kind(self) -> str:
        return self.data["kind"]

    @property
    def episode(self) -> int:
        return int(self.data["episode"])

    @property
    def seed(self) -> int:
        return int(self.data["seed"])

    @property
    def observation_size(self) -> int:
        return int(self.data["observation_size"])

    @property
    def action_size(self) -> int:
        return int(self.data["action_size"])

    def network(self) -> QNetwork:
        net = _network(self.config, self.observation_size, self.action_size, self.data["observation_names"])
        net.load_state_dict(self.data["model"])
        net.eval()
        return net


def _network(config: DQNConfig, obs_size: int, n_actions: int, names) -> QNetwork:
    scale = input_scale_for(names) if config.scale_observations else None
    return QNetwork(obs_size, n_actions, config.hidden, config.activation, "torch", scale)


def header(*, config: DQNConfig, kind: str, observation_size: int, observation_names, action_size: int, seed: int,
           episode: int, model_state: dict) -> dict:
    """The fields every checkpoint carries."""
    from marinetraffic import __version__

    return {"format": FORMAT, "format_version": FORMAT_VERSION, "kind": kind, "config": config.to_dict(),
            "observation": config.observation, "observation_size": int(observation_size),
            "observation_names": list(observation_names), "action": config.action, "action_size": int(action_size),
            "seed": int(seed), "episode": int(episode),
            "model": {k: v.detach().clone() for k, v in model_state.items()},
            "package_version": __version__,
            "created": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds")}


def save_checkpoint(data: dict, path: str | os.PathLike) -> Path:
    """Write atomically (:func:`..torch_archive.save`)."""
    return torch_archive.save(data, path)


def resolve(name_or_path: str | os.PathLike) -> Path:
    """A shipped checkpoint by name (``dqn-static``, ``dqn-dynamic``, ...) or a path."""
    return torch_archive.resolve(name_or_path, SHIPPED_DIR, "DQN checkpoint")


def shipped_names() -> list[str]:
    return torch_archive.shipped_names(SHIPPED_DIR)


def load_checkpoint(path: str | os.PathLike, *, kind: str | None = None) -> Checkpoint:
    """Read and validate a checkpoint (a shipped name or a path); ``kind`` requires ``policy`` or ``training``."""
    path = resolve(path)
    data = torch_archive.read(path, lambda reason: CheckpointError(path, reason), max_bytes=MAX_FILE_BYTES)
    if not isinstance(data, dict):
        raise CheckpointError(path, f"it holds a {type(data).__name__}, not a checkpoint dict")
    tag = data.get("format")
    if tag != FORMAT:
        hint = " (a bare state dict?)" if tag is None and all(isinstance(v, torch.Tensor) for v in data.values()) \
            else ""
        raise CheckpointError(path, f"its format tag is {tag!r}, expected {FORMAT!r}{hint}")
    version = data.get("format_version")
    if type(version) is not int or version < 1:
        raise CheckpointError(path, f"invalid format_version {version!r}")
    if version > FORMAT_VERSION:
        raise CheckpointError(path, f"format version {version} is newer than this code reads ({FORMAT_VERSION}); "
                                    "upgrade marinetraffic")
    missing = [k for k in REQUIRED if k not in data]
    if missing:
        raise CheckpointError(path, f"missing fields {missing}")
    if data["kind"] not in (KIND_POLICY, KIND_TRAINING):
        raise CheckpointError(path, f"unknown kind {data['kind']!r}")
    if kind is not None and data["kind"] != kind:
        raise CheckpointError(path, f"it is a {data['kind']} checkpoint, expected a {kind} checkpoint")
    if data["kind"] == KIND_TRAINING and version < TORCH_ADAM_VERSION:
        if kind == KIND_TRAINING:
            raise CheckpointError(path, f"it is a format-version-{version} training checkpoint, whose optimiser "
                                        "state is the hand-written Adam's of earlier marinetraffic versions; this "
                                        "trainer resumes only torch.optim.Adam state (format version "
                                        f"{TORCH_ADAM_VERSION} and later).  Its network still loads as a policy; "
                                        "start the run afresh to train on")
    elif data["kind"] == KIND_TRAINING:
        missing = [k for k in TRAINING_REQUIRED if k not in data]
        if missing:
            raise CheckpointError(path, f"a training checkpoint without {missing}")
    try:
        config = DQNConfig.from_dict(data["config"])
    except (TypeError, ValueError, OverflowError) as exc:
        raise CheckpointError(path, f"invalid config ({str(exc)[:200]})") from None
    _check_header(path, data, config)
    ckpt = Checkpoint(str(path), data, config)
    want = expected_shapes(config, ckpt.observation_size, ckpt.action_size)
    for field in ("model",) + (("target_model",) if data["kind"] == KIND_TRAINING and "target_model" in data
                               else ()):
        _check_weights(path, field, data[field], want)
    return ckpt


def _plain_int(value, low: int, high: int) -> bool:
    return type(value) is int and low <= value <= high


def _check_header(path: Path, data: dict, config: DQNConfig) -> None:
    """Every field that shapes the network or its behaviour, checked (and bounded) before any network is built."""
    from marinetraffic.envs.observations import OBSERVATION_MODES
    from marinetraffic.envs.parallel import ACTION_PAPER, PAPER_RUDDER_DEG

    for key, high in (("seed", 2**64), ("episode", 10**9)):
        if not _plain_int(data[key], 0, high):
            raise CheckpointError(path, f"field {key!r} must be an int in [0, {high}], got {_shown(data[key])}")
    if not _plain_int(data["observation_size"], 1, MAX_OBSERVATION_SIZE):
        raise CheckpointError(path, f"field 'observation_size' must be an int in [1, {MAX_OBSERVATION_SIZE}], got "
                                    f"{_shown(data['observation_size'])}")
    names = data["observation_names"]
    if (not isinstance(names, list) or len(names) != data["observation_size"]
            or not all(isinstance(n, str) and 0 < len(n) <= MAX_NAME_CHARS for n in names)):
        raise CheckpointError(path, "observation_names must be a list of observation_size names")
    if data["observation"] not in OBSERVATION_MODES or data["observation"] != config.observation:
        raise CheckpointError(path, f"observation mode {_shown(data['observation'])} is not the configured "
                                    f"{_shown(config.observation)} (one of {OBSERVATION_MODES})")
    # A DQN's outputs are the paper's discrete rudder commands: any other action mode would make its argmax mean
    # something else (argmax 0-4 read as 0-4 deg of rudder), so no other is accepted.
    if data["action"] != ACTION_PAPER or config.action != ACTION_PAPER:
        raise CheckpointError(path, f"action mode {_shown(data['action'])} (config {_shown(config.action)}): a DQN "
                                    f"checkpoint acts with the {ACTION_PAPER!r} discrete rudder commands only")
    if data["action_size"] != len(PAPER_RUDDER_DEG):
        raise CheckpointError(path, f"field 'action_size' must be {len(PAPER_RUDDER_DEG)} (the paper's rudder "
                                    f"commands), got {_shown(data['action_size'])}")
    if config.scale_observations:
        try:
            input_scale_for(names)
        except ValueError as exc:
            raise CheckpointError(path, str(exc)[:200]) from None


def expected_shapes(config: DQNConfig, obs_size: int, n_actions: int) -> dict[str, tuple[int, ...]]:
    """The state-dict shapes of :class:`QNetwork` for a configuration, computed without building it."""
    sizes = [obs_size, *config.hidden, n_actions]
    shapes: dict[str, tuple[int, ...]] = {}
    if config.scale_observations:
        shapes["input_scale"] = (obs_size,)
    for i, (a, b) in enumerate(zip(sizes[:-1], sizes[1:])):
        shapes[f"layers.{i}.weight"] = (b, a)
        shapes[f"layers.{i}.bias"] = (b,)
    return shapes


def _check_weights(path: Path, field: str, model, want: dict) -> None:
    if not isinstance(model, dict) or not all(isinstance(k, str) and isinstance(v, torch.Tensor)
                                              for k, v in model.items()):
        raise CheckpointError(path, f"field {field!r} is not a state dict of tensors")
    have = {k: tuple(v.shape) for k, v in model.items()}
    if want != have:
        shown = {shown_cell(k): v for k, v in list(have.items())[:12]}
        raise CheckpointError(path, f"the weights in {field!r} do not match the configured network: expected {want}, "
                                    f"got {shown}")
    for k, v in model.items():
        if v.dtype != torch.float32:
            raise CheckpointError(path, f"weight {k!r} in {field!r} is {v.dtype}, not float32")
        if not torch.isfinite(v).all():
            raise CheckpointError(path, f"weight {k!r} in {field!r} holds non-finite values")


def behaviour_fields(ckpt: Checkpoint) -> dict:
    """Everything besides the weights that changes what a checkpoint's policy does; the policy version is a digest
    of these and the weights, so that two checkpoints that act differently never share a version."""
    c = ckpt.config
    return {"action": ckpt.data["action"], "action_size": ckpt.action_size, "observation": ckpt.data["observation"],
            "observation_names": list(ckpt.data["observation_names"]), "hidden": list(c.hidden),
            "activation": c.activation, "scale_observations": c.scale_observations}


def _shown(value) -> str:
    return shown_cell(repr(value), 60)
