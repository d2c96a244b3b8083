"""DOORMAX in the test domains of `grid redundant` and `grid noisy` (§4.5).

DOORMAX learns every test domain from scratch through the grid OO-MDP of :mod:`minigrid_like.oomdp`
(Table 4.1: Agent, Key, Door, Wall, plus Goal; touchingN/E/S/W and direction). Noisy variables are Sensor
objects of that description (their values are unlearnable, and since no noisy state ever repeats, DOORMAX
never knows a transition and explores at random). Redundant variables are left out of the hand-made
description, as the dissertation's remark on DOORMAX implies (objects must be added by hand): DOORMAX then
sees the same OO-MDP for every ``N``, so its run is made once per seed and test domain and reported under
every ``N`` (``--doormax-include-redundant true`` adds them as WallDistance objects and runs every ``N``).
DOORMAX plans with its own discount (``--doormax-gamma``) and learns rewards too.

In a noisy domain almost every DOORMAX episode lasts the whole episode cap, so ``--doormax-noisy-steps``
caps the steps it runs per *noisy* test domain; the rest of its curve is filled with the mean return of the
last :data:`DOORMAX_FILL_WINDOW` episodes run, and ``summary.json`` records how many were measured.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from factored_skills.experiments.grid.extra_variable_domains import (
    EXPERIMENT_CODE,
    Kind,
    redundant_seed,
    seed_layouts,
)
from factored_skills.experiments.plumbing import rng_factory
from factoring.doormax import DoormaxAgent, run_agent
from minigrid_like.oomdp import GridOODomain
from scenes.grid_layout import GridLayout

__all__ = ["DOORMAX_FILL_WINDOW", "DoormaxCurve", "doormax_curve", "doormax_n", "doormax_unit"]

DOORMAX_FILL_WINDOW = 10


@dataclass
class DoormaxCurve:
    """DOORMAX in one test domain: the (filled) curve and what was measured."""

    curve: np.ndarray
    measured: int
    steps: int
    unlearnable: list[str]


def doormax_curve(
    kind: Kind, layout: GridLayout, n: int, args: Any, rng: np.random.Generator, wall_seed: int
) -> DoormaxCurve:
    """Run DOORMAX in one test domain (see "DOORMAX's budget" in the module docstring)."""
    env_kwargs: dict[str, object] = {
        "layout": layout,
        "view_size": args.view_size,
        "max_steps": args.max_steps,
    }
    if kind == "noisy":
        env_kwargs["n_noise"] = n
    else:
        env_kwargs.update(n_redundant=n, redundant_seed=wall_seed)
    domain = GridOODomain(include_redundant=args.doormax_include_redundant, **env_kwargs)
    env_seed = int(rng.integers(2**31))
    agent = DoormaxAgent(domain.description, rng=rng, gamma=args.doormax_gamma, k=args.doormax_k)
    result = run_agent(
        domain,
        agent,
        seed=env_seed,
        max_episodes=args.episodes,
        max_steps=(args.doormax_noisy_steps or None) if kind == "noisy" and n else None,
    )
    returns = np.asarray(result.episode_returns, dtype=np.float64)
    if returns.size == 0:  # cannot happen: the budget is at least one episode cap (checked in the args)
        raise RuntimeError("DOORMAX finished no episode within its step budget")
    curve = np.empty(args.episodes, dtype=np.float64)
    curve[: returns.size] = returns
    curve[returns.size :] = returns[-DOORMAX_FILL_WINDOW:].mean()
    unlearnable = sorted("/".join(key) for key in agent.learner.unlearnable)
    return DoormaxCurve(curve, int(returns.size), int(result.steps), unlearnable)


def doormax_n(kind: Kind, args: Any, n: int) -> int:
    """The N DOORMAX's OO-MDP sees: redundant variables are invisible to it unless described, so one
    DOORMAX run (N = 0) serves every N of the redundant experiment."""
    return n if (kind == "noisy" or args.doormax_include_redundant) else 0


def doormax_unit(kind: Kind, args: Any, seed: int, n: int) -> list[DoormaxCurve]:
    """DOORMAX in each of the seed's test domains, its OO-MDP describing ``n`` added variables."""
    _, _, _, test_layouts = seed_layouts(args, seed)
    rng_for = rng_factory(EXPERIMENT_CODE, seed)
    return [
        doormax_curve(kind, layout, n, args, rng_for(("test", j, 1)), redundant_seed(seed, "test", j))
        for j, layout in enumerate(test_layouts)
    ]
