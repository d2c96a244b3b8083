"""Smoke tests of `grid redundant` and `grid noisy` on a tiny budget, their domains, and bad input."""

from __future__ import annotations

import json

import numpy as np
import pytest

from factored_skills.cli import main
from factored_skills.experiments.grid.doormax_runs import doormax_curve
from factored_skills.experiments.grid.extra_variable_domains import (
    NoisyGridDomain,
    build_domain,
    redundant_seed,
)
from factored_skills.experiments.grid.extra_variables import AddedVariablesArgs, parse_n_values
from factored_skills.experiments.grid.extra_variables_report import methods
from factored_skills.experiments.grid.layouts import draw_layouts, sample_domains
from scenes.grid_sampler import sample_suite
from tests.factored_skills.test_bad_input import help_text, refuses_a_file_as_out

TINY = [
    "--seeds",
    "1",
    "--n-values",
    "0,2",
    "--train-domains",
    "2",
    "--test-domains",
    "1",
    "--episodes",
    "6",
    "--train-episodes",
    "4",
    "--max-steps",
    "60",
    "--doormax-noisy-steps",
    "60",
    "--workers",
    "1",
]


def run(tmp_path, command, *extra):
    out = tmp_path / command
    assert main(["grid", command, *TINY, "--out", str(out), *extra]) == 0
    return out, json.loads((out / "summary.json").read_text())


