"""Hand-off files: compliance.csv, hourly blinds schedules, a honeybee-radiance results folder.

Every column is documented in ``docs/outputs.md``.  Conventions:

- ``hour_of_year``: 0-based index of the hour in the 8760-hour year (EPW row
  order, 29 February dropped): the row whose hour *ending* is ``hour``
  (1..24, local standard time) on ``month``/``day`` has
  ``hour_of_year = 24 (day_of_year - 1) + hour - 1``, the honeybee / ladybug
  "hoy" of the hour's start; honeybee's ``sun-up-hours.txt`` holds the
  mid-hour ``hour_of_year + 0.5``.
- blinds: each group's state by its rule (``window_groups[].rule``), by name in
  ``blinds/<group>.csv`` (``open``, ``closed`` or the group's ``states``), by index
  elsewhere (0 open, 1.. the states; a state is the group's glazing behind a diffusing
  shade, LM-83's closed 5 % shade by default).

The honeybee folder (``results/<study>/honeybee/``) has the layout that
honeybee-radiance-postprocess's ``Results`` / ``AnnualDaylight`` read::

    grids_info.json           [{"name", "identifier", "full_id", "count", "light_path"}]
    grid_states.json          {grid: {group: ["0_<group>", "1_<group>", ...]}}  (0 open, 1.. states)
    sun-up-hours.txt          one mid-hour hoy per column of the matrices (the analysis hours)
    study_info.json           {"timestep": 1, "study_hours": [0..8759]}
    states_schedule.json      the LM-83 blinds rule as a DynamicSchedule (per group, 8760 states)
    __static_apertures__/default/{total,direct}/<grid>.npy   light through no window group
    <group>/<state>/{total,direct}/<grid>.npy                 light through the group in each state
    <grid>.ill                text matrix of the blinds-operated total, rows = sensors,
                              columns = the hours of sun-up-hours.txt (legacy honeybee layout)

``total`` is illuminance [lx] (sky, reflected sun and beam); ``direct`` is the
zero-bounce beam (ASE's "direct sunlight"), zero through a closed shade.  The
sum over light paths with the states of ``states_schedule.json`` is the
blinds-operated illuminance of ``grids/<grid>.h5``; with every group in state
0 it is the blinds-open illuminance.
"""

from __future__ import annotations

import json
from pathlib import Path

import h5py
import numpy as np
import pandas as pd

from rtvcore.metrics.compliance import (LEED_SPACE_SDA,
                                        WELL_L01_LUX, breeam_grid_credits, breeam_grid_hours,
                                        breeam_space_type_credits, breeam_thresholds,
                                        en17037_counts, en17037_level_from_counts,
                                        leed_ase_justification, leed_option_one, leed_sda_points,
                                        well_l01_complies, well_l06_points)
from rtvcore.metrics.grid import (ASE_HOURS, ASE_LUX, BLINDS_FRACTION, GridComponents,
                                  hourly_illuminance, sda_share, spatial_daylight_autonomy)
from rtvcore.h5store import atomic_path, write_text_atomic
from rtvcore.outputs.fixed_text import fixed_point_text

STATIC = "__static_apertures__"
#: a grid's BREEAM Hea 01 space type unless ``grids[].breeam_space_type`` says otherwise
DEFAULT_BREEAM_SPACE_TYPE = "office/occupied_spaces"


def hour_table(month, day, hour) -> pd.DataFrame:
    """month, day, hour (ending, 1..24) and 0-based hour_of_year of hours of the 8760-hour year."""
    from rtvcore.sky.schedule import day_of_year
    month = np.asarray(month, dtype=int)
    day = np.asarray(day, dtype=int)
    hour = np.asarray(hour, dtype=np.float64).round().astype(int)
    hoy = 24 * (day_of_year(month, day) - 1) + hour - 1
    return pd.DataFrame({"month": month, "day": day, "hour": hour, "hour_of_year": hoy})


