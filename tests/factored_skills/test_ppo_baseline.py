"""`factored-skills kitchen ppo` / `grid ppo`: scores at equal steps, bad input, outputs and determinism.

The runs need the ``[deep]`` extra (Stable-Baselines3 and torch); without it those tests skip and say how
to run them. The scores and the bad-input checks need nothing beyond the base install.
"""

from __future__ import annotations

import importlib.util
import json
import sys

import numpy as np
import pytest

from factored_skills.baselines.metrics import run_metrics, summarise
from factored_skills.baselines.ppo import DEEP_EXTRA
from factored_skills.cli import main

HAS_DEEP = all(importlib.util.find_spec(name) is not None for name in ("stable_baselines3", "torch"))
needs_deep = pytest.mark.skipif(
    not HAS_DEEP,
    reason=f"the PPO runs need the [deep] extra: {DEEP_EXTRA}, then python -m pytest tests/{__file__.split('tests/')[-1]}",
)
TINY = ["--seeds", "1", "--steps", "300", "--pretrain-steps", "300", "--episodes", "20", "--n-envs", "2"]


def test_steps_to_threshold_is_where_the_rolling_mean_first_reaches_it():
    returns = np.array([-500, -500, -100, 20, 40, 50, 60])
    ends = np.cumsum([500, 500, 200, 80, 60, 50, 40])
    scores = run_metrics(ends, returns, budget=10_000, threshold=30, window=2)
    assert scores["steps_to_threshold"] == ends[4]  # mean(20, 40) = 30 at episode 4
    assert scores["final_return"] == 55.0 and scores["episodes"] == 7
    cut = run_metrics(ends, returns, budget=int(ends[3]), threshold=30, window=2)
    assert cut["steps_to_threshold"] is None and cut["final_return"] == -40.0 and cut["steps_used"] == ends[3]


def test_a_run_that_never_reaches_the_threshold_counts_as_the_budget():
    reached = {"steps_to_threshold": 100, "final_return": 10.0}
    missed = {"steps_to_threshold": None, "final_return": -500.0}
    summary = summarise({0: [reached], 1: [missed], 2: [reached]}, budget=1000)
    assert summary["reached"] == 2 and summary["steps_to_threshold"]["censored_at_budget"] == 1
    assert summary["steps_to_threshold"]["mean"] == pytest.approx(400.0)
    low, high = summary["final_return"]["ci95"]
    assert low < summary["final_return"]["mean"] < high


