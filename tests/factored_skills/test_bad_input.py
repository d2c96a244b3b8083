"""Bad input to the experiment commands and the result store: one line, exit 2, nothing written over.

Each row here is a row of the README's bad-input table.
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

from factored_skills.cli import main
from factoring import methods as registry
from factoring.sweep.store import config_hash

TINY = ["grid", "initial", "--seeds", "2", "--train-domains", "1", "--test-domains", "1", "--episodes", "20"]

#: Units of the 2-seed grid initial run the store tests make: per seed, the transfer loop and one unit per
#: method the registry evaluates once per seed.
GRID_UNITS = 2 * (1 + len(registry.applicable(registry.once())))


def snapshot(folder: Path) -> dict[str, bytes]:
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


@pytest.fixture(scope="module")
def finished(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("finished")
    assert main([*TINY, "--workers", "1", "--out", str(out)]) == 0
    return out


def fails_cleanly(argv, message, capsys, folder: Path | None = None) -> None:
    before = snapshot(folder) if folder else None
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("error:") and "\n" not in err, err
    assert message in err, err
    if folder:
        assert snapshot(folder) == before, "a refused command changed files"


def _rows(command: str, cases: list[tuple[list[str], str]]) -> list:
    """``command``'s cases as parameters ``(argv, message)`` named by the command and the flags."""
    return [
        pytest.param([*command.split(), *flags], message, id=f"{command} {' '.join(flags)}")
        for flags, message in cases
    ]


ADDED_VARIABLES = [
    (["--n-values", "4,0"], "increasing"),
    (["--n-values", "four"], "comma-separated"),
    (["--grouping", "most"], "--grouping"),
    (["--doormax-noisy-steps", "10", "--max-steps", "60"], "--doormax-noisy-steps"),
    (["--train-domains", "51"], "train-domains"),
    (["--seeds", "0"], "--seeds"),
    (["--preset", "huge"], "invalid choice"),
    (["--episodes", "many"], "invalid"),
]
#: Flags every command refuses with one line and exit 2 before it writes anything, by command.
BAD_FLAGS = [
    *_rows(
        "grid initial",
        [
            (["--seeds", "0"], "--seeds must be in 1..1000"),
            (["--seeds", "-3"], "--seeds must be in 1..1000, got -3"),
            (["--episodes", "many"], "invalid int value"),
            (["--train-domains", "41"], "--train-domains must be in 1..40"),
            (["--branch", "left"], "--branch must be one of"),
            (["--preset", "huge"], "invalid choice"),
            (["--workers", "0"], "argument --workers: must be in 1.."),
            (["--workers", "100000"], "this machine's cores, at least 4"),
            (["--workers", "two"], "--workers: must be a whole number of processes, got 'two'"),
        ],
    ),
    *_rows("grid redundant", ADDED_VARIABLES),
    *_rows("grid noisy", ADDED_VARIABLES),
    *_rows(
        "kitchen run",
        [
            (["--train-layouts", "0"], "--train-layouts must be in 1..16"),
            (["--test-layouts", "11"], "--test-layouts must be in 1..10"),
            (["--grouping", "most"], "--grouping 'most': unknown grouping threshold"),
            (["--explore", "random"], "--explore must be one of"),
            (["--epsilon", "2"], "--epsilon must be in 0..1, got 2.0"),
            (["--grouping", "inf"], "--grouping 'inf': grouping threshold 'inf' must be a fraction"),
            (["--grouping", "1.5"], "a count of variables must be a whole number"),
            (["--preset", "huge"], "invalid choice"),
            (["--bearing", "maybe"], "invalid true/false value: 'maybe'"),
        ],
    ),
    *_rows(
        "kitchen render",
        [
            (["--layout", "test/10"], "no layout test/10: the test split has layouts 0-9"),
            (["--size", "5"], "--size: must be between 16 and 2048 pixels, not 5"),
            (["--size", "big"], "--size: not an integer: 'big'"),
            (["--fps", "0"], "--fps: must be between 1 and 240 frames per second, not 0"),
            (["--fps", "inf"], "--fps: must be between 1 and 240 frames per second, not inf"),
            (["--fps", "nan"], "--fps: must be between 1 and 240 frames per second, not nan"),
            (["--seed", "-1"], "--seed: must be a non-negative integer, not -1"),
            (["--seed", "1.5"], "--seed: not an integer: '1.5'"),
        ],
    ),
]


