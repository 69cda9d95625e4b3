"""The `rotornav` command."""

from __future__ import annotations

import math
from enum import Enum
from pathlib import Path
from typing import Literal, Optional

import typer
from typer.core import TyperCommand, TyperGroup

from rotornav.bench import FIGURES
from rotornav.config import (
    WORLD_KINDS,
    ConfigError,
    Settings,
    load_settings,
    planner_margin_m,
    preset_names,
    settings_from_dict,
)
from rotornav.maneuvers import MANEUVERS
from rotornav.files import json_text, write_text_atomic
from rotornav.io.runs import final_place, finish_run_dirs


# The commands as --help lists them: by how often a user reaches for each, the main job first.
COMMAND_ORDER: tuple[str, ...] = ("fly", "world", "plan", "slam", "campaign", "maneuver", "trim", "linearize", "config", "bench")

# The choices the options take, listed by --help and checked before a command runs.
Motion = Literal["velocity", "translation", "previous"]
Stabilizer = Literal["off", "damping", "hold"]
ControlModel = Literal["linear-aero", "linear", "nonlinear"]
Maneuver = Literal[MANEUVERS]
PresetName = Literal[tuple(preset_names())]
LogPreset = Literal[("auto", "defaults", *preset_names())]
BenchFigure = Enum("BenchFigure", {name: name for name in FIGURES}, type=str)  # typer takes no list of Literal


def _bare_flags(params) -> None:
    """A flag takes no value: --help shows no type beside it (typer prints <bool>)."""
    for param in params:
        if getattr(param, "is_flag", False):
            param.metavar = ""


