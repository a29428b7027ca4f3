"""The light info mode (infos="light"): what it documents, and that nothing else changes."""

from __future__ import annotations

import numpy as np
import pytest

from marinetraffic.envs.parallel import INFO_MODES, MarineTrafficEnv, NavState


def _play(scenario, infos, seed, steps):
    """One episode with seeded random rudders; every step's outputs, and for the light mode what the on-demand
    methods give right after it."""
    env = MarineTrafficEnv(scenario, infos=infos)
    rng = np.random.default_rng(seed)
    obs, info = env.reset(seed=seed)
    trace = [dict(obs=obs, infos=info, arrays=env.info_arrays(),
                  full={a: env.full_info(a) for a in info}, nav={a: env.nav(a) for a in info})]
    for _ in range(steps):
        if not env.agents:
            break
        actions = {a: int(rng.integers(0, 5)) for a in env.agents}
        obs, rew, term, trunc, info = env.step(actions)
        trace.append(dict(obs=obs, rew=rew, term=term, trunc=trunc, infos=info, arrays=env.info_arrays(),
                          full={a: env.full_info(a) for a in info}, nav={a: env.nav(a) for a in info}))
    return env, trace


@pytest.mark.parametrize("scenario,seed", [("multi-crossing-v1", 3), ("four-way-crossing-v1", 0)])
def test_light_infos_hold_what_they_document_and_change_nothing_else(scenario, seed):
    full_env, full = _play(scenario, "full", seed, 400)
    _, light = _play(scenario, "light", seed, 400)
    assert len(full) == len(light)
    ended = 0
    for f, g in zip(full, light):
        # Observations, rewards and endings do not depend on the info mode.
        assert f.keys() == g.keys()
        assert f["obs"].keys() == g["obs"].keys()
        assert all(np.array_equal(f["obs"][a], g["obs"][a]) for a in f["obs"])
        for key in ("rew", "term", "trunc"):
            assert f.get(key) == g.get(key)
        names = full_env.possible_agents
        for a, info in g["infos"].items():
            want = f["infos"][a]
            # The light info: "events" when there are any, "end" on the step the episode ends, nothing else.
            assert set(info) <= {"events", "end"}
            assert info.get("events", []) == want["events"]
            assert info.get("end") == want["end"]
            assert ("end" in info) == (a in g.get("term", {}) and (g["term"][a] or g["trunc"][a]))
            ended += "end" in info
            # full_info() is the full mode's info, nav included; nav() its NavState.
            assert g["full"][a] == want
            assert isinstance(g["nav"][a], NavState) and g["nav"][a] == want["nav"]
            np.testing.assert_array_equal(g["nav"][a].velocity_mps, want["nav"].velocity_mps)
            if want["end"]:  # retiring zeroes a ship's velocity; the step's NavState keeps the step's
                assert np.hypot(*g["nav"][a].velocity_mps) > 0.0
            # info_arrays() holds the full infos' values, bit for bit.
            k = names.index(a)
            arr = g["arrays"]
            assert arr["live"][k] and arr["step"] == want["step"]
            terms = want["reward_terms"]
            assert arr["reward_terms"][k].tolist() == [terms["r1"], terms["r2"], terms["r3"], terms["terminal"]]
            assert (arr["cr"][k], arr["dcpa_L"][k], arr["tcpa_nd"][k], arr["return"][k]) == (
                want["cr"], want["dcpa_L"], want["tcpa_nd"], want["return"])
            crit = int(arr["critical"][k])
            assert (crit >= 0) == (want["critical"] is not None)
            if crit >= 0:
                assert full_env._target_names[crit] == (want["critical"]["name"], want["critical"]["kind"])
        gone = [k for k, a in enumerate(names) if a not in g["infos"]]
        assert not g["arrays"]["live"][gone].any() and np.isnan(g["arrays"]["cr"][gone]).all()
        assert (g["arrays"]["critical"][gone] == -1).all()
    assert ended >= 2  # the episodes end agents: the "end" and "events" keys were tested
    assert any(np.isfinite(g["arrays"]["dcpa_L"]).any() for g in light)


def test_light_infos_are_small_and_bad_modes_are_refused():
    env = MarineTrafficEnv("head-on-v1", infos="light")
    _, infos = env.reset(seed=0)
    assert infos == {a: {} for a in env.possible_agents}
    _, _, _, _, infos = env.step({a: 2 for a in env.agents})
    assert infos == {a: {} for a in env.possible_agents}
    with pytest.raises(KeyError, match="not a live agent"):
        env.full_info("nobody")
    with pytest.raises(ValueError, match="infos must be one of"):
        MarineTrafficEnv("head-on-v1", infos="none")
    with pytest.raises(RuntimeError, match="reset"):
        MarineTrafficEnv("head-on-v1", infos="light").info_arrays()
    assert INFO_MODES == ("full", "light")
