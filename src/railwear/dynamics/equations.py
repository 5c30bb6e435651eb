"""Equations of motion of the 30-coordinate vehicle-track model, and their plain NumPy twin.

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
* Vertical wheel loads (the seed's recommendation): static share plus the quasi-static transfer
  m_total/4 * a_nc * h_cog / (2 b0) per wheelset from the cant deficiency a_nc; the tread normal force is
  what the flange's vertical force component leaves: N_t = (Q - V_flange) / cos(delta_t).
* Track: each rail under each wheel is a lateral mass on a spring and damper to ground; the rail's
  lateral position is the track mass displacement plus the irregularity at the wheel.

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

from railwear.contact.table import ContactTable
from railwear.errors import ConfigError
from railwear.dynamics import _kernels as K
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

    def args(self):
        """Arguments of the compiled kernels after the state (compact table)."""
        return (self.P, self.curve_x, self.curve_f, self.curve_n, self.dyn, self.line, self.irregularity)


def compact_table(values: np.ndarray, patch: np.ndarray) -> np.ndarray:
    """The N_DYN quantities per wheel that the compiled right-hand side interpolates, contiguous.

    Angles are stored as cosine and sine so the step loop needs no trigonometry; only what the equations
    use is kept, so one lookup per wheel moves 23 numbers instead of 34 (the tread gap is 0 by
    construction of a tread-supported table and is left out).
    """
    t, f = values[..., 0, :], values[..., 1, :]
    pt, pf = patch[..., 0, :], patch[..., 1, :]
    cols = [t[..., K.Q_R], np.cos(t[..., K.Q_ANGLE]), np.sin(t[..., K.Q_ANGLE]), t[..., K.Q_Y],
            t[..., K.Q_X], t[..., K.Q_WY], pt[..., K.P_AB], pt[..., K.P_M], pt[..., K.P_N], pt[..., K.P_C11],
            pt[..., K.P_C22], pt[..., K.P_C23],
            f[..., K.Q_GAP], f[..., K.Q_R], np.cos(f[..., K.Q_ANGLE]), np.sin(f[..., K.Q_ANGLE]), f[..., K.Q_Y],
            f[..., K.Q_X], f[..., K.Q_WY], pf[..., K.P_AB], pf[..., K.P_N], pf[..., K.P_CHI], pf[..., K.P_M]]
    return np.ascontiguousarray(np.stack(cols, axis=-1))


def _curve_rows(vehicle: Vehicle):
    curves: list[ForceCurve] = ([e.curve for e in vehicle.primary_longitudinal]
                                + [e.curve for e in vehicle.primary_lateral]
                                + [vehicle.secondary_lateral.curve, vehicle.secondary_longitudinal.curve,
                                   vehicle.lateral_bump_stop])
    cx = np.zeros((K.N_CURVES, MAX_CURVE_POINTS))
    cf = np.zeros_like(cx)
    cn = np.zeros(K.N_CURVES, dtype=np.int64)
    for row, c in enumerate(curves):
        n = len(c.deflection)
        cx[row, :n] = c.deflection
        cf[row, :n] = c.force
        cn[row] = n
    return cx, cf, cn


def pack(vehicle: Vehicle, table, line_grid: tuple, irregularity_grid: tuple) -> ModelArrays:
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
    """
    P = np.zeros(K.N_PARAMS)
    P[K.M_C], P[K.I_C] = vehicle.car_body_mass, vehicle.car_body_yaw_inertia
    P[K.M_B], P[K.I_B] = vehicle.bogie_mass, vehicle.bogie_yaw_inertia
    P[K.M_W], P[K.I_WZ], P[K.I_WY] = vehicle.wheelset_mass, vehicle.wheelset_yaw_inertia, vehicle.wheelset_spin_inertia
    P[K.A_C], P[K.A_B] = vehicle.bogie_semi_spacing, vehicle.wheelbase_semi
    P[K.D_P], P[K.D_S], P[K.R0] = vehicle.primary_semi_spacing, vehicle.secondary_semi_spacing, vehicle.wheel_radius
    P[K.C_PX0:K.C_PX0 + 8] = [e.damping for e in vehicle.primary_longitudinal]
    P[K.C_PY0:K.C_PY0 + 8] = [e.damping for e in vehicle.primary_lateral]
    P[K.C_SY], P[K.C_SX] = vehicle.secondary_lateral.damping, vehicle.secondary_longitudinal.damping
    P[K.K_YAW], P[K.C_YAW] = vehicle.secondary_yaw_stiffness, vehicle.yaw_damping
    P[K.M_T], P[K.K_T], P[K.C_T] = vehicle.track.mass, vehicle.track.stiffness, vehicle.track.damping
    P[K.MU], P[K.MU_F] = vehicle.friction_coefficient, vehicle.flange_friction_coefficient
    P[K.E_MOD], P[K.NU] = vehicle.youngs_modulus, vehicle.poisson_ratio
    P[K.G_MOD] = vehicle.youngs_modulus / (2.0 * (1.0 + vehicle.poisson_ratio))
    P[K.Q0], P[K.H_COG], P[K.B0] = vehicle.static_wheel_load, vehicle.cog_height, LOAD_TRANSFER_HALF_SPACING
    tables = [table] * 4 if isinstance(table, ContactTable) else list(table)
    if len(tables) != 4:
        raise ConfigError(f"give one contact table or four (one per wheelset), got {len(tables)}")
    first = tables[0]
    for t in tables[1:]:
        if t.values.shape != first.values.shape or not np.allclose(t.y_grid, first.y_grid) \
                or not np.allclose(t.psi_grid, first.psi_grid):
            raise ConfigError("the wheelsets' contact tables must share one (psi, y) grid")
    P[K.TAB_Y0], P[K.TAB_DY] = first.y_grid[0], first._dy
    P[K.TAB_PSI0], P[K.TAB_DPSI] = first.psi_grid[0], first._dpsi
    P[K.LINE_S0], P[K.LINE_DS] = line_grid[0], line_grid[1]
    P[K.IRR_S0], P[K.IRR_DS] = irregularity_grid[0], irregularity_grid[1]
    P[K.V_REG], P[K.CLIMB_LIMIT], P[K.GRAVITY] = SLIDING_REGULARISATION, FLANGE_CLIMB_PENETRATION, GRAVITY
    P[K.TOTAL_MASS] = vehicle.total_mass
    cx, cf, cn = _curve_rows(vehicle)
    cache: dict = {}
    for t in tables:  # the same table object for several wheelsets is processed once
        if id(t) not in cache:
            cache[id(t)] = (t.values, t.patch_coefficients(vehicle.youngs_modulus, vehicle.poisson_ratio))
    values = np.ascontiguousarray(np.stack([cache[id(t)][0] for t in tables]))
    patch = np.ascontiguousarray(np.stack([cache[id(t)][1] for t in tables]))
    angle = values[..., K.Q_ANGLE]
    trig = np.ascontiguousarray(np.stack([np.cos(angle), np.sin(angle)], axis=-1))
    return ModelArrays(P, cx, cf, cn, values, patch, compact_table(values, patch), trig,
                       np.ascontiguousarray(line_grid[2], dtype=float),
                       np.ascontiguousarray(irregularity_grid[2], dtype=float))


