"""The optimisation study on a small case: executors agree bit for bit, resume and cache, results folder,
CLI, bad input. The default case's study (minutes) is a slow validation."""

from __future__ import annotations

import json

import numpy as np
import pytest

from railwear.cli import main
from railwear.errors import ConfigError
from railwear.io.case import Case
from railwear.optimize.study import StiffnessOptimization
from railwear.parallel import DaskExecutor, LocalExecutor, SerialExecutor

#: A 0.6 km line with one 500 m curve, a 0.3 mm hollow-depth limit reached within the first 2 mm stage (the
#: radial wear at the measuring circle stays below 0.1 mm in it) and a coarse stability scan: one
#: evaluation takes about 2 s, and it still runs every part of the real one but the stage control, which
#: would check and retake its one stage (tested in tests/integration/test_mileage.py).
SMALL_CASE = """
[case]
name = "small"
source = "railwear tests"

[wear]
rate_change_max = 0.0

[line]
name = "small line"
sections = [
  {kind = "straight", length_m = 150.0, speed_kmh = 70.0, name = "S1"},
  {kind = "transition", length_m = 40.0, speed_kmh = 70.0, name = "T1"},
  {kind = "curve", length_m = 200.0, radius_m = 500.0, cant_mm = 80.0, speed_kmh = 70.0, name = "R500"},
  {kind = "transition", length_m = 40.0, speed_kmh = 70.0, name = "T2"},
  {kind = "straight", length_m = 150.0, speed_kmh = 70.0, name = "S2"},
]

[limits]
hollow_depth_max_mm = 0.3

[stability]
speed_min_kmh = 40.0
speed_max_kmh = 280.0
speed_step_kmh = 40.0

[optimize]
wear_step_mm = 2.0
section_length_max_m = 100.0
max_iterations = 1
map_points = 2
"""


@pytest.fixture(scope="module")
def small_case(tmp_path_factory):
    path = tmp_path_factory.mktemp("case") / "small.toml"
    path.write_text(SMALL_CASE, encoding="utf-8")
    return path


def _run(case_path, executor, folder, **kw):
    with executor:
        return StiffnessOptimization(Case.load(case_path), executor=executor, folder=folder, **kw).run()


@pytest.fixture(scope="module")
def serial_result(small_case, tmp_path_factory):
    folder = tmp_path_factory.mktemp("serial")
    return _run(small_case, SerialExecutor(), folder), folder


def _fingerprint(result):
    return [(e["purpose"], tuple(e["values"].values()), e["mileage_km"], e["critical_speed_kmh"])
            for e in result.evaluations]


def test_small_study_runs_and_writes_its_folder(serial_result, check_csv_style):
    result, folder = serial_result
    summary = result.summary()
    assert summary["evaluations"] >= 5  # start, two differences, at least one pair of trial steps
    assert summary["map_evaluations"] == 4
    assert summary["optimum"]["mileage_km"] >= summary["start"]["mileage_km"]
    assert summary["gain"] == pytest.approx(summary["optimum"]["mileage_km"] / summary["start"]["mileage_km"],
                                            rel=1e-3)
    for name in ("history.csv", "map.csv", "summary.json", "fig8_optimization_map.png",
                 "fig8_optimization_map.svg", "fig7_mileage_vs_wear_start_optimum.png"):
        assert (folder / name).is_file(), name
    header = (folder / "history.csv").read_text().splitlines()[1]
    assert "mileage [km]" in header and "primary_longitudinal_stiffness_kN_per_mm [kN/mm]" in header
    tables = check_csv_style(folder)
    assert set(tables) == {"history.csv", "map.csv"}
    assert len(tables["history.csv"].column("mileage [km]").values) == len(result.evaluations)
    assert json.loads((folder / "summary.json").read_text())["kind"] == "optimization"
    # the corner (1, 1) of the map and every other evaluation carries its stability verdict
    assert all(isinstance(e["feasible"], bool) and e["critical_speed_kmh"] is None or e["critical_speed_kmh"] > 0
               for e in result.evaluations)


def test_local_processes_and_a_dask_cluster_give_the_same_study_bit_for_bit(small_case, serial_result, tmp_path):
    """The same inputs give the same evaluations whichever executor runs them and on how many workers (on
    a fresh clone the numba cache is cold and the workers compile the kernels themselves, so this also
    checks that in-process compilation rounds as the cache does)."""
    reference = _fingerprint(serial_result[0])
    local = _run(small_case, LocalExecutor(2), tmp_path / "local")
    assert _fingerprint(local) == reference
    assert all(e["workers"] == 1 for e in serial_result[0].evaluations)
    dask = _run(small_case, DaskExecutor(local_workers=2), tmp_path / "dask")
    assert _fingerprint(dask) == reference
    assert dask.computed == len({e["key"] for e in dask.evaluations})  # nothing from another cache


