"""Hostile or broken result folders through the CLI: links, planted code, old formats, a full disk.

Each test is a reproducer of issue 16 and asserts one line, its exit code, that no file outside
``--out`` changed, and that every finished unit is still there.
"""

from __future__ import annotations

import errno
import json
import os
import shutil
from pathlib import Path

import pytest

from factored_skills.cli import main
from factoring.sweep import ResultStore
from factoring.sweep.progress import is_progress_line
from tests.factored_skills.conftest import PRECIOUS
from tests.factored_skills.test_bad_input import TINY, fails_cleanly, snapshot
from tests.factoring.test_sweep_store import plant_pickle

RUN = [*TINY, "--workers", "1"]


@pytest.fixture(scope="module")
def done(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("done")
    assert main([*RUN, "--out", str(out)]) == 0
    return out


def copy_of(done: Path, tmp_path: Path) -> Path:
    out = tmp_path / "s"
    shutil.copytree(done, out, symlinks=True)
    return out


def test_a_symlinked_lock_is_refused_and_the_file_it_points_to_is_untouched(done, tmp_path, capsys):
    precious = tmp_path / "v1"
    precious.write_text("precious\n")
    fresh = tmp_path / "fresh"
    fresh.mkdir()
    (fresh / ".lock").symlink_to(precious)
    fails_cleanly(
        [*RUN, "--out", str(fresh)], "is a symbolic link; a run's lock must be a plain file", capsys
    )
    out = copy_of(done, tmp_path)
    (out / ".lock").unlink(missing_ok=True)
    (out / ".lock").symlink_to(precious)
    fails_cleanly(["report", str(out)], "is a symbolic link", capsys, out)
    fails_cleanly([*RUN, "--out", str(out)], "is a symbolic link", capsys, out)
    assert precious.read_text() == "precious\n"
    assert sorted(p.name for p in fresh.iterdir()) == [".lock"]


def test_a_hard_linked_lock_is_refused_too(tmp_path, capsys):
    precious = tmp_path / "v1"
    precious.write_text("precious\n")
    out = tmp_path / "s"
    out.mkdir()
    os.link(precious, out / ".lock")
    fails_cleanly([*RUN, "--out", str(out)], "has other hard links", capsys)
    assert precious.read_text() == "precious\n"


def test_a_planted_write_probe_link_is_left_alone(planted_probe):
    precious, out = planted_probe
    assert main([*RUN, "--out", str(out)]) == 0
    assert precious.read_text() == PRECIOUS and (out / ".write-test").is_symlink()


def test_an_empty_or_looping_out_is_one_line_and_writes_nothing(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "loop").symlink_to(tmp_path / "loop")
    before = snapshot(tmp_path)
    fails_cleanly([*RUN, "--out", ""], "--out is empty; name a folder", capsys)
    fails_cleanly([*RUN, "--out", "loop"], "--out 'loop' is a symbolic link that leads nowhere", capsys)
    fails_cleanly(["report", ""], "--out is empty", capsys)
    assert snapshot(tmp_path) == before and sorted(os.listdir(tmp_path)) == ["loop"]


def test_a_unit_rewritten_with_a_pickle_never_runs_whatever_command_opens_the_store(done, tmp_path, capsys):
    out = copy_of(done, tmp_path)
    marker = tmp_path / "pwned"
    store = ResultStore.read(out)
    victim = next(u for u in store.units if u.stage == "transfer")
    plant_pickle(store, victim, marker)
    fails_cleanly(
        ["report", str(out)], "cannot be decoded (not a result archive (no zip signature))", capsys, out
    )
    assert main([*RUN, "--resume", "--out", str(out)]) == 0  # the planted unit is recomputed
    stage = json.loads((out / "run_info.json").read_text())["stages"][0]
    assert stage["ran"] == [victim.id] and "cannot be decoded" in stage["rerun"][0]["reason"]
    plant_pickle(ResultStore.read(out), victim, marker)
    assert main([*RUN, "--out", str(out)]) == 0  # a plain rerun decides completeness from headers alone
    assert not marker.exists()
    assert (out / "summary.json").read_bytes() == (done / "summary.json").read_bytes()


def test_an_old_pickle_store_is_one_line_for_report_and_resume_and_replaced_by_a_rerun(
    done, tmp_path, capsys
):
    out = copy_of(done, tmp_path)
    manifest = out / "manifest.json"
    manifest.write_text(manifest.read_text().replace('"version": 2', '"version": 1'))
    message = (
        "a store of format 1 (pickled results), which this program does not open; rerun without --resume"
    )
    fails_cleanly(["report", str(out)], message, capsys, out)
    fails_cleanly([*RUN, "--resume", "--out", str(out)], message, capsys, out)
    assert main([*RUN, "--out", str(out)]) == 0
    assert json.loads(manifest.read_text())["version"] == 2
    assert (out / "summary.json").read_bytes() == (done / "summary.json").read_bytes()


def test_a_full_disk_names_the_file_and_keeps_the_units_already_written(done, tmp_path, capsys, monkeypatch):
    out = tmp_path / "s"
    real_fsync, calls = os.fsync, []

    def fsync(descriptor: int) -> None:  # the disk fills up after the manifest and two units
        calls.append(descriptor)
        if len(calls) > 3:
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
        real_fsync(descriptor)

    monkeypatch.setattr(os, "fsync", fsync)
    assert main([*RUN, "--out", str(out)]) == 2
    lines = [
        line
        for line in capsys.readouterr().err.replace("\r", "\n").splitlines()
        if line.strip() and not is_progress_line(line)
    ]
    assert len(lines) == 1 and lines[0].startswith(
        f"error: [Errno 28] No space left on device (writing {out / 'units'}/"
    )
    kept = sorted(p.name for p in (out / "units").iterdir())
    assert len(kept) == 2 and not any(name.startswith(".") for name in kept), kept
    monkeypatch.setattr(os, "fsync", real_fsync)
    assert main([*RUN, "--resume", "--out", str(out)]) == 0
    stage = json.loads((out / "run_info.json").read_text())["stages"][0]
    assert sorted(f"{u}.unit" for u in stage["reused"]) == kept
    assert (out / "summary.json").read_bytes() == (done / "summary.json").read_bytes()


@pytest.mark.parametrize("value", ["nan", "inf"])
def test_a_non_finite_setting_is_one_line_and_never_written_as_json(tmp_path, capsys, value):
    out = tmp_path / "s"
    fails_cleanly(
        [*RUN, "--threshold", value, "--out", str(out)],
        f"--threshold {value}: settings must be finite",
        capsys,
    )
    assert not (out / "manifest.json").exists()
