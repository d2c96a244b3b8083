"""`factored-skills kitchen run`: a task's skills learned in training kitchens, transferred to held-out ones.

The kitchen experiment of dissertation §4.6 (Fig. 4.12) on the PyBullet kitchen, for ``--task`` (default
the dissertation's ``PanToStove``; layouts drawn from those hosting the task), as an experiment spec:
stage 1 runs each seed's training kitchens, stage 2 each of its test kitchens with the φ its training
produced (:mod:`factored_skills.experiments.kitchen.settings` has the protocol), stage 3 films the learned
agent — a greedy rollout in seed 0's first test kitchen, factored options after the last training kitchen
— rendered with PyBullet into PNG frames and a video whose bytes are the unit's result, kept in the store
like every other unit's. The report hands everything to :mod:`factored_skills.experiments.kitchen.report`
and writes the stored frames as they are, so `factored-skills report` rebuilds every file, ``frames/``
included, without PyBullet or a kitchen (this module imports the simulator only inside the units).

Outputs in ``--out`` (default ``results/kitchen``)
    ``summary.json`` (metrics per method and number of training kitchens, φ, stuck counts, findings),
    ``curves.npz``, ``factored_sets.json`` (φ per seed and number of kitchens),
    ``learning_curves.png`` (Fig. 4.12), ``learning_curves_all.png``, ``tree_<variable>_after_<n>.png``
    (seed 0) and ``frames/``: ``agent_NNN.png``, ``topdown_NNN.png`` and ``rollout.mp4`` (and
    ``rollout.gif`` where OpenCV has no H.264 encoder) of the learned agent. ``manifest.json``, ``units/`` and ``run_info.json`` (timings) are the result store
    (:mod:`factored_skills.experiments.sweep`): ``--resume`` continues an interrupted run from them.
"""

from __future__ import annotations

import os
import re
import tempfile
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from factored_skills.experiments.kitchen.layouts import check_kitchen_files, layout_record, seed_design
from factored_skills.experiments.kitchen.report import kitchen_outputs
from factored_skills.experiments.kitchen.settings import (
    PRESETS,
    EvalResult,
    EvalUnit,
    KitchenArgs,
    KitchenSettings,
    KitchenTraining,
    kitchen_domain,
)
from factored_skills.experiments.outputs import Outputs
from factored_skills.experiments.primary import Primary, learned_vs_hand_frame
from factored_skills.experiments.spec import Experiment, Stage
from factoring.sweep import StoreError, Unit

__all__ = ["EXPERIMENT", "FILM_UNIT", "STAGES", "film_learned_agent", "film_unit", "report"]

FILM_UNIT = Unit("film", 0)
"""Stage 3's one unit: seed 0's learned agent, filmed."""
FRAMES = "frames"
"""The folder of ``--out`` the film goes to."""
_FRAME_FILE = re.compile(r"(agent|topdown)_\d{3,}\.png|rollout\.(mp4|gif)")


def film_learned_agent(
    args: KitchenSettings, training: KitchenTraining, unit: EvalUnit, result: EvalResult, folder: Path
) -> dict[str, object]:
    """Greedy rollout of seed 0's agent in its first test kitchen (factored options, last φ), filmed.

    Of that kitchen's start poses, the one farthest from the goal (shortest solution) is filmed, with the
    Q-values learned from it.
    """
    from factored_skills.experiments.kitchen.evaluation import evaluated_views, transferred_options
    from factored_skills.experiments.kitchen.rollout import film_rollout, greedy_rollout, shortest_steps
    from scenes.kitchen_dataset import load_kitchen_layout

    design = training.design
    test = kitchen_domain(design.test_refs[0], args)
    views = [test.with_start(int(test.tables.start_indices[k])) for k in design.test_starts[0]]
    distances = [shortest_steps(view) for view in views]
    k = int(np.argmax(distances))
    view = views[k]
    source = kitchen_domain(design.train_refs[0], args, args.train_task)
    last = len(training.factored_sets) - 1
    options, _ = transferred_options(args, view, source, training.factored_sets[last], last, unit)
    seen = evaluated_views(args, [view], unit, last, source)[0]
    rollout = greedy_rollout(seen, options, result.q_values[k], args.max_steps, view.tables.actions)
    written = film_rollout(load_kitchen_layout(design.test_refs[0]), view, rollout, folder, args.frame_size)
    return {
        "layout": design.test_refs[0],
        "start": list(view.states[view.start][:3]),
        "shortest_steps": distances[k],
        "options": [o.name for o in options],
        **rollout.summary(),
        **written,
    }


