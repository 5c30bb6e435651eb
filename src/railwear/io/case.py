"""Case files (TOML): vehicle, profiles, line, irregularities and study settings in one file.

`SCHEMA` is the single description of every key: type, unit, default, bounds and meaning. Reading a case
checks it against the schema and reports every problem at once: unknown keys with a "did you mean",
values of the wrong type, values outside their bounds with the unit. Engineering units appear only in
key names that say so (``gauge_mm``, ``speed_kmh``, ``stiffness_kN_per_mm``); everything is converted to
SI when the objects are built. Relative file paths resolve against the case file's folder.
"""

from __future__ import annotations

import copy
import tomllib
from dataclasses import dataclass
from difflib import get_close_matches
from pathlib import Path

from railwear import data
from railwear.errors import ConfigError


@dataclass(frozen=True)
class Field:
    """One key of a case file: type, unit, default (None: required or optional), bounds, description."""

    kind: type | tuple
    unit: str
    default: object
    description: str
    lo: float | None = None
    hi: float | None = None
    required: bool = False


SCHEMA: dict[str, dict[str, Field]] = {
    "case": {
        "name": Field(str, "-", "case", "name of the case"),
        "source": Field(str, "-", "user", "where the case comes from"),
    },
    "vehicle": {
        "name": Field(str, "-", "manchester_benchmark_vehicle1", "built-in vehicle parameter set"),
        "primary_longitudinal_stiffness_kN_per_mm": Field(float, "kN/mm", 4.0,
                                                          "axlebox guidance longitudinal stiffness s_x, per axlebox", 0.1, 100.0),
        "primary_lateral_stiffness_kN_per_mm": Field(float, "kN/mm", 4.0,
                                                     "axlebox guidance lateral stiffness s_y, per axlebox", 0.1, 100.0),
        "friction_coefficient": Field(float, "-", 0.4, "wheel-rail friction coefficient (tread)", 0.01, 1.0),
        "flange_friction_coefficient": Field(float, "-", 0.4, "wheel-rail friction coefficient (flange)", 0.01, 1.0),
        "track_mass_kg": Field(float, "kg", 600.0, "lateral equivalent track mass per wheel", 1.0, 1e4),
        "track_stiffness_MN_per_m": Field(float, "MN/m", 43.0, "lateral track stiffness per rail", 0.1, 1e4),
        "track_damping_kNs_per_m": Field(float, "kN s/m", 240.0, "lateral track damping per rail", 0.0, 1e4),
    },
    "profiles": {
        "wheel": Field(str, "-", "S1002", "wheel profile: built-in name or file (right wheel; left too unless wheel_left)"),
        "wheel_left": Field(str, "-", None, "left wheel profile if it differs"),
        "rail": Field(str, "-", "54E1", "rail profile: built-in name or file"),
        "rail_left": Field(str, "-", None, "left rail profile if it differs"),
        "inclination": Field(str, "-", "1/40", "rail inclination: 1/40, 1/20 or none"),
        "gauge_mm": Field(float, "mm", 1435.0, "track gauge, 14 mm below the rail crests", 900.0, 1800.0),
        "back_to_back_mm": Field(float, "mm", 1360.0, "flange-back spacing", 850.0, 1750.0),
        "wheel_diameter_mm": Field(float, "mm", 920.0, "nominal rolling-circle diameter", 400.0, 1400.0),
    },
    "line": {
        "name": Field(str, "-", "line", "name of the line"),
        "file": Field(str, "-", None, "line CSV (kind,length_m,radius_m,cant_mm,speed_kmh,name)"),
        "sections": Field(list, "-", None, "list of sections {kind, length_m, radius_m, cant_mm, speed_kmh, name}"),
    },
    "irregularity": {
        "alignment": Field(str, "-", "ore_b176", "alignment spectrum: ore_b176, fra or none"),
        "alignment_level": Field((str, int), "-", "low", "low/high (ORE B176) or track class 5/6 (FRA)"),
        "gauge": Field(str, "-", "ore_b176", "gauge spectrum: ore_b176 or none"),
        "gauge_level": Field(str, "-", "low", "low/high (ORE B176)"),
        "wavelength_min_m": Field(float, "m", 3.0, "shortest wavelength", 0.5, 1000.0),
        "wavelength_max_m": Field(float, "m", 150.0, "longest wavelength", 1.0, 5000.0),
        "seed": Field(int, "-", 1, "seed of the random phases", 0, 2**31),
        "file": Field(str, "-", None, "measured irregularities CSV (distance_m,left_mm,right_mm) instead"),
    },
    "simulation": {
        "start_m": Field(float, "m", 0.0, "car body distance at the start", 0.0, 1e7),
        "end_m": Field(float, "m", None, "car body distance at the end (default: line end)", 0.0, 1e7),
        "record_interval_s": Field(float, "s", 0.01, "time between recorded samples", 1e-4, 10.0),
    },
    "wear": {
        "law": Field(str, "-", "energy", "wear law: energy (the seed) or usfd"),
        "tread_coefficient_mg_per_Nm": Field(float, "mg/(N m)", 5.3e-3, "energy law: tread coefficient k_t", 1e-6, 1.0),
        "flange_coefficient_mg_per_Nm": Field(float, "mg/(N m)", 5.3e-3, "energy law: flange coefficient k_n", 1e-6, 1.0),
        "bin_width_mm": Field(float, "mm", 1.0, "width of the profile bins", 0.01, 5.0),
        "wear_step_mm": Field(float, "mm", 0.5, "largest removal depth on any wheel per stage", 0.01, 5.0),
        "max_stages": Field(int, "-", 80, "most stages before giving up", 1, 500),
        "section_length_max_m": Field(float, "m", None, "simulate at most this length of every straight and "
                                      "curve, wear weighted by length (default: the whole line)", 100.0, 1e5),
    },
    "limits": {
        "radial_tread_wear_mm": Field(float, "mm", 5.0, "radial tread wear limit (the seed: 5 mm)", 0.1, 50.0),
        "flange_thickness_min_mm": Field(float, "mm", 22.0, "flange thickness Sd minimum (EBO: 22 mm)", 1.0, 50.0),
        "flange_height_max_mm": Field(float, "mm", 36.0, "flange height Sh maximum (EBO: 36 mm)", 1.0, 80.0),
        "qr_min_mm": Field(float, "mm", 6.5, "qR minimum (EBO: 6.5 mm)", 0.1, 50.0),
    },
    "stability": {
        "speed_min_kmh": Field(float, "km/h", 20.0, "lowest scanned speed", 1.0, 600.0),
        "speed_max_kmh": Field(float, "km/h", 400.0, "highest scanned speed", 1.0, 600.0),
        "speed_step_kmh": Field(float, "km/h", 10.0, "speed step of the scan", 0.1, 100.0),
        "amplitude_mm": Field(float, "mm", 3.0, "lateral amplitude of the secant linearisation", 0.01, 10.0),
        "kick_check": Field(bool, "-", True, "non-linear kick runs below and above the critical speed"),
    },
    "optimize": {
        "variables": Field(list, "-", ["vehicle.primary_longitudinal_stiffness_kN_per_mm",
                                       "vehicle.primary_lateral_stiffness_kN_per_mm"],
                           "design variables: numeric case keys section.key, in the key's unit"),
        "lower": Field(list, "key unit", [1.0, 1.0], "lower bound of each design variable"),
        "upper": Field(list, "key unit", [10.0, 10.0], "upper bound of each design variable"),
        "start": Field(list, "key unit", [4.0, 4.0], "starting design"),
        "fd_step": Field(float, "-", 0.05, "forward-difference step, fraction of each variable's range", 1e-6, 0.5),
        "initial_step": Field(float, "-", 0.25, "first step length, fraction of the ranges (normalised space)",
                              1e-4, 1.0),
        "min_step": Field(float, "-", 0.05, "stop when the step length falls below this fraction", 1e-7, 0.5),
        "max_step": Field(float, "-", 0.5, "largest step length, fraction of the ranges", 1e-4, 1.0),
        "noise_level": Field(float, "-", 0.1, "relative mileage changes up to this are noise: no gradient, "
                             "no accepted step (about twice the measured scatter)", 0.0, 1.0),
        "max_iterations": Field(int, "-", 8, "most gradient iterations", 1, 200),
        "max_evaluations": Field(int, "-", 40, "most mileage evaluations of the optimisation (map excluded)",
                                 1, 10000),
        "stability_margin": Field(float, "-", 1.1, "critical speed / line's maximum speed must be at least this "
                                  "(EN 14363 tests stability at 1.1 x the permissible speed)", 1.0, 5.0),
        "map_points": Field(int, "-", 4, "grid points per design variable of the mileage map (0: no map)", 0, 25),
        "wear_step_mm": Field(float, "mm", 1.0, "wear step of the evaluations (the mileage command: [wear])",
                              0.01, 5.0),
        "section_length_max_m": Field(float, "m", 200.0, "evaluations simulate at most this length of each "
                                      "straight and curve, weighted by length", 100.0, 1e5),
        "table_y_step_mm": Field(float, "mm", 0.2, "lateral step of the evaluations' contact tables", 0.01, 1.0),
        "table_psi_step_mrad": Field(float, "mrad", 10.0, "yaw step of the evaluations' contact tables",
                                     0.5, 30.0),
    },
}


