"""The PettingZoo parallel environment: ships sharing waters (documented on :class:`MarineTrafficEnv`).

``marinetraffic.parallel_env(scenario, ...)`` builds a :class:`MarineTrafficEnv` for a scenario id or file;
``marinetraffic.env(scenario, ...)`` the same as an AEC env.  A step is six phases, each one method:
:meth:`~MarineTrafficEnv._act` (actions to rudder commands), :meth:`~MarineTrafficEnv._simulate` (the world moves
every ship and advances every route), :meth:`~MarineTrafficEnv._observe` (sensing, observations),
:meth:`~MarineTrafficEnv._end` (who is done, and how), :meth:`~MarineTrafficEnv._reward` (step and terminal rewards,
:mod:`.rewards`) and :meth:`~MarineTrafficEnv._info`; then the agents that ended leave
(:meth:`~MarineTrafficEnv._leave`).  The end phase comes before the reward phase because the
terminal reward is a function of how the episode ended.  Sensing and the reward terms share one numba call
(:func:`_sense_and_score`; a separate call would cost about 0.7 us, 3 % of a single-ship step), but each is written
once, in :mod:`.observations` and :mod:`.rewards`.
"""

from __future__ import annotations

import math
import types
import weakref
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping, NamedTuple

import numba
import numpy as np
from gymnasium import spaces
from pettingzoo import ParallelEnv

from ..gnc import risk
from ..scenario.compiled import CONTROL_CONSTANT, ScenarioInstance
from ..sim import telegraph
from ..sim.dynamics import C_N
from ..sim.world import KIND_SHIP, World
from . import observations as obs
from . import rays as rays_module
from . import rewards as rw
from .rewards import END_COLLISION, END_GOAL, END_TIME, END_WANDERING, ENDINGS  # noqa: F401  (public names)

ACTION_PAPER = "paper"
ACTION_CONTINUOUS = "continuous"
ACTION_CONTINUOUS_NORMALISED = "continuous-normalised"
ACTION_RUDDER_SPEED = "rudder+speed"
ACTION_RUDDER_SPEED_DISCRETE = "rudder+speed-discrete"
ACTION_MODES = (ACTION_PAPER, ACTION_CONTINUOUS, ACTION_CONTINUOUS_NORMALISED, ACTION_RUDDER_SPEED,
                ACTION_RUDDER_SPEED_DISCRETE)
SPEED_ACTION_MODES = (ACTION_RUDDER_SPEED, ACTION_RUDDER_SPEED_DISCRETE)
"""The action modes with a propeller command beside the rudder."""
PAPER_RUDDER_DEG = (-35.0, -20.0, 0.0, 20.0, 35.0)
"""The paper's five discrete rudder commands (Section 3.2); negative = port."""
RUDDER_RANGE_DEG = 35.0
"""The rudder command that a rudder fraction of 1 stands for (``continuous-normalised``, ``rudder+speed``)."""
DISCRETE_SPEEDS = (0.0, -0.5, -1.0)
"""The speed fractions of ``rudder+speed-discrete``'s speed index: 0 keep the design speed, 1 slow (half-way from
the design speed to the lowest validated speed), 2 stop (the lowest validated speed)."""
_PAPER_RUDDER_RAD = tuple(math.radians(d) for d in PAPER_RUDDER_DEG)
_PAPER_RUDDER_TABLE = np.array(_PAPER_RUDDER_RAD)
_MANY_AGENTS = 8
"""From this many live agents on, the act, end, reward and observe phases work on arrays over the agents for their
common case (integer paper actions, nobody ends, light infos) instead of a Python loop per agent: the same values
(each reward is the same three additions, each return the same one), at a fixed cost that only pays for itself
with a fleet.  Anything else (an ending, another action type) takes the per-agent path."""
_INTEGER_ACTIONS = frozenset((int, np.int64, np.int32))
_N_DISCRETE_SPEED = len(PAPER_RUDDER_DEG) * len(DISCRETE_SPEEDS)
_NO_TERMS = {"r1": 0.0, "r2": 0.0, "r3": 0.0, "terminal": 0.0}
INFO_FULL = "full"
INFO_LIGHT = "light"
INFO_MODES = (INFO_FULL, INFO_LIGHT)
"""What ``step`` and ``reset`` put in the infos (:class:`MarineTrafficEnv`, **Infos**)."""


def _load(scenario):
    """A loaded scenario from an id or a path; anything with ``sample(seed)``, ``id`` and ``eval_seeds`` (a
    :class:`marinetraffic.scenario.Scenario`, or a user's own generator) is taken as it is."""
    if isinstance(scenario, (str, Path)):
        from ..scenario import load

        return load(scenario)
    if callable(getattr(scenario, "sample", None)):
        return scenario
    raise TypeError(f"scenario must be an id, a path or a Scenario, got {type(scenario).__name__}")