def train_units(args: KitchenSettings) -> list[Unit]:
    """Stage 1's units: one per seed."""
    return [Unit("train", seed) for seed in range(args.seeds)]


def train_unit(args: KitchenSettings, unit: Unit) -> KitchenTraining:
    """Stage 1: one seed's training kitchens (:func:`~factored_skills.experiments.kitchen.training.train_seed`)."""
    from factored_skills.experiments.kitchen.training import train_seed

    return train_seed(args, unit.seed)


def evaluate_unit(payload: tuple[KitchenSettings, Mapping[Unit, EvalUnit]], unit: Unit) -> EvalResult:
    """Stage 2: one test kitchen (:func:`~factored_skills.experiments.kitchen.evaluation.evaluate_unit`)."""
    from factored_skills.experiments.kitchen.evaluation import evaluate_unit as evaluate

    return evaluate(payload, unit)


def eval_units(args: KitchenSettings, training: Mapping[Unit, KitchenTraining]) -> dict[Unit, EvalUnit]:
    """Stage 2's units, each a test kitchen of a seed with the φ its training kitchens produced."""
    evals = {}
    for seed in range(args.seeds):
        t = training[Unit("train", seed)]
        for j, ref in enumerate(t.design.test_refs):
            evals[Unit("eval", seed, part=j)] = EvalUnit.of(
                t, j, ref, t.design.test_starts[j], keep_q=seed == 0 and j == 0
            )
    return evals


def _eval_unit_list(args: KitchenSettings) -> list[Unit]:
    return [Unit("eval", seed, part=j) for seed in range(args.seeds) for j in range(args.n_test)]


def _eval_payload(
    args: KitchenSettings, earlier: Mapping[Unit, object]
) -> tuple[KitchenSettings, dict[Unit, EvalUnit]]:
    return args, eval_units(args, earlier)  # type: ignore[arg-type]


def film_units(args: KitchenSettings) -> list[Unit]:
    """Stage 3's unit: the film of seed 0's agent."""
    return [FILM_UNIT]


def _film_payload(
    args: KitchenSettings, earlier: Mapping[Unit, object]
) -> tuple[KitchenSettings, KitchenTraining, EvalUnit, EvalResult]:
    """What the film needs: seed 0's training, its first test kitchen and that kitchen's result."""
    first = Unit("eval", 0, part=0)
    return args, earlier[Unit("train", 0)], eval_units(args, earlier)[first], earlier[first]  # type: ignore[return-value]


def film_unit(
    payload: tuple[KitchenSettings, KitchenTraining, EvalUnit, EvalResult], unit: Unit
) -> dict[str, Any]:
    """Stage 3: film the learned agent (:func:`film_learned_agent`) into a scratch folder and keep what
    was written: ``{"video": summary entry, "files": {"frames/<name>": the file's bytes (uint8)}}``.

    The paths in ``video`` are relative to ``--out`` (``frames/rollout.mp4``), so the summary names no
    folder; the bytes are those the writers produced, so the report writes the very same files.
    """
    args, training, first, result = payload
    with tempfile.TemporaryDirectory(prefix="kitchen-film-") as scratch:
        root = Path(scratch)
        video = film_learned_agent(args, training, first, result, root / FRAMES)
        for key in ("agent_view", "top_down", "mp4"):  # paths relative to --out: the summary names no folder
            value = video.get(key)
            if isinstance(value, list):
                video[key] = [os.path.relpath(v, root) for v in value]
            elif isinstance(value, str):
                video[key] = os.path.relpath(value, root)
        files = {
            f"{FRAMES}/{path.name}": np.frombuffer(path.read_bytes(), dtype=np.uint8)
            for path in sorted((root / FRAMES).iterdir())
        }
    return {"video": video, "files": files}


