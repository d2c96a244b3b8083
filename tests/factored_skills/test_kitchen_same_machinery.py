"""Every φ method of the kitchen run learns through the learned φ's own machinery (policy inputs, target view,
views), so a control given the learned φ itself reproduces the factored curve exactly."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from factored_skills.experiments.kitchen.evaluation import evaluate_unit
from factored_skills.experiments.kitchen.settings import EvalUnit, KitchenArgs
from factored_skills.experiments.kitchen.training import train_seed
from factoring import methods as registry
from factoring.sweep import Unit
from tests.factored_skills.learned_again import LearnedAgain

SMALL = replace(
    KitchenArgs(),
    train_layouts=2,
    train_starts=2,
    train_episodes=20,
    episodes=30,
    test_starts=1,
    seeds=1,
)


@pytest.mark.parametrize("policy_inputs", ["portable", "phi"])
def test_a_control_given_the_learned_phi_learns_the_factored_curve(policy_inputs):
    args = replace(SMALL, policy_inputs=policy_inputs)
    training = train_seed(args, 0)
    unit = EvalUnit.of(training, 0, "test/2", [0])
    registry.register(LearnedAgain())
    try:
        result = evaluate_unit((args, {Unit("eval", 0, part=0): unit}), Unit("eval", 0, part=0))
    finally:
        registry.unregister("learned_again")
    assert result.factored.shape == result.baselines["learned_again"].shape == (2, args.episodes)
    assert np.array_equal(result.factored, result.baselines["learned_again"])