class MarineTrafficEnv(ParallelEnv):
    """PettingZoo ``ParallelEnv`` over a marinetraffic scenario: agent ships learn to follow their routes without
    hitting anything.

    **Description.**  The scenario (:mod:`marinetraffic.scenario`) names the ships, their hulls, starts and routes,
    the static obstacles, land, boundary and current.  Its ``agent`` ships are the env's ``possible_agents``; every
    other ship (autopilot traffic on LOS guidance and a PID autopilot, constant-velocity obstacles, replayed tracks)
    and every static obstacle is part of the world (:class:`marinetraffic.sim.world.World`).  One ``step`` advances
    every ship by one decision interval ``dt`` (the paper's 0.3 L/U by default) with each agent's rudder command
    held over it: agent and autopilot ships by the MMG model of their hull (:mod:`marinetraffic.sim.dynamics`),
    scripted ones kinematically.  The world owns the routes: with the scenario's ``waypoint_acceptance: paper`` (the
    default of format 1 files) an agent's leg switches when it comes within the waypoint radius of the leg's end (the
    paper's square test reaches every waypoint); with ``along-track`` (format 2's default) also when it passes the
    waypoint's perpendicular (:mod:`marinetraffic.gnc.route`).  Observation, reward and the wandering test follow
    that leg.  Seed paper: "AI on the Water" (Deraj et al. 2023).

    **Action space** (:data:`ACTION_MODES`).  ``action="paper"`` (the default): ``Discrete(5)``, rudder commands
    (-35, -20, 0, 20, 35) deg (:data:`PAPER_RUDDER_DEG`, negative = port).  ``action="continuous"``:
    ``Box(-35, 35, (1,), float32)``, the rudder command in degrees.  ``action="continuous-normalised"``:
    ``Box(-1, 1, (1,), float32)``, the rudder command as a fraction of 35 deg.  In these three the propeller keeps
    the rpm the ship started with.  ``action="rudder+speed"``: ``Box(-1, 1, (2,), float32)``, [rudder fraction of
    35 deg, speed fraction]: speed -1 is the hull's lowest validated steady speed ("stop": 0 for
    ``kcs-mmg-standard`` and ``kvlcc2``, 0.9 U0 for ``kcs``), 0 the design speed (the design rpm), +1 the highest
    validated speed the engine reaches (1.10 U0 at full ahead for every catalogue hull), piecewise linear between
    them, and turned into a propeller rpm command inside the hull's engine range (:mod:`marinetraffic.sim.
    telegraph`; the ship then settles at that speed in a straight run, slower in a turn).
    ``action="rudder+speed-discrete"``: ``Discrete(15)``, index = 3 * rudder + speed with rudder the paper's five
    commands (index 0..4 of :data:`PAPER_RUDDER_DEG`) and speed 0 = design speed, 1 = slow (fraction -0.5), 2 =
    stop (fraction -1) (:data:`DISCRETE_SPEEDS`).  Box values are clipped to their bounds and must be finite; a
    Discrete action is an integer in range; anything else is refused with a ``ValueError``.  The hull's rudder rate
    limits how fast the rudder follows, the engine's lag and rate limit how fast the propeller does.
    :meth:`rudder_command_rad` converts an action to its rudder command, :meth:`speed_fraction` to its speed.

    **Observation space** (``Box``, float32; lengths in the observing ship's L, speeds in its design speed U, yaw
    rate r' = r L / U, angles in rad):

    * ``"paper-static"`` (7, the paper's eq. 8): d_c (cross-track error from the current leg, + to starboard),
      chi_e (course over ground minus the bearing to the current waypoint, in [-pi, pi)), d_wp (distance to the
      current waypoint), r', d_obs (distance to the critical obstacle's centre), psi_obs (its bearing relative to
      the bow), S_obs (its size: a circle's radius, half a ship's length);
    * ``"paper-dynamic"`` (9): the same, then v_x, v_y (the critical obstacle's velocity relative to the observer,
      in its body frame: forward, starboard);
    * ``"paper"`` (default): ``"paper-dynamic"`` when anything besides the agent moves in the scenario, else
      ``"paper-static"``;
    * ``"neighbours"`` (7 + 7 k, k = ``neighbours``): d_c, chi_e, d_wp, r', u', v' (surge and sway through the
      water), delta / delta_max; then the k nearest visible bodies, nearest first, each x_rel, y_rel, vx_rel,
      vy_rel (body frame), size, CR, present (1, or 0 for padding rows of zeros).

    With ``rays=K`` (0, off, by default) every mode gets K more values: ``ray0`` .. ``ray{K-1}``, the distance
    from the ship's centre to the first static surface (land, static polygons and circles, the area boundary) along
    the bearings 2 pi i / K from the bow (ray 0 ahead, then to starboard), at most ``ray_range_L`` (10 L), in L; 0
    inside a body or outside the boundary (:mod:`marinetraffic.envs.rays`).  With ``apparent_wind=True`` every mode
    gets two more values at the end (after the rays): wind_speed (the air's speed relative to the ship's velocity
    over ground, in U) and wind_angle (where it comes from, relative to the bow, + starboard); off by default, so
    that observations are unchanged (:func:`marinetraffic.envs.observations.apparent_wind`).

    The critical obstacle is the visible body of highest collision risk CR (paper eqs. 4-5,
    :mod:`marinetraffic.gnc.risk`), or the nearest visible body when no CR is positive; with nothing in view
    d_obs = 50 L, psi_obs = S_obs = v_x = v_y = 0.  Bodies farther than the scenario's detection range are not
    visible.  Sensing noise (scenario ``sensing``, off by default) perturbs the critical obstacle's features only.
    :attr:`observation_names` names the columns.

    **Rewards** (paper eqs. 9-10, :mod:`marinetraffic.envs.rewards`, constants from the scenario's ``rewards``):
    per step r1 + r2 + r3 with r1 = 2 exp(-d_c^2 / 12.5) - 1, r2 = 1.3 exp(-10 |chi_e|) - 0.3, r3 = -d_wp / 4.  On
    the step that ends an agent's episode the terminal reward replaces the step reward: +20 on reaching the
    destination, -100 on a collision with a static body, -200 with a moving one; wandering adds its penalty
    (default 0) to the step reward; the time limit adds nothing.  ``infos[a]["reward_terms"]`` has r1, r2, r3 and
    the terminal part.

    **Starting state.**  ``reset(seed)`` samples the scenario's instance for the seed (fixed scenarios ignore it;
    random families draw starts, routes and obstacles from it): every ship at its start pose, running straight at
    its start speed.  A start already inside a waypoint radius switches the leg at once.

    **Episode end.**  An agent leaves ``agents`` (and its ship the water) when it is *terminated*: it reached its
    destination (within the success radius of its last waypoint, ``"goal"``), touched another ship, an obstacle,
    land or the boundary (hull outlines, or within the scenario's safety radius, ``"collision"``), or wandered
    (eq. 11: past the waypoint along its leg and moving away from it, ``"wandering"``, if the scenario enables it;
    under ``along-track`` acceptance only the destination can be behind the ship, so only the last leg can end so);
    or *truncated* by the scenario's time limit (``max_steps``, ``"time_limit"``).  The precedence is collision,
    goal, wandering, time limit.  ``infos[a]["end"]`` names the ending, ``infos[a]["events"]`` what happened (the
    ending's events, and ``{"type": "envelope", "ship": name, "reason": [...], ...}`` for every ship that left its
    hull's validity envelope this step, :class:`marinetraffic.sim.world.EnvelopeEvent`; ``{"type": "traffic-contact",
    "ships": [a, b], "scenario_fault": bool, ...}`` for every two scripted ships that started touching this step,
    :class:`marinetraffic.sim.traffic.TrafficContact`).

    **Infos.**  ``reward_terms``, ``cr``, ``dcpa_L``, ``tcpa_nd`` and ``critical`` (name and kind of the critical
    obstacle), ``events``, ``end``, ``return``, ``step`` and ``nav``: a :class:`NavState` (ground truth in SI for
    privileged classical baselines: own pose and velocities, the current leg, the remaining route, every visible
    body).  :meth:`state` is a global state for centralised critics; :meth:`snapshot` a read-only view of the whole
    env for recorders and renderers.

    ``infos="light"`` (for training at scale; the default ``"full"`` is all of the above) gives each agent a small
    dict: empty on an uneventful step, ``"events"`` (the same list as in the full info) when there are any, and
    ``"end"`` on the step its episode ends.  Everything else is built only when asked for, from the last
    ``reset`` or ``step``: :meth:`info_arrays` (reward terms, CR, DCPA, TCPA, the critical body's index, returns, as
    arrays over ``possible_agents``), :meth:`full_info` (an agent's full info dict, ``nav`` included, equal to what
    ``infos="full"`` returns) and :meth:`nav` (its :class:`NavState`).  Observations, rewards and endings do not
    depend on the info mode.

    **Arguments.**  ``scenario``: an id (``"head-on-v1"``), a YAML path or a loaded scenario object;
    ``observation``: one of :data:`~marinetraffic.envs.observations.OBSERVATION_MODES`; ``action``: one of
    :data:`ACTION_MODES`; ``render_mode``: None, ``"rgb_array"`` or ``"human"``; ``neighbours``: k of the
    ``"neighbours"`` observation (8); ``risk_form``: ``"paper"`` (eq. 5) or ``"scaled"`` (unit-safe form);
    ``rays``, ``ray_range_L``: range rays to the static world appended to the observation (0: none; 10 L);
    ``apparent_wind``: append the apparent wind to the observation (False); ``trail_length``: wake points kept per
    ship when rendering (400); ``infos``: ``"full"`` (default) or ``"light"`` (see **Infos**).

    **Version history.**  v0 (``marinetraffic_v0``, ids ``marinetraffic/PaperStatic-v0``, ``PaperDynamic-v0``,
    ``Scenario-v0``): the paper's observation, action and reward, multi-agent scenarios, the ``neighbours``
    observation, continuous rudder.  Issue 9 reorganised the code (route progress in the world, a read-only
    :meth:`snapshot`, :meth:`rudder_command_rad`) with no change of behaviour.  Issue 12 added the
    ``apparent_wind`` option (off by default: observations unchanged).  Issue 11 added the action modes
    ``continuous-normalised``, ``rudder+speed`` and ``rudder+speed-discrete`` (``paper`` and ``continuous``
    unchanged).  Issue 13 added the ``rays`` option (off by default: observations unchanged).
    """

    metadata = {"name": "marinetraffic_v0", "render_modes": ["rgb_array", "human"], "render_fps": 8,
                "is_parallelizable": True}

    def __init__(self, scenario, *, observation: str = obs.OBS_PAPER, action: str = ACTION_PAPER,
                 render_mode: str | None = None, neighbours: int = 8, risk_form: str = risk.FORM_PAPER,
                 rays: int = 0, ray_range_L: float = rays_module.DEFAULT_RANGE_L, apparent_wind: bool = False,
                 trail_length: int = 400, infos: str = INFO_FULL):
        if observation not in obs.OBSERVATION_MODES:
            raise ValueError(f"observation must be one of {obs.OBSERVATION_MODES}, got {observation!r}")
        if action not in ACTION_MODES:
            raise ValueError(f"action must be one of {ACTION_MODES}, got {action!r}")
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be one of {self.metadata['render_modes']} or None")
        self.scenario = _load(scenario)
        self.observation_mode = observation
        self.action_mode = action
        self.render_mode = render_mode
        self.neighbours = int(neighbours)
        if not isinstance(apparent_wind, (bool, np.bool_)):
            raise ValueError(f"apparent_wind must be True or False, got {apparent_wind!r}")
        self.apparent_wind = bool(apparent_wind)
        self.rays, self.ray_range_L = rays_module.check_ray_options(rays, ray_range_L)
        self.risk_params = risk.RiskParams(form=risk_form)
        self.trail_length = int(trail_length)
        if infos not in INFO_MODES:
            raise ValueError(f"infos must be one of {INFO_MODES}, got {_shown_action(infos)}")
        self.info_mode = infos
        self._seed_rng: np.random.Generator | None = None  # built on first need (reset without a seed)
        self._seed_rng_seed: int | None = None
        self._renderer = None
        self._frame_ref = None

        probe = self.scenario.sample(self._probe_seed())
        self.possible_agents = list(probe.agents)
        if not self.possible_agents:
            raise ValueError(f"scenario {self.scenario.id} has no agent ship")
        if observation == obs.OBS_PAPER:
            # 9 values when anything in the scenario moves besides the observing ship, else 7.
            others = [v for v in probe.vessels if v.name != probe.agents[0]]
            moves = any(v.control != CONTROL_CONSTANT or v.speed_mps > 0.0 for v in others)
            self._resolved_observation = obs.OBS_PAPER_DYNAMIC if moves else obs.OBS_PAPER_STATIC
        else:
            self._resolved_observation = observation
        self._observation_space = self._make_observation_space()
        self._action_space = self._make_action_space()
        self.world: World | None = None
        self.agents: list[str] = []

    # ---- spaces ---------------------------------------------------------------------------------------------------

    def _probe_seed(self) -> int:
        seeds = getattr(self.scenario, "eval_seeds", ())
        return int(seeds[0]) if seeds else 0

    @property
    def observation_names(self) -> tuple[str, ...]:
        mode = self._resolved_observation
        if mode == obs.OBS_PAPER_STATIC:
            names = obs.PAPER_STATIC_NAMES
        elif mode == obs.OBS_PAPER_DYNAMIC:
            names = obs.PAPER_DYNAMIC_NAMES
        else:
            names = obs.OWN_NAMES + tuple(f"n{i}_{name}" for i in range(self.neighbours)
                                          for name in obs.NEIGHBOUR_NAMES)
        names = names + rays_module.ray_names(self.rays)
        return names + obs.APPARENT_WIND_NAMES if self.apparent_wind else names

    def _make_observation_space(self) -> spaces.Box:
        inf = np.inf
        pi = np.float32(math.pi)
        bounds = {"d_c": (-inf, inf), "chi_e": (-pi, pi), "d_wp": (0.0, inf), "r": (-inf, inf),
                  "d_obs": (0.0, inf), "psi_obs": (-pi, pi), "S_obs": (0.0, inf), "v_x": (-inf, inf),
                  "v_y": (-inf, inf), "u": (-inf, inf), "v": (-inf, inf), "delta": (-1.0, 1.0),
                  "x_rel": (-inf, inf), "y_rel": (-inf, inf), "vx_rel": (-inf, inf), "vy_rel": (-inf, inf),
                  "size": (0.0, inf), "cr": (0.0, 1.0), "present": (0.0, 1.0), "wind_speed": (0.0, inf),
                  "wind_angle": (-pi, pi)}
        bounds.update({name: (0.0, self.ray_range_L) for name in rays_module.ray_names(self.rays)})
        names = [n.split("_", 1)[1] if n.startswith("n") and n[1].isdigit() else n for n in self.observation_names]
        low = np.array([bounds[n][0] for n in names], dtype=np.float32)
        high = np.array([bounds[n][1] for n in names], dtype=np.float32)
        return spaces.Box(low=low, high=high, dtype=np.float32)

    def _make_action_space(self):
        mode = self.action_mode
        if mode == ACTION_PAPER:
            return spaces.Discrete(len(PAPER_RUDDER_DEG))
        if mode == ACTION_RUDDER_SPEED_DISCRETE:
            return spaces.Discrete(_N_DISCRETE_SPEED)
        if mode == ACTION_CONTINUOUS:
            return spaces.Box(low=-35.0, high=35.0, shape=(1,), dtype=np.float32)
        size = 2 if mode == ACTION_RUDDER_SPEED else 1
        return spaces.Box(low=-1.0, high=1.0, shape=(size,), dtype=np.float32)

    def observation_space(self, agent):
        return self._observation_space

    def action_space(self, agent):
        return self._action_space

    # ---- episode --------------------------------------------------------------------------------------------------

    def reset(self, seed: int | None = None, options: dict | None = None):
        if seed is not None:
            check_seed(seed)
            # default_rng(seed) costs ~50 us: made only when a reset without a seed needs it.
            self._seed_rng = None
            self._seed_rng_seed = seed
            episode_seed = int(seed)
        else:
            if self._seed_rng is None:
                self._seed_rng = np.random.default_rng(self._seed_rng_seed)
            episode_seed = int(self._seed_rng.integers(0, 2**63 - 1))
        instance = self.scenario.sample(episode_seed)
        self._detach_nav()
        self._start(instance, episode_seed)
        observations = self._observe(self.agents)
        self._last = (list(self.agents), {}, {})
        self._last_was_reset = True
        if self.info_mode == INFO_FULL:
            infos = {a: self._info(a, dict(_NO_TERMS), None, {}) for a in self.agents}
        else:
            infos = self._light_infos(self.agents, {}, {})
        if self.render_mode == "human":
            self.render()
        return observations, infos

    def _start(self, instance: ScenarioInstance, episode_seed: int) -> None:
        self.instance = instance
        self.episode_seed = episode_seed
        self.world = w = World(instance)
        if list(instance.agents) != self.possible_agents:
            raise RuntimeError(f"scenario {self.scenario.id}: seed {episode_seed} changed the agent ships")
        if min(w.routes.count.tolist()) < 2:
            raise ValueError(f"scenario {self.scenario.id}: every agent ship needs a route")
        self._noise_rng = None  # built at the first noisy step (see _sense)
        self.agents = list(self.possible_agents)
        n_agents = len(self.agents)
        # Per-agent constants and buffers, in possible_agents order (= the world's agent order).
        ship = w.agent_ids.copy()
        self._agent_ship = ship
        self._ship_list = ship.tolist()
        self._agent_row = np.array([w.mmg_index(i) for i in ship], dtype=np.int64)
        self._agent_length = w.length_m[ship].copy()
        self._agent_speed = w.design_speed_mps[ship].copy()
        self._agent_size = w.size_m[ship].copy()
        self._agent_delta_max = np.array([w.hulls[i].rudder_max_rad for i in ship])
        self._alive = np.ones(n_agents, dtype=bool)
        self._live_rows = np.arange(n_agents)  # rows of the live agents (possible_agents order), kept by _leave
        self._rudder = np.zeros(n_agents)
        if self.action_mode in SPEED_ACTION_MODES:
            # Propeller commands (rev/min) from the speed fractions, through each hull's telegraph; they start as the
            # rpm each ship starts with.
            self._telegraphs = [telegraph.for_vessel(w.hulls[i]) for i in ship]
            self._rpm = 60.0 * w.command[self._agent_row, C_N]
        else:
            self._telegraphs = None
            self._rpm = None  # the world keeps every agent's rpm (bit for bit the modes without a speed command)
        self._returns = [0.0] * n_agents  # Python floats: the info phase reads them every step
        self._terminals = [0.0] * n_agents  # the last step's terminal rewards (0.0 at reset)
        self._step_velocity = None  # velocities before this step's retirements, if any (see _leave)
        self._index = {a: k for k, a in enumerate(self.possible_agents)}

        circles = instance.circles
        polys = [p.vertices_m for p in instance.polygons]
        self._static_pos = np.array([(c.x_m, c.y_m) for c in circles]
                                    + [p.mean(axis=0) for p in polys]).reshape(-1, 2)
        self._static_size = np.array([c.radius_m for c in circles]
                                     + [np.max(np.hypot(*(p - p.mean(axis=0)).T)) for p in polys])
        self._static_names = instance.static_names  # circles, polygons (the static targets), then land
        self._target_size = np.concatenate([w.size_m, self._static_size])
        self._target_moving = np.concatenate([w.moving, np.zeros(len(self._static_size), dtype=bool)])
        self._polygons = tuple(p.vertices_m for p in instance.polygons) + tuple(p.vertices_m for p in instance.land)
        # (name, kind) of every body an agent can see (ships, then static bodies), for the infos' "critical".
        self._target_names = [(w.names[j], "ship" if w.moving[j] else "static") for j in range(w.n)] + \
                             [(name, "static") for name in self._static_names]
        self._length_list = self._agent_length.tolist()
        self._nav_episode = _NavEpisode(self._static_pos, self._target_size, self._target_moving, self._agent_row, ship,
                                        w.routes.waypoints_m, w.routes.count, self._agent_length, self._agent_speed,
                                        self._agent_size, self._polygons,
                                        _NavStatic(instance, tuple(w.hulls[i] for i in ship)))
        self._speed_list = self._agent_speed.tolist()

        n_targets = w.n + len(self._static_size)
        # The fused sensing-and-scoring kernel's packed inputs (built once per episode) and outputs; the named
        # buffers below are views into them.
        self._agent_int = np.column_stack([ship, self._agent_row, w.routes.count,
                                           np.full(n_agents, risk.NO_OBSTACLE)]).astype(np.int64)
        self._agent_float = np.zeros((n_agents, obs.AF_SIZE_TOTAL))
        self._agent_float[:, :obs.AF_NOISE] = np.column_stack([self._agent_length, self._agent_speed,
                                                               self._agent_size, self._agent_delta_max])
        self._bodies = np.zeros((n_targets, 3))
        self._bodies[w.n:, obs.BODY_X:obs.BODY_Y + 1] = self._static_pos
        self._bodies[:, obs.BODY_SIZE] = self._target_size
        self._out = np.zeros((n_agents, _OUT_SIZE))
        self._pair = np.zeros((4, n_agents, n_targets))
        self._bind_views()
        self._visible = np.zeros((n_agents, n_targets), dtype=bool)
        rp = self.risk_params
        mode = self._resolved_observation
        width = 0 if mode == obs.OBS_NEIGHBOURS else (9 if mode == obs.OBS_PAPER_DYNAMIC else 7)
        consts = np.zeros(obs.N_CONSTANTS + 5)
        consts[obs.N_CONSTANTS:] = rw.reward_constants(instance.rewards)
        consts[obs.K_RISK_SCALED] = rp.form == risk.FORM_SCALED
        consts[obs.K_RISK_REDUCE] = rp.reduce_by_extent
        consts[obs.K_DCPA_SCALE] = rp.dcpa_scale_L
        consts[obs.K_TCPA_SCALE] = rp.tcpa_scale_nd
        consts[obs.K_DETECTION] = float(instance.sensing.detection_range_m)
        consts[obs.K_OBS_WIDTH] = width
        # Assess only the pairs that can decide the observation (bit-identical to assessing all of them).
        consts[obs.K_CULL] = obs.CULL_CRITICAL + (self.neighbours if mode == obs.OBS_NEIGHBOURS else 0)
        self._consts = consts
        self._sense_scratch = obs.sense_scratch(consts[:obs.N_CONSTANTS])
        self._obs_rows = np.zeros((n_agents, max(width, 1)), dtype=np.float32)
        self._noisy = instance.sensing.position_noise_m > 0.0 or instance.sensing.velocity_noise_mps > 0.0
        self._max_steps = instance.termination.max_steps
        self._check_wander = bool(instance.termination.wandering)
        self._ended: dict[str, str] = {}
        # Wakes for the renderer, kept only when rendering: a ring of the last trail_length positions per ship.
        if self.render_mode is not None:
            self._trail_xy = np.zeros((w.n, max(self.trail_length, 1), 2))
            self._trail_count = np.zeros(w.n, dtype=np.int64)
            self._record_trails()

    _VIEWS = ("_own", "_features", "_terms", "_wander", "_critical", "_noise", "_dcpa", "_tcpa", "_range", "_cr")

    def _bind_views(self) -> None:
        """The named views into the packed sensing buffers."""
        self._own = self._out[:, obs.OUT_OWN:obs.OUT_OWN + 7]
        self._features = self._out[:, obs.OUT_FEATURES:obs.OUT_FEATURES + 5]
        self._terms = self._out[:, _OUT_TERMS:_OUT_TERMS + 3]
        self._wander = self._out[:, _OUT_WANDER]  # 1.0 when the wandering test (eq. 11) holds
        self._critical = self._agent_int[:, obs.AI_CRITICAL]
        self._noise = self._agent_float[:, obs.AF_NOISE:obs.AF_NOISE + 4]
        self._dcpa, self._tcpa, self._range, self._cr = (self._pair[p] for p in (
            obs.PAIR_DCPA, obs.PAIR_TCPA, obs.PAIR_RANGE, obs.PAIR_CR))

    def __getstate__(self) -> dict:
        # Views would come back from a pickle as independent copies: drop them and rebind after loading.
        state = self.__dict__.copy()
        for name in self._VIEWS:
            state.pop(name, None)
        state["_frame_ref"] = None
        return state

    def __setstate__(self, state: dict) -> None:
        self.__dict__.update(state)
        if self.world is not None:
            self._bind_views()

    def step(self, actions: dict[str, Any]):
        """One decision step of every live agent, phase by phase (act, simulate, observe, end, reward, info; then
        the agents that ended leave).  Returns PettingZoo's (observations, rewards, terminations, truncations,
        infos), each keyed by the agents live before the step."""
        if self.world is None:
            raise RuntimeError("call reset() before step()")
        live = self.agents
        if not live:
            # Gymnasium and PettingZoo: an episode that is over stays over until reset (the world must not move).
            raise RuntimeError("the episode is over (every agent has finished): call reset() before step()")
        self._act(live, actions)
        hit = self._simulate()
        observations = self._observe(live)
        endings, terminations, truncations = self._end(live, hit)
        rewards, terms = self._reward(live, endings, hit)
        self._last = (live, endings, hit)
        self._last_was_reset = False
        if self.info_mode == INFO_FULL:
            infos = {a: self._info(a, terms[a], endings.get(a), hit) for a in live}
        else:
            infos = self._light_infos(live, endings, hit)
        self._leave(live, endings, hit)
        if self.render_mode == "human":
            self.render()
        return observations, rewards, terminations, truncations, infos

    # ---- the phases of a step -------------------------------------------------------------------------------------

    def rudder_command_rad(self, action) -> float:
        """The rudder command (rad, negative = port) that ``action`` stands for in this env's action mode; raises
        ``ValueError`` for an action outside the action space (nothing is rounded or cut to fit: a Discrete action is
        an integer, not a float or a bool or a string; a Box action is finite numbers of the Box's shape (one: a
        scalar or a 1-element array), clipped to the Box's bounds as documented)."""
        kind = type(action)
        mode = self.action_mode
        if mode == ACTION_PAPER:
            # The common cases first (a plain int, a numpy integer from Discrete.sample or an argmax): cheap checks.
            if kind is int or (kind is not bool and isinstance(action, np.integer)):
                if 0 <= action < len(PAPER_RUDDER_DEG):
                    return _PAPER_RUDDER_RAD[action]
            elif (kind is np.ndarray and action.shape == () and np.issubdtype(action.dtype, np.integer)
                  and 0 <= int(action) < len(PAPER_RUDDER_DEG)):
                return _PAPER_RUDDER_RAD[int(action)]
            raise ValueError(f"action {_shown_action(action)} is not in the action space Discrete("
                             f"{len(PAPER_RUDDER_DEG)}): give an integer 0..{len(PAPER_RUDDER_DEG) - 1} (rudder "
                             f"{', '.join(f'{d:g}' for d in PAPER_RUDDER_DEG)} deg)")
        if mode == ACTION_CONTINUOUS:
            value = _box_values(action, 1, "Box(-35, 35, (1,))",
                                "one rudder command in degrees (a number or a 1-element array)")[0]
            return math.radians(min(max(value, -35.0), 35.0))
        return self._rudder_and_speed(action)[0]

    def speed_fraction(self, action) -> float | None:
        """The speed fraction in [-1, 1] that ``action`` commands (-1 the lowest validated speed, 0 the design
        speed, +1 the highest validated speed the engine reaches), or None in an action mode without a speed
        command; raises ``ValueError`` as :meth:`rudder_command_rad` does."""
        if self.action_mode not in SPEED_ACTION_MODES:
            self.rudder_command_rad(action)  # refuses an action outside the space, as every mode does
            return None
        return self._rudder_and_speed(action)[1]

    def _rudder_and_speed(self, action) -> tuple[float, float]:
        """(rudder command in rad, speed fraction) of an action in ``continuous-normalised`` (speed fraction 0:
        no speed command is given, the caller ignores it), ``rudder+speed`` and ``rudder+speed-discrete``."""
        mode = self.action_mode
        if mode == ACTION_RUDDER_SPEED_DISCRETE:
            index = _discrete_index(action, _N_DISCRETE_SPEED)
            if index is None:
                raise ValueError(
                    f"action {_shown_action(action)} is not in the action space Discrete({_N_DISCRETE_SPEED}): give "
                    f"an integer 0..{_N_DISCRETE_SPEED - 1} = 3 * rudder + speed (rudder 0..4: "
                    f"{', '.join(f'{d:g}' for d in PAPER_RUDDER_DEG)} deg; speed 0 design, 1 slow, 2 stop)")
            rudder, speed = divmod(index, len(DISCRETE_SPEEDS))
            return _PAPER_RUDDER_RAD[rudder], DISCRETE_SPEEDS[speed]
        if mode == ACTION_CONTINUOUS_NORMALISED:
            values = _box_values(action, 1, "Box(-1, 1, (1,))",
                                 "one rudder fraction of 35 deg (a number or a 1-element array)")
            speed = 0.0
        else:
            values = _box_values(action, 2, "Box(-1, 1, (2,))",
                                 "[rudder fraction of 35 deg, speed fraction] (a 2-element array)")
            speed = min(max(values[1], -1.0), 1.0)
        return math.radians(RUDDER_RANGE_DEG * min(max(values[0], -1.0), 1.0)), speed

    @property
    def agent_rpm_command(self) -> np.ndarray | None:
        """The agents' propeller commands (rev/min, ``possible_agents`` order) held over the last step (before the
        first step: the rpm each ship started with), a copy; None in an action mode without a speed command (there
        every ship keeps the rpm it started with).  What recorders keep to replay a ``rudder+speed`` episode."""
        rpm = getattr(self, "_rpm", None)  # set by reset()
        return None if rpm is None else rpm.copy()

    def _act(self, live: list[str], actions: dict[str, Any]) -> None:
        """Act: every live agent's action into its rudder command (held over the step)."""
        if type(actions) is not dict and not isinstance(actions, Mapping):
            raise TypeError(f"step() takes a dict of actions keyed by agent name, got {type(actions).__name__}")
        if len(actions) > len(live):
            unknown = [a for a in actions if a not in self._index]
            if unknown:
                raise ValueError(f"actions for unknown agents {_shown_action(unknown)}; the agents are "
                                 f"{self.possible_agents}")
        if len(live) >= _MANY_AGENTS and self.action_mode == ACTION_PAPER and self._act_many(live, actions):
            return
        index = self._index
        rudder = self._rudder
        speed_mode = self._rpm is not None
        for a in live:
            try:
                action = actions[a]
            except KeyError:
                raise KeyError(f"no action for live agent {a!r}") from None
            try:
                if speed_mode:
                    k = index[a]
                    rudder[k], speed = self._rudder_and_speed(action)
                    self._rpm[k] = 60.0 * self._telegraphs[k].rps(speed)
                else:
                    rudder[index[a]] = self.rudder_command_rad(action)
            except ValueError as exc:
                raise ValueError(f"agent {a!r}: {exc}") from None

    def _act_many(self, live: list[str], actions: Mapping[str, Any]) -> bool:
        """The act phase of a fleet in the paper action mode, if every live agent's action is a plain or numpy
        integer in range: their rudder commands in one array operation (True); otherwise nothing changes (False)
        and the per-agent path decides, with its errors."""
        try:
            chosen = [actions[a] for a in live]
        except KeyError:
            return False
        if not set(map(type, chosen)) <= _INTEGER_ACTIONS:
            return False
        index = np.array(chosen, dtype=np.int64)
        if index.min() < 0 or index.max() >= len(PAPER_RUDDER_DEG):
            return False
        self._rudder[self._live_rows] = _PAPER_RUDDER_TABLE[index]
        return True

    def _simulate(self) -> dict[int, list]:
        """Simulate: the world moves every ship one decision step and advances every route; the agents' contacts,
        by ship."""
        self._detach_nav()
        contacts = self.world.step(self._rudder, self._rpm)
        if self.render_mode is not None:
            self._record_trails()
        hit: dict[int, list] = {}
        for c in contacts:
            hit.setdefault(c.ship, []).append(c)
        return hit

    def _observe(self, agents: list[str]) -> dict[str, np.ndarray]:
        """Observe: sense (and score, in the same kernel call) for the live agents; their observations."""
        self._sense()
        mode = self._resolved_observation
        if mode == obs.OBS_NEIGHBOURS:
            w = self.world
            table = np.zeros((len(self._alive), self.neighbours, len(obs.NEIGHBOUR_NAMES)))
            obs.neighbours_kernel(self._alive, self._agent_ship, self._agent_length, self._agent_speed,
                                  w.position_m, w.velocity_mps, w.heading_rad, w.size_m, self._static_pos,
                                  self._static_size, self._range, self._cr, self._visible, self.neighbours, table)
            rows = np.hstack([self._own, table.reshape(len(self._alive), -1)]).astype(np.float32)
        else:  # written by the sensing kernel; a fresh copy, since callers may keep observations
            if len(agents) >= _MANY_AGENTS and not self.apparent_wind and not self.rays:
                # The live rows (a copy), handed out row by row: one C-level loop instead of one lookup per agent.
                return dict(zip(agents, self._obs_rows[self._live_rows]))
            rows = self._obs_rows.copy()
        if self.rays:
            rows = np.hstack([rows, self._ray_rows()]).astype(np.float32)
        if self.apparent_wind:
            rows = np.hstack([rows, self._apparent_wind_rows()]).astype(np.float32)
        index = self._index
        return {a: rows[index[a]] for a in agents}

    def _ray_rows(self) -> np.ndarray:
        """(A, K) range rays of every live agent ship now (rows of retired agents are zeros)."""
        w = self.world
        c = w.collider
        out = np.zeros((len(self._alive), self.rays))
        rays_module.ray_rows(self._alive, self._agent_ship, self._agent_length, w.position_m, w.heading_rad,
                             self.ray_range_L, c.circles, c.polygon_vertices, c.polygon_offsets, c.polygon_boxes,
                             c.land_vertices, c.land_offsets, c.land_boxes, c.boundary, out)
        return out

    def _apparent_wind_rows(self) -> np.ndarray:
        """(A, 2) apparent wind of every agent ship now (rows of retired agents are not read)."""
        w = self.world
        air = (0.0, 0.0) if w.wind is None else w.wind.air_velocity(w.t_s)
        ship = self._agent_ship
        return obs.apparent_wind(air, w.velocity_mps[ship], w.heading_rad[ship], self._agent_speed)

    def _sense(self) -> None:
        """The sensing kernel (:func:`marinetraffic.envs.observations.sense_kernel`) and the reward terms and
        wandering test (:func:`marinetraffic.envs.rewards.score_kernel`) of the live agents, in one numba call."""
        w = self.world
        if self._noisy:
            if self._noise_rng is None:
                self._noise_rng = np.random.Generator(
                    np.random.PCG64(np.random.SeedSequence(self.episode_seed).spawn(1)[0]))
            sensing = self.instance.sensing
            if sensing.position_noise_m > 0.0:
                self._noise[:, :2] = self._noise_rng.normal(0.0, sensing.position_noise_m, (len(self._alive), 2))
            if sensing.velocity_noise_mps > 0.0:
                self._noise[:, 2:] = self._noise_rng.normal(0.0, sensing.velocity_noise_mps, (len(self._alive), 2))
        _sense_and_score(self._agent_int, self._agent_float, w.routes.waypoints_m, w.route_leg, w.state, w.position_m,
                         w.velocity_mps, w.active, self._bodies, self._consts, self._out, self._pair, self._visible,
                         self._obs_rows, self._sense_scratch)

    def _end(self, live: list[str], hit: dict[int, list]
             ) -> tuple[dict[str, str], dict[str, bool], dict[str, bool]]:
        """End: how each live agent's episode ends this step (agents that sail on are absent), by precedence
        collision, goal (the world's route is finished), wandering (eq. 11, if enabled), time limit; and the
        PettingZoo terminations (the first three) and truncations (the time limit)."""
        timeout = self.world.step_count >= self._max_steps
        if len(live) >= _MANY_AGENTS and not hit and not timeout:
            rows = self._live_rows
            if not (self.world.route_finished[rows].any() or (self._check_wander and self._wander[rows].any())):
                return {}, dict.fromkeys(live, False), dict.fromkeys(live, False)  # nobody ends this step
        finished = self.world.route_finished.tolist()
        wander = self._wander.tolist() if self._check_wander else None
        ships = self._ship_list
        index = self._index
        endings, terminations, truncations = {}, {}, {}
        for a in live:
            k = index[a]
            # The precedence is the rewards module's (the batched env runs the same function compiled).
            code = rw.ending_code(ships[k] in hit, finished[k], wander is not None and wander[k], timeout)
            if code != rw.NO_END:
                endings[a] = ENDINGS[code]
            ending = endings.get(a)
            terminations[a] = ending is not None and ending != END_TIME
            truncations[a] = ending == END_TIME
        return endings, terminations, truncations

    def _reward(self, live: list[str], endings: dict[str, str], hit: dict[int, list]
                ) -> tuple[dict[str, float], dict[str, dict]]:
        """Reward: each live agent's reward (:func:`marinetraffic.envs.rewards.reward`) and its terms."""
        if len(live) >= _MANY_AGENTS and not endings and self.info_mode == INFO_LIGHT:
            # Nobody ended: each reward is r1 + r2 + r3, added left to right as rewards.reward does.
            rows = self._live_rows
            terms = self._terms[rows]
            step = (terms[:, 0] + terms[:, 1] + terms[:, 2]).tolist()
            # The returns and terminals are Python float lists: updated in place (a round trip through numpy
            # arrays cost twice as much at 100 agents; float64 additions either way, so the same sums).
            returns = self._returns
            terminals = self._terminals
            for k, r in zip(rows.tolist(), step):
                returns[k] += r
                terminals[k] = 0.0
            return dict(zip(live, step)), {}
        cfg = self.instance.rewards
        terms_all = self._terms.tolist()
        ships = self._ship_list
        index = self._index
        returns = self._returns
        terminals = self._terminals
        full = self.info_mode == INFO_FULL  # the light infos build no terms dicts (info_arrays has them)
        rewards, terms = {}, {}
        for a in live:
            k = index[a]
            r1, r2, r3 = terms_all[k]
            ending = endings.get(a)
            moving = ending == END_COLLISION and any(c.moving for c in hit[ships[k]])
            reward, terminal = rw.reward(cfg, ending, r1, r2, r3, moving)
            rewards[a] = reward
            returns[k] += reward
            terminals[k] = terminal
            if full:
                terms[a] = {"r1": r1, "r2": r2, "r3": r3, "terminal": terminal}
        return rewards, terms

    def _events(self, a: str, ending: str, hit: dict[int, list]) -> list[dict]:
        """What ended agent ``a``'s episode this step, for its info."""
        if ending == END_COLLISION:
            return [{"type": "collision", "with": self._describe(c), "kind": c.kind, "moving": c.moving}
                    for c in hit[self._ship_list[self._index[a]]]]
        return [{"type": ending}]

    def _leave(self, live: list[str], endings: dict[str, str], hit: dict[int, list]) -> None:
        """Agents that ended leave ``agents``, their ships (and wrecked traffic) the water."""
        w = self.world
        if hit or endings:
            # Retiring zeroes a ship's velocity: a NavState of this step someone holds keeps the step's values, and
            # one built later (full_info, nav) reads them too.
            self._step_velocity = w.velocity_mps.copy()
            f = self._frame_ref() if self._frame_ref is not None else None
            if f is not None and f.velocity is w.velocity_mps:
                f.velocity = self._step_velocity
        for ship in hit:
            w.retire(ship)
        if endings:
            self._ended.update(endings)
            for a in endings:
                k = self._index[a]
                w.retire(self._ship_list[k])
                self._alive[k] = False
            self.agents = [a for a in live if a not in endings]
            self._live_rows = np.flatnonzero(self._alive)
        else:
            self.agents = list(live)

    # ---- infos and state ------------------------------------------------------------------------------------------

    def _describe(self, contact) -> str:
        if contact.kind == KIND_SHIP:
            return self.world.names[contact.other]
        if contact.kind == "static":
            return self._static_names[contact.other]
        return contact.kind

    def _nav_frame(self) -> "_NavFrame":
        """This step's :class:`_NavFrame`, shared by every agent's NavState (the env keeps only a weak reference:
        the frame lives as long as someone holds one of the step's NavStates)."""
        f = self._frame_ref() if self._frame_ref is not None else None
        if f is None:
            f = _NavFrame(self, self.world)
            if self._step_velocity is not None:  # built after this step's retirements (light infos)
                f.velocity = self._step_velocity
            self._frame_ref = weakref.ref(f)
        return f

    def _detach_nav(self) -> None:
        """Before the buffers change: if anyone still holds a NavState of the last step, its frame takes copies."""
        ref = self._frame_ref
        if ref is not None:
            f = ref()
            if f is not None:
                f.detach()
            self._frame_ref = None
        self._step_velocity = None

    def _info(self, a: str, terms: dict, ended: str | None, hit: dict[int, list]) -> dict:
        """Info: agent ``a``'s info dict after this reset or step (``ended``: how its episode ended, if it did)."""
        events = [] if ended is None else self._events(a, ended, hit)
        if self.world.new_envelope_events:  # any MMG ship that left its validity envelope this step (or reset)
            events = events + [e.as_dict() for e in self.world.new_envelope_events]
        if self.world.new_traffic_contacts:  # two scripted ships started touching this step (or at reset)
            events = events + [e.as_dict() for e in self.world.new_traffic_contacts]
        k = self._index[a]
        crit = int(self._critical[k])
        if crit >= 0:
            name, kind = self._target_names[crit]
            critical = {"name": name, "kind": kind}
            L = self._length_list[k]
            cr = float(self._cr[k, crit])
            dcpa_L = float(self._dcpa[k, crit]) / L
            tcpa_nd = float(self._tcpa[k, crit]) * self._speed_list[k] / L
        else:
            critical, cr, dcpa_L, tcpa_nd = None, 0.0, math.inf, 0.0
        return {"reward_terms": terms, "cr": cr, "dcpa_L": dcpa_L, "tcpa_nd": tcpa_nd, "critical": critical,
                "events": events, "end": ended, "nav": NavState(self._nav_frame(), k), "return": self._returns[k],
                "step": self.world.step_count}

    def _light_infos(self, live: list[str], endings: dict[str, str], hit: dict[int, list]) -> dict[str, dict]:
        """The ``infos="light"`` infos: per agent ``"events"`` (if any, the same list as the full info's) and
        ``"end"`` (on the step its episode ends); an empty dict otherwise."""
        envelope = self.world.new_envelope_events
        if not endings and not envelope:
            return {a: {} for a in live}
        infos = {}
        for a in live:
            ended = endings.get(a)
            events = [] if ended is None else self._events(a, ended, hit)
            if envelope:
                events = events + [e.as_dict() for e in envelope]
            info = {"events": events} if events else {}
            if ended is not None:
                info["end"] = ended
            infos[a] = info
        return infos

    def _last_live(self, what: str) -> tuple[list[str], dict[str, str], dict[int, list]]:
        if self.world is None:
            raise RuntimeError(f"call reset() before {what}")
        return self._last

    def info_arrays(self) -> dict[str, Any]:
        """The per-agent values of the full infos of the last ``reset`` or ``step``, as arrays over
        ``possible_agents`` (built on each call; for ``infos="light"``, but valid in either mode).

        ``live`` (bool: the agent was live in that step, so the other rows are defined; rows of agents that had
        already left are NaN, ``critical`` -1); ``reward_terms`` (A, 4): r1, r2, r3, terminal (zeros after a reset);
        ``cr``, ``dcpa_L``, ``tcpa_nd`` of the critical body (0, inf, 0 when there is none); ``critical``: its index
        (ships in ``snapshot().names`` order, then the static bodies; -1 for none); ``return``; ``step``.  The
        values are exactly those of ``full_info`` (and of the infos of ``infos="full"``)."""
        live, _, _ = self._last_live("info_arrays()")
        n = len(self.possible_agents)
        k = np.array([self._index[a] for a in live], dtype=np.int64)
        alive = np.zeros(n, dtype=bool)
        alive[k] = True
        terms = np.full((n, 4), np.nan)
        if self._last_was_reset:
            terms[k] = 0.0
        else:
            terms[k, :3] = self._terms[k]
            terms[k, 3] = np.asarray(self._terminals)[k]
        critical = np.full(n, risk.NO_OBSTACLE, dtype=np.int64)
        critical[k] = self._critical[k]
        cr, dcpa_L, tcpa_nd, returns = (np.full(n, np.nan) for _ in range(4))
        cr[k], dcpa_L[k], tcpa_nd[k] = 0.0, math.inf, 0.0
        rows = k[critical[k] >= 0]
        c = critical[rows]
        L = self._agent_length[rows]
        cr[rows] = self._cr[rows, c]
        dcpa_L[rows] = self._dcpa[rows, c] / L
        tcpa_nd[rows] = self._tcpa[rows, c] * self._agent_speed[rows] / L
        returns[k] = np.asarray(self._returns)[k]
        return {"live": alive, "reward_terms": terms, "cr": cr, "dcpa_L": dcpa_L, "tcpa_nd": tcpa_nd,
                "critical": critical, "return": returns, "step": self.world.step_count}

    def full_info(self, agent: str) -> dict:
        """Agent ``agent``'s full info of the last ``reset`` or ``step`` (``nav`` included), built now: equal to
        what ``infos="full"`` returns for it.  Only for an agent live in that step; ask before the next ``step``."""
        live, endings, hit = self._last_live("full_info()")
        if agent not in self._index or agent not in live:
            raise KeyError(f"{_shown_action(agent)} was not a live agent in the last step; the agents live then: "
                           f"{live}")
        k = self._index[agent]
        if self._last_was_reset:
            terms = dict(_NO_TERMS)
        else:
            r1, r2, r3 = self._terms[k].tolist()
            terms = {"r1": r1, "r2": r2, "r3": r3, "terminal": self._terminals[k]}
        return self._info(agent, terms, endings.get(agent), hit)

    def nav(self, agent: str) -> "NavState":
        """Agent ``agent``'s :class:`NavState` of the last ``reset`` or ``step`` (``full_info(agent)["nav"]``)."""
        live, _, _ = self._last_live("nav()")
        if agent not in self._index or agent not in live:
            raise KeyError(f"{_shown_action(agent)} was not a live agent in the last step; the agents live then: "
                           f"{live}")
        return NavState(self._nav_frame(), self._index[agent])

    def snapshot(self) -> "EnvSnapshot":
        """A read-only picture of the env after its last ``reset`` or ``step`` (:class:`EnvSnapshot`; copies, so it
        does not change when the env steps on).  What recorders and renderers read."""
        w = self.world
        if w is None:
            raise RuntimeError("call reset() before snapshot()")
        n_agents = len(self.possible_agents)
        crit = self._critical.copy()
        rows = np.arange(n_agents)
        has = crit >= 0
        cr = np.zeros(n_agents)
        cr[has] = self._cr[rows[has], crit[has]]
        bodies = np.vstack([w.position_m, self._static_pos])
        crit_pos = np.full((n_agents, 2), np.nan)
        crit_pos[has] = bodies[crit[has]]
        rudder = np.full(w.n, np.nan)
        rudder[w.mmg_ids] = w.state[:, 6]
        trails = {}
        if self.render_mode is not None:
            cap = self._trail_xy.shape[1]
            for i, name in enumerate(w.names):
                c = int(self._trail_count[i]) if self.trail_length > 0 else 0
                ring = self._trail_xy[i]
                trails[name] = ring[:c].copy() if c <= cap else np.roll(ring, -(c % cap), axis=0)
        return EnvSnapshot(
            step=w.step_count, t_s=w.t_s, agents=tuple(self.agents), possible_agents=tuple(self.possible_agents),
            endings=dict(self._ended), names=w.names, position_m=w.position_m.copy(),
            velocity_mps=w.velocity_mps.copy(), heading_rad=w.heading_rad.copy(), rudder_rad=rudder,
            active=w.active.copy(), agent_ships=self._agent_ship.copy(), routes_m=w.routes.waypoints_m.copy(),
            route_len=w.routes.count.copy(), route_leg=w.route_leg.copy(), route_finished=w.route_finished.copy(),
            critical=crit, critical_cr=cr, critical_position_m=crit_pos, static_position_m=self._static_pos.copy(),
            static_size_m=self._static_size.copy(), static_names=tuple(self._static_names), trails=trails)

    def state(self) -> np.ndarray:
        """Global state: per vessel [x/L, y/L, cos psi, sin psi, vx/U, vy/U, size/L, active] in the reference
        ship's units, then t U / L."""
        w = self.world
        if w is None:
            raise RuntimeError("call reset() before state()")
        L = self.instance.reference_length_m
        U = self.instance.reference_speed_mps
        table = np.column_stack([w.position_m / L, np.cos(w.heading_rad), np.sin(w.heading_rad),
                                 w.velocity_mps / U, w.size_m / L, w.active.astype(float)])
        return np.concatenate([table.ravel(), [w.t_s * U / L]]).astype(np.float32)

    @property
    def state_space(self) -> spaces.Box:
        n = len(self.scenario.sample(self._probe_seed()).vessels)
        return spaces.Box(low=-np.inf, high=np.inf, shape=(8 * n + 1,), dtype=np.float32)

    # ---- rendering ------------------------------------------------------------------------------------------------

    def _record_trails(self) -> None:
        if self.trail_length <= 0:
            return
        w = self.world
        ids = np.flatnonzero(w.active)
        self._trail_xy[ids, self._trail_count[ids] % self.trail_length] = w.position_m[ids]
        self._trail_count[ids] += 1

    def render(self):
        if self.render_mode is None:
            return None
        from ..viz.episode import Renderer

        if self._renderer is None:
            self._renderer = Renderer(human=self.render_mode == "human")
        frame = self._renderer.draw(self)
        return frame if self.render_mode == "rgb_array" else None

    def close(self):
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None


