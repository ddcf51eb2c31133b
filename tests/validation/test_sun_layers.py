"""Sun lightfields in layers: the cell partition, sharing across suns, deterministic view paths."""

import numpy as np
import pytest

from rtvcore.sampling import cellmap
from rtvcore.engine import EngineSettings, make_engine
from rtvcore.sampling.lightfield import make_point_lightfield, read_lightfields, write_lightfields
from rtvcore.geometry.mapping import jittered_grid, square_to_sphere
from rtvcore.sampling.samplers import LightfieldSettings, sample_sky, sample_sun, sample_suns
from rtvcore.scene.model import compile_scene
from rtvcore.sampling.wavelet_sampler import SamplerSettings

from conftest import write

ROOM = ("void plastic white\n0\n0\n5 .6 .6 .6 0 0\n"
        "void plastic desk\n0\n0\n5 .4 .4 .4 .03 .08\n"
        "void glass clear\n0\n0\n3 .96 .96 .96\n"
        "void mirror mir\n0\n0\n3 .9 .9 .9\n"
        "white polygon floor\n0\n0\n12 0 0 0 0 6 0 4 6 0 4 0 0\n"
        "white polygon ceiling\n0\n0\n12 0 0 3 4 0 3 4 6 3 0 6 3\n"
        "white polygon north\n0\n0\n12 0 6 0 0 6 3 4 6 3 4 6 0\n"
        "white polygon east\n0\n0\n12 4 0 0 4 6 0 4 6 3 4 0 3\n"
        "white polygon west\n0\n0\n12 0 0 0 0 0 3 0 6 3 0 6 0\n"
        "white polygon sill\n0\n0\n12 0 0 0 4 0 0 4 0 .8 0 0 .8\n"
        "white polygon head\n0\n0\n12 0 0 2.4 4 0 2.4 4 0 3 0 0 3\n"
        "clear polygon pane\n0\n0\n12 0 0 .8 4 0 .8 4 0 2.4 0 0 2.4\n"
        "desk polygon top\n0\n0\n12 1 1 .75 3 1 .75 3 2 .75 1 2 .75\n"
        "mir polygon m\n0\n0\n12 3.2 3 .01 3.8 3 .01 3.8 3.6 .01 3.2 3.6 .01\n")


