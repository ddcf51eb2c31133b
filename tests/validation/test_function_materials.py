"""``BRTDfunc`` materials and Radiance's function-file language in the Embree engine.

The evaluator must give what Radiance's own ``rcalc`` gives for the same definitions (with
``rayinit.cal``); a roller shade as a ``BRTDfunc`` whose openness and scattered transmission
follow the Roos model from a ``.cal`` file (the facade case's) must give, ray by ray, what
``rtrace -ab 0`` gives under a sun source (the shade's luminance from its diffuse and
directional-diffuse transmission, the sun disc through its openness), and behind it the
illuminance ``rtrace -I -ab 1`` gives.
"""

import subprocess

import numpy as np
import pytest

from rtvcore.engine import EngineSettings, make_engine
from rtvcore.errors import InputError
from rtvcore.scene import calfile
from rtvcore.scene.model import Scene, compile_scene
from rtvcore.sky.solar import SUN_SOLID_ANGLE
from rtvcore.validation.facade_cases import ROLLER_CAL

from conftest import write

#: a horizontal panel of the facade case's roller fabric 1 m above the origin
PANEL = ("void BRTDfunc roller\n10 0 0 0 tdd tdd tdd tsun tsun tsun roller.cal\n0\n"
         "17 .55 .55 .55 .5 .5 .5 .06 .06 .06 .05 .16 .9 4 8 .6 2 6\n"
         "roller polygon panel\n0\n0\n12 -5 -5 1 5 -5 1 5 5 1 -5 5 1\n")
#: definitions that use every construct: parameters naming functions, ^ and unary minus,
#: if, select, the library and rayinit.cal's functions
DEFINITIONS = """
f(x) = if(x - .5, sqrt(x), -x^2);
g(a, b) = max(a, b) * min(a, b) + abs(a - b) / (1 + sq(b));
h = 2^-1^2 + -2^2;
vec(i) = select(i, x1, x2, x1*x2);
k = dot(vec, vec) + cross(3, vec, vec);
tt = Acos(x1) + atan2(x2, x1) + floor(x1*7.3) + log10(x2+1) + exp(-x1) + clip(x2*3-1)
     + mod(x1*5, .7) + tri(x1*3, .5) + rand(x1*10);
out = f(x1) + g(x1, x2) + h + k + tt + select(2, 1, 3, 5) + bound(.2, x1, .6)
      + inside(.3, x1, .7) + noneg(x2 - .5) + and(x1 - .5, x2) + or(x1 - .5, 2)
      + not(x2 - .5) + hermite(0, 1, .5, .2, x1) + linterp(x2, 1, 3);
"""


def _env():
    from rtvcore.scene.radfile import radiance_bin_env
    return radiance_bin_env()


def _sun(alt: float, az: float) -> np.ndarray:
    a, z = np.radians(alt), np.radians(az)
    return np.array([-np.sin(z) * np.cos(a), -np.cos(z) * np.cos(a), np.sin(a)])


def _rtrace(folder, sun, rays: np.ndarray, options=("-ab", "0"), irradiance=False) -> np.ndarray:
    """rtrace of ``rays`` (n, 6) in the panel scene under a sun source of radiance 1e6,
    photopic, per unit radiance."""
    (folder / "sun.rad").write_text("void light solar\n0\n0\n3 1e6 1e6 1e6\nsolar source sun\n"
                                    f"0\n0\n4 {sun[0]:.9f} {sun[1]:.9f} {sun[2]:.9f} 0.533\n")
    env = _env()
    with open(folder / "s.oct", "wb") as f:
        subprocess.run(["oconv", "panel.rad", "sun.rad"], stdout=f, env=env, cwd=folder, check=True)
    text = "\n".join(" ".join(f"{x:.9f}" for x in r) for r in rays) + "\n"
    args = ["rtrace", "-h", "-lr", "8", *options, *(["-I"] if irradiance else []), "s.oct"]
    out = subprocess.run(args, input=text, capture_output=True, text=True, env=env, cwd=folder,
                         check=True).stdout
    rgb = np.array(out.split(), dtype=float).reshape(-1, 3)
    return rgb @ [0.265, 0.670, 0.065] / 1e6


@pytest.fixture
def panel(tmp_path):
    (tmp_path / "roller.cal").write_text(ROLLER_CAL)
    write(tmp_path / "panel.rad", PANEL)
    return tmp_path


