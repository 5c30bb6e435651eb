"""The four-axle, two-bogie vehicle of the seed: bodies and suspension (coordinates: railwear.vehicle.layout).

References
----------
* A. Szabo, G. Sostarics, I. Zobory, "Optimum axlebox-guidance stiffnesses for traditional running
  gears operating on a given railway line", TU Budapest (the seed): the 30-coordinate model, Fig. 1.
* S. Iwnicki (ed.), "The Manchester Benchmarks for Rail Vehicle Simulation", Vehicle System Dynamics 30
  (1998) 295-313: vehicle 1 (passenger coach), the packaged default's masses, inertias and secondary
  suspension (values in ``data/reference/manchester_benchmark_vehicle1.csv``).
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields, replace
from difflib import get_close_matches

import numpy as np

from railwear import data
from railwear.errors import ConfigError
from railwear.vehicle.suspension import ForceCurve, SuspensionElement


@dataclass(frozen=True)
class TrackParameters:
    """Lateral equivalent track mass under each wheel, connected to ground by a spring and a damper.

    Defaults: stiffness 43 MN/m and damping 240 kN s/m per rail are the lateral rail-support values
    widely used with the Manchester benchmark vehicles (Iwnicki 1998) and in GENSYS' standard track;
    the equivalent mass of 600 kg per wheel is an assumption (published equivalent lateral masses range
    from about 100 to 1200 kg): treat it as a parameter to vary, not a measured value.
    """

    mass: float = 600.0
    stiffness: float = 43e6
    damping: float = 240e3

    def __post_init__(self):
        _positive("track.mass", self.mass, "kg")
        _positive("track.stiffness", self.stiffness, "N/m")
        _non_negative("track.damping", self.damping, "N s/m")


@dataclass(frozen=True)
class Vehicle:
    """Parameters of the four-axle, two-bogie vehicle (SI units).

    Primary elements are given per axlebox, ordered (wheelset 0 right, wheelset 0 left, wheelset 1
    right, ...); a single element is applied to all eight. Secondary lateral elements act per bogie (both
    sides together), secondary longitudinal per side at +-``secondary_semi_spacing``.

    ``model`` chooses the equations of motion: ``"lateral"`` (the default here, since a vehicle built from
    the seed's data alone has no vertical suspension; a case file's default is ``"spatial"``), the seed's
    30 coordinates with quasi-static wheel loads, or ``"spatial"``, which adds the vertical, roll and
    pitch motions of the car body and both bogie frames (railwear.dynamics.equations). The spatial model
    needs the vertical parameters:
    the roll and pitch inertias [kg m^2], the primary vertical stiffness [N/m] and damping [N s/m] per
    axlebox (at +-``primary_semi_spacing``), the secondary vertical stiffness and damping per bogie side
    (at +-``secondary_semi_spacing``), the anti-roll bar's stiffness per bogie [N m/rad] (0 without one),
    and the heights above the rail of the secondary and primary suspension [m] (the primary's default is
    the wheel radius: axlebox springs at axle height).
    """

    name: str
    source: str
    car_body_mass: float
    car_body_yaw_inertia: float
    bogie_mass: float
    bogie_yaw_inertia: float
    wheelset_mass: float
    wheelset_yaw_inertia: float
    wheelset_spin_inertia: float
    bogie_semi_spacing: float
    wheelbase_semi: float
    primary_semi_spacing: float
    secondary_semi_spacing: float
    wheel_radius: float
    primary_longitudinal: tuple
    primary_lateral: tuple
    secondary_lateral: SuspensionElement
    secondary_longitudinal: SuspensionElement
    secondary_yaw_stiffness: float
    lateral_bump_stop: ForceCurve
    yaw_damping: float = 0.0
    car_body_cog_height: float = 1.8
    bogie_cog_height: float = 0.6
    track: TrackParameters = field(default_factory=TrackParameters)
    friction_coefficient: float = 0.4
    flange_friction_coefficient: float = 0.4
    youngs_modulus: float = 2.1e11
    poisson_ratio: float = 0.3
    model: str = "lateral"
    car_body_roll_inertia: float | None = None
    car_body_pitch_inertia: float | None = None
    bogie_roll_inertia: float | None = None
    bogie_pitch_inertia: float | None = None
    primary_vertical_stiffness: float | None = None
    primary_vertical_damping: float | None = None
    secondary_vertical_stiffness: float | None = None
    secondary_vertical_damping: float | None = None
    anti_roll_stiffness: float | None = None
    secondary_height: float | None = None
    primary_height: float | None = None

    def __post_init__(self):
        if self.model not in VEHICLE_MODELS:
            close = get_close_matches(str(self.model), list(VEHICLE_MODELS), n=1)
            raise ConfigError(f"model={self.model!r} is not a vehicle model; allowed: {', '.join(VEHICLE_MODELS)}"
                              + (f" (did you mean {close[0]!r}?)" if close else ""))
        if self.model == "spatial":
            missing = [name for name in SPATIAL_PARAMETERS if getattr(self, name) is None
                       and name != "primary_height"]
            if missing:
                raise ConfigError(f"the spatial model needs the vehicle's vertical parameters; not given: "
                                  f"{', '.join(missing)} (SI units; the Manchester benchmark vehicle 1 has them)")
        for name in SPATIAL_PARAMETERS:
            value = getattr(self, name)
            if value is None:
                continue
            if name.endswith(("damping",)) or name == "anti_roll_stiffness":
                _non_negative(name, value, SPATIAL_PARAMETERS[name])
            else:
                _positive(name, value, SPATIAL_PARAMETERS[name])
        for f in fields(self):
            value = getattr(self, f.name)
            if f.name in SPATIAL_PARAMETERS:
                continue
            if f.name.endswith(("mass", "inertia")) or f.name in ("bogie_semi_spacing", "wheelbase_semi",
                                                                  "primary_semi_spacing", "secondary_semi_spacing",
                                                                  "wheel_radius", "youngs_modulus"):
                _positive(f.name, value, _unit(f.name))
        for key in ("primary_longitudinal", "primary_lateral"):
            value = getattr(self, key)
            elements = (value,) * 8 if isinstance(value, SuspensionElement) else tuple(value)
            if len(elements) != 8 or not all(isinstance(e, SuspensionElement) for e in elements):
                raise ConfigError(f"{key}: give one SuspensionElement or eight (one per axlebox), got {value!r}")
            object.__setattr__(self, key, elements)
        _non_negative("secondary_yaw_stiffness", self.secondary_yaw_stiffness, "N m/rad")
        _non_negative("yaw_damping", self.yaw_damping, "N s/m")
        for key in ("friction_coefficient", "flange_friction_coefficient"):
            v = getattr(self, key)
            if not 0.0 < v <= 1.0:
                raise ConfigError(f"{key}={v!r} is outside the allowed (0, 1]")
        if not 0.0 <= self.poisson_ratio < 0.5:
            raise ConfigError(f"poisson_ratio={self.poisson_ratio!r} is outside the allowed [0, 0.5)")

    @property
    def total_mass(self) -> float:
        """Mass of car body, two bogies and four wheelsets [kg]."""
        return self.car_body_mass + 2 * self.bogie_mass + 4 * self.wheelset_mass

    @property
    def static_wheel_load(self) -> float:
        """Vertical static load of one wheel [N] (g = 9.81 m/s^2, equal share over 8 wheels)."""
        return self.total_mass * 9.81 / 8.0

    @property
    def primary_spring_height(self) -> float:
        """Height of the primary suspension above the rail [m]: ``primary_height``, else the wheel radius."""
        return self.wheel_radius if self.primary_height is None else self.primary_height

    @property
    def cog_height(self) -> float:
        """Height of the vehicle's centre of gravity above the rails [m] (mass-weighted)."""
        return ((self.car_body_mass * self.car_body_cog_height + 2 * self.bogie_mass * self.bogie_cog_height
                 + 4 * self.wheelset_mass * self.wheel_radius) / self.total_mass)

    def with_primary_stiffness(self, longitudinal: float | None = None, lateral: float | None = None) -> "Vehicle":
        """A copy with linear axlebox-guidance stiffnesses [N/m] (the optimisation variables)."""
        changes = {}
        if longitudinal is not None:
            changes["primary_longitudinal"] = tuple(
                SuspensionElement(ForceCurve.linear(longitudinal, "primary longitudinal"), e.damping)
                for e in self.primary_longitudinal)
        if lateral is not None:
            changes["primary_lateral"] = tuple(
                SuspensionElement(ForceCurve.linear(lateral, "primary lateral"), e.damping)
                for e in self.primary_lateral)
        return replace(self, **changes)


