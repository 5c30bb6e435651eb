"""The seed's optimisation figures: the path of the method of gradients over a map of mileage in the two
design variables (Fig. 8) and the distance run against tread wear for the start and the optimum (Fig. 7).
Axes in the case's units (kN/mm), km and mm."""

from __future__ import annotations

import numpy as np
from matplotlib.colors import LogNorm
from matplotlib.figure import Figure


def _label(variable) -> str:
    names = {"vehicle.primary_longitudinal_stiffness_kN_per_mm": "longitudinal guidance stiffness s_x",
             "vehicle.primary_lateral_stiffness_kN_per_mm": "lateral guidance stiffness s_y"}
    return f"{names.get(variable.path, variable.path)} [{variable.unit}]"


def plot_optimization_map(result) -> Figure:
    """Fig. 8: mileage [km] over the map's grid (log colour scale), every evaluation, the accepted path."""
    fig = Figure(figsize=(7, 5.5))
    ax = fig.add_subplot()
    if len(result.variables) == 1:
        return _plot_line_map(fig, ax, result)
    vx, vy = result.variables[0], result.variables[1]
    gx, gy = (np.asarray(g) for g in result.grid[:2])
    mileage = np.array([np.nan if r.get("mileage_km") is None else r["mileage_km"] for r in result.grid_records])
    z = mileage.reshape(gx.size, gy.size).T
    finite = np.isfinite(z)
    if finite.sum() >= 2:
        lo, hi = np.nanmin(z), np.nanmax(z)
        levels = np.geomspace(lo, hi * 1.0001, 12) if hi > lo else None
        filled = ax.contourf(gx, gy, z, levels=levels, norm=LogNorm(lo, hi) if levels is not None else None,
                             cmap="viridis")
        bar = fig.colorbar(filled, ax=ax, label="mileage [km] (optimisation fidelity)")
        ticks = np.geomspace(lo, hi, 6)
        bar.set_ticks(ticks, labels=[f"{t:,.0f}" for t in ticks])
        bar.minorticks_off()
    unstable = [r for r in result.grid_records if not r["feasible"]]
    if unstable:
        ax.plot([r["values"][vx.path] for r in unstable], [r["values"][vy.path] for r in unstable], "rx", ms=9,
                label="infeasible grid point")
    other = [e for e in result.evaluations if e["purpose"] != "map"]
    ax.plot([e["values"][vx.path] for e in other], [e["values"][vy.path] for e in other], ".", color="w",
            mec="k", ms=6, label="evaluations of the method")
    path = np.asarray(result.path)
    ax.plot(path[:, 0], path[:, 1], "-", color="orange", lw=1.8, label="accepted steps")
    for a, b in zip(path[:-1], path[1:]):
        ax.annotate("", xy=b[:2], xytext=a[:2], arrowprops={"arrowstyle": "->", "color": "orange", "lw": 1.8})
    start = [result.start["values"][v.path] for v in (vx, vy)]
    # markers on a bound (the optimum often is) drawn whole over the axes' edge
    ax.plot(*start, "o", color="orange", mec="k", ms=8, clip_on=False, zorder=5,
            label=f"start {result.start['mileage_km']:.0f} km")
    if not np.allclose(path[0, :2], start):  # the path starts at the map's best design ([optimize] start_from_map)
        ax.plot(*path[0, :2], "D", color="orange", mec="k", ms=7, clip_on=False, zorder=5,
                label="path start: best of the map")
    ax.plot(*path[-1, :2], "*", color="red", mec="k", ms=14, clip_on=False, zorder=6,
            label=f"optimum {result.optimum['mileage_km']:.0f} km (gain {result.gain:.2f})")
    ax.set_xlabel(_label(vx))
    ax.set_ylabel(_label(vy))
    ax.set_xlim(vx.lower, vx.upper)
    ax.set_ylim(vy.lower, vy.upper)
    ax.legend(fontsize=7, loc="upper right")
    ax.set_title("optimisation of the axlebox-guidance stiffnesses (seed Fig. 8)", fontsize=9)
    return fig


def _plot_line_map(fig, ax, result) -> Figure:
    """Fig. 8 for one design variable: mileage over the grid, the evaluations and the path."""
    v = result.variables[0]
    grid = [(r["values"][v.path], r["mileage_km"]) for r in result.grid_records if r.get("mileage_km")]
    if grid:
        ax.semilogy(*zip(*grid), "o-", color="0.5", label="map")
    points = [(e["values"][v.path], e["mileage_km"]) for e in result.evaluations
              if e["purpose"] != "map" and e.get("mileage_km")]
    ax.semilogy(*zip(*points), ".", color="k", label="evaluations of the method")
    ax.semilogy(result.optimum["values"][v.path], result.optimum["mileage_km"], "*", color="red", ms=14,
                label=f"optimum (gain {result.gain:.2f})")
    ax.set_xlabel(_label(v))
    ax.set_ylabel("mileage [km] (optimisation fidelity)")
    ax.grid(True, lw=0.3)
    ax.legend(fontsize=7)
    return fig


def plot_start_and_optimum(result) -> Figure:
    """Fig. 7: distance run [km] against the largest radial wear at the measuring circle of any wheel minus
    its limit [mm]."""
    fig = Figure(figsize=(6.5, 4.2))
    ax = fig.add_subplot()
    for record, name, style in ((result.start, "start", "o-"), (result.optimum, "optimum", "s-")):
        if not record.get("radial_tread_wear_mm"):
            continue
        wear = np.max(np.asarray(record["radial_tread_wear_mm"]), axis=1)
        limit = record["radial_tread_wear_limit_mm"]
        design = ", ".join(f"{record['values'][v.path]:.3g}" for v in result.variables)
        # with irregularity seeds: the stages of the lowest seed, the mileage the mean over the seeds
        shown = ""
        if record.get("seeds"):
            own = next(s["mileage_km"] for s in record["seeds"] if s["seed"] == record["shown_seed"])
            shown = f" (stages of seed {record['shown_seed']}: {own:.0f} km)"
        ax.plot(wear - limit, record["stage_distance_km"], style, ms=3, lw=1.0,
                label=f"{name} ({design} {result.variables[0].unit}): {record['mileage_km']:.0f} km{shown}")
    ax.axvline(0.0, color="k", lw=0.6)
    ax.set_xlabel("largest radial wear at the measuring circle minus its limit [mm]")
    ax.set_ylabel("distance run [km]")
    ax.grid(True, lw=0.3)
    ax.legend(fontsize=7)
    seeds = getattr(result, "seeds", None)
    ax.set_title(f"mileage of the start and the optimum: gain {result.gain:.2f} (seed Fig. 7)"
                 + (f"\nmileage: geometric mean over irregularity seeds {', '.join(map(str, seeds))}; stages: the "
                    "lowest seed's" if seeds else ""), fontsize=9)
    return fig
