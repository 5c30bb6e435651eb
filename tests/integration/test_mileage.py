"""The wear loop: symmetry, where the wear goes, mass conservation per stage, resume, CLI, errors."""

from __future__ import annotations

import json
import time

import numpy as np
import pytest

from railwear import data
from railwear.cli import main
from railwear.errors import ConfigError
from railwear.mileage.limits import WearLimits
from railwear.mileage.prediction import STAGE_GROWTH_MAX, MileagePrediction
from railwear.track.line import Line, Section, curve_line, straight_line

V70 = 70 / 3.6


def test_symmetric_vehicle_on_a_straight_wears_left_and_right_alike():
    """Gauge variation only (right rail = -left rail): a mirror-symmetric excitation that makes real wear;
    a symmetric vehicle then wears its left and right wheels identically, up to round-off."""
    from railwear.track.irregularity import IrregularitySpec, synthesize

    irregularity = synthesize(IrregularitySpec(alignment="none", gauge="ore_b176", gauge_level="high", seed=2), 700.0)
    assert np.allclose(irregularity.y_right, -irregularity.y_left)
    result = MileagePrediction(line=straight_line(500.0, V70), irregularity=irregularity, max_stages=1,
                               workers=1).run()
    wear = result.wear_per_bin(0)
    assert wear.sum() > 1e-9  # real wear, not round-off (kg per pass)
    for w in range(4):
        assert np.allclose(wear[2 * w], wear[2 * w + 1], rtol=1e-6, atol=1e-9 * wear.max())


def test_removed_material_equals_computed_wear_in_every_stage():
    result = MileagePrediction(line=curve_line(450.0, 0.09, V70, curve_length=200, transition_length=40,
                                               lead_in=30), max_stages=2, workers=1).run()
    assert len(result.mass_errors) == 2
    assert max(result.mass_errors) < 1e-3  # the 0.1 %


@pytest.fixture(scope="module")
def default_line_stage():
    """One stage of the packaged 30 km line with its irregularities (about 10 s on two cores)."""
    from railwear.io.case import Case

    case = Case.load("default")
    line = case.line()
    prediction = MileagePrediction(vehicle=case.vehicle(), pair=case.pair(), line=line,
                                   irregularity=case.irregularity(line.length + 200.0), max_stages=1, workers=2)
    return prediction, prediction.run()


def test_default_line_leading_outer_wheels_of_sharp_curves_wear_most_on_the_flange(default_line_stage):
    """With 4 kN/mm guidance the S1002 wheels rarely touch with the flange face itself in these curves; the
    bogies' leading outer wheels wear the flange and its root (y < -20 mm). Measured: in every curve up to
    900 m the outer wheels of the two leading wheelsets wear most there (within 1 % of each other in some
    curves with the spatial model, whose car body's roll loads both bogies alike), the trailing
    wheelsets not at all."""
    prediction, result = default_line_stage
    flange_bins = result.bins.centres < -0.020
    wear = result.wear_per_pass[0]  # [section, wheel, bin]
    spans = list(prediction.line.spans())
    sharp = [i for i, sp in enumerate(spans) if sp.section.kind == "curve" and abs(sp.section.radius) <= 900]
    assert sharp
    for i in sharp:
        flange = wear[i][:, flange_bins].sum(axis=1)
        # outer rail: left in a right-hand curve, right in a left-hand one
        outer = 1 if spans[i].section.radius > 0 else 0
        leading = sorted(np.argsort(flange)[-2:].tolist())
        assert leading == [outer, outer + 4], (spans[i].section.label, flange)  # each bogie's leading outer wheel
        assert flange[2:4].sum() + flange[6:8].sum() < 0.05 * flange.sum()  # trailing wheelsets: hardly any


def test_default_line_straights_wear_the_tread(default_line_stage):
    prediction, result = default_line_stage
    split = prediction.pair.flange_split_right
    wear = result.wear_per_pass[0]
    straight = [i for i, sp in enumerate(prediction.line.spans()) if sp.section.kind == "straight"]
    on_straights = wear[straight].sum(axis=(0, 1))
    tread = on_straights[result.bins.centres > split + 5e-3].sum()
    # a hollow forms on the tread: at least 90 % of the straights' wear is on the tread, centred near
    # the rolling circle (within +-20 mm)
    assert tread > 0.9 * on_straights.sum()
    centre = np.sum(result.bins.centres * on_straights) / on_straights.sum()
    assert abs(centre) < 0.020


