"""``BSDF`` materials with Klems matrices (LBNL WINDOW / IGSDB / ``bsdf2klems`` XML), as
Radiance's ``m_bsdf.c`` and ``bsdf_m.c`` read them.

Arguments (Radiance reference manual)::

    mod BSDF id
    6+ thick BSDFfile ux uy uz funcfile [transform]
    0
    0|3|6|9 rfdif gfdif bfdif  rbdif gbdif bbdif  rtdif gtdif btdif

The BSDF's frame is Z = the surface normal (Radiance's front side), X = up x N normalised,
Y = N x X.  Directions below are unit vectors pointing away from the surface: ``a`` towards
where light comes from (the source), ``b`` towards where it goes (the viewer).

The XML's sides are WINDOW's: its "front" is Radiance's back, so "Transmission Front" is
the transmission of light incident on Radiance's back (``tb``), "Reflection Back" the
reflection on Radiance's front (``rf``).  A matrix block with ``IncidentDataStructure``
``Columns`` lists M[out, in] row by row (consecutive values vary the incident patch).  A
patch index of a direction is found as ``bsdf_m.c``'s ``fo_getndx`` does on the direction
mirrored into the front hemisphere, an incident direction also turned by 180 degrees about
the normal (so the straight-through pair has equal indices).  A missing transmission block
is the other one by reciprocity; a missing reflection block is none (the real arguments'
diffuse values still apply, added to the matrix as Radiance adds them).  Values are the
"Visible" (CIE Y) blocks: photopic, as everything in this package.

``aBSDF`` (the same arguments without the thickness) is the same matrix with its through
peak taken out and passed straight, as m_bsdf.c's compute_through finds it
(:meth:`KlemsMaterial.through`).  Only Klems matrices are read here; a tensor-tree BSDF and a
BSDF of non-zero thickness (a proxy) are Radiance's to render (``engine: radiance``).
"""

from __future__ import annotations

import json
import re
import xml.etree.ElementTree as ET
from dataclasses import dataclass

import numpy as np

from rtvcore.errors import InputError
from rtvcore.scene.radfile import find_beside

#: the LBNL Klems bases (name: ring bounds [deg] from 0 to 90, azimuth divisions per ring),
#: as Radiance's bsdf2klems writes them; used where a file names a basis it does not define
#: (a basis the file defines is taken from the file)
STANDARD_BASES = {
    "LBNL/Klems Full": ((0, 5, 15, 25, 35, 45, 55, 65, 75, 90), (1, 8, 16, 20, 24, 24, 24, 16, 12)),
    "LBNL/Klems Half": ((0, 6.5, 19.5, 32.5, 45.5, 58.5, 71.5, 90), (1, 8, 12, 16, 20, 12, 8)),
    "LBNL/Klems Quarter": ((0, 9, 27, 45, 63, 90), (1, 8, 12, 12, 8)),
}

#: XML block direction -> (Radiance component, incident side, exit side); +1 front, -1 back
BLOCKS = {"Reflection Back": ("rf", 1, 1), "Reflection Front": ("rb", -1, -1),
          "Transmission Back": ("tf", 1, -1), "Transmission Front": ("tb", -1, 1)}


class NotKlems(InputError):
    """A ``BSDF`` that Radiance renders and the Embree engine does not read (a tensor tree, a
    proxy of non-zero thickness, a transform, expressions for the up vector)."""


