"""`StiffnessOptimization`: the design of maximum mileage on a case's line, with running stability.

One evaluation of a design (`evaluate_design`, run in a worker):

1. the case with the design's values set (any numeric case key, e.g. the axlebox-guidance stiffnesses
   ``vehicle.primary_longitudinal_stiffness_kN_per_mm``);
2. running stability: the critical speed of the linearised vehicle on straight track, the case's
   `StabilityAnalysis` (``case.stability()``, railwear.dynamics.stability); the design is feasible if
   the critical speed is at least ``stability_margin`` times the line's highest speed (default 1.1:
   EN 14363:2016 tests running stability up to 1.1 times the permissible speed), or if no mode becomes
   unstable in the scanned range;
3. the mileage, the case's `MileagePrediction` (``case.mileage_prediction(fidelity="optimize")``,
   railwear.mileage.prediction) with the optimisation's fidelity: wear step, section length and table
   grid of [optimize] (cheaper than the mileage command's; docs/optimize.md compares them).
   The irregularity realisation is the case's, the same for every design (common random numbers), and
   the mileage is interpolated at the limit crossing, so that the objective is smooth in the design.
   With ``[optimize] irregularity_seeds`` a design is evaluated on each of those realisations, each an
   evaluation of its own, and its objective is the mean of their ln(mileage) (`combine_seeds`): the
   sample-average approximation of the expected ln(mileage), with the same realisations for every
   design (Shapiro, Dentcheva & Ruszczynski, Lectures on Stochastic Programming, SIAM 2009, ch. 5).
   An optimum of one realisation need not hold on another: on the default case seed 2's optimum lost
   16 % of the mileage under seed 1 (docs/optimize.md).

The objective of the method of gradients (railwear.optimize.gradient) is ln(mileage): its gradient is the
relative change of mileage, the same scale at 40 000 km and at 700 000 km. Every evaluation is stored in
the cache folder under a key hashed from the resolved inputs (``case.evaluation_key()``: settings with
the contents of the files they name, fidelity, railwear version): a study started again resumes without
repeating finished evaluations, and a design already computed (the start is also a point of the map) is
not computed again.

Order of the study (``[optimize] start_from_map``, default true): the map of ``map_points`` per variable
and the start design are evaluated first, as one batch, and the method of gradients starts from the best
feasible design among them. The mileage over the guidance stiffnesses spans two orders of magnitude, with
its scatter of several per cent (docs/optimize.md); a coarse sampling of a noisy objective before fine
differences is what implicit filtering does (Kelley, Implicit Filtering, SIAM 2011, ch. 1-2), and it
spares the method the many short steps it takes down a long slope from the start. The gain is still that
of the optimum over the start design. With ``start_from_map = false`` the method starts at the start
design and the map follows it (the seed's order, section 4).

The study asks its case for all of this (``case.design_variables()``, ``case.with_values``, the studies
and keys above) and imports nothing of railwear.io.case, so that the case builds the study
(``case.optimization()``) without an import circle.
"""

from __future__ import annotations

import json
import math
import os
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from railwear.errors import ConfigError, RailwearError
from railwear.io.results import Column, Result, Table
from railwear.optimize.gradient import infeasible_start, maximize

#: Short names of the seed's two design variables in summaries.
SHORT_NAMES = {"vehicle.primary_longitudinal_stiffness_kN_per_mm": "s_x_kN_per_mm",
               "vehicle.primary_lateral_stiffness_kN_per_mm": "s_y_kN_per_mm"}


@dataclass(frozen=True)
class DesignVariable:
    """A numeric case key varied by the optimisation, with its bounds and start (in the key's unit)."""

    path: str
    lower: float
    upper: float
    start: float
    unit: str

    @property
    def short_name(self) -> str:
        return SHORT_NAMES.get(self.path, self.path.replace(".", "_"))


def _rounded(value: float) -> float:
    """Design values to 9 significant digits, so that the same point reached by two routes is one key."""
    return float(f"{value:.9g}")


# --------------------------------------------------------------------------- constraints

