"""`MileagePrediction`: wear the wheels stage by stage along a line until a wear limit (the seed, §3).

Each stage:

1. one contact table per wheelset from its current (right, left) wheel profiles, tread support, on
   each set of rails the line uses (the pair's, and those that sections name as their own,
   `railwear.track.line.Section.rail_right` / ``rail_left``);
2. one pass of the whole line, cut into chunks at section boundaries and simulated in parallel; every
   chunk starts 50 m early so that its transient does not count, and a wheel's wear is accumulated
   only while the wheel is inside the chunk; wear per 1 mm bin, per wheel, per section. A chunk never
   spans two rail sets: the line is cut at every change of rails too, and each chunk runs with the
   model of its rails (its lead-in and the wheelsets still behind the change run on them as well;
   only wear inside the chunk counts, so each wheel's wear is counted on the rails it is on);
3. the wear of one pass is scaled to a wear step: the number of passes after which the largest removal
   depth on any wheel equals ``wear_step`` (default 0.5 mm; halving it is a convergence test);
4. material removal on every wheel (railwear.wear.removal) and the wear-limit check
   (railwear.mileage.limits: radial wear at the measuring circle, Sd, Sh, qR, optionally the hollow depth);
   the mileage is interpolated linearly at the crossing of the first limit reached, and so are the
   measures of every wheel there (`MileageResult.measures_at_limit`).

Every finished stage is written to the results folder; an interrupted run started again with the same
folder and inputs resumes after its last finished stage.

The rails do not wear: every stage runs on the same rail profiles, so the wheel wear is computed against
a fixed rail state, and the co-evolution of wheel and rail towards conformity is not modelled.
"""

from __future__ import annotations

import hashlib
import json
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Sequence

import numpy as np

from railwear.contact.geometry import WheelRailPair, flange_split
from railwear.contact.table import (DEFAULT_NORMAL_MODEL, DEFAULT_PSI_STEP, DEFAULT_Y_STEP, ContactTable,
                                    check_normal_model)
from railwear.contact.creep import DEFAULT_CREEP_MODEL, creep_model
from railwear.dynamics.equations import pack
from railwear.dynamics.safety import maxima, merge_samples, summarise, zone_samples
from railwear.dynamics.layout import D_NF, N_DIAG, STATUS_LINE_END, STATUS_OK
from railwear.dynamics.simulation import (DEFAULT_METHOD, STATUS_MESSAGES, check_method, geometric_initial_state,
                                          integration_step, pair_fingerprint, rest_on_rails, run_kernel,
                                          sample_irregularity, sample_line)
from railwear.errors import ConfigError, RailwearError
from railwear.io.results import Column, Result, Table
from railwear.mileage.limits import LIMITS, WearLimits
from railwear.parallel import LocalExecutor, SerialExecutor
from railwear.profiles.core import Profile
from railwear.profiles.measures import measures as profile_measures
from railwear.track.line import same_points
from railwear.vehicle.model import Vehicle, manchester_benchmark_vehicle1
from railwear.vehicle.layout import N_WHEELS, S_INDEX
from railwear.wear.accumulation import DEFAULT_DISTRIBUTION, WearAccumulator, check_distribution
from railwear.wear.distribution import DEFAULT_BIN_WIDTH, Bins
from railwear.wear.laws import WearLaw, energy
from railwear.wear.removal import DEFAULT_SMOOTHING_LENGTH, remove

#: The measures of every wheel at every stage: short name (summary.json, ``*_mm``) -> key of
#: :func:`railwear.profiles.measures.measures` [m]. The CSV column is the key in [mm].
MEASURES = {
    "radial_wear_mm": "radial wear at the measuring circle [m]",
    "largest_radial_wear_mm": "largest radial wear on the tread [m]",
    "hollow_depth_mm": "hollow depth [m]",
    "sd_mm": "flange thickness Sd [m]",
    "sh_mm": "flange height Sh [m]",
    "qr_mm": "qR [m]",
}


def _column_name(key: str) -> str:
    """``'flange thickness Sd [m]'`` -> ``'flange thickness Sd'``."""
    return key.rsplit(" [", 1)[0]


WHEEL_NAMES = tuple(f"wheelset {w + 1} {side}" for w in range(4) for side in ("right", "left"))
#: The same wheels as keys of case tables ([profiles] start_wheels, calibrate --measured): wheelset1_right, ...
WHEEL_KEYS = tuple(f"wheelset{w + 1}_{side}" for w in range(4) for side in ("right", "left"))
#: Time between wear accumulations [s]: 39 cm of travel at 70 km/h, 10 samples per period of a 5 Hz
#: wheelset motion and over 25 per wavelength of the kinematic motion; wear is an integral over the line.
#: Against sampling every 10 ms, one pass's wear of the default case (strips, sections of at most 600 m)
#: changed by 0.01 % per wheel and 0.02 % of the largest bin (every 40 ms: 0.03 %), at 45 % more dynamics
#: time (the strip kernel costs ~2.5 us per wheel and sample).
WEAR_SAMPLING = 2e-2
#: Time between the records of a pass [s], from which its running-safety quantities come: 50 Hz, so that
#: EN 14363's 20 Hz low-pass lies below their Nyquist frequency and acts. Every 0.05 s (before) the low-pass
#: could not act and the 2 m means aliased: on the pass of tests/integration/test_stiff_flange.py's worn
#: wheels the largest (Y/Q)2m read 0.62 and 0.43 in two chunks against 0.55 and 0.50 from every step,
#: 0.56 and 0.53 at this interval. The records share the wear samples' steps (`WEAR_SAMPLING`).
SAFETY_RECORD_INTERVAL = 2e-2
#: Distance a chunk's simulation starts before the chunk, so that its start transient is not counted [m].
LEAD_IN = 50.0
#: Longest distance a chunk's simulation may start before its lead-in to start on straight track [m]
#: (`MileagePrediction._run_up_start`): the default line's chunk 2 starts 230 m earlier (condensed line).
MAX_RUN_UP = 500.0
#: Largest change of the wheels' wear rates within one stage, as a factor (`wear_rate_change`) [-].
#: The wear loop is Euler's method in distance: a stage runs at the wear rate of its first profile, and
#: a change of rate within a stage is seen only by the next stage's pass. At s_x = 1 kN/mm a 250 000 km
#: first stage of 1 mm wear (the optimisation's fidelity) left a tread that made the leading wheelsets
#: flange a few stages later (the flange's wear rate rising tenfold), and designs 0.45 kN/mm apart gave
#: mileages 33 % apart; with the stages checked, neither design flanges and both end on radial wear,
#: 5 % apart (issue 14, item 6; docs/optimize.md). A stage after which the rates differ by more than
#: this factor is taken again with half its passes (step rejection, as in the step-size control of ODE
#: solvers: Hairer, Norsett & Wanner, Solving Ordinary Differential Equations I, 1993, sec. II.4). With
#: a factor of 2, Euler's error of such a stage, about (factor - 1) / 2 of its wear, stays within half.
RATE_CHANGE_MAX = 2.0
#: Halvings of one stage at most: a change of rate is located to a quarter of a stage.
MAX_HALVINGS = 2
#: A stage has at most this many times the passes of the stage before it, so that after a stage taken
#: again the loop does not leap over the change it has just located [-].
STAGE_GROWTH_MAX = 2.0
#: Largest change of one wheel's wear per pass within a stage [-], for the wheels that carry at least
#: `RATE_RELEVANT_SHARE` of the most worn wheel's wear (`wheel_rate_change`). The summed change lets one
#: wheel's change of regime through where the others wear on as before: at s_x = 1, s_y = 2.2 kN/mm the
#: leading left wheel's wear in the curves rose 3.6-fold in one stage and its flange wore to qR at
#: 391 000 km; checked wheel by wheel as well, no design at s_x = 1 from s_y = 1 to 10 kN/mm reaches qR
#: (docs/optimize.md). On the default case the leading wheels' flange wear swings from stage to stage
#: by factors of 2-5.6: a per-wheel limit of 2 took 15 stages again there (376 s instead of 194 s, measured
#: on a machine that may have been shared), 3 takes 2.
WHEEL_RATE_CHANGE_MAX = 3.0
#: Wheels below this share of the most worn wheel's wear do not enter `wheel_rate_change` [-].
RATE_RELEVANT_SHARE = 0.1
#: The first stage's largest removal depth as a share of the wear step [-]; the stages after it grow by
#: at most `STAGE_GROWTH_MAX` each. New profiles change fastest: on the outer wheel of a curve the new
#: S1002 touches 54E1 in two places, and the strips put most of the tread's frictional work on the one at
#: the flange root, whose larger rolling radius makes it slip. A whole first stage (1 mm, 125 000 -
#: 250 000 km at s_x = 1 kN/mm) wore that place away at the new profile's rate, and some designs then
#: lost their steering and flanged to qR within a few stages: along s_y at s_x = 1 the mileage
#: scattered by 16.6 % rms about a parabola, and which designs flanged changed with the wear step (2.8 and
#: 10 kN/mm with 1 mm, 1.9 with 0.5 mm). A quarter of a step first and the stages grown from it: none
#: of those seven designs flanges, 2.3 % rms; over thirteen 4.3 %, one flanging late (issue 14, item 6;
#: docs/optimize.md; 3.0 % rms over the seven since the split flange steps, s_y = 10 flanging to qR late).
#: A small first step grown by a bounded
#: factor is how step-size control starts an integration (Hairer, Norsett & Wanner, Solving Ordinary
#: Differential Equations I, 1993, sec. II.4, "starting step size").
FIRST_STAGE_FRACTION = 0.25


