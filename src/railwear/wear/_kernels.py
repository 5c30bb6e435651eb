"""Compiled wear kernels: wear rates by law id, the distribution of a contact's wear over the profile bins
(the seed's ellipse, or strip by strip of the patch), and the accumulation of a sampling interval's wear of
every wheel that the integrators call.

NumPy twins: `railwear.wear.laws` (rates, ``WearLaw.region_rate``), `railwear.wear.distribution.spread_numpy`
(ellipse), `railwear.wear.strips` (strips) and `railwear.wear.accumulation.accumulate_numpy` (one interval's
accumulation).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from railwear.contact._fastsim_kernels import fastsim_strips, weighted_flexibility
from railwear.contact.layout import STRIP_COUNT, STRIP_WIDTHS
from railwear.dynamics._kalker import kalker_at
from railwear.dynamics.layout import (A_B, A_C, D_A, D_AF, D_ANG, D_ANGF, D_B, D_BF, D_DF, D_DT, D_FS, D_FX, D_FY,
                                      D_GX, D_GY, D_MZ, D_NF, D_NT, D_PHI, D_R, D_TPSI, D_TY, D_VS, D_WY, D_WYF,
                                      G_MOD, MU, MU_F, R0)
from railwear.vehicle.layout import N_WHEELS, S_INDEX
from railwear.wear.accumulation import (ACC_ACTIVE, ACC_BIN_WIDTH, ACC_BIN_Y0, ACC_DISTRIBUTION, ACC_END,
                                        ACC_HAS_STRIPS, ACC_LAW, ACC_START, ACC_TAB_DPSI, ACC_TAB_DY, ACC_TAB_PSI0,
                                        ACC_TAB_Y0, ACC_VIRTUAL_PENETRATION, DISTRIBUTION_STRIPS, S_HALF, S_LATERAL,
                                        S_NORMAL, S_PRESSURE, S_SEPARATION, S_SLIP, S_WHEEL_Y, S_WORK, S_FX, S_FY)
from railwear.wear.strips import FASTSIM_ELEMENTS, HERTZ_STRIPS, REGION_FLANGE, REGION_TREAD
from railwear.wear.laws import (AR_DENSITY, AR_HARDNESS, AR_K_HIGH, AR_K_LOW, AR_K_MILD, AR_K_SEIZURE, AR_P_RATIO,
                                AR_V_HIGH, AR_V_LOW, LAW_ARCHARD, LAW_ENERGY, USFD_BREAKS, USFD_CATASTROPHIC,
                                USFD_MILD_SLOPE, USFD_SEVERE)

# Kernels marked ``_nrt=False`` run without numba's reference counting: they allocate nothing, and the
# count updates on every call and array view cost a quarter of the step loop's time (see
# railwear.dynamics._kernels, docs/dynamics.md). Such a kernel may not allocate or assign slices.

_B1, _B2 = USFD_BREAKS
_K1, _K2 = USFD_MILD_SLOPE, USFD_SEVERE
_K3A, _K3B = USFD_CATASTROPHIC
_HALF_PI = 0.5 * np.pi


@njit(cache=True, inline="always")
def wear_rate(law_id, coefficients, region, work, area):
    """Wear mass per distance [kg/m] for frictional work per metre [N] and contact area [m^2] (energy, USFD).

    ``coefficients`` is the law's kernel vector (``WearLaw.coefficients``): for the energy law
    k [kg/(N m)] of the tread (region 0) and of the flange (region 1)."""
    if work <= 0.0:
        return 0.0
    if law_id == LAW_ENERGY:
        return coefficients[region] * work
    area_mm2 = area * 1e6
    if area_mm2 <= 0.0:
        return 0.0
    x = work / area_mm2
    if x < _B1:
        k = _K1 * x
    elif x < _B2:
        k = _K2
    else:
        k = _K3A * x + _K3B
    return k * area_mm2 * 1e-9


@njit(cache=True, inline="always")
def law_rate(law_id, coefficients, region, work, area, normal_force, friction, sliding_speed):
    """Wear mass per distance [kg/m] of any law: work [N], area [m^2]; for Archard's map also the normal
    force [N] (pressure N / area), friction coefficient [-] and sliding speed [m/s]
    (twin: ``WearLaw.region_rate``)."""
    if law_id != LAW_ARCHARD:
        return wear_rate(law_id, coefficients, region, work, area)
    if work <= 0.0 or friction <= 0.0:
        return 0.0
    c = coefficients
    v = abs(sliding_speed)
    if v < c[AR_V_LOW]:
        k = c[AR_K_LOW]
    elif v < c[AR_V_HIGH]:
        k = c[AR_K_MILD]
    else:
        k = c[AR_K_HIGH]
    if area > 0.0 and normal_force / area > c[AR_P_RATIO] * c[AR_HARDNESS]:
        k = c[AR_K_SEIZURE]
    return c[AR_DENSITY] * k / (friction * c[AR_HARDNESS]) * work


@njit(cache=True, inline="always")
def _ellipse_cdf(u):
    """Fraction of an ellipse's area left of u (u in half-widths from its centre)."""
    if u <= -1.0:
        return 0.0
    if u >= 1.0:
        return 1.0
    return 0.5 + (u * np.sqrt(1.0 - u * u) + np.arcsin(u)) / np.pi


