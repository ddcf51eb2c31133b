import numpy as np
import pytest

from rtvcore.engine.embree import EmbreeEngine
from rtvcore.errors import InputError
from rtvcore.scene.point_check import check_points, probe_points
from rtvcore.scene.points import make_grids
from rtvcore.settings.study import study_settings
from rtvcore.settings.config import load_config
from rtvcore.scene.model import compile_scene
from rtvcore.validation.box_room import GENBOX_MATERIALS, genbox_room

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
    g = make_grids(study_settings(cfg).grids)[0]
    inside, on, _ = probe_points(eng, g.positions)
    assert not inside.any() and not on.any()
    # a point inside the metal column is refused
    with pytest.raises(InputError, match="inside geometry"):
        check_points(eng, np.array([[10.5, 6.5, 1.0]]), "grid open_office")


# ---- rooms whose surfaces face out (genbox without -i), issue 14 item 1 --------------------------
def _engine(tmp_path, text, name="room.rad"):
    path = write(tmp_path / name, text)
    return EmbreeEngine(compile_scene([str(path)], allow_commands=True))


ROOM_GRID = dict(outline=[[0, 0], [5, 0], [5, 10], [0, 10]])


@pytest.mark.parametrize("outward", [True, False], ids=["normals-out", "normals-in"])
@pytest.mark.parametrize("glass", [True, False], ids=["glass-pane", "open-aperture"])
def test_genbox_room_grid_passes(tmp_path, outward, glass):
    pytest.importorskip("pyradiance")
    from rtvcore.scene.points import floor_grid
    eng = _engine(tmp_path, genbox_room(outward, glass))
    pts = floor_grid(ROOM_GRID["outline"])
    assert len(pts) > 100
    check_points(eng, pts, "grid room")
    inside, on, _, info = probe_points(eng, pts, details=True)
    assert not inside.any() and not on.any()
    # the outward room really is the hard case: its points see back faces all around
    if outward:
        assert (info["backs"] > 0.5).all() and info["outward_room"].all()


def test_outward_room_among_others_on_a_ground_plane(tmp_path):
    """Open ground below, a second outward room behind a 0.2 m gap, a room above: still a room."""
    pytest.importorskip("pyradiance")
    from rtvcore.scene.points import floor_grid
    extra = ("white polygon ground\n0\n0\n12 -50 -50 -0.01  50 -50 -0.01  50 50 -0.01  -50 50 -0.01\n"
             "!genbox white next 5 10 3 | xform -t 5.2 0 0\n"
             "!genbox white above 5 10 3 | xform -t 0 0 3.2\n" + SOLIDS)
    eng = _engine(tmp_path, genbox_room(True, True, extra))
    pts = floor_grid(ROOM_GRID["outline"], holes=[[[0.9, 5.9], [2.7, 5.9], [2.7, 6.9], [0.9, 6.9]],
                                                  [[3.4, 2.9], [4.0, 2.9], [4.0, 3.5], [3.4, 3.5]],
                                                  [[2.3, 6.9], [2.7, 6.9], [2.7, 10], [2.3, 10]]])
    check_points(eng, pts, "grid room")
    inside, _, _, info = probe_points(eng, SOLID_POINTS, details=True)
    assert inside.tolist() == [True, True, True, False]
    assert info["winding"].tolist() == [2, 2, 2, 1]


SOLIDS = """!genbox white desk 1.6 0.8 0.73 | xform -t 1 6 0
!genbox white column 0.4 0.4 3 | xform -t 3.5 3 0
!genbox white partition 0.2 3 3 | xform -t 2.4 7 0
"""
#: a point inside the desk, the column, the partition's solid, and one in the room
SOLID_POINTS = np.array([[1.8, 6.4, 0.5], [3.7, 3.2, 1.2], [2.5, 8.0, 0.76], [2.0, 2.0, 0.76]])


@pytest.mark.parametrize("outward", [True, False], ids=["normals-out", "normals-in"])
def test_closed_objects_in_a_genbox_room_are_refused(tmp_path, outward):
    pytest.importorskip("pyradiance")
    eng = _engine(tmp_path, genbox_room(outward, True, SOLIDS))
    inside, on, _ = probe_points(eng, SOLID_POINTS)
    assert inside.tolist() == [True, True, True, False]
    assert not on.any()
    with pytest.raises(InputError, match=r"'grid g': 3 analysis points are blocked: point 0 at "
                                         r"\(1.800, 6.400, 0.500\): inside geometry"):
        check_points(eng, SOLID_POINTS, "grid g")
    check_points(eng, SOLID_POINTS[3:], "grid g")