#: Keys that may name files (relative paths resolve against the case file's folder).
FILE_KEYS = (("line", "file"), ("irregularity", "file"), ("profiles", "wheel"), ("profiles", "wheel_left"),
             ("profiles", "rail"), ("profiles", "rail_left"))


def _check_type(section: str, key: str, value, spec: Field, problems: list):
    kinds = spec.kind if isinstance(spec.kind, tuple) else (spec.kind,)
    if float in kinds and isinstance(value, int) and not isinstance(value, bool):
        value = float(value)
    if not isinstance(value, kinds) or (isinstance(value, bool) and bool not in kinds):
        names = " or ".join(k.__name__ for k in kinds)
        problems.append(f"[{section}] {key} = {value!r}: must be a {names} ({spec.description}, unit {spec.unit})")
        return None
    if isinstance(value, (int, float)) and not isinstance(value, bool) and (spec.lo is not None):
        if not spec.lo <= value <= spec.hi:
            problems.append(f"[{section}] {key} = {value!r} {spec.unit} is outside the allowed "
                            f"{spec.lo:g}..{spec.hi:g} {spec.unit} ({spec.description})")
    return value


def validate(raw: dict, where: str = "case") -> dict:
    """Check a parsed case against `SCHEMA`; returns it with defaults filled. All problems at once."""
    problems: list[str] = []
    resolved: dict = {}
    for section in raw:
        if section not in SCHEMA:
            close = get_close_matches(section, list(SCHEMA), n=1)
            problems.append(f"unknown section [{section}]" + (f"; did you mean [{close[0]}]?" if close else
                                                              f"; allowed: {', '.join(SCHEMA)}"))
    for section, fields in SCHEMA.items():
        given = raw.get(section, {})
        if not isinstance(given, dict):
            problems.append(f"[{section}] must be a table of keys, got {given!r}")
            continue
        out = {}
        for key, value in given.items():
            if key not in fields:
                close = get_close_matches(key, list(fields), n=1)
                problems.append(f"[{section}] unknown key {key!r}" + (f"; did you mean {close[0]!r}?" if close else
                                                                      f"; allowed: {', '.join(fields)}"))
                continue
            out[key] = _check_type(section, key, value, fields[key], problems)
        for key, spec in fields.items():
            if key not in out:
                if spec.required:
                    problems.append(f"[{section}] {key} is missing ({spec.description}, unit {spec.unit})")
                out[key] = copy.deepcopy(spec.default)
        resolved[section] = out
    if resolved["line"]["file"] is None and resolved["line"]["sections"] is None:
        problems.append("[line] needs either file = \"line.csv\" or sections = [...]")
    if problems:
        raise ConfigError(f"{where}: {len(problems)} problem(s):\n  - " + "\n  - ".join(problems))
    return resolved


