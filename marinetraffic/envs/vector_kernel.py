"""The batched env's compiled step (:mod:`.vector`): a whole ``step`` of every copy in at most three numba calls,
into the env's preallocated buffers, with no Python per copy: :func:`decode_actions`; :func:`step_serial` or
:func:`step_parallel` (every copy's decision step, :func:`_step_copies`, then the endings and the final infos,
:func:`_finish`); and, when some copy ended, :func:`reset_ended` (the auto-reset from the queue of ready
episodes).

Per copy the kernel takes views of the copy's packed rows (:mod:`.vector_layout`) at exactly the episode's shapes
and runs the standard env's own compiled phases on them, in the standard env's order:

* simulate: :func:`marinetraffic.sim.world._step_impl` (autopilot guidance and control, RK4 of every MMG ship,
  their poses, the agent's route progress, the envelope check), the gust update before it
  (:func:`marinetraffic.sim.dynamics.weather._set_air_velocity`), the constant-velocity ships after it
  (:func:`marinetraffic.sim.world.constant_poses`), then contacts
  (:func:`marinetraffic.sim.collision.check_ship_into`, the agent's own contacts, on the same arguments
  :meth:`World.contacts <marinetraffic.sim.world.World.contacts>` builds, each hull's own safety radius
  included: the agent's rows of the world's check); in the speed action modes the agent's rpm command first, as ``World.step`` sets it;
* observe and score: :func:`marinetraffic.envs.parallel._sense_and_score` (sensing, the paper observation, the
  reward terms and the wandering test), :func:`marinetraffic.envs.observations.neighbours_kernel` and, with the
  ``rays`` option, :func:`marinetraffic.envs.rays.ray_row`;
* end and reward: :data:`marinetraffic.envs.rewards.ending_kernel` and :data:`~marinetraffic.envs.rewards.reward_kernel`
  (the rule :func:`marinetraffic.envs.rewards.reward` runs in Python).

So there is one physics and one reward: nothing here computes a force, a pose, a risk or a reward of its own.

What keeps a copy's step cheap without changing a bit of it: the buffers and scratch arrays are borrowed
(:func:`_borrowed`: views of them take no reference count, no atomic operation per view), and the world's step, the
sensing and scoring and the contact check are inlined from their own Python functions (no argument passing of
their some sixty arrays per copy), and the contact check and the sensing work in each chunk's scratch arrays (no
allocation per copy and step).

The copies are split into ``chunks`` contiguous blocks, one per thread (``prange``; the serial build runs them in
turn), each with its own scratch arrays.  Which queued episode an ended copy takes is decided after every copy has
stepped, in copy order, so that the assignment (and every seed) does not depend on the threads.
"""

from __future__ import annotations

import math

import numba
import numpy as np
from numba.core import cgutils, types
from numba.extending import intrinsic

from ..sim import collision
from ..sim import world as W
from ..sim.dynamics import C_N, weather
from . import observations as obs
from . import rays
from . import rewards as rw
from .parallel import _OUT_SIZE, _OUT_TERMS, _OUT_WANDER, _sense_and_score
from .vector_layout import (FIELD_GROUPS, FIELDS, N_AGENT_HULL, N_B, N_C, N_ENVELOPE, N_G1, N_GUSTS, N_H, N_HAS_ENV, N_I, N_K,
                            N_LG1, N_LV, N_M, N_MAX_STEPS, N_P, N_R, N_S, N_SEED, N_ST, N_STEP, N_T, N_V,
                            N_WANDER)

OBS_KIND_PAPER = 0
OBS_KIND_NEIGHBOURS = 1

ERR_NONE = -1
"""``status`` of a copy whose step went well; otherwise the MMG row whose state diverged."""

