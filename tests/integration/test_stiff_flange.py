"""A flange face worn to 86-88 degrees near the qR limit: the driver's split Rosenbrock steps.

The conformal flange patch of such a face is so stiff (its spring to the track mass up to 9e9 N/m) that
one ROS2 step of the travel-based default (h omega = 6.9) kept up a step-to-step limit cycle: flange
forces of 200-470 kN on a wheelset that hardly moved, (Y/Q)2m = 4.9 and (Sum Y)2m = 266 kN on this
stretch (373 kN in the optimisation's last stage of the start design). The driver now splits such steps
(`railwear.dynamics._kernels.flange_substeps`). The wheels are the default case's own at 28 797 km
(tests/data/worn_wheelset_qr_limit.csv, its header says how they were made).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from railwear.contact.geometry import WheelRailPair
from railwear.contact.table import ContactTable
from railwear.dynamics import _kernels as K
from railwear.dynamics import layout as L
from railwear.dynamics.equations import flange_substeps_numpy, rhs_numpy, rosenbrock_step_numpy
from railwear.dynamics.safety import NADAL_LIMIT, maxima
from railwear.dynamics.simulation import TABLEAUS, Simulation, run_kernel
from railwear.io.case import Case
from railwear.profiles.core import Profile
from railwear.vehicle.layout import track_dof

WORN = Path(__file__).resolve().parents[1] / "data" / "worn_wheelset_qr_limit.csv"
#: The stretch of the condensed default line (sections <= 200 m) where the limit cycle was found [m].
STRETCH = (2050.0, 2450.0)


def _worn_wheels():
    y, right, left = np.loadtxt(WORN, delimiter=",", comments="#", skiprows=7, unpack=True)
    return (Profile(y * 1e-3, right * 1e-3, "wheel", "wheelset 1 right", str(WORN)),
            Profile(y * 1e-3, left * 1e-3, "wheel", "wheelset 1 left", str(WORN)))


@pytest.fixture(scope="module")
def worn_runs():
    """The default case's optimisation settings on the stretch with wheelset 1 worn (the others new): a run
    at the default step and one at a quarter of it."""
    prediction = Case.load("default").mileage_prediction(fidelity="optimize", workers=1)
    p = prediction.pair
    right, left = _worn_wheels()
    tables = []
    for w in range(4):
        wheels = (right, left) if w == 0 else (p.wheel_right, p.wheel_left)
        pair = WheelRailPair(wheels[0], p.rail_right, wheels[1], p.rail_left, p.inclination, p.track_gauge,
                             p.flange_back_spacing, p.wheel_radius_right, p.wheel_radius_left, p.rail_placement,
                             p.flange_split_right, p.flange_split_left)
        tables.append(ContactTable.build(pair, y_step=prediction.table_y_step, psi_step=prediction.table_psi_step,
                                         support="tread", normal_model=prediction.normal_model,
                                         youngs_modulus=prediction.vehicle.youngs_modulus,
                                         poisson_ratio=prediction.vehicle.poisson_ratio))
    line, _ = prediction.line.condensed(prediction.section_length_max)

    def simulation(step=None):
        return Simulation(vehicle=prediction.vehicle, line=line, pair=p, irregularity=prediction.irregularity,
                          start=STRETCH[0], end=STRETCH[1], table=tables, creep_model=prediction.creep_model,
                          normal_model=prediction.normal_model, method=prediction.method, step=step)

    default = simulation()
    result = default.run()
    fine = simulation(result.step / 4).run()
    return default, result, fine


def test_worn_flange_forces_converge_with_the_step(worn_runs):
    _, result, fine = worn_runs
    assert result.success and fine.success
    yq, yq_fine = (maxima(r.safety["worst"])["max_Y_over_Q"] for r in (result, fine))
    # measured: 0.53 at the default step, 0.47 at a quarter of it (h / 8 in the optimisation's whole pass:
    # 0.40); the limit cycle gave 4.9. The default step's residual of the stiff mode is worth up to 0.15
    assert yq < NADAL_LIMIT
    assert yq == pytest.approx(yq_fine, abs=0.15)
    # the largest flange force: 44 kN at the default step, 39 kN at a quarter, 382 kN in the limit cycle
    peak, peak_fine = (r.wheels[:, :, L.D_NF].max() for r in (result, fine))
    assert peak < 2.0 * peak_fine


def test_substeps_follow_h_omega_and_the_numpy_twin():
    """The part count is ceil(h omega / FLANGE_H_OMEGA) for the stiffest flange spring, capped, 1 without
    one; kernel and NumPy twin agree."""
    P = np.zeros(L.N_PARAMS)
    P[L.M_T], P[L.M_W] = 600.0, 1813.0
    h = 1.5e-3
    for k, expected in ((0.0, 1), (1e9, int(np.ceil(h * np.sqrt(1e9 * (1 / 600 + 1 / 1813)) / K.FLANGE_H_OMEGA))),
                        (9e9, int(np.ceil(h * np.sqrt(9e9 * (1 / 600 + 1 / 1813)) / K.FLANGE_H_OMEGA))),
                        (1e16, K.FLANGE_SUBSTEPS_MAX)):
        jac = np.zeros((8, L.N_JAC))
        jac[3, L.J_KF] = k
        model = type("Model", (), {"P": P})()
        assert K.flange_substeps(P, jac, h) == flange_substeps_numpy(model, jac, h) == expected


def test_split_step_equals_the_numpy_twin(worn_runs):
    """From a state pressed harder into the worn flange, where the step is split, one compiled step
    equals the twin's parts (round-off of the increments, as for an unsplit step in test_rosenbrock)."""
    simulation, result, _ = worn_runs
    model, *_ = simulation.prepare()
    h = result.step
    k = int(np.argmax(result.wheels[:, 1, L.D_NF]))
    x = result.state[k].copy()
    it = track_dof(0, 1)
    flange_force = lambda state: rhs_numpy(state, model)[1][1, L.D_NF]  # noqa: E731
    probe = x.copy()
    probe[it] += 1e-6
    towards = 1.0 if flange_force(probe) > flange_force(x) else -1.0
    for _ in range(40):  # the left rail pushed towards the flange until the step splits
        jac = rhs_numpy(x, model, jacobian=True)[3]
        if flange_substeps_numpy(model, jac, h) > 1:
            break
        x[it] += towards * 2e-6
    assert flange_substeps_numpy(model, jac, h) > 1
    out_t, out_x, out_d = np.zeros(4), np.zeros((4, x.size)), np.zeros((4, 8, L.N_DIAG))
    status, n_rec, _, explicit = run_kernel("ros2", x, h, 1, 1, model, 1e9, float(result.speed), out_t, out_x, out_d)
    assert status == K.STATUS_OK and explicit == 0 and n_rec == 2
    twin = rosenbrock_step_numpy(x, h, TABLEAUS["ros2"], model)
    change = twin - x
    assert np.abs(out_x[1] - x - change).max() <= 1e-9 * np.abs(change).max()
