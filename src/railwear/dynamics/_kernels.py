"""Compiled right-hand side and integrators of the 30-coordinate vehicle-track model.

Plain float64 arrays only; nothing is allocated inside the step loop. The readable twin that tests
compare against is :func:`railwear.dynamics.equations.rhs_numpy`; the physics is documented there and in
:mod:`railwear.dynamics.equations`. Every array layout (state, parameters ``P``, force-curve rows, the
compact contact table, diagnostics, Jacobian inputs) comes from :mod:`railwear.vehicle.layout` and
:mod:`railwear.dynamics.layout`; the creep forces come from the model that ``P[CREEP_MODEL]`` names
(:mod:`railwear.contact.creep`).

One driver loop, :func:`integrate`, holds recording, stopping and wear accumulation for every method;
the methods are step functions: :func:`rosenbrock_step`, linearly implicit Rosenbrock-W methods given by
their tableau that treat the stiff creep damping of the wheelsets and track masses with an analytic
Jacobian, and :func:`rk4_step`, explicit classical Runge-Kutta, which needs a step below the stability
limit of those creep modes. Adding a method: a step function with the same contract and its branch in
:func:`integrate`, plus its entry in ``railwear.dynamics.simulation.INTEGRATORS``.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from railwear.contact._creep_kernels import creep_forces, kalker_linear
from railwear.contact.creep import MAX_CREEP_PARAMETERS
from railwear.dynamics._kalker import kalker_at
from railwear.contact.layout import APPROACH_LEVEL0, KIK_PIOTROWSKI, LEVEL_EXPONENTS, N_APPROACH_LEVELS, NO_PATCH_LOG
from railwear.dynamics.layout import (A_B, A_C, B0, C_PX0, C_PY0, C_SX, C_SY, C_T, C_YAW, CLIMB_LIMIT, CREEP_MODEL,
                                      CREEP_PARAM0, D_DF, D_DT, D_TPSI, D_TY, F_LA, F_LB, F_LN,
                                      NORMAL_MODEL, T_CHI, T_LA, T_LB, T_LN,
                                      CURVE_BUMP, CURVE_PX0, CURVE_PY0, CURVE_SX, CURVE_SY, D_A, D_AF, D_ANG, D_ANGF,
                                      D_B, D_BF, D_FS, D_FX, D_FY, D_GX, D_GY, D_MZ, D_NF, D_NT, D_P, D_PEN, D_PHI,
                                      D_Q, D_R, D_S, D_VS, D_WY, D_WYF, D_Y, E_MOD, F_AB, F_CHI, F_COS, F_GAP, F_M,
                                      F_N, F_R, F_SIN, F_WY, F_X, F_Y, G_MOD, GRAVITY, H_COG, I_B, I_C, I_WY, I_WZ,
                                      IRR_DS, IRR_S0, J_CF, J_COS, J_D, J_F11, J_F22, J_F23, J_KF, J_PEN, J_R,
                                      J_X, K_T, K_YAW,
                                      L_CANT, L_DKAPPA, L_KAPPA, L_SPEED, LINE_DS, LINE_S0, M_B, M_C, M_T, M_W, MU,
                                      MU_F, N_DIAG, N_DYN, N_JAC, NU, Q0, R0, STATUS_DIVERGED, STATUS_FLANGE_CLIMB,
                                      STATUS_LINE_END, STATUS_OK, STATUS_OUTSIDE_TABLE, T_AB, T_C11, T_C22, T_C23,
                                      T_COS, T_M, T_N, T_R, T_SIN, T_WY, T_X, T_Y, TAB_DPSI, TAB_DY, TAB_PSI0,
                                      TAB_Y0, TOTAL_MASS, V_REG, I_CX, I_CY, I_BX, I_BY, K_PZ, C_PZ, K_SZ, C_SZ,
                                      K_ARB, H_C, H_BF, H_S, H_P, IRR_Z_RIGHT, IRR_ZZ_RIGHT)
from railwear.vehicle.layout import (BOGIE0, BOGIE_STRIDE, N_DOF, N_STATE_SPATIAL, N_VERTICAL, N_WHEELS,
                                     N_WHEELSETS, S_INDEX, TRACK0, TRACK_STRIDE, VERTICAL0, VERTICAL_RATE0,
                                     VERTICAL_STRIDE, WHEELSET0, WHEELSET_STRIDE, WS_PSI, WS_SPIN, WS_X, WS_Y)
from railwear.wear._kernels import accumulate
from railwear.wear.accumulation import ACC_ACTIVE

#: Integrator ids of the compiled driver (railwear.dynamics.simulation.INTEGRATORS names them).
METHOD_ROSENBROCK, METHOD_RK4 = 0, 1


# The step loop and the functions it calls in every step are compiled without numba's runtime reference
# counting (its ``_nrt`` option, False): none of them allocates, every array they see is allocated by
# their caller (integrate), and the atomic increment and decrement of an array's count on every call and
# every view (``dyn[w]``, ``x[0:N_DOF]``) took a quarter of the compiled time of a step (perf, spatial
# model, 2026-12-25); without them the spatial model's kernel runs 1.18-1.29 times as fast, to the same
# bits (docs/dynamics.md). The wear, creep and contact-search kernels are compiled the same way.
# No fast-math, here or in any kernel: with reassociation allowed, LLVM orders sums differently in each
# kernel that links the right-hand side, and which copy a process ran depended on which kernel it loaded
# first (a 1e-16 difference that the wear loop amplifies); strict IEEE arithmetic rounds alike in every
# context, at 6-15 % of speed. (No-NaN / no-infinity assumptions would also hide a diverging state.)
#: Creepage [-] below which the Jacobian's saturation factor is taken at this creepage: where the
#: friction limit is reached at creepages far below it (mu -> 0) the secant would flip between the
#: linear coefficient and zero from one step to the next; at mu N = 24 kN the limit lies at 3e-3.
JACOBIAN_CREEPAGE_FLOOR = 1e-4
#: Floor of cos(flange contact angle) [-] where the normal gap is turned into a vertical one: 89.9 degrees, so
#: that a flange face tabulated as vertical still gives a finite lowering.
MIN_FLANGE_COS = 1.7e-3
#: Largest h omega [-] of a flange contact's spring between the wheelset and its track mass that one
#: Rosenbrock step takes; a stiffer contact splits the step (:func:`flange_substeps`). ROS2 damps a linear
#: stiff mode at any h omega (L-stable), but a worn flange face of 86-88 degrees, where the conformal
#: patch's stiffness rises from 1e9 to 9e9 N/m within 30 um of approach, kept up a step-to-step limit
#: cycle at h omega = 6.9 (flange forces of 200-470 kN, (Y/Q)2m 5.0 where h / 4 gives 0.47 with 40 kN;
#: h / 2, h omega = 3.4, gives 0.53): the default case's start design, optimisation fidelity, last stage.
#: 4 leaves ordinary flanging (J_KF up to 3e9 N/m, h omega <= 3.7 at the default step) to one step.
FLANGE_H_OMEGA = 2.0
#: Most sub-steps a flange contact splits a Rosenbrock step into.
FLANGE_SUBSTEPS_MAX = 32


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
def _grid_place(n, s0, ds, s):
    """Interval i and fraction f in [0, 1] of ``s`` [m] on a uniform grid of ``n`` points from ``s0`` every
    ``ds`` [m] (the end intervals extend)."""
    t = (s - s0) / ds
    i = int(t) if t > 0.0 else 0
    if i > n - 2:
        i = n - 2
    f = t - i
    if f < 0.0:
        f = 0.0
    elif f > 1.0:
        f = 1.0
    return i, f


@njit(cache=True, inline="always")
def _row_at(grid, row, i, f, ds):
    """Row ``row`` of a uniform grid and its slope d/ds at the place (i, f) of `_grid_place`."""
    slope = (grid[row, i + 1] - grid[row, i]) / ds
    return grid[row, i] + slope * ds * f, slope


@njit(cache=True, inline="always")
def _irregularity_at(irr, side, s0, ds, s):
    """Row ``side`` of a uniform grid (a rail irregularity [m], or a row of the sampled line) and its
    slope d/ds at ``s``, linear between grid points."""
    i, f = _grid_place(irr.shape[1], s0, ds, s)
    return _row_at(irr, side, i, f, ds)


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


_LN2 = np.log(2.0)
_TOP = N_APPROACH_LEVELS - 1


@njit(cache=True, inline="always")
def _node_weights(dyn, y0, dy, psi0, dpsi, y, psi):
    """Nodes and bilinear weights of (y, psi) in a wheelset's compact table (inside it, as _lookup found):
    (i_psi, i_y, i_psi + 1 or i_psi, w00, w01, w10, w11)."""
    ny = dyn.shape[1]
    npsi = dyn.shape[0]
    ty = (y - y0) / dy
    iy = min(int(ty), ny - 2)
    fy = ty - iy
    ip = 0
    fp = 0.0
    ip1 = 0
    if npsi > 1:
        tp = (psi - psi0) / dpsi
        ip = min(int(tp), npsi - 2)
        fp = tp - ip
        ip1 = ip + 1
    return ip, iy, ip1, (1.0 - fy) * (1.0 - fp), fy * (1.0 - fp), (1.0 - fy) * fp, fy * fp


@njit(cache=True, inline="always")
def _fill(dyn, side, nodes, out, first, stop):
    """out[first:stop] = the columns first..stop-1 interpolated with the nodes and weights of _node_weights."""
    ip, iy, ip1, w00, w01, w10, w11 = nodes
    for k in range(first, stop):
        out[k] = (w00 * dyn[ip, iy, side, k] + w01 * dyn[ip, iy + 1, side, k]
                  + w10 * dyn[ip1, iy, side, k] + w11 * dyn[ip1, iy + 1, side, k])


@njit(cache=True, inline="always")
def _level_bracket(u):
    """First of the two levels that level_value reads at u."""
    if u <= 0.0:
        return 0
    if u >= _TOP:
        return _TOP - 1
    return int(u)


@njit(cache=True, inline="always")
def _cbrt(x):
    """Cube root of x >= 0 (0 for x <= 0) to a few ulp: exponent third by integer division of the bit
    pattern, then two Halley steps (cubic convergence from the ~3 % first guess); half the time of the
    libm call, which was a fifth of the right-hand side."""
    if not x > 0.0:
        return 0.0
    y = np.int64(np.int64(np.float64(x).view(np.int64)) // 3 + 3071306043645493248).view(np.float64)
    for _ in range(2):
        y3 = y * y * y
        y = y * (y3 + 2.0 * x) / (2.0 * y3 + x)
    return y


@njit(cache=True, inline="always")
def level_value(cb, col, u, exponent):
    """ln of a patch-curve quantity at u = log2(approach / APPROACH_LEVEL0) from its levels cb[col:col +
    N_APPROACH_LEVELS]: linear in u between levels (a power law in the approach), Hertz's ``exponent``
    below the first level, the last segment's slope beyond the last."""
    if u <= 0.0:
        return cb[col] + exponent * _LN2 * u
    if u >= _TOP:
        return cb[col + _TOP] + (cb[col + _TOP] - cb[col + _TOP - 1]) * (u - _TOP)
    i = int(u)
    return cb[col + i] + (cb[col + i + 1] - cb[col + i]) * (u - i)


