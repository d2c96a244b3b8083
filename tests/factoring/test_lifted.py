"""Object-class (lifted) variables: nearest instance, some instance, relations, bindings."""

from __future__ import annotations

import numpy as np
import pytest

from factoring.lifted import ObjectClasses, lift

NAMES = (
    "agent.x",
    "Mug_1.distance",
    "Mug_1.isPickedUp",
    "Mug_1.parentReceptacle",
    "Mug_2.distance",
    "Mug_2.isPickedUp",
    "Mug_2.parentReceptacle",
    "Sink.distance",
    "Sink.receptacle",
    "CounterTop_1.distance",
    "CounterTop_1.receptacle",
)
GROUPS = {n: n.partition(".")[0] for n in NAMES}
CLASSES = {"Mug_1": "Mug", "Mug_2": "Mug", "Sink": "Sink", "CounterTop_1": "CounterTop"}
REFERENTS = {
    "Mug_1.parentReceptacle": {0.0: ("CounterTop_1",), 2.0: ("Sink",)},
    "Mug_2.parentReceptacle": {0.0: ("CounterTop_1",), 2.0: ("Sink",)},
}
ROWS = np.array(
    [
        # x, m1 d, held, rec, m2 d, held, rec, sink d, rec, counter d, rec
        [0, 2.0, 0, 0, 1.0, 0, 0, 3.0, 1, 1.0, 1],  # both mugs on the counter, Mug_2 nearer
        [1, 0.5, 1, -1, 1.5, 0, 0, 2.0, 1, 1.0, 1],  # Mug_1 held
        [2, 1.0, 0, 2, 1.5, 0, 0, 1.0, 1, 1.0, 1],  # Mug_1 in the sink
    ],
    dtype=float,
)


def lifted():
    return lift(NAMES, GROUPS, ROWS, ObjectClasses(CLASSES, ("distance",), REFERENTS))


def column(table, name):
    return table.observations[:, table.variable_names.index(name)].tolist()


def test_class_variables_replace_the_instances_and_keep_the_rest():
    table = lifted()
    assert "agent.x" in table.variable_names
    assert not any(name.startswith(("Mug_1", "Mug_2")) for name in table.variable_names)
    assert table.instances["Mug"] == ("Mug_1", "Mug_2")


def test_egocentric_attributes_read_the_nearest_instance_and_bind_it():
    table = lifted()
    assert column(table, "Mug.distance") == [1.0, 0.5, 1.0]
    assert table.bound["Mug"].tolist() == [1, 0, 0]  # Mug_2, then Mug_1 (held), then a tie: the first


def test_flags_say_some_instance_and_relations_name_the_receptacle_class():
    table = lifted()
    assert column(table, "Mug.isPickedUp") == [0.0, 1.0, 0.0]
    assert column(table, "Mug.on.Sink") == [0.0, 0.0, 1.0]
    assert column(table, "Mug.on.CounterTop") == [1.0, 1.0, 1.0]  # the other mug stays on the counter
    assert table.referents["Mug.on.Sink"] == {1.0: ("Sink",)}
    assert table.variable_groups["Mug.on.Sink"] == "Mug.on"
    assert table.variable_groups["Mug.distance"] == "Mug"


def test_one_instance_or_four_give_the_same_names():
    single = lift(
        [n for n in NAMES if not n.startswith("Mug_2")],
        GROUPS,
        ROWS[:, [i for i, n in enumerate(NAMES) if not n.startswith("Mug_2")]],
        ObjectClasses(CLASSES, ("distance",), REFERENTS),
    )
    assert single.variable_names == lifted().variable_names


def test_a_referent_without_a_class_and_an_unrankable_class_are_refused():
    bad = {"Mug_1.parentReceptacle": {2.0: ("Basin",)}}
    with pytest.raises(ValueError, match="'Basin', which has no class"):
        lift(NAMES, GROUPS, ROWS, ObjectClasses(CLASSES, ("distance",), bad))
    keep = [i for i, n in enumerate(NAMES) if n != "Mug_2.distance"]
    with pytest.raises(ValueError, match="cannot rank its instances"):
        lift(
            [NAMES[i] for i in keep], GROUPS, ROWS[:, keep], ObjectClasses(CLASSES, ("distance",), REFERENTS)
        )
