"""Every command's results folder: resolved case, metadata, summary, report; a re-run from the resolved
case gives the same summary."""

from __future__ import annotations

import json

from railwear import __version__
from railwear.cli import main


def _summary(folder):
    data = json.loads((folder / "summary.json").read_text())
    data.pop("wall_time_s", None)
    for check in data.get("nonlinear_checks", []):
        check.pop("wall_time_s", None)
    return data


def test_stability_folder_has_metadata_and_report_and_reruns_to_the_same_summary(tmp_path, capsys):
    first, second = tmp_path / "first", tmp_path / "second"
    assert main(["stability", "default", "--out", str(first), "--set", "stability.kick_check=false",
                 "--set", "stability.speed_step_kmh=20"]) == 0
    for name in ("case.toml", "summary.json", "metadata.json", "report.html", "stability.png", "stability.svg"):
        assert (first / name).is_file(), name
    meta = json.loads((first / "metadata.json").read_text())
    assert meta["railwear"] == __version__ and meta["command"] == "stability"
    assert meta["dependencies"]["numpy"] and meta["dependencies"]["numba"]
    assert meta["seeds"] == {"irregularity.seed": 1}
    assert any(key.startswith("line.file") for key in meta["input_hashes"])  # the line file's contents
    # the resolved case re-runs as it is, from anywhere, to the same result
    assert main(["stability", str(first / "case.toml"), "--out", str(second)]) == 0
    capsys.readouterr()
    assert _summary(second) == _summary(first)
    assert (first / "case.toml").read_text() == (second / "case.toml").read_text()


def test_report_command_rebuilds_the_report_and_refuses_a_folder_without_results(tmp_path, capsys):
    folder = tmp_path / "stab"
    assert main(["stability", "default", "--out", str(folder), "--set", "stability.kick_check=false",
                 "--set", "stability.speed_step_kmh=40"]) == 0
    (folder / "report.html").unlink()
    assert main(["report", str(folder)]) == 0
    assert (folder / "report.html").is_file()
    assert main(["report", str(tmp_path / "empty")]) == 2
    err = capsys.readouterr().err
    assert "does not exist" in err and "Traceback" not in err
