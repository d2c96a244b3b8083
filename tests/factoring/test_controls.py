"""What the effects-only control reads: the effects a fitted φ learner names."""

from __future__ import annotations

import numpy as np

from factoring.controls import effects_only, learned_effects
from factoring.factorer import OptionFactorer
from factoring.learning import LearnSetting, learn_factored_sets
from factoring.phi_learners.cmi import CMIFactorer
from factoring.smdp import SMDPConfig
from tests.factoring.toy_domains import corridor


def fitted(factorer):
    domains = [corridor(), corridor(length=8, key=2, door=4)]
    setting = LearnSetting("own", SMDPConfig(n_episodes=60), factorer, None)
    codes = {"train": 1, "test": 2}
    rng_for = lambda key: np.random.default_rng([codes.get(k, k) for k in key])  # noqa: E731
    return learn_factored_sets(domains, setting, rng_for)[-1]


def test_the_g_test_learner_names_its_effects_and_they_are_inside_its_phi():
    step = fitted(CMIFactorer())
    effects = learned_effects(step.factorer)
    assert effects == step.factorer.effects_
    assert effects["getRedKey"] == {"hasRedKey"}
    for name, phi in effects_only(step.factored_sets, effects).items():
        assert phi <= step.factored_sets[name] and phi <= effects[name]


def test_the_trees_effects_are_algorithm_1_on_the_executed_side():
    step = fitted(OptionFactorer(random_state=0))
    effects = learned_effects(step.factorer)
    assert set(effects) == set(step.raw_factored_sets)
    for name, phi in effects.items():
        assert phi <= step.raw_factored_sets[name]  # the executed side is one of the sides 'any' reads
