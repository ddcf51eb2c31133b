"""Window groups' shading as typed settings: each group's states beyond open and the rule that
picks one each hour (config keys ``window_groups[].states``, ``rule``, ``schedule``).

State index 0 is ``open``; 1.. are the group's ``states`` in config order (the most open
first), each a diffusing shade over the group's glazing.  Without ``states`` a group has one
state, ``closed``, of ``shade_transmittance`` (LM-83's 5 % by default).  The rules
(:func:`rtvcore.outputs.grid_chunks.GridChunks.blinds_states` applies them):

- ``lm83``: the last state in the hours the LM-83 rule closes the group (more than 2 % of a
  grid's points get >= 1000 lx of beam through it; per grid), open otherwise;
- ``schedule``: the state named in each hour of the group's schedule file
  (:func:`read_state_schedule`);
- ``glare``: the most open state in which every view direction that sees the group has DGP at
  most ``glare_limit`` (0.40), from the views' shade fields (the other groups open), the last
  state when none is (:func:`rtvcore.metrics.annual_glare.most_open_state`; the study's
  ``work/glare_states.h5``, :func:`read_glare_states`);
- ``open`` / ``closed``: open, or the last state, in every hour.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path
from typing import Sequence

import numpy as np

from rtvcore.errors import InputError

RULES = ("lm83", "schedule", "glare", "open", "closed")
#: the glare rule's DGP limit by default (disturbing glare from 0.40, FACTS.md glare classes)
GLARE_LIMIT = 0.40


@dataclass(frozen=True)
class ShadeState:
    """One state of a window group beyond open: a diffusing shade over its glazing of this
    ``transmittance`` and ``reflectance``, or its glazing of the scene ``material`` (a
    ``BSDF`` / ``BRTDfunc`` shade, a fritted or tinted pane; transmittance None)."""

    name: str
    transmittance: float | None
    reflectance: float = 0.4
    material: str | None = None


@dataclass(frozen=True)
class GroupStates:
    """A window group's shade states beyond open, most open first (what its shade fields are
    sampled with; the rule that picks one each hour is :class:`GroupShading`'s)."""

    name: str
    states: tuple[ShadeState, ...]

    @property
    def state_names(self) -> tuple[str, ...]:
        """Names by state index: 0 is ``open``."""
        return ("open",) + tuple(s.name for s in self.states)


@dataclass(frozen=True)
class GroupShading(GroupStates):
    """A window group's shade states and its rule (``schedule``: the rule ``schedule``'s
    CSV file, or for the rule ``glare`` the study's ``work/glare_states.h5`` once known)."""

    rule: str = "lm83"
    schedule: str | None = None
    glare_limit: float = GLARE_LIMIT

    def states_only(self) -> GroupStates:
        """The group's states without its rule."""
        return GroupStates(self.name, self.states)


def with_glare_states(shading: Sequence[GroupShading],
                      glare_states: str | None) -> list[GroupShading]:
    """``shading`` with ``glare_states`` (the study's ``work/glare_states.h5``) as the schedule
    of the groups whose rule is ``glare``."""
    return [replace(s, schedule=glare_states) if s.rule == "glare" else s for s in shading]


def state_count(shading: Sequence[GroupStates]) -> int:
    """The most states beyond open any group has (the closed components a grid computes)."""
    return max((len(s.states) for s in shading), default=0)


def component_states(shading: Sequence[GroupStates], k: int) -> np.ndarray:
    """(g,) int64, each group's state index in a grid's component ``k`` (1-based): its k-th
    state, or its last for a group with fewer (a component no hour uses)."""
    return np.array([min(k, len(s.states)) for s in shading], dtype=np.int64)


#: a view's shade field: the (group index, state index >= 1) of each group not open, by group
Field = tuple[tuple[int, int], ...]
#: a view samples every combination of states while there are at most this many times as many
#: combinations as single states (two groups of one state each: 3 combinations of 2 single
#: states, all sampled; two groups of two states each: 8 of 4, the 4 single states only)
COMBINATION_FACTOR = 1.5


