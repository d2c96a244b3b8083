"""The DOORMAX agent: learn the OO-MDP model, plan optimistically on it, act greedily (Diuk et al. 2008).

Each step the agent acts greedily on the optimistic action values of its current plan (ties broken by
the numpy Generator it was given), hands the observed transition to the learner, and replans only when
the learner reports that its model changed (or the current state is not covered by the plan). Exploration
comes entirely from optimism: unknown transitions are worth ``R_max / (1 - gamma)``, so the greedy policy
walks to them until the model knows enough to plan the task — no epsilon, no schedule.

:func:`run_agent` is the agent loop over an :class:`~factoring.doormax.oomdp.OODomain`.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from dataclasses import dataclass, field

import numpy as np

from factoring.doormax.learner import DoormaxLearner
from factoring.doormax.oomdp import OODomain, OOMDPDescription, OOState
from factoring.doormax.planner import OptimisticPlanner, Plan


class DoormaxAgent:
    """DOORMAX acting in one domain: a :class:`DoormaxLearner` plus an :class:`OptimisticPlanner`.

    ``extra_roots`` are states always included in planning (beside the current state), e.g. every start
    state of a domain, so that the plan, and the greedy policy read from it, covers all of them.
    """

    def __init__(
        self,
        description: OOMDPDescription,
        *,
        rng: np.random.Generator,
        gamma: float = 0.95,
        k: int = 3,
        extra_roots: Iterable[OOState] = (),
        max_states: int = 50_000,
        tie_tolerance: float = 1e-7,
    ):
        if not isinstance(rng, np.random.Generator):
            raise TypeError(f"rng must be a numpy Generator, got {type(rng).__name__}")
        self.description = description
        self.rng = rng
        self.tie_tolerance = tie_tolerance
        self.learner = DoormaxLearner(description, k=k)
        self.planner = OptimisticPlanner(self.learner, gamma=gamma, max_states=max_states)
        self.extra_roots = tuple(extra_roots)
        self._plan: Plan | None = None
        self.n_plans = 0

    def plan_for(self, state: OOState) -> Plan:
        """The current plan, recomputed if the model changed or it does not cover ``state``."""
        if self._plan is None or state not in self._plan:
            self._plan = self.planner.plan((state, *self.extra_roots))
            self.n_plans += 1
        return self._plan

    def greedy_actions(self, state: OOState) -> tuple[int, ...]:
        """The actions the agent considers best in ``state`` (it picks among them at random)."""
        return self.plan_for(state).greedy_actions(state, self.tie_tolerance)

    def act(self, state: OOState) -> int:
        greedy = self.greedy_actions(state)
        return greedy[0] if len(greedy) == 1 else int(self.rng.choice(greedy))

    def observe(
        self, state: OOState, action: int, next_state: OOState, reward: float, terminated: bool
    ) -> bool:
        """Learn from one transition; returns whether the model changed (the plan is then dropped)."""
        changed = self.learner.observe(state, action, next_state, reward, terminated)
        if changed:
            self._plan = None
        return changed


@dataclass
class RunResult:
    """What one run of the agent loop produced: returns and lengths of finished episodes, total steps."""

    episode_returns: list[float] = field(default_factory=list)
    episode_lengths: list[int] = field(default_factory=list)
    steps: int = 0


def run_agent(
    domain: OODomain,
    agent: DoormaxAgent,
    *,
    seed: int,
    max_steps: int | None = None,
    max_episodes: int | None = None,
    max_episode_steps: int | None = None,
    on_step: Callable[[int, DoormaxAgent, bool], bool] | None = None,
) -> RunResult:
    """Run ``agent`` in ``domain`` until ``max_steps`` steps or ``max_episodes`` episodes.

    The first episode starts from ``domain.reset(seed=seed)``, later ones from ``domain.reset()`` so the
    domain's own random stream continues (the whole run is fixed by ``seed`` and the agent's Generator).
    ``on_step(step, agent, model_changed)`` is called after every step; returning True stops the run.
    An episode ends when the domain terminates or truncates it, or after ``max_episode_steps`` steps.
    """
    if max_steps is None and max_episodes is None:
        raise ValueError("run_agent needs max_steps or max_episodes")
    for name, value in (("max_steps", max_steps), ("max_episodes", max_episodes)):
        if value is not None and value < 1:
            raise ValueError(f"{name} must be positive, got {value}")
    result = RunResult()
    state = domain.reset(seed=seed)
    episode_return, episode_length = 0.0, 0
    while True:
        action = agent.act(state)
        next_state, reward, terminated, truncated = domain.step(action)
        changed = agent.observe(state, action, next_state, reward, terminated)
        result.steps += 1
        episode_return += reward
        episode_length += 1
        stop = bool(on_step(result.steps, agent, changed)) if on_step is not None else False
        episode_over = (
            terminated or truncated or (max_episode_steps is not None and episode_length >= max_episode_steps)
        )
        if episode_over:
            result.episode_returns.append(episode_return)
            result.episode_lengths.append(episode_length)
            episode_return, episode_length = 0.0, 0
        if stop or (max_steps is not None and result.steps >= max_steps):
            break
        if max_episodes is not None and len(result.episode_returns) >= max_episodes:
            break
        state = domain.reset() if episode_over else next_state
    return result
