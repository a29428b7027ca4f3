"""The batched env's compiled step (:mod:`.vector`): every copy's decision step in one numba call, with the
auto-reset of the copies whose episodes ended.

Per copy the kernel takes views of the copy's packed rows (:mod:`.vector_layout`) at exactly the episode's shapes
and runs the standard env's own compiled phases on them, in the standard env's order:

* simulate: :func:`marinetraffic.sim.world._step_impl` (autopilot guidance and control, RK4 of every MMG ship,
  their poses, the agent's route progress, the envelope check), the gust update before it
  (:func:`marinetraffic.sim.dynamics.weather._set_air_velocity`), the constant-velocity ships after it
  (:func:`marinetraffic.sim.world.constant_poses`), then contacts (:func:`marinetraffic.sim.collision.check_kernel`
  on the same arguments :meth:`World.contacts <marinetraffic.sim.world.World.contacts>` builds);
* observe and score: :func:`marinetraffic.envs.parallel._sense_and_score` (sensing, the paper observation, the
  reward terms and the wandering test) and :func:`marinetraffic.envs.observations.neighbours_kernel`;
* end and reward: :data:`marinetraffic.envs.rewards.ending_kernel` and :data:`~marinetraffic.envs.rewards.reward_kernel`
  (the rule :func:`marinetraffic.envs.rewards.reward` runs in Python).

So there is one physics and one reward: nothing here computes a force, a pose, a risk or a reward of its own.

The copies are split into ``chunks`` contiguous blocks, one per thread (``prange``; the serial build runs them in
turn), each with its own scratch arrays.  Which queued episode an ended copy takes is decided after every copy has
stepped, in copy order, so that the assignment (and every seed) does not depend on the threads.
"""

from __future__ import annotations

import numba
import numpy as np

from ..sim import collision
from ..sim import world as W
from ..sim.dynamics import weather
from . import observations as obs
from . import rewards as rw
from .parallel import _OUT_SIZE, _OUT_TERMS, _OUT_WANDER, _sense_and_score
from .vector_layout import (F, FIELDS, N_AGENT, N_AGENT_HULL, N_B, N_C, N_ENVELOPE, N_G1, N_GUSTS, N_H, N_HAS_ENV,
                            N_I, N_K, N_LG1, N_LV, N_M, N_MAX_STEPS, N_P, N_R, N_S, N_SEED, N_ST, N_STEP, N_T, N_V,
                            N_WANDER)

# numba reads these module-level ints as compile-time constants.
OBS_KIND_PAPER = 0
OBS_KIND_NEIGHBOURS = 1

ERR_NONE = -1
"""``status`` of a copy whose step went well; otherwise the MMG row whose state diverged."""

_NF = len(FIELDS)
O_AP_TABLE, O_AP_WP, O_Y_INT, O_BETA, O_PID, O_Z, O_PREV, O_PSI_D = (
    F["ap_table"], F["ap_wp"], F["y_int"], F["beta_hat"], F["pid"], F["z"], F["prev_error"], F["psi_d"])
O_PARAMS, O_STATE, O_COMMAND, O_WATCH, O_ENV, O_STEP_CONSTS = (
    F["params"], F["state"], F["command"], F["watch"], F["environment"], F["step_consts"])
O_POS, O_VEL, O_HEADING, O_SIZE, O_CIRCLE_R, O_AGENT_WP, O_AGENT_FLOAT, O_BODIES, O_CONSTS = (
    F["position"], F["velocity"], F["heading"], F["size"], F["circle_radius"], F["agent_wp"], F["agent_float"],
    F["bodies"], F["consts"])
O_STATIC_POS, O_STATIC_SIZE, O_HULL_LEN, O_HULL_BEAM, O_CIRCLES, O_PV, O_PBOX, O_LV, O_LBOX, O_BV, O_COLLIDE = (
    F["static_pos"], F["static_size"], F["hull_length"], F["hull_beam"], F["circles"], F["pv"], F["pbox"], F["lv"],
    F["lbox"], F["bv"], F["collide"])
O_CSTART, O_CVEL, O_TERMINAL, O_GUST, O_WIND, O_CLOCK = (
    F["const_start"], F["const_velocity"], F["terminal"], F["gust"], F["wind"], F["clock"])
O_IDS, O_AP_LEG, O_AGENT_LEG, O_AGENT_INT, O_HULL_IDS, O_CIRCLE_IDS, O_CONST_IDS, O_POFF, O_LOFF, O_N = (
    F["ids"], F["ap_leg"], F["agent_leg"], F["agent_int"], F["hull_ids"], F["circle_ids"], F["const_ids"], F["poff"],
    F["loff"], F["n"])
