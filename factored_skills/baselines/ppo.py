"""PPO (Stable-Baselines3) on the suites' fixed-shape observations: pretrained on the training layouts,
then fine-tuned on a held-out layout, or trained on it from scratch.

The agent reads the kitchen's ``slots`` observation (:mod:`kitchen_sim.slots`: the same 411 columns in
every kitchen) or the grid's global state with a 5x5 egocentric view (:class:`minigrid_like.key_door_env.
KeyDoorEnv`, ``view_size=5``: without the view nothing in the observation says where a layout's keys and
doors are). Every column is scaled to [0, 1] by the observation space's bounds (:class:`Scaled`), so
the network's inputs share one range.

Determinism: one seed fixes every number. PPO is made with ``seed=`` (Python, NumPy and torch generators
and the environments' resets), torch runs on one CPU thread (``torch.set_num_threads(1)``), and the
environments are stepped in-process (``DummyVecEnv``). Stable-Baselines3 seeds the process-wide
generators itself; nothing else here draws from them.

Protocols, each one learning run of a method in one held-out layout (:func:`ppo_runs`):

- ``ppo-scratch``: a new PPO agent learns in the held-out layout for the step budget.
- ``ppo-pretrained``: PPO learns in the seed's training layouts (``n_envs`` environments, the layouts
  in turn; random starts in the kitchen), then acts greedily (``deterministic=True``) in the held-out layout: one
  episode from its start, no learning there (zero-shot transfer).
- ``ppo-finetuned``: a new PPO agent in the held-out layout whose networks start from the pretrained
  agent's weights (the optimiser starts afresh), learning for the same step budget as from scratch.

Torch and Stable-Baselines3 are imported inside the functions, so importing this module (the command's
``--help``) costs nothing; :func:`require_deep` names the extra when they are missing.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import gymnasium as gym
import numpy as np

__all__ = [
    "DEEP_EXTRA",
    "EpisodeLog",
    "Run",
    "StepClock",
    "PPOSettings",
    "Scaled",
    "greedy_return",
    "ppo_runs",
    "require_deep",
]

DEEP_EXTRA = 'pip install -e ".[deep]"'
"""How to install what this module needs (Stable-Baselines3 and torch)."""


def require_deep() -> None:
    """Import torch and Stable-Baselines3, or raise one ``ValueError`` line saying how to install them."""
    try:
        import stable_baselines3  # noqa: F401
        import torch  # noqa: F401
    except ImportError as exc:
        raise ValueError(
            f"the PPO baseline needs the [deep] extra ({exc.name} is missing): {DEEP_EXTRA}"
        ) from None


@dataclass(frozen=True)
class PPOSettings:
    """PPO's hyperparameters (Stable-Baselines3's names) and the step budgets."""

    pretrain_steps: int
    """environment steps in the training layouts (all of them together) before fine-tuning"""
    steps: int
    """environment steps in the held-out layout, from scratch and fine-tuned alike"""
    n_envs: int = 16
    """copies of the environment stepped together (the training layouts in turn when pretraining)"""
    n_steps: int = 128
    """steps per copy per rollout"""
    batch_size: int = 256
    n_epochs: int = 4
    learning_rate: float = 3e-4
    gamma: float = 0.99
    ent_coef: float = 0.01
    net_arch: tuple[int, ...] = (64, 64)

    def kwargs(self) -> dict[str, Any]:
        return {
            "n_steps": self.n_steps,
            "batch_size": min(self.batch_size, self.n_steps * self.n_envs),  # a whole number of batches
            "n_epochs": self.n_epochs,
            "learning_rate": self.learning_rate,
            "gamma": self.gamma,
            "ent_coef": self.ent_coef,
            "policy_kwargs": {"net_arch": list(self.net_arch)},
        }


class Scaled(gym.ObservationWrapper):
    """Every column mapped to [0, 1] by the (finite) bounds of the observation space, as float32."""

    def __init__(self, env: gym.Env):
        super().__init__(env)
        space = env.observation_space
        low = np.asarray(space.low, dtype=np.float64)
        high = np.asarray(space.high, dtype=np.float64)
        if not (np.all(np.isfinite(low)) and np.all(np.isfinite(high))):
            raise ValueError("Scaled needs an observation space with finite bounds")
        self._low = low
        self._span = np.where(high > low, high - low, 1.0)
        self.observation_space = gym.spaces.Box(0.0, 1.0, shape=space.shape, dtype=np.float32)

    def observation(self, observation):
        return ((np.asarray(observation, dtype=np.float64) - self._low) / self._span).astype(np.float32)


class StepClock:
    """The environment steps taken so far by every copy of a vectorised environment together."""

    def __init__(self) -> None:
        self.steps = 0


class EpisodeLog(gym.Wrapper):
    """Records the undiscounted return, the length and the end (on ``clock``) of every finished episode."""

    def __init__(self, env: gym.Env, clock: StepClock):
        super().__init__(env)
        self.clock = clock
        self.episodes: list[tuple[int, float, int]] = []
        """``(steps of all copies when it ended, return, length)`` per finished episode."""
        self._return, self._length = 0.0, 0

    def reset(self, **kwargs):
        self._return, self._length = 0.0, 0
        return self.env.reset(**kwargs)

    def step(self, action):
        observation, reward, terminated, truncated, info = self.env.step(action)
        self.clock.steps += 1
        self._return += float(reward)
        self._length += 1
        if terminated or truncated:
            self.episodes.append((self.clock.steps, self._return, self._length))
        return observation, reward, terminated, truncated, info


@dataclass
class Run:
    """One learning run: the return and length of every episode finished within the budget, in the order
    they ended, and the environment steps (of all copies together) when each ended."""

    returns: list[float] = field(default_factory=list)
    lengths: list[int] = field(default_factory=list)
    ends: list[int] | None = None
    """None: one environment, episodes back to back (each ends at the sum of the lengths so far)."""

    def end_steps(self) -> np.ndarray:
        return np.cumsum(self.lengths) if self.ends is None else np.asarray(self.ends, dtype=np.int64)


def _model(env, seed: int, settings: PPOSettings):
    import torch
    from stable_baselines3 import PPO

    torch.set_num_threads(1)
    return PPO("MlpPolicy", env, seed=seed, device="cpu", verbose=0, **settings.kwargs())


def _vec(makers: Sequence[Callable[[], gym.Env]]):
    from stable_baselines3.common.vec_env import DummyVecEnv

    return DummyVecEnv(list(makers))


def greedy_return(model, make_env: Callable[[], gym.Env], seed: int, max_steps: int) -> float:
    """The return of one greedy episode (``deterministic=True``) in a fresh ``make_env()``."""
    env = make_env()
    try:
        observation, _ = env.reset(seed=seed)
        total = 0.0
        for _ in range(max_steps):
            action, _ = model.predict(observation, deterministic=True)
            observation, reward, terminated, truncated, _ = env.step(int(action))
            total += float(reward)
            if terminated or truncated:
                break
        return total
    finally:
        env.close()


def _learn_on(make_test: Callable[[], gym.Env], seed: int, settings: PPOSettings, weights=None) -> Run:
    """PPO for ``settings.steps`` steps in one held-out layout (``settings.n_envs`` copies of it), from
    ``weights`` (a state dict) or from scratch."""
    clock = StepClock()
    logs: list[EpisodeLog] = []

    def make() -> gym.Env:
        logs.append(EpisodeLog(make_test(), clock))
        return logs[-1]

    env = _vec([make] * settings.n_envs)
    try:
        model = _model(env, seed, settings)
        if weights is not None:
            model.policy.load_state_dict(weights)
        model.learn(total_timesteps=settings.steps)
    finally:
        env.close()
    # PPO collects whole rollouts, so it may pass the budget: keep the episodes ended within it, in order.
    episodes = sorted(e for log in logs for e in log.episodes if e[0] <= settings.steps)
    return Run([e[1] for e in episodes], [e[2] for e in episodes], [e[0] for e in episodes])


def ppo_runs(
    make_train: Sequence[Callable[[], gym.Env]],
    make_test: Callable[[], gym.Env],
    seed: int,
    settings: PPOSettings,
    max_steps: int,
) -> dict[str, Any]:
    """The three PPO protocols of the module docstring for one seed and one held-out layout.

    ``make_train`` makes one environment per training layout (``settings.n_envs`` copies in all, the
    layouts in turn, at least one per layout); ``make_test`` the held-out layout's (its
    resets start where the factored options start). Returns ``{"ppo-scratch": Run, "ppo-finetuned": Run,
    "ppo-pretrained": greedy return}``.
    """
    scratch = _learn_on(make_test, seed, settings)
    env = _vec([make_train[i % len(make_train)] for i in range(max(settings.n_envs, len(make_train)))])
    try:
        pretrained = _model(env, seed, settings)
        pretrained.learn(total_timesteps=settings.pretrain_steps)
    finally:
        env.close()
    zero_shot = greedy_return(pretrained, make_test, seed, max_steps)
    finetuned = _learn_on(make_test, seed, settings, weights=pretrained.policy.state_dict())
    return {"ppo-scratch": scratch, "ppo-finetuned": finetuned, "ppo-pretrained": zero_shot}
