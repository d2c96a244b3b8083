"""The result codec: exact round trips of every kind of value a unit returns, and no code from a payload."""

from __future__ import annotations

import dataclasses
import io
import json
import math
import sys
import zipfile

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from sklearn.tree import DecisionTreeClassifier

from factoring.sweep.codec import CodecError, ResultCodec


@dataclasses.dataclass
class Point:
    x: float
    tags: tuple[str, ...]
    extra: dict = dataclasses.field(default_factory=dict)


@dataclasses.dataclass(frozen=True)
class Frozen:
    point: Point
    n: int = 0

    def __post_init__(self) -> None:
        if self.n < 0:
            raise ValueError("n must be >= 0")


@dataclasses.dataclass
class Unlisted:
    value: int


CODEC = ResultCodec((f"{__name__}:Point", f"{__name__}:Frozen"))


def same(a, b, where="value") -> None:
    """Equal values of exactly the same types, all the way down (arrays: dtype, shape, order, bits)."""
    assert type(a) is type(b), (where, type(a), type(b))
    if isinstance(a, np.ndarray):
        assert (a.dtype, a.shape, a.flags.f_contiguous) == (b.dtype, b.shape, b.flags.f_contiguous), where
        assert a.tobytes() == b.tobytes(), where
    elif isinstance(a, dict):
        assert list(a) == list(b), where
        for key in a:
            same(a[key], b[key], f"{where}[{key!r}]")
    elif isinstance(a, (list, tuple)):
        assert len(a) == len(b), where
        for i, (x, y) in enumerate(zip(a, b)):
            same(x, y, f"{where}[{i}]")
    elif dataclasses.is_dataclass(a):
        same(vars(a), vars(b), where)
    elif isinstance(a, DecisionTreeClassifier):
        left, right = dict(vars(a)), dict(vars(b))
        tree_a, tree_b = left.pop("tree_"), right.pop("tree_")
        same(left, right, f"{where} attributes")
        same(tree_a.__reduce__()[1:], tree_b.__reduce__()[1:], f"{where}.tree_")
    elif isinstance(a, float) and math.isnan(a):
        assert math.isnan(b), where
    else:
        assert a == b, where


def round_trip(value, codec=CODEC):
    data = codec.encode(value)
    back = codec.decode(data)
    same(value, back)
    assert codec.encode(back) == data, "equal values must encode to equal bytes"
    return back


def fitted_tree() -> DecisionTreeClassifier:
    rng = np.random.default_rng(0)
    x = rng.integers(0, 3, size=(200, 5)).astype(float)
    y = (x[:, 1] + x[:, 3] > 2).astype(int)
    return DecisionTreeClassifier(random_state=0, min_impurity_decrease=0.01).fit(x, y)


def test_containers_keys_and_scalars_round_trip_with_their_exact_types():
    value = {
        "tuple": (1, "a", (2.5, None)),
        "set": {3, 1, 2},
        "frozen": frozenset({"x", "y"}),
        "int keys": {3: "three", -1: "minus one"},
        "tuple keys": {(0, 1, 2): np.arange(3.0), (4,): np.zeros(2)},
        "$looks like a tag": {"$tuple": [1]},
        "floats": [0.1, -0.0, 1e308, math.inf, -math.inf, 5e-324],
        "numpy scalars": [
            np.int64(7),
            np.float32(0.1),
            np.float64(np.nan),
            np.bool_(True),
            np.uint8(255),
            np.str_("hi"),
        ],
        "empty": [[], {}, (), set(), ""],
        "big int": 2**100,
    }
    back = round_trip(value)
    assert math.isnan(back["numpy scalars"][2]) and list(back) == list(value)


@pytest.mark.parametrize(
    "array",
    [
        np.arange(5, dtype=np.int8),
        np.linspace(0, 1, 7),
        np.array([np.nan, 1.0]),
        np.zeros((0, 3)),
        np.array(3.5),
        np.arange(100.0).reshape(10, 10),
        np.asfortranarray(np.arange(12.0).reshape(3, 4)),
        np.arange(12).reshape(3, 4)[:, ::2],
        np.array([True, False]),
        np.array(["red", "blue"]),
        np.random.default_rng(1).normal(size=(50, 40)).astype(np.float32),
    ],
    ids=lambda a: f"{a.dtype}{a.shape}",
)
def test_arrays_round_trip_bit_for_bit(array):
    round_trip({"a": array})


def test_registered_dataclasses_are_rebuilt_field_by_field_without_running_init():
    point = Point(1.5, ("hasKey",), {"n": np.arange(3)})
    back = round_trip([Frozen(point, 3), point])
    assert isinstance(back[0], Frozen) and isinstance(back[0].point, Point)
    with pytest.raises(dataclasses.FrozenInstanceError):
        back[0].n = 4


def test_a_fitted_decision_tree_round_trips_and_predicts_the_same():
    tree = fitted_tree()
    back = round_trip({"trees": {2: (tree, ("x", "y"))}})["trees"][2][0]
    grid = np.random.default_rng(2).integers(0, 3, size=(500, 5)).astype(float)
    np.testing.assert_array_equal(back.predict(grid), tree.predict(grid))
    assert back.get_params() == tree.get_params()


