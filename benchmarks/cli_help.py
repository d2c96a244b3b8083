"""Start-up time of every ``--help`` of the CLI, against the bare interpreter's in the same run.

Every help the CLI has (``factored-skills --help``, each suite's, each command's and each tool's, taken
from the CLI's registries so a new command is timed too) runs as ``python -m factored_skills ... --help``
in a fresh process, beside the peer ``python -c "import argparse"``: the least any Python command line
costs on this machine. Runs alternate between the two so that background load hits both alike; the
fastest of ``--repeats`` is kept for each, with its CPU seconds (user + system, of the child process)
beside the wall time. Each figure is printed as a ratio to the peer's.

    python benchmarks/cli_help.py [--repeats 5]

The last line is JSON: ``{"peer_s": ..., "max_s": ..., "max_ratio": ..., "slowest": ..., "helps": {...}}``.
The target is every help under 1 s on an idle core (on this machine the peer takes about 0.02 s of CPU, 0.06 s of wall time).
"""

from __future__ import annotations

import json
import os
import resource
import subprocess
import sys
import time
from pathlib import Path

from bench_options import parse_options

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from factored_skills.cli import COMMANDS, TOOLS  # noqa: E402  (the registries only: a light import)

OPTIONS = {"repeats": (5, "runs of each help and of the peer; the fastest is kept")}
"""The command line: ``--name`` per entry, ``(default, help)`` (:mod:`bench_options`)."""

PEER = [sys.executable, "-c", "import argparse"]


def helps() -> list[list[str]]:
    """Every ``--help`` of the CLI, from its registries."""
    suites = sorted({suite for suite, _ in COMMANDS})
    return [
        [],
        *([suite] for suite in suites),
        *([suite, command] for suite, command in sorted(COMMANDS)),
        *([tool] for tool in sorted(TOOLS)),
    ]


def timed(argv: list[str]) -> tuple[float, float]:
    """Wall and CPU seconds of one run of ``argv`` (its output discarded); it must exit 0."""
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    done = subprocess.run(argv, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, env=env, check=False)
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if done.returncode != 0:
        raise SystemExit(f"{' '.join(argv)} exited {done.returncode}: {done.stderr.decode()[-300:]}")
    return wall, (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def main() -> None:
    args = parse_options(__doc__, OPTIONS)
    peer_wall = peer_cpu = float("inf")
    figures: dict[str, tuple[float, float]] = {}
    for words in helps():
        name = " ".join(["factored-skills", *words, "--help"])
        best_wall = best_cpu = float("inf")
        for _ in range(args.repeats):
            wall, cpu = timed(PEER)
            peer_wall, peer_cpu = min(peer_wall, wall), min(peer_cpu, cpu)
            wall, cpu = timed([sys.executable, "-m", "factored_skills", *words, "--help"])
            best_wall, best_cpu = min(best_wall, wall), min(best_cpu, cpu)
        figures[name] = (best_wall, best_cpu)
    print(f"peer `python -c 'import argparse'`: {peer_wall:.3f} s wall, {peer_cpu:.3f} s CPU")
    width = max(map(len, figures))
    for name, (wall, cpu) in figures.items():
        print(f"{name:<{width}}  {wall:.3f} s wall, {cpu:.3f} s CPU  ratio {wall / peer_wall:5.1f}")
    slowest = max(figures, key=lambda name: figures[name][0])
    max_s = figures[slowest][0]
    print(f"slowest: {slowest}, {max_s:.3f} s ({max_s / peer_wall:.1f} x the peer); target under 1 s")
    print(
        json.dumps(
            {
                "peer_s": round(peer_wall, 4),
                "max_s": round(max_s, 4),
                "max_ratio": round(max_s / peer_wall, 2),
                "slowest": slowest,
                "helps": {
                    name: {"wall_s": round(w, 4), "cpu_s": round(c, 4)} for name, (w, c) in figures.items()
                },
            }
        )
    )


if __name__ == "__main__":
    main()
