"""`Simulation`: the vehicle running along (part of) a line, integrated by the compiled kernels.

Integrators (``method``, a plug-in choice in the manner of scipy's ``solve_ivp``):

``"ros2"`` (default)
    The linearly implicit Rosenbrock-W method ROS2 (Verwer, Spee, Blom and Hundsdorfer 1999;
    the step function :func:`railwear.dynamics._kernels.rosenbrock_step`) with an analytic Jacobian of each
    wheelset's creep damping, of its primary suspension and of its two track masses. The fastest modes
    of this model are real and creep-damped (at 70 km/h 1655, 1241, 927 and 336 1/s, the eigenvalues of
    the linearised model), so an explicit method is held to about 1 ms by stability alone; ROS2 damps
    them implicitly (L-stable), and its step is set by accuracy: :data:`ROS2_TRAVEL_PER_STEP` of travel
    per step, at most :data:`MAX_IMPLICIT_STEP` and :func:`explicit_limit`. Steps in flange contact are
    taken by RK4 sub-steps of the stable step below (the flange's Hertzian spring is not in the
    Jacobian).
``"rk4"``
    Fixed-step classical Runge-Kutta. The step is chosen from a stability argument
    (:func:`stable_step`): RK4 is stable on the negative real axis for h |lambda| <= 2.785 and on the
    imaginary axis for h omega <= 2.83; the step is 0.65 of the smaller limit for the creep modes at the
    static wheel load (rate c / m for a creep damping c = f / V) and the flange contact spring, at most
    2 ms. At 0.8 of the limit, loaded wheels in curves pushed the fastest modes past it and halving the
    step changed the motion by 5 %, at 0.65 by 0.1 %.

Accuracy (``make bench``, "integrator accuracy"), against RK4 at a quarter of its step (0.25 ms) over
980 m of straight track with ORE B176 low irregularities at 70 km/h: the mean tread creep power of each
wheel, which the wear model integrates, differs by at most 3.3 % for ROS2 at its 1.5 ms step and 5.2 % for
RK4 at its 1.1 ms step; the leading wheelset's lateral motion by 0.5 % and 0.15 % of its amplitude. The
default mileage differs by 4.4 % between the two (38 561 and 36 952 km, 27 and 28 stages), about one
wear stage. The test suite checks for both that halving the step changes the motion by less than
1 % of its amplitude. (ROS34PW2, a W-method of order 3, was tried: on this model's piecewise-linear
contact tables it loses its order, and halving its step changed the motion by 1.2-4 %.)
"""

from __future__ import annotations

import hashlib
import json
import time
from collections import OrderedDict
from dataclasses import dataclass, field, replace
from typing import Callable

import numpy as np

from railwear.contact.geometry import WheelRailPair
from railwear.contact.table import DEFAULT_NORMAL_MODEL, ContactTable, check_normal_model
from railwear.contact import kalker
from railwear.contact import layout as CL
from railwear.contact.creep import DEFAULT_CREEP_MODEL, creep_model
from railwear.dynamics import _kernels as K
from railwear.dynamics import layout as L
from railwear.dynamics.equations import LOAD_TRANSFER_HALF_SPACING, ModelArrays, pack, tangent_at_zero
from railwear.dynamics.safety import maxima, running_safety
from railwear.errors import ConfigError
from railwear.io.results import Column, Result, Table
from railwear.track.line import same_points
from railwear.vehicle.layout import (DOF_NAMES, N_STATE, N_WHEELS, N_WHEELSETS, S_INDEX, VERTICAL0,
                                     VERTICAL_NAMES, state_size, track_dof, vertical_dof, wheelset_dof)
from railwear.vehicle.model import Vehicle, manchester_benchmark_vehicle1
from railwear.wear.accumulation import WearAccumulator, inactive_arrays

#: Spacing of the sampled line (curvature, cant, speed) [m].
LINE_SAMPLING = 0.5
#: Largest RK4 step [s].
MAX_STEP = 2e-3
#: Fraction of the RK4 stability limit used.
STEP_SAFETY = 0.65
#: Travel of the vehicle per ROS2 step [m], an accuracy choice (module docstring): 100 steps per wavelength
#: of the shortest (3 m) irregularity; at 4 cm the creep power's error (5.2 %) reached RK4's.
ROS2_TRAVEL_PER_STEP = 0.03
#: Largest ROS2 step [s] (at low speed, where the travel rule would allow more).
MAX_IMPLICIT_STEP = 5e-3
#: The integrator used unless another is asked for.
DEFAULT_METHOD = "ros2"
#: Largest h omega of ROS2 for the suspension modes outside its Jacobian (:func:`explicit_limit`).
EXPLICIT_H_OMEGA = 0.3