@njit(cache=True, inline="always")
def level_slope(cb, col, u, exponent):
    """d ln(quantity) / d ln(approach) [-] of :func:`level_value` at u."""
    if u <= 0.0:
        return exponent
    if u >= _TOP:
        return (cb[col + _TOP] - cb[col + _TOP - 1]) / _LN2
    i = int(u)
    return (cb[col + i + 1] - cb[col + i]) / _LN2


@njit(cache=True, inline="always")
def level_inverse(cb, col, target, exponent):
    """u at which the (increasing) ln N curve of cb[col:...] reaches ``target`` [ln N]."""
    if target <= cb[col]:
        return (target - cb[col]) / (exponent * _LN2)
    for i in range(_TOP):
        if target <= cb[col + i + 1]:
            rise = cb[col + i + 1] - cb[col + i]
            return i + ((target - cb[col + i]) / rise if rise > 0.0 else 0.0)
    rise = cb[col + _TOP] - cb[col + _TOP - 1]
    return _TOP + (target - cb[col + _TOP]) / (rise if rise > 0.0 else exponent * _LN2)


@njit(cache=True, inline="always")
def tread_only_level(cb, load, cos_t):
    """u = log2(approach / APPROACH_LEVEL0) at which the tread patch alone carries ``load`` [N] > 0; its
    vertical approach is APPROACH_LEVEL0 2^u / cos(gamma_t)."""
    return level_inverse(cb, T_LN, np.log(load / cos_t), LEVEL_EXPONENTS[0])


@njit(cache=True, inline="always")
def load_split(cb, load, cos_t, gap_f, cos_f, vertical_f, u0):
    """Split a vertical wheel load between the tread and flange patches by their common rigid approach.

    The wheel is rigid: lowered by the vertical approach dv below the tread's first touch, the tread's
    normal approach is dv cos(gamma_t) and the flange's (dv - gap_f) cos(gamma_f), with ``gap_f`` [m] its
    vertical gap at dv = 0. dv solves N_t cos(gamma_t) + N_f ``vertical_f`` = ``load`` [N] with the
    patch curves N(approach) of cb (ln N per level); ``vertical_f`` [-] is the flange force's vertical
    component per newton of normal force (friction included). Safeguarded Newton: the tread-only
    solution bounds dv from above, the flange's first touch (dv = gap_f) from below; for dv < 0 the
    tread has lifted and the flange carries the whole load. Returns (N_t [N], N_f [N], tread
    approach [m], flange approach [m], vertical approach [m], u of the tread approach, u of the flange
    approach) with u = log2(approach / APPROACH_LEVEL0), 0 for a patch without load.
    """
    if not load > 0.0:
        return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    e_n = LEVEL_EXPONENTS[0]
    dt = APPROACH_LEVEL0 * np.exp(u0 * _LN2)
    dv = dt / cos_t
    if cb[F_LN] <= 0.5 * NO_PATCH_LOG or dv <= gap_f:
        return load / cos_t, 0.0, dt, 0.0, dv, u0, 0.0
    lo = gap_f  # below it the flange is off too; between gap_f and 0 the flange alone carries (tread lifted)
    hi = dv
    n_t = 0.0
    n_f = 0.0
    inv0 = 1.0 / APPROACH_LEVEL0
    for _ in range(60):
        f = -load
        df = 0.0
        if dv > 0.0:
            ut = np.log(dv * cos_t * inv0) / _LN2
            n_t = np.exp(level_value(cb, T_LN, ut, e_n))
            f += n_t * cos_t
            df += n_t * cos_t * level_slope(cb, T_LN, ut, e_n) / dv
        n_f = 0.0
        if dv > gap_f:
            uf = np.log((dv - gap_f) * cos_f * inv0) / _LN2
            n_f = np.exp(level_value(cb, F_LN, uf, e_n))
            f += n_f * vertical_f
            df += n_f * vertical_f * level_slope(cb, F_LN, uf, e_n) / (dv - gap_f)
        if f > 0.0:
            hi = dv
        else:
            lo = dv
        if abs(f) <= 1e-13 * load or hi - lo <= 1e-15 * abs(hi):
            break
        step = dv - f / df if df > 0.0 else lo
        dv = step if lo < step < hi else 0.5 * (lo + hi)
    ut = 0.0
    if dv > 0.0:
        n_t = (load - n_f * vertical_f) / cos_t  # the balance exact to round-off
        ut = np.log(dv * cos_t * inv0) / _LN2
    else:
        n_t = 0.0
        n_f = load / vertical_f
    uf = np.log((dv - gap_f) * cos_f * inv0) / _LN2 if dv > gap_f else 0.0
    return (n_t, n_f, dv * cos_t if dv > 0.0 else 0.0, (dv - gap_f) * cos_f if dv > gap_f else 0.0, dv, ut,
            uf)


@njit(cache=True, inline="always")
def _friction_damping(n_f, cos_f, vyf, vreg, mu_f):
    """Lateral damping [N s/m] of the flange's regularised sliding friction -mu N v / sqrt(v^2 + v_reg^2)
    on the wheelset's lateral velocity: its slip's lateral component is cos(gamma_f) times that velocity,
    and its force acts with cos(gamma_f) laterally; ``vreg`` [m/s] is the regularised slip speed."""
    return mu_f * n_f * cos_f * cos_f * (vreg * vreg - vyf * vyf) / (vreg * vreg * vreg)


@njit(cache=True, inline="always")
def flange_lateral_jacobian(n_t, n_f, dv, gap_f, cos_t, cos_f, sin_f, vertical_f, vyf, vreg, mu_f, e_t, e_f):
    """Lateral stiffness [N/m] and damping [N s/m] of a flange contact of the load split (`load_split`)
    between the wheelset and its track mass, for the Rosenbrock Jacobian.

    A rigid lateral shift dy towards the flange closes its normal gap by sin(gamma_f) dy, its vertical
    gap gap_f by tan(gamma_f) dy. The wheel load is held (the wheel is lowered by dv until the patches
    carry it), so the flange's normal force grows by the series combination of the two patches'
    vertical stiffnesses, dN/d dv = e N / (the patch's vertical approach) with ``e_t``, ``e_f`` [-] the
    slopes d ln N / d ln(approach) of their patch curves there; its lateral component adds
    sin(gamma_f). Left out: the wheelset's roll and lift with the shift, which the table holds and which
    slow the gap's closing, and the change of the contact angles, of the flange's patch curve and of
    the friction along the shift (in a steady 300 m curve J is 21 % above the tangent,
    tests/unit/test_rosenbrock.py). A W-method keeps its order for any J (Hairer & Wanner, Solving ODEs
    II, sec. IV.7); J only has to hold the stiff part."""
    s_t = e_t * n_t / dv
    s_f = e_f * n_f / (dv - gap_f)
    dn_dgap = s_f * s_t * cos_t / (s_t * cos_t + s_f * vertical_f)
    k_f = sin_f * sin_f / max(cos_f, MIN_FLANGE_COS) * dn_dgap
    return k_f, _friction_damping(n_f, cos_f, vyf, vreg, mu_f)


