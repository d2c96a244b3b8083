"""The unfactored baseline reuses the run without options exactly where it is that run."""

from __future__ import annotations

import numpy as np

from factoring.methods import TestBed, baseline_curves, initiable_nowhere, method
from factoring.smdp import SMDPConfig, smdp_q_learning
from tests.factoring.toy_domains import corridor

CONFIG = SMDPConfig(n_episodes=40, max_steps=40)


def rng_for(key):
    return np.random.default_rng([11, *[{"train": 1, "test": 2}.get(k, k) for k in key]])


def unfactored_options(domain, source):
    """The unfactored method's options in ``domain``, as the registry makes them."""
    return method("unfactored").options_for(TestBed([domain], source, learn=None), 0)[0]


def test_options_of_a_colour_the_domain_lacks_start_nowhere_and_reuse_the_none_curve():
    source = corridor(colour="red").options()
    red, green = corridor(length=9, key=3, door=5, start=1, colour="red"), corridor(colour="green")
    assert not initiable_nowhere(red, unfactored_options(red, source))
    assert initiable_nowhere(green, unfactored_options(green, source))
    assert initiable_nowhere(green, [])

    curves = baseline_curves(source, [red, green], CONFIG, rng_for)
    # What the shortcut stands for: learning with options that never start is learning without them.
    direct = smdp_q_learning(green, unfactored_options(green, source), rng_for(("test", 1)), CONFIG)
    np.testing.assert_array_equal(curves["unfactored"][1], direct.episode_rewards)
    np.testing.assert_array_equal(curves["unfactored"][1], curves["none"][1])
    # Where they do start, the run is learned, and differs from the run without options.
    learned = smdp_q_learning(red, unfactored_options(red, source), rng_for(("test", 0)), CONFIG)
    np.testing.assert_array_equal(curves["unfactored"][0], learned.episode_rewards)
    assert not np.array_equal(curves["unfactored"][0], curves["none"][0])


def test_without_the_none_curve_unfactored_is_learned():
    source = corridor(colour="red").options()
    green = corridor(colour="green")
    only = baseline_curves(source, [green], CONFIG, rng_for, methods=("unfactored",))
    both = baseline_curves(source, [green], CONFIG, rng_for)
    np.testing.assert_array_equal(only["unfactored"], both["unfactored"])


def test_a_domain_without_an_observation_table_is_never_taken_for_one_without_options():
    class Untabled:
        variable_names = ("x",)

        def observation_table(self):
            return None

    assert not initiable_nowhere(Untabled(), [])
