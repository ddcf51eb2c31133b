"""The honeybee ``.ill`` text of one grid chunk: ``fixed_point_text`` against ``np.savetxt``.

Usage: python benchmarks/bench_fixed_text.py [--points 1270] [--runs 3]

Hourly illuminance-like values (float32 sums in float64, 0-30 klx) of ``--points`` x 3650
hours, written as "%.2f" text both ways, interleaved; prints the medians of CPU time, the
ratio and whether the bytes are equal.
"""

from __future__ import annotations

import argparse
import io
import statistics
import time

import numpy as np

from rtvcore.outputs.fixed_text import fixed_point_text


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--points", type=int, default=1270)
    ap.add_argument("--runs", type=int, default=3)
    args = ap.parse_args()
    rng = np.random.default_rng(0)
    a = (rng.random((args.points, 3650), dtype=np.float32) * 3e4).astype(np.float64)
    a[rng.random(a.shape) < 0.4] = 0.0            # night-like zeros, as a grid's hours have
    ours, ref, same = [], [], True
    for _ in range(args.runs):
        t = time.process_time()
        b1 = fixed_point_text(a, 2, " ")
        ours.append(time.process_time() - t)
        t = time.process_time()
        f = io.BytesIO()
        np.savetxt(f, a, fmt="%.2f", delimiter=" ")
        ref.append(time.process_time() - t)
        same &= b1 == f.getvalue()
    o, r = statistics.median(ours), statistics.median(ref)
    print(f"{args.points} points x 3650 hours, medians of {args.runs} (CPU s)")
    print(f"{'np.savetxt':>16} {r:7.3f}")
    print(f"{'fixed_point_text':>16} {o:7.3f}   ratio {o / r:.2f} (x{r / o:.1f} faster), bytes equal: {same}")


if __name__ == "__main__":
    main()
