"""The hyperparameters of SMDP Q-learning (:mod:`factoring.smdp`), on the standard library only.

Kept apart from the learner so that a command line can show them, defaults and docstrings included,
without importing the learner's numeric stack (NumPy, Numba).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from factoring.episode_loop import LoopSettings

__all__ = ["SMDPConfig"]


@dataclass(frozen=True)
class SMDPConfig:
    """Hyperparameters of SMDP Q-learning (defaults: dissertation §4.3)."""

    gamma: float = 0.9
    """Discount factor γ."""
    alpha: float = 0.15
    """Learning rate α."""
    epsilon: float = 0.05
    """Exploration rate of ε-greedy selection."""
    n_episodes: int = 500
    """SMDP Q-learning episodes per learning run."""
    max_steps: int = 500
    """Episode cap in primitive steps (also inside an option)."""

    def __post_init__(self) -> None:
        if not 0.0 <= self.gamma <= 1.0:
            raise ValueError(f"gamma must be in [0, 1], got {self.gamma}")
        if not 0.0 < self.alpha <= 1.0:
            raise ValueError(f"alpha must be in (0, 1], got {self.alpha}")
        if not 0.0 <= self.epsilon <= 1.0:
            raise ValueError(f"epsilon must be in [0, 1], got {self.epsilon}")
        if self.n_episodes < 1 or self.max_steps < 1:
            raise ValueError(
                f"n_episodes and max_steps must be >= 1, got {self.n_episodes}, {self.max_steps}"
            )

    def loop_settings(self) -> LoopSettings:
        """The settings the compiled episode loop reads."""
        from factoring.episode_loop import LoopSettings

        return LoopSettings(float(self.gamma), float(self.alpha), float(self.epsilon), int(self.max_steps))
