"""One annual lightfield point: this checkout against a reference revision, side by side.

Usage: python benchmarks/bench_lightfield_point.py [--views 2 0] [--runs 3] [--reference REV]
       [--noise] [--sources evalglare|samples]

For each workstation view point of the default study (default preset), the
whole annual lightfield point is computed by both implementations in
separate processes, alternating: sky lightfield, sun lightfields of every
view sun that reaches the point (split into sun jobs as a lightfield grid's point chunk is:
``chunks.lightfield_sun_jobs``; a tree without that key, its ``chunks.sun_jobs``; the
``BENCH_SUN_JOBS`` environment variable overrides both), annual integration of 3650 hours x 4
horizontal view directions (+Y, +X, -Y, -X) of Ev, DGP, DGPs and UGR with
each hour's own sun disc.  Printed per point: median wall and CPU time of
each phase over ``--runs``, the ratio, bytes stored, and the agreement of
the hourly results (Ev mean ratio and relative MAD, DGP and UGR MAD);
``--noise`` adds the reference against itself with other seeds, the scale
the agreement is to be read on.  Negative ``--views`` are points of a plain side-lit box room
(:mod:`rtvcore.validation.box_room`, the default study's weather), the second scene.  The reference code is ``git archive``d
into a temporary folder (default: the last commit before the whole-floor
lightfield work).
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from git_tree import extract, rtv_module  # this checkout's, before a tree's benchmarks join sys.path

REPO = Path(__file__).resolve().parent.parent
REFERENCE = "789608f"
DIRECTIONS = [[0, 1, 0], [1, 0, 0], [0, -1, 0], [-1, 0, 0]]


def sun_jobs(cfg: dict) -> int:
    """Sun jobs per point as the workflow runs a lightfield grid's (``BENCH_SUN_JOBS`` if set;
    a tree without the key: its views' count, the split its lightfield grids used)."""
    if "BENCH_SUN_JOBS" in os.environ:
        return int(os.environ["BENCH_SUN_JOBS"])
    chunks = cfg["chunks"]
    setting = chunks.get("lightfield_sun_jobs", chunks["sun_jobs"])
    return 1 if setting == "auto" else int(setting)   # auto: one job per point once points fill the workers


def worker(view: int, seed: int, out: str, sources: str) -> None:
    """Compute one annual point with the ``rtvcore`` on sys.path; print timings as JSON."""
    sys.path.insert(0, str(Path.cwd() / "benchmarks"))
    from default_study import DefaultStudy

    sampling = rtv_module("rtvcore.sampling.samplers")
    annual_view_glare = rtv_module("rtvcore.metrics.annual_glare").annual_view_glare
    from rtvcore.engine import make_engine
    presets = rtv_module("rtvcore.settings.presets")
    lightfield = rtv_module("rtvcore.sampling.lightfield")
    make_point_lightfield, write_lightfields = lightfield.make_point_lightfield, lightfield.write_lightfields
    settings = rtv_module("rtvcore.settings.jobs")
    engine_settings, lightfield_settings = settings.engine_settings, settings.lightfield_settings
    view_suns = getattr(rtv_module("rtvcore.sky.annual"), "view_suns", None)
    if view_suns is None:                   # trees before rtvcore/steps/
        from rtvcore.study import view_suns

    st = DefaultStudy()
    cfg = st.cfg
    if hasattr(presets, "accuracy_settings"):       # this checkout (typed settings)
        spacing = presets.accuracy_settings(cfg).view_sun_spacing
    else:                                           # the reference revision (a dict)
        spacing = presets.resolve_accuracy(cfg)["view_sun_spacing"]
    if view < 0:   # the side-lit box room: the default study's sky and weather, another scene
        compile_scene = rtv_module("rtvcore.scene.model").compile_scene
        room = Path(os.environ["BENCH_ROOM"])
        points = json.loads(os.environ["BENCH_POINTS"])
        scene, p = compile_scene([str(room)]), np.array(points[-view - 1])
    else:
        scene, p = st.scene, st.views.positions[view]
    eng = make_engine("embree", scene, engine_settings(cfg))
    ls = lightfield_settings(cfg)
    sky_s = dataclasses.replace(ls.sky, seed=ls.sky.seed + seed - 1)
    sun_s = dataclasses.replace(ls.sun, seed=ls.sun.seed + seed - 1)
    if dataclasses.is_dataclass(ls) and getattr(type(ls), "__dataclass_params__").frozen:
        ls = dataclasses.replace(ls, sky=sky_s, sun=sun_s)
    else:
        ls.sky, ls.sun = sky_s, sun_s
    sky = st.sky
    times = {}
    c0, t0 = time.process_time(), time.perf_counter()
    s = sampling.sample_sky(eng, p, ls)
    times["sky"] = time.perf_counter() - t0
    lf = make_point_lightfield("v", p, s)
    suns = view_suns(sky, spacing)
    t = time.perf_counter()
    reach = [j for j in range(suns.n) if sampling.sun_reaches(s, suns.directions[j], sky.mf)]
    if hasattr(sampling, "sample_suns"):     # as the workflow's sun jobs split them
        for idx in np.array_split(np.asarray(reach), sun_jobs(cfg)):
            for j, sf in zip(idx, sampling.sample_suns(eng, p, suns.directions[idx], s, ls)):
                lf.suns[int(j)] = sf
    else:
        for j in reach:
            lf.suns[j] = sampling.sample_sun(eng, p, suns.directions[j], s, ls)
    times["suns"] = time.perf_counter() - t
    sky.suns = suns
    t = time.perf_counter()
    disc = eng.disc_view(p, sky.sun_direction[sky.analysis_hours])
    import inspect
    extra = {"sources": sources} if "sources" in inspect.signature(annual_view_glare).parameters else {}
    res = annual_view_glare(lf, sky, np.array(DIRECTIONS, dtype=float), np.array([0, 0, 1.0]),
                            disc=disc, **extra)
    times["integrate"] = time.perf_counter() - t
    times["total"] = time.perf_counter() - t0
    times["cpu"] = time.process_time() - c0
    with tempfile.TemporaryDirectory() as d:
        write_lightfields(Path(d) / "lf.h5", [lf], {})
        times["bytes"] = (Path(d) / "lf.h5").stat().st_size
    times["suns_sampled"] = len(reach)
    times["sun_jobs"] = sun_jobs(cfg)
    np.savez(out, **{k: res[k] for k in ("ev", "dgp", "dgps", "ugr")})
    print(json.dumps(times))