#: The running-safety quantities an ``[optimize] constraints`` bound may name: each the largest over the
#: passes of a design's mileage run (`railwear.mileage.prediction.stage_safety`), bounded from above.
CONSTRAINT_QUANTITIES = {"max_Y_over_Q": "-", "max_track_shift_force_kN": "kN", "max_wheel_unloading": "-"}


def check_constraints(constraints) -> dict:
    """The ``[optimize] constraints`` table checked: {quantity: bound}, each quantity one of
    `CONSTRAINT_QUANTITIES` and each bound a finite number > 0. ConfigError naming the key otherwise."""
    from difflib import get_close_matches

    constraints = constraints or {}
    if not isinstance(constraints, dict):
        raise ConfigError(f"optimize.constraints={constraints!r} must be a table of quantity = bound, e.g. "
                          "{max_Y_over_Q = 0.8}")
    for name, bound in constraints.items():
        if name not in CONSTRAINT_QUANTITIES:
            close = get_close_matches(name, list(CONSTRAINT_QUANTITIES), n=1)
            raise ConfigError(f"optimize.constraints.{name}: unknown quantity" +
                              (f"; did you mean {close[0]!r}?" if close else "") +
                              f" (allowed: {', '.join(CONSTRAINT_QUANTITIES)})")
        if isinstance(bound, bool) or not isinstance(bound, (int, float)) or not np.isfinite(bound) or bound <= 0:
            raise ConfigError(f"optimize.constraints.{name}={bound!r} must be a number > 0 "
                              f"[{CONSTRAINT_QUANTITIES[name]}]")
    return {name: float(bound) for name, bound in constraints.items()}


def run_safety(result) -> dict:
    """The largest of each running-safety quantity over a mileage run's passes (None where none was kept)."""
    out = {}
    for name in CONSTRAINT_QUANTITIES:
        values = [s[name] for s in result.safety_per_stage if s and s.get(name) is not None]
        out[name] = max(values) if values else None
    return out


def constraint_report(record: dict, constraints: dict) -> list:
    """Every constraint of a design: the critical-speed rule and each running-safety bound, with the value
    and whether it holds."""
    rows = [{"quantity": "critical_speed_kmh", "bound": record.get("required_critical_speed_kmh"), "kind": "minimum",
             "value": record.get("critical_speed_kmh"), "holds": bool(record.get("stable"))}]
    safety = record.get("running_safety") or {}
    for name, bound in constraints.items():
        value = safety.get(name)
        rows.append({"quantity": name, "bound": bound, "kind": "maximum", "value": value,
                     "holds": value is not None and value <= bound})
    return rows


# --------------------------------------------------------------------------- irregularity seeds

#: Most irregularity realisations a design may be evaluated on (each costs one mileage prediction).
MAX_IRREGULARITY_SEEDS = 20


def check_irregularity_seeds(seeds, irregularity: dict) -> list[int] | None:
    """``[optimize] irregularity_seeds`` checked against the case's ``[irregularity]`` settings: None, or a
    list of 1 to `MAX_IRREGULARITY_SEEDS` distinct integers 0 .. 2**31 for an irregularity that is
    synthesised from a seed (not measured, not ideal track). ConfigError naming the key otherwise."""
    if seeds is None:
        return None
    key = "optimize.irregularity_seeds"
    if (not isinstance(seeds, list) or not 1 <= len(seeds) <= MAX_IRREGULARITY_SEEDS
            or any(isinstance(v, bool) or not isinstance(v, int) or not 0 <= v <= 2**31 for v in seeds)):
        raise ConfigError(f"{key}={seeds!r} must be a list of 1 to {MAX_IRREGULARITY_SEEDS} integer seeds "
                          f"0..{2**31}, e.g. [1, 2]")
    if len(set(seeds)) != len(seeds):
        raise ConfigError(f"{key}={seeds!r} names a seed twice: give each realisation once")
    if irregularity.get("file"):
        raise ConfigError(f"{key}={seeds!r} needs synthesised irregularities, but irregularity.file = "
                          f"{irregularity['file']!r} is a measurement: leave out irregularity_seeds")
    if all(irregularity.get(k) == "none" for k in ("alignment", "gauge", "vertical", "cross_level")):
        raise ConfigError(f"{key}={seeds!r} needs synthesised irregularities, but every [irregularity] "
                          "spectrum is none (ideal track): leave out irregularity_seeds")
    return [int(v) for v in seeds]