_OUT_TERMS = obs.OUT_SIZE
_OUT_WANDER = _OUT_TERMS + 3
_OUT_SIZE = _OUT_WANDER + 1
"""Columns of the fused kernel's float output: the sensing kernel's, then the reward terms r1, r2, r3 and the
wandering test (1.0 or 0.0)."""


@numba.njit(cache=True, nogil=True)
def _sense_and_score(agent_int, agent_float, waypoints, leg, state, pos, vel, active, bodies, consts, out, pair,
                     visible, observation, nearest):
    """The observe phase's sensing and the reward phase's terms in one numba call (each written once, in its
    module): :func:`marinetraffic.envs.observations.sense_kernel`, then
    :func:`marinetraffic.envs.rewards.score_kernel` on the errors it wrote.  ``consts`` holds the sensing constants,
    then the reward constants; ``out`` the sensing outputs, then the reward terms and the wandering test;
    ``nearest`` the sensing's scratch (:func:`marinetraffic.envs.observations.sense_scratch`)."""
    obs.sense_kernel_into(agent_int, agent_float, waypoints, leg, state, pos, vel, active, bodies,
                          consts[:obs.N_CONSTANTS], out[:, :obs.OUT_SIZE], pair, visible, observation, nearest)
    rw.score_kernel(active, agent_int[:, obs.AI_SHIP], agent_int[:, obs.AI_ROUTE_LEN], waypoints, leg, pos, vel,
                    out[:, obs.OUT_OWN:obs.OUT_OWN + 3], consts[obs.N_CONSTANTS:], out[:, _OUT_TERMS:_OUT_TERMS + 3],
                    out[:, _OUT_WANDER])


