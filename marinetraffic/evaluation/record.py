"""Episode records: every evaluated episode keeps all ships' trajectories, commands and events, so that any score
can be audited and re-computed without running the policy again.

A record is written as a compressed ``.npz`` (numpy arrays plus one JSON metadata string; no pickles, so loading a
record never runs code).  :func:`run_episode` plays one episode of a policy on a scenario seed and returns its
record.

Arrays (T = steps taken, N = vessels, A = agents, all SI / radians, x north / y east):

========================  ===============  ===========================================================
``t_s``                   (T+1,)           time of each sample (sample 0 = after reset)
``position_m``            (T+1, N, 2)      midship positions
``velocity_mps``          (T+1, N, 2)      velocities over ground
``heading_rad``           (T+1, N)         headings
``rudder_rad``            (T+1, N)         actual rudder angles (NaN for kinematic ships)
``rudder_command_rad``    (T, A)           the agents' rudder commands over each step (NaN once finished)
``rpm_command``           (T, A)           the agents' propeller commands (rev/min) over each step (NaN once
                                           finished); only in an action mode that commands the propeller
                                           (``rudder+speed``, ``rudder+speed-discrete``), None and absent otherwise
``active``                (T+1, N)         ship still in the water
``leg``                   (T+1, A)         index of each agent's current leg
``routes_m``              (A, K, 2)        each agent's route, row 0 = its start, padded with the last point
``route_len``             (A,)             valid rows of ``routes_m``
``reward``                (T, A)           rewards (NaN once finished)
``circles``               (S, 3)           static circles (x, y, radius)
``polygon_vertices_m``    (P, 2) + ``polygon_offsets`` (n+1,): static polygons and land, stacked
========================  ===============  ===========================================================

Metadata: scenario id, family, content hash and seed; policy name, version and whether it is privileged; the
vessels' names, controls, types, lengths, beams, sizes and design speeds; the static bodies' names; the agents;
each agent's ending (``goal``, ``collision``, ``wandering``, ``time_limit``), the step it ended at, and collisions
with what; the record format version.  Optional keys (absent in records written before them, so version 1
still reads every record): ``events``, the episode's envelope events in order (``{"type": "envelope", "ship":
name, "reason": [...], "code": int, "step": k, "t_s": t}``, :class:`marinetraffic.sim.world.EnvelopeEvent`: a ship
whose manoeuvring model ran outside its documented validity envelope) and traffic-contact events (``{"type":
"traffic-contact", "ships": [a, b], "scenario_fault": bool, "step": k, "t_s": t}``,
:class:`marinetraffic.sim.traffic.TrafficContact`: two scripted ships started touching), ordered by step;
``scenario_fault`` (true, present only when so): a ship that was meant to avoid took part in a traffic contact;
and ``environment``, the scenario's weather (``wind``: speed m/s, from rad, gusts, seed; ``waves``: hs m, tp s,
from rad, seed), absent in calm water.
"""

from __future__ import annotations

import io
import json
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..files import atomic_write_bytes
from ..scenario.compiled import static_body_names

RECORD_FORMAT = "marinetraffic-episode"
RECORD_VERSION = 1

_ARRAYS = ("t_s", "position_m", "velocity_mps", "heading_rad", "rudder_rad", "rudder_command_rad", "active", "leg",
           "routes_m", "route_len", "reward", "circles", "polygon_vertices_m", "polygon_offsets")
_OPTIONAL_ARRAYS = ("rpm_command",)
"""Written only when there is one (records of the rudder-only modes stay as they were, version 1 reads both)."""


class RecordError(ValueError):
    """An episode record file is malformed, truncated or not a marinetraffic record."""


