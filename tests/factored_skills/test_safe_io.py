"""Output folders (checked, probed with unique names) and results JSON that is always standard."""

from __future__ import annotations

import math
import os
import threading

import numpy as np
import pytest

from factored_skills.experiments.plumbing import write_json
from factored_skills.safe_io import check_out_folder, finite_json, make_out_folder
from scenes.json_input import parse
from tests.factored_skills.conftest import PRECIOUS


@pytest.mark.parametrize(
    "make,message",
    [
        (lambda root: "", "--out is empty; name a folder (--out . for the current one)"),
        (lambda root: _link(root / "loop", root / "loop"), "is a symbolic link that leads nowhere (a loop"),
        (lambda root: _link(root / "dangling", root / "missing"), "is a symbolic link that leads nowhere"),
        (lambda root: _file(root / "taken"), "exists and is not a directory"),
    ],
)
def test_unusable_out_folders_are_one_line_before_anything_is_written(tmp_path, make, message):
    out = make(tmp_path)
    before = sorted(os.listdir(tmp_path))
    with pytest.raises(ValueError) as info:
        make_out_folder(out)
    assert message in str(info.value)
    assert sorted(os.listdir(tmp_path)) == before


def _link(path, target):
    path.symlink_to(target)
    return str(path)


def _file(path):
    path.write_text("keep me")
    return str(path)


def test_a_loop_above_the_folder_is_one_line_too(tmp_path):
    (tmp_path / "loop").symlink_to(tmp_path / "loop")
    with pytest.raises(OSError, match="cannot create --out .*: Too many levels of symbolic links"):
        make_out_folder(tmp_path / "loop" / "sub")


def test_probes_of_concurrent_runs_do_not_race_and_a_planted_probe_link_is_never_followed(planted_probe):
    precious, out = planted_probe
    errors: list[BaseException] = []

    def probe_many() -> None:
        try:
            for _ in range(200):
                make_out_folder(out)
        except BaseException as exc:  # noqa: BLE001 - collected and asserted below
            errors.append(exc)

    threads = [threading.Thread(target=probe_many) for _ in range(6)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    assert errors == []
    assert precious.read_text() == PRECIOUS and (out / ".write-test").is_symlink()
    assert sorted(p.name for p in out.iterdir()) == [".write-test"], "a probe was left behind"


def test_check_out_folder_creates_nothing(tmp_path):
    assert check_out_folder(tmp_path / "new") == tmp_path / "new"
    assert not (tmp_path / "new").exists()


def test_results_json_is_standard_non_finite_numbers_become_null(tmp_path):
    document = {"se": math.inf, "ratio": [np.float64("nan"), 1.5, -math.inf], "n": (1, np.float64(2.0))}
    assert finite_json(document) == {"se": None, "ratio": [None, 1.5, None], "n": [1, 2.0]}
    path = write_json(tmp_path / "summary.json", document)
    assert parse(path.read_text()) == {"n": [1, 2.0], "ratio": [None, 1.5, None], "se": None}
