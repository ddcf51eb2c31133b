"""CPU time of a sky lightfield point (``sample_sky``) with ``sky_portals`` off and on.

Usage: python benchmarks/bench_sky_portals_lightfield.py VIEW RUNS

VIEW: a view point of the default study (0, 1, 2, ...) or, negative, a point of the side-lit
box room (``rtvcore.validation.box_room``: -1 near the window, -2 deep).
Default preset; off and on alternate, RUNS seeds each; printed: median CPU time, directions,
rays, and the vertical illuminance Ev (+Y, +X, -Y, -X) under a CIE overcast sky from the
lightfield (Voronoi solid angles) with its spread over the seeds.
"""
import dataclasses
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from default_study import DefaultStudy
from bench_lightfield_point import DIRECTIONS
from bench_engine import overcast_vector

from rtvcore.validation.box_room import BOX_POINTS, BOX_ROOM
from rtvcore.engine import make_engine
from rtvcore.settings.jobs import engine_settings, lightfield_settings
from rtvcore.sampling.samplers import sample_sky
from rtvcore.sampling.lightfield import voronoi_solid_angles
from rtvcore.scene.model import compile_scene
st = DefaultStudy(); cfg = st.cfg
view = int(sys.argv[1]); runs = int(sys.argv[2])
if view < 0:
    tmp = Path(tempfile.mkdtemp()); (tmp / "box.rad").write_text(BOX_ROOM)
    scene, p = compile_scene([str(tmp / "box.rad")]), np.array(BOX_POINTS[-view - 1])
else:
    scene, p = st.scene, st.views.positions[view]
es = engine_settings(cfg); ls = lightfield_settings(cfg)
sky = overcast_vector(es.mf)
dirs = np.array(DIRECTIONS, dtype=float)
res = {False: [], True: []}
for run in range(runs):
    for portals in (False, True):
        eng = make_engine("embree", scene, dataclasses.replace(es, sky_portals="on" if portals else "off"))
        l2 = dataclasses.replace(ls, sky=dataclasses.replace(ls.sky, seed=ls.sky.seed + run))
        c = time.process_time()
        s = sample_sky(eng, p, l2)
        c = time.process_time() - c
        om = voronoi_solid_angles(s.directions)
        L = np.asarray(s.coefficients @ sky).ravel()
        ev = np.array([(L * np.maximum(0, s.directions @ n) * om).sum() for n in dirs])
        res[portals].append((c, len(s.directions), s.rays, ev))
for portals, r in res.items():
    ev = np.array([x[3] for x in r])
    print(f"view {view} portals {portals}: CPU median {statistics.median(x[0] for x in r):.2f} s "
          f"({', '.join(f'{x[0]:.2f}' for x in r)}), directions {statistics.median(x[1] for x in r):.0f}, "
          f"rays {statistics.median(x[2] for x in r):.0f}, Ev mean {np.round(ev.mean(0), 3)}, "
          f"Ev rel sd across seeds {np.round(100 * ev.std(0, ddof=1) / ev.mean(0), 2)} %")