@njit(cache=True, inline="always")
def creep_secant(model, a, b, normal_force, gx, gy, phi, friction, shear_modulus, c11, c22, c23, rolling_speed,
                 parameters, secant, f11, f22, f23):
    """Secant factor [-] of the creep model for the Rosenbrock Jacobian's creep damping: the model's
    ``secant`` |F| / |F_lin| at the creepages, or where Kalker's linear force (f11, f22 [N], f23 [N m]) is
    below that of a longitudinal creepage of JACOBIAN_CREEPAGE_FLOOR, the model's secant there (the
    model is called again). The secant bounds the tangent of a saturating law from above; 0 without
    contact."""
    lin_x = -f11 * gx
    lin_y = -f22 * gy - f23 * phi
    f_lin = np.sqrt(lin_x * lin_x + lin_y * lin_y)
    f_floor = f11 * JACOBIAN_CREEPAGE_FLOOR
    if not f_floor > 0.0:
        return 0.0
    if f_lin >= f_floor:
        return secant
    return creep_forces(model, a, b, normal_force, JACOBIAN_CREEPAGE_FLOOR, 0.0, 0.0, friction, shear_modulus,
                        c11, c22, c23, rolling_speed, parameters)[3]


@njit(cache=True, inline="always")
def _vertical_force(Qz, body, X, lever, force):
    """Add a vertical force ``force`` [N] (positive downwards) acting at ``X`` [m] ahead of sprung body
    ``body``'s centre of gravity and ``lever`` [m] to its right (in the rolled body) to its generalised
    forces: z, roll (M_x = y F_z) and pitch (M_y = -x F_z)."""
    r = VERTICAL_STRIDE * body
    Qz[r] += force
    Qz[r + 1] += lever * force
    Qz[r + 2] -= X * force


@njit(cache=True, inline="always")
def _secondary_vertical(zq, zv, Qz, P, line, s_c, V):
    """The spatial model's gravity on the three sprung bodies and its secondary vertical springs and
    dampers with the anti-roll bars (railwear.dynamics.equations, "Spatial model"); adds to ``Qz``. Each
    body's roll is counted from the track plane at its own place, so the design cant's change between
    the car body's and a bogie's place (a transition's twist) rolls the frame against the body. Returns
    the vertical force [N] of each bogie's two secondary springs together (for their shear moments)."""
    g = P[GRAVITY]
    cant_c, cant_slope_c = _irregularity_at(line, L_CANT, P[LINE_S0], P[LINE_DS], s_c)
    z_cs = P[H_C] - P[H_S]
    z_bs = P[H_BF] - P[H_S]
    preload = 0.25 * P[M_C] * g  # static force of each secondary side spring [N]
    Qz[0] += P[M_C] * g
    total_0 = 0.0
    total_1 = 0.0
    for j in range(2):
        rb = VERTICAL_STRIDE * (1 + j)
        Qz[rb] += P[M_B] * g
        X = P[A_C] if j == 0 else -P[A_C]
        cant_b, cant_slope_b = _irregularity_at(line, L_CANT, P[LINE_S0], P[LINE_DS], s_c + X)
        roll_b = zq[rb + 1] + (cant_b - cant_c)  # the frame's roll seen from the car body's track plane
        roll_rate_b = zv[rb + 1] + V * (cant_slope_b - cant_slope_c)
        for side in range(2):
            Y = P[D_S] if side == 0 else -P[D_S]
            top = zq[0] + Y * zq[1] - X * zq[2]
            top_rate = zv[0] + Y * zv[1] - X * zv[2]
            bottom = zq[rb] + Y * roll_b
            bottom_rate = zv[rb] + Y * roll_rate_b
            force = preload + P[K_SZ] * (top - bottom) + P[C_SZ] * (top_rate - bottom_rate)
            # upwards on the car body, downwards on the frame; levers in the rolled bodies
            _vertical_force(Qz, 0, X, Y - z_cs * zq[1], -force)
            _vertical_force(Qz, 1 + j, 0.0, Y - z_bs * zq[rb + 1], force)
            if j == 0:
                total_0 += force
            else:
                total_1 += force
        torque = P[K_ARB] * (zq[1] - roll_b)
        Qz[1] -= torque
        Qz[rb + 1] += torque
    return total_0, total_1


@njit(cache=True, inline="always")
def _axlebox_vertical(zq, zv, Qz, P, line, irr, s_w, V, j, Xw, i_irr, f_irr):
    """The spatial model's primary vertical springs and dampers of one wheelset (bogie ``j``, ``Xw`` [m]
    ahead of its centre, at ``s_w`` [m]): its axleboxes follow the rails' heights (the wheelset has no
    vertical coordinate of its own) and the design cant there against the cant at the bogie's centre
    (twist). ``i_irr``, ``f_irr``: the place of ``s_w`` on the irregularity grid (`_grid_place`). Adds the
    forces to the frame's generalised forces in ``Qz``; returns the total force on the right and the left
    axlebox [N], static preload included, positive downwards."""
    rb = VERTICAL_STRIDE * (1 + j)
    z_bp = P[H_BF] - P[H_P]
    preload = 0.25 * (P[M_B] + 0.5 * P[M_C]) * P[GRAVITY]
    z_r, slope_r = _row_at(irr, IRR_Z_RIGHT, i_irr, f_irr, P[IRR_DS])
    z_l, slope_l = _row_at(irr, IRR_Z_RIGHT + 1, i_irr, f_irr, P[IRR_DS])
    cant_w, cant_slope_w = _irregularity_at(line, L_CANT, P[LINE_S0], P[LINE_DS], s_w)
    cant_b, cant_slope_b = _irregularity_at(line, L_CANT, P[LINE_S0], P[LINE_DS], s_w - Xw)
    f_r = 0.0
    f_l = 0.0
    for side in range(2):
        Y = P[D_P] if side == 0 else -P[D_P]
        share = 0.5 * Y / P[B0]  # the axlebox on the wheelset's line through the two rails' heights
        box = 0.5 * (z_r + z_l) + share * (z_r - z_l) + Y * (cant_w - cant_b)
        box_rate = V * (0.5 * (slope_r + slope_l) + share * (slope_r - slope_l) + Y * (cant_slope_w - cant_slope_b))
        frame = zq[rb] + Y * zq[rb + 1] - Xw * zq[rb + 2]
        frame_rate = zv[rb] + Y * zv[rb + 1] - Xw * zv[rb + 2]
        force = preload + P[K_PZ] * (frame - box) + P[C_PZ] * (frame_rate - box_rate)
        _vertical_force(Qz, 1 + j, Xw, Y - z_bp * zq[rb + 1], -force)
        if side == 0:
            f_r = force
        else:
            f_l = force
    return f_r, f_l


