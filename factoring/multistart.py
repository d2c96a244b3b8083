"""Learning from several start states of one domain, as one learning run.

A kitchen training domain is explored from several random start poses (one SMDP Q-learning run each);
the factoring sees one log. :class:`MultiStartLearner` is a learner of the :data:`factoring.learning.
Learner` shape that does this for any domain offering ``random_starts(rng, count)``: runs from each start
with the same Generator in turn, logs concatenated, curves averaged, stop counts summed and recorded.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np

from factoring.domain import Domain
from factoring.learning import Learner
from factoring.options import ExecutableOption
from factoring.smdp import LearningResult, SMDPConfig, smdp_q_learning
from factoring.trajectories import join_trajectories

__all__ = ["MultiStartLearner", "StartsDomain"]


class StartsDomain(Domain, Protocol):
    """A domain whose episodes may begin in chosen start states."""

    def random_starts(self, rng: np.random.Generator, count: int) -> Sequence[Domain]: ...


@dataclass
class MultiStartLearner:
    """Learn from ``starts`` random start states of a domain; keep each call's stop counts."""

    starts: int
    learner: Learner = smdp_q_learning
    stop_counts: list[tuple[list[str], np.ndarray]] = field(default_factory=list)
    """Per call: the option names and ``(options, stop reasons)`` counts summed over the starts."""

    def __call__(
        self,
        domain: StartsDomain,
        options: Sequence[ExecutableOption],
        rng: np.random.Generator,
        config: SMDPConfig,
    ) -> LearningResult:
        views = domain.random_starts(rng, self.starts)
        runs = [self.learner(view, options, rng, config) for view in views]
        stops = np.sum([run.stop_counts for run in runs], axis=0)
        self.stop_counts.append(([o.name for o in options], stops))
        return LearningResult(
            episode_rewards=np.mean([run.episode_rewards for run in runs], axis=0),
            episode_lengths=np.sum([run.episode_lengths for run in runs], axis=0),
            trajectories=join_trajectories([run.trajectories for run in runs]),
            stop_counts=stops,
            q_values={},
        )