# --------------------------------------------------------------------------- NumPy twin

def _bilinear(arr, P, y, psi, side):
    """All quantities of one wheel at (y, psi) by bilinear interpolation (NumPy), or None outside.

    ``arr`` is one wheelset's table [i_psi, i_y, side, ...]."""
    ny, npsi = arr.shape[1], arr.shape[0]
    ty = (y - P[K.TAB_Y0]) / P[K.TAB_DY]
    tp = (psi - P[K.TAB_PSI0]) / P[K.TAB_DPSI] if npsi > 1 else 0.0
    if not (0 <= ty <= ny - 1 and 0 <= tp <= npsi - 1):
        return None
    iy, ip = min(int(ty), ny - 2), min(int(tp), max(npsi - 2, 0))
    fy, fp = ty - iy, tp - ip
    ip1 = ip + 1 if npsi > 1 else ip
    return ((1 - fy) * (1 - fp) * arr[ip, iy, side] + fy * (1 - fp) * arr[ip, iy + 1, side]
            + (1 - fy) * fp * arr[ip1, iy, side] + fy * fp * arr[ip1, iy + 1, side])


def _curve_np(m: ModelArrays, row, x):
    n = m.curve_n[row]
    from railwear.vehicle.suspension import curve_force

    return float(curve_force(m.curve_x[row, :n], m.curve_f[row, :n], np.asarray(x)))


