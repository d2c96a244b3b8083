"""DOORMAX in the test domains of `grid redundant` and `grid noisy` (§4.5), both ways.

DOORMAX learns every test domain from scratch through the grid OO-MDP of :mod:`minigrid_like.oomdp`
(Table 4.1: Agent, Key, Door, Wall, plus Goal; touchingN/E/S/W and direction), written by hand. Whether
that description holds the ``N`` added variables is a choice of whoever writes it, so both are run, in
both experiments:

``doormax`` (the added variables left out)
    The description of Table 4.1 alone: redundant wall distances are functions of positions it already
    holds, and a hand-made description that knows some sensors to be noise leaves them out. DOORMAX then
    sees the same OO-MDP for every ``N`` (the env's added variables reach no object), so its run is made
    once per seed and test domain, at ``N = 0``, and reported under every ``N`` (a test checks that this
    is exact).
``doormax_added_in`` (the added variables described)
    Noisy variables as Sensor objects, redundant ones as WallDistance objects: an OO-MDP of the whole
    observation. Run at every ``N > 0``; at ``N = 0`` it is the run above. Always in `grid noisy`; in
    `grid redundant` with ``--doormax-include-redundant true`` (:func:`doormax_variants`). With noise no state repeats, so
    DOORMAX never knows a transition there and explores at random (the failure §4.5 describes).

DOORMAX plans with its own discount (``--doormax-gamma``) and learns rewards too.

In a noisy domain whose noise DOORMAX describes, every episode lasts the whole episode cap and every step
replans, so ``--doormax-noisy-steps`` may cap the steps it runs per such test domain; the rest of its curve
is then filled with the mean return of the last :data:`DOORMAX_FILL_WINDOW` episodes run, ``summary.json``
records how many were measured, and every table says so beside the number (:func:`imputed_note`).
"""

from __future__ import annotations

from collections.abc import Sequence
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

__all__ = [
    "DOORMAX_FILL_WINDOW",
    "DOORMAX_VARIANTS",
    "DoormaxCurve",
    "doormax_curve",
    "doormax_unit",
    "doormax_units",
    "doormax_variants",
    "imputed_note",
    "unit_of",
]

DOORMAX_FILL_WINDOW = 10

DOORMAX_VARIANTS: dict[str, bool] = {"doormax": False, "doormax_added_in": True}
"""Curve name -> whether its OO-MDP describes the added variables (module docstring)."""


def doormax_variants(kind: Kind, args: Any) -> tuple[str, ...]:
    """The DOORMAX curves a run makes: both in `grid noisy`; in `grid redundant` the described one only
    with ``--doormax-include-redundant`` (its WallDistance objects make every step slower: at N = 32 a
    run takes about 10 times as long as without them)."""
    if kind == "noisy" or args.doormax_include_redundant:
        return tuple(DOORMAX_VARIANTS)
    return ("doormax",)


@dataclass
class DoormaxCurve:
    """DOORMAX in one test domain: the (filled) curve and what was measured."""

    curve: np.ndarray
    measured: int
    steps: int
    unlearnable: list[str]


def doormax_curve(
    kind: Kind,
    layout: GridLayout,
    n: int,
    args: Any,
    rng: np.random.Generator,
    wall_seed: int,
    added_in: bool = True,
) -> DoormaxCurve:
    """Run DOORMAX in one test domain with ``n`` added variables, its OO-MDP describing them when
    ``added_in`` (see "both ways" and the budget in the module docstring)."""
    env_kwargs: dict[str, object] = {
        "layout": layout,
        "view_size": args.view_size,
        "max_steps": args.max_steps,
    }
    if kind == "noisy":
        env_kwargs["n_noise"] = n
    else:
        env_kwargs.update(n_redundant=n, redundant_seed=wall_seed)
    domain = GridOODomain(include_redundant=added_in, include_noise=added_in, **env_kwargs)
    env_seed = int(rng.integers(2**31))
    agent = DoormaxAgent(domain.description, rng=rng, gamma=args.doormax_gamma, k=args.doormax_k)
    capped = kind == "noisy" and n and added_in
    result = run_agent(
        domain,
        agent,
        seed=env_seed,
        max_episodes=args.episodes,
        max_steps=(args.doormax_noisy_steps or None) if capped else None,
    )
    returns = np.asarray(result.episode_returns, dtype=np.float64)
    if returns.size == 0:  # cannot happen: the budget is at least one episode cap (checked in the args)
        raise RuntimeError("DOORMAX finished no episode within its step budget")
    curve = np.empty(args.episodes, dtype=np.float64)
    curve[: returns.size] = returns
    curve[returns.size :] = returns[-DOORMAX_FILL_WINDOW:].mean()
    unlearnable = sorted("/".join(key) for key in agent.learner.unlearnable)
    return DoormaxCurve(curve, int(returns.size), int(result.steps), unlearnable)


def unit_of(variant: str, n: int) -> str:
    """The unit (its ``method`` field) whose run is ``variant``'s at ``n``: ``n0`` (the OO-MDP without
    added variables, which serves ``doormax`` at every N and ``doormax_added_in`` at N = 0) or ``in<N>``."""
    return f"in{n}" if DOORMAX_VARIANTS[variant] and n else "n0"


def doormax_units(ns: Sequence[int], variants: Sequence[str]) -> list[str]:
    """The DOORMAX units of one seed for the numbers ``ns`` of added variables and the ``variants``."""
    return list(dict.fromkeys(unit_of(variant, n) for variant in variants for n in ns))


def doormax_unit(kind: Kind, args: Any, seed: int, unit: str) -> list[DoormaxCurve]:
    """DOORMAX in each of the seed's test domains for one unit of :func:`doormax_units`."""
    added_in = unit.startswith("in")
    n = int(unit[2:] if added_in else unit[1:])
    _, _, _, test_layouts = seed_layouts(args, seed)
    rng_for = rng_factory(EXPERIMENT_CODE, seed)
    return [
        doormax_curve(
            kind, layout, n, args, rng_for(("test", j, 1)), redundant_seed(seed, "test", j), added_in
        )
        for j, layout in enumerate(test_layouts)
    ]


def imputed_note(measured: np.ndarray, episodes: int) -> str | None:
    """What a table says beside a DOORMAX number whose curves were partly filled (None: all run):
    ``measured`` holds the episodes run per (seed, test domain)."""
    if int(measured.min()) >= episodes:
        return None
    low, high = int(measured.min()), int(measured.max())
    run = f"{low}" if low == high else f"{low}-{high}"
    return (
        f"imputed: {run} of {episodes} episodes run per test domain, the rest filled with the mean of the "
        f"last {DOORMAX_FILL_WINDOW} run"
    )
