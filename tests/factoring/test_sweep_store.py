"""The result store: checksummed unit files, the manifest, and the rules for opening a store."""

from __future__ import annotations

import hashlib
import json
import os
import pickle
from pathlib import Path

import numpy as np
import pytest

from factoring.sweep import CorruptResult, ResultStore, StoreError, Unit
from factoring.sweep.codec import ResultCodec
from factoring.sweep.store import config_hash

CONFIG = {"seeds": 3, "episodes": 10, "alpha": 0.15}
UNITS = [Unit("transfer", s, "factored") for s in range(3)]


def open_store(root, config=CONFIG, resume=False, experiment="grid initial", units=UNITS):
    return ResultStore.open(root, experiment, config, units, resume)


def test_a_result_round_trips_and_the_manifest_records_config_and_provenance(tmp_path):
    store = open_store(tmp_path)
    result = {"curve": np.arange(5.0), "phi": ["hasKey"]}
    store.save(UNITS[0], result)
    loaded = store.load(UNITS[0])
    np.testing.assert_array_equal(loaded["curve"], result["curve"])
    assert loaded["phi"] == ["hasKey"]
    manifest = json.loads((tmp_path / "manifest.json").read_text())
    assert manifest["config"] == CONFIG
    assert manifest["config_sha256"] == config_hash("grid initial", CONFIG)
    assert manifest["units"][0] == {
        "stage": "transfer",
        "seed": 0,
        "method": "factored",
        "n_tasks": None,
        "part": None,
    }
    assert manifest["package_version"] and manifest["libraries"]["numpy"] == np.__version__
    assert "git_commit" in manifest and "python" in manifest


def _damage(path, how):
    data = path.read_bytes()
    if how == "truncated":
        path.write_bytes(data[:-7])
    elif how == "flipped":
        i = len(data) - 3
        path.write_bytes(data[:i] + bytes([data[i] ^ 0xFF]) + data[i + 1 :])
    elif how == "empty":
        path.write_bytes(b"")
    elif how == "no header":
        path.write_bytes(data.partition(b"\n")[2])
    elif how == "garbage header":
        path.write_bytes(b"{not json\n" + data.partition(b"\n")[2])


@pytest.mark.parametrize(
    "how,reason",
    [
        ("truncated", "truncated"),
        ("flipped", "checksum mismatch"),
        ("empty", "no unit-result header"),
        ("no header", "no unit-result header"),
        ("garbage header", "no unit-result header"),
    ],
)
def test_damaged_unit_files_are_detected_before_decoding(tmp_path, how, reason):
    store = open_store(tmp_path)
    store.save(UNITS[1], list(range(100)))
    _damage(store.path(UNITS[1]), how)
    with pytest.raises(CorruptResult, match=reason):
        store.load(UNITS[1])
    assert not store.is_complete(UNITS[1])


def test_a_file_of_another_unit_or_config_is_refused(tmp_path):
    store = open_store(tmp_path)
    store.save(UNITS[0], "zero")
    store.path(UNITS[0]).rename(store.path(UNITS[1]))
    with pytest.raises(CorruptResult, match="holds unit 'transfer-seed000-factored'"):
        store.load(UNITS[1])
    other = open_store(tmp_path / "other", config={**CONFIG, "seeds": 4})
    other.save(UNITS[2], "two")
    store.path(UNITS[2]).write_bytes(other.path(UNITS[2]).read_bytes())
    with pytest.raises(CorruptResult, match="another config"):
        store.load(UNITS[2])


def test_a_missing_unit_is_reported_as_missing(tmp_path):
    with pytest.raises(CorruptResult, match="missing"):
        open_store(tmp_path).load(UNITS[0])


def test_resume_keeps_finished_units_and_refuses_another_config(tmp_path):
    store = open_store(tmp_path)
    store.save(UNITS[0], "zero")
    again = open_store(tmp_path, resume=True)
    assert again.load(UNITS[0]) == "zero"
    with pytest.raises(StoreError, match=r"another config \(seeds: 3 there, 4 here\)"):
        open_store(tmp_path, config={**CONFIG, "seeds": 4}, resume=True)
    assert again.load(UNITS[0]) == "zero"  # the refusal wrote nothing


