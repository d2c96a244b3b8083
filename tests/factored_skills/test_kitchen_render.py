"""`factored-skills kitchen render`: frames and an MP4 of a pan-to-stove rollout; bad input in one line."""

from __future__ import annotations

import cv2

from factored_skills.cli import main
from kitchen_sim.video import count_video_frames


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
    cases = [
        (["--layout", "test/10"], "no layout test/10: the test split has layouts 0-9"),
        (["--layout", str(broken)], "broken.json: not valid JSON"),
        (["--size", "5"], "--size: must be between 16 and 2048 pixels, not 5"),
        (["--size", "big"], "--size: not an integer: 'big'"),
        (["--fps", "0"], "--fps: must be between 1 and 240 frames per second, not 0"),
        (["--fps", "inf"], "--fps: must be between 1 and 240 frames per second, not inf"),
        (["--fps", "nan"], "--fps: must be between 1 and 240 frames per second, not nan"),
        (["--seed", "-1"], "--seed: must be a non-negative integer, not -1"),
        (["--seed", "1.5"], "--seed: not an integer: '1.5'"),
    ]
    for extra, message in cases:
        code = main(["kitchen", "render", "--out", str(tmp_path / "x"), *extra])
        err = capsys.readouterr().err.strip()
        assert code == 2 and err.startswith("error: ") and message in err and "\n" not in err
        assert not (tmp_path / "x").exists(), "a refused render wrote something"
    for out, message in (("", "--out is empty"), (str(tmp_path / "loop"), "symbolic link that leads nowhere")):
        (tmp_path / "loop").unlink(missing_ok=True)
        (tmp_path / "loop").symlink_to(tmp_path / "loop")
        assert main(["kitchen", "render", "--out", out]) == 2
        assert message in capsys.readouterr().err
    a_file = tmp_path / "taken"
    a_file.write_text("keep me", encoding="utf-8")
    assert main(["kitchen", "render", "--out", str(a_file)]) == 2
    assert "exists and is not a directory" in capsys.readouterr().err
    assert a_file.read_text(encoding="utf-8") == "keep me"