def combine_seeds(records: list[dict], seeds: list[int], values: dict) -> dict:
    """One design's record from its records on each irregularity seed (`evaluate_design`, in the order
    of ``seeds``).

    The mileage [km] is the geometric mean of the seeds' mileages, so that ln(mileage), the method's
    objective, is their mean; the design is feasible only if it is on every seed. The stability is
    the same on every seed (the linearised vehicle on ideal straight track). The running-safety maxima
    are the largest over the seeds. The limit, the wheel and the stage curves (Fig. 7) are those of the
    seed with the lowest mileage, named in ``shown_seed``; ``seeds`` lists every seed's own result."""
    first = records[0]
    mileages = [r.get("mileage_km") for r in records]
    feasible = all(r["feasible"] for r in records)
    complete = all(m is not None and m > 0 for m in mileages)
    shown = min(range(len(records)), key=lambda k: (mileages[k] is not None, mileages[k] or 0.0))
    safety = {}
    for name in CONSTRAINT_QUANTITIES:
        found = [(r.get("running_safety") or {}).get(name) for r in records]
        found = [v for v in found if v is not None]
        safety[name] = max(found) if found else None
    record = {key: first.get(key) for key in ("host", "pid", "workers", "critical_speed_kmh",
                                              "required_critical_speed_kmh", "line_speed_max_kmh",
                                              "least_damping_ratio", "stable", "constraints")}
    record.update({
        "key": "seeds-" + "-".join(r["key"] for r in records), "values": dict(values),
        "mileage_km": math.exp(sum(math.log(m) for m in mileages) / len(mileages)) if complete else None,
        "feasible": feasible,
        "reason": "; ".join(f"seed {seed}: {r.get('reason', '')}" for seed, r in zip(seeds, records)
                            if not r["feasible"]),
        "running_safety": safety, "shown_seed": seeds[shown],
        "seeds": [{"seed": seed, "key": r["key"], "mileage_km": r.get("mileage_km"),
                   "limit_reached": r.get("limit_reached"), "wheel_reaching_limit": r.get("wheel_reaching_limit"),
                   "feasible": r["feasible"], "reason": r.get("reason", "")} for seed, r in zip(seeds, records)],
        "wall_time_s": round(sum(r.get("wall_time_s") or 0.0 for r in records), 2),
    })
    for key in ("limit_reached", "wheel_reaching_limit", "stages", "stage_distance_km", "radial_tread_wear_mm",
                "radial_tread_wear_limit_mm"):
        if key in records[shown]:
            record[key] = records[shown][key]
    return record


# --------------------------------------------------------------------------- one evaluation (worker side)

