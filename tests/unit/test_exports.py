"""Hand-off files: hour convention, blinds schedules, compliance table, glare labels, honeybee folder."""

import json
import os
import subprocess
from pathlib import Path

import h5py
import numpy as np
import pandas as pd
import pytest

from rtvcore.outputs.exports import (STATIC, blinds_schedules, compliance_table, hour_table,
                                     write_honeybee)
from rtvcore.outputs.grid_chunks import glare_blinds_columns
from rtvcore.job_plan import grid_at
from rtvcore.scene.points import GridSpec
from rtvcore.metrics.grid import GridComponents, grid_metrics, hourly_illuminance

#: a Python with honeybee-radiance-postprocess installed (optional; the layout is tested anyway)
HB_PYTHON = os.environ.get("RTV_HONEYBEE_PYTHON", "/tmp/hbenv/bin/python")


def test_hour_of_year_is_the_0_based_hour_start():
    t = hour_table([1, 1, 3, 12], [1, 1, 1, 31], [1.0, 24.0, 9.0, 24.0])
    assert t["hour_of_year"].tolist() == [0, 23, 59 * 24 + 8, 8759]


def synthetic(n=40, groups=2, seed=3, last_hour=18):
    """Components for the analysis hours 8-18 (to ``last_hour``) of a year, blinds closing on
    bright beam."""
    rng = np.random.default_rng(seed)
    month = np.repeat(np.arange(1, 13), 24 * np.array([31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31]))
    day = np.concatenate([np.repeat(np.arange(1, d + 1), 24) for d in
                          (31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31)])
    hour = np.tile(np.arange(1, 25), 365).astype(float)
    analysis = (hour >= 9) & (hour <= last_hour)
    a = int(analysis.sum())
    open_ = rng.gamma(2.0, 120.0, (n, groups + 1, a)).astype(np.float32)
    closed = (open_ * 0.1).astype(np.float32)
    beam = np.where(rng.random((n, a)) < 0.15, rng.uniform(500, 20000, (n, a)), 0).astype(np.float32)
    grp = rng.integers(-1, groups, (n, a)).astype(np.int8)
    grp[beam == 0] = -1
    return GridComponents(open_, closed, beam, grp), month, day, hour, analysis


def test_blinds_schedule_rows_per_analysis_hour_and_columns_per_grid():
    c, month, day, hour, analysis = synthetic()
    m = grid_metrics(c)
    t = hour_table(month, day, hour).iloc[np.flatnonzero(analysis)].reset_index(drop=True)
    tabs = blinds_schedules(t, {"a": m.blinds_closed, "b": ~m.blinds_closed}, ["south", "west"])
    assert list(tabs) == ["south", "west"]
    s = tabs["west"]
    assert list(s.columns) == ["month", "day", "hour", "hour_of_year", "a", "b"]
    assert len(s) == 3650 and (s["a"] == "closed").sum() == m.blinds_closed[1].sum() > 0
    assert set(s["a"].unique()) <= {"open", "closed"} and ((s["a"] == "open") == (s["b"] == "closed")).all()
    # states by name: a group's own states, its index per hour
    named = blinds_schedules(t, {"a": np.array([[0, 1, 2] * 1216 + [0, 1], [0, 1] * 1825])},
                             ["south", "west"], [("open", "dim", "dark"), ("open", "closed")])
    assert named["south"]["a"].head(3).tolist() == ["open", "dim", "dark"]