@njit(cache=True, _nrt=False)
def spread(bin_y0, bin_width, centre, half_width, mass, row, angle, angle_row):
    """Add ``mass`` [kg] to the bins of ``row`` as an ellipse of ``half_width`` [m] around ``centre`` [m].

    Each bin receives the ellipse's area between its edges (the contact patch's longitudinal extent at
    each lateral position); mass outside the binned range goes to the end bins. ``angle_row`` gathers
    mass * contact angle (the wear-weighted contact angle per bin, a diagnostic).
    """
    n = row.shape[0]
    if mass <= 0.0:
        return
    if half_width <= 0.0:
        i = int((centre - bin_y0) / bin_width)
        i = min(max(i, 0), n - 1)
        row[i] += mass
        angle_row[i] += mass * angle
        return
    first = int(np.floor((centre - half_width - bin_y0) / bin_width))
    last = int(np.floor((centre + half_width - bin_y0) / bin_width))
    for i in range(first, last + 1):
        lo = bin_y0 + i * bin_width
        part = _ellipse_cdf((lo + bin_width - centre) / half_width) - _ellipse_cdf((lo - centre) / half_width)
        j = min(max(i, 0), n - 1)
        row[j] += mass * part
        angle_row[j] += mass * part * angle


@njit(cache=True, _nrt=False)
def spread_uniform(bin_y0, bin_width, lo, hi, mass, row, angle, angle_row):
    """Add ``mass`` [kg] to the bins of ``row`` uniformly over [lo, hi] [m] of the wheel's lateral coordinate
    (one strip of a patch); mass outside the binned range goes to the end bins."""
    n = row.shape[0]
    if mass <= 0.0:
        return
    first = int(np.floor((lo - bin_y0) / bin_width))
    last = int(np.floor((hi - bin_y0) / bin_width))
    if last <= first:
        j = min(max(first, 0), n - 1)
        row[j] += mass
        angle_row[j] += mass * angle
        return
    density = mass / (hi - lo)
    for i in range(first, last + 1):
        left = max(lo, bin_y0 + i * bin_width)
        right = min(hi, bin_y0 + (i + 1) * bin_width)
        if right <= left:
            continue
        part = density * (right - left)
        j = min(max(i, 0), n - 1)
        row[j] += part
        angle_row[j] += part * angle


@njit(cache=True, _nrt=False)
def gather_strips(strip_start, strip_separation, y0, dy, psi0, dpsi, y, psi, side, region, out):
    """The strips' separations [m] of one wheel region at wheelset shift ``y`` [m] and yaw ``psi`` [rad],
    bilinear between the table's nodes strip by strip (twin: ``ContactTable.strips``).

    Writes ``out[:count]`` and returns ``(first, count)``: strip ``first + j`` lies at wheel lateral
    position ``(first + j) * STRIP_WIDTHS[region]``. ``count`` is 0 when the four nodes' windows span more
    than ``out`` holds (a contact point jumping between nodes; the caller falls back to the ellipse).
    """
    npsi = strip_start.shape[0]
    ny = strip_start.shape[1]
    ty = (y - y0) / dy
    iy = min(int(ty), ny - 2)
    fy = ty - iy
    if npsi > 1:
        tp = (psi - psi0) / dpsi
        ip = min(int(tp), npsi - 2)
        fp = tp - ip
        n_nodes = 4
    else:
        ip = 0
        fp = 0.0
        n_nodes = 2
    first = 1 << 60
    last = -(1 << 60)
    for node in range(n_nodes):
        i = ip + node // 2
        j = iy + node % 2
        start = strip_start[i, j, side, region]
        first = min(first, start)
        last = max(last, start + STRIP_COUNT)
    count = last - first
    if count > out.shape[0]:
        return first, 0
    for m in range(count):
        out[m] = 0.0
    for node in range(n_nodes):
        i = ip + node // 2
        j = iy + node % 2
        wp = fp if node // 2 == 1 else 1.0 - fp
        wy = fy if node % 2 == 1 else 1.0 - fy
        weight = wp * wy
        offset = strip_start[i, j, side, region] - first
        for m in range(count):
            inside = offset <= m < offset + STRIP_COUNT
            out[m] += weight * (strip_separation[i, j, side, region, m - offset] if inside else 1.0)
    for m in range(count):
        if out[m] > 1.0:
            out[m] = 1.0
    return first, count


