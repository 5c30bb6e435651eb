"""Line topology: a sequence of straights, transitions and circular curves with cant and speed.

Sign convention
---------------
* ``s`` [m]: distance along the line from its start, in the direction of travel.
* ``Y`` [m]: lateral, positive towards the **right** rail (seen in the direction of travel).
* Curvature ``kappa`` [1/m] and radius [m] have the same sign: **positive for a curve to the right**
  (the centre of curvature lies on the +Y side), negative for a curve to the left.
* A `Section` stores its cant [m] as a magnitude (the superelevation of the *outer* rail). The outer
  rail of a right-hand curve is the left rail. `Line.cant` returns the **signed** cant: positive when
  the left rail is raised (right-hand curve), negative when the right rail is raised (left-hand curve).
  With this sign, cant and curvature have the same sign when the cant opposes the centrifugal
  acceleration, as designed track always does.
* `Line.cant_deficiency_acceleration` is the uncompensated lateral acceleration *felt* in the track
  plane, as a component along +Y. In a right-hand curve run faster than its balance speed it is
  negative: the passenger is pushed towards the outside of the curve, which is the -Y (left) side.

Transitions
-----------
A transition has no radius or cant of its own: its curvature and cant ramp linearly in ``s`` from the
values at the end of the preceding section to those at the start of the following one (a clothoid with
a linear cant ramp, the usual design of EN 13803-1). It therefore needs a straight or a curve on each
side.

Rails
-----
A section may name its own rail profiles (`Section.rail_right`, `Section.rail_left`, e.g. measured worn
rails); where it names none, the study's wheel-rail pair supplies them (new 54E1 inclined 1:40 by
default). In a curve they may be given as the **high** (outer) and **low** (inner) rail instead: the high
rail of a right-hand curve (radius > 0) is the left rail, that of a left-hand curve the right rail. A
transition has no direction of its own (it may join two curves of opposite hands), so it takes its rails
by side. The rails are a fixed state of the track: the wear loop wears the wheels against them and does
not wear the rails.
"""

from __future__ import annotations

import csv
import math
from collections.abc import Iterable, Iterator, Mapping, Sequence
from dataclasses import KW_ONLY, dataclass, field, fields, replace
from pathlib import Path
from typing import NamedTuple

import numpy as np

from railwear.errors import ConfigError, RailwearError
from railwear.profiles.core import Profile
from railwear.track._csv import finite_number, is_infinite, one_line, read_csv_rows, suggest

__all__ = ["CSV_COLUMNS", "GRAVITY", "KINDS", "MAX_CANT", "MAX_CANT_DEFICIENCY_ACCELERATION", "MIN_RADIUS",
           "RAIL_COLUMNS", "RAIL_DISTANCE", "Line", "RailRun", "Section", "Span", "balance_speed", "curve_line",
           "same_points", "straight_line"]

#: Standard acceleration of gravity [m/s^2] (3rd CGPM, 1901).
GRAVITY = 9.80665

#: Lateral distance between the rolling circles of the two rails [m] (e0 = 750 mm on each side,
#: ``shared/reference`` track conventions); the base of the cant angle and of EN 13803-1's cant formulas.
RAIL_DISTANCE = 1.5

#: Smallest curve radius accepted [m]: below it the line is a tram or yard track, outside the scope of
#: the main-line vehicle model (EN 13803-1 applies to main lines; 150 m is already a tight siding).
MIN_RADIUS = 100.0

#: Largest cant accepted [m]: 180 mm, the maximum applied cant for ballasted plain line of
#: EN 13803-1:2010 (limit as generally quoted from its cant table; not checked against the text).
MAX_CANT = 0.180

#: Default limit of `Line.check_speed` [m/s^2]: g * 0.150 m / 1.5 m = 0.98 m/s^2, i.e. about 150 mm of
#: cant deficiency, the plain-line maximum for conventional vehicles of EN 13803-1:2010 (commonly quoted
#: value; the standard's limits depend on speed range and vehicle type, not checked against the text).
MAX_CANT_DEFICIENCY_ACCELERATION = 1.0

#: Section kinds.
KINDS = ("straight", "transition", "curve")

#: Columns of a line CSV file, in the order written: engineering units at the edge, named in the header.
CSV_COLUMNS = ("kind", "length_m", "radius_m", "cant_mm", "speed_kmh", "name")

#: Optional columns of a line CSV file (and keys of a record) naming a section's own rail profiles: a built-in
#: name (``54E1``) or a profile file (relative paths resolve against the line file's folder); empty: the
#: study's rails. ``rail_high`` / ``rail_low`` (curves only) stand for the outer / inner rail.
RAIL_COLUMNS = ("rail_right", "rail_left", "rail_high", "rail_low")

#: Columns a CSV file or a record must have (``name`` is optional; ``radius_m`` and ``cant_mm`` may be
#: empty where the kind has none).
_REQUIRED_COLUMNS = ("kind", "length_m", "radius_m", "cant_mm", "speed_kmh")

_KMH = 1.0 / 3.6  # m/s per km/h
_MM = 1e-3        # m per mm


