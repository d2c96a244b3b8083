"""The grid suite's gymnasium ids: make each, step it with random actions, render an RGB frame.

``import minigrid_like`` registers every id of ``minigrid_like.ENV_IDS``; any keyword of the env can be
overridden in ``gymnasium.make`` (``view_size``, ``n_redundant``, ``n_noise``, ``max_steps``, ``layout``,
``resample``, ``tile_size``, ...). ``env.unwrapped.variable_names`` names every observation column and
``variable_groups`` gives each its group, which is what the factoring core works on.

    python examples/grid_envs.py                  # every id, 200 random steps each
    python examples/grid_envs.py --steps 20 --out frames/   # also save one PNG per id
"""

from __future__ import annotations

import argparse
from collections import Counter
from collections.abc import Sequence
from pathlib import Path

import cv2
import gymnasium as gym
import numpy as np

import minigrid_like


def try_env(env_id: str, steps: int, seed: int) -> tuple[dict[str, object], np.ndarray]:
    """Random steps in one env; a summary of what it returned and its last frame."""
    env = gym.make(env_id, render_mode="rgb_array")
    try:
        observation, reset_info = env.reset(seed=seed)
        env.action_space.seed(seed)
        total, episodes = 0.0, 0
        for _ in range(steps):
            observation, reward, terminated, truncated, _ = env.step(env.action_space.sample())
            total += float(reward)
            if terminated or truncated:
                episodes += 1
                observation, _ = env.reset()
        frame = env.render()
        groups = Counter(env.unwrapped.variable_groups.values())
        summary = {
            "observation": f"{observation.shape} {observation.dtype}",
            "variables": len(env.unwrapped.variable_names),
            "groups": dict(groups),
            "reward": total,
            "episodes ended": episodes,
            "frame": frame.shape,
            "reset info": sorted(reset_info),
        }
        return summary, frame
    finally:
        env.close()


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    parser.add_argument("--steps", type=int, default=200, help="random actions per env")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", type=Path, help="folder for one PNG frame per id")
    args = parser.parse_args(argv)
    for env_id, kwargs in minigrid_like.ENV_IDS.items():
        summary, frame = try_env(env_id, args.steps, args.seed)
        print(f"{env_id}  (registered with {kwargs or 'no kwargs'})")
        print("   " + ", ".join(f"{k}: {v}" for k, v in summary.items()))
        if args.out is not None:
            args.out.mkdir(parents=True, exist_ok=True)
            path = args.out / f"{env_id.split('/')[-1]}.png"
            cv2.imwrite(str(path), cv2.cvtColor(frame, cv2.COLOR_RGB2BGR))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
