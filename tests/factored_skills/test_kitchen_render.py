"""`factored-skills kitchen render`: frames and an MP4 of a pan-to-stove rollout; bad input in one line."""

from __future__ import annotations

import cv2

from factored_skills.cli import main
from kitchen_sim.video import count_video_frames
from tests.factored_skills.test_bad_input import fails_cleanly, refuses_a_file_as_out


def test_render_writes_frames_and_a_readable_mp4(tmp_path, capsys):
    out = tmp_path / "frames"
    assert main(["kitchen", "render", "--layout", "test/0", "--out", str(out), "--size", "48"]) == 0
    printed = capsys.readouterr().out
    assert "pan on a burner: True" in printed
    agents = sorted(out.glob("agent_*.png"))
    tops = sorted(out.glob("topdown_*.png"))
    assert len(agents) == len(tops) >= 3
    assert cv2.imread(str(agents[0])).shape == (48, 48, 3)
    assert count_video_frames(out / "rollout.mp4") == len(agents)
    # The last frame differs from the first: the pan moved to the stove.
    assert (cv2.imread(str(tops[0])) != cv2.imread(str(tops[-1]))).any()


def test_render_is_deterministic_under_a_seed(tmp_path, capsys):
    for name in ("a", "b"):
        assert (
            main(
                [
                    "kitchen",
                    "render",
                    "--layout",
                    "train/1",
                    "--out",
                    str(tmp_path / name),
                    "--size",
                    "32",
                    "--seed",
                    "4",
                ]
            )
            == 0
        )
    capsys.readouterr()
    for path in (tmp_path / "a").glob("*.png"):
        assert path.read_bytes() == (tmp_path / "b" / path.name).read_bytes()


def test_bad_input_is_one_line_and_exit_2(tmp_path, capsys):
    broken = tmp_path / "broken.json"
    broken.write_text("{", encoding="utf-8")
    # The flags' own refusals are rows of tests/factored_skills/test_bad_input.py's BAD_FLAGS.
    argv = ["kitchen", "render", "--layout", str(broken), "--out", str(tmp_path / "x")]
    fails_cleanly(argv, "broken.json: not valid JSON", capsys)
    assert not (tmp_path / "x").exists(), "a refused render wrote something"
    for out, message in (
        ("", "--out is empty"),
        (str(tmp_path / "loop"), "symbolic link that leads nowhere"),
    ):
        (tmp_path / "loop").unlink(missing_ok=True)
        (tmp_path / "loop").symlink_to(tmp_path / "loop")
        assert main(["kitchen", "render", "--out", out]) == 2
        assert message in capsys.readouterr().err
    refuses_a_file_as_out(["kitchen", "render"], tmp_path, capsys)