def view_fields(shading: Sequence[GroupShading], has_grid: bool) -> list[Field]:
    """The shade fields a view samples beside its open lightfield.

    A group takes part when its rule can close it in some hour (``lm83`` only with an
    illuminance grid to apply it to; ``open`` never).  One field per state of each such group,
    that group in that state and every other group open; and, while the combinations of states
    number at most :data:`COMBINATION_FACTOR` times those single states, one field per
    combination of two or more groups' states too, so that every combination is sampled as it
    is.  Beyond that the fields grow with the sum of the groups' states and the glare step
    superposes them (:class:`rtvcore.sampling.superposed.SuperposedLightfield`).
    """
    import itertools
    active = [g for g, s in enumerate(shading)
              if not (s.rule == "open" or (s.rule == "lm83" and not has_grid))]
    singles = [((g, k),) for g in active for k in range(1, len(shading[g].states) + 1)]
    combos = int(np.prod([len(shading[g].states) + 1 for g in active])) - 1 if active else 0
    if combos > COMBINATION_FACTOR * len(singles):
        return singles
    multi = []
    for size in range(2, len(active) + 1):
        for groups in itertools.combinations(active, size):
            for ks in itertools.product(*[range(1, len(shading[g].states) + 1) for g in groups]):
                multi.append(tuple(zip(groups, ks)))
    return singles + multi


def field_name(shading: Sequence[GroupStates], field: Field) -> str:
    """A shade field's name in file paths: ``open``, or ``<group>.<state index>`` of each group
    not open, joined by ``+``."""
    return "+".join(f"{shading[g].name}.{k}" for g, k in field) or "open"


def parse_field(shading: Sequence[GroupStates], name: str) -> Field:
    """The :data:`Field` a :func:`field_name` names (empty for ``open``)."""
    if name == "open":
        return ()
    names = [s.name for s in shading]
    out = []
    for part in name.split("+"):
        group, _, k = part.rpartition(".")
        if group not in names or not k.isdigit() \
                or not 1 <= int(k) <= len(shading[names.index(group)].states):
            raise InputError(f"shade field '{name}': not open nor <group>.<state index> of the "
                             "window groups joined by +, e.g. "
                             + (field_name(shading, ((0, 1),)) if shading else "none"))
        out.append((names.index(group), int(k)))
    return tuple(sorted(out))


def field_states(shading: Sequence[GroupStates], field: Field) -> np.ndarray:
    """(g,) int64, each group's state index in a shade field (0: open)."""
    states = np.zeros(len(shading), dtype=np.int64)
    for g, k in field:
        states[g] = k
    return states


def state_transmittances(shading: Sequence[GroupStates], states) -> tuple[np.ndarray, np.ndarray]:
    """(transmittance, reflectance), (g,) float64 each, of the groups in the state indices
    ``states`` (g,) for an engine's ``with_closed_shades``: NaN transmittance where a group is
    open (state 0)."""
    t = np.full(len(shading), np.nan)
    r = np.full(len(shading), 0.4)
    for g, (s, k) in enumerate(zip(shading, states)):
        if k > 0 and s.states[k - 1].material is None:
            t[g], r[g] = s.states[k - 1].transmittance, s.states[k - 1].reflectance
    return t, r


def state_engine(engine, shading: Sequence[GroupStates], states):
    """``engine`` with each group in its state index of ``states`` (g,): a state's material
    on the group's surfaces (``with_group_materials``), a diffusing shade over them
    (``with_closed_shades``); the engine itself when every group is open."""
    states = np.asarray(states)
    materials = {g: s.states[k - 1].material for g, (s, k) in enumerate(zip(shading, states))
                 if k > 0 and s.states[k - 1].material is not None}
    if materials:
        if not hasattr(engine, "with_group_materials"):
            raise InputError("shade states given as materials need engine: embree (engine: "
                             "radiance takes diffusing shades only)")
        engine = engine.with_group_materials(materials)
    t, r = state_transmittances(shading, states)
    if np.isnan(t).all():
        return engine
    return engine.with_closed_shades(t, r)


