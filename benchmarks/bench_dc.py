"""``rtv dc`` against ``rfluxmtx`` at equal noise, each as a whole process, on a side-lit room.

Usage: OPENBLAS_NUM_THREADS=1 python benchmarks/bench_dc.py [--ours 1024 4096 16384 65536] [--rad 1024 4096 16384] [--ref 131072] [--portals auto on off] [--record dc]

The box room of ``rtvcore.validation.box_room`` (5 x 10 x 3 m, one south window; the grids
were not tuned on it), a floor grid at 0.76 m (0.6 m spacing, 0.3 m from the walls), MF 1.
Daylight coefficients of the sky (ground + Reinhart patches) from

- ``rfluxmtx -I+ -ab 5 -ad N -lw 0.5/N`` with the usual ``glow`` receivers (``h=u`` ground,
  ``h=r1`` sky), for N in ``--rad``;
- ``rtv scene compile`` once, then ``rtv dc --bounces 4 --samples N --sky-portals P`` (4
  bounces after the sensor's own hemisphere: Radiance's -ab 5), for N in ``--ours``.

Each run's error: the illuminance under ``--hours`` hours of the default study's annual sky
(every patch lit as that hour, sun excluded) against ``rfluxmtx`` at ``--ref`` samples, as
sum |E - E_ref| / sum E_ref over points and hours. Printed: time and error of every run, then
for each Radiance run the cheapest of ours at least as accurate and the time ratio.
"""

from __future__ import annotations

import argparse
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from rtvcore.validation.box_room import BOX_ROOM
from default_study import DefaultStudy

from rtvcore.scene.points import floor_grid
from rtvcore.scene.radfile import radiance_bin_env
from rtvcore.sky.radmatrix import read_matrix, rgb_to_luminance

RECEIVERS = """#@rfluxmtx h=u u=Y
void glow groundglow 0 0 4 1 1 1 0
groundglow source ground 0 0 4 0 0 -1 180
#@rfluxmtx h=r1 u=Y
void glow skyglow 0 0 4 1 1 1 0
skyglow source skydome 0 0 4 0 0 1 180
"""


def rfluxmtx(tmp: Path, samples: int, seed: int = 0) -> tuple[float, np.ndarray]:
    """(wall s, (n, p) luminance coefficients) of one rfluxmtx process."""
    env = radiance_bin_env()
    args = ["rfluxmtx", "-I+", "-ab", "5", "-ad", str(samples), "-lw", f"{0.5 / samples:.3g}",
            "-y", str(len(np.loadtxt(tmp / "grid.pts", ndmin=2))), "-fad", "-",
            str(tmp / "sky.rad"), str(tmp / "box.rad")]
    t = time.perf_counter()
    with open(tmp / "grid.pts", "rb") as f, open(tmp / "rflux.mtx", "wb") as out:
        subprocess.run(args, stdin=f, stdout=out, env=env, check=True, cwd=tmp)
    wall = time.perf_counter() - t
    return wall, rgb_to_luminance(read_matrix(tmp / "rflux.mtx"))