def _frozen(*arrays: np.ndarray) -> None:
    for a in arrays:
        a.setflags(write=False)


@dataclass(frozen=True)
class EnvSnapshot:
    """A read-only picture of a :class:`MarineTrafficEnv` after a ``reset`` or ``step`` (:meth:`~MarineTrafficEnv.
    snapshot`).  Arrays are the snapshot's own read-only copies; SI units, x north / y east.

    Episode: ``step``, ``t_s``, ``agents`` (live), ``possible_agents``, ``endings`` (agent -> how it ended, for
    those that left).  World, per ship (``names`` order): ``position_m``, ``velocity_mps`` (over ground),
    ``heading_rad``, ``rudder_rad`` (actual rudder angle, NaN for kinematic ships), ``active``.  Agents (in
    ``possible_agents`` order): ``agent_ships`` (their ship indices), ``routes_m`` (K, 2 per agent: start, then the
    route points, padded with the last), ``route_len``, ``route_leg`` (0-based: leg k runs from point k to point
    k + 1), ``route_finished``, ``critical`` (index of the critical body: ships first, then the static bodies;
    -1 for none), ``critical_cr``, ``critical_position_m`` (NaN for none).  Static bodies (circles, then polygons by
    their centroid and bounding radius): ``static_position_m``, ``static_size_m``, ``static_names``.  ``trails``:
    ship name -> its recent positions (T, 2), oldest first; kept only when rendering (empty otherwise).
    """

    step: int
    t_s: float
    agents: tuple[str, ...]
    possible_agents: tuple[str, ...]
    endings: Mapping[str, str]
    names: tuple[str, ...]
    position_m: np.ndarray
    velocity_mps: np.ndarray
    heading_rad: np.ndarray
    rudder_rad: np.ndarray
    active: np.ndarray
    agent_ships: np.ndarray
    routes_m: np.ndarray
    route_len: np.ndarray
    route_leg: np.ndarray
    route_finished: np.ndarray
    critical: np.ndarray
    critical_cr: np.ndarray
    critical_position_m: np.ndarray
    static_position_m: np.ndarray
    static_size_m: np.ndarray
    static_names: tuple[str, ...]
    trails: Mapping[str, np.ndarray]

    def __post_init__(self):
        _frozen(self.position_m, self.velocity_mps, self.heading_rad, self.rudder_rad, self.active, self.agent_ships,
                self.routes_m, self.route_len, self.route_leg, self.route_finished, self.critical, self.critical_cr,
                self.critical_position_m, self.static_position_m, self.static_size_m, *self.trails.values())
        object.__setattr__(self, "endings", types.MappingProxyType(dict(self.endings)))
        object.__setattr__(self, "trails", types.MappingProxyType(dict(self.trails)))

    def waypoint_m(self, k: int) -> np.ndarray:
        """The current waypoint (end of the current leg) of agent ``k`` (index in ``possible_agents``)."""
        return self.routes_m[k, min(int(self.route_leg[k]) + 1, int(self.route_len[k]) - 1)]