class _BareFlags:
    """Mixed into a click command: its flags, --help too, show no type."""

    def __init__(self, *args, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        _bare_flags(self.params)

    def get_help_option(self, ctx):
        option = super().get_help_option(ctx)
        _bare_flags([option] if option is not None else [])
        return option


class _Command(_BareFlags, TyperCommand):
    pass


class _Group(_BareFlags, TyperGroup):
    def list_commands(self, ctx) -> list[str]:
        names = super().list_commands(ctx)
        return sorted(names, key=lambda n: COMMAND_ORDER.index(n) if n in COMMAND_ORDER else len(COMMAND_ORDER))


class _Cli(typer.Typer):
    """A Typer whose every command turns a failure into one line on stderr and exit status 2
    (see _one_error_path); ``rotornav --debug COMMAND`` shows the traceback instead. --help
    lists the commands in COMMAND_ORDER, and flags without a type."""

    def command(self, *args, **kwargs):
        register = super().command(*args, cls=_Command, **kwargs)
        return lambda fn: register(_one_error_path(fn))


app = _Cli(
    cls=_Group,
    help=(
        "rotornav: a rotary-wing MAV flies itself to a target inside an unknown building, "
        "with one 2D laser as its only sensor. Each command below has its own --help."
    ),
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
    # Markdown: help paragraphs reflow to the terminal, and "[default: ...]" in a help text
    # is printed, not read as Rich markup and dropped.
    rich_markup_mode="markdown",
)


class UserError(Exception):
    """Bad input from the user: printed as one clear line, exit status 2."""


_debug = {"on": False}  # rotornav --debug: tracebacks instead of one-line errors


def _one_line(error: BaseException) -> str:
    """What went wrong, in one line: the project's errors and ValueError say it themselves;
    an OSError names its file; anything else is a fault of rotornav's, said as one."""
    if isinstance(error, OSError) and error.filename is not None:
        return f"{error.filename}: {error.strerror or error}"
    if isinstance(error, (UserError, ValueError, RuntimeError, OSError, MemoryError)):  # TrimError, IllPosedGraph: RuntimeError
        text = " ".join(str(error).split()) or type(error).__name__
        return text if isinstance(error, (UserError, ValueError)) else f"{type(error).__name__}: {text}"
    text = " ".join(str(error).split())[:200]
    return f"internal error ({type(error).__name__}: {text}); rerun with rotornav --debug for the traceback"


def _one_error_path(fn):
    """``fn`` (a command) with every exception it lets out turned into one line and exit 2."""
    import functools

    @functools.wraps(fn)
    def command(*args, **kwargs):
        complete = False
        try:
            result = fn(*args, **kwargs)
            complete = True
            return result
        except typer.Exit as done:
            complete = done.exit_code in (0, 1)  # 1: a flight that ended short of the goal, its outputs whole
            raise
        except (typer.Abort, KeyboardInterrupt):
            raise
        except Exception as error:  # every failure: one line, unless --debug asks for the traceback
            if _debug["on"]:
                raise
            _fail(_one_line(error))
        finally:
            placed = finish_run_dirs(complete)  # the outputs into place whole, or kept as NAME.incomplete
            if placed and not complete:
                typer.secho(f"kept      what was written before the failure in {placed[0]}/", err=True)

    return command


def _default(key: str) -> str:
    """A help text's note of the default that comes from the settings, with the setting that
    holds it: "[default: 0.2, setting maneuver.wind_sigma_mps]" (a --config or --preset changes it)."""
    value = Settings()
    for part in key.split("."):
        value = getattr(value, part)
    return f"[default: {value}, setting {key}]"


def _fail(message: str) -> None:
    typer.secho(f"error: {message}", fg=typer.colors.RED, err=True)
    raise typer.Exit(2)


def _need_bags() -> None:
    """Refuses --bag before the work when rosbags is missing."""
    try:
        import rosbags  # noqa: F401
    except ImportError:
        _fail("--bag needs the 'bags' extra: pip install 'rotornav[bags]'")


PRESET_HELP = "Named settings, laid under --config (what each is for: rotornav config --presets)."


def _settings(config: Optional[Path], preset: Optional[str] = None, **overrides) -> Settings:
    """Settings from --preset and --config over the defaults, with the command's options over
    them; ``overrides`` maps "section.name" (spelt section__name) to a value, None meaning unset."""
    try:
        settings = load_settings(config, preset)
        given = {k: v for k, v in overrides.items() if v is not None}
        if not given:
            return settings
        data = settings.model_dump()
        for key, value in given.items():
            *sections, name = key.split("__")
            node = data
            for section in sections:
                node = node[section]
            node[name] = value
        return settings_from_dict(data, "the command line")
    except ConfigError as error:
        _fail(str(error))


def _version(value: bool) -> None:
    if value:
        import rotornav

        typer.echo(f"rotornav {rotornav.__version__}")
        raise typer.Exit()


@app.callback()
def main(
    version: bool = typer.Option(False, "--version", callback=_version, is_eager=True, help="Print the version and exit."),
    debug: bool = typer.Option(False, "--debug", help="On a failure, show the Python traceback instead of the one-line error."),
) -> None:
    """rotornav command line."""
    _debug["on"] = debug
    import sys

    if not isinstance(sys.stdout, _ReaderMayLeave):
        sys.stdout = _ReaderMayLeave(sys.stdout)


class _ReaderMayLeave:
    """stdout that a reader may stop reading (``rotornav world office | head -3``): what is
    printed after is dropped, and the command still finishes its files."""

    def __init__(self, stream) -> None:
        self._stream, self._gone = stream, False

    def write(self, text: str) -> int:
        if not self._gone:
            try:
                return self._stream.write(text)
            except BrokenPipeError:
                self._gone = True
        return len(text)

    def flush(self) -> None:
        if not self._gone:
            try:
                self._stream.flush()
            except BrokenPipeError:
                self._gone = True

    def __getattr__(self, name):
        return getattr(self._stream, name)


@app.command()
def config(
    config: Optional[Path] = typer.Option(None, "--config", help="YAML settings file to validate and print merged with the defaults."),
    preset: Optional[PresetName] = typer.Option(None, "--preset", help=PRESET_HELP),
    plain: bool = typer.Option(False, "--plain", help="Plain YAML without the explanatory comments."),
    presets: bool = typer.Option(False, "--presets", help="List the named presets and what each is for."),
) -> None:
    """Print every setting as YAML (the defaults, or a preset's and a file's settings over them).

    Save the output, edit it, and pass it to any command with --config FILE; a named preset
    is chosen with --preset NAME (the measurements behind each default: docs/settings_notes.md).

    Example: rotornav config --plain > my.yaml
    """
    if presets:
        from rotornav.config import preset_summary

        for name in preset_names():
            typer.echo(f"{name:14s}{preset_summary(name)}")
        return
    typer.echo(_settings(config, preset).to_yaml(comments=not plain), nl=False)


def resolve_world(spec: str, world_seed: int, settings: Settings):
    """A world from a generator kind, a map file (see rotornav.world.world_from_spec) or a
    recorded log with reference poses (rotornav.world.world_from_log)."""
    from rotornav.io.logs import LogFileError, is_log_path, open_log
    from rotornav.world import world_from_log, world_from_spec

    try:
        if is_log_path(spec):
            log = open_log(spec)
            if not log.has_reference:
                raise UserError(f"{spec}: the log carries no reference poses, so its walls cannot be drawn "
                                "(a world needs a log with a reference trajectory, as CARMEN's corrected logs)")
            return world_from_log([r.scan for r in log], [r.reference for r in log], settings.vehicle.radius_m,
                                  settings.world.log_cell_m, settings.world.log_min_hits, Path(spec).name.split(".")[0],
                                  settings.world.map_straighten_px)
        return world_from_spec(spec, world_seed, settings.vehicle.radius_m, settings.world.movingai_cell_m,
                               settings.world.map_straighten_px, planner_margin_m(settings))
    except (ValueError, LogFileError) as error:
        raise UserError(str(error)) from None


@app.command()
def world(
    source: str = typer.Argument(..., metavar="KIND|PATH", help=f"A generator ({', '.join(WORLD_KINDS)}), a map file (map_server .yaml, Moving AI .map), or a recorded log with reference poses (CARMEN, ROS bag): the walls its scans hit."),
    world_seed: int = typer.Option(0, "--world-seed", min=0, help="Seed of the generator.", rich_help_panel="World"),
    cell_m: Optional[float] = typer.Option(None, "--cell-m", help=f"Cell size of a Moving AI map, m {_default('world.movingai_cell_m')}.", rich_help_panel="World"),
    resolution_m: Optional[float] = typer.Option(None, "--resolution", help=f"Pixel size of world.pgm, m {_default('world.map_resolution_m')}.", rich_help_panel="Output"),
    out: Optional[Path] = typer.Option(None, "--out", help="Output folder [default: a dated folder under runs/].", rich_help_panel="Output"),
    config: Optional[Path] = typer.Option(None, "--config", help="YAML settings file.", rich_help_panel="Settings"),
    preset: Optional[PresetName] = typer.Option(None, "--preset", help=PRESET_HELP, rich_help_panel="Settings"),
) -> None:
    """Build a world (generate or load it) and write its map and picture.

    Writes world.yaml + world.pgm (ROS map_server), world.png (walls, start and goal)
    and config.yaml. A map file gets a default start and goal: two far-apart points of
    its largest free region. A log's world has the cells its returns hit often enough at
    its reference poses as walls (world.log_cell_m, world.log_min_hits), its start at the
    log's first pose and its goal at the pose farthest from it.

    Example: rotornav world intel-corrected.log.gz --out intel_world
    """
    from rotornav.io.runs import make_run_dir
    from rotornav.viz import plot_world
    from rotornav.world import write_world_map

    settings = _settings(config, preset, world__movingai_cell_m=cell_m, world__map_resolution_m=resolution_m)
    w = resolve_world(source, world_seed, settings)  # a bad spec or --out: one line, by the error path
    folder = make_run_dir(out, f"world_{w.name}")
    write_world_map(w, folder / "world.yaml", settings.world.map_resolution_m)
    plot_world(w, folder / "world.png", settings.vehicle.radius_m)
    write_text_atomic(folder / "config.yaml", settings.to_yaml())
    xmin, ymin, xmax, ymax = w.bounds
    typer.echo(f"world     {w.name}: {len(w)} wall segments, {xmax - xmin:.2f} x {ymax - ymin:.2f} m")
    typer.echo(f"start     x {w.start.x:.2f} m, y {w.start.y:.2f} m, heading {math.degrees(w.start.psi):.1f} deg")
    typer.echo(f"goal      x {w.goal[0]:.2f} m, y {w.goal[1]:.2f} m")
    if w.doors:
        margin = settings.mission.safety_margin_m
        tight = [d for d in w.doors if not d.passable(settings.vehicle.radius_m, margin)]
        shut = [d for d in w.doors if not d.passable(settings.vehicle.radius_m)]
        widths = [d.width_m for d in w.doors]
        typer.echo(f"doors     {len(w.doors)}, {min(widths):.2f} to {max(widths):.2f} m wide; {len(shut)} too narrow for the "
                   f"rotor, {len(tight)} for the rotor with the {margin} m safety margin")
        for d in tight:
            typer.echo(f"          {d.width_m:.2f} m at x={d.x:.2f} y={d.y:.2f}: "
                       f"{'too narrow for the rotor' if d in shut else 'the rotor passes without its margin'}")
    for name in ("world.yaml", "world.pgm", "world.png", "config.yaml"):
        typer.echo(f"wrote     {final_place(folder) / name}")


@app.command()
def slam(
    log_path: Path = typer.Argument(..., metavar="LOG", help="CARMEN log (.log/.clf, gzipped or not), ROS 1 bag, ROS 2 bag folder, .db3 or .mcap."),
    topic: Optional[str] = typer.Option(None, "--topic", help="LaserScan topic of a bag (needed when it has several).", rich_help_panel="Input"),
    range_max_m: Optional[float] = typer.Option(None, "--range-max", help="Readings at or beyond this are no return, m [CARMEN default: found from the log].", rich_help_panel="Input"),
    out: Optional[Path] = typer.Option(None, "--out", help="Output folder [default: a dated folder under runs/].", rich_help_panel="Output"),
    motion: Motion = typer.Option("velocity", "--motion", help="Guess of each scan: velocity (moved on by the last motion, turn included), translation (moved on by the last displacement) or previous (the last matched pose).", rich_help_panel="Input"),
    map_resolution_m: Optional[float] = typer.Option(None, "--map-resolution", help="Pixel size of map.pgm, m [default: the grid cell].", rich_help_panel="Output"),
    config: Optional[Path] = typer.Option(None, "--config", help="YAML settings laid over --preset (see `rotornav config`).", rich_help_panel="Settings"),
    submaps: Optional[int] = typer.Option(None, "--submaps", min=0, help=f"Global SLAM: scans in each submap, with loop closures and a pose graph; 0: one map, as the paper's {_default('slam.graph.submap_scans')}.", rich_help_panel="Settings"),
    bag: bool = typer.Option(False, "--bag", help="Also write slam_bag/, a ROS 2 bag (MCAP) of the run: the scans, the estimate's /tf, the map (extra 'bags').", rich_help_panel="Output"),
    preset: LogPreset = typer.Option("auto", "--preset", help="auto: chosen from the log (recorded-log for sparse, key-framed logs, else the defaults); defaults; or a named preset (rotornav config --presets)", rich_help_panel="Settings"),
) -> None:
    """Run the laser-only SLAM on a recorded log and write the trajectory, the map and figures.

    No odometry is used: each scan's guess comes from the last matched estimates (--motion);
    the first scan seeds the map at the log's first reference pose. A scan that does not
    match starts a new map at its guess (slam.restart_after); map.* merges every map begun.
    With --submaps N (slam.graph.submap_scans), global SLAM: submaps of N scans, loop closures
    and a pose graph (GTSAM iSAM2) keep one map, drawn at the optimised poses; map.pgm then
    marks the free space too, and graph.g2o holds the graph.
    Where the log carries reference poses (CARMEN's corrected logs do), also writes
    reference.tum and evaluation.json (ATE after a rigid alignment, RPE between scans).

    Example: rotornav slam intel-corrected.log.gz --submaps 30 --bag
    """
    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        Progress,
        TextColumn,
        TimeRemainingColumn,
    )

    from rotornav.evaluation import evaluate
    from rotornav.io.laser_log import MAX_RANGE_M
    from rotornav.io.logs import open_log
    from rotornav.io.map_server import write_grid_map
    from rotornav.io.runs import make_run_dir
    from rotornav.io.tum import write_tum
    from rotornav.replay import preset_for, replay
    from rotornav.viz import plot_map

    if bag:
        _need_bags()
    if range_max_m is not None and not (0 < range_max_m <= MAX_RANGE_M):
        _fail(f"--range-max must be a positive number of metres up to {MAX_RANGE_M:g}, got {range_max_m}")
    if map_resolution_m is not None and not (0 < map_resolution_m < math.inf):
        _fail(f"--map-resolution must be a positive number of metres, got {map_resolution_m}")
    log = open_log(log_path, topic, range_max_m)  # a LogFileError is one line, by the error path
    why = "named" if preset not in ("auto", "defaults") else "the defaults, named"
    if preset == "auto":
        chosen, why = preset_for(log)
        preset = chosen or "defaults"
    if submaps == 1:
        _fail("--submaps 1: a submap holds at least 2 scans (0: one map)")
    settings = _settings(config, None if preset == "defaults" else preset, slam__graph__submap_scans=submaps)
    cell_m = settings.grid.cell_m
    if map_resolution_m is not None and abs(round(map_resolution_m / cell_m) * cell_m - map_resolution_m) > 1e-6 * map_resolution_m:
        _fail(f"--map-resolution {map_resolution_m} m must be a whole multiple of the grid's {cell_m} m cells")
    typer.echo(f"preset    {preset} ({why})")
    folder = make_run_dir(out, f"slam_{log_path.name.split('.')[0]}")
    columns = (TextColumn("slam"), BarColumn(), MofNCompleteColumn(), TextColumn("{task.fields[status]}"), TimeRemainingColumn())
    with Progress(*columns, transient=True, disable=None) as bar:
        task = bar.add_task("slam", total=len(log), status="")
        matched = [0]

        def progress(k, estimate):
            matched[0] += estimate.matched
            bar.update(task, advance=1, status=f"matched {matched[0]}/{k + 1}")

        result = replay(log, settings, progress, motion)
    if not result.estimates:
        _fail(f"{log_path}: {result.failed or 'no scan was estimated'}")
    stamps = [e.stamp for e in result.estimates]
    estimated = [e.pose for e in result.estimates]
    write_tum(folder / "trajectory.tum", stamps, estimated)
    whole_map = result.slam.whole_map()  # global SLAM: every scan at its optimised pose; else every map begun, merged
    free_of = getattr(result.slam, "free_space", None)  # global SLAM keeps the scans: free space too
    write_grid_map(folder / "map.yaml", whole_map, map_resolution_m, free_of=free_of)
    written = ["trajectory.tum", "map.yaml", "map.pgm", "map.png", "summary.json"]
    if hasattr(result.slam, "graph"):
        result.slam.graph.write_g2o(folder / "graph.g2o")
        written.append("graph.g2o")
    summary = {"log": str(log_path), "preset": preset, "motion": motion, "skipped_messages": dict(log.skipped), **result.summary()}
    if result.failed:
        summary["failed"] = result.failed
    trajectories = {"estimate": estimated}
    if result.references is not None:
        write_tum(folder / "reference.tum", stamps, result.references)
        evaluation = evaluate(estimated, result.references)
        write_text_atomic(folder / "evaluation.json", json_text(evaluation) + "\n")
        trajectories["reference"] = result.references
        summary["evaluation"] = {
            "ate_rms_m": evaluation["ate_m"]["rms"],
            "rpe_translation_median_m": evaluation["rpe"]["translation_m"]["median"],
            "rpe_rotation_median_deg": evaluation["rpe"]["rotation_deg"]["median"],
            "rpe_translation_p90_m": evaluation["rpe"]["translation_m"]["p90"],
            "rpe_rotation_p90_deg": evaluation["rpe"]["rotation_deg"]["p90"],
        }
    if bag:
        from rotornav.io.bags import write_run_bag
        from rotornav.io.run_bag import slam_bag

        bag_stamps = stamps if result.stamps_usable else [0.1 * k for k in range(len(stamps))]  # a log without times: 10 Hz
        scans = [r.scan for r in log.records[: len(estimated)]]
        write_run_bag(folder / "slam_bag", slam_bag(scans, bag_stamps, estimated, result.references, whole_map, free_of, map_resolution_m))
        written.append("slam_bag/")
    write_text_atomic(folder / "summary.json", json_text(summary) + "\n")
    write_text_atomic(folder / "config.yaml", settings.to_yaml())
    restarts = f", {summary['restarts']} new maps" if summary["restarts"] and "closures" not in summary else ""
    ate = f", ATE {summary['evaluation']['ate_rms_m']:.2f} m against the reference" if "evaluation" in summary else ""
    plot_map(whole_map, folder / "map.png", trajectories, f"{log_path.name}: {summary['matched']}/{summary['scans']} scans matched{restarts}{ate}")
    t = summary["time_per_scan_ms"]
    typer.echo(f"scans     {summary['scans']}: matched {summary['matched']} ({100 * summary['matched_fraction']:.1f} %), "
               f"rejected {summary['rejected']}" + (f" ({summary['restarts']} of them started a new {'submap' if 'closures' in summary else 'map'})" if summary["restarts"] else ""))
    pace = f", {summary['log_duration_s'] / summary['slam_time_s']:.0f} x real time" if summary["log_duration_s"] else ""
    typer.echo(f"time      {t['median']:.2f} ms per scan (median), {t['p95']:.2f} ms (95th percentile); "
               f"{summary['slam_time_s']:.1f} s in all{pace}")
    if "closures" in summary:
        _echo_graph(summary)
    if "evaluation" in summary:
        ev = summary["evaluation"]
        typer.echo(f"RPE       {100 * ev['rpe_translation_median_m']:.2f} cm, {ev['rpe_rotation_median_deg']:.3f} deg (median, consecutive scans); "
                   f"p90 {100 * ev['rpe_translation_p90_m']:.2f} cm, {ev['rpe_rotation_p90_deg']:.2f} deg")
        typer.echo(f"ATE       {ev['ate_rms_m']:.3f} m RMS after a rigid alignment")
    written += ["reference.tum", "evaluation.json"] if result.references is not None else []
    typer.echo(f"wrote     {final_place(folder)}/ ({', '.join([*written, 'config.yaml'])})")
    if result.failed:
        _fail(f"{log_path}: {result.failed}; the outputs hold the {len(result.estimates)} scans before it")


