"""compliance.csv against honeybee-radiance-postprocess on the study's own honeybee export.

For a finished study folder (``results/<study>``) with one illuminance grid, this copies the
``honeybee/`` export beside a minimal honeybee model (the grid's sensors as 0.61 m squares,
which WELL weights by area), runs honeybee-radiance-postprocess's LEED v4.1 option 1 (its
default ``--shade-transmittance 0.02`` and ``--use-states``), WELL v2 L06 / L01, EN 17037 and
BREEAM Hea 01 (``breeam-4b``: the model gets one room around the grid, honeybee-energy's default
office program, which it reads as BREEAM's office occupied spaces) commands, and prints each
figure beside ours.

honeybee-radiance-postprocess is not a dependency of this project: install it in a venv of its
own and name that venv, e.g.
``python3 -m venv /tmp/hbvenv && /tmp/hbvenv/bin/pip install honeybee-radiance-postprocess
honeybee-energy``, then
``.venv/bin/python benchmarks/bench_honeybee_compliance.py results/office_default --hb-venv /tmp/hbvenv``.
"""

from __future__ import annotations

import argparse
import json
import shutil
import subprocess
import tempfile
from pathlib import Path

import h5py
import numpy as np
import pandas as pd

MODEL_SCRIPT = """
import json, sys
from honeybee.model import Model
from honeybee_radiance.sensorgrid import SensorGrid
from ladybug_geometry.geometry3d import Mesh3D, Point3D
pos, name, side, out = json.load(open(sys.argv[1])), sys.argv[2], float(sys.argv[3]), sys.argv[4]
h = side / 2
verts, faces = [], []
for i, (x, y, z) in enumerate(pos):
    verts += [Point3D(x - h, y - h, z), Point3D(x + h, y - h, z), Point3D(x + h, y + h, z),
              Point3D(x - h, y + h, z)]
    faces.append((4 * i, 4 * i + 1, 4 * i + 2, 4 * i + 3))
grid = SensorGrid.from_mesh3d(name, Mesh3D(verts, faces))
# the room the grid lies in (BREEAM reads the space type from its program; honeybee-energy's
# default office program maps to BREEAM::Office_buildings::Occupied_spaces, ours too)
from honeybee.room import Room
xs, ys, zs = zip(*pos)
room = Room.from_box("room", max(xs) - min(xs) + 2 * h, max(ys) - min(ys) + 2 * h, 3.0,
                     origin=Point3D(min(xs) - h, min(ys) - h, min(zs) - 0.76))
grid.room_identifier = room.identifier
model = Model("study", rooms=[room])
model.properties.radiance.add_sensor_grid(grid)
model.to_hbjson("study", out)
"""


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("study", type=Path, help="results/<study> of a finished run")
    ap.add_argument("--hb-venv", type=Path, required=True,
                    help="a venv with honeybee-radiance-postprocess installed")
    ap.add_argument("--spacing", type=float, default=0.61, help="the grid's spacing [m]")
    ap.add_argument("--record", help="record the table as docs/results/<name>.json")
    args = ap.parse_args()

    from rtvcore.metrics.compliance import EN17037_DAYLIGHT_HOURS, daylight_hours
    from rtvcore.sky.weather import read_weather

    study = json.loads((args.study / "study.json").read_text())
    grid = next(g["name"] for g in study["grids"] if g.get("mode", "illuminance") == "illuminance")
    ours = pd.read_csv(args.study / "compliance.csv").set_index("grid").loc[grid]
    hb = str(args.hb_venv / "bin" / "honeybee-radiance-postprocess")
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        shutil.copytree(args.study / "honeybee", tmp / "results")
        with h5py.File(args.study / "grids" / f"{grid}.h5", "r") as f:
            (tmp / "pos.json").write_text(json.dumps(f["positions"][()].tolist()))
        (tmp / "model.py").write_text(MODEL_SCRIPT)
        subprocess.run([str(args.hb_venv / "bin" / "python"), str(tmp / "model.py"),
                        str(tmp / "pos.json"), grid, str(args.spacing), str(tmp)], check=True)
        w = read_weather(study["weather"]["file"])
        mask = daylight_hours(w.dhi, EN17037_DAYLIGHT_HOURS)
        (tmp / "daylight.csv").write_text("\n".join(str(int(x)) for x in mask) + "\n")

        def run(*cmd):
            subprocess.run([hb, "post-process", *cmd], cwd=tmp, check=True,
                           capture_output=True, text=True)

        run("leed", "daylight-option-one", "results", "-sf", "leed_default")
        run("leed", "daylight-option-one", "results", "--use-states", "-sf", "leed_states")
        run("well", "well-annual-daylight", "results", "daylight.csv", "-sf", "well")
        run("annual-daylight-en17037", "results", "daylight.csv", "-sf", "en17037")
        read = lambda p: json.loads((tmp / p).read_text())
        default, states = read("leed_default/summary.json"), read("leed_states/summary.json")
        # the hours no shade combination fixes (no file: none)
        fails = {k: sum(len(v) for v in read(f"{k}/states_schedule_err.json").values())
                 if (tmp / k / "states_schedule_err.json").is_file() else 0
                 for k in ("leed_default", "leed_states")}
        l06, l01 = read("well/l06_well_summary.json")[0], read("well/l01_well_summary.json")[0]
        en = read("en17037/summary.json")
        run("breeam", "breeam-4b", "results", "-m", "study.hbjson", "-sf", "breeam")
        breeam = read("breeam/program_summary.json")[0]
        breeam_grid = read("breeam/grid_summary.json")
    levels = [(n, en[f"Target Illuminance {t}"]["passes"] and en[f"Minimum Illuminance {m}"]["passes"])
              for n, t, m in (("minimum", 300, 100), ("medium", 500, 300), ("high", 750, 500))]
    en_level = next((n for n, ok in reversed(levels) if ok), "none")
    rows = [
        ("LEED sDA300/50% [%] (states)", states["sda"], ours["sda_300_50"]),
        ("LEED ASE1000,250 [%]", states["ase"], ours["ase_1000_250"]),
        ("LEED failing hours, --use-states", fails["leed_states"],
         ours["lm83_hours_sun_over_2_percent_operated"]),
        ("LEED credits, --use-states", states["credits"], ours["leed_points_if_those_hours_fail"]),
        ("LEED failing hours, default (0.02 multiplier)", fails["leed_default"],
         ours["lm83_hours_sun_over_2_percent_shade_multiplier"]),
        ("LEED credits, default", default["credits"], ours["leed_points_shade_multiplier"]),
        ("WELL L06 sDA300/50% [%]", l06["sda"], ours["well_l06_sda"]),
        ("WELL L06 points", l06["points"], ours["well_l06_points"]),
        ("WELL L01 sDA150/50% [%]", l01["sda"], ours["well_l01_sda_150"]),
        ("WELL L01 complies", l01["comply"], ours["well_l01_complies"]),
        ("EN 17037 daylight provision level", en_level, ours["en17037_level"]),
        ("BREEAM Hea 01 average-illuminance hours (office, 300 lx)",
         next(iter(breeam_grid.values()))["average-illuminance-hours"],
         int(ours["breeam_average_hours"])),
        ("BREEAM Hea 01 minimum-illuminance hours (office, 90 lx)",
         next(iter(breeam_grid.values()))["minimum-illuminance-hours"],
         int(ours["breeam_minimum_hours"])),
        ("BREEAM Hea 01 credits (office)", breeam["credits"], ours["breeam_space_type_credits"]),
    ]
    print(f"\n{args.study.name}, grid {grid}\n")
    print("| figure | honeybee-radiance-postprocess | ours |\n|---|---:|---:|")
    for name, theirs, mine in rows:
        fmt = lambda v: f"{v:.2f}" if isinstance(v, (float, np.floating)) else str(v)
        print(f"| {name} | {fmt(theirs)} | {fmt(mine)} |")
    if args.record:
        from results import record, table
        plain = lambda v: v.item() if hasattr(v, "item") else v       # noqa: E731
        record(args.record, f"Certification tables against honeybee-radiance-postprocess "
               f"({args.study.name})",
               [table(f"grid {grid}", ["figure", "honeybee-radiance-postprocess", "ours"],
                      [[n, plain(t), plain(m)] for n, t, m in rows])],
               f"`compliance.csv` of the study `{args.study.name}` against "
               "honeybee-radiance-postprocess run on the study's own `honeybee/` export.")


if __name__ == "__main__":
    main()
