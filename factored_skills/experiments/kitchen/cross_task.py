"""`factored-skills kitchen cross-task`: one task's skills, factored, transferred to another task.

Not in the dissertation: §4.6's protocol (:mod:`factored_skills.experiments.kitchen.settings`) with the
training and the test kitchens running different tasks.

Protocol (per seed)
    The seed draws ``train_layouts`` training kitchens hosting the **source** task (its training pool:
    validation kitchens left out) and ``test_layouts`` held-out test kitchens hosting the **target** task
    (``--split validation``: the target's validation kitchens), and ``test_starts`` start poses in each.
    φ is learned on the source task exactly as in `kitchen run` — the source's skills explored, logged,
    the per-variable trees refitted, Algorithms 1 and 2 — after each training kitchen. The first
    training kitchen's source skills, factored with φ, are then carried to the target task (by the
    learned binding, or by role with ``--variables instance``) and learned with in the target's test kitchens (SMDP Q-learning from every start).

How source skills map to target skills (:mod:`factoring.binding`, the default ``--variables lifted``)
    By the binding learned from both tasks' option executions: a source skill is bound to the target skill
    whose effects, with the object's class written as a role, match best (``placePan``: the object leaves
    the hand and ends on its target → ``placeMug``), and the classes follow (``Pan`` → ``Mug``,
    ``StoveBurner`` → ``Sink``); φ's class-level variables are renamed so (``Pan.on.StoveBurner`` →
    ``Mug.on.Sink``). No table is written by hand. ``summary.json`` records the binding as ``binding``.

How source skills map to target skills with ``--variables instance`` (:mod:`kitchen_sim.tasks.roles`)
    By role: a pick-up skill becomes the target's pick-up skill, a place skill its place skill, an open
    skill its open skill (``pickupPan`` → ``pickupMug``, ``placePan`` → ``placeMug``); a target skill
    with no source counterpart (``openFridge`` from ``PanToStove``) is not offered. φ's variables are
    renamed by role — the source's object and receptacle types trade places with the target's
    (``Pan.visible`` → ``Mug.visible``, ``StoveBurner_1.visible`` → ``Sink.visible``), matched to the
    instances of the target kitchen — and ``parentReceptacle`` codes trade places likewise (burner ↔
    sink), so "the pan on a burner" becomes "the mug in the sink".

Baselines, from the same starts with the same random numbers
    ``perfect``: the target test kitchen's own optimal options (the target task's skills); ``none``: no
    options; ``unfactored``: the first training kitchen's source skills carried the same way without
    factoring (their full source state, renamed, read over the variables the target kitchen has);
    ``oracle`` / ``random``: φ replaced by the source kitchen's ground truth or random sets of its size,
    then carried the same way.

Outputs in ``--out`` (default ``results/kitchen_cross_task``)
    Those of `kitchen run` (``summary.json`` — with ``roles``, the mapping used — ``curves.npz``,
    ``factored_sets.json``, the figures, ``frames/``; ``manifest.json`` records both tasks' layout pools
    and excluded layouts).
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

from factored_skills.experiments.kitchen.arguments import CrossTaskArgs
from factored_skills.experiments.kitchen.run import kitchen_experiment, report
from factored_skills.experiments.outputs import Outputs
from factoring.sweep import Unit
from kitchen_sim.tasks.roles import role_map

__all__ = ["EXPERIMENT", "CrossTaskArgs"]


def cross_task_report(args: CrossTaskArgs, results: Mapping[Unit, object], out: Path) -> Outputs:
    """`kitchen run`'s outputs, named for this experiment, with the mapping used in ``summary.json``: with
    lifted variables the binding learned in each test kitchen (``bindings``: each distinct one with the
    ``seed/part`` units it was learned in; ``binding``: seed 0's first, the usual one), else the
    hand-written role table."""
    if args.variables == "lifted":
        first = results[Unit("eval", 0, part=0)]
        distinct: list[dict] = []
        for unit in sorted((u for u in results if u.stage == "eval"), key=lambda u: (u.seed, u.part)):
            learned = dict(getattr(results[unit], "binding", {}))
            entry = next((d for d in distinct if d["binding"] == learned), None)
            if entry is None:
                entry = {"binding": learned, "units": []}
                distinct.append(entry)
            entry["units"].append(f"{unit.seed}/{unit.part}")
        extra = {"binding": dict(getattr(first, "binding", {})), "bindings": distinct}
    else:
        extra = {"roles": role_map(args.source, args.target).record()}
    return report(
        args,
        results,
        out,
        experiment="kitchen cross-task",
        dissertation="not in the dissertation: section 4.6's protocol, skills carried to another task",
        extra=extra,
    )


EXPERIMENT = kitchen_experiment("kitchen cross-task", CrossTaskArgs, cross_task_report)