@dataclass(frozen=True)
class RosenbrockTableau:
    """A Rosenbrock-W method in the transformed form of Hairer and Wanner (Solving ODEs II, IV.7):
    ``gamma``, ``a`` and ``c`` (lower triangular), ``m`` (weights); see
    the step function :func:`railwear.dynamics._kernels.rosenbrock_step`."""

    name: str
    order: int
    gamma: float
    a: np.ndarray
    c: np.ndarray
    m: np.ndarray
    reference: str


_G2 = 1.0 + 1.0 / np.sqrt(2.0)
#: The Rosenbrock-W methods offered. ROS2 in the transformed form: W k1 = f(x), W k2 = f(x + h k1) - 2 k1
#: with W = I - gamma h J and x_n+1 = x + h (3 k1 + k2) / 2 become u_i = gamma h k_i.
TABLEAUS = {
    "ros2": RosenbrockTableau(
        "ros2", 2, _G2, np.array([[0.0, 0.0], [1.0 / _G2, 0.0]]), np.array([[0.0, 0.0], [-2.0 / _G2, 0.0]]),
        np.array([1.5 / _G2, 0.5 / _G2]),
        "Verwer, Spee, Blom, Hundsdorfer, SIAM J. Sci. Comput. 20 (1999) 1456-1480 (gamma = 1 + 1/sqrt 2)"),
}
_NO_TABLEAU = RosenbrockTableau("none", 0, 0.0, np.zeros((1, 1)), np.zeros((1, 1)), np.zeros(1), "")


@dataclass(frozen=True)
class Integrator:
    """A registered integration method: its step function's id in the compiled driver
    (:func:`railwear.dynamics._kernels.integrate`), its default step [s] as a function of the packed model
    and the speed [m/s], and for Rosenbrock-W methods the tableau."""

    name: str
    kernel_id: int
    default_step: Callable[[ModelArrays, float], float]
    tableau: RosenbrockTableau | None
    reference: str


def rosenbrock_step_size(model: ModelArrays, speed: float) -> float:
    """Default ROS2 step [s]: :data:`ROS2_TRAVEL_PER_STEP` of travel at ``speed`` [m/s], at most
    :data:`MAX_IMPLICIT_STEP` and :func:`explicit_limit` (an accuracy choice, module docstring)."""
    return float(min(MAX_IMPLICIT_STEP, ROS2_TRAVEL_PER_STEP / max(speed, 1e-3), explicit_limit(model)))

STATUS_MESSAGES = {
    L.STATUS_OK: "finished",
    L.STATUS_LINE_END: "reached the end of the simulated stretch",
    L.STATUS_OUTSIDE_TABLE: "derailment: a wheelset left the lateral range of the contact table",
    L.STATUS_FLANGE_CLIMB: "derailment: a wheel climbed its flange (penetration beyond the climb limit)",
    L.STATUS_DIVERGED: "the integration diverged (non-finite state)",
}

#: Contact tables built by contact_table_for, by the content of their pair and model (least recently used
#: first); a few, since each holds about 15 MB with the Kik-Piotrowski curves and strips.
_TABLE_CACHE: OrderedDict = OrderedDict()
TABLE_CACHE_SIZE = 6


def pair_fingerprint(pair: WheelRailPair) -> str:
    """sha1 of what a contact table is built from: the pair's placement and the arrays of both wheels and
    rails, so that equal pairs (e.g. two ``default_pair()``) share one table."""
    from dataclasses import fields

    digest = hashlib.sha1(json.dumps(pair.describe(), sort_keys=True, default=str).encode())
    for side in pair.arrays:
        for f in fields(side):
            digest.update(np.ascontiguousarray(getattr(side, f.name), dtype=float).tobytes())
    return digest.hexdigest()


def contact_table_for(pair: WheelRailPair, normal_model: str = "hertz", youngs_modulus: float = 2.1e11,
                      poisson_ratio: float = 0.3) -> ContactTable:
    """The dynamics' contact table of ``pair`` (tread support, default grid) for the normal contact model
    (and, for "kik_piotrowski", the material [Pa], [-]), built once per pair content and model."""
    key = (pair_fingerprint(pair), normal_model, float(youngs_modulus), float(poisson_ratio))
    if key in _TABLE_CACHE:
        _TABLE_CACHE.move_to_end(key)
        return _TABLE_CACHE[key]
    table = ContactTable.build(pair, support="tread", normal_model=normal_model, youngs_modulus=youngs_modulus,
                               poisson_ratio=poisson_ratio)
    _TABLE_CACHE[key] = table
    while len(_TABLE_CACHE) > TABLE_CACHE_SIZE:
        _TABLE_CACHE.popitem(last=False)
    return table


