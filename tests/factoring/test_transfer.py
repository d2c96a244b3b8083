"""The transfer protocols and baselines on synthetic corridor domains (no environment package)."""

from __future__ import annotations

import numpy as np
import pytest

from factoring.grouping import ONE_VARIABLE
from factoring.smdp import SMDPConfig
from factoring.transfer import TransferSetting, baseline_curves, merged_groups, sequential_transfer
from tests.factoring.toy_domains import corridor

CONFIG = SMDPConfig(n_episodes=60, max_steps=40)


def rng_for(key):
    return np.random.default_rng([7, *[{"train": 1, "test": 2}.get(k, k) for k in key]])


def domains():
    train = [corridor(colour="red"), corridor(length=8, key=2, door=4, colour="blue")]
    test = [
        corridor(length=9, key=3, door=5, start=1, colour="red"),
        corridor(length=7, key=2, door=4, colour="green"),
    ]
    return train, test


def test_per_domain_protocol_applies_phi_to_the_test_domains_own_options():
    train, test = domains()
    steps = sequential_transfer(train, test, TransferSetting("factored", "own", CONFIG), rng_for)
    assert [s.n_domains for s in steps] == [1, 2]
    assert steps[0].test_rewards.shape == (2, 60)
    assert set(steps[1].factored_sets) == {"getRedKey", "openRedDoor", "getBlueKey", "openBlueDoor"}
    # Variables are only ever credited to options whose runs can change them (x, or the option's colour).
    for option, phi in steps[1].factored_sets.items():
        colour = "Red" if "Red" in option else "Blue"
        assert phi <= {"x", f"has{colour}Key", f"{colour.lower()}DoorOpen"}
    assert any(phi - {"x"} for phi in steps[1].factored_sets.values())
    # The green test domain has no learned phi for its options: they are left out, with the reason.
    assert {s.option for s in steps[1].test_skipped[1]} == {"getGreenKey", "openGreenDoor"}
    assert all(s.reason == "no factored state set learned for this option" for s in steps[1].test_skipped[1])


def test_learned_once_protocol_carries_the_first_domains_options():
    train, test = domains()
    setting = TransferSetting("transferred", "transferred", CONFIG, threshold=ONE_VARIABLE)
    steps = sequential_transfer(train, test, setting, rng_for)
    # Only red options exist (learned once in the red domain). In the blue domain an option is executable
    # only if its phi names no red variable (e.g. phi = {x}); it is then used and logged.
    assert set(steps[-1].factored_sets) == {"getRedKey", "openRedDoor"}
    blue = set(train[1].variable_names)
    executable = [o for o, phi in steps[0].factored_sets.items() if phi and phi <= blue]
    assert (steps[1].train_log_size > 0) == bool(executable)
    # t = 1 grouping: one variable of a group in Algorithm 1's phi brings the whole group.
    groups = {"agent": {"x"}, "red": {"hasRedKey", "redDoorOpen"}}
    for step in steps:
        for option, phi in step.factored_sets.items():
            raw = step.raw_factored_sets[option]
            assert phi == set().union(*(g for g in groups.values() if g & raw))


def test_results_are_deterministic_and_baselines_share_random_numbers():
    train, test = domains()
    one = sequential_transfer(train, test, TransferSetting("factored", "own", CONFIG), rng_for)
    two = sequential_transfer(train, test, TransferSetting("factored", "own", CONFIG), rng_for)
    for a, b in zip(one, two):
        np.testing.assert_array_equal(a.test_rewards, b.test_rewards)
        assert a.factored_sets == b.factored_sets
    base = baseline_curves(train[0].options(), test, CONFIG, rng_for)
    assert set(base) == {"perfect", "none", "unfactored"}
    assert base["perfect"].sum() > base["none"].sum()
    # The unfactored red options need the red test domain's full state to match the source's: x = 0..2
    # with the same flags exists there, so they are sometimes available; in green they never are.
    with pytest.raises(ValueError, match="runs baselines only"):
        baseline_curves(train[0].options(), test, CONFIG, rng_for, methods=["oracle"])


def test_groups_are_merged_by_name_and_must_agree():
    train, test = domains()
    groups = merged_groups([*train, *test])
    assert groups["hasGreenKey"] == "green" and groups["x"] == "agent"
    clash = corridor(colour="red", extras={"x2": 1})
    object.__setattr__(clash, "variable_groups", {**clash.variable_groups, "x": "elsewhere"})
    with pytest.raises(ValueError, match="group"):
        merged_groups([train[0], clash])
