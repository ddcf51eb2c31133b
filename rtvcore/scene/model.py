"""Compiling Radiance scene files and meshes into one triangle scene.

The compiled scene (schema ``rtv-scene`` version 3) is one HDF5 file:

==================  ==============  =============================================
dataset             shape, type     meaning
==================  ==============  =============================================
vertices            (n, 3) float32  vertex positions relative to ``origin`` [m]
triangles           (m, 3) int32    vertex indices, counter-clockwise = front
normals             (m, 3) float32  unit front normals
material_index      (m,) int32      row of the material table
surface_index       (m,) int32      row of ``surfaces`` (the source primitive)
surfaces            (k,) str        identifier of each source surface
surface_modifier    (k,) str        the modifier (material) name of each surface
materials/name      (j,) str        material names
materials/type      (j,) str        Radiance type (plastic, glass, ...)
materials/params    (j, 8) float64  see :data:`rtvcore.scene.materials.PARAM_NAMES`
materials/alternate (j,) str        alternate material name or ""
materials/function  (j,) str        a BRTDfunc's FunctionSpec as JSON, else ""
materials/bsdf      (j,) str        a Klems BSDF's BsdfSpec as JSON (its XML), else ""
==================  ==============  =============================================

Root attributes: ``origin`` (3 float64, the world position of local
(0, 0, 0)), ``degenerate_dropped``, ``scene_hash`` (SHA-256 of the inputs and
settings), ``sources`` (JSON list of input files with their hashes).

Coordinates are shifted to a local origin (the rounded centre of the
bounding box) before they are stored as float32, so that a building placed
at 10^5 m keeps millimetre precision.
"""

from __future__ import annotations

import hashlib
import json
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path
from typing import Sequence

import h5py
import numpy as np

from rtvcore.errors import InputError
from rtvcore.h5store import atomic_h5, open_checked, sha256_file
from rtvcore.scene.materials import (FOREIGN, MATERIAL_NREALS, PARAM_NAMES, UNSUPPORTED, Material,
                        MaterialTable, params_array)
from rtvcore.scene.function_materials import FunctionSpec
from rtvcore.scene.klems import BsdfSpec
from rtvcore.scene.radfile import parse_file, parse_text
from rtvcore.scene.tessellate import CURVED_TYPES, SURFACE_TYPES, newell_normal, tessellate, triangle_areas

SCHEMA = "rtv-scene"
SCHEMA_VERSION = 3
#: triangles whose area is below this [m2] are dropped as degenerate
MIN_TRIANGLE_AREA = 1e-10