def test_a_lone_evaluation_runs_here_on_every_worker(small_case, tmp_path):
    """The start alone in its batch (no map) runs in this process with both workers for its chunks and
    tables, so that the pool does not idle while it runs."""
    case = Case.load(small_case).with_values({"optimize.max_evaluations": 1})
    with LocalExecutor(2) as executor:
        result = StiffnessOptimization(case, executor=executor, folder=tmp_path, map_points=0).run()
    assert [e["purpose"] for e in result.evaluations] == ["start"]
    assert result.evaluations[0]["workers"] == 2


def test_the_map_comes_first_and_the_path_starts_at_its_best_design(serial_result):
    """[optimize] start_from_map (default): the start and the map are one batch, and the method of
    gradients starts from the best feasible of them, so its optimum is at least the map's best."""
    result, _ = serial_result
    purposes = [e["purpose"] for e in result.evaluations]
    assert purposes[:6] == ["start"] + ["map"] * 4 + ["path start (best of the map)"]
    assert [e["iteration"] for e in result.evaluations[:5]] == [0] + [-1] * 4  # as in the seed's order
    first = [e for e in result.evaluations[:5] if e["feasible"]]
    best = max(first, key=lambda e: e["mileage_km"])
    assert result.evaluations[5]["values"] == best["values"]
    assert result.path[0] == list(best["values"].values())
    assert result.optimum["mileage_km"] >= best["mileage_km"]
    assert result.summary()["path_start"] == "the map's best design"


def test_without_start_from_map_the_path_starts_at_the_start_and_the_map_follows(small_case, tmp_path):
    case = Case.load(small_case).with_values({"optimize.start_from_map": False, "optimize.max_evaluations": 1})
    result = StiffnessOptimization(case, executor=SerialExecutor(), folder=tmp_path).run()
    assert [e["purpose"] for e in result.evaluations] == ["start"] + ["map"] * 4
    assert result.path[0] == [4.0, 4.0] and result.summary()["path_start"] == "the start design"


def test_a_stopped_study_resumes_without_repeating_finished_evaluations(small_case, tmp_path):
    case = Case.load(small_case)
    first = StiffnessOptimization(case.with_values({"optimize.max_evaluations": 3}), executor=SerialExecutor(),
                                  folder=tmp_path, map_points=0).run()
    assert first.computed == 3 and "3 evaluations reached" in first.reason
    again = StiffnessOptimization(case, executor=SerialExecutor(), folder=tmp_path, map_points=0).run()
    distinct = len({e["key"] for e in again.evaluations})
    assert again.computed == distinct - 3  # the start and both differences came from the checkpoint


def test_cli_optimize_json_has_the_documented_keys(small_case, tmp_path, capsys):
    code = main(["optimize", str(small_case), "--out", str(tmp_path / "out"), "--workers", "1", "--json",
                 "--map-points", "0"])
    assert code == 0
    summary = json.loads(capsys.readouterr().out)
    for point in ("start", "optimum"):
        assert set(summary[point]) >= {"s_x_kN_per_mm", "s_y_kN_per_mm", "mileage_km"}
    assert summary["gain"] > 0 and summary["evaluations"] >= 3
    assert (tmp_path / "out" / "case.toml").is_file()


@pytest.mark.parametrize("override, message", [
    ('optimize.variables=["vehicle.primary_longitudinal_stifness_kN_per_mm"]',
     "did you mean 'primary_longitudinal_stiffness_kN_per_mm'"),
    ("optimize.lower=[12.0, 1.0]", "lower bound 12 must be below the upper bound 10"),
    ("optimize.start=[0.5, 4.0]", "start 0.5 is outside the bounds 1..10"),
    ('optimize.variables=["profiles.wheel"]', "is not a number key"),
])
def test_bad_design_variables_give_one_clear_error(small_case, tmp_path, capsys, override, message):
    code = main(["optimize", str(small_case), "--out", str(tmp_path), "--set", override])
    assert code == 2
    err = capsys.readouterr().err
    assert message in " ".join(err.split())
    assert "Traceback" not in err


def test_unknown_variable_from_the_api_names_the_path():
    with pytest.raises(ConfigError, match="unknown key 'primary_lateral_stifness'"):
        StiffnessOptimization(Case.load("default").with_values(
            {"optimize.variables": ["vehicle.primary_lateral_stifness"]})).run()


