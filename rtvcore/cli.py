"""The ``rtv`` command: every workflow step can be run, timed and debugged by hand.

Each command is its handler with its options declared right above it
(:func:`command`); :func:`build_parser` only assembles them.
"""

from __future__ import annotations

import argparse
import json
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np

from rtvcore import __version__
from rtvcore.errors import RtvError
from rtvcore.metrics.glare_indices import SOURCE_THRESHOLD
from rtvcore.settings.presets import PRESETS

#: command groups (``rtv <group> <command>``) and their help
GROUPS = {"scene": "compile and inspect scenes",
          "glare-grid": "lightfield grids: annual glare at every point",
          "tradeoff": "the speed/accuracy study (snakemake tradeoff)",
          "config": "validate a study config"}


def arg(*flags: str, **kwargs) -> tuple[tuple[str, ...], dict]:
    """One option of a command, as ``argparse.ArgumentParser.add_argument`` takes it."""
    return flags, kwargs


#: the options of the workflow's step commands (``parents=`` of those commands)
STEP = (arg("--config", required=True, help="validated study config (study.json)"),
        arg("--scene", help="scene.h5"), arg("--sky", help="sky.h5"), arg("--points", help="points.h5"),
        arg("-o", "--output"))


@dataclass(frozen=True)
class Command:
    """A registered command: its name (``group name`` or ``name``), help, options, handler."""

    name: str
    help: str
    options: tuple = ()
    handler: Callable | None = None
    step: bool = False


COMMANDS: list[Command] = []


def command(name: str, help: str, *options, step: bool = False):
    """Register the decorated handler as ``rtv <name>`` with ``options`` (:func:`arg`);
    ``step``: also the workflow step options (:data:`STEP`)."""
    def register(handler):
        COMMANDS.append(Command(name, help, tuple(options), handler, step))
        return handler
    return register


def _cfg(path):
    from rtvcore.settings.config import load_config
    return load_config(path)


def _study(path):
    """A whole study config's :class:`~rtvcore.settings.study.StudySettings` (the trade-off
    study's steps read the whole study)."""
    from rtvcore.settings.study import study_settings
    return study_settings(_cfg(path))


def _job(path, step: str, item: str | None = None):
    """The settings of workflow step ``step`` from ``--config``: the slice the workflow wrote
    for it, or a whole study config (``item``: the grid or view of an item step)."""
    from rtvcore.settings.jobs import load_job
    return load_job(path, step, item)


@command("scene compile", "Radiance files / meshes -> scene.h5",
         arg("files", nargs="*", help="Radiance scene files, in order"),
         arg("-o", "--output", required=True),
         arg("--config", help="take files, meshes and settings from a study config"),
         arg("--tolerance", type=float, default=None,
             help="tessellation tolerance for curved surfaces [m] (default 0.01)"),
         arg("--allow-commands", action="store_true",
             help="run inline '!command' lines with the Radiance tools"),
         arg("--radiance", action="store_true",
             help="accept every primitive Radiance knows (BSDF, BRTDfunc, patterns, instances; "
                  "engine: radiance in a config does the same): only the radiance engine "
                  "renders such a scene"))
def _scene_compile(args) -> None:
    from rtvcore.scene.model import compile_scene

    from rtvcore.outputs.formats import check_extension
    check_extension(args.output, "h5", "rtv scene compile")
    files, meshes, groups = list(args.files), (), ()
    tol, allow, foreign_ok = args.tolerance, args.allow_commands, args.radiance
    if args.config:
        job = _job(args.config, "scene")
        files = files or list(job.scene.files)
        meshes, groups = job.scene.meshes, job.groups
        tol = job.scene.tessellation_tolerance if tol is None else tol
        allow = allow or job.scene.allow_commands
        foreign_ok = foreign_ok or job.engine == "radiance"
    if not files:
        raise RtvError("rtv scene compile: give scene files or --config")
    scene = compile_scene(files, meshes, 0.01 if tol is None else tol, allow, groups, foreign_ok)
    if args.config:
        from rtvcore.scene.model import check_window_groups
        check_window_groups(scene, groups)
    scene.write(args.output)
    print(f"{args.output}: {scene.n_triangles} triangles, {len(scene.materials)} materials, "
          f"{scene.degenerate_dropped} degenerate dropped")
    for entry in scene.foreign:
        print(f"  rendered by Radiance only: {entry}")


