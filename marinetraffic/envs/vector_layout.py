"""How the batched env (:mod:`.vector`) stores N episodes: every array of one episode's world and sensing state
as one row of a per-field array (rows, *shape), one row per copy.

A field is one array of the standard env's state (the world's MMG state, the autopilots' guidance state, the
sensing tables, ...) with a shape whose first dimension is counted per episode (ships, MMG ships, autopilot ships,
targets, ...: the paper's dynamic distribution draws 1 to 4 obstacles) and whose other dimensions are fixed or
padded to the layout's capacity: the batched kernel takes a view of exactly the episode's shape (``a[c, :count]``;
the world's kernels read counts from shapes), with no copy.  (One array per field rather than one flat row per
copy: a reshaped view costs numba about 40 ns, a slice about 1 ns, and a step takes some fifty views.)  Capacities start at the largest episode seen and grow when a larger one comes
(:meth:`Layout.grown`, :func:`relayout`).

The packing reads the standard env right after its own ``reset(seed)`` (:func:`pack_episode`), so that a copy's
first state is the standard env's, by construction, not a second implementation of it.

The hull parameters are kept as the world keeps them (:func:`marinetraffic.sim.world.packed_hull_params`): one row
per distinct hull, in one table that every copy and queued episode shares (:class:`ParamTable`), and per copy each
MMG ship's row of that table (the ``param_index`` field), through which the world's step reads them.  A fleet of
1 000 KCS is then one 1.6 kB row that every ship reads, not a block of 1 000 equal rows (1.6 MB, beyond the L2
cache), for 1 000 indices (8 kB) per copy.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..sim import telegraph
from ..sim import world as world_module
from ..sim.dynamics import kernel as dyn_kernel
from ..sim.dynamics import weather
from . import observations as obs
from . import rewards as rw

# Count symbols: the first dimension of a field; each episode has its own count (column of the N field).
COUNT_SYMBOLS = ("S", "M", "P", "T", "H", "R", "C", "G1", "V", "LG1", "LV", "B", "K", "I", "ST")
"""S ships, M MMG ships, P autopilot ships, T sensing targets (ships then static bodies), H hull ships, R circular
ships, C static circles, G1 static polygons + 1 (offsets), V their vertices, LG1 land polygons + 1, LV their
vertices, B boundary vertices, K constant-velocity ships, I world step ids, ST static sensing bodies."""
# Padded inner dimensions (capacities, not counted per episode).
INNER_SYMBOLS = ("KA", "KP", "ECOL")
"""KA agent route points, KP autopilot route points, ECOL environment columns."""

(N_S, N_M, N_P, N_T, N_H, N_R, N_C, N_G1, N_V, N_LG1, N_LV, N_B, N_K, N_I, N_ST) = range(len(COUNT_SYMBOLS))
N_HAS_ENV, N_GUSTS, N_MAX_STEPS, N_WANDER, N_AGENT_HULL, N_AGENT, N_SEED, N_STEP, N_ENVELOPE = range(
    len(COUNT_SYMBOLS), len(COUNT_SYMBOLS) + 9)
N_SIZE = N_ENVELOPE + 1
"""Columns of the per-copy int field ``n``: the counts, then flags and scalars (weather environment rows present,
gusting wind, time limit, wandering enabled, the agent's index among the hull ships and among all ships, the
episode seed, the step count, envelope events so far)."""

_WATCH = world_module._WATCH_SIZE
STEP_CONSTS_SIZE = 6
"""Entries of ``World._step_consts`` (current x, y, dt, waypoint and success radii, the waypoint rule); checked
against every packed episode (:func:`pack_episode`), so that a change of the world's packing is an error here, not
a misread constant."""
_G = weather.GUST_COMPONENTS

FIELDS = (
    # name, buffer ("f" float64, "i" int64, "b" bool), shape (first: a count symbol or an int)
    ("ap_table", "f", ("P", 8)),
    ("ap_wp", "f", ("P", "KP", 2)),
    ("y_int", "f", ("P",)),
    ("beta_hat", "f", ("P",)),
    ("pid", "f", ("P", 4)),
    ("z", "f", ("P",)),
    ("prev_error", "f", ("P",)),
    ("psi_d", "f", ("P",)),
    ("state", "f", ("M", dyn_kernel.STATE_SIZE)),
    ("command", "f", ("M", 2)),
    ("watch", "f", ("M", _WATCH)),
    ("environment", "f", ("M", "ECOL")),
    ("step_consts", "f", (STEP_CONSTS_SIZE,)),
    ("position", "f", ("S", 2)),
    ("velocity", "f", ("S", 2)),
    ("heading", "f", ("S",)),
    ("size", "f", ("S",)),
    ("circle_radius", "f", ("S",)),
    ("agent_wp", "f", (1, "KA", 2)),
    ("agent_float", "f", (1, obs.AF_SIZE_TOTAL)),
    ("bodies", "f", ("T", 3)),
    ("consts", "f", (obs.N_CONSTANTS + 5,)),
    ("static_pos", "f", ("ST", 2)),
    ("static_size", "f", ("ST",)),
    ("hull_length", "f", ("H",)),
    ("hull_beam", "f", ("H",)),
    ("circles", "f", ("C", 3)),
    ("pv", "f", ("V", 2)),
    ("pbox", "f", ("G1", 4)),
    ("lv", "f", ("LV", 2)),
    ("lbox", "f", ("LG1", 4)),
    ("bv", "f", ("B", 2)),
    ("collide", "f", (1,)),  # the hull outlines' bow fraction
    ("safety", "f", ("H",)),  # each hull ship's safety radius (the agent's the scenario's, traffic's 0)
    ("const_start", "f", ("K", 2)),
    ("const_velocity", "f", ("K", 2)),
    ("terminal", "f", (4,)),  # rewards.terminal_constants
    ("gust", "f", (3, _G)),  # frequencies, amplitudes, phases
    ("wind", "f", (2,)),  # mean speed, from
    ("clock", "f", (2,)),  # t_s, the episode's return so far
    ("telegraph", "f", (3,)),  # the agent's rpm anchors (rev/s): speed fractions -1, 0, +1 (sim.telegraph)
    ("ids", "i", ("I",)),
    ("param_index", "i", ("M",)),  # each MMG ship's row of the shared hull parameter table (ParamTable)
    ("ap_leg", "i", ("P",)),
    ("agent_leg", "i", (1,)),
    ("agent_int", "i", (1, 4)),
    ("hull_ids", "i", ("H",)),
    ("circle_ids", "i", ("R",)),
    ("const_ids", "i", ("K",)),
    ("poff", "i", ("G1",)),
    ("loff", "i", ("LG1",)),
    ("n", "i", (N_SIZE,)),
    ("ap_finished", "b", ("P",)),
    ("primed", "b", ("P",)),
    ("active", "b", ("S",)),
    ("agent_finished", "b", (1,)),
    ("moving", "b", ("S",)),
)
FIELD_NAMES = tuple(f[0] for f in FIELDS)
FIELD_GROUPS = tuple(dict.fromkeys((buf, len(dims)) for _, buf, dims in FIELDS))
"""The fields' (buffer kind, dimensions per row) in order of first use: the fields of one group share one numba
type, so the kernel copies a group in a plain loop (:func:`grouped`)."""
F = {name: k for k, name in enumerate(FIELD_NAMES)}
"""Field name -> its index in the buffers tuple."""


_DTYPES = {"f": np.float64, "i": np.int64, "b": np.bool_}
_ROUTE_FIELDS = ("ap_wp", "agent_wp")


@dataclass(frozen=True)
class Layout:
    """The capacities of every count and inner symbol; the buffers are one array per field, (rows, *shape) with the
    shape at these capacities (:meth:`allocate`), in :data:`FIELDS` order (the kernel unpacks them in that order)."""

    caps: tuple[tuple[str, int], ...]

    def __post_init__(self):
        cap = dict(self.caps)
        shapes = {name: tuple(d if isinstance(d, int) else cap[d] for d in dims) for name, _, dims in FIELDS}
        object.__setattr__(self, "_shapes", shapes)
        inner = np.array([cap[s] for s in INNER_SYMBOLS], dtype=np.int64)
        inner.setflags(write=False)
        object.__setattr__(self, "inner", inner)

    @property
    def cap(self) -> dict[str, int]:
        return dict(self.caps)

    def shape(self, name: str) -> tuple[int, ...]:
        return self._shapes[name]

    def fits(self, counts: dict[str, int]) -> bool:
        cap = self.cap
        return all(counts[s] <= cap[s] for s in counts)

    def grown(self, counts: dict[str, int]) -> "Layout":
        cap = self.cap
        return Layout(tuple((s, max(cap[s], counts[s])) for s in COUNT_SYMBOLS + INNER_SYMBOLS))

    @staticmethod
    def for_counts(counts: dict[str, int]) -> "Layout":
        return Layout(tuple((s, max(int(counts[s]), 1)) for s in COUNT_SYMBOLS + INNER_SYMBOLS))

    def allocate(self, rows: int) -> tuple[np.ndarray, ...]:
        return tuple(np.zeros((rows, *self._shapes[name]), dtype=_DTYPES[buf]) for name, buf, _ in FIELDS)

    def view(self, buffers, row: int, name: str) -> np.ndarray:
        """Field ``name`` of row ``row`` at its full capacity shape (a view)."""
        return buffers[F[name]][row]

    def write(self, buffers, row: int, episode: dict[str, np.ndarray]) -> None:
        """Store one packed episode (:func:`pack_episode`) in row ``row``; the space past its counts is zeroed."""
        for b in buffers:
            b[row] = 0
        for name, value in episode.items():
            target = buffers[F[name]][row]
            value = np.asarray(value)
            target[tuple(slice(0, d) for d in value.shape)] = value
            if name in _ROUTE_FIELDS and value.shape[1] and target.shape[1] > value.shape[1]:
                # Route rows past the count repeat the last waypoint, as route.Routes pads them.
                target[:value.shape[0], value.shape[1]:] = value[:, -1:]


def grouped(slots, queue) -> tuple[tuple[tuple[np.ndarray, np.ndarray], ...], ...]:
    """The (slot field, queue field) pairs of two buffer sets, grouped by :data:`FIELD_GROUPS` (one tuple per
    group, each of one numba type): what the kernel's auto-reset copies."""
    kinds = [(buf, len(dims)) for _, buf, dims in FIELDS]
    return tuple(tuple((a, b) for a, b, k in zip(slots, queue, kinds) if k == group) for group in FIELD_GROUPS)


