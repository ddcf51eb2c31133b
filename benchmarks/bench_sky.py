"""Annual sky: rtvcore against Radiance gendaymtx, accuracy and time, side by side.

Usage: python benchmarks/bench_sky.py [--runs 5] [--epw FILE]

Prints (1) agreement of the horizontal illuminance and patch luminances with
``gendaymtx -s`` for MF 1, 2 and 4 (dew point averaged over 3 hours as
gendaymtx does, and the EPW's hourly dew point), and (2) the median wall time
of an annual MF 4 sky (``gendaymtx -m 4 -of`` against ``build_sky`` with the
same EPW), with the ratio.
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import tempfile
import time
from pathlib import Path

import numpy as np


from rtvcore.scene.radfile import radiance_bin_env
from rtvcore.sky.radmatrix import read_matrix, rgb_to_luminance
from rtvcore.sky.annual import build_sky
from rtvcore.sky.schedule import AnalysisSchedule
from rtvcore.sky.skypatches import sky_patches
from rtvcore.sky.weather import read_epw

REPO = Path(__file__).resolve().parent.parent
DEFAULT_EPW = REPO / "config" / "weather" / "USA_NJ_McGuire.AFB.724096_TMY3.epw"


def run_gendaymtx(epw: Path, mf: int, out: Path, sky_only: bool = True) -> float:
    args = ["gendaymtx", "-m", str(mf), "-of"] + (["-s"] if sky_only else []) + [str(epw)]
    t = time.perf_counter()
    with open(out, "wb") as f:
        subprocess.run(args, stdout=f, stderr=subprocess.DEVNULL, env=radiance_bin_env(), check=True)
    return time.perf_counter() - t


def accuracy(epw: Path, tmp: Path) -> None:
    w = read_epw(epw)
    print(f"accuracy against gendaymtx -s ({epw.name}, hours with DHI > 50 W/m2)")
    print(f"{'MF':>3} {'dew point':>10} {'E_h within 1%':>14} {'E_h median':>11} "
          f"{'patch |dL| median':>18} {'p90':>7} {'ground median':>14}")
    for mf in (1, 2, 4):
        run_gendaymtx(epw, mf, tmp / "g.smx")
        ref = rgb_to_luminance(read_matrix(tmp / "g.smx")).T
        p = sky_patches(mf)
        wt = p.solid_angle[1:] * np.sin(p.altitude[1:])
        ok = w.dhi > 50
        for hours in (3, 1):
            ours = build_sky(w, mf, dew_point_hours=hours, schedule=AnalysisSchedule("all")).patch_luminance
            rel = (ours[ok, 1:] @ wt) / (ref[ok, 1:] @ wt) - 1
            pl = np.abs(ours[ok, 1:] / ref[ok, 1:] - 1)
            g = ours[ok, 0] / ref[ok, 0] - 1
            label = "3 h mean" if hours == 3 else "hourly"
            print(f"{mf:>3} {label:>10} {100 * np.mean(np.abs(rel) < 0.01):>13.1f}% "
                  f"{100 * np.median(rel):>10.3f}% {100 * np.median(pl):>17.3f}% "
                  f"{100 * np.percentile(pl, 90):>6.2f}% {100 * np.median(g):>13.3f}%")


def timing(epw: Path, tmp: Path, runs: int) -> None:
    ref_t, our_t, our_w = [], [], []
    for _ in range(runs):
        ref_t.append(run_gendaymtx(epw, 4, tmp / "g4.smx", sky_only=False))
        t = time.perf_counter()
        sky = build_sky(read_epw(epw), 4, schedule=AnalysisSchedule("all"))
        our_t.append(time.perf_counter() - t)
        sky.write_smx(tmp / "ours.smx", with_sun=True)
        our_w.append(time.perf_counter() - t)
    r, o, ow = statistics.median(ref_t), statistics.median(our_t), statistics.median(our_w)
    print(f"\nannual MF 4 sky, 8760 hours, median of {runs} runs (wall time)")
    print(f"{'gendaymtx -m 4 -of [s]':>24} {'rtvcore build [s]':>18} {'ratio':>6} "
          f"{'build + write .smx [s]':>23} {'ratio':>6}")
    print(f"{r:>24.3f} {o:>18.3f} {o / r:>6.2f} {ow:>23.3f} {ow / r:>6.2f}")
    print("(rtvcore includes reading the EPW with pvlib, NREL SPA, representative suns and the"
          " schedule; gendaymtx reads the EPW itself and uses Radiance's sun.c)")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--epw", type=Path, default=DEFAULT_EPW)
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as d:
        accuracy(args.epw, Path(d))
        timing(args.epw, Path(d), args.runs)


if __name__ == "__main__":
    main()