def _echo_graph(graph: dict) -> None:
    """Global SLAM's line: submaps and the closures tried, accepted and rejected (GlobalSlam.summary)."""
    c = graph["closures"]
    typer.echo(f"graph     {graph['submaps']} submaps, one map; closures tried {c['tried']}, accepted {c['accepted']}, "
               f"rejected {c['rejected']} (fit {c['rejected_fit']}, gate {c['rejected_gate']}, unconfirmed {c['unconfirmed']})")


def _endpoints(w, start: Optional[str], goal: Optional[str], radius: float, with_heading: bool):
    """Start pose and goal from --start (x,y or, ``with_heading``, x,y,psi_deg) and --goal
    (x,y), the world's defaults where not given; refused when off the map or in a wall. A
    start without a heading faces the goal."""
    from rotornav.geometry import Pose2

    g = _point(goal, "--goal") or w.goal
    psi_deg = None
    if start is not None and with_heading and len(start.split(",")) == 3:
        *xy, psi_text = start.split(",")
        start = ",".join(xy)
        try:
            psi_deg = float(psi_text)
        except ValueError:
            _fail(f"--start expects x,y or x,y,psi_deg in m and deg, got {psi_text!r} for the heading")
        if not math.isfinite(psi_deg):
            _fail(f"--start heading must be a finite number of degrees, got {psi_text!r}")
        psi_deg = math.remainder(psi_deg, 360.0)  # 1e308 deg is a heading too, once wrapped
    s_xy = _point(start, "--start")
    for name, (x, y) in (("--start", s_xy or (w.start.x, w.start.y)), ("--goal", g)):
        xmin, ymin, xmax, ymax = w.bounds
        if not (xmin <= x <= xmax and ymin <= y <= ymax):
            _fail(f"{name} ({x}, {y}) lies outside the map [{xmin:.2f}, {xmax:.2f}] x [{ymin:.2f}, {ymax:.2f}]")
        if not w.disc_free(x, y, radius):
            _fail(f"{name} ({x}, {y}) is inside an obstacle for the vehicle's disc of radius {radius} m")
    if s_xy is None:
        return w.start, g
    psi = math.radians(psi_deg) if psi_deg is not None else math.atan2(g[1] - s_xy[1], g[0] - s_xy[0])
    return Pose2(s_xy[0], s_xy[1], psi), g


