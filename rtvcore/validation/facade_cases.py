"""Facade cases of a side-lit room, built as Radiance users build them, for glare checks.

A 5 x 10 x 3 m room (walls, floor and ceiling as single polygons, as ``genbox`` makes them)
with one 4 x 1.6 m north window of clear glass, and across a 15 m street a building whose
south face is the case:

- ``glass_facade``: a curtain wall of clear glass (a dark interior 1 m behind it), the sun
  mirrored in its panes;
- ``polished_facade``: a smooth light facade, ``plastic`` of specularity 0.075 and
  roughness 0 (the smooth limit of a metal-like cladding);
- ``metal_facade``: the same facade with roughness 0.02, a metal-like cladding whose
  reflection of the sun is a glossy lobe;
- ``clear_south``: the room turned round, its south window of clear glass with the sun seen
  through it;
- ``ec_tinted``: the same window of electrochromic glass in its tinted state, 1 % visible
  transmittance (65 % clear, the state the other cases' clear glass stands for), the sun
  still a glare source through it;
- ``rough_pane``: the room turned round, its window in the south wall a rough translucent
  pane (``trans``, roughness 0.04, specular transmittance 0.32) with the sun behind it, no
  building across;
- ``roller_shade``: the south room's clear window with a roller shade 5 cm inside it, a
  ``BRTDfunc`` whose openness (direct-direct transmittance, 5 % at normal incidence) and
  direct-hemispherical transmittance follow the Roos model of angular dependence from a
  function file (:data:`ROLLER_CAL`); the sun seen through its openness;
- ``klems_shade``: the same window with a fabric shade as a Klems ``BSDF`` (the XML made by
  Radiance's ``bsdf2klems`` from :data:`FABRIC_CAL`: openness 5 % at normal incidence as a
  narrow forward lobe, diffuse transmittance 8 %, reflectance 0.5 outside / 0.55 inside), as
  honeybee and ClimateStudio users bring shades; behind it the sun is spread over its Klems
  patch, as Radiance renders a ``BSDF``;
- ``klems_absdf``: the same XML as an ``aBSDF``: its through peak (the openness) passes
  straight, so the sun seen through the shade is a disc again.

:func:`case_text` gives a case's Radiance scene text; :func:`case_views` its view points
(position, direction); :func:`selection_case` the case whose sun images (or directly seen
sun) pick the hours worth checking.
"""

from __future__ import annotations

import numpy as np

#: the room: walls facing out, one north window (x 0.5-4.5 m, z 0.8-2.4 m) in the wall y = 10
ROOM = """void plastic floor\n0\n0\n5 .2 .2 .2 0 0
void plastic wall\n0\n0\n5 .5 .5 .5 0 0
void plastic ceiling\n0\n0\n5 .7 .7 .7 0 0
void glass pane\n0\n0\n3 .96 .96 .96
floor polygon f\n0\n0\n12 0 0 0 0 10 0 5 10 0 5 0 0
ceiling polygon c\n0\n0\n12 0 0 3 5 0 3 5 10 3 0 10 3
wall polygon s\n0\n0\n12 0 0 0 5 0 0 5 0 3 0 0 3
wall polygon e\n0\n0\n12 5 0 0 5 10 0 5 10 3 5 0 3
wall polygon w\n0\n0\n12 0 0 0 0 0 3 0 10 3 0 10 0
wall polygon n_sill\n0\n0\n12 0 10 0 0 10 .8 5 10 .8 5 10 0
wall polygon n_head\n0\n0\n12 0 10 2.4 5 10 2.4 5 10 3 0 10 3
wall polygon n_left\n0\n0\n12 0 10 .8 .5 10 .8 .5 10 2.4 0 10 2.4
wall polygon n_right\n0\n0\n12 4.5 10 .8 5 10 .8 5 10 2.4 4.5 10 2.4
pane polygon window\n0\n0\n12 .5 10 .8 .5 10 2.4 4.5 10 2.4 4.5 10 .8
"""

#: the building across the street: its south face at y = 25, 60 m wide, 30 m high
_FACADE = "12 -30 25 0 35 25 0 35 25 30 -30 25 30"
_BEHIND = "12 -30 26 0 -30 26 30 35 26 30 35 26 0"

CASES = {
    "glass_facade": ("void glass facade_glass\n0\n0\n3 .96 .96 .96\n"
                     "void plastic interior\n0\n0\n5 .1 .1 .1 0 0\n"
                     f"facade_glass polygon facade\n0\n0\n{_FACADE}\n"
                     f"interior polygon behind\n0\n0\n{_BEHIND}\n"),
    "polished_facade": ("void plastic cladding\n0\n0\n5 .5 .5 .5 .075 0\n"
                        f"cladding polygon facade\n0\n0\n{_FACADE}\n"),
    "metal_facade": ("void plastic cladding\n0\n0\n5 .5 .5 .5 .075 .02\n"
                     f"cladding polygon facade\n0\n0\n{_FACADE}\n"),
}

