"""Steady speed against the propeller command, per catalogue hull: what the speed actions of the env command
(:mod:`marinetraffic.sim.telegraph`) and where each ship settles.

    python benchmarks/speed_rpm.py [--steps N]

For every hull and speed fraction (-1 stop, -0.5 slow, 0 design, +0.5, +1 full) the table gives the commanded
steady speed and rpm, then a straight run from the design speed at that rpm, rudder amidships, in calm water,
stepped at the env's 0.3 L/U for ``--steps`` steps (default 2000 = 600 L/U): the speed it settled at, its error
against the command, and the time it took to come within 2 % of U0 of the command.  Last column: the same run with
10 deg of rudder held (the speed a turn costs: the command is an rpm, not a speed autopilot).  A deterministic
simulation: no timings.
"""

from __future__ import annotations

import argparse

from marinetraffic.sim import dynamics, telegraph, vessels
from marinetraffic.units import mps_to_kn, rps_to_rpm

FRACTIONS = (-1.0, -0.5, 0.0, 0.5, 1.0)


def settle(vessel, rps: float, rudder_rad: float, steps: int) -> tuple[float, list[float]]:
    """(final u / U0, u / U0 after every step)."""
    u0 = vessel.design_speed_mps
    params = dynamics.pack([vessel])
    state = dynamics.straight_run_state([vessel], x_m=[0.0], y_m=[0.0], psi_rad=[0.0], speed_mps=[u0])
    command = dynamics.hold_course_command(state)
    command[0, dynamics.C_N] = rps
    command[0, dynamics.C_DELTA] = rudder_rad
    dt = 0.3 * vessel.time_scale_s
    speeds = []
    for _ in range(steps):
        dynamics.step(params, state, command, dt)
        speeds.append(state[0, dynamics.S_U] / u0)
    return speeds[-1], speeds


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=2000)
    args = parser.parse_args(argv)
    print(f"| hull | fraction | command u/U0 (kn) | rpm | straight run: settled u/U0 | error (U0) | within 2 % after "
          f"(L/U) | rudder 10 deg: u/U0 |")
    print("|---|---|---|---|---|---|---|---|")
    for vessel in vessels.CATALOGUE.values():
        t = telegraph.for_vessel(vessel)
        u0 = vessel.design_speed_mps
        for f in FRACTIONS:
            target = t.speed_mps(f) / u0
            rps = t.rps(f)
            final, speeds = settle(vessel, rps, 0.0, args.steps)
            inside = None
            for k in range(len(speeds) - 1, -1, -1):
                if abs(speeds[k] - target) > 0.02:
                    inside = (k + 1) * 0.3 if k + 1 < len(speeds) else None
                    break
            else:
                inside = 0.0
            turn, _ = settle(vessel, rps, 0.1745329, args.steps)
            shown = "never" if inside is None else f"{inside:.0f}"
            print(f"| {vessel.name} | {f:+.1f} | {target:.3f} ({mps_to_kn(target * u0):.1f}) | {rps_to_rpm(rps):.2f} | "
                  f"{final:.4f} | {final - target:+.4f} | {shown} | {turn:.3f} |")


if __name__ == "__main__":
    main()