def _point(text: Optional[str], name: str) -> Optional[tuple[float, float]]:
    if text is None:
        return None
    try:
        x, y = (float(v) for v in text.split(","))
    except ValueError:
        _fail(f"{name} must be x,y in metres, got {text!r}")
    if not (math.isfinite(x) and math.isfinite(y)):
        _fail(f"{name} must be finite x,y in metres, got {text!r}")
    return x, y


@app.command()
def plan(
    world_spec: str = typer.Option("office", "--world", help=f"A generator ({', '.join(WORLD_KINDS)}) or a map file.", rich_help_panel="World"),
    world_seed: int = typer.Option(0, "--world-seed", min=0, help="Seed of the generator.", rich_help_panel="World"),
    cell_m: Optional[float] = typer.Option(None, "--cell-m", help=f"Cell size of a Moving AI map, m {_default('world.movingai_cell_m')}.", rich_help_panel="World"),
    start: Optional[str] = typer.Option(None, "--start", help="Start x,y in m [the world's default].", rich_help_panel="World"),
    goal: Optional[str] = typer.Option(None, "--goal", help="Goal x,y in m [the world's default].", rich_help_panel="World"),
    explore_: bool = typer.Option(False, "--explore", help="Fly a point vehicle with the laser through the unknown world, mapping and replanning.", rich_help_panel="Mode"),
    seed: int = typer.Option(0, "--seed", min=0, help="Seed of the laser noise (with --explore).", rich_help_panel="Mode"),
    out: Optional[Path] = typer.Option(None, "--out", help="Output folder [default: a dated folder under runs/].", rich_help_panel="Output"),
    config: Optional[Path] = typer.Option(None, "--config", help="YAML settings file.", rich_help_panel="Settings"),
    preset: Optional[PresetName] = typer.Option(None, "--preset", help=PRESET_HELP, rich_help_panel="Settings"),
) -> None:
    """Plan a flight with A* and the potential field, on the known map or exploring.

    Known map: plans from start to goal and writes path.json and plan.png (walls, A*
    cells, field trajectory). With --explore, a point vehicle with perfect position and
    the laser flies the plan in the unknown world, mapping as it goes and replanning, and
    writes flown.tum, summary.json and explore.png (three snapshots, as the paper's Fig. 7a).

    Example: rotornav plan --world maze --world-seed 1 --explore
    """
    import numpy as np

    from rotornav.explore import explore
    from rotornav.geometry import Pose2
    from rotornav.io.runs import make_run_dir
    from rotornav.io.tum import write_tum
    from rotornav.viz import plot_exploration, plot_plan

    settings = _settings(config, preset, world__movingai_cell_m=cell_m)
    w = resolve_world(world_spec, world_seed, settings)
    radius = settings.vehicle.radius_m
    start_pose, g = _endpoints(w, start, goal, radius, with_heading=False)
    folder = make_run_dir(out, f"plan_{w.name}")
    result = explore(w, start_pose, g, settings, np.random.default_rng(seed), known_map=not explore_)
    summary = {"world": w.name, "mode": "explore" if explore_ else "known map",
               "start": [start_pose.x, start_pose.y, start_pose.psi], "goal": list(g), **result.summary()}
    if explore_:
        write_tum(folder / "flown.tum", result.flown[:, 0], [Pose2(x, y, p) for _, x, y, p in result.flown])
        plot_exploration(w, result, folder / "explore.png", radius)
        written = ["flown.tum", "summary.json", "explore.png"]
    else:
        first = result.snapshots[0].plan
        path = {**summary, "astar_cells_m": first.waypoints.tolist(), "trajectory": result.flown[:, 1:].tolist(),
                "trajectory_columns": ["x_m", "y_m", "psi_rad"]}
        write_text_atomic(folder / "path.json", json_text(path, None) + "\n")
        plot_plan(w, first.waypoints, result.flown[:, 1:3], folder / "plan.png", radius,
                  f"{w.name}: A* and field trajectory, {result.flown_length_m:.1f} m (optimal {result.optimal_length_m:.1f} m)")
        written = ["path.json", "summary.json", "plan.png"]
    write_text_atomic(folder / "summary.json", json_text(summary) + "\n")
    write_text_atomic(folder / "config.yaml", settings.to_yaml())
    typer.echo(f"outcome   {result.outcome}: {result.reason}")
    typer.echo(f"length    {result.flown_length_m:.2f} m flown, {result.optimal_length_m:.2f} m optimal for the disc "
               f"(ratio {summary['length_ratio']:.3f}), {result.replans} A* replans, {result.dead_ends} dead ends")
    typer.echo(f"wrote     {final_place(folder)}/ ({', '.join(written + ['config.yaml'])})")
    if result.outcome not in ("reached", "unreachable"):
        raise typer.Exit(1)


