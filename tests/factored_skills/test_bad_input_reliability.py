"""Reliability findings of an adversarial tester: each test is one finding's reproducer.

Bad input is one line on stderr and exit 2, checked before anything under ``--out`` is touched (a
finished store, its ``.lock`` included, stays byte-identical); no link the run did not make is followed;
finished results are never lost. The first test is a property over the argument blocks themselves, so a
setting added later is covered without being listed here.
"""

from __future__ import annotations

import dataclasses
import json
import os
import shutil
import stat
from dataclasses import dataclass
from pathlib import Path
from typing import ClassVar

import pytest

from factored_skills.cli import COMMANDS, main, resolve_spec
from factored_skills.experiments.args import MAX_WORKERS, bounds_of, flag, memory_products
from factored_skills.experiments.grid.initial import InitialArgs
from factored_skills.reproduce import paste_blocks, write_pasted
from factored_skills.safe_io import input_files
from factored_skills.tune import _slug
from scenes.grid_files import save_layout
from scenes.grid_sampler import suite_layout
from tests.factored_skills.test_bad_input import TINY, fails_cleanly

RUN = [*TINY, "--workers", "1"]
EXPERIMENTS = sorted((s, c) for (s, c), (target, _) in COMMANDS.items() if target.endswith(":EXPERIMENT"))


@pytest.fixture(scope="module")
def done(tmp_path_factory) -> Path:
    """A finished tiny grid store, made once for the module."""
    out = tmp_path_factory.mktemp("done")
    assert main([*RUN, "--out", str(out)]) == 0
    return out


def state(folder: Path) -> dict[str, tuple[bytes, int]]:
    """Every file under ``folder``: its bytes and modification time (a rewritten ``.lock`` changes it)."""
    return {
        str(p.relative_to(folder)): (p.read_bytes(), p.stat().st_mtime_ns)
        for p in sorted(folder.rglob("*"))
        if p.is_file()
    }


def refused_untouched(argv: list[str], message: str, capsys, folder: Path) -> None:
    before = state(folder)
    fails_cleanly(argv, message, capsys)
    assert state(folder) == before, "a refused run touched --out"


def _out_of_bounds() -> list:
    cases = []
    for suite, command in EXPERIMENTS:
        spec = resolve_spec(suite, command)
        for name, (low, high) in bounds_of(spec.args).items():
            default = {f.name: f.default for f in dataclasses.fields(spec.args)}[name]
            integral = isinstance(default, int) or (isinstance(default, str) and isinstance(low, int))
            for side, value in (
                ("low", low - 1 if integral else low - abs(low) - 1.0),
                ("high", high + 1 if integral else high * 2 + 1.0),
            ):
                cases.append(
                    pytest.param(suite, command, name, value, id=f"{suite} {command} {flag(name)} {side}")
                )
    return cases


@pytest.mark.parametrize(("suite", "command", "name", "value"), _out_of_bounds())
def test_every_numeric_setting_out_of_bounds_is_one_line_and_the_store_stays_identical(
    done, capsys, suite, command, name, value
):
    refused_untouched(
        [suite, command, "--workers", "1", flag(name), str(value), "--out", str(done)],
        flag(name),
        capsys,
        done,
    )


def _products() -> list:
    cases = []
    for suite, command in EXPERIMENTS:
        spec = resolve_spec(suite, command)
        bounds = bounds_of(spec.args)
        for factors, _cap, _, _ in memory_products(spec.args):
            flags = [x for n in factors for x in (flag(n), str(int(bounds[n][1])))]
            cases.append(
                pytest.param([suite, command, *flags], id=f"{suite} {command} {' x '.join(factors)}")
            )
    return cases


@pytest.mark.parametrize("argv", _products())
def test_every_memory_product_is_capped_before_the_store_is_touched(done, capsys, argv):
    refused_untouched([*argv, "--workers", "1", "--out", str(done)], "GB per worker; at most", capsys, done)