class _NavEpisode(NamedTuple):
    """What every :class:`NavState` of an episode shares and nothing changes during it (built once per episode)."""

    static_pos: np.ndarray
    size: np.ndarray
    moving: np.ndarray
    rows: np.ndarray
    ships: np.ndarray
    routes: np.ndarray
    route_len: np.ndarray
    length: np.ndarray
    speed: np.ndarray
    agent_size: np.ndarray
    polygons: tuple
    static: "_NavStatic"


class _NavStatic:
    """The episode's :class:`marinetraffic.gnc.chart.Chart` and the agents' engine telegraphs
    (:mod:`marinetraffic.sim.telegraph`), each built on first use (a policy that never asks for them costs nothing)
    and then shared by every NavState of the episode."""

    __slots__ = ("_instance", "_hulls", "_chart", "_telegraphs")

    def __init__(self, instance, hulls):
        self._instance = instance
        self._hulls = hulls
        self._chart = None
        self._telegraphs = {}

    def chart(self):
        if self._chart is None:
            from ..gnc.chart import Chart

            self._chart = Chart.from_instance(self._instance)
        return self._chart

    def telegraph(self, k: int):
        if k not in self._telegraphs:
            self._telegraphs[k] = telegraph.for_vessel(self._hulls[k])
        return self._telegraphs[k]