def evaluate_design(task: dict) -> dict:
    """Stability and mileage of one design (runs in a worker; returns a JSON-able record).

    ``task``: ``{"case": the Case with the design's values set, "values": {path: value}, "key": its
    evaluation_key}`` (`evaluation_task`), and optionally ``"workers"``: the processes its mileage
    prediction may use (default 1; a lone evaluation that runs in the calling process gets all of the
    executor's, and the same chunks give the same result on any number of them)."""
    start = time.perf_counter()
    case = task["case"]
    workers = task.get("workers", 1)
    record = {"key": task["key"], "values": task["values"], "host": os.uname().nodename, "pid": os.getpid(),
              "workers": workers}
    analysis = case.stability(kick_check=False)
    stability = analysis.run()
    critical, v_max = stability.critical_speed, analysis.reference_speed
    required = case.settings["optimize"]["stability_margin"] * v_max
    record.update({"critical_speed_kmh": None if critical is None else round(critical * 3.6, 2),
                   "required_critical_speed_kmh": round(required * 3.6, 2),
                   "line_speed_max_kmh": round(v_max * 3.6, 2),
                   "least_damping_ratio": round(float(stability.least_damping_ratio), 5),
                   "stable": critical is None or critical >= required})
    try:
        result = case.mileage_prediction(fidelity="optimize", workers=workers).run()
    except RailwearError as exc:
        record.update({"mileage_km": None, "feasible": False, "reason": f"mileage failed: {exc}",
                       "wall_time_s": round(time.perf_counter() - start, 2)})
        return record
    wear = [[m[k]["radial wear at the measuring circle [m]"] * 1e3 for k in range(8)] for m in result.measures]
    constraints = check_constraints(case.settings["optimize"].get("constraints"))
    record.update({"running_safety": run_safety(result), "constraints": constraints})
    broken = [row for row in constraint_report(record, constraints)[1:] if not row["holds"]]
    record.update({
        "mileage_km": None if result.mileage is None else result.mileage / 1e3,
        "limit_reached": result.limit_reached, "wheel_reaching_limit": result.wheel_reaching_limit,
        "stages": len(result.stage_distance) - 1,
        "stage_distance_km": [float(d) / 1e3 for d in result.stage_distance],
        "radial_tread_wear_mm": wear,
        "radial_tread_wear_limit_mm": case.settings["limits"]["radial_tread_wear_mm"],
    })
    if result.mileage is None:
        record.update({"feasible": False, "reason": result.message})
    elif not record["stable"]:
        record.update({"feasible": False, "reason": f"critical speed {record['critical_speed_kmh']} km/h below the "
                                                     f"required {record['required_critical_speed_kmh']} km/h"})
    elif broken:
        record.update({"feasible": False, "reason": "; ".join(
            f"{row['quantity']} {row['value']} above its bound {row['bound']:g}" if row["value"] is not None
            else f"{row['quantity']} not recorded (bound {row['bound']:g})" for row in broken)})
    else:
        record.update({"feasible": True, "reason": ""})
    record["wall_time_s"] = round(time.perf_counter() - start, 2)
    return record


def evaluation_task(case, values: dict) -> dict:
    """The task of `evaluate_design` for the design ``values`` ({"section.key": value}) of ``case``."""
    design = case.with_values(values)
    return {"case": design, "values": values, "key": design.evaluation_key()}


class EvaluationCache:
    """Evaluation records as JSON files named by their input key (written atomically)."""

    def __init__(self, folder):
        self.folder = Path(folder)
        self.folder.mkdir(parents=True, exist_ok=True)

    def get(self, key: str) -> dict | None:
        path = self.folder / f"{key}.json"
        if not path.is_file():
            return None
        try:
            return json.loads(path.read_text(encoding="utf-8"))
        except json.JSONDecodeError:  # a file cut short by a kill in an old version: compute again
            return None

    def put(self, key: str, record: dict) -> None:
        tmp = self.folder / f"{key}.json.tmp"
        tmp.write_text(json.dumps(record), encoding="utf-8")
        tmp.replace(self.folder / f"{key}.json")


# --------------------------------------------------------------------------- result