_KERNEL_FIELDS = (
    "ap_table", "ap_wp", "y_int", "beta_hat", "pid", "z", "prev_error", "psi_d", "state", "command", "watch",
    "environment", "step_consts", "position", "velocity", "heading", "size", "circle_radius", "agent_wp",
    "agent_float", "bodies", "consts", "static_pos", "static_size", "hull_length", "hull_beam", "circles", "pv",
    "pbox", "lv", "lbox", "bv", "collide", "safety", "const_start", "const_velocity", "terminal", "gust", "wind",
    "clock", "telegraph", "ids", "param_index",
    "ap_leg", "agent_leg", "agent_int", "hull_ids", "circle_ids", "const_ids", "poff", "loff", "n", "ap_finished",
    "primed", "active", "agent_finished", "moving")
F_N = _KERNEL_FIELDS.index("n")
N_GROUP = FIELD_GROUPS.index(("i", 1))  # the n field's group in vector_layout.grouped, and its place there
N_IN_GROUP = [name for name, buf, dims in FIELDS if (buf, len(dims)) == ("i", 1)].index("n")
F_CLOCK = _KERNEL_FIELDS.index("clock")
if len(FIELD_GROUPS) != 6:
    raise ImportError("vector_kernel._take copies 6 field groups; vector_layout.FIELD_GROUPS has another number")
if _KERNEL_FIELDS != tuple(f[0] for f in FIELDS):
    raise ImportError("vector_kernel unpacks the fields in another order than vector_layout.FIELDS")

_jit = numba.njit(cache=True, nogil=True)


@intrinsic
def _borrowed(typingctx, arr):
    """The array ``arr`` without its owner (the same data, shape and strides; no meminfo, no parent), for use only
    while the caller keeps ``arr`` alive.  Why: every view numba takes of an owned array (``a[c, :count]``, a row
    passed to a kernel) costs an atomic incref/decref pair of the owner's meminfo; a step takes some sixty views per
    copy, and those pairs were a fifth of the batched step (perf: NRT_incref/NRT_decref).  The views of an array
    with no meminfo carry none, and the pairs become a test of a null pointer.  No value changes."""
    if not isinstance(arr, types.Array):
        return None

    def codegen(context, builder, sig, args):
        src = context.make_array(sig.args[0])(context, builder, value=args[0])
        dst = context.make_array(sig.return_type)(context, builder)
        dst.meminfo = cgutils.get_null_value(dst.meminfo.type)
        dst.parent = cgutils.get_null_value(dst.parent.type)
        dst.nitems = src.nitems
        dst.itemsize = src.itemsize
        dst.data = src.data
        dst.shape = src.shape
        dst.strides = src.strides
        return dst._getvalue()

    return arr(arr), codegen


# The world's step, the fused sensing and scoring and the contact check, compiled again from their own Python
# functions (the same source and operations: one physics, one reward) to be inlined into the copies' loop.  Why:
# their 26, 14 and 20 array arguments are passed as some 450 machine words per copy, which was most of the loop's
# own time.  Not cached: only their inlined IR is used, inside the cached kernels below.
_world_step = numba.njit(nogil=True, inline="always")(W._step_impl.py_func)
_sense_score = numba.njit(nogil=True, inline="always")(_sense_and_score.py_func)
_contacts = numba.njit(nogil=True, inline="always")(collision.check_ship_into.py_func)


@numba.njit(cache=True, nogil=True)
def _keep(*owners):
    """Nothing: a use of the scratch arrays' owners after the last use of their borrowed views (numba releases a
    variable after its last use)."""
    return len(owners)


