"""Numerical stability at the extremes, bad input, faults and security (issue 9)."""

import re
import signal
import subprocess
import sys
import time

import h5py
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from rtvcore.metrics.annual_glare import hourly_view_metrics
from rtvcore.settings.config import validate_config
from rtvcore.engine import EngineSettings, make_engine
from rtvcore.errors import ConfigError, InputError
from rtvcore.sampling.lightfield import make_point_lightfield, read_lightfields, voronoi_solid_angles, write_lightfields
from rtvcore.sky.perez import patch_luminance, sky_conditions
from rtvcore.scene.radfile import parse_text
from rtvcore.sampling.fields import SkyField
from rtvcore.scene.model import compile_scene
from rtvcore.sky.skypatches import sky_patches
from rtvcore.sky.weather import read_epw

from conftest import EPW_TMY3, REPO, write
from helpers_epw import DNI, epw_lines, set_field, write_epw

BLACK = "void plastic black\n0\n0\n5 0 0 0 0 0\n"


def sphere_samples(n=4000, seed=0):
    d = np.random.default_rng(seed).normal(size=(n, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    return d, voronoi_solid_angles(d)


# ---- luminance extremes ---------------------------------------------------------

def test_billion_candela_sun_disc_in_view():
    d, om = sphere_samples()
    lum = np.full((len(d), 3), 200.0)
    i = np.argmax(d @ np.array([0, 1.0, 0]))
    lum[i] = [1e9, 1e9, 0]
    lum[:, 2] = 0.0  # a night hour: everything black
    m = hourly_view_metrics(d, om, lum, [0, 1, 0], [0, 0, 1])
    assert np.all(np.isfinite(m["ev"])) and m["ev"][0] > 1e9 * om[i] * 0.99
    assert m["dgp"][0] == 1.0 and np.isfinite(m["ugr"][0])
    # night: Ev 0, DGP and UGR undefined (NaN), never a fake number
    assert m["ev"][2] == 0 and np.isnan(m["dgp"][2]) and np.isnan(m["ugr"][2])
    # float32 luminance in, float64 sums: same result as float64 in
    m32 = hourly_view_metrics(d, om, lum.astype(np.float32), [0, 1, 0], [0, 0, 1])
    assert np.allclose(m32["ev"], m["ev"], rtol=1e-6)


def test_near_zero_illuminance_and_no_source():
    d, om = sphere_samples()
    m = hourly_view_metrics(d, om, np.full((len(d), 1), 1e-9), [0, 1, 0], [0, 0, 1], low_light=True)
    assert np.isfinite(m["dgp"][0]) and 0 <= m["dgp"][0] < 0.2 and m["ugr"][0] == 0.0  # no source: 0


def test_single_sample_and_tiny_solid_angles():
    assert voronoi_solid_angles(np.array([[0, 0, 1.0]])).tolist() == [4 * np.pi]
    d, om = sphere_samples(20000)
    assert om.min() > 0 and om.sum() == pytest.approx(4 * np.pi, rel=1e-9)
    clustered = np.concatenate([d[:100], d[:1] + 1e-7 * np.random.default_rng(1).normal(size=(50, 3))])
    om2 = voronoi_solid_angles(clustered / np.linalg.norm(clustered, axis=1, keepdims=True))
    assert np.all(np.isfinite(om2)) and om2.sum() == pytest.approx(4 * np.pi, rel=1e-6)


def test_mf6_sky_is_finite_and_conserves_diffuse():
    p = sky_patches(6)
    for alt in (0.5, 30.0, 89.0):
        cond = sky_conditions([700.0], [120.0], [alt], [172], [11.0])
        lum = patch_luminance(cond, [180.0], p, 0.2, [alt])
        e = lum[0, 1:].astype(np.float64) @ (p.solid_angle[1:] * np.sin(p.altitude[1:]))
        assert np.all(np.isfinite(lum)) and e == pytest.approx(cond.diffuse_illuminance[0], rel=1e-5)


@pytest.mark.parametrize("altitude, expect", [(0.5, True), (2.0, True), (-0.3, False)])
def test_beam_at_the_horizon(tmp_path, altitude, expect):
    scene = compile_scene([str(write(tmp_path / "g.rad", BLACK + "black polygon f\n0\n0\n12 -1 -1 -5 1 -1 -5 1 1 -5 -1 1 -5\n"))])
    eng = make_engine("embree", scene)
    a = np.radians(altitude)
    sun = np.array([[0, np.cos(a), np.sin(a)]])
    e = eng.direct_sun(np.zeros((1, 3)), np.array([[0, 1.0, 0]]), sun)[0, 0]
    assert np.isfinite(e) and (e == pytest.approx(np.cos(a)) if expect else e == 0)


# ---- geometry extremes ------------------------------------------------------------

def test_building_far_from_the_origin_gives_the_same_light(tmp_path):
    pytest.importorskip("pyradiance")
    # an open-topped box: a sensor sees the sky through the roof opening only
    text = BLACK + "black polygon floor\n0\n0\n12 0 0 0 4 0 0 4 4 0 0 4 0\n"
    walls = ["0 0 0 4 0 0 4 0 3 0 0 3", "4 0 0 4 4 0 4 4 3 4 0 3", "4 4 0 0 4 0 0 4 3 4 4 3",
             "0 4 0 0 0 0 0 0 3 0 4 3"]
    text += "".join(f"black polygon w{i}\n0\n0\n12 {w}\n" for i, w in enumerate(walls))
    near = compile_scene([str(write(tmp_path / "near.rad", text))])
    off = np.array([1.2e5, -3.4e5, 50.0])
    far_text = re.sub(r"12 ([-\d. ]+)\n", lambda m: "12 " + " ".join(
        f"{float(v) + off[k % 3]:.4f}" for k, v in enumerate(m.group(1).split())) + "\n", text)
    far = compile_scene([str(write(tmp_path / "far.rad", far_text))])
    st_ = EngineSettings(mf=1, sensor_samples=4096, bounces=0, seed=3)
    p = np.array([[2.0, 2.0, 1.0]])
    a = make_engine("embree", near, st_).sensor_sky_coefficients(p, [[0, 0, 1.0]])
    b = make_engine("embree", far, st_).sensor_sky_coefficients(p + off, [[0, 0, 1.0]])
    assert np.allclose(a, b, atol=1e-6)  # same seed, same rays: identical light


def test_one_millimetre_gap_and_grazing_rays(tmp_path):
    # a louver blade 1 mm in front of a wall leaves a 1 mm slot open
    text = BLACK + ("black polygon wall\n0\n0\n12 0 0 0 0 0 3 10 0 3 10 0 0\n"
                    "black polygon blade\n0\n0\n12 0 -0.001 1 10 -0.001 1 10 -0.3 1 0 -0.3 1\n")
    scene = compile_scene([str(write(tmp_path / "gap.rad", text))])
    eng = make_engine("embree", scene)
    o = np.array([[5, -0.0005, 0.5], [5, -0.0005, 0.5], [5, -0.5, 0.5]])
    d = np.array([[0, 0, 1.0], [0, -0.002, 1.0], [0, 1.0, 1e-9]])
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    _, tri = eng.intersect(o, d)
    assert tri[0] == -1                       # straight up through the 1 mm slot
    assert tri[1] >= 0                        # tilted 2 mrad towards the blade: it hits the blade
    assert tri[2] >= 0 and scene.surfaces[scene.surface_index[tri[2]]] == "wall"  # grazing the blade plane


def test_accuracy_setting_at_both_ends(office_scene):
    from rtvcore.sampling.samplers import LightfieldSettings, sample_sky
    from rtvcore.sampling.wavelet_sampler import SamplerSettings
    eng = make_engine("embree", office_scene, EngineSettings(mf=1, bounces=1))
    p = np.array([6.0, 4.0, 1.2])
    counts = []
    for thr in (10.0, 0.01):
        s = sample_sky(eng, p, LightfieldSettings(sky=SamplerSettings(8, 4, thr, 1), ray_samples=4,
                                                  coarse_factor=1))
        lf = make_point_lightfield("p", p, s)
        assert np.isfinite(lf.sky_omega).all() and lf.sky_omega.sum() == pytest.approx(4 * np.pi, rel=1e-4)
        counts.append(len(s.directions))
    assert counts[0] <= counts[1]  # (in this scene the per-level budget binds at both ends)


# ---- bad input: errors name the place, exit non-zero, leave no output ---------------------

def test_bad_epw_cli_exits_nonzero_without_output(tmp_path):
    lines = epw_lines()
    lines[8 + 20] = set_field(lines[8 + 20], DNI, "nan")
    bad = write_epw(tmp_path / "bad.epw", lines)
    out = tmp_path / "sky.h5"
    proc = subprocess.run([sys.executable, "-m", "rtvcore.cli", "sky", str(bad), "-o", str(out)],
                          capture_output=True, text=True)
    assert proc.returncode == 2 and "bad.epw:29" in proc.stderr and not out.exists()
    assert not list(tmp_path.glob(".*tmp"))


def test_unknown_material_and_missing_scene_cli(tmp_path):
    f = write(tmp_path / "s.rad", "void plasticc p\n0\n0\n5 1 1 1 0 0\n")
    proc = subprocess.run([sys.executable, "-m", "rtvcore.cli", "scene", "compile", str(f), "-o",
                           str(tmp_path / "s.h5")], capture_output=True, text=True)
    assert proc.returncode == 2 and "s.rad:1: unknown primitive type 'plasticc'" in proc.stderr
    assert not (tmp_path / "s.h5").exists()
    proc = subprocess.run([sys.executable, "-m", "rtvcore.cli", "scene", "compile",
                           str(tmp_path / "none.rad"), "-o", str(tmp_path / "s.h5")],
                          capture_output=True, text=True)
    assert proc.returncode == 2 and "scene file not found" in proc.stderr


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.text(alphabet=st.sampled_from(list("void plastic polygon glass 0123456789.-!#\n\t")), max_size=300))
def test_parser_fuzz_raises_only_input_errors(text):
    try:
        parse_text(text, "fuzz.rad")
    except InputError:
        pass


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow,
                                                                 HealthCheck.function_scoped_fixture])