#: the room with its window in the south wall (y = 0), the pane's material ``pane``
SOUTH_ROOM = ROOM.replace("wall polygon s\n0\n0\n12 0 0 0 5 0 0 5 0 3 0 0 3\n", (
    "wall polygon s_sill\n0\n0\n12 0 0 0 0 0 .8 5 0 .8 5 0 0\n"
    "wall polygon s_head\n0\n0\n12 0 0 2.4 0 0 3 5 0 3 5 0 2.4\n"
    "wall polygon s_left\n0\n0\n12 0 0 .8 0 0 2.4 .5 0 2.4 .5 0 .8\n"
    "wall polygon s_right\n0\n0\n12 4.5 0 .8 4.5 0 2.4 5 0 2.4 5 0 .8\n"
    "pane polygon window\n0\n0\n12 .5 0 .8 4.5 0 .8 4.5 0 2.4 .5 0 2.4\n")).replace(
    "wall polygon n_sill\n0\n0\n12 0 10 0 0 10 .8 5 10 .8 5 10 0\n"
    "wall polygon n_head\n0\n0\n12 0 10 2.4 5 10 2.4 5 10 3 0 10 3\n"
    "wall polygon n_left\n0\n0\n12 0 10 .8 .5 10 .8 .5 10 2.4 0 10 2.4\n"
    "wall polygon n_right\n0\n0\n12 4.5 10 .8 5 10 .8 5 10 2.4 4.5 10 2.4\n"
    "pane polygon window\n0\n0\n12 .5 10 .8 .5 10 2.4 4.5 10 2.4 4.5 10 .8\n",
    "wall polygon n\n0\n0\n12 0 10 0 0 10 3 5 10 3 5 10 0\n")
#: the south room without its pane's material (the cases that give the pane another)
_SOUTH_OPENING = SOUTH_ROOM.replace("void glass pane\n0\n0\n3 .96 .96 .96\n", "")
#: Radiance's glass of 1 % normal transmittance (transmissivity 0.0109)
EC_TINTED = "void glass pane\n0\n0\n3 .0109 .0109 .0109\n"
#: rd = C (1 - t) = 0.36, td = C t (1 - ts) = 0.216, ts = C t ts = 0.324
FROSTED = "void trans pane\n0\n0\n7 .9 .9 .9 0 .04 .6 .6\n"

#: a roller-shade fabric for BRTDfunc: the Roos model tau(theta) = tau0 (1 - a z^alpha - (1 - a)
#: z^beta), z the incidence angle over 90 degrees, for the openness and for the
#: direct-hemispherical transmittance; the diffuse transmittance (arg 7, for the sky and
#: interreflections) and the sun's scattered excess over it (a Lambertian BRTD)
ROLLER_CAL = """{ Roller-shade fabric, the Roos model of angular dependence.  Real arguments after the
  nine diffuse ones: A10 openness at normal incidence, A11 direct-hemispherical
  transmittance at normal incidence, then a alpha beta of the openness, a alpha beta of the
  direct-hemispherical transmittance. }
zr(c) = Acos(c) / (PI/2);
roos(t0, a, al, be, c) = t0 * max(0, 1 - a*zr(c)^al - (1 - a)*zr(c)^be);
tdd = roos(arg(10), arg(12), arg(13), arg(14), RdotP);
cosl(x, y, z) = x*NxP + y*NyP + z*NzP;
excess(c) = max(0, roos(arg(11), arg(15), arg(16), arg(17), c) - roos(arg(10), arg(12), arg(13), arg(14), c) - arg(7));
tsun(x, y, z) = if(-cosl(x, y, z), excess(-cosl(x, y, z)) / PI, 0);
"""
#: the shade: diffuse reflectance 0.55 (room side) / 0.5, diffuse transmittance 0.06, openness
#: 0.05, direct-hemispherical transmittance 0.16 at normal incidence
ROLLER = ("void BRTDfunc roller\n10 0 0 0 tdd tdd tdd tsun tsun tsun roller.cal\n0\n"
          "17 .5 .5 .5 .55 .55 .55 .06 .06 .06 .05 .16 .9 4 8 .6 2 6\n"
          "roller polygon shade\n0\n0\n12 .5 .05 .8 4.5 .05 .8 4.5 .05 2.4 .5 .05 2.4\n")