def _step_copies(fields, param_table, rudder, rpm, has_rpm, chunks, obs_kind, width, k_neigh, n_rays, ray_range_L,
                 out_obs, out_reward, out_code, status, out_moving, out_terms):
    """Step every copy once (no reset), copy c's agent on rudder command ``rudder[c]`` (rad) and, when ``has_rpm``,
    propeller command ``rpm[c]`` (rev/min, held from this step on, as ``World.step``'s ``agent_rpm``); per copy its
    observation row, reward, ending code (rewards.NO_END or an index into rewards.ENDINGS), ``status`` (ERR_NONE or a diverged MMG row), whether a collision's other party
    moves, and the step's reward terms r1, r2, r3.  ``fields``: the buffers (:mod:`.vector_layout`), in
    :data:`FIELDS` order; ``param_table``: the distinct hull parameter rows every copy shares
    (:class:`.vector_layout.ParamTable`), which each copy's ``param_index`` field indexes.
    Compiled twice: serial and with ``prange`` over ``chunks`` blocks."""
    (ap_table_a, ap_wp_a, y_int_a, beta_a, pid_a, z_a, prev_a, psi_d_a, state_a, command_a, watch_a, env_a,
     step_consts_a, pos_a, vel_a, heading_a, size_a, circle_r_a, agent_wp_a, agent_float_a, bodies_a, consts_a,
     static_pos_a, static_size_a, hull_len_a, hull_beam_a, circles_a, pv_a, pbox_a, lv_a, lbox_a, bv_a, collide_a,
     safety_a, cstart_a, cvel_a, terminal_a, gust_a, wind_a, clock_a, _telegraph_a, ids_a, param_index_a, ap_leg_a,
     agent_leg_a, agent_int_a, hull_ids_a, circle_ids_a, const_ids_a, poff_a, loff_a, n_a, ap_fin_a, primed_a,
     active_a, agent_fin_a, moving_a) = fields
    # Views of borrowed buffers carry no reference count (_borrowed): the caller holds ``fields`` and
    # ``param_table`` for the whole call.
    ap_table_a = _borrowed(ap_table_a)
    ap_wp_a = _borrowed(ap_wp_a)
    y_int_a = _borrowed(y_int_a)
    beta_a = _borrowed(beta_a)
    pid_a = _borrowed(pid_a)
    z_a = _borrowed(z_a)
    prev_a = _borrowed(prev_a)
    psi_d_a = _borrowed(psi_d_a)
    state_a = _borrowed(state_a)
    command_a = _borrowed(command_a)
    watch_a = _borrowed(watch_a)
    env_a = _borrowed(env_a)
    step_consts_a = _borrowed(step_consts_a)
    pos_a = _borrowed(pos_a)
    vel_a = _borrowed(vel_a)
    heading_a = _borrowed(heading_a)
    size_a = _borrowed(size_a)
    circle_r_a = _borrowed(circle_r_a)
    agent_wp_a = _borrowed(agent_wp_a)
    agent_float_a = _borrowed(agent_float_a)
    bodies_a = _borrowed(bodies_a)
    consts_a = _borrowed(consts_a)
    static_pos_a = _borrowed(static_pos_a)
    static_size_a = _borrowed(static_size_a)
    hull_len_a = _borrowed(hull_len_a)
    hull_beam_a = _borrowed(hull_beam_a)
    circles_a = _borrowed(circles_a)
    pv_a = _borrowed(pv_a)
    pbox_a = _borrowed(pbox_a)
    lv_a = _borrowed(lv_a)
    lbox_a = _borrowed(lbox_a)
    bv_a = _borrowed(bv_a)
    collide_a = _borrowed(collide_a)
    safety_a = _borrowed(safety_a)
    cstart_a = _borrowed(cstart_a)
    cvel_a = _borrowed(cvel_a)
    terminal_a = _borrowed(terminal_a)
    gust_a = _borrowed(gust_a)
    wind_a = _borrowed(wind_a)
    clock_a = _borrowed(clock_a)
    ids_a = _borrowed(ids_a)
    param_index_a = _borrowed(param_index_a)
    ap_leg_a = _borrowed(ap_leg_a)
    agent_leg_a = _borrowed(agent_leg_a)
    agent_int_a = _borrowed(agent_int_a)
    hull_ids_a = _borrowed(hull_ids_a)
    circle_ids_a = _borrowed(circle_ids_a)
    const_ids_a = _borrowed(const_ids_a)
    poff_a = _borrowed(poff_a)
    loff_a = _borrowed(loff_a)
    n_a = _borrowed(n_a)
    ap_fin_a = _borrowed(ap_fin_a)
    primed_a = _borrowed(primed_a)
    active_a = _borrowed(active_a)
    agent_fin_a = _borrowed(agent_fin_a)
    moving_a = _borrowed(moving_a)
    param_table = _borrowed(param_table)
    n_copies = n_a.shape[0]
    per = (n_copies + chunks - 1) // chunks
    for chunk in numba.prange(chunks):
        lo = chunk * per
        hi = min(n_copies, lo + per)
        if lo >= hi:
            continue
        # Scratch arrays of this chunk, sized for the largest copy of the block.
        t_cap = 1
        h_cap = 1
        r_cap = 1
        k_cap = 1
        for c in range(lo, hi):
            t_cap = max(t_cap, n_a[c, N_T])
            h_cap = max(h_cap, n_a[c, N_H])
            r_cap = max(r_cap, n_a[c, N_R])
            k_cap = max(k_cap, int(consts_a[c, obs.K_CULL]) - 1)
        out_owner = np.zeros((1, _OUT_SIZE))
        pair_owner = np.zeros((4, 1, t_cap))
        visible_owner = np.zeros((1, t_cap), dtype=np.bool_)
        paper_row_owner = np.zeros((1, max(width, 1)), dtype=np.float32)
        table_owner = np.zeros((1, max(k_neigh, 1), 7))
        alive_owner = np.ones(1, dtype=np.bool_)
        hx_owner = np.zeros(h_cap)
        hy_owner = np.zeros(h_cap)
        hpsi_owner = np.zeros(h_cap)
        hact_owner = np.zeros(h_cap, dtype=np.bool_)
        mxy_owner = np.zeros((r_cap, 2))
        mr_owner = np.zeros(r_cap)
        mid_owner = np.zeros(r_cap, dtype=np.int64)
        # The contact check's scratch (collision.check_scratch), once per chunk instead of once per copy and step.
        per_ship_owner, hulls_owner, moving_owner, flags_owner = collision.check_scratch(h_cap, r_cap)
        nearest_owner = np.empty(k_cap)  # the sensing's scratch (observations.sense_scratch), for every copy
        # The copies' views of the scratch arrays are borrowed too; the owners are kept alive past the loop
        # (_keep below), so that the borrowed arrays never outlive their memory.
        out = _borrowed(out_owner)
        pair = _borrowed(pair_owner)
        visible = _borrowed(visible_owner)
        paper_row = _borrowed(paper_row_owner)
        table = _borrowed(table_owner)
        alive = _borrowed(alive_owner)
        hx = _borrowed(hx_owner)
        hy = _borrowed(hy_owner)
        hpsi = _borrowed(hpsi_owner)
        hact = _borrowed(hact_owner)
        mxy = _borrowed(mxy_owner)
        mr = _borrowed(mr_owner)
        mid = _borrowed(mid_owner)
        per_ship = _borrowed(per_ship_owner)
        hulls = _borrowed(hulls_owner)
        moving_buf = _borrowed(moving_owner)
        flags = _borrowed(flags_owner)
        nearest = _borrowed(nearest_owner)
        rows = np.empty((64, 3), dtype=np.int64)
        for c in range(lo, hi):
            status[c] = ERR_NONE
            n = n_a[c]
            ns, nm, npp, nt, nh, nr = n[N_S], n[N_M], n[N_P], n[N_T], n[N_H], n[N_R]
            state = state_a[c, :nm]
            command = command_a[c, :nm]
            param_index = param_index_a[c, :nm]  # the world step reads MMG row r at param_table[param_index[r]]
            watch = watch_a[c, :nm]
            consts5 = step_consts_a[c]
            pos = pos_a[c, :ns]
            vel = vel_a[c, :ns]
            heading = heading_a[c, :ns]
            active = active_a[c, :ns]
            agent_wp = agent_wp_a[c]
            agent_leg = agent_leg_a[c]
            agent_fin = agent_fin_a[c]
            ids = ids_a[c, :n[N_I]]
            clock = clock_a[c]
            envv = env_a[c, :nm]
            if n[N_GUSTS]:
                gust = gust_a[c]
                wind = wind_a[c]
                weather._set_air_velocity(envv, gust[0], gust[1], gust[2], wind[0], wind[1], clock[0])
            r = rudder[c:c + 1]
            if has_rpm:
                # World._command_rpm: the agent's row (the first of ids) takes the command in rev/s.
                command[ids[0], C_N] = rpm[c] * (1.0 / 60.0)
            if n[N_HAS_ENV]:
                bad = _world_step(
                    W._STAGE_ALL, r, ids, ap_table_a[c, :npp], ap_wp_a[c, :npp], ap_leg_a[c, :npp], y_int_a[c, :npp],
                    beta_a[c, :npp], ap_fin_a[c, :npp], pid_a[c, :npp], z_a[c, :npp], prev_a[c, :npp],
                    primed_a[c, :npp], psi_d_a[c, :npp],
                    param_table, param_index, state, command, consts5, active, pos, vel, heading, agent_wp, agent_leg,
                    agent_fin, watch, envv)
            else:
                bad = _world_step(
                    W._STAGE_ALL, r, ids, ap_table_a[c, :npp], ap_wp_a[c, :npp], ap_leg_a[c, :npp], y_int_a[c, :npp],
                    beta_a[c, :npp], ap_fin_a[c, :npp], pid_a[c, :npp], z_a[c, :npp], prev_a[c, :npp],
                    primed_a[c, :npp], psi_d_a[c, :npp],
                    param_table, param_index, state, command, consts5, active, pos, vel, heading, agent_wp, agent_leg,
                    agent_fin, watch, None)
            if bad >= 0:
                status[c] = bad
                out_code[c] = rw.NO_END
                continue
            if bad == W._ENVELOPE_CHANGED:
                # The standard env turns flagged rows into envelope events; here they are counted per episode.
                for row in range(nm):
                    if watch[row, W._WATCH_FLAG] != 0.0:
                        n[N_ENVELOPE] += 1
                        watch[row, W._WATCH_FLAG] = 0.0
            clock[0] += consts5[2]
            n[N_STEP] += 1
            W.constant_poses(const_ids_a[c, :n[N_K]], cstart_a[c, :n[N_K]], cvel_a[c, :n[N_K]], active, clock[0], pos,
                             vel)

            # Contacts, on the arguments World.contacts builds (hull ships; active circular ships as moving circles).
            hull_ids = hull_ids_a[c, :nh]
            for h in range(nh):
                i = hull_ids[h]
                hx[h] = pos[i, 0]
                hy[h] = pos[i, 1]
                hpsi[h] = heading[i]
                hact[h] = active[i]
            circle_ids = circle_ids_a[c, :nr]
            circle_r = circle_r_a[c, :ns]
            m = 0
            for q in range(nr):
                i = circle_ids[q]
                if active[i]:
                    mxy[m, 0] = pos[i, 0]
                    mxy[m, 1] = pos[i, 1]
                    mr[m] = circle_r[i]
                    mid[m] = i
                    m += 1
            collide = collide_a[c]
            args_c = circles_a[c, :n[N_C]]
            pv = pv_a[c, :n[N_V]]
            poff = poff_a[c, :n[N_G1]]
            pbox = pbox_a[c, :n[N_G1] - 1]
            lv = lv_a[c, :n[N_LV]]
            loff = loff_a[c, :n[N_LG1]]
            lbox = lbox_a[c, :n[N_LG1] - 1]
            bv = bv_a[c, :n[N_B]]
            hull_len = hull_len_a[c, :nh]
            hull_beam = hull_beam_a[c, :nh]
            agent_hull = n[N_AGENT_HULL]
            count = _contacts(agent_hull, hx[:nh], hy[:nh], hpsi[:nh], hull_len, hull_beam, collide[0],
                              safety_a[c, :nh], hact[:nh], mxy[:m], mr[:m], args_c, pv, poff, pbox, lv,
                              loff, lbox, bv, collision.CONTACT_TOL_M, rows, per_ship, hulls, moving_buf, flags)
            if count > rows.shape[0]:
                rows = np.empty((2 * count, 3), dtype=np.int64)
                count = _contacts(agent_hull, hx[:nh], hy[:nh], hpsi[:nh], hull_len, hull_beam, collide[0],
                                  safety_a[c, :nh], hact[:nh], mxy[:m], mr[:m], args_c, pv, poff, pbox,
                                  lv, loff, lbox, bv, collision.CONTACT_TOL_M, rows, per_ship, hulls, moving_buf,
                                  flags)
            moving_flags = moving_a[c, :ns]
            collided = False
            moving = False
            for q in range(count):
                if rows[q, 0] != agent_hull:
                    continue
                collided = True
                kind = rows[q, 2]
                if kind == collision.KIND_SHIP:
                    moving = moving or moving_flags[hull_ids[rows[q, 1]]]
                elif kind == collision.KIND_MOVING:
                    moving = moving or moving_flags[mid[rows[q, 1]]]

            # Observe and score.
            agent_int = agent_int_a[c]
            agent_float = agent_float_a[c]
            pv_t = pair[:, :, :nt]
            vis_t = visible[:, :nt]
            _sense_score(agent_int, agent_float, agent_wp, agent_leg, state, pos, vel, active,
                         bodies_a[c, :nt], consts_a[c], out,
                         pv_t, vis_t, paper_row, nearest)
            if obs_kind == OBS_KIND_PAPER:
                for col in range(width - n_rays):
                    out_obs[c, col] = paper_row[0, col]
            else:
                nst = n[N_ST]
                obs.neighbours_kernel(alive, agent_int[:, obs.AI_SHIP], agent_float[:, obs.AF_LENGTH],
                                      agent_float[:, obs.AF_SPEED], pos, vel, heading, size_a[c, :ns],
                                      static_pos_a[c, :nst], static_size_a[c, :nst],
                                      pv_t[obs.PAIR_RANGE], pv_t[obs.PAIR_CR], vis_t, k_neigh, table)
                for col in range(7):
                    out_obs[c, col] = out[0, obs.OUT_OWN + col]
                for slot in range(k_neigh):
                    for col in range(7):
                        out_obs[c, 7 + 7 * slot + col] = table[0, slot, col]
            if n_rays > 0:
                s_ag = agent_int[0, obs.AI_SHIP]
                rays.ray_row(pos[s_ag, 0], pos[s_ag, 1], heading[s_ag], agent_float[0, obs.AF_LENGTH], ray_range_L,
                             args_c, pv, poff, pbox, lv, loff, lbox, bv, out_obs[c, width - n_rays:width])

            # End, then reward (the terminal reward depends on how the episode ended).
            wander = n[N_WANDER] != 0 and out[0, _OUT_WANDER] != 0.0
            code = rw.ending_kernel(collided, agent_fin[0], wander, n[N_STEP] >= n[N_MAX_STEPS])
            term = terminal_a[c]
            reward, _ = rw.reward_kernel(code, out[0, _OUT_TERMS], out[0, _OUT_TERMS + 1], out[0, _OUT_TERMS + 2],
                                         moving, term[0], term[1], term[2], term[3])
            clock[1] += reward
            out_reward[c] = reward
            out_code[c] = code
            out_moving[c] = moving
            for col in range(3):
                out_terms[c, col] = out[0, _OUT_TERMS + col]
        _keep(out_owner, pair_owner, visible_owner, paper_row_owner, table_owner, alive_owner, hx_owner, hy_owner,
              hpsi_owner, hact_owner, mxy_owner, mr_owner, mid_owner, per_ship_owner, hulls_owner, moving_owner,
              flags_owner, nearest_owner)