@command("scene info", "summary of a compiled scene", arg("scene"))
def _scene_info(args) -> None:
    from rtvcore.scene.model import Scene, scene_info

    print(scene_info(Scene.read(args.scene)))


@command("scene plan", "PNG floor plan with grids and views",
         arg("scene"), arg("points"), arg("-o", "--output", required=True),
         arg("--cut", type=float, default=1.5, help="section height [m]"), arg("--title", default=""))
def _scene_plan(args) -> None:
    from rtvcore.outputs.plan import plot_plan
    from rtvcore.scene.points import read_points
    from rtvcore.scene.model import Scene

    grids, views = read_points(args.points)
    plot_plan(Scene.read(args.scene), grids, views, args.output, args.cut, args.title)


@command("points", "grids and views of a study -> points.h5",
         arg("config", help="a study config, or the workflow's slice of step points, grid_points or "
                            "view_point"),
         arg("-o", "--output", required=True),
         arg("--grid", help="with a study config: only this grid"),
         arg("--view", help="with a study config: only this view"),
         arg("--pts-dir", help="also write one Radiance .pts file per grid here"),
         arg("--scene", help="compiled scene: refuse points inside geometry or on a surface"))
def _points(args) -> None:
    from rtvcore.scene.points import make_grids, make_views, write_points, write_pts
    from rtvcore.settings.jobs import points_job

    from rtvcore.outputs.formats import check_extension
    check_extension(args.output, "h5", "rtv points")
    job = points_job(args.config, args.grid, args.view)
    grids = make_grids(job.grids)
    views = make_views(job.views)
    if args.scene:
        from rtvcore.engine.embree import EmbreeEngine
        from rtvcore.scene.point_check import check_points
        from rtvcore.scene.model import Scene
        eng = EmbreeEngine(Scene.read(args.scene), geometry_only=True)   # intersections only
        for g, spec in zip(grids, job.grids):
            check_points(eng, g.positions, f"grid {g.name}", mode=spec.point_check)
        for name, p, spec in zip(views.names, views.positions, job.views):
            check_points(eng, p[None], f"view {name}", mode=spec.point_check)
    write_points(args.output, grids, views, {"study": job.study})
    if args.pts_dir:
        Path(args.pts_dir).mkdir(parents=True, exist_ok=True)
        for g in grids:
            write_pts(Path(args.pts_dir) / f"{g.name}.pts", g.positions, g.normals)
    for g in grids:
        print(f"grid {g.name}: {len(g.positions)} points ({g.mode})")
    print(f"views: {len(views.names)} with {len(views.directions)} directions")


@command("config check", "validate a study config and its files",
         arg("config"), arg("--resolved", help="write the config with defaults filled in (JSON)"))
def _config_check(args) -> None:
    from rtvcore.settings.config import check_files, load_config

    cfg = load_config(args.config)
    check_files(cfg)
    if args.resolved:
        Path(args.resolved).write_text(json.dumps(cfg, indent=2, sort_keys=True))
    print(f"{args.config}: valid study '{cfg['study']}'")


@command("sky", "weather file -> annual Perez sky (HDF5 or Radiance matrix)",
         arg("weather", nargs="?", help="EPW or .wea file"),
         arg("-o", "--output", required=True),
         arg("--config", help="take weather file and settings from a study config"),
         arg("--mf", type=int, default=4, choices=[1, 2, 4, 6], help="Reinhart subdivision"),
         arg("--ground-reflectance", type=float, default=0.2),
         arg("--north-rotation", type=float, default=0.0,
             help="angle from model +Y to true north, counter-clockwise [deg]"),
         arg("--sun-spacing", type=float, default=3.0, help="representative sun spacing [deg]"),
         arg("--schedule", default="lm83", choices=["lm83", "daylight", "all"]),
         arg("--chunk-hours", type=int, default=8760),
         arg("--dew-point-hours", type=int, default=3,
             help="trailing mean of the dew point over N hours (gendaymtx: 3)"),
         arg("--format", choices=["h5", "smx"], default=None,
             help="default: from the extension of -o (.h5 .hdf5: HDF5; .smx .mtx: matrix)"),
         arg("--matrix-format", choices=["float", "ascii", "double"], default=None,
             help="number format of a Radiance matrix (default float)"),
         arg("--with-sun", action="store_true", help="smx: add the sun to the patch that holds it"))