#: Coarse contact tables (0.5 mm, 15 mrad) for the tests of the loop's bookkeeping (resume, stage control):
#: what they check holds bit for bit at any table resolution, and the tables cost a tenth of the default's.
COARSE_TABLES = {"table_y_step": 5e-4, "table_psi_step": 0.015}


def test_interrupted_run_resumes_without_repeating_stages(tmp_path):
    line = straight_line(300.0, V70)
    first = MileagePrediction(line=line, max_stages=1, workers=1, folder=tmp_path, **COARSE_TABLES).run()
    assert (tmp_path / "checkpoint.json").is_file()
    second = MileagePrediction(line=line, max_stages=2, workers=1, folder=tmp_path, **COARSE_TABLES).run()
    assert len(second.stage_distance) == 3
    # the resumed run is the uninterrupted one: the second pass checks the first stage (and may take it
    # again with fewer passes, `RATE_CHANGE_MAX`) as it does in a run that was never stopped
    whole = MileagePrediction(line=line, max_stages=2, workers=1, folder=tmp_path / "whole", **COARSE_TABLES).run()
    np.testing.assert_allclose(second.stage_distance, whole.stage_distance, rtol=1e-12)
    np.testing.assert_allclose(second.profiles[2][0].z, whole.profiles[2][0].z, rtol=0, atol=1e-15)
    assert len(first.stage_distance) == 2
    with pytest.raises(ConfigError, match="checkpoint of other inputs"):
        MileagePrediction(line=line, max_stages=2, workers=1, folder=tmp_path, wear_step=0.2e-3,
                          **COARSE_TABLES).run()


def test_resuming_a_finished_run_does_not_run_past_its_limit(tmp_path):
    """A run that ended on a limit, started again in its folder (e.g. with more stages allowed), returns the
    same mileage without another stage."""
    line = straight_line(300.0, V70)
    limits = WearLimits(hollow_depth_max=0.2e-3)
    first = MileagePrediction(line=line, max_stages=3, workers=1, folder=tmp_path, wear_step=1e-3, limits=limits,
                              **COARSE_TABLES).run()
    assert first.limit_reached == "hollow depth"
    again = MileagePrediction(line=line, max_stages=6, workers=1, folder=tmp_path, wear_step=1e-3, limits=limits,
                              **COARSE_TABLES).run()
    assert len(again.stage_distance) == len(first.stage_distance)
    assert again.mileage == pytest.approx(first.mileage) and again.limit_reached == first.limit_reached


def test_a_run_to_a_distance_is_carried_on_in_its_folder_to_a_further_distance(tmp_path):
    """``distance_max`` only cuts the last stage, so a run to a distance resumes from its checkpoint with a
    larger one (or to the limit) without repeating its stages; a smaller one than the folder holds is an
    error, and a checkpoint whose fingerprint held the distance (before 2026-12-25) still resumes."""
    line = straight_line(300.0, V70)
    kwargs = {"line": line, "max_stages": 6, "workers": 1, "folder": tmp_path, **COARSE_TABLES}
    near = MileagePrediction(distance_max=20e3, **kwargs).run()
    assert near.success and near.stage_distance[-1] == pytest.approx(20e3, rel=1e-12)
    state = json.loads((tmp_path / "checkpoint.json").read_text())
    far = MileagePrediction(distance_max=60e3, **kwargs).run()
    assert far.stage_distance[-1] == pytest.approx(60e3, rel=1e-12)
    n = len(near.stage_distance)
    # the stages up to 20 km are the first run's, read back, not run again (their profiles to round-off
    # of the checkpoint's float64, i.e. exactly)
    np.testing.assert_array_equal(far.stage_distance[:n], near.stage_distance)
    np.testing.assert_array_equal(far.profiles[n - 1][1].z, near.profiles[-1][1].z)
    assert len(far.stage_distance) > n
    with pytest.raises(ConfigError, match=r"distance_max=10 km: .* already holds stages to 60 km"):
        MileagePrediction(distance_max=10e3, **kwargs).run()
    # a checkpoint of the old fingerprint (with the distance it was run to) resumes, to the same distance
    # or carried on to a further one
    for distance in (20e3, 60e3):
        folder = tmp_path / f"legacy {distance:.0f}"
        legacy = MileagePrediction(distance_max=distance, **{**kwargs, "folder": folder})
        folder.mkdir()
        for path in tmp_path.glob("checkpoint_stage_*.npz"):
            if int(path.stem[-3:]) <= state["stages"]:
                (folder / path.name).write_bytes(path.read_bytes())
        state["fingerprint"] = legacy._fingerprint(*legacy._inputs(), legacy=True, distance=20e3)
        assert state["fingerprint"] != legacy._fingerprint(*legacy._inputs())
        (folder / "checkpoint.json").write_text(json.dumps(state))
        again = legacy.run()
        np.testing.assert_array_equal(again.stage_distance[:n], near.stage_distance)
        assert again.stage_distance[-1] == pytest.approx(distance, rel=1e-12)


