"""Compiled wear kernels: wear rates by law id and spreading of a contact's wear over profile bins.

NumPy twins: `railwear.wear.laws` (rates) and `railwear.wear.distribution.spread_numpy` (spreading).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from railwear.wear.laws import (LAW_ENERGY, USFD_BREAKS, USFD_CATASTROPHIC, USFD_MILD_SLOPE,
                                USFD_SEVERE)

_B1, _B2 = USFD_BREAKS
_K1, _K2 = USFD_MILD_SLOPE, USFD_SEVERE
_K3A, _K3B = USFD_CATASTROPHIC


@njit(cache=True, inline="always")
def wear_rate(law_id, coefficient, work, area):
    """Wear mass per distance [kg/m] for frictional work per metre [N] and contact area [m^2]."""
    if work <= 0.0:
        return 0.0
    if law_id == LAW_ENERGY:
        return coefficient * work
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
def _ellipse_cdf(u):
    """Fraction of an ellipse's area left of u (u in half-widths from its centre)."""
    if u <= -1.0:
        return 0.0
    if u >= 1.0:
        return 1.0
    return 0.5 + (u * np.sqrt(1.0 - u * u) + np.arcsin(u)) / np.pi


@njit(cache=True)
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


# Every process runs this module's kernels as loaded from numba's cache, compiled once in a child process
# (railwear._compiled): code compiled in-process rounds differently and would make results depend on it.
from railwear._compiled import ensure_cached  # noqa: E402

ensure_cached()
