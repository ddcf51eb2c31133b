"""The LM-83 grid against Radiance's two-phase at equal hourly accuracy, both against a reference.

Usage: OPENBLAS_NUM_THREADS=1 python benchmarks/bench_two_phase_accuracy.py [--scene office|box]
       [--record two_phase_accuracy]

``bench_two_phase.py`` compares the two at equal settings; a consultant's question is the
time to reach a given hourly accuracy.  Here each method runs on the whole grid at several
sample counts (wall time of the whole run), and its hourly illuminance at every
``--every``-th point is compared with a reference nobody here wrote the engine of: Radiance
(:class:`rtvcore.engine.radiance.RadianceEngine`: rcontrib sky coefficients and, per
representative sun, ``rtrace -I`` with the sun as a light source, at ``--ref-samples`` /
``--ref-sun-samples`` samples; each hour's exact beam from ``rcontrib -ab 0`` over the hours'
suns), the same bounces, MF 1, blinds open.

- Radiance two-phase (rcontrib + gendaymtx with the sun in 4 patches + dctimestep, direct sun
  per representative sun for ASE, as ``bench_two_phase.py``) at ``-ad`` in ``--rad-samples``;
- rtvcore's grid step (``open_illuminance``: sky coefficients, exact hourly beam, reflected
  sun per 6 deg representative sun on one set of paths) at (sky samples, sun paths) pairs.

Printed per run: time, normalised hourly mean absolute error (sum |E - E_ref| / sum E_ref
over the sample points and analysis hours) overall and in sunny hours, sDA and ASE of the
sample points against the reference's, and at the end the time ratio at equal accuracy:
rtvcore's cheapest run at least as accurate as each Radiance run.
"""

from __future__ import annotations

import argparse
import shutil
import tempfile
import time
from pathlib import Path

import numpy as np

from bench_two_phase import metrics, ours, radiance_two_phase
from default_study import DefaultStudy

from rtvcore.engine import EngineSettings, make_engine
from rtvcore.metrics.grid import open_illuminance
from rtvcore.scene.model import compile_scene
from rtvcore.scene.points import floor_grid


def _errors(total, ref, sunny) -> tuple[float, float]:
    """Normalised mean absolute error [%] over all hours and over sunny hours."""
    d = np.abs(total - ref)
    return 100 * d.sum() / ref.sum(), 100 * d[:, sunny].sum() / ref[:, sunny].sum()


#: the runs' table (the reference's row without time and errors)
COLUMNS = ["method", "samples", "time [s]", "hourly NMAE [%]", "sunny hours NMAE [%]", "sDA [%]",
           "ASE [%]"]
#: each two-phase run against rtvcore's cheapest run at least as accurate
EQUAL_COLUMNS = ["two-phase samples", "two-phase NMAE [%]", "rtvcore samples", "rtvcore NMAE [%]",
                 "time ratio rtvcore / Radiance"]


def equal_accuracy(rows: list[tuple]) -> list[list]:
    """Per Radiance run (rows of :data:`COLUMNS`): rtvcore's cheapest run at least as accurate,
    as rows of :data:`EQUAL_COLUMNS` (None where none is)."""
    ourrows = [r for r in rows if r[0].startswith("rtvcore")]
    out = []
    for r in rows:
        if not r[0].startswith("Radiance"):
            continue
        ok = [o for o in ourrows if o[3] <= r[3]]
        best = min(ok, key=lambda o: o[2]) if ok else None
        out.append([r[1], r[3], best[1], best[3], best[2] / r[2]] if best else
                   [r[1], r[3], None, None, None])
    return out


def _equal_line(row: list) -> str:
    rad, rad_err, ours, our_err, ratio = row
    if ours is None:
        return f"two-phase {rad} (NMAE {rad_err:.2f} %): no rtvcore run as accurate"
    return (f"equal accuracy to two-phase {rad} (NMAE {rad_err:.2f} %): rtvcore {ours} "
            f"(NMAE {our_err:.2f} %), time ratio rtvcore / Radiance {ratio:.2f}")


