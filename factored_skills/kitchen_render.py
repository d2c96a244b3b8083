"""``factored-skills kitchen render``: PNG frames and an MP4 of a scripted pan-to-stove rollout.

The rollout is a shortest plan (breadth-first search over the kitchen's discrete states, see
:mod:`kitchen_sim.planning`) that picks up the pan and puts it on a burner. For every step, including
the start, it writes ``agent_NNN.png`` (the agent's camera) and ``topdown_NNN.png`` (the room from
above, agent circled red), then ``rollout.mp4`` with both views side by side. Frames are rendered
offscreen by PyBullet's TinyRenderer: no X server, no GPU.

Example::

    factored-skills kitchen render --layout test/0 --out frames/test0 --size 256
"""

from __future__ import annotations

import argparse
import math
from collections.abc import Callable, Sequence
from typing import TypeVar

from factored_skills.parsing import Parser
from factored_skills.safe_io import check_out_folder, make_out_folder

__all__ = ["main"]

T = TypeVar("T")


def _checked(
    convert: Callable[[str], T], kind: str, ok: Callable[[T], bool], expected: str
) -> Callable[[str], T]:
    """An argparse type: the text ``convert``-ed (else "not <kind>"), refused unless ``ok`` ("must be
    <expected>, not <text>"); argparse turns either into one line naming the flag."""

    def parse(text: str) -> T:
        try:
            value = convert(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"not {kind}: {text!r}") from None
        if not ok(value):
            raise argparse.ArgumentTypeError(f"must be {expected}, not {text}")
        return value

    return parse


_size = _checked(int, "an integer", lambda v: 16 <= v <= 2048, "between 16 and 2048 pixels")
#: Finite: OpenCV spins forever on an infinite rate.
_fps = _checked(
    float, "a number", lambda v: math.isfinite(v) and 1 <= v <= 240, "between 1 and 240 frames per second"
)
#: What ``reset(seed=...)`` accepts.
_seed = _checked(int, "an integer", lambda v: v >= 0, "a non-negative integer")


def main(argv: Sequence[str]) -> int:
    parser = Parser(prog="factored-skills kitchen render", description=__doc__.split("\n\n")[0])
    parser.add_argument(
        "--layout",
        default="test/0",
        help="stored layout as split/index (train/0-19, test/0-9) or a layout JSON file (default: test/0)",
    )
    parser.add_argument("--out", required=True, help="folder for the PNG frames and rollout.mp4")
    parser.add_argument(
        "--size", default=256, type=_size, help="frame width and height in pixels, 16..2048 (default: 256)"
    )
    parser.add_argument(
        "--seed",
        default=None,
        type=_seed,
        help="draw a random start pose with this seed (default: the layout's own start)",
    )
    parser.add_argument(
        "--fps", default=4.0, type=_fps, help="frames per second of the MP4, 1..240 (default: 4)"
    )
    parser.add_argument(
        "--renderer",
        default="tiny",
        choices=("tiny", "egl", "auto"),
        help="tiny: CPU TinyRenderer; egl: hardware via EGL; auto: EGL if it loads (default: tiny)",
    )
    args = parser.parse_args(list(argv))
    check_out_folder(args.out)  # before anything is loaded or written

    from scenes.kitchen_dataset import load_kitchen_layout

    layout = load_kitchen_layout(args.layout)  # a bad layout is refused before PyBullet even loads

    # Imported here so `factored-skills --help` never loads PyBullet.
    from kitchen_sim.env import PanToStoveEnv
    from kitchen_sim.planning import plan_pan_to_stove
    from kitchen_sim.video import side_by_side, write_mp4, write_png

    env = PanToStoveEnv(layout=layout, random_start=args.seed is not None, renderer=args.renderer)
    try:
        env.reset(seed=args.seed)
        start = env.state
        plan = plan_pan_to_stove(env.dynamics, start)
        if plan is None:
            raise ValueError(f"layout {args.layout}: no plan puts the pan on a burner from {start[:3]}")
        args.out = make_out_folder(args.out)
        frames = []
        total = 0.0
        terminated = env.model.success(start)
        for step in range(len(plan) + 1):
            if step > 0:
                _, reward, terminated, _, _ = env.step(int(plan[step - 1]))
                total += reward
            agent = env.render_agent_view(args.size)
            top = env.render_topdown(args.size)
            write_png(args.out / f"agent_{step:03d}.png", agent)
            write_png(args.out / f"topdown_{step:03d}.png", top)
            frames.append(side_by_side(agent, top))
        video = write_mp4(args.out / "rollout.mp4", frames, fps=args.fps)
    finally:
        env.close()
    print(
        f"layout {args.layout}: start (x={start.x}, y={start.y}, rotation={start.rotation}), "
        f"{len(plan)} actions: {' '.join(a.name for a in plan)}"
    )
    print(f"return {total:+.0f}, pan on a burner: {bool(terminated)}")
    print(f"wrote {2 * len(frames)} PNG frames and {video} ({len(frames)} frames) to {args.out}")
    return 0
