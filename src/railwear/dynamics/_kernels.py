"""Compiled right-hand side and integrator of the 30-coordinate vehicle-track model.

Plain float64 arrays only; nothing is allocated inside the step loop. The readable twin that tests
compare against is :func:`railwear.dynamics.equations.rhs_numpy`; the physics is documented there and in
:mod:`railwear.dynamics.equations`.

State ``x`` (61 values): 30 coordinates, 30 velocities, and the distance ``s`` [m] of the car body centre
along the line. Parameters ``P`` (indices below), force curves as fixed-size rows, the contact table
(``values`` and ``patch`` with layout [i_psi, i_y, side, region, quantity]), the line sampled on a
uniform grid (curvature, its derivative, cant angle, speed) and the left/right irregularities.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from railwear.wear._kernels import spread, wear_rate


# ---------------------------------------------------------------- parameter indices (compile-time)
M_C, I_C, M_B, I_B, M_W, I_WZ, I_WY, A_C, A_B, D_P, D_S, R0 = range(12)
C_PX0 = 12  # 8 primary longitudinal dampings, per axlebox (2 i + side)
C_PY0 = 20  # 8 primary lateral dampings
C_SY, C_SX, K_YAW, C_YAW = 28, 29, 30, 31
M_T, K_T, C_T = 32, 33, 34
MU, MU_F, E_MOD, NU, G_MOD = 35, 36, 37, 38, 39
Q0, H_COG, B0 = 40, 41, 42
TAB_Y0, TAB_DY, TAB_PSI0, TAB_DPSI = 43, 44, 45, 46
LINE_S0, LINE_DS, IRR_S0, IRR_DS = 47, 48, 49, 50
V_REG, CLIMB_LIMIT, GRAVITY, TOTAL_MASS = 51, 52, 53, 54
N_PARAMS = 55

# curve rows
CURVE_PX0, CURVE_PY0, CURVE_SY, CURVE_SX, CURVE_BUMP = 0, 8, 16, 17, 18
N_CURVES = 19

# contact-table quantity and patch indices (see railwear.contact._kernels / table.patch_coefficients),
# used to build the compact table and by the NumPy twin
Q_GAP, Q_WY, Q_RY, Q_R, Q_ANGLE, Q_KW, Q_KR, Q_X, Q_Y, Q_Z = range(10)
P_AB, P_M, P_N, P_C11, P_C22, P_C23, P_CHI = range(7)

# compact per-wheel dynamics table: tread block then flange block (see equations.pack)
T_R, T_COS, T_SIN, T_Y, T_X, T_WY, T_AB, T_M, T_N, T_C11, T_C22, T_C23 = range(12)
F_GAP, F_R, F_COS, F_SIN, F_Y, F_X, F_WY, F_AB, F_N, F_CHI, F_M = range(12, 23)
N_DYN = 23

# line rows: curvature [1/m], its derivative [1/m^2], sin(cant angle) = D / b [-], speed [m/s]
L_KAPPA, L_DKAPPA, L_CANT, L_SPEED = range(4)

# per-wheel diagnostics (8 wheels: 2 i + side)
DIAG_NAMES = (
    ("tread normal force [N]", "tread_normal"),
    ("tread longitudinal creep force [N]", "tread_fx"),
    ("tread lateral creep force [N]", "tread_fy"),
    ("longitudinal creepage [-]", "creep_x"),
    ("lateral creepage [-]", "creep_y"),
    ("spin creepage [1/m]", "spin"),
    ("contact semi-axis a (rolling) [m]", "semi_axis_a"),
    ("contact semi-axis b (lateral) [m]", "semi_axis_b"),
    ("tread contact position on the wheel [m]", "tread_wheel_y"),
    ("flange normal force [N]", "flange_normal"),
    ("flange sliding force [N]", "flange_sliding_force"),
    ("flange sliding speed [m/s]", "flange_sliding_speed"),
    ("flange contact position on the wheel [m]", "flange_wheel_y"),
    ("lateral force on the rail Y [N]", "lateral_force"),
    ("vertical wheel load Q [N]", "vertical_load"),
    ("flange penetration [m]", "flange_penetration"),
    ("rolling radius [m]", "rolling_radius"),
    ("contact angle [rad]", "contact_angle"),
    ("flange contact semi-axis b [m]", "flange_semi_axis_b"),
    ("spin creep moment [N m]", "spin_moment"),
    ("flange contact angle [rad]", "flange_angle"),
    ("flange contact semi-axis a [m]", "flange_semi_axis_a"),
)
N_DIAG = len(DIAG_NAMES)
D = {short: i for i, (_, short) in enumerate(DIAG_NAMES)}
(D_NT, D_FX, D_FY, D_GX, D_GY, D_PHI, D_A, D_B, D_WY, D_NF, D_FS, D_VS, D_WYF, D_Y, D_Q, D_PEN, D_R, D_ANG, D_BF,
 D_MZ, D_ANGF, D_AF) = range(N_DIAG)

#: Fast-math without the no-NaN / no-infinity assumptions: a diverging state must still be caught by the
#: finiteness check and by the table lookup's range test instead of reading outside the table.
_SAFE_FASTMATH = {"reassoc", "contract", "nsz", "arcp", "afn"}

STATUS_OK, STATUS_OUTSIDE_TABLE, STATUS_FLANGE_CLIMB, STATUS_DIVERGED, STATUS_LINE_END = 0, 1, 2, 3, 4


@njit(cache=True, inline="always")
def _curve(cx, cf, cn, row, x):
    n = cn[row]
    lo, hi = 0, n - 2  # bisection for the segment [lo, lo + 1] holding x (end segments extrapolate)
    while lo < hi:
        mid = (lo + hi + 1) // 2
        if x >= cx[row, mid]:
            lo = mid
        else:
            hi = mid - 1
    i = lo
    x0, x1 = cx[row, i], cx[row, i + 1]
    f0, f1 = cf[row, i], cf[row, i + 1]
    return f0 + (f1 - f0) / (x1 - x0) * (x - x0)


@njit(cache=True, inline="always")
def _grid(arr, row, s0, ds, s):
    t = (s - s0) / ds
    n = arr.shape[1]
    if t <= 0.0:
        return arr[row, 0]
    if t >= n - 1.0:
        return arr[row, n - 1]
    i = int(t)
    f = t - i
    return arr[row, i] * (1.0 - f) + arr[row, i + 1] * f


@njit(cache=True, inline="always")
def _line_at(line, s0, ds, s):
    """Curvature [1/m], cant angle [rad] and dcurvature/ds [1/m^2] at ``s`` with one index computation."""
    t = (s - s0) / ds
    n = line.shape[1]
    if t <= 0.0:
        return line[L_KAPPA, 0], line[L_CANT, 0], line[L_DKAPPA, 0]
    if t >= n - 1.0:
        return line[L_KAPPA, n - 1], line[L_CANT, n - 1], line[L_DKAPPA, n - 1]
    i = int(t)
    f = t - i
    g = 1.0 - f
    return (line[L_KAPPA, i] * g + line[L_KAPPA, i + 1] * f, line[L_CANT, i] * g + line[L_CANT, i + 1] * f,
            line[L_DKAPPA, i] * g + line[L_DKAPPA, i + 1] * f)


@njit(cache=True, inline="always")
def _irregularity_at(irr, side, s0, ds, s):
    """Lateral rail irregularity [m] and its slope d/ds [-] at ``s``, linear between grid points."""
    t = (s - s0) / ds
    n = irr.shape[1]
    i = int(t) if t > 0.0 else 0
    if i > n - 2:
        i = n - 2
    f = t - i
    if f < 0.0:
        f = 0.0
    elif f > 1.0:
        f = 1.0
    slope = (irr[side, i + 1] - irr[side, i]) / ds
    return irr[side, i] + slope * ds * f, slope


@njit(cache=True, inline="always")
def _lookup(dyn, y0, dy, psi0, dpsi, y, psi, side, out):
    """Bilinear interpolation of one wheel's N_DYN quantities at (y, psi); False outside the table."""
    ny = dyn.shape[1]
    npsi = dyn.shape[0]
    ty = (y - y0) / dy
    if not (0.0 <= ty <= ny - 1.0):
        return False
    iy = min(int(ty), ny - 2)
    fy = ty - iy
    ip = 0
    fp = 0.0
    ip1 = 0
    if npsi > 1:
        tp = (psi - psi0) / dpsi
        if not (0.0 <= tp <= npsi - 1.0):
            return False
        ip = min(int(tp), npsi - 2)
        fp = tp - ip
        ip1 = ip + 1
    w00 = (1.0 - fy) * (1.0 - fp)
    w01 = fy * (1.0 - fp)
    w10 = (1.0 - fy) * fp
    w11 = fy * fp
    for k in range(N_DYN):
        out[k] = (w00 * dyn[ip, iy, side, k] + w01 * dyn[ip, iy + 1, side, k]
                  + w10 * dyn[ip1, iy, side, k] + w11 * dyn[ip1, iy + 1, side, k])
    return True


