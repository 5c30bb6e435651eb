"""Command line: a thin layer that parses options, calls the public API and writes results.

Errors of railwear (bad input, no contact, ...) are printed as one clear message with exit code 2, never
as a traceback.
"""

from __future__ import annotations

import json
import sys
import warnings
from pathlib import Path

import click
from rich.console import Console
from rich.markup import escape
from rich.table import Table

from railwear import __version__
from railwear.errors import ConfigError, RailwearError, RailwearWarning

console = Console(stderr=True)


class _Group(click.Group):
    """Click group that turns railwear errors into a one-line message and exit code 2, and railwear's
    warnings into 'warning:' lines on stderr."""

    def invoke(self, ctx):
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always", RailwearWarning)
            try:
                return super().invoke(ctx)
            except RailwearError as exc:
                console.print(f"[bold red]error:[/] {escape(str(exc))}", highlight=False, soft_wrap=True)
                ctx.exit(2)
            finally:
                for warning in caught:
                    if issubclass(warning.category, RailwearWarning):
                        console.print(f"[bold yellow]warning:[/] {escape(str(warning.message))}", highlight=False,
                                      soft_wrap=True)
                    else:  # not ours: on to the filters and handlers outside
                        warnings.warn_explicit(warning.message, warning.category, warning.filename, warning.lineno)


@click.group(cls=_Group)
@click.version_option(__version__, prog_name="railwear")
def cli():
    """railwear: wheel wear, mileage between re-profilings and optimum axlebox-guidance stiffnesses."""


# --------------------------------------------------------------------------- helpers

def _ensure_compiled() -> None:
    """The first run of an installation compiles the numba kernels (railwear.compilation), with a message,
    before any study starts its workers."""
    from railwear.compilation import ensure_compiled

    def announce(message):
        console.print(message, highlight=False)

    with console.status("checking the compiled kernels ..."):
        ensure_compiled(announce)


