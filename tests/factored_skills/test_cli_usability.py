"""Issue 15's command-line frictions, each retried as the issue wrote it, with the answer it now gets.

Every test names the friction it retries. Runs are tiny grid sweeps in this process (one worker), so
standard error is pytest's capture, not a terminal: exactly the case of a run whose stderr goes to a file.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from factored_skills.cli import COMMANDS, main
from factored_skills.experiments.outputs import Outputs, write_outputs
from factoring import methods as registry
from factoring.sweep.progress import is_progress_line
from kitchen_sim import regenerate_layouts
from scenes.kitchen_dataset import DATA_ROOT, load_kitchen_layout

TINY = ["grid", "initial", "--seeds", "1", "--train-domains", "1", "--test-domains", "1", "--episodes", "20"]
UNITS = 1 + len(registry.applicable(registry.once()))  # one seed: the transfer loop, then one unit per
# method run once per seed (those that need no hand-given frame: grid initial has none)


def messages(err: str) -> list[str]:
    """The lines of standard error that are not progress."""
    return [
        line for line in err.replace("\r", "\n").splitlines() if line.strip() and not is_progress_line(line)
    ]


@pytest.mark.parametrize("suite", ["kitchen", "grid"])
def test_suite_help_lists_the_suites_commands(suite, capsys):
    """`factored-skills kitchen --help` answered `error: unknown command 'kitchen --help'`."""
    assert main([suite, "--help"]) == 0
    out = capsys.readouterr().out
    assert all(f"{suite} {command}" in out for s, command in COMMANDS if s == suite)


def test_ctrl_c_during_a_sweep_is_one_line_naming_resume_and_exit_130(tmp_path, capsys, monkeypatch):
    """Ctrl-C printed a 20-line KeyboardInterrupt traceback with no --resume hint."""
    from factoring.sweep.store import ResultStore

    save, calls = ResultStore.save, []

    def save_then_ctrl_c(self, unit, result):  # Ctrl-C arrives after the first unit is saved
        if calls:
            raise KeyboardInterrupt
        calls.append(unit)
        return save(self, unit, result)

    monkeypatch.setattr(ResultStore, "save", save_then_ctrl_c)
    assert main([*TINY, "--workers", "1", "--out", str(tmp_path)]) == 130
    lines = messages(capsys.readouterr().err)
    assert len(lines) == 1, lines
    assert (
        lines[0].startswith(f"interrupted: Ctrl-C; grid initial: 1 of {UNITS} units finished")
        and "--resume" in lines[0]
    )


def test_ctrl_c_while_the_outputs_are_written_names_resume_too(tmp_path, capsys, monkeypatch):
    """An interrupt after the last unit, while figures are drawn, must also say how to go on."""
    from factored_skills.experiments import outputs

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(outputs, "write_npz", interrupted)
    assert main([*TINY, "--workers", "1", "--out", str(tmp_path)]) == 130
    lines = messages(capsys.readouterr().err)
    assert len(lines) == 1 and "while writing the outputs" in lines[0], lines
    assert "--resume" in lines[0] and f"factored-skills report {tmp_path}" in lines[0]
    assert len(list((tmp_path / "units").glob("*.unit"))) == UNITS


def test_importing_the_kitchen_prints_no_pybullet_banner():
    """The PyBullet build banner was printed once per process, into the progress bars."""
    done = subprocess.run(
        [sys.executable, "-c", "import kitchen_sim.world, kitchen_sim.env; print('after')"],
        capture_output=True, text=True, timeout=120, check=True,
    )  # fmt: skip
    assert done.stdout == "after\n" and done.stderr == "", (done.stdout, done.stderr)


def test_progress_is_a_line_per_unit_when_stderr_is_not_a_terminal(tmp_path, capsys):
    """Standard error redirected to a file was one 1,691-character line of carriage-return updates."""
    assert main([*TINY, "--workers", "1", "--out", str(tmp_path)]) == 0
    err = capsys.readouterr().err
    assert "\r" not in err
    lines = err.splitlines()
    progress = [line for line in lines if is_progress_line(line)]
    assert [line.split(" (")[0] for line in progress] == [
        f"grid initial: unit {k}/{UNITS} done" for k in range(1, UNITS + 1)
    ]
    assert {line.split("(")[1].rstrip(")") for line in progress} == {
        "transfer-seed000-factored",
        *(f"baseline-seed000-{m.name}" for m in registry.applicable(registry.once())),
    }


def test_quiet_prints_only_the_files_written(tmp_path, capsys):
    """There was no --quiet: no progress bars, only errors and the final list of files."""
    assert main([*TINY, "--workers", "1", "--quiet", "--out", str(tmp_path)]) == 0
    captured = capsys.readouterr()
    assert captured.err == ""
    lines = captured.out.splitlines()
    assert lines[0] == "wrote:" and all(Path(line.strip()).is_file() for line in lines[1:])
    assert {Path(line.strip()).name for line in lines[1:]} >= {
        "summary.json",
        "factored_sets.json",
        "summary.md",
    }


def test_quiet_report_prints_only_the_files_written(tmp_path, capsys):
    assert main([*TINY, "--workers", "1", "--quiet", "--out", str(tmp_path)]) == 0
    capsys.readouterr()
    assert main(["report", str(tmp_path), "--quiet"]) == 0
    captured = capsys.readouterr()
    assert captured.err == "" and captured.out.splitlines()[0] == "wrote:"


def test_a_status_line_comes_before_the_figures_are_drawn(tmp_path, capsys):
    """About 10 s of silence while figures and video were written."""
    seen: list[str] = []

    def figure() -> Path:
        seen.append(capsys.readouterr().err)  # what the user has seen when drawing starts
        path = tmp_path / "figure.png"
        path.write_bytes(b"png")
        return path

    outputs = Outputs({"experiment": "toy"}, {}, {}, "no curves", figures=[figure], lines=["summary"])
    write_outputs(outputs, tmp_path)
    assert seen and "writing figures" in seen[0]


def _help(argv: list[str], capsys) -> str:
    """Help text of ``argv``: a command's parser exits 0, a tool's --help is answered by cli.main (0)."""
    try:
        code = main(argv)
    except SystemExit as stopped:
        code = stopped.code
    assert code == 0
    return capsys.readouterr().out


@pytest.mark.parametrize("command", sorted(COMMANDS))
def test_help_texts_show_no_double_backticks(command, capsys):
    """Help texts showed raw double backticks (reStructuredText from the docstrings)."""
    text = _help([*command, "--help"], capsys)
    assert "``" not in text and "usage: factored-skills" in text


def test_report_and_regenerate_help_show_no_double_backticks(capsys):
    assert "``" not in _help(["report", "--help"], capsys)
    with pytest.raises(SystemExit):
        regenerate_layouts.main(["--help"])
    assert "``" not in capsys.readouterr().out


def test_execution_flags_are_listed_with_the_workers_default(capsys):
    text = _help(["grid", "initial", "--help"], capsys)
    assert "--quiet" in text and "--resume" in text and "default: one per core" in text


def _stored() -> dict[str, bytes]:
    return {str(p): p.read_bytes() for p in sorted(DATA_ROOT.rglob("*.json"))}


@pytest.fixture
def no_sampling(monkeypatch):
    """Regenerating samples 30 kitchens with the simulator; these tests need two stored ones."""
    layouts = {"train": [load_kitchen_layout("train/0")], "test": [load_kitchen_layout("test/0")]}
    monkeypatch.setattr(regenerate_layouts, "regenerate", lambda seed: layouts)
    return layouts


def test_regenerate_without_out_refuses_and_writes_nothing(capsys, monkeypatch):
    """`python -m kitchen_sim.regenerate_layouts --seed 7` silently rewrote 31 files of the shipped dataset."""
    before = _stored()
    monkeypatch.setattr(regenerate_layouts, "regenerate", lambda seed: pytest.fail("sampled before refusing"))
    assert regenerate_layouts.main(["--seed", "7"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("error: --out DIR is required") and "\n" not in err and "--in-place" in err
    assert _stored() == before


@pytest.mark.parametrize("inside", ["", "v1", "v1/train"])
def test_regenerate_into_the_shipped_data_needs_in_place(inside, capsys, monkeypatch):
    before = _stored()
    monkeypatch.setattr(regenerate_layouts, "regenerate", lambda seed: pytest.fail("sampled before refusing"))
    assert regenerate_layouts.main(["--seed", "7", "--out", str(DATA_ROOT / inside)]) == 2
    err = capsys.readouterr().err.strip()
    assert "shipped data" in err and "--in-place" in err and "\n" not in err
    assert _stored() == before


def test_regenerate_writes_where_told(tmp_path, capsys, no_sampling):
    before = _stored()
    assert regenerate_layouts.main(["--seed", "7", "--out", str(tmp_path)]) == 0
    assert (tmp_path / "v1" / "train" / "00.json").read_text() == no_sampling["train"][0].to_json()
    assert (tmp_path / "v1" / "manifest.json").exists() and _stored() == before
    assert f"to {tmp_path / 'v1'}" in capsys.readouterr().out


def test_in_place_is_what_rewrites_the_shipped_split(monkeypatch, no_sampling):
    written = []
    monkeypatch.setattr(
        regenerate_layouts,
        "write_kitchen_layouts",
        lambda layouts, seed, root, generator: written.append((root, generator)) or root,
    )
    tasks = []  # the task splits of the (fake) regenerated layouts must not reach the shipped data either
    monkeypatch.setattr(
        regenerate_layouts, "write_kitchen_task_splits", lambda splits, root: tasks.append(root) or root
    )
    assert regenerate_layouts.main(["--in-place"]) == 0
    assert written == [(DATA_ROOT, regenerate_layouts.IN_PLACE_COMMAND)] and tasks == [DATA_ROOT]


def test_the_final_table_says_what_n_is(tmp_path, capsys):
    """The final table's columns read `n=1 n=3 n=4` without saying n is the number of training tasks."""
    assert main([*TINY, "--workers", "1", "--out", str(tmp_path)]) == 0
    assert "n = number of training tasks" in capsys.readouterr().out