def _sky(args) -> None:
    from rtvcore.sky.annual import build_sky, sky_summary
    from rtvcore.sky.schedule import AnalysisSchedule
    from rtvcore.sky.weather import read_weather
    from rtvcore.outputs.formats import output_format

    fmt = output_format(args.output, args.format, command="rtv sky")
    if fmt == "h5" and (args.with_sun or args.matrix_format):
        raise RtvError(f"rtv sky: {args.output} is HDF5 (it holds the sun separately); "
                       "--with-sun and --matrix-format apply to Radiance matrices (-o *.smx)")
    if args.config:
        from rtvcore.steps.inputs import study_sky
        sky = study_sky(_job(args.config, "sky"))
    else:
        if not args.weather:
            raise RtvError("rtv sky: give a weather file or --config")
        sky = build_sky(read_weather(args.weather), args.mf, args.ground_reflectance,
                        args.north_rotation, AnalysisSchedule(args.schedule), args.sun_spacing,
                        args.chunk_hours, args.dew_point_hours)
    if fmt == "h5":
        sky.write(args.output)
    else:
        sky.write_smx(args.output, args.matrix_format or "float", args.with_sun)
    print(sky_summary(sky))


@command("dc", "daylight coefficients for a .pts file (Radiance matrix)",
         arg("scene", help="compiled scene.h5"),
         arg("points", help="Radiance .pts file (x y z dx dy dz)"),
         arg("-o", "--output", required=True),
         arg("--engine", choices=["embree", "radiance"], default="embree"),
         arg("--mf", type=int, default=4, choices=[1, 2, 4, 6]),
         arg("--bounces", type=int, default=PRESETS["default"].bounces,
             help="diffuse bounces (like -ab; default: the default preset's)"),
         arg("--samples", type=int, default=PRESETS["default"].sensor_samples,
             help="hemisphere samples per point"),
         arg("--seed", type=int, default=PRESETS["default"].seed),
         arg("--sky-portals", choices=["auto", "on", "off"], default=PRESETS["default"].sky_portals,
             help="Embree engine: next-event estimates of the sky through the glazing (auto: a "
                  "short pilot at some of the points decides, as for the grids)"),
         arg("--format", choices=["float", "ascii", "double"], default="float"),
         arg("--direct-sun", action="store_true",
             help="zero-bounce beam coefficients for the representative suns of --sky"),
         arg("--sky", help="sky.h5 whose representative suns --direct-sun uses"))
def _dc(args) -> None:
    from rtvcore.outputs.dc import sensor_dc, write_dc
    from rtvcore.engine import EngineSettings, make_engine
    from rtvcore.scene.points import read_pts
    from rtvcore.sky.radmatrix import write_matrix
    from rtvcore.scene.model import Scene

    from rtvcore.outputs.formats import check_extension
    check_extension(args.output, "smx", "rtv dc")
    scene = Scene.read(args.scene)
    pos, nrm = read_pts(args.points)
    st = EngineSettings(bounces=args.bounces, sensor_samples=args.samples, mf=args.mf,
                        seed=args.seed, sky_portals=args.sky_portals)
    if args.direct_sun:
        from rtvcore.sky.annual import AnnualSky
        if not args.sky:
            raise RtvError("rtv dc --direct-sun needs --sky sky.h5 (its representative suns)")
        suns = AnnualSky.read(args.sky, luminance=False).suns.directions
        coef = make_engine(args.engine, scene, st).direct_sun(pos, nrm, suns)
        write_matrix(args.output, np.repeat(coef[:, :, None], 3, axis=2), args.format,
                     command="rtv dc --direct-sun")
        print(f"{args.output}: {len(pos)} points x {len(suns)} suns (zero-bounce beam)")
        return
    coef = sensor_dc(scene, pos, nrm, args.engine, st)
    write_dc(args.output, coef, args.format)
    print(f"{args.output}: {coef.shape[0]} points x {coef.shape[1]} patches (ground first), "
          f"engine {args.engine}")


#: the glare rule's states (rtv glare-states) for the steps that apply the groups' rules
_GLARE_STATES = arg("--glare-states", help="the study's work/glare_states.h5 (window groups of rule glare)")


