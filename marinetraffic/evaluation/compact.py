"""Compact records: the evidence a public result carries, from which ``leaderboard check`` recomputes every row.

A public result ``P.S.json`` travels with ``P.S.compact`` beside it (:func:`compact_path`), written by
``marinetraffic evaluate`` and never for a held-out suite (its episodes are secret).  For every episode it keeps
the least from which the whole episode follows: the scenario and seed (the library scenario, whose content hash the
result carries, gives the initial state of every ship), the agents' rudder commands at every step (float64,
exactly as the env applied them; NaN once an agent has finished), in an action mode that commands the propeller
(``rudder+speed``, ``rudder+speed-discrete``: :data:`~marinetraffic.envs.parallel.SPEED_ACTION_MODES`) also their
propeller commands (rev/min, float64, the same NaN pattern) and the digest of the trajectory they produced
(:func:`trajectory_digest`).  ``check`` plays the commands through the simulator (:mod:`.replay`), requires the
digest, recomputes each row's metrics, verdicts and score from the replayed record and compares them with the
result's rows (:mod:`.audit`).  The result names the file and its sha256 (``compact_records``), so the two cannot
be paired with others (content-addressed).

File format (version 2): the line ``marinetraffic-compact-records\\n``, then one zlib stream holding a JSON header
(ASCII, one line), a newline, and the commands of every episode in header order.  The header's ``commands`` names
what each episode holds, in order: ``["rudder_rad"]`` or, for the speed modes, ``["rudder_rad", "rpm"]``; each is a
little-endian float64 array of shape (steps, agents), an episode's rudder commands then its rpm commands.  (Version
1, before the speed modes, had no ``commands`` field and rudder commands only; it is not read: re-evaluate.)
Deterministic: the same episodes give the same bytes.  Reading is bounded: at
most :data:`MAX_COMPACT_BYTES` on disk and :data:`MAX_INFLATED_BYTES` inflated, so a small file cannot expand
into a memory bomb; nothing in it is ever executed (no pickles).

The trajectory digest rounds to the golden rollouts' quanta (:data:`.golden.QUANTA`: 1 mm, 1e-6 rad), so that a
last-bit difference of another libm leaves it alone while any visible change of the episode moves it.
"""

from __future__ import annotations

import base64
import hashlib
import json
import math
import os
import zlib
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..files import atomic_write_bytes

MAGIC = b"marinetraffic-compact-records\n"
COMPACT_VERSION = 2
RUDDER = "rudder_rad"
RPM = "rpm"
LAYOUTS = ((RUDDER,), (RUDDER, RPM))
"""What an episode may hold, in the file's order: rudder commands alone, or rudder and propeller commands."""
SUFFIX = ".compact"
MAX_COMPACT_BYTES = 20_000_000
MAX_INFLATED_BYTES = 200_000_000
MAX_STEPS = 10_000_000
"""Bounds of what a reader accepts (the public-v2 suite's files are about 10-40 KB)."""


class CompactError(ValueError):
    """A compact-records file is missing, malformed, truncated or does not belong to its result."""


@dataclass(frozen=True)
class CompactEpisode:
    """One episode's evidence: scenario, seed, agents, their commands and the digest of the trajectory."""

    scenario_id: str
    seed: int
    agents: tuple[str, ...]
    commands_rad: np.ndarray  # (steps, agents) float64; NaN once an agent has finished
    trajectory_sha256: str
    rpm_command: np.ndarray | None = None  # (steps, agents) rev/min, the same NaN pattern; only the speed modes

    @property
    def layout(self) -> tuple[str, ...]:
        return (RUDDER,) if self.rpm_command is None else (RUDDER, RPM)

    @property
    def key(self) -> str:
        return f"{self.scenario_id}@{self.seed}"

    @property
    def steps(self) -> int:
        return int(self.commands_rad.shape[0])


@dataclass(frozen=True)
class CompactRecords:
    """Every episode of one public result, in the result's episode order, with the identity of the run."""

    policy: dict           # {"name", "version"}
    suite: dict            # {"name", "content_hash"}
    behaviour_fingerprint: str
    episodes: tuple[CompactEpisode, ...]

    def by_key(self) -> dict[str, CompactEpisode]:
        return {e.key: e for e in self.episodes}


def compact_path(result_path: str | os.PathLike) -> Path:
    """The compact-records file of a result: ``P.S.json`` -> ``P.S.compact`` in the same folder."""
    path = Path(result_path)
    return path.with_name(path.stem + SUFFIX)


def trajectory_digest(record) -> str:
    """sha256 of what an episode record shows, rounded to the golden quanta: times, every ship's position, velocity,
    heading and rudder, who is in the water, the agents' legs, their endings and the envelope events."""
    from .golden import QUANTA, _Digest

    h = _Digest()
    h.text("format", ["marinetraffic-trajectory", 1, QUANTA])
    h.text("ships", [record.names, record.agents])
    h.numbers("t", record.t_s, 1e-6)
    h.numbers("position", record.position_m, QUANTA["position_m"])
    h.numbers("velocity", record.velocity_mps, QUANTA["position_m"])
    h.numbers("heading", record.heading_rad, QUANTA["angle_rad"])
    h.numbers("rudder", record.rudder_rad, QUANTA["angle_rad"])
    h.text("active", record.active.astype(int).tolist())
    h.text("leg", record.leg.astype(int).tolist())
    h.text("endings", record.meta["endings"])
    h.text("events", record.events)
    return h.hexdigest()


