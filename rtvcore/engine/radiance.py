"""The reference engine: Radiance's rcontrib and rtrace from the pyradiance wheel.

The study's Radiance files are passed through unchanged (``oconv``), with a
sky of two ``glow`` receivers like ``rfluxmtx`` sets up: ``groundglow`` for
the lower hemisphere (column 0) and ``skyglow`` binned into Reinhart patches
with ``reinhartb.cal``.  The sun is a ``light`` source of 0.533 deg whose
radiance makes a direct-normal illuminance of 1 lx.

``-ab`` mapping: a view ray's first hit does its own ambient sampling, so
view rays use ``-ab = bounces``; a sensor's hemisphere is itself the first
ambient level, so sensors use ``-ab = bounces + 1``; both then count the same
diffuse interactions as the Embree engine.
"""

from __future__ import annotations

import shutil
import subprocess
import tempfile
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..radfile import radiance_bin_env
from ..radmatrix import rgb_to_luminance
from ..skypatches import sky_patches
from .base import SUN_DIAMETER_DEG, SUN_SOLID_ANGLE, EngineSettings

SKY_RAD = """void glow groundglow
0
0
4 1 1 1 0
groundglow source ground
0
0
4 0 0 -1 180
void glow skyglow
0
0
4 1 1 1 0
skyglow source skydome
0
0
4 0 0 1 180
"""