@pytest.fixture(scope="module")
def both_runs(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("added")
    return {kind: run(tmp, kind) for kind in ("redundant", "noisy")}


@pytest.mark.parametrize("kind", ["redundant", "noisy"])
def test_outputs_exist_and_parse(both_runs, kind):
    out, summary = both_runs[kind]
    assert summary["experiment"] == f"grid {kind}"
    assert summary["n_values"] == [0, 2]
    shown = methods() if kind == "noisy" else methods(("doormax",))  # redundant: on request (a flag)
    assert set(summary["total_reward"]) == set(shown)
    for per_n in summary["total_reward"].values():
        assert set(per_n) == {"0", "2"}
        for value in per_n.values():
            assert set(value) - {"note"} == {"mean", "std", "ci95"} and np.isfinite(value["mean"])
    for variant in (m for m in shown if m.startswith("doormax")):
        assert set(summary["methods"][variant]["2"]) >= {"total_reward", "jumpstart", "asymptotic"}
    assert "reproduced" in json.dumps(summary["findings"])
    controls = summary["findings"]["learned_phi_controls"]
    assert set(controls) == {"N=0", "N=2"}
    for per_n in controls.values():  # one seed: the findings are stated, too few seeds to claim
        assert set(per_n["learned_phi_beats_random_phi"]) == {"reproduced", "claim", "after_last_task"}
        assert set(per_n["gap_closed_to_oracle"]) == {"last"}
    for name in ("total_reward_vs_n.png", "learning_curves_n0.png", "learning_curves_n2.png"):
        assert (out / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    curves = np.load(out / "curves.npz")
    for method in shown:
        assert curves[method].shape == (1, 2, 6)
    assert curves["training"].shape == (1, 2, 2, 4)
    sets = json.loads((out / "factored_sets.json").read_text())
    assert set(sets["0"]) >= {"N=0", "N=2", "train_layouts", "test_layouts"}


def test_the_total_reward_is_the_area_under_the_saved_curves(both_runs):
    out, summary = both_runs["redundant"]
    curves = np.load(out / "curves.npz")
    for method in methods(("doormax",)):
        for i, n in enumerate(summary["n_values"]):
            assert summary["total_reward"][method][str(n)]["mean"] == pytest.approx(
                curves[method][0, i].sum()
            )


def test_without_added_variables_both_experiments_are_the_same_run(both_runs):
    """N = 0 is the plain 5x5 view in both, with the same random streams: every method agrees exactly."""
    redundant = np.load(both_runs["redundant"][0] / "curves.npz")
    noisy = np.load(both_runs["noisy"][0] / "curves.npz")
    for method in methods(("doormax",)):
        np.testing.assert_array_equal(redundant[method][:, 0], noisy[method][:, 0])


def test_noisy_doormax_is_capped_only_where_it_is_given_the_noise_and_says_so(both_runs):
    out, summary = both_runs["noisy"]
    given = summary["doormax"]["doormax_added_in"]
    assert given["measured_episodes"]["0"]["min"] == 6  # deterministic: always all episodes
    assert given["measured_episodes"]["2"]["max"] == 1  # 60 steps = one capped episode, then filled
    assert given["imputed"] == {
        "0": None,
        "2": "imputed: 1 of 6 episodes run per test domain, the rest filled with the mean of the last 10 run",
    }
    left_out = summary["doormax"]["doormax"]
    assert left_out["measured_episodes"]["2"]["min"] == 6 and not left_out["curve_filled"]
    curves = np.load(out / "curves.npz")
    assert np.all(curves["doormax_added_in"][0, 1] == curves["doormax_added_in"][0, 1, 0])
    assert curves["doormax_added_in_measured_episodes"].tolist() == [[[6], [1]]]
    assert curves["doormax_measured_episodes"].tolist() == [[[6], [6]]]
    # the note stands beside the number in the summary's table, the terminal table and summary.md
    cell = summary["methods"]["doormax_added_in"]["2"]
    assert all(entry["note"] == given["imputed"]["2"] for entry in cell.values())
    assert "note" not in summary["methods"]["doormax"]["2"]["total_reward"]
    table = (out / "summary.md").read_text()
    row = next(line for line in table.splitlines() if line.startswith("| doormax_added_in |"))
    assert row.endswith(f"({given['imputed']['2']}) |") and given["imputed"]["2"] not in row.split("|")[2]


def test_the_imputation_note_reaches_the_reproduce_report():
    from factored_skills.reproduce import methods_table

    note = "imputed: 1 of 6 episodes run per test domain, the rest filled with the mean of the last 10 run"
    summary = {
        "n_values": [0, 2],
        "methods": {
            "doormax_added_in": {
                "0": {"total_reward": {"mean": 5.0, "ci95": [4.0, 6.0]}},
                "2": {"total_reward": {"mean": -6.0, "ci95": [-6.0, -6.0], "note": note}},
            }
        },
    }
    (row,) = methods_table(summary)[2:]
    cells = [c.strip() for c in row.split("|")[1:-1]]
    assert note not in cells[1] and cells[2].endswith(f"({note})")


def test_doormax_without_the_added_variables_is_run_once_and_that_is_exact():
    """Its description leaves the added variables out, so N does not change its run, in either kind."""
    args = AddedVariablesArgs(episodes=3, max_steps=80)
    layout = sample_suite(0).test[0]
    seed = redundant_seed(0, "test", 0)
    for kind in ("redundant", "noisy"):
        runs = [
            doormax_curve(kind, layout, n, args, np.random.default_rng(5), seed, added_in=False)
            for n in (0, 6)
        ]
        np.testing.assert_array_equal(runs[0].curve, runs[1].curve)
        assert runs[0].steps == runs[1].steps and runs[0].measured == 3


def test_redundant_runs_doormax_with_the_wall_distances_described_on_request():
    from factored_skills.experiments.grid.extra_variables import units

    plain = AddedVariablesArgs(seeds=1, n_values="0,4,8")
    asked = AddedVariablesArgs(seeds=1, n_values="0,4,8", doormax_include_redundant=True)
    assert [u.method for u in units("redundant", plain) if u.stage == "doormax"] == ["n0"]
    assert [u.method for u in units("redundant", asked) if u.stage == "doormax"] == ["n0", "in4", "in8"]
    assert [u.method for u in units("noisy", plain) if u.stage == "doormax"] == ["n0", "in4", "in8"]


def test_doormax_given_the_noise_finds_the_sensors_unlearnable():
    args = AddedVariablesArgs(episodes=2, max_steps=80)
    layout = sample_suite(0).test[0]
    given = doormax_curve("noisy", layout, 3, args, np.random.default_rng(5), 0, added_in=True)
    assert given.unlearnable and all("/Sensor/" in name for name in given.unlearnable)
    left_out = doormax_curve("noisy", layout, 3, args, np.random.default_rng(5), 0, added_in=False)
    assert left_out.unlearnable == []


def test_the_seed_draws_the_layouts_of_every_grid_experiment():
    for seed in range(3):
        train, test, *_ = sample_domains(0, seed, 6, 5, None)
        assert draw_layouts(0, seed, 6, 5) == (train, test)


def test_noise_blocks_are_the_draws_of_successive_observations():
    domain = build_domain("noisy", sample_suite(0).test[1], 5, 5, "reachable", 0)
    assert isinstance(domain, NoisyGridDomain)
    rng = np.random.default_rng(3)
    one_by_one = np.vstack([domain.observe(0, rng)[-5:] for _ in range(40)])
    rng = np.random.default_rng(3)
    blocks = np.vstack([domain.noise_block(rng, 15), domain.noise_block(rng, 25)])
    np.testing.assert_array_equal(one_by_one, blocks)
    assert domain.variable_names[: len(domain.deterministic_names)] == domain.deterministic_names


def test_redundant_domains_draw_their_own_wall_cells():
    suite = sample_suite(0)
    a = build_domain("redundant", suite.test[0], 4, 5, "reachable", redundant_seed(0, "test", 0))
    b = build_domain("redundant", suite.test[0], 4, 5, "reachable", redundant_seed(0, "test", 0))
    np.testing.assert_array_equal(a.deterministic_table, b.deterministic_table)
    assert a.variable_names[-4:] == ("wallDist1", "wallDist2", "wallDist3", "wallDist4")
    assert redundant_seed(0, "test", 0) != redundant_seed(0, "test", 1) != redundant_seed(0, "train", 1)


def test_an_out_path_that_is_a_file_is_refused(tmp_path, capsys):
    refuses_a_file_as_out(["grid", "noisy", *TINY], tmp_path, capsys)


def test_n_values_parse():
    assert parse_n_values("0, 4,8,16,32") == (0, 4, 8, 16, 32)
    with pytest.raises(ValueError):
        parse_n_values("")
    with pytest.raises(ValueError):
        parse_n_values("3,3")


@pytest.mark.parametrize("command", ["redundant", "noisy"])
def test_help_lists_the_fields_and_presets(command, capsys):
    text = help_text(["grid", command], capsys)
    assert "--n-values" in text and "--doormax-noisy-steps" in text and "--train-episodes" in text
    assert "paper" in text and "quick" in text


def test_the_fast_learner_is_the_reference_in_a_noisy_grid_domain():
    from factoring.smdp import SMDPConfig, smdp_q_learning_reference
    from factoring.smdp_observed import smdp_q_learning_observed

    domain = build_domain("noisy", sample_suite(0).test[3], 3, 5, "reachable", 0)
    config = SMDPConfig(n_episodes=6, max_steps=150, epsilon=0.3)
    fast = smdp_q_learning_observed(
        domain, domain.options(), np.random.default_rng(1), config, observation_rng=np.random.default_rng(2)
    )
    reference = smdp_q_learning_reference(
        domain, domain.options(), np.random.default_rng(1), config, observation_rng=np.random.default_rng(2)
    )
    np.testing.assert_array_equal(fast.episode_rewards, reference.episode_rewards)
    np.testing.assert_array_equal(fast.stop_counts, reference.stop_counts)
    np.testing.assert_array_equal(fast.trajectories.start, reference.trajectories.start)
    np.testing.assert_array_equal(fast.trajectories.end, reference.trajectories.end)
    assert set(fast.q_values) == set(reference.q_values)
    assert len(fast.trajectories) > 0


def test_own_options_over_the_abstraction_are_recorded_and_judged(tmp_path, both_runs):
    """--test-options own --top-level abstraction: recorded in args (the defaults are not, so default
    summaries keep their bytes), the abstraction's finding is judged, and the baselines are untouched."""
    _, summary = run(tmp_path, "noisy", "--test-options", "own", "--top-level", "abstraction")
    _, default = both_runs["noisy"]
    assert summary["args"]["test_options"] == "own" and summary["args"]["top_level"] == "abstraction"
    assert "test_options" not in default["args"] and "top_level" not in default["args"]
    claim = summary["findings"]["abstraction_factored_holds_while_none_and_unfactored_fall"]
    trend = summary["findings"]["trend_per_method"]
    parts = {
        "factored_holds": trend["factored"]["holds"]["reproduced"],
        "none_falls": trend["none"]["falls"]["reproduced"],
        "unfactored_falls": trend["unfactored"]["falls"]["reproduced"],
    }
    assert {k: claim[k] for k in parts} == parts  # the finding is made of the run's own trend claims
    assert claim["reproduced"] == all(parts.values())
    assert "abstraction_factored_holds_while_none_and_unfactored_fall" not in default["findings"]
    for method in ("perfect", "none", "unfactored", "doormax", "doormax_added_in"):
        assert summary["total_reward"][method] == default["total_reward"][method]


def test_the_abstraction_keys_the_factored_top_level_only():
    from factored_skills.experiments.grid.extra_variables import top_level_domains
    from factoring.abstraction import AbstractedDomain

    domain = build_domain("noisy", sample_suite(0).test[3], 4, 5, "reachable", 0)
    sets = {"o": {"noise3", "v2"}}
    full = AddedVariablesArgs(seeds=1)
    (same,) = top_level_domains(full, [domain], lambda j: sets)
    (abstracted,) = top_level_domains(
        AddedVariablesArgs(seeds=1, top_level="abstraction"), [domain], lambda j: sets
    )
    assert same is domain and isinstance(abstracted, AbstractedDomain)
    assert abstracted.key_variables == ("x", "y", "direction", "v2", "noise3")
    with pytest.raises(ValueError, match="--top-level"):
        AddedVariablesArgs(top_level="some")


def _totals(falling: dict[str, bool], ns=(0, 8, 32), seeds: int = 10) -> dict[str, np.ndarray]:
    """Per-seed total rewards ``(seeds, N values)``: flat at -1000 (± small seed noise), or falling by 40 %
    from N = 0 to the largest N, per method."""
    from factored_skills.experiments.grid.extra_variables_report import methods

    noise = np.random.default_rng(5).normal(0.0, 5.0, (seeds, len(ns)))
    slope = np.linspace(0.0, 1.0, len(ns))
    return {m: -1000.0 - (400.0 * slope if falling.get(m, False) else 0.0 * slope) + noise for m in methods()}


def test_a_finding_flips_when_its_input_is_made_to_flip():
    """The abstraction's and the noisy experiment's findings from constructed totals: reproduced when
    factored holds and the others fall, not reproduced once one of its inputs is made to hold or fall."""
    from factored_skills.experiments.grid.extra_variables_report import findings

    ns = (0, 8, 32)
    falls = {"none": True, "unfactored": True, "doormax_added_in": True}
    found = findings("noisy", _totals(falls, ns), ns, "abstraction")
    assert found["abstraction_factored_holds_while_none_and_unfactored_fall"]["reproduced"] is True
    assert (
        found["factored_holds"]["reproduced"]
        and found["doormax_unfactored_and_q_learning_fall"]["reproduced"]
    )
    none_holds = findings("noisy", _totals({**falls, "none": False}, ns), ns, "abstraction")
    assert not none_holds["abstraction_factored_holds_while_none_and_unfactored_fall"]["reproduced"]
    assert not none_holds["doormax_unfactored_and_q_learning_fall"]["reproduced"]
    factored_falls = findings("noisy", _totals({**falls, "factored": True}, ns), ns, "abstraction")
    assert not factored_falls["factored_holds"]["reproduced"]
    assert not factored_falls["abstraction_factored_holds_while_none_and_unfactored_fall"]["reproduced"]
