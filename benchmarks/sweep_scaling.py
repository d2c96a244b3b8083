"""Speed-up of a sweep on 2 local workers over 1, on the grid quick preset (`grid initial --preset quick`).

Both are measured in the same process, alternately, so load from elsewhere on the machine hits both:

- the units of ``grid initial --preset quick`` (2 seeds x (1 transfer loop + 3 baselines) = 8 units) run
  through :func:`factoring.sweep.run_units` into a fresh result store, with
  :class:`~factoring.sweep.LocalExecutor` (1) — every unit in this process — and (2) — a process pool of
  two workers, started anew each repeat (its start-up is part of the time);
- one warm-up run first loads the compiled kernels and the layout suite, as any experiment does once per
  process; the pool's workers are forked from this process and inherit them;
- each configuration runs ``--repeats`` times; the figure is the ratio of the fastest runs, which is the
  least disturbed by other jobs on a shared machine. The stores' results are compared at the end: the
  two executors must agree exactly.

The last line is JSON: ``{"speedup_2_workers": ..., "seconds_1_worker": ..., "seconds_2_workers": ...}``
(target >= 1.7 on a 2-core machine).

Run: ``python benchmarks/sweep_scaling.py [--repeats N] [--preset quick|paper]``
"""

from __future__ import annotations

import json
import tempfile
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
from bench_options import parse_options

OPTIONS = {
    "repeats": (9, "timed sweeps per worker count; the fastest is kept"),
    "preset": (("quick", "paper"), "the grid initial preset swept"),
}
"""The command line: ``--name`` per entry, ``(default, help)`` (:mod:`bench_options`)."""


def timed_sweep(args, workers: int, root: Path) -> tuple[float, dict]:
    from factored_skills.experiments.args import config_of
    from factored_skills.experiments.grid import initial
    from factored_skills.result_types import RESULT_CODEC
    from factoring.sweep import LocalExecutor, ResultStore, run_units

    units = initial.UNITS.units(args)
    store = ResultStore.open(
        root, initial.EXPERIMENT.name, config_of(args), units, resume=False, codec=RESULT_CODEC
    )
    started = time.perf_counter()
    outcome = run_units(initial.UNITS, args, units, store, LocalExecutor(workers), f"{workers} worker(s)")
    return time.perf_counter() - started, outcome.results


def same_results(a: dict, b: dict) -> bool:
    for unit, x in a.items():
        y = b[unit]
        if isinstance(x, np.ndarray):
            if not np.array_equal(x, y):
                return False
        elif not (np.array_equal(x.factored, y.factored) and x.factored_sets == y.factored_sets):
            return False
    return True


def main() -> None:
    options = parse_options(__doc__, OPTIONS)

    from factored_skills.experiments.grid.initial import EXPERIMENT, InitialArgs

    args = replace(InitialArgs(), **EXPERIMENT.presets[options.preset])
    times: dict[int, list[float]] = {1: [], 2: []}
    results: dict[int, dict] = {}
    with tempfile.TemporaryDirectory() as folder:
        timed_sweep(args, 1, Path(folder) / "warm-up")
        for repeat in range(options.repeats):
            for workers in (1, 2):
                seconds, results[workers] = timed_sweep(args, workers, Path(folder) / f"w{workers}-{repeat}")
                times[workers].append(seconds)
                print(f"repeat {repeat}: {workers} worker(s) {seconds:.3f} s")
    agree = same_results(results[1], results[2])
    best = {w: min(t) for w, t in times.items()}
    print(f"median: 1 worker {np.median(times[1]):.3f} s, 2 workers {np.median(times[2]):.3f} s")
    print(f"results identical across executors: {agree}")
    print(
        json.dumps(
            {
                "speedup_2_workers": round(best[1] / best[2], 3),
                "seconds_1_worker": round(best[1], 3),
                "seconds_2_workers": round(best[2], 3),
                "median_speedup": round(float(np.median(times[1]) / np.median(times[2])), 3),
                "repeats": options.repeats,
                "preset": options.preset,
                "identical_results": agree,
            }
        )
    )


if __name__ == "__main__":
    main()