def episode_of(record) -> CompactEpisode:
    """The compact evidence of a full episode record."""
    scenario = record.meta["scenario"]
    rpm = record.rpm_command
    return CompactEpisode(str(scenario["id"]), int(scenario["seed"]), tuple(record.agents),
                          np.ascontiguousarray(record.rudder_command_rad, dtype=np.float64),
                          trajectory_digest(record),
                          None if rpm is None else np.ascontiguousarray(rpm, dtype=np.float64))


def episode_to_json(episode: CompactEpisode) -> dict:
    """An episode's evidence as JSON (an evaluation checkpoint keeps it with the episode's rows): the commands as
    base64 of their float64 bytes, so that they come back exactly."""
    data = {"agents": list(episode.agents), "steps": episode.steps, "trajectory_sha256": episode.trajectory_sha256,
            "commands_b64": _b64(episode.commands_rad)}
    if episode.rpm_command is not None:
        data["rpm_b64"] = _b64(episode.rpm_command)
    return data


def _b64(array: np.ndarray) -> str:
    return base64.b64encode(array.astype("<f8").tobytes()).decode("ascii")


def episode_from_json(data: dict, scenario_id: str, seed: int) -> CompactEpisode:
    """The inverse of :func:`episode_to_json` (the checkpoint that held it was verified by its digest)."""
    agents = tuple(data["agents"])
    shape = (int(data["steps"]), len(agents))

    def array(name):
        return np.frombuffer(base64.b64decode(data[name]), dtype="<f8").reshape(shape).astype(np.float64)

    return CompactEpisode(scenario_id, int(seed), agents, array("commands_b64"), str(data["trajectory_sha256"]),
                          array("rpm_b64") if "rpm_b64" in data else None)


def to_bytes(records: CompactRecords) -> bytes:
    layouts = {e.layout for e in records.episodes}
    if len(layouts) > 1:
        raise ValueError("compact records: every episode of a result holds the same commands (one action mode)")
    layout = layouts.pop() if layouts else (RUDDER,)
    header = {"format": MAGIC.decode().strip(), "format_version": COMPACT_VERSION, "commands": list(layout),
              "policy": records.policy,
              "suite": records.suite, "behaviour_fingerprint": records.behaviour_fingerprint,
              "episodes": [{"scenario_id": e.scenario_id, "seed": e.seed, "agents": list(e.agents),
                            "steps": e.steps, "trajectory_sha256": e.trajectory_sha256} for e in records.episodes]}
    text = json.dumps(header, sort_keys=True, separators=(",", ":"), ensure_ascii=True, allow_nan=False)
    body = [text.encode("ascii"), b"\n"]
    for e in records.episodes:
        body.append(e.commands_rad.astype("<f8").tobytes())
        if e.rpm_command is not None:
            body.append(e.rpm_command.astype("<f8").tobytes())
    return MAGIC + zlib.compress(b"".join(body), 9)


def save(records: CompactRecords, path: str | os.PathLike) -> tuple[Path, str]:
    """Write atomically; return the path and the file's sha256 (what the result records)."""
    data = to_bytes(records)
    return atomic_write_bytes(Path(path), data), hashlib.sha256(data).hexdigest()


def _inflate(data: bytes, source: str) -> bytes:
    inflater = zlib.decompressobj()
    try:
        body = inflater.decompress(data, MAX_INFLATED_BYTES)
    except zlib.error as exc:
        raise CompactError(f"{source}: corrupt compressed data ({exc})") from None
    if inflater.unconsumed_tail:
        raise CompactError(f"{source}: inflates to more than {MAX_INFLATED_BYTES} bytes")
    if not inflater.eof:
        raise CompactError(f"{source}: truncated (the compressed stream does not end)")
    if inflater.unused_data:
        raise CompactError(f"{source}: trailing bytes after the compressed stream")
    return body


def _field(mapping, name: str, kind, where: str):
    value = mapping.get(name) if isinstance(mapping, dict) else None
    if not isinstance(value, kind) or isinstance(value, bool) and kind is not bool:
        raise CompactError(f"{where}: field '{name}' is missing or not a {getattr(kind, '__name__', kind)}")
    return value


