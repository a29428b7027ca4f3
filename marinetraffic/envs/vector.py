"""The batched env: N copies of a single-agent scenario stepped together in one compiled call, with auto-reset, for
RL training at scale (``gymnasium.make_vec("marinetraffic/PaperStatic-v0", num_envs=1024)``).

:class:`MarineTrafficVectorEnv` is a Gymnasium :class:`~gymnasium.vector.VectorEnv`: ``step`` takes an array of N
actions and returns arrays of N observations, rewards, terminations and truncations, and a small dict of arrays as
infos.  Every copy is the standard env (:class:`~marinetraffic.envs.single.SingleShipEnv`, the PettingZoo env with
its one agent) run on the same compiled phase functions (:mod:`.vector_kernel`): same observations, rewards and
endings for the same seeds and actions (tested: ``tests/envs/test_vector.py``).

**Autoreset mode: same-step** (``metadata["autoreset_mode"] = AutoresetMode.SAME_STEP``, Gymnasium's name; the
convention of Stable-Baselines3 and EnvPool's gymnasium API).  When a copy's episode ends, the step returns that
episode's reward, termination and truncation, and the first observation of the copy's next episode; the last
observation of the episode that ended is ``infos["final_obs"][i]`` (``infos["_final_obs"][i]`` True), what it
was worth ``infos["final_info"]`` (``end``: index into :data:`~marinetraffic.envs.rewards.ENDINGS`, ``return``,
``length``, ``episode_seed``).

**Seeds.**  ``reset(seed=s)`` starts copy i on the standard env's episode for seed ``s + i`` (a list of seeds:
copy i on ``seeds[i]``, and ``s`` is then ``max(seeds) + 1 - N``); the k-th episode started by an auto-reset
(counted over all copies, in step order, ties in copy order) plays seed ``s + N + k``, or with ``pool_size=P``
seed ``s + N + (k mod P)``.  Every new episode's seed is in ``infos["episode_seed"][i]`` (with mask
``infos["_episode_seed"]``), so ``SingleShipEnv(scenario).reset(seed=...)`` replays it.  ``reset()`` without a seed
draws ``s`` once, then carries on after the last seed used.

**Auto-reset uses pre-sampled scenario instances** (not compiled samplers: the scenario generators are Python, and
a copy's episode must be the standard env's for its seed).  Every episode is sampled and started by a standard env
(:func:`marinetraffic.envs.vector_layout.pack_episode` reads its state right after its ``reset``), packed into a
queue of ready episodes.  Within the same ``step``, a compiled call after the step gives the copies whose episodes
ended the next queued episodes (entries assigned in copy order, then copied field by field).  ``pool_size=None``
(default): every episode is a new seed; the queue (N episodes) is refilled in Python after each step, at 0.4-1 ms
per episode on the development machine (the cost of sampling and starting it), which bounds the throughput.
``pool_size=P``: P episodes sampled at reset and replayed in turn (an empirical distribution of P draws), nothing
sampled while stepping: the fast mode.

**Compiled calls per step** (:mod:`marinetraffic.envs.vector_kernel`): the actions decoded and checked; every copy
stepped, with the endings, the final observations and episode summaries; when some copy ended, the auto-reset.  Into
buffers allocated once; ``step`` returns copies of them (a returned array is never overwritten by a later step).

**Infos** are arrays built only when something ended, plus per step only what ``infos=`` asks for: ``"minimal"``
(default: nothing more); ``"terms"``: ``reward_terms`` (N, 3): r1, r2, r3 of the step (the terminal reward is in
the reward).  Envelope events are counted per episode (``final_info["envelope_events"]``) rather than described.

**Served**: every single-agent scenario whose traffic the kernel moves: static circles, polygons and land, the
boundary, constant-velocity and LOS-PID autopilot traffic that holds its course (avoid model ``none``), current,
wind (gusting or not) and waves; either waypoint acceptance rule (``paper``, ``along-track``: the world's own route
kernel); observations ``paper`` (static or dynamic) and ``neighbours``, with the ``rays`` option or without; every
action mode of the standard env, decoded by :data:`ACTION_DECODERS` (the speed modes command the agent's propeller
through its hull's telegraph, :mod:`marinetraffic.sim.telegraph`).  Scenarios with avoiding traffic (``sbmpc``,
``sbmpc-v1``, ``port-turn``: the planners run in Python), replayed traffic, sensing noise or the ``apparent_wind``
option are served by :class:`SteppedVectorEnv`, the same API stepping one standard env per copy (what
:func:`make_vector_env` returns for them).  Traffic contacts (two scripted ships touching, the standard env's
``traffic-contact`` events) are not reported: they change no observation, reward or ending.

**Threads**: ``threads=k`` splits the copies into k blocks stepped by numba's ``prange`` (results identical to
one thread: each copy is stepped alone, and queue entries are assigned in copy order).
"""