@dataclass
class Scene:
    """A compiled triangle scene in local coordinates.

    Attributes
    ----------
    vertices : (n, 3) float32
        Local coordinates [m]; world = vertices + origin.
    triangles : (m, 3) int32
    normals : (m, 3) float32
    material_index : (m,) int32
    surface_index : (m,) int32
    surfaces : list of str
    surface_modifier : list of str
    materials : list of Material
    origin : (3,) float64
    degenerate_dropped : int
    scene_hash : str
    sources : list of dict
    """

    vertices: np.ndarray
    triangles: np.ndarray
    normals: np.ndarray
    material_index: np.ndarray
    surface_index: np.ndarray
    surfaces: list[str]
    surface_modifier: list[str]
    materials: list[Material]
    origin: np.ndarray
    degenerate_dropped: int = 0
    scene_hash: str = ""
    sources: list[dict] = field(default_factory=list)
    #: per surface: tessellated from a curved primitive (sphere, cone, cylinder, ...), whose
    #: flat facets only approximate it (no sun images in them, :func:`~rtvcore.engine.mirrors.image_planes`)
    surface_curved: list[bool] = field(default_factory=list)
    #: primitives only Radiance renders ("type 'name' (file:line)"), compiled for
    #: ``engine: radiance`` (:data:`rtvcore.scene.materials.FOREIGN`); the Embree engine
    #: refuses a scene that has any
    foreign: list[str] = field(default_factory=list)

    @property
    def n_triangles(self) -> int:
        return int(len(self.triangles))

    def bounds(self) -> np.ndarray:
        """World-coordinate bounding box, (2, 3) float64 [min, max]."""
        if len(self.vertices) == 0:
            return np.zeros((2, 3))
        v = self.vertices.astype(np.float64)
        return np.stack([v.min(0), v.max(0)]) + self.origin

    def to_local(self, points: np.ndarray) -> np.ndarray:
        """World coordinates (n, 3) float64 to local float64 coordinates."""
        return np.asarray(points, dtype=np.float64) - self.origin

    def material_names(self) -> list[str]:
        return [m.name for m in self.materials]

    def triangles_of_modifiers(self, names: list[str]) -> np.ndarray:
        """Boolean mask (m,) of triangles whose surface modifier is in ``names``."""
        mods = np.array(self.surface_modifier + [""], dtype=object)
        return np.isin(mods[self.surface_index], list(names))

    def curved_triangles(self) -> np.ndarray:
        """Boolean mask (m,) of triangles tessellated from curved primitives."""
        if not self.surface_curved:
            return np.zeros(len(self.triangles), dtype=bool)
        return np.asarray(self.surface_curved, dtype=bool)[self.surface_index]

    def material_counts(self) -> dict[str, int]:
        counts = Counter(self.material_index.tolist())
        return {self.materials[i].name: counts.get(i, 0) for i in range(len(self.materials))}

    def areas(self) -> np.ndarray:
        """Triangle areas (m,) float64 [m2]."""
        return triangle_areas(self.vertices, self.triangles)

    # -- HDF5 -------------------------------------------------------------
    def write(self, path: str | Path) -> None:
        """Write the scene atomically (see the module docstring for the layout)."""
        str_dt = h5py.string_dtype()
        attrs = {"degenerate_dropped": int(self.degenerate_dropped),
                 "scene_hash": self.scene_hash, "sources": json.dumps(self.sources)}
        if self.foreign:
            attrs["foreign"] = json.dumps(self.foreign)
        with atomic_h5(path, SCHEMA, SCHEMA_VERSION, attrs) as f:
            f.attrs["origin"] = self.origin
            f.create_dataset("vertices", data=self.vertices.astype(np.float32), compression="gzip")
            f.create_dataset("triangles", data=self.triangles.astype(np.int32), compression="gzip")
            f.create_dataset("normals", data=self.normals.astype(np.float32), compression="gzip")
            f.create_dataset("material_index", data=self.material_index.astype(np.int32))
            f.create_dataset("surface_index", data=self.surface_index.astype(np.int32))
            f.create_dataset("surfaces", data=np.array(self.surfaces, dtype=object), dtype=str_dt)
            f.create_dataset("surface_modifier", data=np.array(self.surface_modifier, dtype=object),
                             dtype=str_dt)
            if any(self.surface_curved):
                f.create_dataset("surface_curved", data=np.asarray(self.surface_curved, dtype=np.uint8))
            g = f.create_group("materials")
            g.create_dataset("name", data=np.array(self.material_names(), dtype=object), dtype=str_dt)
            g.create_dataset("type", data=np.array([m.mtype for m in self.materials], dtype=object),
                             dtype=str_dt)
            g.create_dataset("params", data=params_array(self.materials))
            g.create_dataset("alternate", data=np.array([m.alternate for m in self.materials],
                                                        dtype=object), dtype=str_dt)
            g.create_dataset("function", data=np.array(
                [m.function.to_json() if m.function else "" for m in self.materials],
                dtype=object), dtype=str_dt)
            g.create_dataset("bsdf", data=np.array(
                [m.bsdf.to_json() if m.bsdf else "" for m in self.materials],
                dtype=object), dtype=str_dt)
            g.attrs["param_names"] = json.dumps(PARAM_NAMES)

    @classmethod
    def read(cls, path: str | Path) -> "Scene":
        """Read a compiled scene, checking schema and shapes.

        Raises
        ------
        InputError
            Wrong schema, incomplete file, or inconsistent array shapes.
        """
        with open_checked(path, SCHEMA, SCHEMA_VERSION) as f:
            try:
                verts = f["vertices"][()]
                tris = f["triangles"][()]
                normals = f["normals"][()]
                mat_index = f["material_index"][()]
                surf_index = f["surface_index"][()]
                surfaces = [s.decode() if isinstance(s, bytes) else s for s in f["surfaces"][()]]
                surf_mod = [s.decode() if isinstance(s, bytes) else s
                            for s in f["surface_modifier"][()]]
                g = f["materials"]
                names = [s.decode() for s in g["name"][()]]
                types = [s.decode() for s in g["type"][()]]
                params = g["params"][()]
                alts = [s.decode() for s in g["alternate"][()]]
                funcs = [FunctionSpec.from_json(s.decode()) if s else None
                         for s in g["function"][()]]
                bsdfs = [BsdfSpec.from_json(s.decode()) if s else None for s in g["bsdf"][()]]
                origin = np.asarray(f.attrs["origin"], dtype=np.float64)
                dropped = int(f.attrs.get("degenerate_dropped", 0))
                shash = str(f.attrs.get("scene_hash", ""))
                sources = json.loads(f.attrs.get("sources", "[]"))
                foreign = json.loads(f.attrs.get("foreign", "[]"))
                curved = [bool(c) for c in f["surface_curved"][()]] if "surface_curved" in f else []
            except KeyError as exc:
                raise InputError(f"compiled scene lacks dataset {exc}", str(path)) from None
        m = len(tris)
        ok = (verts.ndim == 2 and verts.shape[1] == 3 and tris.ndim == 2 and tris.shape[1] == 3
              and normals.shape == (m, 3) and mat_index.shape == (m,) and surf_index.shape == (m,)
              and params.shape == (len(names), len(PARAM_NAMES)) and origin.shape == (3,)
              and len(types) == len(names) == len(alts) == len(funcs) == len(bsdfs)
              and len(surfaces) == len(surf_mod)
              and len(curved) in (0, len(surfaces)))
        if ok and m:
            ok = (tris.min() >= 0 and tris.max() < len(verts) and mat_index.min() >= 0
                  and mat_index.max() < len(names) and surf_index.min() >= 0
                  and surf_index.max() < len(surfaces))
        if not ok:
            raise InputError("compiled scene has inconsistent array shapes or indices", str(path))
        for t in types:
            if t not in MATERIAL_NREALS and not (foreign and FOREIGN.get(t) == "material"):
                raise InputError(f"compiled scene has unknown material type '{t}'", str(path))
        mats = [Material(n, t, tuple(float(x) for x in p), a, fn, bs)
                for n, t, p, a, fn, bs in zip(names, types, params, alts, funcs, bsdfs)]
        return cls(verts, tris, normals, mat_index, surf_index, surfaces, surf_mod, mats, origin,
                   dropped, shash, sources, curved, foreign)


