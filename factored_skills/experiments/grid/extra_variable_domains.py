"""The domains of `grid redundant` and `grid noisy` (§4.5), and the learner that runs in them.

A domain is a grid layout observed with the local view plus ``N`` added variables: *redundant* ones
(``wallDist1..N``, Manhattan distances from the agent to ``N`` wall cells drawn once per domain — every
domain draws its own cells, so the same name means a different wall in each) or *noisy* ones
(``noise1..N``, Normal(10, 10) to 2 dp, redrawn at every step). SMDP Q-learning's Q-table is keyed by the
full observed state, noise included; noisy domains run on
:func:`factoring.smdp_observed.smdp_q_learning_observed`, the fast learner that gives the reference
learner's results exactly.
"""

from __future__ import annotations

from typing import Any, Literal

import numpy as np

from factored_skills.experiments.grid.layouts import seed_layouts
from factoring.abstraction import AbstractedDomain
from factoring.smdp import LearningResult, SMDPConfig, smdp_q_learning
from factoring.smdp_observed import smdp_q_learning_observed
from minigrid_like.domain import GridDomain
from scenes.grid_layout import GridLayout

__all__ = [
    "EXPERIMENT_CODE",
    "Kind",
    "NoisyGridDomain",
    "build_domain",
    "redundant_seed",
    "seed_layouts",
    "smdp_learner",
]

Kind = Literal["redundant", "noisy"]
EXPERIMENT_CODE = 45  # dissertation section 4.5; shared by both, so N = 0 is the same run in each


class _FromDomain:
    """A member of the wrapped ``domain``, read through the wrapper (attribute, property or method)."""

    def __set_name__(self, owner: type, name: str) -> None:
        self.name = name

    def __get__(self, wrapper: Any, owner: type | None = None) -> Any:
        return self if wrapper is None else getattr(wrapper.domain, self.name)


class NoisyGridDomain:
    """A noisy :class:`GridDomain` as a :class:`factoring.smdp_observed.NoisyDomain`.

    The wrapper is the grid domain plus :meth:`noise_block`: ``rows`` draws of the noisy variables in
    one call, the same values as ``rows`` successive :meth:`GridDomain.observe` calls (a block of normals
    from a numpy Generator is the same stream as its draws one row at a time; clipping and rounding are
    element-wise), and an :meth:`observation_table` of None, which sends the run to the observation-keyed
    learner. Every other member of the protocol is the wrapped domain's own, delegated by a
    :class:`_FromDomain` descriptor rather than written out as a forwarding property each; descriptors
    rather than ``__getattr__`` so that the members stand on the class, where runtime protocol checks
    look for them (``isinstance`` reads the class statically from Python 3.12).
    """

    variable_names = _FromDomain()
    variable_groups = _FromDomain()
    n_actions = _FromDomain()
    deterministic_names = _FromDomain()
    deterministic_table = _FromDomain()
    colours = _FromDomain()
    transition_table = _FromDomain()
    observe = _FromDomain()
    options = _FromDomain()
    optimal_options = _FromDomain()

    def __init__(self, domain: GridDomain):
        if not domain.noise.n:
            raise ValueError("NoisyGridDomain needs a GridDomain with noisy variables")
        self.domain = domain

    def observation_table(self) -> None:
        return None

    def noise_block(self, rng: np.random.Generator, rows: int) -> np.ndarray:
        noise = self.domain.noise
        draws = rng.normal(noise.mean, noise.std, (rows, noise.n))
        np.clip(draws, noise.low, noise.high, out=draws)  # in place: the same values, no temporaries
        return np.round(draws, noise.decimals, out=draws)


def redundant_seed(seed: int, split: str, index: int) -> int:
    """Seed of the wall cells of one domain's redundant variables (the same for every N)."""
    code = {"train": 1, "test": 2}[split]
    return int(np.random.SeedSequence([EXPERIMENT_CODE, seed, code, index, 17]).generate_state(1)[0])


def build_domain(
    kind: Kind, layout: GridLayout, n: int, view_size: int, policy_scope: str, wall_seed: int
) -> GridDomain | NoisyGridDomain:
    """One domain with ``n`` added variables of ``kind`` (plain local view for ``n = 0``)."""
    if kind == "redundant":
        rng = np.random.default_rng(wall_seed)
        return GridDomain(
            layout, view_size=view_size, n_redundant=n, redundant_rng=rng, policy_scope=policy_scope
        )
    if kind == "noisy":
        domain = GridDomain(layout, view_size=view_size, n_noise=n, policy_scope=policy_scope)
        return NoisyGridDomain(domain) if n else domain
    raise ValueError(f"unknown kind {kind!r}")


def smdp_learner(domain, options, rng: np.random.Generator, config: SMDPConfig) -> LearningResult:
    """The learner of both experiments: the fast latent-state learner where observations are
    deterministic, the fast observation-keyed one where they carry noise.

    The noise of a run is drawn from a child of the run's generator (``rng.spawn``, which leaves the
    generator's own stream, and so the action-selection uniforms, untouched): every method learning in
    one test domain sees the same action and noise random numbers. An
    :class:`~factoring.abstraction.AbstractedDomain` keys the Q-table by its ``key_variables``.
    """
    key = domain.key_variables if isinstance(domain, AbstractedDomain) else None
    if domain.observation_table() is not None:
        return smdp_q_learning(domain, options, rng, config, key_variables=key)
    (observation_rng,) = rng.spawn(1)
    return smdp_q_learning_observed(
        domain, options, rng, config, observation_rng=observation_rng, key_variables=key
    )