@pytest.mark.parametrize(
    "value,message",
    [
        (Unlisted(1), "is not among the result types"),
        (np.array([object()]), "cannot hold an array of dtype object"),
        ({"f": lambda: 1}, "cannot hold builtins.function"),
        ([{1, 2}, io.BytesIO()], r"cannot hold _io.BytesIO \(at result\[1\]\)"),
        (DecisionTreeClassifier(), "unfitted decision tree"),
    ],
)
def test_values_the_codec_cannot_store_are_refused_when_saved(value, message):
    with pytest.raises(TypeError, match=message):
        CODEC.encode(value)


def _payload(value_json, arrays=()) -> bytes:
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w") as archive:
        structure = {"format": "factored-skills/result", "version": 1, "value": value_json}
        archive.writestr("structure.json", json.dumps(structure))
        for i, (array, allow_pickle) in enumerate(arrays):
            with archive.open(f"a{i}.npy", "w") as member:
                np.lib.format.write_array(member, array, allow_pickle=allow_pickle)
    return buffer.getvalue()


def test_a_payload_naming_an_unlisted_class_is_refused_without_importing_it():
    module = "tests.factoring.never_imported_by_the_codec"
    for name in (f"{module}:Thing", "os:system", "subprocess:Popen", f"{__name__}:Unlisted"):
        with pytest.raises(CodecError, match="is not among the types this program rebuilds"):
            CODEC.decode(_payload({"$dataclass": name, "fields": {}}))
    assert module not in sys.modules


@pytest.mark.parametrize(
    "build,message",
    [
        (lambda: b"\x80\x04K\x01.", "no zip signature"),  # a pickle
        (lambda: _payload({"$array": "a0"}, [(np.array([{1}], dtype=object), True)]), "allow_pickle"),
        (lambda: _payload({"$array": "a7"}), "names no member"),
        (lambda: _payload({"$array": ["|O", [1], [1]]}), "not a plain number type"),
        (lambda: _payload({"$array": ["<f8", [2], [1.0]]}), "do not match its shape"),
        (lambda: _payload({"$dataclass": f"{__name__}:Point", "fields": {"x": 1}}), "fields"),
        (lambda: _payload({"$tuple": [1], "$set": [2]}), "malformed tag"),
        (lambda: _payload({"$eval": "print(1)"}), "unknown or malformed tag '\\$eval'"),
        (lambda: _payload({"$float": "1e999"}), "is not nan, inf or -inf"),
        (lambda: _payload({"$set": [[1, 2]]}), "unhashable"),
    ],
)
def test_malformed_payloads_are_one_codec_error(build, message):
    with pytest.raises(CodecError, match=message):
        CODEC.decode(build())


def test_deep_nesting_and_compressed_members_are_refused():
    deep = CODEC.encode(None).replace(b'"value":null', b'"value":' + b"[" * 100_000 + b"]" * 100_000)
    with pytest.raises(CodecError):
        CODEC.decode(deep)
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w", zipfile.ZIP_DEFLATED) as archive:
        archive.writestr("structure.json", b'{"format":"factored-skills/result","version":1,"value":null}')
    with pytest.raises(CodecError, match="compressed"):
        CODEC.decode(buffer.getvalue())


def _crafted_tree(edit) -> bytes:
    """An encoded tree whose JSON structure ``edit`` changed (its array members kept as they are)."""
    original = CODEC.encode(fitted_tree())
    buffer = io.BytesIO()
    with zipfile.ZipFile(io.BytesIO(original)) as source, zipfile.ZipFile(buffer, "w") as out:
        structure = json.loads(source.read("structure.json"))
        edit(structure["value"])
        for info in source.infolist():
            out.writestr(
                info, json.dumps(structure) if info.filename == "structure.json" else source.read(info)
            )
    return buffer.getvalue()


def _set_node(field, value):
    def edit(tree):
        column = tree["nodes"][field]["$array"]
        column[2][0] = value

    return edit


@pytest.mark.parametrize(
    "edit,message",
    [
        (_set_node("left_child", 10**6), "child index out of range"),
        (_set_node("left_child", 0), "child index out of range"),
        (_set_node("feature", 99), "split feature out of range"),
        (lambda tree: tree["attributes"].update({"predict": 1}), "tree attributes"),
        (lambda tree: tree.update({"node_count": 2}), "nodes"),
    ],
)
def test_a_crafted_tree_is_refused_before_scikit_learn_sees_it(edit, message):
    with pytest.raises(CodecError, match=message):
        CODEC.decode(_crafted_tree(edit))


@settings(max_examples=60, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
@given(st.data())
def test_any_damage_to_a_payload_decodes_or_is_one_codec_error(data):
    payload = bytearray(
        CODEC.encode({"run": Frozen(Point(2.0, ("a",)), 1), "tree": fitted_tree(), "x": np.arange(40.0)})
    )
    for _ in range(data.draw(st.integers(1, 4))):
        i = data.draw(st.integers(0, len(payload) - 1))
        payload[i] = data.draw(st.integers(0, 255))
    try:
        CODEC.decode(bytes(payload))
    except CodecError:
        pass