def _level_at_force(log_force: np.ndarray, force: float) -> tuple[float, float]:
    """(u, d ln N / d ln approach) where a patch curve (ln N at the tabulated approaches) reaches ``force``
    [N]: u = log2(approach / APPROACH_LEVEL0), linear between levels as the right-hand side takes it."""
    target = np.log(force)
    levels = np.arange(log_force.size)
    if target <= log_force[0]:
        return float((target - log_force[0]) / (CL.LEVEL_EXPONENTS[CL.LV_N] * np.log(2.0))), CL.LEVEL_EXPONENTS[CL.LV_N]
    i = int(np.clip(np.searchsorted(log_force, target) - 1, 0, log_force.size - 2))
    rise = log_force[i + 1] - log_force[i]
    u = float(np.interp(target, log_force, levels)) if target <= log_force[-1] else i + (target - log_force[i]) / rise
    return u, float(rise / np.log(2.0))


def stable_step(model: ModelArrays, speed: float) -> float:
    """Integration step [s] from the fastest modes' rates at the centred position (see module docstring)."""
    P = model.P
    iy = int(round(-P[L.TAB_Y0] / P[L.TAB_DY]))
    ip = int(round(-P[L.TAB_PSI0] / P[L.TAB_DPSI])) if model.patch.shape[1] > 1 else 0
    patch = model.patch[0, ip, iy, 0, 0]
    c = (3 * P[L.Q0] * (1 - P[L.NU] ** 2) / (2 * P[L.E_MOD] * patch[CL.P_AB])) ** (1 / 3)
    ab = patch[CL.P_M] * patch[CL.P_N] * c * c
    c11, c22 = patch[CL.P_C11], patch[CL.P_C22]
    if model.levels is not None:  # Kik-Piotrowski: the tread patch's own equivalent ellipse at the static load
        tread = model.levels[0, ip, iy, 0, CL.TREAD]
        u = _level_at_force(tread[:, CL.LV_N], P[L.Q0] / np.cos(model.values[0, ip, iy, 0, CL.TREAD, CL.Q_ANGLE]))[0]
        a, b = (float(np.exp(np.interp(u, np.arange(CL.N_APPROACH_LEVELS), tread[:, q]))) for q in (CL.LV_A, CL.LV_B))
        ab = a * b
        c11, c22 = kalker.coefficients(float(np.clip(a / b, 0.1, 10.0)), P[L.NU])[:2]
    f11, f22 = P[L.G_MOD] * ab * c11, P[L.G_MOD] * ab * c22
    r0 = P[L.R0]
    real_rates = [2 * f11 * r0**2 / (speed * P[L.I_WY]),               # spin
                  f22 / speed * (1 / P[L.M_T] + 1 / P[L.M_W]),          # track mass vs wheelset
                  2 * f11 / (speed * P[L.M_W]),                         # longitudinal shift
                  2 * f11 * P[L.D_P] ** 2 / (speed * P[L.I_WZ])]        # wheelset yaw
    # flange contact: Hertz tangent stiffness 1.5 N / delta at twice the static load, on the track mass
    chi = model.patch[0, ip, iy, 0, 1, CL.P_CHI]
    n = 2 * P[L.Q0]
    k_flange = 1.5 * n / (chi * n ** (2 / 3))
    if model.levels is not None:  # Kik-Piotrowski: the flange curve's tangent where the flange first touches
        gaps = model.values[0, ip, :, 0, CL.FLANGE, CL.Q_GAP]
        touching = int(np.argmax(gaps <= 0.0)) if (gaps <= 0.0).any() else int(np.argmin(gaps))
        u, slope = _level_at_force(model.levels[0, ip, touching, 0, CL.FLANGE, :, CL.LV_N], n)
        k_flange = max(k_flange, slope * n / (CL.APPROACH_LEVEL0 * 2.0 ** u))
    frequencies = [np.sqrt((P[L.K_T] + k_flange) / P[L.M_T])]
    h = min(2.785 / max(real_rates), 2.83 / max(frequencies)) * STEP_SAFETY
    return float(min(h, MAX_STEP))


def integration_step(model: ModelArrays, speed: float, method: str = DEFAULT_METHOD) -> float:
    """Default step [s] of ``method`` at ``speed`` [m/s]: ROS2 by travel per step (accuracy), RK4 by
    stability."""
    return INTEGRATORS[check_method(method)].default_step(model, speed)


def explicit_limit(model: ModelArrays) -> float:
    """Longest ROS2 step [s] for the modes its Jacobian leaves out: the bogie frames on the primary
    suspension (the Jacobian holds each wheelset's springs against a fixed frame), lateral and yaw with
    the wheelsets held. The explicit part of ROS2 (Heun's method when J = 0) amplifies an undamped
    oscillation by about (h omega)^4 / 8 per step, which a damping ratio zeta outweighs while
    (h omega)^3 < 8 zeta: h omega <= EXPLICIT_H_OMEGA keeps that for zeta down to 0.4 %. 65-130 rad/s for
    rubber springs, not binding at the travel step; a nearly rigid primary (1e9 N/m, 1850 rad/s) brings
    it to 0.16 ms."""
    P = model.P
    stiffness = lambda row: max(tangent_at_zero(model, row), 0.0)  # noqa: E731 - a softening curve adds no mode
    omega2 = 0.0
    for bogie in range(2):
        boxes = range(4 * bogie, 4 * bogie + 4)  # two wheelsets, two sides
        ky = sum(stiffness(L.CURVE_PY0 + k) for k in boxes)
        kx = sum(stiffness(L.CURVE_PX0 + k) for k in boxes)
        # lateral on the four axleboxes; yaw from the lateral springs at the wheelbase and the
        # longitudinal ones at the axlebox spacing
        omega2 = max(omega2, ky / P[L.M_B], (ky * P[L.A_B] ** 2 + kx * P[L.D_P] ** 2) / P[L.I_B])
    return EXPLICIT_H_OMEGA / float(np.sqrt(omega2)) if omega2 > 0 else float("inf")