class _NavFrame:
    """What every agent's :class:`NavState` of one step reads: the step's world and sensing buffers.

    The frame first refers to the live buffers (no copies: an info nobody keeps costs nothing).  The env holds
    only a weak reference to it; before the buffers change it calls :meth:`detach` if the frame is still alive
    (someone kept a NavState of the step), and the frame then holds copies (cost, measured: a weak reference per
    step, about 0.1 us, against about 1 us for copying the five buffers every step, 5 % of a single-ship step).
    Velocities are copied also when ships retire at the end of the step (retiring zeroes a ship's velocity).
    """

    __slots__ = ("t_s", "state", "position", "velocity", "leg", "visible", "e", "__weakref__")

    def __init__(self, env: MarineTrafficEnv, w: World):
        self.t_s = w.t_s
        self.state = w.state
        self.position = w.position_m
        self.velocity = w.velocity_mps
        self.leg = w.route_leg
        self.visible = env._visible
        self.e = env._nav_episode

    def detach(self) -> None:
        self.state = self.state.copy()
        self.position = self.position.copy()
        self.velocity = self.velocity.copy()
        self.leg = self.leg.copy()
        self.visible = self.visible.copy()


class NavState:
    """Ground truth about one agent ship at one instant, for privileged classical baselines (``infos[a]["nav"]``).

    Own ship (SI, x north / y east): ``position_m``, ``velocity_mps`` (over ground), ``heading_rad``, ``u_mps``,
    ``v_mps`` (through the water), ``r_radps``, ``delta_rad``, ``length_m``, ``design_speed_mps``, ``size_m``;
    route: ``leg_index`` (0-based), ``leg_start_m``, ``leg_end_m``, ``route_m`` (the current waypoint and the rest);
    ``t_s``; every visible body (other ships, moving and static obstacles): ``obstacles`` (a dict of arrays
    ``position_m``, ``velocity_mps``, ``size_m``, ``moving``); ``polygons``: static polygons and land; ``chart``: the
    scenario's static map (land, static polygons and circles, the area boundary) as a
    :class:`marinetraffic.gnc.chart.Chart`, built once per episode on first access; ``telegraph``: own ship's speed
    command mapping (:class:`marinetraffic.sim.telegraph.Telegraph`: the speeds a ``rudder+speed`` fraction of -1, 0
    and +1 stands for).

    The values are those of the step the env built it in (held in the step's shared :class:`_NavFrame`, copied
    only if the info outlives the step); the fields are derived on access, so that an info nobody reads costs
    little.
    """

    __slots__ = ("_f", "_k")

    def __init__(self, frame: _NavFrame, k: int):
        self._f = frame
        self._k = k

    @property
    def _row(self) -> np.ndarray:
        return self._f.state[self._f.e.rows[self._k]]

    @property
    def _ship(self) -> int:
        return int(self._f.e.ships[self._k])

    @property
    def _leg(self) -> int:
        return int(self._f.leg[self._k])

    @property
    def _route(self) -> np.ndarray:
        return self._f.e.routes[self._k]

    position_m = property(lambda self: self._f.position[self._ship].copy())
    velocity_mps = property(lambda self: self._f.velocity[self._ship].copy())
    heading_rad = property(lambda self: float(self._row[2]))
    u_mps = property(lambda self: float(self._row[3]))
    v_mps = property(lambda self: float(self._row[4]))
    r_radps = property(lambda self: float(self._row[5]))
    delta_rad = property(lambda self: float(self._row[6]))
    length_m = property(lambda self: float(self._f.e.length[self._k]))
    design_speed_mps = property(lambda self: float(self._f.e.speed[self._k]))
    size_m = property(lambda self: float(self._f.e.agent_size[self._k]))
    t_s = property(lambda self: self._f.t_s)
    polygons = property(lambda self: self._f.e.polygons)
    chart = property(lambda self: self._f.e.static.chart())
    telegraph = property(lambda self: self._f.e.static.telegraph(self._k))
    leg_index = property(lambda self: self._leg)
    leg_start_m = property(lambda self: self._route[self._leg])
    leg_end_m = property(lambda self: self._route[self._leg + 1])
    route_m = property(lambda self: self._route[self._leg + 1:int(self._f.e.route_len[self._k])])


    @property
    def obstacles(self) -> dict[str, np.ndarray]:
        f = self._f
        e = f.e
        seen = f.visible[self._k]
        return {"position_m": np.vstack([f.position, e.static_pos])[seen],
                "velocity_mps": np.vstack([f.velocity, np.zeros_like(e.static_pos)])[seen],
                "size_m": e.size[seen], "moving": e.moving[seen]}

    def __getitem__(self, name: str):
        """Dict-style access (``nav["leg_end_m"]``) for convenience."""
        return getattr(self, name)

    def __eq__(self, other) -> bool:
        if not isinstance(other, NavState):
            return NotImplemented
        a, b = self._f, other._f
        same = (np.array_equal(self._row, other._row) and self._ship == other._ship and self._leg == other._leg
                and np.array_equal(a.visible[self._k], b.visible[other._k]) and self.t_s == other.t_s
                and np.array_equal(self._route, other._route))
        return same and all(np.array_equal(x, y) for x, y in (
            (a.position, b.position), (a.velocity, b.velocity), (a.e.static_pos, b.e.static_pos), (a.e.size, b.e.size),
            (a.e.moving, b.e.moving)))

    __hash__ = None

    def __repr__(self) -> str:
        return (f"NavState(position_m={self.position_m}, heading_rad={self.heading_rad:.4f}, "
                f"leg_index={self.leg_index}, t_s={self.t_s:.1f})")