# ====================================================================== pure functions
def balance_speed(radius, cant, rail_distance: float = RAIL_DISTANCE):
    """Speed at which the cant exactly compensates the centrifugal acceleration [m/s].

    Parameters
    ----------
    radius : float or array_like
        Curve radius [m]; the sign (curve direction) is ignored.
    cant : float or array_like
        Cant, superelevation of the outer rail [m], >= 0.
    rail_distance : float
        Distance between the rolling circles of the two rails [m].

    Returns
    -------
    numpy.ndarray or float
        Balance speed [m/s]; 0 for a curve without cant.

    Raises
    ------
    ConfigError
        ``radius`` is zero, ``cant`` negative or ``rail_distance`` not positive.

    Notes
    -----
    v_b = sqrt(g D R / b): the speed at which v^2 / R = g D / b, i.e. the cant deficiency
    I = b v^2 / (g R) - D of EN 13803-1 vanishes (D cant, b = 1.5 m rail distance).

    References
    ----------
    EN 13803-1:2010, Railway applications - Track - Track alignment design parameters - Track gauges
    1435 mm and wider - Part 1: Plain line (definitions of equilibrium cant and cant deficiency).
    """
    radius = np.abs(np.asarray(radius, dtype=float))
    cant = np.asarray(cant, dtype=float)
    if np.any(radius == 0) or np.any(np.isnan(radius)):
        raise ConfigError(f"balance_speed: radius={radius!r} m must be a non-zero number")
    if np.any(cant < 0):
        raise ConfigError(f"balance_speed: cant={cant!r} m must be >= 0")
    if not rail_distance > 0:
        raise ConfigError(f"balance_speed: rail_distance={rail_distance!r} m must be > 0")
    value = np.sqrt(GRAVITY * cant * radius / rail_distance)
    return float(value) if value.ndim == 0 else value


# ====================================================================== sections
@dataclass(frozen=True)
class Section:
    """One piece of a line: a straight, a transition or a circular curve.

    Parameters
    ----------
    kind : {"straight", "transition", "curve"}
        What the section is.
    length : float
        Length along the track [m], > 0.
    radius : float, optional
        Curves only: signed radius [m], positive for a curve to the right (towards +Y), negative to the
        left; ``abs(radius) >= MIN_RADIUS``. A straight takes ``None`` or ``inf``; a transition takes
        ``None`` (its curvature ramps between its neighbours).
    cant : float
        Superelevation of the outer rail [m], ``0 <= cant <= MAX_CANT``. Curves only; a straight and a
        transition take 0 (the transition's cant ramps between its neighbours).
    speed : float
        Running speed in this section [m/s], > 0. Keyword-only.
    name : str, optional
        Label used in messages and files. Keyword-only.
    rail_right, rail_left : Profile, optional
        The section's own right and left rail profiles (kind ``"rail"``, right-hand convention of
        `railwear.profiles.core`, e.g. measured worn rails), placed as the study's pair places its rails
        (its inclination, the gauge point at half the track gauge); None: the study's rail on that side.
        Keyword-only. `with_rails` gives a curve its rails as high and low rail.

    Raises
    ------
    ConfigError
        Unknown kind, non-positive length or speed, a radius below ``MIN_RADIUS`` in magnitude, a cant
        outside ``[0, MAX_CANT]``, a radius or cant given to a kind that has none, or a rail that is not a
        rail `Profile`. The message names the section and the field.
    """

    kind: str
    length: float
    radius: float | None = None
    cant: float = 0.0
    _: KW_ONLY
    speed: float
    name: str | None = None
    rail_right: Profile | None = None
    rail_left: Profile | None = None

    def __post_init__(self):
        where = self.label
        if self.kind not in KINDS:
            raise ConfigError(f"{where}: kind={self.kind!r} is not allowed, use one of {', '.join(KINDS)}")
        length = finite_number(self.length, f"{where}: length")
        if length <= 0:
            raise ConfigError(f"{where}: length={length!r} m must be > 0")
        speed = finite_number(self.speed, f"{where}: speed")
        if speed <= 0:
            raise ConfigError(f"{where}: speed={speed!r} m/s must be > 0")
        cant = finite_number(0.0 if self.cant is None else self.cant, f"{where}: cant")
        if cant < 0:
            raise ConfigError(f"{where}: cant={cant!r} m must be >= 0 (it is the superelevation of the "
                              "outer rail; the curve direction is the sign of the radius)")
        if cant > MAX_CANT:
            raise ConfigError(f"{where}: cant={cant!r} m exceeds the maximum {MAX_CANT} m (EN 13803-1)")
        radius = self._checked_radius(where)
        if self.kind != "curve" and cant != 0:
            raise ConfigError(f"{where}: cant={cant!r} m is not allowed for a {self.kind}, "
                              + ("a transition ramps the cant of its neighbours" if self.kind == "transition"
                                 else "a straight has no cant (0)"))
        object.__setattr__(self, "length", length)
        object.__setattr__(self, "speed", speed)
        object.__setattr__(self, "cant", cant)
        object.__setattr__(self, "radius", radius)
        for key in ("rail_right", "rail_left"):
            _check_rail(getattr(self, key), f"{where}: {key}")

    def with_rails(self, rail_right: Profile | None = None, rail_left: Profile | None = None, *,
                   rail_high: Profile | None = None, rail_low: Profile | None = None) -> "Section":
        """This section on its own rails, given by side or, in a curve, as high (outer) and low (inner) rail.

        Parameters
        ----------
        rail_right, rail_left : Profile, optional
            The right and left rail; None: the study's rail on that side.
        rail_high, rail_low : Profile, optional
            Curves only, instead of ``rail_right`` / ``rail_left``: a right-hand curve (radius > 0) gets
            ``rail_left = rail_high`` and ``rail_right = rail_low``, a left-hand curve the other way round
            (the outer rail of a right-hand curve is the left rail).

        Both sides are set: a side left None takes the study's rail, whatever the section had.

        Raises
        ------
        ConfigError
            Rails given both by side and as high/low, high/low rails on a straight or a transition, or a
            value that is not a rail `Profile`; the message names the section and the key.
        """
        where = self.label
        by_side = {"rail_right": rail_right, "rail_left": rail_left}
        by_height = {"rail_high": rail_high, "rail_low": rail_low}
        given_side = [k for k, v in by_side.items() if v is not None]
        given_height = [k for k, v in by_height.items() if v is not None]
        if given_side and given_height:
            raise ConfigError(f"{where}: {', '.join(given_side)} and {', '.join(given_height)} are both given; name "
                              "the rails either by side (rail_right, rail_left) or, in a curve, as high and low "
                              "rail (rail_high, rail_low)")
        if given_height and self.kind != "curve":
            why = ("a transition has no direction of its own" if self.kind == "transition"
                   else "a straight has no outer rail")
            raise ConfigError(f"{where}: {given_height[0]} is not allowed for a {self.kind} ({why}); only a curve "
                              "has a high (outer) and a low (inner) rail, use rail_right and rail_left")
        for key, value in {**by_side, **by_height}.items():
            _check_rail(value, f"{where}: {key}")
        if given_height:
            right_hand = self.radius > 0  # the high (outer) rail of a right-hand curve is the left rail
            rail_right, rail_left = (rail_low, rail_high) if right_hand else (rail_high, rail_low)
        return replace(self, rail_right=rail_right, rail_left=rail_left)

    def __repr__(self) -> str:
        # rails only where the section has its own: a section on the study's rails prints as it always did
        shown = [f for f in fields(self) if f.repr and not (f.name.startswith("rail_") and getattr(self, f.name) is None)]
        return f"Section({', '.join(f'{f.name}={getattr(self, f.name)!r}' for f in shown)})"

    def _checked_radius(self, where: str) -> float | None:
        radius = self.radius
        if self.kind == "curve":
            if radius is None:
                raise ConfigError(f"{where}: radius is missing, a curve needs a signed radius [m]")
            radius = finite_number(radius, f"{where}: radius")
            if abs(radius) < MIN_RADIUS:
                raise ConfigError(f"{where}: radius={radius!r} m is not allowed, |radius| must be >= "
                                  f"{MIN_RADIUS:g} m (sign: + right-hand, - left-hand curve)")
            return radius
        if radius is None or (self.kind == "straight" and is_infinite(radius)):
            return None
        raise ConfigError(f"{where}: radius={radius!r} is not allowed for a {self.kind}, "
                          + ("a transition ramps the curvature of its neighbours (leave it empty)"
                             if self.kind == "transition" else "use None or inf for a straight"))

    @property
    def label(self) -> str:
        """How messages name the section, e.g. ``curve 'C1'``."""
        return f"{self.kind} {self.name!r}" if self.name else f"{self.kind} section"

    @property
    def curvature(self) -> float | None:
        """Signed curvature [1/m] (0 for a straight); ``None`` for a transition, which has none of its own."""
        if self.kind == "transition":
            return None
        return 0.0 if self.radius is None else 1.0 / self.radius

    @property
    def signed_cant(self) -> float | None:
        """Signed cant [m], positive raising the left rail; ``None`` for a transition."""
        if self.kind == "transition":
            return None
        return 0.0 if self.radius is None else math.copysign(self.cant, self.radius)

    @property
    def rails(self) -> tuple[Profile | None, Profile | None]:
        """The section's own (right, left) rail profiles; None on a side where it takes the study's rail."""
        return self.rail_right, self.rail_left

    @property
    def has_own_rails(self) -> bool:
        """Whether the section names a rail profile of its own on either side."""
        return self.rail_right is not None or self.rail_left is not None

    @property
    def high_and_low_rails(self) -> tuple[Profile | None, Profile | None]:
        """Curves: the section's own (high, low) rail, i.e. (outer, inner); ConfigError for other kinds."""
        if self.kind != "curve":
            raise ConfigError(f"{self.label}: a {self.kind} has no high and low rail, only a right and a left one")
        return (self.rail_left, self.rail_right) if self.radius > 0 else (self.rail_right, self.rail_left)


