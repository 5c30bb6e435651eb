"""Material removal: wear mass per bin -> worn wheel profile.

Steps:

1. mass -> volume (steel density), spread uniformly over each bin's lateral width on a fine grid
   (0.05 mm): volume per unit lateral length v(y);
2. smoothing along the surface: the volume per unit arc length v_s = v cos(theta) is smoothed by a
   normalised Gaussian kernel of standard deviation ``smoothing_length`` in arc length
   (:data:`DEFAULT_SMOOTHING_LENGTH`, a length on the wheel, not a number of bins, so that finer bins
   converge to the same profile). Along the arc, not along y: on the steep flange a millimetre of y is
   three to ten of surface, and smoothing in y moved the flange face's wear down onto the flange root.
   The interpolations between the y and the arc-length grids change the total by ~1e-4 on the steep
   flange (reported as ``smoothing_area_change``), which is scaled back;
3. the new surface: the volume v_s ds lies in a shell of circumference 2 pi r, so the surface moves by
   the depth d = v_s / (2 pi r) along its normal, into the wheel (reported as ``depth_per_bin``). Each
   point of the fine grid is moved so and the moved curve is brought back onto the profile's nodes as
   z(y); where moved points would fold back (a concave corner worn deeper than its radius) the envelope
   is kept. The offset's curvature terms and the envelope make the removed mass differ from the wear
   (by up to 2 % on a deeply worn, steep flange face); d is rescaled until they agree to 1e-6, at most
   twelve times, in proportion and then by the secant (``mass_error``, tested < 0.1 %).

Why along the normal: on a flange face at 70-80 degrees a normal depth d is a lateral shift d sin(theta)
of the face; the earlier version raised z(y) by d / cos(theta) at fixed y, which is right only while d
tan(theta) is small against the width of the worn band, and on the narrow flange band of a new rail's
gauge corner it dug a slot into the flange (30 mm of radius lost at one y after 34 stages of the default
case). An earlier version still moved points along the normal without smoothing along the arc; its
spiky flange-root wear folded the moved curve.

The facing rail enters through where and how wide the wear is laid down: the strips of the contact
patch of this wheel with its rail (railwear.wear.strips).

References
----------
T. Jendel, "Prediction of wheel profile wear - comparisons with field measurements", Wear 253 (2002)
89-99 (wear depth over the circumference, smoothing, stepwise profile update).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.ndimage import gaussian_filter1d

from railwear.errors import ProfileError
from railwear.profiles.core import Profile
from railwear.wear.distribution import Bins
from railwear.wear.laws import STEEL_DENSITY

#: Spacing of the worn profile's lateral grid [m].
WORN_PROFILE_SPACING = 5e-5
#: Standard deviation of the Gaussian smoothing of the removed volume along the surface [m]. Wear models
#: smooth the computed wear distribution before each profile update (Jendel 2002; Enblom & Berg 2005)
#: because one pass over one rail profile and one gauge puts the wear where that rail touches, while in
#: service the rail shapes, gauge and rail inclination vary along the line and between lines. A model
#: parameter standing for that variability, not a measured one. 6 mm: on the default case (new 54E1
#: everywhere) the leading outer wheels' flange face wears in the band the gauge corner touches; at the
#: limit its groove index is 0.48 mm with 6 mm (measured worn wheels: 0.16-0.36 mm) and 1.40 mm with 3 mm
#: (that run still had up to 2.3 % of mass error on the flange face); the tread is smooth from 2 mm on.
DEFAULT_SMOOTHING_LENGTH = 6e-3
#: Relative agreement of the removed mass with the wear that ends the depth's rescaling [-].
MASS_TOLERANCE = 1e-6
#: Rescalings of the depth at most.
MAX_RESCALINGS = 12


@dataclass
class Removal:
    """The result of removing material from a profile."""

    profile: Profile
    area_per_bin: np.ndarray        # removed cross-section area per bin after smoothing [m^2]
    depth_per_bin: np.ndarray       # removal depth normal to the surface [m]
    removed_mass: float             # mass removed, from the geometric change of the profile [kg]
    wear_mass: float                # mass that was to be removed [kg]
    smoothing_area_change: float    # relative change of the total area by smoothing [-]

    @property
    def mass_error(self) -> float:
        """Relative difference between removed and computed wear mass [-]."""
        return (self.removed_mass - self.wear_mass) / self.wear_mass if self.wear_mass > 0 else 0.0


def removed_mass(old: Profile, new: Profile, wheel_radius: float, density: float = STEEL_DENSITY) -> float:
    """Mass [kg] between two wheel profiles: integral of 2 pi r (z_new - z_old) dy times the density."""
    lo = max(old.y_range[0], new.y_range[0])
    hi = min(old.y_range[1], new.y_range[1])
    y = np.linspace(lo, hi, int((hi - lo) / 1e-5) + 1)
    dz = new.height(y) - old.height(y)
    radius = wheel_radius - old.height(y)
    return float(np.trapezoid(2 * np.pi * radius * dz, y) * density)


def _offset(profile: Profile, y, z, sin_theta, cos_theta, depth) -> Profile:
    """The profile with each point of the fine grid (y, z) moved by ``depth`` [m] along its normal into the
    wheel, (-sin, cos) of the surface inclination, back on the profile's own nodes. Where the moved
    points would fold back (a concave corner deeper than its radius), the later ones are dropped: the
    worn surface is the envelope. Where nothing is removed the nodes are unchanged exactly."""
    moved_y = y - depth * sin_theta
    moved_z = z + depth * cos_theta
    keep = moved_y > np.maximum.accumulate(np.concatenate([[-np.inf], moved_y[:-1]]))
    nodes = profile.y
    rise = np.interp(nodes, moved_y[keep], moved_z[keep]) - np.interp(nodes, y, z)
    lo, hi = y[np.nonzero(depth > 0)[0][[0, -1]]] if np.any(depth > 0) else (0.0, -1.0)
    rise = np.where((nodes >= lo - 1e-3) & (nodes <= hi + 1e-3), rise, 0.0)
    return Profile(nodes, profile.z + rise, "wheel", profile.name,
                   profile.source + ("" if profile.source.endswith("; worn") else "; worn"))


def remove(profile: Profile, bins: Bins, wear_mass: np.ndarray, wheel_radius: float,
           smoothing_length: float = DEFAULT_SMOOTHING_LENGTH, density: float = STEEL_DENSITY) -> Removal:
    """Remove the wear mass per bin [kg] from a wheel profile (nominal radius ``wheel_radius`` [m]).

    Parameters
    ----------
    smoothing_length : float
        Standard deviation of the Gaussian smoothing of the removed volume [m]; 0 switches it off.
    """
    if profile.kind != "wheel":
        raise ProfileError(f"profile {profile.name!r} is a {profile.kind}: only wheels are worn here")
    mass = np.asarray(wear_mass, dtype=float)
    if mass.shape != (bins.count,) or np.any(mass < 0) or not np.all(np.isfinite(mass)):
        raise ProfileError(f"wear mass must be {bins.count} finite values >= 0 kg, one per bin")
    y, z, z_slope, _ = profile.resampled(WORN_PROFILE_SPACING)
    step = y[1] - y[0]
    # step 1: volume per unit lateral length on the fine grid, uniform within each bin
    index = np.floor((y - bins.y0) / bins.width).astype(int)
    inside = (index >= 0) & (index < bins.count)
    per_bin_nodes = np.bincount(index[inside], minlength=bins.count)
    volume = np.zeros_like(y)
    volume[inside] = (mass / density)[index[inside]] / np.maximum(per_bin_nodes[index[inside]], 1) / step
    total = np.sum(volume) * step
    # step 2: smoothing along the surface (normalised kernel on the arc length: redistributes volume)
    if not (np.isfinite(smoothing_length) and 0 <= smoothing_length <= 0.01):
        raise ProfileError(f"smoothing_length={smoothing_length!r} m is outside the allowed 0..10 mm")
    cos_theta = 1.0 / np.sqrt(1.0 + z_slope**2)
    sin_theta = z_slope * cos_theta
    # volume per unit arc length at each point of the fine grid, smoothed along the arc
    arc = np.concatenate([[0.0], np.cumsum(0.5 * (1.0 / cos_theta[1:] + 1.0 / cos_theta[:-1]) * step)])
    per_arc = volume * cos_theta
    if smoothing_length > 0:
        uniform = np.arange(0.0, arc[-1] + 0.5 * step, step)
        per_arc = np.interp(arc, uniform, gaussian_filter1d(np.interp(uniform, arc, per_arc), smoothing_length / step,
                                                            mode="constant"))
    arc_total = np.sum(per_arc / cos_theta) * step
    smoothing_change = (arc_total - total) / total if total > 0 else 0.0
    if total > 0:
        per_arc = per_arc * (total / arc_total)  # the interpolations' round-off, given back
    smoothed = per_arc / cos_theta  # volume per unit lateral length [m^2]
    # step 3: removal of the depth d = v_s / (2 pi r) along the surface normal (into the wheel)
    radius = wheel_radius - z
    depth = per_arc / (2 * np.pi * radius)
    worn_profile = _offset(profile, y, z, sin_theta, cos_theta, depth)
    removed = removed_mass(profile, worn_profile, wheel_radius, density)
    # the offset's curvature terms and the envelope make the removed mass a little non-linear in the
    # depth: scale the depth by c, first in proportion, then by the secant through the last two scales
    # (where the envelope folds a steep face, the proportional rescaling alone stalled at 0.8 %)
    target = total * density
    scale, previous = 1.0, None
    base = depth
    for _ in range(MAX_RESCALINGS):
        if not (removed > 0 and total > 0) or abs(removed / target - 1.0) < MASS_TOLERANCE:
            break
        slope = None if previous is None else (removed - previous[1]) / (scale - previous[0])
        new_scale = scale + (target - removed) / slope if slope and slope > 0 else scale * target / removed
        previous = (scale, removed)
        scale = new_scale
        worn_profile = _offset(profile, y, z, sin_theta, cos_theta, base * scale)
        removed = removed_mass(profile, worn_profile, wheel_radius, density)
    depth = base * scale
    area_bins = np.bincount(index[inside], weights=(smoothed * step / (2 * np.pi * radius))[inside],
                            minlength=bins.count)
    depth_bins = np.bincount(index[inside], weights=depth[inside], minlength=bins.count) / np.maximum(per_bin_nodes, 1)
    return Removal(worn_profile, area_bins, depth_bins, removed, float(mass.sum()), float(smoothing_change))