def _wheel_masses(before, after):
    return np.asarray(before).sum(axis=(0, 2)), np.asarray(after).sum(axis=(0, 2))


def wear_rate_change(before: np.ndarray, after: np.ndarray) -> float:
    """How much the wear rate changed from ``before`` to ``after`` (arrays [section, wheel, bin] of kg per
    pass) [-]: the sum over the wheels of the larger of each wheel's two masses per pass over the sum of the
    smaller. A uniform change by a factor f gives f, whether up or down; a change by f of a wheel that
    carries the share q of the wear gives about 1 + q (f - 1), so that lightly worn wheels, whose rates
    swing by large factors on little material, do not decide the stages. 1 where nothing wears."""
    a, b = _wheel_masses(before, after)
    low = float(np.minimum(a, b).sum())
    high = float(np.maximum(a, b).sum())
    if high <= 0:
        return 1.0
    return high / low if low > 0 else np.inf


def wheel_rate_change(before: np.ndarray, after: np.ndarray) -> float:
    """Largest factor [-] by which one wheel's wear mass per pass changed from ``before`` to ``after``
    (arrays [section, wheel, bin] of kg per pass), up or down, over the wheels that wear at least
    `RATE_RELEVANT_SHARE` of the most worn wheel's mass in either; 1 where nothing wears."""
    a, b = _wheel_masses(before, after)
    top = max(float(a.max()), float(b.max()))
    if top <= 0:
        return 1.0
    relevant = np.maximum(a, b) >= RATE_RELEVANT_SHARE * top
    low = np.minimum(a, b)[relevant]
    if np.any(low <= 0):
        return np.inf
    return float((np.maximum(a, b)[relevant] / low).max())


#: Chunks per pass of the line. Fixed, not the number of workers: each chunk's lead-in changes the result
#: at round-off level and the wear loop amplifies that, so the same inputs must give the same chunks on
#: any executor (two workers run them in parallel, one runs them in turn).
DEFAULT_CHUNKS = 2


# --------------------------------------------------------------------------- one pass (worker side)

def _run_chunk(task: dict) -> dict:
    """Simulate one chunk of the line and return its wear arrays (runs in a worker process)."""
    m = task["model"]
    h, x0, s_end = task["step"], task["x0"], task["s_end"]
    speed = task["speed"]
    n_steps = int(np.ceil((s_end - x0[S_INDEX]) / speed / h * 1.05)) + 10
    record_every = max(1, int(round(SAFETY_RECORD_INTERVAL / h)))
    n_out = n_steps // record_every + 3
    out_t, out_x = np.zeros(n_out), np.zeros((n_out, x0.size))
    out_d = np.zeros((n_out, N_WHEELS, N_DIAG))
    wear = WearAccumulator(task["law"], task["bins"], task["section_bounds"], task["acc_start"], task["acc_end"],
                           every=max(1, int(round(WEAR_SAMPLING / h))), distribution=task["distribution"], model=m)
    start = time.perf_counter()
    status, n_rec, steps, substeps = run_kernel(task["method"], x0, h, n_steps, record_every, m, s_end, speed, out_t,
                                                out_x, out_d, wear)
    # the running-safety samples of the chunk's own stretch (railwear.dynamics.safety), from the records
    safety = (zone_samples(out_t[:n_rec], out_x[:n_rec], out_d[:n_rec], task["vehicle"], task["line"],
                           stretch=(task["acc_start"], task["acc_end"]))
              if task.get("vehicle") is not None and n_rec >= 2 else None)
    # only what the loop uses travels back to the main process
    return {"status": int(status), "wear": wear.wear_mass, "wall": time.perf_counter() - start, "safety": safety,
            "steps": int(steps), "rk4_substeps": int(substeps), "last_s": float(out_x[n_rec - 1, S_INDEX]),
            "chunk": task["chunk"],
            "max_flange_force": float(out_d[:n_rec, :, D_NF].max())}


def stage_safety(outputs, vehicle) -> dict | None:
    """The running-safety maxima of one pass from its chunks' samples (`railwear.dynamics.safety`): the
    largest (Y/Q)2m, (Sum Y)2m [kN] and wheel unloading over the line and per section class, the worst
    wheel and place of each (distances on the simulated line, which is the condensed one where sections
    are shortened). None when no chunk recorded them."""
    parts = [o["safety"] for o in outputs if o.get("safety") is not None]
    if not parts:
        return None
    full = summarise(*merge_samples(parts), vehicle)

    def largest(stats, signed=False):
        if not stats or stats.get("largest") is None:
            return None
        return round(stats["largest"], 4) if signed else round(max(abs(stats["largest"]), abs(stats["smallest"])), 4)

    zones = {zone: {"max_Y_over_Q": largest(e.get("Y/Q 2m [-]")),
                    "max_track_shift_force_kN": None if largest(e.get("track shift force 2m [N]")) is None else
                    round(largest(e.get("track shift force 2m [N]")) / 1e3, 3),
                    "max_wheel_unloading": largest(e.get("wheel unloading [-]"), signed=True)}
             for zone, e in full["zones"].items()}
    return {**maxima(full["worst"]), "worst": full["worst"], "per section class": zones, "limits": full["limits"]}


