"""`factored-skills grid demo --out DIR [--seed N]`: pictures of sampled grid domains and a rollout.

Writes into ``DIR``:

- ``domains.png`` -- the first ``--domains`` training domains of suite ``--seed`` at their start
  state, side by side with a label each (what dissertation Figure 4.1 shows);
- ``rollout_strip.png`` -- frames of a shortest-path agent solving training domain 0 through the
  gymnasium env, left to right in rows, its 5x5 local view highlighted;
- ``rollout/frame_000.png ...`` -- every frame of that rollout as its own PNG.

Every file is written to a temporary name first and renamed into place, so an interrupted run never
leaves a half-written picture over an old one. Prints one line per file and a summary of the rollout.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from typing import TYPE_CHECKING

from factored_skills.parsing import Parser
from factored_skills.safe_io import check_out_folder, make_out_folder

if TYPE_CHECKING:  # OpenCV, NumPy and gymnasium are imported once the options are parsed: --help needs none
    import numpy as np

ENV_ID = "FactoredSkills/KeyDoorLocal5x5-v0"
STRIP_COLUMNS = 8


def _write_png(path: str, rgb: np.ndarray) -> None:
    """Write an RGB image atomically (temporary file, then rename)."""
    import cv2

    tmp = f"{path}.tmp-{os.getpid()}.png"
    if not cv2.imwrite(tmp, cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR)):
        raise OSError(f"could not write {path}")
    os.replace(tmp, path)


def _label(image: np.ndarray, text: str) -> np.ndarray:
    """The image with a black caption band above it."""
    import cv2
    import numpy as np

    band = np.zeros((22, image.shape[1], 3), dtype=np.uint8)
    cv2.putText(band, text, (4, 16), cv2.FONT_HERSHEY_SIMPLEX, 0.45, (255, 255, 255), 1, cv2.LINE_AA)
    return np.concatenate([band, image], axis=0)


def _sheet(images: list[np.ndarray], columns: int, gap: int = 4) -> np.ndarray:
    """Tile equally sized images into rows of ``columns`` with a white gap."""
    import numpy as np

    h, w = images[0].shape[:2]
    rows = (len(images) + columns - 1) // columns
    cols = min(columns, len(images))
    sheet = np.full((rows * (h + gap) - gap, cols * (w + gap) - gap, 3), 255, dtype=np.uint8)
    for i, image in enumerate(images):
        r, c = divmod(i, columns)
        sheet[r * (h + gap) : r * (h + gap) + h, c * (w + gap) : c * (w + gap) + w] = image
    return sheet


def main(argv: Sequence[str]) -> int:
    parser = Parser(prog="factored-skills grid demo", description=__doc__.splitlines()[0])
    parser.add_argument(
        "--out", required=True, help="directory to write the pictures into (created if missing)"
    )
    parser.add_argument("--seed", type=int, default=0, help="suite seed (default: 0)")
    parser.add_argument("--domains", type=int, default=6, help="training domains to draw, 1..50 (default: 6)")
    args = parser.parse_args(list(argv))
    if args.seed < 0:
        raise ValueError(f"--seed must be >= 0, got {args.seed}")
    if not 1 <= args.domains <= 50:
        raise ValueError(f"--domains must be between 1 and 50, got {args.domains}")
    check_out_folder(args.out)

    import gymnasium as gym

    import minigrid_like  # noqa: F401  (registers the gymnasium ids)
    from minigrid_like.rendering import TileRenderer
    from scenes.grid_sampler import sample_suite

    frames_dir = os.path.join(make_out_folder(args.out), "rollout")
    os.makedirs(frames_dir, exist_ok=True)
    suite = sample_suite(args.seed)
    renderer = TileRenderer(tile_size=24)
    pictures = [
        _label(renderer.render(layout), f"train {i}: {layout.colours[0]} then {layout.colours[1]}")
        for i, layout in enumerate(suite.train[: args.domains])
    ]
    domains_path = os.path.join(args.out, "domains.png")
    _write_png(domains_path, _sheet(pictures, columns=min(3, len(pictures))))
    print(f"wrote {domains_path} ({len(pictures)} training domains of suite seed {args.seed})")

    # A shortest-path agent: at each step the action that lowers the optimal steps-to-goal.
    env = gym.make(ENV_ID, suite_seed=args.seed, index=0, render_mode="rgb_array", tile_size=24)
    world = env.unwrapped.world
    env.reset(seed=args.seed)
    frames = [env.render()]
    total, steps, terminated, truncated = 0.0, 0, False, False
    while not (terminated or truncated):
        s = env.unwrapped.state_index
        target = world.steps_to_goal[s] - 1
        action = next(a for a in range(5) if world.steps_to_goal[world.next_index[s, a]] == target)
        _, reward, terminated, truncated, _ = env.step(action)
        total += reward
        steps += 1
        frames.append(env.render())
    env.close()
    for i, frame in enumerate(frames):
        _write_png(os.path.join(frames_dir, f"frame_{i:03d}.png"), frame)
    # Frames left over from an earlier, longer rollout in the same directory would mislead: drop them.
    for name in os.listdir(frames_dir):
        stem = name.removeprefix("frame_").removesuffix(".png")
        if (
            name.startswith("frame_")
            and name.endswith(".png")
            and stem.isdigit()
            and int(stem) >= len(frames)
        ):
            os.remove(os.path.join(frames_dir, name))
    print(f"wrote {len(frames)} frames to {frames_dir}/frame_000.png .. frame_{len(frames) - 1:03d}.png")
    labelled = [_label(frame, f"step {i}") for i, frame in enumerate(frames)]
    strip_path = os.path.join(args.out, "rollout_strip.png")
    _write_png(strip_path, _sheet(labelled, columns=STRIP_COLUMNS))
    print(f"wrote {strip_path} ({len(frames)} frames, {STRIP_COLUMNS} per row)")
    print(
        f"rollout on train domain 0 ({world.layout.describe()}): {steps} steps, return {total:g}, "
        f"{'reached the goal' if terminated else 'did not reach the goal'}"
    )
    return 0