#: Integration methods of :class:`Simulation`, the stability analysis and the mileage prediction, by name
#: (the case key ``[simulation] integrator``). A new method: its step function in the kernels and one
#: entry here.
INTEGRATORS = {
    "ros2": Integrator("ros2", K.METHOD_ROSENBROCK, rosenbrock_step_size,
                       TABLEAUS["ros2"], TABLEAUS["ros2"].reference),
    "rk4": Integrator("rk4", K.METHOD_RK4, stable_step, None,
                      "classical Runge-Kutta (Kutta 1901), fixed step below the stability limit"),
}
METHODS = tuple(INTEGRATORS)


def check_method(method: str, field: str = "method") -> str:
    """``method`` if it names an integrator, else a ConfigError naming ``field`` and listing them."""
    if method not in METHODS:
        from difflib import get_close_matches

        close = get_close_matches(str(method), METHODS, n=1)
        raise ConfigError(f"{field}={method!r} is not an integrator; allowed: {', '.join(METHODS)}"
                          + (f" (did you mean {close[0]!r}?)" if close else ""))
    return method


def run_kernel(method: str, x0, h: float, n_steps: int, record_every: int, model: ModelArrays, s_end: float,
               speed: float, out_t, out_x, out_d, wear: WearAccumulator | None = None):
    """Run the compiled driver with integrator ``method``; returns (status, records, steps, RK4 sub-steps).

    ``speed`` [m/s] sets the RK4 sub-step that a Rosenbrock integrator takes in flange contact. ``wear``:
    None, or the :class:`~railwear.wear.accumulation.WearAccumulator` that receives the run's wear (every
    ``wear.every`` steps).
    """
    integrator = INTEGRATORS[check_method(method)]
    tableau = integrator.tableau or _NO_TABLEAU
    h_explicit = min(stable_step(model, speed), h) if integrator.tableau else h
    accumulation, every = (wear.arrays(), wear.every) if wear is not None else (inactive_arrays(), 1)
    status, n_rec, steps, sub = K.integrate(integrator.kernel_id, x0, h, h_explicit, n_steps, record_every,
                                            tableau.gamma, tableau.a, tableau.c, tableau.m, *model.args(), s_end,
                                            out_t, out_x, out_d, accumulation, every)
    return int(status), int(n_rec), int(steps), int(sub)


def sample_line(line, start: float, end: float):
    """The line on a uniform grid for the kernels: (s0 [m], ds [m], rows).

    Rows: curvature [1/m], dcurvature/ds [1/m^2], sin(cant angle) [-], speed [m/s] from ``start`` to
    ``end`` [m]; outside the line the end values continue.
    """
    s = np.arange(start, end + LINE_SAMPLING, LINE_SAMPLING)
    inside = np.clip(s, 0.0, line.length)
    kappa = np.asarray(line.curvature(inside), dtype=float)
    # the cant row holds sin(theta) = D / b: the share of gravity along the track plane
    rows = np.vstack([kappa, np.gradient(kappa, LINE_SAMPLING), np.sin(np.asarray(line.cant_angle(inside), dtype=float)),
                      np.asarray(line.speed(inside), dtype=float)])
    return float(s[0]), LINE_SAMPLING, rows