class RadianceEngine:
    """rcontrib / rtrace behind the engine interface.

    Parameters
    ----------
    rad_files : list of path
        The scene's Radiance files (world coordinates).
    settings : EngineSettings
    """

    name = "radiance"

    def __init__(self, rad_files, settings: EngineSettings | None = None, sources=None):
        self.settings = settings or EngineSettings()
        self.env = radiance_bin_env()
        self.files = [str(Path(f).resolve()) for f in rad_files]
        if not self.files:
            raise InputError("the radiance engine needs the scene's Radiance files")
        self.tmp = Path(tempfile.mkdtemp(prefix="rtv-radiance-"))
        (self.tmp / "sky.rad").write_text(SKY_RAD)
        self.sky_oct = self.tmp / "sky.oct"
        self._oconv(self.files + [str(self.tmp / "sky.rad")], self.sky_oct)
        self.patches = sky_patches(self.settings.mf)
        self.rays_traced = 0

    def __del__(self):
        shutil.rmtree(getattr(self, "tmp", ""), ignore_errors=True)

    def _oconv(self, files, out: Path) -> None:
        with open(out, "wb") as f:
            proc = subprocess.run(["oconv", *files], stdout=f, stderr=subprocess.PIPE,
                                  env=self.env, cwd=str(Path(self.files[0]).parent))
        if proc.returncode != 0:
            raise InputError(f"oconv failed: {proc.stderr.decode(errors='replace')[:500]}")

    def _common(self, ab: int, ad: int) -> list[str]:
        # -aa 0 and -lw 1/ad: pure Monte Carlo, ad samples at the first level and
        # one below it (path tracing), like the Embree engine
        return ["-ab", str(ab), "-ad", str(ad), "-as", "0", "-aa", "0", "-lw", f"{1.0 / max(ad, 1):.6g}",
                "-lr", str(-(self.settings.max_specular + ab)), "-ss", "1", "-st", "0.05",
                "-dj", "0", "-dc", "1", "-dt", "0", "-u+", "-n", "1"]

    def _run(self, args, rays: np.ndarray, ncols: int) -> np.ndarray:
        """Run a Radiance tool on rays (n, 6) with double input and output."""
        data = np.ascontiguousarray(rays, dtype=np.float64).tobytes()
        proc = subprocess.run(args, input=data, capture_output=True, env=self.env)
        if proc.returncode != 0:
            raise InputError(f"{args[0]} failed: {proc.stderr.decode(errors='replace')[:500]}")
        out = np.frombuffer(proc.stdout, dtype=np.float64)
        self.rays_traced += len(rays)
        if out.size != len(rays) * ncols:
            raise InputError(f"{args[0]} returned {out.size} values, expected {len(rays) * ncols}")
        return out.reshape(len(rays), ncols)

    def _contrib(self, rays, irradiance: bool, ab: int, ad: int, seed) -> np.ndarray:
        mf = self.settings.mf
        npatch = self.patches.n
        args = ["rcontrib", "-fdd", "-h", "-V-", "-I+" if irradiance else "-I-",
                *self._common(ab, ad), "-c", "1",
                "-m", "groundglow",
                "-f", "reinhartb.cal", "-p", f"MF={mf}", "-bn", "Nrbins", "-b", "rbin",
                "-m", "skyglow", str(self.sky_oct)]
        out = self._run(args, rays, 3 * npatch)
        return rgb_to_luminance(out.reshape(len(rays), npatch, 3)) / 179.0

    def sky_coefficients(self, origins, directions, seed=None) -> np.ndarray:
        rays = np.hstack([np.asarray(origins, float).reshape(-1, 3),
                          np.asarray(directions, float).reshape(-1, 3)])
        st = self.settings
        return self._contrib(rays, False, st.bounces, st.ray_samples, seed).astype(np.float32)

    def sensor_sky_coefficients(self, positions, normals, seed=None) -> np.ndarray:
        rays = np.hstack([np.asarray(positions, float).reshape(-1, 3),
                          np.asarray(normals, float).reshape(-1, 3)])
        st = self.settings
        return self._contrib(rays, True, st.bounces + 1, st.sensor_samples, seed).astype(np.float32)

    def _sun_octree(self, sun: np.ndarray, with_scene: bool = True) -> Path:
        s = np.asarray(sun, dtype=np.float64)
        s = s / np.linalg.norm(s)
        rad = 1.0 / (SUN_SOLID_ANGLE * 179.0)
        path = self.tmp / "sun.rad"
        path.write_text(f"void light solar 0 0 3 {rad:.8g} {rad:.8g} {rad:.8g}\n"
                        f"solar source sun 0 0 4 {s[0]:.9f} {s[1]:.9f} {s[2]:.9f} {SUN_DIAMETER_DEG}\n")
        out = self.tmp / "sun.oct"
        self._oconv(self.files + [str(path)], out)
        return out

    def _rtrace(self, octree, rays, irradiance, ab, ad) -> np.ndarray:
        args = ["rtrace", "-fdd", "-h", "-I+" if irradiance else "-I-", *self._common(ab, ad),
                str(octree)]
        return rgb_to_luminance(self._run(args, rays, 3))

    def sun_coefficients(self, origins, directions, sun, seed=None) -> np.ndarray:
        rays = np.hstack([np.asarray(origins, float).reshape(-1, 3),
                          np.asarray(directions, float).reshape(-1, 3)])
        st = self.settings
        return self._rtrace(self._sun_octree(sun), rays, False, st.bounces, st.ray_samples).astype(np.float32)

    def sensor_sun(self, positions, normals, sun, seed=None) -> np.ndarray:
        rays = np.hstack([np.asarray(positions, float).reshape(-1, 3),
                          np.asarray(normals, float).reshape(-1, 3)])
        st = self.settings
        return self._rtrace(self._sun_octree(sun), rays, True, st.bounces + 1,
                            st.sensor_samples).astype(np.float32)

    def direct_sun(self, positions, normals, suns) -> np.ndarray:
        rays = np.hstack([np.asarray(positions, float).reshape(-1, 3),
                          np.asarray(normals, float).reshape(-1, 3)])
        suns = np.asarray(suns, dtype=np.float64).reshape(-1, 3)
        out = np.zeros((len(rays), len(suns)), dtype=np.float32)
        for j, s in enumerate(suns):
            if s[2] <= 0:
                continue
            out[:, j] = self._rtrace(self._sun_octree(s), rays, True, 0, 1)
        return out

    def radiance(self, origins, directions, sky_vector, sun=None, dni: float = 0.0, seed=None):
        coef = self.sky_coefficients(origins, directions, seed).astype(np.float64)
        out = coef @ np.asarray(sky_vector, dtype=np.float64)
        if sun is not None and dni > 0:
            out += dni * self.sun_coefficients(origins, directions, sun, seed)
        return out.astype(np.float32)
