"""Train a tabular Q-learning agent on the kitchen's train split with gymnasium, evaluate it on the test split.

Only the public gymnasium API is used: ``gym.make("FactoredSkills/KitchenPanToStove-v0", split=..., index=...)``,
``reset(seed=...)`` and ``step``, plus the env's documented ``variable_names`` (the name of every
observation column). The agent is plain Q-learning (no options), one table shared by every training
kitchen, episodes taken in turn. Its table is keyed by
the agent's pose and what it holds (the columns ``agent.*`` and ``*.isPickedUp``; ``--state
observation`` keys it by the whole observation, whose state space is far larger).

What it shows: the agent learns the training kitchens (there its policy reaches the goal from many
starts, a random one almost never), but
a held-out kitchen has its counters, pan and stove elsewhere, so what it learned says nothing there: on
the test split it does no better than a random policy. That is the problem factored options address:
``examples/transfer_to_my_kitchen.py``.

    python examples/kitchen_q_learning.py                       # 2 training kitchens, 2 test kitchens
    python examples/kitchen_q_learning.py --episodes 20 --max-steps 60 --train-layouts 1 --test-layouts 1
"""

from __future__ import annotations

import argparse
from collections import defaultdict
from collections.abc import Sequence

import gymnasium as gym
import numpy as np

import kitchen_sim  # noqa: F401  (registers FactoredSkills/KitchenPanToStove-v0)

ENV_ID = "FactoredSkills/KitchenPanToStove-v0"
KEYED_SUFFIXES = (".isPickedUp",)
"""With ``agent.*``, the columns of the default key: the agent's pose and what it holds."""


def state_columns(env: gym.Env, state: str) -> np.ndarray | None:
    """Observation columns the Q-table is keyed by: pose and what is held, or all (``None``)."""
    names = getattr(env.unwrapped, "variable_names", None)
    if state == "observation" or names is None:
        return None
    chosen = [i for i, name in enumerate(names) if name.startswith("agent.") or name.endswith(KEYED_SUFFIXES)]
    return np.array(chosen) if chosen else None


class Keyed(gym.ObservationWrapper):
    """The observation reduced to the Q-table's key (a tuple of the chosen columns)."""

    def __init__(self, env: gym.Env, state: str):
        super().__init__(env)
        self.columns = state_columns(env, state)

    def observation(self, observation: np.ndarray) -> tuple:
        values = np.asarray(observation).ravel()
        return tuple((values if self.columns is None else values[self.columns]).tolist())


def q_learning(
    envs: Sequence[gym.Env],
    episodes: int,
    rng: np.random.Generator,
    alpha: float,
    gamma: float,
    epsilon: float,
) -> tuple[dict[tuple, np.ndarray], list[float]]:
    """Epsilon-greedy Q-learning, one table over every env; env ``e % len(envs)`` runs episode ``e``.

    Returns the Q-values of the actions tried in each state (NaN: never tried) and every episode's return.
    Untried actions start at 0, above any tried one (rewards are -1 per step), which makes the learner
    explore; a policy read from the table must not mistake them for good ones.
    """
    n_actions = int(envs[0].action_space.n)
    q: defaultdict = defaultdict(lambda: np.zeros(n_actions))
    tried: defaultdict = defaultdict(lambda: np.zeros(n_actions, dtype=bool))
    returns = []
    for episode in range(episodes):
        env = envs[episode % len(envs)]
        observation, _ = env.reset(seed=int(rng.integers(2**31)))
        total, done = 0.0, False
        while not done:
            state = observation
            if rng.random() < epsilon:
                action = int(rng.integers(n_actions))
            else:
                action = int(rng.choice(np.flatnonzero(q[state] == q[state].max())))
            observation, reward, terminated, truncated, _ = env.step(action)
            target = reward if terminated else reward + gamma * q[observation].max()
            q[state][action] += alpha * (target - q[state][action])
            tried[state][action] = True
            total += reward
            done = terminated or truncated
        returns.append(total)
    return {state: np.where(tried[state], values, np.nan) for state, values in q.items()}, returns


