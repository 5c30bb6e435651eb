"""Compiled twins of :func:`railwear.contact.fastsim.fastsim` (elliptic patch, for the equations of motion)
and :func:`railwear.contact.fastsim.fastsim_strips` (a patch of strips, e.g. Kik-Piotrowski's, for the wear
model), with :func:`weighted_flexibility`, the strip twin's single flexibility.

The same grid, the same march and the same summation order as the NumPy references (so that the two agree
to round-off); scalar loops, nothing allocated. The elliptic twin's flexibilities come from the C11, C22,
C23 that the contact table stores, as in :func:`railwear.contact.fastsim.flexibilities`; the strip twin
takes L1, L2, L3 (e.g. of the patch's equivalent ellipse, :func:`railwear.contact.fastsim.equivalent_ellipse`).

References: J. J. Kalker, "A fast algorithm for the simplified theory of rolling contact", Vehicle System
Dynamics 11 (1982) 1-13; J. J. Kalker, Three-Dimensional Elastic Bodies in Rolling Contact, Kluwer 1990,
chapter 3; J. Piotrowski, W. Kik, Vehicle System Dynamics 46 (2008) 27-48 (strips of a non-elliptic patch
with semi-elliptic pressure along x).
"""

from __future__ import annotations

import numpy as np
from numba import njit

# Kernels marked ``_nrt=False`` run without numba's reference counting: they allocate nothing, and the
# count updates on every call and array view cost a quarter of the step loop's time (see
# railwear.dynamics._kernels, docs/dynamics.md). Such a kernel may not allocate or assign slices.


@njit(cache=True, inline="always")
def _shape(elliptic, s):
    """Pressure shape along a strip [-] at s = x / l: sqrt(1 - s^2) (elliptic) or 1 - s^2 (parabolic)."""
    q = 1.0 - s * s
    if q < 0.0:
        q = 0.0
    return np.sqrt(q) if elliptic else q


@njit(cache=True, _nrt=False)
def fastsim(semi_axis_a, semi_axis_b, normal_force, gx, gy, phi, friction, shear_modulus, c11, c22, c23, nx, ny,
            elliptic):
    """(Fx [N], Fy [N], Mz [N m], secant [-]) of FASTSIM on an elliptic patch.

    Semi-axes a (rolling direction), b [m]; normal force [N]; creepages xi_x, xi_y [-] and spin [1/m];
    friction [-]; shear modulus [Pa]; Kalker's C11, C22, C23 [-]; ``nx`` elements per strip and ``ny``
    strips (ints >= 2); ``elliptic`` True for the Hertzian traction bound, False for the parabolic one.
    The secant is |F| / |F_lin| against Kalker's linear force at the same creepages (1 for a zero linear
    force, 0 without contact or friction).
    """
    a = semi_axis_a
    b = semi_axis_b
    if not (a > 0.0 and b > 0.0 and normal_force > 0.0 and friction > 0.0):
        return 0.0, 0.0, 0.0, 0.0
    if nx < 2:
        nx = 2
    if ny < 2:
        ny = 2
    g = shear_modulus
    l1 = 8.0 * a / (3.0 * g * c11)
    l2 = 8.0 * a / (3.0 * g * c22)
    l3 = np.pi * a * np.sqrt(a / b) / (4.0 * g * c23)
    dy = 2.0 * b / ny
    # the discrete load of the unit-peak shape, to scale the bound's pressure to N exactly
    shape_sum = 0.0
    for i in range(1, nx + 1):
        shape_sum += _shape(elliptic, 1.0 - (2.0 * i - 1.0) / nx)
    strip_sum = 0.0
    for j in range(ny):
        eta = -1.0 + (2.0 * j + 1.0) / ny
        root = np.sqrt(1.0 - eta * eta)
        peak = root * root if not elliptic else root
        strip_sum += peak * root
    load = strip_sum * shape_sum * (2.0 * a / nx) * dy
    scale_n = friction * normal_force / load
    fx = 0.0
    fy = 0.0
    mz = 0.0
    for j in range(ny):
        eta = -1.0 + (2.0 * j + 1.0) / ny
        root = np.sqrt(1.0 - eta * eta)
        half_length = a * root
        peak = root * root if not elliptic else root
        bound_peak = scale_n * peak
        y = eta * b
        dx = 2.0 * half_length / nx
        rigid_x = gx / l1 - phi * y / l3
        px = 0.0
        py = 0.0
        sx = 0.0
        sy = 0.0
        sm = 0.0
        x_old = half_length
        for i in range(1, nx + 1):
            x_new = half_length * (1.0 - (2.0 * i - 1.0) / nx)
            step = x_old - x_new
            px_h = px - rigid_x * step
            py_h = py - (gy / l2 * step + phi / l3 * 0.5 * (x_old * x_old - x_new * x_new))
            bound = bound_peak * _shape(elliptic, x_new / half_length)
            magnitude = np.sqrt(px_h * px_h + py_h * py_h)
            if magnitude > bound:
                factor = bound / magnitude
                px = px_h * factor
                py = py_h * factor
            else:
                px = px_h
                py = py_h
            sx += px * dx
            sy += py * dx
            sm += (x_new * py - y * px) * dx
            x_old = x_new
        fx += sx * dy
        fy += sy * dy
        mz += sm * dy
    ab = a * b
    lin_x = -g * ab * c11 * gx
    lin_y = -g * ab * c22 * gy - g * ab * np.sqrt(ab) * c23 * phi
    f_lin = np.sqrt(lin_x * lin_x + lin_y * lin_y)
    secant = np.sqrt(fx * fx + fy * fy) / f_lin if f_lin > 0.0 else 1.0
    return fx, fy, mz, secant