def blinds_schedules(hours: pd.DataFrame, states: dict[str, np.ndarray],
                     groups: list[str], state_names: list[tuple[str, ...]] | None = None
                     ) -> dict[str, pd.DataFrame]:
    """One table per window group: the analysis hours and the group's state per grid.

    Parameters
    ----------
    hours : DataFrame of the analysis hours (:func:`hour_table`), a rows
    states : dict grid -> (g, a) int, the state index per group and hour (its rule; a bool
        array: closed is state 1)
    groups : list of g group names (config order)
    state_names : per group its state names by index (default: open, closed)

    Returns
    -------
    dict group -> DataFrame with ``month, day, hour, hour_of_year`` and one column per grid
    holding the state's name
    """
    out = {}
    for k, name in enumerate(groups):
        names = np.array(state_names[k] if state_names else ("open", "closed"), dtype=object)
        t = hours.copy()
        for grid, c in states.items():
            t[grid] = names[np.asarray(c[k]).astype(np.int64)]
        out[name] = t
    return out


#: honeybee-radiance-postprocess's default shade transmittance for LEED option 1 (its
#: ``--shade-transmittance``): a group's shaded light is its open light times this
HONEYBEE_SHADE_MULTIPLIER = 0.02


class GridCompliance:
    """What compliance.csv needs of one grid, added chunk by chunk of its points.

    Parameters
    ----------
    name : grid name
    hours : (a,) int, hour_of_year of the illuminance columns
    daylight_mask : (8760,) bool, EN 17037 daylight hours
    """

    def __init__(self, name: str, hours: np.ndarray, daylight_mask: np.ndarray,
                 breeam_space_type: str = DEFAULT_BREEAM_SPACE_TYPE):
        self.name, self.hours = name, np.asarray(hours)
        self.in_day = daylight_mask[self.hours]
        self.n = 0
        self.da_operated: list[np.ndarray] = []
        self.da_open: list[np.ndarray] = []
        self.da150_operated: list[np.ndarray] = []
        self.ase_hours: list[np.ndarray] = []
        self.en_counts = 0
        self.breeam_space_type = breeam_space_type
        self.breeam_average, self.breeam_minimum = breeam_thresholds(breeam_space_type)
        self.open_sum = np.zeros(len(self.hours))          # (a,) sum over points, blinds open
        self.sunlit_operated = np.zeros(len(self.hours), dtype=np.int64)  # (a,) points, >= 1000 lx
        self.sunlit_multiplied = np.zeros(len(self.hours), dtype=np.int64)  # the same, every
        # group's beam times honeybee's shade multiplier
        self.worst_hours = np.full(len(self.breeam_minimum), np.iinfo(np.int64).max)

    def add(self, operated: np.ndarray, open_: np.ndarray, beam: np.ndarray,
            beam_group: np.ndarray | None = None, state: np.ndarray | None = None) -> None:
        """Some points' (m, a) illuminance [lx] with the LM-83 blinds and always open, and
        their zero-bounce beam [lx] (blinds open); with ``beam_group`` ((m, a), the group the
        beam enters through, -1 none) and ``state`` ((g, a), the groups' states) the beam the
        shades leave in is counted too (:meth:`sunlit_hours_operated`)."""
        if beam_group is not None and state is not None:
            st = np.asarray(state)
            grp = np.asarray(beam_group).astype(np.int64)
            through_open = (grp < 0) | (st[np.clip(grp, 0, None), np.arange(grp.shape[1])[None, :]]
                                        == 0) if len(st) else np.ones(grp.shape, dtype=bool)
            self.sunlit_operated = self.sunlit_operated + (
                (beam >= ASE_LUX) & through_open).sum(axis=0)
            self.sunlit_multiplied = self.sunlit_multiplied + (
                np.where(grp < 0, beam, HONEYBEE_SHADE_MULTIPLIER * beam) >= ASE_LUX).sum(axis=0)
        self.da_operated.append(spatial_daylight_autonomy(operated)[0])
        self.da_open.append(spatial_daylight_autonomy(open_)[0])
        self.da150_operated.append((operated >= WELL_L01_LUX).mean(axis=1))
        self.ase_hours.append((beam >= ASE_LUX).sum(axis=1))
        self.en_counts = self.en_counts + en17037_counts(open_[:, self.in_day])
        self.open_sum += open_.sum(axis=0, dtype=np.float64)
        for k, lux in enumerate(self.breeam_minimum):
            self.worst_hours[k] = min(self.worst_hours[k], int((open_ >= lux).sum(axis=1).min()))
        self.n += len(operated)

    def sunlit_hours_operated(self) -> int:
        """Hours in which more than 2 % of the points get >= 1000 lx of beam sunlight with the
        groups in their operated states (through no group or an open one): hours no shade
        state of the rule removes the direct sun from (honeybee's LEED failure hours)."""
        return int((self.sunlit_operated.astype(np.float64) / max(self.n, 1) > BLINDS_FRACTION).sum())

    def sunlit_hours_multiplied(self) -> int:
        """Hours in which more than 2 % of the points get >= 1000 lx of beam sunlight with every
        group's shade taken as a multiplier of :data:`HONEYBEE_SHADE_MULTIPLIER` on the beam
        through it (honeybee-radiance-postprocess's default LEED reading, its
        ``--shade-transmittance 0.02``; a diffusing shade state stops the beam instead)."""
        return int((self.sunlit_multiplied.astype(np.float64) / max(self.n, 1) > BLINDS_FRACTION).sum())

    def sda150(self) -> float:
        """sDA150/50% (share) with the blinds rule (WELL L01)."""
        return sda_share(np.concatenate(self.da150_operated))

    def breeam_hours(self) -> list[tuple[int, int | None]]:
        """Per level of the grid's BREEAM space type: hours its spatial mean reaches the
        average lux, hours its worst-lit point reaches the minimum lux (blinds open)."""
        mean = self.open_sum / max(self.n, 1)
        return breeam_grid_hours({lux: int((mean >= lux).sum()) for lux in self.breeam_average},
                                 dict(zip(self.breeam_minimum, self.worst_hours.tolist())),
                                 self.breeam_space_type)

    def sda(self) -> tuple[float, float]:
        """sDA300/50% (shares) with the blinds rule and always open."""
        return sda_share(np.concatenate(self.da_operated)), sda_share(np.concatenate(self.da_open))

    def ase(self) -> float:
        """ASE1000,250 (share of points)."""
        return float((np.concatenate(self.ase_hours) > ASE_HOURS).mean())


