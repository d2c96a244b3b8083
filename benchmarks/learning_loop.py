"""Primitive steps per second of the SMDP learner on a grid domain, beside Farama Minigrid's env steps/s.

Both are measured in the same process, one after the other:

- **learner**: complete :func:`factoring.smdp.smdp_q_learning` calls (option compilation, outcome cache,
  the numba episode loop, building the logged trajectories) with the dissertation's settings — 500
  episodes of at most 500 steps — on training domain 0 of suite 0, once with the domain's four optimal
  options and once with primitives only; steps are all primitive steps taken (an option's steps count).
  One warm-up call first loads the compiled kernels, as any experiment does once per process.
- **Farama**: ``gymnasium.make("MiniGrid-DoorKey-8x8-v0")`` stepped with uniformly random actions (reset
  on episode end), the raw env cost without any learning.

The ratio is learner steps/s over Farama env steps/s (target >= 100). The last line is JSON:
``{"learner_steps_per_s": ..., "farama_steps_per_s": ..., "ratio": ...}``.

Run: ``python benchmarks/learning_loop.py [--repeats N] [--farama-steps N]``
"""

from __future__ import annotations

import json
import time

import numpy as np
from bench_options import parse_options

OPTIONS = {
    "repeats": (5, "learning runs per setting (default 5)"),
    "farama_steps": (30_000, "Farama env steps (default 30000)"),
}
"""The command line: ``--name`` per entry, ``(default, help)`` (:mod:`bench_options`)."""


def learner_rate(repeats: int) -> tuple[float, dict[str, float]]:
    from factoring.smdp import SMDPConfig, smdp_q_learning
    from minigrid_like.domain import GridDomain
    from scenes.grid_sampler import suite_layout

    domain = GridDomain(suite_layout(0, "train", 0))
    config = SMDPConfig()
    smdp_q_learning(domain, domain.options(), np.random.default_rng(0), SMDPConfig(n_episodes=2))  # warm-up
    steps = 0
    seconds = 0.0
    detail = {}
    for label, options in (("with options", domain.options()), ("primitives only", [])):
        label_steps, label_seconds = 0, 0.0
        for repeat in range(repeats):
            started = time.perf_counter()
            result = smdp_q_learning(domain, options, np.random.default_rng(repeat), config)
            label_seconds += time.perf_counter() - started
            label_steps += result.primitive_steps
        detail[label] = label_steps / label_seconds
        steps += label_steps
        seconds += label_seconds
    return steps / seconds, detail


def farama_rate(n_steps: int) -> float:
    import gymnasium as gym
    import minigrid  # noqa: F401  (registers the MiniGrid ids)

    env = gym.make("MiniGrid-DoorKey-8x8-v0")
    env.reset(seed=0)
    actions = np.random.default_rng(0).integers(0, env.action_space.n, size=n_steps)
    started = time.perf_counter()
    for action in actions:
        _, _, terminated, truncated, _ = env.step(int(action))
        if terminated or truncated:
            env.reset()
    rate = n_steps / (time.perf_counter() - started)
    env.close()
    return rate


def main() -> None:
    options = parse_options(__doc__, OPTIONS)
    learner, detail = learner_rate(options.repeats)
    farama = farama_rate(options.farama_steps)
    for label, rate in detail.items():
        print(f"learner ({label}): {rate:,.0f} primitive steps/s")
    print(f"learner (all runs): {learner:,.0f} primitive steps/s")
    print(f"Farama MiniGrid-DoorKey-8x8-v0, random actions: {farama:,.0f} env steps/s")
    print(f"ratio: {learner / farama:,.1f}")
    print(
        json.dumps(
            {
                "learner_steps_per_s": round(learner),
                "farama_steps_per_s": round(farama),
                "ratio": round(learner / farama, 1),
            }
        )
    )


if __name__ == "__main__":
    main()