@njit(cache=True, inline="always")
def _saturation(fx, fy, limit):
    """Factor that scales the linear creep force to the Shen-Hedrick-Elkins saturated one."""
    f = np.sqrt(fx * fx + fy * fy)
    if f <= 0.0 or limit <= 0.0:
        return 0.0 if limit <= 0.0 else 1.0
    u = f / limit
    if u >= 3.0:
        return limit / f
    return limit * (u - u * u / 3.0 + u * u * u / 27.0) / f


@njit(cache=True, fastmath=_SAFE_FASTMATH, error_model="numpy")
def rhs(x, dx, P, cx, cf, cn, dyn, line, irr, diag, cbuf, want_diag=True):
    """Time derivative ``dx`` of the state ``x``; per-wheel diagnostics into ``diag``; returns a status.

    ``dyn`` holds one compact contact table per wheelset [wheelset, i_psi, i_y, side, N_DYN] (worn wheels
    differ); ``cbuf`` (N_DYN,) is scratch space.
    """
    for i in range(61):
        dx[i] = 0.0
    s_c = x[60]
    V = _grid(line, L_SPEED, P[LINE_S0], P[LINE_DS], s_c)
    g = P[GRAVITY]
    a_c, a_b = P[A_C], P[A_B]
    # generalised forces accumulate in dx[30:60], divided by the masses at the end
    Qf = dx[30:60]
    q = x[0:30]
    v = x[30:60]

    # ------------------------------------------------------------ secondary suspension
    for j in range(2):
        X = a_c if j == 0 else -a_c
        km = _grid(line, L_KAPPA, P[LINE_S0], P[LINE_DS], s_c + 0.5 * X)
        iy, ip = 2 + 2 * j, 3 + 2 * j
        dy = (0.5 * km * X * X + q[iy]) - (q[0] + X * q[1])
        dy_rate = v[iy] - v[0] - X * v[1]
        dpsi = q[ip] + km * X - q[1]
        dpsi_rate = v[ip] - v[1]
        f_lat = _curve(cx, cf, cn, CURVE_SY, dy) + P[C_SY] * dy_rate + _curve(cx, cf, cn, CURVE_BUMP, dy)
        Qf[iy] -= f_lat
        Qf[0] += f_lat
        Qf[1] += f_lat * X
        torque = P[K_YAW] * dpsi + 2.0 * P[C_YAW] * P[D_S] * P[D_S] * dpsi_rate
        for side in range(2):
            Y = P[D_S] if side == 0 else -P[D_S]
            dxs = -Y * dpsi
            f = _curve(cx, cf, cn, CURVE_SX, dxs) + P[C_SX] * (-Y * dpsi_rate)
            torque -= f * Y
        Qf[ip] -= torque
        Qf[1] += torque

    # ------------------------------------------------------------ wheelsets: primary and contact
    status = 0
    inv_v = 1.0 / V
    inv_r0 = 1.0 / P[R0]
    spin_rate_nominal = V * inv_r0
    hertz = 3.0 * (1.0 - P[NU] * P[NU]) / (2.0 * P[E_MOD])
    for w in range(4):
        j = w // 2
        Xb = a_c if j == 0 else -a_c
        Xw = a_b if w % 2 == 0 else -a_b
        iyb, ipb = 2 + 2 * j, 3 + 2 * j
        iy, ip, ib, ix = 6 + 4 * w, 7 + 4 * w, 8 + 4 * w, 9 + 4 * w
        km = _grid(line, L_KAPPA, P[LINE_S0], P[LINE_DS], s_c + Xb + 0.5 * Xw)
        dy = (0.5 * km * Xw * Xw + q[iy]) - (q[iyb] + Xw * q[ipb])
        dy_rate = v[iy] - v[iyb] - Xw * v[ipb]
        dpsi = q[ip] + km * Xw - q[ipb]
        dpsi_rate = v[ip] - v[ipb]
        for side in range(2):
            k = 2 * w + side
            f = _curve(cx, cf, cn, CURVE_PY0 + k, dy) + P[C_PY0 + k] * dy_rate
            Qf[iy] -= f
            Qf[iyb] += f
            Qf[ipb] += f * Xw
            Y = P[D_P] if side == 0 else -P[D_P]
            dxl = q[ix] - Y * dpsi
            dxl_rate = v[ix] - Y * dpsi_rate
            fl = _curve(cx, cf, cn, CURVE_PX0 + k, dxl) + P[C_PX0 + k] * dxl_rate
            Qf[ix] -= fl
            Qf[ip] += fl * Y
            Qf[ipb] -= fl * Y

        s_w = s_c + Xb + Xw
        kappa, cant, dkappa_w = _line_at(line, P[LINE_S0], P[LINE_DS], s_w)
        a_nc = V * V * kappa - g * cant
        transfer = 0.25 * P[TOTAL_MASS] * a_nc * P[H_COG] / (2.0 * P[B0])
        omega_z = v[ip] + V * kappa
        for side in range(2):
            sk = 1.0 if side == 0 else -1.0
            k = 2 * w + side
            it = 22 + 2 * w + side
            y_irr, irr_slope = _irregularity_at(irr, side, P[IRR_S0], P[IRR_DS], s_w)
            y_irr_rate = V * irr_slope
            y_rail = q[it] + y_irr
            y_rail_rate = v[it] + y_irr_rate
            y_rel = q[iy] - y_rail
            if not _lookup(dyn[w], P[TAB_Y0], P[TAB_DY], P[TAB_PSI0], P[TAB_DPSI], y_rel, q[ip], side, cbuf):
                status = STATUS_OUTSIDE_TABLE
                continue
            Qk = P[Q0] - sk * transfer
            # ---------------- flange contact: Hertzian normal force from the penetration, sliding friction
            r_f = cbuf[F_R]
            cos_f = cbuf[F_COS]
            sin_f = cbuf[F_SIN]
            pen = -cbuf[F_GAP] * cos_f
            n_f = 0.0
            ffx = 0.0
            ffy = 0.0
            vs = 0.0
            b_f = 0.0
            a_f = 0.0
            if pen > 0.0:
                n_f = (pen / cbuf[F_CHI]) ** 1.5
                d_f = cbuf[F_Y] - y_rel
                vxf = (V * (1.0 - kappa * (cbuf[F_Y] + y_rail)) + v[ix] - d_f * v[ip]
                       - r_f * (spin_rate_nominal + v[ib]))
                vyf = sk * (v[iy] - y_rail_rate - V * q[ip] * r_f * inv_r0 + cbuf[F_X] * omega_z) * cos_f
                vs = np.sqrt(vxf * vxf + vyf * vyf)
                vreg = np.sqrt(vxf * vxf + vyf * vyf + P[V_REG] * P[V_REG])
                ffx = -P[MU_F] * n_f * vxf / vreg
                ffy = -P[MU_F] * n_f * vyf / vreg
                c = np.cbrt(hertz * n_f / cbuf[F_AB])
                b_f = cbuf[F_N] * c
                a_f = cbuf[F_M] * c
                if pen > P[CLIMB_LIMIT]:
                    status = STATUS_FLANGE_CLIMB
            h_f = ffy * cos_f - n_f * sin_f
            vert_f = ffy * sin_f + n_f * cos_f
            # ---------------- tread contact: Hertz + Kalker linear, saturated (Shen-Hedrick-Elkins)
            r_t = cbuf[T_R]
            cos_t = cbuf[T_COS]
            sin_t = cbuf[T_SIN]
            inv_cos_t = 1.0 / cos_t
            n_t = (Qk - vert_f) * inv_cos_t
            if n_t < 0.0:
                n_t = 0.0
            c = np.cbrt(hertz * n_t / cbuf[T_AB])
            a = cbuf[T_M] * c
            b = cbuf[T_N] * c
            ab = a * b
            f11 = P[G_MOD] * ab * cbuf[T_C11]
            f22 = P[G_MOD] * ab * cbuf[T_C22]
            f23 = P[G_MOD] * ab * np.sqrt(ab) * cbuf[T_C23]
            d_t = cbuf[T_Y] - y_rel
            gx = (V * (1.0 - kappa * (cbuf[T_Y] + y_rail)) + v[ix] - d_t * v[ip]
                  - r_t * (spin_rate_nominal + v[ib])) * inv_v
            gy = sk * (v[iy] - y_rail_rate - V * q[ip] * r_t * inv_r0 + cbuf[T_X] * omega_z) * inv_v * inv_cos_t
            phi = -sin_t / r_t + sk * omega_z * inv_v * cos_t
            fx = -f11 * gx
            fy = -f22 * gy - f23 * phi
            mz = f23 * gy
            eps = _saturation(fx, fy, P[MU] * n_t)
            fx *= eps
            fy *= eps
            mz *= eps
            h_t = fy * cos_t - n_t * sin_t
            # ---------------- generalised forces on the wheelset and the track mass
            lateral = sk * (h_t + h_f)
            Qf[iy] += lateral
            Qf[ix] += fx + ffx
            Qf[ip] += (-d_t * fx - (cbuf[F_Y] - y_rel) * ffx + cbuf[T_X] * sk * h_t
                       + cbuf[F_X] * sk * h_f + sk * mz * cos_t)
            Qf[ib] += -r_t * fx - r_f * ffx
            Qf[it] += -lateral - P[K_T] * q[it] - P[C_T] * v[it]
            if not want_diag:
                continue
            diag[k, D_NT] = n_t
            diag[k, D_FX] = fx
            diag[k, D_FY] = fy
            diag[k, D_GX] = gx
            diag[k, D_GY] = gy
            diag[k, D_PHI] = phi
            diag[k, D_A] = a
            diag[k, D_B] = b
            diag[k, D_WY] = cbuf[T_WY]
            diag[k, D_NF] = n_f
            diag[k, D_FS] = np.sqrt(ffx * ffx + ffy * ffy)
            diag[k, D_VS] = vs
            diag[k, D_WYF] = cbuf[F_WY]
            diag[k, D_Y] = -(h_t + h_f)
            diag[k, D_Q] = Qk
            diag[k, D_PEN] = pen if pen > 0.0 else 0.0
            diag[k, D_R] = r_t
            diag[k, D_ANG] = np.arctan2(sin_t, cos_t)
            diag[k, D_BF] = b_f
            diag[k, D_MZ] = mz
            diag[k, D_ANGF] = np.arctan2(sin_f, cos_f)
            diag[k, D_AF] = a_f
        # pseudo-forces of the curved, canted track
        Qf[iy] -= P[M_W] * a_nc
        Qf[ip] -= P[I_WZ] * V * V * dkappa_w

    # ------------------------------------------------------------ bodies: pseudo-forces, masses
    for body in range(3):
        X = 0.0 if body == 0 else (a_c if body == 1 else -a_c)
        s_b = s_c + X
        kappa, cant, dk = _line_at(line, P[LINE_S0], P[LINE_DS], s_b)
        m = P[M_C] if body == 0 else P[M_B]
        inertia = P[I_C] if body == 0 else P[I_B]
        iy = 2 * body
        Qf[iy] = (Qf[iy] - m * (V * V * kappa - g * cant)) / m
        Qf[iy + 1] = (Qf[iy + 1] - inertia * V * V * dk) / inertia
    for w in range(4):
        base = 6 + 4 * w
        Qf[base] /= P[M_W]
        Qf[base + 1] /= P[I_WZ]
        Qf[base + 2] /= P[I_WY]
        Qf[base + 3] /= P[M_W]
    for it in range(22, 30):
        Qf[it] /= P[M_T]
    for i in range(30):
        dx[i] = v[i]
    dx[60] = V
    return status


