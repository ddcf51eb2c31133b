"""A floor mirror in the side-lit box room: ours against Radiance's virtual sources.

The box room of :mod:`rtvcore.validation.box_room` (genbox-like, walls facing out, one south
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
[--no-mirror] [--record mirror]``; ``--cost``: CPU time against the same surface in polished metal.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import numpy as np

from rtvcore.validation.box_room import BOX_ROOM
from rtvcore.validation.mirror_cases import (MIRROR, OFFICE_SENSORS, OFFICE_SUN, OFFICE_VIEWS,
                                             SENSORS, SUN, VIEWS, box_scene, office_scene, view_ev)

REPO = Path(__file__).resolve().parent.parent


#: the tables' columns: the references' time, the sensors and the views against rtrace -I (per
#: unit direct-normal illuminance), the virtual suns' cost (``--cost``)
REFERENCE_COLUMNS = ["rtrace -ab", "rtrace -ad", "time [s]"]
SENSOR_COLUMNS = ["preset", "rtrace -ab", "sensor", "normal", "ours", "rtrace", "ratio",
                  "time of all sensors [s]"]
VIEW_COLUMNS = ["preset", "rtrace -ab", "view", "direction", "ours", "rtrace", "ratio", "layers",
                "disc", "images", "time [s]"]
COST_COLUMNS = ["surface", "suns", "sample_suns CPU [s]", "grid sensors",
                "grid sensors x 5 suns x 256 paths CPU [s]", "repeats (median)"]


def cost(repeats: int = 3) -> list[list]:
    """CPU time of the virtual suns: the box room's mirror against the same surface as a
    polished metal (perfectly specular, no virtual sun), default preset; printed.

    Returns
    -------
    rows of :data:`COST_COLUMNS`
    """
    from rtvcore.sampling import samplers as sampling
    from rtvcore.engine import make_engine
    from rtvcore.settings.jobs import engine_settings, lightfield_settings
    from rtvcore.scene.model import compile_scene
    az, al = np.meshgrid(np.radians(np.linspace(-60, 60, 5)), np.radians([15, 30, 45, 60]))
    suns = np.stack([np.sin(az) * np.cos(al), -np.cos(az) * np.cos(al), np.sin(al)], -1).reshape(-1, 3)
    grid = np.array([[x, y, 0.76] for x in np.linspace(0.5, 4.5, 6) for y in np.linspace(0.5, 9.5, 10)])
    cfg = {"accuracy": {"preset": "default"}, "sky": {"mf": 4}}
    rows = []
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
            rows.append([name, len(suns), np.median(t_suns), len(grid), np.median(t_grid), repeats])
            print("{}: sample_suns of {} suns {:.2f} s, {} grid sensors x 5 suns x 256 paths {:.2f} s "
                  "(CPU, median of {})".format(*rows[-1]))
    return rows


def _sensor_line(row: list) -> str:
    _, _, pos, nrm, ours, ref, ratio, _ = row
    return f"  sensor {pos} n {nrm}: ours {ours:.4f} rtrace {ref:.4f} ratio {ratio:.3f}"


def _view_line(row: list) -> str:
    _, _, pos, d, ev, ref, ratio, *parts, t = row
    return (f"  view {pos} d {d}: ours {ev:.4f} rtrace {ref:.4f} ratio {ratio:.3f}  parts "
            + " ".join(f"{a} {b:.4f}" for a, b in zip(VIEW_COLUMNS[7:10], parts)) + f" ({t:.1f} s)")


def default_notes(args) -> str:
    """What the recorded tables compare (from the module's docstring)."""
    if args.cost:
        return ("CPU time of the virtual suns (default preset): the box room's 1 x 1 m floor mirror "
                "against the same surface as a polished metal (perfectly specular, no virtual sun).")
    scene = ("the side-lit box room of `rtvcore.validation.box_room` with a 1 x 1 m floor mirror "
             "in the beam of a sun 30 deg high in the south" if args.scene == "box" else
             "the default office with a 1 x 1 m floor mirror in the beam of a low west sun")
    return (f"Ours against `rtrace -I` (Radiance's mirror, its default `-dr 2`, -ad {args.ad}) in "
            f"{scene}{' (here without the mirror)' if args.no_mirror else ''}, per unit "
            "direct-normal illuminance: grid sensors (`sensor_sun`), and view Ev from the layered "
            "sun lightfield (view and scattered layers, `disc_view`, `mirror_discs`) against "
            f"rtrace with the view direction as the normal; presets {', '.join(args.presets)}.")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--presets", nargs="+", default=["default", "high"])
    ap.add_argument("--ad", type=int, default=65536, help="rtrace -ad of the references")
    ap.add_argument("--no-mirror", action="store_true")
    ap.add_argument("--scene", choices=["box", "office"], default="box")
    ap.add_argument("--cost", action="store_true", help="time the virtual suns instead")
    ap.add_argument("--ab", type=int, nargs="+", default=[5],
                    help="rtrace -ab of the references (5; or the preset's bounces + 1: 0)")
    from results import record_arguments
    record_arguments(ap)
    args = ap.parse_args()
    if args.cost:
        tables = [("virtual suns' cost", COST_COLUMNS, cost())]
    else:
        tables = compare(args)
    if args.record:
        from results import record, table
        record(args.record, f"Planar mirrors against rtrace ({'cost' if args.cost else args.scene})",
               [table(*t) for t in tables], args.notes or default_notes(args))


def compare(args) -> list[tuple]:
    """Sensors and views of each preset against rtrace -I, printed.

    Returns
    -------
    (title, columns, rows) of the references, the sensors and the views
    """
    from rtvcore.engine import EngineSettings, make_engine
    from rtvcore.settings.presets import PRESETS
    from rtvcore.settings.jobs import engine_settings
    office = REPO / "config" / "scene" / "office.rad"
    make, sun, sensors, views = (
        (box_scene, SUN, SENSORS, VIEWS) if args.scene == "box" else
        (lambda folder, mirror: office_scene(folder, office, mirror), OFFICE_SUN, OFFICE_SENSORS,
         OFFICE_VIEWS))
    ref_rows, sensor_rows, view_rows = [], [], []
    with tempfile.TemporaryDirectory() as tmp:
        scene, path = make(Path(tmp), not args.no_mirror)
        refs = {}
        for ab in sorted({a if a > 0 else PRESETS[p].bounces + 1
                          for a in args.ab for p in args.presets}):
            rad = make_engine("radiance", scene, EngineSettings(bounces=ab - 1, sensor_samples=args.ad),
                              rad_files=[str(path)])
            t0 = time.perf_counter()
            refs[ab] = rad.sensor_sun(*sensors, sun), rad.sensor_sun(*views, sun)
            ref_rows.append([ab, args.ad, time.perf_counter() - t0])
            print("references (rtrace -I -ab {} -ad {}): {:.1f} s".format(*ref_rows[-1]))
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
                sensor_rows.append([preset, ab, f"{sensors[0][k]}", f"{sensors[1][k]}", ours_s[k],
                                    ref_s[k], ours_s[k] / ref_s[k], t1 - t0])
                print(_sensor_line(sensor_rows[-1]))
            for k in range(len(ref_v)):
                t0 = time.perf_counter()
                ev, parts = view_ev(eng, views[0][k], views[1][k], sun, preset)
                view_rows.append([preset, ab, f"{views[0][k]}", f"{np.round(views[1][k], 3)}", ev,
                                  ref_v[k], ev / ref_v[k], *(parts[c] for c in VIEW_COLUMNS[7:10]),
                                  time.perf_counter() - t0])
                print(_view_line(view_rows[-1]))
    return [("references (rtrace -I)", REFERENCE_COLUMNS, ref_rows),
            ("sensors", SENSOR_COLUMNS, sensor_rows), ("views", VIEW_COLUMNS, view_rows)]


if __name__ == "__main__":
    main()