def sample_irregularity(irregularity, start: float, end: float):
    """Rail irregularities [m] on a uniform grid for the kernels: (s0 [m], ds [m], rows).

    Rows (:data:`railwear.dynamics.layout.IRREGULARITY_ROWS`): lateral right, lateral left, vertical right,
    vertical left (positive downwards; zeros where the irregularity has no vertical data), and the second
    derivatives of the two vertical rows along the track [1/m]. None gives
    ideal track over ``start``..``end`` [m]. A measured record with uneven spacing is resampled linearly
    onto its smallest spacing, since the kernels index the grid without searching.
    """
    if irregularity is None:
        return start, 1.0, np.zeros((len(L.IRREGULARITY_ROWS), max(2, int(end - start) + 2)))
    s = np.asarray(irregularity.s, dtype=float)
    vertical = ([irregularity.z_right, irregularity.z_left] if getattr(irregularity, "z_left", None) is not None
                else [np.zeros_like(s)] * 2)
    rows = np.vstack([np.asarray(a, dtype=float) for a in
                      [irregularity.y_right, irregularity.y_left] + vertical])
    steps = np.diff(s)
    s0, ds = float(s[0]), float(steps[0])
    if not np.allclose(steps, steps[0], rtol=1e-9, atol=0.0):
        ds = float(steps.min())
        grid = s[0] + ds * np.arange(int(np.floor((s[-1] - s[0]) / ds)) + 1)
        rows = np.vstack([np.interp(grid, s, row) for row in rows])
    # the rails' vertical curvature d2z/ds2 [1/m], from which the wheelsets' vertical and roll
    # accelerations V^2 z'' follow (second-order central differences on the grid)
    order = 2 if rows.shape[1] > 2 else 1
    curvature = [np.gradient(np.gradient(row, ds, edge_order=order), ds, edge_order=order) for row in rows[2:4]]
    return s0, ds, np.vstack([rows] + curvature)


def geometric_initial_state(vehicle: Vehicle, line, start: float) -> np.ndarray:
    """State at rest with every suspension undeflected on the track's curvature at ``start`` [m].

    Wheelsets centred on their rails; each bogie centre at the chord offset kappa a_b^2 / 2 of its
    wheelsets, the car body at kappa (a_c^2 + a_b^2) / 2, i.e. inside the curve by the versine of its
    bogie spacing, so that a run starting in a curve does not start with 0.1 m of secondary deflection.
    The spatial model's vertical coordinates start at the static equilibrium (zero) at rest.
    """
    x0 = np.zeros(state_size(vehicle.model))
    x0[S_INDEX] = start
    kappa = float(line.curvature(np.clip(start, 0.0, line.length)))
    bogie = 0.5 * kappa * vehicle.wheelbase_semi ** 2
    x0[2] = x0[4] = bogie
    x0[0] = bogie + 0.5 * kappa * vehicle.bogie_semi_spacing ** 2
    return x0


def rest_on_rails(x0: np.ndarray, vehicle: Vehicle, irregularity) -> np.ndarray:
    """The spatial model's start state ``x0`` with each frame resting on its wheelsets' rails: its z,
    roll and pitch from the rails' heights under its four wheels (vertical irregularities at the car
    body's distance ``x0[S_INDEX]`` [m]), the car body on the frames, so that a run on rough track does
    not start with the rails' heights as suspension deflection. The lateral state and every state of the
    lateral model are returned unchanged."""
    if x0.size <= N_STATE or irregularity is None or getattr(irregularity, "z_left", None) is None:
        return x0
    x = x0.copy()
    s_c, b0 = float(x0[S_INDEX]), LOAD_TRANSFER_HALF_SPACING
    inside = lambda s: np.clip(s, irregularity.s[0], irregularity.s[-1])  # noqa: E731
    frames = []
    for j, X in enumerate((vehicle.bogie_semi_spacing, -vehicle.bogie_semi_spacing)):
        heights = []
        for Xw in (vehicle.wheelbase_semi, -vehicle.wheelbase_semi):
            s_w = inside(s_c + X + Xw)
            z_r = float(np.interp(s_w, irregularity.s, irregularity.z_right))
            z_l = float(np.interp(s_w, irregularity.s, irregularity.z_left))
            heights.append(((z_r + z_l) / 2, (z_r - z_l) / (2 * b0)))
        (z_front, roll_front), (z_rear, roll_rear) = heights
        frame = ((z_front + z_rear) / 2, (roll_front + roll_rear) / 2, -(z_front - z_rear) / (2 * vehicle.wheelbase_semi))
        x[vertical_dof(1 + j):vertical_dof(1 + j) + 3] = frame
        frames.append(frame)
    x[vertical_dof(0)] = (frames[0][0] + frames[1][0]) / 2
    x[vertical_dof(0) + 1] = (frames[0][1] + frames[1][1]) / 2
    x[vertical_dof(0) + 2] = -(frames[0][0] - frames[1][0]) / (2 * vehicle.bogie_semi_spacing)
    return x


