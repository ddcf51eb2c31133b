"""Closed shades per window group: each group's glazing becomes its own shade, with its own
``shade_transmittance`` (not one value for every group)."""

import numpy as np
import pytest

from conftest import REPO


@pytest.fixture(scope="module")
def engine(office_scene):
    from rtvcore.engine import EngineSettings
    from rtvcore.engine.embree import EmbreeEngine
    eng = EmbreeEngine(office_scene, EngineSettings(bounces=1, sensor_samples=512, seed=3))
    eng.set_window_groups([["glass_south"], ["glass_west"]])
    return eng


def test_each_group_gets_its_own_shade(engine):
    closed = engine.with_closed_shades([0.05, 0.5])
    for g, t in enumerate((0.05, 0.5)):
        tris = engine.tri_group == g
        assert tris.any()
        assert np.allclose(closed._lobes["td"][tris], t) and np.allclose(closed._lobes["rd"][tris], 0.4)
    # one value still closes every group alike; a wrong count is refused
    same = engine.with_closed_shades(0.05)
    assert np.allclose(same._lobes["td"][engine.tri_group >= 0], 0.05)
    with pytest.raises(ValueError, match="3 transmittance values for 2 window groups"):
        engine.with_closed_shades([0.1, 0.2, 0.3])


def test_a_group_shade_changes_only_the_light_through_that_group(engine):
    from rtvcore.sky.skypatches import sky_patches
    pos = np.array([[3.0, 1.5, 0.76], [1.5, 4.0, 0.76]])   # by the south window, by the west window
    nrm = np.tile([0.0, 0.0, 1.0], (2, 1))
    lum = np.ones(sky_patches(engine.settings.mf).n)          # uniform sky
    base = engine.with_closed_shades([0.05, 0.05]).sensor_sky_coefficients_by_group(pos, nrm) @ lum
    south = engine.with_closed_shades([0.5, 0.05]).sensor_sky_coefficients_by_group(pos, nrm) @ lum
    # (point, group): ten times the transmittance, about ten times the light through the south
    # shades (the shades' own inter-reflections aside), the west part as it was (same paths)
    ratio = south[:, 0] / base[:, 0]
    assert np.all((ratio > 6) & (ratio < 12)), ratio
    assert np.allclose(south[:, 1], base[:, 1], rtol=0.15)


def test_radiance_engine_keeps_a_shade_per_group():
    pytest.importorskip("pyradiance")
    from rtvcore.engine.radiance import RadianceEngine
    eng = RadianceEngine([str(REPO / "config" / "scene" / "office.rad")])
    assert eng.shade is None
    early = eng.with_closed_shades(0.1)          # groups may be set after closing
    eng.set_window_groups([["glass_south"], ["glass_west"]])
    closed = eng.with_closed_shades([0.05, 0.3])
    assert closed.shade == [(0.05, 0.4), (0.3, 0.4)]
    early.set_window_groups([["glass_south"], ["glass_west"]])
    assert early.shade == [(0.1, 0.4), (0.1, 0.4)]
    # the scene variant writes each group's own shade material
    text = "".join(open(f).read() for f in closed._variant(None).files)
    assert "void trans glass_south\n0\n0\n7 0.45 0.45 0.45 0 0 0.111111 0" in text
    assert "void trans glass_west\n0\n0\n7 0.7 0.7 0.7 0 0 0.428571 0" in text


# ---- shade states beyond open (window_groups[].states, rule, schedule) ----

def _components(k=2, n=4, groups=2, a=6):
    from rtvcore.metrics.grid import GridComponents
    rng = np.random.default_rng(1)
    open_ = rng.uniform(100, 200, (n, groups + 1, a)).astype(np.float32)
    closed = np.stack([open_ * f for f in (0.5, 0.1)[:k]]).astype(np.float32)
    beam = np.full((n, a), 5000.0, np.float32)
    grp = np.zeros((n, a), np.int8)                  # every beam through group 0
    return GridComponents(open_, closed, beam, grp)


