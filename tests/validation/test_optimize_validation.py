"""Slow validations of the default optimisation (``make validate``): the objective is smooth enough for
gradients along a line in (s_x, s_y), and the optimum found with one irregularity seed is as good as the
other seed's under it."""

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


def test_the_optimum_of_one_seed_is_as_good_as_the_others_under_it():
    """Seeds 1 and 2 of the irregularities: what the study recommends must not depend on the seed.

    s_x, the variable that decides (from the start, 4 / 4 kN/mm, to s_x = 1 the mileage grew 29 and 35
    times for the two seeds in session 19), must come out within one step of the default 4-point map
    (3 kN/mm) for both seeds.

    s_y is not asked to stay put: where the mileage along s_x = 1 kN/mm is flat within its scatter
    (3 % rms, the test above), its optimum is not identifiable, and the seeds put it at 4.04 and 9.69
    kN/mm (session 19).

    What is asked is the cost of the seed: each seed's optimum, evaluated under the other seed, must
    give a mileage within the optimiser's noise level of that seed's own optimum. That is
    ln(M_b(x_b)) - ln(M_b(x_a)) <= ln(1 + noise level). The noise level is the difference the method
    treats as indistinguishable from the scatter: a design within it is as good as the optimum, as far
    as the study can tell. Until 2026-12-25 the test asked s_y to stay within a map step too.

    Measured (2026-12-25, session 21, 19 min 32 s): seed 1's optimum loses 0.9 % under seed 2, but seed
    2's loses 16 % under seed 1 (ln ratio 0.175 against 0.068): seed 2 is flat along s_y, seed 1 is not.
    It fails: an optimum of one realisation of the irregularities does not carry to another
    (docs/optimize.md, Validation)."""
    optima, cases, results = [], [], []
    for seed in (1, 2):
        case = Case.load("default", [f"irregularity.seed={seed}"])
        result = StiffnessOptimization(case, map_points=0).run()
        cases.append(case)
        results.append(result)
        optima.append({v.path: result.optimum["values"][v.path] for v in case.design_variables()})
        print(f"seed {seed}: optimum {list(optima[-1].values())} kN/mm, {result.optimum['mileage_km']:.0f} km, "
              f"gain {result.gain:.2f}, {result.summary()['evaluations']} evaluations")
    grid_step = (10.0 - 1.0) / (4 - 1)
    s_x = "vehicle.primary_longitudinal_stiffness_kN_per_mm"
    assert abs(optima[0][s_x] - optima[1][s_x]) < grid_step
    tasks = [evaluation_task(cases[1], optima[0]), evaluation_task(cases[0], optima[1])]
    with LocalExecutor() as executor:
        crossed = executor.map(evaluate_design, tasks)
    noise = math.log1p(cases[0].settings["optimize"]["noise_level"])
    for own, other, seed in ((results[1], crossed[0], 2), (results[0], crossed[1], 1)):
        assert other["feasible"], other["reason"]
        loss = math.log(own.optimum["mileage_km"]) - math.log(other["mileage_km"])
        print(f"seed {seed}: its optimum {own.optimum['mileage_km']:.0f} km, the other seed's optimum "
              f"{other['mileage_km']:.0f} km, ln ratio {loss:.3f} (noise level {noise:.3f})")
        assert loss <= noise


def test_the_optimum_over_two_seeds_is_as_good_as_that_over_two_others_under_them():
    """`[optimize] irregularity_seeds`: the study over seeds 1 and 2 and the study over seeds 3 and 4, each
    design's objective the mean of ln(mileage) over its two realisations. Each study's optimum,
    evaluated over the other pair, must come within the noise level of that pair's own optimum, and s_x
    must stay within a map step, as the single-seed check above asks. Its failure there (seed 2's optimum
    losing 16 % under seed 1) is what the mean over realisations is for: a recommendation that holds on
    track it was not computed on. Each realisation is a 30 km synthetic line of ORE B176 low
    irregularities; four of them are 120 km of track.

    Measured (2026-12-25, session 22, 90 min with other jobs alongside): seeds 1, 2: (1.0, 6.33) kN/mm,
    867 099 km (804 258 and 934 850), gain 30.04, 16 evaluations; seeds 3, 4: (1.0, 3.77) kN/mm, 925 386
    km (884 942 and 967 678), gain 30.03, 18 evaluations. The first pair's optimum over seeds 3 and 4:
    450 106 and 948 797 km, a geometric mean of 653 498 km, 29 % below the second pair's own (ln ratio
    0.348 against 0.068). It fails: on seed 3 that design flanges to qR. Two realisations do not make
    the recommendation hold on a third; the other direction was not reached."""
    noise = None
    optima, cases, results = [], [], []
    for seeds in ([1, 2], [3, 4]):
        case = Case.load("default", [f"optimize.irregularity_seeds={seeds}"])
        noise = math.log1p(case.settings["optimize"]["noise_level"])
        result = StiffnessOptimization(case, map_points=0).run()
        cases.append(case)
        results.append(result)
        optima.append({v.path: result.optimum["values"][v.path] for v in case.design_variables()})
        print(f"seeds {seeds}: optimum {list(optima[-1].values())} kN/mm, {result.optimum['mileage_km']:.0f} km "
              f"({result.summary()['optimum']['mileage_per_seed_km']}), gain {result.gain:.2f}, "
              f"{result.summary()['evaluations']} evaluations")
    grid_step = (10.0 - 1.0) / (4 - 1)
    s_x = "vehicle.primary_longitudinal_stiffness_kN_per_mm"
    assert abs(optima[0][s_x] - optima[1][s_x]) < grid_step
    for own, other_optimum, other_case, seeds in ((results[1], optima[0], cases[1], [3, 4]),
                                                  (results[0], optima[1], cases[0], [1, 2])):
        with LocalExecutor() as executor:
            crossed = executor.map(evaluate_design, [evaluation_task(other_case, {**other_optimum,
                                                                                "irregularity.seed": seed})
                                                     for seed in seeds])
        assert all(r["feasible"] for r in crossed), [r["reason"] for r in crossed]
        other = math.exp(sum(math.log(r["mileage_km"]) for r in crossed) / len(crossed))
        loss = math.log(own.optimum["mileage_km"]) - math.log(other)
        print(f"seeds {seeds}: their optimum {own.optimum['mileage_km']:.0f} km, the other pair's optimum "
              f"{other:.0f} km ({[round(r['mileage_km']) for r in crossed]}), ln ratio {loss:.3f} "
              f"(noise level {noise:.3f})")
        assert loss <= noise


def test_condensed_line_gives_the_mileage_of_the_whole_line():
    """Straights and curves cut to 200 m and weighted by length stand for the 30 km line: same wear step
    (0.5 mm), same tables, mileage within 5 % (the size of the wear-step and bin convergence errors,
    docs/wear.md), so that the cut is not the largest approximation of the optimisation's fidelity."""
    case = Case.load("default")
    whole = case.mileage_prediction().run()
    cut = Case.load("default", ["wear.section_length_max_m=200.0"]).mileage_prediction().run()
    print(f"whole line {whole.mileage / 1e3:.0f} km, sections cut to 200 m {cut.mileage / 1e3:.0f} km")
    assert cut.mileage == pytest.approx(whole.mileage, rel=0.05)