def _build_table(args) -> ContactTable:
    pair, y_step, psi_step, normal_model, youngs_modulus, poisson_ratio = args
    return ContactTable.build(pair, y_step=y_step, psi_step=psi_step, support="tread", normal_model=normal_model,
                              youngs_modulus=youngs_modulus, poisson_ratio=poisson_ratio)


# --------------------------------------------------------------------------- result

@dataclass
class MileageResult(Result):
    """Stages of the wear loop and the mileage [m] at the first wear limit reached."""

    kind = "mileage"

    mileage: float | None
    limit_reached: str | None
    wheel_reaching_limit: str | None
    stage_distance: np.ndarray            # cumulative distance at the end of each stage [m]
    profiles: list                        # per stage (0 = new): 8 Profiles
    wear_per_pass: list                   # per stage: wear mass [kg] per (section, wheel, bin) of one pass
    passes: np.ndarray                    # passes of the line in each stage
    measures: list                        # per stage: per wheel dict of measures [m]
    bins: Bins
    section_names: list
    timing: list                          # per stage: {"tables": s, "dynamics": s, "update": s}
    wall_time: float
    success: bool = True
    message: str = ""
    mass_errors: list = field(default_factory=list)
    limits: WearLimits | None = None      # the limits the run checked
    rejected_stages: int = 0              # stages taken again with fewer passes (`RATE_CHANGE_MAX`) in this run
    safety_per_stage: list = field(default_factory=list)  # per stage: `stage_safety` of its pass (None: not kept)

    def summary(self) -> dict:
        """Mileage, the limit that ended the run, every wheel's measures at the limit and per stage [mm].

        ``measures_at_limit`` holds every wheel's measures (`MEASURES`: ``radial_wear_mm`` at the
        measuring circle, ``largest_radial_wear_mm``, ``hollow_depth_mm``, ``sd_mm``, ``sh_mm``,
        ``qr_mm``) at the mileage, the crossing distance of the first limit reached, interpolated
        linearly between the last two stages (the stages either side of the crossing); None when no
        limit was reached. ``measures_per_stage`` holds the same measures at the end of every stage.
        """
        at_limit = self.measures_at_limit()
        return {
            "mileage_km": None if self.mileage is None else round(self.mileage / 1e3, 1),
            "limit_reached": self.limit_reached,
            "wheel_reaching_limit": self.wheel_reaching_limit,
            "limits": self._limits_summary(),
            "measures_at_limit": None if at_limit is None else
            {name: {short: round(at_limit[k][key] * 1e3, 4) for short, key in MEASURES.items()}
             for k, name in enumerate(WHEEL_NAMES)},
            "start_profiles": {name: p.name for name, p in zip(WHEEL_NAMES, self.profiles[0])},
            "stages": len(self.stage_distance) - 1,
            "rejected_stages": self.rejected_stages,
            "stage_distance_km": [round(float(d) / 1e3, 2) for d in self.stage_distance],
            "measures_per_stage": {short: [[round(m[w][key] * 1e3, 4) for w in range(8)] for m in self.measures]
                                   for short, key in MEASURES.items()},
            "groove_index_mm": [round(g * 1e3, 3) for g in self.groove_indices()],
            "running_safety_per_stage": self.safety_per_stage,
            "max_mass_error": float(max(self.mass_errors)) if self.mass_errors else 0.0,
            "time_per_stage_s": [{k: round(v, 2) for k, v in t.items()} for t in self.timing],
            "wall_time_s": round(self.wall_time, 1),
            "success": self.success,
            "message": self.message,
        }

    def _limits_summary(self) -> dict:
        """Every limit: its bound [mm] (None: not checked), maximum or minimum, the measure, the source."""
        limits = self.limits or WearLimits()
        return {name: {"bound_mm": None if limits.bound(name) is None else round(limits.bound(name) * 1e3, 4),
                       "kind": {"max": "maximum", "min": "minimum"}[limit.kind], "measure": limit.short,
                       "source": limit.source} for name, limit in LIMITS.items()}

    def measures_at(self, distance: float) -> list:
        """Every wheel's measures [m] at ``distance`` [m] (within the stages run), interpolated linearly
        between the two stages either side of it (the same interpolation as the mileage's)."""
        d = np.asarray(self.stage_distance, dtype=float)
        if not d[0] <= distance <= d[-1]:
            raise ConfigError(f"distance={distance!r} m is outside the stages run, {d[0]:g}..{d[-1]:g} m")
        keys = self.measures[0][0].keys()
        return [{key: float(np.interp(distance, d, [m[k][key] for m in self.measures])) for key in keys}
                for k in range(len(self.measures[0]))]

    def measures_at_limit(self) -> list | None:
        """Every wheel's measures [m] at the mileage, the crossing of the first limit reached: linear
        between the last two stages, the stages either side of the crossing; None without a limit."""
        return None if self.mileage is None else self.measures_at(self.mileage)

    def margins_per_stage(self) -> list:
        """Per stage, per wheel: the signed distance [m] to each limit checked (negative past it)."""
        limits = self.limits or WearLimits()
        return [[limits.margins_of(m) for m in stage] for stage in self.measures]

    def groove_indices(self) -> list:
        """Groove index [m] of every wheel at the last stage against its start profile
        (:func:`railwear.profiles.compare.groove_index`: how far its deepest notch stands out of the wear of
        the surrounding 10 mm; measured worn wheels give 0.16-0.36 mm); computed once."""
        if getattr(self, "_groove_indices", None) is None:
            from railwear.profiles.compare import groove_index

            self._groove_indices = [groove_index(worn, start) for worn, start in zip(self.profiles[-1], self.profiles[0])]
        return self._groove_indices

    def wear_per_bin(self, stage: int) -> np.ndarray:
        """Wear mass [kg] per (wheel, bin) of one pass of the whole line at ``stage``."""
        return self.wear_per_pass[stage].sum(axis=0)

    def tables(self) -> list[Table]:
        """Profiles per stage, wear per bin per stage and wheel, mileage vs wear, every wheel's measures."""
        tables = []
        for stage, profiles in enumerate(self.profiles):
            tables.append(Table(
                f"profiles_stage_{stage:03d}", f"wheel profiles after stage {stage} "
                f"({self.stage_distance[stage] / 1e3:.1f} km); y lateral (field side positive, each wheel in its own "
                "frame), z up",
                [Column("y", "mm", profiles[0].y * 1e3)]
                + [Column(f"{n} z", "mm", p.z * 1e3) for n, p in zip(WHEEL_NAMES, profiles)]))
        for stage in range(len(self.wear_per_pass)):
            wear = self.wear_per_bin(stage) * 1e6  # kg -> mg
            tables.append(Table(
                f"wear_per_bin_stage_{stage:03d}", f"wear mass per bin for one pass of the line on the profiles of stage {stage} "
                f"(profiles_stage_{stage:03d}.csv)",
                [Column("bin centre", "mm", self.bins.centres * 1e3)]
                + [Column(f"{n} wear mass per bin", "mg", wear[w]) for w, n in enumerate(WHEEL_NAMES)]))
        tables.append(Table(
            "mileage_vs_wear", "distance run and the radial wear at the measuring circle and flange thickness Sd of "
                               "every wheel at the end of each stage (stage 0: new wheels)",
            [Column("stage", "-", list(range(len(self.measures)))),
             Column("distance", "km", np.asarray(self.stage_distance) / 1e3)]
            + [Column(f"{n} radial wear at the measuring circle", "mm",
                      [m[w]["radial wear at the measuring circle [m]"] * 1e3 for m in self.measures])
               for w, n in enumerate(WHEEL_NAMES)]
            + [Column(f"{n} flange thickness Sd", "mm", [m[w]["flange thickness Sd [m]"] * 1e3 for m in self.measures])
               for w, n in enumerate(WHEEL_NAMES)]))
        tables.append(self._wheel_measures_table())
        if any(self.safety_per_stage):
            tables.append(self._safety_table())
        return tables

    def _safety_table(self) -> Table:
        """Per stage, the largest running-safety quantities of its pass (EN 14363 style, on the stage's
        start profiles) per section class (long)."""
        rows = []
        for stage, entry in enumerate(self.safety_per_stage, start=1):
            for zone, values in ((entry or {}).get("per section class") or {}).items():
                rows.append((stage, float(self.stage_distance[stage - 1]), zone, values))
        keys = (("max_Y_over_Q", "largest (Y/Q)2m", "-"),
                ("max_track_shift_force_kN", "largest track-shifting force (Sum Y)2m", "kN"),
                ("max_wheel_unloading", "largest wheel unloading", "-"))
        return Table(
            "running_safety_per_stage", "per stage, the largest running-safety quantities of its pass of the line "
                                        "(on the profiles at the stage's start) per section class, EN 14363 style "
                                        "from samples every 0.02 s, low-passed at 20 Hz",
            [Column("stage", "-", [r[0] for r in rows]), Column("stage start", "km", [r[1] / 1e3 for r in rows]),
             Column("section class", "-", [r[2] for r in rows])]
            + [Column(label, unit, [r[3].get(key) for r in rows]) for key, label, unit in keys])

    def _wheel_measures_table(self) -> Table:
        """Every measure and limit margin of every wheel at the end of every stage and at the limit (long)."""
        limits = self.limits or WearLimits()
        rows = [(stage, float(self.stage_distance[stage]), "end of stage", per_wheel)
                for stage, per_wheel in enumerate(self.measures)]
        at_limit = self.measures_at_limit()
        if at_limit is not None:
            rows.append((None, float(self.mileage), f"at the {self.limit_reached} limit (linear between stages "
                                                    f"{len(self.measures) - 2} and {len(self.measures) - 1})",
                         at_limit))
        flat = [(stage, distance, point, name, m) for stage, distance, point, per_wheel in rows
                for name, m in zip(WHEEL_NAMES, per_wheel)]
        margins = [limits.margins_of(m) for *_, m in flat]
        return Table(
            "wheel_measures", "the measures of every wheel at the end of every stage (stage 0: the start) and, "
                              "where a limit was reached, at the mileage; margin: distance to the limit, negative "
                              "past it",
            [Column("stage", "-", [r[0] for r in flat]),
             Column("distance", "km", [r[1] / 1e3 for r in flat]),
             Column("point", "-", [r[2] for r in flat]),
             Column("wheel", "-", [r[3] for r in flat])]
            + [Column(_column_name(key), "mm", [r[4][key] * 1e3 for r in flat]) for key in MEASURES.values()]
            + [Column(f"{name} margin", "mm", [m[name] * 1e3 for m in margins]) for name in limits.active()])

    def figures(self) -> list[str]:
        return ["fig3_wear_new_and_worn", "fig5_wear_stages", "fig6_profile_evolution", "fig7_mileage_vs_wear",
                "limit_margins"]


