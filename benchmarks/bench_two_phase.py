"""A 2000-point LM-83 grid: rtvcore against a Radiance two-phase run, side by side in one run.

Usage: python benchmarks/bench_two_phase.py [--spacing 0.2] [--samples 1024] [--record two_phase]

Radiance, as consultants do it: daylight coefficients from rcontrib with the
rfluxmtx sky receivers (ground + Reinhart MF patches), multiplied by a
gendaymtx sky matrix (sun smeared into its 4 nearest patches, the two-phase
way) with dctimestep for the total illuminance; plus a zero-bounce direct-sun
rcontrib (-ab 0) for the representative suns (one `light` source each) for
ASE.  rtvcore: the grid step's computation with the blinds open (the
two-phase run has no blinds): daylight coefficients, the exact hourly sun
beam, and the reflected sun by next-event estimation per 6 deg representative
sun (``--sun-samples`` paths per point); same bounces and sky samples.
Prints wall time of each, the ratio, and sDA / ASE / mean illuminance of both.
``--scene box``: the genbox-style side-lit room of ``rtvcore.validation.box_room``
(5 x 10 x 3 m, one south window) instead of the office, a floor grid 0.3 m from its walls.
"""

from __future__ import annotations

import argparse
import shutil
import subprocess
import tempfile
import time
from pathlib import Path

import numpy as np


from default_study import DefaultStudy

from rtvcore.engine import EngineSettings, make_engine
from rtvcore.sky.solar import SUN_DIAMETER_DEG, SUN_SOLID_ANGLE
from rtvcore.metrics.grid import ASE_HOURS, ASE_LUX, SDA_FRACTION, SDA_LUX, open_illuminance
from rtvcore.scene.points import floor_grid
from rtvcore.scene.radfile import radiance_bin_env
from rtvcore.sky.radmatrix import read_matrix, rgb_to_luminance, write_matrix
from rtvcore.scene.model import compile_scene

REPO = Path(__file__).resolve().parent.parent


def radiance_two_phase(cfg, pos, nrm, sky, st, tmp: Path):
    env = radiance_bin_env()
    files = cfg["scene"]["files"]
    t0 = time.perf_counter()
    eng = make_engine("radiance", compile_scene(files), st, rad_files=files)
    dc = eng.sensor_sky_coefficients(pos, nrm)                  # rcontrib (rfluxmtx receivers)
    write_matrix(tmp / "dc.mtx", np.repeat(dc[:, :, None], 3, axis=2))
    with open(tmp / "sky.smx", "wb") as f:                       # sun smeared in 4 patches
        subprocess.run(["gendaymtx", "-m", str(st.mf), "-of", cfg["weather"]["file"]], stdout=f,
                       stderr=subprocess.DEVNULL, env=env, check=True)
    with open(tmp / "ill.mtx", "wb") as f:
        subprocess.run(["dctimestep", "-of", str(tmp / "dc.mtx"), str(tmp / "sky.smx")], stdout=f,
                       env=env, check=True)
    total = rgb_to_luminance(read_matrix(tmp / "ill.mtx"))     # (points, 8760)
    # direct sun for ASE: every representative sun a light source, rcontrib -ab 0
    suns = sky.suns.directions
    rad = 1.0 / (SUN_SOLID_ANGLE * 179.0)
    lines = []
    for j, s in enumerate(suns):
        lines.append(f"void light sol{j} 0 0 3 {rad:.6g} {rad:.6g} {rad:.6g}\n"
                     f"sol{j} source sun{j} 0 0 4 {s[0]:.6f} {s[1]:.6f} {s[2]:.6f} {SUN_DIAMETER_DEG}\n")
    (tmp / "suns.rad").write_text("".join(lines))
    (tmp / "mods.txt").write_text("".join(f"sol{j}\n" for j in range(len(suns))))
    with open(tmp / "suns.oct", "wb") as f:
        subprocess.run(["oconv", *files, str(tmp / "suns.rad")], stdout=f, env=env, check=True,
                       cwd=str(REPO))
    rays = np.hstack([pos, nrm]).astype(np.float64).tobytes()
    out = subprocess.run(["rcontrib", "-fdd", "-h", "-V+", "-I+", "-ab", "0", "-dc", "1", "-dt", "0", "-dj", "0",
                          "-M", str(tmp / "mods.txt"), str(tmp / "suns.oct")], input=rays,
                         capture_output=True, env=env, check=True).stdout
    sun_coef = rgb_to_luminance(np.frombuffer(out, dtype=np.float64).reshape(len(pos), len(suns), 3))
    hours = sky.analysis_hours
    hs = sky.suns.hour_sun[hours]
    beam = np.where(hs >= 0, sun_coef[:, np.maximum(hs, 0)] * sky.direct_normal[hours], 0.0)
    return time.perf_counter() - t0, total[:, hours], beam


