"""Case files (TOML): vehicle, profiles, line, irregularities and study settings in one file.

`SCHEMA` is the single description of every key: type, unit, default, bounds, meaning and reference.
`json_schema()` turns it into a JSON Schema (draft 2020-12) and reading a case validates against that
with the `jsonschema` library; every problem is reported at once in the case's own terms: unknown keys
with a "did you mean", values of the wrong type, values outside their bounds with the unit, then what
building the objects finds (a missing profile file, a negative section length). Engineering units appear only in
key names that say so (``gauge_mm``, ``speed_kmh``, ``stiffness_kN_per_mm``); everything is converted to
SI when the objects are built. Relative file paths resolve against the case file's folder.

`Case` builds the objects and every study from its settings: ``simulation()``, ``stability()``,
``mileage_prediction()``, ``optimization()``; the command line and the optimisation's evaluations only
call these. ``--set SECTION.KEY=VALUE`` overrides are typed by the key's schema.
"""

from __future__ import annotations

import copy
import tomllib
from dataclasses import dataclass
from difflib import get_close_matches
from pathlib import Path

from railwear import data
from railwear.errors import ConfigError, RailwearError


@dataclass(frozen=True)
class Field:
    """One key of a case file: type, unit, default (None: required or optional), bounds, description,
    and the reference a value or bound comes from."""

    kind: type | tuple
    unit: str
    default: object
    description: str
    lo: float | None = None
    hi: float | None = None
    required: bool = False
    reference: str = ""