def test_hourly_illuminance_takes_each_groups_state_component():
    from rtvcore.metrics.grid import hourly_illuminance
    c = _components()
    state = np.array([[0, 1, 2, 0, 1, 2], [2, 2, 0, 0, 1, 1]])
    e = hourly_illuminance(c, state)
    factor = np.array([1.0, 0.5, 0.1])
    expect = (c.open[:, 2] + c.open[:, 0] * factor[state[0]] + c.open[:, 1] * factor[state[1]]
              + np.where(state[0] == 0, c.beam, 0))      # a shade in any state stops the beam
    assert np.allclose(e, expect, rtol=1e-6)
    # one state given as (n, g + 1, a) and bool states: today's open / closed
    one = _components(k=1)
    assert one.closed.shape == (1, 4, 3, 6)
    closed = state > 0
    assert np.array_equal(hourly_illuminance(one, closed), hourly_illuminance(one, closed.astype(int)))


def test_rules_pick_each_groups_state():
    from rtvcore.metrics.grid import rule_states
    lm83 = np.array([[True, False, True], [True, True, False], [False, True, True], [True, True, True]])
    out = rule_states(lm83, ["lm83", "open", "closed", "schedule"], [2, 1, 3, 2],
                      [None, None, None, np.array([0, 2, 1])])
    assert out.tolist() == [[2, 0, 2], [0, 0, 0], [3, 3, 3], [0, 2, 1]]
    with pytest.raises(ValueError, match="unknown shade rule"):
        rule_states(lm83[:1], ["blinds"], [1], [None])


def _schedule(tmp_path, rows, header="hour_of_year,state"):
    p = tmp_path / "shade.csv"
    p.write_text(header + "\n" + "".join(f"{i},{r}\n" for i, r in enumerate(rows)))
    return p


def test_a_schedule_file_names_its_states_or_stops_at_the_line(tmp_path):
    from rtvcore.errors import InputError
    from rtvcore.shading import GroupShading, ShadeState, read_state_schedule
    g = GroupShading("south", (ShadeState("dim", 0.3), ShadeState("dark", 0.05)), "schedule")
    rows = ["open", "dim", "dark"] * 2920
    p = _schedule(tmp_path, rows)
    s = read_state_schedule(GroupShading(**{**g.__dict__, "schedule": str(p)}))
    assert s.shape == (8760,) and s[:4].tolist() == [0, 1, 2, 0]
    rows[99] = "closed"                                 # not a state of this group
    p = _schedule(tmp_path, rows)
    with pytest.raises(InputError, match=r"shade.csv:101: 'closed' is not a state of window group "
                                         r"'south'; allowed: open, dim, dark"):
        read_state_schedule(GroupShading(**{**g.__dict__, "schedule": str(p)}))
    p = _schedule(tmp_path, ["open"] * 8759)
    with pytest.raises(InputError, match="has 8759 hours"):
        read_state_schedule(GroupShading(**{**g.__dict__, "schedule": str(p)}))
    p = _schedule(tmp_path, ["open"] * 8760, header="hour,shade")
    with pytest.raises(InputError, match="column 'state'"):
        read_state_schedule(GroupShading(**{**g.__dict__, "schedule": str(p)}))


@pytest.mark.parametrize("group, message", [
    ({"states": [{"name": "open", "transmittance": 0.1}]}, "the open state's name"),
    ({"states": [{"name": "a", "transmittance": 0.1}, {"name": "a", "transmittance": 0.2}]},
     "used twice"),
    ({"rule": "schedule"}, "rule: schedule and a schedule file go together"),
    ({"schedule": "s.csv"}, "rule: schedule and a schedule file go together"),
    ({"glare_limit": 0.35}, r"glare_limit: applies to rule: glare only"),
    ({"rule": "glare", "views": []}, r"rule: glare operates the shades from the views' glare"),
    ({"rule": "glare", "engine": "radiance"}, "which engine: radiance does not compute"),
])
def test_bad_states_or_rules_stop_at_the_config(group, message):
    import yaml
    from rtvcore.settings.config import ConfigError, validate_config
    cfg = yaml.safe_load((REPO / ".test" / "config.yaml").read_text())
    for key in ("views", "engine"):
        if key in group:
            cfg[key] = group.pop(key)
    cfg["window_groups"][0].update(group)
    with pytest.raises(ConfigError, match=message):
        validate_config(cfg)


