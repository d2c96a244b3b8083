"""The grid experiments' arguments and presets: what their command lines are built from.

Kept apart from the experiments themselves (which import NumPy, scikit-learn and the suites), so that
`factored-skills grid COMMAND --help` answers without importing any of them: this module and the
argument blocks it builds on use the standard library only. Each experiment module imports its
arguments from here; :data:`COMMAND_LINES` names each experiment's for the CLI
(read through :data:`factored_skills.cli.COMMAND_LINE_MODULE`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

from factored_skills.experiments.args import (
    GridSuiteArgs,
    GroupArgs,
    LearnerArgs,
    RunArgs,
    TestOptionsArgs,
    ViewArgs,
)
from factored_skills.experiments.choices import DOOR_INITIATIONS
from factored_skills.experiments.command_line import CommandLine
from factored_skills.experiments.grid.portable_args import PortableArgs
from factored_skills.experiments.tree_args import GridTreeArgs

__all__ = [
    "COMMAND_LINES",
    "GRID_PRESETS",
    "MAX_ADDED",
    "MAX_N_VALUES",
    "NOISY_PRESETS",
    "REDUNDANT_PRESETS",
    "AddedVariablesArgs",
    "GridsizeArgs",
    "GroupingArgs",
    "InitialArgs",
    "parse_n_values",
]

#: Every grid experiment's presets: the dissertation's settings, and a small run for a first look.
GRID_PRESETS: dict[str, dict[str, Any]] = {
    "paper": {},
    "quick": {"seeds": 2, "train_domains": 3, "test_domains": 2, "episodes": 200},
}


@dataclass(frozen=True)
class InitialArgs(GridTreeArgs, GridSuiteArgs, LearnerArgs, RunArgs):
    """Initial experiments (§4.3): learn φ on training domains, apply it to test domains' optimal options."""

    CHOICES: ClassVar = {"explore_with": ("factored", "own"), "door_initiation": DOOR_INITIATIONS}
    RECORDED_WHEN_SET: ClassVar = ("door_initiation",)

    phi_learner: str = "cmi"
    """how phi is learned from the logs: 'cmi' per-option G-tests (chosen on the validation layouts), or
    'cart' trees + Algorithm 1 (the dissertation's)"""
    explore_with: str = "factored"
    """training domains after the first are explored with 'factored' options (§3.2) or their 'own' options"""
    door_initiation: str = "key_held"
    """door options initiable once their key is 'key_held', or from the 'key_stage' on (p. 20's (0, 0)), so
    that the trees can learn hasKey as the door's precondition"""
    out: str = "results/grid-initial"


@dataclass(frozen=True)
class GroupingArgs(
    PortableArgs, TestOptionsArgs, GridTreeArgs, ViewArgs, GridSuiteArgs, LearnerArgs, RunArgs
):
    """Variable grouping (§4.4.1): local-view options learned once, grouping threshold t = 1 vs t = 50 %."""

    out: str = "results/grid-grouping"


@dataclass(frozen=True)
class GridsizeArgs(
    PortableArgs, TestOptionsArgs, GridTreeArgs, GroupArgs, GridSuiteArgs, LearnerArgs, RunArgs
):
    """Local view size (App. B): the grouping loop with 3x3, 5x5 and 7x7 egocentric views."""

    out: str = "results/grid-gridsize"


MAX_ADDED = 256
"""The most added variables a domain may have (each is a column of every table and log)."""
MAX_N_VALUES = 16