def test_the_reported_reruns_that_emptied_a_finished_store_are_refused(done, capsys):
    for argv in (
        ["kitchen", "run", "--preset", "quick", "--train-episodes", "100000", "--max-steps", "10000"],
        ["grid", "redundant", "--preset", "quick", "--train-episodes", "100000", "--max-steps", "10000"],
    ):
        refused_untouched(
            [*argv, "--workers", "1", "--out", str(done)], "--train-episodes x --max-steps", capsys, done
        )


def test_a_new_numeric_setting_cannot_skip_the_checks():
    @dataclass(frozen=True)
    class Unbounded(InitialArgs):
        new_count: int = 3

    with pytest.raises(TypeError, match="needs an entry in a BOUNDS"):
        Unbounded()

    @dataclass(frozen=True)
    class MoreEpisodes(InitialArgs):
        BOUNDS: ClassVar = {"warmup_episodes": (0, 100_000)}
        warmup_episodes: int = 0

    with pytest.raises(ValueError, match="--warmup-episodes x --max-steps"):
        MoreEpisodes(warmup_episodes=100_000, max_steps=10_000)


def test_a_finished_store_rerun_with_other_settings_is_refused_and_kept_lock_included(done, capsys):
    argv = [*RUN, "--episodes", "21", "--out", str(done)]
    refused_untouched(
        argv, "holds a finished sweep with other settings (episodes: 20 there, 21 here)", capsys, done
    )


def test_a_rerun_with_its_own_settings_keeps_every_unit_until_it_is_replaced(
    done, tmp_path, monkeypatch, capsys
):
    out = tmp_path / "s"
    shutil.copytree(done, out, symlinks=True)
    units = {p.name: p.read_bytes() for p in (out / "units").glob("*.unit")}
    from factoring.sweep import runner

    real = runner.run_units

    def fail(payload, unit):
        raise OSError("simulated failure in a unit")

    def failing(function, *args, **kwargs):
        return real(fail, *args, **kwargs)

    monkeypatch.setattr("factored_skills.experiments.sweep.run_units", failing)
    assert main([*RUN, "--out", str(out)]) != 0
    capsys.readouterr()
    assert {p.name: p.read_bytes() for p in (out / "units").glob("*.unit")} == units, (
        "a failing rerun lost units"
    )


def test_workers_are_capped_at_the_machines_cores(tmp_path, capsys):
    out = tmp_path / "out"
    fails_cleanly(
        [*TINY, "--workers", str(MAX_WORKERS + 1), "--out", str(out)], f"must be in 1..{MAX_WORKERS}", capsys
    )
    assert not out.exists()


def test_a_huge_layout_folder_is_refused_without_listing_it(tmp_path, monkeypatch):
    folder = tmp_path / "many"
    folder.mkdir()
    for i in range(300):
        (folder / f"{i:04}.json").write_text("{}")
    seen = []
    real = os.scandir

    class Counting:
        def __init__(self, path):
            self.inner = real(path)

        def __enter__(self):
            return self

        def __exit__(self, *exc):
            self.inner.close()

        def __iter__(self):
            for entry in self.inner:
                seen.append(entry.name)
                yield entry

    monkeypatch.setattr(os, "scandir", Counting)
    with pytest.raises(ValueError, match="holds more than 200 .json files"):
        input_files(folder, "--train-domains")
    assert len(seen) == 201


def test_reproduce_refuses_a_planted_sub_run_link_and_writes_nothing_through_it(tmp_path, capsys):
    out, elsewhere = tmp_path / "out", tmp_path / "elsewhere"
    out.mkdir()
    elsewhere.mkdir()
    (out / "grid-initial").symlink_to(elsewhere)
    argv = ["reproduce", "--only", "grid-initial", "--workers", "1", "--readme", "none", "--out", str(out)]
    fails_cleanly(argv, "is a symbolic link, which a run never follows", capsys)
    assert list(elsewhere.iterdir()) == [] and sorted(p.name for p in out.iterdir()) == ["grid-initial"]