EVAL_EPSILON = 0.05
"""Random actions while evaluating: a greedy policy can cycle where its key does not tell states apart."""


def rollout(
    env: gym.Env, q: dict[tuple, np.ndarray] | None, seed: int, rng: np.random.Generator
) -> tuple[float, bool, int]:
    """One episode: near-greedy over the tried actions in ``q`` (random in unknown states), or random."""
    observation, _ = env.reset(seed=seed)
    total, steps, done, terminated = 0.0, 0, False, False
    while not done:
        values = None if q is None else q.get(observation)
        if values is None or np.isnan(values).all() or rng.random() < EVAL_EPSILON:
            action = int(rng.integers(env.action_space.n))
        else:
            action = int(rng.choice(np.flatnonzero(values == np.nanmax(values))))
        observation, reward, terminated, truncated, _ = env.step(action)
        total, steps, done = total + reward, steps + 1, terminated or truncated
    return total, bool(terminated), steps


def evaluate(
    envs: dict[str, gym.Env], q: dict[tuple, np.ndarray] | None, starts: int, seed: int
) -> dict[str, float]:
    """Mean return and share of episodes reaching the goal over ``starts`` start poses of every env."""
    rng = np.random.default_rng(seed)
    results = []
    for env in envs.values():
        results += [rollout(env, q, seed + k, rng) for k in range(starts)]
    return {
        "return": float(np.mean([r[0] for r in results])),
        "goal": float(np.mean([r[1] for r in results])),
    }


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    parser.add_argument("--train-layouts", type=int, default=2, help="training kitchens train/0.. (of 20)")
    parser.add_argument("--test-layouts", type=int, default=2, help="held-out kitchens test/0.. (of 10)")
    parser.add_argument(
        "--episodes", type=int, default=2000, help="Q-learning episodes, in turn over the kitchens"
    )
    parser.add_argument("--alpha", type=float, default=0.2, help="learning rate")
    parser.add_argument(
        "--gamma", type=float, default=0.99, help="discount (0.9 leaves far states nearly tied)"
    )
    parser.add_argument("--max-steps", type=int, default=300, help="episode cap (the registration's is 500)")
    parser.add_argument(
        "--starts", type=int, default=10, help="evaluation episodes (random starts) per kitchen"
    )
    parser.add_argument(
        "--state", choices=("pose", "observation"), default="pose", help="what the Q-table is keyed by"
    )
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args(argv)

    def make(split: str, index: int) -> gym.Env:
        return Keyed(gym.make(ENV_ID, split=split, index=index, max_episode_steps=args.max_steps), args.state)

    train = {f"train/{i}": make("train", i) for i in range(args.train_layouts)}
    test = {f"test/{i}": make("test", i) for i in range(args.test_layouts)}
    try:
        rng = np.random.default_rng(args.seed)
        q, returns = q_learning(
            list(train.values()), args.episodes, rng, alpha=args.alpha, gamma=args.gamma, epsilon=0.1
        )
        window = max(1, len(returns) // 10)
        print(f"trained on {', '.join(train)}: {args.episodes} episodes, {len(q)} states in the Q-table")
        print(f"mean return of the first / last {window} episodes: {np.mean(returns[:window]):.1f} / "
              f"{np.mean(returns[-window:]):.1f}")  # fmt: skip
        print(f"\n{'near-greedy policy on':<28}{'mean return':>12}{'reaches goal':>14}")
        rows = {
            "train split (learned)": evaluate(train, q, args.starts, args.seed + 1),
            "test split (held out)": evaluate(test, q, args.starts, args.seed + 1),
            "test split, random policy": evaluate(test, None, args.starts, args.seed + 1),
        }
        for name, row in rows.items():
            print(f"{name:<28}{row['return']:>12.1f}{row['goal']:>13.0%}")
    finally:
        for env in [*train.values(), *test.values()]:
            env.close()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