#: a fabric for bsdf2klems, f(in, out) [1/sr], the vectors away from the surface, +z its front
#: (outside): openness (the Roos model's angular fall-off, :data:`ROLLER_CAL`'s parameters) as
#: a Gaussian lobe of 4.6 degrees about the straight-through direction, diffuse transmission
#: 0.08, reflection 0.5 outside and 0.55 inside
FABRIC_CAL = """{ Roller-shade fabric as a BSDF function for bsdf2klems (calcomp builtins only) }
zr(c) = acos(min(1, c)) / (PI/2);
open(c) = 0.05 * max(0, 1 - 0.9*zr(c)^4 - 0.1*zr(c)^8);
s = 0.08;
th(ix, iy, iz, ox, oy, oz) = acos(min(1, -(ix*ox + iy*oy + iz*oz)));
lobe(ix, iy, iz, ox, oy, oz) = exp(0 - (th(ix, iy, iz, ox, oy, oz) / s)^2) / (PI * s * s);
fabric(ix, iy, iz, ox, oy, oz) = if(iz * oz, if(iz, 0.5, 0.55) / PI,
    0.08 / PI + open(if(iz, iz, -iz)) * lobe(ix, iy, iz, ox, oy, oz));
"""
#: the fabric shade 5 cm inside the south window, its front (the BSDF's) facing out
KLEMS_SHADE = ("void BSDF fabric\n6 0 fabric.xml 0 0 1 .\n0\n0\n"
               "fabric polygon shade\n0\n0\n12 .5 .05 .8 4.5 .05 .8 4.5 .05 2.4 .5 .05 2.4\n")
#: the same as an aBSDF (m_bsdf.c's through peak extraction)
KLEMS_ABSDF = KLEMS_SHADE.replace("void BSDF fabric\n6 0 fabric.xml", "void aBSDF fabric\n5 fabric.xml")


def fabric_xml(folder) -> str:
    """The Klems XML of :data:`FABRIC_CAL` (full basis), made by Radiance's ``bsdf2klems`` in
    ``folder``; its text."""
    import subprocess
    from pathlib import Path
    from rtvcore.scene.radfile import radiance_bin_env
    folder = Path(folder)
    (folder / "fabric.cal").write_text(FABRIC_CAL)
    out = subprocess.run(["bsdf2klems", "-n", "64", "+forward", "+backward", "-f", "fabric.cal",
                          "fabric"], capture_output=True, text=True, cwd=folder,
                         env=radiance_bin_env(), check=True)
    return out.stdout


#: view points (position (3,), direction (3,)) that see the facade through the window
VIEWS = {
    "centre": (np.array([2.5, 8.5, 1.2]), np.array([0.0, 1.0, 0.0])),
    "side": (np.array([1.2, 8.0, 1.2]), np.array([np.sin(np.radians(30)), np.cos(np.radians(30)), 0.0])),
}


#: view points of the rough pane, looking south at it
SOUTH_VIEWS = {
    "centre": (np.array([2.5, 2.5, 1.2]), np.array([0.0, -1.0, 0.0])),
    "side": (np.array([1.2, 2.0, 1.2]), np.array([np.sin(np.radians(30)), -np.cos(np.radians(30)), 0.0])),
}
#: the cases in the south room, whose views look south
SOUTH_CASES = ("clear_south", "ec_tinted", "rough_pane", "roller_shade", "klems_shade",
               "klems_absdf")
#: every case
ALL_CASES = (*CASES, *SOUTH_CASES)


def case_text(case: str) -> str:
    """The Radiance scene text of a case: the room and the building across (or the pane)."""
    if case == "rough_pane":
        return FROSTED + _SOUTH_OPENING
    if case == "clear_south":
        return SOUTH_ROOM
    if case == "ec_tinted":
        return EC_TINTED + _SOUTH_OPENING
    if case == "roller_shade":
        return SOUTH_ROOM + ROLLER
    if case == "klems_shade":
        return SOUTH_ROOM + KLEMS_SHADE
    if case == "klems_absdf":
        return SOUTH_ROOM + KLEMS_ABSDF
    if case not in CASES:
        raise KeyError(f"unknown facade case '{case}'; cases: {', '.join(ALL_CASES)}")
    return ROOM + CASES[case]


def case_files(case: str, folder=".") -> dict[str, str]:
    """The files a case's scene text refers to (name -> text), written beside it (a BSDF's
    XML made in ``folder``)."""
    if case == "roller_shade":
        return {"roller.cal": ROLLER_CAL}
    if case in ("klems_shade", "klems_absdf"):
        return {"fabric.xml": fabric_xml(folder)}
    return {}


def case_views(case: str) -> dict:
    """The view points of a case: name -> (position (3,), direction (3,))."""
    return SOUTH_VIEWS if case in SOUTH_CASES else VIEWS


def selection_case(case: str) -> tuple[str, bool]:
    """The case whose sun picks a case's hours and whether by its images in the facade plane
    (True) or by the directly seen disc (False: the pane as clear glass)."""
    return ("clear_south", False) if case in SOUTH_CASES else ("polished_facade", True)