def test_tune_refuses_a_planted_sub_run_link_and_writes_nothing_through_it(tmp_path, capsys):
    out, elsewhere = tmp_path / "out", tmp_path / "elsewhere"
    out.mkdir()
    elsewhere.mkdir()
    (out / _slug({"min_impurity_decrease": 0.0})).symlink_to(elsewhere)
    argv = [
        "tune",
        "grid",
        "initial",
        "--grid",
        '{"min_impurity_decrease": [0.0]}',
        *TINY[2:],
        "--workers",
        "1",
    ]
    fails_cleanly([*argv, "--out", str(out)], "is a symbolic link", capsys)
    assert list(elsewhere.iterdir()) == []


def test_tune_folder_names_never_collide():
    names = [_slug({"x": v}) for v in ("v_a", "v/a", "v a", "v\\a", 1, 1.0, "1")]
    assert len(set(names)) == len(names)
    assert all("/" not in n and len(n) < 120 for n in names)


def _forged(done: Path, tmp_path: Path, prefix: str, edit, members: dict[str, bytes] | None = None) -> Path:
    """A copy of ``done`` whose first unit named ``prefix*`` has its structure.json ``edit``-ed and
    ``members`` added, its checksums recomputed (what someone rewriting a store can do)."""
    import hashlib
    import io
    import zipfile

    out = tmp_path / "forged"
    shutil.copytree(done, out, symlinks=True)
    unit = sorted((out / "units").glob(f"{prefix}*.unit"))[0]
    data = unit.read_bytes()
    line, payload = data.split(b"\n", 1)
    header = json.loads(line)
    source = zipfile.ZipFile(io.BytesIO(payload))
    structure = json.loads(source.read("structure.json"))
    edit(structure)
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w", zipfile.ZIP_STORED) as archive:
        archive.writestr("structure.json", json.dumps(structure))
        for info in source.infolist():
            if info.filename != "structure.json":
                archive.writestr(info, source.read(info))
        for name, data in (members or {}).items():
            archive.writestr(name, data)
    payload = buffer.getvalue()
    header.update(payload_bytes=len(payload), payload_sha256=hashlib.sha256(payload).hexdigest())
    unit.write_bytes(json.dumps(header, sort_keys=True, separators=(",", ":")).encode() + b"\n" + payload)
    return out


def test_a_forged_unit_referencing_one_array_many_times_is_one_line(done, tmp_path, capsys):
    import io

    import numpy as np

    member = io.BytesIO()
    np.save(member, np.zeros(1_000_000))

    def repeat(structure):
        structure["value"] = [{"$array": "a0"}] * 3000  # once decoded, 3000 x 8 MB

    out = _forged(done, tmp_path, "baseline", repeat, {"a0.npy": member.getvalue()})
    fails_cleanly(["report", str(out)], "is referenced more than once", capsys)


def test_a_forged_unit_with_a_mistyped_field_is_one_line(done, tmp_path, capsys):
    def mistype(structure):
        structure["value"]["fields"]["seed"] = "zero"

    out = _forged(done, tmp_path, "transfer", mistype)
    fails_cleanly(["report", str(out)], "GridRun.seed: holds str, not int", capsys)


def test_a_re_saved_training_layout_is_not_a_held_out_layout(tmp_path, capsys):
    save_layout(suite_layout(3, "train", 0), tmp_path / "train.json")
    document = json.loads((tmp_path / "train.json").read_text())
    (tmp_path / "resaved.json").write_text(
        json.dumps(dict(reversed(list(document.items()))), indent=4) + "  \n\n"
    )
    argv = [*TINY[:2], "--seeds", "1", "--episodes", "15", "--workers", "1"]
    argv += [
        "--train-domains",
        str(tmp_path / "train.json"),
        "--test-domains",
        str(tmp_path / "resaved.json"),
    ]
    fails_cleanly([*argv, "--out", str(tmp_path / "out")], "is also a training layout", capsys)
    assert not (tmp_path / "out").exists()