@njit(cache=True, error_model="numpy", _nrt=False)
def rhs(x, dx, P, cx, cf, cn, dyn, line, irr, diag, cbuf, jac, want_diag=True):
    """Time derivative ``dx`` of the state ``x``; per-wheel diagnostics into ``diag``; returns a status.

    A state of N_STATE_SPATIAL values is the spatial model's (vertical coordinates appended after s, and
    the irregularity's vertical rows used); one of N_STATE values the lateral model's.

    ``dyn`` holds one compact contact table per wheelset [wheelset, i_psi, i_y, side, column] (worn wheels
    differ; N_DYN columns, and N_LEVEL_COLUMNS more with the non-Hertzian normal model); ``cbuf`` (as many
    as ``dyn`` has columns) is scratch space; ``jac`` (8, N_JAC) receives each wheel's creep damping
    and flange penetration (J_* indices) for the Rosenbrock integrator.
    """
    if cbuf.shape[0] < dyn.shape[4]:
        raise ValueError("rhs: cbuf must hold as many values as the compact table has columns")
    for i in range(dx.shape[0]):
        dx[i] = 0.0
    s_c = x[S_INDEX]
    V = _grid(line, L_SPEED, P[LINE_S0], P[LINE_DS], s_c)
    g = P[GRAVITY]
    a_c, a_b = P[A_C], P[A_B]
    # generalised forces accumulate in dx[30:60], divided by the masses at the end
    Qf = dx[N_DOF:2 * N_DOF]
    q = x[0:N_DOF]
    v = x[N_DOF:2 * N_DOF]

    # ------------------------------------------------------------ spatial model: vertical coordinates
    spatial = x.shape[0] >= N_STATE_SPATIAL
    zq = x[VERTICAL0:VERTICAL0 + N_VERTICAL] if spatial else x[0:0]
    zv = x[VERTICAL_RATE0:VERTICAL_RATE0 + N_VERTICAL] if spatial else x[0:0]
    Qz = dx[VERTICAL_RATE0:VERTICAL_RATE0 + N_VERTICAL] if spatial else dx[0:0]
    # heights of the suspension below each body's centre of gravity [m] (z downwards: positive below)
    z_cs = P[H_C] - P[H_S]
    z_bs = P[H_BF] - P[H_S]
    z_bp = P[H_BF] - P[H_P]
    secondary_load_0 = 0.0
    secondary_load_1 = 0.0
    if spatial:
        secondary_load_0, secondary_load_1 = _secondary_vertical(zq, zv, Qz, P, line, s_c, V)

    # ------------------------------------------------------------ secondary suspension
    for j in range(2):
        X = a_c if j == 0 else -a_c
        km = _grid(line, L_KAPPA, P[LINE_S0], P[LINE_DS], s_c + 0.5 * X)
        iy = BOGIE0 + BOGIE_STRIDE * j
        ip = iy + 1
        dy = (0.5 * km * X * X + q[iy]) - (q[0] + X * q[1])
        dy_rate = v[iy] - v[0] - X * v[1]
        if spatial:  # the spring ends lie below (car body) and above (frame) the centres of gravity
            rb, rc = VERTICAL_STRIDE * (1 + j) + 1, 1
            dy += -z_bs * zq[rb] + z_cs * zq[rc]
            dy_rate += -z_bs * zv[rb] + z_cs * zv[rc]
        dpsi = q[ip] + km * X - q[1]
        dpsi_rate = v[ip] - v[1]
        f_lat = _curve(cx, cf, cn, CURVE_SY, dy) + P[C_SY] * dy_rate + _curve(cx, cf, cn, CURVE_BUMP, dy)
        Qf[iy] -= f_lat
        Qf[0] += f_lat
        Qf[1] += f_lat * X
        if spatial:
            Qz[rc] -= z_cs * f_lat
            Qz[rb] -= z_bs * (-f_lat)
            # the sheared springs' end moments: their vertical force F acts at the two ends' lateral
            # places, dy apart, a couple F dy that the springs' ends take back, half on each body (so the
            # car body's lateral shift on its secondary moves its weight towards the outer wheels)
            shear = 0.5 * (secondary_load_0 if j == 0 else secondary_load_1) * dy
            Qz[rc] -= shear
            Qz[rb] -= shear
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
    model = int(P[CREEP_MODEL])
    creep_parameters = P[CREEP_PARAM0:CREEP_PARAM0 + MAX_CREEP_PARAMETERS]
    normal_model = int(P[NORMAL_MODEL])
    for w in range(N_WHEELSETS):
        j = w // 2
        Xb = a_c if j == 0 else -a_c
        Xw = a_b if w % 2 == 0 else -a_b
        iyb = BOGIE0 + BOGIE_STRIDE * j
        ipb = iyb + 1
        base = WHEELSET0 + WHEELSET_STRIDE * w
        iy, ip, ib, ix = base + WS_Y, base + WS_PSI, base + WS_SPIN, base + WS_X
        km = _grid(line, L_KAPPA, P[LINE_S0], P[LINE_DS], s_c + Xb + 0.5 * Xw)
        dy = (0.5 * km * Xw * Xw + q[iy]) - (q[iyb] + Xw * q[ipb])
        dy_rate = v[iy] - v[iyb] - Xw * v[ipb]
        rb = VERTICAL_STRIDE * (1 + j)
        if spatial:  # the frame's end of the axlebox guidance lies z_bp below its centre of gravity
            dy += z_bp * zq[rb + 1]
            dy_rate += z_bp * zv[rb + 1]
        dpsi = q[ip] + km * Xw - q[ipb]
        dpsi_rate = v[ip] - v[ipb]
        lateral_on_axle = 0.0  # the guidance's lateral force on the wheelset [N], for its roll balance
        for side in range(2):
            k = 2 * w + side
            f = _curve(cx, cf, cn, CURVE_PY0 + k, dy) + P[C_PY0 + k] * dy_rate
            Qf[iy] -= f
            Qf[iyb] += f
            Qf[ipb] += f * Xw
            lateral_on_axle -= f
            Y = P[D_P] if side == 0 else -P[D_P]
            dxl = q[ix] - Y * dpsi
            dxl_rate = v[ix] - Y * dpsi_rate
            fl = _curve(cx, cf, cn, CURVE_PX0 + k, dxl) + P[C_PX0 + k] * dxl_rate
            Qf[ix] -= fl
            Qf[ip] += fl * Y
            Qf[ipb] -= fl * Y
            if spatial:
                Qz[rb + 1] -= z_bp * f
                Qz[rb + 2] += z_bp * fl

        s_w = s_c + Xb + Xw
        kappa, cant, dkappa_w = _line_at(line, P[LINE_S0], P[LINE_DS], s_w)
        a_nc = V * V * kappa - g * cant
        transfer = 0.25 * P[TOTAL_MASS] * a_nc * P[H_COG] / (2.0 * P[B0])
        load_mean = 0.0
        load_half_difference = 0.0
        # every rail row at the wheelset from one place on the irregularity grid
        i_irr, f_irr = _grid_place(irr.shape[1], P[IRR_S0], P[IRR_DS], s_w)
        if spatial:
            # the wheelset follows the rails: its vertical balance, and its roll balance about the rails
            # with the axleboxes' vertical forces at +-D_P, the guidance's lateral force at the primary's
            # height, the wheelset's pseudo-force at its axle and its roll inertia (I_xx = I_zz of an
            # axisymmetric wheelset)
            f_r, f_l = _axlebox_vertical(zq, zv, Qz, P, line, irr, s_w, V, j, Xw, i_irr, f_irr)
            shear = 0.5 * (f_r + f_l) * dy  # the guidance's end moments (as the secondary's), half each
            Qz[rb + 1] -= shear
            # the wheelset's vertical and roll accelerations, V^2 times the rails' vertical curvature
            zz_r, _ = _row_at(irr, IRR_ZZ_RIGHT, i_irr, f_irr, P[IRR_DS])
            zz_l, _ = _row_at(irr, IRR_ZZ_RIGHT + 1, i_irr, f_irr, P[IRR_DS])
            accel = 0.5 * V * V * (zz_r + zz_l)
            roll_accel = 0.5 * V * V * (zz_r - zz_l) / P[B0]
            load_mean = 0.5 * (P[M_W] * (g - accel) + f_r + f_l)
            load_half_difference = 0.5 * (P[H_P] * lateral_on_axle - P[R0] * P[M_W] * a_nc
                                          + P[D_P] * (f_r - f_l) - P[I_WZ] * roll_accel - shear) / P[B0]
        omega_z = v[ip] + V * kappa
        for side in range(2):
            sk = 1.0 if side == 0 else -1.0
            k = 2 * w + side
            it = TRACK0 + TRACK_STRIDE * w + side
            y_irr, irr_slope = _row_at(irr, side, i_irr, f_irr, P[IRR_DS])
            y_irr_rate = V * irr_slope
            y_rail = q[it] + y_irr
            y_rail_rate = v[it] + y_irr_rate
            y_rel = q[iy] - y_rail
            if not _lookup(dyn[w], P[TAB_Y0], P[TAB_DY], P[TAB_PSI0], P[TAB_DPSI], y_rel, q[ip], side, cbuf):
                status = STATUS_OUTSIDE_TABLE
                for j in range(N_JAC):
                    jac[k, j] = 0.0
                jac[k, J_PEN] = 1.0  # outside the table counts as contact: the RK4 path reports it
                continue
            Qk = load_mean + sk * load_half_difference if spatial else P[Q0] - sk * transfer
            r_f = cbuf[F_R]
            cos_f = cbuf[F_COS]
            sin_f = cbuf[F_SIN]
            r_t = cbuf[T_R]
            cos_t = cbuf[T_COS]
            sin_t = cbuf[T_SIN]
            inv_cos_t = 1.0 / cos_t
            n_f = 0.0
            ffx = 0.0
            ffy = 0.0
            vs = 0.0
            k_f = 0.0
            c_f = 0.0
            b_f = 0.0
            a_f = 0.0
            delta_f = 0.0
            if normal_model == KIK_PIOTROWSKI:
                # ---------------- non-Hertzian patches: the load split by the common approach, then each
                # patch's equivalent ellipse from its curve at its own approach
                # only the columns needed: the tread's ln N, the flange's where the tread-only approach
                # reaches the flange, and each patch's ln a, ln b at its own approach's bracket
                nodes = _node_weights(dyn[w], P[TAB_Y0], P[TAB_DY], P[TAB_PSI0], P[TAB_DPSI], y_rel, q[ip])
                _fill(dyn[w], side, nodes, cbuf, T_LN, T_LN + N_APPROACH_LEVELS)
                u0 = tread_only_level(cbuf, Qk, cos_t) if Qk > 0.0 else 0.0
                vxf = 0.0
                vyf = 0.0
                vreg = 1.0
                vertical_f = cos_f
                # the flange's gap enters as the vertical lowering that closes it: its normal gap (which
                # a lateral shift changes smoothly even on a steep face) over cos(gamma_f)
                gap_f = cbuf[F_GAP] / max(cos_f, MIN_FLANGE_COS)
                if Qk > 0.0 and APPROACH_LEVEL0 * np.exp(u0 * _LN2) / cos_t > gap_f:
                    _fill(dyn[w], side, nodes, cbuf, F_LN, F_LN + N_APPROACH_LEVELS)
                    d_f = cbuf[F_Y] - y_rel
                    vxf = (V * (1.0 - kappa * (cbuf[F_Y] + y_rail)) + v[ix] - d_f * v[ip]
                           - r_f * (spin_rate_nominal + v[ib]))
                    vyf = sk * (v[iy] - y_rail_rate - V * q[ip] * r_f * inv_r0 + cbuf[F_X] * omega_z) * cos_f
                    vreg = np.sqrt(vxf * vxf + vyf * vyf + P[V_REG] * P[V_REG])
                    vertical_f = cos_f - P[MU_F] * vyf / vreg * sin_f
                    if vertical_f < 0.1 * cos_f:  # friction lifting the flange: keep the split well posed
                        vertical_f = 0.1 * cos_f
                else:  # the tread alone carries: the flange's columns and slip are not needed
                    cbuf[F_LN] = NO_PATCH_LOG
                n_t, n_f, delta_t, delta_f, dv, ut, uf = load_split(cbuf, Qk, cos_t, gap_f, cos_f, vertical_f, u0)
                pen = (dv - gap_f) * cos_f
                if n_f > 0.0:
                    vs = np.sqrt(vxf * vxf + vyf * vyf)
                    ffx = -P[MU_F] * n_f * vxf / vreg
                    ffy = -P[MU_F] * n_f * vyf / vreg
                    if n_t > 0.0:
                        k_f, c_f = flange_lateral_jacobian(n_t, n_f, dv, gap_f, cos_t, cos_f, sin_f, vertical_f,
                                                           vyf, vreg, P[MU_F],
                                                           level_slope(cbuf, T_LN, ut, LEVEL_EXPONENTS[0]),
                                                           level_slope(cbuf, F_LN, uf, LEVEL_EXPONENTS[0]))
                    j = _level_bracket(uf)
                    _fill(dyn[w], side, nodes, cbuf, F_LA + j, F_LA + j + 2)
                    _fill(dyn[w], side, nodes, cbuf, F_LB + j, F_LB + j + 2)
                    a_f = np.exp(level_value(cbuf, F_LA, uf, LEVEL_EXPONENTS[1]))
                    b_f = np.exp(level_value(cbuf, F_LB, uf, LEVEL_EXPONENTS[2]))
                    if pen > P[CLIMB_LIMIT]:
                        status = STATUS_FLANGE_CLIMB
                a = 0.0
                b = 0.0
                c11 = 0.0
                c22 = 0.0
                c23 = 0.0
                if delta_t > 0.0:
                    j = _level_bracket(ut)
                    _fill(dyn[w], side, nodes, cbuf, T_LA + j, T_LA + j + 2)
                    _fill(dyn[w], side, nodes, cbuf, T_LB + j, T_LB + j + 2)
                    ln_a = level_value(cbuf, T_LA, ut, LEVEL_EXPONENTS[1])
                    ln_b = level_value(cbuf, T_LB, ut, LEVEL_EXPONENTS[2])
                    a = np.exp(ln_a)
                    b = np.exp(ln_b)
                    c11, c22, c23 = kalker_at(P, ln_a - ln_b)
                h_f = ffy * cos_f - n_f * sin_f
            else:
                # ---------------- flange contact: Hertzian normal force from the penetration, sliding friction
                pen = -cbuf[F_GAP]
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
                    # the Jacobian: the Hertzian spring's tangent 3/2 N / pen along the normal's lateral
                    # component (a rigid shift closes the normal gap by sin(gamma_f) dy), and the sliding
                    # friction's lateral damping
                    k_f = 1.5 * n_f / pen * sin_f * sin_f
                    c_f = _friction_damping(n_f, cos_f, vyf, vreg, P[MU_F])
                    c = _cbrt(hertz * n_f / cbuf[F_AB])
                    b_f = cbuf[F_N] * c
                    a_f = cbuf[F_M] * c
                    delta_f = pen
                    if pen > P[CLIMB_LIMIT]:
                        status = STATUS_FLANGE_CLIMB
                h_f = ffy * cos_f - n_f * sin_f
                vert_f = ffy * sin_f + n_f * cos_f
                # ---------------- tread contact: Hertz patch
                n_t = (Qk - vert_f) * inv_cos_t
                if n_t < 0.0:
                    n_t = 0.0
                c = _cbrt(hertz * n_t / cbuf[T_AB])
                a = cbuf[T_M] * c
                b = cbuf[T_N] * c
                c11 = cbuf[T_C11]
                c22 = cbuf[T_C22]
                c23 = cbuf[T_C23]
                delta_t = 0.0  # the Hertz approach chi N^(2/3) is only computed for the diagnostics
            # ---------------- tread creep forces from the chosen creep model
            d_t = cbuf[T_Y] - y_rel
            gx = (V * (1.0 - kappa * (cbuf[T_Y] + y_rail)) + v[ix] - d_t * v[ip]
                  - r_t * (spin_rate_nominal + v[ib])) * inv_v
            gy = sk * (v[iy] - y_rail_rate - V * q[ip] * r_t * inv_r0 + cbuf[T_X] * omega_z) * inv_v * inv_cos_t
            phi = -sin_t / r_t + sk * omega_z * inv_v * cos_t
            fx, fy, mz, secant = creep_forces(model, a, b, n_t, gx, gy, phi, P[MU], P[G_MOD], c11, c22, c23, V,
                                              creep_parameters)
            # the Jacobian: Kalker's linear damping times the model's secant
            f11, f22, f23 = kalker_linear(a, b, P[G_MOD], c11, c22, c23)
            eps_jac = creep_secant(model, a, b, n_t, gx, gy, phi, P[MU], P[G_MOD], c11, c22, c23, V,
                                   creep_parameters, secant, f11, f22, f23)
            h_t = fy * cos_t - n_t * sin_t
            # ---------------- generalised forces on the wheelset and the track mass
            lateral = sk * (h_t + h_f)
            Qf[iy] += lateral
            Qf[ix] += fx + ffx
            Qf[ip] += (-d_t * fx - (cbuf[F_Y] - y_rel) * ffx + cbuf[T_X] * sk * h_t
                       + cbuf[F_X] * sk * h_f + sk * mz * cos_t)
            Qf[ib] += -r_t * fx - r_f * ffx
            Qf[it] += -lateral - P[K_T] * q[it] - P[C_T] * v[it]
            jac[k, J_F11] = eps_jac * f11 * inv_v
            jac[k, J_F22] = eps_jac * f22 * inv_v
            jac[k, J_F23] = eps_jac * f23 * inv_v
            jac[k, J_D] = d_t
            jac[k, J_R] = r_t
            jac[k, J_X] = cbuf[T_X]
            jac[k, J_COS] = cos_t
            jac[k, J_PEN] = pen
            jac[k, J_KF] = k_f
            jac[k, J_CF] = c_f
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
            if normal_model != KIK_PIOTROWSKI:
                cn_t = _cbrt(n_t)
                delta_t = cbuf[T_CHI] * cn_t * cn_t
            diag[k, D_DT] = delta_t
            diag[k, D_DF] = delta_f
            diag[k, D_TY] = y_rel
            diag[k, D_TPSI] = q[ip]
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
    if spatial:
        for body in range(3):
            r = VERTICAL_STRIDE * body
            if body == 0:
                Qz[r] /= P[M_C]
                Qz[r + 1] /= P[I_CX]
                Qz[r + 2] /= P[I_CY]
            else:
                Qz[r] /= P[M_B]
                Qz[r + 1] /= P[I_BX]
                Qz[r + 2] /= P[I_BY]
        for i in range(N_VERTICAL):
            dx[VERTICAL0 + i] = zv[i]
    inv_mw, inv_iwz, inv_iwy, inv_mt = 1.0 / P[M_W], 1.0 / P[I_WZ], 1.0 / P[I_WY], 1.0 / P[M_T]
    for w in range(N_WHEELSETS):
        base = WHEELSET0 + WHEELSET_STRIDE * w
        Qf[base + WS_Y] *= inv_mw
        Qf[base + WS_PSI] *= inv_iwz
        Qf[base + WS_SPIN] *= inv_iwy
        Qf[base + WS_X] *= inv_mw
    for it in range(TRACK0, N_DOF):
        Qf[it] *= inv_mt
    for i in range(N_DOF):
        dx[i] = v[i]
    dx[S_INDEX] = V
    return status