def relayout(old: Layout, new: Layout, buffers, rows: int, filled: int):
    """Buffers of ``rows`` rows in layout ``new`` (larger capacities) holding the first ``filled`` rows of
    ``buffers``."""
    out = new.allocate(rows)
    for k, (name, _, _) in enumerate(FIELDS):
        value = buffers[k][:filled]
        out[k][(slice(0, filled),) + tuple(slice(0, d) for d in value.shape[1:])] = value
        if name in _ROUTE_FIELDS and out[k].shape[2] > value.shape[2]:
            out[k][:filled, :, value.shape[2]:] = value[:, :, -1:]
    return out


def pack_episode(env, seed: int, params: "ParamTable") -> tuple[dict[str, np.ndarray], dict[str, int]]:
    """The fields and counts of the episode a standard :class:`~marinetraffic.envs.parallel.MarineTrafficEnv`
    has just started (``env.reset(seed=seed)``), read from its world and sensing buffers; its hulls' parameter rows
    go into the shared table ``params`` (``param_index``: its MMG ships' rows there)."""
    w = env.world
    inst = env.instance
    g, p = w._ap_guidance, w._ap_autopilot
    c = w._collider
    n_ap = len(w.autopilot_ids)
    n_mmg = len(w.mmg_ids)
    env_rows = w.environment
    has_env = env_rows is not None
    agent = int(w.agent_ids[0])
    hull_ids = w._hull_ids.astype(np.int64)
    agent_hull = int(np.flatnonzero(hull_ids == agent)[0])
    gust = np.zeros((3, _G))
    wind = np.zeros(2)
    if w._gusts:
        f, a, ph = w.wind._components
        gust[0, :len(f)], gust[1, :len(a)], gust[2, :len(ph)] = f, a, ph
        wind[:] = (w.wind.speed_mps, w.wind.from_rad)
    if w._step_consts.shape != (STEP_CONSTS_SIZE,):
        raise RuntimeError(f"World._step_consts has {w._step_consts.shape[0]} entries; the batched env's layout "
                           f"packs {STEP_CONSTS_SIZE} (vector_layout.STEP_CONSTS_SIZE)")
    tel = telegraph.for_vessel(w.hulls[agent])
    n = np.zeros(N_SIZE, dtype=np.int64)
    ap_wp = w._ap_routes.waypoints_m
    agent_wp = w.routes.waypoints_m
    fields = {
        "ap_table": w._ap_table, "ap_wp": ap_wp, "y_int": g.y_int_m, "beta_hat": g.beta_hat_rad,
        "pid": w._pid_table, "z": p.integral_rad_s, "prev_error": p.prev_error_rad, "psi_d": w._psi_d,
        "state": w.state, "command": w.command, "watch": w._envelope_watch,
        "step_consts": w._step_consts, "position": w.position_m, "velocity": w.velocity_mps,
        "heading": w.heading_rad, "size": w.size_m, "circle_radius": np.nan_to_num(w.circle_radius_m),
        "agent_wp": agent_wp, "agent_float": env._agent_float, "bodies": env._bodies,
        "consts": env._consts, "static_pos": env._static_pos, "static_size": env._static_size,
        "hull_length": w._hull_length, "hull_beam": w._hull_beam, "circles": c.circles,
        "pv": c.polygon_vertices, "pbox": c.polygon_boxes, "lv": c.land_vertices, "lbox": c.land_boxes,
        "bv": c.boundary, "collide": np.array([c.bow_fraction]), "safety": w._safety_m[hull_ids],
        "const_start": w._constant_start, "const_velocity": w._constant_velocity,
        "terminal": np.array(rw.terminal_constants(inst.rewards)), "gust": gust, "wind": wind,
        "clock": np.array([w.t_s, 0.0]), "telegraph": np.array([tel.rps_low, tel.rps_design, tel.rps_high]),
        "ids": w._step_ids, "param_index": params.index(w._hull_params, w._param_index), "ap_leg": g.leg,
        "agent_leg": w._route_leg, "agent_int": env._agent_int, "hull_ids": hull_ids,
        "circle_ids": w._circle_ids.astype(np.int64),
        "const_ids": w._constant_ids, "poff": c.polygon_offsets, "loff": c.land_offsets, "n": n,
        "ap_finished": g.finished, "primed": p.primed, "active": w.active, "agent_finished": w._route_finished,
        "moving": w.moving,
    }
    if has_env:
        fields["environment"] = env_rows
    counts = {"S": w.n, "M": n_mmg, "P": n_ap, "T": env._bodies.shape[0], "H": len(hull_ids),
              "R": len(w._circle_ids), "C": c.circles.shape[0], "G1": len(c.polygon_offsets),
              "V": c.polygon_vertices.shape[0], "LG1": len(c.land_offsets), "LV": c.land_vertices.shape[0],
              "B": c.boundary.shape[0], "K": len(w._constant_ids), "I": len(w._step_ids),
              "ST": len(env._static_size), "KA": agent_wp.shape[1], "KP": ap_wp.shape[1],
              "ECOL": env_rows.shape[1] if has_env else 0}
    for k, s in enumerate(COUNT_SYMBOLS):
        n[k] = counts[s]
    n[N_HAS_ENV] = has_env
    n[N_GUSTS] = w._gusts
    n[N_MAX_STEPS] = env._max_steps
    n[N_WANDER] = env._check_wander
    n[N_AGENT_HULL] = agent_hull
    n[N_AGENT] = agent
    n[N_SEED] = seed
    n[N_STEP] = w.step_count
    n[N_ENVELOPE] = len(w.envelope_events)
    return fields, counts