def _heli_settings(config: Optional[Path], preset: Optional[str], stabilizer: Optional[str]):
    settings = _settings(config, preset, vehicle__stabilizer=stabilizer)
    from rotornav.vehicle import Helicopter

    return settings, Helicopter(settings.vehicle)


def _trim_or_fail(heli, speed: float):
    from rotornav.vehicle import TrimError, trim

    try:
        return trim(heli, speed)
    except (TrimError, ValueError) as error:
        _fail(str(error))


@app.command("trim")
def trim_cmd(
    speed: float = typer.Option(0.0, "--speed", help="Forward speed of the level flight, m/s (0: hover)."),
    as_json: bool = typer.Option(False, "--json", help="Print JSON instead of a table."),
    stabilizer: Optional[Stabilizer] = typer.Option(None, "--stabilizer", help=f"The attitude stabiliser: none, rate gyros, or rate and attitude feedback {_default('vehicle.stabilizer')}."),
    config: Optional[Path] = typer.Option(None, "--config", help="YAML settings file (`vehicle.*` are the helicopter's parameters)."),
    preset: Optional[PresetName] = typer.Option(None, "--preset", help=PRESET_HELP),
) -> None:
    """Trim the helicopter in hover or steady level flight.

    Prints the controls (deg), pitch and roll, flapping, main-rotor thrust, induced
    velocity (and momentum theory's for the same thrust), rotor torque and power, and the
    tail-rotor thrust. Pitch > 0 is nose up, roll > 0 right side down; beta1c > 0 tilts
    the disc forward, beta1s > 0 to the right.

    Example: rotornav trim --speed 8
    """
    _, heli = _heli_settings(config, preset, stabilizer)
    summary = _trim_or_fail(heli, speed).summary(heli)
    if as_json:
        typer.echo(json_text(summary))
        return
    c = summary["controls_deg"]
    f = summary["flapping_deg"]
    typer.echo(f"trim at {speed:g} m/s ({summary['iterations']} Newton iterations, residual {summary['residual']:.1e})")
    typer.echo(f"controls  theta0 {c['theta0']:.3f}  theta1c {c['theta1c']:.3f}  theta1s {c['theta1s']:.3f}  theta_tr {c['theta_tr']:.3f} deg")
    typer.echo(f"attitude  pitch {summary['pitch_deg']:.3f}  roll {summary['roll_deg']:.3f} deg")
    typer.echo(f"flapping  beta0 {f['beta0']:.3f}  beta1c {f['beta1c']:.3f}  beta1s {f['beta1s']:.3f} deg")
    typer.echo(f"rotor     thrust {summary['thrust_N']:.4f} N (weight {summary['weight_N']:.4f} N), induced velocity "
               f"{summary['induced_velocity_mps']:.4f} m/s (momentum theory at this thrust and speed, disc edgewise: "
               f"{summary['momentum_induced_velocity_mps']:.4f} m/s)")
    typer.echo(f"          torque {summary['rotor_torque_Nm']:.4f} N m, power {summary['rotor_power_W']:.2f} W")
    typer.echo(f"tail      thrust {summary['tail_thrust_N']:.4f} N, induced velocity {summary['tail_induced_velocity_mps']:.3f} m/s")