from __future__ import annotations

from typing import Any, NamedTuple

import numba
import numpy as np
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from .. import PAPER_STATIC_SCENARIO
from ..sim import dynamics
from . import observations as obs
from . import rewards as rw
from . import vector_kernel as vk
from .parallel import (_PAPER_RUDDER_RAD, ACTION_CONTINUOUS, ACTION_CONTINUOUS_NORMALISED, ACTION_PAPER,
                       ACTION_RUDDER_SPEED, ACTION_RUDDER_SPEED_DISCRETE, DISCRETE_SPEEDS, PAPER_RUDDER_DEG,
                       RUDDER_RANGE_DEG, MarineTrafficEnv, check_seed)
from .vector_layout import N_SEED, N_STEP, F, Layout, ParamTable, grouped, pack_episode, relayout, unsupported

INFO_MODES = ("minimal", "terms")
_PAPER_RUDDER = np.array(_PAPER_RUDDER_RAD, dtype=np.float64)  # the standard env's own table (math.radians)
_DISCRETE_SPEEDS = np.array(DISCRETE_SPEEDS, dtype=np.float64)
_NO_DISCRETE = np.zeros(0, dtype=np.int64)
_NO_BOX = np.zeros((0, 1))
_SPEED_KINDS = (vk.ACTION_KIND_RUDDER_SPEED, vk.ACTION_KIND_RUDDER_SPEED_DISCRETE)


class _Decoder(NamedTuple):
    kind: int  # vector_kernel.ACTION_KIND_*
    size: int  # Discrete(size) or Box of shape (size,)
    discrete: bool
    what: str  # the actions, for error messages


ACTION_DECODERS: dict[str, _Decoder] = {
    ACTION_PAPER: _Decoder(vk.ACTION_KIND_PAPER, len(PAPER_RUDDER_DEG), True, "rudder commands"),
    ACTION_CONTINUOUS: _Decoder(vk.ACTION_KIND_CONTINUOUS, 1, False, "rudder commands in degrees"),
    ACTION_CONTINUOUS_NORMALISED: _Decoder(vk.ACTION_KIND_NORMALISED, 1, False, "rudder fractions of 35 deg"),
    ACTION_RUDDER_SPEED: _Decoder(vk.ACTION_KIND_RUDDER_SPEED, 2, False, "[rudder fraction, speed fraction] pairs"),
    ACTION_RUDDER_SPEED_DISCRETE: _Decoder(vk.ACTION_KIND_RUDDER_SPEED_DISCRETE,
                                           len(PAPER_RUDDER_DEG) * len(DISCRETE_SPEEDS), True, "3 * rudder + speed"),
}
"""Action mode -> how the kernel decodes it (:func:`marinetraffic.envs.vector_kernel.decode_actions`), one for each
of the standard env's modes (:data:`marinetraffic.envs.parallel.ACTION_MODES`), each converting exactly as the
standard env's ``_act`` does: the paper's rudder table (``math.radians`` of its degrees), the Box rudders clipped to
+-35 deg (or +-1, times 35 deg) then ``x * pi / 180``, and the speed fractions through each copy's agent telegraph
(:func:`marinetraffic.sim.telegraph.rps_of_fractions`, same operations) to rpm commands (rev/min), which the kernel
hands to the agent's propeller as ``World.step``'s ``agent_rpm`` does; the other modes leave the propeller's rpm."""


