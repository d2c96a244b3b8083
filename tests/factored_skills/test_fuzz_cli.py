"""Fuzzing the command line and both layout readers (hypothesis, bounded and derandomised).

Whatever the arguments or the layout text, the answer is exit 0 or a one-line error with exit 2: never a
traceback, never a file changed outside ``--out`` (the working folder, the input files, a file beside
them and a symbolic-link loop are all checked byte for byte).

Budgets are kept tiny so that an argument list that happens to be valid finishes in about a second;
sizes the lead's later phase bounds (``--seeds 10**9``, ``--n-values 100000``) are left out of the pools.
"""

from __future__ import annotations

import contextlib
import io
import os
import tempfile
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from factored_skills.cli import main
from factoring.sweep.progress import is_progress_line
from scenes.errors import LayoutError
from scenes.grid_files import load_layout
from scenes.grid_sampler import suite_layout
from scenes.kitchen_dataset import load_kitchen_layout
from scenes.kitchen_layout import load_layout_file

FUZZ = settings(
    max_examples=60, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow]
)

GRID = ["grid initial", "grid grouping", "grid gridsize", "grid redundant", "grid noisy"]
TINY = ["--seeds", "1", "--train-domains", "1", "--test-domains", "1", "--episodes", "2", "--max-steps", "20"]

INTS = ["-1", "0", "1", "2", "x", "", "1e20", "2.5"]
FLOATS = ["nan", "inf", "-inf", "0.5", "-1", "1e999", "abc", "0"]
INPUTS = {  # file name -> content; "zero" means /dev/zero, "missing" a path that does not exist
    "deep.json": "[" * 100_000 + "]" * 100_000,
    "dup.json": '{"episodes": 2, "episodes": 3}',
    "nan.json": '{"alpha": NaN}',
    "list.json": "[1]",
    "ok.json": '{"episodes": 2}',
    "bad.json": "{episodes: 2",
}
GRID_FLAGS = {
    "--seeds": ["0", "-3", "x", "2"],
    "--episodes": INTS,
    "--train-domains": INTS,
    "--test-domains": INTS,
    "--max-steps": INTS,
    "--alpha": FLOATS,
    "--gamma": FLOATS,
    "--threshold": FLOATS,
    "--min-impurity-decrease": FLOATS,
    "--branch": ["any", "executed", "x"],
    "--view-size": ["3", "4", "x"],
    "--n-values": ["0", "0,2", "4,,8", "x", "-1"],
    "--preset": ["quick", "huge"],
    "--config": ["CONFIG"],
    "--workers": ["1", "0", "x"],
    "--ray": ["headnode", "127.0.0.1:1"],
    "--bogus": ["1"],
}


def _files(root: Path) -> dict[str, bytes | str]:
    """Every entry under ``root`` except ``out``: file bytes, or a link's target."""
    found: dict[str, bytes | str] = {}
    for path in sorted(root.rglob("*")):
        relative = path.relative_to(root)
        if relative.parts[0] == "out":
            continue
        if path.is_symlink():
            found[str(relative)] = os.readlink(path)
        elif path.is_file():
            found[str(relative)] = path.read_bytes()
        else:
            found[str(relative)] = "<dir>"
    return found


def _resolve(value: str, root: Path, config: str) -> str:
    """Placeholders to paths in ``root``: OUT (a fresh folder), CONFIG, and the planted obstacles."""
    named = {"OUT": "out", "loop": "loop", "loop/sub": "loop/sub", "taken": "taken"}
    return str(root / named[value]) if value in named else config if value == "CONFIG" else value