def test_the_run_carried_on_from_a_distance_grows_from_the_stage_as_planned_not_as_cut(tmp_path):
    """A stage cut to end on ``distance_max`` is short; the run carried on from it grows from the passes
    the stage would have had, so the carried-on run's stages are as long as an uninterrupted run's. Until
    2026-12-25 they grew from the cut stage, by at most ``STAGE_GROWTH_MAX`` each: after a cut to 10 km the
    default case ran 0.5, 1, 2, 4, 8 and 16 passes before its stages were whole again."""
    kwargs = {"line": curve_line(450.0, 0.09, V70, curve_length=200, transition_length=40, lead_in=30),
              "workers": 1, **COARSE_TABLES}
    whole = MileagePrediction(max_stages=2, **kwargs).run()
    assert whole.passes[1] == pytest.approx(STAGE_GROWTH_MAX * whole.passes[0])  # the growth bound binds
    cut = whole.stage_distance[1] + 10e3  # 10 km into the second stage, about 30 of its 1 200 passes
    MileagePrediction(max_stages=3, distance_max=cut, folder=tmp_path, **kwargs).run()
    carried = MileagePrediction(max_stages=3, folder=tmp_path, **kwargs).run()
    assert carried.stage_distance[2] == pytest.approx(cut, rel=1e-12)
    assert carried.passes[1] < 0.1 * whole.passes[1]
    state = json.loads((tmp_path / "checkpoint.json").read_text())
    planned = state.get("passes_before_cut", state["passes"])
    assert planned[1] == whole.passes[1]  # the cut stage as the uninterrupted run has it
    # the stage after the cut is bounded by the planned stage, not by the cut one (58.8 passes before)
    assert STAGE_GROWTH_MAX * carried.passes[1] < carried.passes[2] <= STAGE_GROWTH_MAX * whole.passes[1]


def test_bad_inputs_give_clear_errors():
    with pytest.raises(ConfigError, match="length"):
        Line("x", "test", [Section("straight", 0.0, speed=V70)])
    with pytest.raises(ConfigError, match="radius"):
        Section("curve", 100.0, 90.0, 0.05, speed=V70)
    with pytest.raises(ConfigError, match="already violates"):
        MileagePrediction(line=straight_line(100.0, V70), limits=WearLimits(flange_thickness_min=0.040)).run()
    with pytest.raises(ConfigError, match="wear_step"):
        MileagePrediction(line=straight_line(100.0, V70), wear_step=0.1).run()


def _short_case(tmp_path, max_stages: int, radial_wear_mm: float):
    """The default case on a 300 m straight, wear step 1 mm, with ``max_stages`` and the radial-wear limit
    ``radial_wear_mm`` [mm]: a case file in ``tmp_path``."""
    case = tmp_path / "short.toml"
    default = data.path("cases/default.toml").read_text()
    case.write_text(default.replace('file = "../lines/default_line.csv"',
                                    'sections = [{kind = "straight", length_m = 300.0, speed_kmh = 70.0}]')
                    .replace("max_stages = 80", f"max_stages = {max_stages}")
                    .replace("wear_step_mm = 0.5", "wear_step_mm = 1.0")
                    .replace("radial_tread_wear_mm = 5.0", f"radial_tread_wear_mm = {radial_wear_mm}"))
    return case


