"""A floor mirror in the side-lit box room: ours against Radiance's virtual sources.

The box room of :mod:`bench_lightfield_point` (genbox-like, walls facing out, one south
window of clear glass) with a 1 x 1 m ``mirror`` on the floor in the beam of a sun 30 deg
high in the south; per unit direct-normal illuminance of that sun:

- grid sensors: a ceiling sensor in the patch the mirror throws (facing down), work-plane
  sensors under it and in front of the mirror (facing up), ``sensor_sun`` against
  ``rtrace -I -ab 5`` (Radiance's mirror with its default ``-dr 2``);
- view Ev from the layered sun lightfield of each preset (view layer, scattered layer,
  ``disc_view`` and ``mirror_discs``) at two view points: one facing the ceiling patch,
  one in the reflected beam looking into the mirror (the sun's image in view), against
  ``rtrace -I -ab 5`` at the point with the view direction as normal.

The second scene (``--scene office``): the default office with a floor mirror in the
beam of a low west sun (:data:`OFFICE_MIRROR`).

Run: ``OPENBLAS_NUM_THREADS=1 .venv/bin/python benchmarks/bench_mirror.py [--scene box|office]
[--presets default high] [--ad 65536] [--ab 5 | --ab 0 (the preset's bounces + 1)]
[--no-mirror]``; ``--cost``: CPU time against the same surface in polished metal.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO / "benchmarks"))

from bench_lightfield_point import BOX_ROOM  # noqa: E402

#: the mirror (facing up, 1 mm above the floor) in the beam of SUN through the window
MIRROR = ("void mirror mir\n0\n0\n3 .9 .9 .9\n"
          "mir polygon floor_mirror\n0\n0\n12 2 2 .001 3 2 .001 3 3 .001 2 3 .001\n")
SUN = np.array([0.0, -np.cos(np.radians(30)), np.sin(np.radians(30))])
#: sensors (position, normal): in the ceiling patch, under it, in front of the mirror
SENSORS = (np.array([[2.5, 7.7, 2.95], [2.5, 7.7, 0.76], [2.5, 5.0, 0.76]]),
           np.array([[0, 0, -1.0], [0, 0, 1.0], [0, 0, 1.0]]))
#: view points (position, direction): facing the ceiling patch; in the reflected beam,
#: looking south into the mirror
VIEWS = (np.array([[2.5, 6.0, 1.2], [2.5, 4.6, 1.2]]), np.array([[0, 1.0, 0], [0, -1.0, 0]]))


#: the default office (config/scene/office.rad) with a 1 x 1 m floor mirror in the beam of a
#: west sun 25 deg high through the unshaded west window; sensors in the ceiling patch (x 9.4-10.4)
#: and on the work plane under it; views: the east desk facing west (the patch in view), the
#: middle workstation looking down into the mirror (the sun's image)
OFFICE_MIRROR = ("void mirror mir\n0\n0\n3 .9 .9 .9\n"
                 "mir polygon floor_mirror\n0\n0\n12 3 3.5 .001 4 3.5 .001 4 4.5 .001 3 4.5 .001\n")
OFFICE_SUN = np.array([-np.cos(np.radians(25)), 0.0, np.sin(np.radians(25))])
OFFICE_SENSORS = (np.array([[9.9, 4.0, 2.95], [9.9, 4.0, 0.76]]), np.array([[0, 0, -1.0], [0, 0, 1.0]]))
OFFICE_VIEWS = (np.array([[11.0, 3.5, 1.2], [6.0, 4.0, 1.2]]),
                np.array([[-1.0, 0, 0], [-np.cos(np.radians(25)), 0, -np.sin(np.radians(25))]]))


def box_scene(folder: Path, mirror: bool = True):
    from rtvcore.scene.model import compile_scene
    path = folder / "room.rad"
    path.write_text(BOX_ROOM + (MIRROR if mirror else ""))
    return compile_scene([str(path)]), path


def office_scene(folder: Path, mirror: bool = True):
    from rtvcore.scene.model import compile_scene
    path = folder / "office.rad"
    path.write_text((REPO / "config" / "scene" / "office.rad").read_text()
                    + (OFFICE_MIRROR if mirror else ""))
    return compile_scene([str(path)]), path


def view_ev(eng, point, direction, sun, preset: str, mf: int = 4) -> tuple[float, dict]:
    """View Ev per unit DNI from the layered sun lightfield of a preset (no sky)."""
    from rtvcore.sampling import samplers as sampling
    from rtvcore.sampling.lightfield import make_point_lightfield
    from rtvcore.settings import lightfield_settings
    ls = lightfield_settings({"accuracy": {"preset": preset}, "sky": {"mf": mf}})
    sky = sampling.sample_sky(eng, point, ls)
    lf = make_point_lightfield("v", point, sky)
    lf.suns[0] = sampling.sample_suns(eng, point, sun[None], sky, ls)[0]
    d, om, _, val = lf.sun_layer(0, direct=False)
    cos = d @ direction
    parts = {"layers": float(np.sum(np.where(cos > 0, om * cos * val, 0.0)))}
    t, vis = eng.disc_view(point, sun[None])
    parts["disc"] = float(t[0] * vis[0] * max(sun @ direction, 0.0))
    if hasattr(eng, "mirror_discs"):    # (a code before the virtual suns: in the layers)
        idir, it, ivis = eng.mirror_discs(point, sun[None])
        parts["images"] = float(np.sum(it[0] * ivis[0] * np.maximum(idir[0] @ direction, 0.0)))
    return sum(parts.values()), parts


def cost(repeats: int = 3) -> None:
    """CPU time of the virtual suns: the box room's mirror against the same surface as a
    polished metal (perfectly specular, no virtual sun), default preset."""
    from rtvcore.sampling import samplers as sampling
    from rtvcore.engine import make_engine
    from rtvcore.settings import engine_settings, lightfield_settings
    from rtvcore.scene.model import compile_scene
    az, al = np.meshgrid(np.radians(np.linspace(-60, 60, 5)), np.radians([15, 30, 45, 60]))
    suns = np.stack([np.sin(az) * np.cos(al), -np.cos(az) * np.cos(al), np.sin(al)], -1).reshape(-1, 3)
    grid = np.array([[x, y, 0.76] for x in np.linspace(0.5, 4.5, 6) for y in np.linspace(0.5, 9.5, 10)])
    cfg = {"accuracy": {"preset": "default"}, "sky": {"mf": 4}}
    for name, mat in (("mirror", "mirror mir\n0\n0\n3 .9 .9 .9"),
                      ("polished metal", "metal mir\n0\n0\n5 .9 .9 .9 1 0")):
        with tempfile.TemporaryDirectory() as tmp:
            path = Path(tmp) / "room.rad"
            path.write_text(BOX_ROOM + MIRROR.replace("mirror mir\n0\n0\n3 .9 .9 .9", mat))
            eng = make_engine("embree", compile_scene([str(path)]), engine_settings(cfg))
            ls = lightfield_settings(cfg)
            sky = sampling.sample_sky(eng, VIEWS[0][0], ls)
            t_suns, t_grid = [], []
            for _ in range(repeats):
                t = time.process_time()
                sampling.sample_suns(eng, VIEWS[0][0], suns, sky, ls)
                t_suns.append(time.process_time() - t)
                t = time.process_time()
                for s in suns[:5]:
                    eng.reflected_sensor_sun(grid, np.tile([0, 0, 1.0], (len(grid), 1)), s, samples=256)
                t_grid.append(time.process_time() - t)
            print(f"{name}: sample_suns of {len(suns)} suns {np.median(t_suns):.2f} s, {len(grid)} grid "
                  f"sensors x 5 suns x 256 paths {np.median(t_grid):.2f} s (CPU, median of {repeats})")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--presets", nargs="+", default=["default", "high"])
    ap.add_argument("--ad", type=int, default=65536, help="rtrace -ad of the references")
    ap.add_argument("--no-mirror", action="store_true")
    ap.add_argument("--scene", choices=["box", "office"], default="box")
    ap.add_argument("--cost", action="store_true", help="time the virtual suns instead")
    ap.add_argument("--ab", type=int, nargs="+", default=[5],
                    help="rtrace -ab of the references (5; or the preset's bounces + 1: 0)")
    args = ap.parse_args()
    if args.cost:
        cost()
        return
    from rtvcore.engine import EngineSettings, make_engine
    from rtvcore.presets import PRESETS
    from rtvcore.settings import engine_settings
    make, sun, sensors, views = ((box_scene, SUN, SENSORS, VIEWS) if args.scene == "box" else
                                 (office_scene, OFFICE_SUN, OFFICE_SENSORS, OFFICE_VIEWS))
    with tempfile.TemporaryDirectory() as tmp:
        scene, path = make(Path(tmp), not args.no_mirror)
        refs = {}
        for ab in sorted({a if a > 0 else PRESETS[p].bounces + 1
                          for a in args.ab for p in args.presets}):
            rad = make_engine("radiance", scene, EngineSettings(bounces=ab - 1, sensor_samples=args.ad),
                              rad_files=[str(path)])
            t0 = time.perf_counter()
            refs[ab] = rad.sensor_sun(*sensors, sun), rad.sensor_sun(*views, sun)
            print(f"references (rtrace -I -ab {ab} -ad {args.ad}): {time.perf_counter() - t0:.1f} s")
        for preset in args.presets:
            cfg = {"accuracy": {"preset": preset}, "sky": {"mf": 4}}
            eng = make_engine("embree", scene, engine_settings(cfg))
            ab = args.ab[0] if args.ab[0] > 0 else PRESETS[preset].bounces + 1
            ref_s, ref_v = refs[ab]
            print(f"[{preset}] against rtrace -I -ab {ab}")
            t0 = time.perf_counter()
            ours_s = eng.sensor_sun(*sensors, sun)
            t1 = time.perf_counter()
            print(f"[{preset}] sensors ({t1 - t0:.1f} s)")
            for k in range(len(ref_s)):
                print(f"  sensor {sensors[0][k]} n {sensors[1][k]}: ours {ours_s[k]:.4f} "
                      f"rtrace {ref_s[k]:.4f} ratio {ours_s[k] / ref_s[k]:.3f}")
            for k in range(len(ref_v)):
                t0 = time.perf_counter()
                ev, parts = view_ev(eng, views[0][k], views[1][k], sun, preset)
                print(f"  view {views[0][k]} d {np.round(views[1][k], 3)}: ours {ev:.4f} rtrace {ref_v[k]:.4f} "
                      f"ratio {ev / ref_v[k]:.3f}  parts "
                      + " ".join(f"{a} {b:.4f}" for a, b in parts.items())
                      + f" ({time.perf_counter() - t0:.1f} s)")


if __name__ == "__main__":
    main()
