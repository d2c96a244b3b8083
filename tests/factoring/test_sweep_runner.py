"""Running units: executors agree with each other, the store is reused, corrupt results are recomputed."""

from __future__ import annotations

import numpy as np
import pytest

from factoring.sweep import LocalExecutor, ResultStore, Unit, run_units
from factoring.sweep.executors import _check_reachable

UNITS = [Unit("work", seed) for seed in range(5)]
CALLS: list[int] = []


def draw(scale: float, unit: Unit) -> np.ndarray:
    """A unit whose result depends only on its seed, as every experiment's units do."""
    CALLS.append(unit.seed)
    return scale * np.random.default_rng(unit.seed).random(4)


def fail_on_three(scale: float, unit: Unit) -> float:
    if unit.seed == 3:
        raise RuntimeError("unit 3 failed")
    return scale * unit.seed


def store_at(root):
    return ResultStore.open(root, "toy", {"scale": 2.0}, UNITS, resume=True)


def test_one_worker_and_a_pool_give_the_same_results_in_unit_order(tmp_path):
    one = run_units(draw, 2.0, UNITS, store_at(tmp_path / "a"), LocalExecutor(1), "toy")
    two = run_units(draw, 2.0, UNITS, store_at(tmp_path / "b"), LocalExecutor(2), "toy")
    assert list(one.results) == list(two.results) == UNITS
    for unit in UNITS:
        np.testing.assert_array_equal(one.results[unit], two.results[unit])
    assert sorted(u.seed for u in two.ran) == list(range(5))


def test_stored_units_are_reused_and_corrupt_ones_recomputed(tmp_path):
    store = store_at(tmp_path)
    first = run_units(draw, 2.0, UNITS, store, LocalExecutor(1), "toy")
    path = store.path(UNITS[2])
    path.write_bytes(path.read_bytes()[:-1])
    store.path(UNITS[4]).unlink()
    CALLS.clear()
    second = run_units(draw, 2.0, UNITS, store_at(tmp_path), LocalExecutor(1), "toy")
    assert sorted(CALLS) == [2, 4]
    assert [u.seed for u in second.reused] == [0, 1, 3]
    assert [u.seed for u, _ in second.rerun] == [2] and "truncated" in second.rerun[0][1]
    for unit in UNITS:
        np.testing.assert_array_equal(first.results[unit], second.results[unit])


def test_without_resume_nothing_is_read_from_the_store(tmp_path):
    store = store_at(tmp_path)
    run_units(draw, 2.0, UNITS, store, LocalExecutor(1), "toy")
    CALLS.clear()
    run_units(draw, 2.0, UNITS, store, LocalExecutor(1), "toy", resume=False)
    assert sorted(CALLS) == list(range(5))


@pytest.mark.parametrize("workers", [1, 2])
def test_a_failing_unit_raises_and_the_finished_ones_stay_stored(tmp_path, workers):
    store = store_at(tmp_path)
    with pytest.raises(RuntimeError, match="unit 3 failed"):
        run_units(fail_on_three, 2.0, UNITS, store, LocalExecutor(workers), "toy")
    assert store.is_complete(UNITS[0])
    assert not store.path(UNITS[3]).exists()


def test_workers_below_one_are_bad_input():
    with pytest.raises(ValueError, match="--workers must be >= 1"):
        LocalExecutor(0)


@pytest.mark.parametrize(
    "address,message",
    [
        ("127.0.0.1:1", "nothing answers at 127.0.0.1:1"),
        ("ray://127.0.0.1:1", "nothing answers at 127.0.0.1:1"),
        ("headnode", "expected 'auto', 'local', host:port or ray://host:port"),
        ("headnode:http", "expected 'auto', 'local', host:port"),
    ],
)
def test_a_ray_address_that_cannot_work_fails_fast_in_one_line(address, message):
    with pytest.raises(ValueError, match=message):
        _check_reachable(address, timeout=2.0)