@command("grid-chunk", "hourly illuminance parts of a grid chunk",
         arg("--grid", required=True), arg("--chunk", type=int, required=True), step=True)
def _grid_chunk(args) -> None:
    from rtvcore.steps.grids import run_grid_chunk
    run_grid_chunk(_job(args.config, "grid_chunk"), args.scene, args.sky, args.points, args.grid, args.chunk,
                   args.output)
    print(f"{args.output}: grid {args.grid} chunk {args.chunk}")


@command("grid-report", "LM-83 metrics of a whole grid",
         arg("--grid", required=True), arg("--h5", required=True), arg("--summary", required=True),
         arg("chunks", nargs="+"), _GLARE_STATES, step=True)
def _grid_report(args) -> None:
    from rtvcore.steps.grids import run_grid_report
    summary = run_grid_report(_job(args.config, "grid_report"), args.sky, args.points, args.grid, args.chunks,
                              args.output, args.h5, args.glare_states)
    from rtvcore.h5store import write_text_atomic
    write_text_atomic(args.summary, json.dumps(summary))
    print(json.dumps(summary))


_SHADE_FIELD = arg("--shade-field", default="open",
                   help="open, or <window group>.<state index> joined by +: those groups in "
                        "those shade states, the others open")


@command("sample", "sample a view point's lightfields",
         arg("--view", required=True),
         arg("--sun-chunk", type=int, help="sample this chunk of the view suns (else the sky)"),
         arg("--sun-chunks", type=int, default=None,
             help="number of sun chunks (default: the config's chunks.sun_jobs; auto: 1)"),
         arg("--sky-lightfield", help="the view's sky lightfield (for --sun-chunk)"),
         arg("--suns-output", help="also sample all the view suns into this file, on the sky "
                                   "lightfield just written (one sun job; needs --suns-config)"),
         arg("--suns-config", help="the sun step's config, for --suns-output"),
         _SHADE_FIELD, step=True)
def _sample_view(args) -> None:
    from rtvcore.job_plan import sun_jobs
    from rtvcore.steps.sampling import run_sample_view, run_sample_view_sky, run_sample_view_suns
    shade = "" if args.shade_field == "open" else "shade_"
    if args.suns_output:
        if not (args.suns_config and args.sky) or args.sun_chunk is not None \
                or args.sun_chunks not in (None, 1) or args.sky_lightfield:
            raise RtvError("rtv sample: --suns-output samples the sky lightfield and every sun in "
                           "one job: give --suns-config and --sky, not --sun-chunk, --sun-chunks "
                           "or --sky-lightfield")
        run_sample_view(_job(args.config, f"sample_view_{shade}sky"),
                        _job(args.suns_config, f"sample_view_{shade}suns"), args.scene, args.sky,
                        args.points, args.view, args.output, args.suns_output, args.shade_field)
        print(f"{args.output}, {args.suns_output}: view {args.view}, shade field {args.shade_field}")
        return
    elif args.sun_chunk is None:
        job = _job(args.config, f"sample_view_{shade}sky")
        run_sample_view_sky(job, args.scene, args.points, args.view, args.output, args.shade_field)
    else:
        job = _job(args.config, f"sample_view_{shade}suns")
        n_chunks = args.sun_chunks or sun_jobs(job.sun_jobs, 1, 1)
        run_sample_view_suns(job, args.scene, args.sky, args.points, args.sky_lightfield, args.view,
                             args.sun_chunk, n_chunks, args.output, args.shade_field)
    print(f"{args.output}: view {args.view}, shade field {args.shade_field}")


_GRID = arg("--grid", required=True)
_POINT_CHUNK = arg("--chunk", type=int, required=True, help="point chunk")


@command("glare-grid sky", "sky lightfields of a point chunk", _GRID, _POINT_CHUNK, _SHADE_FIELD,
         step=True)
def _glare_grid_sky(args) -> None:
    from rtvcore.steps.sampling import run_sample_grid_sky
    shade = "" if args.shade_field == "open" else "shade_"
    run_sample_grid_sky(_job(args.config, f"glare_grid_{shade}sky", args.grid), args.scene, args.points, args.grid, args.chunk,
                        args.output, args.shade_field)
    print(f"{args.output}: glare grid {args.grid} sky chunk {args.chunk}")