@dataclass(frozen=True)
class MeshSpec:
    """A mesh file of the scene (config ``scene.meshes[]``): OBJ / PLY / glTF, its materials
    by mesh material or object name, a ``default`` material, a ``scale`` to metres."""

    file: str
    materials: dict[str, str] = field(default_factory=dict)
    default: str | None = None
    scale: float = 1.0

    def identity(self) -> str:
        """Canonical JSON of the spec (part of the scene hash)."""
        d = {"file": self.file, "materials": self.materials, "scale": self.scale}
        if self.default is not None:
            d["default"] = self.default
        return json.dumps(d, sort_keys=True)


@dataclass(frozen=True)
class WindowGroup:
    """A window group as the scene sees it (config ``window_groups[]``): the glazing modifiers
    of its windows and its apertures, openings without glass, each a plane polygon
    ((k, 3) [m] vertices)."""

    name: str
    modifiers: tuple[str, ...] = ()
    apertures: tuple[tuple[tuple[float, float, float], ...], ...] = ()


def _load_mesh(spec: MeshSpec, table: MaterialTable) -> list[tuple[str, str, int, np.ndarray, np.ndarray]]:
    """Load an OBJ / PLY / glTF file with trimesh and assign materials by name.

    Parameters
    ----------
    spec : MeshSpec

    Returns
    -------
    list of (surface name, modifier, material index, verts (n, 3) float64, tris (m, 3))
    """
    import trimesh

    path = Path(spec.file)
    if not path.is_file():
        raise InputError("mesh file not found", str(path))
    try:
        loaded = trimesh.load(str(path), force="scene", process=False)
    except Exception as exc:  # trimesh raises many types for bad files
        raise InputError(f"mesh could not be read: {exc}", str(path)) from None
    mapping, default, scale = spec.materials, spec.default, float(spec.scale)
    out = []
    seen: list[str] = []
    for node in loaded.graph.nodes_geometry:
        transform, geom_name = loaded.graph[node]
        geom = loaded.geometry[geom_name]
        if not hasattr(geom, "faces") or len(geom.faces) == 0:
            continue
        mat_name = getattr(getattr(geom.visual, "material", None), "name", None)
        keys = [k for k in (mat_name, geom_name, node) if k]
        seen.extend(k for k in keys if k not in seen)
        target = next((mapping[k] for k in keys if k in mapping), default)
        if target is None:
            raise InputError(f"no material assigned to mesh part {keys[0]!r} (names "
                             f"{keys}); add it to 'materials' or set 'default' "
                             f"(known materials: {', '.join(table.names()) or 'none'})", str(path))
        try:
            mi = table.index_of(target)
        except KeyError:
            raise InputError(f"mesh part {keys[0]!r} is assigned material {target!r}, which no "
                             "scene file defines", str(path)) from None
        verts = np.asarray(geom.vertices, dtype=np.float64)
        verts = (np.c_[verts, np.ones(len(verts))] @ np.asarray(transform).T)[:, :3] * scale
        out.append((f"{path.name}:{node}", target, mi, verts,
                    np.asarray(geom.faces, dtype=np.int64)))
    unused = [k for k in mapping if k not in seen]
    if unused:
        raise InputError(f"'materials' names {', '.join(repr(k) for k in unused)}, which no part "
                         f"of the mesh is called (its material, geometry or node names: "
                         f"{', '.join(seen) or 'none'}); a misspelt name would leave its part "
                         "with the default material", str(path))
    return out