@njit(cache=True, _nrt=False)
def weighted_flexibility(half_length, peak_pressure, strip_width, gx, gy, phi, L1, L2, L3):
    """Kalker's single (weighted-average) flexibility L [m/Pa] of a patch of strips at these creepages.

    ``half_length`` [m] and ``peak_pressure`` [Pa] per strip (float64 arrays of one length), uniform
    ``strip_width`` [m]; creepages xi_x, xi_y [-], spin phi [1/m]; flexibilities L1, L2, L3 [m/Pa].
    Returns ``(|xi_x| L1 + |xi_y| L2 + c |phi| L3) / sqrt(xi_x^2 + xi_y^2 + c^2 phi^2)``, (L1 + L2) / 2 at
    zero creepage, with c = sqrt(A / pi) [m] and A = sum 2 l_j w [m^2] the area of the non-empty strips
    (l_j > 0 and p0_j > 0): as :func:`railwear.contact.fastsim.fastsim_strips` computes it (Kalker 1982,
    the single-flexibility simplified theory; c^2 = a_e b_e of the equivalent ellipse), except that the
    area is summed in index order (NumPy's pairwise sum differs by round-off) and empty strips, which the
    NumPy function refuses, add nothing.
    """
    area = 0.0
    for j in range(half_length.size):
        if half_length[j] > 0.0 and peak_pressure[j] > 0.0:
            area += 2.0 * half_length[j] * strip_width
    c = np.sqrt(area / np.pi)
    norm = np.sqrt(gx * gx + gy * gy + c * c * phi * phi)
    if norm == 0.0:
        return (L1 + L2) / 2.0
    return (abs(gx) * L1 + abs(gy) * L2 + c * abs(phi) * L3) / norm


