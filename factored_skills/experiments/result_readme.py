"""What every key of ``summary.json`` and ``factored_sets.json`` means: the ``readme`` entry of each.

A result file should explain itself to someone who never read the code (as ``curves.npz`` does with its
``curves_readme``). :func:`readme_for` picks, from one shared dictionary, the definitions of the keys a
document actually holds — its top-level keys, and every metric and term found further down — so each
experiment's files carry the definitions they need and no others. A top-level key without a
definition is an omission a test catches (``tests/factored_skills/test_result_readme.py``).
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from typing import Any, Literal

from factoring.methods import glossary

__all__ = ["DEFINITIONS", "FACTORED_SETS_DEFINITIONS", "readme_for", "undefined_keys"]


def _methods_text() -> str:
    """The glossary of the compared methods, read from the registry when a readme is written (so a method
    registered at run time is defined too)."""
    return (
        "; ".join(f"{name} = {text.rstrip('.')}" for name, text in glossary().items())
        + "; doormax = DOORMAX's OO-MDP learner (grid redundant / noisy). Methods evaluated once per seed do not "
        "depend on n: their numbers are repeated under every n so that every method is read the same way; the "
        "controls matched to the learned phi (random_matched) are evaluated after every n"
    )


_METHODS_HEAD = (
    "methods[method][n][metric] = {mean, std} over seeds, for n = number of training tasks seen "
    "(in grid redundant / noisy: N added variables). "
)
_PHI = (
    "phi, the factored state set of an option: the names of the state variables it depends on, read off "
    "the per-variable decision trees (Algorithm 1) and grouped (Algorithm 2)"
)

#: Top-level keys of ``summary.json`` (and the terms inside them), metrics, and finding terms.
DEFINITIONS: dict[str, str] = {
    # -- top level ------------------------------------------------------------------------------------
    "experiment": "the command that wrote this file: factored-skills <experiment>",
    "dissertation": "the section and figures of the dissertation this experiment reproduces",
    "args": "every setting of the run (defaults, then --preset, then --config, then flags); the result "
    "store's manifest.json records the same with its checksum",
    "seeds": "at the top level: the seed numbers run (seed i draws its own domains and random numbers). "
    "Inside a factored_sets or algorithm_1_sets entry: how many of the seeds that learned the option "
    "found exactly most_common (out of 'of')",
    "n_tasks": "the numbers n of training tasks (training domains; training kitchens in the kitchen run) "
    "after which the test domains were evaluated: the keys n of methods and factored_sets. In grid "
    "redundant / noisy: the number of training tasks phi is learned from",
    "n_values": "the numbers N of added variables compared: the keys N of methods and total_reward",
    "added_variables": "the names of the added variables, <prefix>1..N (wallDist: Manhattan distances to "
    "wall cells fixed per domain; noise: Normal(10, 10) resampled every step)",
    "methods": _METHODS_HEAD + _methods_text(),
    "factored_sets": "factored_sets[n][option] = {most_common, seeds, of}: the most common " + _PHI + ", "
    "after n training tasks, over the seeds that learned the option (grid grouping / gridsize: one such "
    "table per setting; grid redundant / noisy: per N). This is phi after grouping, what the factored "
    "options use",
    "algorithm_1_sets": "the same as factored_sets but straight from Algorithm 1, before Algorithm 2 "
    "grouped the variables",
    "findings": "each claim of the dissertation this experiment tests: reproduced (true / false, by the "
    "rule in note) and the numbers behind it",
    "stuck": "at the top level: stuck[n][option], how the transferred options' executions in the test "
    "kitchens ended, summed over seeds, test kitchens and starts (see executions, terminated, episode_end, "
    "truncated, unknown_state, loop). Inside it: the executions that ended by a stuck rule (unknown_state "
    "+ loop)",
    "portable_targets": "kitchen with --policy-inputs portable: per number of training kitchens, per "
    "option, the most common (over seeds) objects its effects name, found from the logged executions (the "
    "value each effect variable most often takes at the end, and the objects that value names in that "
    "kitchen); the option's policy also reads those objects' visible, distance and bearing",
    "stuck_rate": "the share of an option's executions in the test domains that ended by a stuck rule "
    "(unknown_state or loop); at the top level stuck_rate[n][option], rounded to 4 digits",
    "stuck_executions_per_task": "per number of training tasks (1, 2, ...), the mean over seeds of the "
    "factored options' executions in the test domains that ended by a stuck rule (unknown_state or loop)",
    "stuck_executions_per_seed": "per N, the mean over seeds of the factored options' executions in the "
    "test domains that ended by a stuck rule (unknown_state or loop)",
    "skipped_test_options": "per n (kitchen) or N (grid redundant / noisy): the options that were not "
    "tested, and why (no phi learned, empty phi, variables missing in the test domain), with counts",
    "skipped_test_options_per_task": "per number of training tasks (1, 2, ...): why test options got no "
    "factored version, counted over seeds and test domains",
    "training_stops": "training_stops[seed][kitchen][option]: how the options' executions ended while the "
    "training kitchens were explored (own options never get stuck)",
    "option_diagnostics": "per number of training tasks (or per N), per tested option, summed over seeds "
    "and test domains: its executions by how they ended (terminated at beta, episode_end, truncated, "
    "unknown_state, loop), completed (terminated + episode_end), stuck (unknown_state + loop), "
    "completion_rate = completed / executions, stuck_rate, and initiation_precision = completes_from / "
    "initiable_states (of the latent states where it may start, those from which it completes; from the "
    "tabulated test domain, no learning)",
    "phi_recovery": "the phi-recovery curve: per number of training tasks, per option and averaged over "
    "options (mean_over_options), phi's precision / recall / f1 against the option's ground-truth effects "
    "and against effects + preconditions (relevant), and where computed against the policy truth (policy: "
    "the fewest variables whose projection keeps the option's actions and completion), each as mean and "
    "95 % t interval over seeds; for Algorithm 1's phi (algorithm_1) and phi after grouping (after_grouping)",
    "policy_truth": "per seed, per option: the policy truth of phi (factoring.policy_truth) in the source "
    "kitchen and the seed's test kitchens together, which the oracle uses and phi is scored against",
    "phi_recovery_after_grouping": "per N, per number of training tasks: phi after grouping scored as in "
    "phi_recovery",
    "binding": "kitchen cross-task with object-class variables: the binding learned from the logged executions "
    "(factoring.binding) in seed 0's first test kitchen: which target option each source option became and the "
    "object and receptacle classes it acts on",
    "bindings": "kitchen cross-task with object-class variables: each distinct binding learned in a test kitchen "
    "(binding), with the units (seed/test kitchen) it was learned in; one entry when every kitchen agrees",
    "roles": "kitchen cross-task: how the source task's skills were carried to the target task by role "
    "(kitchen_sim.tasks.roles): skills (source name -> target name; pick-up -> pick-up, place -> place), "
    "types (object and receptacle types that trade places when variables are renamed, e.g. Pan <-> Mug) "
    "and receptacle_codes (parentReceptacle type codes that trade places, e.g. 1 StoveBurner <-> 2 Sink)",
    "state_counts": "the number of reachable discrete states of every kitchen the run tabulated",
    "video": "the learned agent filmed in seed 0's first test kitchen: paths relative to the output folder, "
    "the start pose (x, y, rotation; rotation 0 = north, 1 = east, 2 = south, 3 = west), steps taken, the "
    "shortest possible, reward and whether the goal was reached",
    "total_reward": "total_reward[method][N] = {mean, std}: the area under the learning curve after the "
    "last training task (see total_reward_readme); as a metric: the sum of the episode rewards of a "
    "learning curve (area under the curve, one unit per episode)",
    "total_reward_readme": "how total_reward was computed",
    "training_domain_total_reward_per_task": "[N][task] = {mean, std}: total reward of the exploration runs "
    "in each training domain, over seeds",
    "added_variables_in_phi": "[N] = {algorithm_1, after_grouping}: how often an added variable entered "
    "phi (fraction_of_phi_with_added, mean_added_in_phi, over cases = (seed, option) pairs)",
    "doormax": "DOORMAX's run: steps cap per noisy test domain, episodes actually measured, whether the "
    "rest of a curve was filled (fill_rule), mean steps per test domain, whether one run served every N, "
    "and the test domains whose dynamics it declared unlearnable",
    # -- metrics: methods[method][n][metric] (Taylor & Stone 2009; larger is better) ---------------------
    "jumpstart": "mean reward of the first 10 episodes minus the same for no options (none) of the same "
    "seed: > 0 means the method starts better",
    "asymptotic": "mean reward of the last 10 episodes (absolute; compare methods directly)",
    "transfer_ratio": "(AUC_method - AUC_none) / |AUC_none| per seed, AUC = total reward: +0.5 means the "
    "method gained half of the no-options area; 0 no change. The dissertation's eq. 2.3 divides by "
    "AUC_none; its magnitude keeps the sign right when rewards are negative",
    "time_to_threshold": "first episode (0-based) at which the rolling mean (window 10) of the curve reaches "
    "args.threshold; a curve that never does gets its length (see reached_threshold)",
    "reached_threshold": "the share of seeds whose curve reached args.threshold (1 = every seed)",
    "mean": "mean over seeds (each seed's curve is first averaged over its test domains and starts)",
    "std": "standard deviation over seeds (population: numpy's default, ddof = 0)",
    # -- terms inside factored_sets, findings and stuck -----------------------------------------------
    "most_common": "the phi most seeds found, as a sorted list of variable names",
    "of": "how many seeds learned the option at all (the denominator of seeds)",
    "reproduced": "whether the claim holds by the rule stated in the finding's note",
    "note": "how the finding is judged",
    "role": "primary (declared in the experiment's spec before the run, and this run is its primary reading) "
    "or exploratory (not declared, or declared but run at another reading: see why_exploratory)",
    "why_exploratory": "why a finding is exploratory: not declared before the run, or the settings where this "
    "run departs from the declared primary reading",
    "declared": "the finding as declared before the run: claim, test, preset and settings of its primary "
    "reading, and the equivalence margin where it has one",
    "test_layouts": "in a finding: how its test layouts enter (drawn per seed from the fixed held-out pool, "
    "or fixed files); in factored_sets: the test layouts evaluated",
    "p_value": "the one-sided paired t test's p-value of the claim (a finding of several claims that must all "
    "hold: the largest of theirs; an equivalence: the larger of its two one-sided tests)",
    "p_holm": "the p-value Holm-adjusted over the experiment's declared findings (family); the verdict of a "
    "declared finding is reproduced when p_holm <= 0.025",
    "family": "how many declared findings the Holm correction was over",
    "reproduced_unadjusted": "the verdict of the finding's own 95 % interval, before the Holm correction",
    "verdict_unadjusted": "yes / no / too few seeds, before the Holm correction",
    "verdict": "yes / no / too few seeds (fewer seeds than the rule needs: no claim either way)",
    "threshold": "the share of the gap a gap-closed claim must close (declared with the finding)",
    "gap_closed": "(AUC_factored - AUC_none) / (AUC_perfect - AUC_none) on the means: 0 = no better than no "
    "options, 1 = as good as the perfect options; null when there is no gap to close",
    "learned_phi_beats_random_phi": "the learned phi against a random phi of the same size per option at the "
    "same number of training tasks (random_matched), paired by seed, after 1 task and after the last",
    "learned_phi_beats_all_variables": "the learned phi against phi = every variable (all_variables), paired "
    "by seed, after 1 task and after the last",
    "gap_closed_to_oracle": "per n, (AUC_factored - AUC_none) / (AUC_oracle - AUC_none) on the means: 0 = no "
    "better than no options, 1 = as good as the ground truth's phi; null when oracle and none tie",
    "learned_phi_vs_hand_frame": "the learned phi against the hand-given agent space used as phi without "
    "learning (hand_frame), paired by seed, after 1 task and after the last (per setting where there are several)",
    "learned_phi_controls": "the learned phi against its controls (learned_phi_beats_random_phi, "
    "learned_phi_beats_all_variables, learned_phi_vs_hand_frame, gap_closed_to_oracle), per setting",
    "factored_auc": "total reward (AUC) of the factored options, mean over seeds",
    "none_auc": "total reward (AUC) with no options, mean over seeds",
    "perfect_auc": "total reward (AUC) with the perfect options, mean over seeds",
    "auc_gain_over_none": "per n, the mean over seeds of AUC_factored - AUC_none (paired: same seed, same "
    "test domains and random numbers)",
    "auc_gain_standard_error": "the standard error of auc_gain_over_none over seeds",
    "start": "a start pose (x, y, rotation): grid cell, and rotation 0 = north, 1 = east, 2 = south, 3 = west",
    "executions": "option executions counted",
    "terminated": "executions that reached the option's termination set (the subgoal)",
    "episode_end": "executions during which the episode ended (the goal was reached)",
    "truncated": "executions cut off by the episode's step cap",
    "unknown_state": "stuck: the option's policy had no action for the (projected) state it met",
    "loop": "stuck: the execution revisited a state, so it would cycle for ever",
}

#: Keys of ``factored_sets.json``: one entry per seed (or per setting, then per seed).
FACTORED_SETS_DEFINITIONS: dict[str, str] = {
    "<seed>": "each numbered key is a seed: the domains it drew and the " + _PHI + ", after every number of "
    "training tasks. Grid grouping / gridsize: one such table per setting (t, view size); grid redundant / "
    "noisy: per N",
    "after_tasks": "after_tasks[n][option]: phi after n training tasks, after grouping (what the factored "
    "options use)",
    "after_layouts": "after_layouts[n][option]: phi after n training kitchens, after grouping (what the "
    "transferred options use)",
    "algorithm_1_before_grouping": "the same, straight from Algorithm 1, before Algorithm 2 grouped it",
    "train_colours": "per training domain, the colours of its two key-door pairs (first, second)",
    "test_colours": "per test domain, the colours of its two key-door pairs",
    "train_layouts": "the training layouts, in the order they were explored (grid: index in the suite; "
    "kitchen: split/index of the stored kitchens; the file's path for layouts given as files)",
    "test_layouts": "the test layouts evaluated (the same kinds of names)",
    "test_starts": "per test kitchen, the start poses learned from (positions in its list of start states)",
    "train_log_sizes": "per training kitchen, the option executions (s, o, s') logged there",
    "tree_node_counts": "per training kitchen, the node count of the drawn variables' decision trees",
    "N=<n>": "the entry for n added variables (grid redundant / noisy)",
}


def _walk_keys(document: Any, depth: int = 0) -> Iterator[str]:
    """Every mapping key below the top level (``args`` holds setting names, defined by ``--help``)."""
    if isinstance(document, Mapping):
        for key, value in document.items():
            if depth > 0:
                yield str(key)
            if not (depth == 0 and key in ("args", "readme")):
                yield from _walk_keys(value, depth + 1)
    elif isinstance(document, list):
        for value in document:
            yield from _walk_keys(value, depth + 1)


def undefined_keys(document: Mapping[str, Any], kind: Literal["summary", "factored_sets"]) -> list[str]:
    """Top-level keys of ``document`` that :func:`readme_for` has no definition for."""
    if kind == "factored_sets":
        return []  # numbered seeds and setting labels: defined by "<seed>"
    return sorted(str(k) for k in document if k not in DEFINITIONS and k != "readme")


def readme_for(document: Mapping[str, Any], kind: Literal["summary", "factored_sets"]) -> dict[str, str]:
    """The definitions of the keys ``document`` holds: top-level keys first, then the terms below them."""
    table = {**DEFINITIONS, "methods": _METHODS_HEAD + _methods_text()}
    if kind == "factored_sets":
        table = {**FACTORED_SETS_DEFINITIONS, **table}
    readme: dict[str, str] = {}
    if kind == "factored_sets":
        readme["<seed>"] = FACTORED_SETS_DEFINITIONS["<seed>"]
    top = [str(k) for k in document if k != "readme"]
    for key in [*top, *_walk_keys(document)]:
        if kind == "factored_sets" and key.startswith("N=") and key[2:].isdigit():
            key = "N=<n>"
        if key in table and key not in readme:
            readme[key] = table[key]
    return readme
