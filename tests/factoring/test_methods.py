"""The method registry: every method is one class, every experiment reads the one list, the glossary
table of the docs (docs/factoring.md) names each, and the controls are what their glossary says."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

from factoring import methods
from factoring.methods import AllVariables, PhiMethod, RandomPhi, SizeMatchedRandomPhi, TestBed, compare
from tests.factoring.toy_domains import corridor

METHODS_PAGE = (
    Path(__file__).resolve().parents[2] / "docs" / "factoring.md"
)  # its "methods every experiment compares"


def bed(learned=None, effects=None):
    """Two corridor test domains, the red corridor's options transferred, a learner that records calls."""
    source = corridor(colour="red").options()
    test = [corridor(colour="red"), corridor(length=9, key=3, door=5, start=1, colour="red")]
    calls = []

    def learn(j, options, sets):
        calls.append((j, [o.name for o in options], sets))
        return np.full(3, float(len(options)))

    names = list(test[0].variable_names)
    return TestBed(
        test,
        source,
        learn,
        factor=lambda j, sets: [o for o in source if o.name in sets],
        oracle=lambda j: {o.name: frozenset(names[:1]) for o in source},
        pool=lambda j: names,
        draw=lambda j, stream: np.random.default_rng([j, stream]),
        learned=learned,
        learned_effects=effects if effects is not None else learned,
    ), calls


def test_every_registered_method_has_a_name_label_and_glossary_and_is_in_the_docs():
    text = METHODS_PAGE.read_text(encoding="utf-8")
    table = set(re.findall(r"^\| `([a-z_]+)` \|", text, flags=re.M))
    for name, entry in methods.glossary().items():
        assert entry and methods.label(name)
        assert name in table, f"the method table of docs/{METHODS_PAGE.name} lacks {name}"


def test_the_size_matched_control_draws_as_many_variables_as_the_learned_phi():
    learned = {"getRedKey": frozenset({"x", "hasRedKey"}), "openRedDoor": frozenset({"hasRedKey"})}
    b, _ = bed(learned)
    for j in range(2):
        drawn = SizeMatchedRandomPhi().sets(b, j)
        assert {o: len(v) for o, v in drawn.items()} == {o: len(v) for o, v in learned.items()}
        oracle_sized = RandomPhi().sets(b, j)
        assert all(len(v) == 1 for v in oracle_sized.values())


def test_all_variables_gives_every_option_of_the_truth_every_variable():
    b, _ = bed()
    sets = AllVariables().sets(b, 0)
    assert set(sets) == set(b.oracle(0)) and all(v == frozenset(b.pool(0)) for v in sets.values())


def test_history_methods_need_the_learned_phi():
    b, _ = bed()
    with pytest.raises(ValueError, match="learned phi"):
        SizeMatchedRandomPhi().sets(b, 0)


def test_compare_runs_each_method_in_each_test_domain_in_order():
    b, calls = bed({"getRedKey": frozenset({"x"})})
    curves = compare(b, methods.once() + methods.matched())
    assert list(curves) == [m.name for m in methods.applicable(methods.compared())]  # no frame: no hand_frame
    assert all(c.shape == (2, 3) for c in curves.values())
    assert [j for j, _, _ in calls] == sorted(j for j, _, _ in calls)  # domain by domain


def test_the_effects_only_control_keeps_the_learned_phi_that_the_learner_says_changes():
    learned = {
        "getRedKey": frozenset({"x", "hasRedKey"}),
        "openRedDoor": frozenset({"hasRedKey", "redDoorOpen"}),
    }
    effects = {"getRedKey": frozenset({"hasRedKey"}), "openRedDoor": frozenset({"redDoorOpen", "x"})}
    b, _ = bed(learned, effects)
    assert methods.EffectsOnlyPhi().sets(b, 0) == {
        "getRedKey": frozenset({"hasRedKey"}),
        "openRedDoor": frozenset({"redDoorOpen"}),  # x is an effect the learned phi does not hold
    }
    b.learned_effects = None
    with pytest.raises(ValueError, match="effects"):
        methods.EffectsOnlyPhi().sets(b, 0)


def test_register_adds_a_method_every_reader_sees_and_refuses_a_second_of_one_name():
    class Nothing(PhiMethod):
        name, label, glossary = "nothing_phi", "nothing", "φ = no variable."

        def sets(self, bed, j):
            return {}

    try:
        methods.register(Nothing())
        assert "nothing_phi" in [m.name for m in methods.once()] and "nothing_phi" in methods.glossary()
        with pytest.raises(ValueError, match="already registered"):
            methods.register(Nothing())
    finally:
        methods.unregister("nothing_phi")
    assert "nothing_phi" not in methods.glossary()
    with pytest.raises(ValueError, match="built-in"):
        methods.unregister("oracle")
