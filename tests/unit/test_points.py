import numpy as np
import pytest

from rtvcore.errors import InputError
from rtvcore.scene.points import (GridSpec, ViewSpec, floor_grid, make_grids, make_views,
                                  named_directions, read_points, read_pts, write_points, write_pts)

from conftest import write


def test_rectangle_grid_count_and_spacing():
    pts = floor_grid([[0, 0], [12, 0], [12, 8], [0, 8]], spacing=0.61, height=0.76, margin=0.3)
    # 20 x 14 lattice centred in the room; the outer ring lies 0.295 / 0.035 m from the walls
    xs, ys = np.unique(pts[:, 0].round(6)), np.unique(pts[:, 1].round(6))
    assert np.allclose(np.diff(xs), 0.61) and np.allclose(np.diff(ys), 0.61)
    assert np.all(pts[:, 2] == pytest.approx(0.76))
    assert xs.min() >= 0.3 and 12 - xs.max() >= 0.3 and ys.min() >= 0.3
    n_x = np.sum((0.3 <= (6 - 0.61 * 9.5 + 0.61 * np.arange(20))) & ((6 - 0.61 * 9.5 + 0.61 * np.arange(20)) <= 11.7))
    n_y = np.sum((0.3 <= (4 - 0.61 * 6.5 + 0.61 * np.arange(14))) & ((4 - 0.61 * 6.5 + 0.61 * np.arange(14)) <= 7.7))
    assert len(pts) == n_x * n_y == 18 * 12


def test_concave_floor_and_holes():
    l_shape = [[0, 0], [6, 0], [6, 2], [2, 2], [2, 6], [0, 6]]
    pts = floor_grid(l_shape, spacing=0.5, margin=0.25)
    from matplotlib.path import Path
    assert Path(np.array(l_shape)).contains_points(pts[:, :2]).all()
    assert not np.any((pts[:, 0] > 2.0) & (pts[:, 1] > 2.0))
    hole = [[2, 0.5], [3, 0.5], [3, 1.5], [2, 1.5]]
    with_hole = floor_grid(l_shape, spacing=0.5, margin=0.25, holes=[hole])
    assert len(with_hole) < len(pts)
    inside = (with_hole[:, 0] > 1.75) & (with_hole[:, 0] < 3.25) & (with_hole[:, 1] > 0.25) & (with_hole[:, 1] < 1.75)
    assert not inside.any()


def test_empty_grid_is_an_error():
    with pytest.raises(InputError, match="grid 'tiny' is empty"):
        floor_grid([[0, 0], [0.4, 0], [0.4, 0.4], [0, 0.4]], margin=0.3, name="tiny")


def test_pts_round_trip_and_errors(tmp_path):
    pos = np.array([[1.0, 2.0, 0.76], [3.0, 4.0, 0.76]])
    nrm = np.array([[0, 0, 1.0], [0, 0, 2.0]])
    write_pts(tmp_path / "a.pts", pos, nrm)
    p, n = read_pts(tmp_path / "a.pts")
    assert np.allclose(p, pos) and np.allclose(n, [[0, 0, 1], [0, 0, 1]])
    bad = write(tmp_path / "bad.pts", "1 2 3 0 0 1\n1 2 3 0 0\n")
    with pytest.raises(InputError, match=r"bad.pts:2: expected 6 numbers"):
        read_pts(bad)
    bad = write(tmp_path / "nan.pts", "# header\n1 2 x 0 0 1\n")
    with pytest.raises(InputError, match=r"nan.pts:2: not a number"):
        read_pts(bad)
    with pytest.raises(InputError, match="zero length"):
        read_pts(write(tmp_path / "z.pts", "1 2 3 0 0 0\n"))
    with pytest.raises(InputError, match="no points"):
        read_pts(write(tmp_path / "e.pts", "\n# nothing\n"))


def test_views_and_points_file(tmp_path):
    views = make_views([ViewSpec("a", (1, 2, 1.2), named_directions(
                            [[0, 2, 0], {"name": "east", "direction": [1, 0, 0]}])),
                        ViewSpec("b", (3, 3, 1.2), named_directions([[0, -1, 0]]), up=(0, 0, 2))])
    assert views.direction_view.tolist() == [0, 0, 1]
    assert np.allclose(views.directions[0], [0, 1, 0])
    assert views.direction_names == ["d0", "east", "d0"]
    grids = make_grids([GridSpec("g", floor=((0, 0), (3, 0), (3, 3), (0, 3)), mode="lightfield")])
    write_points(tmp_path / "p.h5", grids, views)
    g2, v2 = read_points(tmp_path / "p.h5")
    assert g2[0].mode == "lightfield" and np.allclose(g2[0].positions, grids[0].positions)
    assert v2.names == ["a", "b"] and np.allclose(v2.directions, views.directions)
    with pytest.raises(InputError, match="parallel to the up vector"):
        make_views([ViewSpec("c", (0, 0, 0), named_directions([[0, 0, 1]]))])