@njit(cache=True, _nrt=False)
def strip_loads(separation, count, cos_angle, radius, approach, virtual_penetration, normal_force, strip_width,
                half, pressure):
    """Kik-Piotrowski half-lengths [m] and peak pressures [Pa] of ``count`` strips at ``approach`` [m].

    Strip j is loaded where g_j = eps delta - h_j > 0 (virtual penetration, Piotrowski & Kik 2008); its
    half-length is sqrt(2 g_j / k) with the longitudinal curvature k = cos(contact angle) / rolling radius,
    its peak pressure p0 sqrt(g_j / g_max). One p0 for the whole region, set so that the strips' loads
    sum (pi/2) p_j l_j w to ``normal_force`` [N] (the dynamics' load: the Boussinesq condition has set it
    already; each disjoint part's own p0 is not kept here). Returns the sum of the strips' loads [N]
    (0: no strip loaded).
    """
    curvature = cos_angle / radius
    eps_delta = virtual_penetration * approach
    total = 0.0
    for j in range(count):
        g = eps_delta - separation[j]
        if g > 0.0:
            half[j] = np.sqrt(2.0 * g / curvature)
            pressure[j] = np.sqrt(g)
            total += pressure[j] * half[j]
        else:
            half[j] = 0.0
            pressure[j] = 0.0
    if total <= 0.0 or normal_force <= 0.0:
        return 0.0
    p0 = normal_force / (_HALF_PI * total * strip_width)
    for j in range(count):
        pressure[j] *= p0
    return normal_force


@njit(cache=True, _nrt=False)
def hertz_strips(semi_axis_a, semi_axis_b, normal_force, half, pressure, lateral):
    """HERTZ_STRIPS equal strips across a Hertz ellipse (semi-axes a along the rolling direction, b across
    [m]): lateral positions [m] from its centre, half-lengths a sqrt(1 - y^2/b^2) [m] and peak pressures
    p0 sqrt(1 - y^2/b^2) [Pa], p0 set so that the strips' loads sum to ``normal_force`` [N]. Returns the
    strip width [m]."""
    n = HERTZ_STRIPS
    width = 2.0 * semi_axis_b / n
    total = 0.0
    for j in range(n):
        y = -semi_axis_b + (j + 0.5) * width
        s = np.sqrt(max(1.0 - (y / semi_axis_b) ** 2, 0.0))
        lateral[j] = y
        half[j] = semi_axis_a * s
        pressure[j] = s
        total += s * half[j]
    p0 = normal_force / (_HALF_PI * total * width) if total > 0.0 else 0.0
    for j in range(n):
        pressure[j] *= p0
    return width


