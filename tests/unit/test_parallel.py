"""Executors: order of results, results as they finish, a worker that dies, bad options."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from railwear.errors import ConfigError
from railwear.parallel import LocalExecutor, SerialExecutor, make_executor


def square(x):
    return x * x


def die_once(task):
    """Kill the worker process the first time a given item runs (a marker file remembers it)."""
    value, marker = task
    if value == 3 and not Path(marker).exists():
        Path(marker).write_text("died")
        os._exit(1)
    return value * 10


@pytest.mark.parametrize("executor", [SerialExecutor(), LocalExecutor(2)], ids=["serial", "local"])
def test_results_in_item_order_and_reported_as_they_finish(executor):
    seen = {}
    with executor:
        out = executor.map(square, range(7), on_result=lambda i, r: seen.__setitem__(i, r))
    assert out == [i * i for i in range(7)]
    assert seen == dict(enumerate(out))


def test_a_worker_that_dies_is_replaced_and_its_item_run_again(tmp_path):
    marker = tmp_path / "marker"
    with LocalExecutor(2) as executor:
        out = executor.map(die_once, [(i, str(marker)) for i in range(6)])
    assert marker.exists()  # the worker really died once
    assert out == [i * 10 for i in range(6)]


def test_a_worker_that_keeps_dying_ends_with_a_clear_error(tmp_path):
    from railwear.errors import RailwearError

    with LocalExecutor(2, retries=0) as executor, pytest.raises(RailwearError, match="worker process died"):
        executor.map(die_once, [(i, str(tmp_path / "m")) for i in range(6)])


def test_bad_executor_options():
    with pytest.raises(ConfigError, match="not both"):
        make_executor(scheduler="tcp://x:1", dask_local=2)
    with pytest.raises(ConfigError, match="workers=0 must be >= 1"):
        LocalExecutor(0)