def _check_rail(value, what: str) -> None:
    """Refuse a section rail that is neither None nor a rail `Profile`; the message starts with ``what``."""
    if value is None:
        return
    if not isinstance(value, Profile):
        raise ConfigError(f"{what}={value!r} is a {type(value).__name__}, a rail Profile or None is needed")
    if value.kind != "rail":
        raise ConfigError(f"{what}: profile {value.name!r} is a {value.kind}, a rail is needed")


class Span(NamedTuple):
    """A section with its place in the line: index, start and end distance [m]."""

    index: int
    start: float
    end: float
    section: Section


class RailRun(NamedTuple):
    """Consecutive sections on the same rails: start and end distance [m], the (right, left) rail profiles
    (the study's where the sections name none) and the indices of the sections."""

    start: float
    end: float
    rail_right: Profile
    rail_left: Profile
    sections: tuple


def same_points(a: Profile, b: Profile) -> bool:
    """Whether two profiles have the same kind and the same points (bit for bit)."""
    return a is b or (a.kind == b.kind and a.y.shape == b.y.shape and bool(np.array_equal(a.y, b.y))
                      and bool(np.array_equal(a.z, b.z)))


# ====================================================================== line
def _section_names(sections: Sequence[Section]) -> list[str]:
    return [f"section {i} ({sec.label})" for i, sec in enumerate(sections)]


def _check_topology(sections: Sequence[Section], labels: Sequence[str], where: str) -> None:
    """Refuse an empty line and transitions without a straight or curve on each side."""
    if not sections:
        raise ConfigError(f"{where}: sections is empty, a line needs at least one section")
    for i, sec in enumerate(sections):
        if not isinstance(sec, Section):
            raise ConfigError(f"{where}: {labels[i]} is a {type(sec).__name__}, a Section is needed")
        if sec.kind != "transition":
            continue
        if i == 0 or i == len(sections) - 1:
            end = "start" if i == 0 else "end"
            raise ConfigError(f"{where}: {labels[i]}: kind='transition' at the {end} of the line is not "
                              "allowed, a transition needs a straight or curve on each side")
        for j in (i - 1, i + 1):
            if sections[j].kind == "transition":
                raise ConfigError(f"{where}: {labels[i]}: kind='transition' next to {labels[j]} is not "
                                  "allowed, a transition needs a straight or curve on each side")