@njit(cache=True, _nrt=False)
def strip_wear(law_id, coefficients, region, side, diag_k, P, speed, distance, from_table, strip_start, strip_separation,
               table, virtual_penetration, scratch, bin_y0, bin_width, row, angle_row):
    """Spread one region's wear of one wheel over the profile bins strip by strip; returns the mass [kg],
    or -1 where the strips are not available (the caller spreads the ellipse instead).

    The frictional work of the region (tread: T gamma = -(Fx gx + Fy gy + Mz phi) of the dynamics'
    creep model; flange: F_s dv/v) is shared among the patch's strips: on the tread by the frictional work
    density of FASTSIM on the strips (Kalker 1982; Piotrowski & Kik 2008) at the contact's creepages, on
    the flange, which slides everywhere, by the strips' normal loads. Each strip's wear follows from its
    own work, area, load and sliding speed by the law, and is laid uniformly over the strip's width of
    wheel profile. Strips: the contact table's Kik-Piotrowski strips at the region's approach
    (``from_table``), else HERTZ_STRIPS strips across the Hertz ellipse.
    ``table`` = (y0, dy, psi0, dpsi) of the table grid; ``distance`` [m] rolled in the interval; ``side`` 0
    right, 1 left; ``diag_k`` the wheel's diagnostics; ``strip_start``, ``strip_separation`` its wheelset's.
    """
    tread = region == REGION_TREAD
    normal_force = diag_k[D_NT] if tread else diag_k[D_NF]
    if normal_force <= 0.0:
        return 0.0
    angle = diag_k[D_ANG] if tread else diag_k[D_ANGF]
    cos_angle = np.cos(angle)
    centre = diag_k[D_WY] if tread else diag_k[D_WYF]
    a = diag_k[D_A] if tread else diag_k[D_AF]
    b = diag_k[D_B] if tread else diag_k[D_BF]
    half = scratch[S_HALF]
    pressure = scratch[S_PRESSURE]
    lateral = scratch[S_LATERAL]
    wheel_y = scratch[S_WHEEL_Y]
    if from_table:
        first, count = gather_strips(strip_start, strip_separation, table[0], table[1], table[2], table[3],
                                     diag_k[D_TY], diag_k[D_TPSI], side, region, scratch[S_SEPARATION])
        if count == 0:
            return -1.0
        strip_width = STRIP_WIDTHS[region] / cos_angle  # along the tangent plane [m]
        radius = diag_k[D_R] if tread else P[R0]
        approach = diag_k[D_DT] if tread else diag_k[D_DF]
        # only the loaded run of strips is worked on (the window is several times the patch)
        separation = scratch[S_SEPARATION]
        eps_delta = virtual_penetration * approach
        lo = 0
        while lo < count and separation[lo] >= eps_delta:
            lo += 1
        hi = count
        while hi > lo and separation[hi - 1] >= eps_delta:
            hi -= 1
        if hi <= lo:
            return -1.0
        first += lo
        count = hi - lo
        if strip_loads(separation[lo:hi], count, cos_angle, radius, approach, virtual_penetration, normal_force,
                       strip_width, half, pressure) <= 0.0:
            return -1.0
        for j in range(count):
            wheel_y[j] = (first + j) * STRIP_WIDTHS[region]
            lateral[j] = (wheel_y[j] - centre) / cos_angle
        width_on_wheel = STRIP_WIDTHS[region]
    else:
        if a <= 0.0 or b <= 0.0:
            return -1.0
        count = HERTZ_STRIPS
        strip_width = hertz_strips(a, b, normal_force, half, pressure, lateral)
        for j in range(count):
            wheel_y[j] = centre + lateral[j] * cos_angle
        width_on_wheel = strip_width * cos_angle
    normal = scratch[S_NORMAL]
    work = scratch[S_WORK]
    slip = scratch[S_SLIP]
    if tread:
        total_work = -(diag_k[D_FX] * diag_k[D_GX] + diag_k[D_FY] * diag_k[D_GY] + diag_k[D_MZ] * diag_k[D_PHI])
        friction = P[MU]
        gx, gy, phi = diag_k[D_GX], diag_k[D_GY], diag_k[D_PHI]
        ea = a if a > 0.0 else 1e-3
        eb = b if b > 0.0 else 1e-3
        c11, c22, c23 = kalker_at(P, np.log(ea / eb))
        g = P[G_MOD]
        l1 = 8.0 * ea / (3.0 * g * c11)
        l2 = 8.0 * ea / (3.0 * g * c22)
        l3 = np.pi * ea * np.sqrt(ea / eb) / (4.0 * g * c23)
        wl = weighted_flexibility(half[:count], pressure[:count], strip_width, gx, gy, phi, l1, l2, l3)
        fastsim_strips(lateral[:count], half[:count], pressure[:count], strip_width, gx, gy, phi, friction, l1, l2,
                       l3, wl, FASTSIM_ELEMENTS, True, scratch[S_FX, :count], scratch[S_FY, :count], normal[:count],
                       slip[:count], work[:count])
        weight_sum = 0.0
        for j in range(count):
            work[j] *= strip_width
            weight_sum += work[j]
        if weight_sum <= 0.0:  # full adhesion: FASTSIM releases nothing; share by load
            for j in range(count):
                work[j] = normal[j]
                weight_sum += normal[j]
    else:
        total_work = diag_k[D_FS] * diag_k[D_VS] / speed
        friction = P[MU_F]
        weight_sum = 0.0
        for j in range(count):
            normal[j] = _HALF_PI * pressure[j] * half[j] * strip_width
            work[j] = normal[j]
            slip[j] = 1.0
            weight_sum += normal[j]
    if total_work <= 0.0 or weight_sum <= 0.0:
        return 0.0
    mass_total = 0.0
    for j in range(count):
        if work[j] <= 0.0 or half[j] <= 0.0:
            continue
        strip_work = total_work * work[j] / weight_sum
        area = 2.0 * half[j] * strip_width
        n_j = _HALF_PI * pressure[j] * half[j] * strip_width
        if tread:
            sliding = speed * strip_work / (friction * n_j * max(slip[j], 1.0 / FASTSIM_ELEMENTS))
        else:
            sliding = diag_k[D_VS]
        mass = law_rate(law_id, coefficients, region, strip_work, area, n_j, friction, sliding) * distance
        spread_uniform(bin_y0, bin_width, wheel_y[j] - 0.5 * width_on_wheel, wheel_y[j] + 0.5 * width_on_wheel, mass,
                       row, angle, angle_row)
        mass_total += mass
    return mass_total


