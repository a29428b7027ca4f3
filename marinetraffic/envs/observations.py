"""What agent ships sense each step, and the observation vectors built from it.

One :func:`sense_kernel` call per decision step senses, for every live agent at once (numba, no Python per pair),
on the leg the world's route state names (:attr:`marinetraffic.sim.world.World.route_leg`; the world advances it,
this module only reads it): the path-following errors on the current leg
(:func:`marinetraffic.geometry.leg_errors_one`), the view of every other body (all active ships, then static
circles and the bounding circles of static polygons): DCPA, TCPA, range and collision risk
(:func:`marinetraffic.gnc.risk.pair_assess`), the critical obstacle (:func:`marinetraffic.gnc.risk.critical_obstacle`:
highest CR, true velocities, ties to the lowest index; the nearest visible body when no CR is positive, as in the
paper's Section 2.2), the obstacle features and the observation rows.  Rewards and endings are not its business
(:mod:`.rewards`, :class:`~marinetraffic.envs.parallel.MarineTrafficEnv`).

Observation modes (all in the observing ship's own units: lengths in L, speeds in U, yaw rate r' = r L / U):

``paper-static`` (7, the paper's eq. 8)
    [d_c, chi_e, d_wp, r', d_obs, psi_obs, S_obs]
``paper-dynamic`` (9)
    ... + [v_x, v_y]
``neighbours``
    own [d_c, chi_e, d_wp, r', u', v', delta / delta_max] + k nearest visible bodies, each [x_rel, y_rel, vx_rel,
    vy_rel, size, CR, present] in the observer's body frame, nearest first, padded with zeros (present = 0).

Definitions, following the paper group's public code (Deraj et al. 2023):

* d_c: cross-track error from the current leg, positive when the ship is to starboard of it;
* chi_e = ssa(chi - bearing to the current waypoint), chi = course over ground;
* d_wp: distance to the current waypoint;
* d_obs: centre distance to the critical obstacle; psi_obs = ssa(bearing of the obstacle - psi), its bearing
  relative to the bow; S_obs: its size (a circle's radius, or half a ship's length);
* v_x, v_y: the obstacle's velocity relative to the observer, in the observer's body frame (forward, starboard).

Option ``apparent_wind`` (off by default, so that every mode above is unchanged): two more values at the end of
any mode, [wind_speed, wind_angle], the wind an anemometer on the observing ship reads: the speed of the air
relative to the ship's velocity over ground (in U) and the angle it comes *from*, relative to the bow (rad, in
[-pi, pi), positive from starboard).  In calm air it is the ship's own headwind (speed over ground, angle ~ 0);
gusts are read at the time of the observation (:func:`apparent_wind`).  Option ``rays=K`` (off by default) puts K
range rays to the static world (land, static polygons and circles, the boundary) before them: :mod:`.rays`.

When nothing is in view the obstacle part reads d_obs = :data:`NO_OBSTACLE_DISTANCE_L`, psi_obs = 0, S_obs = 0,
v_x = v_y = 0: an obstacle of no size far away dead ahead.  Sensing noise (off by default) perturbs the critical
obstacle's relative position and velocity in the features only; the choice of the critical obstacle uses the truth.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from ..geometry import leg_errors_one, ssa_one
from ..gnc import risk, route

OBS_PAPER = "paper"
OBS_PAPER_STATIC = "paper-static"
OBS_PAPER_DYNAMIC = "paper-dynamic"
OBS_NEIGHBOURS = "neighbours"
OBSERVATION_MODES = (OBS_PAPER, OBS_PAPER_STATIC, OBS_PAPER_DYNAMIC, OBS_NEIGHBOURS)

NO_OBSTACLE_DISTANCE_L = 50.0
"""d_obs when no obstacle is in view (about 6 NM for KCS, beyond any training distribution's reach)."""

PAPER_STATIC_NAMES = ("d_c", "chi_e", "d_wp", "r", "d_obs", "psi_obs", "S_obs")
PAPER_DYNAMIC_NAMES = PAPER_STATIC_NAMES + ("v_x", "v_y")
OWN_NAMES = ("d_c", "chi_e", "d_wp", "r", "u", "v", "delta")
NEIGHBOUR_NAMES = ("x_rel", "y_rel", "vx_rel", "vy_rel", "size", "cr", "present")

APPARENT_WIND_NAMES = ("wind_speed", "wind_angle")
"""The two columns the ``apparent_wind`` option appends to any observation mode."""

# Columns of the kernel's own-state output.
OWN_D_C, OWN_CHI_E, OWN_D_WP, OWN_R, OWN_U, OWN_V, OWN_DELTA = range(7)

_jit = numba.njit(cache=True, nogil=True)


# Columns of the kernel's packed inputs and outputs (built once per episode by the env).
AI_SHIP, AI_ROW, AI_ROUTE_LEN, AI_CRITICAL = range(4)
"""Columns of the per-agent int table: world ship index, row in the dynamics state, number of route points (inputs);
index of the critical body (output, :data:`marinetraffic.gnc.risk.NO_OBSTACLE` for none)."""
AF_LENGTH, AF_SPEED, AF_SIZE, AF_DELTA_MAX, AF_NOISE = range(5)
"""Columns of the per-agent float table: L, design U, size, rudder limit, then this step's sensing noise (4: relative
position x, y in m, relative velocity x, y in m/s)."""
AF_SIZE_TOTAL = AF_NOISE + 4
BODY_X, BODY_Y, BODY_SIZE = range(3)
"""Columns of the per-body table (ships, then static bodies): position of a static body (m; unused for ships, whose
positions change) and size (m)."""
K_RISK_SCALED, K_RISK_REDUCE, K_DCPA_SCALE, K_TCPA_SCALE, K_DETECTION, K_OBS_WIDTH, K_CULL = range(7)
N_CONSTANTS = 7
"""Entries of the constants vector: risk form switches and scales, detection range (m), the width of the paper
observation to write (0: none) and the pair culling (:data:`CULL_NONE`, :data:`CULL_CRITICAL`, or 1 + k)."""
CULL_NONE = 0
"""``consts[K_CULL]``: sense every pair (all four pair planes written for every agent and body)."""
CULL_CRITICAL = 1
"""``consts[K_CULL]``: sense only the pairs that can decide the critical obstacle; 1 + k also keeps the k nearest
visible bodies exactly (the ``neighbours`` observation).  See :func:`sense_kernel`."""
_CULL_MIN_TARGETS = 8
"""Scenes with at most this many bodies are sensed pair by pair whatever ``consts[K_CULL]`` says."""
OUT_OWN, OUT_FEATURES = 0, 7
OUT_SIZE = 12
"""Columns of the per-agent float output: own state (7), obstacle features (5)."""
PAIR_DCPA, PAIR_TCPA, PAIR_RANGE, PAIR_CR = range(4)
"""Planes of the (4, A, T) per-pair output."""


@_jit
def sense_kernel(agent_int, agent_float, waypoints, leg, state, pos, vel, active, bodies, consts, out, pair, visible,
                 observation):
    """:func:`sense_kernel_into` with a scratch array of its own (:func:`sense_scratch`)."""
    sense_kernel_into(agent_int, agent_float, waypoints, leg, state, pos, vel, active, bodies, consts, out, pair,
                      visible, observation, sense_scratch(consts))


@_jit
def sense_scratch(consts):
    """The scratch array of :func:`sense_kernel_into` for the sensing constants ``consts``: the culled rows' k
    nearest surfaces (one entry at least)."""
    return np.empty(max(int(consts[K_CULL]) - 1, 1))


@_jit
def sense_kernel_into(agent_int, agent_float, waypoints, leg, state, pos, vel, active, bodies, consts, out, pair,
                      visible, observation, nearest):
    """The per-step sensing of every possible agent a whose ship is active (rows of the outputs; other rows are left
    untouched).  Targets j < N are the world's ships, j >= N the static bodies (``bodies``, columns
    ``BODY_*``).  ``waypoints`` and ``leg`` are the agents' routes and current legs (0-based, read only).
    Inputs and outputs are packed (columns ``AI_*``, ``AF_*``, ``K_*``, ``OUT_*``, ``PAIR_*``) because a numba call
    costs about 0.1 us per argument; the paper observation rows (float32, ``consts[K_OBS_WIDTH]`` wide) are written
    too.

    Pair culling (``consts[K_CULL]``).  :data:`CULL_NONE` assesses every pair.  Otherwise
    (:func:`_sense_row_culled`) a pair is assessed only when its range leaves it a chance to matter: the outputs
    (critical obstacle, features, observation rows, ``visible``, and the pair planes of the critical obstacle and of
    the k nearest visible bodies) are bit-identical to :data:`CULL_NONE`; the planes of the pairs skipped hold NaN
    (scenes of at most :data:`_CULL_MIN_TARGETS` bodies are never culled).
    Previous step's critical obstacle (``agent_int[:, AI_CRITICAL]``) is assessed first, so that the bounds are
    tight from the start.

    ``nearest``: scratch of at least :func:`sense_scratch`'s size (a caller that senses every step keeps one, instead
    of an allocation per call); each culled row writes its entries before it reads them."""
    risk_scaled = consts[K_RISK_SCALED] > 0.5
    risk_reduce = consts[K_RISK_REDUCE] > 0.5
    dcpa_scale_L = consts[K_DCPA_SCALE]
    tcpa_scale_nd = consts[K_TCPA_SCALE]
    detection_m = consts[K_DETECTION]
    width = int(consts[K_OBS_WIDTH])
    own = out[:, OUT_OWN:OUT_OWN + 7]
    features = out[:, OUT_FEATURES:OUT_FEATURES + 5]
    dcpa = pair[PAIR_DCPA]
    tcpa = pair[PAIR_TCPA]
    rng = pair[PAIR_RANGE]
    cr = pair[PAIR_CR]
    ship = agent_int[:, AI_SHIP]
    row = agent_int[:, AI_ROW]
    count = agent_int[:, AI_ROUTE_LEN]
    length = agent_float[:, AF_LENGTH]
    speed = agent_float[:, AF_SPEED]
    size = agent_float[:, AF_SIZE]
    delta_max = agent_float[:, AF_DELTA_MAX]
    n_ships = pos.shape[0]
    n_targets = bodies.shape[0]
    target_size = bodies[:, BODY_SIZE]
    noise = agent_float[:, AF_NOISE:AF_NOISE + 4]
    critical = agent_int[:, AI_CRITICAL]
    cull = int(consts[K_CULL])
    if n_targets <= _CULL_MIN_TARGETS:
        cull = CULL_NONE  # a few pairs cost less than the bounds (both paths give the same outputs)
    fastest = 0.0  # the fastest active ship's speed over ground bounds every relative speed (static bodies: 0)
    if nearest.shape[0] < max(cull - 1, 1):
        raise ValueError("sense_kernel_into: scratch too small for the culling constant")
    if cull != CULL_NONE:
        for j in range(n_ships):
            if active[j]:
                fastest = max(fastest, math.hypot(vel[j, 0], vel[j, 1]))
    for a in range(ship.shape[0]):
        i = ship[a]
        if not active[i]:
            continue
        px = pos[i, 0]
        py = pos[i, 1]
        vx = vel[i, 0]
        vy = vel[i, 1]
        sx, sy, ex, ey = route.leg_points(waypoints, count, a, leg[a])
        _, d_c, _ = leg_errors_one(px, py, sx, sy, ex, ey)
        chi_e = ssa_one(math.atan2(vy, vx) - math.atan2(ey - py, ex - px))
        d_wp = math.hypot(ex - px, ey - py)
        L = length[a]
        U = speed[a]
        own[a, OWN_D_C] = d_c / L
        own[a, OWN_CHI_E] = chi_e
        own[a, OWN_D_WP] = d_wp / L
        own[a, OWN_R] = state[row[a], 5] * L / U
        own[a, OWN_U] = state[row[a], 3] / U
        own[a, OWN_V] = state[row[a], 4] / U
        own[a, OWN_DELTA] = state[row[a], 6] / delta_max[a]

        if cull == CULL_NONE:
            for j in range(n_targets):
                if j < n_ships:
                    tx, ty, tvx, tvy = pos[j, 0], pos[j, 1], vel[j, 0], vel[j, 1]
                    seen = active[j] and j != i
                else:
                    tx, ty, tvx, tvy = bodies[j, BODY_X], bodies[j, BODY_Y], 0.0, 0.0
                    seen = True
                ts = target_size[j]
                d, t, r, c = risk.pair_assess(tx - px, ty - py, tvx - vx, tvy - vy, L, U, size[a] + ts,
                                              risk_scaled, risk_reduce, dcpa_scale_L, tcpa_scale_nd)
                seen = seen and r - ts <= detection_m
                dcpa[a, j] = d
                tcpa[a, j] = t
                rng[a, j] = r
                cr[a, j] = c if seen else 0.0
                visible[a, j] = seen
        else:
            k = _sense_row_culled(a, i, px, py, vx, vy, L, U, size[a], critical[a], cull - 1, fastest, pos, vel,
                                  active, bodies, risk_scaled, risk_reduce, dcpa_scale_L, tcpa_scale_nd, detection_m,
                                  dcpa, tcpa, rng, cr, visible, nearest)
        if cull == CULL_NONE:
            k = risk.critical_obstacle(cr[a], rng[a], target_size, visible[a])
        critical[a] = k
        if k < 0:
            features[a, 0] = NO_OBSTACLE_DISTANCE_L
            for col in range(1, 5):
                features[a, col] = 0.0
        else:
            _features(a, k, n_ships, pos, vel, bodies, px, py, vx, vy, state[row[a], 2], L, U, noise, features)
        if width > 0:
            for col in range(4):
                observation[a, col] = own[a, col]
            for col in range(width - 4):
                observation[a, 4 + col] = features[a, col]


_CR_TINY = 1e-290
"""Below this CR the bound on the exponent is not used (denormal results lose relative precision)."""
_EXPONENT_ZERO = 760.0
"""exp(-x) and exp(-a) exp(-b) with a + b >= this are exactly 0 in double precision (the smallest denormal is
exp(-744.4)): a pair whose exponent is provably beyond it has CR 0."""
_REL = 1e-9
"""Relative margin on every culling bound: far above the rounding of the quantities compared (about 1e-15), so a
pair culled is one whose assessment could not have changed any output, whichever way the last bits fall."""


@_jit
def _reach(ts, exponent_thr, L, e_w, own_size, inv_w, best, near, keep, kth, limited, detection_m):
    """The range beyond which a body of size ``ts`` cannot matter (:func:`_sense_row_culled`'s bound (1)-(3) and the
    detection range, with the margin).  Non-decreasing in ``ts``: every term grows with it (``e_w``, ``inv_w`` >= 0),
    and max, min and the margin keep the order, also in floating point."""
    reach = (exponent_thr * L + e_w * (own_size + ts)) * inv_w
    if best <= 0.0:
        reach = max(reach, near + ts)
    if keep > 0:
        reach = max(reach, kth + ts)
    if limited:
        reach = min(reach, detection_m + ts)
    return reach * (1.0 + _REL) + 1e-9


@_jit
def _sense_row_culled(a, i, px, py, vx, vy, L, U, own_size, seed, keep, fastest, pos, vel, active, bodies,
                      risk_scaled, risk_reduce, dcpa_scale_L, tcpa_scale_nd, detection_m, dcpa, tcpa, rng, cr,
                      visible, nearest):
    """Row a of the pair planes and ``visible`` for agent a (ship i at (px, py) moving (vx, vy)), assessing only the
    pairs that may decide an output; skipped pairs get NaN planes and their exact visibility.  Returns the critical
    obstacle, :func:`marinetraffic.gnc.risk.critical_obstacle` of the row, found on the way: a skipped pair (NaN CR
    and range) never wins there, and the assessed ones are met in the same order, so ties go the same way.

    Why a skipped pair cannot matter.  With p the relative position (range R), v_r the relative velocity and
    t >= 0 the TCPA, R^2 = DCPA^2 + (|v_r| t)^2, so DCPA + |v_r| t >= R; |v_r| <= V = |v_own| + the fastest ship's
    speed.  Hence the CR exponent E (paper form: DCPA' / L + t U / L, DCPA' the DCPA less the two extents if reduced;
    scaled form: DCPA' / (L DCPA_n) + max(t, 0) U / (L TCPA_n), with the range for t < 0) obeys
    E L >= w R - e (extent), w = min(1, U / V) (paper) or min(1 / DCPA_n, U / (V TCPA_n)) (scaled), e = the two
    extents (times 1 / DCPA_n in the scaled form; 0 if not reduced).  A visible body b is skipped when its range
    proves, with a margin, (1) E_b > E of the best CR found so far (its CR is lower, so it is not the critical one;
    with no positive CR found yet, E_b >= 760, CR exactly 0), (2) while no positive CR has been found, its surface
    distance R - size exceeds the nearest one found (the fallback critical obstacle), (3) with ``keep`` = k > 0, its
    surface exceeds the k-th nearest found (the ``neighbours`` observation), or it is beyond the detection range.
    In the paper form a pair within that range is still skipped, when (2) and (3) hold by its range, if its TCPA is
    <= 0 (CR exactly 0: no ``exp``) or if a lower bound of E from its CPA (t from the dot product, DCPA^2 = R^2 -
    (p . v_r)^2 / |v_r|^2, no square roots of risk.pair_assess) proves (1).  Bodies found later only tighten
    (1)-(3), so the final choice is the same as over every pair."""
    n_ships = pos.shape[0]
    n_targets = bodies.shape[0]
    V = (math.hypot(vx, vy) + fastest) * (1.0 + _REL)
    if risk_scaled:
        w = 1.0 / dcpa_scale_L
        if V > 0.0:
            w = min(w, U / (V * tcpa_scale_nd))
        e_w = 1.0 / dcpa_scale_L if risk_reduce else 0.0
    else:
        w = 1.0 if V <= 0.0 else min(1.0, U / V)
        e_w = 1.0 if risk_reduce else 0.0
    inv_w = 1.0 / w
    limited = math.isfinite(detection_m)
    best = 0.0  # highest CR among the visible bodies assessed
    exponent_thr = _EXPONENT_ZERO
    near = math.inf  # smallest surface distance among them
    found = 0  # how many of the keep nearest are in nearest[:found] (sorted, ascending)
    kth = math.inf
    if 0 <= seed < n_targets and (seed >= n_ships or (active[seed] and seed != i)):
        if seed < n_ships:
            tx, ty, tvx, tvy = pos[seed, 0], pos[seed, 1], vel[seed, 0], vel[seed, 1]
        else:
            tx, ty, tvx, tvy = bodies[seed, BODY_X], bodies[seed, BODY_Y], 0.0, 0.0
        ts = bodies[seed, BODY_SIZE]
        _, _, r, c = risk.pair_assess(tx - px, ty - py, tvx - vx, tvy - vy, L, U, own_size + ts, risk_scaled,
                                      risk_reduce, dcpa_scale_L, tcpa_scale_nd)
        if r - ts <= detection_m:
            best = c
            near = r - ts
            if best >= _CR_TINY:
                exponent_thr = -math.log(best) * (1.0 + _REL) + 1e-6
    # Every pair starts as skipped (NaN planes; visible when it is an active other ship or a static body, unless a
    # detection range decides): plain fills of the row, so that a pair the bounds skip costs only its range test.
    for j in range(n_targets):
        dcpa[a, j] = math.nan
    for j in range(n_targets):
        tcpa[a, j] = math.nan
    for j in range(n_targets):
        rng[a, j] = math.nan
    for j in range(n_targets):
        cr[a, j] = math.nan
    for j in range(n_ships):
        visible[a, j] = active[j]
    for j in range(n_ships, n_targets):
        visible[a, j] = True
    visible[a, i] = False
    largest = 0.0
    for j in range(n_targets):
        largest = max(largest, bodies[j, BODY_SIZE])
    widest = _reach(largest, exponent_thr, L, e_w, own_size, inv_w, best, near, keep, kth, limited, detection_m)
    widest2 = widest * widest
    chosen = risk.NO_OBSTACLE  # critical_obstacle's running choice: highest CR, else nearest surface
    chosen_cr = 0.0
    nearest_body = risk.NO_OBSTACLE
    nearest_surface = math.inf
    for j in range(n_targets):
        if j < n_ships:
            if not (active[j] and j != i):
                continue
            tx, ty, tvx, tvy = pos[j, 0], pos[j, 1], vel[j, 0], vel[j, 1]
        else:
            tx, ty, tvx, tvy = bodies[j, BODY_X], bodies[j, BODY_Y], 0.0, 0.0
        rx = tx - px
        ry = ty - py
        s2 = rx * rx + ry * ry
        if s2 > widest2:
            # Beyond the range bound of the largest body, so beyond its own (the bound grows with the size): the
            # exact test below would skip it too, and a skipped pair's outputs were filled above.
            if limited:
                visible[a, j] = math.hypot(rx, ry) - bodies[j, BODY_SIZE] <= detection_m
            continue
        ts = bodies[j, BODY_SIZE]
        reach = _reach(ts, exponent_thr, L, e_w, own_size, inv_w, best, near, keep, kth, limited, detection_m)
        skip = s2 > reach * reach
        rvx = tvx - vx
        rvy = tvy - vy
        if not skip and not risk_scaled:
            # Paper form, the CPA bound: the pair is irrelevant if its CR is 0 or provably below the best (from
            # the CPA without the two square roots of risk.pair_assess) and its range clears the nearest rules.
            near_reach = -1.0
            if best <= 0.0:
                near_reach = near + ts
            if keep > 0:
                near_reach = max(near_reach, kth + ts)
            near_reach = near_reach * (1.0 + _REL) + 1e-9
            if near_reach < 0.0 or s2 > near_reach * near_reach:
                v2 = rvx * rvx + rvy * rvy
                dot = rx * rvx + ry * rvy
                if v2 <= risk.REL_SPEED_EPS_MPS * risk.REL_SPEED_EPS_MPS or dot >= 0.0:
                    skip = True  # TCPA <= 0: CR exactly 0, no exp
                else:
                    t_low = -dot / v2 * (1.0 - _REL)
                    miss2 = s2 - dot * dot / v2 - _REL * s2  # DCPA^2 = R^2 - (p . v_r)^2 / |v_r|^2, less a margin
                    dcpa_low = math.sqrt(miss2) if miss2 > 0.0 else 0.0
                    if risk_reduce:
                        dcpa_low = max(dcpa_low - own_size - ts, 0.0)
                    skip = (dcpa_low + t_low * U) / L > exponent_thr * (1.0 + _REL) + 1e-9
        if skip:
            if limited:
                visible[a, j] = math.hypot(rx, ry) - ts <= detection_m
            continue
        d, t, r, c = risk.pair_assess(rx, ry, rvx, rvy, L, U, own_size + ts, risk_scaled, risk_reduce,
                                      dcpa_scale_L, tcpa_scale_nd)
        seen = r - ts <= detection_m
        dcpa[a, j] = d
        tcpa[a, j] = t
        rng[a, j] = r
        cr[a, j] = c if seen else 0.0
        visible[a, j] = seen
        if not seen:
            continue
        if c > chosen_cr:
            chosen_cr = c
            chosen = j
        if r - ts < nearest_surface:
            nearest_surface = r - ts
            nearest_body = j
        if c > best:
            best = c
            if best >= _CR_TINY:
                exponent_thr = -math.log(best) * (1.0 + _REL) + 1e-6
        surface = r - ts
        near = min(near, surface)
        if keep > 0 and (found < keep or surface < nearest[keep - 1]):
            slot = min(found, keep - 1)
            while slot > 0 and nearest[slot - 1] > surface:
                nearest[slot] = nearest[slot - 1]
                slot -= 1
            nearest[slot] = surface
            found = min(found + 1, keep)
            if found == keep:
                kth = nearest[keep - 1]
        widest = _reach(largest, exponent_thr, L, e_w, own_size, inv_w, best, near, keep, kth, limited, detection_m)
        widest2 = widest * widest
    return chosen if chosen >= 0 else nearest_body


@_jit
def _features(a, k, n_ships, pos, vel, bodies, px, py, vx, vy, psi, L, U, noise, features):
    """The obstacle features of agent a for its critical obstacle k (module docstring)."""
    ts = bodies[k, BODY_SIZE]
    if k < n_ships:
        tx, ty, tvx, tvy = pos[k, 0], pos[k, 1], vel[k, 0], vel[k, 1]
    else:
        tx, ty, tvx, tvy = bodies[k, BODY_X], bodies[k, BODY_Y], 0.0, 0.0
    rpx = tx - px + noise[a, 0]
    rpy = ty - py + noise[a, 1]
    rvx = tvx - vx + noise[a, 2]
    rvy = tvy - vy + noise[a, 3]
    cs = math.cos(psi)
    sn = math.sin(psi)
    features[a, 0] = math.hypot(rpx, rpy) / L
    features[a, 1] = ssa_one(math.atan2(rpy, rpx) - psi)
    features[a, 2] = ts / L
    features[a, 3] = (rvx * cs + rvy * sn) / U
    features[a, 4] = (-rvx * sn + rvy * cs) / U


@_jit
def neighbours_kernel(alive, ship, length, speed, pos, vel, heading, ship_size, static_pos, static_size, rng,
                      cr, visible, k, table):
    """Fill ``table`` (A, k, 7) with the k nearest visible bodies of every live agent (see module docstring)."""
    n_ships = pos.shape[0]
    for a in range(alive.shape[0]):
        if not alive[a]:
            continue
        i = ship[a]
        surface = np.empty(rng.shape[1])
        for j in range(rng.shape[1]):
            ts = ship_size[j] if j < n_ships else static_size[j - n_ships]
            # A pair the culled sensing skipped (NaN range) is never among the k nearest.
            surface[j] = rng[a, j] - ts if visible[a, j] and not math.isnan(rng[a, j]) else np.inf
        order = np.argsort(surface, kind="mergesort")
        cs = math.cos(heading[i])
        sn = math.sin(heading[i])
        for slot in range(k):
            for col in range(7):
                table[a, slot, col] = 0.0
            if slot >= order.shape[0] or not math.isfinite(surface[order[slot]]):
                continue
            j = order[slot]
            if j < n_ships:
                tx, ty, tvx, tvy, ts = pos[j, 0], pos[j, 1], vel[j, 0], vel[j, 1], ship_size[j]
            else:
                tx, ty, tvx, tvy, ts = static_pos[j - n_ships, 0], static_pos[j - n_ships, 1], 0.0, 0.0, \
                    static_size[j - n_ships]
            rx = tx - pos[i, 0]
            ry = ty - pos[i, 1]
            rvx = tvx - vel[i, 0]
            rvy = tvy - vel[i, 1]
            table[a, slot, 0] = (rx * cs + ry * sn) / length[a]
            table[a, slot, 1] = (-rx * sn + ry * cs) / length[a]
            table[a, slot, 2] = (rvx * cs + rvy * sn) / speed[a]
            table[a, slot, 3] = (-rvx * sn + rvy * cs) / speed[a]
            table[a, slot, 4] = ts / length[a]
            table[a, slot, 5] = cr[a, j]
            table[a, slot, 6] = 1.0


def apparent_wind(air_velocity_mps, velocity_mps: np.ndarray, heading_rad: np.ndarray,
                  speed_scale_mps: np.ndarray) -> np.ndarray:
    """(A, 2) apparent wind of A ships: [speed in units of ``speed_scale_mps``, angle it comes from relative to the
    bow in [-pi, pi), positive from starboard].  ``air_velocity_mps`` is the air's (north, east) velocity over
    ground (zeros in calm air), ``velocity_mps`` (A, 2) the ships' velocities over ground."""
    rel = np.asarray(air_velocity_mps, dtype=np.float64)[None, :] - np.asarray(velocity_mps, dtype=np.float64)
    out = np.empty((rel.shape[0], 2))
    out[:, 0] = np.hypot(rel[:, 0], rel[:, 1]) / speed_scale_mps
    # The air moves along rel, so it comes from the opposite direction.
    came_from = np.arctan2(-rel[:, 1], -rel[:, 0])
    out[:, 1] = (came_from - heading_rad + np.pi) % (2.0 * np.pi) - np.pi
    return out