@njit(cache=True)
def _accumulate_wear(x, s_prev, h, P, diag, law_id, k_tread, k_flange, bin_y0, bin_width, acc_start, acc_end,
                     sec_bounds, wear_mass, wear_angle, work):
    """Add one step's wear of every wheel to its section's bins (see railwear.wear)."""
    ds = x[60] - s_prev
    if ds <= 0.0:
        return
    V = ds / h  # running speed over the step [m/s]
    for k in range(8):
        w = k // 2
        Xb = P[A_C] if w < 2 else -P[A_C]
        Xw = P[A_B] if w % 2 == 0 else -P[A_B]
        s_w = x[60] + Xb + Xw
        if s_w < acc_start or s_w >= acc_end:
            continue
        lo, hi = 0, sec_bounds.shape[0] - 2
        while lo < hi:
            mid = (lo + hi + 1) // 2
            if s_w >= sec_bounds[mid]:
                lo = mid
            else:
                hi = mid - 1
        sec = lo
        tread_work = -(diag[k, D_FX] * diag[k, D_GX] + diag[k, D_FY] * diag[k, D_GY] + diag[k, D_MZ] * diag[k, D_PHI])
        area = np.pi * diag[k, D_A] * diag[k, D_B]
        mass = wear_rate(law_id, k_tread, tread_work, area) * ds
        spread(bin_y0, bin_width, diag[k, D_WY], diag[k, D_B] * np.cos(diag[k, D_ANG]), mass,
               wear_mass[sec, k], diag[k, D_ANG], wear_angle[sec, k])
        work[sec, k, 0] += max(tread_work, 0.0) * ds
        if diag[k, D_NF] > 0.0:
            flange_work = diag[k, D_FS] * diag[k, D_VS] / V  # F_s dv/v [N]
            area_f = np.pi * diag[k, D_AF] * diag[k, D_BF]
            mass_f = wear_rate(law_id, k_flange, flange_work, area_f) * ds
            spread(bin_y0, bin_width, diag[k, D_WYF], diag[k, D_BF] * np.cos(diag[k, D_ANGF]), mass_f,
                   wear_mass[sec, k], diag[k, D_ANGF], wear_angle[sec, k])
            work[sec, k, 1] += flange_work * ds