SCHEMA: dict[str, dict[str, Field]] = {
    "case": {
        "name": Field(str, "-", "case", "name of the case"),
        "source": Field(str, "-", "user", "where the case comes from"),
    },
    "vehicle": {
        "name": Field(str, "-", "manchester_benchmark_vehicle1", "built-in vehicle parameter set"),
        "model": Field(str, "-", "spatial", "equations of motion: spatial, with the vertical, roll and pitch "
                       "motions of the car body and both bogie frames and dynamic wheel loads; lateral, the seed's "
                       "30 coordinates with quasi-static wheel loads",
                       reference="railwear.dynamics.equations; vertical data of Iwnicki 1998"),
        "source": Field(str, "-", None, "where the vehicle's parameters come from"),
        "primary_longitudinal_stiffness_kN_per_mm": Field(float, "kN/mm", 4.0,
                                                          "axlebox guidance longitudinal stiffness s_x, per axlebox", 0.1, 100.0),
        "primary_lateral_stiffness_kN_per_mm": Field(float, "kN/mm", 4.0,
                                                     "axlebox guidance lateral stiffness s_y, per axlebox", 0.1, 100.0),
        "friction_coefficient": Field(float, "-", 0.4, "wheel-rail friction coefficient (tread)", 0.01, 1.0),
        "flange_friction_coefficient": Field(float, "-", 0.4, "wheel-rail friction coefficient (flange)", 0.01, 1.0),
        "track_mass_kg": Field(float, "kg", 600.0, "lateral equivalent track mass per wheel", 1.0, 1e4,
                               reference="assumption (published values 100-1200 kg)"),
        "track_stiffness_MN_per_m": Field(float, "MN/m", 43.0, "lateral track stiffness per rail", 0.1, 1e4,
                                          reference="Iwnicki 1998, Manchester benchmarks"),
        "track_damping_kNs_per_m": Field(float, "kN s/m", 240.0, "lateral track damping per rail", 0.0, 1e4,
                                         reference="Iwnicki 1998, Manchester benchmarks"),
        "parameters": Field(dict, "SI", None, "further numeric parameters of railwear.vehicle.model.Vehicle by "
                            "name, in SI units, e.g. {secondary_yaw_stiffness = 1.0e6} [N m/rad]; a design "
                            "variable as vehicle.parameters.NAME"),
    },
    "profiles": {
        "name": Field(str, "-", None, "name of the wheel-rail pair"),
        "source": Field(str, "-", None, "where the profiles come from (measurement, drawing, standard)"),
        "wheel": Field(str, "-", "S1002", "wheel profile: built-in name or file (right wheel; left too unless wheel_left)"),
        "wheel_left": Field(str, "-", None, "left wheel profile if it differs"),
        "rail": Field(str, "-", "54E1", "rail profile: built-in name or file (right; left too unless rail_left); "
                      "the rails of every line section that names none of its own"),
        "rail_left": Field(str, "-", None, "left rail profile if it differs"),
        "inclination": Field(str, "-", "1/40", "rail inclination: 1/40, 1/20 or none"),
        "gauge_mm": Field(float, "mm", 1435.0, "track gauge, 14 mm below the rail crests", 900.0, 1800.0),
        "back_to_back_mm": Field(float, "mm", 1360.0, "flange-back spacing", 850.0, 1750.0),
        "wheel_diameter_mm": Field(float, "mm", 920.0, "nominal rolling-circle diameter", 400.0, 1400.0),
        "start_wheels": Field(dict, "-", None, "profiles the wheels start from, by wheel, e.g. measured worn "
                              "wheels: {wheelset1_right = \"Car7216_0001r.whl\", ...} (wheelsets 1-4 front to "
                              "rear, right and left); the others start new (wheel, wheel_left). Limits and wear "
                              "are counted from the new profiles"),
        "start_diameters_mm": Field(dict, "mm", None, "measured rolling-circle diameters of start_wheels, by wheel "
                                    "(their radial wear is half the difference to wheel_diameter_mm); a start wheel "
                                    "without one is taken as it is (its own height at the measuring circle)"),
    },
    "contact": {
        "creep_model": Field(str, "-", "linear_saturated", "tread creep model (railwear.contact.creep."
                             "CREEP_MODELS): linear_saturated, Kalker's linear theory limited by friction; "
                             "polach, Polach's method with reduction factors and falling friction, "
                             "creep_parameters adhesion_reduction (k_A, 0 < k_A <= 1, default 1), "
                             "slip_reduction (k_S, 0 < k_S <= k_A, default 1), friction_ratio (A = mu_inf/mu0, "
                             "0 < A <= 1, default 1) and friction_decay (B [s/m], B >= 0, default 0; "
                             "mu = mu0 ((1 - A) exp(-B w) + A), w the slip velocity [m/s]); the defaults give "
                             "Polach 1999; fastsim, Kalker's simplified theory by the FASTSIM algorithm (parameters "
                             "longitudinal_elements, lateral_elements, elliptic_traction_bound)",
                             reference="Kalker 1990, Table E.3; Shen, Hedrick & Elkins, VSD 12 (1983); "
                             "Polach, VSD 33 Suppl. (1999) 728-739; Polach, Wear 258 (2005) 992-1000; "
                             "Kalker, VSD 11 (1982) 1-13 (FASTSIM)"),
        "creep_parameters": Field(dict, "-", None, "parameters of the creep model by name (each model declares its "
                                  "own, with defaults and units: railwear.contact.creep.CREEP_MODELS[name]"
                                  ".parameters)"),
        "normal_model": Field(str, "-", "kik_piotrowski", "normal contact model of the contact tables "
                              "(railwear.contact.layout.NORMAL_MODELS): hertz, one rigid contact point per region "
                              "with a Hertz ellipse (the seed's); kik_piotrowski, non-Hertzian patches by virtual "
                              "penetration, the load split between tread and flange by their common approach",
                              reference="Hertz 1882; Piotrowski & Kik, VSD 46 (2008) 27-48"),
    },
    "line": {
        "name": Field(str, "-", "line", "name of the line"),
        "source": Field(str, "-", None, "where the line data come from"),
        "file": Field(str, "-", None, "line CSV (kind,length_m,radius_m,cant_mm,speed_kmh,name; optional columns "
                      "rail_right, rail_left, or in curves rail_high, rail_low: the section's own rail profiles, a "
                      "built-in name or a file relative to the CSV, empty for [profiles] rail / rail_left)"),
        "sections": Field(list, "-", None, "list of sections {kind, length_m, radius_m, cant_mm, speed_kmh, name}; "
                          "a section may name its own rails: rail_right, rail_left, or in a curve rail_high (outer) "
                          "and rail_low (inner), each a built-in name or a file relative to the case; the rails do "
                          "not wear"),
    },
    "irregularity": {
        "name": Field(str, "-", None, "name of the irregularity description"),
        "source": Field(str, "-", None, "where the spectra or the measurement come from"),
        "alignment": Field(str, "-", "ore_b176", "alignment spectrum: ore_b176, fra or none"),
        "alignment_level": Field((str, int), "-", "low", "low/high (ORE B176) or track class 5/6 (FRA)"),
        "gauge": Field(str, "-", "ore_b176", "gauge spectrum: ore_b176 or none"),
        "gauge_level": Field(str, "-", "low", "low/high (ORE B176)"),
        "vertical": Field(str, "-", "ore_b176", "vertical-level spectrum: ore_b176 or none (the spatial vehicle "
                          "model's; the lateral model does not use it)"),
        "vertical_level": Field(str, "-", "low", "low/high (ORE B176)"),
        "cross_level": Field(str, "-", "ore_b176", "cross-level spectrum (the rails' height difference): ore_b176 "
                             "or none (the spatial model's)"),
        "cross_level_level": Field(str, "-", "low", "low/high (ORE B176)"),
        "wavelength_min_m": Field(float, "m", 3.0, "shortest wavelength", 0.5, 1000.0),
        "wavelength_max_m": Field(float, "m", 150.0, "longest wavelength", 1.0, 5000.0),
        "seed": Field(int, "-", 1, "seed of the random phases", 0, 2**31),
        "file": Field(str, "-", None, "measured irregularities CSV (distance_m,left_mm,right_mm, optionally "
                      "left_vertical_mm,right_vertical_mm positive downwards) instead"),
    },
    "simulation": {
        "start_m": Field(float, "m", 0.0, "car body distance at the start", 0.0, 1e7),
        "end_m": Field(float, "m", None, "car body distance at the end (default: line end)", 0.0, 1e7),
        "record_interval_s": Field(float, "s", 0.01, "time between recorded samples", 1e-4, 10.0),
        "integrator": Field(str, "-", "ros2", "integrator of simulate, mileage and optimize: ros2 (linearly "
                            "implicit Rosenbrock-W, creep damping in its Jacobian) or rk4 (explicit Runge-Kutta "
                            "at its stable step)",
                            reference="ROS2: Verwer, Spee, Blom, Hundsdorfer, SIAM J. Sci. Comput. 20 (1999)"),
    },
    "wear": {
        "law": Field(str, "-", "energy", "wear law: energy (the seed), usfd (Braghin et al. 2006) or archard "
                     "(wear map of Jendel 2002)"),
        "distribution": Field(str, "-", "strips", "how each patch's wear is laid on the profile: strips (each "
                              "strip of the patch its share of the frictional work, on its own width of wheel) or "
                              "ellipse (the seed: an ellipse around the contact point)"),
        "source": Field(str, "-", None, "where the wear law and its coefficients come from"),
        "parameters": Field(dict, "as named", None, "the wear law's parameters by name, in the units their names "
                            "state (default: the law's own); energy: {tread_coefficient_mg_per_Nm = 5.3e-3, "
                            "flange_coefficient_mg_per_Nm = 5.3e-3} (k_t, k_n); usfd: none; a design variable as "
                            "wear.parameters.NAME",
                            reference="energy law k: USFD mild regime, Braghin et al., Wear 261 (2006)"),
        "bin_width_mm": Field(float, "mm", 1.0, "width of the profile bins", 0.01, 5.0),
        "smoothing_mm": Field(float, "mm", 6.0, "standard deviation of the Gaussian smoothing of each stage's "
                              "removal along the surface (0: none)", 0.0, 10.0,
                              reference="Jendel, Wear 253 (2002); Enblom & Berg, Wear 258 (2005)"),
        "wear_step_mm": Field(float, "mm", 0.5, "largest removal depth on any wheel per stage", 0.01, 5.0),
        "rate_change_max": Field(float, "-", 2.0, "stage control: a stage after which the wheels' wear "
                                 "rates changed by more than this factor (their larger masses per pass summed "
                                 "over their smaller), or one wheel's more than 3-fold, is taken again with half "
                                 "its passes (0: stages of the wear step alone)", 0.0, 100.0,
                                 reference="step rejection: Hairer, Norsett & Wanner, Solving ODEs I (1993), "
                                 "sec. II.4"),
        "first_stage_fraction": Field(float, "-", 0.25, "the first stage's largest removal depth as a share of "
                                      "the wear step; the stages after it grow at most twofold each while "
                                      "rate_change_max is set (1: a whole step first)", 0.01, 1.0,
                                      reference="starting step size: Hairer, Norsett & Wanner, Solving ODEs I "
                                      "(1993), sec. II.4"),
        "flange_wear_step_mm": Field(float, "mm", None, "largest removal depth per stage on the flange (the "
                                     "bins beyond each new wheel's flange root), at most wear_step_mm "
                                     "(default: the wear step alone)", 0.01, 5.0,
                                     reference="explicit step bounded by the fastest component: Hairer & "
                                     "Wanner, Solving ODEs II (1996), sec. IV.1"),
        "max_stages": Field(int, "-", 80, "most stages kept before giving up", 1, 500),
        "section_length_max_m": Field(float, "m", None, "simulate at most this length of every straight and "
                                      "curve, wear weighted by length (default: the whole line)", 100.0, 1e5),
    },
    "limits": {
        "radial_tread_wear_mm": Field(float, "mm", 5.0, "radial tread wear limit, at the measuring circle (70 mm "
                                      "from the flange back)", 0.1, 50.0,
                                      reference="Szabo, Sostarics, Zobory (the seed), Fig. 7: 5 mm; measuring circle "
                                                "of EN 13715, where EN 15313 measures the wheel diameter"),
        "flange_thickness_min_mm": Field(float, "mm", 22.0, "flange thickness Sd minimum", 1.0, 50.0,
                                         reference="EBO Anlage 6 (wheel-set dimensions): Sd >= 22 mm"),
        "flange_height_max_mm": Field(float, "mm", 36.0, "flange height Sh maximum", 1.0, 80.0,
                                      reference="EBO Anlage 6: Sh <= 36 mm"),
        "qr_min_mm": Field(float, "mm", 6.5, "qR minimum", 0.1, 50.0, reference="EBO Anlage 6: qR >= 6.5 mm"),
        "hollow_depth_max_mm": Field(float, "mm", None, "hollow depth maximum (default: reported, not limited)",
                                     0.1, 50.0, reference="49 CFR 229.75(g): 5/16 in = 7.9 mm, locomotives in road "
                                                          "service (no European limit)"),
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
        "fd_step_max": Field(float, "-", 0.2, "a difference within the noise level is taken again over twice the "
                             "step, up to this fraction of the range", 1e-6, 0.5,
                             reference="Gill, Murray, Saunders & Wright, SIAM J. Sci. Stat. Comput. 4 (1983) "
                                       "310-321: the difference interval must lift the difference above the "
                                       "noise"),
        "initial_step": Field(float, "-", 0.25, "first step length, fraction of the ranges (normalised space)",
                              1e-4, 1.0),
        "min_step": Field(float, "-", 0.05, "stop when the step length falls below this fraction", 1e-7, 0.5),
        "max_step": Field(float, "-", 0.5, "largest step length, fraction of the ranges", 1e-4, 1.0),
        "noise_level": Field(float, "-", 0.07, "relative mileage changes up to this are noise: no gradient, "
                             "no accepted step (two to three times the measured rms scatter of ln(mileage))",
                             0.0, 1.0, reference="docs/optimize.md, 'The objective's noise': 3.0 % rms along "
                                                 "s_y at s_x = 1 kN/mm (tests/validation/"
                                                 "test_optimize_validation.py)"),
        "max_iterations": Field(int, "-", 8, "most gradient iterations", 1, 200),
        "max_evaluations": Field(int, "-", 40, "most mileage evaluations of the optimisation (map excluded)",
                                 1, 10000),
        "stability_margin": Field(float, "-", 1.1, "critical speed / line's maximum speed must be at least this",
                                  1.0, 5.0, reference="EN 14363:2016: running stability tested up to 1.1 x the "
                                                      "permissible speed"),
        "constraints": Field(dict, "as named", None, "running-safety bounds every design must keep, each the "
                             "largest over its mileage run's passes: max_Y_over_Q [-], max_track_shift_force_kN "
                             "[kN], max_wheel_unloading [-], e.g. {max_Y_over_Q = 0.8}; the critical-speed rule "
                             "(stability_margin) always applies",
                             reference="EN 14363:2016: Nadal's (Y/Q)2m <= 0.8, Prud'homme's (Sum Y)2m <= 10 + "
                                       "2 Q0 / 3 kN"),
        "map_points": Field(int, "-", 4, "grid points per design variable of the mileage map (0: no map)", 0, 25),
        "start_from_map": Field(bool, "-", True, "evaluate the map (with the start design) first and start the "
                                "method of gradients from its best feasible design; false: from the start design, "
                                "the map after it", reference="Kelley, Implicit Filtering, SIAM 2011: a noisy "
                                "objective sampled coarsely before fine differences"),
        "irregularity_seeds": Field(list, "-", None, "seeds of the irregularity realisations every design is "
                                    "evaluated on, e.g. [1, 2]: the objective is the geometric mean of their "
                                    "mileages, the design infeasible if one realisation is; none: the "
                                    "[irregularity] seed alone",
                                    reference="sample-average approximation with common random numbers: "
                                              "Shapiro, Dentcheva, Ruszczynski, Lectures on Stochastic "
                                              "Programming, SIAM 2009, ch. 5"),
        "wear_step_mm": Field(float, "mm", 1.0, "wear step of the evaluations (the mileage command: [wear])",
                              0.01, 5.0),
        "section_length_max_m": Field(float, "m", 200.0, "evaluations simulate at most this length of each "
                                      "straight and curve, weighted by length", 100.0, 1e5),
        "table_y_step_mm": Field(float, "mm", 0.2, "lateral step of the evaluations' contact tables", 0.01, 1.0),
        "table_psi_step_mrad": Field(float, "mrad", 10.0, "yaw step of the evaluations' contact tables",
                                     0.5, 30.0),
    },
}


