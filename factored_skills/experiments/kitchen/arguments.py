"""The kitchen experiments' arguments and presets: what their command lines are built from.

Kept apart from the experiments themselves (which import NumPy, scikit-learn and PyBullet), so that
`factored-skills kitchen COMMAND --help` answers without importing any of them: this module and the
argument blocks it builds on use the standard library only. :mod:`.settings` and :mod:`.cross_task`
import their arguments from here; :data:`COMMAND_LINES` names each experiment's for the CLI
(read through :data:`factored_skills.cli.COMMAND_LINE_MODULE`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

from factored_skills.experiments.args import GroupArgs, LearnerArgs, RunArgs, SplitArgs
from factored_skills.experiments.choices import KITCHEN_TASKS
from factored_skills.experiments.command_line import CommandLine
from factored_skills.experiments.tree_args import KitchenTreeArgs

__all__ = ["COMMAND_LINES", "DEFAULT_TASK", "PRESETS", "CrossTaskArgs", "KitchenArgs", "KitchenSettings"]

DEFAULT_TASK = "PanToStove"
"""The dissertation's task; its ``summary.json`` does not name it, so it stays as it was before ``--task``."""


@dataclass(frozen=True)
class KitchenSettings(SplitArgs, GroupArgs, KitchenTreeArgs, LearnerArgs, RunArgs):
    """What every kitchen transfer experiment sets: kitchens, starts, learning, trees, grouping, frames.

    :class:`KitchenArgs` adds the task; the cross-task experiment a source and a target task. Each
    subclass names ``train_task`` (whose skills are factored), ``test_task`` (of the test or validation
    kitchens) and ``task_label`` (for titles). The layout counts are bounded here by the stored split;
    :func:`seed_design` checks them against the tasks' pools.
    """

    BOUNDS: ClassVar = {
        "train_layouts": (1, 16),
        "test_layouts": (1, 10),
        "test_starts": (1, 100),
        "train_starts": (1, 100),
        "train_episodes": (1, 100_000),
        "frame_size": (16, 2048),
    }
    CHOICES: ClassVar = {
        "explore": ("own", "transferred"),
        "policy_inputs": ("phi", "portable"),
        "variables": ("lifted", "instance"),
    }
    COUNTS: ClassVar = ("train_layouts", "test_layouts")
    # policy_inputs and variables are always recorded: their defaults changed (portable, lifted), so a run at
    # the defaults is not the run it was before and a store of the earlier defaults must not be resumed

    seeds: int = 20
    """number of seeds (runs); seed i draws its own training and test kitchens and start poses"""
    train_layouts: int | str = 6
    """training kitchens explored one after another: a count drawn per seed from the task's hosting training
    kitchens not kept for validation, or a kitchen layout JSON file or folder of them (all, in file-name order)"""
    test_layouts: int | str = 3
    """held-out test kitchens evaluated after each training kitchen: a count drawn per seed from the task's
    hosting test kitchens, or a kitchen layout file or folder"""
    test_starts: int = 10
    """random start poses per test kitchen (one learning run each)"""
    train_starts: int = 10
    """random start poses per training kitchen (one exploration run each)"""
    episodes: int = 2000
    """SMDP Q-learning episodes per test run"""
    train_episodes: int = 200
    """SMDP Q-learning episodes per exploration run in a training kitchen"""
    alpha: float = 0.1
    epsilon: float = 0.1
    grouping: str = "half"
    """Algorithm 2 threshold: 'half' (t = 50 % of an object's variables), 'one' (t = 1) or 'none'"""
    explore: str = "own"
    """training kitchens after the first are explored with their 'own' options or the 'transferred' ones"""
    bearing: bool = True
    """give the kitchen state each object's bearing from the agent (<Name>.bearing)"""
    policy_inputs: str = "portable"
    """what a transferred option's policy reads: 'portable' (chosen on validation kitchens: also the egocentric
    variables of the objects its effects name, fitted in every training kitchen so far) or 'phi' (the
    projected state, fitted in the first kitchen)"""
    variables: str = "lifted"
    """how the kitchen state names objects: 'lifted' (by class: the nearest mug's distance, some mug held,
    on(Mug, Sink); factoring.lifted) or 'instance' (per object: Mug_2.distance)"""
    frame_size: int = 256
    """pixels (square) of the agent-view and top-down frames of the learned agent"""
    out: str = "results/kitchen"

    def check(self) -> None:
        self.config(self.train_episodes)
        crossing = self.train_task != self.test_task  # type: ignore[attr-defined]
        if self.policy_inputs == "portable" and crossing and self.variables == "instance":
            raise ValueError(
                "--policy-inputs portable with --variables instance works within one task: its target view "
                "names the training task's receptacles; use --variables lifted (learned binding) or "
                "--policy-inputs phi"
            )


@dataclass(frozen=True)
class KitchenArgs(KitchenSettings):
    """Kitchen transfer (§4.6, Fig. 4.12): a task's options of one kitchen, factored, on held-out kitchens."""

    CHOICES: ClassVar = {"task": KITCHEN_TASKS}

    task: str = DEFAULT_TASK
    """the kitchen task: PanToStove, MugToSink, BreadToToaster or AppleInFridge (kitchen_sim.tasks); training,
    validation and test kitchens are drawn from the layouts hosting it (scenes/data/kitchen/v1/tasks.json)"""

    @property
    def train_task(self) -> str:
        return self.task

    @property
    def test_task(self) -> str:
        return self.task

    @property
    def task_label(self) -> str:
        return self.task


PRESETS: dict[str, dict[str, object]] = {
    "quick": {
        "seeds": 10,
        "train_layouts": 4,
        "test_layouts": 2,
        "test_starts": 5,
        "train_starts": 5,
        "episodes": 1000,
        "train_episodes": 150,
    },
    "tasks": {
        "seeds": 6,
        "train_layouts": 2,
        "test_layouts": 1,
        "test_starts": 3,
        "train_starts": 3,
        "episodes": 500,
        "train_episodes": 100,
    },
    "paper": {},
}
"""``tasks`` is small enough to run every task (AppleInFridge has one hosting test layout) and the cross-task
transfer in minutes: the README's tasks table."""


@dataclass(frozen=True)
class CrossTaskArgs(KitchenSettings):
    """Cross-task kitchen transfer: skills factored on the source task, carried to the target by a learned binding."""

    CHOICES: ClassVar = {"source": KITCHEN_TASKS, "target": KITCHEN_TASKS}

    source: str = "PanToStove"
    """task of the training kitchens, whose skills are factored: PanToStove, MugToSink, BreadToToaster or
    AppleInFridge"""
    target: str = "MugToSink"
    """task of the held-out test (or validation) kitchens the skills are carried to"""
    out: str = "results/kitchen_cross_task"

    def check(self) -> None:
        if self.source == self.target:
            raise ValueError(
                f"--source and --target are both {self.source}; use `kitchen run --task` for one task"
            )

    @property
    def train_task(self) -> str:
        return self.source

    @property
    def test_task(self) -> str:
        return self.target

    @property
    def task_label(self) -> str:
        return f"{self.source} -> {self.target}"


#: Each kitchen experiment's command line: its arguments and presets.
COMMAND_LINES: dict[str, CommandLine] = {
    "kitchen run": CommandLine(KitchenArgs, PRESETS),
    "kitchen cross-task": CommandLine(CrossTaskArgs, PRESETS),
}
