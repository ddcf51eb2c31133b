"""CPU per point of one grid chunk, by part, on a slice of the 20,000-point grids (issue 17).

Usage: python benchmarks/bench_grid_chunk.py [--scene office|box] [--points 300] [--start S]
       [--accuracy REF.npz] [--reference-samples 4096] [--out FILE.json] [--save CHUNK.npz]

The scenes and grids of ``bench_large_grid.py`` (the office's floor at 0.064 m; the genbox-style
122 x 61 m box room with a south and a north ribbon window at 0.6096 m), ``--points`` points
from ``--start`` (default: the middle of the grid), the default preset and the default study's
sky (6 deg representative suns, 3650 analysis hours).  Runs ``grid_components`` as a grid job
does (blinds open and closed) and times its parts in CPU seconds (``time.process_time``):
sky coefficients, the reflected sun (``sensor_suns``) and the beam, open and closed.

``--accuracy REF.npz``: also the hourly error of the chunk's illuminance (blinds open, and
closed) against a dense reference of the same engine: sky coefficients and beam as in the
chunk, the reflected sun from ``sensor_suns`` with ``--reference-samples`` paths and no shadow
cells; the reference is computed once and kept in REF.npz (plain arrays) for later runs.
Prints the relative mean absolute deviation of the hourly illuminance over the sunny analysis
hours (sum |E - E_ref| / sum E_ref), of the reflected sun alone, the bias of the reflected
sun, and sDA300/50% and ASE1000,250 of the slice from both.  ``--save``: the chunk's arrays,
to compare two checkouts (run each checkout's copy of this script with its own PYTHONPATH).
"""

from __future__ import annotations

import argparse
import json
import tempfile
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent

from bench_large_grid import study_config
from default_study import DefaultStudy

from rtvcore.metrics.grid import grid_suns
from rtvcore.scene.points import make_grids
from rtvcore.settings.presets import accuracy_settings
from rtvcore.scene.model import compile_scene
from rtvcore.steps.inputs import study_engine
from rtvcore.settings.study import study_settings


class Clock:
    """CPU seconds per named part."""

    def __init__(self):
        self.parts = {}

    def wrap(self, obj, name: str, label: str):
        fn = getattr(obj, name)

        def timed(*a, **k):
            t = time.process_time()
            r = fn(*a, **k)
            self.parts[label] = self.parts.get(label, 0.0) + time.process_time() - t
            return r
        setattr(obj, name, timed)


def setup(scene_name: str, n: int, start: int | None):
    study = DefaultStudy()
    tmp = Path(tempfile.mkdtemp())
    cfg = study_config(scene_name, tmp, None)
    cfg = {**study.cfg, **{k: cfg[k] for k in ("scene", "grids", "window_groups")}}
    for w in cfg["window_groups"]:
        w.setdefault("shade_transmittance", 0.05)
    scene = compile_scene(cfg["scene"]["files"])
    g = make_grids(study_settings(cfg).grids)[0]
    a = len(g.positions) // 2 if start is None else start
    return cfg, scene, study.sky, g.positions[a:a + n], g.normals[a:a + n], a, len(g.positions)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--scene", choices=("office", "box"), default="office")
    ap.add_argument("--points", type=int, default=300)
    ap.add_argument("--start", type=int)
    ap.add_argument("--accuracy", help="dense reference file (.npz), made if missing")
    ap.add_argument("--reference-samples", type=int, default=4096)
    ap.add_argument("--out", help="write the numbers to this JSON file")
    ap.add_argument("--save", help="write the chunk's arrays (open, closed, beam) to this .npz")
    args = ap.parse_args()
    cfg, scene, sky, pos, nrm, a, total = setup(args.scene, args.points, args.start)
    acc = accuracy_settings(cfg)
    eng = study_engine(study_settings(cfg), scene, acc, sky)
    closed = eng.with_closed_shades([w["shade_transmittance"] for w in cfg["window_groups"]])
    from rtvcore.metrics.grid import grid_components
    clock = Clock()
    for e, tag in ((eng, "open"), (closed, "closed")):   # the engine's implementations
        clock.wrap(e, "_sensor_sky_coefficients", f"sky_{tag}")
        clock.wrap(e, "_sensor_suns", f"sun_{tag}")
    clock.wrap(eng, "_direct_sun", "beam")
    t0, c0 = time.perf_counter(), time.process_time()
    comp = grid_components(eng, closed, pos, nrm, sky, sun_samples=acc.grid_sun_samples,
                           sun_spacing=float(cfg["sky"]["sun_spacing"]))
    cpu, wall = time.process_time() - c0, time.perf_counter() - t0
    n = len(pos)
    res = {"scene": args.scene, "points": n, "start": a, "grid_points": total,
           "chunk_cpu_ms_per_point": 1e3 * cpu / n, "chunk_wall_s": wall,
           **{f"{k}_ms_per_point": 1e3 * v / n for k, v in clock.parts.items()}}
    print(json.dumps(res, indent=1))
    if args.save:
        np.savez_compressed(args.save, open=comp.open, closed=comp.closed, beam=comp.beam)
    if args.accuracy:
        res.update(accuracy(args, cfg, scene, sky, pos, nrm, comp))
    if args.out:
        Path(args.out).write_text(json.dumps(res, indent=1))


