import numpy as np
import pytest

from rtvcore.engine.embree import EmbreeEngine
from rtvcore.errors import InputError
from rtvcore.point_check import check_points, probe_points
from rtvcore.points import grids_from_config
from rtvcore.config import load_config
from rtvcore.scene import compile_scene

from conftest import write

ROOM = """void plastic white
0
0
5 .5 .5 .5 0 0
!genbox white room 6 4 3 -i
!genbox white desk 1.6 0.8 0.73
"""


@pytest.fixture(scope="module")
def room(tmp_path_factory):
    pytest.importorskip("pyradiance")
    path = write(tmp_path_factory.mktemp("r") / "room.rad", ROOM.replace(
        "!genbox white desk 1.6 0.8 0.73", "!genbox white desk 1.6 0.8 0.73 | xform -t 2 1.5 0"))
    return EmbreeEngine(compile_scene([str(path)], allow_commands=True))


def test_points_inside_on_and_below_are_found(room):
    pts = np.array([[1.0, 1.0, 0.76],     # fine, in the room
                    [2.8, 1.9, 0.5],      # inside the desk
                    [1.0, 1.0, 0.0],      # exactly on the floor
                    [1.0, 1.0, -0.2],     # below the floor
                    [2.8, 1.9, 0.7305]])  # 0.5 mm above the desk top
    inside, on, near = probe_points(room, pts)
    assert inside.tolist() == [False, True, False, True, False]
    assert on.tolist() == [False, False, True, False, True]
    with pytest.raises(InputError, match=r"'grid g': 4 analysis points are blocked: point 1 at "
                                         r"\(2.800, 1.900, 0.500\): inside geometry"):
        check_points(room, pts, "grid g")
    check_points(room, pts[:1], "grid g")  # a clean point passes


def test_default_study_points_are_clear(office_scene, repo):
    cfg = load_config(repo / "config" / "config.yaml")
    eng = EmbreeEngine(office_scene)
    g = grids_from_config(cfg["grids"])[0]
    inside, on, _ = probe_points(eng, g.positions)
    assert not inside.any() and not on.any()
    # a point inside the metal column is refused
    with pytest.raises(InputError, match="inside geometry"):
        check_points(eng, np.array([[10.5, 6.5, 1.0]]), "grid open_office")