@dataclass(frozen=True)
class KlemsBasis:
    """A Klems angle basis over one hemisphere.

    Attributes
    ----------
    name : str
    bounds : (k + 1,) float, ring bounds in polar angle [deg], 0 .. 90
    nphis : (k,) int, azimuth divisions per ring
    """

    name: str
    bounds: tuple[float, ...]
    nphis: tuple[int, ...]

    @property
    def size(self) -> int:
        return int(sum(self.nphis))

    @property
    def first(self) -> np.ndarray:
        """(k,) int, the index of each ring's first patch."""
        return np.concatenate([[0], np.cumsum(self.nphis)[:-1]]).astype(np.int64)

    def projected_solid_angle(self) -> np.ndarray:
        """(size,) float64, each patch's projected solid angle [sr] (bsdf_m.c io_getohm)."""
        c = np.cos(np.radians(np.asarray(self.bounds, dtype=np.float64))) ** 2
        per_ring = np.pi * (c[:-1] - c[1:]) / np.asarray(self.nphis)
        return np.repeat(per_ring, self.nphis)

    def index(self, v: np.ndarray) -> np.ndarray:
        """Patch of directions ``v`` (n, 3) in the front hemisphere (z >= 0; bsdf_m.c
        fo_getndx), (n,) int64."""
        v = np.asarray(v, dtype=np.float64)
        pol = np.degrees(np.arccos(np.clip(v[:, 2], -1.0, 1.0)))
        azi = np.degrees(np.arctan2(v[:, 1], v[:, 0])) % 360.0
        ring = np.clip(np.searchsorted(np.asarray(self.bounds[1:]), pol, side="right"), 0,
                       len(self.nphis) - 1)
        nphi = np.asarray(self.nphis)[ring]
        k = np.floor(azi * nphi / 360.0 + 0.5).astype(np.int64)
        k[k >= nphi] = 0
        return self.first[ring] + k

    def direction(self, idx: np.ndarray, u: np.ndarray) -> np.ndarray:
        """Directions in patches ``idx`` (n,) from uniforms ``u`` (n, 2), uniform in projected
        solid angle over the patch, front hemisphere (bsdf_m.c fo_getvec), (n, 3)."""
        idx = np.asarray(idx, dtype=np.int64)
        ring = np.searchsorted(self.first, idx, side="right") - 1
        j = idx - self.first[ring]
        c = np.cos(np.radians(np.asarray(self.bounds, dtype=np.float64))) ** 2
        z = np.sqrt((1 - u[:, 0]) * c[ring] + u[:, 0] * c[ring + 1])
        azi = 2 * np.pi * (j + u[:, 1] - 0.5) / np.asarray(self.nphis)[ring]
        s = np.sqrt(np.maximum(0.0, 1 - z * z))
        return np.stack([np.cos(azi) * s, np.sin(azi) * s, z], axis=1)


def _local(tag: str) -> str:
    return tag.rsplit("}", 1)[-1]


def _child(node, name: str):
    for c in node:
        if _local(c.tag) == name:
            return c
    return None


def _children(node, name: str):
    return [c for c in node if _local(c.tag) == name]


def _text(node, name: str) -> str:
    c = _child(node, name) if node is not None else None
    return (c.text or "").strip() if c is not None else ""


@dataclass(frozen=True)
class KlemsMatrix:
    """One Radiance component (``rf``, ``rb``, ``tf`` or ``tb``): values M[in, out] [1/sr]
    over an incident and an exiting basis."""

    incident: KlemsBasis
    exiting: KlemsBasis
    values: np.ndarray      # (incident.size, exiting.size) float64


