"""The seed's wear figures: wear along the profile (Figs. 3, 5), profile evolution (Fig. 6), mileage
as a function of tread wear (Fig. 7). Axes in mm, mg, km."""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure

_WHEELS = ((0, "wheelset 1 right"), (1, "wheelset 1 left"))



def plot_wear_distribution(result) -> Figure:
    """Fig. 3: wear per 1 mm bin for the new and the most worn profile, leading wheelset, with profiles."""
    fig = Figure(figsize=(8, 6))
    axes = fig.subplots(2, 1, sharex=True)
    centres = result.bins.centres * 1e3
    last = len(result.wear_per_pass) - 1
    for ax, (k, name) in zip(axes, _WHEELS):
        ax.plot(centres, result.wear_per_bin(0)[k] * 1e6, "-", label="new profile")
        ax.plot(centres, result.wear_per_bin(last)[k] * 1e6, "--", label=f"worn profile (stage {last})")
        ax.set_ylabel(f"{name}\nwear per pass per bin [mg]")
        twin = ax.twinx()
        for stage, style in ((0, "-"), (last, "--")):
            p = result.profiles[stage][k]
            twin.plot(p.y * 1e3, p.z * 1e3, style, color="0.6", lw=0.8)
        twin.set_ylabel("profile z [mm]", color="0.5")
        ax.grid(True, lw=0.3)
        ax.legend(fontsize=8)
    axes[-1].set_xlabel("lateral coordinate on the wheel y [mm] (flange at negative y)")
    return fig


def plot_wear_stages(result) -> Figure:
    """Fig. 5: wear distribution of the leading right wheel at intermediate stages."""
    fig = Figure(figsize=(7, 4))
    ax = fig.add_subplot()
    n = len(result.wear_per_pass)
    for stage in sorted(set(np.linspace(0, n - 1, min(n, 6)).astype(int))):
        ax.plot(result.bins.centres * 1e3, result.wear_per_bin(stage)[0] * 1e6,
                label=f"stage {stage} ({result.stage_distance[stage] / 1e3:.0f} km)")
    ax.set_xlabel("lateral coordinate on the wheel y [mm]")
    ax.set_ylabel("wear per pass per bin [mg]")
    ax.set_title("wheelset 1 right", fontsize=9)
    ax.grid(True, lw=0.3)
    ax.legend(fontsize=7)
    return fig


def plot_profile_evolution(result) -> Figure:
    """Fig. 6: the leading wheels' profiles in stages up to the limit."""
    fig = Figure(figsize=(8, 6))
    axes = fig.subplots(2, 1, sharex=True)
    n = len(result.profiles)
    for ax, (k, name) in zip(axes, _WHEELS):
        for stage in sorted(set(np.linspace(0, n - 1, min(n, 6)).astype(int))):
            p = result.profiles[stage][k]
            ax.plot(p.y * 1e3, p.z * 1e3, lw=0.9, label=f"{result.stage_distance[stage] / 1e3:.0f} km")
        ax.set_ylabel(f"{name}\nz [mm]")
        ax.grid(True, lw=0.3)
        ax.legend(fontsize=7, ncol=3)
    axes[-1].set_xlabel("lateral coordinate y [mm]")
    return fig


def plot_mileage_vs_wear(result) -> Figure:
    """Fig. 7: distance run as a function of the tread wear's distance to its limit (-5 mm .. 0)."""
    fig = Figure(figsize=(6, 4))
    ax = fig.add_subplot()
    limit = result.limits.radial_tread_wear * 1e3 if getattr(result, "limits", None) else 5.0
    for k, name in enumerate(("wheelset 1 right", "wheelset 1 left", "wheelset 2 right", "wheelset 2 left",
                              "wheelset 3 right", "wheelset 3 left", "wheelset 4 right", "wheelset 4 left")):
        wear = np.array([m[k]["radial tread wear [m]"] for m in result.measures]) * 1e3
        ax.plot(wear - limit, result.stage_distance / 1e3, marker="o", ms=2, lw=0.8, label=name)
    ax.axvline(0.0, color="k", lw=0.6)
    ax.set_xlabel(f"radial tread wear minus its {limit:g} mm limit [mm]")
    ax.set_ylabel("distance run [km]")
    ax.grid(True, lw=0.3)
    ax.legend(fontsize=6, ncol=2)
    if result.mileage:
        ax.set_title(f"mileage {result.mileage / 1e3:.0f} km ({result.limit_reached}, {result.wheel_reaching_limit})",
                     fontsize=9)
    return fig
