"""Radiance materials the renderers support, and modifier resolution.

Supported material types and their real arguments (Radiance reference
manual):

=========  =====================================================  ==========
type       real arguments                                          strings
=========  =====================================================  ==========
plastic    red green blue specularity roughness                   0
metal      red green blue specularity roughness                   0
trans      red green blue spec rough transmissivity tspec          0
glass      red green blue [refractive_index]  (transmissivities)  0
mirror     red green blue                                          0 or 1
glow       red green blue max_radius                               0
light      red green blue                                          0
illum      red green blue                                          0 or 1
BRTDfunc   9+: front, back diffuse reflectance, diffuse            10+
           transmittance (r g b each)  (:mod:`function_materials`)
=========  =====================================================  ==========

``void`` marks a surface that is not part of the scene (Radiance drops it).
``alias`` copies a material under a new name.  Patterns, textures and
mixtures are not supported: a material must have ``void`` as its modifier.

For ``engine: radiance`` a scene may hold any primitive ``oconv`` accepts
(:data:`FOREIGN`: ``BSDF``, ``BRTDfunc``, patterns, instances, ...): the compiler
keeps their geometry where it can (for point checks and window groups), records
each as *foreign* and Radiance renders it; the Embree engine refuses such a scene.

Materials are stored in a fixed parameter layout (see :data:`PARAM_NAMES`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rtvcore.errors import InputError
from rtvcore.scene.function_materials import FunctionSpec, spec_of
from rtvcore.scene.klems import BsdfSpec, NotKlems, bsdf_spec_of
from rtvcore.scene.radfile import Primitive

#: number of real arguments allowed per material type
MATERIAL_NREALS: dict[str, tuple[int, ...]] = {
    "plastic": (5,),
    "metal": (5,),
    "trans": (7,),
    "glass": (3, 4),
    "mirror": (3,),
    "glow": (4,),
    "light": (3,),
    "illum": (3,),
    "BRTDfunc": (9,),     # at least 9 (more are the function file's arguments)
    "BSDF": (0, 3, 6, 9),  # a Klems matrix (tensor trees: engine radiance)
    "aBSDF": (0, 3, 6, 9),  # the same with its through peak passing straight
}
#: number of string arguments allowed per material type
MATERIAL_NSTRS: dict[str, tuple[int, ...]] = {
    "mirror": (0, 1),
    "illum": (0, 1),
}
#: stored parameter columns
PARAM_NAMES = ("red", "green", "blue", "specularity", "roughness",
               "transmissivity", "tspec", "extra")
#: primitive types recognised but not supported, with the reason given
UNSUPPORTED = {
    "instance": "octree instances", "mesh": "Radiance meshes (convert with obj2rad)",
    "source": "distant sources (skies and suns belong to the sky step)",
    "texfunc": "textures", "texdata": "textures",
    "brightfunc": "patterns", "colorfunc": "patterns", "brightdata": "patterns",
    "colordata": "patterns", "colorpict": "patterns", "brighttext": "patterns",
    "colortext": "patterns", "specfunc": "patterns", "specdata": "patterns",
    "specpict": "patterns",
    "mixfunc": "mixtures", "mixdata": "mixtures", "mixpict": "mixtures",
    "mixtext": "mixtures", "antimatter": "antimatter", "prism1": "prisms",
    "prism2": "prisms", "mist": "participating media", "interface": "dielectric interfaces",
    "dielectric": "dielectrics", "plasfunc": "procedural materials",
    "metfunc": "procedural materials", "transfunc": "procedural materials",
    "plasdata": "data materials", "metdata": "data materials",
    "transdata": "data materials", "spotlight": "spotlights", "ashik2": "ashik2",
    "WGMDfunc": "procedural materials",
    "plastic2": "anisotropic materials", "metal2": "anisotropic materials",
    "trans2": "anisotropic materials",
}


#: primitive types Radiance knows that the Embree engine does not render: the kind of each
#: ("material", "modifier": a pattern or texture, "surface": geometry the compiler cannot
#: tessellate); with ``engine: radiance`` they pass through to Radiance (not ``source``:
#: skies and suns belong to the sky step with either engine)
FOREIGN = {
    **{t: "material" for t in (
        "BSDF", "aBSDF", "plasfunc", "metfunc", "transfunc", "plasdata",
        "metdata", "transdata", "WGMDfunc", "plastic2", "metal2", "trans2", "ashik2",
        "dielectric", "interface", "prism1", "prism2", "mist", "antimatter", "spotlight",
        "mixfunc", "mixdata", "mixpict", "mixtext")},
    **{t: "modifier" for t in (
        "texfunc", "texdata", "brightfunc", "colorfunc", "brightdata", "colordata",
        "colorpict", "brighttext", "colortext", "specfunc", "specdata", "specpict")},
    "instance": "surface", "mesh": "surface",
}
#: foreign materials that may let light through (window groups may name them, point checks
#: see through them): complex glazing and shades, dielectrics, mixtures
FOREIGN_TRANSMITTING = {"BSDF", "aBSDF", "BRTDfunc", "transfunc", "transdata", "trans2",
                        "dielectric", "interface", "prism1", "prism2", "mist",
                        "mixfunc", "mixdata", "mixpict", "mixtext"}


@dataclass(frozen=True)
class Material:
    """A resolved material.

    Attributes
    ----------
    name : str
    mtype : str
        One of :data:`MATERIAL_NREALS`, or a :data:`FOREIGN` material type (its
        parameters then all 0: only Radiance renders it).
    params : tuple of float
        Values in the order of :data:`PARAM_NAMES`.
    alternate : str
        Alternate material name (``mirror``, ``illum``), or ``""``.
    function : FunctionSpec or None
        A ``BRTDfunc``'s expressions, function file and arguments
        (:mod:`rtvcore.scene.function_materials`).
    bsdf : BsdfSpec or None
        A Klems ``BSDF``'s XML, up vector and arguments (:mod:`rtvcore.scene.klems`).
    """

    name: str
    mtype: str
    params: tuple[float, ...]
    alternate: str = ""
    function: FunctionSpec | None = None
    bsdf: BsdfSpec | None = None

    @property
    def reflectance(self) -> float:
        """Photopic grey value 0.265 R + 0.670 G + 0.065 B of the colour arguments."""
        r, g, b = self.params[:3]
        return 0.265 * r + 0.670 * g + 0.065 * b

    @property
    def foreign(self) -> bool:
        """A material only Radiance renders (:data:`FOREIGN`, or a ``BSDF`` that is no thin
        Klems matrix)."""
        return self.mtype not in MATERIAL_NREALS or (self.mtype in ("BSDF", "aBSDF")
                                                      and self.bsdf is None)

    @property
    def transmits(self) -> bool:
        """Light passes through: glass, ``trans`` with transmissivity > 0, ``illum``, or a
        foreign material that may (:data:`FOREIGN_TRANSMITTING`)."""
        if self.mtype in FOREIGN_TRANSMITTING:
            return True
        if self.mtype == "glass":
            return max(self.params[:3]) > 0
        if self.mtype == "trans":
            return self.params[5] > 0 and max(self.params[:3]) > 0 and self.params[3] < 1
        return self.mtype == "illum"


def _params(prim: Primitive) -> tuple[float, ...]:
    r = prim.rargs
    out = [0.0] * len(PARAM_NAMES)
    out[0:3] = r[0:3]
    if prim.ptype in ("plastic", "metal", "trans"):
        out[3], out[4] = r[3], r[4]
    if prim.ptype == "trans":
        out[5], out[6] = r[5], r[6]
    if prim.ptype == "glass":
        out[7] = r[3] if len(r) == 4 else 1.52
    if prim.ptype == "glow":
        out[7] = r[3]
    return tuple(float(v) for v in out)


def _check_ranges(prim: Primitive) -> None:
    r = prim.rargs
    if any(not np.isfinite(v) for v in r):
        raise InputError(f"{prim.ptype} '{prim.ident}': arguments must be finite numbers",
                         prim.path, prim.line)
    if prim.ptype in ("plastic", "metal", "trans", "glass", "mirror"):
        if min(r[0:3]) < 0:
            raise InputError(f"{prim.ptype} '{prim.ident}': colour values must be >= 0",
                             prim.path, prim.line)
    if prim.ptype in ("plastic", "metal", "trans"):
        if not 0 <= r[3] <= 1 or not 0 <= r[4] <= 1:
            raise InputError(f"{prim.ptype} '{prim.ident}': specularity and roughness must be "
                             f"in [0, 1], got {r[3]} and {r[4]}", prim.path, prim.line)
    if prim.ptype == "trans" and (not 0 <= r[5] <= 1 or not 0 <= r[6] <= 1):
        raise InputError(f"trans '{prim.ident}': transmissivity and tspec must be in [0, 1], "
                         f"got {r[5]} and {r[6]}", prim.path, prim.line)
    if prim.ptype == "glass" and len(r) == 4 and r[3] < 1:
        raise InputError(f"glass '{prim.ident}': refractive index must be >= 1, got {r[3]}",
                         prim.path, prim.line)


class MaterialTable:
    """Materials in definition order, resolving names as Radiance does.

    A name refers to its latest definition before the point of use; a
    surface whose modifier is ``void`` is not part of the scene.
    """

    def __init__(self) -> None:
        self.materials: list[Material] = []
        self._index: dict[str, int] = {}
        self._kinds: dict[str, str] = {}
        #: foreign patterns and textures defined so far, each with its own modifier (a pattern
        #: modifies a material, or is modified by one: Radiance follows the chain to a material)
        self._foreign_modifiers: dict[str, str] = {}

    def __len__(self) -> int:
        return len(self.materials)

    def define_foreign(self, prim: Primitive) -> bool:
        """Add a :data:`FOREIGN` material or modifier (for ``engine: radiance``): a material
        under its name with all parameters 0, a pattern or texture as a name materials may
        be modified by.  Returns whether the primitive was a material or modifier (False:
        a surface, for the caller)."""
        kind = FOREIGN.get(prim.ptype)
        if kind == "modifier":
            self._foreign_modifiers[prim.ident] = prim.modifier
        elif kind == "material":
            self._add(Material(prim.ident, prim.ptype, (0.0,) * len(PARAM_NAMES)))
        return kind in ("material", "modifier")

    def foreign_modifier(self, name: str) -> bool:
        """``name`` is a foreign pattern or texture defined so far."""
        return name in self._foreign_modifiers

    def define(self, prim: Primitive, foreign_ok: bool = False) -> bool:
        """Add a material or alias primitive; returns whether it was taken as a
        :data:`FOREIGN` material (with ``foreign_ok``: a ``BSDF`` the Embree engine does not
        read, a tensor tree or a proxy).

        ``foreign_ok``: a material may be modified by a foreign pattern or texture (defined
        before by :meth:`define_foreign`; Radiance applies it, the compiler ignores it).

        Raises
        ------
        InputError
            Wrong argument counts or values, a modifier that is a pattern,
            or an alias of an unknown material.
        """
        if prim.ptype == "alias":
            ref = prim.sargs[0]
            if foreign_ok and ref in self._foreign_modifiers:
                self._foreign_modifiers[prim.ident] = self._foreign_modifiers[ref]
                return False
            if prim.modifier not in ("void", "inherit") and prim.modifier not in self._index \
                    and not (foreign_ok and prim.modifier in self._foreign_modifiers):
                raise InputError(f"alias '{prim.ident}': modifier '{prim.modifier}' is not "
                                 "defined (patterns and textures are not supported)",
                                 prim.path, prim.line)
            if ref not in self._index:
                raise InputError(f"alias '{prim.ident}' refers to '{ref}', which is not a "
                                 "material defined before it", prim.path, prim.line)
            base = self.materials[self._index[ref]]
            self._add(Material(prim.ident, base.mtype, base.params, base.alternate, base.function,
                               base.bsdf))
            return False
        if prim.modifier != "void" and not (foreign_ok and prim.modifier in self._foreign_modifiers):
            raise InputError(f"{prim.ptype} '{prim.ident}' has modifier '{prim.modifier}': "
                             "materials must be modified by void (patterns, textures and "
                             "mixtures are not supported by the Embree engine; with engine: "
                             "radiance, Radiance applies them)", prim.path, prim.line)
        if prim.ptype in ("BSDF", "aBSDF"):
            try:
                spec = bsdf_spec_of(prim.ident, prim.sargs, prim.rargs, prim.path, prim.line,
                                    prim.ptype)
            except NotKlems:
                if not foreign_ok:
                    raise
                self.define_foreign(prim)   # a tensor tree, a proxy: Radiance renders it
                return True
            self._add(Material(prim.ident, prim.ptype, (0.0,) * len(PARAM_NAMES), "", None, spec))
            return False
        if prim.ptype == "BRTDfunc":
            if prim.iargs:
                raise InputError(f"BRTDfunc '{prim.ident}' takes no integer arguments",
                                 prim.path, prim.line)
            spec = spec_of(prim.ident, prim.sargs, prim.rargs, prim.path, prim.line)
            params = (*(float(v) for v in prim.rargs[:3]), 0.0, 0.0, 0.0, 0.0, 0.0)
            self._add(Material(prim.ident, prim.ptype, params, "", spec))
            return False
        nreal = MATERIAL_NREALS[prim.ptype]
        if len(prim.rargs) not in nreal:
            allowed = " or ".join(str(k) for k in nreal)
            raise InputError(f"{prim.ptype} '{prim.ident}' needs {allowed} real arguments, "
                             f"got {len(prim.rargs)}", prim.path, prim.line)
        nstr = MATERIAL_NSTRS.get(prim.ptype, (0,))
        if len(prim.sargs) not in nstr:
            allowed = " or ".join(str(k) for k in nstr)
            raise InputError(f"{prim.ptype} '{prim.ident}' needs {allowed} string arguments, "
                             f"got {len(prim.sargs)}", prim.path, prim.line)
        if prim.iargs:
            raise InputError(f"{prim.ptype} '{prim.ident}' takes no integer arguments, "
                             f"got {len(prim.iargs)}", prim.path, prim.line)
        _check_ranges(prim)
        alt = prim.sargs[0] if prim.sargs else ""
        self._add(Material(prim.ident, prim.ptype, _params(prim), alt))
        return False

    def _add(self, mat: Material) -> None:
        self._index[mat.name] = len(self.materials)
        self.materials.append(mat)

    def add_material(self, mat: Material) -> int:
        """Add an already resolved material (from a mesh assignment); returns its index."""
        self._add(mat)
        return self._index[mat.name]

    def lookup(self, name: str, prim: Primitive) -> int | None:
        """Index of the material a surface's modifier names; None for void.

        Raises
        ------
        InputError
            If the modifier is not defined before the surface.
        """
        seen = set()
        while name in self._foreign_modifiers and name not in self._index and name not in seen:
            seen.add(name)      # a pattern modified by a material: that material (Radiance's
            name = self._foreign_modifiers[name]      # findmaterial follows the chain)
        if name == "void":
            return None
        if name not in self._index:
            raise InputError(f"{prim.ptype} '{prim.ident}': modifier '{name}' is not defined "
                             "before it (missing modifier)", prim.path, prim.line)
        return self._index[name]

    def index_of(self, name: str) -> int:
        """Index of the latest material called ``name``; KeyError if none."""
        return self._index[name]

    def names(self) -> list[str]:
        return [m.name for m in self.materials]


def params_array(materials: list[Material]) -> np.ndarray:
    """Material parameters as an array.

    Returns
    -------
    (n, 8) float64
        Columns as in :data:`PARAM_NAMES`.
    """
    if not materials:
        return np.zeros((0, len(PARAM_NAMES)))
    return np.array([m.params for m in materials], dtype=np.float64)
