"""Executors for independent work (sections of a line, evaluations of a gradient, grid points, seeds).

One interface, in the manner of `concurrent.futures`:

``executor.map(function, items, on_result=None) -> list``
    the results in the order of the items; ``on_result(index, result)`` is called in the calling
    process as soon as each one is finished (checkpoints are written there, so that a study that is
    stopped keeps everything already computed).
``executor.workers``
    how many items run at the same time.
``executor.close()``

`SerialExecutor` runs in the calling process, `LocalExecutor` in local worker processes (the default),
`DaskExecutor` on a Dask distributed cluster (``--scheduler ADDRESS``) or on a local Dask cluster it
starts (``--dask-local N``). Functions and items must be picklable (module-level functions and plain
data). The work itself never depends on the executor: the same items give the same results, bit for
bit, whichever runs them.

A worker process that dies (killed, out of memory) is replaced and its unfinished items are run again,
up to ``retries`` times; items already finished are kept.
"""

from __future__ import annotations

import os
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool

from railwear.errors import ConfigError, RailwearError

#: Times an item whose worker died is run again before the map gives up.
DEFAULT_RETRIES = 2


def available_cores() -> int:
    """Cores this process may use."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not Linux
        return os.cpu_count() or 1


class SerialExecutor:
    """Runs everything in the calling process (for tests and debugging)."""

    workers = 1
    name = "serial"
    #: Whether ``map`` of a single item runs it in the calling process (so the item may start processes
    #: of its own, up to ``workers``): true here and for `LocalExecutor`, not for a Dask cluster.
    runs_lone_item_here = True

    def map(self, function, items, on_result=None) -> list:
        results = []
        for index, item in enumerate(items):
            results.append(function(item))
            if on_result:
                on_result(index, results[-1])
        return results

    def close(self):
        pass

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


class LocalExecutor(SerialExecutor):
    """A pool of local worker processes, created on first use and kept for later maps."""

    def __init__(self, workers: int | None = None, retries: int = DEFAULT_RETRIES):
        if workers is not None and int(workers) < 1:
            raise ConfigError(f"workers={workers!r} must be >= 1")
        self.workers = max(1, int(workers or available_cores()))
        self.retries = int(retries)
        self.name = f"local processes ({self.workers})"
        self._pool = None

    def map(self, function, items, on_result=None) -> list:
        items = list(items)
        if self.workers == 1 or len(items) <= 1:
            return super().map(function, items, on_result)
        results: dict[int, object] = {}
        for attempt in range(self.retries + 1):
            if self._pool is None:
                self._pool = ProcessPoolExecutor(max_workers=self.workers)
            pending = {self._pool.submit(function, items[i]): i for i in range(len(items)) if i not in results}
            try:
                while pending:
                    done, _ = wait(pending, return_when=FIRST_COMPLETED)
                    for future in done:
                        index = pending.pop(future)
                        results[index] = future.result()
                        if on_result:
                            on_result(index, results[index])
                break
            except BrokenProcessPool:
                # a worker died: the pool is unusable; start a new one and run what is unfinished
                self._pool.shutdown(wait=False, cancel_futures=True)
                self._pool = None
                if attempt == self.retries:
                    raise RailwearError(f"a worker process died {self.retries + 1} times; "
                                        f"{len(items) - len(results)} of {len(items)} items unfinished") from None
        return [results[i] for i in range(len(items))]

    def close(self):
        if self._pool is not None:
            self._pool.shutdown()
            self._pool = None


class DaskExecutor(SerialExecutor):
    """Runs the items on a Dask distributed cluster.

    Parameters
    ----------
    address : str, optional
        Scheduler address (``tcp://host:8786``) of a running cluster.
    local_workers : int, optional
        Without an address: start a `distributed.LocalCluster` of this many single-threaded worker
        processes (closed again by `close`).
    retries : int
        Times Dask reruns an item whose worker died (Dask's own ``retries``).
    """

    runs_lone_item_here = False

    def __init__(self, address: str | None = None, local_workers: int | None = None,
                 retries: int = DEFAULT_RETRIES):
        try:
            from distributed import Client, LocalCluster
        except ImportError:  # pragma: no cover - the test install has it
            raise ConfigError("a Dask cluster needs the 'distributed' package: pip install 'railwear[dask]'") from None
        if (address is None) == (local_workers is None):
            raise ConfigError("DaskExecutor: give either a scheduler address or local_workers, not both or neither")
        self.retries = int(retries)
        self._cluster = None
        if address is None:
            if int(local_workers) < 1:
                raise ConfigError(f"--dask-local {local_workers!r}: the number of workers must be >= 1")
            self._cluster = LocalCluster(n_workers=int(local_workers), threads_per_worker=1, processes=True,
                                         dashboard_address=None)
            self._client = Client(self._cluster)
            self.name = f"local Dask cluster ({local_workers})"
        else:
            try:
                self._client = Client(address, timeout=30)
            except (OSError, TimeoutError) as exc:
                raise ConfigError(f"--scheduler {address!r}: cannot reach the Dask scheduler ({exc})") from None
            self.name = f"Dask cluster at {address}"

    @property
    def workers(self) -> int:
        threads = self._client.nthreads()
        return max(1, sum(threads.values()))

    def map(self, function, items, on_result=None) -> list:
        from distributed import as_completed

        items = list(items)
        if not items:
            return []
        futures = self._client.map(function, items, pure=False, retries=self.retries)
        index = {f.key: i for i, f in enumerate(futures)}
        results: dict[int, object] = {}
        for future in as_completed(futures):
            i = index[future.key]
            results[i] = future.result()
            if on_result:
                on_result(i, results[i])
        return [results[i] for i in range(len(items))]

    def close(self):
        self._client.close()
        if self._cluster is not None:
            self._cluster.close()


def make_executor(workers: int | None = None, scheduler: str | None = None, dask_local: int | None = None):
    """The executor the command-line options ask for: a Dask cluster, else local processes."""
    if scheduler and dask_local:
        raise ConfigError("give --scheduler or --dask-local, not both")
    if scheduler or dask_local:
        return DaskExecutor(address=scheduler, local_workers=dask_local)
    return LocalExecutor(workers)
