"""Byte comparison of the integration paths' outputs between this tree and a git reference.

Usage: python benchmarks/check_identical_outputs.py [--reference main]

On the default office (view point 0) and the plain box room (:data:`BOX_ROOM`, first point),
quick preset: a sky lightfield and the 3 view suns with the most hours, then
``annual_view_glare`` (343 analysis hours, every 3rd with sun on those suns or without sun,
each hour's own disc), the grid's sky and reflected sun (``grid._sky_and_sun``, 522 hours) and
the trade-off methods ILL, LOW and the adaptive one at 8 test hours.  The reference is
``git archive``d into a temporary folder; each tree runs in its own process (one at a time)
and every output array is compared byte for byte.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
from git_tree import extract, rtv_module  # this checkout's, before a tree's benchmarks join sys.path

REPO = Path(__file__).resolve().parent.parent


def run(out: str, tree: Path) -> None:
    """Compute every output with the rtvcore of ``tree`` and save it to ``out`` (npz)."""
    sys.path.insert(0, str(tree / "benchmarks"))      # its default_study puts its root first
    from default_study import DefaultStudy   # first: it puts the tree's root first on sys.path
    try:
        from rtvcore.validation.box_room import BOX_POINTS, BOX_ROOM
    except ImportError:   # a tree before that module: its benchmark held the room
        from bench_lightfield_point import BOX_POINTS, BOX_ROOM

    import rtvcore
    grid_mod = rtv_module("rtvcore.metrics.grid")
    annual_view_glare = rtv_module("rtvcore.metrics.annual_glare").annual_view_glare
    from rtvcore.engine import make_engine
    make_point_lightfield = rtv_module("rtvcore.sampling.lightfield").make_point_lightfield
    settings = rtv_module("rtvcore.settings.jobs")
    engine_settings, lightfield_settings = settings.engine_settings, settings.lightfield_settings
    samplers = rtv_module("rtvcore.sampling.samplers")
    sample_sky, sample_suns = samplers.sample_sky, samplers.sample_suns
    compile_scene = rtv_module("rtvcore.scene.model").compile_scene
    AnnualSky = rtv_module("rtvcore.sky.annual").AnnualSky
    view_suns = getattr(rtv_module("rtvcore.sky.annual"), "view_suns", None)
    if view_suns is None:                   # trees before rtvcore/steps/
        from rtvcore.study import view_suns
    from rtvcore.tradeoff import methods

    assert Path(rtvcore.__file__).resolve().is_relative_to(tree.resolve()), rtvcore.__file__
    print(f"rtvcore from {Path(rtvcore.__file__).parent}", flush=True)
    study = DefaultStudy()
    cfg = dict(study.cfg, accuracy={"preset": "quick", "seed": 3})
    sky = study.sky
    res = {}
    tmp = tempfile.mkdtemp()
    box = os.path.join(tmp, "box.rad")
    Path(box).write_text(BOX_ROOM)
    scenes = {"office": (study.scene, study.views.positions[0]),
              "box": (compile_scene([box]), np.array(BOX_POINTS[0]))}
    ls = lightfield_settings(cfg)
    dirs = np.array([[1, 0, 0], [0, -1, 0], [-1, 0, 0], [0, 1, 0.0]])
    names = ["a", "b", "c", "d"]
    up = np.array([0, 0, 1.0])
    suns = view_suns(sky, 6.0)
    vsky = AnnualSky(**{**sky.__dict__, "suns": suns})
    ah = sky.analysis_hours
    rep = suns.hour_sun[ah]
    cand = [int(j) for j in np.argsort(-suns.hours_per_sun)[:3]]
    hours = ah[(rep < 0) | np.isin(rep, cand)][::3]
    test_hours = hours[np.isin(suns.hour_sun[hours], cand)][:6]
    test_hours = np.concatenate([test_hours, hours[suns.hour_sun[hours] < 0][:2]])
    for name, (scene, p) in scenes.items():
        eng = make_engine("embree", scene, engine_settings(cfg))
        p = np.asarray(p, dtype=np.float64)
        lf = make_point_lightfield("v", p, sample_sky(eng, p, ls))
        for j, sf in zip(cand, sample_suns(eng, p, suns.directions[cand], lf.sky, ls)):
            lf.suns[j] = sf
        r = annual_view_glare(lf, vsky, dirs, up, hours=hours,
                              disc=eng.disc_view(p, sky.sun_direction[hours]))
        res.update({f"{name}_annual_{k}": v for k, v in r.items()})
        res[f"{name}_grid"] = grid_mod._sky_and_sun(eng, np.repeat(p[None], 4, 0), dirs, sky,
                                                    ah[::7], False, sun_samples=16)
        rows, _ = methods.ill_view(eng, "v", p, up, dirs, names, sky, test_hours)
        res[f"{name}_ill"] = rows[["ev", "dgp"]].to_numpy()
        rows, _ = methods.low_view(eng, "v", p, up, dirs, names, sky, test_hours[:3], ls, 2000)
        res[f"{name}_low"] = rows[["ev", "dgp", "ugr"]].to_numpy()
        rows, _ = methods.adaptive_view(eng, "v", p, up, dirs, names, sky, test_hours, ls, 6.0,
                                        time_annual=False)
        res[f"{name}_adaptive"] = rows[["ev", "dgp", "ugr"]].to_numpy()
    np.savez(out, **res)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--reference", default="main", help="git revision to compare with")
    ap.add_argument("--run", help=argparse.SUPPRESS)
    ap.add_argument("--tree", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.run:
        run(args.run, Path(args.tree))
        return
    with tempfile.TemporaryDirectory() as d:
        ref = extract(args.reference, Path(d) / "ref")
        outs = {}
        for label, tree in (("reference", ref), ("this tree", REPO)):
            outs[label] = Path(d) / f"{label.replace(' ', '_')}.npz"
            env = dict(os.environ, PYTHONPATH=str(tree))
            subprocess.run([sys.executable, __file__, "--run", str(outs[label]), "--tree", str(tree)],
                           check=True, env=env, cwd=tree)
        a, b = np.load(outs["reference"]), np.load(outs["this tree"])
        keys = sorted(set(a.files) | set(b.files))
        bad = [k for k in keys if k not in a.files or k not in b.files or a[k].dtype != b[k].dtype
               or a[k].shape != b[k].shape or a[k].tobytes() != b[k].tobytes()]
        for k in keys:
            print(f"{k:28s} {'identical' if k not in bad else 'DIFFERENT'}")
        print(f"{len(keys) - len(bad)} of {len(keys)} arrays byte-identical to {args.reference}")
        sys.exit(1 if bad else 0)


if __name__ == "__main__":
    main()