@njit(cache=True, inline="always")
def _rk4_advance(x, h, k1, k2, k3, k4, tmp, P, cx, cf, cn, dyn, line, irr, scratch, cbuf, jac):
    """One classical Runge-Kutta step of ``h`` [s] from ``x`` (in place), ``k1`` = f(x) given.

    Returns (worst status of the stage evaluations, whether the new state is finite)."""
    n = x.shape[0]
    for i in range(n):
        tmp[i] = x[i] + 0.5 * h * k1[i]
    st = rhs(tmp, k2, P, cx, cf, cn, dyn, line, irr, scratch, cbuf, jac, False)
    for i in range(n):
        tmp[i] = x[i] + 0.5 * h * k2[i]
    st = max(st, rhs(tmp, k3, P, cx, cf, cn, dyn, line, irr, scratch, cbuf, jac, False))
    for i in range(n):
        tmp[i] = x[i] + h * k3[i]
    st = max(st, rhs(tmp, k4, P, cx, cf, cn, dyn, line, irr, scratch, cbuf, jac, False))
    total = 0.0
    for i in range(n):
        x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
        total += x[i]
    return st, np.isfinite(total)  # any NaN or infinity makes the sum non-finite


# ---------------------------------------------------------------- Rosenbrock integrator



@njit(cache=True, inline="always")
def _block_index(w, i):
    """Coordinate of entry i of wheelset w's block (y, psi, beta, x, right and left track masses)."""
    return WHEELSET0 + WHEELSET_STRIDE * w + i if i < WHEELSET_STRIDE else TRACK0 + TRACK_STRIDE * w + (i - WHEELSET_STRIDE)


