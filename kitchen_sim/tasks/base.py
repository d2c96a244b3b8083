"""What a kitchen task is: a sequence of pick-up-and-place stages over the kitchen's physics.

A :class:`KitchenTask` is plain data (dm_control's task, beside :mod:`kitchen_sim.world`'s physics):

- its **stages**, in order: each puts an object of one type onto a receptacle of one type
  (:class:`Stage`); the task is done when every stage is;
- which objects may move: in each state only objects of the *current* stage (the first one not done)
  can be picked up, and a put-down counts only when it completes that stage (``put_anywhere=True``
  lets the current object go down on any receptacle instead). Under this restriction the reachable
  states are few enough to tabulate, and it is the rule the dissertation's pan task was measured under;
- the reward: ``goal_reward`` on the step that completes the last stage (the episode ends; the state
  is absorbing, worth 0 afterwards), ``step_reward`` on every other step;
- the start distribution: every reachable floor cell and rotation, objects where the layout puts them,
  doors closed (:meth:`kitchen_sim.dynamics.KitchenDynamics.start_states`);
- its actions (the dissertation's five, then ``OpenObject`` / ``CloseObject`` when a stage's receptacle
  opens), its episode cap, and the appliances it needs built as receptacles;
- its skills (:meth:`skills`): per stage ``open<Target>`` (if the target opens), ``pickup<Object>`` and
  ``place<Object>``, whose initiation and termination sets give the task's optimal options.

:class:`kitchen_sim.tasks.model.TaskModel` applies a task to one kitchen; the gymnasium env and the
tabular domain both step through it, so the reward is computed in one place.
"""

from __future__ import annotations

from dataclasses import dataclass

from kitchen_sim.state import APPLIANCE_RECEPTACLES, BASE_ACTIONS, Action
from scenes.kitchen_layout import KitchenLayout

__all__ = ["OPENABLE_TYPES", "RECEPTACLE_TYPES", "KitchenTask", "Skill", "Stage"]

#: Receptacle types, in the order of their ``<Name>.parentReceptacle`` codes (0 CounterTop, 1 StoveBurner...).
RECEPTACLE_TYPES = ("CounterTop", "StoveBurner", "Sink", "Toaster", "Fridge")
#: Receptacle types that open (a task needing one adds OpenObject and CloseObject).
OPENABLE_TYPES = ("Fridge",)


@dataclass(frozen=True)
class Stage:
    """Put an object of type ``obj`` onto (into) a receptacle of type ``target``."""

    obj: str
    target: str

    def __post_init__(self) -> None:
        if self.target not in RECEPTACLE_TYPES:
            raise ValueError(
                f"unknown receptacle type {self.target!r} (types: {', '.join(RECEPTACLE_TYPES)})"
            )


@dataclass(frozen=True)
class Skill:
    """One option of a task: its name, its stage, and what it does (``"open"``, ``"pickup"``, ``"place"``).

    ``initiation`` / ``termination`` are computed per state by :meth:`TaskModel.skill_masks`:

    ===========  ==============================================  ==================================
    kind         initiation set                                  termination set
    ===========  ==============================================  ==================================
    ``open``     earlier stages done, this one not; the target   the target is open
                 is closed
    ``pickup``   earlier stages done, this one not; hand empty;  the agent holds an object of the
                 an object of the stage's type where the layout  stage's type
                 puts it
    ``place``    earlier stages done; the agent holds an object  the stage is done
                 of the stage's type (the target open, if it
                 opens)
    ===========  ==============================================  ==================================
    """

    name: str
    stage: int
    kind: str


@dataclass(frozen=True)
class KitchenTask:
    """A kitchen task (module docstring). ``name`` is CamelCase; its gym id is :attr:`gym_id`."""

    name: str
    stages: tuple[Stage, ...]
    description: str
    goal_reward: float = 100.0
    step_reward: float = -1.0
    max_episode_steps: int = 500
    put_anywhere: bool = False

    def __post_init__(self) -> None:
        if not self.stages:
            raise ValueError("a task needs at least one stage")

    @property
    def gym_id(self) -> str:
        """The registered gymnasium id, ``FactoredSkills/Kitchen<name>-v0`` (the grid suite's style)."""
        return f"FactoredSkills/Kitchen{self.name}-v0"

    @property
    def legacy_gym_id(self) -> str:
        """The former id, ``KitchenSim-<name>-v0``: still registered, deprecated (a ``DeprecationWarning``)."""
        return f"KitchenSim-{self.name}-v0"

    @property
    def actions(self) -> tuple[Action, ...]:
        """The action space, in index order: the dissertation's five, then Open/Close if needed."""
        if any(stage.target in OPENABLE_TYPES for stage in self.stages):
            return (*BASE_ACTIONS, Action.OpenObject, Action.CloseObject)
        return BASE_ACTIONS

    @property
    def receptacles(self) -> tuple[str, ...]:
        """Appliances this task needs built as receptacles (see :mod:`kitchen_sim.furniture`)."""
        return tuple(sorted({s.target for s in self.stages if s.target in APPLIANCE_RECEPTACLES}))

    @property
    def movable(self) -> tuple[str, ...]:
        """Object types that may be picked up, in stage order."""
        return tuple(dict.fromkeys(stage.obj for stage in self.stages))

    def skills(self) -> tuple[Skill, ...]:
        """The task's options in order (see :class:`Skill`): per stage open, pickup, place."""
        skills = []
        for k, stage in enumerate(self.stages):
            if stage.target in OPENABLE_TYPES:
                skills.append(Skill(f"open{stage.target}", k, "open"))
            skills.append(Skill(f"pickup{stage.obj}", k, "pickup"))
            skills.append(Skill(f"place{stage.obj}", k, "place"))
        return tuple(skills)

    def missing(self, layout: KitchenLayout) -> str | None:
        """Why ``layout`` lacks what the task needs (an object or receptacle type), or ``None``."""
        present = {o.type for o in layout.objects} | {"CounterTop", "StoveBurner"}
        present |= {u.type for u in layout.units} | {a.type for a in layout.counter_appliances}
        for stage in self.stages:
            for needed in (stage.obj, stage.target):
                if needed not in present:
                    return f"no {needed}"
        return None