def test_the_evaluator_matches_rcalc():
    pytest.importorskip("pyradiance")
    x = np.random.default_rng(1).random((50, 2))
    text = "\n".join(f"{a} {b}" for a, b in x)
    out = subprocess.run(["rcalc", "-f", "rayinit.cal", "-e", DEFINITIONS.replace("\n", " ")
                          + "x1=$1; x2=$2; $1=out;"], input=text, capture_output=True, text=True,
                         env=_env(), check=True).stdout
    ref = np.array(out.split(), dtype=float)
    ev = calfile.Evaluator(calfile.parse(DEFINITIONS), {"x1": x[:, 0], "x2": x[:, 1]}, (), 50)
    np.testing.assert_allclose(ev.value("out"), ref, rtol=1e-6, atol=1e-6)


def test_bad_function_files_are_refused_naming_the_place(tmp_path):
    with pytest.raises(InputError, match=r"f.cal:2: function file: unexpected"):
        calfile.parse("a = 1;\nb = (2 + ;\n", "f.cal")
    (tmp_path / "roller.cal").write_text("tdd = openness * 2;\n")
    write(tmp_path / "panel.rad", PANEL)
    with pytest.raises(InputError, match=r"panel.rad:1: BRTDfunc 'roller'.*'openness' is not defined"):
        compile_scene([str(tmp_path / "panel.rad")])
    (tmp_path / "roller.cal").unlink()
    with pytest.raises(InputError, match=r"function file 'roller.cal' not found"):
        compile_scene([str(tmp_path / "panel.rad")])


def test_a_roller_shade_brtdfunc_matches_rtrace_ray_by_ray(panel):
    pytest.importorskip("pyradiance")
    scene = compile_scene([str(panel / "panel.rad")])
    scene.write(panel / "scene.h5")   # the function file travels with the compiled scene
    (panel / "roller.cal").rename(panel / "moved.cal")
    eng = make_engine("embree", Scene.read(panel / "scene.h5"), EngineSettings(ray_samples=16))
    (panel / "moved.cal").rename(panel / "roller.cal")
    o = np.array([0.3, 0.2, 0.0])
    for alt, az in ((50, 170), (25, 240), (70, 100)):
        sun = _sun(alt, az)
        dirs = np.array([[0, 0, 1.0], [0.3, 0.1, 1.0], [-0.5, 0.4, 0.8], [0.2, -0.7, 0.5]])
        dirs /= np.linalg.norm(dirs, axis=1, keepdims=True)
        rays = np.hstack([np.repeat(o[None], len(dirs) + 1, 0), np.vstack([dirs, sun])])
        ref = _rtrace(panel, sun, rays)
        # the fabric's luminance (diffuse + directional-diffuse transmission of the sun)
        ours = eng.radiance(np.repeat(o[None], len(dirs), 0), dirs, np.zeros(eng.patches.n),
                            sun=sun, dni=SUN_SOLID_ANGLE)
        np.testing.assert_allclose(ours, ref[:-1], rtol=1e-4)
        # the sun disc through the openness (exact, the beam)
        disc = eng.sun_disc_radiance(o, sun[None], sun)[0] * SUN_SOLID_ANGLE
        np.testing.assert_allclose(disc, ref[-1], rtol=1e-3)
        assert 0.01 < disc < 0.05


def test_the_illuminance_behind_a_roller_shade_matches_rtrace(panel):
    pytest.importorskip("pyradiance")
    scene = compile_scene([str(panel / "panel.rad")])
    eng = make_engine("embree", scene, EngineSettings(sensor_samples=4096, bounces=1))
    sun = _sun(40, 200)
    pos = np.array([[0.0, 0.0, 0.0], [1.0, -1.0, 0.5]])
    nrm = np.array([[0.0, 0.0, 1.0], [0.0, 0.6, 0.8]])
    ref = _rtrace(panel, sun, np.hstack([pos, nrm]),
                  ("-ab", "1", "-ad", "8192", "-aa", "0", "-lw", "1e-6"), irradiance=True)
    ours = eng.sensor_sun(pos, nrm, sun) * SUN_SOLID_ANGLE
    np.testing.assert_allclose(ours, ref, rtol=0.02)
    # the openness' beam alone is most of it, and the fabric's glow adds
    beam = eng.direct_sun(pos, nrm, sun[None])[:, 0] * SUN_SOLID_ANGLE
    assert (beam < ours).all() and (beam > 0.3 * ours).all()