@dataclass
class OptimizationResult(Result):
    """Every evaluation of the study, the path of the method of gradients, the map and the optimum."""

    kind = "optimization"

    variables: list
    evaluations: list            # dicts: record + purpose, iteration, cached
    path: list                   # accepted designs (start first), each a list of values
    start: dict                  # record of the start design
    optimum: dict                # record of the best feasible design
    reason: str
    iterations: int
    grid: list                   # per variable: map grid values ([] without a map)
    grid_records: list           # records of the map's grid points (row-major over the grid)
    wall_time: float
    executor: str
    computed: int = 0            # evaluations computed in this run (the rest came from the cache)
    gradients: list = field(default_factory=list)
    path_from_map: bool = False  # the path started at the map's best design ([optimize] start_from_map)
    seeds: list | None = None    # [optimize] irregularity_seeds: the realisations every design ran on
    files: list = field(default_factory=list)   # what `save` wrote into the study's folder

    @property
    def gain(self) -> float:
        """Mileage at the optimum over the mileage at the start [-]."""
        return self.optimum["mileage_km"] / self.start["mileage_km"]

    def _point(self, record) -> dict:
        point = {v.short_name: record["values"][v.path] for v in self.variables}
        point.update({"mileage_km": round(record["mileage_km"], 1), "limit_reached": record.get("limit_reached"),
                      "wheel_reaching_limit": record.get("wheel_reaching_limit"),
                      "critical_speed_kmh": record["critical_speed_kmh"],
                      "stability_margin": (None if record["critical_speed_kmh"] is None else
                                           round(record["critical_speed_kmh"] / record["line_speed_max_kmh"], 3)),
                      "least_damping_ratio": record["least_damping_ratio"],
                      **{name: (record.get("running_safety") or {}).get(name) for name in CONSTRAINT_QUANTITIES},
                      "constraints": constraint_report(record, record.get("constraints") or {})})
        if record.get("seeds"):  # one mileage per realisation; the limit and wheel above are the lowest's
            point["mileage_per_seed_km"] = {str(s["seed"]): None if s["mileage_km"] is None else round(s["mileage_km"], 1)
                                            for s in record["seeds"]}
            point["limit_of_seed"] = record["shown_seed"]
        return point

    def summary(self) -> dict:
        optimisation = [e for e in self.evaluations if e["purpose"] != "map"]
        return {
            "start": self._point(self.start),
            "optimum": self._point(self.optimum),
            "gain": round(self.gain, 3),
            "evaluations": len(optimisation),
            "map_evaluations": len(self.grid_records),
            "computed_in_this_run": self.computed,
            "iterations": self.iterations,
            "stopped_because": self.reason,
            "infeasible_evaluations": sum(not e["feasible"] for e in self.evaluations),
            "path_start": "the map's best design" if self.path_from_map else "the start design",
            "path": [{v.short_name: _rounded(p[i]) for i, v in enumerate(self.variables)} for p in self.path],
            "variables": [{"path": v.path, "unit": v.unit, "lower": v.lower, "upper": v.upper, "start": v.start}
                          for v in self.variables],
            "irregularity_seeds": self.seeds,
            "executor": self.executor,
            "wall_time_s": round(self.wall_time, 1),
            "note": "stability_margin = critical speed / line's maximum speed; mileage with the optimisation's "
                    "fidelity ([optimize] wear_step_mm, section_length_max_m, table steps)"
                    + ("; mileage_km the geometric mean over irregularity_seeds (mileage_per_seed_km), limit and "
                       "wheel those of the seed limit_of_seed, the lowest" if self.seeds else ""),
        }

    def _design_columns(self, records) -> list[Column]:
        return [Column(v.path.split(".")[-1], v.unit, [r["values"][v.path] for r in records]) for v in self.variables]

    def tables(self) -> list[Table]:
        """history (every evaluation) and, with a map, map."""
        e = self.evaluations
        tables = [Table(
            "history", "every evaluation of the study in order; mileage with the optimisation's fidelity",
            [Column("evaluation", "-", list(range(len(e)))), Column("purpose", "-", [r["purpose"] for r in e]),
             Column("iteration", "-", [r["iteration"] for r in e])] + self._design_columns(e)
            + [Column("mileage", "km", [r.get("mileage_km") for r in e]),
               Column("limit reached", "-", [r.get("limit_reached") for r in e]),
               Column("wheel", "-", [r.get("wheel_reaching_limit") for r in e]),
               Column("critical speed", "km/h", [r["critical_speed_kmh"] for r in e]),
               Column("least damping ratio", "-", [r["least_damping_ratio"] for r in e]),
               Column("feasible", "-", [r["feasible"] for r in e]), Column("cached", "-", [r["cached"] for r in e]),
               Column("wall time", "s", [r["wall_time_s"] for r in e])]
            + [Column(f"mileage on irregularity seed {seed}", "km", [r["seeds"][k]["mileage_km"] for r in e])
               for k, seed in enumerate(self.seeds or [])])]
        if self.grid_records:
            g = self.grid_records
            tables.append(Table(
                "map", "the mileage map: every grid point of the first two design variables (further ones at their "
                       "start); mileage with the optimisation's fidelity",
                self._design_columns(g) + [Column("mileage", "km", [r.get("mileage_km") for r in g]),
                                           Column("critical speed", "km/h", [r["critical_speed_kmh"] for r in g]),
                                           Column("feasible", "-", [r["feasible"] for r in g])]))
        return tables

    def figures(self) -> list[str]:
        """Fig. 8 (the path over the mileage map) with a map, Fig. 7 (start and optimum)."""
        return (["fig8_optimization_map"] if self.grid_records else []) + ["fig7_mileage_vs_wear_start_optimum"]


