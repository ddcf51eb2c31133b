"""Sky daylight coefficients for the default grid: Embree engine against rcontrib at equal noise.

Usage: python benchmarks/bench_engine.py [--runs 3] [--samples 1024] [--bounces 3] [--mf 4]
       [--scene office|box] [--portals] [--record engine]

Both engines compute illuminance coefficients (MF sky + ground) for the 212
points of the default study (``--scene box``: the genbox-style 5 x 10 x 3 m side-lit room of
``rtvcore.validation.box_room``, its 0.61 m floor grid 0.3 m from the walls, 105 points;
the issue's references use ``--bounces 5`` there).  Noise is the mean absolute relative difference
of the illuminance under a CIE overcast sky from the same engine's own
reference with 16x the samples (so a small bias between the two renderers does
not count as noise).  rcontrib runs at ``--samples``; the Embree engine at a
ladder of sample counts around it, and its time at rcontrib's noise is
interpolated on that ladder (log time against log noise).  Times are medians of
``--runs`` runs with different seeds.  The last table compares the Embree
engine with the bare embreex intersection of the same number of rays (the
shading overhead).  Times are CPU times (this process's and its children's: rcontrib runs
as a child on one core), so a busy machine changes them less than wall times.

``--portals``: a second Embree ladder with ``EngineSettings.sky_portals`` (next-event
estimates of the sky through the glazing), from samples / 64 up (its noise is lower), its
noise against its own 16x reference; also the time each ladder needs for 1 % noise.
"""

from __future__ import annotations

import argparse
import dataclasses
import resource
import statistics
import tempfile
from pathlib import Path

import numpy as np


from default_study import DefaultStudy

from rtvcore.engine import EngineSettings, make_engine
from rtvcore.sky.skypatches import sky_patches


def overcast_vector(mf: int) -> np.ndarray:
    """CIE overcast patch luminances (zenith 1) with a 20 % ground, (p,)."""
    p = sky_patches(mf)
    v = (1 + 2 * np.sin(p.altitude)) / 3
    v[0] = 0.2 * 7 / 9
    return v


def cpu_time() -> float:
    """CPU time [s] of this process and its finished children (user + system)."""
    return sum(r.ru_utime + r.ru_stime for r in (resource.getrusage(resource.RUSAGE_SELF),
                                                 resource.getrusage(resource.RUSAGE_CHILDREN)))


def run_once(name, scene, cfg, pos, nrm, settings, ref):
    """CPU time [s], noise and rays traced (Embree; 0 for rcontrib) of one run."""
    eng = make_engine(name, scene, settings, rad_files=cfg["scene"]["files"])
    t = cpu_time()
    c = eng.sensor_sky_coefficients(pos, nrm)
    t = cpu_time() - t
    rays = eng.rays_traced if name == "embree" else 0  # rcontrib counts its input rays only
    return t, np.mean(np.abs(c @ ref[1] / ref[0] - 1)), rays


def time_at_noise(points, noise: float) -> tuple[float, bool]:
    """The time at ``noise`` on a ladder of (time, noise, ...) points: log time against log
    noise, interpolated, or extrapolated along the line through the two nearest ends; and
    whether it was inside the ladder."""
    ln = np.log([p[1] for p in points])
    lt = np.log([p[0] for p in points])
    order = np.argsort(ln)
    ln, lt = ln[order], lt[order]
    x = np.log(noise)
    if ln[0] <= x <= ln[-1]:
        return float(np.exp(np.interp(x, ln, lt))), True
    i = (0, 1) if x < ln[0] else (-2, -1)
    slope = (lt[i[1]] - lt[i[0]]) / (ln[i[1]] - ln[i[0]])
    return float(np.exp(lt[i[0]] + slope * (x - ln[i[0]]))), False


#: the runs' table: the printed columns, noise in %, rays and Mrays/s empty for rcontrib
RUN_COLUMNS = ["engine", "samples", "CPU [s]", "rays", "Mrays/s", "noise [%]", "time x noise^2"]
#: each ladder at rcontrib's noise (and at 1 % noise)
EQUAL_COLUMNS = ["ladder", "rcontrib noise [%]", "rcontrib CPU [s]", "CPU at rcontrib's noise [s]",
                 "how", "x faster at equal noise", "x at equal samples", "CPU for 1 % noise [s]",
                 "how (1 %)"]
#: the shading overhead
BARE_COLUMNS = ["rays", "bare intersection CPU [s]", "engine total CPU [s]",
                "shading overhead [x intersection]"]