def test_mileage_cli_distance_stops_there_and_a_larger_one_carries_on(tmp_path, capsys):
    """``railwear mileage --distance KM`` ends on that distance (a success: exit 0); run again in its folder
    with a larger distance it goes on from the first run's stages; a distance of 0 is refused by name."""
    case = _short_case(tmp_path, max_stages=6, radial_wear_mm=5.0)
    args = ["mileage", str(case), "--out", str(tmp_path / "m"), "--json", "--workers", "1"]
    assert main(args + ["--distance", "20"]) == 0
    near = json.loads(capsys.readouterr().out)
    assert near["stage_distance_km"][-1] == pytest.approx(20.0, rel=1e-12) and near["mileage_km"] is None
    assert main(args + ["--distance", "50"]) == 0
    far = json.loads(capsys.readouterr().out)
    assert far["stage_distance_km"][-1] == pytest.approx(50.0, rel=1e-12)
    assert far["stage_distance_km"][:len(near["stage_distance_km"])] == near["stage_distance_km"]
    assert main(args + ["--distance", "0"]) != 0
    assert "--distance" in capsys.readouterr().err


def test_mileage_cli_json(tmp_path, capsys, check_csv_style):
    """One stage of a 300 m straight, 1 mm deep, with a 0.1 mm radial-wear limit: the limit is reached inside
    the stage, and the JSON gives the mileage, the limit, and every wheel's measures there, interpolated
    linearly between the stage's start (new wheels) and its end. (On this straight the hollow forms about
    9 mm flange-side of the measuring circle: a 0.5 mm stage leaves 0.03-0.07 mm of radial wear there.)"""
    case = _short_case(tmp_path, max_stages=1, radial_wear_mm=0.1)
    code = main(["mileage", str(case), "--out", str(tmp_path / "m"), "--json", "--workers", "1"])
    out = json.loads(capsys.readouterr().out)
    assert code == 0  # a limit reached: success
    assert {"mileage_km", "limit_reached", "stages", "measures_at_limit", "measures_per_stage", "limits"} <= set(out)
    assert out["stages"] == 1 and out["limit_reached"] == "radial wear at the measuring circle"
    assert out["limits"]["radial wear at the measuring circle"]["bound_mm"] == 0.1
    # one stage of straight track wears the treads smoothly: no notch stands out (issue 14's 0.5 mm)
    assert len(out["groove_index_mm"]) == 8 and all(0.0 <= g < 0.5 for g in out["groove_index_mm"])
    # at the limit: linear between stage 0 and stage 1 at the mileage, for every wheel and measure; the
    # limiting wheel stands at the 0.1 mm bound. 2e-4 mm: the summary's stage values and the result are
    # rounded to 1e-4 mm, the mileage to 0.1 km of a stage of d1 km (a fraction 0.05 / d1 of its change)
    stages = out["measures_per_stage"]
    d1 = out["stage_distance_km"][1]
    t = out["mileage_km"] / d1
    assert 0 < t < 1
    at = out["measures_at_limit"]
    assert at[out["wheel_reaching_limit"]]["radial_wear_mm"] == pytest.approx(0.1, abs=1e-4)
    for k, wheel in enumerate(at):
        assert set(at[wheel]) == {"radial_wear_mm", "largest_radial_wear_mm", "hollow_depth_mm", "sd_mm", "sh_mm",
                                  "qr_mm"}
        for short, value in at[wheel].items():
            change = stages[short][1][k] - stages[short][0][k]
            assert value == pytest.approx(stages[short][0][k] + t * change, abs=2e-4 + 0.05 / d1 * abs(change))
    for name in ("profiles_stage_000.csv", "profiles_stage_001.csv", "wear_per_bin_stage_000.csv",
                 "mileage_vs_wear.csv", "wheel_measures.csv", "fig3_wear_new_and_worn.png",
                 "fig7_mileage_vs_wear.png", "limit_margins.png", "case.toml", "report.html"):
        assert (tmp_path / "m" / name).is_file(), name
    header = (tmp_path / "m" / "wear_per_bin_stage_000.csv").read_text().splitlines()[1]
    assert header.startswith("bin centre [mm],wheelset 1 right wear mass per bin [mg]")
    tables = check_csv_style(tmp_path / "m")
    assert set(tables) == {"profiles_stage_000.csv", "profiles_stage_001.csv", "wear_per_bin_stage_000.csv",
                           "mileage_vs_wear.csv", "wheel_measures.csv", "running_safety_per_stage.csv"}
    # the CSV holds what the JSON holds: every wheel at stages 0 and 1 and at the limit
    measures = tables["wheel_measures.csv"]
    assert len(measures.column("wheel [-]").values) == 3 * 8
    limit_rows = [r for r in measures.rows() if r[0] is None]
    sd = measures.headers.index("flange thickness Sd [mm]")
    assert [r[3] for r in limit_rows] == list(at)
    assert [r[sd] for r in limit_rows] == pytest.approx([at[w]["sd_mm"] for w in at], abs=1e-4)
    assert json.loads((tmp_path / "m" / "summary.json").read_text())["kind"] == "mileage"
    report = (tmp_path / "m" / "report.html").read_text(encoding="utf-8")
    assert f"ended by the radial wear at the measuring circle limit (maximum 0.1 mm) on {out['wheel_reaching_limit']}" \
        in report