REPORT = "<!-- reproduce:x -->\n| a | 2 |\n<!-- /reproduce:x -->\n"


def test_paste_keeps_every_byte_it_does_not_paste():
    target = "a\r\n\x0cform feed\u2028line sep\r\n<!-- reproduce:y -->\r\nold\r\n<!-- /reproduce:y -->\r\nend"
    assert paste_blocks(REPORT, target) == (target, [])
    crlf = "intro\r\n<!-- reproduce:x -->\r\n| a | 1 |\r\n<!-- /reproduce:x -->\r\n\x0c\r\n"
    text, pasted = paste_blocks(REPORT, crlf)
    assert pasted == ["x"] and text == crlf.replace("| a | 1 |", "| a | 2 |")


def test_an_unchanged_paste_target_is_not_rewritten_and_a_changed_one_keeps_its_mode(tmp_path):
    target = tmp_path / "README.md"
    target.write_bytes(b"x\r\n\x0c\n")
    os.chmod(target, 0o444)
    os.link(target, tmp_path / "hard")
    assert write_pasted(target, "x\r\n\x0c\n", "x\r\n\x0c\n") is False
    assert os.stat(target).st_nlink == 2 and stat.S_IMODE(os.stat(target).st_mode) == 0o444
    assert write_pasted(target, "x\r\n\x0c\n", "y\r\n") is True
    assert target.read_bytes() == b"y\r\n" and stat.S_IMODE(os.stat(target).st_mode) == 0o444


@pytest.mark.parametrize(
    ("content", "message"),
    [
        (b"\xff\xfe not utf-8", "not UTF-8 text"),
        (b"<!-- reproduce:grid-initial -->\nold\n", "has no closing"),
    ],
)
def test_a_bad_paste_target_is_refused_before_anything_runs(tmp_path, capsys, content, message):
    target = tmp_path / "README.md"
    target.write_bytes(content)
    out = tmp_path / "out"
    argv = [
        "reproduce",
        *"--only grid-initial --readme none".split(),
        "--out",
        str(out),
        "--paste-into",
        str(target),
    ]
    fails_cleanly(argv, message, capsys)
    assert not out.exists() and target.read_bytes() == content


def test_huge_numbers_and_class_attributes_are_one_line(tmp_path, capsys):
    config = tmp_path / "c.json"
    config.write_text('{"alpha": ' + "9" * 400 + "}")
    fails_cleanly(
        [*TINY, "--config", str(config), "--out", str(tmp_path / "o")], "too large a number", capsys
    )
    grid = '{"alpha": [' + "9" * 400 + "]}"
    fails_cleanly(["tune", *TINY, "--grid", grid, "--out", str(tmp_path / "o")], "too large a number", capsys)
    fails_cleanly(
        ["tune", *TINY, "--grid", '{"BOUNDS": [{}]}', "--out", str(tmp_path / "o")],
        "not a setting to tune",
        capsys,
    )
    fails_cleanly(
        ["kitchen", "run", "--grouping", "inf", "--out", str(tmp_path / "o")], "--grouping 'inf'", capsys
    )
    assert not (tmp_path / "o").exists()


def test_counts_are_whole_bounds_print_as_integers_and_echoes_are_short(tmp_path, capsys):
    out = str(tmp_path / "o")
    fails_cleanly(
        ["kitchen", "run", "--grouping", "1.5", "--out", out],
        "a count of variables must be a whole number",
        capsys,
    )
    fails_cleanly(
        [*TINY, "--suite-seed", "-1", "--out", out], "--suite-seed must be in 0..2147483647, got -1", capsys
    )
    for argv in (
        [*TINY, "--branch", "x" * 100_000],
        [*TINY, "--episodes", "x" * 100_000],
        ["kitchen", "run", "--grouping", "x" * 100_000],
    ):
        assert main([*argv, "--out", out]) == 2
        err = capsys.readouterr().err
        assert len(err) < 600 and "characters" in err, err[:300]
    assert not (tmp_path / "o").exists()
