"""The Embree engine's variance reduction: Sobol' path sequences and splitting at diffusers.

Both must leave the estimate unbiased and lower the noise; the tests check the
first against analytic values and plain Monte Carlo, the second by a case a
random choice between reflection and transmission cannot pass at the sample
count used.
"""

import numpy as np
import pytest

from rtvcore.engine import EngineSettings, make_engine
from rtvcore.engine.qmc import PathSequence, scrambled_sobol
from rtvcore.sky.skypatches import sky_patches

from conftest import write


def test_path_sequence_is_a_net_per_sensor():
    k, dims, sensors = 1024, 8, 3
    seq = PathSequence(k, dims, sensors, np.random.default_rng(4))
    path = np.tile(np.arange(k), sensors)
    sensor = np.repeat(np.arange(sensors), k)
    u = seq.uniform(path, sensor, 0, dims)          # (dims, sensors k)
    assert u.shape == (dims, sensors * k) and u.min() >= 0 and u.max() < 1
    for s in range(sensors):
        mine = u[:, sensor == s]
        # every one-dimensional projection: one point in each interval of width 1 / k
        for dim in range(dims):
            assert np.array_equal(np.sort(np.floor(mine[dim] * k)), np.arange(k))
        # the sensor direction (first two dimensions): one point in each of 32 x 32 cells
        cells = np.floor(mine[:2] * 32).astype(int)
        assert len(set(zip(cells[0], cells[1]))) == k
    # each sensor's own shift: the sensors' points differ
    assert not np.allclose(u[:, sensor == 0], u[:, sensor == 1])
    # a per-path dimension gives the same numbers as a fixed one
    dim = np.full(len(path), 4)
    assert np.array_equal(seq.uniform(path, sensor, dim, 2), u[4:6])


DIFFUSER = """void trans diffuser
0
0
7 0.85 0.85 0.85 0 0 0.6 0
diffuser polygon panel
0
0
12 -200 -200 1  200 -200 1  200 200 1  -200 200 1
"""


@pytest.mark.parametrize("dims, m, seed", [(1, 0, 3), (2, 4, 1), (8, 7, 5), (22, 10, 9)])
def test_scrambled_sobol_draws_scipys_numbers(dims, m, seed):
    # SciPy's scrambled Sobol' (LMS + digital shift, Joe & Kuo's direction numbers) from the
    # same generator: the same points, and the generator left where SciPy leaves it
    from scipy.stats import qmc
    ours, theirs = np.random.default_rng(seed), np.random.default_rng(seed)
    ref = qmc.Sobol(d=dims, scramble=True, bits=32, seed=theirs).random_base2(m)
    got = scrambled_sobol(dims, m, ours)
    assert got.dtype == np.uint32 and got.shape == (2 ** m, dims)
    assert np.array_equal(got, np.floor(ref * 2.0 ** 32).astype(np.uint32))
    assert ours.integers(0, 2 ** 62) == theirs.integers(0, 2 ** 62)


def test_scrambled_sobol_refuses_what_it_cannot_make():
    with pytest.raises(ValueError, match="allowed 1 or more dimensions and 2\\*\\*0 to 2\\*\\*32"):
        scrambled_sobol(0, 3, np.random.default_rng(1))
    with pytest.raises(ValueError, match="2\\*\\*33 points"):
        scrambled_sobol(2, 33, np.random.default_rng(1))


@pytest.mark.parametrize("engine", ["embree", "radiance"])
def test_sensor_under_a_diffusing_panel(tmp_path, engine):
    """A horizontal sensor under a wide diffuse transmitter (trans, 60 % of 0.85 transmitted)
    below a uniform sky: the panel's underside has luminance td L, so E = pi td L (the 200 m
    panel at 1 m leaves 3e-5 of the cosine-weighted hemisphere uncovered).  With a random
    choice between reflection (0.34) and transmission (0.51) 1024 paths would have a relative
    noise of sqrt(0.4 / 0.6) / 32 = 2.6 %; split into both sides the estimate is exact up to
    the patch binning, so the tolerance is 0.3 %."""
    pytest.importorskip("pyradiance")
    from rtvcore.scene.model import compile_scene

    path = write(tmp_path / "panel.rad", DIFFUSER)
    scene = compile_scene([str(path)])
    eng = make_engine(engine, scene, EngineSettings(mf=2, sensor_samples=1024, bounces=1),
                      rad_files=[str(path)])
    uniform = np.ones(sky_patches(2).n)
    uniform[0] = 0.0   # nothing from the ground below the panel
    e = eng.sensor_sky_coefficients(np.zeros((1, 3)), np.array([[0, 0, 1.0]]))[0] @ uniform
    assert e == pytest.approx(np.pi * 0.85 * 0.6, rel=3e-3)


def test_sobol_paths_unbiased_and_less_noisy(office_scene, repo):
    """Office grid, 3 bounces: Sobol' paths against independent random paths (plain Monte
    Carlo, jittered sensor directions).  Unbiased: the means over the points agree within
    0.5 % (measured +0.15 % at 16384 samples), and per point they differ no more than their
    noise (from two runs of each) explains, plus a tenth.  Less noisy: at 1024 samples
    against a 16384-sample reference the mean relative error is lower (measured 3.7 % against
    4.7 %, variance x 0.6)."""
    from rtvcore.settings.config import load_config
    from rtvcore.scene.points import make_grids
    from rtvcore.settings.study import study_settings

    cfg = load_config(repo / "config" / "config.yaml")
    grid = make_grids(study_settings(cfg).grids)[0]
    pos, nrm = grid.positions[::2], grid.normals[::2]
    p = sky_patches(2)
    sky = (1 + 2 * np.sin(p.altitude)) / 3
    sky[0] = 0.2 * 7 / 9

    def e(k, seed, qmc):
        st = EngineSettings(mf=2, sensor_samples=k, bounces=3, seed=seed, qmc=qmc)
        return make_engine("embree", office_scene, st).sensor_sky_coefficients(pos, nrm) @ sky

    ref, ref2, plain, plain2 = e(8192, 1, True), e(8192, 2, True), e(8192, 3, False), e(8192, 4, False)
    assert np.mean(plain) == pytest.approx(np.mean(ref), rel=5e-3)
    mad = lambda a, b: np.mean(np.abs(a / b - 1))  # noqa: E731
    # two runs of a kind differ by sqrt(2) of one run's noise: the expected difference of a
    # plain run from a Sobol' run, were neither biased
    expected = np.sqrt((mad(plain, plain2) ** 2 + mad(ref, ref2) ** 2) / 2)
    assert mad(plain, ref) < 1.1 * expected + 0.002
    err = {qmc: np.mean([np.mean(np.abs(e(1024, s, qmc) / ref - 1)) for s in (11, 12)])
           for qmc in (True, False)}
    assert err[True] < 0.9 * err[False], err
