"""`write_outputs`: one writer per path, every file written named."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from factored_skills.experiments.outputs import DuplicateOutput, Outputs, write_outputs


def _outputs(**more) -> Outputs:
    return Outputs(
        summary={"experiment": "test"}, factored_sets={}, curves={"a": np.zeros(2)}, curves_readme="a", **more
    )


def _figure(path: Path):
    def draw() -> Path:
        path.write_bytes(b"figure")
        return path

    return draw


def test_two_figures_writing_one_path_are_refused(tmp_path):
    outputs = _outputs(
        figures=[_figure(tmp_path / "one.png"), _figure(tmp_path / "two.png"), _figure(tmp_path / "one.png")]
    )
    with pytest.raises(DuplicateOutput, match=r"one\.png is written twice: by figure 0 .* and by figure 2"):
        write_outputs(outputs, tmp_path, quiet=True)


def test_a_figure_writing_a_document_is_refused(tmp_path):
    with pytest.raises(DuplicateOutput, match=r"summary\.json is written twice"):
        write_outputs(_outputs(figures=[_figure(tmp_path / "summary.json")]), tmp_path, quiet=True)


def test_a_stored_file_clashing_with_a_document_is_refused_before_anything_is_written(tmp_path):
    with pytest.raises(DuplicateOutput, match=r"summary\.json is written twice"):
        write_outputs(_outputs(files={"summary.json": b"{}"}), tmp_path, quiet=True)
    assert not any(tmp_path.iterdir())


@pytest.mark.parametrize(
    "name", ["../outside.png", "/tmp/absolute.png", "frames/../../x.png", "", "frames//x.png"]
)
def test_a_stored_file_outside_out_is_refused(tmp_path, name):
    with pytest.raises(ValueError, match="plain path inside --out"):
        write_outputs(_outputs(files={name: b"x"}), tmp_path / "out", quiet=True)
    assert not (tmp_path / "outside.png").exists()


def test_stored_files_and_figures_are_written_and_listed(tmp_path, capsys):
    outputs = _outputs(
        files={"frames/agent_000.png": b"png", "frames/rollout.mp4": b"mp4"},
        figures=[_figure(tmp_path / "f.png")],
    )
    paths = write_outputs(outputs, tmp_path, quiet=True)
    assert (tmp_path / "frames/agent_000.png").read_bytes() == b"png"
    assert (tmp_path / "frames/rollout.mp4").read_bytes() == b"mp4"
    names = [str(p.relative_to(tmp_path)) for p in paths]
    assert names == [
        "curves.npz",
        "summary.json",
        "factored_sets.json",
        "frames/agent_000.png",
        "frames/rollout.mp4",
        "f.png",
    ]
    listed = capsys.readouterr().out.split("wrote:\n", 1)[1].split()
    assert listed == [str(p) for p in paths]