def test_compliance_table_rows_and_en17037_hours():
    c, month, day, hour, analysis = synthetic()
    m = grid_metrics(c)
    hours = np.flatnonzero(analysis)
    day_mask = np.zeros(8760, bool)
    day_mask[hours[:4000 - 800] if len(hours) > 3200 else hours] = True   # 3200 inside
    day_mask[np.flatnonzero(~analysis)[:1180]] = True                     # 1180 outside
    rows = [{"name": "g1", "hours": hours, "operated": m.illuminance, "open": hourly_illuminance(c),
             "ase": m.ase},
            {"name": "g2", "hours": hours, "operated": m.illuminance * 0, "open": hourly_illuminance(c),
             "ase": 0.0}]
    t = compliance_table(rows, day_mask)
    assert t["grid"].tolist() == ["g1", "g2"]
    assert t["sda_300_50"].iloc[0] == pytest.approx(100 * m.sda)
    assert t["sda_300_50"].iloc[1] == 0 and t["leed_space_points"].iloc[1] == 0
    assert t["sda_300_50_blinds_open"].iloc[0] >= t["sda_300_50"].iloc[0]
    assert (t["en17037_daylight_hours"] == 4380).all() and (t["en17037_hours_evaluated"] == 3200).all()
    # study-level LEED columns repeat on every row
    assert t["leed_average_sda"].nunique() == 1
    assert t["leed_average_sda"].iloc[0] == pytest.approx(50 * m.sda)


def test_glare_rows_carry_the_blinds_state_and_the_rule(tmp_path):
    closed = np.array([[0, 1, 1, 0], [1, 0, 0, 0]], bool)
    with h5py.File(tmp_path / "open_office.h5", "w") as f:
        f["hours"] = np.array([8, 9, 10, 11])
        f["blinds_closed"] = closed
    names = ["south", "west"]
    cols = glare_blinds_columns(names, tmp_path / "open_office.h5", np.array([9, 11]))
    assert cols["blinds"] == "open" and cols["rule_grid"] == "open_office"
    assert cols["rule_closed_south"].tolist() == [1, 0] and cols["rule_closed_west"].tolist() == [0, 0]
    with pytest.raises(ValueError):
        glare_blinds_columns(names, tmp_path / "open_office.h5", np.array([7]))
    assert glare_blinds_columns(names, None, np.array([9])) == {"blinds": "open"}
    # the grid file's window_groups attribute names the rows (a view_glare slice has no groups)
    with h5py.File(tmp_path / "named.h5", "w") as f:
        f["hours"] = np.array([8, 9, 10, 11])
        f["blinds_closed"] = closed
        f.attrs["window_groups"] = json.dumps(["s", "w"])
    cols = glare_blinds_columns([], tmp_path / "named.h5", np.array([8]))
    assert cols["rule_closed_s"].tolist() == [0] and cols["rule_closed_w"].tolist() == [1]


def test_view_grid_is_the_grid_under_the_view():
    grids = [GridSpec("a", floor=((0, 0), (1, 0), (1, 1), (0, 1))),
             GridSpec("b", floor=((5, 0), (9, 0), (9, 4), (5, 4))),
             GridSpec("c", floor=((5, 0), (9, 0), (9, 4), (5, 4)), mode="lightfield")]
    assert grid_at(grids, [6, 1, 1.2]) == "b" and grid_at(grids, [20, 1, 1.2]) == "a"
    assert grid_at(grids[2:], [6, 1, 1.2]) is None and grid_at(grids, None) == "a"


def _sum_light_paths(folder: Path, grid: str, groups, states: np.ndarray) -> np.ndarray:
    """Illuminance from the folder's light paths with a (g, a) 0/1 state per group."""
    e = np.load(folder / STATIC / "default" / "total" / f"{grid}.npy").astype(np.float64)
    for k, g in enumerate(groups):
        op = np.load(folder / g / f"0_{g}" / "total" / f"{grid}.npy")
        cl = np.load(folder / g / f"1_{g}" / "total" / f"{grid}.npy")
        e += np.where(states[k][None, :] == 1, cl, op)
    return e