@command("glare-grid suns", "sun lightfields of a point chunk for one sun job", _GRID, _POINT_CHUNK,
         arg("--sun-job", type=int, required=True),
         arg("--sun-jobs", type=int, default=None,
             help="number of sun jobs (default: the config's chunks.lightfield_sun_jobs; auto: 1)"),
         arg("--sky-lightfield", required=True), _SHADE_FIELD, step=True)
def _glare_grid_suns(args) -> None:
    from rtvcore.job_plan import sun_jobs
    from rtvcore.steps.sampling import run_sample_grid_suns
    shade = "" if args.shade_field == "open" else "shade_"
    job = _job(args.config, f"glare_grid_{shade}suns", args.grid)
    n_jobs = args.sun_jobs or sun_jobs(job.sun_jobs, 1, 1)
    run_sample_grid_suns(job, args.scene, args.sky, args.sky_lightfield, args.grid, args.chunk,
                         args.sun_job, n_jobs, args.output, args.shade_field)
    print(f"{args.output}: glare grid {args.grid} suns chunk {args.chunk}")


@command("glare-grid glare", "annual Ev, DGP, DGPs, UGR of a point chunk", _GRID, _POINT_CHUNK,
         arg("lightfields", nargs="+", help="the chunk's sky and sun files (every shade field)"),
         arg("--blinds-grid", help="grids/<grid>.h5 whose shade states the glare takes "
                                   "(shades: operated)"), _GLARE_STATES, step=True)
def _glare_grid_glare(args) -> None:
    from rtvcore.steps.glare_grids import run_grid_glare
    run_grid_glare(_job(args.config, "glare_grid", args.grid), args.scene, args.sky, args.points, args.grid, args.chunk,
                   args.lightfields, args.output, args.blinds_grid, args.glare_states)
    print(f"{args.output}: glare grid {args.grid} glare chunk {args.chunk}")


@command("glare-grid report", "the whole grid: HDF5, CSV, summary, plot", _GRID,
         arg("--h5", required=True), arg("--summary", required=True), arg("--plot"),
         arg("chunks", nargs="+"), step=True)
def _glare_grid_report(args) -> None:
    from rtvcore.h5store import write_text_atomic
    from rtvcore.steps.glare_grids import plot_glare_grid, run_glare_grid_report
    job = _job(args.config, "glare_grid_report", args.grid)
    summary = run_glare_grid_report(job, args.points, args.grid, args.chunks, args.h5, args.output)
    write_text_atomic(args.summary, json.dumps(summary))
    if args.plot:
        plot_glare_grid(Path(args.output), Path(args.plot),
                        f"{job.study}: glare autonomy, grid {args.grid}", args.scene)
    print(json.dumps(summary))


@command("view-glare", "annual glare table of a view",
         arg("--view", required=True), arg("lightfields", nargs="+"),
         arg("--blinds-grid", help="grids/<grid>.h5 whose blinds rule labels the hours"), _GLARE_STATES,
         step=True)
def _view_glare(args) -> None:
    from rtvcore.steps.view_glare import run_view_glare
    info = run_view_glare(_job(args.config, "view_glare"), args.scene, args.sky, args.points, args.view,
                          args.lightfields, args.output, blinds_h5=args.blinds_grid,
                          glare_states=args.glare_states)
    print(json.dumps(info))


@command("view-field-glare", "DGP of a view in each shade state of the groups of rule glare",
         arg("--view", required=True), arg("lightfields", nargs="+"), step=True)
def _view_field_glare(args) -> None:
    from rtvcore.steps.view_glare import run_view_field_glare
    run_view_field_glare(_job(args.config, "view_field_glare"), args.scene, args.sky, args.points, args.view,
                         args.lightfields, args.output)
    print(f"{args.output}: view {args.view}")


@command("glare-states", "the glare rule's shade states from every view's shade-field glare",
         arg("--config", required=True), arg("-o", "--output", required=True),
         arg("fields", nargs="+", help="work/glare_fields/<view>.h5 files"))
def _glare_states(args) -> None:
    from rtvcore.steps.view_glare import run_glare_states
    print(json.dumps(run_glare_states(_job(args.config, "glare_states"), args.fields, args.output)))


@command("sunlight", "EN 17037 exposure to sunlight at each window's reference point",
         arg("--config", required=True), arg("--scene", required=True),
         arg("--points", required=True), arg("-o", "--output", required=True))
