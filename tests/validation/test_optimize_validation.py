"""Slow validations of the default optimisation (``make validate``): the objective is smooth enough for
gradients along a line in (s_x, s_y), and the optimum does not move by more than one map grid step when
the irregularity seed changes."""

from __future__ import annotations

import math

import numpy as np
import pytest

from railwear.io.case import Case
from railwear.optimize.study import StiffnessOptimization, evaluate_design, evaluation_task
from railwear.parallel import LocalExecutor

pytestmark = pytest.mark.slow


def test_mileage_is_smooth_and_monotone_along_s_x():
    """ln(mileage) at s_y = 4 kN/mm for s_x = 1 ... 4 kN/mm in steps of 0.5 (about the difference step
    of the method, 0.45 kN/mm). Smooth enough for gradients means: the trend falls in every interval
    (as the seed found), and the scatter about a smooth curve (a cubic through the seven points) is
    smaller than the change over any one step, so that a forward difference has the trend's sign.
    Measured (2026-12-14, ROS2): steps of 0.13 to 0.79 in ln(mileage), scatter 0.025 rms and 0.049 at
    most (RK4, 2026-12-13: 0.16-0.87, 0.06 and 0.12). The method's noise level was 10 % (0.095) from the
    RK4 scatter until 2026-12-25 and is 7 % since, matched to the scatter over s_y (the test below)."""
    case = Case.load("default")
    s_x = np.arange(1.0, 4.01, 0.5)
    tasks = []
    for value in s_x:
        values = {"vehicle.primary_longitudinal_stiffness_kN_per_mm": float(value),
                  "vehicle.primary_lateral_stiffness_kN_per_mm": 4.0}
        tasks.append(evaluation_task(case, values))
    with LocalExecutor() as executor:
        records = executor.map(evaluate_design, tasks)
    log_mileage = np.array([math.log(r["mileage_km"]) for r in records])
    residual = log_mileage - np.polyval(np.polyfit(s_x, log_mileage, 3), s_x)
    steps = np.diff(log_mileage)
    print("s_x [kN/mm]:", s_x.tolist(), "mileage [km]:", [round(r["mileage_km"]) for r in records],
          f"scatter rms {np.sqrt(np.mean(residual ** 2)):.3f}, max {np.max(np.abs(residual)):.3f}")
    assert np.all(steps < 0)
    assert np.max(np.abs(residual)) < np.min(np.abs(steps))


def test_mileage_scatters_less_than_5_percent_along_s_y_at_s_x_1():
    """Issue 14, item 6: ln(mileage) at s_x = 1 kN/mm for s_y = 1 ... 10 kN/mm (the seven designs of
    docs/optimize.md) scatters by less than 5 % rms about a smooth curve (a parabola). Measured 2026-12-24
    with the first stage a quarter of the wear step: 2.3 % rms, 3.5 % at most, all on radial wear (before:
    16.6 % rms, two designs flanging to qR); six more designs between them gave 4.4 % rms, one flanging
    to qR late (841 000 km at s_y = 1.2). With the split flange steps (2026-12-25): 3.0 % rms, 5.0 % at
    most, s_y = 10 ending on qR at 559 000 km. 5 % is the issue's bound.

    The optimiser's default noise level must match that scatter (issue 14, item 6: lowered from 10 to 7 %
    when the scatter fell from 15 % to 3 %): ln(1 + noise level) at least twice the rms, so that the
    method does not chase the scatter (a difference of two evaluations scatters by sqrt(2) rms, and
    twice the rms is 1.4 of that), and at most three times it, so that the level follows the scatter
    down instead of hiding real gains."""
    case = Case.load("default")
    s_y = np.array([1.0, 1.45, 1.9, 2.8, 4.0, 7.0, 10.0])
    tasks = [evaluation_task(case, {"vehicle.primary_longitudinal_stiffness_kN_per_mm": 1.0,
                                    "vehicle.primary_lateral_stiffness_kN_per_mm": float(v)}) for v in s_y]
    with LocalExecutor() as executor:
        records = executor.map(evaluate_design, tasks)
    log_mileage = np.array([math.log(r["mileage_km"]) for r in records])
    residual = log_mileage - np.polyval(np.polyfit(s_y, log_mileage, 2), s_y)
    rms = float(np.sqrt(np.mean(residual ** 2)))
    print("s_y [kN/mm]:", s_y.tolist(), "mileage [km]:", [round(r["mileage_km"]) for r in records],
          "limits:", [r["limit_reached"] for r in records], f"scatter rms {rms:.3f}")
    assert rms < 0.05
    noise = math.log1p(case.settings["optimize"]["noise_level"])
    assert 2 * rms <= noise <= 3 * rms, (noise, rms)


def test_optimum_moves_less_than_one_grid_step_when_the_seed_changes():
    """Seeds 1 and 2 of the irregularities: the optimum may differ, but by less than one step of the
    default 4-point map (3 kN/mm), the resolution at which the study reports it."""
    optima = []
    for seed in (1, 2):
        case = Case.load("default", [f"irregularity.seed={seed}"])
        result = StiffnessOptimization(case, map_points=0).run()
        optima.append([result.optimum["values"][v.path] for v in case.design_variables()])
        print(f"seed {seed}: optimum {optima[-1]} kN/mm, gain {result.gain:.2f}, {result.summary()['evaluations']} "
              "evaluations")
    grid_step = (10.0 - 1.0) / (4 - 1)
    assert np.all(np.abs(np.subtract(*optima)) < grid_step)


def test_condensed_line_gives_the_mileage_of_the_whole_line():
    """Straights and curves cut to 200 m and weighted by length stand for the 30 km line: same wear step
    (0.5 mm), same tables, mileage within 5 % (the size of the wear-step and bin convergence errors,
    docs/wear.md), so that the cut is not the largest approximation of the optimisation's fidelity."""
    case = Case.load("default")
    whole = case.mileage_prediction().run()
    cut = Case.load("default", ["wear.section_length_max_m=200.0"]).mileage_prediction().run()
    print(f"whole line {whole.mileage / 1e3:.0f} km, sections cut to 200 m {cut.mileage / 1e3:.0f} km")
    assert cut.mileage == pytest.approx(whole.mileage, rel=0.05)
