"""Sweeps end to end: byte-identical summaries across executors, SIGKILL then --resume, report."""

from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

from factored_skills.cli import main
from tests.factored_skills.conftest import N_UNITS, SWEEP


def unit_files(out: Path) -> dict[str, tuple[int, int]]:
    """Finished unit files (not temporaries) -> (inode, mtime in ns)."""
    return {p.stem: (p.stat().st_ino, p.stat().st_mtime_ns) for p in (out / "units").glob("[!.]*.unit")}


def test_pool_and_in_process_runs_write_byte_identical_outputs(reference, tmp_path):
    assert main([*SWEEP, "--workers", "2", "--out", str(tmp_path)]) == 0
    for name in ("summary.json", "factored_sets.json"):
        assert (tmp_path / name).read_bytes() == (reference / name).read_bytes()
    info = json.loads((tmp_path / "run_info.json").read_text())
    assert info["executor"] == "local, 2 workers" and len(info["stages"][0]["ran"]) == N_UNITS


def test_sigkill_part_way_then_resume_recomputes_only_the_unfinished_units(reference, tmp_path):
    command = [sys.executable, "-m", "factored_skills.cli", *SWEEP, "--workers", "2", "--out", str(tmp_path)]
    process = subprocess.Popen(
        command, start_new_session=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL
    )
    deadline = time.monotonic() + 300
    while len(unit_files(tmp_path)) < 3 and process.poll() is None and time.monotonic() < deadline:
        time.sleep(0.005)
    os.killpg(process.pid, signal.SIGKILL)  # the run and its pool workers, mid-sweep
    process.wait()
    finished = unit_files(tmp_path)
    assert 3 <= len(finished) < N_UNITS, "the sweep was not interrupted part-way"
    assert not (tmp_path / "summary.json").exists()

    assert main([*SWEEP, "--workers", "1", "--resume", "--out", str(tmp_path)]) == 0
    stage = json.loads((tmp_path / "run_info.json").read_text())["stages"][0]
    assert set(stage["reused"]) == set(finished)
    assert set(stage["ran"]) == set(unit_files(tmp_path)) - set(finished)
    assert len(stage["reused"]) + len(stage["ran"]) == N_UNITS
    after = unit_files(tmp_path)
    assert all(after[name] == finished[name] for name in finished), "a finished unit was rewritten"
    for name in ("summary.json", "factored_sets.json"):
        assert (tmp_path / name).read_bytes() == (reference / name).read_bytes()


def test_a_corrupt_unit_is_rerun_on_resume_and_report_rebuilds_the_outputs(reference, tmp_path):
    out = tmp_path / "run"
    assert main([*SWEEP, "--workers", "1", "--out", str(out)]) == 0
    victim = out / "units" / "transfer-seed001-factored.unit"
    victim.write_bytes(victim.read_bytes()[:-100])
    assert main(["report", str(out)]) == 2  # report never reads a damaged result
    assert main([*SWEEP, "--workers", "1", "--resume", "--out", str(out)]) == 0
    stage = json.loads((out / "run_info.json").read_text())["stages"][0]
    assert stage["ran"] == ["transfer-seed001-factored"]
    assert "truncated" in stage["rerun"][0]["reason"]
    for path in [out / "summary.json", out / "curves.npz", *out.glob("*.png")]:
        path.unlink()
    assert main(["report", str(out)]) == 0
    assert (out / "summary.json").read_bytes() == (reference / "summary.json").read_bytes()
    assert (out / "learning_curves.png").exists() and (out / "curves.npz").exists()


KITCHEN = [
    "kitchen", "run", "--seeds", "2", "--train-layouts", "2", "--test-layouts", "1", "--test-starts", "2",
    "--train-starts", "2", "--episodes", "30", "--train-episodes", "15", "--max-steps", "120",
    "--frame-size", "32",
]  # fmt: skip


def test_the_kitchen_run_is_executor_independent_and_report_rebuilds_it(tmp_path):
    one, two = tmp_path / "one", tmp_path / "two"
    assert main([*KITCHEN, "--workers", "1", "--out", str(one)]) == 0
    assert main([*KITCHEN, "--workers", "2", "--out", str(two)]) == 0
    for name in ("summary.json", "factored_sets.json"):
        assert (one / name).read_bytes() == (two / name).read_bytes()
    stages = json.loads((two / "run_info.json").read_text())["stages"]
    assert [len(s["ran"]) for s in stages] == [2, 2, 1]  # training kitchens per seed, test kitchens, the film
    summary = (two / "summary.json").read_bytes()
    frames = {path.name: path.read_bytes() for path in (two / "frames").iterdir()}
    assert frames == {path.name: path.read_bytes() for path in (one / "frames").iterdir()}
    for path in [two / "summary.json", *two.glob("*.png"), *(two / "frames").iterdir()]:
        path.unlink()
    assert main(["report", str(two)]) == 0
    assert (two / "summary.json").read_bytes() == summary
    assert {path.name: path.read_bytes() for path in (two / "frames").iterdir()} == frames  # from the store
    assert (two / "learning_curves.png").exists()


def test_a_second_run_on_a_folder_in_use_is_refused(reference, tmp_path, capsys):
    out = tmp_path / "busy"
    shutil.copytree(reference, out)
    holder = subprocess.Popen(
        [sys.executable, "-c", HOLD_LOCK, str(out)], stdout=subprocess.PIPE, stdin=subprocess.PIPE, text=True
    )
    try:
        assert holder.stdout.readline().strip() == "locked"
        before = (out / "manifest.json").read_bytes()
        assert main([*SWEEP, "--workers", "1", "--out", str(out)]) == 2
        assert f"is in use by another run (pid {holder.pid})" in capsys.readouterr().err
        assert main(["report", str(out)]) == 2
        assert (out / "manifest.json").read_bytes() == before
    finally:
        holder.communicate("")  # the holder exits, and the kernel drops its lock
    assert main(["report", str(out)]) == 0


HOLD_LOCK = """
import sys
from factoring.sweep.store import lock_store
with lock_store(sys.argv[1]):
    print("locked", flush=True)
    sys.stdin.read()
"""


def test_resuming_units_of_other_software_says_so(reference, tmp_path, capsys):
    out = tmp_path / "older"
    shutil.copytree(reference, out)
    manifest = json.loads((out / "manifest.json").read_text())
    manifest["git_commit"], manifest["libraries"]["numpy"] = "0" * 40, "1.0.0"
    (out / "manifest.json").write_text(json.dumps(manifest))  # provenance is outside the config checksum
    assert main([*SWEEP, "--workers", "1", "--resume", "--out", str(out)]) == 0
    err = capsys.readouterr().err
    assert "note: resuming units computed by other software" in err
    assert f"git_commit {'0' * 40} -> " in err and "numpy 1.0.0 -> " in err
    assert (out / "summary.json").read_bytes() == (reference / "summary.json").read_bytes()
