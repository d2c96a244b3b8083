"""Kitchen speed: metadata steps per second, 128x128 frames per second, tabulation time; against AI2-THOR.

What is measured:

* ``metadata_steps_per_s``: ``env.step`` of ``FactoredSkills/KitchenPanToStove-v0`` (the env class itself, no
  wrappers, the task object in place: only the pan moves, reward and success from the task) with
  uniformly random actions from ``numpy.random.default_rng(seed)``, no images. Each step returns the
  fixed-shape slot observation *and* the AI2-THOR-like metadata dict in ``info``. Episodes restart
  (random start, ``reset(seed=...)`` once, then plain ``reset()``) when the pan reaches a burner or after
  500 steps, as in the experiment. The cache keyed by the discrete state is on (the default); the
  script also reports the same loop with ``cache=False`` (every step recomputes visibility by ray
  casts). The first pass over a layout fills the cache, so the figure is for ``--steps`` steps in one
  process.
* ``frame_fps_128``: ``env.render_agent_view(128)`` of the same env with PyBullet's TinyRenderer on this
  CPU, over the states of a random walk (the walk's transitions are not timed).
* ``tabulate_largest_s``: :func:`kitchen_sim.tabulation.tabulate_kitchen` of the largest task on one
  layout (``--tabulate``, default ``AppleInFridge`` on ``test/9``, the most states of any task and stored
  layout: ``benchmarks/kitchen_tasks.py`` lists them all), best of two. Target: <= 3 s.
* ``thor_paper_actions_per_s``: 22, the best figure the AI2-THOR paper gives (Kolve et al. 2017: 13-22
  actions per second); ``ratio_vs_thor`` = metadata_steps_per_s / 22. Targets: >= 5,000 steps/s
  (>= 200x) and >= 100 fps.
* ``world_build_ms``: mean time to build and close a ``KitchenWorld`` (connect, bodies, settling).

Run: ``python benchmarks/kitchen_step.py [--layout test/0] [--steps 100000] [--frames 500]
[--tabulate AppleInFridge:test/9]``.
The last line is JSON.
"""

from __future__ import annotations

import json
import time

import numpy as np
from bench_options import parse_options

from kitchen_sim.env import PanToStoveEnv
from kitchen_sim.tabulation import tabulate_kitchen
from kitchen_sim.world import KitchenWorld
from scenes.kitchen_dataset import load_kitchen_layout

OPTIONS = {
    "layout": ("test/0", "the stored layout stepped and rendered"),
    "steps": (100_000, "random steps with the metadata cache"),
    "uncached_steps": (10_000, "random steps without it"),
    "frames": (500, "agent-view frames rendered"),
    "seed": (0, "seed of the random actions"),
    "tabulate": ("AppleInFridge:test/9", "TASK:LAYOUT to tabulate"),
}
"""The command line: ``--name`` per entry, ``(default, help)`` (:mod:`bench_options`)."""

THOR_PAPER_ACTIONS_PER_S = 22
EPISODE_CAP = 500


def step_rate(layout, steps: int, seed: int, cache: bool) -> tuple[float, int]:
    """Random-action env steps per second, and the number of episodes that reached the goal."""
    env = PanToStoveEnv(layout=layout, cache=cache)
    rng = np.random.default_rng(seed)
    actions = rng.integers(env.action_space.n, size=steps)
    env.reset(seed=seed)
    goals = 0
    length = 0
    start = time.perf_counter()
    for action in actions:
        _, _, terminated, _, _ = env.step(int(action))
        length += 1
        if terminated or length == EPISODE_CAP:
            goals += bool(terminated)
            env.reset()
            length = 0
    elapsed = time.perf_counter() - start
    env.close()
    return steps / elapsed, goals


def frame_rate(layout, frames: int, seed: int, size: int = 128, topdown: bool = False) -> float:
    env = PanToStoveEnv(layout=layout)
    rng = np.random.default_rng(seed)
    env.reset(seed=seed)
    env.render_agent_view(size)  # warm-up
    elapsed = 0.0
    for _ in range(frames):
        _, _, terminated, _, _ = env.step(int(rng.integers(env.action_space.n)))
        if terminated:
            env.reset()
        start = time.perf_counter()
        if topdown:
            env.render_topdown(size)
        else:
            env.render_agent_view(size)
        elapsed += time.perf_counter() - start
    env.close()
    return frames / elapsed


def tabulation_seconds(task: str, ref: str, repeats: int = 2) -> tuple[float, int]:
    """Best wall time of tabulating ``task`` on stored layout ``ref``, and its number of states."""
    layout = load_kitchen_layout(ref)
    runs = [tabulate_kitchen(layout, name=ref, task=task) for _ in range(repeats)]
    return min(run.seconds for run in runs), len(runs[0].states)


def build_ms(layout, repeats: int = 50) -> float:
    KitchenWorld(layout).close()
    start = time.perf_counter()
    for _ in range(repeats):
        KitchenWorld(layout).close()
    return (time.perf_counter() - start) / repeats * 1e3


def main() -> None:
    args = parse_options(__doc__, OPTIONS)
    layout = load_kitchen_layout(args.layout)

    cached, goals = step_rate(layout, args.steps, args.seed, cache=True)
    print(
        f"metadata steps/s (cache on):  {cached:10.0f}   "
        f"({args.steps} random steps, {goals} episodes reached the goal)"
    )
    uncached, _ = step_rate(layout, args.uncached_steps, args.seed, cache=False)
    print(f"metadata steps/s (cache off): {uncached:10.0f}   ({args.uncached_steps} random steps)")
    fps = frame_rate(layout, args.frames, args.seed)
    print(f"agent-view frames/s 128x128:  {fps:10.1f}   (TinyRenderer, {args.frames} frames)")
    top_fps = frame_rate(layout, max(50, args.frames // 5), args.seed, size=256, topdown=True)
    print(f"top-down frames/s 256x256:    {top_fps:10.1f}")
    build = build_ms(layout)
    print(f"world build + close:          {build:10.1f} ms")
    task, ref = args.tabulate.split(":")
    tabulate_s, states = tabulation_seconds(task, ref)
    print(f"tabulate {task} on {ref}: {tabulate_s:6.2f} s   ({states} states; target <= 3 s)")
    print(f"ratio vs AI2-THOR paper (22 actions/s): {cached / THOR_PAPER_ACTIONS_PER_S:.0f}x")
    print(
        json.dumps(
            {
                "metadata_steps_per_s": round(cached, 1),
                "frame_fps_128": round(fps, 1),
                "thor_paper_actions_per_s": THOR_PAPER_ACTIONS_PER_S,
                "ratio_vs_thor": round(cached / THOR_PAPER_ACTIONS_PER_S, 1),
                "metadata_steps_per_s_uncached": round(uncached, 1),
                "topdown_fps_256": round(top_fps, 1),
                "world_build_ms": round(build, 2),
                "tabulate_largest_s": round(tabulate_s, 3),
                "tabulate_largest": f"{task} on {ref} ({states} states)",
                "layout": args.layout,
            }
        )
    )


if __name__ == "__main__":
    main()