#: The [optimize] keys that change an evaluation (the others steer the method, not the mileage).
EVALUATION_KEYS = ("stability_margin", "constraints", "wear_step_mm", "section_length_max_m", "table_y_step_mm",
                   "table_psi_step_mrad")

#: Keys that may name files (relative paths resolve against the case file's folder).
FILE_KEYS = (("line", "file"), ("irregularity", "file"), ("profiles", "wheel"), ("profiles", "wheel_left"),
             ("profiles", "rail"), ("profiles", "rail_left"))


_JSON_TYPES = {float: "number", int: "integer", str: "string", bool: "boolean", list: "array", dict: "object"}


def _kinds(spec: Field) -> tuple:
    return spec.kind if isinstance(spec.kind, tuple) else (spec.kind,)


def json_schema() -> dict:
    """`SCHEMA` as a JSON Schema (draft 2020-12): types, bounds, defaults, descriptions; units and
    references as ``x-unit`` and ``x-reference``."""
    sections = {}
    for section, fields in SCHEMA.items():
        properties = {}
        for key, spec in fields.items():
            types = [_JSON_TYPES[k] for k in _kinds(spec)]
            prop = {"type": types[0] if len(types) == 1 else types, "description": spec.description,
                    "x-unit": spec.unit}
            if spec.default is not None:
                prop["default"] = spec.default
            if spec.lo is not None:
                prop["minimum"], prop["maximum"] = spec.lo, spec.hi
            if spec.reference:
                prop["x-reference"] = spec.reference
            properties[key] = prop
        sections[section] = {"type": "object", "properties": properties, "additionalProperties": False,
                             "required": [k for k, spec in fields.items() if spec.required]}
    return {"$schema": "https://json-schema.org/draft/2020-12/schema", "title": "railwear case file",
            "type": "object", "properties": sections, "additionalProperties": False}


#: Keys of earlier versions and where their values go now.
MOVED_KEYS = {
    ("wear", "tread_coefficient_mg_per_Nm"): "[wear] parameters = {tread_coefficient_mg_per_Nm = ...}",
    ("wear", "flange_coefficient_mg_per_Nm"): "[wear] parameters = {flange_coefficient_mg_per_Nm = ...}",
}


def _did_you_mean(name: str, allowed, brackets: bool = False) -> str:
    close = get_close_matches(name, list(allowed), n=1)
    if close:
        return f"; did you mean [{close[0]}]?" if brackets else f"; did you mean {close[0]!r}?"
    return f"; allowed: {', '.join(allowed)}"