@njit(cache=True, _nrt=False)
def fastsim_strips(lateral_position, half_length, peak_pressure, strip_width, gx, gy, phi, friction, L1, L2, L3,
                   weighted_flexibility, elements_per_strip, elliptic_pressure, out_fx, out_fy, out_normal,
                   out_slip_fraction, out_work_density):
    """(Fx [N], Fy [N], Mz [N m], frictional power per unit speed [N]) of FASTSIM on a patch of strips.

    Parameters (float64 unless said)
    ----------
    lateral_position : array (n,)
        Lateral position y_j of each strip's centre line relative to the contact point about which the
        spin acts and the moment is taken [m].
    half_length, peak_pressure : array (n,)
        Half-length l_j [m] (the strip spans x in [-l_j, l_j], leading edge at +l_j) and peak normal
        pressure p0_j at x = 0 [Pa]. A strip with l_j <= 0 or p0_j <= 0 is empty: it is skipped and its
        outputs are 0 (a Kik-Piotrowski strip window, ``railwear.contact.kik_piotrowski.patch`` or
        ``ContactTable.patch``, has many such strips around and between its parts; the NumPy reference
        refuses l_j <= 0, so it is called on the non-empty strips only).
    strip_width : float
        Width w of every strip [m] (Kik-Piotrowski strips are uniform; the NumPy reference's default,
        half the distance to the neighbours, is this spacing on a uniform window).
    gx, gy : float
        Creepages xi_x, xi_y [-].
    phi : float
        Spin creepage [1/m].
    friction : float
        Coefficient of friction mu [-].
    L1, L2, L3 : float
        Flexibilities for xi_x, xi_y and the spin [m/Pa] (the march).
    weighted_flexibility : float
        Kalker's single flexibility L [m/Pa] that turns released traction into slip (the work):
        :func:`weighted_flexibility` gives the reference's value; an argument so that a caller can compute
        it once per patch and creepage or take it from its own equivalent ellipse.
    elements_per_strip : int
        nx, the steps along each strip (values below 2 are taken as 2, as in :func:`fastsim`).
    elliptic_pressure : bool
        True: semi-elliptic pressure p0 sqrt(1 - x^2/l^2) along a strip (Kik-Piotrowski); False:
        parabolic p0 (1 - x^2/l^2).
    out_fx, out_fy : array (n,)
        Written: tangential forces of each strip on the wheel [N].
    out_normal : array (n,)
        Written: normal force of each strip, k p0_j l_j w (k = pi/2 elliptic, 4/3 parabolic) [N].
    out_slip_fraction : array (n,)
        Written: share of the strip's grid points where the traction is at the bound [-].
    out_work_density : array (n,)
        Written: frictional work per unit rolling distance and unit strip width, the integral of T . gamma
        along the strip [N/m]; >= 0 (times w: the strip's frictional power per unit speed [N]).

    Returns
    -------
    (Fx, Fy, Mz, P): total creep forces on the wheel [N], spin moment about y = 0 [N m] and frictional
    power per unit rolling speed, sum of work density times w [N]; each summed over strips in index order.

    Notes
    -----
    The equations, sign convention, grid and per-strip bound scaling (each strip's discrete load equals
    N_j) are those of :func:`railwear.contact.fastsim.fastsim_strips`, operation for operation; see its
    docstring and the module notes of :mod:`railwear.contact.fastsim` (Kalker 1982; Piotrowski & Kik 2008).
    No argument is validated here (the caller's NumPy layer does); arrays of different lengths raise
    ValueError.
    """
    n = lateral_position.size
    if (half_length.size != n or peak_pressure.size != n or out_fx.size != n or out_fy.size != n
            or out_normal.size != n or out_slip_fraction.size != n or out_work_density.size != n):
        raise ValueError("fastsim_strips: every per-strip array must have the length of lateral_position")
    nx = elements_per_strip
    if nx < 2:
        nx = 2
    elliptic = elliptic_pressure
    k = np.pi / 2.0 if elliptic else 4.0 / 3.0
    # the discrete load of the unit-peak shape, to scale each strip's bound to its N_j
    shape_sum = 0.0
    for i in range(1, nx + 1):
        shape_sum += _shape(elliptic, 1.0 - (2.0 * i - 1.0) / nx)
    load_scale = k * nx / (2.0 * shape_sum)
    w = strip_width
    slip_l = weighted_flexibility
    fx = 0.0
    fy = 0.0
    mz = 0.0
    power = 0.0
    for j in range(n):
        half = half_length[j]
        peak = peak_pressure[j]
        if not (half > 0.0 and peak > 0.0):
            out_fx[j] = 0.0
            out_fy[j] = 0.0
            out_normal[j] = 0.0
            out_slip_fraction[j] = 0.0
            out_work_density[j] = 0.0
            continue
        y = lateral_position[j]
        bound_peak = friction * peak * load_scale
        dx = 2.0 * half / nx
        rigid_x = gx / L1 - phi * y / L3
        px = 0.0
        py = 0.0
        sx = 0.0
        sy = 0.0
        sm = 0.0
        work = 0.0
        slipping = 0
        x_old = half  # the leading edge, where the traction is zero
        for i in range(1, nx + 1):
            x_new = half * (1.0 - (2.0 * i - 1.0) / nx)  # centre of element i
            step = x_old - x_new
            px_h = px - rigid_x * step
            py_h = py - (gy / L2 * step + phi / L3 * 0.5 * (x_old * x_old - x_new * x_new))
            bound = bound_peak * _shape(elliptic, x_new / half)
            magnitude = np.sqrt(px_h * px_h + py_h * py_h)
            if magnitude > bound:
                factor = bound / magnitude
                px = px_h * factor
                py = py_h * factor
                # -p . gamma dx = L p . (p_H - p) >= 0; zero in adhesion (p = p_H)
                work += slip_l * (px * (px_h - px) + py * (py_h - py))
                slipping += 1
            else:
                px = px_h
                py = py_h
            sx += px * dx
            sy += py * dx
            sm += (x_new * py - y * px) * dx
            x_old = x_new
        out_fx[j] = sx * w
        out_fy[j] = sy * w
        out_normal[j] = k * peak * half * w
        out_slip_fraction[j] = slipping / nx
        out_work_density[j] = work
        fx += sx * w
        fy += sy * w
        mz += sm * w
        power += work * w
    return fx, fy, mz, power