@pytest.fixture(scope="module")
def room(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("layers")
    return compile_scene([str(write(tmp / "room.rad", ROOM))])


SUNS = np.array([[0.2, -0.8, 0.55], [-0.5, -0.7, 0.5], [0.0, -0.6, 0.8]])


def test_leaves_encode_a_raster_exactly():
    rng = np.random.default_rng(0)
    base, top = 4, 3
    r = cellmap.resolution(base, top)
    img = np.zeros((2 * r, r), np.float32)
    img[5:20, 3:11] = 2.5                         # a block: merged into coarse leaves
    img[rng.integers(0, 2 * r, 40), rng.integers(0, r, 40)] = rng.random(40) + 0.1
    leaves = cellmap.encode(img, base)
    assert len(leaves.value) < np.count_nonzero(img)
    assert set(np.unique(leaves.level)) > {top}
    cells, leaf = cellmap.finest_cells(leaves, base, top)
    back = np.zeros(img.size, np.float32)
    back[cells] = leaves.value[leaf]
    assert np.array_equal(back.reshape(img.shape), img)
    uv = cellmap.cell_centres(np.arange(img.size), base, top)
    assert np.array_equal(cellmap.lookup(leaves, base, top, uv), img.ravel())


def _dense_leaves(img: np.ndarray, base: int) -> cellmap.Leaves:
    """The leaves by the definition, on whole rasters: 2 x 2 blocks of one non-zero value merge,
    the non-zero children of any other block are leaves (finest level first, parents in raster
    order, then the child's position)."""
    val, lv, ix, vl = img.astype(np.float32), [], [], []
    for lev in range(int(round(np.log2(img.shape[1] / base))), 0, -1):
        b = val.reshape(val.shape[0] // 2, 2, val.shape[1] // 2, 2).transpose(0, 2, 1, 3)
        whole = (b[..., 0, 0] != 0) & (b == b[..., :1, :1]).all(axis=(-2, -1))
        iu, iv, cu, cv = np.nonzero(np.where(whole[..., None, None], 0, b))
        lv.append(np.full(len(iu), lev, np.int8))
        ix.append(((2 * iu + cu) * val.shape[1] + 2 * iv + cv).astype(np.int32))
        vl.append(b[iu, iv, cu, cv])
        val = np.where(whole, b[..., 0, 0], np.float32(0))
    iu, iv = np.nonzero(val)
    return cellmap.Leaves(np.concatenate(lv + [np.zeros(len(iu), np.int8)]),
                          np.concatenate(ix + [(iu * val.shape[1] + iv).astype(np.int32)]),
                          np.concatenate(vl + [val[iu, iv]]))


def test_encode_many_gives_each_rasters_leaves_in_order():
    rng = np.random.default_rng(5)
    base, top = 4, 3
    r = cellmap.resolution(base, top)
    coarse = rng.choice(np.float32([0, 0, 1.5, 0.25]), size=(6, 2 * base * 2, base * 2))
    stack = np.repeat(np.repeat(coarse, 4, axis=1), 4, axis=2)      # uniform 4 x 4 blocks
    hit = rng.random(stack.shape) < 0.05                            # broken by single cells
    stack[hit] = rng.choice(np.float32([0, 3.0, 1.5]), size=int(hit.sum()))
    stack[2] = 0                                                    # an empty raster
    assert stack.shape[1:] == (2 * r, r)
    for got, img in zip(cellmap.encode_many(stack, base), stack):
        want = _dense_leaves(img, base)
        assert len(want.value) < np.count_nonzero(img) or not img.any()
        for f in ("level", "index", "value"):
            assert getattr(got, f).dtype == getattr(want, f).dtype
            assert np.array_equal(getattr(got, f), getattr(want, f)), f


def test_painted_cells_partition_the_sphere():
    rng = np.random.default_rng(2)
    base = 4
    uv, level = [cellmap.cell_centres(np.arange(2 * base * base), base, 0)], [np.zeros(32, int)]
    for lev in (1, 2, 3):    # distinct cells per level, as the sampler draws them
        r = cellmap.resolution(base, lev)
        cells = rng.choice(2 * r * r, 10, replace=False)
        uv.append(cellmap.cell_centres(cells, base, lev))
        level.append(np.full(10, lev))
    level = np.concatenate(level)
    owner = cellmap.paint(np.concatenate(uv), level, base, 3)
    assert owner.min() >= 0
    counts = np.bincount(owner.ravel(), minlength=len(level))
    omega = counts * cellmap.cell_omega(base, 3)
    assert omega.sum() == pytest.approx(4 * np.pi)
    # a sample owns at most its own cell; one of the finest level exactly that
    assert np.all(counts <= 4 ** (3 - level))
    assert np.all(counts[level == 3] == 1)


def test_shared_paths_match_one_sun_at_a_time(room):
    eng = make_engine("embree", room, EngineSettings(mf=1, bounces=2))
    point = np.array([2.0, 4.5, 1.2])
    d = square_to_sphere(jittered_grid(16, 8, np.random.default_rng(4), width=2))
    o = np.repeat(point[None], len(d), 0)
    scat = eng.scattered_sun(o, d, SUNS, seed=9, samples=8)
    view = eng.view_sun(o, d, SUNS, seed=9, samples=1)
    for j, s in enumerate(SUNS):
        one = eng.reflected_sun_parts(o, d, s, seed=9, samples=8)
        assert np.allclose(scat[:, j], one[:, 1], rtol=1e-4, atol=1e-7)
        v1 = eng.sun_view_part(o, d, s, seed=9, samples=1)
        assert np.allclose(view[:, j], v1, rtol=1e-4, atol=1e-7)
    assert view.max() > 0.05 and scat.max() > 0    # sunlit floor seen; light scattered
    # shared shadow rays on 5 cm cells: the mean changes by far less than the noise
    coarse = eng.scattered_sun(o, d, SUNS, seed=9, samples=8, cell=0.05)
    assert np.allclose(coarse.mean(0), scat.mean(0), rtol=0.03)


def test_view_paths_are_deterministic(room):
    """One view path per direction equals the mean of many random ones (glass R and T, mirror)."""
    eng = make_engine("embree", room, EngineSettings(mf=1, bounces=1, qmc=False))
    point = np.array([2.0, 4.5, 1.2])
    d = square_to_sphere(jittered_grid(32, 16, np.random.default_rng(5), width=2))
    o = np.repeat(point[None], len(d), 0)
    a = eng.view_sun(o, d, SUNS, seed=1, samples=1)
    b = eng.view_sun(o, d, SUNS, seed=2, samples=1)
    assert np.array_equal(a, b)
    many = eng.view_sun(o, d, SUNS, seed=3, samples=16)
    assert np.allclose(many, a, rtol=1e-4, atol=1e-6)


def test_a_direction_several_suns_ask_for_is_traced_once(room):
    """view_sun_rays with (ray, sun) pairs: the values of tracing each pair's ray for its sun."""
    eng = make_engine("embree", room, EngineSettings(mf=1, bounces=2))
    point = np.array([2.0, 4.5, 1.2])
    d = square_to_sphere(jittered_grid(16, 8, np.random.default_rng(6), width=2))
    o = np.repeat(point[None], len(d), 0)
    rng = np.random.default_rng(7)
    pair_ray = np.concatenate([np.arange(len(d)), rng.integers(0, len(d), 300)])   # some twice
    pair_ray = pair_ray[rng.permutation(len(pair_ray))]
    pair_sun = rng.integers(0, len(SUNS), len(pair_ray))
    before = eng.rays_traced
    shared = eng.view_sun_rays(o, d, SUNS, pair_sun, samples=1, pair_ray=pair_ray)
    traced = eng.rays_traced - before
    before = eng.rays_traced
    alone = eng.view_sun_rays(o[pair_ray], d[pair_ray], SUNS, pair_sun, samples=1)
    assert eng.rays_traced - before > traced
    assert (alone > 0).sum() >= 5           # sunlit floor and the sun in the mirror seen
    assert np.array_equal(shared, alone)


@pytest.fixture(scope="module")
def layered(room):
    """A point's sky lightfield and its sun fields for SUNS, with what made them."""
    eng = make_engine("embree", room, EngineSettings(mf=2, bounces=2))
    ls = LightfieldSettings(sky=SamplerSettings(16, 4, 1.0, 1, 0.02), sun=SamplerSettings(16, 4, 1.0, 2),
                            ray_samples=4, scatter_resolution=16, scatter_samples=8)
    point = np.array([2.0, 4.5, 1.2])
    sky = sample_sky(eng, point, ls)
    return eng, ls, point, sky, sample_suns(eng, point, SUNS, sky, ls)


def test_sun_layers_store_and_integrate(room, layered, tmp_path):
    eng, ls, point, sky, fields = layered
    lf = make_point_lightfield("p", point, sky)
    one = sample_sun(eng, point, SUNS[1], sky, ls)
    assert np.array_equal(one.view.value, fields[1].view.value)
    assert np.array_equal(one.scatter, fields[1].scatter)
    lf.suns = dict(enumerate(fields))
    for j in range(len(SUNS)):
        d, om, si, sv = lf.sun_layer(j, direct=False)
        assert om.sum() == pytest.approx(4 * np.pi, rel=2e-3)
        # the layered sphere integrates the sun as the layers do on their own
        sf = fields[j]
        vd = sf.view_directions
        e_view = (cellmap.cell_omega(sf.base, sf.view.level) * sf.view.value
                  * np.maximum(vd[:, 2], 0)).sum()
        e_all = (om * sv * np.maximum(d[:, 2], 0)).sum()
        e_scat = e_all - (om[len(sky.directions):] * (sv[len(sky.directions):] - sf.scatter_at(
            d[len(sky.directions):])) * np.maximum(d[len(sky.directions):, 2], 0)).sum()
        assert e_all - e_scat == pytest.approx(e_view, rel=0.02)
    write_lightfields(tmp_path / "lf.h5", [lf], {"scene_hash": room.scene_hash})
    back = read_lightfields(tmp_path / "lf.h5", room.scene_hash)[0]
    for j, sf in back.suns.items():
        order = np.lexsort((fields[j].view.index, fields[j].view.level))
        assert np.array_equal(sf.view.index, fields[j].view.index[order])
        assert np.array_equal(sf.view.value, fields[j].view.value[order])
        # stored to 6 significant bits: steps of at most 1/64, rounded to nearest
        assert np.allclose(sf.scatter, fields[j].scatter, rtol=2 ** -6, atol=1e-6)
    stored = np.concatenate([sf.scatter.ravel() for sf in back.suns.values()])
    exact = np.concatenate([fields[j].scatter.ravel() for j in back.suns])
    assert stored.sum() == pytest.approx(exact.sum(), rel=2e-3)      # no bias from the rounding


def test_sun_layers_keep_their_light_under_a_finer_sky(room):
    """Where the sky is sampled finer than a sun's view layer, some sky samples are nearest to
    none of the layer's cells: they carry the layer's value at their own direction, so the
    layered sphere integrates the view layer as the layer does on its own (else the light
    over their solid angles is lost, more of it the finer the sky: the sphere kept 6-7 % of
    it). Up to the edges of the layer's cells: where one coarse cell holds most of a layer
    (here the sun patch the floor mirror throws on the ceiling, 4.4 deg cells over a 4x finer
    sky), the Voronoi cells of its sky samples cover 78 % of it."""
    eng = make_engine("embree", room, EngineSettings(mf=2, bounces=2))
    ls = LightfieldSettings(sky=SamplerSettings(16, 5, 1.0, 1, 0.1), sun=SamplerSettings(16, 2, 1.0, 2),
                            ray_samples=4, scatter_resolution=16, scatter_samples=8)
    point = np.array([2.0, 4.5, 1.2])
    sky = sample_sky(eng, point, ls)
    lf = make_point_lightfield("p", point, sky)
    lf.suns = dict(enumerate(sample_suns(eng, point, SUNS, sky, ls)))
    lit = 0
    for j, sf in lf.suns.items():
        d, om, si, sv = lf.sun_layer(j, direct=False)
        cells, leaf = cellmap.finest_cells(sf.view, sf.base, sf.top)
        orphan, value = lf._orphan_values(sf, cells, leaf)
        cos = np.maximum(d[:, 2], 0)
        e_view = (cellmap.cell_omega(sf.base, sf.view.level) * sf.view.value
                  * np.maximum(sf.view_directions[:, 2], 0)).sum()
        if e_view == 0:
            continue
        lit += 1
        e_layered = (om * (sv - sf.scatter_at(d)) * cos).sum()
        assert e_layered == pytest.approx(e_view, rel=0.25), j
        # the sky samples 4x finer than the layer: most of its light is on those it owns none of
        assert (om[orphan] * value * cos[orphan]).sum() > 0.5 * e_view
    assert lit >= 2


def test_layered_graph_groups_as_the_hull_of_the_union(layered):
    """Annual evalglare sources on a sun-layered sphere: the sky's graph with each piece joined
    to its sky sample gives the glare of the union's own convex-hull graph."""
    from rtvcore.metrics.annual_glare import hourly_view_metrics
    from rtvcore.metrics.glare import layered_graph, sample_graph
    _, _, point, sky, fields = layered
    lf = make_point_lightfield("p", point, sky)
    lf.suns = dict(enumerate(fields))
    rng = np.random.default_rng(3)
    patch_lum = rng.uniform(500, 6000, (12, sky.coefficients.shape[1]))   # 12 hours
    dni = rng.uniform(100, 800, 12)
    sky_graph = sample_graph(sky.directions.astype(np.float64))
    n_sky = len(sky.directions)
    for j in range(len(SUNS)):
        d, om, si, sv = lf.sun_layer(j, direct=False)
        assert len(d) > n_sky           # the sun's view layer is seen from here
        lum = (sky.coefficients @ patch_lum.T)[si] + sv[:, None] * dni[None, :]
        for vd in ([0, -1.0, 0], [1.0, 0, 0]):
            a = hourly_view_metrics(d, om, lum, np.array(vd), np.array([0, 0, 1.0]),
                                    graph=sample_graph(d))
            b = hourly_view_metrics(d, om, lum, np.array(vd), np.array([0, 0, 1.0]),
                                    graph=layered_graph(sky_graph, si[n_sky:]))
            assert np.allclose(a["ev"], b["ev"])
            assert np.allclose(a["dgp"], b["dgp"], atol=0.003)   # measured max 0.0008
            assert np.allclose(a["ugr"], b["ugr"], atol=0.5)     # measured max 0.23


def test_raster_grouping_agrees_with_the_sample_graph(layered):
    """The annual path's coarse-fisheye grouping (SourceRaster) against the exact sample graph
    on a sun-layered sphere: the same Ev, glare within a small fraction of the sample-wise
    definition's distance from it."""
    from rtvcore.metrics.annual_glare import hourly_view_metrics
    from rtvcore.metrics.glare import layered_graph, sample_graph, source_raster
    _, _, point, sky, fields = layered
    lf = make_point_lightfield("p", point, sky)
    lf.suns = dict(enumerate(fields))
    rng = np.random.default_rng(4)
    patch_lum = rng.uniform(300, 5000, (24, sky.coefficients.shape[1]))
    dni = rng.uniform(0, 800, 24)
    sky_graph = sample_graph(sky.directions.astype(np.float64))
    n_sky = len(sky.directions)
    up = np.array([0, 0, 1.0])
    diff = {"raster": [], "samples": []}
    for j in range(len(SUNS)):
        d, om, si, sv = lf.sun_layer(j, direct=False)
        lum = (sky.coefficients @ patch_lum.T)[si] + sv[:, None] * dni[None, :]
        for vd in ([0, -1.0, 0], [1.0, 0, 0], [0, 1.0, 0]):
            vd = np.array(vd)
            exact = hourly_view_metrics(d, om, lum, vd, up, graph=layered_graph(sky_graph, si[n_sky:]))
            fast = hourly_view_metrics(d, om, lum, vd, up, raster=source_raster(lf.sky_tree, vd, up))
            each = hourly_view_metrics(d, om, lum, vd, up, sources="samples")
            assert np.allclose(fast["ev"], exact["ev"])
            for key, m in (("raster", fast), ("samples", each)):
                diff[key].append(np.abs(np.stack([m["dgp"] - exact["dgp"], m["ugr"] - exact["ugr"]])))
    r, s = (np.concatenate(diff[k], axis=1) for k in ("raster", "samples"))
    print("mean |dDGP|, |dUGR| raster", r.mean(axis=1), "samples", s.mean(axis=1))
    assert r[1].mean() < 0.25 * s[1].mean()
    assert r[0].mean() < 0.002 and r[1].mean() < 0.3
