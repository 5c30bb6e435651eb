"""Compiled twin of :func:`railwear.contact.kik_piotrowski.patch` for building contact tables.

Plain float64 arrays, no allocation, no fastmath (the sums must match the NumPy reference to round-off).
The readable reference and the equations are in :mod:`railwear.contact.kik_piotrowski`; a test compares
the two. The one algorithmic difference: K(k) - E(k) comes from the arithmetic-geometric mean here
(Abramowitz & Stegun 17.6, with ``c_{n+1} = c_n**2 / (4 a_{n+1})`` so that no difference cancels) and
from Carlson's R_D in the reference.
"""

from __future__ import annotations

import numpy as np
from numba import njit

# Kernels marked ``_nrt=False`` run without numba's reference counting: they allocate nothing, and the
# count updates on every call and array view cost a quarter of the step loop's time (see
# railwear.dynamics._kernels, docs/dynamics.md). Such a kernel may not allocate or assign slices.

_E_OVER_4 = 4.0 / np.e
_HALF_PI = 0.5 * np.pi


@njit(cache=True, _nrt=False)
def _k_minus_e(k2):
    """K(k) - E(k) of the parameter k**2 in [0, 1) by the AGM: K = pi / (2 a_N),
    K - E = K sum_n 2**(n-1) c_n**2 (A&S 17.6.3-17.6.4)."""
    a = 1.0
    b = np.sqrt(1.0 - k2)
    c2 = k2
    total = 0.5 * c2
    weight = 0.5
    for _ in range(40):
        a_next = 0.5 * (a + b)
        b = np.sqrt(a * b)
        c2 = c2 * c2 / (16.0 * a_next * a_next)  # c_{n+1} = c_n**2 / (4 a_{n+1})
        a = a_next
        weight *= 2.0
        total += weight * c2
        if weight * c2 <= 1e-17 * total:
            break
    return _HALF_PI / a * total


@njit(cache=True, _nrt=False)
def _antiderivative(t, a):
    """int ln(1 + a**2/t**2) dt = t ln(1 + a**2/t**2) + 2 a arctan(t/a)."""
    if t == 0.0:
        return 0.0
    return t * np.log1p((a / t) * (a / t)) + 2.0 * a * np.arctan(t / a)


@njit(cache=True, _nrt=False)
def _strip_kernel(l, offset, width):
    """Twin of ``kik_piotrowski._strip_kernel`` for one strip [m]."""
    d = abs(offset)
    a = _E_OVER_4 * l
    remainder = 0.0
    if d > 0.0:
        c = np.sqrt(l * l + d * d)
        inner = 2.0 * c / l * _k_minus_e(l * l / (c * c))
        remainder = inner - np.log1p((a / d) * (a / d))
    return (width * remainder + _antiderivative(offset + 0.5 * width, a)
            - _antiderivative(offset - 0.5 * width, a))


@njit(cache=True, _nrt=False)
def kp_region(lateral_position, separation, longitudinal_curvature, approach, youngs_modulus, poisson_ratio,
              virtual_penetration, out_half_length, out_pressure):
    """Kik-Piotrowski patch of one wheel region's strips; returns
    ``(normal_force [N], area [m^2], a_eq [m], b_eq [m], centroid [m])``.

    Arguments as :func:`railwear.contact.kik_piotrowski.patch` (uniform, increasing ``lateral_position``
    [m], ``separation`` [m], ``longitudinal_curvature`` [1/m] > 0, ``approach`` [m] >= 0, E [Pa], nu [-],
    epsilon [-]); nothing is checked here. ``out_half_length`` [m] and ``out_pressure`` [Pa] (the strips'
    shape) receive the strips' half lengths and peak pressures.

    Several disjoint parts inside the region each get their own p_0 (as in the reference); the force and
    area returned are their sums, the centroid is the force-weighted lateral position of all of them,
    and ``a_eq``, ``b_eq`` are the equivalent ellipse of the part carrying the largest force. No contact
    gives zeros (centroid 0). A part that reaches the first or last strip is cut by the window: then all
    five results are NaN (the caller must widen the window).
    """
    n = lateral_position.shape[0]
    w = (lateral_position[n - 1] - lateral_position[0]) / (n - 1)
    eps_delta = virtual_penetration * approach
    factor = np.pi * youngs_modulus / (2.0 * (1.0 - poisson_ratio * poisson_ratio))
    for j in range(n):
        g = eps_delta - separation[j]
        out_pressure[j] = 0.0
        if g > 0.0:
            out_half_length[j] = np.sqrt(2.0 * g / longitudinal_curvature[j])
        else:
            out_half_length[j] = 0.0
    total_force = 0.0
    total_area = 0.0
    moment = 0.0
    best_force = -1.0
    a_eq = 0.0
    b_eq = 0.0
    j = 0
    while j < n:
        if out_half_length[j] == 0.0:
            j += 1
            continue
        lo = j
        while j < n and out_half_length[j] > 0.0:
            j += 1
        hi = j
        if lo == 0 or hi == n:
            return np.nan, np.nan, np.nan, np.nan, np.nan
        # point of maximum penetration, parabola through the lowest strip and its neighbours
        i = lo
        for m in range(lo, hi):
            if separation[m] < separation[i]:
                i = m
        s0 = lateral_position[i]
        h0 = separation[i]
        if lo < i < hi - 1:
            hm = separation[i - 1]
            hp = separation[i + 1]
            curv = hm - 2.0 * h0 + hp
            if curv > 0.0:
                t = 0.5 * (hm - hp) / curv
                if abs(t) <= 0.5:
                    s0 = s0 + t * (lateral_position[1] - lateral_position[0])
                    h0 = h0 - 0.125 * (hm - hp) * (hm - hp) / curv
        g0 = eps_delta - h0
        integral = 0.0
        for m in range(lo, hi):
            q = np.sqrt((eps_delta - separation[m]) / g0)
            integral += q * _strip_kernel(out_half_length[m], lateral_position[m] - s0, w)
        p0 = factor * (approach - h0) / integral
        force = 0.0
        area = 0.0
        part_moment = 0.0
        longest = 0.0
        for m in range(lo, hi):
            q = np.sqrt((eps_delta - separation[m]) / g0)
            out_pressure[m] = p0 * q
            f = p0 * q * _HALF_PI * out_half_length[m] * w
            force += f
            part_moment += f * lateral_position[m]
            area += 2.0 * out_half_length[m] * w
            if out_half_length[m] > longest:
                longest = out_half_length[m]
        total_force += force
        total_area += area
        moment += part_moment
        if force > best_force:
            best_force = force
            length = 2.0 * longest
            width = (hi - lo) * w
            a_eq = np.sqrt(area / np.pi * length / width)
            b_eq = np.sqrt(area / np.pi * width / length)
    centroid = moment / total_force if total_force > 0.0 else 0.0
    return total_force, total_area, a_eq, b_eq, centroid