def check_seed(seed) -> int:
    """A reset seed must be a non-negative integer (a float is not silently truncated, a bool is not 0 or 1)."""
    if type(seed) is bool or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"seed must be a non-negative integer or None, got {_shown_action(seed)}")
    return int(seed)


def _discrete_index(action, n: int) -> int | None:
    """``action`` as an index 0..n-1 of a Discrete(n) space, or None if it is not one (a bool, a float, a string,
    an integer out of range)."""
    kind = type(action)
    if kind is int or (kind is not bool and isinstance(action, np.integer)):
        return int(action) if 0 <= action < n else None
    if kind is np.ndarray and action.shape == () and np.issubdtype(action.dtype, np.integer) and 0 <= int(action) < n:
        return int(action)
    return None


def _box_values(action, size: int, space: str, hint: str) -> list[float]:
    """The ``size`` finite numbers of a Box action (one: a number, or a 1-element array, list or tuple; more: an
    array, list or tuple of that many); raises ``ValueError`` naming the space otherwise (nothing is clipped
    here)."""
    kind = type(action)
    values = None
    if size == 1 and (kind is float or (kind is not bool and isinstance(action, (int, np.floating, np.integer)))):
        values = [float(action)]
    elif kind is np.ndarray and action.size == size and action.ndim <= 1 and action.dtype.kind in "fiu":
        values = [float(x) for x in action.reshape(-1)]
    elif kind in (list, tuple) and len(action) == size and all(
            type(x) is not bool and isinstance(x, (int, float, np.integer, np.floating)) for x in action):
        values = [float(x) for x in action]
    if values is None:
        raise ValueError(f"action {_shown_action(action)} is not in the action space {space}: give {hint}")
    if not all(math.isfinite(x) for x in values):
        what = "rudder command" if size == 1 else "rudder and speed commands"
        raise ValueError(f"{what} must be finite, got {_shown_action(action)}")
    return values


def _shown_action(value) -> str:
    """A value for an error message: its repr cut to 60 characters, and its type."""
    text = repr(value)
    text = text if len(text) <= 60 else text[:57] + "..."
    return f"{text} ({type(value).__name__})"


def parallel_env(scenario, **kwargs) -> MarineTrafficEnv:
    """The PettingZoo parallel environment for ``scenario`` (an id like ``"head-on-v1"`` or a YAML path)."""
    return MarineTrafficEnv(scenario, **kwargs)


def env(scenario, **kwargs):
    """The same environment as a PettingZoo AEC env (agents act in turn), for AEC-only tooling."""
    from pettingzoo.utils.conversions import parallel_to_aec

    return parallel_to_aec(MarineTrafficEnv(scenario, **kwargs))
