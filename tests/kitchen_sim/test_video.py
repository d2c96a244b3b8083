"""PNG and MP4 writing: readable back, atomic, clear errors."""

from __future__ import annotations

import cv2
import numpy as np
import pytest
from PIL import Image

from kitchen_sim.video import (
    count_video_frames,
    h264_available,
    side_by_side,
    write_gif,
    write_mp4,
    write_png,
)


def _frames(n, size=32):
    rng = np.random.default_rng(0)
    return [np.full((size, size, 3), rng.integers(0, 255, 3), dtype=np.uint8) for _ in range(n)]


def test_mp4_is_non_empty_and_reads_back(tmp_path):
    path = write_mp4(tmp_path / "clip.mp4", _frames(9), fps=5)
    assert path.stat().st_size > 0 and count_video_frames(path) == 9
    capture = cv2.VideoCapture(str(path))
    ok, frame = capture.read()
    capture.release()
    assert ok and frame.shape == (32, 32, 3)
    assert not list(tmp_path.glob(".*"))  # no temporary files left


def test_a_browser_playable_video_is_always_written(tmp_path):
    """H.264 inside the MP4 when OpenCV can encode it, else an animated GIF of the same frames beside it."""
    frames = _frames(5)
    path = write_mp4(tmp_path / "clip.mp4", frames, fps=4)
    capture = cv2.VideoCapture(str(path))
    codec = int(capture.get(cv2.CAP_PROP_FOURCC)).to_bytes(4, "little").decode("ascii", "replace")
    capture.release()
    gif = tmp_path / "clip.gif"
    if h264_available():
        assert codec.lower() in ("avc1", "h264") and not gif.exists()
    else:
        assert codec.lower() in ("mp4v", "fmp4")  # MPEG-4 part 2, as FFMPEG reports it
        with Image.open(gif) as image:
            assert image.n_frames == 5 and image.info["duration"] == 250 and image.info["loop"] == 0
            image.seek(3)
            assert np.abs(np.asarray(image.convert("RGB"), dtype=int) - frames[3]).max() <= 8


def test_gif_and_fps_checks(tmp_path):
    path = write_gif(tmp_path / "a.gif", _frames(2), fps=10)
    with Image.open(path) as image:
        assert image.n_frames == 2 and image.info["duration"] == 100
    for fps in (0, -1, float("inf"), float("nan"), 1e9, True, "4"):
        with pytest.raises(ValueError, match="fps must be"):
            write_mp4(tmp_path / "b.mp4", _frames(2), fps=fps)
    assert not (tmp_path / "b.mp4").exists() and not list(tmp_path.glob(".*"))


def test_png_round_trip(tmp_path):
    frame = np.zeros((8, 12, 3), dtype=np.uint8)
    frame[:, :, 0] = 200  # red in RGB
    path = write_png(tmp_path / "f.png", frame)
    assert np.array_equal(cv2.imread(str(path))[:, :, ::-1], frame)


def test_bad_frames_leave_existing_files_intact(tmp_path):
    target = tmp_path / "clip.mp4"
    write_mp4(target, _frames(3))
    before = target.read_bytes()
    with pytest.raises(ValueError, match="frame of size"):
        write_mp4(target, _frames(2) + _frames(1, size=16))
    with pytest.raises(ValueError, match="at least one frame"):
        write_mp4(target, [])
    for fps in (float("inf"), float("nan"), 0, 1000):
        with pytest.raises(ValueError, match="fps must be a number from 1 to 240"):
            write_mp4(target, _frames(2), fps=fps)
    with pytest.raises(ValueError, match=r"\(h, w, 3\) uint8"):
        write_png(tmp_path / "x.png", np.zeros((4, 4)))
    assert target.read_bytes() == before and not list(tmp_path.glob(".*"))
    assert count_video_frames(tmp_path / "missing.mp4") == 0


def test_side_by_side():
    joined = side_by_side(*_frames(2, size=10))
    assert joined.shape == (10, 24, 3) and (joined[:, 10:14] == 255).all()


def test_a_writer_that_fails_part_way_leaves_no_temporary_file(tmp_path, monkeypatch):
    class Failing:
        def __init__(self, *args):
            pass

        def isOpened(self):
            return True

        def write(self, frame):
            raise OSError("disk gone")

        def release(self):
            pass

    monkeypatch.setattr(cv2, "VideoWriter", Failing)
    with pytest.raises(OSError, match="disk gone"):
        write_mp4(tmp_path / "rollout.mp4", _frames(2))
    assert not list(tmp_path.iterdir())
