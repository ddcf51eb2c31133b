"""``BRTDfunc`` materials: optics given by expressions and a function file, as Radiance reads them.

Arguments (Radiance reference manual)::

    mod BRTDfunc id
    10+ rrefl grefl brefl  rtrns gtrns btrns  rbrtd gbrtd bbrtd  funcfile transform
    0
    9+  rfdif gfdif bfdif  rbdif gbdif bbdif  rtdif gtdif btdif  A10 ..

- ``rrefl`` .. ``btrns``: expressions of the ray (``Dx``, ``Rdot``, ``RdotP`` ...) for the
  specular reflection (mirror direction) and the specular transmission (straight through:
  what a shade's openness lets pass unscattered, so the sun seen through it stays a disc);
- ``rbrtd`` .. ``bbrtd``: names of functions of the source direction (x, y, z, omega)
  giving a directional-diffuse reflection (source in front) or transmission (behind)
  [1/sr], used for light sources only, as Radiance's ``m_brdf.c`` does (``0``: none);
- the reals: front and back diffuse reflectance and diffuse transmittance (Lambertian).

Values are photopic (0.265 R + 0.670 G + 0.065 B).  The function file is looked up beside
the scene file, then in the working folder and Radiance's library folder (``RAYPATH``),
and its text is kept in the compiled scene.
"""

from __future__ import annotations

import json
from dataclasses import dataclass

import numpy as np

from rtvcore.errors import InputError
from rtvcore.scene import calfile
from rtvcore.scene.radfile import find_beside

#: photopic weights of (red, green, blue)
GREY = (0.265, 0.670, 0.065)


@dataclass(frozen=True)
class FunctionSpec:
    """What a ``BRTDfunc`` needs to be evaluated anywhere: its strings, the function file's
    text and its real arguments.

    Attributes
    ----------
    expressions : 6 str, specular reflection (r, g, b) and transmission (r, g, b)
    brtd : 3 str, directional-diffuse function names, ``"0"`` for none
    funcfile : str, the function file as named (``"."``: none)
    text : str, its content
    transform : tuple of str, the function space's transform (``-rx 90`` ...)
    rargs : tuple of float, every real argument (``arg(n)``)
    """

    expressions: tuple[str, ...]
    brtd: tuple[str, ...]
    funcfile: str
    text: str
    transform: tuple[str, ...]
    rargs: tuple[float, ...]

    def to_json(self) -> str:
        return json.dumps({"expressions": self.expressions, "brtd": self.brtd,
                           "funcfile": self.funcfile, "text": self.text,
                           "transform": self.transform, "rargs": self.rargs})

    @classmethod
    def from_json(cls, text: str) -> "FunctionSpec":
        d = json.loads(text)
        return cls(tuple(d["expressions"]), tuple(d["brtd"]), d["funcfile"], d["text"],
                   tuple(d["transform"]), tuple(float(x) for x in d["rargs"]))

    @property
    def diffuse(self) -> tuple[float, float, float]:
        """Photopic (front reflectance, back reflectance, transmittance) of the diffuse lobes."""
        r = self.rargs
        return tuple(float(np.dot(GREY, r[3 * i:3 * i + 3])) for i in range(3))

    @property
    def reflects(self) -> bool:
        return any(e.strip() != "0" for e in self.expressions[:3])

    @property
    def transmits(self) -> bool:
        return any(e.strip() != "0" for e in self.expressions[3:6])

    @property
    def has_brtd(self) -> bool:
        return any(b.strip() != "0" for b in self.brtd)