def test_wear_rate_change_weighs_each_wheel_by_its_wear():
    from railwear.mileage.prediction import wear_rate_change

    before = np.zeros((3, 8, 5))
    before[:, 0, :] = 1.0            # wheel 0: 15 units per pass
    before[0, 1, 0] = 1e-3           # wheel 1: almost nothing
    assert wear_rate_change(before, 2.0 * before) == pytest.approx(2.0)   # uniform: the factor itself
    assert wear_rate_change(2.0 * before, before) == pytest.approx(2.0)   # a fall counts as a rise
    after = before.copy()
    after[0, 1, 0] = 1e-1            # x100 on a wheel with a thousandth of the wear: hardly a change
    assert wear_rate_change(before, after) == pytest.approx((15.0 + 0.1) / (15.0 + 1e-3))
    after = before.copy()
    after[:, 0, :] = 0.5             # the wheel that wears halves, another takes over as much: both count
    after[0, 2, 0] = 7.5
    assert wear_rate_change(before, after) == pytest.approx((15.0 + 1e-3 + 7.5) / (7.5 + 1e-3))
    assert wear_rate_change(np.zeros((1, 8, 2)), np.zeros((1, 8, 2))) == 1.0


def test_wheel_rate_change_is_the_largest_factor_over_the_wheels_that_wear():
    from railwear.mileage.prediction import RATE_RELEVANT_SHARE, wheel_rate_change

    before = np.zeros((3, 8, 5))
    before[:, 0, :] = 1.0            # wheel 0: 15 units per pass
    before[0, 1, 0] = 1e-3           # wheel 1: almost nothing
    after = before.copy()
    after[:, 0, :] = 1.2             # +20 %
    after[0, 1, 0] = 1e-1            # x100, but below the relevant share of the most worn wheel
    assert wheel_rate_change(before, after) == pytest.approx(1.2)
    assert wheel_rate_change(after, before) == pytest.approx(1.2)
    after[0, 1, 0] = RATE_RELEVANT_SHARE * 18.0 * 1.01  # now relevant: its factor decides
    assert wheel_rate_change(before, after) == pytest.approx(after[0, 1, 0] / 1e-3)
    assert wheel_rate_change(np.zeros((1, 8, 2)), np.zeros((1, 8, 2))) == 1.0


