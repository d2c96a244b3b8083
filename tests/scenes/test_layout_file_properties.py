"""Property tests both layout kinds share: no edit or truncation of a layout document gets past the reader.

Each test runs for the grid and the kitchen layouts (:data:`tests.scenes.layout_documents.KINDS`):

- removing any field is an :class:`InvalidLayoutError` naming it, except where the kind documents a
  default ('format' and 'version' of a grid layout, read as the current ones) or an optional field (a
  kitchen's 'name', 'counter_appliances' and 'island');
- replacing any field or entry by a value of another JSON type is an :class:`InvalidLayoutError` naming
  the top-level field it sits in (or, for a field compared with ``==``, saying its value is unsupported);
- after arbitrary edits (nodes replaced by any JSON value, huge integers and NaN included, or removed) a
  document parses to a layout that survives a JSON round trip, or is refused with a one-line
  :class:`LayoutError` — never another exception;
- every proper prefix of a layout's JSON text (as ``to_json`` writes it) is an :class:`InvalidLayoutError`
  saying it is not valid JSON, in one line.
"""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from scenes.errors import LayoutError
from tests.scenes.json_edits import DROP, apply_edits, get, nodes, put
from tests.scenes.layout_documents import KINDS, assert_one_line_layout_error, document_edits, wrong_type

PROPERTY = settings(max_examples=50, deadline=None, derandomize=True)
EACH_KIND = pytest.mark.parametrize("kind", KINDS.values(), ids=KINDS.keys())


@EACH_KIND
@PROPERTY
@given(data=st.data())
def test_a_dropped_field_is_named_or_has_its_documented_default(kind, data):
    doc = data.draw(kind.documents)
    path = data.draw(st.sampled_from([p for p in nodes(doc) if isinstance(p[-1], str)]))
    broken = put(doc, path, DROP)
    if path in kind.defaults:
        assert kind.parse(broken) == kind.parse(doc)
        return
    if path[-1] in kind.optional_keys:
        kind.parse(broken)
        return
    with pytest.raises(LayoutError) as info:
        kind.parse(broken)
    message = assert_one_line_layout_error(info.value)
    assert "missing field" in message and str(path[-1]) in message


@EACH_KIND
@PROPERTY
@given(data=st.data())
def test_a_field_of_the_wrong_type_is_named(kind, data):
    doc = data.draw(kind.documents)
    path = data.draw(st.sampled_from(nodes(doc)))
    original = get(doc, path)
    wrong = wrong_type(original).filter(lambda v: path not in kind.equality_checked or v != original)
    value = data.draw(wrong)
    with pytest.raises(LayoutError) as info:
        kind.parse(put(doc, path, value))
    message = assert_one_line_layout_error(info.value)
    assert str(path[0]) in message or (path in kind.equality_checked and "supported" in message)


@EACH_KIND
@PROPERTY
@given(data=st.data())
def test_arbitrary_edits_give_a_layout_or_a_layout_error(kind, data):
    doc = apply_edits(data.draw(kind.documents), data.draw(document_edits))
    try:
        layout = kind.parse(doc)
    except LayoutError as exc:
        assert_one_line_layout_error(exc, LayoutError)
    else:
        assert kind.from_json(layout.to_json()) == layout


@EACH_KIND
@PROPERTY
@given(data=st.data())
def test_truncated_json_text_is_named(kind, data):
    text = kind.from_dict(data.draw(kind.documents)).to_json().rstrip()  # the kitchen's is many lines
    cut = data.draw(st.integers(0, len(text) - 1))
    with pytest.raises(LayoutError) as info:
        kind.from_json(text[:cut])
    assert "not valid JSON" in assert_one_line_layout_error(info.value)