#: modifier of the invisible surfaces that stand for a window group's apertures
APERTURE_PREFIX = "rtv_aperture."
#: an aperture polygon's vertices may lie this far off its plane [m]
APERTURE_PLANARITY = 1e-3


def aperture_modifier(group: str) -> str:
    """The modifier of window group ``group``'s aperture surfaces."""
    return APERTURE_PREFIX + group


def group_modifiers(group: WindowGroup) -> list[str]:
    """Every modifier whose surfaces belong to a window group: its glazing and its apertures."""
    mods = list(group.modifiers)
    if group.apertures:
        mods.append(aperture_modifier(group.name))
    return mods


def aperture_text(groups: Sequence[WindowGroup] | None) -> str:
    """Radiance text of the window groups' aperture polygons.

    Each group with ``apertures`` gets a material ``rtv_aperture.<group>``:
    ``glass`` of transmissivity 1 and refractive index 1, which neither
    reflects nor absorbs (an open opening: both engines pass light straight
    through), and one polygon per aperture.  The engines tag these surfaces
    with the group like its glazing, so the group's shade closes them and the
    light through them is credited to the group.

    Raises
    ------
    InputError
        An aperture that is not a plane polygon of positive area, named by its
        config key.
    """
    out = []
    for i, g in enumerate(groups or []):
        polys = g.apertures
        if not polys:
            continue
        mod = aperture_modifier(g.name)
        out.append(f"# window group '{g.name}': apertures (open: no reflection, no absorption)\n"
                   f"void glass {mod}\n0\n0\n4 1 1 1 1\n")
        for k, poly in enumerate(polys):
            key = f"config.window_groups[{i}].apertures[{k}]"
            v = np.asarray(poly, dtype=np.float64)
            if v.ndim != 2 or v.shape[1] != 3 or len(v) < 3 or not np.isfinite(v).all():
                raise InputError(f"{key}: an aperture is a polygon of at least 3 [x, y, z] vertices")
            normal = newell_normal(v)
            area = 0.5 * np.linalg.norm(normal)
            if area < 1e-6:
                raise InputError(f"{key}: the aperture polygon has no area ({area:.3g} m2); give "
                                 "its corners in order around the opening")
            off = np.abs((v - v.mean(0)) @ (normal / (2 * area))).max()
            if off > APERTURE_PLANARITY:
                raise InputError(f"{key}: the aperture's vertices lie up to {off * 1000:.1f} mm off "
                                 f"its plane; allowed: {APERTURE_PLANARITY * 1000:g} mm (split it "
                                 "into plane polygons)")
            coords = "  ".join(" ".join(f"{x:.9g}" for x in row) for row in v)
            out.append(f"{mod} polygon {g.name}.aperture.{k}\n0\n0\n{3 * len(v)} {coords}\n")
    return "".join(out)