def run_row(name: str, samples: int, t: float, noise: float, rays: int) -> list:
    """A row of :data:`RUN_COLUMNS` from a run's median (CPU s, noise, rays)."""
    return [name, samples, t, rays or None, rays / t / 1e6 if rays else None, 100 * noise,
            t * (100 * noise) ** 2]


def _run_line(row: list) -> str:
    name, k, t, rays, rate, nz, tn2 = row
    rate = f"{rate:8.2f}" if rays else f"{'-':>8}"
    return f"{name:>10} {k:>8} {t:>9.3f} {rays if rays else '-':>9} {rate} {nz:>6.2f}% {tn2:>15.1f}"


def _how(inside: bool) -> str:
    return "interpolated" if inside else "extrapolated"


def _equal_line(row: list) -> str:
    name, nz, t_rc, t_equal, how, x_noise, x_samples, t_one, how_one = row
    return (f"{name}: at rcontrib's noise ({nz:.2f} %): rcontrib {t_rc:.3f} s, {t_equal:.3f} s "
            f"({how}): {x_noise:.2f}x faster at equal noise; {x_samples:.2f}x at equal samples; "
            f"1 % noise in {t_one:.3f} s ({how_one})")


def default_notes(args, n_points: int) -> str:
    """What the recorded tables compare (from the module's docstring)."""
    scene = ("the default office's grid" if args.scene == "office" else
             "the side-lit box room of `rtvcore.validation.box_room` (0.61 m floor grid)")
    return (f"Sky daylight coefficients (MF {args.mf} sky + ground) of {n_points} points of "
            f"{scene}, {args.bounces} bounces: our Embree engine on a ladder of sample counts "
            f"against `rcontrib` at {args.samples} samples. Noise: mean absolute relative "
            "difference of the illuminance under a CIE overcast sky from the same engine's own "
            f"reference at {16 * args.samples} samples; ours interpolated to rcontrib's noise "
            f"(log time against log noise); CPU times, medians of {args.runs} interleaved runs"
            + (", a second Embree ladder with `sky_portals` on" if args.portals else "") + ".")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--samples", type=int, default=1024)
    ap.add_argument("--bounces", type=int, default=3)
    ap.add_argument("--mf", type=int, default=4)
    ap.add_argument("--scene", choices=("office", "box"), default="office")
    ap.add_argument("--portals", action="store_true",
                    help="also an Embree ladder with sky_portals (portal estimates of the sky)")
    from results import record_arguments
    record_arguments(ap)
    args = ap.parse_args()
    study = DefaultStudy()
    cfg = study.cfg
    if args.scene == "box":
        from rtvcore.validation.box_room import BOX_ROOM
        from rtvcore.scene.points import floor_grid
        from rtvcore.scene.model import compile_scene
        tmp = tempfile.TemporaryDirectory()
        path = Path(tmp.name) / "box.rad"
        path.write_text(BOX_ROOM)
        cfg["scene"]["files"] = [str(path)]
        scene = compile_scene([str(path)])
        pos = floor_grid([[0, 0], [5, 0], [5, 10], [0, 10]], 0.61, 0.76, 0.0, 0.3)
        nrm = np.tile([0, 0, 1.0], (len(pos), 1))
    else:
        scene, grid = study.scene, study.grid
        pos, nrm = grid.positions, grid.normals
    sky = overcast_vector(args.mf)

    def settings(samples, seed=1, portals=False):
        return EngineSettings(mf=args.mf, sensor_samples=samples, bounces=args.bounces, seed=seed,
                              sky_portals="on" if portals else "off")

    # "portals": the Embree engine with sky_portals (make_engine's name is "embree")
    engines = ("embree", "radiance") + (("portals",) if args.portals else ())
    engine_of = {"embree": "embree", "radiance": "radiance", "portals": "embree"}
    refs = {}
    for name in engines:
        eng = make_engine(engine_of[name], scene, settings(16 * args.samples, seed=77,
                                                           portals=name == "portals"),
                          rad_files=cfg["scene"]["files"])
        refs[name] = (eng.sensor_sky_coefficients(pos, nrm) @ sky, sky)
    bias = np.mean(refs["embree"][0] / refs["radiance"][0] - 1)
    ladder = [args.samples // 4, args.samples // 2, args.samples, 2 * args.samples]
    ladders = {"embree": ladder}
    if args.portals:
        ladders["portals"] = [max(1, args.samples // f) for f in (64, 32, 16, 8, 4, 2)] + [args.samples]
    cases = [("radiance", args.samples)] + [(name, k) for name, lad in ladders.items() for k in lad]
    runs = {case: [] for case in cases}
    for run in range(args.runs):   # interleaved, so a busy spell of the machine hits all
        for name, k in cases:
            runs[(name, k)].append(run_once(engine_of[name], scene, cfg, pos, nrm,
                                            settings(k, seed=1 + run, portals=name == "portals"),
                                            refs[name]))
    med = {case: (statistics.median(r[0] for r in rs), statistics.median(r[1] for r in rs), rs[0][2])
           for case, rs in runs.items()}
    rc = med[("radiance", args.samples)]
    emb = {k: med[("embree", k)] for k in ladder}

    title = (f"sky coefficients, {len(pos)} points, MF {args.mf}, {args.bounces} bounces, median "
             f"of {args.runs} runs; noise against the engine's own {16 * args.samples}-sample "
             f"reference (Embree reference / Radiance reference: {100 * bias:+.2f} % mean)")
    print(title)
    if args.portals:
        pb = np.mean(refs["portals"][0] / refs["embree"][0] - 1)
        print(f"(reference with portals / without: {100 * pb:+.2f} % mean, "
              f"{100 * np.mean(np.abs(refs['portals'][0] / refs['embree'][0] - 1)):.2f} % mean |.|)")
    print(f"{'engine':>10} {'samples':>8} {'CPU [s]':>9} {'rays':>9} {'Mrays/s':>8} {'noise':>7} "
          f"{'time x noise^2':>15}")
    runs_rows = [run_row("rcontrib", args.samples, *rc)] + [
        run_row(name, k, *med[(name, k)]) for name, lad in ladders.items() for k in lad]
    for row in runs_rows:
        print(_run_line(row))
    print()
    equal_rows = []
    for name, lad in ladders.items():
        t_equal, inside = time_at_noise([med[(name, k)] for k in lad], rc[1])
        t_one, one_inside = time_at_noise([med[(name, k)] for k in lad], 0.01)
        equal_rows.append([name, 100 * rc[1], rc[0], t_equal, _how(inside), rc[0] / t_equal,
                           rc[0] / med[(name, args.samples)][0], t_one, _how(one_inside)])
        print(_equal_line(equal_rows[-1]))

    # what sky_portals "auto" (the default) picks for this grid, seed by seed
    from rtvcore.engine.portals import choose_portals
    picks = [choose_portals(make_engine("embree", scene, dataclasses.replace(
        settings(args.samples, seed=1 + run), sky_portals="auto")), pos, nrm) for run in range(args.runs)]
    pick_rows = [[1 + run, "on" if on else "off", g] for run, (on, g) in enumerate(picks)]
    print(f"sky_portals auto (pilot, {args.runs} seeds): "
          + ", ".join(f"{on} (gain {g:.2f})" for _, on, g in pick_rows) + "\n")

    # bare intersection of the same number of rays from the same points
    eng = make_engine("embree", scene, settings(args.samples))
    t_engine, _, n = emb[args.samples]
    rng = np.random.default_rng(0)
    o = np.repeat(pos, n // len(pos) + 1, axis=0)[:n]
    d = rng.normal(size=(n, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    o32, d32 = scene.to_local(o).astype(np.float32), d.astype(np.float32)
    step = eng.settings.batch_paths
    bare = []
    for _ in range(args.runs):
        t = cpu_time()
        for a in range(0, n, step):
            eng._embree.run(o32[a:a + step], d32[a:a + step], output=1)
        bare.append(cpu_time() - t)
    b = statistics.median(bare)
    bare_rows = [[n, b, t_engine, (t_engine - b) / b]]
    print("bare embreex intersection of the same {} rays: {:.3f} s; engine total {:.3f} s; "
          "shading overhead {:.2f}x the intersection time".format(*bare_rows[0]))
    if args.record:
        from results import record, table
        record(args.record, f"Sky daylight coefficients: Embree engine against rcontrib at equal "
               f"noise ({args.scene})",
               [table(title, RUN_COLUMNS, runs_rows),
                table("at rcontrib's noise", EQUAL_COLUMNS, equal_rows),
                table(f"sky_portals auto (pilot, {args.runs} seeds)", ["seed", "portals", "gain"],
                      pick_rows),
                table("bare embreex intersection of the same rays", BARE_COLUMNS, bare_rows)],
               args.notes or default_notes(args, len(pos)))


if __name__ == "__main__":
    main()