@app.command()
def linearize(
    speed: float = typer.Option(0.0, "--speed", help="Forward speed of the trim point, m/s (0: hover)."),
    as_json: bool = typer.Option(False, "--json", help="Print JSON instead of a table."),
    stabilizer: Optional[Stabilizer] = typer.Option(None, "--stabilizer", help=f"The attitude stabiliser: none, rate gyros, or rate and attitude feedback {_default('vehicle.stabilizer')}."),
    config: Optional[Path] = typer.Option(None, "--config", help="YAML settings file."),
    preset: Optional[PresetName] = typer.Option(None, "--preset", help=PRESET_HELP),
) -> None:
    """The linear model about a trim point (the paper's eq. 7): A, B, C and the eigenvalues.

    States u, v, w, p, q, r, psi, theta, phi (flight-dynamics frames: body x forward, y
    right, z down); controls theta0, theta1c, theta1s, theta_tr (rad); outputs the earth
    velocity and the heading. The flapping is quasi-steady.

    Example: rotornav linearize --speed 4 --json
    """
    from rotornav.config import CONTROL_NAMES
    from rotornav.vehicle.linearize import LINEAR_STATES, OUTPUTS
    from rotornav.vehicle.linearize import linearize as linearize_model

    _, heli = _heli_settings(config, preset, stabilizer)
    model = linearize_model(heli, _trim_or_fail(heli, speed))
    ev = model.eigenvalues
    if as_json:
        typer.echo(json_text({
            "speed_mps": speed, "states": list(LINEAR_STATES), "controls": list(CONTROL_NAMES), "outputs": list(OUTPUTS),
            "frames": "body x forward, y right, z down; earth x as rotornav's, y = -north, z down; rad, m/s",
            "A": model.a.tolist(), "B": model.b.tolist(), "C": model.c.tolist(),
            "s_trim": model.s_trim.tolist(), "u_trim": model.c_trim.tolist(),
            "eigenvalues": [[float(e.real), float(e.imag)] for e in ev],
        }, indent=2))
        return
    import numpy as np

    with np.printoptions(precision=4, suppress=True, linewidth=160):
        typer.echo(f"linear model about the trim at {speed:g} m/s; states u, v, w (m/s), p, q, r (rad/s), psi, theta, phi (rad); controls in rad")
        typer.echo(f"A =\n{model.a}\nB (columns {', '.join(CONTROL_NAMES)}) =\n{model.b}\nC =\n{model.c}")
    typer.echo("eigenvalues (1/s):")
    for e in ev:
        extra = f"  (omega {abs(e):.2f} rad/s, zeta {-e.real / abs(e):.2f})" if abs(e.imag) > 1e-9 else ""
        typer.echo(f"  {e.real:10.4f} {e.imag:+10.4f}j{extra}")


@app.command()
def maneuver(
    name: Maneuver = typer.Argument(..., metavar="MANEUVER", help="The ADS-33 course to fly.", show_default=False),
    wind: Optional[float] = typer.Option(None, "--wind", help=f"Gusts, one sigma per earth axis each command step, m/s (paper: 0.2) {_default('maneuver.wind_sigma_mps')}.", rich_help_panel="Disturbances"),
    command_noise: Optional[float] = typer.Option(None, "--command-noise", help=f"Command noise, one sigma, as a fraction of each command (paper: 0.02) {_default('maneuver.command_noise')}.", rich_help_panel="Disturbances"),
    seed: int = typer.Option(0, "--seed", min=0, help="Seed of the disturbances.", rich_help_panel="Disturbances"),
    model: Optional[ControlModel] = typer.Option(None, "--model", help=f"Model the inverse simulation integrates {_default('control.model')}.", rich_help_panel="Controller"),
    out: Optional[Path] = typer.Option(None, "--out", help="Output folder [default: a dated folder under runs/].", rich_help_panel="Output"),
    config: Optional[Path] = typer.Option(None, "--config", help="YAML settings file (`maneuver.slalom.*`, `maneuver.pirouette.*` size the courses).", rich_help_panel="Settings"),
    preset: Optional[PresetName] = typer.Option(None, "--preset", help=PRESET_HELP, rich_help_panel="Settings"),
) -> None:
    """Fly an ADS-33 manoeuvre: commands by inverse simulation, flown on the nonlinear model.

    Writes maneuver.csv (time; desired and obtained position, velocity and heading;
    computed and applied commands; attitudes; flapping; wind), metrics.json (tracking
    errors and the Froude-scaled ADS-33 desired-performance checks) and maneuver.png (as
    the paper's Fig. 5 and 6). Exit status 1 when the vehicle could not fly it.

    Example: rotornav maneuver pirouette --wind 0.2 --command-noise 0.02
    """
    import numpy as np

    from rotornav.control import InverseSimulation
    from rotornav.io.runs import make_run_dir
    from rotornav.io.tables import write_csv
    from rotornav.maneuvers import MANEUVER_UNITS, fly, metrics, tolerance_bands, trajectory
    from rotornav.vehicle import TrimError
    from rotornav.viz import plot_maneuver

    settings = _settings(config, preset, maneuver__wind_sigma_mps=wind, maneuver__command_noise=command_noise, control__model=model)
    try:
        traj = trajectory(name, settings)
        controller = InverseSimulation(settings.vehicle, settings.control)
    except (ValueError, TrimError) as error:
        _fail(str(error))
    folder = make_run_dir(out, name)
    steps = len(traj.t) - 1
    with typer.progressbar(length=steps, label=f"flying {name}", file=None) as bar:
        done = [0]

        def advance(k: int, total: int) -> None:
            bar.update(k - done[0])
            done[0] = k

        flight = fly(traj, settings, np.random.default_rng(seed), controller, progress=advance)
    m, table = metrics(flight, settings), flight.table()
    write_csv(folder / "maneuver.csv", table, MANEUVER_UNITS)
    write_text_atomic(folder / "metrics.json", json_text(m) + "\n")
    write_text_atomic(folder / "config.yaml", settings.to_yaml())
    ms = settings.maneuver
    parts = [f"gusts {ms.wind_sigma_mps:g} m/s"] if ms.wind_sigma_mps else []
    parts += [f"command noise {ms.command_noise:.1%}"] if ms.command_noise else []
    parts += [f"command noise {ms.command_noise_deg:g} deg"] if ms.command_noise_deg else []
    disturbed = ", " + ", ".join(parts) if parts else ", no disturbances"
    plot_maneuver(table, folder / "maneuver.png",
                  f"{name}: inverse simulation ({settings.control.model} model) flown on the nonlinear model{disturbed}",
                  tolerance_bands(traj, settings))
    typer.echo(f"{name:9s} position error RMS {m['position_rms_m'] * 100:.2f} cm, max {m['position_max_m'] * 100:.2f} cm; "
               f"heading RMS {m['heading_rms_deg']:.2f} deg, max {m['heading_max_deg']:.2f} deg")
    for key, check in m["ads33"].items():
        typer.echo(f"  ADS-33 {key:15s} {check['value']:.4f} {check['unit']} (limit {check['limit']:g} {check['unit']}): "
                   f"{'met' if check['met'] else 'NOT met'}")
    typer.echo(f"wrote     {final_place(folder)}/ (maneuver.csv, metrics.json, maneuver.png, config.yaml)")
    if flight.stopped or flight.saturation:
        held = sorted({c for _, c in flight.saturation})
        first = {c: next(t for t, cc in flight.saturation if cc == c) for c in held}
        detail = "; ".join(f"{c} at its limit first at t = {t:.1f} s" for c, t in first.items())
        typer.secho(f"the vehicle cannot fly this {name} as set: " + (flight.stopped or detail)
                    + (f" ({detail})" if flight.stopped and detail else ""), fg=typer.colors.YELLOW, err=True)
        raise typer.Exit(1)