def test_an_unfinished_sweep_is_not_discarded_without_resume(tmp_path):
    store = open_store(tmp_path)
    store.save(UNITS[0], "zero")
    with pytest.raises(StoreError, match=r"unfinished sweep \(1 of 3 units done\); pass --resume"):
        open_store(tmp_path)
    assert store.load(UNITS[0]) == "zero"


def test_a_finished_sweep_with_other_settings_is_refused_and_kept(tmp_path):
    store = open_store(tmp_path)
    for unit in UNITS:
        store.save(unit, unit.seed)
    before = {p.name: p.read_bytes() for p in sorted(tmp_path.rglob("*")) if p.is_file()}
    with pytest.raises(
        StoreError, match=r"finished sweep with other settings \(episodes: 10 there, 20 here\)"
    ):
        ResultStore.check_open(tmp_path, "grid initial", {**CONFIG, "episodes": 20}, resume=False)
    with pytest.raises(StoreError, match="its results are kept"):
        open_store(tmp_path, config={**CONFIG, "episodes": 20})
    assert {p.name: p.read_bytes() for p in sorted(tmp_path.rglob("*")) if p.is_file()} == before


def test_a_finished_sweep_rerun_with_its_own_settings_keeps_its_units_until_each_is_replaced(tmp_path):
    store = open_store(tmp_path)
    for unit in UNITS:
        store.save(unit, unit.seed)
    again = open_store(tmp_path)
    assert all(again.is_complete(u) for u in UNITS)  # nothing cleared: a failing rerun loses nothing
    again.save(UNITS[0], "new")
    assert again.load(UNITS[0]) == "new" and again.load(UNITS[1]) == 1


def test_a_store_of_another_experiment_is_never_overwritten(tmp_path):
    store = open_store(tmp_path)
    for unit in UNITS:
        store.save(unit, unit.seed)
    with pytest.raises(StoreError, match="holds a sweep of 'grid initial', not 'kitchen run'"):
        open_store(tmp_path, experiment="kitchen run")
    assert store.load(UNITS[2]) == 2


@pytest.mark.parametrize(
    "text,message",
    [
        ("{", "not a readable sweep manifest"),
        ("[1, 2]", "not a JSON object"),
        ('{"format": "something else"}', "not a sweep manifest"),
    ],
)
def test_a_damaged_manifest_is_one_clear_error(tmp_path, text, message):
    (tmp_path / "manifest.json").write_text(text)
    with pytest.raises(StoreError, match=message):
        open_store(tmp_path, resume=True)
    assert (tmp_path / "manifest.json").read_text() == text


def test_a_hand_edited_manifest_config_fails_its_checksum(tmp_path):
    open_store(tmp_path)
    manifest = json.loads((tmp_path / "manifest.json").read_text())
    manifest["config"]["seeds"] = 5
    (tmp_path / "manifest.json").write_text(json.dumps(manifest))
    with pytest.raises(StoreError, match="does not match its checksum"):
        ResultStore.read(tmp_path)


def test_load_all_names_the_first_problem(tmp_path):
    store = open_store(tmp_path)
    store.save(UNITS[0], 0)
    store.save(UNITS[1], 1)
    _damage(store.path(UNITS[1]), "truncated")
    with pytest.raises(StoreError, match=r"2 of 3 unit results unusable \(first: .*transfer-seed001"):
        store.load_all()


def test_resume_removes_partial_writes_of_a_killed_writer(tmp_path):
    store = open_store(tmp_path)
    partial = store.units_dir / ".transfer-seed000-factored.abc123.unit"
    partial.write_bytes(b"half")
    open_store(tmp_path, resume=True)
    assert not partial.exists()


def test_unit_ids_are_unique_and_file_name_safe():
    units = {Unit("eval", 3, part=1), Unit("eval", 3), Unit("eval", 3, "none", 2), Unit("train", 12)}
    ids = {u.id for u in units}
    assert len(ids) == len(units)
    assert "eval-seed003-part01" in ids and "eval-seed003-none-n2" in ids
    with pytest.raises(ValueError, match="lower-case"):
        Unit("Eval/..", 0)