class ParamTable:
    """The distinct hull parameter rows (``dynamics.pack`` rows) of every packed episode, in one
    (rows, PARAM_SIZE) table (:meth:`array`) that all copies share, as one world shares its distinct hulls' rows
    between its ships (:func:`marinetraffic.sim.world.packed_hull_params`): copies of a scenario mostly sail the
    same few hulls, and a row read by every ship of every copy stays in cache.  Rows are only appended, so the
    indices already packed stay valid when a new hull comes."""

    def __init__(self):
        self._row_of: dict[bytes, int] = {}
        self._rows: list[np.ndarray] = []
        self._array = None

    def index(self, hull_params: np.ndarray, param_index: np.ndarray) -> np.ndarray:
        """Each MMG ship's row of the table, for a world whose ship r sails ``hull_params[param_index[r]]``
        (``World._hull_params``, ``World._param_index``): the world's own index, mapped through the table."""
        rows = np.array([self._row(p) for p in hull_params], dtype=np.int64)
        return rows[param_index]

    def _row(self, params: np.ndarray) -> int:
        # Keyed by the bytes: rows equal bit for bit are one row (the step reads the same numbers either way).
        key = params.tobytes()
        k = self._row_of.get(key)
        if k is None:
            k = self._row_of[key] = len(self._rows)
            self._rows.append(params.copy())
            self._array = None
        return k

    def array(self) -> np.ndarray:
        if self._array is None:
            self._array = np.stack(self._rows) if self._rows else np.zeros((1, dyn_kernel.PARAM_SIZE))
        return self._array


def unsupported(env) -> str | None:
    """Why the batched kernel cannot serve the episode ``env`` has just started (None: it can)."""
    w = env.world
    inst = env.instance
    if len(w.agent_ids) != 1:
        return f"{len(w.agent_ids)} agent ships (the batched env serves one)"
    if w._steers:
        return "autopilot traffic that avoids (its planner, SB-MPC or port-turn, runs in Python every step)"
    if len(w._replay_ids):
        return "replayed traffic"
    if inst.sensing.position_noise_m > 0.0 or inst.sensing.velocity_noise_mps > 0.0:
        return "sensing noise"
    if env.apparent_wind:
        return "the apparent_wind observation option"
    if w._hull_ids.size == 0 or not np.isin(w.agent_ids, w._hull_ids).all():
        return "an agent ship that is not a hull"
    return None


__all__ = ["COUNT_SYMBOLS", "F", "FIELD_GROUPS", "FIELDS", "INNER_SYMBOLS", "Layout", "ParamTable", "grouped",
           "pack_episode", "relayout", "unsupported"]