def _split_path(path: str) -> tuple[str, str]:
    """``"section.key"`` -> (section, key), with a "did you mean" for unknown ones."""
    parts = str(path).split(".")
    if len(parts) != 2:
        raise ConfigError(f"{path!r}: a case key path is section.key, e.g. vehicle.primary_lateral_stiffness_kN_per_mm")
    section, key = parts
    if section not in SCHEMA:
        close = get_close_matches(section, list(SCHEMA), n=1)
        raise ConfigError(f"{path!r}: unknown section {section!r}" + (f"; did you mean {close[0]!r}?" if close else
                                                                      f"; allowed: {', '.join(SCHEMA)}"))
    if key not in SCHEMA[section]:
        keys = list(SCHEMA[section])
        close = get_close_matches(key, keys, n=1)
        raise ConfigError(f"{path!r}: unknown key {key!r} in [{section}]" + (f"; did you mean {close[0]!r}?" if close
                                                                             else f"; allowed: {', '.join(keys)}"))
    return section, key


def _set_override(raw: dict, assignment: str):
    if "=" not in assignment:
        raise ConfigError(f"--set {assignment!r}: use section.key=value, e.g. vehicle.primary_lateral_stiffness_kN_per_mm=3")
    path, text = assignment.split("=", 1)
    parts = path.strip().split(".")
    if len(parts) != 2:
        raise ConfigError(f"--set {assignment!r}: the path must be section.key, got {path!r}")
    try:
        value = tomllib.loads(f"v = {text.strip()}")["v"]
    except tomllib.TOMLDecodeError:
        value = text.strip()  # a bare word: a string
    raw.setdefault(parts[0], {})[parts[1]] = value