@dataclass(frozen=True)
class AddedVariablesArgs(
    TestOptionsArgs, GroupArgs, GridTreeArgs, ViewArgs, GridSuiteArgs, LearnerArgs, RunArgs
):
    """Redundant / noisy variables (§4.5): 5x5 view plus N added variables, all five methods, cap 1000."""

    BOUNDS: ClassVar = {
        "train_episodes": (0, 100_000),
        "doormax_noisy_steps": (0, 10_000_000),
        "doormax_gamma": (0.0, 0.999999),
        "doormax_k": (1, 100),
    }
    CHOICES: ClassVar = {"top_level": ("full", "abstraction")}
    RECORDED_WHEN_SET: ClassVar = ("top_level",)

    seeds: int = 10
    n_values: str = "0,4,8,16,32"
    """comma-separated numbers N of added variables"""
    max_steps: int = 1000
    train_episodes: int = 0
    """episodes of exploration in each training domain (0 = as many as --episodes)"""
    doormax_noisy_steps: int = 0
    """environment steps DOORMAX runs per noisy test domain when its OO-MDP describes the noise (0 = all
    episodes; every other DOORMAX run is in full); the rest of its curve is filled, and marked as such"""
    doormax_gamma: float = 0.95
    """DOORMAX's planning discount"""
    doormax_k: int = 3
    """DOORMAX's maximum number of effects per effect type"""
    doormax_include_redundant: bool = False
    """grid redundant: also run DOORMAX with the wall distances described as WallDistance objects
    (doormax_added_in, every N; about 10 times DOORMAX's time at N = 32); grid noisy always runs both"""
    top_level: str = "full"
    """the factored options' top-level Q-table is keyed by the 'full' observation, or by the
    'abstraction' the factoring implies: agent variables and the union of phi (baselines keep the full one)"""
    out: str = "results/grid-added-variables"

    def check(self) -> None:
        object.__setattr__(
            self, "n_values", ",".join(map(str, parse_n_values(self.n_values)))
        )  # one spelling
        if self.doormax_noisy_steps != 0 and not self.max_steps <= self.doormax_noisy_steps <= 10_000_000:
            raise ValueError(
                f"--doormax-noisy-steps must be 0 (no cap) or in --max-steps ({self.max_steps})..10000000 so "
                f"that DOORMAX finishes an episode, got {self.doormax_noisy_steps}"
            )
        self.config(self.train_episodes or None)

    @property
    def ns(self) -> tuple[int, ...]:
        return parse_n_values(self.n_values)


def parse_n_values(text: str) -> tuple[int, ...]:
    """``'0,4,8'`` -> ``(0, 4, 8)``: distinct integers in 0..MAX_ADDED, in increasing order."""
    try:
        values = [int(part) for part in text.split(",") if part.strip()]
    except ValueError:
        raise ValueError(f"--n-values must be comma-separated integers, got {text!r}") from None
    if not values:
        raise ValueError("--n-values needs at least one number")
    if len(values) > MAX_N_VALUES or any(not 0 <= v <= MAX_ADDED for v in values):
        raise ValueError(f"--n-values: at most {MAX_N_VALUES} numbers, each in 0..{MAX_ADDED}, got {text!r}")
    if len(set(values)) != len(values) or values != sorted(values):
        raise ValueError(
            f"--n-values must be distinct non-negative integers in increasing order, got {text!r}"
        )
    return tuple(values)


REDUNDANT_PRESETS: dict[str, dict[str, Any]] = {
    "paper": {"out": "results/grid-redundant"},
    "quick": {
        "out": "results/grid-redundant-quick",
        "seeds": 2,
        "n_values": "0,8,32",
        "train_domains": 3,
        "test_domains": 2,
        "episodes": 200,
    },
}


NOISY_PRESETS: dict[str, dict[str, Any]] = {
    "paper": {"out": "results/grid-noisy", "train_episodes": 25, "doormax_noisy_steps": 2000},
    "quick": {
        "out": "results/grid-noisy-quick",
        "train_episodes": 25,
        "doormax_noisy_steps": 1000,
        "seeds": 2,
        "n_values": "0,8,32",
        "train_domains": 3,
        "test_domains": 2,
        "episodes": 200,
    },
}


#: Each grid experiment's command line: its arguments and presets.
COMMAND_LINES: dict[str, CommandLine] = {
    "grid initial": CommandLine(InitialArgs, GRID_PRESETS),
    "grid grouping": CommandLine(GroupingArgs, GRID_PRESETS),
    "grid gridsize": CommandLine(GridsizeArgs, GRID_PRESETS),
    "grid redundant": CommandLine(AddedVariablesArgs, REDUNDANT_PRESETS),
    "grid noisy": CommandLine(AddedVariablesArgs, NOISY_PRESETS),
}
