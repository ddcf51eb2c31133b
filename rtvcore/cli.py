"""The ``rtv`` command: every workflow step can be run, timed and debugged by hand."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

from . import __version__
from .errors import RtvError
from .metrics import SOURCE_THRESHOLD
from .presets import PRESETS


def _scene_compile(args) -> None:
    from .config import load_config
    from .scene import compile_scene

    from .formats import check_extension
    check_extension(args.output, "h5", "rtv scene compile")
    files, meshes, groups = list(args.files), [], []
    tol, allow = args.tolerance, args.allow_commands
    if args.config:
        cfg = load_config(args.config)
        files = files or cfg["scene"]["files"]
        meshes = cfg["scene"].get("meshes", [])
        groups = cfg.get("window_groups", [])
        tol = cfg["scene"]["tessellation_tolerance"] if tol is None else tol
        allow = allow or cfg["scene"]["allow_commands"]
    if not files:
        raise RtvError("rtv scene compile: give scene files or --config")
    scene = compile_scene(files, meshes, 0.01 if tol is None else tol, allow, groups)
    if args.config:
        from .scene import check_window_groups
        check_window_groups(scene, groups)
    scene.write(args.output)
    print(f"{args.output}: {scene.n_triangles} triangles, {len(scene.materials)} materials, "
          f"{scene.degenerate_dropped} degenerate dropped")


def _scene_info(args) -> None:
    from .scene import Scene, scene_info

    print(scene_info(Scene.read(args.scene)))


def _scene_plan(args) -> None:
    from .plan import plot_plan
    from .points import read_points
    from .scene import Scene

    grids, views = read_points(args.points)
    plot_plan(Scene.read(args.scene), grids, views, args.output, args.cut, args.title)


def _points(args) -> None:
    from .config import check_files, load_config
    from .points import grids_from_config, make_views, write_points, write_pts

    from .formats import check_extension
    check_extension(args.output, "h5", "rtv points")
    cfg = load_config(args.config)
    check_files(cfg)
    grids = grids_from_config(cfg["grids"])
    views = make_views(cfg.get("views", []))
    if args.scene:
        from .engine.embree import EmbreeEngine
        from .point_check import check_points
        from .scene import Scene
        eng = EmbreeEngine(Scene.read(args.scene))
        for g, spec in zip(grids, cfg["grids"]):
            check_points(eng, g.positions, f"grid {g.name}", mode=spec["point_check"])
        for name, p, spec in zip(views.names, views.positions, cfg.get("views", [])):
            check_points(eng, p[None], f"view {name}", mode=spec["point_check"])
    write_points(args.output, grids, views, {"study": cfg["study"]})
    if args.pts_dir:
        Path(args.pts_dir).mkdir(parents=True, exist_ok=True)
        for g in grids:
            write_pts(Path(args.pts_dir) / f"{g.name}.pts", g.positions, g.normals)
    for g in grids:
        print(f"grid {g.name}: {len(g.positions)} points ({g.mode})")
    print(f"views: {len(views.names)} with {len(views.directions)} directions")


def _config_check(args) -> None:
    from .config import check_files, load_config

    cfg = load_config(args.config)
    check_files(cfg)
    if args.resolved:
        Path(args.resolved).write_text(json.dumps(cfg, indent=2, sort_keys=True))
    print(f"{args.config}: valid study '{cfg['study']}'")


def _sky(args) -> None:
    from .config import load_config
    from .sky import build_sky, sky_from_config, sky_summary
    from .weather import read_weather
    from .formats import output_format

    fmt = output_format(args.output, args.format, command="rtv sky")
    if fmt == "h5" and (args.with_sun or args.matrix_format):
        raise RtvError(f"rtv sky: {args.output} is HDF5 (it holds the sun separately); "
                       "--with-sun and --matrix-format apply to Radiance matrices (-o *.smx)")
    if args.config:
        sky = sky_from_config(load_config(args.config))
    else:
        if not args.weather:
            raise RtvError("rtv sky: give a weather file or --config")
        sky = build_sky(read_weather(args.weather), args.mf, args.ground_reflectance,
                        args.north_rotation, {"kind": args.schedule}, args.sun_spacing,
                        args.chunk_hours, args.dew_point_hours)
    if fmt == "h5":
        sky.write(args.output)
    else:
        sky.write_smx(args.output, args.matrix_format or "float", args.with_sun)
    print(sky_summary(sky))


def _dc(args) -> None:
    from .dc import sensor_dc, write_dc
    from .engine import EngineSettings, make_engine
    from .points import read_pts
    from .radmatrix import write_matrix
    from .scene import Scene

    from .formats import check_extension
    check_extension(args.output, "smx", "rtv dc")
    scene = Scene.read(args.scene)
    pos, nrm = read_pts(args.points)
    st = EngineSettings(bounces=args.bounces, sensor_samples=args.samples, mf=args.mf,
                        seed=args.seed)
    if args.direct_sun:
        from .sky import AnnualSky
        if not args.sky:
            raise RtvError("rtv dc --direct-sun needs --sky sky.h5 (its representative suns)")
        suns = AnnualSky.read(args.sky).suns.directions
        coef = make_engine(args.engine, scene, st).direct_sun(pos, nrm, suns)
        write_matrix(args.output, np.repeat(coef[:, :, None], 3, axis=2), args.format,
                     command="rtv dc --direct-sun")
        print(f"{args.output}: {len(pos)} points x {len(suns)} suns (zero-bounce beam)")
        return
    coef = sensor_dc(scene, pos, nrm, args.engine, st)
    write_dc(args.output, coef, args.format)
    print(f"{args.output}: {coef.shape[0]} points x {coef.shape[1]} patches (ground first), "
          f"engine {args.engine}")


def _cfg(path):
    from .config import load_config
    return load_config(path)


def _grid_chunk(args) -> None:
    from .study import run_grid_chunk
    run_grid_chunk(_cfg(args.config), args.scene, args.sky, args.points, args.grid, args.chunk,
                   args.output)
    print(f"{args.output}: grid {args.grid} chunk {args.chunk}")


def _grid_report(args) -> None:
    from .study import run_grid_report
    summary = run_grid_report(_cfg(args.config), args.sky, args.points, args.grid, args.chunks,
                              args.output, args.h5)
    from .h5store import write_text_atomic
    write_text_atomic(args.summary, json.dumps(summary))
    print(json.dumps(summary))


def _sample_view(args) -> None:
    from .study import run_sample_view_sky, run_sample_view_suns
    cfg = _cfg(args.config)
    if args.sun_chunk is None:
        run_sample_view_sky(cfg, args.scene, args.points, args.view, args.output)
    else:
        n_chunks = args.sun_chunks if args.sun_chunks is not None else cfg["chunks"]["sun_jobs"]
        run_sample_view_suns(cfg, args.scene, args.sky, args.points, args.sky_lightfield, args.view,
                             args.sun_chunk, n_chunks, args.output)
    print(f"{args.output}: view {args.view}")


def _glare_grid(args) -> None:
    from . import glare_grid as gg
    cfg = _cfg(args.config)
    cmd = args.glare_grid_command
    if cmd == "sky":
        gg.run_sample_grid_sky(cfg, args.scene, args.points, args.grid, args.chunk, args.output)
    elif cmd == "suns":
        n_jobs = args.sun_jobs if args.sun_jobs is not None else cfg["chunks"]["sun_jobs"]
        gg.run_sample_grid_suns(cfg, args.scene, args.sky, args.sky_lightfield, args.grid,
                                args.chunk, args.sun_job, n_jobs, args.output)
    elif cmd == "glare":
        gg.run_grid_glare(cfg, args.scene, args.sky, args.points, args.grid, args.chunk,
                          args.lightfields, args.output)
    else:
        summary = gg.run_glare_grid_report(cfg, args.points, args.grid, args.chunks, args.h5,
                                           args.output)
        from .h5store import write_text_atomic
        write_text_atomic(args.summary, json.dumps(summary))
        if args.plot:
            gg.plot_glare_grid(Path(args.output), Path(args.plot),
                               f"{cfg.get('study', '')}: glare autonomy, grid {args.grid}",
                               args.scene)
        print(json.dumps(summary))
        return
    print(f"{args.output}: glare grid {args.grid} {cmd} chunk {args.chunk}")


def _view_glare(args) -> None:
    from .study import run_view_glare
    info = run_view_glare(_cfg(args.config), args.scene, args.sky, args.points, args.view,
                          args.lightfields, args.output, blinds_h5=args.blinds_grid)
    print(json.dumps(info))


def _images(args) -> None:
    from .study import run_images
    names = run_images(_cfg(args.config), args.scene, args.sky, args.points, args.view,
                       args.out_dir)
    print("\n".join(names))


def _report(args) -> None:
    from .report import write_report
    cfg = _cfg(args.config)
    write_report(cfg, Path(args.out_dir), [Path(p) for p in args.grid_summaries],
                 [Path(p) for p in args.grid_h5], [Path(p) for p in args.glare],
                 Path(args.study_json or args.config),
                 [Path(p) for p in args.grid_csv] if args.grid_csv else None,
                 scene_path=args.scene, compliance_csv=args.compliance)
    print(f"report written to {args.out_dir}")


def _summary(args) -> None:
    from .report import run_summary_text
    print(run_summary_text(args.folder))


def _handoff(args) -> None:
    from .exports import run_handoff
    chunks: dict = {}
    for p in args.chunks:   # work/grid/<grid>/chunk_<k>.h5
        chunks.setdefault(Path(p).parent.name, []).append(p)
    print(json.dumps(run_handoff(_cfg(args.config), args.sky, chunks, args.out_dir,
                                 args.scene, args.points, args.glare)))


def _glare(args) -> None:
    from .glare import glare_from_picture
    from .hdr import read_hdr
    r = glare_from_picture(read_hdr(args.image), args.threshold, args.low_light,
                           peaks=not args.no_peaks, search_radius=args.search_radius)
    print("dgp,dgps,ugr,ev,avg_lum,max_lum,source_lum,source_omega,sources")
    print(f"{r.dgp:.6f},{r.dgps:.6f},{r.ugr:.6f},{r.ev:.4f},{r.avg_lum:.4f},{r.max_lum:.4f},"
          f"{r.source_lum:.4f},{r.source_omega:.6f},{r.n_sources}")


def _tradeoff(args) -> None:
    from .tradeoff import steps
    cfg = _cfg(args.config)
    if args.tradeoff_command == "hours":
        rows = steps.run_hours(cfg, args.scene, args.sky, args.points, args.output)
        print(rows.to_string(index=False))
    elif args.tradeoff_command == "method":
        steps.run_method(cfg, args.method, args.scene, args.points, args.hours, args.view,
                         args.output, args.costs, args.adaptive_costs)
    elif args.tradeoff_command == "radiance":
        steps.run_radiance(cfg, args.points, args.hours, args.view, args.output, args.costs)
    elif args.tradeoff_command == "grid":
        steps.run_grid(cfg, args.run, args.scene, args.points, args.output)
    else:
        from .tradeoff.report import write_report
        print(write_report(cfg, args.folder, args.out_dir))


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="rtv", description=__doc__)
    p.add_argument("--version", action="version", version=f"rtv {__version__}")
    sub = p.add_subparsers(dest="command", required=True)

    sc = sub.add_parser("scene", help="compile and inspect scenes").add_subparsers(
        dest="scene_command", required=True)
    c = sc.add_parser("compile", help="Radiance files / meshes -> scene.h5")
    c.add_argument("files", nargs="*", help="Radiance scene files, in order")
    c.add_argument("-o", "--output", required=True)
    c.add_argument("--config", help="take files, meshes and settings from a study config")
    c.add_argument("--tolerance", type=float, default=None,
                   help="tessellation tolerance for curved surfaces [m] (default 0.01)")
    c.add_argument("--allow-commands", action="store_true",
                   help="run inline '!command' lines with the Radiance tools")
    c.set_defaults(func=_scene_compile)
    i = sc.add_parser("info", help="summary of a compiled scene")
    i.add_argument("scene")
    i.set_defaults(func=_scene_info)
    pl = sc.add_parser("plan", help="PNG floor plan with grids and views")
    pl.add_argument("scene")
    pl.add_argument("points")
    pl.add_argument("-o", "--output", required=True)
    pl.add_argument("--cut", type=float, default=1.5, help="section height [m]")
    pl.add_argument("--title", default="")
    pl.set_defaults(func=_scene_plan)

    pt = sub.add_parser("points", help="grids and views of a study -> points.h5")
    pt.add_argument("config")
    pt.add_argument("-o", "--output", required=True)
    pt.add_argument("--pts-dir", help="also write one Radiance .pts file per grid here")
    pt.add_argument("--scene", help="compiled scene: refuse points inside geometry or on a surface")
    pt.set_defaults(func=_points)

    sk = sub.add_parser("sky", help="weather file -> annual Perez sky (HDF5 or Radiance matrix)")
    sk.add_argument("weather", nargs="?", help="EPW or .wea file")
    sk.add_argument("-o", "--output", required=True)
    sk.add_argument("--config", help="take weather file and settings from a study config")
    sk.add_argument("--mf", type=int, default=4, choices=[1, 2, 4, 6], help="Reinhart subdivision")
    sk.add_argument("--ground-reflectance", type=float, default=0.2)
    sk.add_argument("--north-rotation", type=float, default=0.0,
                    help="angle from model +Y to true north, counter-clockwise [deg]")
    sk.add_argument("--sun-spacing", type=float, default=3.0, help="representative sun spacing [deg]")
    sk.add_argument("--schedule", default="lm83", choices=["lm83", "daylight", "all"])
    sk.add_argument("--chunk-hours", type=int, default=8760)
    sk.add_argument("--dew-point-hours", type=int, default=3,
                    help="trailing mean of the dew point over N hours (gendaymtx: 3)")
    sk.add_argument("--format", choices=["h5", "smx"], default=None,
                    help="default: from the extension of -o (.h5 .hdf5: HDF5; .smx .mtx: matrix)")
    sk.add_argument("--matrix-format", choices=["float", "ascii", "double"], default=None,
                    help="number format of a Radiance matrix (default float)")
    sk.add_argument("--with-sun", action="store_true",
                    help="smx: add the sun to the patch that holds it")
    sk.set_defaults(func=_sky)

    dc = sub.add_parser("dc", help="daylight coefficients for a .pts file (Radiance matrix)")
    dc.add_argument("scene", help="compiled scene.h5")
    dc.add_argument("points", help="Radiance .pts file (x y z dx dy dz)")
    dc.add_argument("-o", "--output", required=True)
    dc.add_argument("--engine", choices=["embree", "radiance"], default="embree")
    preset = PRESETS["default"]
    dc.add_argument("--mf", type=int, default=4, choices=[1, 2, 4, 6])
    dc.add_argument("--bounces", type=int, default=preset.bounces,
                    help="diffuse bounces (like -ab; default: the default preset's)")
    dc.add_argument("--samples", type=int, default=preset.sensor_samples,
                    help="hemisphere samples per point")
    dc.add_argument("--seed", type=int, default=preset.seed)
    dc.add_argument("--format", choices=["float", "ascii", "double"], default="float")
    dc.add_argument("--direct-sun", action="store_true",
                    help="zero-bounce beam coefficients for the representative suns of --sky")
    dc.add_argument("--sky", help="sky.h5 whose representative suns --direct-sun uses")
    dc.set_defaults(func=_dc)

    common = argparse.ArgumentParser(add_help=False)
    common.add_argument("--config", required=True, help="validated study config (study.json)")
    common.add_argument("--scene", help="scene.h5")
    common.add_argument("--sky", help="sky.h5")
    common.add_argument("--points", help="points.h5")
    common.add_argument("-o", "--output")

    gc = sub.add_parser("grid-chunk", parents=[common], help="hourly illuminance parts of a grid chunk")
    gc.add_argument("--grid", required=True)
    gc.add_argument("--chunk", type=int, required=True)
    gc.set_defaults(func=_grid_chunk)
    gr = sub.add_parser("grid-report", parents=[common], help="LM-83 metrics of a whole grid")
    gr.add_argument("--grid", required=True)
    gr.add_argument("--h5", required=True)
    gr.add_argument("--summary", required=True)
    gr.add_argument("chunks", nargs="+")
    gr.set_defaults(func=_grid_report)
    sv = sub.add_parser("sample", parents=[common], help="sample a view point's lightfields")
    sv.add_argument("--view", required=True)
    sv.add_argument("--sun-chunk", type=int, help="sample this chunk of the view suns (else the sky)")
    sv.add_argument("--sun-chunks", type=int, default=None,
                    help="number of sun chunks (default: the config's chunks.sun_jobs)")
    sv.add_argument("--sky-lightfield", help="the view's sky lightfield (for --sun-chunk)")
    sv.set_defaults(func=_sample_view)
    gg = sub.add_parser("glare-grid", help="lightfield grids: annual glare at every point").add_subparsers(
        dest="glare_grid_command", required=True)
    for name, text in (("sky", "sky lightfields of a point chunk"),
                       ("suns", "sun lightfields of a point chunk for one sun job"),
                       ("glare", "annual Ev, DGP, DGPs, UGR of a point chunk"),
                       ("report", "the whole grid: HDF5, CSV, summary, plot")):
        q = gg.add_parser(name, parents=[common], help=text)
        q.add_argument("--grid", required=True)
        if name != "report":
            q.add_argument("--chunk", type=int, required=True, help="point chunk")
        if name == "suns":
            q.add_argument("--sun-job", type=int, required=True)
            q.add_argument("--sun-jobs", type=int, default=None,
                           help="number of sun jobs (default: the config's chunks.sun_jobs)")
            q.add_argument("--sky-lightfield", required=True)
        if name == "glare":
            q.add_argument("lightfields", nargs="+", help="the chunk's sky file, then its sun files")
        if name == "report":
            q.add_argument("--h5", required=True)
            q.add_argument("--summary", required=True)
            q.add_argument("--plot")
            q.add_argument("chunks", nargs="+")
        q.set_defaults(func=_glare_grid)
    vg = sub.add_parser("view-glare", parents=[common], help="annual glare table of a view")
    vg.add_argument("--view", required=True)
    vg.add_argument("lightfields", nargs="+")
    vg.add_argument("--blinds-grid", help="grids/<grid>.h5 whose blinds rule labels the hours")
    vg.set_defaults(func=_view_glare)
    im = sub.add_parser("images", parents=[common], help="fisheye HDR + false-colour PNG for configured hours (traced per pixel)")
    im.add_argument("--view", required=True)
    im.add_argument("--out-dir", required=True)
    im.set_defaults(func=_images)
    rp = sub.add_parser("report", help="summary tables, study.h5, plots")
    rp.add_argument("--config", required=True)
    rp.add_argument("--out-dir", required=True)
    rp.add_argument("--grid-summaries", nargs="*", default=[])
    rp.add_argument("--grid-h5", nargs="*", default=[])
    rp.add_argument("--glare", nargs="*", default=[])
    rp.add_argument("--grid-csv", nargs="*", default=[],
                    help="grid tables for the plots (default: OUT_DIR/grids/<grid>.csv)")
    rp.add_argument("--study-json", help="the whole validated config for study.h5 (default: --config)")
    rp.add_argument("--scene", help="scene.h5: outline walls and windows on the grid maps")
    rp.add_argument("--compliance", help="compliance.csv: blinds-open sDA in the grid map titles")
    rp.set_defaults(func=_report)
    sm = sub.add_parser("summary", help="what a finished study found, and where its files are")
    sm.add_argument("folder", help="results/<study>")
    sm.set_defaults(func=_summary)
    ho = sub.add_parser("handoff", help="compliance.csv, blinds schedules, honeybee export")
    ho.add_argument("--config", required=True)
    ho.add_argument("--sky", required=True)
    ho.add_argument("--out-dir", required=True)
    ho.add_argument("--scene", help="scene.h5 (with --points and --glare: the glare rule)")
    ho.add_argument("--points", help="points.h5")
    ho.add_argument("--glare", nargs="*", default=[], help="glare/<view>.csv files")
    ho.add_argument("chunks", nargs="*", help="grid chunk files work/grid/<grid>/chunk_<k>.h5")
    ho.set_defaults(func=_handoff)
    gl = sub.add_parser("glare", help="glare metrics of an angular fisheye HDR (like evalglare)")
    gl.add_argument("image")
    gl.add_argument("--threshold", type=float, default=SOURCE_THRESHOLD,
                    help="source threshold [cd/m2], or a factor on the mean luminance if <= 100")
    gl.add_argument("--low-light", action="store_true", help="low-light correction below 1000 lx")
    gl.add_argument("--no-peaks", action="store_true",
                    help="no peak extraction (evalglare -x): pixels >= 50000 cd/m2 stay in their source")
    gl.add_argument("--search-radius", type=float, default=0.2,
                    help="evalglare's -r [rad]: source pixels within half of it are one source")
    gl.set_defaults(func=_glare)

    to = sub.add_parser("tradeoff", help="the speed/accuracy study (snakemake tradeoff)").add_subparsers(
        dest="tradeoff_command", required=True)
    th = to.add_parser("hours", parents=[common], help="choose the test hours")
    th.set_defaults(func=_tradeoff)
    tm = to.add_parser("method", parents=[common], help="one setting or reference at one view point")
    tm.add_argument("--method", required=True)
    tm.add_argument("--view", required=True)
    tm.add_argument("--hours", required=True)
    tm.add_argument("--costs", required=True, help="JSON of rays, samples, times, bytes")
    tm.add_argument("--adaptive-costs", help="the default setting's cost JSON (for LOW)")
    tm.set_defaults(func=_tradeoff)
    tr = to.add_parser("radiance", parents=[common], help="rpict + evalglare + rtrace reference")
    tr.add_argument("--view", required=True)
    tr.add_argument("--hours", required=True)
    tr.add_argument("--costs", required=True)
    tr.set_defaults(func=_tradeoff)
    tg = to.add_parser("grid", parents=[common], help="blinds-open grid illuminance of one run")
    tg.add_argument("--run", required=True)
    tg.set_defaults(func=_tradeoff)
    tp = to.add_parser("report", help="error tables and Pareto plot")
    tp.add_argument("--config", required=True)
    tp.add_argument("--folder", required=True, help="results/<study>/tradeoff")
    tp.add_argument("--out-dir", required=True)
    tp.set_defaults(func=_tradeoff)

    cf = sub.add_parser("config", help="validate a study config").add_subparsers(
        dest="config_command", required=True)
    ck = cf.add_parser("check")
    ck.add_argument("config")
    ck.add_argument("--resolved", help="write the config with defaults filled in (JSON)")
    ck.set_defaults(func=_config_check)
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