@dataclass(frozen=True)
class EpisodeRecord:
    """One episode, complete enough to recompute every metric.  See the module docstring for the arrays."""

    meta: dict[str, Any]
    t_s: np.ndarray
    position_m: np.ndarray
    velocity_mps: np.ndarray
    heading_rad: np.ndarray
    rudder_rad: np.ndarray
    rudder_command_rad: np.ndarray
    active: np.ndarray
    leg: np.ndarray
    routes_m: np.ndarray
    route_len: np.ndarray
    reward: np.ndarray
    circles: np.ndarray
    polygon_vertices_m: np.ndarray
    polygon_offsets: np.ndarray
    rpm_command: np.ndarray | None = None
    _cache: dict = field(default_factory=dict, repr=False, compare=False)

    # ---- convenient views -------------------------------------------------------------------------------------

    @property
    def names(self) -> list[str]:
        return self.meta["vessels"]["names"]

    @property
    def agents(self) -> list[str]:
        return self.meta["agents"]

    def vessel_index(self, name: str) -> int:
        return self.names.index(name)

    def agent_index(self, name: str) -> int:
        return self.agents.index(name)

    @property
    def steps(self) -> int:
        return int(self.t_s.shape[0] - 1)

    @property
    def polygons(self) -> list[np.ndarray]:
        off = self.polygon_offsets
        return [self.polygon_vertices_m[off[i]:off[i + 1]] for i in range(len(off) - 1)]

    def cached(self, key: str, compute):
        """``compute(self)``, computed once per record and ``key`` and kept with it (the tables that several metrics
        derive from one record, e.g. :func:`.clearance.clearances`)."""
        if key not in self._cache:
            self._cache[key] = compute(self)
        return self._cache[key]

    @property
    def static_names(self) -> list[str]:
        """Names of the static bodies, ``circles`` then ``polygons`` (obstacles, then land), as the env names them
        (:func:`~marinetraffic.scenario.compiled.static_body_names`).  A record that does not carry them (built by
        :func:`.metrics.record_from_tracks`, or written before records kept them) gets the unnamed form."""
        names = self.meta.get("static_names")
        if names is None:
            names = static_body_names([""] * self.circles.shape[0], [""] * (len(self.polygon_offsets) - 1))
        return list(names)

    @property
    def events(self) -> list[dict]:
        """The episode's envelope and traffic-contact events (module docstring), in order; empty for records
        without any."""
        return list(self.meta.get("events", ()))

    @property
    def traffic_contacts(self) -> list[dict]:
        """The episode's traffic-contact events (two scripted ships touching, :class:`marinetraffic.sim.traffic.
        TrafficContact`), in order."""
        return [e for e in self.events if e.get("type") == "traffic-contact"]

    @property
    def scenario_fault(self) -> bool:
        """Whether a ship that was meant to avoid took part in a traffic contact: the episode measures the
        scenario, not the policy (:mod:`marinetraffic.sim.traffic`)."""
        return bool(self.meta.get("scenario_fault", False))

    def ending(self, agent: str) -> dict[str, Any]:
        """``{"end": ..., "step": ..., "collisions": [...]}`` of one agent."""
        return self.meta["endings"][agent]

    def route(self, agent: str) -> np.ndarray:
        a = self.agent_index(agent)
        return self.routes_m[a, :self.route_len[a]]

    # ---- files ------------------------------------------------------------------------------------------------

    def to_bytes(self) -> bytes:
        buffer = io.BytesIO()
        meta = dict(self.meta, format=RECORD_FORMAT, format_version=RECORD_VERSION)
        np.savez_compressed(buffer, meta=np.array(json.dumps(meta, sort_keys=True)),
                            **{name: getattr(self, name) for name in _ARRAYS},
                            **{name: getattr(self, name) for name in _OPTIONAL_ARRAYS
                               if getattr(self, name) is not None})
        return buffer.getvalue()

    def save(self, path: str | os.PathLike) -> Path:
        """Write atomically (temporary file in the same folder, then rename)."""
        return atomic_write_bytes(Path(path), self.to_bytes())

    @staticmethod
    def from_bytes(data: bytes, source: str = "<bytes>") -> "EpisodeRecord":
        try:
            with np.load(io.BytesIO(data), allow_pickle=False) as npz:
                files = set(npz.files)
                missing = [name for name in ("meta",) + _ARRAYS if name not in files]
                if missing:
                    raise RecordError(f"{source}: not a marinetraffic episode record (missing {missing})")
                meta = json.loads(str(npz["meta"]))
                arrays = {name: npz[name] for name in _ARRAYS + _OPTIONAL_ARRAYS if name in files}
        except RecordError:
            raise
        except Exception as exc:  # zipfile, numpy and json errors all mean the same thing to the caller
            raise RecordError(f"{source}: unreadable episode record ({type(exc).__name__}: {exc})") from None
        if meta.get("format") != RECORD_FORMAT:
            raise RecordError(f"{source}: not a marinetraffic episode record (format {meta.get('format')!r})")
        if meta.get("format_version") != RECORD_VERSION:
            raise RecordError(f"{source}: record format version {meta.get('format_version')!r}, this marinetraffic "
                              f"reads version {RECORD_VERSION}")
        record = EpisodeRecord(meta=meta, **arrays)
        record.validate(source)
        return record

    @staticmethod
    def load(path: str | os.PathLike) -> "EpisodeRecord":
        path = Path(path)
        try:
            data = path.read_bytes()
        except OSError as exc:
            raise RecordError(f"{path}: cannot read ({exc.strerror})") from None
        return EpisodeRecord.from_bytes(data, str(path))

    def validate(self, source: str = "<record>") -> None:
        """Check the arrays' shapes against each other; raise :class:`RecordError` naming the first mismatch."""
        t1 = self.t_s.shape[0]
        n = len(self.names)
        a = len(self.agents)
        expected = {"position_m": (t1, n, 2), "velocity_mps": (t1, n, 2), "heading_rad": (t1, n),
                    "rudder_rad": (t1, n), "rudder_command_rad": (t1 - 1, a), "active": (t1, n), "leg": (t1, a),
                    "reward": (t1 - 1, a), "route_len": (a,)}
        if self.rpm_command is not None:
            expected["rpm_command"] = (t1 - 1, a)
        for name, shape in expected.items():
            if getattr(self, name).shape != shape:
                raise RecordError(f"{source}: {name} has shape {getattr(self, name).shape}, expected {shape}")
        if t1 < 1:
            raise RecordError(f"{source}: an episode record needs at least the initial sample")
        n_static = self.circles.shape[0] + len(self.polygon_offsets) - 1
        if len(self.static_names) != n_static:
            raise RecordError(f"{source}: {len(self.static_names)} static body names for {n_static} static bodies")
        if set(self.meta.get("endings", {})) != set(self.agents):
            raise RecordError(f"{source}: endings do not name every agent")