def test_a_stage_whose_wear_rate_jumps_is_taken_again_with_half_its_passes(monkeypatch):
    """Step rejection of the wear loop: a stage after which the wear rates change by more than
    RATE_CHANGE_MAX is taken again from its start with half the passes, down to 1 / 2**MAX_HALVINGS of a
    stage; with the control off (rate_change_max=None) the stages are those of the wear step alone."""
    import railwear.mileage.prediction as mp

    line = straight_line(200.0, V70)
    plain = MileagePrediction(line=line, max_stages=1, workers=1, chunks=1, wear_step=0.5e-3,
                              rate_change_max=None, first_stage_fraction=1.0, **COARSE_TABLES).run()
    assert plain.rejected_stages == 0
    # every pass reports 2.5 times the wear rate of the pass before (above RATE_CHANGE_MAX = 2): the first
    # stage is rejected until its depth is down to wear_step / 2**MAX_HALVINGS, then accepted
    calls = {"n": 0}
    real = mp._run_chunk

    def doubling(task):
        out = real(task)
        out["wear"] = out["wear"] * 2.5 ** calls["n"]
        calls["n"] += 1
        time.sleep(0.3)  # every pass lasts at least this long: the stages' times must hold every pass
        return out

    monkeypatch.setattr(mp, "_run_chunk", doubling)
    controlled = MileagePrediction(line=line, max_stages=2, workers=1, chunks=1, wear_step=0.5e-3,
                                   first_stage_fraction=1.0, **COARSE_TABLES).run()
    assert controlled.rejected_stages == mp.MAX_HALVINGS
    # the discarded passes are charged to the stages taken again, so every pass run is in the times
    assert sum(t["dynamics"] for t in controlled.timing) >= 0.3 * calls["n"]
    first = controlled.stage_distance[1] - controlled.stage_distance[0]
    assert first == pytest.approx((plain.stage_distance[1] - plain.stage_distance[0]) / 2 ** mp.MAX_HALVINGS,
                                  rel=1e-9)
    with pytest.raises(ConfigError, match="rate_change_max=1.0 is not allowed"):
        MileagePrediction(line=line, rate_change_max=1.0).run()


def test_the_first_stage_is_a_share_of_the_wear_step_and_the_next_grow_at_most_twofold():
    """The first stage removes first_stage_fraction of the wear step (its passes scale exactly, since it runs
    at the start profiles' wear rate either way); the next stage has at most STAGE_GROWTH_MAX times its
    passes, so a loop started small does not leap back to whole steps; bad fractions are refused."""
    import railwear.mileage.prediction as mp

    line = straight_line(200.0, V70)
    whole = MileagePrediction(line=line, max_stages=1, workers=1, chunks=1, wear_step=0.5e-3,
                              first_stage_fraction=1.0, **COARSE_TABLES).run()
    small = MileagePrediction(line=line, max_stages=2, workers=1, chunks=1, wear_step=0.5e-3,
                              **COARSE_TABLES).run()
    assert mp.FIRST_STAGE_FRACTION == 0.25
    assert small.stage_distance[1] == pytest.approx(0.25 * whole.stage_distance[1], rel=1e-9)
    second = small.stage_distance[2] - small.stage_distance[1]
    assert second <= mp.STAGE_GROWTH_MAX * small.stage_distance[1] * (1 + 1e-9)
    for bad in (0.0, 1.5, True):
        with pytest.raises(ConfigError, match="first_stage_fraction"):
            MileagePrediction(line=line, first_stage_fraction=bad).run()


def test_each_stage_reports_the_running_safety_of_its_pass_as_a_simulation_does():
    """The wear loop's passes give the EN 14363-style maxima per stage (railwear.dynamics.safety). On ideal
    track in a steady 500 m curve they are quasi-static, so the pass's samples every 0.02 s
    (SAFETY_RECORD_INTERVAL) give what a simulation of the same line with samples every 0.01 s gives, both
    low-passed at 20 Hz: within 2 % (0.2 % measured with samples every 0.05 s; the 2 m windows see 5 or 10
    samples)."""
    from railwear.dynamics.simulation import Simulation
    from railwear.track.line import curve_line

    line = curve_line(500.0, 0.05, V70, curve_length=300.0, transition_length=60.0, lead_in=100.0, lead_out=60.0)
    result = MileagePrediction(line=line, max_stages=1, workers=1, rate_change_max=None).run()
    stage = result.safety_per_stage[0]["per section class"]["curves 400 <= R < 600 m"]
    table = result.safety_per_stage[0]
    simulated = Simulation(line=line, start=0.0, end=line.length).run()
    zone = simulated.safety["zones"]["curves 400 <= R < 600 m"]
    assert stage["max_Y_over_Q"] == pytest.approx(max(-zone["Y/Q 2m [-]"]["smallest"], zone["Y/Q 2m [-]"]["largest"]),
                                                  rel=0.02)
    shift = zone["track shift force 2m [N]"]
    assert stage["max_track_shift_force_kN"] == pytest.approx(max(-shift["smallest"], shift["largest"]) / 1e3, rel=0.02)
    assert table["max_Y_over_Q"] >= stage["max_Y_over_Q"] and table["limits"]["Y/Q 2m [-]"] == 0.8
    summary = result.summary()
    assert summary["running_safety_per_stage"][0]["max_wheel_unloading"] == pytest.approx(
        zone["wheel unloading [-]"]["largest"], rel=0.02)
    assert "running_safety_per_stage" in [t.name for t in result.tables()]


