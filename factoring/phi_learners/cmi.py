"""φ by per-option structure learning with tabular conditional-independence tests (:class:`CMIFactorer`).

A second φ learner beside :class:`factoring.factorer.OptionFactorer` (CART trees + Algorithm 1), on the
same logs (:class:`factoring.trajectories.Trajectories`, joined by variable name). Where the trees learn
one model per variable over all options and read φ off the option columns on their paths, this learner
takes each option's own executions ``(s, s')`` and asks, per option, the two questions that
:mod:`factoring.ground_truth` answers from the domain's rules — what does the option change, and what
does it need — with G-tests of conditional independence (:mod:`factoring.phi_learners.independence`),
as a per-action DBN parent search does (Causal Dynamics Learning, Wang et al. 2022; SLF-Rmax, Strehl,
Diuk & Littman 2007), in tabular form.

Per option ``o`` with executions ``R_o`` (rows where a variable is absent, i.e. its fill value in both
``s`` and ``s'``, do not count for that variable):

Effects and outcome parents
    A variable ``v`` is an effect when the option achieves its change reliably: ``v`` changes in at
    least ``1 − effect_tolerance`` of ``R_o`` — ground truth's effects change in *every* completed
    execution, while incidental variables (agent position, direction) change in some and not in others;
    the tolerance leaves room for stuck executions — or, when it changes less often (the option was run
    where it cannot complete), it does so in that share within some stratum of its *outcome parents*:
    the start variables its change indicator depends on, found by grow-shrink selection with
    ``change(v) ⊥̸ s[X] | parents so far`` at level ``alpha`` (at most ``max_parents``; ``openDoor``'s
    door opens whenever ``hasKey = 1``, so ``hasKey`` is its parent) — a stratum where ``v`` also starts
    from one value, as the door is closed at every start there: the option takes it from that value to
    its goal. Those parents are preconditions.
    A variable that stays unchanged *because of its own start value* — the G-test of
    ``change(v) ⊥ s[v]``, and of ``change(v) ⊥ s[v] | its parents``, rejects at ``alpha`` — is
    incidental, not an effect: the agent's ``y`` stays put
    only when the option starts in the row it ends in, while a stuck execution's missed key does not
    depend on ``hasKey``'s start value (it is 0 at every start). A variable needs ``min_count``
    executions that have it and ``min_count`` changes to be called anything.
Initiation parents
    The option's initiation set is part of it (ground truth: completability reads it), and a log only
    holds executions started inside it: a variable that holds one value at every start of ``o`` but
    other values elsewhere in the log (over the rows of the domains that have it) is a candidate
    condition. Among the candidates, grow-shrink selection on the indicator "this row is an execution
    of ``o``" keeps those that tell ``o``'s start states apart from the others given the ones already
    kept — so of ``hasBlueKey = 1`` and ``blueDoorOpen = 1`` at every ``getYellowKey`` start, only the
    door, which alone separates them, is kept. Only constant variables are candidates, so the agent's
    choice among several available options (which depends on where it stands) cannot bring in its
    position.

φ(o) = effects ∪ outcome parents ∪ initiation parents, matching ``GroundTruth.relevant`` (effects ∪
preconditions). Nothing is random: ``random_state`` is accepted for the interface's sake and unused, and
ties go to the variable earlier in the canonical (sorted) order, so φ depends only on the logs.

There are no trees: ``trees_`` is an empty dict, which every reader of it (the experiments' tree
figures, the kitchen's tree sizes) treats as "nothing to draw".
"""

from __future__ import annotations

import math
from collections.abc import Iterable

import numpy as np
from sklearn.base import BaseEstimator

from factoring.phi_learners.independence import codes_of, combine, g_test, select_parents
from factoring.trajectories import MISSING, Trajectories, join_trajectories

__all__ = ["CMIFactorer"]


