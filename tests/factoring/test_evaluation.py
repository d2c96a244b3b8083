"""The unfactored baseline: the source options over the variables a test domain shares with them, and the\nrun without options reused exactly where that is their run."""

from __future__ import annotations

import numpy as np

from factoring.methods import TestBed, initiable_nowhere, method
from factoring.smdp import SMDPConfig, smdp_q_learning
from factoring.transfer import baseline_curves
from tests.factoring.toy_domains import corridor

CONFIG = SMDPConfig(n_episodes=40, max_steps=40)


def rng_for(key):
    return np.random.default_rng([11, *[{"train": 1, "test": 2}.get(k, k) for k in key]])


def unfactored_options(domain, source):
    """The unfactored method's options in ``domain``, as the registry makes them."""
    return method("unfactored").options_for(TestBed([domain], source, learn=None), 0)[0]


def test_options_read_the_shared_variables_and_start_where_their_values_recur():
    # A green corridor shares only x with the red one: the red options, read over x, start there.
    source = corridor(colour="red").options()
    green = corridor(colour="green")
    options = unfactored_options(green, source)
    assert [o.factored_state_set for o in options] == [("x",), ("x",)]
    assert all(o.policy_variables == ("x",) for o in options)
    assert not initiable_nowhere(green, options)
    curves = baseline_curves(source, [green], CONFIG, rng_for)
    learned = smdp_q_learning(green, options, rng_for(("test", 0)), CONFIG)
    np.testing.assert_array_equal(curves["unfactored"][0], learned.episode_rewards)
    assert not np.array_equal(curves["unfactored"][0], curves["none"][0])


def test_a_domain_with_every_source_variable_gets_the_options_as_they_are():
    source = corridor(colour="red").options()
    red = corridor(length=9, key=3, door=5, start=1, colour="red")
    options = unfactored_options(red, source)
    assert [o.factored_state_set for o in options] == [tuple(sorted(red.variable_names))] * 2
    assert [o.policy for o in options] == [o.policy for o in source]


def test_options_whose_shared_values_never_recur_start_nowhere_and_reuse_the_none_curve():
    # Both corridors have `wall` by name, but it holds another value in each: no source state recurs.
    source = corridor(colour="red", extras={"wall": 3}).options()
    other = corridor(length=9, key=3, door=5, start=1, colour="red", extras={"wall": 5})
    options = unfactored_options(other, source)
    assert all("wall" in o.factored_state_set for o in options)
    assert initiable_nowhere(other, options)
    assert initiable_nowhere(other, [])
    curves = baseline_curves(source, [other], CONFIG, rng_for)
    # What the shortcut stands for: learning with options that never start is learning without them.
    direct = smdp_q_learning(other, options, rng_for(("test", 0)), CONFIG)
    np.testing.assert_array_equal(curves["unfactored"][0], direct.episode_rewards)
    np.testing.assert_array_equal(curves["unfactored"][0], curves["none"][0])


def test_options_sharing_no_variable_are_left_out():
    class Elsewhere:  # a domain named in other words: nothing the red options read
        variable_names = ("position", "hasGreenKey", "greenDoorOpen")

    assert unfactored_options(Elsewhere(), corridor(colour="red").options()) == []


def test_without_the_none_curve_unfactored_is_learned():
    source = corridor(colour="red", extras={"wall": 3}).options()
    other = corridor(colour="red", extras={"wall": 5})
    only = baseline_curves(source, [other], CONFIG, rng_for, methods=("unfactored",))
    both = baseline_curves(source, [other], CONFIG, rng_for)
    np.testing.assert_array_equal(only["unfactored"], both["unfactored"])


def test_a_domain_without_an_observation_table_is_never_taken_for_one_without_options():
    class Untabled:
        variable_names = ("x",)

        def observation_table(self):
            return None

    assert not initiable_nowhere(Untabled(), [])
