"""`factored-skills grid grouping`: variable grouping in locally observable domains (§4.4.1, Fig. 4.6-4.8).

Protocol (per seed): the domains of the initial experiment, observed with the 5 x 5 egocentric view
``v1..v25`` appended to the global state. The four options are learned once, in the first training domain
(its optimal options). After each training domain the trees are refitted on all logs so far, Algorithm 1
gives φ, and Algorithm 2 groups it — handcrafted groups: agent (x, y, direction), one per key-door pair,
all vision cells — with threshold t = 1 variable or t = 50 % of the group. The factored options (the
first domain's options with I, β projected onto φ and their policies acting on the projected state) are
used in the next training domain and evaluated on the test domains (``--test-options own`` tests φ applied
to each test domain's own optimal options instead, §4.3's rule; the φ ablations follow the same setting). Each threshold runs its own loop;
baselines (perfect, none, unfactored) are shared. γ = 0.9, α = 0.15, ε = 0.05, 500 episodes of at most
500 steps, 20 seeds.

Expected (§4.4.1): t = 1 learns faster early (after 1 and 3 tasks); t = 50 % ends higher after 6.

Outputs in ``--out``: ``summary.json``, ``curves.npz``, ``factored_sets.json``, ``learning_curves_t1.png``
and ``learning_curves_t1_all.png`` (Fig. 4.6), ``learning_curves_half.png`` and
``learning_curves_half_all.png`` (Fig. 4.7), ``grouping_comparison.png`` (Fig. 4.8: 1, 3, 6 tasks, t = 1
dotted, t = 50 % solid) and ``tree_<variable>_after_<n>.png`` (t = 50 %, seed 0).
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import numpy as np

from factored_skills.experiments.grid.arguments import GroupingArgs
from factored_skills.experiments.grid.report import grid_figures, grid_outputs, grid_summary
from factored_skills.experiments.grid.transfer import GridSetting, GridUnits, grid_experiment, stacked
from factored_skills.experiments.method_tables import STYLES, method_table, tasks_shown
from factored_skills.experiments.outputs import Outputs, phi_lines
from factored_skills.experiments.phi_controls import control_findings, per_setting_finding
from factored_skills.experiments.phi_recovery import recovery_figure
from factored_skills.experiments.primary import Primary, learned_vs_hand_frame
from factoring.grouping import HALF_GROUP, ONE_VARIABLE, GroupThreshold
from factoring.metrics import asymptotic_performance
from factoring.plots import plot_learning_curves
from factoring.statistics import RULE, paired_claim
from factoring.sweep import Unit

EXPERIMENT_CODE = 441  # dissertation section 4.4.1
THRESHOLDS: dict[str, GroupThreshold] = {"t1": ONE_VARIABLE, "half": HALF_GROUP}
LABELS = {"t1": "factored t=1", "half": "factored t=50%"}


def settings(args: GroupingArgs) -> dict[str, GridSetting]:
    """One setting per threshold, run per seed beside each baseline (learned once per seed, in the same
    view): the local view, the first domain's options carried through training (``--explore``), and in the
    test domains the options ``--test-options`` names (the first domain's by default), as §4.4's factored
    options or portable ones (``--options``)."""
    return {
        key: GridSetting(
            args.view_size,
            args.exploration(),
            args.test_options,
            threshold,
            trees=key == "half",  # type: ignore[arg-type]
            portable=args.portable_setting(),
        )
        for key, threshold in THRESHOLDS.items()
    }


UNITS = GridUnits(EXPERIMENT_CODE, settings)


def findings(factored: Mapping[str, np.ndarray], baselines: Mapping[str, np.ndarray]) -> dict:
    """§4.4.1, by the rule of :mod:`factoring.statistics`: t = 1 learns faster early (higher AUC after 1
    and 3 tasks); t = 50 % ends higher (higher asymptotic performance after the last task)."""
    n_max = factored["t1"].shape[1]
    auc = {key: curves.sum(axis=2) for key, curves in factored.items()}
    final = {
        key: np.array([asymptotic_performance(curve) for curve in curves[:, -1]])
        for key, curves in factored.items()
    }
    early = [n for n in (1, 3) if n <= n_max]
    faster = {n: paired_claim(auc["t1"][:, n - 1], auc["half"][:, n - 1], "greater") for n in early}
    return {
        "t1_learns_faster_early": {
            "reproduced": all(claim["reproduced"] for claim in faster.values()),
            **{f"auc_t1_minus_half_after_{n}": claim for n, claim in faster.items()},
            **{f"auc_t1_after_{n}": float(auc["t1"][:, n - 1].mean()) for n in early},
            **{f"auc_half_after_{n}": float(auc["half"][:, n - 1].mean()) for n in early},
        },
        f"half_ends_higher_after_{n_max}": {
            **paired_claim(final["half"], final["t1"], "greater"),
            "claim": "asymptotic performance t=50% > t=1",
            "asymptotic_half": float(final["half"].mean()),
            "asymptotic_t1": float(final["t1"].mean()),
            "auc_half": float(auc["half"][:, -1].mean()),
            "auc_t1": float(auc["t1"][:, -1].mean()),
        },
        "factored_vs_none": {
            key: {
                **paired_claim(auc[key][:, -1], baselines["none"].sum(axis=1), "greater"),
                "claim": f"AUC {LABELS[key]} after {n_max} tasks > no options",
                "perfect_auc": float(baselines["perfect"].sum(axis=1).mean()),
            }
            for key in THRESHOLDS
        },
        "rule": RULE,
    }


def _comparison(out: Path, title: str, factored: Mapping[str, np.ndarray], shown: list[int]) -> Path:
    """Fig. 4.8: both thresholds after 1, 3, 6 tasks, t = 1 dotted, t = 50 % solid."""
    curves, styles = {}, dict(STYLES)
    for key, linestyle in (("t1", ":"), ("half", "-")):
        for n in shown:
            label = f"{LABELS[key]}, {n} task{'s' * (n > 1)}"
            curves[label] = factored[key][:, n - 1]
            styles[label] = {"linestyle": linestyle, "color": f"C{shown.index(n)}"}
    return plot_learning_curves(
        curves,
        out / "grouping_comparison.png",
        f"{title}: t=1 dotted, t=50% solid",
        shade=False,
        styles=styles,
    )


def report(args: GroupingArgs, results: Mapping[Unit, object], out: Path) -> Outputs:
    """The outputs of the module docstring from the units' results."""
    runs = UNITS.runs(args, results)
    n_max = args.n_train
    shown = tasks_shown(n_max)
    factored = {key: stacked(runs[key])[0] for key in THRESHOLDS}
    baselines = {name: c for name, c in stacked(runs["t1"])[1].items() if c.ndim == 2}
    # The controls matched to the learned φ differ by threshold (each has its own φ): one row per threshold.
    matched = {
        f"{name} {LABELS[key].removeprefix('factored ')}": c
        for key in THRESHOLDS
        for name, c in stacked(runs[key])[1].items()
        if c.ndim == 3
    }
    table = method_table(
        {**{LABELS[k]: v for k, v in factored.items()}, **matched}, baselines, args.threshold
    )
    found = findings(factored, baselines)
    per_seed = {name: c.sum(axis=-1) for name, c in baselines.items()}
    controls = {
        LABELS[key].removeprefix("factored "): control_findings(
            factored[key].sum(axis=-1),
            {**per_seed, **{n: c.sum(axis=-1) for n, c in stacked(runs[key])[1].items() if c.ndim == 3}},
        )
        for key in THRESHOLDS
    }
    hand = per_setting_finding(controls, "learned_phi_vs_hand_frame")
    found = {
        **{k: v for k, v in found.items() if k != "rule"},
        "learned_phi_controls": controls,
        **({"learned_phi_vs_hand_frame": hand} if hand else {}),
        "rule": found["rule"],
    }
    labelled = {LABELS[key]: runs[key] for key in THRESHOLDS}
    summary = grid_summary(args, EXPERIMENT.name, "section 4.4.1, Fig. 4.6-4.8", table, found, labelled)
    title = f"grid grouping, {args.view_size}x{args.view_size} view ({args.seeds} seeds)"
    figures = []
    for key in THRESHOLDS:
        figures += grid_figures(
            out,
            f"{title}: {LABELS[key]}",
            LABELS[key],
            factored[key],
            baselines,
            runs[key][0],
            curves_name=f"learning_curves_{key}",
            tree_note=f", {LABELS[key]}",
        )
    figures.append(lambda: _comparison(out, title, factored, shown))
    for key in THRESHOLDS:
        recovery = summary["phi_recovery"][LABELS[key]]["after_grouping"]
        figures.append(
            recovery_figure(out, f"phi_recovery_{key}", recovery, f"{title}: phi recovery, {LABELS[key]}")
        )
    lines = []
    for key in THRESHOLDS:
        run = runs[key][0]
        for n in sorted({1, n_max}):
            title_n = f"\n{LABELS[key]}: phi after {n} task(s), seed 0 (Algorithm 1 -> after grouping):"
            lines += phi_lines(title_n, run.factored_sets[n - 1], before=run.raw_factored_sets[n - 1])
    return grid_outputs(
        args,
        summary,
        labelled,
        f"{args.view_size}x{args.view_size} view, ",
        lines,
        curves={**{f"factored_{key}": curves for key, curves in factored.items()}, **baselines, **matched},
        curves_readme="factored_t1 / factored_half: (seeds, training tasks, episodes) for grouping thresholds t=1 "
        "and t=50%; perfect/none/unfactored: (seeds, episodes); averaged over each seed's test domains",
        figures=figures,
        out=out,
    )


PRIMARY = (
    Primary(
        "t1_learns_faster_early",
        "grouping with t = 1 learns faster early than t = 50 % (§4.4.1)",
        "one-sided paired t over seeds, after 1 and after 3 tasks: AUC t=1 - AUC t=50% > 0",
    ),
    Primary(
        "half_ends_higher_after_{n}",
        "grouping with t = 50 % ends higher than t = 1 (§4.4.1)",
        "one-sided paired t over seeds after the last task: asymptotic performance t=50% - t=1 > 0",
    ),
    learned_vs_hand_frame(),  # the chosen reading's portable options have the frame
)
"""The findings declared before the run (:mod:`factored_skills.experiments.primary`)."""

CHOSEN = {"options": "portable", "mapping": "role", "explore": "own"}
"""Chosen on validation layouts (the docs' ``tune grid grouping`` command): portable options with role
mapping, training domains after the first explored with their own options."""

EXPERIMENT = grid_experiment("grid grouping", GroupingArgs, UNITS, report, PRIMARY, CHOSEN)