def test_map_grid_points_are_the_bounds_for_two_points(serial_result):
    result, _ = serial_result
    assert result.grid == [[1.0, 10.0], [1.0, 10.0]]
    corners = {tuple(r["values"].values()) for r in result.grid_records}
    assert corners == {(1.0, 1.0), (1.0, 10.0), (10.0, 1.0), (10.0, 10.0)}
    assert np.all([r["mileage_km"] > 0 for r in result.grid_records])


def test_cli_mileage_equals_the_api_bit_for_bit(small_case, tmp_path, capsys):
    """The command (checkpoint folder, progress bar, 2 workers) and the API (no folder, 1 worker) build the
    prediction the same way and must agree exactly: common random numbers need bitwise reproducibility."""
    case = Case.load(small_case, ["wear.wear_step_mm=0.1", "limits.hollow_depth_max_mm=5.0",
                                  "wear.max_stages=3"])
    api = case.mileage_prediction(workers=1).run()
    code = main(["mileage", str(small_case), "--out", str(tmp_path), "--workers", "2", "--set",
                 "wear.wear_step_mm=0.1", "--set", "limits.hollow_depth_max_mm=5.0", "--set", "wear.max_stages=3"])
    assert code == 1  # no limit within 3 stages: reported, not an error
    capsys.readouterr()
    cli_distance = json.loads((tmp_path / "checkpoint.json").read_text())["distance"]
    assert cli_distance == api.stage_distance.tolist()


def test_one_design_variable_study_with_its_map(small_case, tmp_path):
    """A single design variable works the same way; Fig. 8 becomes a line of mileage over it."""
    case = Case.load(small_case).with_values({"optimize.variables": ["vehicle.primary_longitudinal_stiffness_kN_per_mm"],
                                              "optimize.lower": [1.0], "optimize.upper": [10.0],
                                              "optimize.start": [4.0]})
    result = StiffnessOptimization(case, executor=SerialExecutor(), folder=tmp_path).run()
    assert len(result.grid_records) == 2 and list(result.summary()["start"])[0] == "s_x_kN_per_mm"
    assert (tmp_path / "fig8_optimization_map.png").is_file()


def test_simulation_and_stability_run_kernels_from_the_cache_only():
    """After the first-run compilation (railwear.compilation), no kernel signature of a simulation or a
    kick test is compiled again: the warm-up covers every signature they use, so that workers load the
    kernels instead of compiling them (results do not depend on it: strict IEEE kernels)."""
    from railwear.compilation import compile_kernels
    from railwear.dynamics import _kernels as K
    from railwear.dynamics.simulation import Simulation
    from railwear.dynamics.stability import StabilityAnalysis
    from railwear.track.line import straight_line

    compile_kernels()
    before = {k: sum(k.stats.cache_misses.values()) for k in (K.integrate, K.rhs)}
    Simulation(line=straight_line(120.0, 70 / 3.6)).run()
    StabilityAnalysis(speeds=(50 / 3.6, 100 / 3.6), reference_speed=70 / 3.6).kick_test(50 / 3.6, distance=40.0)
    after = {k: sum(k.stats.cache_misses.values()) for k in (K.integrate, K.rhs)}
    assert after == before


def test_running_safety_constraints_decide_feasibility_and_are_reported(small_case, serial_result):
    """`[optimize] constraints`: a design whose largest (Y/Q)2m over its mileage run lies above the bound is
    infeasible, with the reason; below it, feasible. The summary reports every constraint (the critical
    speed always) at the start and the optimum."""
    from railwear.optimize.study import check_constraints, evaluate_design, evaluation_task

    loose = Case.load(small_case, ["optimize.constraints={max_Y_over_Q = 0.8, max_track_shift_force_kN = 46.0}"])
    record = evaluate_design(evaluation_task(loose, {}))
    value = record["running_safety"]["max_Y_over_Q"]
    assert 0 < value < 0.8 and record["feasible"], record["reason"]
    tight = Case.load(small_case, [f"optimize.constraints={{max_Y_over_Q = {value / 2}}}"])
    record = evaluate_design(evaluation_task(tight, {}))
    assert not record["feasible"] and "max_Y_over_Q" in record["reason"] and "above its bound" in record["reason"]
    start = serial_result[0].summary()["start"]
    assert start["constraints"][0]["quantity"] == "critical_speed_kmh" and start["constraints"][0]["holds"]
    assert start["max_Y_over_Q"] is not None
    with pytest.raises(ConfigError, match="did you mean 'max_Y_over_Q'"):
        check_constraints({"max_Y_over_q": 0.8})
    with pytest.raises(ConfigError, match="must be a number > 0"):
        check_constraints({"max_wheel_unloading": -0.1})