def _ramp_ends(sections: Sequence[Section], attribute: str) -> tuple[np.ndarray, np.ndarray]:
    """Value of ``attribute`` (curvature or signed_cant) at the start and end of every section."""
    own = [getattr(sec, attribute) for sec in sections]
    start = np.array([own[i - 1] if v is None else v for i, v in enumerate(own)], dtype=float)
    end = np.array([own[i + 1] if v is None else v for i, v in enumerate(own)], dtype=float)
    return start, end


@dataclass(frozen=True, eq=False)
class Line:
    """A railway line: a sequence of sections run at given speeds.

    Parameters
    ----------
    name : str
        Short name of the line.
    source : str
        Provenance: file, design document, or the helper that built it.
    sections : sequence of Section
        The sections in the direction of travel; stored as a tuple.

    Raises
    ------
    ConfigError
        No sections, or a transition at the start or end of the line or next to another transition.

    Notes
    -----
    All methods taking ``s`` are vectorised: ``s`` [m] is a float or an array of distances from the line
    start, ``0 <= s <= length``. At a joint the value of the following section is returned (values
    are continuous across joints that a transition smooths; a straight-to-curve joint jumps).
    """

    name: str
    source: str
    sections: Sequence[Section]
    _starts: np.ndarray = field(init=False, repr=False)
    _lengths: np.ndarray = field(init=False, repr=False)
    _kappa: tuple = field(init=False, repr=False)
    _cant: tuple = field(init=False, repr=False)
    _speeds: np.ndarray = field(init=False, repr=False)

    def __post_init__(self):
        sections = tuple(self.sections)
        _check_topology(sections, _section_names(sections), f"line {self.name!r}")
        lengths = np.array([sec.length for sec in sections])
        starts = np.concatenate([[0.0], np.cumsum(lengths)])
        object.__setattr__(self, "sections", sections)
        object.__setattr__(self, "_lengths", lengths)
        object.__setattr__(self, "_starts", starts)
        object.__setattr__(self, "_kappa", _ramp_ends(sections, "curvature"))
        object.__setattr__(self, "_cant", _ramp_ends(sections, "signed_cant"))
        object.__setattr__(self, "_speeds", np.array([sec.speed for sec in sections]))
        for array in (lengths, starts, self._speeds, *self._kappa, *self._cant):
            array.setflags(write=False)

    # ------------------------------------------------------------------ topology
    @property
    def length(self) -> float:
        """Total length of the line [m]."""
        return float(self._starts[-1])

    def spans(self) -> Iterator[Span]:
        """The sections with their index and start and end distances [m], in order."""
        for i, sec in enumerate(self.sections):
            yield Span(i, float(self._starts[i]), float(self._starts[i + 1]), sec)

    def __iter__(self) -> Iterator[Span]:
        return self.spans()

    # ------------------------------------------------------------------ rails
    @property
    def has_own_rails(self) -> bool:
        """Whether any section names rail profiles of its own (`Section.rail_right`, `Section.rail_left`)."""
        return any(sec.has_own_rails for sec in self.sections)

    def rail_runs(self, rail_right: Profile, rail_left: Profile) -> list[RailRun]:
        """The line cut where its rails change: consecutive sections on the same rails, in order.

        Parameters
        ----------
        rail_right, rail_left : Profile
            The study's rails, for the sections (and sides) that name none.

        Returns
        -------
        list of RailRun
            Covering the line from 0 to `length` [m]; neighbouring sections whose rails have the same
            points (`same_points`) share a run, so a section that names the study's own rail profile does
            not start one.
        """
        runs: list[RailRun] = []
        for span in self.spans():
            right = span.section.rail_right or rail_right
            left = span.section.rail_left or rail_left
            if runs and same_points(runs[-1].rail_right, right) and same_points(runs[-1].rail_left, left):
                last = runs[-1]
                runs[-1] = last._replace(end=span.end, sections=last.sections + (span.index,))
            else:
                runs.append(RailRun(span.start, span.end, right, left, (span.index,)))
        return runs

    def section_index(self, s) -> np.ndarray:
        """Index of the section containing ``s`` [m] (the following section at a joint, the last at the end).

        Raises
        ------
        ConfigError
            ``s`` is NaN or outside ``[0, length]``.
        """
        s = np.asarray(s, dtype=float)
        bad = ~((s >= 0) & (s <= self.length))
        if np.any(bad):
            first = float(s[bad].flat[0])
            raise ConfigError(f"line {self.name!r}: distance s={first!r} m is outside the line, "
                              f"0 <= s <= {self.length:g} m")
        index = np.searchsorted(self._starts, s, side="right") - 1
        return np.minimum(index, len(self.sections) - 1)

    def _ramp(self, s, ends: tuple[np.ndarray, np.ndarray]) -> np.ndarray:
        """Piecewise-linear interpolation within each section between its start and end values."""
        s = np.asarray(s, dtype=float)
        i = self.section_index(s)
        fraction = (s - self._starts[i]) / self._lengths[i]
        start, end = ends
        return start[i] + fraction * (end[i] - start[i])

    # ------------------------------------------------------------------ geometry and speed
    def curvature(self, s) -> np.ndarray:
        """Signed track curvature [1/m] at ``s`` [m]: positive in right-hand curves, linear in transitions."""
        return self._ramp(s, self._kappa)

    def cant(self, s) -> np.ndarray:
        """Signed cant [m] at ``s`` [m]: positive raising the left rail (the outer rail of a right-hand curve).

        Linear in transitions, constant in curves, 0 on straights.
        """
        return self._ramp(s, self._cant)

    def cant_angle(self, s, rail_distance: float = RAIL_DISTANCE) -> np.ndarray:
        """Roll angle of the track plane [rad] at ``s`` [m], signed as `cant` (positive: left rail raised).

        Parameters
        ----------
        s : float or array_like
            Distance from the line start [m].
        rail_distance : float
            Distance between the rolling circles of the two rails [m].

        Notes
        -----
        phi = arcsin(D / b): the cant D is the height difference of the two rails measured over the
        rail distance b. For D <= 0.18 m and b = 1.5 m, arcsin(D / b) differs from D / b by at most 0.24 %.
        """
        if not rail_distance > 0:
            raise ConfigError(f"line {self.name!r}: rail_distance={rail_distance!r} m must be > 0")
        return np.arcsin(self.cant(s) / rail_distance)

    def speed(self, s) -> np.ndarray:
        """Running speed [m/s] at ``s`` [m] (constant within each section)."""
        return self._speeds[self.section_index(s)]

    def cant_deficiency_acceleration(self, s, rail_distance: float = RAIL_DISTANCE) -> np.ndarray:
        """Uncompensated lateral acceleration felt in the track plane, along +Y [m/s^2], at ``s`` [m].

        Parameters
        ----------
        s : float or array_like
            Distance from the line start [m].
        rail_distance : float
            Distance between the rolling circles of the two rails [m].

        Returns
        -------
        numpy.ndarray
            a_y = -(v^2 kappa - g D / b) [m/s^2]. Negative in a right-hand curve above its balance speed
            (felt towards the outside, the left, -Y), positive in a right-hand curve below it; mirrored for
            left-hand curves. Its magnitude times b / g is the cant deficiency (or excess) [m].

        Notes
        -----
        The centripetal acceleration v^2 kappa points towards the centre of curvature (+Y for kappa > 0);
        the body feels the opposite inertial acceleration. Gravity's component in the canted track plane,
        g sin(phi) = g D / b, points down the slope, towards the low (inner) rail. EN 13803-1 defines the
        cant deficiency I = b v^2 / (g R) - D with this linearisation (cos(phi) ~ 1, <= 0.7 % here).

        References
        ----------
        EN 13803-1:2010, Railway applications - Track - Track alignment design parameters - Plain line
        (cant deficiency).
        """
        s = np.asarray(s, dtype=float)
        if not rail_distance > 0:
            raise ConfigError(f"line {self.name!r}: rail_distance={rail_distance!r} m must be > 0")
        v = self.speed(s)
        return GRAVITY * self.cant(s) / rail_distance - v**2 * self.curvature(s)

    def balance_speed(self, section, rail_distance: float = RAIL_DISTANCE) -> float:
        """Balance speed [m/s] of a curve of this line, given by index or as the `Section` itself.

        Raises
        ------
        ConfigError
            The section is not a curve of this line.
        """
        sec = self._section(section)
        if sec.kind != "curve":
            raise ConfigError(f"line {self.name!r}: {sec.label} is a {sec.kind}; only a curve has a "
                              "balance speed")
        return balance_speed(sec.radius, sec.cant, rail_distance)

    def _section(self, section) -> Section:
        if isinstance(section, Section):
            if not any(section is sec for sec in self.sections):
                raise ConfigError(f"line {self.name!r}: {section.label} is not a section of this line")
            return section
        n = len(self.sections)
        if isinstance(section, (int, np.integer)) and -n <= section < n:
            return self.sections[int(section)]
        raise ConfigError(f"line {self.name!r}: section={section!r} is not allowed, give a Section of "
                          f"this line or an index in 0..{n - 1}")

    def check_speed(self, max_cant_deficiency_acceleration: float = MAX_CANT_DEFICIENCY_ACCELERATION,
                    rail_distance: float = RAIL_DISTANCE) -> float:
        """Refuse a speed profile whose cant deficiency exceeds a limit; return the largest one [m/s^2].

        Parameters
        ----------
        max_cant_deficiency_acceleration : float
            Limit of the outward uncompensated lateral acceleration [m/s^2]; the default 1.0 m/s^2
            corresponds to about 150 mm of cant deficiency (g * 0.150 / 1.5 = 0.98 m/s^2).
        rail_distance : float
            Distance between the rolling circles [m].

        Returns
        -------
        float
            The largest outward uncompensated acceleration over the line [m/s^2] (<= 0 if every
            curve is run at or below its balance speed).

        Raises
        ------
        ConfigError
            A curve or transition whose outward acceleration exceeds the limit, naming the section, its
            radius, its speed and the balance speed.

        Notes
        -----
        Within a section the speed is constant while curvature and cant are linear in s, so the
        acceleration is linear and its extremes lie at the section ends: both ends are checked.

        References
        ----------
        EN 13803-1:2010, Railway applications - Track - Track alignment design parameters - Plain line
        (limits of cant deficiency; 150 mm is the commonly quoted maximum for conventional vehicles).
        """
        limit = finite_number(max_cant_deficiency_acceleration,
                               f"line {self.name!r}: max_cant_deficiency_acceleration")
        if limit <= 0:
            raise ConfigError(f"line {self.name!r}: max_cant_deficiency_acceleration={limit!r} m/s^2 "
                              "must be > 0")
        worst = -math.inf
        # curves first, so that an overspeed is reported on the curve rather than on its entry transition
        spans = sorted((sp for sp in self.spans() if sp.section.kind != "straight"),
                       key=lambda sp: sp.section.kind != "curve")
        for span in spans:
            ends = np.array([span.start, np.nextafter(span.end, span.start)])
            outward = self._outward_acceleration(ends, rail_distance)
            worst = max(worst, float(outward.max()))
            if outward.max() > limit:
                raise ConfigError(self._overspeed_message(span, float(outward.max()), limit, rail_distance))
        return 0.0 if worst == -math.inf else worst

    def _outward_acceleration(self, s, rail_distance: float) -> np.ndarray:
        """Uncompensated acceleration towards the outside of the curve [m/s^2] (0 where kappa = 0)."""
        return 0.0 - np.sign(self.curvature(s)) * self.cant_deficiency_acceleration(s, rail_distance)

    def _overspeed_message(self, span: Span, value: float, limit: float, rail_distance: float) -> str:
        sec = span.section
        if sec.kind == "curve":
            radius = sec.radius
            balance = f", balance speed {balance_speed(sec.radius, sec.cant, rail_distance) * 3.6:.4g} km/h"
        else:  # transition: name the sharpest neighbouring curvature
            kappa = self._kappa[0][span.index], self._kappa[1][span.index]
            radius = 1.0 / max(kappa, key=abs)
            balance = ""
        return (f"line {self.name!r}: section {span.index} ({sec.label}) radius={radius:.6g} m, "
                f"cant={sec.cant * 1e3:.4g} mm at speed={sec.speed:.6g} m/s ({sec.speed * 3.6:.4g} km/h){balance}: "
                f"cant deficiency acceleration {value:.3g} m/s^2 (~{value * rail_distance / GRAVITY * 1e3:.0f} mm) "
                f"exceeds the limit {limit:.3g} m/s^2 (EN 13803-1); lower the speed or raise the cant")

    # ------------------------------------------------------------------ records and files
    @classmethod
    def from_records(cls, records: Iterable[Mapping], name: str = "line", source: str = "records",
                     folder=None) -> "Line":
        """A line from mappings with the keys of `CSV_COLUMNS` (engineering units, as in a config file).

        Parameters
        ----------
        records : iterable of mapping
            One mapping per section with keys ``kind``, ``length_m`` [m], ``radius_m`` [m] (signed,
            curves only; ``None`` or empty otherwise), ``cant_mm`` [mm] (curves only), ``speed_kmh``
            [km/h] and optionally ``name`` and the rails of `RAIL_COLUMNS`: a built-in profile name, a
            profile file or a rail `Profile`; ``None`` or empty: the study's rail.
        name, source : str
            Name and provenance of the line.
        folder : path-like, optional
            Folder that relative rail profile paths resolve against (default: the working directory); a
            case file passes its own.

        Raises
        ------
        ConfigError
            Unknown keys (with a suggestion), missing keys (all listed), a rail profile that cannot be
            read, or an invalid section; the message names the record index.
        """
        records = list(records)
        labels = [f"record {i}" for i in range(len(records))]
        return _line_from_rows(records, labels, name=name, source=source, where=f"line {name!r}",
                               rails=_RailLoader(folder))

    @classmethod
    def from_csv(cls, path, name: str | None = None) -> "Line":
        """Read a line from a CSV file with the header ``kind,length_m,radius_m,cant_mm,speed_kmh,name``.

        Parameters
        ----------
        path : path-like
            The file. Lines starting with ``#`` are comments; ``# name: ...`` and ``# source: ...``
            comments set the line's name and provenance. ``radius_m`` is signed (+ right-hand curve) and
            empty for straights and transitions; ``cant_mm`` is the outer-rail superelevation [mm].
            Optional columns `RAIL_COLUMNS` (``rail_right``, ``rail_left``, or in curves ``rail_high``,
            ``rail_low``) name a section's own rail profiles: a built-in name or a profile file, relative
            to the line file's folder; empty: the study's rails.
        name : str, optional
            Overrides the name found in the file (default: the ``# name:`` comment or the file stem).

        Raises
        ------
        ConfigError
            Missing file, bad header, wrong number of fields, non-numeric values, a rail profile that
            cannot be read, or invalid sections; the message names the file and the line number.
        """
        path = Path(path)
        rows, lines, meta = read_csv_rows(path, _REQUIRED_COLUMNS, optional=("name", *RAIL_COLUMNS))
        labels = [f"line {n}" for n in lines]
        line_name = name or meta.get("name") or path.stem
        source = meta.get("source") or str(path)
        return _line_from_rows(rows, labels, name=line_name, source=source, where=str(path),
                               rails=_RailLoader(path.parent))

    def straight_position(self, latest: float, half_length: float, earliest: float) -> float | None:
        """The largest distance s [m], ``earliest <= s <= latest``, at which the stretch from s - half_length to
        s + half_length [m] lies on straight track (straight sections only: no curvature, no cant); None if
        there is none. Before the line's start the track counts as its first section."""
        best = None
        runs = []  # consecutive straight sections merged: [start, end] [m]
        for span in self.spans():
            if span.section.kind != "straight":
                continue
            if runs and runs[-1][1] == span.start:
                runs[-1][1] = span.end
            else:
                runs.append([-np.inf if span.index == 0 else span.start, span.end])
        for start, end in runs:
            s = min(latest, end - half_length)
            if s - half_length >= start and s >= earliest and (best is None or s > best):
                best = float(s)
        return best

    def condensed(self, max_section_length: float) -> tuple["Line", np.ndarray]:
        """A shorter line that stands for this one, and the weight of each of its sections [-].

        Every straight and circular curve longer than ``max_section_length`` [m] is cut to that length;
        transitions are kept whole (their ramps set the curve-entry transients). The weight of a section
        is its original length over its simulated length, so that wear summed section by section with
        these weights estimates the wear of the whole line: the wear rate in the body of a straight or a
        curve is stationary once the entry transient has decayed (some tens of metres for a 19 m
        vehicle), and what a shorter stretch loses is only the averaging over irregularity wavelengths.
        Used by the optimisation, where every mileage evaluation runs the line ~15 times. Each cut section
        keeps its rails.

        Raises
        ------
        ConfigError
            ``max_section_length`` is not a finite number of at least 100 m (shorter stretches would be
            dominated by the entry transient).
        """
        limit = finite_number(max_section_length, "max_section_length")
        if limit < 100.0:
            raise ConfigError(f"max_section_length={limit!r} m must be >= 100 m: a shorter stretch of a "
                              "curve or straight is dominated by its entry transient")
        sections = [sec if sec.kind == "transition" or sec.length <= limit else replace(sec, length=limit)
                    for sec in self.sections]
        weights = self._lengths / np.array([sec.length for sec in sections])
        line = Line(f"{self.name} (sections cut to {limit:g} m)",
                    f"{self.source}; straights and curves cut to {limit:g} m, weighted by length",
                    sections)
        return line, weights

    def to_records(self) -> list[dict]:
        """The sections as mappings with the keys of `CSV_COLUMNS` and ``rail_right``, ``rail_left`` (the
        inverse of `from_records`): a rail read by `from_records` or `from_csv` as the reference it was
        read from (the absolute file path or the built-in name), any other rail `Profile` as itself, None
        where the section takes the study's rail."""
        return [{"kind": sec.kind, "length_m": sec.length, "radius_m": sec.radius,
                 "cant_mm": sec.cant / _MM, "speed_kmh": sec.speed / _KMH, "name": sec.name or "",
                 "rail_right": _rail_reference(sec.rail_right), "rail_left": _rail_reference(sec.rail_left)}
                for sec in self.sections]

    def rail_files(self) -> list[Path]:
        """The profile files the sections' own rails were read from (by `from_csv` or `from_records`),
        each once, in order of first use."""
        files: dict[str, Path] = {}
        for sec in self.sections:
            for rail in sec.rails:
                reference = _rail_reference(rail)
                if isinstance(reference, str) and Path(reference).is_file():
                    files.setdefault(reference, Path(reference))
        return list(files.values())

    def to_csv(self, path) -> Path:
        """Write the line to a CSV file readable by `from_csv`; returns the path.

        The columns ``rail_right`` and ``rail_left`` are written only for a line with rails of its own,
        each as the reference it was read from (absolute file path or built-in name).

        Raises
        ------
        ConfigError
            A section's own rail was not read from a file or a built-in name (a `Profile` made in Python):
            write it with `railwear.profiles.write_profile` and name the file.
        """
        path = Path(path)
        records = self.to_records()
        rails = self.has_own_rails
        for rec, sec in zip(records, self.sections):
            for side in ("rail_right", "rail_left"):
                if rec[side] is not None and not isinstance(rec[side], str):
                    raise ConfigError(f"{path}: {sec.label}: {side} {rec[side].name!r} was not read from a file "
                                      "or a built-in name; write it with railwear.profiles.write_profile and name "
                                      "the file in the section")
        with path.open("w", newline="", encoding="utf-8") as handle:
            handle.write(f"# name: {one_line(self.name)}\n# source: {one_line(self.source)}\n")
            handle.write("# radius_m signed: + curve to the right, - to the left, empty for straights and "
                         "transitions; cant_mm: superelevation of the outer rail\n")
            if rails:
                handle.write("# rail_right, rail_left: the section's own rail profiles (empty: the study's)\n")
            writer = csv.writer(handle, lineterminator="\n")
            writer.writerow(CSV_COLUMNS + (("rail_right", "rail_left") if rails else ()))
            for rec in records:
                writer.writerow([rec["kind"], _fmt(rec["length_m"]), _fmt(rec["radius_m"]),
                                 _fmt(rec["cant_mm"]), _fmt(rec["speed_kmh"]), rec["name"]]
                                + ([rec["rail_right"] or "", rec["rail_left"] or ""] if rails else []))
        return path

    def __repr__(self) -> str:
        return (f"Line({self.name!r}, {len(self.sections)} sections, {self.length:g} m, "
                f"source={self.source!r})")


