"""Line topology: `railwear.track.line`."""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pytest

from railwear.errors import ConfigError
from railwear.track.line import (GRAVITY, RAIL_DISTANCE, Line, Section, balance_speed, curve_line,
                                 straight_line)

# A right-hand curve with transitions: straight 50 m, transition 120 m, curve 300 m, transition 120 m,
# straight 50 m.
R, D, V = 800.0, 0.120, 30.0
LEAD, TRANS, CURVE = 50.0, 120.0, 300.0


@pytest.fixture
def line():
    return curve_line(R, D, V, curve_length=CURVE, transition_length=TRANS, lead_in=LEAD)


def joints(line):
    return [span.start for span in line][1:]


def mixed_line():
    """Right curve, reverse transition, left curve: every kind, both directions, names."""
    return Line("mixed", "test", [
        Section("straight", 80.0, speed=25.0, name="S1"),
        Section("transition", 60.0, speed=25.0, name="T1"),
        Section("curve", 200.0, 650.0, 0.100, speed=25.0, name="C1"),
        Section("transition", 90.0, speed=22.5, name="T2"),
        Section("curve", 150.0, -400.0, 0.150, speed=22.5, name="C2"),
        Section("transition", 75.0, speed=22.5),
        Section("straight", 40.0, math.inf, speed=30.0),
    ])


# ---------------------------------------------------------------- geometry
def test_total_length_and_spans(line):
    assert line.length == LEAD + 2 * TRANS + CURVE + LEAD
    spans = list(line)
    assert [sp.section.kind for sp in spans] == ["straight", "transition", "curve", "transition", "straight"]
    assert [sp.start for sp in spans] == [0.0, 50.0, 170.0, 470.0, 590.0]
    assert [sp.end for sp in spans] == [50.0, 170.0, 470.0, 590.0, 640.0]
    assert mixed_line().length == 80 + 60 + 200 + 90 + 150 + 75 + 40


def test_transition_ramps_are_linear_and_curve_is_constant(line):
    s = np.linspace(LEAD, LEAD + TRANS, 25, endpoint=False)
    for values, end in ((line.curvature(s), 1 / R), (line.cant(s), D)):
        expected = end * (s - LEAD) / TRANS
        # linear interpolation in float64: a few ulp of the end value
        np.testing.assert_allclose(values, expected, rtol=0, atol=1e-15 * max(end, 1))
    s_curve = np.linspace(LEAD + TRANS, LEAD + TRANS + CURVE, 31, endpoint=False)
    assert np.all(line.curvature(s_curve) == 1 / R)  # exactly constant: start and end values are equal
    assert np.all(line.cant(s_curve) == D)
    s_exit = np.linspace(LEAD + TRANS + CURVE, line.length - LEAD, 25, endpoint=False)
    np.testing.assert_allclose(line.cant(s_exit), D * (1 - (s_exit - 470.0) / TRANS), rtol=0, atol=1e-15)
    s_straight = np.r_[np.linspace(0, LEAD, 5, endpoint=False), np.linspace(590, 640, 5)]
    assert np.all(line.curvature(s_straight) == 0) and np.all(line.cant(s_straight) == 0)


def test_values_are_continuous_at_joints_smoothed_by_transitions():
    line = mixed_line()
    eps = 1e-6  # m; the ramps change by at most |dkappa/ds| * eps ~ 1e-11 1/m, dcant/ds * eps ~ 4e-9 m
    for s in joints(line):
        for f, tol in ((line.curvature, 1e-10), (line.cant, 1e-8)):
            assert abs(f(s + eps) - f(s - eps)) < tol, (s, f.__name__)


def test_reverse_transition_ramps_between_opposite_curves():
    line = mixed_line()
    start, end = 340.0, 430.0  # T2 between C1 (R +650, D 100 mm) and C2 (R -400, D 150 mm)
    mid = 0.5 * (start + end)
    assert line.curvature(start) == pytest.approx(1 / 650.0, rel=1e-12)
    assert line.curvature(mid) == pytest.approx(0.5 * (1 / 650.0 - 1 / 400.0), rel=1e-12)
    assert line.cant(mid) == pytest.approx(0.5 * (0.100 - 0.150), rel=1e-12)
    assert line.cant(end + 1.0) == -0.150  # left-hand curve: the right rail is raised, negative cant
    assert line.curvature(end + 1.0) == -1 / 400.0


