"""Daylight coefficients for sensor points as Radiance matrices (``rtv dc``).

The sky matrix columns follow ``rfluxmtx`` with a ground receiver and an
``h=r<MF>`` sky, which is the row order of ``gendaymtx``: ground first, then
the Reinhart patches.  ``dctimestep dc.mtx sky.smx`` therefore gives hourly
illuminance (R = G = B, grey engines).
"""

from __future__ import annotations

import numpy as np

from rtvcore.engine import EngineSettings, make_engine
from rtvcore.sky.radmatrix import write_matrix
from rtvcore.scene.model import Scene


def sensor_dc(scene: Scene, positions: np.ndarray, normals: np.ndarray, engine: str = "embree",
              settings: EngineSettings | None = None) -> np.ndarray:
    """Illuminance per unit patch luminance, (n, p) float32, in Radiance units.

    Radiance's ``dctimestep`` multiplies coefficients by sky *radiance*
    (W/sr/m2 = luminance / 179); our coefficients relate illuminance to
    luminance, and lux = 179 x irradiance, so the numbers are the same.
    """
    eng = make_engine(engine, scene, settings)
    return eng.sensor_sky_coefficients(positions, normals)


def write_dc(path, coef: np.ndarray, fmt: str = "float") -> None:
    """Write (n, p) coefficients as an (n x p x 3) Radiance matrix."""
    write_matrix(path, np.repeat(np.asarray(coef)[:, :, None], 3, axis=2), fmt,
                 command="rtv dc")