def ours(cfg, pos, nrm, sky, st, sun_samples):
    t0 = time.perf_counter()
    scene = compile_scene(cfg["scene"]["files"])
    eng = make_engine("embree", scene, st)
    total, beam = open_illuminance(eng, pos, nrm, sky, sun_samples=sun_samples)   # blinds open
    return time.perf_counter() - t0, total, beam


def metrics(total, beam):
    da = (total >= SDA_LUX).mean(axis=1)
    return (100 * (da >= SDA_FRACTION).mean(), 100 * ((beam >= ASE_LUX).sum(axis=1) > ASE_HOURS).mean(),
            total.mean())


#: the printed table's columns (its first, the method's, has no heading when printed)
COLUMNS = ["run", "time [s]", "sDA [%]", "ASE [%]", "mean E [lx]"]


def default_notes(args, n_points: int, n_hours: int) -> str:
    """What the recorded tables compare (from the module's docstring)."""
    scene = ("the default office" if args.scene == "office" else
             "the side-lit box room of `rtvcore.validation.box_room` (5 x 10 x 3 m, one south window)")
    return (f"A {n_points}-point LM-83 grid over {scene} at {args.spacing} m spacing, MF 1, "
            f"{args.samples} samples, {args.bounces} bounces, {n_hours} hours, blinds open: "
            "rtvcore's grid step (daylight coefficients, the exact hourly beam, the reflected sun "
            f"per 6 deg representative sun, {args.sun_samples} paths per point) against a Radiance "
            "two-phase run (rcontrib with rfluxmtx's sky receivers x gendaymtx, sun in 4 patches, "
            "with dctimestep; a zero-bounce rcontrib over the representative suns for ASE), wall "
            "times of one run each.")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--spacing", type=float, default=0.2)
    ap.add_argument("--samples", type=int, default=1024)
    ap.add_argument("--bounces", type=int, default=3)
    ap.add_argument("--sun-samples", type=int, default=256,
                    help="paths per point and representative sun for the reflected sun")
    ap.add_argument("--scene", choices=("office", "box"), default="office")
    from results import record_arguments
    record_arguments(ap)
    args = ap.parse_args()
    study = DefaultStudy(mf=1)
    cfg = study.cfg
    floor, holes = cfg["grids"][0]["floor"], cfg["grids"][0].get("holes")
    if args.scene == "box":
        from rtvcore.validation.box_room import BOX_ROOM
        box = Path(tempfile.mkdtemp()) / "box.rad"   # removed at the end
        box.write_text(BOX_ROOM)
        cfg["scene"]["files"] = [str(box)]
        floor, holes = [[0, 0], [5, 0], [5, 10], [0, 10]], None
    pos = floor_grid(floor, args.spacing, 0.76, 0.0, 0.3, holes)
    nrm = np.tile([0, 0, 1.0], (len(pos), 1))
    sky = study.sky
    st = EngineSettings(mf=1, sensor_samples=args.samples, bounces=args.bounces)
    with tempfile.TemporaryDirectory() as d:
        t_rad, tot_r, beam_r = radiance_two_phase(cfg, pos, nrm, sky, st, Path(d))
    t_our, tot_o, beam_o = ours(cfg, pos, nrm, sky, st, args.sun_samples)
    if args.scene == "box":
        shutil.rmtree(box.parent)
    m_r, m_o = metrics(tot_r, beam_r), metrics(tot_o, beam_o)
    title = (f"{args.scene}: {len(pos)} points, MF 1, {args.samples} samples, {args.bounces} "
             f"bounces, {len(sky.analysis_hours)} hours, blinds open")
    rows = [["Radiance two-phase", t_rad, *m_r], ["rtvcore", t_our, *m_o]]
    print(title)
    print(f"{'':>24} {'time [s]':>9} {'sDA [%]':>8} {'ASE [%]':>8} {'mean E [lx]':>12}")
    for row in rows:
        print("{:>24} {:>9.1f} {:>8.1f} {:>8.1f} {:>12.0f}".format(*row))
    print(f"ratio Radiance / rtvcore time: {t_rad / t_our:.2f}")
    if args.record:
        from results import record, table
        record(args.record, f"An LM-83 grid against a Radiance two-phase run ({args.scene})",
               [table(title, COLUMNS, rows),
                table("", ["ratio Radiance / rtvcore time"], [[t_rad / t_our]])],
               args.notes or default_notes(args, len(pos), len(sky.analysis_hours)))


if __name__ == "__main__":
    main()