def compile_scene(rad_files: Sequence[str], meshes: Sequence[MeshSpec] | None = None,
                  tolerance: float = 0.01, allow_commands: bool = False,
                  window_groups: Sequence[WindowGroup] | None = None,
                  foreign_ok: bool = False) -> Scene:
    """Compile Radiance files and meshes into a :class:`Scene`.

    Parameters
    ----------
    rad_files : list of path
        Radiance scene files, read in order (materials before use).
    meshes : list of MeshSpec, optional
    tolerance : float
        Tessellation tolerance for curved surfaces [m].
    allow_commands : bool
        Run ``!command`` lines with the pyradiance tools.
    window_groups : list of WindowGroup, optional
        Their ``apertures`` become surfaces (see
        :func:`aperture_text`), read after the files and meshes.
    foreign_ok : bool
        ``engine: radiance``: accept every primitive Radiance knows
        (:data:`~rtvcore.scene.materials.FOREIGN`), listed in ``Scene.foreign``: foreign
        materials keep their surfaces' geometry, foreign patterns are ignored, instances,
        meshes and sources have no geometry here (Radiance renders them all).

    Raises
    ------
    InputError
        Unknown or unsupported primitive, bad arguments, missing modifier,
        missing file: the message names file and line.
    """
    if tolerance <= 0:
        raise InputError(f"tessellation tolerance must be > 0, got {tolerance}")
    table = MaterialTable()
    parts: list[tuple[str, str, int, np.ndarray, np.ndarray]] = []
    hasher = hashlib.sha256()
    sources = []
    foreign: list[str] = []
    curved: list[bool] = []
    inputs = [(path, None) for path in rad_files]
    apertures = aperture_text(window_groups)
    if apertures:
        inputs.append(("config.window_groups", apertures))
    for path, text in inputs:
        if text is None:
            prims = parse_file(path, allow_commands)
            digest = sha256_file(path)
        else:
            prims = parse_text(text, path)
            digest = hashlib.sha256(text.encode()).hexdigest()
        hasher.update(digest.encode())
        sources.append({"file": str(path), "sha256": digest})
        for prim in prims:
            if prim.ptype in MATERIAL_NREALS or prim.ptype == "alias":
                if table.define(prim, foreign_ok):
                    foreign.append(_foreign_entry(prim))
                if foreign_ok and prim.modifier != "void" and table.foreign_modifier(prim.modifier):
                    foreign.append(_foreign_entry(prim, f"modified by '{prim.modifier}'"))
            elif prim.ptype in SURFACE_TYPES:
                mi = table.lookup(prim.modifier, prim)
                if mi is None:
                    continue
                if table.foreign_modifier(prim.modifier):
                    foreign.append(_foreign_entry(prim, f"modified by '{prim.modifier}'"))
                verts, tris = tessellate(prim, tolerance)
                parts.append((prim.ident, prim.modifier, mi, verts, tris))
                curved.append(prim.ptype in CURVED_TYPES)
            elif foreign_ok and prim.ptype in FOREIGN:
                if not table.define_foreign(prim):
                    foreign.append(_foreign_entry(prim, "no geometry for point checks"))
                else:
                    foreign.append(_foreign_entry(prim))
            elif prim.ptype in UNSUPPORTED or prim.ptype in FOREIGN:
                why = UNSUPPORTED.get(prim.ptype, prim.ptype)
                raise InputError(f"primitive '{prim.ident}' of type '{prim.ptype}' is not "
                                 f"supported by the Embree engine ({why}); set engine: radiance "
                                 "to have Radiance render it; the Embree engine's surfaces: "
                                 f"{', '.join(SURFACE_TYPES)}; materials: "
                                 f"{', '.join(MATERIAL_NREALS)}, alias, void",
                                 prim.path, prim.line)
            else:
                raise InputError(f"unknown primitive type '{prim.ptype}' (identifier "
                                 f"'{prim.ident}'); supported surfaces: {', '.join(SURFACE_TYPES)}; "
                                 f"materials: {', '.join(MATERIAL_NREALS)}, alias, void; with "
                                 f"engine: radiance also {', '.join(sorted(FOREIGN))}",
                                 prim.path, prim.line)
    for spec in meshes or []:
        mesh_parts = _load_mesh(spec, table)
        parts.extend(mesh_parts)
        curved.extend([False] * len(mesh_parts))
        digest = sha256_file(spec.file)
        hasher.update(digest.encode())
        hasher.update(spec.identity().encode())
        sources.append({"file": str(spec.file), "sha256": digest})
    for mat in table.materials:     # a BRTDfunc's function file, a BSDF's XML are inputs
        for spec in (mat.function, mat.bsdf):
            if spec is not None:
                hasher.update(spec.to_json().encode())
    hasher.update(json.dumps({"tolerance": tolerance, "version": SCHEMA_VERSION}).encode())
    scene = _assemble(parts, table, hasher.hexdigest(), sources)
    scene.foreign = foreign
    scene.surface_curved = curved if any(curved) else []
    return scene


