"""What every results folder records about how it was made: `metadata.json`.

Versions of railwear and of the libraries the numbers depend on, the command line, the host, the date,
the wall time, the seeds and hashes of the inputs (the resolved settings and the contents of every file
they name), so that a result can be traced and re-run (``case.toml`` beside it is the resolved case).
"""

from __future__ import annotations

import hashlib
import json
import platform
import socket
import sys
import time
from datetime import datetime, timezone
from importlib import metadata as importlib_metadata
from pathlib import Path

from railwear import __version__

#: Libraries whose versions can change a result or its files.
DEPENDENCIES = ("numpy", "scipy", "numba", "llvmlite", "matplotlib", "click", "rich", "dask", "distributed")


def _version(name: str) -> str | None:
    try:
        return importlib_metadata.version(name)
    except importlib_metadata.PackageNotFoundError:
        return None


def input_hashes(case) -> dict:
    """sha256 of the resolved settings and of every input file the case names (profiles, line, ...)."""
    from railwear.io.case import FILE_KEYS

    hashes = {"settings": hashlib.sha256(json.dumps(case.settings, sort_keys=True).encode()).hexdigest()}
    for section, key in FILE_KEYS:
        value = case.settings[section].get(key)
        if value and Path(value).is_file():
            hashes[f"{section}.{key} ({Path(value).name})"] = hashlib.sha256(Path(value).read_bytes()).hexdigest()
    return hashes


def write_metadata(folder, command: str, wall_time: float, case=None, extra: dict | None = None) -> Path:
    """Write ``folder/metadata.json``; returns its path."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    data = {
        "command": command,
        "arguments": sys.argv[1:],
        "railwear": __version__,
        "python": platform.python_version(),
        "dependencies": {name: _version(name) for name in DEPENDENCIES},
        "host": socket.gethostname(),
        "platform": platform.platform(),
        "finished_utc": datetime.now(timezone.utc).isoformat(timespec="seconds"),
        "wall_time_s": round(wall_time, 2),
    }
    if case is not None:
        data["case"] = {"name": case.settings["case"]["name"], "source": case.settings["case"]["source"],
                        "file": None if case.path is None else str(case.path)}
        data["seeds"] = {"irregularity.seed": case.settings["irregularity"]["seed"]}
        data["input_hashes"] = input_hashes(case)
    if extra:
        data.update(extra)
    path = folder / "metadata.json"
    path.write_text(json.dumps(data, indent=2), encoding="utf-8")
    return path


class Stopwatch:
    """Wall time since creation [s]."""

    def __init__(self):
        self.start = time.perf_counter()

    @property
    def elapsed(self) -> float:
        return time.perf_counter() - self.start