def test_direct_joint_jumps_and_takes_the_following_section():
    line = curve_line(1000.0, 0.05, 20.0, curve_length=100.0, transition_length=0.0, lead_in=30.0)
    assert [sp.section.kind for sp in line] == ["straight", "curve", "straight"]
    assert line.curvature(30.0) == 1e-3 and line.curvature(np.nextafter(30.0, 0)) == 0.0
    assert line.cant(130.0) == 0.0  # at the curve end the following straight's value


def test_section_index_and_speed():
    line = mixed_line()
    # starts: 0, 80, 140, 340, 430, 580, 655
    s = np.array([0.0, 79.999, 80.0, 340.0, 645.0, 660.0, line.length])
    np.testing.assert_array_equal(line.section_index(s), [0, 0, 1, 3, 5, 6, 6])
    np.testing.assert_array_equal(line.speed(s), [25.0, 25.0, 25.0, 22.5, 22.5, 30.0, 30.0])
    for bad in (-0.1, line.length + 0.1, np.nan):
        with pytest.raises(ConfigError, match=r"outside the line"):
            line.section_index(bad)


def test_cant_angle_is_the_arcsine_of_cant_over_rail_distance(line):
    s = LEAD + TRANS + 10.0
    assert line.cant_angle(s) == pytest.approx(math.asin(D / 1.5), rel=1e-14)
    # small-angle check: at 120 mm, arcsin differs from D / 1.5 by 0.1 %
    assert line.cant_angle(s) == pytest.approx(D / RAIL_DISTANCE, rel=2e-3)
    assert line.cant_angle(s, rail_distance=1.435) == pytest.approx(math.asin(D / 1.435), rel=1e-14)


# ---------------------------------------------------------------- balance speed, cant deficiency
def test_balance_speed_formula():
    # v = sqrt(g D R / b): R 1000 m, D 100 mm -> 25.5691 m/s
    assert balance_speed(1000.0, 0.100) == pytest.approx(math.sqrt(9.80665 * 0.100 * 1000.0 / 1.5), rel=1e-14)
    assert balance_speed(-1000.0, 0.100) == balance_speed(1000.0, 0.100)  # direction does not matter
    # EN 13803-1 engineering form: equilibrium cant D [mm] = 11.8 V^2 / R with V in km/h, i.e.
    # V = sqrt(D R / 11.8); 11.8 rounds 1500 / (9.81 * 3.6^2) = 11.796, hence the 0.1 % tolerance
    assert balance_speed(1000.0, 0.100) * 3.6 == pytest.approx(math.sqrt(100.0 * 1000.0 / 11.8), rel=1e-3)
    assert balance_speed(600.0, 0.0) == 0.0


def test_line_balance_speed_cancels_cant_deficiency(line):
    v_b = line.balance_speed(2)
    assert v_b == line.balance_speed(line.sections[2]) == pytest.approx(balance_speed(R, D), rel=1e-15)
    at_balance = curve_line(R, D, v_b, curve_length=CURVE, transition_length=TRANS, lead_in=LEAD)
    s = np.linspace(0.0, at_balance.length, 200)
    # balance holds along the transitions too (curvature and cant ramp together); float rounding only
    np.testing.assert_allclose(at_balance.cant_deficiency_acceleration(s), 0.0, atol=1e-12)
    with pytest.raises(ConfigError, match=r"transition.*only a curve has a balance speed"):
        line.balance_speed(1)
    with pytest.raises(ConfigError, match=r"section=9"):
        line.balance_speed(9)


def test_cant_deficiency_sign_right_hand_curve():
    fast = curve_line(1000.0, 0.100, 40.0)  # balance speed 25.6 m/s
    s_curve = 300.0
    a = fast.cant_deficiency_acceleration(s_curve)
    # felt towards the outside of a right-hand curve, the left side: -Y
    assert a < 0
    # v^2 / R - g D / b = 1.6 - 0.6538 = 0.9462 m/s^2 outwards
    assert a == pytest.approx(-(40.0**2 / 1000.0 - GRAVITY * 0.100 / 1.5), rel=1e-14)
    slow = curve_line(1000.0, 0.100, 15.0)
    assert slow.cant_deficiency_acceleration(s_curve) > 0  # cant excess: towards the inner rail (+Y)
    assert fast.cant_deficiency_acceleration(50.0) == 0.0  # straight: nothing to compensate


