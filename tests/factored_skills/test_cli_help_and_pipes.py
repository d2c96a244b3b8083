"""The CLI's --help of the tools, a closed output pipe, and the run lock left behind (none)."""

from __future__ import annotations

import inspect
import os
import subprocess
import sys
from pathlib import Path

import pytest

from factored_skills import cli, tool_parsers

ROOT = Path(__file__).resolve().parents[2]
ENV = {**os.environ, "PYTHONPATH": str(ROOT)}
TINY = ["grid", "initial", "--seeds", "1", "--train-domains", "1", "--test-domains", "1", "--episodes", "20"]


def run_cli(*args: str, **kwargs) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "factored_skills", *args], capture_output=True, text=True, env=ENV, **kwargs
    )


@pytest.mark.parametrize("tool", sorted(cli.TOOLS))
def test_tool_help_exits_0_shows_defaults_and_imports_nothing_heavy(tool) -> None:
    code = (
        "import sys; from factored_skills.cli import main; code = main([%r, '--help']); "
        "heavy = [m for m in ('numpy', 'sklearn', 'pybullet', 'factored_skills.experiments') if m in sys.modules]; "
        "assert not heavy, heavy; sys.exit(code)" % tool
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=ENV)
    assert done.returncode == 0, done.stderr
    assert done.stdout.startswith(f"usage: factored-skills {tool}") and done.stderr == ""
    assert "(default:" in done.stdout or tool == "tune"


def test_tool_help_lists_the_options_the_tools_take() -> None:
    """The help printed without heavy imports is the very parser each tool parses with."""
    import factored_skills.power
    import factored_skills.report
    import factored_skills.reproduce

    for tool, module in (
        ("report", factored_skills.report),
        ("reproduce", factored_skills.reproduce),
        ("power", factored_skills.power),
    ):
        assert f"parser = {tool}_parser()" in inspect.getsource(module.main), tool
        assert cli._tool_parser(tool).format_help() == getattr(tool_parsers, f"{tool}_parser")().format_help()
    assert "--grid" in inspect.getsource(
        sys.modules.get("factored_skills.tune") or __import__("factored_skills.tune").tune
    )


def test_tune_without_arguments_is_still_a_usage_error() -> None:
    done = run_cli("tune")
    assert done.returncode == 2 and done.stderr.startswith("error: usage: factored-skills tune")


def test_a_clean_run_leaves_no_lock_and_report_into_a_closed_pipe_is_quiet(tmp_path) -> None:
    out = tmp_path / "run"
    done = run_cli(*TINY, "--out", str(out), "--quiet")
    assert done.returncode == 0, done.stderr
    assert (out / "manifest.json").exists() and not (out / ".lock").exists()
    for args in (["report", str(out)], ["report", "--help"], ["--help"]):
        child = subprocess.Popen(
            [sys.executable, "-m", "factored_skills", *args],
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            env=ENV,
        )
        child.stdout.close()  # the reader is gone before anything is written: like `| head` ending early
        err = child.stderr.read().decode()
        child.wait(timeout=300)
        assert child.returncode in (0, 141), (args, child.returncode, err)
        # Progress lines may go to stderr; no pipe error, no traceback, no error line.
        assert "Broken pipe" not in err and "Traceback" not in err and "error" not in err.lower(), (args, err)
    assert not (out / ".lock").exists()  # report takes the lock too, and removes it
