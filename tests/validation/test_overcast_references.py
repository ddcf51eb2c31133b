"""Illuminance under a CIE overcast sky against converged Radiance (issue 14 items 8 and 9).

Two scenes: the side-lit ``genbox`` room of test_point_check (5 x 10 x 3 m, normals out,
one 3 x 1.5 m window in the 5 m south wall) and the default office.  The sky is the CIE
overcast formula (zenith 1, ground 0.2 x 7 / 9, sharp horizon: ``overcast_sky_description``),
ours the same at the patch centres.
The reference is ``rtrace -I -aa 0 -as 0`` (pure Monte Carlo, the mean of repeated traces;
``rtrace_illuminance``); a sensor's ``-ab`` is the engine's bounces + 1.
"""

import dataclasses
import subprocess

import numpy as np
import pytest

from rtvcore.settings.config import load_config
from rtvcore.engine import make_engine
from rtvcore.sampling.lightfield import voronoi_solid_angles
from rtvcore.settings.jobs import engine_settings, lightfield_settings
from rtvcore.sampling.samplers import sample_sky
from rtvcore.scene.model import compile_scene
from rtvcore.sky.skypatches import sky_patches
from rtvcore.validation.box_room import genbox_room

from conftest import REPO, write
from test_engine import cie_overcast

pytest.importorskip("pyradiance")


def overcast(mf: int = 4) -> np.ndarray:
    """CIE overcast patch luminances, zenith 1, ground 0.2 x the horizontal illuminance / pi."""
    lum = cie_overcast(sky_patches(mf))
    lum[0] = 0.2 * 7 / 9
    return lum


@pytest.fixture(scope="module")
def scenes(tmp_path_factory):
    """name -> (compiled scene, Radiance octree with the overcast sky)."""
    from rtvcore.scene.radfile import radiance_bin_env
    from rtvcore.validation.radiance_reference import overcast_sky_description
    d = tmp_path_factory.mktemp("overcast")
    env = radiance_bin_env()
    sky = write(d / "sky.rad", overcast_sky_description(0.2, d))
    files = {"room": [str(write(d / "room.rad", genbox_room(outward=True, glass=True)))],
             "office": [str(REPO / "config" / "scene" / "office.rad")]}
    out = {}
    for name, f in files.items():
        with open(d / f"{name}.oct", "wb") as o:
            subprocess.run(["oconv", *f, str(sky)], stdout=o, env=env, check=True)
        out[name] = (compile_scene(f), d / f"{name}.oct")
    return out


@pytest.fixture(scope="module")
def default_cfg():
    return load_config(REPO / "config" / "config.yaml")


def radiance(octree, positions, normals, ab, repeats=32):
    """rtrace -I per sensor, (n,), and the relative standard error of their sum."""
    from rtvcore.validation.radiance_reference import rtrace_illuminance
    mean, se = rtrace_illuminance(octree, positions, normals, ab, ad=1024, repeats=repeats)
    return mean, float(np.sqrt(np.sum(se ** 2)) / mean.sum())


@pytest.mark.parametrize("name, points", [
    ("room", [[1.5, 8.0, 0.76], [3.5, 8.0, 0.76], [1.5, 9.0, 0.76], [3.5, 9.0, 0.76]]),
    ("office", [[6.0, 7.4, 0.76], [2.0, 7.4, 0.76]]),   # the office's north side
])
def test_default_bounces_reach_the_back_of_deep_rooms(scenes, default_cfg, name, points):
    """Work-plane illuminance of the default preset at the back of the room (8-9 m from the
    window) and of the office (6.6 m) within 5 % of converged Radiance on average (-ab 9;
    measured -2.6 % and +0.2 %, Radiance's standard error 1 % and 0.4 %).  At the former 3
    bounces: -18 % and -5 %."""
    scene, octree = scenes[name]
    pos, up = np.array(points), np.tile([0.0, 0.0, 1.0], (len(points), 1))
    settings = dataclasses.replace(engine_settings(default_cfg), sensor_samples=131072)
    ours = make_engine("embree", scene, settings).sensor_sky_coefficients(pos, up).astype(np.float64) @ overcast()
    ref, rel_se = radiance(octree, pos, up, 9, repeats=48 if name == "room" else 32)
    assert rel_se < 0.012
    assert ours.mean() / ref.mean() == pytest.approx(1.0, abs=0.05), ours / ref


def lightfield_ev(engine, point, direction, cfg, seed):
    ls = lightfield_settings(cfg)
    ls = dataclasses.replace(ls, sky=dataclasses.replace(ls.sky, seed=seed))
    sky = sample_sky(engine, point, ls)
    d = sky.directions.astype(np.float64)
    cos = d @ direction
    return float(np.sum(np.where(cos > 0, voronoi_solid_angles(d) * cos * (sky.coefficients @ overcast()), 0)))


def test_view_of_interreflected_light_only_is_unbiased(scenes, default_cfg):
    """The back of the room seen from 7 m, facing away from the window (only interreflected
    light in view): the sky lightfield's Ev, mean of 4 lightfields, within 6 % of rtrace -I
    (measured -0.6 to +3.4 % over Radiance runs, its standard error 0.8 %).

    Before the sampler rendered its chosen directions a second time (``render_again``) the
    lightfield read 22 % low here (24-36 % in the box room of bench_view_ev.py): samples whose noisy value stood out lost solid angle to the
    refinement they caused.  3 bounces (the bias is the sampler's, and fewer bounces keep
    the noise of this 50x darker view at about 3 % per lightfield).
    """
    scene, octree = scenes["room"]
    point, view = np.array([2.5, 7.0, 1.2]), np.array([0.0, 1.0, 0.0])
    eng = make_engine("embree", scene, dataclasses.replace(engine_settings(default_cfg), bounces=3))
    ev = np.mean([lightfield_ev(eng, point, view, default_cfg, seed) for seed in (1, 2, 3, 4)])
    ref, rel_se = radiance(octree, point[None], view[None], 4, repeats=192)
    assert rel_se < 0.012
    assert ev / ref[0] == pytest.approx(1.0, abs=0.06)


@pytest.mark.parametrize("name, point, view", [
    ("room", [2.5, 2.0, 1.2], [0.0, -1.0, 0.0]),        # the window from 2 m
    ("office", [3.3, 1.2, 1.2], [0.0, -1.0, 0.0]),     # south_desk, window
])
def test_view_ev_of_the_default_preset(scenes, default_cfg, name, point, view):
    """Ev of a view that sees the window, default preset (8 bounces), mean of 2 lightfields,
    within 3 % of ``rtrace -I -ab 9`` (the same interreflections) at the same point."""
    scene, octree = scenes[name]
    point, view = np.array(point), np.array(view)
    eng = make_engine("embree", scene, engine_settings(default_cfg))
    ev = np.mean([lightfield_ev(eng, point, view, default_cfg, seed) for seed in (1, 2)])
    ab = engine_settings(default_cfg).bounces + 1
    ref, rel_se = radiance(octree, point[None], view[None], ab, repeats=32)
    assert rel_se < 0.01
    assert ev / ref[0] == pytest.approx(1.0, abs=0.03)