def test_free_standing_solids_are_refused(tmp_path):
    """No room around them: a thick wall, a column and a slab are single outward shells."""
    pytest.importorskip("pyradiance")
    eng = _engine(tmp_path, GENBOX_MATERIALS + "!genbox white wall 6 0.3 3\n"
                  "!genbox white column 0.6 0.6 3 | xform -t 8 0 0\n"
                  "!genbox white slab 10 10 0.3 | xform -t 0 3 -1\n")
    pts = np.array([[3.0, 0.15, 1.5], [8.3, 0.3, 1.0], [5.0, 8.0, -0.85]])
    inside, _, _, info = probe_points(eng, pts, details=True)
    assert inside.all()
    assert info["winding"].tolist() == [1, 1, 1]
    assert np.allclose(info["thickness"], [0.3, 0.6, 0.3], atol=1e-4)
    with pytest.raises(InputError, match=r"closed object 0.30 m thick with no window"):
        check_points(eng, pts[:1], "grid g")


def test_below_the_floor_of_an_outward_room_is_outside(tmp_path):
    """Under an outward-facing room a point sees the floor's front face: it is outdoors, not inside."""
    pytest.importorskip("pyradiance")
    eng = _engine(tmp_path, genbox_room(True, True))
    inside, _, _ = probe_points(eng, np.array([[2.0, 2.0, -0.5]]))
    assert not inside.any()


def test_point_check_modes(tmp_path, capsys):
    pytest.importorskip("pyradiance")
    eng = _engine(tmp_path, genbox_room(True, True, SOLIDS))
    bad = check_points(eng, SOLID_POINTS, "grid g", mode="warn")
    assert bad.tolist() == [0, 1, 2]
    err = capsys.readouterr().err
    assert "warning: 'grid g': 3 analysis points are blocked: point 0 at (1.800, 6.400, 0.500)" in err
    assert "kept because point_check is 'warn'" in err
    assert check_points(eng, SOLID_POINTS, "grid g", mode="off").tolist() == []
    assert capsys.readouterr().err == ""
    with pytest.raises(InputError, match=r"point_check 'loud' is not allowed; allowed: error, warn, off"):
        check_points(eng, SOLID_POINTS, "grid g", mode="loud")


def test_rtv_points_per_grid_point_check(tmp_path, capsys):
    """`rtv points --scene`: a genbox room passes; a grid over a desk stops the run unless 'warn'."""
    pytest.importorskip("pyradiance")
    import yaml
    from rtvcore.cli import main
    from conftest import EPW_TMY3
    write(tmp_path / "room.rad", genbox_room(True, True, SOLIDS))
    room = {"name": "room", "floor": [[0, 0], [5, 0], [5, 10], [0, 10]],
            "holes": [[[0.9, 5.9], [2.7, 5.9], [2.7, 6.9], [0.9, 6.9]],
                      [[3.4, 2.9], [4.0, 2.9], [4.0, 3.5], [3.4, 3.5]],
                      [[2.3, 6.9], [2.7, 6.9], [2.7, 10], [2.3, 10]]]}
    desk = {"name": "over_desk", "floor": [[1.1, 6.1], [2.5, 6.1], [2.5, 6.7], [1.1, 6.7]],
            "height": 0.5, "margin": 0.1, "spacing": 0.3}
    cfg = {"study": "genbox", "scene": {"files": [str(tmp_path / "room.rad")], "allow_commands": True},
           "weather": {"file": str(EPW_TMY3)}, "grids": [room, desk],
           "views": [{"name": "v", "position": [2.5, 2.0, 1.2], "directions": [[0, -1, 0]]}]}
    cpath = tmp_path / "study.yaml"
    cpath.write_text(yaml.safe_dump(cfg))
    scene, pts = str(tmp_path / "scene.h5"), str(tmp_path / "points.h5")
    assert main(["scene", "compile", "--config", str(cpath), "-o", scene]) == 0
    assert main(["points", str(cpath), "--scene", scene, "-o", pts]) == 2
    err = capsys.readouterr().err
    assert "'grid over_desk': 5 analysis points are blocked" in err and "inside a closed object within a room" in err and "'grid room'" not in err
    desk["point_check"] = "warn"
    cpath.write_text(yaml.safe_dump(cfg))
    assert main(["points", str(cpath), "--scene", scene, "-o", pts]) == 0
    captured = capsys.readouterr()
    assert "rtv: warning: 'grid over_desk': 5 analysis points are blocked" in captured.err
    assert "grid room: " in captured.out and "grid over_desk: 5 points" in captured.out
    text = yaml.safe_dump(cfg).replace("point_check: warn", "point_check: off")  # YAML: false
    assert "point_check: off" in text
    cpath.write_text(text)
    assert main(["points", str(cpath), "--scene", scene, "-o", pts]) == 0
    assert "blocked" not in capsys.readouterr().err
    cfg["grids"][1]["point_check"] = "sometimes"
    cpath.write_text(yaml.safe_dump(cfg))
    assert main(["points", str(cpath), "--scene", scene, "-o", pts]) == 2
    assert ("config.grids[1].point_check: value 'sometimes' is not allowed; allowed values: "
            "error, warn, off, False") in capsys.readouterr().err