def test_honeybee_folder_layout_and_sums(tmp_path):
    c, month, day, hour, analysis = synthetic()
    m = grid_metrics(c)
    hoys = hour_table(month, day, hour)["hour_of_year"].to_numpy()[analysis]
    groups = ["south", "west"]
    write_honeybee(tmp_path, {"open_office": c}, {"open_office": m.blinds_closed}, hoys, groups)
    info = json.loads((tmp_path / "grids_info.json").read_text())
    assert info[0]["full_id"] == "open_office" and info[0]["count"] == 40
    assert info[0]["light_path"] == [[STATIC], ["south"], ["west"]]
    states = json.loads((tmp_path / "grid_states.json").read_text())
    assert states["open_office"]["west"] == ["0_west", "1_west"]
    suh = np.loadtxt(tmp_path / "sun-up-hours.txt")
    assert len(suh) == 3650 and np.array_equal(suh.astype(int), hoys) and suh[0] == 8.5
    # the light paths add up to the blinds-operated and the blinds-open illuminance
    assert np.allclose(_sum_light_paths(tmp_path, "open_office", groups, m.blinds_closed.astype(int)),
                       m.illuminance, rtol=1e-5, atol=1e-2)
    assert np.allclose(_sum_light_paths(tmp_path, "open_office", groups, np.zeros((2, 3650), int)),
                       hourly_illuminance(c), rtol=1e-5, atol=1e-2)
    ill = np.loadtxt(tmp_path / "open_office.ill")
    assert ill.shape == (40, 3650) and np.allclose(ill, m.illuminance, atol=0.006)
    sched = json.loads((tmp_path / "states_schedule.json").read_text())
    s = np.array(sched["south"]["schedule"])
    assert len(s) == 8760 and s[hoys].sum() == m.blinds_closed[0].sum() and s[~np.isin(
        np.arange(8760), hoys)].sum() == 0
    # direct: the beam, split by the group it enters through, none through a closed shade
    direct = sum(np.load(tmp_path / p / s_ / "direct" / "open_office.npy")
                 for p, s_ in [(STATIC, "default"), ("south", "0_south"), ("west", "0_west")])
    assert np.allclose(direct, c.beam)
    assert not np.load(tmp_path / "west" / "1_west" / "direct" / "open_office.npy").any()


HB_SCRIPT = """
import json, sys
import numpy as np
from honeybee_radiance_postprocess.results.annual_daylight import AnnualDaylight
from honeybee_radiance_postprocess.dynamic import DynamicSchedule
folder, hoys = sys.argv[1], json.loads(sys.argv[2])
sch = [0] * 8760
for h in hoys:
    sch[h] = 1
r = AnnualDaylight(folder, schedule=sch)
states = DynamicSchedule.from_json(folder + '/states_schedule.json')
op, _ = r.spatial_daylight_autonomy(states=states)
da, _ = r.daylight_autonomy(states=states)
opn, _ = r.spatial_daylight_autonomy()
ase, hrs, _ = r.annual_sunlight_exposure()
print(json.dumps({"sda": float(op[0]), "sda_open": float(opn[0]), "da": list(map(float, da[0])),
                  "ase_hours": list(map(int, hrs[0]))}))
"""