def _action_array(actions, num_envs: int, dec: _Decoder) -> np.ndarray:
    """``actions`` as the kernel takes them: N int64 indices (Discrete modes; shape (N,) or (N, 1)) or an (N, size)
    float64 array (Box modes; shape (N,) too when size is 1).  Refused if of another shape or dtype; the values (in
    range, finite) are checked by the kernel."""
    a = np.asarray(actions)
    if dec.discrete:
        if a.shape == (num_envs, 1):
            a = a.reshape(num_envs)
        if a.shape != (num_envs,) or a.dtype.kind not in "iu":
            raise ValueError(f"actions must be {num_envs} integers 0..{dec.size - 1} ({dec.what}; an integer array of "
                             f"shape ({num_envs},)), got an array of shape {a.shape} and dtype {a.dtype}")
        return a if a.dtype == np.int64 else a.astype(np.int64)
    if dec.size == 1 and a.shape == (num_envs,):
        a = a.reshape(num_envs, 1)
    if a.shape != (num_envs, dec.size) or a.dtype.kind not in "fiu":
        raise ValueError(f"actions must be {num_envs} {dec.what} (an array of shape ({num_envs}, {dec.size})), got an "
                         f"array of shape {a.shape} and dtype {a.dtype}")
    return a if a.dtype == np.float64 else a.astype(np.float64)


def _bad_action(actions: np.ndarray, c: int, dec: _Decoder) -> ValueError:
    if dec.discrete:
        return ValueError(f"copy {c}: action {actions[c]!r} is not in Discrete({dec.size})")
    noun = "rudder command" if dec.size == 1 else "rudder and speed commands"
    return ValueError(f"copy {c}: {noun} must be finite")


def _seeds_of(seed, num_envs: int) -> tuple[list[int], int]:
    """Per-copy seeds and the base s (the auto-reset seeds start at s + N)."""
    if isinstance(seed, (list, tuple, np.ndarray)):
        seeds = [check_seed(s) for s in seed]
        if len(seeds) != num_envs:
            raise ValueError(f"reset needs one seed per copy ({num_envs}), got {len(seeds)}")
        return seeds, max(seeds) + 1 - num_envs
    base = check_seed(seed)
    return [base + i for i in range(num_envs)], base


class _Batch:
    """Shared parts of the two vector envs: spaces, seeds, the standard env that samples episodes."""

    metadata = {"autoreset_mode": AutoresetMode.SAME_STEP, "render_modes": []}

    def _setup(self, scenario, num_envs: int, infos: str, max_episode_steps, kwargs) -> None:
        if type(num_envs) is bool or not isinstance(num_envs, (int, np.integer)) or num_envs < 1:
            raise ValueError(f"num_envs must be a positive integer, got {num_envs!r}")
        if infos not in INFO_MODES:
            raise ValueError(f"infos must be one of {INFO_MODES}, got {infos!r}")
        if kwargs.get("render_mode") is not None:
            raise ValueError("the batched env does not render: use the standard env (SingleShipEnv) to watch episodes")
        kwargs.pop("render_mode", None)
        self.num_envs = int(num_envs)
        self.info_mode = infos
        self._kwargs = dict(kwargs)
        # Light infos: the batched envs read only observations, rewards, endings and envelope events from the
        # standard envs (which do not depend on the info mode), and reward terms from info_arrays.
        self._sampler = MarineTrafficEnv(scenario, infos="light", **kwargs)
        agents = self._sampler.possible_agents
        if len(agents) != 1:
            raise ValueError(f"scenario {self._sampler.scenario.id} has {len(agents)} agent ships {agents}; the "
                             "batched env needs exactly one (multi-agent batching is not built)")
        self.scenario = self._sampler.scenario
        self.action_mode = self._sampler.action_mode
        agent = agents[0]
        self.single_observation_space = self._sampler.observation_space(agent)
        self.single_action_space = self._sampler.action_space(agent)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        if max_episode_steps is not None and (type(max_episode_steps) is bool or int(max_episode_steps) < 1):
            raise ValueError(f"max_episode_steps must be a positive integer, got {max_episode_steps!r}")
        self.max_episode_steps = None if max_episode_steps is None else int(max_episode_steps)
        self.render_mode = None
        self._base = None
        self._next_base = None

    def _begin(self, seed, options) -> list[int]:
        """The reset preamble of both envs: options refused, the per-copy seeds and the base s of the auto-reset
        seeds (module docstring, **Seeds**), the auto-reset count restarted."""
        if options:
            raise ValueError(f"reset options are not supported by the batched env, got {sorted(options)}")
        if seed is None:
            if self._next_base is None:
                self._next_base = int(np.random.default_rng().integers(0, 2**62))
            seed = self._next_base
        seeds, self._base = _seeds_of(seed, self.num_envs)
        self._head = 0
        return seeds

    def _reset_infos(self, seeds: list[int]) -> dict[str, np.ndarray]:
        return {"episode_seed": np.array(seeds, dtype=np.int64), "_episode_seed": np.ones(self.num_envs, dtype=bool)}

    def _start(self, env: MarineTrafficEnv, seed: int) -> np.ndarray:
        """``env`` started on the episode of ``seed``; its first observation."""
        observations, _ = env.reset(seed=seed)
        if self.max_episode_steps is not None:
            env._max_steps = self.max_episode_steps  # Gymnasium's TimeLimit from make_vec: the scenario's own limit
        return observations[env.possible_agents[0]]

    def close(self, **kwargs):
        self.closed = True


