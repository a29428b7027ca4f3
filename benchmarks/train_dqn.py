"""How long the paper's DQN takes to train on this machine (issue 5 target: the full static run in <= 10 min).

    python benchmarks/train_dqn.py [--config static] [--episodes 300] [--log runs/x/episodes.csv]

Trains the first ``--episodes`` episodes of the configuration (in memory, no files), profiles the loop by phase
(environment step, acting, gradient steps, book-keeping) and extrapolates the full run's wall time:

- *per step*: cost per environment step (all phases, gradient steps amortised at 1/train_every) times the number
  of environment steps of the full run, taken from a finished run's CSV log (``--log``) when given, else bounded
  above by episodes x 160 steps (every episode timing out);
- *measured*: the ``wall_s`` of the last row of ``--log``: the real full run.

It also times one greedy action with the numpy mirror against a torch forward pass, in CPU time (why acting uses
numpy: the figure quoted in ``marinetraffic.baselines.dqn.network``), with the load average beside it.
Figures only, never assertions: the machine is shared and timings vary.
"""

from __future__ import annotations

import argparse
import csv
import os
import sys
import time


def act_costs(obs_size: int = 7, n: int = 20_000, repeats: int = 3) -> tuple[float, float, float]:
    """CPU seconds per greedy action at batch 1: (numpy mirror in float32 as training acts, in float64 as the
    shipped policies act, torch forward under no_grad), best of ``repeats``."""
    import numpy as np
    import torch

    from marinetraffic.baselines.dqn.network import NumpyMirror, QNetwork

    net = QNetwork(obs_size, 5)
    mirror = NumpyMirror(net)
    mirror64 = NumpyMirror(net, dtype=np.float64)
    x = np.zeros((1, obs_size), dtype=np.float32)
    xt = torch.from_numpy(x)

    def torch_greedy():
        with torch.no_grad():
            return int(net(xt).argmax(dim=1))

    def cost(f) -> float:
        best = float("inf")
        for _ in range(repeats):
            t = time.process_time()
            for _ in range(n):
                f()
            best = min(best, (time.process_time() - t) / n)
        return best

    return cost(lambda: mirror.greedy(x)), cost(lambda: mirror64.greedy(x)), cost(torch_greedy)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--config", default="static")
    parser.add_argument("--episodes", type=int, default=300, help="episodes to time (from the start of the run)")
    parser.add_argument("--log", default=None, help="episodes.csv of a finished full run (steps and wall time)")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args(argv)

    from marinetraffic.baselines.dqn.config import get_config
    from marinetraffic.baselines.dqn.train import Trainer

    config = get_config(args.config)
    # Keep the full run's epsilon schedule, so the timed episodes are those of the real run.
    trainer = Trainer(config.replace(episodes=args.episodes, epsilon_episodes=config.episodes), seed=args.seed)
    t0, c0 = time.perf_counter(), time.process_time()
    trainer.run()
    wall = time.perf_counter() - t0
    cpu = time.process_time() - c0
    steps = trainer.env_steps
    per_step = wall / steps
    cpu_per_step = cpu / steps
    tm = trainer.timing.as_dict()
    print(f"{config.name}: first {args.episodes} episodes, {steps} env steps, {trainer.gradient_steps} "
          f"gradient steps in {wall:.1f} s = {steps / wall:.0f} env steps/s (process CPU {cpu:.1f} s: "
          f"{steps / cpu:.0f} steps per CPU second; the ratio shows how much other jobs took the cores; load average "
          f"{os.getloadavg()[0]:.2f})")
    print("  profile: " + ", ".join(f"{k} {v / steps * 1e6:.0f} us/step ({v / wall:.0%})" for k, v in tm.items()))
    t_np, t_np64, t_torch = act_costs(trainer.obs_size)
    print(f"  one greedy action (CPU time, batch 1): numpy mirror {t_np * 1e6:.1f} us (float64, the policy's: "
          f"{t_np64 * 1e6:.1f} us), torch forward "
          f"{t_torch * 1e6:.1f} us; load average {os.getloadavg()[0]:.2f}")

    upper = config.episodes * config.max_episode_steps
    print(f"  full run upper bound ({config.episodes} episodes x {config.max_episode_steps} steps): "
          f"{upper * per_step / 60:.1f} min wall, {upper * cpu_per_step / 60:.1f} min on an idle core")
    if args.log:
        with open(args.log, newline="") as fh:
            rows = list(csv.DictReader(fh))
        full_steps = int(rows[-1]["env_steps"])
        print(f"  full run from {args.log}: {len(rows)} episodes, {full_steps} env steps "
              f"(mean {full_steps / len(rows):.0f} per episode)")
        print(f"  extrapolated full run at this step cost: {full_steps * per_step / 60:.1f} min wall, "
              f"{full_steps * cpu_per_step / 60:.1f} min on an idle core")
        print(f"  measured full run wall time: {float(rows[-1]['wall_s']) / 60:.1f} min")
    return 0


if __name__ == "__main__":
    sys.exit(main())