@pytest.mark.slow
def test_honeybee_radiance_postprocess_reads_our_folder_and_agrees(tmp_path):
    """Opt-in (-m slow): needs a Python with honeybee-radiance-postprocess (it pins numpy and
    pulls cupy, so it stays out of the test venv), at $RTV_HONEYBEE_PYTHON."""
    if not Path(HB_PYTHON).is_file():
        pytest.fail(f"no Python with honeybee-radiance-postprocess at {HB_PYTHON}: make a venv "
                    "with it and set RTV_HONEYBEE_PYTHON")
    c, month, day, hour, analysis = synthetic()
    m = grid_metrics(c)
    hoys = hour_table(month, day, hour)["hour_of_year"].to_numpy()[analysis]
    write_honeybee(tmp_path, {"open_office": c}, {"open_office": m.blinds_closed}, hoys,
                   ["south", "west"])
    out = subprocess.run([HB_PYTHON, "-c", HB_SCRIPT, str(tmp_path), json.dumps(hoys.tolist())],
                         capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr[-2000:]
    r = json.loads(out.stdout.strip().splitlines()[-1])
    assert np.allclose(r["da"], 100 * m.da300, atol=1e-9)
    assert r["sda"] == pytest.approx(m.sda)
    open_da = (hourly_illuminance(c) >= 300).mean(axis=1)
    assert r["sda_open"] == pytest.approx(float((open_da >= 0.5).mean()))
    # honeybee counts direct > 1000 lx (strict), rtvcore >= 1000 lx: equal off the boundary
    assert np.array_equal(r["ase_hours"], m.ase_hours)


def test_groups_in_view_of_the_office(office_scene):
    from rtvcore.outputs.exports import groups_in_view
    mods = [["glass_south"], ["glass_west"]]
    # south desk looking at the south window: the south group only
    assert groups_in_view(office_scene, mods, [3.3, 1.2, 1.2], [0, -1, 0]).tolist() == [True, False]
    # west desk looking at the west window: the west group (the south glazing is behind x = 1.2 too
    # for x < 1.2 only, seen at a grazing angle)
    assert groups_in_view(office_scene, mods, [1.2, 4.0, 1.2], [-1, 0, 0])[1]
    # looking north from the middle of the room: the north half of the west window is at the edge
    # of the 180-degree view, the south window behind
    assert groups_in_view(office_scene, mods, [6.0, 4.0, 1.2], [0, 1, 0]).tolist() == [False, True]
    # north of the room looking south: the windows are in front, behind the opaque north wall
    assert groups_in_view(office_scene, mods, [6.0, 9.0, 1.2], [0, -1, 0]).tolist() == [False, False]
    assert groups_in_view(office_scene, mods, [6.0, 7.5, 1.2], [0, -1, 0]).tolist() == [True, True]


def test_segments_blocked_by_an_opaque_triangle():
    from rtvcore.outputs.exports import _segments_blocked
    wall = np.array([[[1, -1, -1], [1, 1, -1], [1, 0, 2]]], float)
    blocked = _segments_blocked(np.zeros(3), np.array([[2, 0, 0], [0.5, 0, 0], [2, 5, 0]], float), wall)
    assert blocked.tolist() == [True, False, False]


def test_glare_rule_closes_the_groups_a_view_sees_above_dgp_040_strictly():
    from rtvcore.outputs.exports import glare_rule_schedule
    hoys = np.array([8, 9, 10, 11])
    t = pd.DataFrame({"month": 1, "day": 1, "hour": [9, 10, 11, 12, 9, 10, 11, 12],
                      "direction": ["a"] * 4 + ["b"] * 4,
                      "dgp": [0.40, 0.4001, 0.2, np.nan, 0.5, 0.1, 0.1, 0.1]})
    sees = {("v", "a"): np.array([True, False]), ("v", "b"): np.array([False, True])}
    closed = glare_rule_schedule({"v": t}, sees, hoys, 2)
    assert closed.tolist() == [[False, True, False, False], [True, False, False, False]]


def _write_chunks(folder: Path, c: GridComponents, size: int, groups) -> list[Path]:
    """``c`` as chunk files of ``size`` points, as rtv grid-chunk writes them (uncompressed)."""
    from rtvcore.outputs.grid_chunks import GRID_SCHEMA, GRID_VERSION
    from rtvcore.h5store import atomic_h5
    paths = []
    for k, a in enumerate(range(0, len(c.beam), size)):
        b = min(len(c.beam), a + size)
        p = folder / f"chunk_{k}.h5"
        with atomic_h5(p, GRID_SCHEMA, GRID_VERSION, {"start": a, "stop": b, "chunk": k,
                                                      "window_groups": json.dumps(groups)}) as f:
            for name in ("open", "beam", "beam_group"):
                f[name] = getattr(c, name)[a:b]
            f["closed"] = c.closed[:, a:b]        # (states, points, groups + 1, hours)
        paths.append(p)
    return paths[::-1]          # any order: they are put in point order


def test_a_grid_read_chunk_by_chunk_gives_the_whole_grid_files_and_stays_out_of_core(tmp_path):
    """The hand-off of a many-point grid holds one chunk at a time (Python's traced allocations,
    numpy's included, peak far below the grid's components) and writes the same bytes as from
    the whole grid in memory; the blinds rule and compliance numbers are the whole grid's."""
    import tracemalloc
    from rtvcore.outputs.exports import GridCompliance, HoneybeeFolder, compliance_rows
    from rtvcore.metrics.grid import blinds_state
    from rtvcore.outputs.grid_chunks import GridChunks
    groups = ["south", "west"]
    c, month, day, hour, analysis = synthetic(n=2400, last_hour=10)
    hoys = hour_table(month, day, hour)["hour_of_year"].to_numpy()[analysis]
    whole = sum(getattr(c, k).nbytes for k in ("open", "closed", "beam", "beam_group"))
    chunks = GridChunks(_write_chunks(tmp_path / "chunks", c, 200, groups))
    assert chunks.n == 2400 and chunks.bounds[0].tolist() == [0, 200] and len(chunks.paths) == 12
    m = grid_metrics(c)
    day_mask = np.zeros(8760, dtype=bool)
    day_mask[hoys[::2]] = True
    tracemalloc.start()
    closed = chunks.blinds_closed()
    comp = GridCompliance("g", hoys, day_mask)

    def each():
        for a, b, part in chunks:
            e = hourly_illuminance(part, closed)
            comp.add(e, hourly_illuminance(part), part.beam)
            yield a, b, part, e

    hb = HoneybeeFolder(tmp_path / "hb_chunks", hoys, groups)
    hb.write_grid("g", each(), chunks.n, closed)
    hb.finish()
    rows = compliance_rows([(comp, comp.ase())], day_mask)
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    assert peak < 0.4 * whole, (peak, whole)    # the whole grid at once: more than 1.0
    assert np.array_equal(closed, blinds_state(c.beam, c.beam_group, 2))
    assert np.array_equal(closed, m.blinds_closed)
    write_honeybee(tmp_path / "hb_whole", {"g": c}, {"g": m.blinds_closed}, hoys, groups)
    files = sorted(p.relative_to(tmp_path / "hb_whole") for p in (tmp_path / "hb_whole").rglob("*")
                   if p.is_file())
    assert len(files) == 16
    for f in files:
        assert (tmp_path / "hb_chunks" / f).read_bytes() == (tmp_path / "hb_whole" / f).read_bytes(), f
    ref = compliance_table([{"name": "g", "hours": hoys, "operated": m.illuminance,
                             "open": hourly_illuminance(c), "ase": m.ase}], day_mask)
    pd.testing.assert_frame_equal(rows, ref)
    assert comp.ase() == m.ase


def test_columns_csv_is_the_text_pandas_writes(tmp_path):
    import pandas as pd

    from rtvcore.h5store import write_columns_csv_atomic, write_csv_atomic
    cols = {"month": np.array([1, 2, 12]), "hour": np.array([9.0, 12.5, 17.25]),
            "direction": np.array(["south", 'a "b", c', "line\nbreak"]),
            "ev": np.array([1234.56789, np.nan, -0.00004]), "flag": np.array([True, False, True]),
            "blinds": "operated", "big": np.array([1e20, np.inf, 0.0], dtype=np.float32)}
    write_columns_csv_atomic(cols, tmp_path / "ours.csv")
    write_csv_atomic(pd.DataFrame(cols), tmp_path / "pandas.csv")
    assert (tmp_path / "ours.csv").read_bytes() == (tmp_path / "pandas.csv").read_bytes()