class MarineTrafficVectorEnv(_Batch, VectorEnv):
    """N copies of a single-agent scenario in one compiled step (module docstring: autoreset, seeds, infos).

    Arguments: ``scenario`` (id, YAML path or scenario object), ``num_envs``; ``observation``, ``action``,
    ``neighbours``, ``risk_form`` as for :class:`~marinetraffic.envs.parallel.MarineTrafficEnv`; ``pool_size``
    (None: a new seed for every episode; P: P pre-sampled episodes replayed in turn); ``threads`` (numba threads
    for the step, 1 by default); ``infos`` (:data:`INFO_MODES`); ``max_episode_steps`` (Gymnasium's time limit,
    which ``make_vec`` passes: the scenario's own).
    """

    def __init__(self, scenario=PAPER_STATIC_SCENARIO, num_envs: int = 1, *, pool_size: int | None = None,
                 threads: int = 1, infos: str = "minimal", max_episode_steps: int | None = None, **kwargs):
        self._setup(scenario, num_envs, infos, max_episode_steps, kwargs)
        if self.action_mode not in ACTION_DECODERS:
            raise ValueError(f"action mode {self.action_mode!r} is not served by the batched env yet (served: "
                             f"{tuple(ACTION_DECODERS)}); use SteppedVectorEnv")
        if pool_size is not None and (type(pool_size) is bool or not isinstance(pool_size, (int, np.integer))
                                      or pool_size < 1):
            raise ValueError(f"pool_size must be None or a positive integer, got {pool_size!r}")
        if type(threads) is bool or not isinstance(threads, (int, np.integer)) or threads < 1:
            raise ValueError(f"threads must be a positive integer, got {threads!r}")
        if threads > numba.config.NUMBA_NUM_THREADS:
            raise ValueError(f"threads={threads}: numba has {numba.config.NUMBA_NUM_THREADS} threads here")
        self.pool_size = None if pool_size is None else int(pool_size)
        self.threads = int(threads)
        self._chunks = min(self.threads, self.num_envs)
        self._step_kernel = vk.step_parallel if self.threads > 1 else vk.step_serial
        self._decoder = ACTION_DECODERS[self.action_mode]
        mode = self._sampler._resolved_observation
        self._obs_kind = vk.OBS_KIND_NEIGHBOURS if mode == obs.OBS_NEIGHBOURS else vk.OBS_KIND_PAPER
        self._width = int(self.single_observation_space.shape[0])
        self._neighbours = int(self._sampler.neighbours) if self._obs_kind == vk.OBS_KIND_NEIGHBOURS else 0
        n = self.num_envs
        self._queue_len = self.pool_size if self.pool_size is not None else n
        self._obs = np.zeros((n, self._width), dtype=np.float32)
        self._queue_obs = np.zeros((self._queue_len, self._width), dtype=np.float32)
        self._reward = np.zeros(n)
        self._code = np.full(n, rw.NO_END, dtype=np.int64)
        self._status = np.full(n, vk.ERR_NONE, dtype=np.int64)
        self._moving = np.zeros(n, dtype=np.bool_)
        self._terms = np.zeros((n, 3))
        self._terminated = np.zeros(n, dtype=np.bool_)
        self._truncated = np.zeros(n, dtype=np.bool_)
        self._final_obs = np.zeros((n, self._width), dtype=np.float32)
        self._final_int = np.zeros((4, n), dtype=np.int64)  # ending code, length, seed, envelope events
        self._final_return = np.zeros(n)
        self._new_seed = np.full(n, -1, dtype=np.int64)
        self._rudder = np.zeros(n)
        self._rpm = np.zeros(n)
        self._layout: Layout | None = None
        self._slots = None
        self._queue = None

    # ---- packing ------------------------------------------------------------------------------------------------

    def _pack(self, seed: int, which: str, row: int, filled: dict[str, int]) -> np.ndarray:
        """Sample and start the episode of ``seed`` and store it in row ``row`` of the slots or the queue; its first
        observation.  Grows the layout (both buffer sets) when the episode does not fit."""
        env = self._sampler
        first = self._start(env, seed)
        why = unsupported(env)
        if why is not None:
            raise ValueError(f"scenario {self.scenario.id}, seed {seed}: the batched env does not serve {why}; use "
                             "marinetraffic.envs.vector.SteppedVectorEnv (make_vector_env picks it by scenario)")
        fields, counts = pack_episode(env, seed, self._params)
        if self._layout is None or not self._layout.fits(counts):
            new = Layout.for_counts(counts) if self._layout is None else self._layout.grown(counts)
            if self._layout is None:
                self._slots = new.allocate(self.num_envs)
                self._queue = new.allocate(self._queue_len)
            else:
                self._slots = relayout(self._layout, new, self._slots, self.num_envs, filled["slots"])
                self._queue = relayout(self._layout, new, self._queue, self._queue_len, filled["queue"])
            self._layout = new
        self._layout.write(self._slots if which == "slots" else self._queue, row, fields)
        self._param_array = self._params.array()
        self._groups = grouped(self._slots, self._queue)  # what the kernel's auto-reset copies
        return first

    def _fill_queue(self, first_k: int, count: int, filled: dict[str, int]) -> None:
        """Queue entries for the auto-reset episodes k = first_k .. first_k + count - 1."""
        n = self.num_envs
        for k in range(first_k, first_k + count):
            q = k % self._queue_len
            self._queue_obs[q] = self._pack(self._base + n + k, "queue", q, filled)
            filled["queue"] = max(filled["queue"], q + 1)

    # ---- Gymnasium API ------------------------------------------------------------------------------------------

    def reset(self, *, seed=None, options: dict | None = None):
        seeds = self._begin(seed, options)
        filled = {"slots": 0, "queue": 0}
        self._layout = None
        self._params = ParamTable()
        for i, s in enumerate(seeds):
            self._obs[i] = self._pack(s, "slots", i, filled)
            filled["slots"] = i + 1
        self._fill_queue(0, self._queue_len, filled)
        self._next_base = self._base + self.num_envs + self._queue_len  # the first seed no queue entry holds
        return self._obs.copy(), self._reset_infos(seeds)

    def step(self, actions):
        if self._layout is None:
            raise RuntimeError("call reset() before step()")
        n = self.num_envs
        dec = self._decoder
        a = _action_array(actions, n, dec)
        slots = self._slots
        bad = vk.decode_actions(dec.kind, a if dec.discrete else _NO_DISCRETE, _NO_BOX if dec.discrete else a,
                                _PAPER_RUDDER, _DISCRETE_SPEEDS, RUDDER_RANGE_DEG, slots[F["telegraph"]],
                                self._rudder, self._rpm)
        if bad >= 0:
            raise _bad_action(a, bad, dec)
        if self.threads > 1:
            numba.set_num_threads(self.threads)
        diverged, ended = self._step_kernel(
            slots, self._param_array, self._rudder, self._rpm, dec.kind in _SPEED_KINDS, self._chunks, self._obs_kind,
            self._width, self._neighbours, self._sampler.rays, self._sampler.ray_range_L, self._obs, self._reward, self._code, self._status, self._moving,
            self._terms, self._terminated, self._truncated, self._final_obs, self._final_int, self._final_return)
        if diverged >= 0:
            c = diverged
            counts = slots[F["n"]]
            raise dynamics.DynamicsError(int(self._status[c]), f"copy {c} (episode seed {int(counts[c, N_SEED])})",
                                         int(counts[c, N_STEP]), slots[F["state"]][c, int(self._status[c])])
        infos: dict[str, Any] = {}
        if self.info_mode == "terms":
            infos["reward_terms"] = self._terms.copy()
        if ended:
            head = self._head
            self._head = vk.reset_ended(self._groups, self._queue_obs, head, self._queue_len, self._code, self._obs,
                                        self._new_seed)
            ended_mask = self._final_int[0] != rw.NO_END
            infos["final_obs"] = self._final_obs.copy()
            infos["_final_obs"] = ended_mask
            fi = self._final_int
            infos["final_info"] = {"end": fi[0].copy(), "return": self._final_return.copy(), "length": fi[1].copy(),
                                   "episode_seed": fi[2].copy(), "envelope_events": fi[3].copy()}
            infos["_final_info"] = ended_mask.copy()
            infos["episode_seed"] = self._new_seed.copy()
            infos["_episode_seed"] = ended_mask.copy()
            if self.pool_size is None:
                filled = {"slots": n, "queue": self._queue_len}
                self._fill_queue(head + self._queue_len, self._head - head, filled)
                self._next_base = self._base + n + self._head + self._queue_len
        return self._obs.copy(), self._reward.copy(), self._terminated.copy(), self._truncated.copy(), infos

    @property
    def episode_seeds(self) -> np.ndarray:
        """The seed of every copy's current episode."""
        if self._layout is None:
            raise RuntimeError("call reset() first")
        return self._slots[F["n"]][:, N_SEED].copy()


