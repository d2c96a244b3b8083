"""User JSON: size-capped reads, strict parsing (duplicate keys, non-finite numbers, nesting depth)."""

from __future__ import annotations

import json
import os

import pytest

from scenes.json_input import MAX_DEPTH, JSONInputError, parse, read_capped


def test_a_file_is_read_up_to_the_cap_and_refused_past_it(tmp_path):
    path = tmp_path / "a.json"
    path.write_text('{"a": 1}')
    assert read_capped(path, limit=8) == '{"a": 1}'
    with pytest.raises(JSONInputError, match="larger than"):
        read_capped(path, limit=7)


@pytest.mark.skipif(not os.path.exists("/dev/zero"), reason="needs /dev/zero")
def test_an_endless_file_is_refused_not_read_forever():
    with pytest.raises(JSONInputError, match="larger than 4 MB"):
        read_capped("/dev/zero")


@pytest.mark.parametrize(
    "text,message",
    [
        ('{"seeds": 2, "seeds": 3}', "duplicate key 'seeds'"),
        ('{"a": {"b": 1, "b": 1}}', "duplicate key 'b'"),
        ('{"threshold": NaN}', "NaN is not a JSON number"),
        ("[Infinity]", "Infinity is not a JSON number"),
        ("[-Infinity]", "-Infinity is not a JSON number"),
        ("[1e999]", "1e999 is too large for a number"),
        ("[" * 100_000 + "]" * 100_000, f"nested deeper than {MAX_DEPTH} levels"),
        ("[" * (MAX_DEPTH + 1) + "]" * (MAX_DEPTH + 1), f"nested deeper than {MAX_DEPTH} levels"),
        ("1" * 5000, "digits"),
    ],
)
def test_strict_parsing_refuses_what_json_loads_lets_through(text, message):
    with pytest.raises(JSONInputError, match=message):
        parse(text)


def test_plain_json_parses_as_json_loads_does_and_syntax_errors_keep_their_position():
    text = (
        '{"a": [1, 2.5, -0.0, null, true], "b": {"c": "d"}, "e": '
        + "[" * (MAX_DEPTH - 2)
        + "]" * (MAX_DEPTH - 2)
        + "}"
    )
    assert parse(text) == json.loads(text)
    with pytest.raises(json.JSONDecodeError) as info:
        parse('{"a": 1,\n "b": }')
    assert info.value.lineno == 2