def _shen_hedrick_elkins(force, limit):
    f = np.hypot(*force)
    if limit <= 0:
        return 0.0
    if f == 0:
        return 1.0
    u = f / limit
    return limit / f if u >= 3 else limit * (u - u**2 / 3 + u**3 / 27) / f


def rhs_numpy(x: np.ndarray, m: ModelArrays, jacobian: bool = False):
    """Readable twin of the compiled right-hand side: returns (dx, diag, status), and with ``jacobian``
    also the per-wheel inputs of the Rosenbrock Jacobian (8, N_JAC) (see ``_kernels.J_*``)."""
    P = m.P
    q, v, s_c = x[:30], x[30:60], x[60]
    grid = lambda row, s: float(np.interp(s, P[K.LINE_S0] + P[K.LINE_DS] * np.arange(m.line.shape[1]),  # noqa: E731
                                          m.line[row]))
    V = grid(K.L_SPEED, s_c)
    g = P[K.GRAVITY]
    force = np.zeros(30)
    diag = np.zeros((8, K.N_DIAG))
    jac = np.zeros((8, K.N_JAC))
    status = 0
    body_x = np.array([0.0, P[K.A_C], -P[K.A_C]])
    # secondary suspension
    for j in range(2):
        X = body_x[1 + j]
        km = grid(K.L_KAPPA, s_c + X / 2)
        iy, ip = 2 + 2 * j, 3 + 2 * j
        deflection = km * X**2 / 2 + q[iy] - q[0] - X * q[1]
        rate = v[iy] - v[0] - X * v[1]
        relative_yaw, yaw_rate = q[ip] + km * X - q[1], v[ip] - v[1]
        lateral = (_curve_np(m, K.CURVE_SY, deflection) + P[K.C_SY] * rate
                   + _curve_np(m, K.CURVE_BUMP, deflection))
        force[[iy, 0, 1]] += [-lateral, lateral, lateral * X]
        arms = np.array([P[K.D_S], -P[K.D_S]])
        longitudinal = np.array([_curve_np(m, K.CURVE_SX, -Y * relative_yaw) for Y in arms]) \
            + P[K.C_SX] * (-arms * yaw_rate)
        torque = (P[K.K_YAW] * relative_yaw + 2 * P[K.C_YAW] * P[K.D_S] ** 2 * yaw_rate
                  - np.sum(longitudinal * arms))
        force[[ip, 1]] += [-torque, torque]
    # wheelsets
    for w in range(4):
        j = w // 2
        Xb, Xw = body_x[1 + j], (P[K.A_B] if w % 2 == 0 else -P[K.A_B])
        iyb, ipb = 2 + 2 * j, 3 + 2 * j
        iy, ip, ib, ix = 6 + 4 * w + np.arange(4)
        km = grid(K.L_KAPPA, s_c + Xb + Xw / 2)
        deflection = km * Xw**2 / 2 + q[iy] - q[iyb] - Xw * q[ipb]
        rate = v[iy] - v[iyb] - Xw * v[ipb]
        relative_yaw, yaw_rate = q[ip] + km * Xw - q[ipb], v[ip] - v[ipb]
        for side, Y in ((0, P[K.D_P]), (1, -P[K.D_P])):
            k = 2 * w + side
            lateral = _curve_np(m, K.CURVE_PY0 + k, deflection) + P[K.C_PY0 + k] * rate
            force[[iy, iyb, ipb]] += [-lateral, lateral, lateral * Xw]
            longitudinal = (_curve_np(m, K.CURVE_PX0 + k, q[ix] - Y * relative_yaw)
                            + P[K.C_PX0 + k] * (v[ix] - Y * yaw_rate))
            force[[ix, ip, ipb]] += [-longitudinal, longitudinal * Y, -longitudinal * Y]
        s_w = s_c + Xb + Xw
        kappa, theta = grid(K.L_KAPPA, s_w), grid(K.L_CANT, s_w)
        a_nc = V**2 * kappa - g * theta
        transfer = P[K.TOTAL_MASS] / 4 * a_nc * P[K.H_COG] / (2 * P[K.B0])
        omega = v[ip] + V * kappa
        irr_s = P[K.IRR_S0] + P[K.IRR_DS] * np.arange(m.irregularity.shape[1])
        for side in range(2):
            sk, k, it = (1.0 if side == 0 else -1.0), 2 * w + side, 22 + 2 * w + side
            irr_rate_index = int(np.clip((s_w - P[K.IRR_S0]) // P[K.IRR_DS], 0, irr_s.size - 2))
            y_rail = q[it] + np.interp(s_w, irr_s, m.irregularity[side])
            y_rail_rate = v[it] + V * (m.irregularity[side, irr_rate_index + 1]
                                       - m.irregularity[side, irr_rate_index]) / P[K.IRR_DS]
            y_rel = q[iy] - y_rail
            c = _bilinear(m.values[w], P, y_rel, q[ip], side)
            if c is None:
                status = K.STATUS_OUTSIDE_TABLE
                jac[k, K.J_PEN] = 1.0
                continue
            pc = _bilinear(m.patch[w], P, y_rel, q[ip], side)
            # contact angles enter through their tabulated cosine and sine (as in the compiled kernel)
            (cos_t, sin_t), (cos_f, sin_f) = _bilinear(m.trig[w], P, y_rel, q[ip], side)
            tread, flange = c[0], c[1]
            load = P[K.Q0] - sk * transfer
            # flange
            penetration = -flange[K.Q_GAP] * cos_f
            n_f, f_flange, sliding, b_f, a_f = 0.0, np.zeros(2), 0.0, 0.0, 0.0
            if penetration > 0:
                n_f = (penetration / pc[1, K.P_CHI]) ** 1.5
                slip = np.array([
                    V * (1 - kappa * (flange[K.Q_Y] + y_rail)) + v[ix] - (flange[K.Q_Y] - y_rel) * v[ip]
                    - flange[K.Q_R] * (V / P[K.R0] + v[ib]),
                    sk * (v[iy] - y_rail_rate - V * q[ip] * flange[K.Q_R] / P[K.R0] + flange[K.Q_X] * omega)
                    * cos_f])
                sliding = np.hypot(*slip)
                f_flange = -P[K.MU_F] * n_f * slip / np.sqrt(sliding**2 + P[K.V_REG] ** 2)
                c_f = (3 * n_f * (1 - P[K.NU] ** 2) / (2 * P[K.E_MOD] * pc[1, K.P_AB])) ** (1 / 3)
                b_f, a_f = pc[1, K.P_N] * c_f, pc[1, K.P_M] * c_f
                if penetration > P[K.CLIMB_LIMIT]:
                    status = K.STATUS_FLANGE_CLIMB
            horizontal_f = f_flange[1] * cos_f - n_f * sin_f
            vertical_f = f_flange[1] * sin_f + n_f * cos_f
            # tread
            r_t = tread[K.Q_R]
            n_t = max((load - vertical_f) / cos_t, 0.0)
            scale = (3 * n_t * (1 - P[K.NU] ** 2) / (2 * P[K.E_MOD] * pc[0, K.P_AB])) ** (1 / 3)
            a, b = pc[0, K.P_M] * scale, pc[0, K.P_N] * scale
            f11, f22 = P[K.G_MOD] * a * b * pc[0, K.P_C11], P[K.G_MOD] * a * b * pc[0, K.P_C22]
            f23 = P[K.G_MOD] * (a * b) ** 1.5 * pc[0, K.P_C23]
            lever = tread[K.Q_Y] - y_rel
            gx = (V * (1 - kappa * (tread[K.Q_Y] + y_rail)) + v[ix] - lever * v[ip]
                  - r_t * (V / P[K.R0] + v[ib])) / V
            gy = sk * (v[iy] - y_rail_rate - V * q[ip] * r_t / P[K.R0] + tread[K.Q_X] * omega) / (V * cos_t)
            phi = -sin_t / r_t + sk * omega / V * cos_t
            creep = np.array([-f11 * gx, -f22 * gy - f23 * phi])
            eps = _shen_hedrick_elkins(creep, P[K.MU] * n_t)
            # Jacobian's saturation factor: the same law at a force no smaller than at the floor creepage
            floor = f11 * K.JACOBIAN_CREEPAGE_FLOOR
            eps_jac = _shen_hedrick_elkins(np.array([max(np.hypot(*creep), floor), 0.0]), P[K.MU] * n_t)
            jac[k] = (eps_jac * f11 / V, eps_jac * f22 / V, eps_jac * f23 / V, lever, r_t, tread[K.Q_X], cos_t,
                      penetration)
            fx, fy = eps * creep
            mz = eps * f23 * gy
            horizontal_t = fy * cos_t - n_t * sin_t
            lateral = sk * (horizontal_t + horizontal_f)
            force[iy] += lateral
            force[ix] += fx + f_flange[0]
            force[ip] += (-lever * fx - (flange[K.Q_Y] - y_rel) * f_flange[0] + tread[K.Q_X] * sk * horizontal_t
                          + flange[K.Q_X] * sk * horizontal_f + sk * mz * cos_t)
            force[ib] += -r_t * fx - flange[K.Q_R] * f_flange[0]
            force[it] += -lateral - P[K.K_T] * q[it] - P[K.C_T] * v[it]
            diag[k] = (n_t, fx, fy, gx, gy, phi, a, b, tread[K.Q_WY], n_f, np.hypot(*f_flange), sliding,
                       flange[K.Q_WY], -(horizontal_t + horizontal_f), load, max(penetration, 0.0), r_t,
                       np.arctan2(sin_t, cos_t),
                       b_f, mz, np.arctan2(sin_f, cos_f), a_f)
        force[iy] -= P[K.M_W] * a_nc
        force[ip] -= P[K.I_WZ] * V**2 * grid(K.L_DKAPPA, s_w)
    masses = np.empty(30)
    for body in range(3):
        s_b = s_c + body_x[body]
        mass, inertia = (P[K.M_C], P[K.I_C]) if body == 0 else (P[K.M_B], P[K.I_B])
        force[2 * body] -= mass * (V**2 * grid(K.L_KAPPA, s_b) - g * grid(K.L_CANT, s_b))
        force[2 * body + 1] -= inertia * V**2 * grid(K.L_DKAPPA, s_b)
        masses[2 * body: 2 * body + 2] = mass, inertia
    for w in range(4):
        masses[6 + 4 * w: 10 + 4 * w] = P[K.M_W], P[K.I_WZ], P[K.I_WY], P[K.M_W]
    masses[22:30] = P[K.M_T]
    dx = np.concatenate([v, force / masses, [V]])
    return (dx, diag, status, jac) if jacobian else (dx, diag, status)


# --------------------------------------------------------------------------- Rosenbrock twin

def block_coordinates(w: int) -> np.ndarray:
    """Coordinates of wheelset w's Jacobian block: its y, psi, beta, x and its right and left track masses."""
    return np.array([6 + 4 * w, 7 + 4 * w, 8 + 4 * w, 9 + 4 * w, 22 + 2 * w, 23 + 2 * w])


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
    primary springs and dampers (tangents at zero deflection, the bogie frame held) and the track masses'
    stiffness and damping to ground."""
    P = m.P
    J = np.zeros((60, 60))
    J[:30, 30:] = np.eye(30)
    inertia = np.array([P[K.M_W], P[K.I_WZ], P[K.I_WY], P[K.M_W], P[K.M_T], P[K.M_T]])
    e_psi, g_lat = np.eye(6)[1], np.eye(6)[0]
    for w in range(4):
        D, stiffness, damping = np.zeros((6, 6)), np.zeros((6, 6)), np.zeros((6, 6))
        for side in range(2):
            k, sk = 2 * w + side, (1.0 if side == 0 else -1.0)
            f11, f22, f23, d, r, xc, c, _ = jac[k]
            a = np.array([0.0, -d, -r, 1.0, 0.0, 0.0])
            b = sk * np.array([1.0, xc, 0.0, 0.0, -(side == 0), -(side == 1)])
            D += f11 * np.outer(a, a) + f22 * np.outer(b, b) + f23 * sk * c**2 * np.outer(b, e_psi) \
                - f23 * sk * np.outer(e_psi, b)
            Y = P[K.D_P] if side == 0 else -P[K.D_P]
            g_lon = np.array([0.0, -Y, 0.0, 1.0, 0.0, 0.0])  # x - Y psi: the axlebox's longitudinal deflection
            stiffness += tangent_at_zero(m, K.CURVE_PY0 + k) * np.outer(g_lat, g_lat) \
                + tangent_at_zero(m, K.CURVE_PX0 + k) * np.outer(g_lon, g_lon)
            damping += P[K.C_PY0 + k] * np.outer(g_lat, g_lat) + P[K.C_PX0 + k] * np.outer(g_lon, g_lon)
        stiffness[4, 4] = stiffness[5, 5] = P[K.K_T]
        damping[4, 4] = damping[5, 5] = P[K.C_T]
        idx = block_coordinates(w)
        J[np.ix_(30 + idx, 30 + idx)] = -(D + damping) / inertia[:, None]
        J[np.ix_(30 + idx, idx)] = -stiffness / inertia[:, None]
    return J


def rosenbrock_step_numpy(x: np.ndarray, h: float, tableau, m: ModelArrays) -> np.ndarray:
    """One Rosenbrock-W step of ``h`` [s] from ``x`` (twin of ``_kernels.integrate_rosenbrock`` away from
    flange contact): W u_i = f(x + sum a_ij u_j) + sum c_ij u_j / h with W = I / (gamma h) - J, dense; the
    distance s, outside the Jacobian, goes with J = 0."""
    f0, _, _, jac = rhs_numpy(x, m, jacobian=True)
    J = np.zeros((61, 61))
    J[:60, :60] = rosenbrock_jacobian_numpy(m, jac)
    W = np.eye(61) / (tableau.gamma * h) - J
    u = []
    for i in range(len(tableau.m)):
        stage = x + sum(tableau.a[i, j] * u[j] for j in range(i))
        f = f0 if i == 0 else rhs_numpy(stage, m)[0]
        u.append(np.linalg.solve(W, f + sum(tableau.c[i, j] * u[j] for j in range(i)) / h))
    return x + sum(tableau.m[i] * u[i] for i in range(len(u)))
