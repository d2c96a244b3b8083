"""The findings every transfer experiment states about learned φ against its controls.

The dissertation's central claim is that *learning* which variables each option depends on is what makes
skills transfer. A result about the learned φ stands only beside controls that isolate it
(:mod:`factoring.methods`): a random φ of the learned φ's size at the same number of training tasks, φ =
every variable, and the oracle's φ (the ground truth). From per-seed total rewards (areas under the
learning curves), by the rule of :mod:`factoring.statistics`:

- ``learned_phi_beats_random_phi``: learned − size-matched random φ, after 1 task and after the last;
- ``learned_phi_beats_all_variables``: learned − all variables, after 1 task and after the last;
- ``learned_phi_vs_hand_frame`` (where the reading has a hand-given agent space): learned − the frame's
  variables as φ without learning (``hand_frame``), after 1 task and after the last — what learning adds
  over the hand-given structure (the Konidaris–Barto comparison);
- ``gap_closed_to_oracle``: per number of tasks, (learned − none) / (oracle − none) on the means over seeds
  (0 = no better than primitives, 1 = as good as the ground truth; null where oracle and none tie).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from factoring.metrics import gap_closed
from factoring.statistics import paired_claim

__all__ = ["control_findings", "per_n_control_findings", "per_setting_finding"]


def control_findings(factored: np.ndarray, aucs: Mapping[str, np.ndarray]) -> dict[str, dict]:
    """The findings of the module docstring.

    ``factored`` is the learned φ's per-seed total reward ``(seeds, tasks)``; ``aucs`` maps a method's
    name to ``(seeds,)`` (evaluated once per seed) or ``(seeds, tasks)`` (matched to the learned φ). A
    control that did not run is left out of the findings.
    """
    n_tasks = factored.shape[1]
    counts = sorted({1, n_tasks})

    def at(name: str, n: int) -> np.ndarray:
        values = np.asarray(aucs[name], dtype=np.float64)
        return values[:, n - 1] if values.ndim == 2 else values

    found: dict[str, dict] = {}
    for finding, control in (
        ("learned_phi_beats_random_phi", "random_matched"),
        ("learned_phi_beats_all_variables", "all_variables"),
        ("learned_phi_vs_hand_frame", "hand_frame"),
    ):
        if control not in aucs:
            continue
        claims = {
            f"after_{n}_task{'s' * (n > 1)}": paired_claim(factored[:, n - 1], at(control, n), "greater")
            for n in counts
        }
        found[finding] = {
            "reproduced": all(claim["reproduced"] for claim in claims.values()),
            "claim": f"total reward of the learned phi > {control.replace('_', ' ')}, paired by seed",
            **claims,
        }
    if "oracle" in aucs and "none" in aucs:
        found["gap_closed_to_oracle"] = {
            str(n): gap_closed(factored[:, n - 1].mean(), at("none", n).mean(), at("oracle", n).mean())
            for n in range(1, n_tasks + 1)
        }
    return found


def per_n_control_findings(totals: Mapping[str, np.ndarray], ns: Sequence[int]) -> dict[str, dict]:
    """:func:`control_findings` at every number ``N`` of added variables, of experiments that evaluate the
    φ learned after the last training task only (grid redundant / noisy): ``totals`` maps a method
    (``factored`` included) to its per-seed total rewards ``(seeds, N values)``. Each finding's one
    comparison is the learned φ after the last task against the control (keyed ``after_last_task``;
    ``gap_closed_to_oracle`` under ``last``)."""
    found: dict[str, dict] = {}
    for i, n in enumerate(ns):
        one = control_findings(
            np.asarray(totals["factored"])[:, i : i + 1],
            {name: np.asarray(values)[:, i] for name, values in totals.items() if name != "factored"},
        )
        for finding in one.values():
            if "after_1_task" in finding:
                finding["after_last_task"] = finding.pop("after_1_task")
        if "gap_closed_to_oracle" in one:
            one["gap_closed_to_oracle"] = {"last": one["gap_closed_to_oracle"]["1"]}
        found[f"N={n}"] = one
    return found


def per_setting_finding(controls: Mapping[str, Mapping[str, dict]], name: str) -> dict | None:
    """The finding ``name`` of every setting's :func:`control_findings` (``controls``: setting -> findings)
    as one finding that holds when it holds in every setting, or None where no setting has it (a
    control that does not apply to the reading): the top-level form a declared primary finding needs."""
    found = {setting: dict(per[name]) for setting, per in controls.items() if name in per}
    if not found:
        return None
    return {"reproduced": all(f["reproduced"] for f in found.values()), **found}