def compliance_table(grids: list[dict], daylight_mask: np.ndarray) -> pd.DataFrame:
    """compliance.csv: one row per grid.

    Parameters
    ----------
    grids : list of dict
        Per grid: ``name``, ``hours`` ((a,) int, hour_of_year of the
        columns), ``operated`` and ``open`` ((n, a) illuminance [lx], blinds
        by the LM-83 rule / always open), ``ase`` (share of points).
    daylight_mask : (8760,) bool
        EN 17037 daylight hours.

    Returns
    -------
    DataFrame (columns in ``docs/outputs.md``; shares in percent)
    """
    parts = []
    for g in grids:
        c = GridCompliance(g["name"], g["hours"], daylight_mask)
        c.add(g["operated"], g["open"], np.zeros((len(g["operated"]), 0)))
        parts.append((c, g["ase"]))
    return compliance_rows(parts, daylight_mask)


#: the columns of compliance.csv every study has (a study without illuminance grids writes
#: them alone; the EN 17037 per-level columns follow with the grids)
COMPLIANCE_COLUMNS = ("grid", "points", "sda_300_50", "sda_300_50_blinds_open", "ase_1000_250",
                      "leed_space_points", "leed_space_reaches_55", "leed_ase_justification",
                      "leed_average_sda", "leed_sda_points", "leed_every_space_55", "leed_points",
                      "leed_exemplary", "en17037_level", "en17037_level_if_missing_pass",
                      "en17037_daylight_hours", "en17037_hours_evaluated", "sda_150_50",
                      "well_l06_sda", "well_l06_points", "well_l01_sda_150", "well_l01_complies",
                      "breeam_space_type", "breeam_average_hours", "breeam_minimum_hours",
                      "breeam_grid_credits", "breeam_space_type_credits",
                      "breeam_sun_up_hours_not_evaluated", "lm83_hours_sun_over_2_percent_operated",
                      "leed_points_if_those_hours_fail",
                      "lm83_hours_sun_over_2_percent_shade_multiplier",
                      "leed_points_shade_multiplier")


