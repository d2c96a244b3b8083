"""Tabular conditional-independence tests and grow-shrink parent selection on discrete data.

The test is the G-test (likelihood-ratio χ² test) of ``Y ⊥ X | Z`` on integer codes: the log ``s``
of the state variables is discrete, so conditional mutual information is estimated by counting —
``G = 2 N · CMI(Y; X | Z)`` (in nats) — and ``G`` is χ²-distributed under independence with
``Σ_z (r_z − 1)(c_z − 1)`` degrees of freedom, ``r_z`` and ``c_z`` the values of ``Y`` and ``X`` seen in
stratum ``z``. This is the test Causal Dynamics Learning (Wang et al. 2022) runs on learned
conditional densities, here on exact counts.

Validity. A stratum of ``Z`` with fewer than ``min_count`` rows is left out: it carries no evidence either
way, and many tiny strata would inflate the degrees of freedom of a sparse table. A test with no
stratum left (or no stratum where both ``Y`` and ``X`` vary) has ``dof = 0`` and p-value 1: nothing in
the data speaks against independence.

:func:`select_parents` is greedy forward selection (grow) with a backward check (shrink), as in
grow-shrink / IAMB Markov-blanket search: add the candidate with the smallest p-value given the parents
found so far while it is below ``alpha`` and fewer than ``max_parents`` are chosen, then drop any parent
that is independent of ``Y`` given the others. Ties go to the earlier candidate, so the result is a
function of the data and the candidates' order alone — there is no randomness.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy.stats import chi2

__all__ = ["GTest", "codes_of", "combine", "g_test", "select_parents"]


def codes_of(values: np.ndarray) -> np.ndarray:
    """Dense integer codes of a column's values (equal values, equal codes)."""
    return np.unique(np.asarray(values), return_inverse=True)[1].astype(np.int64).reshape(-1)


def combine(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Dense codes of the pairs ``(a[i], b[i])`` of two code arrays."""
    if a.size == 0:
        return a.copy()
    return codes_of(a * (int(b.max()) + 1) + b)


@dataclass(frozen=True)
class GTest:
    """One test's result: the statistic, its degrees of freedom and the log p-value."""

    statistic: float
    dof: int
    log_p: float

    @property
    def p_value(self) -> float:
        return math.exp(self.log_p)


def g_test(y: np.ndarray, x: np.ndarray, z: np.ndarray | None = None, min_count: int = 5) -> GTest:
    """The G-test of ``y ⊥ x | z`` on code arrays (module docstring); ``z=None`` tests marginally."""
    y, x = np.asarray(y, dtype=np.int64), np.asarray(x, dtype=np.int64)
    z = np.zeros_like(y) if z is None else np.asarray(z, dtype=np.int64)
    if not (y.shape == x.shape == z.shape):
        raise ValueError(f"y {y.shape}, x {x.shape} and z {z.shape} disagree")
    if y.size == 0:
        return GTest(0.0, 0, 0.0)
    n_y, n_x = int(y.max()) + 1, int(x.max()) + 1
    statistic, dof = 0.0, 0
    order = np.argsort(z, kind="stable")
    strata, starts = np.unique(z[order], return_index=True)
    bounds = [*starts.tolist(), y.size]
    for k in range(len(strata)):
        rows = order[bounds[k] : bounds[k + 1]]
        if rows.size < min_count:
            continue
        table = np.bincount(y[rows] * n_x + x[rows], minlength=n_y * n_x).reshape(n_y, n_x).astype(float)
        table = table[table.sum(axis=1) > 0][:, table.sum(axis=0) > 0]
        r, c = table.shape
        if r < 2 or c < 2:
            continue
        expected = table.sum(axis=1, keepdims=True) * table.sum(axis=0, keepdims=True) / table.sum()
        seen = table > 0
        statistic += 2.0 * float((table[seen] * np.log(table[seen] / expected[seen])).sum())
        dof += (r - 1) * (c - 1)
    if dof == 0:
        return GTest(0.0, 0, 0.0)
    statistic = max(statistic, 0.0)  # rounding can leave a tiny negative sum for an independent table
    return GTest(statistic, dof, float(chi2.logsf(statistic, dof)))


def select_parents(
    target: np.ndarray,
    candidates: Sequence[np.ndarray],
    alpha: float,
    max_parents: int,
    min_count: int = 5,
) -> list[int]:
    """Indices (into ``candidates``) of ``target``'s parents by grow-shrink selection (module docstring)."""
    if not 0.0 < alpha < 1.0:
        raise ValueError(f"alpha must be in (0, 1), got {alpha}")
    if max_parents < 0:
        raise ValueError(f"max_parents must be >= 0, got {max_parents}")
    threshold = math.log(alpha)
    target = np.asarray(target, dtype=np.int64)
    if target.size == 0 or np.all(target == target[0]):
        return []  # a constant target depends on nothing
    chosen: list[int] = []
    z = np.zeros_like(target)
    while len(chosen) < max_parents:
        best: tuple[float, int] | None = None
        for j, column in enumerate(candidates):
            if j in chosen:
                continue
            result = g_test(target, column, z, min_count)
            if result.dof and result.log_p < threshold and (best is None or result.log_p < best[0]):
                best = (result.log_p, j)
        if best is None:
            break
        chosen.append(best[1])
        z = combine(z, candidates[best[1]])
    for j in list(chosen):  # shrink: a parent made redundant by later ones leaves
        others = [k for k in chosen if k != j]
        z = np.zeros_like(target)
        for k in others:
            z = combine(z, candidates[k])
        result = g_test(target, candidates[j], z, min_count)
        if not (result.dof and result.log_p < threshold):
            chosen.remove(j)
    return sorted(chosen)