def _messages(error) -> list[str]:
    """One jsonschema error in the case's terms: [section] key = value, what is wrong, unit, bounds."""
    path = [str(p) for p in error.absolute_path]
    spec = SCHEMA.get(path[0], {}).get(path[1]) if len(path) >= 2 else None
    if error.validator == "additionalProperties":
        allowed = list(error.schema["properties"])
        unknown = [k for k in error.instance if k not in allowed]
        if not path:
            return [f"unknown section [{k}]" + _did_you_mean(k, allowed, brackets=True) for k in unknown]
        return [f"[{path[0]}] unknown key {k!r}" + (f"; it moved: {MOVED_KEYS[(path[0], k)]}"
                                                     if (path[0], k) in MOVED_KEYS else _did_you_mean(k, allowed))
                for k in unknown]
    if error.validator == "required":
        key = error.message.split("'")[1]
        field = SCHEMA[path[0]][key]
        return [f"[{path[0]}] {key} is missing ({field.description}, unit {field.unit})"]
    if len(path) == 1 and error.validator == "type":
        return [f"[{path[0]}] must be a table of keys, got {error.instance!r}"]
    if spec is not None and error.validator == "type" and len(path) == 2:
        names = " or ".join(k.__name__ for k in _kinds(spec))
        article = "an" if names[0] in "aeiou" else "a"
        return [f"[{path[0]}] {path[1]} = {error.instance!r}: must be {article} {names} ({spec.description}, "
                f"unit {spec.unit})"]
    if spec is not None and error.validator in ("minimum", "maximum"):
        return [f"[{path[0]}] {path[1]} = {error.instance!r} {spec.unit} is outside the allowed "
                f"{spec.lo:g}..{spec.hi:g} {spec.unit} ({spec.description})"]
    return [f"[{'.'.join(path)}] {error.message}"]


def _report(where: str, messages) -> ConfigError:
    """Every problem of ``where`` as one ConfigError, one line each."""
    return ConfigError(f"{where}: {len(messages)} problem(s):\n  - " + "\n  - ".join(messages))


def validate(raw: dict, where: str = "case") -> dict:
    """Check a parsed case against the JSON Schema of `SCHEMA` (jsonschema); returns it with defaults
    filled and numbers in their declared types. Every problem at once, as one ConfigError."""
    resolved, problems = _validated(raw)
    if problems:
        raise _report(where, [m for _, m in problems])
    return resolved


def _validated(raw: dict) -> tuple[dict, list]:
    """(resolved settings, [(section or None, message), ...])."""
    from jsonschema import Draft202012Validator

    errors = sorted(Draft202012Validator(json_schema()).iter_errors(raw),
                    key=lambda e: [str(p) for p in e.absolute_path])
    problems = [(str(e.absolute_path[0]) if e.absolute_path else None, m) for e in errors for m in _messages(e)]
    resolved: dict = {}
    for section, fields in SCHEMA.items():
        given = raw.get(section, {}) if isinstance(raw.get(section, {}), dict) else {}
        out = {}
        for key, spec in fields.items():
            value = copy.deepcopy(given[key]) if key in given else copy.deepcopy(spec.default)
            if _kinds(spec) == (float,) and isinstance(value, int) and not isinstance(value, bool):
                value = float(value)
            if _kinds(spec) == (int,) and isinstance(value, float) and value.is_integer():
                value = int(value)
            out[key] = value
        resolved[section] = out
    if resolved["line"]["file"] is None and resolved["line"]["sections"] is None:
        problems.append(("line", "[line] needs either file = \"line.csv\" or sections = [...]"))
    return resolved, problems


def _checked(section: str, key: str, value) -> tuple[object, list[str]]:
    """One value against its key's schema: (the value in its declared type, [problem, ...])."""
    raw = {"line": {"file": "-"}}  # the cross-key check of [line] needs one of its two keys
    raw.setdefault(section, {})[key] = value
    resolved, problems = _validated(raw)
    return resolved[section][key], [m for _, m in problems]


def _check_value(section: str, key: str, value):
    """One value against its key's schema (for `Case.with_values`); returns it in the declared type."""
    value, problems = _checked(section, key, value)
    if problems:
        raise _report(f"{section}.{key}", problems)
    return value


#: Sections with a table of named numbers that ``section.TABLE.NAME`` may set, and that table's key
#: (vehicle: a float of `Vehicle`, SI units; wear: a parameter of the wear law, in the unit its name states;
#: contact: a parameter of the creep model, in the unit the model declares).
PARAMETER_TABLES = {"vehicle": "parameters", "wear": "parameters", "contact": "creep_parameters"}


def _is_parameter_key(key: str) -> bool:
    """True for a ``TABLE.NAME`` key that sets one entry of a section's parameter table."""
    return key.split(".", 1)[0] in set(PARAMETER_TABLES.values()) and "." in key


def _parameter_value(path: str, value) -> float:
    """A ``section.parameters.NAME`` value: a number (SI units for the vehicle, the named unit for wear)."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        unit = "SI units" if path.startswith("vehicle.") else "in the unit its name states"
        raise ConfigError(f"{path} = {value!r} must be a number ({unit})")
    return float(value)


def vehicle_parameter_names() -> list[str]:
    """The float parameters of `Vehicle` that ``[vehicle] parameters`` may set (SI units)."""
    from dataclasses import fields

    from railwear.vehicle.model import Vehicle

    return [f.name for f in fields(Vehicle) if f.type in ("float", float, "float | None")]


def _split_path(path: str, label: str | None = None) -> tuple[str, str]:
    """``"section.key"`` -> (section, key), with a "did you mean" for unknown ones; ``vehicle.parameters.NAME``
    -> ("vehicle", "parameters.NAME") for a numeric Vehicle parameter. Errors start with ``label`` (default:
    the path)."""
    label = label or repr(path)
    parts = str(path).split(".")
    if len(parts) == 3 and PARAMETER_TABLES.get(parts[0]) == parts[1]:
        if parts[0] == "vehicle":  # the wear law's parameter names depend on the law: checked when it is built
            names = vehicle_parameter_names()
            if parts[2] not in names:
                raise ConfigError(f"{label}: {parts[2]!r} is not a numeric Vehicle parameter"
                                  + _did_you_mean(parts[2], names))
        return parts[0], f"{parts[1]}.{parts[2]}"
    if len(parts) != 2:
        raise ConfigError(f"{label}: a case key path is section.key, e.g. vehicle.primary_lateral_stiffness_kN_per_mm")
    section, key = parts
    if section not in SCHEMA:
        close = get_close_matches(section, list(SCHEMA), n=1)
        raise ConfigError(f"{label}: unknown section {section!r}" + (f"; did you mean {close[0]!r}?" if close else
                                                                     f"; allowed: {', '.join(SCHEMA)}"))
    if key not in SCHEMA[section]:
        keys = list(SCHEMA[section])
        close = get_close_matches(key, keys, n=1)
        raise ConfigError(f"{label}: unknown key {key!r} in [{section}]" + (f"; did you mean {close[0]!r}?" if close
                                                                            else f"; allowed: {', '.join(keys)}"))
    return section, key


def _fits(value, kinds: tuple) -> bool:
    """Whether a parsed TOML value has one of the schema's ``kinds`` (an int is a float too, True is no int)."""
    if isinstance(value, bool):
        return bool in kinds
    if isinstance(value, int):
        return int in kinds or float in kinds
    if isinstance(value, float):
        return float in kinds or (int in kinds and value.is_integer())
    return isinstance(value, kinds)