class SteppedVectorEnv(_Batch, VectorEnv):
    """The batched env's API (autoreset, seeds and infos as :class:`MarineTrafficVectorEnv`) stepping one standard
    env per copy in Python: for what the compiled kernel does not serve (avoiding or replayed traffic, sensing
    noise, the apparent wind observation, action modes without a decoder).  No faster than Gymnasium's
    SyncVectorEnv, but with array infos."""

    def __init__(self, scenario=PAPER_STATIC_SCENARIO, num_envs: int = 1, *, infos: str = "minimal",
                 max_episode_steps: int | None = None, **kwargs):
        self._setup(scenario, num_envs, infos, max_episode_steps, kwargs)
        self._envs = [MarineTrafficEnv(self.scenario, infos="light", **self._kwargs) for _ in range(self.num_envs)]
        self._agent = self._sampler.possible_agents[0]
        self._started = False

    def reset(self, *, seed=None, options: dict | None = None):
        seeds = self._begin(seed, options)
        self._seeds = list(seeds)
        first = [self._start(env, s) for env, s in zip(self._envs, seeds)]
        self._returns = np.zeros(self.num_envs)
        self._envelope = np.zeros(self.num_envs, dtype=np.int64)
        self._next_base = self._base + self.num_envs
        self._started = True
        return np.array(first, dtype=np.float32), self._reset_infos(seeds)

    def step(self, actions):
        if not self._started:
            raise RuntimeError("call reset() before step()")
        n = self.num_envs
        actions = list(actions) if not isinstance(actions, np.ndarray) else actions
        if len(actions) != n:
            raise ValueError(f"actions must have one entry per copy ({n}), got {len(actions)}")
        observations = np.zeros((n, self.single_observation_space.shape[0]), dtype=np.float32)
        rewards = np.zeros(n)
        code = np.full(n, rw.NO_END, dtype=np.int64)
        terms = np.zeros((n, 3))
        a = self._agent
        want_terms = self.info_mode == "terms"
        for i, env in enumerate(self._envs):
            o, r, _, _, info = env.step({a: actions[i]})
            observations[i] = o[a]
            rewards[i] = r[a]
            if want_terms:
                terms[i] = env.info_arrays()["reward_terms"][0, :3]
            info = info[a]
            if info:
                self._envelope[i] += sum(1 for e in info.get("events", ()) if e["type"] == "envelope")
                code[i] = rw._CODES[info.get("end")]
        self._returns += rewards
        ended = code != rw.NO_END
        infos: dict[str, Any] = {}
        if self.info_mode == "terms":
            infos["reward_terms"] = terms
        if ended.any():
            infos["final_obs"] = np.where(ended[:, None], observations, 0.0).astype(np.float32)
            infos["_final_obs"] = ended.copy()
            lengths = np.array([env.world.step_count for env in self._envs])
            infos["final_info"] = {"end": code.copy(), "return": np.where(ended, self._returns, 0.0),
                                   "length": np.where(ended, lengths, 0),
                                   "episode_seed": np.where(ended, self._seeds, -1),
                                   "envelope_events": np.where(ended, self._envelope, 0)}
            infos["_final_info"] = ended.copy()
            new = np.full(n, -1, dtype=np.int64)
            for i in np.flatnonzero(ended):
                seed = self._base + n + self._head
                self._head += 1
                observations[i] = self._start(self._envs[i], seed)
                self._seeds[i] = seed
                self._returns[i] = 0.0
                self._envelope[i] = 0
                new[i] = seed
            self._next_base = self._base + n + self._head
            infos["episode_seed"] = new
            infos["_episode_seed"] = ended.copy()
        return observations, rewards, ended & (code != rw.CODE_TIME), code == rw.CODE_TIME, infos

    @property
    def episode_seeds(self) -> np.ndarray:
        return np.array(self._seeds, dtype=np.int64)