# ====================================================================== helpers for records and files
def _fmt(value) -> str:
    return "" if value is None else repr(float(value))


def _check_keys(record: Mapping, required: Sequence[str], optional: Sequence[str], where: str) -> None:
    """Refuse unknown keys (with a 'did you mean') and list all missing keys at once."""
    allowed = (*required, *optional)
    for key in record:
        if key not in allowed:
            raise ConfigError(f"{where}: unknown key {key!r}{suggest(key, allowed)}; allowed keys: "
                              f"{', '.join(allowed)}")
    missing = [key for key in required if key not in record]
    if missing:
        raise ConfigError(f"{where}: missing keys {', '.join(missing)}")


def _optional_number(value, what: str, scale: float) -> float | None:
    if value is None or (isinstance(value, str) and not value.strip()):
        return None
    return finite_number(value, what) * scale if not is_infinite(value) else math.inf


#: Key of `Profile.metadata` under which a rail read for a line keeps the reference it was read from.
RAIL_REFERENCE_KEY = "line rail reference"


def _rail_reference(rail: Profile | None):
    """What names ``rail`` in a line file: the reference it was read from, else the profile itself."""
    if rail is None:
        return None
    return rail.metadata.get(RAIL_REFERENCE_KEY, rail)


class _RailLoader:
    """Rail profiles named in a line (built-in names or files relative to ``folder``), each read once."""

    def __init__(self, folder=None):
        self.folder = None if folder is None else Path(folder)
        self._read: dict[str, Profile] = {}

    def __call__(self, value, where: str) -> Profile | None:
        if value is None or isinstance(value, Profile):
            return value
        if not isinstance(value, str):
            raise ConfigError(f"{where}={value!r} is a {type(value).__name__}; give a built-in rail profile "
                              "name (e.g. 54E1), a profile file or leave it empty for the study's rail")
        text = value.strip()
        if not text:
            return None
        candidate = self.folder / text if self.folder is not None else Path(text)
        reference = str(candidate.resolve()) if candidate.is_file() else text
        if not candidate.is_file() and (Path(text).suffix or any(ch in text for ch in "/\\")):
            base = "the line file's folder" if self.folder is not None else "the working directory"
            raise ConfigError(f"{where}={value!r}: no such file {candidate} (a relative path resolves against "
                              f"{base})")
        if reference not in self._read:
            from railwear.profiles import load_profile

            try:
                rail = load_profile(reference, kind="rail")
            except RailwearError as exc:
                raise ConfigError(f"{where}={value!r}: {exc}") from None
            self._read[reference] = Profile(rail.y, rail.z, rail.kind, rail.name, rail.source,
                                            {**rail.metadata, RAIL_REFERENCE_KEY: reference})
        return self._read[reference]