def test_cant_deficiency_of_a_left_hand_curve_is_the_mirror_image():
    right = curve_line(1000.0, 0.100, 40.0)
    left = curve_line(-1000.0, 0.100, 40.0)
    s = np.linspace(0.0, right.length, 101)
    np.testing.assert_array_equal(left.curvature(s), -right.curvature(s))
    np.testing.assert_array_equal(left.cant(s), -right.cant(s))
    np.testing.assert_array_equal(left.cant_deficiency_acceleration(s), -right.cant_deficiency_acceleration(s))
    assert left.cant_deficiency_acceleration(300.0) > 0  # outside of a left-hand curve is +Y


def test_check_speed_accepts_and_returns_the_largest_outward_acceleration():
    line = curve_line(1000.0, 0.100, 40.0)
    assert line.check_speed() == pytest.approx(40.0**2 / 1000.0 - GRAVITY * 0.100 / 1.5, rel=1e-14)
    assert straight_line(100.0, 50.0).check_speed() == 0.0
    # below balance speed: negative in the curve; a transition's straight end contributes 0
    assert curve_line(1000.0, 0.100, 10.0, transition_length=0.0).check_speed() < 0
    assert curve_line(1000.0, 0.100, 10.0).check_speed() == 0.0


def test_check_speed_refuses_overspeed_naming_section_radius_and_speed():
    line = curve_line(500.0, 0.100, 40.0)  # 3.2 - 0.65 = 2.55 m/s^2 outwards
    with pytest.raises(ConfigError, match=r"section 2 \(curve 'curve'\) radius=500 m.*speed=40 m/s") as err:
        line.check_speed()
    assert "balance speed" in str(err.value) and "1 m/s^2" in str(err.value)
    assert curve_line(500.0, 0.100, 40.0).check_speed(max_cant_deficiency_acceleration=3.0) > 2.5
    with pytest.raises(ConfigError, match=r"max_cant_deficiency_acceleration"):
        line.check_speed(max_cant_deficiency_acceleration=0.0)


def test_check_speed_checks_transitions_at_their_own_speed():
    # the transition is run faster than the curve it leads into
    line = Line("t", "test", [Section("straight", 50.0, speed=40.0), Section("transition", 50.0, speed=40.0),
                              Section("curve", 100.0, 600.0, 0.1, speed=20.0), Section("straight", 10.0, speed=20.0)])
    with pytest.raises(ConfigError, match=r"section 1 \(transition section\) radius=600 m.*speed=40 m/s"):
        line.check_speed()


# ---------------------------------------------------------------- validation
SECTION_ERRORS = [
    (dict(kind="bend", length=10.0), r"kind='bend'"),
    (dict(kind="straight", length=0.0), r"length=0.0 m must be > 0"),
    (dict(kind="straight", length=-5.0), r"length=-5.0 m must be > 0"),
    (dict(kind="straight", length=float("nan")), r"length=nan must be finite"),
    (dict(kind="curve", length=10.0, radius=99.0), r"radius=99.0 m is not allowed"),
    (dict(kind="curve", length=10.0, radius=-50.0), r"radius=-50.0 m is not allowed"),
    (dict(kind="curve", length=10.0), r"radius is missing"),
    (dict(kind="curve", length=10.0, radius=500.0, cant=-0.01), r"cant=-0.01 m must be >= 0"),
    (dict(kind="curve", length=10.0, radius=500.0, cant=0.181), r"cant=0.181 m exceeds the maximum 0.18 m"),
    (dict(kind="straight", length=10.0, cant=0.05), r"cant=0.05 m is not allowed for a straight"),
    (dict(kind="straight", length=10.0, radius=800.0), r"radius=800.0 is not allowed for a straight"),
    (dict(kind="transition", length=10.0, radius=800.0), r"radius=800.0 is not allowed for a transition"),
    (dict(kind="transition", length=10.0, cant=0.05), r"cant=0.05 m is not allowed for a transition"),
]


@pytest.mark.parametrize("kwargs, message", SECTION_ERRORS)
def test_bad_section_values_are_refused(kwargs, message):
    with pytest.raises(ConfigError, match=message):
        Section(**kwargs, speed=20.0, name="X")


@pytest.mark.parametrize("speed", [0.0, -3.0])
def test_non_positive_speed_is_refused(speed):
    with pytest.raises(ConfigError, match=rf"curve 'C9': speed={speed} m/s must be > 0"):
        Section("curve", 10.0, 500.0, speed=speed, name="C9")


