"""Every code block of the documentation marked runnable is run, as a reader would run it.

A block is runnable when the line ``<!-- runnable -->`` (invisible on the rendered page) stands right
before its opening fence, which must be a ```` ```python ```` fence. Each runs in a fresh Python process
in an empty folder, with this checkout first on the path, and must exit 0 within :data:`BUDGET` seconds.
The pages read are every ``*.md`` under ``docs/`` and the README.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
MARKER = "<!-- runnable -->"
BUDGET = 180  # seconds per block: a handful of env steps, plus the imports of PyBullet and numba


def pages() -> list[Path]:
    return [ROOT / "README.md", *sorted((ROOT / "docs").rglob("*.md"))]


def runnable_blocks(text: str) -> list[tuple[int, str]]:
    """(line number of the marker, code) of every block marked runnable; a marker not followed by a
    ```python block is an error."""
    lines = text.split("\n")
    found = []
    for i, line in enumerate(lines):
        if line.strip() != MARKER:
            continue
        j = i + 1
        while j < len(lines) and not lines[j].strip():
            j += 1
        fence = lines[j].strip() if j < len(lines) else ""
        if not fence.startswith("```python"):
            raise ValueError(f"line {i + 1}: {MARKER} is not followed by a ```python block")
        end = next((k for k in range(j + 1, len(lines)) if lines[k].strip() == "```"), None)
        if end is None:
            raise ValueError(f"line {j + 1}: the runnable block is never closed")
        found.append((i + 1, "\n".join(lines[j + 1 : end]) + "\n"))
    return found


def all_blocks() -> list[tuple[str, int, str]]:
    return [
        (str(page.relative_to(ROOT)), line, code)
        for page in pages()
        for line, code in runnable_blocks(page.read_text(encoding="utf-8"))
    ]


BLOCKS = all_blocks()


def test_the_env_quick_starts_are_marked_runnable():
    code = "\n".join(code for _, _, code in BLOCKS)
    assert 'gym.make("FactoredSkills/' in code and 'gym.make("FactoredSkills/Kitchen' in code
    assert {"docs/grid.md", "docs/kitchen.md", "docs/getting-started.md"} <= {page for page, _, _ in BLOCKS}


def test_a_misplaced_marker_is_an_error():
    with pytest.raises(ValueError, match="not followed by"):
        runnable_blocks(f"{MARKER}\n```bash\nls\n```\n")
    assert runnable_blocks(f"{MARKER}\n\n```python\nx = 1\n```\n") == [(1, "x = 1\n")]


@pytest.mark.parametrize(("page", "line", "code"), BLOCKS, ids=[f"{p}:{n}" for p, n, _ in BLOCKS])
def test_runnable_block(page, line, code, tmp_path):
    script = tmp_path / "block.py"
    script.write_text(code, encoding="utf-8")
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(filter(None, [str(ROOT), env.get("PYTHONPATH")]))
    env["MPLBACKEND"] = "Agg"
    done = subprocess.run(
        [sys.executable, str(script)],
        cwd=tmp_path,
        env=env,
        capture_output=True,
        text=True,
        timeout=BUDGET,
        check=False,
    )
    assert done.returncode == 0, f"{page}:{line} failed:\n{done.stderr[-3000:]}"
