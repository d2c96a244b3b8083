"""`factored-skills grid noisy`: transfer as a domain fills with noisy variables (§4.5, Fig. 4.10).

Protocol: :mod:`factored_skills.experiments.grid.extra_variables` with *noisy* variables. Every domain's
observation is the global state, the 5 x 5 local view and ``noise1..N``, each a fresh draw from
Normal(10, 10) rounded to 2 decimals at every step, independent of the state. N in {0, 4, 8, 16, 32},
episode cap 1000, 10 seeds; methods factored (t = 50 % grouping, after 6 training tasks), perfect,
none, unfactored and DOORMAX both ways (``doormax``: its hand-made OO-MDP leaves the noise out, as it
does the redundant variables; ``doormax_added_in``: the noisy variables are Sensor objects of it). The
Q-tables of SMDP Q-learning are keyed by the full observation, noise included, on the fast
observation-keyed learner of :mod:`factoring.smdp_observed`.

Two budgets differ from the redundant experiment, both forced by the noise (the ``added_variables``
module docstring gives the measurements): DOORMAX given the noise runs at most 2000 environment steps per
noisy test domain (``--doormax-noisy-steps``; it explores at random there and rarely reaches the goal, so
that is about two 1000-step episodes, and the rest of its 500-episode curve is filled with their mean, which
every table says beside the number; ``N = 0`` and the noise-free OO-MDP run in full), and every
training domain is explored for 25 episodes instead of 500 (``--train-episodes``; the test domains keep
500), because the logs of random exploration in noisy domains make the tree refits take minutes.

Expected (§4.5): the factored options hold their performance; DOORMAX (given the noise, as the
dissertation's was), unfactored options and Q-learning without options fall.
"""

from __future__ import annotations

from factored_skills.experiments.grid.arguments import NOISY_PRESETS as PRESETS
from factored_skills.experiments.grid.extra_variables_report import HOLD_MARGIN, experiment
from factored_skills.experiments.primary import Primary

PRIMARY = (
    Primary(
        "factored_holds",
        "the factored options hold their total reward as noisy variables are added (§4.5)",
        "equivalence (two one-sided paired t tests) of total reward at the largest N against N = 0",
        margin=f"±{HOLD_MARGIN:.0%} of the N = 0 mean",
        parts=("holds",),
    ),
    Primary(
        "doormax_unfactored_and_q_learning_fall",
        "DOORMAX, unfactored options and Q-learning without options fall as noisy variables are added (§4.5)",
        "one-sided paired t over seeds, each: total reward at the largest N - at N = 0 < 0",
        parts=("doormax_added_in/falls", "unfactored/falls", "none/falls"),
    ),
)
"""The findings declared before the run (:mod:`factored_skills.experiments.primary`)."""

EXPERIMENT = experiment("noisy", PRESETS, PRIMARY)