def test_a_checkpoint_of_the_spatial_model_names_its_vertical_irregularities(tmp_path):
    """The spatial model runs on the rails' heights: a checkpoint made on one vertical irregularity is not
    resumed on another (the lateral model's fingerprint does not read them)."""
    from railwear.track.irregularity import IrregularitySpec, synthesize
    from railwear.vehicle.model import manchester_benchmark_vehicle1

    line = straight_line(300.0, V70)
    spatial = manchester_benchmark_vehicle1(model="spatial")
    low = synthesize(IrregularitySpec(seed=3), 900.0)
    high = synthesize(IrregularitySpec(seed=3, vertical_level="high"), 900.0)
    np.testing.assert_array_equal(low.y_right, high.y_right)  # the same lateral rails
    MileagePrediction(vehicle=spatial, line=line, irregularity=low, max_stages=1, workers=1, folder=tmp_path,
                      **COARSE_TABLES).run()
    with pytest.raises(ConfigError, match="checkpoint of other inputs"):
        MileagePrediction(vehicle=spatial, line=line, irregularity=high, max_stages=1, workers=1, folder=tmp_path,
                          **COARSE_TABLES).run()
    fingerprints = []
    for track in (low, high):
        lateral = MileagePrediction(line=line, irregularity=track, max_stages=1, workers=1, **COARSE_TABLES)
        fingerprints.append(lateral._fingerprint(*lateral._inputs()))
    assert fingerprints[0] == fingerprints[1]


def test_a_flange_wear_step_bounds_the_stage_by_the_flanges_removal_depth():
    """With ``flange_wear_step`` a stage has the passes that take that depth off the flange bins (beyond
    each new wheel's flange root) or the wear step off any bin, whichever are fewer; without it, the same
    pass on an R450 curve would take more than twice that off the leading outer wheel's flange, so the
    bound acts. The depths per pass are the loop's own (`railwear.wear.removal.remove` of one pass's wear
    on the stage's profiles), so the passes agree to round-off."""
    from railwear.contact.geometry import flange_split
    from railwear.io.case import Case
    from railwear.wear.removal import remove

    line = curve_line(450.0, 0.09, V70, curve_length=200, transition_length=40, lead_in=30)
    options = dict(line=line, max_stages=1, workers=1, chunks=1, wear_step=0.5e-3, first_stage_fraction=1.0,
                   **COARSE_TABLES)
    plain = MileagePrediction(**options).run()
    bounded = MileagePrediction(flange_wear_step=0.05e-3, **options).run()
    np.testing.assert_array_equal(plain.wear_per_pass[0], bounded.wear_per_pass[0])  # the same first pass
    per_wheel = plain.wear_per_pass[0].sum(axis=0)
    flange, anywhere = 0.0, 0.0  # largest removal depth of one pass [m]
    for k, new in enumerate(plain.profiles[0]):
        depth = remove(new, plain.bins, per_wheel[k], 0.46).depth_per_bin
        flange = max(flange, depth[plain.bins.centres < flange_split(new)].max())
        anywhere = max(anywhere, depth.max())
    assert plain.passes[0] == pytest.approx(0.5e-3 / anywhere, rel=1e-12)
    assert flange * plain.passes[0] > 2 * 0.05e-3  # the whole step would overshoot the flange's
    assert bounded.passes[0] == pytest.approx(0.05e-3 / flange, rel=1e-12)
    for bad in (0.0, 0.6e-3):
        with pytest.raises(ConfigError, match="flange_wear_step"):
            MileagePrediction(line=line, flange_wear_step=bad).run()
    assert Case.load("default", ["wear.flange_wear_step_mm=0.05"]).mileage_prediction().flange_wear_step == 0.05e-3
    assert Case.load("default").mileage_prediction().flange_wear_step is None