@dataclass
class Case:
    """A validated case: the resolved settings (engineering units as in the file) and its folder."""

    settings: dict
    folder: Path
    path: Path | None = None

    @classmethod
    def load(cls, path_or_name, overrides=()) -> "Case":
        """Read a case file, or the packaged case ``"default"``; apply ``section.key=value`` overrides."""
        text = str(path_or_name)
        if text == "default":
            path = data.path("cases/default.toml")
        else:
            path = Path(text)
            if not path.is_file():
                raise ConfigError(f"case file {text!r} not found (give a .toml file or 'default')")
        try:
            raw = tomllib.loads(path.read_text(encoding="utf-8"))
        except tomllib.TOMLDecodeError as exc:
            raise ConfigError(f"{path}: not valid TOML: {exc}") from None
        for assignment in overrides:
            _set_override(raw, assignment)
        settings = validate(raw, str(path))
        # files named relative to the case resolve against its folder; the resolved case keeps them
        # absolute so that it re-runs from any results folder
        for section, key in FILE_KEYS:
            value = settings[section][key]
            if value and (path.parent / value).is_file():
                settings[section][key] = str((path.parent / value).resolve())
        return cls(settings, path.parent, path)

    def _file(self, name: str) -> str:
        candidate = self.folder / name
        return str(candidate) if candidate.is_file() else name

    # ------------------------------------------------------------------ objects
    def vehicle(self):
        from dataclasses import replace

        from railwear.vehicle.model import TrackParameters, manchester_benchmark_vehicle1

        v = self.settings["vehicle"]
        builders = {"manchester_benchmark_vehicle1": manchester_benchmark_vehicle1}
        if v["name"] not in builders:
            close = get_close_matches(v["name"], list(builders), n=1)
            raise ConfigError(f"[vehicle] name = {v['name']!r} is not a built-in vehicle"
                              + (f"; did you mean {close[0]!r}?" if close else f"; allowed: {', '.join(builders)}"))
        vehicle = builders[v["name"]](v["primary_longitudinal_stiffness_kN_per_mm"] * 1e6,
                                      v["primary_lateral_stiffness_kN_per_mm"] * 1e6)
        track = TrackParameters(v["track_mass_kg"], v["track_stiffness_MN_per_m"] * 1e6, v["track_damping_kNs_per_m"] * 1e3)
        return replace(vehicle, friction_coefficient=v["friction_coefficient"],
                       flange_friction_coefficient=v["flange_friction_coefficient"], track=track)

    def pair(self):
        from railwear.contact.geometry import WheelRailPair
        from railwear.profiles import load_profile

        p = self.settings["profiles"]
        load = lambda name, kind: load_profile(self._file(name), kind=kind) if name else None  # noqa: E731
        return WheelRailPair(load(p["wheel"], "wheel"), load(p["rail"], "rail"),
                             wheel_left=load(p["wheel_left"], "wheel"), rail_left=load(p["rail_left"], "rail"),
                             inclination=p["inclination"], track_gauge=p["gauge_mm"] * 1e-3,
                             flange_back_spacing=p["back_to_back_mm"] * 1e-3,
                             wheel_radius_right=p["wheel_diameter_mm"] * 0.5e-3)

    def line(self):
        from railwear.track.line import Line

        ln = self.settings["line"]
        if ln["file"]:
            return Line.from_csv(self._file(ln["file"]), name=ln["name"])
        if not all(isinstance(r, dict) for r in ln["sections"]):
            raise ConfigError("[line] sections must be a list of tables {kind = ..., length_m = ..., ...}")
        records = [{"radius_m": None, "cant_mm": None, **r} for r in ln["sections"]]  # straights omit them
        return Line.from_records(records, name=ln["name"], source=str(self.path))

    def irregularity(self, length: float):
        from railwear.track.irregularity import Irregularity, IrregularitySpec, synthesize

        i = self.settings["irregularity"]
        if i["file"]:
            return Irregularity.from_csv(self._file(i["file"]))
        if i["alignment"] == "none" and i["gauge"] == "none":
            return None
        spec = IrregularitySpec(alignment=i["alignment"], alignment_level=i["alignment_level"], gauge=i["gauge"],
                                gauge_level=i["gauge_level"],
                                wavelength_band=(i["wavelength_min_m"], i["wavelength_max_m"]), seed=i["seed"])
        return synthesize(spec, length)

    def wear_law(self):
        from railwear.wear.laws import wear_law

        w = self.settings["wear"]
        if w["law"] == "energy":
            return wear_law("energy", tread_coefficient_mg_per_Nm=w["tread_coefficient_mg_per_Nm"],
                            flange_coefficient_mg_per_Nm=w["flange_coefficient_mg_per_Nm"])
        return wear_law(w["law"])

    def limits(self):
        from railwear.mileage.limits import WearLimits

        lim = self.settings["limits"]
        return WearLimits(lim["radial_tread_wear_mm"] * 1e-3, lim["flange_thickness_min_mm"] * 1e-3,
                          lim["flange_height_max_mm"] * 1e-3, lim["qr_min_mm"] * 1e-3)

    def with_values(self, values: dict) -> "Case":
        """A copy with ``{"section.key": value}`` set, each checked against the schema (type, bounds)."""
        settings = copy.deepcopy(self.settings)
        problems: list[str] = []
        for path, value in values.items():
            section, key = _split_path(path)
            settings[section][key] = _check_type(section, key, value, SCHEMA[section][key], problems)
        if problems:
            raise ConfigError("; ".join(problems))
        return Case(settings, self.folder, self.path)

    def mileage_prediction(self, *, fidelity: str = "wear", workers=None, folder=None, progress=None):
        """The case's `MileagePrediction`; ``fidelity="optimize"`` takes the wear step, the section length
        and the table grid of [optimize] (the cheaper evaluations of the optimisation)."""
        from railwear.mileage.prediction import MileagePrediction

        w, o = self.settings["wear"], self.settings["optimize"]
        line = self.line()
        if fidelity == "optimize":
            extra = {"wear_step": o["wear_step_mm"] * 1e-3, "section_length_max": o["section_length_max_m"],
                     "table_y_step": o["table_y_step_mm"] * 1e-3, "table_psi_step": o["table_psi_step_mrad"] * 1e-3}
        elif fidelity == "wear":
            extra = {"wear_step": w["wear_step_mm"] * 1e-3, "section_length_max": w["section_length_max_m"]}
        else:
            raise ConfigError(f"fidelity={fidelity!r} is not allowed; use 'wear' or 'optimize'")
        return MileagePrediction(vehicle=self.vehicle(), pair=self.pair(), line=line,
                                 irregularity=self.irregularity(line.length + 200.0), wear_law=self.wear_law(),
                                 bin_width=w["bin_width_mm"] * 1e-3, limits=self.limits(),
                                 max_stages=w["max_stages"], workers=workers, folder=folder, progress=progress,
                                 **extra)

    def resolved_toml(self) -> str:
        """The resolved case as TOML text (re-runnable as it is)."""
        lines = []
        for section, values in self.settings.items():
            lines.append(f"[{section}]")
            for key, value in values.items():
                if value is None:
                    continue
                lines.append(f"{key} = {_toml_value(value)}")
            lines.append("")
        return "\n".join(lines)


def _toml_value(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, float)):
        return repr(value)
    if isinstance(value, str):
        return '"' + value.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(value, list):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{" + ", ".join(f"{k} = {_toml_value(v)}" for k, v in value.items() if v is not None) + "}"
    raise ConfigError(f"cannot write {value!r} to TOML")