@st.composite
def command_lines(draw) -> tuple[list[str], str]:
    """An argument list (with placeholders for paths in the example's folder) and the config it names."""
    command = draw(
        st.sampled_from([*GRID, "kitchen run", "kitchen render", "grid demo", "report", "grid nope"])
    )
    out = draw(st.sampled_from(["OUT", "OUT", "", "loop", "taken", "/dev/null/x", "loop/sub"]))
    config = draw(st.sampled_from([*INPUTS, "/dev/zero", "missing.json"]))
    argv = command.split()
    if command in GRID:
        argv += TINY + ["--workers", "1"]
        for flag in draw(st.lists(st.sampled_from(sorted(GRID_FLAGS)), min_size=1, max_size=3)):
            argv += [flag, draw(st.sampled_from(GRID_FLAGS[flag]))]
        argv += draw(st.sampled_from([[], ["--resume"]])) + ["--out", out]
    elif command == "kitchen run":  # always one setting refused before any kitchen is built
        argv += ["--seeds", "1", "--train-layouts", "1", "--test-layouts", "1", "--episodes", "2"]
        argv += ["--test-starts", draw(st.sampled_from(["0", "-1", "x", "100000"])), "--out", out]
    elif command == "kitchen render":  # the layout is always one the reader refuses
        argv += ["--layout", draw(st.sampled_from(["test/99", "nope", "/dev/zero", "CONFIG", "train/x"]))]
        argv += ["--fps", draw(st.sampled_from(["inf", "nan", "0", "4", "x"]))]
        argv += [
            "--seed",
            draw(st.sampled_from(["-1", "x", "3"])),
            "--size",
            draw(st.sampled_from(["5", "16"])),
        ]
        argv += ["--out", out]
    elif command == "grid demo":
        argv += [
            "--seed",
            draw(st.sampled_from(["-1", "0", "x"])),
            "--domains",
            draw(st.sampled_from(["0", "1", "51"])),
        ]
        argv += ["--out", out]
    elif command == "report":
        argv += [out]
    return argv, config


def _run(argv: list[str]) -> tuple[int, str]:
    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        try:
            code = main(argv)
        except SystemExit as exc:  # argparse's own --help; never raised for bad input
            code = int(exc.code or 0)
    return code, err.getvalue()


@FUZZ
@given(command_lines())
def test_any_command_line_is_exit_0_or_one_line_and_touches_nothing_outside_out(case):
    argv, config = case
    with tempfile.TemporaryDirectory() as folder:
        root = Path(folder)
        for name, text in INPUTS.items():
            (root / name).write_text(text)
        (root / "taken").write_text("a file, not a folder")
        (root / "loop").symlink_to(root / "loop")
        (root / "cwd").mkdir()
        config_path = config if config.startswith("/") else str(root / config)
        argv = [_resolve(a, root, config_path) for a in argv]
        before = _files(root)
        previous = os.getcwd()
        os.chdir(root / "cwd")  # an --out of "" must not write here
        try:
            code, err = _run(argv)
        finally:
            os.chdir(previous)
        assert code in (0, 2), (argv, code, err)
        assert "Traceback" not in err, err
        if code == 2:
            lines = [
                line
                for line in err.replace("\r", "\n").splitlines()
                if line.strip() and not is_progress_line(line)
            ]
            assert len(lines) == 1 and lines[0].startswith("error: "), (argv, err)
        assert _files(root) == before, f"{argv} changed files outside --out"


def _layout_texts(valid: str) -> st.SearchStrategy[str]:
    """Text near a valid layout document: cut, spliced, nested, duplicated, or arbitrary."""
    cut = st.integers(0, len(valid)).map(lambda i: valid[:i])
    spliced = st.tuples(st.integers(0, len(valid)), st.text(max_size=8)).map(
        lambda t: valid[: t[0]] + t[1] + valid[t[0] :]
    )
    nested = st.integers(1, 3000).map(lambda n: "[" * n + "]" * n)
    doubled = st.just(valid.replace("{", '{"name": "x", "name": "y", ', 1))
    constants = st.sampled_from(["NaN", "Infinity", "-Infinity", "1e999", "1" * 5000]).map(
        lambda c: valid.replace("0", c, 1)
    )
    return st.one_of(cut, spliced, nested, doubled, constants, st.text(max_size=100))


#: Per layout kind: a valid layout (its class reads the JSON text) and the kind's file reader.
READERS = {
    "grid": (suite_layout(0, "train", 0), load_layout),
    "kitchen": (load_kitchen_layout("test/0"), load_layout_file),
}


def _one_line_or_layout(read, text: str, kind: type) -> None:
    try:
        assert isinstance(read(text), kind)
    except LayoutError as exc:
        assert str(exc) and "\n" not in str(exc), str(exc)


@pytest.mark.parametrize(("layout", "read_file"), READERS.values(), ids=READERS.keys())
@settings(max_examples=30, deadline=None, derandomize=True)
@given(data=st.data())
def test_each_layout_reader_gives_a_layout_or_one_layout_error(layout, read_file, data):
    kind = type(layout)
    text = data.draw(_layout_texts(layout.to_json()))
    _one_line_or_layout(kind.from_json, text, kind)
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "layout.json"
        path.write_text(text, encoding="utf-8")
        _one_line_or_layout(lambda _: read_file(path), text, kind)