@app.command()
def fly(
    world_spec: str = typer.Option("office", "--world", help=f"A generator ({', '.join(WORLD_KINDS)}), seeded by --world-seed, or a map file.", rich_help_panel="World"),
    world_seed: int = typer.Option(0, "--world-seed", min=0, help="Seed of the generator.", rich_help_panel="World"),
    cell_m: Optional[float] = typer.Option(None, "--cell-m", help=f"Cell size of a Moving AI map, m {_default('world.movingai_cell_m')}.", rich_help_panel="World"),
    start: Optional[str] = typer.Option(None, "--start", help="Start x,y or x,y,psi_deg (m, deg) [the world's default; without a heading it faces the goal].", rich_help_panel="World"),
    goal: Optional[str] = typer.Option(None, "--goal", help="Goal x,y in m [the world's default].", rich_help_panel="World"),
    seed: int = typer.Option(0, "--seed", min=0, help="Seed of every random draw of the flight (laser noise, gusts, command noise).", rich_help_panel="Flight"),
    animate: bool = typer.Option(False, "--animate", help="Also write flight.mp4 where ffmpeg is present, else flight.gif.", rich_help_panel="Output"),
    bag: bool = typer.Option(False, "--bag", help="Also write flight_bag/, a ROS 2 bag (MCAP) of the flight for ros2 bag play, RViz and Foxglove (extra 'bags').", rich_help_panel="Output"),
    out: Optional[Path] = typer.Option(None, "--out", help="Output folder [default: a dated folder under runs/].", rich_help_panel="Output"),
    config: Optional[Path] = typer.Option(None, "--config", help="YAML settings file (`mission.*` for rates, regimes and disturbances).", rich_help_panel="Settings"),
    preset: Optional[PresetName] = typer.Option(None, "--preset", help=PRESET_HELP, rich_help_panel="Settings"),
) -> None:
    """Fly the helicopter to the goal through a building it does not know: the whole system.

    SLAM on the laser alone, A* and the potential field, inverse simulation at 10 Hz, the
    disturbed nonlinear helicopter. Writes summary.json, true.tum, estimated.tum,
    telemetry.csv, the SLAM map (map.yaml, map.pgm), the true world (world.yaml,
    world.pgm), config.yaml and the figures flight.png, commands.png, errors.png (and, with
    --animate, flight.mp4 where ffmpeg is present, else flight.gif; with --bag, flight_bag/).
    Exit status 1 unless the goal is reached or proved unreachable.

    Example: rotornav fly --world maze --world-seed 2 --bag
    """
    import sys

    import numpy as np

    from rotornav.geometry import Pose2
    from rotornav.io.map_server import write_grid_map
    from rotornav.io.runs import make_run_dir
    from rotornav.io.tables import write_csv
    from rotornav.io.tum import write_tum
    from rotornav.mission import fly_mission
    from rotornav.recorder import TELEMETRY_UNITS
    from rotornav.viz import animate_flight, plot_commands, plot_errors, plot_flight
    from rotornav.world import write_world_map

    if bag:
        _need_bags()
    settings = _settings(config, preset, world__movingai_cell_m=cell_m)
    w = resolve_world(world_spec, world_seed, settings)
    start_pose, g = _endpoints(w, start, goal, settings.vehicle.radius_m, with_heading=True)
    folder = make_run_dir(out, f"fly_{w.name}")

    tty = sys.stderr.isatty()

    def progress(t: float, regime: str) -> None:
        # On a terminal one line redrawn each flight second; in a log a line per 10 s.
        if tty:
            sys.stderr.write(f"\rflying {w.name}: t = {t:6.1f} s, {regime:9s}")
        elif round(t) % 10 == 0:
            sys.stderr.write(f"flying {w.name}: t = {t:6.1f} s, {regime}\n")
        sys.stderr.flush()

    try:
        result = fly_mission(w, start_pose, g, settings, seed, progress=progress, keep_scans=bag)
    except ValueError as error:
        _fail(str(error))
    if tty:
        sys.stderr.write("\n")
    summary = result.summary()
    T = result.telemetry
    write_text_atomic(folder / "summary.json", json_text(summary) + "\n")
    write_tum(folder / "true.tum", T["t"], [Pose2(x, y, p) for x, y, p in zip(T["x"], T["y"], T["psi"])], T["z"])
    # The SLAM is planar: its poses at the onboard estimate's height then.
    write_tum(folder / "estimated.tum", result.slam_t, [Pose2(*p) for p in result.slam_estimated],
              np.interp(result.slam_t, T["t"], T["z_est"]) if len(T["t"]) else None)
    write_csv(folder / "telemetry.csv", T, TELEMETRY_UNITS)
    write_grid_map(folder / "map.yaml", result.grid)
    write_world_map(w, folder / "world.yaml", settings.world.map_resolution_m)
    write_text_atomic(folder / "config.yaml", settings.to_yaml())
    radius = settings.vehicle.radius_m
    plot_flight(w, result, folder / "flight.png", radius, settings.planner.obstacle_hits)
    plot_commands(T, folder / "commands.png")
    plot_errors(result, folder / "errors.png")
    written = ["summary.json", "true.tum", "estimated.tum", "telemetry.csv", "map.yaml", "map.pgm", "world.yaml",
               "world.pgm", "config.yaml", "flight.png", "commands.png", "errors.png"]
    if animate:
        import shutil

        name = "flight.mp4" if shutil.which("ffmpeg") else "flight.gif"  # mp4 where ffmpeg is present
        animate_flight(w, result, folder / name, radius, settings.planner.obstacle_hits)
        written.append(name)
    if bag:
        from rotornav.io.bags import write_run_bag
        from rotornav.io.run_bag import flight_bag

        write_run_bag(folder / "flight_bag", flight_bag(result, settings.planner.obstacle_hits, settings.mission.altitude_m))
        written.append("flight_bag/")
    s = summary
    share = ", ".join(f"{k} {100 * v:.0f} %" for k, v in s["time_share"].items())
    typer.echo(f"outcome   {s['outcome']}: {s['reason']}")
    typer.echo(f"flight    {s['flight_time_s']:.1f} s, {s['flown_length_m']:.2f} m flown, {s['optimal_length_m']:.2f} m optimal "
               f"(ratio {s['length_ratio']:.3f}), {s['replans']} replans, {s['hovers']} hover{'s' if s['hovers'] != 1 else ''}")
    typer.echo(f"SLAM      position error RMS {100 * s['slam_position_rms_m']:.2f} cm (max {100 * s['slam_position_max_m']:.2f}), "
               f"heading RMS {s['slam_heading_rms_deg']:.3f} deg (max {s['slam_heading_max_deg']:.3f}); "
               f"{s['slam_failed']} of {s['slam_updates']} scans not matched")
    if "slam_graph" in s:
        _echo_graph(s["slam_graph"])
    typer.echo(f"time      {s['wall_time_s']:.1f} s wall, {s['real_time_factor']:.1f} x real time; {share}")
    typer.echo(f"wrote     {final_place(folder)}/ ({', '.join(written)})")
    if s["outcome"] not in ("reached", "unreachable"):
        raise typer.Exit(1)