def _section_from_row(row: Mapping, where: str, rails: _RailLoader) -> Section:
    """A `Section` from one record or CSV row in engineering units; errors name ``where``."""
    _check_keys(row, _REQUIRED_COLUMNS, ("name", *RAIL_COLUMNS), where)
    kind = str(row["kind"]).strip().lower()
    length = finite_number(row["length_m"], f"{where}: length_m")
    radius = _optional_number(row["radius_m"], f"{where}: radius_m", 1.0)
    cant = _optional_number(row["cant_mm"], f"{where}: cant_mm", _MM) or 0.0
    speed = finite_number(row["speed_kmh"], f"{where}: speed_kmh") * _KMH
    name = str(row.get("name") or "").strip() or None
    profiles = {key: rails(row.get(key), f"{where}: {key}") for key in RAIL_COLUMNS}
    try:
        return Section(kind, length, radius, cant, speed=speed, name=name).with_rails(**profiles)
    except ConfigError as exc:
        raise ConfigError(f"{where}: {exc}") from None


def _line_from_rows(rows: Sequence[Mapping], labels: Sequence[str], *, name: str, source: str,
                    where: str, rails: _RailLoader) -> Line:
    """Build sections (errors name their row) and the line (topology errors name the row too)."""
    sections = []
    for row, label in zip(rows, labels):
        if not isinstance(row, Mapping):
            raise ConfigError(f"{where}: {label} is a {type(row).__name__}, a mapping of "
                              f"{', '.join(CSV_COLUMNS)} is needed")
        sections.append(_section_from_row(row, f"{where}: {label}", rails))
    _check_topology(sections, [f"{label} ({sec.label})" for label, sec in zip(labels, sections)], where)
    return Line(name, source, sections)