O_AP_FIN, O_PRIMED, O_ACTIVE, O_AGENT_FIN, O_MOVING = (
    F["ap_finished"], F["primed"], F["active"], F["agent_finished"], F["moving"])
L_WF, L_WI, L_WB, L_KA, L_KP, L_PCOL, L_ECOL = range(_NF, _NF + 7)
"""Entries of the layout array after the field offsets: row widths, then the inner capacities."""

_jit = numba.njit(cache=True, nogil=True)


@_jit
def _v1(buf, c, lay, field, n):
    o = lay[field]
    return buf[c, o:o + n]


@_jit
def _v2(buf, c, lay, field, n, m):
    o = lay[field]
    return buf[c, o:o + n * m].reshape((n, m))


@_jit
def _v3(buf, c, lay, field, n, m, k):
    o = lay[field]
    return buf[c, o:o + n * m * k].reshape((n, m, k))


def _step_copies(fb, ib, bb, lay, rudder, chunks, obs_kind, width, k_neigh, out_obs, out_reward, out_code,
                 status, out_moving, out_terms):
    """Step every copy once (no reset); per copy its observation row, reward, ending code (rewards.NO_END or an
    index into rewards.ENDINGS), ``status`` (ERR_NONE or a diverged MMG row), whether a collision's other party
    moves, and the step's reward terms r1, r2, r3.  Compiled twice: serial and with ``prange`` over ``chunks`` blocks."""
    n_copies = fb.shape[0]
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
        for c in range(lo, hi):
            t_cap = max(t_cap, ib[c, lay[O_N] + N_T])
            h_cap = max(h_cap, ib[c, lay[O_N] + N_H])
            r_cap = max(r_cap, ib[c, lay[O_N] + N_R])
        out = np.zeros((1, _OUT_SIZE))
        pair = np.zeros((4, 1, t_cap))
        visible = np.zeros((1, t_cap), dtype=np.bool_)
        paper_row = np.zeros((1, max(width, 1)), dtype=np.float32)
        table = np.zeros((1, max(k_neigh, 1), 7))
        alive = np.ones(1, dtype=np.bool_)
        hx = np.zeros(h_cap)
        hy = np.zeros(h_cap)
        hpsi = np.zeros(h_cap)
        hact = np.zeros(h_cap, dtype=np.bool_)
        mxy = np.zeros((r_cap, 2))
        mr = np.zeros(r_cap)
        mid = np.zeros(r_cap, dtype=np.int64)
        rows = np.empty((64, 3), dtype=np.int64)
        for c in range(lo, hi):
            status[c] = ERR_NONE
            n = _v1(ib, c, lay, O_N, N_ENVELOPE + 1)
            ns, nm, npp, nt, nh, nr = n[N_S], n[N_M], n[N_P], n[N_T], n[N_H], n[N_R]
            ka = lay[L_KA]
            kp = lay[L_KP]
            state = _v2(fb, c, lay, O_STATE, nm, 8)
            command = _v2(fb, c, lay, O_COMMAND, nm, 2)
            params = _v2(fb, c, lay, O_PARAMS, nm, lay[L_PCOL])
            watch = _v2(fb, c, lay, O_WATCH, nm, W._WATCH_SIZE)
            consts5 = _v1(fb, c, lay, O_STEP_CONSTS, 5)
            pos = _v2(fb, c, lay, O_POS, ns, 2)
            vel = _v2(fb, c, lay, O_VEL, ns, 2)
            heading = _v1(fb, c, lay, O_HEADING, ns)
            active = _v1(bb, c, lay, O_ACTIVE, ns)
            agent_wp = _v3(fb, c, lay, O_AGENT_WP, 1, ka, 2)
            agent_leg = _v1(ib, c, lay, O_AGENT_LEG, 1)
            agent_fin = _v1(bb, c, lay, O_AGENT_FIN, 1)
            ids = _v1(ib, c, lay, O_IDS, n[N_I])
            clock = _v1(fb, c, lay, O_CLOCK, 2)
            envv = _v2(fb, c, lay, O_ENV, nm, lay[L_ECOL])
            if n[N_GUSTS]:
                gust = _v2(fb, c, lay, O_GUST, 3, weather.GUST_COMPONENTS)
                wind = _v1(fb, c, lay, O_WIND, 2)
                weather._set_air_velocity(envv, gust[0], gust[1], gust[2], wind[0], wind[1], clock[0])
            r = rudder[c:c + 1]
            if n[N_HAS_ENV]:
                bad = W._step_impl(
                    W._STAGE_ALL, r, ids, _v2(fb, c, lay, O_AP_TABLE, npp, 8), _v3(fb, c, lay, O_AP_WP, npp, kp, 2),
                    _v1(ib, c, lay, O_AP_LEG, npp), _v1(fb, c, lay, O_Y_INT, npp), _v1(fb, c, lay, O_BETA, npp),
                    _v1(bb, c, lay, O_AP_FIN, npp), _v2(fb, c, lay, O_PID, npp, 4), _v1(fb, c, lay, O_Z, npp),
                    _v1(fb, c, lay, O_PREV, npp), _v1(bb, c, lay, O_PRIMED, npp), _v1(fb, c, lay, O_PSI_D, npp),
                    params, state, command, consts5, active, pos, vel, heading, agent_wp, agent_leg, agent_fin,
                    watch, envv)
            else:
                bad = W._step_impl(
                    W._STAGE_ALL, r, ids, _v2(fb, c, lay, O_AP_TABLE, npp, 8), _v3(fb, c, lay, O_AP_WP, npp, kp, 2),
                    _v1(ib, c, lay, O_AP_LEG, npp), _v1(fb, c, lay, O_Y_INT, npp), _v1(fb, c, lay, O_BETA, npp),
                    _v1(bb, c, lay, O_AP_FIN, npp), _v2(fb, c, lay, O_PID, npp, 4), _v1(fb, c, lay, O_Z, npp),
                    _v1(fb, c, lay, O_PREV, npp), _v1(bb, c, lay, O_PRIMED, npp), _v1(fb, c, lay, O_PSI_D, npp),
                    params, state, command, consts5, active, pos, vel, heading, agent_wp, agent_leg, agent_fin,
                    watch, None)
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
            W.constant_poses(_v1(ib, c, lay, O_CONST_IDS, n[N_K]), _v2(fb, c, lay, O_CSTART, n[N_K], 2),
                             _v2(fb, c, lay, O_CVEL, n[N_K], 2), active, clock[0], pos, vel)

            # Contacts, on the arguments World.contacts builds (hull ships; active circular ships as moving circles).
            hull_ids = _v1(ib, c, lay, O_HULL_IDS, nh)
            for h in range(nh):
                i = hull_ids[h]
                hx[h] = pos[i, 0]
                hy[h] = pos[i, 1]
                hpsi[h] = heading[i]
                hact[h] = active[i]
            circle_ids = _v1(ib, c, lay, O_CIRCLE_IDS, nr)
            circle_r = _v1(fb, c, lay, O_CIRCLE_R, ns)
            m = 0
            for q in range(nr):
                i = circle_ids[q]
                if active[i]:
                    mxy[m, 0] = pos[i, 0]
                    mxy[m, 1] = pos[i, 1]
                    mr[m] = circle_r[i]
                    mid[m] = i
                    m += 1
            collide = _v1(fb, c, lay, O_COLLIDE, 2)
            args_c = _v2(fb, c, lay, O_CIRCLES, n[N_C], 3)
            pv = _v2(fb, c, lay, O_PV, n[N_V], 2)
            poff = _v1(ib, c, lay, O_POFF, n[N_G1])
            pbox = _v2(fb, c, lay, O_PBOX, n[N_G1] - 1, 4)
            lv = _v2(fb, c, lay, O_LV, n[N_LV], 2)
            loff = _v1(ib, c, lay, O_LOFF, n[N_LG1])
            lbox = _v2(fb, c, lay, O_LBOX, n[N_LG1] - 1, 4)
            bv = _v2(fb, c, lay, O_BV, n[N_B], 2)
            hull_len = _v1(fb, c, lay, O_HULL_LEN, nh)
            hull_beam = _v1(fb, c, lay, O_HULL_BEAM, nh)
            count = collision.check_kernel(hx[:nh], hy[:nh], hpsi[:nh], hull_len, hull_beam, collide[0],
                                           collide[1:2], hact[:nh], mxy[:m], mr[:m], args_c, pv, poff, pbox, lv,
                                           loff, lbox, bv, collision.CONTACT_TOL_M, rows)
            if count > rows.shape[0]:
                rows = np.empty((2 * count, 3), dtype=np.int64)
                count = collision.check_kernel(hx[:nh], hy[:nh], hpsi[:nh], hull_len, hull_beam, collide[0],
                                               collide[1:2], hact[:nh], mxy[:m], mr[:m], args_c, pv, poff, pbox,
                                               lv, loff, lbox, bv, collision.CONTACT_TOL_M, rows)
            moving_flags = _v1(bb, c, lay, O_MOVING, ns)
            collided = False
            moving = False
            for q in range(count):
                if rows[q, 0] != n[N_AGENT_HULL]:
                    continue
                collided = True
                kind = rows[q, 2]
                if kind == collision.KIND_SHIP:
                    moving = moving or moving_flags[hull_ids[rows[q, 1]]]
                elif kind == collision.KIND_MOVING:
                    moving = moving or moving_flags[mid[rows[q, 1]]]

            # Observe and score.
            agent_int = _v2(ib, c, lay, O_AGENT_INT, 1, 4)
            agent_float = _v2(fb, c, lay, O_AGENT_FLOAT, 1, obs.AF_SIZE_TOTAL)
            pv_t = pair[:, :, :nt]
            vis_t = visible[:, :nt]
            _sense_and_score(agent_int, agent_float, agent_wp, agent_leg, state, pos, vel, active,
                             _v2(fb, c, lay, O_BODIES, nt, 3), _v1(fb, c, lay, O_CONSTS, obs.N_CONSTANTS + 5), out,
                             pv_t, vis_t, paper_row)
            if obs_kind == OBS_KIND_PAPER:
                for col in range(width):
                    out_obs[c, col] = paper_row[0, col]
            else:
                nst = n[N_ST]
                obs.neighbours_kernel(alive, agent_int[:, obs.AI_SHIP], agent_float[:, obs.AF_LENGTH],
                                      agent_float[:, obs.AF_SPEED], pos, vel, heading, _v1(fb, c, lay, O_SIZE, ns),
                                      _v2(fb, c, lay, O_STATIC_POS, nst, 2), _v1(fb, c, lay, O_STATIC_SIZE, nst),
                                      pv_t[obs.PAIR_RANGE], pv_t[obs.PAIR_CR], vis_t, k_neigh, table)
                for col in range(7):
                    out_obs[c, col] = out[0, obs.OUT_OWN + col]
                for slot in range(k_neigh):
                    for col in range(7):
                        out_obs[c, 7 + 7 * slot + col] = table[0, slot, col]

            # End, then reward (the terminal reward depends on how the episode ended).
            wander = n[N_WANDER] != 0 and out[0, _OUT_WANDER] != 0.0
            code = rw.ending_kernel(collided, agent_fin[0], wander, n[N_STEP] >= n[N_MAX_STEPS])
            term = _v1(fb, c, lay, O_TERMINAL, 4)
            reward, _ = rw.reward_kernel(code, out[0, _OUT_TERMS], out[0, _OUT_TERMS + 1], out[0, _OUT_TERMS + 2],
                                         moving, term[0], term[1], term[2], term[3])
            clock[1] += reward
            out_reward[c] = reward
            out_code[c] = code
            out_moving[c] = moving
            for col in range(3):
                out_terms[c, col] = out[0, _OUT_TERMS + col]


