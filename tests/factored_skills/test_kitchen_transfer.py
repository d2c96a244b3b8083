"""`factored-skills kitchen run`: φ after six kitchens, the learned agent, a tiny end-to-end run."""

from __future__ import annotations

import json
from dataclasses import replace

import numpy as np
import pytest

from factored_skills.cli import main
from factored_skills.experiments.kitchen.layouts import seed_design
from factored_skills.experiments.kitchen.report import findings, stuck_table
from factored_skills.experiments.kitchen.rollout import greedy_rollout, shortest_steps
from factored_skills.experiments.kitchen.settings import PRESETS, EvalResult, KitchenArgs
from factored_skills.experiments.kitchen.training import train_seed
from factoring.methods import HISTORY_CONTROLS, METHODS
from factoring.smdp import SMDPConfig, smdp_q_learning
from kitchen_sim.domain import KitchenDomain
from kitchen_sim.video import count_video_frames
from scenes.kitchen_dataset import load_kitchen_layout
from tests.factored_skills.test_bad_input import refuses_a_file_as_out

METRICS = {"total_reward", "jumpstart", "asymptotic", "transfer_ratio", "time_to_threshold"}
TINY = [
    "--seeds", "1", "--train-layouts", "2", "--test-layouts", "1", "--test-starts", "3",
    "--train-starts", "2", "--episodes", "30", "--train-episodes", "15", "--max-steps", "120",
    "--frame-size", "32", "--workers", "1",
]  # fmt: skip


def _object_of(variable: str) -> str:
    return variable.rsplit(".", 1)[0]


@pytest.mark.parametrize("seed", [0, 1])
def test_phi_after_six_kitchens_holds_the_pan_and_no_apple_or_toaster(seed):
    """The issue's expectation, on the paper preset's training settings (six kitchens, 10 starts each).

    What the data gives (and this test pins): both options' φ is exactly the Pan's five variables —
    Algorithm 1 (depth-1 trees) finds isPickedUp, parentReceptacle and distance, grouping adds visible
    and bearing. No apple, toaster or other object variable survives six kitchens. placePan gets no
    StoveBurner variable: both options change the pan, and burner visibility changes under both.
    """
    # paper settings (6 training kitchens, 10 starts x 200 episodes each), per-instance variables
    args = replace(KitchenArgs(), variables="instance")
    training = train_seed(args, seed)
    assert len(training.factored_sets) == 6
    pan = {"Pan.visible", "Pan.distance", "Pan.isPickedUp", "Pan.parentReceptacle", "Pan.bearing"}
    for option in ("pickupPan", "placePan"):
        raw, grouped = set(training.raw_factored_sets[-1][option]), set(training.factored_sets[-1][option])
        assert {"Pan.isPickedUp", "Pan.parentReceptacle", "Pan.distance"} <= raw
        assert grouped == pan
        assert not any(_object_of(v).startswith(("Apple", "Toaster")) for v in grouped | raw)
    assert training.train_log_sizes[0] > 0 and all(size > 0 for size in training.train_log_sizes)
    # own options in every training kitchen: they never get stuck
    for stops in training.train_stops:
        for counts in stops.values():
            assert counts["unknown_state"] == counts["loop"] == 0


def test_training_is_deterministic():
    args = replace(KitchenArgs(), train_layouts=2, train_starts=2, train_episodes=20, seeds=1)
    first, again = train_seed(args, 3), train_seed(args, 3)
    assert first.factored_sets == again.factored_sets and first.design == again.design
    np.testing.assert_array_equal(first.train_rewards, again.train_rewards)


def test_seed_design_draws_distinct_kitchens_and_starts():
    args = KitchenArgs()
    design = seed_design(args, 4)
    assert len(set(design.train_refs)) == 6 and len(set(design.test_refs)) == 3
    assert all(ref.startswith("train/") for ref in design.train_refs)
    assert all(ref.startswith("test/") for ref in design.test_refs)
    assert all(len(set(starts)) == 10 for starts in design.test_starts)
    assert seed_design(args, 4) == design and seed_design(args, 5) != design


def test_greedy_rollout_of_a_learned_agent_reaches_the_goal():
    domain = KitchenDomain.from_layout(load_kitchen_layout("test/1"), name="test/1")
    view = domain.random_starts(np.random.default_rng(2), 1)[0]
    config = SMDPConfig(gamma=0.9, alpha=0.1, epsilon=0.1, n_episodes=300, max_steps=500)
    learned = smdp_q_learning(view, view.options(), np.random.default_rng(0), config)
    rollout = greedy_rollout(view, view.options(), learned.q_values, 500)
    assert rollout.reached_goal
    assert len(rollout.actions) == shortest_steps(view)  # the test kitchen's own options are optimal
    assert rollout.reward == 100 - (len(rollout.actions) - 1)
    assert len(rollout.states) == len(rollout.actions) + 1 == len(rollout.choices) + 1
    assert {reason for _, reason in rollout.option_stops} <= {"TERMINATED", "EPISODE_END"}
    # Without learning every Q-value ties and the greedy choice is the first primitive: it turns on the spot.
    idle = greedy_rollout(view, [], {}, 12)
    assert not idle.reached_goal and idle.actions == [0] * 12 and idle.reward == -12


def _result(stops: list[dict]) -> EvalResult:
    n = len(stops)
    return EvalResult(np.zeros((n, 3)), {}, stops, [{}] * n, [], 0, 0.0)