@njit(cache=True, _nrt=False)
def wheelset_creep_jacobian(P, jac, w, out):
    """Velocity Jacobian J_vv [1/s] of wheelset w's block (y, psi, beta, x, right and left track mass).

    From the linear creep laws of the right-hand side with the saturation factor frozen (the secant,
    which bounds the tangent of the Shen-Hedrick-Elkins law from above, taken at creepages of at least
    JACOBIAN_CREEPAGE_FLOOR): per wheel, the longitudinal
    creepage depends on a = (0, -d, -r, 1, 0, 0) . v / V, the lateral one on b = s (1, x_c, 0, 0, -1_R,
    -1_L) . v / (V cos), the spin on psi-dot cos / V; D = sum eps / V (f11 a a^T + f22 b b^T + f23 s cos^2
    b e_psi^T - f23 s e_psi b^T) + c_f g g^T with the flange friction's lateral damping c_f (``J_CF``) on
    g = (1, 0, 0, 0, -1_R, -1_L), and J_vv = -M^-1 D. Written into ``out`` (6, 6)."""
    for i in range(6):
        for j in range(6):
            out[i, j] = 0.0
    for side in range(2):
        k = 2 * w + side
        sk = 1.0 if side == 0 else -1.0
        f11, f22, f23 = jac[k, J_F11], jac[k, J_F22], jac[k, J_F23]
        d, r, xc, c = jac[k, J_D], jac[k, J_R], jac[k, J_X], jac[k, J_COS]
        a1, a2 = -d, -r  # a on (psi, beta, x) = (-d, -r, 1)
        out[1, 1] += f11 * a1 * a1
        out[1, 2] += f11 * a1 * a2
        out[1, 3] += f11 * a1
        out[2, 1] += f11 * a2 * a1
        out[2, 2] += f11 * a2 * a2
        out[2, 3] += f11 * a2
        out[3, 1] += f11 * a1
        out[3, 2] += f11 * a2
        out[3, 3] += f11
        b0, b1, bt = sk, sk * xc, -sk  # b on (y, psi, own track mass)
        it = 4 + side
        out[0, 0] += f22 * b0 * b0
        out[0, 1] += f22 * b0 * b1 + f23 * sk * c * c * b0
        out[0, it] += f22 * b0 * bt
        out[1, 0] += f22 * b1 * b0 - f23 * sk * b0
        out[1, 1] += f22 * b1 * b1 + f23 * sk * c * c * b1 - f23 * sk * b1
        out[1, it] += f22 * b1 * bt - f23 * sk * bt
        out[it, 0] += f22 * bt * b0
        out[it, 1] += f22 * bt * b1 + f23 * sk * c * c * bt
        out[it, it] += f22 * bt * bt
        # the flange's sliding friction between the wheelset and its track mass (0 off the flange)
        cf = jac[k, J_CF]
        out[0, 0] += cf
        out[0, it] -= cf
        out[it, 0] -= cf
        out[it, it] += cf
    for i in range(6):
        inv_m = 1.0 / _block_inertia(P, i)
        for j in range(6):
            out[i, j] *= -inv_m


@njit(cache=True, inline="always")
def _block_inertia(P, i):
    """Mass or inertia of entry i of a wheelset block [kg], [kg m^2]."""
    if i == 0 or i == 3:
        return P[M_W]
    if i == 1:
        return P[I_WZ]
    if i == 2:
        return P[I_WY]
    return P[M_T]


@njit(cache=True, _nrt=False)
def wheelset_suspension_jacobian(P, cx, cf, cn, w, jv, jq):
    """Constant part of wheelset w's block Jacobian: velocity ``jv`` [1/s] and position ``jq`` [1/s^2]
    derivatives of the accelerations from its own primary suspension (the bogie frame held fixed; the
    tangent stiffness of each force curve at zero deflection) and the track masses' stiffness and
    damping to ground. The primary suspension in J costs some creep-power accuracy (3.3 % against 2.4 %
    without, at the default step) but keeps a stiff primary stable: left to the explicit part of ROS2,
    whose stability region misses the imaginary axis, a nearly rigid primary (1e9 N/m) diverged."""
    for i in range(6):
        for j in range(6):
            jv[i, j] = 0.0
            jq[i, j] = 0.0
    for side in range(2):
        k = 2 * w + side
        Y = P[D_P] if side == 0 else -P[D_P]
        ky = _curve_slope(cx, cf, cn, CURVE_PY0 + k, 0.0)
        kx = _curve_slope(cx, cf, cn, CURVE_PX0 + k, 0.0)
        cy, cxd = P[C_PY0 + k], P[C_PX0 + k]
        # lateral: f = k_y dy + c_y dy' on the wheelset, dy = y + ...
        jq[0, 0] -= ky
        jv[0, 0] -= cy
        # longitudinal: f = k_x (x - Y psi) + c_x (x' - Y psi'); -f on x, +f Y on psi
        jq[3, 3] -= kx
        jq[3, 1] += kx * Y
        jq[1, 3] += kx * Y
        jq[1, 1] -= kx * Y * Y
        jv[3, 3] -= cxd
        jv[3, 1] += cxd * Y
        jv[1, 3] += cxd * Y
        jv[1, 1] -= cxd * Y * Y
    for i in range(4, 6):
        jq[i, i] -= P[K_T]
        jv[i, i] -= P[C_T]
    for i in range(6):
        inv_m = 1.0 / _block_inertia(P, i)
        for j in range(6):
            jv[i, j] *= inv_m
            jq[i, j] *= inv_m


#: Blocks of the Rosenbrock Jacobian: the four wheelsets' (6 x 6), then in the spatial model the two
#: bogie frames' vertical ones (z, roll, pitch; 3 x 3, stored in 6 x 6 with the identity around them).
N_BLOCKS = N_WHEELSETS + 2


@njit(cache=True, _nrt=False)
def frame_vertical_jacobian(P, j, jv, jq):
    """Constant vertical block of bogie frame ``j`` (z, roll, pitch) of the spatial model: velocity ``jv``
    [1/s] and position ``jq`` [1/s^2] derivatives of its accelerations from its four primary vertical
    springs and dampers (the wheelsets follow the rails) and its two secondary ones with the anti-roll bar
    (the car body held fixed). They are the stiffest vertical forces: a frame's bounce and pitch on the
    primary (7-12 Hz for the benchmark vehicle, and far more for a stiff primary) are left to the
    implicit stages as the wheelsets' primary is. Diagonal: the frame is symmetric about its centre; the
    small roll terms of the preloads' levers and of the lateral forces' heights stay explicit. Written
    into the leading 3 x 3 of ``jv``, ``jq`` (6 x 6)."""
    for a in range(6):
        for b in range(6):
            jv[a, b] = 0.0
            jq[a, b] = 0.0
    kp, cp, ks, cs = P[K_PZ], P[C_PZ], P[K_SZ], P[C_SZ]
    dp2, ds2, ab2 = P[D_P] * P[D_P], P[D_S] * P[D_S], P[A_B] * P[A_B]
    stiffness = (4.0 * kp + 2.0 * ks, 4.0 * kp * dp2 + 2.0 * ks * ds2 + P[K_ARB], 4.0 * kp * ab2)
    damping = (4.0 * cp + 2.0 * cs, 4.0 * cp * dp2 + 2.0 * cs * ds2, 4.0 * cp * ab2)
    inertia = (P[M_B], P[I_BX], P[I_BY])
    for a in range(3):
        jq[a, a] = -stiffness[a] / inertia[a]
        jv[a, a] = -damping[a] / inertia[a]


@njit(cache=True, inline="always")
def _curve_slope(cx, cf, cn, row, x):
    """Tangent of force curve ``row`` at ``x`` [N/m] (the segment holding x; end segments extend)."""
    n = cn[row]
    i = 0
    while i < n - 2 and x >= cx[row, i + 1]:
        i += 1
    return (cf[row, i + 1] - cf[row, i]) / (cx[row, i + 1] - cx[row, i])


@njit(cache=True, inline="always")
def _lu6(A, piv):
    """LU decomposition with partial pivoting of the 6x6 A in place; row swaps in ``piv``."""
    for kk in range(6):
        p = kk
        big = abs(A[kk, kk])
        for i in range(kk + 1, 6):
            if abs(A[i, kk]) > big:
                big = abs(A[i, kk])
                p = i
        piv[kk] = p
        if p != kk:
            for j in range(6):
                t = A[kk, j]
                A[kk, j] = A[p, j]
                A[p, j] = t
        inv = 1.0 / A[kk, kk]
        for i in range(kk + 1, 6):
            A[i, kk] *= inv
            f = A[i, kk]
            for j in range(kk + 1, 6):
                A[i, j] -= f * A[kk, j]


@njit(cache=True, inline="always")
def _lu6_solve(A, piv, b):
    for kk in range(6):
        p = piv[kk]
        if p != kk:
            t = b[kk]
            b[kk] = b[p]
            b[p] = t
    for i in range(1, 6):
        for j in range(i):
            b[i] -= A[i, j] * b[j]
    for i in range(5, -1, -1):
        for j in range(i + 1, 6):
            b[i] -= A[i, j] * b[j]
        b[i] /= A[i, i]


@njit(cache=True, _nrt=False)
def ros2_matrices(P, jac, jv, jq, jqe, gh, LU, piv, first=0, stop=N_WHEELSETS):
    """Factor W = I - gh J_vv - gh^2 J_vq per block ``first`` .. ``stop`` - 1 (gh = gamma h [s]): for each
    wheelset J_vv the creep damping at the current state plus the constant ``jv``, J_vq the constant
    ``jq`` plus the flanges' lateral stiffness at the current state (``J_KF``), written into ``jqe`` for
    :func:`ros2_solve`; blocks 4 and 5 are the bogie frames' constant vertical blocks of the spatial model
    (:func:`frame_vertical_jacobian`), which the driver factors once per run since gh does not change.
    The positions enter through q' = v and are eliminated in :func:`ros2_solve`."""
    for w in range(first, stop):
        A = LU[w]
        for i in range(6):
            for j in range(6):
                jqe[w, i, j] = jq[w, i, j]
        if w < N_WHEELSETS:
            wheelset_creep_jacobian(P, jac, w, A)
            for side in range(2):
                kf = jac[2 * w + side, J_KF]
                if kf > 0.0:  # the flange's spring between the wheelset (0) and its track mass (4 + side)
                    it = 4 + side
                    jqe[w, 0, 0] -= kf / P[M_W]
                    jqe[w, 0, it] += kf / P[M_W]
                    jqe[w, it, 0] += kf / P[M_T]
                    jqe[w, it, it] -= kf / P[M_T]
        else:
            for i in range(6):
                for j in range(6):
                    A[i, j] = 0.0
        for i in range(6):
            for j in range(6):
                A[i, j] = -gh * (A[i, j] + jv[w, i, j]) - gh * gh * jqe[w, i, j]
            A[i, i] += 1.0
        _lu6(A, piv[w])