def _traffic_may_avoid(scenario) -> bool:
    """Whether some episode of ``scenario`` can hold a scripted ship that avoids: the probe episode cannot tell when
    the behaviour is drawn per episode (the colregs-encounter generator's ``target_avoid``)."""
    spec = scenario.spec
    if any(v.avoid is True or (v.avoid not in (None, False) and v.avoid.model != "none") for v in spec.vessels):
        return True
    chosen = spec.generator.chosen() if spec.generator is not None else None
    return chosen is not None and any(m != "none" for m in getattr(chosen[1], "target_avoid", None) or ())


def make_vector_env(num_envs: int = 1, scenario=PAPER_STATIC_SCENARIO, **kwargs):
    """The vector env of ``scenario``: :class:`MarineTrafficVectorEnv` where the compiled kernel serves it (judged on
    the scenario's probe episode, and on whether any episode can hold avoiding traffic), else
    :class:`SteppedVectorEnv`.  The ``vector_entry_point`` of every Gymnasium
    id (:mod:`marinetraffic.gym_ids`)."""
    probe_kwargs = {k: v for k, v in kwargs.items() if k not in ("pool_size", "threads", "infos", "max_episode_steps")}
    probe = MarineTrafficEnv(scenario, **probe_kwargs)
    seeds = getattr(probe.scenario, "eval_seeds", ())
    probe.reset(seed=int(seeds[0]) if seeds else 0)
    why = unsupported(probe) if len(probe.possible_agents) == 1 else None
    if why is None and not _traffic_may_avoid(probe.scenario) and probe.action_mode in ACTION_DECODERS:
        return MarineTrafficVectorEnv(probe.scenario, num_envs, **kwargs)
    kwargs = {k: v for k, v in kwargs.items() if k not in ("pool_size", "threads")}
    return SteppedVectorEnv(probe.scenario, num_envs, **kwargs)


def scenario_vector_env(num_envs: int = 1, scenario=None, **kwargs):
    """``gymnasium.make_vec("marinetraffic/Scenario-v0", num_envs, scenario=...)``."""
    if scenario is None:
        raise ValueError('marinetraffic/Scenario-v0 needs a scenario: gymnasium.make_vec("marinetraffic/Scenario-v0", '
                         'num_envs=8, scenario="head-on-v1") (or a YAML file)')
    return make_vector_env(num_envs, scenario, **kwargs)


__all__ = ["ACTION_DECODERS", "INFO_MODES", "MarineTrafficVectorEnv", "SteppedVectorEnv", "make_vector_env",
           "scenario_vector_env"]
