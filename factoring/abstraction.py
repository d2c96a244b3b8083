"""The state abstraction a factoring implies, and a domain observed through it (§4.5).

A learned factoring says which variables matter to each option: φ(o). The top-level learner of the
dissertation keys its Q-table by the *full* observation, so in a domain that fills with noisy variables
(redrawn at every step) it meets a new state at almost every step, whatever the options' φ say. The
abstraction the factoring implies keeps only what some part of the agent is known to need:

- the agent's own variables (its ``agent`` group: position and direction), which the top-level policy
  needs to act with primitives at all, and
- the union of the learned φ over the options,

and drops every variable in no φ. :func:`implied_variables` names those variables; :class:`AbstractedDomain`
is a domain whose top-level learner keys its Q-table by them (``key_variables``, which the learners of
:mod:`factoring.smdp` and :mod:`factoring.smdp_observed` accept): the same latent dynamics, the options
still reading the whole deterministic observation (they are given; the abstraction is the top level's),
and noisy variables in no φ removed from the observation altogether.

Noise that some φ keeps stays noise: a :class:`~factoring.smdp_observed.NoisyDomain` is abstracted to one
whose noise block holds the kept noisy columns of the wrapped domain's block (the same random stream, so
common random numbers survive); if no noisy column is kept, the abstraction is deterministic and has an
observation table.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence

import numpy as np

from factoring.domain import Domain, TransitionTable
from factoring.options import Option

__all__ = ["AGENT_GROUP", "AbstractedDomain", "implied_variables"]

AGENT_GROUP = "agent"
"""The variable group of the agent's own state, kept by every abstraction."""


def implied_variables(
    variable_names: Sequence[str],
    variable_groups: Mapping[str, str],
    factored_sets: Mapping[str, Iterable[str]],
    agent_group: str = AGENT_GROUP,
) -> tuple[str, ...]:
    """The agent's variables and every variable of some φ, in the domain's order (module docstring).

    Variables of a φ that the domain does not have (an option of a colour absent here) are not kept.
    """
    in_phi = {name for phi in factored_sets.values() for name in phi}
    return tuple(n for n in variable_names if n in in_phi or variable_groups.get(n) == agent_group)


class AbstractedDomain:
    """``domain`` for a top-level learner over the variables ``kept`` (module docstring).

    The transition table, actions and options are the wrapped domain's. The observation is the wrapped
    domain's deterministic variables followed by its *kept* noisy variables (noise block restricted to
    those columns); :attr:`key_variables` are the kept variables, in the domain's order.
    """

    def __init__(self, domain: Domain, kept: Iterable[str]):
        names = tuple(domain.variable_names)
        wanted = set(kept)
        unknown = sorted(wanted - set(names))
        if unknown:
            raise ValueError(f"the abstraction keeps variables the domain does not have: {unknown}")
        self.domain = domain
        self.key_variables = tuple(n for n in names if n in wanted)
        table = domain.observation_table()
        if table is not None:
            self._names = names
            self._deterministic_names = names
            self._deterministic_table = np.asarray(table)
            self._noise_columns = np.zeros(0, dtype=np.int64)
            return
        det_names = tuple(getattr(domain, "deterministic_names", ()))
        if names[: len(det_names)] != det_names or not hasattr(domain, "noise_block"):
            raise ValueError("a domain without an observation table must be a NoisyDomain to be abstracted")
        n_det = len(det_names)
        self._noise_columns = np.array(
            [i - n_det for i in range(n_det, len(names)) if names[i] in wanted], dtype=np.int64
        )
        self._names = det_names + tuple(names[n_det + i] for i in self._noise_columns)
        self._deterministic_names = det_names
        self._deterministic_table = np.asarray(domain.deterministic_table)  # type: ignore[attr-defined]

    @property
    def variable_names(self) -> tuple[str, ...]:
        return self._names

    @property
    def variable_groups(self) -> Mapping[str, str]:
        groups = self.domain.variable_groups
        return {n: groups[n] for n in self._names if n in groups}

    @property
    def n_actions(self) -> int:
        return self.domain.n_actions

    @property
    def deterministic_names(self) -> tuple[str, ...]:
        """The variables that are a function of the latent state (the leading columns)."""
        return self._deterministic_names

    @property
    def deterministic_table(self) -> np.ndarray:
        """``obs[latent, deterministic variable]``."""
        return self._deterministic_table

    def transition_table(self) -> TransitionTable:
        return self.domain.transition_table()

    def observation_table(self) -> np.ndarray | None:
        """The deterministic table once no noisy column is kept; None while one is."""
        return self._deterministic_table if self._noise_columns.size == 0 else None

    def observe(self, state: int, rng: np.random.Generator) -> np.ndarray:
        """The deterministic part and the kept noisy columns of the wrapped domain's observation."""
        observed = np.asarray(self.domain.observe(state, rng))
        n_det = len(self._deterministic_names)
        if observed.shape[0] == n_det:
            return observed
        return np.concatenate([observed[:n_det], observed[n_det + self._noise_columns]])

    def noise_block(self, rng: np.random.Generator, rows: int) -> np.ndarray:
        """The kept noisy columns of the wrapped domain's noise block (the same stream)."""
        return np.asarray(self.domain.noise_block(rng, rows))[:, self._noise_columns]  # type: ignore[attr-defined]

    def options(self) -> Sequence[Option]:
        return self.domain.options()

    def optimal_options(self) -> Sequence[Option]:
        return self.domain.optimal_options()