def test_transition_at_the_ends_or_next_to_a_transition_is_refused():
    straight = Section("straight", 10.0, speed=10.0)
    trans = Section("transition", 10.0, speed=10.0, name="T")
    curve = Section("curve", 10.0, 500.0, 0.05, speed=10.0)
    with pytest.raises(ConfigError, match=r"section 0 \(transition 'T'\): kind='transition' at the start"):
        Line("l", "t", [trans, curve])
    with pytest.raises(ConfigError, match=r"section 1 \(transition 'T'\): kind='transition' at the end"):
        Line("l", "t", [curve, trans])
    with pytest.raises(ConfigError, match=r"section 1 \(transition 'T'\).*next to section 2"):
        Line("l", "t", [straight, trans, trans, curve])
    with pytest.raises(ConfigError, match=r"sections is empty"):
        Line("l", "t", [])
    with pytest.raises(ConfigError, match=r"transition at the start|kind='transition' at the start"):
        curve_line(500.0, 0.05, 10.0, lead_in=0.0)


def test_balance_speed_refuses_bad_values():
    with pytest.raises(ConfigError, match=r"radius"):
        balance_speed(0.0, 0.1)
    with pytest.raises(ConfigError, match=r"cant"):
        balance_speed(500.0, -0.1)


# ---------------------------------------------------------------- records and CSV
def assert_same_line(a: Line, b: Line):
    assert len(a.sections) == len(b.sections)
    for x, y in zip(a.sections, b.sections):
        assert (x.kind, x.name) == (y.kind, y.name)
        # mm and km/h at the edge: a round trip x 1e3 / 1e3 and / 3.6 * 3.6 costs a few ulp
        for attribute in ("length", "cant", "speed"):
            assert getattr(x, attribute) == pytest.approx(getattr(y, attribute), rel=1e-14, abs=0)
        assert (x.radius is None) == (y.radius is None)
        if x.radius is not None:
            assert x.radius == pytest.approx(y.radius, rel=1e-14)


def test_csv_round_trip(tmp_path):
    line = mixed_line()
    path = line.to_csv(tmp_path / "mixed.csv")
    text = path.read_text()
    assert "kind,length_m,radius_m,cant_mm,speed_kmh,name" in text
    assert "curve,200.0,650.0,100.0,90.0,C1" in text  # engineering units: mm and km/h
    back = Line.from_csv(path)
    assert back.name == "mixed" and back.source == "test"
    assert_same_line(line, back)
    s = np.linspace(0.0, line.length, 301)
    np.testing.assert_allclose(back.cant(s), line.cant(s), rtol=0, atol=1e-15)


def test_from_records_uses_engineering_units():
    line = Line.from_records([
        {"kind": "straight", "length_m": 100, "radius_m": None, "cant_mm": None, "speed_kmh": 72},
        {"kind": "transition", "length_m": 50, "radius_m": "", "cant_mm": "", "speed_kmh": 72},
        {"kind": "curve", "length_m": 200, "radius_m": -700, "cant_mm": 90, "speed_kmh": 72, "name": "C"},
        {"kind": "transition", "length_m": 50, "radius_m": None, "cant_mm": 0, "speed_kmh": 72},
        {"kind": "straight", "length_m": 100, "radius_m": "inf", "cant_mm": 0, "speed_kmh": 72},
    ], name="rec")
    curve = line.sections[2]
    assert (curve.radius, curve.cant, curve.speed) == (-700.0, pytest.approx(0.090), pytest.approx(20.0))
    assert line.to_records()[2]["cant_mm"] == pytest.approx(90.0)


def test_records_errors_name_record_and_key():
    base = {"kind": "curve", "length_m": 100, "radius_m": 500, "cant_mm": 50, "speed_kmh": 80}
    with pytest.raises(ConfigError, match=r"record 1: unknown key 'speed_kph' \(did you mean 'speed_kmh'\?\)"):
        Line.from_records([base, {**{k: v for k, v in base.items() if k != "speed_kmh"}, "speed_kph": 80}])
    with pytest.raises(ConfigError, match=r"record 0: missing keys radius_m, speed_kmh"):
        Line.from_records([{"kind": "curve", "length_m": 100, "cant_mm": 50}])
    with pytest.raises(ConfigError, match=r"record 0: curve section: radius=50.0 m is not allowed"):
        Line.from_records([{**base, "radius_m": 50}])