def frame_files(film: Mapping[str, Any]) -> dict[str, bytes]:
    """The stored film's files by path relative to ``--out``; a name the film never writes is refused."""
    files = {}
    for name, data in film["files"].items():
        folder, _, base = name.partition("/")
        if folder != FRAMES or not _FRAME_FILE.fullmatch(base):
            raise StoreError(
                f"the stored film holds {name!r}, not a frame or video of {FRAMES}/ (edited by hand?)"
            )
        files[name] = np.asarray(data, dtype=np.uint8).tobytes()
    return files


def check_designs(args: KitchenSettings) -> None:
    """Draw every seed's design, so bad layout or start counts fail before any work (and before ``--out``)."""
    check_kitchen_files(args)  # layout files are read, and planned on, before any work
    for seed in range(args.seeds):
        seed_design(args, seed)  # bad sizes fail here, before any work


def report(args: KitchenSettings, results: Mapping[Unit, object], out: Path, **summary: Any) -> Outputs:
    """The outputs of the module docstring, the stored film's frames among them (nothing is filmed here).

    ``summary`` goes to :func:`~factored_skills.experiments.kitchen.report.kitchen_outputs` (the
    cross-task experiment's name, reference and role mapping).
    """
    training: list[KitchenTraining] = [results[unit] for unit in train_units(args)]  # type: ignore[misc]
    evals = eval_units(args, dict(zip(train_units(args), training)))
    outcomes: list[EvalResult] = [results[unit] for unit in evals]  # type: ignore[misc]
    film: Mapping[str, Any] = results[FILM_UNIT]  # type: ignore[assignment]
    outputs = kitchen_outputs(
        args, training, list(evals.values()), outcomes, dict(film["video"]), out, **summary
    )
    outputs.files.update(frame_files(film))
    return outputs


STAGES = [
    Stage("kitchen: training kitchens", train_units, train_unit),
    Stage("kitchen: test kitchens", _eval_unit_list, evaluate_unit, _eval_payload),
    Stage("kitchen: filming the learned agent", film_units, film_unit, _film_payload),
]
"""The three stages, shared with the cross-task experiment (whose arguments name two tasks)."""


def kitchen_experiment(
    name: str,
    args: type,
    report: Any,
    primary: Sequence[Primary] = (),
    chosen: Mapping[str, Any] | None = None,
) -> Experiment:
    """A kitchen experiment: :data:`STAGES`, the kitchen presets, checked designs, the split's record, its
    declared ``primary`` findings and the settings ``chosen`` on validation that its defaults do not carry."""
    return Experiment(
        name,
        args,
        PRESETS,
        STAGES,
        report,
        check=check_designs,
        layouts=layout_record,
        primary=primary,
        chosen=dict(chosen or {}),
    )


PRIMARY = (
    Primary(
        "factored_beats_none",
        "factored options beat learning without options after every number of training kitchens (§4.6)",
        "one-sided paired t over seeds, at every n: AUC factored - AUC none > 0",
    ),
    Primary(
        "factored_rises_toward_perfect",
        "factored options improve with training kitchens (§4.6)",
        "one-sided paired t over seeds: AUC after the last training kitchen - after the first > 0",
    ),
    Primary(
        "learned_phi_beats_random_phi",
        "learning which variables each option depends on beats a random phi of the same size",
        "one-sided paired t over seeds, after 1 kitchen and after the last: AUC learned - AUC random_matched > 0",
    ),
    learned_vs_hand_frame(),  # the default reading (portable policy inputs, class-level variables) has it
)
"""The findings declared before the run (:mod:`factored_skills.experiments.primary`)."""

CHOSEN = {"policy_inputs": "portable"}
"""Chosen on the validation kitchens (``tune kitchen run --preset quick --grid '{"policy_inputs": ["phi",
"portable"]}'``), and the default since objects are named by class (``variables="lifted"``)."""

EXPERIMENT = kitchen_experiment("kitchen run", KitchenArgs, report, PRIMARY, CHOSEN)