def rtv_dc(tmp: Path, samples: int, portals: str) -> tuple[float, np.ndarray]:
    """(wall s, (n, p) coefficients) of one ``rtv dc`` process."""
    rtv = str(Path(sys.executable).with_name("rtv"))
    t = time.perf_counter()
    subprocess.run([rtv, "dc", str(tmp / "box.h5"), str(tmp / "grid.pts"), "-o", str(tmp / "dc.smx"),
                    "--mf", "1", "--bounces", "4", "--samples", str(samples),
                    "--sky-portals", portals], check=True, capture_output=True)
    wall = time.perf_counter() - t
    return wall, rgb_to_luminance(read_matrix(tmp / "dc.smx"))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--ours", type=int, nargs="+", default=[1024, 4096, 16384, 65536])
    ap.add_argument("--rad", type=int, nargs="+", default=[1024, 4096, 16384])
    ap.add_argument("--ref", type=int, default=131072)
    ap.add_argument("--portals", nargs="+", default=["auto", "on", "off"])
    ap.add_argument("--hours", type=int, default=40)
    ap.add_argument("--record", help="record the tables as docs/results/<name>.json")
    args = ap.parse_args()
    study = DefaultStudy(mf=1)
    sky = study.sky
    hours = sky.analysis_hours[np.linspace(0, len(sky.analysis_hours) - 1, args.hours).astype(int)]
    lum = sky.patch_luminance[hours].astype(np.float64).T          # (p, h) [cd/m2]
    tmp = Path(tempfile.mkdtemp(prefix="bench_dc_"))
    (tmp / "box.rad").write_text(BOX_ROOM)
    (tmp / "sky.rad").write_text(RECEIVERS)
    pos = floor_grid([[0, 0], [5, 0], [5, 10], [0, 10]], 0.6, 0.76, 0.0, 0.3, None)
    np.savetxt(tmp / "grid.pts", np.hstack([pos, np.tile([0, 0, 1.0], (len(pos), 1))]), fmt="%.4f")
    rtv = str(Path(sys.executable).with_name("rtv"))
    t = time.perf_counter()
    subprocess.run([rtv, "scene", "compile", str(tmp / "box.rad"), "-o", str(tmp / "box.h5")],
                   check=True, capture_output=True)
    t_compile = time.perf_counter() - t
    t_ref, ref = rfluxmtx(tmp, args.ref)
    e_ref = ref @ lum
    err = lambda c: np.abs(c @ lum - e_ref).sum() / e_ref.sum()   # noqa: E731
    rows = [("rfluxmtx", n, *rfluxmtx(tmp, n)) for n in args.rad]
    rows += [(f"rtv dc portals {p}", n, *rtv_dc(tmp, n, p)) for p in args.portals for n in args.ours]
    print(f"# box room, {len(pos)} points, MF 1, -ab 5 / --bounces 4, {args.hours} hours; "
          f"reference rfluxmtx -ad {args.ref} ({t_ref:.0f} s); rtv scene compile {t_compile:.2f} s "
          f"(not in the times below)")
    print("| run | samples | time s | error % |")
    print("|---|---:|---:|---:|")
    scored = [(name, n, wall, 100 * err(c)) for name, n, wall, c in rows]
    for name, n, wall, e in scored:
        print(f"| {name} | {n} | {wall:.2f} | {e:.2f} |")
    print("\n| rfluxmtx -ad | its error % | cheapest rtv dc at least as accurate | time ratio rfluxmtx / ours |")
    print("|---:|---:|---|---:|")
    matched = []
    for name, n, wall, e in scored:
        if name != "rfluxmtx":
            continue
        ok = [r for r in scored if r[0] != "rfluxmtx" and r[3] <= e]
        best = min(ok, key=lambda r: r[2]) if ok else None
        matched.append([n, e, f"{best[0]}, {best[1]} samples" if best else "none",
                        wall / best[2] if best else None])
        print(f"| {n} | {e:.2f} | " + (f"{best[0]}, {best[1]} samples, {best[2]:.2f} s | "
                                         f"{wall / best[2]:.1f} |" if best else "none | |"))
    if args.record:
        from results import record, table
        record(args.record, "rtv dc against rfluxmtx at equal noise",
               [table("", ["run", "samples", "time s", "error %"], [list(r) for r in scored]),
                table("", ["rfluxmtx -ad", "its error %", "cheapest rtv dc at least as accurate",
                           "time ratio rfluxmtx / ours"], matched)],
               f"The side-lit box room, {len(pos)} points, MF 1, -ab 5 / --bounces 4, "
               f"{args.hours} hours; error: normalised mean absolute difference of the hourly "
               f"illuminance from rfluxmtx -ad {args.ref}; whole processes.")
    shutil.rmtree(tmp)


if __name__ == "__main__":
    main()