def _pod(x=1.0, y=4.0, dx=3.0, dy=2.5):
    """A meeting box dx x dy x 2.6 m at (x, y, 0), ``genbox`` (outward), its south face glass."""
    import subprocess
    from rtvcore.scene.radfile import parse_text, radiance_bin_env
    out = subprocess.run(f"genbox white pod {dx} {dy} 2.6 | xform -t {x} {y} 0", shell=True,
                         env=radiance_bin_env(), capture_output=True, text=True, check=True).stdout
    text = ""
    for p in parse_text(out, "genbox"):
        south = np.allclose(np.array(p.rargs).reshape(-1, 3)[:, 1], y)
        text += (f"{'clear' if south else p.modifier} polygon {p.ident}\n0\n0\n{len(p.rargs)} "
                 + " ".join(map(str, p.rargs)) + "\n")
    return text


#: the glazed pod, and a 2 x 2 m opaque core
POD = "!genbox white core 2 2 3 | xform -t 2.5 7.5 0\n"


@pytest.mark.parametrize("outward", [True, False], ids=["normals-out", "normals-in"])
def test_a_glazed_room_in_a_room_passes_a_windowless_core_does_not(tmp_path, outward):
    """Rooms in rooms: the pod's point sees its glass front, the core's point no glass."""
    pytest.importorskip("pyradiance")
    eng = _engine(tmp_path, genbox_room(outward, True, _pod() + POD))
    pts = np.array([[2.5, 5.2, 0.76], [3.5, 8.5, 1.2]])
    inside, _, _, info = probe_points(eng, pts, details=True)
    assert inside.tolist() == [False, True]
    assert info["winding"].tolist() == ([2, 2] if outward else [0, 0])


#: boxes (min corner, max corner) of the solids in SOLIDS, then of a windowless 2.2 m high core
SOLID_BOXES = np.array([[[1, 6, 0], [2.6, 6.8, 0.73]], [[3.5, 3, 0], [3.9, 3.4, 3]],
                        [[2.4, 7, 0], [2.6, 10, 3]], [[3, 7, 0], [4.8, 9, 2.2]]])
CORE = "!genbox white core 1.8 2 2.2 | xform -t 3 7 0\n"
#: the glazed meeting box of _pod(1, 3.6, 3, 2)
POD_BOX = np.array([[1, 3.6, 0], [4, 5.6, 2.6]])


@pytest.mark.parametrize("outward", [True, False], ids=["normals-out", "normals-in"])
@pytest.mark.parametrize("glass", [True, False], ids=["glass-pane", "open-aperture"])
def test_random_points_in_air_pass_and_in_solids_are_refused(tmp_path, outward, glass):
    """Random points 1 cm or more from every surface: 400 in the room's air and 100 in a glazed
    meeting box pass; 200 inside the desk, column, partition and core are refused.

    Measured offline with 5000 / 1000 / 3000 + 1000 points of another seed: no error either way.
    """
    pytest.importorskip("pyradiance")
    eng = _engine(tmp_path, genbox_room(outward, glass, SOLIDS + CORE + _pod(1, 3.6, 3, 2)))
    rng = np.random.default_rng(7)
    m = 0.01
    boxes = np.vstack([SOLID_BOXES, POD_BOX[None]])
    air = rng.uniform([m] * 3, [5 - m, 10 - m, 3 - m], (3000, 3))
    near = ((air[:, None, :] > boxes[None, :, 0] - m) & (air[:, None, :] < boxes[None, :, 1] + m)).all(2).any(1)
    air = air[~near][:400]
    k = rng.integers(0, len(SOLID_BOXES), 200)
    lo, hi = SOLID_BOXES[k, 0] + m, SOLID_BOXES[k, 1] - m
    solid = lo + rng.random((200, 3)) * (hi - lo)
    pod = POD_BOX[0] + m + rng.random((100, 3)) * (POD_BOX[1] - POD_BOX[0] - 2 * m)
    inside, on, _ = probe_points(eng, np.vstack([air, pod, solid]))
    assert not on.any()
    assert not inside[:500].any(), np.vstack([air, pod])[inside[:500]]
    assert inside[500:].all(), solid[~inside[500:]]