@pytest.mark.parametrize(("argv", "message"), BAD_FLAGS)
def test_bad_flags_are_one_line_and_write_nothing(tmp_path, capsys, argv, message):
    fails_cleanly([*argv, "--out", str(tmp_path / "out")], message, capsys, tmp_path)
    assert not (tmp_path / "out").exists()


def refuses_a_file_as_out(argv: list[str], tmp_path: Path, capsys) -> None:
    """``argv`` with ``--out`` naming an existing file: refused in one line, the file left as it was."""
    target = tmp_path / "taken"
    target.write_text("keep me")
    fails_cleanly([*argv, "--out", str(target)], "not a directory", capsys, tmp_path)


def help_text(argv: list[str], capsys) -> str:
    """What ``argv --help`` prints (it exits 0)."""
    with pytest.raises(SystemExit) as exit_info:
        main([*argv, "--help"])
    assert exit_info.value.code == 0
    return capsys.readouterr().out


@pytest.mark.parametrize(
    "content,message",
    [
        (None, "no such file"),
        ("{seeds: 2", "not valid JSON (Expecting property name enclosed in double quotes at line 1)"),
        ("[2]", "must be a JSON object of settings, got list"),
        ('{"sedes": 2}', "unknown setting 'sedes' (known: seeds, threshold"),
        ('{"seeds": "two"}', "'seeds' must be int, got \"two\""),
        ('{"episodes": 1.5}', "'episodes' must be int, got 1.5"),
        ('{"branch": true}', "'branch' must be str, got true"),
        ('{"out": "elsewhere"}', "unknown setting 'out'"),
        ('{"seeds": 2, "seeds": 3}', "duplicate key 'seeds'"),
        ('{"alpha": NaN}', "NaN is not a JSON number (numbers must be finite)"),
        ('{"alpha": 1e999}', "1e999 is too large for a number"),
        ("[" * 100_000 + "]" * 100_000, "nested deeper than 64 levels"),
    ],
)
def test_bad_config_files(tmp_path, capsys, content, message):
    config = tmp_path / "config.json"
    if content is not None:
        config.write_text(content)
    fails_cleanly([*TINY, "--config", str(config), "--out", str(tmp_path / "out")], message, capsys)
    assert not (tmp_path / "out" / "manifest.json").exists()


def test_an_endless_config_file_is_refused_after_the_size_cap(tmp_path, capsys):
    fails_cleanly(
        [*TINY, "--config", "/dev/zero", "--out", str(tmp_path / "out")], "larger than 4 MB", capsys
    )
    assert not (tmp_path / "out").exists()


def test_a_config_file_sets_fields_and_flags_override_it(tmp_path):
    config = tmp_path / "config.json"
    config.write_text(json.dumps({"episodes": 15, "alpha": 1, "test-domains": 2}))
    out = tmp_path / "out"
    assert (
        main([*TINY, "--config", str(config), "--test-domains", "1", "--workers", "1", "--out", str(out)])
        == 0
    )
    args = json.loads((out / "summary.json").read_text())["args"]
    assert (args["episodes"], args["alpha"], args["test_domains"]) == (20, 1.0, 1)  # TINY's --episodes wins


def test_resume_with_another_config_is_refused(finished, capsys):
    argv = [*TINY[:-1], "21", "--resume", "--out", str(finished)]
    fails_cleanly(argv, "holds a sweep with another config (episodes: 20 there, 21 here)", capsys, finished)


def test_an_unfinished_sweep_needs_resume(finished, tmp_path, capsys):
    out = tmp_path / "out"
    shutil.copytree(finished, out)
    (out / "units" / "baseline-seed001-none.unit").unlink()
    fails_cleanly(
        [*TINY, "--out", str(out)],
        f"holds an unfinished sweep ({GRID_UNITS - 1} of {GRID_UNITS} units done); pass --resume",
        capsys,
        out,
    )


def test_another_experiments_folder_is_never_overwritten(finished, capsys):
    argv = ["grid", "grouping", *TINY[2:], "--out", str(finished)]
    fails_cleanly(
        argv, "holds a sweep of 'grid initial', not 'grid grouping'; choose another --out", capsys, finished
    )