@given(line=st.integers(0, 8760 + 7), field=st.integers(0, 34),
       value=st.sampled_from(["", "x", "nan", "-999", "9999", "1e40", ",,", "  "]))
def test_epw_fuzz_raises_only_input_errors(tmp_path, line, field, value):
    lines = epw_lines()
    if line < 8:
        lines[line] = lines[line][: len(lines[line]) // 2] + value
    else:
        lines[line] = set_field(lines[line], field, value)
    path = write_epw(tmp_path / "f.epw", lines)
    try:
        w = read_epw(path)
        assert np.all(np.isfinite(w.dni)) and np.all(w.dni >= 0)
    except InputError:
        pass


CONFIG_VALUES = st.recursive(st.none() | st.booleans() | st.integers(-5, 5) | st.floats(allow_nan=True)
                             | st.text(max_size=5), lambda c: st.lists(c, max_size=3)
                             | st.dictionaries(st.text(max_size=5), c, max_size=3), max_leaves=6)


@settings(max_examples=150, deadline=None)
@given(key=st.sampled_from(["study", "engine", "scene", "weather", "site", "sky", "schedule", "grids",
                            "views", "accuracy", "chunks", "outputs", "extra"]), value=CONFIG_VALUES)
def test_config_fuzz_raises_only_config_errors(key, value):
    import yaml
    cfg = yaml.safe_load((REPO / "config" / "config.yaml").read_text())
    cfg[key] = value
    try:
        validate_config(cfg)
    except ConfigError as exc:
        assert str(exc).startswith("config")


# ---- faults ----------------------------------------------------------------------

def test_killed_write_leaves_nothing_trusted_and_rerun_matches(tmp_path):
    out = tmp_path / "sky.h5"
    args = [sys.executable, "-m", "rtvcore.cli", "sky", str(EPW_TMY3), "--mf", "6", "-o", str(out)]
    proc = subprocess.Popen(args, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    time.sleep(2.5)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    assert not out.exists()  # at most a hidden temporary file, never the final name
    subprocess.run(args, check=True, capture_output=True)
    first = h5py.File(out, "r")["sky/patch_luminance"][()]
    subprocess.run(args, check=True, capture_output=True)
    assert np.array_equal(first, h5py.File(out, "r")["sky/patch_luminance"][()])


def test_truncated_and_foreign_lightfields_are_refused(tmp_path):
    sky = SkyField(np.array([[0, 0, 1.0], [0, 0, -1.0], [1, 0, 0], [0, 1, 0]], dtype=np.float32),
                   __import__("scipy").sparse.csr_matrix(np.eye(4, 10, dtype=np.float32)), np.zeros(4, np.int8))
    lf = make_point_lightfield("p", [0, 0, 0], sky)
    write_lightfields(tmp_path / "lf.h5", [lf], {"scene_hash": "a" * 64})
    raw = (tmp_path / "lf.h5").read_bytes()
    (tmp_path / "cut.h5").write_bytes(raw[: len(raw) // 3])
    with pytest.raises(InputError, match="cut.h5"):
        read_lightfields(tmp_path / "cut.h5")
    with h5py.File(tmp_path / "lf.h5", "a") as f:
        f.attrs["schema_version"] = 99
    with pytest.raises(InputError, match="schema version"):
        read_lightfields(tmp_path / "lf.h5")


# ---- security ------------------------------------------------------------------------

def test_no_pickle_eval_or_unsafe_yaml_in_the_package():
    src = "\n".join(p.read_text() for p in (REPO / "rtvcore").rglob("*.py"))
    src += (REPO / "Snakefile").read_text() + "".join(p.read_text() for p in (REPO / "workflow").rglob("*.smk"))
    assert "import pickle" not in src and "pickle.load" not in src
    assert not re.search(r"(?<![\w.])eval\(", src) and "exec(" not in src
    assert not re.search(r"yaml\.load\(", src) and "yaml.unsafe_load" not in src