@njit(cache=True, fastmath=_SAFE_FASTMATH, error_model="numpy")
def integrate(x0, h, n_steps, record_every, P, cx, cf, cn, dyn, line, irr, s_end,
              out_t, out_x, out_diag, accumulate=False, law_id=0, k_tread=0.0, k_flange=0.0, bin_y0=0.0,
              bin_width=1e-3, acc_start=0.0, acc_end=0.0, sec_bounds=np.zeros(2), wear_mass=np.zeros((1, 8, 1)),
              wear_angle=np.zeros((1, 8, 1)), work=np.zeros((1, 8, 2)), wear_every=1):
    """Fixed-step classical Runge-Kutta (RK4) from ``x0`` for at most ``n_steps`` steps of ``h`` [s].

    Stops early when the car body passes ``s_end`` [m] or the right-hand side reports a status other
    than 0. Every ``record_every`` steps the time, state and wheel diagnostics are written to the output
    arrays. With ``accumulate``, every step's wear of each wheel whose position lies in
    [acc_start, acc_end) is added to ``wear_mass[section, wheel, bin]`` [kg] (sections by
    ``sec_bounds`` [m]), mass * contact angle to ``wear_angle`` and the frictional work [J] of tread and
    flange to ``work``, every ``wear_every`` steps with the distance run since the last accumulation
    (wear is a slow integral: sampling it every few millimetres of travel loses nothing). Returns
    (status, number of records, steps taken).
    """
    n = x0.shape[0]
    x = x0.copy()
    k1 = np.empty(n)
    k2 = np.empty(n)
    k3 = np.empty(n)
    k4 = np.empty(n)
    tmp = np.empty(n)
    diag = np.zeros((8, N_DIAG))
    scratch = np.zeros((8, N_DIAG))
    cbuf = np.empty(N_DYN)
    n_rec = 0
    t = 0.0
    status = rhs(x, k1, P, cx, cf, cn, dyn, line, irr, diag, cbuf)
    out_t[0] = 0.0
    out_x[0, :] = x
    out_diag[0, :, :] = diag
    n_rec = 1
    if status != 0:
        return status, n_rec, 0
    s_prev = x[60]
    for step in range(1, n_steps + 1):
        for i in range(n):
            tmp[i] = x[i] + 0.5 * h * k1[i]
        st = rhs(tmp, k2, P, cx, cf, cn, dyn, line, irr, scratch, cbuf, False)
        for i in range(n):
            tmp[i] = x[i] + 0.5 * h * k2[i]
        st = max(st, rhs(tmp, k3, P, cx, cf, cn, dyn, line, irr, scratch, cbuf, False))
        for i in range(n):
            tmp[i] = x[i] + h * k3[i]
        st = max(st, rhs(tmp, k4, P, cx, cf, cn, dyn, line, irr, scratch, cbuf, False))
        total = 0.0
        for i in range(n):
            x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
            total += x[i]
        t = step * h
        if not np.isfinite(total):  # any NaN or infinity makes the sum non-finite
            return STATUS_DIVERGED, n_rec, step
        # diagnostics only where they are recorded or wear is accumulated
        record = step % record_every == 0
        wear_now = accumulate and step % wear_every == 0
        status = rhs(x, k1, P, cx, cf, cn, dyn, line, irr, diag, cbuf, record or wear_now)
        if wear_now and status == 0:
            _accumulate_wear(x, s_prev, h * wear_every, P, diag, law_id, k_tread, k_flange, bin_y0, bin_width,
                             acc_start, acc_end, sec_bounds, wear_mass, wear_angle, work)
            s_prev = x[60]
        if status != 0 and not record:
            status = rhs(x, k1, P, cx, cf, cn, dyn, line, irr, diag, cbuf, True)
        if x[60] >= s_end and not record:
            rhs(x, k1, P, cx, cf, cn, dyn, line, irr, diag, cbuf, True)
        if status == 0 and st != 0:
            status = st
        if step % record_every == 0 or status != 0 or x[60] >= s_end:
            if n_rec < out_t.shape[0]:
                out_t[n_rec] = t
                out_x[n_rec, :] = x
                out_diag[n_rec, :, :] = diag
                n_rec += 1
        if status != 0:
            return status, n_rec, step
        if x[60] >= s_end:
            return STATUS_LINE_END, n_rec, step
    return STATUS_OK, n_rec, n_steps


# Every process runs this module's kernels as loaded from numba's cache, compiled once in a child process
# (railwear._compiled): code compiled in-process rounds differently and would make results depend on it.
from railwear._compiled import ensure_cached  # noqa: E402

ensure_cached()