def _load_copies(fb, ib, bb, pool_f, pool_i, pool_b, pool_obs, chunks, assign, out_obs):
    """Copies whose ``assign`` entry is >= 0 take that queued episode (its rows and first observation)."""
    n_copies = fb.shape[0]
    per = (n_copies + chunks - 1) // chunks
    for chunk in numba.prange(chunks):
        lo = chunk * per
        hi = min(n_copies, lo + per)
        for c in range(lo, hi):
            q = assign[c]
            if q < 0:
                continue
            fb[c, :] = pool_f[q, :]
            ib[c, :] = pool_i[q, :]
            bb[c, :] = pool_b[q, :]
            out_obs[c, :] = pool_obs[q, :]


step_serial = numba.njit(cache=True, nogil=True)(_step_copies)
step_parallel = numba.njit(cache=True, nogil=True, parallel=True)(_step_copies)
load_serial = numba.njit(cache=True, nogil=True)(_load_copies)
load_parallel = numba.njit(cache=True, nogil=True, parallel=True)(_load_copies)


@_jit
def assign_queue(codes, status, head, queue_len, assign):
    """Queue entries for the copies that ended this step, in copy order (entry ``head % queue_len`` first); returns
    the new head."""
    for c in range(codes.shape[0]):
        if codes[c] != rw.NO_END and status[c] == ERR_NONE:
            assign[c] = head % queue_len
            head += 1
        else:
            assign[c] = -1
    return head


__all__ = ["OBS_KIND_NEIGHBOURS", "OBS_KIND_PAPER", "assign_queue", "load_parallel", "load_serial", "step_parallel",
           "step_serial", "N_SEED"]
