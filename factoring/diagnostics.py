"""Option diagnostics: does a transferred option do what it is for, and where can it start?

Two views of an option in a test domain:

- **how its executions ended** (from the learner's stop counts): an execution *completes* when it reaches
  its termination set β or ends the episode at the goal; it is *stuck* when it stops on a projected state
  its policy never saw or revisits a state (:mod:`factoring.stops`). ``completion_rate`` = completed /
  executions.
- **initiation precision** (from the tabulated domain alone, no learning): of the latent states where the
  option may start (its projected initiation set holds and its policy has an action), the fraction from
  which an execution completes. An option whose I* is right but whose π* cannot reach β has a low one.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence

import numpy as np

from factoring.domain import Domain
from factoring.execution import compiled_outcomes
from factoring.options import ExecutableOption
from factoring.stops import StopReason

__all__ = [
    "COMPLETED",
    "STUCK",
    "diagnose",
    "initiation_precision",
    "merge_profiles",
    "stop_profile",
    "with_totals",
]

COMPLETED = (StopReason.TERMINATED, StopReason.EPISODE_END)
STUCK = (StopReason.UNKNOWN_STATE, StopReason.LOOP)
COUNTS = frozenset(
    {reason.name.lower() for reason in StopReason}
    | {"executions", "completed", "stuck", "initiable_states", "completes_from"}
)


def stop_profile(names: Sequence[str], stop_counts: np.ndarray) -> dict[str, dict[str, int]]:
    """Per option: executions by stop reason, plus ``executions``, ``completed`` and ``stuck``.

    ``stop_counts`` is ``(options, stop reasons)``, as :class:`factoring.smdp.LearningResult` keeps it.
    """
    rows = np.atleast_2d(stop_counts)
    return {
        name: with_totals({r.name.lower(): int(row[r]) for r in StopReason}) for name, row in zip(names, rows)
    }


def with_totals(by_reason: Mapping[str, int]) -> dict[str, int]:
    """Counts by stop-reason name (``terminated``, ``loop``, ...) plus ``executions``, ``completed``, ``stuck``."""
    entry = {r.name.lower(): int(by_reason.get(r.name.lower(), 0)) for r in StopReason}
    entry["executions"] = sum(entry.values())
    entry["completed"] = sum(entry[r.name.lower()] for r in COMPLETED)
    entry["stuck"] = sum(entry[r.name.lower()] for r in STUCK)
    return entry


def initiation_precision(
    domain: Domain, options: Sequence[ExecutableOption], gamma: float
) -> dict[str, dict[str, int]]:
    """Per option: latent states where it may start, and from how many of those it completes.

    Empty for domains whose observations are not a function of the latent state (noisy variables).
    """
    observations = domain.observation_table()
    if observations is None or not options:
        return {}
    compiled, outcomes = compiled_outcomes(
        options, domain.variable_names, observations, domain.transition_table(), gamma
    )
    completes = np.isin(outcomes.reason, [int(r) for r in COMPLETED])
    result = {}
    for o, name in enumerate(compiled.names):
        available = compiled.available[o]
        result[name] = {
            "initiable_states": int(available.sum()),
            "completes_from": int((available & completes[o]).sum()),
        }
    return result


def merge_profiles(profiles: Iterable[Mapping[str, Mapping[str, int]]]) -> dict[str, dict[str, float]]:
    """Sum per-option counts over test domains and seeds; add ``completion_rate``, ``stuck_rate`` and
    ``initiation_precision`` where their denominators are known (NaN otherwise)."""
    totals: dict[str, dict[str, int]] = {}
    for profile in profiles:
        for name, counts in profile.items():
            entry = totals.setdefault(name, {})
            for key, value in counts.items():
                if key in COUNTS:  # rates are recomputed from the summed counts
                    entry[key] = entry.get(key, 0) + int(value)
    merged: dict[str, dict[str, float]] = {}
    for name, entry in sorted(totals.items()):
        out: dict[str, float] = dict(entry)
        executions = entry.get("executions", 0)
        if "executions" in entry:
            out["completion_rate"] = entry["completed"] / executions if executions else float("nan")
            out["stuck_rate"] = entry["stuck"] / executions if executions else float("nan")
        if "initiable_states" in entry:
            initiable = entry["initiable_states"]
            out["initiation_precision"] = entry["completes_from"] / initiable if initiable else float("nan")
        merged[name] = out
    return merged


def diagnose(
    domain: Domain, options: Sequence[ExecutableOption], stop_counts: np.ndarray, gamma: float
) -> dict[str, dict[str, int]]:
    """Both views of ``options`` in one test domain, as counts per option (merge with :func:`merge_profiles`)."""
    profile = stop_profile([o.name for o in options], stop_counts)
    for name, counts in initiation_precision(domain, options, gamma).items():
        profile.setdefault(name, {}).update(counts)
    return profile
