import numpy as np
import pytest

from rtvcore.errors import InputError
from rtvcore.scene.model import MeshSpec, Scene, compile_scene, scene_info

from conftest import BOX_ROOM, write


def test_office_invariants(office_scene):
    s = office_scene
    assert s.n_triangles > 300
    assert s.triangles.dtype == np.int32 and s.vertices.dtype == np.float32
    assert s.triangles.min() >= 0 and s.triangles.max() < len(s.vertices)
    assert np.allclose(np.linalg.norm(s.normals, axis=1), 1, atol=1e-5)
    assert s.areas().min() > 0
    types = {m.mtype for m in s.materials}
    assert {"plastic", "metal", "glass", "trans"} <= types
    # the south wall (12 x 3 m with an 11 x 1.7 m window) keeps its area
    wall = s.surface_index == s.surfaces.index("wall_south")
    assert s.areas()[wall].sum() == pytest.approx(36 - 11 * 1.7, rel=1e-5)
    # floor 12 x 8 m faces up; the ceiling (with the 2 x 2 m skylight hole) faces down
    floor = s.surface_index == s.surfaces.index("floor")
    ceiling = s.surface_index == s.surfaces.index("ceiling")
    assert np.all(s.normals[floor][:, 2] > 0.999) and np.all(s.normals[ceiling][:, 2] < -0.999)
    assert s.areas()[ceiling].sum() == pytest.approx(96 - 4, rel=1e-5)
    assert s.triangles_of_modifiers(["glass_west"]).sum() == 2


def test_hdf5_round_trip(office_scene, tmp_path):
    path = tmp_path / "scene.h5"
    office_scene.write(path)
    back = Scene.read(path)
    assert np.array_equal(back.vertices, office_scene.vertices)
    assert np.array_equal(back.triangles, office_scene.triangles)
    assert back.surfaces == office_scene.surfaces
    assert back.material_names() == office_scene.material_names()
    assert back.materials[3].params == office_scene.materials[3].params
    assert back.scene_hash == office_scene.scene_hash and len(back.scene_hash) == 64
    info = scene_info(back)
    assert f"triangles: {office_scene.n_triangles}" in info and "column_metal" in info
    assert not list(tmp_path.glob(".*.tmp"))


def test_truncated_or_foreign_file_is_refused(office_scene, tmp_path):
    path = tmp_path / "scene.h5"
    office_scene.write(path)
    data = path.read_bytes()
    (tmp_path / "cut.h5").write_bytes(data[: len(data) // 2])
    with pytest.raises(InputError, match="cut.h5"):
        Scene.read(tmp_path / "cut.h5")
    import h5py
    with h5py.File(tmp_path / "other.h5", "w") as f:
        f.attrs["schema"] = "something-else"
    with pytest.raises(InputError, match="expected a complete 'rtv-scene' file"):
        Scene.read(tmp_path / "other.h5")


def test_far_coordinates_keep_precision(tmp_path):
    off = np.array([123456.0, 654321.0, 10.0])
    pts = np.array([[0, 0, 0], [0.001, 0, 0], [0.001, 0.001, 0], [0, 0.001, 0]]) + off
    text = BOX_ROOM.replace("12 0 0 0  0 4 0  4 4 0  4 0 0",
                            "12 " + " ".join(f"{v:.4f}" for v in (pts[[0, 3, 2, 1]] ).ravel()))
    scene = compile_scene([str(write(tmp_path / "far.rad", text))])
    world = scene.vertices.astype(np.float64) + scene.origin
    # a 1 mm square far from the origin keeps its 1e-6 m2 area
    assert scene.areas().sum() == pytest.approx(1e-6, rel=1e-3)
    assert np.abs(np.sort(world, axis=0) - np.sort(pts, axis=0)).max() < 1e-5
    assert scene.degenerate_dropped == 0


def test_degenerate_triangles_are_dropped_and_counted(tmp_path):
    # collinear vertices (zero area) and a 1e-13 m sliver
    text = BOX_ROOM + "white polygon line\n0\n0\n9 0 0 1  1 0 1  2 0 1\n" \
                      "white polygon sliver\n0\n0\n9 0 0 1  1 0 1  0.5 1e-13 1\n"
    scene = compile_scene([str(write(tmp_path / "d.rad", text))])
    assert scene.degenerate_dropped == 2
    assert scene.n_triangles == 2


def test_obj_mesh_with_materials_by_name(tmp_path):
    import trimesh
    box = trimesh.creation.box(extents=[1, 1, 1])
    box.apply_translation([2, 2, 0.5])
    obj = tmp_path / "box.obj"
    box.export(obj)
    mats = write(tmp_path / "m.rad", BOX_ROOM)
    scene = compile_scene([str(mats)], [MeshSpec(str(obj), default="white")])
    assert scene.n_triangles == 2 + 12
    mesh_tris = np.array([s.startswith("box.obj") for s in scene.surfaces])[scene.surface_index]
    assert mesh_tris.sum() == 12
    assert scene.areas()[mesh_tris].sum() == pytest.approx(6.0)
    with pytest.raises(InputError, match="no material assigned to mesh part"):
        compile_scene([str(mats)], [MeshSpec(str(obj))])
    with pytest.raises(InputError, match="assigned material 'nope'"):
        compile_scene([str(mats)], [MeshSpec(str(obj), default="nope")])


def test_empty_scene_is_an_error(tmp_path):
    with pytest.raises(InputError, match="no surfaces"):
        compile_scene([str(write(tmp_path / "e.rad", "void plastic p\n0\n0\n5 1 1 1 0 0\n"))])
