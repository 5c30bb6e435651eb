"""Rosenbrock-W integrators: tableaus, compiled kernel vs NumPy twin, Jacobian, flange fallback, order of loading."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

from railwear.dynamics import _kernels as K
from railwear.dynamics.equations import block_coordinates, rhs_numpy, rosenbrock_jacobian_numpy, rosenbrock_step_numpy
from railwear.dynamics.simulation import (ROS2_TRAVEL_PER_STEP, TABLEAUS, Simulation, explicit_limit, integration_step,
                                          run_kernel)
from railwear.errors import ConfigError
from railwear.track.irregularity import IrregularitySpec, synthesize
from railwear.track.line import curve_line, straight_line

V70 = 70 / 3.6


def _scalar_rosenbrock(tableau, lam, jac, h, t_end):
    """A tableau on y' = lam y, y(0) = 1, with the Jacobian ``jac`` (exact or not), in the kernel's form."""
    y = 1.0
    for _ in range(int(round(t_end / h))):
        u = []
        for i in range(len(tableau.m)):
            stage = y + sum(tableau.a[i, j] * u[j] for j in range(i))
            rhs = lam * stage + sum(tableau.c[i, j] * u[j] for j in range(i)) / h
            u.append(rhs / (1.0 / (tableau.gamma * h) - jac))
        y += sum(tableau.m[i] * u[i] for i in range(len(u)))
    return y


@pytest.mark.parametrize("name", sorted(TABLEAUS))
@pytest.mark.parametrize("jacobian_share", [1.0, 0.3, 0.0])
def test_tableaus_have_their_order_with_exact_and_with_wrong_jacobians(name, jacobian_share):
    """A W-method keeps its order for any J (0: none at all): halving the step divides the error by
    2^order. A wrong coefficient of the transformed form breaks the order conditions and shows here."""
    tableau, lam = TABLEAUS[name], -2.0
    errors = [abs(_scalar_rosenbrock(tableau, lam, jacobian_share * lam, h, 1.0) - np.exp(lam)) for h in (0.05, 0.025)]
    observed = np.log2(errors[0] / errors[1])
    # the asymptotic ratio is reached to within a few tenths of an order at these steps (h |lam| = 0.1)
    assert observed == pytest.approx(tableau.order, abs=0.35)


def test_tableaus_are_l_stable_on_stiff_decay():
    """h |lambda| = 1e6: the stage damping must kill the mode in one step (L-stability), not let it ring."""
    for tableau in TABLEAUS.values():
        y = _scalar_rosenbrock(tableau, -1e6, -1e6, 1.0, 1.0)
        assert abs(y) < 1e-5, tableau.name


@pytest.fixture(scope="module")
def straight():
    irregularity = synthesize(IrregularitySpec(seed=2), 700.0)
    sim = Simulation(line=straight_line(700.0, V70), irregularity=irregularity, start=100.0, end=600.0)
    return sim, sim.prepare()


def _kernel_steps(method, model, x0, h, n_steps):
    out_t, out_x, out_d = np.zeros(n_steps + 3), np.zeros((n_steps + 3, 61)), np.zeros((n_steps + 3, 8, K.N_DIAG))
    status, n_rec, steps, sub = run_kernel(method, x0, h, n_steps, 1, model, 1e9, V70, out_t, out_x, out_d)
    assert status == K.STATUS_OK and sub == 0
    return out_x[:n_rec]


@pytest.mark.parametrize("method", sorted(TABLEAUS))
def test_compiled_rosenbrock_steps_equal_the_numpy_twin(method, straight):
    _, (model, x0, *_) = straight
    rng = np.random.default_rng(5)
    x0 = x0.copy()
    x0[:30] += rng.normal(0.0, 5e-4, 30)
    x0[30:60] += rng.normal(0.0, 1e-2, 30)
    h = integration_step(model, V70, method)
    compiled = _kernel_steps(method, model, x0, h, 3)
    x = x0.copy()
    for step in range(1, 4):
        x = rosenbrock_step_numpy(x, h, TABLEAUS[method], model)
        change = x - x0
        # the same formulas, solved by 6x6 block LU against a dense solve: round-off of the increments
        assert np.abs(compiled[step] - x0 - change).max() <= 1e-9 * np.abs(change).max()


def test_block_jacobian_is_the_velocity_jacobian_of_the_right_hand_side(straight):
    """Without saturation the blocks hold the true velocity derivatives (creep damping, the wheelset's
    primary dampers, the track's damping): central differences of the NumPy twin. In a copy of the
    packed model the friction coefficient is raised to 1e6 so that the Shen-Hedrick-Elkins factor is 1 to
    1e-8 (the spin creepage of the coned tread alone would saturate it by a few per cent)."""
    _, (model, x0, *_) = straight
    model = type(model)(**{**model.__dict__, "P": model.P.copy()})
    model.P[K.MU] = 1e6
    x = x0.copy()
    x[30:60] = np.random.default_rng(8).normal(0.0, 1e-4, 30)
    _, _, _, jac = rhs_numpy(x, model, jacobian=True)
    J = rosenbrock_jacobian_numpy(model, jac)
    compiled = np.zeros((6, 6))
    jv, jq = np.zeros((6, 6)), np.zeros((6, 6))
    for w in range(4):
        idx = block_coordinates(w)
        numeric = np.zeros((6, 6))
        for j, col in enumerate(idx):
            xp, xm = x.copy(), x.copy()
            xp[30 + col] += 1e-6
            xm[30 + col] -= 1e-6
            numeric[:, j] = (rhs_numpy(xp, model)[0][30 + idx] - rhs_numpy(xm, model)[0][30 + idx]) / 2e-6
        block = J[np.ix_(30 + idx, 30 + idx)]
        # central differences of a function linear in the velocities: round-off only
        assert np.abs(block - numeric).max() <= 1e-6 * np.abs(numeric).max()
        K.wheelset_creep_jacobian(model.P, jac, w, compiled)
        K.wheelset_suspension_jacobian(model.P, model.curve_x, model.curve_f, model.curve_n, w, jv, jq)
        assert np.allclose(compiled + jv, block, rtol=1e-12, atol=1e-12 * np.abs(block).max())
        assert np.allclose(jq, J[np.ix_(30 + idx, idx)], rtol=1e-12, atol=1e-9)


@pytest.fixture(scope="module")
def flanging():
    """A 300 m curve without cant at 70 km/h: the leading outer wheel runs on its flange. Both integrators'
    runs, and a packed model with a recorded state in steady flange contact."""
    line = curve_line(300.0, 0.0, V70, curve_length=150, transition_length=40)
    runs = {method: Simulation(line=line, start=60.0, end=200.0, method=method).run() for method in ("ros2", "rk4")}
    sim = Simulation(line=line, start=60.0, end=200.0)
    model = sim.prepare()[0]
    ros = runs["ros2"]
    steady = np.flatnonzero(ros.distance > 180.0)[0]
    return runs, model, ros.state[steady].copy()


def _flanging_wheel(x, model):
    _, diag, _, jac = rhs_numpy(x, model, jacobian=True)
    k = int(np.argmax(diag[:, K.D_NF]))
    assert diag[k, K.D_NF] > 1e3 and jac[k, K.J_PEN] > 0, "the state should be in flange contact"
    return k, jac


def test_steady_flange_contact_stays_implicit_and_agrees_with_rk4(flanging):
    """The flange's spring is in J while it is in contact, so only the steps on which a flange closes go
    to RK4; the quasi-static flange force in the curve agrees with RK4's."""
    runs, *_ = flanging
    ros, rk4 = runs["ros2"], runs["rk4"]
    assert ros.success and rk4.success
    in_contact = (ros.wheels[:, :, K.D_NF].max(axis=1) > 0).mean()
    assert in_contact > 0.5, "the case should flange for most of its length"
    # before the flange was in J every step in contact went to RK4 (more than half of them here); the
    # onsets are a few dozen steps on entering the curve
    assert ros.explicit_substeps < 0.02 * in_contact * ros.steps
    steady = lambda r: r.wheels[(r.distance > 170.0), :, K.D_NF].max(axis=1).mean()  # noqa: E731
    assert steady(rk4) > 1e3, "the case should have flange contact"
    # quasi-static flange force in the curve: both integrators resolve it; 1 % covers the residual
    # oscillation sampled at different instants
    assert steady(ros) == pytest.approx(steady(rk4), rel=0.01)


def test_compiled_rosenbrock_steps_in_flange_contact_equal_the_numpy_twin(flanging):
    """With the flange's stiffness and friction damping in J: the kernel's block LU against the twin's
    dense solve, round-off only."""
    _, model, x0 = flanging
    _flanging_wheel(x0, model)
    h = integration_step(model, V70, "ros2")
    compiled = _kernel_steps("ros2", model, x0, h, 3)
    x = x0.copy()
    for step in range(1, 4):
        x = rosenbrock_step_numpy(x, h, TABLEAUS["ros2"], model)
        change = x - x0
        assert np.abs(compiled[step] - x0 - change).max() <= 1e-9 * np.abs(change).max()


def test_flange_stiffness_in_the_jacobian_is_the_lateral_force_tangent(flanging):
    """The flange's entry of the position Jacobian against central differences of the twin's right-hand
    side in the wheelset's lateral position (the track mass held). J closes the gap at the rate of a
    rigid shift, sin(gamma_f), and leaves out the wheelset's roll and lift that the table holds (which
    halve that rate here) and the change of the flange's patch curve and contact angle with the shift
    (which make up most of it): 21 % above the tangent in this state. A W-method needs only the stiff
    part of J, and a J above the tangent damps rather than excites, so the bound is 30 %, not round-off."""
    _, model, x = flanging
    k, jac = _flanging_wheel(x, model)
    w, side = divmod(k, 2)
    J = rosenbrock_jacobian_numpy(model, jac)
    idx = block_coordinates(w)
    row = 30 + idx[0]
    tangent = J[row, idx[0]]
    # the flange's share of the tangent: without it J holds only the primary's lateral spring
    jac_open = jac.copy()
    jac_open[:, K.J_KF] = 0.0
    primary = rosenbrock_jacobian_numpy(model, jac_open)[row, idx[0]]
    assert abs(tangent) > 10 * abs(primary), "the flange's spring should dominate the lateral stiffness"
    dy = 2e-7
    xp, xm = x.copy(), x.copy()
    xp[idx[0]] += dy
    xm[idx[0]] -= dy
    numeric = (rhs_numpy(xp, model)[0][row] - rhs_numpy(xm, model)[0][row]) / (2 * dy)
    assert tangent == pytest.approx(numeric, rel=0.3)


def test_explicit_limit_binds_only_for_a_nearly_rigid_primary(straight):
    _, (model, *_) = straight
    # rubber springs (4 kN/mm): longer than the travel step at 70 km/h, so the accuracy rule sets the step
    assert explicit_limit(model) > ROS2_TRAVEL_PER_STEP / V70
    assert integration_step(model, V70, "ros2") == pytest.approx(ROS2_TRAVEL_PER_STEP / V70)
    stiff = model.curve_f.copy()
    rigid = type(model)(**{**model.__dict__, "curve_f": stiff * 250.0})  # 1e9 N/m
    assert explicit_limit(rigid) < 0.2e-3


def test_unknown_method_names_the_allowed_ones():
    with pytest.raises(ConfigError, match=r"method='ros3' is not an integrator; allowed: ros2, rk4 \(did you mean 'ros2'\?\)"):
        Simulation(line=straight_line(100.0, V70), method="ros3").run()


_ORDER_SCRIPT = """
import sys
import numpy as np
from railwear.dynamics import _kernels as K
from railwear.dynamics.layout import N_LEVEL_COLUMNS
from railwear.dynamics.simulation import Simulation
from railwear.track.line import curve_line, straight_line
if sys.argv[1] == "rhs first":
    model, x0, *_ = Simulation(line=straight_line(100.0, 70 / 3.6)).prepare()
    K.rhs(x0, np.zeros(61), *model.args(), np.zeros((8, K.N_DIAG)), np.zeros(K.N_DYN + N_LEVEL_COLUMNS),
          np.zeros((8, K.N_JAC)), True)
r = Simulation(line=curve_line(500.0, 0.08, 70 / 3.6, curve_length=60.0), end=150.0).run()
print(repr(float(r.state[-1, 6])), repr(float(r.wheels[-1, 0, K.D_FY])))
"""


def test_results_do_not_depend_on_which_kernel_a_process_loads_first():
    """With fast-math, the right-hand side linked into each kernel rounded differently and a process ran
    whichever copy it loaded first: calling it from Python before a simulation changed the simulation's
    last digits (and a mileage's by 1e-16 relative, amplified by the wear loop). Fresh processes both ways."""
    outputs = [subprocess.run([sys.executable, "-c", _ORDER_SCRIPT, order], capture_output=True, text=True,
                              check=True).stdout for order in ("rhs first", "simulation first")]
    assert outputs[0] == outputs[1]