#: The vehicle models (railwear.vehicle.layout.MODELS): their names and what each one is.
VEHICLE_MODELS = {
    "lateral": "the seed's 30 coordinates; wheel loads static plus the quasi-static transfer of the cant deficiency",
    "spatial": "adds vertical, roll and pitch of the car body and both bogie frames: dynamic wheel loads",
}

#: The spatial model's vertical parameters and their units.
SPATIAL_PARAMETERS = {
    "car_body_roll_inertia": "kg m^2", "car_body_pitch_inertia": "kg m^2",
    "bogie_roll_inertia": "kg m^2", "bogie_pitch_inertia": "kg m^2",
    "primary_vertical_stiffness": "N/m per axlebox", "primary_vertical_damping": "N s/m per axlebox",
    "secondary_vertical_stiffness": "N/m per bogie side", "secondary_vertical_damping": "N s/m per bogie side",
    "anti_roll_stiffness": "N m/rad per bogie", "secondary_height": "m above the rail",
    "primary_height": "m above the rail",
}


def _unit(name: str) -> str:
    return "kg" if name.endswith("mass") else "kg m^2" if name.endswith("inertia") else (
        "Pa" if name == "youngs_modulus" else "m")


def _positive(name, value, unit):
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ConfigError(f"{name}={value!r} is not a number ({unit})") from None
    if not np.isfinite(v) or v <= 0:
        raise ConfigError(f"{name}={v!r} {unit} must be a finite number > 0")