def _typed(kinds: tuple, text: str):
    """A ``--set`` value in its key's type (``kinds``, the schema's): read as TOML (numbers, booleans,
    lists ``[...]``, tables ``{...}``, quoted strings); a string key takes the text itself when TOML reads
    another type, so that ``60E1`` (the number 600.0 in TOML) stays the rail's name. A value of the wrong
    type is returned as read, for the schema to report."""
    try:
        value = tomllib.loads(f"v = {text}")["v"]
    except tomllib.TOMLDecodeError:
        return text  # no TOML value: a string for a string key, a type error for the others
    return value if _fits(value, kinds) or str not in kinds else text


def _override(assignment: str) -> tuple[str, str, object]:
    """``--set SECTION.KEY=VALUE`` -> (section, key, value), the value typed and checked by the key's
    schema; a ConfigError names the option."""
    label = f"--set {assignment}"
    if "=" not in assignment:
        raise ConfigError(f"{label}: use section.key=value, e.g. vehicle.primary_lateral_stiffness_kN_per_mm=3")
    path, text = (part.strip() for part in assignment.split("=", 1))
    section, key = _split_path(path, label)
    if _is_parameter_key(key):
        try:
            return section, key, _parameter_value(path, _typed((float,), text))
        except ConfigError as exc:
            raise ConfigError(f"{label}: {exc}") from None
    value, problems = _checked(section, key, _typed(_kinds(SCHEMA[section][key]), text))
    if problems:
        raise ConfigError(f"{label}: " + "; ".join(problems))
    return section, key, value