def _mm_list(text: str, option: str) -> list[float]:
    try:
        values = [float(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise ConfigError(f"{option}={text!r} must be a comma-separated list of numbers in mm") from None
    if not values:
        raise ConfigError(f"{option} is empty; give e.g. 1,2,3 (mm)")
    return [v * 1e-3 for v in values]


def _pair_options(f):
    """Options shared by the commands that place a wheelset on a track."""
    options = [
        click.option("--wheel", default="S1002", show_default=True,
                     help="Right wheel (and left, unless --wheel-left): built-in name or profile file."),
        click.option("--wheel-left", default=None, help="Left wheel, if it differs."),
        click.option("--rail", default="54E1", show_default=True,
                     help="Right rail (and left, unless --rail-left): built-in name or profile file."),
        click.option("--rail-left", default=None, help="Left rail, if it differs."),
        click.option("--inclination", default="1/40", show_default=True, help="Rail inclination: 1/40, 1/20 or none."),
        click.option("--gauge-mm", type=float, default=1435.0, show_default=True,
                     help="Track gauge [mm], 14 mm below the rail crests."),
        click.option("--back-to-back-mm", type=float, default=1360.0, show_default=True,
                     help="Flange-back spacing [mm]."),
        click.option("--wheel-diameter-mm", type=float, default=920.0, show_default=True,
                     help="Nominal rolling-circle diameter of the right wheel [mm]."),
        click.option("--wheel-diameter-left-mm", type=float, default=None,
                     help="Left wheel diameter [mm] (default: as the right)."),
        click.option("--rail-placement", type=click.Choice(["gauge", "wheel-frame"]), default="gauge",
                     show_default=True,
                     help="'wheel-frame' for rails whose coordinates are already in the wheel frame "
                          "(EN 15302 S-UIC519-A)."),
    ]
    for option in reversed(options):
        f = option(f)
    return f


def _make_pair(wheel, wheel_left, rail, rail_left, inclination, gauge_mm, back_to_back_mm,
               wheel_diameter_mm, wheel_diameter_left_mm, rail_placement):
    from railwear.contact.geometry import WheelRailPair
    from railwear.profiles import load_profile

    for option, value, side in (("--wheel-diameter-mm", wheel_diameter_mm, "right"),
                                ("--wheel-diameter-left-mm", wheel_diameter_left_mm, "left")):
        if value is not None and not 400.0 <= value <= 1400.0:  # WheelRailPair's radii 0.2..0.7 m
            raise ConfigError(f"{option}={value:g} mm is outside the allowed 400..1400 mm (rolling-circle "
                              f"diameter of the {side} wheel)")
    right_wheel = load_profile(wheel, kind="wheel")
    right_rail = load_profile(rail, kind="rail")
    return WheelRailPair(
        right_wheel, right_rail,
        wheel_left=load_profile(wheel_left, kind="wheel") if wheel_left else None,
        rail_left=load_profile(rail_left, kind="rail") if rail_left else None,
        inclination=inclination, track_gauge=gauge_mm * 1e-3, flange_back_spacing=back_to_back_mm * 1e-3,
        wheel_radius_right=wheel_diameter_mm * 0.5e-3,
        wheel_radius_left=None if wheel_diameter_left_mm is None else wheel_diameter_left_mm * 0.5e-3,
        rail_placement=rail_placement.replace("-", "_"))


def _print_json(data) -> None:
    click.echo(json.dumps(data, indent=2))


# --------------------------------------------------------------------------- profile

@cli.group()
def profile():
    """Inspect wheel and rail profiles."""


@profile.command("show")
@click.argument("name_or_file")
@click.option("--kind", type=click.Choice(["wheel", "rail"]), default=None,
              help="Kind of a profile file that does not say it.")
@click.option("--unit", type=click.Choice(["mm", "m"]), default=None, help="Unit of a file that does not say it.")
@click.option("--json", "as_json", is_flag=True, help="Print a JSON summary to stdout.")
@click.option("--plot", "plot_file", type=click.Path(dir_okay=False), default=None,
              help="Write a figure of the profile (PNG, or SVG by suffix).")
def profile_show(name_or_file, kind, unit, as_json, plot_file):
    """Show a built-in profile or a profile file: extent, source and, for wheels, Sh, Sd and qR.

    A measured file (MiniProf .whl/.ban/.mpt, VAMPIRE .whe/.rai) is conditioned first (see `profile
    clean`), and its header's metadata (car, axle, wheel, side, date, instrument) is shown.
    """
    from railwear.profiles import load_profile, measures

    prof = load_profile(name_or_file, kind=kind, unit=unit)
    info = _profile_info(prof)
    wheel_measures = measures(prof) if prof.kind == "wheel" else {}
    info.update({k.replace("[m]", "[mm]"): round(v * 1e3, 4) for k, v in wheel_measures.items()})
    measured = prof.metadata.get("measured")
    if measured:
        info["measured"] = {k: v for k, v in measured.items() if k != "header"}
    if plot_file:
        from railwear.plotting import plot_profile

        plot_profile(prof, wheel_measures).savefig(plot_file, dpi=150, bbox_inches="tight")
        info["plot"] = str(plot_file)
    _print_profile_summary(info, f"profile {prof.name}", as_json)


def _profile_info(prof) -> dict:
    lo, hi = prof.y_range
    return {"name": prof.name, "kind": prof.kind, "source": prof.source, "points": int(prof.y.size),
            "lateral_range_mm": [round(lo * 1e3, 4), round(hi * 1e3, 4)],
            "vertical_range_mm": [round(float(prof.z.min()) * 1e3, 4), round(float(prof.z.max()) * 1e3, 4)]}


def _print_profile_summary(info: dict, title: str, as_json: bool) -> None:
    if as_json:
        _print_json(info)
        return
    table = Table(title=title, show_header=False)
    rows = [(k, v) for k, v in info.items() if k != "conditioning"]
    rows += [(f"conditioning: {k}", v) for k, v in info.get("conditioning", {}).items()]
    for key, value in rows:
        table.add_row(escape(key), escape(json.dumps(value) if isinstance(value, (dict, list)) else str(value)))
    Console().print(table)


@profile.command("clean")
@click.argument("name_or_file")
@click.option("--kind", type=click.Choice(["wheel", "rail"]), default=None,
              help="Kind of a profile file that does not say it.")
@click.option("--unit", type=click.Choice(["mm", "m"]), default=None, help="Unit of a file that does not say it.")
@click.option("--out", "out_file", type=click.Path(dir_okay=False), default=None,
              help="Write the conditioned profile: CSV (.csv/.txt/.dat) or SIMPACK (.prw/.prr) by suffix.")
@click.option("--json", "as_json", is_flag=True, help="Print the conditioning report as JSON to stdout.")
def profile_clean(name_or_file, kind, unit, out_file, as_json):
    """Condition a measured profile and report each step.

    Zig-zags and outliers are repaired, a self-crossing profile is refused, a wheel is oriented by its
    flange back (a rail gets its origin at the crest), the points are smoothed (Savitzky-Golay, 2 mm along
    the arc length) and resampled every 0.1 mm of arc length, and what the other body cannot touch is
    dropped. A measured file (MiniProf, VAMPIRE) gets this when it is read; any other profile (CSV,
    SIMPACK, built-in) is conditioned here from its own points.
    """
    from railwear.profiles import load_profile, measures, write_profile
    from railwear.profiles.conditioning import condition_profile, is_conditioned

    prof = load_profile(name_or_file, kind=kind, unit=unit)
    if not is_conditioned(prof):
        prof = condition_profile(prof)
    info = _profile_info(prof)
    if prof.kind == "wheel":
        info.update({k.replace("[m]", "[mm]"): round(v * 1e3, 4) for k, v in measures(prof).items()})
    info["conditioning"] = prof.metadata["conditioning"]
    if out_file:
        write_profile(prof, out_file)
        info["written"] = str(out_file)
    _print_profile_summary(info, f"profile {prof.name}: conditioning", as_json)


# --------------------------------------------------------------------------- contact

@cli.command()
@_pair_options
@click.option("--out", "out_dir", type=click.Path(file_okay=False), default="results/contact", show_default=True,
              help="Results folder.")
@click.option("--json", "as_json", is_flag=True, help="Print the JSON summary to stdout.")
def contact(out_dir, as_json, **pair_options):
    """Build the contact table of a wheel-rail pair; write it with Delta r, contact position and angle plots."""
    _run_contact_study(_make_pair(**pair_options), out_dir, as_json)


def _run_contact_study(pair, out_dir, as_json):
    from railwear.contact.study import ContactStudy
    from railwear.io.results import Stopwatch

    _ensure_compiled()
    clock = Stopwatch()
    with console.status("building the contact table ..."):
        result = ContactStudy(pair).run()
        files = result.save(out_dir)
    report = _finish(out_dir, "contact", clock, extra={"pair": pair.describe()})
    summary = result.summary()
    if as_json:
        _print_json(dict(summary, results_folder=str(out_dir)))
        return
    table = Table(title=f"equivalent conicity, {pair.wheel_right.name} on {pair.rail_right.name}")
    table.add_column("amplitude [mm]", justify="right")
    table.add_column("EN 15302 (no roll) [-]", justify="right")
    table.add_column("rigid wheelset [-]", justify="right")
    for a, c, r in zip(summary["amplitude_mm"], summary["equivalent_conicity"],
                       summary["equivalent_conicity_with_roll"]):
        table.add_row(f"{a:g}", f"{c:.3f}", f"{r:.3f}")
    out = Console()
    out.print(table)
    grid = summary["table"]
    out.print(f"flange contact from y = {summary['flange_contact_from_lateral_shift_mm']} mm; table over "
              f"y {grid['lateral_shift_mm'][0]:g}..{grid['lateral_shift_mm'][1]:g} mm (step "
              f"{grid['lateral_shift_mm'][2]:g} mm), psi {grid['yaw_mrad'][0]:g}..{grid['yaw_mrad'][1]:g} mrad; "
              f"{len(files)} files written to {out_dir} in {summary['wall_time_s']} s; report {report}",
              highlight=False)


@cli.command()
@_pair_options
@click.option("--amplitudes-mm", default="1,2,3,4,5,6", show_default=True, help="Amplitudes [mm], comma-separated.")
@click.option("--with-roll", is_flag=True,
              help="Rigid wheelset whose roll makes both wheels touch, instead of each wheel on its own rail.")
@click.option("--json", "as_json", is_flag=True, help="Print a JSON result to stdout.")
@click.option("--out", "out_dir", type=click.Path(file_okay=False), default="results/conicity", show_default=True,
              help="Results folder.")
def conicity(amplitudes_mm, with_roll, as_json, out_dir, **pair_options):
    """Equivalent conicity by EN 15302 (non-linear Klingel equation from the Delta r curve).

    Different wheel diameters (--wheel-diameter-left-mm) and a left wheel or rail of its own (--wheel-left,
    --rail-left) move the equilibrium sideways; the motion of each amplitude is given, and amplitudes whose
    motion goes beyond flange contact are marked, with a warning."""
    import warnings

    from railwear.contact.conicity import FlangeContactWarning
    from railwear.contact.study import ConicityStudy
    from railwear.io.results import Stopwatch

    amplitudes = _mm_list(amplitudes_mm, "--amplitudes-mm")
    bad = [a * 1e3 for a in amplitudes if not a > 0]
    if bad:
        raise ConfigError(f"--amplitudes-mm={amplitudes_mm!r}: every amplitude must be > 0 mm, got {bad[0]:g}")
    _ensure_compiled()
    clock = Stopwatch()
    pair = _make_pair(**pair_options)
    folder = Path(out_dir)
    with warnings.catch_warnings():  # printed below from the result, once, also with --json
        warnings.simplefilter("ignore", FlangeContactWarning)
        conicity_result = ConicityStudy(pair, tuple(amplitudes), with_roll).run()
    conicity_result.save(folder)
    report = _finish(folder, "conicity", clock, extra={"pair": pair.describe()})
    result = dict(conicity_result.summary(), results_folder=str(folder), report=str(report))
    for message in result["warnings"]:
        console.print(f"[bold yellow]warning:[/] {escape(message)}", highlight=False, soft_wrap=True)
    if as_json:
        _print_json(result)
        return
    table = Table(title=f"equivalent conicity: {result['method']}")
    table.add_column("amplitude [mm]", justify="right")
    table.add_column("tan(gamma_e) [-]", justify="right")
    table.add_column("Delta r(y) [mm]", justify="right")
    table.add_column("motion y [mm]", justify="right")
    table.add_column("beyond flange contact", justify="center")
    for a, c, d, lo, hi, beyond in zip(result["amplitude_mm"], result["equivalent_conicity"],
                                       result["delta_r_at_amplitude_mm"], result["motion_y_min_mm"],
                                       result["motion_y_max_mm"], result["beyond_flange_contact"]):
        table.add_row(f"{a:g}", f"{c:.4f}", f"{d:.4f}", f"{lo:.2f}..{hi:.2f}", "yes" if beyond else "")
    out = Console()
    out.print(table)
    flange = result["flange_contact_from_lateral_shift_mm"]
    closes = ", ".join(f"{side} y = {flange[side]:g} mm" for side in ("right", "left") if flange[side] is not None)
    out.print(f"equilibrium y = {result['equilibrium_lateral_shift_mm']:.3f} mm; flange contact from "
              f"{closes or 'beyond the Delta r curve'}; report {report}", highlight=False)


# --------------------------------------------------------------------------- simulate / stability

def _case_options(f):
    f = click.option("--set", "overrides", multiple=True, metavar="SECTION.KEY=VALUE",
                     help="Override a case key, e.g. --set vehicle.primary_longitudinal_stiffness_kN_per_mm=2")(f)
    f = click.option("--json", "as_json", is_flag=True, help="Print the JSON summary to stdout.")(f)
    return f


def _write_resolved(case, out_dir: Path):
    out_dir.mkdir(parents=True, exist_ok=True)
    (out_dir / "case.toml").write_text(case.resolved_toml(), encoding="utf-8")


def _finish(folder, command: str, clock, case=None, extra=None) -> Path:
    """Every results folder ends with metadata.json and a self-contained report.html."""
    from railwear.io.results import write_metadata
    from railwear.report import build_report

    write_metadata(folder, command, clock.elapsed, case, extra)
    return build_report(folder)


@cli.command()
@click.argument("case_file")
@click.option("--out", "out_dir", type=click.Path(file_okay=False), default="results/simulate", show_default=True,
              help="Results folder.")
@_case_options
def simulate(case_file, out_dir, as_json, overrides):
    """Run the vehicle along the case's line (CASE_FILE or 'default'); write time histories and plots."""
    from railwear.io.case import Case
    from railwear.io.results import Stopwatch

    clock = Stopwatch()
    case = Case.load(case_file, overrides)
    _ensure_compiled()
    with console.status("building the contact table and integrating ..."):
        result = case.simulation().run()
    folder = Path(out_dir)
    _write_resolved(case, folder)
    files = result.save(folder)
    report = _finish(folder, "simulate", clock, case)
    summary = dict(result.summary(), results_folder=str(folder), files=[p.name for p in files] + ["case.toml"],
                   report=str(report))
    if as_json:
        _print_json(summary)
    else:
        from railwear.dynamics.safety import NADAL_LIMIT

        safety = (f"; max (Y/Q)2m {summary['max_Y_over_Q']} (limit {NADAL_LIMIT}), max (Sum Y)2m "
                  f"{summary['max_track_shift_force_kN']} kN (limit "
                  f"{result.safety['limits']['track shift force 2m [N]'] / 1e3:.1f} kN), max wheel unloading "
                  f"{summary['max_wheel_unloading']} (per section class: running_safety.csv)"
                  if summary["max_Y_over_Q"] is not None else "")
        Console().print(f"{result.message}: {summary['distance_m'][1] - summary['distance_m'][0]:.0f} m in "
                        f"{summary['wall_time_s']} s ({summary['real_time_factor']} x real time){safety}; max "
                        f"flange force {summary['max_flange_force_kN']} kN; report {report}", highlight=False)
    return 0 if result.success else 1


@cli.command()
@click.argument("case_file")
@click.option("--out", "out_dir", type=click.Path(file_okay=False), default="results/stability", show_default=True,
              help="Results folder.")
@_case_options
def stability(case_file, out_dir, as_json, overrides):
    """Critical speed: eigenvalues of the linearised vehicle on straight track over a speed range."""
    from railwear.io.case import Case
    from railwear.io.results import Stopwatch

    clock = Stopwatch()
    case = Case.load(case_file, overrides)
    _ensure_compiled()
    with console.status("eigenvalues over speed ..."):
        result = case.stability().run()
    folder = Path(out_dir)
    _write_resolved(case, folder)
    result.save(folder)
    summary = result.summary()
    report = _finish(folder, "stability", clock, case)
    if as_json:
        _print_json(dict(summary, results_folder=str(folder), report=str(report)))
    else:
        Console().print(f"{result.message}; least damping ratio up to {result.reference_speed * 3.6:.0f} km/h: "
                        f"{result.least_damping_ratio:.3f}; kick checks: "
                        + ", ".join(f"{c['speed_kmh']} km/h {'decays' if c['decays'] else 'does not decay'}"
                                    for c in result.nonlinear_checks) + f"; report {report}", highlight=False)


@cli.command()
@click.argument("case_file")
@click.option("--out", "out_dir", type=click.Path(file_okay=False), default="results/mileage", show_default=True,
              help="Results folder (also the checkpoint: a run started again there resumes).")
@click.option("--workers", type=int, default=None, help="Worker processes (default: all cores).")
@click.option("--distance", "distance_km", type=click.FloatRange(min=0.0, min_open=True), default=None,
              help="Stop at this distance [km], the last stage cut to end on it (e.g. a measured wheel's); run "
                   "again in the same --out with a larger distance, or without it, to carry on.")
@_case_options
def mileage(case_file, out_dir, workers, distance_km, as_json, overrides):
    """Wear the wheels stage by stage along the case's line until a wear limit: the mileage."""
    from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn, TimeRemainingColumn

    from railwear.io.case import Case
    from railwear.io.results import Stopwatch

    clock = Stopwatch()
    case = Case.load(case_file, overrides)
    _ensure_compiled()
    folder = Path(out_dir)
    _write_resolved(case, folder)
    with Progress(TextColumn("[bold]mileage[/] {task.description}"), BarColumn(), TextColumn("{task.percentage:>3.0f} %"),
                  TimeElapsedColumn(), TimeRemainingColumn(), console=console, transient=not sys.stderr.isatty()) as bar:
        task = bar.add_task("building tables ...", total=1.0)

        def progress(stage, fraction, crossing):
            bar.update(task, completed=min(fraction, 1.0),
                       description=f"stage {stage}: {fraction * 100:.0f} % of the nearest wear limit")

        prediction = case.mileage_prediction(workers=workers, folder=folder, progress=progress)
        prediction.distance_max = None if distance_km is None else distance_km * 1e3
        result = prediction.run()
    files = result.save(folder)
    report = _finish(folder, "mileage", clock, case)
    summary = dict(result.summary(), results_folder=str(folder), files=[p.name for p in files], report=str(report))
    if as_json:
        _print_json(summary)
    else:
        again = f" ({summary['rejected_stages']} taken again)" if summary.get("rejected_stages") else ""
        Console().print(f"{result.message}; {summary['stages']} stages{again} in {summary['wall_time_s']} s; "
                        f"report {report}", highlight=False)
    return 0 if result.success else 1


# --------------------------------------------------------------------------- compare

@cli.command()
@click.argument("predicted")
@click.argument("measured", nargs=-1, required=True)
@click.option("--wheel", "wheels", multiple=True, metavar="NAME",
              help="Wheel of a mileage results folder ('wheelset 1 left'): once for every MEASURED file, or once "
                   "per file in their order. Default: the most worn wheel of the stage.")
@click.option("--stage", type=int, default=None, help="Stage of the mileage results folder (default: the last).")
@click.option("--reference", default=None,
              help="New wheel for the radial wear: built-in name or file (default: the folder's stage-0 profile "
                   "of the wheel; S1002 for a PREDICTED profile).")
@click.option("--unit", type=click.Choice(["mm", "m"]), default=None, help="Unit of profile files that do not say it.")
@click.option("--out", "out_dir", type=click.Path(file_okay=False), default="results/compare", show_default=True,
              help="Results folder (with several MEASURED files: one subfolder each).")
@click.option("--json", "as_json", is_flag=True, help="Print the JSON summary to stdout.")
def compare(predicted, measured, wheels, stage, reference, unit, out_dir, as_json):
    """Predicted against measured wheel profiles: normal distance (tread, flange), Sd, Sh, qR, radial wear.

    PREDICTED is a wheel profile (built-in name or file) or a mileage results folder; MEASURED one or more
    wheel profile files.
    """
    from railwear.io.results import Stopwatch
    from railwear.profiles import load_profile
    from railwear.profiles.compare import compare_profiles
    from railwear.report import build_report

    clock = Stopwatch()
    measured_profiles = [load_profile(m, kind="wheel", unit=unit) for m in measured]
    labels = [Path(m).name for m in measured]
    ref = load_profile(reference, kind="wheel", unit=unit) if reference else None
    if Path(predicted).is_dir():
        from railwear.mileage.stages import compare_stage

        results = compare_stage(predicted, measured_profiles, wheels, stage, ref, measured_labels=labels)
    else:
        if wheels or stage is not None:
            raise ConfigError(f"--wheel and --stage choose a wheel of a mileage results folder; PREDICTED "
                              f"{predicted!r} is a profile")
        predicted_profile = load_profile(predicted, kind="wheel", unit=unit)
        results = [compare_profiles(predicted_profile, m, ref, predicted_label=Path(predicted).name,
                                    measured_label=label) for m, label in zip(measured_profiles, labels)]
    out = Path(out_dir)
    folders = [out] if len(results) == 1 else [out / f"{i + 1:02d}_{Path(m).stem}" for i, m in enumerate(measured)]
    summaries = []
    for result, folder in zip(results, folders):
        result.save(folder)
        report = _finish(folder, "compare", clock)
        summaries.append(dict(result.summary(), results_folder=str(folder), report=str(report)))
    if len(results) > 1:
        build_report(out)  # one page over the comparisons
    if as_json:
        _print_json(summaries[0] if len(summaries) == 1 else {"comparisons": summaries, "results_folder": str(out)})
        return 0
    console_out = Console()
    for result, summary in zip(results, summaries):
        table = Table(title=f"{result.predicted_label} against {result.measured_label}: normal distance [mm] "
                            "(+ the prediction lacks material, - excess)")
        for column in ("region", "max", "at y", "min", "at y", "rms", "mean", "points"):
            table.add_column(column, justify="left" if column == "region" else "right")
        for region, stats in summary["normal_distance"].items():
            formats = {"max_mm": "+.3f", "max_at_y_mm": ".1f", "min_mm": "+.3f", "min_at_y_mm": ".1f", "rms_mm": ".3f",
                       "mean_mm": "+.3f"}
            table.add_row(region.replace("_", " "), *("-" if stats[k] is None else format(stats[k], f)
                                                      for k, f in formats.items()), str(stats["points"]))
        console_out.print(table)
        table = Table(title=f"wheel measures [mm] (reference {result.reference_label})")
        for column in ("quantity", "predicted", "measured", "predicted - measured"):
            table.add_column(column, justify="left" if column == "quantity" else "right")
        for key, values in summary["measures_mm"].items():
            table.add_row(key.replace("_", " "), *(format(values[k], f) for k, f in (
                ("predicted", ".3f"), ("measured", ".3f"), ("predicted_minus_measured", "+.3f"))))
        console_out.print(table)
        for note in summary["notes"]:
            console_out.print(f"note: {note}", highlight=False)
        console_out.print(f"flange: y < {summary['flange_split_y_mm']:g} mm (the measured wheel's flange root); "
                          f"results {summary['results_folder']}, report {summary['report']}", highlight=False)
    return 0


# --------------------------------------------------------------------------- optimize

def _executor_options(f):
    f = click.option("--dask-local", type=int, default=None, metavar="N",
                     help="Start a local Dask cluster of N worker processes and run there.")(f)
    f = click.option("--scheduler", default=None, metavar="ADDRESS",
                     help="Run on the Dask cluster whose scheduler is at ADDRESS (tcp://host:8786).")(f)
    f = click.option("--workers", type=int, default=None, help="Local worker processes (default: all cores).")(f)
    return f


@cli.command()
@click.argument("case_file")
@click.option("--out", "out_dir", type=click.Path(file_okay=False), default="results/optimize", show_default=True,
              help="Results folder; its evaluations/ subfolder is the checkpoint and cache (a run started "
                   "again there resumes).")
@click.option("--cache", "cache_dir", type=click.Path(file_okay=False), default=None,
              help="Evaluation cache shared between studies (default: OUT/evaluations).")
@click.option("--map-points", type=int, default=None, help="Grid points per variable of the mileage map "
                                                             "(default [optimize] map_points; 0: no map).")
@_executor_options
@_case_options
def optimize(case_file, out_dir, cache_dir, map_points, workers, scheduler, dask_local, as_json, overrides):
    """Axlebox-guidance stiffnesses of maximum mileage by the method of gradients, with running stability."""
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

    from railwear.io.case import Case
    from railwear.io.results import Stopwatch
    from railwear.parallel import make_executor

    clock = Stopwatch()
    case = Case.load(case_file, overrides)
    _ensure_compiled()
    if map_points is not None:
        case = case.with_values({"optimize.map_points": map_points})
    folder = Path(out_dir)
    _write_resolved(case, folder)
    executor = make_executor(workers, scheduler, dask_local)
    try:
        with Progress(TextColumn("[bold]optimize[/] {task.description}"), BarColumn(), MofNCompleteColumn(),
                      TimeElapsedColumn(), console=console, transient=not sys.stderr.isatty()) as bar:
            task = bar.add_task(f"on {executor.name} ...", total=None)

            def progress(done, expected, message):
                bar.update(task, completed=done, total=max(expected, done), description=message)

            result = case.optimization(executor=executor, folder=folder, cache=cache_dir, progress=progress).run()
    finally:
        executor.close()
    report = _finish(folder, "optimize", clock, case, extra={"executor": result.executor,
                                                             "evaluations_computed": result.computed})
    summary = dict(result.summary(), results_folder=str(folder), files=[p.name for p in result.files],
                   report=str(report))
    if as_json:
        _print_json(summary)
    else:
        start, best = summary["start"], summary["optimum"]
        names = [v.short_name for v in result.variables]
        Console().print(
            "start " + ", ".join(f"{n} = {start[n]:g}" for n in names) + f": {start['mileage_km']:.0f} km; optimum "
            + ", ".join(f"{n} = {best[n]:g}" for n in names) + f": {best['mileage_km']:.0f} km "
            f"(critical speed {best['critical_speed_kmh']} km/h); gain {summary['gain']:.2f} after "
            f"{summary['evaluations']} evaluations ({summary['stopped_because']}); {summary['wall_time_s']} s; "
            f"report {report}", highlight=False)
        Console().print("constraints at the start / optimum: " + "; ".join(
            f"{a['quantity']} {a['value']} / {b['value']} ({'>=' if a['kind'] == 'minimum' else '<='} {a['bound']})"
            for a, b in zip(start["constraints"], best["constraints"])), highlight=False)
    return 0


@cli.command()
@click.argument("case_file")
@click.option("--measured", "measured", multiple=True, required=True, metavar="WHEEL=FILE",
              help="A measured worn wheel, e.g. wheelset1_right=Car7216_0001r.whl (repeat for more wheels).")
@click.option("--at-km", "at_km", type=float, required=True, help="Distance the measured wheels ran [km].")
@click.option("--fit", type=click.Choice(["coefficients", "factor"]), default="coefficients", show_default=True,
              help="Fit each of the [wear] law's parameters, or one factor on all of them.")
@click.option("--out", "out_dir", type=click.Path(file_okay=False), default="results/calibrate", show_default=True,
              help="Results folder.")
@click.option("--workers", type=int, default=None, help="Worker processes of each prediction (default: all cores).")
@_case_options
def calibrate(case_file, measured, at_km, fit, out_dir, workers, as_json, overrides):
    """Fit the wear law's coefficients to measured worn wheels (worn area per tread and flange region)."""
    from railwear.io.case import Case
    from railwear.io.results import Stopwatch

    clock = Stopwatch()
    case = Case.load(case_file, overrides)
    pairs = {}
    for item in measured:
        if "=" not in item:
            raise ConfigError(f"--measured {item}: use WHEEL=FILE, e.g. wheelset1_right=worn.whl")
        wheel, name = (part.strip() for part in item.split("=", 1))
        pairs[wheel] = name
    if not at_km > 0:
        raise ConfigError(f"--at-km {at_km:g}: the distance must be > 0 km")
    calibration = case.calibration(pairs, at_km * 1e3, fit=fit, workers=workers,
                                   progress=lambda i, values: console.print(
                                       f"iteration {i}: " + ", ".join(f"{k} = {v:.4g}" for k, v in values.items()),
                                       highlight=False))
    _ensure_compiled()
    folder = Path(out_dir)
    _write_resolved(case, folder)
    with console.status("predicting the worn wheels and fitting ..."):
        result = calibration.run()
    result.save(folder)
    report = _finish(folder, "calibrate", clock, case)
    summary = dict(result.summary(), results_folder=str(folder), report=str(report))
    if as_json:
        _print_json(summary)
    else:
        fitted = ", ".join(f"{k} = {v:.4g}" + ("" if summary["standard_error"][k] is None else
                                               f" +- {summary['standard_error'][k]:.2g}")
                           for k, v in summary["fitted"].items())
        Console().print(f"fitted {fitted} ({summary['message']}; rms worn-area residual "
                        f"{summary['rms_area_residual_mm2']:g} mm^2); report {report}", highlight=False)
    return 0


# --------------------------------------------------------------------------- demo

@cli.command()
@click.option("--out", "out_dir", type=click.Path(file_okay=False), default="results/demo", show_default=True,
              help="Results folder.")
@click.option("--json", "as_json", is_flag=True, help="Print the JSON summary to stdout.")
@click.option("--contact-only", is_flag=True, help="Only the contact study (seconds instead of minutes).")
@click.pass_context
def demo(ctx, out_dir, as_json, contact_only):
    """Run the packaged default case: the contact study of S1002 on 54E1 1:40, then the optimisation of the
    axlebox-guidance stiffnesses for maximum mileage on the default 30 km line, with its mileage map
    (more than 20 minutes on two cores since the wear loop's stage control)."""
    from railwear.contact.study import default_pair

    from railwear.report import build_report

    folder = Path(out_dir)
    _run_contact_study(default_pair(), folder / "contact", as_json and contact_only)
    if contact_only:
        return 0
    code = ctx.invoke(optimize, case_file="default", out_dir=str(folder / "optimize"), cache_dir=None,
                      map_points=None, workers=None, scheduler=None, dask_local=None, as_json=as_json, overrides=())
    report = build_report(folder)  # one page over both studies
    if not as_json:
        Console().print(f"demo report: {report.resolve()} (open it in a browser)", highlight=False)
    return code


@cli.command()
@click.argument("folder", type=click.Path(file_okay=False))
@click.option("--force", is_flag=True, help="Overwrite an existing case.toml in FOLDER.")
def init(folder, force):
    """Write FOLDER/case.toml, a complete commented copy of the packaged default case, and its line file."""
    import shutil

    from railwear import data
    from railwear.io.case import Case, commented_case

    folder = Path(folder)
    target = folder / "case.toml"
    if target.exists() and not force:
        raise ConfigError(f"{target} exists; use another folder or --force to overwrite it")
    folder.mkdir(parents=True, exist_ok=True)
    case = Case.load("default")
    settings = json.loads(json.dumps(case.settings))
    shutil.copyfile(data.path("lines/default_line.csv"), folder / "line.csv")
    settings["line"]["file"] = "line.csv"  # next to the case: relative paths resolve against its folder
    settings["case"].update(name=folder.resolve().name, source=f"railwear init from the packaged default case (railwear {__version__})")
    header = (f"railwear case file, written by `railwear init` (railwear {__version__}).\n"
              "Every key with its meaning, unit and allowed range; change what you need, e.g. the axlebox-guidance\n"
              "stiffnesses in [vehicle], then run: railwear mileage case.toml (or simulate, stability, optimize).\n"
              "Reference of all keys: docs/case-reference.md, or `railwear schema`.")
    target.write_text(commented_case(settings, header), encoding="utf-8")
    Case.load(target)  # what is written must read back
    Console().print(f"written {target} (the packaged default case, commented) and {folder / 'line.csv'} "
                    f"(its 30 km line); next: railwear mileage {target}", highlight=False)
    return 0


@cli.command()
@click.option("--markdown", is_flag=True, help="Markdown tables (docs/case-reference.md).")
@click.option("--json", "as_json", is_flag=True, help="The JSON Schema the case files are validated against.")
def schema(markdown, as_json):
    """Print every case-file key: type, unit, default, allowed range, description, reference."""
    from railwear.io.case import SCHEMA, json_schema, schema_markdown

    if as_json:
        _print_json(json_schema())
    elif markdown:
        click.echo(schema_markdown())
    else:
        for section, fields in SCHEMA.items():
            table = Table(title=f"[{section}]", title_justify="left")
            for column in ("key", "unit", "default", "allowed", "description"):
                table.add_column(column)
            for key, spec in fields.items():
                table.add_row(key, spec.unit, "-" if spec.default is None else str(spec.default),
                              "" if spec.lo is None else f"{spec.lo:g}..{spec.hi:g}", spec.description)
            Console().print(table)
    return 0


@cli.command()
@click.argument("results", type=click.Path())
def report(results):
    """Rebuild report.html of a results folder (or of a folder of results folders, e.g. results/demo)."""
    from railwear.report import build_report

    Console().print(f"written {build_report(results)}", highlight=False)
    return 0


def main(argv=None) -> int:
    """Entry point; returns the exit code (0 success, 2 bad input or failed computation)."""
    try:
        code = cli.main(args=argv, prog_name="railwear", standalone_mode=False)
        return code if isinstance(code, int) else 0
    except click.exceptions.Exit as exc:
        return int(exc.exit_code)
    except click.ClickException as exc:
        exc.show()
        return 2
    except click.exceptions.Abort:
        console.print("aborted")
        return 130


if __name__ == "__main__":
    sys.exit(main())