def _non_negative(name, value, unit):
    v = float(value)
    if not np.isfinite(v) or v < 0:
        raise ConfigError(f"{name}={v!r} {unit} must be a finite number >= 0")


def _manchester_values() -> dict:
    _, _, rows = data.read_commented_csv("reference/manchester_benchmark_vehicle1.csv")
    return {row[0]: float(row[1]) for row in rows}


def manchester_benchmark_vehicle1(primary_longitudinal_stiffness: float = 4e6,
                                  primary_lateral_stiffness: float = 4e6, model: str = "lateral") -> Vehicle:
    """The packaged default vehicle: Manchester benchmark vehicle 1 with rubber-bell axlebox guidance.

    Masses, inertias, geometry and secondary suspension from the Manchester benchmark vehicle 1 (Iwnicki
    1998, transcribed in ``data/reference/manchester_benchmark_vehicle1.csv``). Its own primary
    longitudinal stiffness (31 MN/m) is replaced by the seed's starting point, s_x = s_y = 4 kN/mm per
    axlebox (rubber-bell, Clouth-type guidance), keeping the benchmark's primary damping. The lateral bump
    stop table is the benchmark's (0 N at 25 mm ... 230 kN at 65 mm).

    The vertical parameters of the spatial model (``model="spatial"``) are the benchmark's too: roll and
    pitch inertias, primary vertical 1.22 MN/m and 4 kN s/m per axlebox, secondary vertical 430 kN/m and
    20 kN s/m per bogie side, anti-roll bar 940 kN m/rad per bogie, secondary springs 0.8275 m and primary
    springs 0.46 m above the rail.
    """
    v = _manchester_values()
    bump = ForceCurve.bump_stop(0.025, [0.030, 0.035, 0.040, 0.045, 0.050, 0.055, 0.060, 0.065],
                                [600, 1760, 3730, 6870, 11580, 17170, 29200, 230000], "lateral bump stop")
    return Vehicle(
        name="manchester_benchmark_vehicle1",
        source="Iwnicki 1998 (VSD 30:295-313) vehicle 1; primary guidance s_x = s_y = 4 kN/mm (seed)",
        car_body_mass=v["carbody mass"], car_body_yaw_inertia=v["carbody Izz (yaw)"],
        bogie_mass=v["bogie frame mass"], bogie_yaw_inertia=v["bogie Izz"],
        wheelset_mass=v["wheelset mass"], wheelset_yaw_inertia=v["wheelset Izz"],
        wheelset_spin_inertia=v["wheelset Iyy"],
        bogie_semi_spacing=v["semi bogie-centre distance"], wheelbase_semi=v["semi wheelbase"],
        primary_semi_spacing=v["lateral semi-spacing primary springs"],
        secondary_semi_spacing=v["lateral semi-spacing secondary springs"],
        wheel_radius=v["nominal wheel radius"],
        primary_longitudinal=SuspensionElement(ForceCurve.linear(primary_longitudinal_stiffness, "primary longitudinal"),
                                               v["primary longitudinal damping"]),
        primary_lateral=SuspensionElement(ForceCurve.linear(primary_lateral_stiffness, "primary lateral"),
                                          v["primary lateral damping"]),
        # per bogie: the two sides' lateral springs and dampers together
        secondary_lateral=SuspensionElement(ForceCurve.linear(2 * v["secondary lateral stiffness"], "secondary lateral"),
                                            2 * v["secondary lateral damping"]),
        secondary_longitudinal=SuspensionElement(ForceCurve.linear(v["secondary longitudinal stiffness"],
                                                                   "secondary longitudinal"), 0.0),
        secondary_yaw_stiffness=v["secondary bending (rotational) stiffness"],
        lateral_bump_stop=bump,
        car_body_cog_height=v["carbody CoG height above rail"], bogie_cog_height=v["bogie CoG height above rail"],
        model=model,
        car_body_roll_inertia=v["carbody Ixx (roll)"], car_body_pitch_inertia=v["carbody Iyy (pitch)"],
        bogie_roll_inertia=v["bogie Ixx"], bogie_pitch_inertia=v["bogie Iyy"],
        primary_vertical_stiffness=v["primary vertical stiffness"],
        primary_vertical_damping=v["primary vertical damping"],
        secondary_vertical_stiffness=v["secondary vertical stiffness"],
        secondary_vertical_damping=v["secondary vertical damping"],
        anti_roll_stiffness=v["anti-roll bar stiffness"],
        secondary_height=v["secondary spring height above rail"],
        primary_height=v["primary suspension height above rail"],
    )
