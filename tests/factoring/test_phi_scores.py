"""Scoring φ against the ground truth, its empty-set conventions, and the oracle / random φ ablations."""

from __future__ import annotations

import math

import numpy as np
import pytest

from factoring.ground_truth import GroundTruth, ground_truth
from factoring.phi_scores import (
    mean_phi_scores,
    oracle_sets,
    phi_scores,
    random_sets,
    score_phi,
    set_scores,
)
from tests.factoring.toy_domains import corridor


def truth(effects: set[str], preconditions: set[str] = frozenset()) -> GroundTruth:
    return GroundTruth("o", frozenset(effects), frozenset(), frozenset(preconditions))


def test_set_scores_by_hand():
    assert set_scores({"a", "b", "c"}, {"a", "d"}) == pytest.approx(
        {"precision": 1 / 3, "recall": 1 / 2, "f1": 0.4}
    )
    assert set_scores({"a"}, {"a"}) == {"precision": 1.0, "recall": 1.0, "f1": 1.0}
    assert set_scores({"b"}, {"a"}) == {"precision": 0.0, "recall": 0.0, "f1": 0.0}


@pytest.mark.parametrize(
    ("phi", "true", "expected"),
    [
        (set(), set(), (1.0, 1.0, 1.0)),  # nothing claimed, nothing to find: exactly right
        (set(), {"a"}, (0.0, 0.0, 0.0)),  # nothing claimed, something missed
        ({"a"}, set(), (0.0, 1.0, 0.0)),  # nothing to recover; the claim is wrong
    ],
)
def test_empty_set_conventions(phi, true, expected):
    scores = set_scores(phi, true)
    assert (scores["precision"], scores["recall"], scores["f1"]) == expected


def test_score_phi_against_effects_and_relevant():
    scores = score_phi({"hasBlueKey"}, truth({"blueDoorOpen"}, {"hasBlueKey", "blueDoorOpen"}))
    assert scores["effects"] == {"precision": 0.0, "recall": 0.0, "f1": 0.0}
    assert scores["relevant"] == pytest.approx({"precision": 1.0, "recall": 0.5, "f1": 2 / 3})


def test_phi_scores_per_option_missing_phi_is_empty_unknown_option_ignored():
    truths = ground_truth(corridor())
    learned = {"getRedKey": {"hasRedKey"}, "getPurpleKey": {"x"}}
    scores = phi_scores(learned, truths)
    assert list(scores) == ["getRedKey", "openRedDoor"]
    assert scores["getRedKey"]["effects"]["f1"] == 1.0
    assert scores["openRedDoor"]["relevant"] == {"precision": 0.0, "recall": 0.0, "f1": 0.0}
    mean = mean_phi_scores(scores)
    assert mean["effects"]["f1"] == 0.5 and mean["relevant"]["recall"] == 0.5
    assert all(math.isnan(v) for v in mean_phi_scores({})["effects"].values())


def test_oracle_sets_score_perfectly_on_relevant():
    truths = ground_truth(corridor())
    oracle = oracle_sets(truths)
    assert oracle == {"getRedKey": {"hasRedKey"}, "openRedDoor": {"hasRedKey", "redDoorOpen"}}
    assert all(s["relevant"]["f1"] == 1.0 for s in phi_scores(oracle, truths).values())


def test_random_sets_keep_sizes_and_draw_from_the_domain():
    names = tuple(f"v{i}" for i in range(10))
    learned = {"b": {"v1", "v2", "v3"}, "a": set(), "c": {f"w{i}" for i in range(12)}}
    first = random_sets(learned, names, np.random.default_rng(7))
    again = random_sets(dict(reversed(learned.items())), names, np.random.default_rng(7))
    assert first == again  # options in name order: the input order does not matter
    assert {k: len(v) for k, v in first.items()} == {"a": 0, "b": 3, "c": 10}  # capped at the domain
    assert all(v <= set(names) for v in first.values())
    draws = [random_sets({"o": {"x"}}, names, np.random.default_rng(s))["o"] for s in range(200)]
    assert {n for d in draws for n in d} == set(names)  # every variable can be drawn