def compliance_rows(grids: list[tuple[GridCompliance, float]], daylight_mask: np.ndarray,
                    sun_up_missing: int = 0) -> pd.DataFrame:
    """compliance.csv from each grid's :class:`GridCompliance` and ASE1000,250 (share); no
    grids: the header alone (:data:`COMPLIANCE_COLUMNS`). ``sun_up_missing``: sun-up hours
    of the year outside the analysis hours (BREEAM's counts leave them out)."""
    if not grids:
        return pd.DataFrame(columns=list(COMPLIANCE_COLUMNS))
    sdas = [c.sda() for c, _ in grids]
    ase = [a for _, a in grids]
    weights = np.array([c.n for c, _ in grids], dtype=np.float64)
    leed = leed_option_one([s[0] for s in sdas], weights, ase)
    n_day = int(daylight_mask.sum())
    # WELL: the regularly occupied area is every grid (point-weighted shares)
    sda150 = np.array([c.sda150() for c, _ in grids])
    well_sda = float((np.array([s[0] for s in sdas]) * weights).sum() / weights.sum())
    well_sda150 = float((sda150 * weights).sum() / weights.sum())
    # BREEAM: each grid alone, then each space type from its grids' area shares
    b_hours = [c.breeam_hours() for c, _ in grids]
    b_credits = [breeam_grid_credits(h, c.breeam_space_type) for h, (c, _) in zip(b_hours, grids)]
    types = [c.breeam_space_type for c, _ in grids]
    type_credits = {t: breeam_space_type_credits(
        [cr for cr, tt in zip(b_credits, types) if tt == t],
        [w for w, tt in zip(weights, types) if tt == t], t) for t in set(types)}
    # honeybee-radiance-postprocess's LEED reading: an hour whose direct sun the operated
    # shades cannot bring to 2 % of the points fails the whole credit
    unshaded = [c.sunlit_hours_operated() for c, _ in grids]
    strict_points = 0 if any(unshaded) else leed["points"]
    # and its default: every shade a multiplier of 0.02 on the light through its group
    multiplied = [c.sunlit_hours_multiplied() for c, _ in grids]
    multiplier_points = 0 if any(multiplied) else leed["points"]
    rows = []
    for (g, a), (s_op, s_open), just, s150, bh, bc, un, mult in zip(
            grids, sdas, leed["justification"], sda150, b_hours, b_credits, unshaded, multiplied):
        evaluated = int(g.in_day.sum())
        en = en17037_level_from_counts(g.en_counts, g.n, n_daylight=n_day,
                                       n_missing=n_day - evaluated)
        rows.append({
            "grid": g.name, "points": g.n,
            "sda_300_50": 100 * s_op, "sda_300_50_blinds_open": 100 * s_open,
            "ase_1000_250": 100 * a,
            "leed_space_points": leed_sda_points(s_op),
            "leed_space_reaches_55": bool(s_op >= LEED_SPACE_SDA - 1e-9),
            "leed_ase_justification": bool(just),
            "leed_average_sda": 100 * leed["average_sda"], "leed_sda_points": leed["sda_points"],
            "leed_every_space_55": leed["every_space_55"], "leed_points": leed["points"],
            "leed_exemplary": leed["exemplary"],
            "en17037_level": en["level"], "en17037_level_if_missing_pass": en["level_if_missing_pass"],
            "en17037_daylight_hours": n_day, "en17037_hours_evaluated": evaluated,
            **{f"en17037_{k}": v for k, v in en.items() if k.endswith(("_minimum", "_medium", "_high"))},
            "sda_150_50": 100 * s150,
            "well_l06_sda": 100 * well_sda, "well_l06_points": well_l06_points(well_sda),
            "well_l01_sda_150": 100 * well_sda150, "well_l01_complies": well_l01_complies(well_sda150),
            "breeam_space_type": g.breeam_space_type,
            # the first (highest) level's counts: the levels of a type test the same illuminances
            "breeam_average_hours": bh[0][0],
            "breeam_minimum_hours": -1 if bh[0][1] is None else bh[0][1],
            "breeam_grid_credits": bc, "breeam_space_type_credits": type_credits[g.breeam_space_type],
            "breeam_sun_up_hours_not_evaluated": int(sun_up_missing),
            "lm83_hours_sun_over_2_percent_operated": un,
            "leed_points_if_those_hours_fail": strict_points,
            "lm83_hours_sun_over_2_percent_shade_multiplier": mult,
            "leed_points_shade_multiplier": multiplier_points,
        })
    return pd.DataFrame(rows)


