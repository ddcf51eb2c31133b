"""Planar mirror cases: a floor mirror in the beam of a low sun, in the box room and the office.

Used by ``benchmarks/bench_mirror.py`` (against Radiance's virtual sources, ``rtrace -I``) and
``tests/validation/test_mirrors.py``. Directions are unit vectors towards the sun; sensors and views are
(positions (n, 3) [m], normals or view directions (n, 3)).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from rtvcore.validation.box_room import BOX_ROOM

#: the mirror (facing up, 1 mm above the floor) in the beam of SUN through the window
MIRROR = ("void mirror mir\n0\n0\n3 .9 .9 .9\n"
          "mir polygon floor_mirror\n0\n0\n12 2 2 .001 3 2 .001 3 3 .001 2 3 .001\n")
SUN = np.array([0.0, -np.cos(np.radians(30)), np.sin(np.radians(30))])
#: sensors (position, normal): in the ceiling patch, under it, in front of the mirror
SENSORS = (np.array([[2.5, 7.7, 2.95], [2.5, 7.7, 0.76], [2.5, 5.0, 0.76]]),
           np.array([[0, 0, -1.0], [0, 0, 1.0], [0, 0, 1.0]]))
#: view points (position, direction): facing the ceiling patch; in the reflected beam,
#: looking south into the mirror
VIEWS = (np.array([[2.5, 6.0, 1.2], [2.5, 4.6, 1.2]]), np.array([[0, 1.0, 0], [0, -1.0, 0]]))


#: the default office (config/scene/office.rad) with a 1 x 1 m floor mirror in the beam of a
#: west sun 25 deg high through the unshaded west window; sensors in the ceiling patch (x 9.4-10.4)
#: and on the work plane under it; views: the east desk facing west (the patch in view), the
#: middle workstation looking down into the mirror (the sun's image)
OFFICE_MIRROR = ("void mirror mir\n0\n0\n3 .9 .9 .9\n"
                 "mir polygon floor_mirror\n0\n0\n12 3 3.5 .001 4 3.5 .001 4 4.5 .001 3 4.5 .001\n")
OFFICE_SUN = np.array([-np.cos(np.radians(25)), 0.0, np.sin(np.radians(25))])
OFFICE_SENSORS = (np.array([[9.9, 4.0, 2.95], [9.9, 4.0, 0.76]]), np.array([[0, 0, -1.0], [0, 0, 1.0]]))
OFFICE_VIEWS = (np.array([[11.0, 3.5, 1.2], [6.0, 4.0, 1.2]]),
                np.array([[-1.0, 0, 0], [-np.cos(np.radians(25)), 0, -np.sin(np.radians(25))]]))


def box_scene(folder: Path, mirror: bool = True):
    """The box room with the floor mirror written to ``folder``: (Scene, path of the file)."""
    from rtvcore.scene.model import compile_scene
    path = folder / "room.rad"
    path.write_text(BOX_ROOM + (MIRROR if mirror else ""))
    return compile_scene([str(path)]), path


def office_scene(folder: Path, office_rad: Path, mirror: bool = True):
    """The default office (``office_rad``: config/scene/office.rad) with the floor mirror
    written to ``folder``: (Scene, path of the Radiance file)."""
    from rtvcore.scene.model import compile_scene
    path = folder / "office.rad"
    path.write_text(Path(office_rad).read_text() + (OFFICE_MIRROR if mirror else ""))
    return compile_scene([str(path)]), path


def view_ev(eng, point, direction, sun, preset: str) -> tuple[float, dict]:
    """View Ev per unit DNI from the layered sun lightfield of a preset (no sky)."""
    from rtvcore.sampling import samplers as sampling
    from rtvcore.sampling.lightfield import make_point_lightfield
    from rtvcore.sampling.settings import LightfieldSettings
    from rtvcore.settings.presets import PRESETS
    ls = LightfieldSettings.from_accuracy(PRESETS[preset])
    sky = sampling.sample_sky(eng, point, ls)
    lf = make_point_lightfield("v", point, sky)
    lf.suns[0] = sampling.sample_suns(eng, point, sun[None], sky, ls)[0]
    d, om, _, val = lf.sun_layer(0, direct=False)
    cos = d @ direction
    parts = {"layers": float(np.sum(np.where(cos > 0, om * cos * val, 0.0)))}
    t, vis = eng.disc_view(point, sun[None])
    parts["disc"] = float(t[0] * vis[0] * max(sun @ direction, 0.0))
    idir, it, ivis = eng.mirror_discs(point, sun[None])
    parts["images"] = float(np.sum(it[0] * ivis[0] * np.maximum(idir[0] @ direction, 0.0)))
    return sum(parts.values()), parts