def run(root: Path, view: int, seed: int, out: Path, sources: str = "evalglare") -> dict:
    env = dict(os.environ, PYTHONPATH=str(root), OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1")
    cmd = [sys.executable, str(REPO / "benchmarks" / "bench_lightfield_point.py"), "--worker",
           str(view), str(seed), str(out), sources]
    r = subprocess.run(cmd, cwd=root, env=env, capture_output=True, text=True, check=True)
    return json.loads(r.stdout.strip().splitlines()[-1])


def agreement(a: dict, b: dict) -> str:
    out = []
    for k in ("ev", "dgp", "ugr"):
        u, v = a[k], b[k]
        ok = np.isfinite(u) & np.isfinite(v)
        if k == "ev":
            out.append(f"Ev {np.mean(u[ok]) / np.mean(v[ok]):.4f} / {np.mean(np.abs(u[ok] - v[ok])) / np.mean(v[ok]):.2%}")
        else:
            out.append(f"{np.mean(np.abs(u[ok] - v[ok])):.4f}")
    return " | ".join(out)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--views", type=int, nargs="+", default=[2, 0])
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--reference", default=REFERENCE)
    ap.add_argument("--noise", action="store_true")
    ap.add_argument("--sources", default="evalglare", choices=["evalglare", "samples"],
                    help="this checkout's glare-source definition (the reference's: samples)")
    ap.add_argument("--worker", nargs=4)
    args = ap.parse_args()
    if args.worker:
        worker(int(args.worker[0]), int(args.worker[1]), args.worker[2], args.worker[3])
        return
    with tempfile.TemporaryDirectory() as tmp:
        ref = extract(args.reference, Path(tmp) / "reference")
        from rtvcore.validation.box_room import BOX_POINTS, BOX_ROOM
        room = Path(tmp) / "box_room.rad"
        room.write_text(BOX_ROOM)
        # the workers get the room as files: a reference tree may predate rtvcore.validation
        os.environ["BENCH_ROOM"], os.environ["BENCH_POINTS"] = str(room), json.dumps(BOX_POINTS)
        (ref / "benchmarks" / "bench_lightfield_point.py").write_bytes(
            (REPO / "benchmarks" / "bench_lightfield_point.py").read_bytes())
        rows = []
        for view in args.views:
            t_ref, t_our = [], []
            for k in range(args.runs):
                t_ref.append(run(ref, view, 1, Path(tmp) / f"ref_{view}.npz"))
                t_our.append(run(REPO, view, 1, Path(tmp) / f"our_{view}.npz", args.sources))
            ra = dict(np.load(Path(tmp) / f"ref_{view}.npz"))
            oa = dict(np.load(Path(tmp) / f"our_{view}.npz"))
            noise = ""
            if args.noise:
                run(ref, view, 2, Path(tmp) / f"ref2_{view}.npz")
                noise = agreement(dict(np.load(Path(tmp) / f"ref2_{view}.npz")), ra)
            med = {name: {key: statistics.median(r[key] for r in ts) for key in ts[0]}
                   for name, ts in (("ref", t_ref), ("our", t_our))}
            rows.append((view, med, agreement(oa, ra), noise))
    print(f"annual lightfield point, default study, default preset, {len(DIRECTIONS)} directions x "
          f"3650 h; medians of {args.runs} runs; reference {args.reference}; our sources {args.sources}")
    print(f"{'view':>4} {'impl':>5} {'sky s':>6} {'suns s':>7} {'integr s':>8} {'total s':>8} "
          f"{'cpu s':>6} {'suns':>5} {'jobs':>4} {'MB':>6}")
    for view, med, agree, noise in rows:
        for name in ("ref", "our"):
            m = med[name]
            print(f"{view:>4} {name:>5} {m['sky']:6.2f} {m['suns']:7.2f} {m['integrate']:8.2f} "
                  f"{m['total']:8.2f} {m['cpu']:6.2f} {int(m['suns_sampled']):5d} {int(m.get('sun_jobs', 0)):4d} "
                  f"{m['bytes'] / 1e6:6.2f}")
        r, o = med["ref"], med["our"]
        print(f"{view:>4} ratio  total {o['total'] / r['total']:.3f} (x{r['total'] / o['total']:.1f} "
              f"faster), cpu x{r['cpu'] / o['cpu']:.1f}, bytes x{r['bytes'] / o['bytes']:.1f} smaller")
        print(f"{'':>4} ours vs reference (Ev mean ratio / rel MAD | DGP MAD | UGR MAD): {agree}")
        if noise:
            print(f"{'':>4} reference seed 2 vs seed 1 (same columns):              {noise}")


if __name__ == "__main__":
    main()
