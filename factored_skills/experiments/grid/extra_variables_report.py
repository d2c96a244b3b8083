"""The outputs of `grid redundant` and `grid noisy` (§4.5), and the two experiments' spec.

Outputs in ``--out``: ``summary.json`` (total reward per method per N with mean and std, all metrics, the
training domains' total reward per task, φ consensus, the share of φ holding added variables, DOORMAX's
budget and unlearnable attributes per variant, findings), ``curves.npz`` (every curve behind every point, described by
its ``curves_readme``; the training-domain curves too), ``factored_sets.json`` (per seed, N and task count),
``total_reward_vs_n.png`` (Fig. 4.9 / 4.10, std bars) and ``learning_curves_n<N>.png`` (Appendix C: every
method at one N).
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Mapping, Sequence
from functools import partial
from pathlib import Path

import numpy as np

from factored_skills.experiments.args import config_of
from factored_skills.experiments.grid.doormax_report import LABELS as DOORMAX_LABELS
from factored_skills.experiments.grid.doormax_report import (
    doormax_summary,
    mark_imputed,
    mark_imputed_findings,
    measured_of,
)
from factored_skills.experiments.grid.doormax_runs import DOORMAX_VARIANTS
from factored_skills.experiments.grid.extra_variable_domains import Kind, seed_layouts
from factored_skills.experiments.grid.extra_variables import (
    AddedRun,
    AddedVariablesArgs,
    assemble,
    run_unit,
    units,
)
from factored_skills.experiments.grid.layouts import layout_record
from factored_skills.experiments.method_tables import STYLES, consensus_of, method_labels
from factored_skills.experiments.outputs import Outputs, findings_lines, phi_lines, table_lines
from factored_skills.experiments.phi_controls import per_n_control_findings
from factored_skills.experiments.phi_recovery import recovery_of
from factored_skills.experiments.plumbing import curve_summary
from factored_skills.experiments.primary import Primary
from factored_skills.experiments.spec import Experiment, Stage
from factoring import methods as registry
from factoring.diagnostics import merge_profiles
from factoring.methods import BASELINES
from factoring.plots import plot_learning_curves, plot_metric_versus
from factoring.statistics import RULE, equivalent, paired_claim
from factoring.sweep import Unit

__all__ = ["experiment", "findings", "report", "summarise_runs"]


def methods(variants: Sequence[str] = tuple(DOORMAX_VARIANTS)) -> tuple[str, ...]:
    """Table order: the learned φ, the baselines, the DOORMAX ``variants`` run (this experiment's own),
    then every other registered method (:mod:`factoring.methods`)."""
    baselines = [m.name for m in BASELINES]
    others = [m.name for m in registry.applicable(registry.compared()) if m.name not in baselines]
    return ("factored", *baselines, *variants, *others)


def _methods_of(runs: Sequence[AddedRun]) -> tuple[str, ...]:
    """:func:`methods` with the DOORMAX variants the runs made."""
    return methods(tuple(runs[0].doormax_measured))


def labels() -> dict[str, str]:
    """Plot label of every method of :func:`methods`."""
    return {
        "factored": "factored options",
        **method_labels(),
        **DOORMAX_LABELS,
    }


PLOT_STYLES = {
    **STYLES,
    "factored options": {"color": "tab:blue"},
    DOORMAX_LABELS["doormax"]: {"color": "tab:red"},
    DOORMAX_LABELS["doormax_added_in"]: {"color": "tab:pink"},
}


def _curves(runs: Sequence[AddedRun]) -> dict[str, np.ndarray]:
    """Method -> ``(seeds, N values, episodes)``; factored after the last training task."""
    curves = {"factored": np.stack([r.factored for r in runs])}
    for name in _methods_of(runs)[1:]:
        curves[name] = np.stack([r.baselines[name] for r in runs])
    return curves


HOLD_MARGIN = 0.10
"""'Flat' / 'holds': the total reward at the largest N stays within 10 % of the smallest N's."""


def _trend(totals: np.ndarray, ns: Sequence[int], first: int, last: int) -> dict[str, object]:
    """One method's total reward at N = ``last`` against N = ``first``, paired over seeds: does it fall
    (CI of the difference below 0), does it hold (CI within ±10 % of the N = ``first`` mean)?"""
    a, b = totals[:, ns.index(last)], totals[:, ns.index(first)]
    margin = HOLD_MARGIN * abs(float(b.mean()))
    return {
        "falls": paired_claim(a, b, "less"),
        "holds": equivalent(a, b, margin),
        f"total_reward_n{first}": float(b.mean()),
        f"total_reward_n{last}": float(a.mean()),
        "relative_change": float((a.mean() - b.mean()) / abs(b.mean())) if b.mean() else float("nan"),
    }


def findings(
    kind: Kind, totals: Mapping[str, np.ndarray], ns: Sequence[int], top_level: str = "full"
) -> dict:
    """The dissertation's findings for ``kind`` by the rule of :mod:`factoring.statistics`; ``totals`` maps a
    method to its per-seed total rewards ``(seeds, N values)``. With the ``abstraction`` top level, also the
    claim that reading is for: factored options hold while Q-learning and unfactored options
    fall."""
    ns = list(ns)
    first, last = ns[0], ns[-1]
    trend = {method: _trend(totals[method], ns, first, last) for method in totals}
    if first == 0 and len(ns) > 2:  # the same test among domains that all have added variables
        for method in totals:
            trend[method]["among_n_above_0"] = _trend(totals[method], ns, ns[1], last)

    def falls(method: str) -> bool:
        return bool(trend[method]["falls"]["reproduced"])

    if kind == "redundant":
        best = {
            str(n): {
                other: paired_claim(totals["doormax"][:, i], totals[other][:, i], "greater")
                for other in ("factored", "perfect", "none", "unfactored")
            }
            for i, n in enumerate(ns)
        }
        result = {
            "doormax_best": {
                "reproduced": all(c["reproduced"] for per_n in best.values() for c in per_n.values()),
                "doormax_minus_each_method_per_n": best,
            },
            "factored_flat_as_n_grows": {
                "reproduced": trend["factored"]["holds"]["reproduced"],
                **trend["factored"],
            },
            "unfactored_and_q_learning_fall": {
                "reproduced": falls("unfactored") and falls("none"),
                "unfactored": trend["unfactored"],
                "none": trend["none"],
            },
        }
    else:
        result = {
            "factored_holds": {"reproduced": trend["factored"]["holds"]["reproduced"], **trend["factored"]},
            "doormax_unfactored_and_q_learning_fall": {  # the DOORMAX that is given the noise, as §4.5's
                "reproduced": all(falls(m) for m in ("doormax_added_in", "unfactored", "none")),
                **{m: trend[m] for m in ("doormax_added_in", "unfactored", "none")},
            },
        }
    if top_level == "abstraction":
        result["abstraction_factored_holds_while_none_and_unfactored_fall"] = {
            "reproduced": trend["factored"]["holds"]["reproduced"] and falls("none") and falls("unfactored"),
            "factored_holds": trend["factored"]["holds"]["reproduced"],
            "none_falls": falls("none"),
            "unfactored_falls": falls("unfactored"),
            "claim": "the factored options over the abstraction they imply hold their total reward as N grows "
            "while Q-learning without options and unfactored options (full observation) fall",
        }
    result["criterion"] = (
        f"'falls': total reward at N={last} below N={first}, paired over seeds, the 95 % t interval of the "
        f"difference below 0; 'flat' / 'holds': the whole CI within ±{HOLD_MARGIN:.0%} of the N={first} mean; "
        "'among_n_above_0' applies the same tests from the smallest N > 0"
    )
    result["learned_phi_controls"] = per_n_control_findings(totals, ns)
    result["rule"] = RULE
    result["trend_per_method"] = trend
    return result


def _added_share(runs: Sequence[AddedRun], i: int, prefix: str, raw: bool) -> dict[str, float]:
    """Over (seed, option) after the last task: how often φ holds an added variable, and how many."""
    holds, counts = [], []
    for run in runs:
        sets = (run.raw_factored_sets if raw else run.factored_sets)[i][-1]
        for phi in sets.values():
            added = [v for v in phi if v.startswith(prefix) and v[len(prefix) :].isdigit()]
            holds.append(bool(added))
            counts.append(len(added))
    return {
        "fraction_of_phi_with_added": float(np.mean(holds)) if holds else float("nan"),
        "mean_added_in_phi": float(np.mean(counts)) if counts else float("nan"),
        "cases": len(holds),
    }


def summarise_runs(kind: Kind, args: AddedVariablesArgs, runs: Sequence[AddedRun]) -> dict:
    """The ``summary.json`` document (see the module docstring)."""
    ns = args.ns
    n_max = args.n_train
    curves = _curves(runs)
    none = curves["none"]
    table: dict[str, dict[str, dict[str, dict[str, float]]]] = {}
    for method in _methods_of(runs):
        table[method] = {
            str(n): curve_summary(curves[method][:, i], none[:, i], args.threshold) for i, n in enumerate(ns)
        }
    total = {m: {n: per_n[n]["total_reward"] for n in per_n} for m, per_n in table.items()}
    training = np.stack([r.training for r in runs])  # (seeds, N, tasks, training episodes)
    per_task = {
        str(n): {
            str(t + 1): {
                "mean": float(training[:, i, t].sum(axis=-1).mean()),
                "std": float(training[:, i, t].sum(axis=-1).std()),
            }
            for t in range(n_max)
        }
        for i, n in enumerate(ns)
    }
    prefix = "wallDist" if kind == "redundant" else "noise"
    mark_imputed(table, runs, args)
    doormax = doormax_summary(args, runs)
    found = findings(kind, {m: c.sum(axis=-1) for m, c in curves.items()}, ns, args.top_level)
    mark_imputed_findings(found, doormax)
    return {
        "experiment": f"grid {kind}",
        "dissertation": "section 4.5, "
        + ("Fig. 4.9" if kind == "redundant" else "Fig. 4.10")
        + ", Appendix C",
        "args": config_of(args),
        "seeds": [r.seed for r in runs],
        "n_values": list(ns),
        "n_tasks": n_max,
        "added_variables": f"{prefix}1..N",
        "total_reward": total,
        "total_reward_readme": (
            "area under the learning curve (sum of episode rewards over all episodes), mean and std over "
            f"seeds; each seed's curve is the mean over its {args.n_test} test domains; factored = "
            f"after {n_max} training tasks"
        ),
        "methods": table,
        "training_domain_total_reward_per_task": per_task,
        "factored_sets": {
            str(n): consensus_of([r.factored_sets[i][-1] for r in runs]) for i, n in enumerate(ns)
        },
        "added_variables_in_phi": {
            str(n): {
                "algorithm_1": _added_share(runs, i, prefix, raw=True),
                "after_grouping": _added_share(runs, i, prefix, raw=False),
            }
            for i, n in enumerate(ns)
        },
        "skipped_test_options": {
            str(n): dict(sum((Counter(r.skipped[i]) for r in runs), Counter())) for i, n in enumerate(ns)
        },
        "option_diagnostics": {
            str(n): merge_profiles(r.diagnostics[i] for r in runs) for i, n in enumerate(ns)
        },
        "phi_recovery_after_grouping": {
            str(n): {str(t + 1): recovery_of([r.phi_scores[i][t] for r in runs]) for t in range(n_max)}
            for i, n in enumerate(ns)
        },
        "stuck_executions_per_seed": {
            str(n): float(np.mean([r.stuck[i] for r in runs])) for i, n in enumerate(ns)
        },
        "doormax": doormax,
        "findings": found,
    }


def _plots(kind: Kind, args: AddedVariablesArgs, runs: Sequence[AddedRun], summary: dict, out) -> list:
    """Fig. 4.9 / 4.10 (total reward against N) and every method's learning curves at each N, drawn later."""
    LABELS = labels()  # noqa: N806 - read like the module constant it was
    ns = args.ns
    what = "redundant" if kind == "redundant" else "noisy"
    figure_no = "4.9" if kind == "redundant" else "4.10"
    total = summary["total_reward"]
    series = {
        LABELS[m]: ([total[m][str(n)]["mean"] for n in ns], [total[m][str(n)]["std"] for n in ns])
        for m in _methods_of(runs)
    }
    figures = [
        lambda: plot_metric_versus(
            list(ns),
            series,
            out / "total_reward_vs_n.png",
            f"total reward vs {what} variables (Fig. {figure_no}; {len(runs)} seeds, ±1 std)",
            f"number of {what} variables N",
            "total reward (area under the curve)",
        )
    ]
    curves = _curves(runs)
    measured = {variant: measured_of(runs, variant) for variant in runs[0].doormax_measured}
    for i, n in enumerate(ns):
        dashed = {}  # a DOORMAX variant's label -> its curve, marked where it was filled
        for variant in measured:
            shown = int(measured[variant][:, i].min())
            label = LABELS[variant]
            if shown < args.episodes:
                label += f": {shown}+ episode{'s' * (shown > 1)} run, rest filled (dashed)"
            dashed[label] = (variant, shown < args.episodes)
        labelled = {
            f"{LABELS['factored']} ({args.n_train} tasks)": curves["factored"][:, i],
            **{LABELS[m.name]: curves[m.name][:, i] for m in registry.applicable(registry.compared())},
            **{label: curves[variant][:, i] for label, (variant, _) in dashed.items()},
        }
        styles = {
            **PLOT_STYLES,
            f"{LABELS['factored']} ({args.n_train} tasks)": PLOT_STYLES["factored options"],
            **{
                label: {**PLOT_STYLES[LABELS[variant]], **({"linestyle": "--"} if filled else {})}
                for label, (variant, filled) in dashed.items()
            },
        }
        title = f"grid {kind}, N = {n} {what} variables ({len(runs)} seeds)"
        path = out / f"learning_curves_n{n}.png"
        figures.append(lambda c=labelled, p=path, t=title, s=styles: plot_learning_curves(c, p, t, styles=s))
    return figures


def report(kind: Kind, args: AddedVariablesArgs, results: Mapping[Unit, object], out: Path) -> Outputs:
    """The outputs (module docstring) from the units' results."""
    runs = [assemble(kind, args, results, seed) for seed in range(args.seeds)]
    ns = args.ns
    summary = summarise_runs(kind, args, runs)
    factored_sets = {
        str(run.seed): {
            "train_layouts": run.train_layouts,
            "test_layouts": run.test_layouts,
            "train_colours": run.train_colours,
            **{
                f"N={n}": {
                    "after_tasks": {str(t + 1): s for t, s in enumerate(run.factored_sets[i])},
                    "algorithm_1_before_grouping": {
                        str(t + 1): s for t, s in enumerate(run.raw_factored_sets[i])
                    },
                }
                for i, n in enumerate(ns)
            },
        }
        for run in runs
    }
    lines = [
        f"grid {kind}: {args.seeds} seeds x N in {list(ns)}, {args.n_train} training x "
        f"{args.n_test} test domains, {args.view_size}x{args.view_size} view, {args.episodes} episodes "
        f"of at most {args.max_steps} steps",
        "\ntotal reward (area under the curve), mean ± std over seeds; N = number of added variables:",
        *table_lines(summary["methods"], ns, column="N", methods=_methods_of(runs)),
    ]
    compact = ("v", "wallDist", "noise")
    for i, n in enumerate(ns):
        title = f"\nN = {n}: phi after {args.n_train} task(s), seed 0 (Algorithm 1 -> after grouping):"
        lines += phi_lines(
            title, runs[0].factored_sets[i][-1], before=runs[0].raw_factored_sets[i][-1], compact=compact
        )
    for variant in runs[0].doormax_measured:
        measured = summary["doormax"][variant]["measured_episodes"]
        lines.append(
            f"\n{variant}: episodes run per test domain of {args.episodes} (rest of the curve filled): "
            + ", ".join(f"N={n}: {measured[str(n)]['min']}..{measured[str(n)]['max']}" for n in ns)
        )
    return Outputs(
        summary=summary,
        factored_sets=factored_sets,
        curves={
            **_curves(runs),
            "training": np.stack([r.training for r in runs]),
            **{f"{v}_measured_episodes": measured_of(runs, v) for v in runs[0].doormax_measured},
            "n_values": np.array(ns),
            "seeds": np.array([r.seed for r in runs]),
        },
        curves_readme="factored (after the last training task), every other method, doormax and doormax_added_in: "
        "(seeds, N values, episodes), each averaged over the seed's test domains; training: (seeds, N values, "
        "training tasks, training episodes), the curves in the training domains; <variant>_measured_episodes: "
        "(seeds, N values, test domains), the episodes that DOORMAX variant actually ran (later episodes of its "
        "curve are filled, see summary.json)",
        figures=_plots(kind, args, runs, summary, out),
        lines=lines + findings_lines(summary["findings"], skip=("trend_per_method",)),
    )


def _payload(
    kind: Kind, args: AddedVariablesArgs, earlier: Mapping[Unit, object]
) -> tuple[Kind, AddedVariablesArgs]:
    return kind, args


def experiment(
    kind: Kind, presets: Mapping[str, Mapping[str, object]], primary: Sequence[Primary] = ()
) -> Experiment:
    """The spec of `grid redundant` or `grid noisy`, with its declared ``primary`` findings."""
    return Experiment(
        name=f"grid {kind}",
        args=AddedVariablesArgs,
        presets=presets,
        stages=[Stage(f"grid {kind}", partial(units, kind), run_unit, partial(_payload, kind))],
        report=partial(report, kind),
        check=partial(seed_layouts, seed=0),
        layouts=layout_record,
        primary=primary,
    )
