"""One compiled version of the numba kernels for every process: compiled in a child, loaded from the cache.

Why: the same kernel compiled in a process and loaded from numba's on-disk cache by another process do
not round alike (fast-math reassociation lets LLVM order sums differently when it inlines the calls of
a freshly compiled kernel and when it links cached ones). Measured on a one-stage mileage prediction:
81278.44890402426 m compiled in-process against 81278.44890402415 m loaded from the cache; the wear loop
amplifies such 1e-15 differences to about 1 % of mileage over 27 stages, and common random numbers
across the designs of an optimisation need bitwise-identical results whichever process computes them.

So the first import of a kernel module in a fresh install runs `python -m railwear._compiled` in a child,
which exercises every entry point (contact tables, simulation, mileage stage, stability) and writes the
cache; the calling process and all its workers then load the same machine code. Kernel signatures that
the warm-up does not exercise are still compiled where they are first used, and such an in-process
compilation relinks the callees of the cached kernels too: callers must pass every argument (an omitted
array default is a signature numba never finds in its cache).

The same mechanism made results depend on which cached kernel a process loaded first: each kernel's
cache holds its own, differently reassociated copy of the right-hand side, and the first one loaded
served every later caller. The dynamics kernels are therefore compiled without fast-math (strict IEEE
rounds alike in every context; tests/unit/test_rosenbrock.py checks two loading orders in fresh
processes), and this warm-up keeps only the compile-once role for them.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

_IN_WARMUP = "RAILWEAR_COMPILING"
_state = {"ready": False, "busy": False}


def _entry_kernels():
    """The kernels called from Python (their callees are compiled and cached with them)."""
    from railwear.contact import _kernels as contact
    from railwear.dynamics import _kernels as dynamics
    from railwear.wear import _kernels as wear  # noqa: F401 - imported so that its module check runs

    return (contact.build_table, dynamics.rhs, dynamics.integrate, dynamics.integrate_rosenbrock)


def cached() -> bool:
    """True if numba's cache holds a current entry for every entry kernel (an index written for the
    kernel's present source; numba ignores an index whose source stamp differs)."""
    for kernel in _entry_kernels():
        cache_file = getattr(getattr(kernel, "_cache", None), "_cache_file", None)
        index = getattr(cache_file, "_index_path", None)
        if index is None or not Path(index).is_file():
            return False
        try:
            if not cache_file._load_index():  # {} when the index is stale or unreadable
                return False
        except Exception:  # numba internals changed: fall back to compiling in the child
            return False
    return True


def ensure_cached() -> None:
    """Compile the kernels in a child process unless the cache has them (once per process, cheap after).

    Called when a kernel module is imported, before any kernel can run in this process."""
    if _state["ready"] or _state["busy"] or os.environ.get(_IN_WARMUP):
        return
    _state["busy"] = True  # importing the other kernel modules below calls this again
    try:
        try:
            present = cached()
        except AttributeError:  # a kernel module is still half imported; its own call at its end does this
            return
        if not present:
            print("railwear: compiling the numba kernels once for this installation (about a minute) ...",
                  file=sys.stderr, flush=True)
            subprocess.run([sys.executable, "-m", "railwear._compiled"], check=True,
                           env=dict(os.environ, **{_IN_WARMUP: "1"}))
        _state["ready"] = True
    finally:
        _state["busy"] = False


def _exercise() -> None:
    """Run every computation once on tiny inputs (in the child; writes the cache)."""
    import numpy as np

    from railwear.contact.study import default_pair
    from railwear.contact.table import ContactTable
    from railwear.dynamics.simulation import Simulation
    from railwear.dynamics.stability import StabilityAnalysis
    from railwear.mileage.prediction import MileagePrediction
    from railwear.track.irregularity import IrregularitySpec, synthesize
    from railwear.track.line import curve_line

    from railwear.contact.conicity import delta_r_curve

    pair = default_pair()
    ContactTable.build(pair)
    for with_roll in (False, True):  # the direct contact search of `railwear conicity`
        delta_r_curve(pair, y_max=0.002, with_roll=with_roll)
    line = curve_line(500.0, 0.08, 70 / 3.6, curve_length=60.0)
    irregularity = synthesize(IrregularitySpec(seed=1), line.length + 200.0)
    for method in ("ros2", "rk4"):
        Simulation(line=line, pair=pair, irregularity=irregularity, method=method).run()
        MileagePrediction(pair=pair, line=line, irregularity=irregularity, max_stages=1, workers=1,
                          method=method).run()
    analysis = StabilityAnalysis(pair=pair, speeds=tuple(np.array([50.0, 150.0]) / 3.6), reference_speed=70 / 3.6)
    analysis.run()
    analysis.kick_test(50 / 3.6, distance=50.0)


if __name__ == "__main__":
    _exercise()