@dataclass
class Case:
    """A validated case: the resolved settings (engineering units as in the file) and its folder."""

    settings: dict
    folder: Path
    path: Path | None = None

    @classmethod
    def load(cls, path_or_name, overrides=()) -> "Case":
        """Read a case file, or the packaged case ``"default"``; apply ``section.key=value`` overrides
        (``--set``: each typed by its key's schema, its problems named after the option)."""
        text = str(path_or_name)
        if text == "default":
            path, where = data.path("cases/default.toml"), "the packaged default case"
        else:
            path, where = Path(text), text
            if not path.is_file():
                raise ConfigError(f"case file {text!r} not found (give a .toml file or 'default')")
        try:
            raw = tomllib.loads(path.read_text(encoding="utf-8"))
        except tomllib.TOMLDecodeError as exc:
            raise ConfigError(f"{where}: not valid TOML: {exc}") from None
        problems, labels = [], {}
        for assignment in overrides:
            try:
                section, key, value = _override(assignment)
            except ConfigError as exc:
                problems.append((None, str(exc)))
                continue
            table = raw.setdefault(section, {})
            if not isinstance(table, dict):
                continue  # the file's [section] is no table: the schema says so
            if _is_parameter_key(key):
                name, entry = key.split(".", 1)
                given = table.get(name)
                table[name] = dict(given if isinstance(given, dict) else {}, **{entry: value})
            else:
                table[key] = value
            labels[f"{section}.{key}"] = f"--set {assignment}"
        settings, schema_problems = _validated(raw)
        # files named relative to the case resolve against its folder; the resolved case keeps them
        # absolute so that it re-runs from any results folder
        for section, key in FILE_KEYS:
            value = settings[section][key]
            if isinstance(value, str) and value and (path.parent / value).is_file():
                settings[section][key] = str((path.parent / value).resolve())
        from railwear.track.line import RAIL_COLUMNS

        for record in settings["line"]["sections"] if isinstance(settings["line"]["sections"], list) else ():
            for key in RAIL_COLUMNS if isinstance(record, dict) else ():
                value = record.get(key)
                if isinstance(value, str) and value and (path.parent / value).is_file():
                    record[key] = str((path.parent / value).resolve())
        starts = settings["profiles"]["start_wheels"]
        if isinstance(starts, dict):
            settings["profiles"]["start_wheels"] = {
                wheel: str((path.parent / value).resolve()) if isinstance(value, str) and (path.parent / value).is_file()
                else value for wheel, value in starts.items()}
        case = cls(settings, path.parent, path)
        case.check(where, problems + schema_problems, labels)
        return case

    def check(self, where: str = "case", problems=(), labels=None) -> None:
        """Build what the case names (vehicle, profiles, line, irregularity, wear law, limits, the
        simulated stretch, the stability scan, the design variables) and report every part that cannot be
        built, with the schema's ``problems`` ([(section or None, message), ...]), at once: a typo in a
        key, a string for a number, a missing profile file, a negative section length, a speed range
        upside down. Parts whose section (or a section they need) already has a problem are not built
        (their errors would only repeat it). ``labels`` ({"section.key": "--set ..."}) name where a
        value came from."""
        from railwear.profiles import load_profile

        labels = labels or {}
        messages = [m for _, m in problems]
        broken = {section for section, _ in problems if section}
        for key in ("wheel", "wheel_left", "rail", "rail_left"):  # each file on its own, whatever else is wrong
            name = self.settings["profiles"].get(key)
            if isinstance(name, str):
                try:
                    load_profile(self._file(name), kind="rail" if key.startswith("rail") else "wheel")
                except RailwearError as exc:
                    label = labels.get(f"profiles.{key}")
                    messages.append((f"{label}: " if label else "") + f"[profiles] {key}: {exc}")
                    broken.add("profiles")
        parts = (("vehicle", self.vehicle, ()), ("profiles", self.pair, ()), ("line", self.line, ()),
                 ("irregularity", self._irregularity_source, ()), ("wear", self.wear_law, ()),
                 ("limits", self.limits, ()), ("simulation", self.integrator, ()),
                 ("contact", self.creep_model, ()), ("contact", self.normal_model, ()),
                 ("profiles", self.start_wheels, ()),
                 ("simulation", self._simulated_stretch, ("line",)), ("stability", self._stability_speeds, ()),
                 ("optimize", self.design_variables, ()))
        for section, build, needs in parts:
            if section in broken or broken.intersection(needs):
                continue
            try:
                build()
            except RailwearError as exc:
                text = str(exc)
                messages.append(text if text.startswith(f"[{section}]") else f"[{section}] {text}")
                broken.add(section)
        if messages:
            raise _report(where, messages)

    def integrator(self) -> str:
        """The [simulation] integrator, checked against the known ones."""
        from railwear.dynamics.simulation import check_method

        return check_method(self.settings["simulation"]["integrator"], field="integrator")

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
                                      v["primary_lateral_stiffness_kN_per_mm"] * 1e6, model=v["model"])
        track = TrackParameters(v["track_mass_kg"], v["track_stiffness_MN_per_m"] * 1e6, v["track_damping_kNs_per_m"] * 1e3)
        vehicle = replace(vehicle, friction_coefficient=v["friction_coefficient"],
                          flange_friction_coefficient=v["flange_friction_coefficient"], track=track)
        extra = v.get("parameters") or {}
        allowed = vehicle_parameter_names()
        for name, value in extra.items():
            if name not in allowed:
                raise ConfigError(f"[vehicle] parameters: {name!r} is not a numeric Vehicle parameter"
                                  + _did_you_mean(name, allowed))
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise ConfigError(f"[vehicle] parameters: {name} = {value!r} must be a number (SI units)")
        return replace(vehicle, **{name: float(value) for name, value in extra.items()})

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

    def start_wheels(self):
        """The 8 start profiles (WHEEL_NAMES order) named by [profiles] start_wheels, the others new; None
        when no start wheel is named.

        A start wheel with a diameter in start_diameters_mm is placed in the new wheel's frame: its height
        at the measuring circle becomes its radial wear, (wheel_diameter_mm - diameter) / 2. One without
        a diameter keeps its own heights (a profile written by railwear's wear loop is already in that
        frame; a measured one then starts with no radial wear)."""
        from railwear.mileage.prediction import WHEEL_KEYS
        from railwear.profiles import load_profile

        p = self.settings["profiles"]
        files, diameters = p["start_wheels"] or {}, p["start_diameters_mm"] or {}
        if not files:
            if diameters:
                raise ConfigError("[profiles] start_diameters_mm names wheels but start_wheels names none")
            return None
        keys = list(WHEEL_KEYS)
        for label, table in (("start_wheels", files), ("start_diameters_mm", diameters)):
            for key in table:
                if key not in keys:
                    raise ConfigError(f"[profiles] {label}: {key!r} is not a wheel" + _did_you_mean(key, keys))
        for key in diameters:
            if key not in files:
                raise ConfigError(f"[profiles] start_diameters_mm: {key} has a diameter but no start_wheels profile")
        pair = self.pair()
        new = [pair.wheel_right, pair.wheel_left] * 4
        wheels = []
        for key, reference in zip(keys, new):
            if key not in files:
                wheels.append(reference)
                continue
            if not isinstance(files[key], str):
                raise ConfigError(f"[profiles] start_wheels: {key} = {files[key]!r} must be a profile name or file")
            wheel = load_profile(self._file(files[key]), kind="wheel")
            if key in diameters:
                diameter = diameters[key]
                if isinstance(diameter, bool) or not isinstance(diameter, (int, float)) or not 400.0 <= diameter <= 1400.0:
                    raise ConfigError(f"[profiles] start_diameters_mm: {key} = {diameter!r} must be a number in "
                                      "400 .. 1400 mm")
                radial_wear = (p["wheel_diameter_mm"] - diameter) * 0.5e-3
                if radial_wear < 0:
                    raise ConfigError(f"[profiles] start_diameters_mm: {key} = {diameter:g} mm is larger than the new "
                                      f"wheel_diameter_mm = {p['wheel_diameter_mm']:g} mm")
                wheel = wheel.shifted(dz=radial_wear - float(wheel.height(0.0)))
            wheels.append(wheel)
        return wheels

    def line(self):
        from railwear.track.line import Line

        ln = self.settings["line"]
        if ln["file"]:
            return Line.from_csv(self._file(ln["file"]), name=ln["name"])
        if not all(isinstance(r, dict) for r in ln["sections"]):
            raise ConfigError("[line] sections must be a list of tables {kind = ..., length_m = ..., ...}")
        records = [{"radius_m": None, "cant_mm": None, **r} for r in ln["sections"]]  # straights omit them
        return Line.from_records(records, name=ln["name"], source=ln["source"] or str(self.path), folder=self.folder)

    def _line_rail_files(self) -> list:
        """The rail profile files that the line's sections name (none for a line that cannot be built)."""
        try:
            return self.line().rail_files()
        except RailwearError:
            return []

    def _irregularity_source(self):
        """The measured irregularities, the `IrregularitySpec` to synthesise, or None (ideal track)."""
        from railwear.track.irregularity import Irregularity, IrregularitySpec

        i = self.settings["irregularity"]
        if i["file"]:
            return Irregularity.from_csv(self._file(i["file"]))
        if all(i[key] == "none" for key in ("alignment", "gauge", "vertical", "cross_level")):
            return None
        return IrregularitySpec(alignment=i["alignment"], alignment_level=i["alignment_level"], gauge=i["gauge"],
                                gauge_level=i["gauge_level"], vertical=i["vertical"],
                                vertical_level=i["vertical_level"], cross_level=i["cross_level"],
                                cross_level_level=i["cross_level_level"],
                                wavelength_band=(i["wavelength_min_m"], i["wavelength_max_m"]), seed=i["seed"])

    def irregularity(self, length: float):
        """The [irregularity] over ``length`` [m]: measured, synthesised from its seed, or None."""
        from railwear.track.irregularity import IrregularitySpec, synthesize

        source = self._irregularity_source()
        return synthesize(source, length) if isinstance(source, IrregularitySpec) else source

    def wear_law(self):
        """The [wear] law with its [wear] parameters."""
        from railwear.wear.laws import wear_law

        w = self.settings["wear"]
        return wear_law(w["law"], **(w["parameters"] or {}))

    def normal_model(self) -> str:
        """The [contact] normal contact model, checked against the registered ones."""
        from railwear.contact.table import check_normal_model

        return check_normal_model(self.settings["contact"]["normal_model"])

    def creep_model(self):
        """The [contact] creep model, checked against the registered ones: its name, or the model bound to
        the [contact] creep_parameters where some are given."""
        from railwear.contact.creep import creep_model

        contact = self.settings["contact"]
        model = creep_model(contact["creep_model"], field="creep_model")
        given = contact.get("creep_parameters") or {}
        return model.with_parameters(**given) if given else model.name

    def limits(self):
        from railwear.mileage.limits import WearLimits

        lim = self.settings["limits"]
        hollow = lim.get("hollow_depth_max_mm")
        return WearLimits(lim["radial_tread_wear_mm"] * 1e-3, lim["flange_thickness_min_mm"] * 1e-3,
                          lim["flange_height_max_mm"] * 1e-3, lim["qr_min_mm"] * 1e-3,
                          None if hollow is None else hollow * 1e-3)

    def with_values(self, values: dict) -> "Case":
        """A copy with ``{"section.key": value}`` set, each checked against the schema (type, bounds)."""
        settings = copy.deepcopy(self.settings)
        for path, value in values.items():
            section, key = _split_path(path)
            if _is_parameter_key(key):
                name, entry = key.split(".", 1)
                settings[section][name] = dict(settings[section][name] or {}, **{entry: _parameter_value(path, value)})
            else:
                settings[section][key] = _check_value(section, key, value)
        return Case(settings, self.folder, self.path)

    # ------------------------------------------------------------------ studies
    def _simulated_stretch(self, line=None) -> tuple[float, float | None]:
        """[simulation] start_m, end_m [m], checked against each other and the end of ``line`` (default
        the case's)."""
        sim = self.settings["simulation"]
        start, end = sim["start_m"], sim["end_m"]
        if end is not None and not end > start:
            raise ConfigError(f"[simulation] end_m = {end:g} m must lie beyond start_m = {start:g} m")
        if end is None and not (length := (line or self.line()).length) > start:
            raise ConfigError(f"[simulation] start_m = {start:g} m must lie before the line's end at {length:g} m "
                              "(where the simulation ends without end_m)")
        return start, end

    def simulation(self):
        """The case's `Simulation`: its vehicle and pair along its line over the [simulation] stretch."""
        from railwear.dynamics.simulation import Simulation

        line = self.line()
        start, end = self._simulated_stretch(line)
        return Simulation(vehicle=self.vehicle(), line=line, pair=self.pair(),
                          irregularity=self.irregularity(line.length), start=start, end=end,
                          record_interval=self.settings["simulation"]["record_interval_s"], method=self.integrator(),
                          creep_model=self.creep_model(), normal_model=self.normal_model())

    def _stability_speeds(self):
        """The [stability] scan's speeds [m/s]: at least two, increasing."""
        import numpy as np

        st = self.settings["stability"]
        low, high, step = st["speed_min_kmh"], st["speed_max_kmh"], st["speed_step_kmh"]
        if not high > low:
            raise ConfigError(f"[stability] speed_max_kmh = {high:g} km/h must exceed speed_min_kmh = {low:g} km/h")
        speeds = np.arange(low, high + 1e-9, step)
        if speeds.size < 2:
            raise ConfigError(f"[stability] speed_step_kmh = {step:g} km/h leaves one speed in {low:g}..{high:g} km/h; "
                              "the scan needs two at least")
        return speeds / 3.6

    def stability(self, *, kick_check: bool | None = None):
        """The case's `StabilityAnalysis`: the [stability] scan on straight track, stable or not up to the
        line's highest speed; ``kick_check`` (default [stability] kick_check) adds the non-linear kick runs.
        The straight track has the rails of the line's straights: [profiles] rail / rail_left, or the
        straights' own where they all name the same (ConfigError where they run on several sets); the
        curves' rails do not enter a scan on straight track."""
        from railwear.dynamics.stability import StabilityAnalysis

        st = self.settings["stability"]
        line = self.line()
        line_speed = float(max(span.section.speed for span in line.spans()))
        return StabilityAnalysis(vehicle=self.vehicle(), pair=_straight_track_pair(line, self.pair()),
                                 method=self.integrator(),
                                 creep_model=self.creep_model(), normal_model=self.normal_model(),
                                 speeds=tuple(self._stability_speeds()), amplitude=st["amplitude_mm"] * 1e-3,
                                 reference_speed=line_speed,
                                 kick_check=st["kick_check"] if kick_check is None else kick_check)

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
                                 method=self.integrator(), creep_model=self.creep_model(),
                                 normal_model=self.normal_model(), start_wheels=self.start_wheels(),
                                 wear_distribution=w["distribution"], smoothing_length=w["smoothing_mm"] * 1e-3,
                                 rate_change_max=w["rate_change_max"] or None,
                                 first_stage_fraction=w["first_stage_fraction"],
                                 flange_wear_step=None if w["flange_wear_step_mm"] is None else
                                 w["flange_wear_step_mm"] * 1e-3, **extra)

    def design_variables(self) -> list:
        """The [optimize] variables as `railwear.optimize.study.DesignVariable`: known numeric keys,
        bounds inside the schema's."""
        from types import SimpleNamespace

        from railwear.optimize.gradient import check_bounds
        from railwear.optimize.study import DesignVariable

        o = self.settings["optimize"]
        paths = o["variables"]
        if not paths or not all(isinstance(p, str) for p in paths):
            raise ConfigError(f"[optimize] variables = {paths!r}: give a list of case keys, e.g. "
                              "[\"vehicle.primary_longitudinal_stiffness_kN_per_mm\"]")
        if len(set(paths)) != len(paths):
            raise ConfigError(f"[optimize] variables = {paths!r} names a key twice")
        specs = []
        for path in paths:
            section, key = _split_path(path)
            if _is_parameter_key(key):  # a Vehicle parameter in SI, a wear-law or creep parameter: no schema bounds
                specs.append(SimpleNamespace(kind=float, unit="SI" if section == "vehicle" else "as named",
                                             lo=None, hi=None))
                continue
            spec = SCHEMA[section][key]
            if spec.kind is not float:
                raise ConfigError(f"[optimize] variable {path!r} is not a number key ({spec.description})")
            specs.append(spec)
        for label in ("lower", "upper", "start"):
            if not isinstance(o[label], list) or not all(isinstance(v, (int, float)) and not isinstance(v, bool)
                                                         for v in o[label]):
                raise ConfigError(f"[optimize] {label} = {o[label]!r} must be a list of numbers (one per variable)")
        lower, upper, start = check_bounds(paths, o["lower"], o["upper"], o["start"])
        out = []
        for i, (path, spec) in enumerate(zip(paths, specs)):
            if spec.lo is not None and (lower[i] < spec.lo or upper[i] > spec.hi):
                raise ConfigError(f"[optimize] bounds {lower[i]:g}..{upper[i]:g} {spec.unit} of {path!r} leave the "
                                  f"key's allowed range {spec.lo:g}..{spec.hi:g} {spec.unit}")
            out.append(DesignVariable(path, float(lower[i]), float(upper[i]), float(start[i]), spec.unit))
        return out

    def evaluation_key(self) -> str:
        """Hash of what decides one evaluation of the optimisation: the settings (names, sources, the
        simulated stretch and the method's own [optimize] keys left out) with the contents of the files
        they name, the fidelity and the railwear version."""
        import hashlib
        import json

        from railwear import __version__

        settings = json.loads(json.dumps(self.settings))
        for section, key in FILE_KEYS:
            value = settings[section].get(key)
            if value and Path(value).is_file():
                settings[section][key] = "sha1:" + hashlib.sha1(Path(value).read_bytes()).hexdigest()
        for wheel, value in (settings["profiles"].get("start_wheels") or {}).items():
            if isinstance(value, str) and Path(value).is_file():
                settings["profiles"]["start_wheels"][wheel] = "sha1:" + hashlib.sha1(Path(value).read_bytes()).hexdigest()
        rails = self._line_rail_files()  # the rail files a line names; none: the key is what it always was
        if rails:
            settings["line"]["rail_files"] = ["sha1:" + hashlib.sha1(p.read_bytes()).hexdigest() for p in rails]
        settings["case"] = {}  # names and sources do not change the result (the vehicle's name picks its data)
        for section, values in settings.items():
            for key in ("source",) + (("name",) if section in ("profiles", "line", "irregularity") else ()):
                values.pop(key, None)
        settings["simulation"] = {"integrator": settings["simulation"]["integrator"]}  # the time-history settings neither
        settings["optimize"] = {k: settings["optimize"][k] for k in EVALUATION_KEYS}  # the method's own keys neither
        text = json.dumps({"settings": settings, "railwear": __version__, "fidelity": "optimize"}, sort_keys=True)
        return hashlib.sha256(text.encode()).hexdigest()[:24]

    def calibration(self, measured: dict, distance: float, *, fit: str = "coefficients", workers=None,
                    progress=None):
        """The case's `WearCalibration` against ``measured`` worn wheels ({wheel key: profile name or file},
        keys as in [profiles] start_wheels) after ``distance`` [m]: ``fit="coefficients"`` fits each of the
        [wear] law's parameters, ``fit="factor"`` one factor on all of them. Each prediction is the case's
        mileage prediction run to ``distance`` whatever the wear limits."""
        from dataclasses import replace

        from railwear.mileage.calibration import WearCalibration
        from railwear.mileage.limits import WearLimits
        from railwear.mileage.prediction import WHEEL_KEYS
        from railwear.profiles import load_profile
        from railwear.wear.laws import wear_law

        if fit not in ("coefficients", "factor"):
            raise ConfigError(f"fit={fit!r} is not allowed; use 'coefficients' or 'factor'")
        keys = list(WHEEL_KEYS)
        profiles = {}
        for key, name in measured.items():
            if key not in keys:
                raise ConfigError(f"measured wheel {key!r} is not a wheel" + _did_you_mean(key, keys))
            profiles[keys.index(key)] = load_profile(self._file(str(name)), kind="wheel")
        w = self.settings["wear"]
        law = self.wear_law()
        base = dict(law.parameters)
        if not base:
            raise ConfigError(f"wear law {law.name!r} has no parameters to calibrate")
        names = list(base) if fit == "coefficients" else ["factor"]
        start = [base[n] for n in names] if fit == "coefficients" else [1.0]
        # run to the distance whatever the limits (the measured wheels ran it)
        prediction = replace(self.mileage_prediction(workers=workers), distance_max=float(distance),
                             limits=WearLimits(0.099, 1e-6, 0.099, 1e-6))

        def predict(values):
            parameters = dict(zip(names, values)) if fit == "coefficients" else {k: v * values[0] for k, v in base.items()}
            return replace(prediction, wear_law=wear_law(w["law"], **parameters)).run().profiles[-1]

        pair = prediction.pair
        return WearCalibration(predict, [pair.wheel_right, pair.wheel_left] * 4,
                               [pair.flange_split_right, pair.flange_split_left] * 4, profiles, names, start,
                               float(distance), progress=progress, wheel_names=keys)

    def optimization(self, *, executor=None, folder=None, cache=None, progress=None):
        """The case's `StiffnessOptimization` over its [optimize] design variables (see there for the
        arguments)."""
        from railwear.optimize.study import StiffnessOptimization

        return StiffnessOptimization(self, executor=executor, folder=folder, cache=cache, progress=progress)

    def input_files(self) -> dict:
        """The input files the case names that exist, as {"section.key": Path}."""
        files = {}
        for section, key in FILE_KEYS:
            value = self.settings[section].get(key)
            if value and Path(value).is_file():
                files[f"{section}.{key}"] = Path(value)
        for wheel, value in (self.settings["profiles"].get("start_wheels") or {}).items():
            if isinstance(value, str) and Path(value).is_file():
                files[f"profiles.start_wheels.{wheel}"] = Path(value)
        for number, rail in enumerate(self._line_rail_files(), start=1):
            files[f"line.rails.{number}"] = rail
        return files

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