@pytest.mark.parametrize(
    "damage,message",
    [
        (lambda text: text[: len(text) // 2], "manifest.json: not a readable sweep manifest"),
        (lambda text: text.replace('"episodes": 20', '"episodes": 30'), "does not match its checksum"),
        (
            lambda text: text.replace('"version": 2', '"version": 7'),
            "manifest version 7, this program reads 2",
        ),
    ],
)
def test_a_damaged_manifest_is_reported_by_run_and_report(finished, tmp_path, capsys, damage, message):
    out = tmp_path / "out"
    shutil.copytree(finished, out)
    manifest = out / "manifest.json"
    manifest.write_text(damage(manifest.read_text()))
    fails_cleanly([*TINY, "--resume", "--out", str(out)], message, capsys, out)
    fails_cleanly(["report", str(out)], message, capsys, out)


def test_report_refuses_a_folder_without_a_store_or_with_a_damaged_unit(finished, tmp_path, capsys):
    fails_cleanly(["report", str(tmp_path)], "no sweep here (no manifest.json)", capsys, tmp_path)
    out = tmp_path / "out"
    shutil.copytree(finished, out)
    unit = out / "units" / "transfer-seed001-factored.unit"
    unit.write_bytes(unit.read_bytes()[:-1])
    fails_cleanly(["report", str(out)], f"1 of {GRID_UNITS} unit results unusable (first: ", capsys, out)
    fails_cleanly(["report", "--bogus", str(out)], "unrecognized arguments: --bogus", capsys, out)


@pytest.mark.parametrize(
    "argv,message",
    [
        (
            [*TINY, "--min-impurity-decrease", "inf"],
            "--min-impurity-decrease inf: settings must be finite numbers",
        ),
        ([*TINY, "--threshold", "nan"], "--threshold nan: settings must be finite numbers"),
        ([*TINY, "--seeds", "1000000000"], "--seeds must be in 1..1000"),
        ([*TINY, "--episodes", "1e20"], "invalid int value: '1e20'"),
        ([*TINY, "--episodes", "100000", "--max-steps", "1000"], "steps per learning run needs 1.6 GB"),
        (["grid", "redundant", "--n-values", "100000"], "--n-values: at most 16 numbers, each in 0..256"),
        (["grid", "noisy", "--n-values", "100000000"], "--n-values: at most 16 numbers, each in 0..256"),
        (["kitchen", "run", "--grouping", "0"], "--grouping '0'"),
    ],
)
def test_a_late_failing_setting_leaves_a_finished_store_untouched(finished, capsys, argv, message):
    """Every setting is checked when the arguments are built, before the store in --out is opened."""
    fails_cleanly([*argv, "--workers", "1", "--out", str(finished)], message, capsys, finished)


def test_equivalent_n_values_spellings_resume_each_other(tmp_path):
    from factored_skills.experiments.grid.extra_variables import AddedVariablesArgs

    assert (
        AddedVariablesArgs(n_values="4,,8").n_values == AddedVariablesArgs(n_values=" 4, 8").n_values == "4,8"
    )


def test_suite_help_lists_the_suites_commands(capsys):
    assert main(["kitchen", "--help"]) == 0
    out = capsys.readouterr().out
    assert "kitchen run" in out and "grid initial" not in out


@pytest.mark.parametrize(
    "key,value,message",
    [
        ("seeds", "2", "config setting 'seeds' must be int, got \"2\" (edited by hand?)"),
        ("alpha", None, "config setting 'alpha' must be float, got null"),
        ("seeds", True, "config setting 'seeds' must be int, got true"),
    ],
)
def test_report_on_a_manifest_whose_config_types_were_edited_is_one_line(
    finished, tmp_path, capsys, key, value, message
):
    out = tmp_path / "out"
    shutil.copytree(finished, out)
    manifest = json.loads((out / "manifest.json").read_text())
    manifest["config"][key] = value
    manifest["config_sha256"] = config_hash(manifest["experiment"], manifest["config"])  # checksum and all
    (out / "manifest.json").write_text(json.dumps(manifest))
    fails_cleanly(["report", str(out)], message, capsys, out)