HEADER = ["# name: test line", "kind,length_m,radius_m,cant_mm,speed_kmh,name"]


def write(tmp_path, rows, head=HEADER):
    path = tmp_path / "line.csv"
    path.write_text("\n".join([*head, *rows]) + "\n")
    return path


@pytest.mark.parametrize("rows, line_no, message", [
    (["straight,100,,,80,S", "curve,abc,500,50,80,C"], 4, r"length_m='abc' is not a number"),
    (["straight,100,,,80,S", "curve,100,80,50,80,C"], 4, r"curve 'C': radius=80.0 m is not allowed"),
    (["straight,100,,,80,S", "curve,100,500,190,80,C"], 4, r"cant=0.19 m exceeds"),
    (["straight,100,,,80,S", "curve,100,500,50,0,C"], 4, r"speed=0.0 m/s must be > 0"),
    (["straight,100,,,80,S", "curve,100,500,50,80"], 4, r"5 fields, the header has 6"),
    (["transition,50,,,80,T", "curve,100,500,50,80,C"], 3, r"kind='transition' at the start"),
    (["straight,0,,,80,S"], 3, r"length=0.0 m must be > 0"),
])
def test_csv_errors_name_the_line(tmp_path, rows, line_no, message):
    path = write(tmp_path, rows)
    with pytest.raises(ConfigError, match=re.escape(str(path)) + rf": line {line_no}\b.*{message}"):
        Line.from_csv(path)


def test_csv_header_and_file_errors(tmp_path):
    path = write(tmp_path, ["straight,100,,80,S"], head=["kind,length_m,radius_m,cant,speed_kmh,name"])
    with pytest.raises(ConfigError, match=r"line 1: unknown column 'cant' \(did you mean 'cant_mm'\?\)"):
        Line.from_csv(path)
    path = write(tmp_path, ["straight,100,80"], head=["kind,length_m,speed_kmh"])
    with pytest.raises(ConfigError, match=r"line 1: the header lacks the column\(s\) radius_m, cant_mm"):
        Line.from_csv(path)
    path = write(tmp_path, [], head=HEADER)
    with pytest.raises(ConfigError, match=r"no data rows"):
        Line.from_csv(path)
    with pytest.raises(ConfigError, match=r"file not found"):
        Line.from_csv(tmp_path / "missing.csv")


def test_csv_reads_the_name_column_as_optional(tmp_path):
    path = write(tmp_path, ["straight,100,,,80"], head=["kind,length_m,radius_m,cant_mm,speed_kmh"])
    line = Line.from_csv(path)
    assert line.name == "line" and line.sections[0].name is None  # file stem; no section name
    assert line.speed(0.0) == pytest.approx(80 / 3.6, rel=1e-15)


def test_straight_line_helper():
    line = straight_line(250.0, 30.0)
    assert line.length == 250.0 and len(line.sections) == 1
    assert np.all(line.curvature(np.linspace(0, 250, 11)) == 0)


def test_condensed_line_cuts_straights_and_curves_and_weights_them_by_length():
    from railwear import data

    line = Line.from_csv(data.path("lines/default_line.csv"))
    short, weights = line.condensed(200.0)
    for original, cut, weight in zip(line.sections, short.sections, weights):
        if original.kind == "transition" or original.length <= 200.0:
            assert cut == original and weight == 1.0  # transitions keep their ramps
        else:
            assert cut.length == 200.0 and cut.radius == original.radius and cut.cant == original.cant
            assert weight == original.length / 200.0
    # the weighted simulated length is the whole line: distance per pass is preserved
    assert float(np.sum(weights * [s.length for s in short.sections])) == pytest.approx(line.length, rel=1e-12)
    with pytest.raises(ConfigError, match="max_section_length=50.0 m must be >= 100 m"):
        line.condensed(50.0)


def test_straight_position_finds_the_last_place_with_the_whole_stretch_on_straight_track():
    # mixed_line: straight 0-80 m, then transitions and curves, and a last straight of 40 m (655-695 m)
    line = mixed_line()
    assert line.straight_position(50.0, 10.0, 0.0) == 50.0            # already on the straight
    assert line.straight_position(200.0, 10.0, 0.0) == 70.0           # in the curve: back to the straight's end
    assert line.straight_position(200.0, 10.0, 100.0) is None         # not within reach
    assert line.straight_position(-30.0, 10.0, -100.0) == -30.0       # before the start: the first section's
    assert line.straight_position(line.length, 30.0, 0.0) == 50.0     # the last straight (40 m) is too short
    assert line.straight_position(line.length, 15.0, 0.0) == line.length - 15.0
    curve_first = Line("c", "test", [Section("curve", 100.0, 500.0, 0.0, speed=20.0),
                                     Section("transition", 50.0, speed=20.0), Section("straight", 100.0, speed=20.0)])
    assert curve_first.straight_position(-20.0, 5.0, -500.0) is None  # a line starting in a curve