@dataclass
class SimulationResult(Result):
    """Time histories of a run (SI units) with diagnostics.

    ``state`` [n, 61]: 30 coordinates, 30 velocities, car body distance s, and for the spatial model 18
    more (the nine vertical coordinates of railwear.vehicle.layout and their velocities); ``wheels``
    [n, 8, N_DIAG]: per wheel (2 i + side, side 0 right) the quantities named in :data:`WHEEL_QUANTITIES`.
    """

    kind = "simulation"

    time: np.ndarray
    state: np.ndarray
    wheels: np.ndarray
    status: int
    message: str
    step: float
    steps: int
    wall_time: float
    speed: float
    start: float
    end: float
    success: bool = True
    notes: list = field(default_factory=list)
    method: str = DEFAULT_METHOD
    explicit_substeps: int = 0            # RK4 sub-steps where a flange closed (Rosenbrock methods)
    safety: dict | None = None            # running-safety quantities (railwear.dynamics.safety.running_safety)

    @property
    def distance(self) -> np.ndarray:
        """Car body distance along the line [m]."""
        return self.state[:, S_INDEX]

    def coordinate(self, index: int) -> np.ndarray:
        """Time history of coordinate ``index`` (see ``railwear.vehicle.model``)."""
        return self.state[:, index]

    def wheel(self, name: str, wheelset: int, side: str = "right") -> np.ndarray:
        """Time history of a wheel quantity by short name, e.g. ``wheel("lateral_force", 0, "left")``."""
        if name not in L.D:
            from difflib import get_close_matches

            close = get_close_matches(name, list(L.D), n=1)
            raise ConfigError(f"wheel quantity {name!r} is unknown" + (f"; did you mean {close[0]!r}?" if close else ""))
        return self.wheels[:, 2 * wheelset + (0 if side == "right" else 1), L.D[name]]

    @property
    def real_time_factor(self) -> float:
        """Simulated seconds per wall-clock second."""
        return float(self.time[-1] / self.wall_time) if self.wall_time > 0 else float("inf")

    def to_dataframe(self) -> dict:
        """Columns ``name [unit]`` -> arrays (a dict of equal-length arrays, ready for pandas)."""
        cols = {"time [s]": self.time, "distance [m]": self.distance}
        for i, name in enumerate(DOF_NAMES):
            cols[name] = self.state[:, i]
        if self.state.shape[1] > N_STATE:
            for i, name in enumerate(VERTICAL_NAMES):
                cols[name] = self.state[:, VERTICAL0 + i]
        for w in range(4):
            for side_index, side in enumerate(("right", "left")):
                for j, (label, _) in enumerate(L.DIAG_NAMES):
                    cols[f"wheelset {w} {side} {label}"] = self.wheels[:, 2 * w + side_index, j]
        return cols

    def summary(self) -> dict:
        """Plain-data summary with units in the keys."""
        y_q = np.abs(self.wheels[:, :, L.D_Y]) / np.maximum(self.wheels[:, :, L.D_Q], 1.0)
        return {
            "success": self.success, "status": self.message,
            "simulated_time_s": round(float(self.time[-1]), 4),
            "distance_m": [round(self.start, 3), round(float(self.distance[-1]), 3)],
            "speed_kmh": round(self.speed * 3.6, 3), "method": self.method, "step_s": self.step,
            "steps": self.steps, "rk4_substeps_in_flange_contact": self.explicit_substeps,
            "wall_time_s": round(self.wall_time, 4), "real_time_factor": round(self.real_time_factor, 1),
            "max_wheelset_lateral_mm": [round(float(np.abs(self.state[:, wheelset_dof(w)]).max()) * 1e3, 3)
                                        for w in range(N_WHEELSETS)],
            "max_Y_over_Q_instantaneous": round(float(y_q.max()), 4),
            "max_flange_force_kN": round(float(self.wheels[:, :, L.D_NF].max()) / 1e3, 3),
            **self._safety_summary(),
            "notes": list(self.notes),
        }

    def _safety_summary(self) -> dict:
        """The EN 14363-style maxima (`railwear.dynamics.safety.maxima`): (Y/Q)2m, (Sum Y)2m [kN], Delta Q /
        Q0, None where the run was too short for a 2 m window; and the per-zone statistics."""
        return {**maxima((self.safety or {}).get("worst")), "running_safety": self.safety}

    def tables(self) -> list[Table]:
        tables = [Table("time_histories", f"time histories of the run ({self.speed * 3.6:.0f} km/h at the start): "
                                          "car body distance, the 30 coordinates and every wheel's contact quantities",
                        [Column.from_header(header, values) for header, values in self.to_dataframe().items()])]
        if self.safety and self.safety["zones"]:
            tables.append(safety_table(self.safety))
        return tables

    def figures(self) -> list[str]:
        return ["simulation", "running_safety"] if self.safety and self.safety["zones"] else ["simulation"]