def spec_of(ident: str, sargs: tuple[str, ...], rargs: tuple[float, ...], path: str,
            line: int) -> FunctionSpec:
    """The :class:`FunctionSpec` of a ``BRTDfunc`` primitive, checked by evaluating it on a few
    rays (every name it uses defined) before any job runs.

    Raises
    ------
    InputError
        Wrong argument counts, a function file not found, or expressions that do not parse
        or use undefined names; naming the scene file and line.
    """
    if len(sargs) < 10 or len(rargs) < 9:
        raise InputError(f"BRTDfunc '{ident}' needs at least 10 string arguments (6 "
                         "expressions, 3 function names, the function file) and 9 real "
                         f"arguments (front, back diffuse reflectance and diffuse transmittance, "
                         f"r g b each), got {len(sargs)} and {len(rargs)}", path, line)
    funcfile = sargs[9]
    text = ""
    if funcfile != ".":
        found = find_beside(funcfile, path)
        if found is None:
            raise InputError(f"BRTDfunc '{ident}': function file '{funcfile}' not found beside "
                             f"{path}, in the working folder or Radiance's library", path, line)
        text = found.read_text()
    if any(not np.isfinite(v) for v in rargs):
        raise InputError(f"BRTDfunc '{ident}': real arguments must be finite", path, line)
    spec = FunctionSpec(tuple(sargs[:6]), tuple(sargs[6:9]), funcfile, text, tuple(sargs[10:]),
                        tuple(float(v) for v in rargs))
    try:
        model = FunctionMaterial(spec, where=f"{path}:{line}")
        d = np.array([[0.0, 0.6, -0.8], [0.0, -0.6, 0.8]])
        n = np.array([[0.0, 0.0, 1.0], [0.0, 0.0, 1.0]])
        model.specular(d, n, np.zeros((2, 3)))
        if spec.has_brtd:
            model.brtd(d, n, np.zeros((2, 3)), -d, 6.8e-5)
    except InputError as exc:
        raise InputError(f"BRTDfunc '{ident}' ({funcfile}): {exc.reason}", path, line) from None
    return spec


def _transform(args: tuple[str, ...], where: str) -> tuple[np.ndarray, np.ndarray, float]:
    """The inverse of Radiance's transform ``args``: (3, 3) matrix and (3,) offset that map
    world points into the function's space, and the scale."""
    m, t, scale = np.eye(3), np.zeros(3), 1.0
    i = 0

    def rot(axis: int, deg: float) -> np.ndarray:
        c, s = np.cos(np.radians(deg)), np.sin(np.radians(deg))
        r = np.eye(3)
        a, b = [(1, 2), (2, 0), (0, 1)][axis]
        r[a, a], r[a, b], r[b, a], r[b, b] = c, -s, s, c
        return r
    try:
        while i < len(args):
            op = args[i]
            if op == "-t":
                step = np.array([float(x) for x in args[i + 1:i + 4]])
                t = t + step
                i += 4
                continue
            if op in ("-rx", "-ry", "-rz"):
                r = rot("xyz".index(op[2]), float(args[i + 1]))
            elif op == "-s":
                f = float(args[i + 1])
                r, scale = np.eye(3) * f, scale * f
            elif op in ("-mx", "-my", "-mz"):
                r = np.eye(3)
                r["xyz".index(op[2]), "xyz".index(op[2])] = -1
                m, t = r @ m, r @ t
                i += 1
                continue
            else:
                raise ValueError(op)
            m, t = r @ m, r @ t
            i += 2
    except (ValueError, IndexError):
        raise InputError(f"transform '{' '.join(args)}': allowed are -t x y z, -rx/-ry/-rz "
                         "degrees, -s scale and -mx/-my/-mz", where) from None
    inv = np.linalg.inv(m)
    return inv, -inv @ t, scale