def test_the_glare_rule_takes_the_most_open_state_that_keeps_every_direction_at_the_limit():
    from rtvcore.metrics.annual_glare import most_open_state
    # states open, dim, dark; two directions; five hours
    dgp = np.array([[[0.30, 0.40, 0.41, 0.50, np.nan], [0.20, 0.20, 0.20, 0.60, np.nan]],
                    [[0.20, 0.30, 0.40, 0.45, np.nan], [0.10, 0.10, 0.10, 0.30, np.nan]],
                    [[0.10, 0.20, 0.30, 0.42, np.nan], [0.10, 0.10, 0.10, 0.20, np.nan]]])
    # 0.40 itself passes, 0.41 does not; no state passes: the last; a dark hour passes open
    assert most_open_state(dgp, 0.40).tolist() == [0, 0, 1, 2, 0]
    assert most_open_state(dgp, 0.35).tolist() == [0, 1, 2, 2, 0]
    # no direction sees the group: open
    assert most_open_state(np.zeros((3, 0, 4)), 0.40).tolist() == [0, 0, 0, 0]


def test_glare_states_name_the_step_that_needs_them(tmp_path):
    from rtvcore.errors import InputError
    from rtvcore.shading import GroupShading, ShadeState, hour_states
    shading = [GroupShading("south", (ShadeState("closed", 0.05),), rule="glare")]
    with pytest.raises(InputError, match="needs the study's glare states"):
        hour_states(shading, np.zeros((1, 3), dtype=bool), np.arange(3))


def test_each_state_is_its_own_shade_and_light_through_it_follows_its_transmittance(engine):
    """Two states of the south group: each component is the engine with every group in that
    state; a diffusing shade's transmitted light is linear in its transmittance (same
    reflectance), so 0.3 gives about 6 times the light of 0.05 through the south group."""
    from rtvcore.shading import (ShadeState, GroupShading, component_states, state_count,
                                 state_engine)
    shading = [GroupShading("south", (ShadeState("dim", 0.3), ShadeState("closed", 0.05))),
               GroupShading("west", (ShadeState("closed", 0.05),))]
    assert state_count(shading) == 2
    assert component_states(shading, 1).tolist() == [1, 1]
    assert component_states(shading, 2).tolist() == [2, 1]          # west: its last state again
    from rtvcore.sky.skypatches import sky_patches
    pos = np.array([[3.0, 1.5, 0.76], [6.0, 2.0, 0.76]])
    nrm = np.tile([0.0, 0.0, 1.0], (2, 1))
    lum = np.ones(sky_patches(engine.settings.mf).n)
    dim, closed = (state_engine(engine, shading, component_states(shading, k))
                   .sensor_sky_coefficients_by_group(pos, nrm) @ lum for k in (1, 2))
    ratio = dim[:, 0] / closed[:, 0]
    assert np.all(np.abs(ratio / 6.0 - 1) < 0.15), ratio


# ---- glare with the shades operated (shade fields of a view lightfield) ----

def _two_groups():
    from rtvcore.shading import GroupShading, ShadeState
    return [GroupShading("south", (ShadeState("closed", 0.05),)),
            GroupShading("west", (ShadeState("closed", 0.05),))]


def test_shade_fields_are_one_per_group_state_and_name_themselves():
    from rtvcore.errors import InputError
    from rtvcore.shading import (GroupShading, ShadeState, field_name, field_states,
                                 parse_field, state_transmittances, view_fields)
    shading = [GroupShading("south", (ShadeState("dim", 0.3), ShadeState("dark", 0.05)),
                            rule="schedule", schedule="south.csv"),
               GroupShading("west", (ShadeState("closed", 0.05),), rule="open"),
               GroupShading("north.2", (ShadeState("closed", 0.1),), rule="lm83")]
    # an open rule never, lm83 only with a grid; 5 combinations of 3 single states: more than
    # 1.5 times as many, so the single states alone (the glare step superposes them)
    fields = view_fields(shading, has_grid=True)
    assert fields == [((0, 1),), ((0, 2),), ((2, 1),)]
    assert view_fields(shading, has_grid=False) == [((0, 1),), ((0, 2),)]
    assert [field_name(shading, f) for f in fields] == ["south.1", "south.2", "north.2.1"]
    # two groups of one state each: their combination too
    pair = [shading[0].__class__("a", shading[2].states), shading[0].__class__("b", shading[2].states)]
    assert [field_name(pair, f) for f in view_fields(pair, True)] == ["a.1", "b.1", "a.1+b.1"]
    assert parse_field(shading, "north.2.1+south.2") == ((0, 2), (2, 1))
    assert parse_field(shading, "open") == () and field_name(shading, ()) == "open"
    assert field_states(shading, ((0, 2), (2, 1))).tolist() == [2, 0, 1]
    with pytest.raises(InputError, match="shade field 'south.3'"):
        parse_field(shading, "south.3")
    # many groups: the sum of their states, not their product (6 groups of 2 states: 12
    # fields, where the combinations number 728)
    many = [GroupShading(f"g{i}", (ShadeState("a", 0.3), ShadeState("b", 0.05)), rule="closed")
            for i in range(6)]
    assert len(view_fields(many, has_grid=False)) == 12
    t, r = state_transmittances(shading, [2, 0, 1])
    assert t[0] == 0.05 and np.isnan(t[1]) and t[2] == 0.1 and r.tolist() == [0.4, 0.4, 0.4]