def _sunlight(args) -> None:
    from rtvcore.steps.sunlight import run_sunlight_exposure
    rows = run_sunlight_exposure(_job(args.config, "sunlight_exposure"), args.scene, args.points,
                                 args.output)
    for r in rows:
        print(f"{r['group']} / {r['window']}: {r['sun_hours']:.2f} h on {r['date']} "
              f"({r['en17037_sunlight_level']})")


@command("images", "fisheye HDR + false-colour PNG for configured hours (traced per pixel)",
         arg("--view", required=True), arg("--out-dir", required=True),
         arg("--blinds-grid", help="grids/<grid>.h5 whose shade states the pictures take"),
         _GLARE_STATES, step=True)
def _images(args) -> None:
    from rtvcore.steps.images import run_images
    names = run_images(_job(args.config, "images", args.view), args.scene, args.sky, args.points, args.view,
                       args.out_dir, blinds_h5=args.blinds_grid, glare_states=args.glare_states)
    print("\n".join(names))


@command("report", "summary tables, study.h5, plots",
         arg("--config", required=True), arg("--out-dir", required=True),
         arg("--grid-summaries", nargs="*", default=[]), arg("--grid-h5", nargs="*", default=[]),
         arg("--glare", nargs="*", default=[]),
         arg("--grid-csv", nargs="*", default=[],
             help="grid tables for the plots (default: OUT_DIR/grids/<grid>.csv)"),
         arg("--study-json", help="the whole validated config for study.h5 (default: --config)"),
         arg("--scene", help="scene.h5: outline walls and windows on the grid maps"),
         arg("--compliance", help="compliance.csv: blinds-open sDA in the grid map titles"))
def _report(args) -> None:
    from rtvcore.outputs.report import write_report
    job = _job(args.config, "report")
    write_report(job.study, job.dgp_thresholds, list(job.scene_files) + [job.weather_file],
                 Path(args.out_dir), [Path(p) for p in args.grid_summaries],
                 [Path(p) for p in args.grid_h5], [Path(p) for p in args.glare],
                 Path(args.study_json or args.config),
                 [Path(p) for p in args.grid_csv] if args.grid_csv else None,
                 scene_path=args.scene, compliance_csv=args.compliance)
    print(f"report written to {args.out_dir}")


@command("summary", "what a finished study found, and where its files are",
         arg("folder", help="results/<study>"))
def _summary(args) -> None:
    from rtvcore.outputs.report import run_summary_text
    print(run_summary_text(args.folder))


@command("handoff", "compliance.csv and the blinds schedules",
         arg("--config", required=True), arg("--sky", required=True), arg("--out-dir", required=True),
         arg("--scene", help="scene.h5 (with --points and --glare: the glare rule)"),
         arg("--points", help="points.h5"),
         arg("--glare", nargs="*", default=[], help="glare/<view>.csv files"),
         arg("chunks", nargs="*", help="grid chunk files work/grid/<grid>/chunk_<k>.h5"), _GLARE_STATES)
def _handoff(args) -> None:
    from rtvcore.steps.handoff import run_handoff
    print(json.dumps(run_handoff(_job(args.config, "handoff"), args.sky, _grid_chunk_paths(args.chunks),
                                 args.out_dir, args.scene, args.points, args.glare,
                                 args.glare_states)))


def _grid_chunk_paths(paths) -> dict[str, list]:
    """Grid chunk files ``work/grid/<grid>/chunk_<k>.h5`` by grid."""
    chunks: dict = {}
    for p in paths:
        chunks.setdefault(Path(p).parent.name, []).append(p)
    return chunks


@command("honeybee", "the honeybee-radiance results folder of the grids",
         arg("--config", required=True), arg("--sky", required=True), arg("--out-dir", required=True),
         arg("chunks", nargs="*", help="grid chunk files work/grid/<grid>/chunk_<k>.h5"), _GLARE_STATES)
def _honeybee(args) -> None:
    from rtvcore.steps.handoff import run_honeybee
    run_honeybee(_job(args.config, "honeybee"), args.sky, _grid_chunk_paths(args.chunks), args.out_dir,
                 args.glare_states)