def _foreign_entry(prim, note: str = "") -> str:
    """How ``Scene.foreign`` names a primitive only Radiance renders."""
    return f"{prim.ptype} '{prim.ident}' ({prim.path}:{prim.line}{', ' + note if note else ''})"


def _assemble(parts, table: MaterialTable, scene_hash: str, sources: list[dict]) -> Scene:
    if not parts:
        raise InputError("the scene has no surfaces (every surface is void or the files are empty)")
    all_v = [p[3] for p in parts]
    lo = np.min([v.min(0) for v in all_v], axis=0)
    hi = np.max([v.max(0) for v in all_v], axis=0)
    origin = np.round((lo + hi) / 2.0)
    offsets = np.cumsum([0] + [len(v) for v in all_v])[:-1]
    verts = np.concatenate(all_v) - origin
    tris = np.concatenate([p[4] + o for p, o in zip(parts, offsets)])
    counts = [len(p[4]) for p in parts]
    mat_index = np.repeat([p[2] for p in parts], counts).astype(np.int32)
    surf_index = np.repeat(np.arange(len(parts)), counts).astype(np.int32)
    verts32 = verts.astype(np.float32)
    # degenerate: repeated index, or zero area after float32 rounding
    cross = np.cross(verts32[tris[:, 1]].astype(np.float64) - verts32[tris[:, 0]],
                     verts32[tris[:, 2]].astype(np.float64) - verts32[tris[:, 0]])
    area2 = np.linalg.norm(cross, axis=1)
    keep = (area2 > 2 * MIN_TRIANGLE_AREA) & (tris[:, 0] != tris[:, 1]) & \
           (tris[:, 1] != tris[:, 2]) & (tris[:, 0] != tris[:, 2])
    dropped = int((~keep).sum())
    tris, mat_index, surf_index = tris[keep], mat_index[keep], surf_index[keep]
    normals = (cross[keep] / area2[keep, None]).astype(np.float32)
    if len(tris) == 0:
        raise InputError("the scene has no non-degenerate triangles")
    return Scene(verts32, tris.astype(np.int32), normals, mat_index, surf_index,
                 [p[0] for p in parts], [p[1] for p in parts], list(table.materials),
                 origin, dropped, scene_hash, sources)


