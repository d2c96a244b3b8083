"""PNG frames and MP4 rollouts with OpenCV (plus a GIF when needed), never left half-written.

Every file is written under a temporary name in its destination folder and renamed into place, so an
interrupted render leaves the previous files intact. :func:`write_mp4` reopens the finished file with
``cv2.VideoCapture`` and refuses to keep a video it cannot read back.

Codec: browsers, Jupyter and VS Code play MP4 only as H.264 (``avc1``). :func:`write_mp4` uses H.264
when this OpenCV build can encode it (:func:`h264_available`); the ``opencv-python-headless`` wheels
cannot (their FFMPEG has no H.264 encoder), so it then writes ``mp4v`` (MPEG-4 part 2, which desktop
players read) and an animated GIF of the same frames beside it (``rollout.gif``), which every browser
plays. Pillow writes the GIF.
"""

from __future__ import annotations

import math
import numbers
import os
import tempfile
from collections.abc import Sequence
from pathlib import Path

import cv2
import numpy as np

from kitchen_sim.capture import captured_fd

__all__ = [
    "FPS_RANGE",
    "count_video_frames",
    "h264_available",
    "side_by_side",
    "write_gif",
    "write_mp4",
    "write_png",
]

FPS_RANGE = (1.0, 240.0)
"""Frame rates the writers accept (OpenCV's writer spins forever on an infinite one)."""


def _temporary(path: Path, suffix: str) -> Path:
    handle, name = tempfile.mkstemp(dir=path.parent, prefix=f".{path.stem}-", suffix=suffix)
    os.close(handle)
    umask = os.umask(0)  # mkstemp makes 0600 files; give the result the mode a plain open() would
    os.umask(umask)
    os.chmod(name, 0o666 & ~umask)
    return Path(name)


def write_png(path: str | Path, frame: np.ndarray) -> Path:
    """Write an (h, w, 3) uint8 RGB frame as a PNG, atomically."""
    path = Path(path)
    frame = _check_frame(frame)
    tmp = _temporary(path, ".png")
    try:
        if not cv2.imwrite(str(tmp), cv2.cvtColor(frame, cv2.COLOR_RGB2BGR)):
            raise OSError(f"could not write PNG {path}")
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)
    return path


def _open_writer(path: Path, fourcc: str, fps: float, size: tuple[int, int]) -> cv2.VideoWriter | None:
    """An open writer for ``fourcc``, or ``None`` (OpenCV's complaints about the codec are swallowed)."""
    with captured_fd(2):
        writer = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*fourcc), fps, size)
    if writer.isOpened():
        return writer
    writer.release()
    return None


def h264_available() -> bool:
    """Whether this OpenCV build can write H.264 (``avc1``) MP4s."""
    with tempfile.TemporaryDirectory() as folder:
        writer = _open_writer(Path(folder) / "probe.mp4", "avc1", 4.0, (16, 16))
        if writer is None:
            return False
        writer.release()
        return True


def write_mp4(path: str | Path, frames: Sequence[np.ndarray], fps: float = 4.0) -> Path:
    """Write RGB frames (all the same size) as an MP4, atomically; check it reads back.

    H.264 when available, else ``mp4v`` plus ``<name>.gif`` beside it (module docstring). ``fps`` must
    be a finite number in :data:`FPS_RANGE`.
    """
    path = Path(path)
    if not frames:
        raise ValueError("an MP4 needs at least one frame")
    fps = _check_fps(fps)
    first = _check_frame(frames[0])
    height, width = first.shape[:2]
    for frame in frames:
        if _check_frame(frame).shape[:2] != (height, width):
            raise ValueError(f"frame of size {frame.shape[:2]} in a {height}x{width} video")
    tmp = _temporary(path, ".mp4")
    try:
        writer = _open_writer(tmp, "avc1", fps, (width, height))
        h264 = writer is not None
        if writer is None:
            writer = _open_writer(tmp, "mp4v", fps, (width, height))
        if writer is None:
            raise OSError(f"OpenCV cannot open an MP4 writer for {path}")
        try:
            for frame in frames:
                writer.write(cv2.cvtColor(np.ascontiguousarray(frame), cv2.COLOR_RGB2BGR))
        finally:
            writer.release()
        if tmp.stat().st_size == 0 or count_video_frames(tmp) != len(frames):
            raise OSError(f"the MP4 written for {path} does not read back with {len(frames)} frames")
        if not h264:
            write_gif(path.with_suffix(".gif"), frames, fps)
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)
    return path


def write_gif(path: str | Path, frames: Sequence[np.ndarray], fps: float = 4.0) -> Path:
    """Write RGB frames as an animated GIF that loops, atomically (one adaptive palette per frame)."""
    from PIL import Image  # Pillow: a dependency of matplotlib, imported only when a GIF is written

    path = Path(path)
    if not frames:
        raise ValueError("a GIF needs at least one frame")
    fps = _check_fps(fps)
    images = [Image.fromarray(_check_frame(f)).convert("P", palette=Image.Palette.ADAPTIVE) for f in frames]
    tmp = _temporary(path, ".gif")
    try:
        images[0].save(
            tmp,
            format="GIF",
            save_all=True,
            append_images=images[1:],
            duration=max(20, round(1000 / fps)),
            loop=0,
        )
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)
    return path


def count_video_frames(path: str | Path) -> int:
    """Frames ``cv2.VideoCapture`` can decode from ``path`` (0 if it cannot open it)."""
    capture = cv2.VideoCapture(str(path))
    try:
        if not capture.isOpened():
            return 0
        count = 0
        while capture.read()[0]:
            count += 1
        return count
    finally:
        capture.release()


def side_by_side(left: np.ndarray, right: np.ndarray, gap: int = 4) -> np.ndarray:
    """Two RGB frames of equal height next to each other with a white gap."""
    if left.shape[0] != right.shape[0]:
        raise ValueError("frames must have the same height")
    spacer = np.full((left.shape[0], gap, 3), 255, dtype=np.uint8)
    return np.concatenate([left, spacer, right], axis=1)


def _check_fps(fps: float) -> float:
    if (
        isinstance(fps, bool)
        or not isinstance(fps, numbers.Real)
        or not (math.isfinite(fps) and FPS_RANGE[0] <= fps <= FPS_RANGE[1])
    ):
        raise ValueError(f"fps must be a number from {FPS_RANGE[0]:g} to {FPS_RANGE[1]:g}, not {fps!r}")
    return float(fps)


def _check_frame(frame: np.ndarray) -> np.ndarray:
    frame = np.asarray(frame)
    if frame.dtype != np.uint8 or frame.ndim != 3 or frame.shape[2] != 3:
        raise ValueError(f"a frame must be (h, w, 3) uint8 RGB, not {frame.dtype} {frame.shape}")
    return np.ascontiguousarray(frame)