# ====================================================================== ready-made lines
def straight_line(length: float, speed: float, name: str = "straight") -> Line:
    """A line made of one straight.

    Parameters
    ----------
    length : float
        Length [m], > 0.
    speed : float
        Speed [m/s], > 0.
    name : str
        Name of the line and of its section.
    """
    return Line(name, "railwear.track.line.straight_line",
                [Section("straight", length, speed=speed, name=name)])


def curve_line(radius: float, cant: float, speed: float, curve_length: float = 300.0,
               transition_length: float = 100.0, lead_in: float = 100.0, lead_out: float | None = None,
               name: str | None = None) -> Line:
    """Straight, transition, circular curve, transition, straight: the usual single-curve test line.

    Parameters
    ----------
    radius : float
        Signed curve radius [m], + curve to the right, - to the left; ``abs(radius) >= MIN_RADIUS``.
    cant : float
        Superelevation of the outer rail in the curve [m], ``0 <= cant <= MAX_CANT``.
    speed : float
        Speed over the whole line [m/s].
    curve_length : float
        Length of the circular curve [m].
    transition_length : float
        Length of each transition [m]; 0 joins straight and curve directly (curvature and cant jump).
    lead_in : float
        Length of the straight before the first transition [m]; 0 omits it (only without transitions).
    lead_out : float, optional
        Length of the straight after the curve [m]; defaults to ``lead_in``.
    name : str, optional
        Name of the line; default ``"R<radius> D<cant mm>"``.

    Raises
    ------
    ConfigError
        Invalid section values, a negative length, or transitions without a straight on the outside.
    """
    lead_out = lead_in if lead_out is None else lead_out
    for what, value in (("transition_length", transition_length), ("lead_in", lead_in), ("lead_out", lead_out)):
        if not finite_number(value, f"curve_line: {what}") >= 0:
            raise ConfigError(f"curve_line: {what}={value!r} m must be >= 0")
    parts = [("straight", lead_in, None, 0.0, "lead-in"), ("transition", transition_length, None, 0.0, "entry"),
             ("curve", curve_length, radius, cant, "curve"), ("transition", transition_length, None, 0.0, "exit"),
             ("straight", lead_out, None, 0.0, "lead-out")]
    sections = [Section(kind, length, r, d, speed=speed, name=label)
                for kind, length, r, d, label in parts if not (kind != "curve" and length == 0)]
    label = name or f"R{radius:g} D{cant * 1e3:g}"
    return Line(label, "railwear.track.line.curve_line", sections)