def test_a_nan_transmittance_keeps_that_group_open(engine):
    from rtvcore.sky.skypatches import sky_patches
    pos = np.array([[3.0, 1.5, 0.76], [1.5, 4.0, 0.76]])
    nrm = np.tile([0.0, 0.0, 1.0], (2, 1))
    lum = np.ones(sky_patches(engine.settings.mf).n)
    south_only = engine.with_closed_shades([0.05, np.nan])
    assert (south_only._lobes["kind"][engine.tri_group == 1]
            == engine._lobes["kind"][engine.tri_group == 1]).all()
    both = engine.with_closed_shades([0.05, 0.05]).sensor_sky_coefficients_by_group(pos, nrm) @ lum
    opened = engine.sensor_sky_coefficients_by_group(pos, nrm) @ lum
    one = south_only.sensor_sky_coefficients_by_group(pos, nrm) @ lum
    # the south part about as with both closed, the west part by the west window as with both
    # open (same paths); by the south window the closed south shade (reflectance 0.4 for the
    # glass's 0.08) throws more of the west light back into the room: what the sum of
    # one-group fields leaves out
    assert one[0, 0] < 0.2 * opened[0, 0] and abs(one[0, 0] / both[0, 0] - 1) < 0.4
    assert abs(one[1, 1] / opened[1, 1] - 1) < 0.05 and 1.0 < one[0, 1] / opened[0, 1] < 1.5
    # the first glazing a ray sees names its group
    assert engine.seen_group([3.3, 1.2, 1.2], [[0, -1, 0.1], [0, 0, 1]]).tolist() == [0, -1]


@pytest.fixture(scope="module")
def view_fields_case(office_scene):
    """The default office's south desk with the quick preset: its open lightfield and the
    fields with the south and the west group closed; twelve sunny winter hours (the sun low
    in the south) and four of June."""
    from rtvcore.engine import EngineSettings
    from rtvcore.engine.embree import EmbreeEngine
    from rtvcore.settings.presets import PRESETS
    from rtvcore.sampling.lightfield import make_point_lightfield
    from rtvcore.sampling.samplers import LightfieldSettings, sample_sky
    from rtvcore.shading import state_engine
    from rtvcore.sky.annual import build_sky
    from rtvcore.sky.weather import read_epw
    from rtvcore.sampling.samplers import sample_sun_share
    from rtvcore.sky.annual import view_suns
    from conftest import EPW_TMY3
    acc = PRESETS["quick"]
    sky = build_sky(read_epw(EPW_TMY3), 1)
    sky.suns = view_suns(sky, acc.view_sun_spacing)
    eng = EmbreeEngine(office_scene, EngineSettings.from_accuracy(acc, 1))
    eng.set_window_groups([["glass_south"], ["glass_west"]])
    shading = _two_groups()
    pos = np.array([3.3, 1.2, 1.2])
    h = sky.analysis_hours
    winter = h[np.isin(sky.month[h], [11, 12, 1]) & (sky.direct_normal[h] > 20000)]
    hours = np.sort(np.concatenate([winter[np.linspace(0, len(winter) - 1, 12).astype(int)],
                                    h[sky.month[h] == 6][::60][:4]]))
    ls = LightfieldSettings.from_accuracy(acc)
    need = np.unique(sky.suns.hour_sun[hours])
    need = need[need >= 0]
    fields = {}
    for name, states in (("open", [0, 0]), ("south.1", [1, 0]), ("west.1", [0, 1])):
        e = state_engine(eng, shading, states)
        lf = make_point_lightfield("desk", pos, sample_sky(e, pos, ls))
        sample_sun_share(e, lf, sky.suns, need, sky.mf, ls)
        fields[name] = lf
    return eng, shading, fields, sky, pos, hours


