"""The one executor interface: input order, failures as data, serial and process pool alike."""

from __future__ import annotations

import functools
import os
import time

import pytest

from airfoil_tool.errors import InputError
from airfoil_tool.executor import (Executor, LocalExecutor, Outcome, SerialExecutor, default_executor,
                                   map_values)


def collatz_steps(n: int) -> int:
    """A known answer per item (steps of the 3n+1 map to reach 1), slower for the first items
    so a pool finishes them out of order."""
    time.sleep(0.05 if n < 3 else 0.0)
    k = 0
    while n != 1:
        n = 3 * n + 1 if n % 2 else n // 2
        k += 1
    return k


KNOWN = {1: 0, 2: 1, 3: 7, 6: 8, 7: 16, 9: 19, 27: 111, 97: 118}


def picky(n: int, *, bad: int = 3) -> int:
    if n == bad:
        raise InputError(f"{n} is not allowed", field="n")
    if n == bad + 1:
        raise ValueError("four\nis right out")
    return n * n


def die_on(n: int, *, victim: int) -> int:
    if n == victim:
        os._exit(7)
    time.sleep(0.05)
    return n


EXECUTORS = [SerialExecutor(), LocalExecutor(2)]
IDS = ["serial", "local2"]


def test_invariant_both_executors_follow_the_protocol():
    for ex in EXECUTORS:
        assert isinstance(ex, Executor)


@pytest.mark.parametrize("ex", EXECUTORS, ids=IDS)
def test_golden_results_in_input_order_with_known_values(ex):
    items = list(KNOWN)
    seen = []
    out = ex.map(collatz_steps, items, on_done=seen.append)
    assert [o.index for o in out] == list(range(len(items)))
    assert [o.value for o in out] == [KNOWN[n] for n in items]
    assert all(o.ok and o.error is None and o.wall_s >= 0 for o in out)
    assert sorted(o.index for o in seen) == list(range(len(items)))   # once per item


def test_invariant_serial_and_pool_give_identical_outcomes():
    items = list(range(1, 40))
    fn = functools.partial(picky, bad=11)
    a = SerialExecutor().map(fn, items)
    b = LocalExecutor(2).map(fn, items)
    assert [(o.index, o.value, o.error) for o in a] == [(o.index, o.value, o.error) for o in b]


@pytest.mark.parametrize("ex", EXECUTORS, ids=IDS)
def test_robust_a_failing_item_is_reported_not_dropped(ex):
    out = ex.map(picky, [1, 2, 3, 4, 5])
    assert len(out) == 5
    assert [o.ok for o in out] == [True, True, False, False, True]
    assert [o.value for o in out if o.ok] == [1, 4, 25]
    e3, e4 = out[2].error, out[3].error
    assert (e3.type, e3.field, e3.exit_code) == ("InputError", "n", 2)
    assert e3.message == "n: 3 is not allowed"
    assert (e4.type, e4.message, e4.field) == ("ValueError", "four is right out", None)
    with pytest.raises(InputError) as raised:
        out[2].unwrap()
    assert raised.value.field == "n" and str(raised.value) == "n: 3 is not allowed"
    with pytest.raises(RuntimeError, match="ValueError: four is right out"):
        out[3].unwrap()
    with pytest.raises(InputError):
        map_values(ex, picky, [1, 3])


def test_robust_a_dead_worker_fails_the_unfinished_items_as_data():
    items = list(range(8))
    out = LocalExecutor(2).map(functools.partial(die_on, victim=5), items)
    assert len(out) == len(items) and [o.index for o in out] == items
    assert out[5].error is not None and out[5].error.type == "WorkerDied"
    for o in out:
        assert (o.ok and o.value == o.index) or o.error.type == "WorkerDied"


def test_robust_worker_count_is_checked_naming_the_field():
    for bad in (0, -1, 1.5, True):
        with pytest.raises(InputError) as e:
            LocalExecutor(bad)
        assert e.value.field == "workers"


def test_invariant_one_worker_or_one_item_runs_in_this_process():
    pid = os.getpid()
    assert [o.value for o in LocalExecutor(1).map(lambda _: os.getpid(), [0, 1])] == [pid, pid]
    assert LocalExecutor(2).map(lambda _: os.getpid(), [0])[0].value == pid
    assert isinstance(default_executor(1), SerialExecutor)
    assert Outcome(0, value=3).unwrap() == 3