def from_bytes(data: bytes, source: str = "<compact>") -> CompactRecords:
    """Parse and validate a compact-records file; :class:`CompactError` names the source and the reason."""
    if len(data) > MAX_COMPACT_BYTES:
        raise CompactError(f"{source}: too large ({len(data)} bytes; at most {MAX_COMPACT_BYTES})")
    if not data.startswith(MAGIC):
        raise CompactError(f"{source}: not a marinetraffic compact-records file")
    body = _inflate(data[len(MAGIC):], source)
    line, newline, blob = body.partition(b"\n")
    if not newline:
        raise CompactError(f"{source}: no header line")
    try:
        header = json.loads(line.decode("ascii"), parse_constant=lambda c: (_ for _ in ()).throw(ValueError(c)))
    except (UnicodeDecodeError, ValueError):
        raise CompactError(f"{source}: the header is not JSON") from None
    if isinstance(header, dict) and header.get("format") != MAGIC.decode().strip():
        raise CompactError(f"{source}: not a marinetraffic compact-records file (its header names another format)")
    if not isinstance(header, dict) or header.get("format_version") != COMPACT_VERSION:
        raise CompactError(f"{source}: compact-records format version "
                           f"{header.get('format_version') if isinstance(header, dict) else None!r}; this "
                           f"marinetraffic reads version {COMPACT_VERSION} (re-evaluate to write it)")
    policy = _field(header, "policy", dict, source)
    suite = _field(header, "suite", dict, source)
    fingerprint = _field(header, "behaviour_fingerprint", str, source)
    listed = _field(header, "episodes", list, source)
    layout = tuple(_field(header, "commands", list, source))
    if layout not in LAYOUTS:
        raise CompactError(f"{source}: field 'commands' must be one of {[list(x) for x in LAYOUTS]}")
    episodes, offset = [], 0
    for i, item in enumerate(listed):
        where = f"{source}: episodes[{i}]"
        scenario_id = _field(item, "scenario_id", str, where)
        seed = _field(item, "seed", int, where)
        agents = _field(item, "agents", list, where)
        steps = _field(item, "steps", int, where)
        digest = _field(item, "trajectory_sha256", str, where)
        if seed < 0 or not 0 < steps <= MAX_STEPS or not agents or not all(isinstance(a, str) for a in agents):
            raise CompactError(f"{where}: seed, steps or agents out of range")
        if len(set(agents)) != len(agents):
            raise CompactError(f"{where}: an agent is listed twice")
        size = steps * len(agents) * 8
        if offset + size * len(layout) > len(blob):
            raise CompactError(f"{where}: its commands run past the end of the file (truncated)")
        arrays = []
        for _ in layout:
            arrays.append(np.frombuffer(blob, dtype="<f8", count=steps * len(agents), offset=offset)
                          .reshape(steps, len(agents)).astype(np.float64))
            offset += size
        episodes.append(CompactEpisode(scenario_id, seed, tuple(agents), arrays[0], digest,
                                       arrays[1] if len(arrays) > 1 else None))
    if offset != len(blob):
        raise CompactError(f"{source}: {len(blob) - offset} bytes of commands belong to no episode")
    keys = [e.key for e in episodes]
    if len(set(keys)) != len(keys):
        raise CompactError(f"{source}: an episode is listed twice")
    return CompactRecords(policy, suite, fingerprint, tuple(episodes))


def load(path: str | os.PathLike) -> CompactRecords:
    """Read a compact-records file (a regular file, bounded in size)."""
    path = Path(path)
    try:
        if not path.is_file():
            raise CompactError(f"{path}: missing (a public result needs its compact records: re-evaluate)"
                               if not path.exists() else f"{path}: not a regular file")
        if path.stat().st_size > MAX_COMPACT_BYTES:
            raise CompactError(f"{path}: too large ({path.stat().st_size} bytes; at most {MAX_COMPACT_BYTES})")
        data = path.read_bytes()
    except OSError as exc:
        raise CompactError(f"{path}: cannot read ({exc.strerror or exc})") from None
    return from_bytes(data, str(path))


def file_sha256(path: str | os.PathLike) -> str | None:
    try:
        return hashlib.sha256(Path(path).read_bytes()).hexdigest()
    except OSError:
        return None


def commands_valid(commands: np.ndarray, max_rudder_rad: float) -> str | None:
    """Why an episode's commands cannot be what the env applied, or None: every command finite and within the
    rudder limit while the agent is live, NaN from when it has finished on (an agent never comes back)."""
    finished = np.isnan(commands)
    if np.any(np.isinf(commands)):
        return "an infinite rudder command"
    if np.any(np.abs(np.where(finished, 0.0, commands)) > max_rudder_rad * (1.0 + 1e-12)):
        return f"a rudder command beyond {math.degrees(max_rudder_rad):g} deg"
    if np.any(finished[:-1] & ~finished[1:]):
        return "an agent that finished is commanded again"
    if not (~finished).any(axis=1).all():
        return "a step in which no agent is live (the episode had ended)"
    return None


def rpm_valid(rpm: np.ndarray, commands: np.ndarray) -> str | None:
    """Why an episode's propeller commands cannot be what the env applied beside its rudder commands ``commands``
    (already valid), or None: a finite rpm for exactly the live agents of each step (the hull's range is checked
    where the hull is known, :mod:`.replay`)."""
    if rpm.shape != commands.shape:
        return f"{rpm.shape[0]} steps of rpm commands for {commands.shape[0]} steps of rudder commands"
    if np.any(np.isnan(rpm) != np.isnan(commands)):
        return "an rpm command for an agent that has finished, or none for a live agent"
    if np.any(np.isinf(rpm)):
        return "an infinite rpm command"
    return None