class _Recorder:
    """Collects the arrays of one episode while it is played."""

    def __init__(self, env):
        self.env = env
        w = env.world
        self.n = w.n
        self.agents = list(env.possible_agents)
        self.samples: dict[str, list] = {k: [] for k in ("t_s", "position_m", "velocity_mps", "heading_rad",
                                                         "rudder_rad", "active", "leg")}
        self.commands: list[np.ndarray] = []
        self.rpm: list[np.ndarray] | None = [] if env.agent_rpm_command is not None else None
        self.rewards: list[np.ndarray] = []
        self.endings = {a: {"end": None, "step": None, "collisions": []} for a in self.agents}
        self.sample()

    def sample(self) -> None:
        snap = self.env.snapshot()
        s = self.samples
        s["t_s"].append(snap.t_s)
        s["position_m"].append(snap.position_m)
        s["velocity_mps"].append(snap.velocity_mps)
        s["heading_rad"].append(snap.heading_rad)
        s["rudder_rad"].append(snap.rudder_rad)
        s["active"].append(snap.active)
        s["leg"].append(snap.route_leg)
        self.last = snap

    def step(self, live: list[str], commands_rad: dict[str, float], rewards: dict, infos: dict) -> None:
        a_index = {a: k for k, a in enumerate(self.agents)}
        command = np.full(len(self.agents), np.nan)
        reward = np.full(len(self.agents), np.nan)
        for a in live:
            command[a_index[a]] = commands_rad[a]
            reward[a_index[a]] = rewards[a]
            info = infos[a]
            if info["end"] is not None:
                self.endings[a] = {"end": info["end"], "step": int(info["step"]),
                                   "collisions": [e for e in info["events"] if e["type"] == "collision"]}
        self.commands.append(command)
        if self.rpm is not None:
            held = self.env.agent_rpm_command
            rpm = np.full(len(self.agents), np.nan)
            for a in live:
                rpm[a_index[a]] = held[a_index[a]]
            self.rpm.append(rpm)
        self.rewards.append(reward)
        self.sample()

    def record(self, policy, seed: int) -> EpisodeRecord:
        """The :class:`EpisodeRecord` of the steps seen so far (metadata included)."""
        return _record_of(self, policy, seed)

    def finish(self, meta: dict) -> EpisodeRecord:
        env = self.env
        inst = env.instance
        s = self.samples
        polys = [p.vertices_m for p in inst.polygons] + [p.vertices_m for p in inst.land]
        offsets = np.zeros(len(polys) + 1, dtype=np.int64)
        offsets[1:] = np.cumsum([len(p) for p in polys]) if polys else []
        a = len(self.agents)
        return EpisodeRecord(
            meta=meta,
            t_s=np.array(s["t_s"]),
            position_m=np.array(s["position_m"]),
            velocity_mps=np.array(s["velocity_mps"]),
            heading_rad=np.array(s["heading_rad"]),
            rudder_rad=np.array(s["rudder_rad"]),
            rudder_command_rad=np.array(self.commands).reshape(-1, a),
            active=np.array(s["active"]),
            leg=np.array(s["leg"], dtype=np.int64),
            routes_m=np.array(self.last.routes_m),
            route_len=np.array(self.last.route_len),
            reward=np.array(self.rewards).reshape(-1, a),
            circles=np.array([(c.x_m, c.y_m, c.radius_m) for c in inst.circles]).reshape(-1, 3),
            polygon_vertices_m=np.concatenate(polys).reshape(-1, 2) if polys else np.zeros((0, 2)),
            polygon_offsets=offsets,
            rpm_command=None if self.rpm is None else np.array(self.rpm).reshape(-1, a),
        )