@command("glare", "glare metrics of an angular fisheye HDR (like evalglare)",
         arg("image"),
         arg("--threshold", type=float, default=SOURCE_THRESHOLD,
             help="source threshold [cd/m2], or a factor on the mean luminance if <= 100"),
         arg("--low-light", action="store_true", help="low-light correction below 1000 lx"),
         arg("--no-peaks", action="store_true",
             help="no peak extraction (evalglare -x): pixels >= 50000 cd/m2 stay in their source"),
         arg("--search-radius", type=float, default=0.2,
             help="evalglare's -r [rad]: source pixels within half of it are one source"))
def _glare(args) -> None:
    from rtvcore.metrics.glare import glare_from_picture
    from rtvcore.outputs.hdr import read_hdr
    r = glare_from_picture(read_hdr(args.image), args.threshold, args.low_light,
                           peaks=not args.no_peaks, search_radius=args.search_radius)
    print("dgp,dgps,ugr,ev,avg_lum,max_lum,source_lum,source_omega,sources")
    print(f"{r.dgp:.6f},{r.dgps:.6f},{r.ugr:.6f},{r.ev:.4f},{r.avg_lum:.4f},{r.max_lum:.4f},"
          f"{r.source_lum:.4f},{r.source_omega:.6f},{r.n_sources}")


_VIEW = arg("--view", required=True)
_HOURS = arg("--hours", required=True)


@command("tradeoff hours", "choose the test hours", step=True)
def _tradeoff_hours(args) -> None:
    from rtvcore.tradeoff import steps
    rows = steps.run_hours(_study(args.config), args.scene, args.sky, args.points, args.output)
    print(rows.to_string(index=False))


@command("tradeoff method", "one setting or reference at one view point",
         arg("--method", required=True), _VIEW, _HOURS,
         arg("--costs", required=True, help="JSON of rays, samples, times, bytes"),
         arg("--adaptive-costs", help="the default setting's cost JSON (for LOW)"), step=True)
def _tradeoff_method(args) -> None:
    from rtvcore.tradeoff import steps
    steps.run_method(_study(args.config), args.method, args.scene, args.points, args.hours, args.view,
                     args.output, args.costs, args.adaptive_costs)


@command("tradeoff radiance", "rpict + evalglare + rtrace reference",
         _VIEW, _HOURS, arg("--costs", required=True), step=True)
def _tradeoff_radiance(args) -> None:
    from rtvcore.tradeoff import steps
    steps.run_radiance(_study(args.config), args.points, args.hours, args.view, args.output, args.costs)


@command("tradeoff grid", "blinds-open grid illuminance of one run", arg("--run", required=True), step=True)
def _tradeoff_grid(args) -> None:
    from rtvcore.tradeoff import steps
    steps.run_grid(_study(args.config), args.run, args.scene, args.points, args.output)


@command("tradeoff report", "error tables and Pareto plot",
         arg("--config", required=True), arg("--folder", required=True, help="results/<study>/tradeoff"),
         arg("--out-dir", required=True))
def _tradeoff_report(args) -> None:
    from rtvcore.tradeoff.report import write_report
    print(write_report(_study(args.config), args.folder, args.out_dir))


def build_parser() -> argparse.ArgumentParser:
    """The ``rtv`` parser: every registered :data:`COMMANDS` entry, in groups (:data:`GROUPS`)."""
    p = argparse.ArgumentParser(prog="rtv", description=__doc__.split("\n\n")[0])
    p.add_argument("--version", action="version", version=f"rtv {__version__}")
    sub = p.add_subparsers(dest="command", required=True)
    step = argparse.ArgumentParser(add_help=False)
    for flags, kwargs in STEP:
        step.add_argument(*flags, **kwargs)
    groups: dict[str, argparse._SubParsersAction] = {}
    for c in COMMANDS:
        where, name = sub, c.name
        if " " in c.name:
            group, name = c.name.split(" ", 1)
            if group not in groups:
                groups[group] = sub.add_parser(group, help=GROUPS[group]).add_subparsers(
                    dest=f"{group.replace('-', '_')}_command", required=True)
            where = groups[group]
        q = where.add_parser(name, parents=[step] if c.step else [], help=c.help)
        for flags, kwargs in c.options:
            q.add_argument(*flags, **kwargs)
        q.set_defaults(func=c.handler)
    return p


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        args.func(args)
    except RtvError as exc:
        print(f"rtv: error: {exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
