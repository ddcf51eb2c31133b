"""Fisheyes traced per pixel against rpict of the same view, hour and sky, on two scenes.

Scenes: the default study's configured pictures (``outputs.images`` of
``config/config.yaml``, at its ``image_size`` / ``image_samples``) and the
side-lit box room (:mod:`rtvcore.validation.box_room`, walls facing out,
one glazed opening) at a winter noon and a March morning (360 deg).  Per
picture, rpict renders the hour's sky as the study writes it
(:mod:`rtvcore.sky.radsky`) with the tradeoff reference's ambient settings, the same
resolution and bounces, one jittered sample per pixel:

- ``L ratio``: our / rpict mean luminance (the sun's 2 deg left out); ``dDGP``
  ours - evalglare's DGP of rpict's picture, both with the sun seen (rpict's disc
  is whichever pixel rays hit it) and without it (ours without the disc, rpict
  ``-dv-``: the rest of the picture);
- ``disc``: the illuminance of the drawn disc at the eye against the beam rtrace
  computes along the disc (``RadianceEngine.disc_view``).

Run single-process: ``OPENBLAS_NUM_THREADS=1 .venv/bin/python benchmarks/bench_fisheye.py
[--size N] [--samples N] [--scenes office box] [--only NAME] [--oversample N] [--record fisheye]``.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import numpy as np

from rtvcore.validation.box_room import BOX_ROOM
from default_study import REPO, DefaultStudy

from rtvcore.engine import make_engine
from rtvcore.engine.radiance import RadianceEngine
from rtvcore.geometry.view_geometry import fisheye_directions, parse_view
from rtvcore.outputs.images import write_fisheye
from rtvcore.validation.picture_check import mean_luminance, picture_glare, rpict_fisheye
from rtvcore.settings.jobs import engine_settings
from rtvcore.sky.radsky import write_hour_sky
from rtvcore.outputs.render import disc_picture, render_fisheye, view_string
from rtvcore.scene.model import compile_scene
from rtvcore.sky.annual import hour_index
from rtvcore.steps.inputs import study_engine
from rtvcore.settings.study import study_settings

BOX_PICTURES = [  # position, direction name, direction, month, day, hour, angle
    ([2.5, 2.0, 1.2], "south", [0, -1, 0], 12, 21, 12, 180),
    ([2.5, 2.0, 1.2], "east", [1, 0, 0], 12, 21, 12, 180),
    ([2.5, 7.0, 1.2], "south", [0, -1, 0], 3, 21, 10, 360),
]


def pictures(study: DefaultStudy):
    """(scene label, position, direction name, direction, month, day, hour, angle) rows."""
    v = study.views
    for spec in study.cfg["outputs"]["images"]:
        i = v.names.index(spec["view"])
        for j in np.flatnonzero(v.direction_view == i):
            yield ("office", spec["view"], v.positions[i], v.direction_names[j], v.directions[j],
                   spec["month"], spec["day"], int(spec["hour"]), float(spec.get("angle", 180)))
    for pos, name, d, m, day, hour, angle in BOX_PICTURES:
        yield "box", "box", np.array(pos, float), name, np.array(d, float), m, day, hour, angle


#: the printed table's columns, the disc's "ours / rtrace" cell as two columns
COLUMNS = ["scene", "picture", "ours [s]", "rpict [s]", "L ratio", "DGP ours", "DGP rpict", "dDGP",
           "L ratio (no disc)", "dDGP (no disc)", "disc Ev ours [lx]", "disc Ev rtrace [lx]"]
#: the worst of the pictures
WORST_COLUMNS = ["max abs(L ratio - 1)", "max abs(dDGP) without the disc",
                 "max disc Ev error [%]"]


def _line(row: list) -> str:
    label, name, t_ours, t_ref, ratio, g, gr, ddgp, ratio_n, ddgp_n, e_disc, e_ref = row
    disc_txt = "-" if e_disc is None else f"{e_disc:.0f} / {e_ref:.0f}"
    return (f"| {label} | {name} | {t_ours:.1f} | {t_ref:.1f} | {ratio:.3f} | {g:.3f} | "
            f"{gr:.3f} | {ddgp:+.3f} | {ratio_n:.3f} | {ddgp_n:+.3f} | {disc_txt} |")


def default_notes(args, size: int, samples: int, bounces: int) -> str:
    """What the recorded tables compare (from the module's docstring)."""
    scenes = {"office": "the default study's configured pictures (`outputs.images`)",
              "box": "the side-lit box room of `rtvcore.validation.box_room` at a winter noon and "
                     "a March morning"}
    return (f"Fisheyes traced per pixel ({size} px, {samples} paths per pixel, {bounces} bounces) "
            "against `rpict` of the same view, hour and sky (the sky as the study writes it, the "
            "trade-off reference's ambient settings, one jittered sample per pixel"
            + (f", the sun seen at {args.oversample} x the size, averaged down"
               if args.oversample > 1 else "")
            + f") on {' and '.join(scenes[s] for s in scenes if s in args.scenes)}; DGP from "
            "`evalglare -d` of rpict's picture, the disc's illuminance against the beam `rtrace` "
            "computes along it.")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--size", type=int, help="pixels (default: the study's image_size)")
    ap.add_argument("--samples", type=int, help="paths per pixel (default: image_samples)")
    ap.add_argument("--scenes", nargs="+", default=["office", "box"])
    ap.add_argument("--only", nargs="+", help="pictures whose name contains one of these")
    ap.add_argument("--oversample", type=int, default=1,
                    help="rpict at N x the size, averaged down (the disc by area)")
    from results import record_arguments
    record_arguments(ap)
    args = ap.parse_args()
    study = DefaultStudy()
    cfg, sky = study.cfg, study.sky
    size = args.size or cfg["outputs"]["image_size"]
    samples = args.samples or cfg["outputs"]["image_samples"]
    bounces = engine_settings(cfg).bounces
    tmp = Path(tempfile.mkdtemp(prefix="bench-fisheye-"))
    (tmp / "box.rad").write_text(BOX_ROOM)
    files = {"office": [str(REPO / f) for f in cfg["scene"]["files"]],
             "box": [str(tmp / "box.rad")]}
    engines = {"office": study_engine(study_settings(cfg), study.scene),
               "box": make_engine("embree", compile_scene(files["box"]), engine_settings(cfg))}
    print(f"size {size}, samples {samples}, bounces {bounces}, mf {cfg['sky']['mf']}, "
          f"rpict with the sun seen at {args.oversample} x the size, averaged down")
    head = ("| scene | picture | ours [s] | rpict [s] | L ratio | DGP ours | DGP rpict | dDGP | "
            "L ratio (no disc) | dDGP (no disc) | disc Ev ours / rtrace |")
    print(head)
    print("|" + "---|" * (head.count("|") - 1))
    worst = {"ratio": 0.0, "ddgp": 0.0, "disc": 0.0}
    rows = []
    for k, (label, view, pos, dname, d, m, day, hour, angle) in enumerate(pictures(study)):
        name = f"{view} {dname} {m:02d}{day:02d}_{hour:02d}" + (" 360" if angle == 360 else "")
        if label not in args.scenes or (args.only and not any(o in name for o in args.only)):
            continue
        eng = engines[label]
        h = hour_index(sky, m, day, hour)
        sun, dni = sky.sun_direction[h].astype(np.float64), float(sky.direct_normal[h])
        rad = write_hour_sky(tmp, f"sky{k}", sky.patch_luminance[h], sky.mf, sun, dni)
        up = np.array([0, 0, 1.0])
        text = view_string(d, up, angle, vp=pos)
        pv = parse_view(text)
        t = time.perf_counter()
        rest = render_fisheye(eng, pos, d, up, sky.patch_luminance[h], sun, dni, size=size,
                              angle=angle, samples=samples, seed=1 + k, direct_disc=False)
        disc = disc_picture(eng, pos, pv, size, sun, dni) if dni > 0 else np.zeros_like(rest)
        t_ours = time.perf_counter() - t
        write_fisheye(tmp / f"o{k}.hdr", rest + disc, text)
        write_fisheye(tmp / f"n{k}.hdr", rest, text)
        t = time.perf_counter()
        amb = tmp / f"a{k}.amb"
        ref_n = rpict_fisheye(files[label], rad, text, size, bounces, tmp / f"rn{k}.hdr",
                              sun_visible=False, ambient_file=amb)
        ref = rpict_fisheye(files[label], rad, text, size, bounces, tmp / f"r{k}.hdr",
                            ambient_file=amb, oversample=args.oversample)
        t_ref = time.perf_counter() - t
        ratio = mean_luminance(tmp / f"o{k}.hdr", sun) / mean_luminance(ref, sun)
        ratio_n = mean_luminance(tmp / f"n{k}.hdr") / mean_luminance(ref_n)
        g, gr = picture_glare(tmp / f"o{k}.hdr"), picture_glare(ref)
        gn, grn = picture_glare(tmp / f"n{k}.hdr"), picture_glare(ref_n)
        dirs, om = fisheye_directions(size, size, pv)
        fwd = pv["vd"] / np.linalg.norm(pv["vd"])
        e_disc = float((disc * om * np.maximum(dirs @ fwd, 0)).sum())
        disc_ev = [None, None]
        if e_disc > 0:
            tr, vis = RadianceEngine(files[label]).disc_view(pos, sun[None])
            e_ref = dni * float(tr[0] * vis[0]) * max(float(sun @ fwd), 0.0)
            disc_ev = [e_disc, e_ref]
            worst["disc"] = max(worst["disc"], abs(e_disc / e_ref - 1))
        rows.append([label, name, t_ours, t_ref, ratio, g["dgp"], gr["dgp"], g["dgp"] - gr["dgp"],
                     ratio_n, gn["dgp"] - grn["dgp"], *disc_ev])
        print(_line(rows[-1]), flush=True)
        worst["ratio"] = max(worst["ratio"], abs(ratio - 1), abs(ratio_n - 1))
        worst["ddgp"] = max(worst["ddgp"], abs(gn["dgp"] - grn["dgp"]))
    worst_rows = [[worst["ratio"], worst["ddgp"], 100 * worst["disc"]]]
    print("worst: |L ratio - 1| {:.3f}, |dDGP| without the disc {:.3f}, disc Ev {:.1f} %"
          .format(*worst_rows[0]))
    if args.record:
        from results import record, table
        record(args.record, "Fisheye images against rpict",
               [table(f"size {size}, samples {samples}, bounces {bounces}, mf {cfg['sky']['mf']}",
                      COLUMNS, rows), table("worst", WORST_COLUMNS, worst_rows)],
               args.notes or default_notes(args, size, samples, bounces))


if __name__ == "__main__":
    main()
