"""`factored-skills grid redundant`: transfer as a domain fills with redundant variables (§4.5, Fig. 4.9).

Protocol: :mod:`factored_skills.experiments.grid.extra_variables` with *redundant* variables. Every domain's
observation is the global state, the 5 x 5 local view and ``wallDist1..N``, the Manhattan distances from
the agent to ``N`` wall cells drawn once per domain (so the same name measures the distance to a different
wall in every domain) — deterministic functions of the agent's position, irrelevant to the task. N in
{0, 4, 8, 16, 32}, episode cap 1000, 10 seeds; methods factored (t = 50 % grouping, after 6 training
tasks), perfect, none, unfactored and DOORMAX both ways: ``doormax``, whose hand-made OO-MDP does not
describe the added variables (the finding's), and ``doormax_added_in``, with them as WallDistance objects.

Expected (§4.5): DOORMAX is best; the factored options stay flat as N grows; unfactored options and
Q-learning without options fall.

Outputs: see :mod:`factored_skills.experiments.grid.extra_variables_report` (``summary.json``, ``curves.npz``,
``factored_sets.json``, ``total_reward_vs_n.png``, ``learning_curves_n<N>.png``).
"""

from __future__ import annotations

from factored_skills.experiments.grid.arguments import REDUNDANT_PRESETS as PRESETS
from factored_skills.experiments.grid.extra_variables_report import HOLD_MARGIN, experiment
from factored_skills.experiments.primary import Primary

PRIMARY = (
    Primary(
        "factored_flat_as_n_grows",
        "the factored options' total reward stays flat as redundant variables are added (§4.5)",
        "equivalence (two one-sided paired t tests) of total reward at the largest N against N = 0",
        margin=f"±{HOLD_MARGIN:.0%} of the N = 0 mean",
        parts=("holds",),
    ),
    Primary(
        "unfactored_and_q_learning_fall",
        "unfactored options and Q-learning without options fall as redundant variables are added (§4.5)",
        "one-sided paired t over seeds, each: total reward at the largest N - at N = 0 < 0",
        parts=("unfactored/falls", "none/falls"),
    ),
    Primary(
        "doormax_best",
        "DOORMAX does best with redundant variables (§4.5)",
        "one-sided paired t over seeds, at every N, against every other method: DOORMAX - method > 0",
    ),
)
"""The findings declared before the run (:mod:`factored_skills.experiments.primary`)."""

EXPERIMENT = experiment("redundant", PRESETS, PRIMARY)