# --------------------------------------------------------------------------- the study

@dataclass
class StiffnessOptimization:
    """Maximise the mileage of ``case`` over its [optimize] design variables by the method of gradients.

    Parameters
    ----------
    case : railwear.io.case.Case
        The case: vehicle, line, ..., and in [optimize] the design variables and the method's settings
        (``Case.load("default")``: s_x, s_y in 1..10 kN/mm from 4/4 kN/mm). ``case.optimization(...)``
        builds the study too.
    executor : optional
        Runs the evaluations of one batch (railwear.parallel; default local processes on all cores).
    folder : path, optional
        Results folder; its ``evaluations/`` subfolder is the cache unless ``cache`` names another.
    cache : path, optional
        Cache folder shared between studies (keys are hashes of the resolved inputs).
    progress : callable, optional
        ``progress(done, expected, message)`` after every finished evaluation.
    map_points : int, optional
        Override [optimize] map_points (0: no map).
    """

    case: object
    executor: object = None
    folder: str | Path | None = None
    cache: str | Path | None = None
    progress: object = None
    map_points: int | None = None

    def run(self) -> OptimizationResult:
        from railwear.parallel import LocalExecutor

        case = self.case
        variables = case.design_variables()
        o = case.settings["optimize"]
        check_constraints(o.get("constraints"))  # a bad bound fails here, not in every worker
        seeds = check_irregularity_seeds(o.get("irregularity_seeds"), case.settings["irregularity"])
        map_points = o["map_points"] if self.map_points is None else int(self.map_points)
        cache_folder = self.cache or (Path(self.folder) / "evaluations" if self.folder else None)
        cache = EvaluationCache(cache_folder) if cache_folder else None
        own_executor = self.executor is None
        executor = self.executor or LocalExecutor()
        start_time = time.perf_counter()
        evaluations: list[dict] = []
        known: dict[str, dict] = {}
        realisations = seeds or [None]  # None: the case's own [irregularity] seed
        expected = (o["max_evaluations"] + (map_points ** min(len(variables), 2) if map_points else 0)) * len(realisations)
        counter = {"computed": 0}

        def evaluate_batch(xs, purposes, iteration):  # iteration: one for the batch, or one per design
            tasks = {}  # by key: a design twice in one batch (trials clipped to one bound point) runs once
            designs = []  # per design: its values and the keys of its evaluations (one per irregularity seed)
            for x in xs:
                values = {v.path: _rounded(x[j]) for j, v in enumerate(variables)}
                design_keys = []
                for seed in realisations:
                    task = evaluation_task(case, values if seed is None else {**values, "irregularity.seed": seed})
                    task["values"] = values  # the design, not the realisation it runs on
                    key = task["key"]
                    design_keys.append(key)
                    if key not in known and cache and (hit := cache.get(key)) is not None:
                        known[key] = hit
                    if key not in known and key not in tasks:
                        tasks[key] = task
                designs.append((values, design_keys))
            ready = len(xs) * len(realisations) - len(tasks)
            if len(tasks) == 1 and getattr(executor, "runs_lone_item_here", False):
                # a lone evaluation (the start, a widened difference) runs in this process while the
                # executor's workers idle: its mileage prediction takes them for its chunks and tables
                next(iter(tasks.values()))["workers"] = executor.workers

            def finished(index, record):
                nonlocal ready
                counter["computed"] += 1
                if cache:
                    cache.put(record["key"], record)
                known[record["key"]] = record
                ready += 1
                if self.progress:
                    self.progress(len(evaluations) * len(realisations) + ready, expected,
                                  _describe(variables, record))

            if tasks:
                executor.map(evaluate_design, list(tasks.values()), on_result=finished)
            out = []
            iterations = iteration if isinstance(iteration, list) else [iteration] * len(xs)
            for (values, design_keys), purpose, it in zip(designs, purposes, iterations):
                cached = not any(key in tasks for key in design_keys)
                if seeds:
                    record = dict(combine_seeds([known[key] for key in design_keys], seeds, values), cached=cached)
                else:
                    record = dict(known[design_keys[0]], cached=cached)
                evaluations.append(dict(record, purpose=purpose, iteration=it))
                value = math.log(record["mileage_km"]) if record.get("mileage_km") else None
                out.append((value, record["feasible"], {"record": record, "reason": record.get("reason", "")}))
            return out

        grid, grid_records = [], []
        if map_points:
            shown = variables[:2]
            grid = [np.linspace(v.lower, v.upper, map_points).tolist() for v in shown]
            mesh = np.array(np.meshgrid(*grid, indexing="ij")).reshape(len(shown), -1).T
            rest = [v.start for v in variables[2:]]  # further variables held at their start
            map_designs = [np.array(list(p) + rest) for p in mesh]
        from_map = bool(o["start_from_map"]) and bool(map_points)
        path_start = np.array([v.start for v in variables], dtype=float)
        try:
            if from_map:
                # the map first, with the start design in the same batch (one batch fills every worker);
                # the method of gradients then refines the best feasible design among them
                out = evaluate_batch([path_start] + map_designs, ["start"] + ["map"] * len(map_designs),
                                     [0] + [-1] * len(map_designs))
                value, feasible, info = out[0]
                if not feasible or value is None:
                    raise infeasible_start([v.path for v in variables], path_start, info.get("reason", ""))
                grid_records = [info["record"] for _, _, info in out[1:]]
                candidates = [(value, 0)] + [(v, k + 1) for k, (v, ok, _) in enumerate(out[1:]) if ok and v is not None]
                best = max(candidates, key=lambda c: (c[0], -c[1]))[1]  # ties: the start, then grid order
                path_start = ([path_start] + map_designs)[best]
            def gradient_batch(xs, purposes, iteration):
                if from_map:  # the method's own start is the map's best design, already computed
                    purposes = ["path start (best of the map)" if p == "start" else p for p in purposes]
                return evaluate_batch(xs, purposes, iteration)
            ascent = maximize(gradient_batch, [v.path for v in variables], [v.lower for v in variables],
                              [v.upper for v in variables], path_start,
                              fd_step=o["fd_step"], fd_step_max=o["fd_step_max"], initial_step=o["initial_step"],
                              min_step=o["min_step"], max_step=o["max_step"], noise=math.log1p(o["noise_level"]),
                              max_iterations=o["max_iterations"], max_evaluations=o["max_evaluations"])
            if map_points and not from_map:
                out = evaluate_batch(map_designs, ["map"] * len(map_designs), -1)
                grid_records = [info["record"] for _, _, info in out]
        finally:
            if own_executor:
                executor.close()
        # the method's answer is its last accepted design (the end of the path)
        final = {v.path: _rounded(ascent.x[j]) for j, v in enumerate(variables)}
        best = next(e for e in evaluations if e["values"] == final and e["feasible"])
        start_record = next(e for e in evaluations if e["purpose"] == "start")
        result = OptimizationResult(variables, evaluations, [p.tolist() for p in ascent.path], start_record, best,
                                    ascent.reason, ascent.iterations, grid, grid_records,
                                    time.perf_counter() - start_time, getattr(executor, "name", type(executor).__name__),
                                    computed=counter["computed"], gradients=[g.tolist() for g in ascent.gradients],
                                    path_from_map=from_map, seeds=seeds)
        if self.folder:
            result.files = result.save(self.folder)
        return result


def _describe(variables, record) -> str:
    design = ", ".join(f"{v.path.split('.')[-1].replace('primary_', '').replace('_stiffness_kN_per_mm', '')} "
                       f"{record['values'][v.path]:.3g}" for v in variables)
    mileage = "no limit" if record.get("mileage_km") is None else f"{record['mileage_km']:.0f} km"
    return f"{design}: {mileage}{'' if record['feasible'] else ' (infeasible)'}"