def _straight_track_pair(line, pair):
    """The pair on the rails of the line's straights, for the stability scan on straight track: ``pair``
    where every straight runs on its rails; the pair on the straights' own rails where they all share one
    set; a ConfigError where the straights run on several (the scan has one straight track)."""
    from dataclasses import replace

    from railwear.track.line import same_points

    sets = []  # [(right, left, [section labels])]
    for span in line.spans():
        if span.section.kind != "straight":
            continue
        right, left = span.section.rail_right or pair.rail_right, span.section.rail_left or pair.rail_left
        for r, lft, labels in sets:
            if same_points(r, right) and same_points(lft, left):
                labels.append(span.section.label)
                break
        else:
            sets.append((right, left, [span.section.label]))
    if len(sets) > 1:
        listed = "; ".join(f"{r.name} / {lft.name} on {', '.join(labels[:3])}" + (" ..." if len(labels) > 3 else "")
                           for r, lft, labels in sets)
        raise ConfigError(f"[line] the straights run on {len(sets)} sets of rails (right / left: {listed}); the "
                          "stability scan runs on one straight track: give every straight the same rails, or scan "
                          "each set on its own with [profiles] rail and rail_left")
    if not sets or (same_points(sets[0][0], pair.rail_right) and same_points(sets[0][1], pair.rail_left)):
        return pair
    return replace(pair, rail_right=sets[0][0], rail_left=sets[0][1])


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