def accuracy(args, cfg, scene, sky, pos, nrm, comp) -> dict:
    """Hourly errors of the chunk against the dense reference (see the module docstring)."""
    from rtvcore.metrics.grid import grid_metrics, GridComponents
    ref_path = Path(args.accuracy)
    hours = sky.analysis_hours
    suns = grid_suns(sky)
    rep = suns.hour_sun[hours]
    used = np.unique(rep[rep >= 0])
    if not ref_path.exists():
        acc = accuracy_settings(cfg)
        eng = study_engine(study_settings(cfg), scene, acc, sky)
        closed = eng.with_closed_shades([w["shade_transmittance"] for w in cfg["window_groups"]])
        arrays = {"pos": pos}
        for e, tag in ((eng, "open"), (closed, "closed")):
            s = e.sensor_suns_by_group(pos, nrm, suns.directions[used],
                                       samples=args.reference_samples,
                                       seed=e.settings.seed + 7777, cell=0.0)
            arrays[tag] = s
        np.savez_compressed(ref_path, **arrays)
    ref = np.load(ref_path, allow_pickle=False)
    if not np.allclose(ref["pos"], pos):
        raise SystemExit(f"{ref_path}: made for other points")
    # the chunk's reflected sun is its sky + sun minus the reference's sky part: recompute the
    # chunk's own sky part with the same engine seed (deterministic) to split them
    acc = accuracy_settings(cfg)
    eng = study_engine(study_settings(cfg), scene, acc, sky)
    closed = eng.with_closed_shades([w["shade_transmittance"] for w in cfg["window_groups"]])
    out = {}
    cols = np.flatnonzero(rep >= 0)
    iv = sky.direct_normal[hours][cols].astype(np.float64)
    beam = comp.beam.astype(np.float64)
    comps = {}
    for e, tag in ((eng, "open"), (closed, "closed")):
        c = e.sensor_sky_coefficients_by_group(pos, nrm).astype(np.float64)
        sky_e = sky.sky_product(c, hours)                          # (n, g+1, a)
        total = getattr(comp, tag).astype(np.float64)
        sun_ours = total - sky_e
        sun_ref = np.zeros_like(sky_e)
        sun_ref[..., cols] = ref[tag][..., np.searchsorted(used, rep[cols])].astype(np.float64) * iv
        ours_h = (total.sum(1) + (beam if tag == "open" else 0))[:, cols]
        ref_h = ((sky_e + sun_ref).sum(1) + (beam if tag == "open" else 0))[:, cols]
        so, sr = sun_ours.sum(1)[:, cols], sun_ref.sum(1)[:, cols]
        out[f"acc_{tag}_hourly_rel_mad"] = float(np.abs(ours_h - ref_h).sum() / ref_h.sum())
        out[f"acc_{tag}_reflected_rel_mad"] = float(np.abs(so - sr).sum() / sr.sum())
        out[f"acc_{tag}_reflected_bias"] = float(so.sum() / sr.sum() - 1)
        out[f"acc_{tag}_reflected_share"] = float(sr.sum() / ref_h.sum())
        comps[tag] = (sky_e + sun_ref).astype(np.float32)
    m = grid_metrics(comp)
    mr = grid_metrics(GridComponents(comps["open"], comps["closed"], comp.beam, comp.beam_group))
    out.update({"sda": 100 * m.sda, "ase": 100 * m.ase, "ref_sda": 100 * mr.sda,
                "ref_ase": 100 * mr.ase})
    print(json.dumps(out, indent=1))
    return out


if __name__ == "__main__":
    main()
