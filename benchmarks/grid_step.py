"""Steps per second of our grid env against Farama Minigrid's DoorKey-8x8, same process, same API.

Both environments are made with ``gymnasium.make`` (so both carry gymnasium's default wrappers) with
the same keyword arguments (none), driven by the same number of uniformly random actions drawn from a
seeded generator before timing starts, and reset whenever an episode ends (resets are timed too).
Each measurement is repeated and the best repeat is kept for both, alternating the two envs so that
background load hits both alike. Figures for our other registered variants are printed on the way.

    python benchmarks/grid_step.py [--steps 50000] [--repeats 3] [--seed 0]

The last line is JSON: ``{"ours_steps_per_s": ..., "farama_steps_per_s": ..., "ratio": ...}``.
"""

from __future__ import annotations

import json
import time

import gymnasium as gym
import minigrid  # noqa: F401  (registers the MiniGrid-* ids)
import numpy as np
from bench_options import parse_options

import minigrid_like  # noqa: F401  (registers the FactoredSkills/* ids)

OPTIONS = {
    "steps": (50_000, "steps per measurement (both envs)"),
    "repeats": (3, "measurements per env; the best is kept"),
    "seed": (0, "seed of the action sequences and resets"),
}
"""The command line: ``--name`` per entry, ``(default, help)`` (:mod:`bench_options`)."""

OURS = "FactoredSkills/KeyDoor-v0"
FARAMA = "MiniGrid-DoorKey-8x8-v0"


def steps_per_second(env: gym.Env, actions: np.ndarray, seed: int) -> float:
    """Time ``len(actions)`` steps of ``env`` through the public API, resetting at episode ends."""
    env.reset(seed=seed)
    step, reset = env.step, env.reset
    start = time.perf_counter()
    for action in actions:
        _, _, terminated, truncated, _ = step(action)
        if terminated or truncated:
            reset()
    return len(actions) / (time.perf_counter() - start)


def main() -> None:
    args = parse_options(__doc__, OPTIONS)

    rng = np.random.default_rng(args.seed)
    ours, farama = gym.make(OURS), gym.make(FARAMA)
    ours_actions = rng.integers(0, ours.action_space.n, args.steps)
    farama_actions = rng.integers(0, farama.action_space.n, args.steps)
    best_ours = best_farama = 0.0
    for repeat in range(args.repeats):
        o = steps_per_second(ours, ours_actions, args.seed + repeat)
        f = steps_per_second(farama, farama_actions, args.seed + repeat)
        best_ours, best_farama = max(best_ours, o), max(best_farama, f)
        print(f"repeat {repeat}: {OURS} {o:,.0f} steps/s, {FARAMA} {f:,.0f} steps/s")

    for env_id in minigrid_like.ENV_IDS:
        if env_id == OURS:
            continue
        env = gym.make(env_id)
        actions = rng.integers(0, env.action_space.n, args.steps)
        print(f"variant {env_id}: {steps_per_second(env, actions, args.seed):,.0f} steps/s")

    print(
        f"best of {args.repeats} x {args.steps} steps: ours {best_ours:,.0f}/s, farama {best_farama:,.0f}/s"
    )
    print(
        json.dumps(
            {
                "ours_steps_per_s": round(best_ours, 1),
                "farama_steps_per_s": round(best_farama, 1),
                "ratio": round(best_ours / best_farama, 2),
            }
        )
    )


if __name__ == "__main__":
    main()
