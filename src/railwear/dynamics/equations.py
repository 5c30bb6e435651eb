"""Equations of motion of the vehicle-track model (the 30 coordinates, and the spatial model's nine
vertical ones), and their plain NumPy twin.

Every body is described relative to the local track centre line and tangent at its own position along
the line (the seed's coordinate system "adapted on the actual tangent to the theoretical centre line of
the track"); Y is lateral towards the right rail, yaw turns the nose towards +Y, curvature kappa > 0 for
curves to the right. Masses are diagonal in these coordinates (small angles).

Forces
------
* Suspension (seed, Fig. 1): force-displacement curve + linear damping per element. Deflections between
  bodies at different positions along a curve include the track's chord offset kappa X^2 / 2 and
  heading change kappa X, with kappa at the midpoint between the connection points.
* Pseudo-forces of the moving frame: -m (V^2 kappa - g sin theta) laterally (theta = cant angle) and
  -I V^2 dkappa/ds in yaw.
* Tread contact (seed: Kalker's linear theory, limited by friction): Hertz ellipse from the contact
  table's curvatures, f11 = G a b C11, f22 = G a b C22, f23 = G (ab)^1.5 C23 (Kalker 1990, Table E.3);
  creepages of a wheelset in a curve (Garg & Dukkipati 1984, ch. 5; with the curve terms of
  Wickens 2003, ch. 6):
      gx = [V (1 - kappa Y_c) + dx/dt - d psi' - r (V/r0 + beta')] / V
      gy = s_k (dy/dt - dy_rail/dt - V psi r/r0 + X_c Omega) / (V cos delta)
      phi = -sin(delta)/r + s_k (Omega / V) cos(delta),   Omega = psi' + V kappa,
  written per wheel in its mirrored local frame (s_k = +1 right, -1 left; lateral positive towards the
  field side), Fx = -f11 gx, Fy = -f22 gy - f23 phi, spin moment Mz = f23 gy (the f33 term is left out:
  C33 is not in the verified table; the skew coupling does no work, so the creep power stays
  -V (f11 gx^2 + f22 gy^2) <= 0). The resultant is saturated by Shen, Hedrick & Elkins (1983):
  F = mu N (u - u^2/3 + u^3/27) for u = |F_lin| / (mu N) < 3, else mu N.
* Flange contact (seed: "normal contact force derived from elastic deformation ... force components in
  the contact plane by sliding friction"): the table is built with tread support, so a negative flange
  gap is an elastic penetration p = -gap cos(delta_f); N_f = (p / chi)^(3/2) (Hertz's load-approach law,
  chi from the flange contact's curvatures); the sliding force mu_f N_f opposes the sliding velocity in
  the contact plane (regularised below 1 cm/s).
* Vertical wheel loads of the lateral model (the seed's recommendation): static share plus the
  quasi-static transfer m_total/4 * a_nc * h_cog / (2 b0) per wheelset from the cant deficiency a_nc;
  the spatial model's are dynamic (below). In both the tread normal force is what the flange's vertical
  force component leaves: N_t = (Q - V_flange) / cos(delta_t).
* Track: each rail under each wheel is a lateral mass on a spring and damper to ground; the rail's
  lateral position is the track mass displacement plus the irregularity at the wheel.

Spatial model
-------------
``Vehicle.model = "spatial"`` adds the vertical motion z (downwards), roll phi (right side down) and pitch
chi (nose up) of the car body and of both bogie frames (railwear.vehicle.layout: appended after s). They
are perturbations from the static equilibrium on level track; every body's roll is counted from the
design track plane at its own place. The forces (small angles; a point at (X, Y) and depth Z below a
body's centre of gravity moves vertically by z + Y phi - X chi and laterally by y - Z phi + X psi):

* gravity on each body, and the static preloads that carry it: M_c g / 4 in each secondary side spring,
  (M_b + M_c / 2) g / 4 in each axlebox spring;
* secondary vertical springs and dampers per bogie side at (+-a_c, +-D_S), anti-roll bar K_arb on the
  roll of the car body against each frame; the frame's roll seen from the car body includes the design
  cant's change between their places, so a transition's twist loads the springs;
* primary vertical springs and dampers per axlebox at (+-a_b, +-D_P). The wheelsets have no vertical
  coordinate: each follows its rails, its axleboxes on the line through the two rails' heights (the
  vertical irregularities z_R, z_L) plus the design cant's change from the bogie's centre;
* the vertical forces act in the rolled bodies, so each spring's force F has the roll lever Y - Z phi:
  the preloads' moments F Z phi are the gravitational (overturning) stiffness of the sprung bodies;
* the lateral springs act at their heights (secondary at h_s, primary at h_p above the rail): their
  deflections include -Z phi of each end, and their forces give roll moments -Z F_y; the primary
  longitudinal forces give the frames' pitch moments Z F_x;
* a spring sheared laterally by dy carries its vertical force F at two places dy apart: the couple F dy
  is taken back by the spring's end moments, half on each body it joins (as for a flexicoil spring with
  clamped ends), so that the internal forces have no net moment and a body's lateral shift on its
  suspension moves its weight towards the outer wheels (the lateral part of the roll coefficient).

The wheel loads follow from each wheelset's balance on its rails (its own roll inertia I_xx, equal to
I_zz for an axisymmetric wheelset, and its mass on the rails' accelerations V^2 z''):
    Q_R + Q_L = m_w (g - V^2 (z_R'' + z_L'') / 2) + F_R + F_L
    (Q_R - Q_L) b0 = h_p H_guidance - r0 m_w a_nc + D_P (F_R - F_L) - I_xx V^2 (z_R'' - z_L'') / (2 b0)
                     - (F_R + F_L) dy / 2
with F the axlebox forces, H_guidance the guidance's lateral force on the wheelset and dy the guidance's
lateral deflection (the end moment of its shear). These Q(t) are
the normal loads of the contact (load split, creep forces, flange) and so of the wear. Left out: the
wheelsets' own vertical compliance on the track (no vertical track masses; the rails are rigid
vertically), the car body's torsional flexibility (rigid: the twist unloading is an upper bound), gravity
tilted by the irregularities' cross level, and the design cant's effect on the vertical direction
(cos theta = 1). Parameters: the Manchester benchmark vehicle 1 (Iwnicki 1998;
data/reference/manchester_benchmark_vehicle1.csv). The Rosenbrock Jacobian gets the frames' constant
vertical blocks (``_kernels.frame_vertical_jacobian``); the car body's vertical motion is slow and left
to the explicit stages.

Gauge change: each wheel's contact is looked up at its own relative shift y_w - y_rail,k. The table's
contacts come from a rigid solve at nominal gauge, so with a gauge change the two sides are evaluated
at slightly different wheelset positions; the roll that couples them is that of the nominal gauge. This
is exact for the per-side geometry and approximate (second order) for the roll coupling; the tests
compare it with a direct contact search at the changed gauge.

References
----------
V.K. Garg, R.V. Dukkipati, Dynamics of Railway Vehicle Systems, Academic Press 1984.
A.H. Wickens, Fundamentals of Rail Vehicle Dynamics, Swets & Zeitlinger 2003.
Z.Y. Shen, J.K. Hedrick, J.A. Elkins, "A comparison of alternative creep force models for rail vehicle
dynamic analysis", Vehicle System Dynamics 12 (1983) 79-83.
J.J. Kalker, Three-dimensional elastic bodies in rolling contact, Kluwer 1990.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from railwear.contact import kalker
from railwear.contact import layout as CL
from railwear.contact.creep import (CREEP_MODELS, DEFAULT_CREEP_MODEL, MAX_CREEP_PARAMETERS, creep_model,
                                    kalker_linear)
from railwear.contact.table import ContactTable
from railwear.dynamics import _kernels as K
from railwear.dynamics import layout as L
from railwear.errors import ConfigError
from railwear.vehicle import layout as VL
from railwear.vehicle.model import Vehicle
from railwear.vehicle.suspension import MAX_CURVE_POINTS, ForceCurve

#: Half the lateral distance between the rails' load points used for load transfer [m] (1500 mm / 2).
LOAD_TRANSFER_HALF_SPACING = 0.75
#: Flange penetration at which a wheel counts as climbing the flange [m]: far beyond any elastic
#: approach of a loaded flange contact (about 0.1 mm at 100 kN).
FLANGE_CLIMB_PENETRATION = 2e-3
#: Sliding speed below which flange friction is regularised [m/s].
SLIDING_REGULARISATION = 0.01
GRAVITY = 9.81


@dataclass(eq=False)
class ModelArrays:
    """Everything the compiled kernels need, as plain arrays."""

    P: np.ndarray
    curve_x: np.ndarray
    curve_f: np.ndarray
    curve_n: np.ndarray
    values: np.ndarray
    patch: np.ndarray
    dyn: np.ndarray
    trig: np.ndarray
    line: np.ndarray
    irregularity: np.ndarray
    #: the patch curves [wheelset, i_psi, i_y, side, region, level, quantity] of a kik_piotrowski table
    levels: np.ndarray | None = None
    #: the tables' strips [wheelset, i_psi, i_y, side, region(, strip)] (kik_piotrowski; the wear kernels')
    strip_start: np.ndarray | None = None
    strip_separation: np.ndarray | None = None
    #: the tables' virtual penetration epsilon [-] (kik_piotrowski)
    virtual_penetration: float = 0.0

    def args(self):
        """Arguments of the compiled kernels after the state (compact table)."""
        return (self.P, self.curve_x, self.curve_f, self.curve_n, self.dyn, self.line, self.irregularity)


def kalker_grid(poisson_ratio: float) -> np.ndarray:
    """Kalker's C11, C22, C23 [-] on the right-hand side's grid of ln(a/b), shape (N_KALKER_POINTS, 3)."""
    ratio = np.exp(np.linspace(-L.KALKER_LN_RATIO, L.KALKER_LN_RATIO, L.N_KALKER_POINTS))
    return np.stack(kalker.coefficients(np.clip(ratio, 0.1, 10.0), poisson_ratio), axis=-1)


def compact_table(values: np.ndarray, patch: np.ndarray, levels: np.ndarray | None = None) -> np.ndarray:
    """The N_DYN quantities per wheel that the compiled right-hand side interpolates, contiguous.

    Built column by column from :data:`railwear.dynamics.layout.DYN_COLUMNS` (which names each column's
    source in the table's ``values`` or ``patch`` array): angles are stored as cosine and sine so the
    step loop needs no trigonometry, and only what the equations use is kept, so one lookup per wheel
    moves 23 numbers instead of 34.
    """
    sources = {"values": values, "patch": patch}
    transforms = {None: lambda a: a, "cos": np.cos, "sin": np.sin}
    cols = [transforms[transform](sources[source][..., region, index])
            for _, source, region, index, transform in L.DYN_COLUMNS]
    if levels is not None:  # the patch curves [..., region, level, quantity] -> LEVEL0 + (region, quantity, level)
        cols += [levels[..., region, level, quantity] for region in range(CL.N_REGIONS)
                 for quantity in range(CL.N_LEVEL_QUANTITIES) for level in range(CL.N_APPROACH_LEVELS)]
    return np.ascontiguousarray(np.stack(cols, axis=-1))


def _curve_rows(vehicle: Vehicle):
    curves: list[ForceCurve] = ([e.curve for e in vehicle.primary_longitudinal]
                                + [e.curve for e in vehicle.primary_lateral]
                                + [vehicle.secondary_lateral.curve, vehicle.secondary_longitudinal.curve,
                                   vehicle.lateral_bump_stop])
    cx = np.zeros((L.N_CURVES, MAX_CURVE_POINTS))
    cf = np.zeros_like(cx)
    cn = np.zeros(L.N_CURVES, dtype=np.int64)
    for row, c in enumerate(curves):
        n = len(c.deflection)
        cx[row, :n] = c.deflection
        cf[row, :n] = c.force
        cn[row] = n
    return cx, cf, cn


def pack(vehicle: Vehicle, table, line_grid: tuple, irregularity_grid: tuple,
         creep: str = DEFAULT_CREEP_MODEL) -> ModelArrays:
    """Pack a vehicle, its contact table(s), a sampled line and irregularities for the kernels.

    Parameters
    ----------
    table : ContactTable or sequence of 4 ContactTable
        One table for all wheelsets, or one per wheelset (front to rear) when their wheels differ; all
        on the same grid.
    line_grid : (s0 [m], ds [m], array (4, n))
        Curvature [1/m], dcurvature/ds [1/m^2], sin of the cant angle (D / b) [-], speed [m/s] on a
        uniform grid.
    irregularity_grid : (s0 [m], ds [m], array (2, n))
        Right and left lateral rail irregularities [m] on a uniform grid.
    creep : str or CreepModel
        The tread's creep model (:data:`railwear.contact.creep.CREEP_MODELS`).
    """
    P = np.full(L.N_PARAMS, np.nan)  # NaN until set: tests check that every parameter is filled
    P[L.M_C], P[L.I_C] = vehicle.car_body_mass, vehicle.car_body_yaw_inertia
    P[L.M_B], P[L.I_B] = vehicle.bogie_mass, vehicle.bogie_yaw_inertia
    P[L.M_W], P[L.I_WZ], P[L.I_WY] = vehicle.wheelset_mass, vehicle.wheelset_yaw_inertia, vehicle.wheelset_spin_inertia
    P[L.A_C], P[L.A_B] = vehicle.bogie_semi_spacing, vehicle.wheelbase_semi
    P[L.D_P], P[L.D_S], P[L.R0] = vehicle.primary_semi_spacing, vehicle.secondary_semi_spacing, vehicle.wheel_radius
    P[L.C_PX0:L.C_PX0 + 8] = [e.damping for e in vehicle.primary_longitudinal]
    P[L.C_PY0:L.C_PY0 + 8] = [e.damping for e in vehicle.primary_lateral]
    P[L.C_SY], P[L.C_SX] = vehicle.secondary_lateral.damping, vehicle.secondary_longitudinal.damping
    P[L.K_YAW], P[L.C_YAW] = vehicle.secondary_yaw_stiffness, vehicle.yaw_damping
    P[L.M_T], P[L.K_T], P[L.C_T] = vehicle.track.mass, vehicle.track.stiffness, vehicle.track.damping
    P[L.MU], P[L.MU_F] = vehicle.friction_coefficient, vehicle.flange_friction_coefficient
    P[L.E_MOD], P[L.NU] = vehicle.youngs_modulus, vehicle.poisson_ratio
    P[L.G_MOD] = vehicle.youngs_modulus / (2.0 * (1.0 + vehicle.poisson_ratio))
    P[L.Q0], P[L.H_COG], P[L.B0] = vehicle.static_wheel_load, vehicle.cog_height, LOAD_TRANSFER_HALF_SPACING
    tables = [table] * 4 if isinstance(table, ContactTable) else list(table)
    if len(tables) != 4:
        raise ConfigError(f"give one contact table or four (one per wheelset), got {len(tables)}")
    first = tables[0]
    for t in tables[1:]:
        if t.values.shape != first.values.shape or not np.allclose(t.y_grid, first.y_grid) \
                or not np.allclose(t.psi_grid, first.psi_grid):
            raise ConfigError("the wheelsets' contact tables must share one (psi, y) grid")
    P[L.TAB_Y0], P[L.TAB_DY] = first.y_grid[0], first._dy
    P[L.TAB_PSI0], P[L.TAB_DPSI] = first.psi_grid[0], first._dpsi
    P[L.LINE_S0], P[L.LINE_DS] = line_grid[0], line_grid[1]
    P[L.IRR_S0], P[L.IRR_DS] = irregularity_grid[0], irregularity_grid[1]
    P[L.V_REG], P[L.CLIMB_LIMIT], P[L.GRAVITY] = SLIDING_REGULARISATION, FLANGE_CLIMB_PENETRATION, GRAVITY
    P[L.TOTAL_MASS] = vehicle.total_mass
    # the spatial model's vertical parameters; 0 where a lateral vehicle has none (the lateral model does
    # not read them)
    for index, value in ((L.I_CX, vehicle.car_body_roll_inertia), (L.I_CY, vehicle.car_body_pitch_inertia),
                         (L.I_BX, vehicle.bogie_roll_inertia), (L.I_BY, vehicle.bogie_pitch_inertia),
                         (L.K_PZ, vehicle.primary_vertical_stiffness), (L.C_PZ, vehicle.primary_vertical_damping),
                         (L.K_SZ, vehicle.secondary_vertical_stiffness),
                         (L.C_SZ, vehicle.secondary_vertical_damping), (L.K_ARB, vehicle.anti_roll_stiffness),
                         (L.H_S, vehicle.secondary_height)):
        P[index] = 0.0 if value is None else float(value)
    P[L.H_C], P[L.H_BF], P[L.H_P] = vehicle.car_body_cog_height, vehicle.bogie_cog_height, vehicle.primary_spring_height
    creep = creep_model(creep, "creep model")
    P[L.CREEP_MODEL] = creep.kernel_id
    P[L.CREEP_PARAM0:L.CREEP_PARAM0 + MAX_CREEP_PARAMETERS] = creep.parameter_array()
    models = {t.normal_model for t in tables}
    if len(models) != 1:
        raise ConfigError(f"the wheelsets' contact tables must share one normal model, got {sorted(models)}")
    normal_model = models.pop()
    P[L.NORMAL_MODEL] = CL.NORMAL_MODELS.index(normal_model)
    P[L.KALKER0:L.KALKER0 + 3 * L.N_KALKER_POINTS] = kalker_grid(vehicle.poisson_ratio).ravel()
    cx, cf, cn = _curve_rows(vehicle)
    cache: dict = {}
    for t in tables:  # the same table object for several wheelsets is processed once
        if id(t) not in cache:
            cache[id(t)] = (t.values, t.patch_coefficients(vehicle.youngs_modulus, vehicle.poisson_ratio))
    values = np.ascontiguousarray(np.stack([cache[id(t)][0] for t in tables]))
    patch = np.ascontiguousarray(np.stack([cache[id(t)][1] for t in tables]))
    angle = values[..., CL.Q_ANGLE]
    trig = np.ascontiguousarray(np.stack([np.cos(angle), np.sin(angle)], axis=-1))
    levels = None
    if normal_model == "kik_piotrowski":
        for t in tables:
            if t.patch_levels is None:
                raise ConfigError("a kik_piotrowski contact table without patch curves: rebuild it with "
                                  "ContactTable.build(..., normal_model='kik_piotrowski')")
        levels = np.ascontiguousarray(np.stack([t.patch_levels for t in tables]))
        strip_start = np.ascontiguousarray(np.stack([t.strip_start for t in tables]))
        strip_separation = np.ascontiguousarray(np.stack([t.strip_separation for t in tables]))
        from railwear.contact.kik_piotrowski import VIRTUAL_PENETRATION

        epsilon = {float(t.provenance.get("virtual_penetration", VIRTUAL_PENETRATION)) for t in tables}
        if len(epsilon) != 1:
            raise ConfigError(f"the wheelsets' kik_piotrowski tables must share one virtual penetration, got "
                              f"{sorted(epsilon)}")
        return ModelArrays(P, cx, cf, cn, values, patch, compact_table(values, patch, levels), trig,
                           np.ascontiguousarray(line_grid[2], dtype=float),
                           np.ascontiguousarray(irregularity_grid[2], dtype=float), levels, strip_start,
                           strip_separation, epsilon.pop())
    return ModelArrays(P, cx, cf, cn, values, patch, compact_table(values, patch, levels), trig,
                       np.ascontiguousarray(line_grid[2], dtype=float),
                       np.ascontiguousarray(irregularity_grid[2], dtype=float), levels)


# --------------------------------------------------------------------------- NumPy twin

def _bilinear(arr, P, y, psi, side):
    """All quantities of one wheel at (y, psi) by bilinear interpolation (NumPy), or None outside.

    ``arr`` is one wheelset's table [i_psi, i_y, side, ...]."""
    ny, npsi = arr.shape[1], arr.shape[0]
    ty = (y - P[L.TAB_Y0]) / P[L.TAB_DY]
    tp = (psi - P[L.TAB_PSI0]) / P[L.TAB_DPSI] if npsi > 1 else 0.0
    if not (0 <= ty <= ny - 1 and 0 <= tp <= npsi - 1):
        return None
    iy, ip = min(int(ty), ny - 2), min(int(tp), max(npsi - 2, 0))
    fy, fp = ty - iy, tp - ip
    ip1 = ip + 1 if npsi > 1 else ip
    return ((1 - fy) * (1 - fp) * arr[ip, iy, side] + fy * (1 - fp) * arr[ip, iy + 1, side]
            + (1 - fy) * fp * arr[ip1, iy, side] + fy * fp * arr[ip1, iy + 1, side])


def _level_np(levels: np.ndarray, approach: float, exponent: float) -> float:
    """A patch-curve quantity at ``approach`` [m] from its values at the tabulated approaches (twin of
    ``_kernels.level_value``, written as a power law per segment): ``levels`` holds ln(quantity)."""
    if not approach > 0:
        return 0.0
    u = np.log2(approach / CL.APPROACH_LEVEL0)
    top = CL.N_APPROACH_LEVELS - 1
    if u <= 0:
        return float(np.exp(levels[0] + exponent * np.log(2.0) * u))
    i = min(int(u), top - 1)
    return float(np.exp(levels[i] + (levels[i + 1] - levels[i]) * (u - i)))


def _level_slope_np(levels: np.ndarray, approach: float, exponent: float) -> float:
    """d ln(quantity) / d ln(approach) [-] of :func:`_level_np` at ``approach`` [m] (twin of
    ``_kernels.level_slope``)."""
    u = np.log2(approach / CL.APPROACH_LEVEL0)
    if u <= 0:
        return exponent
    i = min(int(u), CL.N_APPROACH_LEVELS - 2)
    return float((levels[i + 1] - levels[i]) / np.log(2.0))


def load_split_numpy(levels: np.ndarray, load: float, cos_t: float, gap_f: float, cos_f: float,
                     vertical_f: float) -> tuple:
    """Twin of ``_kernels.load_split`` by Brent's method: (N_t [N], N_f [N], tread approach [m], flange
    approach [m], vertical approach [m]) with N_t cos(gamma_t) + N_f ``vertical_f`` = ``load`` and one rigid vertical approach;
    ``levels`` [region, level, quantity] are the wheel's patch curves."""
    from scipy.optimize import brentq

    if not load > 0:
        return 0.0, 0.0, 0.0, 0.0, 0.0
    e_n = CL.LEVEL_EXPONENTS[CL.LV_N]
    tread = lambda dv: _level_np(levels[CL.TREAD, :, CL.LV_N], dv * cos_t, e_n)  # noqa: E731 (0 for dv <= 0)
    flange = lambda dv: (_level_np(levels[CL.FLANGE, :, CL.LV_N], (dv - gap_f) * cos_f, e_n)  # noqa: E731
                         if dv > gap_f else 0.0)
    hi = brentq(lambda dv: tread(dv) * cos_t - load, 1e-12, 1.0, xtol=1e-18, rtol=1e-15)
    if levels[CL.FLANGE, 0, CL.LV_N] <= 0.5 * CL.NO_PATCH_LOG or hi <= gap_f:
        return load / cos_t, 0.0, hi * cos_t, 0.0, hi
    # between gap_f and 0 the tread has lifted and the flange alone carries
    dv = brentq(lambda dv: tread(dv) * cos_t + flange(dv) * vertical_f - load, gap_f, hi, xtol=1e-18, rtol=1e-15)
    n_f = flange(dv)
    if dv <= 0:
        return 0.0, load / vertical_f, 0.0, (dv - gap_f) * cos_f, dv
    return (load - n_f * vertical_f) / cos_t, n_f, dv * cos_t, (dv - gap_f) * cos_f if dv > gap_f else 0.0, dv


def _curve_np(m: ModelArrays, row, x):
    n = m.curve_n[row]
    from railwear.vehicle.suspension import curve_force

    return float(curve_force(m.curve_x[row, :n], m.curve_f[row, :n], np.asarray(x)))


def creep_secant_numpy(model, inputs, force, linear) -> float:
    """Twin of ``_kernels.creep_secant``: |F| / |F_lin| of the creep ``model`` (a NumPy creep function)
    against Kalker's linear force, or below the floor (the linear force of a longitudinal creepage of
    JACOBIAN_CREEPAGE_FLOOR) the same ratio at that creepage. ``inputs`` are the model's arguments,
    ``force`` its (Fx, Fy) [N] at them and ``linear`` (f11, f22 [N], f23 [N m]); ``model`` is a
    callable with the arguments of :meth:`railwear.contact.creep.CreepModel.forces`."""
    a, b, n, gx, gy, phi, *rest = inputs
    f11, f22, f23 = linear
    f_lin = float(np.hypot(-f11 * gx, -f22 * gy - f23 * phi))
    floor = f11 * K.JACOBIAN_CREEPAGE_FLOOR
    if not floor > 0:
        return 0.0
    if f_lin >= floor:
        return float(np.hypot(*force)) / f_lin
    sx, sy, _ = model(a, b, n, K.JACOBIAN_CREEPAGE_FLOOR, 0.0, 0.0, *rest)
    return float(np.hypot(sx, sy)) / floor


def _bound_creep_model(P: np.ndarray):
    """The NumPy ``forces`` of the creep model that ``P`` names, bound to the parameters ``P`` holds."""
    model = next(c for c in CREEP_MODELS.values() if c.kernel_id == P[L.CREEP_MODEL])
    values = P[L.CREEP_PARAM0:L.CREEP_PARAM0 + len(model.parameters)]
    return model.with_parameters(**dict(zip((p.name for p in model.parameters), values))).forces


def generalised_masses(P: np.ndarray) -> np.ndarray:
    """Mass [kg] or inertia [kg m^2] of each of the 30 coordinates (diagonal mass matrix)."""
    masses = np.empty(VL.N_DOF)
    masses[[VL.CAR_Y, VL.CAR_PSI]] = P[L.M_C], P[L.I_C]
    for j in range(VL.N_BOGIES):
        masses[VL.bogie_dof(j) + np.arange(VL.BOGIE_STRIDE)] = P[L.M_B], P[L.I_B]
    for w in range(VL.N_WHEELSETS):
        masses[VL.wheelset_dof(w) + np.array([VL.WS_Y, VL.WS_PSI, VL.WS_SPIN, VL.WS_X])] = \
            P[L.M_W], P[L.I_WZ], P[L.I_WY], P[L.M_W]
    masses[VL.TRACK0:] = P[L.M_T]
    return masses


def rhs_numpy(x: np.ndarray, m: ModelArrays, jacobian: bool = False):
    """Readable twin of the compiled right-hand side: returns (dx, diag, status), and with ``jacobian``
    also the per-wheel inputs of the Rosenbrock Jacobian (8, N_JAC) (see ``_kernels.J_*``)."""
    P = m.P
    creep = _bound_creep_model(P)
    n = VL.N_DOF
    q, v, s_c = x[:n], x[n:2 * n], x[VL.S_INDEX]
    grid = lambda row, s: float(np.interp(s, P[L.LINE_S0] + P[L.LINE_DS] * np.arange(m.line.shape[1]),  # noqa: E731
                                          m.line[row]))
    V = grid(L.L_SPEED, s_c)
    g = P[L.GRAVITY]
    force = np.zeros(n)
    diag = np.zeros((8, L.N_DIAG))
    jac = np.zeros((8, L.N_JAC))
    status = 0
    body_x = np.array([0.0, P[L.A_C], -P[L.A_C]])
    spatial = x.size >= VL.N_STATE_SPATIAL
    if spatial:
        zq = x[VL.VERTICAL0:VL.VERTICAL0 + VL.N_VERTICAL].reshape(3, 3)  # [body, (z, roll, pitch)]
        zv = x[VL.VERTICAL_RATE0:VL.VERTICAL_RATE0 + VL.N_VERTICAL].reshape(3, 3)
        vertical, box_force, secondary_load = _vertical_forces_numpy(zq, zv, m, s_c, V)
    # heights of the suspension below the bodies' centres of gravity [m] (0 in the lateral model)
    below_c = P[L.H_C] - P[L.H_S] if spatial else 0.0
    below_b_s = P[L.H_BF] - P[L.H_S] if spatial else 0.0
    below_b_p = P[L.H_BF] - P[L.H_P] if spatial else 0.0
    roll = zq[:, 1] if spatial else np.zeros(3)
    roll_rate = zv[:, 1] if spatial else np.zeros(3)
    # secondary suspension
    for j in range(2):
        X = body_x[1 + j]
        km = grid(L.L_KAPPA, s_c + X / 2)
        iy, ip = VL.bogie_dof(j), VL.bogie_dof(j) + 1
        # the lateral spring's ends: below the car body's centre of gravity, above the frame's
        deflection = (km * X**2 / 2 + q[iy] - below_b_s * roll[1 + j]) - (q[0] + X * q[1] - below_c * roll[0])
        rate = (v[iy] - below_b_s * roll_rate[1 + j]) - (v[0] + X * v[1] - below_c * roll_rate[0])
        relative_yaw, yaw_rate = q[ip] + km * X - q[1], v[ip] - v[1]
        lateral = (_curve_np(m, L.CURVE_SY, deflection) + P[L.C_SY] * rate
                   + _curve_np(m, L.CURVE_BUMP, deflection))
        force[[iy, 0, 1]] += [-lateral, lateral, lateral * X]
        if spatial:  # roll moments M_x = -Z F_y of the lateral force at its depth Z below each centre
            vertical[0, 1] -= below_c * lateral
            vertical[1 + j, 1] += below_b_s * lateral
            # end moments of the sheared springs: their vertical load's couple over the shear, half each
            vertical[[0, 1 + j], 1] -= 0.5 * secondary_load[j] * deflection
        arms = np.array([P[L.D_S], -P[L.D_S]])
        longitudinal = np.array([_curve_np(m, L.CURVE_SX, -Y * relative_yaw) for Y in arms]) \
            + P[L.C_SX] * (-arms * yaw_rate)
        torque = (P[L.K_YAW] * relative_yaw + 2 * P[L.C_YAW] * P[L.D_S] ** 2 * yaw_rate
                  - np.sum(longitudinal * arms))
        force[[ip, 1]] += [-torque, torque]
    # wheelsets
    for w in range(VL.N_WHEELSETS):
        j = w // 2
        Xb, Xw = body_x[1 + j], (P[L.A_B] if w % 2 == 0 else -P[L.A_B])
        iyb, ipb = VL.bogie_dof(j), VL.bogie_dof(j) + 1
        iy, ip, ib, ix = VL.wheelset_dof(w) + np.array([VL.WS_Y, VL.WS_PSI, VL.WS_SPIN, VL.WS_X])
        km = grid(L.L_KAPPA, s_c + Xb + Xw / 2)
        # the guidance's end on the frame lies below_b_p below the frame's centre of gravity
        deflection = km * Xw**2 / 2 + q[iy] - (q[iyb] + Xw * q[ipb] - below_b_p * roll[1 + j])
        rate = v[iy] - (v[iyb] + Xw * v[ipb] - below_b_p * roll_rate[1 + j])
        relative_yaw, yaw_rate = q[ip] + km * Xw - q[ipb], v[ip] - v[ipb]
        guidance_on_axle = 0.0
        for side, Y in ((0, P[L.D_P]), (1, -P[L.D_P])):
            k = 2 * w + side
            lateral = _curve_np(m, L.CURVE_PY0 + k, deflection) + P[L.C_PY0 + k] * rate
            force[[iy, iyb, ipb]] += [-lateral, lateral, lateral * Xw]
            guidance_on_axle -= lateral
            longitudinal = (_curve_np(m, L.CURVE_PX0 + k, q[ix] - Y * relative_yaw)
                            + P[L.C_PX0 + k] * (v[ix] - Y * yaw_rate))
            force[[ix, ip, ipb]] += [-longitudinal, longitudinal * Y, -longitudinal * Y]
            if spatial:  # the frame's roll (M_x = -Z F_y) and pitch (M_y = Z F_x) from its guidance forces
                vertical[1 + j, 1] -= below_b_p * lateral
                vertical[1 + j, 2] += below_b_p * longitudinal
        s_w = s_c + Xb + Xw
        kappa, theta = grid(L.L_KAPPA, s_w), grid(L.L_CANT, s_w)
        a_nc = V**2 * kappa - g * theta
        transfer = P[L.TOTAL_MASS] / 4 * a_nc * P[L.H_COG] / (2 * P[L.B0])
        if spatial:
            # the wheelset on its rails: vertical balance with its acceleration V^2 z'', roll balance about
            # the rails with the axlebox forces at +-D_P, the guidance force at the primary's height, its
            # pseudo-force at the axle and its roll inertia (I_xx = I_zz, axisymmetric)
            f_r, f_l = box_force[w]
            end_moment = 0.5 * (f_r + f_l) * deflection  # the guidance's, as the secondary's
            vertical[1 + j, 1] -= end_moment
            zz_r, zz_l = _rail_row_np(m, L.IRR_ZZ_RIGHT, s_w)[0], _rail_row_np(m, L.IRR_ZZ_LEFT, s_w)[0]
            accel, roll_accel = V**2 * (zz_r + zz_l) / 2, V**2 * (zz_r - zz_l) / (2 * P[L.B0])
            loads = 0.5 * (P[L.M_W] * (g - accel) + f_r + f_l) + np.array([1.0, -1.0]) * 0.5 * (
                P[L.H_P] * guidance_on_axle - P[L.R0] * P[L.M_W] * a_nc + P[L.D_P] * (f_r - f_l)
                - P[L.I_WZ] * roll_accel - end_moment) / P[L.B0]
        else:
            loads = P[L.Q0] - np.array([1.0, -1.0]) * transfer
        omega = v[ip] + V * kappa
        for side in range(2):
            sk, k, it = (1.0 if side == 0 else -1.0), 2 * w + side, VL.track_dof(w, side)
            y_irregularity, irregularity_slope = _rail_row_np(m, side, s_w)
            y_rail = q[it] + y_irregularity
            y_rail_rate = v[it] + V * irregularity_slope
            y_rel = q[iy] - y_rail
            c = _bilinear(m.values[w], P, y_rel, q[ip], side)
            if c is None:
                status = L.STATUS_OUTSIDE_TABLE
                jac[k, L.J_PEN] = 1.0
                continue
            pc = _bilinear(m.patch[w], P, y_rel, q[ip], side)
            # contact angles enter through their tabulated cosine and sine (as in the compiled kernel)
            (cos_t, sin_t), (cos_f, sin_f) = _bilinear(m.trig[w], P, y_rel, q[ip], side)
            tread, flange = c[0], c[1]
            load = loads[side]
            kik_piotrowski = P[L.NORMAL_MODEL] == CL.KIK_PIOTROWSKI
            # flange: its normal gap, and the vertical lowering that closes it
            penetration = -flange[CL.Q_NORMAL_GAP]
            gap_f = flange[CL.Q_NORMAL_GAP] / max(cos_f, K.MIN_FLANGE_COS)
            n_f, f_flange, sliding, b_f, a_f = 0.0, np.zeros(2), 0.0, 0.0, 0.0
            flange_stiffness = flange_damping = 0.0  # of the flange's lateral force, for the Jacobian
            if kik_piotrowski:
                lv = _bilinear(m.levels[w], P, y_rel, q[ip], side)
                slip = np.array([
                    V * (1 - kappa * (flange[CL.Q_Y] + y_rail)) + v[ix] - (flange[CL.Q_Y] - y_rel) * v[ip]
                    - flange[CL.Q_RADIUS] * (V / P[L.R0] + v[ib]),
                    sk * (v[iy] - y_rail_rate - V * q[ip] * flange[CL.Q_RADIUS] / P[L.R0] + flange[CL.Q_X] * omega)
                    * cos_f])
                regularised = np.sqrt(slip @ slip + P[L.V_REG] ** 2)
                vertical_per_n = max(cos_f - P[L.MU_F] * slip[1] / regularised * sin_f, 0.1 * cos_f)
                n_t, n_f, approach_t, approach_f, lowered = load_split_numpy(lv, load, cos_t, gap_f, cos_f,
                                                                             vertical_per_n)
                penetration = (lowered - gap_f) * cos_f  # of the rigid wheel lowered by dv
                if n_f > 0:
                    sliding = np.hypot(*slip)
                    f_flange = -P[L.MU_F] * n_f * slip / regularised
                    flange_damping = _friction_damping_np(P, n_f, cos_f, slip[1], regularised)
                    if n_t > 0:  # the two patches' vertical stiffnesses in series
                        e_n = CL.LEVEL_EXPONENTS[CL.LV_N]
                        s_t = _level_slope_np(lv[CL.TREAD, :, CL.LV_N], approach_t, e_n) * n_t / lowered
                        s_f = _level_slope_np(lv[CL.FLANGE, :, CL.LV_N], approach_f, e_n) * n_f / (lowered - gap_f)
                        flange_stiffness = (sin_f**2 / max(cos_f, K.MIN_FLANGE_COS)
                                            * s_f * s_t * cos_t / (s_t * cos_t + s_f * vertical_per_n))
                    a_f = _level_np(lv[CL.FLANGE, :, CL.LV_A], approach_f, CL.LEVEL_EXPONENTS[CL.LV_A])
                    b_f = _level_np(lv[CL.FLANGE, :, CL.LV_B], approach_f, CL.LEVEL_EXPONENTS[CL.LV_B])
                    if penetration > P[L.CLIMB_LIMIT]:
                        status = L.STATUS_FLANGE_CLIMB
            elif penetration > 0:
                n_f = (penetration / pc[1, CL.P_CHI]) ** 1.5
                slip = np.array([
                    V * (1 - kappa * (flange[CL.Q_Y] + y_rail)) + v[ix] - (flange[CL.Q_Y] - y_rel) * v[ip]
                    - flange[CL.Q_RADIUS] * (V / P[L.R0] + v[ib]),
                    sk * (v[iy] - y_rail_rate - V * q[ip] * flange[CL.Q_RADIUS] / P[L.R0] + flange[CL.Q_X] * omega)
                    * cos_f])
                sliding = np.hypot(*slip)
                f_flange = -P[L.MU_F] * n_f * slip / np.sqrt(sliding**2 + P[L.V_REG] ** 2)
                flange_stiffness = 1.5 * n_f / penetration * sin_f**2
                flange_damping = _friction_damping_np(P, n_f, cos_f, slip[1], np.sqrt(sliding**2 + P[L.V_REG] ** 2))
                c_f = (3 * n_f * (1 - P[L.NU] ** 2) / (2 * P[L.E_MOD] * pc[1, CL.P_AB])) ** (1 / 3)
                b_f, a_f = pc[1, CL.P_N] * c_f, pc[1, CL.P_M] * c_f
                if penetration > P[L.CLIMB_LIMIT]:
                    status = L.STATUS_FLANGE_CLIMB
            horizontal_f = f_flange[1] * cos_f - n_f * sin_f
            vertical_f = f_flange[1] * sin_f + n_f * cos_f
            # tread
            r_t = tread[CL.Q_RADIUS]
            if kik_piotrowski:
                a = _level_np(lv[CL.TREAD, :, CL.LV_A], approach_t, CL.LEVEL_EXPONENTS[CL.LV_A])
                b = _level_np(lv[CL.TREAD, :, CL.LV_B], approach_t, CL.LEVEL_EXPONENTS[CL.LV_B])
                kalker = (0.0, 0.0, 0.0)
                if approach_t > 0:  # 0: the tread has lifted, the flange carries the wheel
                    grid_ln = np.linspace(-L.KALKER_LN_RATIO, L.KALKER_LN_RATIO, L.N_KALKER_POINTS)
                    table = P[L.KALKER0:L.KALKER0 + 3 * L.N_KALKER_POINTS].reshape(-1, 3)
                    kalker = tuple(float(np.interp(np.log(a / b), grid_ln, table[:, i])) for i in range(3))
            else:
                n_t = max((load - vertical_f) / cos_t, 0.0)
                scale = (3 * n_t * (1 - P[L.NU] ** 2) / (2 * P[L.E_MOD] * pc[0, CL.P_AB])) ** (1 / 3)
                a, b = pc[0, CL.P_M] * scale, pc[0, CL.P_N] * scale
                kalker = (pc[0, CL.P_C11], pc[0, CL.P_C22], pc[0, CL.P_C23])
                approach_t = pc[0, CL.P_CHI] * n_t ** (2 / 3)
                approach_f = max(penetration, 0.0)
            lever = tread[CL.Q_Y] - y_rel
            gx = (V * (1 - kappa * (tread[CL.Q_Y] + y_rail)) + v[ix] - lever * v[ip]
                  - r_t * (V / P[L.R0] + v[ib])) / V
            gy = sk * (v[iy] - y_rail_rate - V * q[ip] * r_t / P[L.R0] + tread[CL.Q_X] * omega) / (V * cos_t)
            phi = -sin_t / r_t + sk * omega / V * cos_t
            model = creep
            fx, fy, mz = (float(f) for f in model(a, b, n_t, gx, gy, phi, P[L.MU], P[L.G_MOD], *kalker, V))
            # the Jacobian: Kalker's linear damping times the model's secant
            f11, f22, f23 = (float(f) for f in kalker_linear(a, b, P[L.G_MOD], *kalker))
            eps_jac = creep_secant_numpy(model, (a, b, n_t, gx, gy, phi, P[L.MU], P[L.G_MOD]) + kalker + (V,), (fx, fy),
                                         (f11, f22, f23))
            jac[k] = (eps_jac * f11 / V, eps_jac * f22 / V, eps_jac * f23 / V, lever, r_t, tread[CL.Q_X], cos_t,
                      penetration, flange_stiffness, flange_damping)
            horizontal_t = fy * cos_t - n_t * sin_t
            lateral = sk * (horizontal_t + horizontal_f)
            force[iy] += lateral
            force[ix] += fx + f_flange[0]
            force[ip] += (-lever * fx - (flange[CL.Q_Y] - y_rel) * f_flange[0] + tread[CL.Q_X] * sk * horizontal_t
                          + flange[CL.Q_X] * sk * horizontal_f + sk * mz * cos_t)
            force[ib] += -r_t * fx - flange[CL.Q_RADIUS] * f_flange[0]
            force[it] += -lateral - P[L.K_T] * q[it] - P[L.C_T] * v[it]
            diag[k] = (n_t, fx, fy, gx, gy, phi, a, b, tread[CL.Q_WHEEL_Y], n_f, np.hypot(*f_flange), sliding,
                       flange[CL.Q_WHEEL_Y], -(horizontal_t + horizontal_f), load, max(penetration, 0.0), r_t,
                       np.arctan2(sin_t, cos_t),
                       b_f, mz, np.arctan2(sin_f, cos_f), a_f, approach_t, approach_f, y_rel, q[ip])
        force[iy] -= P[L.M_W] * a_nc
        force[ip] -= P[L.I_WZ] * V**2 * grid(L.L_DKAPPA, s_w)
    for body in range(3):  # car body (0) and bogie frames: coordinates 2 body (y) and 2 body + 1 (yaw)
        s_b = s_c + body_x[body]
        mass, inertia = (P[L.M_C], P[L.I_C]) if body == 0 else (P[L.M_B], P[L.I_B])
        force[2 * body] -= mass * (V**2 * grid(L.L_KAPPA, s_b) - g * grid(L.L_CANT, s_b))
        force[2 * body + 1] -= inertia * V**2 * grid(L.L_DKAPPA, s_b)
    dx = np.concatenate([v, force / generalised_masses(P), [V]])
    if spatial:
        inertia = np.array([[P[L.M_C], P[L.I_CX], P[L.I_CY]]] + [[P[L.M_B], P[L.I_BX], P[L.I_BY]]] * 2)
        dx = np.concatenate([dx, zv.ravel(), (vertical / inertia).ravel()])
    return (dx, diag, status, jac) if jacobian else (dx, diag, status)


def _friction_damping_np(P, n_f, cos_f, lateral_slip, regularised):
    """Lateral damping [N s/m] of the flange's regularised sliding friction (twin of
    ``_kernels._friction_damping``)."""
    return P[L.MU_F] * n_f * cos_f**2 * (regularised**2 - lateral_slip**2) / regularised**3


def _row_at_np(rows: np.ndarray, s0: float, ds: float, row: int, s: float) -> tuple[float, float]:
    """Row ``row`` of a uniform grid from ``s0`` [m] every ``ds`` [m] at ``s`` [m], and its slope d/ds,
    linear between grid points (twin of ``_kernels._irregularity_at``, which reads the rail
    irregularities and the sampled line alike)."""
    grid_s = s0 + ds * np.arange(rows.shape[1])
    i = int(np.clip((s - s0) // ds, 0, grid_s.size - 2))
    return float(np.interp(s, grid_s, rows[row])), float((rows[row, i + 1] - rows[row, i]) / ds)


def _rail_row_np(m: ModelArrays, row: int, s: float) -> tuple[float, float]:
    """Row ``row`` of the irregularity grid (:data:`railwear.dynamics.layout.IRREGULARITY_ROWS`) at ``s``
    [m] and its slope d/ds."""
    return _row_at_np(m.irregularity, m.P[L.IRR_S0], m.P[L.IRR_DS], row, s)


def _cant_np(m: ModelArrays, s: float) -> tuple[float, float]:
    """sin of the design cant angle [-] at ``s`` [m] and its slope [1/m] (the roll angle of the track
    plane) from the sampled line."""
    return _row_at_np(m.line, m.P[L.LINE_S0], m.P[L.LINE_DS], L.L_CANT, s)


def _vertical_forces_numpy(zq: np.ndarray, zv: np.ndarray, m: ModelArrays, s_c: float, V: float):
    """The spatial model's vertical generalised forces [body, (z [N], roll [N m], pitch [N m])] from gravity
    and the vertical suspension, the total force of each axlebox [wheelset, side] [N] (preload included,
    downwards on the axlebox) and of each bogie's secondary springs [N]: the twin of ``_kernels._secondary_vertical`` and
    ``_kernels._axlebox_vertical`` (the spatial model is documented in the module docstring)."""
    P = m.P
    g = P[L.GRAVITY]
    forces = np.zeros((3, 3))
    forces[:, 0] += g * np.array([P[L.M_C], P[L.M_B], P[L.M_B]])
    boxes = np.zeros((VL.N_WHEELSETS, 2))
    secondary = np.zeros(2)

    def push(body, X, lever, f):  # a vertical force f [N] (downwards) at X ahead, lever to the right
        forces[body] += [f, lever * f, -X * f]

    cant_c, cant_rate_c = _cant_np(m, s_c)
    for j in range(2):
        X = P[L.A_C] if j == 0 else -P[L.A_C]
        cant_b, cant_rate_b = _cant_np(m, s_c + X)
        roll_b, roll_rate_b = zq[1 + j, 1] + cant_b - cant_c, zv[1 + j, 1] + V * (cant_rate_b - cant_rate_c)
        for Y in (P[L.D_S], -P[L.D_S]):
            compression = (zq[0, 0] + Y * zq[0, 1] - X * zq[0, 2]) - (zq[1 + j, 0] + Y * roll_b)
            rate = (zv[0, 0] + Y * zv[0, 1] - X * zv[0, 2]) - (zv[1 + j, 0] + Y * roll_rate_b)
            f = P[L.M_C] * g / 4 + P[L.K_SZ] * compression + P[L.C_SZ] * rate
            push(0, X, Y - (P[L.H_C] - P[L.H_S]) * zq[0, 1], -f)
            push(1 + j, 0.0, Y - (P[L.H_BF] - P[L.H_S]) * zq[1 + j, 1], f)
            secondary[j] += f
        torque = P[L.K_ARB] * (zq[0, 1] - roll_b)
        forces[0, 1] -= torque
        forces[1 + j, 1] += torque
        for wj, Xw in enumerate((P[L.A_B], -P[L.A_B])):
            w = 2 * j + wj
            s_w = s_c + X + Xw
            (z_r, slope_r), (z_l, slope_l) = (_rail_row_np(m, L.IRR_Z_RIGHT, s_w),
                                              _rail_row_np(m, L.IRR_Z_LEFT, s_w))
            cant_w, cant_rate_w = _cant_np(m, s_w)
            for side, Y in enumerate((P[L.D_P], -P[L.D_P])):
                share = 0.5 * Y / P[L.B0]
                box = (z_r + z_l) / 2 + share * (z_r - z_l) + Y * (cant_w - cant_b)
                box_rate = V * ((slope_r + slope_l) / 2 + share * (slope_r - slope_l) + Y * (cant_rate_w - cant_rate_b))
                frame = zq[1 + j, 0] + Y * zq[1 + j, 1] - Xw * zq[1 + j, 2]
                frame_rate = zv[1 + j, 0] + Y * zv[1 + j, 1] - Xw * zv[1 + j, 2]
                f = ((P[L.M_B] + P[L.M_C] / 2) * g / 4 + P[L.K_PZ] * (frame - box)
                     + P[L.C_PZ] * (frame_rate - box_rate))
                push(1 + j, Xw, Y - (P[L.H_BF] - P[L.H_P]) * zq[1 + j, 1], -f)
                boxes[w, side] = f
    return forces, boxes, secondary


# --------------------------------------------------------------------------- Rosenbrock twin

def block_coordinates(w: int) -> np.ndarray:
    """Coordinates of wheelset w's Jacobian block: its y, psi, beta, x and its right and left track masses."""
    return np.concatenate([VL.wheelset_dof(w) + np.arange(VL.WHEELSET_STRIDE), [VL.track_dof(w, 0), VL.track_dof(w, 1)]])


def tangent_at_zero(m: ModelArrays, row: int) -> float:
    """Tangent [N/m] of force curve ``row`` on the segment holding zero deflection (end segments extend),
    the stiffness the Rosenbrock Jacobian uses (twin of ``_kernels._curve_slope`` at 0)."""
    n = m.curve_n[row]
    xs, fs = m.curve_x[row, :n], m.curve_f[row, :n]
    i = int(np.clip(np.searchsorted(xs, 0.0, side="right") - 1, 0, n - 2))
    return float((fs[i + 1] - fs[i]) / (xs[i + 1] - xs[i]))


def rosenbrock_jacobian_numpy(m: ModelArrays, jac: np.ndarray) -> np.ndarray:
    """The 60 x 60 Jacobian the Rosenbrock integrator uses (twin of ``_kernels.ros2_matrices``): q' = v,
    and on each wheelset block (y, psi, beta, x, right and left track mass) the creep damping -M^-1 D,
    D = sum eps/V (f11 a a^T + f22 b b^T + f23 s cos^2 b e_psi^T - f23 s e_psi b^T), the wheelset's own
    primary springs and dampers (tangents at zero deflection, the bogie frame held), the track masses'
    stiffness and damping to ground, and a flange in contact's lateral stiffness and friction damping
    between the wheelset and its track mass (``J_KF``, ``J_CF``)."""
    P = m.P
    n = VL.N_DOF
    J = np.zeros((2 * n, 2 * n))
    J[:n, n:] = np.eye(n)
    inertia = np.array([P[L.M_W], P[L.I_WZ], P[L.I_WY], P[L.M_W], P[L.M_T], P[L.M_T]])
    e_psi, g_lat = np.eye(6)[1], np.eye(6)[0]
    for w in range(VL.N_WHEELSETS):
        D, stiffness, damping = np.zeros((6, 6)), np.zeros((6, 6)), np.zeros((6, 6))
        for side in range(2):
            k, sk = 2 * w + side, (1.0 if side == 0 else -1.0)
            f11, f22, f23, d, r, xc, c, _, k_flange, c_flange = jac[k]
            a = np.array([0.0, -d, -r, 1.0, 0.0, 0.0])
            b = sk * np.array([1.0, xc, 0.0, 0.0, -(side == 0), -(side == 1)])
            D += f11 * np.outer(a, a) + f22 * np.outer(b, b) + f23 * sk * c**2 * np.outer(b, e_psi) \
                - f23 * sk * np.outer(e_psi, b)
            g_flange = np.array([1.0, 0.0, 0.0, 0.0, -(side == 0), -(side == 1)])  # wheelset against its rail
            D += c_flange * np.outer(g_flange, g_flange)
            stiffness += k_flange * np.outer(g_flange, g_flange)
            Y = P[L.D_P] if side == 0 else -P[L.D_P]
            g_lon = np.array([0.0, -Y, 0.0, 1.0, 0.0, 0.0])  # x - Y psi: the axlebox's longitudinal deflection
            stiffness += tangent_at_zero(m, L.CURVE_PY0 + k) * np.outer(g_lat, g_lat) \
                + tangent_at_zero(m, L.CURVE_PX0 + k) * np.outer(g_lon, g_lon)
            damping += P[L.C_PY0 + k] * np.outer(g_lat, g_lat) + P[L.C_PX0 + k] * np.outer(g_lon, g_lon)
        stiffness[4, 4] += P[L.K_T]
        stiffness[5, 5] += P[L.K_T]
        damping[4, 4] = damping[5, 5] = P[L.C_T]
        idx = block_coordinates(w)
        J[np.ix_(n + idx, n + idx)] = -(D + damping) / inertia[:, None]
        J[np.ix_(n + idx, idx)] = -stiffness / inertia[:, None]
    return J


def frame_vertical_jacobian_numpy(m: ModelArrays) -> np.ndarray:
    """The spatial model's vertical block of the Rosenbrock Jacobian, 18 x 18 over the nine vertical
    coordinates and their velocities (twin of ``_kernels.frame_vertical_jacobian``): q' = v for all nine;
    for each bogie frame's z, roll and pitch the stiffness and damping of its four primary springs and
    dampers at +-D_P, +-a_b and of its two secondary ones at +-D_S with the anti-roll bar, divided by its
    mass and inertias; the car body's rows are zero (explicit)."""
    P = m.P
    n = VL.N_VERTICAL
    J = np.zeros((2 * n, 2 * n))
    J[:n, n:] = np.eye(n)
    for j in range(2):
        stiffness = np.array([4 * P[L.K_PZ] + 2 * P[L.K_SZ],
                              4 * P[L.K_PZ] * P[L.D_P] ** 2 + 2 * P[L.K_SZ] * P[L.D_S] ** 2 + P[L.K_ARB],
                              4 * P[L.K_PZ] * P[L.A_B] ** 2])
        damping = np.array([4 * P[L.C_PZ] + 2 * P[L.C_SZ], 4 * P[L.C_PZ] * P[L.D_P] ** 2 + 2 * P[L.C_SZ] * P[L.D_S] ** 2,
                            4 * P[L.C_PZ] * P[L.A_B] ** 2])
        inertia = np.array([P[L.M_B], P[L.I_BX], P[L.I_BY]])
        rows = VL.VERTICAL_STRIDE * (1 + j) + np.arange(VL.VERTICAL_STRIDE)
        J[n + rows, rows] = -stiffness / inertia
        J[n + rows, n + rows] = -damping / inertia
    return J


def flange_substeps_numpy(m: ModelArrays, jac: np.ndarray, h: float) -> int:
    """Twin of ``_kernels.flange_substeps``: the equal parts [-] of a Rosenbrock step of ``h`` [s] that keep
    h sqrt(k (1 / m_track + 1 / m_wheelset)) <= ``_kernels.FLANGE_H_OMEGA`` for the stiffest flange spring
    k = J_KF [N/m] of ``jac``."""
    k = float(np.max(jac[:, L.J_KF], initial=0.0))
    if k <= 0.0:
        return 1
    h_omega = h * np.sqrt(k * (1.0 / m.P[L.M_T] + 1.0 / m.P[L.M_W]))
    return int(min(K.FLANGE_SUBSTEPS_MAX, max(1, np.ceil(h_omega / K.FLANGE_H_OMEGA - 1e-12))))


def rosenbrock_step_numpy(x: np.ndarray, h: float, tableau, m: ModelArrays) -> np.ndarray:
    """One Rosenbrock-W step of ``h`` [s] from ``x`` (twin of the compiled driver's step where no flange
    closes within the step, which the kernel takes by RK4), in :func:`flange_substeps_numpy` equal parts
    where a flange contact at ``x`` is very stiff: W u_i = f(x + sum a_ij u_j) + sum c_ij u_j / h with
    W = I / (gamma h) - J, dense; the distance s, outside the Jacobian, goes with J = 0. A spatial state
    adds the frames' vertical blocks (:func:`frame_vertical_jacobian_numpy`). As the driver, a step that
    ends stiffer than it began is taken again from ``x`` in as many parts as its end asks for."""
    f_start, _, _, jac_start = rhs_numpy(x, m, jacobian=True)
    parts = flange_substeps_numpy(m, jac_start, h)
    while True:
        end, f0, jac = x, f_start, jac_start
        for _ in range(parts):
            end = _rosenbrock_part_numpy(end, h / parts, tableau, m, f0, jac)
            f0, _, _, jac = rhs_numpy(end, m, jacobian=True)
        needed = flange_substeps_numpy(m, jac, h)
        if needed <= parts or parts >= K.FLANGE_SUBSTEPS_MAX:
            return end
        parts = needed


def _rosenbrock_part_numpy(x: np.ndarray, h: float, tableau, m: ModelArrays, f0: np.ndarray,
                           jac: np.ndarray) -> np.ndarray:
    """One Rosenbrock-W step of ``h`` [s] from ``x`` with f0 = f(x) and the Jacobian inputs ``jac`` at x."""
    J = np.zeros((x.size, x.size))
    J[:VL.S_INDEX, :VL.S_INDEX] = rosenbrock_jacobian_numpy(m, jac)
    if x.size >= VL.N_STATE_SPATIAL:
        J[VL.VERTICAL0:, VL.VERTICAL0:] = frame_vertical_jacobian_numpy(m)
    W = np.eye(x.size) / (tableau.gamma * h) - J
    u = []
    for i in range(len(tableau.m)):
        stage = x + sum(tableau.a[i, j] * u[j] for j in range(i))
        f = f0 if i == 0 else rhs_numpy(stage, m)[0]
        u.append(np.linalg.solve(W, f + sum(tableau.c[i, j] * u[j] for j in range(i)) / h))
    return x + sum(tableau.m[i] * u[i] for i in range(len(u)))