@njit(cache=True, inline="always")
def _frame_index(j, i):
    """Position in the spatial state of entry i (z, roll, pitch) of bogie frame j's vertical block."""
    return VERTICAL0 + VERTICAL_STRIDE * (1 + j) + i


@njit(cache=True, _nrt=False)
def ros2_solve(k, jq, LU, piv, gh, ub):
    """k <- (I - gh J)^-1 k for J = [[0, I], [J_vq, J_vv]] with J_vv, J_vq on the blocks only: the
    velocities solve W kv = fv + gh J_vq fq, the positions follow as kq = fq + gh kv. A spatial state
    (longer than N_STATE) has the frames' vertical blocks too, and its nine vertical positions follow
    their velocities in the same way (the car body's vertical velocities with J_vv = 0)."""
    for w in range(N_WHEELSETS):
        for i in range(6):
            acc = k[N_DOF + _block_index(w, i)]
            for j in range(6):
                acc += gh * jq[w, i, j] * k[_block_index(w, j)]
            ub[i] = acc
        _lu6_solve(LU[w], piv[w], ub)
        for i in range(6):
            k[N_DOF + _block_index(w, i)] = ub[i]
    for i in range(N_DOF):
        k[i] += gh * k[N_DOF + i]
    if k.shape[0] < N_STATE_SPATIAL:
        return
    for j in range(2):
        w = N_WHEELSETS + j
        for i in range(6):
            ub[i] = 0.0
        for i in range(VERTICAL_STRIDE):
            acc = k[N_VERTICAL + _frame_index(j, i)]
            for c in range(VERTICAL_STRIDE):
                acc += gh * jq[w, i, c] * k[_frame_index(j, c)]
            ub[i] = acc
        _lu6_solve(LU[w], piv[w], ub)
        for i in range(VERTICAL_STRIDE):
            k[N_VERTICAL + _frame_index(j, i)] = ub[i]
    for i in range(N_VERTICAL):
        k[VERTICAL0 + i] += gh * k[VERTICAL_RATE0 + i]


@njit(cache=True, inline="always")
def _flanges_in_contact(jac):
    """Bit k set where wheel k's flange penetrates in the last evaluation (its spring is then in J)."""
    mask = 0
    for k in range(N_WHEELS):
        if jac[k, J_PEN] > 0.0:
            mask |= 1 << k
    return mask


@njit(cache=True, inline="always")
def flange_substeps(P, jac, h):
    """Number of equal sub-steps [-] of a Rosenbrock step of ``h`` [s] that keeps h omega of the stiffest
    flange contact in ``jac`` at most FLANGE_H_OMEGA: omega^2 = k (1 / m_track + 1 / m_wheelset), its
    lateral spring k = J_KF [N/m] between the wheelset and its track mass (the two-mass mode; the track's
    and the primary's springs are far softer); at most FLANGE_SUBSTEPS_MAX, 1 without flange contact."""
    k = 0.0
    for wheel in range(N_WHEELS):
        if jac[wheel, J_KF] > k:
            k = jac[wheel, J_KF]
    if not k > 0.0:
        return 1
    h_omega = h * np.sqrt(k * (1.0 / P[M_T] + 1.0 / P[M_W]))
    return min(FLANGE_SUBSTEPS_MAX, max(1, int(np.ceil(h_omega / FLANGE_H_OMEGA - 1e-12))))


@njit(cache=True, inline="always")
def _flange_onset(mask, jac):
    """Whether a wheel penetrates its flange (or left the table, J_PEN = 1) in the last evaluation whose
    flange was open where J was taken (bit clear in ``mask``)."""
    for k in range(N_WHEELS):
        if jac[k, J_PEN] > 0.0 and not (mask >> k) & 1:
            return True
    return False


@njit(cache=True, inline="always")
def rk4_step(x, h, k1, ws, scratch, P, cx, cf, cn, dyn, line, irr, diag, cbuf, jac, want):
    """One classical Runge-Kutta (RK4) step of ``h`` [s] from ``x`` (in place) with ``k1`` = f(x) given;
    leaves f, the Jacobian inputs and (with ``want``) the diagnostics of the new state in ``k1``,
    ``jac``, ``diag``; ``ws`` holds six state-sized work arrays and ``scratch`` the stages' diagnostics.
    Returns (status of the new state or STATUS_DIVERGED, worst stage status, 0)."""
    k2, k3, k4, tmp = ws[0], ws[1], ws[2], ws[3]
    st, finite = _rk4_advance(x, h, k1, k2, k3, k4, tmp, P, cx, cf, cn, dyn, line, irr, scratch, cbuf, jac)
    if not finite:
        return STATUS_DIVERGED, st, 0
    return rhs(x, k1, P, cx, cf, cn, dyn, line, irr, diag, cbuf, jac, want), st, 0


@njit(cache=True, inline="always")
def rosenbrock_step(x, h, h_explicit, ros_gamma, ros_a, ros_c, ros_m, k1, ws, scratch, jac_stage, u, LU, piv, ub, jv,
                    jq, jqe, P, cx, cf, cn, dyn, line, irr, diag, cbuf, jac, want):
    """One linearly implicit Rosenbrock-W step of ``h`` [s] from ``x`` (in place), ``k1`` = f(x) given;
    contract and return value as :func:`rk4_step` (the third value: RK4 sub-steps taken).

    The method is given by its tableau in the transformed form of Hairer and Wanner (Solving ODEs II,
    section IV.7, which needs no Jacobian-vector products): with W = I / (gamma h) - J,
        W u_i = f(x_n + sum_j<i a_ij u_j) + sum_j<i c_ij u_j / h,   x_n+1 = x_n + sum_i m_i u_i
    (``ros_gamma``, ``ros_a``, ``ros_c``, ``ros_m``; see railwear.dynamics.simulation.TABLEAUS). A
    W-method keeps its order for any J. J here is the analytic creep damping of each wheelset and its
    two track masses (:func:`wheelset_creep_jacobian`, at x_n) plus the constant stiffness and damping of
    the wheelset's primary suspension and of the track (``jv``, ``jq``,
    :func:`wheelset_suspension_jacobian`): the fastest modes of the model (real, 300-1700 1/s at
    70 km/h) hold an explicit method's step near 1 ms and are damped implicitly here. The bogie frames
    and the car body are left to the explicit part, whose stability bounds the step only for a nearly
    rigid primary (railwear.dynamics.simulation.explicit_limit).

    A flange in contact at x_n is in J too: its spring between the wheelset and its track mass (a
    Hertzian contact of 1e8-1e9 N/m on a track mass of 10^2 kg, which an explicit stage at this step
    would make unstable) and its friction's lateral damping (``J_KF``, ``J_CF``, see
    :func:`flange_lateral_jacobian`). A flange that closes within the step is not: a Rosenbrock step
    whose stage or end state touches a flange that was open at x_n is rejected and taken by RK4
    sub-steps no longer than ``h_explicit`` [s] (RK4's stable step), as is one whose stage leaves the
    table. Only the onsets of flange contact thus go to RK4; steady flanging in a curve stays implicit.
    ``jqe`` (N_BLOCKS, 6, 6) is scratch for the position Jacobian with the flanges' springs.
    """
    k2, k3, k4, tmp, x_prev, f_prev = ws
    n = x.shape[0]
    stages = ros_m.shape[0]
    gh = ros_gamma * h
    in_contact = _flanges_in_contact(jac)
    explicit = False
    status = 0
    st = 0
    for i in range(n):
        x_prev[i] = x[i]
        f_prev[i] = k1[i]
    ros2_matrices(P, jac, jv, jq, jqe, gh, LU, piv)
    for stage in range(stages):
        # stage right-hand side f(x_n + sum a u) (k1 holds f(x_n) for the first stage)
        if stage == 0:
            for i in range(n):
                k2[i] = k1[i]
        else:
            for i in range(n):
                acc = x_prev[i]
                for j in range(stage):
                    acc += ros_a[stage, j] * u[j, i]
                tmp[i] = acc
            st = rhs(tmp, k2, P, cx, cf, cn, dyn, line, irr, scratch, cbuf, jac_stage, False)
            if st != 0 or _flange_onset(in_contact, jac_stage):
                explicit = True
                break
        # W u = k2 + sum c u / h  with  W^-1 = gamma h (I - gamma h J)^-1
        for i in range(n):
            acc = k2[i]
            for j in range(stage):
                acc += ros_c[stage, j] * u[j, i] / h
            tmp[i] = acc
        ros2_solve(tmp, jqe, LU, piv, gh, ub)
        for i in range(n):
            u[stage, i] = gh * tmp[i]
    if not explicit:
        total = 0.0
        for i in range(n):
            acc = x_prev[i]
            for j in range(stages):
                acc += ros_m[j] * u[j, i]
            x[i] = acc
            total += acc
        if not np.isfinite(total):
            return STATUS_DIVERGED, st, 0
        status = rhs(x, k1, P, cx, cf, cn, dyn, line, irr, diag, cbuf, jac, want)
        if status != 0 or _flange_onset(in_contact, jac):
            explicit = True
    if explicit:  # rejected: back to x_n and f(x_n)
        st = 0
        for i in range(n):
            x[i] = x_prev[i]
            k1[i] = f_prev[i]
    if not explicit:
        return status, st, 0
    n_sub = max(1, int(np.ceil(h / h_explicit - 1e-9)))
    h_sub = h / n_sub
    substeps = 0
    for sub in range(n_sub):
        st_sub, finite = _rk4_advance(x, h_sub, k1, k2, k3, k4, tmp, P, cx, cf, cn, dyn, line, irr, scratch, cbuf,
                                      jac)
        substeps += 1
        if not finite:
            return STATUS_DIVERGED, st, substeps
        st = max(st, st_sub)
        status = rhs(x, k1, P, cx, cf, cn, dyn, line, irr, diag, cbuf, jac, want and sub == n_sub - 1)
        if status != 0 or st != 0:
            break
    return status, st, substeps