@pytest.mark.parametrize(
    "argv, says",
    [
        (["grid", "ppo", "--steps", "5"], "--steps: must be in 100..10000000"),
        (["grid", "ppo", "--seeds", "two"], "--seeds: expected a whole number"),
        (["kitchen", "ppo", "--task", "Soup"], "--task: invalid choice"),
        (
            ["kitchen", "ppo", "--task", "AppleInFridge", "--train-layouts", "16"],
            "--train-layouts must be in 1..9",
        ),
        (["grid", "ppo", "--threshold", "nan?"], "--threshold: expected a number"),
    ],
)
def test_bad_input_is_one_line_before_any_work(argv, says, tmp_path, capsys):
    out = tmp_path / "out"
    assert main([*argv, "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert says in err and "\n" not in err and err.startswith("error: ")
    assert not out.exists()


def test_an_out_that_is_a_file_is_refused(tmp_path, capsys):
    taken = tmp_path / "file"
    taken.write_text("x")
    assert main(["grid", "ppo", *TINY, "--out", str(taken)]) == 2
    err = capsys.readouterr().err.strip()
    assert "is not a directory" in err and "\n" not in err


def test_without_the_extra_the_command_says_how_to_install_it(tmp_path, capsys, monkeypatch):
    monkeypatch.setitem(sys.modules, "stable_baselines3", None)  # import fails as if not installed
    out = tmp_path / "out"
    assert main(["grid", "ppo", *TINY, "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert DEEP_EXTRA in err and "\n" not in err and not out.exists()


@needs_deep
def test_grid_ppo_writes_its_table_and_is_deterministic(tmp_path, capsys):
    argv = ["grid", "ppo", *TINY, "--train-layouts", "2", "--quiet"]
    assert main([*argv, "--out", str(tmp_path / "a")]) == 0
    assert main([*argv, "--out", str(tmp_path / "b")]) == 0
    document, again = (json.loads((tmp_path / name / "ppo.json").read_text()) for name in "ab")
    assert document.pop("command").endswith(str(tmp_path / "a")) and again.pop("command").endswith("b")
    assert document == again  # every episode of every run, to the last digit
    case = document["seeds"][0]["cases"][0]
    assert case["matches_experiment"] is True
    methods = {"factored", "none", "ppo-scratch", "ppo-finetuned", "ppo-pretrained"}
    assert set(document["summary"]) == methods | {"factored-whole-run", "none-whole-run"}
    whole = document["summary"]["factored-whole-run"]
    assert whole["steps_used"] == sum(case["episodes"]["factored"]["lengths"])  # all 20 episodes, past 300
    for name in ("ppo-scratch", "ppo-finetuned", "factored", "none"):
        ends = case["episodes"][name]["ends"]
        assert ends == sorted(ends) and len(ends) == len(case["episodes"][name]["returns"])
        if name.startswith("ppo"):  # PPO's episodes past the budget are dropped; the tabular runs keep all
            assert not ends or ends[-1] <= 300
        assert case["metrics"][name]["steps_used"] <= 300
    table = (tmp_path / "a" / "ppo.md").read_text()
    assert table.startswith("`factored-skills grid ppo --seeds 1") and "| PPO from scratch" in table


@needs_deep
def test_kitchen_ppo_reads_the_slots_observation(tmp_path):
    argv = ["kitchen", "ppo", *TINY, "--n-envs", "1", "--train-layouts", "1", "--quiet"]
    assert main([*argv, "--out", str(tmp_path)]) == 0
    document = json.loads((tmp_path / "ppo.json").read_text())
    case = document["seeds"][0]["cases"][0]
    assert case["test_layout"].startswith("test/") and len(case["start"]) == 3
    assert document["summary"]["ppo-pretrained"]["final_return"]["mean"] is not None


def test_the_tabulated_kitchen_steps_as_the_gymnasium_env():
    """PPO's kitchen (the tabulated transitions) gives the env's slots observations, rewards and ends."""
    from factored_skills.baselines.tabulated_kitchen import TabulatedKitchen, slot_table
    from kitchen_sim.domain import KitchenDomain
    from kitchen_sim.env import KitchenEnv
    from scenes.kitchen_dataset import load_kitchen_layout

    domain = KitchenDomain.from_layout(load_kitchen_layout("train/0"), name="train/0")
    start = int(domain.tables.start_indices[3])
    pose = tuple(int(v) for v in domain.states[start][:3])
    table = TabulatedKitchen(domain, slot_table(domain, "train/0", "PanToStove"), start)
    env = KitchenEnv(layout="train/0")
    rng = np.random.default_rng(0)
    try:
        ours, _ = table.reset(seed=0)
        theirs, _ = env.reset(seed=0, options={"start": pose})
        ends = 0
        for action in rng.integers(env.action_space.n, size=300):
            ours_step, theirs_step = table.step(action), env.step(int(action))
            np.testing.assert_array_equal(ours_step[0], theirs_step[0])
            assert ours_step[1:3] == theirs_step[1:3]
            assert ours_step[4]["success"] == theirs_step[4]["success"]
            if theirs_step[2]:
                ends += 1
                table.reset()
                env.reset(options={"start": pose})
        random_starts = {table.reset()[0][:3].tobytes() for _ in range(20)}
    finally:
        env.close()
    assert len(random_starts) == 1  # a fixed start: every reset returns to it