# ---------------------------------------------------------------- a section's own rails
MINIPROF = Path(__file__).resolve().parents[1] / "data" / "miniprof"


@pytest.fixture(scope="module")
def measured_rails():
    """The measured high and low rail averages (MiniProf, eve70a/CONTACT test bank, Apache-2.0)."""
    from railwear.profiles import load_profile

    return load_profile(MINIPROF / "avg_HR.BAN", kind="rail"), load_profile(MINIPROF / "avg_low2.ban", kind="rail")


def test_high_and_low_rails_go_to_the_outer_and_inner_side_of_the_curve(measured_rails):
    """The outer (high) rail of a right-hand curve is the left rail, of a left-hand curve the right one."""
    high, low = measured_rails
    right_hand = Section("curve", 100.0, 600.0, 0.05, speed=V).with_rails(rail_high=high, rail_low=low)
    left_hand = Section("curve", 100.0, -600.0, 0.05, speed=V).with_rails(rail_high=high, rail_low=low)
    assert right_hand.rails == (low, high) and left_hand.rails == (high, low)
    assert right_hand.high_and_low_rails == left_hand.high_and_low_rails == (high, low)
    only_high = Section("curve", 100.0, 600.0, 0.05, speed=V).with_rails(rail_high=high)
    assert only_high.rails == (None, high)  # the low rail stays the study's
    assert Section("straight", 10.0, speed=V).rails == (None, None)


def test_rail_errors_name_the_section_and_the_key(measured_rails):
    from railwear.profiles import load_profile

    high, low = measured_rails
    curve = Section("curve", 100.0, 600.0, 0.05, speed=V, name="C")
    with pytest.raises(ConfigError, match=r"curve 'C': rail_right and rail_high are both given; name the rails "
                                          r"either by side"):
        curve.with_rails(rail_right=low, rail_high=high)
    with pytest.raises(ConfigError, match=r"straight 'S': rail_low is not allowed for a straight \(a straight has "
                                          r"no outer rail\); only a curve .* use rail_right and rail_left"):
        Section("straight", 10.0, speed=V, name="S").with_rails(rail_low=low)
    with pytest.raises(ConfigError, match=r"rail_high is not allowed for a transition \(a transition has no "
                                          r"direction of its own\)"):
        Section("transition", 10.0, speed=V).with_rails(rail_high=high)
    with pytest.raises(ConfigError, match=r"rail_left: profile 'S1002' is a wheel, a rail is needed"):
        Section("straight", 10.0, speed=V, rail_left=load_profile("S1002"))
    with pytest.raises(ConfigError, match=r"rail_right='54E1' is a str, a rail Profile or None is needed"):
        Section("straight", 10.0, speed=V, rail_right="54E1")


def test_section_without_rails_prints_as_before_and_with_rails_shows_them(measured_rails):
    """The mileage fingerprint holds the sections' text: a section on the study's rails keeps its old text,
    so that checkpoints written before sections had rails still resume."""
    plain = Section("curve", 950.0, 450.0, 0.09, speed=19.5, name="R450 right")
    assert repr(plain) == "Section(kind='curve', length=950.0, radius=450.0, cant=0.09, speed=19.5, name='R450 right')"
    assert "rail_left=Profile(rail 'avg_HR'" in repr(plain.with_rails(rail_high=measured_rails[0]))