def default_notes(args, n_points: int, n_compared: int, n_hours: int) -> str:
    """What the recorded tables compare (from the module's docstring)."""
    scene = ("the default office" if args.scene == "office" else
             "the side-lit box room of `rtvcore.validation.box_room`")
    return (f"The LM-83 grid of {scene} ({n_points} points, {args.spacing} m), MF 1, "
            f"{args.bounces} bounces, {n_hours} hours, blinds open: a Radiance two-phase run "
            "(rcontrib + gendaymtx with the sun in 4 patches + dctimestep, direct sun per "
            "representative sun for ASE) and rtvcore's grid step at several sample counts (wall "
            f"time of each whole run), their hourly illuminance at {n_compared} points against a "
            f"Radiance reference (rcontrib sky coefficients at {args.ref_samples} samples, "
            f"`rtrace -I` per representative sun at {args.ref_sun_samples}, each hour's exact "
            "beam from `rcontrib -ab 0`); NMAE: sum |E - E_ref| / sum E_ref over the points and "
            "hours.")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--scene", choices=("office", "box"), default="office")
    ap.add_argument("--spacing", type=float, default=0.2)
    ap.add_argument("--bounces", type=int, default=3)
    ap.add_argument("--every", type=int, default=20, help="reference at every n-th grid point")
    ap.add_argument("--rad-samples", type=int, nargs="+", default=[1024, 4096])
    ap.add_argument("--ours", nargs="+", default=["256:64", "1024:256", "4096:1024"],
                    help="sky samples:sun paths of rtvcore's runs")
    ap.add_argument("--ref-samples", type=int, default=16384)
    ap.add_argument("--ref-sun-samples", type=int, default=2048)
    from results import record_arguments
    record_arguments(ap)
    args = ap.parse_args()
    study = DefaultStudy(mf=1)
    cfg = study.cfg
    floor, holes = cfg["grids"][0]["floor"], cfg["grids"][0].get("holes")
    tmp_scene = None
    if args.scene == "box":
        from rtvcore.validation.box_room import BOX_ROOM
        tmp_scene = Path(tempfile.mkdtemp())
        (tmp_scene / "box.rad").write_text(BOX_ROOM)
        cfg["scene"]["files"] = [str(tmp_scene / "box.rad")]
        floor, holes = [[0, 0], [5, 0], [5, 10], [0, 10]], None
    pos = floor_grid(floor, args.spacing, 0.76, 0.0, 0.3, holes)
    nrm = np.tile([0, 0, 1.0], (len(pos), 1))
    sample = np.arange(0, len(pos), args.every)
    sky = study.sky
    sunny = sky.sun_hours(sky.analysis_hours)
    files = cfg["scene"]["files"]
    print(f"{args.scene}: {len(pos)} points ({len(sample)} compared), MF 1, {args.bounces} bounces, "
          f"{len(sky.analysis_hours)} hours ({int(sunny.sum())} sunny), blinds open", flush=True)

    t = time.perf_counter()
    ref_st = EngineSettings(mf=1, sensor_samples=args.ref_samples, bounces=args.bounces, seed=11)
    ref_eng = make_engine("radiance", compile_scene(files), ref_st, rad_files=files)
    ref, ref_beam = open_illuminance(ref_eng, pos[sample], nrm[sample], sky,
                                     sun_samples=args.ref_sun_samples)
    m_ref = metrics(ref, ref_beam)
    print(f"reference (Radiance, {args.ref_samples} / {args.ref_sun_samples} samples): "
          f"{time.perf_counter() - t:.0f} s, sDA {m_ref[0]:.1f} %, ASE {m_ref[1]:.1f} %", flush=True)

    rows = []
    for n in args.rad_samples:
        st = EngineSettings(mf=1, sensor_samples=n, bounces=args.bounces)
        with tempfile.TemporaryDirectory() as d:
            t_run, total, beam = radiance_two_phase(cfg, pos, nrm, sky, st, Path(d))
        rows.append(("Radiance two-phase", f"-ad {n}", t_run, *_errors(total[sample], ref, sunny),
                     *metrics(total[sample], beam[sample])[:2]))
        print("  %s %s: %.1f s, NMAE %.2f / %.2f %%, sDA %.1f %%, ASE %.1f %%" % rows[-1], flush=True)
    for spec in args.ours:
        n, k = (int(x) for x in spec.split(":"))
        st = EngineSettings(mf=1, sensor_samples=n, bounces=args.bounces)
        t_run, total, beam = ours(cfg, pos, nrm, sky, st, k)
        rows.append(("rtvcore grid step", f"{n} / {k}", t_run, *_errors(total[sample], ref, sunny),
                     *metrics(total[sample], beam[sample])[:2]))
        print("  %s %s: %.1f s, NMAE %.2f / %.2f %%, sDA %.1f %%, ASE %.1f %%" % rows[-1], flush=True)
    if tmp_scene is not None:
        shutil.rmtree(tmp_scene)

    reference = ["reference", f"{args.ref_samples} / {args.ref_sun_samples}", None, None, None,
                 *m_ref[:2]]
    print(f"\n| {' | '.join(COLUMNS)} |\n|---|---|---|---|---|---|---|\n| {reference[0]} | "
          f"{reference[1]} | | | | {reference[5]:.1f} | {reference[6]:.1f} |")
    for r in rows:
        print(f"| {r[0]} | {r[1]} | {r[2]:.1f} | {r[3]:.2f} | {r[4]:.2f} | {r[5]:.1f} | {r[6]:.1f} |")
    equal = equal_accuracy(rows)
    for row in equal:
        print(_equal_line(row))
    if args.record:
        from results import record, table
        record(args.record, f"The LM-83 grid against Radiance's two-phase at equal hourly "
               f"accuracy ({args.scene})",
               [table("", COLUMNS, [reference, *rows]),
                table("equal accuracy: rtvcore's cheapest run at least as accurate", EQUAL_COLUMNS,
                      equal)],
               args.notes or default_notes(args, len(pos), len(sample), len(sky.analysis_hours)))


if __name__ == "__main__":
    main()
