"""The learned agent in a held-out kitchen, filmed: a greedy rollout rendered frame by frame.

:func:`factoring.rollout.greedy_rollout` follows the agent's greedy policy under the learner's execution
rules and records every primitive step and the choice behind it; :func:`film_rollout` renders the agent
view and the top-down view of every visited state with PyBullet (offscreen), writes them as PNG frames and
as one MP4 with both views side by side and a caption naming the choice.
"""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np

from factoring.rollout import Rollout, greedy_rollout, shortest_steps
from kitchen_sim.domain import KitchenDomain
from scenes.kitchen_layout import KitchenLayout

__all__ = ["Rollout", "film_rollout", "greedy_rollout", "shortest_steps"]

_CAPTION_HEIGHT = 28


def _caption(frame: np.ndarray, text: str) -> np.ndarray:
    strip = np.full((_CAPTION_HEIGHT, frame.shape[1], 3), 255, dtype=np.uint8)
    cv2.putText(strip, text, (6, 19), cv2.FONT_HERSHEY_SIMPLEX, 0.5, (20, 20, 20), 1, cv2.LINE_AA)
    return np.concatenate([frame, strip], axis=0)


def film_rollout(
    layout: KitchenLayout,
    domain: KitchenDomain,
    rollout: Rollout,
    out_dir: str | Path,
    size: int = 256,
    fps: float = 4.0,
) -> dict[str, object]:
    """Write ``agent_NNN.png``, ``topdown_NNN.png`` per visited state and ``rollout.mp4`` into ``out_dir``.

    The world is built with the receptacles the domain's task needs (the Sink for ``MugToSink``), so
    its states can be configured. Returns the paths written (first and last PNG of each view, the MP4)
    and the frame count.
    """
    from kitchen_sim.dynamics import KitchenDynamics
    from kitchen_sim.tasks import get_task
    from kitchen_sim.video import side_by_side, write_mp4, write_png

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    dynamics = KitchenDynamics.from_layout(layout, receptacles=get_task(domain.task).receptacles)
    frames, agent_paths, top_paths = [], [], []
    try:
        for step, latent in enumerate(rollout.states):
            dynamics.configure(domain.states[latent])
            agent = dynamics.world.render_agent_view(size)
            top = dynamics.world.render_topdown(size)
            agent_paths.append(write_png(out / f"agent_{step:03d}.png", agent))
            top_paths.append(write_png(out / f"topdown_{step:03d}.png", top))
            if step == 0:
                text = f"{domain.name}: start"
            else:
                text = f"t={step} {rollout.choices[step - 1]}: {domain.tables.actions[rollout.actions[step - 1]]}"
            frames.append(_caption(side_by_side(agent, top), text))
    finally:
        dynamics.close()
    video = write_mp4(out / "rollout.mp4", frames, fps=fps)
    return {
        "frames": len(frames),
        "agent_view": [str(agent_paths[0]), str(agent_paths[-1])],
        "top_down": [str(top_paths[0]), str(top_paths[-1])],
        "mp4": str(video),
    }