@njit(cache=True, _nrt=False)
def accumulate(accumulator, x, s_prev, h, P, diag):
    """Add one sampling interval's wear of every wheel to its section's bins.

    ``accumulator`` is ``WearAccumulator.arrays()``: (settings, law coefficients, section bounds [m],
    wear mass [section, wheel, bin] [kg], mass * contact angle [kg rad], frictional work
    [section, wheel, tread/flange] [J], the tables' strip starts and separations [wheelset, psi, y, side,
    region(, strip)], scratch). ``x`` is the state after the interval, ``s_prev`` [m] the car body's
    distance at its start and ``h`` [s] its duration; ``diag`` the wheels' diagnostics at ``x``. Only wheels
    between the accumulator's start and end positions count.
    """
    settings, coefficients, sec_bounds, wear_mass, wear_angle, work, strip_start, strip_separation, scratch = accumulator
    if settings[ACC_ACTIVE] == 0.0:
        return
    ds = x[S_INDEX] - s_prev
    if ds <= 0.0:
        return
    law_id = int(settings[ACC_LAW])
    bin_y0, bin_width = settings[ACC_BIN_Y0], settings[ACC_BIN_WIDTH]
    strips = settings[ACC_DISTRIBUTION] == DISTRIBUTION_STRIPS
    from_table = settings[ACC_HAS_STRIPS] != 0.0
    table = (settings[ACC_TAB_Y0], settings[ACC_TAB_DY], settings[ACC_TAB_PSI0], settings[ACC_TAB_DPSI])
    eps = settings[ACC_VIRTUAL_PENETRATION]
    V = ds / h  # running speed over the interval [m/s]
    for k in range(N_WHEELS):
        w = k // 2
        Xb = P[A_C] if w < 2 else -P[A_C]
        Xw = P[A_B] if w % 2 == 0 else -P[A_B]
        s_w = x[S_INDEX] + Xb + Xw
        if s_w < settings[ACC_START] or s_w >= settings[ACC_END]:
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
        flange_work = diag[k, D_FS] * diag[k, D_VS] / V if diag[k, D_NF] > 0.0 else 0.0  # F_s dv/v [N]
        work[sec, k, REGION_TREAD] += max(tread_work, 0.0) * ds
        work[sec, k, REGION_FLANGE] += flange_work * ds
        done_tread = -1.0
        done_flange = -1.0 if diag[k, D_NF] > 0.0 else 0.0
        if strips:
            ws = w if from_table else 0
            done_tread = strip_wear(law_id, coefficients, REGION_TREAD, k % 2, diag[k], P, V, ds, from_table,
                                    strip_start[ws], strip_separation[ws], table, eps, scratch, bin_y0, bin_width,
                                    wear_mass[sec, k], wear_angle[sec, k])
            if diag[k, D_NF] > 0.0:
                done_flange = strip_wear(law_id, coefficients, REGION_FLANGE, k % 2, diag[k], P, V, ds, from_table,
                                         strip_start[ws], strip_separation[ws], table, eps, scratch, bin_y0,
                                         bin_width, wear_mass[sec, k], wear_angle[sec, k])
        if done_tread < 0.0:
            area = np.pi * diag[k, D_A] * diag[k, D_B]
            sliding = V * tread_work / (P[MU] * diag[k, D_NT]) if diag[k, D_NT] > 0.0 else 0.0
            mass = law_rate(law_id, coefficients, REGION_TREAD, tread_work, area, diag[k, D_NT], P[MU], sliding) * ds
            spread(bin_y0, bin_width, diag[k, D_WY], diag[k, D_B] * np.cos(diag[k, D_ANG]), mass,
                   wear_mass[sec, k], diag[k, D_ANG], wear_angle[sec, k])
        if done_flange < 0.0:
            area_f = np.pi * diag[k, D_AF] * diag[k, D_BF]
            mass_f = law_rate(law_id, coefficients, REGION_FLANGE, flange_work, area_f, diag[k, D_NF], P[MU_F],
                              diag[k, D_VS]) * ds
            spread(bin_y0, bin_width, diag[k, D_WYF], diag[k, D_BF] * np.cos(diag[k, D_ANGF]), mass_f,
                   wear_mass[sec, k], diag[k, D_ANGF], wear_angle[sec, k])
