"""The kitchen's implementation of the factoring domain protocol (:class:`factoring.domain.Domain`).

A :class:`KitchenDomain` is one kitchen layout with one task (:mod:`kitchen_sim.tasks`; by default the
dissertation's §4.6 ``PanToStove``), tabulated into integer tables (:mod:`kitchen_sim.tabulation`) so
that the factoring core's fast learner runs on it: the latent states are
:class:`kitchen_sim.state.KitchenState` s, the dynamics are the task's
(:meth:`kitchen_sim.tasks.model.TaskModel.step`, the same steps the gymnasium env takes), the
observation of a state is its named vector (:mod:`kitchen_sim.tasks.model`: receptacles coded by type,
``<Name>.bearing`` appended).

Starts
    The tables are built once per layout; :meth:`KitchenDomain.with_start` gives a view of the same
    tables whose episodes start from another start state (the experiment's random starts). The start
    states are every reachable floor cell and rotation with the objects where the layout puts them
    (:meth:`KitchenDynamics.start_states`); all of them are reachable from the layout's own start.

PyBullet is needed only while tabulating: the world is closed afterwards and the domain is plain
arrays (build a :class:`KitchenDynamics` again to render one of its :attr:`states`).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from functools import cached_property

import numpy as np

from factoring.domain import TransitionTable
from factoring.options import Option
from kitchen_sim.geometry import VISIBILITY_DISTANCE
from kitchen_sim.options import task_options
from kitchen_sim.state import KitchenState
from kitchen_sim.tabulation import KitchenTables, tabulate_kitchen
from kitchen_sim.tasks import KitchenTask
from scenes.kitchen_layout import KitchenLayout

__all__ = ["EGOCENTRIC_ATTRIBUTES", "KitchenDomain"]

EGOCENTRIC_ATTRIBUTES = ("distance", "visible", "bearing")
"""Object attributes whose value is relative to the agent (alike in any kitchen for the same view);
``distance`` first, since the portable reading ranks objects by it (:mod:`factoring.target_view`)."""


class KitchenDomain:
    """One kitchen layout and start as a factoring :class:`~factoring.domain.Domain`.

    Build it with :meth:`from_layout` (tabulates; needs PyBullet) or from existing
    :class:`KitchenTables`; :meth:`with_start` re-uses the tables for another start.

    >>> from scenes.kitchen_dataset import load_kitchen_layout
    >>> domain = KitchenDomain.from_layout(load_kitchen_layout("train/0"), name="train/0")
    >>> domain.variable_groups["Pan.visible"], [o.name for o in domain.options()]
    ('Pan', ['pickupPan', 'placePan'])
    >>> [o.name for o in KitchenDomain.from_layout(load_kitchen_layout("train/0"), task="AppleInFridge").options()]
    ['openFridge', 'pickupApple', 'placeApple']
    """

    def __init__(self, tables: KitchenTables, start: int | None = None) -> None:
        self.tables = tables
        initial = tables.table.initial_state if start is None else int(start)
        if not 0 <= initial < tables.table.n_states:
            raise ValueError(f"start state {initial} outside 0..{tables.table.n_states - 1}")
        if tables.success[initial]:
            raise ValueError(f"start state {initial} is terminal ({tables.task} is already done there)")
        self.start = initial
        base = tables.table
        self._table = (
            base
            if initial == base.initial_state
            else TransitionTable(base.next_state, base.reward, base.done, initial)
        )

    @classmethod
    def from_layout(
        cls,
        layout: KitchenLayout,
        name: str | None = None,
        put_pan_on: str = "burner",
        receptacle_code: str = "type",
        visibility_distance: float = VISIBILITY_DISTANCE,
        bearing: bool = True,
        task: str | KitchenTask = "PanToStove",
        variables: str = "instance",
    ) -> KitchenDomain:
        """Tabulate ``task`` on ``layout`` (see :func:`tabulate_kitchen`); start from the layout's start.

        ``variables="lifted"`` names objects by class (:mod:`factoring.lifted`), ``"instance"`` per object.
        """
        return cls(
            tabulate_kitchen(
                layout,
                name,
                put_pan_on,
                receptacle_code,
                visibility_distance,
                bearing=bearing,
                task=task,
                variables=variables,
            )
        )

    def with_start(self, start: int) -> KitchenDomain:
        """The same kitchen, episodes starting from latent state ``start``; options are shared."""
        view = KitchenDomain(self.tables, start)
        view.__dict__["_task_options"] = self._task_options  # built once per layout, shared by its views
        return view

    def random_starts(self, rng: np.random.Generator, count: int) -> list[KitchenDomain]:
        """``count`` views whose starts are drawn uniformly, without replacement, from the start states."""
        starts = self.tables.start_indices
        if not 1 <= count <= len(starts):
            raise ValueError(f"count must be in 1..{len(starts)}, got {count}")
        chosen = rng.choice(len(starts), size=count, replace=False)
        return [self.with_start(int(starts[i])) for i in chosen]

    # -- the Domain protocol ---------------------------------------------------------------------------

    @property
    def variable_names(self) -> tuple[str, ...]:
        return self.tables.variable_names

    @property
    def variable_groups(self) -> Mapping[str, str]:
        return self.tables.variable_groups

    @property
    def n_actions(self) -> int:
        return self._table.n_actions

    def transition_table(self) -> TransitionTable:
        return self._table

    def observation_table(self) -> np.ndarray:
        return self.tables.observations

    def observe(self, state: int, rng: np.random.Generator) -> np.ndarray:
        return self.tables.observations[state]

    def options(self) -> Sequence[Option]:
        """The options an agent starts with here: the task's skills on this layout (e.g. ``pickupPan``,
        ``placePan``)."""
        return self._task_options

    def optimal_options(self) -> Sequence[Option]:
        """This layout's own shortest-path options of the task (optimal for it)."""
        return self._task_options

    # -- what the portable-option reading reads (factoring.target_view.ObjectReferences) ----------------

    @property
    def egocentric_attributes(self) -> tuple[str, ...]:
        """The object attributes seen from the agent, nearness (``distance``) first (no ``bearing`` when
        the kitchen was tabulated without it)."""
        with_bearing = any(v.endswith(".bearing") for v in self.variable_names)
        return EGOCENTRIC_ATTRIBUTES if with_bearing else EGOCENTRIC_ATTRIBUTES[:2]

    def value_referents(self) -> Mapping[str, Mapping[float, tuple[str, ...]]]:
        """Per ``parentReceptacle`` variable, per value: the receptacle objects it names in this kitchen;
        with lifted variables, per relation ``C.on.R``: value 1 names the class ``R``."""
        return self.tables.referents

    @property
    def object_classes(self) -> Mapping[str, str]:
        """Every object of this kitchen -> its class (``Mug_2`` -> ``Mug``)."""
        return self.tables.classes

    @property
    def lifted(self) -> bool:
        """Whether the observation names objects by class (:mod:`factoring.lifted`)."""
        return self.tables.variables == "lifted"

    # -- extras ----------------------------------------------------------------------------------------

    @cached_property
    def _task_options(self) -> tuple[Option, ...]:
        return task_options(self.tables)

    @property
    def task(self) -> str:
        """The task's name (e.g. ``'PanToStove'``)."""
        return self.tables.task

    @property
    def name(self) -> str:
        """The layout reference (e.g. ``'test/4'``)."""
        return self.tables.name

    @property
    def states(self) -> tuple[KitchenState, ...]:
        """The latent :class:`KitchenState` of every index."""
        return self.tables.states

    def __repr__(self) -> str:
        return (
            f"KitchenDomain({self.name!r}, {self.task}, states={self._table.n_states}, "
            f"variables={len(self.variable_names)}, start={self.states[self.start][:3]})"
        )
