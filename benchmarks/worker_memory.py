"""Memory of the main process and of each pool worker during a sweep, read from ``/proc`` (Linux).

Runs a command (by default ``factored-skills kitchen run --preset quick --workers 2``) as a child process
and polls it and its children every ``--interval`` seconds: peak resident set (``VmHWM``) and the largest
proportional set size seen (``Pss`` in ``smaps_rollup``: shared pages — what a forked worker still shares
with its parent — divided among the processes sharing them). RSS over-counts what a worker costs, PSS
is what adding one costs. Prints one line per process and, last, the figures as JSON.

    python benchmarks/worker_memory.py
    python benchmarks/worker_memory.py -- factored-skills grid initial --preset paper --workers 2
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path


def _status_kb(pid: int, field: str) -> int:
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith(field + ":"):
            return int(line.split()[1])
    return 0


def _pss_kb(pid: int) -> int:
    for line in Path(f"/proc/{pid}/smaps_rollup").read_text().splitlines():
        if line.startswith("Pss:"):
            return int(line.split()[1])
    return 0


def _children(pid: int) -> list[int]:
    found = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[1]) == pid:
            found.append(int(stat.parent.name))
    return found


def measure(command: list[str], interval: float) -> dict[str, dict[str, float]]:
    """Peak RSS and PSS (MB) of the command's main process and of each child it started."""
    process = subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    peaks: dict[int, dict[str, int]] = {}
    while process.poll() is None:
        for pid in [process.pid, *_children(process.pid)]:
            try:
                entry = peaks.setdefault(pid, {"rss": 0, "pss": 0})
                entry["rss"] = max(entry["rss"], _status_kb(pid, "VmHWM"))
                entry["pss"] = max(entry["pss"], _pss_kb(pid))
            except (OSError, ValueError):
                continue
        time.sleep(interval)
    if process.returncode != 0:
        raise SystemExit(f"the command failed with exit code {process.returncode}: {' '.join(command)}")
    names = {process.pid: "main"}
    names.update({pid: f"worker {i + 1}" for i, pid in enumerate(p for p in peaks if p != process.pid)})
    return {
        names[pid]: {"peak_rss_mb": round(v["rss"] / 1024, 1), "peak_pss_mb": round(v["pss"] / 1024, 1)}
        for pid, v in peaks.items()
        if v["rss"]
    }


def main() -> int:
    parser = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    parser.add_argument("--interval", type=float, default=0.2, help="seconds between readings")
    parser.add_argument("command", nargs="*", help="the command to measure (after --)")
    args = parser.parse_args()
    if not sys.platform.startswith("linux"):
        raise SystemExit("reads /proc: Linux only")
    with tempfile.TemporaryDirectory() as out:
        command = args.command or [
            "factored-skills", "kitchen", "run", "--preset", "quick", "--workers", "2", "--out", out,
        ]  # fmt: skip
        figures = measure(command, args.interval)
    print(" ".join(command))
    for name, values in figures.items():
        print(
            f"  {name:<10} peak RSS {values['peak_rss_mb']:>7.1f} MB   peak PSS {values['peak_pss_mb']:>7.1f} MB"
        )
    print(json.dumps(figures))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