def test_operated_glare_takes_each_hours_field_and_discs(view_fields_case):
    """All open: the open lightfield's glare, bit for bit; the south group closed: its shade
    field's glare with the discs of the closed engine, which shows no sun through the
    diffusing shade, so every sunny hour looking at the window reads less glare."""
    from rtvcore.metrics.annual_glare import annual_view_glare
    from rtvcore.shading import state_engine
    from rtvcore.steps.view_glare import operated_view_glare
    from rtvcore.metrics.annual_glare import sun_discs
    eng, shading, fields, sky, pos, hours = view_fields_case
    dirs, up = np.array([[0.0, -1.0, 0.0]]), np.array([0.0, 0.0, 1.0])
    sd, dni = sky.sun_direction[hours], sky.direct_normal[hours]
    zero = np.zeros((2, len(hours)), dtype=np.int8)
    opened = operated_view_glare(eng, fields, shading, zero, sky, pos, dirs, up, hours)
    ref = annual_view_glare(fields["open"], sky, dirs, up, hours=hours, **sun_discs(eng, pos, sd, dni))
    assert np.array_equal(opened["dgp"], ref["dgp"], equal_nan=True)
    # half the hours with the south shade down
    states = zero.copy()
    states[0, ::2] = 1
    mixed = operated_view_glare(eng, fields, shading, states, sky, pos, dirs, up, hours)
    closed_eng = state_engine(eng, shading, [1, 0])
    discs = sun_discs(closed_eng, pos, sd[::2], dni[::2])
    # no sun through the diffusing shade (the west window's sun stays)
    through_south = (eng.seen_group(pos, sd[::2]) == 0) & (sun_discs(eng, pos, sd[::2])["disc"][1] > 0)
    assert through_south.any() and discs["disc"][0][through_south].max() == 0.0
    ref_closed = annual_view_glare(fields["south.1"], sky, dirs, up, hours=hours[::2], **discs)
    assert np.array_equal(mixed["dgp"][:, ::2], ref_closed["dgp"], equal_nan=True)
    # (the sky products of another set of hours: float32 rounding apart)
    assert np.allclose(mixed["dgp"][:, 1::2], opened["dgp"][:, 1::2], rtol=1e-5, equal_nan=True)
    sunny = through_south
    assert sunny.sum() >= 3
    assert (mixed["dgp"][0, ::2][sunny] < opened["dgp"][0, ::2][sunny]).all()
    assert (mixed["ev"][0, ::2][sunny] < 0.3 * opened["ev"][0, ::2][sunny]).all()