def test_stuck_table_counts_executions_by_how_they_ended():
    counts = {"terminated": 2, "episode_end": 1, "truncated": 0, "unknown_state": 3, "loop": 4}
    table = stuck_table([_result([{"pickupPan": counts}]), _result([{"pickupPan": counts}])], 1)
    entry = table["1"]["pickupPan"]
    assert entry["executions"] == 20 and entry["stuck"] == 14 and entry["stuck_rate"] == pytest.approx(0.7)


def test_findings_are_paired_comparisons_over_seeds():
    table = {"perfect": {"1": {"total_reward": {"mean": 10.0}}}}
    none = np.zeros((6, 1))  # (seeds, episodes): the rule needs at least 5 seeds
    rising = np.array([[[1.0], [5.0]], [[2.0], [6.5]], [[1.5], [5.5]]] * 2)  # (seeds, kitchens, episodes)
    found = findings(table, rising, {"none": none})
    assert found["factored_beats_none"]["reproduced"]
    assert found["factored_beats_none"]["after_each_n"] == [True, True]
    assert found["factored_rises_toward_perfect"]["reproduced"]
    assert found["factored_rises_toward_perfect"]["gap_closed"] == pytest.approx([0.15, 0.5667], abs=1e-3)
    assert found["factored_rises_toward_perfect"]["auc_rise_last_minus_first"] == pytest.approx(12.5 / 3)
    # no consistent rise, and one seed below no options: neither claim holds
    flat = np.array([[[5.0], [4.0]], [[2.0], [3.0]], [[-1.5], [1.0]]] * 2)
    found = findings(table, flat, {"none": none})
    assert not found["factored_rises_toward_perfect"]["reproduced"]
    assert found["factored_beats_none"]["after_each_n"] == [False, True]
    assert not found["factored_beats_none"]["reproduced"]
    # fewer than 5 seeds cannot establish anything
    assert not findings(table, rising[:4], {"none": none[:4]})["factored_beats_none"]["reproduced"]


def test_end_to_end_tiny_run_writes_every_output(tmp_path, capsys):
    out = tmp_path / "kitchen"
    assert main(["kitchen", "run", *TINY, "--out", str(out)]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["n_tasks"] == [1, 2]
    assert set(summary["methods"]) == {"factored", *(m.name for m in METHODS + HISTORY_CONTROLS)}
    for per_n in summary["methods"].values():
        assert set(per_n) == {"1", "2"}
        for metrics in per_n.values():
            assert METRICS <= set(metrics) and set(metrics["total_reward"]) == {"mean", "std", "ci95"}
    assert set(summary["stuck"]) == {"1", "2"}
    assert {"factored_beats_none", "factored_rises_toward_perfect"} <= set(summary["findings"])
    # the default reading (portable inputs, class-level variables) has a hand-given frame: its control and
    # its declared finding are there
    hand = summary["findings"]["learned_phi_vs_hand_frame"]
    assert {"after_1_task", "after_2_tasks", "p_holm"} <= set(hand)
    for per_option in summary["stuck"].values():
        for entry in per_option.values():
            assert entry["executions"] == sum(
                entry[k] for k in ("terminated", "episode_end", "truncated", "unknown_state", "loop")
            )
    curves = np.load(out / "curves.npz")
    assert curves["factored"].shape == (1, 2, 30) and curves["none"].shape == (1, 30)
    assert curves["random_matched"].shape == (1, 2, 30)  # one per number of training kitchens, not per start
    assert curves["train"].shape == (1, 2, 15)
    sets = json.loads((out / "factored_sets.json").read_text())
    assert set(sets["0"]["after_layouts"]) == {"1", "2"}

    import cv2

    images = [
        "learning_curves.png",
        "learning_curves_all.png",
        "total_reward_vs_tasks.png",
        "frames/agent_000.png",
    ]
    images.append("frames/topdown_000.png")
    for name in images:
        image = cv2.imread(str(out / name))
        assert image is not None and image.size > 0, name
    assert cv2.imread(str(out / "frames/agent_000.png")).shape == (32, 32, 3)
    trees = sorted(p.name for p in out.glob("tree_*.png"))
    assert "tree_Pan.isPickedUp_after_1.png" in trees and "tree_Pan.isPickedUp_after_2.png" in trees
    video = summary["video"]
    assert count_video_frames(out / "frames/rollout.mp4") == video["frames"] == video["steps"] + 1
    assert len(list((out / "frames").glob("agent_*.png"))) == video["frames"]
    printed = capsys.readouterr().out
    assert "total reward" in printed and "phi(pickupPan)" in printed and "stuck executions" in printed


def test_a_reading_without_a_hand_given_frame_has_no_hand_frame_control(tmp_path):
    out = tmp_path / "kitchen-phi"
    assert main(["kitchen", "run", *TINY, "--policy-inputs", "phi", "--out", str(out)]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert "hand_frame" not in summary["methods"] and "oracle" in summary["methods"]
    assert "learned_phi_vs_hand_frame" not in summary["findings"]
    assert "hand_frame" not in np.load(out / "curves.npz").files


def test_out_that_is_a_file_is_refused(tmp_path, capsys):
    refuses_a_file_as_out(["kitchen", "run", *TINY], tmp_path, capsys)


def test_quick_is_the_default_preset():
    assert next(iter(PRESETS)) == "quick" and PRESETS["paper"] == {}
