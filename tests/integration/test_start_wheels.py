"""A prediction that starts from a fleet's actual wheels (issue 12, item 4) and one that stops at a distance.

Cheap line: a 450 m curve with transitions (a few seconds per stage), so every stage wears the leading
outer wheel's flange root and the treads.
"""

from __future__ import annotations

import numpy as np
import pytest

from railwear.errors import ConfigError
from railwear.io.case import Case
from railwear.mileage.prediction import WHEEL_NAMES, MileagePrediction
from railwear.profiles import write_profile
from railwear.track.line import curve_line

V70 = 70 / 3.6
LINE = '[line]\nsections = [{kind = "straight", length_m = 500.0, speed_kmh = 70.0}]\n'


@pytest.fixture(scope="module")
def curve():
    return curve_line(450.0, 0.09, V70, curve_length=200, transition_length=40, lead_in=30)


@pytest.fixture(scope="module")
def worn(curve):
    """Two stages from new wheels: the wheels at the end are a worn fleet's state."""
    return MileagePrediction(line=curve, max_stages=2, workers=1, wear_step=1e-3, first_stage_fraction=1.0).run()


def test_a_prediction_starts_from_given_wheels_and_counts_from_the_new_ones(curve, worn):
    start = worn.profiles[-1]
    # whole first steps: a run from given wheels also starts with a part of a step (they may not be run in
    # on this line), which the run from new does not take again at its third stage
    again = MileagePrediction(line=curve, max_stages=1, workers=1, wear_step=1e-3, start_wheels=start,
                              first_stage_fraction=1.0).run()
    for k in range(8):  # stage 0 is the start state, its measures counted from the new profiles
        np.testing.assert_array_equal(again.profiles[0][k].z, start[k].z)
        assert again.measures[0][k] == worn.measures[-1][k]
    # the first stage from the worn state is the third stage of the run from new (same inputs, same bits)
    continued = MileagePrediction(line=curve, max_stages=3, workers=1, wear_step=1e-3, first_stage_fraction=1.0).run()
    np.testing.assert_allclose(again.profiles[1][0].z, continued.profiles[3][0].z, rtol=0, atol=1e-15)
    assert again.stage_distance[1] == pytest.approx(continued.stage_distance[3] - continued.stage_distance[2],
                                                    rel=1e-12)


def test_start_wheels_beyond_a_limit_are_refused_naming_the_wheel(curve, worn):
    from railwear.mileage.limits import WearLimits

    start = list(worn.profiles[-1])
    key = "radial wear at the measuring circle [m]"
    worst = max(range(8), key=lambda k: worn.measures[-1][k][key])
    limits = WearLimits(radial_tread_wear=0.5 * worn.measures[-1][worst][key])
    with pytest.raises(ConfigError, match=f"{WHEEL_NAMES[worst]} .* already passed its wear limits: radial wear at "
                                          "the measuring circle by"):
        MileagePrediction(line=curve, max_stages=1, workers=1, start_wheels=start, limits=limits).run()
    with pytest.raises(ConfigError, match="start_wheels must be 8 profiles"):
        MileagePrediction(line=curve, max_stages=1, workers=1, start_wheels=start[:3]).run()


def test_a_prediction_stops_on_the_distance_asked_for(curve):
    result = MileagePrediction(line=curve, max_stages=10, workers=1, wear_step=1e-3, distance_max=25e3).run()
    assert result.success and result.mileage is None
    assert result.stage_distance[-1] == pytest.approx(25e3, rel=1e-12)
    assert np.all(np.diff(result.stage_distance) > 0)
    assert "25 km asked for" in result.message


def test_case_names_start_wheels_by_wheel_with_their_diameters(tmp_path, worn):
    """[profiles] start_wheels and start_diameters_mm: a wheel given with its diameter is placed in the new
    wheel's frame (height at the measuring circle = radial wear), one without keeps its heights."""
    worn_file = tmp_path / "worn_1R.csv"
    write_profile(worn.profiles[-1][0], worn_file)
    case_file = tmp_path / "case.toml"
    case_file.write_text(LINE + '[profiles]\nstart_wheels = {wheelset1_right = "worn_1R.csv", wheelset2_left = '
                         '"worn_1R.csv"}\nstart_diameters_mm = {wheelset1_right = 916.0}\n')
    case = Case.load(case_file)
    wheels = case.start_wheels()
    assert len(wheels) == 8
    assert float(wheels[0].height(0.0)) == pytest.approx(2e-3, abs=1e-12)  # (920 - 916) / 2
    np.testing.assert_allclose(wheels[3].z, worn.profiles[-1][0].z, rtol=0, atol=1e-9)  # as written (CSV: 1e-6 mm)
    assert wheels[1] is case.pair().wheel_left or wheels[1].name == case.pair().wheel_left.name  # new
    assert "profiles.start_wheels.wheelset1_right" in case.input_files()
    prediction = case.mileage_prediction()
    assert prediction.start_wheels is not None and len(prediction.start_wheels) == 8
    other = Case.load(case_file, ["profiles.wheel_diameter_mm=921"])
    assert other.evaluation_key() != case.evaluation_key()


def test_bad_start_wheel_keys_get_clear_errors(tmp_path):
    case_file = tmp_path / "case.toml"
    case_file.write_text(LINE + '[profiles]\nstart_wheels = {wheelset1_rigth = "S1002"}\n')
    with pytest.raises(ConfigError, match=r"'wheelset1_rigth' is not a wheel; did you mean 'wheelset1_right'\?"):
        Case.load(case_file)
    case_file.write_text(LINE + '[profiles]\nstart_wheels = {wheelset1_right = "S1002"}\nstart_diameters_mm = '
                         '{wheelset1_right = 925.0}\n')
    with pytest.raises(ConfigError, match="925 mm is larger than the new wheel_diameter_mm = 920 mm"):
        Case.load(case_file)


def test_a_measured_miniprof_wheel_starts_a_prediction(tmp_path, curve):
    """A worn wheel measured with a MiniProf (CONTACT's test bank, tests/data/miniprof) as the start of
    wheelset 1 right, with its measured diameter: the prediction runs from it, its stage-0 radial wear at
    the measuring circle is the diameter's (0.01 mm: the file's own datum is its measuring circle) and
    its flange thickness is the measured shape's."""
    from pathlib import Path

    from railwear.profiles.measures import flange_thickness

    measured = Path(__file__).resolve().parents[1] / "data" / "miniprof" / "Car7358_0001r.whl"
    case_file = tmp_path / "case.toml"
    case_file.write_text(LINE + f'[profiles]\nstart_wheels = {{wheelset1_right = "{measured}"}}\n'
                                'start_diameters_mm = {wheelset1_right = 915.0}\n')
    from railwear.errors import RailwearWarning

    with pytest.warns(RailwearWarning, match="the header states Sd = 32.58 mm"):  # the template header
        case = Case.load(case_file)
        start = case.start_wheels()
    assert start[0].metadata  # the reader's header metadata travels with the placed profile
    result = MileagePrediction(line=curve, max_stages=1, workers=1, wear_step=1e-3, start_wheels=start).run()
    first = result.measures[0][0]
    assert first["radial wear at the measuring circle [m]"] == pytest.approx(2.5e-3, abs=1e-5)
    assert first["flange thickness Sd [m]"] == pytest.approx(flange_thickness(start[0]), abs=1e-9)
    assert 0.031 < first["flange thickness Sd [m]"] < 0.0325  # 32.07 mm measured, worn below S1002's 32.5
    assert result.stage_distance[-1] > 0 and result.wear_per_bin(0)[0].sum() > 0