class CMIFactorer(BaseEstimator):
    """Learns φ per option with G-tests on its logged executions (module docstring).

    Same interface as :class:`factoring.factorer.OptionFactorer`: ``fit(logs)`` returns ``self`` and sets
    ``factored_sets_``, ``variable_names_``, ``option_names_``, ``feature_names_``, ``n_samples_`` and an
    empty ``trees_``; scikit-learn's ``clone`` copies its parameters (:class:`factoring.refinement.Refinement`).

    Parameters
    ----------
    alpha : float
        Level of every independence test, in (0, 1).
    max_parents : int
        At most this many outcome parents per effect, and initiation parents per option (also the bound of
        every conditioning set).
    min_count : int
        Strata of a conditioning set with fewer rows are left out of a test; options with fewer executions
        get no effects and no initiation conditions.
    effect_tolerance : float
        Share of an option's executions in which an effect may fail to change, in [0, 1).
    fill_value : float
        Value of a variable in rows of domains that lack it, when logs are joined by name.
    random_state : ignored
        Accepted so either learner can be built the same way; nothing here is random.

    Attributes
    ----------
    factored_sets_ : dict[str, frozenset[str]]
        φ per option name.
    effects_, initiation_parents_ : dict[str, frozenset[str]]
        Per option, its learned effects and initiation conditions.
    outcome_parents_ : dict[str, dict[str, frozenset[str]]]
        Per option, per effect whose achievement varies, the variables it depends on.
    executions_ : dict[str, int]
        Executions of each option in the log.
    trees_ : dict
        Always empty: this learner fits no trees.
    variable_names_, option_names_, feature_names_ : tuple[str, ...]
        The joined log's variables and options (canonical order); the features tested are the variables.
    n_samples_ : int
        Number of option executions fitted on.
    """

    def __init__(
        self,
        alpha: float = 0.01,
        max_parents: int = 3,
        min_count: int = 5,
        effect_tolerance: float = 0.05,
        fill_value: float = MISSING,
        random_state: int | np.random.RandomState | np.random.Generator | None = None,
    ) -> None:
        self.alpha = alpha
        self.max_parents = max_parents
        self.min_count = min_count
        self.effect_tolerance = effect_tolerance
        self.fill_value = fill_value
        self.random_state = random_state

    def _check(self) -> None:
        if not 0.0 < self.alpha < 1.0:
            raise ValueError(f"alpha must be in (0, 1), got {self.alpha}")
        if int(self.max_parents) != self.max_parents or self.max_parents < 0:
            raise ValueError(f"max_parents must be a whole number >= 0, got {self.max_parents}")
        if int(self.min_count) != self.min_count or self.min_count < 1:
            raise ValueError(f"min_count must be a whole number >= 1, got {self.min_count}")
        if not 0.0 <= self.effect_tolerance < 1.0:
            raise ValueError(f"effect_tolerance must be in [0, 1), got {self.effect_tolerance}")

    def fit(self, trajectories: Trajectories | Iterable[Trajectories], y: None = None) -> CMIFactorer:
        """Join the logs by name and learn every option's effects, parents and φ."""
        self._check()
        parts = [trajectories] if isinstance(trajectories, Trajectories) else list(trajectories)
        joined = join_trajectories(parts, fill_value=self.fill_value)
        start, end = joined.start, joined.end
        present = (start != self.fill_value) | (end != self.fill_value)  # (m, V): the row's domain has it
        changed = start != end
        codes = [codes_of(start[:, j]) for j in range(start.shape[1])]
        names = joined.variable_names
        self.variable_names_ = names
        self.option_names_ = joined.option_names
        self.feature_names_ = names
        self.n_samples_ = len(joined)
        self.trees_: dict = {}
        self.effects_, self.initiation_parents_, self.outcome_parents_, self.executions_ = {}, {}, {}, {}
        self.factored_sets_ = {}
        for o, option in enumerate(joined.option_names):
            rows = joined.option == o
            outcome = self._effects_and_parents(rows, present, changed, codes)
            effects = sorted(outcome)
            outcome = {e: parents for e, parents in outcome.items() if parents}
            initiation = self._initiation_parents(rows, present, start, codes)
            self.executions_[option] = int(rows.sum())
            self.effects_[option] = frozenset(names[j] for j in effects)
            self.outcome_parents_[option] = {
                names[e]: frozenset(names[j] for j in parents) for e, parents in outcome.items()
            }
            self.initiation_parents_[option] = frozenset(names[j] for j in initiation)
            phi = set(effects) | set(initiation) | {j for parents in outcome.values() for j in parents}
            self.factored_sets_[option] = frozenset(names[j] for j in phi)
        return self

    def _effects_and_parents(
        self, rows: np.ndarray, present: np.ndarray, changed: np.ndarray, codes: list[np.ndarray]
    ) -> dict[int, list[int]]:
        """Effect -> outcome parents over the option's executions ``rows`` (module docstring)."""
        found: dict[int, list[int]] = {}
        threshold, least = math.log(self.alpha), 1.0 - self.effect_tolerance - 1e-12
        for v in range(len(codes)):
            where = rows & present[:, v]
            target = changed[where, v].astype(np.int64)
            if target.size < self.min_count or target.sum() < self.min_count:
                continue  # too few executions, or too few changes, to call it anything
            share = float(target.mean())
            if share < 1.0:
                own = g_test(target, codes[v][where], min_count=int(self.min_count))
                if own.dof and own.log_p < threshold:
                    continue  # unchanged from some start values of its own: incidental
                others = [k for k in range(len(codes)) if k != v]
                chosen = select_parents(
                    target,
                    [codes[k][where] for k in others],
                    self.alpha,
                    int(self.max_parents),
                    int(self.min_count),
                )
                parents = [others[k] for k in chosen]
                if parents and self._depends_on_itself(
                    target, codes[v][where], [codes[k][where] for k in parents]
                ):
                    continue  # given where the option started, its own value still decides: incidental
            else:
                parents = []
            if share >= least or self._achieved_somewhere(
                target, codes[v][where], [codes[k][where] for k in parents], least
            ):
                found[v] = parents
        return found

    def _depends_on_itself(self, target: np.ndarray, own: np.ndarray, parents: list[np.ndarray]) -> bool:
        """Does ``target`` depend on the variable's own start value given its parents (G-test at ``alpha``)?"""
        z = np.zeros_like(target)
        for column in parents:
            z = combine(z, column)
        result = g_test(target, own, z, int(self.min_count))
        return bool(result.dof and result.log_p < math.log(self.alpha))

    def _achieved_somewhere(
        self, target: np.ndarray, own: np.ndarray, parents: list[np.ndarray], least: float
    ) -> bool:
        """Is there a stratum of ``parents`` with at least ``min_count`` rows, all starting from one value of the
        variable itself, where ``target`` (its change) is nearly always 1?"""
        if not parents:
            return False
        z = np.zeros_like(target)
        for column in parents:
            z = combine(z, column)
        for stratum in np.unique(z):
            inside = z == stratum
            if (
                inside.sum() >= self.min_count
                and target[inside].mean() >= least
                and np.unique(own[inside]).size == 1
            ):
                return True
        return False

    def _initiation_parents(
        self, rows: np.ndarray, present: np.ndarray, start: np.ndarray, codes: list[np.ndarray]
    ) -> list[int]:
        """Variables constant at the option's starts that set its start states apart (module docstring)."""
        if rows.sum() < self.min_count:
            return []
        constant = [
            j
            for j in range(start.shape[1])
            if present[rows, j].all() and np.all(start[rows, j] == start[rows, j][0])
        ]
        if not constant:
            return []
        domain_rows = present[:, constant].all(axis=1)  # rows of the domains that have every candidate
        candidates = [j for j in constant if np.unique(start[domain_rows, j]).size > 1]
        if not candidates:
            return []
        target = rows[domain_rows].astype(np.int64)
        columns = [codes[j][domain_rows] for j in candidates]
        chosen = select_parents(target, columns, self.alpha, int(self.max_parents), int(self.min_count))
        return [candidates[i] for i in chosen]