def test_two_groups_closed_superpose_their_fields(view_fields_case):
    """Both groups closed: the sum of the one-group fields less the open one; its Ev is that
    sum of the three fields' Ev (the superposition is linear where no glazing is seen, and a
    group's own field where its glazing is)."""
    from rtvcore.sampling.superposed import SuperposedLightfield
    from rtvcore.steps.view_glare import operated_view_glare
    eng, shading, fields, sky, pos, hours = view_fields_case
    dirs, up = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0]]), np.array([0.0, 0.0, 1.0])
    ev = {}
    for name, combo in (("open", [0, 0]), ("south", [1, 0]), ("west", [0, 1]), ("both", [1, 1])):
        states = np.repeat(np.array(combo, dtype=np.int8)[:, None], len(hours), axis=1)
        ev[name] = operated_view_glare(eng, fields, shading, states, sky, pos, dirs, up, hours)["ev"]
    linear = ev["south"] + ev["west"] - ev["open"]
    lit = linear > 50
    assert lit.sum() >= 10
    # (per hour within the quick preset's noise: the fields' samples differ)
    assert abs(ev["both"][lit].sum() / linear[lit].sum() - 1) < 0.05
    assert np.median(np.abs(ev["both"][lit] / linear[lit] - 1)) < 0.25
    assert (ev["both"][0] < 0.3 * ev["open"][0]).all()
    # a combination sampled as it is takes the place of the superposition
    both = dict(fields, **{"south.1+west.1": fields["west.1"]})
    states = np.ones((2, len(hours)), dtype=np.int8)
    as_sampled = operated_view_glare(eng, both, shading, states, sky, pos, dirs, up, hours)["ev"]
    from rtvcore.metrics.annual_glare import annual_view_glare
    from rtvcore.shading import state_engine
    from rtvcore.metrics.annual_glare import sun_discs
    d = sun_discs(state_engine(eng, shading, [1, 1]), pos, sky.sun_direction[hours],
                  sky.direct_normal[hours])
    assert np.array_equal(as_sampled, annual_view_glare(fields["west.1"], sky, dirs, up,
                                                        hours=hours, **d)["ev"], equal_nan=True)
    # a first field without the hour's sun (a state that stops it) takes the sun layer of the
    # field that has it: the sun's energy (radiance times solid angle) is kept
    import dataclasses
    west = fields["west.1"]
    sun = next(iter(west.suns))
    bare = dataclasses.replace(fields["south.1"], suns={})
    sup = SuperposedLightfield([bare, west], [1.0, 0.0], lambda d: np.full(len(d), -1))
    d, om, idx, v = sup.sun_layer(sun, direct=False)
    assert idx.max() < len(bare.sky.directions)
    wd, wom, _, wv = west.sun_layer(sun, direct=False)
    assert (om * v).sum() == 0.0                    # weight 0 on the field that has the sun
    sup = SuperposedLightfield([bare, west], [0.0, 1.0], lambda d: np.full(len(d), -1))
    d, om, idx, v = sup.sun_layer(sun, direct=False)
    assert np.isclose((om * v).sum(), (wom * wv).sum(), rtol=1e-6)
    # a weight per field, an owner per direction
    with pytest.raises(ValueError, match="one weight per field"):
        SuperposedLightfield([fields["open"]], [1.0, 2.0], lambda d: np.zeros(len(d), int))


def test_a_material_state_is_the_scene_with_that_material_on_the_groups_glazing(tmp_path, engine):
    """The south group in a state given as a material (the office's translucent skylight
    panel, a trans) traces exactly as the office compiled with that material on the south
    window: same triangles, same seeds."""
    from rtvcore.engine.embree import EmbreeEngine
    from rtvcore.scene.model import compile_scene
    from rtvcore.shading import GroupShading, ShadeState, state_engine
    text = (REPO / "config" / "scene" / "office.rad").read_text()
    assert "glass_south polygon window_south" in text
    path = tmp_path / "office_panel.rad"
    path.write_text(text.replace("glass_south polygon window_south", "skylight_trans polygon window_south"))
    ref = EmbreeEngine(compile_scene([str(path)]), engine.settings)
    ref.set_window_groups([["skylight_trans"], ["glass_west"]])
    shading = [GroupShading("south", (ShadeState("panel", None, material="skylight_trans"),)),
               GroupShading("west", (ShadeState("closed", 0.05),))]
    ours = state_engine(engine, shading, [1, 0])
    assert (ours.tri_group == engine.tri_group).all()
    pos = np.array([[3.0, 1.5, 0.76], [6.0, 4.0, 0.76]])
    nrm = np.tile([0.0, 0.0, 1.0], (2, 1))
    a = ours.sensor_sky_coefficients(pos, nrm, seed=5)
    b = ref.sensor_sky_coefficients(pos, nrm, seed=5)
    assert np.allclose(a, b, rtol=1e-6, atol=1e-9) and a.sum() > 0
    opened = engine.sensor_sky_coefficients(pos, nrm, seed=5)
    assert not np.allclose(a, opened, rtol=0.05)
    # a material and a diffusing shade at once; an unknown material is named
    both = state_engine(engine, shading, [1, 1])
    assert both._lobes["td"][engine.tri_group == 1].max() == 0.05
    from rtvcore.errors import InputError
    bad = [GroupShading("south", (ShadeState("x", None, material="nothing"),)), shading[1]]
    with pytest.raises(InputError, match="shade state material 'nothing' is not defined"):
        state_engine(engine, bad, [1, 0])