def parse_klems(text: str, where: str) -> dict[str, KlemsMatrix]:
    """The Klems matrices of a BSDF XML document: Radiance component name -> matrix.

    Raises
    ------
    InputError
        Not XML, not a Klems BSDF (a tensor tree is named as such), a basis or a matrix
        that does not fit, naming ``where``.
    """
    try:
        root = ET.fromstring(text)
    except ET.ParseError as exc:
        raise InputError(f"not a BSDF XML file ({exc})", where) from None
    layer = None
    optical = _child(root, "Optical")
    if optical is not None:
        layer = _child(optical, "Layer")
    if layer is None:
        raise InputError("BSDF XML without <Optical><Layer>: not a WINDOW BSDF file", where)
    definition = _child(layer, "DataDefinition")
    structure = _text(definition, "IncidentDataStructure")
    if structure.lower().startswith("tensortree") or "TensorTree" in text[:20000]:
        raise NotKlems("a tensor-tree BSDF: the Embree engine reads Klems matrices only; set "
                         "engine: radiance to render it, or convert it (bsdf2klems)", where)
    if structure not in ("Columns", "Rows"):
        raise InputError(f"IncidentDataStructure '{structure}' is not supported; allowed: "
                         "Columns, Rows (Klems matrices)", where)
    bases = {name: KlemsBasis(name, tuple(float(b) for b in bounds), tuple(n))
             for name, (bounds, n) in STANDARD_BASES.items()}
    for node in _children(definition, "AngleBasis"):
        name = _text(node, "AngleBasisName")
        bounds, nphis = [0.0], []
        for block in _children(node, "AngleBasisBlock"):
            tb = _child(block, "ThetaBounds")
            try:
                bounds.append(float(_text(tb, "UpperTheta")))
                nphis.append(int(_text(block, "nPhis")))
            except ValueError:
                raise InputError(f"angle basis '{name}': unreadable ThetaBounds / nPhis",
                                 where) from None
        if len(nphis) == 0 or abs(bounds[-1] - 90) > 1e-6 or min(nphis) < 1:
            raise InputError(f"angle basis '{name}': rings must reach 90 degrees with "
                             "nPhis >= 1", where)
        bases[name] = KlemsBasis(name, tuple(bounds), tuple(nphis))
    out: dict[str, KlemsMatrix] = {}
    for wd in _children(layer, "WavelengthData"):
        if _text(wd, "Wavelength") != "Visible":
            continue
        for block in _children(wd, "WavelengthDataBlock"):
            direction = _text(block, "WavelengthDataDirection")
            if direction not in BLOCKS:
                raise InputError(f"WavelengthDataDirection '{direction}'; allowed: "
                                 f"{', '.join(BLOCKS)}", where)
            names = [_text(block, "ColumnAngleBasis"), _text(block, "RowAngleBasis")]
            for n in names:
                if n not in bases:
                    raise InputError(f"{direction}: angle basis '{n}' is not defined; known: "
                                     f"{', '.join(bases)}", where)
            b_in, b_out = bases[names[0]], bases[names[1]]
            data = np.array([float(x) for x in re.split(r"[\s,]+", _text(block, "ScatteringData"))
                             if x], dtype=np.float64)
            if data.size != b_in.size * b_out.size:
                raise InputError(f"{direction}: {data.size} ScatteringData values, the bases "
                                 f"need {b_in.size} x {b_out.size}", where)
            m = data.reshape(b_out.size, b_in.size).T if structure == "Columns" \
                else data.reshape(b_in.size, b_out.size)
            out[BLOCKS[direction][0]] = KlemsMatrix(b_in, b_out, np.maximum(m, 0.0))
    if not out:
        raise InputError("no Visible Klems scattering data in the BSDF file", where)
    return out


@dataclass(frozen=True)
class BsdfSpec:
    """What a Klems ``BSDF`` needs to be evaluated anywhere: its file's text, up vector and
    real arguments.

    Attributes
    ----------
    file : str, the XML file as named
    text : str, its content
    up : (3,) float, the up vector (world)
    rargs : tuple of float, front / back diffuse reflectance and diffuse transmittance
        (r g b each; 0, 3, 6 or 9 of them)
    through : bool, ``aBSDF``: a strong "through" component is extracted and passes
        straight (:meth:`KlemsMaterial.through`)
    """

    file: str
    text: str
    up: tuple[float, float, float]
    rargs: tuple[float, ...]
    through: bool = False

    def to_json(self) -> str:
        return json.dumps({"file": self.file, "text": self.text, "up": self.up,
                           "rargs": self.rargs, "through": self.through})

    @classmethod
    def from_json(cls, text: str) -> "BsdfSpec":
        d = json.loads(text)
        return cls(d["file"], d["text"], tuple(float(x) for x in d["up"]),
                   tuple(float(x) for x in d["rargs"]), bool(d.get("through", False)))

    @property
    def diffuse(self) -> tuple[float, float, float]:
        """Photopic (front reflectance, back reflectance, transmittance) added to the matrices."""
        r = list(self.rargs) + [0.0] * (9 - len(self.rargs))
        return tuple(0.265 * r[i] + 0.670 * r[i + 1] + 0.065 * r[i + 2] for i in (0, 3, 6))