class HoneybeeFolder:
    """A honeybee-radiance-postprocess results folder (layout in the module docstring),
    written grid by grid and, within a grid, chunk by chunk of its points.

    Parameters
    ----------
    folder : path
    hoys : (a,) int, 0-based hour_of_year of the columns
    groups : list of g window group names
    """

    def __init__(self, folder, hoys: np.ndarray, groups: list[str], n_states: list[int] | None = None):
        self.folder, self.hoys, self.groups = Path(folder), np.asarray(hoys), list(groups)
        self.n_states = list(n_states) if n_states is not None else [1] * len(self.groups)
        self.info: list[dict] = []
        self.states: dict = {}
        self.closed: dict[str, np.ndarray] = {}

    def _arrays(self, grid: str) -> list[tuple[Path, str]]:
        """(file, part) of a grid's matrices; part names what :meth:`_rows` puts in it."""
        out = [(self.folder / STATIC / "default" / "total" / f"{grid}.npy", "static_total"),
               (self.folder / STATIC / "default" / "direct" / f"{grid}.npy", "static_direct")]
        for k, g in enumerate(self.groups):
            base = self.folder / g
            out += [(base / f"0_{g}" / "total" / f"{grid}.npy", f"open_total {k}"),
                    (base / f"0_{g}" / "direct" / f"{grid}.npy", f"open_direct {k}")]
            for s in range(1, self.n_states[k] + 1):
                out += [(base / f"{s}_{g}" / "total" / f"{grid}.npy", f"closed_total {k} {s}"),
                        (base / f"{s}_{g}" / "direct" / f"{grid}.npy", f"closed_direct {k} {s}")]
        return out

    def _rows(self, c: GridComponents, part: str) -> np.ndarray:
        """One matrix's rows for the points of ``c``, (m, a) float32 [lx]."""
        # in float32: a sum of two float32 values rounds to the float32 its float64 sum rounds to
        n_groups = len(self.groups)
        beam, zero = c.beam.astype(np.float32, copy=False), np.float32(0.0)
        kind, *idx = part.split(" ")
        if kind.startswith("static"):
            static_beam = np.where(c.beam_group < 0, beam, zero)
            return ((c.open[:, n_groups].astype(np.float32, copy=False) + static_beam)
                    if kind == "static_total" else static_beam)
        k = int(idx[0])
        gb = np.where(c.beam_group == k, beam, zero)
        if kind == "open_total":
            return c.open[:, k].astype(np.float32, copy=False) + gb
        if kind == "open_direct":
            return gb
        if kind == "closed_total":
            return c.closed[int(idx[1]) - 1, :, k].astype(np.float32)
        return np.zeros_like(gb, np.float32)

    def write_grid(self, grid: str, chunks, n: int, closed: np.ndarray) -> None:
        """A grid's matrices and ``<grid>.ill`` from ``chunks``, an iterable of (start, stop,
        GridComponents, its hourly illuminance with the groups in the states ``closed``, (m, a)
        [lx]) in point order covering ``n`` points; ``closed``: (g, a) int, each group's state
        index per hour (its rule; a bool array: closed is state 1)."""
        import contextlib
        self.info.append({"name": grid, "identifier": grid, "full_id": grid, "count": int(n),
                          "light_path": [[STATIC]] + [[g] for g in self.groups]})
        self.states[grid] = {g: [f"{s}_{g}" for s in range(self.n_states[k] + 1)]
                             for k, g in enumerate(self.groups)}
        self.closed[grid] = closed
        shape = (int(n), len(self.hoys))
        header = {"descr": np.lib.format.dtype_to_descr(np.dtype(np.float32)),
                  "fortran_order": False, "shape": shape}
        with contextlib.ExitStack() as stack:
            # .npy files as np.save writes them, the rows appended chunk by chunk (point order)
            mats = []
            for path, part in self._arrays(grid):
                fh = stack.enter_context(open(stack.enter_context(atomic_path(path)), "wb"))
                np.lib.format.write_array_header_1_0(fh, header)
                mats.append((fh, part))
            ill = stack.enter_context(open(stack.enter_context(atomic_path(
                self.folder / f"{grid}.ill")), "wb"))
            done = 0
            for start, stop, c, e in chunks:
                if start != done:
                    raise ValueError(f"grid {grid}: chunk starts at point {start}, expected {done}")
                for fh, part in mats:
                    fh.write(memoryview(np.ascontiguousarray(self._rows(c, part))).cast("B"))
                ill.write(fixed_point_text(e, 2, " "))
                done = stop
            if done != shape[0]:
                raise ValueError(f"grid {grid}: chunks hold {done} points, expected {shape[0]}")
            for fh, _ in mats:
                fh.close()
            ill.close()

    def finish(self) -> None:
        """The folder's JSON files and hours, after every grid."""
        schedule = {}
        for k, gname in enumerate(self.groups):
            s = np.zeros(8760, dtype=int)
            for c in self.closed.values():   # one schedule per group: the most closed of the grids'
                s[self.hoys] = np.maximum(s[self.hoys], np.asarray(c[k]).astype(int))
            schedule[gname] = {"identifier": gname, "schedule": s.tolist(), "is_static": False}
        f = self.folder
        write_text_atomic(f / "grids_info.json", json.dumps(self.info, indent=2))
        write_text_atomic(f / "grid_states.json", json.dumps(self.states, indent=2))
        write_text_atomic(f / "sun-up-hours.txt", "".join(f"{h + 0.5:.1f}\n" for h in self.hoys))
        write_text_atomic(f / "study_info.json",
                          json.dumps({"timestep": 1, "study_hours": list(range(8760))}))
        write_text_atomic(f / "states_schedule.json", json.dumps(schedule))