def surface_modifier_materials(scene: Scene) -> dict[str, Material]:
    """Each modifier that surfaces of the scene use (with triangles), and its material."""
    used, first = np.unique(scene.surface_index, return_index=True)
    mat_of = scene.material_index[first]
    out: dict[str, Material] = {}
    for s, mi in zip(used.tolist(), mat_of.tolist()):
        out.setdefault(scene.surface_modifier[s], scene.materials[mi])
    return out


def glazing_modifiers(scene: Scene) -> list[str]:
    """Modifiers of surfaces that transmit light (glass, trans, illum), sorted."""
    return sorted(n for n, m in surface_modifier_materials(scene).items()
                  if m.transmits and not n.startswith(APERTURE_PREFIX))


def check_window_groups(scene: Scene, groups: Sequence[WindowGroup]) -> None:
    """Refuse window groups whose modifiers name no glazing surface of the scene.

    A group's blinds act on the surfaces its modifiers name; a misspelt
    modifier would leave that window unshaded all year without a word.

    Parameters
    ----------
    scene : Scene
    groups : list of WindowGroup

    Raises
    ------
    InputError
        Naming the group, the modifier, why it does not match, and the
        glazing modifiers the scene has.
    """
    mods = surface_modifier_materials(scene)
    glazing = ", ".join(glazing_modifiers(scene)) or "none"
    defined = {m.name: m for m in scene.materials}
    for i, g in enumerate(groups):
        if g.apertures and aperture_modifier(g.name) not in mods:
            raise InputError(f"config.window_groups[{i}].apertures: window group '{g.name}' has "
                             "apertures, but the scene was compiled without them; compile it with "
                             "'rtv scene compile --config' (the workflow's scene step does)")
        for j, mod in enumerate(g.modifiers):
            key = f"config.window_groups[{i}].modifiers[{j}]: '{mod}' of window group '{g.name}'"
            if mod in mods and mods[mod].transmits:
                continue
            if mod in mods:
                why = (f"is on surfaces of {mods[mod].mtype} material, which lets no light "
                       "through; a window group names the glazing its blinds cover")
            elif mod in defined:
                why = "is a material of the scene, but no surface uses it"
            else:
                why = "matches no surface of the scene"
            raise InputError(f"{key} {why}; glazing modifiers in the scene: {glazing}")


def scene_info(scene: Scene) -> str:
    """Human-readable summary: triangles, materials with counts, bounding box."""
    b = scene.bounds()
    lines = [f"triangles: {scene.n_triangles}",
             f"degenerate triangles dropped: {scene.degenerate_dropped}",
             f"surfaces: {len(scene.surfaces)}",
             f"bounding box min: {b[0][0]:.3f} {b[0][1]:.3f} {b[0][2]:.3f}",
             f"bounding box max: {b[1][0]:.3f} {b[1][1]:.3f} {b[1][2]:.3f}",
             f"local origin: {scene.origin[0]:.3f} {scene.origin[1]:.3f} {scene.origin[2]:.3f}",
             f"scene hash: {scene.scene_hash}",
             "materials (name, type, triangles):"]
    counts = scene.material_counts()
    for m in scene.materials:
        lines.append(f"  {m.name:24s} {m.mtype:8s} {counts.get(m.name, 0)}")
    return "\n".join(lines)
