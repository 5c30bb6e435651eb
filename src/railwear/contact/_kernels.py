"""Compiled kernels of the rigid wheel-rail contact search and of the contact-table lookup.

Plain float64 arrays in, no Python objects, no allocation in the inner loops. The readable reference of
the same algorithm is :func:`railwear.contact.geometry.solve_contact_numpy`; tests compare the two.

Array conventions (``k`` = side, 0 right, 1 left):

* wheel grid per side (uniform in the wheel's local lateral coordinate, ascending): axial coordinate
  ``s`` [m] (signed, negative on the left), radius ``r`` [m], ``dr/ds`` [-], lateral curvature [1/m],
  local lateral coordinate [m]; ``split`` = first index of the tread region (indices below it are the
  flange region).
* the quantities written per contact are those of :mod:`railwear.contact.layout`, in its order.
* rail grid per side (uniform in the track lateral coordinate Y, ascending): height Z [m], slope dZ/dY
  [-], lateral curvature [1/m]; ``Y = side * (offset + y_local)`` with side = +1 right, -1 left.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from railwear.contact._kp_kernels import kp_region
from railwear.contact.layout import (LEVEL_EXPONENTS, NO_PATCH_LOG, Q_ANGLE, Q_GAP, Q_NORMAL_GAP, Q_RADIUS,
                                     Q_RAIL_CURVATURE, Q_RAIL_Y, Q_WHEEL_CURVATURE, Q_WHEEL_Y, Q_X, Q_Y, Q_Z)

# Kernels marked ``_nrt=False`` run without numba's reference counting: they allocate nothing, and the
# count updates on every call and array view cost a quarter of the step loop's time (see
# railwear.dynamics._kernels, docs/dynamics.md). Such a kernel may not allocate or assign slices.

_BIG = 1e30

#: Gap stored where a region has no rail beneath it [m]; its rail quantities are stored as 0. A finite
#: value keeps bilinear interpolation free of inf * 0 = NaN.
NO_CONTACT_GAP = 1.0


@njit(cache=True, inline="always")
def _axis(psi, phi):
    ax = -np.sin(psi) * np.cos(phi)
    ay = np.cos(psi) * np.cos(phi)
    az = np.sin(phi)
    nb = np.sqrt(1.0 - ax * ax)
    b1x, b1y, b1z = (1.0 - ax * ax) / nb, -ax * ay / nb, -ax * az / nb
    b2x = ay * b1z - az * b1y
    b2y = az * b1x - ax * b1z
    b2z = ax * b1y - ay * b1x
    return ax, ay, az, nb, b1x, b1y, b1z, b2x, b2y, b2z


@njit(cache=True, inline="always")
def _locus(s, r, drds, y_ws, ax, ay, az, nb, b1x, b1y, b1z, b2x, b2y, b2z):
    """Point of the wheel circle at axial position s whose surface normal is normal to the rail axis."""
    c = drds * ax / nb
    if c > 1.0:
        c = 1.0
    elif c < -1.0:
        c = -1.0
    sn = np.sqrt(1.0 - c * c)
    ux = c * b1x + sn * b2x
    uy = c * b1y + sn * b2y
    uz = c * b1z + sn * b2z
    return s * ax + r * ux, y_ws + s * ay + r * uy, s * az + r * uz


@njit(cache=True, inline="always")
def _grid_interp(values, x0, dx, x):
    t = (x - x0) / dx
    n = values.shape[0]
    if t < 0.0 or t > n - 1.0:
        return np.nan
    i = int(t)
    if i >= n - 1:
        i = n - 2
    f = t - i
    return values[i] * (1.0 - f) + values[i + 1] * f


@njit(cache=True, inline="always")
def _frac_interp(values, fi):
    i = int(fi)
    if i >= values.shape[0] - 1:
        return values[values.shape[0] - 1]
    f = fi - i
    return values[i] * (1.0 - f) + values[i + 1] * f


@njit(cache=True, _nrt=False)
def side_minima(y_ws, psi, phi, s, r, drds, split, rail_y0, rail_dy, rail_z, gaps, result):
    """Lowest vertical wheel-rail gap in the flange and tread regions of one wheel (wheelset z = 0).

    ``gaps`` is scratch space of the wheel grid's size. ``result[region] = (min gap [m], fractional
    index)``, the minimum refined by a parabola through the lowest grid point and its neighbours.
    """
    ax, ay, az, nb, b1x, b1y, b1z, b2x, b2y, b2z = _axis(psi, phi)
    n = s.shape[0]
    for i in range(n):
        _, Y, Z = _locus(s[i], r[i], drds[i], y_ws, ax, ay, az, nb, b1x, b1y, b1z, b2x, b2y, b2z)
        zr = _grid_interp(rail_z, rail_y0, rail_dy, Y)
        gaps[i] = _BIG if np.isnan(zr) else Z - zr
    for region in range(2):
        lo = split if region == 0 else 0
        hi = n if region == 0 else split
        best = lo
        for i in range(lo, hi):
            if gaps[i] < gaps[best]:
                best = i
        g = gaps[best]
        fi = float(best)
        if best > lo and best < hi - 1 and g < _BIG:
            gm, gp = gaps[best - 1], gaps[best + 1]
            curv = gm - 2.0 * g + gp
            if gm < _BIG and gp < _BIG and curv > 0.0:
                t = 0.5 * (gm - gp) / curv
                if -0.5 <= t <= 0.5:
                    fi = best + t
                    g = g - 0.125 * (gm - gp) * (gm - gp) / curv
        result[region, 0] = g
        result[region, 1] = fi


@njit(cache=True, _nrt=False)
def _height(res, support_tread_only):
    if support_tread_only:
        return res[0, 0]
    return min(res[0, 0], res[1, 0])


@njit(cache=True, _nrt=False)
def _roll_balance(phi, y_ws, psi, sR, rR, dR, splitR, sL, rL, dL, splitL, railR_y0, railR_dy, railR_z,
                  railL_y0, railL_dy, railL_z, support_tread_only, gapsR, gapsL, resR, resL):
    side_minima(y_ws, psi, phi, sR, rR, dR, splitR, railR_y0, railR_dy, railR_z, gapsR, resR)
    side_minima(y_ws, psi, phi, sL, rL, dL, splitL, railL_y0, railL_dy, railL_z, gapsL, resL)
    hR, hL = _height(resR, support_tread_only), _height(resL, support_tread_only)
    if hR >= _BIG or hL >= _BIG:
        return np.nan
    return hR - hL


@njit(cache=True, _nrt=False)
def solve_roll(y_ws, psi, phi_guess, sR, rR, dR, splitR, sL, rL, dL, splitL,
               railR_y0, railR_dy, railR_z, railL_y0, railL_dy, railL_z,
               support_tread_only, gapsR, gapsL, resR, resL):
    """Wheelset roll phi [rad] at which both wheels touch their rails; returns (phi, status).

    F(phi) = h_right(phi) - h_left(phi) rises with phi (raising the right end) for ordinary profiles.
    The root is bracketed by stepping out from the guess (steps doubling from 1e-4 rad, |phi| <= 0.1),
    then found by the Illinois variant of regula falsi, with a bisection whenever a step fails to halve
    the bracket: it converges on any bracketed sign change, also where worn profiles make F kinked or
    not monotone. Status 0 = converged, 1 = no contact on a side, 2 = no sign change within +-0.1 rad.
    """
    args = (y_ws, psi, sR, rR, dR, splitR, sL, rL, dL, splitL, railR_y0, railR_dy, railR_z,
            railL_y0, railL_dy, railL_z, support_tread_only, gapsR, gapsL, resR, resL)
    f0 = _roll_balance(phi_guess, *args)
    if np.isnan(f0):
        return phi_guess, 1
    if abs(f0) < 1e-12:
        return phi_guess, 0
    # bracket
    step = 1e-4
    direction = -1.0 if f0 > 0.0 else 1.0
    a, fa = phi_guess, f0
    b, fb = phi_guess, f0
    found = False
    while abs(b) < 0.1:
        b = a + direction * step
        fb = _roll_balance(b, *args)
        if np.isnan(fb):
            return b, 1
        if fb * fa <= 0.0:
            found = True
            break
        a, fa = b, fb
        step *= 2.0
    if not found:
        return phi_guess, 2
    lo, flo, hi, fhi = (a, fa, b, fb) if a < b else (b, fb, a, fa)
    side = 0
    phi = lo
    for _ in range(200):
        width = hi - lo
        if flo != fhi:
            phi = (lo * fhi - hi * flo) / (fhi - flo)
        else:
            phi = 0.5 * (lo + hi)
        if not (lo < phi < hi):
            phi = 0.5 * (lo + hi)
        f = _roll_balance(phi, *args)
        if np.isnan(f):
            return phi, 1
        if abs(f) < 1e-12:
            return phi, 0
        if (f < 0.0) == (flo < 0.0):
            lo, flo = phi, f
            if side == -1:
                fhi *= 0.5  # Illinois: halve the stale end's value
            side = -1
        else:
            hi, fhi = phi, f
            if side == 1:
                flo *= 0.5
            side = 1
        if hi - lo > 0.5 * width:  # too slow: bisect once
            mid = 0.5 * (lo + hi)
            fm = _roll_balance(mid, *args)
            if np.isnan(fm):
                return mid, 1
            if (fm < 0.0) == (flo < 0.0):
                lo, flo = mid, fm
            else:
                hi, fhi = mid, fm
            phi = mid
        if hi - lo < 1e-13:
            break
    # leave the side minima evaluated at the returned roll
    _roll_balance(phi, *args)
    return phi, 0


#: Half-width [m] of the rail taken around a flange's contact point for its normal gap: the rail head's
#: gauge side from its crest to below the gauge point.
NORMAL_GAP_WINDOW = 0.02


@njit(cache=True, _nrt=False)
def region_normal_gap(y_ws, psi, phi, s, r, drds, lo, hi, cz, rail_y0, rail_dy, rail_z, y_contact, theta):
    """Gap [m] of the wheel region lo..hi-1 to the rail normal to the contact plane of angle ``theta``
    [rad] (track frame, arctan of the rail slope at the contact point ``y_contact`` [m]); negative where
    they overlap, _BIG where no wheel point lies over the rail.

    Both curves are turned into the contact plane's frame (tangent t, normal n = (-sin theta, cos
    theta)); the rail, single-valued in t on the span around the contact point where t increases along
    it, is interpolated at each wheel point's t, and the least difference of n is the gap. To first order
    in the slope difference it is the vertical gap times cos(theta); on a steep flange face, where a mm
    of lateral shift changes the vertical gap by tens of mm and the lowest vertical gap can lie on
    another part of the face than the deepest normal overlap, it is what a flange-force model needs.
    The separation normal to the tangent plane is that of the virtual-penetration method (Piotrowski &
    Kik, Vehicle System Dynamics 46 (2008) 27-48, sec. 3); ``cz`` [m] is the wheelset's height offset of
    the table node, the wheel arrays as in `side_minima`.
    """
    ct = np.cos(theta)
    st = np.sin(theta)
    nr = rail_z.shape[0]
    j0 = int((y_contact - rail_y0) / rail_dy + 0.5)
    if j0 < 0 or j0 > nr - 1:
        return _BIG
    # the rail's span around the contact point, within NORMAL_GAP_WINDOW, on which its tangent coordinate
    # increases
    reach = int(NORMAL_GAP_WINDOW / rail_dy)
    first = max(0, j0 - reach)
    last = min(nr - 1, j0 + reach)
    jlo = j0
    while jlo > first and ((rail_y0 + (jlo - 1) * rail_dy) * ct + rail_z[jlo - 1] * st
                       < (rail_y0 + jlo * rail_dy) * ct + rail_z[jlo] * st):
        jlo -= 1
    jhi = j0
    while jhi < last and ((rail_y0 + (jhi + 1) * rail_dy) * ct + rail_z[jhi + 1] * st
                            > (rail_y0 + jhi * rail_dy) * ct + rail_z[jhi] * st):
        jhi += 1
    if jhi == jlo:
        return _BIG
    t_lo = (rail_y0 + jlo * rail_dy) * ct + rail_z[jlo] * st
    t_hi = (rail_y0 + jhi * rail_dy) * ct + rail_z[jhi] * st
    ax, ay, az, nb, b1x, b1y, b1z, b2x, b2y, b2z = _axis(psi, phi)
    best = _BIG
    for i in range(lo, hi):
        _, Y, Z = _locus(s[i], r[i], drds[i], y_ws, ax, ay, az, nb, b1x, b1y, b1z, b2x, b2y, b2z)
        Z += cz
        tw = Y * ct + Z * st
        if tw < t_lo or tw > t_hi:
            continue
        a = jlo
        b = jhi
        while b - a > 1:  # bisection for the rail segment a..a+1 holding tw
            m = (a + b) // 2
            if (rail_y0 + m * rail_dy) * ct + rail_z[m] * st <= tw:
                a = m
            else:
                b = m
        ya = rail_y0 + a * rail_dy
        yb = ya + rail_dy
        ta = ya * ct + rail_z[a] * st
        tb = yb * ct + rail_z[b] * st
        na = -ya * st + rail_z[a] * ct
        nb_ = -yb * st + rail_z[b] * ct
        f = (tw - ta) / (tb - ta) if tb > ta else 0.0
        g = (-Y * st + Z * ct) - (na + (nb_ - na) * f)
        if g < best:
            best = g
    return best


@njit(cache=True, _nrt=False)
def contact_quantities(y_ws, psi, phi, side_sign, s, r, drds, curv_w, wheel_y, split, res, cz,
                       rail_offset, rail_y0, rail_dy, rail_z, rail_slope, rail_curv, out):
    """Fill ``out[region, quantity]`` for one wheel from the refined minima ``res`` (see CONTACT_QUANTITIES)."""
    ax, ay, az, nb, b1x, b1y, b1z, b2x, b2y, b2z = _axis(psi, phi)
    for region in range(2):
        fi = res[region, 1]
        si = _frac_interp(s, fi)
        ri = _frac_interp(r, fi)
        di = _frac_interp(drds, fi)
        X, Y, Z = _locus(si, ri, di, y_ws, ax, ay, az, nb, b1x, b1y, b1z, b2x, b2y, b2z)
        slope = _grid_interp(rail_slope, rail_y0, rail_dy, Y)
        touching = res[region, 0] < _BIG and not np.isnan(slope)
        out[region, Q_GAP] = res[region, 0] + cz if touching else NO_CONTACT_GAP
        out[region, Q_WHEEL_Y] = _frac_interp(wheel_y, fi)
        out[region, Q_RAIL_Y] = side_sign * Y - rail_offset
        out[region, Q_RADIUS] = ri
        out[region, Q_ANGLE] = np.arctan(side_sign * slope) if touching else 0.0
        out[region, Q_WHEEL_CURVATURE] = _frac_interp(curv_w, fi)
        out[region, Q_RAIL_CURVATURE] = _grid_interp(rail_curv, rail_y0, rail_dy, Y) if touching else 0.0
        out[region, Q_X] = X
        out[region, Q_Y] = Y
        out[region, Q_Z] = Z + cz
        # the normal gap: the tread's (contact angles below 45 degrees) to first order, the flange's in
        # the contact plane's frame
        normal = out[region, Q_GAP] * np.cos(out[region, Q_ANGLE]) if touching else NO_CONTACT_GAP
        if touching and region == 1:
            exact = region_normal_gap(y_ws, psi, phi, s, r, drds, 0, split, cz, rail_y0, rail_dy, rail_z, Y,
                                      np.arctan(slope))
            if exact < _BIG:
                normal = exact
        out[region, Q_NORMAL_GAP] = normal


@njit(cache=True)
def build_table(y_grid, psi_grid, with_roll, support_tread_only,
                sR, rR, dR, cR, wyR, splitR, sL, rL, dL, cL, wyL, splitL,
                offR, railR_y0, railR_dy, railR_z, railR_slope, railR_curv,
                offL, railL_y0, railL_dy, railL_z, railL_slope, railL_curv,
                values, roll, vertical, status):
    """Solve the contact at every (psi, y) node into ``values[i_psi, i_y, side, region, quantity]``.

    ``roll`` and ``vertical`` [rad, m] receive the wheelset roll and the height of its centre above the
    position where both wheels touch at zero roll on the rail tops (z of the axle centre minus its
    nominal value is taken by the caller). Nodes are swept outward from y = 0 so that each roll solve
    starts from its neighbour's solution.
    """
    gapsR = np.empty(sR.shape[0])
    gapsL = np.empty(sL.shape[0])
    resR = np.empty((2, 2))
    resL = np.empty((2, 2))
    ny = y_grid.shape[0]
    centre = int(np.argmin(np.abs(y_grid)))
    for ip in range(psi_grid.shape[0]):
        psi = psi_grid[ip]
        for direction in (1, -1):
            phi = 0.0
            start = centre if direction == 1 else centre - 1
            stop = ny if direction == 1 else -1
            for iy in range(start, stop, direction):
                y = y_grid[iy]
                if with_roll:
                    phi, st = solve_roll(y, psi, phi, sR, rR, dR, splitR, sL, rL, dL, splitL,
                                         railR_y0, railR_dy, railR_z, railL_y0, railL_dy, railL_z,
                                         support_tread_only, gapsR, gapsL, resR, resL)
                    hR = _height(resR, support_tread_only)
                    czR = -hR
                    czL = -hR
                else:
                    side_minima(y, psi, 0.0, sR, rR, dR, splitR, railR_y0, railR_dy, railR_z, gapsR, resR)
                    side_minima(y, psi, 0.0, sL, rL, dL, splitL, railL_y0, railL_dy, railL_z, gapsL, resL)
                    hR = _height(resR, support_tread_only)
                    hL = _height(resL, support_tread_only)
                    st = 1 if (hR >= _BIG or hL >= _BIG) else 0
                    czR = -hR
                    czL = -hL
                    phi = 0.0
                status[ip, iy] = st
                roll[ip, iy] = phi
                vertical[ip, iy] = czR
                contact_quantities(y, psi, phi, 1.0, sR, rR, dR, cR, wyR, splitR, resR, czR,
                                   offR, railR_y0, railR_dy, railR_z, railR_slope, railR_curv, values[ip, iy, 0])
                contact_quantities(y, psi, phi, -1.0, sL, rL, dL, cL, wyL, splitL, resL, czL,
                                   offL, railL_y0, railL_dy, railL_z, railL_slope, railL_curv, values[ip, iy, 1])


@njit(cache=True, _nrt=False)
def lookup_wheel(values, y0, dy, psi0, dpsi, y, psi, side, out):
    """Bilinear interpolation of all quantities of one wheel at (y, psi); False if outside the table
    (also for a NaN position, whose range test fails).

    ``out`` has shape (N_REGIONS, N_QUANTITIES). This is the lookup the equations of motion call.
    """
    ny = values.shape[1]
    npsi = values.shape[0]
    ty = (y - y0) / dy
    if not (0.0 <= ty <= ny - 1.0):
        return False
    iy = min(int(ty), ny - 2)
    fy = ty - iy
    if npsi == 1:
        ip, fp = 0, 0.0
    else:
        tp = (psi - psi0) / dpsi
        if not (0.0 <= tp <= npsi - 1.0):
            return False
        ip = min(int(tp), npsi - 2)
        fp = tp - ip
    w00 = (1.0 - fy) * (1.0 - fp)
    w01 = fy * (1.0 - fp)
    w10 = (1.0 - fy) * fp
    w11 = fy * fp
    ip1 = ip + 1 if npsi > 1 else ip
    a = values[ip, iy, side]
    b = values[ip, iy + 1, side]
    c = values[ip1, iy, side]
    d = values[ip1, iy + 1, side]
    for region in range(a.shape[0]):
        for q in range(a.shape[1]):
            out[region, q] = (w00 * a[region, q] + w01 * b[region, q]
                              + w10 * c[region, q] + w11 * d[region, q])
    return True


#: Strip width [m] along the contact surface at which build_patch_levels samples the tread and the flange
#: (the gap interpolated linearly between the wheel grid's points): 0.2 mm puts 50 or more strips across
#: a tread patch, 0.1 mm 20 or more across a flange patch, whose steep surface the wheel grid's 0.1 mm
#: steps cross in 0.25 mm.
PATCH_STRIP_WIDTHS = (2e-4, 1e-4)
#: Largest half-window [m] of wheel profile around a region's contact point given to the patch.
PATCH_WINDOW = 0.03


@njit(cache=True, _nrt=False)
def _region_strips(gaps, lo, hi, g_min, cos_g, wy, centre, strip_width, start, region, out):
    """The window of strips of one region around its contact point (see build_patch_levels)."""
    n_strips = out.shape[0]
    first = int(np.floor(centre / strip_width + 0.5)) - n_strips // 2
    start[region] = first
    spacing = wy[1] - wy[0]
    for k in range(n_strips):
        t = ((first + k) * strip_width - wy[0]) / spacing
        i = int(np.floor(t))
        if i < lo or i + 1 > hi - 1:
            out[k] = 1.0
            continue
        if gaps[i] >= _BIG or gaps[i + 1] >= _BIG:
            out[k] = 1.0
            continue
        f = t - i
        sep = (gaps[i] * (1.0 - f) + gaps[i + 1] * f - g_min) * cos_g
        out[k] = sep if sep > 0.0 else 0.0


@njit(cache=True)
def build_patch_levels(y_grid, psi_grid, roll, values, approaches, youngs_modulus, poisson_ratio, virtual_penetration,
                       sR, rR, dR, wyR, splitR, sL, rL, dL, wyL, splitL,
                       railR_y0, railR_dy, railR_z, railL_y0, railL_dy, railL_z, out, strip_widths, strip_start,
                       strip_separation):
    """Kik-Piotrowski patch curves of every node, wheel and region into ``out[i_psi, i_y, side, region,
    level, (ln N, ln a, ln b)]`` at the normal ``approaches`` [m], each counted from the region's own
    first touch (railwear.contact.table.ContactTable.patch_levels).

    The region's strips are the wheel grid's points whose vertical gap lies within epsilon * (largest
    approach) / cos(gamma) of the region's minimum, sampled every PATCH_STRIP_WIDTHS[region] along the
    surface;
    tangent-plane coordinate s = y_wheel / cos(gamma), separation = (gap - gap_min) cos(gamma) (first
    order in the local slope difference), longitudinal curvature cos(gamma) / r (Meusnier). A part cut by
    the flange/tread split or the window ends there. A region without rail beneath it gets NO_PATCH_LOG.
    Levels whose virtual penetration reaches no strip are extended from the next with Hertz's exponents.

    The load-independent strips of each region go to ``strip_separation[i_psi, i_y, side, region, k]``
    [m]: the separation normal to the tangent plane (as above) of the strip centred at wheel_y =
    (``strip_start[...]`` + k) * ``strip_widths[region]`` [m], the window of strips centred on the rigid
    contact point; 1 m (no contact) outside the region or the profiles.
    """
    n_levels = approaches.shape[0]
    nmax = 8 * max(sR.shape[0], sL.shape[0]) + 8
    gaps = np.empty(max(sR.shape[0], sL.shape[0]))
    res = np.empty((2, 2))
    lat = np.empty(nmax)
    sep = np.empty(nmax)
    curv = np.empty(nmax)
    half = np.empty(nmax)
    pres = np.empty(nmax)
    threshold_normal = virtual_penetration * approaches[n_levels - 1]
    ln2 = np.log(2.0)
    for ip in range(psi_grid.shape[0]):
        psi = psi_grid[ip]
        for iy in range(y_grid.shape[0]):
            y = y_grid[iy]
            phi = roll[ip, iy]
            for side in range(2):
                if side == 0:
                    s, r, drds, wy, split = sR, rR, dR, wyR, splitR
                    rail_y0, rail_dy, rail_z = railR_y0, railR_dy, railR_z
                else:
                    s, r, drds, wy, split = sL, rL, dL, wyL, splitL
                    rail_y0, rail_dy, rail_z = railL_y0, railL_dy, railL_z
                n = s.shape[0]
                side_minima(y, psi, phi, s, r, drds, split, rail_y0, rail_dy, rail_z, gaps[:n], res)
                for region in range(2):
                    lo = split if region == 0 else 0
                    hi = n if region == 0 else split
                    g_min = res[region, 0]
                    if not g_min < _BIG or values[ip, iy, side, region, Q_GAP] >= NO_CONTACT_GAP:
                        strip_start[ip, iy, side, region] = 0
                        strip_separation[ip, iy, side, region, :] = 1.0
                        for k in range(n_levels):
                            out[ip, iy, side, region, k, 0] = NO_PATCH_LOG
                            out[ip, iy, side, region, k, 1] = -20.0
                            out[ip, iy, side, region, k, 2] = -20.0
                        continue
                    cos_g = np.cos(values[ip, iy, side, region, Q_ANGLE])
                    _region_strips(gaps, lo, hi, g_min, cos_g, wy, values[ip, iy, side, region, Q_WHEEL_Y],
                                   strip_widths[region], strip_start[ip, iy, side], region,
                                   strip_separation[ip, iy, side, region])
                    i0 = int(res[region, 1] + 0.5)
                    if i0 < lo:
                        i0 = lo
                    if i0 > hi - 1:
                        i0 = hi - 1
                    spacing = wy[1] - wy[0]
                    reach = int(PATCH_WINDOW / spacing)
                    threshold = threshold_normal / cos_g
                    first = i0
                    last = i0
                    for i in range(max(lo, i0 - reach), min(hi, i0 + reach + 1)):
                        if gaps[i] - g_min < threshold:
                            if i < first:
                                first = i
                            if i > last:
                                last = i
                    # strips every PATCH_STRIP_WIDTHS[region] along the surface, with a padding strip without
                    # contact at each end
                    step = PATCH_STRIP_WIDTHS[region] * cos_g
                    count = min(int((wy[last] - wy[first]) / step) + 1, nmax - 2)
                    m = 0
                    lat[m] = (wy[first] - step) / cos_g
                    sep[m] = 1.0
                    curv[m] = cos_g / r[first]
                    m += 1
                    for j in range(count):
                        t = first + j * step / spacing
                        i = min(int(t), n - 2)
                        f = t - i
                        lat[m] = (wy[first] + j * step) / cos_g
                        sep[m] = (gaps[i] * (1.0 - f) + gaps[i + 1] * f - g_min) * cos_g
                        if sep[m] < 0.0:
                            sep[m] = 0.0
                        curv[m] = cos_g / (r[i] * (1.0 - f) + r[i + 1] * f)
                        m += 1
                    lat[m] = lat[m - 1] + step / cos_g
                    sep[m] = 1.0
                    curv[m] = curv[m - 1]
                    m += 1
                    for k in range(n_levels - 1, -1, -1):
                        force, area, a_eq, b_eq, centroid = kp_region(lat[:m], sep[:m], curv[:m], approaches[k],
                                                                      youngs_modulus, poisson_ratio,
                                                                      virtual_penetration, half[:m], pres[:m])
                        if force > 0.0 and a_eq > 0.0 and b_eq > 0.0:
                            out[ip, iy, side, region, k, 0] = np.log(force)
                            out[ip, iy, side, region, k, 1] = np.log(a_eq)
                            out[ip, iy, side, region, k, 2] = np.log(b_eq)
                        else:  # below the first strip's reach: Hertz's exponents from the level above
                            step = np.log(approaches[k + 1] / approaches[k]) if k + 1 < n_levels else ln2
                            for qi in range(3):
                                e = LEVEL_EXPONENTS[qi]
                                above = out[ip, iy, side, region, k + 1, qi] if k + 1 < n_levels else -20.0
                                out[ip, iy, side, region, k, qi] = above - e * step
