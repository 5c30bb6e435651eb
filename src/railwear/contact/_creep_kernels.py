"""Compiled twins of the creep models in :mod:`railwear.contact.creep` (same arguments, SI units).

:func:`creep_forces` dispatches on the model's kernel id, so that the equations of motion call the
chosen model through one function; tests compare every registered model with its NumPy function. A
compiled model returns its forces and, fourth, its secant |F| / |F_lin| against Kalker's linear force at
the same creepages (1 for a zero linear force, 0 for a zero friction limit), which the Rosenbrock
Jacobian's creep damping uses; the NumPy functions return the forces only (the twin computes the secant
from them).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from railwear.contact._fastsim_kernels import fastsim
from railwear.contact.creep import FASTSIM, LINEAR_SATURATED, POLACH

# Kernels marked ``_nrt=False`` run without numba's reference counting: they allocate nothing, and the
# count updates on every call and array view cost a quarter of the step loop's time (see
# railwear.dynamics._kernels, docs/dynamics.md). Such a kernel may not allocate or assign slices.


@njit(cache=True, inline="always")
def kalker_linear(semi_axis_a, semi_axis_b, shear_modulus, c11, c22, c23):
    """f11, f22 [N] and f23 [N m] of Kalker's linear theory (twin of ``creep.kalker_linear``)."""
    ab = semi_axis_a * semi_axis_b
    return shear_modulus * ab * c11, shear_modulus * ab * c22, shear_modulus * ab * np.sqrt(ab) * c23


@njit(cache=True, inline="always")
def shen_hedrick_elkins(fx, fy, limit):
    """Saturation factor [-] of the linear force (fx, fy) [N] against ``limit`` = mu N [N]."""
    f = np.sqrt(fx * fx + fy * fy)
    if f <= 0.0 or limit <= 0.0:
        return 0.0 if limit <= 0.0 else 1.0
    u = f / limit
    if u >= 3.0:
        return limit / f
    return limit * (u - u * u / 3.0 + u * u * u / 27.0) / f


@njit(cache=True, inline="always")
def linear_saturated(semi_axis_a, semi_axis_b, normal_force, gx, gy, phi, friction, shear_modulus, c11, c22, c23):
    """(Fx [N], Fy [N], Mz [N m], secant [-]) of Kalker's linear theory with Shen-Hedrick-Elkins
    saturation; the secant is the saturation factor itself."""
    f11, f22, f23 = kalker_linear(semi_axis_a, semi_axis_b, shear_modulus, c11, c22, c23)
    fx = -f11 * gx
    fy = -f22 * gy - f23 * phi
    mz = f23 * gy
    eps = shen_hedrick_elkins(fx, fy, friction * normal_force)
    return fx * eps, fy * eps, mz * eps, eps


@njit(cache=True, _nrt=False)
def polach(semi_axis_a, semi_axis_b, normal_force, gx, gy, phi, friction, shear_modulus, c11, c22, c23,
           rolling_speed, adhesion_reduction, slip_reduction, friction_ratio, friction_decay):
    """(Fx [N], Fy [N], Mz [N m], secant [-]) of Polach's model (twin of ``polach.polach``, same equations in
    the same order; the parameters are not checked here: CreepModel.with_parameters checked them)."""
    a = semi_axis_a
    b = semi_axis_b
    s = np.hypot(gx, gy)
    s_y_spin = gy + phi * a
    s_yc = s_y_spin if abs(s_y_spin) > abs(gy) else gy
    s_c = np.hypot(gx, s_yc)
    w = s * abs(rolling_speed)
    mu = friction * ((1.0 - friction_ratio) * np.exp(-friction_decay * w) + friction_ratio)
    limit = mu * normal_force
    if not (limit > 0.0 and s_c > 0.0):
        return 0.0, 0.0, 0.0, (1.0 if limit > 0.0 else 0.0)
    g = shear_modulus
    c_jj = np.hypot(c11 * gx / s, c22 * gy / s) if s > 0.0 else 0.0
    eps = np.pi * g * a * b * c_jj * s_c / (4.0 * limit)
    x_a = adhesion_reduction * eps
    force = 2.0 * limit / np.pi * (x_a / (1.0 + x_a * x_a) + np.arctan(slip_reduction * eps))
    k_shape = 1.0 + 6.3 * (1.0 - np.exp(-a / b))
    eps_m = 8.0 * g * b * np.sqrt(a * b) * c23 * abs(s_yc) / (3.0 * k_shape * limit)
    delta = (eps_m * eps_m - 1.0) / (eps_m * eps_m + 1.0)
    k_m = abs(eps_m) * (delta ** 3 / 3.0 - delta ** 2 / 2.0 + 1.0 / 6.0) - np.sqrt((1.0 - delta * delta) ** 3) / 3.0
    spin_coupling = 9.0 / 16.0 * a * limit * k_m * k_shape / s_c
    fx = -force * gx / s_c
    fy = -force * gy / s_c + spin_coupling * phi
    f11, f22, f23 = kalker_linear(a, b, shear_modulus, c11, c22, c23)
    linear = np.hypot(f11 * gx, f22 * gy + f23 * phi)
    secant = np.hypot(fx, fy) / linear if linear > 0.0 else 1.0
    return fx, fy, -spin_coupling * gy, secant


@njit(cache=True, inline="always")
def creep_forces(model, semi_axis_a, semi_axis_b, normal_force, gx, gy, phi, friction, shear_modulus, c11, c22, c23,
                 rolling_speed, parameters):
    """(Fx [N], Fy [N], Mz [N m], secant [-]) of creep model ``model`` (a kernel id of
    railwear.contact.creep) at rolling speed [m/s] with its ``parameters`` (float64 array in the
    registry entry's order); NaN for an id without a twin, which the integrators report as divergence."""
    if model == LINEAR_SATURATED:
        return linear_saturated(semi_axis_a, semi_axis_b, normal_force, gx, gy, phi, friction, shear_modulus,
                                c11, c22, c23)
    if model == FASTSIM:
        return fastsim(semi_axis_a, semi_axis_b, normal_force, gx, gy, phi, friction, shear_modulus, c11, c22, c23,
                       int(parameters[0]), int(parameters[1]), parameters[2] >= 0.5)
    if model == POLACH:
        return polach(semi_axis_a, semi_axis_b, normal_force, gx, gy, phi, friction, shear_modulus, c11, c22, c23,
                      rolling_speed, parameters[0], parameters[1], parameters[2], parameters[3])
    return np.nan, np.nan, np.nan, np.nan