def run_episode(scenario, policy, seed: int, *, env_options: dict | None = None) -> EpisodeRecord:
    """Play one episode of ``policy`` (a :class:`~marinetraffic.policies.Policy`) on ``scenario`` (id, path or
    loaded scenario) from ``seed`` and return its record.  The env is built with the policy's declared modes and
    observation options (:func:`marinetraffic.policies.env_modes`)."""
    from ..envs.parallel import MarineTrafficEnv
    from ..policies import env_modes

    options = env_modes(policy)
    options.update(env_options or {})
    env = MarineTrafficEnv(scenario, **options)
    observations, infos = env.reset(seed=int(seed))
    policy.reset(int(seed))
    recorder = _Recorder(env)
    while env.agents:
        live = list(env.agents)
        actions = policy.act(observations, infos)
        commands = {a: env.rudder_command_rad(actions[a]) for a in live}
        observations, rewards, terminations, truncations, infos = env.step(actions)
        recorder.step(live, commands, rewards, infos)
    return recorder.record(policy, seed)


def _record_of(recorder: "_Recorder", policy, seed: int) -> EpisodeRecord:
    """The record of the episode ``recorder`` followed (played by ``policy`` from ``seed``): its arrays and
    metadata.  Shared by :func:`run_episode` and ``marinetraffic run``, which plays its own loop for the frames."""
    from ..policies import observation_options

    env = recorder.env
    inst = env.instance
    w = env.world
    meta = {
        "scenario": {"id": inst.id, "family": inst.family, "content_hash": inst.content_hash, "seed": int(seed),
                     "instance_seed": inst.seed, "dt_s": inst.dt_s, "max_steps": inst.termination.max_steps,
                     "reference_length_m": inst.reference_length_m, "reference_speed_mps": inst.reference_speed_mps,
                     "success_radius_m": inst.termination.success_radius_m},
        "policy": {"name": policy.name, "version": str(policy.version), "privileged": bool(policy.privileged),
                   "observation": policy.observation, "action": policy.action,
                   # only when declared, so that the records of every other policy stay as they were
                   **({"observation_options": options} if (options := observation_options(policy)) else {})},
        "vessels": {"names": list(w.names), "controls": list(w.controls),
                    "types": [v.type for v in inst.vessels], "length_m": w.length_m.tolist(),
                    "beam_m": w.beam_m.tolist(), "size_m": w.size_m.tolist(),
                    "design_speed_mps": w.design_speed_mps.tolist(), "is_circle": w.is_circle.tolist()},
        "static_names": list(inst.static_names),
        "agents": list(env.possible_agents),
        "endings": recorder.endings,
        "returns": {a: float(np.nansum(np.array(recorder.rewards)[:, k])) if recorder.rewards else 0.0
                    for k, a in enumerate(env.possible_agents)},
    }
    # Optional keys, only when there is something to say: records of calm, in-envelope episodes without traffic
    # contacts stay as they were.
    events = sorted([e.as_dict() for e in w.envelope_events] + [e.as_dict() for e in w.traffic_contacts],
                    key=lambda e: e["step"])  # stable: envelope events first within a step
    if events:
        meta["events"] = events
    if any(e.scenario_fault for e in w.traffic_contacts):
        meta["scenario_fault"] = True
    weather = {}
    if inst.wind is not None:
        weather["wind"] = {"speed_mps": inst.wind.speed_mps, "from_rad": inst.wind.from_rad,
                           "gusts": inst.wind.gusts, "seed": inst.wind.seed}
    if inst.waves is not None:
        weather["waves"] = {"hs_m": inst.waves.hs_m, "tp_s": inst.waves.tp_s, "from_rad": inst.waves.from_rad,
                            "seed": inst.waves.seed}
    if weather:
        meta["environment"] = weather
    return recorder.finish(meta)