_step_serial = numba.njit(cache=True, nogil=True)(_step_copies)
_step_parallel = numba.njit(cache=True, nogil=True, parallel=True)(_step_copies)

# Action kinds of :func:`decode_actions` (one per action mode of the standard env, :mod:`.vector`).
ACTION_KIND_PAPER, ACTION_KIND_CONTINUOUS, ACTION_KIND_NORMALISED, ACTION_KIND_RUDDER_SPEED, \
    ACTION_KIND_RUDDER_SPEED_DISCRETE = range(5)
_DEG = math.pi / 180.0  # math.radians and np.radians: x * (pi / 180)


@_jit
def _rps(fraction, anchors):
    """:func:`marinetraffic.sim.telegraph.rps_of_fractions` of one copy (same operations in the same order)."""
    if fraction >= 0.0:
        return anchors[1] + fraction * (anchors[2] - anchors[1])
    return anchors[1] + fraction * (anchors[1] - anchors[0])


@_jit
def _clip(x, lo, hi):
    return lo if x < lo else (hi if x > hi else x)  # np.clip on finite numbers


@_jit
def decode_actions(kind, discrete, box, paper_rudder, discrete_speeds, range_deg, anchors, rudder, rpm):
    """Every copy's actions to its rudder command (rad) and, in the speed modes, its rpm command (rev/min), as the
    standard env's ``_act`` converts them (``discrete`` (N,) int64 for the Discrete modes, ``box`` (N, size)
    float64 for the Box modes; ``anchors`` (N, 3): each copy's agent telegraph, rev/s).  Returns -1, or the first copy
    whose action is out of its space (a Discrete index out of range, a Box entry not finite)."""
    n = rudder.shape[0]
    n_speeds = discrete_speeds.shape[0]
    for c in range(n):
        if kind == ACTION_KIND_PAPER or kind == ACTION_KIND_RUDDER_SPEED_DISCRETE:
            a = discrete[c]
            size = paper_rudder.shape[0] * (n_speeds if kind == ACTION_KIND_RUDDER_SPEED_DISCRETE else 1)
            if a < 0 or a >= size:
                return c
            if kind == ACTION_KIND_PAPER:
                rudder[c] = paper_rudder[a]
            else:
                rudder[c] = paper_rudder[a // n_speeds]
                rpm[c] = 60.0 * _rps(discrete_speeds[a % n_speeds], anchors[c])
        else:
            for k in range(box.shape[1]):
                if not math.isfinite(box[c, k]):
                    return c
            if kind == ACTION_KIND_CONTINUOUS:
                rudder[c] = _clip(box[c, 0], -range_deg, range_deg) * _DEG
            else:
                rudder[c] = (range_deg * _clip(box[c, 0], -1.0, 1.0)) * _DEG
                if kind == ACTION_KIND_RUDDER_SPEED:
                    rpm[c] = 60.0 * _rps(_clip(box[c, 1], -1.0, 1.0), anchors[c])
    return -1


@_jit
def _copy_rows(group, c, q):
    """Row c of every slot field of ``group`` from row q of its queue field."""
    for pair in group:
        pair[0][c] = pair[1][q]


@_jit
def _take(groups, c, q):
    """Copy ``c``'s rows of every field from queue entry ``q`` (``groups``: :func:`.vector_layout.grouped`, one
    tuple of (slot field, queue field) pairs per field group, each group one numba type: a plain loop each)."""
    _copy_rows(groups[0], c, q)
    _copy_rows(groups[1], c, q)
    _copy_rows(groups[2], c, q)
    _copy_rows(groups[3], c, q)
    _copy_rows(groups[4], c, q)
    _copy_rows(groups[5], c, q)


@_jit
def _finish(n_a, clock_a, out_obs, out_code, status, out_term, out_trunc, final_obs, final_int, final_return):
    """After every copy has stepped: the Gymnasium endings, and the final observation and episode summary of the
    copies that ended (``final_int`` rows: ending code, length, seed, envelope events, and ``final_return``; the
    other copies' entries zero, the code NO_END and the seed -1).  Returns (the first diverged copy or -1, how many
    ended); nothing is written when a copy diverged."""
    n = out_code.shape[0]
    for c in range(n):
        if status[c] != ERR_NONE:
            return c, 0
    ended = 0
    for c in range(n):
        code = out_code[c]
        out_term[c] = code != rw.NO_END and code != rw.CODE_TIME
        out_trunc[c] = code == rw.CODE_TIME
        if code != rw.NO_END:
            ended += 1
    if ended == 0:
        return -1, 0
    width = out_obs.shape[1]
    for c in range(n):
        code = out_code[c]
        if code == rw.NO_END:
            for col in range(width):
                final_obs[c, col] = 0.0
            final_int[0, c] = rw.NO_END
            final_int[1, c] = 0
            final_int[2, c] = -1
            final_int[3, c] = 0
            final_return[c] = 0.0
            continue
        for col in range(width):
            final_obs[c, col] = out_obs[c, col]
        final_int[0, c] = code
        final_int[1, c] = n_a[c, N_STEP]
        final_int[2, c] = n_a[c, N_SEED]
        final_int[3, c] = n_a[c, N_ENVELOPE]
        final_return[c] = clock_a[c, 1]
    return -1, ended


@_jit
def reset_ended(groups, queue_obs, head, queue_len, out_code, out_obs, new_seed):
    """The copies that ended this step take their next episodes, queue entries in copy order (entry
    ``head % queue_len`` first), copied field by field (``groups``: :func:`.vector_layout.grouped`); each copy's new
    episode seed into ``new_seed`` (-1 for the copies that sail on).  Returns the new head.  Called only when some
    copy ended: the buffer pairs are twice as many arrays for numba to unbox as the step takes."""
    n_a = groups[N_GROUP][N_IN_GROUP][0]
    width = out_obs.shape[1]
    for c in range(out_code.shape[0]):
        if out_code[c] == rw.NO_END:
            new_seed[c] = -1
            continue
        q = head % queue_len
        head += 1
        _take(groups, c, q)
        for col in range(width):
            out_obs[c, col] = queue_obs[q, col]
        new_seed[c] = n_a[c, N_SEED]
    return head


@_jit
def step_serial(fields, param_table, rudder, rpm, has_rpm, chunks, obs_kind, width, k_neigh, n_rays, ray_range_L,
                out_obs, out_reward, out_code, status, out_moving, out_terms, out_term, out_trunc, final_obs, final_int,
                final_return):
    """One step of every copy in one call: :func:`_step_copies`, then :func:`_finish` (endings, final infos).
    Returns :func:`_finish`'s pair; when some copy ended, :func:`reset_ended` starts the next episodes."""
    _step_serial(fields, param_table, rudder, rpm, has_rpm, chunks, obs_kind, width, k_neigh, n_rays, ray_range_L,
                 out_obs, out_reward, out_code, status, out_moving, out_terms)
    return _finish(fields[F_N], fields[F_CLOCK], out_obs, out_code, status, out_term, out_trunc, final_obs,
                   final_int, final_return)


@_jit
def step_parallel(fields, param_table, rudder, rpm, has_rpm, chunks, obs_kind, width, k_neigh, n_rays, ray_range_L,
                  out_obs, out_reward, out_code, status, out_moving, out_terms, out_term, out_trunc, final_obs,
                  final_int, final_return):
    """:func:`step_serial` with the copies stepped in ``chunks`` blocks by numba's ``prange`` (the rest serial)."""
    _step_parallel(fields, param_table, rudder, rpm, has_rpm, chunks, obs_kind, width, k_neigh, n_rays,
                   ray_range_L, out_obs, out_reward, out_code, status, out_moving, out_terms)
    return _finish(fields[F_N], fields[F_CLOCK], out_obs, out_code, status, out_term, out_trunc, final_obs,
                   final_int, final_return)


__all__ = ["ACTION_KIND_CONTINUOUS", "ACTION_KIND_NORMALISED", "ACTION_KIND_PAPER", "ACTION_KIND_RUDDER_SPEED",
           "ACTION_KIND_RUDDER_SPEED_DISCRETE", "OBS_KIND_NEIGHBOURS", "OBS_KIND_PAPER", "decode_actions",
           "reset_ended", "step_parallel", "step_serial"]