@dataclass
class Simulation:
    """The vehicle on a line, from ``start`` to ``end`` [m] of car body travel.

    Parameters
    ----------
    vehicle : Vehicle, optional
        Default: :func:`railwear.vehicle.model.manchester_benchmark_vehicle1`.
    line : railwear.track.line.Line
        The line (curvature, cant, speed by distance). Where its sections name their own rails
        (`railwear.track.line.Section.rail_right`, ``rail_left``), the stretch the wheels run over must lie
        on one set of rails, which then replaces the pair's; a stretch across a change of rails is refused
        (one run has one contact table per wheelset; `railwear.mileage.prediction.MileagePrediction` runs
        each rail set on its own).
    pair : WheelRailPair, optional
        Wheels and rails (default: S1002 on 54E1 1:40); its contact table is built with tread support.
    irregularity : railwear.track.irregularity.Irregularity, optional
        Lateral rail irregularities; None for ideal track.
    start, end : float
        Car body distance at the start and at the end [m]; ``end`` defaults to the line's end.
    step : float, optional
        Integration step [s]; default from :func:`integration_step`.
    method : {"ros2", "rk4"}
        Integrator (module docstring, :data:`INTEGRATORS`): linearly implicit Rosenbrock-W (default) or
        explicit RK4.
    creep_model : str or CreepModel
        Tread creep model (:data:`railwear.contact.creep.CREEP_MODELS`), default ``"linear_saturated"``.
    normal_model : {"hertz", "kik_piotrowski"}
        Normal contact model of the table built when ``table`` is not given
        (:data:`railwear.contact.layout.NORMAL_MODELS`); a given table brings its own.
    record_interval : float
        Time between recorded samples [s].
    initial_state : array_like, optional
        61 values (coordinates, velocities, s), 79 for the spatial model (railwear.vehicle.layout); default
        centred at rest relative to the track.
    table : ContactTable or sequence of 4, optional
        Contact table(s) to use instead of the pair's (one per wheelset when the wheels are worn
        differently).
    """

    vehicle: Vehicle | None = None
    line: object = None
    pair: WheelRailPair | None = None
    irregularity: object = None
    start: float = 0.0
    end: float | None = None
    step: float | None = None
    method: str = DEFAULT_METHOD
    record_interval: float = 0.01
    initial_state: np.ndarray | None = None
    table: object = None
    creep_model: str = DEFAULT_CREEP_MODEL
    normal_model: str = DEFAULT_NORMAL_MODEL

    def prepare(self) -> tuple[ModelArrays, np.ndarray, float, float]:
        """Pack the model; returns (arrays, initial state, end distance [m], speed at the start [m/s])."""
        if self.line is None:
            raise ConfigError("Simulation: line is required (e.g. railwear.track.line.straight_line(1000, 70/3.6))")
        vehicle = self.vehicle or manchester_benchmark_vehicle1()
        if self.pair is None:
            from railwear.contact.study import default_pair

            self.pair = default_pair()
        check_normal_model(self.normal_model)
        end = float(self.line.length if self.end is None else self.end)
        if not end > self.start:
            raise ConfigError(f"Simulation: end={end!r} m must lie beyond start={self.start!r} m")
        reach = vehicle.bogie_semi_spacing + vehicle.wheelbase_semi + 1.0
        pair = self._pair_on_line_rails(self.start - reach, end + reach, reach)
        table = self.table or contact_table_for(pair, self.normal_model, vehicle.youngs_modulus,
                                                vehicle.poisson_ratio)
        line_grid = sample_line(self.line, self.start - reach, end + reach)
        irr_grid = sample_irregularity(self.irregularity, self.start - reach, end + reach)
        model = pack(vehicle, table, line_grid, irr_grid, creep_model(self.creep_model))
        speed = float(self.line.speed(np.clip(self.start, 0.0, self.line.length)))
        if self.initial_state is None:
            x0 = rest_on_rails(geometric_initial_state(vehicle, self.line, self.start), vehicle, self.irregularity)
        else:
            x0 = np.array(self.initial_state, dtype=float)
            size = state_size(vehicle.model)
            if x0.shape != (size,):
                raise ConfigError(f"initial_state must have {size} values for the {vehicle.model} model, got "
                                  f"{x0.shape}")
        return model, x0, end, speed

    def _pair_on_line_rails(self, lo: float, hi: float, reach: float) -> WheelRailPair:
        """The pair on the rails of the stretch ``lo``..``hi`` [m] that the wheels run over (the car body's
        travel widened by ``reach`` [m]): the pair itself where the line names no rails of its own there;
        ConfigError across a change of rails, or for rails of the line that a given table cannot follow."""
        pair = self.pair
        if not getattr(self.line, "has_own_rails", False):
            return pair
        runs = self.line.rail_runs(pair.rail_right, pair.rail_left)
        lo, hi = max(lo, 0.0), min(hi, self.line.length)  # beyond its ends the line continues as it ends
        inside = [r for r in runs if r.end > lo and r.start < hi] or [runs[0] if hi <= 0.0 else runs[-1]]
        if len(inside) > 1:
            stretches = ", ".join(f"{r.start:g}..{r.end:g} m ({r.rail_right.name} / {r.rail_left.name})" for r in inside)
            change = inside[1]
            raise ConfigError(
                f"Simulation: the wheels run over {lo:g}..{hi:g} m of line {self.line.name!r}, across a change of "
                f"rails at s = {change.start:g} m (section {change.sections[0]}, "
                f"{self.line.sections[change.sections[0]].label}, right / left rail {change.rail_right.name} / "
                f"{change.rail_left.name}); one simulation runs on one set of rails: simulate the stretches "
                f"one by one (start and end, [simulation] start_m and end_m, with the car body {reach:g} m "
                f"clear of each change), or run the wear loop (MileagePrediction), which runs each rail set with "
                f"its own contact tables. The stretch runs on: {stretches}")
        run = inside[0]
        if same_points(run.rail_right, pair.rail_right) and same_points(run.rail_left, pair.rail_left):
            return pair
        if self.table is not None:
            raise ConfigError(f"Simulation: line {self.line.name!r} names its own rails at {lo:g}..{hi:g} m "
                              f"({run.rail_right.name} / {run.rail_left.name}), which a given table cannot follow; "
                              "give the pair instead of the table, or a line without rails of its own")
        return replace(pair, rail_right=run.rail_right, rail_left=run.rail_left)

    def run(self) -> SimulationResult:
        model, x0, end, speed = self.prepare()
        check_method(self.method)
        h = self.step or integration_step(model, speed, self.method)
        if not 0 < h <= 0.01:
            raise ConfigError(f"step={h!r} s is outside the allowed (0, 0.01] s")
        duration = (end - self.start) / max(speed, 1e-3) * 1.05 + 1.0
        n_steps = int(np.ceil(duration / h))
        record_every = max(1, int(round(self.record_interval / h)))
        n_out = n_steps // record_every + 3
        out_t = np.zeros(n_out)
        out_x = np.zeros((n_out, x0.size))
        out_d = np.zeros((n_out, N_WHEELS, L.N_DIAG))
        wall = time.perf_counter()
        status, n_rec, steps, substeps = run_kernel(self.method, x0, h, n_steps, record_every, model, end, speed,
                                                    out_t, out_x, out_d)
        wall = time.perf_counter() - wall
        ok = status in (L.STATUS_OK, L.STATUS_LINE_END)
        message = STATUS_MESSAGES[int(status)]
        result = SimulationResult(out_t[:n_rec], out_x[:n_rec], out_d[:n_rec], int(status), message, h, int(steps),
                                  wall, speed, self.start, end, success=ok, method=self.method,
                                  explicit_substeps=substeps)
        if n_rec >= 2:
            result.safety = running_safety(result.time, result.state, result.wheels,
                                           self.vehicle or manchester_benchmark_vehicle1(), self.line)
        if not ok:
            result.message = f"{message} at t = {out_t[n_rec - 1]:.3f} s, s = {out_x[n_rec - 1, S_INDEX]:.1f} m" + \
                self._culprit(result, model)
        return result

    @staticmethod
    def _culprit(result: SimulationResult, model: ModelArrays) -> str:
        """Which wheelset: the one with the largest lateral shift against its rails, or flange penetration."""
        last_x, last_w = result.state[-1], result.wheels[-1]
        shifts = [abs(last_x[wheelset_dof(w)] - last_x[track_dof(w, 0)]) for w in range(N_WHEELSETS)]
        pen = [last_w[2 * w: 2 * w + 2, L.D_PEN].max() for w in range(N_WHEELSETS)]
        w = int(np.argmax(pen)) if max(pen) > 0 else int(np.argmax(shifts))
        return f", wheelset {w} (lateral shift {last_x[wheelset_dof(w)] * 1e3:.1f} mm)"