@pytest.mark.parametrize("state, message", [
    ({"name": "panel", "material": "no_such"}, r"states\[0\].material: 'no_such' is not defined"),
    ({"name": "panel", "material": "skylight_trans", "reflectance": 0.3},
     "takes its reflectance from the material"),
])
def test_material_states_are_checked_at_planning(state, message):
    import yaml
    from rtvcore.settings.config import ConfigError, check_files, validate_config
    cfg = yaml.safe_load((REPO / ".test" / "config.yaml").read_text())
    cfg["window_groups"][0]["states"] = [state]
    with pytest.raises(ConfigError, match=message):
        check_files(validate_config(cfg), REPO)


def test_a_lightfield_grid_with_operated_shades_needs_an_illuminance_grid_and_embree():
    import yaml
    from rtvcore.settings.config import ConfigError, validate_config
    cfg = yaml.safe_load((REPO / ".test" / "config.yaml").read_text())
    next(g for g in cfg["grids"] if g.get("mode") == "lightfield")["shades"] = "operated"
    validate_config(cfg)                                  # the .test study has desk_row
    with pytest.raises(ConfigError, match=r"shades: operated takes the window groups' states"):
        validate_config({**cfg, "grids": [g for g in cfg["grids"] if g.get("mode") == "lightfield"]})
    with pytest.raises(ConfigError, match="which engine: radiance does not compute"):
        validate_config({**cfg, "engine": "radiance"})
    with pytest.raises(ConfigError, match=r"grids\[0\].shades: view directions and glare apply"):
        validate_config({**cfg, "grids": [{**cfg["grids"][0], "shades": "operated"}]})


def test_a_brtdfunc_roller_shade_state_is_the_room_with_that_shade_as_its_pane(tmp_path):
    """The facade cases' roller shade (a BRTDfunc of the Roos model from a .cal file) as the
    state of the genbox south room's window traces exactly as the room compiled with the
    roller on its pane, sky and sun alike."""
    from rtvcore.engine import EngineSettings
    from rtvcore.engine.embree import EmbreeEngine
    from rtvcore.scene.model import compile_scene
    from rtvcore.shading import GroupShading, ShadeState, state_engine
    from rtvcore.validation.facade_cases import ROLLER, ROLLER_CAL, SOUTH_ROOM
    material = ROLLER[:ROLLER.index("roller polygon")]
    (tmp_path / "roller.cal").write_text(ROLLER_CAL)
    (tmp_path / "room.rad").write_text(material + SOUTH_ROOM)
    pane = "pane polygon window"
    assert pane in SOUTH_ROOM
    (tmp_path / "shaded.rad").write_text(material + SOUTH_ROOM.replace(pane, "roller polygon window"))
    settings = EngineSettings(bounces=2, sensor_samples=256, seed=2)
    room = EmbreeEngine(compile_scene([str(tmp_path / "room.rad")]), settings)
    room.set_window_groups([["pane"]])
    ref = EmbreeEngine(compile_scene([str(tmp_path / "shaded.rad")]), settings)
    ref.set_window_groups([["roller"]])
    ours = state_engine(room, [GroupShading("window", (ShadeState("roller", None, material="roller"),))], [1])
    pos, nrm = np.array([[2.5, 2.5, 0.76], [1.0, 6.0, 0.76]]), np.tile([0.0, 0.0, 1.0], (2, 1))
    sun = np.array([0.0, -0.8, 0.6])
    assert np.allclose(ours.sensor_sky_coefficients(pos, nrm, seed=4),
                       ref.sensor_sky_coefficients(pos, nrm, seed=4), rtol=1e-6, atol=1e-9)
    a, b = ours.sensor_sun(pos, nrm, sun, seed=4), ref.sensor_sun(pos, nrm, sun, seed=4)
    assert np.allclose(a, b, rtol=1e-6, atol=1e-9) and np.max(a) > 0
    # the sun seen through the shade's openness: a disc behind it, as the compiled room's
    assert np.allclose(ours.disc_view([2.5, 2.5, 1.2], sun[None])[0],
                       ref.disc_view([2.5, 2.5, 1.2], sun[None])[0])