def read_state_schedule(shading: GroupShading, base: Path | None = None) -> np.ndarray:
    """(8760,) int8 state index per hour of the year from a group's schedule file.

    Raises
    ------
    InputError
        Naming the file and line of a state that is not one of the group's, or a file that
        is not 8760 hours with a ``state`` column.
    """
    path = Path(shading.schedule)
    if not path.is_absolute():
        path = (base or Path.cwd()) / path
    try:
        lines = path.read_text().splitlines()
    except OSError as e:
        raise InputError(f"window group '{shading.name}': cannot read its schedule ({e})",
                         str(path)) from None
    header = [h.strip() for h in lines[0].split(",")] if lines else []
    if "state" not in header:
        raise InputError(f"the schedule of window group '{shading.name}' needs a header with a "
                         f"column 'state' (found: {', '.join(header) or 'nothing'})", str(path), 1)
    col = header.index("state")
    rows = [(n, ln) for n, ln in enumerate(lines[1:], start=2) if ln.strip()]
    if len(rows) != 8760:
        raise InputError(f"the schedule of window group '{shading.name}' has {len(rows)} hours; "
                         "it needs one row per hour of the year (8760, weather-file order)", str(path))
    index = {n: k for k, n in enumerate(shading.state_names)}
    out = np.empty(8760, dtype=np.int8)
    for i, (lineno, ln) in enumerate(rows):
        cells = ln.split(",")
        name = cells[col].strip() if col < len(cells) else ""
        if name not in index:
            raise InputError(f"'{name}' is not a state of window group '{shading.name}'; "
                             f"allowed: {', '.join(shading.state_names)}", str(path), lineno)
        out[i] = index[name]
    return out


def read_glare_states(shading: GroupShading) -> np.ndarray:
    """(8760,) int8, the glare rule's state index per hour of the year for a group whose rule is
    ``glare`` (``work/glare_states.h5``, written by ``rtv glare-states``; open outside the
    analysis hours)."""
    import h5py
    if shading.schedule is None:
        raise InputError(f"window group '{shading.name}' has rule glare: this step needs the "
                         "study's glare states (--glare-states work/glare_states.h5)")
    with h5py.File(shading.schedule, "r") as f:
        key = f"states/{shading.name}"
        if key not in f:
            raise InputError(f"no glare states of window group '{shading.name}' (a stale file: "
                             "rerun rtv glare-states)", shading.schedule)
        out = f[key][()].astype(np.int8)
    if out.max(initial=0) > len(shading.states):
        raise InputError(f"glare states of window group '{shading.name}' reach state "
                         f"{out.max()}; it has {len(shading.states)} (a stale file)", shading.schedule)
    return out


def hour_states(shading: Sequence[GroupShading], lm83_closed: np.ndarray, hours: np.ndarray,
                base: Path | None = None) -> np.ndarray:
    """(g, a) int8: each group's state index in the analysis hours, its rule applied to one
    grid's LM-83 state ``lm83_closed`` ((g, a) bool); ``hours``: (a,) the columns' rows of
    the 8760-hour year (weather-file order, as the schedule files are)."""
    from rtvcore.metrics.grid import rule_states
    rows = np.asarray(hours, dtype=np.int64)
    scheduled = [read_state_schedule(s, base)[rows] if s.rule == "schedule"
                 else read_glare_states(s)[rows] if s.rule == "glare" else None for s in shading]
    return rule_states(lm83_closed, [s.rule for s in shading], [len(s.states) for s in shading],
                       scheduled)