# --------------------------------------------------------------------------- documentation from the schema

def _bounds(spec: Field) -> str:
    return "" if spec.lo is None else f"{spec.lo:g} .. {spec.hi:g}"


def schema_markdown() -> str:
    """The case-file reference as Markdown tables, one per section (docs/case-reference.md)."""
    lines = ["# Case file reference", "",
             "Generated from `railwear.io.case.SCHEMA` by `railwear schema --markdown`; do not edit by hand.",
             "Engineering units appear only in key names that say so; everything is converted to SI inside.",
             "Relative file paths resolve against the case file's folder.", ""]
    for section, fields in SCHEMA.items():
        lines += [f"## [{section}]", "", "| key | type | unit | default | allowed | description | reference |",
                  "|---|---|---|---|---|---|---|"]
        for key, spec in fields.items():
            kinds = " or ".join(k.__name__ for k in _kinds(spec))
            default = "(required)" if spec.required else ("-" if spec.default is None else f"`{_toml_value(spec.default)}`")
            lines.append(f"| `{key}` | {kinds} | {spec.unit} | {default} | {_bounds(spec)} | {spec.description} | "
                         f"{spec.reference} |")
        lines.append("")
    return "\n".join(lines)


def commented_case(settings: dict, header: str) -> str:
    """A case file with every key and, above it, its meaning, unit, bounds and reference as comments."""
    lines = [f"# {line}" if line else "#" for line in header.splitlines()] + [""]
    for section, fields in SCHEMA.items():
        lines.append(f"[{section}]")
        for key, spec in fields.items():
            note = f"{spec.description} [{spec.unit}]"
            if spec.lo is not None:
                note += f", allowed {_bounds(spec)}"
            if spec.reference:
                note += f"; {spec.reference}"
            lines.append(f"# {note}")
            value = settings[section].get(key)
            lines.append(f"# {key} = (not set)" if value is None else f"{key} = {_toml_value(value)}")
        lines.append("")
    return "\n".join(lines)