def write_honeybee(folder, comps: dict[str, GridComponents], closed: dict[str, np.ndarray],
                   hoys: np.ndarray, groups: list[str]) -> None:
    """A honeybee-radiance-postprocess results folder (layout in the module docstring) from
    whole grids in memory (:class:`HoneybeeFolder` writes them chunk by chunk).

    Parameters
    ----------
    folder : path
    comps : dict grid -> GridComponents over the analysis hours
    closed : dict grid -> (g, a) bool, blinds by the LM-83 rule
    hoys : (a,) int, 0-based hour_of_year of the columns
    groups : list of g window group names
    """
    hb = HoneybeeFolder(folder, hoys, groups)
    for grid, c in comps.items():
        hb.write_grid(grid, [(0, len(c.beam), c, hourly_illuminance(c, closed[grid]))],
                      len(c.beam), closed[grid])
    hb.finish()


def analysis_hours(sky_path):
    """The sky's hour table (8760 rows), its analysis hours (a,) and their hour_of_year (a,)."""
    with h5py.File(sky_path, "r") as f:
        month, day, hour = f["hours/month"][()], f["hours/day"][()], f["hours/hour"][()]
        analysis = f["schedule/analysis"][()]
    table = hour_table(month, day, hour)
    hours = np.flatnonzero(analysis)
    return table, hours, table["hour_of_year"].to_numpy()[hours]


__all__ = ["GridCompliance", "HoneybeeFolder", "blinds_schedules", "compliance_rows",
           "compliance_table", "hour_table", "write_honeybee",
           "leed_ase_justification"]


#: glare rule: a window group closes in an hour when a view direction that sees it has DGP above
#: this (strict; the threshold of "disturbing" glare, FACTS.md glare classes)
GLARE_RULE_DGP = 0.40