class _Touch:
    """A pickle that creates a file when it is loaded: what a rewritten unit file could carry."""

    def __init__(self, path: Path):
        self.path = path

    def __reduce__(self):
        return (Path.touch, (self.path,))


def plant_pickle(store: ResultStore, unit: Unit, marker: Path) -> None:
    """Rewrite ``unit``'s file as its writer would have, but with a code-running pickle as the payload."""
    payload = pickle.dumps(_Touch(marker))
    header = {
        "format": "factored-skills/unit-result",
        "version": 2,
        "unit": unit.id,
        "config_sha256": store.config_sha256,
        "payload_bytes": len(payload),
        "payload_sha256": hashlib.sha256(payload).hexdigest(),
    }
    store.path(unit).write_bytes(json.dumps(header).encode() + b"\n" + payload)


def test_a_unit_file_rewritten_with_a_pickle_runs_no_code(tmp_path):
    store = open_store(tmp_path / "out")
    store.save(UNITS[0], {"curve": np.arange(3.0)})
    marker = tmp_path / "pwned"
    pickle.loads(pickle.dumps(_Touch(marker)))  # the payload does run code when unpickled
    assert marker.exists()
    marker.unlink()
    plant_pickle(store, UNITS[0], marker)
    assert store.is_complete(UNITS[0])  # its header and checksum are right: completeness reads no payload
    with pytest.raises(CorruptResult, match="cannot be decoded .*no zip signature"):
        store.load(UNITS[0])
    assert not marker.exists()


def test_completeness_is_decided_from_the_header_and_checksum_alone(tmp_path):
    class Refusing(ResultCodec):
        def decode(self, data):
            raise AssertionError("is_complete decoded a payload")

    store = open_store(tmp_path)
    store.save(UNITS[0], [1, 2])
    assert ResultStore(tmp_path, store.manifest, Refusing()).is_complete(UNITS[0])


def test_an_old_pickle_store_is_refused_for_reading_and_replaced_by_a_new_run(tmp_path):
    store = open_store(tmp_path)
    store.save(UNITS[0], 0)
    manifest = json.loads(store.manifest_path.read_text())
    manifest["version"] = 1
    store.manifest_path.write_text(json.dumps(manifest))
    message = (
        r"a store of format 1 \(pickled results\), which this program does not open; rerun without --resume"
    )
    with pytest.raises(StoreError, match=message):
        ResultStore.read(tmp_path)
    with pytest.raises(StoreError, match=message):
        open_store(tmp_path, resume=True)
    with pytest.raises(StoreError, match="holds a sweep of 'grid initial'"):
        open_store(tmp_path, experiment="kitchen run")
    fresh = open_store(tmp_path)
    assert fresh.manifest["version"] == 2 and not store.path(UNITS[0]).exists()


def test_links_in_a_store_are_never_followed(tmp_path):
    store = open_store(tmp_path / "out")
    store.path(UNITS[0]).symlink_to("/dev/zero")  # would be read forever if followed
    with pytest.raises(CorruptResult, match="unreadable"):
        store.load(UNITS[0])
    assert not store.is_complete(UNITS[0])
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    (elsewhere / "precious.unit").write_text("keep me")
    other = tmp_path / "other"
    open_store(other)
    os.rmdir(other / "units")
    (other / "units").symlink_to(elsewhere)
    with pytest.raises(StoreError, match="units is a symbolic link"):
        open_store(other)
    assert (elsewhere / "precious.unit").read_text() == "keep me"


@pytest.mark.parametrize("value", [float("nan"), float("inf")])
def test_a_non_finite_setting_is_refused_before_the_store_is_touched(tmp_path, value):
    with pytest.raises(StoreError, match="--threshold .*: settings must be finite numbers"):
        open_store(tmp_path, config={**CONFIG, "threshold": value})
    assert not any(tmp_path.iterdir())


def test_an_empty_root_is_refused_rather_than_read_as_the_current_folder():
    with pytest.raises(StoreError, match="--out is empty"):
        ResultStore.read("")