def bsdf_spec_of(ident: str, sargs: tuple[str, ...], rargs: tuple[float, ...], path: str,
                 line: int, ptype: str = "BSDF") -> BsdfSpec:
    """The :class:`BsdfSpec` of a ``BSDF`` or ``aBSDF`` primitive (``ptype``), its XML read and
    checked before any job runs.  ``aBSDF`` has no thickness argument::

        mod aBSDF id  5+ BSDFfile ux uy uz funcfile [transform]  0  0|3|6|9 ...

    Raises
    ------
    NotKlems
        A thickness other than 0, an up vector that is not three numbers, a transform, a
        tensor tree: Radiance renders these (naming file and line).
    InputError
        Wrong argument counts, a file not found or not a BSDF file; naming file and line.
    """
    thick_args = 1 if ptype == "BSDF" else 0
    if len(sargs) < 5 + thick_args or len(rargs) not in (0, 3, 6, 9):
        raise InputError(f"{ptype} '{ident}' needs {5 + thick_args} string arguments ("
                         + ("thickness, " if thick_args else "") + "XML file, up vector ux uy uz, "
                         "function file) and 0, 3, 6 or 9 real arguments, got "
                         f"{len(sargs)} and {len(rargs)}", path, line)
    thick, name = (sargs[0], sargs[1]) if thick_args else ("0", sargs[0])
    rest = sargs[1 + thick_args:]
    try:
        thick = float(thick)
        up = tuple(float(x) for x in rest[:3])
    except ValueError:
        raise NotKlems(f"{ptype} '{ident}': the Embree engine takes the thickness and the up "
                       f"vector as numbers (got '{thick}', '{' '.join(rest[:3])}'); set "
                       "engine: radiance for expressions of a function file", path, line) from None
    if thick != 0:
        raise NotKlems(f"{ptype} '{ident}' has thickness {thick}: a proxy BSDF is rendered by "
                       "engine: radiance; the Embree engine renders thin BSDFs (thickness 0)",
                       path, line)
    if len(rest) > 4:
        raise NotKlems(f"{ptype} '{ident}': a transform ({' '.join(rest[4:])}) is rendered by "
                       "engine: radiance; the Embree engine takes none", path, line)
    sargs = (str(thick), name, *rest)
    if np.linalg.norm(up) == 0:
        raise InputError(f"{ptype} '{ident}': the up vector is 0 0 0", path, line)
    found = find_beside(sargs[1], path)
    if found is None:
        raise InputError(f"{ptype} '{ident}': file '{sargs[1]}' not found beside {path}, in the "
                         "working folder or Radiance's library", path, line)
    text = found.read_text(errors="replace")
    try:
        parse_klems(text, str(found))
    except InputError as exc:
        raise type(exc)(f"{ptype} '{ident}' ({sargs[1]}): {exc.reason}", path, line) from None
    return BsdfSpec(sargs[1], text, up, tuple(float(v) for v in rargs), ptype == "aBSDF")


#: where m_bsdf.c's compute_through looks for a through peak about the straight-through
#: direction: offsets in units of the square root of the smallest patch's projected solid
#: angle, in the BSDF plane (the centre, then 8 directions at 0.6, 1.2 and 1.8, 4 at 2.4)
THROUGH_OFFSETS = np.array([(0.0, 0.0)] + [
    (r * dx, r * dy) for r in (0.6, 1.2, 1.8)
    for dx, dy in ((-1, 0), (0, 1), (0, -1), (1, 0), (-1, 1), (-1, -1), (1, 1), (1, -1))]
    + [(-2.4, 0.0), (0.0, 2.4), (0.0, -2.4), (2.4, 0.0)])