@app.command()
def campaign(
    campaign_file: Optional[Path] = typer.Argument(None, help="A YAML campaign file (worlds, world_seeds, seeds, set, config, time_limit_s) instead of the options."),
    out: Path = typer.Option(..., "--out", help="Campaign folder: results.jsonl, summary.csv, summary.md, paired.csv, success.png, errors.png.", rich_help_panel="Output"),
    worlds: str = typer.Option("office", "--worlds", help=f"Comma-separated world kinds ({', '.join(WORLD_KINDS)}) or map files.", rich_help_panel="What to vary"),
    world_seeds: str = typer.Option("0", "--world-seeds", help="World seeds: a range 0..9 or a list 1,4,7.", rich_help_panel="What to vary"),
    seeds: str = typer.Option("0", "--seeds", help="Flight seeds: a range or a list.", rich_help_panel="What to vary"),
    sets: Optional[list[str]] = typer.Option(None, "--set", help="KEY=V1,V2,... for any setting by its dotted name (repeatable).", rich_help_panel="What to vary"),
    engine: Literal["local", "ray"] = typer.Option("local", "--engine", help="A pool of processes on this machine, or a Ray cluster.", rich_help_panel="Engine"),
    workers: Optional[int] = typer.Option(None, "--workers", min=1, help="Processes for the local engine [the number of cores].", rich_help_panel="Engine"),
    address: Optional[str] = typer.Option(None, "--address", help="Ray cluster address [start a local Ray].", rich_help_panel="Engine"),
    time_limit: float = typer.Option(600.0, "--time-limit-s", min=0, help="A mission running longer is recorded as failed, s (0: none).", rich_help_panel="Engine"),
    config: Optional[Path] = typer.Option(None, "--config", help="YAML settings file the --set values are laid over.", rich_help_panel="Settings"),
    preset: Optional[PresetName] = typer.Option(None, "--preset", help=PRESET_HELP, rich_help_panel="Settings"),
) -> None:
    """Run many missions: every world x world seed x seed x setting value.

    Each finished mission is appended to DIR/results.jsonl at once; running the same
    command again resumes, skipping what is done. A mission that raises or passes the
    time limit is recorded as failed and the campaign goes on. At the end: summary.csv
    and summary.md (per value: runs, success rate with a 95 % interval, SLAM error and
    length ratio quantiles, real-time factor), success.png and errors.png.

    A setting given two or more values is also compared mission by mission: each later
    value against the first, on the same world, world seed and seed (summary.md and
    paired.csv: the SLAM RMS and largest-error ratios as geometric means of the pairs'
    ratios with their standard errors). A change of a few per cent is lost between the
    medians of missions that differ several times over, and shows in the pairs.

    Example: rotornav campaign --worlds office,maze --world-seeds 0..4 --seeds 0,1 --set mission.slam_rate_hz=2,5 --out runs/rates
    """
    from rotornav.campaign import Campaign, CampaignError, parse_sets, parse_values, run_campaign, write_summary

    try:
        if campaign_file is not None:
            spec = Campaign.from_file(campaign_file)
        else:
            spec = Campaign(worlds.split(","), parse_values(world_seeds, "--world-seeds"), parse_values(seeds, "--seeds"),
                            parse_sets(sets or []), str(config) if config else None, time_limit, preset)
        total = len(spec.runs())
    except (CampaignError, ConfigError) as error:
        _fail(str(error))
    typer.echo(f"campaign  {total} missions on {engine}" + (f" ({workers} workers)" if engine == "local" and workers else ""))

    import sys

    tty = sys.stderr.isatty()

    def progress(done: int, total: int, counts) -> None:
        # A bar that fills, with the counts by outcome; on a terminal it redraws in place.
        filled = round(30 * done / total)
        tally = ", ".join(f"{k} {v}" for k, v in sorted(counts.items()))
        line = f"[{'#' * filled}{'.' * (30 - filled)}] {done}/{total}  {tally}"
        sys.stderr.write(("\r" + line + ("\n" if done == total else "")) if tty else line + "\n")
        sys.stderr.flush()

    try:
        records = run_campaign(spec, out, engine, workers, address, progress,
                               warn=lambda text: typer.secho(f"warning   {text}", fg=typer.colors.YELLOW, err=True),
                               resumed=lambda done, todo: typer.echo(f"resume    {done} done, {todo} to run (from {out}/results.jsonl)"))
    except CampaignError as error:
        _fail(str(error))
    except KeyboardInterrupt:
        typer.secho(f"stopped: the finished missions are in {out}/results.jsonl; run the same command to resume",
                    fg=typer.colors.YELLOW, err=True)
        raise typer.Exit(130)
    paths = write_summary(records, spec, out)
    typer.echo((Path(out) / "summary.md").read_text())
    typer.echo(f"wrote     {out}/ (results.jsonl, " + ", ".join(p.name for p in paths.values()) + ")")


@app.command()
def bench(
    json_path: Optional[Path] = typer.Option(None, "--json", help="Also write the figures as JSON to this file."),
    runs: int = typer.Option(500, "--runs", min=1, help="Timed calls per figure (the median is reported)."),
    only: Optional[list[BenchFigure]] = typer.Option(None, "--only", help="Run only this figure (repeatable; slam_update_large_ms runs only when named)."),
    against: Optional[Path] = typer.Option(
        None, "--against", help="Instead, time slam_update_ms with the defaults and with this YAML settings file's "
        "slam and grid settings, in turn on the same scans (a machine whose speed drifts slows both alike)."),
) -> None:
    """Time the hot paths (laser, grid, SLAM, A*, field, inverse simulation, helicopter): medians in ms.

    Example: rotornav bench --only slam_update_ms --json bench.json
    """
    from rotornav import bench as benchmarks

    progress = lambda name: typer.echo(f"{name} ...", err=True)  # noqa: E731
    if against is not None:
        if only:
            _fail("--against times slam_update_ms alone: leave out --only")
        try:
            other = load_settings(against)
        except ConfigError as error:
            _fail(str(error))
        result = benchmarks.compare_slam_update(other, runs, progress=progress)
        typer.echo(f"slam_update_ms   defaults {result['base_ms']:.4f}   {against.name} {result['other_ms']:.4f}   "
                   f"ratio {result['ratio']:.3f}   paired difference {result['paired_difference_ms']:+.4f} ms "
                   f"({runs} runs each)")
    else:
        try:
            result = benchmarks.run(runs, [f.value for f in only or []], progress=lambda name: progress(f"timing {name}"))
        except ValueError as error:
            _fail(str(error))
        typer.echo(benchmarks.format_table(result))
    text = json_text(result)
    if json_path is not None:
        write_text_atomic(json_path, text + "\n")
        typer.echo(f"wrote {json_path}")
    else:
        typer.echo(text)


if __name__ == "__main__":
    app()