def test_irregularity_seeds_make_the_objective_the_geometric_mean_of_the_realisations(small_case, tmp_path):
    """`[optimize] irregularity_seeds`: every design runs on each realisation, each an evaluation of its own
    (the same as a study of that seed alone computes), and its mileage is their geometric mean, so that
    the method's ln(mileage) is the mean of theirs. The realisations differ, so a study that ignored the
    seeds would fail the first assertion."""
    from railwear.optimize.study import evaluate_design, evaluation_task

    case = Case.load(small_case, ["optimize.irregularity_seeds=[1, 2]", "optimize.max_evaluations=3"])
    result = StiffnessOptimization(case, executor=SerialExecutor(), folder=tmp_path / "study", map_points=0).run()
    own = [evaluate_design(evaluation_task(Case.load(small_case, [f"irregularity.seed={seed}"]), {}))
           for seed in (1, 2)]
    m1, m2 = own[0]["mileage_km"], own[1]["mileage_km"]
    assert abs(m1 - m2) > 1e-3 * m1  # two realisations, two mileages
    start = result.start
    assert [s["mileage_km"] for s in start["seeds"]] == [m1, m2]
    assert start["mileage_km"] == pytest.approx(np.sqrt(m1 * m2), rel=1e-12)
    lowest = min((m1, 1), (m2, 2))[1]
    assert start["shown_seed"] == lowest and start["limit_reached"] == own[lowest - 1]["limit_reached"]
    summary = result.summary()
    assert summary["irregularity_seeds"] == [1, 2]
    assert set(summary["start"]["mileage_per_seed_km"]) == {"1", "2"}
    header = [line for line in (tmp_path / "study" / "history.csv").read_text().splitlines()
              if not line.startswith("#")][0]
    assert "mileage on irregularity seed 2 [km]" in header
    # a study of seed 2 alone in the same cache finds its start computed
    alone = StiffnessOptimization(Case.load(small_case, ["irregularity.seed=2", "optimize.max_evaluations=1"]),
                                  executor=SerialExecutor(), cache=tmp_path / "study" / "evaluations",
                                  map_points=0).run()
    assert alone.start["cached"] and alone.start["mileage_km"] == m2


def test_a_design_infeasible_on_one_seed_is_infeasible():
    """`combine_seeds`: feasible only on every realisation, the reason naming the seed; the running-safety
    maxima the largest over the seeds; the limit that of the lowest mileage."""
    from railwear.optimize.study import combine_seeds

    def record(key, mileage, feasible, yq, limit):
        return {"key": key, "mileage_km": mileage, "feasible": feasible, "reason": "" if feasible else "qR",
                "running_safety": {"max_Y_over_Q": yq}, "limit_reached": limit, "critical_speed_kmh": 120.0,
                "stable": True, "wall_time_s": 1.0}

    both = combine_seeds([record("a", 400.0, True, 0.5, "radial wear"), record("b", 100.0, True, 0.7, "qR")],
                         [3, 4], {"x": 1.0})
    assert both["feasible"] and both["mileage_km"] == pytest.approx(200.0)
    assert both["running_safety"]["max_Y_over_Q"] == 0.7 and both["limit_reached"] == "qR"
    assert both["shown_seed"] == 4 and both["wall_time_s"] == 2.0
    one = combine_seeds([record("a", 400.0, True, 0.5, "radial wear"), record("b", None, False, 0.9, None)],
                        [3, 4], {"x": 1.0})
    assert not one["feasible"] and one["mileage_km"] is None and one["reason"] == "seed 4: qR"


@pytest.mark.parametrize("override, message", [
    ("optimize.irregularity_seeds=[1, 1]", "names a seed twice"),
    ("optimize.irregularity_seeds=[]", "must be a list of 1 to 20 integer seeds"),
    ('optimize.irregularity_seeds=["1"]', "must be a list of 1 to 20 integer seeds"),
    ('irregularity.alignment="none"', "every \\[irregularity\\] spectrum is none"),
])
def test_bad_irregularity_seeds_give_one_clear_error(small_case, override, message):
    overrides = [override] if override.startswith("optimize") else [
        override, 'irregularity.gauge="none"', 'irregularity.vertical="none"', 'irregularity.cross_level="none"',
        "optimize.irregularity_seeds=[1, 2]"]
    with pytest.raises(ConfigError, match=message):
        StiffnessOptimization(Case.load(small_case, overrides), executor=SerialExecutor(), map_points=0).run()