class KlemsMaterial:
    """A Klems ``BSDF`` ready to evaluate over arrays of rays (world directions).

    For each (viewer side, source side) the matrix is turned into a table of what reaches
    the viewer's patch from each source patch, W[view, source] = f(source -> view) x the
    source patch's projected solid angle: a row sums to the hemispherical reflectance or
    transmittance for that viewer direction and is the distribution a reverse path samples.
    An ``aBSDF``'s through peak (:meth:`through`) is taken out of the transmission tables: it
    passes straight.

    Parameters
    ----------
    spec : BsdfSpec
    where : str, names the material in errors
    """

    def __init__(self, spec: BsdfSpec, where: str = "BSDF"):
        self.spec = spec
        self.where = where
        self.up = np.asarray(spec.up, dtype=np.float64)
        mats = parse_klems(spec.text, where)
        rf, rb, td = spec.diffuse
        self.extra = {(1, 1): rf, (-1, -1): rb, (1, -1): td, (-1, 1): td}
        #: (viewer side, source side) -> (viewer basis, viewer is the matrix's incident,
        #: source basis, source is incident, W (n_view, n_source), its cumulative rows,
        #: the matrix values f [1/sr] (n_view, n_source), the smallest patch's projected
        #: solid angle, the matrix's Lambertian part [1/sr] as bsdf_m.c extracts it)
        self.tables = {}
        for (view, src), extra in self.extra.items():
            # as Radiance's reverse tracing queries the library: the viewer's direction is the
            # incident one and the source's the exiting one (by reciprocity the same for a
            # physical BSDF), the component chosen by those sides
            name = ("rf" if view > 0 else "rb") if view == src else ("tf" if view > 0 else "tb")
            other = {"tf": "tb", "tb": "tf"}.get(name)
            if name in mats:
                m = mats[name]
                vb, sb, val, view_inc = m.incident, m.exiting, m.values, True
            elif other in mats:          # the other transmission block, the roles swapped
                m = mats[other]
                vb, sb, val, view_inc = m.exiting, m.incident, m.values.T, False
            else:
                vb = sb = KlemsBasis("LBNL/Klems Full", *STANDARD_BASES["LBNL/Klems Full"])
                val, view_inc = np.zeros((vb.size, sb.size)), True
            min_psa = float(min(vb.projected_solid_angle().min(), sb.projected_solid_angle().min()))
            lamb = float(val.min()) if val.min() > 0.01 / np.pi else 0.0
            w = (val + extra / np.pi) * sb.projected_solid_angle()[None, :]
            self.tables[(view, src)] = [vb, view_inc, sb, not view_inc, w, None, val, min_psa, lamb]
        if spec.through:
            self._take_out_peaks()
        for t in self.tables.values():
            t[5] = np.cumsum(t[4], axis=1)

    def frames(self, n: np.ndarray) -> np.ndarray:
        """(m, 3, 3) rows X, Y, Z of the BSDF frame on surfaces of normals ``n`` (m, 3)."""
        n = np.asarray(n, dtype=np.float64)
        x = np.cross(self.up[None, :], n)
        norm = np.linalg.norm(x, axis=1)
        if (norm < 1e-9).any():
            raise InputError(f"{self.where}: the up vector {tuple(self.up)} is parallel to a "
                             "surface normal; give an up vector in the surface's plane", self.where)
        x /= norm[:, None]
        return np.stack([x, np.cross(n, x), n], axis=1)

    @staticmethod
    def _index(basis: KlemsBasis, v: np.ndarray, incident: bool) -> np.ndarray:
        s = -1.0 if incident else 1.0
        return basis.index(np.stack([s * v[:, 0], s * v[:, 1], np.abs(v[:, 2])], axis=1))

    def _groups(self, b_loc: np.ndarray, src_side: np.ndarray):
        view_side = np.where(b_loc[:, 2] >= 0, 1, -1)
        for key in self.tables:
            rows = np.flatnonzero((view_side == key[0]) & (src_side == key[1]))
            if len(rows):
                yield key, rows

    def _through_local(self, b_loc: np.ndarray, key) -> tuple[np.ndarray, np.ndarray]:
        """m_bsdf.c's compute_through for viewer directions ``b_loc`` (m, 3, local) on the side
        ``key[0]``: the BTDF is looked up at :data:`THROUGH_OFFSETS` about the straight-through
        direction; the brightest distinct values that stay within 1/8 of the peak's running
        mean (on patches no larger than 1.5 x the smallest) are the peak, the rest its
        surround; the through transmittance is the peak's f x projected solid angle less the
        Lambertian part, none where the surround is too small (< 0.2 of the peak's solid angle)
        or the peak below 0.0005.  Returns the through transmittance (m,), the surround's
        mean f [1/sr] (m,) (nan where there is no through component) and the source patches
        of the peak (m, k) int64 (-1: not in it, or no through component)."""
        vb, view_inc, sb, src_inc, _, _, val, min_psa, lamb = self.tables[key]
        m, k = len(b_loc), len(THROUGH_OFFSETS)
        r = np.sqrt(min_psa)
        t = np.empty((m, k, 3))
        t[..., 0] = -b_loc[:, None, 0] + THROUGH_OFFSETS[None, :, 0] * r
        t[..., 1] = -b_loc[:, None, 1] + THROUGH_OFFSETS[None, :, 1] * r
        t[..., 2] = -b_loc[:, None, 2]
        t /= np.linalg.norm(t, axis=2, keepdims=True)
        iv = self._index(vb, b_loc, view_inc)
        isrc = self._index(sb, t.reshape(-1, 3), src_inc).reshape(m, k)
        f = val[iv[:, None], isrc]
        tom = np.minimum(vb.projected_solid_angle()[iv][:, None], sb.projected_solid_angle()[isrc])
        order = np.argsort(-f, axis=1, kind="stable")
        f = np.take_along_axis(f, order, axis=1)
        tom = np.take_along_axis(tom, order, axis=1)
        isrc = np.take_along_axis(isrc, order, axis=1)
        in_peak_src = np.full((m, k), -1, dtype=np.int64)
        peak, t_peak, y_peak, n_peak = (np.zeros(m) for _ in range(4))
        surr, t_surr = np.zeros(m), np.zeros(m)
        none = f[:, 0] <= 1e-9
        for i in range(k):      # in descending order, each distinct value once
            fresh = np.ones(m, dtype=bool) if i == 0 else f[:, i] != f[:, i - 1]
            in_peak = (tom[:, i] <= 1.5 * min_psa) & ~(y_peak > 8 * f[:, i] * n_peak)
            if i == 0:
                none |= ~in_peak
            p = fresh & in_peak
            q = fresh & ~in_peak
            in_peak_src[:, i] = np.where(p, isrc[:, i], -1)
            peak += np.where(p, f[:, i] * tom[:, i], 0.0)
            t_peak += np.where(p, tom[:, i], 0.0)
            y_peak += np.where(p, f[:, i], 0.0)
            n_peak += p
            surr += np.where(q, f[:, i] * tom[:, i], 0.0)
            t_surr += np.where(q, tom[:, i], 0.0)
        none |= t_surr < 0.2 * t_peak
        surround = surr / np.maximum(t_surr, 1e-300)
        thru = np.maximum(peak - t_peak * lamb, 0.0)
        none |= thru < 0.0005
        in_peak_src[none] = -1
        return (np.where(none, 0.0, thru), np.where(none, np.nan, np.maximum(surround, lamb)),
                in_peak_src)

    def _take_out_peaks(self) -> None:
        """An aBSDF's transmission tables without the through peak: for each viewer patch,
        every source patch of its peak (the straight-through one and those next to it that
        :meth:`_through_local` counts in the peak) weighs the surround's f (the peak passes
        straight; m_bsdf.c drops the scattering within the peak likewise)."""
        for key in ((1, -1), (-1, 1)):
            vb, view_inc, sb, src_inc, w, _, val, _, _ = self.tables[key]
            c = vb.direction(np.arange(vb.size), np.full((vb.size, 2), 0.5))
            s = -1.0 if view_inc else 1.0
            b_loc = np.stack([s * c[:, 0], s * c[:, 1], key[0] * c[:, 2]], axis=1)
            _, surround, peak_src = self._through_local(b_loc, key)
            j, col = np.nonzero(peak_src >= 0)
            i = peak_src[j, col]
            w[j, i] = (surround[j] + self.extra[key] / np.pi) * sb.projected_solid_angle()[i]

    def through(self, b: np.ndarray, n: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """An ``aBSDF``'s through component for viewer directions ``b`` (m, 3) on normals ``n``
        (m, 3): the transmittance of what passes straight along -b (m,) (0 for a plain BSDF or
        no peak) and the surround's f [1/sr] (m,), see :meth:`_through_local`."""
        thru, surround = np.zeros(len(b)), np.full(len(b), np.nan)
        if not self.spec.through:
            return thru, surround
        b_loc = np.einsum("mij,mj->mi", self.frames(n), b)
        view_side = np.where(b_loc[:, 2] >= 0, 1, -1)
        for side in (1, -1):
            rows = np.flatnonzero(view_side == side)
            if len(rows):
                thru[rows], surround[rows], _ = self._through_local(b_loc[rows], (side, -side))
        return thru, surround

    def value(self, a: np.ndarray, b: np.ndarray, n: np.ndarray, omega: float = 0.0) -> np.ndarray:
        """f(a -> b) [1/sr] for source directions ``a`` (m, 3) and viewer directions ``b``
        (m, 3) (both away from the surface) on normals ``n`` (m, 3), (m,) float64.  An
        ``aBSDF`` gives a source of solid angle ``omega`` [sr] near its through direction the
        surround's f instead (the through part reaches the viewer straight), as m_bsdf.c's
        direct_specular_OK."""
        fr = self.frames(n)
        a_loc = np.einsum("mij,mj->mi", fr, np.broadcast_to(a, b.shape))
        b_loc = np.einsum("mij,mj->mi", fr, b)
        out = np.zeros(len(b))
        for key, rows in self._groups(b_loc, np.where(a_loc[:, 2] >= 0, 1, -1)):
            vb, view_inc, sb, src_inc, _, _, val, min_psa, _ = self.tables[key]
            iv = self._index(vb, b_loc[rows], view_inc)
            isrc = self._index(sb, a_loc[rows], src_inc)
            out[rows] = val[iv, isrc] + self.extra[key] / np.pi
            if self.spec.through and key[0] != key[1]:
                al, bl = a_loc[rows], b_loc[rows]
                tom = omega * np.abs(al[:, 2])
                near = (al[:, 0] + bl[:, 0]) ** 2 + (al[:, 1] + bl[:, 1]) ** 2 \
                    <= (2.5 * 4 / np.pi) * (tom + min_psa + 2 * np.sqrt(tom * min_psa))
                if near.any():
                    thru, surround, _ = self._through_local(bl[near], key)
                    k = np.flatnonzero(near)[thru > 0]
                    out[rows[k]] = surround[thru > 0] + self.extra[key] / np.pi
        return out

    def albedo(self, b: np.ndarray, n: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Hemispherical reflectance (sources on the viewer's side) and transmittance (the
        other side; an aBSDF's through part left out) for viewer directions ``b`` (m, 3) on
        normals ``n`` (m, 3), (m,) each."""
        b_loc = np.einsum("mij,mj->mi", self.frames(n), b)
        out = [np.zeros(len(b)), np.zeros(len(b))]
        for side in (1, -1):
            for key, rows in self._groups(b_loc, np.full(len(b), side)):
                vb, view_inc, _, _, w, cum = self.tables[key][:6]
                out[0 if key[0] == key[1] else 1][rows] = cum[self._index(vb, b_loc[rows], view_inc), -1]
        return out[0], out[1]

    def sample(self, b: np.ndarray, n: np.ndarray, transmit: np.ndarray, u: np.ndarray) -> np.ndarray:
        """Source directions for viewer directions ``b`` (m, 3) on normals ``n``: on the other
        side where ``transmit`` (m,) bool, else on the viewer's; drawn in proportion to
        f cos from uniforms ``u`` (m, 3); (m, 3) world, unit."""
        fr = self.frames(n)
        b_loc = np.einsum("mij,mj->mi", fr, b)
        view_side = np.where(b_loc[:, 2] >= 0, 1, -1)
        src_side = np.where(transmit, -view_side, view_side)
        a_loc = np.zeros_like(b_loc)
        for key, rows in self._groups(b_loc, src_side):
            vb, view_inc, sb, src_inc, w, cum = self.tables[key][:6]
            iv = self._index(vb, b_loc[rows], view_inc)
            c = cum[iv]
            k = np.minimum((c < (u[rows, 0] * c[:, -1])[:, None]).sum(1), sb.size - 1)
            v = sb.direction(k, u[rows, 1:3])
            s = -1.0 if src_inc else 1.0
            a_loc[rows] = np.stack([s * v[:, 0], s * v[:, 1], key[1] * v[:, 2]], axis=1)
        return np.einsum("mji,mj->mi", fr, a_loc)