def test_csv_rail_columns_resolve_against_the_line_file_and_round_trip(tmp_path):
    """rail_high / rail_low on curves, rail_right / rail_left elsewhere; files relative to the CSV's folder,
    built-in names; each file read once; written back by side with absolute paths."""
    import shutil

    (tmp_path / "rails").mkdir()
    for name in ("avg_HR.BAN", "avg_low2.ban"):
        shutil.copy(MINIPROF / name, tmp_path / "rails" / name)
    path = write(tmp_path, ["straight,100,,,80,S,54E1,,,",
                            "transition,50,,,80,T,,,,",
                            "curve,200,-500,60,80,C,,,rails/avg_HR.BAN,rails/avg_low2.ban",
                            "transition,50,,,80,T2,,,,",
                            "curve,200,500,60,80,C2,,,rails/avg_HR.BAN,rails/avg_low2.ban",
                            "transition,50,,,80,T3,,,,",
                            "straight,100,,,80,S2,,,,"],
                 head=["kind,length_m,radius_m,cant_mm,speed_kmh,name,rail_right,rail_left,rail_high,rail_low"])
    line = Line.from_csv(path)
    left_hand, right_hand = line.sections[2], line.sections[4]
    assert left_hand.rail_right.name == "avg_HR" and left_hand.rail_left.name == "avg_low2"
    assert right_hand.rail_right is left_hand.rail_left and right_hand.rail_left is left_hand.rail_right
    assert line.sections[0].rails[0].name == "54E1" and line.sections[0].rails[1] is None
    assert line.has_own_rails and not curve_line(R, D, V).has_own_rails
    assert [p.name for p in line.rail_files()] == ["avg_HR.BAN", "avg_low2.ban"]
    back = Line.from_csv(line.to_csv(tmp_path / "copy.csv"))
    assert_same_line(line, back)
    for a, b in zip(line.sections, back.sections):
        assert [r and r.name for r in a.rails] == [r and r.name for r in b.rails]
    # a line without rails of its own writes the columns it always wrote
    assert "rail_right" not in curve_line(R, D, V).to_csv(tmp_path / "plain.csv").read_text()


def test_rail_runs_merge_sections_on_rails_with_the_same_points(measured_rails):
    """A section naming the study's own rail profile does not start a run; a change of either rail does."""
    from railwear.profiles import load_profile

    high, low = measured_rails
    new = load_profile("54E1")
    sections = list(curve_line(600.0, 0.05, V, curve_length=200, transition_length=50, lead_in=100).sections)
    sections[0] = sections[0].with_rails(load_profile("54E1"), load_profile("54E1"))  # other objects, same points
    sections[2] = sections[2].with_rails(rail_high=high, rail_low=low)
    runs = Line("l", "test", sections).rail_runs(new, new)
    assert [(r.start, r.end, r.sections) for r in runs] == [(0.0, 150.0, (0, 1)), (150.0, 350.0, (2,)),
                                                            (350.0, 500.0, (3, 4))]
    assert (runs[1].rail_right, runs[1].rail_left) == (low, high) and runs[2].rail_right is new
    assert len(curve_line(R, D, V).rail_runs(new, new)) == 1


def test_rail_errors_in_files_and_records_name_the_row(tmp_path):
    path = write(tmp_path, ["curve,100,500,50,80,C,,,no_such_rail.ban,"],
                 head=["kind,length_m,radius_m,cant_mm,speed_kmh,name,rail_right,rail_left,rail_high,rail_low"])
    with pytest.raises(ConfigError, match=re.escape(str(path)) + r": line 2: rail_high='no_such_rail.ban': no such "
                                                                 r"file .*no_such_rail.ban \(a relative path resolves "
                                                                 r"against the line file's folder\)"):
        Line.from_csv(path)
    base = {"kind": "straight", "length_m": 100, "radius_m": None, "cant_mm": None, "speed_kmh": 72}
    with pytest.raises(ConfigError, match=r"record 0: straight section: rail_high is not allowed for a straight"):
        Line.from_records([{**base, "rail_high": "54E1"}])
    with pytest.raises(ConfigError, match=r"record 0: rail_left='S1002': built-in profile 'S1002' is a wheel"):
        Line.from_records([{**base, "rail_left": "S1002"}])
    with pytest.raises(ConfigError, match=r"record 0: unknown key 'rail_hihg' \(did you mean 'rail_high'\?\)"):
        Line.from_records([{**base, "rail_hihg": "54E1"}])


def test_condensed_line_keeps_each_sections_rails(measured_rails):
    high, low = measured_rails
    sections = list(curve_line(600.0, 0.05, V, curve_length=400, transition_length=50, lead_in=300).sections)
    sections[2] = sections[2].with_rails(rail_high=high, rail_low=low)
    short, _ = Line("l", "test", sections).condensed(200.0)
    assert short.sections[2].length == 200.0 and short.sections[2].rails == (low, high)
    assert short.sections[0].rails == (None, None)