class FunctionMaterial:
    """A ``BRTDfunc`` ready to evaluate over arrays of rays (world coordinates).

    Parameters
    ----------
    spec : FunctionSpec
    origin : (3,) float, what local coordinates add to be world ones [m]
    where : str, names the material in errors
    """

    def __init__(self, spec: FunctionSpec, origin=(0.0, 0.0, 0.0), where: str = "BRTDfunc"):
        self.spec = spec
        self.origin = np.asarray(origin, dtype=np.float64)
        self.defs = calfile.parse(spec.text, spec.funcfile) if spec.text else {}
        self.nodes = [calfile.parse_expression(e, where) for e in spec.expressions]
        self.xfm, self.xoff, self.scale = _transform(spec.transform, where)
        d, r, t = spec.diffuse
        self.rd_front, self.rd_back, self.td = d, r, t

    def _evaluator(self, d, n, p) -> tuple[calfile.Evaluator, np.ndarray]:
        d = np.asarray(d, dtype=np.float64)
        n = np.asarray(n, dtype=np.float64)
        rdot = -np.einsum("ij,ij->i", d, n)
        front = np.where(rdot < 0, -1.0, 1.0)
        m = self.xfm * self.scale      # directions stay unit vectors
        dx, nx = d @ m.T, n @ m.T
        px = (np.asarray(p, dtype=np.float64) + self.origin) @ self.xfm.T + self.xoff
        npx = nx * front[:, None]
        ex, ey, ez = np.eye(3) @ m.T
        v = {"Dx": dx[:, 0], "Dy": dx[:, 1], "Dz": dx[:, 2], "Nx": nx[:, 0], "Ny": nx[:, 1],
             "Nz": nx[:, 2], "Px": px[:, 0], "Py": px[:, 1], "Pz": px[:, 2], "Rdot": rdot,
             "NxP": npx[:, 0], "NyP": npx[:, 1], "NzP": npx[:, 2], "RdotP": np.abs(rdot),
             "CrP": 1.0, "CgP": 1.0, "CbP": 1.0, "T": 1.0, "Ts": 1.0, "S": 1.0 / self.scale,
             "Tx": self.xoff[0], "Ty": self.xoff[1], "Tz": self.xoff[2],
             "Ix": ex[0], "Iy": ex[1], "Iz": ex[2], "Jx": ey[0], "Jy": ey[1], "Jz": ey[2],
             "Kx": ez[0], "Ky": ez[1], "Kz": ez[2]}
        return calfile.Evaluator(self.defs, v, self.spec.rargs, len(d)), rdot

    def _grey(self, values) -> np.ndarray:
        return sum(g * np.asarray(v, dtype=np.float64) for g, v in zip(GREY, values))

    def specular(self, d, n, p) -> tuple[np.ndarray, np.ndarray]:
        """Specular reflectance and transmittance for rays ``d`` (m, 3) hitting surfaces of
        normals ``n`` (m, 3) at ``p`` (m, 3) (local), photopic, (m,) float64 each."""
        ev, _ = self._evaluator(d, n, p)
        vals = [ev.expression(node) for node in self.nodes]
        return self._grey(vals[:3]), self._grey(vals[3:6])

    def diffuse_reflectance(self, d, n) -> np.ndarray:
        """Front or back diffuse reflectance for rays ``d`` (m, 3) on normals ``n``, (m,)."""
        front = np.einsum("ij,ij->i", np.asarray(d, dtype=np.float64), n) < 0
        return np.where(front, self.rd_front, self.rd_back)

    def brtd(self, d, n, p, light, omega: float) -> np.ndarray:
        """The directional-diffuse BRTD towards sources ``light`` (m, 3) of solid angle
        ``omega`` [sr] for rays ``d`` (m, 3) on normals ``n`` at ``p``, [1/sr], (m,) float64
        (0 where the material has none)."""
        if not self.spec.has_brtd:
            return np.zeros(len(d))
        ev, _ = self._evaluator(d, n, p)
        lx = np.asarray(light, dtype=np.float64) @ (self.xfm * self.scale).T
        vals = [np.zeros(len(d)) if name.strip() == "0" else
                ev.call(name, lx[:, 0], lx[:, 1], lx[:, 2], omega)
                for name in self.spec.brtd]
        return self._grey(vals)
