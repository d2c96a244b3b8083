"""PNG frames and MP4 rollouts with OpenCV, written so that nothing is ever left half-written.

Every file is written under a temporary name in its destination folder and renamed into place, so an
interrupted render leaves the previous files intact. MP4s use the ``mp4v`` codec (available in
``opencv-python-headless`` without extra libraries); :func:`write_mp4` reopens the finished file with
``cv2.VideoCapture`` and refuses to keep a video it cannot read back.
"""

from __future__ import annotations

import math
import os
import tempfile
from collections.abc import Sequence
from pathlib import Path

import cv2
import numpy as np

__all__ = ["FPS_RANGE", "count_video_frames", "side_by_side", "write_mp4", "write_png"]

FPS_RANGE = (1.0, 240.0)
"""Frame rates :func:`write_mp4` accepts (OpenCV's writer spins forever on an infinite one)."""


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


def write_mp4(path: str | Path, frames: Sequence[np.ndarray], fps: float = 4.0) -> Path:
    """Write RGB frames (all the same size) as an ``mp4v`` MP4, atomically; check it reads back.

    Bad arguments (no frames, a frame rate outside :data:`FPS_RANGE`) are a ``ValueError`` before any
    file is created; on any failure the temporary file is removed and ``path`` is left as it was.
    """
    path = Path(path)
    if not frames:
        raise ValueError("an MP4 needs at least one frame")
    low, high = FPS_RANGE
    if not (isinstance(fps, (int, float)) and math.isfinite(fps) and low <= fps <= high):
        raise ValueError(f"fps must be a number from {low:g} to {high:g}, not {fps!r}")
    first = _check_frame(frames[0])
    height, width = first.shape[:2]
    tmp = _temporary(path, ".mp4")
    try:
        writer = cv2.VideoWriter(str(tmp), cv2.VideoWriter_fourcc(*"mp4v"), float(fps), (width, height))
        if not writer.isOpened():
            raise OSError(f"OpenCV cannot open an mp4v writer for {path}")
        try:
            for frame in frames:
                frame = _check_frame(frame)
                if frame.shape[:2] != (height, width):
                    raise ValueError(f"frame of size {frame.shape[:2]} in a {height}x{width} video")
                writer.write(cv2.cvtColor(frame, cv2.COLOR_RGB2BGR))
        finally:
            writer.release()
        if tmp.stat().st_size == 0 or count_video_frames(tmp) != len(frames):
            raise OSError(f"the MP4 written for {path} does not read back with {len(frames)} frames")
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


def _check_frame(frame: np.ndarray) -> np.ndarray:
    frame = np.asarray(frame)
    if frame.dtype != np.uint8 or frame.ndim != 3 or frame.shape[2] != 3:
        raise ValueError(f"a frame must be (h, w, 3) uint8 RGB, not {frame.dtype} {frame.shape}")
    return np.ascontiguousarray(frame)
