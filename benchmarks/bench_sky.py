"""Annual sky: rtvcore against Radiance gendaymtx, accuracy and time, side by side.

Usage: python benchmarks/bench_sky.py [--runs 5] [--epw FILE] [--record sky]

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


#: the accuracy table's columns (the printed ones, with their units)
ACCURACY_COLUMNS = ["MF", "dew point", "E_h within 1% [% of hours]", "E_h median [%]",
                    "patch abs(dL) median [%]", "p90 [%]", "ground median [%]"]
#: the timing table's columns
TIMING_COLUMNS = ["gendaymtx -m 4 -of [s]", "rtvcore build [s]", "ratio",
                  "build + write .smx [s]", "ratio with write"]


def accuracy(epw: Path, tmp: Path) -> list[list]:
    """Agreement with ``gendaymtx -s`` per MF and dew-point averaging, printed row by row.

    Returns
    -------
    rows of :data:`ACCURACY_COLUMNS`
    """
    w = read_epw(epw)
    print(accuracy_title(epw))
    print(f"{'MF':>3} {'dew point':>10} {'E_h within 1%':>14} {'E_h median':>11} "
          f"{'patch |dL| median':>18} {'p90':>7} {'ground median':>14}")
    rows = []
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
            rows.append([mf, label, 100 * np.mean(np.abs(rel) < 0.01), 100 * np.median(rel),
                         100 * np.median(pl), 100 * np.percentile(pl, 90), 100 * np.median(g)])
            print(_accuracy_line(rows[-1]))
    return rows


def accuracy_title(epw: Path) -> str:
    return f"accuracy against gendaymtx -s ({epw.name}, hours with DHI > 50 W/m2)"


def _accuracy_line(row: list) -> str:
    mf, label, within, med, pl, p90, g = row
    return (f"{mf:>3} {label:>10} {within:>13.1f}% {med:>10.3f}% {pl:>17.3f}% {p90:>6.2f}% "
            f"{g:>13.3f}%")


def timing(epw: Path, tmp: Path, runs: int) -> list[list]:
    """Median wall times of an annual MF 4 sky, ours against ``gendaymtx``, printed.

    Returns
    -------
    one row of :data:`TIMING_COLUMNS`
    """
    ref_t, our_t, our_w = [], [], []
    for _ in range(runs):
        ref_t.append(run_gendaymtx(epw, 4, tmp / "g4.smx", sky_only=False))
        t = time.perf_counter()
        sky = build_sky(read_epw(epw), 4, schedule=AnalysisSchedule("all"))
        our_t.append(time.perf_counter() - t)
        sky.write_smx(tmp / "ours.smx", with_sun=True)
        our_w.append(time.perf_counter() - t)
    r, o, ow = statistics.median(ref_t), statistics.median(our_t), statistics.median(our_w)
    rows = [[r, o, o / r, ow, ow / r]]
    print(f"\n{timing_title(runs)}")
    print(f"{'gendaymtx -m 4 -of [s]':>24} {'rtvcore build [s]':>18} {'ratio':>6} "
          f"{'build + write .smx [s]':>23} {'ratio':>6}")
    print("{:>24.3f} {:>18.3f} {:>6.2f} {:>23.3f} {:>6.2f}".format(*rows[0]))
    print("(rtvcore includes reading the EPW with pvlib, NREL SPA, representative suns and the"
          " schedule; gendaymtx reads the EPW itself and uses Radiance's sun.c)")
    return rows


def timing_title(runs: int) -> str:
    return f"annual MF 4 sky, 8760 hours, median of {runs} runs (wall time)"


def default_notes(epw: Path, runs: int) -> str:
    """What the recorded tables compare (from the module's docstring)."""
    return (f"Our annual sky (`build_sky`) against Radiance's `gendaymtx -s` on `{epw.name}`: "
            "horizontal illuminance and patch luminances for MF 1, 2 and 4 in the hours with DHI "
            "> 50 W/m2, with the dew point averaged over 3 hours as gendaymtx does and hourly; "
            f"then the median wall time of {runs} runs of an annual MF 4 sky (`gendaymtx -m 4 "
            "-of` against `build_sky`, alone and with writing the .smx), ours including reading "
            "the EPW, the solar positions, the representative suns and the schedule.")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--epw", type=Path, default=DEFAULT_EPW)
    from results import record_arguments
    record_arguments(ap)
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as d:
        acc = accuracy(args.epw, Path(d))
        tim = timing(args.epw, Path(d), args.runs)
    if args.record:
        from results import record, table
        record(args.record, "Annual skies against gendaymtx",
               [table(accuracy_title(args.epw), ACCURACY_COLUMNS, acc),
                table(timing_title(args.runs), TIMING_COLUMNS, tim)],
               args.notes or default_notes(args.epw, args.runs))


if __name__ == "__main__":
    main()