def _segments_blocked(origin: np.ndarray, targets: np.ndarray, tri: np.ndarray) -> np.ndarray:
    """(p,) bool: the segment origin -> target crosses a triangle (Moeller-Trumbore), ends excluded."""
    if len(tri) == 0:
        return np.zeros(len(targets), dtype=bool)
    a, e1, e2 = tri[:, 0], tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]
    d = targets - origin                                       # (p, 3), segment t in (0, 1)
    pv = np.cross(d[:, None, :], e2[None])                     # (p, m, 3)
    det = np.einsum("mk,pmk->pm", e1, pv)
    ok = np.abs(det) > 1e-12
    inv = np.where(ok, 1.0 / np.where(ok, det, 1.0), 0.0)
    s = origin - a                                             # (m, 3)
    u = np.einsum("mk,pmk->pm", s, pv) * inv
    q = np.cross(s, e1)                                        # (m, 3)
    v = np.einsum("pk,mk->pm", d, q) * inv
    t = np.einsum("mk,mk->m", e2, q)[None] * inv
    hit = ok & (u >= 0) & (v >= 0) & (u + v <= 1) & (t > 1e-6) & (t < 1 - 1e-6)
    return hit.any(axis=1)


def groups_in_view(scene, group_modifiers: list[list[str]], position, direction) -> np.ndarray:
    """Which window groups a view direction sees (the glare rule's "through it").

    A group is seen when a sample of its glazing (triangle centroids and
    vertices pulled 10 % towards them) lies in the front half of the view and
    the segment to it crosses no opaque triangle (what lets light through does not block:
    glass, trans, illum, BSDF and other glazing, :attr:`~rtvcore.scene.materials.Material.transmits`).

    Parameters
    ----------
    scene : Scene
    group_modifiers : list of g lists of glazing modifier names
    position : (3,) view point, direction : (3,) view direction (world coordinates)

    Returns
    -------
    (g,) bool
    """
    v = scene.vertices.astype(np.float64) + scene.origin
    tri = v[scene.triangles]
    transmits = np.array([m.transmits for m in scene.materials])[scene.material_index]
    opaque = tri[~transmits]
    pos = np.asarray(position, dtype=np.float64)
    fwd = np.asarray(direction, dtype=np.float64)
    out = []
    for mods in group_modifiers:
        g = tri[scene.triangles_of_modifiers(mods)]
        if len(g) == 0:
            out.append(False)
            continue
        c = g.mean(axis=1)
        pts = np.concatenate([c, (0.9 * g + 0.1 * c[:, None]).reshape(-1, 3)])
        front = (pts - pos) @ fwd > 0
        out.append(bool(front.any() and (~_segments_blocked(pos, pts[front], opaque)).any()))
    return np.array(out, dtype=bool)


def glare_rule_schedule(glare: dict[str, pd.DataFrame], sees: dict[tuple[str, str], np.ndarray],
                        hoys: np.ndarray, n_groups: int) -> np.ndarray:
    """(g, a) bool: group g closed in hour a when a view direction that sees it has DGP > 0.40.

    Parameters
    ----------
    glare : dict view -> its glare table (glare/<view>.csv: month, day, hour, direction, dgp
        and, with operated shades, dgp_open)
    sees : dict (view, direction) -> (g,) bool from :func:`groups_in_view`
    hoys : (a,) int, hour_of_year of the analysis hours
    n_groups : int
    """
    col = {int(h): i for i, h in enumerate(hoys)}
    closed = np.zeros((n_groups, len(hoys)), dtype=bool)
    for view, t in glare.items():
        h = hour_table(t["month"], t["day"], t["hour"])["hour_of_year"].to_numpy()
        idx = np.array([col.get(int(x), -1) for x in h])
        # the blinds-open glare decides (a table of operated glare holds it as dgp_open)
        dgp = t["dgp_open"] if "dgp_open" in t else t["dgp"]
        bright = (dgp.to_numpy() > GLARE_RULE_DGP) & (idx >= 0)
        for direction in t["direction"].unique():
            s = sees.get((view, str(direction)))
            if s is None:
                continue
            rows = bright & (t["direction"].to_numpy() == direction)
            for g in np.flatnonzero(s):
                closed[g, idx[rows]] = True
    return closed