@njit(cache=True, inline="always")
def _copy_step_start(x, k1, jac, x_to, k1_to, jac_to):
    """Copy a step's start: the state, f there and the Jacobian inputs there."""
    for i in range(x.shape[0]):
        x_to[i] = x[i]
        k1_to[i] = k1[i]
    for wheel in range(N_WHEELS):
        for j in range(N_JAC):
            jac_to[wheel, j] = jac[wheel, j]


@njit(cache=True, inline="always")
def _record(out_x, out_diag, row, x, diag):
    """out_x[row] = x, out_diag[row] = diag (element by element: a slice assignment needs the runtime)."""
    for i in range(x.shape[0]):
        out_x[row, i] = x[i]
    for wheel in range(diag.shape[0]):
        for j in range(diag.shape[1]):
            out_diag[row, wheel, j] = diag[wheel, j]


@njit(cache=True, error_model="numpy")
def integrate(method, x0, h, h_explicit, n_steps, record_every, ros_gamma, ros_a, ros_c, ros_m, P, cx, cf, cn, dyn,
              line, irr, s_end, out_t, out_x, out_diag, wear, wear_every):
    """Fixed-step integration from ``x0`` by ``method`` (METHOD_ROSENBROCK or METHOD_RK4) for at most
    ``n_steps`` steps of ``h`` [s]: the one driver loop of every method.

    Stops early when the car body passes ``s_end`` [m] or the right-hand side reports a status other
    than 0. Every ``record_every`` steps the time, state and wheel diagnostics are written to the output
    arrays (and at the stop). ``wear`` is a wear accumulator's kernel arguments
    (railwear.wear.accumulation.WearAccumulator.arrays, or ``inactive_arrays``): every ``wear_every``
    steps the wheels' wear since the last sample is added to it (railwear.wear._kernels.accumulate).
    The Rosenbrock-W tableau (``ros_*``, see :func:`rosenbrock_step`) and ``h_explicit`` [s], the RK4
    sub-step it takes in flange contact, are ignored by RK4. A Rosenbrock step whose flange contact is
    very stiff at its start or end is taken in equal parts (:func:`flange_substeps`); the records and the
    wear samples still come every ``record_every`` / ``wear_every`` whole steps. Returns (status, number of
    records, steps, RK4 sub-steps taken). It allocates the work arrays; the loop is
    :func:`_integrate_steps`, compiled without reference counting (see the note at the top).
    """
    n = x0.shape[0]
    vectors = np.empty((10, n))  # x, k1, k2-k4, tmp, x_prev, f_prev, and x_n, f(x_n) of a step taken again
    vectors[0] = x0
    blocks = np.zeros((4, N_BLOCKS, 6, 6))  # LU, jv, jq, jqe
    return _integrate_steps(method, h, h_explicit, n_steps, record_every, ros_gamma, ros_a, ros_c, ros_m, P, cx, cf,
                            cn, dyn, line, irr, s_end, out_t, out_x, out_diag, wear, wear_every, vectors,
                            np.zeros((N_WHEELS, N_DIAG)), np.zeros((N_WHEELS, N_DIAG)), np.zeros((N_WHEELS, N_JAC)),
                            np.zeros((N_WHEELS, N_JAC)), np.zeros((N_WHEELS, N_JAC)), np.empty(dyn.shape[4]),
                            np.zeros((ros_m.shape[0], n)),
                            blocks[0], blocks[1], blocks[2], blocks[3], np.zeros((N_BLOCKS, 6), dtype=np.int64),
                            np.zeros(6))


@njit(cache=True, error_model="numpy", _nrt=False)
def _integrate_steps(method, h, h_explicit, n_steps, record_every, ros_gamma, ros_a, ros_c, ros_m, P, cx, cf, cn,
                     dyn, line, irr, s_end, out_t, out_x, out_diag, wear, wear_every, vectors, diag, scratch, jac,
                     jac_stage, jac_start, cbuf, u, LU, jv, jq, jqe, piv, ub):
    """The step loop of :func:`integrate`, on the work arrays that it allocates: ``vectors`` (10, n) holds the
    state and the method's vectors (rows: x, k1, k2, k3, k4, tmp, x_prev, f_prev, x_start, k1_start);
    ``diag``, ``scratch``: the kept and the stages' wheel diagnostics; ``jac``, ``jac_stage``,
    ``jac_start``: Jacobian inputs at the step's start, at a stage, at the start of a step taken again."""
    n = vectors.shape[1]
    x = vectors[0]
    k1 = vectors[1]
    ws = (vectors[2], vectors[3], vectors[4], vectors[5], vectors[6], vectors[7])  # k2-k4, tmp, x_prev, f_prev
    x_start, k1_start = vectors[8], vectors[9]
    if method == METHOD_ROSENBROCK:
        for w in range(N_WHEELSETS):
            wheelset_suspension_jacobian(P, cx, cf, cn, w, jv[w], jq[w])
        if n >= N_STATE_SPATIAL:  # constant blocks and a constant step: factored once
            for j in range(2):
                frame_vertical_jacobian(P, j, jv[N_WHEELSETS + j], jq[N_WHEELSETS + j])
            ros2_matrices(P, jac, jv, jq, jqe, ros_gamma * h, LU, piv, N_WHEELSETS, N_BLOCKS)
    active = wear[0][ACC_ACTIVE] != 0.0
    substeps = 0
    status = rhs(x, k1, P, cx, cf, cn, dyn, line, irr, diag, cbuf, jac, True)
    out_t[0] = 0.0
    _record(out_x, out_diag, 0, x, diag)
    n_rec = 1
    if status != 0:
        return status, n_rec, 0, 0
    s_prev = x[S_INDEX]
    for step in range(1, n_steps + 1):
        record = step % record_every == 0
        wear_now = active and step % wear_every == 0
        want = record or wear_now
        if method == METHOD_RK4:
            status, st, sub = rk4_step(x, h, k1, ws, scratch, P, cx, cf, cn, dyn, line, irr, diag, cbuf, jac, want)
        else:
            # a very stiff flange contact takes the step in equal parts (flange_substeps), as many as the
            # stiffer of its start and its end asks for: a step that ends stiffer than it began is taken
            # again from x_n in more parts. The spatial model's frame blocks, factored once for h, are
            # factored for the part and back
            _copy_step_start(x, k1, jac, x_start, k1_start, jac_start)
            n_part = flange_substeps(P, jac, h)
            while True:
                h_part = h / n_part
                if n_part > 1 and n >= N_STATE_SPATIAL:
                    ros2_matrices(P, jac, jv, jq, jqe, ros_gamma * h_part, LU, piv, N_WHEELSETS, N_BLOCKS)
                sub = 0
                for part in range(n_part):
                    status, st, sub_part = rosenbrock_step(x, h_part, h_explicit, ros_gamma, ros_a, ros_c, ros_m,
                                                           k1, ws, scratch, jac_stage, u, LU, piv, ub, jv, jq, jqe,
                                                           P, cx, cf, cn, dyn, line, irr, diag, cbuf, jac, want)
                    sub += sub_part
                    if status != 0 or st != 0:
                        break
                if n_part > 1 and n >= N_STATE_SPATIAL:
                    ros2_matrices(P, jac, jv, jq, jqe, ros_gamma * h, LU, piv, N_WHEELSETS, N_BLOCKS)
                n_end = flange_substeps(P, jac, h)
                if status != 0 or st != 0 or n_end <= n_part or n_part >= FLANGE_SUBSTEPS_MAX:
                    break
                n_part = n_end
                _copy_step_start(x_start, k1_start, jac_start, x, k1, jac)
        substeps += sub
        if status == STATUS_DIVERGED:
            return STATUS_DIVERGED, n_rec, step, substeps
        if wear_now and status == 0:
            accumulate(wear, x, s_prev, h * wear_every, P, diag)
            s_prev = x[S_INDEX]
        if (status != 0 or st != 0 or x[S_INDEX] >= s_end) and not want:
            rhs(x, k1, P, cx, cf, cn, dyn, line, irr, diag, cbuf, jac, True)
        if status == 0 and st != 0:
            status = st
        if record or status != 0 or x[S_INDEX] >= s_end:
            if n_rec < out_t.shape[0]:
                out_t[n_rec] = step * h
                _record(out_x, out_diag, n_rec, x, diag)
                n_rec += 1
        if status != 0:
            return status, n_rec, step, substeps
        if x[S_INDEX] >= s_end:
            return STATUS_LINE_END, n_rec, step, substeps
    return STATUS_OK, n_rec, n_steps, substeps