def safety_table(safety: dict) -> Table:
    """The per-zone statistics of `railwear.dynamics.safety.running_safety` as a table: one row per section class, four columns
    (smallest, percentiles, largest) per quantity, and the limits where they apply (Nadal's not in curves
    below 250 m: EN 14363 sets none there)."""
    limits = safety["limits"]
    zones = list(safety["zones"])
    columns = [Column.from_header("section class [-]", zones)]
    keys = ["Y/Q 2m [-]", "track shift force 2m [N]", "wheel unloading [-]", "car body lateral acceleration [m/s^2]"]
    for key in keys:
        name, unit = key[:key.index(" [")], key[key.index("[") + 1:-1]
        for stat, label in (("smallest", "smallest"), ("p0.15", "0.15 % percentile"),
                            ("p99.85", "99.85 % percentile"), ("largest", "largest")):
            columns.append(Column(f"{name} {label}", unit,
                                  [safety["zones"][z].get(key, {}).get(stat) for z in zones]))
    columns.append(Column("Y/Q 2m limit", "-", [None if z == "curves R < 250 m" else limits["Y/Q 2m [-]"]
                                                for z in zones]))
    columns.append(Column("track shift force 2m limit", "N", [limits["track shift force 2m [N]"]] * len(zones)))
    quasi_static = "car body lateral acceleration quasi-static [m/s^2]"
    columns.append(Column("car body lateral acceleration quasi-static median", "m/s^2",
                          [safety["zones"][z].get(quasi_static, {}).get("median") for z in zones]))
    return Table("running_safety", "running-safety and track-loading quantities per section class, EN 14363:2016 "
                 "style (" + safety["method"] + ")", columns)