# --------------------------------------------------------------------------- the loop

@dataclass
class MileagePrediction:
    """Stage-wise wear of all eight wheels along ``line`` until a wear limit.

    Parameters
    ----------
    vehicle : Vehicle, optional
        Default: Manchester benchmark vehicle 1 with 4 kN/mm guidance.
    pair : WheelRailPair, optional
        New wheels and the rails (default S1002 on 54E1 1:40); every wheel starts from its wheel profile.
        Its rails are those of every section that names none of its own.
    line : railwear.track.line.Line
        The line; default the packaged 30 km line. Sections may name their own rails
        (`railwear.track.line.Section.rail_right`, ``rail_left``), placed as the pair places its rails
        (its inclination and gauge); they stay as they are in every stage (the rails do not wear).
    irregularity : Irregularity, optional
        The same realisation is used in every stage (common random numbers across stages and designs).
    wear_law : WearLaw
        Default: the seed's energy law (railwear.wear.laws.energy).
    wear_step : float
        Largest removal depth on any wheel per stage [m].
    bin_width : float
        Profile bin width [m].
    limits : WearLimits
    max_stages : int
    workers : int, optional
        Worker processes (default: the available cores); 1 runs serially.
    folder : path, optional
        Results folder for checkpoints (resume) and results.
    progress : callable, optional
        Called as progress(stage, fraction_of_limit, message) after every stage.
    chunks : int, optional
        Pieces the line is cut into for the parallel pass (default `DEFAULT_CHUNKS`, whatever the
        workers, so that the result does not depend on them).
    section_length_max : float, optional
        Simulate at most this length [m] of every straight and curve and weight its wear by length
        (`railwear.track.line.Line.condensed`); None (default) simulates the whole line.
    table_y_step, table_psi_step : float
        Grid steps of the stage's contact tables [m], [rad] (defaults of `ContactTable.build`).
    method : {"ros2", "rk4"}
        Integrator of the dynamics (`railwear.dynamics.simulation`), at its default step.
    creep_model : str or CreepModel
        Tread creep model (`railwear.contact.creep.CREEP_MODELS`).
    normal_model : {"hertz", "kik_piotrowski"}
        Normal contact model of the stage tables (:data:`railwear.contact.layout.NORMAL_MODELS`).
    start_wheels : sequence of 8 Profile, optional
        The wheels' profiles at the start, in `WHEEL_NAMES` order (wheelset 1 right, wheelset 1 left, ...,
        front to rear), e.g. measured worn wheels of a fleet; default: every wheel new (the pair's). Each is
        in the new wheel's frame (z at the measuring circle = its radial wear, see
        `railwear.io.case.Case.start_wheels`); the measures and limits are counted from the pair's new
        profiles, so a worn start has used part of its wear budget.
    distance_max : float, optional
        Stop at this distance [m] (the last stage shortened to end on it), e.g. to predict the profiles
        at the distance of a measurement; None: run to a wear limit. Not part of the checkpoint's
        fingerprint: a run started again in its folder with a larger distance, or None, carries on from
        its last stage; one with a smaller distance than the folder holds is a ConfigError. The stage
        after the cut grows from the passes the cut stage would have had (`STAGE_GROWTH_MAX`).
    wear_distribution : {"strips", "ellipse"}
        How each patch's wear is laid on the profile bins (:class:`railwear.wear.accumulation.WearAccumulator`):
        strip by strip of the patch (default) or the seed's ellipse around the contact point.
    smoothing_length : float
        Standard deviation of the Gaussian smoothing of each stage's removal [m]
        (:data:`railwear.wear.removal.DEFAULT_SMOOTHING_LENGTH`); 0 switches it off.
    rate_change_max : float or None
        Stage control [-] (`RATE_CHANGE_MAX`): a stage after which the wheels' wear rates changed by more
        than this factor (`wear_rate_change`) is taken again with half its passes, at most `MAX_HALVINGS`
        times; a stage has at most `STAGE_GROWTH_MAX` times the passes of the one before; and the stage
        that reaches the limit (or ``distance_max``) is checked by one more pass before the run ends on
        it. None: stages of the wear step alone, as before 2026-12-20.
    first_stage_fraction : float
        The first stage's largest removal depth as a share of ``wear_step`` [-], in (0, 1]
        (`FIRST_STAGE_FRACTION`); 1: a whole wear step from the start profiles, as before 2026-12-24. The
        stages after it grow by at most `STAGE_GROWTH_MAX` each while ``rate_change_max`` is set.
    flange_wear_step : float or None
        Largest removal depth per stage on the flange [m], the bins on the flange side of each new wheel's
        flange root (`railwear.contact.geometry.flange_split`), at most ``wear_step``; None (default): the
        wear step alone. For the stiff part of the wear loop, the leading outer wheel's flange face: on the
        default case its wear jumps 10-40-fold for a stage and falls back once some hundredths of a
        millimetre of the face have worn, so a stage of the tread's 0.5 mm overshoots it, and the mileage
        grows as the step shrinks. An explicit method's step is bounded by its fastest component (Hairer &
        Wanner, Solving Ordinary Differential Equations II, 1996, sec. IV.1). Measured on the default
        case (docs/validation.md, "A flange wear step"): without it the face reaches qR at 23 513 km; with
        0.025 and 0.0125 mm the profiles at 47 945 km agree to 0.114 mm (at 56 010 km to 0.227 mm), 3.3 mm
        of qR margin left at 47 945 km, in 108 and 212 stages (the default: 14).
    """

    vehicle: Vehicle | None = None
    pair: WheelRailPair | None = None
    line: object = None
    irregularity: object = None
    wear_law: WearLaw | None = None
    wear_step: float = 0.5e-3
    bin_width: float = DEFAULT_BIN_WIDTH
    limits: WearLimits = field(default_factory=WearLimits)
    max_stages: int = 80
    workers: int | None = None
    folder: str | Path | None = None
    progress: object = None
    chunks: int | None = None
    section_length_max: float | None = None
    table_y_step: float = DEFAULT_Y_STEP
    table_psi_step: float = DEFAULT_PSI_STEP
    method: str = DEFAULT_METHOD
    creep_model: str = DEFAULT_CREEP_MODEL
    normal_model: str = DEFAULT_NORMAL_MODEL
    start_wheels: Sequence[Profile] | None = None
    distance_max: float | None = None
    wear_distribution: str = DEFAULT_DISTRIBUTION
    smoothing_length: float = DEFAULT_SMOOTHING_LENGTH
    rate_change_max: float | None = RATE_CHANGE_MAX
    first_stage_fraction: float = FIRST_STAGE_FRACTION
    flange_wear_step: float | None = None

    def _inputs(self):
        vehicle = self.vehicle or manchester_benchmark_vehicle1()
        if self.pair is None:
            from railwear.contact.study import default_pair

            self.pair = default_pair()
        if self.line is None:
            from railwear.track.line import Line
            from railwear import data

            self.line = Line.from_csv(data.path("lines/default_line.csv"), name="default line")
        law = self.wear_law or energy()
        check_method(self.method)
        creep_model(self.creep_model)
        check_normal_model(self.normal_model)
        check_distribution(self.wear_distribution)
        if not (np.isfinite(self.smoothing_length) and 0 <= self.smoothing_length <= 0.01):
            raise ConfigError(f"smoothing_length={self.smoothing_length!r} m is outside the allowed 0..10 mm")
        if not 1e-5 <= self.wear_step <= 5e-3:
            raise ConfigError(f"wear_step={self.wear_step!r} m is outside the allowed 0.01..5 mm")
        if self.flange_wear_step is not None and not 1e-5 <= self.flange_wear_step <= self.wear_step:
            raise ConfigError(f"flange_wear_step={self.flange_wear_step * 1e3:g} mm is not allowed: give 0.01 mm up "
                              f"to the wear step ({self.wear_step * 1e3:g} mm), or None for the wear step alone")
        if self.rate_change_max is not None and not (np.isfinite(self.rate_change_max)
                                                     and self.rate_change_max > 1):
            raise ConfigError(f"rate_change_max={self.rate_change_max!r} is not allowed: give a factor > 1, or None "
                              "for stages of the wear step alone")
        if isinstance(self.first_stage_fraction, bool) or not (
                isinstance(self.first_stage_fraction, (int, float)) and 0 < self.first_stage_fraction <= 1):
            raise ConfigError(f"first_stage_fraction={self.first_stage_fraction!r} is not allowed: give a share of "
                              "the wear step in (0, 1] (1: a whole step first)")
        if not 1 <= self.max_stages <= 500:
            raise ConfigError(f"max_stages={self.max_stages!r} is outside 1..500")
        for name in ("wheel_right", "wheel_left"):
            self.limits.check_new(getattr(self.pair, name), name)
        if self.start_wheels is not None:
            self._check_start_wheels()
        if self.distance_max is not None and not self.distance_max > 0:
            raise ConfigError(f"distance_max={self.distance_max!r} m must be > 0")
        return vehicle, law

    def _check_start_wheels(self) -> None:
        """Eight wheel profiles, each inside every wear limit (counted from the pair's new wheels)."""
        wheels = list(self.start_wheels)
        if len(wheels) != len(WHEEL_NAMES) or not all(isinstance(p, Profile) for p in wheels):
            raise ConfigError(f"start_wheels must be {len(WHEEL_NAMES)} profiles ({', '.join(WHEEL_NAMES)}), "
                              f"got {len(wheels)}")
        reference = [self.pair.wheel_right, self.pair.wheel_left] * 4
        problems = []
        for name, wheel, new in zip(WHEEL_NAMES, wheels, reference):
            if wheel.kind != "wheel":
                problems.append(f"{name}: {wheel.name!r} is a {wheel.kind} profile")
                continue
            margins = self.limits.margins(wheel, new)
            bad = {k: v for k, v in margins.items() if v <= 0}
            if bad:
                problems.append(f"{name} ({wheel.name!r}) already passed its wear limits: "
                                + ", ".join(f"{k} by {-v * 1e3:.2f} mm" for k, v in bad.items()))
        if problems:
            raise ConfigError("start_wheels: " + "; ".join(problems))

    def _fingerprint(self, vehicle, law, legacy: bool = False, distance: float | None = None) -> str:
        """sha1 of every input that shapes the stages. ``distance_max`` only cuts the last stage, so it is
        left out: a run to a distance can be carried on in its folder to a further one or to the limit. A
        checkpoint written before 2026-12-25 holds it: ``legacy=True`` gives that fingerprint, written with
        ``distance`` [m] (or None) as its distance_max."""
        text = json.dumps({"pair": self.pair.describe(), "line": [list(map(str, s)) for s in self.line.spans()],
                           "vehicle": repr(vehicle), "law": repr(law), "step": self.wear_step, "bins": self.bin_width,
                           "limits": repr(self.limits),
                           "chunks": self.chunks or DEFAULT_CHUNKS, "section_length_max": self.section_length_max,
                           "table": [self.table_y_step, self.table_psi_step], "method": self.method,
                           "creep_model": creep_model(self.creep_model).describe(),
                           "normal_model": self.normal_model,
                           **({"distance_max": distance} if legacy else {}),
                           "wear_distribution": self.wear_distribution, "smoothing": self.smoothing_length,
                           "first_stage": self.first_stage_fraction,
                           **({} if self.flange_wear_step is None else {"flange_step": self.flange_wear_step}),
                           "start_wheels": None if self.start_wheels is None else
                           [hashlib.sha1(np.concatenate([p.y, p.z]).tobytes()).hexdigest() for p in self.start_wheels],
                           "irregularity": None if self.irregularity is None else
                           hashlib.sha1(np.asarray(self.irregularity.y_right).tobytes()).hexdigest(),
                           **self._rails_fingerprint(), **self._spatial_fingerprint(vehicle)},
                          sort_keys=True, default=str)
        return hashlib.sha1(text.encode()).hexdigest()

    def _spatial_fingerprint(self, vehicle) -> dict:
        """The rails' vertical irregularities by content, for the spatial model that runs on them; nothing
        for the lateral model, whose fingerprint stays what it was before they existed."""
        if getattr(vehicle, "model", "lateral") != "spatial" or getattr(self.irregularity, "z_left", None) is None:
            return {}
        z = np.concatenate([self.irregularity.z_left, self.irregularity.z_right])
        return {"vertical_irregularity": hashlib.sha1(z.tobytes()).hexdigest()}

    def _rails_fingerprint(self) -> dict:
        """The sections' own rails by content (sha1 of their points), for a line that names some; nothing
        for a line on the pair's rails, whose fingerprint stays what it was before sections had rails."""
        if not self.line.has_own_rails:
            return {}
        digest = lambda p: None if p is None else hashlib.sha1(np.concatenate([p.y, p.z]).tobytes()).hexdigest()  # noqa: E731
        return {"rails": [[digest(sec.rail_right), digest(sec.rail_left)] for sec in self.line.sections]}

    def _pairs(self, wheels, rails=None):
        """The four wheelsets' pairs on ``rails`` ((right, left) profiles; default the pair's)."""
        p = self.pair
        right, left = rails or (p.rail_right, p.rail_left)
        return [WheelRailPair(wheels[2 * w], right, wheels[2 * w + 1], left, p.inclination,
                              p.track_gauge, p.flange_back_spacing, p.wheel_radius_right, p.wheel_radius_left,
                              p.rail_placement, p.flange_split_right, p.flange_split_left) for w in range(4)]

    def _rail_sets(self, line):
        """The rail sets the line runs on and where: ([(right, left) profiles, ...] in order of first use,
        [(start [m], end [m], index of its set), ...] per run of sections on the same rails). Runs on
        rails with the same points share a set; a line without rails of its own is one run on the pair's."""
        sets, runs = [], []
        for run in line.rail_runs(self.pair.rail_right, self.pair.rail_left):
            index = next((k for k, (right, left) in enumerate(sets)
                          if same_points(right, run.rail_right) and same_points(left, run.rail_left)), None)
            if index is None:
                sets.append((run.rail_right, run.rail_left))
                index = len(sets) - 1
            runs.append((run.start, run.end, index))
        return sets, runs

    def _chunks(self, line):
        """The chunks of one pass: [(start [m], end [m], index of its rail set), ...]. `DEFAULT_CHUNKS` pieces
        cut at the section ends nearest to equal lengths, and cut again at every change of rail set, so
        that a chunk runs on one set of rails."""
        spans = list(line.spans())
        n = self.chunks or DEFAULT_CHUNKS
        targets = np.linspace(0, line.length, n + 1)
        ends = {min(spans, key=lambda sp: abs(sp.end - t)).end for t in targets[1:]}
        _, runs = self._rail_sets(line)
        ends = sorted(ends | {end for _, end, _ in runs})
        starts = [0.0] + ends[:-1]
        return [(a, b, next(k for start, end, k in runs if start <= a < end)) for a, b in zip(starts, ends)]

    def _stage_too_long(self, before, after, depth) -> bool:
        """Whether the stage that ran with wear ``before`` and led to wear ``after`` [kg per pass per section,
        wheel and bin] changed the wear rates by more than `rate_change_max` and can still be halved (its
        depth ``depth`` [m] above the wear step over 2 ** `MAX_HALVINGS`); see `wear_rate_change`."""
        if self.rate_change_max is None or depth <= self.wear_step / 2 ** MAX_HALVINGS * (1 + 1e-9):
            return False
        return (wear_rate_change(before, after) > self.rate_change_max
                or wheel_rate_change(before, after) > WHEEL_RATE_CHANGE_MAX)

    @staticmethod
    def _run_up_start(line, start: float, reach: float) -> float:
        """Where the simulation of a chunk that accumulates wear from ``start`` [m] begins [m].

        At least `LEAD_IN` before the leading wheelset reaches ``start``, and further back, by up to
        `MAX_RUN_UP`, to the last place where the whole vehicle stands on straight track: the run starts
        from the geometric state (`geometric_initial_state`: wheelsets centred, no creep), which is the
        vehicle's state on a straight but not in a curve. Started inside a curve on worn wheels, the
        wheelsets met the outer rails' flanges with the speed of an impact; on a steep worn flange face
        that counted as flange climb 3 m after the start (issue 14, item 5). A line without such a
        straight starts at the lead-in.
        """
        latest = start - reach - LEAD_IN
        found = line.straight_position(latest, reach + 1.0, latest - MAX_RUN_UP)
        return latest if found is None else found

    def run(self) -> MileageResult:
        vehicle, law = self._inputs()
        start_time = time.perf_counter()
        executor = LocalExecutor(self.workers) if (self.workers or 2) > 1 else SerialExecutor()
        try:
            return self._loop(vehicle, law, executor, start_time)
        finally:
            executor.close()

    def _loop(self, vehicle, law, executor, start_time) -> MileageResult:
        reference = [self.pair.wheel_right, self.pair.wheel_left] * 4
        start = list(self.start_wheels) if self.start_wheels is not None else list(reference)
        lo = min(p.y_range[0] for p in start + reference[:2])
        hi = max(p.y_range[1] for p in start + reference[:2])
        bins = Bins.covering(lo, hi, self.bin_width)
        flange_bins = (None if self.flange_wear_step is None else  # the bins of `flange_wear_step`
                       [bins.centres < flange_split(reference[k]) for k in range(8)])
        if self.section_length_max is None:
            line, weights = self.line, np.ones(len(self.line.sections))
        else:
            line, weights = self.line.condensed(self.section_length_max)
        spans = list(line.spans())
        bounds = np.array([sp.start for sp in spans] + [spans[-1].end])
        names = [sp.section.label for sp in spans]
        wheels = start
        radius = [self.pair.wheel_radius_right, self.pair.wheel_radius_left] * 4
        stage_distance, profiles, wear_list, passes, measures, timing, mass_errors = [0.0], [wheels], [], [], [], [], []
        stage_depths = []  # largest removal depth of each stage [m]
        uncut = []         # passes of each stage before a cut to end on `distance_max`: the next stage grows from them
        safety_list = []   # running-safety maxima of each stage's pass (`stage_safety`)
        measures.append([self._measures(wheels[k], reference[k]) for k in range(8)])
        folder = Path(self.folder) if self.folder else None
        fingerprint = self._fingerprint(vehicle, law)
        resumed = (self._resume(folder, fingerprint, lambda d: self._fingerprint(vehicle, law, True, d))
                   if folder else None)
        if resumed and self.distance_max is not None and resumed[0][-1] > self.distance_max * (1 + 1e-12):
            raise ConfigError(f"distance_max={self.distance_max / 1e3:g} km: {folder} already holds stages to "
                              f"{resumed[0][-1] / 1e3:g} km; ask for a distance beyond that, or use another "
                              "results folder")
        if resumed:
            (stage_distance, profiles, wear_list, passes, measures, timing, mass_errors, stage_depths,
             safety_list, uncut) = resumed
            wheels = profiles[-1]
        reach = vehicle.bogie_semi_spacing + vehicle.wheelbase_semi
        chunks = self._chunks(line)
        rail_sets = self._rail_sets(line)[0]
        result_limit = None
        stage = len(profiles) - 1
        retake = None      # (wear per pass, passes, table and dynamics time [s]) of a stage taken again
        ending = None      # ("limit", crossing) or ("distance", None): how the last stage ends the run, once checked
        runs = 0           # dynamics passes of this call, rejected stages included
        rejected = 0       # stages taken again with fewer passes
        if resumed and len(measures) >= 2:  # a resumed run that had already ended does not go on
            crossing = self._crossing(stage_distance, measures)
            done = self.distance_max is not None and stage_distance[-1] >= self.distance_max * (1 - 1e-12)
            if crossing and (self.rate_change_max is None or stage >= self.max_stages):
                result_limit, stage = crossing, self.max_stages
            elif done and self.rate_change_max is None:
                stage = self.max_stages
            elif crossing or done:  # its last stage is checked as an uninterrupted run checks it
                ending = ("limit", crossing) if crossing else ("distance", None)
        while stage < self.max_stages and runs < 2 * self.max_stages + 10:
            t0 = time.perf_counter()
            if retake is None:
                runs += 1
                tables = self._tables(executor, vehicle, [p for rails in rail_sets for p in self._pairs(wheels, rails)])
                t1 = time.perf_counter()
                # one packed model per rail set for the whole line (tables' patch data computed once), shared by
                # the chunks on those rails
                first, last = -reach - LEAD_IN - MAX_RUN_UP - 2.0, line.length + reach + 2.0
                line_grid = sample_line(line, first - reach, last + reach)
                irregularity_grid = sample_irregularity(self.irregularity, first, last)
                models = [pack(vehicle, tables[4 * k:4 * k + 4], line_grid, irregularity_grid, self.creep_model)
                          for k in range(len(rail_sets))]
                tasks = []
                for index, (a, b, rails) in enumerate(chunks):
                    model = models[rails]
                    sim_start, sim_end = self._run_up_start(line, a, reach), b + reach + 1.0
                    speed = float(line.speed(np.clip(a, 0, line.length)))
                    x0 = rest_on_rails(geometric_initial_state(vehicle, line, sim_start), vehicle, self.irregularity)
                    tasks.append({"model": model, "x0": x0, "s_end": sim_end, "method": self.method,
                                  "step": integration_step(model, speed, self.method), "speed": speed,
                                  "section_bounds": bounds, "bins": bins, "acc_start": a, "acc_end": b, "law": law,
                                  "distribution": self.wear_distribution, "chunk": index, "rail_set": rails,
                                  "vehicle": vehicle, "line": line})
                outputs = executor.map(_run_chunk, tasks)
                bad = [o for o in outputs if o["status"] not in (STATUS_OK, STATUS_LINE_END)]
                if bad:
                    raise RailwearError(f"stage {stage + 1}: the dynamics stopped in chunk {bad[0]['chunk']} "
                                        f"at s = {bad[0]['last_s']:.1f} m (status {bad[0]['status']}: "
                                        f"{STATUS_MESSAGES.get(bad[0]['status'], 'divergence')}); the profiles may "
                                        "have worn beyond what the contact model covers")
                # sections simulated shorter than they are stand for their whole length
                wear = sum(o["wear"] for o in outputs) * weights[:, None, None]
                safety = stage_safety(outputs, vehicle)
                t2 = time.perf_counter()
                if wear_list and self._stage_too_long(wear_list[-1], wear, stage_depths[-1]):
                    # the wear rate changed too much within the last stage: take it again with half its passes.
                    # The stage taken again reuses the discarded stage's pass and is charged both that pass and
                    # this one, which found the change, so that the stages' times add up to every pass run
                    discarded = timing[-1]
                    retake = (wear_list[-1], passes[-1] / 2, discarded["tables"] + t1 - t0,
                              discarded["dynamics"] + t2 - t1, safety_list[-1])
                    for history in (stage_distance, profiles, measures, wear_list, passes, timing, mass_errors,
                                    stage_depths, safety_list, uncut):
                        history.pop()
                    wheels = profiles[-1]
                    stage -= 1
                    ending = None
                    rejected += 1
                    continue
                if ending:  # the stage that ended the run holds: the run ends there
                    result_limit = ending[1]
                    break
            else:
                wear, half, table_time, dynamics_time, safety = retake
                t1, t2 = t0 - dynamics_time, t0
                t0 = t1 - table_time
            # one pass -> wear step
            per_wheel = wear.sum(axis=0)
            trial = [remove(wheels[k], bins, per_wheel[k], radius[k], self.smoothing_length) for k in range(8)]
            depth = max(float(r.depth_per_bin.max()) for r in trial)
            if depth <= 0:
                raise RailwearError("no wear on any wheel in one pass of the line: check the wear law and line")
            n_pass = self.wear_step / depth
            if self.flange_wear_step is not None:  # the flange's own, smaller step (`flange_wear_step`)
                flange_depth = max(float(r.depth_per_bin[flange_bins[k]].max(initial=0.0))
                                   for k, r in enumerate(trial))
                if flange_depth > 0:
                    n_pass = min(n_pass, self.flange_wear_step / flange_depth)
            if not passes and retake is None:  # the start profiles change fastest (`FIRST_STAGE_FRACTION`)
                n_pass *= self.first_stage_fraction
            if retake is not None:
                n_pass = half
            elif passes and self.rate_change_max is not None:  # grow at most twice the last stage's passes
                # (as planned: a stage cut to end on a distance does not shrink the run carried on from it)
                n_pass = min(n_pass, STAGE_GROWTH_MAX * uncut[-1])
            retake = None
            uncut.append(n_pass)
            if self.distance_max is not None:  # the last stage ends on the distance asked for
                n_pass = min(n_pass, (self.distance_max - stage_distance[-1]) / self.line.length)
            updates = [remove(wheels[k], bins, per_wheel[k] * n_pass, radius[k], self.smoothing_length)
                       for k in range(8)]
            new_wheels = [u.profile for u in updates]
            new_measures = [self._measures(new_wheels[k], reference[k]) for k in range(8)]
            t3 = time.perf_counter()
            wear_list.append(wear)
            safety_list.append(safety)
            passes.append(n_pass)
            stage_depths.append(n_pass * depth)
            mass_errors.append(max(abs(u.mass_error) for u in updates))
            timing.append({"tables": t1 - t0, "dynamics": t2 - t1, "wear and profile update": t3 - t2})
            stage_distance.append(stage_distance[-1] + n_pass * self.line.length)
            profiles.append(new_wheels)
            measures.append(new_measures)
            wheels = new_wheels
            stage += 1
            if folder:
                self._checkpoint(folder, fingerprint, stage_distance, profiles, wear_list, passes, measures, timing,
                                 mass_errors, stage_depths, safety_list, uncut)
            crossing = self._crossing(stage_distance, measures)
            if self.progress:
                self.progress(stage, self._fraction_of_limit(measures[0], new_measures), crossing)
            reached = self.distance_max is not None and stage_distance[-1] >= self.distance_max * (1 - 1e-12)
            if (crossing or reached) and (self.rate_change_max is None or stage >= self.max_stages):
                result_limit = crossing
                break
            if crossing or reached:  # the next pass checks this stage before the run ends on it
                ending = ("limit", crossing) if crossing else ("distance", None)
        mileage, limit, wheel = result_limit if result_limit else (None, None, None)
        reached = self.distance_max is not None and stage_distance[-1] >= self.distance_max * (1 - 1e-12)
        if result_limit:
            message = f"{limit} limit reached on {wheel} after {mileage / 1e3:.0f} km"
        elif reached:
            message = f"ran the {self.distance_max / 1e3:.0f} km asked for without reaching a wear limit"
        elif stage < self.max_stages:
            message = (f"no wear limit after {runs} passes of the dynamics ({len(profiles) - 1} stages kept, "
                       f"{rejected} taken again with fewer passes; {stage_distance[-1] / 1e3:.0f} km)")
        else:
            message = f"no wear limit within {self.max_stages} stages ({stage_distance[-1] / 1e3:.0f} km)"
        return MileageResult(mileage, limit, wheel, np.asarray(stage_distance), profiles, wear_list,
                             np.asarray(passes), measures, bins, names, timing, time.perf_counter() - start_time,
                             success=result_limit is not None or reached, message=message, mass_errors=mass_errors,
                             limits=self.limits, rejected_stages=rejected, safety_per_stage=safety_list)

    # ------------------------------------------------------------------ helpers
    def _tables(self, executor, vehicle, pairs) -> list:
        """The contact table of every pair, in order; pairs with the same content (`pair_fingerprint`: the
        four wheelsets' new wheels in the first stage) are built once and share the table, which is what
        building each again would give, bit for bit."""
        keys = [pair_fingerprint(p) for p in pairs]
        unique = list(dict.fromkeys(keys))
        first = {key: keys.index(key) for key in unique}
        built = executor.map(_build_table, [(pairs[first[key]], self.table_y_step, self.table_psi_step,
                                             self.normal_model, vehicle.youngs_modulus, vehicle.poisson_ratio)
                                            for key in unique])
        by_key = dict(zip(unique, built))
        return [by_key[key] for key in keys]

    @staticmethod
    def _measures(profile: Profile, reference: Profile) -> dict:
        """Every measure [m] of a wheel against its new profile (:func:`railwear.profiles.measures.measures`)."""
        return profile_measures(profile, reference)

    def _fraction_of_limit(self, new, measures) -> float:
        """How far the most worn wheel has come towards its nearest limit [-] (for the progress bar): per
        wheel and limit, the margin used since the start over the margin at the start."""
        start = [self.limits.margins_of(m) for m in new]
        now = [self.limits.margins_of(m) for m in measures]
        return max(1.0 - now[k][name] / start[k][name] for k in range(len(now)) for name in now[k])

    def _crossing(self, distance, measures):
        """(mileage [m], limit name, wheel name) at the first crossing, interpolated, or None.

        A limit is crossed on a wheel when its margin (`WearLimits.margins_of`) is positive at the
        second-last stage and zero or negative at the last; the mileage is interpolated linearly in the
        margin between the two stages, and of several crossings the first along the distance counts.
        """
        best = None
        prev = [self.limits.margins_of(m) for m in measures[-2]]
        cur = [self.limits.margins_of(m) for m in measures[-1]]
        for name in self.limits.active():
            for k in range(8):
                m0, m1 = prev[k][name], cur[k][name]
                if m1 <= 0 < m0:
                    s = distance[-2] + (distance[-1] - distance[-2]) * m0 / (m0 - m1)
                    if best is None or s < best[0]:
                        best = (float(s), name, WHEEL_NAMES[k])
        return best

    def _checkpoint(self, folder: Path, fingerprint, distance, profiles, wear, passes, measures, timing, errors,
                    depths, safety, uncut):
        folder.mkdir(parents=True, exist_ok=True)
        stage = len(profiles) - 1
        np.savez_compressed(folder / f"checkpoint_stage_{stage:03d}.npz",
                            y=np.stack([p.y for p in profiles[-1]]), z=np.stack([p.z for p in profiles[-1]]),
                            wear=wear[-1])
        state = {"fingerprint": fingerprint, "stages": stage, "distance": list(map(float, distance)),
                 "passes": list(map(float, passes)), "timing": timing, "mass_errors": list(map(float, errors)),
                 "measures": measures, "stage_depths": list(map(float, depths)), "safety": safety,
                 "passes_before_cut": list(map(float, uncut))}
        tmp = folder / "checkpoint.json.tmp"
        tmp.write_text(json.dumps(state), encoding="utf-8")
        tmp.replace(folder / "checkpoint.json")  # atomic: a kill never leaves a half-written checkpoint

    def _resume(self, folder: Path, fingerprint, legacy):
        """The stages checkpointed in ``folder``, or None. Its fingerprint must be ``fingerprint`` or, for a
        checkpoint written before 2026-12-25, ``legacy(distance_max)`` with the distance it was run to: this
        run's, none, or that of its last stage (a run that ended on its distance)."""
        path = folder / "checkpoint.json"
        if not path.is_file():
            return None
        state = json.loads(path.read_text(encoding="utf-8"))
        stored = state.get("fingerprint")
        last = state["distance"][-1]  # a distance in metres to the millimetre, as asked for, up to round-off
        if stored != fingerprint and stored not in {legacy(d) for d in (self.distance_max, None, last,
                                                                        round(last, 3))}:
            raise ConfigError(f"{folder} holds a checkpoint of other inputs; use another results folder or "
                              "delete checkpoint.json to start again")
        template = [self.pair.wheel_right, self.pair.wheel_left] * 4
        profiles, wear = [template], []
        for stage in range(1, state["stages"] + 1):
            with np.load(folder / f"checkpoint_stage_{stage:03d}.npz") as f:
                profiles.append([Profile(f["y"][k], f["z"][k], "wheel", template[k].name,
                                         template[k].source + "; worn") for k in range(8)])
                wear.append(f["wear"])
        # a checkpoint without the stages' depths (before 2026-12-20) lets every stage be taken again
        depths = state.get("stage_depths", [self.wear_step] * state["stages"])
        # a checkpoint without the passes' running safety (before 2026-12-24) has None for its stages
        safety = state.get("safety", [None] * state["stages"])
        # a checkpoint without them (before 2026-12-25, session 22) grows from the passes as they were cut
        uncut = state.get("passes_before_cut", state["passes"])
        return (state["distance"], profiles, wear, state["passes"], state["measures"], state["timing"],
                state["mass_errors"], depths, safety, uncut)
