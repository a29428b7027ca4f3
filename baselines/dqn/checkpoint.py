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
shapes do not match the stored configuration.  Writes are atomic (:func:`marinetraffic.files.atomic_path`), so an
interrupted save never leaves a half-written checkpoint behind.
"""

from __future__ import annotations

import datetime
import os
import pickle
import zipfile
from dataclasses import dataclass
from pathlib import Path

from marinetraffic.extras import require
from marinetraffic.files import atomic_path

torch = require("torch", "the DQN baseline")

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


class CheckpointError(ValueError):
    """A file is not a valid marinetraffic DQN checkpoint; the message says why."""

    def __init__(self, path, reason: str):
        self.path, self.reason = str(path), reason
        super().__init__(f"{path}: not a usable marinetraffic DQN checkpoint: {reason}")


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
    """Write atomically (:func:`marinetraffic.files.atomic_path`)."""
    path = Path(path)
    with atomic_path(path) as tmp:
        torch.save(data, tmp)
    return path


def resolve(name_or_path: str | os.PathLike) -> Path:
    """A shipped checkpoint by name (``dqn-static``, ``dqn-dynamic``, ...) or a path."""
    text = str(name_or_path)
    shipped = SHIPPED_DIR / f"{text}.pt"
    if os.sep not in text and "/" not in text and not text.endswith(".pt") and shipped.exists():
        return shipped
    path = Path(text).expanduser()
    if path.exists():
        return path
    names = ", ".join(shipped_names()) or "none"
    raise FileNotFoundError(f"no DQN checkpoint {text!r}: neither a file nor a shipped checkpoint (shipped: {names})")


def shipped_names() -> list[str]:
    return sorted(p.stem for p in SHIPPED_DIR.glob("*.pt"))


def _sniff(path: Path) -> None:
    """Refuse by content what torch.load would refuse with an obscure message."""
    size = path.stat().st_size
    if size == 0:
        raise CheckpointError(path, "the file is empty")
    with open(path, "rb") as fh:
        head = fh.read(64)
    stripped = head.lstrip()
    if stripped[:1] in (b"{", b"["):
        raise CheckpointError(path, "it is a JSON document, not a torch.save archive")
    if head[:4] != b"PK\x03\x04":
        if head[:1] == b"\x80":
            raise CheckpointError(path, "it is a bare pickle (or a legacy torch file), not a torch.save zip archive")
        raise CheckpointError(path, f"it is not a torch.save zip archive (starts with {head[:8]!r})")
    try:
        with zipfile.ZipFile(path) as zf:
            names = zf.namelist()
            bad = zf.testzip()
    except zipfile.BadZipFile as exc:
        raise CheckpointError(path, f"the zip archive is truncated or corrupt ({exc})") from None
    if bad is not None:
        raise CheckpointError(path, f"the zip archive is corrupt (member {bad!r} fails its CRC check)")
    if "_stable_baselines3_version" in names or ("policy.pth" in names and "data" in names):
        raise CheckpointError(path, "it is a Stable-Baselines3 model zip; load it with stable_baselines3, "
                                    "or train a marinetraffic DQN")
    if not any(n.endswith("/data.pkl") or n == "data.pkl" for n in names):
        raise CheckpointError(path, "it is a zip archive but not one written by torch.save (no data.pkl)")


def load_checkpoint(path: str | os.PathLike, *, kind: str | None = None) -> Checkpoint:
    """Read and validate a checkpoint (a shipped name or a path); ``kind`` requires ``policy`` or ``training``."""
    path = resolve(path)
    if path.is_dir():
        raise CheckpointError(path, "it is a directory")
    _sniff(path)
    try:
        data = torch.load(path, map_location="cpu", weights_only=True)
    except pickle.UnpicklingError as exc:
        first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise CheckpointError(path, f"it holds objects that weights_only loading refuses to build ({first})") \
            from None
    except (RuntimeError, EOFError, OSError, ValueError, zipfile.BadZipFile) as exc:
        raise CheckpointError(path, f"torch cannot read it ({type(exc).__name__}: {exc})") from None
    if not isinstance(data, dict):
        raise CheckpointError(path, f"it holds a {type(data).__name__}, not a checkpoint dict")
    tag = data.get("format")
    if tag != FORMAT:
        hint = " (a bare state dict?)" if tag is None and all(isinstance(v, torch.Tensor) for v in data.values()) \
            else ""
        raise CheckpointError(path, f"its format tag is {tag!r}, expected {FORMAT!r}{hint}")
    version = data.get("format_version")
    if not isinstance(version, int) or version < 1:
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
    except (TypeError, ValueError) as exc:
        raise CheckpointError(path, f"invalid config ({exc})") from None
    for key in ("observation_size", "action_size", "seed", "episode"):
        if not isinstance(data[key], int) or data[key] < 0:
            raise CheckpointError(path, f"field {key!r} must be a non-negative int, got {data[key]!r}")
    if len(data["observation_names"]) != data["observation_size"]:
        raise CheckpointError(path, "observation_names and observation_size disagree")
    ckpt = Checkpoint(str(path), data, config)
    model = data["model"]
    if not isinstance(model, dict) or not all(isinstance(v, torch.Tensor) for v in model.values()):
        raise CheckpointError(path, "field 'model' is not a state dict of tensors")
    try:
        expected = _network(config, ckpt.observation_size, ckpt.action_size, data["observation_names"])
    except ValueError as exc:
        raise CheckpointError(path, str(exc)) from None
    want = {k: tuple(v.shape) for k, v in expected.state_dict().items()}
    have = {k: tuple(v.shape) for k, v in model.items()}
    if want != have:
        raise CheckpointError(path, f"the weights do not match the configured network: expected {want}, got {have}")
    for k, v in model.items():
        if not torch.isfinite(v).all():
            raise CheckpointError(path, f"weight {k!r} holds non-finite values")
    return ckpt
